"""Checking a hand-derived frequency response (``--frequency "..."``).

The text is one of:

- the magnitude, ``|G(jw)| = ...``, ``|X(jw)/F(jw)| = ...``, ``M(w) = ...`` or
  the formula alone, in ``w`` or ``omega`` and the parameters: right when it
  equals the engine's |G(jw)| at frequencies about every corner;
- the corner frequencies, ``corners: 2, 10`` (or ``corner: ...``, ``w_c = ...``):
  right when they are the corners of G's first- and second-order factors, each
  named once;
- the resonance frequency, ``w_r = 3.1`` (or ``omega_r``, ``resonance: ...``):
  right when it is the frequency of a peak of |G(jw)| solved exactly, or the
  formula's w_n sqrt(1 - 2 zeta^2) of an underdamped factor;
- the bandwidth ``w_B = ...`` (``bandwidth: ...``) or the DC gain ``G(0) = ...``.

A number is right within half a unit of its last written digit (or 0.5 %,
whichever is larger): ``3.1`` stands for 3.05 to 3.15. A formula in the
symbols is compared with the engine's formula. ``w`` and ``omega`` are always
the frequency variable, also in a problem with a parameter of that name.
"""

from __future__ import annotations

import random
import re

import sympy

from ..errors import ExpressionError, ProblemError
from ..frequency.response import OMEGA, output_responses
from ..parsing.expressions import parse_expression
from ..solution.solve import solve
from .verdict import Finding, Verdict, check_numbers, read_answer, unknown_findings, vocabulary

__all__ = ["check_frequency"]

_CORNERS = re.compile(r"^\s*(?:corners?(?:\s+frequenc(?:y|ies))?|w_?c|omega_?c)\s*[:=]\s*(.*)$",
                      re.I | re.S)
_RESONANCE = re.compile(r"^\s*(?:resonance(?:\s+frequency)?|w_?r|omega_?r)\s*[:=]\s*(.*)$",
                        re.I | re.S)
_BANDWIDTH = re.compile(r"^\s*(?:bandwidth|w_?b|omega_?b)\s*[:=]\s*(.*)$", re.I | re.S)
_DC = re.compile(r"^\s*(?:dc\s+gain|[A-Za-z]\w*\s*\(\s*0\s*\))\s*[:=]\s*(.*)$", re.I | re.S)
_MAGNITUDE = re.compile(r"^\s*(?:\|[^|=]*\||M\s*\(\s*(?:w|omega)\s*\)|magnitude)\s*[:=]\s*(.*)$",
                        re.I | re.S)
_MAX_ITEMS = 20


def _symbols(problem):
    """The names an answer may use: the problem's, with ``w`` and ``omega`` the
    frequency variable even where the problem has a parameter of that name
    (a sinusoidal source's frequency, which an answer writes as a number)."""
    names = dict(problem.symbols)
    names["omega"] = OMEGA
    names["w"] = OMEGA
    return names


def _read(text, problem, vocab, what):
    expr, unknown = read_answer(lambda extra: parse_expression(
        text, {**_symbols(problem), **{n: sympy.Symbol(n) for n in extra}},
        where=f"the {what}"))
    if unknown:
        return None, unknown
    names = set(_symbols(problem).values())
    strange = sorted(s.name for s in expr.free_symbols if s not in names)
    if strange:
        return None, strange
    check_numbers(expr, problem, f"the {what}")
    # the parameters' values put in, as they are in the right answer
    return expr.xreplace(vocab.definitions).xreplace(problem.substitutions), []


def _tolerance(text):
    """Half a unit of the last digit written in a plain decimal, else None."""
    m = re.fullmatch(r"\s*[-+]?(\d*)(?:\.(\d*))?(?:[eE]([-+]?\d+))?\s*", text)
    if not m or not (m.group(1) or m.group(2)):
        return None
    places = len(m.group(2) or "")
    exp = int(m.group(3) or 0)
    return 0.5 * 10.0 ** (exp - places)


def _close(given, right, text):
    """Whether a student's number (``text`` as written) is the right one."""
    g, r = complex(sympy.N(given, 20)), complex(sympy.N(right, 20))
    if g.imag or r.imag:
        return abs(g - r) <= 1e-9 * max(1.0, abs(r))
    tol = max(_tolerance(text) or 0.0, 0.005 * abs(r.real), 1e-12)
    return abs(g.real - r.real) <= tol * (1 + 1e-9)


def _same(given, right):
    """A formula in the symbols against the right one, at generic values."""
    d = sympy.expand(given - right)
    if d == 0:
        return True
    rng = random.Random(7)
    syms = sorted(d.free_symbols | right.free_symbols, key=str)
    for _ in range(3):
        vals = {s: sympy.Rational(rng.randint(50, 300), 100) for s in syms}
        a, b = complex(sympy.N(given.xreplace(vals), 20)), complex(sympy.N(right.xreplace(vals), 20))
        if not abs(a - b) <= 1e-9 * max(abs(a), abs(b), 1e-300):
            return False
    return True


def _items(body, problem, vocab, what):
    parts = [p for p in re.split(r"[,;]|\band\b", body) if p.strip()]
    if not parts:
        raise ExpressionError(f"the {what}: no value given")
    if len(parts) > _MAX_ITEMS:
        raise ExpressionError(f"the {what}: more than {_MAX_ITEMS} values")
    out = []
    for p in parts:
        p = re.sub(r"\s*rad\s*/\s*s\s*$", "", p.strip())
        p = re.sub(r"^\s*(?:w|omega)\w*\s*=\s*", "", p)
        e, unknown = _read(p, problem, vocab, what)
        if unknown:
            return None, unknown
        if e.has(OMEGA):
            raise ExpressionError(f"the {what}: a value, not a function of the frequency")
        out.append((e, p))
    return out, []


def _matches(given, right, text, numeric):
    return _close(given, right, text) if numeric and not given.free_symbols else \
        _same(given, right)


def _check_corners(fr, items, output):
    rights = [(f.corner, f) for f in fr.corners]
    used, findings = set(), []
    for e, text in items:
        hit = next((i for i, (r, _) in enumerate(rights)
                    if i not in used and _matches(e, r, text, fr.numeric)), None)
        if hit is None:
            findings.append(Finding("corner", f"{text} is not a corner frequency of G: the "
                                    "corners are where a first- or second-order factor of G "
                                    "(written to be 1 at s = 0) turns.", term=text, given=text,
                                    hint="A corner frequency you give is wrong."))
        else:
            used.add(hit)
    missing = [(r, f) for i, (r, f) in enumerate(rights) if i not in used]
    for r, f in missing:
        kind = "first-order" if f.kind == "first" else "second-order"
        value = f"{f.w:.4g}" if f.w is not None else sympy.sstr(r)
        findings.append(Finding("corner", f"A corner is missing: the {kind} {f.role} factor "
                                f"turns at w = {value} rad/s.", term="corners",
                                expected=value, hint="A corner frequency is missing."))
    return Verdict(output, "frequency", findings)


def _check_value(fr, items, output, what):
    e, text = items[0]
    if what == "resonance":
        rights = [p.w for p in fr.peaks] if fr.numeric else []
        rights += [f.resonance.w_r for f in fr.factors if f.resonance is not None
                   and f.resonance.exists and f.resonance.w_r is not None]
        if not rights:
            return Verdict(output, "frequency", [Finding(
                "resonance", "|G(jw)| has no resonant peak at w > 0 (every second-order pole "
                "factor has zeta >= 1/sqrt(2), or there is none).", term="w_r", given=text,
                hint="Look again at whether there is a resonance.")])
        if any(_matches(e, sympy.nsimplify(r) if isinstance(r, float) else r, text, fr.numeric)
               for r in rights):
            return Verdict(output, "frequency", [])
        right = fr.resonance.w if fr.resonance is not None else rights[0]
        return Verdict(output, "frequency", [Finding(
            "resonance", f"The resonance frequency is not {text}: the peak of |G(jw)| is at "
            f"w = {_show(right)} rad/s.", term="w_r", expected=_show(right), given=text,
            hint="The resonance frequency is wrong.")])
    right = fr.bandwidth if what == "bandwidth" else fr.dc_gain
    if what == "bandwidth" and right is None:
        return Verdict(output, "frequency", [Finding(
            "bandwidth", "G has no -3 dB bandwidth here (its gain at w = 0 is "
            f"{'not finite and nonzero' if fr.numeric else 'symbolic'}).", term="w_B",
            given=text, hint="Look again at whether the bandwidth is defined.")])
    if right is sympy.oo:
        return Verdict(output, "frequency", [Finding(
            "dc_gain", "The DC gain is infinite: G has a pole at the origin.", term="G(0)",
            given=text, expected="oo", hint="The DC gain is wrong.")])
    exact = sympy.nsimplify(right) if isinstance(right, float) else right
    if _matches(e, exact, text, fr.numeric):
        return Verdict(output, "frequency", [])
    word = "bandwidth" if what == "bandwidth" else "DC gain"
    return Verdict(output, "frequency", [Finding(
        what, f"The {word} is not {text}: it is {_show(right)}.", term=word,
        expected=_show(right), given=text, hint=f"The {word} is wrong.")])


def _show(x):
    return f"{float(x):.4g}" if (isinstance(x, float) or x.is_number) else sympy.sstr(x)


def _check_magnitude(fr, expr, text, output):
    right = fr.magnitude
    ws = [f.w for f in fr.corners if f.w] or [1.0]
    freqs = sorted({w * k for w in ws for k in (0.3, 1.0, 3.7)} | {1.0})
    rng = random.Random(3)
    syms = sorted((expr.free_symbols | right.free_symbols) - {OMEGA}, key=str)
    worst, err = None, 1e-9          # the probe where the two differ the most, relatively
    for w in freqs:
        vals = {s: sympy.Rational(rng.randint(50, 300), 100) for s in syms}
        vals[OMEGA] = sympy.nsimplify(w)
        a = complex(sympy.N(expr.xreplace(vals), 20))
        b = complex(sympy.N(right.xreplace(vals), 20))
        rel = abs(a - b) / max(abs(b), 1e-300)
        if not rel <= err:
            worst, err = (w, a, b), rel
    if worst is None:
        return Verdict(output, "frequency", [])
    w, a, b = worst
    if abs(a - b * b) <= 1e-9 * abs(b * b):
        msg = "You wrote |G(jw)|^2: the magnitude is its square root."
    elif abs(abs(a) - abs(b)) <= 1e-9 * abs(b):
        msg = "Your magnitude has the wrong sign somewhere: a magnitude is never negative."
    else:
        msg = (f"Your |G(jw)| is not the magnitude of G(jw): at w = {w:.4g} it gives "
               f"{a.real:.4g}, the right one {b.real:.4g}.")
    return Verdict(output, "frequency", [Finding(
        "magnitude", msg, term="|G(jw)|", expected=sympy.sstr(right), given=text,
        hint="Your |G(jw)| is wrong.")])


def check_frequency(problem, output, text, source=None):
    """Check a student's frequency-response answer for ``output`` (from the
    input ``source``; default: the sinusoidal input, else the first declared).

    Raises
    ------
    ExpressionError
        When the text cannot be read.
    ProblemError
        When the output has no frequency response (no input reaches it).
    """
    vocab = vocabulary(problem, output)
    if source is not None and source not in vocab.inputs:
        raise ProblemError(f"the input {source!r} is no source of the problem",
                           file=problem.file, key="--input",
                           hint=f"its sources are {', '.join(vocab.inputs)}")
    text = str(text)
    sol = solve(problem, outputs=[output], verify=False)
    responses = output_responses(sol, output)
    if source is not None:
        responses = [fr for fr in responses if fr.input == source]
    if not responses:
        raise ProblemError(f"no input reaches {output}: it has no frequency response",
                           file=problem.file, key="--output")
    fr = responses[0]
    for pattern, what in ((_CORNERS, "corners"), (_RESONANCE, "resonance"),
                          (_BANDWIDTH, "bandwidth"), (_DC, "dc_gain")):
        m = pattern.match(text)
        if m:
            items, unknown = _items(m.group(1), problem, vocab, what.replace("_", " "))
            if unknown:
                return Verdict(output, "frequency", unknown_findings(unknown, vocab))
            if what == "corners":
                return _check_corners(fr, items, output)
            if len(items) != 1:
                raise ExpressionError(f"the {what.replace('_', ' ')}: give one value")
            return _check_value(fr, items, output, what)
    m = _MAGNITUDE.match(text)
    body = m.group(1) if m else text
    if "=" in body:
        raise ExpressionError("the frequency response: write |G(jw)| = ..., corners: ..., "
                              "w_r = ..., w_B = ... or G(0) = ...")
    expr, unknown = _read(body, problem, vocab, "magnitude")
    if unknown:
        return Verdict(output, "frequency", unknown_findings(unknown, vocab))
    return _check_magnitude(fr, expr, body, output)
