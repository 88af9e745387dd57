"""Speed where users wait (issue #33): each job next to a floor that the
user's own alternative pays too, measured side by side in one run, printed
as a Markdown table with the goal and whether it is met.

    python benchmarks/goals.py [--rounds 3] [--quick]

Every timing is a whole process (interpreter start included), run in turn
with its floor, round after round after a warm-up round; the median of the
rounds is shown, and a ratio is the median of the rounds' ratios (a load
that drifts over minutes cancels). ``--quick``: one round, the chain at
N = 16 only (no growth row). Exits 1 when a goal is missed.

Rows (job | floor | goal):

1. ``symdyn --version``, ``--help``, a bad-input error | ``python -c pass`` | <= 2.5x
2. one sheet, ``solve examples/ps3/problem1.toml -o p1.md`` | a process that
   imports sympy, dsolves the same ODE with its initial condition and prints
   its LaTeX | <= 1.2x
3. one answer checked cold (``symdyn check ... --ode ...``) |
   ``python -c "import sympy"`` | <= 1.5x
4. a class graded: 200 answers (40 students x 5) | one cold check | <= 2x
5. 30 variants with their Markdown keys | one ``solve`` of that problem | <= 3x
6. the seed problem set's PDF key from scratch (``build --formats
   md,tex,pdf --force``) | the md+tex build plus one ``pdflatex`` per
   ``.tex`` it wrote, one after the other | <= 0.7x (two cores)
7. the PDF key again after one problem's edit | ``solve`` of that problem
   to PDF | <= 1.5x
8. a numeric chain of 64 masses (128 states) to JSON | a process that
   imports sympy and scipy, builds the same state matrix and evaluates its
   step response by eigendecomposition | <= 5x; and the time from N = 16 to
   N = 64 grows at most as N^1.2
"""

from __future__ import annotations

import argparse
import csv
import math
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
sys.path.insert(0, str(HERE))
from chain import chain_toml  # the benchmark's own helper

PY = sys.executable
PS3 = ROOT / "examples" / "ps3"
#: Python caches bytecode as it would on a user's machine.
ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
ENV["PYTHONPATH"] = str(ROOT)


def symdyn(*args):
    return [PY, "-P", "-m", "symdyn", *map(str, args)]


def timed(cmd, ok=(0,), cwd=None, timeout=1800, env=None):
    start = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True, env={**ENV, **(env or {})},
                          cwd=cwd, timeout=timeout)
    took = time.perf_counter() - start
    if done.returncode not in ok:
        raise SystemExit(f"{' '.join(map(str, cmd))} failed ({done.returncode}):\n"
                         f"{done.stderr[-2000:]}")
    return took


def side_by_side(rounds, job, floor):
    """(median job s, median floor s, median ratio): ``job`` and ``floor``
    are callables returning seconds, run in turn after a warm-up round."""
    jobs, floors, ratios = [], [], []
    for r in range(rounds + 1):
        a, b = job(), floor()
        if r:
            jobs.append(a)
            floors.append(b)
            ratios.append(a / b)
    return statistics.median(jobs), statistics.median(floors), statistics.median(ratios)


# --- the floors -----------------------------------------------------------------

DSOLVE_FLOOR = """
import sympy
t = sympy.Symbol("t")
y = sympy.Function("y")
lhs = [sympy.Rational(c) for c in {lhs!r}]
ode = sympy.Eq(sum(c * y(t).diff(t, k) for k, c in enumerate(lhs)), sympy.Rational({rhs!r}))
ics = {{y(t).diff(t, k).subs(t, 0) if k else y(0): 0 for k in range(len(lhs) - 1)}}
print(sympy.latex(sympy.dsolve(ode, y(t), ics=ics)))
"""

EIG_FLOOR = """
import numpy as np
import scipy.linalg
import sympy
n = {n}
m = [1 + i % 3 for i in range(1, n + 1)]
k = [10 * i for i in range(1, n + 1)]
b = [1 + i % 2 for i in range(1, n + 1)]
# x = (positions, velocities); mass i joined to i+1 (the last to ground) by k_i, b_i
K = np.zeros((n, n)); B = np.zeros((n, n))
for i in range(n):
    K[i, i] += k[i]; B[i, i] += b[i]
    if i + 1 < n:
        K[i + 1, i + 1] += k[i]; B[i + 1, i + 1] += b[i]
        K[i, i + 1] -= k[i]; K[i + 1, i] -= k[i]; B[i, i + 1] -= b[i]; B[i + 1, i] -= b[i]
Mi = np.diag([1.0 / x for x in m])
A = np.block([[np.zeros((n, n)), np.eye(n)], [-Mi @ K, -Mi @ B]])
u = np.zeros(2 * n); u[n] = 1.0 / m[0]
w, V = scipy.linalg.eig(A)
c = np.linalg.solve(V, np.linalg.solve(A, u))       # x(t) = x_ss + V e^(wt) c, x(0) = 0
xss = -np.linalg.solve(A, u)
ts = np.linspace(0, 50, 400)
y = [(xss + (V @ (np.exp(w * s) * c)).real)[n - 1] for s in ts]
print(sympy.sstr(sympy.Float(y[-1], 15)))
"""


def pdflatex_each(folder):
    total = 0.0
    for tex in sorted(Path(folder).rglob("*.tex")):
        total += timed(["pdflatex", "-interaction=batchmode", "-halt-on-error", tex.name],
                       ok=(0, 1), cwd=tex.parent)
    return total


# --- the rows ------------------------------------------------------------------

def rows(rounds, quick, tmp):
    tmp = Path(tmp)
    p1 = PS3 / "problem1.toml"
    out = []
    python_pass = lambda: timed([PY, "-c", "pass"])            # noqa: E731
    bad = tmp / "bad.toml"
    bad.write_text('title = "bad"\n[[element]]\nkind = "sprung"\nname = "K"\nnodes = ["a"]\n')
    for label, cmd, ok in (("`symdyn --version`", symdyn("--version"), (0,)),
                           ("`symdyn --help`", symdyn("--help"), (0,)),
                           ("a bad-input error", symdyn("solve", bad), (1, 2))):
        out.append((label, *side_by_side(rounds, lambda c=cmd, o=ok: timed(c, o), python_pass),
                    "`python -c pass`", 2.5))

    floor_py = tmp / "dsolve_floor.py"
    floor_py.write_text(DSOLVE_FLOOR.format(lhs=["2", "5"], rhs="10"))  # 5 v' + 2 v = 10
    out.append(("one sheet: `solve ps3/problem1.toml -o p1.md`",
                *side_by_side(rounds, lambda: timed(symdyn("solve", p1, "-o", tmp / "p1.md",
                                                           "-q")),
                              lambda: timed([PY, floor_py])),
                "import sympy, dsolve the ODE with its ic, print LaTeX", 1.2))

    check = symdyn("check", p1, "--output", "v_M", "--ode", "5*v_M' + 2*v_M = 10")
    out.append(("one answer checked cold: `symdyn check --ode`",
                *side_by_side(rounds, lambda: timed(check, (0, 1)),
                              lambda: timed([PY, "-c", "import sympy"])),
                '`python -c "import sympy"`', 1.5))

    answers = tmp / "answers.csv"
    forms = ["5*v_M' + 2*v_M = 10", "v_M' + 0.4*v_M = 2", "M*v_M' + b*v_M = F",
             "5*v_M' - 2*v_M = 10", "5*v_M' + 2*v_M = 0"]
    problems = tmp / "problems"
    problems.mkdir()
    shutil.copy(p1, problems / "problem1.toml")
    with answers.open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(["student", "problem", "output", "kind", "answer"])
        for s in range(40):
            for f in forms:
                w.writerow([f"s{s:02d}", "problem1", "v_M", "ode", f])
    grade = symdyn("grade", answers, "--problems", problems, "-o", tmp / "graded", "-q")
    out.append(("a class graded: 200 answers (40 x 5)",
                *side_by_side(rounds, lambda: timed(grade), lambda: timed(check, (0, 1))),
                "one cold `symdyn check`", 2.0))

    def variants():
        shutil.rmtree(tmp / "variants", ignore_errors=True)
        return timed(symdyn("variants", p1, "--count", 30, "--seed", 7, "-o", tmp / "variants",
                            "-q"))
    out.append(("30 variants with their Markdown keys",
                *side_by_side(rounds, variants,
                              lambda: timed(symdyn("solve", p1, "-o", tmp / "one.md", "-q"))),
                "one `symdyn solve` of that problem", 3.0))

    if shutil.which("pdflatex"):
        scratch = [0]

        def key_pdf():
            # from scratch: an empty cache each round (no PDF, no format file kept)
            scratch[0] += 1
            return timed(symdyn("build", PS3, "-o", tmp / "key-pdf", "--formats", "md,tex,pdf",
                                "--force", "-q"),
                         env={"SYMDYN_CACHE": str(tmp / f"scratch-cache-{scratch[0]}")})

        def key_floor():
            shutil.rmtree(tmp / "key-tex", ignore_errors=True)
            took = timed(symdyn("build", PS3, "-o", tmp / "key-tex", "--formats", "md,tex",
                                "--force", "-q"))
            return took + pdflatex_each(tmp / "key-tex")
        out.append(("the seed set's PDF key from scratch (`--force`)",
                    *side_by_side(rounds, key_pdf, key_floor),
                    "md+tex build, then `pdflatex` per `.tex`, in turn", 0.7))

        edited = tmp / "edited"
        shutil.copytree(PS3, edited)
        timed(symdyn("build", edited, "-o", tmp / "key-edit", "--formats", "md,tex,pdf", "-q"))
        count = [0]

        source = (edited / "problem2.toml").read_text(encoding="utf-8")
        assert "\nV = 10\n" in source

        def rebuild():
            # a real edit: the source's value changes, so its sheet, its part of
            # the key and the key's front are new LaTeX (no cached PDF fits)
            count[0] += 1
            (edited / "problem2.toml").write_text(
                source.replace("\nV = 10\n", f"\nV = {10 + count[0]}\n"), encoding="utf-8")
            return timed(symdyn("build", edited, "-o", tmp / "key-edit", "--formats",
                                "md,tex,pdf", "-q"))

        def solve_edited():
            # the same edited file solved to PDF, with a cache of its own (its
            # format file kept from round to round, as a user's would be; the
            # build's PDFs not in it)
            return timed(symdyn("solve", edited / "problem2.toml", "-o", tmp / "p2.pdf", "-q"),
                         env={"SYMDYN_CACHE": str(tmp / "solve-cache")})
        out.append(("the PDF key after one problem's edit (a value changed)",
                    *side_by_side(rounds, rebuild, solve_edited),
                    "`solve` of that problem to PDF", 1.5))

    sizes = [16] if quick else [16, 64]
    chain = {}
    for n in sizes:
        f = tmp / f"chain{n}.toml"
        f.write_text(chain_toml(n, numeric=True))
        fl = tmp / f"eig{n}.py"
        fl.write_text(EIG_FLOOR.format(n=n))
        r = 1 if n > 16 else rounds
        chain[n] = side_by_side(r, lambda f=f: timed(symdyn("solve", f, "--format", "json")),
                                lambda fl=fl: timed([PY, fl]))
        out.append((f"numeric chain of {n} masses ({2 * n} states) to JSON", *chain[n],
                    "sympy + scipy: the state matrix, its step response by eigenvectors",
                    5.0 if n == 64 else None))
    return out, chain


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args(argv)
    rounds = 1 if args.quick else args.rounds
    with tempfile.TemporaryDirectory(prefix="symdyn-goals-") as tmp:
        table, chain = rows(rounds, args.quick, tmp)
    missed = 0
    print(f"load average at the end: {os.getloadavg()[0]:.2f} ({os.cpu_count()} cores)\n")
    print("| a user waits for | symdyn (s) | floor (s) | floor | ratio | goal | met |")
    print("|---|---|---|---|---|---|---|")
    for label, job, floor, ratio, what, goal in table:
        met = "—" if goal is None else ("yes" if ratio <= goal else "**no**")
        missed += met == "**no**"
        print(f"| {label} | {job:.2f} | {floor:.2f} | {what} | {ratio:.2f}× | "
              f"{'—' if goal is None else f'≤ {goal:g}×'} | {met} |")
    if 64 in chain and 16 in chain:
        exponent = math.log(chain[64][0] / chain[16][0]) / math.log(4)
        met = exponent <= 1.2
        missed += not met
        print(f"| numeric chain, time from N = 16 to 64 | {chain[16][0]:.2f} → {chain[64][0]:.2f}"
              f" | | | N^{exponent:.2f} | ≤ N^1.2 | {'yes' if met else '**no**'} |")
    return 1 if missed else 0


if __name__ == "__main__":
    sys.exit(main())
