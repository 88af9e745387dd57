"""The geometry of the Bode figure and the pole-zero map, shared by their SVG
and TikZ drawings: axis ranges and round ticks, clipping of polylines to a
plotting area, the labels of marks in plain text turned into LaTeX math,
and a greedy placer of label boxes that keeps them off the curves, the
guides, the dots and one another (plain numbers; the drawings bring their
own units and text widths).

>>> mark_latex("ω_r = 3.16")
'\\\\omega_{r}=3.16'
>>> db_ticks(-47.3, 2.0)
[-60.0, -40.0, -20.0, 0.0, 20.0]
>>> degree_ticks(-180.0, 0.0)
[-180.0, -135.0, -90.0, -45.0, 0.0]
"""

from __future__ import annotations

import math
import re

from ...parsing.notation import GREEK_LETTERS
from .graph_geometry import Placer

__all__ = ["db_ticks", "degree_ticks", "decades", "clip_polyline", "mark_latex",
           "place_labels", "step_ticks"]

_UNICODE_GREEK = {v: k for k, v in GREEK_LETTERS.items() if not k.startswith("var")}
_UNICODE_MATH = {"\u00b7": "\\cdot", "\u00d7": "\\times", "\u2248": "\\approx",
                 "\u00b0": "^\\circ", "\u221a": "\\surd", "\u2264": "\\leq",
                 "\u2265": "\\geq", "\u221e": "\\infty", "\u00b1": "\\pm"}
_MINUS = "\u2212"


def step_ticks(lo, hi, steps, most=7):
    """Ticks at multiples of the first step of ``steps`` (then of twice the
    last, four times, ...) that covers [lo, hi] in at most ``most`` intervals,
    from the multiple at or below ``lo`` to the one at or above ``hi`` (the
    axis ends on ticks)."""
    steps = list(steps)
    while True:          # the steps given, then doubling the last
        step = steps.pop(0) if steps else step * 2
        a = math.floor(lo / step + 1e-3)      # a curve a thousandth of a step past a tick
        b = math.ceil(hi / step - 1e-3)       # ends there (clipped: no pixel of it)
        if b - a <= most:
            break
    if b == a:
        a, b = a - 1, b + 1
    return [float(k * step) for k in range(a, b + 1)]


def db_ticks(lo, hi):
    """Magnitude ticks: multiples of 20 dB when the range spans 40 dB or more,
    else of 1, 2, 5 or 10 dB (a flat curve gets 10 dB either side)."""
    if not hi - lo > 1e-9:
        return step_ticks(lo - 10.0, hi + 10.0, (10.0, 20.0))
    if hi - lo >= 40.0:
        return step_ticks(lo, hi, (20.0, 40.0, 100.0, 200.0, 500.0))
    return step_ticks(lo, hi, (1.0, 2.0, 5.0, 10.0, 20.0), most=6)


def degree_ticks(lo, hi):
    """Phase ticks: multiples of 45 degrees when the range spans 90 or more,
    else of 5, 10, 15 or 30 (a constant phase gets 45 either side)."""
    if not hi - lo > 1e-9:
        return step_ticks(lo - 45.0, hi + 45.0, (45.0,))
    if hi - lo >= 90.0:
        return step_ticks(lo, hi, (45.0, 90.0, 180.0, 360.0, 720.0), most=6)
    return step_ticks(lo, hi, (5.0, 10.0, 15.0, 30.0, 45.0), most=6)


def decades(lw0, lw1):
    """``(major, minor)``: the log10 positions of the labelled ticks (every
    decade in [lw0, lw1], or every other one beyond ten decades, with 2 and 5
    times a decade too when the range is under two decades) and of the
    unlabelled grid (2..9 times each decade)."""
    major = [float(k) for k in range(math.ceil(lw0 - 1e-9), math.floor(lw1 + 1e-9) + 1)]
    if len(major) > 11:
        major = [k for k in major if k % 2 == 0]
    minor = []
    for k in range(math.floor(lw0) - 1, math.ceil(lw1) + 1):
        for m in range(2, 10):
            x = k + math.log10(m)
            if lw0 - 1e-9 <= x <= lw1 + 1e-9:
                minor.append(x)
    if lw1 - lw0 < 2:
        major = sorted(set(major) | {x for x in minor
                                     if round(10 ** (x - math.floor(x + 1e-9))) in (2, 5)})
        minor = [x for x in minor if x not in major]
    return major, minor


def decade_label(x):
    """The label of the tick at log10 position ``x`` as LaTeX math: a plain
    number from 0.001 to 10000, else ``10^{k}`` (or ``m \\cdot 10^{k}``)."""
    k = math.floor(x + 1e-9)
    m = round(10 ** (x - k))
    if -3 <= k <= 4:
        v = m * 10.0 ** k
        return f"{v:.{max(0, -k)}f}"
    return f"10^{{{k}}}" if m == 1 else f"{m} \\cdot 10^{{{k}}}"


def _seg_clip(p, q, box):
    """The part of segment pq inside box (x0, y0, x1, y1), or None (Liang-Barsky)."""
    x0, y0, x1, y1 = box
    t0, t1 = 0.0, 1.0
    dx, dy = q[0] - p[0], q[1] - p[1]
    for pp, qq in ((-dx, p[0] - x0), (dx, x1 - p[0]), (-dy, p[1] - y0), (dy, y1 - p[1])):
        if pp == 0:
            if qq < 0:
                return None
        else:
            r = qq / pp
            if pp < 0:
                t0 = max(t0, r)
            else:
                t1 = min(t1, r)
            if t0 > t1:
                return None
    a = p if t0 == 0.0 else (p[0] + t0 * dx, p[1] + t0 * dy)
    b = q if t1 == 1.0 else (p[0] + t1 * dx, p[1] + t1 * dy)
    return a, b


def clip_polyline(pts, box):
    """The runs of a polyline inside box (x0, y0, x1, y1): split where a point
    is not finite or the line leaves the box, each run a list of points."""
    runs, run = [], []
    for p, q in zip(pts, pts[1:]):
        if not all(map(math.isfinite, (*p, *q))):
            if run:
                runs.append(run)
            run = []
            continue
        seg = _seg_clip(p, q, box)
        if seg is None:
            if run:
                runs.append(run)
            run = []
            continue
        a, b = seg
        if run and (abs(run[-1][0] - a[0]) > 1e-12 or abs(run[-1][1] - a[1]) > 1e-12):
            runs.append(run)
            run = []
        if not run:
            run = [a]
        run.append(b)
        if b != q:
            runs.append(run)
            run = []
    if run:
        runs.append(run)
    if len(pts) == 1 and all(map(math.isfinite, pts[0])):
        x, y = pts[0]
        if box[0] <= x <= box[2] and box[1] <= y <= box[3]:
            runs.append([pts[0]])
    return runs


_TOKEN = re.compile(r"\s+|(?:[A-Za-z]+|[\u0370-\u03ff])(?:_[A-Za-z0-9]+)?|[0-9.]+|.", re.S)


def mark_latex(label):
    """A mark's plain-text label as LaTeX math: Greek letters as commands,
    ``x_r`` as ``x_{r}``, words of two or more letters upright, spaces kept
    only beside words, the minus sign as ``-``, a few signs (``·``, ``×``,
    ``≈``, ``°``, ``√``, ``≤``, ``≥``, ``∞``, ``±``) as their commands;
    another character beyond ASCII is a ValueError (it would not compile)."""
    out, prev_word, pending = [], False, False
    for tok in _TOKEN.findall(label.replace(_MINUS, "-")):
        if tok.isspace():
            pending = True
            continue
        head, _, sub = tok.partition("_")
        if tok[0] in _UNICODE_GREEK:
            tex, word = "\\" + _UNICODE_GREEK[tok[0]] + (f"_{{{sub}}}" if sub else ""), False
        elif tok[0].isalpha():
            word = len(head) > 1
            tex = (f"\\mathrm{{{head}}}" if word else head) + (f"_{{{sub}}}" if sub else "")
        elif tok in "{}\\#$%&~^":
            tex, word = {"{": "\\{", "}": "\\}", "\\": "\\backslash ", "#": "\\#",
                         "$": "\\$", "%": "\\%", "&": "\\&", "~": "\\sim ",
                         "^": "\\hat{}"}[tok], False
        elif tok in _UNICODE_MATH:
            tex, word = _UNICODE_MATH[tok], False
        elif not tok.isascii():
            raise ValueError(f"a Bode mark's label {label!r}: no LaTeX for {tok!r}")
        else:
            tex, word = tok, False
        if pending and (word or prev_word):
            out.append("\\ ")
        elif out and re.search(r"\\[A-Za-z]+$", out[-1]) and tex[0].isalpha():
            out.append(" ")
        out.append(tex)
        prev_word, pending = word, False
    return "".join(out).strip()


def _inside(box, area):
    return area[0] <= box[0] and box[2] <= area[2] and area[1] <= box[1] and box[3] <= area[3]


def place_labels(items, lines, dots, area, gap):
    """Centres of label boxes, one per item ``(x, y, w, h)`` (the mark's dot at
    (x, y) on the curve and its label's size), in the drawing's own units
    with y growing upwards. Each box is the first free one of: beside the dot
    in its four quadrants, then beside the mark's vertical guide at heights
    from the top of ``area`` down; free means inside ``area``, off the
    ``lines`` (polylines), the ``dots`` (boxes) and the boxes placed before.
    ``(centre, True)``, or the first candidate and False when none is free."""
    placer = Placer()
    for pts in lines:
        placer.add_line(pts)
    for d in dots:
        placer.add_box(d)
    out = []
    x0, y0, x1, y1 = area
    for x, y, w, h in items:
        cands = [(x + gap + w / 2, y + gap + h / 2), (x - gap - w / 2, y + gap + h / 2),
                 (x + gap + w / 2, y - gap - h / 2), (x - gap - w / 2, y - gap - h / 2)]
        n = 24
        for i in range(n + 1):
            cy = y1 - gap - h / 2 - i * (y1 - y0 - 2 * gap - h) / n
            cands += [(x + gap + w / 2, cy), (x - gap - w / 2, cy)]
        for i in range(1, 13):         # further out, for crowded corners
            for dx in (i * w / 3, -i * w / 3):
                for j in range(n + 1):
                    cy = y1 - gap - h / 2 - j * (y1 - y0 - 2 * gap - h) / n
                    cands.append((x + dx + (gap + w / 2) * (1 if dx > 0 else -1), cy))
        placed = None
        for cx, cy in cands:
            box = (cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2)
            if _inside(box, area) and placer.free(box):
                placer.add_box(box)
                placed = ((cx, cy), True)
                break
        out.append(placed or (cands[0], False))
    return out
