"""Issue #28 §1: the energy method's sheet and JSON. The sheet must state each
step (the energies, the coordinates and why, the Lagrangian, each Lagrange
equation, the equations of motion, the agreement); the JSON's ``energy`` object
holds them; solutions/routes is what a build with --method energy writes."""

import json
from pathlib import Path

from symdyn.model.problem import load_problem
from symdyn.presentation.problemset.build import build_answer_key
from symdyn.presentation.writers.render import render_solution
from symdyn.solution.solve import solve

ROOT = Path(__file__).resolve().parents[2]
EX = ROOT / "examples"


def _sheet(example, fmt="md"):
    sol = solve(load_problem(EX / example), method="energy")
    return render_solution(sol, fmt)[None]


def test_the_sheet_shows_every_step():
    md = _sheet("routes/energy_two_mass_chain.toml")
    for words in ("Generalized coordinates.", "Energies.", "Generalized forces.",
                  "Lagrange's equations.", "Equations of motion.", "L &= T - V",
                  "Input-output equations", "the two routes agree (checked symbolically)",
                  "LagrangesMethod"):
        assert words in md, words
    assert "## 3. System equations" not in md       # the energy route replaces the graph's
    # the hand-derived energies of the chain, as the printer writes them
    assert "\\frac{k_{2} \\left(x_{1} - x_{2}\\right)^{2}}{2}" in md
    assert "Q_{x_{1}} &= F" in md


def test_the_shortcut_for_the_conservative_oscillator():
    md = _sheet("routes/energy_torsional_oscillator.toml")
    assert "\\frac{d}{dt}(T + V) &=" in md and "the same equation of motion" in md


def test_a_circuit_says_which_coordinates_it_uses():
    md = _sheet("domains/rlc_series.toml")
    assert "flux linkages" in md and "loop-charge form" in md


def test_the_json_energy_object():
    sol = solve(load_problem(EX / "routes/energy_two_mass_chain.toml"), method="energy")
    data = json.loads(render_solution(sol, "json")[None])
    e = data["energy"]
    assert [c["name"] for c in e["coordinates"]] == ["x_1", "x_2"]
    assert {x["element"] for x in e["energies"]} == {"M1", "k1", "k2", "M2", "b"}
    assert e["agreement"]["x_M2"]["agrees"] is True
    assert len(e["equations_of_motion"]) == 2 and e["lagrangian"]
    assert "energy" not in json.loads(render_solution(solve(load_problem(
        EX / "routes/energy_two_mass_chain.toml")), "json")[None])


def test_the_nonlinear_sheet_has_the_energy_section():
    from symdyn.nonlinear.solve import solve_nonlinear
    from symdyn.presentation.writers.nonlinear import render_nonlinear
    sol = solve_nonlinear(load_problem(EX / "nonlinear/pendulum.toml"), method="energy")
    md = render_nonlinear(sol, "md")[None]
    assert "Energy method (Lagrange's equations)" in md
    assert "\\cos{\\left(\\theta_{1} \\right)}" in md and "state equations" in md


def test_committed_energy_sheets_are_fresh(tmp_path):
    """solutions/routes/energy_* is what `symdyn build examples/routes --method energy` writes."""
    build_answer_key(EX / "routes", tmp_path, formats=("md", "tex", "json"), method="energy")
    committed = sorted(p for p in (ROOT / "solutions/routes").glob("energy_*")
                       if p.suffix in (".md", ".tex", ".json", ".svg"))
    assert committed
    for p in committed:
        assert (tmp_path / p.name).read_bytes() == p.read_bytes(), p.name
