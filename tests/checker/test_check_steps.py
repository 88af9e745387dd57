"""`symdyn check` of the steps before the ODE: the order, the state variables, the state
equations, the transfer function, the values at 0+, the ODE in the Laplace domain and in
an input's integral, and --hint.

Every expected answer is derived by hand in the comments from the physics of the example
(never taken from the engine): a translational, a rotational, an electrical, a fluid, a
thermal and a two-port problem, each with right answers in several forms and the typical
mistakes.
"""

import json
from pathlib import Path

import pytest

from symdyn.checker.initial import check_initial
from symdyn.checker.ode import check_ode
from symdyn.checker.order import check_order
from symdyn.checker.stateeq import check_state_equations
from symdyn.checker.states import check_states
from symdyn.checker.transfer import check_transfer_function
from symdyn.cli import main
from symdyn.errors import ExpressionError, ProblemError
from symdyn.model.problem import load_problem

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _p(name):
    return load_problem(EXAMPLES / f"{name}.toml")


#: Translational: a step force F on a mass M held to ground by a spring K and a damper b,
#: all in parallel (M = 1, b = 3, K = 2, F = 1). Newton: M x'' + b x' + K x = F, so
#: X/F = 1/(M s^2 + b s + K), V/F = s/(M s^2 + b s + K); two independent stores (M, K): order
#: 2, states v_M and F_K with v_M' = (F - b v_M - F_K)/M (node balance F = F_M + F_K + F_b)
#: and F_K' = K v_M. At rest before a step: x(0+) = v(0+) = 0, v'(0+) = F/M = 1.
MSD = "ps3/example2_spring_mass_damper"
#: Rotational: a step angular-velocity source Omega drives inertia J through damper b1;
#: damper b2 from J to ground (b1 = 1, b2 = 2, J = 4, Omega = 10). J W' = b1 (Omega - W) -
#: b2 W, so W/Omega = b1/(J s + b1 + b2); T_b1 = b1 (Omega - W) jumps to b1 Omega = 10 at
#: the step while W(0+) = 0 and W'(0+) = b1 Omega / J = 5/2.
ROT = "ps3/problem3"
#: Electrical: a step voltage E across R, L and C in series (R = 3, L = 1, C = 1/2, E = 1).
#: L C v_C'' + R C v_C' + v_C = E; V_C/E = 1/(L C s^2 + R C s + 1), I_L = C s V_C; states v_C
#: and i_L with v_C' = i_L/C, i_L' = (E - R i_L - v_C)/L; i_L(0+) = 0, i_L'(0+) = E/L = 1.
RLC = "domains/rlc_series"
#: Fluid: a step flow Qin into a tank C drained by a resistance R (C = 2, R = 3, Qin = 1).
#: C P' + P/R = Qin: P/Qin = R/(R C s + 1); Q_R = P/R follows P and cannot jump: Q_R(0+) = 0.
TANK = "domains/fluid_tank"
#: Thermal: a step heat flow qin into a capacitance C losing heat through R (C = 10, R = 1/5,
#: qin = 50, T_C(0-) = 4). C T' + T/R = qin: T(0+) = 4 (stored heat cannot jump) and
#: T'(0+) = (qin - T(0+)/R)/C = (50 - 20)/10 = 3.
HEAT = "domains/thermal_heater"
#: Two-port: a force F on M1 at one end of a lever (l1 = 1, l2 = 2, pivot between); M2, k
#: and b at the other end (M1 = 1, M2 = 2, k = 10, b = 3). M1 and M2 move together through
#: the lever (v2 = -(l2/l1) v1): one independent mass, so order 2 (a mass and the spring).
#: Reflected to end 1: (M1 + M2 (l2/l1)^2) x1'' + b (l2/l1)^2 x1' + k (l2/l1)^2 x1 = F, i.e.
#: V1/F = l1^2 s/((M1 l1^2 + M2 l2^2) s^2 + b l2^2 s + k l2^2) = s/(9 s^2 + 12 s + 40).
LEVER = "two-ports/lever_two_masses"


def _kinds(verdict):
    return [f.kind for f in verdict.findings]


# --- the order -------------------------------------------------------------------------

@pytest.mark.parametrize("name, n", [(MSD, 2), (ROT, 1), (RLC, 2), (TANK, 1), (HEAT, 1),
                                     (LEVER, 2), ("mechanical/quarter_car", 4),
                                     ("mechanical/dependent_series_springs", 1),
                                     ("mechanical/dependent_two_masses", 1)])
def test_right_order(name, n):
    assert check_order(_p(name), str(n)).correct
    wrong = check_order(_p(name), str(n + 1))
    assert _kinds(wrong) == ["order"] and wrong.findings[0].expected == str(n)


def test_order_counting_dependent_storage_is_explained():
    # K1 and K2 in series with nothing between carry one force: order 1, not 2
    v = check_order(_p("mechanical/dependent_series_springs"), "2")
    msg = v.findings[0].message
    assert "You counted" in msg and "series" in msg and "no mass between" in msg
    assert "F_K1 = F_K2" in msg or "F_K2 = F_K1" in msg


def test_order_unreadable():
    with pytest.raises(ExpressionError):
        check_order(_p(MSD), "two")


# --- the state variables ------------------------------------------------------------------

@pytest.mark.parametrize("name, text", [
    (MSD, "v_M, F_K"), (MSD, "F_K, v_M"), (MSD, "[v_M; F_K]"), (MSD, "x = (v_M, F_K)"),
    (ROT, "Omega_J"), (RLC, "v_C, i_L"), (TANK, "P_C"), (HEAT, "T_C"),
    (LEVER, "v_M1, F_k"), (LEVER, "v_M2, F_k"),     # either mass: they are one through the lever
    ("mechanical/dependent_series_springs", "F_K1"), ("mechanical/dependent_series_springs", "F_K2"),
    ("mechanical/dependent_two_masses", "v_M2")])
def test_right_states(name, text):
    assert check_states(_p(name), text).correct


@pytest.mark.parametrize("name, text, kind, term", [
    (MSD, "v_M, x_M", "not_storage", "x_M"),      # a displacement is no energy variable here
    (MSD, "v_M, F_b", "not_storage", "F_b"),      # a damper stores nothing
    (MSD, "v_M", "missing_state", "states"),      # order 2: two states
    (MSD, "v_M, F_K, v_M", "dependent_state", "v_M"),
    (MSD, "v_M, F_k", "unknown_name", "F_k"),
    (RLC, "v_C, i_C", "not_storage", "i_C"),
    (LEVER, "v_M1, v_M2, F_k", "dependent_state", "v_M2"),
    ("mechanical/dependent_series_springs", "F_K1, F_K2", "dependent_state", "F_K2"),
    ("mechanical/dependent_two_masses", "v_M1, v_M2", "dependent_state", "v_M2"),
    ("mechanical/quarter_car", "v_V, v_m1, F_k1, F_k2", "not_storage", "v_V"),
])
def test_wrong_states(name, text, kind, term):
    v = check_states(_p(name), text)
    assert kind in _kinds(v)
    assert any(f.term == term for f in v.findings if f.kind == kind)


def test_dependent_spring_is_explained_by_the_graph():
    msg = check_states(_p("mechanical/dependent_series_springs"), "F_K1, F_K2").findings[0].message
    assert "in series" in msg and "no mass between" in msg and "not an independent state" in msg


def test_missing_state_names_one_that_would_do():
    msg = check_states(_p(MSD), "v_M").findings[0].message
    assert "order 2" in msg and "F_K" in msg


# --- the state equations ------------------------------------------------------------------

@pytest.mark.parametrize("name, text", [
    (MSD, "v_M' = (F - b*v_M - F_K)/M; F_K' = K*v_M"),
    (MSD, "M dv_M/dt = F - b v_M - F_K\nF_K' = K v_M"),
    (MSD, "F_K' = 2*v_M; v_M' = F - 3*v_M - F_K"),               # numbers, other order
    (MSD, "v_M' = (F_F - b*v_M - F_K)/M; F_K' = K*v_M"),         # F_F is the force F itself
    (ROT, "Omega_J' = (b1*(Omega - Omega_J) - b2*Omega_J)/J"),
    (RLC, "v_C' = i_L/C; i_L' = (E - R*i_L - v_C)/L"),
    (TANK, "P_C' = (Qin - P_C/R)/C"),
    (HEAT, "C*T_C' = qin - T_C/R"),
    # series springs: k = K1 K2/(K1 + K2) carries F = k (V t - x_b), F = b v_b; in either force
    ("mechanical/dependent_series_springs", "F_K1' = K1*K2/(K1 + K2)*(V - F_K1/b)"),
    ("mechanical/dependent_series_springs", "F_K2' = K1*K2/(K1 + K2)*(V - F_K2/b)"),
    # the lever in M1's velocity: 9 v1' = F - 2 F_k... with F_k the spring at end 2, whose
    # velocity is -2 v1: F_k' = -k l2/l1 v1; the force at end 1 is -(l2/l1) times end 2's
    (LEVER, "v_M1' = (l1^2*F + l1*l2*(F_k + b*(-l2/l1)*v_M1))/(M1*l1^2 + M2*l2^2); "
            "F_k' = -k*l2/l1*v_M1"),
])
def test_right_state_equations(name, text):
    v = check_state_equations(_p(name), text)
    assert v.correct, v.text()


@pytest.mark.parametrize("name, text, kind, term", [
    (MSD, "v_M' = (F - b*v_M + F_K)/M; F_K' = K*v_M", "sign", "v_M': F_K"),
    (MSD, "v_M' = (F - b*v_M - F_K)/M; F_K' = v_M", "state_equation", "F_K': v_M"),
    (MSD, "v_M' = (F - F_K)/M; F_K' = K*v_M", "missing_term", "v_M': v_M"),
    (MSD, "v_M' = (F - b*v_M - F_K)/M", "missing_equation", "F_K"),
    (MSD, "v_M' = (F - b*v_M - F_b)/M; F_K' = K*v_M", "extra_term", "v_M': F_b"),
    (MSD, "v_M' = (F - b*v_M - F_K)/M; x_M' = v_M", "not_storage", "x_M"),
    (RLC, "v_C' = i_L/C; i_L' = (E - R*i_L + v_C)/L", "sign", "i_L': v_C"),
    (TANK, "P_C' = (Qin + P_C/R)/C", "sign", "P_C': P_C"),
    (HEAT, "T_C' = qin - T_C/R", "state_equation", "T_C': T_C"),    # forgot to divide by C
])
def test_wrong_state_equations(name, text, kind, term):
    v = check_state_equations(_p(name), text)
    assert kind in _kinds(v), v.text()
    assert any(f.term == term for f in v.findings if f.kind == kind), v.text()


def test_state_equations_not_in_state_form():
    v = check_state_equations(_p(MSD), "M*x_M'' + b*x_M' + K*x_M = F")
    assert _kinds(v) == ["state_equation"]


# --- the transfer function ----------------------------------------------------------------

@pytest.mark.parametrize("name, output, text", [
    (MSD, "x_M", "X(s)/F(s) = 1/(M*s^2 + b*s + K)"),
    (MSD, "x_M", "X_M(s)/F(s) = 1/(M*s^2 + b*s + K)"),
    (MSD, "x_M", "G(s) = 1/(M*s^2 + b*s + K)"),
    (MSD, "x_M", "1/(s^2 + 3*s + 2)"),
    (MSD, "x_M", "(1/M)/(s^2 + (b/M)*s + K/M)"),
    (MSD, "x_M", "1/((s + 1)*(s + 2))"),
    (MSD, "v_M", "V(s)/F(s) = s/(M s^2 + b s + K)"),
    (ROT, "Omega_J", "b1/(J*s + b1 + b2)"),
    (RLC, "v_C", "1/(L*C*s^2 + R*C*s + 1)"),
    (RLC, "i_L", "I_L(s)/E(s) = C*s/(L*C*s^2 + R*C*s + 1)"),
    (TANK, "P_C", "R/(R*C*s + 1)"),
    (TANK, "P_C", "1/(C*s + 1/R)"),
    (HEAT, "T_C", "H(s) = R/(R*C*s + 1)"),
    (LEVER, "v_M1", "l1^2*s/((M1*l1^2 + M2*l2^2)*s^2 + b*l2^2*s + k*l2^2)"),
    (LEVER, "v_M1", "s/(9*s^2 + 12*s + 40)"),
])
def test_right_transfer_functions(name, output, text):
    v = check_transfer_function(_p(name), output, text)
    assert v.correct, v.text()


@pytest.mark.parametrize("name, output, text, kind, term", [
    # the spring forgotten: the constant term of the denominator is missing (a wrong pole)
    (MSD, "x_M", "1/(M*s^2 + b*s)", "pole", "the constant term of the denominator"),
    (MSD, "x_M", "1/(M*s^2 - b*s + K)", "sign", "the coefficient of s in the denominator"),
    (MSD, "x_M", "1/(M*s^2 + b*s^2 + K)", "pole", "denominator"),    # degree 2 still, but ...
    (MSD, "v_M", "1/(M*s^2 + b*s + K)", "zero", "numerator"),       # the zero at s = 0 missing
    (MSD, "x_M", "2/(M*s^2 + b*s + K)", "gain", "numerator"),
    (MSD, "x_M", "1/(M*s^3 + b*s + K)", "pole", "denominator"),     # one pole too many
    (MSD, "x_M", "V(s)/F(s) = 1/(M*s^2 + b*s + K)", "wrong_output", "V"),
    (ROT, "Omega_J", "b1/(J*s + b2)", "pole", "the constant term of the denominator"),
    (RLC, "v_C", "1/(L*C*s^2 - R*C*s + 1)", "sign", "the coefficient of s in the denominator"),
    (TANK, "P_C", "R/(R*C*s - 1)", "sign", "the constant term of the denominator"),
    (HEAT, "T_C", "1/(R*C*s + 1)", "gain", "numerator"),
    (LEVER, "v_M1", "1/(9*s^2 + 12*s + 40)", "zero", "numerator"),
    (LEVER, "v_M1", "s/(9*s^2 + 12*s - 40)", "sign", "the constant term of the denominator"),
])
def test_wrong_transfer_functions(name, output, text, kind, term):
    v = check_transfer_function(_p(name), output, text)
    assert kind in _kinds(v), v.text()
    assert any(term in (f.term or "") for f in v.findings if f.kind == kind), v.text()


def test_transfer_function_wrong_coefficient_says_what_it_should_be():
    f = check_transfer_function(_p(MSD), "x_M", "1/(M*s^2 + 2*b*s + K)").findings[0]
    assert f.kind == "pole" and f.expected == "b" and f.given == "2*b"


def test_transfer_function_input():
    # the quarter car has one source: the input defaults to it
    p = _p("mechanical/quarter_car")
    assert check_transfer_function(p, "v_m2", "(b*k2*s + k1*k2)/(m1*m2*s^4 + (b*m1 + b*m2)*s^3"
                                   " + (k1*m1 + k1*m2 + k2*m2)*s^2 + b*k2*s + k1*k2)",
                                   source="V").correct
    with pytest.raises(ProblemError):
        check_transfer_function(p, "v_m2", "1/s", source="F")


def test_transfer_function_unreadable():
    with pytest.raises(ExpressionError):
        check_transfer_function(_p(MSD), "x_M", "1/(M*s^2 + b*s + K")
    with pytest.raises(ExpressionError):
        check_transfer_function(_p(MSD), "x_M", "exp(-t)/(s + 1)")


# --- the values at 0+ ---------------------------------------------------------------------

@pytest.mark.parametrize("name, output, text", [
    (MSD, "v_M", "v_M(0+) = 0, v_M'(0+) = F/M"),
    (MSD, "x_M", "x(0+) = 0, x'(0+) = 0, x''(0+) = 1"),
    (MSD, "v_M", "dv_M/dt(0^+) = 1"),
    (ROT, "Omega_J", "Omega_J(0+) = 0, Omega_J'(0+) = b1*Omega/J"),
    (ROT, "T_b1", "T_b1(0+) = b1*Omega, T_b1(0-) = 0"),
    (RLC, "i_L", "i_L(0+) = 0, i_L'(0+) = E/L"),
    (RLC, "v_C", "v_C(0+) = 0, v_C'(0+) = 0, v_C''(0+) = 2"),      # E/(L C) = 2
    (TANK, "Q_R", "Q_R(0+) = 0"),
    (HEAT, "T_C", "T_C(0+) = 4, T_C'(0+) = 3"),
])
def test_right_initial_values(name, output, text):
    v = check_initial(_p(name), output, text)
    assert v.correct, v.text()


@pytest.mark.parametrize("name, output, text, kind, term, because", [
    # the force through the damper b1 follows the source's step at once
    (ROT, "T_b1", "T_b1(0+) = 0", "jump", "T_b1(0+)", "holds the input Omega itself"),
    # the inertia's velocity cannot jump without an impulse
    (ROT, "Omega_J", "Omega_J(0+) = Omega", "jump", "Omega_J(0+)", "cannot jump"),
    (ROT, "Omega_J", "Omega_J'(0+) = 0", "initial_slope", "Omega_J'(0+)", "state equations"),
    (MSD, "v_M", "v_M'(0+) = 0", "initial_slope", "v_M'(0+)", "state equations"),
    (RLC, "i_L", "i_L'(0+) = 0", "initial_slope", "i_L'(0+)", "state equations"),
    (TANK, "Q_R", "Q_R(0+) = Qin", "jump", "Q_R(0+)", "cannot jump"),
    (HEAT, "T_C", "T_C(0+) = 0", "jump", "T_C(0+)", "T_C(0-) = 4"),
])
def test_wrong_initial_values(name, output, text, kind, term, because):
    v = check_initial(_p(name), output, text)
    assert _kinds(v) == [kind], v.text()
    assert v.findings[0].term == term and because in v.findings[0].message


def test_impulse_momentum_is_the_reason(tmp_path):
    # an impulse of area F on a mass M with a damper: M v(0+) = F, the impulse's momentum
    f = tmp_path / "impulse.toml"
    f.write_text('[parameters]\nM = 5\nb = 2\nF = 3\n'
                 '[[element]]\nkind = "force_source"\nname = "F"\nnodes = ["g", "1"]\n'
                 'input = "impulse"\n'
                 '[[element]]\nkind = "mass"\nname = "M"\nnodes = ["1"]\n'
                 '[[element]]\nkind = "damper"\nname = "b"\nnodes = ["1", "g"]\n')
    p = load_problem(f)
    assert check_initial(p, "v_M", "v_M(0+) = F/M, v_M'(0+) = -b*F/M^2").correct
    v = check_initial(p, "v_M", "v_M(0+) = 0")
    assert _kinds(v) == ["jump"] and "momentum of M" in v.findings[0].message


def test_initial_unreadable():
    with pytest.raises(ExpressionError):
        check_initial(_p(MSD), "v_M", "v_M = 0")
    with pytest.raises(ExpressionError):
        check_initial(_p(MSD), "v_M", "v_M(0+) = ")


# --- the ODE in the Laplace domain --------------------------------------------------------

@pytest.mark.parametrize("name, output, text", [
    (MSD, "x_M", "(M*s^2 + b*s + K)*X(s) = F(s)"),
    (MSD, "x_M", "(s^2 + 3 s + 2) X_M(s) = F(s)"),
    (MSD, "x_M", "X(s) = F(s)/(M*s^2 + b*s + K)"),
    (MSD, "v_M", "(M*s^2 + b*s + K)*V(s) = s*F(s)"),
    (ROT, "Omega_J", "(J*s + b1 + b2)*Omega_J(s) = b1*Omega(s)"),
    (RLC, "v_C", "(L*C*s^2 + R*C*s + 1)*V_C(s) = E(s)"),
    (TANK, "P_C", "(C*s + 1/R)*P_C(s) = Qin(s)"),
])
def test_right_laplace_odes(name, output, text):
    v = check_ode(_p(name), output, text)
    assert v.correct, v.text()


@pytest.mark.parametrize("name, output, text, kind", [
    (MSD, "x_M", "(M*s^2 + b*s - K)*X(s) = F(s)", "sign"),
    (MSD, "x_M", "(M*s^2 + K)*X(s) = F(s)", "missing_term"),
    (MSD, "x_M", "(M*s^2 + b*s + K)*X(s) = F/s", "not_laplace"),
    (ROT, "Omega_J", "(J*s + b2)*Omega_J(s) = b1*Omega(s)", "coefficient"),
])
def test_wrong_laplace_odes(name, output, text, kind):
    assert kind in _kinds(check_ode(_p(name), output, text))


# --- integral forms and inputs' own variables ---------------------------------------------

#: The quarter car (road velocity V into the tyre k2; m1, suspension k1 || b, m2). Its ODE in
#: x_m2 with the road's velocity: m1 m2 x'''' ... written once more integrated, in the road's
#: displacement x_V (x_V' = V): m1 m2 x'''' + b(m1 + m2) x''' + (k1 m1 + k1 m2 + k2 m2) x''
#: + b k2 x' + k1 k2 x = b k2 x_V' + k1 k2 x_V (Newton on both masses, eliminating x_m1).
QUARTER_LHS = ("m1*m2*x_m2'''' + (b*m1 + b*m2)*x_m2''' + (k1*m1 + k1*m2 + k2*m2)*x_m2'' "
               "+ b*k2*x_m2' + k1*k2*x_m2")


def test_quarter_car_in_road_displacement_is_right():
    p = _p("mechanical/quarter_car")
    assert check_ode(p, "x_m2", f"{QUARTER_LHS} = b*k2*x_V' + k1*k2*x_V").correct
    # the same in the road's velocity, the equation once differentiated (x_m2' = v_m2)
    lhs_v = QUARTER_LHS.replace("x_m2", "v_m2")
    assert check_ode(p, "v_m2", f"{lhs_v} = b*k2*V' + k1*k2*V").correct
    assert check_ode(p, "v_m2", f"{lhs_v} = b*k2*x_V'' + k1*k2*x_V'").correct
    assert check_ode(p, "v_m2", f"{lhs_v} = b*k2*v_V' + k1*k2*v_V").correct


def test_quarter_car_in_road_displacement_with_a_mistake_names_it():
    v = check_ode(_p("mechanical/quarter_car"), "x_m2", f"{QUARTER_LHS} = b*k2*x_V' - k1*k2*x_V")
    assert _kinds(v) == ["sign"] and v.findings[0].term == "x_V"


def test_force_of_the_source_is_never_eliminated():
    p = _p(MSD)
    assert check_ode(p, "x_M", "M x_M'' + b x_M' + K x_M = F_F").correct
    v = check_ode(p, "v_M", "M v_M' + b v_M + F_K = F_F")
    # F_K is left to eliminate; F_F is the input F itself and never called a variable; with
    # F_K still there the terms are not compared (no findings on terms not yet comparable)
    assert [(f.kind, f.term) for f in v.findings] == [("extra_term", "F_K")], v.text()


# --- --hint -------------------------------------------------------------------------------

@pytest.mark.parametrize("check, args, secret", [
    (check_order, (_p(MSD), "3"), "2"),
    (check_states, (_p(MSD), "v_M"), "F_K"),
    (check_state_equations, (_p(MSD), "v_M' = (F - b*v_M + F_K)/M; F_K' = K*v_M"), "-1/M"),
    (check_transfer_function, (_p(MSD), "x_M", "1/(M*s^2 + b*s)"), "K"),
    (check_initial, (_p(ROT), "T_b1", "T_b1(0+) = 0"), "Omega*b1"),
    (check_ode, (_p(MSD), "x_M", "(M*s^2 + b*s - K)*X(s) = F(s)"), "+K"),
])
def test_hint_names_the_part_not_the_answer(check, args, secret):
    full, hinted = check(*args), check(*args).hinted()
    assert not hinted.correct and len(hinted.findings) == len(full.findings)
    for f in hinted.findings:
        assert secret not in f.message and f.expected is None
    assert any(secret in f.message for f in full.findings)


# --- the command line ---------------------------------------------------------------------

def _cli(capsys, *args):
    code = main(["check", str(EXAMPLES / f"{MSD}.toml"), *args])
    return code, capsys.readouterr()


@pytest.mark.parametrize("args, code", [
    (["--order", "2"], 0), (["--order", "3"], 1), (["--order", "x"], 2),
    (["--states", "v_M, F_K"], 0), (["--states", "v_M"], 1), (["--states", "v_M + 1"], 2),
    (["--state-equations", "v_M' = (F - b*v_M - F_K)/M; F_K' = K*v_M"], 0),
    (["--state-equations", "v_M' = (F - b*v_M - F_K)/M; F_K' = -K*v_M"], 1),
    (["--state-equations", "v_M' = (F"], 2),
    (["--output", "x_M", "--transfer-function", "X(s)/F(s) = 1/(M*s^2 + b*s + K)"], 0),
    (["--output", "x_M", "--transfer-function", "1/(M*s^2 + b*s)"], 1),
    (["--output", "x_M", "--transfer-function", "1/(M*s^2 +"], 2),
    (["--output", "v_M", "--initial", "v_M(0+) = 0, v_M'(0+) = F/M"], 0),
    (["--output", "v_M", "--initial", "v_M'(0+) = 0"], 1),
    (["--output", "v_M", "--initial", "v_M'(1) = 0"], 2),
    (["--output", "x_M", "--ode", "(M*s^2 + b*s + K)*X(s) = F(s)"], 0),
    (["--transfer-function", "1/(M*s^2 + b*s + K)"], 2),        # no --output
])
def test_cli_exit_codes(capsys, args, code):
    assert _cli(capsys, *args)[0] == code


def test_cli_json_and_hint_for_every_kind(capsys):
    for args in (["--order", "3"], ["--states", "v_M"],
                 ["--state-equations", "v_M' = (F - b*v_M - F_K)/M; F_K' = -K*v_M"],
                 ["--output", "x_M", "--transfer-function", "1/(M*s^2 + b*s)"],
                 ["--output", "v_M", "--initial", "v_M'(0+) = 0"],
                 ["--output", "x_M", "--ode", "(M*s^2 + b*s - K)*X(s) = F(s)"]):
        code, out = _cli(capsys, *args, "--format", "json", "--hint")
        data = json.loads(out.out)
        assert code == 1 and data["correct"] is False and data["findings"]
        assert all(f["expected"] is None for f in data["findings"])


def test_cli_state_equations_from_a_file(capsys, tmp_path):
    f = tmp_path / "answer.txt"
    f.write_text("v_M' = (F - b*v_M - F_K)/M\nF_K' = K*v_M\n")
    assert _cli(capsys, "--state-equations", f"@{f}")[0] == 0
    code, out = _cli(capsys, "--state-equations", f"@{tmp_path / 'missing.txt'}")
    assert code == 2 and "missing.txt" in out.err


def test_docs_check_examples_print_what_they_say(capsys, monkeypatch):
    """Each `$ symdyn check ...` transcript of docs/checking.md (the reference moved
    there from the README) prints the lines shown under it; tests/docs runs every
    command of the docs, this one holds the checker's pages to it directly."""
    import re
    import shlex

    root = EXAMPLES.parent
    monkeypatch.chdir(root)
    text = (root / "docs" / "checking.md").read_text(encoding="utf-8")
    seen = 0
    for block in re.findall(r"```console\n(.*?)```", text, re.S):
        for one in re.split(r"\n(?=\$ )", block.strip()):
            command, *shown = [line.strip() for line in one.splitlines()]
            if not command.startswith("$ symdyn check "):
                continue
            command = re.sub(r"\s+#\s*exits\s+\d+\s*$", "", command)
            main(shlex.split(command[2:])[1:])
            got = [line.strip() for line in capsys.readouterr().out.strip().splitlines()]
            assert got == shown, command
            seen += 1
    assert seen >= 7


def test_transfer_function_with_numbers_names_the_poles():
    # s^2 + 3 s + 2 = (s + 1)(s + 2): poles -1 and -2; the student's s^2 + 2 s + 2 has -1 ± j
    f = check_transfer_function(_p(MSD), "x_M", "1/(s^2 + 2*s + 2)").findings[0]
    assert f.kind == "pole" and "s = -2, s = -1" in f.message and "-1 + 1j" in f.message


def test_transfer_function_not_a_ratio_of_polynomials_is_a_finding():
    v = check_transfer_function(_p(MSD), "x_M", "1/(s^2 + sqrt(s) + 2)")
    assert _kinds(v) == ["pole"]


def test_second_derivative_at_zero_plus():
    # x'' (0+) = F/M = 1 for the step force on the mass at rest
    v = check_initial(_p(MSD), "x_M", "x_M''(0+) = 0")
    assert _kinds(v) == ["initial_derivative"] and v.findings[0].expected == "F/M"


def test_unreadable_laplace_ode_is_told_in_the_students_own_text():
    with pytest.raises(ExpressionError, match=r"\(M\*s\^2 \+ b\*s \+ K\)\*X\(s\) = F\(s\) \+"):
        check_ode(_p(MSD), "x_M", "(M*s^2 + b*s + K)*X(s) = F(s) +")


@pytest.mark.parametrize("args", [
    ["--output", "x_M", "--transfer-function", "__import__('os').system('ls')"],
    ["--output", "x_M", "--ode", "(M*s^2 + b*s + K)*X(s) = __import__(s)"],
    ["--output", "x_M", "--initial", "x_M(0+) = __import__('os')"],
    ["--state-equations", "v_M' = eval('1')"],
    ["--states", "v_M; __import__('os')"],
])
def test_cli_injections_are_unreadable(capsys, args):
    assert _cli(capsys, *args)[0] in (1, 2)      # refused or an unknown name, never run


def test_displacement_cannot_jump_is_said_as_such():
    # x_M is the integral of v_M, finite at 0: x_M(0+) = x_M(0-) = 0
    msg = check_initial(_p(MSD), "x_M", "x_M(0+) = 1").findings[0].message
    assert "displacement" in msg and "x_M(0+) = x_M(0-) = 0" in msg
    assert "energy-storage" not in msg


def _write(tmp_path, text):
    f = tmp_path / "p.toml"
    f.write_text(text)
    return load_problem(f)


def test_mass_on_a_velocity_source_is_no_state(tmp_path):
    # V drives M directly (v_M = V) and M2 through a damper: one independent store, M2
    p = _write(tmp_path, '[parameters]\nM = 5\nb = 2\nM2 = 1\nV = 1\n'
               '[[element]]\nkind = "velocity_source"\nname = "V"\nnodes = ["g", "1"]\n'
               'input = "step"\n'
               '[[element]]\nkind = "mass"\nname = "M"\nnodes = ["1"]\n'
               '[[element]]\nkind = "damper"\nname = "b"\nnodes = ["1", "2"]\n'
               '[[element]]\nkind = "mass"\nname = "M2"\nnodes = ["2"]\n')
    assert check_order(p, "1").correct and check_states(p, "v_M2").correct
    v = check_order(p, "2")
    assert "You counted M" in v.findings[0].message and "v_M = V" in v.findings[0].message
    v = check_states(p, "v_M, v_M2")
    assert _kinds(v) == ["dependent_state"] and "fixed by the input V" in v.findings[0].message


def test_hint_on_a_response():
    # x'' + 3 x' + 2 x = 1 from rest: x = 1/2 - exp(-t) + exp(-2 t)/2, settling at F/K = 1/2
    full = check_ode(_p(MSD), "x_M", "M x'' + b x' + K x = F")
    assert full.correct
    from symdyn.checker.ode import check_response
    v = check_response(_p(MSD), "x_M", "1 - exp(-t)")      # the final value is F/K = 1/2
    hinted = v.hinted()
    assert not hinted.correct
    assert all(f.expected is None and "1/2" not in f.message for f in hinted.findings)
