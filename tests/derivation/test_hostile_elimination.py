"""Hostile input (issue #19, group 4): elimination that stops before it hurts.

A symbolic chain of 12 masses (11 million terms in its characteristic
polynomial) must stop early with the "too many terms" message; a chain with
numbers for every parameter must never build the symbolic polynomial and
must solve. The expected ODE of a chain comes from the physics, independently
of the engine: M x'' + B x' + K x = f with tridiagonal M, B, K, whose
determinant det(M s^2 + B s + K) is a continuant; the response from scipy's
integration of those second-order equations.
"""

import json
import resource
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
import sympy
from scipy.integrate import solve_ivp

from symdyn.derivation.analysis import MAX_SHOWN_TERMS, analyze
from symdyn.derivation.determinant import Budget, sparse_det
from symdyn.errors import LimitError
from symdyn.model.problem import load_problem

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "benchmarks"))
from chain import chain_toml  # noqa: E402  (the benchmark's generator of chains)


def _values(n):
    """m_i, k_i, b_i of benchmarks/chain.py's numeric chain (read from its file)."""
    return ([1 + i % 3 for i in range(1, n + 1)], [10 * i for i in range(1, n + 1)],
            [1 + i % 2 for i in range(1, n + 1)])


def _chain_polys(n):
    """det(M s^2 + B s + K) and the numerator of X_n(s) / F(s), by hand.

    Mass i is joined to mass i+1 by spring k_i and damper b_i, the last mass
    to ground by k_n, b_n; the force acts on mass 1. The dynamic stiffness is
    tridiagonal: diagonal m_i s^2 + z_{i-1} + z_i (z_0 = 0, z_i = b_i s + k_i),
    off-diagonal -z_i. Its determinant is the continuant; X_n / F is the
    cofactor prod(z_1 .. z_{n-1}) over it.
    """
    s = sympy.Symbol("s")
    m, k, b = _values(n)
    z = [b[i] * s + k[i] for i in range(n)]
    diag = [m[i] * s ** 2 + z[i] + (z[i - 1] if i else 0) for i in range(n)]
    f_prev, f = sympy.Integer(1), diag[0]
    for i in range(1, n):
        f_prev, f = f, sympy.expand(diag[i] * f - z[i - 1] ** 2 * f_prev)
    num = sympy.expand(sympy.prod(z[: n - 1]))
    return sympy.Poly(f, s), sympy.Poly(num, s)


def _write(tmp_path, n, numeric):
    path = tmp_path / f"chain{n}.toml"
    path.write_text(chain_toml(n, numeric=numeric))
    return path


def _run(*args, timeout=120):
    return subprocess.run([sys.executable, "-m", "symdyn", *map(str, args)],
                          capture_output=True, text=True, timeout=timeout)


def test_a_symbolic_chain_of_12_stops_early_and_small(tmp_path):
    src = _write(tmp_path, 12, numeric=False)
    out = tmp_path / "out.json"
    proc = _run("solve", src, "--format", "json", "-o", out)
    assert proc.returncode == 1
    line, = proc.stderr.strip().splitlines()
    assert "the symbolic elimination grew past" in line and "terms" in line
    assert "give numbers for the parameters" in line
    assert not out.exists()
    # every child of this test process so far: well under the 2 GB budget
    assert resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss < 2 * 1024 * 1024


@pytest.mark.parametrize("n", [12, 20])
def test_a_numeric_chain_is_eliminated_with_its_values(tmp_path, n):
    problem = load_problem(_write(tmp_path, n, numeric=True))
    an = analyze(problem)
    assert an.numeric_elimination and f"{MAX_SHOWN_TERMS:,} terms" in an.numeric_elimination
    ode = an.output(f"x_m{n}").ode
    assert ode.system.gens[1:] == ()               # a ring in s alone: no symbolic polynomial
    lhs, rhs = ode.numeric(problem.substitutions)
    den, num = _chain_polys(n)
    assert len(lhs) - 1 == den.degree() == 2 * n
    # the same ODE up to one nonzero factor (the lead coefficients' ratio)
    ratio = Fraction(int(den.LC()), 1) / Fraction(lhs[-1].p, lhs[-1].q)
    for k, c in enumerate(reversed(den.all_coeffs())):
        assert Fraction(int(c)) == ratio * Fraction(lhs[k].p, lhs[k].q)
    (u, coeffs), = rhs.items()
    for k, c in enumerate(reversed(num.all_coeffs())):
        assert Fraction(int(c)) == ratio * Fraction(coeffs[k].p, coeffs[k].q)


def _simulated(n, times):
    """x_n(t) of the chain from rest under a unit step force on mass 1, by
    scipy's integration of M x'' + B x' + K x = f (built here, not by symdyn)."""
    m, k, b = _values(n)
    M = np.diag(np.array(m, dtype=float))
    K, B = np.zeros((n, n)), np.zeros((n, n))
    for i in range(n):
        for A, c in ((K, k[i]), (B, b[i])):
            A[i, i] += c
            if i + 1 < n:
                A[i + 1, i + 1] += c
                A[i, i + 1] -= c
                A[i + 1, i] -= c
    f = np.zeros(n)
    f[0] = 1.0
    Minv = np.linalg.inv(M)

    def rhs(_, y):
        x, v = y[:n], y[n:]
        return np.concatenate([v, Minv @ (f - B @ v - K @ x)])

    sol = solve_ivp(rhs, (0, max(times)), np.zeros(2 * n), t_eval=times, rtol=1e-10,
                    atol=1e-13, method="DOP853")
    return sol.y[n - 1]


def test_a_numeric_chain_of_20_solves_and_agrees_with_a_simulation(tmp_path):
    src = _write(tmp_path, 20, numeric=True)         # F = 1: a unit step
    out = tmp_path / "out.json"
    proc = _run("solve", src, "--format", "json", "-o", out)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(out.read_text())
    assert data["numeric_elimination"]
    o, = data["outputs"]
    assert o["ode_form"] == "numeric" and o["variable"] == "x_m20"
    t = sympy.Symbol("t")
    y = sympy.sympify(o["response"], locals={"t": t})    # symdyn's own output, read back
    times = [0.5, 2.0, 5.0, 10.0, 20.0]
    expected = _simulated(20, times)
    got = [float(y.subs(t, x)) for x in times]
    scale = max(abs(v) for v in expected)
    assert max(abs(a - b) for a, b in zip(got, expected)) < 1e-6 * scale
    assert all(c["passed"] for c in o["checks"])


def test_a_symbolic_problem_past_the_budget_is_refused_not_replaced(tmp_path):
    """Without values there is nothing to fall back on: the limit is the answer."""
    problem = load_problem(_write(tmp_path, 11, numeric=False))
    with pytest.raises(LimitError, match="grew past"):
        analyze(problem)


def test_the_budget_stops_a_determinant_by_terms_and_by_time():
    from sympy.polys.domains import ZZ
    from sympy.polys.rings import ring
    R, *xs = ring(",".join(f"x{i}" for i in range(6)), ZZ)
    rows = [{j: sum(xs) ** ((i + j) % 3 + 1) for j in range(6)} for i in range(6)]
    with pytest.raises(LimitError) as info:
        sparse_det(rows, 6, R, Budget(terms=50))
    assert info.value.budget == "terms"
    with pytest.raises(LimitError) as info:
        sparse_det(rows, 6, R, Budget(seconds=0.0))
    assert info.value.budget == "time" and "longer than" in str(info.value)
    # and within its budget the same determinant is the one sympy finds
    small = [{j: rows[i][j] for j in range(3)} for i in range(3)]
    M = sympy.Matrix(3, 3, lambda i, j: small[i][j].as_expr())
    assert sparse_det(small, 3, R).as_expr() == sympy.expand(M.det(method="berkowitz"))
