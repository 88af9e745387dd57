"""Elimination: from the operator system to one input-output ODE per output.

By Cramer's rule an output ``y = c w + d u`` of the operator system
``M(s) w = N(s) u`` (:mod:`.operators`) obeys
``det M(s) y = -det [[M, N_k], [c, -d_k]] u_k`` for every source k; the
determinants come from :mod:`.determinant`, and the common factor of both
sides is cancelled (:mod:`.cancel`). :func:`derive_ode` returns a frozen
:class:`ODE`.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import cached_property

import sympy
from sympy.polys.domains import QQ, ZZ
from sympy.polys.rings import ring as poly_ring

from .cancel import cancel_common, shift
from .determinant import sparse_det
from .operators import OperatorSystem, coefficients, s_degree
from .specialise import coeff_of, numeric_coefficients, specialise_poly, specialise_rows

__all__ = ["ODE", "derive_ode"]


@dataclass(frozen=True)
class ODE:
    """``sum lhs[k] d^k y/dt^k = sum_S sum rhs[S][k] d^k u_S/dt^k``.

    ``lhs_poly`` and ``rhs_poly`` are elements of the operator ring (in
    ``s`` and the parameters); ``full_lhs_poly``/``full_rhs_poly`` are the
    same before the common factor ``cancelled`` was removed. Frozen:
    :meth:`without_integrator` returns a new record.
    """

    output: str
    system: OperatorSystem = field(repr=False)
    lhs_poly: object
    rhs_poly: dict
    full_lhs_base: object = field(repr=False)
    full_rhs_poly: dict
    cancelled: object
    displacement: bool = False
    full_lhs_shift: int = 0            # full_lhs_poly = s**full_lhs_shift * full_lhs_base
    specialised: object = field(default=None, repr=False)   # derive_ode's, for numeric()
    dropped: int = field(default=0, repr=False)     # integrators divided out
    #: numeric() results by parameter values (the specialised determinants
    #: are the costly part; a solution asks for the same values twice)
    _memo: dict = field(default_factory=dict, repr=False, compare=False)

    @cached_property
    def full_lhs_poly(self):
        if not self.full_lhs_shift:
            return self.full_lhs_base
        return shift(self.system.ring, self.full_lhs_base, -self.full_lhs_shift)

    def numeric(self, subs, full=False):
        """``(lhs, {u: rhs})`` coefficient lists (sympy Rationals, lowest power
        first) with every parameter given its value in ``subs``; the same as
        :func:`~symdyn.derivation.specialise.numeric_coefficients` of each
        side, but computed from the determinants of the specialised matrices
        (their entries are small), not by substituting into the expanded
        polynomials."""
        params = self.system.gens[1:]
        vals = self.system.ring_values([subs[g] for g in params])
        key = (full, tuple(vals))
        if key not in self._memo:
            self._memo[key] = self._numeric(subs, vals, full)
        return self._memo[key]

    def _numeric(self, subs, vals, full):
        lhs_p = self.full_lhs_poly if full else self.lhs_poly
        rhs_p = self.full_rhs_poly if full else self.rhs_poly
        exact = all(v.is_Rational for v in vals) and self.system.ring.domain == ZZ
        # a ring in s alone (the numeric elimination's) holds the numbers
        # already: its determinants are not computed again
        if self.specialised is not None and exact and vals:
            U, _ = poly_ring("x", QQ)
            qv = [QQ(int(v.p), int(v.q)) for v in vals]
            q, r = self.specialised(U, qv)
            if self.dropped and not full:
                q = shift(U, q, self.dropped)
            g = U.one if full else specialise_poly(self.cancelled, U, qv)
            if g:
                def coeffs(p, poly):
                    p = p if full else p.exquo(g)
                    deg = s_degree(poly) if poly else 0
                    return [sympy.Rational(int(c.numerator), int(c.denominator))
                            for c in (coeff_of(p, k) for k in range(deg + 1))]
                return (coeffs(q, lhs_p),
                        {u: coeffs(r[u], p) if p else [sympy.Integer(0)]
                         for u, p in rhs_p.items()})
        return (numeric_coefficients(self.system, lhs_p, subs),
                {u: numeric_coefficients(self.system, p, subs) if p else [sympy.Integer(0)]
                 for u, p in rhs_p.items()})

    def without_integrator(self):
        """The same ODE with its left side divided by s: a displacement's
        integrator that the input does not excite. The full form keeps it:
        with energy stored at 0- the integrator carries the constant
        ``x(0-) - w x(0-)`` of ``x = w x_state + const``."""
        s = self.system.ring.gens[0]
        return replace(self, lhs_poly=self.lhs_poly.exquo(s), dropped=self.dropped + 1,
                       _memo={})

    @property
    def order(self):
        return s_degree(self.lhs_poly)

    @cached_property
    def lhs(self):
        return coefficients(self.system, self.lhs_poly)

    @cached_property
    def rhs(self):
        return {u: coefficients(self.system, p) for u, p in self.rhs_poly.items()}

    def full(self):
        """``(lhs, rhs)`` coefficient lists of the ODE before cancellation."""
        return (coefficients(self.system, self.full_lhs_poly),
                {u: coefficients(self.system, p) for u, p in self.full_rhs_poly.items()})


def _border(system, form):
    """The output row ``c`` and ``d`` of ``y = c w + d u`` in the ring."""
    col = {w: j for j, w in enumerate(system.unknowns)}
    c, d = {}, {}
    for (tag, name), coeff in form.items():
        if tag == "w":
            c[col[name]] = coeff
        else:
            d[name] = coeff
    return c, d


def derive_ode(system, form, output, *, displacement=False, budget=None, denominator=None):
    """The input-output ODE of ``y = form`` (a LinearForm) by Cramer's rule.

    ``budget``: the :class:`~symdyn.derivation.determinant.Budget` of the
    analysis; ``denominator``: ``det M`` when already computed (it is the
    same for every output of one system)."""
    R = system.ring
    n = len(system.unknowns)
    c, d = _border(system, form)
    lam = R.one
    cden = {}
    for k, v in list(c.items()) + [(("u", k), v) for k, v in d.items()]:
        vn, vd = sympy.fraction(sympy.together(v))
        cden[k] = (system.to_poly(vn), system.to_poly(vd))
        lam = lam.lcm(cden[k][1]) if R.domain == ZZ else lam * cden[k][1]

    def scaled(k):
        vn, vd = cden[k]
        return vn * (lam.exquo(vd) if R.domain == ZZ else lam / vd)

    crow = {j: scaled(j) for j in c}
    bordered = {}
    for u in system.inputs:
        rows = []
        for i, row in enumerate(system.M):
            r = dict(row)
            if u in system.N[i]:
                r[n] = system.N[i][u]
            rows.append(r)
        last = dict(crow)
        if ("u", u) in cden:
            last[n] = -scaled(("u", u))
        rows.append(last)
        bordered[u] = rows
    den = denominator if denominator is not None else sparse_det(system.M, n, R, budget)
    lhs = den if lam == R.one else den * lam
    extra = 1 if displacement else 0        # y = x = v / s: one more s on the left
    rhs = {u: -sparse_det(rows, n + 1, R, budget) for u, rows in bordered.items()}
    # the full sides, with a positive leading coefficient
    sign = -1 if lhs and R.domain.is_negative(lhs.LC) else 1
    if sign < 0:
        lhs, rhs = -lhs, {u: -p for u, p in rhs.items()}

    def specialised(U, values):
        """The full sides (``s**extra`` included) with the parameters set to
        ``values``, in the univariate ring ``U``: determinants of the
        specialised matrices (cheap: the entries are small)."""
        q = sparse_det(specialise_rows(system.M, U, values), n, U)
        q = q * specialise_poly(lam, U, values) * sign
        if displacement:
            q = q * U.gens[0]
        return q, {u: -sign * sparse_det(specialise_rows(rows, U, values), n + 1, U)
                   for u, rows in bordered.items()}

    low, low_rhs, g = cancel_common(R, lhs, rhs, specialised, extra)
    return ODE(output, system, low, low_rhs, lhs, rhs, g, displacement, extra,
               specialised=specialised)
