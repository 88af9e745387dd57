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


@pytest.mark.parametrize("modulus", ['"n"', "2"])
def test_thermal_port_of_a_transformer_is_refused_in_one_line(tmp_path, modulus):
    """The smallest network the strategy found (shrunk by hand from its draw; it was
    an internal error, DimensionBug: F_TP1_2 = -q_TP1_1/n has N against N*K, in
    named parameters, and solved in numbers): the README's two-ports conserve
    power, and a thermal port's q is a power by itself (q T is none), so a thermal
    port is refused in one line, naming the element, whether the modulus is a
    name or a number."""
    path = tmp_path / "p.toml"
    path.write_text(THERMAL_TRANSFORMER.replace('modulus = "n"', f"modulus = {modulus}"))
    with pytest.raises(SymdynError) as info:
        symdyn.solve(symdyn.load_problem(str(path)))
    text = str(info.value)
    assert "TP1" in text and "port 1 of a transformer is thermal" in text
    assert "\n" not in text.split("hint")[0].strip()
