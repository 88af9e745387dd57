"""The constants of a numeric response (simple roots: Lagrange's formula for
the Vandermonde system, O(n^2)) against the initial conditions they must
meet, computed independently by differentiating the response with sympy."""

import mpmath
import sympy

from symdyn.model.elements import t
from symdyn.solution.response import _fit, _lagrange_fit, char_roots, solve_linear_ode


def _derivatives_at_zero(y, n, digits=40):
    out, d = [], y
    for _ in range(n):
        out.append(complex(sympy.N(d.subs(t, 0), digits)))
        d = sympy.diff(d, t)
    return out


def test_numeric_roots_meet_their_initial_conditions():
    # s^7 + ... irreducible with real roots and complex pairs, and a zero root
    coeffs = [0, 3, 7, 11, 5, 13, 2, 1]           # lowest first: has s as a factor
    initial = [1, -2, sympy.Rational(1, 3), 0, 4, -1, 2]
    sol = solve_linear_ode(coeffs, 5, initial)
    assert not sol.roots.exact and sol.roots.pairs and sol.roots.real
    got = _derivatives_at_zero(sol.response, 7)
    for g, want in zip(got, initial):
        assert abs(g - complex(want)) < 1e-12
    # and the ODE: sum c_k y^(k) = 5 at some t > 0
    lhs = sum(c * sympy.diff(sol.response, t, k) for k, c in enumerate(coeffs))
    assert abs(complex(sympy.N(lhs.subs(t, sympy.Rational(7, 10)), 30)) - 5) < 1e-9


def test_lagrange_fit_agrees_with_the_lu_solve_of_the_rows():
    coeffs = [2, 9, 4, 6, 1, 3]
    roots = char_roots(coeffs)
    assert not roots.exact
    rhs = [sympy.Integer(k % 3 - 1) for k in range(5)]
    rows = roots.derivatives_at_zero(5)
    with mpmath.workdps(50):
        A = mpmath.matrix([[mpmath.mpf(sympy.N(x, 50)) for x in r] for r in rows])
        lu = mpmath.lu_solve(A, mpmath.matrix([mpmath.mpf(int(x)) for x in rhs]))
        lagrange = _lagrange_fit(roots, rhs, 50)
    assert all(abs(a - b) < mpmath.mpf(10) ** -25 for a, b in zip(lu, lagrange))
    fitted = _fit(roots, lambda: rows, rhs, False)
    assert all(abs(float(a) - float(b)) < 1e-12 for a, b in zip(fitted, lu))


def test_repeated_numeric_roots_still_fit_by_the_rows():
    # (s^3 + s + 1)^2: every root double, numeric -> the LU solve of the rows
    p = sympy.Poly((sympy.Symbol("s") ** 3 + sympy.Symbol("s") + 1) ** 2)
    coeffs = [int(c) for c in reversed(p.all_coeffs())]
    initial = [1, 0, 0, 0, 0, 0]
    sol = solve_linear_ode(coeffs, 0, initial)
    for g, want in zip(_derivatives_at_zero(sol.response, 6), initial):
        assert abs(g - want) < 1e-10
