"""Checking a drawing of the system: what :func:`check_drawing` finds wrong.

A drawing is clean when no two element symbols overlap, no wire or lead runs
through another element's symbol, no label overlaps anything drawn (but the
body it names) or another label, and every element's drawn ends touch the
bodies of the nodes the problem gives it (or a ground line). The boxes are
schemdraw's own (``Segment.get_bbox`` of each segment, transformed): a
two-terminal element's core without its leads, each lead as a wire.
"""

from __future__ import annotations

from .parts import is_ground_name

__all__ = ["check_drawing"]


def _split(e):
    """``(core box, [lead boxes])`` of a drawn element in drawing coordinates: the
    core is the symbol, the leads the straight wires that reach its ends."""
    from schemdraw.elements import Element2Term
    from schemdraw.segments import Segment

    core, leads = [], []
    for k, seg in enumerate(e.segments):
        t = seg.xform(e.transform)
        if getattr(seg, "lead", False):
            leads.append(t.get_bbox())
            continue
        if k == 0 and isinstance(e, Element2Term) and isinstance(t, Segment) \
                and len(t.path) > 3:
            path = list(t.path)
            for a, b in ((path[0], path[1]), (path[-2], path[-1])):
                leads.append((min(a[0], b[0]), min(a[1], b[1]), max(a[0], b[0]),
                              max(a[1], b[1])))
            xs, ys = [q[0] for q in path[1:-1]], [q[1] for q in path[1:-1]]
            core.append((min(xs), min(ys), max(xs), max(ys)))
            continue
        if isinstance(t, Segment) and t.path and str(t.path[0][0]) == "nan":
            continue
        core.append(tuple(t.get_bbox()))
    box = None
    if core:
        box = (min(c[0] for c in core), min(c[1] for c in core), max(c[2] for c in core),
               max(c[3] for c in core))
    return box, leads


def _boxes(s):
    """``(kind, name, box, lead)`` of every drawn part but labels."""
    out = []
    for kind, name, e in s.parts:
        if kind == "label":
            continue
        core, leads = _split(e)
        if core is not None:
            out.append((kind, name, core, kind == "wire"))
        for b in leads:
            out.append((kind, name, b, True))
    return out


def _overlap(a, b, eps=0.03):
    return a[0] < b[2] - eps and b[0] < a[2] - eps and a[1] < b[3] - eps and b[1] < a[3] - eps


def check_drawing(s, problem=None):
    """The faults of a drawing (empty when clean): two element symbols that
    overlap, a wire or lead through another element's symbol, a label over
    anything drawn or another label, an element end that does not touch the
    body (or ground) of its node."""
    faults = []
    boxes = _boxes(s)
    cores = [b for b in boxes if b[0] in ("element", "arrow") and not b[3]]
    for i, (_, n1, b1, _) in enumerate(cores):
        for _, n2, b2, _ in cores[i + 1:]:
            if (n1 != n2 or n1 is None) and _overlap(b1, b2):
                faults.append(f"{n1} overlaps {n2}")
    for kind, n1, b1, lead in boxes:
        if not lead:
            continue
        for _, n2, b2, _ in cores:
            if n1 != n2 and _overlap(b1, b2):
                faults.append(f"a wire of {n1 or kind} crosses {n2}")
    for i, (t1, r1, owner) in enumerate(s.labels):
        for kind, n, b, _ in boxes:
            if _overlap(r1, b) and not (kind == "body" and n == owner):
                faults.append(f"the label {t1} overlaps {n or kind}")
        for t2, r2, _ in s.labels[i + 1:]:
            if _overlap(r1, r2):
                faults.append(f"the labels {t1} and {t2} overlap")
    for name, ends in s.ends.items():
        for node, p in ends:
            if p is None:
                continue
            if is_ground_name(node):
                if not any(_on_segment(p, g) for g in s.grounds):
                    faults.append(f"{name} does not reach ground")
            elif node in s.bodies and not _on_rect(p, s.bodies[node]):
                faults.append(f"{name} does not reach node {node}")
    return faults


def _on_rect(p, r, tol=1e-6):
    x, y = p
    x0, y0, x1, y1 = r
    inside = x0 - tol <= x <= x1 + tol and y0 - tol <= y <= y1 + tol
    edge = min(abs(x - x0), abs(x - x1), abs(y - y0), abs(y - y1)) <= tol
    return inside and edge


def _on_segment(p, seg, tol=1e-6):
    (x0, y0), (x1, y1) = seg
    x, y = p
    cross = (x1 - x0) * (y - y0) - (y1 - y0) * (x - x0)
    if abs(cross) > tol * max(1.0, abs(x1 - x0) + abs(y1 - y0)):
        return False
    return min(x0, x1) - tol <= x <= max(x0, x1) + tol and min(y0, y1) - tol <= y <= \
        max(y0, y1) + tol

