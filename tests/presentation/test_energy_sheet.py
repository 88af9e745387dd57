"""Issue #28 §1: the energy method's sheet and JSON. The sheet must state each
step (the energies, the coordinates and why, the Lagrangian, each Lagrange
equation, the equations of motion, the agreement); the JSON's ``energy`` object
holds them; solutions/routes is what a build with --method energy writes."""

import json

import sympy
from pathlib import Path

from symdyn.model.problem import load_problem
from symdyn.presentation.writers.render import render_solution
from symdyn.solution.solve import solve
from symdyn.model.elements import t

ROOT = Path(__file__).resolve().parents[2]
EX = ROOT / "examples"


def _sheet(example, fmt="md"):
    sol = solve(load_problem(EX / example), method="energy")
    return render_solution(sol, fmt)[None]


def test_the_sheet_shows_every_step():
    md = _sheet("routes/energy_two_mass_chain.toml")
    for words in ("Generalized coordinates.", "Energies.", "Generalized forces.",
                  "Lagrange's equations.", "Equations of motion.", "\\mathcal{L} &= T - V",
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
    assert "energy" not in json.loads(render_solution(solve(load_problem(   # another route's
        EX / "routes/energy_two_mass_chain.toml"), method="textbook"), "json")[None])


def test_the_nonlinear_sheet_has_the_energy_section():
    from symdyn.nonlinear.solve import solve_nonlinear
    from symdyn.presentation.writers.nonlinear import render_nonlinear
    sol = solve_nonlinear(load_problem(EX / "nonlinear/pendulum.toml"), method="energy")
    md = render_nonlinear(sol, "md")[None]
    assert "Energy method (Lagrange's equations)" in md
    assert "\\cos{\\left(\\theta_{1} \\right)}" in md and "state equations" in md


def test_committed_energy_sheets_are_the_energy_method_s():
    """solutions/routes/energy_* (fresh: tests/presentation/writers/test_render.py) are
    built by the energy method, which their problems' [solve] method asks for, and each
    has its PDF."""
    examples = sorted(p.stem for p in (EX / "routes").glob("energy_*.toml"))
    assert examples
    for stem in examples:
        assert load_problem(EX / "routes" / f"{stem}.toml").method == "energy"
        md = (ROOT / "solutions/routes" / f"{stem}.md").read_text(encoding="utf-8")
        assert "Lagrange" in md, stem
        assert (ROOT / "solutions/routes" / f"{stem}.pdf").exists(), stem


def test_an_eliminated_coordinate_s_output_is_shown_in_the_independent_one():
    """The gear pair's theta_2 is eliminated: theta_J2 = theta_2 = -(n1/n2) theta_1
    (an external mesh turns the other way, by the teeth ratio)."""
    from symdyn.presentation.sheet.energy import energy_context
    sol = solve(load_problem(ROOT / "tests/data/routes/gear_pair.toml"), method="energy")
    ctx = energy_context(sol.energy)
    (out,) = [o for o in ctx["outputs"] if o["name"] == "theta_J2"]
    e = out["independent"]
    e = e.xreplace({f: sympy.Symbol(f.func.__name__)
                    for f in e.atoms(sympy.core.function.AppliedUndef)})
    e = e.xreplace({x: sympy.Symbol(x.name) for x in e.free_symbols})
    n1, n2, th1 = sympy.symbols("n1 n2 theta_1")
    assert sympy.simplify(e - (-n1 / n2 * th1)) == 0
    assert [o for o in ctx["outputs"] if o["name"] == "theta_J1"][0]["independent"] is None
    md = render_solution(sol, "md")[None]
    assert "the gear pair G ties its ports' motions" in md.replace("The gear", "the gear")
    assert "each constraint between them is eliminated" in md


def test_the_operator_letter_is_not_the_dissipation_function_s():
    md = _sheet("routes/energy_two_mass_chain.toml")
    assert "D = d/dt" not in md and "Read with $s = d/dt$" in md
    assert "\\mathbf{Z}(s)" in md
    assert "no constraint links them" in md          # no across source, no two-port


def test_a_circuit_s_lagrangian_is_not_its_inductor():
    """An inductor named L: the Lagrangian is written \\mathcal{L}, and an energy
    over 2 L is a fraction, not `/ 2 L` (which reads as a product)."""
    md = _sheet("domains/rlc_series.toml")
    assert "\\mathcal{L} &= T - V" in md and "L &= T - V" not in md.replace("\\mathcal{L} &", "")
    assert "/ 2 L" not in md and "/ 2 R" not in md
    assert "prescribed motion in the energies" in md     # the voltage source drives node 1


def test_the_pendulum_example_conserves_its_energy_and_numbers_its_sections():
    """examples/routes/energy_pendulum.toml: V = m g l (1 - cos theta), no source,
    no damper: d/dt(T + V) = 0; the energy method is section 4 of its sheet."""
    from symdyn.nonlinear.solve import solve_nonlinear
    from symdyn.presentation.writers.nonlinear import render_nonlinear
    sol = solve_nonlinear(load_problem(EX / "routes/energy_pendulum.toml"), method="energy")
    md = render_nonlinear(sol, "md")[None]
    for head in ("## 3. Nonlinear state equations", "## 4. Energy method (Lagrange's equations)",
                 "## 5. Operating points", "## 6. Linearization", "## 7. Simulation"):
        assert head in md, head
    assert "P_{in} = 0" in md and "the energy is conserved" in md
    sc = sol.energy.shortcut
    m, g, l, J = sympy.symbols("m g l J")
    (th,) = sol.energy.q
    want = J * sympy.diff(th, t, 2) + m * g * l * sympy.sin(th)
    got = sc["motion"].lhs - sc["motion"].rhs
    got = got.xreplace({s: sympy.Symbol(s.name) for s in got.free_symbols})
    assert sympy.simplify(got - want) == 0


def test_a_numeric_elimination_s_agreement_says_how_it_was_checked(monkeypatch):
    """Past MAX_SHOWN_TERMS (forced here) the graph route eliminates in numbers:
    the energy route's ODE is compared with the values put in, and the sheet
    says so instead of "checked symbolically"."""
    from symdyn.derivation import analysis
    problem = load_problem(EX / "routes/energy_two_mass_chain.toml")
    monkeypatch.setattr(analysis, "MAX_SHOWN_TERMS", 3)
    sol = solve(problem, method="energy")
    assert sol.analysis.numeric_elimination
    md = render_solution(sol, "md")[None]
    assert "with the given values put in" in md and "checked symbolically" not in md


def test_the_json_page_documents_every_field_of_the_energy_object():
    """docs/json.md's table of the energy method names exactly the fields of
    the ``energy`` object (a linear and a nonlinear problem)."""
    import re
    page = (ROOT / "docs/json.md").read_text()
    section = page.split("## The energy method", 1)[1].split("\n## ", 1)[0]
    documented = set()
    for row in section.splitlines():
        if row.startswith("| `"):
            first = row.split("|")[1]
            documented |= {m.split("[")[0] for m in re.findall(r"`([^`]+)`", first)}
    linear = solve(load_problem(EX / "routes/energy_two_mass_chain.toml"), method="energy")
    e = json.loads(render_solution(linear, "json")[None])["energy"]
    assert set(e) == documented
    assert set(e["coordinates"][0]) <= {"name", "node", "domain", "independent",
                                        "eliminated_by"}
    assert e["shortcut"] is None            # two coordinates and a damper
    osc = solve(load_problem(EX / "routes/energy_torsional_oscillator.toml"), method="energy")
    sc = json.loads(render_solution(osc, "json")[None])["energy"]["shortcut"]
    assert sc.replace(" ", "") in ("J*Derivative(theta_1(t),(t,2))+K*theta_1(t)=Td(t)",
                                   "K*theta_1(t)+J*Derivative(theta_1(t),(t,2))=Td(t)"), sc
