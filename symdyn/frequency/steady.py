"""The sinusoidal steady state and the transient, for a ``sin``/``cos`` input.

An input ``A sin(w0 t)`` through G gives the steady state
``|G(j w0)| A sin(w0 t + angle G(j w0))`` (``cos`` likewise): G(j w0)
exact, its modulus and angle exact (the angle the Bode phase's branch).
The transient is the rest of the response: when the sinusoid is the only
input that drives the output, the homogeneous solution with the constants
the solver fitted (found without the steady state), and the split is
checked by adding the two back and comparing with the response at
several times; with other inputs too, the response less the steady state,
the steady state checked by putting it into the ODE.
"""

from __future__ import annotations

import sympy

from ..model.elements import t
from .records import SteadyState, SteadyTerm
from .response import OMEGA, S, phase_degrees, sinusoidal_sources

__all__ = ["steady_state", "TIMES"]

#: The times (in units of the longest of 1/w0 and t_end/10) the split is checked at.
TIMES = (0.0, 0.37, 1.1, 2.9, 6.3, 10.0)


def _term(src, fr, subs):
    inp = src.input
    A = sympy.expand(inp.amplitude.xreplace(subs))
    w0 = sympy.expand(inp.frequency.xreplace(subs))
    if A.free_symbols or w0.free_symbols or not fr.numeric:
        return None
    G0 = sympy.cancel(fr.G.xreplace({S: sympy.I * w0}))
    if G0.has(sympy.zoo, sympy.oo, sympy.nan):
        return None
    re, im = sympy.re(G0), sympy.im(G0)
    gain = sympy.radsimp(sympy.sqrt(re**2 + im**2))
    phase = sympy.arg(G0) if G0 != 0 else sympy.Integer(0)
    bode = float(phase_degrees(fr, [float(w0)])[0])
    turns = round((bode - float(phase) * 180 / float(sympy.pi)) / 360)
    phase = phase + 2 * sympy.pi * turns
    f = sympy.sin if inp.shape == "sin" else sympy.cos
    term = A * gain * f(w0 * t + phase, evaluate=False)     # not sin(x - pi) = -sin(x)
    return SteadyTerm(source=src.name, shape=inp.shape, amplitude=A, w0=w0, gain=gain,
                      phase=phase, gain_value=float(gain),
                      phase_deg=float(phase) * 180 / float(sympy.pi), term=term)


def _value(expr, at):
    return complex(sympy.N(expr.xreplace({t: at}), 30))


def _derivatives(expr, n):
    out = [expr]
    for _ in range(n):
        out.append(sympy.diff(out[-1], t))
    return out


def steady_state(solution, name, responses):
    """The :class:`~.records.SteadyState` of one output (``responses``: its
    :func:`~.response.output_responses`), or None: no sinusoidal input
    reaches it, or its response has no closed form or no numbers."""
    res = solution.output(name)
    problem = solution.problem
    sol = res.solution
    y = res.response
    if sol is None or not isinstance(y, sympy.Expr):
        return None
    subs = problem.substitutions
    by_input = {fr.input: fr for fr in responses}
    terms = []
    for src in sinusoidal_sources(problem):
        if src.name in by_input:
            term = _term(src, by_input[src.name], subs)
            if term is None:
                return None
            terms.append(term)
    if not terms:
        return None
    ss = sympy.Add(*[tm.term for tm in terms])
    others = [src for src in problem.sources if src.name not in {tm.source for tm in terms}
              and any(c != 0 for c in res.ode_rhs.get(src.name, []))
              and (src.input.smooth_part() != 0 or src.input.impulse_area() != 0)]
    only = not others and sol.convolution is None
    w0 = max(float(tm.w0) for tm in terms)
    span = max(1 / w0, float(problem.t_end) / 10 if problem.t_end else 0.0, 1.0)
    times = [span * x for x in TIMES]
    scale = max(abs(_value(y, at)) for at in times) or 1.0
    # the steady state solves the ODE with the sinusoidal inputs alone
    lhs = res.ode_lhs
    dys = _derivatives(ss, len(lhs) - 1)
    forcing = sympy.Integer(0)
    for tm in terms:
        u = problem.element(tm.source).input.smooth_part().xreplace(subs)
        for k, c in enumerate(res.ode_rhs.get(tm.source, [])):
            if c != 0:
                forcing += c * sympy.diff(u, t, k)
    residual = sympy.Add(*[c * d for c, d in zip(lhs, dys) if c != 0]) - forcing
    size = max(abs(complex(c)) for c in lhs if c != 0) * max(tm.gain_value * abs(float(
        tm.amplitude)) for tm in terms) or 1.0
    error = max(abs(_value(residual, at)) for at in times) / size
    if only:
        transient = sympy.expand(sol.homogeneous.xreplace(sol.constants))
        error = max(error, max(abs(_value(transient + ss - y, at)) for at in times) / scale)
    else:
        transient = sympy.expand(y - sympy.expand(sympy.expand_trig(ss)))
    if not error < 1e-9:           # never printed unverified
        return None
    stable = all(sympy.re(p) < 0 for fr in responses for p in fr.poles)
    return SteadyState(output=name, terms=tuple(terms), steady=ss, transient=transient,
                       error=float(error), stable=bool(stable))


