"""Engine invariants and a second method: random networks checked against
state equations formed independently here (nodal force balance), and a
numeric simulation of those."""

from pathlib import Path

import numpy as np
import pytest
import sympy
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from conftest import EXAMPLE_NAMES
from symdyn.derivation.analysis import analyze
from symdyn.errors import IllPosedError, ProblemError, TopologyError
from symdyn.derivation.graph import build_graph
from symdyn.derivation.determinant import sparse_det
from symdyn.model.problem import load_problem, problem_from_dict
from symdyn.solution.solve import solve


def _problem(elements, outputs, params=None, initial=None):
    return problem_from_dict({"title": "t", "parameters": params or {}, "element": elements,
                              "solve": {"outputs": outputs}, "initial": initial or {}})


@st.composite
def networks(draw):
    """A translational network: one mass on each node, springs and dampers
    between random pairs of nodes (or to ground), a step force on one node."""
    n = draw(st.integers(1, 3))
    nodes = [str(i + 1) for i in range(n)]
    els = [{"kind": "force_source", "name": "F", "nodes": ["g", draw(st.sampled_from(nodes))],
            "input": "step", "amplitude": draw(st.integers(1, 5))}]
    for i, nd in enumerate(nodes):
        els.append({"kind": "mass", "name": f"M{i + 1}", "nodes": [nd],
                    "value": draw(st.integers(1, 6))})
    # keep every node joined to ground through springs or dampers
    for i, nd in enumerate(nodes):
        other = "g" if i == 0 else nodes[draw(st.integers(0, i - 1))]
        kind = draw(st.sampled_from(["spring", "damper"]))
        els.append({"kind": kind, "name": f"{kind[0]}{i + 1}", "nodes": [nd, other],
                    "value": draw(st.integers(1, 9))})
    extra = draw(st.integers(0, 2))
    for j in range(extra):
        a = draw(st.sampled_from(nodes))
        b = draw(st.sampled_from(nodes + ["g"]))
        if a == b:
            continue
        kind = draw(st.sampled_from(["spring", "damper"]))
        els.append({"kind": kind, "name": f"{kind[0]}x{j}", "nodes": [a, b],
                    "value": draw(st.integers(1, 9))})
    return els


def _nodal_model(els):
    """Independent state equations: node velocities and spring forces."""
    nodes = sorted({n for e in els for n in e["nodes"] if n != "g"})
    idx = {n: i for i, n in enumerate(nodes)}
    springs = [e for e in els if e["kind"] == "spring"]
    nv, ns = len(nodes), len(springs)
    A = np.zeros((nv + ns, nv + ns))
    Bv = np.zeros(nv + ns)
    mass = np.zeros(nv)
    for e in els:
        if e["kind"] == "mass":
            mass[idx[e["nodes"][0]]] += e["value"]
    for e in els:
        if e["kind"] == "mass":
            continue
        a, b = e["nodes"]
        if e["kind"] == "damper":
            for p, q in ((a, b), (b, a)):
                if p != "g":
                    A[idx[p], idx[p]] -= e["value"]
                    if q != "g":
                        A[idx[p], idx[q]] += e["value"]
        elif e["kind"] == "force_source":
            Bv[idx[b]] += e["amplitude"]
    for j, e in enumerate(springs):
        a, b = e["nodes"]
        row = nv + j            # F' = k (v_a - v_b); F pulls a back, pushes b
        if a != "g":
            A[row, idx[a]] += e["value"]
            A[idx[a], row] -= 1
        if b != "g":
            A[row, idx[b]] -= e["value"]
            A[idx[b], row] += 1
    for i in range(nv):
        A[i, :] /= mass[i]
        Bv[i] /= mass[i]
    return nodes, springs, A, Bv


@settings(max_examples=12, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(networks())
def test_random_networks_agree_with_nodal_simulation(els):
    nodes, springs, A, Bv = _nodal_model(els)
    out_mass = next(e for e in els if e["kind"] == "mass")
    outputs = [f"v_{out_mass['name']}"] + ([f"F_{springs[0]['name']}"] if springs else [])
    sol = solve(_problem(els, outputs))
    # invariants of the graph
    lg = sol.analysis.graph
    B, N, P = lg.counts()
    assert len(lg.links) == B - N + P
    assert len(sol.analysis.equations.by_kind("continuity")) == N - P
    # characteristic polynomial against the independent model
    s = sympy.Symbol("s")
    exact = sympy.Matrix(A).applyfunc(lambda x: sympy.nsimplify(x, rational=True))
    char_nodal = sympy.Poly(exact.charpoly(s).as_expr(), s)
    T = 6.0
    sim = solve_ivp(lambda t, x: A @ x + Bv, (0, T), np.zeros(len(Bv)), rtol=1e-10,
                    atol=1e-12, t_eval=[0.5, 1.5, 3.0, 6.0])
    for name in outputs:
        res = sol.output(name)
        ode = res.analysis.ode
        lhs = sympy.Poly(sum(c * s ** k for k, c in enumerate(ode.lhs)), s)
        # the output's ODE divides the system's characteristic polynomial
        assert sympy.div(char_nodal, lhs)[1].is_zero
        full = sympy.Poly(sum(c * s ** k for k, c in enumerate(ode.full()[0])), s)
        assert full.degree() == char_nodal.degree() or name.startswith("x_")
        f = sympy.lambdify(sympy.Symbol("t"), res.response, "numpy")
        if name.startswith("v_"):
            ref = sim.y[nodes.index(out_mass["nodes"][0])]
        else:
            ref = sim.y[len(nodes)]
        got = np.array([complex(f(x)).real for x in sim.t])
        assert np.allclose(got, ref, rtol=1e-6, atol=1e-8 * (1 + np.max(np.abs(ref))))


def test_sparse_det_matches_sympy_det():
    from sympy.polys.domains import ZZ
    from sympy.polys.rings import ring
    R, a, b, c = ring("a,b,c", ZZ)
    rows = [{0: a, 1: b, 3: c}, {0: b + 1, 2: a}, {1: c, 2: a * b, 3: 1}, {0: 2, 3: a - c}]
    M = sympy.zeros(4, 4)
    A, Bs, C = sympy.symbols("a b c")
    for i, r in enumerate(rows):
        for j, v in r.items():
            M[i, j] = v.as_expr() if hasattr(v, "as_expr") else v
    got = sparse_det([{k: (R(v) if not hasattr(v, "ring") else v) for k, v in r.items()}
                      for r in rows], 4, R)
    assert sympy.expand(got.as_expr() - M.det()) == 0


def _det_entries():
    from sympy.polys.domains import ZZ
    from sympy.polys.rings import ring
    R, s, a, b, c = ring("s,a,b,c", ZZ)
    return R, [R.one, -R.one, a, -b, a * s + 1, s, R(2), s ** 2 + b, -c * s, 3 * a - c]


@settings(max_examples=60, deadline=None, derandomize=True)
@given(st.integers(2, 6).flatmap(lambda n: st.tuples(
    st.just(n), st.lists(st.tuples(st.integers(0, n - 1), st.integers(0, n - 1),
                                   st.integers(0, 9)), min_size=n, max_size=3 * n))))
def test_sparse_det_with_pivoting_matches_berkowitz(case):
    """Unit pivots and two-entry columns are eliminated before the dynamic
    programme; the determinant must still be sympy's (Berkowitz)."""
    n, entries = case
    R, pool = _det_entries()
    S = sympy.symbols("s a b c")
    rows = [{} for _ in range(n)]
    for i, j, k in entries:
        rows[i][j] = pool[k]
    M = sympy.zeros(n, n)
    for i, r in enumerate(rows):
        for j, v in r.items():
            M[i, j] = v.as_expr(*S)
    got = sparse_det(rows, n, R)
    want = sympy.expand(M.det(method="berkowitz"))
    assert sympy.expand(got.as_expr(*S) - want) == 0


def test_two_masses_on_one_node_are_dependent():
    els = [{"kind": "force_source", "name": "F", "nodes": ["g", "1"]},
           {"kind": "mass", "name": "M1", "nodes": ["1"]},
           {"kind": "mass", "name": "M2", "nodes": ["1"]},
           {"kind": "damper", "name": "b", "nodes": ["1", "g"]}]
    lg = build_graph(_problem(els, ["v_M1"]))
    assert lg.order == 1
    assert [d[0] for d in lg.dependent] == ["M2"]


def test_across_source_loop_and_through_source_cut_set():
    loop = [{"kind": "velocity_source", "name": "V1", "nodes": ["g", "1"]},
            {"kind": "velocity_source", "name": "V2", "nodes": ["g", "1"]},
            {"kind": "damper", "name": "b", "nodes": ["1", "g"]}]
    with pytest.raises(IllPosedError, match=r"V1, V2 .*loop"):
        build_graph(_problem(loop, ["F_b"]))
    cut = [{"kind": "force_source", "name": "F1", "nodes": ["g", "1"]},
           {"kind": "force_source", "name": "F2", "nodes": ["1", "2"]},
           {"kind": "mass", "name": "M", "nodes": ["2"]},
           {"kind": "spring", "name": "K", "nodes": ["1", "g"]}]
    # F2 alone carries flow into node 2's side only with M: fine; cut F2 off
    build_graph(_problem(cut, ["v_M"]))
    cut2 = [{"kind": "force_source", "name": "F1", "nodes": ["g", "1"]},
            {"kind": "force_source", "name": "F2", "nodes": ["1", "g"]}]
    with pytest.raises(IllPosedError, match="cut set"):
        build_graph(_problem(cut2, ["v_F1"]))


def test_floating_part_is_an_error():
    els = [{"kind": "force_source", "name": "F", "nodes": ["g", "1"]},
           {"kind": "mass", "name": "M", "nodes": ["1"]},
           {"kind": "spring", "name": "K", "nodes": ["5", "6"]}]
    with pytest.raises(TopologyError, match="not connected to the ground"):
        build_graph(_problem(els, ["v_M"]))


def test_unknown_output_is_named():
    els = [{"kind": "force_source", "name": "F", "nodes": ["g", "1"]},
           {"kind": "mass", "name": "M", "nodes": ["1"]}]
    with pytest.raises(ProblemError, match="v_X"):
        _problem(els, ["v_X"])


def test_free_response_from_initial_displacement():
    # M x'' + K x = 0, x(0) = 1: x = cos(sqrt(K/M) t)
    els = [{"kind": "mass", "name": "M", "nodes": ["1"]},
           {"kind": "spring", "name": "K", "nodes": ["1", "g"]}]
    sol = solve(_problem(els, ["x_M"], {"M": 1, "K": 4}, {"x_M": 1}))
    t = sympy.Symbol("t")
    assert sympy.simplify(sol.output("x_M").response - sympy.cos(2 * t)) == 0
    assert sol.output("x_M").analysis.ode.order == 2


def test_impulse_changes_momentum():
    # M v' + b v = A delta: v(0+) = A/M, v = (A/M) exp(-b t/M)
    els = [{"kind": "force_source", "name": "F", "nodes": ["g", "1"], "input": "impulse"},
           {"kind": "mass", "name": "M", "nodes": ["1"]},
           {"kind": "damper", "name": "b", "nodes": ["1", "g"]}]
    sol = solve(_problem(els, ["v_M"], {"M": 2, "b": 4, "F": 6}))
    t = sympy.Symbol("t")
    assert sympy.simplify(sol.output("v_M").response - 3 * sympy.exp(-2 * t)) == 0


def test_dependent_storage_jump_through_input_derivative():
    # velocity source V step on a capacitor-like mass through nothing: a mass
    # driven directly by a velocity source is dependent; its force is M V' (an
    # impulse at 0) and zero for t > 0; the damper in parallel carries b V.
    els = [{"kind": "velocity_source", "name": "V", "nodes": ["g", "1"]},
           {"kind": "mass", "name": "M", "nodes": ["1"]},
           {"kind": "damper", "name": "b", "nodes": ["1", "g"]}]
    sol = solve(_problem(els, ["F_b", "F_V"], {"M": 2, "b": 3, "V": 5}))
    assert sol.order == 0
    assert sympy.simplify(sol.output("F_b").response - 15) == 0
    assert sympy.simplify(sol.output("F_V").response - 15) == 0


def test_series_springs_state_jump_through_E():
    # V step -> K1 -> node 2 -> K2 -> node 3 -> b to ground; K1 and K2 in series
    # (dependent). keq = K1 K2 / (K1 + K2); F = V b (1 - exp(-keq t / b)).
    els = [{"kind": "velocity_source", "name": "V", "nodes": ["g", "1"]},
           {"kind": "spring", "name": "K1", "nodes": ["1", "2"]},
           {"kind": "spring", "name": "K2", "nodes": ["2", "3"]},
           {"kind": "damper", "name": "b", "nodes": ["3", "g"]}]
    sol = solve(_problem(els, ["F_K1", "v_K1"], {"K1": 3, "K2": 6, "b": 1, "V": 2}))
    t = sympy.Symbol("t")
    assert sol.order == 1
    F = sol.output("F_K1").response
    assert sympy.simplify(F - 2 * (1 - sympy.exp(-2 * t))) == 0
    # the spring K1 takes its share of the velocity step at once: v_K1(0+) = V K2/(K1+K2)
    assert sympy.simplify(sol.output("v_K1").response.subs(t, 0) - sympy.Rational(4, 3)) == 0


def test_symbolic_ode_has_no_common_factor():
    els = [{"kind": "force_source", "name": "F", "nodes": ["g", "1"]},
           {"kind": "mass", "name": "M", "nodes": ["1"]},
           {"kind": "spring", "name": "K", "nodes": ["1", "g"]},
           {"kind": "damper", "name": "b", "nodes": ["1", "g"]}]
    an = analyze(_problem(els, ["x_M", "F_K"]))
    ode = an.output("x_M").ode
    assert [str(c) for c in ode.lhs] == ["K", "b", "M"]
    assert [str(c) for c in ode.rhs["F"]] == ["1"]
    ode = an.output("F_K").ode
    assert [str(c) for c in ode.lhs] == ["K", "b", "M"]
    assert [str(c) for c in ode.rhs["F"]] == ["K"]


def test_mixed_exact_and_numeric_roots():
    """Regression: a quadratic factor (exact radicals) beside a cubic (numeric
    roots) in one characteristic polynomial."""
    els = [{"kind": "force_source", "name": "F", "nodes": ["g", "1"], "amplitude": 1},
           {"kind": "mass", "name": "M1", "nodes": ["1"], "value": 1},
           {"kind": "mass", "name": "M2", "nodes": ["2"], "value": 1},
           {"kind": "mass", "name": "M3", "nodes": ["3"], "value": 2},
           {"kind": "spring", "name": "s1", "nodes": ["1", "g"], "value": 1},
           {"kind": "spring", "name": "s2", "nodes": ["2", "1"], "value": 2},
           {"kind": "spring", "name": "s3", "nodes": ["3", "2"], "value": 2}]
    sol = solve(_problem(els, ["v_M1"]))
    # by hand: M1 x1'' = 1 - x1 - 2 (x1 - x2), x2'' = -2 (x2 - x1) - 2 (x2 - x3),
    # 2 x3'' = -2 (x3 - x2), from rest; v_M1 = x1'

    def rhs(_, z):
        x1, x2, x3, v1, v2, v3 = z
        return [v1, v2, v3, 1 - x1 - 2 * (x1 - x2), -2 * (x2 - x1) - 2 * (x2 - x3),
                -(x3 - x2)]
    times = [0.5, 1.7, 4.0, 9.0]
    ref = solve_ivp(rhs, (0, 9), [0] * 6, t_eval=times, rtol=1e-11, atol=1e-13).y[3]
    y = sol.output("v_M1").response
    t = sympy.Symbol("t")
    got = [float(sympy.re(y.subs(t, x).evalf())) for x in times]
    assert np.allclose(got, ref, rtol=1e-7, atol=1e-9)


def test_basis_derivatives_at_zero_against_differentiation():
    """Regression: the closed-form derivative matrix of the homogeneous basis
    (a real recursion for e^{at} cos/sin bt) against sympy's diff."""
    from symdyn.solution.response import char_roots
    t = sympy.Symbol("t")
    for coeffs in ([0, 5, 2, 1], [10, 0, 7, 0, 1], [4, 4, 5, 2, 1]):
        roots = char_roots(coeffs)
        n = len(coeffs) - 1
        rows = roots.derivatives_at_zero(n)
        for k in range(n):
            for f, got in zip(roots.basis(), rows[k]):
                want = sympy.diff(f, t, k).subs(t, 0)
                assert sympy.N(got - want, 20) == 0 or abs(sympy.N(got - want)) < 1e-12


def _md(inputs, values):
    """Mass M and damper b to ground, driven by the given force sources."""
    els = [dict(src) for src in inputs] + [
        {"kind": "mass", "name": "M", "nodes": ["1"]},
        {"kind": "damper", "name": "b", "nodes": ["1", "g"]}]
    return _problem(els, ["v_M"], values)


def test_sinusoidal_input():
    # v' + v = sin t, v(0) = 0: v_p = (sin t - cos t)/2, v = v_p + e^{-t}/2
    t = sympy.Symbol("t")
    p = _md([{"kind": "force_source", "name": "F", "nodes": ["g", "1"], "input": "sin",
              "frequency": "w"}], {"M": 1, "b": 1, "F": 1, "w": 1})
    v = solve(p).output("v_M").response
    want = (sympy.sin(t) - sympy.cos(t)) / 2 + sympy.exp(-t) / 2
    assert sympy.simplify(v - want) == 0


def test_ramp_input():
    # v' + v = 2 t: v = 2 t - 2 + 2 e^{-t}
    t = sympy.Symbol("t")
    p = _md([{"kind": "force_source", "name": "F", "nodes": ["g", "1"], "input": "ramp"}],
            {"M": 1, "b": 1, "F": 2})
    assert sympy.simplify(solve(p).output("v_M").response - (2 * t - 2 + 2 * sympy.exp(-t))) \
        == 0


def test_two_sources_superpose_with_their_signs():
    # F1 pushes node 1 (g -> 1), F2 on [1, g] pulls it: v' + 2 v = F1 - F2 = 2 - 4
    t = sympy.Symbol("t")
    p = _md([{"kind": "force_source", "name": "F1", "nodes": ["g", "1"]},
             {"kind": "force_source", "name": "F2", "nodes": ["1", "g"]}],
            {"M": 1, "b": 2, "F1": 2, "F2": 4})
    out = solve(p).output("v_M")
    assert [str(c) for c in out.analysis.ode.rhs["F1"]] == ["1"]
    assert [str(c) for c in out.analysis.ode.rhs["F2"]] == ["-1"]
    assert sympy.simplify(out.response - (-1 + sympy.exp(-2 * t))) == 0


def test_input_that_is_no_exponential_polynomial_keeps_the_ode():
    """sqrt(t) is no exponential polynomial (issue #20, 7): the response is the
    convolution, by hand v' + v = sqrt(t), v(0) = 0 gives
    v = sqrt(t) - (sqrt(pi)/2) e^{-t} erfi(sqrt(t)) (it was refused before)."""
    from scipy.special import erfi
    p = _md([{"kind": "force_source", "name": "F", "nodes": ["g", "1"], "input": "expression",
              "expression": "sqrt(t)"}], {"M": 1, "b": 1})
    out = solve(p).output("v_M")
    assert [str(c) for c in out.analysis.ode.lhs] == ["b", "M"]
    for x in (0.2, 1.0, 3.5):
        want = np.sqrt(x) - np.sqrt(np.pi) / 2 * np.exp(-x) * erfi(np.sqrt(x))
        assert abs(complex(out.response.subs(T_, x).evalf(20)) - want) < 1e-10


def test_eighth_order_chain_against_nodal_simulation():
    els = [{"kind": "force_source", "name": "F", "nodes": ["g", "1"], "amplitude": 1}]
    for i in range(1, 5):
        nxt = str(i + 1) if i < 4 else "g"
        els += [{"kind": "mass", "name": f"M{i}", "nodes": [str(i)], "value": 1 + i % 2},
                {"kind": "spring", "name": f"s{i}", "nodes": [str(i), nxt], "value": 3 * i},
                {"kind": "damper", "name": f"d{i}", "nodes": [str(i), nxt], "value": 1}]
    sol = solve(_problem(els, ["v_M4"]))
    assert sol.order == 8
    nodes, springs, A, Bv = _nodal_model(els)
    sim = solve_ivp(lambda t, x: A @ x + Bv, (0, 8), np.zeros(len(Bv)), rtol=1e-11,
                    atol=1e-13, t_eval=[1.0, 3.0, 8.0])
    f = sympy.lambdify(sympy.Symbol("t"), sol.output("v_M4").response, "numpy")
    got = np.array([complex(f(x)).real for x in sim.t])
    assert np.allclose(got, sim.y[nodes.index("4")], rtol=1e-7, atol=1e-10)


def test_notebook_display():
    import symdyn     # the package's own names give the records their display
    sol = symdyn.solve(_md([{"kind": "force_source", "name": "F", "nodes": ["g", "1"]}],
                    {"M": 5, "b": 2, "F": 10}))
    assert "Linear graph" in sol._repr_markdown_()
    assert r"\frac{d v_{M}}{dt}" in sol._repr_latex_()


def test_symbolic_response_singular_at_the_values_is_dropped():
    """Regression: exp input whose rate equals the pole (resonance): the
    generic symbolic formula divides by M a - b = 0 and must not be printed;
    the numeric response is t e^{-2t} (v' + 2 v = e^{-2t})."""
    t = sympy.Symbol("t")
    p = _md([{"kind": "force_source", "name": "F", "nodes": ["g", "1"], "input": "exp",
              "rate": "a"}], {"M": 1, "b": 2, "F": 1, "a": 2})
    out = solve(p).output("v_M")
    assert sympy.simplify(out.response - t * sympy.exp(-2 * t)) == 0
    assert out.response_symbolic is None


EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.mark.parametrize("name", EXAMPLE_NAMES)
def test_numeric_ode_from_specialised_matrices(name):
    """The numeric ODE comes from the determinants of the matrices with the
    values put in; it must equal the symbolic polynomials with the values put
    in (both sides, before and after cancellation)."""
    from symdyn.derivation.specialise import numeric_coefficients
    problem = load_problem(EXAMPLES / f"{name}.toml")
    subs = problem.substitutions
    an = analyze(problem)
    for out in an.outputs.values():
        ode = out.ode
        if not all(g in subs for g in ode.system.gens[1:]):
            continue
        for full in (False, True):
            lhs_p = ode.full_lhs_poly if full else ode.lhs_poly
            rhs_p = ode.full_rhs_poly if full else ode.rhs_poly
            lhs, rhs = ode.numeric(subs, full)
            assert lhs == numeric_coefficients(ode.system, lhs_p, subs)
            for u, p in rhs_p.items():
                want = numeric_coefficients(ode.system, p, subs) if p else [0]
                assert rhs[u] == want


@pytest.mark.parametrize("text", [
    "3 - 2*t*exp(-t/2)*cos(3*t) + 0.5*exp(-2*t)*sin(t/3) + t**2",
    "exp(1 - t)*cos(2*t + 1)",                       # not the fast form: general reading
    "sqrt(2)*exp(-pi*t)*sin(sqrt(3)*t)*t**3 - 7",
    "0",
])
def test_derivative_values_match_sympy_diff(text):
    """Closed-form derivatives of a response against sympy's diff and evalf."""
    from symdyn.model.elements import t as T
    from symdyn.solution.response import derivative_values
    expr = sympy.parse_expr(text, local_dict={"t": T})      # test data, not user text
    times = [0.0, 0.3, 1.7]
    got = derivative_values(expr, 4, times)
    for row, x in zip(got, times):
        for k, v in enumerate(row):
            want = complex(sympy.diff(expr, T, k).subs(T, sympy.Float(x, 30)).evalf(30))
            assert abs(v - want) <= 1e-12 * max(1.0, abs(want))


from symdyn.model.elements import t as T_  # noqa: E402


def test_expm_matches_scipy():
    from scipy.linalg import expm
    from symdyn.solution.verify import _expm
    rng = np.random.default_rng(7)
    cases = [rng.normal(size=(6, 6)) * 40,                       # large norm: many squarings
             np.array([[-3.0, 1.0, 0.0], [0.0, -3.0, 1.0], [0.0, 0.0, -3.0]]) * 5,  # a Jordan block
             np.array([[0.0, 1.0], [-400.0, -0.2]]) * 3,          # lightly damped oscillator
             rng.normal(size=(5, 5)) + 1j * rng.normal(size=(5, 5))]
    for M in cases:
        want = expm(M)
        assert np.allclose(_expm(M), want, rtol=1e-9, atol=1e-12 * np.abs(want).max())


@pytest.mark.parametrize("name", ["ps3/problem1", "domains/rlc_series", "mechanical/dependent_series_springs",
                                  "mechanical/quarter_car", "mechanical/nise_2dof", "domains/thermal_heater"])
def test_state_space_check_tells_a_wrong_response(name):
    """The independent state-space route agrees with the response, and tells
    one that is wrong by a small decaying term."""
    from symdyn.solution.verify import SIMULATION_TOL, _simulate
    problem = load_problem(EXAMPLES / f"{name}.toml")
    sol = solve(problem)
    for res in sol.outputs.values():
        if res.response is None:
            continue
        times = [res.figures.t_end * f for f in (0.05, 0.2, 0.4, 0.6, 0.8, 1.0)]
        vals = [complex(res.response.subs(T_, x).evalf(30)) for x in times]
        scale = max(abs(v) for v in vals)
        assert _simulate(sol.analysis, sol.prestate, res, problem.substitutions, times, vals) < SIMULATION_TOL
        wrong = [v + 1e-3 * scale * np.exp(-x / times[-1]) for v, x in zip(vals, times)]
        assert _simulate(sol.analysis, sol.prestate, res, problem.substitutions, times, wrong) > 1e-4


@settings(max_examples=40, deadline=None, derandomize=True)
@given(st.lists(st.integers(-40, 40), min_size=4, max_size=12).filter(lambda c: c[-1] != 0))
def test_polished_roots_match_mpmath(coeffs):
    """Newton-polished numpy roots against mpmath's own polyroots (30 digits)."""
    import mpmath
    from symdyn.solution.roots import NUMERIC_DIGITS, _polished_roots
    s = sympy.Symbol("s")
    q = sympy.Poly(sum(c * s ** k for k, c in enumerate(coeffs)), s)
    for f, _ in q.factor_list()[1]:
        if f.degree() <= 2:
            continue
        found = _polished_roots(f)
        if found is None:
            continue
        real, pairs = found
        got = sorted([complex(x) for x in real] + [complex(a, b) for a, b in pairs]
                     + [complex(a, -b) for a, b in pairs], key=lambda z: (z.real, z.imag))
        with mpmath.workdps(40):
            want = mpmath.polyroots([int(c) for c in f.all_coeffs()], maxsteps=400, extraprec=200)
        want = sorted((complex(z) for z in want), key=lambda z: (z.real, z.imag))
        assert len(got) == len(want)
        for a, b in zip(got, want):
            assert abs(a - b) <= 1e-12 * max(1, abs(b))
        for x in real:        # 30 digits: the residual in high precision is tiny
            with mpmath.workdps(NUMERIC_DIGITS + 10):
                cs = [mpmath.mpf(int(c)) for c in f.all_coeffs()]
                ds = [c * (len(cs) - 1 - i) for i, c in enumerate(cs[:-1])]
                r = mpmath.mpf(str(x))
                assert abs(mpmath.polyval(cs, r)) <= mpmath.mpf(10) ** (-NUMERIC_DIGITS + 6) * \
                    max(1, abs(mpmath.polyval(ds, r)) * abs(r))


def test_symbolic_undamped_resonance():
    """M x'' + k x = F cos(w t) with w = sqrt(k/M), from rest: by hand,
    x = F t sin(w t) / (2 M w) (the secular term; no special case)."""
    els = [{"kind": "force_source", "name": "F", "nodes": ["g", "1"], "input": "cos",
            "frequency": "sqrt(k/M)"},
           {"kind": "mass", "name": "M", "nodes": ["1"]},
           {"kind": "spring", "name": "k", "nodes": ["1", "g"]}]
    sol = solve(_problem(els, ["x_M"], {"M": "M", "k": "k", "F": "F"}))
    y = sol.outputs["x_M"].response_symbolic
    M, k, F = (sympy.Symbol(n, positive=True) for n in "MkF")
    w = sympy.sqrt(k / M)
    want = F * T_ * sympy.sin(w * T_) / (2 * M * w)
    byname = {s: {"M": M, "k": k, "F": F}.get(s.name, s) for s in y.free_symbols}
    for x in (0.3, 1.1, 2.9):
        vals = {M: 2, k: 3, F: 5, T_: x}
        assert abs(complex(y.xreplace(byname).subs(vals)) - complex(want.subs(vals))) < 1e-12


@pytest.mark.parametrize("n", [1, 2, 3, 5])
def test_chain_characteristic_polynomial_is_the_continuant(n):
    """The benchmark chain: symdyn's ODE for the last mass's displacement has
    the continuant of M s^2 + B s + K (benchmarks/floor_charpoly.py, written
    from the physics) as its left side, and k1..kn-... on the right."""
    import sys
    bench = Path(__file__).resolve().parents[2] / "benchmarks"
    sys.path.insert(0, str(bench))
    try:
        from chain import chain_toml
        from floor_charpoly import charpoly
    finally:
        sys.path.remove(str(bench))
    import tomllib
    problem = problem_from_dict(tomllib.loads(chain_toml(n)))
    ode = analyze(problem).outputs[f"x_m{n}"].ode
    s = sympy.Symbol("s")
    lhs = sum(c * s ** k for k, c in enumerate(ode.lhs))
    want = charpoly(n).as_expr()
    names = {x.name: x for x in want.free_symbols}
    lhs = lhs.xreplace({x: names.get(x.name, x) for x in lhs.free_symbols})
    want = want.xreplace({names["s"]: s}) if "s" in names else want
    ratio = sympy.cancel(lhs / want)
    assert ratio.is_number and ratio != 0
    # the right side: the product of the couplings b_i s + k_i
    rhs = sum(c * s ** k for k, c in enumerate(ode.rhs["F"]))
    rhs = rhs.xreplace({x: names.get(x.name, x) for x in rhs.free_symbols})
    prod = sympy.Mul(*[names[f"b{i}"] * s + names[f"k{i}"] for i in range(1, n)])
    assert sympy.cancel(rhs / prod / ratio) == 1


def test_irrational_parameter_values_solve(tmp_path):
    """Regression (review): a value given as an irrational expression made the
    numeric root polishing read a coefficient as a fraction and crash."""
    text = (EXAMPLES / "mechanical/quarter_car.toml").read_text().replace("b = 1000", 'b = "1000*sqrt(2)"')
    path = tmp_path / "q.toml"
    path.write_text(text)
    sol = solve(load_problem(path))
    res = sol.outputs["v_m2"]
    assert res.response is not None
    # the same car with b a float equal to 1000 sqrt(2) (a second route: the
    # integer ring and float values instead of the expression domain)
    path.write_text(text.replace('b = "1000*sqrt(2)"', f"b = {1000 * 2 ** 0.5!r}"))
    near = solve(load_problem(path)).outputs["v_m2"].response
    t = sympy.Symbol("t")
    for x in (0.05, 0.3, 1.0):
        a, b = (complex(e.subs(t, x).evalf(20)) for e in (res.response, near))
        assert abs(a - b) <= 1e-9 * max(1.0, abs(b))


def test_exponents_equal_as_numbers_are_merged():
    """Regression (review): e^{-t} + e^{-1.0 t} read as one exponent lost a term."""
    from symdyn.solution.response import derivative_values, sample
    expr = sympy.exp(-T_) + sympy.exp(sympy.Float(-1.0) * T_)
    assert abs(sample(expr, [0.7])[0] - 2 * np.exp(-0.7)) < 1e-12
    assert abs(derivative_values(expr, 1, [0.7])[0][1] + 2 * np.exp(-0.7)) < 1e-12


def test_without_integrator_forgets_numeric_values():
    """Regression (review): numeric values cached before the integrator of a
    displacement output was divided out were returned stale."""
    problem = load_problem(EXAMPLES / "mechanical/quarter_car.toml")
    full = analyze(problem).outputs["x_m2"].ode
    subs = problem.substitutions
    before = full.numeric(subs)[0]
    ode = full.without_integrator()
    after = ode.numeric(subs)[0]
    assert full.numeric(subs)[0] == before
    from symdyn.derivation.specialise import numeric_coefficients
    assert after == numeric_coefficients(ode.system, ode.lhs_poly, subs) and after != before


def test_growing_response_is_sketched_over_its_growth_time():
    """M v' + b v = e^{100 t} (a growing input): by hand v = (e^{100t} - e^{-bt/M}) /
    (100 M + b); the sketch spans three growth times, 0.03 s, not 10 s where
    the samples would overflow."""
    els = [{"kind": "force_source", "name": "F", "nodes": ["g", "1"], "input": "exp",
            "rate": -100},
           {"kind": "mass", "name": "M", "nodes": ["1"]},
           {"kind": "damper", "name": "b", "nodes": ["1", "g"]}]
    sol = solve(_problem(els, ["v_M"], {"M": 1, "b": 2, "F": 1}))
    res = sol.outputs["v_M"]
    assert abs(res.figures.t_end - 0.03) < 1e-12
    want = (np.exp(3.0) - np.exp(-0.06)) / 102
    assert abs(complex(res.response.subs(T_, 0.03)) - want) < 1e-12
    from symdyn.presentation.figures.sketch import sketch_data
    data = sketch_data(res)
    assert all(np.isfinite(data["y"])) and abs(data["y"][-1] - want) < 1e-9
