"""The command line with the cyclic garbage collector three ways: on, off,
and on with the imported modules frozen out of its sight (gc.freeze, what
``symdyn`` does). Prints a table of median wall times over the benchmark
chain (symbolic and numeric, N = 8).

    python benchmarks/gc_modes.py
"""

import gc
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from chain import chain_toml  # noqa: E402

RUN = """
import gc, sys, time
import symdyn
from symdyn.presentation.writers.files import write_atomic
from symdyn.solution.solve import solve
from symdyn.model.problem import load_problem
mode = sys.argv[1]
if mode == "off":
    gc.disable()
elif mode == "frozen":
    gc.freeze()
t = time.perf_counter()
solve(load_problem(sys.argv[2]))
print(time.perf_counter() - t)
"""


def main(rounds=5):
    with tempfile.TemporaryDirectory() as tmp:
        files = {}
        for label, numeric in (("chain 8, symbolic", False), ("chain 8, numeric", True)):
            path = Path(tmp) / f"{label.split(',')[1].strip()}.toml"
            path.write_text(chain_toml(8, numeric))
            files[label] = path
        print("| problem | gc on (s) | gc off (s) | gc on, modules frozen (s) |")
        print("|---|---|---|---|")
        for label, path in files.items():
            times = {m: [] for m in ("on", "off", "frozen")}
            for _ in range(rounds):
                for m in times:
                    out = subprocess.run([sys.executable, "-c", RUN, m, str(path)],
                                         capture_output=True, text=True, check=True)
                    times[m].append(float(out.stdout))
            row = [f"{statistics.median(times[m]):.2f}" for m in ("on", "off", "frozen")]
            print(f"| {label} | " + " | ".join(row) + " |")


if __name__ == "__main__":
    gc.collect()
    main()
