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

from dataclasses import dataclass, field

import mpmath
import sympy

from ..errors import SolveError
from ..model.elements import t
from .convolution import Convolution, convolve, split_forcing
from .exppoly import (NoClosedForm, _mp, _NotFast, _real, exp_poly_terms, numeric_exp_terms,
                      symbolic_cost_refused)
from .numresponse import NumericResponse, derivative_values, response_expr, sample

__all__ = ["Roots", "OdeSolution", "solve_linear_ode", "char_roots", "particular_solution",
           "exp_poly_terms", "derivative_values", "numeric_exp_terms", "sample", "tidy",
           "NoClosedForm", "NumericResponse", "Convolution", "response_expr", "value_at_zero",
           "NUMERIC_DIGITS", "ZERO_ROOT"]

#: Digits of numeric characteristic roots.
NUMERIC_DIGITS = 30
#: A numeric root (or the real part of a pair) this small relative to the
#: root's size is round-off of an exact zero and is set to 0.
ZERO_ROOT = 1e-20


@dataclass
class Roots:
    """Characteristic roots grouped as the homogeneous solution needs them.

    ``real``: list of (root, multiplicity); ``pairs``: list of
    ((alpha, beta), multiplicity) for alpha +- i beta, beta > 0;
    ``exact``: False when any root is numeric.
    """

    real: list
    pairs: list
    exact: bool
    symbolic: bool = False
    generic: list = field(default_factory=list)   # symbolic roots whose sign is unknown

    def all(self):
        out = [(r, m) for r, m in self.real]
        for (a, b), m in self.pairs:
            out += [(a + sympy.I * b, m), (a - sympy.I * b, m)]
        out += self.generic
        return out

    def derivatives_at_zero(self, n):
        """Rows k = 0..n-1 of the k-th derivatives at t = 0 of :meth:`basis`.

        ``d^k/dt^k [t^j e^{z t}]`` at 0 is ``k!/(k-j)! z^(k-j)``; cosine and sine
        terms are its real and imaginary parts for ``z = a + i b``.
        """
        cols = []
        for r, m in self.real + self.generic:
            for j in range(m):
                cols.append([_falling(k, j) * r ** (k - j) if k >= j else 0
                             for k in range(n)])
        for (a, b), m in self.pairs:
            for j in range(m):
                if self.exact:
                    # D (e^{at} t^j cos, sin): real recursion, no complex powers
                    cols += _pair_derivatives(a, b, j, n)
                    continue
                mpmath.mp.dps = NUMERIC_DIGITS
                z = mpmath.mpc(str(sympy.N(a, NUMERIC_DIGITS)), str(sympy.N(b, NUMERIC_DIGITS)))
                vals = [int(_falling(k, j)) * z ** (k - j) if k >= j else mpmath.mpc(0)
                        for k in range(n)]
                cols.append([sympy.Float(v.real, NUMERIC_DIGITS) for v in vals])
                cols.append([sympy.Float(v.imag, NUMERIC_DIGITS) for v in vals])
        return [[sympy.expand(col[k]) for col in cols] for k in range(n)]

    def basis(self):
        """The homogeneous basis functions of t, in a fixed order."""
        funcs = []
        for r, m in self.real + self.generic:
            for j in range(m):
                funcs.append(t ** j * sympy.exp(r * t))
        for (a, b), m in self.pairs:
            for j in range(m):
                funcs.append(t ** j * sympy.exp(a * t) * sympy.cos(b * t))
                funcs.append(t ** j * sympy.exp(a * t) * sympy.sin(b * t))
        return funcs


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


def _pair_derivatives(a, b, j, n):
    """Columns of the k-th derivatives at 0 (k < n) of t^j e^{at} cos bt and
    t^j e^{at} sin bt, by the Leibniz rule on t^j and a real recursion for
    D^m of e^{at} (cos bt, sin bt) = e^{at} (p_m cos + q_m sin)."""
    pc, qc = [sympy.Integer(1)], [sympy.Integer(0)]      # for cos
    ps, qs = [sympy.Integer(0)], [sympy.Integer(1)]      # for sin
    for _ in range(n):
        p, q = pc[-1], qc[-1]
        pc.append(sympy.expand(a * p + b * q))
        qc.append(sympy.expand(a * q - b * p))
        p, q = ps[-1], qs[-1]
        ps.append(sympy.expand(a * p + b * q))
        qs.append(sympy.expand(a * q - b * p))
    # at t = 0 only the term where t^j is differentiated j times survives:
    # d^k [t^j g] (0) = C(k, j) j! g^{(k-j)}(0), and g^{(m)}(0) = p_m
    cos_col = [sympy.binomial(k, j) * sympy.factorial(j) * pc[k - j] if k >= j else 0
               for k in range(n)]
    sin_col = [sympy.binomial(k, j) * sympy.factorial(j) * ps[k - j] if k >= j else 0
               for k in range(n)]
    return [cos_col, sin_col]


def _falling(k, j):
    """k (k-1) ... (k-j+1): the factor of d^k/dt^k t^j at 0."""
    out = 1
    for i in range(j):
        out *= k - i
    return sympy.Integer(out)


def _s():
    return sympy.Dummy("s")


def char_roots(coeffs, *, symbolic=False, hint=None):
    """The roots of ``sum coeffs[k] s^k``.

    >>> r = char_roots([2, 3, 1])
    >>> sorted(x for x, m in r.real)
    [-2, -1]
    """
    s = _s()
    q = sympy.Poly(sum(c * s ** k for k, c in enumerate(coeffs)), s)
    real, pairs, generic = [], [], []
    exact = True
    if q.degree() <= 0:
        return Roots([], [], True, symbolic)
    # s = 0 is a root exactly when the constant coefficient is exactly zero:
    # taken out here, so that no root finder returns it as round-off
    zeros = 0
    while zeros < len(coeffs) and coeffs[zeros] == 0:
        zeros += 1
    if zeros and not symbolic:
        real.append((sympy.Integer(0), zeros))
        q = sympy.Poly(sum(c * s ** k for k, c in enumerate(coeffs[zeros:])), s)
    if symbolic:
        _, factors = sympy.factor_list(q.as_expr(), s)
        for f, m in factors:
            fp = sympy.Poly(f, s)
            d = fp.degree()
            if d == 0:
                continue
            if d == 1:
                a1, a0 = fp.all_coeffs()
                generic.append((sympy.cancel(-a0 / a1), m))
            elif d == 2:
                a, b, c = fp.all_coeffs()
                disc = sympy.factor(b ** 2 - 4 * a * c)
                # the sign of the discriminant for the given values (if any)
                # picks the form: real exponentials or a damped oscillation
                sign = disc.xreplace(hint) if hint else disc
                if disc == 0:
                    generic.append((sympy.cancel(-b / (2 * a)), 2 * m))
                elif sign.is_negative:
                    pairs.append(((sympy.cancel(-b / (2 * a)),
                                   sympy.sqrt(-disc) / (2 * a)), m))
                else:
                    sq = sympy.sqrt(disc)
                    generic.append(((-b + sq) / (2 * a), m))
                    generic.append(((-b - sq) / (2 * a), m))
            else:
                raise SolveError("a characteristic factor of degree > 2 has no "
                                 "closed-form roots in the parameters")
        return Roots([], pairs, True, True, generic)
    _, factors = q.factor_list()
    for f, m in factors:
        d = f.degree()
        if d == 0:
            continue
        if d <= 2:
            # roots with their multiplicities: over an expression domain (sqrt
            # of the parameters' values) factor_list may miss a square
            for r, mult in sympy.roots(f).items():
                _classify(sympy.nsimplify(r) if r.is_Float else r, m * mult, real, pairs)
        else:
            exact = False
            found = _polished_roots(f)
            if found is None:              # clustered roots: mpmath's own iteration
                rs = f.nroots(n=NUMERIC_DIGITS, maxsteps=500)
                big = max(abs(r) for r in rs)
                for r in rs:
                    _classify(r, m, real, pairs, numeric=True, size=big)
            else:
                rs, ps = found
                real += [(x, m) for x in rs]
                pairs += [(p, m) for p in ps]
    real.sort(key=lambda x: (-sympy.re(x[0]).evalf(), ))
    pairs.sort(key=lambda x: (-sympy.N(x[0][0]), sympy.N(x[0][1])))
    return Roots(real, pairs, exact, False)


def _polished_roots(f):
    """The roots of a square-free rational polynomial of degree > 2 to
    NUMERIC_DIGITS digits: numpy's eigenvalue estimates, each polished by
    Newton's method in extended precision. Returns ``(real, pairs)`` as sympy
    Floats, or None when the estimates do not lead to distinct, converged
    roots (then mpmath's simultaneous iteration is used instead)."""
    import numpy as np
    coeffs = f.all_coeffs()
    try:
        approx = np.roots([float(c) for c in coeffs])
    except (OverflowError, ValueError, np.linalg.LinAlgError):
        return None
    if len(approx) != f.degree() or not np.all(np.isfinite(approx)):
        return None
    with mpmath.workdps(NUMERIC_DIGITS + 15):
        try:
            cs = [_mp(c, NUMERIC_DIGITS + 15) for c in coeffs]
        except _NotFast:
            return None
        if any(isinstance(c, mpmath.mpc) for c in cs):
            return None
        n = len(cs) - 1
        ds = [c * (n - i) for i, c in enumerate(cs[:-1])]
        eps = mpmath.mpf(10) ** (-(NUMERIC_DIGITS + 8))
        roots = []
        for r0 in approx:
            z = mpmath.mpc(float(r0.real), float(r0.imag))
            for _ in range(80):
                p = mpmath.polyval(cs, z)
                dp = mpmath.polyval(ds, z)
                if dp == 0:
                    return None
                step = p / dp
                z -= step
                if abs(step) <= eps * max(1, abs(z)):
                    break
            else:
                return None
            roots.append(z)
        sep = mpmath.mpf(10) ** (-(NUMERIC_DIGITS - 10))
        for i in range(n):
            for j in range(i):
                if abs(roots[i] - roots[j]) <= sep * max(1, abs(roots[i])):
                    return None
        tol = mpmath.mpf(10) ** (-(NUMERIC_DIGITS - 8))
        big = max(abs(z) for z in roots)
        real, upper, lower = [], [], []
        for z in roots:
            if abs(z.imag) < tol * max(1, abs(z)):
                real.append(_snap(z.real, big))
            elif z.imag > 0:
                upper.append(z)
            else:
                lower.append(z)
        if len(upper) != len(lower):
            return None
        pairs = [(_snap(z.real, abs(z)), sympy.Float(z.imag, NUMERIC_DIGITS)) for z in upper]
    return real, pairs


def _snap(x, size):
    """A numeric root part as a sympy number: exactly 0 when it is round-off
    (below ZERO_ROOT of ``size``), else a NUMERIC_DIGITS-digit Float."""
    if abs(x) <= ZERO_ROOT * abs(size):
        return sympy.Integer(0)
    return sympy.Float(x, NUMERIC_DIGITS)


def _classify(r, m, real, pairs, numeric=False, size=None):
    re, im = r.as_real_imag()
    if numeric:
        tol = sympy.Float(10) ** (-(NUMERIC_DIGITS - 8)) * max(1, abs(r))
        if abs(im) < tol:
            real.append((_snap(re, size if size is not None else abs(r)), m))
        elif im > 0:
            pairs.append(((_snap(re, abs(r)), sympy.Float(im, NUMERIC_DIGITS)), m))
        return
    re, im = sympy.radsimp(sympy.nsimplify(re) if re.is_Float else re), sympy.radsimp(im)
    if im == 0:
        real.append((re, m))
    elif (im > 0) is sympy.true or im.is_positive:
        pairs.append(((re, im), m))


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


def _fit(roots, rows, rhs, symbolic):
    """The constants of the basis with the derivative rows ``rows`` at 0
    equal to ``rhs``: one linear solve (exact, or in extended precision)."""
    n = len(rhs)
    if roots.exact:
        sol = sympy.Matrix(rows).LUsolve(sympy.Matrix(rhs))
        return [sympy.radsimp(sympy.cancel(x)) if not symbolic else sympy.factor(sympy.cancel(x))
                for x in sol]
    # numeric roots: one LU solve in extended precision (the matrix is a
    # confluent Vandermonde one and may be ill-conditioned)
    with mpmath.workdps(NUMERIC_DIGITS + 15):
        try:
            Am = mpmath.matrix([[_mp(x, NUMERIC_DIGITS + 15) for x in r] for r in rows])
            bm = mpmath.matrix([_mp(x, NUMERIC_DIGITS + 15) for x in rhs])
            xm = mpmath.lu_solve(Am, bm)
        except (_NotFast, ZeroDivisionError):
            raise SolveError("the initial conditions give a singular system") from None
        sol = [sympy.Float(_real(xm[i]), NUMERIC_DIGITS) for i in range(n)]
    big = max([abs(x) for x in sol] + [sympy.Integer(1)])
    return [sympy.Integer(0) if abs(x) < big * sympy.Float("1e-20") else _clean(x) for x in sol]


def impulse_response(coeffs, roots, rows=None, *, symbolic=False):
    """h(t): the homogeneous solution with ``h(0) = ... = h^(n-2)(0) = 0``
    and ``h^(n-1)(0) = 1/a_n`` (the response to a unit impulse of the forcing).

    >>> impulse_response([2, 1], char_roots([2, 1]))
    exp(-2*t)
    """
    n = len(coeffs) - 1
    rows = roots.derivatives_at_zero(n) if rows is None else rows
    rhs = [sympy.Integer(0)] * (n - 1) + [sympy.Integer(1) / coeffs[n]]
    cs = _fit(roots, rows, rhs, symbolic)
    h = sum((c * f for c, f in zip(cs, roots.basis())), sympy.Integer(0))
    return _clean(sympy.expand(h)) if not roots.exact else h


def solve_linear_ode(coeffs, forcing, initial, *, symbolic=False, hint=None):
    """Solve ``sum coeffs[k] y^(k) = forcing`` on t > 0 with
    ``y^(k)(0+) = initial[k]``.

    The exponential-polynomial terms of the forcing get their particular
    solution by undetermined coefficients; any other terms g(t), the
    convolution with the impulse response (zero initial values, so the
    constants fit as before): in closed form where one is found, else a
    :class:`~symdyn.convolution.NumericResponse` (not for ``symbolic``,
    which raises :class:`NoClosedForm`).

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
    roots = char_roots(coeffs, symbolic=symbolic, hint=hint)
    exp_part, rest = split_forcing(forcing) if forcing != 0 else (sympy.Integer(0),) * 2
    yp = particular_solution(coeffs, exp_part) if exp_part != 0 else sympy.Integer(0)
    basis = roots.basis()
    if len(basis) != n:
        raise SolveError(f"found {len(basis)} characteristic roots for an order-{n} ODE")
    consts = sympy.symbols(f"C1:{n + 1}")
    yh = sum((c * f for c, f in zip(consts, basis)), sympy.Integer(0))
    rows = roots.derivatives_at_zero(n)
    rhs = []
    d = yp
    for k in range(n):
        rhs.append(initial[k] - d.subs(t, 0))
        d = sympy.diff(d, t)
    sol = _fit(roots, rows, rhs, symbolic)
    if not roots.exact:
        yp = _clean(yp)           # (the basis functions are rounded with y below)
    constants = dict(zip(consts, sol))
    y = yp + sum((c * f for c, f in zip(sol, basis)), sympy.Integer(0))
    if not roots.exact:
        y = _clean(sympy.expand(y))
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
            closed = conv.closed if roots.exact else _clean(conv.closed)
            conv.closed, conv.exp_particular = closed, yp
            y, yp = y + closed, yp + closed
    return OdeSolution(roots, yp, yh, constants, y, forcing, conv)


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
    """Numeric results: drop round-off below 1e-20 of the largest number and
    keep ``digits`` significant figures."""
    floats = [abs(f) for f in expr.atoms(sympy.Float)]
    if not floats:
        return expr
    scale = max(floats)
    tiny = scale * sympy.Float("1e-20")
    terms = []
    for term in sympy.Add.make_args(expr):
        coeff = term.as_coeff_Mul()[0]
        if coeff.is_Float and abs(coeff) < tiny:
            continue
        terms.append(term)
    out = sympy.Add(*terms)
    return out.xreplace({f: sympy.Float(f, digits) for f in out.atoms(sympy.Float)})
