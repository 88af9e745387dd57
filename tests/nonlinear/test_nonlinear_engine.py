"""The nonlinear stage against answers derived without the engine (tests/nonlinear/reference.py:
closed forms, elliptic integrals, hand Jacobians and an integrator written for the test)."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))

from reference import (coulomb_free_vibration, duffing_period, hardening_damper_jacobian,  # noqa: E402
                       hardening_equilibrium, kinetic_friction_step, pendulum_jacobian,
                       pendulum_period, stick_slip_reference, tank_empty_time_pressure,
                       tank_pressure)

from symdyn.errors import ProblemError  # noqa: E402
from symdyn.model.problem import problem_from_dict  # noqa: E402
from symdyn.nonlinear.equations import nonlinear_model  # noqa: E402
from symdyn.nonlinear.linearize import linearize  # noqa: E402
from symdyn.nonlinear.operating import equilibria  # noqa: E402
from symdyn.nonlinear.simulate import simulate  # noqa: E402
from symdyn.nonlinear.solve import solve_nonlinear  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


def _problem(params, elements, initial=None, outputs=(), **more):
    return problem_from_dict({"title": "t", "parameters": params, "element": elements,
                              "initial": initial or {}, "solve": {"outputs": list(outputs)},
                              **more})


def _friction_spring(m, k, Fk, Fs, x0):
    return _problem({"M": m, "K": k},
                    [{"kind": "mass", "name": "M", "nodes": ["1"]},
                     {"kind": "spring", "name": "K", "nodes": ["1", "g"]},
                     {"kind": "dry_friction", "name": "f", "nodes": ["1", "g"],
                      "kinetic": Fk, "static": Fs}],
                    {"F_K": k * x0, "x_M": x0}, ["x_M", "v_M"])


@pytest.mark.parametrize("m, k, Fk, Fs, x0", [(1, 4, 0.5, 0.6, 1.0), (2, 3, 0.25, 0.4, 1.7),
                                                (1, 1, 0.1, 0.1, -0.93)])
def test_coulomb_free_vibration_turns_and_stops_where_the_half_cycles_say(m, k, Fk, Fs, x0):
    ref = coulomb_free_vibration(m, k, Fk, Fs, x0)
    model = nonlinear_model(_friction_spring(m, k, Fk, Fs, x0))
    sim = simulate(model, ref["stop_time"] + 2.0, samples=801)
    turns = [t for t, what in sim.events if "reverses" in what or "sticks" in what]
    want = [t for t, _ in ref["turning_points"][1:]]
    assert turns == pytest.approx(want, abs=1e-6)
    assert sim.events[-1][1] == "f sticks"
    assert sim.events[-1][0] == pytest.approx(ref["stop_time"], abs=1e-6)
    assert sim.y["x_M"][-1] == pytest.approx(ref["rest_position"], abs=1e-7)
    t = np.array(sim.t)
    assert np.max(np.abs(np.array(sim.y["x_M"]) - ref["x"](t))) < 1e-6
    # the amplitude falls by 4 F_k / k a cycle
    amps = [abs(x) for _, x in ref["turning_points"]]
    assert amps[0] - amps[2] == pytest.approx(4 * Fk / k)


def test_stick_slip_under_a_ramp_force_breaks_free_and_sticks_like_the_reference():
    """A ramp force on a mass held by a spring and dry friction: it sticks until
    |F(t) - k x| passes F_s, slips, sticks again (an integrator written for the test)."""
    m, k, Fk, Fs, rate = 1.0, 4.0, 0.5, 0.8, 0.3
    p = _problem({"M": m, "K": k, "F": rate},
                 [{"kind": "force_source", "name": "F", "nodes": ["g", "1"], "input": "ramp"},
                  {"kind": "mass", "name": "M", "nodes": ["1"]},
                  {"kind": "spring", "name": "K", "nodes": ["1", "g"]},
                  {"kind": "dry_friction", "name": "f", "nodes": ["1", "g"], "kinetic": Fk,
                   "static": Fs}], {}, ["x_M"])
    sim = simulate(nonlinear_model(p), 8.0, samples=801)
    ref = stick_slip_reference(m, k, Fk, Fs, lambda t: rate * t, t_end=8.0, dt=1e-4)
    assert sim.events[0][1] == "f sticks"
    breaks = [t for t, w in sim.events if "breaks free" in w]
    ref_breaks = [t for t, w in ref.events if w == "slip"]
    assert breaks[0] == pytest.approx(Fs / rate, abs=1e-6)
    assert breaks == pytest.approx(ref_breaks[:len(breaks)], abs=1e-3)
    x_ref = np.interp(sim.t, ref.t, ref.x)
    assert np.max(np.abs(np.array(sim.y["x_M"]) - x_ref)) < 1e-4


def _pendulum(theta0, B=None):
    elements = [{"kind": "inertia", "name": "J", "nodes": ["1"]},
                {"kind": "torsional_spring", "name": "K", "nodes": ["1", "g"],
                 "law": "m*g*l*sin(theta)"}]
    params = {"J": "m*l**2", "m": 1, "l": 1, "g": "981/100"}
    if B is not None:
        elements.append({"kind": "rotational_damper", "name": "B", "nodes": ["1", "g"]})
        params["B"] = B
    return _problem(params, elements, {"theta_K": theta0}, ["theta_K", "Omega_J"])


@pytest.mark.parametrize("degrees", [10, 90, 170])
def test_pendulum_period_is_the_elliptic_integral(degrees):
    theta0 = math.radians(degrees)
    T = pendulum_period(1.0, 9.81, theta0)
    model = nonlinear_model(_pendulum(f"{degrees}*pi/180"))
    sim = simulate(model, 1.1 * T, samples=40001)
    t, th = np.array(sim.t), np.array(sim.y["theta_K"])
    down = [i for i in range(1, len(t)) if th[i - 1] > 0 >= th[i]]
    up = [i for i in range(1, len(t)) if th[i - 1] < 0 <= th[i]]

    def cross(i):          # theta'' = 0 at theta = 0: the chord is exact to O(dt^3)
        return t[i - 1] + (t[i] - t[i - 1]) * th[i - 1] / (th[i - 1] - th[i])
    period = 2 * (cross(up[0]) - cross(down[0]))
    assert period == pytest.approx(T, rel=1e-6)


def test_pendulum_equilibria_and_their_stability_from_the_hand_jacobians():
    model = nonlinear_model(_pendulum("pi/3", B="1/2"))
    points = equilibria(model)
    thetas = sorted(float(p.values[next(x for x in p.values if x.name == "theta_K")])
                    for p in points)
    assert thetas == pytest.approx([0.0, math.pi])
    for p in points:
        th = float(p.values[next(x for x in p.values if x.name == "theta_K")])
        ref = pendulum_jacobian(1.0, 1.0, 9.81, 0.5, th)
        assert sorted(np.round(p.eigenvalues, 9), key=lambda z: (z.real, z.imag)) == \
            pytest.approx(sorted(np.round(ref["eigenvalues"], 9),
                                 key=lambda z: (z.real, z.imag)), abs=1e-7)
        assert p.stable is (th == 0.0)
        lin = linearize(model, p)
        A = np.array(lin.A.evalf(), dtype=float)           # states (Omega_J, theta_K)
        assert A == pytest.approx(np.array([[-0.5, -9.81 * math.cos(th)], [1.0, 0.0]]))


def test_duffing_period_against_the_energy_quadrature():
    m, k, k3, x0 = 1, 1, 0.5, 1.2
    T = duffing_period(m, k, k3, x0)
    p = _problem({"M": m, "k": k, "k3": k3},
                 [{"kind": "mass", "name": "M", "nodes": ["1"]},
                  {"kind": "spring", "name": "K", "nodes": ["1", "g"], "law": "k*x + k3*x**3"}],
                 {"x_K": x0}, ["x_K"])
    sim = simulate(nonlinear_model(p), 1.2 * T, samples=40001)
    t, x = np.array(sim.t), np.array(sim.y["x_K"])
    down = [i for i in range(1, len(t)) if x[i - 1] > 0 >= x[i]]
    up = [i for i in range(1, len(t)) if x[i - 1] < 0 <= x[i]]

    def cross(i):
        return t[i - 1] + (t[i] - t[i - 1]) * x[i - 1] / (x[i - 1] - x[i])
    assert 2 * (cross(up[0]) - cross(down[0])) == pytest.approx(T, rel=1e-6)


def test_hardening_spring_and_quadratic_damper_linearized_about_a_constant_force():
    k, k3, c2, F0, m = 4.0, 1.0, 0.3, 2.0, 1.0
    p = _problem({"M": m, "k": k, "k3": k3, "c2": c2, "F": F0},
                 [{"kind": "force_source", "name": "F", "nodes": ["g", "1"], "input": "step"},
                  {"kind": "mass", "name": "M", "nodes": ["1"]},
                  {"kind": "spring", "name": "K", "nodes": ["1", "g"], "law": "k*x + k3*x**3"},
                  {"kind": "damper", "name": "b", "nodes": ["1", "g"], "law": "c2*v*abs(v)"}],
                 {}, ["x_K"], operating_point={"F": F0})
    model = nonlinear_model(p)
    point = equilibria(model)[0]
    x_star = float(next(v for x, v in point.values.items() if x.name == "x_K"))
    assert x_star == pytest.approx(hardening_equilibrium(k, k3, F0), rel=1e-10)
    lin = linearize(model, point)
    ref = hardening_damper_jacobian(m, k, k3, c2, F0)
    # states (v_M, x_K): A = [[-2 c2 |v|/m, -(k + 3 k3 x*^2)/m], [1, 0]]
    A = np.array(lin.A.evalf(), dtype=float)
    assert A == pytest.approx(np.array([[ref["A"][1][1], ref["A"][1][0]], [1.0, 0.0]]))
    assert point.stable is None                   # no damping at v = 0: marginal


def test_tank_draining_through_an_orifice_follows_torricelli_and_stops_when_empty():
    C, Cd, a, rho, P0 = 1e-4, 0.6, 0.01, 1000.0, 9810.0
    p = _problem({"C": C, "Cd": Cd, "a": a, "rho": rho},
                 [{"kind": "fluid_capacitor", "name": "C", "nodes": ["1"]},
                  {"kind": "fluid_resistor", "name": "R", "nodes": ["1", "g"],
                   "law": "Cd*a*sqrt(2*P/rho)"}],
                 {"P_C": P0}, ["P_C"])
    model = nonlinear_model(p)
    t_empty = tank_empty_time_pressure(P0, C, Cd, a, rho)
    sim = simulate(model, 2 * t_empty, samples=801)
    assert sim.stopped and "reaches 0" in sim.stopped
    assert sim.events[-1][0] == pytest.approx(t_empty, rel=1e-5)
    t = np.array(sim.t)
    assert np.max(np.abs(np.array(sim.y["P_C"]) - tank_pressure(t, P0, C, Cd, a, rho))) < 1e-3 * P0


def test_the_seeds_kinetic_friction_model_against_the_true_friction():
    """Seed problem 1 with kinetic friction: a step force F = 10 on M = 5 and b = 2,
    F_k = 2: v(t) = (F - F_k)/b (1 - e^{-bt/M}) while it slides (F > F_s)."""
    ref = kinetic_friction_step(5, 2, 10, 2, 3)
    sol = solve_nonlinear(problem_from_dict(json.loads(json.dumps({
        "title": "t", "parameters": {"M": 5, "b": 2, "F": 10},
        "element": [{"kind": "force_source", "name": "F", "nodes": ["g", "1"]},
                    {"kind": "mass", "name": "M", "nodes": ["1"]},
                    {"kind": "damper", "name": "b", "nodes": ["1", "g"]},
                    {"kind": "dry_friction", "name": "f", "nodes": ["1", "g"], "kinetic": 2,
                     "static": 3}],
        "solve": {"outputs": ["v_M"]}}))))
    assert sol.linearization.why and "not differentiable" in sol.linearization.why
    t = np.array(sol.simulation.t)
    assert np.max(np.abs(np.array(sol.simulation.y["v_M"]) - ref["v"](t))) < 1e-6


def test_a_linear_law_is_the_linear_element():
    p = _problem({"M": 5, "k": 3}, [{"kind": "mass", "name": "M", "nodes": ["1"]},
                                    {"kind": "spring", "name": "K", "nodes": ["1", "g"],
                                     "law": "k*x"}], {}, ["v_M"])
    assert not p.nonlinear and p.element("K").value.xreplace(p.substitutions) == 3


@pytest.mark.parametrize("law, words", [
    ("k*x + v_M", "unknown name 'v_M'"),
    ("k*x + t", "unknown name 't'"),
    ("k*x + q", "unknown name 'q'"),
    ("k", "does not depend on its variable 'x'"),
    ("k*x + M*x**3", "names the element 'M'"),
])
def test_a_bad_law_names_the_element_and_the_symbol(law, words):
    with pytest.raises(ProblemError) as e:
        _problem({"k": 3}, [{"kind": "mass", "name": "M", "nodes": ["1"], "value": 2},
                            {"kind": "spring", "name": "K", "nodes": ["1", "g"], "law": law}])
    assert words in str(e.value) and "K" in str(e.value)


def test_static_below_kinetic_is_refused():
    with pytest.raises(ProblemError, match="less than the kinetic"):
        _problem({"M": 1}, [{"kind": "mass", "name": "M", "nodes": ["1"]},
                            {"kind": "dry_friction", "name": "f", "nodes": ["1", "g"],
                             "kinetic": 2, "static": 1}])


def test_finite_escape_time_stops_and_says_so():
    """x' = x^2 (a softening law on a capacitor-like store) escapes at t = 1/x0."""
    p = _problem({"C": 1}, [{"kind": "capacitor", "name": "C", "nodes": ["1"]},
                            {"kind": "resistor", "name": "R", "nodes": ["1", "g"],
                             "law": "-v**2"}], {"v_C": 1}, ["v_C"])
    sim = simulate(nonlinear_model(p), 3.0)
    assert sim.stopped and "escapes in finite time" in sim.stopped
    assert sim.events[-1][0] == pytest.approx(1.0, abs=1e-3)


def test_the_seed_friction_example_solves_from_the_command_line(tmp_path):
    from symdyn.cli import main
    out = tmp_path / "friction.json"
    assert main(["solve", str(ROOT / "examples" / "nonlinear" / "seed_kinetic_friction.toml"),
                 "--format", "json", "-o", str(out), "-q"]) == 0
    data = json.loads(out.read_text())
    assert data["nonlinear"] is True and data["linearization"]["differentiable"] is False
    assert data["simulation"]["method"] == "LSODA" and data["simulation"]["events"]


def test_a_body_at_rest_breaks_free_when_the_input_alone_says_so():
    """At rest and stuck, x' = 0 exactly: the break-free time asin(F_s/F)/w of a force
    F sin(wt) must not be stepped over (found by the benchmark: 9.69 s instead of 0.262 s)."""
    F, w, Fk, Fs = 2.0, 2.0, 0.6, 1.0
    p = _problem({"M": 1, "K": 4, "F": F, "w": w},
                 [{"kind": "force_source", "name": "F", "nodes": ["g", "1"], "input": "sin",
                   "frequency": "w"},
                  {"kind": "mass", "name": "M", "nodes": ["1"]},
                  {"kind": "spring", "name": "K", "nodes": ["1", "g"]},
                  {"kind": "dry_friction", "name": "f", "nodes": ["1", "g"], "kinetic": Fk,
                   "static": Fs}], {}, ["x_M"])
    sim = simulate(nonlinear_model(p), 10.0)
    first = next(t for t, what in sim.events if "breaks free" in what)
    assert first == pytest.approx(math.asin(Fs / F) / w, abs=1e-6)


EX_NL = ROOT / "examples" / "nonlinear"


def test_closed_forms_are_the_textbooks():
    from reference import kinetic_friction_coast
    from symdyn.model.problem import load_problem

    sol = solve_nonlinear(load_problem(EX_NL / "coulomb_oscillator.toml"))
    ref = coulomb_free_vibration(1, 4, 0.5, 0.6, 1.0)
    v = sol.closed.values
    assert sol.closed.kind == "coulomb"
    assert v["decrement_per_cycle"] == pytest.approx(ref["decrement_per_cycle"])
    assert v["stop_time"] == pytest.approx(ref["stop_time"])
    assert v["rest_position"] == pytest.approx(ref["rest_position"], abs=1e-12)
    assert [row[5] for row in v["half_cycles"]] == pytest.approx(
        [x for _, x in ref["turning_points"][1:]])
    sol = solve_nonlinear(load_problem(EX_NL / "seed_kinetic_friction.toml"))
    ref = kinetic_friction_coast(5, 2, 3, 2, 3)
    assert sol.closed.kind == "kinetic" and sol.closed.values["stuck"]
    assert sol.closed.stop == pytest.approx(ref["t_star"])
    sol = solve_nonlinear(load_problem(EX_NL / "draining_tank.toml"))
    assert sol.closed.kind == "separable"
    assert sol.closed.stop == pytest.approx(tank_empty_time_pressure(9810, 1e-4, 0.6, 1e-4, 1000))
    t = np.array(sol.simulation.t)
    closed = np.array(sol.closed.at("P_C", t), dtype=float)
    assert np.max(np.abs(closed - tank_pressure(t, 9810, 1e-4, 0.6, 1e-4, 1000))) < 1e-6 * 9810


def test_the_simulation_figure_draws_the_simulation_and_the_linearized_response():
    from symdyn.model.problem import load_problem
    from symdyn.presentation.sheet.nonlinear import simulation_sketch

    sol = solve_nonlinear(load_problem(EX_NL / "pendulum.toml"))
    panel = simulation_sketch(sol, "theta_K")["panels"][0]
    drawn, dashed = panel["lines"]
    assert drawn["style"] == "curve" and dashed["style"] == "final"
    assert [p[1] for p in drawn["pts"]] == sol.simulation.y["theta_K"]
    lin = sol.linearized("theta_K", [p[0] for p in dashed["pts"]])
    assert [p[1] for p in dashed["pts"]] == pytest.approx(lin)
    # the linearized pendulum from pi/2: (pi/2) e^{-t/20} (cos wd t + sin(wd t)/(20 wd))
    wd = math.sqrt(9.81 - 0.0025)
    for t, y in dashed["pts"][::40]:
        want = math.pi / 2 * math.exp(-t / 20) * (math.cos(wd * t) + math.sin(wd * t) / (20 * wd))
        assert y == pytest.approx(want, abs=1e-9)
    assert panel["y0"] <= min(p[1] for p in drawn["pts"]) and panel["y1"] >= max(
        p[1] for p in drawn["pts"])


def test_build_takes_a_folder_of_nonlinear_problems(tmp_path):
    from symdyn.presentation.problemset.build import build_answer_key

    src = tmp_path / "src"
    src.mkdir()
    for name in ("coulomb_oscillator", "draining_tank"):
        (src / f"{name}.toml").write_text((EX_NL / f"{name}.toml").read_text())
    build_answer_key(src, tmp_path / "key", formats=("md", "json"))
    key = (tmp_path / "key" / "answer-key.md").read_text()
    assert "Closed form" in key and "half cycle" in key
    data = json.loads((tmp_path / "key" / "draining_tank.json").read_text())
    assert data["outputs"][0]["closed_form"][0]["to"] == pytest.approx(
        tank_empty_time_pressure(9810, 1e-4, 0.6, 1e-4, 1000))


def test_variants_of_a_nonlinear_problem(tmp_path):
    """Per-student pendulums: each variant's sheet, student sheet, and the summary's
    linearized ODE J theta'' + B theta' + m g l theta = 0 at its own values (by hand)."""
    from symdyn.course.variants import make_variants

    src = tmp_path / "pv.toml"
    src.write_text((EX_NL / "pendulum.toml").read_text()
                   + "\n[variants]\nl = [0.5, 2]\nB = [0.05, 0.2]\n")
    make_variants(src, tmp_path / "out", count=2, seed=3)
    data = json.loads((tmp_path / "out" / "variants.json").read_text())
    rows = (tmp_path / "out" / "variants.csv").read_text().splitlines()
    for v in data["variants"]:
        l, B = (float(v["values"][k]) for k in ("l", "B"))
        assert (tmp_path / "out" / f"pv-{v['id']}.md").is_file()
        assert (tmp_path / "out" / f"pv-{v['id']}-student.md").is_file()
        row = next(r for r in rows if r.startswith(v["id"]) and "theta_K" in r)
        ode = row.split("linearized: ")[1].split(" = 0")[0]
        coeffs = [float(c.split("*")[0]) for c in ode.replace(" + ", "|").split("|")]
        J, K = l * l, 9.81 * l
        assert coeffs[1] / coeffs[0] == pytest.approx(B / J)
        assert coeffs[2] / coeffs[0] == pytest.approx(K / J)


def test_a_simulation_past_its_time_limit_stops_and_says_so(monkeypatch):
    import symdyn.nonlinear.simulate as simulation

    monkeypatch.setattr(simulation, "SECONDS", 0.0)
    sim = simulate(nonlinear_model(_pendulum("pi/3")), 5.0)
    assert sim.stopped and "took longer than" in sim.stopped
    assert sim.events[-1][1] == "stop: time limit"


def test_the_coulomb_closed_form_with_the_spring_written_the_other_way_round():
    """Spring on ["g", "1"]: its force is -K x, so F_K(0-) = -K x0 (DESIGN's sign convention)."""
    p = _problem({"M": 1, "K": 4},
                 [{"kind": "mass", "name": "M", "nodes": ["1"]},
                  {"kind": "spring", "name": "K", "nodes": ["g", "1"]},
                  {"kind": "dry_friction", "name": "f", "nodes": ["1", "g"], "kinetic": 0.5,
                   "static": 0.6}], {"F_K": -4}, ["x_M"])
    sol = solve_nonlinear(p)
    ref = coulomb_free_vibration(1, 4, 0.5, 0.6, 1.0)
    assert sol.closed.values["stop_time"] == pytest.approx(ref["stop_time"])
    assert sol.simulation.y["x_M"][0] == pytest.approx(0.0)    # x_M starts at 0 (not given)


def test_no_equilibrium_names_the_equation_without_one():
    p = _problem({"M": 1}, [{"kind": "mass", "name": "M", "nodes": ["1"]},
                            {"kind": "spring", "name": "K", "nodes": ["1", "g"],
                             "law": "exp(x)"}], {"x_K": 0.5}, ["x_K"])
    with pytest.raises(ProblemError, match=r"no equilibrium.*-exp\(x_K\) = 0, has no solution"):
        solve_nonlinear(p)


def test_the_student_sheet_of_a_nonlinear_problem_gives_nothing_away(tmp_path):
    from symdyn.cli import main

    for fmt in ("md", "json"):
        out = tmp_path / f"s.{fmt}"
        assert main(["solve", str(EX_NL / "pendulum.toml"), "--audience", "student", "-o",
                     str(out), "-q"]) == 0
    md = (tmp_path / "s.md").read_text()
    assert "nonlinear state equations" in md and "Jacobian" not in md and "Simulation" not in md
    data = json.loads((tmp_path / "s.json").read_text())
    assert data["audience"] == "student" and "simulation" not in data
    assert [o["variable"] for o in data["outputs"]] == ["theta_K", "Omega_J"]


def test_a_class_graded_on_a_nonlinear_problem(tmp_path):
    """The ODE M x'' + c2 x'|x'| + k x + k3 x^3 = F (by hand, from the forces on the mass),
    the equilibrium x* of k x + k3 x^3 = 2 and the Jacobian in (v_M, x_K)."""
    import csv

    from symdyn.cli import main

    probs = tmp_path / "probs"
    probs.mkdir()
    (probs / "hs.toml").write_text((EX_NL / "hardening_spring.toml").read_text())
    x_star = hardening_equilibrium(4, 1, 2)
    rows = [("a", "hs", "x_K", "ode", "M*x_K'' + c2*x_K'*abs(x_K') + k*x_K + k3*x_K^3 = F", "right"),
            ("b", "hs", "x_K", "ode", "M*x_K'' - c2*x_K'*abs(x_K') + k*x_K + k3*x_K^3 = F", "wrong"),
            ("a", "hs", "", "operating_point", f"x_K = {x_star:.6f}, v_M = 0", "right"),
            ("b", "hs", "", "operating_point", "x_K = 0.5, v_M = 0", "wrong"),
            ("a", "hs", "", "linearization", f"A = [[0, {-(4 + 3 * x_star ** 2):.5f}], [1, 0]]",
             "right"),
            ("a", "hs", "x_K", "response", "0.1*t", "not_checked")]
    with open(tmp_path / "answers.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["student", "problem", "output", "kind", "answer"])
        w.writerows(r[:5] for r in rows)
    assert main(["grade", str(tmp_path / "answers.csv"), "--problems", str(probs), "-o",
                 str(tmp_path / "out"), "-q"]) == 0
    with open(tmp_path / "out" / "grades.csv", newline="") as f:
        got = [r["verdict"] for r in csv.DictReader(f)]
    assert got == [r[5] for r in rows]


def test_the_seeds_model_is_drawn_beside_the_true_response():
    """Seed friction example: M = 5, b = 2, F_k = 2, v0 = 3: the constant-force model
    v = -1 + 4 e^{-t/2.5} (by hand) dotted over the whole span, the simulation at rest after t*."""
    from symdyn.model.problem import load_problem
    from symdyn.presentation.sheet.nonlinear import simulation_sketch

    sol = solve_nonlinear(load_problem(EX_NL / "seed_kinetic_friction.toml"))
    lines = simulation_sketch(sol, "v_M")["panels"][0]["lines"]
    model = next(line for line in lines if line["style"] == "mark")
    for t, y in model["pts"]:
        assert y == pytest.approx(-1 + 4 * math.exp(-t / 2.5), abs=1e-12)
    t_star = 2.5 * math.log(4)
    true = next(line for line in lines if line["style"] == "curve")
    assert all(abs(y) < 1e-9 for t, y in true["pts"] if t > t_star + 1e-6)
