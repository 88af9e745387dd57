"""symdyn benchmarks: prints a Markdown table of wall times and ratios.

    python benchmarks/run.py [--quick]

Every timing is a whole process (interpreter start included), the median of
five runs on this machine, each job run in turn with its floor (round after
round, after a warm-up round) so that the ratios are measured under the same
conditions:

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
and, when lcapy is installed (never a dependency), Lcapy on the electrical
analog of the chain (its transimpedance, then ``canonical()``), each N once,
given up after LCAPY_TIMEOUT seconds.
"""

from __future__ import annotations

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
SEED = ["ps3_problem1", "ps3_problem2", "ps3_problem3", "ps3_problem4"]


#: Python caches bytecode as it would on a user's machine (this sandbox sets
#: PYTHONDONTWRITEBYTECODE, which would recompile symdyn on every run).
ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}


def _once(cmd, timeout):
    t0 = time.perf_counter()
    try:
        proc = subprocess.run(cmd, capture_output=True, timeout=timeout, cwd=ROOT, env=ENV)
    except subprocess.TimeoutExpired:
        return None
    if proc.returncode != 0:
        sys.stderr.write(proc.stderr.decode(errors="replace")[-400:])
        return None
    return time.perf_counter() - t0


def wall(cmd, repeat=3, timeout=900):
    """Median wall time of a command (seconds), after one untimed warm-up run;
    None if it failed or timed out."""
    return interleaved([cmd], repeat, timeout)[0]


def interleaved(cmds, repeat=5, timeout=900):
    """Median wall times of several commands run in turn, round after round
    (after one warm-up round), so that a change in the machine's speed
    during the measurement falls on all of them alike."""
    if repeat > 1:
        for cmd in cmds:
            _once(cmd, timeout)
    times = [[] for _ in cmds]
    for _ in range(repeat):
        for k, cmd in enumerate(cmds):
            x = _once(cmd, timeout)
            if x is None:
                return [None] * len(cmds)
            times[k].append(x)
    return [statistics.median(ts) for ts in times]


def fmt(x):
    return "—" if x is None else f"{x:.2f}"


def ratio(a, b):
    return "—" if a is None or b is None else f"{a / b:.2f}×"


def lcapy_ladder(n):
    """Lcapy on the electrical analog of the chain (mobility analogy: masses
    are capacitors to ground, each spring and damper an inductor in parallel
    with a resistor between neighbours, the force a current into node 1):
    the transimpedance to the last node, then ``canonical()``."""
    code = (
        "import lcapy\n"
        f"n = {n}\n"
        "parts = []\n"
        "for i in range(1, n + 1):\n"
        "    nxt = i + 1 if i < n else 0\n"
        "    parts += [f'C{i} {i} 0', f'R{i} {i} {nxt}', f'L{i} {i} {nxt}']\n"
        "c = lcapy.Circuit('\\n'.join(parts))\n"
        "c.transimpedance(1, 0, n, 0).canonical()\n")
    return [PY, "-c", code]


LCAPY_TIMEOUT = 150


def main(quick=False):
    sizes = [1, 2, 3, 4, 6] if quick else [1, 2, 3, 4, 6, 8]
    repeat = 1 if quick else 5
    tmp = Path(tempfile.mkdtemp(prefix="symdyn-bench-"))
    have_lcapy = subprocess.run([PY, "-c", "import lcapy"], capture_output=True).returncode == 0
    rows = []
    for n in sizes:
        sym = tmp / f"chain{n}.toml"
        num = tmp / f"chain{n}n.toml"
        sym.write_text(chain_toml(n))
        num.write_text(chain_toml(n, numeric=True))
        floor, a, b = interleaved([
            [PY, str(HERE / "floor_charpoly.py"), str(n)],
            [PY, "-m", "symdyn", "solve", str(sym), "--format", "json", "-o", str(tmp / "a.json")],
            [PY, "-m", "symdyn", "solve", str(num), "--format", "json", "-o", str(tmp / "b.json")]],
            repeat)
        lc = "not installed"
        if have_lcapy:
            lt = wall(lcapy_ladder(n), 1, timeout=LCAPY_TIMEOUT)
            lc = fmt(lt) if lt is not None else f"> {LCAPY_TIMEOUT}"
        rows.append((n, floor, a, b, lc))
    seed = tmp / "seed"
    seed.mkdir()
    for name in SEED:
        shutil.copy(ROOT / "examples" / f"{name}.toml", seed)
    imports, key = interleaved([
        [PY, "-c", "import sympy, networkx, jinja2"],
        [PY, "-m", "symdyn", "build", str(seed), "-o", str(tmp / "key"), "--formats", "md,tex"]],
        repeat)
    imp_symdyn, imp_sympy = interleaved([[PY, "-c", "import symdyn"], [PY, "-c", "import sympy"]],
                                        max(repeat, 5))

    print("| N | floor: expand char. poly (s) | (a) symbolic ODE (s) | (a) / floor "
          "| (b) numeric, verified response (s) | (b) / floor | Lcapy, analog ladder (s) |")
    print("|---|---|---|---|---|---|---|")
    for n, floor, a, b, lc in rows:
        print(f"| {n} | {fmt(floor)} | {fmt(a)} | {ratio(a, floor)} | {fmt(b)} | "
              f"{ratio(b, floor)} | {lc} |")
    print()
    print("| job | time (s) | floor (s) | ratio |")
    print("|---|---|---|---|")
    print(f"| (c) seed answer key, `symdyn build` (md + tex) | {fmt(key)} | {fmt(imports)} "
          f"(import sympy, networkx, jinja2) | {ratio(key, imports)} |")
    print(f"| (d) `import symdyn` | {fmt(imp_symdyn)} | {fmt(imp_sympy)} (import sympy) | "
          f"{ratio(imp_symdyn, imp_sympy)} |")
    shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
