"""The mechanical, fluid and thermal symbols of the system drawing, as schemdraw elements.

schemdraw draws the circuits with its own elements; these add what it lacks
(springs, dashpots, masses, hatched grounds, disks, gears, levers, pistons,
tanks, valves, pumps; dry friction's are in :mod:`.friction`). Each symbol
is an :class:`schemdraw.elements.Element` whose segments are built in drawing
coordinates from the points it joins, so its bounding box
(``get_bbox(transform=True)``) is where it is drawn: the layout
(:mod:`symdyn.presentation.schematics.drawing`) and its overlap test read them.

A two-terminal symbol joins ``start`` to ``end``: its body is centred between
them and straight leads reach both points::

    start o----/\\/\\/\\----o end        Spring
    start o----[=|----o end          Dashpot (cylinder on start, rod on end)
"""

from __future__ import annotations

import math

from schemdraw.elements import Element
from schemdraw.segments import Segment, SegmentArc, SegmentCircle, SegmentPoly, SegmentText

__all__ = ["Shape", "Spring", "Dashpot", "Shaft", "Valve", "Pipe", "Pump", "Actuator", "Block",
           "Ground", "Arrow", "TorqueArrow", "Disk", "Gear", "Tank", "Text", "Rod", "Lever",
           "Cylinder", "Rack", "Belt", "PortBox", "Lump", "HATCH"]

#: The spacing of hatch strokes on a ground (drawing units).
HATCH = 0.22


class Shape(Element):
    """A symbol drawn in drawing coordinates (no transform of its own)."""

    def __init__(self, color="black", lw=1.6, **kwargs):
        super().__init__(**kwargs)
        self.color_ = color
        self.lw_ = lw
        self.at((0, 0)).theta(0)

    def line(self, *points, lw=None, ls=None, arrow=None, color=None):
        self.segments.append(Segment([tuple(map(float, p)) for p in points],
                                     color=color or self.color_, lw=lw or self.lw_, ls=ls,
                                     arrow=arrow, arrowwidth=0.16, arrowlength=0.24))

    def poly(self, points, fill=None, closed=True, lw=None):
        self.segments.append(SegmentPoly([tuple(map(float, p)) for p in points], closed=closed,
                                         color=self.color_, fill=fill or "none",
                                         lw=lw or self.lw_))

    def circle(self, center, radius, fill=None):
        self.segments.append(SegmentCircle(tuple(map(float, center)), float(radius),
                                           color=self.color_, fill=fill or "none", lw=self.lw_))

    def hatch(self, a, b, side, depth=0.2):
        """The strokes of a hatched ground along the segment a-b, on ``side`` (a unit normal)."""
        ax, ay = a
        bx, by = b
        length = math.hypot(bx - ax, by - ay)
        n = max(2, int(length / HATCH))
        ex, ey = (bx - ax) / length, (by - ay) / length
        sx, sy = side
        for k in range(n + 1):
            px, py = ax + ex * length * k / n, ay + ey * length * k / n
            self.line((px, py), (px + sx * depth - ex * depth, py + sy * depth - ey * depth),
                      lw=1.0)



def _frame(start, end):
    """The unit vector from ``start`` to ``end``, its normal and the distance."""
    dx, dy = end[0] - start[0], end[1] - start[1]
    length = math.hypot(dx, dy)
    if length < 1e-9:
        raise ValueError("a symbol between one point and itself")
    e = (dx / length, dy / length)
    return e, (-e[1], e[0]), length


class _TwoTerm(Shape):
    """A symbol of body length ``body`` centred between ``start`` and ``end``."""

    body = 1.0

    def __init__(self, start, end, **kwargs):
        super().__init__(**kwargs)
        self.start_, self.end_ = tuple(start), tuple(end)
        self.e, self.n, self.length = _frame(start, end)
        self.s0 = (self.length - self.body) / 2        # where the body starts
        self.draw()

    def p(self, s, t=0.0):
        """The point at ``s`` along the element (from its start) and ``t`` across it."""
        return (self.start_[0] + self.e[0] * s + self.n[0] * t,
                self.start_[1] + self.e[1] * s + self.n[1] * t)

    def leads(self):
        self.line(self.p(0), self.p(self.s0))
        self.line(self.p(self.s0 + self.body), self.p(self.length))
        for seg in self.segments[-2:]:
            seg.lead = True

    def draw(self):
        raise NotImplementedError


class Spring(_TwoTerm):
    """A zigzag spring (translational; also the torsional spring's coil)."""

    body = 1.2

    def draw(self):
        self.leads()
        pts, n, a = [self.p(self.s0)], 6, 0.22
        for k in range(n):
            pts.append(self.p(self.s0 + self.body * (k + 0.5) / n, a if k % 2 == 0 else -a))
        pts.append(self.p(self.s0 + self.body))
        self.line(*pts)


class Dashpot(_TwoTerm):
    """A dashpot: a cylinder on the start side, the piston and rod on the end side."""

    body = 1.0

    def draw(self):
        self.leads()
        s0, h = self.s0, 0.24
        self.line(self.p(s0 + 0.7, h), self.p(s0, h), self.p(s0, -h), self.p(s0 + 0.7, -h))
        self.line(self.p(s0 + 0.4, 0.75 * h), self.p(s0 + 0.4, -0.75 * h), lw=2.4)
        self.line(self.p(s0 + 0.4), self.p(s0 + self.body))


class Shaft(_TwoTerm):
    """A shaft section (a torsional spring): a slim bar with a twist mark."""

    body = 1.2

    def draw(self):
        self.leads()
        s0, h = self.s0, 0.09
        self.poly([self.p(s0, h), self.p(s0 + self.body, h), self.p(s0 + self.body, -h),
                   self.p(s0, -h)])
        for f in (0.35, 0.65):
            self.line(self.p(s0 + self.body * f - 0.08, -h), self.p(s0 + self.body * f + 0.08, h),
                      lw=1.0)


class Valve(_TwoTerm):
    """A fluid resistance: a pipe with a valve (two triangles tip to tip)."""

    body = 0.8

    def draw(self):
        self.leads()
        s0, b, h = self.s0, self.body, 0.22
        self.poly([self.p(s0, h), self.p(s0 + b, -h), self.p(s0 + b, h), self.p(s0, -h)])


class Pipe(_TwoTerm):
    """A long pipe (a fluid inertance): a double-walled tube."""

    body = 1.4

    def draw(self):
        self.leads()
        s0, b, h = self.s0, self.body, 0.13
        self.poly([self.p(s0, h), self.p(s0 + b, h), self.p(s0 + b, -h), self.p(s0, -h)],
                  fill="#d8ecf8")


class Pump(_TwoTerm):
    """A pump (a flow or pressure source): a circle with a triangle toward ``end``."""

    body = 0.7

    def __init__(self, start, end, pressure=False, **kwargs):
        self.pressure = pressure
        super().__init__(start, end, **kwargs)

    def draw(self):
        self.leads()
        r = self.body / 2
        self.circle(self.p(self.s0 + r), r)
        if self.pressure:
            self.line(self.p(self.s0 + r - 0.17), self.p(self.s0 + r + 0.17), lw=1.2)
            self.line(self.p(self.s0 + r + 0.05, -0.12), self.p(self.s0 + r + 0.05, 0.12), lw=1.2)
        else:
            self.poly([self.p(self.s0 + r + 0.22), self.p(self.s0 + r - 0.14, 0.17),
                       self.p(self.s0 + r - 0.14, -0.17)], fill=self.color_)


class Actuator(_TwoTerm):
    """A source between two bodies (a force or velocity actuator): a box with an arrow."""

    body = 0.9

    def draw(self):
        self.leads()
        s0, b, h = self.s0, self.body, 0.25
        self.poly([self.p(s0, h), self.p(s0 + b, h), self.p(s0 + b, -h), self.p(s0, -h)])
        self.line(self.p(s0 + 0.15), self.p(s0 + b - 0.12), arrow="->", lw=1.2)


class Lump(_TwoTerm):
    """A storage element between two bodies (a mass, an inertia or a thermal
    capacitance whose second node is not the ground): a filled block on the line."""

    body = 0.8

    def __init__(self, start, end, fill="#eeeeee", **kwargs):
        self.fill = fill
        super().__init__(start, end, **kwargs)

    def draw(self):
        self.leads()
        s0, b, h = self.s0, self.body, 0.28
        self.poly([self.p(s0, h), self.p(s0 + b, h), self.p(s0 + b, -h), self.p(s0, -h)],
                  fill=self.fill)


class Rod(_TwoTerm):
    """A rigid link (a plain line: all lead)."""

    body = 0.0

    def draw(self):
        self.line(self.p(0), self.p(self.length), lw=2.2)
        self.segments[-1].lead = True


class Block(Shape):
    """A rectangle from corner ``(x0, y0)`` to ``(x1, y1)``: a mass, a base, a body."""

    def __init__(self, x0, y0, x1, y1, fill=None, hatched=False, **kwargs):
        super().__init__(**kwargs)
        self.rect = (min(x0, x1), min(y0, y1), max(x0, x1), max(y0, y1))
        x0, y0, x1, y1 = self.rect
        self.poly([(x0, y0), (x1, y0), (x1, y1), (x0, y1)], fill=fill)
        if hatched:
            step, k = HATCH, 1
            while k * step < (x1 - x0) + (y1 - y0):
                d = k * step
                a = (x0 + d, y0) if d <= x1 - x0 else (x1, y0 + d - (x1 - x0))
                b = (x0, y0 + d) if d <= y1 - y0 else (x0 + d - (y1 - y0), y1)
                self.line(a, b, lw=0.8)
                k += 1


class Ground(Shape):
    """A hatched ground (wall, floor or frame) along ``a``-``b``; the strokes on ``side``."""

    def __init__(self, a, b, side, **kwargs):
        super().__init__(**kwargs)
        self.line(a, b, lw=2.2)
        self.hatch(a, b, side)


class Arrow(Shape):
    """A straight arrow from ``tail`` to ``head`` (a force, a velocity, a heat flow)."""

    def __init__(self, tail, head, tick=None, **kwargs):
        super().__init__(**kwargs)
        if tick is not None:                 # a displacement's reference mark
            self.line(*tick, lw=1.0)
        self.line(tail, head, arrow="->", lw=1.4)


class TorqueArrow(Shape):
    """A curved arrow around a shaft at ``center`` (a torque or an angular velocity)."""

    def __init__(self, center, height=0.9, width=0.45, clockwise=False, **kwargs):
        super().__init__(**kwargs)
        self.segments.append(SegmentArc(tuple(center), width, height, theta1=-120, theta2=120,
                                        arrow="ccw" if not clockwise else "cw",
                                        color=self.color_, lw=1.4))


class Disk(Block):
    """An inertia: a disk on its shaft, seen edge-on (a tall slim block)."""

    def __init__(self, x0, y0, x1, y1, **kwargs):
        super().__init__(x0, y0, x1, y1, fill="#dde4f0", **kwargs)


class Gear(Shape):
    """A gear (or pulley, without teeth) of radius ``radius`` at ``center``."""

    def __init__(self, center, radius, teeth=True, **kwargs):
        super().__init__(**kwargs)
        cx, cy = center
        self.circle(center, radius, fill="#eef0f4")
        self.circle(center, 0.06, fill=self.color_)
        if teeth:
            n = max(8, int(2 * math.pi * radius / 0.22))
            for k in range(n):
                a = 2 * math.pi * k / n
                c, s = math.cos(a), math.sin(a)
                self.line((cx + c * radius, cy + s * radius),
                          (cx + c * (radius + 0.1), cy + s * (radius + 0.1)), lw=1.0)


class Belt(Shape):
    """The two straight runs of a belt between two pulleys one above the other."""

    def __init__(self, c1, r1, c2, r2, crossed=False, **kwargs):
        super().__init__(**kwargs)
        (x1, y1), (x2, y2) = c1, c2
        if crossed:
            self.line((x1 - r1, y1), (x2 + r2, y2), lw=1.2)
            self.line((x1 + r1, y1), (x2 - r2, y2), lw=1.2)
        else:
            self.line((x1 - r1, y1), (x2 - r2, y2), lw=1.2)
            self.line((x1 + r1, y1), (x2 + r2, y2), lw=1.2)


class Tank(Shape):
    """An open tank (a fluid capacitance) from ``(x0, y0)`` to ``(x1, y1)`` with its level."""

    def __init__(self, x0, y0, x1, y1, **kwargs):
        super().__init__(**kwargs)
        self.rect = (x0, y0, x1, y1)
        level = y1 - 0.25 * (y1 - y0)
        self.poly([(x0, level), (x1, level), (x1, y0), (x0, y0)], fill="#d8ecf8", lw=0.1)
        self.line((x0, y1), (x0, y0), (x1, y0), (x1, y1), lw=2.2)


class Lever(Shape):
    """A lever bar from ``a`` to ``b`` with a pivot at ``pivot`` fixed to a hatched frame."""

    def __init__(self, a, b, pivot, **kwargs):
        super().__init__(**kwargs)
        px, py = pivot
        self.line(a, b, lw=3.0)
        self.circle(pivot, 0.07, fill="white")
        self.poly([(px, py), (px + 0.22, py - 0.3), (px + 0.22, py + 0.3)], fill="none")
        self.line((px + 0.22, py - 0.4), (px + 0.22, py + 0.4), lw=2.2)
        self.hatch((px + 0.22, py - 0.4), (px + 0.22, py + 0.4), (1, 0), depth=0.15)


class Cylinder(Shape):
    """A hydraulic cylinder from ``x0`` to ``x1`` around ``y`` with its piston at ``xp``."""

    def __init__(self, x0, x1, y, xp, half=0.45, **kwargs):
        super().__init__(**kwargs)
        self.poly([(x0, y + 0.13), (x0, y + half), (x1, y + half)], closed=False, lw=2.2)
        self.poly([(x0, y - 0.13), (x0, y - half), (x1, y - half)], closed=False, lw=2.2)
        self.poly([(x0 + 0.02, y + half - 0.04), (xp, y + half - 0.04), (xp, y - half + 0.04),
                   (x0 + 0.02, y - half + 0.04)], fill="#d8ecf8", lw=0.1)
        self.poly([(xp, y + half - 0.04), (xp + 0.15, y + half - 0.04),
                   (xp + 0.15, y - half + 0.04), (xp, y - half + 0.04)], fill="#999999")


class Rack(Shape):
    """A toothed rack along ``x0``-``x1`` whose pitch line is at ``y`` (teeth upward)."""

    def __init__(self, x0, x1, y, **kwargs):
        super().__init__(**kwargs)
        self.poly([(x0, y), (x1, y), (x1, y - 0.2), (x0, y - 0.2)], fill="#eef0f4")
        x = x0 + 0.05
        while x + 0.12 < x1:
            self.line((x, y), (x + 0.06, y + 0.1), (x + 0.12, y), lw=1.0)
            x += 0.18


class PortBox(Shape):
    """A generic two-port (transformer or gyrator): a box from ``(x0, y0)`` to ``(x1, y1)``."""

    def __init__(self, x0, y0, x1, y1, **kwargs):
        super().__init__(**kwargs)
        self.poly([(x0, y0), (x1, y0), (x1, y1), (x0, y1)], fill="#f4f4f4")


class Text(Element):
    """A label at ``pos`` with its alignment; its box is computed by the layout.

    ``box`` (the layout's box of it, wider than schemdraw's estimate: a viewer's
    sans-serif runs wider than Arial) is in its bounding box, so the SVG's view
    holds a label at the edge of the drawing whole."""

    def __init__(self, pos, text, halign="center", valign="center", color="black", size=12,
                 box=None, **kwargs):
        super().__init__(**kwargs)
        self.at((0, 0)).theta(0)
        self.box = box
        self.segments.append(SegmentText(tuple(map(float, pos)), text, align=(halign, valign),
                                         fontsize=size, color=color))

    def get_bbox(self, transform=False, includetext=True):
        b = super().get_bbox(transform, includetext)
        if self.box is None or not includetext:
            return b
        x0, y0, x1, y1 = self.box
        return type(b)(min(b.xmin, x0), min(b.ymin, y0), max(b.xmax, x1), max(b.ymax, y1))
