"""Geometry for the linear graph's figure: sampled arcs, fanned drops and a
greedy placer of label boxes (plain numbers, in layout units)."""

from __future__ import annotations

import math

__all__ = ["branch_polyline", "fan_depths", "Placer"]


def _cubic(p0, c1, c2, p1, n=24):
    out = []
    for i in range(n + 1):
        t = i / n
        a, b, c, d = (1 - t) ** 3, 3 * t * (1 - t) ** 2, 3 * t * t * (1 - t), t ** 3
        out.append((a * p0[0] + b * c1[0] + c * c2[0] + d * p1[0],
                    a * p0[1] + b * c1[1] + c * c2[1] + d * p1[1]))
    return out


def branch_polyline(e, n=24):
    """The points of an edge of the layout as drawn (arcs sampled)."""
    if e["curved"]:
        (p0, p1), (c1, c2) = e["points"], e["controls"]
        return _cubic(p0, c1, c2, p1, n)
    return [tuple(p) for p in e["points"]]


def _seg_hits_box(p, q, box):
    """Does segment pq meet the rectangle (x0, y0, x1, y1)? (Liang-Barsky)"""
    x0, y0, x1, y1 = box
    t0, t1 = 0.0, 1.0
    dx, dy = q[0] - p[0], q[1] - p[1]
    for pp, qq in ((-dx, p[0] - x0), (dx, x1 - p[0]), (-dy, p[1] - y0), (dy, y1 - p[1])):
        if pp == 0:
            if qq < 0:
                return False
        else:
            r = qq / pp
            if pp < 0:
                t0 = max(t0, r)
            else:
                t1 = min(t1, r)
            if t0 > t1:
                return False
    return True


def _boxes_meet(a, b):
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


class Placer:
    """Greedy label placement against lines, discs and placed boxes."""

    def __init__(self):
        self.lines, self.boxes = [], []

    def add_line(self, pts):
        self.lines.extend(zip(pts, pts[1:]))

    def add_box(self, box):
        self.boxes.append(box)

    def free(self, box):
        return not any(_boxes_meet(box, b) for b in self.boxes) and \
            not any(_seg_hits_box(p, q, box) for p, q in self.lines)

    def place(self, size, candidates):
        """The centre of the first free candidate (``(dx, dy)`` say where the
        box lies from its anchor: -1 left/below, 0 centred, +1 right/above)."""
        w, h = size
        for (ax, ay), (sx, sy) in candidates:
            cx, cy = ax + sx * w / 2, ay + sy * h / 2
            box = (cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2)
            if self.free(box):
                self.add_box(box)
                return [cx, cy], True
        (ax, ay), (sx, sy) = candidates[0]
        return [ax + sx * w / 2, ay + sy * h / 2], False


def fan_depths(offsets):
    """How far each drop of a node slants down before it turns vertical: on
    each side the slants part by 7 degrees, the nearest steepest (so the
    outer slants pass above the inner drops), as shallow as that allows."""
    depth = [0.0] * len(offsets)
    for sign in (1, -1):
        side = sorted((i for i, d in enumerate(offsets) if d * sign > 1e-9),
                      key=lambda i: abs(offsets[i]))
        if not side:
            continue
        top = max(min(55.0, math.degrees(math.atan(1.0 / abs(offsets[side[0]])))),
                  12.0 + 7 * (len(side) - 1))
        for j, i in enumerate(side):
            phi = math.radians(top - 7 * j)
            depth[i] = abs(offsets[i]) * math.tan(phi)
    return depth
