"""The layout of one subsystem: its bodies in a row, the elements between them.

A mixin of :class:`symdyn.presentation.schematics.drawing._Layout` (see that module's
docstring for the rules).
"""

from __future__ import annotations

import functools

from ...lazyimport import lazy
from ...errors import DrawError
from ...model.domains import FRICTION_KINDS, Role
from ...model.elements import Passive
from .parts import GAP, HALF, TOP, COLORS, Body, is_ground_name

elm = lazy("schemdraw.elements")
sym = lazy("symdyn.presentation.schematics.symbols")
fr = lazy("symdyn.presentation.schematics.friction")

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
        for el in self.branches():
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
            elif el.kind in FRICTION_KINDS and dom in ("translational", "rotational"):
                b.rough.append(el)      # the body on a rough floor, the disk on its brake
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
        arrow_lanes = self.arrow_sides(bodies, gaps, entry, exit_)
        if spans:
            for b in bodies:            # spans run where a ceiling would: the ceiling's
                b.floor.extend(b.ceiling)   # elements go to the floor instead
                b.ceiling = []
        for b in bodies:
            if b.rough and b.floor:     # elements hang from its bottom to the floor: its
                b.floor = b.rough + b.floor     # friction is drawn as one of them (a pad)
                b.rough = []
        gaps[0] = list(bodies[0].left)
        gaps[len(order)] = list(bodies[-1].right)
        return self.place(dom, bodies, gaps, spans, arrow_lanes, u, w, entry, exit_)

    def arrow_sides(self, bodies, gaps, entry, exit_):
        """Where each body's force, torque or heat arrow goes: body index ->
        a side per arrow (``left``, ``right``, ``gap``, ``top``).

        In turn: a free end of the row (the first body's left, the last one's
        right, when no two-port and no wall is there); a lane of the gap to a
        neighbour; an end of the row whose wall's elements then go to the
        floor; beside an arrow already on a free end (stacked); over the body
        (a body between two two-ports, with no neighbour and no end of its own).
        """
        n = len(bodies)
        arrow_lanes = {}
        for k, b in enumerate(bodies):
            sides = arrow_lanes.setdefault(k, [])
            left_end = k == 0 and entry is None
            right_end = k == n - 1 and exit_ is None
            for el in b.arrows:
                if left_end and not b.left and "left" not in sides:
                    sides.append("left")
                elif right_end and not b.right and "right" not in sides:
                    sides.append("right")
                elif k + 1 < n:
                    gaps[k + 1].append(("arrow", el, k))
                    sides.append("gap")
                elif k > 0:
                    gaps[k].append(("arrow", el, k))
                    sides.append("gap")
                elif left_end and b.left:
                    b.floor.extend(b.left)      # the wall's elements to the floor
                    b.left = []
                    sides.append("left")
                elif right_end and b.right:
                    b.floor.extend(b.right)
                    b.right = []
                    sides.append("right")
                elif left_end or right_end:
                    sides.append("left" if left_end and (not right_end or sides.count("left")
                                                         <= sides.count("right")) else "right")
                elif el.domain.name == "rotational":
                    sides.append("top")
                else:                           # beside the rod to the next two-port
                    sides.append("right")
        for k, b in enumerate(bodies):
            for side in ("left", "right"):
                els = [el for el, sd in zip(b.arrows, arrow_lanes[k]) if sd == side]
                if els:
                    raised = side == "right" and k == n - 1 and exit_ is not None
                    b.sides[side] = self.stack_arrows(els, raised)
            b.tops = [el for el, sd in zip(b.arrows, arrow_lanes[k]) if sd == "top"]
        return arrow_lanes

    def stack_arrows(self, els, raised):
        """``[(source, offset across the row)]`` of the arrows on one side of a
        body: centred on the row, or over the rod to a two-port (``raised``)."""
        pitch = []
        for el in els:
            ew = self.ext(self.label(el))[1]
            pitch.append(max(1.2, ew + 1.05) if el.domain.name == "rotational"
                         else max(2 * HALF, ew + 0.45))
        cur = 0.4 if raised else -sum(pitch) / 2
        out = []
        for el, p in zip(els, pitch):
            out.append((el, cur if raised else cur + p / 2))
            cur += p
        return out

    def side_reach(self, b):
        """How far from the row's line a body's side arrows are (its half height
        holds them)."""
        return max([abs(off) + 0.15 for side in b.sides.values() for _, off in side] + [0.0])

    # -- sizes ------------------------------------------------------------
    def lane_size(self, item):
        """``(thickness along w, length along u)`` of one lane."""
        if isinstance(item, tuple):
            el = item[1]
            eu, ew = self.ext(self.label(el))
            if el.domain.name == "rotational":      # the curved arrow, its name under it
                return max(1.2, ew + 1.1), self.arrow_len(el) + 0.6
            return max(2 * HALF, ew + 0.45), self.arrow_len(el) + 0.6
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
                       and b.base is None and not b.floor and not b.ceiling and not b.rough
                       and max(b.lanes) <= 1 and not b.arrows)
            if elec or b.point:
                b.h = 0.0
            else:
                eu, ew = self.ext(self.body_label(b) or "M")
                b.h = max(0.7, side / 2 + 0.1, ew / 2 + 0.2, self.side_reach(b))
            b.slots, floor_w = self.floor_slots(b, elec, k == 0 and entry is not None)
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
                width = max(0.6 if b.rough else 0.16, floor_w)     # a slider on its floor
            b.span_ends = (sum(1 for _, j, _ in spans if j == k),
                           sum(1 for i, _, _ in spans if i == k))
            if sum(b.span_ends) >= (1 if elec else 2):     # each span's lead on its own place
                width = max(width, 0.3 * sum(b.span_ends) + 0.1)
            if dom == "rotational" and b.base is not None and any(b.span_ends):
                # its curved arrow and name between the leads of its spans
                width = max(width, 0.3 * sum(b.span_ends) + 0.4
                            + max(0.7, self.ext(self.label(b.base))[0]))
            if dom == "translational" and len(b.masses) > 1:
                width = max(width, sum(self.ext(self.label(m))[0] + 0.4 for m in b.masses))
            zone = 0.6 + max(0.9, self.ext(self.top_text(b))[0]) \
                if (b.outputs or b.base) and dom != "rotational" else 0.0
            b.cslots, ceil_w = self.ceiling_slots(b, zone)
            b.width = max(width, ceil_w)
            if b.rough and (k == 0 and entry is not None and k == n - 1 and exit_ is not None):
                b.width = max(b.width, self.ext(self.rough_text(b))[0] + 0.2)
            if b.rough:
                b.rough_at = self.rough_span(b, k == 0 and entry is not None,
                                             k == n - 1 and exit_ is not None)
        if dom == "translational" and any(b.rough for b in bodies):
            h = max(b.h for b in bodies if b.rough)     # the bodies on the floor on one level
            for b in bodies:
                if b.rough:
                    b.h = h
        for k in range(1, n):       # room between the names under two bodies
            over = self.rough_over(bodies[k - 1])[1] + self.rough_over(bodies[k])[0]
            if over:
                length[k] = max(length[k], over + 0.3)
        if elec:            # a gap holds the name of the shunt before it
            for k in range(1, n):
                if bodies[k - 1].slots:
                    e, du = bodies[k - 1].slots[-1]
                    over = du + self.half(e) + 0.05 + self.ext(self.label(e))[0] \
                        - bodies[k - 1].width
                    first = bodies[k].slots[0] if bodies[k].slots else None
                    room = self.half(first[0]) if first and first[1] < 1e-9 else 0.0
                    length[k] = max(length[k], over + room + 0.2)
        # positions along the row
        cur = u
        if entry is None and gaps[0]:
            wall_left = cur
            cur += length[0]
        else:
            wall_left = None
            if entry is None and "left" in bodies[0].sides:
                cur += max(self.arrow_len(el) for el, _ in bodies[0].sides["left"]) + 0.4
        for k, b in enumerate(bodies):
            if k > 0:
                cur += length[k]
            b.u0, b.u1 = cur, cur + b.width
            cur = b.u1
        if elec and bodies[-1].slots:       # the name of the last shunt, beside it
            e, du = bodies[-1].slots[-1]
            cur = max(cur, bodies[-1].u0 + du + self.half(e) + 0.05 + self.ext(self.label(e))[0])
        wall_right = None
        exit_pad = 0.0
        if exit_ is None and gaps[n]:
            cur += length[n]
            wall_right = cur
        elif "right" in bodies[-1].sides:
            room = max(self.arrow_len(el) for el, _ in bodies[-1].sides["right"]) + 0.4
            cur += room
            if exit_ is not None:         # the arrows over the rod to the two-port
                exit_pad = room
        # the floor
        floor_bodies = [b for b in bodies if b.floor]
        depth = 0.0
        for b in floor_bodies:
            for e in b.floor:
                depth = max(depth, self.ext(self.label(e))[1])
        hmax = max(b.h for b in bodies)
        w_floor = w - max([hmax + 2.2 + (depth if self.direction != "right" else 0.0)]
                          + [b.h + self.rough_depth(dom, b) + 0.4 for b in bodies if b.rough]) \
            if (floor_bodies or elec) else None
        rail = None
        if elec:
            w_floor = min(w_floor, w - 3.0)
            rail, self.rail = (self.rail, None) if entry is not None else (None, None)
            if rail is not None:        # the ground wire of the two-port before it
                w_floor = min(w_floor, rail)
        ceil = [b for b in bodies if b.ceiling]
        w_ceil = w + hmax + TOP + 1.8 if ceil else None
        info = {"u_end": cur, "w": w, "bodies": bodies, "w_floor": w_floor, "dom": dom,
                "exit_pad": exit_pad}
        self.draw_bodies(dom, bodies, w)
        self.draw_rough(dom, bodies, w, wall_left, wall_right, entry, exit_)
        self.draw_gaps(dom, bodies, gaps, sizes, thick, w, wall_left, wall_right)
        self.draw_floor(dom, bodies, w, w_floor, entry, exit_, rail)
        self.draw_ceiling(dom, bodies, w, w_ceil)
        self.draw_spans(dom, bodies, spans, w, ceil,
                        [w + t for t in thick] if elec else None)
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
            elif text and any(b.span_ends):     # clear of the leads of its spans
                ew = self.ext(text)[1]
                self.text(b.u1 + 0.1, w + b.h + 0.1 + ew / 2, text, side="u")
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
                 "thermal_resistor": sym.Spring, "fluid_capacitor": sym.Pipe,
                 "dry_friction": fr.FrictionPad, "rotational_dry_friction": fr.Clutch,
                 "port_half": functools.partial(sym.Lump, fill="#f4f4f4")}
        if kind in table:
            return table[kind]
        if el.role.is_source:
            return sym.Actuator
        fill = {"inertia": "#dde4f0", "thermal_capacitor": "#fbe3cf"}.get(kind, "#eeeeee")
        return functools.partial(sym.Lump, fill=fill)   # a mass between two bodies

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
                if isinstance(item, tuple) and dom == "rotational":
                    half = th - 0.5         # the arrow at the lane's top, its name under it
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
                low = w - half
                end = bodies[0] if k == 0 else bodies[-1]
                if dom == "translational" and end.rough:       # down to the floor it is on
                    low = min(low, w - end.h - fr.LINING)
                self.ground_line((wall_u, low), (wall_u, w + half), (side, 0))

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
