"""The response sketch: its samples and marks (:func:`sketch_data`, drawn
the same by the SVG beside the Markdown sheet and by the LaTeX template's
TikZ) and its SVG drawing (:func:`sketch_svg`)."""

from __future__ import annotations

import sympy

from ..solution.response import derivative_values, sample
from .svg import Canvas, Run, label_runs, math_runs, nice_ticks, text_width, tick_text

__all__ = ["sketch_data", "sketch_svg"]


def sketch_data(res, points=241):
    """Samples of a response and its marks (final value, tau, peak), with a
    short stretch before t = 0 at the value y(0-), so a jump shows."""
    import numpy as np
    fig = res.figures
    T = fig.t_end
    ts = np.linspace(0.0, T, points)
    ys = sample(res.response, ts)
    finite = np.isfinite(ys)
    big = float(np.max(np.abs(ys[finite]))) if finite.any() else 0.0
    ys[finite & (np.abs(ys) <= 1e-12 * big)] = 0.0    # round-off, not a value
    before = fig.initial_value
    for j in res.jumps:
        if j.cause == "output" and j.variable == res.name:
            before = float(sympy.N(j.before))
    t0 = -0.06 * T
    marks = []
    if fig.final_value is not None:
        marks.append({"kind": "final", "value": fig.final_value})
    taus = fig.time_constants
    if fig.peak_time is not None:
        marks.append({"kind": "peak", "t": fig.peak_time, "value": fig.peak_value})
    elif fig.order == 1 and len(taus) == 1 and fig.final_value is not None:
        tau = taus[0]
        if tau < T:
            yt = float(derivative_values(res.response, 0, [tau], 16)[0][0].real)
            marks.append({"kind": "tau", "t": tau, "value": yt})
    lo = min(float(np.min(ys)), before, 0.0)
    hi = max(float(np.max(ys)), before, 0.0)
    span = (hi - lo) or 1.0
    return {"t": [float(x) for x in ts], "y": [float(y) for y in ys], "marks": marks,
            "t_end": float(T), "t_start": float(t0), "before": float(before),
            "ymin": lo - 0.06 * span, "ymax": hi + 0.12 * span,
            "rising": float(ys[-1]) >= float(ys[0])}


def sketch_svg(data, ylabel, xlabel="$t$ (s)"):
    """The sketch of a response as SVG: the curve with its stretch before
    t = 0, the jump, the final value, tau or the peak, on round ticks."""
    W, H = 403.0, 230.0
    yt = nice_ticks(data["ymin"], data["ymax"])
    ylabels = tick_text(yt)
    label_w = max(text_width([Run(s, False, 0)], 9) for s in ylabels)
    left, right, top, bottom = 30 + label_w, W - 12, 10.0, H - 36
    x0, x1, y0, y1 = data["t_start"], data["t_end"], data["ymin"], data["ymax"]
    cv = Canvas(W, H)

    def px(x, y):
        return (left + (x - x0) / (x1 - x0) * (right - left),
                bottom - (y - y0) / (y1 - y0) * (bottom - top))

    xt = [v for v in nice_ticks(0.0, x1) if v >= x0]
    grid = "#e6e6e6"
    for v in xt:
        cv.polyline([px(v, y0), px(v, y1)], color=grid, width=0.6)
    for v in yt:
        cv.polyline([px(x0, v), px(x1, v)], color=grid, width=0.6)
    cv.polyline([px(0.0, y0), px(0.0, y1)], color="#999", width=0.6)
    # axes, ticks and their labels
    cv.polyline([px(x0, y1), px(x0, y0), px(x1, y0)], width=0.8)
    for v, s in zip(xt, tick_text(xt)):
        x, y = px(v, y0)
        cv.polyline([(x, y), (x, y + 3.5)], width=0.8)
        cv.text(x, y + 5, [Run(s, False, 0)], size=9, anchor="middle", valign="top")
    for v, s in zip(yt, ylabels):
        x, y = px(x0, v)
        cv.polyline([(x, y), (x - 3.5, y)], width=0.8)
        cv.text(x - 5, y, [Run(s, False, 0)], size=9, anchor="end", valign="center")
    cv.text((left + right) / 2, H - 6, label_runs(xlabel), size=10, anchor="middle")
    cv.text(12, (top + bottom) / 2, label_runs(ylabel), size=10, anchor="middle",
            valign="center", rotate=-90)
    # marks under the curve
    for m in data["marks"]:
        if m["kind"] == "final":
            a, b = px(x0, m["value"]), px(x1, m["value"])
            cv.polyline([a, b], color="#808080", width=0.9, dash=(4, 2.5))
            cv.text(b[0] - 2, b[1] + (10 if data["rising"] else -4), label_runs("final value"),
                    size=8, anchor="end", color="#808080",
                    valign="top" if data["rising"] else "bottom")
        elif m["kind"] == "tau":
            cv.polyline([px(m["t"], y0), px(m["t"], m["value"])], color="#808080", width=0.9,
                        dash=(1.2, 2))
    # the curve: at y(0-) before t = 0, the jump dotted, then y(t)
    cv.polyline([px(data["t_start"], data["before"]), px(0.0, data["before"])], width=1.6)
    cv.polyline([px(0.0, data["before"]), px(0.0, data["y"][0])], width=1.0, dash=(1.2, 2))
    cv.polyline([px(a, b) for a, b in zip(data["t"], data["y"])], width=1.6, cap="round")
    for m in data["marks"]:
        if m["kind"] == "tau":
            x, y = px(m["t"], m["value"])
            cv.circle(x, y, 2.2)
            cv.text(x + 6, y + (4 if data["rising"] else -4), math_runs(r"t=\tau"), size=9,
                    valign="top" if data["rising"] else "bottom")
        elif m["kind"] == "peak":
            x, y = px(m["t"], m["value"])
            cv.circle(x, y, 2.2)
            cv.text(x + 6, y - 4, label_runs("peak"), size=9, valign="bottom")
    return cv.svg()
