"""Figures: the linear graph's geometry and drawing, and the response sketch.

The geometry is computed once (:func:`graph_layout`) and drawn twice: as
SVG with matplotlib (beside the Markdown sheet) and as TikZ by the LaTeX
template, which only places the numbers it is given. Each domain's
subgraph is drawn over its own ground plane; the nodes stand in a row
above it, every branch is an arc (or, to ground, a drop) with an arrow in
the positive direction of its through variable, and sources are drawn as
circles.

matplotlib is imported only when an SVG is drawn.
"""

from __future__ import annotations

import io
import math

import sympy

from .elements import t
from .response import sample

__all__ = ["graph_layout", "graph_svg", "sketch_data", "sketch_svg"]

NODE_GAP = 2.6
DROP_GAP = 1.3          # between branches that drop from one node to ground
HEIGHT = 2.0


def graph_layout(lg):
    """Positions of nodes, branches and labels (plain numbers)."""
    import networkx as nx

    comps = []
    seen = set()
    for b in lg.branches:          # components in declaration order
        if b.tail in seen:
            continue
        comp = nx.node_connected_component(lg.graph.to_undirected(as_view=True), b.tail)
        seen |= comp
        comps.append(comp)
    nodes, edges, planes = {}, [], []
    x0 = 0.0
    drops = {}
    for b in lg.branches:
        for n, m in ((b.tail, b.head), (b.head, b.tail)):
            if m.startswith("g:") and not n.startswith("g:"):
                drops[n] = drops.get(n, 0) + 1
    gap = max(NODE_GAP, DROP_GAP * max(drops.values(), default=1) + 1.2)
    for comp in comps:
        order = []
        for b in lg.branches:
            for n in (b.tail, b.head):
                if n in comp and not n.startswith("g:") and n not in order:
                    order.append(n)
        ground = next(n for n in comp if n.startswith("g:"))
        for i, n in enumerate(order):
            nodes[n] = (x0 + gap * (i + 0.5), HEIGHT)
        width = gap * max(len(order), 1)
        planes.append({"x1": x0, "x2": x0 + width, "y": 0.0,
                       "domain": ground.split(":", 1)[1]})
        nodes[ground] = None
        x0 += width + 1.4
    # branches
    to_ground = {}
    between = {}
    for b in lg.branches:
        a, c = b.tail, b.head
        if a.startswith("g:") or c.startswith("g:"):
            top = c if a.startswith("g:") else a
            to_ground.setdefault(top, []).append(b)
        else:
            key = tuple(sorted((a, c), key=lambda n: nodes[n][0]))
            between.setdefault(key, []).append(b)
    for top, bs in to_ground.items():
        x, y = nodes[top]
        k = len(bs)
        for j, b in enumerate(bs):
            dx = (j - (k - 1) / 2) * DROP_GAP
            up = b.head == top
            down_pts = [(x, y), (x + dx, y), (x + dx, 0.0)] if dx else [(x, y), (x, 0.0)]
            pts = down_pts[::-1] if up else down_pts
            edges.append(_edge(b, pts, (x + dx, y / 2), (x, y)))
    for (a, c), bs in between.items():
        (xa, ya), (xc, yc) = nodes[a], nodes[c]
        span = abs(xc - xa) / gap
        k = len(bs)
        for j, b in enumerate(bs):
            bend = (j - (k - 1) / 2) * 0.9 + (0.45 * (span - 1) if span > 1 else 0)
            mid = ((xa + xc) / 2, ya + bend)
            start, end = ((xa, ya), (xc, yc)) if b.tail == a else ((xc, yc), (xa, ya))
            ctrl = (mid[0], ya + 2 * bend)
            edges.append(_edge(b, [start, ctrl, end], mid, None, curved=True))
    node_list = [{"name": n, "x": p[0], "y": p[1]} for n, p in nodes.items() if p]
    width = x0 - 1.4
    # each two-port drawn between its two ports: a dashed link over the top
    couplings = []
    mids = {e["name"]: e["mid"] for e in edges if e["kind"] == "two_port"}
    for b in lg.branches:
        if b.port == 1:
            other = next(x for x in lg.branches if x.element is b.element and x.port == 2)
            (xa, ya), (xb, yb) = mids[b.name], mids[other.name]
            top = HEIGHT + 0.8
            couplings.append({"name": b.element.name, "points": [[xa, ya], [xa, top],
                                                                  [xb, top], [xb, yb]],
                              "label_at": [(xa + xb) / 2, top + 0.12]})
    return {"nodes": node_list, "edges": edges, "planes": planes, "width": width,
            "height": HEIGHT + 1.2, "couplings": couplings,
            "unit_cm": min(0.9, 15.0 / max(width + 1.5, 1.0)),
            "text_scale": max(0.6, min(0.9, 15.0 / max(width + 1.5, 1.0)) / 0.9)}


def _edge(b, pts, mid, top, curved=False):
    (x1, y1), (x2, y2) = pts[0], pts[-1]
    # the direction along the branch at its midpoint: for an arc (quadratic
    # Bezier) end minus start; for a drop to ground, along its vertical run
    dx, dy = (x2 - x1, y2 - y1) if curved else (0.0, y2 - y1)
    norm = math.hypot(dx, dy) or 1.0
    kind = {"across_source": "source", "through_source": "source",
            "two_port": "two_port"}.get(b.category, "passive")
    label = b.name if b.port is None else f"{b.element.name} ({b.port})"
    off = (-dy / norm * 0.32, dx / norm * 0.32)
    if not curved:
        off = (0.3, 0.0)
    return {"name": b.name, "label": label, "latex": b.name, "kind": kind,
            "points": [list(p) for p in pts], "curved": curved,
            "mid": list(mid), "direction": [dx / norm, dy / norm],
            "label_at": [mid[0] + off[0], mid[1] + off[1]],
            "symbol": b.element.kind}


def graph_svg(layout, names_latex):
    """The linear graph as an SVG string (deterministic)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle, FancyArrowPatch, PathPatch, Rectangle
    from matplotlib.path import Path

    w = max(layout["width"], 2.5)
    xlim, ylim = (-0.6, w + 0.9), (-0.8, layout["height"] + 0.6)
    scale = 0.62                      # inches per unit of the layout
    fig = plt.figure(figsize=((xlim[1] - xlim[0]) * scale, (ylim[1] - ylim[0]) * scale))
    ax = fig.add_axes([0, 0, 1, 1])
    for pl in layout["planes"]:
        ax.plot([pl["x1"], pl["x2"]], [pl["y"], pl["y"]], color="black", lw=2.2)
        ax.text(pl["x1"], pl["y"] - 0.32, f"g ({pl['domain']})", fontsize=8, va="top")
    for e in layout["edges"]:
        pts = e["points"]
        if e["curved"]:
            path = Path(pts, [Path.MOVETO, Path.CURVE3, Path.CURVE3])
        else:
            path = Path(pts, [Path.MOVETO] + [Path.LINETO] * (len(pts) - 1))
        ax.add_patch(PathPatch(path, fill=False, lw=1.3,
                               ls="--" if e["kind"] == "two_port" else "-"))
        mx, my = e["mid"]
        dx, dy = e["direction"]
        if e["kind"] == "source":
            ax.add_patch(Circle((mx, my), 0.2, fill=True, fc="white", ec="black", lw=1.3,
                                zorder=3))
        if e["kind"] == "two_port":
            ax.add_patch(Rectangle((mx - 0.16, my - 0.16), 0.32, 0.32, fc="white",
                                   ec="black", lw=1.3, zorder=3))
        ax.add_patch(FancyArrowPatch((mx - dx * 0.45, my - dy * 0.45),
                                     (mx + dx * 0.45, my + dy * 0.45),
                                     arrowstyle="-|>", mutation_scale=11, lw=0, color="black",
                                     zorder=4))
        lx, ly = e["label_at"]
        ax.text(lx + 0.05, ly, "$" + names_latex.get(e["name"], e["label"]) + "$",
                fontsize=10, ha="left", va="center", zorder=5)
    for c in layout["couplings"]:
        xs, ys = zip(*c["points"])
        ax.plot(xs, ys, color="0.45", lw=1.0, ls="--", zorder=2)
        ax.text(c["label_at"][0], c["label_at"][1], "$" + names_latex.get(c["name"], c["name"])
                + "$", fontsize=9, ha="center", va="bottom", color="0.3")
    for n in layout["nodes"]:
        ax.add_patch(Circle((n["x"], n["y"]), 0.07, color="black", zorder=5))
        ax.text(n["x"], n["y"] + 0.22, n["name"], fontsize=10, ha="center", va="bottom")
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    ax.axis("off")
    return _svg(fig)


def _svg(fig):
    import matplotlib.pyplot as plt
    buf = io.StringIO()
    with plt.rc_context({"svg.hashsalt": "symdyn", "svg.fonttype": "none"}):
        fig.savefig(buf, format="svg", metadata={"Date": None, "Creator": "symdyn"})
    plt.close(fig)
    return buf.getvalue()


def sketch_data(res, points=241):
    """Samples of a response and its marks (final value, tau, peak), with a
    short stretch before t = 0 at the value y(0-), so a jump shows."""
    import numpy as np
    fig = res.figures
    T = fig["t_end"]
    ts = np.linspace(0.0, T, points)
    ys = sample(res.response, ts)
    big = float(np.max(np.abs(ys))) if len(ys) else 0.0
    ys[np.abs(ys) <= 1e-12 * big] = 0.0          # round-off, not a value
    before = fig["initial_value"]
    for j in res.jumps:
        if j.get("cause") == "output" and j["variable"] == res.name:
            before = float(sympy.N(j["before"]))
    t0 = -0.06 * T
    marks = []
    if fig.get("final_value") is not None:
        marks.append({"kind": "final", "value": fig["final_value"]})
    taus = fig.get("time_constants") or []
    if fig.get("peak_time") is not None:
        marks.append({"kind": "peak", "t": fig["peak_time"], "value": fig["peak_value"]})
    elif fig.get("order") == 1 and len(taus) == 1 and fig.get("final_value") is not None:
        tau = taus[0]
        if tau < T:
            yt = float(np.real(complex(res.response.subs(t, tau).evalf(15))))
            marks.append({"kind": "tau", "t": tau, "value": yt})
    lo = min(float(np.min(ys)), before, 0.0)
    hi = max(float(np.max(ys)), before, 0.0)
    span = (hi - lo) or 1.0
    return {"t": [float(x) for x in ts], "y": [float(y) for y in ys], "marks": marks,
            "t_end": float(T), "t_start": float(t0), "before": float(before),
            "ymin": lo - 0.06 * span, "ymax": hi + 0.12 * span,
            "rising": float(ys[-1]) >= float(ys[0])}


def sketch_svg(data, ylabel, xlabel="$t$ (s)"):
    """The sketch of a response as SVG."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.6, 3.2))
    fig.subplots_adjust(left=0.14, right=0.97, bottom=0.16, top=0.95)
    ax.plot([data["t_start"], 0.0], [data["before"], data["before"]], color="black", lw=1.6)
    ax.plot([0.0, 0.0], [data["before"], data["y"][0]], color="black", lw=1.0, ls=":")
    ax.plot(data["t"], data["y"], color="black", lw=1.6)
    ax.axvline(0.0, color="0.6", lw=0.6)
    for m in data["marks"]:
        if m["kind"] == "final":
            ax.axhline(m["value"], color="gray", ls="--", lw=0.9)
            ax.text(data["t_end"], m["value"], "final value ",
                    fontsize=8, va="top" if data["rising"] else "bottom", ha="right",
                    color="gray")
        elif m["kind"] == "tau":
            ax.plot([m["t"], m["t"]], [data["ymin"], m["value"]], color="gray", ls=":", lw=0.9)
            ax.plot([m["t"]], [m["value"]], "o", color="black", ms=3.5)
            ax.text(m["t"], m["value"], r"  $t=\tau$", fontsize=8,
                    va="bottom" if not data["rising"] else "top", ha="left")
        elif m["kind"] == "peak":
            ax.plot([m["t"]], [m["value"]], "o", color="black", ms=3.5)
            ax.text(m["t"], m["value"], "  peak", fontsize=8, va="bottom")
    ax.set_xlim(data["t_start"], data["t_end"])
    ax.set_ylim(data["ymin"], data["ymax"])
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, color="0.9", lw=0.6)
    for side in ("top", "right"):
        ax.spines[side].set_visible(False)
    return _svg(fig)
