"""Polynomials of the operator ring with the parameters given values.

Numbers from the ring's polynomials: a univariate specialisation (the
parameters set to rational values, exact), numeric coefficient lists, and
fast vectorised evaluation at a complex point.
"""

from __future__ import annotations

import itertools

import sympy
from sympy.polys.domains import ZZ

from ..lazyimport import lazy
from .operators import coefficients

np = lazy("numpy")

__all__ = ["coeff_of", "specialise_poly", "specialise_rows", "evaluate", "numeric_coefficients"]


def coeff_of(p, k):
    """The coefficient of x**k of a univariate ring element (its domain's zero
    when absent)."""
    return p.get((k,), p.ring.domain.zero) if p else p.ring.domain.zero


def specialise_poly(p, U, values):
    """p (in s and the parameters) with the parameters set to ``values``, as
    an element of the univariate ring ``U``."""
    dom = U.domain
    out = {}
    for m, c in p.iterterms():
        a = dom.convert(c)
        for x, e in zip(values, m[1:]):
            if e:
                a *= x ** e
        key = (m[0],)
        out[key] = out.get(key, dom.zero) + a
    return U.from_dict({k: v for k, v in out.items() if v})


def specialise_rows(rows, U, values):
    out = []
    for row in rows:
        r = {}
        for j, a in row.items():
            v = specialise_poly(a, U, values)
            if v:
                r[j] = v
        out.append(r)
    return out


def _exponents(p):
    """``(exps, coeffs)``: the exponent matrix and the integer coefficients."""
    monoms = list(p.itermonoms())
    width = len(monoms[0]) if monoms else 0
    exps = np.fromiter(itertools.chain.from_iterable(monoms), dtype=np.int64,
                       count=len(monoms) * width).reshape(len(monoms), width)
    return exps, [int(c) for c in p.itercoeffs()]


def evaluate(system, p, s_value, values):
    """The number p(s_value, values...) with values in generator order (floats or
    complex); vectorised over the terms, fast for large polynomials."""
    if not p:
        return 0.0
    values = system.ring_values(values)
    if system.ring.domain != ZZ:
        vals = [s_value] + list(values)
        to = system.ring.domain.to_sympy
        return sum(complex(to(c)) * _prod(x ** e for e, x in zip(m, vals) if e)
                   for m, c in p.iterterms())
    exps, coeffs = _exponents(p)
    acc = np.array([float(c) for c in coeffs], dtype=complex)
    for i, x in enumerate([s_value] + list(values)):
        col = exps[:, i]
        top = int(col.max())
        if top:
            table = np.array([complex(x) ** e for e in range(top + 1)])
            acc = acc * table[col]
    return complex(acc.sum())


def _prod(items):
    out = 1
    for x in items:
        out *= x
    return out


def numeric_coefficients(system, p, subs):
    """``[c_0, c_1, ...]`` of the powers of s in p with every parameter given a
    value in ``subs`` ({Symbol: number}); exact for rational values, in
    integer arithmetic (a common denominator per parameter)."""
    vals = system.ring_values([subs[g] for g in system.gens[1:]])
    if not (all(v.is_Rational for v in vals) and system.ring.domain == ZZ):
        return [sympy.expand(c.xreplace(subs)) for c in coefficients(system, p)]
    top = [0] * len(vals)
    for m in p.itermonoms():
        for i, e in enumerate(m[1:]):
            if e > top[i]:
                top[i] = e
    tables = []
    denom = 1
    for v, d in zip(vals, top):
        num, den = int(v.p), int(v.q)
        tables.append([num ** e * den ** (d - e) for e in range(d + 1)])
        denom *= den ** d
    out = {}
    for m, c in p.iterterms():
        a = int(c)
        for i, e in enumerate(m[1:]):
            tab = tables[i]
            if len(tab) > 1:
                a *= tab[e]
        out[m[0]] = out.get(m[0], 0) + a
    deg = max(out, default=0)
    return [sympy.Rational(out.get(k, 0), denom) for k in range(deg + 1)]
