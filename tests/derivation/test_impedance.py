"""Issue #28 §3: impedances by inspection (``--method impedance``). Every matrix
here is written by hand from Nise's rule (Control Systems Engineering, §2.5-2.8):
on the diagonal the sum of the impedances connected to the motion (mass M s^2,
damper f s, spring K; inertia J s^2, B s, K), off it minus the impedances between
two motions, the forces on the right; electrical networks by nodal analysis in
admittances (C s, 1/R, 1/(L s)); a two-port's far side reflected by the square of
its ratio (a gear's (N1/N2)^2, a lever's (l2/l1)^2, a transformer's (n2/n1)^2).
None of it is read from the engine."""

from pathlib import Path

import pytest
import sympy

from symdyn.cli import main
from symdyn.derivation.analysis import analyze
from symdyn.derivation.methods.impedance import node_route, node_system
from symdyn.errors import RouteError
from symdyn.model.problem import load_problem, problem_from_dict
from symdyn.solution.solve import solve

ROOT = Path(__file__).resolve().parents[2]
EX = ROOT / "examples"
s = sympy.Symbol("s")


def _system(path):
    a = analyze(load_problem(path))
    return a, node_system(a)


def _by_name(expr):
    """The expression with every symbol replaced by a plain one of its name."""
    return expr.xreplace({x: sympy.Symbol(x.name) for x in expr.free_symbols})


def _matrix_is(system, order, want):
    """``system.Z`` (rows and columns in ``order`` of unknowns) entry by entry."""
    idx = [system.unknowns.index(u) for u in order]
    for i, a in enumerate(idx):
        for j, b in enumerate(idx):
            got = _by_name(system.Z[a, b])
            assert sympy.simplify(got - want[i][j]) == 0, (order[i], order[j], got, want[i][j])


def _rhs(system, order):
    return [_by_name(system.rhs[system.unknowns.index(u)]) for u in order]


def _sym(names):
    return sympy.symbols(names)


def test_three_masses_entry_by_entry():
    """examples/routes/impedance_3dof.toml: K1, f1 from M1 to the wall, K2 from M1 to
    M2, f2 from M2 to the wall, f3 from M2 to M3, K3 from M3 to the wall, F on M3."""
    M1, M2, M3, K1, K2, K3, f1, f2, f3, F = _sym("M1 M2 M3 K1 K2 K3 f1 f2 f3 F")
    _, ns = _system(EX / "routes" / "impedance_3dof.toml")
    order = ["X_1", "X_2", "X_3"]
    _matrix_is(ns, order, [
        [M1 * s**2 + f1 * s + K1 + K2, -K2, 0],
        [-K2, M2 * s**2 + (f2 + f3) * s + K2, -f3 * s],
        [0, -f3 * s, M3 * s**2 + f3 * s + K3]])
    assert _rhs(ns, order) == [0, 0, F]


def test_nise_three_dof_entry_by_entry_and_cramer():
    """tests/data/routes/three_dof.toml (fv3 from M1 to M3, fv4 from M2 to M3, f on M1);
    X1/F by Cramer's rule: the minor of Z11 over det Z."""
    M1, M2, M3, K1, K2, K3, v1, v2, v3, v4 = _sym("M1 M2 M3 K1 K2 K3 fv1 fv2 fv3 fv4")
    a, ns = _system(ROOT / "tests" / "data" / "routes" / "three_dof.toml")
    order = ["X_1", "X_2", "X_3"]
    Z = [[M1 * s**2 + (v1 + v3) * s + K1 + K2, -K2, -v3 * s],
         [-K2, M2 * s**2 + (v2 + v4) * s + K2, -v4 * s],
         [-v3 * s, -v4 * s, M3 * s**2 + (v3 + v4) * s + K3]]
    _matrix_is(ns, order, Z)
    Zm = sympy.Matrix(Z)
    want = Zm.minor_submatrix(0, 0).det() / Zm.det()
    num, den = node_route(a, "x_M1", ns).tf["f"]
    assert sympy.simplify(_by_name(num / den) - want) == 0


def test_a_gear_reflects_the_load_by_the_square_of_the_teeth_ratio():
    """Nise §2.8: J_eq = J1 + (N1/N2)^2 J2, D_eq = D1 + (N1/N2)^2 D2,
    K_eq = (N1/N2)^2 K2; theta2 = -(N1/N2) theta1 (an external mesh)."""
    J1, J2, D1, D2, K2, N1, N2 = _sym("J1 J2 D1 D2 K2 N1 N2")
    a, ns = _system(EX / "routes" / "impedance_gear.toml")
    N = N1 / N2
    z1 = (J1 + N**2 * J2) * s**2 + (D1 + N**2 * D2) * s + N**2 * K2
    _matrix_is(ns, ["Theta_1"], [[z1]])
    (r,) = ns.reflections
    assert sympy.simplify(_by_name(r.factor) + N) == 0
    moved = {name: _by_name(after - _by_name(before) * r.factor**2) for name, before, after
             in r.moved}
    assert set(moved) == {"J2", "D2", "K2"} and all(v == 0 for v in moved.values())
    num, den = node_route(a, "theta_J2", ns).tf["T"]
    assert sympy.simplify(_by_name(num / den) - (-N / z1)) == 0


def test_a_lever_reflects_by_the_square_of_its_arms():
    """x2 = -(l2/l1) x1: M2, k and b at the far end count (l2/l1)^2 times at M1."""
    M1, M2, k, b, l1, l2 = _sym("M1 M2 k b l1 l2")
    a, ns = _system(EX / "two-ports" / "lever_two_masses.toml")
    n = l2 / l1
    z = M1 * s**2 + n**2 * (M2 * s**2 + b * s + k)
    _matrix_is(ns, ["X_1"], [[z]])
    num, den = node_route(a, "x_M2", ns).tf["F"]
    assert sympy.simplify(_by_name(num / den) - (-n / z)) == 0
    num, den = node_route(a, "v_M1", ns).tf["F"]       # the velocity: s X1
    assert sympy.simplify(_by_name(num / den) - s / z) == 0


def test_rlc_node_equations_in_admittances():
    """Nodal analysis: node a has R1 to the source's node (Vs), C1 and L to b; node b
    has L, R2 and C2. V_C2 = V_b."""
    R1, R2, C1, C2, L, Vs = _sym("R1 R2 C1 C2 L Vs")
    a, ns = _system(EX / "routes" / "impedance_electrical.toml")
    Y = [[1 / R1 + C1 * s + 1 / (L * s), -1 / (L * s)],
         [-1 / (L * s), 1 / (L * s) + 1 / R2 + C2 * s]]
    _matrix_is(ns, ["V_a", "V_b"], Y)
    assert [sympy.simplify(e) for e in _rhs(ns, ["V_a", "V_b"])] == [Vs / R1, 0]
    Ym = sympy.Matrix(Y)
    want = (1 / R1) * (1 / (L * s)) / Ym.det()          # Cramer: the (b) column replaced
    num, den = node_route(a, "v_C2", ns).tf["Vs"]
    assert sympy.simplify(_by_name(num / den) - want) == 0


def test_a_transformer_reflects_the_secondary_by_the_turns_ratio_squared():
    """The load R2 + L s seen from the primary is (n1/n2)^2 (R2 + L s), so the primary
    current is Vs/(R1 + (n1/n2)^2 (R2 + L s)) and the secondary's (n1/n2) times it
    (in size; its sign is the dots')."""
    R1, R2, L, n1, n2 = _sym("R1 R2 L n1 n2")
    a, ns = _system(EX / "two-ports" / "electrical_transformer.toml")
    m = n2 / n1                                          # v_s = (n2/n1) v_p
    _matrix_is(ns, ["V_p", "V_q"], [[1 / R1 + m**2 / R2, -m / R2], [-m / R2, 1 / R2 + 1 / (L * s)]])
    num, den = node_route(a, "i_L", ns).tf["Vs"]
    r = n1 / n2
    want = r / (R1 + r**2 * (R2 + L * s))
    assert sympy.simplify(_by_name((num / den) ** 2) - want**2) == 0


def _el(kind, name, nodes, **kw):
    return {"kind": kind, "name": name, "nodes": nodes, **kw}


def _refused(elements, outputs, match):
    p = problem_from_dict({"title": "t", "element": elements, "solve": {"outputs": outputs}})
    with pytest.raises(RouteError, match=match):
        solve(p, method="impedance")


def test_an_across_source_between_two_free_nodes_is_refused():
    _refused([_el("velocity_source", "V", ["1", "2"]), _el("mass", "M1", ["1"]),
              _el("mass", "M2", ["2"]), _el("spring", "k", ["2", "g"])], ["v_M2"],
             "across source V is between two free nodes")


def test_a_gyrator_and_a_mixed_network_are_refused():
    p = load_problem(EX / "two-ports" / "dc_motor_gear.toml")
    with pytest.raises(RouteError, match="impedances by inspection do not apply"):
        solve(p, method="impedance")


def test_a_port_off_its_ground_is_refused():
    _refused([_el("force_source", "F", ["g", "1"]), _el("mass", "M1", ["1"]),
              _el("lever", "Lv", ["1", "3", "2", "g"], l1="1", l2="2"),
              _el("spring", "k3", ["3", "g"]), _el("mass", "M2", ["2"])], ["x_M2"],
             "port 1 of Lv is not between a node and its ground")


def test_the_command_line_refuses_in_one_line_and_writes_nothing(tmp_path, capsys):
    f = tmp_path / "p.toml"
    f.write_text('title = "t"\n'
                 '[[element]]\nkind = "velocity_source"\nname = "V"\nnodes = ["1", "2"]\n'
                 '[[element]]\nkind = "mass"\nname = "M1"\nnodes = ["1"]\n'
                 '[[element]]\nkind = "mass"\nname = "M2"\nnodes = ["2"]\n'
                 '[[element]]\nkind = "spring"\nname = "k"\nnodes = ["2", "g"]\n'
                 '[solve]\noutputs = ["v_M2"]\n')
    out = tmp_path / "p.md"
    assert main(["solve", str(f), "--method", "impedance", "-o", str(out)]) == 1
    err = capsys.readouterr().err.strip()
    assert not out.exists()
    assert "p.toml" in err and "between two free nodes" in err and len(err.splitlines()) == 1
    # the two routes at once are refused too
    g = EX / "routes" / "reduce_series_springs.toml"
    assert main(["solve", str(g), "--method", "impedance", "--reduce"]) == 1
    assert "ask for one" in capsys.readouterr().err


def test_a_nonlinear_problem_is_refused(capsys):
    assert main(["solve", str(EX / "nonlinear" / "pendulum.toml"), "--method", "impedance",
                 "--no-checks"]) == 1
    assert "nonlinear" in capsys.readouterr().err


def test_the_sheet_s_numerator_is_over_delta_itself():
    """On the gear's sheet N(s)/Delta(s), Delta = det Z = J_eq s^2 + B_eq s + K_eq with
    the reflected values (fractions in N1/N2): theta2 = -(N1/N2) Theta1 = -(N1/N2) T/Delta,
    so N(s) = -N1/N2 (not -N1 N2, the numerator over Delta cleared of fractions). The RLC
    network's transfer function is in lowest terms, over a D(s) of its own."""
    from symdyn.presentation.sheet.content import sheet_context
    N1, N2 = _sym("N1 N2")
    ctx = sheet_context(solve(load_problem(EX / "routes" / "impedance_gear.toml")))
    (tf,) = ctx["impedance"]["outputs"]["theta_J2"]["tf"]
    (n,) = tf["num_over_det"]
    assert sympy.simplify(_by_name(n) + N1 / N2) == 0
    ctx = sheet_context(solve(load_problem(EX / "routes" / "impedance_electrical.toml")))
    (tf,) = ctx["impedance"]["outputs"]["v_C2"]["tf"]
    assert tf["num_over_det"] is None and tf["den_name"] == "D(s)"
