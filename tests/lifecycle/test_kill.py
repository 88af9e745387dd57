"""Nothing outlives its parent (issue 34, part 1): a real ``symdyn build``,
``grade`` and ``variants`` with ``--jobs 2`` is killed -- SIGKILL as a
platform's timeout sends it, SIGTERM, SIGINT -- at several moments (just
started, with its pool's workers at work, with TeX running), and then

* no process of the run (the command, its workers, their checking children,
  pdflatex) is alive 2 s after the kill (found through /proc by ancestry,
  session and process group: tests/lifecycle/procs.py);
* SIGTERM and SIGINT end it with 143 and 130 and leave no output file, not
  even a temporary one; SIGKILL leaves no temporary file in the output folder
  that the next run does not clear;
* the next build into the same folder as a SIGKILLed one writes exactly what
  a clean build writes (every file, byte for byte: the PDFs are
  reproducible); after SIGTERM or SIGINT the folder is as it was (here:
  absent), so the next build is a clean build.

On main before issue 34 the SIGKILL cases fail: the two workers of ``build
--jobs 2`` are re-parented to init and live on.

The runs are in new sessions, so that a signal to the test's own process
group never reaches them and everything they start is found.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from procs import Run

ROOT = Path(__file__).resolve().parents[2]
PS3 = ROOT / "examples" / "ps3"
PROBLEMS = ["problem1.toml", "problem2.toml"]
#: Seconds after the kill by which every process of the run must be gone.
GONE = 2.0
#: What the exit code of a run stopped by a signal is (SIGKILL: killed, -9).
CODES = {signal.SIGKILL: (-9,), signal.SIGTERM: (143,), signal.SIGINT: (130,)}

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"),
                                reason="the processes are found through /proc")


def _env():
    return dict(os.environ, PYTHONPATH=str(ROOT), PYTHONDONTWRITEBYTECODE="1")


def _interruptible():
    """In the child: SIGINT at its default, as a terminal's command has it. A
    test run started in the background by a shell without job control (``cmd
    &`` in a script, as CI may start it) ignores SIGINT, the child inherits
    that, and Python (as every Unix tool) then leaves an ignored SIGINT ignored."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _start(args, cwd):
    """``python -m symdyn ARGS`` in a new session, and its :class:`Run`."""
    proc = subprocess.Popen([sys.executable, "-m", "symdyn", *map(str, args)], cwd=cwd,
                            env=_env(), start_new_session=True, stdin=subprocess.DEVNULL,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            preexec_fn=_interruptible)
    return proc, Run(proc.pid)


def _python_count(n):
    """A predicate: at least ``n`` live processes of the run run Python."""
    return lambda cmds: sum("python" in c or "symdyn" in c for c in cmds) >= n


def _tex(cmds):
    return any("pdflatex" in c for c in cmds)


def _kill_at(proc, run, moment, sig, timeout=90):
    """Wait for ``moment`` (a predicate on the run's command lines, or a number
    of seconds), send ``sig`` to the run's first process, and return its exit
    code and stderr once it has ended and its survivors (after :data:`GONE`)."""
    if callable(moment):
        reached = run.wait_for(moment, timeout)
        if not reached:                 # the run ended first: nothing to test
            proc.kill()
            proc.wait()
            pytest.fail(f"the moment was never reached; the run saw {run.names()}")
    else:
        end = time.monotonic() + moment
        while time.monotonic() < end:
            run.scan()
            time.sleep(0.01)
    run.scan()
    killed = time.monotonic()
    os.kill(proc.pid, sig)
    _, stderr = proc.communicate(timeout=60)
    left = run.survivors()
    while left and time.monotonic() < killed + GONE:
        time.sleep(0.05)
        left = run.survivors()
    if left:                            # clean up before failing: never leave them running
        for pid, _ in left:
            try:
                os.kill(pid, signal.SIGKILL)
            except OSError:
                pass
    return proc.returncode, stderr.decode(errors="replace"), left


def _files(folder):
    """{relative path: bytes} of every file under ``folder`` (none if absent)."""
    folder = Path(folder)
    if not folder.exists():
        return {}
    return {p.relative_to(folder).as_posix(): p.read_bytes()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def _assert_stopped(code, stderr, left, sig, started):
    assert not left, f"still alive {GONE} s after {sig.name}: {left}"
    if started:
        assert code in CODES[sig], (code, stderr)
        assert "Traceback" not in stderr, stderr


@pytest.fixture(scope="module")
def problems(tmp_path_factory):
    folder = tmp_path_factory.mktemp("problems")
    for name in PROBLEMS:
        shutil.copy(PS3 / name, folder / name)
    return folder


@pytest.fixture(scope="module")
def clean_key(problems, tmp_path_factory):
    """What a clean build of the problems writes."""
    out = tmp_path_factory.mktemp("clean") / "key"
    subprocess.run([sys.executable, "-m", "symdyn", "build", str(problems), "-o", str(out),
                    "--formats", "md,tex,pdf,json", "--jobs", "2", "-q"], env=_env(),
                   check=True, capture_output=True, timeout=600)
    files = _files(out)
    files.pop(".symdyn-build.json", None)
    assert "answer-key.pdf" in files
    return files


BUILD_MOMENTS = {"started": 0.3, "workers": _python_count(3), "tex": _tex}


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM, signal.SIGINT],
                         ids=lambda s: s.name)
def test_a_killed_build_leaves_no_process_and_the_next_build_is_clean(
        sig, problems, clean_key, tmp_path):
    out = tmp_path / "key"
    for moment, when in BUILD_MOMENTS.items():
        before = _files(out)
        proc, run = _start(["build", problems, "-o", out, "--formats", "md,tex,pdf,json",
                            "--jobs", "2"], tmp_path)
        code, stderr, left = _kill_at(proc, run, when, sig)
        _assert_stopped(code, stderr, left, sig, started=moment != "started")
        if moment == "tex":
            assert any("pdflatex" in n for n in run.names()), run.names()
        if sig != signal.SIGKILL:       # stopped cleanly: nothing new, nothing partial
            assert _files(out) == before, f"{sig.name} at {moment} wrote {set(_files(out))}"
    if sig != signal.SIGKILL:           # nothing was written: the next build is a clean one
        return
    proc = subprocess.run([sys.executable, "-m", "symdyn", "build", str(problems), "-o",
                           str(out), "--formats", "md,tex,pdf,json", "--jobs", "2", "-q"],
                          env=_env(), capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    files = _files(out)
    files.pop(".symdyn-build.json", None)
    assert sorted(files) == sorted(clean_key)
    assert [n for n in files if files[n] != clean_key[n]] == []


def _answers(path, rows):
    lines = ["student,problem,output,kind,answer"]
    for i in range(rows):
        lines.append(f"s{i:03d},problem1,v_M,ode,5*v_M' + {1 + i % 3}*v_M = F")
        lines.append(f"s{i:03d},problem2,v_K,response,{i % 4}*(1 - exp(-t))")
    path.write_text("\n".join(lines) + "\n")


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM, signal.SIGINT],
                         ids=lambda s: s.name)
def test_a_killed_grade_leaves_no_process_and_no_output(sig, problems, tmp_path):
    answers = tmp_path / "answers.csv"
    _answers(answers, 400)
    out = tmp_path / "grades"
    # the command, two workers and at least one answer's checking child
    proc, run = _start(["grade", answers, "--problems", problems, "-o", out, "--jobs", "2"],
                       tmp_path)
    code, stderr, left = _kill_at(proc, run, _python_count(4), sig)
    _assert_stopped(code, stderr, left, sig, started=True)
    assert len(run.seen) >= 4, run.names()
    assert _files(out) == {}


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM, signal.SIGINT],
                         ids=lambda s: s.name)
def test_killed_variants_leave_no_process_and_no_output(sig, tmp_path):
    out = tmp_path / "variants"
    proc, run = _start(["variants", PS3 / "problem1.toml", "--count", "8", "--seed", "3",
                        "-o", out, "--jobs", "2"], tmp_path)
    code, stderr, left = _kill_at(proc, run, _python_count(3), sig)
    _assert_stopped(code, stderr, left, sig, started=True)
    if sig != signal.SIGKILL:
        assert _files(out) == {}
    leftovers = [p.name for p in tmp_path.iterdir() if p.name not in ("variants",)]
    assert leftovers == [], leftovers
