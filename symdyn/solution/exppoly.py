"""Exponential polynomials ``sum P_k(t) e^{a_k t}``: reading them and
evaluating them (with their derivatives) in closed form.

Every response of an ODE with an exponential-polynomial input is one; the
other responses (:mod:`symdyn.convolution`) are built on these.
"""

from __future__ import annotations

import functools
import math

import mpmath
import sympy

from ..lazyimport import lazy
from ..model.elements import t
from ..errors import SolveError

np = lazy("numpy")

__all__ = ["NoClosedForm", "MAX_SYMBOLIC_EXPONENTIALS", "MAX_SYMBOLIC_FORCING",
           "symbolic_cost_refused", "exp_poly_terms", "numeric_exp_terms", "exp_poly_derivatives",
           "exp_poly_ode_table", "exp_poly_sample", "is_exp_poly", "at_zero_plus"]


#: A response in the parameters' symbols is attempted only for a forcing of
#: at most this many exponentials (a sinusoid is two) ...
MAX_SYMBOLIC_EXPONENTIALS = 8
#: ... and at most this sum of (degree + 1)^2 over them (t^3 e^{-t}: 16; a
#: symbolic fit of t^4 e^{-t} took 6 s, of six sinusoids 7 s, of t^6 e^{-t}
#: more than a minute); past it the response is given in numbers only.
MAX_SYMBOLIC_FORCING = 16


class NoClosedForm(SolveError):
    """No closed form here: an expression that is not an exponential
    polynomial, or an integral sympy does not do."""


def symbolic_cost_refused(forcing):
    """Raise :class:`NoClosedForm` when the exponential-polynomial part of
    ``forcing`` is too large for a response in symbols (see
    :data:`MAX_SYMBOLIC_FORCING`); the numeric response is unaffected.

    >>> symbolic_cost_refused(t**3 * sympy.exp(-t))        # cost 16
    >>> try:
    ...     symbolic_cost_refused(t**4 * sympy.exp(-t))    # cost 25
    ... except NoClosedForm as exc:
    ...     print(exc.message[:52])
    the input is too large for a response in the symbols
    """
    terms = []
    for term in sympy.Add.make_args(sympy.expand(forcing)):
        try:
            terms.append(exp_poly_terms(term))
        except (NoClosedForm, sympy.PolynomialError):
            continue                 # the convolution's part: not counted here
    degrees = {}
    for split in terms:
        for a, p in split.items():
            d = sympy.degree(p, t) if p.has(t) else 0
            degrees[a] = max(degrees.get(a, 0), d)
    cost = sum((d + 1) ** 2 for d in degrees.values())
    if len(degrees) > MAX_SYMBOLIC_EXPONENTIALS or cost > MAX_SYMBOLIC_FORCING:
        raise NoClosedForm(f"the input is too large for a response in the symbols (its terms "
                           f"have a cost of {cost}, the limit is {MAX_SYMBOLIC_FORCING}): it is "
                           "given in numbers only")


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
                if not arg.has(t):
                    poly *= f
                    continue
                if not arg.is_polynomial(t):
                    raise NoClosedForm(f"the input term {term} is not an exponential polynomial")
                lin = sympy.Poly(sympy.expand(arg), t)
                if lin.degree() > 1:
                    raise NoClosedForm(f"the input term {term} is not an exponential polynomial")
                c1, c0 = (lin.all_coeffs() + [0])[:2] if lin.degree() == 1 else (0, arg)
                a += c1
                poly *= sympy.exp(c0)
            else:
                if f.has(t) and not (f.is_polynomial(t)):
                    raise NoClosedForm(f"the input term {term} is not an exponential polynomial")
                poly *= f
        out.setdefault(a, []).append(poly)     # one Add per exponent (adding one by one
    out = {a: sympy.expand(sympy.Add(*ps)) for a, ps in out.items()}   # is quadratic)
    return {a: p for a, p in out.items() if p != 0}


def at_zero_plus(expr):
    """``expr(0+)``: its value at t = 0, or the limit from the right where
    that is undefined (``sin(t)/t``); may be infinite.

    >>> at_zero_plus(sympy.sin(t) / t), at_zero_plus(1 / (1 + t))
    (1, 1)
    """
    if not isinstance(expr, sympy.Basic):
        return sympy.Integer(expr)
    v = expr.subs(t, 0)
    if v.has(sympy.nan, sympy.zoo):
        v = sympy.limit(expr, t, 0, "+")
    return v


def is_exp_poly(expr):
    """True when ``expr`` is an exponential polynomial in t.

    >>> is_exp_poly(t * sympy.exp(-t) * sympy.cos(2 * t)), is_exp_poly(1 / (1 + t))
    (True, False)
    """
    try:
        exp_poly_terms(expr)
    except (NoClosedForm, sympy.PolynomialError):
        return False
    return True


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
    return {a: dict(p) for a, p in hit.items()}


@functools.lru_cache(maxsize=256)
def _numeric_exp_terms(expr, digits):
    """``{a: {k: c}}`` with ``expr = sum c t^k e^{a t}``, as mpmath numbers.

    A fast reading of the forms a response takes (numbers times powers of t,
    exponentials, sines and cosines of multiples of t); anything else goes
    through :func:`exp_poly_terms`.
    """
    with mpmath.workdps(digits):
        return _read_exp_terms(expr, digits)


def _read_exp_terms(expr, digits):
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


def exp_poly_derivatives(expr, kmax, times, digits=30):
    """``[[y^(k)(t) for k in 0..kmax] for t in times]`` of an exponential
    polynomial, in closed form and ``digits``-digit arithmetic:
    d^k (P e^{a t}) = e^{a t} sum_m C(k,m) a^(k-m) P^(m)."""
    with mpmath.workdps(digits):
        return _exp_poly_derivatives(expr, kmax, times, digits)


def _exp_poly_derivatives(expr, kmax, times, digits):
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


def exp_poly_ode_table(expr, lhs, times, digits):
    """What the checks of a high-order response need, without its n
    derivatives at every time: for ``y = sum_a c_a e^{a t}`` (no powers of
    t; else None) and the ODE ``sum_k lhs[k] y^(k) = g``, returns
    ``(at_zero, values, sides, scales)``: ``y^(k)(0)`` for k <= n, ``y(x)``
    and the left side ``sum_k lhs[k] y^(k)(x) = sum_a c_a q(a) e^{a x}``
    (q the characteristic polynomial) at each time, in ``digits``-digit
    arithmetic, and each time's largest term ``|lhs[k] y^(k)(x)|`` in double
    precision (the scale of the residual). O(n) per term and time, not
    O(n^2): 7 times the derivatives up to order 128 took 1.6 s."""
    with mpmath.workdps(digits):
        groups = numeric_exp_terms(expr, digits)
        if any(set(p) != {0} for p in groups.values() if p):
            return None
        n = len(lhs) - 1
        qs = [_mp(c, digits) for c in lhs]
        terms = [(a, p[0]) for a, p in groups.items() if p]
        at_zero = [mpmath.mpc(0)] * (n + 1)
        side = []
        for a, c in terms:
            v, q = c, mpmath.mpc(0)
            for k in range(n + 1):
                at_zero[k] += v
                q += qs[k] * v
                v *= a
            side.append(q)                        # c q(a)
        values, sides = [], []
        for x in times:
            xt = mpmath.mpf(x)
            es = [mpmath.exp(a * xt) for a, _ in terms]
            values.append(complex(sum((c * e for (_, c), e in zip(terms, es)), mpmath.mpc(0))))
            sides.append(complex(sum((q * e for q, e in zip(side, es)), mpmath.mpc(0))))
        at_zero = [complex(v) for v in at_zero]
        a = np.array([complex(a) for a, _ in terms])
        c = np.array([complex(c) for _, c in terms])
    lhs_d = np.array([float(v) for v in lhs])
    scales = []
    with np.errstate(over="ignore", invalid="ignore"):
        powers = a[None, :] ** np.arange(n + 1)[:, None]       # a^k, (n+1) x terms
    if not np.all(np.isfinite(powers)):
        return None                       # past double precision's range: the long way
    with np.errstate(over="ignore", invalid="ignore"):
        for x in times:
            col = powers @ (c * np.exp(a * float(x)))        # y^(k)(x), k = 0..n
            big = np.abs(lhs_d * col)
            scales.append(float(big[np.isfinite(big)].max(initial=0.0)))
    return at_zero, values, sides, scales


def exp_poly_sample(expr, ts):
    """Values (a real numpy array) of an exponential polynomial at the times
    ``ts``, in double precision: for sketches and peak search."""
    ts = np.asarray(ts, dtype=float)
    total = np.zeros(ts.shape, dtype=complex)
    for a, poly in numeric_exp_terms(expr).items():
        p = np.zeros(ts.shape, dtype=complex)
        top = max(poly)
        for k in range(top, -1, -1):              # Horner in t
            p = p * ts + complex(poly.get(k, 0))
        total += p * np.exp(complex(a) * ts)
    return total.real
