"""Operating points: the equilibria f(x*, u*) = 0, each with its stability.

The inputs are held at their operating values (``[operating_point]``, else
their values at 0-). sympy solves f = 0 where it can (bounded in time); the
solutions are kept real, one per period for a periodic law (a pendulum's
down and up), and each is classified by the eigenvalues of the Jacobian.
Where sympy finds none, a numeric root from the state at 0- is tried and
said so, with its residual.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy

from .equations import as_expr

from ..errors import ProblemError
from ..solution.timebound import time_bound

__all__ = ["OperatingPoint", "operating_values", "equilibria", "stability", "jacobians"]

#: seconds sympy may spend on the equilibria before the numeric route
SYMBOLIC_SECONDS = 10


class _TooLong(BaseException):
    """sympy's equilibria took longer than :data:`SYMBOLIC_SECONDS`."""


@dataclass(frozen=True)
class OperatingPoint:
    """An equilibrium: ``values`` {state symbol: value}, ``inputs`` {source: value},
    ``eigenvalues`` of the Jacobian there, ``stable`` (True, False, or None when
    the linearization cannot tell), ``how`` ("symbolic" | "numeric"), ``residual``."""

    values: dict
    inputs: dict
    eigenvalues: tuple
    stable: bool | None
    how: str = "symbolic"
    residual: float = 0.0

    @property
    def stability(self):
        return {True: "stable", False: "unstable", None: "not decided by the linearization"
                }[self.stable]


def operating_values(model):
    """{input symbol: value} of the inputs at the operating point (values put in)."""
    op = model.problem.operating_point
    out = {}
    for name, s in model.inputs.items():
        src = model.problem.element(name)
        value = op.get(name, src.input.value_before())
        out[s] = model.substituted(as_expr(value))
    return out


def jacobians(model, at):
    """A = df/dx and B = df/du at the point ``at`` (a substitution dict), as
    sympy matrices with the values put in."""
    xs, us = model.states, list(model.inputs.values())
    f = sympy.Matrix([model.substituted(model.f[x]) for x in xs])
    A = f.jacobian(xs).xreplace(at) if xs else sympy.zeros(0, 0)
    B = f.jacobian(us).xreplace(at) if us else sympy.zeros(len(xs), 0)
    return A, B


def stability(A):
    """(eigenvalues as complex numbers, stable: True | False | None)."""
    if A.shape[0] == 0:
        return (), True
    import numpy as np
    entries = [complex(e) if e.is_number else complex("nan") for e in A.evalf()]
    if not all(np.isfinite(entries)) or any(abs(e.imag) > 1e-12 for e in entries):
        return (), None                  # a slope that is infinite there (sqrt at 0)
    eig = tuple(complex(e) for e in np.linalg.eigvals(
        np.array([e.real for e in entries]).reshape(A.shape)))
    re = [e.real for e in eig]
    scale = max([abs(e) for e in eig] + [1.0])
    if max(re) > 1e-9 * scale:
        return eig, False
    if all(r < -1e-9 * scale for r in re):
        return eig, True
    return eig, None


def equilibria(model, linear_states=()):
    """Every equilibrium of the model at its operating inputs (at most one per
    period of a periodic law), in order of distance from the state at 0-.

    Integrals added for outputs (``x_M``) and friction are left out: they are
    free at rest (any displacement is an equilibrium of x' = v) and set by
    the state at 0-."""
    u = operating_values(model)
    free = [x for x in model.states if x not in model.integrals]
    eqs = [sympy.expand(model.substituted(model.f[x]).xreplace(u)) for x in free]
    for fr in model.frictions:           # at rest friction holds what it must (|phi| <= F_s)
        eqs = [e.xreplace({fr.phi: 0}) for e in eqs]
    if model.frictions:
        # and the body is at rest: each friction's velocity drop 0 (a body held by friction
        # alone has v' = 0, that is 0 = 0, at rest: it is the rest that says v = 0)
        rest = [sympy.expand(model.substituted(sum((c * x for x, c in fr.drop.items()),
                                                   sympy.Integer(0))))
                for fr in model.frictions]
        eqs = [e for e in eqs if e != 0] + [r for r in rest if r != 0 and r not in eqs]
    if model.problem.values is None or any(e.free_symbols - set(free) for e in eqs):
        missing = sorted({str(s) for e in eqs for s in e.free_symbols} - {x.name for x in free})
        raise ProblemError("the operating point needs the values of " + ", ".join(missing),
                           file=model.problem.file, key="parameters")
    found = _symbolic(eqs, free)
    how = "symbolic"
    if found is None:
        found = _numeric(model, eqs, free)
        how = "numeric"
    if not found:
        raise ProblemError("the system has no equilibrium at its operating inputs: "
                           f"{_no_solution(eqs, free)}", file=model.problem.file,
                           key="operating_point")
    x0 = {x: float(model.substituted(model.before[x]))
          for x in free}
    found.sort(key=lambda sol: sum((float(sol[x]) - x0[x]) ** 2 for x in free))
    out = []
    for sol in found:
        at = dict(u)
        at.update(sol)
        for x in model.integrals:
            at[x] = model.before[x]
        for fr in model.frictions:
            at[fr.phi] = 0
        A, _ = jacobians(model, at)
        eig, stable = stability(A.extract([model.states.index(x) for x in free],
                                          [model.states.index(x) for x in free]))
        residual = max([abs(float(e.xreplace(sol))) for e in eqs] + [0.0])
        out.append(OperatingPoint({x: sol[x] for x in free}, {k.name: v for k, v in u.items()},
                                  eig, None if model.frictions else stable, how, residual))
    return out


def _symbolic(eqs, xs):
    """All real solutions within one period, or None when sympy gives none in time."""
    if not eqs:
        return [{}]
    try:
        with time_bound(SYMBOLIC_SECONDS, _TooLong):
            sols = sympy.solve(eqs, xs, dict=True)
    except (_TooLong, Exception):        # timed out, or sympy could not
        return None
    if not sols:
        return []                        # sympy's word: no solution
    real = []
    for s in sols:
        if set(s) != set(xs):
            return None                  # a family of equilibria: numeric below
        vals = {x: sympy.nsimplify(v) if v.is_number else v for x, v in s.items()}
        if all(v.is_number and abs(sympy.im(sympy.N(v))) < 1e-12 for v in vals.values()):
            real.append({x: sympy.re(v) for x, v in vals.items()})
    if not real and sols:
        return []
    return real or None


def _numeric(model, eqs, xs):
    import numpy as np
    from scipy.optimize import root

    fn = sympy.lambdify(xs, eqs, "numpy")
    start = np.array([float(model.substituted(model.before[x]))
                      for x in xs], dtype=float)
    def rates(z):
        r = np.array(fn(*z), dtype=float).reshape(-1)
        return np.concatenate([r, np.zeros(max(len(xs) - len(r), 0))])

    def residual(z):
        return float(np.max(np.abs(rates(z)))) if xs else 0.0
    # a root is a root whatever the solver's flag says (hybr may call a step that lands
    # on it "not making good progress"); Levenberg-Marquardt where the Jacobian is
    # singular (a continuum of equilibria: a loop of T-types)
    square = len(eqs) == len(xs)
    z = root(rates, start + 1e-3, method="hybr" if square else "lm", tol=1e-12).x
    if not residual(z) <= 1e-8:
        z = root(rates, start + 1e-3, method="lm", tol=1e-12).x
    resid = residual(z)
    if not np.all(np.isfinite(z)) or not resid <= 1e-8:
        raise ProblemError("the numeric solver found no equilibrium from the state at 0- "
                           f"(residual {resid:.3g}): give [operating_point] inputs or [initial] "
                           "values near one", file=model.problem.file, key="operating_point")
    return [{x: sympy.Float(v) for x, v in zip(xs, z)}]


def _no_solution(eqs, xs):
    for x, e in zip(xs, eqs):
        try:
            if not sympy.solve(e, x):
                return f"the equation {x}' = 0, that is {e} = 0, has no solution"
        except Exception:
            continue
    return "the equations f(x) = 0 have no common solution"
