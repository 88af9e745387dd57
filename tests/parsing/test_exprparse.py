"""Tests of the safe expression and ODE parser."""

import ast
import time
from pathlib import Path

import pytest
import sympy
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from symdyn.parsing import expressions as exprparse
from symdyn.errors import ExpressionError
from symdyn.parsing.expressions import TIME, linear_terms, parse_expression, parse_ode

t = TIME
M, b, k, b1, T_b1, omega = sympy.symbols("M b k b1 T_b1 omega")
SYMBOLS = {"M": M, "b": b, "k": k, "b1": b1, "T_b1": T_b1, "omega": omega}
FUNCTIONS = ["v_M", "x_M", "F", "Omega_J"]
ALIASES = {"x": "x_M", "v": "v_M"}
v, x, F, W = (sympy.Function(n)(t) for n in FUNCTIONS)


def d(f, n=1):
    return sympy.Derivative(f, (t, n))


def ode(text, **kw):
    return parse_ode(text, SYMBOLS, FUNCTIONS, aliases=ALIASES, **kw)


# --- plain expressions -------------------------------------------------------

@pytest.mark.parametrize("text, expected", [
    ("2*b^2 + 0.5", 2 * b**2 + sympy.Rational(1, 2)),
    ("1/3", sympy.Rational(1, 3)),
    ("1e-3*k", k / 1000),
    ("0.1", sympy.Rational(1, 10)),
    (".5", sympy.Rational(1, 2)),
    ("007", sympy.Integer(7)),
    ("-b**2", -b**2),
    ("+b - -k", b + k),
    ("sqrt(k/M)", sympy.sqrt(k / M)),
    ("2*pi*omega", 2 * sympy.pi * omega),
    ("log(M, 2)", sympy.log(M, 2)),
    ("Abs(-b)", sympy.Abs(b)),
    (3, sympy.Integer(3)),
    (0.25, sympy.Rational(1, 4)),
])
def test_parse_expression(text, expected):
    result = parse_expression(text, SYMBOLS)
    assert result == expected
    assert not result.atoms(sympy.Float)


def test_decimal_is_exact():
    assert parse_expression("0.5", {}) == sympy.Rational(1, 2)
    assert parse_expression("2.50e1", {}) == 25


def test_time_only_when_allowed():
    assert parse_expression("exp(-2*t)", {}, allow_t=True) == sympy.exp(-2 * t)
    with pytest.raises(ExpressionError, match="unknown name 't'"):
        parse_expression("exp(-2*t)", {})


@pytest.mark.parametrize("name", ["lambda", "I", "E", "N", "S", "Q", "gamma",
                                  "beta", "pi", "exp", "if", "None", "True"])
def test_declared_names_are_plain_symbols(name):
    sym = sympy.Symbol(name)
    assert parse_expression(f"2*{name}", {name: sym}) == 2 * sym
    assert parse_ode(f"{name}*v_M' = 1", {name: sym}, ["v_M"]) == sym * d(v) - 1


def test_lambda_i_e_together():
    lam, i, e = sympy.symbols("lambda I E")
    result = parse_expression("lambda*I + E^2", {"lambda": lam, "I": i, "E": e})
    assert result == lam * i + e**2
    assert not result.has(sympy.I, sympy.E)


@pytest.mark.parametrize("text", ["E", "I", "e", "N(2)", "S", "oo", "foo + 1"])
def test_undeclared_names_are_unknown(text):
    with pytest.raises(ExpressionError, match="unknown name") as info:
        parse_expression(text, {"b": b})
    assert "known names: b" in str(info.value)


def test_functions_permitted():
    with pytest.raises(ExpressionError, match="unknown name 'Heaviside'"):
        parse_expression("Heaviside(t)", {}, allow_t=True)
    got = parse_expression("Heaviside(t) + DiracDelta(t)", {}, allow_t=True,
                           functions=["Heaviside", "DiracDelta"])
    assert got == sympy.Heaviside(t) + sympy.DiracDelta(t)
    with pytest.raises(ExpressionError, match="unknown name 'sin'"):
        parse_expression("sin(t)", {}, allow_t=True, functions=["exp"])
    with pytest.raises(ValueError):
        parse_expression("1", {}, functions=["eval"])


@pytest.mark.parametrize("text, match", [
    ("", "empty"), ("   ", "empty"), ("b +", "invalid syntax"), ("2 b", "invalid syntax"),
    ("(b", "invalid syntax"), ("b = 1", "'='"), ("b'", "quotes"), (r"\frac{1}{2}", "LaTeX"),
    ("{b}", "braces"), ("b_", "'_'"), ("sin", "needs its argument"), ("sin(b, k)", "one argument"),
    ("b(2)", "not a function"), ("1/0", "division by zero"), ("(b, k)", "not allowed"),
    ("b ; k", "not allowed"), ("b @ k", "not allowed"), ("b % k", "not allowed"),
    ("b < k", "not allowed"), ("b & k", "not allowed"), ("ω", "not allowed"),
])
def test_parse_expression_errors(text, match):
    with pytest.raises(ExpressionError, match=match):
        parse_expression(text, SYMBOLS)


def test_unknown_name_error_holds_the_name():
    with pytest.raises(exprparse.UnknownNameError) as info:
        parse_expression("b + qq", SYMBOLS)
    assert info.value.name == "qq" and isinstance(info.value, ExpressionError)
    with pytest.raises(exprparse.UnknownNameError) as info:
        ode("M v' + qx = F")
    assert info.value.name == "qx"
    with pytest.raises(ExpressionError) as info:
        parse_expression("b +", SYMBOLS)
    assert not isinstance(info.value, exprparse.UnknownNameError)


def test_odetext_is_private_and_below():
    """exprparse imports the ODE rewriting; the rewriting never imports exprparse."""
    text = Path(exprparse.__file__).with_name("notation.py").read_text()
    tree = ast.parse(text)
    imported = [n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)]
    assert not any("exprparse" in (m or "") for m in imported)
    assert "symdyn" not in str(imported).replace("__future__", "")
    for module in (exprparse.__file__, Path(exprparse.__file__).with_name("notation.py")):
        assert len(Path(module).read_text().splitlines()) <= 600


def test_where_as_fields():
    with pytest.raises(ExpressionError) as info:
        parse_expression("b +* ", SYMBOLS, where={"file": "p.toml", "element": "M", "key": "value"})
    err = info.value
    assert (err.file, err.element, err.key) == ("p.toml", "M", "value")
    assert str(err).startswith("p.toml: element M: key value: invalid syntax")
    assert isinstance(err, ValueError)


def test_where_as_string():
    with pytest.raises(ExpressionError, match=r"^element M: key value: unknown name 'q'"):
        parse_expression("q", {}, where="element M: key value")


# --- ODE notations -----------------------------------------------------------

@pytest.mark.parametrize("text, expected", [
    ("5*v_M' + 2*v_M = F", 5 * d(v) + 2 * v - F),
    ("5v_M' + 2v_M = F", 5 * d(v) + 2 * v - F),
    ("5 v_M' + 2 v_M - F", 5 * d(v) + 2 * v - F),
    ("M*v_M'(t) + b*v_M(t) = F(t)", M * d(v) + b * v - F),
    ("M v_M(t)' = F", M * d(v) - F),
    ("x'' + x''' = 0", d(x, 2) + d(x, 3)),
    ("M dv_M/dt + b v_M = F", M * d(v) + b * v - F),
    ("M d v_M / dt = F", M * d(v) - F),
    ("M d^2x_M/dt^2 + k x_M = F", M * d(x, 2) + k * x - F),
    ("M d^2 x_M/dt^2 = F", M * d(x, 2) - F),
    ("d2x/dt2 + dx/dt", d(x, 2) + d(x)),
    ("d/dt (M v) + d^2/dt^2 x", M * d(v) + d(x, 2)),
    ("dF/dt", d(F)),
    ("diff(x_M, t)", d(x)),
    ("diff(x_M, t, 2)", d(x, 2)),
    ("diff(x_M(t), t, t)", d(x, 2)),
    ("diff(b*x_M + k*v_M, t)", b * d(x) + k * d(v)),
    ("Derivative(x_M, t, 2)", d(x, 2)),
    ("Derivative(x_M(t), (t, 2))", d(x, 2)),
    ("diff(sin(omega*t), t)", omega * sympy.cos(omega * t)),
    ("2 b x", 2 * b * x),
    ("bx'' + kx", b * d(x, 2) + k * x),
    ("Mv_M' + b1v", M * d(v) + b1 * v),
    ("x^2", x**2),
    (r"\frac{dv_M}{dt}", d(v)),
    (r"\frac{d^2 x_M}{dt^2}", d(x, 2)),
    (r"\frac{d^{2}x}{dt^{2}}", d(x, 2)),
    (r"\frac{\mathrm{d} x}{\mathrm{d}t}", d(x)),
    (r"\frac{d}{dt} x", d(x)),
    (r"\frac{d}{dt}\left( b x + k v \right)", b * d(x) + k * d(v)),
    (r"\frac{1}{2} k x^{2}", k * x**2 / 2),
    (r"\dot{x}_M", d(x)),
    (r"\dot{x_M}", d(x)),
    (r"\dot x", d(x)),
    (r"\ddot{x}", d(x, 2)),
    (r"\dddot x", d(x, 3)),
    (r"\dot{x}'", d(x, 2)),
    (r"M\ddot{x} + b\dot{x} + kx = F", M * d(x, 2) + b * d(x) + k * x - F),
    (r"b_1 v", b1 * v),
    (r"T_{b1} \omega", T_b1 * omega),
    (r"\dot{\Omega}_J + \Omega_J", d(W) + W),
    (r"\dot\Omega_J + \ddot \Omega_J", d(W) + d(W, 2)),
    (r"\frac\omega 2 x", omega * x / 2),
    (r"M \cdot v' = F \times 2", M * d(v) - 2 * F),
    (r"M\,\dot{v} \; = \! F", M * d(v) - F),
    (r"\left[ b + k \right] x", (b + k) * x),
    (r"\sin(\omega t) F", sympy.sin(omega * t) * F),
    ("F = 10*Heaviside(t)", F - 10 * sympy.Heaviside(t)),
    ("v_M' = 3*pi", d(v) - 3 * sympy.pi),
])
def test_ode_notations(text, expected):
    assert ode(text) == expected


def test_ode_without_equals_is_zero_form():
    assert ode("b*x - F") == b * x - F


def test_aliases_needed_for_short_names():
    with pytest.raises(ExpressionError, match="unknown name 'x'"):
        parse_ode("x' = F", SYMBOLS, FUNCTIONS)
    assert parse_ode("x' = F", SYMBOLS, FUNCTIONS, aliases={"x": "x_M"}) == d(x) - F


def test_functions_win_over_symbols():
    Fs = sympy.Symbol("F")
    assert parse_ode("v' = F", {"F": Fs}, ["v", "F"]) == d(sympy.Function("v")(t)) - F


def test_declared_d_still_reads_leibniz():
    dd = sympy.Symbol("d")
    assert parse_ode("d*v_M + dv_M/dt", {"d": dd}, ["v_M"]) == dd * v + d(v)


@pytest.mark.parametrize("text, match", [
    ("v_M' = = F", "one '='"), ("= F", "empty"), ("v_M(0)", r"write v_M or v_M\(t\)"),
    ("b'", "not a function of time"), ("'v_M", "prime"), ("d^2 v_M/dt", "orders differ"),
    ("diff(v_M, b)", "with respect to t"), ("d/dt", "d/dt must be followed"),
    ("d/dt b", "d/dt must be followed"), ("d/dt (v_M*F)", "cannot differentiate"),
    (r"\foo x", "unknown LaTeX"), (r"\frac{1}", "needs an argument"), (r"\dot{}", "one variable"),
    ("_x", "'_'"), ("x[0]", "unexpected"), ("v_M'''''''''''", "too high"),
    ("diff(diff(v_M, t, 10), t, 10)", "too high"), ("q", "unknown name 'q'"),
    ("2 3", "invalid syntax"), ("{b", "invalid syntax"),
])
def test_ode_errors(text, match):
    with pytest.raises(ExpressionError, match=match):
        ode(text)


def test_ode_where():
    with pytest.raises(ExpressionError) as info:
        ode("v_M' +", where={"key": "--ode"})
    assert info.value.key == "--ode" and "invalid syntax" in str(info.value)


# --- linear terms --------------------------------------------------------------

def test_linear_terms_first_order():
    terms = linear_terms(ode("5 v' + 2 v = F"), FUNCTIONS)
    assert terms == {("v_M", 0): 2, ("v_M", 1): 5, ("F", 0): -1, (None, 0): 0}
    assert list(terms) == [("v_M", 0), ("v_M", 1), ("F", 0), (None, 0)]


def test_linear_terms_symbolic_and_remainder():
    terms = linear_terms(ode("M x'' + b x' + k (x - 1) = F' + 10"), ["x_M", "F"])
    assert terms == {("x_M", 0): k, ("x_M", 1): b, ("x_M", 2): M,
                     ("F", 1): -1, (None, 0): -k - 10}


def test_linear_terms_collects_repeated_terms():
    terms = linear_terms(ode("b*(x + v) + k*(x - 2*v)"), FUNCTIONS)
    assert terms[("x_M", 0)] == b + k and terms[("v_M", 0)] == b - 2 * k


def test_linear_terms_expanded_products():
    terms = linear_terms(ode("b*(x + 1)^2 - b*x^2"), FUNCTIONS)
    assert sympy.expand(terms[("x_M", 0)]) == 2 * b and terms[(None, 0)] == b


@pytest.mark.parametrize("text", ["v*v'", "sin(v)", "v^2", "1/v", "exp(x)", "Abs(v)",
                                  "(x + v)^2", "x*F"])
def test_linear_terms_refuses_nonlinear(text):
    with pytest.raises(ExpressionError, match="not linear"):
        linear_terms(ode(text), FUNCTIONS)


def test_linear_terms_refuses_other_arguments():
    f = sympy.Function("x_M")
    with pytest.raises(ExpressionError, match="function of t"):
        linear_terms(f(2 * t) + f(t), ["x_M"])


# --- safety --------------------------------------------------------------------

INJECTIONS = [
    "__import__('os').system('x')", "__import__(\"os\").system(\"x\")",
    "().__class__.__bases__", "().__class__.__bases__[0].__subclasses__()",
    "lambda: 1", "lambda x: x", "[x for x in y]", "{x for x in y}", "(x for x in y)",
    "open('f')", "open(\"f\")", "eval('1')", "exec('1')", "compile('1','f','eval')",
    "getattr(b, 'x')", "a.b", "b.real", "x[0]", "b[0]", 'f"{x}"', "f'{b}'", "'s'", '"s"',
    "b if k else M", "b and k", "not b", "b == k", "x := 1", "*b", "sin(*b)", "sin(x=1)",
    "__builtins__", "_b", "globals()", "sympify('1')", "S('1')", "Symbol('x')",
    "b; import os", "\\input{/etc/passwd}", "1j", "b\x00", "os.system('x')",
]




@pytest.mark.parametrize("text", INJECTIONS)
def test_injections_refused(text, trap):
    symbols = {"b": b, "k": k, "M": M}
    with pytest.raises(ExpressionError):
        trap(parse_expression, text, symbols)
    with pytest.raises(ExpressionError):
        trap(parse_ode, text, symbols, ["x_M"], aliases={"x": "x_M"})
    assert trap.calls == []


def test_normal_parsing_runs_with_trap(trap):
    assert trap(parse_expression, "2*b", SYMBOLS) == 2 * b
    assert trap(ode, r"M\ddot{x} = F") == M * d(x, 2) - F
    assert trap.calls == []


def test_source_never_evaluates():
    source = Path(exprparse.__file__).read_text()
    tree = ast.parse(source)
    banned = {"eval", "exec", "compile", "sympify", "parse_expr", "__import__",
              "S", "getattr", "literal_eval"}
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            func = node.func
            if isinstance(func, ast.Name):
                name = func.id
            elif isinstance(func, ast.Attribute) and ast.unparse(func) != "re.compile":
                name = func.attr
            else:
                continue
            assert name not in banned, f"{name} called at line {node.lineno}"
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            assert all("parsing" not in a.name for a in node.names)


@pytest.mark.parametrize("text", [
    "9**9**9**9", "9^9^9^9", "2**(10**10)", "(2^1000)^1000", "10^1001", "b^100000",
    "1e999999999", "9" * 101, "(" * 60 + "1" + ")" * 60, "-" * 1900 + "1",
    "2**" * 300 + "2", "x" * 10000, "sin(" * 60 + "1" + ")" * 60,
    "(7^999 + 1)^(1/2)", "sqrt(7^999 + 1)", "d/dt (" * 30 + "x" + ")" * 30,
])
def test_limits_refused_fast(text):
    start = time.perf_counter()
    with pytest.raises(ExpressionError):
        parse_expression(text, SYMBOLS)
    with pytest.raises(ExpressionError):
        ode(text)
    assert time.perf_counter() - start < 1.0


def test_long_input_refused():
    with pytest.raises(ExpressionError, match="longer than"):
        parse_expression("b+" * 5000 + "b", SYMBOLS)


def test_long_flat_sums_accepted():
    assert parse_expression("+".join(["b"] * 600), SYMBOLS) == 600 * b
    assert ode(" + ".join(["x'"] * 300)) == 300 * d(x)


def test_large_but_allowed_numbers():
    assert parse_expression("2^1000", {}) == sympy.Integer(2) ** 1000
    assert parse_expression("b^1000", SYMBOLS) == b**1000


# --- fuzz ------------------------------------------------------------------------

FUZZ = settings(max_examples=200, deadline=None, database=None, derandomize=True,
                suppress_health_check=[HealthCheck.too_slow])
ALPHABET = "0123456789.+-*/^()=,' xvbMkdtFe_\\{}[]fracdotsinexp"


def _fuzz_one(text):
    for parse in (lambda s: parse_expression(s, SYMBOLS, allow_t=True), ode):
        try:
            result = parse(text)
        except ExpressionError:
            continue
        assert isinstance(result, sympy.Expr)
        try:
            linear_terms(result, FUNCTIONS)
        except ExpressionError:
            pass


@FUZZ
@given(st.text(max_size=60))
def test_fuzz_any_text(text):
    _fuzz_one(text)


@FUZZ
@given(st.text(alphabet=ALPHABET, max_size=60))
def test_fuzz_expression_like_text(text):
    _fuzz_one(text)
