"""Class grading against one check: prints a Markdown table and exits non-zero
when the target is missed.

    python benchmarks/grade.py [--rounds 5] [--answers 200]

(a) one ``symdyn check`` process on PS3 problem 2 (an ODE for v_K), and (b) one
``symdyn grade`` process grading ``--answers`` answers to the same problem
(ODEs for v_K and F_K, right ones in several forms, typical mistakes and a few
unreadable ones; each output derived once per run). Whole processes,
interpreter start included, run in turn (interleaved) round after round; the
median of the rounds after a warm-up is shown. Issue #15's target: (b) takes
at most 5 times (a).
"""

from __future__ import annotations

import argparse
import csv
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
PROBLEM = ROOT / "examples" / "ps3/problem2.toml"
TARGET = 5.0
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}

#: answers to PS3 problem 2 (b = 2, K = 4, V = 10): b v_K' + K v_K = b V', b F_K' + K F_K = b K V
FORMS = [("v_K", "2*v_K' + 4*v_K = 2*V'"), ("v_K", "v_K' + 2*v_K = dV/dt"),
         ("v_K", "b*v_K' + K*v_K = b*V'"), ("v_K", "2*v_K' + 4*v_K = 0"),
         ("v_K", "2*v_K' - 4*v_K = 2*V'"), ("v_K", "3*v_K' + 4*v_K = 2*V'"),
         ("F_K", "2*F_K' + 4*F_K = 8*V"), ("F_K", "F_K'/4 + F_K/2 = V"),
         ("F_K", "2*F_K' + 4*F_K = 4*V"), ("F_K", "F_K' + * = 2")]


def _answers(path, n):
    with path.open("w", encoding="utf-8", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["student", "problem", "output", "kind", "answer"])
        for i in range(n):
            out, text = FORMS[i % len(FORMS)]
            w.writerow([f"s{i:03d}", PROBLEM.stem, out, "ode", text])


def _time(cmd):
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, env=ENV, cwd=ROOT)
    dt = time.perf_counter() - t0
    return dt, proc


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--answers", type=int, default=200)
    args = ap.parse_args(argv)
    work = Path(tempfile.mkdtemp(prefix="symdyn-grade-bench-"))
    try:
        problems = work / "problems"
        problems.mkdir()
        shutil.copy(PROBLEM, problems / PROBLEM.name)
        answers = work / "answers.csv"
        _answers(answers, args.answers)
        check = [sys.executable, "-P", "-m", "symdyn", "check", str(PROBLEM), "--output", "v_K",
                 "--ode", "2*v_K' + 4*v_K = 2*V'"]
        grade = [sys.executable, "-P", "-m", "symdyn", "grade", str(answers), "--problems",
                 str(problems), "-o", str(work / "out"), "-q"]
        times = {"check": [], "grade": []}
        for r in range(args.rounds + 1):            # round 0 warms the caches up
            for name, cmd in (("check", check), ("grade", grade)):
                dt, proc = _time(cmd)
                if proc.returncode != 0:
                    print(f"{name} failed ({proc.returncode}): {proc.stderr.strip()}",
                          file=sys.stderr)
                    return 2
                if r:
                    times[name].append(dt)
        with (work / "out" / "grades.csv").open(encoding="utf-8") as fh:
            verdicts = [row["verdict"] for row in csv.DictReader(fh)]
    finally:
        shutil.rmtree(work, ignore_errors=True)
    a, b = statistics.median(times["check"]), statistics.median(times["grade"])
    ratio = b / a
    counts = {v: verdicts.count(v) for v in dict.fromkeys(verdicts)}
    print(f"| job | time (s), median of {args.rounds} | ratio to (a) |")
    print("|---|---|---|")
    print(f"| (a) `symdyn check` one ODE, PS3 problem 2 | {a:.2f} | 1.00× |")
    print(f"| (b) `symdyn grade` {len(verdicts)} answers, same problem "
          f"({', '.join(f'{n} {v}' for v, n in counts.items())}) | {b:.2f} | {ratio:.2f}× |")
    ok = ratio <= TARGET
    print(f"\ntarget: (b) at most {TARGET:g}× (a): {'met' if ok else 'MISSED'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
