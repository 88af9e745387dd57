"""The cost of units and of the dimension check: a table.

    PYTHONPATH=. python -P benchmarks/dimensions.py

Columns: the problem, the time of ``analyze`` (which ends with the dimension
check), the time of the check alone, and its share. Then the cost of
importing pint (paid only by a problem with a value in units).
"""

import glob
import subprocess
import sys
import time
import tomllib
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from chain import chain_toml  # noqa: E402

from symdyn.derivation.analysis import analyze  # noqa: E402
from symdyn.derivation.dimcheck import assert_dimensions  # noqa: E402
from symdyn.model.problem import load_problem, problem_from_dict  # noqa: E402


def best(f, n=3):
    out = []
    for _ in range(n):
        t = time.perf_counter()
        f()
        out.append(time.perf_counter() - t)
    return min(out)


def main():
    rows = []
    problems = [(Path(p).stem, load_problem(p)) for p in sorted(glob.glob("examples/*/*.toml"))
                if Path(p).parent.name not in ("invalid", "course", "nonlinear")
                and not p.endswith("index.toml")]
    for n in (4, 8):
        problems.append((f"chain of {n} (symbolic)",
                         problem_from_dict(tomllib.loads(chain_toml(n)))))
    for name, p in problems:
        an = analyze(p)
        total = best(lambda: analyze(p))
        check = best(lambda: assert_dimensions(an))
        rows.append((name, total, check))
    print(f"{'problem':36} {'analyze (s)':>12} {'check (s)':>10} {'share':>6}")
    for name, total, check in rows:
        print(f"{name:36} {total:12.4f} {check:10.4f} {100 * check / total:5.1f}%")
    code = ("import time, fractions; t = time.perf_counter(); import pint; "
            "pint.UnitRegistry(non_int_type=fractions.Fraction); print(time.perf_counter() - t)")
    t = min(float(subprocess.run([sys.executable, "-c", code], capture_output=True,
                                 text=True).stdout) for _ in range(3))
    print(f"\nimport pint + build its registry: {t:.3f} s (only for a problem with a unit)")


if __name__ == "__main__":
    main()
