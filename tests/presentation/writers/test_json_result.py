"""The JSON result's per-output fields (key figures, values at 0- and 0+,
transfer functions, checks, the sketch drawn) against hand derivations."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="module")
def ps3_problem2():
    # velocity source V = 10 (step) -> damper b = 2 -> spring K = 4 -> ground:
    # b (V - v_K) = F_K, F_K' = K v_K: F_K = b V (1 - e^{-K t / b}) = 20 (1 - e^{-2t}),
    # v_K = F_K'/K = V e^{-2t}: v_K jumps 0 -> 10 at t = 0 (the damper passes the step)
    out = subprocess.run([sys.executable, "-m", "symdyn", "solve",
                          str(ROOT / "examples" / "ps3/problem2.toml"), "--format", "json"],
                         capture_output=True, text=True, check=True)
    return {o["variable"]: o for o in json.loads(out.stdout)["outputs"]}


def test_values_before_and_after_zero(ps3_problem2):
    assert ps3_problem2["v_K"]["initial_values"] == {"0-": ["0"], "0+": ["10"]}
    assert ps3_problem2["F_K"]["initial_values"] == {"0-": ["0"], "0+": ["0"]}


def test_transfer_functions(ps3_problem2):
    # V_K(s)/V(s) = b s / (b s + K); F_K(s)/V(s) = b K / (b s + K)
    tf = ps3_problem2["v_K"]["transfer_functions"][0]
    assert (tf["input"], tf["numerator"], tf["denominator"]) == ("V", ["0", "b"], ["K", "b"])
    assert tf["poles"] == ["-2"] and tf["zeros"] == ["0"]
    tf = ps3_problem2["F_K"]["transfer_functions"][0]
    assert (tf["numerator"], tf["denominator"]) == (["K*b"], ["K", "b"])


def test_key_figures_and_checks(ps3_problem2):
    fig = ps3_problem2["F_K"]["key_figures"]
    assert fig["time_constants"] == [pytest.approx(0.5)]
    assert fig["final_value"] == pytest.approx(20)
    # 10-90 % rise time tau ln 9, 2 % settling time tau ln 50, each with its origin
    assert fig["rise_time"]["value"] == pytest.approx(0.5 * math.log(9), rel=1e-10)
    assert fig["settling_time"]["value"] == pytest.approx(0.5 * math.log(50), rel=1e-10)
    assert "exact" in fig["settling_time"]["how"]
    names = [c["name"] for c in ps3_problem2["F_K"]["checks"]]
    assert {"state_at_0-", "transfer_function", "ode_residual", "simulation"} <= set(names)
    assert all(c["passed"] and c["value"] <= c["bound"] for c in ps3_problem2["F_K"]["checks"])


def test_the_sketch_is_the_response(ps3_problem2):
    sketch = ps3_problem2["v_K"]["sketch"]
    assert sketch["t_end"] == pytest.approx(2.5) and len(sketch["t"]) == len(sketch["y"]) > 50
    for x, y in zip(sketch["t"], sketch["y"]):
        assert y == pytest.approx(10 * math.exp(-2 * x), rel=1e-9, abs=1e-12)
