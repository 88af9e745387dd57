"""From the energy method's equations of motion to each output's ODE, and
its agreement with the linear-graph route.

The equations of motion of :mod:`.energy` are linear in the coordinates and
the inputs for a linear problem: read with ``s = d/dt`` (a prescribed
coordinate ``x_S`` as ``S/s``) they are ``M(s) q = N(s) u``. An output is an
expression in the coordinates (an across variable is a rate, a displacement
a difference of coordinates, a through variable its element's law, a
constraint's force the reaction of its node's Lagrange equation), so by
Cramer's rule ``Y/U = c adj(M) N / det M + d``, the ODE once cleared of
fractions. :func:`output_odes` derives it for each output and compares it with
the graph route's ODE: equal up to one nonzero factor, or a
:class:`~symdyn.errors.VerificationError`. :func:`mechanics_check` derives
the equations of motion again with ``sympy.physics.mechanics``'s
``LagrangesMethod`` (the generalized forces applied at one point per
coordinate) and compares them with the hand-written ones.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy

from ...errors import RouteError, VerificationError
from .energy import partial
from ...model.domains import Role, is_ground
from ...model.elements import Passive, PortLaw, t

__all__ = ["EnergyODE", "output_odes", "variable_expression", "mechanics_check"]


@dataclass(frozen=True)
class EnergyODE:
    """One output's ODE by the energy route: ``lhs``/``rhs`` coefficient lists
    (ascending powers of d/dt), as Cramer's rule gives them; ``factor`` is
    ``c`` with this ODE = ``c`` x the graph route's; ``expression`` the output
    in the node coordinates, ``independent`` the same in the independent (and
    prescribed) ones."""

    output: str
    expression: sympy.Expr
    lhs: list
    rhs: dict
    factor: sympy.Expr
    order: int
    independent: sympy.Expr | None = None   # the output in the independent coordinates


def _reaction(route, b, at_tail):
    """The through variable of branch ``b`` (an across source or a
    transformer's port) from the Lagrange equation of one of its nodes, or
    None when that node has another reaction."""
    lg = route.graph
    n = b.tail if at_tail else b.head
    if is_ground(n):
        return None
    for o in lg.branches:
        if o.name != b.name and n in (o.tail, o.head) and _is_reaction(o):
            return None
    x = route.node_of[n]
    xd = sympy.diff(x, t)
    E = sympy.diff(partial(route.full_L, xd), t) - partial(route.full_L, x) + \
        partial(route.full_D, xd)
    Q = route.node_forces.get(x, sympy.Integer(0))
    f = (Q - E) if at_tail else (E - Q)
    return f


def _is_reaction(b):
    return b.category == Role.ACROSS_SOURCE or (
        b.port is not None and b.element.law is PortLaw.TRANSFORMER)


def variable_expression(route, name):
    """A variable of the problem (``v_M``, ``x_K``, ``F_b``, ``i_L``, ``theta_K``)
    as an expression in the node coordinates; None where the route has none."""
    lg = route.graph
    X = route.node_of

    def x(n):
        return sympy.Integer(0) if is_ground(n) else X[n]
    for b in lg.branches:
        el = b.element
        r = x(b.tail) - x(b.head)             # the drop's integral, tail to head
        sign = -1 if b.category.is_source else 1
        disp = [f"{b.domain.displacement}_{el.name}"] if b.domain.displacement else []
        if isinstance(el, Passive) and el.law is not None and el.role == Role.T:
            disp.append(f"{el.law_symbol.name}_{el.name}")
        if b.port is None and name in disp:
            return sign * r
        if name == b.across:
            return sign * sympy.diff(r, t)
        if name != b.through:
            continue
        if b.category == Role.THROUGH_SOURCE:
            return route.inputs[el.name]
        if isinstance(el, Passive):
            if el.law is not None:
                arg = r if el.role == Role.T else sympy.diff(r, t)
                return el.law.xreplace({el.law_symbol: arg})
            p, law = el.value, el.info.law
            if el.role == Role.A:
                return p * sympy.diff(r, t, 2)
            rate = 0 if el.role == Role.T else 1
            v = sympy.diff(r, t, rate)
            return p * v if law.parameter_on == "across" else v / p
        if b.port is not None and el.law is PortLaw.GYRATOR:
            p1, p2 = lg.ports(el)
            other = p2 if b.port == 1 else p1
            v = sympy.diff(x(other.tail) - x(other.head), t)
            return v / el.modulus if b.port == 1 else -v / el.modulus
        return _reaction(route, b, True) if _reaction(route, b, True) is not None \
            else _reaction(route, b, False)
    return None


def in_coordinates(route, expr):
    """``expr`` (in the node coordinates) in the independent and prescribed ones."""
    if route.X:
        expr = expr.subs(route.X).doit()
    return sympy.expand(route.rates(expr))


class _Operator:
    """The s-domain reading of expressions linear in the coordinates and inputs."""

    def __init__(self, route):
        self.s = sympy.Symbol("s")
        self.Q = {q: sympy.Dummy(f"Q{j}") for j, q in enumerate(route.q)}
        self.U = {name: sympy.Dummy(f"U_{name}") for name in route.inputs}
        reps = {}
        for q, Qs in self.Q.items():
            for k in range(6, 0, -1):
                reps[sympy.Derivative(q, (t, k))] = self.s**k * Qs
            reps[q] = Qs
        for name, u in route.inputs.items():
            for k in range(6, 0, -1):
                reps[sympy.Derivative(u, (t, k))] = self.s**k * self.U[name]
            reps[u] = self.U[name]
        for name, w in route.prescribed.items():
            for k in range(6, 0, -1):
                reps[sympy.Derivative(w, (t, k))] = self.s**(k - 1) * self.U[name]
            reps[w] = self.U[name] / self.s
        self.reps = reps

    def read(self, expr, problem, what):
        e = sympy.expand(expr.xreplace(self.reps))
        if e.has(t) or e.atoms(sympy.core.function.AppliedUndef):
            raise RouteError(f"the energy method's {what} is not linear in the coordinates "
                             "and the inputs here", file=problem.file)
        return e


def _poly(e, s):
    return sympy.Poly(sympy.expand(e), s)


def _coeffs(p, s):
    p = _poly(p, s)
    return [sympy.factor(c) if c != 0 else sympy.Integer(0)
            for c in reversed(p.all_coeffs())] if not p.is_zero else [sympy.Integer(0)]


def output_odes(route, analysis):
    """Each output's :class:`EnergyODE`, checked against the graph route's
    ODE in ``analysis`` (stored in ``route.outputs``)."""
    problem = route.problem
    op = _Operator(route)
    s = op.s
    qs = route.q
    n = len(qs)
    M = sympy.zeros(n, n)
    N = {name: sympy.zeros(n, 1) for name in route.inputs}
    for i, eq in enumerate(route.equations):
        e = op.read(eq.motion.lhs - eq.motion.rhs, problem, "equation of motion")
        for j, q in enumerate(qs):
            M[i, j] = e.coeff(op.Q[q])
        for name, U in op.U.items():
            N[name][i] = -e.coeff(U)
    delta = sympy.expand(M.det(method="berkowitz")) if n else sympy.Integer(1)
    if delta == 0:
        raise RouteError("the energy method's equations of motion are singular (a coordinate "
                         "no element holds)", file=problem.file)
    route.matrix = (M, N, s)
    numeric = analysis.numeric_elimination is not None
    route.compared_at_values = numeric      # the graph route's ODE has numbers only
    values = problem.substitutions
    for name, out in analysis.outputs.items():
        expr = variable_expression(route, name)
        if expr is None:
            raise RouteError(f"the energy method cannot express the output {name!r} in the "
                             "coordinates", file=problem.file, key="solve.outputs")
        in_q = in_coordinates(route, expr)
        y = op.read(in_q, problem, f"output {name}")
        c = sympy.Matrix([[y.coeff(op.Q[q]) for q in qs]]) if n else sympy.zeros(1, 0)
        tfs = {}
        adj = M.adjugate(method="berkowitz") if n else sympy.zeros(0, 0)
        for u, U in op.U.items():
            d = y.coeff(U)
            num = (c * adj * N[u])[0, 0] if n else sympy.Integer(0)
            tfs[u] = sympy.cancel((num + d * delta) / delta)
        lhs, rhs = _ode_sides(tfs, delta, s)
        ode = out.ode
        g_lhs = sum((c_ * s**k for k, c_ in enumerate(ode.lhs)), sympy.Integer(0))
        g_rhs = {u: sum((c_ * s**k for k, c_ in enumerate(cs)), sympy.Integer(0))
                 for u, cs in ode.rhs.items()}
        e_lhs, e_rhs = lhs, rhs
        if numeric:
            e_lhs = sympy.expand(lhs.xreplace(values))
            e_rhs = {u: sympy.expand(p.xreplace(values)) for u, p in rhs.items()}
        factor = _agreement(problem, name, e_lhs, e_rhs, g_lhs, g_rhs, s)
        route.outputs[name] = EnergyODE(name, sympy.expand(route.rates(expr)),
                                        _coeffs(lhs, s), {u: _coeffs(p, s)
                                                          for u, p in rhs.items()},
                                        factor, sympy.degree(lhs, s), in_q)
    return route.outputs


def _ode_sides(tfs, delta, s):
    """``(lhs, {u: rhs})`` polynomials in s with ``rhs_u / lhs = tfs[u]``, the
    left side the least common denominator (``det M`` when there is no input)."""
    if not tfs:
        lhs = delta
        return sympy.expand(lhs), {}
    dens = [sympy.fraction(tf)[1] for tf in tfs.values()]
    lhs = sympy.lcm_list(dens) if len(dens) > 1 else dens[0]
    lhs = sympy.expand(lhs)
    rhs = {u: sympy.expand(sympy.cancel(tf * lhs)) for u, tf in tfs.items()}
    # clear the parameters' denominators, leading coefficient positive
    top = _poly(lhs, s).LC()
    allc = [c for p in [lhs, *rhs.values()] for c in _poly(p, s).coeffs()]
    den = sympy.lcm_list([sympy.fraction(sympy.together(c))[1] for c in allc])
    k = sympy.cancel(den)
    if sympy.expand(top * k).could_extract_minus_sign():
        k = -k
    lhs = sympy.expand(sympy.cancel(lhs * k))
    rhs = {u: sympy.expand(sympy.cancel(p * k)) for u, p in rhs.items()}
    return lhs, rhs


def _agreement(problem, name, e_lhs, e_rhs, g_lhs, g_rhs, s):
    """The factor ``c`` with energy ODE = c x graph ODE; a VerificationError
    when there is none."""
    factor = sympy.cancel(e_lhs / g_lhs) if g_lhs != 0 else None
    ok = factor is not None and not factor.has(s) and factor != 0
    if ok:
        for u in set(e_rhs) | set(g_rhs):
            diff = sympy.expand(e_rhs.get(u, 0) - factor * g_rhs.get(u, 0))
            if diff != 0 and sympy.cancel(diff) != 0:
                ok = False
                break
    if not ok:
        raise VerificationError(
            f"the energy method and the linear-graph route give different ODEs for {name} "
            "(a bug in one of them: please report it with the problem file)",
            file=problem.file)
    return sympy.factor(factor)


def mechanics_check(route):
    """The equations of motion again by ``sympy.physics.mechanics.LagrangesMethod``
    (each coordinate's generalized force, less ``dD/dq'``, applied at a point
    moving with that coordinate's rate): a sentence when they agree with the
    hand-written ones, else a VerificationError."""
    import sympy.physics.mechanics as me

    qs = route.q
    if not qs:
        return None
    N = me.ReferenceFrame("N")
    O = me.Point("O")
    O.set_vel(N, 0)
    forces = []
    for j, q in enumerate(qs):
        P = O.locatenew(f"P{j}", q * N.x)
        P.set_vel(N, sympy.diff(q, t) * N.x)
        Qj = route.forces[q] - partial(route.D, sympy.diff(q, t))
        forces.append((P, Qj * N.x))
    lm = me.LagrangesMethod(route.L, qs, forcelist=forces, frame=N)
    eoms = lm.form_lagranges_equations()
    for eq, mine in zip(eoms, route.equations):
        diff = sympy.expand(route.rates(eq) - (mine.motion.lhs - mine.motion.rhs))
        if diff != 0 and sympy.simplify(diff) != 0:
            raise VerificationError(
                f"sympy.physics.mechanics's Lagrange equation for {mine.q.func.__name__} "
                "differs from the one written here (a bug: please report it)",
                file=route.problem.file)
    return "sympy.physics.mechanics (LagrangesMethod) gives the same equations of motion"
