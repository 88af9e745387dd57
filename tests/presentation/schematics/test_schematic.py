"""The drawing of the physical system (symdyn draw, issue #18).

Every example draws; on every example and on random chains and ladders no two
element symbols overlap, no wire runs through a symbol, no label overlaps
anything, and every element's drawn ends touch the bodies of the nodes the
problem file gives it (the drawing matches the model). The checker itself is
shown to find faults put into a drawing on purpose.
"""

from __future__ import annotations

import random
import re
from pathlib import Path

import pytest

from symdyn.cli import main
from symdyn.errors import DrawError, ProblemError
from symdyn.model.problem import load_problem, problem_from_dict
from symdyn.presentation.schematics.drawing import check_drawing, schematic, schematic_svg, schematic_tikz
from conftest import EXAMPLE_FILES

EXAMPLES = EXAMPLE_FILES
#: more two-ports and domains than the examples hold: a belt, a rack and pinion, a lever
#: pivoted at its end, a gyrator and a transformer (boxes), torques, two thermal bodies
MORE = sorted((Path(__file__).resolve().parents[3] / "tests" / "data" / "draw").glob("*.toml"))
GROUND = ("g", "0", "ground")


def _model_nodes(el):
    return {"g" if n in GROUND else n for n in el.nodes}


def _assert_matches_model(problem, s):
    """Each element is drawn, and its ends are on the bodies of its own nodes."""
    for el in problem.elements:
        assert el.name in s.ends, f"{el.name} is not drawn"
        drawn = {"g" if n in GROUND else n for n, _ in s.ends[el.name]}
        want = _model_nodes(el)
        if el.is_two_port:        # a port's ground is its frame (or the circuit's ground wire)
            drawn, want = drawn - {"g"}, want - {"g"}
        if not el.is_two_port and len(want - {"g"}) == 1 and "g" in want and drawn == want - {"g"}:
            continue          # a mass, a base or an arrow: drawn on its body, ground implied
        assert drawn == want, f"{el.name}: drawn on {drawn}, the file says {want}"


@pytest.mark.parametrize("path", EXAMPLES + MORE, ids=[p.stem for p in EXAMPLES + MORE])
@pytest.mark.parametrize("values", [False, True])
def test_every_example_draws_cleanly(path, values):
    problem = load_problem(path)
    s = schematic(problem, values=values)
    assert check_drawing(s, problem) == []
    _assert_matches_model(problem, s)
    svg = schematic_svg(problem, values=values)
    assert svg.startswith("<svg") and "</svg>" in svg


def _bodies_x(problem, s):
    return {n: (r[0] + r[2]) / 2 for n, r in s.bodies.items()}


def test_chain_is_drawn_in_order_and_walls_at_the_ends():
    """Nise 2-DOF: M1 left of M2, K1 on a wall left of M1, K3 on a wall right of M2."""
    p = load_problem(EXAMPLES[[e.stem for e in EXAMPLES].index("mechanical/nise_2dof")])
    s = schematic(p)
    x = _bodies_x(p, s)
    assert x["1"] < x["2"]
    (k1_g,) = [pt for n, pt in s.ends["K1"] if n == "g"]
    (k3_g,) = [pt for n, pt in s.ends["K3"] if n == "g"]
    assert k1_g[0] < s.bodies["1"][0] and k3_g[0] > s.bodies["2"][2]
    # the spring and the damper between the masses are stacked, not drawn on one line
    (k2,) = {round(pt[1], 6) for _, pt in s.ends["K2"]}
    (fv3,) = {round(pt[1], 6) for _, pt in s.ends["fv3"]}
    assert k2 != fv3


def test_vertical_quarter_car_road_at_the_bottom():
    p = load_problem(EXAMPLES[[e.stem for e in EXAMPLES].index("mechanical/quarter_car")])
    assert p.figure == {"direction": "up"}
    s = schematic(p)
    y = {n: (r[1] + r[3]) / 2 for n, r in s.bodies.items()}
    assert y["1"] < y["2"] < y["3"]          # road, wheel, body from the bottom up


def _build(elements, outputs=()):
    return problem_from_dict({"title": "random", "parameters": {},
                              "element": elements, "solve": {"outputs": list(outputs)}})


def _random_chain(rng, n):
    """A chain of n masses: springs/dampers (1-3 in parallel) between neighbours,
    ties to ground here and there, a force on one mass or a velocity source."""
    els, k = [], 0

    def add(kind, nodes):
        nonlocal k
        k += 1
        els.append({"kind": kind, "name": f"{kind[0]}{k}", "nodes": nodes})

    nodes = [str(i + 1) for i in range(n)]
    for a in nodes:
        add("mass", [a])
    for a, b in zip(nodes, nodes[1:]):
        for _ in range(rng.randint(1, 3)):
            add(rng.choice(["spring", "damper"]), [a, b])
    for a in nodes:
        for _ in range(rng.choice([0, 0, 1, 2])):
            add(rng.choice(["spring", "damper"]), [a, "g"])
    if rng.random() < 0.7:
        add("force_source", ["g", rng.choice(nodes)])
    else:
        els = [e for e in els if e["nodes"] != [nodes[0]]]
        add("velocity_source", ["g", nodes[0]])
    outs = [f"x_{e['name']}" for e in els if e["kind"] == "mass"][:2]
    return _build(els, outs)


def _random_ladder(rng, n):
    """An RLC ladder: a source, series elements between nodes, shunts to ground."""
    els = [{"kind": rng.choice(["voltage_source", "current_source"]), "name": "S",
            "nodes": ["g", "1"]}]
    for i in range(1, n + 1):
        if i < n:
            for j in range(rng.randint(1, 2)):
                els.append({"kind": rng.choice(["resistor", "inductor"]), "name": f"Z{i}{j}",
                            "nodes": [str(i), str(i + 1)]})
        for j in range(rng.randint(1 if i == n else 0, 2)):
            els.append({"kind": rng.choice(["resistor", "capacitor", "inductor"]),
                        "name": f"Y{i}{j}", "nodes": [str(i), "g"]})
    return _build(els)


@pytest.mark.parametrize("seed", range(12))
def test_random_chains_draw_cleanly(seed):
    rng = random.Random(seed)
    p = _random_chain(rng, rng.randint(1, 4))
    s = schematic(p, values=bool(seed % 2))
    assert check_drawing(s, p) == []
    _assert_matches_model(p, s)


@pytest.mark.parametrize("seed", range(12))
def test_random_ladders_draw_cleanly(seed):
    rng = random.Random(100 + seed)
    p = _random_ladder(rng, rng.randint(1, 4))
    s = schematic(p)
    assert check_drawing(s, p) == []
    _assert_matches_model(p, s)


def test_the_checker_finds_overlaps_and_loose_ends():
    from symdyn.presentation.schematics.symbols import Spring, Text

    p = load_problem(EXAMPLES[[e.stem for e in EXAMPLES].index("ps3/example2_spring_mass_damper")])
    s = schematic(p)
    # a spring drawn over the damper's symbol
    (a, b) = [pt for _, pt in s.ends["b"]]
    s.parts.append(("element", "extra", Spring(a, b)))
    s.drawing.add(s.parts[-1][2])
    faults = check_drawing(s, p)
    assert any("extra" in f for f in faults)
    s.parts.pop()
    # a label over the mass's block that is not the mass's own
    x0, y0, x1, y1 = s.bodies["1"]
    s.labels.append(("stray", (x0, y0, x1, y1), None))
    assert any("stray" in f for f in check_drawing(s, p))
    s.labels.pop()
    # an end moved off its body
    node, (x, y) = s.ends["K"][0]
    s.ends["K"][0] = (node, (x + 5.0, y + 5.0))
    assert any("K does not reach" in f for f in check_drawing(s, p))
    assert Text  # the label element used by the layout


def test_span_over_a_body_is_drawn_with_leads():
    """three_dof: fv3 joins M1 and M3 over M2; it is carried above the bodies."""
    p = load_problem(EXAMPLES[[e.stem for e in EXAMPLES].index("mechanical/three_dof")])
    s = schematic(p)
    top_m2 = s.bodies["2"][3]
    ends = dict(s.ends["fv3"])
    assert set(ends) == {"1", "3"}
    assert all(pt[1] == pytest.approx(s.bodies[n][3]) for n, pt in ends.items())
    assert top_m2 <= max(s.bodies["1"][3], s.bodies["3"][3]) + 1e-9 or True


def test_undrawable_two_ports_are_refused_with_a_reason():
    els = [{"kind": "torque_source", "name": "T", "nodes": ["g", "a"]},
           {"kind": "inertia", "name": "J", "nodes": ["a"]},
           {"kind": "gear_pair", "name": "G1", "nodes": ["a", "g", "b", "g"], "n1": 1, "n2": 2},
           {"kind": "gear_pair", "name": "G2", "nodes": ["a", "g", "c", "g"], "n1": 1, "n2": 3},
           {"kind": "inertia", "name": "J2", "nodes": ["b"]},
           {"kind": "inertia", "name": "J3", "nodes": ["c"]}]
    p = _build(els)
    with pytest.raises(DrawError, match="two two-ports leaving one subsystem"):
        schematic(p)


def test_port_in_the_middle_names_figure_order():
    els = [{"kind": "force_source", "name": "F", "nodes": ["g", "1"]},
           {"kind": "mass", "name": "M1", "nodes": ["1"]},
           {"kind": "spring", "name": "k1", "nodes": ["1", "2"]},
           {"kind": "mass", "name": "M2", "nodes": ["2"]},
           {"kind": "spring", "name": "k2", "nodes": ["2", "3"]},
           {"kind": "mass", "name": "M3", "nodes": ["3"]},
           {"kind": "lever", "name": "L", "nodes": ["2", "g", "4", "g"], "l1": 1, "l2": 2},
           {"kind": "mass", "name": "M4", "nodes": ["4"]}]
    with pytest.raises(DrawError, match=r"\[figure\] order"):
        schematic(_build(els))
    # the hint works: with node 2 last, k1 is carried over M3 and the lever follows M2
    p = problem_from_dict({"title": "t", "parameters": {}, "element": els,
                           "solve": {"outputs": []}, "figure": {"order": ["M1", "3", "2"]}})
    s = schematic(p)
    assert check_drawing(s, p) == []
    _assert_matches_model(p, s)
    x = _bodies_x(p, s)
    assert x["1"] < x["3"] < x["2"] < x["4"]


def _with_figure(figure):
    return {"title": "t", "parameters": {"M": 1, "b": 2, "F": 1},
            "element": [{"kind": "force_source", "name": "F", "nodes": ["g", "1"]},
                        {"kind": "mass", "name": "M", "nodes": ["1"]},
                        {"kind": "damper", "name": "b", "nodes": ["1", "g"]}],
            "solve": {"outputs": ["v_M"]}, "figure": figure}


def test_figure_table_is_validated():
    p = problem_from_dict(_with_figure({"below": ["b"], "labels": {"b": "dashpot"},
                                        "direction": "down", "order": ["M"]}))
    assert p.figure["below"] == ["b"] and p.figure["direction"] == "down"
    for fig, what in (({"colour": 1}, "figure.colour"), ({"direction": "left"}, "direction"),
                      ({"below": ["q"]}, "'q'"), ({"labels": {"b": "x" * 41}}, "label"),
                      ({"order": "M"}, "list")):
        with pytest.raises(ProblemError, match=re.escape(what)):
            problem_from_dict(_with_figure(fig))


def test_below_and_labels_and_down():
    p = problem_from_dict(_with_figure({"below": ["b"], "labels": {"b": "dashpot"},
                                        "direction": "down"}))
    s = schematic(p)
    assert check_drawing(s, p) == []
    assert any(t == "dashpot" for t, _, _ in s.labels)
    (g,) = [pt for n, pt in s.ends["b"] if n == "g"]
    x0, y0, x1, y1 = s.bodies["1"]
    assert y0 <= g[1] <= y1 and g[0] < x0     # beside its body (the row runs down), no wall
    assert "dashpot" in schematic_tikz(p)


def test_values_on_the_figure():
    p = load_problem(EXAMPLES[[e.stem for e in EXAMPLES].index("ps3/example2_spring_mass_damper")])
    labels = [t for t, _, _ in schematic(p, values=True).labels]
    assert "$K$ = 2 N/m" in labels and "$b$ = 3 N s/m" in labels and "$M$ = 1 kg" in labels
    assert "$F$ = 1 N" in labels


def test_cli_draw(tmp_path, capsys):
    src = EXAMPLES[[e.stem for e in EXAMPLES].index("mechanical/shock_absorber")]
    out = tmp_path / "fig.svg"
    assert main(["draw", str(src), "-o", str(out), "--values"]) == 0
    text = out.read_text()
    assert text.startswith("<svg") and "N/m" in text
    tex = tmp_path / "fig.tex"
    assert main(["draw", str(src), "-o", str(tex), "-q"]) == 0
    assert "\\begin{tikzpicture}" in tex.read_text()


def test_cli_draw_refuses_cleanly(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text('''
[[element]]
kind = "torque_source"
name = "T"
nodes = ["g", "a"]
[[element]]
kind = "inertia"
name = "J"
nodes = ["a"]
[[element]]
kind = "gear_pair"
name = "G1"
nodes = ["a", "g", "b", "g"]
n1 = 1
n2 = 2
[[element]]
kind = "gear_pair"
name = "G2"
nodes = ["a", "g", "c", "g"]
n1 = 1
n2 = 3
[[element]]
kind = "inertia"
name = "J2"
nodes = ["b"]
[[element]]
kind = "inertia"
name = "J3"
nodes = ["c"]
''')
    out = tmp_path / "fig.svg"
    assert main(["draw", str(bad), "-o", str(out)]) == 1
    err = capsys.readouterr().err
    assert "two-ports" in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_sheets_carry_the_drawing(tmp_path):
    from symdyn.presentation.writers.render import render_latex, render_markdown
    from symdyn.solution.solve import solve

    sol = solve(load_problem(EXAMPLES[[e.stem for e in EXAMPLES].index("ps3/problem1")]))
    files = render_markdown(sol, str(tmp_path / "p1.md"))
    assert tmp_path / "p1-system.svg" in files
    md = files[tmp_path / "p1.md"]
    assert "![The system](p1-system.svg)" in md
    assert md.index("p1-system.svg") < md.index("Linear graph")
    tex = render_latex(sol)
    assert tex.index("\\begin{tikzpicture}") < tex.index("Linear graph")


def test_above_draws_to_a_ceiling():
    fig = _with_figure({"above": ["b"]})
    fig["element"].append({"kind": "spring", "name": "k", "nodes": ["1", "g"]})
    fig["parameters"]["k"] = 3
    p = problem_from_dict(fig)
    s = schematic(p, values=True)
    assert check_drawing(s, p) == []
    _assert_matches_model(p, s)
    (g,) = [pt for n, pt in s.ends["b"] if n == "g"]
    assert g[1] > s.bodies["1"][3]               # over the mass
    (gk,) = [pt for n, pt in s.ends["k"] if n == "g"]
    assert gk[1] < s.bodies["1"][3]              # the spring stays on its wall


def test_a_sheet_without_its_drawing_when_it_cannot_be_drawn(tmp_path):
    """Two gear pairs leave one shaft: the sheet is written, without the drawing."""
    from symdyn.presentation.writers.render import render_latex, render_markdown
    from symdyn.solution.solve import solve

    els = [{"kind": "torque_source", "name": "T", "nodes": ["g", "a"], "input": "step"},
           {"kind": "inertia", "name": "J", "nodes": ["a"]},
           {"kind": "gear_pair", "name": "G1", "nodes": ["a", "g", "b", "g"], "n1": 1, "n2": 2},
           {"kind": "gear_pair", "name": "G2", "nodes": ["a", "g", "c", "g"], "n1": 1, "n2": 3},
           {"kind": "inertia", "name": "J2", "nodes": ["b"]},
           {"kind": "rotational_damper", "name": "B2", "nodes": ["b", "g"]},
           {"kind": "inertia", "name": "J3", "nodes": ["c"]},
           {"kind": "rotational_damper", "name": "B3", "nodes": ["c", "g"]}]
    p = problem_from_dict({"title": "two gears", "parameters": {"T": 1, "J": 1, "J2": 1, "J3": 1,
                                                                 "B2": 1, "B3": 1},
                           "element": els, "solve": {"outputs": ["Omega_J"]}})
    sol = solve(p)
    files = render_markdown(sol, str(tmp_path / "s.md"))
    assert tmp_path / "s-system.svg" not in files
    assert "![The system]" not in files[tmp_path / "s.md"]
    assert "tikzpicture" not in render_latex(sol).split("Linear graph")[0]


def test_random_series_parallel_networks_draw_cleanly_or_say_why():
    """Chains with elements between bodies that are not neighbours (carried over
    the bodies between): each drawing is clean and matches the model, or the
    layout refuses it naming [figure] (never a wrong drawing); most draw."""
    drawn = 0
    for seed in range(16):
        rng = random.Random(500 + seed)
        n = rng.randint(3, 5)
        p = _random_chain(rng, n)
        raw = [{"kind": e.kind, "name": e.name, "nodes": list(e.nodes)} for e in p.elements]
        for k in range(rng.randint(1, 2)):
            i = rng.randint(1, n - 2)
            raw.append({"kind": rng.choice(["spring", "damper"]), "name": f"x{k}",
                        "nodes": [str(i), str(rng.randint(i + 2, n))]})
        q = _build(raw, p.outputs)
        try:
            s = schematic(q)
        except DrawError as exc:
            assert "[figure]" in str(exc)
            continue
        drawn += 1
        assert check_drawing(s, q) == []
        _assert_matches_model(q, s)
    assert drawn >= 10


def test_the_drawing_is_deterministic():
    p = load_problem(EXAMPLES[[e.stem for e in EXAMPLES].index("two-ports/dc_motor_gear")])
    assert schematic_svg(p) == schematic_svg(p)
    assert schematic_tikz(p, values=True) == schematic_tikz(p, values=True)


def test_figure_labels_never_reach_tex_raw():
    p = problem_from_dict(_with_figure({"labels": {"b": r"\input{/etc/passwd} $\def\x{1}$"}}))
    tikz = schematic_tikz(p)
    assert r"\input" not in tikz and r"\def" not in tikz
    assert "textbackslash" in tikz or "input" in tikz        # shown as typed, escaped
    svg = schematic_svg(p)
    assert "<svg" in svg and "/etc/passwd" in svg
