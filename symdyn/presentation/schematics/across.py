"""The parts of a subsystem's row drawn across it: floors, ceilings, spans, arrows.

A mixin of :class:`symdyn.presentation.schematics.drawing._Layout`: the elements to a
floor (a circuit's shunts to its ground wire, with the junction dots) or a
ceiling, the elements carried over the bodies between their two, the arrows
of force, torque and heat sources, the arrow over a body (its velocity source
or the displacement asked for).
"""

from __future__ import annotations

from ...lazyimport import lazy
from ...model.domains import Role
from .parts import HALF, TOP, is_ground_name, label_name

elm = lazy("schemdraw.elements")
sym = lazy("symdyn.presentation.schematics.symbols")
fr = lazy("symdyn.presentation.schematics.friction")

__all__ = ["AcrossLayout"]


class AcrossLayout:
    """Draws what runs across a row (a mixin of the layout)."""

    def ceiling_slots(self, b, zone):
        """``([(element, offset along the body)], width)`` of the elements to a
        ceiling over a body (right of the arrow over it, if any)."""
        slots, cur = [], zone + 0.15
        for e in b.ceiling:
            cur += self.half(e)
            slots.append((e, cur))
            cur += self.half(e) + self.ext(self.label(e))[0] + 0.25
        return slots, (cur if slots else 0.0)

    def draw_ceiling(self, dom, bodies, w, w_ceil):
        """The elements drawn to a ceiling (``[figure] above``) and the ceiling."""
        used = [b for b in bodies if b.cslots]
        if not used:
            return
        for b in used:
            for e, du in b.cslots:
                uu = b.u0 + du
                self.vertical(dom, e, b, uu, w + b.h, w_ceil)
                self.text(uu + self.half(e) + 0.05, (w + b.h + w_ceil) / 2, self.label(e),
                          side="u")
        u0 = min(b.u0 for b in used) - 0.2
        u1 = max(b.u1 for b in used) + 0.2
        self.ground_line((u0, w_ceil), (u1, w_ceil), (0, 1))

    # -- dry friction to ground ------------------------------------------------
    def rough_text(self, b):
        """The name under a body's rough floor (or its brake)."""
        return ("; " if self.values else ", ").join(self.label(e) for e in b.rough)

    def rough_span(self, b, after_port, before_port):
        """``(from, to)`` along the row, from the body's start, of the name under a
        body's rough floor or brake: centred under it, but not beyond its side
        that a two-port is on."""
        eu = self.ext(self.rough_text(b))[0]
        lo = (b.width - eu) / 2
        if after_port and not before_port:
            lo = max(lo, 0.0)
        elif before_port and not after_port:
            lo = min(lo, b.width - eu)
        return lo, lo + eu

    def rough_depth(self, dom, b):
        """How far under its body a body's rough floor (or brake) and its name reach."""
        if not b.rough:
            return 0.0
        reach = (fr.Brake.lining_depth() if dom == "rotational" else fr.LINING + 0.2)
        return reach + 0.12 + self.ext(self.rough_text(b))[1]

    def rough_over(self, b):
        """``(left, right)``: how far beyond its sides a body's rough floor, brake or
        name reach."""
        if not b.rough:
            return 0.0, 0.0
        lo, hi = b.rough_at
        return max(0.35, 0.1 - lo), max(0.35, hi - b.width + 0.1)

    def draw_rough(self, dom, bodies, w, wall_left, wall_right, entry, exit_):
        """Dry friction to ground: a mass resting on a rough floor (the friction
        lining under it, the hatched floor joined to its neighbours' and to a wall
        beside it), a disk on a brake (a shoe on its rim, on a stem to the frame);
        the friction's name under it."""
        n = len(bodies)
        side = self.pt(0, -1)
        for k, b in enumerate(bodies):
            if not b.rough:
                continue
            top = w - b.h
            uc = (b.u0 + b.u1) / 2
            if dom == "rotational":
                e = fr.Brake(self.pt(b.u0, top), self.pt(b.u1, top), side, color=self.color)
                self.grounds.append(e.frame)
                foot, low = e.foot, top - e.depth
            else:
                floor = top - fr.LINING
                left = 0.0 if k == 0 and entry is not None else 0.2
                right = 0.0 if k == n - 1 and exit_ is not None else 0.2
                a, z = self.pt(b.u0 - left, floor), self.pt(b.u1 + right, floor)
                e = fr.RoughSurface(self.pt(b.u0, top), self.pt(b.u1, top), a, z, side,
                                     color=self.color)
                self.grounds.append((a, z))
                foot, low = self.pt(uc, floor), floor - 0.2
            self.add("element", b.rough[0].name, e)
            for el in b.rough:
                self.ends[el.name] = [(b.node, self.pt(uc, top)), ("g", foot)]
            text = self.rough_text(b)
            lo, hi = b.rough_at
            self.text(b.u0 + (lo + hi) / 2, low - 0.12 - self.ext(text)[1] / 2, text, side="c")
        if dom != "translational":
            return
        for k in range(n + 1):          # one floor under neighbours, and to a wall
            lb = bodies[k - 1] if k > 0 else None
            rb = bodies[k] if k < n else None
            if lb is not None and rb is not None and lb.rough and rb.rough:
                ua, ub = lb.u1 + 0.2, rb.u0 - 0.2
            elif k == 0 and wall_left is not None and rb.rough:
                ua, ub = wall_left, rb.u0 - 0.2
            elif k == n and wall_right is not None and lb.rough:
                ua, ub = lb.u1 + 0.2, wall_right
            else:
                continue
            floor = w - (lb or rb).h - fr.LINING
            if ub > ua + 1e-9:
                self.ground_line((ua, floor), (ub, floor), (0, -1))

    def draw_floor(self, dom, bodies, w, w_floor, entry, exit_, rail=None):
        elec = dom == "electrical"
        if w_floor is None:
            return
        used = [b for b in bodies if b.floor]
        if not used and not elec:
            return
        for b in bodies:
            top = w if elec else w - b.h
            for e, du in b.slots:
                uu = b.u0 + du
                self.vertical(dom, e, b, uu, top, w_floor)
                self.text(uu + self.half(e) + 0.05, (top + w_floor) / 2, self.label(e), side="u")
            if elec:
                self.dots(b, w)
        if elec:
            u0 = bodies[0].u0
            u1 = bodies[-1].u1
            if rail is not None and rail > w_floor + 1e-9:     # down from the two-port's
                self.wire((u0, rail), (u0, w_floor))            # ground wire
            self.wire((u0, w_floor), (u1, w_floor))
            last = exit_ is not None
            for b in bodies:
                for _, du in b.slots:
                    if u0 + 1e-6 < b.u0 + du < u1 - 1e-6 or (last and b.u0 + du > u0 + 1e-6):
                        self.add("wire", None, elm.Dot(radius=0.08).at(
                            self.pt(b.u0 + du, w_floor)).color(self.color))
            self.grounds.append((self.pt(u0, w_floor), self.pt(u1, w_floor)))
            g = elm.Ground().at(self.pt(u0, w_floor)).color(self.color)
            if self.direction != "right":
                g = g.theta(0)
            self.add("ground", None, g)
        else:
            u0 = min(b.u0 for b in used) - 0.2
            u1 = max(b.u1 for b in used) + 0.2
            self.ground_line((u0, w_floor), (u1, w_floor), (0, -1))

    def dots(self, b, w):
        """The dots of a circuit node: where three wires or more meet."""
        eps = 1e-6
        shunts = [b.u0 + du for _, du in b.slots]
        points = list(shunts)
        for uu, k in ((b.u0, 0), (b.u1, 1)):
            if b.lanes[k] and not any(abs(uu - q) < eps for q in points):
                points.append(uu)
        for uu in points:
            at0, at1 = abs(uu - b.u0) < eps, abs(uu - b.u1) < eps
            deg = (1 if not at0 or b.lanes[0] else 0) + (1 if not at1 or b.lanes[1] else 0)
            deg += any(abs(uu - q) < eps for q in shunts)
            deg += (at0 and b.lanes[0] >= 2) or (at1 and b.lanes[1] >= 2)
            if deg >= 3:
                self.add("wire", None, elm.Dot(radius=0.08).at(self.pt(uu, w)).color(self.color))

    def half(self, el):
        """Half the width of a symbol drawn across the row."""
        if el.kind in ("voltage_source", "current_source"):
            return 0.55
        if el.kind in ("flow_source", "pressure_source", "inductor"):
            return 0.45
        return HALF

    def floor_slots(self, b, elec, after_port=False):
        """``([(element, offset along the body)], width)`` of a body's shunts or
        elements to the floor (a circuit's sources first; a circuit's first shunt
        on its corner, but clear of a two-port before it)."""
        items = list(b.floor)
        if elec:
            items.sort(key=lambda e: 0 if e.role.is_source else 1)
        corner = elec and not after_port
        slots, cur = [], 0.0 if corner else 0.15
        for k, e in enumerate(items):
            h = self.half(e)
            if not (corner and k == 0):
                cur += h
            slots.append((e, cur))
            cur += h + self.ext(self.label(e))[0] + 0.25
        if elec:
            return slots, (slots[-1][1] if slots else 0.0)
        return slots, cur

    def vertical(self, dom, el, b, uu, top, w_floor):
        """An element from its body down to the floor (or the circuit's ground wire)."""
        node = b.node
        a, z = (uu, top), (uu, w_floor)
        if dom == "electrical":
            if el.nodes[0] == node:
                return self.electrical(el, a, z, node, "g")
            return self.electrical(el, z, a, "g", node)
        cls = self.symbol(el)
        kw = {"pressure": el.role == Role.ACROSS_SOURCE} if cls is sym.Pump else {}
        if el.role.is_source and is_ground_name(el.nodes[0]):
            return self.two_term(cls, el, z, a, "g", node, **kw)
        return self.two_term(cls, el, a, z, node, "g", **kw)

    def draw_spans(self, dom, bodies, spans, w, ceil, lane_tops=None):
        """The elements between bodies that are not neighbours, each on a level
        of its own over the bodies (and a circuit's raised lanes) between."""
        if not spans:
            return
        level = w + max(b.h for b in bodies) + TOP + 0.3
        used_right = {}
        for i, j, el in sorted(spans, key=lambda s: s[1] - s[0]):
            bi, bj = bodies[i], bodies[j]
            top = max(b.h + max(TOP, self.top_room(b)) for b in bodies[i:j + 1])
            level = max(level, w + top + 0.3)
            if lane_tops:
                level = max([level] + [t + self.lane_half(el) + 0.2 for t in lane_tops[i + 1:j + 1]])
            ka = used_right.get(i, 0)
            kb = used_right.get(("l", j), 0)
            used_right[i] = ka + 1
            used_right[("l", j)] = kb + 1
            ua = bi.u1 - 0.15 - 0.3 * ka
            ub = bj.u0 + 0.15 + 0.3 * kb
            bj.spans_in = kb + 1
            wi = w + (0 if dom == "electrical" else bi.h)
            wj = w + (0 if dom == "electrical" else bj.h)
            na, nb = bi.node, bj.node
            self.wire((ua, wi), (ua, level))
            self.wire((ub, level), (ub, wj))
            if dom == "electrical":
                self.electrical(el, (ua, level), (ub, level), na, nb)
            else:
                self.two_term(self.symbol(el), el, (ua, level), (ub, level), na, nb)
            self.ends[el.name] = [(na, self.pt(ua, wi)), (nb, self.pt(ub, wj))]
            half = self.lane_half(el)
            self.text((ua + ub) / 2, level + half, self.label(el))
            _, ew = self.ext(self.label(el))
            level += 2 * half + ew + 0.2

    def top_room(self, b):
        """How high over a body what is drawn on it reaches (a disk's name, the
        curved arrows of its base and its torques)."""
        if self.domain_of.get(b.node) != "rotational":
            return TOP
        room = 0.1
        name = self.body_label(b)
        if name:
            room += self.ext(name)[1] + 0.1
        if b.base is not None:
            room += 0.65 + self.ext(self.label(b.base))[1]
        for el in b.tops:
            room += max(0.7, self.ext(self.label(el))[1] + 0.2)
        return room

    def draw_arrows(self, dom, bodies, arrow_lanes, w, entry, exit_):
        gap_arrows = self.gap_arrows
        for k, b in enumerate(bodies):
            placed = []
            for side, items in b.sides.items():
                for el, off in items:
                    placed.append((el, side, w + off))
            for el, side in zip(b.arrows, arrow_lanes.get(k, ())):
                if side == "gap":
                    gk, wl = gap_arrows[el.name]
                    placed.append((el, "right" if gk == k + 1 else "left", wl))
            for el, side, wl in placed:
                self.side_arrow(dom, b, el, side, wl)
            if b.tops:
                self.top_torques(dom, b, w)
            if b.base is not None or b.outputs:
                self.top_arrow(dom, b, w)

    def side_arrow(self, dom, b, el, side, wl):
        """The arrow of a source on one side of its body, on lane ``wl``."""
        into = is_ground_name(el.nodes[0])     # delivered into the body (+ direction)
        text = self.label(el)
        ln = self.arrow_len(el)
        lift = 0.2
        if dom == "rotational":         # under the curved arrow, clear of the disk's name
            lift = -0.55 - self.ext(text)[1]
        if side == "left":
            tail, head = (b.u0 - ln, wl), (b.u0, wl)
            pa = (b.u0, wl)
        else:
            tail, head = (b.u1, wl), (b.u1 + ln, wl)
            pa = (b.u1, wl)
            if dom == "thermal":        # a heat flow points into its body
                tail, head = head, tail
        if not into:
            tail, head = head, tail
        self.text((tail[0] + head[0]) / 2, wl + lift, text)
        if dom == "rotational":        # a shaft stub, the torque around it
            self.add("element", el.name, sym.Rod(self.pt(*tail), self.pt(*head),
                                                 color=self.color))
            e = sym.TorqueArrow(self.pt((tail[0] + head[0]) / 2, wl),
                                clockwise=not into, color=self.color)
            self.add("element", el.name, e)
        else:
            e = sym.Arrow(self.pt(*tail), self.pt(*head), color=self.color)
            self.add("element", el.name, e)
        self.ends[el.name] = [(b.node, self.pt(*pa))]

    def top_torques(self, dom, b, w):
        """The curved arrows of torques drawn over their disk (a disk between two
        two-ports), one over the other, each named beside it."""
        uc = (b.u0 + b.u1) / 2
        cur = w + b.h + 0.1
        name = self.body_label(b)
        if name:                                # over the disk's name
            cur += self.ext(name)[1] + 0.1
        if b.base is not None:                  # and the arrow of its base
            cur += 0.65 + self.ext(self.label(b.base))[1]
        for el in b.tops:
            into = is_ground_name(el.nodes[0])
            e = sym.TorqueArrow(self.pt(uc, cur + 0.35), height=0.5, width=0.6,
                                clockwise=not into, color=self.color)
            self.add("element", el.name, e)
            self.text(uc + 0.4, cur + 0.35, self.label(el), side="u")
            self.ends[el.name] = [(b.node, self.pt(uc, w + b.h))]
            cur += max(0.7, self.ext(self.label(el))[1] + 0.2)

    def top_text(self, b):
        if b.base is not None:
            return self.label(b.base)
        return ", ".join(label_name(o) for o in b.outputs)

    def top_arrow(self, dom, b, w):
        """The arrow over a body: its velocity source, or the displacement asked for."""
        top = w + b.h
        uc = b.u0 + 0.3 + 0.3 * b.spans_in
        if b.base is not None:
            into = is_ground_name(b.base.nodes[0])
            text = self.label(b.base)
            self.ends[b.base.name] = [(b.node, self.pt((b.u0 + b.u1) / 2, w - b.h))]
            if dom == "rotational":
                name = self.body_label(b)
                if name:                     # over the disk's name
                    top += self.ext(name)[1] + 0.1
                n_in, n_out = b.span_ends    # between the leads of its spans
                uc = (b.u0 + 0.3 * n_in + b.u1 - 0.3 * n_out) / 2
                e = sym.TorqueArrow(self.pt(uc, top + 0.35), height=0.5,
                                    width=0.6, clockwise=not into, color=self.color)
                self.add("element", b.base.name, e)
                self.text(uc, top + 0.65, text)
                return
            if dom == "thermal":             # a reservoir at the source's temperature
                self.text((b.u0 + b.u1) / 2, top + 0.15, text)
                return
        else:
            into = True
            text = ", ".join(label_name(o) for o in b.outputs)
        tail, head = (uc, top + 0.35), (uc + 0.9, top + 0.35)
        if not into:
            tail, head = (uc + 0.9, top + 0.35), (uc, top + 0.35)
        e = sym.Arrow(self.pt(*tail), self.pt(*head), color=self.color,
                      tick=(self.pt(uc, top), self.pt(uc, top + 0.5)))
        self.add("element" if b.base is not None else "arrow", b.base.name if b.base else None, e)
        self.text(uc + 0.45, top + 0.55, text)
