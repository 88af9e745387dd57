"""Issue #30: the sheet as one self-contained HTML page (math as MathML,
figures inline SVG), the key's index.html, the notebook's HTML, hostile text
kept as text. Read with the standard library's HTML parser (htmlcheck.py);
the browser's view of the same pages is test_html_browser.py."""

import re
import sys
from pathlib import Path

import pytest

from symdyn.model.problem import load_problem
from symdyn.presentation.problemset.build import build_answer_key
from symdyn.presentation.writers.html_sheet import render_format, render_html
from symdyn.presentation.writers.mathml import split_top, tex_mathml
from symdyn.presentation.writers.render import render_markdown
from symdyn.solution.solve import solve

sys.path.insert(0, str(Path(__file__).resolve().parent))
from htmlcheck import Page, check_page  # noqa: E402

ROOT = Path(__file__).resolve().parents[3]
EXAMPLES = ROOT / "examples"
FOLDERS = ["ps3", "mechanical", "two-ports", "domains", "nonlinear"]
sys.path.insert(0, str(ROOT / "tests" / "cli"))


def test_a_fraction_and_an_aligned_display_in_mathml():
    # by hand: 1/(s+1) is one <mfrac> of a number over a row
    m = tex_mathml(r"\frac{1}{s + 1}")
    assert "<mfrac><mrow><mn>1</mn></mrow><mrow><mi>s</mi><mo>&#x0002B;</mo><mn>1</mn></mrow></mfrac>" in m
    # two aligned rows, each a right and a left cell and its tag apart
    m = tex_mathml(r"\begin{aligned}a &= b && \text{(1, M)} \\ c &= d && \text{(2, b)}"
                   r"\end{aligned}", True)
    assert m.count("<mtr>") == 2 and m.count("<mtd") == 6 and m.count('class="tag"') == 2
    assert m.count('class="r"') == 2 and m.count('class="l"') == 2
    assert "&amp;" not in m and 'display="block"' in m
    # a matrix inside a row keeps its own & and \\
    assert split_top(r"x &= \begin{bmatrix} 1 & 2 \\ 3 & 4 \end{bmatrix}", "&") == \
        ["x ", r"= \begin{bmatrix} 1 & 2 \\ 3 & 4 \end{bmatrix}"]
    # one-letter roman (a unit) stays upright; \_ inside text is an underscore
    assert "<mtext>s</mtext>" in tex_mathml(r"1\ \mathrm{s}")
    assert "a_b" in tex_mathml(r"\text{a\_b}") and "\\_" not in tex_mathml(r"\text{a\_b}")


def _figures(md_files):
    return sum(1 for p in md_files if p is not None and str(p).endswith(".svg"))


@pytest.mark.parametrize("folder", FOLDERS)
def test_every_example_sheet_is_a_clean_page(tmp_path, folder):
    """Every example as the key's page and the student's: no MathML error, no
    LaTeX left, every figure the Markdown sheet shows inline, labelled."""
    for path in sorted((EXAMPLES / folder).glob("*.toml")):
        if path.name == "index.toml":
            continue
        problem = load_problem(path)
        if problem.nonlinear:
            from symdyn.nonlinear.solve import solve_nonlinear
            from symdyn.presentation.writers.nonlinear import render_nonlinear
            sol = solve_nonlinear(problem)
            md = render_nonlinear(sol, "md", str(tmp_path / "s.md"))
        else:
            sol = solve(problem)
            md = render_markdown(sol, str(tmp_path / "s.md"))
        for audience in ("key", "student"):
            out = tmp_path / f"{path.stem}-{audience}.html"
            page_text = render_format(sol, "html", str(out), audience=audience)[out]
            page = check_page(page_text)
            assert "<script" not in page_text and "http://" not in page_text.replace(
                "http://www.w3.org/", "")
            if audience == "key":
                assert page_text.count("<svg") == _figures(md), path.name
                assert page.headings.count(2) >= 4          # the numbered sections
                assert "Linear graph" in page.text


def test_the_sheet_shows_the_same_steps_as_the_markdown(tmp_path):
    sol = solve(load_problem(EXAMPLES / "ps3/problem1.toml"))
    html = render_html(sol, str(tmp_path / "p1.html"))[tmp_path / "p1.html"]
    page = Page(html)
    for part in ("1. Linear graph", "2. Normal tree", "Elemental equations", "Continuity",
                 "4. Elimination", "Characteristic equation", "Key figures", "Checks"):
        assert part in page.text, part
    # the equations keep their numbers: (1, M) ... (5, loop of b)
    assert "(1,\u00a0M)" in page.text and "(5,\u00a0loop\u00a0of\u00a0b)" in page.text
    # by hand: v_M = 5 (1 - e^{-2t/5}); the final value 5 m/s is in the key figures
    assert re.search(r"<mn>5</mn>.*<mn>2</mn>.*<mn>5</mn>", html)
    assert "contents" in html and 'href="#1-linear-graph"' in html
    # no file is written beside the page: its figures are inside
    assert list(render_html(sol, str(tmp_path / "p1.html"))) == [tmp_path / "p1.html"]
    # to stdout: the same page
    assert render_html(sol)[None].startswith("<!DOCTYPE html>")


def test_the_built_key_has_an_index_and_one_page(tmp_path):
    build_answer_key(EXAMPLES / "ps3", tmp_path, formats=("html",))
    stems = ["example1_spring_mass", "example2_spring_mass_damper", "problem1", "problem2",
             "problem3", "problem4"]
    names = {p.name for p in tmp_path.iterdir()}
    assert {f"{s}.html" for s in stems} | {"index.html", "answer-key.html"} <= names
    assert not any(n.endswith((".svg", ".md")) for n in names)   # figures are inside
    index = check_page((tmp_path / "index.html").read_text(encoding="utf-8"),
                       allowed_links={f"{s}.html" for s in stems} | {"answer-key.html"})
    # the problems in the set's order (index.toml), each linked to its sheet
    sheets = [h for h in index.hrefs if h.endswith(".html") and h != "answer-key.html"]
    assert sheets[:6] == [f"{s}.html" for s in stems]
    assert "Summary of the answers" in index.text and index.text.count("input-output") >= 6
    key = check_page((tmp_path / "answer-key.html").read_text(encoding="utf-8"))
    # contents: the summary, each problem and its sections, each a link to its heading
    inpage = [h for h in key.hrefs if h.startswith("#")]
    assert "#summary" in inpage and "#problem1--problem-1--force-source-mass-and-damper" in inpage
    assert len(inpage) >= 6 * 6
    for s in stems:
        check_page((tmp_path / f"{s}.html").read_text(encoding="utf-8"))


def test_the_student_build_has_its_pages(tmp_path):
    build_answer_key(EXAMPLES / "ps3", tmp_path, formats=("html",), audience="student")
    names = {p.name for p in tmp_path.iterdir()}
    assert "problem-sheet.html" in names and "problem1-student.html" in names
    assert "index.html" not in names
    page = check_page((tmp_path / "problem-sheet.html").read_text(encoding="utf-8"))
    assert "Elimination" not in page.text      # no solution on a student's sheet


def test_hostile_text_never_reaches_the_page_as_markup(tmp_path):
    """The reliability tests' hostile names and statements (tests/cli/test_hostile_io.py):
    none of their elements, attributes or URLs is in the page's DOM."""
    from test_hostile_io import HTML_ATTACKS, ODD_NODES, TEX_ATTACKS, _problem
    attack = " ".join(HTML_ATTACKS + TEX_ATTACKS)
    cases = [(attack, attack, "1")] + [("Mass " + n, n, n) for n in ODD_NODES]
    for title, statement, node in cases:
        path = tmp_path / "p.toml"
        path.write_text(_problem(title=title, statement=statement, node=node),
                        encoding="utf-8")
        sol = solve(load_problem(path))
        for audience in ("key", "student"):
            html = render_html(sol, str(tmp_path / "p.html"), audience=audience)[
                tmp_path / "p.html"]
            page = Page(html)
            tags = {t for t, _ in page.elements}
            assert not tags & {"script", "img", "b", "iframe", "object", "embed", "link"}
            assert all(h.startswith("#") for h in page.hrefs), page.hrefs
            for _, attrs in page.elements:
                assert not any(k.startswith("on") or k == "src" for k in attrs)
                assert not any("javascript" in (v or "") or "alert" in (v or "")
                               for k, v in attrs.items() if k not in ("aria-label", "id"))
                assert all(re.fullmatch(r"[a-z0-9-]+", v) for k, v in attrs.items() if k == "id")
            # the text is there, as text
            if title == attack:
                assert "<script>alert(1)</script>" in page.text
                assert "javascript:alert(1)" in page.text


def test_the_notebook_shows_html():
    import symdyn
    p = symdyn.load_problem(EXAMPLES / "ps3/problem1.toml")
    sol = symdyn.solve(p)
    for obj, svgs in [(p, 1), (sol, 3), (sol.outputs["v_M"], 1),
                      (symdyn.analyze(p).graph, 1)]:
        html = obj._repr_html_()
        page = Page(html)
        assert "merror" not in html and html.count("<svg") == svgs
        assert {t for t, _ in page.elements} - {"div", "p", "strong", "span", "h1", "h2",
                                                "h3", "table", "thead", "tbody", "tr", "th",
                                                "td", "em"} <= set(
            __import__("htmlcheck").ALLOWED)
    v = symdyn.check_ode(p, "v_M", "5*v_M' - 2*v_M = F")
    assert "<strong>Wrong</strong>" in v._repr_html_() and "wrong sign" in v._repr_html_()
    assert symdyn.analyze(p).graph._repr_svg_().startswith("<svg")


def test_the_class_report_in_html():
    from symdyn.course.report import report_html
    md = "# Class report\n\n## p1: v_M, ODE\n\n- <script>alert(1)</script> `x<y`\n"
    page = check_page(report_html(md))
    assert "<script>alert(1)</script>" in page.text
    assert "script" not in {t for t, _ in page.elements}
