"""The nonlinear route's state at t = 0- (docs/problem-file.md, "The state at t = 0-"),
against answers worked by hand: rule 4 (a displacement given stretches the springs)
and rule 3 (a constant input's steady state before t = 0)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from symdyn.cli import main

HARDENING = """title = "A mass released from a stretched hardening spring"
[parameters]
M = 1
k = 4
k3 = 1
[[element]]
kind = "mass"
name = "M"
nodes = ["1"]
[[element]]
kind = "spring"
name = "K"
nodes = ["1", "g"]
law = "k*x + k3*x**3"
[initial]
x_M = "1/2"
[solve]
outputs = ["x_M", "v_M", "F_K"]
t_end = 5
"""

PRELOADED = """title = "A constant force on a mass, spring and quadratic damper"
[parameters]
M = 1
K = 4
c = 1
F = 2
[[element]]
kind = "force_source"
name = "F"
nodes = ["g", "1"]
input = "constant"
[[element]]
kind = "mass"
name = "M"
nodes = ["1"]
[[element]]
kind = "spring"
name = "K"
nodes = ["1", "g"]
[[element]]
kind = "damper"
name = "b"
nodes = ["1", "g"]
law = "c*v*abs(v)"
[solve]
outputs = ["v_M", "F_K"]
t_end = 3
"""


def _json(tmp_path, text):
    src, out = tmp_path / "p.toml", tmp_path / "p.json"
    src.write_text(text, encoding="utf-8")
    assert main(["solve", str(src), "--format", "json", "-o", str(out), "-q"]) == 0
    return json.loads(out.read_text(encoding="utf-8"))["simulation"]


def test_a_mass_released_from_a_stretched_hardening_spring(tmp_path):
    # by hand: x(0-) = 1/2 measured from the unstretched spring (rule 4), so the
    # spring's force at 0- is k x + k3 x^3 = 4/2 + 1/8 = 17/8 and the mass starts at
    # rest; with no damping the energy M v^2/2 + k x^2/2 + k3 x^4/4 = 1/2 + 1/64 holds,
    # and x swings between -1/2 and 1/2
    sim = _json(tmp_path, HARDENING)
    x, v, F = (np.array(sim["y"][n]) for n in ("x_M", "v_M", "F_K"))
    assert sim["t"][0] == 0
    assert x[0] == pytest.approx(0.5, abs=1e-12)
    assert v[0] == pytest.approx(0.0, abs=1e-12)
    assert F[0] == pytest.approx(17 / 8, abs=1e-12)
    assert np.allclose(F, 4 * x + x ** 3, atol=1e-9)
    energy = v ** 2 / 2 + 4 * x ** 2 / 2 + x ** 4 / 4
    assert np.max(np.abs(energy - (0.5 + 1 / 64))) < 1e-6
    assert x.min() == pytest.approx(-0.5, abs=1e-3) and x.max() <= 0.5 + 1e-9


def test_a_constant_force_holds_the_spring_in_its_steady_state_before_0(tmp_path):
    # by hand: before t = 0 the constant force F = 2 holds the mass at rest, the spring
    # carrying it all (rule 3): |F_K(0-)| = 2, v_M(0-) = 0; the input stays the same
    # after 0, so nothing moves
    sim = _json(tmp_path, PRELOADED)
    v, F = np.array(sim["y"]["v_M"]), np.array(sim["y"]["F_K"])
    assert np.max(np.abs(v)) < 1e-9
    assert np.max(np.abs(np.abs(F) - 2)) < 1e-9
