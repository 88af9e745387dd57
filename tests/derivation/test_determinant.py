"""The division-free determinant on matrices past the small-matrix path
(more than eight columns left after the pivot eliminations)."""

from __future__ import annotations

import random

import sympy
from sympy.polys.domains import ZZ
from sympy.polys.rings import ring

from symdyn.derivation.determinant import _row_order, sparse_det


def _matrix(n, seed, band=None):
    """Rows of integers >= 2 (no unit pivot), each column with >= 3 entries."""
    rnd = random.Random(seed)
    R, a = ring("a", ZZ)
    rows = []
    for i in range(n):
        cols = range(n) if band is None else range(max(0, i - band), min(n, i + band + 1))
        rows.append({j: R(rnd.choice([2, 3, -2, 5, -7])) + (a if i == j == 0 else 0)
                     for j in cols if band is not None or rnd.random() < 0.55
                     or j in (i, (i + 1) % n, (i + 2) % n)})
    return R, a, rows


def _sympy_det(rows, n, a_sym):
    M = sympy.zeros(n, n)
    for i, r in enumerate(rows):
        for j, v in r.items():
            M[i, j] = v.as_expr(a_sym)
    return sympy.expand(M.det(method="bareiss"))


def test_large_sparse_matrices_match_bareiss():
    x = sympy.Symbol("a")
    for seed in range(3):
        R, _, rows = _matrix(10, seed)
        got = sparse_det(rows, 10, R)
        assert sympy.expand(got.as_expr(x) - _sympy_det(rows, 10, x)) == 0


def test_row_order_keeps_a_banded_matrix_narrow():
    # a tridiagonal 12 x 12 matrix: taken in the greedy order no more than
    # three columns are ever open (the continuant recurrence)
    R, _, rows = _matrix(12, 7, band=1)
    order = _row_order(rows)
    assert sorted(order) == list(range(12))
    remaining = {}
    for r in rows:
        for c in r:
            remaining[c] = remaining.get(c, 0) + 1
    opened, widest = set(), 0
    for i in order:
        for c in rows[i]:
            opened.add(c)
            remaining[c] -= 1
        opened = {c for c in opened if remaining[c] > 0}
        widest = max(widest, len(opened))
    assert widest <= 3
    x = sympy.Symbol("a")
    assert sympy.expand(sparse_det(rows, 12, R).as_expr(x) - _sympy_det(rows, 12, x)) == 0
