"""`symdyn check` on nonlinear problems: the ODE, the state equations, an operating point
and a linearization (issue 27, item 7).

Every expected verdict is derived by hand in the comments from the physics (never taken
from the engine): a mass on a hardening spring with a quadratic damper under a force, a
damped pendulum, a tank draining through an orifice, and masses with dry friction; each
with right answers in several forms, the typical mistakes, unreadable and hostile text.
"""

import json
import math
from pathlib import Path

import pytest

from symdyn.checker.equilibrium import check_linearization, check_operating_point
from symdyn.checker.nonlinear import (NonlinearVerdict, check_nonlinear_ode,
                                      check_nonlinear_state_equations)
from symdyn.checker.verdict import FINDING_KINDS
from symdyn.cli import main
from symdyn.errors import ExpressionError
from symdyn.model.problem import problem_from_dict

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
SEED = str(EXAMPLES / "nonlinear" / "seed_kinetic_friction.toml")


def _problem(params, elements, initial=None, outputs=(), **more):
    return problem_from_dict({"title": "t", "parameters": params, "element": elements,
                              "initial": initial or {}, "solve": {"outputs": list(outputs)},
                              **more})


#: A step force F = 2 on a mass M = 1 held by a hardening spring F_K = k x + k3 x^3 (k = 4,
#: k3 = 1) and a quadratic damper F_b = c2 v |v| (c2 = 0.3), all to ground. Newton:
#: M x'' + c2 x'|x'| + k x + k3 x^3 = F, of order 2 in x_K (states v_M and the spring's
#: deflection x_K: its force is a function of x_K, not the integral of k v). At F = 2 the
#: equilibrium is v = 0 and x^3 + 4 x - 2 = 0, x* = 0.473466 (bisection below). About it,
#: with the states in the order (v_M, x_K): A = [[-2 c2 |v*|/M, -(k + 3 k3 x*^2)/M], [1, 0]]
#: = [[0, -4.67251], [1, 0]], B = [[1/M], [0]]; eigenvalues +-2.16j: the linearization
#: cannot tell (marginal).
HARD = _problem({"M": 1, "k": 4, "k3": 1, "c2": 0.3, "F": 2},
                [{"kind": "force_source", "name": "F", "nodes": ["g", "1"], "input": "step"},
                 {"kind": "mass", "name": "M", "nodes": ["1"]},
                 {"kind": "spring", "name": "K", "nodes": ["1", "g"], "law": "k*x + k3*x**3"},
                 {"kind": "damper", "name": "b", "nodes": ["1", "g"], "law": "c2*v*abs(v)"}],
                outputs=["x_K"], operating_point={"F": 2})
#: A pendulum: J = m l^2 (m = l = 1), gravity's torque m g l sin(theta) (g = 9.81), a damper
#: B = 1/2. J theta'' + B theta' + m g l sin(theta) = 0. Equilibria theta = 0 (J s^2 + B s +
#: m g l: both roots in the left half-plane, stable) and theta = pi (J s^2 + B s - m g l: one
#: root s = (-0.5 + sqrt(0.25 + 39.24))/2 > 0, unstable). In (Omega_J, theta_K) about 0:
#: A = [[-B/J, -m g l/J], [1, 0]] = [[-0.5, -9.81], [1, 0]]; about pi the 9.81 changes sign.
PEND = _problem({"J": "m*l**2", "m": 1, "l": 1, "g": "981/100", "B": "1/2"},
                [{"kind": "inertia", "name": "J", "nodes": ["1"]},
                 {"kind": "torsional_spring", "name": "K", "nodes": ["1", "g"],
                  "law": "m*g*l*sin(theta)"},
                 {"kind": "rotational_damper", "name": "B", "nodes": ["1", "g"]}],
                {"theta_K": 1}, ["theta_K"])
#: A tank C = 1e-4 filled by a step flow Q = 0.003, drained through an orifice
#: Q_R = Cd a sqrt(2 P/rho) (Cd = 0.6, a = 0.01, rho = 1000): C P' + Cd a sqrt(2 P/rho) = Q.
#: Equilibrium P* = rho/2 (Q/(Cd a))^2 = 500 * 0.25 = 125; there dQ_R/dP = Cd a/sqrt(2 rho P*)
#: = 0.006/500, so A = -0.006/(500 C) = -0.12 (stable) and B = 1/C = 10000.
TANK = _problem({"C": 1e-4, "Cd": 0.6, "a": 0.01, "rho": 1000, "Q": 0.003},
                [{"kind": "flow_source", "name": "Q", "nodes": ["g", "1"], "input": "step"},
                 {"kind": "fluid_capacitor", "name": "C", "nodes": ["1"]},
                 {"kind": "fluid_resistor", "name": "R", "nodes": ["1", "g"],
                  "law": "Cd*a*sqrt(2*P/rho)"}],
                {"P_C": 9810}, ["P_C"], operating_point={"Q": 0.003})
#: A force F on a mass M = 5 with a damper b = 2 and dry friction F_k = 2, F_s = 3: while it
#: slides, M v' + b v + F_k sign(v) = F (the friction opposes the motion); the model
#: M v' + b v = F - F_k of a constant friction force holds only while v > 0.
FRICTION = _problem({"M": 5, "b": 2, "F": 10, "F_k": 2, "F_s": 3},
                    [{"kind": "force_source", "name": "F", "nodes": ["g", "1"]},
                     {"kind": "mass", "name": "M", "nodes": ["1"]},
                     {"kind": "damper", "name": "b", "nodes": ["1", "g"]},
                     {"kind": "dry_friction", "name": "f", "nodes": ["1", "g"],
                      "kinetic": "F_k", "static": "F_s"}], outputs=["v_M"])
#: A mass M = 1 on a (linear) spring K = 4 with dry friction F_k = 1/2, F_s = 3/5: while it
#: slides M x'' + K x + F_k sign(x') = 0 (the spring's deflection is the mass's displacement:
#: F_K = K x_M). At rest it stays wherever |F_K| <= F_s: v = 0 with F_K = 1/2 is an
#: equilibrium (the friction holds -1/2), F_K = 0.7 is not (it slides).
STICK = _problem({"M": 1, "K": 4, "F_k": 0.5, "F_s": 0.6},
                 [{"kind": "mass", "name": "M", "nodes": ["1"]},
                  {"kind": "spring", "name": "K", "nodes": ["1", "g"]},
                  {"kind": "dry_friction", "name": "f", "nodes": ["1", "g"],
                   "kinetic": "F_k", "static": "F_s"}], {"F_K": 4, "x_M": 1}, ["x_M"])


def _x_star():
    lo, hi = 0.0, 1.0               # x^3 + 4 x - 2 changes sign on [0, 1]
    for _ in range(60):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if mid ** 3 + 4 * mid - 2 < 0 else (lo, mid)
    return lo


X_STAR = _x_star()
SLOPE = 4 + 3 * X_STAR ** 2          # k + 3 k3 x*^2


def _kinds(v):
    assert isinstance(v, NonlinearVerdict)
    assert all(f.kind in FINDING_KINDS and f.message for f in v.findings)
    return [f.kind for f in v.findings]


# --- the ODE ------------------------------------------------------------------------

@pytest.mark.parametrize("problem, output, text", [
    (HARD, "x_K", "M*x'' + c2*x'*abs(x') + k*x + k3*x^3 = F"),
    (HARD, "x_K", "2*M*x'' + 2*c2*x'*abs(x') + 2*k*x + 2*k3*x^3 = 2*F"),     # a factor
    (HARD, "x_K", "x_K'' = (F - 0.3*x_K'*abs(x_K') - 4*x_K - x_K^3)/M"),     # numbers
    (HARD, "x_K", "M*d^2x/dt^2 + c2*dx/dt*abs(dx/dt) + k*x + k3*x^3 = F"),  # Leibniz
    (HARD, "x_K", "M*x'' + c2*x'*abs(x') + k*x + k3*x^3 = 2"),               # F written out
    (PEND, "theta_K", "J*theta'' + B*theta' + m*g*l*sin(theta) = 0"),
    (PEND, "theta_K", "m*l^2*theta'' + B*theta' + m*g*l*sin(theta) = 0"),    # J = m l^2
    (TANK, "P_C", "C*P_C' + Cd*a*sqrt(2*P_C/rho) = Q"),
    (STICK, "x_M", "M*x'' + K*x + F_k*sign(x') = 0"),
])
def test_right_odes(problem, output, text):
    v = check_nonlinear_ode(problem, output, text)
    assert v.correct, v.text()
    assert v.text().splitlines()[0] == "correct"


def test_dry_friction_ode_holds_while_sliding_and_says_so():
    v = check_nonlinear_ode(FRICTION, "v_M", "M*v' + b*v + F_k*sign(v) = F")
    assert v.correct and len(v.notes) == 1
    assert "while f slides" in v.notes[0] and "sticks" in v.notes[0]
    assert v.text().splitlines()[1].startswith("note: ")
    # the constant friction force: right only while v > 0, so its sign is wrong at times
    v = check_nonlinear_ode(FRICTION, "v_M", "M*v' + b*v = F - F_k")
    assert _kinds(v) == ["sign"] and "F_k*sign(v_M)" in v.findings[0].message
    assert "for some of the motion" in v.findings[0].message


def test_wrong_sign_missing_term_and_swapped_coefficients():
    v = check_nonlinear_ode(HARD, "x_K", "M*x'' + c2*x'*abs(x') - k*x + k3*x^3 = F")
    assert _kinds(v) == ["sign"] and v.findings[0].expected == "k*x_K"
    # k3 is not written: its value 1 is put in, and the formula said too
    v = check_nonlinear_ode(HARD, "x_K", "M*x'' + c2*x'*abs(x') + k*x = F")
    assert _kinds(v) == ["missing_term"]
    assert "x_K**3, that is k3*x_K**3" in v.findings[0].message
    v = check_nonlinear_ode(HARD, "x_K", "M*x'' + k*x'*abs(x') + c2*x + k3*x^3 = F")
    assert sorted(_kinds(v)) == ["coefficient", "coefficient"]
    v = check_nonlinear_ode(PEND, "theta_K", "J*theta'' + B*theta' + m*g*l*theta = 0")
    assert sorted(_kinds(v)) == ["extra_term", "missing_term"]
    assert "sin(theta_K)" in v.findings[[f.kind for f in v.findings].index("missing_term")].message
    v = check_nonlinear_ode(TANK, "P_C", "C*P_C' - Cd*a*sqrt(2*P_C/rho) = Q")
    assert _kinds(v) == ["sign"]


def test_a_square_for_v_abs_v_is_wrong_when_moving_back():
    # c2 x'^2 = c2 x'|x'| only while x' > 0: the damper then pushes the wrong way
    v = check_nonlinear_ode(HARD, "x_K", "M*x'' + c2*x'^2 + k*x + k3*x^3 = F")
    assert _kinds(v) == ["sign"] and "abs(x_K')" in v.findings[0].expected


def test_order_differentiated_and_wrong_output():
    v = check_nonlinear_ode(HARD, "x_K", "M*x' + c2*x*abs(x) + k*x = F")
    assert _kinds(v) == ["order"] and (v.findings[0].expected, v.findings[0].given) == ("2", "1")
    # d/dt of the right ODE holds too, but is of order 3: the lowest order is the answer
    v = check_nonlinear_ode(HARD, "x_K", "M*x''' + 2*c2*abs(x')*x'' + k*x' + 3*k3*x^2*x' = F'")
    assert _kinds(v) == ["order"] and "holds" in v.findings[0].message
    v = check_nonlinear_ode(PEND, "Omega_J", "J*theta_K'' + B*theta_K' + m*g*l*sin(theta_K) = 0")
    assert _kinds(v) == ["wrong_output"] and "right ODE for theta_K" in v.findings[0].message


def test_the_displacement_a_source_and_a_factor_that_is_no_constant():
    # the mass moves with the spring's deflection (both from ground): x_M = x_K; F_F is F
    assert check_nonlinear_ode(HARD, "x_M", "M*x'' + c2*x'*abs(x') + k*x + k3*x^3 = F").correct
    assert check_nonlinear_ode(HARD, "x_K", "M*x'' + c2*x'*abs(x') + k*x + k3*x^3 = F_F").correct
    # x_K times the right ODE holds along every motion, but only as the right one times x_K
    v = check_nonlinear_ode(HARD, "x_K", "x_K*(M*x'' + c2*x'*abs(x') + k*x + k3*x^3 - F) = 0")
    assert _kinds(v) == ["coefficient"] and "not a nonzero constant" in v.findings[0].message
    # far past the order the states allow: an order finding (no tenth Lie derivative)
    v = check_nonlinear_ode(PEND, "theta_K", "theta" + "'" * 10 + " = 0")
    assert _kinds(v) == ["order"] and v.findings[0].expected == "2"


def test_a_linear_problems_operating_point_and_linearization():
    # examples/ps3/example2: M = 1, b = 3, K = 2 and a step F (0 before it): at rest v = 0
    # and F_K = 0; in (v_M, F_K) A = [[-b/M, -1/M], [K, 0]], poles -1 and -2: stable
    from symdyn.model.problem import load_problem
    msd = load_problem(EXAMPLES / "ps3" / "example2_spring_mass_damper.toml")
    assert check_operating_point(msd, "v_M = 0, F_K = 0, stable").correct
    assert check_linearization(msd, "A = [[-3, -1], [2, 0]]; B = [[1], [0]]").correct


def test_right_with_the_numbers_wrong_in_the_symbols():
    # M = 1: 4*M*x has the value of k*x, but not its formula
    v = check_nonlinear_ode(HARD, "x_K", "M*x'' + c2*x'*abs(x') + 4*M*x + k3*x^3 = F")
    assert _kinds(v) == ["symbolic"] and v.findings[0].expected == "4*x_K"
    assert "that is k*x_K" in v.findings[0].message


def test_a_nonlinear_springs_force_is_to_eliminate_in_the_ode():
    v = check_nonlinear_ode(HARD, "x_K", "M*x'' + c2*x'*abs(x') + F_K = F")
    assert _kinds(v) == ["extra_term"] and "F_K = k*x_K + k3*x_K**3" in v.findings[0].message


# --- the state equations ----------------------------------------------------------------

def test_state_equations_right_and_wrong():
    good = "x_K' = v_M; v_M' = (F - k*x_K - k3*x_K**3 - c2*v_M*abs(v_M))/M"
    assert check_nonlinear_state_equations(HARD, good).correct
    assert check_nonlinear_state_equations(HARD, "M*v_M' = F - 4*x_K - x_K^3 - 0.3*v_M*abs(v_M)"
                                           "\nx_K' = v_M").correct
    v = check_nonlinear_state_equations(HARD, good.replace("- k3", "+ k3"))
    assert _kinds(v) == ["sign"] and v.findings[0].expected == "-k3*x_K**3/M"
    v = check_nonlinear_state_equations(HARD, "x_K' = v_M; v_M' = (F - k*x_K)/M")
    assert _kinds(v) == ["missing_term", "missing_term"]      # -k3 x^3/M and -c2 v|v|/M
    assert {f.term for f in v.findings} == {"x_K**3", "v_M*abs(v_M)"}
    v = check_nonlinear_state_equations(PEND, "theta_K' = Omega_J; "
                                              "Omega_J' = -(B*Omega_J + m*g*l*sin(theta_K))/J")
    assert v.correct
    v = check_nonlinear_state_equations(FRICTION, "v_M' = (F - b*v_M - F_k*sign(v_M))/M")
    assert v.correct and "slides" in v.notes[0]


def test_the_force_of_a_nonlinear_spring_is_not_its_state():
    v = check_nonlinear_state_equations(HARD, "F_K' = k*v_M; v_M' = (F - F_K - c2*v_M*abs(v_M))/M")
    assert _kinds(v) == ["not_storage", "missing_equation"]
    assert "its state is its deflection x_K" in v.findings[0].message
    v = check_nonlinear_state_equations(HARD, "x_K' = v_M")
    assert _kinds(v) == ["missing_equation"] and v.findings[0].term == "v_M"


# --- operating points -----------------------------------------------------------------

def test_the_hardening_springs_equilibrium():
    v = check_operating_point(HARD, "x_K = 0.4735, v_M = 0")
    assert v.correct and "only equilibrium at F = 2" in v.notes[0]
    v = check_operating_point(HARD, "x_K = 0.4735, v_M = 0, marginal")
    assert v.correct
    v = check_operating_point(HARD, "x_K = 0.4735, v_M = 0, stable")   # cannot tell: a note
    assert v.correct and "not judged" in v.notes[-1]
    v = check_operating_point(HARD, "x_K = 1/2, v_M = 0")
    assert _kinds(v) == ["value"]
    # the rate there: v' = (F - k x - k3 x^3)/M = 2 - 2 - 1/8
    assert "v_M' = -0.125" in v.findings[0].message
    assert f"x_K = {X_STAR:.6g}" in v.findings[0].expected
    v = check_operating_point(HARD, "x_K = 0.4735")
    assert _kinds(v) == ["missing_state"]
    v = check_operating_point(HARD, "F_K = 2, v_M = 0")
    assert _kinds(v) == ["not_storage", "missing_state"]


def test_the_pendulums_two_equilibria_and_their_stability():
    assert check_operating_point(PEND, "theta_K = 0, Omega_J = 0, stable").correct
    v = check_operating_point(PEND, "theta_K = pi, Omega_J = 0, stable")
    assert _kinds(v) == ["pole"] and v.findings[0].expected == "unstable"
    # -pi is the same equilibrium, one period away
    assert check_operating_point(PEND, "theta_K = -pi, Omega_J = 0, unstable").correct
    assert _kinds(check_operating_point(PEND, "theta_K = pi, Omega_J = 0.1")) == ["value"]


def test_the_tank_and_friction_at_rest():
    assert check_operating_point(TANK, "P_C = 125, stable").correct
    v = check_operating_point(TANK, "P_C = 100")
    assert _kinds(v) == ["value"] and "P_C = 125" in v.findings[0].expected
    v = check_operating_point(STICK, "v_M = 0, F_K = 0.5")       # friction holds -1/2
    assert v.correct and "sticks" in v.notes[0]
    v = check_operating_point(STICK, "v_M = 0, F_K = 0.7")       # more than F_s = 0.6
    assert _kinds(v) == ["value"] and "slides" in v.findings[0].message


# --- linearizations ------------------------------------------------------------------

def test_the_hardening_springs_linearization_in_every_form():
    a = f"{-SLOPE:.3f}"
    for text in (f"A = [[0, {a}], [1, 0]]; B = [[1], [0]]",
                 f"x = [x_K, v_M]; A = [[0, 1], [{a}, 0]]; B = [[0], [1]]",
                 f"dx_K' = dv_M; dv_M' = {a}*dx_K + dF",
                 f"A = [0, {a}; 1, 0]"):
        v = check_linearization(HARD, text)
        assert v.correct, (text, v.text())
    v = check_linearization(HARD, f"A = [[0, 1], [{a}, -0.0]]")     # found in the order x_K, v_M
    assert v.correct and any("x_K, v_M" in n for n in v.notes)


def test_wrong_linearizations_say_which_entry():
    v = check_linearization(HARD, "x = [x_K, v_M]; A = [[0, 1], [-4, 0]]; B = [[0], [-1]]")
    assert _kinds(v) == ["coefficient", "sign"]
    assert "row v_M', column x_K" in v.findings[0].message
    assert float(v.findings[0].expected) == pytest.approx(-SLOPE, rel=1e-5)
    v = check_linearization(HARD, f"dx_K' = dv_M; dv_M' = {-SLOPE:.3f}*dx_K")
    assert _kinds(v) == ["missing_term"] and "dF" in v.findings[0].message
    v = check_linearization(HARD, "A = [[0, 1, 0], [-4.67, 0, 1]]")
    assert _kinds(v) == ["order"]
    v = check_linearization(PEND, "A = [[-0.5, 9.81], [1, 0]]")       # about theta = pi
    assert _kinds(v) == ["value"] and "theta_K = 3.14159" in v.findings[0].message
    assert check_linearization(PEND, "at theta_K = pi, Omega_J = 0; "
                                     "A = [[-0.5, 9.81], [1, 0]]").correct
    assert check_linearization(TANK, "A = [[-0.12]]; B = [[10000]]").correct
    assert check_linearization(TANK, "dP_C' = -0.12*dP_C + dQ/C").correct
    v = check_linearization(FRICTION, "A = [[-0.4]]")
    assert _kinds(v) == ["coefficient"] and "no linearization" in v.findings[0].message


# --- the command line: exit codes, JSON, unreadable and hostile text ----------------

def _cli(capsys, *args, problem=SEED):
    code = main(["check", problem, *args])
    return code, capsys.readouterr()


def test_cli_on_the_seed_friction_example(capsys):
    code, out = _cli(capsys, "--output", "v_M", "--ode", "M*v_M' + b*v_M + F_k*sign(v_M) = 0")
    assert code == 0 and out.out.startswith("correct\nnote: ")
    code, out = _cli(capsys, "--output", "v_M", "--ode", "M*v_M' + b*v_M + F_k = 0")
    assert code == 1 and "[sign]" in out.out
    code, out = _cli(capsys, "--state-equations", "v_M' = -(b*v_M + F_k*sign(v_M))/M",
                     "--format", "json")
    data = json.loads(out.out)
    assert code == 0 and data["correct"] and data["checked"] == "state_equations"
    assert data["notes"]
    code, out = _cli(capsys, "--operating-point", "v_M = 0")
    assert code == 0
    code, out = _cli(capsys, "--linearization", "A = [[-0.4]]", "--hint")
    assert code == 1 and "no linearization" in out.out
    code, out = _cli(capsys, "--output", "v_M", "--response", "3*exp(-t)")
    assert code == 2 and "not checked for a nonlinear problem" in out.err


@pytest.mark.parametrize("args", [
    ["--output", "v_M", "--ode", "M*v_M' + = 0"],
    ["--operating-point", "v_M 0"],
    ["--operating-point", "v_M = q"],
    ["--linearization", "A = [[0, 1], [2]]"],
    ["--linearization", "A = [[1]]; dv_M' = dv_M"],
    ["--state-equations", "v_M' = (b*v_M"],
])
def test_cli_unreadable_answers_exit_2(capsys, args):
    code, out = _cli(capsys, *args)
    assert code == 2 and out.err.startswith("symdyn: ")


@pytest.mark.parametrize("kind, text", [
    ("--ode", "__import__('os').system('touch {m}')"),
    ("--state-equations", "v_M' = eval(\"open('{m}', 'w')\")"),
    ("--operating-point", "v_M = __import__('os').system('touch {m}')"),
    ("--linearization", "A = [[exec('open(\"{m}\", \"w\")')]]"),
    ("--linearization", "dv_M' = getattr(dv_M, '__class__')"),
])
def test_cli_hostile_text_is_never_run(capsys, tmp_path, kind, text):
    marker = tmp_path / "ran"
    args = ["--output", "v_M"] * (kind == "--ode") + [kind, text.format(m=marker)]
    code, out = _cli(capsys, *args)
    assert code in (1, 2) and not marker.exists()


def test_the_hint_hides_the_right_form():
    v = check_nonlinear_ode(HARD, "x_K", "M*x'' + c2*x'*abs(x') - k*x + k3*x^3 = F").hinted()
    assert isinstance(v, NonlinearVerdict) and v.findings[0].expected is None
    assert "wrong sign" in v.findings[0].message and "k*x_K." not in v.findings[0].message


def test_unreadable_text_raises_with_where():
    with pytest.raises(ExpressionError, match="operating point"):
        check_operating_point(HARD, "x_K == 1")
    with pytest.raises(ExpressionError, match="rows"):
        check_linearization(HARD, "A = [[1, 2], [3]]")
    assert math.isclose(X_STAR ** 3 + 4 * X_STAR, 2)
