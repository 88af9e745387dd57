"""A nonlinear problem solved: state equations, operating points, linearization,
the linear pipeline on the linear model, and the simulation beside it.

:func:`solve` is the package's one entry: a linear problem goes to the linear
stages unchanged, a nonlinear one through this stage.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import sympy

from ..solution.solve import solve as solve_linear
from .closedforms import closed_form
from .equations import as_expr, nonlinear_model
from .linearize import linearize
from .operating import equilibria
from .simulate import simulate

__all__ = ["NonlinearSolution", "solve", "solve_nonlinear"]

#: the simulated span when nothing sets it, and the most it may be
DEFAULT_T_END = 10.0
MAX_T_END = 1e6


@dataclass
class NonlinearSolution:
    """Everything the sheet and the JSON result of a nonlinear problem show.

    ``point`` is the operating point linearized about (one of ``equilibria``);
    ``linearization`` its Jacobians and linear problem; ``linear`` the linear
    stages' :class:`~symdyn.solution.solve.Solution` of that problem (None when
    the law is not differentiable there: ``linearization.why``);
    ``simulation`` the nonlinear response; ``differences`` each output's
    largest |simulated - linearized| over the plotted time."""

    problem: object
    model: object
    equilibria: list
    point: object
    linearization: object
    linear: object
    simulation: object
    t_end: float
    differences: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)
    #: the textbook closed form (:mod:`.closedforms`) or None, and per output its
    #: largest difference from the simulation (the cross-check)
    closed: object = None
    closed_differences: dict = field(default_factory=dict)
    #: the energy method's route (``method="energy"``), checked against the state equations
    energy: object = None

    nonlinear = True

    @property
    def outputs(self):
        return self.linear.outputs if self.linear is not None else {}

    def linearized(self, output, times):
        """y* + δy(t) of the linear model at ``times`` (None without one)."""
        if self.linear is None or output not in self.linear.outputs:
            return None
        res = self.linear.outputs[output]
        if res.response is None:
            return None
        from ..model.elements import t
        y_star = float(self.linearization.y_star[output])
        fn = sympy.lambdify(t, res.response, "math")
        return [y_star + float(fn(tt)) for tt in times]


def solve(problem, **options):
    """Solve any problem: the linear stages for a linear one, this stage for a
    nonlinear one (its ``options`` are the linear solve's, for the linear model)."""
    if getattr(problem, "nonlinear", False):
        return solve_nonlinear(problem, **options)
    return solve_linear(problem, **options)


def _t_end(problem, eigenvalues):
    if problem.t_end is not None:
        return float(problem.t_end.xreplace(problem.substitutions))
    decay = [-e.real for e in eigenvalues if e.real < -1e-12]
    osc = [abs(e.imag) for e in eigenvalues if abs(e.imag) > 1e-12]
    spans = []
    if decay:
        spans.append(5.0 / min(decay))
    if osc:
        spans.append(4 * 2 * math.pi / min(osc))
    span = min(spans) if decay else (max(spans) if spans else DEFAULT_T_END)
    if decay and osc:
        span = min(5.0 / min(decay), max(4 * 2 * math.pi / min(osc), 1.0))
    return float(min(max(span, 1e-9), MAX_T_END))


def solve_nonlinear(problem, **options):
    """The :class:`NonlinearSolution` of a nonlinear problem (``method="energy"``:
    with the energy method's equations of motion, checked against the state
    equations)."""
    method = options.pop("method", None)
    model = nonlinear_model(problem)
    route = None
    if method == "energy":
        from .energymatch import energy_for_nonlinear
        route = energy_for_nonlinear(problem, model)
    points = equilibria(model)
    notes = []
    point = points[0]
    at_rest = all(abs(float(model.substituted(model.before[x])) - float(v)) <= 1e-9 * max(1.0, abs(float(v)))
        for x, v in point.values.items())
    lin = linearize(model, point)
    if not at_rest and lin.why is None:
        notes.append("the state at 0- is no equilibrium: the model is linearized about the "
                     "equilibrium nearest to it")
    for name in lin.opened:
        notes.append(f"the slope of the law of {name} is 0 at the operating point: in the "
                     f"linear incremental problem {name} carries no through variable (an open "
                     "circuit) and is left out")
    linear = None
    if lin.problem is not None:
        linear = solve_linear(lin.problem)
    eig = point.eigenvalues
    closed = closed_form(model)
    t_end = _t_end(problem, eig)
    if problem.t_end is None and closed is not None and closed.stop:
        t_end = 1.25 * closed.stop            # past the stop the closed form names
    sim = simulate(model, t_end)
    sol = NonlinearSolution(problem, model, points, point, lin, linear, sim, t_end, {}, notes)
    sol.energy = route
    for out in problem.outputs:
        approx = sol.linearized(out, sim.t)
        if approx is not None:
            sol.differences[out] = max(abs(a - b) for a, b in zip(approx, sim.y[out]))
    sol.closed = closed
    if sol.closed is not None:
        for out in problem.outputs:
            exact = sol.closed.at(out, sim.t)
            if exact is None:
                continue
            pairs = [(a, b) for a, b in zip(exact, sim.y[out]) if a is not None]
            if pairs:
                sol.closed_differences[out] = max(abs(a - b) for a, b in pairs)
        scale = max([abs(v) for y in sim.y.values() for v in y] + [1.0])
        worst = max(sol.closed_differences.values(), default=0.0)
        if worst > 1e-5 * scale:
            raise AssertionError(f"the closed form and the simulation differ by {worst:.3g}: "
                                 "one of them is wrong")
    return sol
