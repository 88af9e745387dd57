"""symdyn export --to gradescope: the autograder zip, and one run of its
run_autograder on a sample submission, results.json checked field by field
against Gradescope's documented format.

The format (https://gradescope-autograders.readthedocs.io/en/latest/specs/,
"Output format"): top level ``score`` (number; optional when every test has
one), ``execution_time`` (seconds), ``output``, ``output_format``,
``test_output_format``, ``test_name_format``, ``visibility``,
``stdout_visibility``, ``extra_data``, ``tests``, ``leaderboard``; each test
``score``, ``max_score``, ``status`` ("passed" or "failed"), ``name``,
``name_format``, ``number`` (a string such as "1.1"), ``output``,
``output_format``, ``tags``, ``visibility``, ``extra_data``. Visibility is one
of hidden, after_due_date, after_published, visible; a format one of text,
simple_format, html, md, ansi.
"""

from __future__ import annotations

import json
import os
import stat
import subprocess
import zipfile

from export_helpers import COUNT, SEED, course, exported  # noqa: F401 (fixtures)
from symdyn.course.roster import assign

VISIBILITY = {"hidden", "after_due_date", "after_published", "visible"}
FORMATS = {"text", "simple_format", "html", "md", "ansi"}
NUMBER = (int, float)
TOP = {"score": NUMBER, "execution_time": NUMBER, "output": str, "output_format": str,
       "test_output_format": str, "test_name_format": str, "visibility": str,
       "stdout_visibility": str, "extra_data": dict, "tests": list, "leaderboard": list}
TEST = {"score": NUMBER, "max_score": NUMBER, "status": str, "name": str, "name_format": str,
        "number": str, "output": str, "output_format": str, "tags": list, "visibility": str,
        "extra_data": dict}


def _check_format(results):
    assert set(results) <= set(TOP), set(results) - set(TOP)
    for k, v in results.items():
        assert isinstance(v, TOP[k]) and not isinstance(v, bool), k
    for k in ("visibility", "stdout_visibility"):
        assert results.get(k, "visible") in VISIBILITY
    for k in ("output_format", "test_output_format", "test_name_format"):
        assert results.get(k, "text") in FORMATS
    assert "score" in results or all("score" in t for t in results["tests"])
    for t in results["tests"]:
        assert set(t) <= set(TEST), set(t) - set(TEST)
        for k, v in t.items():
            assert isinstance(v, TEST[k]) and not isinstance(v, bool), k
        assert t.get("status", "passed") in {"passed", "failed"}
        assert t.get("visibility", "visible") in VISIBILITY
        assert t.get("output_format", "text") in FORMATS
        assert 0 <= t["score"] <= t["max_score"]


def _unzip(root, tmp_path):
    src = tmp_path / "source"
    with zipfile.ZipFile(root / "autograder.zip") as z:
        names = z.namelist()
        modes = {i.filename: i.external_attr >> 16 for i in z.infolist()}
        z.extractall(src)
    for name in ("setup.sh", "run_autograder"):          # at the zip's root, executable
        assert name in names and modes[name] & stat.S_IXUSR
        (src / name).chmod(0o755)
    return src


def test_the_zip_has_gradescopes_two_files_and_installs_symdyn(exported, tmp_path):
    src = _unzip(exported("gradescope"), tmp_path)
    setup = (src / "setup.sh").read_text()
    assert setup.startswith("#!/usr/bin/env bash") and "pip install ./symdyn-src" in setup
    assert (src / "run_autograder").read_text().startswith("#!")
    assert (src / "symdyn-src" / "pyproject.toml").is_file()
    assert (src / "symdyn-src" / "symdyn" / "checker" / "ode.py").is_file()
    template = (exported("gradescope") / "answers-template.csv").read_text().splitlines()
    assert template[0] == "problem,output,kind,answer"
    assert "problem1,v_M,ode," in template


def test_run_autograder_grades_a_submission(exported, tmp_path):
    src = _unzip(exported("gradescope"), tmp_path)
    key = json.loads((src / "key.json").read_text(encoding="utf-8"))
    p1 = next(p for p in key["problems"] if p["stem"] == "problem1")
    email = "student@example.edu"
    variant = p1["variants"][assign(SEED, email, COUNT)]
    values = {line.split("=")[0].strip(): line.split("=")[1].strip()
              for line in variant["text"].split("[parameters]")[1].split("[")[0].splitlines()
              if "=" in line}
    m, b, f = values["M"], values["b"], values["F"]
    sub = tmp_path / "submission"
    sub.mkdir()
    (sub / "answers.csv").write_text(
        "problem,output,kind,answer\n"
        f"problem1,v_M,ode,{m}*v_M' + {b}*v_M = F\n"                     # right, by hand
        f"problem1,v_M,response,{f}/{b}*(1 - exp(-t))\n"                # wrong exponential
        "problem1,v_M,transfer_function,\"G(s) = ((\"\n", encoding="utf-8")   # unreadable
    meta = tmp_path / "submission_metadata.json"
    meta.write_text(json.dumps({"users": [{"email": email, "name": "S", "id": 1}]}))
    results = tmp_path / "results" / "results.json"
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env.update(PYTHONPATH=str(src / "symdyn-src"), SYMDYN_AUTOGRADER_SOURCE=str(src),
               SYMDYN_AUTOGRADER_SUBMISSION=str(sub), SYMDYN_AUTOGRADER_METADATA=str(meta),
               SYMDYN_AUTOGRADER_RESULTS=str(results))
    p = subprocess.run([str(src / "run_autograder")], env=env, capture_output=True, text=True,
                       timeout=300, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    got = json.loads(results.read_text(encoding="utf-8"))
    _check_format(got)
    tests = {t["name"]: t for t in got["tests"]}
    title = p1["title"]
    assert tests[f"{title}: the ODE of v_M"]["score"] == 1
    assert tests[f"{title}: the ODE of v_M"]["status"] == "passed"
    resp = tests[f"{title}: the response v_M(t)"]
    assert 0 < resp["score"] < 1 and "exponentials" in resp["output"]
    tf = tests[f"{title}: the transfer function of v_M from F"]
    assert tf["score"] == 0 and "cannot be read" in tf["output"]
    hostile = [t for t in got["tests"] if t["name"].startswith("Hostile")]
    assert hostile and all("no answer" in t["output"] for t in hostile)
    assert got["score"] == sum(t["score"] for t in got["tests"])
    assert got["execution_time"] >= 1


def test_a_submission_without_answers_gets_a_message(exported, tmp_path):
    src = _unzip(exported("gradescope"), tmp_path)
    from symdyn.course.export.autograder import grade_submission
    results = grade_submission({"source": src, "submission": tmp_path / "none",
                                "metadata": tmp_path / "none.json",
                                "results": tmp_path / "r" / "results.json"})
    _check_format(results)
    assert "cannot read answers.csv" in results["output"]
    assert results["score"] == 0
