"""Per-student variants (#15): the [variants] table, deterministic draws,
require conditions checked against hand-derived key figures, rosters."""

from __future__ import annotations

import csv
import io
import hashlib
import json
import math
import os
import subprocess
import sys
import tomllib
from decimal import Decimal
from fractions import Fraction
from pathlib import Path

import pytest

from symdyn.course.roster import assign
from symdyn.course.tomltext import variant_text
from symdyn.course.variants import draw_variants, key_figure
from symdyn.errors import ProblemError
from symdyn.model.problem import load_problem, problem_from_dict
from symdyn.solution.solve import solve

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"

MSD = """\
title = "Mass, spring and damper"
statement = "A step force F on a mass M held by a spring K and a damper b."
# the values of the key

[parameters]
M = 1    # kg
b = 3
K = 2
F = 1

[variants]
M = { min = 1, max = 4, step = 0.5 }
b = [1, 2, 3, 4]
K = { min = 2, max = 9 }
require = ["0.2 <= zeta(x_M) <= 0.7"]

[[element]]
kind = "force_source"
name = "F"
nodes = ["g", "1"]
input = "step"

[[element]]
kind = "mass"
name = "M"
nodes = ["1"]

[[element]]
kind = "spring"
name = "K"
nodes = ["1", "g"]

[[element]]
kind = "damper"
name = "b"
nodes = ["1", "g"]

[solve]
outputs = ["x_M", "v_M"]
"""


def _write(tmp_path, text, name="msd.toml"):
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


def _run(*args, env=None):
    return subprocess.run([sys.executable, "-P", "-m", "symdyn", *map(str, args)],
                          capture_output=True, text=True, env=env, cwd=ROOT)


def _env(**extra):
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT)
    env.update(extra)
    return env


def _values(v):
    return {k: Fraction(str(x)) if not isinstance(x, Fraction) else x
            for k, x in v.values.items()}


# --- the [variants] table ------------------------------------------------------------

def test_solve_uses_the_files_own_values(tmp_path):
    """A file with [variants] is solved with its [parameters]: PS3 problem 1 with
    M = 5, b = 2, F = 10 settles at F/b = 5 with tau = M/b = 2.5."""
    p = load_problem(EXAMPLES / "ps3/problem1.toml")
    assert p.variants is not None and p.variants.names == ("M", "b", "F")
    res = solve(p).output("v_M")
    assert key_figure(res, "final") == pytest.approx(10 / 2)
    assert key_figure(res, "tau") == pytest.approx(5 / 2)
    assert key_figure(res, "overshoot") == 0


@pytest.mark.parametrize("table, message", [
    ('Q = [1, 2]', "variants.Q: 'Q' is not a parameter"),
    ('M = { min = 4, max = 1 }', "variants.M: min 4 is larger than max 1"),
    ('M = { min = 1, max = 2, step = -1 }', "step must be a positive number"),
    ('M = { min = 1, max = 2, by = 1 }', "unknown key 'by'"),
    ('M = { min = 1.231, max = 1.234 }', "no number with 2 significant figures"),
    ('M = []', "a list of choices needs 1"),
    ('M = [1]\nrequire = ["zeta(x_M) < q"]', "unknown name 'q'"),
    ('M = [1]\nrequire = ["damping(x_M) < 1"]', "unknown key figure or function 'damping'"),
    ('M = [1]\nrequire = ["zeta(v_K) < 1"]', "zeta(v_K) names no output"),
    ('M = [1]\nrequire = ["zeta(x_M) == 1"]', "== is not allowed"),
    ('M = [1]\nrequire = ["zeta(x_M) + 1"]', "is no comparison"),
    ('M = [1]\nrequire = ["__import__(os) < 1"]', "variants.require"),
])
def test_bad_variants_tables_are_named(tmp_path, table, message):
    text = MSD.split("[variants]")[0] + "[variants]\n" + table + "\n\n[[element]]" + \
        MSD.split("[[element]]", 1)[1]
    with pytest.raises(ProblemError, match="msd.toml") as exc:
        load_problem(_write(tmp_path, text))
    assert message in str(exc.value)


def test_schema_accepts_variants():
    from symdyn.presentation.writers.problem_schema import problem_schema
    assert "variants" in problem_schema()["properties"]


# --- drawing -------------------------------------------------------------------------

def _independent_draw(seed, i, k, name, n):
    """The documented draw: SHA-256 of the labels, modulo the count."""
    text = "\x00".join(["symdyn-variants", str(seed), str(i), str(k), name])
    return int.from_bytes(hashlib.sha256(text.encode()).digest(), "big") % n


def test_draws_are_the_documented_hash_and_the_same_every_time():
    """Variant values follow from SHA-256 of the seed alone (no hash(), no
    generator state): recomputed independently here for PS3 problem 2, whose
    require (0.2 <= b/K <= 2) the draws are also checked against."""
    p = load_problem(EXAMPLES / "ps3/problem2.toml")
    a, b = draw_variants(p, 4, 11), draw_variants(p, 4, 11)
    assert [v.values for v in a] == [v.values for v in b]
    bs, Ks, Vs = [1, 2, 3, 4, 5], [2, 4, 6, 8, 10], [5, 10, 20]
    for v in a:
        k = v.tries - 1
        assert v.values["b"] == bs[_independent_draw(11, v.number, k, "b", 5)]
        assert v.values["K"] == Ks[_independent_draw(11, v.number, k, "K", 5)]
        assert v.values["V"] == Vs[_independent_draw(11, v.number, k, "V", 3)]
        assert 0.2 <= v.values["b"] / v.values["K"] <= 2           # tau(F_K) = b/K
    assert [v.values for v in draw_variants(p, 4, 12)] != [v.values for v in a]
    # variant 2 is the same whether 2 or 4 are drawn
    assert draw_variants(p, 2, 11)[1].values == a[1].values


def test_python_hash_seed_does_not_change_the_variants(tmp_path):
    outs = []
    for hs in ("0", "12345"):
        out = tmp_path / f"v{hs}"
        proc = _run("variants", EXAMPLES / "ps3/problem1.toml", "--count", 3, "--seed", 5,
                    "-o", out, "-q", env=_env(PYTHONHASHSEED=hs))
        assert proc.returncode == 0, proc.stderr
        data = json.loads((out / "variants.json").read_text())
        outs.append(([v["values"] for v in data["variants"]],
                     (out / "problem1-02.toml").read_text()))
    assert outs[0] == outs[1]


def _two_figures(x):
    d = Decimal(str(x)).normalize()
    return len(d.as_tuple().digits) <= 2


def test_ranges_steps_and_two_figure_draws_stay_in_bounds(tmp_path):
    text = MSD.replace('require = ["0.2 <= zeta(x_M) <= 0.7"]\n', "")
    text = text.replace("K = { min = 2, max = 9 }", "K = { min = 0.013, max = 870 }")
    p = load_problem(_write(tmp_path, text))
    vs = draw_variants(p, 30, 3)
    for v in vs:
        x = _values(v)
        assert Fraction(1) <= x["M"] <= 4 and (x["M"] - 1) / Fraction(1, 2) == \
            int((x["M"] - 1) / Fraction(1, 2))
        assert x["b"] in (1, 2, 3, 4)
        assert Fraction("0.013") <= x["K"] <= 870 and _two_figures(v.values["K"])
    # 30 variants of a large space: all different
    assert len({tuple(sorted(v.values.items())) for v in vs}) == 30


def test_require_holds_for_every_variant_by_hand(tmp_path):
    """zeta of a mass-spring-damper is b/(2 sqrt(K M)), derived by hand."""
    p = load_problem(_write(tmp_path, MSD))
    vs = draw_variants(p, 5, 2)
    for v in vs:
        x = {k: float(val) for k, val in _values(v).items()}
        zeta = x["b"] / (2 * math.sqrt(x["K"] * x["M"]))
        assert 0.2 <= zeta <= 0.7, (v.values, zeta)
        q = tomllib.loads(v.text)
        assert "variants" not in q and {k: Fraction(str(q["parameters"][k])) for k in x} == \
            _values(v)


@pytest.mark.parametrize("cond, expect", [
    ("M > 100", "'M > 100' failed 40 times"),
    ("zeta(x_M) > 5", "'zeta(x_M) > 5' failed 40 times"),
])
def test_impossible_require_says_which_condition_failed(tmp_path, cond, expect):
    text = MSD.replace('"0.2 <= zeta(x_M) <= 0.7"', f'"{cond}"')
    with pytest.raises(ProblemError, match="no variant 01 met the conditions") as exc:
        draw_variants(load_problem(_write(tmp_path, text)), 3, 1)
    assert expect in str(exc.value)


def test_figure_that_does_not_apply_is_said(tmp_path):
    text = (EXAMPLES / "ps3/problem1.toml").read_text().replace(
        '"1 <= tau(v_M) <= 5"', '"zeta(v_M) < 1"')
    with pytest.raises(ProblemError, match=r"zeta\(v_M\) does not apply"):
        draw_variants(load_problem(_write(tmp_path, text, "p1.toml")), 2, 1)


def test_failed_variants_write_nothing(tmp_path):
    text = MSD.replace('"0.2 <= zeta(x_M) <= 0.7"', '"M > 100"')
    out = tmp_path / "out"
    proc = _run("variants", _write(tmp_path, text), "--count", 2, "--seed", 1, "-o", out)
    assert proc.returncode == 1 and "failed 40 times" in proc.stderr
    assert not out.exists() or not any(out.iterdir())


# --- the variant's file ----------------------------------------------------------------

def test_variant_text_keeps_the_file_and_comments():
    text = variant_text(MSD, {"M": Fraction(5, 2), "b": 4}, comment="variant 01")
    assert text.startswith("# variant 01\n")
    assert "M = 2.5    # kg" in text and "# the values of the key" in text
    data, orig = tomllib.loads(text), tomllib.loads(MSD)
    assert "variants" not in data and data["parameters"] == {"M": 2.5, "b": 4, "K": 2, "F": 1}
    orig.pop("variants")
    orig["parameters"].update(M=2.5, b=4)
    assert data == orig


def test_variant_text_of_an_unusual_layout_is_written_afresh():
    text = 'title = "x"\nparameters = { M = 1, b = 2 }\nvariants = { M = [3] }\n' \
           '[solve]\noutputs = ["v_M"]\n'
    data = tomllib.loads(variant_text(text, {"M": Fraction(1, 3)}))
    assert data == {"title": "x", "parameters": {"M": "1/3", "b": 2}, "solve": {"outputs": ["v_M"]}}


def test_statement_template_is_filled(tmp_path):
    p = load_problem(EXAMPLES / "ps3/problem1.toml")
    v = draw_variants(p, 1, 4)[0]
    st = tomllib.loads(v.text)["statement"]
    assert f"M = {v.values['M']}" in st and "{{" not in st
    assert tomllib.loads(v.text)["title"] == f"{p.title} (variant 01)"
    assert problem_from_dict(tomllib.loads(v.text)).values["M"] == v.values["M"]


# --- rosters and the command ---------------------------------------------------------

def test_roster_assignment_is_stable_when_students_are_added():
    first = [f"s{i:03d}" for i in range(20)]
    later = first + [f"new{i}" for i in range(10)]
    a = {s: assign(9, s, 7) for s in first}
    b = {s: assign(9, s, 7) for s in reversed(later)}
    assert all(a[s] == b[s] for s in first)
    text = f"symdyn-assign\x009\x00{first[3]}"
    assert a[first[3]] == int(hashlib.sha256(text.encode()).hexdigest(), 16) % 7


def test_variants_command_with_roster(tmp_path):
    roster = tmp_path / "roster.csv"
    roster.write_text("\ufeffname,student\nAda,s1\nBob,s2\n\"Lee, C\",s3\n", encoding="utf-8")
    out = tmp_path / "out"
    proc = _run("variants", EXAMPLES / "ps3/problem1.toml", "--count", 3, "--seed", 8, "-o", out,
                "--roster", roster, "--formats", "md,json", env=_env())
    assert proc.returncode == 0, proc.stderr
    data = json.loads((out / "variants.json").read_text())
    assert data["problem"] == "problem1" and data["seed"] == 8
    assert [v["id"] for v in data["variants"]] == ["01", "02", "03"]
    for v in data["variants"]:
        assert (out / v["problem_file"]).is_file()
        assert (out / v["problem_file"].replace(".toml", ".md")).is_file()
        assert (out / v["problem_file"].replace(".toml", ".json")).is_file()
        M, b, F = (v["values"][k] for k in ("M", "b", "F"))
        ode = v["outputs"]["v_M"]["ode"]
        # M v' + b v = F, by hand, with the variant's numbers
        assert ode.replace(" ", "") == f"{M}*v_M'+{b}*v_M=F"
        assert v["outputs"]["v_M"]["key_figures"]["final"] == pytest.approx(F / b)
    rows = list(csv.DictReader(io.StringIO((out / "assignments.csv").read_text(encoding="utf-8"))))
    assert [r["student"] for r in rows] == ["s1", "s2", "s3"]
    assert all(r["variant"] == f"{assign(8, r['student'], 3) + 1:02d}" for r in rows)
    summary = (out / "variants.csv").read_text()
    assert summary.splitlines()[0].startswith("variant,problem_file,M,b,F,output,ode,zeta")
    assert "| variant | M | b | F |" in (out / "variants.md").read_text()
    student = (out / "problem1-01-student.md").read_text(encoding="utf-8")
    v = data["variants"][0]
    assert f"| $M$ | ${v['values']['M']}$ |" in student and "To find" in student
    assert v["outputs"]["v_M"]["ode"].split("=")[0].strip() not in student
    assert "Key figures" not in student


@pytest.mark.parametrize("audience, solutions, students", [("student", False, True),
                                                          ("key", True, False)])
def test_variants_audience_writes_one_kind_of_sheet(tmp_path, audience, solutions, students):
    out = tmp_path / "v"
    proc = _run("variants", EXAMPLES / "ps3/problem1.toml", "--count", 2, "--seed", 5, "-o",
                out, "-q", "--audience", audience, env=_env())
    assert proc.returncode == 0, proc.stderr
    names = {p.name for p in out.iterdir()}
    for vid in ("01", "02"):
        assert f"problem1-{vid}.toml" in names
        assert (f"problem1-{vid}.md" in names) == solutions
        assert (f"problem1-{vid}-student.md" in names) == students
    data = json.loads((out / "variants.json").read_text(encoding="utf-8"))
    assert all(bool(v["solution_files"]) == solutions and bool(v["student_files"]) == students
               for v in data["variants"])


def test_jobs_give_the_same_files(tmp_path):
    outs = []
    for jobs in (1, 2):
        out = tmp_path / f"j{jobs}"
        proc = _run("variants", EXAMPLES / "ps3/problem4.toml", "--count", 3, "--seed", 2,
                    "-o", out, "-q", "--jobs", jobs, env=_env())
        assert proc.returncode == 0, proc.stderr
        outs.append({p.name: p.read_bytes() for p in sorted(out.iterdir())})
    assert outs[0] == outs[1]


def test_a_file_without_variants_is_refused(tmp_path):
    proc = _run("variants", EXAMPLES / "domains/rc_parallel.toml", "--count", 2, "--seed", 1, "-o",
                tmp_path / "out", env=_env())
    assert proc.returncode == 1 and "has no [variants] table" in proc.stderr
    proc = _run("variants", EXAMPLES / "ps3/problem1.toml", "--count", 0, "--seed", 1, "-o",
                tmp_path / "out", env=_env())
    assert proc.returncode == 1 and "--count must be from 1" in proc.stderr
    assert not (tmp_path / "out").exists()


def test_fewer_sets_than_variants_repeat_rather_than_fail(tmp_path):
    """Two choices of M and b = 3 meeting the condition only with M = 1: the
    variants repeat the one set that is left instead of failing."""
    text = MSD.replace("M = { min = 1, max = 4, step = 0.5 }", "M = [1, 4]").replace(
        "b = [1, 2, 3, 4]", "b = [3]").replace("K = { min = 2, max = 9 }", "K = [2, 9]")
    text = text.replace('"0.2 <= zeta(x_M) <= 0.7"', '"M < 2"')
    vs = draw_variants(load_problem(_write(tmp_path, text)), 4, 1)
    assert all(v.values["M"] == 1 for v in vs)
    assert len({tuple(v.values.items()) for v in vs}) == 2      # K = 2 and K = 9
