"""The response sketch in the LaTeX sheet: a panel of
:func:`symdyn.presentation.figures.sketch.sketch_data` in the centimetres of its
plain TikZ picture (templates/_tex.j2 draws it; no pgfplots)."""

from __future__ import annotations

import math

from ..text.texwidth import tex_width

__all__ = ["TIKZ_WIDTH", "TIKZ_HEIGHT", "TIKZ_DIGITS", "tikz_panel"]

TIKZ_WIDTH = 11.5    #: cm, the plotting area of a panel in the LaTeX sheet
TIKZ_HEIGHT = 3.8    #: cm
PT_PER_CM = 72.27 / 2.54
TIKZ_DIGITS = 4      #: decimals of a centimetre in a TikZ coordinate (1 micrometre)


def tikz_panel(p, width=TIKZ_WIDTH, height=TIKZ_HEIGHT):
    """A panel of :func:`sketch_data` in the centimetres of its TikZ picture:
    the plotting area ``[0, width] x [0, height]`` is the panel's
    ``[x0, x1] x [y0, y1]``, mapped affinely (TeX's own arithmetic, five
    digits, never sees the data's values). ``lines`` and ``fills`` are TikZ
    paths (``(x,y) -- (x,y) ...``), a polyline split where the response is
    not finite; ``xticks``/``yticks`` ``[(cm, label)]``; ``texts`` and
    ``points`` their positions ``(x,y)``; ``overlay`` (only when the panel
    has one, see :mod:`symdyn.presentation.figures.sketch`) its ``path`` and
    ``key`` (a short line left of its label, as a legend), both drawn
    dashed."""
    x0, x1, y0, y1 = p["x0"], p["x1"], p["y0"], p["y1"]
    sx, sy = width / (x1 - x0), height / (y1 - y0)

    def at(a, b):
        return f"({(a - x0) * sx:.{TIKZ_DIGITS}f},{(b - y0) * sy:.{TIKZ_DIGITS}f})"

    def path(pts, closed=False):
        runs, run = [], []
        for a, b in pts:
            if math.isfinite(a) and math.isfinite(b):
                run.append(at(a, b))
            elif run:
                runs.append(run)
                run = []
        if run:
            runs.append(run)
        # a subpath a run (a coordinate without "--" moves), eight points a line
        text = "\n".join(" --\n".join(" -- ".join(r[i:i + 8]) for i in range(0, len(r), 8))
                          for r in runs)
        return text + (" -- cycle" if closed and len(runs) == 1 else "")

    # the y axis's label left of its widest tick label (\small: 10/11 of the
    # 11 pt estimate, which errs on the wide side), 0.12 cm + 3 pt from the axis
    widest = max([tex_width(s) for s in p["ylabels"]] + [0.0]) * 10 / 11
    extra = {}
    if "overlay" in p:       # the curve, and a legend's sample of it left of its label
        key = width - (tex_width(r"\mathrm{steady\ state}") * 9 / 10.95 + 9.0) / PT_PER_CM
        yk = height - 0.25
        extra = {"overlay": {"path": path(p["overlay"]["pts"]),
                             "key": f"({key - 0.7:.{TIKZ_DIGITS}f},{yk:.{TIKZ_DIGITS}f}) -- "
                                    f"({key:.{TIKZ_DIGITS}f},{yk:.{TIKZ_DIGITS}f})"}}
    return extra | {
        "width": width, "height": height, "title": p["title"],
        "ylabel_x": f"{-(0.12 + (widest + 3.0) / PT_PER_CM):.{TIKZ_DIGITS}f}",
        "xticks": [(f"{(v - x0) * sx:.{TIKZ_DIGITS}f}", s) for v, s in zip(p["xticks"], p["xlabels"])],
        "yticks": [(f"{(v - y0) * sy:.{TIKZ_DIGITS}f}", s) for v, s in zip(p["yticks"], p["ylabels"])],
        "xexp": p["xexp"], "yexp": p["yexp"],
        "fills": [{"style": f["style"], "path": path(f["pts"], closed=True)} for f in p["fills"]],
        "lines": [{"style": ln["style"], "path": path(ln["pts"])} for ln in p["lines"]
                  if len(ln["pts"]) > 1],
        "texts": [dict(m, at=at(m["t"], m["y"])) for m in p["texts"]],
        "points": [dict(m, at=at(m["t"], m["y"])) for m in p["points"]],
    }
