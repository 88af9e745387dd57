"""check --frequency, grade's kind ``frequency`` and the frequency figures of
[variants] requirements, against values worked out by hand.

The base-excited mass (examples/frequency/base_excited.toml: M = 2, k = 800,
b = 16, velocity source at the base) has the transmissibility
V_M/V = (b s + k)/(M s^2 + b s + k) = (8 s + 400)/(s^2 + 8 s + 400): a zero
at 50 rad/s, a pole pair with w_n = 20, zeta = 0.2 (the formula's
w_r = 20 sqrt(1 - 0.08) = 19.18 rad/s; |G| peaks a little higher, where
d|G|^2/dw = 0, at 19.29 rad/s)."""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

import pytest

from symdyn.checker.frequency import check_frequency
from symdyn.course.variants import draw_variants
from symdyn.errors import ExpressionError
from symdyn.model.problem import load_problem, problem_from_dict

ROOT = Path(__file__).resolve().parents[2]
BASE = ROOT / "examples" / "frequency" / "base_excited.toml"


@pytest.fixture(scope="module")
def base():
    return load_problem(BASE)


@pytest.mark.parametrize("text", [
    "corners: 20, 50", "corner frequencies: 50, 20", "w_c = 20 and 50",
    "w_r = 19.2", "w_r = 19.3", "resonance: 20*sqrt(23/25)",
    "|G(jw)| = sqrt((400)^2 + (8*omega)^2)/sqrt((400 - omega^2)^2 + (8*omega)^2)",
    "|V_M(jw)/V(jw)| = sqrt(k^2 + (b*omega)^2)/sqrt((k - M*omega^2)^2 + (b*omega)^2)",
    # w is the frequency variable, though the problem's parameter w (the floor's 30 rad/s)
    "|G(jw)| = sqrt(k^2 + (b*w)^2)/sqrt((k - M*w^2)^2 + (b*w)^2)",
    "G(0) = 1",
])
def test_right_answers(base, text):
    v = check_frequency(base, "v_M", text)
    assert v.correct, v.text()


@pytest.mark.parametrize("text,kind", [
    ("corners: 20", "corner"),                        # the zero's corner left out
    ("corners: 20, 400", "corner"),                   # w_n^2 for w_n
    ("w_r = 20", "resonance"),                        # w_n is no resonance frequency
    ("|G(jw)| = 1/sqrt((400 - omega^2)^2 + (8*omega)^2)", "magnitude"),  # no 400: units off
    ("|G(jw)| = (400^2 + (8*omega)^2)/((400 - omega^2)^2 + (8*omega)^2)", "magnitude"),
    ("w_B = 20", "bandwidth"),
])
def test_wrong_answers_are_named(base, text, kind):
    v = check_frequency(base, "v_M", text)
    assert not v.correct and v.findings[0].kind == kind, v.text()


def test_a_wrong_magnitude_is_shown_where_it_differs_most(base):
    # k/|k - M w^2 + j b w| left the zero out: 400/|400 - w^2 + 8jw| by hand, 1.5 % off
    # at w = 1 (nothing to see there), 4 times too small at 185 rad/s, the farthest probe
    v = check_frequency(base, "v_M", "|G(jw)| = k/sqrt((k - M*w^2)^2 + (b*w)^2)")
    assert not v.correct
    msg = v.findings[0].message
    w = 185.0
    mine = 400 / abs(400 - w * w + 8j * w)
    right = abs(8j * w + 400) / abs(400 - w * w + 8j * w)
    assert f"at w = {w:.4g} it gives {mine:.4g}, the right one {right:.4g}" in msg


def test_unreadable_answer_exits_2(base, capsys):
    from symdyn.cli import main
    with pytest.raises(ExpressionError):
        check_frequency(base, "v_M", "corners: ((")
    assert main(["check", str(BASE), "--output", "v_M", "--frequency", "|G(jw)| = (("]) == 2
    err = capsys.readouterr().err
    assert err.startswith("symdyn:") and "Traceback" not in err
    assert main(["check", str(BASE), "--output", "v_M", "--frequency", "corners: 20, 50"]) == 0
    assert capsys.readouterr().out.startswith("correct")
    assert main(["check", str(BASE), "--output", "v_M", "--frequency", "w_r = 25"]) == 1


def test_no_resonance_is_said(tmp_path):
    # M = 1, k = 1, b = 1.6: zeta = 0.8 > 1/sqrt(2), |G| falls from w = 0
    p = problem_from_dict({
        "title": "overdamped", "parameters": {"M": 1, "k": 1, "b": "1.6", "F": 1},
        "element": [{"kind": "force_source", "name": "F", "nodes": ["g", "1"], "input": "step"},
                    {"kind": "mass", "name": "M", "nodes": ["1"]},
                    {"kind": "spring", "name": "k", "nodes": ["1", "g"]},
                    {"kind": "damper", "name": "b", "nodes": ["1", "g"]}],
        "solve": {"outputs": ["x_M"]}})
    v = check_frequency(p, "x_M", "w_r = 0.5")
    assert not v.correct and "no resonant peak" in v.findings[0].message


RC = """\
title = "RC"
statement = "A voltage step V on R in series with C."

[parameters]
R = 100
C = "1/1000"
V = 1

[variants]
R = [100, 200, 400, 800]
require = ["bandwidth(v_C) >= 5"]

[[element]]
kind = "voltage_source"
name = "V"
nodes = ["g", "1"]
input = "step"

[[element]]
kind = "resistor"
name = "R"
nodes = ["1", "2"]

[[element]]
kind = "capacitor"
name = "C"
nodes = ["2"]

[solve]
outputs = ["v_C"]
"""


def test_variants_require_a_bandwidth(tmp_path):
    # the RC lag's bandwidth is 1/(R C) = 10, 5, 2.5, 1.25 rad/s: only R = 100, 200 qualify
    path = tmp_path / "rc.toml"
    path.write_text(RC, encoding="utf-8")
    found = draw_variants(load_problem(path), 6, 11)
    rs = {float(v.values["R"]) for v in found}
    assert rs and rs <= {100.0, 200.0}


def test_variants_require_names_resonance_and_dc_gain(tmp_path):
    text = RC.replace('require = ["bandwidth(v_C) >= 5"]',
                      'require = ["dc_gain(v_C) >= 0.5", "bandwidth(v_C) < 3"]')
    path = tmp_path / "rc2.toml"
    path.write_text(text, encoding="utf-8")
    rs = {float(v.values["R"]) for v in draw_variants(load_problem(path), 4, 3)}
    assert rs and rs <= {400.0, 800.0}
    # a lag has no resonance: the figure does not apply (a condition on it never holds)
    from symdyn.frequency.outputs import frequency_figure
    from symdyn.solution.solve import solve
    sol = solve(load_problem(path))
    assert frequency_figure(sol, "v_C", "resonance") is None
    assert frequency_figure(sol, "v_C", "dc_gain") == 1.0


def test_grade_carries_the_frequency_kind(tmp_path):
    problems = tmp_path / "problems"
    problems.mkdir()
    (problems / "base_excited.toml").write_text(BASE.read_text(encoding="utf-8"),
                                                encoding="utf-8")
    answers = tmp_path / "answers.csv"
    answers.write_text("student,problem,output,kind,answer\n"
                       "a,base_excited,v_M,frequency,\"corners: 20, 50\"\n"
                       "b,base_excited,v_M,frequency,w_r = 25\n"
                       "c,base_excited,v_M,frequency,\"corners: ((\"\n", encoding="utf-8")
    out = tmp_path / "out"
    from symdyn.cli import main
    assert main(["grade", str(answers), "--problems", str(problems), "-o", str(out),
                 "--jobs", "1"]) == 0
    rows = list(csv.DictReader(io.StringIO((out / "grades.csv").read_text(encoding="utf-8"))))
    assert [r["verdict"] for r in rows] == ["right", "wrong", "unreadable"]
    assert "resonance" in rows[1]["findings"]
    assert math.isclose(20 * math.sqrt(1 - 2 * 0.2 ** 2), 19.18, rel_tol=1e-3)


def test_variants_require_the_issues_bandwidth_of_x_m(tmp_path):
    # the forced oscillator 1/(s^2 + 2 s + k): |G|^2 = |G(0)|^2/2 where, with x = w^2,
    # (k - x)^2 + 4 x = 2 k^2, x = k - 2 + sqrt((k - 2)^2 + k^2): w_B = 2.54, 4.29, 5.94
    # and 7.55 rad/s for k = 4, 9, 16, 25, so "bandwidth(x_M) >= 5" keeps k = 16 and 25
    def w_b(k):
        return math.sqrt(k - 2 + math.sqrt((k - 2) ** 2 + k ** 2))
    assert [round(w_b(k), 2) for k in (4, 9, 16, 25)] == [2.54, 4.29, 5.94, 7.55]
    text = (ROOT / "examples" / "frequency" / "forced_oscillator.toml").read_text(encoding="utf-8")
    text += '\n[variants]\nk = [4, 9, 16, 25]\nrequire = ["bandwidth(x_M) >= 5"]\n'
    path = tmp_path / "forced.toml"
    path.write_text(text, encoding="utf-8")
    ks = {float(v.values["k"]) for v in draw_variants(load_problem(path), 8, 5)}
    assert ks == {16.0, 25.0}
