"""The drawing of the physical system, laid out from the problem's graph.

Each domain's part of the system (a *subsystem*: the nodes its one-ports join,
ground apart) is drawn as a row of *bodies* (a translational node is a mass
block, a massless bar or a driven base; a rotational one a disk on its shaft;
an electrical one a wire; a fluid one a tank or a junction; a thermal one a
body), with

* the elements between two neighbouring bodies stacked in *lanes* in the gap
  between them (a spring and a damper in parallel, one above the other);
* an element between two bodies that are not neighbours carried over the
  bodies between, on a lane of its own with a lead down to each;
* an element to ground on a hatched wall at either end of the row, or on a
  floor below its body (a circuit's shunts on its ground wire);
* a force, torque or heat source as an arrow on its body; a velocity source
  as the base it drives, with its arrow;
* the displacement (or velocity) asked for as an arrow over its mass.

Subsystems joined by two-ports (a motor, a gear pair, a lever, a piston, ...)
are drawn left to right, port 1 before port 2, each two-port drawn as what it
is between them. The ``[figure]`` table of the problem file gives what the
layout cannot guess: the ``order`` of the bodies, ``below``/``above``
(elements to ground drawn to a floor or a ceiling), ``direction`` (``right``,
``up``, ``down``: a vertical system) and ``labels`` (the text of a name).

What the layout cannot draw cleanly (a body between two two-ports, a span
that would cross another element) raises :class:`~symdyn.errors.DrawError`
naming what to add to ``[figure]``; :func:`check_drawing` verifies the drawn
figure: no two element boxes overlap, no label overlaps anything, and every
element's ends touch the bodies its nodes are.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import sympy

from .._lazy import lazy
from ..errors import DrawError
from ..model.domains import GROUND_NAMES, Role
from ..model.elements import Passive, Source, TwoPort
from .latex import name_latex
from .schemtikz import tikz_picture
from .usertext import tex_literal, tex_rich

schemdraw = lazy("schemdraw")
elm = lazy("schemdraw.elements")
sym = lazy("symdyn.presentation.schemsymbols")
svgtext = lazy("schemdraw.backends.svgtext")

__all__ = ["schematic", "schematic_svg", "schematic_tikz", "check_drawing", "Schematic",
           "FONT_SIZE"]

#: Label size (points) and drawing units per point (schemdraw: 0.5 inch a unit).
FONT_SIZE = 12
_PT = 1 / 36
#: The colour of each domain's drawing.
COLORS = {"translational": "black", "rotational": "#1f3a93", "electrical": "#8b1a1a",
          "fluid": "#0b6e8a", "thermal": "#b34700"}
#: The units of each kind's parameter (for ``--values``).
UNITS = {"mass": "kg", "spring": "N/m", "damper": "N s/m", "inertia": "kg m²",
         "torsional_spring": "N m/rad", "rotational_damper": "N m s/rad", "capacitor": "F",
         "inductor": "H", "resistor": "Ω", "fluid_capacitor": "m³/Pa",
         "fluid_inertor": "Pa s²/m³", "fluid_resistor": "Pa s/m³", "thermal_capacitor": "J/K",
         "thermal_resistor": "K/W"}
_MECH = ("translational", "rotational")
#: schemdraw's estimate of a text's width is Arial's; a viewer's sans-serif
#: (DejaVu Sans) runs up to a fifth wider
_WIDE = 1.22
_GAP = 2.4          # the least length of a gap between two bodies
_HALF = 0.3         # half the thickness of a lane's symbol
_TOP = 1.0          # the room over a body for its arrow or label


def _ground(node):
    return node in GROUND_NAMES


@dataclass
class Body:
    """One node of a subsystem as drawn."""

    node: str
    masses: list = field(default_factory=list)
    base: object = None                   # the across source that drives it
    arrows: list = field(default_factory=list)
    floor: list = field(default_factory=list)
    ceiling: list = field(default_factory=list)
    left: list = field(default_factory=list)
    right: list = field(default_factory=list)
    outputs: list = field(default_factory=list)
    u0: float = 0.0
    u1: float = 0.0
    h: float = 0.0                        # half height (mechanical), top (electrical)


@dataclass
class Schematic:
    """A laid-out drawing: the schemdraw Drawing and what each part is.

    ``parts``: ``(kind, name, element)`` with kind ``element``, ``body``,
    ``ground``, ``wire`` or ``label``; ``ends``: element name ->
    ``[(node, (x, y))]``; ``bodies``: node -> ``(x0, y0, x1, y1)``;
    ``grounds``: the ground lines ``((x0, y0), (x1, y1))``; ``labels``:
    ``(text, (x0, y0, x1, y1))``.
    """

    drawing: object
    parts: list
    ends: dict
    bodies: dict
    grounds: list
    labels: list
    tex: dict = field(default_factory=dict)      # label text -> its LaTeX


_UNICODE_TEX = {"²": "$^2$", "³": "$^3$", "Ω": "$\\Omega$"}


def _tex(text):
    """The LaTeX of a label the layout wrote: ``$...$`` parts are names printed
    by the sheet's printer (kept), the rest is escaped."""
    out = []
    for k, part in enumerate(text.split("$")):
        if k % 2:
            out.append(f"${part}$")
        else:
            t = tex_literal(part)
            for a, b in _UNICODE_TEX.items():
                t = t.replace(a, b)
            out.append(t)
    return "".join(out)


def _name(text):
    """A LaTeX name as schemdraw's SVG text reads it (one level of subscript)."""
    out = name_latex(text).replace("\\mathrm", "")
    base, _, sub = out.partition("_")
    sub = sub.replace("{", "").replace("}", "").replace("_", "")
    base = base.replace("{", "").replace("}", "")
    return f"${base}_{{{sub}}}$" if sub else f"${base}$"


def _number(v):
    v = sympy.nsimplify(v) if not isinstance(v, sympy.Basic) else v
    if v.is_Integer:
        return str(v)
    return f"{float(v):.4g}"


class _Layout:
    """Lays out one problem (see the module's docstring)."""

    def __init__(self, problem, values=False):
        self.p = problem
        self.values = values
        self.fig = dict(getattr(problem, "figure", None) or {})
        self.direction = self.fig.get("direction", "right")
        self.d = schemdraw.Drawing(show=False, canvas="svg")
        self.d.config(fontsize=FONT_SIZE, lw=1.6)
        self.parts, self.ends, self.bodies, self.grounds, self.labels = [], {}, {}, [], []
        self.tex = {}
        self.color = "black"
        self.subs = problem.substitutions

    # -- coordinates ------------------------------------------------------
    def pt(self, u, w):
        """The drawing point of layout point (u along the row, w across it)."""
        if self.direction == "up":
            return (w, u)
        if self.direction == "down":
            return (w, -u)
        return (u, w)

    def ext(self, text):
        """``(along u, along w)``: the room a label takes."""
        wd, ht, _ = svgtext.text_approx_size(text, size=FONT_SIZE)
        wd, ht = wd * _PT * _WIDE + 0.1, ht * _PT + 0.06
        return (wd, ht) if self.direction == "right" else (ht, wd)

    def rect(self, u0, w0, u1, w1):
        (x0, y0), (x1, y1) = self.pt(u0, w0), self.pt(u1, w1)
        return (min(x0, x1), min(y0, y1), max(x0, x1), max(y0, y1))

    # -- what is drawn ----------------------------------------------------
    def add(self, kind, name, e):
        self.d.add(e)
        self.parts.append((kind, name, e))
        return e

    def text(self, u, w, text, side="w", owner=None):
        """A label whose near edge is at (u, w): on the +w side (``w``), the
        +u side (``u``) or centred there (``c``)."""
        eu, ew = self.ext(text)
        if side == "w":
            box = (u - eu / 2, w, u + eu / 2, w + ew)
        elif side == "u":
            box = (u, w - ew / 2, u + eu, w + ew / 2)
        elif side == "-u":
            box = (u - eu, w - ew / 2, u, w + ew / 2)
        else:
            box = (u - eu / 2, w - ew / 2, u + eu / 2, w + ew / 2)
        r = self.rect(*box)
        cx, cy = (r[0] + r[2]) / 2, (r[1] + r[3]) / 2
        self.add("label", text, sym.Text((cx, cy), text, color=self.color, size=FONT_SIZE))
        self.labels.append((text, r, owner))
        self.tex.setdefault(text, _tex(text))
        return box

    def label(self, el, extra=""):
        """The label of an element: its name (``[figure] labels``), with ``--values``
        its value and unit."""
        user = self.fig.get("labels", {}).get(el.name)
        text = user or _name(el.name)
        tail = ""
        if self.values:
            v = self._value(el)
            if v:
                tail = f" = {v}"
        text, tail = text, tail + extra
        if user:
            self.tex[text + tail] = tex_rich(user) + _tex(tail)
        return text + tail

    def _value(self, el):
        if isinstance(el, Passive):
            v, unit = el.value, UNITS.get(el.kind, "")
        elif isinstance(el, Source):
            v = el.input.amplitude
            d = el.domain
            unit = d.through_unit if el.role == Role.THROUGH_SOURCE else d.across_unit
        else:                   # a two-port: its own parameters (_ratio_text)
            return ""
        v = v.xreplace(self.subs) if isinstance(v, sympy.Basic) else v
        if not isinstance(v, sympy.Basic) or v.free_symbols:
            return ""
        return f"{_number(v)} {unit}".strip()

    def end(self, el, node, u, w):
        self.ends.setdefault(el.name, []).append((node, self.pt(u, w)))

    def two_term(self, cls, el, a, b, na, nb, **kw):
        """A two-terminal symbol from layout point a (node na) to b (node nb)."""
        e = cls(self.pt(*a), self.pt(*b), color=self.color, **kw)
        self.add("element", el.name, e)
        self.end(el, na, *a)
        self.end(el, nb, *b)
        return e

    def electrical(self, el, a, b, na, nb):
        """schemdraw's own circuit element from a to b."""
        kind = el.kind
        if kind == "resistor":
            e = elm.Resistor()
        elif kind == "inductor":
            e = elm.Inductor2(loops=3)
        elif kind == "capacitor":
            e = elm.Capacitor()
        elif kind == "voltage_source":
            e = elm.SourceV()
        elif kind == "current_source":
            e = elm.SourceI()
        else:
            raise DrawError(f"cannot draw the {kind} {el.name!r} in a circuit", element=el.name)
        e = e.endpoints(self.pt(*a), self.pt(*b)).color(self.color)
        self.add("element", el.name, e)
        self.end(el, na, *a)
        self.end(el, nb, *b)
        return e

    def wire(self, *points):
        pts = [self.pt(*p) for p in points]
        e = sym.Shape(color=self.color)
        e.line(*pts)
        self.add("wire", None, e)

    # -- the whole drawing ------------------------------------------------
    def run(self):
        subsystems, twoports = self.subsystems()
        order, ports = self.chain(subsystems, twoports)
        u, w = 0.0, 0.0
        prev = None
        for k, sub in enumerate(order):
            entry = ports[k - 1] if k > 0 else None
            exit_ = ports[k] if k < len(order) - 1 else None
            if entry is not None:
                u, w = self.junction(entry, prev, u, w)
            prev = self.subsystem(sub, u, w, entry, exit_)
            u = prev["u_end"]
        for (el, t) in self.fig_faults:
            raise DrawError(t, element=el, key="figure")
        return Schematic(self.d, self.parts, self.ends, self.bodies, self.grounds, self.labels,
                         self.tex)

    def subsystems(self):
        """The subsystems (node lists by domain and connection) and the two-ports."""
        self.fig_faults = []
        adj, domain_of, order = {}, {}, []
        for el in self.p.elements:
            if el.is_two_port:
                continue
            nodes = [n for n in el.nodes if not _ground(n)]
            for n in nodes:
                if n not in adj:
                    adj[n] = set()
                    order.append(n)
                    domain_of[n] = el.domain.name
            if len(nodes) == 2:
                adj[nodes[0]].add(nodes[1])
                adj[nodes[1]].add(nodes[0])
        twoports = [el for el in self.p.elements if el.is_two_port]
        for tp in twoports:
            for k, n in enumerate(tp.nodes):
                if not _ground(n) and n not in adj:
                    adj[n] = set()
                    order.append(n)
                    domain_of[n] = tp.domains[k // 2].name
        seen, subs = set(), []
        for n in order:
            if n in seen:
                continue
            comp, stack = [], [n]
            seen.add(n)
            while stack:
                x = stack.pop()
                comp.append(x)
                for y in sorted(adj[x], key=order.index):
                    if y not in seen:
                        seen.add(y)
                        stack.append(y)
            subs.append(sorted(comp, key=order.index))
        self.domain_of = domain_of
        return subs, twoports

    def chain(self, subs, twoports):
        """The subsystems in drawing order: each two-port's port 1 before its port 2."""
        where = {n: i for i, s in enumerate(subs) for n in s}
        nxt = {}
        for tp in twoports:
            a = [n for n in tp.nodes[0:2] if not _ground(n)]
            b = [n for n in tp.nodes[2:4] if not _ground(n)]
            if len(a) != 1 or len(b) != 1:
                raise DrawError("cannot draw a two-port whose port joins two bodies (each port "
                                "must be written [node, \"g\"])", element=tp.name)
            i, j = where[a[0]], where[b[0]]
            if i in nxt:
                raise DrawError("cannot draw two two-ports leaving one subsystem: only a chain "
                                "of subsystems is drawn", element=tp.name)
            nxt[i] = (j, tp, a[0], b[0])
        targets = {v[0] for v in nxt.values()}
        starts = [i for i in range(len(subs)) if i not in targets]
        order, ports = [], []
        for s in starts:
            i = s
            while True:
                if i in order:
                    raise DrawError("cannot draw a loop of two-ports")
                order.append(i)
                if i not in nxt:
                    break
                j, tp, a, b = nxt[i]
                ports.append((tp, a, b))
                i = j
            if s != starts[-1]:
                ports.append(None)          # a separate system beside the last
        if len(order) != len(subs):
            raise DrawError("cannot draw this arrangement of two-ports (two entering one "
                            "subsystem)")
        self.exit_node = {p[1]: p[0] for p in ports if p}
        self.entry_node = {p[2]: p[0] for p in ports if p}
        return [subs[i] for i in order], ports

    # -- one subsystem ----------------------------------------------------
    def body_order(self, nodes, entry, exit_):
        wanted = [str(x) for x in self.fig.get("order", [])]
        by_mass = {}
        for el in self.p.elements:
            if isinstance(el, Passive) and el.role == Role.A:
                live = [n for n in el.nodes if not _ground(n)]
                if len(live) == 1:
                    by_mass[el.name] = live[0]
        pos = {}
        for k, x in enumerate(wanted):
            n = by_mass.get(x, x)
            if n in nodes:
                pos[n] = k
        adj = {n: [] for n in nodes}
        for el in self.p.elements:
            if el.is_two_port:
                continue
            live = [n for n in el.nodes if not _ground(n)]
            if len(live) == 2 and live[0] in adj:
                adj[live[0]].append(live[1])
                adj[live[1]].append(live[0])
        if pos:
            rest = [n for n in nodes if n not in pos]
            return sorted(pos, key=pos.get) + rest
        first = None
        if entry is not None:
            first = entry[2]
        else:
            for el in self.p.elements:
                if isinstance(el, Source) and el.role == Role.ACROSS_SOURCE and el.domain.name \
                        in ("translational", "rotational", "thermal"):
                    live = [n for n in el.nodes if not _ground(n)]
                    if len(live) == 1 and live[0] in adj:
                        first = live[0]
                        break
        if first is None:
            ends = [n for n in nodes if len(set(adj[n])) <= 1]
            first = ends[0] if ends else nodes[0]
        out, seen, queue = [], {first}, [first]
        while queue:                      # breadth first: a chain in its order
            x = queue.pop(0)
            out.append(x)
            for y in adj[x]:
                if y not in seen:
                    seen.add(y)
                    queue.append(y)
        if exit_ is not None and out[-1] != exit_[1]:
            if len(out) > 1 and out[0] == exit_[1] and entry is None:
                out.reverse()
            else:
                raise DrawError(f"cannot draw the two-port {exit_[0].name!r}: its node "
                                f"{exit_[1]!r} must be the last body of its part; add [figure] "
                                "order = [...] with it last", element=exit_[0].name,
                                key="figure.order")
        return out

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
            live = [n for n in el.nodes if not _ground(n)]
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
            elif k == 0 and entry is None and not (dom == "fluid" and role.is_source is False
                                                   and len(order) == 1 and self._fluid_out(b)):
                b.left.append(el)
            elif k == len(order) - 1 and exit_ is None:
                b.right.append(el)
            else:
                b.floor.append(el)
        if dom == "fluid" and len(order) == 1 and entry is None:
            # a single tank: sources in on the left, drains out on the right
            b = bodies[0]
            keep = [e for e in b.left if e.role.is_source]
            out = [e for e in b.left if not e.role.is_source]
            b.left = keep
            b.right = out + b.right if exit_ is None else b.right
            b.floor += out if exit_ is not None else []
        for o in self.p.outputs:
            letter, _, name = o.partition("_")
            try:
                el = self.p.element(name)
            except KeyError:
                continue
            if dom == "translational" and isinstance(el, Passive) and el.role == Role.A \
                    and letter in ("x", "v"):
                live = [n for n in el.nodes if not _ground(n)]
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

    def _fluid_out(self, b):
        return True

    # -- sizes ------------------------------------------------------------
    def lane_size(self, item):
        """``(thickness along w, length along u)`` of one lane."""
        if isinstance(item, tuple):
            el = item[1]
            eu, ew = self.ext(self.label(el))
            return max(2 * _HALF, ew + 0.3), self.arrow_len(el) + 0.6
        eu, ew = self.ext(self.label(item))
        return 2 * self.lane_half(item) + ew + 0.15, max(_GAP, eu + 0.8)

    def arrow_len(self, el):
        """The length of a source's arrow: its label fits over it."""
        return max(1.4, self.ext(self.label(el))[0] + 0.3)

    def lane_half(self, el):
        """Half the thickness of a symbol drawn along the row."""
        if el.kind in ("inductor", "flow_source", "pressure_source"):
            return 0.45
        if el.kind in ("voltage_source", "current_source"):
            return 0.6
        return _HALF

    def body_label(self, b):
        if b.base is not None and not b.masses:
            return ""
        return ", ".join(self.label(m) for m in b.masses)

    def place(self, dom, bodies, gaps, spans, arrow_lanes, u, w, entry, exit_):
        elec = dom == "electrical"
        n = len(bodies)
        sizes = [[self.lane_size(x) for x in g] for g in gaps]
        thick = [sum(s[0] for s in g) for g in sizes]
        length = [max([s[1] for s in g] + [_GAP]) for g in sizes]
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
            b.width = width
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
        w_ceil = w + hmax + 2.4 if ceil else None
        info = {"u_end": cur, "w": w, "bodies": bodies, "w_floor": w_floor, "dom": dom,
                "wall_left": wall_left}
        self.draw_bodies(dom, bodies, w)
        self.draw_gaps(dom, bodies, gaps, sizes, thick, w, wall_left, wall_right)
        self.draw_floor(dom, bodies, w, w_floor, w_ceil, entry, exit_)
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
                k, step = len(b.masses), (b.u1 - b.u0) / len(b.masses)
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

    def draw_lane_item(self, dom, item, a, b, na, nb, flip=False):
        el = item
        if dom == "electrical":
            return self.electrical(el, a, b, na, nb)
        cls = self.symbol(el)
        if flip:
            a, b, na, nb = b, a, nb, na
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
            if len(g) == 1 and any(getattr(x, "point", False) for x in near):
                lo = w - (_HALF if isinstance(g[0], tuple) else self.lane_half(g[0]))
            cur = lo
            tops = []
            for item, (th, _) in zip(g, sizes[k]):
                half = _HALF if isinstance(item, tuple) else self.lane_half(item)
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
                self.gap_arrows = getattr(self, "gap_arrows", {})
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
        live = [x for x in el.nodes if not _ground(x)]
        flip = False
        if len(live) == 2 and el.nodes[0] == nb:
            flip = False
        if dom == "electrical" and not (el.nodes[0] == na or _ground(el.nodes[0]) and na == "g"):
            a, b, xa, xb = (ub, wl), (ua, wl), nb, na
        else:
            a, b, xa, xb = (ua, wl), (ub, wl), na, nb
        if el.role == Role.THROUGH_SOURCE or el.role == Role.ACROSS_SOURCE:
            # a source points from its first node to its second
            if _ground(el.nodes[0]) and xa != "g" or (not _ground(el.nodes[0])
                                                      and el.nodes[0] != xa):
                a, b, xa, xb = b, a, xb, xa
        self.draw_lane_item(dom, el, a, b, xa, xb, flip)
        mid = (ua + ub) / 2
        self.text(mid, wl + self.lane_half(el), self.label(el))

    def draw_floor(self, dom, bodies, w, w_floor, w_ceil, entry, exit_):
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
            self.rail = (u0, u1, w_floor)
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
        if el.kind in ("flow_source", "pressure_source"):
            return 0.4
        return _HALF

    def floor_slots(self, b, elec):
        """``([(element, offset along the body)], width)`` of a body's shunts or
        elements to the floor (a circuit's sources first)."""
        items = list(b.floor)
        if elec:
            items.sort(key=lambda e: 0 if e.role.is_source else 1)
        slots, cur = [], 0.0 if elec else 0.15
        for k, e in enumerate(items):
            h = self.half(e)
            if not (elec and k == 0):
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
        if el.role.is_source and _ground(el.nodes[0]):
            return self.two_term(cls, el, z, a, "g", node, **kw)
        return self.two_term(cls, el, a, z, node, "g", **kw)

    def draw_spans(self, dom, bodies, spans, w, ceil):
        if not spans:
            return
        if ceil:
            raise DrawError("cannot draw elements over the bodies and to a ceiling together; "
                            "remove [figure] above", key="figure.above")
        level = w + max(b.h for b in bodies) + _TOP + 0.3
        used_right = {}
        for i, j, el in sorted(spans, key=lambda s: s[1] - s[0]):
            bi, bj = bodies[i], bodies[j]
            top = max(b.h for b in bodies[i:j + 1])
            level = max(level, w + top + _TOP + 0.3)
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
            if el.nodes[0] != na:
                pass
            self.wire((ua, wi), (ua, level))
            self.wire((ub, level), (ub, wj))
            if dom == "electrical":
                self.electrical(el, (ua, level), (ub, level), na, nb)
            else:
                self.two_term(self.symbol(el), el, (ua, level), (ub, level), na, nb)
            self.ends[el.name] = [(na, self.pt(ua, wi)), (nb, self.pt(ub, wj))]
            self.text((ua + ub) / 2, level + _HALF, self.label(el))
            _, ew = self.ext(self.label(el))
            level += 2 * _HALF + ew + 0.2

    def draw_arrows(self, dom, bodies, arrow_lanes, w, entry, exit_):
        gap_arrows = getattr(self, "gap_arrows", {})
        for k, b in enumerate(bodies):
            sides = list(arrow_lanes.get(k, ()))
            for el, side in zip(b.arrows, sides):
                into = _ground(el.nodes[0])     # delivered into the body (+ direction)
                text = self.label(el)
                ln = self.arrow_len(el)
                if side == "left":
                    wl = w
                    tail, head = (b.u0 - ln, wl), (b.u0, wl)
                    if not into:
                        tail, head = head, tail
                    self.text(b.u0 - ln / 2, wl + 0.2, text)
                    pa = (b.u0, wl)
                elif side == "right":
                    wl = w
                    tail, head = (b.u1, wl), (b.u1 + ln, wl)
                    if dom == "thermal":
                        tail, head = head, tail
                    if not into:
                        tail, head = head, tail
                    self.text(b.u1 + ln / 2, wl + 0.2, text)
                    pa = (b.u1, wl)
                else:
                    gk, wl = gap_arrows[el.name]
                    if gk == k + 1:
                        tail, head = (b.u1, wl), (b.u1 + ln, wl)
                        pa = (b.u1, wl)
                        if dom == "thermal":
                            tail, head = head, tail
                    else:
                        tail, head = (b.u0 - ln, wl), (b.u0, wl)
                        pa = (b.u0, wl)
                        if dom == "thermal":
                            tail, head = head, tail
                    if not into:
                        tail, head = head, tail
                    mid = (tail[0] + head[0]) / 2
                    self.text(mid, wl + 0.2, text)
                if dom == "rotational":
                    e = sym.TorqueArrow(self.pt((tail[0] + head[0]) / 2, wl),
                                        clockwise=not into, color=self.color)
                    self.add("element", el.name, e)
                else:
                    e = sym.Arrow(self.pt(*tail), self.pt(*head), color=self.color)
                    self.add("element", el.name, e)
                self.ends[el.name] = [(b.node, self.pt(*pa))]
            if b.base is not None or b.outputs:
                self.top_arrow(dom, b, w)

    def top_text(self, b):
        if b.base is not None:
            return self.label(b.base)
        return ", ".join(_name(o) for o in b.outputs)

    def top_arrow(self, dom, b, w):
        """The arrow over a body: its velocity source, or the displacement asked for."""
        top = w + b.h
        uc = b.u0 + 0.3 + 0.3 * getattr(b, "spans_in", 0)
        if b.base is not None:
            into = _ground(b.base.nodes[0])
            text = self.label(b.base)
            self.ends[b.base.name] = [(b.node, self.pt((b.u0 + b.u1) / 2, w - b.h))]
            if dom == "rotational":
                e = sym.TorqueArrow(self.pt((b.u0 + b.u1) / 2, top + 0.35), height=0.5,
                                    width=0.6, clockwise=not into, color=self.color)
                self.add("element", b.base.name, e)
                self.text((b.u0 + b.u1) / 2, top + 0.65, text)
                return
        else:
            into = True
            text = ", ".join(_name(o) for o in b.outputs)
        tail, head = (uc, top + 0.35), (uc + 0.9, top + 0.35)
        if not into:
            tail, head = (uc + 0.9, top + 0.35), (uc, top + 0.35)
        e = sym.Arrow(self.pt(*tail), self.pt(*head), color=self.color,
                      tick=(self.pt(uc, top), self.pt(uc, top + 0.5)))
        self.add("element" if b.base is not None else "arrow", b.base.name if b.base else None, e)
        self.text(uc + 0.45, top + 0.55, text)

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
                self.pending_rail = (x + 1.0, w_rail)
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
            self.text(cx + r1 + 0.25, w + 0.1, text, side="u")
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
            self.add("element", tp.name, sym.Lever(self.pt(xb, top), self.pt(xb, bot),
                                                   self.pt(xb, pivot), color=self.color)
                     if self.direction == "right" else
                     sym.Lever(self.pt(xb, top), self.pt(xb, bot), self.pt(xb, pivot),
                               color=self.color))
            self.grounds.append((self.pt(xb + 0.22, pivot - 0.4), self.pt(xb + 0.22, pivot + 0.4)))
            self.text(xb - 0.1, (w + pivot) / 2, self._arm(prm, "l1"), side="-u")
            self.text(xb - 0.1, (w2 + pivot) / 2, self._arm(prm, "l2"), side="-u")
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
        if v is None or isinstance(v, (bool, str)):
            return None
        v = v.xreplace(self.subs) if isinstance(v, sympy.Basic) else sympy.sympify(v)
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
                    return f" ({_number(prm[a].xreplace(self.subs))} : " \
                           f"{_number(prm[b].xreplace(self.subs))})"
                return f" ({_name(str(prm[a]))} : {_name(str(prm[b]))})"
        if tp.kind in ("transformer", "gyrator"):
            return " (TF)" if tp.kind == "transformer" else " (GY)"
        for k in ("constant", "area", "radius", "ratio"):
            if k in prm:
                x = self._num(prm[k])
                if self.values and x is not None:
                    return f" ({_name(str(prm[k]))} = {_number(prm[k].xreplace(self.subs))})" \
                        if prm[k].free_symbols else f" ({_number(prm[k])})"
                return f" ({_name(str(prm[k]))})"
        return ""

    def _arm(self, prm, key):
        """The label of a lever's arm: its parameter (with its value)."""
        v = prm.get(key)
        text = _name(str(v)) if v is not None and getattr(v, "free_symbols", None) else \
            _name(key)
        x = self._num(v)
        if self.values and x is not None:
            text += f" = {_number(v.xreplace(self.subs))}"
        return text


def schematic(problem, values=False):
    """The :class:`Schematic` of a problem (raises :class:`DrawError` when it
    cannot be drawn cleanly)."""
    s = _Layout(problem, values).run()
    faults = check_drawing(s, problem)
    if faults:
        raise DrawError("cannot draw the system cleanly (" + faults[0] + "); add [figure] "
                        "order = [...] or below = [...] to arrange it", key="figure")
    return s


def schematic_svg(problem, values=False):
    """The drawing of a problem's system as SVG text (see :func:`schematic`)."""
    s = schematic(problem, values)
    return s.drawing.get_imagedata("svg").decode("utf-8")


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


def schematic_tikz(problem, values=False):
    """The drawing of a problem's system as a LaTeX ``tikzpicture`` (see
    :mod:`symdyn.presentation.schemtikz`)."""
    s = schematic(problem, values)
    return tikz_picture(s, s.tex)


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
            if _ground(node):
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
