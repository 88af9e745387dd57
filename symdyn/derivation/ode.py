"""Elimination: from the equations to one input-output ODE per output.

The continuity and compatibility equations are substituted into the
elemental (and two-port) equations, leaving one equation per passive
branch in the primary variables. With ``s`` standing for d/dt these form a
square polynomial system ``M(s) w = N(s) u``. By Cramer's rule an output
``y = c w + d u`` obeys ``det M(s) y = -det [[M, N_k], [c, -d_k]] u_k`` for
every source k; the common factor of both sides is cancelled.

The determinants are computed without division in a sparse polynomial
ring (``sympy.polys.rings``): a dynamic programme over the columns used so
far, rows taken in an order that keeps the set of open columns small. For
the banded matrices of chains and ladders this is the continuant
recurrence; it never forms a rational function and never calls simplify.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from functools import cached_property

import sympy
from sympy.polys.domains import EX, GF, QQ, ZZ
from sympy.polys.rings import ring as poly_ring

from .._lazy import lazy
from ..errors import LimitError
from ..model.elements import Passive, TwoPort
from .generators import ring_generators

np = lazy("numpy")

__all__ = ["OperatorSystem", "ODE", "operator_system", "derive_ode", "sparse_det",
           "MAX_DET_STATES", "evaluate", "coefficients", "coefficient_strings",
           "numeric_coefficients"]

#: The dynamic programme gives up past this many partial states.
MAX_DET_STATES = 200_000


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
        return _to_ring(self.ring, expr, self.generators)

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


def _to_ring(R, expr, generators=None):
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


def operator_system(lg, se, problem, s=None):
    """Substitute continuity and compatibility into the elemental equations.

    Returns the :class:`OperatorSystem` of the primary-variable equations.
    """
    s = s or sympy.Dummy("s")
    rows = []

    def add(label, kind, form):
        coeffs, rhs = {}, {}
        for (tag, name), c in form.items():
            c = sympy.expand(c)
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
            p1, p2 = [x for x in lg.branches if x.element is el]
            n = el.modulus
            f1, d1 = se.through[p1.name], se.drop[p1.name]
            f2, d2 = se.through[p2.name], se.drop[p2.name]
            if el.law == "transformer":
                add(el.name, "two-port", d2.plus(d1, -n))
                add(el.name, "two-port", f2.scaled(n).plus(f1))
            else:
                add(el.name, "two-port", d2.plus(f1, -n))
                add(el.name, "two-port", f2.scaled(n).plus(d1))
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
            nums[k], dens[k] = _to_ring(R, num, generators), _to_ring(R, den, generators)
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


def _row_order(rows):
    """Rows in an order that keeps few columns open (greedy)."""
    remaining = {}
    for r in rows:
        for c in r:
            remaining[c] = remaining.get(c, 0) + 1
    left = list(range(len(rows)))
    opened = set()
    order = []
    while left:
        best, best_cost = None, None
        for i in left:
            cols = rows[i].keys()
            new = sum(1 for c in cols if c not in opened)
            closes = sum(1 for c in cols if remaining[c] == 1)
            cost = (new - closes, len(cols), i)
            if best_cost is None or cost < best_cost:
                best, best_cost = i, cost
        order.append(best)
        left.remove(best)
        for c in rows[best]:
            opened.add(c)
            remaining[c] -= 1
    return order


def _perm_sign(order):
    sign, seen = 1, [False] * len(order)
    for i in range(len(order)):
        if seen[i]:
            continue
        j, length = i, 0
        while not seen[j]:
            seen[j] = True
            j = order[j]
            length += 1
        if length % 2 == 0:
            sign = -sign
    return sign


def _is_unit(a):
    """True for the constant entries +1 and -1 (pivots needing no division)."""
    if len(a) != 1:
        return False
    (m, c), = a.iterterms()
    return not any(m) and (c == 1 or c == -1)


def _reduce(rows, ncols):
    """Eliminate the columns that need no division, keeping the determinant.

    A column is removed with a pivot ``a`` at (i, j) when ``a`` is +1 or -1
    (row r -= b a row i) or when column j has only one other entry ``b``, at
    row r (row r := a row r - b row i, which multiplies the determinant by
    ``a``; expanding along column j divides it out again). Either way
    ``det M = (-1)^(i+j) a^[unit] det(minor)``. Pivots are taken in
    Markowitz order (least fill-in first).

    Returns ``(rows, ncols, sign)`` of the smaller matrix, columns renumbered.
    """
    rows = [dict(r) for r in rows]
    active = list(range(len(rows)))
    cols = {}
    for i, r in enumerate(rows):
        for j in r:
            cols.setdefault(j, set()).add(i)
    sign = 1
    while len(active) > 1:
        best = None
        for i in active:
            r = rows[i]
            for j, a in r.items():
                unit = len(a) == 1 and _is_unit(a)
                if not unit and len(cols[j]) != 2:
                    continue
                cost = ((len(r) - 1) * (len(cols[j]) - 1), not unit, len(a), i, j)
                if best is None or cost < best[0]:
                    best = (cost, i, j, unit)
        if best is None:
            break
        _, i, j, unit = best
        pos_i = active.index(i)
        pos_j = sorted(cols).index(j)
        piv_row = rows[i]
        a = piv_row[j]
        if (pos_i + pos_j) % 2:
            sign = -sign
        if unit and a != 1:
            sign = -sign
        for r_idx in cols[j] - {i}:
            r = rows[r_idx]
            b = r.pop(j)
            if unit:
                f = b if a == 1 else -b           # b / a for a = +-1
                updates = {k: r.get(k, 0) - f * v for k, v in piv_row.items() if k != j}
            else:
                updates = {k: a * r.get(k, 0) - b * v for k, v in piv_row.items() if k != j}
                for k in r:
                    if k not in updates:
                        updates[k] = a * r[k]
            for k, v in updates.items():
                if v:
                    r[k] = v
                    cols[k].add(r_idx)
                else:
                    r.pop(k, None)
                    cols[k].discard(r_idx)
        for k in piv_row:
            cols[k].discard(i)
        del cols[j]
        active.remove(i)
    relabel = {j: n for n, j in enumerate(sorted(cols))}
    out = [{relabel[j]: v for j, v in rows[i].items()} for i in active]
    return out, len(relabel), sign


def sparse_det(rows, ncols, R):
    """Determinant of a square sparse matrix over the ring ``R``, division-free.

    The columns that need no division are eliminated first (:func:`_reduce`);
    for the rest, partial products are summed per set of columns used so far
    (a column no remaining row touches must already be used).

    >>> R, x, y = poly_ring("x,y", ZZ)
    >>> sparse_det([{0: x, 1: y}, {0: y, 1: x}], 2, R) == x**2 - y**2
    True
    """
    if len(rows) != ncols:
        raise ValueError("the matrix is not square")
    if ncols == 0:
        return R.one
    if sum(1 for c in set().union(*rows)) < ncols:
        return R.zero
    rows, ncols, sign = _reduce(rows, ncols)
    if len(rows) != ncols:                   # an emptied row: singular
        return R.zero
    det = _dp_det(rows, ncols, R)
    return det if sign > 0 else -det


def _dp_det(rows, ncols, R):
    if ncols == 0:
        return R.one
    if ncols <= 8:
        # few columns: the states stay few whatever the order, so take the
        # rows with the largest entries last (each is multiplied only once,
        # by the small partial sums of the others)
        order = sorted(range(len(rows)), key=lambda i: (max(len(a) for a in rows[i].values())
                                                       if rows[i] else 0, i))
    else:
        order = _row_order(rows)
    remaining = {}
    for r in rows:
        for c in r:
            remaining[c] = remaining.get(c, 0) + 1
    if len(remaining) < ncols:
        return R.zero
    states = {0: R.one}                 # bitmask of used columns -> partial sum
    for idx in order:
        row = rows[idx]
        closing = 0
        for c in row:
            remaining[c] -= 1
            if remaining[c] == 0:
                closing |= 1 << c
        new = {}
        for used, val in states.items():
            for c, a in row.items():
                bit = 1 << c
                if used & bit:
                    continue
                key = used | bit
                if key & closing != closing:
                    continue
                term = val * a
                if bin(used >> (c + 1)).count("1") % 2:
                    term = -term
                prev = new.get(key)
                new[key] = term if prev is None else prev + term
        states = {k: v for k, v in new.items() if v}
        if len(states) > MAX_DET_STATES:
            raise LimitError(
                f"the elimination grew past {MAX_DET_STATES} partial terms",
                hint="give numbers for some parameters, or ask for fewer outputs")
        if not states:
            return R.zero
    det = states.get((1 << ncols) - 1, R.zero)
    return det if _perm_sign(order) > 0 else -det


@dataclass
class ODE:
    """``sum lhs[k] d^k y/dt^k = sum_S sum rhs[S][k] d^k u_S/dt^k``.

    ``lhs_poly`` and ``rhs_poly`` are elements of the operator ring (in
    ``s`` and the parameters); ``full_lhs_poly``/``full_rhs_poly`` are the
    same before the common factor ``cancelled`` was removed.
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
    _dropped: int = field(default=0, repr=False)     # integrators divided out

    @cached_property
    def full_lhs_poly(self):
        if not self.full_lhs_shift:
            return self.full_lhs_base
        return _shift(self.system.ring, self.full_lhs_base, -self.full_lhs_shift)

    def numeric(self, subs, full=False):
        """``(lhs, {u: rhs})`` coefficient lists (sympy Rationals, lowest power
        first) with every parameter given its value in ``subs``; the same as
        :func:`numeric_coefficients` of each side, but computed from the
        determinants of the specialised matrices (their entries are small),
        not by substituting into the expanded polynomials."""
        params = self.system.gens[1:]
        vals = self.system.ring_values([subs[g] for g in params])
        key = (full, tuple(vals))
        cache = self.__dict__.setdefault("_numeric_cache", {})
        if key not in cache:
            cache[key] = self._numeric(subs, vals, full)
        return cache[key]

    def _numeric(self, subs, vals, full):
        lhs_p = self.full_lhs_poly if full else self.lhs_poly
        rhs_p = self.full_rhs_poly if full else self.rhs_poly
        exact = all(v.is_Rational for v in vals) and self.system.ring.domain == ZZ
        if self.specialised is not None and exact:
            U, _ = poly_ring("x", QQ)
            qv = [QQ(int(v.p), int(v.q)) for v in vals]
            q, r = self.specialised(U, qv)
            if self._dropped:
                q = _shift(U, q, self._dropped)
            g = U.one if full else _specialise_poly(self.cancelled, U, qv)
            if g:
                def coeffs(p, poly):
                    p = p if full else p.exquo(g)
                    deg = _s_degree(poly) if poly else 0
                    return [sympy.Rational(int(c.numerator), int(c.denominator))
                            for c in (_coeff(p, k) for k in range(deg + 1))]
                return (coeffs(q, lhs_p),
                        {u: coeffs(r[u], p) if p else [sympy.Integer(0)]
                         for u, p in rhs_p.items()})
        return (numeric_coefficients(self.system, lhs_p, subs),
                {u: numeric_coefficients(self.system, p, subs) if p else [sympy.Integer(0)]
                 for u, p in rhs_p.items()})

    def drop_integrator(self):
        """Divide both forms of the left side by s (a displacement's
        integrator that is no mode)."""
        s = self.system.ring.gens[0]
        self.lhs_poly = self.lhs_poly.exquo(s)
        if self.full_lhs_shift:
            self.full_lhs_shift -= 1
        else:
            self.full_lhs_base = self.full_lhs_base.exquo(s)
        for cached in ("full_lhs_poly", "lhs", "_numeric_cache"):
            self.__dict__.pop(cached, None)
        self._dropped += 1

    @property
    def order(self):
        return _s_degree(self.lhs_poly)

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


def _s_degree(p):
    """The degree in s (the first generator): that of the lex-largest monomial."""
    return max(p.itermonoms())[0] if p else 0


def coefficients(system, p, degree=None):
    """``[c_0, c_1, ...]``: the coefficients of the powers of ``s`` in ``p``."""
    deg = _s_degree(p) if degree is None else degree
    parts = [[] for _ in range(deg + 1)]
    params = system.stands_for
    dom = system.ring.domain
    for monom, coeff in p.iterterms():
        factors = [dom.to_sympy(coeff)]
        factors += [g ** e for g, e in zip(params, monom[1:]) if e]
        parts[monom[0]].append(sympy.Mul(*factors))
    return [sympy.Add(*terms) for terms in parts]


def coefficient_strings(system, p):
    """The coefficients of the powers of ``s`` in ``p`` as sympy strings,
    printed straight from the polynomial ring (terms in lex order, as
    ``str`` of a ring element prints them; fast for large ones)."""
    if system.generators is not None:      # generators that stand for sqrt(M), exp(a)...
        return [str(c) for c in coefficients(system, p)] if p else ["0"]
    deg = _s_degree(p) if p else 0
    names = [str(g) for g in system.gens[1:]]
    parts = [dict() for _ in range(deg + 1)]
    for monom, coeff in p.iterterms():
        parts[monom[0]][monom[1:]] = coeff
    to = system.ring.domain.to_sympy
    return [_poly_string(d, names, to) for d in parts]


def _poly_string(terms, names, to):
    if not terms:
        return "0"
    integer = all(isinstance(c, int) or type(c).__name__ == "mpz" for c in terms.values())
    top = [max(col) for col in zip(*terms)]
    power = [[""] + [n] + [f"{n}**{e}" for e in range(2, d + 1)] for n, d in zip(names, top)]
    out = []
    for monom in sorted(terms, reverse=True):
        c = terms[monom]
        body = "*".join([p[e] for p, e in zip(power, monom) if e])
        if integer:
            neg = c < 0
            a = -c if neg else c
            text = str(a)
        else:
            c = to(c)
            neg = c.is_Number and c < 0
            a = -c if neg else c
            text = str(a) if (a.is_Rational or a.is_Symbol) else f"({a})"
        if not body:
            body = text
        elif a != 1:
            body = text + "*" + body
        out.append(" - " + body if neg else " + " + body)
    first = ("-" + out[0][3:]) if out[0].startswith(" - ") else out[0][3:]
    return first + "".join(out[1:])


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


def derive_ode(system, form, output, *, displacement=False):
    """The input-output ODE of ``y = form`` (a LinearForm) by Cramer's rule."""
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
    den = sparse_det(system.M, n, R)
    lhs = den if lam == R.one else den * lam
    extra = 1 if displacement else 0        # y = x = v / s: one more s on the left
    rhs = {u: -sparse_det(rows, n + 1, R) for u, rows in bordered.items()}
    # the full sides, with a positive leading coefficient
    sign = -1 if lhs and R.domain.is_negative(lhs.LC) else 1
    if sign < 0:
        lhs, rhs = -lhs, {u: -p for u, p in rhs.items()}

    def specialised(U, values):
        """The full sides (``s**extra`` included) with the parameters set to
        ``values``, in the univariate ring ``U``: determinants of the
        specialised matrices (cheap: the entries are small)."""
        q = sparse_det(_specialise_rows(system.M, U, values), n, U)
        q = q * _specialise_poly(lam, U, values) * sign
        if displacement:
            q = q * U.gens[0]
        return q, {u: -sign * sparse_det(_specialise_rows(rows, U, values), n + 1, U)
                   for u, rows in bordered.items()}

    low, low_rhs, g = _cancel(R, lhs, rhs, specialised, extra)
    return ODE(output, system, low, low_rhs, lhs, rhs, g, displacement, extra,
               specialised=specialised)


def _coeff(p, k):
    """The coefficient of x**k of a univariate ring element (its domain's zero
    when absent)."""
    return p.get((k,), p.ring.domain.zero) if p else p.ring.domain.zero


def _specialise_poly(p, U, values):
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


def _specialise_rows(rows, U, values):
    out = []
    for row in rows:
        r = {}
        for j, a in row.items():
            v = _specialise_poly(a, U, values)
            if v:
                r[j] = v
        out.append(r)
    return out


def _s_low(p):
    """The lowest power of s in p: that of the lex-smallest monomial."""
    return min(p.itermonoms())[0]


def _cancel(R, lhs, rhs, specialised, extra=0):
    """Divide ``s**extra * lhs`` and ``rhs`` by their greatest common divisor;
    fix the sign.

    The common factor of Cramer's numerators and determinant is nearly always
    a power of ``s`` and a factor free of ``s``; a specialisation of the
    parameters to numbers (the determinants of the specialised matrices,
    from ``specialised``) tells cheaply whether anything else is shared (the
    gcd of the specialised polynomials can only be larger), and only then is
    the full multivariate gcd computed. Powers of s are moved by exponent
    arithmetic, and not at all when none cancels.
    """
    if not lhs:
        return lhs, rhs, R.one
    nonzero = [p for p in rhs.values() if p]
    if not nonzero:
        if extra:
            lhs = _shift(R, lhs, -extra)
        g = _content_only(R, lhs)
    else:
        k = min([_s_low(lhs) + extra] + [_s_low(p) for p in nonzero])
        if k != extra:
            lhs = _shift(R, lhs, k - extra)
        if k:
            rhs = {u: _shift(R, p, k) for u, p in rhs.items()}
        polys = [lhs] + [p for p in rhs.values() if p]
        keys = [u for u, p in rhs.items() if p]
        if _share_s_factor(R, polys, specialised, k, keys):
            c = _gcd_all(polys)
        else:
            c = _common_content(R, polys)
        if c != R.one and c:
            lhs = lhs.exquo(c)
            rhs = {u: (p.exquo(c) if p else p) for u, p in rhs.items()}
        g = c * R.gens[0] ** k
    if not nonzero and g != R.one and g:
        lhs = lhs.exquo(g)
    if R.domain.is_negative(lhs.LC):
        lhs = -lhs
        rhs = {u: -p for u, p in rhs.items()}
        g = -g
    return lhs, rhs, g


def _shift(R, p, k):
    """p / s^k for p divisible by s^k, or p * s^-k for k < 0 (exponent
    arithmetic, no division)."""
    if not p:
        return p
    return R.from_dict({(m[0] - k,) + m[1:]: c for m, c in p.iterterms()})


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


def _gcd_all(polys):
    g = polys[0]
    for p in sorted(polys[1:], key=len):
        g = g.gcd(p)
        if g == 1:
            break
    return g


_PRIME = 2_147_483_629          # a prime below 2**31: products fit in int64 after reduction


def _share_s_factor(R, polys, specialised, k, keys):
    """False when a specialisation proves the polynomials share no factor in s.

    The parameters are set to numbers modulo a prime; the gcd in s of the
    specialised polynomials can only be larger than the specialised true
    gcd, so degree 0 there proves there is no common factor in s (provided
    no leading coefficient vanished). ``specialised(U, values)`` computes
    the specialisations from the (small) matrix entries, not from the
    expanded polynomials; ``polys`` are ``[lhs] + [rhs[u] for u in keys]``
    divided by ``s**k``.
    """
    if len(R.gens) == 1 or R.domain != ZZ:
        return True
    F = GF(_PRIME)
    U, _ = poly_ring("x", F)
    degrees = [_s_degree(p) for p in polys]
    for seed in (0, 1, 2):
        vals = [F(((7919 * (i + 3) + 104729 * seed) % 99991) + 2)
                for i in range(len(R.gens) - 1)]
        q, r = specialised(U, vals)
        specs = [_shift(U, p, k) if p and k else p for p in [q] + [r[u] for u in keys]]
        if any(not u or u.degree() != d for u, d in zip(specs, degrees)):
            continue                      # a leading coefficient vanished: another point
        g = specs[0]
        for u in specs[1:]:
            g = g.gcd(u)
        return g.degree() > 0
    return True


def _common_content(R, polys):
    """The common factor free of s (parameters and integers) of all polys,
    the smallest first (the gcd is nearly always 1 before a large one is
    reached)."""
    g = None
    for p in sorted(polys, key=len):
        by = {}
        for m, c in p.iterterms():
            by.setdefault(m[0], {})[(0,) + m[1:]] = c
        for q in sorted((R.from_dict(d) for d in by.values()), key=len):
            g = q if g is None else g.gcd(q)
            if g == 1 or g == -1:
                return R.one
    return g


def _content_only(R, p):
    """The factor of p free of s (its content as a polynomial in s)."""
    parts = {}
    for m, c in p.iterterms():
        parts.setdefault(m[0], {})[m] = c
    g = None
    for d in parts.values():
        q = R.from_dict({(0,) + m[1:]: c for m, c in d.items()})
        g = q if g is None else g.gcd(q)
    return g or R.one
