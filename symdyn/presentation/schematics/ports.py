"""The two-ports of the system drawing: each drawn as what it is between two parts.

A mixin of :class:`symdyn.presentation.schematics.drawing._Layout`: a DC motor, an
electrical transformer, gears, a belt, a lever, a rack and pinion, a piston;
any other transformer or gyrator as a box.
"""

from __future__ import annotations

import sympy

from ...lazyimport import lazy
from ...errors import DrawError
from .parts import label_name, number_text

elm = lazy("schemdraw.elements")
sym = lazy("symdyn.presentation.schematics.symbols")

__all__ = ["PortLayout"]


class PortLayout:
    """Draws the two-ports between subsystems (a mixin of the layout)."""

    # -- two-ports ----------------------------------------------------------
    def junction(self, port, prev, u, w):
        """Draw a two-port after the previous subsystem; the start of the next one."""
        tp, a, b = port
        kind = tp.kind
        self.color = "#444444"
        last = prev["bodies"][-1]
        elec_in = prev["dom"] == "electrical"
        dom2 = tp.domains[1].name
        text = self.label(tp, self._ratio_text(tp))
        if elec_in:
            w_rail = prev["w_floor"]
            x = u + 1.0
            mid = (w + w_rail) / 2
            self.wire((last.u1, w), (x, w))
            self.wire((prev["bodies"][0].u0, w_rail), (x, w_rail))
            self.grounds.append((self.pt(prev["bodies"][0].u0, w_rail), self.pt(x, w_rail)))
            self.end(tp, "g", x, w_rail)
            if kind == "dc_motor":
                e = elm.Motor().endpoints(self.pt(x, w), self.pt(x, w_rail)).color(self.color)
                self.add("element", tp.name, e)
                out_u = x + 0.5
            elif kind == "electrical_transformer":
                e1 = elm.Inductor2(loops=3).endpoints(self.pt(x, w), self.pt(x, w_rail))
                self.add("element", tp.name, e1.color(self.color))
                c = sym.Shape(color=self.color)
                c.line(self.pt(x + 0.45, w - 0.6), self.pt(x + 0.45, w_rail + 0.6))
                c.line(self.pt(x + 0.55, w - 0.6), self.pt(x + 0.55, w_rail + 0.6))
                self.add("element", tp.name, c)
                e2 = elm.Inductor2(loops=3).endpoints(self.pt(x + 1.0, w), self.pt(x + 1.0, w_rail))
                self.add("element", tp.name, e2.color(self.color))
                self.end(tp, a, last.u1, w)
                self.text(x + 0.5, w + 0.15, text)
                self.wire((x + 1.0, w), (x + 1.6, w))
                self.wire((x + 1.0, w_rail), (x + 1.6, w_rail))
                self.end(tp, b, x + 1.6, w)
                return x + 1.6, w
            else:
                e = sym.PortBox(*self.rect(x - 0.35, w_rail + 0.4, x + 0.35, w - 0.4),
                                color=self.color)
                self.add("element", tp.name, e)
                self.wire((x, w), (x, w - 0.4))
                self.wire((x, w_rail), (x, w_rail + 0.4))
                out_u = x + 0.35
            self.end(tp, a, last.u1, w)
            self.text(out_u + 0.15, mid - 0.45, text, side="u")
            shaft = max(1.4, self.ext(text)[0] + 0.6)
            self.wire((out_u, mid), (out_u + shaft, mid))
            self.end(tp, b, out_u + shaft, mid)
            return out_u + shaft, mid
        x0 = last.u1
        self.end(tp, a, x0, w)
        if kind in ("gear_pair", "belt"):
            r1, r2 = self._radii(tp)
            cx = x0 + 1.0 + max(r1, r2)
            gapw = 0.2 if kind == "gear_pair" else 0.9
            w2 = w - r1 - r2 - gapw
            self.add("wire", tp.name, sym.Rod(self.pt(x0, w), self.pt(cx, w), color=self.color))
            teeth = kind == "gear_pair"
            self.add("element", tp.name, sym.Gear(self.pt(cx, w), r1, teeth=teeth,
                                                  color=self.color))
            self.add("element", tp.name, sym.Gear(self.pt(cx, w2), r2, teeth=teeth,
                                                  color=self.color))
            if kind == "belt":
                crossed = dict(tp.parameters).get("crossed", False)
                self.add("element", tp.name, sym.Belt(self.pt(cx, w), r1, self.pt(cx, w2), r2,
                                                      crossed=bool(crossed), color=self.color)
                         if self.direction == "right" else sym.Shape())
            self.text(cx + (r1 if teeth else max(r1, r2)) + 0.25, w + 0.1, text, side="u")
            xe = cx + max(r1, r2) + 1.2
            self.add("wire", tp.name, sym.Rod(self.pt(cx, w2), self.pt(xe, w2), color=self.color))
            self.end(tp, b, xe, w2)
            return xe, w2
        if kind == "lever":
            prm = dict(tp.parameters)
            l1, l2 = self._pair(prm.get("l1"), prm.get("l2"))
            s = 1.6 / max(l1, l2)
            a_len, b_len = max(0.5, l1 * s), max(0.5, l2 * s)
            xb = x0 + 1.2
            pivot = w - a_len
            w2 = pivot - b_len if prm.get("pivot", "between") == "between" else pivot + b_len
            if abs(w2 - w) < 0.8:
                raise DrawError("cannot draw a lever whose two ends are this close; give "
                                "arms of different lengths", element=tp.name)
            self.add("wire", tp.name, sym.Rod(self.pt(x0, w), self.pt(xb, w), color=self.color))
            top, bot = max(w, w2, pivot), min(w, w2, pivot)
            if self.direction != "right":
                raise DrawError("a lever is drawn only with direction = \"right\"",
                                element=tp.name, key="figure.direction")
            self.add("element", tp.name, sym.Lever((xb, top), (xb, bot), (xb, pivot),
                                                   color=self.color))
            self.grounds.append((self.pt(xb + 0.22, pivot - 0.4), self.pt(xb + 0.22, pivot + 0.4)))
            self.text(xb - 0.1, (w + pivot) / 2, self._arm(prm, "l1"), side="-u")
            if prm.get("pivot", "between") == "between":
                self.text(xb - 0.1, (w2 + pivot) / 2, self._arm(prm, "l2"), side="-u")
            else:              # both arms above the pivot: l2 labels the part beyond l1
                self.text(xb - 0.1, (w2 + w) / 2, self._arm(prm, "l2"), side="-u")
            self.text(xb + 0.65, pivot, self.label(tp), side="u")
            eu, _ = self.ext(self.label(tp))
            xe = xb + 1.0 + eu
            self.add("wire", tp.name, sym.Rod(self.pt(xb, w2), self.pt(xe, w2), color=self.color))
            self.end(tp, b, xe, w2)
            return xe, w2
        if kind == "rack_pinion":
            r = 0.6
            cx = x0 + 1.0 + r
            self.add("wire", tp.name, sym.Rod(self.pt(x0, w), self.pt(cx, w), color=self.color))
            self.add("element", tp.name, sym.Gear(self.pt(cx, w), r, color=self.color))
            w2 = w - r - 0.2
            xe = cx + r + 1.4
            if self.direction != "right":
                raise DrawError("a rack and pinion is drawn only with direction = \"right\"",
                                element=tp.name, key="figure.direction")
            self.add("element", tp.name, sym.Rack(cx - r - 0.3, xe, w - r - 0.1,
                                                  color=self.color))
            self.text(cx, w + r + 0.2, text)
            self.end(tp, b, xe, w2)
            return xe, w2
        if kind == "piston" and self.direction == "right":
            xc0, xc1 = x0 + 0.8, x0 + 2.6
            self.wire((x0, w), (xc0, w))
            xp = xc0 + 0.9
            self.add("element", tp.name, sym.Cylinder(xc0, xc1, w, xp, color=self.color))
            xe = xc1 + 1.0
            self.add("wire", tp.name, sym.Rod((xp + 0.15, w), (xe, w), color="black"))
            self.text((xc0 + xc1) / 2, w + 0.55, text)
            self.end(tp, b, xe, w)
            return xe, w
        # any other two-port: a box
        xb0, xb1 = x0 + 0.8, x0 + 2.0
        self.add("wire", tp.name, sym.Rod(self.pt(x0, w), self.pt(xb0, w), color=self.color))
        self.add("element", tp.name, sym.PortBox(*self.rect(xb0, w - 0.4, xb1, w + 0.4),
                                                 color=self.color))
        self.text((xb0 + xb1) / 2, w + 0.5, text)
        xe = xb1 + 1.0
        self.add("wire", tp.name, sym.Rod(self.pt(xb1, w), self.pt(xe, w), color=self.color))
        self.end(tp, b, xe, w)
        if dom2 == "electrical":
            raise DrawError(f"cannot draw the {kind} {tp.name!r} into a circuit",
                            element=tp.name)
        return xe, w

    def _num(self, v):
        if not isinstance(v, sympy.Basic):        # absent, or a flag (pivot, reverse)
            return None
        v = v.xreplace(self.subs)
        return float(v) if not v.free_symbols and v.is_real else None

    def _pair(self, a, b):
        x, y = self._num(a), self._num(b)
        if x and y and x > 0 and y > 0:
            return x, y
        return 1.0, 1.0

    def _radii(self, tp):
        prm = dict(tp.parameters)
        if "n1" in prm:
            x, y = self._pair(prm["n1"], prm["n2"])
        elif "r1" in prm:
            x, y = self._pair(prm["r1"], prm["r2"])
        else:
            x, y = 1.0, 1.0
        big = 0.9
        k = big / max(x, y)
        return max(0.35, x * k), max(0.35, y * k)

    def _ratio_text(self, tp):
        prm = dict(tp.parameters)
        for a, b in (("n1", "n2"), ("r1", "r2")):
            if a in prm and b in prm:
                if self.values and self._num(prm[a]) and self._num(prm[b]):
                    return f" ({number_text(prm[a].xreplace(self.subs))} : " \
                           f"{number_text(prm[b].xreplace(self.subs))})"
                return f" ({self._param(prm[a])} : {self._param(prm[b])})"
        if tp.kind in ("transformer", "gyrator"):
            return " (TF)" if tp.kind == "transformer" else " (GY)"
        for k in ("constant", "area", "radius", "ratio"):
            if k in prm:
                x = self._num(prm[k])
                if self.values and x is not None:
                    return f" ({label_name(str(prm[k]))} = {number_text(prm[k].xreplace(self.subs))})" \
                        if prm[k].free_symbols else f" ({number_text(prm[k])})"
                return f" ({label_name(str(prm[k]))})"
        return ""

    def _param(self, v):
        """A two-port's parameter as written: its name, or its number."""
        if isinstance(v, sympy.Basic) and not v.free_symbols:
            return number_text(v)
        return label_name(str(v))

    def _arm(self, prm, key):
        """The label of a lever's arm: its parameter (with its value)."""
        v = prm.get(key)
        text = label_name(str(v)) if v is not None and getattr(v, "free_symbols", None) else \
            label_name(key)
        x = self._num(v)
        if self.values and x is not None:
            text += f" = {number_text(v.xreplace(self.subs))}"
        return text


