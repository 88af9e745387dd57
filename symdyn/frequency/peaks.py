"""The peaks and the bandwidth of |G(jw)|, solved, never sampled.

With numbers, ``|G(jw)|^2 = P(x)/Q(x)`` with ``x = w^2``, ``P`` and ``Q``
polynomials with exact (rational) coefficients. Its stationary points at
w > 0 are the positive real roots of ``R = P' Q - P Q'`` (``d|G|^2/dw =
2 w R / Q^2``); a peak is one where R changes from + to -, found from the
sign of R between the isolated roots (sympy's ``real_roots``, exact); a
root of Q too (a pole on the jw axis, where |G| is infinite) is none. The
-3 dB bandwidth is the lowest positive root of ``2 P - |G(0)|^2 Q``.
"""

from __future__ import annotations

import sympy

from .records import Peak

__all__ = ["squared_magnitude", "peaks", "bandwidth", "positive_roots"]

_DIGITS = 30


def _side_squared(coeffs, x):
    """``|N(jw)|^2`` of ``N = sum c_k s^k`` as a polynomial in ``x = w^2``."""
    w = sympy.Symbol("w", positive=True)
    re = sympy.Add(*[c * (-1) ** (k // 2) * w**k for k, c in enumerate(coeffs) if k % 2 == 0])
    im = sympy.Add(*[c * (-1) ** (k // 2) * w**k for k, c in enumerate(coeffs) if k % 2 == 1])
    p = sympy.Poly(sympy.expand(re**2 + im**2), w)
    out = sympy.Integer(0)
    for (k,), c in p.terms():
        out += c * x ** (k // 2)
    return sympy.Poly(out, x)


def squared_magnitude(num, den):
    """``(P, Q, x)``: ``|G(jw)|^2 = P(x)/Q(x)`` with ``x = w^2``."""
    x = sympy.Symbol("x", positive=True)
    return _side_squared(num, x), _side_squared(den, x), x


def positive_roots(poly):
    """The distinct positive real roots of ``poly`` (ascending), each as
    ``(exact or 30-digit value, multiplicity)``."""
    if poly.is_zero or poly.degree() <= 0:
        return []
    if poly.domain.is_QQ or poly.domain.is_ZZ:
        out = []
        for f, m in poly.sqf_list()[1]:
            for r in sympy.real_roots(f):
                if r > 0:
                    out.append((r, m))
        return sorted(out, key=lambda rm: rm[0].evalf(_DIGITS))
    found = {}
    for r in poly.nroots(n=_DIGITS, maxsteps=200):
        if abs(sympy.im(r)) < 1e-20 * max(1, abs(r)) and sympy.re(r) > 0:
            found[sympy.re(r)] = found.get(sympy.re(r), 0) + 1
    return sorted(found.items(), key=lambda rm: rm[0])


def _value(r):
    return sympy.Float(r.evalf(_DIGITS + 10), _DIGITS + 10) if not r.is_Float else r


def _between(a, b):
    """An exact rational strictly between two positive roots' values."""
    return sympy.Rational((_value(a) + _value(b)) / 2)


def _above_zero(Q, v):
    """Q(v) > 0 beyond rounding: Q = |den(jw)|^2 is never negative, and a pole on the
    axis of float coefficients (a linearized model's) can leave Q's double root a pair
    of complex roots, Q(v) a rounding's size, zero or below."""
    q = Q(v)
    if Q.domain.is_Exact:
        return q > 0
    size = sum(abs(c) * abs(v) ** k for (k,), c in Q.terms())
    return q > 1e-9 * size


def peaks(P, Q, x):
    """The local maxima of |G(jw)| at w > 0, ascending in w."""
    R = P.diff(x) * Q - P * Q.diff(x)
    roots = positive_roots(R)
    if not roots:
        return ()
    values = [r for r, _ in roots]
    tests = [sympy.Rational(_value(values[0]) / 2)]
    tests += [_between(a, b) for a, b in zip(values, values[1:])]
    tests.append(sympy.Rational(_value(values[-1]) * 2))
    signs = [sympy.sign(R(t_)) for t_ in tests]
    # a pole on the jw axis (Q = 0: |G| infinite there) is no peak of a finite height
    axis = [_value(r) for r, _ in positive_roots(Q)]
    out = []
    for i, (r, m) in enumerate(roots):
        if any(abs(_value(r) - a) <= 1e-25 * abs(a) for a in axis):
            continue
        if signs[i] > 0 and signs[i + 1] < 0:
            v = _value(r)
            if not _above_zero(Q, v):      # a pole on the axis its float roots missed
                continue
            M = sympy.sqrt(P(v) / Q(v))
            out.append(Peak(w=float(sympy.sqrt(v)), M=float(M)))
    return tuple(out)


def bandwidth(P, Q, x):
    """The lowest w > 0 where |G(jw)|^2 = |G(0)|^2 / 2, or None (no finite
    nonzero gain at w = 0, or it never falls to half its square)."""
    p0, q0 = P(0), Q(0)
    if q0 == 0 or p0 == 0:
        return None
    S = 2 * P * q0 - Q * p0
    roots = positive_roots(S)
    if not roots:
        return None
    return float(sympy.sqrt(_value(roots[0][0])))
