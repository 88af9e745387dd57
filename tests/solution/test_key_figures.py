"""Key figures against formulas derived by hand, and against a dense
evaluation of the hand-derived response (never against the plot)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from symdyn import problem_from_dict, solve


def _msd(M, b, k, shape="step", F=1.0, initial=None, output="x_M"):
    return solve(problem_from_dict({
        "title": "mass, spring, damper",
        "parameters": {"M": M, "b": b, "k": k, "F": F},
        "element": [
            {"kind": "force_source", "name": "F", "nodes": ["g", "1"], "input": shape},
            {"kind": "mass", "name": "M", "nodes": ["1"]},
            {"kind": "spring", "name": "k", "nodes": ["1", "g"]},
            {"kind": "damper", "name": "b", "nodes": ["1", "g"]}],
        "initial": initial or {}, "solve": {"outputs": [output]}})).output(output)


def _second_order(M, b, k):
    wn = math.sqrt(k / M)
    zeta = b / (2 * math.sqrt(k * M))
    return wn, zeta, wn * math.sqrt(1 - zeta ** 2)


def _last_exit(f, final, band, T, n=2_000_001):
    ts = np.linspace(0, T, n)
    out = np.nonzero(np.abs(f(ts) - final) > band)[0]
    return ts[out[-1]] if len(out) else 0.0


@pytest.mark.parametrize("M,b,k", [(1, 0.2, 100), (1, 2, 5), (2, 0.5, 8)])
def test_underdamped_step_peak_and_overshoot_are_exact(M, b, k):
    # M x'' + b x' + k x = F (step): x = F/k (1 - e^{-z wn t}(cos wd t + z/sqrt(1-z^2) sin wd t))
    wn, z, wd = _second_order(M, b, k)
    fig = _msd(M, b, k).figures
    assert fig.peak_time == pytest.approx(math.pi / wd, rel=1e-10)
    assert fig.overshoot == pytest.approx(100 * math.exp(-math.pi * z / math.sqrt(1 - z * z)),
                                             rel=1e-9)
    assert fig.peak_value == pytest.approx(
        (1 / k) * (1 + math.exp(-math.pi * z / math.sqrt(1 - z * z))), rel=1e-9)

    def x(ts):
        return (1 / k) * (1 - np.exp(-z * wn * ts) * (np.cos(wd * ts) + z / math.sqrt(1 - z * z)
                                                       * np.sin(wd * ts)))
    T = 8 / (z * wn)
    want = _last_exit(x, 1 / k, 0.02 / k, T)
    assert fig.settling_time == pytest.approx(want, abs=2 * T / 2_000_000)
    assert fig.settling_estimate == pytest.approx(4 / (z * wn), rel=1e-12)


def test_first_order_rise_and_settling():
    # b v' + ... : a mass and damper, F step: v = F/b (1 - e^{-t/tau}), tau = M/b
    sol = solve(problem_from_dict({
        "title": "mass and damper", "parameters": {"M": 5, "b": 2, "F": 10},
        "element": [
            {"kind": "force_source", "name": "F", "nodes": ["g", "1"]},
            {"kind": "mass", "name": "M", "nodes": ["1"]},
            {"kind": "damper", "name": "b", "nodes": ["1", "g"]}],
        "solve": {"outputs": ["v_M"]}}))
    fig = sol.output("v_M").figures
    tau = 2.5
    assert fig.rise_time == pytest.approx(tau * math.log(9), rel=1e-10)
    assert fig.settling_time == pytest.approx(tau * math.log(50), rel=1e-10)
    assert fig.overshoot is None and fig.peak_time is None


def test_free_vibration_has_no_overshoot_but_a_first_peak_and_decrement():
    # released from x_M = 1 with no input: x = e^{-z wn t}(cos wd t + z/sqrt(1-z^2) sin wd t)
    M, b, k = 1.0, 0.4, 4.0
    wn, z, wd = _second_order(M, b, k)
    fig = _msd(M, b, k, F=0.0, initial={"x_M": 1}).figures
    assert fig.overshoot is None
    # the first extremum after t = 0 is the trough at t = pi/wd
    assert fig.peak_time == pytest.approx(math.pi / wd, rel=1e-10)
    assert fig.peak_value == pytest.approx(-math.exp(-z * wn * math.pi / wd), rel=1e-9)
    assert fig.decrement == pytest.approx(2 * math.pi * z / math.sqrt(1 - z * z), rel=1e-12)


def test_modes_are_listed_slowest_first():
    sol = solve(problem_from_dict({
        "title": "two masses", "parameters": {"M1": 1, "M2": 1, "k1": 400, "k2": 4, "b": 0.5,
                                              "F": 1},
        "element": [
            {"kind": "force_source", "name": "F", "nodes": ["g", "1"]},
            {"kind": "mass", "name": "M1", "nodes": ["1"]},
            {"kind": "mass", "name": "M2", "nodes": ["2"]},
            {"kind": "spring", "name": "k1", "nodes": ["1", "2"]},
            {"kind": "spring", "name": "k2", "nodes": ["2", "g"]},
            {"kind": "damper", "name": "b", "nodes": ["2", "g"]}],
        "solve": {"outputs": ["x_M1"]}}))
    wns = [o.wn for o in sol.output("x_M1").figures.oscillations]
    assert wns == sorted(wns) and len(wns) == 2


def test_value_at_zero_is_exact_not_round_off():
    """Regression: the quarter car's body displacement starts at rest, so its
    value at 0+ is 0 (it printed -1.1e-17, read off the curve)."""
    from symdyn import load_problem
    from pathlib import Path
    sol = solve(load_problem(Path(__file__).resolve().parents[2] / "examples" /
                             "mechanical/quarter_car.toml"))
    for out in sol.outputs.values():
        if out.figures is not None and out.initial and out.initial[0] == 0:
            assert out.figures.initial_value == 0.0
