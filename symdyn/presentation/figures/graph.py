"""The linear graph's figure: its geometry and its drawing.

The geometry is computed once (:func:`graph_layout`) and drawn twice: as
SVG (beside the Markdown sheet) and as TikZ by the LaTeX template, which
only places the numbers it is given. Both draw at the same scale
(``unit_cm``) with the same font sizes (``label_pt``, ``small_pt``), so the
label boxes measured here hold in both.

As in Rowell and Wormley's figures, each domain's subgraph stands over its
own ground line: the nodes are dots in a row, a branch to ground is a
vertical drop (several drops from one node fan out side by side), and a
branch between two nodes is an arc above the row. Arcs are levelled
shortest first, each one level above every arc whose span overlaps its own
(so parallel branches are distinct arcs and arcs nest), and the arcs that
leave a node on one side leave it at angles spread apart, the higher the
steeper; so no branch runs along another or through a node it does not
join. A two-port's two branches are joined by a dashed link marked with
its law (TF, GY) and modulus; their nodes are placed at the ends of their
rows, their drops on the side facing each other. Every label is placed
greedily at the first of a few candidate positions whose box is clear of
all branches, nodes and labels (its own branch included); if some label
finds none, or arcs are squeezed too steep to part, the whole figure is
laid out again with more room. Subgraphs too wide for the page together go
on two rows; nothing is shrunk.
"""

from __future__ import annotations

import math

from ...model.domains import Role, is_ground
from ..text.latex import latex, name_latex, port_latex
from .graph_geometry import Placer, branch_polyline, fan_depths
from .svg import Canvas, Run, math_runs, text_width

__all__ = ["graph_layout", "graph_svg", "label_size", "link_tex", "ground_tex"]

UNIT_CM = 0.7               # one layout unit on the page
UNIT_PT = UNIT_CM / 2.54 * 72.27
LABEL_PT = 10.0             # branch labels (\small of the 11pt body)
SMALL_PT = 9.0              # node names, grounds, links (\footnotesize)
PAGE_CM = 16.0              # the text width (A4, 2.2 cm margins) less a little
ROW = 2.8                   # height of the node row above its ground line
DROP_GAP = 0.9              # least distance between two drops of one node
NODE_GAP = 2.0              # least distance between two nodes
ARC0, ARC_STEP = 0.8, 0.8   # apex height of the lowest arc, and per level
ARROW = 0.3                 # half the length of a branch's direction arrow
BOX = 0.16                  # half the side of a two-port's box
SOURCE_R = 0.2              # a source's circle
DOT_R = 0.09                # a node's dot (2pt)
PAD = 0.05                  # clearance kept around a label's box
LINK_Y = 0.8                # height of a two-port's link above the ground line


def label_size(tex, pt):
    """``(width, height)`` of a label's box in layout units (with padding)."""
    runs = math_runs(tex)
    w = text_width(runs, pt) * 1.15 / UNIT_PT
    sub = max((-r.level for r in runs if r.level < 0), default=0)
    h = pt * (1.0 + 0.3 * sub) / UNIT_PT
    return w + 2 * PAD, h + 2 * PAD


def _label_tex(b):
    return name_latex(b.name) if b.port is None else port_latex(b.element.name, b.port)


def link_tex(name_tex, law, modulus):
    """A two-port's mark: its name, TF or GY, and its modulus when that
    prints on one line (the TikZ template writes the same)."""
    tex = f"{name_tex}\\;\\mathrm{{{'TF' if law == 'transformer' else 'GY'}}}"
    return f"{tex}\\;{latex(modulus, fold_short_frac=True)}" if _one_line(modulus) else tex


def _one_line(modulus):
    return modulus is not None and "\\frac" not in latex(modulus, fold_short_frac=True)


def ground_tex(domain):
    """A ground line's label."""
    return f"g\\;(\\mathrm{{{domain}}})"


def _link_tex(el):
    return link_tex(name_latex(el.name), el.law.value, el.modulus)


def _components(lg):
    import networkx as nx
    und = lg.graph.to_undirected(as_view=True)
    comps, seen = [], set()
    for b in lg.branches:
        if b.tail not in seen:
            comp = nx.node_connected_component(und, b.tail)
            seen |= comp
            comps.append(comp)
    return comps


def _partner(lg, b):
    return next(x for x in lg.branches if x.element is b.element and x.port == 3 - b.port)


def _top(b):
    return b.head if is_ground(b.tail) else b.tail


def graph_layout(lg):
    """Positions of nodes, branches and labels (plain numbers)."""
    for room in (1.0, 1.3, 1.7, 2.2, 3.0):
        lay, ok = _layout(lg, room)
        if ok:
            break
    return lay


def _layout(lg, room):
    comps = _components(lg)
    comp_of = {n: i for i, c in enumerate(comps) for n in c}
    sizes = {b.name: label_size(_label_tex(b), LABEL_PT) for b in lg.branches}

    def side(b):           # where a port's partner lies: -1 left, +1 right, 0 neither
        if b.port is None:
            return 0
        o = _partner(lg, b)
        ca, co = comp_of[b.tail], comp_of[o.tail]
        return (co > ca) - (co < ca) if ca != co else (1 if b.port == 1 else -1)

    # the nodes of each component in a row; ground drops per node
    rows, drops = [], {}
    for ci, comp in enumerate(comps):
        order = []
        for b in lg.branches:
            for n in (b.tail, b.head):
                if n in comp and not is_ground(n) and n not in order:
                    order.append(n)
        key = {n: 0 for n in order}
        for b in lg.branches:
            if b.port is not None and comp_of[b.tail] == ci and (is_ground(b.tail) or
                                                                 is_ground(b.head)):
                o = _partner(lg, b)
                if comp_of[o.tail] != ci:
                    key[_top(b)] = side(b)
        order.sort(key=lambda n: key[n])
        rows.append(order)
        for b in lg.branches:
            if b.tail in comp and (is_ground(b.tail) or is_ground(b.head)):
                drops.setdefault(_top(b), []).append(b)
    for n, bs in drops.items():
        bs.sort(key=side)

    # offsets of each node's drops, and the room they take either side
    offs, extent = {}, {}
    for n, bs in drops.items():
        pos = [0.0]
        for b in bs[:-1]:
            pos.append(pos[-1] + max(DROP_GAP, sizes[b.name][0] + 0.45) * room)
        mid = pos[len(pos) // 2] if len(pos) % 2 else pos[-1] / 2   # odd: one straight down
        offs[n] = [p - mid for p in pos]
        extent[n] = (mid + 0.4, pos[-1] - mid + sizes[bs[-1].name][0] + 0.45)
    nodes, planes, x0 = {}, [], 0.0
    groups = []
    for ci, order in enumerate(rows):
        ground = next(n for n in comps[ci] if is_ground(n))
        row_y = max([ROW] + [max(fan_depths(offs[n])) + 1.8 for n in order if n in offs])
        x = x0 + extent.get(order[0], (0.4, 0.4))[0] + 0.3 if order else x0
        for i, n in enumerate(order):
            if i:
                prev = order[i - 1]
                x += max(NODE_GAP * room, extent.get(prev, (0, 0.5))[1] +
                         extent.get(n, (0.5, 0))[0] + 0.3)
            nodes[n] = [x, row_y]
        x1 = x + (extent.get(order[-1], (0, 0.6))[1] if order else 1.0) + 0.3
        groups.append((x0, x1))
        planes.append({"x1": x0, "x2": x1, "y": 0.0, "domain": ground.split(":", 1)[1]})

        x0 = x1 + 1.2
    # a two-port's link between two neighbouring drops needs room for its mark
    _widen_links(lg, nodes, planes, groups, drops, offs)
    # two rows when the subgraphs together are too wide for the page
    shift = {i: (0.0, 0.0) for i in range(len(rows))}
    height = _row_height(lg, nodes, room)
    if len(rows) > 1 and (groups[-1][1] + 1.0) * UNIT_CM > PAGE_CM:
        half = (groups[-1][1]) / 2
        split = next((i for i, g in enumerate(groups) if g[1] > half and i), len(rows) - 1)
        split = max(split, 1)
        dx = groups[split][0]
        for i in range(split, len(rows)):
            shift[i] = (-dx, -(height + 1.3))
    for ci, order in enumerate(rows):
        sx, sy = shift[ci]
        for n in order:
            nodes[n] = [nodes[n][0] + sx, nodes[n][1] + sy]
        planes[ci]["x1"] += sx
        planes[ci]["x2"] += sx
        planes[ci]["y"] += sy

    edges, ports = [], {}
    drops_of = {b.name for bs in drops.values() for b in bs}
    ground_y = {n: planes[comp_of[n]]["y"] for n in nodes}
    for n, bs in drops.items():
        x, y = nodes[n]
        g = ground_y[n]
        depth = fan_depths(offs[n])  # as when the row was raised
        for b, dx, dep in zip(bs, offs[n], depth):
            pts = [(x, y), (x + dx, y - dep), (x + dx, g)] if abs(dx) > 1e-9 else \
                [(x, y), (x, g)]
            if b.head == n:
                pts = pts[::-1]
            top_v = y - dep
            mid = (x + dx, (top_v + g) / 2)
            edges.append(_edge(b, pts, mid, (0.0, 1.0 if b.head == n else -1.0)))
            ports[b.name] = (x + dx, g + LINK_Y)
    # arcs: levels by interval colouring, shortest spans first
    arcs = [b for b in lg.branches if not (is_ground(b.tail) or is_ground(b.head))]
    arcs.sort(key=lambda b: (abs(nodes[b.tail][0] - nodes[b.head][0]),
                             lg.branches.index(b)))
    taken, height = [], {}
    for b in arcs:
        (xa, ya), (xc, _) = nodes[b.tail], nodes[b.head]
        lo, hi = min(xa, xc), max(xa, xc)
        # above every arc it overlaps (shorter ones come first), so arcs nest
        level = 1 + max((lv for l2, h2, lv in taken if lo < h2 - 1e-9 and l2 < hi - 1e-9),
                        default=-1)
        taken.append((lo, hi, level))
        h = (ARC0 + ARC_STEP * level) * room ** 0.5
        height[b.name] = max(h, sizes[b.name][1] + 0.45 + ARC_STEP * level) if level else h
    # at each node, the arcs leaving to one side leave the steeper the higher
    # they rise for their span, so arcs sharing a node part there (or cross)
    # instead of running together
    ends = {}
    for b in arcs:
        for n, m in ((b.tail, b.head), (b.head, b.tail)):
            ends.setdefault((n, nodes[m][0] > nodes[n][0]), []).append(b.name)
    slope = {}
    for key, names in ends.items():
        names.sort(key=lambda nm: height[nm])
        for i, nm in enumerate(names):
            angle = math.radians(20 + 68 * (i + 1) / (len(names) + 1))
            slope[key[0], nm] = math.tan(angle)
    leave = {key: [] for key in ends}     # the angles the arcs leave each node at
    squeezed = False
    for b in arcs:
        (xa, ya), (xc, _) = nodes[b.tail], nodes[b.head]
        big = 4 / 3 * height[b.name]
        s = 1.0 if xc > xa else -1.0
        ka, kc = big / slope[b.tail, b.name], big / slope[b.head, b.name]
        fit = min(1.0, 0.9 * abs(xc - xa) / (ka + kc))
        squeezed |= fit < 0.7
        c1, c2 = (xa + s * ka * fit, ya + big), (xc - s * kc * fit, ya + big)
        leave[b.tail, xc > xa].append(math.atan2(big, ka * fit))
        leave[b.head, xa > xc].append(math.atan2(big, kc * fit))
        mid = ((xa + 3 * c1[0] + 3 * c2[0] + xc) / 8, ya + height[b.name])
        e = _edge(b, [(xa, ya), (xc, ya)], mid, (s, 0.0))
        e["curved"], e["controls"] = True, [list(c1), list(c2)]
        edges.append(e)
        ports[b.name] = mid

    # arcs squeezed too steep to part at a node: lay out again, wider
    ok = all(b - a > math.radians(6) for angles in leave.values()
             for a, b in zip(sorted(angles), sorted(angles)[1:])) and not squeezed
    # labels, greedily: first everything that is drawn, then the labels
    pl = Placer()
    for e in edges:
        pl.add_line(branch_polyline(e))
        mx, my = e["mid"]
        r = SOURCE_R if e["kind"] == "source" else BOX if e["kind"] == "two_port" else 0.08
        pl.add_box((mx - r, my - r, mx + r, my + r))
    for p in planes:
        pl.add_line([(p["x1"], p["y"]), (p["x2"], p["y"])])
    for x, y in nodes.values():
        pl.add_box((x - DOT_R, y - DOT_R, x + DOT_R, y + DOT_R))
    couplings = []
    for el in [el for el, _, _ in lg.two_ports()]:
        p1, p2 = lg.ports(el)
        a, c = ports[p1.name], ports[p2.name]
        pts = [a, c]
        if abs(a[1] - c[1]) > 1e-9 and p1.name in drops_of and p2.name in drops_of:
            # on two rows: down from the first, across between the rows, up to the second
            lo = min(a[1], c[1])
            yb = planes[comp_of[_top(p1)]]["y"] - 0.75 if a[1] > c[1] else \
                planes[comp_of[_top(p2)]]["y"] - 0.75
            hi_pt, lo_pt = (a, c) if a[1] > c[1] else (c, a)
            side_x = lo_pt[0] - 0.6
            pts = [hi_pt, (hi_pt[0], yb), (side_x, yb), (side_x, lo), lo_pt]
        couplings.append({"name": el.name, "law": el.law.value, "modulus": el.modulus,
                          "show_modulus": _one_line(el.modulus),
                          "points": [list(p) for p in pts]})
        pl.add_line(pts)
    for e in sorted(edges, key=lambda e: not e["curved"]):
        w, h = sizes[e["name"]]
        mx, my = e["mid"]
        gap = (SOURCE_R if e["kind"] == "source" else BOX) + 0.06
        if e["curved"]:
            cands = [((mx, my + gap), (0, 1)), ((mx, my - gap), (0, -1))]
            line = branch_polyline(e, 20)
            for i in (10, 7, 13, 5, 15, 3, 17):        # along the arc, outside then inside
                (x1, y1), (x2, y2) = line[i - 1], line[i + 1]
                nx, ny = -(y2 - y1), x2 - x1
                nn = math.hypot(nx, ny) or 1.0
                nx, ny = (nx / nn, ny / nn) if ny / nn * (1 if e["direction"][0] > 0 else -1) \
                    >= 0 else (-nx / nn, -ny / nn)
                if ny < 0:
                    nx, ny = -nx, -ny
                px_, py_ = line[i]
                for sgn in (1, -1):
                    ax, ay = px_ + sgn * nx * 0.1, py_ + sgn * ny * 0.1
                    sx = 0 if abs(nx) < 0.4 else (1 if sgn * nx > 0 else -1)
                    cands.append(((ax, ay), (sx, sgn if abs(ny) > 0.3 else 0)))
        else:
            cands = [((mx + gap, my + dy), (1, 0)) for dy in (0.0, 0.25, -0.25, 0.5, -0.5)]
            cands += [((mx - gap, my + dy), (-1, 0)) for dy in (0.0, 0.25, -0.25)]
        e["label_at"], placed = pl.place((w, h), cands)
        ok &= placed
    node_list = []
    for n, (x, y) in nodes.items():
        size = label_size(f"\\mathrm{{{n}}}", SMALL_PT)
        cands = [((x + sx * d, y + sy * d), (sx, sy)) for d in (0.13, 0.3, 0.5, 0.75)
                 for sx, sy in ((-1, 1), (1, 1), (-1, -1), (1, -1), (0, 1), (-1, 0), (1, 0),
                                (0, -1))]
        at, placed = pl.place(size, cands)
        ok &= placed
        node_list.append({"name": n, "x": x, "y": y, "label_at": at})
    for p in planes:
        size = label_size(ground_tex(p["domain"]), SMALL_PT)
        p["label_at"], placed = pl.place(size, [((p["x1"], p["y"] - 0.08), (1, -1)),
                                                ((p["x2"], p["y"] - 0.08), (-1, -1))])
        ok &= placed
    lg_els = {el.name: el for el, _, _ in lg.two_ports()}
    for c in couplings:
        size = label_size(_link_tex(lg_els[c["name"]]), SMALL_PT)
        cands = []
        for (ax, ay), (cx, cy) in zip(c["points"], c["points"][1:]):
            if abs(ay - cy) > 1e-9:
                continue
            mx, my = (ax + cx) / 2, ay
            cands += [((mx + dx, my + sy * 0.06), (0, sy))
                      for dx in (0.0, -0.5, 0.5, -1.0, 1.0) for sy in (-1, 1)]
        c["label_at"], placed = pl.place(size, cands)
        ok &= placed
    xs = [x for b in pl.boxes for x in (b[0], b[2])] + [p[k] for p in planes
                                                        for k in ("x1", "x2")]
    ys = [y for b in pl.boxes for y in (b[1], b[3])] + \
        [y for p, q in pl.lines for y in (p[1], q[1])]
    bounds = [min(xs) - 0.2, min(ys) - 0.2, max(xs) + 0.2, max(ys) + 0.2]
    return {"nodes": node_list, "edges": edges, "planes": planes, "couplings": couplings,
            "bounds": bounds, "width": bounds[2] - bounds[0], "height": bounds[3] - bounds[1],
            "unit_cm": UNIT_CM, "unit_pt": UNIT_PT, "label_pt": LABEL_PT,
            "small_pt": SMALL_PT, "text_scale": 1.0}, ok


def _widen_links(lg, nodes, planes, groups, drops, offs):
    """Move nodes right so that a link between neighbouring drops has room for
    its mark under it (the mark is as wide as its text)."""
    xs = sorted((nodes[n][0] + dx, b.name) for n, bs in drops.items()
                for b, dx in zip(bs, offs[n]))
    for el in [el for el, _, _ in lg.two_ports()]:
        names = {b.name for b in lg.ports(el)}
        at = [i for i, (_, nm) in enumerate(xs) if nm in names]
        if len(at) != 2 or at[1] != at[0] + 1:
            continue
        need = label_size(_link_tex(el), SMALL_PT)[0] + 0.5
        short = need - (xs[at[1]][0] - xs[at[0]][0])
        if short <= 0:
            continue
        cut = xs[at[0]][0] + 1e-6
        for n in nodes:
            if nodes[n][0] + offs.get(n, [0.0])[0] > cut:
                nodes[n][0] += short
        for p, g in zip(planes, groups):
            p["x1"] += short if p["x1"] > cut else 0.0
            p["x2"] += short if p["x2"] > cut else 0.0
        groups[:] = [(p["x1"], p["x2"]) for p in planes]
        xs = [(x + (short if x > cut else 0.0), nm) for x, nm in xs]


def _row_height(lg, nodes, room):
    """A generous bound on a row's height above its ground (for two rows)."""
    n = sum(1 for b in lg.branches if not (is_ground(b.tail) or is_ground(b.head)))
    top = max((y for _, y in nodes.values()), default=ROW)
    return top + (ARC0 + ARC_STEP * max(n - 1, 0)) * room ** 0.5 + 0.8


def _edge(b, pts, mid, direction):
    kind = {Role.ACROSS_SOURCE: "source", Role.THROUGH_SOURCE: "source",
            Role.PORT: "two_port"}.get(b.category, "passive")
    label = b.name if b.port is None else f"{b.element.name} ({b.port})"
    ux, uy = direction
    return {"name": b.name, "label": label, "kind": kind,
            "points": [list(p) for p in pts], "curved": False, "controls": None,
            "mid": list(mid), "direction": [ux, uy],
            # the arrow along the branch at its midpoint, tail and head
            "arrow": [[mid[0] - ARROW * ux, mid[1] - ARROW * uy],
                      [mid[0] + ARROW * ux, mid[1] + ARROW * uy]],
            # a two-port's box around the midpoint: lower left, upper right
            "box": [[mid[0] - BOX, mid[1] - BOX], [mid[0] + BOX, mid[1] + BOX]],
            "label_at": list(mid), "symbol": b.element.kind}


def graph_svg(layout, names_latex=None):
    """The linear graph as an SVG string (deterministic), at the scale and
    font sizes of the TikZ figure."""
    names_latex = names_latex or {}
    x0, y0, x1, y1 = layout["bounds"]
    unit = layout["unit_pt"]
    cv = Canvas((x1 - x0) * unit, (y1 - y0) * unit)

    def px(p):
        return ((p[0] - x0) * unit, (y1 - p[1]) * unit)

    for pl in layout["planes"]:
        cv.polyline([px((pl["x1"], pl["y"])), px((pl["x2"], pl["y"]))], width=2.0)
        x, y = px(pl["label_at"])
        cv.text(x, y, math_runs(ground_tex(pl["domain"])), size=layout["small_pt"], anchor="middle",
                valign="center")
    for c in layout["couplings"]:
        pts = [px(p) for p in c["points"]]
        cv.polyline(pts, color="#737373", width=1.0, dash=(4, 2.5))
        for p in pts:
            cv.circle(*p, 2.0, fill="#737373")
        x, y = px(c["label_at"])
        name = names_latex.get(c["name"], name_latex(c["name"]))
        tex = link_tex(name, c["law"], c["modulus"] if c["show_modulus"] else None)
        cv.text(x, y, math_runs(tex), size=layout["small_pt"], anchor="middle",
                valign="center", color="#4d4d4d")
    for e in layout["edges"]:
        pts = [px(p) for p in e["points"]]
        if e["curved"]:
            cv.cubic(pts[0], px(e["controls"][0]), px(e["controls"][1]), pts[1], width=1.2)
        else:
            cv.polyline(pts, width=1.2)
        mx, my = e["mid"]
        dx, dy = e["direction"]
        if e["kind"] == "source":
            cx, cy = px((mx, my))
            cv.circle(cx, cy, SOURCE_R * unit, fill="#fff", stroke="#000", width=1.2)
        if e["kind"] == "two_port":
            (bx0, _), (_, by1) = e["box"]
            cv.rect(*px((bx0, by1)), 2 * BOX * unit, 2 * BOX * unit, width=1.2)
        cv.arrowhead(px(e["arrow"][1]), (dx, -dy), length=7.0, half=2.8)
        lx, ly = px(e["label_at"])
        cv.text(lx, ly, math_runs(names_latex.get(e["name"], name_latex(e["name"]))),
                size=layout["label_pt"], anchor="middle", valign="center")
    for n in layout["nodes"]:
        x, y = px((n["x"], n["y"]))
        cv.circle(x, y, 2.0)
        lx, ly = px(n["label_at"])
        cv.text(lx, ly, [Run(n["name"], False, 0)], size=layout["small_pt"],
                anchor="middle", valign="center")
    return cv.svg()
