"""The pole-zero map of a transfer function: the s-plane with its poles (×)
and zeros (○), as SVG (:func:`pole_zero_svg`) and as a TikZ picture for the
LaTeX sheet (:func:`pole_zero_tikz`), the two drawn alike.

The plot is square with equal scales, both axes from -R to R (R a round
tick, the axes through the origin, ``Re s`` and ``Im s`` at their ends).
R is chosen (:func:`pole_zero_range`) so that the most points are in
range and apart from the origin (a point nearer the origin than
:data:`RESOLVED` of R is drawn there, but cannot be told from it), the
larger R on a tie: for 0.01 and 1000 alone that is R = 1500, with the
point at 0.01 drawn at the origin. A point drawn less than
:data:`RESOLVED` of R from the origin without being at it gets its value
as a label; a point beyond R is drawn as an arrow to the frame, on the ray
from the origin towards it, labelled "pole at -1000" (no symbol inside the
frame). Equal points (within 1e-9 of the largest magnitude) are one symbol
with their multiplicity beside it. With no point away from the origin R
is 1.
"""

from __future__ import annotations

import math

from ..text.texwidth import tex_width
from .bode_layout import step_ticks
from .svg import Canvas, Run, label_runs, math_runs, text_width

__all__ = ["pole_zero_svg", "pole_zero_tikz", "pole_zero_range", "pole_zero_points"]

RESOLVED = 0.02       #: a point nearer the origin than this fraction of R is drawn at it
MARGIN = 1.15         #: R covers the points' largest |Re|, |Im| times this


def _nice_range(m):
    """The round tick at or above MARGIN * m, and the tick step."""
    ticks = step_ticks(0.0, MARGIN * m, _steps(MARGIN * m), most=4)
    return ticks[-1], ticks[1] - ticks[0]


def _steps(v):
    mag = 10.0 ** math.floor(math.log10(v))
    return [k * mag for k in (0.1, 0.2, 0.25, 0.5, 1, 2, 2.5, 5, 10)]


def pole_zero_range(points):
    """``(R, step)``: the half width of the plot and its tick step."""
    sizes = sorted({max(abs(p.real), abs(p.imag)) for p in points} - {0.0})
    if not sizes:
        return 1.0, 0.5
    best = None
    for m in sizes:
        R, step = _nice_range(m)
        score = sum(1 for s in sizes if RESOLVED * R <= s <= R)
        if best is None or score >= best[0]:
            best = (score, R, step)
    return best[1], best[2]


def _group(values, tol):
    out = []
    for v in values:
        for g in out:
            if abs(g[0] - v) <= tol:
                g[1] += 1
                break
        else:
            out.append([complex(v), 1])
    return out


def _num(v):
    """Three significant digits: plain from 0.001 to 10^6, else ``m \\cdot 10^{k}``."""
    if v == 0:
        return "0"
    m, e = f"{v:.2e}".split("e")
    e = int(e)
    if -3 <= e < 6:
        text = f"{float(m) * 10.0 ** e:.{max(0, 2 - e)}f}"
        return text.rstrip("0").rstrip(".") if "." in text else text
    return f"{m.rstrip('0').rstrip('.')} \\cdot 10^{{{e}}}"


def _value_text(z):
    """A point's value as LaTeX math, three significant digits."""
    num = _num
    re_, im = z.real, z.imag
    if abs(im) < 1e-12 * max(abs(re_), 1e-300):
        return num(re_)
    if abs(re_) < 1e-12 * abs(im):
        return f"{num(im)}j"
    sign = "+" if im > 0 else "-"
    return f"{num(re_)} {sign} {num(abs(im))}j"


def pole_zero_points(poles, zeros):
    """The symbols to draw: dicts with ``kind`` (pole or zero), ``z`` (the
    value), ``count``, ``at`` (the value drawn, inside the range),
    ``clipped`` (beyond R: an arrow) and ``label`` (LaTeX math: the value,
    when out of scale, else None); and R and the tick step."""
    pts = [complex(p) for p in poles] + [complex(z) for z in zeros]
    R, step = pole_zero_range(pts)
    big = max([abs(p) for p in pts] + [1.0])
    out = []
    for kind, vals in (("zero", zeros), ("pole", poles)):
        for z, count in _group([complex(v) for v in vals], 1e-9 * big):
            size = max(abs(z.real), abs(z.imag))
            clipped = size > R * (1 + 1e-12)
            at = z * (R / size) if clipped else z
            tiny = 0 < abs(z) and size < RESOLVED * R
            label = _value_text(z) if tiny else None
            if clipped:
                many = f"{count}\\ \\mathrm{{{kind}s}}" if count > 1 else f"\\mathrm{{{kind}}}"
                label = f"{many}\\ \\mathrm{{at}}\\ {_value_text(z)}"
            out.append({"kind": kind, "z": z, "count": count, "at": at, "clipped": clipped,
                        "label": label, "slot": 0})
    labelled = [p for p in out if p["label"]]
    for i, p in enumerate(labelled):       # labels of points drawn together: one under another
        p["slot"] = sum(1 for q in labelled[:i] if abs(q["at"] - p["at"]) < 0.08 * R)
    return out, R, step


def _ticks(R, step):
    n = round(R / step)
    return [k * step for k in range(-n, n + 1)]


def _shown(labels, widths, spacing):
    """The x tick labels kept: every other one (0 among them) when the widest
    would leave less than a fifth of the spacing free."""
    if max(widths) <= 0.8 * spacing:
        return labels
    n = len(labels) // 2
    return [s if (i - n) % 2 == 0 else "" for i, s in enumerate(labels)]


def _tick_label(v, step):
    decimals = max(0, -math.floor(math.log10(step) + 1e-9))
    if abs(v) < 1e-12 * step:
        v = 0.0
    return f"{v:.{decimals}f}"


SIDE = 240.0          # px: the plot's side in the SVG
SYMBOL = 4.0          # px: half the size of a cross, the radius of a circle


def pole_zero_svg(poles, zeros, *, title=None):
    """The pole-zero map as SVG; ``title`` a line above it."""
    pts, R, step = pole_zero_points(poles, zeros)
    ticks = _ticks(R, step)
    labels = [_tick_label(v, step).replace("-", "\u2212") for v in ticks]
    label_w = max(text_width([Run(s, False, 0)], 9) for s in labels)
    left = 18 + label_w
    top = 18.0 + (16.0 if title else 0.0)
    right, bottom = left + SIDE, top + SIDE
    cv = Canvas(right + 40, bottom + 26)

    def px(z):
        return (left + (z.real + R) / (2 * R) * SIDE, bottom - (z.imag + R) / (2 * R) * SIDE)

    if title:
        cv.text((left + right) / 2, 6, label_runs(title), size=10, anchor="middle", valign="top")
    for v in ticks[1:-1]:
        if abs(v) > 1e-12 * step:
            cv.polyline([px(complex(v, -R)), px(complex(v, R))], color="#e6e6e6", width=0.6)
            cv.polyline([px(complex(-R, v)), px(complex(R, v))], color="#e6e6e6", width=0.6)
    cv.polyline([(left, top), (left, bottom), (right, bottom), (right, top), (left, top)],
                width=0.8)
    cv.polyline([px(complex(-R, 0)), px(complex(R, 0))], color="#555", width=0.8)
    cv.polyline([px(complex(0, -R)), px(complex(0, R))], color="#555", width=0.8)
    xlabels = _shown(labels, [text_width([Run(s, False, 0)], 9) for s in labels],
                     SIDE / (len(ticks) - 1))
    for v, s, xs in zip(ticks, labels, xlabels):
        x, y = px(complex(v, -R))
        cv.polyline([(x, y), (x, y + 3.5)], width=0.8)
        if xs:
            cv.text(x, y + 5, [Run(xs, False, 0)], size=9, anchor="middle", valign="top",
                    cls="retick")
        x, y = px(complex(-R, v))
        cv.polyline([(x, y), (x - 3.5, y)], width=0.8)
        cv.text(x - 5, y, [Run(s, False, 0)], size=9, anchor="end", valign="center",
                cls="imtick")
    cv.text(right + 4, px(0j)[1], math_runs(r"\mathrm{Re}\,s"), size=10, valign="center")
    cv.text(px(0j)[0], top - 4, math_runs(r"\mathrm{Im}\,s"), size=10, anchor="middle")
    for p in pts:
        x, y = px(p["at"])
        if p["clipped"]:
            ux, uy = (p["z"].real / abs(p["z"]), -p["z"].imag / abs(p["z"]))
            tail = (x - 16 * ux, y - 16 * uy)
            cv.polyline([tail, (x - 4 * ux, y - 4 * uy)], width=1.0)
            cv.arrowhead((x, y), (ux, uy), length=6, half=2.6)
            runs = [Run(r.text.replace("-", "\u2212"), r.italic, r.level)
                    for r in math_runs(p["label"])]
            slot = 10 * p["slot"]
            if abs(ux) >= abs(uy):       # at the left or right edge: the label under the arrow
                cv.text(x + (3 if ux < 0 else -3), y + 6 + slot, runs, size=8,
                        anchor="start" if ux < 0 else "end", valign="top", color="#555",
                        cls="value")
            else:                        # at the top or bottom: beside it
                cv.text(x + 6, y + (4 + slot if uy < 0 else -4 - slot), runs, size=8,
                        valign="top" if uy < 0 else "bottom", color="#555", cls="value")
            continue
        elif p["kind"] == "pole":
            s = SYMBOL
            cv.path(f"M{x - s:.2f},{y - s:.2f} L{x + s:.2f},{y + s:.2f} "
                    f"M{x - s:.2f},{y + s:.2f} L{x + s:.2f},{y - s:.2f}", width=1.5,
                    cls="pole")
        else:
            cv.circle(x, y, SYMBOL, fill="none", stroke="#000", width=1.3, cls="zero")
        if p["count"] > 1 and not p["clipped"]:
            cv.text(x + SYMBOL + 1.5, y - SYMBOL - 1, [Run(str(p["count"]), False, 0)], size=8,
                    anchor="start", valign="bottom", cls="multiplicity")
        if p["label"]:
            anchor = "start" if x < (left + right) / 2 else "end"
            dx = SYMBOL + 3 if anchor == "start" else -SYMBOL - 3
            runs = [Run(r.text.replace("-", "\u2212"), r.italic, r.level)
                    for r in math_runs(p["label"])]
            cv.text(x + dx, y + SYMBOL + 2 + 10 * p["slot"], runs, size=8, anchor=anchor,
                    valign="top",
                    color="#555", cls="value")
    return cv.svg()


TIKZ_SIDE = 7.0       #: cm, the plot's side in the LaTeX sheet
PT_PER_CM = 72.27 / 2.54


def _c(v):
    s = f"{v:.4f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def pole_zero_tikz(poles, zeros, *, title=None):
    """The pole-zero map as a ``tikzpicture``, drawn as :func:`pole_zero_svg`."""
    pts, R, step = pole_zero_points(poles, zeros)
    ticks = _ticks(R, step)
    S = TIKZ_SIDE

    def at(z):
        return ((z.real + R) / (2 * R) * S, (z.imag + R) / (2 * R) * S)

    def c(p):
        return f"({_c(p[0])},{_c(p[1])})"

    out = [r"\begin{tikzpicture}[line join=round]"]
    grid = []
    for v in ticks[1:-1]:
        if abs(v) > 1e-12 * step:
            grid += [f"{c(at(complex(v, -R)))} -- {c(at(complex(v, R)))}",
                     f"{c(at(complex(-R, v)))} -- {c(at(complex(R, v)))}"]
    if grid:
        out.append(r"\draw[gray!20] " + " ".join(grid) + ";")
    out.append(f"\\draw (0,0) rectangle ({_c(S)},{_c(S)});")
    out.append(f"\\draw[gray!80!black] {c(at(complex(-R, 0)))} -- {c(at(complex(R, 0)))} "
               f"{c(at(complex(0, -R)))} -- {c(at(complex(0, R)))};")
    marks = []
    for v in ticks:
        x, y = at(complex(v, v))
        marks += [f"({_c(x)},0) -- ({_c(x)},-0.07)", f"(0,{_c(y)}) -- (-0.07,{_c(y)})"]
    out.append(r"\draw " + " ".join(marks) + ";")
    labels = [_tick_label(v, step) for v in ticks]
    xlabels = _shown(labels, [tex_width(s) * 10 / 11 / PT_PER_CM for s in labels],
                     S / (len(ticks) - 1))
    for v, s, xs in zip(ticks, labels, xlabels):
        x, y = at(complex(v, v))
        if xs:
            out.append(f"\\pgftext[top,at={{\\pgfpoint{{{_c(x)}cm}}{{-0.12cm}}}}]"
                       f"{{\\small${xs}$}}")
        out.append(f"\\pgftext[right,at={{\\pgfpoint{{-0.12cm}}{{{_c(y)}cm}}}}]"
                   f"{{\\small${s}$}}")
    x0, y0 = at(0j)
    out.append(f"\\node[right] at ({_c(S)},{_c(y0)}) {{$\\mathrm{{Re}}\\,s$}};")
    out.append(f"\\node[above] at ({_c(x0)},{_c(S)}) {{$\\mathrm{{Im}}\\,s$}};")
    if title:
        out.append(f"\\node[above=5mm, font=\\small] at ({_c(S / 2)},{_c(S)}) {{{title}}};")
    h = 0.14         # cm: half a cross, a circle's radius
    for p in pts:
        x, y = at(p["at"])
        if p["clipped"]:
            ux, uy = p["z"].real / abs(p["z"]), p["z"].imag / abs(p["z"])
            tail = (x - 0.56 * ux, y - 0.56 * uy)
            out.append(f"\\draw[-{{Stealth[length=1.6mm]}}] {c(tail)} -- ({_c(x)},{_c(y)});")
            slot = 0.3 * p["slot"]
            if abs(ux) >= abs(uy):
                pos = "below right" if ux < 0 else "below left"
                where = (x + (0.1 if ux < 0 else -0.1), y - 0.2 - slot)
            else:
                pos = "below right" if uy > 0 else "above right"
                where = (x + 0.2, y - 0.1 - slot if uy > 0 else y + 0.1 + slot)
            out.append(f"\\node[{pos}, font=\\scriptsize, text=gray!60!black, inner sep=1pt] "
                       f"at {c(where)} {{${p['label']}$}};")
            continue
        elif p["kind"] == "pole":
            out.append(f"\\draw[line width=1.1pt] ({_c(x - h)},{_c(y - h)}) -- "
                       f"({_c(x + h)},{_c(y + h)}) ({_c(x - h)},{_c(y + h)}) -- "
                       f"({_c(x + h)},{_c(y - h)});")
        else:
            out.append(f"\\draw[line width=0.9pt] ({_c(x)},{_c(y)}) circle ({_c(h)});")
        if p["count"] > 1 and not p["clipped"]:
            out.append(f"\\node[above right, font=\\scriptsize, inner sep=1pt] at "
                       f"({_c(x + h)},{_c(y + h)}) {{{p['count']}}};")
        if p["label"]:
            side = "right" if x < S / 2 else "left"
            dx = h + 0.08 if side == "right" else -h - 0.08
            out.append(f"\\node[below {side}, font=\\scriptsize, text=gray!60!black, "
                       f"inner sep=1pt] at ({_c(x + dx)},{_c(y - h - 0.3 * p['slot'])}) "
                       f"{{${p['label']}$}};")
    out.append(r"\end{tikzpicture}")
    return "\n".join(out) + "\n"

