"""The layout of one subsystem: its bodies in a row, the elements between them.

A mixin of :class:`symdyn.presentation.schematics.drawing._Layout` (see that module's
docstring for the rules).
"""

from __future__ import annotations

from ...lazyimport import lazy
from ...errors import DrawError
from ...model.domains import Role
from ...model.elements import Passive
from .parts import GAP, HALF, TOP, COLORS, Body, is_ground_name

elm = lazy("schemdraw.elements")
sym = lazy("symdyn.presentation.schematics.symbols")

__all__ = ["RowLayout"]


class RowLayout:
    """Lays out and draws one subsystem (a mixin of the layout)."""

    def subsystem(self, nodes, u, w, entry, exit_):
        dom = self.domain_of[nodes[0]]
        self.color = COLORS[dom]
        elec = dom == "electrical"
        order = self.body_order(nodes, entry, exit_)
        index = {n: i for i, n in enumerate(order)}
        bodies = [Body(n) for n in order]
        below = set(self.fig.get("below", []))
        above = set(self.fig.get("above", []))
        gaps = [[] for _ in range(len(order) + 1)]     # gap k is left of body k
        spans = []
        for el in self.p.elements:
            if el.is_two_port:
                continue
            live = [n for n in el.nodes if not is_ground_name(n)]
            if not live or live[0] not in index:
                continue
            if len(live) == 2:
                i, j = sorted((index[live[0]], index[live[1]]))
                if j == i + 1:
                    gaps[j].append(el)
                else:
                    spans.append((i, j, el))
                continue
            b = bodies[index[live[0]]]
            k = index[live[0]]
            role = el.role
            if role == Role.A and not elec:
                b.masses.append(el)
            elif role == Role.ACROSS_SOURCE and dom in ("translational", "rotational", "thermal"):
                if b.base is not None:
                    raise DrawError("cannot draw two velocity sources on one node",
                                    element=el.name)
                b.base = el
            elif role == Role.THROUGH_SOURCE and dom in ("translational", "rotational",
                                                         "thermal"):
                b.arrows.append(el)
            elif elec or el.name in below:
                b.floor.append(el)
            elif el.name in above:
                b.ceiling.append(el)
            elif k == 0 and entry is None and not (dom == "fluid" and len(order) == 1
                                                   and not role.is_source):
                b.left.append(el)       # (a single tank: filled from the left, drained right)
            elif k == len(order) - 1 and exit_ is None:
                b.right.append(el)
            else:
                b.floor.append(el)
        for o in self.p.outputs:
            letter, _, name = o.partition("_")
            try:
                el = self.p.element(name)
            except KeyError:
                continue
            if dom == "translational" and isinstance(el, Passive) and el.role == Role.A \
                    and letter in ("x", "v"):
                live = [n for n in el.nodes if not is_ground_name(n)]
                if live and live[0] in index:
                    bodies[index[live[0]]].outputs.append(o)
        # the arrows of through sources: a free side, else a lane of a gap
        arrow_lanes = {}
        for k, b in enumerate(bodies):
            for el in b.arrows:
                if k == 0 and entry is None and not b.left and "left" not in arrow_lanes.get(k, ()):
                    arrow_lanes.setdefault(k, []).append("left")
                elif k == len(bodies) - 1 and exit_ is None and not b.right \
                        and "right" not in arrow_lanes.get(k, ()):
                    arrow_lanes.setdefault(k, []).append("right")
                elif k + 1 < len(bodies):
                    gaps[k + 1].append(("arrow", el, k))
                    arrow_lanes.setdefault(k, []).append("gap")
                elif k > 0:
                    gaps[k].append(("arrow", el, k))
                    arrow_lanes.setdefault(k, []).append("gap")
                else:
                    raise DrawError(f"cannot place the arrow of {el.name!r}: both sides of its "
                                    "body are taken; add [figure] below = [...] naming an "
                                    "element to ground", element=el.name, key="figure.below")
        gaps[0] = list(bodies[0].left)
        gaps[len(order)] = list(bodies[-1].right)
        return self.place(dom, bodies, gaps, spans, arrow_lanes, u, w, entry, exit_)

    # -- sizes ------------------------------------------------------------
    def lane_size(self, item):
        """``(thickness along w, length along u)`` of one lane."""
        if isinstance(item, tuple):
            el = item[1]
            eu, ew = self.ext(self.label(el))
            if el.domain.name == "rotational":
                return max(1.2, ew + 0.7), self.arrow_len(el) + 0.6
            return max(2 * HALF, ew + 0.3), self.arrow_len(el) + 0.6
        eu, ew = self.ext(self.label(item))
        return 2 * self.lane_half(item) + ew + 0.15, max(GAP, eu + 0.8)

    def arrow_len(self, el):
        """The length of a source's arrow: its label fits over it."""
        return max(1.4, self.ext(self.label(el))[0] + 0.3)

    def lane_half(self, el):
        """Half the thickness of a symbol drawn along the row."""
        if el.kind in ("inductor", "flow_source", "pressure_source"):
            return 0.45
        if el.kind in ("voltage_source", "current_source"):
            return 0.6
        return HALF

    def body_label(self, b):
        if b.base is not None and not b.masses:
            return ""
        return ", ".join(self.label(m) for m in b.masses)

    def place(self, dom, bodies, gaps, spans, arrow_lanes, u, w, entry, exit_):
        elec = dom == "electrical"
        n = len(bodies)
        sizes = [[self.lane_size(x) for x in g] for g in gaps]
        thick = [sum(s[0] for s in g) for g in sizes]
        length = [max([s[1] for s in g] + [GAP]) for g in sizes]
        # body sizes
        for k, b in enumerate(bodies):
            b.lanes = (len(gaps[k]) + (k == 0 and entry is not None),
                       len(gaps[k + 1]) + (k == n - 1 and exit_ is not None))
            side = max(thick[k], thick[k + 1])
            b.point = (dom in ("fluid", "thermal", "rotational") and not b.masses
                       and b.base is None and not b.floor and not b.ceiling
                       and max(b.lanes) <= 1 and not b.arrows)
            if elec or b.point:
                b.h = 0.0
            else:
                eu, ew = self.ext(self.body_label(b) or "M")
                b.h = max(0.7, side / 2 + 0.1, ew / 2 + 0.2)
            b.slots, floor_w = self.floor_slots(b, elec)
            if dom == "rotational" and (b.masses or b.base):
                width = max(0.4, floor_w)
            elif b.masses or b.base:
                width = max(1.3, self.ext(self.body_label(b))[0] + 0.4 if b.masses else 1.3,
                            floor_w)
                if b.outputs or b.base:
                    text = self.top_text(b)
                    n_in = sum(1 for _, j, _ in spans if j == k)
                    n_out = sum(1 for i, _, _ in spans if i == k)
                    width = max(width, 0.3 * (1 + n_in + n_out) + max(0.9, self.ext(text)[0])
                                + 0.45)
            elif elec or b.point:
                width = floor_w
            else:
                width = max(0.16, floor_w)
            if dom == "translational" and len(b.masses) > 1:
                width = max(width, sum(self.ext(self.label(m))[0] + 0.4 for m in b.masses))
            zone = 0.6 + max(0.9, self.ext(self.top_text(b))[0]) \
                if (b.outputs or b.base) and dom != "rotational" else 0.0
            b.cslots, ceil_w = self.ceiling_slots(b, zone)
            b.width = max(width, ceil_w)
        # positions along the row
        cur = u
        if entry is None and gaps[0]:
            wall_left = cur
            cur += length[0]
        else:
            wall_left = None
            if entry is None and any(a == "left" for a in arrow_lanes.get(0, ())):
                cur += self.arrow_len(bodies[0].arrows[0]) + 0.4
        for k, b in enumerate(bodies):
            if k > 0:
                cur += length[k]
            b.u0, b.u1 = cur, cur + b.width
            cur = b.u1
        wall_right = None
        if exit_ is None and gaps[n]:
            cur += length[n]
            wall_right = cur
        elif exit_ is None and any(a == "right" for a in arrow_lanes.get(n - 1, ())):
            sides = arrow_lanes[n - 1]
            cur += self.arrow_len(bodies[-1].arrows[sides.index("right")]) + 0.4
        # the floor
        floor_bodies = [b for b in bodies if b.floor]
        depth = 0.0
        for b in floor_bodies:
            for e in b.floor:
                depth = max(depth, self.ext(self.label(e))[1])
        hmax = max(b.h for b in bodies)
        w_floor = w - (hmax + 2.2 + (depth if self.direction != "right" else 0.0)) \
            if (floor_bodies or elec) else None
        if elec:
            w_floor = min(w_floor, w - 3.0)
        ceil = [b for b in bodies if b.ceiling]
        w_ceil = w + hmax + TOP + 1.8 if ceil else None
        info = {"u_end": cur, "w": w, "bodies": bodies, "w_floor": w_floor, "dom": dom}
        self.draw_bodies(dom, bodies, w)
        self.draw_gaps(dom, bodies, gaps, sizes, thick, w, wall_left, wall_right)
        self.draw_floor(dom, bodies, w, w_floor, entry, exit_)
        self.draw_ceiling(dom, bodies, w, w_ceil)
        self.draw_spans(dom, bodies, spans, w, ceil)
        self.draw_arrows(dom, bodies, arrow_lanes, w, entry, exit_)
        return info

    # -- drawing one subsystem ---------------------------------------------
    def draw_bodies(self, dom, bodies, w):
        for b in bodies:
            r = self.rect(b.u0, w - b.h, b.u1, w + b.h)
            if dom == "electrical":
                self.bodies[b.node] = self.rect(b.u0, w, b.u1, w)
                self.wire((b.u0, w), (b.u1, w))
                continue
            self.bodies[b.node] = r
            x0, y0, x1, y1 = r
            if b.point:
                self.add("wire", None, elm.Dot(radius=0.08).at(self.pt(b.u0, w))
                         .color(self.color))
                continue
            if dom == "translational" and len(b.masses) > 1 and b.base is None:
                # masses rigidly joined: blocks side by side, one body
                step = (b.u1 - b.u0) / len(b.masses)
                for i, m in enumerate(b.masses):
                    self.add("body", b.node, sym.Block(*self.rect(b.u0 + i * step, w - b.h,
                                                                  b.u0 + (i + 1) * step, w + b.h),
                                                       fill="#eeeeee", color=self.color))
                    self.text(b.u0 + (i + 0.5) * step, w, self.label(m), side="c", owner=b.node)
                    self.ends.setdefault(m.name, []).append((b.node, None))
                continue
            if b.base is not None:
                e = sym.Block(x0, y0, x1, y1, hatched=True, color=self.color)
            elif not b.masses:
                e = sym.Block(x0, y0, x1, y1, fill="#bbbbbb", color=self.color)
            elif dom == "rotational":
                e = sym.Disk(x0, y0, x1, y1, color=self.color)
            elif dom == "fluid":
                e = sym.Tank(x0, y0, x1, y1, color=self.color)
            elif dom == "thermal":
                e = sym.Block(x0, y0, x1, y1, fill="#fbe3cf", color=self.color)
            else:
                e = sym.Block(x0, y0, x1, y1, fill="#eeeeee", color=self.color)
            self.add("body", b.node, e)
            for m in b.masses:
                self.ends.setdefault(m.name, []).append((b.node, None))
            text = self.body_label(b)
            if text and dom != "rotational":
                self.text((b.u0 + b.u1) / 2, w, text, side="c", owner=b.node)
            elif text:
                self.text((b.u0 + b.u1) / 2, w + b.h + 0.1, text)

    def draw_lane_item(self, dom, el, a, b, na, nb):
        if dom == "electrical":
            return self.electrical(el, a, b, na, nb)
        cls = self.symbol(el)
        kw = {}
        if cls is sym.Pump:
            kw["pressure"] = el.role == Role.ACROSS_SOURCE
        return self.two_term(cls, el, a, b, na, nb, **kw)

    def symbol(self, el):
        kind = el.kind
        table = {"spring": sym.Spring, "damper": sym.Dashpot, "torsional_spring": sym.Shaft,
                 "rotational_damper": sym.Dashpot, "fluid_resistor": sym.Valve,
                 "fluid_inertor": sym.Pipe, "flow_source": sym.Pump, "pressure_source": sym.Pump,
                 "thermal_resistor": sym.Spring, "fluid_capacitor": sym.Pipe}
        if kind in table:
            return table[kind]
        if el.role.is_source:
            return sym.Actuator
        raise DrawError(f"cannot draw the {kind} {el.name!r} between two bodies; add [figure] "
                        "order = [...]", element=el.name, key="figure.order")

    def draw_gaps(self, dom, bodies, gaps, sizes, thick, w, wall_left, wall_right):
        elec = dom == "electrical"
        n = len(bodies)
        for k, g in enumerate(gaps):
            if not g:
                continue
            if k == 0:
                ua, na = wall_left, "g"
                ub, nb = bodies[0].u0, bodies[0].node
            elif k == n:
                ua, na = bodies[-1].u1, bodies[-1].node
                ub, nb = wall_right, "g"
            else:
                ua, na = bodies[k - 1].u1, bodies[k - 1].node
                ub, nb = bodies[k].u0, bodies[k].node
            lo = w if elec else w - thick[k] / 2
            near = [bodies[i] for i in (k - 1, k) if 0 <= i < n]
            if len(g) == 1 and any(x.point for x in near):
                lo = w - (HALF if isinstance(g[0], tuple) else self.lane_half(g[0]))
            cur = lo
            tops = []
            for item, (th, _) in zip(g, sizes[k]):
                half = HALF if isinstance(item, tuple) else self.lane_half(item)
                wl = cur if elec and cur == lo else cur + half
                cur += th
                tops.append(wl)
                if isinstance(item, tuple):
                    continue               # an arrow, drawn with its body
                self.lane(dom, item, k, n, ua, ub, na, nb, wl, bodies)
            if elec and len(g) > 1:
                top = tops[-1]
                if na != "g":
                    self.wire((ua, w), (ua, top))
                if nb != "g":
                    self.wire((ub, w), (ub, top))
                for b in (bodies[k - 1] if k > 0 else None, bodies[k] if k < n else None):
                    if b is not None:
                        x0, y0, x1, y1 = self.bodies[b.node]
                        r = self.rect(b.u0, w, b.u1, top)
                        self.bodies[b.node] = (min(x0, r[0]), min(y0, r[1]), max(x1, r[2]),
                                               max(y1, r[3]))
            if not elec:
                for item, wl in zip(g, tops):
                    if isinstance(item, tuple):
                        self.gap_arrows[item[1].name] = (k, wl)
            if k == 0 and na == "g" or k == n and nb == "g":
                wall_u = ua if k == 0 else ub
                half = thick[k] / 2 + 0.2
                side = -1 if k == 0 else 1
                self.ground_line((wall_u, w - half), (wall_u, w + half), (side, 0))

    def ground_line(self, a, b, side):
        pa, pb = self.pt(*a), self.pt(*b)
        sx, sy = self.pt(*side)
        e = sym.Ground(pa, pb, (sx, sy), color=self.color)
        self.add("ground", None, e)
        self.grounds.append((pa, pb))

    def lane(self, dom, el, k, n, ua, ub, na, nb, wl, bodies):
        """One element of a gap, from ua to ub on lane wl, its label over it."""
        if dom == "electrical" and not (el.nodes[0] == na or is_ground_name(el.nodes[0]) and na == "g"):
            a, b, xa, xb = (ub, wl), (ua, wl), nb, na
        else:
            a, b, xa, xb = (ua, wl), (ub, wl), na, nb
        if el.role == Role.THROUGH_SOURCE or el.role == Role.ACROSS_SOURCE:
            # a source points from its first node to its second
            if is_ground_name(el.nodes[0]) and xa != "g" or (not is_ground_name(el.nodes[0])
                                                      and el.nodes[0] != xa):
                a, b, xa, xb = b, a, xb, xa
        self.draw_lane_item(dom, el, a, b, xa, xb)
        mid = (ua + ub) / 2
        self.text(mid, wl + self.lane_half(el), self.label(el))
