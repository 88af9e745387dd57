"""Property tests of the command line on drawn input (issue 34; the
strategies are tests/strategies.py). Whatever the file or the answer:

* a drawn valid network solves (exit 0, a JSON with every output asked for);
* a drawn broken problem file is refused with exit 1, one line per fault
  naming the file and the element or key that is wrong, no traceback, no
  "internal error", and no output file;
* a drawn answer to ``check`` ends with exit 0, 1 or 2 and never a traceback;
* ``grade`` of a drawn class grades every row with a known verdict, each
  answer within its bound.

Every example also runs under a watchdog alarm of :data:`BOUND` seconds:
a run past it fails the test as a hang (the bound is the budgets' room on a
loaded machine, not a timing). The examples are few and derandomized to keep
the suite fast; ``pytest --hypothesis-profile long`` draws many more.
"""

from __future__ import annotations

import contextlib
import io
import json
import signal
from datetime import timedelta
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, note, settings
from hypothesis import strategies as st

from strategies import answers, examples, hostile_problems, valid_problems
from symdyn import cli
from symdyn.course.grade import VERDICTS, Answer, ProblemFolder, grade_rows

ROOT = Path(__file__).resolve().parents[2]
PROBLEM1 = ROOT / "examples" / "ps3" / "problem1.toml"
#: Seconds one example may take before it counts as a hang.
BOUND = 60


def _settings(n):
    return settings(max_examples=examples(n), deadline=timedelta(seconds=BOUND),
                    derandomize=True, database=None, print_blob=True,
                    suppress_health_check=[HealthCheck.too_slow,
                                           HealthCheck.function_scoped_fixture,
                                           HealthCheck.filter_too_much])


class Hang(BaseException):
    pass


@contextlib.contextmanager
def watchdog(seconds=BOUND):
    def alarm(signum, frame):
        raise Hang(f"still running after {seconds} s")
    old = signal.signal(signal.SIGALRM, alarm)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def run(argv):
    """``symdyn ARGV`` in this process: (exit code, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with watchdog(), contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = cli.main([str(a) for a in argv])
    return code, out.getvalue(), err.getvalue()


def _no_crash(stderr):
    assert "Traceback" not in stderr, stderr
    assert "internal error" not in stderr, stderr


@given(drawn=valid_problems())
@_settings(8)
def test_a_drawn_network_solves(drawn, tmp_path_factory):
    folder = tmp_path_factory.mktemp("valid")
    note(drawn.text)
    src, out = folder / "drawn.toml", folder / "drawn.json"
    src.write_text(drawn.text)
    code, _, stderr = run(["solve", src, "--format", "json", "-o", out, "-q"])
    _no_crash(stderr)
    assert code == 0, stderr
    text = out.read_text()
    for name in drawn.outputs:
        assert f'"{name}"' in text, name
    json.loads(text)


@given(drawn=hostile_problems())
@_settings(30)
def test_a_broken_problem_is_refused_naming_the_file_and_the_key(drawn, tmp_path_factory):
    folder = tmp_path_factory.mktemp("hostile")
    note(f"{drawn.what}\n{drawn.text}")
    src, out = folder / "broken.toml", folder / "broken.md"
    src.write_text(drawn.text, encoding="utf-8")
    code, stdout, stderr = run(["solve", src, "-o", out])
    _no_crash(stderr)
    if code == 0:                       # only a cut file can still be a valid one
        assert drawn.what == "broken TOML", (drawn.what, stderr)
        return
    assert code == 1, stderr
    assert not out.exists()
    lines = stderr.strip().splitlines()
    assert lines and lines[0].startswith("symdyn: "), stderr
    assert "broken.toml" in stderr, stderr
    if drawn.where:
        assert any(w.strip() in stderr for w in drawn.where if w.strip()), \
            (drawn.what, drawn.where, stderr)


@given(answer=answers())
@_settings(30)
def test_a_drawn_answer_to_check_gets_a_verdict_or_a_refusal(answer):
    kind, text = answer
    note(repr(text))
    code, stdout, stderr = run(["check", PROBLEM1, "--output", "v_M", f"--{kind}", text])
    _no_crash(stderr)
    assert code in (0, 1, 2), (code, stderr)
    if code == 2:
        assert stderr.startswith("symdyn: "), stderr
    else:
        assert stdout.strip(), stderr


@given(rows=st.lists(answers(), min_size=1, max_size=8))
@_settings(6)
def test_grade_gives_every_drawn_answer_a_verdict_within_its_bound(rows):
    note(repr(rows))
    class_ = [Answer(i + 2, f"s{i}", "problem1", "v_M", kind, text)
              for i, (kind, text) in enumerate(rows)]
    with watchdog():
        grades = grade_rows(class_, ProblemFolder(PROBLEM1.parent), bounds=(20.0, 512 << 20))
    assert len(grades) == len(rows)
    for g, (kind, text) in zip(grades, rows):
        assert g.verdict in VERDICTS, g.verdict
        assert "internal error" not in g.message, g.message
        if g.verdict not in ("right", "wrong"):
            assert g.message, (g.verdict, text)


def test_the_long_profile_is_registered():
    assert settings.get_profile("long").max_examples >= 500
