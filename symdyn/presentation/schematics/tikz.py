"""The system drawing as a TikZ picture, for the LaTeX and PDF sheets.

The same schemdraw drawing as the SVG (:mod:`symdyn.presentation.schematics.drawing`),
segment by segment: lines, polygons, circles, arcs and labels become TikZ
paths and nodes. The PDF then needs no external figure (the sheet's TeX stays
one file, compiled in TeX's sandbox) and no converter at build time; a figure
of a few hundred paths costs pdflatex about 0.06 s a pass
(``benchmarks/draw_pdf.py``).

Labels are the layout's own names (``$k$``, ``$M_{1}$``, made from element
names by the sheet's printer) and values; a label given by the problem file
(``[figure] labels``) goes through :func:`~symdyn.presentation.text.usertext.tex_rich`,
like every user text of a sheet.
"""

from __future__ import annotations

import math

from ...lazyimport import lazy

segments = lazy("schemdraw.segments")

__all__ = ["tikz_picture"]

#: The widest figure (cm) before it is scaled down to fit the text.
MAX_WIDTH_CM = 14.0
_UNIT_CM = 1.27          # schemdraw's unit: half an inch
#: The scale of the picture (labels with it: the layout measured them at this ratio).
SCALE = 0.75


def _c(v):
    return f"{v:.3f}".rstrip("0").rstrip(".") if abs(v) >= 5e-4 else "0"


def _p(xy):
    return f"({_c(float(xy[0]))},{_c(float(xy[1]))})"


def _color(c):
    if c is None or c in ("black", True):
        return "black"
    if c in ("none", "bg", "white"):
        return "white"
    if isinstance(c, str) and c.startswith("#") and len(c) == 7:
        r, g, b = (int(c[k:k + 2], 16) for k in (1, 3, 5))
        return f"{{rgb,255:red,{r};green,{g};blue,{b}}}"     # xcolor's inline model
    return "black"


def _lw(lw):
    return f"line width={_c(0.5 * float(lw or 1.6))}pt"


def tikz_picture(schematic, tex_labels):
    """The ``tikzpicture`` of a laid-out :class:`~symdyn.presentation.schematics.drawing.Schematic`.

    ``tex_labels`` maps each label's SVG text to its LaTeX.
    """
    S = segments
    lines = []
    xmin = ymin = math.inf
    xmax = ymax = -math.inf
    for kind, _name, e in schematic.parts:
        for seg in e.segments:
            t = seg.xform(e.transform)
            if isinstance(t, S.SegmentText):
                continue
            x0, y0, x1, y1 = t.get_bbox()
            xmin, ymin, xmax, ymax = min(xmin, x0), min(ymin, y0), max(xmax, x1), max(ymax, y1)
    for _text, (x0, y0, x1, y1), _owner in schematic.labels:
        xmin, ymin, xmax, ymax = min(xmin, x0), min(ymin, y0), max(xmax, x1), max(ymax, y1)
    width = (xmax - xmin) * _UNIT_CM if xmax > xmin else 1.0
    scale = min(SCALE, MAX_WIDTH_CM / width)
    for kind, _name, e in schematic.parts:
        for seg in e.segments:
            t = seg.xform(e.transform)
            col = _color(getattr(t, "color", None))
            if isinstance(t, S.SegmentText):
                tex = tex_labels.get(t.text, "")
                if tex:
                    lines.append(f"\\node[text={col},font=\\large,inner sep=0pt] at {_p(t.xy)} "
                                 f"{{{tex}}};")
            elif isinstance(t, S.SegmentPoly):
                fill = getattr(t, "fill", None)
                opt = [f"draw={col}", _lw(t.lw)]
                if fill and fill not in ("none", False):
                    opt.append(f"fill={_color(fill)}")
                path = " -- ".join(_p(v) for v in t.verts) + (" -- cycle" if t.closed else "")
                lines.append(f"\\path[{','.join(opt)}] {path};")
            elif isinstance(t, S.SegmentCircle):
                fill = t.fill
                opt = [f"draw={col}", _lw(t.lw)]
                if fill is True:
                    opt.append(f"fill={col}")
                elif fill and fill not in ("none", False):
                    opt.append(f"fill={_color(fill)}")
                lines.append(f"\\path[{','.join(opt)}] {_p(t.center)} circle[radius="
                             f"{_c(float(t.radius))}];")
            elif isinstance(t, S.SegmentArc):
                rx, ry = float(t.width) / 2, float(t.height) / 2
                a1, a2 = float(t.theta1), float(t.theta2)
                if a2 < a1:
                    a2 += 360
                cx, cy = float(t.center[0]), float(t.center[1])
                start = (cx + rx * math.cos(math.radians(a1)), cy + ry * math.sin(math.radians(a1)))
                tip = {"ccw": "-{Latex}", "cw": "{Latex}-"}.get(t.arrow, "")
                opt = [f"draw={col}", _lw(t.lw)] + ([tip] if tip else [])
                lines.append(f"\\path[{','.join(opt)}] {_p(start)} arc[start angle={_c(a1)},"
                             f"end angle={_c(a2)},x radius={_c(rx)},y radius={_c(ry)}];")
            elif isinstance(t, S.Segment):
                opt = [f"draw={col}", _lw(t.lw)]
                if t.arrow:
                    opt.append({"->": "-{Latex}", "<-": "{Latex}-", "<->": "{Latex}-{Latex}"}
                               .get(t.arrow, ""))
                if t.fill and t.fill not in ("none", False):
                    opt.append(f"fill={_color(t.fill)}")
                if t.ls in ("--", "dashed"):
                    opt.append("dashed")
                run = []
                for q in list(t.path) + [(math.nan, math.nan)]:
                    if math.isnan(float(q[0])):
                        if len(run) > 1:
                            lines.append(f"\\path[{','.join(o for o in opt if o)}] "
                                         + " -- ".join(run) + ";")
                        run = []
                    else:
                        run.append(_p(q))
    return "\n".join([f"\\scalebox{{{_c(scale)}}}{{%",
                              f"\\begin{{tikzpicture}}[x={_c(_UNIT_CM)}cm,y={_c(_UNIT_CM)}cm,"
                              "line cap=round,line join=round]"]
                      + lines + ["\\end{tikzpicture}}"])
