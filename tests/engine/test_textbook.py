"""Textbook problems with answers derived by hand (never by running the engine).

Conventions (../shared/DESIGN.md): an element on [a, b] has its through variable
positive from a to b and its across variable v_a - v_b; a through source on
[g, 1] drives into node 1; an across source on [g, 1] holds v_1 - v_g; a
one-node storage element goes to ground.  ODE lists are ascending:
lhs[k] multiplies d^k y/dt^k, rhs[S][k] multiplies d^k u_S/dt^k, and the
comparison is up to a nonzero common factor, symbols matched by name.

Sources: Problem Set 3 (ME 352, 2001, "Linear Graphs and Mechanical Systems")
and the chapter "A Generalized Approach to Modeling" (Examples 1-6; Examples 4
and 5 follow Nise, Control Systems Engineering, Examples 2.17 and 2.18).
"""

from __future__ import annotations

import cmath
import math

import pytest
import sympy as sp

import symdyn
from symdyn.errors import IllPosedError

try:
    from conftest import (EXAMPLES, assert_ode, assert_response, char_poly_equal, coeffs,
                          expr_equal, ode_equal, parse, solved, value_at)
except ImportError:  # tests imported as a package
    from .conftest import (EXAMPLES, assert_ode, assert_response, char_poly_equal, coeffs,  # type: ignore
                           expr_equal, ode_equal, parse, solved, value_at)

exp, sin, cos, sqrt = math.exp, math.sin, math.cos, math.sqrt
TIMES = (1e-9, 0.05, 0.3, 1.0, 2.5, 6.0)   # 1e-9 stands for t = 0+
ZERO_PLUS = 1e-9


# ---------------------------------------------------------------------------
# The cases: (file, output, ODE lhs, ODE rhs, response for t > 0 with the file's
# values (None when the file is symbolic), value at 0+ (None: not asserted)).
# ---------------------------------------------------------------------------

CASES = [
    # --- PS3 Problem 1: F -> node 1; M (1-g), b (1-g).  b=2, M=5, F=10.
    # elemental: F_M = M v_M',  F_b = b v_b;  compatibility: v_b = v_M = v_1;
    # continuity at 1: F = F_M + F_b   =>   M v_M' + b v_M = F.
    # step, rest: v_M = (F/b)(1 - e^{-b t/M}) = 5 - 5 e^{-2t/5};  v_M(0+) = 0 (mass velocity is a state).
    ("ps3/problem1.toml", "v_M", ["b", "M"], {"F": ["1"]},
     lambda t: 5 - 5 * exp(-2 * t / 5), 0),

    # --- PS3 Problem 2: V holds v_1; damper b (1-2); spring K (2-g).  b=2, K=4, V=10.
    # elemental: F_b = b (V - v_2),  F_K' = K v_K,  v_K = v_2;  continuity at 2: F_b = F_K.
    # => F_K = b (V - v_K)  and  F_K' = K v_K  =>  b F_K' + K F_K = K b V.
    # F_K = b V (1 - e^{-K t/b}) = 20 (1 - e^{-2t});  F_K(0+) = 0 (spring force is a state).
    ("ps3/problem2.toml", "F_K", ["K", "b"], {"V": ["K*b"]},
     lambda t: 20 * (1 - exp(-2 * t)), 0),
    # v_K = F_K'/K  =>  b v_K' + K v_K = b V'.  v_K = V e^{-K t/b} = 10 e^{-2t}.
    # v_K jumps 0 -> V at 0+: the spring force cannot jump, so the damper carries no force
    # and the whole step velocity appears across the spring.
    ("ps3/problem2.toml", "v_K", ["K", "b"], {"V": ["0", "b"]},
     lambda t: 10 * exp(-2 * t), 10),

    # --- PS3 Problem 3: Omega holds Omega_1; b1 (1-2); J (2-g); b2 (2-g).  b1=1, b2=2, J=4, Omega=10.
    # elemental: T_b1 = b1 (Omega - Omega_J), T_J = J Omega_J', T_b2 = b2 Omega_J;
    # continuity at 2: T_b1 = T_J + T_b2   =>   J Omega_J' + (b1 + b2) Omega_J = b1 Omega.
    # Omega_J = b1 Omega/(b1+b2) (1 - e^{-(b1+b2) t/J}) = (10/3)(1 - e^{-3t/4}).
    ("ps3/problem3.toml", "Omega_J", ["b1 + b2", "J"], {"Omega": ["b1"]},
     lambda t: 10 / 3 * (1 - exp(-3 * t / 4)), 0),
    # Omega_J = Omega - T_b1/b1 substituted: J T_b1' + (b1+b2) T_b1 = b1 b2 Omega + b1 J Omega'.
    # T_b1 = b1 (Omega - Omega_J) = 20/3 + (10/3) e^{-3t/4};  T_b1(0+) = b1 Omega = 10 (jump),
    # T_b1(inf) = b1 b2 Omega/(b1+b2) = 20/3.
    ("ps3/problem3.toml", "T_b1", ["b1 + b2", "J"], {"Omega": ["b1*b2", "b1*J"]},
     lambda t: 20 / 3 + 10 / 3 * exp(-3 * t / 4), 10),

    # --- PS3 Problem 4 (topology chosen, see the file): F -> bar node 1; b1 (1-g);
    # K (1-2); b2 (2-g).  b1=1, b2=2, K=3, F=10.
    # elemental: F_b1 = b1 v_1, F_K' = K (v_1 - v_2), F_b2 = b2 v_2;
    # continuity: node 1: F = F_b1 + F_K; node 2: F_K = F_b2.
    # => F_K' = K[(F - F_K)/b1 - F_K/b2]  =>  b1 b2 F_K' + K (b1 + b2) F_K = K b2 F.
    # tau = b1 b2/(K(b1+b2)) = 2/9; F_K = b2 F/(b1+b2) (1 - e^{-t/tau}) = (20/3)(1 - e^{-9t/2}).
    ("ps3/problem4.toml", "F_K", ["K*(b1 + b2)", "b1*b2"], {"F": ["K*b2"]},
     lambda t: 20 / 3 * (1 - exp(-9 * t / 2)), 0),
    # F_b1 = F - F_K:  b1 b2 F_b1' + K (b1+b2) F_b1 = b1 b2 F' + K b1 F.
    # F_b1 = 10/3 + (20/3) e^{-9t/2};  F_b1(0+) = F = 10 (spring force still 0, so b1 takes it all).
    ("ps3/problem4.toml", "F_b1", ["K*(b1 + b2)", "b1*b2"], {"F": ["K*b1", "b1*b2"]},
     lambda t: 10 / 3 + 20 / 3 * exp(-9 * t / 2), 10),

    # --- PS3 Example 1 (symbolic): F -> node 1; M (1-g); K (1-g).
    # continuity: F = M v' + F_K; spring: F_K' = K v  =>  M v'' + K v = F';  M x'' + K x = F.
    ("ps3/example1_spring_mass.toml", "v_M", ["K", "0", "M"], {"F": ["0", "1"]}, None, None),
    ("ps3/example1_spring_mass.toml", "x_M", ["K", "0", "M"], {"F": ["1"]}, None, None),

    # --- PS3 Example 2: F -> node 1; M, K, b all (1-g).  M=1, b=3, K=2, F=1.
    # M x'' + b x' + K x = F;  s^2 + 3 s + 2 = (s+1)(s+2);
    # x = 1/2 - e^{-t} + e^{-2t}/2  (x(0)=0, x'(0)=0);  v = e^{-t} - e^{-2t}.
    ("ps3/example2_spring_mass_damper.toml", "x_M", ["K", "b", "M"], {"F": ["1"]},
     lambda t: 0.5 - exp(-t) + 0.5 * exp(-2 * t), 0),
    ("ps3/example2_spring_mass_damper.toml", "v_M", ["K", "b", "M"], {"F": ["0", "1"]},
     lambda t: exp(-t) - exp(-2 * t), 0),

    # --- Chapter Example 1, shock absorber: m x'' + b x' + k x = f.  m=1, b=2, k=5, f=1.
    # poles -1 +/- 2j:  x = (1/5)[1 - e^{-t}(cos 2t + (1/2) sin 2t)]   (x' = (1/2) e^{-t} sin 2t).
    ("mechanical/shock_absorber.toml", "x_m", ["k", "b", "m"], {"f": ["1"]},
     lambda t: 0.2 * (1 - exp(-t) * (cos(2 * t) + 0.5 * sin(2 * t))), 0),

    # --- Chapter Example 6: M y'' + b y' + k y = r,  G(s) = 1/(M s^2 + b s + k) (published).
    ("mechanical/mass_spring_damper_tf.toml", "x_M", ["k", "b", "M"], {"r": ["1"]}, None, None),

    # --- Series RLC: E holds v_1; R (1-2); L (2-3); C (3-g).  R=3, L=1, C=1/2, E=1.
    # KVL: E = R i + L i' + v_C,  i = C v_C'   =>   L C v_C'' + R C v_C' + v_C = E.
    # v_C'' + 3 v_C' + 2 v_C = 2  =>  v_C = 1 - 2 e^{-t} + e^{-2t}.
    ("domains/rlc_series.toml", "v_C", ["1", "R*C", "L*C"], {"E": ["1"]},
     lambda t: 1 - 2 * exp(-t) + exp(-2 * t), 0),
    # differentiate KVL:  L C i'' + R C i' + i = C E';  i_L = C v_C' = e^{-t} - e^{-2t}
    # (i_L(0+) = 0, i_L'(0+) = E/L = 1).
    ("domains/rlc_series.toml", "i_L", ["1", "R*C", "L*C"], {"E": ["0", "C"]},
     lambda t: exp(-t) - exp(-2 * t), 0),

    # --- Current source into R || C: Is -> node 1; R (1-g); C (1-g).  R=2, C=1/2, Is=3.
    # KCL: Is = v/R + C v'  =>  R C v_C' + v_C = R Is;  v_C = 6 (1 - e^{-t}).
    ("domains/rc_parallel.toml", "v_C", ["1", "R*C"], {"Is": ["R"]},
     lambda t: 6 * (1 - exp(-t)), 0),
    # i_C = C v_C':  R C i_C' + i_C = R C Is';  i_C = Is e^{-t/RC} = 3 e^{-t};  i_C(0+) = Is = 3.
    ("domains/rc_parallel.toml", "i_C", ["1", "R*C"], {"Is": ["0", "R*C"]},
     lambda t: 3 * exp(-t), 3),

    # --- Tank: Qin -> node 1; fluid capacitor C (1-g); valve R (1-g).  C=2, R=3, Qin=1.
    # Qin = C P' + P/R  =>  R C P_C' + P_C = R Qin;  P_C = 3 (1 - e^{-t/6}).
    ("domains/fluid_tank.toml", "P_C", ["1", "R*C"], {"Qin": ["R"]},
     lambda t: 3 * (1 - exp(-t / 6)), 0),
    # Q_R = P_C/R:  R C Q_R' + Q_R = Qin;  Q_R = 1 - e^{-t/6}.
    ("domains/fluid_tank.toml", "Q_R", ["1", "R*C"], {"Qin": ["1"]},
     lambda t: 1 - exp(-t / 6), 0),

    # --- Pipe inertance and valve: Ps holds P_1; inertor I (1-2); resistor R (2-g).
    # I=2, R=4, Ps=8.  Ps = I Q' + R Q  =>  I Q_I' + R Q_I = Ps;  Q_I = (Ps/R)(1 - e^{-R t/I}) = 2 (1 - e^{-2t}).
    ("domains/fluid_inertor.toml", "Q_I", ["R", "I"], {"Ps": ["1"]},
     lambda t: 2 * (1 - exp(-2 * t)), 0),
    # P_R = R Q_I:  I P_R' + R P_R = R Ps;  P_R = 8 (1 - e^{-2t}).
    ("domains/fluid_inertor.toml", "P_R", ["R", "I"], {"Ps": ["R"]},
     lambda t: 8 * (1 - exp(-2 * t)), 0),

    # --- Wall: Ts holds T_1; thermal resistor R (1-2); capacitor C (2-g).  R=1/2, C=4, Ts=20.
    # q_R = (Ts - T_C)/R = C T_C'  =>  R C T_C' + T_C = Ts;  T_C = 20 (1 - e^{-t/2}).
    ("domains/thermal_wall.toml", "T_C", ["1", "R*C"], {"Ts": ["1"]},
     lambda t: 20 * (1 - exp(-t / 2)), 0),
    # q_R = C T_C':  R C q_R' + q_R = C Ts';  q_R = (Ts/R) e^{-t/RC} = 40 e^{-t/2};  q_R(0+) = 40 (jump).
    ("domains/thermal_wall.toml", "q_R", ["1", "R*C"], {"Ts": ["0", "C"]},
     lambda t: 40 * exp(-t / 2), 40),

    # --- Heater: qin -> node 1; C (1-g); R (1-g).  C=10, R=1/5, qin=50, T_C(0-) = 4.
    # qin = C T' + T/R  =>  R C T_C' + T_C = R qin;  T_C = 10 + (4 - 10) e^{-t/2} = 10 - 6 e^{-t/2}.
    ("domains/thermal_heater.toml", "T_C", ["1", "R*C"], {"qin": ["R"]},
     lambda t: 10 - 6 * exp(-t / 2), 4),

    # --- Two masses on one node (dependent A-types): F -> 1; M1, M2, b all (1-g).
    # M1=1, M2=3, b=2, F=8.  F = M1 v' + M2 v' + b v  =>  (M1+M2) v' + b v = F (first order);
    # v = (F/b)(1 - e^{-b t/(M1+M2)}) = 4 (1 - e^{-t/2}).
    ("mechanical/dependent_two_masses.toml", "v_M1", ["b", "M1 + M2"], {"F": ["1"]},
     lambda t: 4 * (1 - exp(-t / 2)), 0),
    # F_M1 = M1 v':  (M1+M2) F_M1' + b F_M1 = M1 F';  F_M1 = M1 F/(M1+M2) e^{-t/2} = 2 e^{-t/2};
    # F_M1(0+) = 2: the step force splits between the masses in proportion to their mass.
    ("mechanical/dependent_two_masses.toml", "F_M1", ["b", "M1 + M2"], {"F": ["0", "M1"]},
     lambda t: 2 * exp(-t / 2), 2),

    # --- Springs in series (dependent T-types): V holds v_1; K1 (1-2); K2 (2-3); b (3-g).
    # K1=2, K2=6, b=3, V=1.  Node 2: F_K1 = F_K2 = F.  V - v_3 = F'/K1 + F'/K2 = F'/keq, v_3 = F/b
    # => b (K1+K2) F' + K1 K2 F = b K1 K2 V;  keq = 3/2, tau = b/keq = 2;  F = b V (1 - e^{-t/2}).
    ("mechanical/dependent_series_springs.toml", "F_K1", ["K1*K2", "b*(K1 + K2)"], {"V": ["b*K1*K2"]},
     lambda t: 3 * (1 - exp(-t / 2)), 0),
    # v_K2 = F'/K2:  b (K1+K2) v_K2' + K1 K2 v_K2 = b K1 V';  v_K2 = K1 V/(K1+K2) e^{-t/2} = e^{-t/2}/4;
    # v_K2(0+) = 1/4: at 0+ the damper is still (F = 0) and V divides between the springs as 1/K.
    ("mechanical/dependent_series_springs.toml", "v_K2", ["K1*K2", "b*(K1 + K2)"], {"V": ["0", "b*K1"]},
     lambda t: 0.25 * exp(-t / 2), 0.25),
]

_IDS = [f"{f.removesuffix('.toml')}:{o}" for f, o, *_ in CASES]


@pytest.mark.parametrize("file,output,lhs,rhs,response,zero_plus", CASES, ids=_IDS)
def test_io_ode(file, output, lhs, rhs, response, zero_plus):
    assert_ode(solved(file).output(output).ode, lhs, rhs)


_SOLVABLE = [c for c in CASES if c[4] is not None]


@pytest.mark.parametrize("file,output,lhs,rhs,response,zero_plus", _SOLVABLE,
                         ids=[f"{f.removesuffix('.toml')}:{o}" for f, o, *_ in _SOLVABLE])
def test_response(file, output, lhs, rhs, response, zero_plus):
    out = solved(file).output(output)
    assert_response(out.response, response, TIMES)
    if zero_plus is not None:  # the 0+ value, jumps included
        assert abs(value_at(out.response, ZERO_PLUS) - zero_plus) < 1e-6


# ---------------------------------------------------------------------------
# Symbolic responses (response_symbolic keeps the parameter symbols): checked
# at values different from the file's, to make sure they really are symbolic.
# ---------------------------------------------------------------------------

SYMBOLIC = [
    # P1: v_M = (F/b)(1 - e^{-b t/M})
    ("ps3/problem1.toml", "v_M", {"M": 3, "b": 7, "F": 2},
     lambda t: 2 / 7 * (1 - exp(-7 * t / 3))),
    # P2: F_K = b V (1 - e^{-K t/b}),  v_K = V e^{-K t/b}
    ("ps3/problem2.toml", "F_K", {"b": 3, "K": 5, "V": 2}, lambda t: 6 * (1 - exp(-5 * t / 3))),
    ("ps3/problem2.toml", "v_K", {"b": 3, "K": 5, "V": 2}, lambda t: 2 * exp(-5 * t / 3)),
    # P3: Omega_J = b1 W/(b1+b2)(1 - e^{-(b1+b2)t/J}),  T_b1 = b1 W - b1 Omega_J
    ("ps3/problem3.toml", "Omega_J", {"b1": 2, "b2": 3, "J": 5, "Omega": 7},
     lambda t: 14 / 5 * (1 - exp(-t))),
    ("ps3/problem3.toml", "T_b1", {"b1": 2, "b2": 3, "J": 5, "Omega": 7},
     lambda t: 14 - 28 / 5 * (1 - exp(-t))),
    # P4: F_K = b2 F/(b1+b2)(1 - e^{-t/tau}), tau = b1 b2/(K (b1+b2));  F_b1 = F - F_K
    ("ps3/problem4.toml", "F_K", {"b1": 3, "b2": 1, "K": 2, "F": 4},
     lambda t: 1 * (1 - exp(-t * 8 / 3))),
    ("ps3/problem4.toml", "F_b1", {"b1": 3, "b2": 1, "K": 2, "F": 4},
     lambda t: 4 - (1 - exp(-t * 8 / 3))),
    # Example 1 (no values in the file): omega = sqrt(K/M);
    # x_M = (F/K)(1 - cos(omega t)),  v_M = F/sqrt(K M) sin(omega t).  F=3, M=2, K=8 -> omega = 2.
    ("ps3/example1_spring_mass.toml", "x_M", {"F": 3, "M": 2, "K": 8},
     lambda t: 3 / 8 * (1 - cos(2 * t))),
    ("ps3/example1_spring_mass.toml", "v_M", {"F": 3, "M": 2, "K": 8},
     lambda t: 3 / 4 * sin(2 * t)),
    # heater with T_C(0-) = 4: T_C = R qin + (4 - R qin) e^{-t/(R C)}
    ("domains/thermal_heater.toml", "T_C", {"R": 2, "C": 3, "qin": 1},
     lambda t: 2 + 2 * exp(-t / 6)),
]


@pytest.mark.parametrize("file,output,values,expected", SYMBOLIC,
                         ids=[f"{f.removesuffix('.toml')}:{o}" for f, o, *_ in SYMBOLIC])
def test_symbolic_response(file, output, values, expected):
    out = solved(file).output(output)
    assert out.response_symbolic is not None, "a closed form exists for this problem"
    assert_response(out.response_symbolic, expected, TIMES[1:], values=values)


def test_symbolic_problems_have_no_numeric_response():
    # DESIGN: `response` is null when parameter values are missing.
    for file, output in [("ps3/example1_spring_mass.toml", "x_M"),
                         ("mechanical/mass_spring_damper_tf.toml", "x_M"),
                         ("mechanical/nise_2dof.toml", "x_M2"), ("mechanical/three_dof.toml", "v_M1")]:
        assert solved(file).output(output).response is None, (file, output)


def test_impulse_response_symbolic_mass_spring_damper():
    # Example 6 with an impulse of strength r: X(s) = r/(M s^2 + b s + k), so
    # x_M = r (e^{p1 t} - e^{p2 t}) / (M (p1 - p2)),  p1,2 = (-b +/- sqrt(b^2 - 4 M k))/(2 M).
    # x_M(0+) = 0 (position continuous), x_M'(0+) = r/M (the impulse makes the velocity jump).
    # Valid in every damping regime; checked underdamped and overdamped.
    out = solved("mechanical/mass_spring_damper_tf.toml").output("x_M")
    assert out.response_symbolic is not None, "the symbolic impulse response is missing"

    def expected(M, b, k, r):
        d = cmath.sqrt(b * b - 4 * M * k)
        p1, p2 = (-b + d) / (2 * M), (-b - d) / (2 * M)
        return lambda t: r * (cmath.exp(p1 * t) - cmath.exp(p2 * t)) / (M * (p1 - p2))

    for vals in ({"M": 1, "b": 2, "k": 5, "r": 3},     # -1 +/- 2j: x = (3/2) e^{-t} sin 2t
                 {"M": 1, "b": 3, "k": 2, "r": 3}):    # -1, -2:    x = 3 (e^{-t} - e^{-2t})
        assert_response(out.response_symbolic, expected(**vals), TIMES[1:], values=vals)


# ---------------------------------------------------------------------------
# Order and state variables (normal tree: across of tree A-types, through of
# link T-types).  Dependent storage lowers the order.
# ---------------------------------------------------------------------------

ORDERS = [
    ("ps3/problem1.toml", 1, [{"v_M"}]),
    ("ps3/problem2.toml", 1, [{"F_K"}]),
    ("ps3/problem3.toml", 1, [{"Omega_J"}]),
    ("ps3/problem4.toml", 1, [{"F_K"}]),
    ("ps3/example1_spring_mass.toml", 2, [{"v_M", "F_K"}]),
    ("ps3/example2_spring_mass_damper.toml", 2, [{"v_M", "F_K"}]),
    ("mechanical/shock_absorber.toml", 2, [{"v_m", "F_k"}]),
    ("mechanical/mass_spring_damper_tf.toml", 2, [{"v_M", "F_k"}]),
    ("mechanical/quarter_car.toml", 4, [{"v_m1", "v_m2", "F_k1", "F_k2"}]),
    # Nise 2.17: tree = {M1, M2}; links K1, K2, K3 are all independent T-types (they form a loop
    # through ground, not a cut set), so the linear-graph order is 5 although the IO ODE of x_M2 is
    # 4th order: F_K1/K1 - F_K2/K2 - F_K3/K3 is constant (a mode at s = 0 the force cannot excite).
    ("mechanical/nise_2dof.toml", 5, [{"v_M1", "v_M2", "F_K1", "F_K2", "F_K3"}]),
    ("mechanical/three_dof.toml", 5, [{"v_M1", "v_M2", "v_M3", "F_K1", "F_K2"}]),
    ("domains/rlc_series.toml", 2, [{"v_C", "i_L"}]),
    ("domains/rc_parallel.toml", 1, [{"v_C"}]),
    ("domains/fluid_tank.toml", 1, [{"P_C"}]),
    ("domains/fluid_inertor.toml", 1, [{"Q_I"}]),
    ("domains/thermal_wall.toml", 1, [{"T_C"}]),
    ("domains/thermal_heater.toml", 1, [{"T_C"}]),
    # one mass in the tree, the other a link (dependent); either may be chosen
    ("mechanical/dependent_two_masses.toml", 1, [{"v_M1"}, {"v_M2"}]),
    # one spring in the links, the other forced into the tree (dependent)
    ("mechanical/dependent_series_springs.toml", 1, [{"F_K1"}, {"F_K2"}]),
]


@pytest.mark.parametrize("file,order,states", ORDERS, ids=[o[0].removesuffix(".toml") for o in ORDERS])
def test_order_and_state_variables(file, order, states):
    sol = solved(file)
    assert sol.order == order
    assert set(sol.state_variables) in states
    assert set(sol.state_space.states) == set(sol.state_variables)


# First-order state equations x' = A x + B u (E = 0): unique once the state is named.
STATE_SPACE_1 = [
    ("ps3/problem1.toml", "F", "-b/M", "1/M"),                 # M v' = F - b v
    ("ps3/problem2.toml", "V", "-K/b", "K"),                   # F_K' = K (V - F_K/b)
    ("ps3/problem3.toml", "Omega", "-(b1 + b2)/J", "b1/J"),    # J W' = b1 (Omega - W) - b2 W
    ("ps3/problem4.toml", "F", "-K*(b1 + b2)/(b1*b2)", "K/b1"),  # F_K' = K[(F - F_K)/b1 - F_K/b2]
    ("domains/rc_parallel.toml", "Is", "-1/(R*C)", "1/C"),             # C v' = Is - v/R
    ("domains/fluid_tank.toml", "Qin", "-1/(R*C)", "1/C"),             # C P' = Qin - P/R
    ("domains/fluid_inertor.toml", "Ps", "-R/I", "1/I"),               # I Q' = Ps - R Q
    ("domains/thermal_wall.toml", "Ts", "-1/(R*C)", "1/(R*C)"),        # C T' = (Ts - T)/R
    ("domains/thermal_heater.toml", "qin", "-1/(R*C)", "1/C"),         # C T' = qin - T/R
    ("mechanical/dependent_two_masses.toml", "F", "-b/(M1 + M2)", "1/(M1 + M2)"),
    ("mechanical/dependent_series_springs.toml", "V", "-K1*K2/(b*(K1 + K2))", "K1*K2/(K1 + K2)"),  # F' = keq (V - F/b)
]


@pytest.mark.parametrize("file,source,a,b", STATE_SPACE_1, ids=[s[0].removesuffix(".toml") for s in STATE_SPACE_1])
def test_first_order_state_equation(file, source, a, b):
    ss = solved(file).state_space
    assert list(ss.inputs) == [source]
    assert sp.Matrix(ss.A).shape == (1, 1) and sp.Matrix(ss.B).shape == (1, 1)
    assert expr_equal(ss.A[0, 0], parse(a)), ss.A
    assert expr_equal(ss.B[0, 0], parse(b)), ss.B
    if ss.E is not None:
        assert all(expr_equal(e, 0) for e in sp.Matrix(ss.E)), ss.E


# ---------------------------------------------------------------------------
# Higher-order systems: characteristic polynomial det(sI - A), up to a factor.
# ---------------------------------------------------------------------------

# Quarter car (chapter Example 3).  Displacements from equilibrium, x_r road (x_r' = V):
#   m1 x1'' = k2 (x_r - x1) - k1 (x1 - x2) - b (x1' - x2')
#   m2 x2'' = k1 (x1 - x2) + b (x1' - x2')
# Laplace, rest:  [m1 s^2 + b s + k1 + k2] X1 - (b s + k1) X2 = k2 X_r
#                 -(b s + k1) X1 + [m2 s^2 + b s + k1] X2 = 0
# Delta = (m1 s^2 + b s + k1 + k2)(m2 s^2 + b s + k1) - (b s + k1)^2
#       = m1 m2 s^4 + b (m1 + m2) s^3 + (k1 m1 + k1 m2 + k2 m2) s^2 + b k2 s + k1 k2
# X2 = k2 (b s + k1) X_r / Delta and X_r = V(s)/s, so
#   Delta(D) D x_m2 = k2 (b D + k1) V   and   Delta(D) v_m2 = k2 (b D + k1) V.
QC_DELTA = "m1*m2*s**4 + b*(m1 + m2)*s**3 + (k1*m1 + k1*m2 + k2*m2)*s**2 + b*k2*s + k1*k2"
QC_DELTA_UNEXPANDED = "(m1*s**2 + b*s + k1 + k2)*(m2*s**2 + b*s + k1) - (b*s + k1)**2"

# Nise Example 2.17 (published):  X2/F = (fv3 s + K2)/Delta,
#   Delta = [M1 s^2 + (fv1+fv3) s + (K1+K2)][M2 s^2 + (fv2+fv3) s + (K2+K3)] - (fv3 s + K2)^2.
NISE_DELTA = ("(M1*s**2 + (fv1 + fv3)*s + K1 + K2)*(M2*s**2 + (fv2 + fv3)*s + K2 + K3)"
              " - (fv3*s + K2)**2")

# Three-dof (chapter Example 5 by inspection; force on M1):
#   [Z] X = [F, 0, 0]^T with Z below.  det Z = s * Delta3(s) (M3 has no spring: x3 only appears
#   differentiated), deg Delta3 = 5 = the order.  Cramer: X1 = C11 F/det Z, X3 = C13 F/det Z with
#   C11 = (M2 s^2 + (fv2+fv4) s + K2)(M3 s^2 + (fv3+fv4) s) - fv4^2 s^2 = s N1(s),
#   C13 = (-K2)(-fv4 s) - (M2 s^2 + (fv2+fv4) s + K2)(-fv3 s) = s N3(s),
#   N3 = K2 fv4 + fv3 (M2 s^2 + (fv2+fv4) s + K2).
#   => Delta3(D) x_M1 = N1(D) f,  Delta3(D) v_M1 = D N1(D) f,  Delta3(D) v_M3 = D N3(D) f.
_s = sp.Symbol("s")


def _three_dof():
    M1, M2, M3, K1, K2, fv1, fv2, fv3, fv4 = sp.symbols("M1 M2 M3 K1 K2 fv1 fv2 fv3 fv4")
    Z = sp.Matrix([
        [M1 * _s**2 + (fv1 + fv3) * _s + K1 + K2, -K2, -fv3 * _s],
        [-K2, M2 * _s**2 + (fv2 + fv4) * _s + K2, -fv4 * _s],
        [-fv3 * _s, -fv4 * _s, M3 * _s**2 + (fv3 + fv4) * _s],
    ])
    delta3 = sp.cancel(sp.expand(Z.det(method="berkowitz")) / _s)
    n1 = sp.expand((M2 * _s**2 + (fv2 + fv4) * _s + K2) * (M3 * _s + fv3 + fv4) - fv4**2 * _s)
    n3 = sp.expand(K2 * fv4 + fv3 * (M2 * _s**2 + (fv2 + fv4) * _s + K2))
    # self-check of the cofactors written above (cheap: a 3x3 polynomial matrix)
    adj = Z.adjugate()
    assert sp.expand(adj[0, 0] - _s * n1) == 0 and sp.expand(adj[2, 0] - _s * n3) == 0
    return sp.expand(delta3), n1, n3


def test_quarter_car_delta_expansion_selfcheck():
    # guards the hand expansion used below (no engine involved)
    assert sp.expand(parse(QC_DELTA) - parse(QC_DELTA_UNEXPANDED)) == 0


CHAR_POLYS = [
    ("ps3/example1_spring_mass.toml", "M*s**2 + K"),
    ("ps3/example2_spring_mass_damper.toml", "M*s**2 + b*s + K"),
    ("mechanical/shock_absorber.toml", "m*s**2 + b*s + k"),
    ("mechanical/mass_spring_damper_tf.toml", "M*s**2 + b*s + k"),
    ("domains/rlc_series.toml", "L*C*s**2 + R*C*s + 1"),
    ("mechanical/quarter_car.toml", QC_DELTA),
    # the extra root s = 0 of the K1-K2-K3 spring loop (see ORDERS)
    ("mechanical/nise_2dof.toml", f"s*({NISE_DELTA})"),
]


@pytest.mark.parametrize("file,poly", CHAR_POLYS, ids=[c[0].removesuffix(".toml") for c in CHAR_POLYS])
def test_characteristic_polynomial(file, poly):
    assert char_poly_equal(solved(file).state_space.A, poly), solved(file).state_space.A


def test_three_dof_characteristic_polynomial():
    delta3, _, _ = _three_dof()
    assert char_poly_equal(solved("mechanical/three_dof.toml").state_space.A, delta3)


def test_quarter_car_io_odes():
    sol = solved("mechanical/quarter_car.toml")
    delta = coeffs(QC_DELTA)                      # [k1 k2, b k2, ..., m1 m2]
    num = ["k1*k2", "b*k2"]                       # k2 (b D + k1)
    assert_ode(sol.output("x_m2").ode, ["0"] + delta, {"V": num})
    assert_ode(sol.output("v_m2").ode, delta, {"V": num})


def test_quarter_car_response_matches_hand_model():
    # Independent reference: the displacement-form model above, integrated exactly with a
    # matrix exponential (state z = [x1, x2, x1', x2', x_r, V], z(0) = [0, 0, 0, 0, 0, V]).
    np = pytest.importorskip("numpy")
    expm = pytest.importorskip("scipy.linalg").expm
    m1, m2, k1, k2, b, V = 50.0, 250.0, 1e4, 1e5, 1e3, 1.0
    A = np.zeros((6, 6))
    A[0, 2] = A[1, 3] = 1.0
    A[2, :] = [-(k1 + k2) / m1, k1 / m1, -b / m1, b / m1, k2 / m1, 0]
    A[3, :] = [k1 / m2, -k1 / m2, b / m2, -b / m2, 0, 0]
    A[4, 5] = 1.0
    z0 = np.array([0, 0, 0, 0, 0, V])
    sol = solved("mechanical/quarter_car.toml")
    times = (0.01, 0.1, 0.3, 0.7, 1.5, 3.0)
    assert_response(sol.output("x_m2").response, lambda t: (expm(A * t) @ z0)[1], times,
                    rtol=1e-6, atol=1e-9)
    assert_response(sol.output("v_m2").response, lambda t: (expm(A * t) @ z0)[3], times,
                    rtol=1e-6, atol=1e-9)


def test_nise_2dof_transfer_function():
    # Nise Example 2.17 (published): Delta(D) x_M2 = (fv3 D + K2) f.  The uncontrollable s = 0
    # mode of the spring loop must not appear as a common factor in the IO ODE.
    assert_ode(solved("mechanical/nise_2dof.toml").output("x_M2").ode, coeffs(NISE_DELTA), {"f": ["K2", "fv3"]})


def test_three_dof_io_odes():
    delta3, n1, n3 = _three_dof()
    sol = solved("mechanical/three_dof.toml")
    assert_ode(sol.output("v_M1").ode, coeffs(delta3), {"f": coeffs(_s * n1)})
    assert_ode(sol.output("v_M3").ode, coeffs(delta3), {"f": coeffs(_s * n3)})
    # x_M1 = integral of v_M1: the common factor D cancels, leaving the order-5 ODE
    assert_ode(sol.output("x_M1").ode, coeffs(delta3), {"f": coeffs(n1)})


# ---------------------------------------------------------------------------
# Ill-posed problems: rejected by load_problem or by solve.
# ---------------------------------------------------------------------------

def _load_and_solve(name):
    # ill-posed problems live in examples/invalid/ (kept out of `symdyn build examples`)
    path = EXAMPLES / "invalid" / name
    if not path.exists():
        path = EXAMPLES / name
    return symdyn.solve(symdyn.load_problem(str(path)))


def test_illposed_across_source_loop():
    # V1 and V2 both hold v_1 - v_g: compatibility around the loop V1-V2 demands V1 = V2.
    with pytest.raises(IllPosedError, match=r"(?i)loop"):
        _load_and_solve("illposed_across_loop.toml")


def test_illposed_through_source_cut_set():
    # node 1 touches only F1 and F2: continuity there demands F1 = F2.
    with pytest.raises(IllPosedError, match=r"(?i)cut[ -]?set"):
        _load_and_solve("illposed_through_cutset.toml")


@pytest.mark.parametrize("file,names", [("illposed_across_loop.toml", ("V1", "V2")),
                                        ("illposed_through_cutset.toml", ("F1", "F2"))])
def test_illposed_error_names_an_offending_source(file, names):
    # DESIGN section 3: errors name the element that is wrong.
    with pytest.raises(IllPosedError) as info:
        _load_and_solve(file)
    err = info.value
    assert any(n in str(err) or getattr(err, "element", None) == n for n in names), str(err)


# ---------------------------------------------------------------------------
# The JSON result of Problem 1 (DESIGN section 3 shows exactly this problem).
# ---------------------------------------------------------------------------

def test_problem1_json():
    data = symdyn.to_json(solved("ps3/problem1.toml"))
    assert data["title"] == "Force source, mass and damper"
    assert data["order"] == 1
    assert data["state_variables"] == ["v_M"]
    (out,) = data["outputs"]
    assert out["variable"] == "v_M"
    assert all(isinstance(c, str) for c in out["ode"]["lhs"])
    assert ode_equal(out["ode"], ["b", "M"], {"F": ["1"]})
    assert_response(parse(out["response"]), lambda t: 5 - 5 * exp(-2 * t / 5), TIMES)
    assert_response(parse(out["response_symbolic"]), lambda t: 2 / 7 * (1 - exp(-7 * t / 3)),
                    TIMES[1:], values={"M": 3, "b": 7, "F": 2})
    ss = data["state_space"]
    assert ss["states"] == ["v_M"] and ss["inputs"] == ["F"]
    assert expr_equal(parse(ss["A"][0][0]), parse("-b/M"))
    assert expr_equal(parse(ss["B"][0][0]), parse("1/M"))
