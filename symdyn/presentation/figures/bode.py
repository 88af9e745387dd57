"""The Bode figure: magnitude in dB over phase in degrees against log ω, from
plain numbers (:class:`BodeCurves`), as SVG (:func:`bode_svg`) and as a TikZ
picture for the LaTeX sheet (:func:`bode_tikz`), the two drawn alike.

Two panels share the ω axis (log10 of the samples' range, a grid line at
each decade and lighter ones at 2..9 times it, the decades labelled).
Their y axes end on round ticks: multiples of 20 dB when the magnitude
spans 40 dB or more (else 1, 2, 5 or 10 dB), of 45 degrees when the phase
spans 90 or more (else 5, 10, 15 or 30). The exact curve is solid; the
straight-line asymptotes are dashed, drawn through their break points and
clipped to the plotting area (a break point beyond the samples' range
bounds its segment's slope; the lines are not extended past the first and
last break points). Each mark gets a dotted vertical guide through both
panels and a dot on both curves at its ω (the curve interpolated linearly
in log ω between samples); corners a small dot, the resonance a larger
one, the bandwidth an open circle. Its label is placed in the magnitude
panel by :func:`symdyn.presentation.figures.bode_layout.place_labels`:
beside the dot, else beside its guide, off the curves, the guides, the
dots and the other labels (resonance first, then bandwidth, then corners
by ω). A magnitude that is not finite (a zero on the jω axis) breaks the
curve; the magnitude axis spans at most :data:`MAX_DB` below the largest
value, the curve clipped to it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..text.texwidth import tex_width
from .bode_layout import clip_polyline, db_ticks, decade_label, decades, degree_ticks, \
    mark_latex, place_labels
from .svg import Canvas, Run, label_runs, math_runs, text_width

__all__ = ["BodeMark", "BodeCurves", "bode_svg", "bode_tikz", "bode_panels", "MAX_DB"]

MAX_DB = 240.0           #: the magnitude axis's largest span below the curve's maximum
KINDS = ("corner", "resonance", "bandwidth")
MAG_LABEL = r"$|G(j\omega)|$ (dB)"
PHASE_LABEL = r"$\angle G(j\omega)$ (deg)"
X_LABEL = r"$\omega$ (rad/s)"


@dataclass(frozen=True)
class BodeMark:
    """A frequency marked on the figure."""

    w: float          #: rad/s
    label: str        #: plain text, e.g. "ω = 2" or "ω_r = 3.16"
    kind: str         #: "corner" | "resonance" | "bandwidth"


@dataclass(frozen=True)
class BodeCurves:
    """The numbers of a Bode figure."""

    w: tuple[float, ...]             #: rad/s, increasing, log-spaced samples of the exact curve
    magnitude_db: tuple[float, ...]  #: 20 log10 |G(jω)|
    phase_deg: tuple[float, ...]     #: unwrapped phase, degrees
    asymptote_magnitude: tuple[tuple[float, float], ...]  #: (w, dB) break points
    asymptote_phase: tuple[tuple[float, float], ...]      #: (w, deg) break points
    marks: tuple[BodeMark, ...]


def _interp(xs, ys, x):
    """ys at x, linear between the samples (nan outside or across a gap)."""
    if not xs or x < xs[0] - 1e-12 or x > xs[-1] + 1e-12:
        return math.nan
    lo, hi = 0, len(xs) - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if xs[mid] <= x:
            lo = mid
        else:
            hi = mid
    if hi == lo or xs[hi] == xs[lo]:
        return ys[lo]
    f = (x - xs[lo]) / (xs[hi] - xs[lo])
    return ys[lo] + f * (ys[hi] - ys[lo])


def _asymptote(points, lw0, lw1):
    """The break points as (log10 w, value), clipped in ω to [lw0, lw1]."""
    pts = [(math.log10(w), float(v)) for w, v in points if w > 0 and math.isfinite(v)]
    out = []
    for p, q in zip(pts, pts[1:]):
        for seg in clip_polyline([p, q], (lw0, -math.inf, lw1, math.inf)):
            for pt in seg:
                if not out or out[-1] != pt:
                    out.append(pt)
    if len(pts) == 1 and lw0 <= pts[0][0] <= lw1:
        out = pts
    return out


def bode_panels(curves):
    """The figure in data units: for each panel (magnitude, phase) its
    curve and asymptote as (log10 w, value) points, its y range and ticks;
    the x range and ticks; the marks with their values on both curves."""
    w = [float(v) for v in curves.w]
    if len(w) < 2 or not all(b > a > 0 for a, b in zip(w, w[1:])) or w[0] <= 0:
        raise ValueError("a Bode figure needs at least two increasing, positive frequencies")
    lx = [math.log10(v) for v in w]
    lw0, lw1 = lx[0], lx[-1]
    panels = []
    for values, asym, ticks in ((curves.magnitude_db, curves.asymptote_magnitude, db_ticks),
                                (curves.phase_deg, curves.asymptote_phase, degree_ticks)):
        ys = [float(v) for v in values]
        line = _asymptote(asym, lw0, lw1)
        finite = [v for v in ys if math.isfinite(v)] + [v for _, v in line]
        if not finite:
            finite = [0.0]
        hi = max(finite)
        lo = min(finite)
        if ticks is db_ticks:
            lo = max(lo, hi - MAX_DB)
        yt = ticks(lo, hi)
        panels.append({"curve": list(zip(lx, ys)), "asymptote": line,
                       "y0": yt[0], "y1": yt[-1], "yticks": yt})
    major, minor = decades(lw0, lw1)
    marks = []
    order = {"resonance": 0, "bandwidth": 1, "corner": 2}
    for m in sorted(curves.marks, key=lambda m: (order.get(m.kind, 3), m.w)):
        if m.kind not in KINDS:
            raise ValueError(f"a Bode mark's kind is one of {', '.join(KINDS)}, not {m.kind!r}")
        if not m.w > 0:
            continue
        x = math.log10(m.w)
        if not lw0 - 1e-9 <= x <= lw1 + 1e-9:
            continue
        marks.append({"x": x, "kind": m.kind, "latex": mark_latex(m.label),
                      "values": [_interp(lx, [v for _, v in p["curve"]], x) for p in panels]})
    return {"x0": lw0, "x1": lw1, "xmajor": major, "xminor": minor,
            "xlabels": [decade_label(x) for x in major], "panels": panels, "marks": marks}


def _tick_runs(s, unit=""):
    """Runs of a tick label's LaTeX (a number, ``10^{k}``), minus signs typeset."""
    return [Run(r.text.replace("-", "\u2212"), False, r.level) for r in math_runs(s)] + \
        ([Run(unit, False, 0)] if unit else [])


def _num(v):
    return f"{v:.0f}" if abs(v - round(v)) < 1e-9 else f"{v:g}"


W_SVG = 403.0
MAG_H, PHASE_H, GAP = 150.0, 120.0, 36.0       # px: the plotting areas and the space between
LABEL_SIZE = 9.0


def bode_svg(curves, *, magnitude_label=MAG_LABEL, phase_label=PHASE_LABEL, xlabel=X_LABEL,
             title=None):
    """The Bode figure as SVG. The labels are text mixing ``$math$`` (as the
    sketch's): ``magnitude_label`` and ``phase_label`` the y axes' (the
    transfer function's name goes there, e.g. ``r"$|X/F|$ (dB)"``),
    ``xlabel`` the ω axis's; ``title`` a line above the figure."""
    d = bode_panels(curves)
    ylabels = [[_num(v) for v in p["yticks"]] for p in d["panels"]]
    label_w = max(text_width(_tick_runs(s, "\u00b0"), 9) for row in ylabels for s in row)
    left, right = 30 + label_w, W_SVG - 12
    top = 10.0 + (16.0 if title else 0.0)
    boxes = [(top, top + MAG_H), (top + MAG_H + GAP, top + MAG_H + GAP + PHASE_H)]
    H = boxes[1][1] + 36
    cv = Canvas(W_SVG, H)
    x0, x1 = d["x0"], d["x1"]

    def px(p, x, y):
        t, b = boxes[p]
        q = d["panels"][p]
        return (left + (x - x0) / (x1 - x0) * (right - left),
                b - (y - q["y0"]) / (q["y1"] - q["y0"]) * (b - t))

    if title:
        cv.text((left + right) / 2, 6, label_runs(title), size=10, anchor="middle", valign="top")
    names = ("magnitude", "phase")
    for i, (p, (t, b)) in enumerate(zip(d["panels"], boxes)):
        for x in d["xminor"]:
            cv.polyline([px(i, x, p["y0"]), px(i, x, p["y1"])], color="#f0f0f0", width=0.5)
        for x in d["xmajor"]:
            cv.polyline([px(i, x, p["y0"]), px(i, x, p["y1"])], color="#d6d6d6", width=0.6)
        for v in p["yticks"][1:-1]:
            cv.polyline([px(i, x0, v), px(i, x1, v)], color="#e0e0e0", width=0.6)
        cv.polyline([(left, t), (left, b), (right, b), (right, t), (left, t)], width=0.8)
        for x, s in zip(d["xmajor"], d["xlabels"]):
            xx, yy = px(i, x, p["y0"])
            cv.polyline([(xx, yy), (xx, yy + 3.5)], width=0.8)
            edge = "start" if abs(x - x0) < 1e-9 else "end" if abs(x - x1) < 1e-9 else "middle"
            cv.text(xx, yy + 5, _tick_runs(s), size=9, anchor=edge, valign="top", cls="xtick")
        unit = "" if i == 0 else "\u00b0"
        for v, s in zip(p["yticks"], ylabels[i]):
            xx, yy = px(i, x0, v)
            cv.polyline([(xx, yy), (xx - 3.5, yy)], width=0.8)
            cv.text(xx - 5, yy, _tick_runs(s, unit), size=9, anchor="end", valign="center",
                    cls=f"{names[i]}-ytick")
        cv.text(12, (t + b) / 2, label_runs((magnitude_label, phase_label)[i]), size=10,
                anchor="middle", valign="center", rotate=-90)
    cv.text((left + right) / 2, H - 6, label_runs(xlabel), size=10, anchor="middle")
    area = [(left, t, right, b) for t, b in boxes]
    drawn = []                   # pixel polylines, for the labels to keep off
    for i, p in enumerate(d["panels"]):
        box = (x0, p["y0"], x1, p["y1"])
        for run in clip_polyline(p["asymptote"], box):
            pts = [px(i, *q) for q in run]
            cv.polyline(pts, color="#555", width=0.9, dash=(5, 3), cls=f"{names[i]}-asymptote")
            drawn.append((i, pts))
        for run in clip_polyline(p["curve"], box):
            pts = [px(i, *q) for q in run]
            cv.polyline(pts, width=1.6, cap="round", cls=names[i])
            drawn.append((i, pts))
    dots = []
    for m in d["marks"]:
        xx = px(0, m["x"], 0)[0]
        cv.polyline([(xx, boxes[0][0]), (xx, boxes[0][1])], color="#808080", width=0.8,
                    dash=(1.2, 2), cls="guide")
        cv.polyline([(xx, boxes[1][0]), (xx, boxes[1][1])], color="#808080", width=0.8,
                    dash=(1.2, 2), cls="guide")
        drawn.append((0, [(xx, boxes[0][0]), (xx, boxes[0][1])]))
    for m in d["marks"]:
        for i, v in enumerate(m["values"]):
            if not math.isfinite(v) or not d["panels"][i]["y0"] <= v <= d["panels"][i]["y1"]:
                continue
            xx, yy = px(i, m["x"], v)
            _svg_dot(cv, xx, yy, m["kind"], f"{names[i]}-mark")
            if i == 0:
                dots.append((xx - 3, yy - 3, xx + 3, yy + 3))
    # the labels: y up for the placer (negated pixels)
    items, runs = [], []
    for m in d["marks"]:
        r = [Run(q.text.replace("-", "\u2212"), q.italic, q.level) for q in math_runs(m["latex"])]
        runs.append(r)
        v = m["values"][0]
        xx, yy = px(0, m["x"], v if math.isfinite(v) else d["panels"][0]["y0"])
        items.append((xx, -yy, text_width(r, LABEL_SIZE) + 2, LABEL_SIZE * 1.25 + 2))
    lines = [[(a, -b) for a, b in pts] for i, pts in drawn if i == 0]
    t, b = boxes[0]
    placed = place_labels(items, lines, [(a, -d_, c, -b_) for a, b_, c, d_ in dots],
                          (left + 1, -b + 1, right - 1, -t - 1), 3.0)
    for r, ((cx, cy), _) in zip(runs, placed):
        cv.text(cx, -cy, r, size=LABEL_SIZE, anchor="middle", valign="center", cls="mark-label")
    return cv.svg()


def _svg_dot(cv, x, y, kind, cls):
    if kind == "bandwidth":
        cv.circle(x, y, 2.4, fill="#fff", stroke="#000", width=1.0, cls=cls)
    else:
        cv.circle(x, y, 2.4 if kind == "resonance" else 1.9, cls=cls)


TIKZ_WIDTH = 11.5        #: cm, the plotting area's width in the LaTeX sheet
TIKZ_MAG_H, TIKZ_PHASE_H, TIKZ_GAP = 4.0, 3.2, 1.1       # cm
PT_PER_CM = 72.27 / 2.54
FOOTNOTE = 9.0 / 10.95   # \footnotesize (9 pt in an 11 pt article) over tex_width's 11 pt


def _c(v):
    s = f"{v:.4f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def bode_tikz(curves, *, magnitude_label=MAG_LABEL, phase_label=PHASE_LABEL, xlabel=X_LABEL,
              title=None):
    """The Bode figure as a ``tikzpicture`` (plain TikZ and ``arrows.meta``, as
    the sheet's preamble loads), drawn as :func:`bode_svg` draws it; the
    labels are LaTeX text with ``$math$``, set as they are."""
    d = bode_panels(curves)
    x0, x1 = d["x0"], d["x1"]
    W = TIKZ_WIDTH
    bottoms = [TIKZ_PHASE_H + TIKZ_GAP, 0.0]
    heights = [TIKZ_MAG_H, TIKZ_PHASE_H]

    def at(i, x, y):
        q = d["panels"][i]
        return ((x - x0) / (x1 - x0) * W,
                bottoms[i] + (y - q["y0"]) / (q["y1"] - q["y0"]) * heights[i])

    def coord(p):
        return f"({_c(p[0])},{_c(p[1])})"

    def path(pts):
        return " -- ".join(coord(p) for p in pts)

    out = [r"\begin{tikzpicture}[line join=round]"]
    names = ("magnitude", "phase")
    widest = 0.0
    for i, p in enumerate(d["panels"]):
        b, h = bottoms[i], heights[i]
        grid = [f"({_c(at(i, x, 0)[0])},{_c(b)}) -- ({_c(at(i, x, 0)[0])},{_c(b + h)})"
                for x in d["xminor"]]
        if grid:
            out.append(r"\draw[gray!10] " + " ".join(grid) + ";")
        grid = [f"({_c(at(i, x, 0)[0])},{_c(b)}) -- ({_c(at(i, x, 0)[0])},{_c(b + h)})"
                for x in d["xmajor"]]
        grid += [f"(0,{_c(at(i, x0, v)[1])}) -- ({_c(W)},{_c(at(i, x0, v)[1])})"
                 for v in p["yticks"][1:-1]]
        if grid:
            out.append(r"\draw[gray!30] " + " ".join(grid) + ";")
        out.append(f"\\draw (0,{_c(b)}) rectangle ({_c(W)},{_c(b + h)});")
        ticks = [f"({_c(at(i, x, 0)[0])},{_c(b)}) -- ({_c(at(i, x, 0)[0])},{_c(b - 0.07)})"
                 for x in d["xmajor"]]
        ticks += [f"(0,{_c(at(i, x0, v)[1])}) -- (-0.07,{_c(at(i, x0, v)[1])})"
                  for v in p["yticks"]]
        out.append(r"\draw " + " ".join(ticks) + ";")
        for x, s in zip(d["xmajor"], d["xlabels"]):
            edge = "left," if abs(x - x0) < 1e-9 else "right," if abs(x - x1) < 1e-9 else ""
            out.append(f"\\pgftext[{edge}top,at={{\\pgfpoint{{{_c(at(i, x, 0)[0])}cm}}"
                       f"{{{_c(b - 0.12)}cm}}}}]{{\\small${s}$}}")
        for v in p["yticks"]:
            s = _num(v) + ("^\\circ" if i else "")
            widest = max(widest, tex_width(s) * 10 / 11)
            out.append(f"\\pgftext[right,at={{\\pgfpoint{{-0.12cm}}"
                       f"{{{_c(at(i, x0, v)[1])}cm}}}}]{{\\small${s}$}}")
        box = (x0, p["y0"], x1, p["y1"])
        for run in clip_polyline(p["asymptote"], box):
            out.append(f"% {names[i]} asymptote\n\\draw[dashed, gray!80!black] "
                       f"{path([at(i, *q) for q in run])};")
        for run in clip_polyline(p["curve"], box):
            pts = [at(i, *q) for q in run]
            lines = [" -- ".join(coord(q) for q in pts[k:k + 6]) for k in range(0, len(pts), 6)]
            out.append(f"% {names[i]}\n\\draw[thick] " + " --\n".join(lines) + ";")
    ylabel_x = -(0.12 + (widest + 3.0) / PT_PER_CM)
    for i, lab in enumerate((magnitude_label, phase_label)):
        out.append(f"\\node[rotate=90, anchor=south, inner sep=0pt] at "
                   f"({_c(ylabel_x)},{_c(bottoms[i] + heights[i] / 2)}) {{{lab}}};")
    out.append(f"\\node[below=6mm] at ({_c(W / 2)},0) {{{xlabel}}};")
    if title:
        out.append(f"\\node[above=2mm, font=\\small] at ({_c(W / 2)},"
                   f"{_c(bottoms[0] + heights[0])}) {{{title}}};")
    dots, items, lines = [], [], []
    for m in d["marks"]:
        xx = at(0, m["x"], 0)[0]
        out.append(f"\\draw[densely dotted, gray] ({_c(xx)},{_c(bottoms[0])}) -- "
                   f"({_c(xx)},{_c(bottoms[0] + heights[0])}) ({_c(xx)},0) -- "
                   f"({_c(xx)},{_c(heights[1])});")
        lines.append([(xx, bottoms[0]), (xx, bottoms[0] + heights[0])])
    for i, p in enumerate(d["panels"]):
        for run in clip_polyline(p["curve"], (x0, p["y0"], x1, p["y1"])) + \
                clip_polyline(p["asymptote"], (x0, p["y0"], x1, p["y1"])):
            if i == 0:
                lines.append([at(0, *q) for q in run])
    r = 0.075
    for m in d["marks"]:
        for i, v in enumerate(m["values"]):
            if not math.isfinite(v) or not d["panels"][i]["y0"] <= v <= d["panels"][i]["y1"]:
                continue
            xx, yy = at(i, m["x"], v)
            style = {"bandwidth": "[fill=white]", "resonance": "", "corner": ""}[m["kind"]]
            size = "2.4pt" if m["kind"] != "corner" else "1.9pt"
            cmd = "\\filldraw" if m["kind"] == "bandwidth" else "\\fill"
            out.append(f"{cmd}{style} ({_c(xx)},{_c(yy)}) circle ({size});")
            if i == 0:
                dots.append((xx - r, yy - r, xx + r, yy + r))
        v = m["values"][0]
        xx, yy = at(0, m["x"], v if math.isfinite(v) else d["panels"][0]["y0"])
        wd = tex_width(m["latex"]) * FOOTNOTE / PT_PER_CM + 0.08
        ht = 9.0 * 1.25 / PT_PER_CM + 0.08
        items.append((xx, yy, wd, ht))
    b0, h0 = bottoms[0], heights[0]
    placed = place_labels(items, lines, dots, (0.03, b0 + 0.03, W - 0.03, b0 + h0 - 0.03), 0.1)
    for m, ((cx, cy), _) in zip(d["marks"], placed):
        out.append(f"\\node[font=\\footnotesize, inner sep=0pt] at ({_c(cx)},{_c(cy)}) "
                   f"{{${m['latex']}$}};")
    out.append(r"\end{tikzpicture}")
    return "\n".join(out) + "\n"
