"""Impedances by inspection (Nise, "equations of motion by inspection").

Two routes read a problem's linear graph here:

* :func:`nise_route`, the one the sheet takes on its own for a chain of
  masses, springs and dampers driven by forces (every motion a mass's):
  ``[Z(s)] X(s) = F(s)``, checked by :mod:`.routes` against the engine's ODE;
* :func:`node_route`, the route ``--method impedance`` asks for, for any
  translational, rotational, electrical, fluid or thermal network of linear
  one-ports, sources and transformers: one node equation per free node,
  written in the Laplace domain from rest. A mechanical network is written
  in its nodes' displacements with Nise's impedances (``M s^2``, ``b s``,
  ``k``; ``J s^2``, ``B s``, ``K``), the others in their nodes' across
  variables with admittances (``C s``, ``1/R``, ``1/(L s)``: nodal
  analysis). Row i: the sum of what is connected to node i on the diagonal,
  minus what is between nodes i and j off it, the sources' through
  variables on the right. A transformer (lever, gear pair, belt, rack and
  pinion, electrical transformer) with each port on its ground makes its
  port-2 node move as ``m`` times its port-1 node: everything at the port-2
  node is reflected to port 1 multiplied by ``m^2`` (a gear's ``N^2``, a
  lever's ``(l2/l1)^2``). Cramer's rule gives each node; the output is a
  combination of them; its transfer function from each source must equal
  the engine's (:class:`~symdyn.errors.VerificationError` otherwise).

Where the route does not apply (a gyrator, a two-port joining a mechanical
and a non-mechanical domain, a port off its ground, an across source
between two free nodes, a nonlinear element, no source, more than
:data:`MAX_NODES` node equations) :class:`~symdyn.errors.RouteError` says
why in one line.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy

from ...errors import RouteError, VerificationError
from ...model.domains import Role, is_ground
from ...model.elements import Passive, PortLaw, Source, TwoPort

__all__ = ["ImpedanceRoute", "nise_route", "NodeRow", "Reflection", "NodeSystem", "NodeRoute",
           "node_system", "node_route", "MAX_IMPEDANCE_MOTIONS", "MAX_NODES"]

#: The most motions the automatic impedance matrix is shown for.
MAX_IMPEDANCE_MOTIONS = 4
#: The most node equations ``--method impedance`` writes (a 5 x 5 determinant
#: expanded along a row is the most a page holds).
MAX_NODES = 5

s = sympy.Symbol("s")
_MECHANICAL = ("translational", "rotational")


@dataclass(frozen=True)
class ImpedanceRoute:
    kind = "impedances"
    output: str
    motions: tuple            # the displacement names, in the order of Z's rows
    Z: sympy.Matrix           # in s
    forces: sympy.Matrix      # F(s): each source's force on its motion
    index: int                # the output's motion
    numerator: object         # det Z_i (its column replaced by the forces)
    denominator: object       # det Z
    velocity: bool            # the output is the velocity s X_i


def nise_route(analysis, name):
    """Nise's impedance matrix, where the system is one translational
    subgraph of masses, springs and dampers driven by force sources (every
    motion a mass's), or None."""
    lg = analysis.graph
    for b in lg.branches:
        el = b.element
        if b.domain.name != "translational":
            return None
        if isinstance(el, Source):
            if el.kind != "force_source":
                return None
        elif not isinstance(el, Passive) or el.kind not in ("mass", "spring", "damper"):
            return None
    nodes = []
    for b in lg.branches:
        for n in (b.tail, b.head):
            if not is_ground(n) and n not in nodes:
                nodes.append(n)
    mass_at = {}
    for b in lg.branches:
        if b.element.kind == "mass":
            n = b.tail if not is_ground(b.tail) else b.head
            if n in mass_at:
                return None                   # two masses on one motion: dependent storage
            mass_at[n] = b.element
    if set(mass_at) != set(nodes) or not 2 <= len(nodes) <= MAX_IMPEDANCE_MOTIONS:
        return None                           # every motion a mass's (Nise's systems)
    nodes.sort(key=lambda n: list(mass_at).index(n))
    idx = {n: i for i, n in enumerate(nodes)}
    m = len(nodes)
    Z = sympy.zeros(m, m)
    F = sympy.zeros(m, 1)
    for b in lg.branches:
        el = b.element
        ends = [n for n in (b.tail, b.head) if not is_ground(n)]
        if isinstance(el, Source):
            f = sympy.Symbol(el.name)
            # a force source from g to n pushes n positively; from n to g, negatively
            if not is_ground(b.tail) and not is_ground(b.head):
                return None
            n = ends[0]
            F[idx[n]] += f if n == b.head else -f
            continue
        z = {"mass": el.value * s ** 2, "spring": el.value, "damper": el.value * s}[el.kind]
        for n in ends:
            Z[idx[n], idx[n]] += z
        if len(ends) == 2:
            i, j = idx[ends[0]], idx[ends[1]]
            Z[i, j] -= z
            Z[j, i] -= z
    target = None
    velocity = False
    for n, el in mass_at.items():
        if name == f"x_{el.name}":
            target = idx[n]
        elif name == f"v_{el.name}":
            target, velocity = idx[n], True
    if target is None:
        return None
    Zi = Z.copy()
    Zi[:, target] = F
    num = sympy.factor(Zi.det(method="berkowitz"))
    den = sympy.expand(Z.det(method="berkowitz"))
    return ImpedanceRoute(output=name, motions=tuple(f"x_{mass_at[n].name}" for n in nodes),
                          Z=Z, forces=F, index=target, numerator=num, denominator=den,
                          velocity=velocity)


# -- --method impedance: node equations by inspection ---------------------------

@dataclass(frozen=True)
class NodeRow:
    """One node's equation as written by inspection: ``connected``
    ``[(element, z, reflected_by)]`` (its diagonal), ``between``
    ``[(other unknown, [(element, z, reflected_by)])]`` (off it), ``sources``
    ``[(expr, element)]`` (the right side; a term moved over from a node an
    across source sets is ``(z * value, element)``)."""

    node: str
    unknown: str
    connected: tuple
    between: tuple
    sources: tuple


@dataclass(frozen=True)
class Reflection:
    """A transformer whose port-2 node ``node`` moves as ``factor`` times
    its port-1 node ``onto``: ``moved`` ``[(element, z, factor^2 z)]``."""

    element: str
    kind: str
    modulus: sympy.Expr
    node: str
    onto: str
    factor: sympy.Expr
    moved: tuple


@dataclass(frozen=True)
class NodeSystem:
    """The node equations ``Z(s) X(s) = R(s)`` of a network.

    ``mechanical``: in displacements with impedances (else in across
    variables with admittances); ``unknowns`` the node variables' names
    (``X_1``, ``Theta_2``, ``V_a``); ``set_by`` ``[(node, unknown, value,
    source)]``: the nodes across sources move; ``terms``
    ``[(element, kind, z)]``: each element's impedance (admittance)."""

    mechanical: bool
    nodes: tuple
    unknowns: tuple
    rows: tuple
    Z: sympy.Matrix
    rhs: sympy.Matrix
    reflections: tuple
    set_by: tuple
    terms: tuple
    inputs: tuple
    node_of: dict             # every graph node -> (unknown or None, factor): its variable


@dataclass(frozen=True)
class NodeRoute:
    """One output by Cramer's rule on the node equations: ``combination``
    ``[(coefficient, unknown)]`` plus ``direct`` (input terms) is the output
    in the node variables; ``solved`` ``{unknown: det Z_j}``; ``expansion``
    ``[(sign, entry, minor)]`` of det Z along its first row; ``tf``
    ``{input: (numerator, denominator)}`` (cancelled)."""

    kind = "node_impedances"
    output: str
    system: NodeSystem
    combination: tuple
    direct: tuple
    solved: dict
    det: sympy.Expr
    expansion: tuple
    tf: dict


def _unknown(domain, node):
    letter = domain.displacement.capitalize() if domain.displacement else domain.across.upper()
    return f"{letter}_{node}"


def _admittance(el):
    alpha, beta = el.operator_coefficients(s)
    return sympy.cancel(beta / alpha)


def _refuse(problem, why, element=None):
    raise RouteError(f"impedances by inspection do not apply: {why}", file=problem.file,
                     element=element)


def _port_node(problem, el, port, a, b):
    if is_ground(a) == is_ground(b):
        _refuse(problem, f"port {port} of {el.name} is not between a node and its ground",
                el.name)
    return (b, -1) if is_ground(a) else (a, 1)


def node_system(analysis):
    """The :class:`NodeSystem` of an analysed problem (RouteError where the
    route does not apply)."""
    lg, problem = analysis.graph, analysis.problem
    if problem.nonlinear:
        _refuse(problem, "the problem has a nonlinear element")
    doms = {b.domain.name in _MECHANICAL for b in lg.branches}
    if len(doms) > 1:
        _refuse(problem, "a two-port joins a mechanical and a non-mechanical domain (write "
                "each side's equations and the coupling instead)")
    mechanical = doms == {True}
    factor = {}                       # port-2 node -> (port-1 node, m)
    reflections = []
    for el, p1, p2 in lg.two_ports():
        if el.law != PortLaw.TRANSFORMER:
            _refuse(problem, f"{el.name} is a gyrator (its reflected impedance is r^2/Z, not "
                    "a scaled one)", el.name)
        n1, s1 = _port_node(problem, el, 1, p1.tail, p1.head)
        n2, s2 = _port_node(problem, el, 2, p2.tail, p2.head)
        if n2 in factor or n1 == n2:
            _refuse(problem, f"the port-2 node of {el.name} is already tied to another port",
                    el.name)
        factor[n2] = (n1, s1 * s2 * el.modulus)
    set_by = {}
    for b in lg.branches:
        el = b.element
        if isinstance(el, Source) and el.role == Role.ACROSS_SOURCE:
            if not is_ground(b.tail) and not is_ground(b.head):
                _refuse(problem, f"the across source {el.name} is between two free nodes",
                        el.name)
            n = b.head if is_ground(b.tail) else b.tail
            u = sympy.Symbol(el.name) * (1 if is_ground(b.tail) else -1)
            if n in set_by or n in factor or n in {a for a, _ in factor.values()}:
                _refuse(problem, f"the node {el.name} moves is also set by another element",
                        el.name)
            set_by[n] = (u / s if mechanical else u, el.name)

    def resolve(n):
        """``(kept node or None, factor)``: the node's variable in the kept ones."""
        m = sympy.Integer(1)
        seen = set()
        while n in factor:
            if n in seen:
                _refuse(problem, "the transformers close a loop")
            seen.add(n)
            n, k = factor[n]
            m = m * k
        return n, m

    order = []          # the nodes as the elements name them (sources last)
    for b in sorted(lg.branches, key=lambda b: isinstance(b.element, Source)):
        for n in (b.tail, b.head):
            if not is_ground(n) and n not in order:
                order.append(n)
    kept = [n for n in order if n not in factor and n not in set_by]
    if not kept:
        _refuse(problem, "no node is free to move")
    if len(kept) > MAX_NODES:
        _refuse(problem, f"{len(kept)} node equations (more than {MAX_NODES}) are too many to "
                "write out")
    dom_of = {}
    for b in lg.branches:
        for n in (b.tail, b.head):
            dom_of.setdefault(n, b.domain)
    unknowns = [_unknown(dom_of[n], n) for n in kept]
    idx = {n: i for i, n in enumerate(kept)}
    size = len(kept)
    Z = sympy.zeros(size, size)
    R = sympy.zeros(size, 1)
    connected = [[] for _ in kept]
    between = [{} for _ in kept]
    sources = [[] for _ in kept]
    terms = []
    moved = {n: [] for n in factor}
    node_of = {}
    for n in order:
        base, m = resolve(n)
        node_of[n] = (unknowns[idx[base]] if base in idx else None, m)

    def place(n):
        """``(row or None, factor, known value or None)`` of a graph node."""
        if is_ground(n):
            return None, 0, None
        base, m = resolve(n)
        if base in set_by:
            return None, m, m * set_by[base][0]
        return idx[base], m, None

    inputs = []
    for b in lg.branches:
        el = b.element
        if isinstance(el, TwoPort):
            continue
        if isinstance(el, Source):
            inputs.append(el.name)
            if el.role == Role.ACROSS_SOURCE:
                continue
            u = sympy.Symbol(el.name)
            for n, sign in ((b.head, 1), (b.tail, -1)):      # out of the tail, into the head
                i, m, _ = place(n)
                if i is not None:
                    R[i] += sign * m * u
                    sources[i].append((sign * m * u, el.name))
            continue
        y = _admittance(el)
        z = sympy.expand(y * s) if mechanical else y
        terms.append((el.name, el.kind, z))
        ends = [place(n) for n in (b.tail, b.head)]
        for k, (i, m, _) in enumerate(ends):
            if i is None:
                continue
            node = (b.tail, b.head)[k]
            if node in factor:
                moved[node].append((el.name, z, m ** 2 * z))
            reflected = m if m != 1 else None
            Z[i, i] += m ** 2 * z
            connected[i].append((el.name, m ** 2 * z, reflected))
            j, m2, known = ends[1 - k]
            if j is not None:
                Z[i, j] -= m * m2 * z
                between[i].setdefault(j, []).append((el.name, m * m2 * z, reflected))
            elif known is not None:
                R[i] += m * z * known
                sources[i].append((m * z * known, el.name))
    for n2, (n1, m) in factor.items():
        el = next(e for e, p1, p2 in lg.two_ports()
                  if n2 in (p2.tail, p2.head) and n1 in (p1.tail, p1.head))
        reflections.append(Reflection(element=el.name, kind=el.kind, modulus=el.modulus,
                                      node=n2, onto=n1, factor=m, moved=tuple(moved[n2])))
    rows = tuple(NodeRow(node=n, unknown=unknowns[i], connected=tuple(connected[i]),
                         between=tuple((unknowns[j], tuple(v)) for j, v in
                                       sorted(between[i].items())),
                         sources=tuple(sources[i])) for i, n in enumerate(kept))
    if not inputs:
        _refuse(problem, "the network has no source (a transfer function needs an input)")
    return NodeSystem(mechanical=mechanical, nodes=tuple(kept), unknowns=tuple(unknowns),
                      rows=rows, Z=Z.applyfunc(sympy.expand), rhs=R.applyfunc(sympy.expand),
                      reflections=tuple(reflections),
                      set_by=tuple((n, _unknown(dom_of[n], n), v, src)
                                   for n, (v, src) in set_by.items()),
                      terms=tuple(terms), inputs=tuple(inputs), node_of=node_of)


def _output_combination(analysis, system, name):
    """``(terms {unknown: coeff}, direct {input: coeff})``: the output in the
    node variables (and the inputs an across source sets)."""
    lg, problem = analysis.graph, analysis.problem
    known = {n: v for n, _, v, _ in system.set_by}

    def node_value(n):
        """``({unknown: coeff}, {input: coeff})`` of a node's variable."""
        if is_ground(n):
            return {}, {}
        unknown, m = system.node_of[n]
        if unknown is None:
            base = n
            while base not in known:
                base = next(a for a, b in ((r.onto, r.node) for r in system.reflections)
                            if b == base)
            v = m * known[base]
            return {}, {str(u): v.coeff(u) for u in v.free_symbols if u != s}
        return {unknown: m}, {}

    def drop(b, scale):
        (ta, tu), (ha, hu) = node_value(b.tail), node_value(b.head)
        terms, direct = {}, {}
        for d, sign in ((ta, 1), (ha, -1)):
            for k, c in d.items():
                terms[k] = terms.get(k, 0) + sign * scale * c
        for d, sign in ((tu, 1), (hu, -1)):
            for k, c in d.items():
                direct[k] = direct.get(k, 0) + sign * scale * c
        return terms, direct

    mech = system.mechanical
    for b in lg.branches:
        el = b.element
        if isinstance(el, TwoPort):
            if name == b.across:
                return drop(b, s if mech else 1)
            if name == b.through:
                _refuse(problem, f"the output {name} is the through variable of a two-port's "
                        "port", el.name)
            continue
        disp = b.domain.displacement and name == f"{b.domain.displacement}_{el.name}"
        if disp:
            return drop(b, b.sign if mech else b.sign / s)
        if name == b.across:
            return drop(b, b.sign * (s if mech else 1))
        if name == b.through:
            if isinstance(el, Source):
                if el.role == Role.ACROSS_SOURCE:
                    _refuse(problem, f"the output {name} is the through variable of an across "
                            "source", el.name)
                return {}, {el.name: sympy.Integer(1)}
            z = _admittance(el) * (s if mech else 1)
            return drop(b, z)
    _refuse(problem, f"the output {name} is no variable of the network")


def _expansion(Z):
    if Z.rows == 1:
        return ((1, Z[0, 0], sympy.Integer(1)),)
    return tuple(((-1) ** j, Z[0, j], sympy.expand(Z.minor_submatrix(0, j).det(
        method="berkowitz"))) for j in range(Z.cols) if Z[0, j] != 0)


def node_route(analysis, name, system=None, check=True):
    """The :class:`NodeRoute` of output ``name``, checked against the
    engine's ODE (VerificationError when the transfer functions differ;
    ``check=False``: unchecked, for a comparison made elsewhere, as
    benchmarks/routes.py makes it)."""
    system = system or node_system(analysis)
    terms, direct = _output_combination(analysis, system, name)
    Z, R = system.Z, system.rhs
    det = sympy.expand(Z.det(method="berkowitz"))
    if det == 0:
        _refuse(analysis.problem, "the node equations are singular")
    solved = {}
    for j, x in enumerate(system.unknowns):
        if terms.get(x, 0) != 0:
            Zj = Z.copy()
            Zj[:, j] = R
            solved[x] = sympy.factor(Zj.det(method="berkowitz"))
    total = sum((c * solved[x] for x, c in terms.items() if c != 0), sympy.Integer(0))
    tf = {}
    for u in system.inputs:
        U = sympy.Symbol(u)
        num = sympy.expand(total).coeff(U) + direct.get(u, 0) * det
        tf[u] = sympy.fraction(sympy.factor(sympy.cancel(num / det)))
    route = NodeRoute(output=name, system=system,
                      combination=tuple((c, x) for x, c in terms.items() if c != 0),
                      direct=tuple((c, u) for u, c in direct.items() if c != 0),
                      solved=solved, det=det, expansion=_expansion(Z), tf=tf)
    if check:
        _agrees(route, analysis.output(name).ode, analysis.problem)
    return route


def _agrees(route, ode, problem):
    L = ode.system.as_expr(ode.lhs_poly).subs(ode.system.s, s)
    numeric = len(ode.system.gens) == 1 and len(problem.substitutions) > 0
    for u, (num, den) in route.tf.items():
        p = ode.rhs_poly.get(u)
        R = ode.system.as_expr(p).subs(ode.system.s, s) if p else sympy.Integer(0)
        diff = num * L - R * den
        if numeric:
            diff = diff.xreplace(problem.substitutions)
        if sympy.expand(diff) != 0:
            raise VerificationError(f"output {route.output}: impedances by inspection do not "
                                    f"give the transfer function from {u} of the "
                                    "input-output equation", file=problem.file)
