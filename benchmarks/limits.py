"""symdyn's budgets on large problems: prints a Markdown table of wall time,
peak memory and outcome, one run each (whole processes).

    python benchmarks/limits.py

The problems are the benchmark chain (``chain.py``): N masses joined by
springs and dampers, a step force on the first, the displacement of the last
as output; symbolic (every parameter a symbol) or numeric (numbers for all).
A symbolic chain past the elimination's term budget must stop early with a
message; a numeric one must be eliminated with its values put in and solve
(issue #19: within a minute and 2 GB).
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))
from chain import chain_toml  # the benchmark's own helper

ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}


def _all_outputs(text):
    """The chain with every variable symdyn can solve for as an output."""
    from symdyn.model.problem import load_problem, output_names
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "chain.toml"
        path.write_text(text)
        names = list(output_names(load_problem(path).elements))
    return re.sub(r"outputs = \[.*\]", "outputs = [" + ", ".join(f'"{n}"' for n in names) + "]",
                  text), len(names)


def run(path, timeout=300):
    """(seconds, peak MB, exit code, last line of stderr) of one solve; the
    peak resident size is the child's own (``os.wait4``)."""
    out = path.with_suffix(".json")
    with tempfile.TemporaryFile() as err:
        t0 = time.perf_counter()
        proc = subprocess.Popen([sys.executable, "-m", "symdyn", "solve", str(path), "--format",
                                 "json", "-o", str(out)], stderr=err,
                                stdout=subprocess.DEVNULL, cwd=ROOT, env=ENV)
        timer = threading.Timer(timeout, proc.kill)
        timer.start()
        _, status, usage = os.wait4(proc.pid, 0)
        timer.cancel()
        wall = time.perf_counter() - t0
        proc.returncode = os.waitstatus_to_exitcode(status)
        err.seek(0)
        lines = err.read().decode(errors="replace").strip().splitlines()
    line = lines[-1][:90] if lines else "solved"
    if proc.returncode < 0:
        line = f"killed after {timeout} s"
    return wall, usage.ru_maxrss / 1024, proc.returncode, line


def main():
    tmp = Path(tempfile.mkdtemp(prefix="symdyn-limits-"))
    cases = [("symbolic chain, N = 12", chain_toml(12)),
             ("numeric chain, N = 12", chain_toml(12, numeric=True)),
             ("numeric chain, N = 20", chain_toml(20, numeric=True)),
             ("numeric chain, N = 40", chain_toml(40, numeric=True))]
    text, count = _all_outputs(chain_toml(10, numeric=True))
    cases.append((f"numeric chain, N = 10, all {count} variables as outputs", text))
    print("| problem | time (s) | peak memory (MB) | exit | message |")
    print("|---|---|---|---|---|")
    for i, (label, body) in enumerate(cases):
        path = tmp / f"case{i}.toml"
        path.write_text(body)
        wall, peak, rc, line = run(path)
        print(f"| {label} | {wall:.1f} | {peak:.0f} | {rc} | {line} |", flush=True)


if __name__ == "__main__":
    main()
