"""Hand derivations for issue 28 (the energy method, equivalent elements, impedances
by inspection), independent of symdyn: sympy only.

Each function states the textbook rule it follows. Every symbol is a plain
``sympy.Symbol`` named as the problem file names it, so the expressions compare by
name with the engine's (tests/conftest.py's ``ode_equal``).
"""

from __future__ import annotations

from typing import Mapping, Sequence

import sympy as sp

t, s = sp.symbols("t s")


def S(names: str):
    """Plain symbols by name (no assumptions), as tests/conftest.py's ``parse`` makes."""
    return sp.symbols(names)


# -- equivalent elements ------------------------------------------------------------

def series(*values):
    """Springs (or dampers) in series: 1/k_eq = sum 1/k_i, so k_eq = k1 k2/(k1 + k2)
    for two (the same force through each, the deflections add; seed chapter, Fig. 9;
    Rao, Mechanical Vibrations, §1.7.4)."""
    return sp.simplify(1 / sum(1 / v for v in values))


def parallel(*values):
    """Springs (or dampers) in parallel: k_eq = sum k_i (one deflection, the forces
    add; seed chapter, Fig. 10; Rao §1.7.4 and §1.9)."""
    return sp.Add(*values)


def mass_on(M, b, k):
    """Ascending ODE coefficients of M x'' + b x' + k x = F (Newton on one mass)."""
    return [k, b, M]


# -- Lagrange's equations ---------------------------------------------------------------

def lagrange_equations(T, V, D, Q: Sequence, q: Sequence):
    """d/dt(dL/dq_i') - dL/dq_i + dD/dq_i' = Q_i with L = T - V (Lagrange's equations
    with Rayleigh's dissipation function D; Meirovitch, Elements of Vibration Analysis,
    §6.3; Greenwood, Principles of Dynamics, §6-5). ``q`` are functions of t; returns
    the left side minus Q_i, one expression per coordinate."""
    L = T - V
    out = []
    for qi, Qi in zip(q, Q):
        qd = sp.diff(qi, t)
        out.append(sp.expand(sp.diff(sp.diff(L, qd), t) - sp.diff(L, qi) + sp.diff(D, qd) - Qi))
    return out


def matrices_from_energy(T, V, D, q: Sequence):
    """Mass, damping and stiffness matrices of a linear system as the Hessians of T in
    the velocities, of D in the velocities and of V in the coordinates (Meirovitch §6.4):
    T = q'^T M q'/2, D = q'^T B q'/2, V = q^T K q/2."""
    qd = [sp.diff(qi, t) for qi in q]
    M = sp.Matrix([[sp.diff(T, a, b) for b in qd] for a in qd])
    B = sp.Matrix([[sp.diff(D, a, b) for b in qd] for a in qd])
    K = sp.Matrix([[sp.diff(V, a, b) for b in q] for a in q])
    return M, B, K


def impedance_from_energy(T, V, D, q):
    """Z(s) = M s^2 + B s + K: the Laplace form of M q'' + B q' + K q = Q from rest."""
    M, B, K = matrices_from_energy(T, V, D, q)
    return (M * s**2 + B * s + K).applyfunc(sp.expand)


def cramer(Z: sp.Matrix, rhs: Sequence, i: int):
    """X_i = det(Z with column i replaced by the right side) / det(Z) (Cramer's rule;
    Nise, Control Systems Engineering, §2.5, eqs. 2.118-2.120). Returns (num, den)."""
    Zi = Z.copy()
    Zi[:, i] = sp.Matrix(rhs)
    return sp.expand(Zi.det(method="berkowitz")), sp.expand(Z.det(method="berkowitz"))


def ode_from_tf(num, den, source: str):
    """The input-output ODE den(D) y = num(D) u as ascending coefficient lists
    ({'lhs': [...], 'rhs': {source: [...]}}), s read as d/dt from rest."""
    def up(p):
        return sp.Poly(p, s).all_coeffs()[::-1]
    return {"lhs": up(den), "rhs": {source: up(num)}}


def ode_from_matrix(Z: sp.Matrix, forcing: Sequence, i: int, source: str, unit: sp.Symbol):
    """The ODE of coordinate i for forcing = (the generalized forces in terms of
    ``unit``, the source's symbol): Cramer's rule, with the source's amplitude
    divided out of the numerator."""
    num, den = cramer(Z, forcing, i)
    return ode_from_tf(sp.expand(num / unit), den, source)


# -- the systems of tests/data/routes/ ------------------------------------------------------

def two_mass_chain():
    """Wall-k1-M1-k2-M2, damper b from M2 to the ground, force F on M2.

    q = (x1, x2) = (x_M1, x_M2); T = M1 x1'^2/2 + M2 x2'^2/2,
    V = k1 x1^2/2 + k2 (x2 - x1)^2/2, D = b x2'^2/2, Q = (0, F). Lagrange gives
        M1 x1'' + (k1 + k2) x1 - k2 x2 = 0
        M2 x2'' + b x2' + k2 x2 - k2 x1 = F
    and Z = [[M1 s^2 + k1 + k2, -k2], [-k2, M2 s^2 + b s + k2]] by inspection.
    """
    M1, M2, k1, k2, b, F = S("M1 M2 k1 k2 b F")
    x1, x2 = sp.Function("x1")(t), sp.Function("x2")(t)
    T = M1 * sp.diff(x1, t)**2 / 2 + M2 * sp.diff(x2, t)**2 / 2
    V = k1 * x1**2 / 2 + k2 * (x2 - x1)**2 / 2
    D = b * sp.diff(x2, t)**2 / 2
    Z_hand = sp.Matrix([[M1 * s**2 + k1 + k2, -k2], [-k2, M2 * s**2 + b * s + k2]])
    eom_hand = [M1 * sp.diff(x1, t, 2) + (k1 + k2) * x1 - k2 * x2,
                M2 * sp.diff(x2, t, 2) + b * sp.diff(x2, t) + k2 * x2 - k2 * x1 - F]
    delta = (M1 * s**2 + k1 + k2) * (M2 * s**2 + b * s + k2) - k2**2
    odes = {"x_M1": ode_from_tf(k2, sp.expand(delta), "F"),
            "x_M2": ode_from_tf(sp.expand(M1 * s**2 + k1 + k2), sp.expand(delta), "F")}
    return {"T": T, "V": V, "D": D, "Q": [0, F], "q": [x1, x2], "Z": Z_hand,
            "eom": eom_hand, "odes": odes, "force": F}


def three_dof():
    """Nise-style three masses (tests/data/routes/three_dof.toml), written by inspection
    (Nise §2.7: the diagonal holds the sum of the impedances on each mass, the
    off-diagonal minus those between two masses; the force is on M1):

        Z11 = M1 s^2 + (fv1 + fv3) s + K1 + K2   Z12 = -K2        Z13 = -fv3 s
        Z22 = M2 s^2 + (fv2 + fv4) s + K2        Z23 = -fv4 s
        Z33 = M3 s^2 + (fv3 + fv4) s + K3
    """
    M1, M2, M3, K1, K2, K3, fv1, fv2, fv3, fv4, f = S("M1 M2 M3 K1 K2 K3 fv1 fv2 fv3 fv4 f")
    Z = sp.Matrix([
        [M1 * s**2 + (fv1 + fv3) * s + K1 + K2, -K2, -fv3 * s],
        [-K2, M2 * s**2 + (fv2 + fv4) * s + K2, -fv4 * s],
        [-fv3 * s, -fv4 * s, M3 * s**2 + (fv3 + fv4) * s + K3]])
    x1, x2, x3 = (sp.Function(n)(t) for n in ("x1", "x2", "x3"))
    d = lambda x: sp.diff(x, t)   # noqa: E731
    T = (M1 * d(x1)**2 + M2 * d(x2)**2 + M3 * d(x3)**2) / 2
    V = (K1 * x1**2 + K2 * (x1 - x2)**2 + K3 * x3**2) / 2
    D = (fv1 * d(x1)**2 + fv2 * d(x2)**2 + fv3 * (d(x1) - d(x3))**2
         + fv4 * (d(x2) - d(x3))**2) / 2
    odes = {"x_M1": ode_from_matrix(Z, [f, 0, 0], 0, "f", f),
            "x_M3": ode_from_matrix(Z, [f, 0, 0], 2, "f", f)}
    return {"T": T, "V": V, "D": D, "q": [x1, x2, x3], "Z": Z, "odes": odes}


def gear_pair():
    """J1 (damper B1) driven by the torque Tin, a gear pair n1:n2 (an external mesh,
    theta2 = -N theta1 with N = n1/n2), J2 with B2 and K2 on the second shaft.

    Reflected to shaft 1 (Nise §2.8, eq. 2.127: impedances reflect by the square of
    the teeth ratio): J_eq = J1 + N^2 J2, B_eq = B1 + N^2 B2, K_eq = N^2 K2, so
    J_eq theta1'' + B_eq theta1' + K_eq theta1 = Tin, and theta2 = -N theta1.
    """
    J1, J2, B1, B2, K2, n1, n2, Tin = S("J1 J2 B1 B2 K2 n1 n2 Tin")
    N = n1 / n2
    th = sp.Function("theta1")(t)
    th2 = -N * th
    T = J1 * sp.diff(th, t)**2 / 2 + J2 * sp.diff(th2, t)**2 / 2
    V = K2 * th2**2 / 2
    D = B1 * sp.diff(th, t)**2 / 2 + B2 * sp.diff(th2, t)**2 / 2
    lhs = [N**2 * K2, B1 + N**2 * B2, J1 + N**2 * J2]
    odes = {"theta_J1": {"lhs": lhs, "rhs": {"Tin": [1]}},
            "theta_J2": {"lhs": lhs, "rhs": {"Tin": [-N]}}}
    return {"T": T, "V": V, "D": D, "Q": [Tin], "q": [th], "odes": odes,
            "reflected": {"J": J1 + N**2 * J2, "B": B1 + N**2 * B2, "K": N**2 * K2}}


def pendulum_state_equations(values: Mapping[str, object]):
    """A pendulum about its pivot, by energy: T = m l^2 theta'^2/2,
    V = m g l (1 - cos theta), input torque Tin (a generalized force). Lagrange:
    m l^2 theta'' + m g l sin theta = Tin (Meirovitch §6.3, the simple pendulum), so
    theta' = Omega, Omega' = (Tin - m g l sin theta)/(m l^2).
    Returns {state: rhs} with the values put in; theta is named theta_K, Omega Omega_J."""
    m, l, g, Tin = S("m l g Tin")
    th, Om = S("theta_K Omega_J")
    rhs = {"Omega_J": (Tin - m * g * l * sp.sin(th)) / (m * l**2), "theta_K": Om}
    sub = {sp.Symbol(k): sp.Rational(str(v)) for k, v in values.items()}
    return {k: v.subs(sub) for k, v in rhs.items()}


def pendulum_lagrange():
    """The pendulum's equation by ``lagrange_equations`` (checks the docstring above)."""
    m, l, g, Tin = S("m l g Tin")
    th = sp.Function("theta")(t)
    T = m * l**2 * sp.diff(th, t)**2 / 2
    V = m * g * l * (1 - sp.cos(th))
    return lagrange_equations(T, V, 0, [Tin], [th])[0], th
