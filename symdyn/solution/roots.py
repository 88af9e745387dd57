"""Characteristic roots: exact where the polynomial factors over the
rationals into factors of degree <= 2 (or, with symbols, where sympy finds
them), otherwise numeric to NUMERIC_DIGITS digits (numpy's estimates
polished by Newton's method in extended precision; mpmath's simultaneous
iteration for clustered roots). A numeric root that is round-off of an
exact zero is set to 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import mpmath
import sympy

from ..lazyimport import lazy
from ..errors import SolveError
from ..model.elements import t
from .exppoly import _mp, _NotFast
from ..derivation.ratroots import rational_roots

__all__ = ["Roots", "char_roots", "NUMERIC_DIGITS", "ZERO_ROOT", "fit_digits", "kept_digits"]

np = lazy("numpy")


#: Digits of numeric characteristic roots.
NUMERIC_DIGITS = 30
#: A characteristic polynomial of higher degree is not factored over the
#: rationals (sympy took 35 s at degree 50, a ladder of 50 RC sections, and
#: did not finish at 199): it is split into square-free parts, whose roots
#: are found numerically; up to this degree rational and quadratic factors
#: still give exact roots.
MAX_FACTORED_DEGREE = 24


def fit_digits(order):
    """The digits the constants of an ODE of this order are fitted with."""
    return NUMERIC_DIGITS + 2 * order


def kept_digits(order):
    """The significant digits a numeric response keeps: 16, and past order 20
    two more per order (its high derivatives at 0 are sums of terms far
    larger than themselves; the sheet prints fewer digits anyway)."""
    return 16 if order <= 20 else min(16 + 2 * (order - 20), fit_digits(order))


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
        # the rows form a (confluent) Vandermonde matrix, whose condition grows
        # like its roots' spread to the power n: numeric rows get a digit per
        # order beyond NUMERIC_DIGITS, so the fit is exact for the roots found
        digits = fit_digits(n)
        for r, m in self.real + self.generic:
            if not self.exact and isinstance(r, sympy.Float):
                r = sympy.Float(r, digits)
            for j in range(m):
                cols.append([math.perm(k, j) * r ** (k - j) if k >= j else 0
                             for k in range(n)])
        for (a, b), m in self.pairs:
            for j in range(m):
                if self.exact:
                    # D (e^{at} t^j cos, sin): real recursion, no complex powers
                    cols += _pair_derivatives(a, b, j, n)
                    continue
                with mpmath.workdps(digits):
                    z = mpmath.mpc(str(sympy.N(a, digits)), str(sympy.N(b, digits)))
                    vals = [int(math.perm(k, j)) * z ** (k - j) if k >= j else mpmath.mpc(0)
                            for k in range(n)]
                cols.append([sympy.Float(v.real, digits) for v in vals])
                cols.append([sympy.Float(v.imag, digits) for v in vals])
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


def _s():
    return sympy.Dummy("s")


def char_roots(coeffs, *, symbolic=False, hint=None, estimates=None):
    """The roots of ``sum coeffs[k] s^k``.

    ``estimates``: approximate roots to polish first (the eigenvalues of the
    state matrix: far closer, for a high order, than the roots numpy finds
    from the coefficients).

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
    _, factors = q.factor_list() if q.degree() <= MAX_FACTORED_DEGREE else q.sqf_list()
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
            if d > MAX_FACTORED_DEGREE:
                f, found = _rational_part(f, s)
                real += [(x, m) for x in found]
                if f.degree() <= 0:
                    continue
            found = _polished_roots(f, estimates)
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


def _rational_part(f, s):
    """``(cofactor, roots)``: the rational roots of the square-free ``f``
    (found modulo a prime and checked exactly, :mod:`symdyn.derivation.ratroots`), as
    NUMERIC_DIGITS-digit Floats like the numeric roots beside them, and ``f``
    divided by their linear factors."""
    if not (f.domain.is_ZZ or f.domain.is_QQ):
        return f, []                # irrational or floating coefficients: numeric roots
    _, prim = f.clear_denoms()
    prim = prim.primitive()[1]
    found = rational_roots(prim.all_coeffs())
    if not found:
        return f, []
    div = sympy.Poly(1, s)
    for q in found:
        div *= sympy.Poly(q.denominator * s - q.numerator, s)
    cof, rem = prim.div(div)
    if not rem.is_zero:             # cannot happen: each root was checked exactly
        return f, []
    return cof, [_snap(sympy.Rational(q.numerator, q.denominator), 1) for q in found]


def _polished_roots(f, estimates=None):
    """The roots of a square-free rational polynomial of degree > 2 to
    NUMERIC_DIGITS digits: estimates (``estimates``, else numpy's eigenvalue
    estimates from the coefficients), each polished by Newton's method in
    extended precision. Returns ``(real, pairs)`` as sympy Floats, or None
    when the estimates do not lead to distinct, converged roots (then
    mpmath's simultaneous iteration is used instead)."""
    coeffs = f.all_coeffs()
    n = f.degree()
    digits = NUMERIC_DIGITS + 15 + n // 2       # evaluation near a root cancels more
    # real roots spread over decades (an RC ladder of 50 sections) cancel
    # more still: past MAX_FACTORED_DEGREE, n and then 3 n digits more are
    # tried before mpmath's iteration (which took 35 s there)
    tries = [digits] if n <= MAX_FACTORED_DEGREE else [digits + n, digits + 3 * n]
    for given in ((True, False) if estimates is not None and len(estimates) >= n else (False,)):
        # from the state matrix's eigenvalues (good to about 10 digits),
        # Newton's steps converge at the base precision first (a chain of 64
        # masses: 4.6 s at 109 digits against 7.2 s at 237, the same roots)
        for d in ([digits] + tries if given and n > MAX_FACTORED_DEGREE else tries):
            found = _polished_at(coeffs, n, d, estimates if given else None)
            if found is not None:
                return found
    return None


def _polished_at(coeffs, n, digits, estimates):
    """The roots polished at ``digits`` of working precision from
    ``estimates`` (None: numpy's), or None."""
    with mpmath.workdps(digits):
        try:
            cs = [_mp(c, digits) for c in coeffs]
        except _NotFast:
            return None
        if any(isinstance(c, mpmath.mpc) for c in cs):
            return None
        ds = [c * (n - i) for i, c in enumerate(cs[:-1])]
        if estimates is not None:
            roots = _distinct([z for z in _newton_all(cs, ds, estimates) if z is not None])
            return _split_roots(roots) if len(roots) == n else None
        approx = _numpy_estimates(coeffs, n)
        if approx is None:
            return None
        roots = [_newton(cs, ds, r0) for r0 in approx]
        if any(z is None for z in roots) or len(_distinct(roots)) != n:
            return None
        return _split_roots(roots)


def _numpy_estimates(coeffs, n):
    """numpy's roots of the polynomial, with s = sigma z and sigma =
    |c_0 / c_n|^(1/n) balancing the coefficients."""
    try:
        logs = [math.log10(abs(c)) if c != 0 else None for c in coeffs]
        shift = (logs[-1] - logs[0]) / n if logs[0] is not None and logs[-1] is not None else 0.0
        scaled = [float(sympy.N(c, 20) * sympy.Float(10, 20) ** (shift * (n - i) - shift * n / 2))
                  for i, c in enumerate(coeffs)]
        approx = np.roots(scaled) * 10.0 ** shift
    except (OverflowError, ValueError, TypeError, np.linalg.LinAlgError):
        return None
    if len(approx) != n or not np.all(np.isfinite(approx)):
        return None
    return approx


def _newton_all(cs, ds, estimates):
    """Newton's method from each estimate in turn. The coefficients are real,
    so from the conjugate of an estimate it takes the conjugate steps: an
    estimate below the real axis whose conjugate is also an estimate gets
    the conjugate of that one's root, without iterating again (half the
    work for a state matrix's eigenvalues, which come in exact pairs)."""
    given = {complex(r) for r in estimates}
    done = {}

    def run(r0):
        if r0 not in done:
            done[r0] = _newton(cs, ds, r0)
        return done[r0]

    out = []
    for r in estimates:
        r0 = complex(r)
        if r0.imag < 0 and r0.conjugate() in given:
            z = run(r0.conjugate())
            out.append(None if z is None else mpmath.conj(z))
        else:
            out.append(run(r0))
    return out


def _newton(cs, ds, r0):
    """Newton's method from ``r0`` on the polynomial ``cs`` (derivative
    ``ds``), at the working precision; None when it does not converge."""
    eps = mpmath.mpf(10) ** (-(NUMERIC_DIGITS + 8))
    z = mpmath.mpc(complex(r0).real, complex(r0).imag)
    best, stalled = None, 0
    for _ in range(80):
        p, dp = mpmath.polyval(cs, z, derivative=True)
        if dp == 0:
            return None
        step = p / dp
        z -= step
        size = abs(step)
        if size <= eps * max(1, abs(z)):
            return z
        # near a root the step shrinks quadratically; one that has not
        # shrunk for 8 steps has hit the working precision's noise
        if best is None or size < best / 2:
            best, stalled = size, 0
        else:
            stalled += 1
            if stalled >= 8 and size < 1e-6 * max(1, abs(z)):
                return None
    return None


def _distinct(roots):
    """The roots, each once (two closer than 10^-(NUMERIC_DIGITS - 10) relative
    are one)."""
    sep = mpmath.mpf(10) ** (-(NUMERIC_DIGITS - 10))
    out = []
    for z in roots:
        if all(abs(z - w) > sep * max(1, abs(z)) for w in out):
            out.append(z)
    return out


def _split_roots(roots):
    """``(real, pairs)`` of distinct converged roots (None when the complex
    ones do not come in conjugate pairs)."""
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
