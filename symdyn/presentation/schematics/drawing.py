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
* dry friction to ground as the body resting on a rough floor (the friction
  lining under it), or a disk on a brake (a shoe on its rim); between two
  bodies a pad sliding on a plate, or a clutch between two disks (on a body
  with elements to the floor, its friction to ground is one of them);
* a force, torque or heat source as an arrow on its body; a velocity source
  as the base it drives, with its arrow;
* the displacement (or velocity) asked for as an arrow over its mass.

Subsystems joined by two-ports (a motor, a gear pair, a lever, a piston, ...)
are drawn left to right, port 1 before port 2, each two-port drawn as what it
is between them. The ``[figure]`` table of the problem file gives what the
layout cannot guess: the ``order`` of the bodies, ``below``/``above``
(elements to ground drawn to a floor or a ceiling), ``direction`` (``right``,
``up``, ``down``: a vertical system) and ``labels`` (the text of a name).
An element with a nonlinear ``law`` keeps its symbol, named as a function of
its variable (``k(x)``, ``c(v)``, ``K(θ)``).

Every valid problem is drawn without hints: a source's arrow goes where there
is room (see :meth:`RowLayout.arrow_sides`), a node a two-port leaves is moved
to the end of its row, and a two-port that cannot join two parts in the row
(a port between two bodies, a second two-port leaving or entering a part, a
loop of them) is drawn as its two ports, each a box in its own part, named
with the two-port and the port. :func:`check_drawing` verifies the drawn
figure (no two element boxes overlap, no label overlaps anything, every
element's ends touch the bodies its nodes are); a drawing that fails it is
laid out again without the hints, then with every element to ground on a
floor (:func:`schematic`). Only an ill-posed system (two velocity sources on
one node) raises :class:`~symdyn.errors.DrawError`.
"""

from __future__ import annotations

from ...errors import DrawError
from ...model.domains import Role
from ...model.elements import Passive, Source
from .across import AcrossLayout
from .parts import LayoutBase, PortHalf, Schematic, is_ground_name
from .checks import check_drawing
from .ports import PortLayout
from .rows import RowLayout
from .tikz import tikz_picture

__all__ = ["schematic", "schematic_svg", "schematic_tikz", "check_drawing", "Schematic"]


class _Layout(RowLayout, AcrossLayout, PortLayout, LayoutBase):
    """Lays out one problem (see the module's docstring); ``order`` says how a
    part's bodies are put in a row without ``[figure] order``: ``path`` (its
    longest chain of neighbours first) or ``bfs`` (breadth first)."""

    def __init__(self, problem, values=False, figure=None, order="path"):
        super().__init__(problem, values, figure)
        self.order_mode = order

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
            elif prev is not None:
                u += 1.2                    # a separate system, apart from the last
            prev = self.subsystem(sub, u, w, entry, exit_)
            u = prev["u_end"]
        return Schematic(self.d, self.parts, self.ends, self.bodies, self.grounds, self.labels,
                         self.tex)

    def subsystems(self):
        """The subsystems (node lists by domain and connection) and the two-ports."""
        adj, domain_of, order = {}, {}, []
        twoports = [el for el in self.p.elements if el.is_two_port]
        self.halves = []
        for tp in twoports:
            if any(not is_ground_name(x) and not is_ground_name(y)
                   for x, y in (tp.nodes[0:2], tp.nodes[2:4])):
                self.halves.extend(self.port_halves(tp))    # a port between two bodies
        for el in self.branches():
            nodes = [n for n in el.nodes if not is_ground_name(n)]
            for n in nodes:
                if n not in adj:
                    adj[n] = set()
                    order.append(n)
                    domain_of[n] = el.domain.name
            if len(nodes) == 2:
                adj[nodes[0]].add(nodes[1])
                adj[nodes[1]].add(nodes[0])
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

    @staticmethod
    def port_halves(tp):
        return [PortHalf(tp.name, tuple(tp.nodes[2 * k:2 * k + 2]), tp.domains[k], k + 1, tp)
                for k in range(2)]

    def chain(self, subs, twoports):
        """The subsystems in drawing order: each two-port's port 1 before its port 2.

        The two-ports that join one part's last body to the next part's first
        make chains of parts, drawn one after the other; a two-port that cannot
        (a port between two bodies, a second one leaving or entering a part, one
        closing a loop, both ports in one part) is drawn as its two ports, each
        a branch of its own part.
        """
        where = {n: i for i, s in enumerate(subs) for n in s}
        nxt, entered = {}, set()
        drawn_as_halves = {h.name for h in self.halves}
        for tp in twoports:
            if tp.name in drawn_as_halves:
                continue
            a = [n for n in tp.nodes[0:2] if not is_ground_name(n)]
            b = [n for n in tp.nodes[2:4] if not is_ground_name(n)]
            i, j = where[a[0]], where[b[0]]
            x = j
            while x in nxt and x != i:            # would it close a loop?
                x = nxt[x][0]
            if i in nxt or j in entered or x == i:
                self.halves.extend(self.port_halves(tp))
                continue
            if any(v[0] == i and v[3] == a[0] for v in nxt.values()) and len(subs[i]) > 1 or \
                    any(k == j and v[2] == b[0] for k, v in nxt.items()) and len(subs[j]) > 1:
                # the node another two-port enters would have to be its part's first body
                # and the last: this one is drawn as its two ports
                self.halves.extend(self.port_halves(tp))
                continue
            nxt[i] = (j, tp, a[0], b[0])
            entered.add(j)
        starts = [i for i in range(len(subs)) if i not in entered]
        order, ports = [], []
        for s in starts:
            i = s
            while True:
                order.append(i)
                if i not in nxt:
                    break
                j, tp, a, b = nxt[i]
                ports.append((tp, a, b))
                i = j
            if s != starts[-1]:
                ports.append(None)          # a separate system beside the last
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
        for el in self.branches():
            live = [n for n in el.nodes if not is_ground_name(n)]
            if len(live) == 2 and live[0] in adj:
                adj[live[0]].append(live[1])
                adj[live[1]].append(live[0])
        if pos:
            rest = [n for n in nodes if n not in pos]
            return self.ends_of_row(sorted(pos, key=pos.get) + rest, entry, exit_)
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
        if self.order_mode == "path":
            path = self.longest_path(adj, first, exit_[1] if exit_ is not None else None)
            out = path + [n for n in out if n not in path]
        if exit_ is not None and out[-1] != exit_[1]:
            if len(out) > 1 and out[0] == exit_[1] and entry is None:
                out.reverse()
        return self.ends_of_row(out, entry, exit_)

    @staticmethod
    def longest_path(adj, first, last=None, budget=20000):
        """The longest chain of neighbours from ``first`` (ending at ``last``
        when it can): the row, the other nodes' elements carried over it. A
        depth-first search of the simple paths, within ``budget`` steps."""
        best, steps = [first], 0
        stack = [(first, [first])]
        while stack and steps < budget:
            steps += 1
            x, path = stack.pop()
            key = (last is None or path[-1] == last, len(path))
            if key > (last is None or best[-1] == last, len(best)):
                best = path
            for y in reversed(adj[x]):
                if y not in path:
                    stack.append((y, path + [y]))
        return best

    @staticmethod
    def ends_of_row(out, entry, exit_):
        """The row with the node a two-port enters first and the one it leaves
        last (the two-ports are drawn at the ends of the row; the elements of a
        node moved there are carried over the bodies between)."""
        if entry is not None and out[0] != entry[2]:
            out = [entry[2]] + [n for n in out if n != entry[2]]
        if exit_ is not None and out[-1] != exit_[1]:
            out = [n for n in out if n != exit_[1]] + [exit_[1]]
        return out


def _layouts(problem):
    """``(figure table, order)`` a drawing is tried with, in turn: the problem's
    own table; its labels and direction alone (its hints set aside), the
    bodies in their longest chain, then breadth first; the same with every
    element to ground on a floor; that in a row that runs right."""
    fig = dict(getattr(problem, "figure", None) or {})
    keep = {k: fig[k] for k in ("labels", "direction") if k in fig}
    grounded = [el.name for el in problem.elements]     # (what is on a body stays there)
    out = [(fig, "path"), (keep, "path"), (keep, "bfs"), (dict(keep, below=grounded), "path"),
           (dict(keep, below=grounded), "bfs"),
           (dict(keep, below=grounded, direction="right"), "path")]
    tables = []
    for t in out:
        if t not in tables:
            tables.append(t)
    return tables


def schematic(problem, values=False):
    """The :class:`Schematic` of a problem: laid out with its ``[figure]`` hints,
    else (when that drawing is not clean) without them, else with every element
    to ground on a floor; :class:`DrawError` only when none of these is clean
    (an ill-posed problem: two velocity sources on one node)."""
    first = None
    for fig, order in _layouts(problem):
        try:
            s = _Layout(problem, values, figure=fig, order=order).run()
        except DrawError as exc:
            exc.file = exc.file or problem.file
            first = first or exc
            continue
        faults = check_drawing(s, problem)
        if not faults:
            return s
        first = first or DrawError("cannot draw the system cleanly (" + faults[0] + ")",
                                   key="figure", file=problem.file)
    raise first


def schematic_svg(problem, values=False):
    """The drawing of a problem's system as SVG text (see :func:`schematic`)."""
    s = schematic(problem, values)
    return s.drawing.get_imagedata("svg").decode("utf-8")


def schematic_tikz(problem, values=False):
    """The drawing of a problem's system as a LaTeX ``tikzpicture`` (see
    :mod:`symdyn.presentation.schematics.tikz`)."""
    s = schematic(problem, values)
    return tikz_picture(s, s.tex)


