"""The division-free sparse determinant of a polynomial matrix.

Pure functions over a matrix given as rows (``{column: ring element}``):
first the columns that need no division are eliminated (a unit pivot, or
a column with two entries, in Markowitz order), then a dynamic programme
over the sets of columns used so far, rows taken in an order that keeps
the set of open columns small. For the banded matrices of chains and
ladders this is the continuant recurrence; it never forms a rational
function and never calls simplify.
"""

from __future__ import annotations

import time

from ..errors import LimitError
from .memory import check_memory, memory_bound, resident

__all__ = ["sparse_det", "Budget", "MAX_DET_STATES", "MAX_PARTIAL_TERMS", "MAX_TOTAL_TERMS",
           "MAX_SECONDS"]


#: The dynamic programme gives up past this many partial states.
MAX_DET_STATES = 200_000
#: ... or past this many terms in its partial sums (with the products being
#: formed, a term of a polynomial in 30 parameters costs about a kilobyte:
#: a million terms are about 1 GB; the characteristic polynomial of a
#: symbolic chain of 10 masses has 699,051 terms, that of 11 masses 2.8
#: million).
MAX_PARTIAL_TERMS = 500_000
#: All the determinants of one analysis together (every output's sides).
MAX_TOTAL_TERMS = 2_000_000
#: The elimination of one analysis, in seconds of wall time.
MAX_SECONDS = 60.0
#: Seconds between two looks at the process's memory (the memory bound is
#: :func:`symdyn.derivation.memory.memory_bound`: 1,536 MB unless ``SYMDYN_MEMORY_MB``).
MEMORY_PERIOD = 0.02


class Budget:
    """The work one analysis may spend on its determinants: terms in the
    partial sums of one determinant, terms of all the determinants kept, and
    wall time, and the process's memory (``memory`` bytes, by default
    :func:`~symdyn.derivation.memory.memory_bound`; None: unbounded). Exceeding any
    raises :class:`~symdyn.errors.LimitError` naming which (``exc.budget``
    is ``"terms"``, ``"time"`` or ``"memory"``)."""

    def __init__(self, terms=MAX_PARTIAL_TERMS, total=MAX_TOTAL_TERMS, seconds=MAX_SECONDS,
                 memory=...):
        self.terms, self.total, self.seconds = terms, total, seconds
        self.memory = memory_bound() if memory is ... else memory
        self.base = (resident() or 0) if self.memory is not None else 0
        self.kept = 0
        self.deadline = time.monotonic() + seconds
        self._look = 0.0

    def _fail(self, what, why):
        exc = LimitError(why, hint="give numbers for the parameters, or ask for fewer outputs"
                         if what == "terms" else "ask for fewer outputs, or split the system")
        exc.budget = what
        raise exc

    def partial(self, n):
        """``n`` terms in the partial sums of the determinant being computed."""
        if n > self.terms:
            self._fail("terms", f"the symbolic elimination grew past {self.terms:,} terms "
                       "in one determinant")
        now = time.monotonic()
        if now > self.deadline:
            self._fail("time", f"the elimination took longer than {self.seconds:g} s")
        if self.memory is not None and now >= self._look:
            self._look = now + MEMORY_PERIOD
            check_memory(self.memory, "the symbolic elimination",
                         "give numbers for the parameters, or ask for fewer outputs", self.base)

    def keep(self, p):
        """A determinant computed (its terms count towards the total)."""
        self.kept += len(p)
        if self.kept > self.total:
            self._fail("terms", f"the symbolic elimination grew past {self.total:,} terms "
                       "over all the outputs")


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


def _reduce(rows, ncols, budget):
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
            budget.partial(max(map(len, updates.values()), default=0))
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


def sparse_det(rows, ncols, R, budget=None):
    """Determinant of a square sparse matrix over the ring ``R``, division-free.

    The columns that need no division are eliminated first (:func:`_reduce`);
    for the rest, partial products are summed per set of columns used so far
    (a column no remaining row touches must already be used).

    >>> from sympy.polys.domains import ZZ
    >>> from sympy.polys.rings import ring as poly_ring
    >>> R, x, y = poly_ring("x,y", ZZ)
    >>> sparse_det([{0: x, 1: y}, {0: y, 1: x}], 2, R) == x**2 - y**2
    True
    """
    if len(rows) != ncols:
        raise ValueError("the matrix is not square")
    budget = budget or Budget()
    if ncols == 0:
        return R.one
    if sum(1 for c in set().union(*rows)) < ncols:
        return R.zero
    rows, ncols, sign = _reduce(rows, ncols, budget)
    if len(rows) != ncols:                   # an emptied row: singular
        return R.zero
    det = _dp_det(rows, ncols, R, budget)
    budget.keep(det)
    return det if sign > 0 else -det


def _dp_det(rows, ncols, R, budget):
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
        size = 0
        for used, val in states.items():
            for c, a in row.items():
                bit = 1 << c
                if used & bit:
                    continue
                key = used | bit
                if key & closing != closing:
                    continue
                size += len(val) * len(a)
                budget.partial(size // 8)       # a bound on the product, whose terms merge
                term = val * a
                if bin(used >> (c + 1)).count("1") % 2:
                    term = -term
                prev = new.get(key)
                new[key] = term if prev is None else prev + term
        states = {k: v for k, v in new.items() if v}
        budget.partial(sum(map(len, states.values())))
        if len(states) > MAX_DET_STATES:
            raise LimitError(
                f"the elimination grew past {MAX_DET_STATES} partial terms",
                hint="give numbers for some parameters, or ask for fewer outputs")
        if not states:
            return R.zero
    det = states.get((1 << ncols) - 1, R.zero)
    return det if _perm_sign(order) > 0 else -det
