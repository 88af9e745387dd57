"""Checking a hand-solved response against the engine's (DESIGN §3).

:func:`check_response` reads a student's y(t) with the safe parser and
compares it with the engine's response at sample times t > 0, within
:data:`RESPONSE_TOLERANCE`, and as a formula in the problem's symbols when
the student writes them.  A wrong response gets findings on its initial
value, exponentials (time constants, frequencies), final value, initial
slope or values, each a :class:`~symdyn.checker.ode.Finding`.

>>> from symdyn.model.problem import problem_from_dict
>>> p = problem_from_dict({"parameters": {"M": 5, "b": 2, "F": 10}, "element": [
...     {"kind": "force_source", "name": "F", "nodes": ["g", "1"], "input": "step"},
...     {"kind": "mass", "name": "M", "nodes": ["1"]},
...     {"kind": "damper", "name": "b", "nodes": ["1", "g"]}]})
>>> check_response(p, "v_M", "5 - 5*exp(-2*t/5)").text()
'correct'
"""

from __future__ import annotations

import random

import sympy

from ..errors import ExpressionError, SolveError
from ..parsing.bounds import input_cost
from ..parsing.expressions import (KNOWN_FUNCTIONS, TIME, UnknownNameError, linear_terms,
                                   parse_expression, parse_ode)
from ..solution.response import NumericResponse, exp_poly_terms
from ..lazyimport import lazy
from .dimensions import response_dimension_findings
from .verdict import (Finding, Verdict, as_number, as_text, check_numbers, read_answer,
                      same_function, unknown_findings, vocabulary)

__all__ = ["check_response", "RESPONSE_TOLERANCE"]

#: the solve stage, imported on first use: an ODE checked (check_ode imports this module)
#: does not load it
_solution = lazy("symdyn.solution.solve")

t = TIME
#: Relative tolerance of a response's values (hand-rounded decimals pass).
RESPONSE_TOLERANCE = 1e-3


def check_response(problem, output, text, *, reference=None):
    """Check a hand-solved response ``y(t)`` for ``t > 0``.

    ``text`` is an expression in ``t`` and the problem's symbols or numbers
    (``5 - 5*exp(-2*t/5)``, ``5(1 - e^{-0.4t})``, ``v_M(t) = ...``).  It is
    compared with the engine's response at sample times, within the relative
    tolerance :data:`RESPONSE_TOLERANCE`, and as a formula when it holds
    symbols.

    ``reference`` (optional) is the problem's :func:`~symdyn.solution.solve.solve`
    result, solved once and reused when many answers are checked (``symdyn
    grade``); an output it lacks is solved as without it. The verdict is the same.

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
    vocab = vocabulary(problem, output)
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

    y, unknown = read_answer(parse)
    if unknown:
        return Verdict(output, "response", unknown_findings(unknown, vocab))
    y = y.xreplace({} if "e" in vocab.symbols else {e: sympy.E}).xreplace(vocab.definitions)
    impulses, y = _split_impulses(y)
    y = y.xreplace({sympy.Heaviside(t): sympy.S.One, sympy.DiracDelta(t): sympy.S.Zero})
    check_numbers(y, problem, "the response")
    dimensions = response_dimension_findings(problem, output, y)     # reported first, by term
    if reference is not None and output in reference.outputs:
        res = reference.output(output)
    else:
        res = _solution.solve(problem, outputs=[output]).output(output)
    return Verdict(output, "response", dimensions + _compare_response(problem, output, y, res)
                   + _compare_impulses(problem, output, impulses, res))


def _split_impulses(y):
    """``(impulses, rest)``: the terms ``w delta^(j)(t)`` of ``y`` (w free of t)
    and the others (the response for t > 0)."""
    if not y.has(sympy.DiracDelta):
        return sympy.Integer(0), y          # as written: its terms are the student's
    imp, rest = sympy.Integer(0), sympy.Integer(0)
    for term in sympy.Add.make_args(sympy.expand(y)):
        ds = [f for f in sympy.Mul.make_args(term) if isinstance(f, sympy.DiracDelta)
              and f.args[0] == t]
        if len(ds) == 1 and not (term / ds[0]).has(t):
            imp += term
        else:
            rest += term
    return imp, rest


def _compare_impulses(problem, output, given, res):
    """A finding when the impulses at t = 0 the student wrote differ from the
    engine's. A response without any is one for t > 0 (as asked): not faulted."""
    if given == 0:
        return []
    want = res.impulsive if res.impulsive is not None else res.impulsive_symbolic
    if want is None:
        return []
    values = problem.substitutions
    diff = sympy.expand(given.xreplace(values) - want.xreplace(values))
    if diff == 0 or sympy.simplify(diff) == 0:
        return []
    if want == 0:
        return [Finding("impulse", f"Your response holds {given} at t = 0, but {output} holds no "
                        "impulse there: the input reaches it only through storage.",
                        term=f"{output}(0)", expected="0", given=str(given))]
    return [Finding("impulse", f"Your impulse at t = 0 is {given}; {output} holds {want} "
                    "there.", term=f"{output}(0)", expected=str(want), given=str(given))]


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
    if isinstance(res.response, NumericResponse):
        return _compare_numeric(y.xreplace(values), res.response, output)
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


def _compare_numeric(y, ref, output):
    """Findings on ``y`` against a response known only numerically (a
    :class:`~symdyn.numresponse.NumericResponse`): its values at sample
    times over the span of the modes, and where they differ, its 0+ value."""
    if y.free_symbols - {t}:
        raise SolveError(f"cannot check a response of {output} in symbols: the engine's "
                         "response has no closed form (it is computed numerically)")
    times = _probe_times(ref.h)           # over the span of its modes
    want = [row[0] for row in ref.values(times, 0, 20)]
    try:
        got = [as_number(y.xreplace({t: x})) for x in times]
    except (TypeError, ValueError, ZeroDivisionError):
        got = [complex("nan")] * len(times)
    size = max(abs(w) for w in want)
    if all(abs(a - w) <= RESPONSE_TOLERANCE * size + 1e-12 for a, w in zip(got, want)):
        return []
    y0, r0 = _at_zero(y), ref.at_zero()
    if not same_function(y0, r0, RESPONSE_TOLERANCE):
        return [Finding("initial_value", f"Your response starts at {output}(0+) = {y0}; it "
                        f"should start at {r0}.", term=f"{output}(0+)", expected=str(r0),
                        given=str(y0))]
    x, given, expected = times[5], sympy.N(got[5].real, 6), sympy.N(want[5].real, 6)
    return [Finding("value", f"Your response differs from the right one (computed "
                    f"numerically): at t = {x} it gives {given}, the right one {expected}.",
                    term=output, expected=str(expected), given=str(given))]


def _shown(x):
    """A number for a finding, to 6 digits (evaluated safely)."""
    try:
        as_number(x)
    except (TypeError, ValueError, ZeroDivisionError):
        return "a number beyond 1e308" if x.is_number else x
    return sympy.N(x, 6)


def _sampler(problem, symbols):
    """Values for ``symbols`` near the problem's own (near 1 where it has none)."""
    rng, values = random.Random(2), problem.substitutions
    syms = sorted(symbols - {t}, key=str)
    return lambda: {s: values.get(s, sympy.S.One) * sympy.Rational(rng.randint(85, 115), 100)
                    for s in syms}


def _modes(expr, vals):
    """``{exponent: (its value, P(t))}`` of ``expr = sum P(t) e^{a t}``, or None
    (None too for an expression past the limits of an input, such as
    ``sin(sin(...(t)))``: rewriting it in exponentials would never end)."""
    if input_cost(expr, t) is not None:
        return None
    try:
        return {a: (as_number(as_text(a).xreplace(vals)), p)
                for a, p in exp_poly_terms(expr).items()}
    except (SolveError, TypeError, ValueError, sympy.PolynomialError):
        return None


def _probe_times(ref):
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
            pairs = [(as_number(yv.xreplace({t: x})), as_number(rv.xreplace({t: x})))
                     for x in _probe_times(rv)]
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
    final = as_text(mr.get(0, (0, 0))[1])
    if all(v.real < -1e-12 for a, (v, _) in mr.items() if a != 0) and not final.has(t):
        got = as_text(my.get(0, (0, 0))[1])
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
    same = lambda a, b: same_function(a, b, RESPONSE_TOLERANCE, sampler)  # noqa: E731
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
        x = _probe_times(ref.xreplace(vals))[5]
        given, expected = (_shown(e.xreplace(vals).xreplace({t: x})) for e in (y, ref))
        findings.append(Finding("value", f"Your response differs from the right one: at "
                                f"t = {x} it gives {given}, the right one {expected}.",
                                term=output, expected=str(expected), given=str(given)))
    return findings
