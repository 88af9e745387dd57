"""Nothing leaves the page (#13 section 4): every line of a PDF sheet fits the
text width, a formula too long for paper is replaced by a sentence, and the
checks never stand alone on a page.

The compile tests build two answer keys (every example, and a set of
deliberately wide problems) and read TeX's own log: any ``Overfull \\hbox``
wider than 1 pt fails.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import EXAMPLE_FILES
import sympy

from symdyn.presentation.problemset.build import build_answer_key
from symdyn.presentation.text.latex import char_eq_lines, response_lines, transfer_lines
from symdyn.presentation.text.pagefit import MAX_LINES, TOO_LONG, TOO_LONG_INLINE, fit_lines, fits
from symdyn.presentation.writers.tex import run_latex
from symdyn.presentation.text.texwidth import TEXT_WIDTH, tex_width

ROOT = Path(__file__).resolve().parents[3]
needs_tex = pytest.mark.skipif(shutil.which("pdflatex") is None, reason="TeX Live missing")
needs_pdftotext = pytest.mark.skipif(shutil.which("pdftotext") is None,
                                     reason="pdftotext (poppler-utils) missing")
OVERFULL = re.compile(r"Overfull \\hbox \(([\d.]+)pt too wide\)")


# --- the width estimate against TeX's own measure (\sbox, \wd, 11 pt lmodern) --

@pytest.mark.parametrize("tex, measured", [
    ("a + b", 23.87),
    (r"M \frac{d^{2} x_{M}}{dt^{2}} + b \frac{d x_{M}}{dt} + k x_{M} = F", 140.76),
    (r"\left(K_{1} M_{2} M_{3} + K_{2} M_{1} M_{3} + M_{1} f_{v2} f_{v3}\right) "
     r"\frac{d^{3} v_{M_{1}}}{dt^{3}}", 202.13),
    (r"\frac{F e^{- \frac{t \left(b - \sqrt{- 4 K M + b^{2}}\right)}{2 M}}}"
     r"{\sqrt{- 4 K M + b^{2}}}", 89.79),
    (r"\mathrm{armature}_{\mathrm{resistance}} i_{\mathrm{armature},\mathrm{inductance}}",
     161.14),
])
def test_width_estimate_is_within_ten_percent_of_tex(tex, measured):
    assert abs(tex_width(tex) - measured) <= 0.1 * measured


# --- breaking, without TeX ---------------------------------------------------

def test_a_long_sum_breaks_into_lines_that_fit_and_keep_every_term():
    xs = sympy.symbols("x1:41")
    expr = sum(a * b for a, b in zip(xs, xs[1:]))          # 39 products
    lines = fit_lines(expr, 300)
    assert lines is not None and len(lines) > 1
    assert all(fits(line, 300) for line in lines)
    products = re.findall(r"x_\{(\d+)\} x_\{(\d+)\}", " ".join(lines))
    pairs = sorted(tuple(sorted(map(int, p))) for p in products)
    assert pairs == [(i, i + 1) for i in range(1, 40)]


def test_a_wide_coefficient_breaks_inside_its_parentheses():
    ks = sympy.symbols("k1:30")
    big = sum(ks[i] * ks[i + 1] * ks[i + 2] for i in range(len(ks) - 2))
    lines = char_eq_lines([1, big, 1])                     # s^2 + (big) s + 1 = 0
    assert len(lines) > 2
    assert all(tex_width(line) <= TEXT_WIDTH for line in lines)
    assert lines[-1].endswith(" = 0")
    opened = [i for i, x in enumerate(lines) if r"\bigl(" in x]
    closed = [i for i, x in enumerate(lines) if r"\bigr)" in x]
    assert len(opened) == 1 and len(closed) == 1 and opened[0] < closed[0]


def test_a_formula_too_long_for_paper_is_a_sentence_naming_the_threshold():
    xs = sympy.symbols("y1:400")
    huge = sum(sympy.sqrt(a + b) * sympy.exp(-a * b / (a + 1)) for a, b in zip(xs, xs[1:]))
    assert response_lines(huge) == [TOO_LONG]
    assert f"in {MAX_LINES} lines" in TOO_LONG and "JSON" in TOO_LONG
    short = sympy.Symbol("F") * (1 - sympy.exp(-sympy.Symbol("t")))
    assert response_lines(short) != [TOO_LONG]


def test_a_long_transfer_function_names_its_numerator_and_denominator():
    ms = sympy.symbols("m1:12")
    den = [sum(ms), sum(a * b for a, b in zip(ms, ms[1:])), sympy.Mul(*ms)]
    lines = transfer_lines({"output": "x_m1", "input": "F", "num": [1], "den": den})
    assert lines[0].endswith(r"\frac{N(s)}{\Delta(s)}")
    assert any(x.startswith(r"\Delta(s) &=") for x in lines)
    assert all(tex_width(x) <= TEXT_WIDTH for x in lines)


# --- compiled: the examples' answer key and a set of wide problems -----------------

def _overfull(log):
    return [float(w) for w in OVERFULL.findall(log) if float(w) > 1.0]


def _compile_key(folder, out, formats=("tex",)):
    build_answer_key(folder, out, formats=formats)
    pdf, log = run_latex((out / "answer-key.tex").read_text(), timeout=600)
    return pdf, log


def _pages(pdf, tmp):
    path = tmp / "key.pdf"
    path.write_bytes(pdf)
    text = subprocess.run(["pdftotext", "-layout", str(path), "-"], capture_output=True,
                          text=True, check=True).stdout
    return text.split("\f")


def _lonely_checks(pages):
    """Pages whose only text (page number aside) is the 'Checks' paragraph."""
    bad = []
    for i, page in enumerate(pages):
        lines = [x.strip() for x in page.splitlines() if x.strip() and not x.strip().isdigit()]
        if lines and lines[0].startswith("Checks") and len(lines) <= 6:
            bad.append(i + 1)
    return bad


@needs_tex
@needs_pdftotext
def test_every_example_fits_the_page_in_the_answer_key(tmp_path):
    flat = tmp_path / "examples"            # every linear example in one key
    flat.mkdir()
    for path in EXAMPLE_FILES:
        shutil.copy(path, flat)
    pdf, log = _compile_key(flat, tmp_path / "key")
    assert _overfull(log) == [], "overfull lines (pt) in the examples' answer key"
    assert _lonely_checks(_pages(pdf, tmp_path)) == []


def _wide_problems(folder):
    """Symbolic chains of 3 and 4 masses, and two-port systems with long names."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        from chain import chain_toml
    finally:
        sys.path.pop(0)
    folder.mkdir()
    for n in (3, 4):
        (folder / f"chain{n}.toml").write_text(chain_toml(n, numeric=False))
    for name in ("motor_long", "transformer_long", "piston_long"):
        shutil.copy(ROOT / "tests" / "data" / "page_fit" / f"{name}.toml", folder)
    return folder


@needs_tex
@needs_pdftotext
def test_wide_problems_fit_the_page(tmp_path):
    folder = _wide_problems(tmp_path / "wide")
    pdf, log = _compile_key(folder, tmp_path / "key", formats=("tex", "json"))
    assert _overfull(log) == [], "overfull lines (pt) in the wide problems' answer key"
    assert _lonely_checks(_pages(pdf, tmp_path)) == []
    # the motor's responses in symbols are too long for paper: a sentence on the
    # sheet, the whole expression in the JSON result
    sheet = (tmp_path / "key" / "motor_long.tex").read_text()
    assert TOO_LONG in sheet and TOO_LONG_INLINE in sheet
    result = json.loads((tmp_path / "key" / "motor_long.json").read_text())
    assert all(len(o["response_symbolic"]) > 2000 for o in result["outputs"])
