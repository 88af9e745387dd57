"""Issue #28 §2: equivalent elements as a route. Every expected value here is
derived by hand from the modeling chapter's equivalence (Fig. 9: parallel
springs share one deflection, so their forces add; Fig. 10: springs in
series carry one force, so their deflections add), not read from the engine."""

import json
from pathlib import Path

import pytest
import sympy

from symdyn.cli import main
from symdyn.derivation.analysis import analyze
from symdyn.derivation.methods.reduce import reduce_problem
from symdyn.errors import RouteError
from symdyn.model.problem import load_problem, problem_from_dict
from symdyn.presentation.writers.json_result import to_json
from symdyn.presentation.writers.render import render_markdown
from symdyn.solution.solve import solve

EX = Path(__file__).resolve().parents[2] / "examples"


def _problem(elements, outputs, **extra):
    return problem_from_dict({"title": "t", "element": elements,
                              "solve": {"outputs": outputs, **extra}})


def _el(kind, name, nodes, **kw):
    return {"kind": kind, "name": name, "nodes": nodes, **kw}


def _mass_on(springs, outputs, kind="spring"):
    """A force F on a mass M at node 1, a damper b to ground, and ``springs``."""
    return _problem([_el("force_source", "F", ["g", "1"]), _el("mass", "M", ["1"]),
                     _el("damper", "b", ["1", "g"])] + springs, outputs)


def _reduced(p):
    return reduce_problem(p, analyze(p))


def _sym(p, *names):
    return [p.symbols[n] for n in names]


def test_series_springs_give_the_reciprocal_sum():
    """1/k_eq = 1/k1 + 1/k2, so k_eq = k1 k2 / (k1 + k2); the force in each
    spring is the equivalent's, the stretch of each its share k_eq / k_i."""
    p = _mass_on([_el("spring", "k1", ["1", "2"]), _el("spring", "k2", ["2", "g"])],
                 ["x_M", "F_k1", "x_k1", "v_k2"])
    r = _reduced(p)
    k1, k2 = _sym(p, "k1", "k2")
    (g,) = r.groups
    assert (g.how, g.elements, g.eliminated) == ("series", ("k1", "k2"), "2")
    assert sympy.simplify(g.value - k1 * k2 / (k1 + k2)) == 0
    rec = r.recoveries
    assert rec["x_M"].of == "x_M" and rec["x_M"].factor == 1
    assert rec["F_k1"].of == f"F_{g.name}" and rec["F_k1"].factor == 1
    # x_k1 = F / k1 and x_eq = F / k_eq: x_k1 = (k_eq / k1) x_eq = k2 / (k1 + k2) x_eq
    assert sympy.simplify(rec["x_k1"].factor - k2 / (k1 + k2)) == 0
    assert sympy.simplify(rec["v_k2"].factor - k1 / (k1 + k2)) == 0


def test_parallel_springs_add_and_share_the_force():
    """k_eq = k1 + k2; one deflection, so F_k1 = k1 x = k1/(k1 + k2) F_eq."""
    p = _mass_on([_el("spring", "k1", ["1", "g"]), _el("spring", "k2", ["g", "1"])],
                 ["F_k1", "F_k2", "v_k1"])
    r = _reduced(p)
    k1, k2 = _sym(p, "k1", "k2")
    (g,) = r.groups
    assert g.how == "parallel" and sympy.expand(g.value - (k1 + k2)) == 0
    assert sympy.simplify(r.recoveries["F_k1"].factor - k1 / (k1 + k2)) == 0
    # k2 is drawn the other way round: its force and velocity are the negatives
    assert sympy.simplify(r.recoveries["F_k2"].factor + k2 / (k1 + k2)) == 0
    assert r.recoveries["v_k1"].factor == 1


def test_the_reduced_equation_is_the_one_derived_by_hand():
    """M x'' + b x' + k_eq x = F with k_eq = k1 k2/(k1 + k2), for the mass on
    series springs (the reduced route runs the smaller system)."""
    p = _mass_on([_el("spring", "k1", ["1", "2"]), _el("spring", "k2", ["2", "g"])],
                 ["x_M"])
    r = _reduced(p)
    M, b, k1, k2 = _sym(p, "M", "b", "k1", "k2")
    ode = r.analysis.output("x_M").ode
    lhs, rhs = ode.lhs, ode.rhs["F"]
    keq = k1 * k2 / (k1 + k2)
    want = [keq, b, M]
    ratio = sympy.cancel(lhs[2] / M)
    assert all(sympy.simplify(c - ratio * w) == 0 for c, w in zip(lhs, want))
    assert sympy.simplify(rhs[0] - ratio) == 0


@pytest.mark.parametrize("kind, how, law", [
    ("damper", "parallel", "sum"), ("damper", "series", "reciprocal"),
    ("rotational_damper", "parallel", "sum"), ("torsional_spring", "series", "reciprocal")])
def test_mechanical_dampers_and_rotational_elements(kind, how, law):
    """b_eq = b1 + b2 in parallel, b1 b2/(b1 + b2) in series (the same rules
    rotating)."""
    rot = kind.startswith(("rotational", "torsional"))
    src, mass = ("torque_source", "inertia") if rot else ("force_source", "mass")
    second = ["1", "g"] if how == "parallel" else ["2", "g"]
    first = ["1", "g"] if how == "parallel" else ["1", "2"]
    p = _problem([_el(src, "F", ["g", "1"]), _el(mass, "M", ["1"]),
                  _el(kind, "p1", first), _el(kind, "p2", second)], ["F_p1" if not rot
                                                                       else "T_p1"])
    (g,) = _reduced(p).groups
    p1, p2 = _sym(p, "p1", "p2")
    want = p1 + p2 if law == "sum" else p1 * p2 / (p1 + p2)
    assert g.how == how and sympy.simplify(g.value - want) == 0


def test_electrical_resistors_and_inductors_the_other_way_round():
    """v = R i: resistors add in series and combine as reciprocals in
    parallel; inductors likewise; capacitors (i = C dv/dt) add in parallel."""
    p = _problem([_el("voltage_source", "V", ["g", "a"]), _el("resistor", "R1", ["a", "b"]),
                  _el("resistor", "R2", ["b", "c"]), _el("inductor", "L1", ["c", "g"]),
                  _el("inductor", "L2", ["c", "g"]), _el("capacitor", "C1", ["c"]),
                  _el("capacitor", "C2", ["c"])], ["i_R1", "i_L1", "v_C1"])
    r = _reduced(p)
    R1, R2, L1, L2, C1, C2 = _sym(p, "R1", "R2", "L1", "L2", "C1", "C2")
    got = {g.elements: g.value for g in r.groups}
    assert sympy.simplify(got[("L1", "L2")] - L1 * L2 / (L1 + L2)) == 0
    assert sympy.expand(got[("C1", "C2")] - (C1 + C2)) == 0
    assert sympy.expand(got[("R1", "R2")] - (R1 + R2)) == 0
    # in parallel, the current divides as the conductances: i_L1 = (1/L1)/(1/L1 + 1/L2) i_eq
    assert sympy.simplify(r.recoveries["i_L1"].factor - L2 / (L1 + L2)) == 0


def test_a_chain_reduces_in_turn():
    """Three springs in series: k_eq = 1/(1/k1 + 1/k2 + 1/k3), in two steps."""
    p = _mass_on([_el("spring", "k1", ["1", "2"]), _el("spring", "k2", ["2", "3"]),
                  _el("spring", "k3", ["3", "g"])], ["x_M", "F_k2"])
    r = _reduced(p)
    k1, k2, k3 = _sym(p, "k1", "k2", "k3")
    assert len(r.groups) == 2
    assert sympy.simplify(r.groups[-1].value - 1 / (1 / k1 + 1 / k2 + 1 / k3)) == 0
    assert r.recoveries["F_k2"].factor == 1


def test_nothing_to_reduce_and_initial_values_are_refused_cleanly(tmp_path):
    p = _problem([_el("force_source", "F", ["g", "1"]), _el("mass", "M", ["1"]),
                  _el("spring", "k", ["1", "g"])], ["x_M"])
    with pytest.raises(RouteError, match="no like elements"):
        _reduced(p)
    # a spring whose force at 0- is given is left whole (its share would not hold)
    q = problem_from_dict({"title": "t", "element": [
        _el("force_source", "F", ["g", "1"]), _el("mass", "M", ["1"]),
        _el("spring", "k1", ["1", "g"]), _el("spring", "k2", ["1", "g"])],
        "initial": {"F_k1": 1}, "solve": {"outputs": ["x_M"]}})
    with pytest.raises(RouteError):
        _reduced(q)
    f = tmp_path / "p.toml"
    f.write_text('title = "t"\n[[element]]\nkind = "force_source"\nname = "F"\nnodes = ["g", "1"]\n'
                 '[[element]]\nkind = "mass"\nname = "M"\nnodes = ["1"]\n'
                 '[[element]]\nkind = "damper"\nname = "b"\nnodes = ["1", "g"]\n'
                 '[solve]\noutputs = ["v_M"]\n')
    out = tmp_path / "p.md"
    assert main(["solve", str(f), "--reduce", "-o", str(out)]) == 1
    assert not out.exists()


def test_json_lists_the_groups_reduced():
    p = load_problem(EX / "routes" / "reduce_dampers.toml")
    eq = to_json(solve(p))["equivalents"]
    assert [(e["how"], e["elements"]) for e in eq] == [
        ("parallel", ["b1", "b2"]), ("series", ["b3", "b4"]),
        ("parallel", ["b_eq", "b_eq_2"])]
    # b1 + b2 = 5; b3 b4/(b3 + b4) = 18/9 = 2; together 7
    assert [e["number"] for e in eq] == ["5", "2", "7"]
    assert eq[1]["formula"] == "1/b_eq_2 = 1/b3 + 1/b4"
    assert {"how", "kind", "elements", "name", "formula", "value"} <= set(eq[0])
    assert "equivalents" not in to_json(solve(load_problem(EX / "ps3" / "problem1.toml")))


def test_the_dependent_storage_and_the_equivalent_state_one_another(tmp_path):
    """Series springs with nothing between: the full graph's sheet says the
    pair is the dependent storage just stated; the reduced sheet says the
    reduction states the same."""
    p = load_problem(EX / "mechanical" / "dependent_series_springs.toml")
    full = render_markdown(solve(p, reduce=False), str(tmp_path / "a.md"))[tmp_path / "a.md"]
    assert "Dependent energy storage" in full and "This is the dependent energy storage" in full
    red = render_markdown(solve(p, reduce=True), str(tmp_path / "b.md"))[tmp_path / "b.md"]
    assert "The reduction states the same" in red and "## 2. Equivalent elements" in red
    assert (tmp_path / "b-reduced-graph.svg") in render_markdown(
        solve(p, reduce=True), str(tmp_path / "b.md"))


def test_reduce_key_is_read_and_checked():
    p = load_problem(EX / "routes" / "reduce_series_springs.toml")
    assert p.reduce and p.method == "textbook"
    from symdyn.errors import ProblemError
    with pytest.raises(ProblemError, match="reduce must be true or false"):
        _problem([_el("force_source", "F", ["g", "1"]), _el("mass", "M", ["1"])], ["v_M"],
                 reduce="yes")


def test_json_cli_round_trip(tmp_path, capsys):
    assert main(["solve", str(EX / "routes" / "reduce_parallel_springs.toml"),
                 "--format", "json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["equivalents"][0]["value"] == "k1 + k2"
    assert [o["variable"] for o in d["outputs"]] == ["x_M", "F_k1", "F_k2"]


def test_fluid_and_thermal_resistances():
    """q = dT / R_t: thermal resistances in series add (one heat flow, the
    temperature drops add); fluid resistances in parallel combine as
    reciprocals (one pressure drop, the flows add)."""
    p = _problem([_el("temperature_source", "Ts", ["g", "a"]),
                  _el("thermal_resistor", "R1", ["a", "b"]),
                  _el("thermal_resistor", "R2", ["b", "c"]),
                  _el("thermal_capacitor", "C", ["c"])], ["T_C", "q_R1"])
    R1, R2 = _sym(p, "R1", "R2")
    (g,) = _reduced(p).groups
    assert g.how == "series" and sympy.expand(g.value - (R1 + R2)) == 0
    q = _problem([_el("pressure_source", "P", ["g", "a"]),
                  _el("fluid_resistor", "Rf1", ["a", "b"]),
                  _el("fluid_resistor", "Rf2", ["a", "b"]),
                  _el("fluid_capacitor", "Cf", ["b"])], ["P_Cf", "Q_Rf1"])
    r = _reduced(q)
    Rf1, Rf2 = _sym(q, "Rf1", "Rf2")
    (g,) = r.groups
    assert g.how == "parallel" and sympy.simplify(g.value - Rf1 * Rf2 / (Rf1 + Rf2)) == 0
    # the flow divides as the conductances: Q1 = (1/Rf1)/(1/Rf1 + 1/Rf2) Q = Rf2/(Rf1 + Rf2) Q
    assert sympy.simplify(r.recoveries["Q_Rf1"].factor - Rf2 / (Rf1 + Rf2)) == 0


def test_the_full_graph_and_the_reduced_route_give_one_ode_in_the_original_symbols():
    """The parallel-then-series dampers of examples/routes/reduce_dampers.toml: the
    reduced route's ODE is the full graph's (checked inside reduce_problem) and is
    written in b1..b4, not in the equivalents' names."""
    p = load_problem(EX / "routes" / "reduce_dampers.toml")
    r = _reduced(p)
    names = {str(x) for c in r.analysis.output(r.recoveries[p.outputs[0]].of).ode.lhs
             for x in c.free_symbols}
    assert not any("_eq" in n for n in names), names
