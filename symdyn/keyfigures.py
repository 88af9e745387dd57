"""Key figures of a response: time constants, natural frequency, damping
ratio, classification, initial and final values, peak and overshoot, and
the time span of the sketch.
"""

from __future__ import annotations

import math

import sympy

from .elements import t
from .response import sample, value_at_zero

__all__ = ["key_figures", "classify"]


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


def key_figures(res, t_end=None):
    """Key figures of a numerically solved output (a dict of plain numbers)."""
    sol = res.solution
    roots = sol.roots
    y = res.response
    out = {"classification": classify(roots), "time_constants": [], "order": 0}
    real = [(_f(r), m) for r, m in roots.real]
    pairs = [((_f(a), _f(b)), m) for (a, b), m in roots.pairs]
    out["order"] = sum(m for _, m in real) + 2 * sum(m for _, m in pairs)
    slow = []
    for r, _ in real:
        if r < -1e-12:
            out["time_constants"].append(-1 / r)
            slow.append(-1 / r)
    osc = []
    for (a, b), _ in pairs:
        wn = math.hypot(a, b)
        osc.append({"wn": wn, "zeta": -a / wn, "wd": b, "sigma": a})
        if a < -1e-12:
            slow.append(-1 / a)
    out["oscillations"] = osc
    if len(osc) == 1 and out["order"] == 2:
        out.update(wn=osc[0]["wn"], zeta=osc[0]["zeta"], wd=osc[0]["wd"])
    elif out["order"] == 2 and len(real) >= 1:
        rs = [r for r, m in real for _ in range(m)]
        if len(rs) == 2 and all(r < 0 for r in rs):
            wn = math.sqrt(rs[0] * rs[1])
            out.update(wn=wn, zeta=-(rs[0] + rs[1]) / (2 * wn))
    stable = out["classification"] not in ("unstable", "undamped") and \
        not any(abs(r) <= 1e-12 for r, _ in real)
    y0 = complex(sympy.N(value_at_zero(sol), 20)).real
    out["initial_value"] = y0
    yp = sol.particular
    final = None
    if stable and not yp.has(t):
        final = _f(yp)
    out["final_value"] = final
    # time span of the sketch
    span = 5 * max(slow) if slow else None
    periods = [2 * math.pi / o["wd"] for o in osc if o["wd"] > 0]
    # the forcing's frequencies, and its growth rates (e^{a t}, a > 0)
    forcing_periods = []
    growth = [r for r, _ in real if r > 1e-12] + [a for (a, _), _ in pairs if a > 1e-12]
    for a in sympy.preorder_traversal(res.forcing):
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
    # a growing response (an unstable mode, or a growing input) is sketched
    # over three of its growth times
    if growth:
        span = min(span, 3 / max(growth))
    if t_end is not None:
        span = _f(t_end)
    out["t_end"] = float(span)
    # peak and overshoot for oscillatory responses that settle
    out["peak_time"] = out["peak_value"] = out["overshoot"] = None
    if final is not None and osc:
        import numpy as np      # numpy is imported only when a peak is sought
        ts = np.linspace(0, span, 4001)
        vals = sample(y, ts)
        step = final - y0
        if abs(step) > 1e-12:
            k = int(np.argmax(vals * np.sign(step)))
            if 0 < k < len(ts) - 1:
                peak = vals[k]
                over = (peak - final) / step * 100
                if over > 1e-6:
                    out.update(peak_time=float(ts[k]), peak_value=float(peak),
                               overshoot=float(over))
    return out
