"""Issue #21: notebook display. Each record shows itself as a textbook
would, its figures inline (a notebook needs no files)."""

import base64
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import subprocess
import sys

import symdyn

# the README's route: the package's own names register the display
load_problem, solve = symdyn.load_problem, symdyn.solve

EX = Path(__file__).resolve().parents[3] / "examples"


def _svgs(md):
    """The inline SVG figures of a Markdown text, parsed (each must be well-formed)."""
    out = []
    for b64 in re.findall(r"\(data:image/svg\+xml;base64,([A-Za-z0-9+/=]+)\)", md):
        out.append(ET.fromstring(base64.b64decode(b64)))
    return out


def test_a_problem_shows_its_statement_and_graph():
    p = load_problem(EX / "ps3/problem1.toml")
    md = p._repr_markdown_()
    assert md.startswith("**Problem Set 3, Problem 1")
    assert "a step force F is applied to a mass M" in md
    assert len(_svgs(md)) == 1


def test_a_solution_shows_the_sheet_with_its_figures_inline():
    sol = solve(load_problem(EX / "ps3/problem1.toml"))
    md = sol._repr_markdown_()
    assert "## 1. Linear graph" in md and "### Output $v_{M}$" in md
    assert len(_svgs(md)) == 3                      # the system, the graph and the sketch
    assert ".svg)" not in md                         # no link to a file that is not there
    assert sol._repr_latex_().startswith("$$")


def test_an_output_shows_its_ode_response_and_sketch():
    res = solve(load_problem(EX / "ps3/problem1.toml")).outputs["v_M"]
    md = res._repr_markdown_()
    assert r"M \frac{d v_{M}}{dt} + b v_{M} = F" in md
    # by hand: v = F/b (1 - exp(-b t / M)) = 5 - 5 exp(-2t/5)
    assert r"v_{M}(t) = 5 - 5 e^{- \frac{2 t}{5}}" in md
    assert len(_svgs(md)) == 1


def test_a_verdict_shows_right_or_wrong_and_its_findings():
    p = load_problem(EX / "ps3/problem1.toml")
    assert symdyn.check_ode(p, "v_M", "5*v_M' + 2*v_M = F")._repr_markdown_() == "**Right.**"
    md = symdyn.check_ode(p, "v_M", "5*v_M' - 2*v_M = F")._repr_markdown_()
    assert md.startswith("**Wrong**: 1 issue with your ODE for v_M")
    assert "wrong sign" in md and "\n- " in md


def _fresh(code):
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True).stdout.split()


def test_import_symdyn_loads_no_sympy_until_the_api_is_used():
    assert _fresh("import sys, symdyn; print('sympy' in sys.modules); "
                  "symdyn.load_problem; print('sympy' in sys.modules)") == ["False", "True"]


def test_in_a_notebook_records_display_however_they_are_imported():
    # a kernel has IPython loaded before any user code runs
    code = ("import sys, types; sys.modules['IPython'] = types.ModuleType('IPython'); "
            "import symdyn; from symdyn.model.problem import Problem; "
            "print(hasattr(Problem, '_repr_markdown_'))")
    assert _fresh(code) == ["True"]
