"""symdyn build benchmarks (#17, targets 1-3): prints a Markdown table of
wall times and ratios, and exits 1 when a target is missed.

    python benchmarks/build.py [--rounds N] [--quick-rounds N]

Every timing is a whole process (interpreter start included). The jobs of a
ratio run side by side, in turn, round after round, after a warm-up round;
the times shown are medians, a ratio is the median of the rounds' ratios
(each of two runs side by side, so a load that drifts over minutes cancels):

1. the examples' answer key with PDF, ``symdyn build examples --formats
   md,tex,pdf --jobs 1``, next to the same build with ``--formats md``
   (target: at most 3x);
2. the PDF key with ``--jobs 2`` next to ``--jobs 1`` (target: at most 0.6x;
   two processors);
   each build of 1 and 2 into a new, empty folder (nothing to reuse), the
   median of ``--rounds`` (3) rounds: a round of the three whole-key builds
   takes about a minute;
3. the key rebuilt after one problem's file changed (a comment appended:
   its content hash changes, its sheet does not), next to one ``symdyn
   solve`` of that problem into the same format: Markdown (``--formats md``
   next to ``solve -o p.md``) and PDF (``--formats md,tex,pdf`` next to
   ``solve -o p.pdf``); the median of ``--quick-rounds`` (5) rounds
   (target: at most 1.5x, for Markdown; the PDF row is shown, its key is
   compiled again whole).
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
#: the linear examples of every folder (what the benchmarks build, in one flat folder)
LINEAR = sorted(p for p in EXAMPLES.glob("*/*.toml")
                if p.parent.name not in ("invalid", "course", "nonlinear") and p.name != "index.toml")


def flat_examples(folder):
    """The linear examples copied side by side into ``folder`` (one key of them all)."""
    folder.mkdir(parents=True, exist_ok=True)
    for p in LINEAR:
        shutil.copy(p, folder)
    return folder
PROBLEM = "rlc_series"        #: the problem changed for target 3 (a middling one)
#: Python caches bytecode as it would on a user's machine.
ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
ENV["PYTHONPATH"] = str(ROOT)


def symdyn(*args):
    return [sys.executable, "-P", "-m", "symdyn", *map(str, args)]


def timed(cmd, timeout=1200):
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, timeout=timeout, cwd=ROOT, env=ENV)
    took = time.perf_counter() - t0
    if proc.returncode != 0:
        sys.stderr.write(proc.stderr.decode(errors="replace")[-600:])
        raise SystemExit(f"failed: {' '.join(cmd)}")
    return took


def whole_keys(rounds, tmp):
    """Medians of the three whole-key builds, each into a new folder."""
    jobs = {"md": ("md", 1), "pdf1": ("md,tex,pdf", 1), "pdf2": ("md,tex,pdf", 2)}
    times = {k: [] for k in jobs}
    flat = flat_examples(Path(tmp) / "examples")
    for r in range(rounds + 1):                 # round 0: the warm-up
        for name, (formats, n) in jobs.items():
            out = Path(tmp) / f"{name}-{r}"
            took = timed(symdyn("build", flat, "-o", out, "--formats", formats,
                                "--jobs", n, "-q"))
            shutil.rmtree(out)
            if r:
                times[name].append(took)
        print(f"  round {r}: " + ", ".join(f"{k} {v[-1]:.1f} s" for k, v in times.items()
                                           if r and v), file=sys.stderr)
    return times


def rebuilds(rounds, tmp):
    """Medians of a rebuild after one change, and of one solve, per format."""
    src = Path(tmp) / "src"
    flat_examples(src)
    problem = src / f"{PROBLEM}.toml"
    text = problem.read_text()
    kinds = {"md": ("md", "md"), "pdf": ("md,tex,pdf", "pdf")}
    for kind, (formats, _) in kinds.items():
        timed(symdyn("build", src, "-o", Path(tmp) / f"key-{kind}", "--formats", formats, "-q"))
    times = {f"{k}-{w}": [] for k in kinds for w in ("rebuild", "solve")}
    for r in range(rounds + 1):
        for kind, (formats, ext) in kinds.items():
            problem.write_text(text + f"\n# changed {kind} {r}\n")
            took = timed(symdyn("build", src, "-o", Path(tmp) / f"key-{kind}", "--formats",
                                formats, "-q"))
            solve = timed(symdyn("solve", problem, "-o", Path(tmp) / f"one.{ext}", "-q"))
            if r:
                times[f"{kind}-rebuild"].append(took)
                times[f"{kind}-solve"].append(solve)
    return times


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=3, help="rounds of the whole-key builds")
    ap.add_argument("--quick-rounds", type=int, default=5, help="rounds of the rebuilds")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="symdyn-bench-") as tmp:
        print("whole keys ...", file=sys.stderr)
        w = whole_keys(args.rounds, tmp)
        print("rebuilds ...", file=sys.stderr)
        q = rebuilds(args.quick_rounds, tmp)
    rows = [
        ("1. examples' key, md + tex + pdf, `--jobs 1`", w["pdf1"], "md only, `--jobs 1`",
         w["md"], 3.0),
        ("2. PDF key, `--jobs 2`", w["pdf2"], "`--jobs 1`", w["pdf1"], 0.6),
        (f"3. rebuild after `{PROBLEM}` changed, md", q["md-rebuild"],
         f"`symdyn solve {PROBLEM}.toml -o p.md`", q["md-solve"], 1.5),
        (f"3. rebuild after `{PROBLEM}` changed, md + tex + pdf", q["pdf-rebuild"],
         f"`symdyn solve {PROBLEM}.toml -o p.pdf`", q["pdf-solve"], None),
    ]
    print("| job | time (s) | next to | time (s) | ratio | target |")
    print("|---|---|---|---|---|---|")
    missed = []
    for job, ts, ref, rs, target in rows:
        # the median of the rounds' ratios: each round's two runs side by side
        ratio = statistics.median(a / b for a, b in zip(ts, rs))
        if target is None:
            verdict = "(shown)"
        else:
            ok = ratio <= target
            verdict = f"≤ {target:g}× {'met' if ok else 'MISSED'}"
            if not ok:
                missed.append(job)
        print(f"| {job} | {statistics.median(ts):.2f} | {ref} | {statistics.median(rs):.2f} "
              f"| {ratio:.2f}× | {verdict} |")
    print(f"\n({os.cpu_count()} processors; whole keys: median of {args.rounds} rounds, "
          f"rebuilds: median of {args.quick_rounds}, each after a warm-up round)")
    if missed:
        print("missed: " + "; ".join(missed), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
