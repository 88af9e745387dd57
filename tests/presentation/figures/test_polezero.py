"""The pole-zero map (issue #29), measured from the drawing: the axes'
mapping is read back from the SVG's tick labels, and each pole (the centre
of its ×) and zero (its ○) must sit at its value within a pixel; equal
points are one symbol with their multiplicity; a point beyond the range is
an arrow at the frame towards it with its value; the range is symmetric,
round and holds the origin; the TikZ compiles with the sheet's preamble.
"""

import math
import re
import shutil
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from symdyn.presentation.figures.polezero import pole_zero_svg, pole_zero_tikz

NS = {"s": "http://www.w3.org/2000/svg"}
ROOT = Path(__file__).resolve().parents[3]


def _roots(coeffs):
    return [complex(r) for r in np.roots(coeffs)]


# the quarter car's 4th-order denominator: two lightly damped pairs (by their factors)
QUARTER = _roots(np.polymul([1, 2 * 0.05 * 8, 64], [1, 2 * 0.08 * 60, 3600]))
CASES = {
    "quarter": (QUARTER, [-20.0]),
    "origin": ([0, 0, 0], [0]),
    "real": ([-1, -2, -2, -10], [-5, 3]),
    "imaginary": ([3j, -3j], [1j, -1j]),
    "far apart": ([-0.01, -1000.0], [-0.02]),
    "one far out": ([-0.01, -1000.0, -1 + 5j, -1 - 5j, -3], []),
}


def _number(s):
    return float(s.replace("\u2212", "-"))


def _read(svg):
    root = ET.fromstring(svg)
    re_ = [(float(t.get("x")), _number(t.text))
           for t in root.iterfind(".//s:text[@class='retick']", NS)]
    im = [(float(t.get("y")) - 0.35 * float(t.get("font-size")), _number(t.text))
          for t in root.iterfind(".//s:text[@class='imtick']", NS)]
    fits = []
    for pairs in (re_, im):
        p, v = np.array(pairs).T
        b, a = np.polyfit(v, p, 1)
        assert np.max(np.abs(a + b * v - p)) < 0.02
        fits.append((a, b))
    poles = []
    for el in root.iterfind(".//s:path[@class='pole']", NS):
        x0, y0, x1, y1 = map(float, re.findall(r"[-0-9.]+", el.get("d"))[:4])
        poles.append(((x0 + x1) / 2, (y0 + y1) / 2))
    zeros = [(float(c.get("cx")), float(c.get("cy")))
             for c in root.iterfind(".//s:circle[@class='zero']", NS)]
    texts = {cls: ["".join(t.itertext()) for t in root.iterfind(f".//s:text[@class='{cls}']", NS)]
             for cls in ("multiplicity", "value")}
    ticks = sorted(v for _, v in im)
    return fits, poles, zeros, texts, ticks


def _px(fits, z):
    (ax, bx), (ay, by) = fits
    return ax + bx * z.real, ay + by * z.imag


@pytest.mark.parametrize("name", sorted(CASES))
def test_each_pole_and_zero_at_its_coordinates(name):
    poles, zeros = CASES[name]
    fits, drawn_p, drawn_z, texts, ticks = _read(pole_zero_svg(poles, zeros))
    R = ticks[-1]
    assert ticks[0] == -R and 0.0 in ticks                  # symmetric, through the origin
    assert fits[0][1] == pytest.approx(-fits[1][1], rel=1e-6)   # equal scales (y down)
    sizes = []
    for values, drawn in ((poles, drawn_p), (zeros, drawn_z)):
        inside = {complex(v) for v in values if max(abs(complex(v).real),
                                                    abs(complex(v).imag)) <= R}
        assert len(drawn) >= len(inside)
        for z in inside:
            x, y = _px(fits, z)
            assert min(math.hypot(x - a, y - b) for a, b in drawn) < 1.0, (name, z)
        sizes += [max(abs(z.real), abs(z.imag)) for z in inside]
    assert max(sizes) <= R <= 2 * max(sizes + [0.5])         # round, not much wider


def test_multiplicity_and_the_origin():
    fits, poles, zeros, texts, ticks = _read(pole_zero_svg([0, 0, 0], [0]))
    assert ticks[-1] == 1.0 and len(poles) == 1 and len(zeros) == 1
    assert texts["multiplicity"] == ["3"]
    _, poles, _, texts, _ = _read(pole_zero_svg([-1, -2, -2, -10], [-5, 3]))
    assert len(poles) == 3 and texts["multiplicity"] == ["2"]
    _, poles, _, texts, _ = _read(pole_zero_svg([], []))
    assert poles == [] and texts == {"multiplicity": [], "value": []}


def test_points_out_of_scale_carry_their_values():
    # 0.01 and 1000: the range is 1000's; the pole at 0.01 drawn at the origin, labelled
    fits, poles, zeros, texts, ticks = _read(pole_zero_svg([-0.01, -1000.0], []))
    assert 1000 <= ticks[-1] <= 2000
    assert texts["value"] == ["\u22120.01"]
    # with a zero at 0.02 beside the first, the two near the origin are the range's
    fits, poles, zeros, texts, ticks = _read(pole_zero_svg([-0.01, -1000.0], [-0.02]))
    assert 0.02 <= ticks[-1] <= 0.04
    assert texts["value"] == ["pole at \u22121000"] and len(poles) == 1
    # a cluster near the origin and one pole far out: the cluster's range, an arrow to -1000
    svg = pole_zero_svg([-0.01, -1000.0, -1 + 5j, -1 - 5j, -3], [])
    fits, poles, zeros, texts, ticks = _read(svg)
    R = ticks[-1]
    assert 5 < R <= 10
    assert "pole at \u22121000" in texts["value"] and "\u22120.01" in texts["value"]
    root = ET.fromstring(svg)
    tips = [tuple(map(float, p.get("points").split()[0].split(",")))
            for p in root.iterfind(".//s:polygon", NS)]
    left = _px(fits, complex(-R, 0))
    assert any(math.hypot(a - left[0], b - left[1]) < 0.5 for a, b in tips)   # at the frame


needs_tex = pytest.mark.skipif(shutil.which("pdflatex") is None, reason="TeX Live missing")


@needs_tex
def test_tikz_compiles_with_the_sheet_preamble(tmp_path):
    import jinja2
    pre = jinja2.Template((ROOT / "templates" / "preamble.tex.j2").read_text()).render()
    body = "\n\\bigskip\n".join(pole_zero_tikz(p, z, title=n) for n, (p, z) in CASES.items())
    (tmp_path / "p.tex").write_text(pre + "\\begin{document}\n" + body + "\\end{document}\n")
    r = subprocess.run(["pdflatex", "-interaction=nonstopmode", "-halt-on-error", "p.tex"],
                       cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout[-2000:]


def test_tikz_places_the_points_as_the_svg():
    poles, zeros = CASES["quarter"]
    tex = pole_zero_tikz(poles, zeros)
    side = max(float(v) for v in re.findall(r"rectangle \(([-0-9.]+),", tex))
    labels = [float(v) for v in re.findall(r"\{-0.12cm\}\{[-0-9.]+cm\}\}\]\{\\small\$(-?[0-9.]+)\$",
                                           tex)]
    R = max(labels)
    crosses = re.findall(r"\\draw\[line width=1.1pt\] \(([-0-9.]+),([-0-9.]+)\) -- "
                         r"\(([-0-9.]+),([-0-9.]+)\)", tex)
    centres = [((float(a) + float(c)) / 2, (float(b) + float(d)) / 2) for a, b, c, d in crosses]
    for z in poles:
        want = ((z.real + R) / (2 * R) * side, (z.imag + R) / (2 * R) * side)
        assert min(math.hypot(want[0] - x, want[1] - y) for x, y in centres) < 0.01
