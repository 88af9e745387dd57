"""Responses to inputs that are not exponential polynomials.

Undetermined coefficients need a forcing ``sum P(t) e^{a t}``. For the rest
g(t) of a forcing (``1/(1+t)``, ``sqrt(t)``, ``exp(-t**2)``, ...) the
particular solution with zero initial values is the convolution with the
impulse response h of ``q(D) = a_n D^n + ... + a_0``::

    y_c(t) = integral_0^t h(t - tau) g(tau) dtau,

h the homogeneous solution with ``h(0) = ... = h^(n-2)(0) = 0`` and
``h^(n-1)(0) = 1/a_n``. ``y_c`` and its first n-1 derivatives vanish at
t = 0, so the constants of the homogeneous solution fit as for any input.

The integral is taken mode by mode: with ``h = sum P_r(t) e^{r t}`` each
term needs ``integral_0^t tau^l e^{-r tau} g(tau) dtau``. A rational g is
split into partial fractions with each pole moved to the origin (sympy's
integrator misses ``e^{2 tau}/(1 + tau)`` but not ``e^{2u}/u``); the rest
goes to sympy's rule-based ``manualintegrate`` (fast and deterministic).
The results are in the special functions it knows: the exponential
integral Ei, erf, the incomplete gamma functions, ...

Where a term has no such antiderivative the response is a
:class:`~symdyn.numresponse.NumericResponse`: the same convolution
evaluated numerically.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import sympy

from ..lazyimport import lazy
from ..model.elements import t
from .exppoly import NoClosedForm, exp_poly_terms, is_exp_poly
from .numresponse import TAU, NumericResponse, function_derivatives, integral_expr

# sympy's rule-based integrator, imported when first needed (it costs as much
# as a tenth of importing sympy, and most problems never call it)
_integrals = lazy("sympy.integrals.manualintegrate")

__all__ = ["Convolution", "split_forcing", "convolve", "special_functions", "SPECIAL",
           "CHECK_TIMES"]

_U = sympy.Dummy("u")

#: The special functions a convolution may come out in, and their names in words.
SPECIAL = {
    "Ei": "the exponential integral Ei", "expint": "the generalised exponential integral E_n",
    "E1": "the exponential integral E_1", "li": "the logarithmic integral li",
    "erf": "the error function erf", "erfc": "the complementary error function erfc",
    "erfi": "the imaginary error function erfi",
    "uppergamma": "the upper incomplete gamma function",
    "lowergamma": "the lower incomplete gamma function",
    "Si": "the sine integral Si", "Ci": "the cosine integral Ci",
    "Shi": "the hyperbolic sine integral Shi", "Chi": "the hyperbolic cosine integral Chi",
    "fresnels": "the Fresnel integral S", "fresnelc": "the Fresnel integral C",
}

#: Times, in units of the slowest mode's time scale, at which a closed form
#: is compared with the quadrature before it is kept.
CHECK_TIMES = (0.07, 0.37, 1.9, 4.1, 7.3)

# Errors sympy's integrator and partial fractions may raise on forms they do not do.
_SYMPY_FAILURES = (NotImplementedError, ValueError, TypeError, ZeroDivisionError,
                   AttributeError, RecursionError, sympy.PolynomialError,
                   sympy.polys.polyerrors.CoercionFailed)


@dataclass
class Convolution:
    """The part of a response driven by the non-exponential-polynomial rest of the forcing.

    ``impulse``: h(t); ``rest``: g(t); ``integral``: the unevaluated
    convolution integral (for the sheet); ``closed``: its closed form, or
    None when it is computed numerically; ``functions``: the special
    functions in the closed form, by name; ``exp_particular``: the particular
    solution of the exponential-polynomial rest of the forcing.
    """

    impulse: sympy.Expr
    rest: sympy.Expr
    integral: sympy.Expr
    closed: sympy.Expr | None
    functions: list
    exp_particular: sympy.Expr | None = None    # the undetermined-coefficients part, set by the solver


def split_forcing(forcing):
    """``(exp_part, rest)``: the exponential-polynomial terms of the forcing and the others.

    >>> split_forcing(3 + 1 / (1 + t))
    (3, 1/(t + 1))
    """
    forcing = sympy.Integer(forcing) if isinstance(forcing, int) else forcing
    exp_part, rest = [], []          # each summed once (adding term by term is quadratic)
    for term in sympy.Add.make_args(sympy.expand(forcing)):
        if is_exp_poly(term):
            exp_part.append(term)
        else:
            rest.append(_factored(term))
    return sympy.Add(*exp_part), sympy.Add(*rest)


def _factored(term):
    """A term as a product again: expand writes ``e^{-t}/(1 + t)`` as
    ``1/(t e^t + e^t)``, which hides its rational part."""
    try:
        return sympy.factor(term)
    except _SYMPY_FAILURES:
        return term


def special_functions(expr):
    """Names of the special functions in ``expr`` (sorted; ``expint(1, z)``,
    which is how sympy holds ``E1(z)``, as E1)."""
    names = set()
    for f in expr.atoms(sympy.Function):
        name = type(f).__name__
        if name == "expint" and f.args[0] == 1:
            name = "E1"
        if name in SPECIAL:
            names.add(name)
    return sorted(names)


# -- the closed form ---------------------------------------------------------
#
# Every integral is ``integral_0^t tau^l e^{c tau} g(tau) dtau`` (c = -r for a
# mode e^{r t} of h). The integrand's terms are read with a generic rate
# ``_C`` in place of c and sorted into three classes:
#
# * ``e^{c1 tau} R(tau)``, R rational: partial fractions; a pole term
#   ``A/(tau - p)^m`` becomes ``A e^{c1 p} integral e^{c1 u}/u^m du`` (u = tau - p),
#   which is Ei (m = 1; by parts for m > 1), a polynomial term is elementary;
# * ``P(tau) e^{a tau^2 + b tau}``: erf, by the recurrence
#   ``I_k = tau^(k-1) e^Q/(2a) - (k-1)/(2a) I_(k-2) - b/(2a) I_(k-1)``;
# * anything else: sympy's manualintegrate with the generic rate (memoised,
#   so every mode and the symbolic route share one call), c put in after.

_C = sympy.Dummy("c")


def _generic(F):
    """An antiderivative without its special cases: a Piecewise whose first
    branch holds for nonzero parameters gives that branch; None if other."""
    if isinstance(F, sympy.Piecewise):
        expr, cond = F.args[0]
        if isinstance(cond, sympy.Ne) or (isinstance(cond, sympy.And) and all(
                isinstance(c, sympy.Ne) for c in cond.args)):
            return _generic(expr)
        return None
    if F.has(sympy.Piecewise):
        return None
    return F


@functools.lru_cache(maxsize=512)
def _antiderivative(f):
    """An integral-free antiderivative in TAU of f (rule-based), or None."""
    try:
        F = _integrals.manualintegrate(f, TAU)
    except _SYMPY_FAILURES:
        return None
    if F.has(sympy.Integral):
        return None
    return _generic(F)


def _finite(v):
    return not v.has(sympy.zoo, sympy.nan, sympy.oo, -sympy.oo)


def _between(F, x, a, b):
    """``F(b) - F(a)``, or None when F is not finite at a."""
    Fa = F.subs(x, a)
    if not _finite(Fa):
        return None
    return F.xreplace({x: b}) - Fa


def _split_exp(term):
    """``(E, R)`` with term = e^E R (every exponential gathered into E)."""
    E, R = sympy.Integer(0), sympy.Integer(1)
    for f in sympy.Mul.make_args(term):
        if isinstance(f, sympy.exp):
            E += f.args[0]
        elif f.is_Pow and isinstance(f.base, sympy.exp) and not f.exp.has(TAU):
            E += f.base.args[0] * f.exp
        else:
            R *= f
    return sympy.expand(E), R


def _pole(piece):
    """``(A, p, m)`` with piece = A (tau - p)^-m, m >= 1; None for any other form."""
    A, rest = piece.as_independent(TAU, as_Add=False)
    base, m = (rest.base, -rest.exp) if rest.is_Pow else (rest, sympy.Integer(-1))
    if not (m.is_Integer and m > 0) or not base.is_polynomial(TAU):
        return None
    lin = sympy.Poly(base, TAU)
    if lin.degree() != 1:
        return None
    a1, a0 = lin.all_coeffs()
    return A / a1 ** m, -a0 / a1, int(m)


def _complex(x):
    """A t-free sympy number as a Python complex, or None when symbolic."""
    if not x.is_number:
        return None
    return complex(sympy.N(x, 20))


def _on_path(p):
    """True when a pole p lies on the path of integration 0 <= tau (numeric p)."""
    v = _complex(p)
    return v is not None and abs(v.imag) <= 1e-12 * max(1.0, abs(v)) and v.real >= 0


def _ei_crosses_cut(c1, p):
    """True when ``z = c1 (tau - p)``, tau >= 0, meets Ei's branch cut (the
    negative real axis) other than along it: then ``-E1(-z)``, cut on the
    positive real axis (a line meets the real axis once), is the antiderivative."""
    z0, d = _complex(-c1 * p), _complex(c1)
    if z0 is None or d is None or d.imag == 0:
        return False                   # symbolic, or a path parallel to the real axis
    if z0.imag == 0:
        return z0.real < 0             # leaving the cut at once
    if (z0.imag > 0) == (d.imag > 0):
        return False                   # moving away from the real axis
    return z0.real - z0.imag * d.real / d.imag < 0


def _pole_integral(c1, p, m):
    """``integral_0^t e^{c1 (tau - p)} / (tau - p)^m dtau``: with u = tau - p,
    ``G_1 = Ei(c1 u)`` (or ``-E1(-c1 u)``, :func:`_ei_crosses_cut`), ``log u``
    for c1 = 0, and by parts
    ``G_m = -e^{c1 u}/((m-1) u^(m-1)) + c1/(m-1) G_(m-1)``."""
    u0, u1 = -p, t - p
    if c1 == 0:
        if m == 1:
            return sympy.log(u1) - sympy.log(u0)
        return -(u1 ** (1 - m) - u0 ** (1 - m)) / (m - 1)
    if _ei_crosses_cut(c1, p):
        total = -sympy.E1(-c1 * u1) + sympy.E1(-c1 * u0)
    else:
        total = sympy.Ei(c1 * u1) - sympy.Ei(c1 * u0)
    for k in range(2, m + 1):
        total = -(sympy.exp(c1 * u1) / u1 ** (k - 1) - sympy.exp(c1 * u0) / u0 ** (k - 1)) \
            / (k - 1) + c1 / (k - 1) * total
    return total


def _poly_exp_integral(c1, k):
    """``integral_0^t tau^k e^{c1 tau} dtau`` (elementary)."""
    if c1 == 0:
        return t ** (k + 1) / (k + 1)
    F = sympy.exp(c1 * TAU) * sum((-1) ** j * sympy.ff(k, j) * TAU ** (k - j) / c1 ** (j + 1)
                                  for j in range(k + 1))
    return F.xreplace({TAU: t}) - F.subs(TAU, 0)


def _rational_exp(c1, c0, R, g):
    """``integral_0^t e^{c1 tau + c0} R(tau) dtau`` for a rational R, or None:
    partial fractions, each pole by :func:`_pole_integral`. A pole on the
    path: the input is unbounded there (NoClosedForm), unless the whole
    input g is bounded (a removable singularity, as sin(t)/t), then None."""
    try:
        parts = _partial_fractions(R)
    except _SYMPY_FAILURES:
        return None
    total = sympy.Integer(0)
    for piece in parts:
        if not piece.has(TAU) or piece.is_polynomial(TAU):
            total += sum((coeff * _poly_exp_integral(c1, k) for (k,), coeff in
                          sympy.Poly(piece, TAU).terms()), sympy.Integer(0))
            continue
        pole = _pole(piece)
        if pole is None:
            return None
        A, p, m = pole
        if _on_path(p):
            try:
                bounded = _finite(sympy.limit(g, t, p, "+"))
            except _SYMPY_FAILURES:
                bounded = False
            if bounded:
                return None
            raise NoClosedForm(f"the input is unbounded at t = {float(sympy.re(p)):g}")
        total += A * sympy.exp(c1 * p) * _pole_integral(c1, p, m)
    return sympy.exp(c0) * total


def _gauss_integral(a, b, c0, P):
    """``integral_0^t P(tau) e^{a tau^2 + b tau + c0} dtau`` for a polynomial P
    (a != 0): erf for ``tau^0``, the recurrence above for higher powers."""
    Q = a * TAU ** 2 + b * TAU
    w = sympy.sqrt(-a)
    base = sympy.sqrt(sympy.pi) / (2 * w) * sympy.exp(-b ** 2 / (4 * a)) * \
        sympy.erf(w * (TAU + b / (2 * a)))
    anti = [base]                                    # antiderivatives of tau^k e^Q
    for k in range(1, sympy.degree(P, TAU) + 1):
        prev2 = anti[k - 2] if k >= 2 else sympy.Integer(0)
        anti.append(TAU ** (k - 1) * sympy.exp(Q) / (2 * a) - (k - 1) / (2 * a) * prev2
                    - b / (2 * a) * anti[k - 1])
    F = sum((coeff * anti[k] for (k,), coeff in sympy.Poly(P, TAU).terms()), sympy.Integer(0))
    return sympy.exp(c0) * (F.xreplace({TAU: t}) - F.subs(TAU, 0))


def _rewrite_trig(g):
    return g.rewrite([sympy.sin, sympy.cos, sympy.sinh, sympy.cosh], sympy.exp)


def _distribute(expr):
    """The terms of ``expr`` with products of sums multiplied out, never
    touching a denominator (sympy's expand would write ``e^{-t}/(1 + t)``
    as ``1/(t e^t + e^t)``)."""
    if expr.is_Add:
        return [x for a in expr.args for x in _distribute(a)]
    if expr.is_Mul:
        terms = [sympy.Integer(1)]
        for f in expr.args:
            terms = [a * b for a in terms for b in _distribute(f)]
        return terms
    if expr.is_Pow and expr.base.is_Add and expr.exp.is_Integer and 1 < expr.exp <= 8:
        return _distribute(sympy.Mul(*[expr.base] * int(expr.exp), evaluate=False))
    return [expr]


@functools.lru_cache(maxsize=256)
def _generic_terms(l, g):
    """The terms of ``tau^l e^{_C tau} g(tau)`` as ``(E, R)``: term = e^E R,
    each term's exponentials gathered into one."""
    integrand = TAU ** l * sympy.exp(_C * TAU) * _rewrite_trig(g.xreplace({t: TAU}))
    return tuple(_split_exp(term) for term in _distribute(integrand))


@functools.lru_cache(maxsize=256)
def _partial_fractions(R):
    """The partial fractions of a rational R over the complex numbers: over
    the rationals first (fast), then each irreducible denominator of degree
    > 1 split into its roots."""
    out = []
    for piece in sympy.Add.make_args(sympy.apart(R, TAU)):
        _, den = piece.as_numer_denom()
        if sympy.degree(den, TAU) > 1 and any(
                sympy.degree(f, TAU) > 1 for f, _ in sympy.factor_list(den, TAU)[1]):
            out += sympy.Add.make_args(sympy.apart(piece, TAU, full=True).doit())
        else:
            out.append(piece)
    return tuple(out)


def _moment(c, l, g):
    """``integral_0^t tau^l e^{c tau} g(tau) dtau`` in closed form, or None."""
    total = sympy.Integer(0)
    for E, R in _generic_terms(l, g):
        part = None
        degree = sympy.degree(E, TAU) if E.is_polynomial(TAU) else None
        if degree is not None and degree <= 1 and R.is_rational_function(TAU) and \
                not R.is_polynomial(TAU):
            part = _rational_exp(E.coeff(TAU, 1).xreplace({_C: c}),
                                 E.coeff(TAU, 0).xreplace({_C: c}), R, g)
        elif degree == 2 and R.is_polynomial(TAU):
            part = _gauss_integral(E.coeff(TAU, 2), E.coeff(TAU, 1).xreplace({_C: c}),
                                   E.coeff(TAU, 0).xreplace({_C: c}), R)
        elif degree is not None and degree <= 1 and R.is_polynomial(TAU):
            c1 = E.coeff(TAU, 1).xreplace({_C: c})
            part = sympy.exp(E.coeff(TAU, 0).xreplace({_C: c})) * sum(
                (coeff * _poly_exp_integral(c1, k) for (k,), coeff in
                 sympy.Poly(R, TAU).terms()), sympy.Integer(0))
        if part is None:
            term = sympy.exp(E) * R
            F = _antiderivative(term.xreplace({_C: c}) if c == 0 else term)
            if F is not None:
                part = _between(F.xreplace({_C: c}), TAU, 0, t)
        if part is None:
            return None
        total += part
    return total


def _closed(h, g):
    """``integral_0^t h(t - tau) g(tau) dtau`` in closed form, or None:
    ``h(t - tau) = sum p_k (t - tau)^k e^{r (t - tau)}``, the binomial
    expansion of ``(t - tau)^k`` leaving the moments of :func:`_moment`."""
    total = sympy.Integer(0)
    moments = {}
    for r, P in exp_poly_terms(h).items():
        for k, pk in enumerate(sympy.Poly(P, t).all_coeffs()[::-1]):
            if pk == 0:
                continue
            for l in range(k + 1):
                if (r, l) not in moments:
                    moments[r, l] = _moment(-r, l, g)
                if moments[r, l] is None:
                    return None
                total += pk * sympy.binomial(k, l) * (-1) ** l * t ** (k - l) * \
                    sympy.exp(r * t) * moments[r, l]
    return sympy.Add(*[sympy.powsimp(x, combine="exp") for x in sympy.Add.make_args(total)])


def convolve(h, g, lead, order, *, symbolic=False):
    """The :class:`Convolution` of the impulse response h with the rest g of
    the forcing. A closed form is kept only when it agrees with the
    numeric convolution at :data:`CHECK_TIMES` (numeric problems; a branch cut
    crossed by a special function would show there); ``lead`` is a_n and
    ``order`` n."""
    closed = _closed(h, g)
    if closed is not None and not symbolic and not closed.free_symbols <= {t}:
        closed = None
    if closed is not None and not symbolic:
        ref = NumericResponse(sympy.Integer(0), h, g, lead, order)
        rates = [abs(complex(sympy.N(r, 20))) for r in exp_poly_terms(h)]
        slow = min([r for r in rates if r > 1e-12] + [1.0])
        times = [x / slow for x in CHECK_TIMES]
        want = ref.sample(times)          # (Gauss-Legendre: a jump would be O(1))
        try:
            got = [row[0].real for row in function_derivatives(closed, 0, times, 16)]
        except (TypeError, ValueError, ZeroDivisionError, OverflowError):
            got = [float("nan")]
        scale = max([abs(v) for v in want] + [1e-300])
        if not max(abs(a - b) for a, b in zip(got, want)) <= 1e-8 * scale:
            closed = None
    return Convolution(h, g, integral_expr(h, g), closed,
                       special_functions(closed) if closed is not None else [])


