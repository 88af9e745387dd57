"""The energy method on a nonlinear problem, checked against the state equations.

Takes a nonlinear problem's :class:`~symdyn.derivation.methods.energy.EnergyRoute`
(Lagrange's equations with a nonlinear spring's potential, a pendulum's
``V = m g l (1 - cos theta)``) and its :class:`~.equations.NonlinearModel`:
every state variable of the model is an expression in the coordinates and
their rates (``Omega_J = d theta_1/dt``, ``theta_K = theta_1``); its rate,
with the highest derivatives taken from the equations of motion, must be the
model's ``f`` at those expressions.
"""

from __future__ import annotations

import random

import sympy

from ..derivation.methods.lagrange import in_coordinates, mechanics_check, variable_expression
from ..derivation.methods.energy import energy_route
from ..errors import VerificationError
from ..model.elements import t

__all__ = ["energy_for_nonlinear", "state_agreement"]


def _highest(route):
    """``{Derivative: Dummy}``: each coordinate's highest derivative in the
    equations of motion."""
    out = {}
    for q in route.q:
        k = 0
        for eq in route.equations:
            for d in eq.motion.lhs.atoms(sympy.Derivative):
                if d.expr == q:
                    k = max(k, sum(c for _, c in d.variable_count))
        if k:
            out[sympy.Derivative(q, (t, k))] = sympy.Dummy(f"d{k}_{q.func.__name__}")
    return out


def _zero(expr):
    """True when ``expr`` (in the coordinates, their derivatives and the
    parameters) vanishes: expanded, else at random points (a Piecewise or a
    trigonometric identity that expansion leaves)."""
    expr = sympy.expand(expr)
    if expr == 0:
        return True
    reps = {d: sympy.Dummy() for d in expr.atoms(sympy.Derivative)}
    reps.update({f: sympy.Dummy() for f in expr.atoms(sympy.core.function.AppliedUndef)})
    e = expr.xreplace(reps)
    names = sorted(e.free_symbols - {t}, key=sympy.default_sort_key)
    rng = random.Random(7)
    for _ in range(6):
        vals = {x: sympy.Float(rng.uniform(0.3, 1.7) * rng.choice((-1, 1))) for x in names}
        if abs(complex(sympy.N(e.xreplace(vals)))) > 1e-9:
            return False
    return True


def state_agreement(route, model):
    """A sentence when every state equation of ``model`` follows from the
    route's equations of motion; a VerificationError otherwise."""
    high = _highest(route)
    eqs = [(eq.motion.lhs - eq.motion.rhs).xreplace(high) for eq in route.equations]
    sol = sympy.solve(eqs, list(high.values()), dict=True) if high else [{}]
    if not sol:
        raise VerificationError("the energy method's equations of motion cannot be solved "
                                "for the highest derivatives", file=route.problem.file)
    sol = sol[0]
    back = {d: sol.get(dummy, dummy) for d, dummy in high.items()}
    phi = {}
    for x in model.states:
        e = variable_expression(route, x.name)
        if e is None:
            raise VerificationError(f"the energy method has no expression for the state {x.name}",
                                    file=route.problem.file)
        phi[x] = in_coordinates(route, e)
    reps = dict(phi)
    for name, sym in model.inputs.items():
        reps[sym] = route.inputs[name]
    for x in model.states:
        rate = sympy.diff(phi[x], t)
        for d in sorted(back, key=lambda d: -sum(c for _, c in d.variable_count)):
            rate = rate.subs(d, back[d])
        rate = route.rates(rate)
        want = model.f[x].xreplace(reps)
        if not _zero(rate - want):
            raise VerificationError(
                f"the energy method and the nonlinear state equations disagree on {x.name}' "
                "(a bug in one of them: please report it with the problem file)",
                file=route.problem.file)
    return ("the state equations of the normal tree follow from these equations of motion "
            "(each state's rate checked symbolically)")


def energy_for_nonlinear(problem, model):
    """The :class:`~symdyn.derivation.methods.energy.EnergyRoute` of a nonlinear problem,
    checked against its state equations (``route.agreement``)."""
    route = energy_route(problem, model.graph)
    route.mechanics = mechanics_check(route)
    route.agreement = state_agreement(route, model)
    return route
