"""Cross-checks of the independent nonlinear references (tests/nonlinear/reference.py).

Each closed form is checked against a second route written separately:
closed form vs hand-written RK4 / event-driven integration, ellipk vs
quadrature, Torricelli vs integration of P' = -Cd a sqrt(2P/rho)/C, hand
Jacobians vs finite differences of the nonlinear state equations.
No symdyn import anywhere.
"""

import math
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy import integrate

sys.path.insert(0, str(Path(__file__).parent))

from reference import (  # noqa: E402
    classify_stability,
    coulomb_free_vibration,
    duffing_period,
    duffing_period_elliptic,
    duffing_period_integrated,
    hardening_damper_f,
    hardening_damper_f_linear_graph,
    hardening_damper_jacobian,
    hardening_damper_jacobian_linear_graph,
    hardening_equilibrium,
    kinetic_friction_coast,
    kinetic_friction_step,
    pendulum_f_linear_graph,
    pendulum_f_theta,
    pendulum_jacobian,
    pendulum_jacobian_linear_graph,
    pendulum_jacobian_theta,
    pendulum_period,
    pendulum_period_integrated,
    pendulum_period_quadrature,
    stick_slip_reference,
    tank_empty_time,
    tank_empty_time_level,
    tank_empty_time_pressure,
    tank_f_pressure,
    tank_inflow_equilibrium,
    tank_inflow_time_to_level,
    tank_jacobian,
    tank_level,
    tank_pressure,
)

ZERO = lambda t: 0.0  # noqa: E731


def fd_jacobian(f, z, h=1e-6):
    """Central finite differences of f at z (step scaled per component)."""
    z = np.asarray(z, dtype=float)
    n = len(z)
    J = np.zeros((len(f(z)), n))
    for i in range(n):
        dz = np.zeros(n)
        dz[i] = h * max(1.0, abs(z[i]))
        J[:, i] = (np.asarray(f(z + dz)) - np.asarray(f(z - dz))) / (2 * dz[i])
    return J


# ---------------------------------------------------------------------------
# (a) Coulomb free vibration
# ---------------------------------------------------------------------------

def test_coulomb_worked_case_exact():
    r = coulomb_free_vibration(1, 4, 0.5, 0.6, 1)
    assert r["wn"] == 2.0
    xs = [x for _, x in r["turning_points"]]
    ts = [t for t, _ in r["turning_points"]]
    assert xs == [1.0, -0.75, 0.5, -0.25, 0.0]
    assert ts == pytest.approx([i * math.pi / 2 for i in range(5)], abs=1e-14)
    assert r["stop_time"] == pytest.approx(2 * math.pi, abs=1e-14)
    assert r["rest_position"] == 0.0
    assert r["decrement_per_cycle"] == 0.5
    # after stopping it stays put
    assert np.all(r["x"](np.linspace(2 * math.pi, 50, 7)) == 0.0)
    assert np.all(r["v"](np.linspace(2 * math.pi, 50, 7)) == 0.0)
    # first half cycle is SHM about +Fk/k
    t = np.linspace(0, math.pi / 2, 11)
    assert np.allclose(r["x"](t), 0.125 + 0.875 * np.cos(2 * t), atol=1e-15)


@pytest.mark.parametrize("m,k,Fk,Fs,x0", [
    (1.3, 2.7, 0.11, 0.2, 3.1),
    (0.5, 10.0, 0.3, 0.9, -2.0),
    (2.0, 1.0, 0.05, 0.05, 1.7),
])
def test_coulomb_decrement_and_timing(m, k, Fk, Fs, x0):
    r = coulomb_free_vibration(m, k, Fk, Fs, x0)
    tp = r["turning_points"]
    d = Fk / k
    wn = math.sqrt(k / m)
    assert r["decrement_per_cycle"] == 4 * Fk / k
    # every half cycle from rest lasts exactly pi/wn (friction keeps wn)
    for (t1, _), (t2, _) in zip(tp, tp[1:]):
        assert t2 - t1 == pytest.approx(math.pi / wn, rel=1e-12)
    # |x| drops by 2Fk/k per half cycle (alternating sign) and 4Fk/k per cycle
    for (_, a), (_, b) in zip(tp, tp[1:]):
        assert b == pytest.approx(-a + 2 * d * math.copysign(1, a), abs=1e-12)
    for (_, a), (_, b) in zip(tp[:-2], tp[2:]):
        if abs(b) > 2 * d:
            assert abs(a) - abs(b) == pytest.approx(4 * Fk / k, abs=1e-12)
    # energy: (1/2) k (x_i^2 - x_{i+1}^2) = Fk |x_i - x_{i+1}|
    for (_, a), (_, b) in zip(tp, tp[1:]):
        assert 0.5 * k * (a * a - b * b) == pytest.approx(Fk * abs(a - b), rel=1e-12)
    # number of half cycles: first i with |x0| - 2 i d <= Fs/k
    n = math.ceil((abs(x0) - Fs / k) / (2 * d))
    assert len(tp) == n + 1
    # stops at the first turning point inside the stick band, not before
    assert abs(k * r["rest_position"]) <= Fs * (1 + 1e-12)
    assert all(abs(k * x) > Fs for _, x in tp[:-1])


def test_coulomb_stick_band_start():
    r = coulomb_free_vibration(1, 4, 0.5, 0.6, 0.15)  # |k x0| = 0.6 <= Fs
    assert r["stop_time"] == 0.0 and r["rest_position"] == 0.15
    assert r["turning_points"] == [(0.0, 0.15)]
    assert np.all(r["x"](np.linspace(0, 10, 5)) == 0.15)
    assert np.all(r["v"](np.linspace(0, 10, 5)) == 0.0)
    # inside the band but with initial velocity: it does move
    r2 = coulomb_free_vibration(1, 4, 0.5, 0.6, 0.1, v0=1.0)
    assert r2["stop_time"] > 0 and len(r2["turning_points"]) >= 1


def test_coulomb_nonzero_v0_first_half_cycle():
    m, k, Fk, Fs, x0, v0 = 2.0, 3.0, 0.4, 0.7, 0.3, -1.5
    r = coulomb_free_vibration(m, k, Fk, Fs, x0, v0)
    wn = math.sqrt(k / m)
    c = Fk / k  # moving in -x: centre +Fk/k
    t1, x1 = r["turning_points"][0]
    R = math.hypot(x0 - c, v0 / wn)
    assert x1 == pytest.approx(c - R, rel=1e-14)
    assert r["v"](t1) == pytest.approx(0.0, abs=1e-12)
    assert 0 < t1 < math.pi / wn
    # energy over the first segment: work of friction = Fk * distance
    E0 = 0.5 * m * v0 ** 2 + 0.5 * k * x0 ** 2
    assert E0 - 0.5 * k * x1 ** 2 == pytest.approx(Fk * abs(x0 - x1), rel=1e-12)


def test_coulomb_no_kinetic_friction_never_stops():
    r = coulomb_free_vibration(1, 1, 0.0, 0.1, 1.0)
    assert r["stop_time"] == math.inf and math.isnan(r["rest_position"])
    t = np.linspace(0, 20, 9)
    assert np.allclose(r["x"](t), np.cos(t))


@pytest.mark.parametrize("m,k,Fk,Fs,x0,v0", [
    (1, 4, 0.5, 0.6, 1, 0),
    (2.0, 3.0, 0.4, 0.7, 0.3, -1.5),
    (0.7, 5.0, 0.3, 0.45, -1.1, 0.8),
])
def test_coulomb_vs_event_driven_integration(m, k, Fk, Fs, x0, v0):
    r = coulomb_free_vibration(m, k, Fk, Fs, x0, v0)
    T_end = r["stop_time"] + 2.0
    sim = stick_slip_reference(m, k, Fk, Fs, ZERO, x0=x0, v0=v0, t_end=T_end, dt=1e-3)
    t, x, v, events = sim
    assert np.max(np.abs(x - r["x"](t))) < 1e-9
    assert np.max(np.abs(v - r["v"](t))) < 1e-9
    # events: the turning points (reversal = new 'slip'), last one 'stick'
    ev = events if v0 == 0 else events[1:]
    assert [kind for _, kind in ev] == ["slip"] * (len(ev) - 1) + ["stick"]
    assert np.allclose([te for te, _ in ev], [tp for tp, _ in r["turning_points"]], atol=1e-9)
    xe = [s[2] for s in (sim.event_states if v0 == 0 else sim.event_states[1:])]
    assert np.allclose(xe, [xp for _, xp in r["turning_points"]], atol=1e-9)
    assert events[-1][0] == pytest.approx(r["stop_time"], abs=1e-9)
    assert x[-1] == pytest.approx(r["rest_position"], abs=1e-9)


# ---------------------------------------------------------------------------
# (g) stick-slip integrator with drives
# ---------------------------------------------------------------------------

def test_stick_slip_constant_force_is_shifted_coulomb():
    # constant F: y = x - F/k obeys the free problem from y0 = -F/k
    m, k, Fk, Fs, F = 1.0, 4.0, 0.5, 0.6, 3.0
    r = coulomb_free_vibration(m, k, Fk, Fs, -F / k)
    sim = stick_slip_reference(m, k, Fk, Fs, lambda t: F, t_end=r["stop_time"] + 1, dt=1e-3)
    assert np.max(np.abs(sim.x - (F / k + r["x"](sim.t)))) < 1e-9
    assert sim.events[-1][1] == "stick"
    assert sim.x[-1] == pytest.approx(F / k + r["rest_position"], abs=1e-9)


def test_stick_slip_ramp_breakaway():
    # at rest at x=0 until the ramp reaches Fs; then m x'' + k x = r t - Fk
    m, k, Fk, Fs, rate = 1.0, 4.0, 0.5, 0.8, 0.5
    sim = stick_slip_reference(m, k, Fk, Fs, lambda t: rate * t, t_end=3.0, dt=1e-3)
    tb = Fs / rate
    assert sim.events[0] == (0.0, "stick")
    assert sim.events[1][1] == "slip"
    assert sim.events[1][0] == pytest.approx(tb, abs=1e-12)
    w = math.sqrt(k / m)
    sel = (sim.t >= tb) & (sim.t <= tb + math.pi / w)
    tau = sim.t[sel] - tb
    x_exact = (Fs - Fk) / k * (1 - np.cos(w * tau)) + rate / k * (tau - np.sin(w * tau) / w)
    assert np.max(np.abs(sim.x[sel] - x_exact)) < 1e-10
    assert np.all(sim.x[sim.t < tb] == 0.0)


def test_stick_slip_result_unpacks():
    out = stick_slip_reference(1, 1, 0.1, 0.2, ZERO, x0=0.1, t_end=0.01, dt=1e-3)
    t, x, v, events = out
    assert events == [(0.0, "stick")]
    assert np.all(x == 0.1) and np.all(v == 0.0) and t[-1] == pytest.approx(0.01)


# ---------------------------------------------------------------------------
# (b) pendulum period
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("deg", [10, 90, 170])
def test_pendulum_ellipk_vs_quadrature(deg):
    th = math.radians(deg)
    T1 = pendulum_period(1.0, 9.81, th)
    T2 = pendulum_period_quadrature(1.0, 9.81, th)
    assert abs(T1 - T2) <= 1e-9 * T1
    # third route: own RK4 with zero-crossing detection
    assert pendulum_period_integrated(1.0, 9.81, th) == pytest.approx(T1, rel=1e-9)


def test_pendulum_against_mpmath_and_series():
    import mpmath
    l, g = 2.0, 9.81
    for deg in (10, 90, 170):
        th = math.radians(deg)
        ref = 4 * math.sqrt(l / g) * float(mpmath.ellipk(math.sin(th / 2) ** 2))
        assert pendulum_period(l, g, th) == pytest.approx(ref, rel=1e-13)
    T0 = 2 * math.pi * math.sqrt(l / g)
    th = 0.05
    series = T0 * (1 + th ** 2 / 16 + 11 * th ** 4 / 3072)
    assert pendulum_period(l, g, th) == pytest.approx(series, rel=1e-9)
    assert pendulum_period(l, g, 0.0) == pytest.approx(T0, rel=1e-15)


# ---------------------------------------------------------------------------
# (c) Torricelli tank
# ---------------------------------------------------------------------------

A_, h0_, Cd_, a_, g_, rho_ = 1.0, 1.0, 0.6, 0.01, 9.81, 1000.0


def test_tank_empty_time_worked_case():
    te = tank_empty_time(h0=h0_, A=A_, Cd=Cd_, a=a_, g=g_)
    assert te == pytest.approx((A_ / (Cd_ * a_)) * math.sqrt(2 * h0_ / g_), rel=1e-15)
    assert te == pytest.approx(75.25394016428848, rel=1e-12)
    C = A_ / (rho_ * g_)
    P0 = rho_ * g_ * h0_
    assert tank_empty_time(P0=P0, C=C, Cd=Cd_, a=a_, rho=rho_) == pytest.approx(te, rel=1e-13)
    assert tank_empty_time_level(h0_, A_, Cd_, a_, g_) == te
    assert tank_empty_time_pressure(P0, C, Cd_, a_, rho_) == pytest.approx(te, rel=1e-13)
    assert tank_level(te * 1.0001, h0_, A_, Cd_, a_, g_) == 0.0
    assert tank_level(0.0, h0_, A_, Cd_, a_, g_) == h0_


def test_tank_level_and_pressure_agree():
    C = A_ / (rho_ * g_)
    t = np.linspace(0, 100, 41)
    h = tank_level(t, h0_, A_, Cd_, a_, g_)
    P = tank_pressure(t, rho_ * g_ * h0_, C, Cd_, a_, rho_)
    assert np.allclose(P, rho_ * g_ * h, rtol=1e-12, atol=1e-9)


def test_tank_pressure_vs_integration():
    C = 2.5e-4
    P0 = 1.2e4
    te = tank_empty_time(P0=P0, C=C, Cd=Cd_, a=a_, rho=rho_)
    t_eval = np.linspace(0, 0.95 * te, 25)
    sol = integrate.solve_ivp(lambda t, P: [tank_f_pressure(P[0], 0.0, C, Cd_, a_, rho_)],
                              (0, 0.95 * te), [P0], t_eval=t_eval, rtol=1e-12, atol=1e-10,
                              method="DOP853")
    assert np.allclose(sol.y[0], tank_pressure(t_eval, P0, C, Cd_, a_, rho_),
                       rtol=1e-8, atol=1e-6)


def test_tank_inflow_equilibrium_and_linearization():
    Q_in = 0.02
    eq = tank_inflow_equilibrium(Q_in, Cd_, a_, rho_, A=A_, g=g_)
    C = A_ / (rho_ * g_)
    P, R = eq["P_star"], eq["R_lin"]
    # equilibrium: orifice flow equals inflow
    assert Cd_ * a_ * math.sqrt(2 * P / rho_) == pytest.approx(Q_in, rel=1e-14)
    assert eq["h_star"] == pytest.approx(P / (rho_ * g_), rel=1e-14)
    # R_lin = dP/dQ of the inverse orifice law P(Q) = rho/2 (Q/(Cd a))^2
    PQ = lambda Q: 0.5 * rho_ * (Q / (Cd_ * a_)) ** 2  # noqa: E731
    dQ = 1e-7
    assert R == pytest.approx((PQ(Q_in + dQ) - PQ(Q_in - dQ)) / (2 * dQ), rel=1e-8)
    assert eq["tau"] == pytest.approx(R * C, rel=1e-15)
    assert eq["tau"] == pytest.approx(2 * A_ * eq["h_star"] / Q_in, rel=1e-13)
    # hand Jacobian vs finite difference of the nonlinear state equation
    jac = tank_jacobian(Q_in, C, Cd_, a_, rho_)
    fd = fd_jacobian(lambda z: [tank_f_pressure(z[0], Q_in, C, Cd_, a_, rho_)], [P])
    assert np.allclose(jac["A"], fd, rtol=1e-7)
    assert jac["A"][0, 0] == pytest.approx(-1 / eq["tau"], rel=1e-13)
    assert jac["stability"] == "asymptotically stable"


@pytest.mark.parametrize("h_start", [0.1, 3.0])
def test_tank_inflow_implicit_solution_vs_integration(h_start):
    Q_in = 0.02
    K = Cd_ * a_ * math.sqrt(2 * g_)
    h_star = (Q_in / K) ** 2
    T = 800.0
    sol = integrate.solve_ivp(lambda t, h: [(Q_in - K * math.sqrt(max(h[0], 0))) / A_],
                              (0, T), [h_start], dense_output=True, rtol=1e-12, atol=1e-13,
                              method="DOP853")
    hs = np.linspace(h_start, h_start + 0.9 * (h_star - h_start), 10)[1:]
    t_formula = tank_inflow_time_to_level(hs, h_start, A_, Cd_, a_, g_, Q_in)
    assert np.allclose(sol.sol(t_formula)[0], hs, rtol=1e-8)
    # linear time constant governs the approach to h*
    tau = tank_inflow_equilibrium(Q_in, Cd_, a_, rho_, A=A_, g=g_)["tau"]
    e1 = sol.sol(700.0)[0] - h_star
    e2 = sol.sol(700.0 + tau)[0] - h_star
    assert e2 / e1 == pytest.approx(math.exp(-1), rel=1e-3)
    # Q_in = 0 limit reproduces the draining formula
    assert tank_inflow_time_to_level(0.25, 1.0, A_, Cd_, a_, g_, 0.0) == pytest.approx(
        0.5 * tank_empty_time_level(1.0, A_, Cd_, a_, g_), rel=1e-14)


# ---------------------------------------------------------------------------
# (d) kinetic friction, first order (seed problem 1: b = 2, M = 5, F = 10)
# ---------------------------------------------------------------------------

def test_kinetic_friction_step_seed_numbers():
    M, b, F, Fk, Fs = 5.0, 2.0, 10.0, 2.0, 3.0
    r = kinetic_friction_step(M, b, F, Fk, Fs)
    assert r["moves"] and r["v_ss"] == 4.0 and r["tau"] == 2.5
    t = np.linspace(0, 10, 21)
    assert np.allclose(r["v"](t), 4.0 * (1 - np.exp(-t / 2.5)), rtol=1e-14, atol=1e-15)
    # no friction at all reproduces the seed answer v = 5(1 - e^{-0.4 t})
    r0 = kinetic_friction_step(M, b, F, 0.0, 0.0)
    assert np.allclose(r0["v"](t), 5 * (1 - np.exp(-0.4 * t)), rtol=1e-14)
    # against the event-driven integrator (k = 0, damper b)
    sim = stick_slip_reference(M, 0.0, Fk, Fs, lambda tt: F, t_end=10.0, dt=1e-3, b=b)
    assert np.max(np.abs(sim.v - r["v"](sim.t))) < 1e-10
    assert np.max(np.abs(sim.x - r["x"](sim.t))) < 1e-10
    assert sim.events == [(0.0, "slip")]


def test_kinetic_friction_step_below_breakaway():
    r = kinetic_friction_step(5.0, 2.0, 2.5, 2.0, 3.0)  # Fk < F <= Fs
    assert not r["moves"]
    assert np.all(r["v"](np.linspace(0, 10, 5)) == 0.0)
    sim = stick_slip_reference(5.0, 0.0, 2.0, 3.0, lambda t: 2.5, t_end=1.0, dt=1e-2, b=2.0)
    assert sim.events == [(0.0, "stick")] and np.all(sim.v == 0.0)


def test_kinetic_friction_coast():
    M, b, v0, Fk, Fs = 5.0, 2.0, 3.0, 2.0, 3.0
    r = kinetic_friction_coast(M, b, v0, Fk, Fs)
    t_star = (M / b) * math.log(1 + b * v0 / Fk)
    assert r["t_star"] == pytest.approx(t_star, rel=1e-15)
    assert r["v_model"](t_star) == pytest.approx(0.0, abs=1e-14)
    assert r["x_star"] == pytest.approx(r["x_model"](t_star), rel=1e-13)
    assert r["x_star"] == pytest.approx(integrate.quad(r["v_model"], 0, t_star)[0], rel=1e-12)
    # the constant-source model wrongly goes negative, the real mass stays put
    t_late = np.array([t_star + 1, t_star + 10, 100.0])
    assert np.all(r["v_model"](t_late) < 0)
    assert r["v_model"](1e4) == pytest.approx(-Fk / b, rel=1e-12)
    assert np.all(r["v_true"](t_late) == 0.0) and np.all(r["x_true"](t_late) == r["x_star"])
    sim = stick_slip_reference(M, 0.0, Fk, Fs, ZERO, v0=v0, t_end=6.0, dt=1e-3, b=b)
    assert [kind for _, kind in sim.events] == ["slip", "stick"]
    assert sim.events[1][0] == pytest.approx(t_star, abs=1e-10)
    assert np.max(np.abs(sim.v - r["v_true"](sim.t))) < 1e-10
    assert np.max(np.abs(sim.x - r["x_true"](sim.t))) < 1e-10
    # symmetric for negative v0
    rn = kinetic_friction_coast(M, b, -v0, Fk, Fs)
    assert rn["t_star"] == pytest.approx(t_star) and rn["x_star"] == pytest.approx(-r["x_star"])


# ---------------------------------------------------------------------------
# (e) Duffing period
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("m,k,k3,x0", [
    (1.0, 1.0, 0.5, 1.2),     # hardening
    (2.0, 3.0, 4.0, 0.7),
    (1.0, 1.0, -0.3, 1.2),    # softening, inside the well
    (1.0, -1.0, 1.0, 1.6),    # double well, above the hump
    (1.0, 0.0, 2.0, 1.0),     # pure cubic
])
def test_duffing_quadrature_vs_rk4_vs_elliptic(m, k, k3, x0):
    Tq = duffing_period(m, k, k3, x0)
    assert duffing_period_elliptic(m, k, k3, x0) == pytest.approx(Tq, rel=1e-12)
    assert duffing_period_integrated(m, k, k3, x0) == pytest.approx(Tq, rel=1e-8)


def test_duffing_limits():
    assert duffing_period(2.0, 3.0, 0.0, 1.0) == pytest.approx(2 * math.pi * math.sqrt(2 / 3), rel=1e-13)
    # small amplitude: T ~ T0 (1 - 3 k3 x0^2/(8k))
    m, k, k3, x0 = 1.0, 4.0, 1.0, 1e-2
    T0 = 2 * math.pi * math.sqrt(m / k)
    assert duffing_period(m, k, k3, x0) == pytest.approx(T0 * (1 - 3 * k3 * x0 ** 2 / (8 * k)), rel=1e-8)
    with pytest.raises(ValueError):
        duffing_period(1.0, 1.0, -1.0, 1.5)  # beyond the softening well


# ---------------------------------------------------------------------------
# (f) hand Jacobians vs finite differences
# ---------------------------------------------------------------------------

m_p, l_p, g_p, B_p = 0.8, 1.5, 9.81, 0.3


def test_pendulum_jacobians_vs_fd():
    mgl = m_p * g_p * l_p
    for th, Om in [(0.0, 0.0), (math.pi, 0.0), (0.7, -0.4), (2.5, 1.1)]:
        fd = fd_jacobian(lambda z: pendulum_f_theta(z, m_p, l_p, g_p, B_p), [th, Om])
        assert np.allclose(pendulum_jacobian_theta(m_p, l_p, g_p, B_p, th, Om), fd, atol=1e-8)
        branch = 1.0 if math.cos(th) > 0 else -1.0
        T = mgl * math.sin(th)
        fd = fd_jacobian(lambda z: pendulum_f_linear_graph(z, m_p, l_p, g_p, B_p, branch),
                         [Om, T])
        hand = pendulum_jacobian_linear_graph(m_p, l_p, g_p, B_p, Om, T, branch)
        assert np.allclose(hand, fd, atol=1e-7)
    # the linear-graph f is the theta-form f pushed through T_K = mgl sin(theta)
    th, Om = 0.4, 0.9
    ft = pendulum_f_theta([th, Om], m_p, l_p, g_p, B_p)
    fl = pendulum_f_linear_graph([Om, mgl * math.sin(th)], m_p, l_p, g_p, B_p, 1.0)
    assert np.allclose(fl, [ft[1], mgl * math.cos(th) * ft[0]])


def test_pendulum_equilibria_stability():
    J = m_p * l_p ** 2
    down = pendulum_jacobian(m_p, l_p, g_p, B_p, 0.0)
    up = pendulum_jacobian(m_p, l_p, g_p, B_p, math.pi)
    mgl = m_p * g_p * l_p
    assert np.allclose(down["A"], [[-B_p / J, -1 / J], [mgl, 0.0]])
    assert np.allclose(up["A"], [[-B_p / J, -1 / J], [-mgl, 0.0]])
    assert down["stability"] == "asymptotically stable"
    assert up["stability"] == "unstable"
    # same eigenvalues as the (theta, Omega) form; char poly s^2 + (B/J) s +- g/l
    for r, sgn in ((down, 1), (up, -1)):
        assert np.allclose(np.sort_complex(r["eigenvalues"]),
                           np.sort_complex(np.linalg.eigvals(r["A_theta"])))
        assert np.allclose(np.poly(r["A"]), [1, B_p / J, sgn * g_p / l_p])
    ev_up = np.sort(up["eigenvalues"].real)
    assert ev_up[0] < 0 < ev_up[1]  # saddle
    assert pendulum_jacobian(m_p, l_p, g_p, 0.0, 0.0)["stability"] == "marginal"


@pytest.mark.parametrize("F0", [0.0, 1e-9, 0.3, 5.0, -7.0, 1e6])
def test_hardening_equilibrium_root(F0):
    k, k3 = 2.0, 0.5
    x = hardening_equilibrium(k, k3, F0)
    assert k * x + k3 * x ** 3 == pytest.approx(F0, rel=1e-13, abs=1e-300)
    roots = np.roots([k3, 0, k, -F0])
    real = roots[np.abs(roots.imag) < 1e-6].real
    assert len(real) == 1 and x == pytest.approx(real[0], rel=1e-9, abs=1e-15)


def test_hardening_equilibrium_special_cases():
    assert hardening_equilibrium(3.0, 0.0, 6.0) == 2.0
    assert hardening_equilibrium(0.0, 2.0, 16.0) == pytest.approx(2.0, rel=1e-15)
    x = hardening_equilibrium(1.0, -0.1, 0.5)  # softening: root in the central well
    assert x + -0.1 * x ** 3 == pytest.approx(0.5, rel=1e-12) and 1 - 0.3 * x * x > 0


def test_hardening_damper_jacobian_vs_fd():
    m, k, k3, c2, F0 = 1.5, 2.0, 0.5, 0.8, 3.0
    jac = hardening_damper_jacobian(m, k, k3, c2, F0)
    xs = jac["x_star"]
    f = lambda z: hardening_damper_f(z, m, k, k3, c2, F0)  # noqa: E731
    assert np.allclose(f([xs, 0.0]), 0.0, atol=1e-13)
    # (FD of v|v| at v = 0 returns the step h itself, hence atol 1e-6)
    assert np.allclose(jac["A"], fd_jacobian(f, [xs, 0.0]), atol=1e-6)
    assert jac["k_lin"] == pytest.approx(k + 3 * k3 * xs ** 2)
    assert np.allclose(jac["eigenvalues"].real, 0.0, atol=1e-12)
    assert np.allclose(sorted(jac["eigenvalues"].imag), [-math.sqrt(jac["k_lin"] / m),
                                                         math.sqrt(jac["k_lin"] / m)])
    assert jac["stability"] == "marginal"
    for x, v in [(0.3, 0.7), (-1.2, -0.4)]:
        hand = hardening_damper_jacobian(m, k, k3, c2, F0, x=x, v=v)["A"]
        assert np.allclose(hand, fd_jacobian(f, [x, v]), atol=1e-7)
    # linear-graph states (v, F_K)
    fl = lambda z: hardening_damper_f_linear_graph(z, m, k, k3, c2, F0)  # noqa: E731
    A_lg = hardening_damper_jacobian_linear_graph(m, k, k3, c2, F0)
    assert np.allclose(A_lg, fd_jacobian(fl, [0.0, F0]), atol=1e-6)
    assert np.allclose(np.poly(A_lg), np.poly(jac["A"]))


def test_classify_stability():
    assert classify_stability([-1, -2 + 1j, -2 - 1j]) == "asymptotically stable"
    assert classify_stability([1e-3, -5]) == "unstable"
    assert classify_stability([1j, -1j]) == "marginal"
