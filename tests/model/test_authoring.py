"""Issue #13 §5, authoring: a `notes` key that is never printed, a problem
without outputs solves its state variables and says so, a problem without
a source prints no empty input vector, a declared parameter that nothing
uses is a warning naming it (and the element it was probably meant for)."""

import subprocess
import sys

from symdyn.model.problem import load_problem
from symdyn.presentation.writers.render import render_latex, render_markdown
from symdyn.solution.solve import solve

BASE = """title = "mass and damper"
notes = "AUTHOR ONLY: the answer is 5 - 5 exp(-2t/5)"
[parameters]
M = 5
b = 2
{extra}
[[element]]
kind = "mass"
name = "M"
nodes = ["1"]

[[element]]
kind = "damper"
name = "b"
nodes = ["1", "g"]
{source}
{tail}
"""
SOURCE = """
[[element]]
kind = "force_source"
name = "F"
nodes = ["g", "1"]
input = "step"
"""


def _problem(tmp_path, extra="F = 10", source=SOURCE, tail='[solve]\noutputs = ["v_M"]'):
    p = tmp_path / "p.toml"
    p.write_text(BASE.format(extra=extra, source=source, tail=tail))
    return p


def _sheets(path):
    sol = solve(load_problem(path))
    md = render_markdown(sol, None)[None]
    tex = render_latex(sol)
    return sol, md, tex


def test_notes_are_read_and_never_printed(tmp_path):
    sol, md, tex = _sheets(_problem(tmp_path))
    assert "AUTHOR ONLY" not in md and "AUTHOR ONLY" not in tex
    assert "v_M" in sol.outputs


def test_notes_must_be_text(tmp_path):
    p = _problem(tmp_path)
    p.write_text(p.read_text().replace('notes = "AUTHOR ONLY: the answer is 5 - 5 exp(-2t/5)"',
                                       "notes = 3"))
    proc = subprocess.run([sys.executable, "-m", "symdyn", "solve", str(p)],
                          capture_output=True, text=True)
    assert proc.returncode == 1 and "key notes: expected a string" in proc.stderr


def test_no_outputs_solves_every_state_variable_and_says_so(tmp_path):
    sol, md, tex = _sheets(_problem(tmp_path, tail=""))
    assert list(sol.outputs) == ["v_M"]          # the one state: the mass's velocity
    # by hand: M v' + b v = F, v(0) = 0 -> v = F/b (1 - exp(-b t / M))
    import sympy
    t = sympy.Symbol("t")
    v = sol.outputs["v_M"].response
    assert sympy.simplify(v - (5 - 5 * sympy.exp(-2 * t / 5)).subs(t, v.free_symbols.pop())) == 0
    assert "asks for no outputs" in md and "every state variable is solved" in tex


def test_no_source_prints_no_empty_input_vector(tmp_path):
    sol, md, tex = _sheets(_problem(tmp_path, extra="", source="",
                                    tail='[initial]\nv_M = 2\n[solve]\noutputs = ["v_M"]'))
    assert r"[\ ] [\ ]" not in md and r"[\ ] [\ ]" not in tex
    assert "(the system has no source)" in md
    # by hand: v = 2 exp(-b t / M)
    import sympy
    v = sol.outputs["v_M"].response
    t, = v.free_symbols
    assert sympy.simplify(v - 2 * sympy.exp(-2 * t / 5)) == 0


def test_an_unused_parameter_is_a_warning_naming_it(tmp_path):
    p = _problem(tmp_path, extra="F = 10\nK = 100\nzeta = 0.1")
    problem = load_problem(p)
    assert len(problem.warnings) == 2
    assert "parameters.K" in problem.warnings[0] and "'K' is used by no element" in \
        problem.warnings[0]
    assert "parameters.zeta" in problem.warnings[1]
    proc = subprocess.run([sys.executable, "-m", "symdyn", "solve", str(p), "-o",
                           str(tmp_path / "out.md")], capture_output=True, text=True)
    assert proc.returncode == 0
    assert proc.stderr.count("symdyn: warning:") == 2
    assert f"{p}:" in proc.stderr          # names the file and line


def test_a_parameter_meant_for_an_element_is_named(tmp_path):
    text = BASE.format(extra="F = 10\nK = 100", source=SOURCE + """
[[element]]
kind = "spring"
name = "k"
nodes = ["1", "g"]
""", tail='[solve]\noutputs = ["v_M"]')
    p = tmp_path / "p.toml"
    p.write_text(text)
    w, = load_problem(p).warnings
    assert "'K'" in w and "the element is named 'k'" in w


def test_parameters_used_through_other_parameters_are_used(tmp_path):
    p = _problem(tmp_path, extra='F = 10\nzeta = "1/5"\nwn = 2\nc = "2*zeta*wn*M"')
    p.write_text(p.read_text().replace('name = "b"\nnodes = ["1", "g"]',
                                       'name = "b"\nnodes = ["1", "g"]\nvalue = "c"'))
    assert load_problem(p).warnings == ()
