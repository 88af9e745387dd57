"""Drawing and solving never import matplotlib, installed or not (it costs a
third of a second and writes a font cache under the user's home)."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

SCRIPT = """
import sys
import symdyn
from symdyn.presentation.schematics.drawing import schematic_svg
p = symdyn.load_problem("examples/ps3/problem1.toml")
assert schematic_svg(p).startswith("<svg")
symdyn.solve(p)
print("matplotlib" in sys.modules)
"""


def test_solving_and_drawing_leave_matplotlib_alone():
    done = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True,
                          cwd=ROOT, timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "False"
