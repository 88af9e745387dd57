"""Two-ports and multi-domain systems, against ODEs derived by hand, and
power conservation on every example."""

from pathlib import Path

import pytest
import sympy

from symdyn.derivation.analysis import analyze
from symdyn.errors import ProblemError
from symdyn.model.problem import load_problem, problem_from_dict
from symdyn.solution.solve import solve
from conftest import EXAMPLE_FILES

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _by_name(expr):
    return {s.name: s for s in expr.free_symbols}


def _same_ode(ode, lhs, rhs):
    """The ODE equals (lhs, rhs) up to a nonzero factor; strings by name."""
    names = {}
    for c in ode.lhs + [x for cs in ode.rhs.values() for x in cs]:
        names.update(_by_name(c))
    loc = {n: s for n, s in names.items()}

    def parse(text):
        return sympy.sympify(text, locals=loc)   # test code, our own strings

    L = [parse(x) for x in lhs]
    R = {u: [parse(x) for x in cs] for u, cs in rhs.items()}
    got = list(ode.lhs) + [x for u in sorted(ode.rhs) for x in ode.rhs[u]]
    want = L + [x for u in sorted(R) for x in R[u]]
    assert len(ode.lhs) == len(L), (ode.lhs, L)
    k = next(i for i, w in enumerate(want) if w != 0)
    ratio = sympy.cancel(got[k] / want[k])
    for g, w in zip(got, want):
        assert sympy.expand(g - ratio * w) == 0, (got, want)


def test_dc_motor_through_gear_pair():
    # Armature: L i' + R i + Km Omega1 = Vs. Shaft: J1 Omega1' = Km i - T1, gear
    # Omega2 = -(n1/n2) Omega1, T2 = -(n2/n1) T1 ... the load sees
    # J2 Omega2' + B Omega2 = torque from the mesh. Reflected to the motor shaft:
    # (J1 + J2 (n1/n2)^2) Omega1' + B (n1/n2)^2 Omega1 = Km i. Eliminating i and
    # writing Omega2 = -(n1/n2) Omega1, times n2^2:
    # L Jm Omega2'' + (R Jm + L B n1^2) Omega2' + (R B n1^2 + Km^2 n2^2) Omega2 = -Km n1 n2 Vs
    # with Jm = J1 n2^2 + J2 n1^2.
    an = analyze(load_problem(EXAMPLES / "two-ports/dc_motor_gear.toml"))
    Jm = "(J1*n2**2 + J2*n1**2)"
    _same_ode(an.output("Omega_J2").ode,
              ["B*R*n1**2 + Km**2*n2**2", f"R*{Jm} + L*B*n1**2", f"L*{Jm}"],
              {"Vs": ["-Km*n1*n2"]})
    assert an.order == 2
    assert [d[0] for d in an.graph.dependent] == ["J1"]


def test_piston_pushing_mass_spring():
    # Fluid: Qs = C P' + A v. Mass: m v' = A P - b v - F_k, F_k' = k v.
    # v: C m v'' + C b v' + (A^2 + C k) v = A Qs.
    an = analyze(load_problem(EXAMPLES / "two-ports/piston_mass_spring.toml"))
    _same_ode(an.output("v_m").ode, ["A**2 + C*k", "C*b", "C*m"], {"Qs": ["A"]})
    assert an.order == 3


def test_lever_with_two_masses():
    # v2 = -(l2/l1) v1, F2 = -(l1/l2) F1 at the ends. With F on M1:
    # (M1 l1^2 + M2 l2^2) x2'' + b l2^2 x2' + k l2^2 x2 = -l1 l2 F.
    an = analyze(load_problem(EXAMPLES / "two-ports/lever_two_masses.toml"))
    _same_ode(an.output("x_M2").ode, ["k*l2**2", "b*l2**2", "M1*l1**2 + M2*l2**2"],
              {"F": ["-l1*l2"]})
    assert an.order == 2          # v_M2 and F_k; M1 is dependent


def test_electrical_transformer():
    # i1 = (n2/n1) i_L, v2 = (n2/n1) v1, Vs = R1 i1 + v1, v2 = R2 i_L + L i_L':
    # L n1^2 i_L' + (R1 n2^2 + R2 n1^2) i_L = n1 n2 Vs.
    sol = solve(load_problem(EXAMPLES / "two-ports/electrical_transformer.toml"))
    _same_ode(sol.output("i_L").analysis.ode, ["R1*n2**2 + R2*n1**2", "L*n1**2"],
              {"Vs": ["n1*n2"]})
    t = sympy.Symbol("t")
    # values: L = 2, n1 = 1, n2 = 2, R1 = 1, R2 = 8, Vs = 10: 2 i' + 12 i = 20
    assert sympy.simplify(sol.output("i_L").response - sympy.Rational(5, 3) *
                          (1 - sympy.exp(-6 * t))) == 0


def test_cantilever_equivalent_spring():
    # k_eq = 3 E I / L^3: m x'' + b x' + (3 E I/L^3) x = F, times L^3.
    an = analyze(load_problem(EXAMPLES / "mechanical/cantilever_beam.toml"))
    _same_ode(an.output("x_m").ode, ["3*E*I", "b*L**3", "m*L**3"], {"F": ["L**3"]})


def test_piston_is_a_gyrator():
    # A pressure source Ps drives a piston of area A (a gyrator, fluid to
    # translational: v = Q/A, F = -A P on its port), which pushes a mass M on
    # a damper b. Node x: M v' + b v = A Ps; the flow is Q = A v.
    p = problem_from_dict({"title": "piston", "parameters": {"A": "A"}, "element": [
        {"kind": "pressure_source", "name": "Ps", "nodes": ["g", "p"]},
        {"kind": "piston", "name": "pi", "nodes": ["p", "g", "x", "g"], "area": "A"},
        {"kind": "mass", "name": "M", "nodes": ["x"]},
        {"kind": "damper", "name": "b", "nodes": ["x", "g"]}],
        "solve": {"outputs": ["v_M", "Q_Ps"]}})
    an = analyze(p)
    _same_ode(an.output("v_M").ode, ["b", "M"], {"Ps": ["A"]})
    _same_ode(an.output("Q_Ps").ode, ["b", "M"], {"Ps": ["A**2"]})


def test_rack_and_pinion():
    # Torque source T on an inertia J, pinion of radius r driving a mass M on
    # a damper b: (J + M r^2) Omega' + b r^2 Omega = T.
    p = problem_from_dict({"title": "rack", "parameters": {"r": "r"}, "element": [
        {"kind": "torque_source", "name": "T", "nodes": ["g", "s"]},
        {"kind": "inertia", "name": "J", "nodes": ["s"]},
        {"kind": "rack_pinion", "name": "rp", "nodes": ["s", "g", "x", "g"],
         "radius": "r"},
        {"kind": "mass", "name": "M", "nodes": ["x"]},
        {"kind": "damper", "name": "b", "nodes": ["x", "g"]}],
        "solve": {"outputs": ["Omega_J", "v_M"]}})
    an = analyze(p)
    _same_ode(an.output("Omega_J").ode, ["b*r**2", "J + M*r**2"], {"T": ["1"]})
    _same_ode(an.output("v_M").ode, ["b*r**2", "J + M*r**2"], {"T": ["r"]})


def test_spring_on_an_electrical_node_is_an_error():
    with pytest.raises(ProblemError, match=r"node '1' is a translational node here but a "
                                           r"electrical node of element V"):
        problem_from_dict({"title": "x", "element": [
            {"kind": "voltage_source", "name": "V", "nodes": ["g", "1"]},
            {"kind": "spring", "name": "K", "nodes": ["1", "g"]}],
            "solve": {"outputs": ["F_K"]}})


@pytest.mark.parametrize("path", EXAMPLE_FILES, ids=lambda p: p.stem)
def test_power_is_conserved(path):
    """Sum of through x across over all branches vanishes (Tellegen), and each
    two-port passes on exactly the power it takes in."""
    an = analyze(load_problem(path), outputs=[])
    ss = an.state_space
    se = an.equations
    vals = {}
    rnd = [sympy.Rational(3, 7), sympy.Rational(-5, 11), sympy.Rational(2, 13),
           sympy.Rational(7, 5), sympy.Rational(-1, 3), sympy.Rational(4, 9)]
    for i, x in enumerate(ss.states):
        vals[("w", x)] = rnd[i % len(rnd)] + i
    u = {name: rnd[(j + 2) % len(rnd)] + j for j, name in enumerate(ss.inputs)}
    du = {name: rnd[(j + 4) % len(rnd)] for j, name in enumerate(ss.inputs)}
    xv = sympy.Matrix([vals[("w", x)] for x in ss.states])
    uv = sympy.Matrix([u[n] for n in ss.inputs])
    duv = sympy.Matrix([du[n] for n in ss.inputs])
    for z, (P, Q, R) in ss.algebraic.items():
        val = (P * xv)[0] if ss.states else 0
        if ss.inputs:
            val += (Q * uv)[0] + (R * duv)[0]
        vals[("w", z)] = val
    for name in ss.inputs:
        vals[("u", name)] = u[name]

    def ev(form):
        return sum((c * vals[k] for k, c in form.items()), sympy.Integer(0))

    total = sum((ev(se.through[b.name]) * ev(se.drop[b.name]) for b in an.graph.branches),
                sympy.Integer(0))
    assert sympy.simplify(total) == 0
    for el in an.problem.elements:
        if el.is_two_port:
            p1, p2 = [b for b in an.graph.branches if b.element is el]
            power = ev(se.through[p1.name]) * ev(se.drop[p1.name]) + \
                ev(se.through[p2.name]) * ev(se.drop[p2.name])
            assert sympy.simplify(power) == 0


def test_equivalent_springs_dampers_and_resistors():
    """Modeling chapter section B: parallel springs add, series springs combine
    as reciprocals; resistors the other way round."""
    from symdyn.derivation.equivalents import equivalent_elements
    p = problem_from_dict({"title": "eq", "element": [
        {"kind": "velocity_source", "name": "V", "nodes": ["g", "1"]},
        {"kind": "spring", "name": "K1", "nodes": ["1", "2"]},
        {"kind": "spring", "name": "K2", "nodes": ["2", "3"]},
        {"kind": "damper", "name": "b1", "nodes": ["3", "g"]},
        {"kind": "damper", "name": "b2", "nodes": ["3", "g"]}], "solve": {"outputs": []}})
    got = {(e.how, e.elements): e.value for e in equivalent_elements(p)}
    K1, K2, b1, b2 = (p.symbols[n] for n in ("K1", "K2", "b1", "b2"))
    assert sympy.simplify(got[("series", ("K1", "K2"))] - K1 * K2 / (K1 + K2)) == 0
    assert sympy.simplify(got[("parallel", ("b1", "b2"))] - (b1 + b2)) == 0
    q = problem_from_dict({"title": "eq", "element": [
        {"kind": "voltage_source", "name": "V", "nodes": ["g", "1"]},
        {"kind": "resistor", "name": "R1", "nodes": ["1", "2"]},
        {"kind": "resistor", "name": "R2", "nodes": ["2", "g"]},
        {"kind": "resistor", "name": "R3", "nodes": ["1", "g"]},
        {"kind": "resistor", "name": "R4", "nodes": ["1", "g"]}], "solve": {"outputs": []}})
    got = {(e.how, e.elements): e.value for e in equivalent_elements(q)}
    R1, R2, R3, R4 = (q.symbols[n] for n in ("R1", "R2", "R3", "R4"))
    assert sympy.simplify(got[("series", ("R1", "R2"))] - (R1 + R2)) == 0
    assert sympy.simplify(got[("parallel", ("R3", "R4"))] - R3 * R4 / (R3 + R4)) == 0


@pytest.mark.parametrize("crossed", [False, True])
def test_belt_drive_with_a_torsional_spring(crossed):
    # A torque T on an inertia J1 drives, by a belt of pulley radii r1 -> r2, an
    # inertia J2 held by a torsional spring K to ground. The belt is a
    # transformer with n = r1/r2 (crossed: -r1/r2): Omega2 = n Omega1, and J2,
    # K reflected to shaft 1 are n^2 J2 and n^2 K. Shaft 1:
    # (J1 + n^2 J2) Omega1' + n^2 K theta1 = T, so, times r2^2 and once more
    # differentiated: (J1 r2^2 + J2 r1^2) Omega1'' + K r1^2 Omega1 = r2^2 T'.
    # Omega2 = n Omega1 obeys the same left side with r2^2 n T' on the right;
    # the spring torque T_K = K theta2 = K n theta1: (..) T_K'' + .. = K r1 r2 n/|n| T.
    s = -1 if crossed else 1
    p = problem_from_dict({"title": "belt", "parameters": {"r1": "r1", "r2": "r2"}, "element": [
        {"kind": "torque_source", "name": "T", "nodes": ["g", "a"]},
        {"kind": "inertia", "name": "J1", "nodes": ["a"]},
        {"kind": "belt", "name": "bt", "nodes": ["a", "g", "c", "g"], "r1": "r1", "r2": "r2",
         "crossed": crossed},
        {"kind": "inertia", "name": "J2", "nodes": ["c"]},
        {"kind": "torsional_spring", "name": "K", "nodes": ["c", "g"]}],
        "solve": {"outputs": ["Omega_J1", "Omega_J2", "T_K"]}})
    an = analyze(p)
    lhs = ["K*r1**2", "0", "J1*r2**2 + J2*r1**2"]
    _same_ode(an.output("Omega_J1").ode, lhs, {"T": ["0", "r2**2"]})
    _same_ode(an.output("Omega_J2").ode, lhs, {"T": ["0", f"{s}*r1*r2"]})
    _same_ode(an.output("T_K").ode, lhs, {"T": [f"{s}*K*r1*r2"]})


def test_a_slow_response_in_the_symbols_is_bounded(monkeypatch):
    """Simplifying this lever's constants in the symbols took sympy 460 s
    (found by the domains cross-check); past the bound the response is given
    in numbers only, with a note, and the run ends."""
    import symdyn.solution.solve as solve_module
    monkeypatch.setattr(solve_module, "SYMBOLIC_SECONDS", 1.0)
    path = Path(__file__).resolve().parents[2] / "tests" / "data" / "lever_symbolic_slow.toml"
    res = solve(load_problem(path)).output("F_k1")
    assert res.response is not None and res.response_symbolic is None
    assert "took longer than 1 s" in res.note
    assert all(c.passed for c in res.checks)
