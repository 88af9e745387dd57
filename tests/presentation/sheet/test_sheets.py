"""Student sheets, keys without checks, and problem sets in order (issue #15,
"Student sheets and answer keys")."""

import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from symdyn.cli import main
from symdyn.errors import ProblemError, RenderError
from symdyn.model.problem import load_problem, problem_from_dict
from symdyn.presentation.problemset.build import build_answer_key
from symdyn.presentation.text.latex import ode_lines
from symdyn.presentation.problemset.order import problem_set, read_index
from symdyn.presentation.writers.render import SheetFigure, render_solution
from symdyn.presentation.sheet.content import sheet_context
from symdyn.solution.solve import solve

ROOT = Path(__file__).resolve().parents[3]
EXAMPLES = ROOT / "examples"
needs_tex = pytest.mark.skipif(shutil.which("pdflatex") is None, reason="TeX Live missing")

#: ps3/problem2 by hand: F_K = b (V - v_K) and dF_K/dt = K v_K, so
#: b dF_K/dt + K F_K = K b V; with b = 2, K = 4: dF_K/dt + 2 F_K = 4 V, tau = b/K = 0.5 s
P2_ODE = r"\frac{d F_{K}}{dt} + 2 F_{K} = 4 V"
#: ps3/problem1 by hand: M dv/dt + b v = F, tau = M/b = 2.5 s, v(inf) = F/b = 5
P1_ODE = r"5 \frac{d v_{M}}{dt} + 2 v_{M} = F"


def _copy(folder, name, as_name=None, first_lines=""):
    """An example problem copied into ``folder`` (``first_lines`` put at its head)."""
    folder.mkdir(exist_ok=True)
    text = (EXAMPLES / f"{name}.toml").read_text()
    path = folder / f"{as_name or name}.toml"
    path.write_text(first_lines + text)
    return path


def _solved(name, first_lines="", last_lines=""):
    text = first_lines + (EXAMPLES / f"{name}.toml").read_text() + last_lines
    import tomllib
    return solve(problem_from_dict(tomllib.loads(text), file=f"{name}.toml", text=text))


def _flat(text):
    """Display math without its alignment marks (to compare a summary's unaligned ODE)."""
    return text.replace("&", "")


# -- the problem file's keys ---------------------------------------------------

def _base():
    return {"title": "x", "parameters": {"M": 5, "b": 2, "F": 10},
            "element": [{"kind": "force_source", "name": "F", "nodes": ["g", "1"],
                         "input": "step"},
                        {"kind": "mass", "name": "M", "nodes": ["1"]},
                        {"kind": "damper", "name": "b", "nodes": ["1", "g"]}]}


def test_number_and_sheet_keys_are_read():
    assert problem_from_dict({**_base(), "number": 3}).number == "Problem 3"
    assert problem_from_dict({**_base(), "number": " Problem 3b "}).number == "Problem 3b"
    assert problem_from_dict(_base()).number is None
    assert problem_from_dict(_base()).student_graph is False
    assert problem_from_dict({**_base(), "sheet": {"student_graph": True}}).student_graph


@pytest.mark.parametrize("extra, match", [
    ({"number": True}, "key number: expected a whole number"),
    ({"number": 0}, "key number: expected a positive whole number"),
    ({"number": "two\nlines"}, "key number: expected a label of one line"),
    ({"number": 2.5}, "key number: expected a whole number"),
    ({"sheet": {"student_grahp": True}}, r"key sheet.student_grahp: unknown key .*did you mean "
                                         "'student_graph'"),
    ({"sheet": {"student_graph": "yes"}}, "key sheet.student_graph: expected true or false"),
    ({"sheet": 1}, r"key sheet: expected a \[sheet\] table"),
])
def test_bad_number_and_sheet_keys_are_named(extra, match):
    with pytest.raises(ProblemError, match=match):
        problem_from_dict({**_base(), **extra})


def test_a_bad_key_names_its_line(tmp_path):
    p = tmp_path / "p.toml"
    p.write_text((EXAMPLES / "ps3/problem1.toml").read_text().replace(
        "[parameters]", "number = false\n\n[parameters]", 1) + "\n[sheet]\nstudent_graph = 1\n")
    lines = p.read_text().splitlines()
    with pytest.raises(ProblemError) as err:
        load_problem(p)
    text = str(err.value)
    assert f"{p}:{lines.index('number = false') + 1}: key number" in text
    assert f"{p}:{lines.index('student_graph = 1') + 1}: key sheet.student_graph" in text


def test_the_schema_knows_the_new_keys():
    import jsonschema
    from symdyn.presentation.writers.problem_schema import problem_schema
    schema = problem_schema()
    jsonschema.validate({**_base(), "number": "Problem 2", "sheet": {"student_graph": True}},
                        schema)
    for bad in ({"number": True}, {"sheet": {"other": 1}}, {"sheet": {"student_graph": 1}}):
        with pytest.raises(jsonschema.ValidationError):
            jsonschema.validate({**_base(), **bad}, schema)


# -- the order of a problem set ------------------------------------------------

def _names(pset):
    return [e.path.name for e in pset.entries]


def test_without_index_or_numbers_the_order_is_the_file_names(tmp_path):
    for stem, name in (("c", "ps3/problem1"), ("a", "ps3/problem2"), ("b", "domains/rc_parallel")):
        _copy(tmp_path, name, stem)
    pset = problem_set(tmp_path)
    assert _names(pset) == ["a.toml", "b.toml", "c.toml"]
    assert pset.title is None and not pset.warnings and [e.number for e in pset.entries] == \
        [None] * 3


def test_number_keys_order_the_set_by_value_not_by_text(tmp_path):
    _copy(tmp_path, "ps3/problem1", "a", 'number = "Problem 10"\n')
    _copy(tmp_path, "ps3/problem2", "b", "number = 2\n")
    _copy(tmp_path, "domains/rc_parallel", "c", 'number = "Problem 9"\n')
    _copy(tmp_path, "ps3/problem3", "d")        # no number: last, with a warning
    pset = problem_set(tmp_path)
    assert _names(pset) == ["b.toml", "c.toml", "a.toml", "d.toml"]
    assert [e.number for e in pset.entries] == ["Problem 2", "Problem 9", "Problem 10", None]
    assert len(pset.warnings) == 1 and "d.toml" in pset.warnings[0]


def test_two_problems_with_one_number_are_refused(tmp_path):
    _copy(tmp_path, "ps3/problem1", "a", "number = 2\n")
    _copy(tmp_path, "ps3/problem2", "b", 'number = "problem 2"\n')
    with pytest.raises(ProblemError, match=r"b.toml: key number: the number 'problem 2' is also "
                                           r"that of .*a.toml"):
        problem_set(tmp_path)


INDEX = '''title = "Problem Set 3"

[[problem]]
file = "p2.toml"
number = "Problem 1"

[[problem]]
file = "p1.toml"
'''


def test_the_index_file_orders_and_numbers_the_set(tmp_path):
    _copy(tmp_path, "ps3/problem1", "p1", "number = 7\n")      # its own number, kept
    _copy(tmp_path, "ps3/problem2", "p2", "number = 9\n")      # the index's replaces it
    _copy(tmp_path, "domains/rc_parallel", "b_extra")
    _copy(tmp_path, "ps3/problem3", "a_extra")
    (tmp_path / "index.toml").write_text(INDEX)
    pset = problem_set(tmp_path)
    assert _names(pset) == ["p2.toml", "p1.toml", "a_extra.toml", "b_extra.toml"]
    assert [e.number for e in pset.entries] == ["Problem 1", "Problem 7", None, None]
    assert pset.title == "Problem Set 3"
    assert len(pset.warnings) == 1
    assert "a_extra.toml, b_extra.toml are not listed" in pset.warnings[0]
    assert "index.toml" in pset.warnings[0]


@pytest.mark.parametrize("text, match", [
    (INDEX.replace('file = "p1.toml"', 'file = "gone.toml"'),
     r"index.toml:8: key file: the problem file 'gone.toml' does not exist"),
    (INDEX.replace('number = "Problem 1"', 'numbr = "Problem 1"'),
     r"index.toml:5: key problem\[1\].numbr: unknown key 'numbr' \(did you mean 'number'\?\)"),
    (INDEX.replace('number = "Problem 1"', "number = true"),
     r"index.toml:5: key problem\[1\].number: expected a whole number"),
    (INDEX.replace('file = "p1.toml"', 'file = "p2.toml"'),
     r"index.toml:8: key problem\[2\].file: 'p2.toml' is listed twice \(also on line 4\)"),
    (INDEX.replace('file = "p1.toml"', 'file = "../p1.toml"'),
     r"index.toml:8: key problem\[2\].file: '../p1.toml' is not a problem file of this folder"),
    (INDEX.replace("title =", "titel ="), r"index.toml:1: key titel: unknown key"),
    ('title = "x"\n', r"index.toml: key problem: expected \[\[problem\]\] tables"),
    (INDEX.replace('file = "p1.toml"', 'file = "p1.toml'),
     r"index.toml:8: TOML syntax error"),
])
def test_a_bad_index_file_is_an_error_naming_file_line_and_key(tmp_path, text, match):
    _copy(tmp_path, "ps3/problem1", "p1")
    _copy(tmp_path, "ps3/problem2", "p2")
    (tmp_path / "index.toml").write_text(text)
    with pytest.raises(ProblemError, match=match):
        problem_set(tmp_path)


def test_every_fault_of_an_index_file_is_listed_at_once(tmp_path):
    (tmp_path / "index.toml").write_text(
        'titel = "x"\n[[problem]]\nfile = 3\n[[problem]]\nfile = "a.toml"\nnumber = 0\n')
    with pytest.raises(ProblemError) as err:
        read_index(tmp_path / "index.toml")
    text = str(err.value)
    assert ":1: key titel" in text and ":3: key problem[1].file" in text and \
        ":6: key problem[2].number" in text


def test_the_command_line_refuses_a_bad_index_in_one_line(tmp_path, capsys):
    _copy(tmp_path / "set", "ps3/problem1", "p1")
    (tmp_path / "set" / "index.toml").write_text('[[problem]]\nfile = "nope.toml"\n')
    assert main(["build", str(tmp_path / "set"), "-o", str(tmp_path / "out")]) == 1
    err = capsys.readouterr().err.strip()
    assert "index.toml:2: key file: the problem file 'nope.toml' does not exist" in err
    assert len(err.splitlines()) == 1 and not (tmp_path / "out").exists()


# -- the student's sheet -------------------------------------------------------

def test_a_student_sheet_asks_and_does_not_answer(tmp_path):
    sol = _solved("ps3/problem2")
    key = render_solution(sol, "md")[None]
    assert P2_ODE in _flat(key)                        # the key holds the answer ...
    ctx = sheet_context(sol)
    answers = []
    for o in ctx["outputs"]:
        answers += ode_lines(o["ode"]) + ode_lines(o["numeric_ode"])
    assert all(a in key for a in answers)
    md = render_solution(sol, "md", audience="student")[None]
    tex = render_solution(sol, "tex", audience="student")[None]
    for sheet in (md, tex):
        # ... the student's sheet the question: statement, given values, what to find
        assert "a velocity source $V$, reacting against ground, drives one end" in sheet
        assert "F_{K}" in sheet and "v_{K}" in sheet
        assert "the force through the spring $K$" in sheet
        assert "the velocity across the spring $K$" in sheet
        assert "V\\ u_s(t)" in sheet
        # and nothing of the answer: no ODE, response, key figure, check, graph, derivation
        assert P2_ODE not in _flat(sheet)
        for a in answers:
            assert a not in sheet and _flat(a) not in _flat(sheet)
        for word in ("Key figures", "Checks", "Linear graph", "Response", "Elemental",
                     "\\tau", "t_s", "e^{", "frac{d"):
            assert word not in sheet, word
    assert "The system." in tex     # the drawing of the system, its only figure (no file: no md one)
    assert "| $K$ | $4$ |" in md and "$b = 2$" in tex


def test_the_linear_graph_is_shown_only_when_the_problem_file_asks(tmp_path):
    plain = render_solution(_solved("ps3/problem1"), "md", str(tmp_path / "a.md"),
                            audience="student")
    assert sorted(p.name for p in plain) == ["a-figure.svg", "a.md"]     # the drawing only
    graph = "\n[sheet]\nstudent_graph = true\n"
    shown = render_solution(_solved("ps3/problem1", last_lines=graph), "md",
                            str(tmp_path / "b.md"), audience="student")
    assert sorted(p.name for p in shown) == ["b-figure.svg", "b-graph.svg", "b.md"]
    assert "(b-graph.svg)" in shown[tmp_path / "b.md"]
    assert shown[tmp_path / "b-graph.svg"].lstrip().startswith("<svg")
    tex = render_solution(_solved("ps3/problem1", last_lines=graph), "tex",
                          audience="student")[None]
    assert "tikzpicture" in tex and "Linear graph." in tex


SVG = ('<svg xmlns="http://www.w3.org/2000/svg" width="40" height="20">'
       '<rect x="1" y="1" width="38" height="18" fill="none" stroke="black"/></svg>\n')


def test_the_problems_figure_is_shown_from_its_one_slot(tmp_path):
    sol = _solved("ps3/problem1")
    files = render_solution(sol, "md", str(tmp_path / "s.md"), audience="student",
                            figure=SheetFigure(svg=SVG, caption="Mass and damper."))
    assert files[tmp_path / "s-figure.svg"] == SVG
    assert "![Mass and damper.](s-figure.svg)" in files[tmp_path / "s.md"]
    named = render_solution(sol, "md", str(tmp_path / "t.md"), audience="student",
                            figure=SheetFigure(svg_file="drawn.svg"))
    assert list(named) == [tmp_path / "t.md"] and "(drawn.svg)" in named[tmp_path / "t.md"]
    tikz = r"\begin{tikzpicture}\draw (0,0) rectangle (2,1);\end{tikzpicture}"
    tex = render_solution(sol, "tex", audience="student", figure=SheetFigure(tikz=tikz))[None]
    assert tikz in tex
    tex = render_solution(sol, "tex", audience="student",
                          figure=SheetFigure(pdf_file="drawn.pdf"))[None]
    assert r"\includegraphics" in tex and "{drawn.pdf}" in tex
    with pytest.raises(RenderError, match="only as TikZ"):
        render_solution(sol, "pdf", str(tmp_path / "s.pdf"), audience="student",
                        figure=SheetFigure(pdf_file="drawn.pdf"))
    with pytest.raises(RenderError, match="not a plain file name"):
        SheetFigure(svg_file="../x.svg")
    without = render_solution(sol, "md", str(tmp_path / "u.md"), audience="student")
    # without one, the figure is the drawing of the system (symdyn draw's)
    from symdyn.presentation.schematics.drawing import schematic_svg
    assert "![The system.](u-figure.svg)" in without[tmp_path / "u.md"]
    assert without[tmp_path / "u-figure.svg"] == schematic_svg(sol.problem)


def test_a_students_json_holds_the_question_only():
    data = json.loads(render_solution(_solved("ps3/problem2"), "json",
                                      audience="student")[None])
    assert data["audience"] == "student"
    assert {g["name"]: g.get("value") for g in data["given"] if g["what"] == "parameter"} == \
        {"b": "2", "K": "4", "V": "10"}
    assert [(o["variable"], o["quantity"], o["unit"]) for o in data["outputs"]] == \
        [("F_K", "force", "N"), ("v_K", "velocity", "m/s")]
    text = json.dumps(data)
    for key in ("ode", "response", "key_figures", "checks", "state_space", "sketch",
                "transfer_functions", "order"):
        assert f'"{key}"' not in text, key


def test_the_command_line_writes_a_student_sheet(tmp_path, capsys):
    problem = _copy(tmp_path, "ps3/problem1", "p", "number = 4\n")
    assert main(["solve", str(problem), "--audience", "student"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("# Problem 4 — ") and "the velocity of the mass $M$ (m/s)" in out
    assert P1_ODE not in _flat(out) and "Checks" not in out


def test_an_unknown_audience_is_refused():
    with pytest.raises(RenderError, match="unknown audience 'teacher'"):
        render_solution(_solved("ps3/problem1"), "md", audience="teacher")


# -- a key without its checks --------------------------------------------------

def test_no_checks_leaves_the_verification_lines_out(tmp_path, capsys):
    sol = _solved("ps3/problem2")
    with_md, without_md = (render_solution(sol, "md", checks=c)[None] for c in (True, False))
    with_tex, without_tex = (render_solution(sol, "tex", checks=c)[None] for c in (True, False))
    gone = [ln for ln in with_md.splitlines() if ln not in without_md.splitlines()]
    assert len(gone) == 2 and all(ln.startswith("**Checks**") for ln in gone)
    assert "residual" in with_md and "residual" not in without_md
    assert with_tex.count("\\paragraph{Checks}") == 2 and "Checks" not in without_tex
    # everything else stays: the answer
    assert P2_ODE in _flat(without_md) and "Key figures" in without_md
    problem = _copy(tmp_path, "ps3/problem1", "p")
    assert main(["solve", str(problem), "--no-checks"]) == 0
    out = capsys.readouterr().out
    assert "Checks" not in out and P1_ODE in _flat(out)


# -- the answer key of a problem set --------------------------------------------

def _set(tmp_path):
    folder = tmp_path / "set"
    _copy(folder, "ps3/problem1", "p1")
    _copy(folder, "ps3/problem2", "p2")
    (folder / "index.toml").write_text(INDEX)
    return folder


def _sections(md):
    """The key's parts between its rules (---)."""
    return md.split("\n---\n")


def test_the_key_is_in_order_with_contents_and_a_summary(tmp_path):
    folder = _set(tmp_path)
    out = tmp_path / "key"
    build_answer_key(folder, out, formats=("md",))
    md = (out / "answer-key.md").read_text()
    head, first, second = _sections(md)
    assert head.startswith("# Answer key: Problem Set 3\n")
    contents = re.findall(r"^\d+\. \[(.*?)\]\(#(.*?)\)$", head, flags=re.M)
    assert [c[0] for c in contents] == ["Problem 1 — Velocity source, damper and spring",
                                        "Force source, mass and damper"]
    # each link is the anchor of its part's heading
    for (text, target), part in zip(contents, (first, second)):
        heading = part.strip().splitlines()[0]
        assert heading == f"## {text}"
        assert target == re.sub(r"[^a-z0-9 -]", "", text.lower()).strip().replace(" ", "-")
    assert "Velocity source, damper and spring" in first        # p2 first, as indexed
    # the summary: per output the sheet's own ODE and key figures
    summary = head.split("## Summary")[1]
    rows = re.findall(r"^\| \$(.+?)\$ \| \$(.+?)\$ \| (.*) \|$", summary, flags=re.M)
    assert [r[0] for r in rows] == ["F_{K}", "v_{K}", "v_{M}"]
    assert rows[0][1] == P2_ODE and rows[2][1] == P1_ODE           # by hand
    for output, ode, figures in rows:
        part = first if output != "v_{M}" else second
        assert ode in _flat(part)                                  # the same ODE string
        tau = re.search(r"\\tau = ([0-9.]+)", figures).group(1)
        assert f"\\tau = {tau}" in part
    assert "\\tau = 0.5\\" in rows[0][2] and "\\tau = 2.5\\" in rows[2][2]
    assert re.search(r"final value: \$5(\\ \\mathrm\{m/s\})?\$", rows[2][2])   # F/b = 10/2
    # the sheets themselves carry the number too
    assert (out / "p2.md").read_text().startswith("# Problem 1 — ")


def test_the_students_problem_sheet_has_no_summary_and_no_answers(tmp_path):
    folder = _set(tmp_path)
    out = tmp_path / "students"
    written = build_answer_key(folder, out, formats=("md", "json"), audience="student")
    names = sorted(Path(p).name for p in written if Path(p).name != ".symdyn-build.json")
    assert names == ["p1-student-figure.svg", "p1-student.json", "p1-student.md",
                     "p2-student-figure.svg", "p2-student.json", "p2-student.md",
                     "problem-sheet.md"]
    md = (out / "problem-sheet.md").read_text()
    assert md.startswith("# Problem Set 3\n")
    assert md.index("a velocity source $V$, reacting") < md.index("a force source $F$, reacting")
    assert "Summary" not in md and P1_ODE not in _flat(md) and P2_ODE not in _flat(md)
    assert "Key figures" not in md and "Checks" not in md


def test_build_no_checks_and_the_warnings_on_the_command_line(tmp_path, capsys):
    folder = _set(tmp_path)
    _copy(folder, "domains/rc_parallel", "extra")
    out = tmp_path / "key"
    assert main(["build", str(folder), "-o", str(out), "--formats", "md", "--no-checks"]) == 0
    err = capsys.readouterr().err
    assert "symdyn: warning: " in err and "extra.toml is not listed" in err
    md = (out / "answer-key.md").read_text()
    assert "Checks" not in md and "Checks" not in (out / "p1.md").read_text()
    assert md.index("Velocity source, damper and spring") < md.index("parallel RC")
    assert main(["build", str(folder), "-o", str(out), "--formats", "md", "--audience",
                 "student", "-q"]) == 0
    assert (out / "problem-sheet.md").is_file() and (out / "p1-student.md").is_file()
    assert "Checks" not in (out / "p1.md").read_text()          # the key's sheet untouched


@needs_tex
def test_the_pdf_key_and_problem_sheet_compile(tmp_path):
    """The key (contents, summary page, a page per problem) and the students'
    problem sheet compile, with no line wider than the page."""
    from symdyn.presentation.writers.render import compile_pdf
    folder = _set(tmp_path)
    build_answer_key(folder, tmp_path / "key", formats=("tex",))
    build_answer_key(folder, tmp_path / "students", formats=("tex",), audience="student")
    pages = []
    for tex in (tmp_path / "key" / "answer-key.tex", tmp_path / "students" / "problem-sheet.tex"):
        pdf, log = compile_pdf(tex.read_text(), with_log=True)
        assert pdf.startswith(b"%PDF")
        overfull = [float(w) for w in re.findall(r"Overfull \\hbox \((\d+\.?\d*)pt too wide",
                                                 log) if float(w) > 1.0]
        assert overfull == [], (tex.name, overfull)
        if shutil.which("pdftotext"):
            path = tmp_path / (tex.stem + ".pdf")
            path.write_bytes(pdf)
            text = subprocess.run(["pdftotext", "-layout", str(path), "-"], capture_output=True,
                                  text=True, check=True).stdout
            pages.append(text.split("\f"))
    if pages:
        key, students = pages
        assert "Contents" in key[0] and "Problem 1" in key[0] and "Summary" in key[0]
        assert key[1].lstrip().startswith("Summary")
        assert "Problem 1" in key[2]            # each problem on a page of its own
        assert "Contents" in students[0]
        assert "velocity source V" in students[1] and "force source F" in students[2]
        assert "Key figures" not in "".join(students)


def test_no_latex_is_assembled_in_student_py():
    """The student sheet's context is data too: its LaTeX comes from the templates."""
    import ast
    tree = ast.parse((ROOT / "symdyn" / "presentation" / "sheet" / "student.py").read_text())
    docs = {id(n.body[0].value) for n in ast.walk(tree)
            if isinstance(n, (ast.Module, ast.FunctionDef, ast.ClassDef)) and n.body
            and isinstance(n.body[0], ast.Expr) and isinstance(n.body[0].value, ast.Constant)}
    bad = [n.value for n in ast.walk(tree) if isinstance(n, ast.Constant)
           and isinstance(n.value, str) and id(n) not in docs
           and re.search(r"\\[A-Za-z]|\$|&=|[_^]\{", n.value)]
    assert not bad, bad


def test_an_index_that_is_a_fifo_is_refused_unopened(tmp_path):
    """The index file is read as a problem file is (one reader): a FIFO is
    refused at once (opening it for reading would block)."""
    import os
    fifo = tmp_path / "index.toml"
    os.mkfifo(fifo)
    with pytest.raises(ProblemError, match="not a regular file"):
        read_index(fifo)
