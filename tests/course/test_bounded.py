"""Each answer of a class is checked within its own time and memory
(symdyn/course/bounded.py): one answer built to hang and one built to eat
memory are stopped at their bounds and reported so (verdict ``unreadable``, a
finding naming the bound), and every other answer is graded as it would be
alone. The slow and the greedy answer are made so by the test: the checker is
patched to hang, or to allocate without end, on those two rows only (the
bounds are what is tested, not how slow some answer is)."""

from __future__ import annotations

import time
from pathlib import Path

import pytest

import symdyn.course.bounded as bounded_mod
import symdyn.course.grade as grade_mod
from symdyn.course.grade import Answer, ProblemFolder, grade_rows

ROOT = Path(__file__).resolve().parents[2]
PS3 = ROOT / "examples" / "ps3"

# problem1: M = 5, b = 2, F = 10 step: M v' + b v = F, v = 5 (1 - exp(-2 t / 5))
RIGHT_ODE = "5*v_M' + 2*v_M = F"
RIGHT_RESPONSE = "5*(1 - exp(-2*t/5))"
WRONG_ODE = "5*v_M' + v_M = F"
HANG = "v_M' = 1234567"          # the patched checker hangs on this answer
GREEDY = "v_M' = 7654321"        # ... and allocates without end on this one


@pytest.fixture
def patched(monkeypatch):
    real = grade_mod.Reference.check

    def check(self, kind, output, text):
        if text == HANG:
            time.sleep(3600)
        if text == GREEDY:
            hoard = []
            while True:
                hoard.append(bytearray(64 << 20))
        return real(self, kind, output, text)

    monkeypatch.setattr(grade_mod.Reference, "check", check)
    monkeypatch.setattr(bounded_mod, "ANSWER_SECONDS", 3.0)
    monkeypatch.setattr(bounded_mod, "ANSWER_MEMORY", 256 << 20)


def answers():
    rows = [("a", "ode", RIGHT_ODE), ("b", "ode", HANG), ("c", "response", RIGHT_RESPONSE),
            ("d", "ode", GREEDY), ("e", "ode", WRONG_ODE), ("f", "ode", RIGHT_ODE)]
    return [Answer(i + 2, st, "problem1", "v_M", kind, text)
            for i, (st, kind, text) in enumerate(rows)]


def test_one_slow_and_one_greedy_answer_are_stopped_and_the_rest_graded(patched):
    start = time.monotonic()
    grades = grade_rows(answers(), ProblemFolder(PS3))
    took = time.monotonic() - start
    verdicts = [g.verdict for g in grades]
    assert verdicts == ["right", "unreadable", "right", "unreadable", "wrong", "right"], \
        [(g.verdict, g.message) for g in grades]
    slow, greedy = grades[1], grades[3]
    assert [f.kind for f in slow.findings] == ["over_time_bound"]
    assert "longer than 3 s" in slow.message and "time bound per answer" in slow.message
    assert [f.kind for f in greedy.findings] == ["over_memory_bound"]
    assert "more than 256 MB" in greedy.message and "memory bound per answer" in greedy.message
    assert grades[4].findings and grades[4].findings[0].kind == "coefficient"
    # the hanging answer cost its bound, not an hour; the rest were not slowed past it
    assert took < 30, took


def test_a_bounded_answer_checked_after_a_stopped_one_reuses_nothing_broken(patched):
    """The child that hung is replaced: the answers after it are checked by a
    fresh child with the same verdicts as in a class without the slow one."""
    rows = answers()
    alone = grade_rows([rows[0], rows[2], rows[4]], ProblemFolder(PS3))
    mixed = grade_rows(rows, ProblemFolder(PS3))
    assert [(g.verdict, [f.kind for f in g.findings]) for g in alone] == \
        [(g.verdict, [f.kind for f in g.findings]) for g in (mixed[0], mixed[2], mixed[4])]


def test_the_bounds_are_given_per_run(patched):
    """``grade --answer-seconds S --answer-memory MB`` (grade_rows' ``bounds``)
    override the defaults for that run."""
    rows = answers()[:2]
    grades = grade_rows(rows, ProblemFolder(PS3), bounds=(1.5, 200 << 20))
    assert [g.verdict for g in grades] == ["right", "unreadable"]
    assert "longer than 1.5 s" in grades[1].message


@pytest.mark.parametrize("flag, value, why", [
    ("--answer-seconds", "0", "--answer-seconds must be positive"),
    ("--answer-seconds", "inf", "--answer-seconds must be positive"),
    ("--answer-memory", "0", "--answer-memory must be at least 1"),
])
def test_bad_bounds_are_refused(flag, value, why, tmp_path, capsys):
    from symdyn import cli
    code = cli.main(["grade", str(ROOT / "examples" / "course" / "answers.csv"), "--problems",
                     str(PS3), "-o", str(tmp_path / "g"), flag, value])
    assert code == 2
    assert why in capsys.readouterr().err
    assert not (tmp_path / "g").exists()
