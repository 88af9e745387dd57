"""Tests of ``symdyn check``: hand-derived ODEs and responses of students.

Every expected ODE below is derived by hand from the physics of the
problem (elemental laws, continuity and compatibility), never by running
the engine:

* P1, force source F, mass M, damper b:  M v_M' + b v_M = F,
  M x_M'' + b x_M' = F, M F_b' + b F_b = b F;  v_M = F/b (1 - e^{-b t/M}).
* P2, velocity source V, spring K, damper b in series:  b v_K' + K v_K = b V'
  (the V' term is the classic omission), b F_K' + K F_K = K b V,
  b v_b' + K v_b = K V;  v_K = V e^{-K t/b}.
* P3, mass-spring-damper with a force:  M x'' + b x' + K x = F,
  M v'' + b v' + K v = F';  with M, b, K, F = 1, 3, 2, 4:
  x = 2 - 4 e^{-t} + 2 e^{-2t}.
* P4, RC circuit:  R C v_C' + v_C = V,  R C i_R' + i_R = C V';
  with R, C, V = 2, 1/4, 1:  v_C = 1 - e^{-2t},  i_R = e^{-2t}/2.
* P5, torque source T, inertia J, rotational damper b1 (no values):
  J Omega_J' + b1 Omega_J = T,  J T_b1' + b1 T_b1 = b1 T;
  Omega_J = T/b1 (1 - e^{-b1 t/J}).
* P6, two forces on a mass with a damper:  M v' + b v = F1 + F2.
* P7, P1 with F = 10 sin(3t):  M v' + b v = F;  v_M =
  (20 sin 3t - 150 cos 3t + 150 e^{-2t/5}) / 229.
"""

import ast
import json
from pathlib import Path

import pytest

from symdyn.checker import ode as check_module
from symdyn.checker.ode import FINDING_KINDS, Finding, Verdict, check_ode, check_response
from symdyn.cli import main
from symdyn.errors import ExpressionError, ProblemError, SymdynError
from symdyn.model.problem import problem_from_dict

STEP = {"input": "step"}
RAW = {
    "P1": {"parameters": {"M": 5, "b": 2, "F": 10}, "element": [
        {"kind": "force_source", "name": "F", "nodes": ["g", "1"], **STEP},
        {"kind": "mass", "name": "M", "nodes": ["1"]},
        {"kind": "damper", "name": "b", "nodes": ["1", "g"]}]},
    "P2": {"parameters": {"b": 2, "K": 4, "V": 10}, "element": [
        {"kind": "velocity_source", "name": "V", "nodes": ["g", "1"], **STEP},
        {"kind": "spring", "name": "K", "nodes": ["1", "2"]},
        {"kind": "damper", "name": "b", "nodes": ["2", "g"]}]},
    "P3": {"parameters": {"M": 1, "b": 3, "K": 2, "F": 4}, "element": [
        {"kind": "force_source", "name": "F", "nodes": ["g", "1"], **STEP},
        {"kind": "mass", "name": "M", "nodes": ["1"]},
        {"kind": "spring", "name": "K", "nodes": ["1", "g"]},
        {"kind": "damper", "name": "b", "nodes": ["1", "g"]}]},
    "P4": {"parameters": {"R": 2, "C": "1/4", "V": 1}, "element": [
        {"kind": "voltage_source", "name": "V", "nodes": ["g", "1"], **STEP},
        {"kind": "resistor", "name": "R", "nodes": ["1", "2"]},
        {"kind": "capacitor", "name": "C", "nodes": ["2"]}]},
    "P5": {"parameters": {"J": "J", "b1": "b1", "T": "T"}, "element": [
        {"kind": "torque_source", "name": "T", "nodes": ["g", "1"], **STEP},
        {"kind": "inertia", "name": "J", "nodes": ["1"]},
        {"kind": "rotational_damper", "name": "b1", "nodes": ["1", "g"]}]},
    "P6": {"parameters": {"M": 2, "b": 4, "F1": 1, "F2": 3}, "element": [
        {"kind": "force_source", "name": "F1", "nodes": ["g", "1"], **STEP},
        {"kind": "force_source", "name": "F2", "nodes": ["g", "1"], **STEP},
        {"kind": "mass", "name": "M", "nodes": ["1"]},
        {"kind": "damper", "name": "b", "nodes": ["1", "g"]}]},
    "P7": {"parameters": {"M": 5, "b": 2, "F": 10, "w": 3}, "element": [
        {"kind": "force_source", "name": "F", "nodes": ["g", "1"], "input": "sin",
         "frequency": "w"},
        {"kind": "mass", "name": "M", "nodes": ["1"]},
        {"kind": "damper", "name": "b", "nodes": ["1", "g"]}]},
}
PROBLEMS = {key: problem_from_dict(raw) for key, raw in RAW.items()}

RIGHT_ODES = [
    # P1: M v' + b v = F, M x'' + b x' = F, M F_b' + b F_b = b F
    ("P1", "v_M", "5*v_M' + 2*v_M = F"),
    ("P1", "v_M", "M*v_M' + b*v_M = F"),
    ("P1", "v_M", "5 dv_M/dt + 2 v_M = 10"),
    ("P1", "v_M", "diff(v_M, t)*M + b*v_M - F = 0"),
    ("P1", "v_M", "Derivative(v_M(t), t) + b/M*v_M(t) = F(t)/M"),
    ("P1", "v_M", r"M \frac{dv_M}{dt} + b v_M = F"),
    ("P1", "v_M", r"\dot{v}_M + \frac{2}{5} v_M = 2"),
    ("P1", "v_M", "F = M v' + b v"),
    ("P1", "v_M", "10 v_M' + 4 v_M = 2 F"),
    ("P1", "v_M", "M v' + 2 v = 10 Heaviside(t)"),
    ("P1", "v_M", "-5 v' - 2 v + F = 0"),
    ("P1", "v_M", "0.5 v' + 0.2 v = 1"),
    ("P1", "v_M", "M y' + b y = u"),
    ("P1", "x_M", r"M\ddot{x} + b\dot{x} = F"),
    ("P1", "x_M", "5 d^2x_M/dt^2 + 2 dx_M/dt = 10"),
    ("P1", "x_M", "diff(x_M, t, 2) + 0.4 diff(x_M, t) = 2"),
    ("P1", "F_b", "5 F_b' + 2 F_b = 20"),
    # P2: b v_K' + K v_K = b V', b F_K' + K F_K = K b V
    ("P2", "v_K", "b v_K' + K v_K = b V'"),
    ("P2", "v_K", "2 dv_K/dt + 4 v_K = 2 dV/dt"),
    ("P2", "v_K", "v_K' + 2 v_K = 10 DiracDelta(t)"),
    ("P2", "v_K", r"b \frac{d v_K}{dt} + K v_K = b \frac{dV}{dt}"),
    ("P2", "v_K", r"\dot{v}_K + \frac{K}{b} v_K = \dot{V}"),
    ("P2", "F_K", "b F_K' + K F_K = K b V"),
    ("P2", "F_K", "2 F_K' + 4 F_K = 80"),
    # P3: M x'' + b x' + K x = F (M, b, K, F = 1, 3, 2, 4), M v'' + b v' + K v = F'
    ("P3", "x_M", "M x'' + b x' + K x = F"),
    ("P3", "x_M", "x'' + 3x' + 2x = 4"),
    ("P3", "x_M", "d2x/dt2 + 3 dx/dt + 2 x = F"),
    ("P3", "x_M", r"\ddot{x}_M + 3\dot{x}_M + 2x_M = F"),
    ("P3", "x_M", "Derivative(x_M, (t, 2)) + b*Derivative(x_M, t) + K*x_M = F"),
    ("P3", "v_M", "M v'' + b v' + K v = F'"),
    ("P3", "v_M", "v_M'' + 3 v_M' + 2 v_M = 4 DiracDelta(t)"),
    # P4: R C v_C' + v_C = V, R C i_R' + i_R = C V'
    ("P4", "v_C", "R C v_C' + v_C = V"),
    ("P4", "v_C", "0.5 v_C' + v_C = 1"),
    ("P4", "i_R", "R*C*i_R' + i_R = C*V'"),
    # P5 (symbols only): J Omega_J' + b1 Omega_J = T, J T_b1' + b1 T_b1 = b1 T
    ("P5", "Omega_J", r"J \dot{\Omega}_J + b_1 \Omega_J = T"),
    ("P5", "Omega_J", "J*Omega_J'(t) + b1*Omega_J(t) = T(t)"),
    ("P5", "T_b1", r"J \dot{T}_{b1} + b_1 T_{b1} = b_1 T"),
    ("P5", "Omega_J", r"\frac{J}{b_1} \frac{d\Omega_J}{dt} + \Omega_J - \frac{T}{b_1} = 0"),
    # P6: M v' + b v = F1 + F2
    ("P6", "v_M", "M v' + b v = F1 + F2"),
    ("P6", "v_M", "2 v' + 4 v = 4"),
    # P7: M v' + b v = F with F = 10 sin(3t)
    ("P7", "v_M", "5 v' + 2 v = 10 sin(3 t)"),
    ("P7", "v_M", "M v' + b v = F"),
    ("P7", "v_M", "M v' + b v = F sin(w t)"),
]


@pytest.mark.parametrize("key, output, text", RIGHT_ODES)
def test_right_odes(key, output, text):
    verdict = check_ode(PROBLEMS[key], output, text)
    assert verdict.correct, verdict.text()
    assert verdict.findings == () and verdict.text() == "correct"


WRONG_ODES = [
    # (problem, output, text, the finding kinds, the term of the first finding)
    ("P1", "v_M", "M v' - b v = F", ["sign"], "v_M"),
    ("P1", "v_M", "F = M v' - b v", ["sign"], "v_M"),
    ("P1", "v_M", "2 v' + 2 v = F", ["coefficient"], "dv_M/dt"),
    ("P1", "v_M", "5 v' + 3 v = 10", ["coefficient"], "v_M"),
    ("P1", "v_M", "v_M' + b v_M = F", ["coefficient"], "dv_M/dt"),
    ("P1", "v_M", "M v' + b v = 2 F", ["coefficient"], "F"),
    ("P1", "v_M", "5 v' + 2 v = 20", ["coefficient"], "F"),
    ("P1", "v_M", "M v' = F", ["missing_term"], "v_M"),
    ("P1", "v_M", "M v' + b v = F'", ["missing_term", "extra_term"], "F"),
    ("P1", "v_M", "M v' + b v + b x = F", ["extra_term"], "x_M"),
    ("P1", "v_M", "M v'' + b v' = F'", ["order"], "d^2v_M/dt^2"),
    ("P1", "v_M", "M x'' + b x' = F", ["wrong_output"], "x_M"),
    ("P1", "v_M", "k v' + b v = F", ["unknown_name"], "k"),
    ("P1", "v_M", "m v' + B v = F", ["unknown_name", "unknown_name"], "m"),
    ("P1", "v_M", "M v v' + b v = F", ["not_linear"], None),
    ("P1", "v_M", "M v' + b t v = F", ["coefficient"], "v_M"),
    ("P1", "v_M", "M v' + b v = F t", ["forcing"], "right-hand side"),
    ("P1", "v_M", "b = F", ["missing_term"], "v_M"),
    ("P2", "v_K", "b v_K' + K v_K = 0", ["input_derivative_missing"], "dV/dt"),
    ("P2", "v_K", "2 v_K' + 4 v_K = 20", ["extra_term", "input_derivative_missing"], "V"),
    ("P2", "v_K", "b v_K' + K v_K = K V", ["extra_term", "input_derivative_missing"], "V"),
    ("P2", "v_K", "b v_b' + K v_b = K V", ["wrong_output"], "v_b"),
    ("P2", "v_K", "b v_K' + 2 b v_K = b V'", ["coefficient"], "v_K"),
    ("P2", "F_K", "b F_K' + K F_K = b V", ["coefficient"], "V"),
    ("P2", "F_K", "b F_K' - K F_K = K b V", ["sign"], "F_K"),
    ("P3", "x_M", "b x' + K x = F", ["order", "missing_term"], "d^2x_M/dt^2"),
    ("P3", "x_M", "M x'' + b x' - K x = F", ["sign"], "x_M"),
    ("P3", "x_M", "x'' + 3 x' + 3 x = 4", ["coefficient"], "x_M"),
    ("P3", "x_M", "M x'' + K x = F", ["missing_term"], "dx_M/dt"),
    ("P3", "x_M", r"M \ddot{x} + b \dot{x} + K x = \dot{F}", ["missing_term", "extra_term"],
     "F"),
    ("P3", "v_M", "M x'' + b x' + K x = F", ["wrong_output"], "x_M"),
    ("P3", "v_M", "M v'' + b v' + K v = F", ["extra_term", "input_derivative_missing"], "F"),
    ("P4", "v_C", "R v_C' + C v_C = V", ["coefficient", "coefficient"], "dv_C/dt"),
    ("P4", "i_R", "R C i_R' + i_R = V/R", ["extra_term", "input_derivative_missing"], "V"),
    ("P5", "Omega_J", r"J \dot\Omega_J + b_1 \Omega_J = b_1 T", ["coefficient"], "T"),
    ("P5", "Omega_J", "J Omega_J' + B Omega_J = T", ["unknown_name"], "B"),
    ("P5", "T_b1", "J T_b1' + b1 T_b1 = T", ["coefficient"], "T"),
    ("P6", "v_M", "M v' + b v = F1", ["missing_term"], "F2"),
    ("P6", "v_M", "M v' + b v = F1 - F2", ["sign"], "F2"),
    ("P6", "v_M", "2 v' + 4 v = 2", ["forcing"], "right-hand side"),
    ("P7", "v_M", "5 v' + 2 v = 10 sin(2 t)", ["forcing"], "right-hand side"),
    ("P7", "v_M", "5 v' + 2 v = 30 cos(3 t)", ["missing_term", "extra_term"], "F"),
    ("P7", "v_M", "5 v' + 2 v = 10 cos(3 t)", ["missing_term", "extra_term"], "F"),
    ("P7", "v_M", "M v' + b v = F cos(w t)", ["missing_term", "extra_term"], "F"),
]


@pytest.mark.parametrize("key, output, text, kinds, term", WRONG_ODES)
def test_wrong_odes(key, output, text, kinds, term):
    verdict = check_ode(PROBLEMS[key], output, text)
    assert not verdict.correct
    # the dimension findings come first (tests/test_dimensions.py); the algebra's follow
    algebra = [f for f in verdict.findings if f.kind != "dimension"]
    assert sorted(f.kind for f in algebra) == sorted(kinds), verdict.text()
    assert algebra[0].term == term
    assert all(f.kind in FINDING_KINDS and f.message for f in verdict.findings)
    lines = verdict.text().splitlines()
    assert lines[0].startswith("incorrect: ") and len(lines) == 1 + len(verdict.findings)


def test_catalogue_size():
    assert len(RIGHT_ODES) + len(WRONG_ODES) >= 40
    assert {k for *_, kinds, _ in WRONG_ODES for k in kinds} >= {
        "order", "missing_term", "extra_term", "coefficient", "sign",
        "input_derivative_missing", "unknown_name", "not_linear", "wrong_output"}


# --- what the findings say -------------------------------------------------------

def _one(key, output, text):
    (finding,) = check_ode(PROBLEMS[key], output, text).findings
    return finding


def test_coefficient_reports_expected_and_given():
    f = _one("P1", "v_M", "5 v' + 3 v = 10")
    assert (f.expected, f.given) == ("2", "3")
    assert "is 3; it should be 2, that is b" in f.message


def test_coefficient_at_the_students_scale():
    verdict = check_ode(PROBLEMS["P1"], "v_M", "10 v' + 6 v = 2 F")
    (f,) = verdict.findings
    assert (f.expected, f.given, verdict.scale) == ("4", "6", "2")
    assert "the right one times 2" in f.message


def test_sign_on_the_other_side_is_named_plainly():
    f = _one("P1", "v_M", "F = M v' - b v")
    assert f.expected == "b" and f.given == "-b"
    assert "on the left, the inputs on the right" in f.message


def test_input_derivative_missing_names_the_term():
    f = _one("P2", "v_K", "b v_K' + K v_K = 0")
    assert f.term == "dV/dt" and f.expected == "b" and f.given == "0"
    assert "impulse at t = 0" in f.message


def test_explicit_right_hand_side_is_explained():
    f = _one("P1", "v_M", "5 v' + 2 v = 20")
    assert "your 20 on the right, with F = 10" in f.message


def test_numbers_right_formula_wrong():
    # K = 4 = 2 b: the numbers agree, the formula does not
    f = _one("P2", "v_K", "b v_K' + 2 b v_K = b V'")
    assert f.kind == "coefficient" and f.expected == "4" and f.given == "2*b"
    assert "it should be 4, that is K" in f.message
    assert "right value with the problem's numbers" in f.message


def test_wrong_output_says_which_ode_it_is():
    f = _one("P1", "v_M", "M x'' + b x' = F")
    assert "right ODE for x_M" in f.message
    f = _one("P1", "v_M", "M x'' + 3 x' = F")
    assert f.kind == "wrong_output" and "right ODE" not in f.message


def test_order_term_names_derivatives():
    verdict = check_ode(PROBLEMS["P3"], "x_M", "b x' + K x = F")
    order, missing = verdict.findings
    assert (order.expected, order.given, order.term) == ("2", "1", "d^2x_M/dt^2")
    assert missing.term == "d^2x_M/dt^2" and missing.expected == "1"  # M = 1, not written
    assert "missing the term d^2x_M/dt^2, that is M*d^2x_M/dt^2" in missing.message


def test_unknown_names_list_the_problem_names():
    verdict = check_ode(PROBLEMS["P1"], "v_M", "m v' + B v = F")
    m, big_b = verdict.findings
    assert (m.term, big_b.term) == ("m", "B")
    assert "Did you mean M?" in m.message and "Did you mean b?" in big_b.message
    assert "M, b, F" in m.message and "the output v_M" in m.message


def test_element_values_are_definitions():
    raw = {"parameters": {"F": 10, "k": 1}, "element": [
        {"kind": "force_source", "name": "F", "nodes": ["g", "1"], **STEP},
        {"kind": "mass", "name": "M", "nodes": ["1"], "value": 5},
        {"kind": "damper", "name": "b1", "nodes": ["1", "g"], "value": "2*k"}]}
    problem = problem_from_dict(raw)
    assert check_ode(problem, "v_M", "M v' + b1 v = F").correct
    assert check_ode(problem, "v_M", "5 v' + 2 k v = F").correct
    assert not check_ode(problem, "v_M", "M v' + k v = F").correct


def test_as_dict_is_json():
    verdict = check_ode(PROBLEMS["P2"], "v_K", "b v_K' + K v_K = 0")
    data = json.loads(json.dumps(verdict.as_dict()))
    assert data["correct"] is False and data["output"] == "v_K" and data["checked"] == "ode"
    (finding,) = data["findings"]
    assert finding["kind"] == "input_derivative_missing" and finding["term"] == "dV/dt"
    assert set(finding) == {"kind", "term", "expected", "given", "message"}


def test_verdict_correct_follows_findings():
    assert Verdict("y", "ode").correct
    assert not Verdict("y", "ode", [Finding("sign", "m")]).correct


@pytest.mark.parametrize("text, match", [
    ("v_M' +", "invalid syntax"), ("v_M' = = F", "one '='"), ("", "empty"),
    ("M v' + b v = F;", "not allowed"), ("foo(v_M)", "unknown name 'foo'"),
])
def test_unreadable_ode_raises(text, match):
    with pytest.raises(ExpressionError, match=match):
        check_ode(PROBLEMS["P1"], "v_M", text)


def test_unknown_output_is_a_problem_error():
    with pytest.raises(ProblemError, match="'v_Q' is not a variable"):
        check_ode(PROBLEMS["P1"], "v_Q", "v' = F")


# --- responses ---------------------------------------------------------------------

RIGHT_RESPONSES = [
    ("P1", "v_M", "5 - 5*exp(-2*t/5)"),
    ("P1", "v_M", "5(1 - e^{-0.4t})"),
    ("P1", "v_M", "v_M(t) = F/b*(1 - exp(-b*t/M))"),
    ("P1", "v_M", "(F/b)*(1 - exp(-b*t/M))*Heaviside(t)"),
    ("P1", "v_M", "4.99999 - 5*exp(-0.4*t)"),
    ("P2", "v_K", "10 e^{-2t}"),
    ("P2", "v_K", "V*exp(-K*t/b)"),
    ("P3", "x_M", "2 - 4 exp(-t) + 2 exp(-2t)"),
    ("P4", "i_R", "exp(-2*t)/2"),
    ("P4", "v_C", r"V\left(1 - e^{-t/(R C)}\right)"),
    ("P5", "Omega_J", "T/b1*(1 - exp(-b1*t/J))"),
    ("P7", "v_M", "(20*sin(3*t) - 150*cos(3*t) + 150*exp(-2*t/5))/229"),
]


@pytest.mark.parametrize("key, output, text", RIGHT_RESPONSES)
def test_right_responses(key, output, text):
    verdict = check_response(PROBLEMS[key], output, text)
    assert verdict.correct, verdict.text()


WRONG_RESPONSES = [
    ("P1", "v_M", "5 + 5*exp(-2*t/5)", ["initial_value"]),
    ("P1", "v_M", "4 - 4*exp(-2*t/5)", ["final_value"]),
    ("P1", "v_M", "5 - 5*exp(-2*t)", ["time_constant"]),
    ("P1", "v_M", "F/M*(1 - exp(-b*t/M))", ["final_value"]),
    ("P1", "v_M", "5 - 5*exp(-0.4*t) + q", ["unknown_name"]),
    ("P2", "v_K", "10 - 10 e^{-2t}", ["initial_value", "final_value"]),
    ("P3", "x_M", "2 - 3 exp(-t) + exp(-2t)", ["initial_slope"]),
    ("P3", "x_M", "2 - 4 exp(-t) + 2 exp(-3t)", ["time_constant"]),
    ("P5", "Omega_J", "T/J*(1 - exp(-b1*t/J))", ["final_value"]),
    ("P5", "Omega_J", "T/b1*(1 - exp(-t/J))", ["time_constant"]),
]


@pytest.mark.parametrize("key, output, text, kinds", WRONG_RESPONSES)
def test_wrong_responses(key, output, text, kinds):
    verdict = check_response(PROBLEMS[key], output, text)
    algebra = [f for f in verdict.findings if f.kind != "dimension"]    # (test_dimensions.py)
    assert sorted(f.kind for f in algebra) == sorted(kinds), verdict.text()


def test_response_findings_say_the_values():
    (f,) = check_response(PROBLEMS["P1"], "v_M", "5 + 5*exp(-2*t/5)").findings
    assert (f.term, f.expected, f.given) == ("v_M(0+)", "0", "10")
    (f,) = check_response(PROBLEMS["P1"], "v_M", "5 - 5*exp(-2*t)").findings
    assert "time constant 5/2" in f.message and "time constant 1/2" in f.message
    d, f = check_response(PROBLEMS["P5"], "Omega_J", "T/J*(1 - exp(-b1*t/J))").findings
    assert (f.expected, f.given) == ("T/b1", "T/J")
    assert (d.kind, d.expected, d.given) == ("dimension", "1/s", "1/s²")    # N·m/(kg·m²)


def test_response_symbolic_formula_wrong_numbers_right():
    # M = 5, b = 2, F = 10: F/b = 5 = M, so 'M' has the right value, not the right formula
    verdict = check_response(PROBLEMS["P1"], "v_M", "M*(1 - exp(-b*t/M))")
    # a mass is no velocity: the dimension finding first, then the algebra's
    assert [f.kind for f in verdict.findings][:2] == ["dimension", "symbolic"]


@pytest.mark.parametrize("text", ["5 - 5*exp(", "v_M' = 3", "x_M(t) = 2"])
def test_unreadable_response_raises(text):
    with pytest.raises(ExpressionError):
        check_response(PROBLEMS["P1"], "v_M", text)


# --- safety ------------------------------------------------------------------------

INJECTIONS = [
    "__import__('os').system('x')", "().__class__.__bases__", "lambda: 1", "lambda x: x",
    "[x for x in y]", "open('f')", "eval('1')", "exec('1')", "getattr(b, 'x')",
    "v_M.real", "F.__class__", "x := 1", "sympify('1')", "globals()",
    "v_M' = os.system('ls')", "v_M' = __builtins__", "\\input{/etc/passwd}",
    "v_M' = F; import os", "f'{v_M}'", "9**9**9**9 * v_M", "v_M'''''''''''''''",
]




@pytest.mark.parametrize("text", INJECTIONS)
def test_injections_refused(text, trap):
    for check in (check_ode, check_response):
        with pytest.raises(ExpressionError):
            trap(check, PROBLEMS["P1"], "v_M", text)
    assert trap.calls == []


@pytest.mark.parametrize("text, names", [
    ("b if M else F", ["if", "else"]), ("globals", ["globals"]), ("v_M' = __builtins__x", None),
])
def test_names_only_injections_are_unknown_names(text, names, trap):
    if names is None:
        with pytest.raises(ExpressionError):
            trap(check_ode, PROBLEMS["P1"], "v_M", text)
    else:
        verdict = trap(check_ode, PROBLEMS["P1"], "v_M", text)
        assert [f.term for f in verdict.findings] == names
        assert {f.kind for f in verdict.findings} == {"unknown_name"}
    assert trap.calls == []


def test_check_never_evaluates_text():
    here = Path(check_module.__file__).parent
    banned = {"eval", "exec", "compile", "sympify", "parse_expr", "__import__", "S",
              "lambdify", "parse_latex"}
    for name in ("ode.py", "response.py", "verdict.py"):
        tree = ast.parse((here / name).read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.Call):
                func = node.func
                called = func.id if isinstance(func, ast.Name) else getattr(func, "attr", None)
                assert called not in banned, f"{name}: {called} called at line {node.lineno}"


# --- the command line ----------------------------------------------------------------

P1_TOML = """
title = "Force source, mass and damper"
[parameters]
M = 5
b = 2
F = 10
[[element]]
kind = "force_source"
name = "F"
nodes = ["g", "1"]
input = "step"
[[element]]
kind = "mass"
name = "M"
nodes = ["1"]
[[element]]
kind = "damper"
name = "b"
nodes = ["1", "g"]
[solve]
outputs = ["v_M"]
"""


@pytest.fixture
def p1_file(tmp_path):
    path = tmp_path / "p1.toml"
    path.write_text(P1_TOML)
    return str(path)


def test_cli_right_ode_exits_0(p1_file, capsys):
    assert main(["check", p1_file, "--output", "v_M", "--ode", "5*v_M' + 2*v_M = F"]) == 0
    assert capsys.readouterr().out.strip() == "correct"


def test_cli_wrong_ode_exits_1(p1_file, capsys):
    assert main(["check", p1_file, "--output", "v_M", "--ode", "5*v_M' - 2*v_M = F"]) == 1
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("incorrect:") and "[sign]" in out[1]


def test_cli_unreadable_exits_2(p1_file, capsys):
    assert main(["check", p1_file, "--output", "v_M", "--ode", "5*v_M' +"]) == 2
    err = capsys.readouterr().err
    assert "the ODE: invalid syntax" in err and "Traceback" not in err
    assert main(["check", p1_file, "--output", "v_Q", "--ode", "v' = F"]) == 2


def test_cli_injection_exits_2(p1_file, capsys):
    assert main(["check", p1_file, "--output", "v_M", "--ode", "__import__('os')"]) == 2


def test_cli_response_and_json(p1_file, capsys):
    assert main(["check", p1_file, "--output", "v_M", "--response", "5 - 5*exp(-2*t/5)"]) == 0
    capsys.readouterr()
    assert main(["check", p1_file, "--output", "v_M", "--response", "5 - 5*exp(-2*t)",
                 "--format", "json"]) == 1
    data = json.loads(capsys.readouterr().out)
    assert data["correct"] is False and data["findings"][0]["kind"] == "time_constant"


def test_errors_are_symdyn_errors():
    assert issubclass(ExpressionError, SymdynError)
