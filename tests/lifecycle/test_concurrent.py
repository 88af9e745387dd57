"""Started by the dozen against one problem, as an autograder starts it
(issue 34, part 3): ``check`` and ``solve`` run concurrently in one working
folder, sharing one template cache that none of them has filled yet, give
identical verdicts and identical outputs, and leave nothing in the folder
but their outputs (no temporary file, no cache, no lock).

The runs, in turn: ``check`` of the right ODE (exit 0, "correct"), ``check``
of a wrong one (exit 1, the same findings every time), ``solve`` to a file
of its own, and ``solve`` to one file that every such run replaces (written
atomically: the last one stands, whole). ``SYMDYN_CONCURRENT=50`` runs the
issue's 50 (about a minute of two cores); by default 8, to keep the suite
fast; ``python benchmarks/concurrent_runs.py`` prints the times for 10 to 50.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PROBLEM = ROOT / "examples" / "ps3" / "problem1.toml"
COUNT = int(os.environ.get("SYMDYN_CONCURRENT") or 8)

# problem1: M = 5, b = 2, F = 10 step: M v' + b v = F (the README's first example)
RIGHT = "5*v_M' + 2*v_M = F"
WRONG = "5*v_M' + v_M = F"


def commands(n):
    """The ``n`` command lines, cycling through the four kinds of run."""
    out = []
    for i in range(n):
        kind = i % 4
        if kind == 0:
            out.append(("right", ["check", "problem1.toml", "--output", "v_M", "--ode", RIGHT]))
        elif kind == 1:
            out.append(("wrong", ["check", "problem1.toml", "--output", "v_M", "--ode", WRONG]))
        elif kind == 2:
            out.append(("own", ["solve", "problem1.toml", "--format", "json",
                                "-o", f"out-{i:02d}.json"]))
        else:
            out.append(("shared", ["solve", "problem1.toml", "--format", "json",
                                   "-o", "shared.json"]))
    return out


def run_concurrently(folder, n, timeout=600):
    """Start ``n`` runs at once in ``folder``; [(kind, exit code, stdout, stderr)]."""
    env = dict(os.environ, PYTHONPATH=str(ROOT), PYTHONDONTWRITEBYTECODE="1",
               XDG_CACHE_HOME=str(folder.parent / "cache"))
    cmds = commands(n)
    procs = [(kind, subprocess.Popen([sys.executable, "-m", "symdyn", *args], cwd=folder,
                                     env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                     text=True)) for kind, args in cmds]
    out = []
    for kind, p in procs:
        stdout, stderr = p.communicate(timeout=timeout)
        out.append((kind, p.returncode, stdout, stderr))
    return out


def test_concurrent_runs_agree_and_leave_only_their_outputs(tmp_path):
    folder = tmp_path / "work"
    folder.mkdir()
    shutil.copy(PROBLEM, folder / "problem1.toml")
    results = run_concurrently(folder, COUNT)
    by_kind = {}
    for kind, code, stdout, stderr in results:
        assert "Traceback" not in stderr and "internal error" not in stderr, stderr
        by_kind.setdefault(kind, set()).add((code, stdout))
    assert by_kind["right"] == {(0, "correct\n")}, by_kind["right"]
    (code, findings), = by_kind["wrong"]                 # one verdict, whatever the order
    assert code == 1 and "coefficient" in findings.lower(), findings
    assert all(code == 0 for code, _ in by_kind["own"] | by_kind.get("shared", {(0, "")}))
    own = sorted(folder.glob("out-*.json"))
    texts = {p.read_text() for p in own}
    assert len(own) == sum(kind == "own" for kind, _ in commands(COUNT))
    assert len(texts) == 1, "two solves of one problem wrote different JSON"
    expected = {"problem1.toml", *(p.name for p in own)} | ({"shared.json"} if COUNT > 3
                                                             else set())
    assert {p.name for p in folder.iterdir()} == expected
    if COUNT > 3:
        assert (folder / "shared.json").read_text() in texts     # whole, not interleaved
    v = json.loads(texts.pop())
    assert "v_M" in json.dumps(v)
