"""The frequency-response figures of a sheet (issue #29), against the physics.

Two examples, worked by hand here:

* the forced oscillator (M = 1 kg, k = 25 N/m, b = 2 N s/m, F = 5 sin 4t N):
  X/F = 1/(M s^2 + b s + k), w_n = sqrt(k/M) = 5, zeta = b/(2 sqrt(kM)) = 0.2,
  the resonance w_r = w_n sqrt(1 - 2 zeta^2), the -3 dB point from
  (25 - w^2)^2 + 4 w^2 = 2 * 25^2 (w^2 = 23 + sqrt(1154)), the poles
  -1 +- j sqrt(24), and the steady state 5/|25 - 16 + 8j| sin(4t - atan2(8, 9));
* the base-excited mount (M = 2, k = 800, b = 16): the transmissibility
  V_M/V = (b s + k)/(M s^2 + b s + k), corners k/b = 50 (a zero) and
  w_n = sqrt(k/M) = 20 (zeta = 0.2), its peak and -3 dB point found here
  numerically (scipy) from that formula, a second method.

The Bode SVG beside the Markdown sheet is read back through its own tick
labels (the drawn magnitude within a pixel of |G(jw)|, each mark's guide at
its frequency); the pole-zero SVG's crosses sit at the poles; the LaTeX
sheet carries the TikZ of both and the steady state's dashed curve; the
sketch's overlay is the steady state.
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from scipy import optimize

import symdyn
from symdyn.presentation.sheet.content import sheet_context
from symdyn.presentation.writers.render import render_latex, render_markdown

ROOT = Path(__file__).resolve().parents[3]
NS = {"s": "http://www.w3.org/2000/svg"}


def forced(s):
    return 1 / (s ** 2 + 2 * s + 25)


def mount(s):
    return (16 * s + 800) / (2 * s ** 2 + 16 * s + 800)


WN, ZETA = 5.0, 0.2
FORCED_MARKS = {"corner": [WN], "resonance": [WN * math.sqrt(1 - 2 * ZETA ** 2)],
                "bandwidth": [math.sqrt(23 + math.sqrt(1154))]}


def _mount_marks():
    peak = optimize.minimize_scalar(lambda w: -abs(mount(1j * w)), bounds=(5, 40),
                                    method="bounded", options={"xatol": 1e-10}).x
    bw = optimize.brentq(lambda w: abs(mount(1j * w)) ** 2 - 0.5, peak, 200, xtol=1e-13)
    return {"corner": [20.0, 50.0], "resonance": [peak], "bandwidth": [bw]}


@pytest.fixture(scope="module")
def sheets(tmp_path_factory):
    out = {}
    for name in ("forced_oscillator", "base_excited"):
        sol = symdyn.solve(symdyn.load_problem(ROOT / "examples" / "frequency" / f"{name}.toml"))
        ctx = sheet_context(sol)
        folder = tmp_path_factory.mktemp(name)
        files = render_markdown(sol, str(folder / "p.md"), ctx=ctx)
        for path, text in files.items():
            Path(path).write_text(text)
        out[name] = (ctx, folder, render_latex(sol, ctx=ctx))
    return out


def _main(ctx, output):
    return next(fo for fo in ctx["frequency"] if fo["name"] == output)["main"]


CASES = [("forced_oscillator", "x_M", forced, FORCED_MARKS),
         ("base_excited", "v_M", mount, None)]


@pytest.mark.parametrize("name, output, G, marks", CASES)
def test_the_curves_are_g_of_j_omega_and_the_marks_their_formulas(sheets, name, output, G,
                                                                 marks):
    ctx, _, _ = sheets[name]
    curves = _main(ctx, output)["bode"]
    w = np.array(curves.w)
    g = G(1j * w)
    assert np.allclose(curves.magnitude_db, 20 * np.log10(np.abs(g)), atol=1e-9)
    assert np.allclose(curves.phase_deg, np.degrees(np.unwrap(np.angle(g))), atol=1e-9)
    marks = marks or _mount_marks()
    got = {k: sorted(m.w for m in curves.marks if m.kind == k) for k in marks}
    for kind, want in marks.items():
        assert got[kind] == pytest.approx(sorted(want), rel=1e-7), kind


def test_the_mark_labels_say_their_frequencies(sheets):
    ctx, _, _ = sheets["forced_oscillator"]
    labels = {m.label for m in _main(ctx, "x_M")["bode"].marks}
    assert labels == {"ω_n = 5", "ω_r = 4.796", "ω_B = 7.548"}   # as the text prints them


# --- the files, read back ------------------------------------------------------------------

def _ticks(root, cls):
    out = []
    for el in root.iterfind(f".//s:text[@class='{cls}']", NS):
        text = "".join(el.itertext()).replace("\u2212", "-").replace("\u00b0", "")
        if cls == "xtick":
            out.append((float(el.get("x")), math.log10(float(text))))
        else:
            out.append((float(el.get("y")) - 0.35 * float(el.get("font-size")), float(text)))
    p, v = np.array(out).T
    b, a = np.polyfit(v, p, 1)
    return a, b


@pytest.mark.parametrize("name, output, G, marks", CASES)
def test_the_bode_svg_draws_g_within_a_pixel(sheets, name, output, G, marks):
    _, folder, _ = sheets[name]
    md = (folder / "p.md").read_text()
    assert f"(p-{output}-bode.svg)" in md and f"(p-{output}-poles.svg)" in md
    root = ET.fromstring((folder / f"p-{output}-bode.svg").read_text())
    ax, bx = _ticks(root, "xtick")
    ay, by = _ticks(root, "magnitude-ytick")
    top = min(float(e.get("y")) for e in root.iterfind(".//s:text[@class='magnitude-ytick']", NS))
    pts = [tuple(map(float, p.split(","))) for el in
           root.iterfind(".//s:polyline[@class='magnitude']", NS) for p in el.get("points").split()]
    assert len(pts) > 100
    for x, y in pts:
        want = ay + by * 20 * math.log10(abs(G(1j * 10 ** ((x - ax) / bx))))
        assert y == pytest.approx(want, abs=1.0) or y < top
    guides = sorted({round(float(el.get("points").split()[0].split(",")[0]), 1)
                     for el in root.iterfind(".//s:polyline[@class='guide']", NS)})
    want = sorted({round(ax + bx * math.log10(w), 1)
                   for ws in (marks or _mount_marks()).values() for w in ws})
    assert guides == pytest.approx(want, abs=0.15)


def test_the_pole_zero_svg_has_the_poles_by_hand(sheets):
    _, folder, _ = sheets["forced_oscillator"]
    root = ET.fromstring((folder / "p-x_M-poles.svg").read_text())
    fits = []
    for cls, axis in (("retick", "x"), ("imtick", "y")):
        pairs = [(float(t.get(axis)) - (0.35 * float(t.get("font-size")) if axis == "y" else 0),
                  float(t.text.replace("\u2212", "-")))
                 for t in root.iterfind(f".//s:text[@class='{cls}']", NS)]
        p, v = np.array(pairs).T
        b, a = np.polyfit(v, p, 1)
        fits.append((a, b))
    crosses = []
    for el in root.iterfind(".//s:path[@class='pole']", NS):
        x0, y0, x1, y1 = map(float, re.findall(r"[-0-9.]+", el.get("d"))[:4])
        crosses.append(((x0 + x1) / 2, (y0 + y1) / 2))
    (ax, bx), (ay, by) = fits
    want = [(ax + bx * -1.0, ay + by * q) for q in (math.sqrt(24), -math.sqrt(24))]
    assert len(crosses) == 2
    for wx, wy in want:
        assert min(math.hypot(wx - x, wy - y) for x, y in crosses) < 1.0
    assert not list(root.iterfind(".//s:circle[@class='zero']", NS))


def test_the_latex_sheet_has_both_figures_and_the_steady_state_curve(sheets):
    _, _, tex = sheets["forced_oscillator"]
    assert tex.count("% magnitude asymptote") == 1 and "% phase\n" in tex
    assert r"\omega_{r}=4.796" in tex and r"\omega_{B}=7.548" in tex
    assert r"\draw[dashed, black!70]" in tex and "steady state" in tex
    # G(jw) = 1/(25 - w^2 + 2 j w), its phase the angle of 1 - w^2/25 + j 2w/25: j, never i
    assert r"2 j \omega" in tex and r"\arg\left(1 - \frac{\omega^{2}}{25} + j\," in tex
    assert not re.search(r"[0-9}] i\b|i\\,", tex)
    _, _, tex = sheets["base_excited"]
    assert tex.count("% magnitude asymptote") == 2         # v_M and x_M


def test_the_sketch_overlay_is_the_steady_state_by_hand(sheets):
    ctx, _, _ = sheets["forced_oscillator"]
    o = next(o for o in ctx["outputs"] if o["name"] == "x_M")
    (panel,) = o["sketch"]["panels"]
    amp, phase = 5 / abs(25 - 16 + 8j), -math.atan2(8, 9)
    pts = panel["overlay"]["pts"]
    assert len(pts) > 50 and pts[-1][0] == pytest.approx(o["sketch"]["t_end"])
    for t_, y in pts:
        assert y == pytest.approx(amp * math.sin(4 * t_ + phase), abs=1e-9)


def _box(el):
    """A label's box: its width estimated at its size (svg.text_width of its
    runs); from 0.75 em above the baseline (the digits' and letters' tops) to
    0.25 em below it, and a subscript's drop lower (the labels hold no
    letter with a descender)."""
    from symdyn.presentation.figures.svg import Run, text_width
    size = float(el.get("font-size"))
    runs, drop = [Run(el.text or "", False, 0)], 0.0      # the subscript's bottom
    for sp in el.findall("s:tspan", NS):
        dy = float(sp.get("dy", "0"))
        runs.append(Run(sp.text or "", False, -1 if dy > 0 else 0))
        runs.append(Run(sp.tail or "", False, 0))
        drop = max(drop, dy + 0.2 * 0.72 * size if dy > 0 else 0.0)
    w = text_width(runs, size)
    x, y = float(el.get("x")), float(el.get("y"))
    x0 = {"start": x, "middle": x - w / 2, "end": x - w}[el.get("text-anchor")]
    return (x0, y - 0.75 * size, x0 + w, y + max(0.2 * size, drop))


@pytest.mark.parametrize("name, output", [("forced_oscillator", "x_M"),
                                          ("base_excited", "v_M"), ("base_excited", "x_M")])
def test_the_mark_labels_of_the_sheets_figures_collide_with_nothing(sheets, name, output):
    _, folder, _ = sheets[name]
    root = ET.fromstring((folder / f"p-{output}-bode.svg").read_text())
    labels = list(root.iterfind(".//s:text[@class='mark-label']", NS))
    assert labels
    others = [t for t in root.iterfind(".//s:text", NS) if t.get("class") != "mark-label"]
    boxes = [_box(t) for t in labels]
    for i, a in enumerate(boxes):
        for b in boxes[i + 1:] + [_box(t) for t in others]:
            assert not (a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3])
        for c in root.iterfind(".//s:circle", NS):
            x, y, r = (float(c.get(k)) for k in ("cx", "cy", "r"))
            assert not (a[0] < x + r and x - r < a[2] and a[1] < y + r and y - r < a[3])
        for el in root.iterfind(".//s:polyline[@class='magnitude']", NS):
            pts = [tuple(map(float, p.split(","))) for p in el.get("points").split()]
            assert not any(a[0] < x < a[2] and a[1] < y < a[3] for x, y in pts)
