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
e. the sheet (Markdown) of the numeric chain of 8 masses (order 16) next to
   its JSON;
f. the symbolic chain of 10 masses (699,051 terms) next to its floor: it
   must finish, or stop with the elimination's "grew past ... terms" message
   and its hint, within 2x the floor and 2 GB;
and, when lcapy is installed (never a dependency), Lcapy on the electrical
analog of the chain (its transimpedance, then ``canonical()``), each N once,
given up after LCAPY_TIMEOUT seconds.

Every run's peak memory is its own (``os.wait4``'s ru_maxrss of the child).
The last table holds the targets of issue #17; the script exits 1 when one
is missed (``--quick``: one run each, smaller chains, no targets checked).
"""

from __future__ import annotations

import os
import shutil
import statistics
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

PY = sys.executable
SEED = ["ps3/problem1", "ps3/problem2", "ps3/problem3", "ps3/problem4"]


#: Python caches bytecode as it would on a user's machine (this sandbox sets
#: PYTHONDONTWRITEBYTECODE, which would recompile symdyn on every run).
ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}


#: peak resident memory (MB) of the last run of each command, by its text
PEAK = {}
#: the last line of stderr of a command that was allowed to fail, by its text
FAILED = {}


def _once(cmd, timeout, may_fail=None):
    """Wall time of one run (None if it failed or timed out); its peak
    memory goes to PEAK. ``may_fail``: a predicate on stderr under which a
    non-zero exit still counts (an early stop with the right message)."""
    with tempfile.TemporaryFile() as err:
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=err, cwd=ROOT, env=ENV)
        timer = threading.Timer(timeout, proc.kill)
        timer.start()
        _, status, usage = os.wait4(proc.pid, 0)
        timer.cancel()
        wall_time = time.perf_counter() - t0
        proc.returncode = os.waitstatus_to_exitcode(status)
        err.seek(0)
        text = err.read().decode(errors="replace")
    PEAK[" ".join(map(str, cmd))] = usage.ru_maxrss / 1024
    if proc.returncode != 0:
        if may_fail is not None and proc.returncode > 0 and may_fail(text):
            FAILED[" ".join(map(str, cmd))] = text.strip().splitlines()[-1]
            return wall_time
        sys.stderr.write(text[-400:])
        return None
    return wall_time


def peak(cmd):
    return PEAK.get(" ".join(map(str, cmd)))


def wall(cmd, repeat=3, timeout=900):
    """Median wall time of a command (seconds), after one untimed warm-up run;
    None if it failed or timed out."""
    return interleaved([cmd], repeat, timeout)[0]


def interleaved(cmds, repeat=5, timeout=900, may_fail=None):
    """Median wall times of several commands run in turn, round after round
    (after one warm-up round), so that a change in the machine's speed
    during the measurement falls on all of them alike."""
    if repeat > 1:
        for cmd in cmds:
            _once(cmd, timeout, may_fail)
    times = [[] for _ in cmds]
    for _ in range(repeat):
        for k, cmd in enumerate(cmds):
            x = _once(cmd, timeout, may_fail)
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


def _solve(path, fmt, out):
    return [PY, "-m", "symdyn", "solve", str(path), "--format", fmt, "-o", str(out)]


def _stopped_early(stderr):
    """The elimination's early stop: its message and its hint."""
    return "grew past" in stderr and "terms" in stderr and "give numbers" in stderr


def _mb(x):
    return "—" if x is None else f"{x:.0f}"


#: issue #17's targets: (what, measured, limit); a ratio at most its limit
def _targets(rows, key, imports, sheet, sheet_json, big, big_floor, big_peak):
    at8 = {n: (floor, a, b) for n, floor, a, b, *_ in rows}.get(8)
    out = []
    if at8:
        floor, a, b = at8
        out.append(("(a) symbolic chain of 8 / floor", a, floor, 1.5))
        out.append(("(b) numeric chain of 8, verified / floor", b, floor, 1.5))
    out.append(("(c) seed answer key / bare imports", key, imports, 1.5))
    out.append(("(e) order-16 numeric sheet (md) / its JSON", sheet, sheet_json, 3.0))
    out.append(("(f) symbolic chain of 10 / its floor", big, big_floor, 2.0))
    out.append(("(f) symbolic chain of 10, peak memory (MB) / 2048 MB",
                big_peak, 2048.0, 1.0))
    return out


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
        cmds = [[PY, str(HERE / "floor_charpoly.py"), str(n)],
                _solve(sym, "json", tmp / "a.json"), _solve(num, "json", tmp / "b.json")]
        floor, a, b = interleaved(cmds, repeat)
        lc = "not installed"
        if have_lcapy:
            lt = wall(lcapy_ladder(n), 1, timeout=LCAPY_TIMEOUT)
            lc = fmt(lt) if lt is not None else f"> {LCAPY_TIMEOUT}"
        rows.append((n, floor, a, b, lc, peak(cmds[1]), peak(cmds[2])))
    seed = tmp / "seed"
    seed.mkdir()
    for name in SEED:
        shutil.copy(ROOT / "examples" / f"{name}.toml", seed)   # "ps3/problem1"
    # --force: every run solves and renders the four problems (the same folder
    # each round would otherwise be reused unchanged from the rebuild record)
    key_cmd = [PY, "-m", "symdyn", "build", str(seed), "-o", str(tmp / "key"), "--formats",
               "md,tex", "--force"]
    imports, key = interleaved([[PY, "-c", "import sympy, networkx, jinja2"], key_cmd], repeat)
    imp_symdyn, imp_sympy = interleaved([[PY, "-c", "import symdyn"], [PY, "-c", "import sympy"]],
                                        max(repeat, 5))
    n16 = 8 if not quick else 4
    num = tmp / f"chain{n16}n.toml"
    sheet_cmds = [_solve(num, "json", tmp / "e.json"), _solve(num, "md", tmp / "e.md")]
    sheet_json, sheet = interleaved(sheet_cmds, repeat)
    nbig = 10 if not quick else 6
    sym = tmp / f"chain{nbig}.toml"
    sym.write_text(chain_toml(nbig))
    big_cmds = [[PY, str(HERE / "floor_charpoly.py"), str(nbig)], _solve(sym, "json", tmp / "f.json")]
    big_floor, big = interleaved(big_cmds, max(1, repeat // 2 + 1), may_fail=_stopped_early)
    big_peak = peak(big_cmds[1])
    big_outcome = FAILED.get(" ".join(map(str, big_cmds[1])), "solved")

    print("| N | floor: expand char. poly (s) | (a) symbolic ODE (s) | (a) / floor "
          "| (b) numeric, verified response (s) | (b) / floor | peak memory (a), (b) (MB) "
          "| Lcapy, analog ladder (s) |")
    print("|---|---|---|---|---|---|---|---|")
    for n, floor, a, b, lc, pa, pb in rows:
        print(f"| {n} | {fmt(floor)} | {fmt(a)} | {ratio(a, floor)} | {fmt(b)} | "
              f"{ratio(b, floor)} | {_mb(pa)}, {_mb(pb)} | {lc} |")
    print()
    print("| job | time (s) | floor (s) | ratio | peak memory (MB) |")
    print("|---|---|---|---|---|")
    print(f"| (c) seed answer key, `symdyn build` (md + tex) | {fmt(key)} | {fmt(imports)} "
          f"(import sympy, networkx, jinja2) | {ratio(key, imports)} | "
          f"{_mb(peak(key_cmd))} |")
    print(f"| (d) `import symdyn` | {fmt(imp_symdyn)} | {fmt(imp_sympy)} (import sympy) | "
          f"{ratio(imp_symdyn, imp_sympy)} | — |")
    print(f"| (e) numeric chain of {n16} (order {2 * n16}): Markdown sheet | {fmt(sheet)} | "
          f"{fmt(sheet_json)} (its JSON) | {ratio(sheet, sheet_json)} | "
          f"{_mb(peak(sheet_cmds[1]))} |")
    print(f"| (f) symbolic chain of {nbig}: {big_outcome} | {fmt(big)} | {fmt(big_floor)} "
          f"(its floor) | {ratio(big, big_floor)} | {_mb(big_peak)} |")
    shutil.rmtree(tmp, ignore_errors=True)
    if quick:
        return 0
    print()
    print("| target (#17) | measured | limit | met |")
    print("|---|---|---|---|")
    missed = 0
    for what, x, base, limit in _targets(rows, key, imports, sheet, sheet_json, big, big_floor,
                                         big_peak):
        r = None if x is None or base is None else x / base
        ok = r is not None and r <= limit
        missed += not ok
        print(f"| {what} | {'—' if r is None else f'{r:.2f}'} | {limit:g} | "
              f"{'yes' if ok else '**no**'} |")
    return 1 if missed else 0


if __name__ == "__main__":
    sys.exit(main(quick="--quick" in sys.argv))
