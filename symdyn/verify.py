"""Checks every response passes before it is printed.

1. the input-output ODE against the state equations: ``q(s) G(s) = r(s)``
   at a complex point, where ``G = C (sI - A)^{-1} (B + E s) + D + F s``
   (two independent routes from the same graph);
2. the ODE residual of the response at several times;
3. its 0+ values against the conditions carried from 0-;
4. a numeric integration of the state equations (scipy) at several times;
5. the symbolic response, with the values put in, against the numeric one.

A failed check raises :class:`~symdyn.errors.VerificationError`.
"""

from __future__ import annotations

import sympy

from ._lazy import lazy
from .elements import t
from .errors import VerificationError
from .initial import initial_values, numeric_system
from .keyfigures import key_figures
from .ode import evaluate
from .response import derivative_values

np = lazy("numpy")

__all__ = ["verify_output", "probe_values", "RESIDUAL_TOL", "SIMULATION_TOL"]

RESIDUAL_TOL = 1e-9
SIMULATION_TOL = 1e-6


def _check(res, name, passed, value, tol, detail=""):
    res.checks.append({"name": name, "passed": bool(passed), "value": float(value),
                       "tolerance": tol, "detail": detail})
    if not passed:
        raise VerificationError(f"output {res.name}: the {name.replace('_', ' ')} check failed "
                                f"({value:.3g} > {tol:g}) {detail}".rstrip())


def probe_values(symbols):
    """Deterministic, generic positive values for symbols without a value."""
    primes = [sympy.Rational(p, q) for p, q in
              ((13, 7), (17, 11), (19, 5), (23, 13), (29, 17), (31, 19), (37, 23), (41, 9))]
    return {s: primes[i % len(primes)] + i for i, s in enumerate(sorted(symbols, key=str))}


def _transfer_check(analysis, res, subs):
    out = res.analysis
    ss = analysis.state_space
    syms = set()
    for M in (ss.A, ss.B, ss.E, out.output_equation.C, out.output_equation.D,
              out.output_equation.F):
        syms |= M.free_symbols
    ode = out.ode
    system = ode.system
    syms |= set(system.gens[1:])
    vals = dict(subs)
    vals.update(probe_values([s for s in syms if s not in vals]))
    s0 = complex(0.37, 1.13)

    def num(M):
        return np.array(M.xreplace(vals).evalf(20).tolist(), dtype=complex) if M.shape[0] * \
            M.shape[1] else np.zeros(M.shape, dtype=complex)

    A, B, E = num(ss.A), num(ss.B), num(ss.E)
    oe = out.output_equation
    C, D, F = num(oe.C), num(oe.D), num(oe.F)
    n = A.shape[0]
    if n:
        G = C @ np.linalg.solve(s0 * np.eye(n) - A, B + E * s0) + D + F * s0
    else:
        G = D + F * s0
    if out.displacement:
        G = G / s0
    pvals = [complex(sympy.N(vals[g], 20)) for g in system.gens[1:]]
    q = evaluate(system, ode.lhs_poly, s0, pvals)
    worst = 0.0
    for j, u in enumerate(ss.inputs):
        r = evaluate(system, ode.rhs_poly[u], s0, pvals) if ode.rhs_poly.get(u) else 0
        lhs = q * G[0, j]
        scale = max(abs(lhs), abs(r), 1e-300)
        worst = max(worst, abs(lhs - r) / scale)
    _check(res, "transfer_function", worst < 1e-8, worst, 1e-8,
           "(input-output ODE against the state equations)")


def _values_at(expr, times):
    f = expr
    return [complex(f.subs(t, sympy.Float(x, 30)).evalf(30)) for x in times]


def verify_output(analysis, res, subs, numeric_ok):
    """Run the checks on one :class:`~symdyn.solution.OutputSolution`."""
    _transfer_check(analysis, res, subs)
    if not numeric_ok or res.solution is None:
        return
    y = res.response
    res.figures = key_figures(res, analysis.problem.t_end)
    T = res.figures["t_end"]
    times = [T * f for f in (0.05, 0.2, 0.4, 0.6, 0.8, 1.0)]
    lhs = res.ode_lhs
    # 1. ODE residual, with the derivatives in closed form
    n = len(lhs) - 1
    table = derivative_values(y, n, [0.0] + times)
    worst = 0.0
    for x, row in zip(times, table[1:]):
        vals = [complex(sympy.N(c, 30)) * row[k] for k, c in enumerate(lhs) if c != 0]
        g = complex(res.forcing.subs(t, sympy.Float(x, 30)).evalf(30))
        scale = max([abs(v) for v in vals] + [abs(g), 1e-30])
        worst = max(worst, abs(sum(vals) - g) / scale)
    _check(res, "ode_residual", worst < RESIDUAL_TOL, worst, RESIDUAL_TOL)
    # 2. 0+ values
    worst = 0.0
    scale0 = max([abs(complex(v.evalf(30))) for v in res.initial] + [1.0])
    for k, v in enumerate(res.initial):
        got = table[0][k] if k <= n else 0
        worst = max(worst, abs(got - complex(v.evalf(30))) / scale0)
    _check(res, "initial_conditions", worst < RESIDUAL_TOL, worst, RESIDUAL_TOL)
    # 3. numeric simulation of the state equations
    worst = _simulate(analysis, res, subs, times)
    _check(res, "simulation", worst < SIMULATION_TOL, worst, SIMULATION_TOL,
           "(numeric integration of the state equations)")
    # 4. the symbolic response against the numeric one
    if res.response_symbolic is not None:
        ys = res.response_symbolic.xreplace(subs)
        if ys.has(sympy.zoo, sympy.nan, sympy.oo, -sympy.oo):
            worst = float("inf")         # e.g. a formula singular at these values
        else:
            try:
                a, b = _values_at(ys, times), _values_at(y, times)
            except (TypeError, ValueError, ZeroDivisionError):
                a, b = [float("nan")], [0.0]
            scale = max([abs(v) for v in b] + [1e-30])
            worst = max(abs(p - q) for p, q in zip(a, b)) / scale
        if not worst < 1e-8:             # NaN too: never keep an unchecked formula
            res.response_symbolic = None
            res.symbolic = None
            res.note = "the symbolic response did not agree with the numeric one and was dropped"
        else:
            _check(res, "symbolic_response", True, worst, 1e-8)


def _simulate(analysis, res, subs, times):
    from scipy.integrate import solve_ivp   # imported here: scipy is slow to import

    ns = numeric_system(analysis, res.analysis, subs)
    _, _, x0p = initial_values(ns, 1)
    n = len(ns.states)
    m = len(ns.inputs)
    if n == 0:
        return 0.0

    def fl(M):
        return np.array(M.evalf(20).tolist(), dtype=float) if M.shape[0] * M.shape[1] else \
            np.zeros(M.shape)

    A, B, E, C, D, F = (fl(M) for M in (ns.A, ns.B, ns.E, ns.C, ns.D, ns.F))
    ufun = [sympy.lambdify(t, u, "numpy") for u in ns.u]
    dufun = [sympy.lambdify(t, sympy.diff(u, t), "numpy") for u in ns.u]

    def uvec(x, funcs):
        return np.array([float(np.real(f(x))) * np.ones(()) for f in funcs]) if m else \
            np.zeros(0)

    K = A @ E + B
    z0 = fl(x0p).reshape(-1) - (E @ uvec(0.0, ufun) if m else 0)

    def rhs(x, z):
        return A @ z + (K @ uvec(x, ufun) if m else 0)

    sol = solve_ivp(rhs, (0.0, float(times[-1])), z0, method="LSODA", t_eval=[float(x) for x in
                    times], rtol=1e-11, atol=1e-13 * max(1.0, float(np.max(np.abs(z0)))))
    if not sol.success:
        raise VerificationError(f"output {res.name}: the numeric simulation failed: "
                                f"{sol.message}")
    sim = []
    for i, x in enumerate(sol.t):
        xs = sol.y[:, i] + (E @ uvec(x, ufun) if m else 0)
        yv = (C @ xs)[0] + ((D @ uvec(x, ufun))[0] + (F @ uvec(x, dufun))[0] if m else 0)
        sim.append(yv)
    an = [v.real for v in _values_at(res.response, times)]
    scale = max([abs(v) for v in an] + [abs(complex(v.evalf(20))) for v in res.initial] + [1e-12])
    return max(abs(a - b) for a, b in zip(an, sim)) / scale
