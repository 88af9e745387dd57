"""Large numeric models (#33): the numeric chain's response against its own
state equations written here from the physics (positions and velocities,
Newton's second law at each mass) and solved by scipy's matrix exponential,
its transfer-function zeros and final value by hand. N = 26 takes the
high-order paths: a numerator of degree 25 (its rational roots found modulo a
prime), an ODE of order 52 (the residual by c q(a) e^{at}, the simulation
stepped in real arithmetic)."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
import scipy.linalg
import sympy

from symdyn.derivation.ratroots import rational_roots
from symdyn.model.elements import t
from symdyn.model.problem import load_problem
from symdyn.solution.solve import solve


def _chain(tmp_path, n):
    """benchmarks/chain.py's numeric chain: m_i = 1 + i % 3, k_i = 10 i,
    b_i = 1 + i % 2, mass i joined to mass i + 1 (the last to ground)."""
    lines = [f'title = "Chain of {n} masses"', "", "[parameters]", "F = 1"]
    for i in range(1, n + 1):
        lines += [f"m{i} = {1 + i % 3}", f"k{i} = {10 * i}", f"b{i} = {1 + i % 2}"]
    lines += ["", "[[element]]", 'kind = "force_source"', 'name = "F"', 'nodes = ["g", "n1"]',
              'input = "step"']
    for i in range(1, n + 1):
        nxt = f"n{i + 1}" if i < n else "g"
        for kind, p in (("mass", "m"), ("spring", "k"), ("damper", "b")):
            nodes = f'["n{i}"]' if kind == "mass" else f'["n{i}", "{nxt}"]'
            lines += ["", "[[element]]", f'kind = "{kind}"', f'name = "{p}{i}"',
                      f"nodes = {nodes}"]
    lines += ["", "[solve]", f'outputs = ["x_m{n}"]', ""]
    path = tmp_path / f"chain{n}.toml"
    path.write_text("\n".join(lines))
    return load_problem(path)


def _by_hand(n, times):
    """x_N(t) for the unit step force on mass 1, from x' = A x + B F:
    x(t) = A^-1 (e^{At} - I) B (A is invertible: the last mass is held)."""
    m = [1 + i % 3 for i in range(1, n + 1)]
    k = [10 * i for i in range(1, n + 1)]
    b = [1 + i % 2 for i in range(1, n + 1)]
    K, C = np.zeros((n, n)), np.zeros((n, n))
    for i in range(n):           # k_i, b_i join mass i to mass i+1 (the last: ground)
        K[i, i] += k[i]
        C[i, i] += b[i]
        if i + 1 < n:
            K[i + 1, i + 1] += k[i]
            C[i + 1, i + 1] += b[i]
            K[i, i + 1] = K[i + 1, i] = -k[i]
            C[i, i + 1] = C[i + 1, i] = -b[i]
    Minv = np.diag([1.0 / v for v in m])
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])
    B = np.zeros(2 * n)
    B[n] = 1.0 / m[0]
    return [np.linalg.solve(A, (scipy.linalg.expm(A * x) - np.eye(2 * n)) @ B)[n - 1]
            for x in times]


@pytest.mark.parametrize("n", [8, 26])
def test_numeric_chain_against_its_matrix_exponential(tmp_path, n):
    res = solve(_chain(tmp_path, n)).outputs[f"x_m{n}"]
    times = [0.5, 2.0, 7.0, 30.0]
    want = _by_hand(n, times)
    got = [float(res.response.subs(t, sympy.Float(x, 60)).evalf(40)) for x in times]
    scale = max(abs(v) for v in want)
    assert max(abs(a - b) for a, b in zip(got, want)) < 1e-8 * scale
    # x_N = F / k_N at rest: the last spring holds the whole force
    assert abs(res.figures.final_value - 1 / (10 * n)) < 1e-12
    # the force reaches mass N through each spring-damper pair: zeros -k_i / b_i
    zeros = sorted(float(sympy.re(z)) for z, mult in res.transfer[0].zeros.all()
                   for _ in range(mult))
    assert zeros == pytest.approx(sorted(-10 * i / (1 + i % 2) for i in range(1, n)),
                                  rel=1e-25)
    assert {c.name for c in res.checks} >= {"ode_residual", "initial_conditions", "simulation"}


def test_rational_roots_of_a_wilkinson_like_product():
    # prod (s + j) for j = 1..40 and a quadratic without rational roots
    s = sympy.Symbol("s")
    p = sympy.Poly(sympy.prod([s + j for j in range(1, 41)]) * (3 * s ** 2 - 7) * (2 * s - 5), s)
    found = rational_roots(p.all_coeffs())
    assert found == sorted([Fraction(-j) for j in range(1, 41)] + [Fraction(5, 2)])
    assert rational_roots(sympy.Poly(s ** 30 + 2 * s + 2, s).all_coeffs()) == []
