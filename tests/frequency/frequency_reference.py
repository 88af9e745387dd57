"""Hand-derived frequency-response references (issue 29), independent of symdyn.

Every function here is written from a textbook formula (cited in its docstring) or
from equations of motion derived by hand in the docstring; nothing imports symdyn.
The tests in this folder compare the engine's JSON ``frequency_response`` with them,
and ``test_reference_frequency.py`` also checks the functions against each other
(a closed form against a bisection or a matrix solve of the same physics).

Conventions: ``w`` is the angular frequency in rad/s; ``G(w)`` returns the complex
value G(jw); magnitudes in dB are ``20 log10 |G|``; phases in degrees.
"""

from __future__ import annotations

import math
from typing import Callable, Sequence

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

SQRT2 = math.sqrt(2.0)


# -- first order ----------------------------------------------------------------

def lag(w, K: float, tau: float):
    """First-order lag G(jw) = K / (1 + j w tau).

    A mass M pushed by a force through a damper b, output its velocity:
    M v' + b v = F, so G(s) = 1/(M s + b) = (1/b) / (1 + (M/b) s), K = 1/b,
    tau = M/b (Ogata, Modern Control Engineering, 5th ed., §7-2, first-order
    factors). Its corner is 1/tau, where |G| = K/sqrt(2) (-3 dB) and
    angle G = -45 deg exactly; above it the magnitude falls 20 dB/decade.
    """
    return K / (1 + 1j * np.asarray(w) * tau)


# -- second order ---------------------------------------------------------------

def msd(w, m: float, b: float, k: float):
    """Mass-spring-damper, force in, displacement out: G(jw) = 1/(k - m w^2 + j b w).

    Newton on the mass: m x'' + b x' + k x = F, so G(s) = 1/(m s^2 + b s + k)
    with w_n = sqrt(k/m) and zeta = b / (2 sqrt(k m)) (Ogata §2-3 and §7-2).
    """
    w = np.asarray(w)
    return 1.0 / (k - m * w**2 + 1j * b * w)


def msd_velocity(w, m: float, b: float, k: float):
    """The same oscillator's velocity: V/F = s/(m s^2 + b s + k) = j w G(jw)."""
    return 1j * np.asarray(w) * msd(w, m, b, k)


def wn_zeta(m: float, b: float, k: float) -> tuple[float, float]:
    """w_n = sqrt(k/m), zeta = b/(2 sqrt(k m)) of m s^2 + b s + k (Ogata §5-3)."""
    return math.sqrt(k / m), b / (2.0 * math.sqrt(k * m))


def resonance_second_order(wn: float, zeta: float):
    """Resonant peak of G(s) = w_n^2/(s^2 + 2 zeta w_n s + w_n^2) (unit DC gain).

    w_r = w_n sqrt(1 - 2 zeta^2) and M_r = 1/(2 zeta sqrt(1 - zeta^2)) for
    zeta < 1/sqrt(2); no peak (returns None) for zeta >= 1/sqrt(2)
    (Ogata §7-2, eqs. 7-12 and 7-13; Nise, Control Systems Engineering, §10.5).
    Multiply M_r by the DC gain for a G with another gain (1/k for a force-driven
    mass-spring-damper).
    """
    if zeta >= 1.0 / SQRT2:
        return None
    return wn * math.sqrt(1.0 - 2.0 * zeta**2), 1.0 / (2.0 * zeta * math.sqrt(1.0 - zeta**2))


def bandwidth_second_order(wn: float, zeta: float) -> float:
    """-3 dB bandwidth of the standard second-order system (Ogata §7-2; Nise eq. 10.54).

    w_B = w_n sqrt(1 - 2 zeta^2 + sqrt(4 zeta^4 - 4 zeta^2 + 2)): the root of
    |G(j w)|^2 = 1/2 with |G|^2 = 1/((1 - u^2)^2 + (2 zeta u)^2), u = w/w_n, which is
    the quadratic u^4 + (4 zeta^2 - 2) u^2 - 1 = 0 in u^2.
    """
    return wn * math.sqrt(1.0 - 2.0 * zeta**2 + math.sqrt(4.0 * zeta**4 - 4.0 * zeta**2 + 2.0))


# -- lead network ---------------------------------------------------------------

def lead_current(w, R1: float, R2: float, C: float):
    """Current drawn from a voltage source through R1 in series with (R2 parallel C).

    The impedance is Z = R1 + R2/(1 + R2 C s), so
    I/V = 1/Z = (1 + R2 C s) / (R1 + R2 + R1 R2 C s): one zero at 1/(R2 C) and one pole
    at (R1 + R2)/(R1 R2 C), a lead network (the zero first). DC gain 1/(R1 + R2),
    high-frequency gain 1/R1 (Ogata §7-13, lead compensators; Nise §9.6).
    """
    s = 1j * np.asarray(w)
    return (1 + R2 * C * s) / (R1 + R2 + R1 * R2 * C * s)


def lead_corners(R1: float, R2: float, C: float) -> tuple[float, float]:
    """(zero, pole) corner frequencies of ``lead_current``: 1/(R2 C), (R1 + R2)/(R1 R2 C)."""
    return 1.0 / (R2 * C), (R1 + R2) / (R1 * R2 * C)


def lag_voltage(w, R1: float, R2: float, C: float):
    """Voltage across R1 fed by a current source, R1 in parallel with (R2 in series with C).

    Z = R1 (R2 + 1/(C s)) / (R1 + R2 + 1/(C s)) = R1 (1 + R2 C s)/(1 + (R1 + R2) C s):
    a pole at 1/((R1 + R2) C) below a zero at 1/(R2 C), a lag network (Ogata §7-13,
    lag compensators). DC gain R1, high-frequency gain R1 R2/(R1 + R2).
    """
    s = 1j * np.asarray(w)
    return R1 * (1 + R2 * C * s) / (1 + (R1 + R2) * C * s)


def lag_network_bandwidth(R1: float, R2: float, C: float) -> float:
    """Where |Z| = R1/sqrt(2): 2 (1 + (a w)^2) = 1 + (c w)^2 with a = R2 C, c = (R1 + R2) C,
    so w_B = 1/sqrt(c^2 - 2 a^2) (there is none when c^2 <= 2 a^2: |Z| stays above)."""
    a, c = R2 * C, (R1 + R2) * C
    return 1.0 / math.sqrt(c**2 - 2 * a**2)


# -- quarter car ----------------------------------------------------------------

def quarter_car_polys(m1, m2, k1, k2, b):
    """Numerator and denominator (numpy, highest power first) of X2/Y of the quarter car.

    Road displacement y, unsprung mass m1 (x1) on the tyre spring k2, suspension k1
    and b between m1 and the sprung mass m2 (x2). Newton on each mass:

        m1 x1'' = k2 (y - x1) + k1 (x2 - x1) + b (x2' - x1')
        m2 x2'' = k1 (x1 - x2) + b (x1' - x2')

    In Laplace form [[m1 s^2 + b s + k1 + k2, -(b s + k1)], [-(b s + k1), m2 s^2 + b s + k1]]
    [X1, X2]^T = [k2 Y, 0]^T, and by Cramer's rule
    X2/Y = k2 (b s + k1) / ((m1 s^2 + b s + k1 + k2)(m2 s^2 + b s + k1) - (b s + k1)^2).
    The same ratio holds between the velocities (both sides times s): V2/V_road.
    """
    num = np.polymul([k2], [b, k1])
    den = np.polysub(np.polymul([m1, b, k1 + k2], [m2, b, k1]), np.polymul([b, k1], [b, k1]))
    return num, den


def quarter_car(w, m1, m2, k1, k2, b):
    """X2/Y (= V2/V_road) of the quarter car at s = j w, from ``quarter_car_polys``."""
    num, den = quarter_car_polys(m1, m2, k1, k2, b)
    s = 1j * np.asarray(w)
    return np.polyval(num, s) / np.polyval(den, s)


def quarter_car_matrix(w: float, m1, m2, k1, k2, b) -> complex:
    """X2/Y at one w by a numeric solve of the 2x2 complex system (no Cramer's rule)."""
    s = 1j * w
    Z = np.array([[m1 * s**2 + b * s + k1 + k2, -(b * s + k1)],
                  [-(b * s + k1), m2 * s**2 + b * s + k1]])
    return complex(np.linalg.solve(Z, np.array([k2, 0.0]))[1])


# -- base excitation ------------------------------------------------------------

def transmissibility(w, m: float, b: float, k: float):
    """Displacement transmissibility of a base-excited mass-spring-damper, X/Y.

    m x'' = k (y - x) + b (y' - x'), so X/Y = (b s + k)/(m s^2 + b s + k) and
    |X/Y| = sqrt((k^2 + (b w)^2)/((k - m w^2)^2 + (b w)^2)) (Rao, Mechanical
    Vibrations, 5th ed., §3.6.1, eq. 3.68). It is 1 at w = sqrt(2) w_n for every zeta.
    A velocity source moving the base gives the same ratio between the velocities.
    """
    s = 1j * np.asarray(w)
    return (b * s + k) / (m * s**2 + b * s + k)


def transmissibility_peak(wn: float, zeta: float) -> float:
    """Frequency of the transmissibility's peak: w = w_n sqrt(sqrt(1 + 8 zeta^2) - 1)/(2 zeta).

    Setting d|T|^2/d r = 0 with |T|^2 = (1 + (2 zeta r)^2)/((1 - r^2)^2 + (2 zeta r)^2)
    gives 2 zeta^2 r^4 + r^2 - 1 = 0 (Rao §3.6.1, the peak of eq. 3.68).
    """
    return wn * math.sqrt(math.sqrt(1.0 + 8.0 * zeta**2) - 1.0) / (2.0 * zeta)


def transmissibility_bandwidth(m: float, b: float, k: float) -> float:
    """Where |X/Y| = 1/sqrt(2): 2 (k^2 + b^2 w^2) = (k - m w^2)^2 + b^2 w^2, i.e.
    m^2 w^4 - (2 k m + b^2) w^2 - k^2 = 0, so
    w^2 = ((2 k m + b^2) + sqrt((2 k m + b^2)^2 + 4 m^2 k^2)) / (2 m^2)."""
    p = 2 * k * m + b**2
    return math.sqrt((p + math.sqrt(p**2 + 4 * m**2 * k**2)) / (2 * m**2))


# -- generic tools (used on the closed forms above) ------------------------------

def magnitude_db(G) -> np.ndarray:
    """20 log10 |G| (the Bode magnitude, Ogata §7-2)."""
    return 20.0 * np.log10(np.abs(G))


def asymptote_db(w, dc_db: float, corners: Sequence[tuple[float, float]]):
    """Straight-line Bode magnitude of a G with no pole or zero at the origin.

    Flat at the DC gain ``dc_db`` below the first corner; each corner (w_c,
    slope_change) adds slope_change dB/decade from w_c on (+20 a zero, -20 a pole,
    +-40 a second-order factor, whose corner is its w_n): Ogata §7-2, "asymptotes".
    """
    w = np.asarray(w, dtype=float)
    out = np.full_like(w, dc_db)
    for wc, slope in corners:
        out = out + slope * np.maximum(0.0, np.log10(w / wc))
    return out


def rational(num: Sequence[float], den: Sequence[float]) -> Callable:
    """G(jw) = num(jw)/den(jw) for coefficient lists, highest power first (numpy's)."""
    num, den = np.asarray(num, dtype=float), np.asarray(den, dtype=float)
    return lambda w: np.polyval(num, 1j * np.asarray(w)) / np.polyval(den, 1j * np.asarray(w))


def peaks(num: Sequence[float], den: Sequence[float], w_lo: float, w_hi: float,
          n: int = 20001) -> list[tuple[float, float]]:
    """Every interior local maximum (w, |G|) of |G(jw)|, G = num/den, on [w_lo, w_hi].

    Dense evaluation on a logarithmic grid brackets each peak; the peak itself is the
    root of d|G|^2/dw = 2 Re(conj(G) j G'(jw)), G' = (N' D - N D')/D^2, found by
    Brent's method inside the bracket (a simple root: well conditioned, unlike the
    flat maximum itself).
    """
    num, den = np.asarray(num, dtype=float), np.asarray(den, dtype=float)
    G = rational(num, den)
    dnum, dden = np.polyder(num), np.polyder(den)

    def slope(w):
        s = 1j * w
        # d/dw of |G(jw)|^2
        N, D = np.polyval(num, s), np.polyval(den, s)
        dG = (np.polyval(dnum, s) * D - N * np.polyval(dden, s)) / D**2
        return 2.0 * float(np.real(np.conj(N / D) * 1j * dG))

    w = np.logspace(math.log10(w_lo), math.log10(w_hi), n)
    a = np.abs(G(w))
    found = []
    for i in np.where((a[1:-1] > a[:-2]) & (a[1:-1] > a[2:]))[0] + 1:
        r = brentq(slope, w[i - 1], w[i + 1], xtol=1e-15, rtol=4 * np.finfo(float).eps)
        found.append((float(r), float(abs(G(r)))))
    return found


def bandwidth_numeric(G: Callable, w_hi: float) -> float:
    """First w where |G(jw)| falls to |G(0)|/sqrt(2), by a grid then Brent's bisection."""
    target = abs(G(0.0)) / SQRT2
    w = np.logspace(-6, math.log10(w_hi), 20001)
    below = np.where(np.abs(G(w)) < target)[0]
    i = int(below[0])
    return brentq(lambda x: abs(G(x)) - target, w[i - 1], w[i], xtol=1e-14, rtol=1e-14)


def second_order_factors(den: Sequence[float]):
    """The poles of a real polynomial grouped as Bode factors: (w_n, zeta) per complex
    pair (w_n = |p|, zeta = -Re p/|p|) and w = |p| per real pole (Ogata §7-2)."""
    pairs, reals = [], []
    for p in np.roots(den):
        if abs(p.imag) > 1e-9 * abs(p):
            if p.imag > 0:
                pairs.append((abs(p), -p.real / abs(p)))
        else:
            reals.append(abs(p.real))
    return sorted(pairs), sorted(reals)


# -- sinusoidal steady state ------------------------------------------------------

def sinusoidal_steady_state(G0: complex, A: float, w0: float, t, shape: str = "sin"):
    """Steady state of a stable LTI system under A sin(w0 t) (or A cos(w0 t)):
    y_ss = |G(j w0)| A sin(w0 t + angle G(j w0)) (Ogata §7-1, eq. 7-4; Nise §10.1)."""
    t = np.asarray(t, dtype=float)
    f = np.sin if shape == "sin" else np.cos
    return abs(G0) * A * f(w0 * t + np.angle(G0))


def simulate_msd_sin(m: float, b: float, k: float, A: float, w0: float, t_end: float,
                     t_eval) -> np.ndarray:
    """Numeric solution from rest of the state equations written by hand,
    x' = v, v' = (A sin(w0 t) - b v - k x)/m (Newton on the mass), with scipy's
    solve_ivp (DOP853, rtol 1e-11). Returns rows x(t), v(t) at ``t_eval``."""
    def rhs(t, z):
        x, v = z
        return [v, (A * math.sin(w0 * t) - b * v - k * x) / m]

    sol = solve_ivp(rhs, (0.0, t_end), [0.0, 0.0], method="DOP853", t_eval=t_eval,
                    rtol=1e-11, atol=1e-13, max_step=0.5 / w0)
    assert sol.success, sol.message
    return sol.y
