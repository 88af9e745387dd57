"""Class grading (#15): the PS3 problems through the whole loop, variants for a
roster, a synthetic class's answers (right ones in several equivalent forms,
typical mistakes, garbage, rows that cannot be graded) graded with the
expected verdicts, and the report counting them.

Every right answer below is written by hand from the physics of the problem
(derivations in the comments), with the student's own variant's numbers."""

from __future__ import annotations

import csv
import io
import json
from fractions import Fraction
from pathlib import Path

import pytest

import symdyn.course.grade as grade_mod
from symdyn.checker.ode import check_ode, check_response
from symdyn.course.grade import ProblemFolder, Reference, grade_class, read_answers
from symdyn.course.rubric import read_rubric
from symdyn.course.variants import make_variants
from symdyn.errors import ProblemError
from symdyn.model.problem import load_problem

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
#: the issue's loop: 30 variants of each PS3 problem for a roster of 30 students
STUDENTS = [f"st{i:02d}" for i in range(1, 31)]
COUNT = 30


@pytest.fixture(scope="module")
def course(tmp_path_factory):
    base = tmp_path_factory.mktemp("course")
    roster = base / "roster.csv"
    roster.write_text("student,name\n" + "".join(f"{s},Name {s}\n" for s in STUDENTS),
                      encoding="utf-8")
    problems = base / "problems"
    for n in range(1, 5):
        make_variants(EXAMPLES / f"ps3/problem{n}.toml", problems / f"p{n}", count=COUNT,
                      seed=100 + n, roster=roster, jobs=2)
    return base, problems


def _assigned(problems, n, student):
    folder = problems / f"p{n}"
    rows = {r["student"]: r["variant"] for r in
            csv.DictReader(io.StringIO((folder / "assignments.csv").read_text(encoding="utf-8")))}
    data = json.loads((folder / "variants.json").read_text(encoding="utf-8"))
    v = next(v for v in data["variants"] if v["id"] == rows[student])
    return {k: Fraction(str(x)) for k, x in v["values"].items()}


def _c(x):
    return f"({x})"


def _class_answers(problems):
    """``[(student, problem, output, kind, answer, verdict, finding kind)]``."""
    rows = []
    for i, s in enumerate(STUDENTS):
        # P1: force F on mass M, damper b to ground: M v' + b v = F
        v = _assigned(problems, 1, s)
        M, b, F = v["M"], v["b"], v["F"]
        p1 = [f"{_c(M)}*v_M' + {_c(b)}*v_M = F",
              f"{_c(b)}*v_M + {_c(M)}*dv_M/dt = {_c(F)}",            # reordered, F written out
              f"{_c(2 * M)}*v_M' + {_c(2 * b)}*v_M = 2*F",            # both sides scaled
              "M*v_M' + b*v_M = F",                                    # in the symbols
              f"{_c(M)}*diff(v_M, t) + {_c(b)}*v_M = F"]              # a comma in the answer
        if i < 5:
            rows.append((s, "problem1", "v_M", "ode", p1[i], "right", None))
        else:
            rows.append((s, "problem1", "v_M", "ode", f"{_c(M)}*v_M' - {_c(b)}*v_M = F",
                         "wrong", "sign"))
        # its response: v = (F/b)(1 - exp(-b t/M))
        rows.append((s, "problem1", "v_M", "response",
                     f"{_c(F / b)}*(1 - exp(-{_c(b / M)}*t))", "right", None))
        # P2: V -> damper b -> spring K -> ground, one loop: V = v_b + v_K, b v_b = F_K,
        # F_K' = K v_K  =>  b v_K' + K v_K = b V',  b F_K' + K F_K = b K V
        v = _assigned(problems, 2, s)
        b, K, V = v["b"], v["K"], v["V"]
        if i % 2 == 0:
            rows.append((s, "problem2", "v_K", "ode", f"{_c(b)}*v_K' + {_c(K)}*v_K = "
                         f"{_c(b)}*V'", "right", None))
            rows.append((s, "problem2", "F_K", "ode",
                         f"F_K'/{_c(K)} + F_K/{_c(b)} = V", "right", None))   # divided by bK
        else:
            rows.append((s, "problem2", "v_K", "ode", f"{_c(b)}*v_K' + {_c(K)}*v_K = 0",
                         "wrong", "input_derivative_missing"))
            # the forcing counted twice (wrong whatever the values; b K V is right)
            rows.append((s, "problem2", "F_K", "ode", f"{_c(b)}*F_K' + {_c(K)}*F_K = "
                         f"{_c(2 * b * K)}*V", "wrong", "coefficient"))
        # the spring's velocity jumps to V (F_K(0) = 0, so v_b(0+) = 0), then decays: V e^{-Kt/b}
        rows.append((s, "problem2", "v_K", "response", f"{_c(V)}*exp(-{_c(K / b)}*t)",
                     "right", None))
        # P3: Omega -> b1 -> J (node 2), b2 to ground: J W' = b1 (Omega - W) - b2 W
        #  => J W' + (b1 + b2) W = b1 Omega;  T = b1 (Omega - W)
        #  => J T' + (b1 + b2) T = b1 b2 Omega + b1 J Omega'
        v = _assigned(problems, 3, s)
        b1, b2, J, Om = v["b1"], v["b2"], v["J"], v["Omega"]
        if i % 3 != 2:
            rows.append((s, "problem3", "Omega_J", "ode", f"{_c(J)}*Omega_J' + "
                         f"{_c(b1 + b2)}*Omega_J = {_c(b1)}*Omega", "right", None))
            rows.append((s, "problem3", "T_b1", "ode", f"{_c(J)}*T_b1' + {_c(b1 + b2)}*T_b1"
                         f" = {_c(b1 * b2)}*Omega + {_c(b1 * J)}*Omega'", "right", None))
        else:
            rows.append((s, "problem3", "Omega_J", "ode", f"{_c(J)}*Omega_J' + "
                         f"{_c(b2)}*Omega_J = {_c(b1)}*Omega", "wrong", "coefficient"))
            rows.append((s, "problem3", "T_b1", "ode", f"{_c(J)}*T_b1' + {_c(b1 + b2)}*T_b1"
                         f" = {_c(b1 * b2)}*Omega", "wrong", "input_derivative_missing"))
        # the inertia starts at rest and settles at b1 Omega/(b1 + b2), time constant J/(b1 + b2)
        rows.append((s, "problem3", "Omega_J", "response", f"{_c(b1 * Om / (b1 + b2))}*(1 - "
                     f"exp(-t/{_c(J / (b1 + b2))}))", "right", None))
        # P4: F on the bar (node 1), b1 to ground, K to node 2, b2 to ground:
        #  F = F_b1 + F_K, F_b1 = b1 v1, F_K = b2 v2, F_K' = K (v1 - v2)
        #  => b1 b2 F_K' + K (b1 + b2) F_K = K b2 F
        #  => b1 b2 F_b1' + K (b1 + b2) F_b1 = b1 b2 F' + K b1 F
        v = _assigned(problems, 4, s)
        b1, b2, K, F = v["b1"], v["b2"], v["K"], v["F"]
        rows.append((s, "problem4", "F_K", "ode", "b1*b2*F_K' + K*(b1 + b2)*F_K = K*b2*F",
                     "right", None))
        if i < 4:
            rows.append((s, "problem4", "F_b1", "ode", f"{_c(b1 * b2)}*F_b1' + "
                         f"{_c(K * (b1 + b2))}*F_b1 =\n{_c(b1 * b2)}*F' + {_c(K * b1)}*F",
                         "right", None))                          # a newline in the answer
        else:
            rows.append((s, "problem4", "F_b1", "ode", f"{_c(b1 * b2)}*F_b1' + "
                         f"{_c(K * (b1 + b2))}*F_b1 = {_c(K * b1)}*F", "wrong",
                         "input_derivative_missing"))
    # garbage and rows that cannot be graded
    s = STUDENTS[0]
    rows += [(s, "problem1", "v_M", "ode", "v_M' + * = 3", "unreadable", None),
             (s, "problem1", "v_M", "ode", "))((", "unreadable", None),
             (s, "problem1", "v_M", "ode", "", "unreadable", None),
             (s, "problem7", "v_M", "ode", "v_M' = F", "unknown_problem", None),
             (s, "problem1", "v_Q", "ode", "v_Q' = F", "unknown_output", None),
             (s, "problem1", "v_M", "ode", "v_M' + " * 400 + "v_M = F", "too_large", None),
             (s, "problem1", "v_M", "transfer", "1/(s+1)", "unknown_kind", None),
             ("nobody", "problem1", "v_M", "ode", "v_M' = F", "unknown_problem", None)]
    return rows


def _write_answers(path, rows):
    with path.open("w", encoding="utf-8-sig", newline="") as fh:     # with a BOM
        w = csv.writer(fh)
        w.writerow(["student", "problem", "output", "kind", "answer"])
        for r in rows:
            w.writerow(r[:5])


def test_ps3_class_is_graded_with_the_expected_verdicts(course):
    base, problems = course
    rows = _class_answers(problems)
    answers = base / "answers.csv"
    _write_answers(answers, rows)
    assert answers.read_bytes().startswith(b"\xef\xbb\xbf")
    assert b'"' in answers.read_bytes()              # quoted commas and newlines
    out = base / "out"
    grade_class(answers, problems, out)
    got = list(csv.DictReader(io.StringIO((out / "grades.csv").read_text(encoding="utf-8"))))
    assert len(got) == len(rows)
    for r, g in zip(rows, got):
        assert (g["student"], g["problem"], g["output"]) == r[:3]
        assert g["verdict"] == r[5], (r, g)
        if r[6]:
            assert g["findings"].split("(")[0] == r[6], (r, g)
        assert g["score"] == ("1" if r[5] == "right" else "0")
        if r[5] in ("right", "wrong"):
            # each answer was checked against the student's own variant
            v = _assigned(problems, int(r[1][-1]), r[0])
            vid = next(x["id"] for x in json.loads(
                (problems / f"p{r[1][-1]}" / "variants.json").read_text())["variants"]
                if {k: Fraction(str(y)) for k, y in x["values"].items()} == v)
            assert g["variant"] == vid
    report = json.loads((out / "report.json").read_text(encoding="utf-8"))
    by = {(p["problem"], p["output"], p["kind"]): p for p in report["problems"]}
    for key in {(r[1], r[2], r[3]) for r in rows}:
        mine = [r for r in rows if (r[1], r[2], r[3]) == key]
        p = by[key]
        assert p["answers"] == len(mine)
        for verdict in ("right", "wrong", "unreadable"):
            assert p[verdict] == sum(r[5] == verdict for r in mine), (key, verdict)
        kinds = {}
        for r in mine:
            if r[6]:
                kinds[r[6]] = kinds.get(r[6], 0) + 1
        assert {f["kind"]: f["count"] for f in p["findings"]} == kinds
        for f in p["findings"]:
            assert f["sentence"].startswith(f"{f['count']} of {len(mine)} ")
            assert f["example"]["answer"] and not any(st in json.dumps(f["example"]) for st in STUDENTS)
    md = (out / "report.md").read_text(encoding="utf-8")
    n_deriv = sum(1 for r in rows if r[1] == "problem2" and r[2] == "v_K" and r[3] == "ode")
    n_missed = sum(1 for r in rows if r[1:4] == ("problem2", "v_K", "ode")
                   and r[6] == "input_derivative_missing")
    assert n_missed == len(STUDENTS) // 2
    assert f"{n_missed} of {n_deriv} missed the input derivative in v_K" in md
    students = list(csv.DictReader(io.StringIO((out / "students.csv").read_text(encoding="utf-8"))))
    assert [s["student"] for s in students] == STUDENTS + ["nobody"]
    for s in students:
        mine = [r for r in rows if r[0] == s["student"]]
        assert int(s["right"]) == sum(r[5] == "right" for r in mine)
        assert float(s["score"]) == sum(r[5] == "right" for r in mine)


def test_every_variant_has_its_problem_file_solution_and_student_sheet(course):
    """The loop's sheets: per variant its problem file (values filled in), its
    worked solution and its student sheet, which asks and does not answer."""
    base, problems = course
    for n in range(1, 5):
        folder = problems / f"p{n}"
        data = json.loads((folder / "variants.json").read_text(encoding="utf-8"))
        assert [v["id"] for v in data["variants"]] == [f"{i:02d}" for i in range(1, COUNT + 1)]
        for v in data["variants"]:
            stem = f"problem{n}-{v['id']}"
            toml = (folder / v["problem_file"]).read_text(encoding="utf-8")
            assert v["problem_file"] == f"{stem}.toml" and "[variants]" not in toml
            p = load_problem(folder / v["problem_file"])
            assert {k: Fraction(str(x)) for k, x in v["values"].items()} == \
                {k: Fraction(str(p.values[k])) for k in v["values"]}
            key = (folder / f"{stem}.md").read_text(encoding="utf-8")
            student = (folder / f"{stem}-student.md").read_text(encoding="utf-8")
            assert "Key figures" in key and "Key figures" not in student
            assert "To find" in student and "Checks" not in student
        rows = list(csv.DictReader(io.StringIO((folder / "assignments.csv").read_text())))
        assert [r["student"] for r in rows] == STUDENTS
        assert {r["variant"] for r in rows} <= {v["id"] for v in data["variants"]}


def test_reference_is_derived_once_and_gives_the_checkers_verdicts(course, monkeypatch):
    base, problems = course
    path = problems / "p2" / "problem2-01.toml"
    p = load_problem(path)
    # the last: an ODE in F_K, not in v_K (its F_K analysis is derived once too)
    answers = ["2*v_K' + 4*v_K = 0", "v_K' = V'", "v_K + v_K' = V", "3*exp(-t)",
               "2*F_K' + 4*F_K = 8*V"]
    calls = []
    real = grade_mod.analyze
    monkeypatch.setattr(grade_mod, "analyze", lambda *a, **k: calls.append(k) or real(*a, **k))
    ref = Reference(path)
    for text in answers * 3:
        kind = "response" if "exp" in text else "ode"
        mine = ref.check(kind, "v_K", text)
        theirs = (check_response if kind == "response" else check_ode)(p, "v_K", text)
        assert mine.as_dict() == theirs.as_dict()
    assert calls == [{"outputs": ["v_K"]}, {"outputs": ["F_K"]}]
    assert ref.check("ode", "v_K", answers[-1]).findings[0].kind == "wrong_output"


def test_assigned_variant_wins_over_the_named_one(course):
    base, problems = course
    folder = ProblemFolder(problems)
    mine = folder.sets["problem1"].assignments[STUDENTS[0]]
    other = next(i for i in folder.sets["problem1"].files if i != mine)
    path, stem, vid, note = folder.resolve(STUDENTS[0], f"problem1-{other}")
    assert (stem, vid) == ("problem1", mine) and "assigned variant" in note
    path, stem, vid, note = folder.resolve("visitor", f"problem1-{other}")
    assert vid == other and path.name == f"problem1-{other}.toml"


def test_plain_problem_files_and_jobs(tmp_path):
    problems = tmp_path / "problems"
    problems.mkdir()
    for n in (1, 2):
        (problems / f"problem{n}.toml").write_text(
            (EXAMPLES / f"ps3/problem{n}.toml").read_text(encoding="utf-8"), encoding="utf-8")
    rows = [("a", "problem1", "v_M", "ode", "5*v_M' + 2*v_M = F", "right", None),
            ("a", "problem2", "v_K", "ode", "2*v_K' + 4*v_K = 2*V'", "right", None),
            ("b", "problem2", "v_K", "ode", "2*v_K' - 4*v_K = 2*V'", "wrong", "sign")]
    answers = tmp_path / "answers.csv"
    _write_answers(answers, rows)
    for jobs in (1, 2):
        grade_class(answers, problems, tmp_path / f"out{jobs}", jobs=jobs)
    one, two = ((tmp_path / f"out{j}" / "grades.csv").read_text() for j in (1, 2))
    assert one == two
    assert [r["verdict"] for r in csv.DictReader(one.splitlines())] == ["right", "right", "wrong"]


@pytest.mark.parametrize("text, line, what", [
    ('student,problem,output,kind,answer\na,p,v,ode,"x = 1\n', 2, "malformed CSV"),
    ('student,problem,output,kind,answer\na,p,v,ode,x\nb,p,v,ode,"x" y\n', 3, "malformed CSV"),
    ('student,problem,output,kind,answer\na,p,v,ode,x,1 = 2\n', 2, "malformed CSV: 6 fields"),
    ('student,problem,output,answer\na,p,v,x\n', 1, "the header has no column kind"),
])
def test_malformed_answers_file_names_the_line(tmp_path, text, line, what):
    path = tmp_path / "answers.csv"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ProblemError, match=f"answers.csv:{line}: {what}"):
        read_answers(path)


def test_quoted_fields_and_bom_are_read(tmp_path):
    path = tmp_path / "a.csv"
    path.write_bytes('\ufeffStudent , problem,output,kind,answer,notes\n'
                     's1,p,v_M,ode,"diff(v_M, t) = F\n+ 0",x\n'.encode("utf-8"))
    (a,) = read_answers(path)
    assert (a.line, a.student, a.answer) == (2, "s1", "diff(v_M, t) = F\n+ 0")


def test_rubric_gives_partial_credit(tmp_path):
    rubric = tmp_path / "rubric.toml"
    rubric.write_text("points = 2\n[deduct]\nsign = 0.5\ncoefficient = 1\n", encoding="utf-8")
    problems = tmp_path / "problems"
    problems.mkdir()
    (problems / "problem1.toml").write_text(
        (EXAMPLES / "ps3/problem1.toml").read_text(encoding="utf-8"), encoding="utf-8")
    rows = [("a", "problem1", "v_M", "ode", "5*v_M' + 2*v_M = F", "right", None),
            ("b", "problem1", "v_M", "ode", "5*v_M' - 2*v_M = F", "wrong", "sign"),
            ("c", "problem1", "v_M", "ode", "-5*v_M' + 3*v_M = F", "wrong", None),
            ("d", "problem1", "v_M", "ode", "5*v_M'' + 2*v_M' = F'", "wrong", "order"),
            ("e", "problem1", "v_M", "ode", "(((", "unreadable", None)]
    answers = tmp_path / "answers.csv"
    _write_answers(answers, rows)
    grade_class(answers, problems, tmp_path / "out", rubric=rubric)
    got = list(csv.DictReader(io.StringIO((tmp_path / "out" / "grades.csv").read_text(encoding="utf-8"))))
    kinds = [g["findings"] for g in got]
    # the sign: 2 - 0.5; "-5 v' + 3 v": scaled by -1, a sign and a coefficient: 2 - 0.5 - 1;
    # a differentiated ODE: "order" is not in the table, everything off
    assert [g["score"] for g in got] == ["2", "1.5", "0.5", "0", "0"], kinds


@pytest.mark.parametrize("text, what", [
    ("point = 1\n", "unknown key 'point'"),
    ("[deduct]\nsigns = 1\n", "deduct.signs: 'signs' is no finding kind"),
    ("points = -1\n", "key points"),
])
def test_bad_rubric_is_named(tmp_path, text, what):
    path = tmp_path / "r.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ProblemError, match="r.toml") as exc:
        read_rubric(path)
    assert what in str(exc.value)


def test_grade_command(course, tmp_path):
    import subprocess
    import sys
    base, problems = course
    answers = tmp_path / "answers.csv"
    s = STUDENTS[0]
    _write_answers(answers, [(s, "problem1", "v_M", "ode", "M*v_M' + b*v_M = F")])
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-P", "-m", "symdyn", "grade", str(answers),
                           "--problems", str(problems), "--assignments",
                           str(problems / "p1" / "assignments.csv"), "-o", str(out)],
                          capture_output=True, text=True, cwd=ROOT,
                          env={**__import__("os").environ, "PYTHONPATH": str(ROOT)})
    assert proc.returncode == 0, proc.stderr
    assert "graded 1 answers (1 right)" in proc.stderr
    assert {p.name for p in out.iterdir()} == {"grades.csv", "students.csv", "report.md",
                                               "report.html", "report.json"}
    bad = tmp_path / "bad.csv"
    bad.write_text('student,problem,output,kind,answer\na,b,c,ode,"x\n', encoding="utf-8")
    proc = subprocess.run([sys.executable, "-P", "-m", "symdyn", "grade", str(bad),
                           "--problems", str(problems), "-o", str(tmp_path / "out2")],
                          capture_output=True, text=True, cwd=ROOT,
                          env={**__import__("os").environ, "PYTHONPATH": str(ROOT)})
    assert proc.returncode == 1 and "bad.csv:2: malformed CSV" in proc.stderr
    assert not (tmp_path / "out2").exists()


def test_a_rubric_that_is_a_fifo_is_refused_not_waited_on(tmp_path):
    """A FIFO named as the rubric would block a plain read for ever."""
    import os

    from symdyn.course.rubric import read_rubric
    from symdyn.errors import ProblemError
    fifo = tmp_path / "rubric.toml"
    os.mkfifo(fifo)
    with pytest.raises(ProblemError, match="not a regular file"):
        read_rubric(fifo)
