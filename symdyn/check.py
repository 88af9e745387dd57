"""Checking a hand-derived ODE or response against the right one (DESIGN §3).

:func:`check_ode` reads a student's ODE with the safe parser, splits it into
the coefficients of the output, its derivatives and the inputs, and compares
them with the engine's ODE up to a nonzero factor.  The student may write the
problem's symbols, its numbers, or a mix: a parameter the student never
writes takes its value in the right ODE before comparing.  An explicit
right-hand side (``= 10`` for a step ``F`` of 10, ``20*DiracDelta(t)``) is
read back as a combination of the inputs and their derivatives, the inputs
taken as distributions from t = 0-.  :func:`check_response` compares a
hand-solved y(t) with the engine's at sample times t > 0.

Each difference is a :class:`Finding` with a ``kind`` (one of
:data:`FINDING_KINDS`), the ``term`` it is about, ``expected`` and ``given``
strings and a ``message`` for the student.

>>> from symdyn.problem import problem_from_dict
>>> p = problem_from_dict({"parameters": {"M": 5, "b": 2, "F": 10}, "element": [
...     {"kind": "force_source", "name": "F", "nodes": ["g", "1"], "input": "step"},
...     {"kind": "mass", "name": "M", "nodes": ["1"]},
...     {"kind": "damper", "name": "b", "nodes": ["1", "g"]}]})
>>> check_ode(p, "v_M", "5 dv_M/dt + 2 v_M = 10").text()
'correct'
>>> print(check_ode(p, "v_M", "M v_M' - b v_M = F").text())
incorrect: 1 issue with your ODE for v_M
- The term in v_M has the wrong sign: it should be +b*v_M. [sign]
"""

from __future__ import annotations

import difflib
import math
import random
from dataclasses import dataclass, field

import sympy

from .analysis import analyze
from .elements import Passive
from .errors import ExpressionError, ProblemError, SolveError, SymdynError
from .exprparse import (KNOWN_FUNCTIONS, TIME, UnknownNameError, linear_terms,
                        parse_expression, parse_ode)
from .problem import output_names
from .response import exp_poly_terms
from .solution import solve

__all__ = ["Finding", "Verdict", "check_ode", "check_response", "FINDING_KINDS",
           "RESPONSE_TOLERANCE"]

t = TIME
#: Every finding kind, in words.
FINDING_KINDS = {
    "order": "the ODE has the wrong order",
    "missing_term": "a term of the right ODE is missing",
    "extra_term": "a term is there that the right ODE does not have",
    "coefficient": "a coefficient is wrong",
    "sign": "a term has the wrong sign",
    "input_derivative_missing": "a derivative of an input is missing on the right-hand side",
    "forcing": "the right-hand side is not the right function of time",
    "unknown_name": "a name the problem does not use",
    "not_linear": "the equation is not linear",
    "wrong_output": "the equation is for another variable",
    "initial_value": "the response starts at the wrong value",
    "initial_slope": "the response starts with the wrong slope",
    "final_value": "the response settles at the wrong value",
    "time_constant": "the response has the wrong exponentials (time constants, frequencies)",
    "value": "the response has wrong values",
    "symbolic": "right with the problem's numbers, wrong as a formula in its symbols",
}
#: Relative tolerance of a response's values (hand-rounded decimals pass).
RESPONSE_TOLERANCE = 1e-3
_MAX_UNKNOWN = 20


@dataclass(frozen=True)
class Finding:
    """One difference from the right answer."""

    kind: str
    message: str
    term: str | None = None
    expected: str | None = None
    given: str | None = None

    def as_dict(self):
        return {"kind": self.kind, "term": self.term, "expected": self.expected,
                "given": self.given, "message": self.message}


@dataclass(frozen=True)
class Verdict:
    """Whether a hand-derived ODE (``checked="ode"``) or response is right;
    ``scale`` is the factor of the student's ODE over the right one."""

    output: str
    checked: str
    findings: tuple = ()
    scale: str | None = None
    correct: bool = field(init=False)

    def __post_init__(self):
        object.__setattr__(self, "findings", tuple(self.findings))
        object.__setattr__(self, "correct", not self.findings)

    def text(self):
        """``correct``, or ``incorrect: ...`` and one line per finding."""
        if self.correct:
            return "correct"
        n, what = len(self.findings), "ODE" if self.checked == "ode" else "response"
        lines = [f"incorrect: {n} issue{'s' * (n > 1)} with your {what} for {self.output}"]
        return "\n".join(lines + [f"- {f.message} [{f.kind}]" for f in self.findings])

    def as_dict(self):
        return {"correct": self.correct, "output": self.output, "checked": self.checked,
                "scale": self.scale, "findings": [f.as_dict() for f in self.findings]}


# --- names ------------------------------------------------------------------------

@dataclass
class _Vocabulary:
    """The names a student may write for one problem and output."""

    output: str
    symbols: dict       # parameters and element names
    functions: list     # the output first, every other variable, the inputs
    inputs: list
    aliases: dict       # short names: x for x_M, y for the output, u for the input
    definitions: dict   # element symbol -> its value (M -> 5 when M is no parameter)


def _vocabulary(problem, output):
    names = output_names(problem.elements)
    if output not in names:
        raise ProblemError(f"the output {output!r} is not a variable of the problem",
                           file=problem.file, key="--output",
                           hint=f"its variables are {', '.join(names)}")
    inputs = [s.name for s in problem.sources]
    functions = list(dict.fromkeys([output, *names, *inputs]))
    taken = set(functions) | set(problem.symbols)
    aliases, definitions = {}, {}
    for el in problem.elements:
        own = [] if el.is_two_port else [v for v in names if v.endswith(f"_{el.name}")]
        for v in own if output in own else ():
            if v[:-len(el.name) - 1] not in taken:
                aliases.setdefault(v[:-len(el.name) - 1], v)
        sym = problem.symbols.get(el.name)
        if (isinstance(el, Passive) and sym is not None and el.name not in problem.values
                and el.value is not None and el.value != sym):
            definitions[sym] = el.value
    for short, target in (("y", output), ("u", inputs[0] if len(inputs) == 1 else None)):
        if target and short not in taken:
            aliases[short] = target
    return _Vocabulary(output, dict(problem.symbols), functions, inputs, aliases, definitions)


def _unknown_findings(unknown, vocab):
    own = [f"{a} for {v}" for a, v in vocab.aliases.items()]
    listing = (f"parameters and elements {', '.join(vocab.symbols) or '(none)'}; the output "
               f"{vocab.output}; inputs {', '.join(vocab.inputs) or '(none)'}"
               + (f"; short names {', '.join(own)}" if own else "") + "; and t")
    everything = [*vocab.symbols, *vocab.functions, *vocab.aliases]
    out = []
    for name in unknown:
        near = [n for n in everything if n.lower() == name.lower()]
        near = near or difflib.get_close_matches(name, everything, n=1, cutoff=0.7)
        hint = f" Did you mean {near[0]}?" if near else ""
        out.append(Finding("unknown_name", f"{name!r} is not a name in this problem.{hint} "
                           f"The names you can use: {listing}.", term=name, given=name))
    return out


def _read(parse):
    """``parse(unknown)`` again with each unknown name it meets added to the
    list ``unknown``, to collect them all; a text that is still unreadable
    raises its first error."""
    unknown, first = [], None
    for _ in range(_MAX_UNKNOWN):
        try:
            return parse(list(unknown)), unknown
        except UnknownNameError as exc:
            first = first or exc
            if exc.name in unknown:
                raise first from None
            unknown.append(exc.name)
        except ExpressionError:
            if first is not None:
                raise first from None
            raise
    raise first


# --- comparing coefficients and right-hand sides ------------------------------------

def _number(x):
    return complex(sympy.N(x, 30))


def _expr(x):
    """A sympy number or expression (never from text)."""
    return sympy.Integer(x) if isinstance(x, int) else x


def _same(a, b, rtol=1e-12, sampler=None):
    """``a == b`` at three sets of values of their symbols (exactly, where
    a set of values hits a pole)."""
    a, b = _expr(a), _expr(b)
    d = a - b
    if d == 0:
        return True
    rng = random.Random(1)
    syms = sorted(d.free_symbols, key=str)
    for _ in range(3 if syms else 1):
        vals = sampler() if sampler else {s: sympy.Rational(rng.randint(50, 300), 100)
                                          for s in syms}
        try:
            dv, av, bv = (abs(_number(x.xreplace(vals))) for x in (d, a, b))
        except (TypeError, ValueError, ZeroDivisionError):
            break
        if not all(map(math.isfinite, (dv, av, bv))):
            break
        if not dv <= rtol * max(av, bv):
            return False
    else:
        return True
    try:
        return sympy.cancel(sympy.together(sympy.expand(d))) == 0
    except (sympy.PolynomialError, TypeError, ValueError):
        return False


def _term(name, k):
    if k == 0:
        return name
    return f"d{name}/dt" if k == 1 else f"d^{k}{name}/dt^{k}"


def _show(c, key):
    """``c`` times the term ``key``, as a student writes it."""
    c, tail = sympy.factor_terms(c), _term(*key)
    if c in (1, -1):
        return f"{'-' * (c == -1)}{tail}"
    return f"({c})*{tail}" if c.is_Add else f"{c}*{tail}"


def _input_derivatives(src, order, subs):
    """``[(smooth part, {j: coefficient of δ^(j)})]`` of the k-th derivative of
    the source's input, k = 0..order, as a distribution from t = 0-."""
    inp = src.input
    if inp.shape == "constant":
        return [(_expr(inp.amplitude).xreplace(subs), {})] + [(sympy.S.Zero, {})] * order
    s, a = (_expr(x).xreplace(subs) for x in (inp.smooth_part(), inp.impulse_area()))
    out = []
    for k in range(order + 1):
        imp = {j: sympy.diff(s, t, k - 1 - j).subs(t, 0) for j in range(k)}
        imp[k] = a
        out.append((sympy.diff(s, t, k), {j: c for j, c in imp.items() if c != 0}))
    return out


def _distribution(f):
    """An explicit right-hand side as (smooth part for t > 0, impulses), or None."""
    smooth, imp = [], {}
    for term in sympy.Add.make_args(sympy.expand(f)):
        deltas = [x for x in sympy.Mul.make_args(term) if isinstance(x, sympy.DiracDelta)]
        if not deltas:
            smooth.append(term)
            continue
        g = term / deltas[0]
        if len(deltas) > 1 or deltas[0].args[0] != t or g.has(sympy.DiracDelta, sympy.Heaviside):
            return None
        j = int(deltas[0].args[1]) if len(deltas[0].args) > 1 else 0
        for i in range(j + 1):       # g δ^(j) = sum (-1)^i C(j, i) g^(i)(0) δ^(j-i)
            c = (-1) ** i * sympy.binomial(j, i) * sympy.diff(g, t, i).subs(t, 0)
            imp[j - i] = imp.get(j - i, 0) + c
    s = sympy.Add(*smooth).xreplace({sympy.Heaviside(t): sympy.S.One})
    if s.has(sympy.Heaviside, sympy.DiracDelta):
        return None
    return s, {j: c for j, c in imp.items() if c != 0}


def _combine(parts, coeffs):
    """``sum coeffs * parts`` of distributions."""
    imp = {}
    for c, (_, i) in zip(coeffs, parts):
        for j, v in i.items():
            imp[j] = imp.get(j, 0) + c * v
    return sympy.Add(*[c * s for c, (s, _) in zip(coeffs, parts)]), imp


def _as_expr(dist):
    return sympy.expand(dist[0]) + sympy.Add(*[
        c * (sympy.DiracDelta(t, j) if j else sympy.DiracDelta(t)) for j, c in dist[1].items()])


def _lift(f, basis):
    """Read the explicit right-hand side ``f`` as ``sum c[key] * basis[key]``:
    ``{key: c}``, or None when it is no such combination (or not one only)."""
    target = _distribution(f)
    if target is None or not basis:
        return None
    keys = list(basis)
    cs = sympy.symbols(f"c0:{len(keys)}", cls=sympy.Dummy)
    smooth, imp = _combine([basis[k] for k in keys], cs)
    eqs = [target[1].get(j, 0) - imp.get(j, 0) for j in set(imp) | set(target[1])]
    try:
        for p in exp_poly_terms(sympy.expand(target[0] - smooth)).values():
            eqs += sympy.Poly(p, t).coeffs()
    except (SolveError, sympy.PolynomialError):
        return None
    sol = sympy.linsolve(eqs, cs)
    if not sol or any(v.has(*cs) for v in next(iter(sol))):
        return None
    return {k: v for k, v in zip(keys, next(iter(sol))) if v != 0}


def _scale(G, X, keys):
    """The factor with ``G = scale * X`` on most terms (on ties 1, else the
    one from the highest derivative of the output)."""
    best, score = sympy.S.One, (-1, False)
    for key in keys:
        if G.get(key) and X.get(key):
            lam = sympy.cancel(G[key] / X[key])
            n = sum(1 for k in keys if G.get(k) and X.get(k) and _same(G[k], lam * X[k]))
            if (n, lam == 1) > score:
                best, score = lam, (n, lam == 1)
    return best


def _negative(x, subs):
    try:
        return _number(x.xreplace(subs).xreplace({s: 1 for s in x.free_symbols})).real < 0
    except (TypeError, ValueError):
        return False


# --- the ODE ------------------------------------------------------------------------

def check_ode(problem, output, text):
    """Check a hand-derived input-output ODE for ``output``.

    Parameters
    ----------
    problem : Problem
    output : str
        The variable the ODE is for, e.g. ``"v_M"``.
    text : str
        The ODE in any notation :func:`~symdyn.exprparse.parse_ode` reads;
        ``x``, ``v``, ``F`` stand for the variables of the output's element,
        ``y`` for the output and ``u`` for a single input.

    Returns
    -------
    Verdict

    Raises
    ------
    ExpressionError
        When the text cannot be read (an unknown name is a finding instead).
    ProblemError
        When ``output`` is no variable of the problem.
    """
    vocab = _vocabulary(problem, output)
    expr, unknown = _read(lambda extra: parse_ode(
        text, vocab.symbols, vocab.functions + extra, aliases=vocab.aliases, where="the ODE"))
    if unknown:
        return Verdict(output, "ode", _unknown_findings(unknown, vocab))
    expr = expr.xreplace(vocab.definitions)
    try:
        terms = linear_terms(expr, vocab.functions)
    except ExpressionError:
        return Verdict(output, "ode", [Finding(
            "not_linear", f"Your equation is not linear: in an ODE of a lumped linear system, "
            f"{output}, its derivatives and the inputs are each multiplied by a constant and "
            "added, never multiplied together or put inside a function.")])
    return _compare_ode(problem, vocab, terms, expr)


def _compare_ode(problem, vocab, terms, expr):
    output = vocab.output
    ode = analyze(problem, outputs=[output]).output(output).ode
    rest = -terms.get((None, 0), sympy.S.Zero)     # an explicit right-hand side
    G, others = {}, []          # the student's terms: output on the left, inputs on the right
    for (name, k), c in terms.items():
        if name == output or name in vocab.inputs:
            G[(name, k)] = c if name == output else -c
        elif name is not None and name not in others:
            others.append(name)
    for src in problem.sources:     # "F sin(w t)": there F is the amplitude, not F(t)
        if G.get((src.name, 0), sympy.S.Zero).has(t):
            rest += G.pop((src.name, 0)) * src.input.amplitude
    verdict = lambda fs, scale=None: Verdict(output, "ode", fs, scale)  # noqa: E731
    findings = [Finding("coefficient", f"The coefficient of {_term(*key)} depends on t; the "
                        "coefficients of a lumped linear system are constants.",
                        term=_term(*key), given=str(c)) for key, c in G.items() if c.has(t)]
    if findings:
        return verdict(findings)
    if not any(name == output for name, _ in G):
        return verdict(_wrong_output(problem, vocab, terms, expr, others))
    findings = [Finding("extra_term", f"Your ODE still contains {name}: eliminate it, so "
                        f"that only {output}, its derivatives and the inputs remain.",
                        term=name, given=name) for name in others]
    # the right ODE, with the values of the parameters the student did not write
    subs = {s: v for s, v in problem.substitutions.items() if s not in expr.free_symbols}
    X_sym = {(output, k): c for k, c in enumerate(ode.lhs) if c != 0}
    X_sym.update({(u, k): c for u, cs in ode.rhs.items() for k, c in enumerate(cs) if c != 0})
    X = {k: sympy.expand(c.xreplace(subs)) for k, c in X_sym.items()}
    explicit, basis = set(), {}
    if rest != 0:
        top = max(k for _, k in [*X, *G]) + 1
        for src in problem.sources:
            for k, part in enumerate(_input_derivatives(src, top, subs)):
                basis[(src.name, k)] = part
        lifted = _lift(rest.xreplace(subs), basis)
        if lifted is None:      # compare the whole right-hand side instead
            findings += _forcing(rest, G, X, _scale(G, X, _keys(G, X, vocab)), basis)
            G, X = ({k: c for k, c in d.items() if k[0] == output} for d in (G, X))
        for key, c in (lifted or {}).items():
            G[key] = G.get(key, 0) + c
            explicit.add(key)
    keys = _keys(G, X, vocab)
    lam = _scale(G, X, keys)
    flipped = _negative(lam, problem.substitutions)
    if flipped:
        lam, G = -lam, {k: -c for k, c in G.items()}
    context = _Context(problem, vocab, X_sym, lam, explicit, basis, flipped)
    findings += _shifted(G, X, output) or _term_findings(G, X, keys, context)
    return verdict(findings, None if lam == 1 else str(lam))


@dataclass
class _Context:
    """What the term findings need besides the coefficients."""

    problem: object
    vocab: _Vocabulary
    X_sym: dict         # the right coefficients in symbols
    lam: sympy.Expr     # the student's scale
    explicit: set       # input terms read from an explicit right-hand side
    basis: dict         # (input, k) -> its k-th derivative as a distribution
    flipped: bool       # the student wrote the output's terms on the right


def _keys(G, X, vocab):
    order = {name: i for i, name in enumerate(vocab.functions)}
    return sorted(set(G) | set(X), key=lambda k: (
        k[0] != vocab.output, -k[1] if k[0] == vocab.output else 0, order[k[0]], k[1]))


def _order(d, output):
    return max((k for name, k in d if name == output), default=0)


def _shifted(G, X, output):
    """An order finding when the student's ODE is the right one differentiated."""
    for m in (1, 2, -1, -2):
        Xm = {(n, k + m): c for (n, k), c in X.items()}
        keys = set(G) | set(Xm)
        ref = next((k for k in keys if G.get(k) and Xm.get(k)), None)
        if any(k < 0 for _, k in Xm) or ref is None:
            continue
        lm = sympy.cancel(G[ref] / Xm[ref])
        if all(_same(G.get(k, 0), lm * Xm.get(k, 0)) for k in keys):
            n = _order(X, output)
            how = "differentiated" if m > 0 else "integrated"
            return [Finding("order", f"Your ODE is the right one {how} {abs(m)} time"
                            f"{'s' * (abs(m) > 1)}: it is of order {n + m} in {output}, the "
                            f"right one is of order {n}. Do not differentiate or integrate both "
                            "sides: the lowest-order ODE is the answer.",
                            term=_term(output, n + m), expected=str(n), given=str(n + m))]
    return []


def _term_findings(G, X, keys, cx):
    output, lam, values = cx.vocab.output, cx.lam, cx.problem.substitutions
    findings = []
    n, n_given = _order(X, output), _order(G, output)
    if n != n_given:
        findings.append(Finding(
            "order", f"Your ODE is of order {n_given} in {output}; the right one is of order "
            f"{n} (its highest derivative is {_term(output, n)}).",
            term=_term(output, n), expected=str(n), given=str(n_given)))
    notes = ([f"with {output} and its derivatives on the left, the inputs on the right"]
             * cx.flipped + [f"at your scale: your ODE is the right one times {lam}"] * (lam != 1))
    note = f" ({'; '.join(notes)})" if notes else ""
    for key in keys:
        g, x = sympy.expand(G.get(key, 0)), sympy.expand(lam * X.get(key, 0))
        if (g == 0 and x == 0) or _same(g, x):
            continue
        (name, k), term = key, _term(*key)
        formula = sympy.factor_terms(sympy.cancel(lam * cx.X_sym.get(key, 0)))
        should = _show(x, key) + ("" if _same(formula, x) else f", that is {_show(formula, key)}")
        wrote = ""
        if key in cx.explicit:
            u, mine = (_as_expr(_combine([cx.basis[b]], [c]))
                       for b, c in (((name, 0), 1), (key, g)))
            wrote = f" (your {mine} on the right, with {name} = {u})"
        if x == 0:
            findings.append(Finding("extra_term", f"The term {_show(g, key)}{wrote} should not "
                                    "be in the ODE.", term=term, expected="0", given=str(g)))
        elif g == 0 and name != output and k > 0:
            step = cx.problem.element(name).input.shape == "step"
            findings.append(Finding(
                "input_derivative_missing", f"The right-hand side is missing the term {should}: "
                f"the derivative of the input {name} enters this ODE, so keep it when you "
                "eliminate" + (f" (for a step {name} it is an impulse at t = 0)." * step or "."),
                term=term, expected=str(x), given="0"))
        elif g == 0:
            place = "ODE" if name == output else "right-hand side"
            findings.append(Finding("missing_term", f"The {place} is missing the term {should}.",
                                    term=term, expected=str(x), given="0"))
        elif _same(g, -x):
            findings.append(Finding("sign", f"The term in {term} has the wrong sign: it should "
                                    f"be +{_show(x, key)}{note}.".replace("+-", "-"),
                                    term=term, expected=str(x), given=str(g)))
        else:
            coincide = ""
            if (g.free_symbols & set(cx.vocab.symbols.values())
                    and _same(g.xreplace(values), x.xreplace(values))):
                coincide = (" Your coefficient has the right value with the problem's numbers, "
                            "but it is not the right formula in the symbols.")
            findings.append(Finding(
                "coefficient", f"The coefficient of {term} is {g}{wrote}; it should be "
                f"{x}{'' if _same(formula, x) else f', that is {formula}'}{note}.{coincide}",
                term=term, expected=str(x), given=str(g)))
    return findings


def _forcing(rest, G, X, lam, basis):
    """A finding when the student's whole right-hand side differs from the right one."""
    pick = lambda d, scale: _combine(  # noqa: E731
        [basis[k] for k in d if k in basis], [scale * d[k] for k in d if k in basis])
    want, wrote, target = pick(X, lam), pick(G, 1), _distribution(rest)
    if target is not None:
        got = _combine([target, wrote], [1, 1])
        if _same(got[0], want[0]) and all(_same(got[1].get(j, 0), want[1].get(j, 0))
                                          for j in set(got[1]) | set(want[1])):
            return []
    return [Finding("forcing", f"Your right-hand side {rest} is not the right function of time: "
                    f"with the input written out it should be {_as_expr(want)} (for t >= 0).",
                    term="right-hand side", expected=str(_as_expr(want)), given=str(rest))]


def _wrong_output(problem, vocab, terms, expr, others):
    output = vocab.output
    if len(others) != 1:
        listed = (f" but {', '.join(others)}: eliminate them to get an ODE in {output}"
                  * bool(others))
        return [Finding("missing_term", f"Your equation does not contain {output}{listed}.",
                        term=output, given=", ".join(others) or None)]
    (name,) = others
    other = _Vocabulary(name, vocab.symbols, vocab.functions, vocab.inputs, {}, vocab.definitions)
    try:
        right = not _compare_ode(problem, other, terms, expr).findings
    except SymdynError:     # a variable the engine derives no ODE for
        right = False
    note = f" It is the right ODE for {name}, but the question asks for {output}." * right
    return [Finding("wrong_output", f"Your ODE is written for {name}, not for {output}." + note,
                    term=name, expected=output, given=name)]


# --- the response -------------------------------------------------------------------

def check_response(problem, output, text):
    """Check a hand-solved response ``y(t)`` for ``t > 0``.

    ``text`` is an expression in ``t`` and the problem's symbols or numbers
    (``5 - 5*exp(-2*t/5)``, ``5(1 - e^{-0.4t})``, ``v_M(t) = ...``).  It is
    compared with the engine's response at sample times, within the relative
    tolerance :data:`RESPONSE_TOLERANCE`, and as a formula when it holds
    symbols.

    Returns
    -------
    Verdict

    Raises
    ------
    ExpressionError
        When the text cannot be read.
    SolveError
        When the engine has no response to compare with.
    """
    vocab = _vocabulary(problem, output)
    e = sympy.Symbol("e")
    aliases = {a: v for a, v in vocab.aliases.items() if v == output}

    def parse(unknown):
        symbols = {**({} if "e" in vocab.symbols else {"e": e}), **vocab.symbols,
                   **{n: sympy.Symbol(n) for n in unknown}}
        try:
            return parse_expression(text, symbols, allow_t=True, functions=KNOWN_FUNCTIONS,
                                    where="the response")
        except ExpressionError as exc:
            first = exc
        try:    # LaTeX, implicit products, "v_M(t) = ..."
            expr = parse_ode(text, symbols, [output], aliases=aliases, where="the response")
        except ExpressionError as exc:
            if isinstance(first, UnknownNameError) and not isinstance(exc, UnknownNameError):
                raise first from None
            raise
        return _solved_for(expr, output, text)

    y, unknown = _read(parse)
    if unknown:
        return Verdict(output, "response", _unknown_findings(unknown, vocab))
    y = y.xreplace({} if "e" in vocab.symbols else {e: sympy.E}).xreplace(vocab.definitions)
    y = y.xreplace({sympy.Heaviside(t): sympy.S.One, sympy.DiracDelta(t): sympy.S.Zero})
    res = solve(problem, outputs=[output]).output(output)
    return Verdict(output, "response", _compare_response(problem, output, y, res))


def _solved_for(expr, output, text):
    f = sympy.Function(output)(t)
    if not expr.has(f):
        if "=" in text:
            raise ExpressionError(f"the response: write it as {output}(t) = ... or as the "
                                  "expression in t alone")
        return expr
    terms = linear_terms(expr, [output], where="the response")
    c, rest = terms.pop((output, 0), 0), terms.pop((None, 0))
    if terms or c == 0 or c.has(t):
        raise ExpressionError(f"the response: write it as {output}(t) = an expression in t, "
                              "without derivatives")
    return sympy.expand(-rest / c)


def _compare_response(problem, output, y, res):
    values = problem.substitutions
    used = y.free_symbols & set(problem.symbols.values())
    subs = {s: v for s, v in values.items() if s not in used}
    ref_sym, ref_num = res.response_symbolic, res.response
    if ref_num is None and ref_sym is not None and not ref_sym.xreplace(values).free_symbols - {t}:
        ref_num = ref_sym.xreplace(values)
    numeric = ref_num is not None and not y.xreplace(values).free_symbols - {t}
    right = numeric and _close(y.xreplace(values), ref_num, None)
    if ref_sym is not None and (used or not numeric):   # compare the formulas
        ref = ref_sym.xreplace(subs)
        findings = _diagnose(y, ref, output, _sampler(problem, ref.free_symbols | y.free_symbols))
        if findings and right:
            findings = [Finding("symbolic", "Your response has the right values with the "
                                "problem's numbers, but as a formula in the symbols it is not "
                                "the right one.", term=output, expected=str(ref), given=str(y))
                        ] + [f for f in findings if f.kind != "value"]
        return findings
    if numeric:
        return [] if right else _diagnose(y.xreplace(values), ref_num, output, None)
    raise SolveError(f"cannot check a response of {output}: the engine found no closed form")


def _sampler(problem, symbols):
    """Values for ``symbols`` near the problem's own (near 1 where it has none)."""
    rng, values = random.Random(2), problem.substitutions
    syms = sorted(symbols - {t}, key=str)
    return lambda: {s: values.get(s, sympy.S.One) * sympy.Rational(rng.randint(85, 115), 100)
                    for s in syms}


def _modes(expr, vals):
    """``{exponent: (its value, P(t))}`` of ``expr = sum P(t) e^{a t}``, or None."""
    try:
        return {a: (_number(_expr(a).xreplace(vals)), p)
                for a, p in exp_poly_terms(expr).items()}
    except (SolveError, TypeError, ValueError, sympy.PolynomialError):
        return None


def _times(ref):
    """Sample times over the span of the slowest mode of ``ref`` (numeric)."""
    modes = (_modes(ref, {}) or {}).values()
    rates = [abs(v.real) for v, _ in modes if abs(v.real) > 1e-9]
    freqs = [abs(v.imag) for v, _ in modes if abs(v.imag) > 1e-9]
    span = 1 / min(rates) if rates else (6.3 / max(freqs) if freqs else 1.0)
    return [sympy.Rational(round(span * f * 10**6), 10**6)
            for f in (0.01, 0.1, 0.25, 0.5, 0.8, 1, 1.4, 2, 3, 5)]


def _close(y, ref, sampler):
    for _ in range(3 if sampler else 1):
        vals = sampler() if sampler else {}
        yv, rv = y.xreplace(vals), ref.xreplace(vals)
        try:
            pairs = [(_number(yv.xreplace({t: x})), _number(rv.xreplace({t: x})))
                     for x in _times(rv)]
        except (TypeError, ValueError, ZeroDivisionError):
            return False
        size = max(abs(r) for _, r in pairs)
        if any(not abs(a - r) <= RESPONSE_TOLERANCE * size + 1e-12 for a, r in pairs):
            return False
    return True


def _at_zero(expr, k=0):
    d = sympy.diff(expr, t, k) if k else expr
    v = d.subs(t, 0)
    return sympy.limit(d, t, 0, "+") if v.has(sympy.nan, sympy.zoo, sympy.oo) else v


def _exponential(a, value):
    a = sympy.N(a, 4) if a.atoms(sympy.Float) else a
    if abs(value.imag) > 1e-12 and not a.free_symbols:
        return f"{sympy.exp(sympy.re(a) * t)}*cos({abs(sympy.im(a)) * t})"
    tau = f" (time constant {sympy.cancel(-1 / a)})" * (value.real < 0 and value.imag == 0)
    return f"{sympy.exp(a * t)}{tau}"


def _mode_findings(y, ref, output, vals, same):
    my, mr = _modes(y, vals), _modes(ref, vals)
    if my is None or mr is None:
        return []
    near = lambda v, modes: any(abs(v - w) <= 1e-3 * max(abs(v), abs(w), 1e-9)  # noqa: E731
                                for w, _ in modes.values())
    want, have = ([_exponential(a, v) for a, (v, _) in m1.items()
                   if a != 0 and v.imag >= 0 and not near(v, m2)]
                  for m1, m2 in ((mr, my), (my, mr)))
    findings = []
    if want or have:
        parts = [f"it should have {', '.join(want)}"] * bool(want) + [
            f"it has {', '.join(have)}, which the right one does not"] * bool(have)
        findings.append(Finding(
            "time_constant", f"The exponentials of your response are wrong: {'; '.join(parts)}.",
            term=f"exponentials of {output}", expected=", ".join(want) or None,
            given=", ".join(have) or None))
    final = _expr(mr.get(0, (0, 0))[1])
    if all(v.real < -1e-12 for a, (v, _) in mr.items() if a != 0) and not final.has(t):
        got = _expr(my.get(0, (0, 0))[1])
        if any(v.real > -1e-12 for a, (v, _) in my.items() if a != 0) or got.has(t):
            got = "no value (it does not settle)"
        if isinstance(got, str) or not same(got, final):
            findings.append(Finding("final_value", f"Your response settles at {got} as "
                                    f"t -> oo; it should settle at {final}.",
                                    term=f"{output}(oo)", expected=str(final), given=str(got)))
    return findings


def _diagnose(y, ref, output, sampler):
    """Findings on how ``y`` differs from ``ref`` (none when they agree)."""
    if _close(y, ref, sampler):
        return []
    same = lambda a, b: _same(a, b, RESPONSE_TOLERANCE, sampler)  # noqa: E731
    vals = sampler() if sampler else {}
    y0, r0 = _at_zero(y), _at_zero(ref)
    findings = [] if same(y0, r0) else [Finding(
        "initial_value", f"Your response starts at {output}(0+) = {y0}; it should start at {r0}.",
        term=f"{output}(0+)", expected=str(r0), given=str(y0))]
    findings += _mode_findings(y, ref, output, vals, same)
    y1, r1 = _at_zero(y, 1), _at_zero(ref, 1)
    if not findings and not same(y1, r1):
        findings.append(Finding(
            "initial_slope", f"Your response starts with the slope d{output}/dt(0+) = {y1}; "
            f"it should be {r1}.", term=f"d{output}/dt(0+)", expected=str(r1), given=str(y1)))
    if not findings:
        x = _times(ref.xreplace(vals))[5]
        given, expected = (sympy.N(e.xreplace(vals).xreplace({t: x}), 6) for e in (y, ref))
        findings.append(Finding("value", f"Your response differs from the right one: at "
                                f"t = {x} it gives {given}, the right one {expected}.",
                                term=output, expected=str(expected), given=str(given)))
    return findings
