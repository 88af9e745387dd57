"""The Bode figure (issue #29), measured from the drawing itself:

* the axes' mapping is read back from the SVG's tick labels (their text and
  position: a decade label's ``10`` with its superscript, a dB or degree
  label's number) and fitted, so a wrong tick label fails as a wrong curve;
* the drawn magnitude and phase polylines, taken back through that mapping,
  are |G(jω)| in dB and the unwrapped ∠G(jω) of transfer functions
  evaluated here from their factors (a first-order lag, a second-order
  system at ζ = 0.1, a lead-lag, a type-1 system), within a pixel, at every
  vertex and between vertices;
* the dashed asymptotes pass through the break points worked out by hand
  from the factors' corners and slopes, and are clipped to the plot;
* each mark's dot is at its ω on both curves (|G| and ∠G at that ω);
* no label box (``svg.text_width`` of its text at its size, one em high
  plus 0.3 em per subscript level) meets another text, a curve or a dot;
* the TikZ of the same figures compiles with the sheet's preamble.
"""

import math
import re
import shutil
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from symdyn.presentation.figures.bode import BodeCurves, BodeMark, bode_svg, bode_tikz
from symdyn.presentation.figures.bode_layout import mark_latex
from symdyn.presentation.figures.svg import Run, text_width

NS = {"s": "http://www.w3.org/2000/svg"}
ROOT = Path(__file__).resolve().parents[3]


# --- the systems, from their factors ---------------------------------------------------

def first_order(tau):
    return lambda s: 1 / (tau * s + 1)


def second_order(wn, zeta):
    return lambda s: wn ** 2 / (s ** 2 + 2 * zeta * wn * s + wn ** 2)


def lead_lag(s):       # (s + 1)(s/10 + 1) / ((10 s + 1)(s/100 + 1)): corners 0.1, 1, 10, 100
    return (s + 1) * (s / 10 + 1) / ((10 * s + 1) * (s / 100 + 1))


def type_one(s):       # 10 / (s (s + 1))
    return 10 / (s * (s + 1))


def curves_of(G, lo, hi, asym_m, asym_p, marks, n=300):
    w = np.logspace(lo, hi, n)
    g = G(1j * w)
    return BodeCurves(tuple(w), tuple(20 * np.log10(np.abs(g))),
                      tuple(np.degrees(np.unwrap(np.angle(g)))),
                      tuple(asym_m), tuple(asym_p), tuple(marks))


def _db(x):
    return 20 * math.log10(x)


ZETA, WN = 0.1, 10.0
WR = WN * math.sqrt(1 - 2 * ZETA ** 2)            # the resonance, from the formula
CASES = {
    # 1/(s/2 + 1): flat to the corner at 2, then -20 dB/decade; the phase 0 to w/10, -90 from 10 w
    "lag": (first_order(0.5), -2, 2,
            [(0.001, 0.0), (2.0, 0.0), (1000.0, -20 * math.log10(500))],
            [(0.01, 0.0), (0.2, 0.0), (20.0, -90.0), (100.0, -90.0)],
            [BodeMark(2.0, "ω = 2", "corner"), BodeMark(2.0, "ω_b = 2", "bandwidth")]),
    # ω_n = 10, ζ = 0.1: flat, then -40 dB/decade; the phase steps to -180 at ω_n
    "zeta": (second_order(WN, ZETA), 0, 2,
             [(1.0, 0.0), (10.0, 0.0), (100.0, -40.0)],
             [(1.0, 0.0), (10.0, 0.0), (10.0, -180.0), (100.0, -180.0)],
             [BodeMark(WN, "ω_n = 10", "corner"), BodeMark(WR, f"ω_r = {WR:.3g}", "resonance"),
              BodeMark(15.5, "ω_b = 15.5", "bandwidth")]),
    # slopes 0, -20, 0, +20, 0 between the corners 0.1, 1, 10, 100
    "leadlag": (lead_lag, -3, 4,
                [(1e-4, 0.0), (0.1, 0.0), (1.0, -20.0), (10.0, -20.0), (100.0, 0.0), (1e5, 0.0)],
                [(0.01, 0.0), (0.1, -45.0), (1.0, -45.0), (10.0, 0.0), (1000.0, 0.0)],
                [BodeMark(w, f"ω = {w:g}", "corner") for w in (0.1, 1.0, 10.0, 100.0)]),
    # 20 dB at 1 from the integrator's -20 dB/decade, -40 beyond the corner at 1
    "type1": (type_one, -2, 2, [(0.01, 60.0), (1.0, 20.0), (100.0, -60.0)],
              [(0.01, -90.0), (0.1, -90.0), (10.0, -180.0), (100.0, -180.0)],
              [BodeMark(1.0, "ω = 1", "corner"), BodeMark(3.08, "ω_b = 3.08", "bandwidth")]),
}


def _case(name):
    G, lo, hi, am, ap, marks = CASES[name]
    return G, curves_of(G, lo, hi, am, ap, marks)


# --- reading the SVG back -------------------------------------------------------------

def _svg(curves):
    return ET.fromstring(bode_svg(curves))


def _runs(el):
    """The runs of a <text> (a tspan's font size gives its level)."""
    size = float(el.get("font-size"))
    runs = [Run(el.text or "", False, 0)]
    for sp in el.findall("s:tspan", NS):
        fs = float(sp.get("font-size", size))
        level = 0 if fs == size else round(math.log(fs / size) / math.log(0.72))
        runs.append(Run(sp.text or "", False, -level if "dy" in sp.attrib and
                        float(sp.get("dy")) > 0 else level))
        runs.append(Run(sp.tail or "", False, 0))
    return runs


def _number(text):
    return float(text.replace("\u2212", "-").replace("\u00b0", ""))


def _ticks(root, cls):
    """[(pixel, value)] of a tick row: the label's position and number."""
    out = []
    for el in root.iterfind(f".//s:text[@class='{cls}']", NS):
        size = float(el.get("font-size"))
        sup = el.findall("s:tspan", NS)
        if cls == "xtick":          # "0.01", or "10" with a superscript (after "m · ")
            if not sup:
                value = math.log10(_number(el.text))
            else:
                m = el.text.strip()[:-2].strip(" \u00b7\u2009") or "1"
                value = math.log10(_number(m)) + _number(sup[0].text)
            out.append((float(el.get("x")), value))
        else:
            out.append((float(el.get("y")) - 0.35 * size, _number("".join(el.itertext()))))
    return out


def _fit(pairs):
    """(a, b) with pixel = a + b value, and the fit's worst residual."""
    p, v = np.array(pairs).T
    b, a = np.polyfit(v, p, 1)
    return a, b, float(np.max(np.abs(a + b * v - p)))


def _mapping(root):
    xt = _ticks(root, "xtick")
    ax, bx, rx = _fit(xt)
    maps = []
    for name in ("magnitude", "phase"):
        ay, by, ry = _fit(_ticks(root, f"{name}-ytick"))
        assert max(rx, ry) < 0.02, "tick labels not evenly spaced"
        maps.append((ax, bx, ay, by))
    return maps


def _polylines(root, cls):
    out = []
    for el in root.iterfind(f".//s:polyline[@class='{cls}']", NS):
        out.append([tuple(map(float, p.split(","))) for p in el.get("points").split()])
    return out


@pytest.mark.parametrize("name", sorted(CASES))
def test_the_curves_are_g_of_j_omega_within_a_pixel(name):
    G, curves = _case(name)
    root = _svg(curves)
    for panel, m in zip(("magnitude", "phase"), _mapping(root)):
        ax, bx, ay, by = m
        runs = _polylines(root, panel)
        assert runs, f"no {panel} curve"
        pts = [p for run in runs for p in run]
        xs = [p[0] for p in pts]
        assert min(xs) == pytest.approx(ax + bx * math.log10(curves.w[0]), abs=0.01)
        assert max(xs) == pytest.approx(ax + bx * math.log10(curves.w[-1]), abs=0.01)
        # the exact curve, unwrapped on a fine grid from the lowest frequency
        fine = np.logspace(math.log10(curves.w[0]), math.log10(curves.w[-1]), 20001)
        phase = np.degrees(np.unwrap(np.angle(G(1j * fine))))

        def exact(lw):
            if panel == "magnitude":
                return _db(abs(G(1j * 10 ** lw)))
            return float(np.interp(lw, np.log10(fine), phase))
        for run in runs:
            probes = run + [((p[0] + q[0]) / 2, (p[1] + q[1]) / 2) for p, q in zip(run, run[1:])]
            for x, y in probes:
                lw = (x - ax) / bx
                want = ay + by * exact(lw)
                top, bottom = ay + by * _ticks(root, f"{panel}-ytick")[-1][1], \
                    ay + by * _ticks(root, f"{panel}-ytick")[0][1]
                want = min(max(want, min(top, bottom)), max(top, bottom))   # clipped
                assert y == pytest.approx(want, abs=1.0), (panel, 10 ** lw)


def _dist(pt, p, q):
    dx, dy = q[0] - p[0], q[1] - p[1]
    t = 0.0 if dx == dy == 0 else max(0.0, min(1.0, ((pt[0] - p[0]) * dx + (pt[1] - p[1]) * dy)
                                              / (dx * dx + dy * dy)))
    return math.hypot(pt[0] - p[0] - t * dx, pt[1] - p[1] - t * dy)


@pytest.mark.parametrize("name", sorted(CASES))
def test_the_asymptotes_pass_through_their_break_points(name):
    _, curves = _case(name)
    root = _svg(curves)
    lw0, lw1 = math.log10(curves.w[0]), math.log10(curves.w[-1])
    for panel, m, given in zip(("magnitude", "phase"), _mapping(root),
                               (curves.asymptote_magnitude, curves.asymptote_phase)):
        ax, bx, ay, by = m
        lines = _polylines(root, f"{panel}-asymptote")
        segs = [(p, q) for run in lines for p, q in zip(run, run[1:])]
        assert segs
        inside = [(w, v) for w, v in given if lw0 <= math.log10(w) <= lw1]
        for w, v in inside:
            pt = (ax + bx * math.log10(w), ay + by * v)
            assert min(_dist(pt, p, q) for p, q in segs) < 0.5, (panel, w, v)
        # clipped to the plot: from the left edge to the right edge when the points go beyond
        xs = [p[0] for run in lines for p in run]
        if given[0][0] < curves.w[0]:
            assert min(xs) == pytest.approx(ax + bx * lw0, abs=0.02)
        if given[-1][0] > curves.w[-1]:
            assert max(xs) == pytest.approx(ax + bx * lw1, abs=0.02)
        # between the break points the line is the straight segment in log ω
        for (w1, v1), (w2, v2) in zip(given, given[1:]):
            for f in (0.25, 0.5, 0.75):
                lw = math.log10(w1) + f * (math.log10(w2) - math.log10(w1))
                if lw0 <= lw <= lw1 and w1 != w2:
                    pt = (ax + bx * lw, ay + by * (v1 + f * (v2 - v1)))
                    assert min(_dist(pt, p, q) for p, q in segs) < 0.5


@pytest.mark.parametrize("name", sorted(CASES))
def test_each_mark_sits_at_its_frequency_on_both_curves(name):
    G, curves = _case(name)
    root = _svg(curves)
    for panel, m in zip(("magnitude", "phase"), _mapping(root)):
        ax, bx, ay, by = m
        dots = [(float(c.get("cx")), float(c.get("cy")))
                for c in root.iterfind(f".//s:circle[@class='{panel}-mark']", NS)]
        assert len(dots) == len(curves.marks)
        for mark in curves.marks:
            g = G(1j * mark.w)
            if panel == "magnitude":
                v = _db(abs(g))
            else:
                fine = np.logspace(math.log10(curves.w[0]), math.log10(mark.w), 5001)
                v = float(np.degrees(np.unwrap(np.angle(G(1j * fine))))[-1])
            want = (ax + bx * math.log10(mark.w), ay + by * v)
            assert min(math.hypot(want[0] - x, want[1] - y) for x, y in dots) < 1.0, \
                (panel, mark)
    guides = {round(p[0][0], 1) for p in _polylines(root, "guide")}
    ax, bx = _mapping(root)[0][:2]
    assert guides == {round(ax + bx * math.log10(mk.w), 1) for mk in curves.marks}


def _text_box(el):
    """A text's box: its estimated width at its size, one em plus 0.3 em per
    subscript level high, from its anchor and the canvas's vertical shifts."""
    size = float(el.get("font-size"))
    runs = _runs(el)
    w = text_width(runs, size)
    sub = max([-r.level for r in runs if r.level < 0] + [0])
    h = size * (1 + 0.3 * sub)
    x, y = float(el.get("x")), float(el.get("y"))
    x0 = {"start": x, "middle": x - w / 2, "end": x - w}[el.get("text-anchor")]
    box = (x0, y - 0.78 * size, x0 + w, y - 0.78 * size + h)
    if "rotate" in el.get("transform", ""):           # the y axes' labels, a quarter turn
        cx, cy = x, y
        return (cx - 0.78 * size, cy - w / 2, cx - 0.78 * size + h, cy + w / 2)
    return box


def _meet(a, b):
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def _seg_in_box(p, q, box, n=12):
    return any(box[0] < p[0] + t / n * (q[0] - p[0]) < box[2] and
               box[1] < p[1] + t / n * (q[1] - p[1]) < box[3] for t in range(n + 1))


@pytest.mark.parametrize("name", sorted(CASES))
def test_labels_collide_with_nothing(name):
    _, curves = _case(name)
    root = _svg(curves)
    texts = list(root.iterfind(".//s:text", NS))
    labels = [t for t in texts if t.get("class") == "mark-label"]
    assert len(labels) == len(curves.marks)
    for lab in labels:
        box = _text_box(lab)
        for other in texts:
            if other is not lab:
                assert not _meet(box, _text_box(other)), ("".join(lab.itertext()),
                                                          "".join(other.itertext()))
        for cls in ("magnitude", "magnitude-asymptote"):
            for run in _polylines(root, cls):
                assert not any(_seg_in_box(p, q, box) for p, q in zip(run, run[1:])), \
                    ("".join(lab.itertext()), cls)
        for c in root.iterfind(".//s:circle", NS):
            x, y, r = (float(c.get(k)) for k in ("cx", "cy", "r"))
            assert not _meet(box, (x - r, y - r, x + r, y + r))


def test_ticks_are_round_and_the_ranges_cover_the_curves():
    _, curves = _case("zeta")
    root = _svg(curves)
    mags = [v for _, v in _ticks(root, "magnitude-ytick")]
    phases = [v for _, v in _ticks(root, "phase-ytick")]
    assert mags == [-40, -20, 0, 20]           # the curve: -40 dB at 100, +14 dB at the peak
    assert phases == [-180, -135, -90, -45, 0]
    assert sorted({v for _, v in _ticks(root, "xtick")}) == [0, 1, 2]
    _, lead = _case("leadlag")      # seven decades, labelled as numbers
    texts = ["".join(t.itertext()) for t in _svg(lead).iterfind(".//s:text[@class='xtick']",
                                                                  NS)]
    assert texts[:8] == ["0.001", "0.01", "0.1", "1", "10", "100", "1000", "10000"]


def test_mark_labels_in_latex():
    assert mark_latex("ω_r = 3.16") == r"\omega_{r}=3.16"
    assert mark_latex("ω_b = 4.2 rad/s") == r"\omega_{b}=4.2\ \mathrm{rad}/s"
    assert mark_latex("M_r ≈ 2 × 3") == r"M_{r}\approx2\times3"
    assert mark_latex("bandwidth −3 dB") == r"\mathrm{bandwidth}\ -3\ \mathrm{dB}"
    with pytest.raises(ValueError):
        mark_latex("ω → ∞ ⇒ 0")


def test_a_notch_breaks_the_curve_and_wide_ranges_use_powers():
    w = tuple(np.logspace(-6, 6, 241))       # a zero on the jω axis at 1: -inf dB there
    g = [(1 - x * x) / (1 + 1j * x) ** 3 for x in w]
    mag = tuple(-math.inf if x == 1 else _db(abs(v)) for x, v in zip(w, g))
    curves = BodeCurves(w, mag, tuple(np.degrees(np.unwrap(np.angle(g)))), (), (), ())
    root = _svg(curves)
    assert len(_polylines(root, "magnitude")) == 2
    xt = _ticks(root, "xtick")
    assert sorted({v for _, v in xt}) == [-6, -4, -2, 0, 2, 4, 6]     # every other decade
    with pytest.raises(ValueError):
        bode_svg(BodeCurves((1.0, 1.0), (0.0, 0.0), (0.0, 0.0), (), (), ()))


needs_tex = pytest.mark.skipif(shutil.which("pdflatex") is None, reason="TeX Live missing")


def _coords(block):
    return [tuple(map(float, c)) for c in re.findall(r"\(([-0-9.]+),([-0-9.]+)\)", block)]


@pytest.mark.parametrize("name", ["zeta", "type1"])
def test_tikz_curve_is_g_of_j_omega(name):
    """The TikZ magnitude in cm, mapped back through its own tick labels."""
    G, curves = _case(name)
    tex = bode_tikz(curves)
    xt = [(float(x), math.log10(float(v)))
          for x, v in re.findall(r"\\pgftext\[(?:left,|right,)?top,at=\{\\pgfpoint\{([-0-9.]+)cm\}"
                                 r"\{[-0-9.]+cm\}\}\]\{\\small\$([0-9.]+)\$\}", tex)]
    yt = [(float(y), float(v)) for y, v in
          re.findall(r"\\pgftext\[right,at=\{\\pgfpoint\{-0.12cm\}\{([-0-9.]+)cm\}\}\]"
                     r"\{\\small\$(-?[0-9]+)\$\}", tex)]
    ax, bx, rx = _fit(xt)
    ay, by, ry = _fit(yt)
    assert rx < 1e-3 and ry < 1e-3
    block = tex.split("% magnitude\n", 1)[1].split(";", 1)[0]
    pts = _coords(block)
    assert len(pts) == len(curves.w)
    for x, y in pts:
        want = ay + by * _db(abs(G(1j * 10 ** ((x - ax) / bx))))
        assert y == pytest.approx(want, abs=0.02)      # 0.2 mm: under a pixel of the PDF at 80 dpi


@needs_tex
def test_tikz_compiles_with_the_sheet_preamble(tmp_path):
    import jinja2
    pre = jinja2.Template((ROOT / "templates" / "preamble.tex.j2").read_text()).render()
    body = "\n\\bigskip\n".join(bode_tikz(_case(n)[1], title=f"case {n}") for n in sorted(CASES))
    signs = curves_of(first_order(1.0), -1, 1, [], [], [
        BodeMark(0.3, "ω_r ≈ 0.3", "resonance"), BodeMark(1.0, "M_r = 5 × 2 dB", "corner"),
        BodeMark(3.0, "ω = 2·√2 rad/s", "bandwidth")])
    body += "\n\\bigskip\n" + bode_tikz(signs, magnitude_label=r"$|X/F|$ (dB)")
    (tmp_path / "b.tex").write_text(pre + "\\begin{document}\n" + body + "\\end{document}\n")
    r = subprocess.run(["pdflatex", "-interaction=nonstopmode", "-halt-on-error", "b.tex"],
                       cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout[-2000:]
    assert "Overfull" not in r.stdout
