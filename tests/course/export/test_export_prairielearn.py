"""symdyn export --to prairielearn: info.json against PrairieLearn's own schema,
question.html's elements, and server.py run the way PrairieLearn runs it.

The schema is a copy of PrairieLearn's ``infoQuestion.json``
(github.com/PrairieLearn/PrairieLearn, apps/prairielearn/src/schemas/schemas/
infoQuestion.json at commit 88fb8556a7a1768e2082736be9095241b11238d7), saved as
tests/course/export/data/prairielearn-infoQuestion.schema.json.

PrairieLearn's python worker (apps/prairielearn/python/zygote.py) changes to the
question's folder, puts the course's serverFilesCourse on sys.path, executes
server.py and calls ``generate(data)`` then, for a submission, ``grade(data)``
with ``data`` holding params, correct_answers, submitted_answers,
partial_scores, score, feedback and variant_seed; the driver below does the same
in a fresh interpreter that sees only the exported copy of symdyn.
"""

from __future__ import annotations

import ast
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import jsonschema
import pytest
import sympy as sp

from conftest import parse
from export_helpers import (ATTACK, COUNT, close, course, exported,  # noqa: F401 (fixtures)
                            solve_json, values_of)

SCHEMA = Path(__file__).parent / "data" / "prairielearn-infoQuestion.schema.json"

DRIVER = r'''
import json, os, sys
qdir, course, cases = sys.argv[1], sys.argv[2], json.loads(sys.argv[3])
sys.path.insert(0, os.path.join(course, "serverFilesCourse"))
sys.path.insert(0, qdir)
os.chdir(qdir)
mod = {"__file__": os.path.join(qdir, "server.py")}
exec(compile(open("server.py").read(), "server.py", "exec"), mod)
out = []
for seed, answers in cases:
    data = {"params": {}, "correct_answers": {}, "submitted_answers": {}, "format_errors": {},
            "partial_scores": {}, "score": 0, "feedback": {}, "variant_seed": seed,
            "options": {}, "raw_submitted_answers": {}}
    mod["generate"](data)
    first = json.loads(json.dumps(data["params"]))
    again = {"params": {}, "correct_answers": {}, "variant_seed": seed}
    mod["generate"](again)
    data["submitted_answers"] = answers if answers is not None else dict(data["correct_answers"])
    mod["grade"](data)
    import symdyn
    out.append({"data": data, "same": again["params"] == first,
                "symdyn": os.path.dirname(symdyn.__file__)})
print(json.dumps(out))
'''


def _questions(root):
    return sorted((root / "questions" / "symdyn").iterdir())


def test_info_json_is_valid_against_prairielearns_schema(exported):
    if not SCHEMA.is_file():        # the repository holds it; the sdist does not (AGPL-3.0)
        pytest.skip("PrairieLearn's schema of info.json is not in this copy (see data/SOURCE.txt)")
    schema = json.loads(SCHEMA.read_text(encoding="utf-8"))
    validator = jsonschema.Draft7Validator(schema, format_checker=jsonschema.FormatChecker())
    dirs = _questions(exported("prairielearn"))
    assert [d.name for d in dirs] == ["hostile", "problem1"]
    uuids = set()
    for d in dirs:
        info = json.loads((d / "info.json").read_text(encoding="utf-8"))
        validator.validate(info)
        assert info["type"] == "v3" and info["partialCredit"] is True
        uuids.add(info["uuid"])
    assert len(uuids) == 2
    hostile = json.loads((dirs[0] / "info.json").read_text(encoding="utf-8"))
    assert hostile["title"] == "Hostile " + ATTACK           # JSON keeps it exactly, as data


def test_question_html_has_one_input_per_answer_and_the_figure(exported):
    d = exported("prairielearn") / "questions" / "symdyn" / "problem1"
    html = (d / "question.html").read_text(encoding="utf-8")
    names = re.findall(r'<pl-string-input answers-name="([^"]+)"', html)
    assert names == ["ode_v_M", "response_v_M", "tf_v_M_F"]
    assert "{{{params.statement}}}" in html
    assert 'file-name="system.svg"' in html
    assert (d / "clientFilesQuestion" / "system.svg").read_text().lstrip().startswith("<svg")
    for n in names:
        assert f"{{{{feedback.{n}}}}}" in html


def _run(root, name, cases):
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    qdir = root / "questions" / "symdyn" / name
    p = subprocess.run([sys.executable, "-c", DRIVER, str(qdir), str(root), json.dumps(cases)],
                       capture_output=True, text=True, env=env, timeout=300, cwd="/")
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout)


def _hand(values):
    """Problem 1 by hand: M v' + b v = F, v = F/b (1 - exp(-b t / M)), V/F = 1/(M s + b)."""
    m, b, f = values["M"], values["b"], values["F"]
    return {"ode_v_M": f"{m}*v_M' + {b}*v_M = F",
            "response_v_M": f"{f}/{b}*(1 - exp(-{b}*t/{m}))",
            "tf_v_M_F": f"V_M(s)/F(s) = 1/({m}*s + {b})"}


def test_generate_and_grade_as_prairielearn_calls_them(exported):
    root = exported("prairielearn")
    seeds = [1, 2, 3, 4, 5, 6]
    right = _run(root, "problem1", [[s, None] for s in seeds])
    variants = {r["data"]["params"]["variant"] for r in right}
    assert variants <= {f"{i:02d}" for i in range(1, COUNT + 1)} and len(variants) > 1
    for r in right:
        data = r["data"]
        assert r["same"]                                   # the same seed, the same variant
        assert Path(r["symdyn"]).parent == root / "serverFilesCourse"    # the shipped copy
        assert data["score"] == 1.0
        assert set(data["partial_scores"]) == {"ode_v_M", "response_v_M", "tf_v_M_F"}
        assert all(p["score"] == 1.0 for p in data["partial_scores"].values())
    # the hand-written answers, at each variant's values
    r0 = right[0]["data"]
    values = r0["params"]["values"]
    hand = _hand(values)
    m, b = values["M"], values["b"]
    wrong = dict(hand, ode_v_M=f"{m}*v_M' - {b}*v_M = F")             # a sign
    unreadable = dict(hand, tf_v_M_F="G(s) = ((", response_v_M="")
    got = _run(root, "problem1", [[1, hand], [1, wrong], [1, unreadable]])
    ok, bad, junk = (g["data"] for g in got)
    assert ok["score"] == 1.0
    assert 0 < bad["partial_scores"]["ode_v_M"]["score"] < 1           # partial credit
    assert "sign" in bad["feedback"]["ode_v_M"]
    assert bad["partial_scores"]["ode_v_M"]["feedback"] == bad["feedback"]["ode_v_M"]
    assert bad["score"] == (bad["partial_scores"]["ode_v_M"]["score"] + 2) / 3
    assert junk["partial_scores"]["tf_v_M_F"]["score"] == 0
    assert "cannot be read" in junk["feedback"]["tf_v_M_F"]
    assert junk["partial_scores"]["response_v_M"]["score"] == 0
    assert junk["score"] == 1 / 3


def test_the_statement_stays_text(exported):
    root = exported("prairielearn")
    got = _run(root, "hostile", [[1, None]])[0]["data"]
    html = got["params"]["statement"]
    assert "<script" not in html and "<b>" not in html and "{1:" not in html
    assert "&lt;script&gt;" in html
    maths = re.findall(r"\\\((.*?)\\\)", html)
    # the formulas are those the sheet's printer made of what parses ($y$ inside $$y$$);
    # the attack's "$...$" and "\(x\)" show as typed
    assert maths and set(maths) <= {"y", "M = 5"}
    assert "\\(x" not in html and "\\input" not in html
    assert got["score"] == 1.0


def _table(server_py):
    """The QUESTION table of a server.py, read without running it."""
    tree = ast.parse(server_py)
    node = next(n for n in tree.body if isinstance(n, ast.Assign)
                and getattr(n.targets[0], "id", "") == "QUESTION")
    return json.loads(ast.literal_eval(node.value.args[0]))


def _side(text):
    """A side of an ODE in primes as sympy, y^(k) as the symbol y_d<k>."""
    return parse(re.sub(r"([A-Za-z]\w*)('+)", lambda m: f"{m.group(1)}_d{len(m.group(2))}",
                        text))


def test_every_answer_is_solve_jsons(exported, tmp_path):
    """Each variant's right answers (shown by PrairieLearn, the checker's
    reference) against ``symdyn solve --format json`` of its problem file."""
    root = exported("prairielearn")
    for name in ("problem1", "hostile"):
        table = _table((root / "questions" / "symdyn" / name / "server.py").read_text())
        for v in table["variants"]:
            result = solve_json(v["text"], tmp_path, v["file"])
            at = {sp.Symbol(k): sp.nsimplify(x) for k, x in values_of(v["text"]).items()}
            o = result["outputs"][0]
            lhs = [parse(c).xreplace(at) for c in o["ode"]["lhs"]]
            rhs = [parse(c).xreplace(at) for c in o["ode"]["rhs"]["F"]]
            left, right = v["correct"]["ode_v_M"].split("=")
            mine_l, mine_r = _side(left), _side(right)
            sym = [sp.Symbol("v_M")] + [sp.Symbol(f"v_M_d{k}") for k in range(1, len(lhs))]
            usym = [sp.Symbol("F")] + [sp.Symbol(f"F_d{k}") for k in range(1, len(rhs))]
            scale = sp.expand(mine_l).coeff(sym[-1]) / lhs[-1]
            for s, c in zip(sym, lhs):
                assert sp.simplify(sp.expand(mine_l).coeff(s) - scale * c) == 0
            for s, c in zip(usym, rhs):
                assert sp.simplify(sp.expand(mine_r).coeff(s) - scale * c) == 0
            mine = parse(v["correct"]["response_v_M"].split("=", 1)[1])
            theirs = parse(o["response"])
            for t in (0.1, 0.7, 2.0, 5.0):
                assert close(float(mine.subs("t", t)), float(theirs.subs("t", t)), 1e-9)
            tf = o["transfer_functions"][0]
            g = parse(v["correct"]["tf_v_M_F"].split("=", 1)[1])
            num = sum(parse(c).xreplace(at) * sp.Symbol("s") ** k
                      for k, c in enumerate(tf["numerator"]))
            den = sum(parse(c).xreplace(at) * sp.Symbol("s") ** k
                      for k, c in enumerate(tf["denominator"]))
            for s in (0.5, 1.5, 3.0):
                assert close(float(g.subs("s", s)), float((num / den).subs("s", s)), 1e-9)
