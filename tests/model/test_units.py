"""Values with units (issue #16): parsing, conversion to exact SI, the
whitelist before pint, and errors naming the parameter, the unit and the
dimension expected. The expected SI values are worked out by hand."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
import sympy

from symdyn.errors import ExpressionError, ProblemError
from symdyn.model import units
from symdyn.model.dimensions import Dim
from symdyn.model.problem import problem_from_dict
from symdyn.model.units import is_quantity, parse_quantity

ROOT = Path(__file__).resolve().parents[2]
pi = sympy.pi

# (typed, SI value by hand, dimension by hand as exponents of kg, m, s, A, K)
CONVERSIONS = [
    ("5 kg", 5, dict(M=1)),
    ("500 g", sympy.Rational(1, 2), dict(M=1)),
    ("2 kN/m", 2000, dict(M=1, T=-2)),                     # N/m = kg/s²
    ("40 N*s/m", 40, dict(M=1, T=-1)),
    ("40 N s/m", 40, dict(M=1, T=-1)),                     # a space is a product
    ("40 N·s/m", 40, dict(M=1, T=-1)),
    ("30 mm", sympy.Rational(3, 100), dict(L=1)),
    ("-3 mm", sympy.Rational(-3, 1000), dict(L=1)),
    ("30mm", sympy.Rational(3, 100), dict(L=1)),
    ("2.5e-3 m", sympy.Rational(1, 400), dict(L=1)),
    ("1/3 kg", sympy.Rational(1, 3), dict(M=1)),
    ("0.02 kg*m^2", sympy.Rational(1, 50), dict(M=1, L=2)),
    ("100 uF", sympy.Rational(1, 10000), dict(M=-1, L=-2, T=4, I=2)),
    ("100 µF", sympy.Rational(1, 10000), dict(M=-1, L=-2, T=4, I=2)),
    ("500 mH", sympy.Rational(1, 2), dict(M=1, L=2, T=-2, I=-2)),
    ("2 kohm", 2000, dict(M=1, L=2, T=-3, I=-2)),
    ("12 V", 12, dict(M=1, L=2, T=-3, I=-1)),
    ("1 N*m/rad", 1, dict(M=1, L=2, T=-2)),                # the radian is dimensionless
    ("10 Hz", 20 * pi, dict(T=-1)),                        # cycles/s: ω = 2π f
    ("2 kHz", 4000 * pi, dict(T=-1)),
    ("10 rad/s", 10, dict(T=-1)),
    ("60 rpm", 2 * pi, dict(T=-1)),                        # one turn a second
    ("90 deg", pi / 2, dict()),
    ("2 1/s", 2, dict(T=-1)),
    ("2 s^-1", 2, dict(T=-1)),
    ("500 ms", sympy.Rational(1, 2), dict(T=1)),
    ("1 L/s", sympy.Rational(1, 1000), dict(L=3, T=-1)),
    ("200 GPa", 200 * 10 ** 9, dict(M=1, L=-1, T=-2)),
    ("1 mL/Pa", sympy.Rational(1, 10 ** 6), dict(M=-1, L=4, T=2)),
    ("50 W", 50, dict(M=1, L=2, T=-3)),
    ("0.2 K/W", sympy.Rational(1, 5), dict(M=-1, L=-2, T=3, K=1)),
]


@pytest.mark.parametrize("text, value, dim", CONVERSIONS)
def test_conversion_to_exact_si(text, value, dim):
    q = parse_quantity(text)
    assert q.value == value and q.value.is_Rational == sympy.sympify(value).is_Rational
    assert q.dimension == Dim(**dim)
    assert q.text == text.strip()


@pytest.mark.parametrize("text", ["3*E*I/L^3", "1/3", "2*b", "5", "-2.5e3", "k", "sqrt(k/M)",
                                  "2*pi*f", "(1 + a)/2"])
def test_expressions_are_no_quantities(text):
    assert not is_quantity(text) and parse_quantity(text) is None


@pytest.mark.parametrize("text, match", [
    ("5 kgg", "unknown unit 'kgg'"),
    ("20 degC", "offset or logarithmic unit"),
    ("3 dB", "offset or logarithmic unit"),
    ("1 mol", r"dimension no element has \(substance\)"),
    ("5 M", "dimension no element has"),      # pint's M is molar
])
def test_bad_units(text, match):
    with pytest.raises(ExpressionError, match=match):
        parse_quantity(text)


HOSTILE = ["5 kg; import os", "5 __import__", "5 kg + 2", "5 m = 3 ft", "5 m**2", "5 kg^99999",
           "5 " + "m*" * 30 + "m", "5 " + "a" * 30, "5 m)(", "5 (m", "5 m/", "5 m^", "5 kg.m",
           "5 m\n@import", "5 kg{}", "5 kg[0]", "5 kg'", '5 kg"', "5 m^(((2)))", "5 ((((m))))m",
           "5 m # x", "5 m @ k"]


@pytest.mark.parametrize("text", HOSTILE)
def test_hostile_unit_strings_never_reach_pint(text, monkeypatch):
    def no_pint(*a, **k):
        raise AssertionError(f"{text!r} reached pint")
    monkeypatch.setattr(units, "_registry", no_pint)
    units._unit_factor.cache_clear()
    with pytest.raises((ExpressionError, ProblemError)):
        q = parse_quantity(text)
        if q is None:       # no quantity: the expression parser refuses it as a value
            problem_from_dict(_msd({"M": text}))


def test_pint_is_imported_only_for_a_value_with_a_unit():
    code = ("import sys; from symdyn.model.problem import load_problem; "
            "load_problem('examples/domains/rc_parallel.toml'); a = 'pint' in sys.modules; "
            "load_problem('examples/domains/rlc_series.toml'); print(a, 'pint' in sys.modules)")
    out = subprocess.run([sys.executable, "-P", "-c", code], cwd=ROOT, capture_output=True,
                         text=True, env={"PYTHONPATH": str(ROOT)}, check=True).stdout
    assert out.split() == ["False", "True"]


def _msd(params, **extra):
    """A force source F (sin, frequency w), mass M, spring k and damper b on node 1."""
    base = {"M": 5, "k": 2, "b": 1, "F": 1, "w": 1}
    base.update(params)
    d = {"parameters": base, "element": [
        {"kind": "force_source", "name": "F", "nodes": ["g", "1"], "input": "sin",
         "frequency": extra.pop("frequency", "w")},
        {"kind": "mass", "name": "M", "nodes": ["1"]},
        {"kind": "spring", "name": "k", "nodes": ["1", "g"]},
        {"kind": "damper", "name": "b", "nodes": ["1", "g"]}],
         "solve": {"outputs": ["x_M"]}}
    d.update(extra)
    return d


def test_a_problem_in_units_has_its_values_in_si():
    p = problem_from_dict(_msd({"M": "5 kg", "k": "2 kN/m", "b": "40 N*s/m", "F": "10 N",
                                "w": "10 Hz"}, initial={"x_M": "30 mm"},
                               solve={"outputs": ["x_M"], "t_end": "500 ms"}))
    assert p.values == {"M": 5, "k": 2000, "b": 40, "F": 10, "w": 20 * pi}
    assert p.initial == {"x_M": sympy.Rational(3, 100)} and p.t_end == sympy.Rational(1, 2)
    assert p.units[(None, "parameters.k")].text == "2 kN/m"


def test_units_on_element_keys():
    d = _msd({}, frequency="10 rad/s")
    d["element"][1]["value"] = "500 g"
    p = problem_from_dict(d)
    assert p.element("M").value == sympy.Rational(1, 2)
    assert p.element("F").input.frequency == 10


@pytest.mark.parametrize("params, extra, match", [
    ({"M": "5 m"}, {}, r"parameters.M.*the unit 'm' of M = '5 m' has dimension m, but M is the "
                       r"value of the mass M, of dimension kg"),
    ({"F": "1 Hz"}, {}, r"unit 'Hz' of F .* dimension 1/s, but F is the amplitude of force "
                        r"source F, of dimension N"),
    ({"w": "3 N"}, {}, r"unit 'N' of w .* but w is the frequency of force source F, of "
                       r"dimension 1/s"),
    ({"k": "2 N*s/m"}, {}, r"unit 'N\*s/m' of k .* dimension N·s/m, but k is the value of the "
                           r"spring k, of dimension N/m"),
    ({}, {"initial": {"x_M": "3 kg"}}, r"initial value x_M = '3 kg' has dimension kg, but x_M "
                                       r"has dimension m"),
    ({}, {"initial": {"v_M": "3 mm"}}, r"v_M = '3 mm' has dimension m, but v_M has dimension "
                                       r"m/s"),
    ({}, {"frequency": "2 N"}, r"element F.*frequency.*unit 'N' of F.frequency .* dimension "
                               r"1/s"),
    ({}, {"solve": {"outputs": ["x_M"], "t_end": "3 m"}}, r"t_end .* but t_end is the end time"),
])
def test_a_unit_that_does_not_fit_its_role_is_an_error(params, extra, match):
    with pytest.raises(ProblemError, match=match):
        problem_from_dict(_msd(params, **extra))


def test_a_rate_in_hz_is_refused():
    d = _msd({"a": "3 Hz"})
    d["element"][0].update(input="exp", rate="a")
    del d["element"][0]["frequency"]
    with pytest.raises(ProblemError, match="rate in Hz .* ambiguous; give it in 1/s"):
        problem_from_dict(d)


def test_a_derived_value_from_parameters_in_units_is_checked():
    def beam(I, value="3*E*I/L^3"):
        return {"parameters": {"m": "2 kg", "E": "200 GPa", "I": I, "L": "500 mm", "F": "10 N"},
                "element": [{"kind": "force_source", "name": "F", "nodes": ["g", "1"]},
                            {"kind": "mass", "name": "m", "nodes": ["1"]},
                            {"kind": "spring", "name": "beam", "nodes": ["1", "g"],
                             "value": value}], "solve": {"outputs": ["x_m"]}}
    p = problem_from_dict(beam("1/100 cm^4"))       # 3 E I / L^3 = 3*2e11*1e-10/0.125 = 480
    assert (3 * p.values["E"] * p.values["I"] / p.values["L"] ** 3) == 480
    with pytest.raises(ProblemError, match=r"3\*E\*I/L\*\*3 has dimension Pa .* but it is the "
                                           r"value of the spring beam, of dimension N/m"):
        problem_from_dict(beam("1/100 cm^3"))


def test_the_typed_examples_keep_their_si_values():
    """Each example typed in units has the SI values its earlier version had in numbers."""
    expected = {   # by hand from the units
        "mechanical/cantilever_beam": {"m": 2, "E": 200 * 10 ** 9, "I": sympy.Rational(1, 10 ** 10),
                            "L": sympy.Rational(1, 2), "b": 4, "F": 10},
        "two-ports/dc_motor_gear": {"R": 2, "L": sympy.Rational(1, 2), "Km": sympy.Rational(1, 10),
                          "J1": sympy.Rational(1, 100), "J2": sympy.Rational(1, 5),
                          "B": sympy.Rational(1, 20), "n1": 20, "n2": 60, "Vs": 12},
        "domains/rlc_series": {"R": 3, "L": 1, "C": sympy.Rational(1, 2), "E": 1},
        "domains/thermal_heater": {"C": 10, "R": sympy.Rational(1, 5), "qin": 50},
        "two-ports/piston_mass_spring": {"A": sympy.Rational(1, 100), "m": 10, "k": 1000, "b": 50,
                               "Qs": sympy.Rational(1, 1000), "C": sympy.Rational(1, 10 ** 6)},
        "mechanical/quarter_car": {"m1": 50, "m2": 250, "k1": 10000, "k2": 100000, "b": 1000, "V": 1},
    }
    from symdyn.model.problem import load_problem
    for name, values in expected.items():
        p = load_problem(ROOT / "examples" / f"{name}.toml")
        assert p.values == values, name
        assert p.units, name


def _cli(*args):
    return subprocess.run([sys.executable, "-P", "-m", "symdyn", *args], cwd=ROOT,
                          capture_output=True, text=True, env={"PYTHONPATH": str(ROOT)})


def test_the_sheet_shows_values_as_typed_and_results_in_si():
    md = _cli("solve", "examples/two-ports/dc_motor_gear.toml").stdout
    assert r"| $L$ | $500\ \mathrm{mH}$ |" in md
    assert r"| $J_{1}$ | $0.01\ \mathrm{kg\cdot m^{2}}$ |" in md
    assert r"**Response** for $t > 0$ (in $\mathrm{A}$)" in md
    # i_L settles at Vs/(R + Km^2/B'), B' = B (n1/n2)^2 the load's friction reflected to the
    # motor shaft: by hand 12/(2 + 0.01/(0.05/9)) = 12/3.8
    final = 12 / (2 + 0.01 / (0.05 / 9))
    assert f"| final value | ${final:.4g}\\ \\mathrm{{A}}$ |" in md


def test_the_json_has_si_values_units_and_the_typed_text():
    d = json.loads(_cli("solve", "examples/two-ports/dc_motor_gear.toml", "--format", "json").stdout)
    given = {g["name"]: g for g in d["given"]}
    assert given["L"] == {"name": "L", "what": "parameter", "value": "1/2", "unit": "H",
                          "typed": "500 mH"}
    assert given["n1"]["typed"] is None and given["n1"]["unit"] == "1"
    out = {o["variable"]: o for o in d["outputs"]}
    assert out["i_L"]["unit"] == "A" and out["Omega_J2"]["unit"] == "rad/s"
    assert out["i_L"]["key_figure_units"]["final_value"] == "A"
    assert out["i_L"]["key_figure_units"]["settling_time"] == "s"


def test_random_unit_text_gives_a_quantity_or_a_clear_error():
    """Random text from the whitelist's alphabet: pint's surprises (a logarithmic
    unit, molar M, a malformed product) all become ExpressionError."""
    import random
    import string
    rng = random.Random(7)
    alphabet = string.ascii_letters + "µΩ°*/^() 1-23·"
    for _ in range(500):
        text = "5 " + "".join(rng.choice(alphabet) for _ in range(rng.randint(1, 12)))
        try:
            q = parse_quantity(text)
        except ExpressionError:
            continue
        assert q is None or isinstance(q.dimension, Dim)
