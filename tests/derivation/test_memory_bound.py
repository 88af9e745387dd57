"""The memory bound of the symbolic stage (symdyn.derivation.memory.py, issue 34): the
elimination of a problem that would grow the process past the bound is
refused, with the figure, before a container's limit kills it silently.

A symbolic chain of 9 masses (its characteristic polynomial about 175,000
terms, well inside the term budget) peaks near 215 MB when solved; with
``SYMDYN_MEMORY_MB=50`` (what the elimination may add to the ~110 MB of the
interpreter and sympy) it must be refused in one line that gives 50 MB,
write nothing, and stop near the bound (measured by the kernel: the child's
own high-water mark, VmHWM), while the same problem solves with no
bound (``0``). The default bound leaves a 2 GB container room: the process
that hits it has not passed 2 GB."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from symdyn.errors import LimitError
from symdyn.derivation.memory import ENV, MEMORY_MB, check_memory, memory_bound, resident

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "benchmarks"))
from chain import chain_toml  # noqa: E402  (the benchmark's generator of chains)


#: ``symdyn`` run in a fresh interpreter that writes its own peak resident memory (VmHWM,
#: the kernel's high-water mark of this process's memory after exec) to a file at exit: the
#: child's ``ru_maxrss`` from ``wait4`` would count the pages of the test process it was
#: forked from (1.5 GB late in the suite)
DRIVER = """
import runpy, sys
peak_file, sys.argv = sys.argv[1], ["symdyn", *sys.argv[2:]]
try:
    runpy.run_module("symdyn", run_name="__main__", alter_sys=True)
finally:
    with open("/proc/self/status") as fh:
        hwm = next(line.split()[1] for line in fh if line.startswith("VmHWM:"))
    with open(peak_file, "w") as fh:
        fh.write(hwm)
"""


def _solve(src, out, mb, tmp):
    """(exit code, stderr, peak resident bytes) of ``symdyn solve`` under the bound."""
    env = dict(os.environ, PYTHONPATH=str(ROOT), **{ENV: str(mb)})
    peak = tmp / "peak"
    with open(tmp / "stderr", "w+") as err:
        proc = subprocess.run([sys.executable, "-c", DRIVER, str(peak), "solve", str(src),
                               "--format", "json", "-o", str(out)], env=env,
                              stdout=subprocess.DEVNULL, stderr=err, timeout=600)
        err.seek(0)
        return proc.returncode, err.read(), int(peak.read_text()) * 1024


def test_a_problem_past_the_memory_bound_is_refused_with_the_figure(tmp_path):
    src = tmp_path / "chain9.toml"
    src.write_text(chain_toml(9, numeric=False))
    out = tmp_path / "out.json"
    code, stderr, peak = _solve(src, out, 50, tmp_path)
    assert code == 1, stderr
    line, = stderr.strip().splitlines()
    assert "the symbolic elimination needed more than 50 MB of memory" in line, line
    assert ENV in line and "give numbers for the parameters" in line
    assert not out.exists()
    assert peak < 200 << 20, peak / 2**20      # stopped near the bound (~110 MB + 50 MB)
    code, stderr, peak = _solve(src, out, 0, tmp_path)             # no bound: it solves
    assert code == 0, stderr
    assert out.exists()
    assert peak > 150 << 20, peak / 2**20              # the bound did bind


def test_the_bound_is_read_from_the_environment(monkeypatch):
    monkeypatch.delenv(ENV, raising=False)
    assert memory_bound() == MEMORY_MB << 20
    assert (MEMORY_MB << 20) < 2 << 30              # inside a 2 GB container
    monkeypatch.setenv(ENV, "300")
    assert memory_bound() == 300 << 20
    monkeypatch.setenv(ENV, "0")
    assert memory_bound() is None
    for bad in ("abc", "-5", "1.5"):
        monkeypatch.setenv(ENV, bad)
        with pytest.raises(LimitError, match=ENV):
            memory_bound()


def test_check_memory_compares_with_what_the_process_holds():
    used = resident()
    assert used is not None and used > 10 << 20           # an interpreter with sympy
    check_memory(used * 4, "x")
    check_memory(None, "x")
    with pytest.raises(LimitError, match=r"the test needed more than 1 MB of memory") as info:
        check_memory(1 << 20, "the test")
    assert info.value.budget == "memory"
