"""The symbols of dry friction in the system drawing, as schemdraw elements.

Two rubbing surfaces are drawn with the friction *lining* between them: a
narrow band of short slanted strokes. Dry friction to ground is a body resting
on a rough floor (:class:`RoughSurface`: the lining under it, the hatched
floor) or a disk on a brake (:class:`Brake`: a shoe on its rim, on a stem to
the frame); between two bodies it is a pad sliding on a plate
(:class:`FrictionPad`) or a clutch between two shafts (:class:`Clutch`). Like
every symbol of :mod:`.symbols`, each is built in drawing coordinates, so its
bounding box is where it is drawn.
"""

from __future__ import annotations

import math

from .symbols import Shape, _TwoTerm

__all__ = ["FrictionPad", "Clutch", "RoughSurface", "Brake", "LINING"]

#: The thickness of the friction lining between two rubbing surfaces (drawing units).
LINING = 0.1


class _Lined:
    """What draws the friction lining (a mixin of a symbol)."""

    def lining(self, a, b, side, depth=LINING, step=0.07):
        """The friction lining between two rubbing surfaces: short slanted strokes
        in the band from the segment a-b to its copy ``depth`` toward ``side``."""
        ax, ay = a
        bx, by = b
        length = math.hypot(bx - ax, by - ay)
        ex, ey = (bx - ax) / length, (by - ay) / length
        sx, sy = side
        slant = 0.7 * depth
        n = max(1, int((length - slant) / step))
        for k in range(n + 1):
            d = (length - slant) * k / n
            px, py = ax + ex * d, ay + ey * d
            self.line((px, py), (px + ex * slant + sx * depth, py + ey * slant + sy * depth),
                      lw=0.8)


class FrictionPad(_Lined, _TwoTerm):
    """Dry friction between two bodies: a pad on the start side sliding on a plate
    of the end side (bent up to the end's lead), the friction lining between them::

        start o----[pad]         o end
                   ////////      |
                   [---plate----]
    """

    body = 1.2

    def draw(self):
        self.leads()
        s0, b, lin = self.s0, self.body, LINING
        pad, top, bottom = 0.6, 0.2, -0.07
        self.poly([self.p(s0, top), self.p(s0 + pad, top), self.p(s0 + pad, bottom),
                   self.p(s0, bottom)], fill="#cccccc")
        self.lining(self.p(s0, bottom - lin), self.p(s0 + pad, bottom - lin), self.n, lin)
        p0, p1 = bottom - lin, bottom - lin - 0.12
        self.poly([self.p(s0, p0), self.p(s0 + b, p0), self.p(s0 + b, p1), self.p(s0, p1)],
                  fill="#eeeeee")
        self.line(self.p(s0 + b, p0), self.p(s0 + b))


class Clutch(_Lined, _TwoTerm):
    """Rotational dry friction between two shafts: two friction plates pressed face
    to face, the lining between them (a clutch)."""

    body = 0.5

    def draw(self):
        self.leads()
        s0, lin, h, t = self.s0, LINING, 0.3, 0.2
        for a in (s0, s0 + t + lin):
            self.poly([self.p(a, h), self.p(a + t, h), self.p(a + t, -h), self.p(a, -h)],
                      fill="#dde4f0")
        self.lining(self.p(s0 + t, -0.8 * h), self.p(s0 + t, 0.8 * h), self.e, lin, step=0.06)


def _local(origin, along, side):
    """A point ``s`` along ``along`` and ``t`` toward ``side`` from ``origin``."""
    ox, oy = origin
    return lambda s, t: (ox + along[0] * s + side[0] * t, oy + along[1] * s + side[1] * t)


class RoughSurface(_Lined, Shape):
    """A body resting on a rough surface (dry friction to ground): the lining under
    the body's face from ``c0`` to ``c1``, then the hatched ground line from ``a`` to
    ``b`` (parallel to it, ``LINING`` further toward ``side``)."""

    def __init__(self, c0, c1, a, b, side, **kwargs):
        super().__init__(**kwargs)
        self.lining(c0, c1, side)
        self.line(a, b, lw=2.2)
        self.hatch(a, b, side)


class Brake(_Lined, Shape):
    """A brake on a disk (rotational dry friction to ground): a shoe pressed on the
    rim from ``c0`` to ``c1`` (the disk's face, seen edge-on), its lining between,
    on a stem to a short hatched frame toward ``side``. :attr:`frame` is the frame's
    line, :attr:`foot` the point where the stem meets it."""

    shoe = 0.14
    stem = 0.3
    frame_half = 0.3

    def __init__(self, c0, c1, side, overhang=0.1, **kwargs):
        super().__init__(**kwargs)
        (x0, y0), (x1, y1) = c0, c1
        length = math.hypot(x1 - x0, y1 - y0)
        along = ((x1 - x0) / length, (y1 - y0) / length)
        q = _local(c0, along, side)
        mid = length / 2
        lin, sh = LINING, self.shoe
        self.lining(q(0, 0), q(length, 0), side)
        self.poly([q(-overhang, lin), q(length + overhang, lin), q(length + overhang, lin + sh),
                   q(-overhang, lin + sh)], fill="#777777")
        base = lin + sh + self.stem
        self.line(q(mid, lin + sh), q(mid, base))
        a, b = q(mid - self.frame_half, base), q(mid + self.frame_half, base)
        self.line(a, b, lw=2.2)
        self.hatch(q(mid - self.frame_half + 0.15, base), b, side, depth=0.15)   # within a-b
        self.frame = (a, b)
        self.foot = q(mid, base)
        self.depth = self.lining_depth()

    @classmethod
    def lining_depth(cls):
        """How far from the disk's rim the brake reaches (its frame's hatch)."""
        return LINING + cls.shoe + cls.stem + 0.15
