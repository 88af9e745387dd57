"""The operator system ``M(s) w = N(s) u`` of the primary variables.

The continuity and compatibility equations are substituted into the
elemental (and two-port) equations, leaving one equation per passive
branch in the primary variables. With ``s`` standing for d/dt these form a
square system of polynomials in a sparse ring over the parameters
(``sympy.polys.rings``), the shared input of :mod:`.ode` and
:mod:`.statespace`.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy
from sympy.polys.domains import EX, ZZ
from sympy.polys.rings import ring as poly_ring

from ..model.elements import Passive, TwoPort
from .generators import ring_generators

__all__ = ["Row", "OperatorSystem", "operator_system", "to_ring", "s_degree", "coefficients",
           "term_counts"]


@dataclass
class Row:
    """One equation in primary variables: ``sum coeffs[w] w = sum rhs[u] u``."""

    label: str
    kind: str
    coeffs: dict
    rhs: dict


@dataclass
class OperatorSystem:
    """``M(s) w = N(s) u`` in a polynomial ring over the parameters."""

    s: sympy.Symbol
    unknowns: list
    inputs: list
    rows: list                 # list[Row] with sympy Expr coefficients (in s)
    ring: object
    gens: tuple
    M: list                    # list[dict col -> PolyElement]
    N: list                    # list[dict input -> PolyElement]
    scale: list                # row multipliers used to clear denominators
    generators: object = None  # Generators when a value is no polynomial in the parameters

    def to_poly(self, expr):
        return to_ring(self.ring, expr, self.generators)

    @property
    def stands_for(self):
        """What each ring generator after ``s`` stands for (an expression in the
        parameters ``gens[1:]``); the parameters themselves in the common case."""
        return self.gens[1:] if self.generators is None else self.generators.exprs

    def ring_values(self, values):
        """The values of the ring generators after ``s`` given ``values`` of the
        parameters ``gens[1:]`` (sympy numbers, or floats and complex numbers)."""
        values = list(values)
        if self.generators is None:
            return values
        subs = dict(zip(self.gens[1:], values))
        if all(isinstance(v, sympy.Basic) for v in values):
            return [sympy.expand(e.xreplace(subs)) for e in self.generators.exprs]
        subs = {k: sympy.Float(complex(v).real, 20) + sympy.I * sympy.Float(complex(v).imag, 20)
                for k, v in subs.items()}
        return [complex(sympy.N(e.xreplace(subs), 20)) for e in self.generators.exprs]

    def as_expr(self, p):
        """A ring element as a sympy expression in ``s`` and the parameters."""
        e = p.as_expr()
        if self.generators is not None:
            e = e.xreplace(dict(zip(self.ring.symbols[1:], self.generators.exprs)))
        return e

    def matrix(self):
        """``(M(s), N(s))`` as sympy matrices (for the sheet)."""
        n, m = len(self.unknowns), len(self.inputs)
        Mx = sympy.zeros(len(self.rows), n)
        Nx = sympy.zeros(len(self.rows), m)
        col = {w: j for j, w in enumerate(self.unknowns)}
        inp = {u: j for j, u in enumerate(self.inputs)}
        for i, r in enumerate(self.rows):
            for w, c in r.coeffs.items():
                Mx[i, col[w]] = c
            for u, c in r.rhs.items():
                Nx[i, inp[u]] = c
        return Mx, Nx


def to_ring(R, expr, generators=None):
    expr = sympy.expand(expr)
    if generators is not None:
        expr = sympy.expand(generators.rewrite(expr))
    try:
        return R.from_expr(expr)
    except (ValueError, TypeError, sympy.PolynomialError, sympy.CoercionFailed):
        raise ValueError(f"not a polynomial in {R.symbols}: {expr}") from None


def _ring_for(exprs, s):
    syms = set()
    for e in exprs:
        syms |= e.free_symbols
    syms.discard(s)
    params = tuple(sorted(syms, key=lambda x: x.name))
    gens = (s,) + params
    generators = ring_generators(exprs, s, params)
    if generators is not None:      # a value with sqrt(M), exp(a), ...
        exprs = [sympy.expand(generators.rewrite(e)) for e in exprs]
        ring_gens = (s,) + generators.symbols
    else:
        ring_gens = gens
    rational = all(a.is_Rational for e in exprs for a in sympy.preorder_traversal(e)
                   if a.is_Number)
    others = any(a.is_NumberSymbol or (a.is_Pow and a.exp.is_Rational and not a.exp.is_Integer
                                       and a.base.is_Number)
                 for e in exprs for a in sympy.preorder_traversal(e))
    domain = ZZ if rational and not others else EX
    R, *_ = poly_ring(ring_gens, domain)
    return R, gens, generators


def operator_system(lg, se, problem, s=None, values=None):
    """Substitute continuity and compatibility into the elemental equations.

    Returns the :class:`OperatorSystem` of the primary-variable equations;
    with ``values`` ({Symbol: exact number}) the parameters' values are put
    in first, so the ring holds ``s`` alone (the numeric elimination).
    """
    s = s or sympy.Dummy("s")
    rows = []

    def add(label, kind, form):
        coeffs, rhs = {}, {}
        for (tag, name), c in form.items():
            c = sympy.expand(c.xreplace(values) if values else c)
            if c == 0:
                continue
            if tag == "w":
                coeffs[name] = coeffs.get(name, 0) + c
            else:
                rhs[name] = rhs.get(name, 0) - c
        rows.append(Row(label, kind, coeffs, rhs))

    done = set()
    for b in lg.branches:
        el = b.element
        if isinstance(el, Passive):
            alpha, beta = el.operator_coefficients(s)
            add(el.name, "elemental", se.through[b.name].scaled(alpha).plus(
                se.drop[b.name], -beta))
        elif isinstance(el, TwoPort) and el.name not in done:
            done.add(el.name)
            p1, p2 = lg.ports(el)
            for r in el.law.residuals(el.modulus, se.through[p1.name], se.drop[p1.name],
                                      se.through[p2.name], se.drop[p2.name]):
                add(el.name, "two-port", r)
    unknowns = list(se.primaries)
    inputs = [e.name for e in problem.sources]
    fractions = [{k: sympy.fraction(sympy.together(c))
                  for k, c in list(r.coeffs.items()) + list(r.rhs.items())} for r in rows]
    exprs = [x for fr in fractions for pair in fr.values() for x in pair]
    R, gens, generators = _ring_for(exprs + [sympy.Integer(1)], s)
    col = {w: j for j, w in enumerate(unknowns)}
    M, N, scale = [], [], []
    for r, fr in zip(rows, fractions):
        nums, dens = {}, {}
        for k, (num, den) in fr.items():
            nums[k], dens[k] = to_ring(R, num, generators), to_ring(R, den, generators)
        lcm = R.one
        for d in dens.values():
            lcm = lcm.lcm(d) if R.domain == ZZ else lcm * d
        mrow, nrow = {}, {}
        for k, _ in r.coeffs.items():
            mrow[col[k]] = nums[k] * lcm.exquo(dens[k]) if R.domain == ZZ else \
                nums[k] * lcm / dens[k]
        for k, _ in r.rhs.items():
            nrow[k] = nums[k] * lcm.exquo(dens[k]) if R.domain == ZZ else nums[k] * lcm / dens[k]
        M.append(mrow)
        N.append(nrow)
        scale.append(lcm)
    return OperatorSystem(s, unknowns, inputs, rows, R, gens, M, N, scale, generators)


def s_degree(p):
    """The degree in s (the first generator): that of the lex-largest monomial."""
    return max(p.itermonoms())[0] if p else 0


def term_counts(p):
    """``[n_0, n_1, ...]``: how many terms each power of ``s`` has in ``p``."""
    counts = [0] * (s_degree(p) + 1)
    for monom in p.itermonoms():
        counts[monom[0]] += 1
    return counts


def coefficients(system, p, degree=None, limit=None):
    """``[c_0, c_1, ...]``: the coefficients of the powers of ``s`` in ``p``;
    with ``limit``, None in place of one of more terms than that (never built)."""
    deg = s_degree(p) if degree is None else degree
    parts = [[] for _ in range(deg + 1)]
    params = system.stands_for
    dom = system.ring.domain
    skip = set()
    if limit is not None:
        skip = {k for k, n in enumerate(term_counts(p)) if n > limit}
    for monom, coeff in p.iterterms():
        if monom[0] in skip:
            continue
        factors = [dom.to_sympy(coeff)]
        factors += [g ** e for g, e in zip(params, monom[1:]) if e]
        parts[monom[0]].append(sympy.Mul(*factors))
    return [None if k in skip else sympy.Add(*terms) for k, terms in enumerate(parts)]
