"""symdyn's budgets on large problems: prints a Markdown table of wall time,
peak memory and outcome, one run each (whole processes).

    python benchmarks/limits.py [--scale]

The problems are the benchmark chain (``chain.py``): N masses joined by
springs and dampers, a step force on the first, the displacement of the last
as output; symbolic (every parameter a symbol) or numeric (numbers for all).
A symbolic chain past the elimination's term budget must stop early with a
message; a numeric one must be eliminated with its values put in and solve
(issue #19: within a minute and 2 GB). Issue #17's targets: a numeric chain
of 40 masses (order 80) and a numeric RC ladder of 400 elements
(``chain.ladder_toml``: 199 sections and a load) solve, verified, within
60 s and 1 GB each, and the cost of a numeric chain grows polynomially in
its size (the table of N = 8, 16, 32, 64 shows the exponent of each
doubling, log2 of the time ratio; ``--scale``: that table alone). Exits 1
when a target is missed.
"""

from __future__ import annotations

import math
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
from chain import chain_toml, ladder_toml  # the benchmark's own helpers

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


#: the targets of the large numeric problems (issue #17)
MAX_SECONDS, MAX_MB = 60.0, 1024.0
#: the largest exponent of a doubling that still counts as polynomial growth
#: here (an exponential cost doubles its exponent with every doubling)
MAX_EXPONENT = 4.0


def main(scale_only=False):
    tmp = Path(tempfile.mkdtemp(prefix="symdyn-limits-"))
    missed = 0
    if not scale_only:
        missed += _cases(tmp)
    missed += _scale(tmp)
    print()
    print(f"targets missed: {missed}")
    return 1 if missed else 0


def _cases(tmp):
    """The large problems, one row each; the number of targets missed."""
    cases = [("symbolic chain, N = 12", chain_toml(12), None),
             ("numeric chain, N = 12", chain_toml(12, numeric=True), None),
             ("numeric chain, N = 20", chain_toml(20, numeric=True), None),
             ("numeric chain, N = 40 (order 80)", chain_toml(40, numeric=True), "target"),
             ("numeric RC ladder, 400 elements (order 199)", ladder_toml(199), "target")]
    text, count = _all_outputs(chain_toml(10, numeric=True))
    cases.append((f"numeric chain, N = 10, all {count} variables as outputs", text, None))
    missed = 0
    print("| problem | time (s) | peak memory (MB) | exit | message | target: 60 s, 1 GB |")
    print("|---|---|---|---|---|---|")
    for i, (label, body, target) in enumerate(cases):
        path = tmp / f"case{i}.toml"
        path.write_text(body)
        wall, peak, rc, line = run(path)
        met = "—"
        if target:
            ok = rc == 0 and wall <= MAX_SECONDS and peak <= MAX_MB
            missed += not ok
            met = "yes" if ok else "**no**"
        print(f"| {label} | {wall:.1f} | {peak:.0f} | {rc} | {line} | {met} |", flush=True)
    print()
    return missed


def _scale(tmp):
    """The growth table of the numeric chain; the number of targets missed."""
    missed = 0
    print("| numeric chain, N | order | time (s) | peak memory (MB) | exponent of the doubling |")
    print("|---|---|---|---|---|")
    prev = None
    worst = 0.0
    for n in (8, 16, 32, 64):
        path = tmp / f"scale{n}.toml"
        path.write_text(chain_toml(n, numeric=True))
        wall, peak, rc, line = run(path)
        if rc != 0:
            missed += 1
        exp = "—" if prev is None else f"{math.log2(wall / prev):.2f}"
        if prev is not None:
            worst = max(worst, math.log2(wall / prev))
        prev = wall
        print(f"| {n} | {2 * n} | {wall:.1f} | {peak:.0f} | {exp} |", flush=True)
    if worst > MAX_EXPONENT:
        missed += 1
    return missed


if __name__ == "__main__":
    sys.exit(main(scale_only="--scale" in sys.argv))
