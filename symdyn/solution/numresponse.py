"""Evaluating responses: exponential polynomials in closed form, closed forms
with special functions through mpmath, and responses whose convolution
integral has no closed form (:class:`NumericResponse`) by quadrature.

A :class:`NumericResponse` is ``y(t) = closed(t) + integral_0^t h(t - tau)
g(tau) dtau`` with h the impulse response of the ODE and g the part of the
forcing that is no exponential polynomial (:mod:`symdyn.convolution`). With
``h = sum c_{a,j} s^j e^{a s}`` its values and derivatives need only
``J_{a,j}(x) = integral_0^x (x - tau)^j e^{a (x - tau)} g(tau) dtau``, by
adaptive Gauss-Legendre quadrature carried from one time to the next.
"""

from __future__ import annotations

import functools
import math

import mpmath
import sympy

from ..lazyimport import lazy
from ..model.elements import t
from ..errors import SolveError
from .exppoly import (_mp, at_zero_plus, exp_poly_derivatives, exp_poly_sample,
                      numeric_exp_terms)

np = lazy("numpy")

__all__ = ["NumericResponse", "derivative_values", "sample", "response_expr", "integral_expr",
           "function_derivatives", "TAU"]

#: The integration variable of the convolution integral.
TAU = sympy.Dummy("tau", positive=True)


def _finite(v):
    return not v.has(sympy.zoo, sympy.nan, sympy.oo, -sympy.oo)


def integral_expr(h, g):
    """The convolution integral of h and g, unevaluated (for the sheet)."""
    return sympy.Integral(h.xreplace({t: t - TAU}) * g.xreplace({t: TAU}), (TAU, 0, t))


def _mp_callable(expr):
    """``f(x)`` evaluating a t-expression with mpmath (sympy's own code
    generation from the engine's expression; evalf where it has no mpmath
    name)."""
    f = sympy.lambdify(t, expr, modules="mpmath")
    try:
        f(mpmath.mpf("0.5"))
    except (NameError, TypeError, AttributeError):
        return lambda x: _mp(sympy.N(expr.xreplace({t: sympy.Float(x, mpmath.mp.dps)}),
                                     mpmath.mp.dps), mpmath.mp.dps)
    except (ValueError, ZeroDivisionError, ArithmeticError):
        pass
    return f


def _np_callable(expr):
    """``f(array)`` evaluating a t-expression with numpy (mpmath point by point
    where numpy lacks a function)."""
    f = sympy.lambdify(t, expr, modules="numpy")
    x = np.linspace(0.25, 0.75, 3)
    try:
        with np.errstate(all="ignore"):
            np.broadcast_to(np.asarray(f(x), dtype=complex), x.shape)
    except (NameError, TypeError, AttributeError, ValueError):
        g = _mp_callable(expr)

        def f(xs):
            with mpmath.workdps(16):
                return np.array([complex(g(mpmath.mpf(float(v)))) for v in np.ravel(xs)])
        return f

    def vec(xs):
        with np.errstate(all="ignore"):
            return np.broadcast_to(np.asarray(f(xs), dtype=complex), np.shape(xs))
    return vec


def _mode_derivatives(modes, kmax):
    """``[{a: {j: c}}]``: the k-th derivative of ``sum c t^j e^{a t}``, k = 0..kmax."""
    out = [modes]
    for _ in range(kmax):
        nxt = {}
        for a, p in out[-1].items():
            q = {}
            for j, c in p.items():
                q[j] = q.get(j, 0) + a * c
                if j:
                    q[j - 1] = q.get(j - 1, 0) + j * c
            nxt[a] = q
        out.append(nxt)
    return out


@functools.lru_cache(maxsize=8)
def _gauss(n):
    """Nodes and weights of the n-point Gauss-Legendre rule on [-1, 1]."""
    return np.polynomial.legendre.leggauss(n)


class NumericResponse:
    """``y(t) = closed(t) + integral_0^t h(t - tau) g(tau) dtau`` with the
    integral computed numerically.

    ``closed`` (homogeneous solution and the exponential-polynomial part of
    the particular one) and ``h`` are exponential polynomials; ``expr`` is
    the whole response with the integral unevaluated, for the sheet.
    """

    def __init__(self, closed, h, g, lead, order):
        self.closed, self.h, self.g = closed, h, g
        self.lead, self.order = lead, order
        self.expr = closed + integral_expr(h, g)
        self._g_np = None
        self._g_derivs = {}

    def __repr__(self):
        return f"NumericResponse({self.expr})"

    def at_zero(self):
        """y(0+) (the integral vanishes there)."""
        return sympy.expand(self.closed.subs(t, 0))

    def _g_derivative(self, k):
        """``x -> g^(k)(x)`` (mpmath); at x = 0 the limit from the right."""
        if k not in self._g_derivs:
            d = sympy.diff(self.g, t, k)
            f = _mp_callable(d)
            v0 = at_zero_plus(d)
            at0 = _mp(v0, mpmath.mp.dps) if v0.is_number and _finite(v0) else mpmath.nan
            self._g_derivs[k] = lambda x: at0 if x == 0 else f(x)
        return self._g_derivs[k]

    def _modes(self):
        """``(rates, powers, coef)``: numpy arrays with ``h(s) = sum coef s^power e^{rate s}``."""
        modes = numeric_exp_terms(self.h)
        keys = [(a, j) for a, p in modes.items() for j in range(max(p) + 1)]
        return (np.array([complex(a) for a, _ in keys]), np.array([j for _, j in keys]),
                [complex(modes[a].get(j, 0)) for a, j in keys], keys, modes)

    def _integrals(self, times):
        """``J_{a,j}(x) = integral_0^x (x - tau)^j e^{a (x - tau)} g(tau) dtau`` at
        each time (rows) for each term of h (columns), complex: carried from
        one time to the next, ``J(b) = e^{a(b-x)} (binomial shift of J(x)) +
        integral_x^b``, each step by adaptive Gauss-Legendre quadrature
        (double precision)."""
        if self._g_np is None:
            self._g_np = _np_callable(self.g)
        rates, powers, *_ = self._modes()
        flat = np.asarray(times, dtype=float).ravel()
        out = np.zeros((len(flat), len(rates)), dtype=complex)
        J = np.zeros(len(rates), dtype=complex)
        at, scale = 0.0, [1e-300]
        for i in np.argsort(flat, kind="stable"):
            x = flat[i]
            if x > at:
                J = self._shift(J, rates, powers, x - at) + self._piece(at, x, rates, powers,
                                                                        scale)
                at = x
            out[i] = J if x > 0 else 0.0
        return out

    def values(self, times, kmax, digits=30):
        """``[[y^(k)(x) for k in 0..kmax] for x in times]`` (complex):
        ``y_c^(k)(x) = integral_0^x h^(k)(x - tau) g(tau) dtau + sum_{i=n-1}^{k-1}
        h^(i)(0) g^(k-1-i)(x)``, the integrals by :meth:`_integrals` (so
        about 13 digits, whatever ``digits``)."""
        base = exp_poly_derivatives(self.closed, kmax, times, digits)
        _, _, _, keys, modes = self._modes()
        J = self._integrals(times)
        n = self.order
        with mpmath.workdps(digits):
            dh = _mode_derivatives(modes, kmax + 1)
            h0 = [sum(p.get(0, 0) for p in d.values()) for d in dh]
            if n - 1 < len(h0):
                h0[n - 1] = 1 / _mp(self.lead, digits)  # exactly, not from the fitted h
            rows = [np.array([complex(dh[k][a].get(j, 0)) for a, j in keys])
                    for k in range(kmax + 1)]
            out = []
            for x, row, Jx in zip(times, base, J):
                xm = mpmath.mpf(x)
                new = []
                for k in range(kmax + 1):
                    v = complex(row[k]) + complex(rows[k] @ Jx)
                    for i in range(n - 1, k):
                        v += complex(h0[i] * self._g_derivative(k - 1 - i)(xm))
                    new.append(v)
                out.append(new)
        return out

    def sample(self, ts):
        """Values at the times ``ts`` (a real numpy array) in double precision."""
        ts = np.asarray(ts, dtype=float)
        _, _, coef, _, _ = self._modes()
        conv = (self._integrals(ts) @ np.array(coef, dtype=complex)).real
        return (exp_poly_sample(self.closed, ts.ravel()) + conv).reshape(ts.shape)

    @staticmethod
    def _shift(J, rates, powers, d):
        """J_{a,j}(x + d) from J(x): ``(x + d - tau)^j = sum_i C(j,i) d^(j-i) (x - tau)^i``."""
        out = np.zeros_like(J)
        index = {(a, j): k for k, (a, j) in enumerate(zip(rates, powers))}
        for k, (a, j) in enumerate(zip(rates, powers)):
            acc = 0j
            for i in range(j + 1):
                acc += math.comb(int(j), i) * d ** (j - i) * J[index[a, i]]
            out[k] = np.exp(a * d) * acc
        return out

    def _piece(self, lo, hi, rates, powers, scale, depth=0):
        """``integral_lo^hi (hi - tau)^j e^{a (hi - tau)} g(tau) dtau`` for every (a, j)."""
        def rule(a, b, n=20):
            x, w = _gauss(n)
            tau = 0.5 * (b - a) * x + 0.5 * (b + a)
            gv = self._g_np(tau)
            s = hi - tau
            kern = s[None, :] ** powers[:, None] * np.exp(rates[:, None] * s[None, :])
            return 0.5 * (b - a) * (kern * (w * gv)[None, :]).sum(axis=1)
        whole = rule(lo, hi)
        mid = 0.5 * (lo + hi)
        halves = rule(lo, mid) + rule(mid, hi)
        big = float(np.abs(halves).max(initial=0.0))
        scale[0] = max(scale[0], big)
        if depth >= 40 or not np.all(np.isfinite(halves)) or \
                float(np.abs(whole - halves).max(initial=0.0)) <= 1e-13 * scale[0]:
            return halves
        # not converged: each half on its own, the left one carried to hi
        left = self._piece(lo, mid, rates, powers, scale, depth + 1)
        right = self._piece(mid, hi, rates, powers, scale, depth + 1)
        return self._shift(left, rates, powers, hi - mid) + right



# -- evaluating any response -------------------------------------------------

def response_expr(y):
    """The sympy expression of a response (a numeric one with its integral unevaluated)."""
    return y.expr if isinstance(y, NumericResponse) else y


def function_derivatives(expr, kmax, times, digits=30):
    """Derivatives of a closed-form (special-function) response: mpmath's
    numerical differentiation of its mpmath evaluation (in extra precision,
    so the derivatives keep about ``min(digits, 20)`` digits; one-sided at t = 0)."""
    f = _mp_callable(expr)
    with mpmath.workdps(min(digits, 20)):     # (the checks need some 12 digits)
        out = []
        for x in times:
            xm = mpmath.mpf(x)
            if kmax == 0:
                out.append([complex(f(xm))])
                continue
            vals = mpmath.diffs(f, xm, kmax, direction=1 if xm == 0 else 0)
            out.append([complex(v) for v in vals])
        return out


def derivative_values(y, kmax, times, digits=30):
    """``[[y^(k)(x) for k in 0..kmax] for x in times]`` (complex) of any response.

    >>> [[round(v.real, 6) for v in row] for row in derivative_values(t ** 2, 2, [1.5])]
    [[2.25, 3.0, 2.0]]
    """
    if isinstance(y, NumericResponse):
        return y.values(times, kmax, digits)
    try:
        return exp_poly_derivatives(y, kmax, times, digits)
    except (SolveError, sympy.PolynomialError):
        pass
    return function_derivatives(y, kmax, times, digits)


def sample(y, ts):
    """Values (a real numpy array) of any response at the times ``ts``."""
    if isinstance(y, NumericResponse):
        return y.sample(ts)
    try:
        return exp_poly_sample(y, ts)
    except (SolveError, sympy.PolynomialError):
        pass
    f = _mp_callable(y)
    ts = np.asarray(ts, dtype=float)
    with mpmath.workdps(16):
        vals = [complex(f(mpmath.mpf(float(x)))).real for x in ts.ravel()]
    return np.array(vals).reshape(ts.shape)
