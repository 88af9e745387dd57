"""TeX's outputs and format files kept in the user's cache (writers/tex.py):
a warm run gives the cold run's bytes, a corrupt entry is compiled again,
and after one problem's edit a build compiles only that problem's sheet,
its part of the key's body and the key's front, and writes the files a
build from scratch writes."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest

import symdyn.presentation.writers.tex as tex_mod
from symdyn.model.problem import load_problem
from symdyn.presentation.problemset.build import build_answer_key
from symdyn.presentation.writers.render import compile_pdf, render_latex
from symdyn.solution.solve import solve

EX = Path(__file__).resolve().parents[3] / "examples"
pytestmark = pytest.mark.skipif(
    any(shutil.which(t) is None for t in ("pdflatex", "pdftotext")),
    reason="TeX Live or poppler missing")


@pytest.fixture
def compiles(tmp_path, monkeypatch):
    """The cache on in a folder of its own; the documents TeX compiled, in order."""
    monkeypatch.setenv("SYMDYN_CACHE", str(tmp_path / "cache"))
    seen = []
    real = tex_mod._compile

    def counted(exe, tex, files, deadline, timeout, fmt=None):
        seen.append(tex)
        return real(exe, tex, files, deadline, timeout, fmt)
    monkeypatch.setattr(tex_mod, "_compile", counted)
    return seen


def _text(pdf, tmp_path, name):
    path = tmp_path / f"{name}.pdf"
    path.write_bytes(pdf)
    return subprocess.run(["pdftotext", "-layout", str(path), "-"], capture_output=True,
                          text=True, check=True).stdout


def test_a_warm_run_gives_the_cold_run_s_bytes_and_a_corrupt_entry_is_compiled_again(
        compiles, tmp_path, monkeypatch):
    tex = render_latex(solve(load_problem(EX / "ps3" / "problem1.toml")))
    cold = compile_pdf(tex)
    assert len(compiles) == 1
    assert list((tmp_path / "cache" / "tex-formats").glob("symdyn-*.fmt"))  # the preamble's
    warm = compile_pdf(tex)
    assert warm == cold and len(compiles) == 1           # from the cache, bit for bit
    for entry in (tmp_path / "cache" / "tex").iterdir():
        entry.write_bytes(entry.read_bytes()[:-10])       # damaged: not trusted
    assert compile_pdf(tex) == cold and len(compiles) == 2
    assert compile_pdf(tex.replace("\\end{document}", "x\\end{document}")) != cold
    # with the cache off: no format file, the same pages and text
    monkeypatch.setenv("SYMDYN_CACHE", "off")
    plain = compile_pdf(tex)
    assert len(compiles) == 4
    assert _text(plain, tmp_path, "plain") == _text(cold, tmp_path, "cold")


def test_a_format_tex_will_not_load_is_dropped_and_the_document_compiled_plain(
        compiles, tmp_path):
    tex = render_latex(solve(load_problem(EX / "ps3" / "problem1.toml")))
    compile_pdf(tex)
    for fmt in (tmp_path / "cache" / "tex-formats").glob("symdyn-*.fmt"):
        fmt.write_bytes(b"not a format")
    shutil.rmtree(tmp_path / "cache" / "tex")
    pdf = compile_pdf(tex)
    assert pdf.startswith(b"%PDF")
    assert not list((tmp_path / "cache" / "tex-formats").glob("symdyn-*.fmt"))


def test_an_edit_compiles_only_its_problem_and_the_key(compiles, tmp_path, monkeypatch):
    src = tmp_path / "src"
    src.mkdir()
    for name in ("rc_parallel", "fluid_tank", "problem1"):
        shutil.copy(next(EX.glob(f"*/{name}.toml")), src)
    out = tmp_path / "out"
    build_answer_key(src, out, formats=("md", "tex", "pdf"), jobs=1)
    assert len(compiles) == 3 + 3 + 1           # the sheets, the parts, the front
    p = src / "problem1.toml"
    text = p.read_text()
    assert re.search(r"(?m)^M = 5$", text)
    p.write_text(re.sub(r"(?m)^M = 5$", "M = 6", text))
    del compiles[:]
    build_answer_key(src, out, formats=("md", "tex", "pdf"), jobs=1)
    assert len(compiles) == 3                   # its sheet, its part, the front
    assert sum("includepdf" in t for t in compiles) == 1
    # the files are those of a build from scratch (a cache of its own, two workers)
    monkeypatch.setenv("SYMDYN_CACHE", str(tmp_path / "fresh"))
    fresh = tmp_path / "fresh-out"
    build_answer_key(src, fresh, formats=("md", "tex", "pdf"), jobs=2)
    for f in sorted(fresh.iterdir()):
        if f.name != ".symdyn-build.json":
            assert (out / f.name).read_bytes() == f.read_bytes(), f.name
