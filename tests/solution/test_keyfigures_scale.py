"""Key figures do not depend on the time scale: a first-order step response
settles into the 2 % band at t_s = tau ln 50 and rises from 10 % to 90 % in
tau ln 9 (by hand: y = y_inf (1 - exp(-t / tau))), whether tau is a
microsecond or a day. (The envelope search once started at t = 1 s, which
gave t_s = 0.0025 s for tau = 1 us.)"""

import math

import pytest

from symdyn.model.problem import load_problem
from symdyn.solution.solve import solve

RC = """title = "RC"
[parameters]
R = 2
C = "{C}"
Is = 3

[[element]]
kind = "current_source"
name = "Is"
nodes = ["g", "1"]
input = "step"

[[element]]
kind = "resistor"
name = "R"
nodes = ["1", "g"]

[[element]]
kind = "capacitor"
name = "C"
nodes = ["1"]

[solve]
outputs = ["v_C"]
"""


@pytest.mark.parametrize("C", ["1/2000000", "1/2", "43200"])
def test_first_order_settling_and_rise_at_every_time_scale(tmp_path, C):
    path = tmp_path / "rc.toml"
    path.write_text(RC.format(C=C))
    fig = solve(load_problem(path)).outputs["v_C"].figures
    from fractions import Fraction
    tau = 2 * float(Fraction(C))
    assert fig.time_constants[0] == pytest.approx(tau, rel=1e-12)
    assert fig.settling_time == pytest.approx(tau * math.log(50), rel=1e-9)
    assert fig.rise_time == pytest.approx(tau * math.log(9), rel=1e-9)
    assert fig.final_value == pytest.approx(6.0)
