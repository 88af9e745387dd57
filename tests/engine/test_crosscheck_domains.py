"""Hand-derived cross-checks of symdyn in the domains and two-ports (rotational,
fluid and thermal elements, across-variable sources in mechanical systems, the
README's two-ports, several sources at a time), written from the README's format
only and solved through the documented API (`symdyn.load_problem`, `symdyn.solve`,
`symdyn.to_json`).

Each hand case reduces a two-port to one scalar equation (reflected inertia and
damping through a gear pair or a belt, a lever, a rack, a piston, a DC motor, a
transformer's reflected load; under a step and an impulse, dependent inertias
jumping together), so that a sign or modulus convention mistake in the general
Laplace model (tests/fuzz/laplace_model.py) or in symdyn shows against the other;
besides: a dependent inertia given on one side only, inconsistent ones refused, a
constant source's steady state under a step of another, displacements at 0-
related through a gear, a lever and a rack (rule 4), several sources of two domains,
consistent dependent values across a named modulus. On the general model: a chain
of three two-ports and inputs at a natural frequency.

The seeded random systems this file held (16 over 13 scenarios: one domain or two
joined by each two-port, one to three sources, at rest or consistent at 0-, a third
in named parameters) are drawn by the hypothesis strategy of tests/fuzz/networks.py
now (tests/fuzz/test_fuzz_linear.py), which covers each of those scenarios and
shrinks a failure to the smallest network.
"""

from __future__ import annotations

import math
import random
import sys
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
import sympy

import symdyn
from symdyn.errors import ProblemError, SymdynError

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "fuzz"))
from checks import check_against_model, compare, run_symdyn, symdyn_curve  # noqa: E402
from laplace_model import Element, System, twoport  # noqa: E402


def make_twoport(kind, name, nodes, rng):
    """A two-port of the README's table with keys a random.Random picks."""
    pick = lambda: rng.choice([Fraction(1, 2), Fraction(2), Fraction(3, 2), Fraction(3)])  # noqa: E731
    doms = {"gear_pair": ("rot", "rot"), "rack_pinion": ("rot", "trans"), "dc_motor": ("elec", "rot")}[kind]
    if kind == "gear_pair":
        n1, n2 = rng.sample([10, 20, 30, 40], 2)
        keys = {"n1": n1, "n2": n2} | ({} if rng.random() < 0.7 else {"reverse": False})
    elif kind == "rack_pinion":
        keys = {"radius": pick()}
    else:
        keys = {"constant": pick()}
    return twoport(kind, name, nodes, keys, doms)


# ---------------------------------------------------------------------------
# hand-derived cases: one per two-port (and several sources at once), each reduced
# by hand to one scalar equation, so that a sign or modulus convention mistake in
# the general model above or in symdyn shows against the other
# ---------------------------------------------------------------------------

def hand_check(text, expected, tmp_path, tag):
    result = run_symdyn(text, tmp_path, "h")
    times = np.linspace(0, 8, 33)
    got = {out["variable"]: out for out in result["outputs"]}
    assert set(got) == set(expected), f"{tag}: outputs {list(got)}\n{text}"
    for name, f in expected.items():
        compare(tag, text, name, np.array([f(t) for t in times]), symdyn_curve(got[name], times), times)
    return got


E = math.exp

SHAFTS = """
title = "{title}"
[[element]]
kind = "torque_source"
name = "T0"
nodes = ["g", "s1"]
input = "{shape}"
amplitude = {amp}
[[element]]
kind = "inertia"
name = "J1"
nodes = ["s1"]
value = 1
[[element]]
kind = "{kind}"
name = "G"
nodes = ["s1", "g", "s2", "g"]
{keys}
[[element]]
kind = "inertia"
name = "J2"
nodes = ["s2"]
value = 4
[[element]]
kind = "rotational_damper"
name = "B"
nodes = ["s2", "g"]
value = 8
[solve]
outputs = ["Omega_J1", "Omega_J2", "T_B"]
"""


@pytest.mark.parametrize("kind,keys,sign,shape", [
    ("gear_pair", "n1 = 20\nn2 = 40", -1, "step"),                      # an external mesh reverses
    ("gear_pair", "n1 = 20\nn2 = 40", -1, "impulse"),
    ("gear_pair", "n1 = 20\nn2 = 40\nreverse = false", 1, "impulse"),
    ("gear_pair", "r1 = 1\nr2 = 2", -1, "step"),
    ("belt", "r1 = 1\nr2 = 2", 1, "impulse"),
    ("belt", "r1 = 1\nr2 = 2\ncrossed = true", -1, "step"),
], ids=["gear-step", "gear-impulse", "gear-not-reversed-impulse", "gear-radii-step", "belt-impulse",
        "belt-crossed-step"])
def test_hand_gear_and_belt_reflect_inertia_and_damping(kind, keys, sign, shape, tmp_path):
    """Omega2 = sign (1/2) Omega1 (n1/n2 = r1/r2 = 1/2). The mesh (or belt) passes the
    power T Omega on, so the torque it puts on shaft 1 is -(sign/2) times what shaft 2
    needs, J2 Omega2' + B Omega2: Euler on shaft 1 gives
    (J1 + J2/4) Omega1' + (B/4) Omega1 = T0, J_eq = 1 + 4/4 = 2, B_eq = 8/4 = 2.
    A step T0 = 3: Omega1 = (3/2)(1 - e^-t); an impulse of area 4 (both inertias move
    together, J_eq Omega1(0+) = 4): Omega1 = 2 e^-t. T_B = B Omega2."""
    if shape == "step":
        w1 = lambda t: 1.5 * (1 - E(-t))  # noqa: E731
    else:
        w1 = lambda t: 2 * E(-t)  # noqa: E731
    text = SHAFTS.format(title=f"hand {kind} {shape}", shape=shape, amp=3 if shape == "step" else 4,
                         kind=kind, keys=keys)
    hand_check(text, {"Omega_J1": w1, "Omega_J2": lambda t: sign * w1(t) / 2,
                      "T_B": lambda t: 8 * sign * w1(t) / 2}, tmp_path, f"hand {kind} ({keys!r}, {shape})")


LEVER = """
title = "hand lever"
[[element]]
kind = "force_source"
name = "F"
nodes = ["g", "1"]
input = "step"
amplitude = 4
[[element]]
kind = "mass"
name = "M1"
nodes = ["1"]
value = 2
[[element]]
kind = "lever"
name = "Lv"
nodes = ["1", "g", "2", "g"]
l1 = 1
l2 = 2
{pivot}
[[element]]
kind = "mass"
name = "M2"
nodes = ["2"]
value = "1/2"
[[element]]
kind = "damper"
name = "b"
nodes = ["2", "g"]
value = 1
[solve]
outputs = ["v_M1", "v_M2", "x_M2"]
"""


@pytest.mark.parametrize("pivot,sign", [("", -1), ('pivot = "end"', 1)], ids=["between", "end"])
def test_hand_lever_reflects_mass_and_damping(pivot, sign, tmp_path):
    """v2 = sign (l2/l1) v1 = 2 sign v1; moments about the pivot: the force on end 1 is
    (l2/l1) times the force end 2 needs, so (M1 + 4 M2) v1' + 4 b v1 = F: 4 v1' + 4 v1 = 4,
    v1 = 1 - e^-t, v2 = 2 sign v1, x2 = 2 sign (t - 1 + e^-t)."""
    text = LEVER.format(pivot=pivot)
    hand_check(text, {"v_M1": lambda t: 1 - E(-t), "v_M2": lambda t: 2 * sign * (1 - E(-t)),
                      "x_M2": lambda t: 2 * sign * (t - 1 + E(-t))}, tmp_path, f"hand lever {pivot!r}")


RACK = """
title = "hand rack and pinion"
[[element]]
kind = "torque_source"
name = "T0"
nodes = ["g", "r"]
input = "step"
amplitude = 2
[[element]]
kind = "inertia"
name = "J"
nodes = ["r"]
value = 1
[[element]]
kind = "rack_pinion"
name = "RP"
nodes = ["r", "g", "x", "g"]
radius = "1/2"
[[element]]
kind = "mass"
name = "M"
nodes = ["x"]
value = 4
[[element]]
kind = "damper"
name = "b"
nodes = ["x", "g"]
value = 8
[solve]
outputs = ["Omega_J", "v_M", "F_b"]
"""


def test_hand_rack_and_pinion(tmp_path):
    """v = r Omega (r = 1/2); the rack needs F = M v' + b v, the pinion's torque r F:
    (J + r^2 M) Omega' + r^2 b Omega = T0: 2 Omega' + 2 Omega = 2, Omega = 1 - e^-t,
    v_M = (1 - e^-t)/2, F_b = b v = 4 (1 - e^-t)."""
    hand_check(RACK, {"Omega_J": lambda t: 1 - E(-t), "v_M": lambda t: 0.5 * (1 - E(-t)),
                      "F_b": lambda t: 4 * (1 - E(-t))}, tmp_path, "hand rack")


PISTON = """
title = "hand piston"
[[element]]
kind = "flow_source"
name = "Qs"
nodes = ["g", "p"]
input = "step"
amplitude = 1
[[element]]
kind = "fluid_capacitor"
name = "C"
nodes = ["p"]
value = 1
[[element]]
kind = "piston"
name = "pis"
nodes = ["p", "g", "x", "g"]
area = 1
[[element]]
kind = "mass"
name = "m"
nodes = ["x"]
value = 1
[[element]]
kind = "damper"
name = "b"
nodes = ["x", "g"]
value = "5/2"
[solve]
outputs = ["v_m", "P_C"]
"""


def test_hand_piston(tmp_path):
    """Volume: C P' = Qs - A v (the piston sweeps A v); Newton: m v' = A P - b v. So
    V/Qs = A/(C s (m s + b) + A^2) = 1/((s + 2)(s + 1/2)): for a unit step
    v = 1 - (4/3) e^{-t/2} + (1/3) e^{-2t}, and P = (Qs - A V)/(C s) =
    5/2 + (1/6) e^{-2t} - (8/3) e^{-t/2} (its final value b v/A = 5/2)."""
    hand_check(PISTON, {"v_m": lambda t: 1 - 4 / 3 * E(-t / 2) + E(-2 * t) / 3,
                        "P_C": lambda t: 2.5 + E(-2 * t) / 6 - 8 / 3 * E(-t / 2)}, tmp_path, "hand piston")


MOTOR = """
title = "hand DC motor"
[[element]]
kind = "voltage_source"
name = "Vs"
nodes = ["g", "a"]
input = "step"
amplitude = 4
[[element]]
kind = "resistor"
name = "R"
nodes = ["a", "b"]
value = 3
[[element]]
kind = "inductor"
name = "L"
nodes = ["b", "c"]
value = 1
[[element]]
kind = "dc_motor"
name = "mot"
nodes = ["c", "g", "s", "g"]
constant = 1
[[element]]
kind = "inertia"
name = "J"
nodes = ["s"]
value = 1
[[element]]
kind = "rotational_damper"
name = "B"
nodes = ["s", "g"]
value = 1
[solve]
outputs = ["Omega_J", "i_L"]
"""


def test_hand_dc_motor(tmp_path):
    """L i' + R i + K Omega = Vs (the back emf), J Omega' + B Omega = K i (the torque):
    Omega/Vs = K/((L s + R)(J s + B) + K^2) = 1/(s + 2)^2, a double root. Step 4:
    Omega = 1 - e^{-2t} - 2 t e^{-2t}, i = (J s + B) Omega/K: 1 - e^{-2t} + 2 t e^{-2t}."""
    hand_check(MOTOR, {"Omega_J": lambda t: 1 - E(-2 * t) - 2 * t * E(-2 * t),
                       "i_L": lambda t: 1 - E(-2 * t) + 2 * t * E(-2 * t)}, tmp_path, "hand motor")


TRANSFORMER = """
title = "hand transformer"
[[element]]
kind = "voltage_source"
name = "Vs"
nodes = ["g", "a"]
input = "step"
amplitude = 6
[[element]]
kind = "resistor"
name = "R1"
nodes = ["a", "p"]
value = 1
[[element]]
kind = "electrical_transformer"
name = "Tr"
nodes = ["p", "g", "s", "g"]
n1 = 1
n2 = 2
[[element]]
kind = "resistor"
name = "R2"
nodes = ["s", "q"]
value = 2
[[element]]
kind = "inductor"
name = "L"
nodes = ["q", "g"]
value = 3
[solve]
outputs = ["i_L", "i_R1"]
"""


def test_hand_electrical_transformer(tmp_path):
    """v2 = a v1, a = n2/n1 = 2; the secondary current i1/a flows out at s through R2
    and L. v1 = (R2 + L s) i_L / a and i1 = a i_L: Vs = (a^2 R1 + R2 + L s) i_L / a,
    i_L = 12/(s (3 s + 6)) = 2 (1 - e^{-2t}), i_R1 = i1 = 4 (1 - e^{-2t})."""
    hand_check(TRANSFORMER, {"i_L": lambda t: 2 * (1 - E(-2 * t)), "i_R1": lambda t: 4 * (1 - E(-2 * t))},
               tmp_path, "hand transformer")


SOURCES = """
title = "hand velocity and force sources"
[[element]]
kind = "velocity_source"
name = "V"
nodes = ["g", "1"]
input = "step"
amplitude = 1
[[element]]
kind = "damper"
name = "b"
nodes = ["1", "2"]
value = 2
[[element]]
kind = "mass"
name = "M"
nodes = ["2"]
value = 1
[[element]]
kind = "force_source"
name = "F"
nodes = ["2", "g"]
input = "step"
amplitude = -2
[[element]]
kind = "torque_source"
name = "Ta"
nodes = ["g", "r"]
input = "step"
amplitude = 3
[[element]]
kind = "torque_source"
name = "Tb"
nodes = ["r", "g"]
input = "step"
amplitude = 1
[[element]]
kind = "inertia"
name = "J"
nodes = ["r"]
value = 2
[[element]]
kind = "rotational_damper"
name = "B"
nodes = ["r", "g"]
value = 4
[solve]
outputs = ["v_M", "F_b", "Omega_J"]
"""


def test_hand_several_sources(tmp_path):
    """Node 1 moves at V = 1 from 0+; F on ["2", "g"] with amplitude -2 delivers -2 into
    g, i.e. pushes node 2 with +2: M v' = b (1 - v) + 2, v = 2 (1 - e^{-2t}); the damper's
    force b (v1 - v2) jumps to 2 at 0+: 2 (2 e^{-2t} - 1). Ta pushes the inertia with 3, Tb
    (on ["r", "g"]) pulls it back with 1: J Omega' + B Omega = 2, Omega = (1 - e^{-2t})/2."""
    got = hand_check(SOURCES, {"v_M": lambda t: 2 * (1 - E(-2 * t)), "F_b": lambda t: 2 * (2 * E(-2 * t) - 1),
                               "Omega_J": lambda t: 0.5 * (1 - E(-2 * t))}, tmp_path, "hand sources")
    assert float(sympy.sympify(got["F_b"]["initial_values"]["0+"][0])) == pytest.approx(2), SOURCES
    assert float(sympy.sympify(got["F_b"]["initial_values"]["0-"][0])) == pytest.approx(0), SOURCES
    # the shaft's ODE is untouched by the translational sources (a right-hand side per
    # source, DESIGN 2: theirs are zero); Ta and Tb enter with opposite signs
    rhs = {k: [sympy.sympify(c) for c in v] for k, v in got["Omega_J"]["ode"]["rhs"].items()}
    assert all(c == 0 for k in ("F", "V") for c in rhs.get(k, [])), (rhs, SOURCES)
    assert rhs["Ta"] == [-c for c in rhs["Tb"]] and any(c != 0 for c in rhs["Ta"]), (rhs, SOURCES)


GEAR_DISPLACEMENT = """
title = "hand gear pair released from a twist"
[[element]]
kind = "inertia"
name = "J1"
nodes = ["s1"]
value = 1
[[element]]
kind = "gear_pair"
name = "G"
nodes = ["s1", "g", "s2", "g"]
n1 = 20
n2 = 40
[[element]]
kind = "inertia"
name = "J2"
nodes = ["s2"]
value = 4
[[element]]
kind = "rotational_damper"
name = "B"
nodes = ["s2", "g"]
value = 8
[[element]]
kind = "torsional_spring"
name = "K"
nodes = ["s2", "g"]
value = 4
[initial]
theta_J1 = 2
[solve]
outputs = ["theta_J1", "T_K", "Omega_J2"]
"""


def test_hand_gear_pair_relates_displacements_at_0minus(tmp_path):
    """README, the state at 0-, rule 4: with a displacement given, a gear relates its
    shafts' angles as their speeds, theta2(0-) = -(1/2) theta1(0-) = -1, and the spring's
    torque is K theta2 = -4 at 0-. Reflected to shaft 1: J_eq = 2, B_eq = 2, K_eq = K/4 = 1:
    2 theta'' + 2 theta' + theta = 0 from theta1 = 2, theta1' = 0, so
    theta1 = 2 e^{-t/2} (cos(t/2) + sin(t/2)), T_K = K theta2 = -2 theta1,
    Omega_J2 = -theta1'/2 = e^{-t/2} sin(t/2)."""
    th = lambda t: 2 * E(-t / 2) * (math.cos(t / 2) + math.sin(t / 2))  # noqa: E731
    got = hand_check(GEAR_DISPLACEMENT, {"theta_J1": th, "T_K": lambda t: -2 * th(t),
                                         "Omega_J2": lambda t: E(-t / 2) * math.sin(t / 2)},
                     tmp_path, "hand gear displacement")
    assert float(sympy.sympify(got["T_K"]["initial_values"]["0-"][0])) == pytest.approx(-4), GEAR_DISPLACEMENT


@pytest.mark.parametrize("given", ["Omega_J1 = 2", "Omega_J2 = -1"], ids=["shaft1", "shaft2"])
def test_hand_gear_dependent_inertia_given_on_one_side(given, tmp_path):
    """README, the state at 0-, rule 2: the inertias on the two shafts are dependent
    storage, and a value given for either one fixes the other, Omega2 = -Omega1/2; then
    J_eq Omega1' + B_eq Omega1 = 0 (J_eq = B_eq = 2): Omega1 = 2 e^-t."""
    text = SHAFTS.format(title="hand gear, one inertia given", shape="step", amp=0, kind="gear_pair",
                         keys="n1 = 20\nn2 = 40").replace("[solve]", f"[initial]\n{given}\n[solve]")
    got = hand_check(text, {"Omega_J1": lambda t: 2 * E(-t), "Omega_J2": lambda t: -E(-t),
                            "T_B": lambda t: -8 * E(-t)}, tmp_path, f"hand gear {given}")
    assert float(sympy.sympify(got["Omega_J2"]["initial_values"]["0-"][0])) == pytest.approx(-1), text


def test_hand_gear_inconsistent_inertias_are_an_error(tmp_path):
    """README, the state at 0-, rules 2 and 5: Omega2 = -Omega1/2 cannot hold for 1 and 1."""
    text = SHAFTS.format(title="hand gear, inconsistent", shape="step", amp=1, kind="gear_pair",
                         keys="n1 = 20\nn2 = 40").replace("[solve]", "[initial]\nOmega_J1 = 1\nOmega_J2 = 1\n[solve]")
    with pytest.raises(SymdynError) as err:
        run_symdyn(text, tmp_path, "bad")
    assert "Omega_J1" in str(err.value) or "Omega_J2" in str(err.value), str(err.value)


def test_hand_gear_constant_and_step_sources(tmp_path):
    """README, the state at 0-, rules 1 and 3: a constant torque T0 = 3 on shaft 1 holds the
    steady state Omega1 = T0/B_eq = 3/2 before 0; a step torque 4 on shaft 2 reflects to
    shaft 1 as 4 Omega2/Omega1 = -2 (the power it delivers is the same), so after 0
    2 Omega1' + 2 Omega1 = 3 - 2: Omega1 = 1/2 + e^-t."""
    text = SHAFTS.format(title="hand gear, constant and step", shape="constant", amp=3, kind="gear_pair",
                         keys="n1 = 20\nn2 = 40").replace("[solve]", """[[element]]
kind = "torque_source"
name = "T1"
nodes = ["g", "s2"]
input = "step"
amplitude = 4
[solve]""")
    got = hand_check(text, {"Omega_J1": lambda t: 0.5 + E(-t), "Omega_J2": lambda t: -0.25 - E(-t) / 2,
                            "T_B": lambda t: -2 - 4 * E(-t)}, tmp_path, "hand gear constant and step")
    assert float(sympy.sympify(got["Omega_J1"]["initial_values"]["0-"][0])) == pytest.approx(1.5), text


LEVER_SPRINGS = """
title = "hand lever released from a displacement"
[[element]]
kind = "mass"
name = "M1"
nodes = ["1"]
value = 2
[[element]]
kind = "spring"
name = "k1"
nodes = ["1", "g"]
value = 1
[[element]]
kind = "lever"
name = "Lv"
nodes = ["1", "g", "2", "g"]
l1 = 1
l2 = 2
[[element]]
kind = "mass"
name = "M2"
nodes = ["2"]
value = "1/2"
[[element]]
kind = "spring"
name = "k2"
nodes = ["2", "g"]
value = "3/4"
[[element]]
kind = "damper"
name = "b"
nodes = ["2", "g"]
value = 1
[initial]
x_M1 = 1
[solve]
outputs = ["x_M1", "F_k2", "v_M2"]
"""


def test_hand_lever_relates_displacements_at_0minus(tmp_path):
    """README, the state at 0-, rule 4: x2(0-) = -(l2/l1) x1(0-) = -2, F_k2(0-) = k2 x2 =
    -3/2. Reflected to end 1: M_eq = M1 + 4 M2 = 4, b_eq = 4 b = 4, k_eq = k1 + 4 k2 = 4:
    x'' + x' + x = 0 from x1 = 1, v1 = 0: x1 = e^{-t/2} (cos wt + sin(wt)/sqrt 3),
    w = sqrt(3)/2; F_k2 = k2 x2 = -3/2 x1; v_M2 = -2 x1' = (2/w) e^{-t/2} sin wt."""
    w = math.sqrt(3) / 2
    x1 = lambda t: E(-t / 2) * (math.cos(w * t) + math.sin(w * t) / math.sqrt(3))  # noqa: E731
    got = hand_check(LEVER_SPRINGS, {"x_M1": x1, "F_k2": lambda t: -1.5 * x1(t),
                                     "v_M2": lambda t: 2 / w * E(-t / 2) * math.sin(w * t)},
                     tmp_path, "hand lever displacement")
    assert float(sympy.sympify(got["F_k2"]["initial_values"]["0-"][0])) == pytest.approx(-1.5), LEVER_SPRINGS


RACK_DISPLACEMENT = RACK.replace('input = "step"\namplitude = 2', 'input = "step"\namplitude = 0').replace(
    "[solve]", """[[element]]
kind = "spring"
name = "k"
nodes = ["x", "g"]
value = 4
[initial]
theta_J = 2
[solve]""").replace('outputs = ["Omega_J", "v_M", "F_b"]', 'outputs = ["theta_J", "x_M", "F_k"]')


def test_hand_rack_relates_displacements_at_0minus(tmp_path):
    """README, the state at 0-, rule 4, through a rack: x(0-) = r theta(0-) = 1, so
    F_k(0-) = k x = 4. Reflected to the pinion: J + r^2 M = 2, r^2 b = 2, r^2 k = 1:
    2 theta'' + 2 theta' + theta = 0 from theta = 2, theta' = 0:
    theta = 2 e^{-t/2} (cos(t/2) + sin(t/2)), x_M = theta/2, F_k = k x = 2 theta."""
    th = lambda t: 2 * E(-t / 2) * (math.cos(t / 2) + math.sin(t / 2))  # noqa: E731
    got = hand_check(RACK_DISPLACEMENT, {"theta_J": th, "x_M": lambda t: th(t) / 2, "F_k": lambda t: 2 * th(t)},
                     tmp_path, "hand rack displacement")
    assert float(sympy.sympify(got["F_k"]["initial_values"]["0-"][0])) == pytest.approx(4), RACK_DISPLACEMENT


def chain_system(seed):
    """A voltage source and an RL armature, a DC motor, a shaft spring between two
    inertias, a gear pair, a rack and pinion to a mass-spring-damper, a ramp torque on the
    load shaft and a sinusoidal force on the mass: three two-ports in a row, the last
    three inertias and the mass one dependent store, given consistent values at 0-."""
    rng = random.Random(seed)
    sy = System(seed, f"crosscheck chain of two-ports seed {seed}")
    F = Fraction
    sy.elements += [
        Element("V", "elec", "Vs", "g", "a", shape="step", amp=F(12)), Element("D", "elec", "R", "a", "b", F(2)),
        Element("T", "elec", "L", "b", "c", F(1, 2)), Element("A", "rot", "J1", "s1", "g", F(1, 2)),
        Element("T", "rot", "K", "s1", "s3", F(4)), Element("A", "rot", "J3", "s3", "g", F(1)),
        Element("A", "rot", "J2", "s2", "g", F(2)), Element("D", "rot", "B", "s2", "g", F(1, 2)),
        Element("U", "rot", "Tl", "s2", "g", shape="ramp", amp=F(1)),
        Element("A", "trans", "M", "x", "g", F(3)), Element("D", "trans", "b", "x", "g", F(2)),
        Element("T", "trans", "k", "x", "g", F(6)),
        Element("U", "trans", "F", "g", "x", shape="sin", amp=F(2), w=F(2))]
    sy.twoports += [make_twoport("dc_motor", "mot", ["c", "g", "s1", "g"], rng),
                    make_twoport("gear_pair", "G", ["s3", "g", "s2", "g"], rng),
                    make_twoport("rack_pinion", "RP", ["s2", "g", "x", "g"], rng)]
    sy.outputs = ["i_L", "Omega_J1", "T_K", "Omega_J2", "v_M", "x_M"]
    sy.init = sy.consistent_initial(rng)
    return sy


def test_chain_of_three_two_ports(tmp_path):
    check_against_model(chain_system(1), "chain of two-ports seed 1", tmp_path)


def resonant_system(which):
    F = Fraction
    sy = System(0, f"crosscheck resonance {which}")
    if which == "rot-undamped":  # J = 1, K = 4: w_n = 2, a torque cos(2t): t sin(2t) grows
        sy.elements += [Element("A", "rot", "J", "r1", "g", F(1)), Element("T", "rot", "K", "r1", "g", F(4)),
                        Element("U", "rot", "T0", "g", "r1", shape="cos", amp=F(2), w=F(2))]
        sy.outputs, sy.init = ["Omega_J", "T_K", "theta_J"], {"Omega_J": F(1)}
    elif which == "therm-exp":  # R C = 1, a heat flow e^{-t}: a double root
        sy.elements += [Element("A", "therm", "Ct", "h1", "g", F(2)), Element("D", "therm", "Rt", "h1", "g", F(1, 2)),
                        Element("U", "therm", "qs", "g", "h1", shape="exp", amp=F(3), w=F(1)),
                        Element("V", "therm", "Ts", "g", "h2", shape="step", amp=F(5)),
                        Element("D", "therm", "Rw", "h2", "h1", F(1))]
        sy.outputs, sy.init = ["T_Ct", "q_Rw"], {"T_Ct": F(-1)}
    else:  # fluid: a tank and a long pipe, undamped, flow sin at w_n = 1/sqrt(I C) = 1
        sy.elements += [Element("A", "fluid", "Cf", "f1", "g", F(2)), Element("T", "fluid", "If", "f1", "g", F(1, 2)),
                        Element("U", "fluid", "Qs", "g", "f1", shape="sin", amp=F(1), w=F(1))]
        sy.outputs, sy.init = ["P_Cf", "Q_If"], {"Q_If": F(1, 2)}
    return sy


@pytest.mark.parametrize("which", ["rot-undamped", "therm-exp", "fluid-undamped"])
def test_inputs_at_a_natural_frequency(which, tmp_path):
    """An input whose own pole is a pole of the system (resonance, t e^{-t} terms), in
    the rotational, thermal and fluid domains, against the Laplace model."""
    check_against_model(resonant_system(which), f"resonance {which}", tmp_path)


# ---------------------------------------------------------------------------
# A fault this file found, now fixed (symdyn.solution.prestate: values that hold
# together only with the parameters' values): consistent dependent [initial]
# values across a two-port whose modulus is a named parameter were refused.
# Each is the minimal case, derived by hand, with its numeric control.
# ---------------------------------------------------------------------------

NAMED_GEAR_GIVEN = """
title = "gear pair, named teeth, dependent inertias given"
[parameters]
n1 = 20
n2 = 40
[[element]]
kind = "torque_source"
name = "T0"
nodes = ["g", "s1"]
input = "step"
amplitude = 3
[[element]]
kind = "inertia"
name = "J1"
nodes = ["s1"]
value = 1
[[element]]
kind = "gear_pair"
name = "G"
nodes = ["s1", "g", "s2", "g"]
n1 = "n1"
n2 = "n2"
[[element]]
kind = "inertia"
name = "J2"
nodes = ["s2"]
value = 4
[[element]]
kind = "rotational_damper"
name = "B"
nodes = ["s2", "g"]
value = 8
[initial]
Omega_J1 = 2
Omega_J2 = -1
[solve]
outputs = ["Omega_J1"]
"""

NAMED_MOTOR_GIVEN = """
title = "DC motor, named constant, capacitor and inertia given"
[parameters]
Km = 2
[[element]]
kind = "current_source"
name = "Is"
nodes = ["g", "e"]
input = "step"
amplitude = 3
[[element]]
kind = "capacitor"
name = "C"
nodes = ["e"]
value = 1
[[element]]
kind = "dc_motor"
name = "mot"
nodes = ["e", "g", "s", "g"]
constant = "Km"
[[element]]
kind = "inertia"
name = "J"
nodes = ["s"]
value = 4
[[element]]
kind = "rotational_damper"
name = "B"
nodes = ["s", "g"]
value = 4
[initial]
v_C = 2
Omega_J = 1
[solve]
outputs = ["v_C", "Omega_J"]
"""


def named_modulus_case(which):
    if which == "gear":
        # Omega_J2(0-) = -(n1/n2) Omega_J1(0-) = -(20/40) 2 = -1: consistent. J_eq = 1 + 4/4 = 2,
        # B_eq = 8/4 = 2: 2 Omega1' + 2 Omega1 = 3 from 2, Omega1 = 3/2 + e^-t/2 (the same file
        # with n1 = 20, n2 = 40 written as numbers gives exactly this)
        return NAMED_GEAR_GIVEN, {"Omega_J1": lambda t: 1.5 + E(-t) / 2}
    # Omega_J(0-) = v_C(0-)/Km = 1: consistent. C v' = Is - i, Km i = J Omega' + B Omega with
    # Omega = v/Km: (C + J/Km^2) v' + (B/Km^2) v = Is, 2 v' + v = 3 from 2: v = 3 - e^{-t/2}
    return NAMED_MOTOR_GIVEN, {"v_C": lambda t: 3 - E(-t / 2), "Omega_J": lambda t: (3 - E(-t / 2)) / 2}


@pytest.mark.parametrize("which", ["gear", "motor"])
def test_numeric_modulus_accepts_consistent_dependent_values(which, tmp_path):
    """The control of the test below: the same files with the modulus written as a number."""
    text, expected = named_modulus_case(which)
    text = (text.replace('n1 = "n1"', "n1 = 20").replace('n2 = "n2"', "n2 = 40")
            .replace('constant = "Km"', "constant = 2").replace("[parameters]\nn1 = 20\nn2 = 40\n", "")
            .replace("[parameters]\nKm = 2\n", ""))
    hand_check(text, expected, tmp_path, f"numeric modulus {which}")


@pytest.mark.parametrize("which", ["gear", "motor"])
def test_named_modulus_accepts_consistent_dependent_values(which, tmp_path):
    text, expected = named_modulus_case(which)
    hand_check(text, expected, tmp_path, f"named modulus {which}")


def test_named_modulus_values_give_no_response_in_the_symbols(tmp_path):
    """The gear above: the state at 0- holds only with n1 = 20, n2 = 40, so no
    response is given in the symbols (a note says why); values that hold for
    no n1, n2 at all are still refused, naming them."""
    path = tmp_path / "gear.toml"
    path.write_text(NAMED_GEAR_GIVEN)
    res = symdyn.solve(symdyn.load_problem(path)).output("Omega_J1")
    assert res.response_symbolic is None and "only with the given values" in res.note
    path.write_text(NAMED_GEAR_GIVEN.replace("Omega_J2 = -1", "Omega_J2 = 1"))
    with pytest.raises(ProblemError, match="cannot all hold: Omega_J1, Omega_J2"):
        symdyn.solve(symdyn.load_problem(path))

