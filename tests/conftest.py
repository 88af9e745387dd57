"""Shared, engine-independent helpers for the symdyn test-suite.

Nothing here imports symdyn internals.  Expected answers are written as
strings (or sympy expressions) in the problem's parameter names; every
comparison matches symbols BY NAME, so the engine is free to attach
assumptions (positive=True, ...) to its symbols.

Helpers
-------
parse(text)                      -> sympy expression; every identifier a plain Symbol
                                    (``E``, ``I``, ``S``, ``N``... included) except
                                    the functions/constants in FUNCTIONS
subs_by_name(expr, values)       -> expr with symbols replaced by name
expr_equal(a, b)                 -> identical as functions of the parameters
ode_equal(ode, lhs, rhs)         -> same input-output ODE up to a nonzero common factor
assert_ode(ode, lhs, rhs)        -> ode_equal or AssertionError with both ODEs shown
response_close(expr, f, times)   -> expr(t) ~ f(t) at the given times
assert_response(expr, f, times)  -> response_close or AssertionError with a table
value_at(expr, t)                -> complex value of expr at time t
char_poly_equal(A, poly)         -> det(sI - A) equals poly(s) up to a nonzero factor
coeffs(poly_text, var)           -> ascending coefficient list of a polynomial in var
solved(name)                     -> cached symdyn.solve(symdyn.load_problem(examples/name))
"""

from __future__ import annotations

import os

# One BLAS thread (before anything imports numpy): the tests' matrices are small, and
# OpenBLAS's threads on two shared cores made a scipy expm of an 8 x 8 matrix 300
# times slower (6 ms against 0.02 ms of CPU; measured for tests/fuzz).
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import ast  # noqa: E402
import builtins  # noqa: E402
import functools  # noqa: E402
import random  # noqa: E402
import re  # noqa: E402
import subprocess  # noqa: E402
from pathlib import Path
from typing import Callable, Iterable, Mapping, Sequence

import pytest
from hypothesis import settings
import sympy as sp
from sympy.parsing.sympy_parser import parse_expr, standard_transformations

ROOT = Path(__file__).resolve().parent.parent
# symdyn's cache of TeX outputs and derivations (symdyn/usercache.py) off for the suite,
# and for the commands it runs: every test sees TeX run and the engine derive (the
# cache's own tests turn it on in a folder of their own).
os.environ["SYMDYN_CACHE"] = "off"

# ``pytest --hypothesis-profile long`` (before a release): many more drawn
# examples for the property tests (tests/strategies.py), from random seeds.
settings.register_profile("long", max_examples=1000, deadline=None, derandomize=False,
                          print_blob=True)
# The default (CI) profile: every property test reproducible (derandomized: the same
# examples on every run and machine, no example database), no deadline (a drawn
# network's solve takes a second on a loaded machine); the fuzz tests (tests/fuzz) run a
# fixed number of examples each under it (tests/fuzz/networks.fuzz_examples).
settings.register_profile("ci", deadline=None, derandomize=True, database=None, print_blob=True)
settings.load_profile("ci")
EXAMPLES = ROOT / "examples"
def _is_nonlinear(path):
    """Whether a problem file has a nonlinear law or dry friction (such as the
    pendulum of examples/routes/, solved by the energy method)."""
    import tomllib
    data = tomllib.loads(path.read_text(encoding="utf-8"))
    return any("law" in el or "friction" in str(el.get("kind", ""))
               for el in data.get("element", []))


#: every valid linear shipped example (examples/<folder>/<name>.toml; not invalid/, not an
#: index; examples/nonlinear/ and a nonlinear problem elsewhere are tested by tests/nonlinear
#: and tests/test_examples.py; examples/course/ is a roster, answers and a rubric)
EXAMPLE_FILES = sorted(p for p in EXAMPLES.glob("*/*.toml")
                       if p.parent.name not in ("invalid", "nonlinear", "course")
                       and p.name != "index.toml" and not _is_nonlinear(p))
#: their names as the tests write them: "<folder>/<name>"
EXAMPLE_NAMES = [p.relative_to(EXAMPLES).with_suffix("").as_posix() for p in EXAMPLE_FILES]

# Names that keep their mathematical meaning in expected-answer strings.
# Everything else (E, I, S, N, Q, beta, gamma, lambda, ...) is a plain Symbol.
FUNCTIONS = {
    "exp": sp.exp, "sin": sp.sin, "cos": sp.cos, "sinh": sp.sinh, "cosh": sp.cosh,
    "sqrt": sp.sqrt, "log": sp.log, "pi": sp.pi, "Heaviside": sp.Heaviside,
    "atan": sp.atan, "atan2": sp.atan2,     # a sinusoid's phase (a steady state's)
    "DiracDelta": sp.DiracDelta,
}

_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_GLOBALS: dict = {}
exec("from sympy import *", _GLOBALS)  # noqa: S102 - only numbers/Symbol/Integer are produced
_GLOBALS.update(FUNCTIONS)


def parse(text) -> sp.Expr:
    """Parse an expected-answer string with every declared-looking name a plain Symbol."""
    if isinstance(text, sp.Basic):
        return text
    if isinstance(text, (int, float)):
        return sp.nsimplify(text) if isinstance(text, float) else sp.Integer(text)
    text = str(text).replace("^", "**")
    local = {name: sp.Symbol(name) for name in _IDENT.findall(text) if name not in FUNCTIONS}
    return parse_expr(text, local_dict=local, global_dict=_GLOBALS,
                      transformations=standard_transformations)


def _as_expr(x) -> sp.Expr:
    return parse(x) if isinstance(x, str) else sp.sympify(x)


def subs_by_name(expr, values: Mapping[str, object]):
    """Replace every free symbol whose NAME is in ``values``."""
    expr = _as_expr(expr)
    rep = {s: sp.sympify(values[s.name]) for s in expr.free_symbols if s.name in values}
    return expr.xreplace(rep) if rep else expr


def _names(exprs: Iterable) -> set[str]:
    out: set[str] = set()
    for e in exprs:
        out |= {s.name for s in _as_expr(e).free_symbols}
    return out


def _random_points(names: Iterable[str], n: int, seed: int = 352) -> list[dict]:
    """Exact positive rational sample points (well away from 0 and from each other)."""
    rng = random.Random(seed)
    names = sorted(set(names))
    return [{nm: sp.Rational(rng.randint(7, 97), rng.randint(3, 13)) for nm in names}
            for _ in range(n)]


def _num(expr) -> complex:
    return complex(sp.N(expr, 30))


def expr_equal(a, b, *, points: int = 3, tol: float = 1e-10, exclude: Sequence[str] = ()) -> bool:
    """True when a and b agree at random positive values of every parameter (by name)."""
    a, b = _as_expr(a), _as_expr(b)
    names = _names([a, b]) - set(exclude)
    for pt in _random_points(names, points):
        x, y = _num(subs_by_name(a, pt)), _num(subs_by_name(b, pt))
        if abs(x - y) > tol * max(1.0, abs(x), abs(y)):
            return False
    return True


def _proportional(u: Sequence[complex], v: Sequence[complex], tol: float) -> bool:
    """u = c v for some nonzero c (numeric vectors of equal length)."""
    k = max(range(len(v)), key=lambda i: abs(v[i]))
    if abs(v[k]) == 0:
        return all(abs(x) == 0 for x in u)
    c = u[k] / v[k]
    scale = max(abs(x) for x in u) or 1.0
    if abs(c) * max(abs(x) for x in v) < 1e-12 * scale or abs(c) == 0:
        return False
    return all(abs(u[i] - c * v[i]) <= tol * scale for i in range(len(u)))


def _ode_parts(ode):
    if isinstance(ode, Mapping):           # JSON form {"lhs": [...], "rhs": {...}}
        lhs, rhs = ode["lhs"], ode["rhs"]
    else:                                   # symdyn ODE object
        lhs, rhs = ode.lhs, ode.rhs
    return ([_as_expr(c) for c in lhs],
            {str(k): [_as_expr(c) for c in v] for k, v in dict(rhs).items()})


def _stack(lhs, rhs, n_l, n_r, keys):
    vec = list(lhs) + [sp.Integer(0)] * (n_l - len(lhs))
    for k in keys:
        c = list(rhs.get(k, []))
        vec += c + [sp.Integer(0)] * (n_r[k] - len(c))
    return vec


def ode_equal(ode, lhs: Sequence, rhs: Mapping[str, Sequence], *, points: int = 3,
              tol: float = 1e-9) -> bool:
    """Is ``ode`` the ODE  sum_k lhs[k] y^(k) = sum_S sum_k rhs[S][k] u_S^(k)  up to a
    nonzero common factor (which may depend on the parameters)?

    lhs/rhs entries are strings in parameter names (or sympy expressions); missing
    trailing coefficients and missing sources count as zero.
    """
    g_l, g_r = _ode_parts(ode)
    e_l = [_as_expr(c) for c in lhs]
    e_r = {str(k): [_as_expr(c) for c in v] for k, v in rhs.items()}
    keys = sorted(set(g_r) | set(e_r))
    n_l = max(len(g_l), len(e_l))
    n_r = {k: max(len(g_r.get(k, [])), len(e_r.get(k, []))) for k in keys}
    g = _stack(g_l, g_r, n_l, n_r, keys)
    e = _stack(e_l, e_r, n_l, n_r, keys)
    names = _names(g + e) - {"t"}
    for pt in _random_points(names, points):
        gn = [_num(subs_by_name(x, pt)) for x in g]
        en = [_num(subs_by_name(x, pt)) for x in e]
        if not _proportional(gn, en, tol):
            return False
    return True


def format_ode(lhs, rhs) -> str:
    return f"lhs={[str(c) for c in lhs]}, rhs={{{', '.join(f'{k}: {[str(c) for c in v]}' for k, v in rhs.items())}}}"


def assert_ode(ode, lhs, rhs, **kw) -> None:
    if not ode_equal(ode, lhs, rhs, **kw):
        g_l, g_r = _ode_parts(ode)
        raise AssertionError("ODE differs (beyond a common factor)\n"
                             f"  engine:   {format_ode(g_l, g_r)}\n"
                             f"  expected: {format_ode(lhs, rhs)}")


def value_at(expr, t: float, values: Mapping[str, object] | None = None) -> complex:
    expr = _as_expr(expr)
    if values:
        expr = subs_by_name(expr, values)
    rep = {s: sp.Float(t, 30) for s in expr.free_symbols if s.name == "t"}
    return _num(expr.xreplace(rep))


def response_close(expr, expected: Callable[[float], complex], times: Iterable[float], *,
                   values: Mapping[str, object] | None = None, rtol: float = 1e-6,
                   atol: float = 1e-8) -> bool:
    """expr (a sympy expression in a symbol named t, or a string) agrees with the
    callable ``expected`` at every time; ``values`` substitutes parameters by name
    first (for symbolic responses). The imaginary part must vanish."""
    if expr is None:
        return False
    for tv in times:
        got = value_at(expr, tv, values)
        want = complex(expected(tv))
        if abs(got.imag) > atol + rtol * abs(got):
            return False
        if abs(got - want) > atol + rtol * abs(want):
            return False
    return True


def assert_response(expr, expected, times, **kw) -> None:
    assert expr is not None, "no response was produced"
    if not response_close(expr, expected, times, **kw):
        rows = "\n".join(f"  t={tv:<10g} engine={value_at(expr, tv, kw.get('values'))!s:<40} "
                         f"expected={complex(expected(tv))}" for tv in times)
        raise AssertionError(f"response differs: {expr}\n{rows}")


def coeffs(poly, var: str = "s") -> list[sp.Expr]:
    """Ascending coefficients of a polynomial (string or expression) in ``var``."""
    p = _as_expr(poly)
    v = next((x for x in p.free_symbols if x.name == var), sp.Symbol(var))
    return sp.Poly(sp.expand(p), v).all_coeffs()[::-1]


def char_poly_equal(A, poly, var: str = "s", *, points: int = 3, tol: float = 1e-9) -> bool:
    """det(s I - A) equals ``poly`` (in ``var``) up to a nonzero factor, at random
    positive values of the parameters (matched by name)."""
    A = sp.Matrix(A).applyfunc(_as_expr)
    p = _as_expr(poly)
    names = (_names(list(A)) | _names([p])) - {var}
    s = sp.Symbol("s_charpoly")
    for pt in _random_points(names, points):
        An = A.applyfunc(lambda x: subs_by_name(x, pt))
        got = sp.Poly((s * sp.eye(A.shape[0]) - An).det(method="berkowitz"), s).all_coeffs()
        want_expr = subs_by_name(p, {**pt, var: s})
        want = sp.Poly(sp.expand(want_expr), s).all_coeffs()
        if len(got) != len(want):
            return False
        if not _proportional([_num(c) for c in got], [_num(c) for c in want], tol):
            return False
    return True


@functools.lru_cache(maxsize=None)
def solved(name: str):
    """Load and solve examples/<name> once per test session."""
    import symdyn
    return symdyn.solve(symdyn.load_problem(str(EXAMPLES / name)))


@pytest.fixture
def examples_dir() -> Path:
    return EXAMPLES


# -- a trap on every way of running code (injection tests) --------------------

class Trap:
    """Make every way of running code fail the test while parsing or checking."""

    def __init__(self, monkeypatch):
        self.monkeypatch, self.calls = monkeypatch, []

    def boom(self, *args, **kwargs):
        self.calls.append(args)
        raise AssertionError("must not be called")

    def only_ast(self, source, filename, mode, flags=0, *args, **kwargs):
        if not flags & ast.PyCF_ONLY_AST:      # ast.parse may compile to a tree only
            self.boom(source)
        return REAL_COMPILE(source, filename, mode, flags, *args, **kwargs)

    def __call__(self, func, *args, **kwargs):
        with self.monkeypatch.context() as mp:
            for owner, name in [(os, "system"), (os, "popen"), (subprocess, "Popen"),
                                (builtins, "open"), (builtins, "eval"), (builtins, "exec"),
                                (sp, "sympify")]:
                mp.setattr(owner, name, self.boom)
            mp.setattr(builtins, "compile", self.only_ast)
            return func(*args, **kwargs)


REAL_COMPILE = builtins.compile


@pytest.fixture
def trap(monkeypatch):
    """Call ``trap(func, *args)``: any eval, exec, compile (but to a tree),
    sympify, open, os.system or subprocess during the call fails the test."""
    return Trap(monkeypatch)
