"""Drawn linear networks (tests/fuzz/networks.py) against the independent Laplace
model (tests/fuzz/laplace_model.py): symdyn's JSON response, its sketch, its values
at 0- and 0+, its ODE's and its transfer functions, poles and final values
(tests/fuzz/checks.py). A failure is shrunk to the smallest network that shows it,
and its problem file is printed (``note``)."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, event, given, note, settings

import symdyn
from symdyn.errors import SymdynError

from checks import check_against_model
from networks import fuzz_examples, networks

SLOW = [HealthCheck.too_slow, HealthCheck.filter_too_much, HealthCheck.function_scoped_fixture]


@settings(max_examples=fuzz_examples(20), suppress_health_check=SLOW)
@given(sy=networks())
def test_drawn_network_against_the_laplace_model(sy, tmp_path):
    text = sy.toml()
    note(text)
    event(f"{sy.mode}, {len(sy.twoports)} two-ports, {'named' if sy.symbolic else 'numbers'}")
    check_against_model(sy, f"drawn ({sy.mode})", tmp_path)


THERMAL_TRANSFORMER = """
title = "a transformer from a thermal node to a mass, in named parameters"
[parameters]
Ct1 = 1
Rt1 = 1
M1 = 1
b1 = 1
n = 2
[[element]]
kind = "thermal_capacitor"
name = "Ct1"
nodes = ["h1"]
[[element]]
kind = "thermal_resistor"
name = "Rt1"
nodes = ["g", "h1"]
[[element]]
kind = "mass"
name = "M1"
nodes = ["m1"]
[[element]]
kind = "damper"
name = "b1"
nodes = ["g", "m1"]
[[element]]
kind = "heat_source"
name = "U1"
nodes = ["g", "h1"]
input = "step"
amplitude = 1
[[element]]
kind = "transformer"
name = "TP1"
nodes = ["g", "h1", "g", "m1"]
modulus = "n"
[solve]
outputs = ["T_Ct1"]
"""


@pytest.mark.xfail(strict=True, raises=AssertionError,
                   reason="bug found by the fuzz strategy: a bare transformer with a thermal port, in "
                          "named parameters is an internal error (DimensionBug: F_TP1_2 = -q_TP1_1/n "
                          "has N against N*K) instead of a solution or a one-line refusal; with "
                          "the values written as numbers it solves")
def test_thermal_port_of_a_named_transformer(tmp_path):
    """The smallest network the strategy found (shrunk by hand from its draw): the
    README's two-ports are power-conserving, and q T is no power, so either symdyn
    refuses a thermal port in one line (a SymdynError) or solves it; never an
    internal error."""
    path = tmp_path / "p.toml"
    path.write_text(THERMAL_TRANSFORMER)
    try:
        symdyn.solve(symdyn.load_problem(str(path)))
    except SymdynError:
        pass
