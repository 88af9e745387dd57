"""Checks every response passes before it is printed.

1. the input-output ODE against the state equations: ``q(s) G(s) = r(s)``
   at a complex point, where ``G = C (sI - A)^{-1} (B + E s) + D + F s``
   (two independent routes from the same graph);
2. the ODE residual of the response at several times;
3. its 0+ values against the conditions carried from 0-;
4. the state equations solved numerically at several times: exponential-
   polynomial inputs as the output of a linear exosystem, the joint system by
   its matrix exponential; any other input by the convolution of the state
   equations, ``x(t) = e^{At} x(0+) + integral_0^t e^{A(t-tau)} (B u + E u')
   dtau``, by Gauss-Legendre quadrature;
5. the symbolic response, with the values put in, against the numeric one.

A failed check raises :class:`~symdyn.errors.VerificationError`.
"""

from __future__ import annotations

import math
from fractions import Fraction

import sympy
from sympy.core.function import AppliedUndef

from ..lazyimport import lazy
from ..errors import SolveError, VerificationError
from ..model.domains import Role
from ..model.elements import t
from .exppoly import _NotFast, at_zero_plus, exp_poly_ode_table, is_exp_poly
from .initial import as_array, initial_values, numeric_system
from .keyfigures import response_span
from .roots import fit_digits
from ..derivation.specialise import evaluate
from .prestate import column
from .initial import impulsive_from_ode, is_zero
from .records import Check
from .response import derivative_values, numeric_exp_terms

np = lazy("numpy")

__all__ = ["verify_output", "probe_values", "RESIDUAL_TOL", "SIMULATION_TOL"]

RESIDUAL_TOL = 1e-9
SIMULATION_TOL = 1e-6


def _check(res, name, passed, value, tol, detail=""):
    """A :class:`~symdyn.solution.records.Check`; a failed one raises."""
    if not passed:
        raise VerificationError(f"output {res.name}: the {name.replace('_', ' ')} check failed "
                                f"({value:.3g} > {tol:g}) {detail}".rstrip())
    return Check(name=name, passed=True, value=float(value), tolerance=tol, detail=detail)


def _impulsive_check(analysis, ps, res, subs, numeric_ok):
    """The distribution part at t = 0 from the state equations against the
    one from the ODE by the Laplace transform (exact; None when both are 0)."""
    numeric = numeric_ok and res.solution is not None
    given = res.impulsive if numeric else res.impulsive_symbolic
    if given is None or not res.ode_lhs:
        return None
    ns = numeric_system(analysis, ps, res.analysis, subs if numeric else {})
    other = impulsive_from_ode(res.ode_lhs, res.ode_rhs, ns)
    if given == 0 and other == 0:
        return None
    wrong = not is_zero(given - other)
    if numeric and res.impulsive_symbolic is not None:
        wrong = wrong or not is_zero(res.impulsive_symbolic.xreplace(subs) - given)
    return _check(res, "impulsive_part", not wrong, 1.0 if wrong else 0.0, 0,
                  "(the impulses at t = 0 from the state equations, against the ODE's "
                  "Laplace transform)")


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
        out = np.zeros(M.shape, dtype=complex)
        for (i, j), e in M.todok().items():       # the nonzero entries only
            out[i, j] = _complex(e.xreplace(vals))
        return out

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
    exact = bool(analysis.numeric_elimination) and not system.gens[1:]    # s alone
    q = _exact_at(ode.lhs_poly) if exact else evaluate(system, ode.lhs_poly, s0, pvals)
    worst = 0.0
    for j, u in enumerate(ss.inputs):
        if exact:
            # r / q exactly, against G: in floats the terms of an order-199
            # ODE cancel past the tolerance, and q may pass 1e308
            lhs = G[0, j]
            r = _ratio(_exact_at(ode.rhs_poly[u]), q) if ode.rhs_poly.get(u) else 0
        else:
            r = evaluate(system, ode.rhs_poly[u], s0, pvals) if ode.rhs_poly.get(u) else 0
            lhs = q * G[0, j]
        scale = max(abs(lhs), abs(r), 1e-300)
        worst = max(worst, abs(lhs - r) / scale)
    return _check(res, "transfer_function", worst < 1e-8, worst, 1e-8,
           "(input-output ODE against the state equations)")


def _exact_at(p):
    """``(re, im)``: p(0.37 + 1.13 j) of a polynomial in s alone, exactly
    (Fractions; Horner's rule)."""
    to = p.ring.domain.to_sympy
    coeffs = {m[0]: to(c) for m, c in p.iterterms()}
    re, im = Fraction(0), Fraction(0)
    x, y = Fraction(37, 100), Fraction(113, 100)
    for k in range(max(coeffs, default=0), -1, -1):
        c = coeffs.get(k, 0)
        c = Fraction(int(sympy.numer(c)), int(sympy.denom(c))) if c else 0
        re, im = re * x - im * y + c, re * y + im * x
    return re, im


def _ratio(a, b):
    """a / b of two exact complex numbers ``(re, im)``, rounded to a complex."""
    den = b[0] * b[0] + b[1] * b[1]
    return complex(float((a[0] * b[0] + a[1] * b[1]) / den),
                   float((a[1] * b[0] - a[0] * b[1]) / den))


def _complex(e):
    """A number as a complex float: a rational exactly rounded, anything else
    from 20 digits."""
    if e.is_Rational:
        return complex(float(e))
    return complex(sympy.N(e, 20))


def _prestate_check(analysis, ps, res, subs):
    """The state at 0- satisfies every elemental, two-port, continuity and
    compatibility equation (derivatives from the state equations, inputs
    constant before t = 0), every ``[initial]`` value, and, with
    displacements measured from the unstretched configuration, every
    spring's law ``F = K x`` and every mechanical transformer's ``x2 = n x1``."""
    ss = analysis.state_space
    lg, se, problem = analysis.graph, analysis.equations, analysis.problem
    x = column([ps.values[v] for v in ss.states])
    u0 = column([ps.inputs_before[u] for u in ss.inputs])
    dx = ss.A * x + (ss.B * u0 if ss.inputs else sympy.zeros(len(ss.states), 1))
    value, rate = {}, {}
    for name, fn in se.functions.items():
        if name in ps.inputs_before:
            value[fn], rate[fn] = ps.inputs_before[name], sympy.Integer(0)
            continue
        oe = ss.output(name, se.variable_form(lg, name))
        value[fn] = ps.value(analysis, name)
        rate[fn] = (oe.C * dx)[0] if ss.states else sympy.Integer(0)
    residuals = []
    for eq in se.equations:
        expr = eq.eq.lhs - eq.eq.rhs
        # every derivative by its rate (xreplace: one pass, not replace's
        # matching of every node)
        expr = expr.xreplace({d: rate[d.expr] for d in expr.atoms(sympy.Derivative)})
        # the sizes of the values the equation holds (its functions of t, read once)
        held = eq.eq.atoms(AppliedUndef)
        residuals.append((f"equation ({eq.number})", expr.xreplace(value),
                          [value[f] for f in held if f in value]))
    for var, val in problem.initial.items():
        got = ps.values[var] if var in ps.values else ps.value(analysis, var)
        residuals.append((f"[initial] {var}", got - val, [val]))
    if ps.measured_from == "unstretched":
        for b in lg.branches:
            d = b.domain.displacement
            if b.category == Role.T and d:
                f = ps.value(analysis, b.through)
                kx = b.element.value * ps.values[f"{d}_{b.element.name}"]
                residuals.append((f"the law of spring {b.element.name}", f - kx, [f, kx]))
    syms = set()
    for _, r, parts in residuals:
        syms |= r.free_symbols
        for q in parts:
            syms |= getattr(q, "free_symbols", set())
    vals = dict(subs)
    vals.update(probe_values([q for q in syms if q not in vals]))
    worst, where = 0.0, ""
    for what, r, parts in residuals:
        err = abs(_complex(r.xreplace(vals)))
        size = max([abs(_complex((sympy.Integer(0) + p).xreplace(vals))) for p in parts] + [1.0])
        if err / size > worst:
            worst, where = err / size, what
    return _check(res, "state_at_0-", worst < RESIDUAL_TOL, worst, RESIDUAL_TOL,
           f"(the state at 0- against {where or 'the equations'})")


def verify_output(analysis, ps, res, subs, numeric_ok, prestate_check=None):
    """The checks of one :class:`~symdyn.solution.solve.OutputSolution`.

    Returns ``(checks, symbolic_agrees)``: the :class:`Check` records passed
    (a failed check raises :class:`~symdyn.errors.VerificationError`), and
    whether the symbolic response, with the values put in, agrees with the
    numeric one (False: the caller drops it). ``prestate_check``: the check
    of the state at 0- made for another output of the same problem. Nothing is changed on ``res``;
    the check times come from the roots and the forcing, not from a plot.
    """
    checks = [prestate_check or _prestate_check(analysis, ps, res, subs),
              _transfer_check(analysis, res, subs)]
    imp = _impulsive_check(analysis, ps, res, subs, numeric_ok)
    if imp is not None:
        checks.append(imp)
    if not numeric_ok or res.solution is None:
        return checks, True
    y = res.response
    T = response_span(res.solution.roots, res.forcing)
    times = [T * f for f in (0.05, 0.2, 0.4, 0.6, 0.8, 1.0)]
    lhs = res.ode_lhs
    # 1. ODE residual, with the derivatives in closed form
    n = len(lhs) - 1
    fast = _high_order_table(y, lhs, times)
    table = fast[0] if fast else derivative_values(y, n, [0.0] + times,
                                                   fit_digits(n) if n > 20 else 30)
    worst = 0.0
    for i, (x, row) in enumerate(zip(times, table[1:])):
        g = complex(res.forcing.subs(t, sympy.Float(x, 30)).evalf(30))
        if fast:
            side, scale = fast[1][i], max(fast[2][i], abs(g), 1e-30)
        else:
            vals = [complex(sympy.N(c, 30)) * row[k] for k, c in enumerate(lhs) if c != 0]
            side, scale = sum(vals), max([abs(v) for v in vals] + [abs(g), 1e-30])
        worst = max(worst, abs(side - g) / scale)
    checks.append(_check(res, "ode_residual", worst < RESIDUAL_TOL, worst, RESIDUAL_TOL))
    # 2. 0+ values
    worst = 0.0
    scale0 = max([abs(complex(v.evalf(30))) for v in res.initial] + [1.0])
    for k, v in enumerate(res.initial):
        got = table[0][k] if k <= n else 0
        worst = max(worst, abs(got - complex(v.evalf(30))) / scale0)
    checks.append(_check(res, "initial_conditions", worst < RESIDUAL_TOL, worst, RESIDUAL_TOL))
    # 3. the state equations solved numerically (matrix exponential)
    worst = _simulate(analysis, ps, res, subs, times, [row[0] for row in table[1:]])
    exo = all(is_exp_poly(u) for u in numeric_system(analysis, ps, res.analysis, subs).u)
    checks.append(_check(res, "simulation", worst < SIMULATION_TOL, worst, SIMULATION_TOL,
                         "(the state equations solved by their matrix exponential)" if exo else
                         "(the state equations' convolution integral, by Gauss-Legendre "
                         "quadrature with their matrix exponential)"))
    # 4. the symbolic response against the numeric one
    if res.response_symbolic is not None:
        ys = res.response_symbolic.xreplace(subs)
        if ys.has(sympy.zoo, sympy.nan, sympy.oo, -sympy.oo):
            worst = float("inf")         # e.g. a formula singular at these values
        else:
            try:
                a = [r[0] for r in derivative_values(ys, 0, times)]
                b = [r[0] for r in table[1:]]
            except (TypeError, ValueError, ZeroDivisionError, SolveError):
                a, b = [float("nan")], [0.0]
            scale = max([abs(v) for v in b] + [1e-30])
            worst = max(abs(p - q) for p, q in zip(a, b)) / scale
        if not worst < 1e-8:             # NaN too: never keep an unchecked formula
            return checks, False
        checks.append(_check(res, "symbolic_response", True, worst, 1e-8))
    return checks, True


def _high_order_table(y, lhs, times):
    """Past order LARGE_SYSTEM, for a sum of exponentials: ``(table, sides,
    scales)``, the table holding the derivatives at 0 and the values at the
    times only, the ODE's left side at each time by ``c q(a) e^{a t}``
    (:func:`~symdyn.solution.exppoly.exp_poly_ode_table`); else None."""
    n = len(lhs) - 1
    if n <= LARGE_SYSTEM or not isinstance(y, sympy.Expr):
        return None
    try:
        got = exp_poly_ode_table(y, lhs, times, fit_digits(n))
    except (SolveError, sympy.PolynomialError, _NotFast):
        return None
    if got is None:
        return None
    at_zero, values, sides, scales = got
    return [at_zero] + [[v] for v in values], sides, scales


def _expm(M):
    """e^M by scaling and squaring with a degree-18 Taylor polynomial.

    ``M / 2^s`` has 1-norm at most 1/4, where the Taylor remainder is below
    1e-28 of the sum. (Hand-written over numpy because importing
    ``scipy.linalg`` alone would cost more than the whole check.)"""
    n = M.shape[0]
    norm = float(np.linalg.norm(M, 1)) if n else 0.0
    s = max(0, int(np.ceil(np.log2(norm / 0.25)))) if norm > 0.25 else 0
    X = M / 2.0 ** s
    term = np.eye(n, dtype=M.dtype)
    out = term.copy()
    for k in range(1, 19):
        term = term @ X / k
        out = out + term
    for _ in range(s):
        out = out @ out
    return out


def _exosystem(inputs, digits=30):
    """``(S, Cu, w0)``: a linear system ``w' = S w``, ``u = Cu w``, ``w(0) = w0``
    whose output is each exponential-polynomial input ``u_k`` (blocks
    ``w_j = t^j e^{a t} / j!``)."""
    blocks = []                                  # (input k, a, {j: c})
    for k, u in enumerate(inputs):
        for a, poly in numeric_exp_terms(u, digits).items():
            blocks.append((k, complex(a), {j: complex(c) for j, c in poly.items()}))
    size = sum(max(p) + 1 for _, _, p in blocks)
    S = np.zeros((size, size), dtype=complex)
    Cu = np.zeros((len(inputs), size), dtype=complex)
    w0 = np.zeros(size, dtype=complex)
    at = 0
    for k, a, poly in blocks:
        d = max(poly)
        for j in range(d + 1):
            S[at + j, at + j] = a
            if j:
                S[at + j, at + j - 1] = 1.0
            Cu[k, at + j] = poly.get(j, 0) * math.factorial(j)
        w0[at] = 1.0
        at += d + 1
    return S, Cu, w0


def _simulate(analysis, ps, res, subs, times, response_values):
    """The output from the state equations, independently of the ODE: the
    inputs as the output of a linear exosystem, and the joint linear system
    solved exactly by its matrix exponential at each time (other inputs:
    :func:`_convolution_simulation`). Returns the relative error."""
    ns = numeric_system(analysis, ps, res.analysis, subs)
    _, _, x0p = initial_values(ns, 1)
    n = len(ns.states)
    m = len(ns.inputs)
    if n == 0:
        return 0.0

    def fl(M):
        return as_array(M, 20, np)

    A, B, E, C, D, F = (fl(M) for M in (ns.A, ns.B, ns.E, ns.C, ns.D, ns.F))
    if m and not all(is_exp_poly(u) for u in ns.u):
        sim, parts = _convolution_simulation(ns, (A, B, E, C, D, F), fl(x0p).reshape(-1), times)
        return _relative_error(res, response_values, sim, parts)
    S, Cu, w0 = _exosystem(ns.u) if m else (np.zeros((0, 0)), np.zeros((0, 0)), np.zeros(0))
    # the exosystem must reproduce the inputs (checked against sympy's values)
    for x in (0.0, float(times[2])):
        wx = _expm(S * x) @ w0 if m else w0
        for k, u in enumerate(ns.u):
            want = complex(u.subs(t, sympy.Float(x, 30)).evalf(30)) if u.has(t) else \
                complex(u.evalf(30))
            got = complex((Cu @ wx)[k])
            if not abs(got - want) <= 1e-9 * max(1.0, abs(want)):
                raise VerificationError(f"output {res.name}: the input {ns.inputs[k]} could "
                                        "not be modelled for the simulation")
    # z = x - E u obeys z' = A z + (A E + B) u
    K = (A @ E + B) @ Cu if m else np.zeros((n, 0))
    q = S.shape[0]
    M = np.zeros((n + q, n + q), dtype=complex)
    M[:n, :n] = A
    M[:n, n:] = K
    M[n:, n:] = S
    z0 = fl(x0p).reshape(-1) - (E @ Cu @ w0 if m else 0)
    X0 = np.concatenate([z0, w0])
    # the output read from the joint vector (z, w): y = Cj X
    Cj = np.zeros((1, n + q), dtype=complex)
    Cj[:, :n] = C
    if m:
        Cj[:, n:] = C @ E @ Cu + D @ Cu + F @ Cu @ S
    gain = float(np.abs(Cj).sum())
    sim, parts = [], 0.0
    for X in _trajectory(M, X0, times):
        # the round-off of the simulated output: its gains times the largest
        # part of the joint vector (the matrix exponential mixes them all)
        parts = max(parts, gain * float(np.abs(X).max(initial=0.0)))
        yv = (Cj @ X)[0]
        sim.append(yv.real)
    return _relative_error(res, response_values, sim, parts)


#: Past this many joint states the simulation steps from one time to the
#: next, in real arithmetic where the system is real (smaller systems: each
#: time's matrix exponential from 0, as always).
LARGE_SYSTEM = 25


def _trajectory(M, X0, times):
    """The joint vector e^{M t} X0 at each of ``times`` (increasing). A
    large system steps from one time to the next, ``X(t_i) = e^{M (t_i -
    t_(i-1))} X(t_(i-1))``, one matrix exponential per distinct step (the
    check's times are 0.05, 0.2, ..., 1.0 of the span: two), in real
    arithmetic when M and X0 are real: a chain of 64 masses took 1.9 s in
    eight complex exponentials from 0."""
    if M.shape[0] <= LARGE_SYSTEM:
        for x in times:
            yield _expm(M * float(x)) @ X0
        return
    if not M.imag.any() and not np.asarray(X0).imag.any():
        M, X0 = M.real, np.asarray(X0).real
    span = max(abs(float(x)) for x in times) or 1.0
    steps = {}
    X, at = X0, 0.0
    for x in times:
        h = float(x) - at
        key = round(h / span, 12)
        if key not in steps:
            steps[key] = _expm(M * h)
        X = steps[key] @ X
        at = float(x)
        yield X


def _relative_error(res, response_values, sim, parts):
    """The largest difference of the response from the simulated output,
    relative to the output's size."""
    an = [v.real for v in response_values]
    # the scale is the output's own size (not that of its derivatives at 0+,
    # which may be larger by orders of magnitude and hide a wrong response);
    # an output much smaller than the system it is read from (one that is
    # identically zero, say) is judged against a millionth of that system's
    # size as seen through the output's gains (the round-off of the sum)
    scale = max([abs(v) for v in an] + [abs(complex(v.evalf(20))) for v in res.initial[:1]]
                + [1e-6 * parts, 1e-12])
    return max(abs(a - b) for a, b in zip(an, sim)) / scale


def _convolution_simulation(ns, mats, x0p, times, nodes=16):
    """The output at ``times`` from the state equations for inputs that are
    not exponential polynomials: with ``z = x - E u`` (so ``z' = A z + K u``,
    ``K = A E + B``), ``z(t) = e^{At} z(0+) + integral_0^t e^{A(t - tau)} K u(tau) dtau``,
    stepped from one time to the next over panels of Gauss-Legendre nodes
    (the matrix exponentials by :func:`_expm`), the panels doubled until two
    counts agree; then ``y = C (z + E u) + D u + F u'``."""
    A, B, E, C, D, F = mats
    K = A @ E + B
    us = [sympy.lambdify(t, u, modules="numpy") for u in ns.u]
    dus = [sympy.lambdify(t, sympy.diff(u, t), modules="numpy") for u in ns.u]

    def inputs(fs, x):
        x = np.asarray(x, dtype=float)
        with np.errstate(all="ignore"):
            return np.array([np.broadcast_to(np.asarray(f(x), dtype=complex), x.shape)
                             for f in fs])

    z = x0p - E @ np.array([complex(sympy.N(at_zero_plus(u), 20)) for u in ns.u])
    xg, wg = np.polynomial.legendre.leggauss(nodes)

    def advance(z, a, b, panels):
        h = (b - a) / panels
        s = 0.5 * h * (xg + 1.0)                      # node offsets in a panel
        step = _expm(A * h)
        kern = [_expm(A * (h - sj)) @ K * (0.5 * h * wj) for sj, wj in zip(s, wg)]
        for p in range(panels):
            uv = inputs(us, a + p * h + s)            # (inputs, nodes)
            z = step @ z + sum(kern[j] @ uv[:, j] for j in range(nodes))
        return z

    sim, parts, at = [], 0.0, 0.0
    gain = float(np.abs(C).sum() + np.abs(C @ E + D).sum() + np.abs(F).sum())
    for x in times:
        x = float(x)
        if x > at:
            panels, prev = 4, advance(z, at, x, 4)
            while panels < 4096:
                panels *= 2
                new = advance(z, at, x, panels)
                done = np.abs(new - prev).max(initial=0.0) <= 1e-12 * max(
                    float(np.abs(new).max(initial=0.0)), 1e-300)
                prev = new
                if done:
                    break
            z, at = prev, x
        u = inputs(us, [x])[:, 0]
        du = inputs(dus, [x])[:, 0]
        y = (C @ (z + E @ u) + D @ u + F @ du)[0]
        parts = max(parts, gain * float(max(np.abs(z).max(initial=0.0), np.abs(u).max())))
        sim.append(y.real)
    return sim, parts
