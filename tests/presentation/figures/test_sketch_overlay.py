"""The steady state drawn over a sinusoidally forced response (issue #29).

m x'' + b x' + k x = F sin(w t): by hand the steady state is
|G(jw)| F sin(w t + arg G(jw)) with G(jw) = 1/(k - m w^2 + j b w). The
overlay's samples are that curve within the sketch's tolerance, the y range
covers it, its label sits inside the panel, the SVG draws it dashed and the
TikZ panel carries its path; without an overlay nothing changes (the
committed sheets' freshness test checks the bytes).
"""

import cmath
import math

import numpy as np
import pytest
import sympy

from symdyn.model.elements import t as T_
from symdyn.model.problem import problem_from_dict
from symdyn.presentation.figures.sketch import OVERLAY_LABEL, TOLERANCE, sketch_data, sketch_svg
from symdyn.presentation.figures.sketch_tikz import tikz_panel
from symdyn.solution.solve import solve


def _forced(m, b, k, F, w):
    els = [{"kind": "force_source", "name": "F", "nodes": ["g", "1"], "input": "sin",
            "amplitude": F, "frequency": w},
           {"kind": "mass", "name": "M", "nodes": ["1"]},
           {"kind": "spring", "name": "k", "nodes": ["1", "g"]},
           {"kind": "damper", "name": "b", "nodes": ["1", "g"]}]
    sol = solve(problem_from_dict({"title": "forced", "parameters": {"M": m, "b": b, "k": k},
                                   "element": els, "solve": {"outputs": ["x_M"]}}))
    G = 1 / (k - m * w * w + 1j * b * w)
    amp, phase = abs(G) * F, cmath.phase(G)
    return sol.outputs["x_M"], amp, phase, w


def _check(panel, amp, phase, w):
    ts, ys = np.array(panel["overlay"]["pts"]).T
    span = panel["y1"] - panel["y0"]
    assert ts[0] == 0 and ts[-1] == pytest.approx(panel["x1"])
    assert np.allclose(ys, amp * np.sin(w * ts + phase), atol=1e-9 * amp)
    mids = (ts[:-1] + ts[1:]) / 2          # the straight lines between samples stay close
    assert np.max(np.abs((ys[:-1] + ys[1:]) / 2 - amp * np.sin(w * mids + phase))) \
        < TOLERANCE * span
    assert panel["y0"] < ys.min() and ys.max() < panel["y1"]
    assert [x for x in panel["texts"] if x["text"] == OVERLAY_LABEL] == \
        [{"t": panel["x1"], "y": panel["y1"], "text": OVERLAY_LABEL, "pos": "below left"}]


def test_steady_state_over_the_response():
    res, amp, phase, w = _forced(1, 4, 100, 10, 7)
    yss = amp * sympy.sin(w * T_ + phase)
    data = sketch_data(res, overlay=yss)
    assert len(data["panels"]) == 1
    _check(data["panels"][0], amp, phase, w)
    plain = sketch_data(res)
    assert "overlay" not in plain["panels"][0]
    assert data["t"] == plain["t"] and data["y"] == plain["y"]       # the response unchanged
    svg = sketch_svg(data, "$x_M$ (m)")
    assert svg.count('class="overlay"') == 1 and OVERLAY_LABEL in svg
    assert 'class="overlay"' not in sketch_svg(plain, "$x_M$ (m)")
    pic = tikz_panel(data["panels"][0])
    assert pic["overlay"]["path"].count("(") == len(data["panels"][0]["overlay"]["pts"])
    assert "overlay" not in tikz_panel(plain["panels"][0])
    # a function of an array of times draws the same curve
    _check(sketch_data(res, overlay=lambda x: amp * np.sin(w * x + phase))["panels"][0],
           amp, phase, w)


def test_steady_state_with_a_fast_transient():
    """wn = 100, zeta = 0.001: the transient rings for thousands of cycles, so the
    window is an envelope; the steady state at 7 rad/s makes more than 25
    cycles there, so it is drawn over the first cycles only."""
    res, amp, phase, w = _forced(1, 0.2, 10000, 10, 7)
    data = sketch_data(res, overlay=amp * sympy.sin(w * T_ + phase))
    assert data["envelope"]
    whole, first = data["panels"]
    assert "overlay" not in whole
    assert w * whole["x1"] / (2 * math.pi) > 25
    _check(first, amp, phase, w)
