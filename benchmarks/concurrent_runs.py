"""Started by the dozen, as an autograder starts it: prints a Markdown table.

    python benchmarks/concurrent_runs.py [--counts 10,25,50]

For each count N, N processes are started at once in one fresh working
folder against PS3 problem 1, cycling through ``check`` of a right ODE,
``check`` of a wrong one, ``solve`` to a file of its own and ``solve`` to one
shared file (the runs of tests/lifecycle/test_concurrent.py). The table gives
the wall time until the last ends, the slowest run, the peak resident memory
of the largest, whether every run of a kind gave the same verdict and output,
and what was left in the folder besides the problem and the outputs (must be
nothing). Exits 1 when a verdict differs or something is left.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT / "tests" / "lifecycle"))
from test_concurrent import PROBLEM, commands  # noqa: E402  (the test's runs)


def one_round(n):
    tmp = Path(tempfile.mkdtemp(prefix="symdyn-concurrent-"))
    try:
        folder = tmp / "work"
        folder.mkdir()
        shutil.copy(PROBLEM, folder / "problem1.toml")
        env = dict(os.environ, PYTHONPATH=str(ROOT), PYTHONDONTWRITEBYTECODE="1",
                   XDG_CACHE_HOME=str(tmp / "cache"))
        start = time.monotonic()
        procs = []
        for kind, args in commands(n):
            p = subprocess.Popen([sys.executable, "-m", "symdyn", *args], cwd=folder, env=env,
                                 stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
            procs.append((kind, p, time.monotonic()))
        seen, slowest, peak = {}, 0.0, 0
        for kind, p, began in procs:
            _, status, usage = os.wait4(p.pid, 0)
            slowest = max(slowest, time.monotonic() - began)
            peak = max(peak, usage.ru_maxrss * 1024)
            out = p.stdout.read()
            p.stdout.close()
            p.returncode = os.waitstatus_to_exitcode(status)
            seen.setdefault(kind, set()).add((p.returncode, out))
        wall = time.monotonic() - start
        own = sorted(folder.glob("out-*.json"))
        outputs = {p.read_bytes() for p in own}
        same = all(len(v) == 1 for v in seen.values()) and len(outputs) <= 1
        expected = {"problem1.toml", "shared.json", *(p.name for p in own)}
        left = sorted({p.name for p in folder.iterdir()} - expected)
        return wall, slowest, peak, same, left
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--counts", default="10,25,50")
    args = ap.parse_args()
    counts = [int(c) for c in args.counts.split(",")]
    print(f"machine: {os.cpu_count()} processors\n")
    print("| runs | wall (s) | slowest run (s) | peak memory of one (MB) | identical verdicts "
          "| left in the folder |")
    print("|---:|---:|---:|---:|---|---|")
    ok = True
    for n in counts:
        wall, slowest, peak, same, left = one_round(n)
        ok = ok and same and not left
        print(f"| {n} | {wall:.1f} | {slowest:.1f} | {peak / 2**20:.0f} | "
              f"{'yes' if same else 'NO'} | {', '.join(left) or 'nothing'} |")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
