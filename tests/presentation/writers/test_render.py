"""Sheets: templates, Markdown, LaTeX and PDF, the answer key, solutions/."""

import re
import shutil
from pathlib import Path

import pytest

from symdyn.presentation.problemset.build import build_answer_key
from symdyn.presentation.text.latex import name_latex
from symdyn.model.problem import load_problem
from symdyn.presentation.writers.render import (compile_pdf, environment, pdf_digest, render_latex,
                           render_markdown, tex_digest)
from symdyn.solution.solve import solve
from conftest import EXAMPLE_NAMES

ROOT = Path(__file__).resolve().parents[3]
EXAMPLES = ROOT / "examples"
SOLUTIONS = ROOT / "solutions"
#: the title solutions/ is built with (README: how to regenerate solutions/)
KEY_TITLE = "symdyn worked examples: answer key"
needs_tex = pytest.mark.skipif(shutil.which("pdflatex") is None, reason="TeX Live missing")
#: the solutions/ folders that hold the HTML pages beside the PDF (the seed set's)
HTML_FOLDERS = ("ps3",)


def _sol(name):
    return solve(load_problem(EXAMPLES / f"{name}.toml"))


def test_names_print_as_a_textbook_does():
    assert name_latex("Omega_J") == r"\Omega_{J}"
    assert name_latex("T_b1") == r"T_{b_{1}}"
    assert name_latex("b1") == "b_{1}"


def test_markdown_sheet_has_every_part(tmp_path):
    files = render_markdown(_sol("ps3/problem1"), str(tmp_path / "p1.md"))
    md = files[tmp_path / "p1.md"]
    for part in ("Linear graph", "Normal tree", "Elemental equations", "Continuity",
                 "Compatibility", "Elimination", "Solution", "Key figures", "Checks"):
        assert part in md
    # the answer, printed as a textbook prints it
    assert r"M \frac{d v_{M}}{dt} + b v_{M} &= F" in md
    # v = (F/b)(1 - e^{-bt/M}) = 5 (1 - e^{-2t/5}), grouped as a textbook writes it
    assert "5 \\left(1 - e^{- \\frac{2 t}{5}}\\right)" in md
    assert (tmp_path / "p1-graph.svg") in files and (tmp_path / "p1-v_M.svg") in files
    # no sympy artefacts
    assert "Heaviside" not in md and "1.0 " not in md and "Derivative" not in md
    assert not re.search(r"\d\.\d{6,}", md)


def test_problem2_sheet_explains_the_jump():
    md = render_markdown(_sol("ps3/problem2"), None)[None]
    assert "jumps from $0$ at $0^-$ to $10$" in md


def test_user_templates_override_the_shipped_ones(tmp_path):
    (tmp_path / "sheet.md.j2").write_text("custom {{ s.title }}\n")
    md = render_markdown(_sol("ps3/problem1"), None, templates=str(tmp_path))[None]
    assert md.startswith("custom ")


def test_templates_are_strict():
    import jinja2
    env = environment()
    with pytest.raises(jinja2.UndefinedError):
        env.from_string("{{ nothing.here }}").render()


def test_output_is_deterministic():
    a = render_latex(_sol("ps3/problem3"))
    b = render_latex(_sol("ps3/problem3"))
    assert a == b


@needs_tex
@pytest.mark.parametrize("name", ["ps3/problem2", "mechanical/quarter_car", "mechanical/nise_2dof",
                                  "mechanical/dependent_series_springs", "domains/rlc_series",
                                  "frequency/base_excited"])
def test_pdf_compiles_without_overfull_boxes(name):
    pdf, log = compile_pdf(render_latex(_sol(name)), name, with_log=True)
    assert pdf.startswith(b"%PDF")
    assert "Overfull \\hbox" not in log, re.findall(r"Overfull \\hbox.*", log)[:3]


@pytest.mark.parametrize("folder", ["ps3", "mechanical", "two-ports", "domains", "nonlinear",
                                    "routes", "frequency"])
def test_committed_solutions_are_fresh(tmp_path, folder):
    """solutions/FOLDER is what `symdyn build examples/FOLDER -o solutions/FOLDER` writes."""
    from symdyn.presentation.problemset.cache import CACHE_NAME
    # the seed set's key is committed as HTML too (issue #30)
    html = ("html",) if folder in HTML_FOLDERS else ()
    build_answer_key(EXAMPLES / folder, tmp_path, formats=("md", "tex", "json") + html)
    # the rebuild record (.symdyn-build.json) is the build's own, not a sheet: not committed
    fresh = {p.name: p.read_bytes() for p in tmp_path.iterdir() if p.name != CACHE_NAME}
    suffixes = (".md", ".tex", ".svg", ".json") + tuple(f".{f}" for f in html)
    committed = {p.name: p.read_bytes() for p in (SOLUTIONS / folder).iterdir()
                 if p.suffix in suffixes and p.name != CACHE_NAME}
    assert sorted(fresh) == sorted(committed), "regenerate solutions/ (see the README)"
    # the key's contents list is typeset from its sheets' page counts when the
    # PDFs are built (solutions/ has them; this build, for speed, has not), else
    # it is \tableofcontents: the rest of the key is compared line for line
    name = "answer-key.tex"
    fresh[name], committed[name] = (_without_contents(d[name]) for d in (fresh, committed))
    stale = [n for n in fresh if fresh[n] != committed[n]]
    assert not stale, f"stale sheets (regenerate them): {stale}"


def _without_contents(tex):
    drop = ("\\contentsline", "\\section*{\\contentsname}", "\\tableofcontents",
            "\\addcontentsline")
    return b"\n".join(ln for ln in tex.splitlines()
                      if ln.strip() and not ln.decode().startswith(drop))


def test_committed_pdfs_match_their_latex():
    pdfs = sorted(SOLUTIONS.glob("*/*.pdf"))
    assert len(pdfs) >= 30
    for pdf in pdfs:
        tex = (pdf.parent / f"{pdf.stem}.tex").read_text(encoding="utf-8")
        assert pdf_digest(pdf.read_bytes()) == tex_digest(tex), f"{pdf.name} is stale"


def test_svg_labels_and_ticks():
    """The SVG writer's pieces, against hand-written expectations."""
    import xml.etree.ElementTree as ET

    from symdyn.presentation.figures.svg import Canvas, label_runs, math_runs, nice_ticks, tick_text
    runs = math_runs(r"\Omega_{J}")
    assert [(r.text, r.italic, r.level) for r in runs] == [("Ω", False, 0), ("J", True, -1)]
    runs = math_runs(r"\dot{x}_{\mathrm{in}}")
    assert [(r.text, r.italic, r.level) for r in runs] == [("x\u0307", True, 0), ("in", False, -1)]
    assert [r.text for r in label_runs("$v_{M}$ (m/s)")] == ["v", "M", " (m/s)"]
    assert nice_ticks(0, 3.6) == [0, 0.5, 1, 1.5, 2, 2.5, 3, 3.5]
    assert tick_text([0, 0.5, 1.0]) == ["0.0", "0.5", "1.0"]
    assert tick_text([-2, 0, 2]) == ["\u22122", "0", "2"]
    cv = Canvas(100, 50)
    cv.text(10, 20, label_runs("$a < b$ & c"), anchor="middle")
    root = ET.fromstring(cv.svg())            # well-formed, text escaped
    assert "a" in "".join(root.itertext()) and "&" in "".join(root.itertext())


def test_figures_are_well_formed_svg(tmp_path):
    import xml.etree.ElementTree as ET
    from symdyn.model.problem import load_problem
    from symdyn.presentation.writers.render import render_markdown
    from symdyn.solution.solve import solve
    sol = solve(load_problem(EXAMPLES / "mechanical/quarter_car.toml"))
    files = render_markdown(sol, tmp_path / "q.md")
    svgs = [p for p in files if str(p).endswith(".svg")]
    assert len(svgs) == 4                     # the system, the graph and two sketches
    for p in svgs:
        root = ET.fromstring(files[p])
        assert root.tag.endswith("svg")
        texts = "".join(root.itertext())
        if str(p).endswith("-system.svg"):    # the drawing of the system: its masses named
            assert "m" in texts and "k" in texts
            continue
        assert ("t (s)" in texts) if "-x_" in str(p) or "-v_" in str(p) else ("g (" in texts)


def test_build_in_parallel_writes_the_same_key(tmp_path):
    """`symdyn build --jobs 2` solves the problems in worker processes; the
    answer key and every sheet are the same bytes as with one process."""
    import shutil

    from symdyn.presentation.problemset.build import build_answer_key
    src = tmp_path / "set"
    src.mkdir()
    for name in ("ps3/problem1", "ps3/problem2", "domains/rc_parallel"):
        shutil.copy(EXAMPLES / f"{name}.toml", src)
    one = build_answer_key(src, tmp_path / "one", formats=("md", "json"), jobs=1)
    two = build_answer_key(src, tmp_path / "two", formats=("md", "json"), jobs=2)
    names = sorted(Path(p).name for p in one)
    assert names == sorted(Path(p).name for p in two) and "answer-key.md" in names
    for n in names:
        assert (tmp_path / "one" / n).read_bytes() == (tmp_path / "two" / n).read_bytes(), n


def _literals(path):
    """The string literals of a module (f-string pieces included), docstrings left out."""
    import ast
    tree = ast.parse(path.read_text())
    docs = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.FunctionDef, ast.ClassDef, ast.AsyncFunctionDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                docs.add(id(body[0].value))
    return [n.value for n in ast.walk(tree) if isinstance(n, ast.Constant)
            and isinstance(n.value, str) and id(n) not in docs]


#: what LaTeX assembled as a string looks like: a command, math delimiters,
#: an alignment point, a braced sub- or superscript
LATEX_BITS = re.compile(r"\\[A-Za-z]|\$|&=|[_^]\{")


def test_no_latex_is_assembled_in_sheet_py():
    """The sheet's context is sympy objects, names and records: the LaTeX
    comes from the printer's filters in the templates (issue #12, item 8)."""
    bad = [s for s in _literals(ROOT / "symdyn" / "presentation" / "sheet" / "content.py")
           if LATEX_BITS.search(s)]
    assert not bad, bad


@pytest.mark.parametrize("name", ["ps3/problem2", "two-ports/dc_motor_gear", "mechanical/dependent_series_springs"])
def test_sheet_context_holds_no_latex(name):
    from symdyn.presentation.sheet.content import sheet_context
    ctx = sheet_context(_sol(name))
    found = []

    def walk(x, where):
        if isinstance(x, str):
            if LATEX_BITS.search(x):
                found.append((where, x))
        elif isinstance(x, dict):
            for k, v in x.items():
                walk(v, f"{where}.{k}")
        elif isinstance(x, (list, tuple)):
            for i, v in enumerate(x):
                walk(v, f"{where}[{i}]")

    for key, value in ctx.items():
        if key not in ("title", "statement"):         # the user's own text
            walk(value, key)
    assert not found, found[:5]


def _structure_md(md):
    heads = [re.sub(r"^#+ ", "", x) for x in md.splitlines() if x.startswith("#")]
    leads = re.findall(r"^\*\*(.+?)\*\*", md, flags=re.M)
    displays = md.count("$$") // 2
    return heads[1:], leads, displays, md.count("&=")


def _structure_tex(tex):
    heads = re.findall(r"^\\(?:sub)*section\*\{(.*)\}$", tex, flags=re.M)
    # the lead-in's text, braces of its math included (two levels deep)
    leads = re.findall(r"^\\paragraph\{((?:[^{}]|\{(?:[^{}]|\{[^{}]*\})*\})*)\}", tex, flags=re.M)
    displays = sum(tex.count(x) for x in ("\\begin{align*}", "\\[", "\\begin{equation*}"))
    # a one-line response is boxed in LaTeX, an aligned line in Markdown
    return heads[1:], leads, displays, tex.count("&=") + tex.count("\\boxed{")


@pytest.mark.parametrize("name", EXAMPLE_NAMES)
def test_markdown_and_latex_say_the_same_things(name):
    """One body for both formats: the same headings, lead-ins, displays and
    aligned equations, in the same order."""
    sol = _sol(name)
    md = render_markdown(sol, None)[None]
    tex = render_latex(sol)
    a, b = _structure_md(md), _structure_tex(tex)
    assert a[0] == b[0], "headings"
    assert a[1] == b[1], "lead-ins"
    assert a[2:] == b[2:], "display equations"
    assert len(a[0]) >= 5 and a[2] >= 4


def test_user_dialect_overrides_the_shipped_one(tmp_path):
    """A user folder may replace one partial (here the Markdown dialect's
    lead-in) and keep the shipped body."""
    from symdyn.presentation.writers.render import shipped_templates
    text = (shipped_templates() / "_md.j2").read_text()
    (tmp_path / "_md.j2").write_text(text.replace(
        "{% macro lead(text) %}**{{ text }}**{% endmacro %}",
        "{% macro lead(text) %}__{{ text }}__{% endmacro %}"))
    md = render_markdown(_sol("ps3/problem1"), None, templates=str(tmp_path))[None]
    assert "__Elemental equations__" in md and "**Elemental equations**" not in md
    assert "## 1. Linear graph" in md
