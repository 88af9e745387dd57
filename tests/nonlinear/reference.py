"""Independent reference answers for nonlinear system-dynamics elements.

Everything here is derived from the physics and written from scratch; it
does NOT import or read the symdyn package.  Only numpy, scipy (special
functions, quadrature, root polishing) and the standard library are used.
The two hand-written integrators (``_rk4`` and the event-driven
``stick_slip_reference``) are plain fixed-step classical Runge-Kutta with
bisection event location.

Conventions (from the course text, problem set 3, "Static and Kinetic
Coulomb Friction Model"):

* A positive force accelerates a mass in the positive direction.
* Dry friction has a kinetic value ``Fk`` (a constant force opposing the
  motion while v != 0) and a static value ``Fs >= Fk`` (while v == 0 the
  friction takes whatever value in [-Fs, Fs] keeps the mass at rest; the mass
  breaks away only when the rest of the applied force exceeds Fs in
  magnitude).
* The course's *analytical* simplification for first-order systems models
  kinetic friction as a constant force source opposing the (known) direction
  of motion; it "can not turn off the kinetic friction when the velocity
  reaches zero".  ``kinetic_friction_coast`` shows exactly that defect.
* Linear-graph state variables are the across variable of each A-type
  element (velocity / angular velocity of a mass / inertia, pressure of a
  fluid capacitor) and the through variable of each T-type element (force /
  torque in a spring).

All angles are in radians.  All functions accept plain floats; the returned
time functions are vectorised over numpy arrays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, List, Tuple

import numpy as np
from scipy import integrate, special

__all__ = [
    "coulomb_free_vibration",
    "pendulum_period",
    "pendulum_period_quadrature",
    "pendulum_period_integrated",
    "tank_level",
    "tank_pressure",
    "tank_empty_time",
    "tank_empty_time_level",
    "tank_empty_time_pressure",
    "tank_inflow_equilibrium",
    "tank_inflow_time_to_level",
    "tank_f_pressure",
    "tank_jacobian",
    "kinetic_friction_step",
    "kinetic_friction_coast",
    "duffing_period",
    "duffing_period_elliptic",
    "duffing_period_integrated",
    "pendulum_f_theta",
    "pendulum_f_linear_graph",
    "pendulum_jacobian_theta",
    "pendulum_jacobian_linear_graph",
    "pendulum_jacobian",
    "hardening_equilibrium",
    "hardening_damper_f",
    "hardening_damper_jacobian",
    "hardening_damper_f_linear_graph",
    "hardening_damper_jacobian_linear_graph",
    "classify_stability",
    "stick_slip_reference",
    "StickSlipResult",
]

_EPS = np.finfo(float).eps


def _sign(x: float) -> float:
    """sign with sign(0) = 0, as a float."""
    return 1.0 if x > 0 else (-1.0 if x < 0 else 0.0)


# ---------------------------------------------------------------------------
# hand-written classical RK4 for a 2-state system (x, v)
# ---------------------------------------------------------------------------

def _rk4(f, t, x, v, h):
    """One classical 4th-order Runge-Kutta step of size h for
    (x', v') = f(t, x, v).  Scalars only (fast in pure Python)."""
    k1x, k1v = f(t, x, v)
    h2 = 0.5 * h
    k2x, k2v = f(t + h2, x + h2 * k1x, v + h2 * k1v)
    k3x, k3v = f(t + h2, x + h2 * k2x, v + h2 * k2v)
    k4x, k4v = f(t + h, x + h * k3x, v + h * k3v)
    h6 = h / 6.0
    return (x + h6 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x),
            v + h6 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v))


def _bisect(g, lo, hi, iters=200):
    """Bisection for a sign change of g on [lo, hi] with g(lo) > 0 >= g(hi).
    Returns (lo, hi) after convergence to floating-point resolution."""
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        if mid <= lo or mid >= hi:
            break
        if g(mid) > 0:
            lo = mid
        else:
            hi = mid
    return lo, hi


def _rk4_crossing_times(f, x0, v0, h, n_cross, max_steps):
    """Integrate the autonomous system (x', v') = f(x, v) from (x0, v0) with
    fixed step h (hand-written RK4) and return the times of the first
    ``n_cross`` crossings of x through 0 in the direction away from
    sign(x0) (i.e. sign(x0)*x goes from > 0 to <= 0).  Each crossing is
    located by bisection on the length tau of a partial RK4 step from the
    start of the bracketing step, so the event time is as accurate as the
    RK4 solution itself (O(h^4))."""
    s0 = _sign(x0) or 1.0
    ff = lambda t, x, v: f(x, v)  # noqa: E731
    t, x, v = 0.0, x0, v0
    out = []
    for _ in range(max_steps):
        xn, vn = _rk4(ff, t, x, v, h)
        if s0 * x > 0 and s0 * xn <= 0:
            g = lambda tau: s0 * _rk4(ff, t, x, v, tau)[0]  # noqa: E731
            lo, hi = _bisect(g, 0.0, h)
            out.append(t + 0.5 * (lo + hi))
            if len(out) == n_cross:
                return out
        t, x, v = t + h, xn, vn
    raise RuntimeError("not enough zero crossings found; increase max_steps")


# ---------------------------------------------------------------------------
# (a) mass-spring with Coulomb friction: free vibration
# ---------------------------------------------------------------------------

def coulomb_free_vibration(m, k, Fk, Fs, x0, v0=0.0, *, max_half_cycles=10**6):
    r"""Free vibration of a mass-spring with Coulomb (dry) friction.

    Physics
    -------
    Mass m on a spring k to ground, dry friction against ground with kinetic
    value Fk and static value Fs >= Fk.  With x measured from the unstretched
    spring and the friction force on the mass equal to -Fk*sign(v) while
    sliding, Newton's law is

        m x'' + k x = -Fk sign(v)            (v != 0).

    During any interval where the direction s = sign(v) is fixed the right
    side is the constant -s*Fk, so

        m x'' + k (x - c) = 0,    c = -s Fk / k,

    i.e. simple harmonic motion with wn = sqrt(k/m) about the shifted centre c
    (centre +Fk/k while moving in -x, -Fk/k while moving in +x).  Starting a
    segment at (x_s, v_s) at time t_s,

        x(t) = c + (x_s - c) cos(wn tau) + (v_s/wn) sin(wn tau),
        v(t) = -(x_s - c) wn sin(wn tau) + v_s cos(wn tau),  tau = t - t_s.

    Writing s(x - c) = R cos(wn tau - psi) with R = hypot(x_s - c, v_s/wn)
    and psi = atan2(|v_s|/wn, s(x_s - c)) in [0, pi], s*v = R wn
    sin(psi - wn tau) stays positive until tau = psi/wn, where the mass
    reaches the turning point x = c + s R with v = 0.

    * First segment with v0 != 0: s = sign(v0) (kinetic friction acts at
      once, wherever x0 is), duration psi/wn (any value in (0, pi/wn)).
    * A segment starting from rest at x_i (|k x_i| > Fs): the spring force
      -k x_i beats static friction, s = -sign(x_i), psi = pi, so the segment
      lasts exactly pi/wn (half of the undamped period) and ends at the
      mirror image about the centre:  x_{i+1} = 2c - x_i, i.e.
      |x_{i+1}| = |x_i| - 2 Fk/k.  Amplitude drops 2Fk/k per half cycle and
      4Fk/k per full cycle (linear, not exponential, decay); the frequency is
      unaffected.
    * At every turning point v = 0 and static friction can supply up to Fs.
      If |k x_i| <= Fs the spring cannot break the mass free: it sticks at
      x_i forever (stop_time = t_i, rest_position = x_i).  If v0 == 0 and
      |k x0| <= Fs the mass never moves.

    Energy check (used in the tests): over a half cycle from rest to rest,
    (1/2) k (x_i^2 - x_{i+1}^2) = Fk |x_i - x_{i+1}|.

    If Fk == 0 and the first turning point is outside the stick band the
    motion is undamped SHM forever: stop_time = inf, rest_position = nan and
    ``turning_points`` lists the first 8 of infinitely many.

    Parameters
    ----------
    m, k > 0; 0 <= Fk <= Fs; x0, v0 initial displacement and velocity.

    Returns
    -------
    dict with
      ``wn``                     sqrt(k/m)
      ``turning_points``         list of (t_i, x_i), every instant with v = 0,
                                 in time order.  It starts with (0, x0) when
                                 v0 == 0; the last entry is the sticking point
                                 (stop_time, rest_position).
      ``decrement_per_cycle``    4 Fk / k
      ``decrement_per_half_cycle`` 2 Fk / k
      ``stop_time``              time at which the mass sticks for good
                                 (0.0 if it never moves, inf if never)
      ``rest_position``          final position (nan if it never stops)
      ``segments``               list of dicts (t0, t1, center, x_start,
                                 v_start, direction) of the sliding segments
      ``x``, ``v``               vectorised functions of t (t >= 0; nan for
                                 t < 0)
      ``stick_band``             Fs / k  (|x| <= Fs/k sticks when at rest)
    """
    m, k, Fk, Fs, x0, v0 = map(float, (m, k, Fk, Fs, x0, v0))
    if m <= 0 or k <= 0:
        raise ValueError("need m > 0 and k > 0")
    if Fk < 0 or Fs < Fk:
        raise ValueError("need 0 <= Fk <= Fs")
    wn = math.sqrt(k / m)
    d = Fk / k
    band = Fs / k
    # rounding tolerance for the |k x| <= Fs test (the turning points are
    # sums of a few exactly-representable-ish numbers)
    tol = 64 * _EPS * (abs(x0) + abs(v0) / wn + band)

    def stuck(x):
        return abs(x) <= band + tol

    turning: List[Tuple[float, float]] = []
    segments = []
    t, x, v = 0.0, x0, v0
    stop_time, rest = math.inf, math.nan
    forever = False

    if v == 0.0:
        turning.append((0.0, x0))
        if stuck(x0):
            stop_time, rest = 0.0, x0

    if stop_time != 0.0:
        for _ in range(max_half_cycles + 1):
            s = _sign(v) if v != 0.0 else -_sign(x)
            c = -s * d
            R = math.hypot(x - c, v / wn)
            psi = math.atan2(abs(v) / wn, s * (x - c))
            dur = psi / wn
            segments.append(dict(t0=t, t1=t + dur, center=c, x_start=x,
                                 v_start=v, direction=s))
            x_new = c + s * R
            if v == 0.0:
                x_new = 2.0 * c - x  # exact mirror image (same value, less rounding)
            t, x, v = t + dur, x_new, 0.0
            turning.append((t, x))
            if stuck(x):
                stop_time, rest = t, x
                break
            if d == 0.0:
                # no kinetic friction and not stuck at the first reversal:
                # undamped SHM about 0 forever (x0, v0 fixed the amplitude)
                forever = True
                break
        else:
            raise RuntimeError("max_half_cycles exceeded")

    if forever:
        T_half = math.pi / wn
        while len(turning) < 8:
            t_last, x_last = turning[-1]
            turning.append((t_last + T_half, -x_last))

        def x_fun(tt):
            tt = np.asarray(tt, dtype=float)
            out = x0 * np.cos(wn * tt) + v0 / wn * np.sin(wn * tt)
            return np.where(tt < 0, np.nan, out)

        def v_fun(tt):
            tt = np.asarray(tt, dtype=float)
            out = -x0 * wn * np.sin(wn * tt) + v0 * np.cos(wn * tt)
            return np.where(tt < 0, np.nan, out)
    else:
        starts = np.array([sg["t0"] for sg in segments])
        cs = np.array([sg["center"] for sg in segments])
        xs = np.array([sg["x_start"] for sg in segments])
        vs = np.array([sg["v_start"] for sg in segments])

        def _eval(tt, which):
            tt = np.asarray(tt, dtype=float)
            out = np.full(tt.shape, np.nan)
            if which == "x":
                out[tt >= stop_time] = rest
            else:
                out[tt >= stop_time] = 0.0
            moving = (tt >= 0) & (tt < stop_time)
            if np.any(moving) and len(segments):
                tm = tt[moving]
                i = np.clip(np.searchsorted(starts, tm, side="right") - 1,
                            0, len(segments) - 1)
                tau = tm - starts[i]
                co, si = np.cos(wn * tau), np.sin(wn * tau)
                if which == "x":
                    out[moving] = cs[i] + (xs[i] - cs[i]) * co + vs[i] / wn * si
                else:
                    out[moving] = -(xs[i] - cs[i]) * wn * si + vs[i] * co
            return out if out.ndim else float(out)

        def x_fun(tt):
            return _eval(tt, "x")

        def v_fun(tt):
            return _eval(tt, "v")

    return dict(
        wn=wn,
        turning_points=turning,
        decrement_per_cycle=4.0 * Fk / k,
        decrement_per_half_cycle=2.0 * Fk / k,
        stop_time=stop_time,
        rest_position=rest,
        segments=segments,
        stick_band=band,
        x=x_fun,
        v=v_fun,
    )


# ---------------------------------------------------------------------------
# (b) simple pendulum period
# ---------------------------------------------------------------------------

def pendulum_period(l, g, theta0):
    r"""Exact period of a simple pendulum released from rest at theta0.

    Energy: (1/2) m l^2 theta'^2 = m g l (cos theta - cos theta0), so
    dt = dtheta / sqrt((2g/l)(cos theta - cos theta0)) and, by the four-fold
    symmetry of the swing,

        T = 4 sqrt(l/(2g)) \int_0^{theta0} dtheta / sqrt(cos theta - cos theta0).

    With cos theta = 1 - 2 sin^2(theta/2), k = sin(theta0/2) and the
    substitution sin(theta/2) = k sin(phi) this becomes

        T = 4 sqrt(l/g) \int_0^{pi/2} dphi / sqrt(1 - k^2 sin^2 phi)
          = 4 sqrt(l/g) K(k),

    K the complete elliptic integral of the first kind with MODULUS k.
    scipy.special.ellipk takes the PARAMETER m = k^2, hence ellipk(k**2).
    Small-angle limit: K(0) = pi/2 gives 2 pi sqrt(l/g).

    theta0 in radians, |theta0| < pi (at pi the period is infinite).
    """
    th = abs(float(theta0))
    if th >= math.pi:
        return math.inf
    kmod = math.sin(th / 2.0)
    return 4.0 * math.sqrt(l / g) * float(special.ellipk(kmod * kmod))


def pendulum_period_quadrature(l, g, theta0):
    r"""Pendulum period by direct numerical quadrature of the energy integral
    (a route independent of the elliptic-integral reduction).

        T = 4 sqrt(l/(2g)) \int_0^{theta0} dtheta / sqrt(cos theta - cos theta0)

    The 1/sqrt endpoint singularity at theta0 is removed with
    theta = theta0 sin(phi), dtheta = theta0 cos(phi) dphi, and the
    difference of cosines is written as a product to avoid cancellation:

        cos theta - cos theta0 = 2 sin((theta0+theta)/2) sin((theta0-theta)/2),
        theta0 - theta = theta0 (1 - sin phi) = 2 theta0 sin^2(u),
        cos phi = 2 sin(u) cos(u),   u = pi/4 - phi/2.

    The integrand theta0 * 2 sin u cos u / sqrt(2 sin((theta0+theta)/2)
    sin(theta0 sin^2 u)) is smooth on [0, pi/2] (finite limit
    sqrt(2 theta0 / sin theta0) at phi = pi/2) and is integrated with
    adaptive Gauss-Kronrod (scipy.integrate.quad).
    """
    th0 = abs(float(theta0))
    if th0 == 0.0:
        return 2.0 * math.pi * math.sqrt(l / g)
    if th0 >= math.pi:
        return math.inf

    def integrand(phi):
        u = math.pi / 4.0 - phi / 2.0
        su, cu = math.sin(u), math.cos(u)
        theta = th0 * math.sin(phi)
        num = th0 * 2.0 * su * cu
        den = math.sqrt(2.0 * math.sin(0.5 * (th0 + theta)) * math.sin(th0 * su * su))
        if den == 0.0:  # only at phi = pi/2 exactly: use the limit
            return th0 * math.sqrt(2.0 / (th0 * math.sin(th0)))
        return num / den

    val, _ = integrate.quad(integrand, 0.0, math.pi / 2.0, epsabs=0.0,
                            epsrel=1e-13, limit=200)
    return 4.0 * math.sqrt(l / (2.0 * g)) * val


def pendulum_period_integrated(l, g, theta0, steps_per_period=2000):
    """Pendulum period by the hand-written fixed-step RK4 with zero-crossing
    detection (third route): theta'' = -(g/l) sin theta from (theta0, 0); the
    period is the time between the first and second crossings of theta
    through 0 in the same direction."""
    th0 = float(theta0)
    T_guess = pendulum_period(l, g, th0) if abs(th0) < math.pi else None
    h = T_guess / steps_per_period
    f = lambda x, v: (v, -(g / l) * math.sin(x))  # noqa: E731
    t1, t2 = _rk4_crossing_times(f, th0, 0.0, h, 2, 3 * steps_per_period)
    return t2 - t1


# ---------------------------------------------------------------------------
# (c) Torricelli tank (fluid capacitor draining through an orifice)
# ---------------------------------------------------------------------------

def tank_level(t, h0, A, Cd, a, g):
    r"""Level h(t) of an open tank (cross-section A, initial level h0)
    draining through an orifice of area a, discharge coefficient Cd.

    Physics: volume balance A h' = -Q, orifice (Torricelli/Bernoulli)
    Q = Cd a sqrt(2 g h).  Since d(sqrt h)/dt = h'/(2 sqrt h),

        d(sqrt h)/dt = -Cd a sqrt(2g) / (2A)  =: -beta   (constant),

    so sqrt(h) falls linearly:  h(t) = (sqrt(h0) - beta t)^2 for
    0 <= t <= t_empty = sqrt(h0)/beta, and h = 0 afterwards (the
    non-Lipschitz sqrt lets the tank empty in finite time).
    Vectorised over t.
    """
    t = np.asarray(t, dtype=float)
    beta = Cd * a * math.sqrt(2.0 * g) / (2.0 * A)
    s = math.sqrt(h0) - beta * t
    out = np.where(s > 0, s * s, 0.0)
    return out if out.ndim else float(out)


def tank_pressure(t, P0, C, Cd, a, rho):
    r"""Bottom gauge pressure P(t) of the same tank in linear-graph form.

    The tank is a fluid capacitor: V = A h, P = rho g h, so
    Q_C = dV/dt = (A/(rho g)) dP/dt = C dP/dt with C = A/(rho g).
    The orifice is a nonlinear fluid resistor from the bottom node to
    ambient (P = 0):  Q = Cd a sqrt(2 P / rho).  Continuity at the bottom
    node (no inflow): C P' + Q = 0, i.e.

        P' = -(Cd a / C) sqrt(2/rho) sqrt(P).

    As for the level, d(sqrt P)/dt = P'/(2 sqrt P) = -Cd a sqrt(2/rho)/(2C):

        P(t) = (sqrt(P0) - Cd a sqrt(2/rho) t / (2C))^2  until empty, 0 after.

    With P = rho g h and C = A/(rho g) this is identical to tank_level.
    Vectorised over t.
    """
    t = np.asarray(t, dtype=float)
    gamma = Cd * a * math.sqrt(2.0 / rho) / (2.0 * C)
    s = math.sqrt(P0) - gamma * t
    out = np.where(s > 0, s * s, 0.0)
    return out if out.ndim else float(out)


def tank_empty_time_level(h0, A, Cd, a, g):
    """t_empty = sqrt(h0)/beta = (2A sqrt(h0))/(Cd a sqrt(2g))
    = (A/(Cd a)) sqrt(2 h0 / g)."""
    return 2.0 * A * math.sqrt(h0) / (Cd * a * math.sqrt(2.0 * g))


def tank_empty_time_pressure(P0, C, Cd, a, rho):
    """t_empty = 2 C sqrt(P0) / (Cd a sqrt(2/rho)) = C sqrt(2 rho P0)/(Cd a)."""
    return 2.0 * C * math.sqrt(P0) / (Cd * a * math.sqrt(2.0 / rho))


def tank_empty_time(*, Cd, a, h0=None, A=None, g=None, P0=None, C=None, rho=None):
    """Empty time in either parameterisation (keyword-only):

    tank_empty_time(h0=..., A=..., Cd=..., a=..., g=...)        level form
    tank_empty_time(P0=..., C=..., Cd=..., a=..., rho=...)      pressure form
    """
    if h0 is not None and A is not None and g is not None:
        return tank_empty_time_level(h0, A, Cd, a, g)
    if P0 is not None and C is not None and rho is not None:
        return tank_empty_time_pressure(P0, C, Cd, a, rho)
    raise TypeError("give (h0, A, g) or (P0, C, rho) together with Cd, a")


def tank_inflow_equilibrium(Q_in, Cd, a, rho, *, C=None, A=None, g=None):
    r"""Operating point and linearisation of the tank with constant inflow.

    Continuity at the bottom node: C P' = Q_in - Cd a sqrt(2P/rho).
    Equilibrium P' = 0:  Q_in = Cd a sqrt(2P*/rho)  =>

        P* = (rho/2) (Q_in/(Cd a))^2,      h* = P*/(rho g) = (Q_in/(Cd a))^2/(2g).

    Linearised orifice resistance (slope of the P-Q law at the operating
    point):  Q = Cd a sqrt(2/rho) P^(1/2)  =>  dQ/dP = Q/(2P), so

        R_lin = dP/dQ |* = 2 P* / Q_in,

    and the linearised system  C dp/dt = -p/R_lin  has tau = R_lin C
    (= 2 A h*/Q_in in level variables, since C = A/(rho g)).

    C is the capacitance; alternatively give A and g (then C = A/(rho g)).
    Returns dict P_star, h_star (None without g), R_lin, C, tau, Q_in.
    """
    if C is None:
        if A is None or g is None:
            raise TypeError("give C, or A and g")
        C = A / (rho * g)
    P_star = 0.5 * rho * (Q_in / (Cd * a)) ** 2
    R_lin = 2.0 * P_star / Q_in
    h_star = P_star / (rho * g) if g is not None else None
    return dict(P_star=P_star, h_star=h_star, R_lin=R_lin, C=C,
                tau=R_lin * C, Q_in=Q_in)


def tank_inflow_time_to_level(h, h0, A, Cd, a, g, Q_in):
    r"""Exact (implicit) solution of the filling/draining tank with constant
    inflow: time for the level to go from h0 to h.

    A h' = Q_in - K sqrt(h), K = Cd a sqrt(2g).  With u = sqrt(h),
    h' = 2 u u', so dt = 2A u du / (Q_in - K u).  Using
    u/(Q_in - K u) = -1/K + (Q_in/K)/(Q_in - K u) and u* = Q_in/K = sqrt(h*):

        t(h) = (2A/K) [ (u0 - u) - u* ln((u* - u)/(u* - u0)) ].

    Valid when h and h0 lie on the same side of h* (the level approaches h*
    monotonically and reaches it only as t -> inf; near h* this gives
    u* - u ~ exp(-t K/(2A u*)), i.e. the linear time constant
    tau = 2A u*/K = 2 A h*/Q_in).  Q_in = 0 reduces to the draining law.
    """
    K = Cd * a * math.sqrt(2.0 * g)
    u, u0 = np.sqrt(np.asarray(h, dtype=float)), math.sqrt(h0)
    us = Q_in / K
    if Q_in == 0:
        out = (2.0 * A / K) * (u0 - u)
    else:
        out = (2.0 * A / K) * ((u0 - u) - us * np.log((us - u) / (us - u0)))
    return out if np.ndim(out) else float(out)


def tank_f_pressure(P, Q_in, C, Cd, a, rho):
    """State equation of the tank in pressure form: P' = (Q_in - Cd a sqrt(2P/rho))/C."""
    return (Q_in - Cd * a * math.sqrt(2.0 * max(P, 0.0) / rho)) / C


def tank_jacobian(Q_in, C, Cd, a, rho):
    r"""Hand Jacobian (1x1) of P' = (Q_in - Cd a sqrt(2P/rho))/C at P*.

    d/dP [Cd a sqrt(2/rho) P^(1/2)] = Cd a sqrt(2/rho) / (2 sqrt(P)), so at
    P* (where Cd a sqrt(2P*/rho) = Q_in) it equals Q_in/(2P*) = 1/R_lin and

        A = [[ -1/(R_lin C) ]] = [[ -1/tau ]],  eigenvalue -1/tau < 0 (stable).
    """
    eq = tank_inflow_equilibrium(Q_in, Cd, a, rho, C=C)
    P = eq["P_star"]
    J = np.array([[-Cd * a * math.sqrt(2.0 / rho) / (2.0 * math.sqrt(P)) / C]])
    eig = np.linalg.eigvals(J)
    return dict(eq, A=J, eigenvalues=eig, stability=classify_stability(eig))


# ---------------------------------------------------------------------------
# (d) first-order mass-damper with kinetic friction (the course's model)
# ---------------------------------------------------------------------------

def kinetic_friction_step(M, b, F, Fk, Fs=None):
    r"""Mass M with viscous damper b to ground and dry friction (Fk, Fs),
    at rest for t < 0, step force F applied at t = 0.

    Breakaway: at rest the friction can hold up to Fs, so the mass moves
    only if |F| > Fs (if |F| <= Fs it never moves: v = x = 0).
    While moving in direction s = sign(F) (it never reverses: the net drive
    |F| - Fk > 0), friction is the constant force source -s Fk (the course's
    linear-graph model: a force source opposing the known motion):

        M v' = F - b v - s Fk,    v(0) = 0
        v(t) = (F - s Fk)/b (1 - exp(-b t/M)),    x(t) = v_ss (t - tau (1 - e^{-t/tau}))

    with v_ss = (F - s Fk)/b and tau = M/b.  For b = 0 the limit is
    v = (F - s Fk) t / M.  Fs defaults to Fk.

    Returns dict moves, direction, v_ss, tau, v(t), x(t) (vectorised, 0 for
    t < 0).
    """
    if Fs is None:
        Fs = Fk
    if Fs < Fk or Fk < 0:
        raise ValueError("need 0 <= Fk <= Fs")
    moves = abs(F) > Fs
    s = _sign(F) if moves else 0.0
    Fnet = F - s * Fk if moves else 0.0
    tau = M / b if b > 0 else math.inf
    v_ss = Fnet / b if b > 0 else (math.inf * _sign(Fnet) if Fnet else 0.0)

    def v_fun(t):
        t = np.maximum(np.asarray(t, dtype=float), 0.0)
        if b > 0:
            out = Fnet / b * (-np.expm1(-b * t / M))
        else:
            out = Fnet * t / M
        return out if np.ndim(out) else float(out)

    def x_fun(t):
        t = np.maximum(np.asarray(t, dtype=float), 0.0)
        if b > 0:
            out = Fnet / b * (t + (M / b) * np.expm1(-b * t / M))
        else:
            out = 0.5 * Fnet * t * t / M
        return out if np.ndim(out) else float(out)

    return dict(moves=moves, direction=s, v_ss=v_ss, tau=tau, v=v_fun, x=x_fun)


def kinetic_friction_coast(M, b, v0, Fk, Fs=None):
    r"""Mass M, damper b, dry friction (Fk, Fs), no applied force (F = 0),
    initial velocity v0 != 0 (direction s = sign(v0)).

    While moving: M v' = -b v - s Fk.  With the constant-source friction
    model this linear ODE has the solution (for s = +1)

        v_model(t) = (v0 + Fk/b) exp(-b t/M) - Fk/b,

    which reaches zero at

        t* = (M/b) ln(1 + b |v0| / Fk)        (b -> 0: t* = M |v0| / Fk)

    after travelling x* = (M/b) v0 - s (Fk/b) t* (from integrating v_model;
    (v0 + Fk/b)(1 - e^{-b t*/M}) = v0).  At t* the mass is at rest with
    applied force |F| = 0 <= Fs, so real dry friction holds it there:
    v_true = 0, x_true = x* for t >= t*.  The constant-source model cannot
    switch the friction off and wrongly continues to v_model -> -s Fk/b
    (moving backwards, pushed by "friction").

    Returns dict t_star, x_star, v_model(t), x_model(t), v_true(t), x_true(t),
    v_model_final (= -s Fk/b).
    """
    if Fs is None:
        Fs = Fk
    s = _sign(v0)
    av0 = abs(v0)
    if Fk > 0:
        t_star = (M / b) * math.log1p(b * av0 / Fk) if b > 0 else M * av0 / Fk
    else:
        t_star = math.inf  # pure viscous: approaches 0 only asymptotically
    if b > 0:
        x_star = (M / b) * v0 - s * (Fk / b) * t_star if Fk > 0 else (M / b) * v0
    else:
        x_star = v0 * t_star - 0.5 * s * Fk * t_star ** 2 / M

    def v_model(t):
        t = np.maximum(np.asarray(t, dtype=float), 0.0)
        if b > 0:
            out = s * ((av0 + Fk / b) * np.exp(-b * t / M) - Fk / b)
        else:
            out = s * (av0 - Fk * t / M)
        return out if np.ndim(out) else float(out)

    def x_model(t):
        t = np.maximum(np.asarray(t, dtype=float), 0.0)
        if b > 0:
            out = s * ((av0 + Fk / b) * (M / b) * (-np.expm1(-b * t / M)) - Fk / b * t)
        else:
            out = s * (av0 * t - 0.5 * Fk * t * t / M)
        return out if np.ndim(out) else float(out)

    def v_true(t):
        t = np.asarray(t, dtype=float)
        out = np.where(t < t_star, v_model(t), 0.0)
        return out if out.ndim else float(out)

    def x_true(t):
        t = np.asarray(t, dtype=float)
        out = np.where(t < t_star, x_model(t), x_star)
        return out if out.ndim else float(out)

    return dict(t_star=t_star, x_star=x_star, v_model=v_model, x_model=x_model,
                v_true=v_true, x_true=x_true,
                v_model_final=(-s * Fk / b if b > 0 else -s * math.inf))


# ---------------------------------------------------------------------------
# (e) Duffing oscillator period
# ---------------------------------------------------------------------------

def _duffing_check(m, k, k3, x0):
    if m <= 0:
        raise ValueError("need m > 0")
    x0 = abs(float(x0))
    if x0 == 0.0:
        if k <= 0:
            raise ValueError("x0 = 0 needs k > 0 (small-amplitude limit)")
        return x0
    if min(k + 0.5 * k3 * x0 * x0, k + k3 * x0 * x0) <= 0:
        raise ValueError("released at x0 the motion is not a symmetric "
                         "oscillation between -x0 and x0 (need k + k3 x0^2/2 > 0 "
                         "and k + k3 x0^2 > 0)")
    return x0


def duffing_period(m, k, k3, x0):
    r"""Exact period of m x'' + k x + k3 x^3 = 0 released from rest at x0.

    Energy: (1/2) m x'^2 + V(x) = V(x0), V = k x^2/2 + k3 x^4/4, and the
    motion is symmetric in x and in t, so

        T = 4 \int_0^{x0} dx / sqrt((2/m)(V(x0) - V(x))).

    Substituting x = x0 sin(phi), dx = x0 cos(phi) dphi:

        V(x0) - V(x) = (k x0^2/2)(1 - sin^2) + (k3 x0^4/4)(1 - sin^4)
                     = cos^2(phi) [k x0^2/2 + k3 x0^4 (1 + sin^2 phi)/4],

    the cos(phi) cancels (endpoint singularity removed) and

        T = 4 \int_0^{pi/2} dphi / sqrt(k/m + k3 x0^2 (1 + sin^2 phi)/(2m)),

    a smooth integral done by adaptive quadrature.  Valid (a symmetric
    oscillation between +-x0) when the bracket is positive for all phi:
    k + k3 x0^2/2 > 0 and k + k3 x0^2 > 0 (softening springs: x0 inside the
    well; double-well k < 0: energy above the hump).  x0 = 0 gives the
    linear 2 pi sqrt(m/k).
    """
    x0 = _duffing_check(m, k, k3, x0)
    if x0 == 0.0:
        return 2.0 * math.pi * math.sqrt(m / k)
    q = k3 * x0 * x0 / (2.0 * m)
    f = lambda phi: 1.0 / math.sqrt(k / m + q * (1.0 + math.sin(phi) ** 2))  # noqa: E731
    val, _ = integrate.quad(f, 0.0, math.pi / 2.0, epsabs=0.0, epsrel=1e-13,
                            limit=200)
    return 4.0 * val


def duffing_period_elliptic(m, k, k3, x0):
    r"""Same period in closed form.  In the quadrature of duffing_period,
    sin^2 = 1 - cos^2 and phi -> pi/2 - phi give the bracket
    (k + k3 x0^2)(1 - m_e sin^2 phi)/m with m_e = k3 x0^2/(2(k + k3 x0^2)):

        T = 4 sqrt(m/(k + k3 x0^2)) K(m_e)      (K with PARAMETER m_e,
                                                 scipy.special.ellipk(m_e))

    m_e < 0 for softening springs (scipy's ellipk accepts m < 0).
    """
    x0 = _duffing_check(m, k, k3, x0)
    ks = k + k3 * x0 * x0
    me = k3 * x0 * x0 / (2.0 * ks)
    return 4.0 * math.sqrt(m / ks) * float(special.ellipk(me))


def duffing_period_integrated(m, k, k3, x0, steps_per_period=2000):
    """Duffing period by the hand-written fixed-step RK4 (no scipy) with
    zero-crossing detection: integrate (x, v)' = (v, -(k x + k3 x^3)/m) from
    (x0, 0), locate the first two crossings of x through 0 in the same
    direction (at T/4 and 5T/4) by bisection on a partial RK4 step, and
    return their difference.  The step is T_est/steps_per_period with the
    harmonic-balance estimate T_est = 2 pi sqrt(m/(k + 3 k3 x0^2/4))."""
    x0f = float(x0)
    _duffing_check(m, k, k3, x0f)
    keff = k + 0.75 * k3 * x0f * x0f
    if keff <= 0:
        keff = abs(k) + abs(k3) * x0f * x0f
    h = 2.0 * math.pi * math.sqrt(m / keff) / steps_per_period
    f = lambda x, v: (v, -(k * x + k3 * x * x * x) / m)  # noqa: E731
    t1, t2 = _rk4_crossing_times(f, x0f, 0.0, h, 2, 20 * steps_per_period)
    return t2 - t1


# ---------------------------------------------------------------------------
# (f) hand Jacobians
# ---------------------------------------------------------------------------

def classify_stability(eigs, tol=1e-12):
    """'asymptotically stable' if every Re(lambda) < 0, 'unstable' if any
    Re(lambda) > 0, else 'marginal' (linearisation inconclusive)."""
    eigs = np.atleast_1d(np.asarray(eigs))
    scale = max(1.0, float(np.max(np.abs(eigs)))) if eigs.size else 1.0
    re = eigs.real
    if np.any(re > tol * scale):
        return "unstable"
    if np.all(re < -tol * scale):
        return "asymptotically stable"
    return "marginal"


def pendulum_f_theta(state, m, l, g, B):
    """Pendulum as a torsional spring T = m g l sin(theta) on an inertia
    J = m l^2 with rotational damper B, states (theta, Omega):
    theta' = Omega,  Omega' = (-m g l sin(theta) - B Omega)/J."""
    th, Om = state
    J = m * l * l
    return np.array([Om, (-m * g * l * math.sin(th) - B * Om) / J])


def pendulum_f_linear_graph(state, m, l, g, B, branch=1.0):
    r"""Pendulum in linear-graph state variables (Omega_J, T_K).

    Inertia (A-type, across variable Omega):  J Omega' = -T_K - B Omega
    (continuity at the inertia node: spring torque and damper torque
    B Omega both flow out of it).
    Nonlinear torsional spring (T-type, through variable T_K):
    T_K = m g l sin(theta), theta' = Omega, so T_K' = m g l cos(theta) Omega.
    cos(theta) is not a single-valued function of T_K: on the branch
    containing the equilibrium, cos(theta) = branch * sqrt(1 - (T_K/mgl)^2)
    with branch = +1 near theta = 0 (hanging) and -1 near theta = pi
    (inverted), so

        T_K' = branch * Omega * sqrt((m g l)^2 - T_K^2).
    """
    Om, T = state
    J = m * l * l
    mgl = m * g * l
    return np.array([(-T - B * Om) / J,
                     branch * Om * math.sqrt(max(mgl * mgl - T * T, 0.0))])


def pendulum_jacobian_theta(m, l, g, B, theta, Omega=0.0):
    """Hand Jacobian of pendulum_f_theta at (theta, Omega):
    [[0, 1], [-(m g l cos theta)/J, -B/J]]  (J = m l^2)."""
    J = m * l * l
    return np.array([[0.0, 1.0],
                     [-m * g * l * math.cos(theta) / J, -B / J]])


def pendulum_jacobian_linear_graph(m, l, g, B, Omega, T_K, branch=1.0):
    r"""Hand Jacobian of pendulum_f_linear_graph at (Omega, T_K):

        d(Omega')/dOmega = -B/J,      d(Omega')/dT_K = -1/J,
        d(T_K')/dOmega   = branch sqrt((mgl)^2 - T_K^2)   (= m g l cos theta),
        d(T_K')/dT_K     = -branch Omega T_K / sqrt((mgl)^2 - T_K^2).
    """
    J = m * l * l
    mgl = m * g * l
    r = math.sqrt(mgl * mgl - T_K * T_K)
    return np.array([[-B / J, -1.0 / J],
                     [branch * r, -branch * Omega * T_K / r]])


def pendulum_jacobian(m, l, g, B, theta_star):
    r"""Linearisation of the damped pendulum about an equilibrium
    theta_star (0 = hanging down, pi = inverted), in linear-graph states
    (Omega_J, T_K).  At an equilibrium Omega* = 0, T_K* = m g l sin(theta*)
    = 0 and

        A = [[-B/J, -1/J], [K_lin, 0]],    K_lin = dT/dtheta = m g l cos(theta*)

    (the linearised torsional stiffness: +mgl down, -mgl up).
    det(sI - A) = s^2 + (B/J) s + K_lin/J, J = m l^2:
      down: s^2 + (B/J)s + g/l -> Re(s) < 0 for B > 0: stable
            (B = 0: s = +-j sqrt(g/l), marginal: linearisation inconclusive;
            the undamped nonlinear pendulum is in fact stable but not
            asymptotically)
      up:   s^2 + (B/J)s - g/l -> one positive real root: unstable (saddle).

    Returns dict A (linear-graph states), A_theta (states (theta, Omega)),
    K_lin, J, eigenvalues, char_poly [1, B/J, K_lin/J], stability.
    """
    J = m * l * l
    K_lin = m * g * l * math.cos(theta_star)
    A = np.array([[-B / J, -1.0 / J], [K_lin, 0.0]])
    eig = np.linalg.eigvals(A)
    return dict(A=A, A_theta=pendulum_jacobian_theta(m, l, g, B, theta_star),
                K_lin=K_lin, J=J, eigenvalues=eig,
                char_poly=np.array([1.0, B / J, K_lin / J]),
                stability=classify_stability(eig))


def hardening_equilibrium(k, k3, F0):
    r"""Real root x* of k x + k3 x^3 = F0 (static equilibrium of a mass on a
    hardening spring F = k x + k3 x^3 under constant force F0).

    For k3 > 0, k > 0 the cubic x^3 + p x + q = 0 (p = k/k3 > 0,
    q = -F0/k3) is strictly increasing: exactly one real root.  Cardano in
    the cancellation-free hyperbolic form:

        x* = -2 sqrt(p/3) sinh( (1/3) arsinh( (3q/(2p)) sqrt(3/p) ) )
           =  2 sqrt(k/(3k3)) sinh( (1/3) arsinh( (3F0/(2k)) sqrt(3k3/k) ) ).

    (Check: with x = 2 sqrt(p/3) sinh(w), x^3 + p x = 2 (p/3)^{3/2}
    (4 sinh^3 w + 3 sinh w) = 2 (p/3)^{3/2} sinh(3w).)
    Special cases: k3 = 0 -> F0/k; k = 0 -> cbrt(F0/k3).  For a softening
    spring (k3 < 0) the root in the central well (smallest |x|, sign of F0)
    is returned via numpy.roots, or ValueError if F0 exceeds the peak force.
    """
    if k3 == 0:
        return F0 / k
    if k == 0:
        return math.copysign(abs(F0 / k3) ** (1.0 / 3.0), F0 / k3)
    if k3 > 0 and k > 0:
        arg = (3.0 * F0 / (2.0 * k)) * math.sqrt(3.0 * k3 / k)
        return 2.0 * math.sqrt(k / (3.0 * k3)) * math.sinh(math.asinh(arg) / 3.0)
    roots = np.roots([k3, 0.0, k, -F0])
    real = [r.real for r in roots if abs(r.imag) <= 1e-9 * (1 + abs(r))]
    if k > 0:
        real = [r for r in real if k + 3 * k3 * r * r > 0]  # in the central well
    if not real:
        raise ValueError("no equilibrium in the central well")
    return min(real, key=abs)


def hardening_damper_f(state, m, k, k3, c2, F0):
    """Mass with hardening spring F = k x + k3 x^3 and quadratic damper
    F = c2 v|v| to ground, constant force F0; states (x, v):
    x' = v,  v' = (F0 - k x - k3 x^3 - c2 v|v|)/m."""
    x, v = state
    return np.array([v, (F0 - k * x - k3 * x ** 3 - c2 * v * abs(v)) / m])


def hardening_damper_jacobian(m, k, k3, c2, F0, x=None, v=0.0):
    r"""Hand Jacobian of hardening_damper_f, at the equilibrium by default.

    d(v|v|)/dv = 2|v| (v|v| = v^2 for v > 0, -v^2 for v < 0), so

        J(x, v) = [[0, 1], [-(k + 3 k3 x^2)/m, -2 c2 |v|/m]].

    At the equilibrium (x*, 0): J = [[0, 1], [-k_lin/m, 0]] with the
    tangent stiffness k_lin = k + 3 k3 x*^2; eigenvalues +-j sqrt(k_lin/m):
    the quadratic damper has zero slope at v = 0, so the linearisation has
    NO damping and is only marginally stable (inconclusive; the nonlinear
    system is asymptotically stable, the energy decaying like c2|v|^3).

    Returns dict x_star, k_lin, A, eigenvalues, stability.
    """
    x_star = hardening_equilibrium(k, k3, F0)
    xx = x_star if x is None else x
    k_lin = k + 3.0 * k3 * xx * xx
    A = np.array([[0.0, 1.0], [-k_lin / m, -2.0 * c2 * abs(v) / m]])
    eig = np.linalg.eigvals(A)
    return dict(x_star=x_star, k_lin=k_lin, A=A, eigenvalues=eig,
                stability=classify_stability(eig))


def hardening_damper_f_linear_graph(state, m, k, k3, c2, F0):
    """Same system in linear-graph states (v_m, F_K): m v' = F0 - F_K - c2 v|v|,
    F_K' = (k + 3 k3 x^2) v with x = x(F_K) the (unique, k, k3 >= 0) inverse
    of F_K = k x + k3 x^3."""
    v, FK = state
    x = hardening_equilibrium(k, k3, FK)
    return np.array([(F0 - FK - c2 * v * abs(v)) / m, (k + 3 * k3 * x * x) * v])


def hardening_damper_jacobian_linear_graph(m, k, k3, c2, F0):
    """Hand Jacobian in states (v_m, F_K) at the equilibrium v = 0, F_K = F0:
    [[-2c2|v|/m, -1/m], [k_lin, 0]] = [[0, -1/m], [k_lin, 0]]
    (dF_K'/dF_K = 6 k3 x v dx/dF_K = 0 at v = 0)."""
    x_star = hardening_equilibrium(k, k3, F0)
    k_lin = k + 3.0 * k3 * x_star ** 2
    return np.array([[0.0, -1.0 / m], [k_lin, 0.0]])


# ---------------------------------------------------------------------------
# (g) event-driven stick-slip reference integrator
# ---------------------------------------------------------------------------

@dataclass
class StickSlipResult:
    """Result of stick_slip_reference.  Unpacks as ``t, x, v, events``.

    t, x, v      numpy arrays on the grid j*dt plus every event instant
    events       list of (time, 'stick'|'slip'): the mode that STARTS at that
                 time.  The first entry is the initial mode at t = 0.  A v = 0
                 reversal (slip continues in the other direction) is recorded
                 as a new 'slip' event, so for free vibration the event times
                 are exactly the turning-point times.
    event_states list of (time, mode, x, direction) for the same events
                 (direction +1/-1 for slip, 0 for stick).
    """
    t: np.ndarray
    x: np.ndarray
    v: np.ndarray
    events: List[Tuple[float, str]]
    event_states: list = field(default_factory=list)

    def __iter__(self):
        return iter((self.t, self.x, self.v, self.events))


def stick_slip_reference(m, k, Fk, Fs, drive: Callable[[float], float], *,
                         x0=0.0, v0=0.0, t_end=10.0, dt=1e-3, b=0.0,
                         max_events=100000):
    r"""Event-driven simulation of a mass on a spring to ground with dry
    friction against ground, driven by a force F(t) = drive(t).

    Model (positive force accelerates +x):
      slip (v != 0, direction s = sign(v)):
          m x'' = F(t) - k x - b v - s Fk
      stick (v = 0): x constant while the friction force needed to hold it,
          F(t) - k x, satisfies |F(t) - k x| <= Fs.
    (b is an optional viscous damper to ground, default 0; with k = 0 this
    is the course's first-order mass-damper-friction system.)

    Scheme (written from scratch):
      * fixed-step classical RK4 between the grid points j*dt with the
        friction direction s frozen during a slip segment;
      * slip -> v = 0 event: if s*v changes sign in a step, the instant is
        located by bisection on the length tau of a partial RK4 step from the
        start of that step (accuracy of RK4 itself); there v := 0 and
          |F - k x| <= Fs  -> 'stick'
          otherwise        -> 'slip' in the direction s = sign(F - k x)
        (a reversal; it cannot continue the same way since s*v was
        decreasing, which means s(F - k x) < Fk <= Fs);
      * stick -> slip event: g(t) = |F(t) - k x| - Fs is checked at every
        grid point; a positive value is bracketed and the exit time found by
        bisection on t (evaluating drive directly), slip starting in
        direction sign(F - k x).  Excursions of F shorter than dt between two
        grid points are not resolved.

    Returns StickSlipResult (unpacks as ``t, x, v, events``).
    """
    m, k, Fk, Fs, b = map(float, (m, k, Fk, Fs, b))
    if Fs < Fk or Fk < 0:
        raise ValueError("need 0 <= Fk <= Fs")
    F = drive
    ts, xs, vs = [0.0], [float(x0)], [float(v0)]
    events: List[Tuple[float, str]] = []
    estates = []
    t, x, v = 0.0, float(x0), float(v0)

    def decide_at_rest(tt, xx):
        net = F(tt) - k * xx
        if abs(net) <= Fs:
            return "stick", 0.0
        return "slip", _sign(net)

    if v == 0.0:
        mode, s = decide_at_rest(0.0, x)
    else:
        mode, s = "slip", _sign(v)
    events.append((0.0, mode))
    estates.append((0.0, mode, x, s))

    j = 1
    small = 1e-12 * dt
    while t < t_end:
        tt = min(j * dt, t_end)
        if tt - t <= small:  # an event landed on this grid point
            j += 1
            if tt >= t_end:
                break
            continue
        h = tt - t
        if mode == "stick":
            gfun = lambda q: abs(F(q) - k * x) - Fs  # noqa: E731
            if gfun(tt) <= 0:
                t = tt
                ts.append(t); xs.append(x); vs.append(0.0)
                j += 1
                continue
            # exit from the stick band inside (t, tt]: bisection on time
            lo, hi = t, tt
            for _ in range(200):
                mid = 0.5 * (lo + hi)
                if mid <= lo or mid >= hi:
                    break
                if gfun(mid) > 0:
                    hi = mid
                else:
                    lo = mid
            t = hi
            s = _sign(F(t) - k * x)
            mode = "slip"
            ts.append(t); xs.append(x); vs.append(0.0)
            events.append((t, mode)); estates.append((t, mode, x, s))
        else:
            ss = s
            f = lambda q, xx, vv: (vv, (F(q) - k * xx - b * vv - ss * Fk) / m)  # noqa: E731
            xn, vn = _rk4(f, t, x, v, h)
            if ss * vn > 0:
                t, x, v = tt, xn, vn
                ts.append(t); xs.append(x); vs.append(v)
                j += 1
                continue
            t_seg0, x_seg0, v_seg0 = t, x, v
            g = lambda tau: ss * _rk4(f, t_seg0, x_seg0, v_seg0, tau)[1]  # noqa: E731
            if ss * v_seg0 <= 0:
                # slip just started from rest but the very first step already
                # reverses: only possible in the degenerate Fs == Fk limit;
                # hold the mass for this step instead of looping forever.
                t = tt
                v = 0.0
                mode, s = "stick", 0.0
                ts.append(t); xs.append(x); vs.append(0.0)
                events.append((t, mode)); estates.append((t, mode, x, 0.0))
                j += 1
                continue
            lo, hi = _bisect(g, 0.0, h)
            tau = 0.5 * (lo + hi)
            x = _rk4(f, t_seg0, x_seg0, v_seg0, tau)[0]
            t, v = t_seg0 + tau, 0.0
            mode, s = decide_at_rest(t, x)
            ts.append(t); xs.append(x); vs.append(0.0)
            events.append((t, mode)); estates.append((t, mode, x, s))
        if len(events) > max_events:
            raise RuntimeError("max_events exceeded")
    return StickSlipResult(np.array(ts), np.array(xs), np.array(vs), events, estates)
