"""Checking a hand-derived ODE or response against the right one (DESIGN §3).

:func:`check_ode` reads a student's ODE with the safe parser, splits it into
the coefficients of the output, its derivatives and the inputs, and compares
them with the engine's ODE up to a nonzero factor.  The student may write the
problem's symbols, its numbers, or a mix: a parameter the student never
writes takes its value in the right ODE before comparing.  An explicit
right-hand side (``= 10`` for a step ``F`` of 10, ``20*DiracDelta(t)``) is
read back as a combination of the inputs and their derivatives, the inputs
taken as distributions from t = 0-.  :func:`check_response` compares a
hand-solved y(t) with the engine's at sample times t > 0; it lives in
:mod:`symdyn.checker.response` and is re-exported here.

Each difference is a :class:`Finding` with a ``kind`` (one of
:data:`FINDING_KINDS`), the ``term`` it is about, ``expected`` and ``given``
strings and a ``message`` for the student.

>>> from symdyn.model.problem import problem_from_dict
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

from dataclasses import dataclass

import sympy

from ..derivation.analysis import analyze
from ..errors import ExpressionError, SolveError, SymdynError
from ..parsing.bounds import input_cost
from ..parsing.expressions import TIME, linear_terms, parse_ode
from ..solution.response import exp_poly_terms
from .laplace import is_laplace, laplace_terms
from .dimensions import dimension_findings, with_dimension_findings
from .response import RESPONSE_TOLERANCE, check_response
from .verdict import (FINDING_KINDS, Finding, Verdict, Vocabulary, as_number, as_text,
                      check_numbers, read_answer, same_function, unknown_findings, vocabulary)

__all__ = ["Finding", "Verdict", "check_ode", "check_response", "FINDING_KINDS",
           "RESPONSE_TOLERANCE"]

t = TIME
#: The name of d/dt in an ODE (``(D^2 + 2 D + 4) v_R = 2 D V``), unless the
#: problem declares it (a declared name is a plain symbol).
D_OPERATOR = "D"


# --- comparing coefficients and right-hand sides ------------------------------------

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
        return [(as_text(inp.amplitude).xreplace(subs), {})] + [(sympy.S.Zero, {})] * order
    s, a = (as_text(x).xreplace(subs) for x in (inp.smooth_part(), inp.impulse_area()))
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


def _input_terms(parts, coeffs):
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
    if target is None or not basis or input_cost(target[0], t) is not None:
        return None         # (past an input's limits, as sin(sin(...(t))), it is none)
    keys = list(basis)
    cs = sympy.symbols(f"c0:{len(keys)}", cls=sympy.Dummy)
    smooth, imp = _input_terms([basis[k] for k in keys], cs)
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
            n = sum(1 for k in keys if G.get(k) and X.get(k) and same_function(G[k], lam * X[k]))
            if (n, lam == 1) > score:
                best, score = lam, (n, lam == 1)
    return best


def _negative(x, subs):
    try:
        return as_number(x.xreplace(subs).xreplace({s: 1 for s in x.free_symbols})).real < 0
    except (TypeError, ValueError):
        return False


# --- the ODE ------------------------------------------------------------------------

def check_ode(problem, output, text, *, reference=None):
    """Check a hand-derived input-output ODE for ``output``.

    Parameters
    ----------
    problem : Problem
    output : str
        The variable the ODE is for, e.g. ``"v_M"``.
    text : str
        The ODE in any notation :func:`~symdyn.parsing.expressions.parse_ode` reads, the
        operator D = d/dt included when the problem declares no name D;
        ``x``, ``v``, ``F`` stand for the variables of the output's element,
        ``y`` for the output and ``u`` for a single input.
    reference : Analysis, optional
        The problem's :func:`~symdyn.derivation.analysis.analyze` result, derived
        once and reused when many answers are checked (``symdyn grade``); an output
        it lacks is derived as without it. The verdict is the same.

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
    if is_laplace(text):    # (M*s + b)*V(s) = F(s): the same ODE, zero initial conditions
        return _check_laplace(problem, vocabulary(problem, output), text, reference)
    vocab = vocabulary(problem, output)
    expr, unknown = read_answer(lambda extra: parse_ode(
        text, vocab.symbols, vocab.functions + extra, aliases=vocab.aliases, where="the ODE",
        operator=D_OPERATOR))
    if unknown:
        return Verdict(output, "ode", unknown_findings(unknown, vocab))
    expr = expr.xreplace(vocab.definitions)
    check_numbers(expr, problem, "the ODE")
    dimensions = dimension_findings(problem, vocab, expr)     # reported first, by term
    try:
        terms = linear_terms(expr, vocab.functions)
    except ExpressionError:
        return Verdict(output, "ode", [Finding(
            "not_linear", f"Your equation is not linear: in an ODE of a lumped linear system, "
            f"{output}, its derivatives and the inputs are each multiplied by a constant and "
            "added, never multiplied together or put inside a function.")])
    return with_dimension_findings(dimensions, _compare_ode(problem, vocab, terms, expr,
                                                            reference))


def _check_laplace(problem, vocab, text, reference=None):
    found = laplace_terms(problem, vocab, text)
    if isinstance(found, Verdict):
        return found
    terms, expr = found                 # the ODE in t: its terms judged as in t
    return with_dimension_findings(dimension_findings(problem, vocab, expr),
                                   _compare_ode(problem, vocab, terms, expr, reference))


def _reference_ode(problem, output, reference):
    """The right ODE of ``output``: from ``reference`` when it has it, else derived."""
    if reference is not None and output in reference.outputs:
        return reference.output(output).ode
    return analyze(problem, outputs=[output]).output(output).ode


def _compare_ode(problem, vocab, terms, expr, reference=None):
    output = vocab.output
    rest = -terms.get((None, 0), sympy.S.Zero)     # an explicit right-hand side
    G, others = {}, []          # the student's terms: output on the left, inputs on the right
    for (name, k), c in terms.items():
        if name == output or name in vocab.inputs:
            G[(name, k)] = c if name == output else -c
        elif name is not None and name not in others:
            others.append(name)
    ode, ident = _analysed(problem, output, others, reference)
    for (name, k), c in terms.items():      # F_F, x_V: an input or its integral, no unknown
        if name in ident:
            G[(name, k)] = -c
    others = [name for name in others if name not in ident]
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
        return verdict(_wrong_output(problem, vocab, terms, expr, others, reference))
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
    source_of, levels = {}, {}
    if ident:
        G, X, X_sym, explicit, source_of, levels = _integral_form(G, X, X_sym, explicit, ident,
                                                                   subs)
    keys = _keys(G, X, vocab)
    lam = _scale(G, X, keys)
    flipped = _negative(lam, problem.substitutions)
    if flipped:
        lam, G = -lam, {k: -c for k, c in G.items()}
    context = _Comparison(problem, vocab, X_sym, lam, explicit, basis, flipped, source_of,
                          levels)
    if not others:      # with a variable left to eliminate, the terms are not yet comparable
        findings += _shifted(G, X, output) or _term_findings(G, X, keys, context)
    return verdict(findings, None if lam == 1 else str(lam))


@dataclass
class _Comparison:
    """What the term findings need besides the coefficients."""

    problem: object
    vocab: Vocabulary
    X_sym: dict         # the right coefficients in symbols
    lam: sympy.Expr     # the student's scale
    explicit: set       # input terms read from an explicit right-hand side
    basis: dict         # (input, k) -> its k-th derivative as a distribution
    flipped: bool       # the student wrote the output's terms on the right
    source_of: dict = None  # a variable the input terms are written in -> its source
    levels: dict = None     # that variable -> how many integrals of the input it is


def _analysed(problem, output, others, reference=None):
    """The right ODE of ``output``, and ``{name: (source, r, L)}`` for each name of
    ``others`` that is identically ``r`` times the L-th integral of a source's input (the
    force F_F of a force source F is F; the displacement x_V of a velocity source V is
    the integral of V): the engine's ODE of that name is ``c y^(m) = c r u^(m - L)``."""
    if not others:
        return _reference_ode(problem, output, reference), {}
    try:
        analysis = analyze(problem, outputs=[output, *others])
    except SymdynError:
        analysis = None
    if analysis is None:
        return _reference_ode(problem, output, reference), {}
    ident = {}
    for name in others:
        ode = analysis.output(name).ode
        lhs = [(k, c) for k, c in enumerate(ode.lhs) if c != 0]
        rhs = [(u, j, c) for u, cs in ode.rhs.items() for j, c in enumerate(cs) if c != 0]
        if len(lhs) == 1 and len(rhs) == 1 and lhs[0][0] >= rhs[0][1]:
            (m, a), (u, j, b) = lhs[0], rhs[0]
            ident[name] = (u, sympy.cancel(b / a), m - j)
    return analysis.output(output).ode, ident


def _integral_form(G, X, X_sym, explicit, ident, subs):
    """The student's and the right terms in the same variables: each source's input
    written as the variable of the student's with the most integrals (x_V for V), and
    the right ODE integrated as often as the student's is (a quarter car's ODE in the
    road's displacement x_V is the integral of the one in its velocity V)."""
    family = {}         # source -> {variable: (r, L)}
    for (name, _), c in G.items():
        if name in ident and c != 0:
            u, r, L = ident[name]
            family.setdefault(u, {u: (sympy.S.One, 0)})[name] = (r, L)
    canon = {}
    for u, members in family.items():
        name = max(members, key=lambda n: members[n][1])
        canon[u] = (name, *members[name])

    def moved(d, symbolic):
        out = {}
        for (name, k), c in d.items():
            u = ident[name][0] if name in ident else name
            if u in canon:
                cn, rc, Lc = canon[u]
                r, L = (ident[name][1:] if name in ident else (sympy.S.One, 0))
                rc = rc if symbolic else rc.xreplace(subs)
                r = r if symbolic else r.xreplace(subs)
                name, k, c = cn, k + Lc - L, sympy.cancel(c * r / rc)
            out[(name, k)] = out.get((name, k), 0) + c
        return out
    G, X, X_sym = moved(G, False), moved(X, False), moved(X_sym, True)
    explicit = set(moved({k: 1 for k in explicit}, True))
    lows = [k for (_, k), c in X.items() if c != 0]
    low_g = min((k for (_, k), c in G.items() if c != 0), default=0)
    p = max(0, min(min(lows, default=0) - low_g, max((c[2] for c in canon.values()), default=0)))
    if p:
        X, X_sym = ({(n, k - p): c for (n, k), c in d.items()} for d in (X, X_sym))
        explicit = {(n, k - p) for n, k in explicit}
    source_of = {cn: u for u, (cn, _, _) in canon.items()}
    levels = {cn: Lc for u, (cn, _, Lc) in canon.items()}
    return G, X, X_sym, explicit, source_of, levels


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
        if all(same_function(G.get(k, 0), lm * Xm.get(k, 0)) for k in keys):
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
        if (g == 0 and x == 0) or same_function(g, x):
            continue
        (name, k), term = key, _term(*key)
        formula = sympy.factor_terms(sympy.cancel(lam * cx.X_sym.get(key, 0)))
        should = _show(x, key) + ("" if same_function(formula, x) else f", that is {_show(formula, key)}")
        wrote = ""
        if key in cx.explicit:
            u, mine = (_as_expr(_input_terms([cx.basis[b]], [c]))
                       for b, c in (((name, 0), 1), (key, g)))
            wrote = f" (your {mine} on the right, with {name} = {u})"
        if x == 0:
            findings.append(Finding("extra_term", f"The term {_show(g, key)}{wrote} should not "
                                    "be in the ODE.", term=term, expected="0", given=str(g)))
        elif g == 0 and name != output and k > (cx.levels or {}).get(name, 0):
            step = cx.problem.element((cx.source_of or {}).get(name, name)).input.shape == "step"
            findings.append(Finding(
                "input_derivative_missing", f"The right-hand side is missing the term {should}: "
                f"the derivative of the input {name} enters this ODE, so keep it when you "
                "eliminate" + (f" (for a step {name} it is an impulse at t = 0)." * step or "."),
                term=term, expected=str(x), given="0"))
        elif g == 0:
            place = "ODE" if name == output else "right-hand side"
            findings.append(Finding("missing_term", f"The {place} is missing the term {should}.",
                                    term=term, expected=str(x), given="0"))
        elif same_function(g, -x):
            findings.append(Finding("sign", f"The term in {term} has the wrong sign: it should "
                                    f"be +{_show(x, key)}{note}.".replace("+-", "-"),
                                    term=term, expected=str(x), given=str(g)))
        else:
            coincide = ""
            if (g.free_symbols & set(cx.vocab.symbols.values())
                    and same_function(g.xreplace(values), x.xreplace(values))):
                coincide = (" Your coefficient has the right value with the problem's numbers, "
                            "but it is not the right formula in the symbols.")
            findings.append(Finding(
                "coefficient", f"The coefficient of {term} is {g}{wrote}; it should be "
                f"{x}{'' if same_function(formula, x) else f', that is {formula}'}{note}.{coincide}",
                term=term, expected=str(x), given=str(g)))
    return findings


def _forcing(rest, G, X, lam, basis):
    """A finding when the student's whole right-hand side differs from the right one."""
    pick = lambda d, scale: _input_terms(  # noqa: E731
        [basis[k] for k in d if k in basis], [scale * d[k] for k in d if k in basis])
    want, wrote, target = pick(X, lam), pick(G, 1), _distribution(rest)
    if target is not None:
        got = _input_terms([target, wrote], [1, 1])
        if same_function(got[0], want[0]) and all(same_function(got[1].get(j, 0), want[1].get(j, 0))
                                          for j in set(got[1]) | set(want[1])):
            return []
    return [Finding("forcing", f"Your right-hand side {rest} is not the right function of time: "
                    f"with the input written out it should be {_as_expr(want)} (for t >= 0).",
                    term="right-hand side", expected=str(_as_expr(want)), given=str(rest))]


def _wrong_output(problem, vocab, terms, expr, others, reference=None):
    output = vocab.output
    if len(others) != 1:
        listed = (f" but {', '.join(others)}: eliminate them to get an ODE in {output}"
                  * bool(others))
        return [Finding("missing_term", f"Your equation does not contain {output}{listed}.",
                        term=output, given=", ".join(others) or None)]
    (name,) = others
    other = Vocabulary(name, vocab.symbols, vocab.functions, vocab.inputs, {}, vocab.definitions)
    try:
        right = not _compare_ode(problem, other, terms, expr, reference).findings
    except SymdynError:     # a variable the engine derives no ODE for
        right = False
    note = f" It is the right ODE for {name}, but the question asks for {output}." * right
    return [Finding("wrong_output", f"Your ODE is written for {name}, not for {output}." + note,
                    term=name, expected=output, given=name)]
