"""Issue #32, first contact: a sheet's heading prints its number once.

The heading is the problem's number (its file's ``number``, or the index
file's) and its title: "Problem 1 — Force source, mass and damper". A title
that itself begins with a number of the kind (an instructor's older file,
"Problem 1: Mass", or "Problem Set 3, Problem 1: Mass") does not print it a
second time: the sheet's number stands, once. Checked on the function, on the
Markdown and LaTeX sheets of a key and of a student, on the combined key and
problem sheet of ``symdyn build examples/ps3``, and on a PDF.
"""

import re
import shutil
import subprocess
import tomllib
from pathlib import Path

import pytest

from symdyn.model.problem import problem_from_dict
from symdyn.presentation.problemset.build import build_answer_key
from symdyn.presentation.sheet.heading import heading, with_number
from symdyn.presentation.writers.render import compile_pdf, render_solution
from symdyn.solution.solve import solve

ROOT = Path(__file__).resolve().parents[3]
PS3 = ROOT / "examples" / "ps3"
EM = "\N{EM DASH}"


@pytest.mark.parametrize("number, title, expected", [
    # the shipped case: the number, then the title
    ("Problem 1", "Force source, mass and damper", "Problem 1 — Force source, mass and damper"),
    (None, "Force source, mass and damper", "Force source, mass and damper"),
    ("", "Mass", "Mass"),
    # a title that begins with its own number prints it once
    ("Problem 1", "Problem 1: Mass", "Problem 1 — Mass"),
    ("Problem 1", "problem 1 - Mass", "Problem 1 — Mass"),
    ("Problem 1", "Problem  1 — Mass", "Problem 1 — Mass"),
    ("Problem 1", "Problem 1. Mass", "Problem 1 — Mass"),
    ("Problem 1", "Problem 1, mass and damper", "Problem 1 — mass and damper"),
    ("Problem 1", "Problem 1 Mass", "Problem 1 — Mass"),
    ("Problem 1", "Problem 1", "Problem 1"),
    ("Problem 1", "Problem 1:", "Problem 1"),
    ("Problem 3b", "Problem 3b) Two dampers", "Problem 3b — Two dampers"),
    ("Problem 3.9", "Problem 3.9: Lever", "Problem 3.9 — Lever"),
    ("3b", "3b: Two dampers", "3b — Two dampers"),
    ("Problem 1", "1. Mass", "Problem 1 — Mass"),
    # ... the old titles of examples/ps3: the set's label that ends with the number
    ("Problem 1", "Problem Set 3, Problem 1: Force source, mass and damper",
     "Problem 1 — Force source, mass and damper"),
    ("Example 2", "Problem Set 3, Example 2: Spring-mass-damper system",
     "Example 2 — Spring-mass-damper system"),
    # ... an older number of the kind (an index renumbered the set): the sheet's stands
    ("Problem 1", "Problem 2: Mass", "Problem 1 — Mass"),
    ("Problem 1", "Problem 10: Mass", "Problem 1 — Mass"),
    # a number that does not end where the sheet's does, or is of another kind, is the title's
    ("Problem 1", "Problem 2 masses and a spring", "Problem 1 — Problem 2 masses and a spring"),
    ("Problem 1", "1 kg on a spring", "Problem 1 — 1 kg on a spring"),
    ("Problem 1", "1.5 kg on a spring", "Problem 1 — 1.5 kg on a spring"),
    ("Problem 1", "Example 1: Mass", "Problem 1 — Example 1: Mass"),
    ("Problem 1", "Problem Set 3", "Problem 1 — Problem Set 3"),
    ("Problem 1", "Mass of Problem 1", "Problem 1 — Mass of Problem 1"),
    ("Problem 1", "Problem Set 3, Problem 10: Mass", "Problem 1 — Problem Set 3, Problem 10: Mass"),
    ("Problem 1", "Velocity source: as in Problem 1", "Problem 1 — Velocity source: as in Problem 1"),
])
def test_the_heading_prints_its_number_once(number, title, expected):
    assert heading(number, title) == expected


def test_a_hostile_title_is_read_in_linear_time():
    title = "Problem " * 5000 + "x" * 5000
    assert heading("Problem 1", title).startswith("Problem 1 — Problem Problem")
    assert heading("a" * 40, ":" * 10000 + " x").startswith("a" * 40 + " — ")


def test_with_number_makes_the_heading_again():
    ctx = {"title": "Problem 4: Bar", "number": None, "heading": "Problem 4: Bar"}
    assert with_number(ctx, "Problem 4")["heading"] == "Problem 4 — Bar"
    assert with_number(ctx, None)["heading"] == "Problem 4: Bar"


# --- the sheets -------------------------------------------------------------------------

def _old_problem1(title="Problem 1: Mass", number="Problem 1"):
    """ps3/problem1 as an instructor's older file: its number in its title."""
    data = tomllib.loads((PS3 / "problem1.toml").read_text())
    data.pop("variants")
    data["title"] = title
    if number is not None:
        data["number"] = number
    return solve(problem_from_dict(data, file="old.toml"))


def _md_heading(md):
    return md.lstrip().splitlines()[0]


@pytest.mark.parametrize("audience", ["key", "student"])
def test_the_sheets_print_the_number_once(audience):
    sol = _old_problem1()
    md = render_solution(sol, "md", audience=audience)[None]
    assert _md_heading(md) == "# Problem 1 — Mass"
    tex = render_solution(sol, "tex", audience=audience)[None]
    sections = re.findall(r"\\section\*\{(?:\\symdynanchor\{\})?(.*?)\}\n", tex)
    assert sections[0] == "Problem 1 — Mass"
    assert md.count("Problem 1") == 1 and tex.count("Problem 1") == 1


def test_a_sheet_without_a_number_keeps_its_title():
    md = render_solution(_old_problem1(number=None), "md")[None]
    assert _md_heading(md) == "# Problem 1: Mass"


def _headings(md):
    """The combined document's contents entries and its problems' headings."""
    contents = re.findall(r"^\d+\. \[(.*?)\]\(#.*?\)$", md, flags=re.M)
    parts = re.findall(r"^## (.*)$", md, flags=re.M)
    return contents, [p for p in parts if p not in ("Contents", "Summary")]


def _ps3_expected():
    """Each problem of examples/ps3 as its heading must read: the index's number, the title."""
    index = tomllib.loads((PS3 / "index.toml").read_text())
    return [f"{p['number']} {EM} {tomllib.loads((PS3 / p['file']).read_text())['title']}"
            for p in index["problem"]]


@pytest.mark.parametrize("audience, name", [("key", "answer-key"), ("student", "problem-sheet")])
def test_the_ps3_key_and_problem_sheet_print_each_number_once(tmp_path, audience, name):
    out = tmp_path / "k"
    build_answer_key(PS3, out, formats=("md", "tex"), audience=audience)
    expected = _ps3_expected()
    assert expected[2] == "Problem 1 — Force source, mass and damper"
    md = (out / f"{name}.md").read_text()
    contents, parts = _headings(md)
    assert contents == expected and parts == expected
    tex = (out / f"{name}.tex").read_text()
    assert re.findall(r"\\section\*\{\\symdynanchor\{\}(.*?)\}\n", tex) == expected
    toc = re.findall(r"\\addcontentsline\{toc\}\{section\}\{(.*?)\}\n", tex)
    assert [t for t in toc if t != "Summary"] == expected
    for text in (md, tex):
        assert not re.search(r"(Problem|Example) \d+ — (Problem|Example)", text)


def test_an_index_over_old_titles_prints_each_number_once(tmp_path):
    folder = tmp_path / "set"
    folder.mkdir()
    for stem, title in (("problem1", "Problem Set 3, Problem 1: Force source, mass and damper"),
                        ("problem2", "Problem 2: Velocity source, damper and spring")):
        text = (PS3 / f"{stem}.toml").read_text()
        old = tomllib.loads(text)["title"]
        (folder / f"{stem}.toml").write_text(text.replace(f'title = "{old}"', f'title = "{title}"',
                                                          1))
    (folder / "index.toml").write_text('title = "Problem Set 3"\n'
                                       '[[problem]]\nfile = "problem1.toml"\nnumber = 1\n'
                                       '[[problem]]\nfile = "problem2.toml"\nnumber = 2\n')
    for audience, name in (("key", "answer-key"), ("student", "problem-sheet")):
        out = tmp_path / audience
        build_answer_key(folder, out, formats=("md",), audience=audience)
        contents, parts = _headings((out / f"{name}.md").read_text())
        expected = ["Problem 1 — Force source, mass and damper",
                    "Problem 2 — Velocity source, damper and spring"]
        assert contents == expected and parts == expected


@pytest.mark.skipif(not (shutil.which("pdflatex") and shutil.which("pdftotext")),
                    reason="TeX Live missing")
def test_the_pdf_sheet_prints_the_number_once(tmp_path):
    sol = _old_problem1()
    tex = render_solution(sol, "tex", audience="student")[None]
    path = tmp_path / "s.pdf"
    path.write_bytes(compile_pdf(tex))
    text = subprocess.run(["pdftotext", "-f", "1", "-l", "1", str(path), "-"],
                          capture_output=True, text=True, check=True).stdout
    assert text.lstrip().startswith("Problem 1 — Mass") and text.count("Problem 1") == 1
