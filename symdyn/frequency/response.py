"""The frequency response of a transfer function: G(jw), |G(jw)| and
angle G(jw) as formulas, the Bode factors, the straight-line asymptotes,
the DC gain and high-frequency slope, the peaks and the bandwidth, and the
exact curves sampled for the figure.

:func:`transfer_response` takes the two sides of G(s) as coefficient lists;
:func:`output_responses` takes a solved output and gives one record per
input that reaches it, the sinusoidal one (else the first declared) first.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import sympy

from .asymptotes import asymptotes, axis_range
from .factors import bode_factors, poly_expr
from .peaks import bandwidth, peaks, squared_magnitude
from .records import FrequencyResponse

__all__ = ["transfer_response", "output_responses", "frequency_on", "sinusoidal_sources",
           "OMEGA", "S", "SAMPLES", "sides", "phase_degrees", "magnitude_values"]

#: The frequency symbol of the formulas (printed as omega) and the Laplace variable.
OMEGA = sympy.Symbol("omega", positive=True)
S = sympy.Symbol("s")
#: Points of the exact curves, log-spaced over the figure's range.
SAMPLES = 401


def sinusoidal_sources(problem):
    """The sources whose input is ``sin`` or ``cos``, in declared order."""
    return [src for src in problem.sources if src.input.shape in ("sin", "cos")]


def frequency_on(problem):
    """``[solve] frequency_response = true``, or a sinusoidal input."""
    return bool(getattr(problem, "frequency_response", False) or sinusoidal_sources(problem))


def _parts(coeffs, w):
    """Real and imaginary parts of ``sum c_k (j w)^k``."""
    re = sympy.Add(*[c * (-1) ** (k // 2) * w**k for k, c in enumerate(coeffs) if k % 2 == 0])
    im = sympy.Add(*[c * (-1) ** (k // 2) * w**k for k, c in enumerate(coeffs) if k % 2 == 1])
    return re, im


def _modulus(re, im):
    if im == 0:
        return sympy.Abs(re)
    return sympy.sqrt(re**2 + im**2)


def _angle(f, w):
    """The phase (radians) of one Bode factor at s = j w, as a formula."""
    if f.kind == "first":
        a = sympy.atan(w / f.corner)
        return a if f.lhp is not False else -a
    if f.kind == "second":
        return sympy.atan2(2 * f.zeta * w / f.corner, 1 - w**2 / f.corner**2)
    re, im = _parts(sympy.Poly(f.expr, S).all_coeffs()[::-1], w)
    return sympy.atan2(im, re)


def _phase_formula(K, n0, factors, w):
    const = sympy.pi * sympy.Rational(n0, 2)
    if K.is_number and K < 0:
        const -= sympy.pi
    out = const
    for f in factors:
        if f.kind == "origin":
            continue
        sign = 1 if f.role == "zero" else -1
        out += sign * f.multiplicity * _angle(f, w)
    return out


def phase_degrees(fr, w):
    """The exact phase (degrees, continuous in w) at the frequencies ``w``
    (a numpy array), from the Bode factors of a numeric record."""
    w = np.asarray(w, dtype=float)
    K = float(fr.gain)
    out = np.full_like(w, (-180.0 if K < 0 else 0.0) + 90.0 * fr.origin)
    for f in fr.factors:
        if f.kind == "origin":
            continue
        sign = 1 if f.role == "zero" else -1
        if f.kind == "first":
            a = np.degrees(np.arctan(w / f.w)) * (1 if f.lhp else -1)
        else:
            a = np.degrees(np.arctan2(2 * f.zeta_value * w / f.w, 1 - (w / f.w) ** 2))
        out += sign * f.multiplicity * a
    return out


def magnitude_values(num, den, w):
    """|G(jw)| at the frequencies ``w`` from the two sides' coefficients."""
    w = np.asarray(w, dtype=float)
    jw = 1j * w
    n, n_scale = _value_and_scale(num, jw)
    d, d_scale = _value_and_scale(den, jw)
    # a value of round-off size against its terms is a zero (a pole or zero on
    # the jw axis at an irrational frequency is sampled at its float, where the
    # polynomial is 1e-16 of its terms, not 0: |G| infinite, or 0)
    pole = np.abs(d) <= ROUND_OFF * d_scale
    zero = np.abs(n) <= ROUND_OFF * n_scale
    with np.errstate(divide="ignore", invalid="ignore"):   # a pole on the jw axis: infinite
        mag = np.abs(n / np.where(pole, 1, d))
    return np.where(pole, np.inf, np.where(zero, 0.0, mag))


#: A polynomial's value at jw below this part of its terms' sum is 0.
ROUND_OFF = 1e-12


def _value_and_scale(coeffs, jw):
    """The polynomial ``sum coeffs[k] s^k`` at ``jw`` and the sum of its terms' moduli."""
    c = [complex(x) for x in reversed(coeffs)]
    return np.polyval(c, jw), np.polyval(np.abs(c), np.abs(jw))


def _samples(fr, num, den, extra):
    lo, hi = axis_range(fr.factors)
    grid = np.logspace(math.log10(lo), math.log10(hi), SAMPLES)
    marks = [x for x in extra if x is not None and lo < x < hi]
    w = np.unique(np.concatenate([grid, np.asarray(marks, dtype=float)]))
    with np.errstate(divide="ignore"):       # a zero on the jw axis: -inf dB
        mag = 20 * np.log10(magnitude_values(num, den, w))
    return {"w": [float(x) for x in w], "magnitude_db": [float(x) for x in mag],
            "phase_deg": [float(x) for x in phase_degrees(fr, w)]}


def _exact_number(c):
    """A coefficient as sympy: a float as the rational it prints as, an int exact."""
    if isinstance(c, bool):
        return sympy.Integer(int(c))
    if isinstance(c, float):
        return sympy.nsimplify(c)
    if isinstance(c, int):
        return sympy.Integer(c)
    return c


def transfer_response(num, den, *, output="y", input="u", numeric=True):
    """The :class:`~.records.FrequencyResponse` of ``G = sum num_k s^k /
    sum den_k s^k``; ``numeric``: every coefficient a number (exact)."""
    num = [_exact_number(c) for c in num]
    den = [_exact_number(c) for c in den]
    if numeric:                    # the denominator monic: G(jw) as G(s) is written
        lead = next((c for c in reversed(den) if c != 0), 1)
        num, den = [c / lead for c in num], [c / lead for c in den]
    w = OMEGA
    K, n0, factors, zeros, poles = bode_factors(num, den, S, numeric)
    nr, ni = _parts(num, w)
    dr, di = _parts(den, w)
    deg = (max((k for k, c in enumerate(num) if c != 0), default=0) -
           max((k for k, c in enumerate(den) if c != 0), default=0))
    dc = sympy.Integer(0) if n0 > 0 else (sympy.oo if n0 < 0 else K)
    fr = FrequencyResponse(
        output=output, input=input, s=S, w_symbol=w,
        G=poly_expr(num, S) / poly_expr(den, S),
        G_jw=(nr + sympy.I * ni) / (dr + sympy.I * di),
        magnitude=_modulus(nr, ni) / _modulus(dr, di),
        phase=_phase_formula(K, n0, factors, w), gain=K, origin=n0, factors=factors,
        dc_gain=dc, hf_slope=20 * deg, numeric=numeric, zeros=zeros, poles=poles)
    if not numeric:
        return fr
    dc_value = None if dc is sympy.oo else float(dc)
    mag, phase, segments = asymptotes(K, n0, factors)
    P, Q, x = squared_magnitude(num, den)
    found = peaks(P, Q, x)
    bw = bandwidth(P, Q, x) if dc_value not in (None, 0.0) else None
    note = None
    if dc_value is None:
        note = "infinite"
    elif dc_value == 0.0:
        note = "zero"
    elif bw is None:
        note = "never"
    fr = _with(fr, dc_gain_value=dc_value,
               dc_gain_db=None if not dc_value else 20 * math.log10(abs(dc_value)),
               asymptote_magnitude=mag, asymptote_phase=phase, segments=segments,
               peaks=found, bandwidth=bw, bandwidth_note=note)
    extra = [f.w for f in factors] + [p.w for p in found] + [bw]
    return _with(fr, samples=_samples(fr, num, den, extra))


def _with(fr, **changes):
    return replace(fr, **changes)


def sides(problem, tf):
    """``(num, den, numeric)`` of one :class:`~symdyn.solution.records.TransferFunction`:
    with every value given, the exact numeric coefficients; else the
    coefficients in the symbols (with the values there are put in)."""
    ode = tf.ode
    subs = problem.substitutions
    if tf.poles is not None:
        lhs, rhs = ode.numeric(subs)
        return list(rhs[tf.input]), list(lhs), True
    put = (lambda c: sympy.expand(c.xreplace(subs))) if subs else (lambda c: c)
    return [put(c) for c in ode.rhs[tf.input]], [put(c) for c in ode.lhs], False


def output_responses(solution, name):
    """The records of one solved output, one per input that reaches it:
    the sinusoidal source first (else the first declared), the others after."""
    res = solution.output(name)
    problem = solution.problem
    first = sinusoidal_sources(problem)
    order = [src.name for src in first] + [src.name for src in problem.sources
                                           if src not in first]
    out = []
    by_input = {tf.input: tf for tf in res.transfer}
    for u in order:
        tf = by_input.get(u)
        if tf is None:
            continue
        num, den, numeric = sides(problem, tf)
        if all(c == 0 for c in num):
            continue
        out.append(transfer_response(num, den, output=name, input=u, numeric=numeric))
    return out

