"""`symdyn build` rebuilds only what changed (#17): a problem whose file, the
templates and symdyn are unchanged since its outputs were written, and whose
outputs are still there as written, is not solved again; --force, a
template change, a changed problem or a deleted or edited output rebuild;
the combined key is the same as a build from scratch. And the PDF key: its
contents list's page numbers are where each problem begins, every problem
in it, deterministic."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest

import symdyn.presentation.problemset.build as build
from symdyn.presentation.problemset.build import build_answer_key
from symdyn.presentation.problemset.cache import CACHE_NAME
from symdyn.presentation.writers.render import pdf_digest, shipped_templates, tex_digest

EX = Path(__file__).resolve().parents[3] / "examples"
PROBLEMS = ("ps3/problem1", "domains/rc_parallel")
needs_tex = pytest.mark.skipif(shutil.which("pdflatex") is None or shutil.which("pdftotext") is None,
                               reason="TeX Live or poppler missing")


@pytest.fixture
def src(tmp_path):
    folder = tmp_path / "src"
    folder.mkdir()
    for name in PROBLEMS:
        shutil.copy(EX / f"{name}.toml", folder)
    return folder


@pytest.fixture
def solved(monkeypatch):
    """The stems solved by each build (build._one counted)."""
    calls = []
    real = build._one

    def counted(args):
        calls.append(Path(args[0]).stem)
        return real(args)
    monkeypatch.setattr(build, "_one", counted)
    return calls


def _files(folder):
    return {p.name: p.read_bytes() for p in folder.iterdir()}


def test_unchanged_problems_are_not_solved_again(src, tmp_path, solved):
    out = tmp_path / "out"
    first = build_answer_key(src, out, formats=("md", "json"))
    assert sorted(solved) == sorted(PROBLEMS) and first.skipped == 0
    before = _files(out)
    assert CACHE_NAME in before
    solved.clear()
    again = build_answer_key(src, out, formats=("md", "json"))
    assert solved == [] and again == [] and again.skipped == 2
    assert _files(out) == before


def test_a_changed_problem_is_rebuilt_and_the_key_is_as_from_scratch(src, tmp_path, solved):
    out, scratch = tmp_path / "out", tmp_path / "scratch"
    build_answer_key(src, out, formats=("md", "tex"))
    old_sheet = (out / "rc_parallel.md").read_text()
    p = src / "domains/rc_parallel.toml"
    text = p.read_text()
    changed = re.sub(r"(?m)^(\s*R\s*=\s*)[^\n#]+", r"\g<1>7", text, count=1)
    assert changed != text
    p.write_text(changed)
    solved.clear()
    written = build_answer_key(src, out, formats=("md", "tex"))
    assert solved == ["domains/rc_parallel"] and written.skipped == 1
    assert str(out / "ps3/problem1.md") not in written
    assert str(out / "answer-key.md") in written
    build_answer_key(src, scratch, formats=("md", "tex"))
    got, want = _files(out), _files(scratch)
    for name in want:
        if name != CACHE_NAME:
            assert got[name] == want[name], name         # the key too
    assert (out / "rc_parallel.md").read_text() != old_sheet


def test_force_rebuilds_every_problem(src, tmp_path, solved):
    out = tmp_path / "out"
    build_answer_key(src, out, formats=("md",))
    solved.clear()
    written = build_answer_key(src, out, formats=("md",), force=True)
    assert sorted(solved) == sorted(PROBLEMS) and written.skipped == 0
    assert str(out / "answer-key.md") in written


def test_a_template_change_rebuilds_every_problem(src, tmp_path, solved):
    out, tpl = tmp_path / "out", tmp_path / "tpl"
    tpl.mkdir()
    shutil.copy(shipped_templates() / "_md.j2", tpl)
    build_answer_key(src, out, formats=("md",), templates=tpl)
    solved.clear()
    build_answer_key(src, out, formats=("md",), templates=tpl)
    assert solved == []
    (tpl / "_md.j2").write_text((tpl / "_md.j2").read_text() + "\n{# changed #}\n")
    build_answer_key(src, out, formats=("md",), templates=tpl)
    assert sorted(solved) == sorted(PROBLEMS)
    solved.clear()
    build_answer_key(src, out, formats=("md",))           # the shipped templates alone
    assert sorted(solved) == sorted(PROBLEMS)


def test_other_formats_rebuild(src, tmp_path, solved):
    out = tmp_path / "out"
    build_answer_key(src, out, formats=("md",))
    solved.clear()
    build_answer_key(src, out, formats=("md", "json"))
    assert sorted(solved) == sorted(PROBLEMS)
    assert (out / "rc_parallel.json").is_file()


@pytest.mark.parametrize("how", ["deleted", "edited"])
def test_a_deleted_or_edited_output_is_rebuilt(src, tmp_path, solved, how):
    out = tmp_path / "out"
    build_answer_key(src, out, formats=("md",))
    before = _files(out)
    victim = out / "ps3/problem1-graph.svg"
    assert victim.is_file()
    if how == "deleted":
        victim.unlink()
    else:
        victim.write_text("<svg/>")
    solved.clear()
    build_answer_key(src, out, formats=("md",))
    assert solved == ["ps3/problem1"]
    assert victim.read_bytes() == before[victim.name]
    # the key itself, deleted, is written again without solving anything
    (out / "answer-key.md").unlink()
    solved.clear()
    written = build_answer_key(src, out, formats=("md",))
    assert solved == []
    assert sorted(written) == sorted([str(out / "answer-key.md"), str(out / CACHE_NAME)])
    assert (out / "answer-key.md").read_bytes() == before["answer-key.md"]


@pytest.mark.parametrize("damage", ["{not json", json.dumps({"layout": 99}), '{"layout": 1, '
                                    '"problems": {"domains/rc_parallel": {"key": 3}}, "key": []}'])
def test_a_damaged_record_rebuilds_everything(src, tmp_path, solved, damage):
    out = tmp_path / "out"
    build_answer_key(src, out, formats=("md",))
    (out / CACHE_NAME).write_text(damage)
    solved.clear()
    build_answer_key(src, out, formats=("md",))
    assert sorted(solved) == sorted(PROBLEMS)
    assert json.loads((out / CACHE_NAME).read_text())["layout"] == 1


def _page_text(pdf, page):
    return subprocess.run(["pdftotext", "-f", str(page), "-l", str(page), "-layout", str(pdf),
                           "-"], capture_output=True, text=True, check=True).stdout


def _pages(pdf):
    info = subprocess.run(["pdfinfo", str(pdf)], capture_output=True, text=True, check=True)
    return int(re.search(r"Pages:\s+(\d+)", info.stdout).group(1))


@needs_tex
def test_pdf_key_contents_every_problem_deterministic(src, tmp_path):
    """The key's contents list names every problem with the page (numbered
    from 1 after the roman contents pages) where the problem's heading is,
    its sheet's pages after the sheets before it; the PDFs are stamped with
    their LaTeX and the same bytes when built again (the TeX runs of the key:
    tests/test_build_keypdf.py)."""
    out = tmp_path / "out"
    build_answer_key(src, out, formats=("tex", "pdf"), jobs=1)
    key = out / "answer-key.pdf"
    sheets = [_pages(out / f"{name}.pdf") for name in PROBLEMS]
    front = _pages(key) - sum(sheets)       # title and contents, then the summary page
    assert front == 2
    contents = _page_text(key, 1)
    assert "Contents" in contents
    starts = [1 + sum(sheets[:i]) for i in range(len(sheets))]
    titles = [re.search(r'(?m)^title\s*=\s*"([^"]+)"', (src / f"{n}.toml").read_text()).group(1)
              for n in PROBLEMS]
    for title, start in zip(titles, starts):
        head = title[:30]
        line = next(ln for ln in contents.splitlines() if head in ln)
        assert line.rstrip().endswith(str(start)), line
        # the heading is on that page: PDF page = the front pages + start
        assert head in " ".join(_page_text(key, front + start).split())
    for name in [*PROBLEMS, "answer-key"]:
        assert pdf_digest((out / f"{name}.pdf").read_bytes()) == \
            tex_digest((out / f"{name}.tex").read_text())
    before = _files(out)
    build_answer_key(src, out, formats=("tex", "pdf"), jobs=2, force=True)
    assert _files(out) == before


def test_built_sheet_is_the_solved_sheet(src, tmp_path):
    """build renders a sheet's LaTeX once (its body reused for the key): the
    same text as `symdyn solve -o p.tex`."""
    import symdyn
    from symdyn.presentation.writers.render import render_latex
    out = tmp_path / "out"
    build_answer_key(src, out, formats=("tex",))
    for name in PROBLEMS:
        sol = symdyn.solve(symdyn.load_problem(str(src / f"{name}.toml")))
        assert (out / f"{name}.tex").read_text() == render_latex(sol)
