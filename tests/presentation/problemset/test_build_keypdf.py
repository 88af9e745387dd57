"""The PDF answer key as a reader sees it (#17 target 2: the key's PDF is a
body document compiled beside the sheets, then a front pass that includes
its pages). Everything is read back from the PDF itself (poppler's
pdftotext and pdftohtml, the PDF's own /PageLabels), not from symdyn's
bookkeeping: the contents list's numbers are the numbers printed on the
pages where the problems begin, its links and the PDF outline land there,
the viewer's page labels are the printed numbers, and the one-file .tex
written beside it compiles alone to the same pages."""

from __future__ import annotations

import re
import shutil
import subprocess
import zlib
from pathlib import Path

import pytest

import symdyn.presentation.problemset.key_pdf as keypdf
import symdyn.presentation.writers.render as render
from symdyn.errors import RenderError
from symdyn.presentation.problemset.build import build_answer_key
from symdyn.presentation.writers.render import pdf_digest, render_template, tex_digest
from symdyn.presentation.writers.tex import run_latex

EX = Path(__file__).resolve().parents[3] / "examples"
#: three small problems with short titles (one line each in the contents)
PROBLEMS = ("rc_parallel", "fluid_tank", "problem1")
pytestmark = pytest.mark.skipif(
    any(shutil.which(t) is None for t in ("pdflatex", "pdftotext", "pdftohtml")),
    reason="TeX Live or poppler missing")


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """The three problems' key (md, tex, pdf) built once with --jobs 1."""
    tmp = tmp_path_factory.mktemp("keypdf")
    src = tmp / "src"
    src.mkdir()
    for name in PROBLEMS:
        shutil.copy(next(EX.glob(f"*/{name}.toml")), src)
    out = tmp / "out"
    build_answer_key(src, out, formats=("md", "tex", "pdf"), jobs=1)
    return src, out


def _title(src, name):
    return re.search(r'(?m)^title\s*=\s*"([^"]+)"', (src / f"{name}.toml").read_text()).group(1)


def _titles(src):
    return [_title(src, n) for n in PROBLEMS]


def _pages(pdf):
    """Each page's text (pdftotext -layout), in order."""
    text = subprocess.run(["pdftotext", "-layout", str(pdf), "-"], capture_output=True,
                          text=True, check=True).stdout
    return text.split("\f")[:-1]


def _printed(page):
    """The number printed at the foot of a page (its last line)."""
    return [ln.strip() for ln in page.splitlines() if ln.strip()][-1]


def _flat(text):
    return " ".join(text.split())


def _contents(pages, titles):
    """``{title: number}`` of the contents list (the first page)."""
    lines = pages[0].splitlines()
    assert "Contents" in pages[0]
    out = {}
    for title in titles:
        line = next(ln for ln in lines if title[:30] in ln)
        out[title] = int(re.search(r"(\d+)\s*$", line).group(1))
    return out


def _begins(pages, title):
    """The index of the first page numbered in arabic whose text holds ``title``."""
    return next(i for i, p in enumerate(pages)
                if _printed(p).isdigit() and title in _flat(p))


def _page_labels(data):
    """The PDF's /PageLabels number tree as ``[(first page index, style)]``
    (read from the file and its deflated streams)."""
    texts = [data]
    for m in re.finditer(rb"stream\r?\n", data):
        try:
            texts.append(zlib.decompressobj().decompress(data[m.end():]))
        except zlib.error:
            pass
    for t in texts:
        m = re.search(rb"/PageLabels\s*<<\s*/Nums\s*\[(.*?)\]\s*>>", t, re.S) or \
            re.search(rb"/Nums\s*\[((?:\s*\d+\s*<<[^>]*>>)+)\s*\]", t, re.S)
        if m:
            return [(int(i), s.decode()) for i, s in
                    re.findall(rb"(\d+)\s*<<[^>]*?/S\s*/(\w)", m.group(1))]
    return None


def _links(pdf, page=1):
    """``[(link text, target page number)]`` of one page, from pdftohtml."""
    xml = subprocess.run(["pdftohtml", "-xml", "-i", "-stdout", "-f", str(page), "-l",
                          str(page), str(pdf)], capture_output=True, text=True,
                         check=True).stdout
    return [(re.sub(r"<[^>]+>", "", t), int(n)) for n, t in
            re.findall(r'<a href="[^"#]*#(\d+)">(.*?)</a>', xml)]


def _outline(pdf):
    xml = subprocess.run(["pdftohtml", "-xml", "-i", "-stdout", "-f", "1", "-l", "1",
                          str(pdf)], capture_output=True, text=True, check=True).stdout
    return [(t, int(n)) for n, t in re.findall(r'<item page="(\d+)">([^<]*)</item>', xml)]


def test_contents_numbers_are_the_printed_pages_where_problems_begin(built):
    src, out = built
    pages = _pages(out / "answer-key.pdf")
    titles = _titles(src)
    contents = _contents(pages, titles)
    titles.sort(key=contents.get)                   # the key's order (the problem set's)
    starts = [_begins(pages, t) for t in titles]
    assert starts == sorted(starts) and len(set(starts)) == 3       # in order, apart
    for title, i in zip(titles, starts):
        assert int(_printed(pages[i])) == contents[title], title
    # the front (title and contents, summary) numbered i, ii, ...; the rest 1, 2, ...
    front = [_printed(p) for p in pages[:starts[0]]]
    assert front == ["i", "ii", "iii"][:len(front)] and len(front) >= 2
    assert [int(_printed(p)) for p in pages[starts[0]:]] == \
        list(range(1, len(pages) - starts[0] + 1))
    assert "Summary" in pages[1]
    # each problem's pages are its sheet's, page for page
    names = sorted(PROBLEMS, key=lambda n: contents[_title(src, n)])
    for name, a, b in zip(names, starts, starts[1:] + [len(pages)]):
        assert len(_pages(out / f"{name}.pdf")) == b - a, name


def test_page_labels_links_and_outline_land_on_the_problems(built):
    src, out = built
    pdf = out / "answer-key.pdf"
    pages = _pages(pdf)
    titles = _titles(src)
    starts = [_begins(pages, t) for t in titles]
    # the viewer's page labels: roman from the first page, decimal from the first problem
    assert _page_labels(pdf.read_bytes()) == [(0, "r"), (min(starts), "D")]
    links = _links(pdf)
    outline = _outline(pdf)
    for title, i in zip(titles, starts):
        # pdftohtml numbers pages from 1: the target is the page index + 1
        assert [n for t, n in links if title[:30] in _flat(t)] == [i + 1], title
        assert [n for t, n in outline if t == title] == [i + 1], title
    assert [n for t, n in outline if t == "Summary"] == [2]


def test_the_written_tex_compiles_alone_to_the_same_pages(built):
    """answer-key.tex is the whole key in one file: one pdflatex pass of it
    gives the key's pages (the same characters on every page) and the PDF
    is stamped with it."""
    _, out = built
    tex = (out / "answer-key.tex").read_text()
    assert "\\includepdf" not in tex and "\\documentclass" in tex
    pdf, log = run_latex(tex)
    assert log.count("Output written") == 1
    alone = out.parent / "alone.pdf"
    alone.write_bytes(pdf)
    got, want = _pages(alone), _pages(out / "answer-key.pdf")
    assert len(got) == len(want)
    for a, b in zip(got, want):        # pdftotext groups superscripts differently
        assert sorted("".join(a.split())) == sorted("".join(b.split()))
    assert pdf_digest((out / "answer-key.pdf").read_bytes()) == tex_digest(tex)


def test_every_tex_run_is_one_pass_and_jobs_2_gives_the_same_bytes(built, tmp_path,
                                                                   monkeypatch):
    """The TeX runs of a PDF key (TeX's cache off, as in the suite): one pass
    per sheet, one for the body, one for the front; --jobs 2 writes the same
    files (with the cache, a part per problem: test_build_texcache.py)."""
    src, out = built
    runs = []

    def counted(real):
        def run(tex, timeout=None, files=None):
            pdf, log = real(tex, timeout, files) if files else real(tex, timeout)
            runs.append(("front" if files else "body" if "symdyn-problem-page" in log
                         else "sheet", log.count("Output written")))
            return pdf, log
        return run
    monkeypatch.setattr(keypdf, "run_latex", counted(keypdf.run_latex))
    monkeypatch.setattr(render, "run_latex", counted(render.run_latex))
    again = tmp_path / "again"
    build_answer_key(src, again, formats=("md", "tex", "pdf"), jobs=1)
    assert sorted(runs) == sorted([("body", 1), ("front", 1)] + [("sheet", 1)] * 3)
    monkeypatch.undo()
    two = tmp_path / "two"
    build_answer_key(src, two, formats=("md", "tex", "pdf"), jobs=2)
    for p in out.iterdir():
        assert (two / p.name).read_bytes() == p.read_bytes(), p.name
        assert (again / p.name).read_bytes() == p.read_bytes(), p.name


def test_a_changed_problem_rebuilds_the_key_from_the_recorded_parts(built, tmp_path):
    """A rebuild after one problem changed solves only it; the others' key
    parts come from the record, and the key is a build from scratch's."""
    src, out = built
    copy, work = tmp_path / "src", tmp_path / "out"
    shutil.copytree(src, copy)
    shutil.copytree(out, work)
    p = copy / "fluid_tank.toml"
    p.write_text(p.read_text() + "\n# changed\n")
    written = build_answer_key(copy, work, formats=("md", "tex", "pdf"), jobs=2)
    assert written.skipped == 2
    assert str(work / "rc_parallel.pdf") not in written
    assert str(work / "answer-key.pdf") in written
    for name in ("answer-key.pdf", "answer-key.tex", "fluid_tank.pdf", "rc_parallel.pdf"):
        assert (work / name).read_bytes() == (out / name).read_bytes(), name


def test_the_student_problem_sheet(built, tmp_path):
    """--audience student: the same layout without the summary."""
    src, _ = built
    out = tmp_path / "student"
    build_answer_key(src, out, formats=("tex", "pdf"), jobs=2, audience="student")
    pdf = out / "problem-sheet.pdf"
    pages = _pages(pdf)
    titles = _titles(src)
    contents = _contents(pages, titles)
    starts = [_begins(pages, t) for t in titles]
    for title, i in zip(titles, starts):
        assert int(_printed(pages[i])) == contents[title], title
    assert min(starts) == 1 and "Summary" not in "".join(pages)
    assert _page_labels(pdf.read_bytes()) == [(0, "r"), (1, "D")]
    assert pdf_digest(pdf.read_bytes()) == tex_digest((out / "problem-sheet.tex").read_text())


@pytest.mark.parametrize("jobs", [1, 2])
def test_a_sheet_that_fails_in_tex_writes_nothing(built, tmp_path, jobs):
    """A TeX error in one sheet's compile (the key's body is fine) stops the
    build: the error, and no file written."""
    src, _ = built
    templates = tmp_path / "templates"
    templates.mkdir()
    sheet = (render.shipped_templates() / "sheet.tex.j2").read_text()
    (templates / "sheet.tex.j2").write_text(sheet.replace("\\begin{document}",
                                                          "\\begin{document}\\nosuchmacro", 1))
    out = tmp_path / "out"
    with pytest.raises(RenderError, match="Undefined control sequence"):
        build_answer_key(src, out, formats=("md", "pdf"), jobs=jobs, templates=templates)
    assert not out.exists() or not list(out.iterdir())


def test_contents_follow_the_body_s_pages(tmp_path):
    """Parts of 2, 3 and 4 pages: the contents list gives 1, 3 and 6, the
    pages printed where each part begins."""
    bodies = [f"\\section*{{\\symdynanchor{{}}Part {i}}}\n" + "\\newpage x " * (i + 1)
              for i in range(3)]
    parts = {"title": "T", "problems": [{"title": f"Part {i}", "heading": f"Part {i}"}
                                        for i in range(3)],
             "bodies": bodies, "summaries": []}
    body, pages, anchors = keypdf.compile_job(("body", keypdf.body_tex(None, parts), 3))
    assert pages == [1, 3, 6] and anchors["total"] == 9
    # each part's heading is the first line of its page: its height (pt from the foot)
    # is in the page's top fifth, and the front puts the contents links' target there
    # (issue #30: the links land on the heading, not on the top of the page)
    assert all(600 < h < 842 for h in anchors["heights"]), anchors
    front = keypdf.front_tex(None, parts, pages, anchors)
    for i, h in enumerate(anchors["heights"], 1):
        assert f"\\put(0,{h}){{\\pdfdest name{{problem.{i}}} xyz" in front
        assert f"}}{{problem.{i}}}" in front           # the contents line's target
    whole = keypdf.key_tex(None, parts, pages)
    path = tmp_path / "k.pdf"
    path.write_bytes(keypdf.assemble(None, parts, pages, body, whole, anchors))
    text = _pages(path)
    for i, start in enumerate(pages):
        assert re.search(rf"Part {i}\s*\.*\s*{start}\b", text[0])
        assert _printed(text[_begins(text, f"Part {i}")]) == str(start)
    assert render_template(None, "key.tex.j2", part="whole", pages=pages, **parts) == whole


def test_a_body_that_does_not_report_its_pages_is_an_error():
    with pytest.raises(RenderError, match="first page"):
        keypdf.problem_pages("symdyn-problem-page:1:1\n", 2)


@pytest.mark.parametrize("name", ["../body.pdf", "/tmp/body.pdf", ".body.pdf", "sheet.tex", "sheet.log"])
def test_files_beside_the_latex_are_plain_scratch_names(name):
    """What the front pass reads beside its LaTeX is put in the scratch
    folder under a plain name of symdyn's own; nothing else is accepted."""
    with pytest.raises(ValueError, match="scratch file name"):
        run_latex("\\documentclass{article}\\begin{document}x\\end{document}",
                  files={name: b"%PDF"})
