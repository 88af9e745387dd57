"""The frequency response (docs/frequency.md) of drawn single-input networks
(tests/fuzz/networks.py, `[solve] frequency_response = true`) against G(jω) of the
independent Laplace model (tests/fuzz/laplace_model.py), evaluated here directly:

* the JSON `frequency_response`: G(s) exactly, the DC gain, the high-frequency
  slope, the corners (each real root of G's numerator or denominator a first-order
  corner at its modulus, each complex pair a second-order one with its ζ), the peaks
  of |G(jω)| (local maxima on a dense log grid, refined by Brent's method; a pole on
  the jω axis is no peak) and the -3 dB bandwidth (the first crossing of |G(0)|/√2
  on that grid, refined by Brent's root finder);
* the Bode SVG of the Markdown sheet, read back through its own tick labels as
  tests/presentation/sheet/test_frequency_figures.py reads it: the drawn magnitude
  within a pixel of 20 log10 |G(jω)| (or clipped at the panel's edge), a guide at
  each corner, peak and bandwidth found here.

Nothing here reads symdyn's numbers to make the expected ones.
"""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET

import numpy as np
import sympy
import pytest
from hypothesis import HealthCheck, Phase, event, example, given, note, settings
from scipy import optimize

import symdyn
from laplace_model import Element, s
from networks import Drawn, fuzz_examples, networks
from symdyn.presentation.sheet.content import sheet_context
from symdyn.presentation.writers.frequency_figures import frequency_svgs

SLOW = [HealthCheck.too_slow, HealthCheck.filter_too_much, HealthCheck.function_scoped_fixture]
NS = {"s": "http://www.w3.org/2000/svg"}
GRID = np.logspace(-5, 5, 40001)


class Model:
    """G(s) of the model, reduced: its roots, corners, peaks and bandwidth."""

    def __init__(self, h):
        self.h = sympy.cancel(h)
        num, den = sympy.fraction(self.h)
        self.num, self.den = sympy.Poly(num, s), sympy.Poly(den, s)
        self.nc = [float(c) for c in self.num.all_coeffs()]
        self.dc = [float(c) for c in self.den.all_coeffs()]

    def g(self, w):
        with np.errstate(all="ignore"):
            return np.polyval(self.nc, 1j * np.asarray(w)) / np.polyval(self.dc, 1j * np.asarray(w))

    @staticmethod
    def roots(poly):
        """[(root, multiplicity)] of a polynomial in s, to 30 digits."""
        out = []
        for factor, mult in sympy.factor_list(poly.as_expr(), s)[1]:
            for r in sympy.Poly(factor, s).nroots(n=30, maxsteps=500):
                out.append((complex(r), mult))
        return out

    def corners(self):
        out = []
        for kind, poly in (("zero", self.num), ("pole", self.den)):
            for r, m in self.roots(poly):
                if abs(r) < 1e-12 or r.imag < -1e-12:
                    continue
                second = r.imag > 1e-12
                out.append((abs(r), kind, 2 if second else 1, -r.real / abs(r) if second else None, m))
        return sorted(out, key=lambda c: (c[0], c[1]))

    def axis_poles(self):
        return [abs(r) for r, _ in self.roots(self.den) if abs(r.real) < 1e-12 and abs(r) > 1e-12]

    def peaks(self):
        mag = np.abs(self.g(GRID))
        out = []
        for i in range(1, len(GRID) - 1):
            if not (mag[i] > mag[i - 1] and mag[i] >= mag[i + 1]) or not np.isfinite(mag[i]):
                continue
            if any(abs(GRID[i] - p) < 1e-3 * p for p in self.axis_poles()):
                continue
            res = optimize.minimize_scalar(lambda w: -abs(self.g(w)), bounds=(GRID[i - 1], GRID[i + 1]),
                                           method="bounded", options={"xatol": 1e-13 * GRID[i]})
            out.append((float(res.x), float(abs(self.g(res.x)))))
        return out

    def bandwidth(self):
        g0 = self.h.subs(s, 0)
        if g0 == 0 or not g0.is_finite:
            return None
        level = float(abs(g0)) ** 2 / 2
        f = np.abs(self.g(GRID)) ** 2 - level
        below = np.nonzero(f < 0)[0]
        if not len(below):
            return None
        i = below[0]
        return optimize.brentq(lambda w: abs(self.g(w)) ** 2 - level, GRID[i - 1], GRID[i], xtol=1e-14)


def close(a, b, rel):
    return abs(a - b) <= rel * max(1.0, abs(b))


def check_json(fr, G, text, name):
    tag = f"{name}: "
    got = sympy.sympify(fr["transfer_function"], locals={"s": s})
    assert sympy.cancel(got - G.h) == 0, f"{tag}G(s) {got}, model {G.h}\n{text}"
    g0 = G.h.subs(s, 0)
    if g0.is_finite:
        assert fr["dc_gain"] is not None and close(fr["dc_gain"], float(g0), 1e-9), (fr["dc_gain"], g0, text)
    else:
        assert fr["dc_gain"] is None, (fr["dc_gain"], text)
    assert fr["hf_slope"] == 20 * (G.num.degree() - G.den.degree()), (fr["hf_slope"], text)
    want = G.corners()
    have = [(c["w"], c["kind"], c["order"], c["zeta"], c["multiplicity"]) for c in fr["corners"]]
    assert len(have) == len(want), f"{tag}corners {have}, model {want}\n{text}"
    for h, w in zip(sorted(have, key=lambda c: (c[0], c[1])), want):
        assert close(h[0], w[0], 1e-7) and h[1:3] == w[1:3] and h[4] == w[4], f"{tag}corner {h}, model {w}\n{text}"
        assert (h[3] is None) == (w[3] is None) and (w[3] is None or abs(h[3] - w[3]) < 1e-7), (h, w, text)
    peaks = G.peaks()
    theirs = [(p["w"], p["M"]) for p in fr["resonances"]]
    assert len(theirs) == len(peaks), f"{tag}peaks {theirs}, model {peaks}\n{text}"
    for (wg, mg), (ww, mw) in zip(theirs, peaks):
        assert close(wg, ww, 1e-5) and close(mg, mw, 1e-7), f"{tag}peak {(wg, mg)}, model {(ww, mw)}\n{text}"
    if peaks:
        top = max(peaks, key=lambda p: p[1])
        assert close(fr["resonance"]["w"], top[0], 1e-5), (fr["resonance"], top, text)
    else:
        assert fr["resonance"] is None, (fr["resonance"], text)
    bw = G.bandwidth()
    if bw is None:
        assert fr["bandwidth"] is None, f"{tag}bandwidth {fr['bandwidth']}, model none\n{text}"
    else:
        assert fr["bandwidth"] is not None and close(fr["bandwidth"], bw, 1e-6), \
            f"{tag}bandwidth {fr['bandwidth']}, model {bw}\n{text}"
    return [c[0] for c in want] + [p[0] for p in peaks] + ([bw] if bw is not None else [])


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


def check_svg(svg, G, marks, text, name):
    root = ET.fromstring(svg)
    ax, bx = _ticks(root, "xtick")
    ay, by = _ticks(root, "magnitude-ytick")
    frame = next(el for el in root.iterfind(".//s:polyline", NS) if len(el.get("points").split()) == 5)
    ys = [float(p.split(",")[1]) for p in frame.get("points").split()]
    top, bottom = min(ys), max(ys)
    pts = [tuple(map(float, p.split(","))) for el in root.iterfind(".//s:polyline[@class='magnitude']", NS)
           for p in el.get("points").split()]
    assert len(pts) > 100, (len(pts), text)
    for x, y in pts:
        want = ay + by * 20 * math.log10(abs(G.g(10 ** ((x - ax) / bx))))
        assert abs(y - want) <= 1.0 or y <= top + 0.6 or y >= bottom - 0.6, \
            f"{name}: the drawn magnitude at x = {x} is y = {y}, |G(jw)| gives {want}\n{text}"
    guides = sorted({float(el.get("points").split()[0].split(",")[0])
                     for el in root.iterfind(".//s:polyline[@class='guide']", NS)})
    x0, x1 = min(x for x, _ in pts), max(x for x, _ in pts)
    want = sorted({ax + bx * math.log10(w) for w in marks if x0 - 0.5 <= ax + bx * math.log10(w) <= x1 + 0.5})
    for g in guides:
        assert any(abs(g - w) < 0.3 for w in want), f"{name}: a guide at x = {g}, marks at {want}\n{text}"
    for w in want:
        assert any(abs(g - w) < 0.3 for g in guides), f"{name}: no guide at x = {w} ({guides})\n{text}"


@settings(max_examples=fuzz_examples(8), suppress_health_check=SLOW)
@given(sy=networks(max_stores=5, max_sources=1, symbolic=False, extra_solve=("frequency_response = true",)))
def test_frequency_response_against_g_of_j_omega(sy, tmp_path):
    check_frequency(sy, tmp_path)


def check_frequency(sy, tmp_path):
    text = sy.toml()
    note(text)
    path = tmp_path / "p.toml"
    path.write_text(text)
    sol = symdyn.solve(symdyn.load_problem(str(path)))
    result = json.loads(json.dumps(symdyn.to_json(sol)))
    (src,) = sy.sources()
    model, _ = sy.laplace()
    svgs = frequency_svgs("p", sheet_context(sol))
    for out in result["outputs"]:
        name = out["variable"]
        fr = out["frequency_response"]
        assert fr["input"] == src.name and fr["numeric"], (fr["input"], text)
        G = Model(model[name][1][src.name])
        marks = check_json(fr, G, text, name)
        event(f"peaks {len(marks) - len(G.corners())}, poles on the jw axis "
              f"{len(G.axis_poles())}")
        check_svg(svgs[f"p-{name}-bode.svg"], G, marks, text, name)


def undamped_mass_spring():
    """The smallest network the strategy found: M = 1, k = 2, a force: V/F = s/(s^2 + 2)."""
    sy = Drawn()
    sy.elements += [Element("A", "trans", "M1", "m1", "g", 1), Element("T", "trans", "k1", "m1", "g", 2),
                    Element("U", "trans", "U1", "g", "m1", shape="step", amp=1)]
    sy.subnets, sy.outputs = [("trans", ["m1"])], ["v_M1"]
    sy.extra_solve = ["frequency_response = true"]
    return sy


@settings(phases=[Phase.explicit], suppress_health_check=SLOW)
@example(sy=undamped_mass_spring())
@given(sy=networks(max_stores=5, max_sources=1, symbolic=False, extra_solve=("frequency_response = true",)))
def test_undamped_bode_figure_draws_its_curve(sy, tmp_path):
    """Found by the strategy: a pole on the jw axis at an irrational frequency
    (M = 1, k = 2: w_n = sqrt(2)) was sampled at float(w_n) as a finite 310 dB
    (docs/json.md: null where the magnitude is infinite), which set the Bode
    figure's axis: the SVG drew a 3-point spike."""
    check_frequency(sy, tmp_path)
