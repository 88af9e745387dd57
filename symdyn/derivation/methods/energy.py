"""The energy method: each element's energy, the generalized coordinates, the
Lagrangian and Lagrange's equations, as records.

The coordinates are the integrated across variables of the graph's nodes,
measured from their ground: displacements ``x_n`` (translational), angles
``theta_n`` (rotational), flux linkages ``lambda_n = int v_n dt`` (electrical)
and pressure momenta ``Gamma_n = int P_n dt`` (fluid). In these the A-types'
energies (a mass's ``1/2 M v^2``, a capacitor's ``1/2 C v^2``) are functions of
the coordinates' rates and make up ``T``; the T-types' (a spring's
``1/2 k x^2``, an inductor's ``1/2 L i^2 = lambda^2/(2 L)``) functions of the
coordinates and make up ``V``; the D-types' (``1/2 b v^2``, ``1/2 R i^2``) the
Rayleigh dissipation function ``D``. The constraints are eliminated: an across
source prescribes the coordinate of the node it drives, a transformer (lever,
gears, rack, motor) ties one port's coordinate to the other's. Through
sources, and gyrators (a powerless force, linear in the rates), give the
generalized forces by virtual work. :func:`energy_route` returns an
:class:`EnergyRoute`; :mod:`.lagrange` takes it on to each output's ODE.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import sympy

from ...errors import RouteError
from ...model.domains import LAW_LETTERS, FRICTION_KINDS, Role, is_ground
from ...model.elements import Passive, PortLaw, Source, TwoPort, t

__all__ = ["ElementEnergy", "Coordinate", "Constraint", "LagrangeEquation", "EnergyRoute",
           "energy_route", "coordinate_letter"]

HALF = sympy.Rational(1, 2)


@dataclass(frozen=True)
class ElementEnergy:
    """One element's stored energy or dissipation: ``store`` is "T", "V" or
    "D" (the function it belongs to), ``word`` what it is ("kinetic energy"),
    ``own`` the expression in the element's own variable (``1/2 M v_M^2``) and
    ``coordinates`` the same in the generalized coordinates."""

    element: str
    kind: str
    store: str
    word: str
    own: sympy.Expr
    coordinates: sympy.Expr
    nonlinear: bool = False


@dataclass(frozen=True)
class Coordinate:
    """A node's integrated across variable: ``symbol`` a function of t;
    ``independent`` False when a constraint eliminates it (``by``)."""

    node: str
    domain: str
    symbol: sympy.Expr
    independent: bool = True
    by: str | None = None


@dataclass(frozen=True)
class Constraint:
    """A constraint eliminated: ``element`` (an across source or a
    transformer), the equation it imposes and the coordinate it removes."""

    element: str
    kind: str                 # "across_source" | "transformer"
    equation: sympy.Eq
    removes: sympy.Expr


@dataclass(frozen=True)
class LagrangeEquation:
    """``d/dt (dL/dq') - dL/dq + dD/dq' = Q`` for one coordinate ``q``: the
    momentum ``p = dL/dq'``, its rate, ``dL/dq``, ``dD/dq'``, ``Q``, and the
    equation of motion it gives (``motion``: q-terms = input terms)."""

    q: sympy.Expr
    momentum: sympy.Expr
    rate: sympy.Expr
    dL_dq: sympy.Expr
    dD_dqdot: sympy.Expr
    force: sympy.Expr
    motion: sympy.Eq


@dataclass
class EnergyRoute:
    """The energy method for one problem (the records a sheet shows).

    ``X`` maps every node's coordinate to its expression in the independent
    coordinates and the prescribed ones (``prescribed``: source name ->
    ``x_S(t)``, the integral of the source's value); ``inputs`` maps each
    source to its input function ``u(t)``; ``node_forces`` holds each node's
    generalized force from through sources and gyrators (in the node
    coordinates); ``full_L``/``full_D`` the Lagrangian and ``D`` before the
    constraints were put in (for the reactions of :mod:`.lagrange`).
    """

    problem: object
    graph: object
    coordinates: list
    constraints: list
    energies: list
    T: sympy.Expr
    V: sympy.Expr
    D: sympy.Expr
    L: sympy.Expr
    forces: dict
    virtual_work: sympy.Expr
    equations: list
    X: dict
    prescribed: dict
    inputs: dict
    node_of: dict
    node_forces: dict
    full_L: sympy.Expr
    full_D: sympy.Expr
    gyrators: list = field(default_factory=list)
    shortcut: dict | None = None
    nonlinear: bool = False
    outputs: dict = field(default_factory=dict)     # filled by lagrange.output_odes
    mechanics: str | None = None                    # how sympy.physics.mechanics agreed
    agreement: str | None = None                    # nonlinear: how the state equations agreed
    matrix: tuple | None = None                     # (M(s), {u: N_u(s)}, s): lagrange's
    compared_at_values: bool = False                # lagrange's: compared with the values in

    @property
    def q(self):
        """The independent coordinates, in order."""
        return [c.symbol for c in self.coordinates if c.independent]

    def rates(self, expr):
        """``expr`` with the prescribed coordinates' rates put in as the
        across sources' values (``d x_S/dt = S(t)``)."""
        reps = {}
        for name, w in self.prescribed.items():
            u = self.inputs[name]
            for k in (3, 2, 1):
                reps[sympy.Derivative(w, (t, k))] = sympy.diff(u, t, k - 1)
        return expr.xreplace(reps) if reps else expr


def coordinate_letter(domain):
    """``x``, ``theta``, ``lambda``, ``Gamma``: the integral of a domain's across
    variable (None for the thermal domain, which has none)."""
    return domain.displacement or LAW_LETTERS.get((domain.name, "T"))


def _refuse(problem, message, element=None):
    raise RouteError(f"the energy method does not apply: {message}", file=problem.file,
                     element=element)


def _check_applies(problem, lg):
    for el in problem.elements:
        if isinstance(el, TwoPort):
            continue
        if el.domain.name == "thermal":
            _refuse(problem, "a thermal network stores no energy of motion (heat flow has no "
                    "kinetic or potential energy, so there is no Lagrangian)", el.name)
        if el.kind in FRICTION_KINDS:
            _refuse(problem, f"the dry friction {el.name} has no potential and no Rayleigh "
                    "dissipation function (its force F_k sign(v) is no derivative of a smooth "
                    "function of v)", el.name)


def _energy(el, r, problem):
    """The :class:`ElementEnergy` of passive ``el`` whose coordinate drop is ``r``
    (``X_a - X_b``)."""
    p = el.value
    law = el.info.law
    dom = el.domain.name
    mech = dom in ("translational", "rotational")
    rdot = sympy.diff(r, t)
    if el.role == Role.A:
        word = {"translational": "kinetic energy", "rotational": "kinetic energy",
                "electrical": "electric energy", "fluid": "energy of the compressed fluid"}[dom]
        v = sympy.Symbol(el.across)
        return ElementEnergy(el.name, el.kind, "T", word, HALF * p * v**2, HALF * p * rdot**2)
    if el.role == Role.T:
        word = {"translational": "potential energy", "rotational": "potential energy",
                "electrical": "magnetic energy", "fluid": "kinetic energy of the flow"}[dom]
        if el.law is not None:
            xi = sympy.Dummy("xi")
            own = sympy.integrate(el.law.xreplace({el.law_symbol: xi}), (xi, 0, el.law_symbol))
            if own.has(sympy.Integral):
                _refuse(problem, f"the law of {el.name} has no potential in closed form",
                        el.name)
            own = sympy.simplify(own)
            mine = sympy.Symbol(f"{el.law_symbol.name}_{el.name}")
            return ElementEnergy(el.name, el.kind, "V", word, own.xreplace({el.law_symbol: mine}),
                                 own.xreplace({el.law_symbol: r}), nonlinear=True)
        if mech:
            x = sympy.Symbol(f"{el.domain.displacement}_{el.name}")
            return ElementEnergy(el.name, el.kind, "V", word, HALF * p * x**2, HALF * p * r**2)
        f = sympy.Symbol(el.through)
        return ElementEnergy(el.name, el.kind, "V", word, HALF * p * f**2, r**2 / (2 * p))
    # D-types: the Rayleigh dissipation function (its rate-derivative is the force)
    word = "dissipation function"
    if el.law is not None:
        xi = sympy.Dummy("xi", real=True)
        own = sympy.integrate(el.law.xreplace({el.law_symbol: xi}), (xi, 0, el.law_symbol))
        if own.has(sympy.Integral):
            _refuse(problem, f"the law of {el.name} has no dissipation function in closed form",
                    el.name)
        own = _odd_power(sympy.simplify(own.xreplace({xi: el.law_symbol})), el.law_symbol)
        mine = sympy.Symbol(f"{el.law_symbol.name}_{el.name}")
        return ElementEnergy(el.name, el.kind, "D", word, own.xreplace({el.law_symbol: mine}),
                             own.xreplace({el.law_symbol: rdot}), nonlinear=True)
    if law.parameter_on == "across":
        v = sympy.Symbol(el.across)
        return ElementEnergy(el.name, el.kind, "D", word, HALF * p * v**2, HALF * p * rdot**2)
    f = sympy.Symbol(el.through)
    return ElementEnergy(el.name, el.kind, "D", word, HALF * p * f**2, rdot**2 / (2 * p))


def _odd_power(expr, v):
    """``Piecewise((-a v^n, v < 0), (a v^n, True))`` (n odd) as ``a |v|^n``: the
    dissipation function of a law such as ``c v |v|``."""
    if isinstance(expr, sympy.Piecewise) and len(expr.args) == 2:
        (neg, cond), (pos, other) = expr.args
        if other == sympy.true and sympy.expand(neg + pos) == 0 and cond in (v < 0, v <= 0):
            a, n = sympy.Wild("a", exclude=[v]), sympy.Wild("n", exclude=[v])
            m = pos.match(a * v**n)
            if m and m[n].is_integer and m[n].is_odd:
                return m[a] * sympy.Abs(v)**m[n]
    return expr


class _Nodes:
    """The node coordinates of a graph (grounds are zero)."""

    def __init__(self, lg):
        self.of = {}
        self.domain = {}
        for b in lg.branches:
            for n in (b.tail, b.head):
                if not is_ground(n) and n not in self.of:
                    letter = coordinate_letter(b.domain)
                    self.of[n] = sympy.Function(f"{letter}_{n}", real=True)(t)
                    self.domain[n] = b.domain

    def __call__(self, n):
        return sympy.Integer(0) if is_ground(n) else self.of[n]


def _constraints(problem, lg, X, prescribed):
    """``(raw, order)``: each constraint as (element, kind, residual, preferred
    nodes to eliminate), in declaration order (across sources first)."""
    out = []
    for b in lg.branches:
        el = b.element
        if b.category == Role.ACROSS_SOURCE:
            res = X(b.head) - X(b.tail) - prescribed[el.name]
            out.append((el.name, "across_source", res, [b.head, b.tail]))
    for el, p1, p2 in lg.two_ports():
        if el.law is PortLaw.TRANSFORMER:
            res = (X(p2.tail) - X(p2.head)) - el.modulus * (X(p1.tail) - X(p1.head))
            out.append((el.name, "transformer", res, [p2.tail, p2.head, p1.tail, p1.head]))
    return out


def _eliminate(problem, raw, X):
    """``(subs, constraints)``: the eliminated coordinates in terms of the
    others and the prescribed ones, and the :class:`Constraint` records."""
    subs = {}
    records = []
    for name, kind, res, prefer in raw:
        r = sympy.expand(res.xreplace(subs))
        pick = None
        for n in prefer:
            if is_ground(n):
                continue
            x = X(n)
            if x in subs:
                continue
            c = r.coeff(x)
            if c != 0 and not c.has(x):
                pick = (x, c)
                break
        if pick is None:
            if r == 0:
                continue
            raise RouteError("the energy method cannot eliminate the constraint of "
                             f"{name}: it fixes coordinates another constraint fixed already",
                             file=problem.file, element=name)
        x, c = pick
        value = sympy.expand(x - r / c)
        subs = {k: sympy.expand(v.xreplace({x: value})) for k, v in subs.items()}
        subs[x] = value
        records.append(Constraint(name, kind, sympy.Eq(x, value, evaluate=False), x))
    return subs, records


def _through_forces(problem, lg, X, inputs):
    """Each node's generalized force from the through sources (``{node coordinate: Q}``)
    and the gyrators' (velocity-dependent, powerless), with the gyrators listed."""
    Q = {}
    gyr = []

    def add(n, f):
        if not is_ground(n):
            Q[X(n)] = Q.get(X(n), sympy.Integer(0)) + f
    for b in lg.branches:
        if b.category == Role.THROUGH_SOURCE:
            u = inputs[b.element.name]
            add(b.head, u)
            add(b.tail, -u)
    for el, p1, p2 in lg.two_ports():
        if el.law is PortLaw.GYRATOR:
            v1 = sympy.diff(X(p1.tail) - X(p1.head), t)
            v2 = sympy.diff(X(p2.tail) - X(p2.head), t)
            f1, f2 = v2 / el.modulus, -v1 / el.modulus
            add(p1.tail, -f1)
            add(p1.head, f1)
            add(p2.tail, -f2)
            add(p2.head, f2)
            gyr.append(el.name)
    return Q, gyr


def _split(expr, qs):
    """``expr = 0`` as ``Eq(terms in the coordinates, the rest)``."""
    left, right = sympy.Integer(0), sympy.Integer(0)
    for term in sympy.Add.make_args(sympy.expand(expr)):
        if any(term.has(q) for q in qs):
            left += term
        else:
            right -= term
    return sympy.Eq(left, right, evaluate=False)


def partial(expr, var):
    """``d expr / d var`` for a coordinate or its rate ``var``, taken as a real
    variable (so that ``d|v|/dv`` is ``sign(v)``)."""
    w = sympy.Dummy("w", real=True)
    return _sign_tidy(sympy.expand(sympy.diff(expr.xreplace({var: w}), w))).xreplace({w: var})


def _sign_tidy(expr):
    """``sign(w) w^n`` (n >= 1) as ``|w| w^(n-1)``, term by term (the rate of
    ``|w|^3``), like terms then collected."""
    def one(term):
        factors = sympy.Mul.make_args(term)
        for f in factors:
            if isinstance(f, sympy.sign):
                a = f.args[0]
                powers = {g: g.as_base_exp()[1] for g in factors if g.as_base_exp()[0] == a}
                for g, n in powers.items():
                    if n.is_integer and n >= 1:
                        rest = [x for x in factors if x is not f and x is not g]
                        return sympy.Mul(*rest) * sympy.Abs(a) * a**(n - 1)
        return term
    if not expr.has(sympy.sign):
        return expr
    return sympy.expand(sympy.Add(*[one(x) for x in sympy.Add.make_args(expr)]))


def _substitute(expr, subs):
    """``expr`` with the eliminated coordinates put in (not expanded: an energy
    reads ``k (x_1 - x_2)^2 / 2``)."""
    return expr.subs(subs).doit() if subs else expr


def energy_route(problem, lg):
    """The :class:`EnergyRoute` of ``problem`` (its linear graph ``lg``).

    Raises
    ------
    RouteError
        for a problem the method does not apply to: a thermal network, dry
        friction, a nonlinear law without a potential in closed form.
    """
    _check_applies(problem, lg)
    X = _Nodes(lg)
    inputs = {src.name: sympy.Function(src.name, real=True)(t) for src in problem.sources}
    prescribed = {}
    for b in lg.branches:
        if b.category == Role.ACROSS_SOURCE:
            prescribed[b.element.name] = sympy.Function(
                f"{coordinate_letter(b.domain)}_{b.element.name}", real=True)(t)
    subs, constraints = _eliminate(problem, _constraints(problem, lg, X, prescribed), X)
    coords = []
    for n, sym in X.of.items():
        by = next((c.element for c in constraints if c.removes == sym), None)
        coords.append(Coordinate(n, X.domain[n].name, sym, by is None, by))
    qs = [c.symbol for c in coords if c.independent]
    energies = []
    full = {"T": sympy.Integer(0), "V": sympy.Integer(0), "D": sympy.Integer(0)}
    route_stub = EnergyRoute(problem, lg, coords, constraints, [], 0, 0, 0, 0, {}, 0, [], subs,
                             prescribed, inputs, dict(X.of), {}, 0, 0)
    for b in lg.branches:
        el = b.element
        if not isinstance(el, Passive):
            continue
        raw = _energy(el, X(b.tail) - X(b.head), problem)
        full[raw.store] += raw.coordinates
        inq = route_stub.rates(_substitute(raw.coordinates, subs))
        energies.append(ElementEnergy(raw.element, raw.kind, raw.store, raw.word, raw.own,
                                      inq, raw.nonlinear))
    T = sympy.Add(*[e.coordinates for e in energies if e.store == "T"])
    V = sympy.Add(*[e.coordinates for e in energies if e.store == "V"])
    D = sympy.Add(*[e.coordinates for e in energies if e.store == "D"])
    L = T - V
    node_Q, gyr = _through_forces(problem, lg, X, inputs)
    # virtual work: delta W = sum_n Q_n delta X_n, with X_n = X_n(q)
    forces = {}
    for q in qs:
        total = sympy.Integer(0)
        for x, f in node_Q.items():
            dx = sympy.diff(subs.get(x, x), q)
            if dx != 0:
                total += f * dx
        forces[q] = route_stub.rates(_substitute(total, subs))
    vw = sympy.Add(*[forces[q] * sympy.Symbol(f"delta_{q.func.__name__}") for q in qs])
    equations = []
    for q in qs:
        qd = sympy.diff(q, t)
        p = sympy.expand(partial(L, qd))
        rate = sympy.expand(route_stub.rates(sympy.diff(p, t)))
        dLq = sympy.expand(partial(L, q))
        dDq = sympy.expand(partial(D, qd))
        motion = _split(rate - dLq + dDq - forces[q], qs)
        equations.append(LagrangeEquation(q, p, rate, dLq, dDq, forces[q], motion))
    nonlinear = any(e.nonlinear for e in energies)
    route = EnergyRoute(problem, lg, coords, constraints, energies, T, V, D, L, forces, vw,
                        equations, subs, prescribed, inputs, dict(X.of), node_Q,
                        full["T"] - full["V"], full["D"], gyr, nonlinear=nonlinear)
    route.shortcut = _shortcut(route)
    return route


def _shortcut(route):
    """``d/dt (T + V) = P_in`` for one conservative coordinate (no dissipation,
    no prescribed motion, no gyrator), with the equation of motion it gives
    once divided by the coordinate's rate; None where it does not apply."""
    if len(route.q) != 1 or route.D != 0 or route.prescribed or route.gyrators:
        return None
    q = route.q[0]
    qd = sympy.diff(q, t)
    E = route.T + route.V
    dE = sympy.expand(sympy.diff(E, t))
    power = sympy.expand(route.forces[q] * qd)
    motion = _split(sympy.expand(sympy.cancel((dE - power) / qd)), [q])
    return {"q": q, "energy": E, "rate": dE, "power": power, "motion": motion}
