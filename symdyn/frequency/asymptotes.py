"""The straight-line (asymptotic) Bode magnitude and phase.

Magnitude: ``20 log10|K| + 20 n0 log10 w`` below every corner, each
factor adding its ``slope_change`` (dB/decade) above its corner. Phase:
``angle K + 90 n0`` degrees at low frequency, each factor adding its
``phase_change`` along a straight line in log w from a decade below its
corner to a decade above (45 degrees a decade for a first-order factor, 90
for a second-order one). The figure's range runs from the decade below
the decade of the lowest corner to the decade above that of the highest.
"""

from __future__ import annotations

import math

from .records import Segment

__all__ = ["Asymptotes", "asymptotes", "axis_range"]


def axis_range(factors):
    """``(w_lo, w_hi)``: whole decades, one beyond the corners on each side."""
    ws = [f.w for f in factors if f.kind in ("first", "second")]
    if not ws:
        return 0.1, 10.0
    lo = 10.0 ** (math.floor(math.log10(min(ws))) - 1)
    hi = 10.0 ** (math.ceil(math.log10(max(ws))) + 1)
    return lo, hi


class Asymptotes:
    """The straight lines of one transfer function (numbers only)."""

    def __init__(self, K, n0, factors):
        self.K = float(K)
        self.n0 = n0
        self.corners = [f for f in factors if f.kind in ("first", "second")]
        self.phase0 = (-180.0 if self.K < 0 else 0.0) + 90.0 * n0

    def magnitude(self, w):
        """The straight-line magnitude at w > 0, in dB."""
        lw = math.log10(w)
        db = 20 * math.log10(abs(self.K)) + 20 * self.n0 * lw
        for f in self.corners:
            if w > f.w:
                db += f.slope_change * (lw - math.log10(f.w))
        return db

    def slope(self, w):
        """The slope just above w (dB/decade)."""
        return 20 * self.n0 + sum(f.slope_change for f in self.corners if f.w <= w)

    def phase(self, w):
        """The straight-line phase at w (degrees); w = 0 and None (infinity) allowed."""
        if w is None:
            return self.phase0 + sum(f.phase_change for f in self.corners)
        if w == 0:
            return self.phase0
        lw = math.log10(w)
        out = self.phase0
        for f in self.corners:
            part = min(max((lw - math.log10(f.w) + 1) / 2, 0.0), 1.0)
            out += f.phase_change * part
        return out


def _clean(x):
    """A float rounded off its last bits (0.30000000000000004 -> 0.3)."""
    return float(f"{x:.12g}")


def asymptotes(K, n0, factors):
    """``(magnitude, phase, segments)``: the break points ``(w, dB)`` and
    ``(w, deg)`` over :func:`axis_range`, and the magnitude's segments."""
    a = Asymptotes(K, n0, factors)
    lo, hi = axis_range(factors)
    corners = sorted({f.w for f in a.corners})
    mag = tuple((_clean(w), _clean(a.magnitude(w))) for w in [lo, *corners, hi])
    events = {lo, hi}
    for f in a.corners:
        events |= {f.w / 10, f.w * 10}
    phase = tuple((_clean(w), _clean(a.phase(w))) for w in sorted(events) if lo <= w <= hi)
    bounds = [0.0, *corners, None]
    segments = []
    for w0, w1 in zip(bounds, bounds[1:]):
        db = a.magnitude(w0) if w0 > 0 else (20 * math.log10(abs(a.K)) if n0 == 0 else None)
        segments.append(Segment(w_from=w0, w_to=w1, slope=a.slope(w0) if w0 > 0 else 20 * n0,
                                db_from=None if db is None else _clean(db),
                                phase_from=_clean(a.phase(w0)),
                                phase_to=_clean(a.phase(w1))))
    return mag, phase, tuple(segments)
