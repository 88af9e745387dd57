"""Analytic responses for t > 0, by the textbook's route.

For an output y with input-output ODE ``q(D) y = sum_k r_k(D) u_k``:

1. the 0+ values ``y(0+), y'(0+), ...`` from the state at 0- carried across
   t = 0 (DESIGN §4): states jump only through an impulse (``B``) or
   through an input step reaching dependent storage (``E``); the output
   itself may jump through its direct terms ``D u + F u'``;
2. the characteristic roots: exact where ``q`` factors over the rationals
   into factors of degree <= 2, otherwise numeric to 30 digits;
3. the particular solution by undetermined coefficients, computed for each
   forcing term ``P(t) e^{a t}`` with the shift rule ``q(D) e^{a t} Q(t) =
   e^{a t} q(D + a) Q(t)``, so resonance needs no special case;
4. the homogeneous solution (conjugate pairs as real ``e^{at} cos/sin``
   terms) and its constants from one linear solve.

Inputs are exponential polynomials for every shape but ``expression``.
The terms of a forcing that are not (``1/(1+t)``, ``sqrt(t)``, ...) are
taken by the convolution with the impulse response
(:mod:`symdyn.convolution`): in closed form where the integral has one in
the special functions sympy knows, numerically otherwise.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import mpmath
import sympy

from ..lazyimport import lazy
from ..errors import SolveError
from ..model.elements import t
from .convolution import Convolution, convolve, split_forcing
from .exppoly import (NoClosedForm, _mp, _NotFast, _real, exp_poly_terms, numeric_exp_terms,
                      symbolic_cost_refused)
from .numresponse import NumericResponse, derivative_values, response_expr, sample
from .roots import NUMERIC_DIGITS, ZERO_ROOT, Roots, _s, char_roots, fit_digits, kept_digits

__all__ = ["Roots", "OdeSolution", "solve_linear_ode", "char_roots", "particular_solution",
           "exp_poly_terms", "derivative_values", "numeric_exp_terms", "sample", "tidy",
           "NoClosedForm", "NumericResponse", "Convolution", "response_expr", "value_at_zero",
           "NUMERIC_DIGITS", "ZERO_ROOT"]

np = lazy("numpy")


@dataclass
class OdeSolution:
    """The pieces of a solved ODE, for the sheet and the checks."""

    roots: Roots
    particular: sympy.Expr
    homogeneous: sympy.Expr          # with constants C1..Cn
    constants: dict                  # Symbol -> value
    response: object                 # sympy.Expr, or a NumericResponse
    forcing: sympy.Expr
    convolution: Convolution | None = None   # the part driven by a non-exp-poly forcing


def value_at_zero(sol):
    """y(0+) of an :class:`OdeSolution`, exactly: the convolution part of a
    response vanishes at t = 0 by construction, so it is left out."""
    y = sol.response
    if isinstance(y, NumericResponse):
        return y.at_zero()
    if sol.convolution is not None and sol.convolution.closed is not None:
        y = y - sol.convolution.closed
    return sympy.expand(sympy.expand(y).subs(t, 0))


def _is_zero(c):
    """True when the coefficient vanishes identically. A symbolic one is first
    evaluated at a generic point of its parameters: a value clearly away
    from zero proves it nonzero; only otherwise does simplify decide."""
    if c.is_number:
        return abs(sympy.N(c, 40)) < 1e-25
    syms = sorted(c.free_symbols, key=str)
    point = {x: sympy.Rational(13 + 4 * i, 7 + 2 * i) for i, x in enumerate(syms)}
    try:
        terms = [complex(sympy.N(x.xreplace(point), 30)) for x in sympy.Add.make_args(c)]
        v = complex(sympy.N(c.xreplace(point), 30))
    except (TypeError, ValueError, ZeroDivisionError):
        terms, v = [], 0.0
    scale = max([abs(x) for x in terms if x == x] + [0.0])
    if v == v and abs(v) > 1e-15 * scale:      # 30-digit evaluation: a zero is ~1e-28
        return False
    return sympy.simplify(c) == 0


def _shift_particular(coeffs, a, P):
    """Q(t) with q(D + a) Q = P(t): the particular solution e^{a t} Q(t)."""
    s = _s()
    q = sum(c * (s + a) ** k for k, c in enumerate(coeffs))
    cs = sympy.Poly(sympy.expand(q), s).all_coeffs()[::-1]     # c_0, c_1, ...
    m = 0
    while m < len(cs) and _is_zero(cs[m]):
        m += 1
    if m == len(cs):
        raise SolveError("the characteristic polynomial vanishes")
    red = cs[m:]                                               # (c_m + c_{m+1} D + ...)
    Pp = sympy.Poly(P, t)
    deg = Pp.degree()
    # series inverse of red up to D^deg
    inv = [1 / red[0]]
    for k in range(1, deg + 1):
        acc = sum(red[j] * inv[k - j] for j in range(1, min(k, len(red) - 1) + 1))
        inv.append(-acc / red[0])
    Q1 = sympy.Integer(0)
    dP = P
    for k in range(deg + 1):
        Q1 += inv[k] * dP
        dP = sympy.diff(dP, t)
    Q = sympy.expand(Q1)
    for _ in range(m):
        Q = sympy.integrate(Q, t)
    return sympy.expand(Q)


def particular_solution(coeffs, forcing):
    """A particular solution of ``sum coeffs[k] y^(k) = forcing(t)`` (real)."""
    terms = exp_poly_terms(forcing)
    yp = sympy.Integer(0)
    done = set()
    for a, P in terms.items():
        if a in done:
            continue
        re, im = sympy.re(a), sympy.im(a)
        if im == 0:
            yp += sympy.exp(a * t) * _shift_particular(coeffs, a, P)
            done.add(a)
            continue
        conj = sympy.conjugate(a)
        Q = _shift_particular(coeffs, a, P)
        if conj in terms:
            done.update({a, conj})
            tr = sympy.Dummy("t", real=True)
            Qr, Qi = [sympy.expand(x.subs(tr, t)) for x in
                      sympy.expand_complex(Q.subs(t, tr)).as_real_imag()]
            if im > 0:
                yp += 2 * sympy.exp(re * t) * (Qr * sympy.cos(im * t) - Qi * sympy.sin(im * t))
            else:
                yp += 2 * sympy.exp(re * t) * (Qr * sympy.cos(-im * t) + Qi * sympy.sin(-im * t))
        else:
            raise SolveError("the input is complex")
    return yp


#: The largest constant of a response in symbols, in operations before it is
#: cancelled (the examples' largest is some hundreds).
MAX_SYMBOLIC_CONSTANT_OPS = 1500

#: The most digits the fit of the constants works with (an order-80 chain).
MAX_FIT_DIGITS = 720


def _fit(roots, rows, rhs, symbolic):
    """The constants of the basis with the derivative rows at 0 equal to
    ``rhs``: one linear solve (exact, or in extended precision). ``rows``:
    the rows (:meth:`~symdyn.solution.roots.Roots.derivatives_at_zero`) or
    a function giving them (called only when the solve needs them)."""
    n = len(rhs)
    if callable(rows) and (roots.exact or not _simple(roots)):
        rows = rows()
    if roots.exact:
        sol = sympy.Matrix(rows).LUsolve(sympy.Matrix(rhs))
        if symbolic:
            # bounded work: cancelling a constant of thousands of operations in
            # several parameters can run for minutes (the response is then in
            # numbers only, and the sheet says why)
            size = max((sympy.count_ops(x) for x in sol), default=0)
            if size > MAX_SYMBOLIC_CONSTANT_OPS:
                raise NoClosedForm(f"the constants in the symbols are too long to simplify "
                                   f"({size} operations, more than "
                                   f"{MAX_SYMBOLIC_CONSTANT_OPS})")
        return [sympy.radsimp(sympy.cancel(x)) if not symbolic else sympy.factor(sympy.cancel(x))
                for x in sol]
    # numeric roots, in extended precision (the matrix is a confluent
    # Vandermonde one and may be ill-conditioned: its condition grows like the
    # ratio of the roots' sizes to the power n, so a high order gets more
    # digits): simple roots by Lagrange's formula, else one LU solve, its
    # digits doubled while it finds the matrix singular
    digits = fit_digits(n) + 15
    if _simple(roots):
        with mpmath.workdps(digits):
            try:
                xm = _lagrange_fit(roots, rhs, digits)
            except ZeroDivisionError:       # two roots equal: not simple after all
                raise SolveError("the initial conditions give a singular system") from None
    while not _simple(roots):
        with mpmath.workdps(digits):
            try:
                Am = mpmath.matrix([[_mp(x, digits) for x in r] for r in rows])
                bm = mpmath.matrix([_mp(x, digits) for x in rhs])
                xm = mpmath.lu_solve(Am, bm)
                break
            except _NotFast:
                raise SolveError("the initial conditions give a singular system") from None
            except ZeroDivisionError:
                if digits >= MAX_FIT_DIGITS:
                    raise SolveError("the initial conditions give a singular system") from None
                digits = min(2 * digits, MAX_FIT_DIGITS)
    sol = [sympy.Float(_real(xm[i]), fit_digits(n)) for i in range(n)]
    big = max([abs(x) for x in sol] + [sympy.Integer(1)])
    keep = kept_digits(n)
    return [sympy.Integer(0) if abs(x) < big * sympy.Float(10) ** -(keep + 4) else _clean(x, keep)
            for x in sol]


def _simple(roots):
    """Every root numeric-or-exact of multiplicity one, none in symbols."""
    return not roots.generic and all(m == 1 for _, m in roots.real + roots.pairs)


def _lagrange_fit(roots, rhs, digits):
    """The constants of the basis (:meth:`~symdyn.solution.roots.Roots.basis`)
    when every root is simple, in O(n^2) operations instead of the LU
    solve's O(n^3): the Vandermonde system ``sum_j c_j z_j^k = b_k`` (k <
    n) over the roots z_j (each pair as z and its conjugate) has ``c_j =
    sum_k b_k q_k / q(z_j)`` with ``q = P/(x - z_j)`` (synthetic division
    of ``P = prod (x - z_i)``; ``q(z_j) = P'(z_j)``), and a pair's
    ``c e^{zt} + conj(c) e^{conj(z) t}`` is ``2 Re c e^{at} cos bt - 2 Im
    c e^{at} sin bt``. Raises ZeroDivisionError for two equal roots.

    >>> with mpmath.workdps(30):
    ...     [mpmath.nstr(c, 6) for c in _lagrange_fit(Roots([(-1, 1), (-2, 1)], [], False),
    ...                                               [1, 0], 30)]
    ['2.0', '-1.0']
    """
    reals = [_mp(r, digits) for r, _ in roots.real]
    pairs = [(_mp(a, digits), _mp(b, digits)) for (a, b), _ in roots.pairs]
    b = [_mp(x, digits) for x in rhs]
    # P's coefficients, lowest first, in real arithmetic (a pair is a quadratic)
    P = [mpmath.mpf(1)]
    def times(poly, factor):
        out = [mpmath.mpf(0)] * (len(poly) + len(factor) - 1)
        for i, p in enumerate(poly):
            for j, f in enumerate(factor):
                out[i + j] += p * f
        return out
    for r in reals:
        P = times(P, [-r, 1])
    for a, w in pairs:
        P = times(P, [a * a + w * w, -2 * a, 1])
    n = len(P) - 1

    def coefficient(z):
        q = [mpmath.mpf(0)] * n           # P / (x - z), lowest first
        q[n - 1] = P[n]
        for k in range(n - 1, 0, -1):
            q[k - 1] = P[k] + z * q[k]
        top = mpmath.fsum(bk * qk for bk, qk in zip(b, q))
        deriv = mpmath.mpf(0)
        for qk in reversed(q):              # q(z) = P'(z) by Horner
            deriv = deriv * z + qk
        if deriv == 0:
            raise ZeroDivisionError
        return top / deriv

    out = [mpmath.re(coefficient(r)) for r in reals]
    for a, w in pairs:
        c = coefficient(mpmath.mpc(a, w))
        out += [2 * c.real, -2 * c.imag]
    return out


def impulse_response(coeffs, roots, rows=None, *, symbolic=False):
    """h(t): the homogeneous solution with ``h(0) = ... = h^(n-2)(0) = 0``
    and ``h^(n-1)(0) = 1/a_n`` (the response to a unit impulse of the forcing).

    >>> impulse_response([2, 1], char_roots([2, 1]))
    exp(-2*t)
    """
    n = len(coeffs) - 1
    rows = _rows_once(roots, n) if rows is None else rows
    rhs = [sympy.Integer(0)] * (n - 1) + [sympy.Integer(1) / coeffs[n]]
    cs = _fit(roots, rows, rhs, symbolic)
    h = sum((c * f for c, f in zip(cs, roots.basis())), sympy.Integer(0))
    return _clean(sympy.expand(h), kept_digits(n)) if not roots.exact else h


def solve_linear_ode(coeffs, forcing, initial, *, symbolic=False, hint=None, estimates=None):
    """Solve ``sum coeffs[k] y^(k) = forcing`` on t > 0 with
    ``y^(k)(0+) = initial[k]``.

    The exponential-polynomial terms of the forcing get their particular
    solution by undetermined coefficients; any other terms g(t), the
    convolution with the impulse response (zero initial values, so the
    constants fit as before): in closed form where one is found, else a
    :class:`~symdyn.convolution.NumericResponse` (not for ``symbolic``,
    which raises :class:`NoClosedForm`). ``estimates``: approximate
    characteristic roots (see :func:`~symdyn.solution.roots.char_roots`).

    >>> sol = solve_linear_ode([2, 5], 10, [0])
    >>> sol.response
    5 - 5*exp(-2*t/5)
    """
    n = len(coeffs) - 1
    while n > 0 and coeffs[n] == 0:
        n -= 1
    coeffs = list(coeffs[:n + 1])
    if symbolic and forcing != 0:       # bounded work: in numbers only past a cost
        symbolic_cost_refused(forcing)
    if n == 0:
        y = sympy.expand(forcing / coeffs[0])
        return OdeSolution(Roots([], [], True, symbolic), y, sympy.Integer(0), {}, y, forcing)
    roots = char_roots(coeffs, symbolic=symbolic, hint=hint, estimates=estimates)
    exp_part, rest = split_forcing(forcing) if forcing != 0 else (sympy.Integer(0),) * 2
    yp = particular_solution(coeffs, exp_part) if exp_part != 0 else sympy.Integer(0)
    basis = roots.basis()
    if len(basis) != n:
        raise SolveError(f"found {len(basis)} characteristic roots for an order-{n} ODE")
    consts = sympy.symbols(f"C1:{n + 1}")
    # one Add of n terms (sum() re-flattens a growing Add n times: O(n^2))
    yh = sympy.Add(*[c * f for c, f in zip(consts, basis)])
    rows = _rows_once(roots, n)
    rhs = []
    d = yp
    for k in range(n):
        rhs.append(initial[k] - d.subs(t, 0))
        d = sympy.diff(d, t)
    sol = _fit(roots, rows, rhs, symbolic)
    if not roots.exact:
        yp = _clean(yp, kept_digits(n))     # (the basis functions are rounded with y below)
    constants = dict(zip(consts, sol))
    y = yp + sympy.Add(*[c * f for c, f in zip(sol, basis)])
    if not roots.exact:
        y = _clean(sympy.expand(y), kept_digits(n))
    if symbolic:
        y = tidy(y)
        yp = tidy(yp)
    conv = None
    if rest != 0:
        h = impulse_response(coeffs, roots, rows, symbolic=symbolic)
        conv = convolve(h, rest, coeffs[n], n, symbolic=symbolic)
        if conv.closed is None:
            if symbolic:
                raise NoClosedForm(f"the convolution of the input term {rest} with the "
                                   "impulse response has no closed form here")
            conv.exp_particular = yp
            y = NumericResponse(y, h, rest, coeffs[n], n)
            yp = yp + conv.integral
        else:
            closed = conv.closed if roots.exact else _clean(conv.closed, kept_digits(n))
            conv.closed, conv.exp_particular = closed, yp
            y, yp = y + closed, yp + closed
    return OdeSolution(roots, yp, yh, constants, y, forcing, conv)


def _rows_once(roots, n):
    """A function giving ``roots.derivatives_at_zero(n)``, computed on the first call."""
    return functools.cache(lambda: roots.derivatives_at_zero(n))


def tidy(expr):
    """A symbolic response as a textbook prints it: one factored coefficient
    per exponential (and sine, cosine) of t, exponents factored too."""
    terms = []
    for term in sympy.Add.make_args(expr):
        if any(isinstance(f, sympy.Add) and f.has(t) for f in sympy.Mul.make_args(term)):
            terms += sympy.Add.make_args(sympy.expand_mul(term))
        else:
            terms.append(term)
    groups = {}
    for term in terms:
        coeff, funcs = sympy.Integer(1), sympy.Integer(1)
        for f in sympy.Mul.make_args(term):
            if isinstance(f, sympy.exp):
                funcs *= sympy.exp(sympy.factor(sympy.together(f.args[0])))
            elif f.has(t):
                funcs *= f
            else:
                coeff *= f
        groups[funcs] = groups.get(funcs, 0) + coeff
    return sympy.Add(*[sympy.factor(sympy.cancel(c)) * f for f, c in groups.items()])


def _clean(expr, digits=16):
    """Numeric results: drop round-off below 10^-(digits + 4) of the largest
    number (1e-20 for 16 digits) and keep ``digits`` significant figures."""
    floats = [abs(f) for f in expr.atoms(sympy.Float)]
    if not floats:
        return expr
    scale = max(floats)
    tiny = scale * sympy.Float(10) ** -(digits + 4)
    terms = []
    for term in sympy.Add.make_args(expr):
        coeff = term.as_coeff_Mul()[0]
        if coeff.is_Float and abs(coeff) < tiny:
            continue
        terms.append(term)
    out = sympy.Add(*terms)
    return out.xreplace({f: sympy.Float(f, digits) for f in out.atoms(sympy.Float)})
