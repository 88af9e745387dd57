"""The linear graph, its normal tree, and the fundamental loops and cut sets.

Every one-port element is a branch; a two-port is two branches (its ports).
The graph is an ``nx.MultiDiGraph`` keyed by branch name, oriented from
``nodes[0]`` to ``nodes[1]`` (the positive direction of the through
variable). Each domain has its own ground, so the ``g`` of the electrical
subgraph and the ``g`` of the rotational subgraph are different nodes.

The normal tree follows Rowell and Wormley's priority: across sources, then
A-types, then two-port branches (a transformer puts exactly one port in the
tree, a gyrator both or neither), then D-types, then T-types; through
sources are never in the tree. An across source that closes a loop of
across sources, or a through source whose ends the rest of the graph does
not join (a cut set of through sources), makes the problem ill-posed.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..lazyimport import lazy
from ..model.domains import GROUND_NAMES, Role, ground_node, is_ground
from ..model.elements import Passive, PortLaw, Source, TwoPort
from ..errors import IllPosedError, TopologyError

nx = lazy("networkx")

__all__ = ["Branch", "LinearGraph", "build_graph"]


@dataclass(frozen=True)
class Branch:
    """One edge of the linear graph.

    ``tail``/``head`` are graph nodes (grounds qualified by domain);
    ``through``/``across`` are variable names; ``sign`` is +1 when the
    across variable is the drop tail-to-head (passive elements, two-port
    ports) and -1 when it is the rise (sources report what they deliver).
    """

    name: str
    element: object
    category: Role
    tail: str
    head: str
    through: str
    across: str
    domain: object
    port: int | None = None

    @property
    def sign(self):
        return -1 if self.category.is_source else 1


@dataclass
class LinearGraph:
    """The graph, its normal tree and what follows from it."""

    graph: nx.MultiDiGraph
    branches: list
    tree: list                 # names of tree branches, in order of choice
    links: list
    loops: dict = field(default_factory=dict)      # link -> [(branch, +1/-1)]
    cutsets: dict = field(default_factory=dict)    # tree branch -> [(link, +1/-1)]: f = sum
    states: list = field(default_factory=list)     # branch names of independent storage
    dependent: list = field(default_factory=list)  # (branch, [related branches], Role)
    nodes: list = field(default_factory=list)

    def branch(self, name):
        return self._by_name[name]

    def ports(self, element):
        """The two port branches of a two-port element, port 1 first."""
        return self._ports[element.name]

    def two_ports(self):
        """``[(element, port1, port2)]`` in declaration order."""
        return [(p1.element, p1, p2) for p1, p2 in self._ports.values()]

    def __post_init__(self):
        self._by_name = {b.name: b for b in self.branches}
        ports = {}
        for b in self.branches:
            if b.port is not None:
                ports.setdefault(b.element.name, [None, None])[b.port - 1] = b
        self._ports = {name: tuple(pair) for name, pair in ports.items()}

    @property
    def state_variables(self):
        out = []
        for name in self.states:
            b = self._by_name[name]
            out.append(b.across if b.category == Role.A else b.through)
        return out

    @property
    def order(self):
        return len(self.states)

    def counts(self):
        """``(B, N, P)``: branches, nodes and separate parts (components)."""
        return (len(self.branches), self.graph.number_of_nodes(),
                nx.number_weakly_connected_components(self.graph))


def _node(name, domain):
    return ground_node(domain) if name in GROUND_NAMES else name


def _branches(problem):
    out = []
    for el in problem.elements:
        if isinstance(el, TwoPort):
            for k, (a, b) in ((1, el.nodes[0:2]), (2, el.nodes[2:4])):
                dom = el.domains[k - 1]
                f, v = el.port_variables(k)
                out.append(Branch(el.port_name(k), el, Role.PORT, _node(a, dom),
                                  _node(b, dom), f, v, dom, port=k))
        else:
            a, b = el.nodes
            cat = el.role if isinstance(el, (Passive, Source)) else None
            out.append(Branch(el.name, el, cat, _node(a, el.domain), _node(b, el.domain),
                              el.through, el.across, el.domain))
    return out


def build_graph(problem):
    """The :class:`LinearGraph` of a validated problem, with its normal tree.

    Raises
    ------
    IllPosedError
        for an across-source loop or a through-source cut set.
    TopologyError
        for a part of the graph that is not connected to its ground.
    """
    branches = _branches(problem)
    g = nx.MultiDiGraph()
    for b in branches:
        g.add_node(b.tail)
        g.add_node(b.head)
    for b in branches:
        g.add_edge(b.tail, b.head, key=b.name)
    _check_grounded(g, branches, problem)

    level = {}                   # transformer -> 2 (after D-types), 1 (after A), 0 (first)
    for _ in range(3 * len(branches) + 1):
        result = _normal_tree(g, branches, level, problem)
        if result.blocked is not None:       # a transformer blocked at its level
            new = level.get(result.blocked, 2) - 1
            if new < 0:
                raise IllPosedError(
                    f"across sources fix both ports of the transformer {result.blocked}: "
                    "their values cannot all hold (an across-source loop)",
                    file=problem.file, element=result.blocked)
            level[result.blocked] = new
            continue
        tree = result.tree
        break
    else:  # pragma: no cover - each pass forces one more transformer
        raise TopologyError("could not form a normal tree", file=problem.file)

    tree_set = set(tree)
    links = [b.name for b in branches if b.name not in tree_set]
    by_name = {b.name: b for b in branches}
    tg = nx.Graph()
    tg.add_nodes_from(g.nodes)
    for name in tree:
        b = by_name[name]
        tg.add_edge(b.tail, b.head, name=name)

    loops = {}
    for name in links:
        b = by_name[name]
        path = nx.shortest_path(tg, b.tail, b.head)
        loop = []
        for p, q in zip(path, path[1:]):
            e = by_name[tg.edges[p, q]["name"]]
            loop.append((e.name, 1 if (e.tail, e.head) == (p, q) else -1))
        loops[name] = loop          # drop(link) = sum(sign * drop(tree branch))
    cutsets = {name: [] for name in tree}
    for link, loop in loops.items():
        for e, sgn in loop:
            # power balance (Tellegen) with drop(link) = sum(sign * drop(e))
            # gives continuity f_e = -sum(sign * f_link) over e's cut set
            cutsets[e].append((link, -sgn))

    states, dependent = [], []
    for b in branches:
        if b.category == Role.A:
            if b.name in tree_set:
                states.append(b.name)
            else:
                dependent.append((b.name, [e for e, _ in loops[b.name]], Role.A))
        elif b.category == Role.T:
            if b.name not in tree_set:
                states.append(b.name)
            else:
                dependent.append((b.name, [lk for lk, _ in cutsets[b.name]], Role.T))
    return LinearGraph(g, branches, tree, links, loops, cutsets, states, dependent,
                       list(g.nodes))


def _label(b):
    """A branch as a message names it: its element as the problem file writes
    it, and for a two-port which port (never the internal branch name)."""
    return b.name if b.port is None else f"port {b.port} of {b.element.name}"


def _check_grounded(g, branches, problem):
    by_node = {}
    for b in branches:
        by_node.setdefault(b.tail, []).append(b)
        by_node.setdefault(b.head, []).append(b)
    for comp in nx.weakly_connected_components(g):
        if any(is_ground(n) for n in comp):
            continue
        names = sorted({x.name for n in comp for x in by_node[n]},
                       key=[b.name for b in branches].index)
        part = [b for b in branches if b.name in names]
        one = [b.name for b in part if b.port is None]
        ports = [_label(b) for b in part if b.port is not None]
        listing = " and ".join(([f"elements {', '.join(one)}"] if one else []) + ports)
        raise TopologyError(
            f"{listing} {'is' if len(part) == 1 else 'are'} not connected to the ground g "
            "of their domain (a floating part of the graph)", file=problem.file,
            element=part[0].element.name,
            hint='connect the part to "g", or give a mass or capacitor on one of its nodes')


@dataclass(frozen=True)
class _Tree:
    """A normal tree, or the transformer whose level found both ports joined."""

    tree: list
    blocked: str | None = None


def _normal_tree(g, branches, level, problem):
    """Greedy tree by category priority; returns the list of tree branches,
    or the name of a transformer both of whose ports its level finds joined.

    A transformer puts exactly one port in the tree. It is placed after the
    D-types (so that neither an A-type nor a T-type is displaced), or, when
    both its ports are already joined there, after the A-types, or first.
    """
    uf = nx.utils.UnionFind(g.nodes)
    tree = []
    by_element = {}
    for b in branches:
        by_element.setdefault(b.element.name, []).append(b)

    def joined(b):
        return uf[b.tail] == uf[b.head]

    def add(b):
        uf.union(b.tail, b.head)
        tree.append(b.name)

    def two_ports(at):
        for b in branches:
            el = b.element
            if b.category != Role.PORT or b.port != 1:
                continue
            p1, p2 = by_element[el.name]
            if el.law == PortLaw.TRANSFORMER:
                if level.get(el.name, 2) != at:
                    continue
                if not joined(p1):
                    add(p1)
                elif not joined(p2):
                    add(p2)
                else:
                    return el.name
            elif at == 2 and not joined(p1) and not joined(p2) and \
                    {uf[p1.tail], uf[p1.head]} != {uf[p2.tail], uf[p2.head]}:
                add(p1)          # a gyrator: both ports or neither
                add(p2)
        return None

    for b in branches:           # 1. across sources
        if b.category == Role.ACROSS_SOURCE:
            if joined(b):
                loop = _source_loop(tree, branches, b)
                raise IllPosedError(
                    f"across sources {', '.join(loop)} form a loop: their values cannot "
                    "all hold (an across-source loop)", file=problem.file, element=b.name)
            add(b)
    for step in (0, Role.A, 1, Role.D, 2, Role.T):
        if isinstance(step, int):
            blocked = two_ports(step)
            if blocked:
                return _Tree(tree, blocked)
            continue
        for b in branches:
            if b.category == step and not joined(b):
                add(b)
    for b in branches:           # through sources must all be links
        if b.category == Role.THROUGH_SOURCE and not joined(b):
            cut = _source_cut(branches, b, uf)
            sources = [x.name for x in cut if x.port is None]
            ports = [x for x in cut if x.port is not None]
            what = f"through source{'s' * (len(sources) > 1)} {', '.join(sources)}" + "".join(
                f" and {_label(x)}" for x in ports)
            why = "".join(f"{x.element.name} fixes the flow of its port {x.port} from its "
                          "other port; " for x in ports)
            raise IllPosedError(
                f"{what} form a cut set: nothing else carries their flow ({why}a "
                "through-source cut set)", file=problem.file, element=b.name)
    return _Tree(tree)


def _source_loop(tree, branches, b):
    by_name = {x.name: x for x in branches}
    tg = nx.Graph()
    for name in tree:
        x = by_name[name]
        tg.add_edge(x.tail, x.head, name=name)
    path = nx.shortest_path(tg, b.tail, b.head)
    names = [_label(by_name[tg.edges[p, q]["name"]]) for p, q in zip(path, path[1:])]
    return names + [b.name]


def _source_cut(branches, b, uf):
    """The branches crossing the cut that separates b's two ends in the
    finished tree (``uf``, its union-find): the through sources, and the
    ports of two-ports whose law kept them out of the tree (a transformer
    fixes the flow of one port from the other). Of the two ends' parts, the
    one with fewer crossings (the other may hold cut sets elsewhere too)."""
    cuts = [[x for x in branches if (uf[x.tail] == side) != (uf[x.head] == side)]
            for side in (uf[b.head], uf[b.tail])]
    return min(cuts, key=len)
