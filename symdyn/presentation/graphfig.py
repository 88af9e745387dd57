"""The linear graph's figure: its geometry and its drawing.

The geometry is computed once (:func:`graph_layout`) and drawn twice: as
SVG (:mod:`symdyn.presentation.svg`, beside the Markdown sheet) and as TikZ by the LaTeX
template, which only places the numbers it is given. Each domain's
subgraph is drawn over its own ground plane; the nodes stand in a row
above it, every branch is an arc (or, to ground, a drop) with an arrow in
the positive direction of its through variable, and sources are drawn as
circles.
"""

from __future__ import annotations

import math


from ..model.domains import Role, is_ground
from .svg import Canvas, Run, math_runs

__all__ = ["graph_layout", "graph_svg"]

NODE_GAP = 2.6
DROP_GAP = 1.3          # between branches that drop from one node to ground
HEIGHT = 2.0
ARROW = 0.45            # half the length of a branch's direction arrow
BOX = 0.16              # half the side of a two-port's box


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
            if is_ground(m) and not is_ground(n):
                drops[n] = drops.get(n, 0) + 1
    gap = max(NODE_GAP, DROP_GAP * max(drops.values(), default=1) + 1.2)
    for comp in comps:
        order = []
        for b in lg.branches:
            for n in (b.tail, b.head):
                if n in comp and not is_ground(n) and n not in order:
                    order.append(n)
        ground = next(n for n in comp if is_ground(n))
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
        if is_ground(a) or is_ground(c):
            top = c if is_ground(a) else a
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
    kind = {Role.ACROSS_SOURCE: "source", Role.THROUGH_SOURCE: "source",
            Role.PORT: "two_port"}.get(b.category, "passive")
    label = b.name if b.port is None else f"{b.element.name} ({b.port})"
    off = (-dy / norm * 0.32, dx / norm * 0.32)
    if not curved:
        off = (0.3, 0.0)
    ux, uy = dx / norm, dy / norm
    # the arc as the cubic Bezier TikZ draws: control points 2/3 of the way
    # from each end to the quadratic's control point
    controls = None
    if curved:
        (x0, y0), (xc, yc) = pts[0], pts[1]
        controls = [[(x0 + 2 * xc) / 3, (y0 + 2 * yc) / 3],
                    [(x2 + 2 * xc) / 3, (y2 + 2 * yc) / 3]]
    return {"name": b.name, "label": label, "latex": b.name, "kind": kind,
            "points": [list(p) for p in pts], "curved": curved, "controls": controls,
            "mid": list(mid), "direction": [ux, uy],
            # the arrow along the branch at its midpoint, tail and head
            "arrow": [[mid[0] - ARROW * ux, mid[1] - ARROW * uy],
                      [mid[0] + ARROW * ux, mid[1] + ARROW * uy]],
            # a two-port's box around the midpoint: lower left, upper right
            "box": [[mid[0] - BOX, mid[1] - BOX], [mid[0] + BOX, mid[1] + BOX]],
            "label_at": [mid[0] + off[0], mid[1] + off[1]],
            "symbol": b.element.kind}


def graph_svg(layout, names_latex):
    """The linear graph as an SVG string (deterministic)."""
    w = max(layout["width"], 2.5)
    xlim, ylim = (-0.6, w + 0.9), (-0.8, layout["height"] + 0.6)
    unit = 0.62 * 72                    # pixels (points) per unit of the layout
    cv = Canvas((xlim[1] - xlim[0]) * unit, (ylim[1] - ylim[0]) * unit)

    def px(p):
        return ((p[0] - xlim[0]) * unit, (ylim[1] - p[1]) * unit)

    for pl in layout["planes"]:
        cv.polyline([px((pl["x1"], pl["y"])), px((pl["x2"], pl["y"]))], width=2.2)
        x, y = px((pl["x1"], pl["y"] - 0.32))
        cv.text(x, y, [Run(f"g ({pl['domain']})", False, 0)], size=8, valign="top")
    for e in layout["edges"]:
        pts = [px(p) for p in e["points"]]
        dash = (5, 3) if e["kind"] == "two_port" else None
        if e["curved"]:
            cv.quad(pts[0], pts[1], pts[2], width=1.3, dash=dash)
        else:
            cv.polyline(pts, width=1.3, dash=dash)
        mx, my = e["mid"]
        dx, dy = e["direction"]
        if e["kind"] == "source":
            cx, cy = px((mx, my))
            cv.circle(cx, cy, 0.2 * unit, fill="#fff", stroke="#000", width=1.3)
        if e["kind"] == "two_port":
            (bx0, _), (_, by1) = e["box"]
            cv.rect(*px((bx0, by1)), 2 * BOX * unit, 2 * BOX * unit, width=1.3)
        cv.arrowhead(px(e["arrow"][1]), (dx, -dy))
        lx, ly = px(e["label_at"])
        cv.text(lx + 0.05 * unit, ly, math_runs(names_latex.get(e["name"], e["label"])),
                size=11, valign="center")
    for c in layout["couplings"]:
        cv.polyline([px(p) for p in c["points"]], color="#737373", width=1.0, dash=(4, 2.5))
        x, y = px(c["label_at"])
        cv.text(x, y, math_runs(names_latex.get(c["name"], c["name"])), size=10,
                anchor="middle", valign="bottom", color="#4d4d4d")
    for n in layout["nodes"]:
        x, y = px((n["x"], n["y"]))
        cv.circle(x, y, 0.07 * unit)
        cv.text(x, y - 0.22 * unit, [Run(n["name"], False, 0)], size=10, anchor="middle",
                valign="bottom")
    return cv.svg()
