"""The nonlinear stage next to the same equations integrated by hand (issue #27):
prints a Markdown table and exits 1 when the target is missed.

    python benchmarks/nonlinear.py

The problem (written into a temporary folder): a force ``F sin(w t)`` on mass
M1, held to ground by a hardening spring K1 (``k*x + k3*x**3``) and dry
friction f (kinetic F_k, static F_s); a linear spring K2 joins it to mass M2,
which a damper b holds to ground; M2 starts at 1 m/s, the rest at rest. Four
states (v_M1, x_K1, F_K2, v_M2), stick and slip within [solve] t_end = 10 s.
(M2 starts moving because from rest, with M1 stuck, x' = 0 and LSODA's steps
grow until they step over the break-free time: symdyn, and the same algorithm
by hand, then miss it; see docs/performance.md.)

1. ``python -m symdyn solve P.toml --format json`` (whole process, interpreter
   start included), and, in this process, ``simulate(model, 10)`` alone;
2. a process running a script written here by hand (the same four equations as
   Python functions, scipy's ``solve_ivp``, LSODA, rtol 1e-9, atol 1e-12, the
   same stick and slip events and mode switches, the same 401 samples), and
   its integration alone, timed inside it;
3. the linear analytic solve of the problem of the same size (K1 linear, no
   friction), ``python -m symdyn solve L.toml --format json``;

and, to show where the time goes, a process that only imports what symdyn's
nonlinear route imports (sympy, networkx, numpy, scipy.integrate), and the
stages of the nonlinear route in this process, each timed once.

Each process runs once as a warm-up, then once timed (the jobs in turn); each
in-process time is one run after a warm-up run. Wall times and CPU times
(a process's own user + system time, ``os.wait4``; ``time.process_time``
inside one) are both shown: on a shared machine the CPU times vary less.
Before any ratio is printed, symdyn's events (the JSON's and the in-process
simulation's) must be the hand script's, their times within EVENT_TOL, and
the final states within STATE_TOL. Issue #27's target: symdyn's whole
process within 3x the hand script's process, in wall time (a ratio from one
run).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT))

PY = sys.executable
#: Python caches bytecode as it would on a user's machine
ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
ENV["PYTHONPATH"] = str(ROOT)
TARGET = 3.0
T_END = 10.0
EVENT_TOL = 1e-6
STATE_TOL = 1e-5

#: the parameters, shared by the problem files and the hand script
P = dict(M1=1.0, M2=0.5, k=4.0, k3=2.0, k2=3.0, b=0.4, F=2.0, w=2.0, F_k=0.6, F_s=1.0)
V0_M2 = 1.0
STATES = ["v_M1", "x_K1", "F_K2", "v_M2"]

ELEMENTS = """
[[element]]
kind = "force_source"
name = "F"
nodes = ["g", "1"]
input = "sin"
frequency = "w"

[[element]]
kind = "mass"
name = "M1"
nodes = ["1"]

[[element]]
kind = "spring"
name = "K1"
nodes = ["1", "g"]
{k1}
{friction}
[[element]]
kind = "spring"
name = "K2"
nodes = ["1", "2"]
value = "k2"

[[element]]
kind = "mass"
name = "M2"
nodes = ["2"]

[[element]]
kind = "damper"
name = "b"
nodes = ["2", "g"]
"""

FRICTION = """
[[element]]
kind = "dry_friction"
name = "f"
nodes = ["1", "g"]
kinetic = "F_k"
static = "F_s"
"""


def problem_toml(nonlinear):
    params = dict(P) if nonlinear else {k: v for k, v in P.items() if k not in ("k3", "F_k", "F_s")}
    head = [f'title = "{"Stick-slip" if nonlinear else "Linear"} benchmark, 4 states"',
            'statement = "issue #27"', "", "[parameters]"]
    head += [f"{k} = {v!r}" for k, v in params.items()]
    body = ELEMENTS.format(k1='law = "k*x + k3*x**3"' if nonlinear else 'value = "k"',
                           friction=FRICTION if nonlinear else "")
    tail = ["[initial]", f"v_M2 = {V0_M2!r}", "", "[solve]",
            "outputs = [" + ", ".join(f'"{s}"' for s in STATES) + "]", f"t_end = {T_END:g}", ""]
    return "\n".join(head) + "\n" + body + "\n" + "\n".join(tail)


HAND = '''\
"""x' = f(x, u) of the benchmark's problem, by hand: mass M1 on a hardening spring
and dry friction, spring K2 to mass M2 on a damper; states v1, x1, F2, v2."""
import json, math, sys, time
import numpy as np
from scipy.integrate import solve_ivp

M1, M2, k, k3, k2, b = {M1!r}, {M2!r}, {k!r}, {k3!r}, {k2!r}, {b!r}
F, w, Fk, Fs = {F!r}, {w!r}, {F_k!r}, {F_s!r}
T_END, RTOL, ATOL = {T_END!r}, 1e-9, 1e-12


def hold(t, z):
    """The friction force that keeps M1 at rest."""
    v1, x1, F2, v2 = z
    return F * math.sin(w * t) - k * x1 - k3 * x1 ** 3 - F2


def sliding(s):
    def rhs(t, z):
        v1, x1, F2, v2 = z
        return [(hold(t, z) - s * Fk) / M1, v1, k2 * (v1 - v2), (F2 - b * v2) / M2]
    return rhs


def stuck(t, z):
    v1, x1, F2, v2 = z
    return [0.0, 0.0, -k2 * v2, (F2 - b * v2) / M2]


def stops(t, z):
    return z[0]


def breaks(t, z):
    return Fs - abs(hold(t, z))


stops.terminal = breaks.terminal = True
breaks.direction = -1


def run():
    z = np.array([0.0, 0.0, 0.0, {V0_M2!r}])
    grid = np.linspace(0.0, T_END, 401)
    t0, events, ts, ys = 0.0, [], [], []
    s = 0.0 if abs(hold(0.0, z)) <= Fs else math.copysign(1.0, hold(0.0, z))
    events.append((0.0, "sticks" if s == 0 else "slides"))
    while t0 < T_END:
        if s == 0:
            rhs, ev = stuck, breaks
        else:
            rhs, ev = sliding(s), stops
            stops.direction = -s
        t_eval = grid[(grid > t0) & (grid <= T_END)]
        sol = solve_ivp(rhs, (t0, T_END), z, method="LSODA", rtol=RTOL, atol=ATOL, events=[ev],
                        t_eval=np.concatenate([[t0], t_eval]) if not ts else t_eval)
        ts.append(sol.t)
        ys.append(sol.y)
        if sol.status != 1:
            break
        t0, z = float(sol.t_events[0][0]), sol.y_events[0][0].copy()
        if s == 0:
            s = math.copysign(1.0, hold(t0, z))
            events.append((t0, "breaks free"))
        else:
            z[0] = 0.0
            h = hold(t0, z)
            s = 0.0 if abs(h) <= Fs else math.copysign(1.0, h)
            events.append((t0, "sticks" if s == 0 else "reverses"))
    return events, np.concatenate(ts), np.concatenate(ys, axis=1)


run()                                   # warm-up
start, cpu = time.perf_counter(), time.process_time()
events, t, y = run()
seconds, cpu = time.perf_counter() - start, time.process_time() - cpu
json.dump({{"seconds": seconds, "cpu": cpu, "events": events, "final": list(y[:, -1]),
           "t_last": t[-1]}}, open(sys.argv[1], "w"))
'''


def timed(cmd):
    """(wall, CPU) seconds of one process, its CPU time (user + system) its own
    (``os.wait4``); raises on a failure."""
    with tempfile.TemporaryFile() as err:
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=err, cwd=ROOT, env=ENV)
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - t0
        if os.waitstatus_to_exitcode(status) != 0:
            err.seek(0)
            raise SystemExit(f"failed: {' '.join(map(str, cmd))}\n"
                             + err.read().decode(errors="replace"))
    return wall, usage.ru_utime + usage.ru_stime


def in_process(path):
    """symdyn's simulation alone: the model built, then simulate(model, 10)
    once to warm up and once timed; and the stages before it, each timed once."""
    from symdyn.model.problem import load_problem
    from symdyn.nonlinear.equations import nonlinear_model
    from symdyn.nonlinear.linearize import linearize
    from symdyn.nonlinear.operating import equilibria
    from symdyn.nonlinear.simulate import simulate
    stages = {}
    t = time.perf_counter()
    problem = load_problem(path)
    stages["read the problem"] = time.perf_counter() - t
    t = time.perf_counter()
    model = nonlinear_model(problem)
    stages["state equations (nonlinear_model)"] = time.perf_counter() - t
    t = time.perf_counter()
    points = equilibria(model)
    stages["equilibria"] = time.perf_counter() - t
    t = time.perf_counter()
    linearize(model, points[0])
    stages["linearization"] = time.perf_counter() - t
    simulate(model, T_END)
    t, cpu = time.perf_counter(), time.process_time()
    sim = simulate(model, T_END)
    stages["simulate(model, 10)"] = time.perf_counter() - t
    return sim, stages, time.process_time() - cpu


def same(label, events, final, hand):
    """Raise unless ``events`` [(t, what)] and ``final`` [state] are the hand script's."""
    want = hand["events"]
    got = [(t, what.split(" ", 1)[1]) for t, what in events]
    if [w for _, w in got] != [w for _, w in want]:
        raise SystemExit(f"{label}: events {got} differ from the hand script's {want}")
    dt = max(abs(a - b) for (a, _), (b, _) in zip(got, want))
    dx = max(abs(a - b) for a, b in zip(final, hand["final"]))
    if dt > EVENT_TOL or dx > STATE_TOL:
        raise SystemExit(f"{label}: event times differ by {dt:.3g} s, final states by {dx:.3g}")
    return dt, dx


def main():
    load = os.getloadavg()[0]
    work = Path(tempfile.mkdtemp(prefix="symdyn-nonlinear-bench-"))
    try:
        nl, lin, hand_py = work / "P.toml", work / "L.toml", work / "hand.py"
        nl.write_text(problem_toml(True))
        lin.write_text(problem_toml(False))
        hand_py.write_text(HAND.format(**P, T_END=T_END, V0_M2=V0_M2))
        jobs = {"symdyn": [PY, "-m", "symdyn", "solve", str(nl), "--format", "json",
                           "-o", str(work / "out.json"), "-q"],
                "hand": [PY, str(hand_py), str(work / "hand.json")],
                "linear": [PY, "-m", "symdyn", "solve", str(lin), "--format", "json",
                           "-o", str(work / "lin.json"), "-q"],
                "imports": [PY, "-c", "import sympy, networkx, numpy, scipy.integrate"]}
        for cmd in jobs.values():                 # warm-up round
            timed(cmd)
        runs = {name: timed(cmd) for name, cmd in jobs.items()}
        wall = {name: w for name, (w, _) in runs.items()}
        cpu = {name: c for name, (_, c) in runs.items()}
        hand = json.loads((work / "hand.json").read_text())
        out = json.loads((work / "out.json").read_text())["simulation"]
        sim, stages, sim_cpu = in_process(nl)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    final_json = [out["y"][s][-1] for s in STATES]
    final_sim = [sim.states[s][-1] for s in STATES]
    dt1, dx1 = same("symdyn solve (JSON)", [(e["t"], e["what"]) for e in out["events"]],
                    final_json, hand)
    dt2, dx2 = same("simulate()", sim.events, final_sim, hand)
    r_proc, r_sim = wall["symdyn"] / wall["hand"], stages["simulate(model, 10)"] / hand["seconds"]
    n_ev = len(hand["events"])
    r_cpu, r_sim_cpu = cpu["symdyn"] / cpu["hand"], sim_cpu / hand["cpu"]
    print("| job | whole process, wall (s) | its CPU time (s) | simulation alone, wall (s) "
          "| its CPU time (s) |")
    print("|---|---|---|---|---|")
    print(f"| 1. `symdyn solve P.toml --format json`: 4 states, dry friction, 10 s, "
          f"{n_ev} events; simulation alone: `simulate(model, 10)` | {wall['symdyn']:.2f} "
          f"| {cpu['symdyn']:.2f} | {stages['simulate(model, 10)']:.3f} | {sim_cpu:.3f} |")
    print(f"| 2. the same equations by hand: `solve_ivp`, LSODA, the same events and "
          f"tolerances | {wall['hand']:.2f} | {cpu['hand']:.2f} | {hand['seconds']:.3f} "
          f"| {hand['cpu']:.3f} |")
    print(f"| 1 / 2 | **{r_proc:.2f}×** | {r_cpu:.2f}× | {r_sim:.2f}× | {r_sim_cpu:.2f}× |")
    print(f"| 3. linear analytic solve of the same size (K1 linear, no friction) "
          f"| {wall['linear']:.2f} | {cpu['linear']:.2f} | — | — |")
    print(f"| the imports alone: `import sympy, networkx, numpy, scipy.integrate` "
          f"| {wall['imports']:.2f} | {cpu['imports']:.2f} | — | — |")
    print()
    print(f"Agreement with the hand script: the same {n_ev} events "
          f"({', '.join(w for _, w in hand['events'])}), times within {max(dt1, dt2):.1e} s, "
          f"final states within {max(dx1, dx2):.1e}.")
    print()
    print("| stage of the nonlinear route, in this process (first call, the imports it "
          "triggers included) | time (s) |")
    print("|---|---|")
    for name, s in stages.items():
        print(f"| {name} | {s:.3f} |")
    print(f"\n{os.cpu_count()} cores, load average {load:.1f} before the run, "
          f"{time.strftime('%Y-%m-%d')}.")
    ok = r_proc <= TARGET
    print(f"\ntarget (#27): symdyn's whole process at most {TARGET:g}× the hand script's: "
          f"{r_proc:.2f}× (wall), {'met' if ok else 'MISSED'} (CPU time {r_cpu:.2f}×; "
          f"the simulation alone {r_sim:.2f}×, CPU time {r_sim_cpu:.2f}×)")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
