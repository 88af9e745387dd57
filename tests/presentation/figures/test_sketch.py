"""The response sketch (#14): the drawn polyline stays within 0.5 % of the
plotted range of the true response between its points, a fast oscillation
is drawn as its envelope with a panel of the first cycles, the marks sit at
the key figures (checked against hand derivations), the jump at t = 0 is
drawn only where the output jumps, tick labels are readable at any scale,
and the SVG and the TikZ draw the same points."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
import sympy
from conftest import solved

from symdyn.model.elements import t as T_
from symdyn.model.problem import problem_from_dict
from symdyn.presentation.writers.render import render_latex
from symdyn.presentation.figures.sketch import sketch_data, sketch_svg
from symdyn.presentation.figures.sketch_tikz import TIKZ_HEIGHT, TIKZ_WIDTH
from symdyn.presentation.figures.svg import axis_ticks
from symdyn.solution.response import NumericResponse, sample
from symdyn.solution.solve import solve

from conftest import EXAMPLE_NAMES

EXAMPLES = [n + ".toml" for n in EXAMPLE_NAMES]
FRACTIONS = np.array([0.125, 0.25, 1 / 3, 0.5, 2 / 3, 0.75, 0.875])


def _evaluator(y):
    """The response at any times, not through the sketch: sympy's lambdify
    of the closed form (numpy), the engine's quadrature for a numeric one."""
    if isinstance(y, NumericResponse):
        return lambda x: sample(y, x)
    f = sympy.lambdify(T_, y, modules="numpy")
    return lambda x: np.real(np.asarray(f(x), dtype=complex)) * np.ones_like(x)


def _curves(panel):
    return [ln["pts"] for ln in panel["lines"] if ln["style"] == "curve" and len(ln["pts"]) > 2]


def _assert_within_bound(res, data):
    """Between every two drawn points, the response departs from the chord by
    at most 0.5 % of the drawn range (max - min of the curve, 0 and y(0-))."""
    f = _evaluator(res.response)
    for panel in data["panels"]:
        for pts in _curves(panel):
            ts, ys = np.array(pts).T
            assert np.all(np.diff(ts) > 0)
            assert np.allclose(ys, f(ts), rtol=1e-9, atol=1e-12 * np.abs(ys).max())
            q = ts[:-1, None] + np.diff(ts)[:, None] * FRACTIONS
            chord = ys[:-1, None] + np.diff(ys)[:, None] * FRACTIONS
            exact = f(q.ravel()).reshape(q.shape)
            span = max(ys.max(), 0.0, data["before"]) - min(ys.min(), 0.0, data["before"])
            worst = np.abs(exact - chord).max()
            assert worst <= 0.005 * span, (res.name, worst / span)


@pytest.mark.parametrize("name", EXAMPLES)
def test_every_example_is_drawn_within_half_a_percent(name):
    for res in solved(name).outputs.values():
        if res.figures is None or res.response is None:
            continue
        data = sketch_data(res)
        _assert_within_bound(res, data)
        assert len(data["t"]) <= 4000
        drawn = _curves(data["panels"][-1])[0]          # the samples given are those drawn
        assert [p[0] for p in drawn] == data["t"] and [p[1] for p in drawn] == data["y"]
        fig = res.figures
        if fig.peak_time is not None and fig.peak_time <= data["t_end"]:
            # the drawn extreme is the key figures' peak
            ys = np.array(data["y"])
            drawn = ys.max() if fig.peak_value >= ys[0] else ys.min()
            assert drawn == pytest.approx(fig.peak_value, abs=0.005 * np.ptp(ys))


def _msd(m, b, k, f=1.0, outputs=("x_M",), initial=None, source=True):
    els = [{"kind": "mass", "name": "M", "nodes": ["1"]},
           {"kind": "spring", "name": "k", "nodes": ["1", "g"]},
           {"kind": "damper", "name": "b", "nodes": ["1", "g"]}]
    if source:
        els.insert(0, {"kind": "force_source", "name": "F", "nodes": ["g", "1"],
                       "input": "step", "amplitude": f})
    return solve(problem_from_dict({"title": "m-k-b", "parameters": {"M": m, "b": b, "k": k},
                                    "element": els, "solve": {"outputs": list(outputs)},
                                    "initial": initial or {}}))


def _points(panel, label):
    return [(p["t"], p["y"]) for p in panel["points"] if p["label"] == label]


def test_lightly_damped_shock_absorber_peak_and_envelope():
    """m x'' + b x' + k x = 1 with m = 1, b = 0.2, k = 100: by hand wn = 10,
    zeta = 0.01, wd = wn sqrt(1 - zeta^2), t_p = pi/wd, x_p = (1 + exp(-zeta pi
    / sqrt(1 - zeta^2)))/k; 5 decay times (50 s) hold 80 cycles, so the window
    is drawn as the envelope 1/k (1 +- e^{-zeta wn t}/sqrt(1 - zeta^2)) and the
    first cycles as the curve."""
    res = _msd(1, 0.2, 100).outputs["x_M"]
    zeta, wn = 0.01, 10.0
    wd = wn * math.sqrt(1 - zeta ** 2)
    tp, xp = math.pi / wd, (1 + math.exp(-zeta * math.pi / math.sqrt(1 - zeta ** 2))) / 100
    data = sketch_data(res)
    assert data["envelope"] and len(data["panels"]) == 2
    whole, first = data["panels"]
    assert whole["x1"] == pytest.approx(50.0)
    assert "envelope" in whole["title"] and first["title"] == "first cycles"
    # the drawn maximum is the exact peak
    ys = np.array(data["y"])
    assert ys.max() == pytest.approx(xp, rel=0.005)
    assert _points(first, "peak") == [(pytest.approx(tp, rel=1e-9), pytest.approx(xp, rel=1e-9))]
    # the envelope, by hand
    env = [ln["pts"] for ln in whole["lines"] if ln["style"] == "envelope"]
    assert len(env) == 2
    for pts, sign in zip(env, (1, -1)):
        ts, vs = np.array(pts).T
        hand = (1 + sign * np.exp(-zeta * wn * ts) / math.sqrt(1 - zeta ** 2)) / 100
        assert np.allclose(vs, hand, atol=1e-9)
        assert ts[0] == 0 and ts[-1] == pytest.approx(50.0)
    # the 2 % band about the final value 1/k, and t_s on its edge
    band = [fl["pts"] for fl in whole["fills"] if fl["style"] == "band"]
    assert len(band) == 1
    ys_band = sorted({round(p[1], 12) for p in band[0]})
    assert ys_band == [pytest.approx(0.01 - 0.0002, abs=1e-9), pytest.approx(0.01 + 0.0002, abs=1e-9)]
    assert _points(whole, "settling")[0][0] == pytest.approx(res.figures.settling_time)
    # the curve of the first cycles: within the bound, 20 points a period or more
    _assert_within_bound(res, data)
    cycles = data["t_end"] * wd / (2 * math.pi)
    assert cycles >= 3 and len(data["t"]) >= 20 * cycles
    # the svg says what it draws
    svg = sketch_svg(data, "$x_M$ (m)")
    assert "envelope" in svg and "first cycles" in svg


@pytest.mark.parametrize("b", [0.9, 4.0])
def test_cantilever_like_release_from_a_displacement(b):
    """M = 1, k = 2025 + (b/2)^2, released with the spring force F_k(0-) = 10:
    by hand F_k = 10 e^{-b t/2} (cos 45 t + b/90 sin 45 t), the first extreme
    the trough -10 e^{-b pi/90} at t = pi/45. b = 4: 18 cycles in 2.5 s,
    drawn whole; b = 0.9: 80 cycles, the envelope and the first cycles."""
    res = _msd(1, b, 2025 + (b / 2) ** 2, outputs=("F_k",), initial={"F_k": 10},
               source=False).outputs["F_k"]
    data = sketch_data(res)
    _assert_within_bound(res, data)
    ts, ys = np.array(data["t"]), np.array(data["y"])
    hand = 10 * np.exp(-b * ts / 2) * (np.cos(45 * ts) + b / 90 * np.sin(45 * ts))
    assert np.allclose(ys, hand, atol=1e-9)
    assert ys.min() == pytest.approx(-10 * math.exp(-b * math.pi / 90), abs=0.005 * 20)
    assert data["envelope"] == (b < 1)
    cycles = ts[-1] * 45 / (2 * math.pi)
    assert len(ts) >= 20 * cycles
    if b > 1:
        assert cycles > 15
    # released at rest: no jump at t = 0, the stretch before at 10
    panel = data["panels"][-1]
    assert not [ln for ln in panel["lines"] if ln["style"] == "jump"]
    assert data["before"] == 10 and ys[0] == pytest.approx(10)


def test_first_order_tau_mark_and_the_jump_of_a_capacitor_current():
    """examples/rc_parallel (R = 2, C = 1/2, Is = 3, at rest): by hand v_C =
    6 (1 - e^{-t}) has no jump, tau = 1 with v_C(tau) = 6 (1 - 1/e); i_C = 3
    e^{-t} jumps from 0 at 0- to 3 at 0+, drawn dotted at t = 0."""
    sol = solved("domains/rc_parallel.toml")
    v = sketch_data(sol.outputs["v_C"])
    (panel,) = v["panels"]
    assert _points(panel, "tau") == [(pytest.approx(1.0), pytest.approx(6 * (1 - math.exp(-1))))]
    assert not [ln for ln in panel["lines"] if ln["style"] == "jump"]
    i = sketch_data(sol.outputs["i_C"])
    (panel,) = i["panels"]
    jumps = [ln["pts"] for ln in panel["lines"] if ln["style"] == "jump"]
    assert jumps == [[[0.0, 0.0], [0.0, pytest.approx(3.0)]]]
    before = panel["lines"][[ln["style"] for ln in panel["lines"]].index("curve")]["pts"]
    assert before == [[panel["x0"], 0.0], [0.0, 0.0]]
    svg = sketch_svg(i, "$i_C$ (A)")
    assert 'stroke-dasharray="1.2 2"' in svg          # the jump, dotted


def test_tick_labels_in_engineering_notation():
    assert axis_ticks([0, 2e-5, 4e-5, 6e-5]) == (["0", "20", "40", "60"], -6)
    assert axis_ticks([0, 25000.0, 50000.0]) == (["0", "25", "50"], 3)
    assert axis_ticks([0, 0.5, 1.0]) == (["0.0", "0.5", "1.0"], 0)
    # outputs of amplitude 1e-4 and 1e5: x_M = F/k at the end
    for f, scale in ((0.01, 1e-4), (1e7, 1e5)):
        res = _msd(1, 2, 100, f=f).outputs["x_M"]
        data = sketch_data(res)
        (panel,) = data["panels"]
        e = panel["yexp"]
        assert e % 3 == 0 and e != 0
        labels = panel["ylabels"]
        assert len(set(labels)) == len(labels) > 3
        for v, s in zip(panel["yticks"], labels):
            assert float(s) * 10.0 ** e == pytest.approx(v, rel=1e-9, abs=1e-12 * scale)
            assert len(s.lstrip("-")) <= 5
        svg = sketch_svg(data, "$x_M$ (m)")
        assert f">{e}</tspan>".replace("-", "\u2212") in svg     # 10^e in the axis label
        assert ">0.000<" not in svg


def _svg_polylines(svg):
    return [np.array([[float(v) for v in p.split(",")] for p in pts.split()])
            for pts in re.findall(r'<polyline points="([^"]*)"', svg)]


def _tikz_pictures(tex):
    """Each sketch panel of a LaTeX sheet: ``{"draws": [(options, points cm)],
    "points": [(label, (x, y) cm)]}`` (the graph's pictures have other options)."""
    out = []
    for body in re.findall(r"\\begin\{tikzpicture\}\[line join=round\](.*?)\\end\{tikzpicture\}",
                           tex, flags=re.S):
        draws = [(opts, np.array([[float(v) for v in c.split(",")]
                                  for c in re.findall(r"\(([-0-9.]+,[-0-9.]+)\)", path)]))
                 for opts, path in re.findall(r"\\draw(?:\[([^\]]*)\])? (\([-0-9.]+,[^;]*);", body)]
        points = [(label, tuple(float(v) for v in at.split(",")))
                  for at, label in re.findall(r"\\fill \(([-0-9.]+,[-0-9.]+)\) circle[^\n]*\n"
                                              r"\\node\[[^\]]*\] at \([^)]*\) \{([^}]*)\}", body)]
        out.append({"draws": draws, "points": points, "body": body})
    return out


def _tikz_plots(tex):
    return [pts for pic in _tikz_pictures(tex) for opts, pts in pic["draws"]
            if opts and "gray!20" not in opts and not opts.startswith("-")]


def _to_data(panel, pts):
    """TikZ centimetres back to the panel's data (its affine map)."""
    x = panel["x0"] + pts[:, 0] / TIKZ_WIDTH * (panel["x1"] - panel["x0"])
    y = panel["y0"] + pts[:, 1] / TIKZ_HEIGHT * (panel["y1"] - panel["y0"])
    return x, y


@pytest.mark.parametrize("case", ["light", "mechanical/cantilever_beam.toml"])
def test_svg_and_tikz_draw_the_same_points(case):
    """Every curve of the TikZ, mapped to the SVG's pixels by the panel's
    affine map, is a polyline of the SVG; and the drawn peak is the key
    figures' peak."""
    sol = _msd(1, 0.2, 100) if case == "light" else solved(case)
    out = next(iter(sol.outputs))
    res = sol.outputs[out]
    data = sketch_data(res)
    svg = sketch_svg(data, "$y$ (m)")
    tex = render_latex(sol)
    polylines = _svg_polylines(svg)
    plots = [p for p in _tikz_plots(tex) if len(p) > 2]
    assert len(plots) >= len(data["panels"])
    matched = 0
    for plot in plots:
        for pl in polylines:
            if len(pl) != len(plot):
                continue
            # the affine map from the picture's cm to pixels, fitted on the end points
            sx = (pl[-1, 0] - pl[0, 0]) / (plot[-1, 0] - plot[0, 0])
            ys_ = plot[:, 1]
            k = int(np.argmax(np.abs(ys_ - ys_[0])))
            sy = (pl[k, 1] - pl[0, 1]) / (ys_[k] - ys_[0]) if ys_[k] != ys_[0] else 0.0
            px = pl[0, 0] + sx * (plot[:, 0] - plot[0, 0])
            py = pl[0, 1] + sy * (ys_ - ys_[0])
            if np.allclose(px, pl[:, 0], atol=0.02) and np.allclose(py, pl[:, 1], atol=0.02):
                matched += 1
                break
    assert matched == len(plots)
    # the drawn peak, mapped back to data, is the key figures' peak
    tp, yp = res.figures.peak_time, res.figures.peak_value
    pics = _tikz_pictures(tex)[:len(data["panels"])]
    peaks = [_to_data(panel, np.array([at])) for panel, pic in zip(data["panels"], pics)
             for label, at in pic["points"] if label == "peak"]
    assert peaks, "no peak drawn"
    (pt, py), = peaks
    assert pt[0] == pytest.approx(tp, rel=1e-4) and py[0] == pytest.approx(yp, rel=1e-4)
    panel = data["panels"][-1]
    (curve,) = [p for p in plots if len(p) == len(data["t"])]
    assert _to_data(panel, curve)[1].max() == pytest.approx(yp, rel=1e-4)


PIXEL = 0.2 / 60 * 2.54    #: cm: a fifth of a pixel at 60 dpi


@pytest.mark.parametrize("name", ["domains/rlc_series.toml", "mechanical/cantilever_beam.toml", "domains/thermal_wall.toml",
                                  "ps3/problem2.toml"])
def test_tikz_curve_is_the_analytic_response(name):
    """The LaTeX sheet's plain TikZ curves (no pgfplots), mapped back from
    centimetres to data by the axes' limits, lie on the response evaluated
    independently (sympy lambdify of the closed form, or the engine's
    quadrature for a numeric one) within a fifth of a pixel at 60 dpi, every
    drawn point inside the plotting area; the tick marks sit at the ticks'
    values."""
    sol = solved(name)
    tex = render_latex(sol)
    assert "pgfplots" not in tex and "\\addplot" not in tex
    pics = iter(_tikz_pictures(tex))
    checked = 0
    for res in sol.outputs.values():
        if res.figures is None or res.response is None:
            continue
        f = _evaluator(res.response)
        data = sketch_data(res)
        for panel in data["panels"]:
            pic = next(pics)
            curves = [pts for opts, pts in pic["draws"] if opts == "thick, black" and len(pts) > 2]
            assert curves
            for pts in curves:
                assert (pts[:, 0] >= -1e-9).all() and (pts[:, 0] <= TIKZ_WIDTH + 1e-9).all()
                assert (pts[:, 1] >= -1e-9).all() and (pts[:, 1] <= TIKZ_HEIGHT + 1e-9).all()
                t_, y_ = _to_data(panel, pts)
                exact = f(t_)
                sy = TIKZ_HEIGHT / (panel["y1"] - panel["y0"])
                assert np.abs(exact - y_).max() * sy <= PIXEL
                checked += len(pts)
            (ticks,) = [pts for opts, pts in pic["draws"] if opts == ""]    # one path of marks
            marks = ticks.reshape(-1, 2, 2)
            xs = sorted(m[0, 0] for m in marks if m[0, 0] == m[1, 0])
            labels = re.findall(r"\\pgftext\[top,at=\{\\pgfpoint\{([-0-9.]+)cm\}", pic["body"])
            assert sorted(float(v) for v in labels) == pytest.approx(xs, abs=1e-9)
            want = [(v - panel["x0"]) / (panel["x1"] - panel["x0"]) * TIKZ_WIDTH
                    for v in panel["xticks"]]
            assert xs == pytest.approx(sorted(want), abs=1e-4)
    assert checked > 100


def test_fast_oscillation_outside_the_exponential_polynomials():
    """M x'' + b x' + k x = 1/(1 + t) (M = 1, b = 1/5, k = 400: wd ~ 20 rad/s,
    159 cycles in 50 s): the closed form holds exponential integrals, so no
    closed-form envelope; the window is drawn as the lines through the
    computed peaks, the first cycles as the curve, within the bound."""
    els = [{"kind": "force_source", "name": "F", "nodes": ["g", "1"], "input": "expression",
            "expression": "1/(1+t)"},
           {"kind": "mass", "name": "M", "nodes": ["1"]},
           {"kind": "damper", "name": "b", "nodes": ["1", "g"]},
           {"kind": "spring", "name": "k", "nodes": ["1", "g"]}]
    sol = solve(problem_from_dict({"title": "t", "parameters": {"M": 1, "b": "1/5", "k": 400},
                                   "element": els, "solve": {"outputs": ["x_M"]}}))
    res = sol.outputs["x_M"]
    assert res.response.has(sympy.Ei)
    data = sketch_data(res)
    whole, first = data["panels"]
    assert "envelope" in whole["title"] and first["title"] == "first cycles"
    import mpmath
    g = sympy.lambdify(T_, res.response, modules="mpmath")

    def exact(x):
        return np.array([float(mpmath.re(g(mpmath.mpf(float(v))))) for v in np.ravel(x)]
                        ).reshape(np.shape(x))
    upper = next(ln["pts"] for ln in whole["lines"] if ln["style"] == "envelope")
    ts, vs = np.array(upper).T
    assert len(ts) > 100                                  # about one peak a cycle
    assert np.allclose(vs[::5], exact(ts[::5]), atol=1e-9)   # the peaks lie on the response
    span = max(data["y"]) - min(data["y"])
    ts, ys = np.array(data["t"]), np.array(data["y"])
    q = ts[:-1, None] + np.diff(ts)[:, None] * FRACTIONS[2:5]      # 1/3, 1/2, 2/3
    chord = ys[:-1, None] + np.diff(ys)[:, None] * FRACTIONS[2:5]
    assert np.abs(exact(q.ravel()).reshape(q.shape) - chord).max() <= 0.005 * span
    assert len(ts) >= 20 * ts[-1] * 20 / (2 * math.pi)   # 20 points a period
