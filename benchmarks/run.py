"""symdyn benchmarks: prints a Markdown table of wall times and ratios.

    python benchmarks/run.py [--quick]

Every timing is a whole process (interpreter start included), the median of
a few runs, on this machine:

a. the symbolic input-output ODE of a chain of N masses (spring and damper
   between neighbours, the last to ground, a step force on the first, the
   displacement of the last as output), ``symdyn solve --format json``;
   the floor is a process that only expands the same characteristic
   polynomial with sympy's sparse polynomial ring (``floor_charpoly.py``);
b. the same chain with numbers, through the verified response;
c. the answer key of the seed problem set (its four problems into
   Markdown and LaTeX) as one ``symdyn build``; the floor is a bare
   ``import sympy, networkx, jinja2``;
d. ``import symdyn`` next to ``import sympy``;
and, when lcapy is installed (never a dependency), Lcapy's ``transfer()``
then ``canonical()`` on the electrical analog ladder.
"""

from __future__ import annotations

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
from chain import chain_toml  # noqa: E402  (the benchmark's own helper)

PY = sys.executable
SEED = ["ps3_problem1", "ps3_problem2", "ps3_problem3", "ps3_problem4"]


def wall(cmd, repeat=3, timeout=900):
    """Median wall time of a command (seconds); None if it failed or timed out."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        try:
            proc = subprocess.run(cmd, capture_output=True, timeout=timeout, cwd=ROOT)
        except subprocess.TimeoutExpired:
            return None
        if proc.returncode != 0:
            sys.stderr.write(proc.stderr.decode(errors="replace")[-400:])
            return None
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def fmt(x):
    return "—" if x is None else f"{x:.2f}"


def ratio(a, b):
    return "—" if a is None or b is None else f"{a / b:.2f}×"


def lcapy_ladder(n):
    code = (
        "import lcapy, time\n"
        f"n = {n}\n"
        "parts = ['V 1 0 step']\n"
        "for i in range(1, n + 1):\n"
        "    parts.append(f'R{i} {i} {i}a')\n"
        "    parts.append(f'L{i} {i}a {i + 1}')\n"
        "    parts.append(f'C{i} {i + 1} 0')\n"
        "c = lcapy.Circuit('\\n'.join(parts))\n"
        "H = c.transfer(1, 0, n + 1, 0)\n"
        "H.canonical()\n")
    return [PY, "-c", code]


def main(quick=False):
    sizes = [1, 2, 3, 4, 6] if quick else [1, 2, 3, 4, 6, 8]
    repeat = 1 if quick else 3
    tmp = Path(tempfile.mkdtemp(prefix="symdyn-bench-"))
    rows = []
    for n in sizes:
        sym = tmp / f"chain{n}.toml"
        num = tmp / f"chain{n}n.toml"
        sym.write_text(chain_toml(n))
        num.write_text(chain_toml(n, numeric=True))
        floor = wall([PY, str(HERE / "floor_charpoly.py"), str(n)], repeat)
        a = wall([PY, "-m", "symdyn", "solve", str(sym), "--format", "json", "-o",
                  str(tmp / "a.json")], repeat)
        b = wall([PY, "-m", "symdyn", "solve", str(num), "--format", "json", "-o",
                  str(tmp / "b.json")], repeat)
        rows.append((n, floor, a, b))
    seed = tmp / "seed"
    seed.mkdir()
    for name in SEED:
        shutil.copy(ROOT / "examples" / f"{name}.toml", seed)
    imports = wall([PY, "-c", "import sympy, networkx, jinja2"], 5)
    key = wall([PY, "-m", "symdyn", "build", str(seed), "-o", str(tmp / "key"),
                "--formats", "md,tex"], repeat)
    imp_symdyn = wall([PY, "-c", "import symdyn"], 5)
    imp_sympy = wall([PY, "-c", "import sympy"], 5)
    have_lcapy = subprocess.run([PY, "-c", "import lcapy"], capture_output=True).returncode == 0

    print("| N | floor: expand char. poly (s) | (a) symbolic ODE (s) | (a) / floor "
          "| (b) numeric, verified response (s) | (b) / floor |")
    print("|---|---|---|---|---|---|")
    for n, floor, a, b in rows:
        print(f"| {n} | {fmt(floor)} | {fmt(a)} | {ratio(a, floor)} | {fmt(b)} | "
              f"{ratio(b, floor)} |")
    print()
    print("| job | time (s) | floor (s) | ratio |")
    print("|---|---|---|---|")
    print(f"| (c) seed answer key, `symdyn build` (md + tex) | {fmt(key)} | {fmt(imports)} "
          f"(import sympy, networkx, jinja2) | {ratio(key, imports)} |")
    print(f"| (d) `import symdyn` | {fmt(imp_symdyn)} | {fmt(imp_sympy)} (import sympy) | "
          f"{ratio(imp_symdyn, imp_sympy)} |")
    if have_lcapy:
        for n in (2, 4, 6):
            lt = wall(lcapy_ladder(n), 1, timeout=300)
            print(f"| Lcapy, {n}-section RLC ladder, transfer() + canonical() | "
                  f"{fmt(lt) if lt else '> 300'} | | |")
    else:
        print("| Lcapy | not installed | | |")
    shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
