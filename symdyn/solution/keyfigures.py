"""Key figures of a response: time constants, natural frequency, damping
ratio, classification, initial and final values, peak, overshoot, settling
and rise times, and the time span of the sketch.

Every time and value here comes from the roots or from the closed-form
response, never from a plot's samples: a peak is a zero of ``y'`` (found
by a sign change on a fine grid, then refined by bisection and Newton's
method on the closed-form derivatives), a settling time the last crossing
of the band, refined the same way. Each figure says how it was obtained.
"""

from __future__ import annotations

import math
from dataclasses import replace

import sympy

from ..model.elements import t
from ..lazyimport import lazy
from ..errors import SolveError
from .records import KeyFigures, Oscillation
from .response import derivative_values, numeric_exp_terms

__all__ = ["key_figures", "classify", "response_span", "SETTLING_BAND"]

np = lazy("numpy")

#: The settling band, as a fraction of the response's excursion.
SETTLING_BAND = 0.02


def _f(x):
    return float(sympy.N(x, 20))


def classify(roots):
    """A word for the character of the response, from its roots."""
    real = [(_f(r), m) for r, m in roots.real]
    pairs = [((_f(a), _f(b)), m) for (a, b), m in roots.pairs]
    n = sum(m for _, m in real) + 2 * sum(m for _, m in pairs)
    if n == 0:
        return "static"
    unstable = any(r > 1e-12 for r, _ in real) or any(a > 1e-12 for (a, _), _ in pairs)
    if unstable:
        return "unstable"
    if n == 1:
        return "first order"
    if pairs and any(abs(a) < 1e-12 for (a, _), _ in pairs):
        return "undamped"
    if n == 2:
        if pairs:
            return "underdamped"
        if any(m == 2 for _, m in real):
            return "critically damped"
        return "overdamped"
    return "oscillatory modes" if pairs else "non-oscillatory modes"


class _Curve:
    """y and its derivatives at any t, in closed form, vectorised in double
    precision over the exponential-polynomial terms (any other response
    through :func:`derivative_values`)."""

    def __init__(self, y):
        self.y = y
        try:
            self.terms = [(complex(a), {k: complex(c) for k, c in p.items()})
                          for a, p in numeric_exp_terms(y).items()]
        except (SolveError, TypeError, ValueError):
            self.terms = None

    def at(self, x, k=0):
        if self.terms is None:
            return derivative_values(self.y, k, [x])[0][k].real
        return self.grid([x], k)[0]

    def grid(self, ts, k=0):
        if self.terms is None:
            return [row[k].real for row in derivative_values(self.y, k, ts)]
        x = np.asarray(ts, dtype=float)
        total = np.zeros(x.shape, dtype=complex)
        for a, poly in self.terms:
            top = max(poly)
            # P^(m)(x) for m <= min(k, deg), by Horner on the differentiated coefficients
            for m in range(min(k, top) + 1):
                p = np.zeros(x.shape, dtype=complex)
                for j in range(top, m - 1, -1):
                    p = p * x + poly.get(j, 0) * math.perm(j, m)
                total += math.comb(k, m) * a ** (k - m) * p * np.exp(a * x)
        return list(total.real)


def _refine(f, df, a, b, fa):
    """A zero of f in [a, b] (a sign change): Newton's method kept inside the
    bracket, a bisection step wherever Newton would leave it."""
    x = 0.5 * (a + b)
    for _ in range(60):
        fx = f(x)
        if fx == 0:
            return x
        if (fx > 0) == (fa > 0):
            a, fa = x, fx
        else:
            b = x
        d = df(x) if df else 0.0
        step = fx / d if d else None
        if step is not None and a < x - step < b:
            if abs(step) <= 4e-16 * max(1.0, abs(x)):
                return x - step
            x = x - step
        else:
            x = 0.5 * (a + b)
        if b - a <= 4e-16 * max(1.0, abs(b)):
            return x
    return x


def _grid(span, shortest):
    """Sample times over [0, span] with at least 40 per shortest period."""
    n = 400
    if shortest:
        n = max(n, int(40 * span / shortest) + 1)
    n = min(n, 20000)
    return [span * i / n for i in range(n + 1)]


def _extrema(curve, ts, values, pick=None):
    """``[(t, y)]`` at the zeros of y' on the grid's span (t > 0): each
    bracketed by a sign change on the grid, refined only where ``pick``
    (a function of the grid's candidates) wants it (all by default)."""
    d1 = curve.grid(ts, 1)
    big = max([abs(v) for v in d1] + [1e-300])
    d1 = [0.0 if abs(v) <= 1e-12 * big else v for v in d1]     # round-off, not a slope
    brackets = []
    for i in range(len(ts) - 1):
        fa, fb = d1[i], d1[i + 1]
        if i == 0 and fa == 0:
            continue
        if fb == 0 or (fa > 0) != (fb > 0):
            brackets.append((i, max(values[i], values[i + 1], key=abs)))
    if pick is not None:
        brackets = pick(brackets)
    out = []
    for i, _ in brackets:
        a, b, fa, fb = ts[i], ts[i + 1], d1[i], d1[i + 1]
        x = b if fb == 0 else _refine(lambda s: curve.at(s, 1), lambda s: curve.at(s, 2),
                                      a, b, fa)
        if not out or abs(x - out[-1][0]) > 1e-12 * max(1.0, x):
            out.append((x, curve.at(x)))
    return out


def _band_exit(curve, final, band, ts):
    """The last time |y - final| crosses ``band`` on the grid, refined."""
    vals = [abs(v - final) - band for v in curve.grid(ts)]
    for i in range(len(ts) - 1, 0, -1):
        if vals[i - 1] > 0 >= vals[i] or vals[i - 1] >= 0 > vals[i]:
            # the side of the band crossed: where the response is outside it
            outside = ts[i - 1] if vals[i - 1] > 0 else ts[i]
            sign = 1.0 if curve.at(outside) >= final else -1.0

            def g(s, sign=sign):
                return sign * (curve.at(s) - final) - band

            def dg(s, sign=sign):
                return sign * curve.at(s, 1)
            return _refine(g, dg, ts[i - 1], ts[i], g(ts[i - 1]))
    return 0.0 if vals and vals[-1] <= 0 else None


def _first_crossing(curve, level, ts):
    vals = [v - level for v in curve.grid(ts)]
    for i in range(len(ts) - 1):
        if vals[i] == 0:
            return ts[i]
        if (vals[i] > 0) != (vals[i + 1] > 0):
            return _refine(lambda s: curve.at(s) - level, lambda s: curve.at(s, 1),
                           ts[i], ts[i + 1], vals[i])
    return None


def _envelope_time(y, final, band):
    """A time after which |y - final| < band, from a bound on the terms."""
    try:
        groups = numeric_exp_terms(y - final)
    except (SolveError, TypeError, ValueError):      # not an exponential polynomial
        return None
    terms = [(float(a.real), {k: abs(complex(c)) for k, c in p.items()})
             for a, p in groups.items()]
    if any(r >= 0 for r, p in terms if any(p.values())):
        return None
    fastest = max((-r for r, p in terms if any(p.values())), default=0.0)
    T = 0.01 / fastest if fastest > 0 else 1.0     # from a hundredth of the fastest time constant
    for _ in range(300):
        bound = sum(sum(c * T ** k for k, c in p.items()) * math.exp(r * T) for r, p in terms)
        if bound < band:
            return T
        T *= 1.5
    return None


def _present(roots, y):
    """``(roots, final)``: the characteristic roots whose modes the response
    holds (an uncancelled ODE may carry modes with zero coefficients), and
    the final value (None unless every term but a constant decays)."""
    try:
        groups = numeric_exp_terms(y)
    except (SolveError, TypeError, ValueError):
        return roots, None
    rates = [complex(a) for a, p in groups.items() if any(c != 0 for c in p.values())]

    def held(r):
        r = complex(r)
        if abs(r) <= 1e-12:                   # a constant mode: held unless y settles
            return False
        return any(abs(r - a) <= 1e-9 * max(1.0, abs(r)) for a in rates)

    final = None
    settles = all(a.real < -1e-12 for a in rates if abs(a) > 1e-12)
    const = [p for a, p in groups.items() if abs(complex(a)) <= 1e-12]
    if settles and all(max(p) == 0 for p in const):
        final = float(sum(complex(p.get(0, 0)).real for p in const))
    elif any(abs(complex(r)) <= 1e-12 for r, _ in roots.real) and not settles:
        return roots, None
    kept = replace(roots, real=[(r, m) for r, m in roots.real if held(r)],
                   pairs=[((a, b), m) for (a, b), m in roots.pairs
                          if held(complex(_f(a), _f(b)))])
    if final is None and any(abs(complex(r)) <= 1e-12 for r, _ in roots.real):
        kept = roots
    return kept, final


def _modes(roots):
    """``(real, oscillations, slow)``: real roots with multiplicities, the
    complex pairs as :class:`Oscillation` (slowest first), and the decay
    times of the stable modes."""
    real = [(_f(r), m) for r, m in roots.real]
    pairs = [((_f(a), _f(b)), m) for (a, b), m in roots.pairs]
    slow = [-1 / r for r, _ in real if r < -1e-12]
    osc = []
    for (a, b), _ in pairs:
        a = 0.0 if abs(a) < 1e-12 else a     # undamped, as classify has it (round-off)
        wn = math.hypot(a, b)
        osc.append(Oscillation(wn=wn, zeta=-a / wn, wd=b, sigma=a))
        if a < -1e-12:
            slow.append(-1 / a)
    osc.sort(key=lambda o: o.wn)
    return real, osc, slow


def response_span(roots, forcing):
    """The time over which a response shows what it does: five of its
    slowest decay times, three periods of its slowest oscillation or of
    the forcing, at most three growth times of a growing part. From the
    roots and the forcing alone (the checks sample it; a sketch may be
    given another span)."""
    real, osc, slow = _modes(roots)
    span = 5 * max(slow) if slow else None
    periods = [2 * math.pi / o.wd for o in osc if o.wd > 0]
    forcing_periods = []
    growth = [r for r, _ in real if r > 1e-12] + [o.sigma for o in osc if o.sigma > 1e-12]
    for a in sympy.preorder_traversal(forcing if forcing is not None else sympy.Integer(0)):
        if isinstance(a, (sympy.sin, sympy.cos, sympy.exp)) and a.args[0].has(t) and \
                a.args[0].is_polynomial(t):
            rate = sympy.Poly(sympy.expand(a.args[0]), t)
            c = rate.coeff_monomial(t) if rate.degree() == 1 else 0
            if not c:
                continue
            if isinstance(a, sympy.exp):
                if c.is_real and _f(c) > 1e-12:
                    growth.append(_f(c))
            else:
                forcing_periods.append(2 * math.pi / abs(_f(c)))
    if span is None:
        span = 3 * max(periods) if periods else 10.0
    if forcing_periods:
        span = max(span, 3 * max(forcing_periods))
    if growth:
        span = min(span, 3 / max(growth))
    return float(span)


def key_figures(res, t_end=None):
    """The :class:`KeyFigures` of a numerically solved output; ``t_end``
    (the problem's) overrides the span of the sketch."""
    sol = res.solution
    y = res.response
    roots, final = _present(sol.roots, y)
    real, osc, _ = _modes(roots)
    out = {"classification": classify(roots), "how": {}, "oscillations": tuple(osc),
           "order": sum(m for _, m in real) + 2 * sum(m for _, m in roots.pairs)}
    out["time_constants"] = tuple(-1 / r for r, _ in sorted(real, key=lambda rm: -rm[0])
                                  if r < -1e-12)
    if len(osc) == 1 and out["order"] == 2:
        out.update(wn=osc[0].wn, zeta=osc[0].zeta, wd=osc[0].wd)
    elif out["order"] == 2 and len(real) >= 1:
        rs = [r for r, m in real for _ in range(m)]
        if len(rs) == 2 and all(r < 0 for r in rs):
            wn = math.sqrt(rs[0] * rs[1])
            out.update(wn=wn, zeta=-(rs[0] + rs[1]) / (2 * wn))
    curve = _Curve(y)
    # the value at 0+ exactly (from the 0+ conditions), not read off the curve
    y0 = float(sympy.re(sympy.N(res.initial[0], 20))) if res.initial else curve.at(0.0)
    out.update(initial_value=y0, final_value=final)
    span = _f(t_end) if t_end is not None else response_span(roots, res.forcing)
    out["t_end"] = float(span)
    if final is not None and out["order"] > 0:
        periods = [2 * math.pi / o.wd for o in osc if o.wd > 0]
        _timing(out, curve, y, y0, final, span, periods, osc)
    return KeyFigures(**out)


def _timing(out, curve, y, y0, final, span, periods, osc):
    """Peak, overshoot, decrement, settling and rise times of a settling response."""
    how = out["how"]
    ts = _grid(span, min(periods) if periods else None)
    values = curve.grid(ts)
    scale = max([abs(v) for v in values] + [abs(final), 1e-300])
    step = final - y0
    has_step = abs(step) > 1e-9 * scale and abs(final) > 1e-9 * scale
    if has_step:
        # refine the three brackets that go furthest past the final value
        sign = math.copysign(1, step)

        def pick(brackets):
            return sorted(sorted(brackets, key=lambda b: -(b[1] - final) * sign)[:3])
        extrema = _extrema(curve, ts, values, pick)
    else:
        extrema = _extrema(curve, ts, values, lambda brackets: brackets[:1])
    if has_step:
        # the largest excursion past the final value, in the step's direction
        over = [(x, v) for x, v in extrema if (v - final) * step > 1e-12 * scale]
        if over:
            x, v = max(over, key=lambda p: (p[1] - final) * math.copysign(1, step))
            out.update(peak_time=x, peak_value=v, overshoot=(v - final) / step * 100)
            how["peak"] = how["overshoot"] = "exact (the largest zero of y' past the final value)"
        else:
            lo = _first_crossing(curve, y0 + 0.1 * step, ts)
            hi = _first_crossing(curve, y0 + 0.9 * step, ts)
            if lo is not None and hi is not None and hi > lo:
                out["rise_time"] = hi - lo
                how["rise_time"] = "exact (10 % to 90 % of the step, from the response)"
    elif extrema:
        # a response decaying to its final value from a disturbance: the first
        # peak, and the decay of one dominant oscillation
        x, v = extrema[0]
        out.update(peak_time=x, peak_value=v)
        how["peak"] = "exact (the first zero of y')"
        if len(osc) == 1 and osc[0].wd > 0 and osc[0].sigma < 0:
            o = osc[0]
            out["decrement"] = -o.sigma * 2 * math.pi / o.wd
            how["decrement"] = "exact (logarithmic decrement, 2 pi zeta / sqrt(1 - zeta^2))"
    excursion = abs(step) if has_step else max(abs(v - final) for v in values)
    if excursion <= 1e-12 * scale:
        return
    band = SETTLING_BAND * excursion
    end = _envelope_time(y, final, band)
    window = ts if end is None or end <= span else _grid(end, min(periods) if periods else None)
    ts_ = _band_exit(curve, final, band, window)
    if ts_ is not None and (end is not None or ts_ < 0.9 * window[-1]):
        out["settling_time"] = ts_
        how["settling_time"] = "exact (the last time the response leaves the 2 % band)"
    if out.get("zeta") is not None and out.get("wn") and 0 < out["zeta"] < 1:
        out["settling_estimate"] = 4 / (out["zeta"] * out["wn"])
        how["settling_estimate"] = "estimate 4/(zeta omega_n)"
