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

from ...errors import DrawError
from ...model.domains import Role
from ...model.elements import Passive, Source
from .across import AcrossLayout
from .parts import LayoutBase, Schematic, is_ground_name
from .checks import check_drawing
from .ports import PortLayout
from .rows import RowLayout
from .tikz import tikz_picture

__all__ = ["schematic", "schematic_svg", "schematic_tikz", "check_drawing", "Schematic"]


class _Layout(RowLayout, AcrossLayout, PortLayout, LayoutBase):
    """Lays out one problem (see the module's docstring)."""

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
        return Schematic(self.d, self.parts, self.ends, self.bodies, self.grounds, self.labels,
                         self.tex)

    def subsystems(self):
        """The subsystems (node lists by domain and connection) and the two-ports."""
        adj, domain_of, order = {}, {}, []
        for el in self.p.elements:
            if el.is_two_port:
                continue
            nodes = [n for n in el.nodes if not is_ground_name(n)]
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
                if not is_ground_name(n) and n not in adj:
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
            a = [n for n in tp.nodes[0:2] if not is_ground_name(n)]
            b = [n for n in tp.nodes[2:4] if not is_ground_name(n)]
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
                live = [n for n in el.nodes if not is_ground_name(n)]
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
            live = [n for n in el.nodes if not is_ground_name(n)]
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
                    live = [n for n in el.nodes if not is_ground_name(n)]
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


def schematic(problem, values=False):
    """The :class:`Schematic` of a problem (raises :class:`DrawError` when it
    cannot be drawn cleanly)."""
    try:
        s = _Layout(problem, values).run()
    except DrawError as exc:
        exc.file = exc.file or problem.file
        raise
    faults = check_drawing(s, problem)
    if faults:
        raise DrawError("cannot draw the system cleanly (" + faults[0] + "); add [figure] "
                        "order = [...] or below = [...] to arrange it", key="figure",
                        file=problem.file)
    return s


def schematic_svg(problem, values=False):
    """The drawing of a problem's system as SVG text (see :func:`schematic`)."""
    s = schematic(problem, values)
    return s.drawing.get_imagedata("svg").decode("utf-8")


def schematic_tikz(problem, values=False):
    """The drawing of a problem's system as a LaTeX ``tikzpicture`` (see
    :mod:`symdyn.presentation.schematics.tikz`)."""
    s = schematic(problem, values)
    return tikz_picture(s, s.tex)


