"""The export to course platforms (issue #31): prints two Markdown tables.

    python benchmarks/export.py [--rounds 5] [--count 75] [--jobs 1]

(a) Grading one answer in a fresh process, as PrairieLearn's server.py or
Gradescope's run_autograder does: the interpreter's start, the import of
:mod:`symdyn.course.export.runtime` (sympy's import is most of it), reading the
variant's problem file, and the check of one ODE (its derivation and the
comparison), for PS3 problem 2; whole processes, median of ``--rounds`` after
a warm-up, each part timed inside the process.

(b) Exporting the seed problem set (examples/ps3: four problems with a
[variants] table and two without) with ``--count`` variants of each (75: 300
variants in all): drawing and solving every variant, then rendering each
worked solution (Moodle's general feedback needs it; the other platforms do
not), then each platform's writer on the same solved variants. One run each.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
PROBLEM = ROOT / "examples" / "ps3" / "problem2.toml"
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}

ONE = r"""
import json, sys, time
t0 = time.perf_counter()
from symdyn.course.export.runtime import Grader
t1 = time.perf_counter()
g = Grader(open(sys.argv[1], encoding="utf-8").read(), "problem2.toml")
t2 = time.perf_counter()
r = g.grade("ode", "v_K", "2*v_K' + 4*v_K = 2*V'")
t3 = time.perf_counter()
assert r["score"] == 1.0, r
print(json.dumps({"import": t1 - t0, "read": t2 - t1, "check": t3 - t2}))
"""


def _one():
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, "-c", ONE, str(PROBLEM)], capture_output=True,
                       text=True, env=ENV, check=True)
    whole = time.perf_counter() - t0
    parts = json.loads(p.stdout)
    parts["whole"] = whole
    parts["start"] = whole - parts["import"] - parts["read"] - parts["check"]
    return parts


def grading(rounds):
    _one()                                      # warm-up (the file cache, .pyc files)
    runs = [_one() for _ in range(rounds)]
    med = {k: statistics.median(r[k] for r in runs) for k in runs[0]}
    print("(a) one answer graded in a fresh process (PS3 problem 2, an ODE for v_K)\n")
    print("| part | seconds (median) | share |")
    print("|---|---|---|")
    for k, label in (("start", "interpreter start and exit"),
                     ("import", "import symdyn.course.export.runtime (sympy)"),
                     ("read", "read the variant's problem file"),
                     ("check", "check the ODE (derive, compare)"),
                     ("whole", "the whole process")):
        print(f"| {label} | {med[k]:.3f} | {100 * med[k] / med['whole']:.0f} % |")
    print()


EXPORT = r"""
import json, sys, time
from symdyn.course.export.collect import collect
from symdyn.course.export.runtime import PARTIAL
count, jobs, sheets = int(sys.argv[2]), int(sys.argv[3]), sys.argv[4] == "sheets"
rubric = {"points": PARTIAL.points, "unreadable": PARTIAL.unreadable,
          "deduct": dict(PARTIAL.deduct)}
t0 = time.perf_counter()
qs = collect(sys.argv[1], count=count, seed=1, schematic=True, sheets=sheets, jobs=jobs)
out = {"collect": time.perf_counter() - t0, "variants": sum(len(q.items) for q in qs)}
if sheets:
    from symdyn.course.export.moodle import moodle_files
    writers = {"moodle": lambda: moodle_files(qs)}
else:
    from symdyn.course.export.gradescope import gradescope_files
    from symdyn.course.export.prairielearn import prairielearn_files
    from symdyn.course.export.qti import qti_files
    writers = {"prairielearn": lambda: prairielearn_files(qs, rubric=rubric, version="b"),
               "gradescope": lambda: gradescope_files(qs, rubric=rubric, assignments={}),
               "qti": lambda: qti_files(qs)}
for name, make in writers.items():
    t0 = time.perf_counter()
    files = make()
    out[name] = (time.perf_counter() - t0, sum(len(v) for v in files.values()))
print(json.dumps(out))
"""


def _export(count, jobs, what):
    p = subprocess.run([sys.executable, "-c", EXPORT, str(ROOT / "examples" / "ps3"),
                        str(count), str(jobs), what], capture_output=True, text=True,
                       env=ENV, check=True)
    return json.loads(p.stdout)


def exporting(count, jobs):
    plain = _export(count, jobs, "plain")           # each in a fresh process: no cache shared
    sheets = _export(count, jobs, "sheets")
    n = plain["variants"]
    rows = [("draw and solve every variant (and draw each system)", plain["collect"]),
            ("render every worked solution (Markdown and figures; Moodle only)",
             sheets["collect"] - plain["collect"])]
    size = {}
    for name, got in (*((k, plain[k]) for k in ("prairielearn", "gradescope", "qti")),
                      ("moodle", sheets["moodle"])):
        rows.append((f"write {name}", got[0]))
        size[name] = got[1]
    print(f"(b) exporting examples/ps3 with --count {count} ({n} variants, --jobs {jobs})\n")
    print("| step | seconds | per variant |")
    print("|---|---|---|")
    for label, t in rows:
        print(f"| {label} | {t:.1f} | {t / n * 1000:.0f} ms |")
    print()
    print("| platform | bytes written |")
    print("|---|---|")
    for name in size:
        print(f"| {name} | {size[name]:,} |")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--count", type=int, default=75)
    ap.add_argument("--jobs", type=int, default=1)
    args = ap.parse_args(argv)
    grading(args.rounds)
    exporting(args.count, args.jobs)
    return 0


if __name__ == "__main__":
    sys.exit(main())
