"""The state at t = 0- of a nonlinear model, by the rules of docs/problem-file.md.

The same rules as the linear route's (symdyn/solution/prestate.py), on the
nonlinear states:

* a value given in ``[initial]`` holds at 0- (rule 2);
* with a displacement given (``x_M``, ``theta_J``, ``x_K``), displacements
  are measured from the unstretched configuration (rule 4): the nodes take
  the given displacements, a node with a mass, damper or source that nothing
  fixes stays at 0; then every spring's deflection is its nodes' drop, and a
  linear spring's force (its state) K times that, a nonlinear spring's
  deflection (its state) that drop itself, a mass's displacement its node's;
* a state that neither fixes starts in the steady state of the inputs before
  t = 0 (rule 3): at rest when they are all zero, else the equilibrium of the
  state equations under them (the free states' rates zero, the fixed states
  held), the one nearest rest. With dry friction the body is taken at rest.
"""

from __future__ import annotations

import sympy

from ..errors import ProblemError
from ..model.domains import Role
from ..solution.prestate import (_displacement_branches, _mechanical_nodes, _nearest,
                                 _report_conflict, _solve_affine)
from ..solution.timebound import time_bound

__all__ = ["state_before"]

#: seconds sympy may spend on the steady state before t = 0 before the numeric route
SECONDS = 10


class _TooLong(BaseException):
    """sympy's steady state took longer than :data:`SECONDS`."""


def as_expr(x):
    """A number or sympy object as a sympy expression (equations.as_expr's rule; that
    module imports this one)."""
    if isinstance(x, sympy.Basic):
        return x
    return sympy.Integer(x) if isinstance(x, int) else sympy.Float(x)


def _geometry(model):
    """{state symbol: its value at 0-} for the states the node displacements fix
    (rule 4), or {} when no displacement is given (measured from 0-)."""
    problem, lg = model.problem, model.graph
    given = dict(problem.initial)
    disp = _displacement_branches(lg)
    if not any(k in disp for k in given):
        return {}
    nodes, held = _mechanical_nodes(lg)
    X = {n: sympy.Dummy(f"X_{n}") for n in nodes}
    unknowns = [X[n] for n in nodes]

    def drop(b):
        return X.get(b.tail, 0) - X.get(b.head, 0)

    hard = []
    for var, val in given.items():
        if var in disp:
            b = disp[var]
            hard.append((var, b.sign * drop(b) - val))
    for b in lg.branches:             # a linear spring's force given: K times its deflection
        el = b.element
        if b.category == Role.T and b.domain.displacement and el.law is None \
                and b.through in given:
            hard.append((b.through, el.value * drop(b) - given[b.through]))
    family = _solve_affine([e for _, e in hard], unknowns)
    if family is None and problem.substitutions:
        # values that hold only with the parameters' values (x_M = 1, F_K = 4 with K = 4)
        hard = [(var, e.xreplace(problem.substitutions)) for var, e in hard]
        family = _solve_affine([e for _, e in hard], unknowns)
    if family is None:
        _report_conflict(problem, hard, [], unknowns)
    zp, N = family
    index = {u: i for i, u in enumerate(unknowns)}
    first = {index[X[n]]: sympy.Integer(0) for n in nodes if n in held}
    second = {index[X[n]]: sympy.Integer(0) for n in nodes}
    z = _nearest(zp, N, [first, second])
    at = {X[n]: z[index[X[n]]] for n in nodes}
    by_name = {s.name: s for s in model.states}
    out = {}
    for var, b in disp.items():       # displacements that are states: x_M, x_K (a law)
        if var in by_name:
            out[by_name[var]] = sympy.expand((b.sign * drop(b)).xreplace(at))
    for b in lg.branches:             # a linear spring's state: its force
        el = b.element
        if b.category == Role.T and b.domain.displacement and el.law is None \
                and b.through in by_name:
            out[by_name[b.through]] = sympy.expand((el.value * drop(b)).xreplace(at))
    return out


def state_before(model):
    """{state symbol: value at 0-} of a :class:`NonlinearModel` (values in symbols
    where the rules give them so, else numbers).

    Raises
    ------
    ProblemError
        when the ``[initial]`` values cannot all hold, or when the constant inputs
        hold no steady state for the storage they would fix.
    """
    problem = model.problem
    given = dict(problem.initial)
    fixed = _geometry(model)
    for x in model.states:
        if x not in fixed and (x.name in given or x in model.integrals):
            fixed[x] = as_expr(given.get(x.name, 0))
    free = [x for x in model.states if x not in fixed]
    before = {}
    for name, s in model.inputs.items():       # as the simulation has them before t = 0
        before[s] = as_expr(problem.operating_point.get(name, 0)) + as_expr(
            problem.element(name).input.value_before())
    values = dict(fixed)
    if free and any(v != 0 for v in before.values()) and not model.frictions:
        values.update(_steady(model, free, fixed, before))
    for x in free:
        values.setdefault(x, sympy.Integer(0))
    return values


def _steady(model, free, fixed, before):
    """The free states in the steady state of the inputs before t = 0: every rate zero,
    the equilibrium nearest rest (as the linear route has it, the given values apart:
    they hold over it)."""
    problem = model.problem
    xs = [x for x in model.states if x not in model.integrals]
    eqs = [sympy.expand(model.substituted(model.f[x].xreplace(before))) for x in xs]
    eqs = [e for e in eqs if e != 0]
    found = None
    try:
        with time_bound(SECONDS, _TooLong):
            sols = sympy.solve(eqs, xs, dict=True) if eqs else [{x: sympy.Integer(0) for x in xs}]
        found = [s for s in sols if set(s) == set(xs) and all(
            v.is_number and abs(sympy.im(sympy.N(v))) < 1e-12 for v in s.values())]
    except (_TooLong, Exception):
        found = None
    if found:
        best = min(found, key=lambda s: sum(float(sympy.re(sympy.N(v))) ** 2
                                            for v in s.values()))
        return {x: sympy.nsimplify(sympy.re(best[x])) for x in free}
    import numpy as np
    from scipy.optimize import root
    fn = sympy.lambdify(xs, eqs, "numpy")

    def rates(z):
        r = np.array(fn(*z), dtype=float).reshape(-1)
        return np.concatenate([r, np.zeros(max(len(xs) - len(r), 0))])
    try:
        z = root(rates, np.zeros(len(xs)) + 1e-3, method="lm", tol=1e-12).x
        ok = bool(np.all(np.isfinite(z)) and float(np.max(np.abs(rates(z)), initial=0.0)) <= 1e-8)
    except (TypeError, ValueError, ZeroDivisionError, FloatingPointError):
        ok = False
    if not ok:
        names = ", ".join(s.name for s, v in before.items() if v != 0)
        raise ProblemError(
            f"the constant inputs ({names}) hold no steady state before t = 0, so the value "
            f"of {free[0].name} at 0- does not follow: give it in [initial]",
            file=problem.file, key="initial", hint=f"[initial] {free[0].name} = ...")
    return {x: sympy.Float(v) for x, v in zip(xs, z) if x in free}
