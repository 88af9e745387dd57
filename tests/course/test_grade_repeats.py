"""A class hands in the same few answers many times: ``grade`` checks each
distinct answer (kind, output, text) once per problem file, and every row's
verdict, findings and message are those of checking that row alone, from a
problem read afresh."""

from __future__ import annotations

import shutil
from pathlib import Path

import symdyn.course.grade as grade_mod
from symdyn.course.grade import ProblemFolder, Reference, check_answer, grade_rows, read_answers

EX = Path(__file__).resolve().parents[2] / "examples"
FORMS = ["5*v_M' + 2*v_M = 10", "v_M' + 0.4*v_M = 2", "M*v_M' + b*v_M = F",
         "5*v_M' - 2*v_M = 10", "5*v_M' + 2*v_M = 0", "5*v_M'' = (", "",
         "5*v_M' + 2*v_M = 10 "]


def test_repeated_answers_get_the_verdicts_of_their_own_check(tmp_path, monkeypatch):
    problems = tmp_path / "problems"
    problems.mkdir()
    shutil.copy(EX / "ps3" / "problem1.toml", problems)
    rows = ["student,problem,output,kind,answer"]
    for s in range(6):
        for f in FORMS:
            rows.append(f's{s},problem1,v_M,ode,"{f}"')
        rows.append(f's{s},problem1,v_M,response,"2*(1 - exp(-2*t/5))*5"')
    (tmp_path / "answers.csv").write_text("\n".join(rows) + "\n")
    answers = read_answers(tmp_path / "answers.csv")
    log = tmp_path / "checked.txt"          # the checks run in a child process
    real = grade_mod.check_answer

    def logged(ref, a):
        with log.open("a") as fh:
            fh.write(repr(a.answer) + "\n")
        return real(ref, a)
    monkeypatch.setattr(grade_mod, "check_answer", logged)
    grades = grade_rows(answers, ProblemFolder(problems))
    checked = log.read_text().splitlines()
    assert sorted(checked) == sorted(map(repr, set(FORMS) | {"2*(1 - exp(-2*t/5))*5"}))
    monkeypatch.undo()
    for a, g in zip(answers, grades):
        verdict, findings, message = check_answer(Reference(problems / "problem1.toml"), a)
        assert (g.verdict, g.message) == (verdict, message), a.answer
        assert [(f.kind, f.message) for f in g.findings] == \
            [(f.kind, f.message) for f in findings], a.answer
    assert {g.verdict for g in grades} >= {"right", "wrong", "unreadable"}
