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

Inputs are exponential polynomials for every shape but ``expression``;
an expression input that is not one has no closed form here.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import mpmath
import sympy

from ..model.elements import t
from ..errors import SolveError


class NoClosedForm(SolveError):
    """The input has no closed-form particular solution here (it is not an
    exponential polynomial)."""

__all__ = ["Roots", "OdeSolution", "solve_linear_ode", "char_roots", "particular_solution",
           "exp_poly_terms", "derivative_values", "numeric_exp_terms", "sample", "tidy", "NoClosedForm", "NUMERIC_DIGITS"]

#: Digits of numeric characteristic roots.
NUMERIC_DIGITS = 30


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
    response: sympy.Expr
    forcing: sympy.Expr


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


def derivative_values(expr, kmax, times, digits=30):
    """``[[y^(k)(t) for k in 0..kmax] for t in times]`` of an exponential
    polynomial, in closed form and ``digits``-digit arithmetic:
    d^k (P e^{a t}) = e^{a t} sum_m C(k,m) a^(k-m) P^(m)."""
    mpmath.mp.dps = digits
    groups = numeric_exp_terms(expr, digits)
    powers = {}
    for a in groups:
        p = [mpmath.mpf(1)]
        for _ in range(kmax):
            p.append(p[-1] * a)
        powers[a] = p
    out = []
    for x in times:
        xt = mpmath.mpf(x)
        row = [mpmath.mpc(0)] * (kmax + 1)
        for a, poly in groups.items():
            e = mpmath.exp(a * xt)
            deg = max(poly)
            top = min(kmax, deg)
            # P^(m)(x), m = 0..top
            pm = [e * sum(c * math.perm(k, m) * xt ** (k - m)
                          for k, c in poly.items() if k >= m) for m in range(top + 1)]
            apow = powers[a]
            for n in range(kmax + 1):
                v = apow[n] * pm[0]
                for m in range(1, min(n, top) + 1):
                    v += math.comb(n, m) * apow[n - m] * pm[m]
                row[n] += v
        out.append([complex(v) for v in row])
    return out


class _NotFast(SolveError):
    """Not a form the fast reading of an exponential polynomial handles."""

    def __init__(self, message="not an exponential polynomial with numeric exponents"):
        super().__init__(message)


def _mp(x, digits):
    """A t-free sympy number as an mpmath number."""
    if isinstance(x, (int, float)):
        return mpmath.mpf(x)
    if x.is_Float:
        return mpmath.mpf(x._mpf_)
    if x.is_Rational:
        return mpmath.mpf(x.p) / x.q
    v = sympy.N(x, digits)
    re, im = v.as_real_imag()
    if not (re.is_Number and im.is_Number):
        raise _NotFast
    re = mpmath.mpf(re._mpf_) if re.is_Float else mpmath.mpf(int(re.p)) / int(re.q)
    if im == 0:
        return re
    im = mpmath.mpf(im._mpf_) if im.is_Float else mpmath.mpf(int(im.p)) / int(im.q)
    return mpmath.mpc(re, im)


def _real(x):
    """The real part of an mpmath number (the constants of a real basis)."""
    return x.real if isinstance(x, mpmath.mpc) else x


def _rate(arg):
    """c of an argument ``c*t`` (a sympy number), else _NotFast."""
    if arg == t:
        return sympy.Integer(1)
    c, rest = arg.as_independent(t, as_Add=False)
    if rest != t or not c.is_number:
        raise _NotFast
    return c


def _fast_exp_terms(expr, digits):
    groups = {}
    for term in sympy.Add.make_args(expr):
        k = 0
        parts = [(sympy.Integer(0), mpmath.mpf(1))]       # (exponent, coefficient)
        for f in sympy.Mul.make_args(term):
            if not f.has(t):
                c = _mp(f, digits)
                parts = [(a, v * c) for a, v in parts]
            elif f == t:
                k += 1
            elif f.is_Pow and f.base == t and f.exp.is_Integer and f.exp > 0:
                k += int(f.exp)
            elif isinstance(f, sympy.exp):
                r = _rate(f.args[0])
                parts = [(a + r, v) for a, v in parts]
            elif isinstance(f, (sympy.cos, sympy.sin)):
                # Euler: cos wt = (e^{iwt} + e^{-iwt})/2, sin wt = (e^{iwt} - e^{-iwt})/(2i)
                w = _rate(f.args[0])
                up, down = (mpmath.mpf(0.5), mpmath.mpf(0.5)) if isinstance(f, sympy.cos) \
                    else (mpmath.mpc(0, -0.5), mpmath.mpc(0, 0.5))
                parts = [(a + sympy.I * w, v * up) for a, v in parts] + \
                    [(a - sympy.I * w, v * down) for a, v in parts]
            else:
                raise _NotFast
        for a, v in parts:
            group = groups.setdefault(a, {})
            group[k] = group.get(k, 0) + v
    return _merged((_mp(a, digits), p) for a, p in groups.items())


def _merged(pairs):
    """``{a: {k: c}}`` from (a, {k: c}) pairs, adding the coefficients of
    exponents that are equal as numbers (as ``-1`` and ``-1.0``)."""
    out = {}
    for a, p in pairs:
        q = out.setdefault(a, {})
        for k, c in p.items():
            q[k] = q.get(k, 0) + c
    return out


def numeric_exp_terms(expr, digits=30):
    """``{a: {k: c}}`` with ``expr = sum c t^k e^{a t}``, as mpmath numbers
    (memoised: a response is read by several checks; the caller gets copies)."""
    hit = _numeric_exp_terms(expr, digits)
    mpmath.mp.dps = digits
    return {a: dict(p) for a, p in hit.items()}


@functools.lru_cache(maxsize=256)
def _numeric_exp_terms(expr, digits):
    """``{a: {k: c}}`` with ``expr = sum c t^k e^{a t}``, as mpmath numbers.

    A fast reading of the forms a response takes (numbers times powers of t,
    exponentials, sines and cosines of multiples of t); anything else goes
    through :func:`exp_poly_terms`.
    """
    mpmath.mp.dps = digits
    if isinstance(expr, int):
        expr = sympy.Integer(expr)
    elif isinstance(expr, float):
        expr = sympy.Float(expr, digits)
    try:
        return _fast_exp_terms(expr, digits)
    except _NotFast:
        pass
    pairs = []
    for a, P in exp_poly_terms(expr).items():
        coeffs = sympy.Poly(P, t).all_coeffs()[::-1]
        pairs.append((_mp(a, digits), {k: _mp(c, digits) for k, c in enumerate(coeffs)
                                       if c != 0}))
    return {a: p for a, p in _merged(pairs).items() if p}


def sample(expr, ts):
    """Values (a real numpy array) of an exponential polynomial at the times
    ``ts``, in double precision: for sketches and peak search."""
    import numpy as np
    ts = np.asarray(ts, dtype=float)
    total = np.zeros(ts.shape, dtype=complex)
    for a, poly in numeric_exp_terms(expr).items():
        p = np.zeros(ts.shape, dtype=complex)
        top = max(poly)
        for k in range(top, -1, -1):              # Horner in t
            p = p * ts + complex(poly.get(k, 0))
        total += p * np.exp(complex(a) * ts)
    return total.real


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
                for r in f.nroots(n=NUMERIC_DIGITS, maxsteps=500):
                    _classify(r, m, real, pairs, numeric=True)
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
        real, upper, lower = [], [], []
        for z in roots:
            if abs(z.imag) < tol * max(1, abs(z)):
                real.append(sympy.Float(z.real, NUMERIC_DIGITS))
            elif z.imag > 0:
                upper.append(z)
            else:
                lower.append(z)
        if len(upper) != len(lower):
            return None
        pairs = [(sympy.Float(z.real, NUMERIC_DIGITS), sympy.Float(z.imag, NUMERIC_DIGITS))
                 for z in upper]
    return real, pairs


def _classify(r, m, real, pairs, numeric=False):
    re, im = r.as_real_imag()
    if numeric:
        tol = sympy.Float(10) ** (-(NUMERIC_DIGITS - 8)) * max(1, abs(r))
        if abs(im) < tol:
            real.append((sympy.Float(re, NUMERIC_DIGITS), m))
        elif im > 0:
            pairs.append(((sympy.Float(re, NUMERIC_DIGITS), sympy.Float(im, NUMERIC_DIGITS)), m))
        return
    re, im = sympy.radsimp(sympy.nsimplify(re) if re.is_Float else re), sympy.radsimp(im)
    if im == 0:
        real.append((re, m))
    elif (im > 0) is sympy.true or im.is_positive:
        pairs.append(((re, im), m))


def exp_poly_terms(expr):
    """Split ``expr(t)`` into ``{a: P(t)}`` with ``expr = sum P(t) e^{a t}``.

    Raises SolveError when expr is not an exponential polynomial.

    >>> exp_poly_terms(3 + t * sympy.exp(-2 * t))
    {0: 3, -2: t}
    """
    expr = sympy.Integer(expr) if isinstance(expr, int) else expr
    e = sympy.expand(expr.rewrite(sympy.exp), power_exp=True)
    out = {}
    for term in sympy.Add.make_args(e):
        a = sympy.Integer(0)
        poly = sympy.Integer(1)
        for f in sympy.Mul.make_args(term):
            if isinstance(f, sympy.exp) or (f.is_Pow and f.base == sympy.E):
                arg = f.exp if f.is_Pow else f.args[0]
                lin = sympy.Poly(sympy.expand(arg), t) if arg.has(t) else None
                if lin is None:
                    poly *= f
                    continue
                if lin.degree() > 1:
                    raise NoClosedForm(f"the input term {term} is not an exponential polynomial")
                c1, c0 = (lin.all_coeffs() + [0])[:2] if lin.degree() == 1 else (0, arg)
                a += c1
                poly *= sympy.exp(c0)
            else:
                if f.has(t) and not (f.is_polynomial(t)):
                    raise NoClosedForm(f"the input term {term} is not an exponential polynomial")
                poly *= f
        out[a] = out.get(a, 0) + poly
    return {a: sympy.expand(p) for a, p in out.items() if sympy.expand(p) != 0}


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


def solve_linear_ode(coeffs, forcing, initial, *, symbolic=False, hint=None):
    """Solve ``sum coeffs[k] y^(k) = forcing`` on t > 0 with
    ``y^(k)(0+) = initial[k]``.

    >>> sol = solve_linear_ode([2, 5], 10, [0])
    >>> sol.response
    5 - 5*exp(-2*t/5)
    """
    n = len(coeffs) - 1
    while n > 0 and coeffs[n] == 0:
        n -= 1
    coeffs = list(coeffs[:n + 1])
    if n == 0:
        y = sympy.expand(forcing / coeffs[0])
        return OdeSolution(Roots([], [], True, symbolic), y, sympy.Integer(0), {}, y, forcing)
    roots = char_roots(coeffs, symbolic=symbolic, hint=hint)
    yp = particular_solution(coeffs, forcing) if forcing != 0 else sympy.Integer(0)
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
    A = sympy.Matrix(rows)
    b = sympy.Matrix(rhs)
    if roots.exact:
        sol = A.LUsolve(b)
        sol = [sympy.radsimp(sympy.cancel(x)) if not symbolic else sympy.factor(sympy.cancel(x))
               for x in sol]
    else:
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
    if not roots.exact:
        big = max([abs(x) for x in sol] + [sympy.Integer(1)])
        sol = [sympy.Integer(0) if abs(x) < big * sympy.Float("1e-20") else _clean(x)
               for x in sol]
        yp = _clean(yp)           # (the basis functions are rounded with y below)
    constants = dict(zip(consts, sol))
    y = yp + sum((c * f for c, f in zip(sol, basis)), sympy.Integer(0))
    if not roots.exact:
        y = _clean(sympy.expand(y))
    if symbolic:
        y = tidy(y)
        yp = tidy(yp)
    return OdeSolution(roots, yp, yh, constants, y, forcing)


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
