"""Impulses at t = 0 in a response: given as distributions, by hand from the
physics (an impulse meeting no storage, a step through a derivative, an
impulse into dependent storage), not dropped as "0 for t > 0"."""

import json
import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import sympy
from scipy.integrate import solve_ivp

import symdyn
from symdyn.presentation.writers.json_result import to_json

t = sympy.Symbol("t")
d0, d1 = sympy.DiracDelta(t), sympy.DiracDelta(t, 1)

ELEMENT = '[[element]]\nkind = "{}"\nname = "{}"\nnodes = [{}]\n{}'


def problem(tmp_path, params, elements, outputs):
    lines = ['title = "impulses"', "[parameters]"]
    lines += [f"{k} = {v}" for k, v in params.items()]
    for kind, name, nodes, extra in elements:
        lines.append(ELEMENT.format(kind, name, ", ".join(f'"{n}"' for n in nodes), extra))
    lines += ["[solve]", "outputs = [" + ", ".join(f'"{o}"' for o in outputs) + "]"]
    path = tmp_path / "p.toml"
    path.write_text("\n".join(lines) + "\n")
    return symdyn.load_problem(path)


def plain(e):
    """``e`` with its symbols by name only (the engine's carry assumptions)."""
    return e.xreplace({x: sympy.Symbol(x.name) for x in e.free_symbols})


def same(a, b):
    return a is not None and sympy.simplify(plain(a) - b) == 0


def test_an_impulsive_force_on_a_damper_alone(tmp_path):
    """F = 2 delta into a damper b = 1: v_b = F/b = 2 delta, F_b = 2 delta;
    nothing remains for t > 0."""
    p = problem(tmp_path, {"F": 2, "b": 1},
                [("force_source", "F", ["g", "n1"], 'input = "impulse"'),
                 ("damper", "b", ["n1", "g"], "")], ["v_b", "F_b"])
    sol = symdyn.solve(p)
    v, f = sol.outputs["v_b"], sol.outputs["F_b"]
    assert same(v.impulsive, 2 * d0) and same(f.impulsive, 2 * d0)
    assert v.response == 0 and f.response == 0
    b, F = sympy.symbols("b F")
    assert same(v.impulsive_symbolic, F / b * d0)
    assert any(c.name == "impulsive_part" for c in v.checks)


def test_a_velocity_step_into_a_mass(tmp_path):
    """V = 1 (step) drives M = 2 and b = 3 in parallel: F_M = M dV/dt = 2 delta,
    F_b = b V = 3 (no impulse), the source's force F_V = 2 delta + 3."""
    p = problem(tmp_path, {"V": 1, "M": 2, "b": 3},
                [("velocity_source", "V", ["g", "n1"], 'input = "step"'),
                 ("mass", "M", ["n1"], ""), ("damper", "b", ["n1", "g"], "")],
                ["F_M", "F_b", "F_V"])
    sol = symdyn.solve(p)
    assert same(sol.outputs["F_M"].impulsive, 2 * d0) and sol.outputs["F_M"].response == 0
    assert sol.outputs["F_b"].impulsive == 0 and sol.outputs["F_b"].response == 3
    assert same(sol.outputs["F_V"].impulsive, 2 * d0) and sol.outputs["F_V"].response == 3


def test_an_impulsive_velocity_gives_a_doublet(tmp_path):
    """V = 3 delta into M = 2 and b = 5: F_M = M V' = 6 delta', F_b = b V = 15 delta."""
    p = problem(tmp_path, {"V": 3, "M": 2, "b": 5},
                [("velocity_source", "V", ["g", "n1"], 'input = "impulse"'),
                 ("mass", "M", ["n1"], ""), ("damper", "b", ["n1", "g"], "")],
                ["F_M", "F_b", "F_V"])
    sol = symdyn.solve(p)
    assert same(sol.outputs["F_M"].impulsive, 6 * d1)
    assert same(sol.outputs["F_b"].impulsive, 15 * d0)
    assert same(sol.outputs["F_V"].impulsive, 6 * d1 + 15 * d0)


def springs_and_mass(tmp_path):
    """F = 5 delta on node 1, held only by K1 = 3 to ground and K2 = 6 to the
    mass M = 2 (damper b = 1 to ground)."""
    return problem(tmp_path, {"F": 5, "K1": 3, "K2": 6, "M": 2, "b": 1},
                   [("force_source", "F", ["g", "n1"], 'input = "impulse"'),
                    ("spring", "K1", ["n1", "g"], ""), ("spring", "K2", ["n1", "n2"], ""),
                    ("mass", "M", ["n2"], ""), ("damper", "b", ["n2", "g"], "")],
                   ["v_M", "F_K1", "F_K2", "x_K1"])


def test_an_impulse_into_dependent_storage(tmp_path):
    """Node 1 has no mass, so the springs share the impulse at once:
    x_1 = F delta/(K1 + K2), F_K1 = K1 x_1 = 5/3 delta, F_K2 = 10/3 delta; the
    mass's momentum changes by the impulse of K2: v_M(0+) = 10/3 / M = 5/3.
    For t > 0 (F = 0) the node follows x_1 = K2 x_2/(K1 + K2), so
    M v' = -Keq x_2 - b v with Keq = K1 K2/(K1 + K2) = 2; simulated here."""
    sol = symdyn.solve(springs_and_mass(tmp_path))
    out = sol.outputs
    assert out["v_M"].impulsive == 0
    assert same(out["F_K1"].impulsive, sympy.Rational(5, 3) * d0)
    assert same(out["F_K2"].impulsive, sympy.Rational(10, 3) * d0)
    assert same(out["x_K1"].impulsive, sympy.Rational(5, 9) * d0)
    M, b, keq = 2.0, 1.0, 2.0
    sim = solve_ivp(lambda _, z: [z[1], (-keq * z[0] - b * z[1]) / M], (0, 12), [0.0, 5 / 3],
                    dense_output=True, rtol=1e-11, atol=1e-12)
    for x in (0.3, 1.1, 2.7, 6.0, 11.0):
        x2, v = sim.sol(x)
        assert float(out["v_M"].response.subs(t, x)) == pytest.approx(v, abs=1e-8)
        x1 = 6 * x2 / 9
        assert float(out["F_K1"].response.subs(t, x)) == pytest.approx(3 * x1, abs=1e-8)
        assert float(out["F_K2"].response.subs(t, x)) == pytest.approx(6 * (x1 - x2), abs=1e-8)
    F, K1, K2 = sympy.symbols("F K1 K2")
    assert same(out["F_K1"].impulsive_symbolic, F * K1 / (K1 + K2) * d0)


def test_no_impulse_no_mention():
    sol = symdyn.solve(symdyn.load_problem("examples/ps3/problem1.toml"))
    data = to_json(sol)
    assert all(o["impulsive"] is None for o in data["outputs"])


def test_json_sheet_and_figure_show_the_impulse(tmp_path):
    p = problem(tmp_path, {"F": 2, "b": 1},
                [("force_source", "F", ["g", "n1"], 'input = "impulse"'),
                 ("damper", "b", ["n1", "g"], "")], ["v_b"])
    import subprocess
    import sys
    out = tmp_path / "s.md"
    done = subprocess.run([sys.executable, "-m", "symdyn", "solve", str(tmp_path / "p.toml"),
                           "-o", str(out)], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    text = out.read_text()
    assert "the output also holds $2 \\delta(t)$, an impulse" in text
    js = subprocess.run([sys.executable, "-m", "symdyn", "solve", str(tmp_path / "p.toml"),
                         "--format", "json"], capture_output=True, text=True, timeout=300)
    res = json.loads(js.stdout)["outputs"][0]
    assert res["impulsive"] == "2*DiracDelta(t)" and res["response"] == "0"
    assert res["impulsive_symbolic"] == "F*DiracDelta(t)/b"
    # the figure: one arrow at t = 0 (the grey line of t = 0), pointing up, labelled 2 δ(t)
    svg = ET.parse(tmp_path / "s-v_b.svg").getroot()
    ns = {"s": "http://www.w3.org/2000/svg"}
    arrows = [e for e in svg.iter() if e.get("class") == "impulse"]
    assert len(arrows) == 1
    (xa, ya), (xb, yb) = [tuple(map(float, q.split(","))) for q in
                          arrows[0].get("points").split()]
    assert xa == pytest.approx(xb) and yb < ya            # vertical, upwards (SVG y down)
    zero = [e for e in svg.iter() if e.tag.endswith("polyline") and e.get("stroke") == "#999"]
    x0 = float(zero[0].get("points").split()[0].split(",")[0])
    assert xa == pytest.approx(x0, abs=0.01)
    labels = ["".join(e.itertext()) for e in svg.iter() if e.tag.endswith("text")]
    assert any(re.fullmatch(r"2\s*δ\(t\)", s.replace("\u2009", " ")) for s in labels), labels


def test_check_response_compares_the_impulses_written(tmp_path):
    """v_b = 2 delta(t) (F = 2 delta, b = 1): an answer for t > 0 alone (0) is
    right, one with the right impulse is right, one with a wrong one is not,
    and an impulse where there is none is faulted."""
    from symdyn.checker.response import check_response
    p = problem(tmp_path, {"F": 2, "b": 1},
                [("force_source", "F", ["g", "n1"], 'input = "impulse"'),
                 ("damper", "b", ["n1", "g"], "")], ["v_b"])
    assert check_response(p, "v_b", "0").text() == "correct"
    assert check_response(p, "v_b", "2*DiracDelta(t)").text() == "correct"
    assert check_response(p, "v_b", "F/b*DiracDelta(t)").text() == "correct"
    wrong = check_response(p, "v_b", "3*DiracDelta(t)")
    assert [f.kind for f in wrong.findings] == ["impulse"]
    assert wrong.findings[0].expected == "2*DiracDelta(t)"
    q = problem(tmp_path, {"F": 10, "M": 5, "b": 2},
                [("force_source", "F", ["g", "n1"], 'input = "step"'),
                 ("mass", "M", ["n1"], ""), ("damper", "b", ["n1", "g"], "")], ["v_M"])
    extra = check_response(q, "v_M", "5 - 5*exp(-2*t/5) + DiracDelta(t)")
    assert [f.kind for f in extra.findings] == ["impulse"]
