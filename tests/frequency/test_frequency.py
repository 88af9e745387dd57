"""The frequency stage against answers derived by hand.

Each expected value comes from the textbook formulas (a first-order lag's
corner at 1/tau and -45 degrees there; w_r = w_n sqrt(1 - 2 zeta^2) and
M_r = 1/(2 zeta sqrt(1 - zeta^2)) of a second-order system; the slopes of a
lead-lag's straight lines added up by hand), from dense numeric evaluation
of a transfer function written in the test (the quarter car's two peaks),
or from a long numeric simulation of state equations written in the test
(the sinusoidal steady state).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import sympy
from scipy import integrate, optimize

import symdyn
from symdyn.frequency.response import phase_degrees, transfer_response
from symdyn.model.problem import problem_from_dict

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
R = sympy.Rational


def test_first_order_lag_corner_bandwidth_and_phase():
    # G = 1/(tau s + 1), tau = 0.1 s: corner and -3 dB point at 1/tau = 10 rad/s, -45 deg there
    fr = transfer_response([1], [1, R(1, 10)])
    (f,) = fr.factors
    assert (f.kind, f.role, f.corner, f.slope_change, f.phase_change) == \
        ("first", "pole", 10, -20, -90)
    assert fr.bandwidth == pytest.approx(10.0, rel=1e-12)
    assert phase_degrees(fr, [10.0])[0] == pytest.approx(-45.0, abs=1e-12)
    mag = float(fr.magnitude.subs(fr.w_symbol, 10))
    assert mag == pytest.approx(2 ** -0.5, rel=1e-14)          # -3.01 dB
    assert fr.dc_gain == 1 and fr.hf_slope == -20 and fr.peaks == ()
    # straight lines: 0 dB to the corner, then -20 dB/decade: -20 dB at 100 rad/s
    assert fr.asymptote_magnitude == ((1.0, 0.0), (10.0, 0.0), (100.0, -20.0))
    # phase: 0 until w_c/10, -45 at w_c, -90 from 10 w_c
    assert fr.asymptote_phase == ((1.0, 0.0), (100.0, -90.0))
    assert [(s.w_from, s.w_to, s.slope) for s in fr.segments] == [(0, 10, 0), (10, None, -20)]


@pytest.mark.parametrize("zeta", [R(1, 10), R(1, 2)])
def test_second_order_resonance_from_the_formulas(zeta):
    wn = 3
    fr = transfer_response([wn**2], [wn**2, 2 * zeta * wn, 1])
    z = float(zeta)
    w_r = wn * math.sqrt(1 - 2 * z * z)
    M_r = 1 / (2 * z * math.sqrt(1 - z * z))
    (f,) = fr.factors
    assert f.kind == "second" and f.corner == wn and f.zeta == zeta
    assert f.resonance.exists
    assert f.resonance.w_value == pytest.approx(w_r, rel=1e-14)
    assert f.resonance.M_value == pytest.approx(M_r, rel=1e-14)
    # the peak of |G| solved exactly is the formulas' (the DC gain is 1)
    (peak,) = fr.peaks
    assert peak.w == pytest.approx(w_r, rel=1e-12) and peak.M == pytest.approx(M_r, rel=1e-12)
    assert fr.resonance == peak


def test_no_resonance_above_one_over_root_two():
    fr = transfer_response([9], [9, R(24, 5), 1])          # wn = 3, zeta = 0.8
    (f,) = fr.factors
    assert f.zeta == R(4, 5) and not f.resonance.exists
    assert fr.peaks == () and fr.resonance is None
    # |G| falls from w = 0: the -3 dB point of 9/(s^2 + 4.8 s + 9), solved by hand:
    # (9 - w^2)^2 + 23.04 w^2 = 162  ->  x = w^2 = (-5.04 + sqrt(5.04^2 + 4*81))/2
    x = (-(23.04 - 18) + math.sqrt((23.04 - 18) ** 2 + 4 * 81)) / 2
    assert fr.bandwidth == pytest.approx(math.sqrt(x), rel=1e-12)


def test_lead_lag_two_corners_and_the_slope_of_each_segment():
    # G = (1 + s/2)/(1 + s/20): a zero at 2, a pole at 20 rad/s
    fr = transfer_response([1, R(1, 2)], [1, R(1, 20)])
    assert [(f.role, f.corner) for f in fr.corners] == [("zero", 2), ("pole", 20)]
    # slopes: 0 below 2, +20 between, 0 above 20; magnitude 0 dB, then +20 dB at 20
    assert [(s.w_from, s.w_to, s.slope) for s in fr.segments] == \
        [(0, 2, 0), (2, 20, 20), (20, None, 0)]
    assert [s.db_from for s in fr.segments] == [0.0, 0.0, 20.0]
    assert fr.asymptote_magnitude == ((0.1, 0.0), (2.0, 0.0), (20.0, 20.0), (1000.0, 20.0))
    # phase: the zero's line from 0.2 to 20 (+45/decade), the pole's from 2 to 200
    assert fr.asymptote_phase == ((0.1, 0.0), (0.2, 0.0), (2.0, 45.0), (20.0, 45.0),
                                  (200.0, 0.0), (1000.0, 0.0))
    assert fr.dc_gain == 1 and fr.hf_slope == 0
    assert fr.bandwidth is None and fr.bandwidth_note == "never"    # a lead never falls


def _quarter_car_velocity(w, m1=50.0, m2=250.0, k1=1e4, k2=1e5, b=1e3):
    """V_m2/V of the quarter car at s = j w, from Newton's law for each mass written
    here in velocities (a spring's force is k/s times its velocity difference):
    (m1 s + b + (k1 + k2)/s) V1 - (b + k1/s) V2 = (k2/s) V and
    -(b + k1/s) V1 + (m2 s + b + k1/s) V2 = 0, solved by Cramer's rule."""
    s = 1j * np.asarray(w)
    a11 = m1 * s + b + (k1 + k2) / s
    a12 = -(b + k1 / s)
    a22 = m2 * s + b + k1 / s
    det = a11 * a22 - a12 * a12
    return (-a12) * (k2 / s) / det


def test_quarter_car_two_resonances_against_dense_evaluation():
    p = symdyn.load_problem(EXAMPLES / "mechanical" / "quarter_car.toml")
    sol = symdyn.solve(p, ["v_m2"])
    from symdyn.frequency.response import output_responses
    (fr,) = output_responses(sol, "v_m2")
    w = np.logspace(-1, 3, 200001)
    mag = np.abs(_quarter_car_velocity(w))
    i = np.where((mag[1:-1] > mag[:-2]) & (mag[1:-1] > mag[2:]))[0] + 1
    assert len(i) == 2 and len(fr.peaks) == 2
    for k, peak in zip(i, fr.peaks):
        best = optimize.minimize_scalar(lambda x: -abs(_quarter_car_velocity(x)),
                                        bracket=(w[k - 1], w[k], w[k + 1]), tol=1e-12)
        assert peak.w == pytest.approx(best.x, rel=1e-6)
        assert peak.M == pytest.approx(-best.fun, rel=1e-10)
    assert fr.resonance == max(fr.peaks, key=lambda q: q.M)
    assert fr.dc_gain == 1                        # the body follows a slow road exactly
    # the drawn samples are |G(jw)| (the hand-written one) at their frequencies
    ws = np.array(fr.samples["w"])
    assert np.allclose(10 ** (np.array(fr.samples["magnitude_db"]) / 20),
                       np.abs(_quarter_car_velocity(ws)), rtol=1e-9)
    assert np.allclose(np.cos(np.radians(fr.samples["phase_deg"])),
                       np.cos(np.angle(_quarter_car_velocity(ws))), atol=1e-9)


def test_sinusoidal_steady_state_against_a_long_simulation():
    # M x'' + b x' + k x = F sin(w t), M = 1, b = 2, k = 25, F = 5, w = 4, from rest
    p = symdyn.load_problem(EXAMPLES / "frequency" / "forced_oscillator.toml")
    sol = symdyn.solve(p)
    from symdyn.frequency.outputs import frequency_of
    st = frequency_of(sol)["x_M"].steady
    (tm,) = st.terms
    # by hand: |G(j4)| = 1/|25 - 16 + 8j| = 1/sqrt(145); angle = -atan2(8, 9)
    assert tm.gain_value == pytest.approx(1 / math.sqrt(145), rel=1e-14)
    assert tm.phase_deg == pytest.approx(-math.degrees(math.atan2(8, 9)), rel=1e-13)

    def f(_, y):
        return [y[1], 5 * math.sin(4 * _) - 2 * y[1] - 25 * y[0]]

    ts = np.linspace(30, 32, 41)
    run = integrate.solve_ivp(f, (0, 32), [0, 0], t_eval=ts, rtol=1e-12, atol=1e-14,
                              method="DOP853")
    t = sympy.Symbol("t")
    ss = sympy.lambdify(t, st.steady)
    full = sympy.lambdify(t, st.steady + st.transient)
    assert np.allclose(run.y[0], [ss(x) for x in ts], atol=1e-9)       # e^{-30}: gone
    early = np.linspace(0, 3, 31)
    run0 = integrate.solve_ivp(f, (0, 3), [0, 0], t_eval=early, rtol=1e-12, atol=1e-14,
                               method="DOP853")
    assert np.allclose(run0.y[0], [full(x) for x in early], atol=1e-9)
    assert st.stable and st.error < 1e-9


def test_symbolic_corners_are_formulas():
    p = symdyn.load_problem(EXAMPLES / "mechanical" / "mass_spring_damper_tf.toml")
    sol = symdyn.solve(p)
    from symdyn.frequency.response import output_responses
    (fr,) = output_responses(sol, "x_M")
    M, b, k = (p.symbols[n] for n in ("M", "b", "k"))
    (f,) = fr.factors
    assert not fr.numeric and f.kind == "second"
    assert sympy.simplify(f.corner - sympy.sqrt(k / M)) == 0
    assert sympy.simplify(f.zeta - b / (2 * sympy.sqrt(k * M))) == 0
    w = fr.w_symbol
    assert sympy.simplify(fr.magnitude - 1 / sympy.sqrt((k - M * w**2) ** 2 + (b * w) ** 2)) == 0
    assert fr.peaks == () and fr.bandwidth is None and fr.samples is None


def test_the_problem_key_and_its_validation():
    base = {"title": "RC", "parameters": {"R": 2, "C": "1/4", "V": 1},
            "element": [{"kind": "voltage_source", "name": "V", "nodes": ["g", "1"],
                         "input": "step"},
                        {"kind": "resistor", "name": "R", "nodes": ["1", "2"]},
                        {"kind": "capacitor", "name": "C", "nodes": ["2"]}],
            "solve": {"outputs": ["v_C"], "frequency_response": True}}
    assert problem_from_dict(base).frequency_response
    base["solve"]["frequency_response"] = "yes"
    with pytest.raises(symdyn.SymdynError, match="solve.frequency_response"):
        problem_from_dict(base)


def test_an_undamped_factor_is_infinite_at_w_n_and_no_finite_peak():
    # G = 1/(s^2 + 4): |G| = 1/|4 - w^2|, infinite at w_n = 2 (zeta = 0); half the DC power
    # where |4 - w^2| = 4 sqrt(2), w^2 = 4 + 4 sqrt(2)
    fr = transfer_response([4], [4, 0, 1])
    (f,) = fr.factors
    assert (f.kind, f.corner, f.zeta) == ("second", 2, 0)
    assert not f.resonance.exists and f.resonance.why == "undamped"
    assert fr.peaks == () and fr.resonance is None
    assert fr.bandwidth == pytest.approx(math.sqrt(4 + 4 * math.sqrt(2)), rel=1e-12)
    mag = np.array(fr.samples["magnitude_db"])
    assert np.isinf(mag[np.array(fr.samples["w"]) == 2.0]).all()
    assert np.isfinite(mag).sum() == len(mag) - 1
    assert transfer_response([1], [1, 0, -1]).factors     # zeta < 0 (a pole at +1): no error


def test_an_undamped_problem_has_strict_json(tmp_path):
    import json
    text = """title = "Undamped torsion"
[parameters]
J = 1
K = 4
T = 2
w = 2
[[element]]
kind = "torque_source"
name = "T"
nodes = ["g", "1"]
input = "cos"
frequency = "w"
[[element]]
kind = "inertia"
name = "J"
nodes = ["1"]
[[element]]
kind = "torsional_spring"
name = "K"
nodes = ["1", "g"]
[solve]
outputs = ["theta_J"]
"""
    path = tmp_path / "u.toml"
    path.write_text(text, encoding="utf-8")
    out = symdyn.to_json(symdyn.solve(symdyn.load_problem(path)))["outputs"][0]
    json.dumps(out, allow_nan=False)             # no NaN or Infinity: null where infinite
    fr = out["frequency_response"]
    assert fr["resonance"] is None and None in fr["samples"]["magnitude_db"]
    assert "steady_state" not in out             # the input at w_n: t sin(2t) grows, no steady state
