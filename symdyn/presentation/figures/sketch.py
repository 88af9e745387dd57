"""The response sketch: its samples and marks (:func:`sketch_data`, drawn
the same by the SVG beside the Markdown sheet and by the LaTeX template's
TikZ, :mod:`symdyn.presentation.figures.sketch_tikz`) and its SVG drawing
(:func:`sketch_svg`).

The curve is sampled adaptively: an interval of the polyline is split
while the response, evaluated at its quarter points, departs from the
straight line between its ends by more than half of
:data:`TOLERANCE` of the plotted range; the starting grid already holds
:data:`PER_PERIOD` points per period of every visible oscillation. When an
oscillation runs more than :data:`MAX_CYCLES` cycles in the window (a solid
smear if drawn), the window is drawn as the envelope of that oscillation,
``centre(t) +- |Q(t)| e^{sigma t}`` from the closed form, with the final
value and the settling band, and a second panel draws the first cycles.

An overlay (``sketch_data(res, overlay=y_ss)``: a sympy expression in t,
such as the sinusoidal steady state, or a vectorised function of an array
of times) is sampled the same way over each panel's window and drawn
dashed over the response, labelled "steady state" (:data:`OVERLAY_LABEL`,
a grey text at the panel's top right); the panels' y ranges then cover it
too. A panel draws it as ``panel["overlay"]`` (``{"pts": [[t, y], ...]}``,
its label one of ``panel["texts"]``); the envelope panel of a fast
oscillation leaves out an overlay of more than :data:`MAX_CYCLES` cycles.
Without an overlay nothing of the sketch changes.
"""

from __future__ import annotations

import math

import sympy

from ...lazyimport import lazy
from ...solution.initial import delta_terms
from .sampling import CAP, PER_PERIOD, TOLERANCE, adaptive as _adaptive, amplitude as _amplitude, \
    clean as _clean, evaluator as _evaluator, grid as _grid, oscillations as _oscillations, \
    term as _term
from ..text.latex import impulses_latex
from .svg import Canvas, Run, axis_ticks, label_runs, nice_ticks, text_width

__all__ = ["CAP", "MAX_CYCLES", "OVERLAY_LABEL", "PER_PERIOD", "TOLERANCE", "sketch_data",
           "sketch_svg"]

np = lazy("numpy")

MAX_CYCLES = 25      #: more visible cycles than this in the window: the envelope is drawn
ZOOM_PERIODS = 5     #: periods of the fast oscillation in the panel of the first cycles
OVERLAY_LABEL = "steady state"   #: the label of an overlay curve


def _before(res, fig):
    """y(0-): the value before t = 0 (y(0+) unless the output jumps)."""
    before = fig.initial_value
    for j in res.jumps:
        if j.cause == "output" and j.variable == res.name:
            before = float(sympy.N(j.before))
    return float(before)


def _overlay(g, T, span, shown):
    """``(samples [t, y] on [0, w] for a window w, cycles in [0, T])`` of an
    overlay: a sympy expression in t or a vectorised function (its grid holds
    the response's visible oscillations ``shown`` too)."""
    if isinstance(g, sympy.Expr):
        values = _evaluator(g, T)
        osc = _oscillations(g) or []
    else:
        values, osc = g, []

    def f(x):
        v = np.real(np.asarray(values(np.asarray(x, dtype=float)), dtype=complex))
        v = np.broadcast_to(v, np.shape(x)).astype(float)
        return np.where(np.isfinite(v), v, np.nan)
    visible = [(o, T, o[1] * T / (2 * math.pi)) for o in osc if o[1] > 0]

    def samples(w):
        ts, vs, _ = _adaptive(f, 0.0, w, _grid(0.0, w, visible + shown, []),
                              0.5 * TOLERANCE * span)
        return [[float(a), float(b)] for a, b in zip(ts, _clean(vs[0]))]
    return samples, max([v[2] for v in visible] + [0.0])


def _with_overlay(panel, pts):
    panel["overlay"] = {"pts": pts}
    panel["texts"].append({"t": panel["x1"], "y": panel["y1"], "text": OVERLAY_LABEL,
                           "pos": "below left"})
    return panel


def sketch_data(res, overlay=None):
    """Samples of a response and its marks, as panels to draw (one, or the
    envelope of a fast oscillation over the window and its first cycles).
    ``t``, ``y``: the response's samples drawn (from t = 0 to ``t_end``).
    ``overlay``: a curve drawn dashed over the response (the module's
    docstring says how)."""
    fig = res.figures
    T = float(fig.t_end)
    y = res.response

    values = _evaluator(y, T)

    def f(x):
        v = values(np.asarray(x, dtype=float))
        return np.where(np.isfinite(v), v, np.nan)

    before = _before(res, fig)
    coarse = np.linspace(0.0, T, 401)
    cv = f(coarse)
    fin = cv[np.isfinite(cv)]
    span = max([float(np.ptp(np.concatenate([fin, [before, 0.0]])))] + [0.0]) or 1.0
    osc = _oscillations(y)
    # each oscillation: (term, visible until, cycles there)
    visible = []
    for o in osc or []:
        amp = _amplitude(o, coarse)
        shown = coarse[amp > 0.5 * TOLERANCE * span]
        if len(shown):
            until = float(min(T, shown[-1] + T / 400))
            visible.append((o, until, o[1] * until / (2 * math.pi)))
    if osc is None:       # not an exponential polynomial: the roots' frequencies
        visible = [(None, T, o.wd * T / (2 * math.pi)) for o in fig.oscillations if o.wd > 0]
    fast = [v for v in visible if v[2] > MAX_CYCLES and v[0] is not None]
    over, over_cycles, extra = None, 0.0, {}
    if overlay is not None:
        over, over_cycles = _overlay(overlay, T, span, visible)
    musts = [x for x in (fig.peak_time, fig.settling_time, _tau(fig)) if x is not None]
    tol = 0.5 * TOLERANCE * span
    panels = []
    peaks_only = []            # fast, but no closed-form envelope: one through the peaks
    if not fast:
        ts, ys, met = _adaptive(f, 0.0, T, _grid(0.0, T, visible, musts), tol)
        if not met and osc:
            fast = [v for v in visible if v[2] > 4] or visible
        elif osc is None:
            peaks_only = [v for v in visible if v[2] > MAX_CYCLES]
    if not fast and not peaks_only:
        ys = _clean(ys[0])
        if over is None:
            panels.append(_response_panel(fig, ts, ys, before, T, None, f))
        else:
            extra[T] = over(T)
            panels.append(_with_overlay(_response_panel(
                fig, ts, ys, before, T, None, f, [v for _, v in extra[T]]), extra[T]))
    else:
        cycles = max(v[2] for v in fast or peaks_only)
        w = max(v[2] / v[1] for v in fast or peaks_only) * 2 * math.pi
        zoom = ZOOM_PERIODS * 2 * math.pi / w
        if fig.peak_time is not None:
            zoom = max(zoom, 1.25 * fig.peak_time)
        zoom = min(T, zoom)
        if fast:
            terms = [v[0] for v in fast]

            def bounds(x):
                x = np.asarray(x, dtype=float)
                centre = f(x) - sum(_term(o, x) for o in terms)
                amp = sum(_amplitude(o, x) for o in terms)
                return np.vstack([centre + amp, centre - amp])
            slow = [v for v in visible if v not in fast]
            et, ev, _ = _adaptive(bounds, 0.0, T, _grid(0.0, T, slow, musts), tol)
            upper, lower = (et, ev[0]), (et, ev[1])
        else:
            upper, lower = _through_peaks(ts, ys[0])
        zt, zv, _ = _adaptive(f, 0.0, zoom, _grid(0.0, zoom, visible, musts), tol)
        ts, ys = zt, _clean(zv[0])
        both = list(upper[1]) + list(lower[1]) + list(ys)    # one y axis for the two panels
        if over is not None:
            extra[zoom] = over(zoom)
            if over_cycles <= MAX_CYCLES:
                extra[T] = over(T)
            both += [v for pts in extra.values() for _, v in pts]
        panels.append(_envelope_panel(fig, upper, lower, before, T, cycles, f, both,
                                      exact=bool(fast)))
        panels.append(_response_panel(fig, ts, ys, before, zoom, "first cycles", f, both))
        if over is not None:
            if T in extra:
                _with_overlay(panels[0], extra[T])
            _with_overlay(panels[1], extra[zoom])
    marks = _impulse_marks(res.impulsive)
    for p in panels:
        if marks and p["x0"] <= 0.0 <= p["x1"]:
            p["impulses"] = [_impulse_arrow(p, m) for m in marks]
    return {"t": [float(x) for x in ts], "y": [float(v) for v in ys], "t_end": float(ts[-1]),
            "before": before, "panels": panels, "envelope": len(panels) > 1}


def _impulse_marks(impulsive):
    """``[(j, weight, label)]`` of the output's impulses at t = 0 (numbers)."""
    if impulsive is None or impulsive == 0:
        return []
    out = []
    for j, w in delta_terms(impulsive):
        try:
            value = float(w)
        except TypeError:
            return []                 # a weight in the symbols: not drawn
        exact = isinstance(w, sympy.Rational) and w.q <= 1000
        text = sympy.sstr(w) if exact else f"{value:.4g}"
        out.append((j, value, text.replace("-", "\u2212") + " \u03b4" + "\u2032" * j + "(t)",
                    impulses_latex([(j, w)])))
    return out


def _impulse_arrow(p, mark):
    """An impulse drawn as an arrow at t = 0 from y = 0 (its area is its label,
    not its height); a derivative of one as a pair of arrows, up and down."""
    j, value, label, tex = mark
    y0, y1 = p["y0"], p["y1"]
    base = min(max(0.0, y0), y1)
    up, down = base + 0.8 * (y1 - base), base - 0.8 * (base - y0)
    if j == 0:
        tips = [up if value > 0 else down]
    else:
        tips = [up, down] if value > 0 else [down, up]
    return {"t": 0.0, "base": base, "tips": tips, "order": j, "weight": value, "label": label,
            "latex": tex}


def _through_peaks(ts, ys):
    """``((t, upper), (t, lower))``: the lines through the local maxima and
    through the local minima of dense samples (and their ends)."""
    inner = slice(1, -1)
    top = np.flatnonzero((ys[inner] >= ys[:-2]) & (ys[inner] > ys[2:])) + 1
    bottom = np.flatnonzero((ys[inner] <= ys[:-2]) & (ys[inner] < ys[2:])) + 1
    out = []
    for idx in (top, bottom):
        idx = np.concatenate([[0], idx, [len(ts) - 1]])
        out.append((ts[idx], ys[idx]))
    return out[0], out[1]


def _tau(fig):
    taus = fig.time_constants
    if fig.peak_time is None and fig.order == 1 and len(taus) == 1 and \
            fig.final_value is not None and taus[0] < fig.t_end:
        return float(taus[0])
    return None


def _marks(fig, T, f_at, rising, with_peak=True, with_band=True):
    """Lines, points and texts of the key figures inside [0, T] ("x0" and
    "y0" stand for the panel's left and bottom edges)."""
    lines, fills, points, texts = [], [], [], []
    final = fig.final_value
    if final is not None:
        lines.append({"style": "final", "pts": [["x0", final], [T, final]]})
        texts.append({"t": T, "y": final, "text": "final value",
                      "pos": "below left" if rising else "above left"})
    if with_band and final is not None and fig.settling_time is not None and \
            0 < fig.settling_time <= T:
        ts_ = float(fig.settling_time)
        ys_ = f_at(ts_)
        half = abs(ys_ - final)          # the response is on the band's edge at t_s
        if half > 0:
            fills.append({"style": "band", "pts": [[0.0, final - half], [T, final - half],
                                                   [T, final + half], [0.0, final + half]]})
            lines.append({"style": "mark", "pts": [[ts_, "y0"], [ts_, ys_]]})
            points.append({"t": ts_, "y": ys_, "label": "settling",
                           "pos": "above right" if rising else "below right"})
    ref = final if final is not None else fig.initial_value
    if with_peak and fig.peak_time is not None and fig.peak_time <= T:
        up = fig.peak_value >= ref
        points.append({"t": float(fig.peak_time), "y": float(fig.peak_value), "label": "peak",
                       "pos": "above right" if up else "below right"})
    tau = _tau(fig)
    if with_peak and tau is not None and tau <= T:
        yt = f_at(tau)
        lines.append({"style": "mark", "pts": [[tau, "y0"], [tau, yt]]})
        points.append({"t": tau, "y": yt, "label": "tau",
                       "pos": "below right" if rising else "above right"})
    return lines, fills, points, texts


def _finish(title, T, lines, fills, points, texts, values, rising):
    """A panel: its axes' limits and ticks, the placeholders resolved."""
    finite = [v for v in values if math.isfinite(v)] + [0.0]
    lo, hi = min(finite), max(finite)
    span = (hi - lo) or (abs(hi) or 1.0)
    x0, y0, y1 = -0.06 * T, lo - 0.1 * span, hi + 0.12 * span
    for line in lines:
        line["pts"] = [[x0 if a == "x0" else a, y0 if b == "y0" else b] for a, b in line["pts"]]
    xt = [v for v in nice_ticks(0.0, T) if v >= x0]
    yt = nice_ticks(y0, y1)
    xl, xe = axis_ticks(xt)
    yl, ye = axis_ticks(yt)
    return {"title": title, "x0": x0, "x1": T, "y0": y0, "y1": y1, "rising": rising,
            "xticks": xt, "xlabels": xl, "xexp": xe, "yticks": yt, "ylabels": yl, "yexp": ye,
            "lines": lines, "fills": fills, "points": points, "texts": texts}


def _f_at(f):
    return lambda x: float(f(np.array([x]))[0])


def _response_panel(fig, ts, ys, before, T, title, f, values=()):
    """The curve with its stretch before t = 0 at y(0-), the jump (dotted,
    only where y(0-) differs from y(0+)) and the key figures' marks."""
    rising = float(ys[-1]) >= float(ys[0])
    lines, fills, points, texts = _marks(fig, T, _f_at(f), rising)
    span = float(np.nanmax(np.abs(ys))) if len(ys) else 0.0
    lines.append({"style": "curve", "pts": [["x0", before], [0.0, before]]})
    if abs(before - float(ys[0])) > 1e-9 * max(span, abs(before), 1e-300):
        lines.append({"style": "jump", "pts": [[0.0, before], [0.0, float(ys[0])]]})
    lines.append({"style": "curve", "pts": [[float(a), float(b)] for a, b in zip(ts, ys)]})
    return _finish(title, T, lines, fills, points, texts, list(ys) + list(values) + [before],
                   rising)


def _envelope_panel(fig, upper, lower, before, T, cycles, f, values, exact=True):
    """The window as the envelope of the fast oscillation (filled between its
    bounds), the final value and the settling band."""
    rising = (fig.final_value if fig.final_value is not None else float(upper[1][-1])) >= before
    lines, fills, points, texts = _marks(fig, T, _f_at(f), rising, with_peak=False)
    up = [[float(a), float(b)] for a, b in zip(*upper)]
    low = [[float(a), float(b)] for a, b in zip(*lower)]
    lines.append({"style": "curve", "pts": [["x0", before], [0.0, before]]})
    lines.append({"style": "envelope", "pts": up})
    lines.append({"style": "envelope", "pts": low})
    title = f"envelope of the oscillation ({cycles:.0f} cycles)" if exact else \
        f"envelope through the peaks ({cycles:.0f} cycles)"
    if any(fl["style"] == "band" for fl in fills):
        title += ", 2 % settling band"
    fills.insert(0, {"style": "envelope", "pts": up + low[::-1]})
    return _finish(title, T, lines, fills, points, texts, list(values) + [before], rising)


STYLES = {   # SVG strokes of the line styles (the TikZ template has its own)
    "curve": {"width": 1.6, "cap": "round"},
    "jump": {"width": 1.0, "dash": (1.2, 2)},
    "final": {"color": "#808080", "width": 0.9, "dash": (4, 2.5)},
    "mark": {"color": "#808080", "width": 0.9, "dash": (1.2, 2)},
    "envelope": {"width": 0.9},
    "overlay": {"color": "#4d4d4d", "width": 1.1, "dash": (5, 3)},
}
LABELS = {"peak": "peak", "tau": r"$t=\tau$", "settling": "$t_s$"}   # and in _tex.j2
FILLS = {"envelope": "#e4e4e4", "band": "#cfe0f0"}
PANEL_H = 230.0
ANCHORS = {"above right": (6, -4, "start", "bottom"), "below right": (6, 4, "start", "top"),
           "above left": (-2, -4, "end", "bottom"), "below left": (-2, 4, "end", "top")}


def _scaled(label, e):
    """An axis label with the ticks' power of ten: "$x$ (m)" -> "$x$ ($10^{-6}$ m)"."""
    if not e:
        return label
    power = f"$10^{{{str(e).replace('-', chr(0x2212))}}}$"
    if label.endswith(")") and " (" in label:
        head, unit = label[:-1].rsplit(" (", 1)
        return f"{head} ({power} {unit})"
    return f"{label} (\u00d7{power})"


def sketch_svg(data, ylabel, xlabel="$t$ (s)"):
    """The sketch as SVG: its panels one under the other, each with its
    curves, marks and round ticks."""
    panels = data["panels"]
    W = 403.0
    cv = Canvas(W, PANEL_H * len(panels))
    for i, p in enumerate(panels):
        _draw_panel(cv, p, i * PANEL_H, W, _scaled(ylabel, p["yexp"]), _scaled(xlabel, p["xexp"]))
    return cv.svg()


def _draw_panel(cv, p, top0, W, ylabel, xlabel):
    label_w = max(text_width([Run(s, False, 0)], 9) for s in p["ylabels"])
    top = top0 + (24.0 if p["title"] else 10.0)
    left, right, bottom = 30 + label_w, W - 12, top0 + PANEL_H - 36
    x0, x1, y0, y1 = p["x0"], p["x1"], p["y0"], p["y1"]

    def px(x, y):
        return (left + (x - x0) / (x1 - x0) * (right - left),
                bottom - (y - y0) / (y1 - y0) * (bottom - top))

    grid = "#e6e6e6"
    for v in p["xticks"]:
        cv.polyline([px(v, y0), px(v, y1)], color=grid, width=0.6)
    for v in p["yticks"]:
        cv.polyline([px(x0, v), px(x1, v)], color=grid, width=0.6)
    cv.polyline([px(0.0, y0), px(0.0, y1)], color="#999", width=0.6)
    cv.polyline([px(x0, y1), px(x0, y0), px(x1, y0)], width=0.8)
    for v, s in zip(p["xticks"], p["xlabels"]):
        x, y = px(v, y0)
        cv.polyline([(x, y), (x, y + 3.5)], width=0.8)
        cv.text(x, y + 5, [Run(s.replace("-", "\u2212"), False, 0)], size=9, anchor="middle",
                valign="top")
    for v, s in zip(p["yticks"], p["ylabels"]):
        x, y = px(x0, v)
        cv.polyline([(x, y), (x - 3.5, y)], width=0.8)
        cv.text(x - 5, y, [Run(s.replace("-", "\u2212"), False, 0)], size=9, anchor="end",
                valign="center")
    cv.text((left + right) / 2, top0 + PANEL_H - 6, label_runs(xlabel), size=10, anchor="middle")
    cv.text(12, (top + bottom) / 2, label_runs(ylabel), size=10, anchor="middle",
            valign="center", rotate=-90)
    if p["title"]:
        cv.text((left + right) / 2, top0 + 8, label_runs(p["title"]), size=9, anchor="middle",
                valign="top")
    for fill in p["fills"]:
        cv.polygon([px(a, b) for a, b in fill["pts"]], fill=FILLS[fill["style"]])
    for line in p["lines"]:
        cv.polyline([px(a, b) for a, b in line["pts"]], **STYLES[line["style"]])
    if "overlay" in p:
        cv.polyline([px(a, b) for a, b in p["overlay"]["pts"]], **STYLES["overlay"],
                    cls="overlay")
        x, y = px(x1, y1)           # a legend's sample of the line, left of its label
        x -= 2 + text_width(label_runs(OVERLAY_LABEL), 8) + 4
        cv.polyline([(x - 20, y + 8.5), (x, y + 8.5)], **STYLES["overlay"])
    for k, m in enumerate(p.get("impulses", [])):
        x, yb = px(0.0, m["base"])
        x += 3.0 * k                  # side by side when there are several
        for tip in m["tips"]:
            _, yt = px(0.0, tip)
            cv.polyline([(x, yb), (x, yt + (6 if yt < yb else -6))], width=1.6, cls="impulse")
            cv.arrowhead((x, yt), (0.0, yt - yb), length=7.0, half=3.0)
        _, ylab = px(0.0, m["tips"][0])
        runs = label_runs(m["label"])
        if x - left > text_width(runs, 9) + 10:     # left of the arrow, over t < 0, where
            cv.text(x - 5, ylab, runs, size=9, anchor="end", valign="center")  # it is flat
        else:
            cv.text(x + 5, ylab, runs, size=9, anchor="start", valign="center")
    for m in p["texts"]:
        x, y = px(m["t"], m["y"])
        dx, dy, anchor, valign = ANCHORS[m["pos"]]
        cv.text(x + dx, y + dy, label_runs(m["text"]), size=8, anchor=anchor, color="#808080",
                valign=valign)
    for m in p["points"]:
        x, y = px(m["t"], m["y"])
        cv.circle(x, y, 2.2)
        dx, dy, anchor, valign = ANCHORS[m["pos"]]
        cv.text(x + dx, y + dy, label_runs(LABELS[m["label"]]), size=9, anchor=anchor,
                valign=valign)



#: A panel from its lines and values (axes, ticks): for figures of samples, such as a
#: nonlinear simulation's.
finish_panel = _finish
