"""The state at t = 0- and the [initial] table, checked independently.

The expected answers here never come from the engine: they are derived by hand
(in the comments) or from this file's own model of a 1-D translational network
(``NodeModel`` below: Newton's law at every node, written in node displacements,
integrated by the matrix exponential of its own state matrix).

The 0- semantics under test:
 1. ``input = "constant"`` is on for all t (also before 0); every other input is
    zero for t < 0.
 2. Storage variables not given in [initial] take their steady-state values under
    the t < 0 inputs (at rest when no source is constant).
 3. No displacement in [initial]: displacements are measured from the
    configuration at 0- (every x_NAME starts at 0), spring forces are storage
    variables like any other:  F_k(t) = F_k(0-) + k x_k(t).
 4. Some displacement in [initial]: displacements are measured from the
    unstretched configuration (F_k = k x_k at all times); nodes not given and not
    forced sit at 0, except a node with neither mass nor damper, which sits where
    the forces on it balance at 0-.
 5. Mass velocities in [initial] are the velocities at 0-; a value that cannot
    hold is an error (symdyn.SymdynError) naming what is involved.
 6. Storage is continuous at 0 except for impulses (and input jumps reaching
    dependent storage); other outputs may jump.

Sign conventions (DESIGN.md): an element on [a, b] carries its through variable
from a to b (out of node a, into node b), its across variable is v_a - v_b, so a
spring on [a, b] has x_k = X_a - X_b; a force source on [a, b] takes its force out
of a and drives it into b; a velocity source on [a, b] holds v_b - v_a; a mass on
[n] goes from n to ground.
"""

from __future__ import annotations

import contextlib
import itertools
import math
import random
import signal
import time
import tomllib
from dataclasses import dataclass, field

import numpy as np
import pytest
import sympy as sp
from hypothesis import HealthCheck, Phase, given, note, settings
from hypothesis import strategies as st
from scipy.linalg import expm

import symdyn
from conftest import EXAMPLE_NAMES

try:
    from conftest import (
        EXAMPLES,
        assert_response,
        expr_equal,
        ode_equal,
        solved,
        value_at,
    )
except ImportError:  # tests imported as a package
    from .conftest import (  # type: ignore
        EXAMPLES,
        assert_response,
        expr_equal,
        ode_equal,
        solved,
        value_at,
    )

SymdynError = getattr(symdyn, "SymdynError", None)
if SymdynError is None:  # pragma: no cover - older layout
    from symdyn.errors import SymdynError

TIMES = (0.05, 0.4, 1.3, 2.9, 5.0)
RTOL = ATOL = 1e-6


def _problem(elements, outputs, initial=None, parameters=None):
    return symdyn.problem_from_dict({
        "title": "initial state", "statement": "test", "parameters": parameters or {},
        "element": [dict(e) for e in elements], "initial": dict(initial or {}),
        "solve": {"outputs": list(outputs)}})


def _solve(elements, outputs, initial=None):
    return symdyn.solve(_problem(elements, outputs, initial))


def _close(got: complex, want: float) -> bool:
    return abs(got.imag) <= ATOL + RTOL * abs(got) and abs(got.real - want) <= ATOL + RTOL * abs(want)


def _check_outputs(sol, expected: dict, times=TIMES, context: str = ""):
    """expected: output name -> callable t -> value (t > 0).  All outputs are
    compared before failing, so the message shows every difference."""
    bad = []
    for name, f in expected.items():
        expr = sol.output(name).response
        if expr is None:
            bad.append(f"{name}: no numeric response")
            continue
        rows = []
        for tv in times:
            got, want = value_at(expr, tv), float(f(tv))
            if not _close(got, want):
                rows.append(f"    t={tv:<5g} engine={got.real:.10g}{'' if got.imag == 0 else f'{got.imag:+.3g}j'}"
                            f"  expected={want:.10g}")
        if rows:
            bad.append(f"{name}: engine response {expr}\n" + "\n".join(rows))
    if bad:
        raise AssertionError((context + "\n" if context else "") + "\n".join(bad))


# ===========================================================================
# The test's own model of a 1-D translational network
# ===========================================================================

@dataclass
class Net:
    """A translational network.  Values are exact rationals (sympy)."""
    nodes: list[str]                                   # non-ground nodes
    masses: dict[str, tuple[str, sp.Rational]]         # node -> (name, M)
    springs: list[tuple[str, str, str, sp.Rational]]   # (name, a, b, k)
    dampers: list[tuple[str, str, str, sp.Rational]]   # (name, a, b, b)
    source: tuple                                      # (kind, name, a, b, input, amp, freq)
    initial: dict[str, sp.Rational] = field(default_factory=dict)
    outputs: list[str] = field(default_factory=list)

    def elements(self) -> list[dict]:
        kind, name, a, b, inp, amp, freq = self.source
        src = {"kind": kind, "name": name, "nodes": [a, b], "input": inp, "amplitude": str(amp)}
        if inp in ("sin", "cos"):
            src["frequency"] = str(freq)
        els = [src]
        for nd, (nm, m) in self.masses.items():
            els.append({"kind": "mass", "name": nm, "nodes": [nd], "value": str(m)})
        for nm, a_, b_, k in self.springs:
            els.append({"kind": "spring", "name": nm, "nodes": [a_, b_], "value": str(k)})
        for nm, a_, b_, c in self.dampers:
            els.append({"kind": "damper", "name": nm, "nodes": [a_, b_], "value": str(c)})
        return els

    def as_dict(self) -> dict:
        return {"title": "random network", "statement": "generated", "parameters": {},
                "element": self.elements(), "initial": {k: str(v) for k, v in self.initial.items()},
                "solve": {"outputs": list(self.outputs)}}


def _laplacian(nodes, edges):
    """Node matrix of two-terminal elements (ground rows/columns dropped), exact."""
    idx = {n: i for i, n in enumerate(nodes)}
    L = sp.zeros(len(nodes), len(nodes))
    for _, a, b, val in edges:
        for p, q in ((a, b), (b, a)):
            if p in idx:
                L[idx[p], idx[p]] += val
                if q in idx:
                    L[idx[p], idx[q]] -= val
    return L


class NodeModel:
    """Node-based equations of motion of a translational network.

    Unknowns: the node displacements X_n (and the mass velocities V_n).  With
    spring forces  F_k = k (X_a - X_b) + c_k  (c_k a constant preload offset),
    damper forces  F_b = b (X_a' - X_b'),  the force balance at node n is

        M_n X_n'' + sum_dampers (+-F_b) + sum_springs (+-F_k) = (force injected at n)

    (+ for an element leaving n, i.e. n = a;  - for one entering n).  The nodes:
      s: the velocity-source node, X_s' = sigma u  (sigma = +1 on [g, s], -1 on [s, g]);
      m: nodes with a mass: second order (states X_m, V_m);
      d: massless nodes with a damper: first order (state X_d), D_dd X_d' = ...;
      a: massless nodes with neither (springs and force sources only): algebraic,
         K_aa X_a = ... .
    State z = [X_m, V_m, X_d, X_s];  z' = A z + B u + C one,  where ``one`` = 1
    carries the constant spring offsets c.  No input derivative appears (the
    source displacement is a state), so an impulse of area A moves z by A B at
    t = 0, and a step or constant leaves z continuous.
    """

    def __init__(self, net: Net):
        self.net = net
        N = net.nodes
        self.idx = {n: i for i, n in enumerate(N)}
        kind, _, sa, sb, inp, amp, freq = net.source
        self.inp, self.amp, self.freq = inp, float(amp), float(freq)
        self.s = None
        self.f = np.zeros(len(N))               # force injected per unit input
        if kind == "velocity_source":
            self.s = sb if sb != "g" else sa
            self.sigma = 1.0 if sb == self.s else -1.0
        else:
            if sa in self.idx:
                self.f[self.idx[sa]] -= 1.0
            if sb in self.idx:
                self.f[self.idx[sb]] += 1.0
        damped = {n for _, a, b, _ in net.dampers for n in (a, b)}
        self.m = [n for n in N if n in net.masses and n != self.s]
        self.d = [n for n in N if n not in net.masses and n in damped and n != self.s]
        self.a = [n for n in N if n not in net.masses and n not in damped and n != self.s]
        self.Ke = _laplacian(N, net.springs)
        self.K = np.array(self.Ke.tolist(), dtype=float)
        self.D = np.array(_laplacian(N, net.dampers).tolist(), dtype=float)
        self.Mv = np.array([float(net.masses[n][1]) if n in net.masses else 0.0 for n in N])
        # incidence of the springs: +1 at a (force leaves a), -1 at b
        self.P = np.zeros((len(N), len(net.springs)))
        for j, (_, a, b, _) in enumerate(net.springs):
            if a in self.idx:
                self.P[self.idx[a], j] += 1.0
            if b in self.idx:
                self.P[self.idx[b], j] -= 1.0
        self.c = np.zeros(len(net.springs))
        self.nz = 2 * len(self.m) + len(self.d) + (1 if self.s else 0)

    # -- the instantaneous relations, linear in (z, u, one) ------------------
    def _ix(self, names):
        return [self.idx[n] for n in names]

    def nodes_at(self, z, u, one):
        """Node displacements X, node velocities Xd (nan at a-nodes) and z'."""
        N = len(self.net.nodes)
        m, d, a = self._ix(self.m), self._ix(self.d), self._ix(self.a)
        nm, nd = len(m), len(d)
        X, Xd = np.zeros(N), np.full(N, np.nan)
        X[m], V = z[:nm], z[nm:2 * nm]
        X[d] = z[2 * nm:2 * nm + nd]
        Xd[m] = V
        if self.s is not None:
            si = self.idx[self.s]
            X[si] = z[-1]
            Xd[si] = self.sigma * u
        rhs = self.f * u - self.P @ self.c * one          # injected minus offset forces
        na = [i for i in range(N) if i not in a]
        if a:
            X[a] = np.linalg.solve(self.K[np.ix_(a, a)], rhs[a] - self.K[np.ix_(a, na)] @ X[na])
        known = [i for i in range(N) if i not in a and i not in d]    # m and s velocities
        if d:
            Xd[d] = np.linalg.solve(self.D[np.ix_(d, d)],
                                    rhs[d] - self.K[d, :] @ X - self.D[np.ix_(d, known)] @ Xd[known])
        Vdot = np.zeros(nm)
        if m:
            nda = [i for i in range(N) if i not in a]
            Vdot = (rhs[m] - self.K[m, :] @ X - self.D[np.ix_(m, nda)] @ Xd[nda]) / self.Mv[m]
        zdot = np.concatenate([V, Vdot, Xd[d], [Xd[self.idx[self.s]]] if self.s else []])
        return X, Xd, zdot

    def matrices(self):
        n = self.nz
        A = np.column_stack([self.nodes_at(np.eye(n)[j], 0.0, 0.0)[2] for j in range(n)]) \
            if n else np.zeros((0, 0))
        B = self.nodes_at(np.zeros(n), 1.0, 0.0)[2]
        C = self.nodes_at(np.zeros(n), 0.0, 1.0)[2]
        return A, B, C

    # -- the state at 0- ---------------------------------------------------------
    def u_before(self) -> float:
        return self.amp if self.inp == "constant" else 0.0

    def initial_state(self):
        """z(0-) and the spring offsets c, by the rules of the module docstring."""
        ini = self.net.initial
        N = self.net.nodes
        disp_given = any(k.startswith("x_") for k in ini)
        mass_of = {n: nm for n, (nm, _) in self.net.masses.items()}
        X0 = np.zeros(len(N))
        V0 = np.array([float(ini.get("v_" + mass_of[n], 0)) for n in self.m])
        if disp_given:                                     # rule 4: from the unstretched state
            self.c = np.zeros(len(self.net.springs))
            for n in N:
                if n in mass_of and "x_" + mass_of[n] in ini:
                    X0[self.idx[n]] = float(ini["x_" + mass_of[n]])
        else:                                              # rule 3: from the 0- configuration
            c = []
            ss = self.steady_offsets()
            for j, (nm, _, _, _) in enumerate(self.net.springs):
                c.append(float(ini["F_" + nm]) if "F_" + nm in ini else ss[j])
            self.c = np.array(c)
        m, d = self._ix(self.m), self._ix(self.d)
        z = np.concatenate([X0[m], V0, X0[d], [X0[self.idx[self.s]]] if self.s else []])
        return z

    def steady_offsets(self):
        """Spring forces in the steady state under the t < 0 inputs (rule 2)."""
        ub = self.u_before()
        if ub == 0.0:
            return np.zeros(len(self.net.springs))
        assert self.s is None, "a constant velocity source is not generated"
        Y = np.linalg.solve(self.K, self.f * ub)
        idx = self.idx
        return np.array([float(k) * ((Y[idx[a]] if a in idx else 0.0) - (Y[idx[b]] if b in idx else 0.0))
                         for _, a, b, k in self.net.springs])

    # -- the response for t > 0 -----------------------------------------------
    def simulate(self, times):
        """Node displacements/velocities at each time, as a list of (X, Xd, u)."""
        z0 = self.initial_state()
        A, B, C = self.matrices()
        n = self.nz
        if self.inp == "impulse":
            z0 = z0 + self.amp * B
        # augmented state [z, one, p, q], p = sin(w t), q = cos(w t), u = amp * g(one, p, q)
        g = np.zeros(3)
        if self.inp in ("step", "constant"):
            g[0] = self.amp
        elif self.inp == "sin":
            g[1] = self.amp
        elif self.inp == "cos":
            g[2] = self.amp
        w = self.freq
        Phi = np.zeros((n + 3, n + 3))
        Phi[:n, :n] = A
        Phi[:n, n:] = np.outer(B, g)
        Phi[:n, n] += C
        Phi[n + 1, n + 2], Phi[n + 2, n + 1] = w, -w
        xi0 = np.concatenate([z0, [1.0, 0.0, 1.0]])
        out = []
        for tv in times:
            xi = expm(Phi * tv) @ xi0
            u = float(g @ xi[n:])
            X, Xd, _ = self.nodes_at(xi[:n], u, 1.0)
            out.append((X, Xd, u))
        return out

    def outputs(self, names, times):
        """name -> list of values at ``times`` (x_M, v_M, x_k, F_k, F_b)."""
        sim = self.simulate(times)
        idx = self.idx

        def node(vec, n):
            return 0.0 if n == "g" else vec[idx[n]]

        table = {}
        mass_nodes = {nm: n for n, (nm, _) in self.net.masses.items()}
        springs = {nm: (j, a, b, float(k)) for j, (nm, a, b, k) in enumerate(self.net.springs)}
        dampers = {nm: (a, b, float(c)) for nm, a, b, c in self.net.dampers}
        for name in names:
            var, el = name.split("_", 1)
            vals = []
            for X, Xd, _ in sim:
                if el in mass_nodes:
                    vals.append(node(X if var == "x" else Xd, mass_nodes[el]))
                elif el in springs:
                    j, a, b, k = springs[el]
                    x = node(X, a) - node(X, b)
                    vals.append(x if var == "x" else k * x + self.c[j])
                else:
                    a, b, c = dampers[el]
                    vals.append(c * (node(Xd, a) - node(Xd, b)))
            assert all(math.isfinite(v) for v in vals), (name, vals)
            table[name] = vals
        return table


# ===========================================================================
# The model checked against hand derivations (independent of the engine)
# ===========================================================================

def _massless_node_net(**initial):
    # M = 1 on node 1, k1 = 2 on [1, 2], k2 = 2 on [2, g], force F = 0 (step) on [g, 1].
    return Net(nodes=["1", "2"], masses={"1": ("M", sp.Integer(1))},
               springs=[("k1", "1", "2", sp.Integer(2)), ("k2", "2", "g", sp.Integer(2))],
               dampers=[], source=("force_source", "F", "g", "1", "step", sp.Integer(0), 1),
               initial=dict(initial))


def test_model_massless_node_between_springs():
    # node 2 (no mass, no damper) balances: k1 (X1 - X2) = k2 X2  =>  X2 = X1/2; the mass
    # sees k_eq = k1 k2/(k1+k2) = 1: X1'' = -X1, X1(0) = 1  =>  X1 = cos t.
    model = NodeModel(_massless_node_net(x_M=1))
    got = model.outputs(["x_M", "F_k1", "F_k2", "x_k1", "x_k2", "v_M"], TIMES)
    for i, tv in enumerate(TIMES):
        c = math.cos(tv)
        for name, want in [("x_M", c), ("F_k1", c), ("F_k2", c), ("x_k1", c / 2), ("x_k2", c / 2),
                           ("v_M", -math.sin(tv))]:
            assert abs(got[name][i] - want) < 1e-9, (name, tv, got[name][i], want)


def test_model_spring_damper_series_and_velocity_source():
    # F = 8 (step) on [g, 1], k = 4 on [1, 2], b = 2 on [2, g]: node 1 algebraic, F_k = F,
    # x_k = F/k = 2, node 2 creeps at F/b: F_b = 8.
    net = Net(nodes=["1", "2"], masses={}, springs=[("Ks", "1", "2", sp.Integer(4))],
              dampers=[("Bd", "2", "g", sp.Integer(2))],
              source=("force_source", "F", "g", "1", "step", sp.Integer(8), 1))
    got = NodeModel(net).outputs(["F_Ks", "x_Ks", "F_Bd"], TIMES)
    assert np.allclose(got["F_Ks"], 8) and np.allclose(got["x_Ks"], 2) and np.allclose(got["F_Bd"], 8)
    # A velocity source V = 3 sin(2t) on [1, g] (holds v_g - v_1, so v_1 = -u) through a damper
    # b = 1 on [1, 2] to a mass M = 1/2 on node 2:  M v2' = b (v1 - v2),  v2(0) = 0:
    # v2' + 2 v2 = -6 sin 2t  =>  v2 = (3/2)(cos 2t - sin 2t) - (3/2) e^{-2t}.
    net = Net(nodes=["1", "2"], masses={"2": ("M", sp.Rational(1, 2))}, springs=[],
              dampers=[("b", "1", "2", sp.Integer(1))],
              source=("velocity_source", "V", "1", "g", "sin", sp.Integer(3), 2))
    got = NodeModel(net).outputs(["v_M", "F_b"], TIMES)
    for i, tv in enumerate(TIMES):
        v2 = 1.5 * (math.cos(2 * tv) - math.sin(2 * tv)) - 1.5 * math.exp(-2 * tv)
        assert abs(got["v_M"][i] - v2) < 1e-9
        assert abs(got["F_b"][i] - (-3 * math.sin(2 * tv) - v2)) < 1e-9
    # an impulse of area 2 on a mass M = 1 with k = 1 to ground: v(0+) = 2, x = 2 sin t.
    net = Net(nodes=["1"], masses={"1": ("M", sp.Integer(1))}, springs=[("k", "1", "g", sp.Integer(1))],
              dampers=[], source=("force_source", "F", "g", "1", "impulse", sp.Integer(2), 1))
    got = NodeModel(net).outputs(["x_M", "F_k"], TIMES)
    assert np.allclose(got["x_M"], [2 * math.sin(tv) for tv in TIMES], atol=1e-9)


# ===========================================================================
# A. Random networks with random [initial] values
# ===========================================================================

MASSES = [sp.Rational(1, 2), sp.Integer(1), sp.Integer(2)]
STIFF = [sp.Integer(1), sp.Integer(2), sp.Integer(3), sp.Rational(1, 2)]
DAMP = [sp.Rational(1, 2), sp.Integer(1), sp.Integer(2)]
AMPS = [sp.Integer(-2), sp.Integer(-1), sp.Rational(1, 2), sp.Integer(1), sp.Rational(3, 2), sp.Integer(3)]
FREQS = [sp.Rational(1, 2), sp.Integer(1), sp.Rational(3, 2), sp.Integer(2)]
VALUES = [sp.Integer(-1), sp.Rational(-1, 2), sp.Rational(1, 2), sp.Integer(1), sp.Rational(3, 2),
          sp.Integer(2)]


def _well_posed(net: Net, model: NodeModel) -> bool:
    N = net.nodes
    # every node reaches ground through passive elements (a mass joins its node to ground)
    adj = {n: set() for n in N + ["g"]}
    for n in net.masses:
        adj[n].add("g"); adj["g"].add(n)
    for _, a, b, _ in net.springs + net.dampers:
        adj[a].add(b); adj[b].add(a)
    seen, todo = {"g"}, ["g"]
    while todo:
        for q in adj[todo.pop()] - seen:
            seen.add(q); todo.append(q)
    if set(N) - seen:
        return False
    a, d = model._ix(model.a), model._ix(model.d)
    if a and abs(np.linalg.det(model.K[np.ix_(a, a)])) < 1e-9:
        return False                      # a spring-only node not held (floating chain)
    if d and abs(np.linalg.det(model.D[np.ix_(d, d)])) < 1e-9:
        return False
    if net.source[4] == "constant" and abs(np.linalg.det(model.K)) < 1e-9:
        return False                      # a constant force needs a static equilibrium
    kind, _, sa, sb, inp, _, _ = net.source
    if sa == sb:
        return False
    if kind == "force_source" and inp == "impulse" and {sa, sb} & set(model.a):
        return False                      # an impulse into a spring-only node: F_k would hold
    return True                           # an impulse (infinite energy), refused by design


def _spring_loops(net: Net) -> bool:
    """Do the springs (with ground) close a loop?  Then the spring forces of a steady
    state are not fixed by force balance alone."""
    parent = {}

    def root(n):
        while parent.get(n, n) != n:
            n = parent[n]
        return n

    for _, a, b, _ in net.springs:
        ra, rb = root(a), root(b)
        if ra == rb:
            return True
        parent[ra] = rb
    return False


def _random_net(rng: random.Random) -> Net:
    while True:
        nn = rng.choice([2, 3])
        N = [str(i + 1) for i in range(nn)]
        ends = N + ["g"]
        masses = {}
        for n in N:
            if rng.random() < 0.6:
                masses[n] = (f"M{n}", rng.choice(MASSES))
        if not masses:
            continue
        springs = [(f"k{j + 1}", *rng.sample(ends, 2), rng.choice(STIFF))
                   for j in range(rng.randint(1, 4))]
        dampers = [(f"b{j + 1}", *rng.sample(ends, 2), rng.choice(DAMP))
                   for j in range(rng.randint(0, 3))]
        if rng.random() < 0.7:
            inp = rng.choice(["step", "constant", "constant", "impulse", "sin"])
            if rng.random() < 0.75:
                n = rng.choice(N)
                a, b = ("g", n) if rng.random() < 0.7 else (n, "g")
            else:
                a, b = rng.sample(N, 2)
            source = ("force_source", "F", a, b, inp, rng.choice(AMPS), rng.choice(FREQS))
        else:
            inp = rng.choice(["step", "impulse", "sin"])
            n = rng.choice(N)
            a, b = ("g", n) if rng.random() < 0.7 else (n, "g")
            source = ("velocity_source", "V", a, b, inp, rng.choice(AMPS), rng.choice(FREQS))
        net = Net(N, masses, springs, dampers, source)
        model = NodeModel(net)
        if not _well_posed(net, model):
            continue
        _random_initial(rng, net, model)
        cands = [f"{v}_{nm}" for nm, _ in masses.values() for v in ("x", "v")]
        cands += [f"{v}_{nm}" for nm, *_ in springs for v in ("F", "x")]
        cands += [f"F_{nm}" for nm, *_ in dampers]
        net.outputs = rng.sample(cands, min(3, len(cands)))
        return net


def _random_initial(rng: random.Random, net: Net, model: NodeModel) -> None:
    """Fill net.initial: 'rest' (none), 'rule3' (velocities, maybe every spring force)
    or 'rule4' (some mass displacements, maybe velocities)."""
    mode = rng.choice(["rest", "rule3", "rule3", "rule4", "rule4"])
    # A steady state under a constant force is taken as the static equilibrium of the
    # springs (test_parallel_springs_share_a_constant_load); with spring loops that is a
    # choice among equilibria, kept out of the random test: give every spring force instead.
    given_all = net.source[4] == "constant" and _spring_loops(net)
    if given_all and mode == "rest":
        mode = "rule3"
    free_masses = [(n, nm) for n, (nm, _) in net.masses.items() if n != model.s]
    ini = {}
    if mode == "rule4":
        if model.s is not None and model.s not in net.masses:
            mode = "rule3"    # where a velocity-source node sits is not fixed by the rules
        else:
            xs = [nm for n, (nm, _) in net.masses.items()]
            chosen = rng.sample(xs, rng.randint(1, len(xs)))
            if model.s is not None and net.masses[model.s][0] not in chosen:
                chosen.append(net.masses[model.s][0])
            for nm in chosen:
                ini["x_" + nm] = rng.choice(VALUES)
    if mode != "rest":
        for n, nm in free_masses:
            if rng.random() < 0.6:
                ini["v_" + nm] = rng.choice(VALUES)
    if mode == "rule3" and (given_all or rng.random() < 0.6):
        # every spring force given, consistent at the spring-only (a) nodes: spring forces
        # k (Y_a - Y_b) of a fictitious displacement Y balanced at the a-nodes under the
        # t<0 input, plus a free preload on every spring not touching an a-node.
        N, idx = net.nodes, model.idx
        Y = {n: rng.choice(VALUES) for n in N}
        a = model.a
        if a:
            K = model.Ke
            ai = [idx[n] for n in a]
            oi = [i for i in range(len(N)) if i not in ai]
            ub = sp.Rational(net.source[5]) if net.source[4] == "constant" else 0
            f = sp.Matrix([sp.Integer(round(x)) for x in model.f]) * ub
            Yo = sp.Matrix([Y[N[i]] for i in oi])
            Ya = K.extract(ai, ai).LUsolve(f.extract(ai, [0]) - K.extract(ai, oi) * Yo)
            for n, v in zip(a, Ya):
                Y[n] = sp.nsimplify(v)
        for nm, p, q, k in net.springs:
            force = k * ((Y[p] if p != "g" else 0) - (Y[q] if q != "g" else 0))
            if p not in a and q not in a and rng.random() < 0.7:
                force += rng.choice(VALUES)
            ini["F_" + nm] = sp.nsimplify(force)
    net.initial = ini


@st.composite
def random_networks(draw):
    return _random_net(random.Random(draw(st.integers(0, 2 ** 32 - 1))))


def _toml(net: Net) -> str:
    lines = []
    for e in net.elements():
        lines.append("[[element]] " + ", ".join(f"{k} = {v!r}" for k, v in e.items()))
    lines.append("[initial] " + ", ".join(f"{k} = '{v}'" for k, v in net.initial.items()))
    lines.append(f"[solve] outputs = {net.outputs}")
    return "\n".join(lines)


SOLVE_LIMIT = 30      # seconds: a solve that takes longer fails (it must not hang the suite)


@contextlib.contextmanager
def _time_limit(seconds):
    if not hasattr(signal, "SIGALRM"):      # pragma: no cover - no alarm on this platform
        yield
        return

    def expired(signum, frame):
        raise AssertionError(f"symdyn.solve took longer than {seconds} s")

    old = signal.signal(signal.SIGALRM, expired)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


# The network comes from one drawn seed, so shrinking it would only draw other networks.
@settings(max_examples=16, deadline=None, derandomize=True, database=None,
          phases=[Phase.explicit, Phase.generate],
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(random_networks())
def test_random_networks_against_node_model(net):
    """2-3 nodes, masses on some, springs/dampers between random pairs (ground included),
    one force or velocity source (step, constant, impulse, sin); [initial] at rest, or
    velocities and (maybe) every spring force (rule 3), or some mass displacements and
    velocities (rule 4).  Every sampled output agrees with NodeModel at TIMES."""
    note(_toml(net))
    model = NodeModel(net)
    want = model.outputs(net.outputs, TIMES)
    with _time_limit(SOLVE_LIMIT):
        sol = symdyn.solve(symdyn.problem_from_dict(net.as_dict()))
    _check_outputs(sol, {name: (lambda tv, v=vals: v[TIMES.index(tv)]) for name, vals in want.items()},
                   context=_toml(net))


# ===========================================================================
# B. Deterministic cases
# ===========================================================================

def _massless_elements():
    return [{"kind": "force_source", "name": "F", "nodes": ["g", "1"], "input": "step", "amplitude": 0},
            {"kind": "mass", "name": "M", "nodes": ["1"], "value": 1},
            {"kind": "spring", "name": "k1", "nodes": ["1", "2"], "value": 2},
            {"kind": "spring", "name": "k2", "nodes": ["2", "g"], "value": 2}]


def test_rule4_massless_node_sits_at_balance():
    # x_M = 1 given: displacements from the unstretched state.  Node 2 has neither mass nor
    # damper, so it sits where k1 (X1 - X2) = k2 X2, i.e. X2 = 1/2; both springs carry 1 at 0-.
    # k_eq = 2*2/(2+2) = 1, M = 1:  x_M = cos t;  F_k1 = F_k2 = k_eq x_M = cos t;
    # x_k1 = X1 - X2 = cos(t)/2,  x_k2 = X2 = cos(t)/2.
    sol = _solve(_massless_elements(), ["x_M", "F_k1", "F_k2", "x_k1", "x_k2"], {"x_M": 1})
    _check_outputs(sol, {"x_M": math.cos, "F_k1": math.cos, "F_k2": math.cos,
                         "x_k1": lambda t: math.cos(t) / 2, "x_k2": lambda t: math.cos(t) / 2})


@pytest.mark.parametrize("inp", ["constant", "step"])
def test_rule4_massless_node_with_damper_starts_at_zero(inp):
    # x_M = 1 given (M = 1, k = 1 on [1, g]): displacements from the unstretched state.  Node 2
    # has a damper (b = 1 to ground) and no mass: not given, so X2(0-) = 0.  Node 3 has
    # springs only (k2 = 1 on [2, 3], k1 = 1 on [3, g]) and the force F = 2 on [g, 3]: it
    # balances, 2 X3 - X2 = F(t), so X3(0-) = 1 for a constant F (0 for a step).
    # t > 0: X3 = (2 + X2)/2;  node 2: b X2' + (X2 - X3) = 0  =>  X2' = 1 - X2/2, X2(0) = 0
    # (X2 is continuous: the damper node is first order)  =>  X2 = 2 (1 - e^{-t/2}):
    # F_b = X2' = e^{-t/2},  F_k2 = X2 - X3 = -e^{-t/2},  F_k1 = X3 = 2 - e^{-t/2};  x_M = cos t.
    els = [{"kind": "force_source", "name": "F", "nodes": ["g", "3"], "input": inp, "amplitude": 2},
           {"kind": "mass", "name": "M", "nodes": ["1"], "value": 1},
           {"kind": "spring", "name": "k", "nodes": ["1", "g"], "value": 1},
           {"kind": "damper", "name": "b", "nodes": ["2", "g"], "value": 1},
           {"kind": "spring", "name": "k2", "nodes": ["2", "3"], "value": 1},
           {"kind": "spring", "name": "k1", "nodes": ["3", "g"], "value": 1}]
    sol = _solve(els, ["x_M", "F_b", "F_k2", "F_k1"], {"x_M": 1})
    _check_outputs(sol, {"x_M": math.cos, "F_b": lambda t: math.exp(-t / 2),
                         "F_k2": lambda t: -math.exp(-t / 2), "F_k1": lambda t: 2 - math.exp(-t / 2)})


def _weight_elements(inp):
    return [{"kind": "force_source", "name": "F", "nodes": ["g", "1"], "input": inp, "amplitude": 10},
            {"kind": "mass", "name": "M", "nodes": ["1"], "value": 1},
            {"kind": "spring", "name": "k", "nodes": ["1", "g"], "value": 4},
            {"kind": "damper", "name": "b", "nodes": ["1", "g"], "value": 1}]


WEIGHT_OUTPUTS = ["x_M", "v_M", "F_k", "F_b", "x_k"]
AT_REST_PRELOADED = {"x_M": lambda t: 0, "v_M": lambda t: 0, "F_k": lambda t: 10,
                     "F_b": lambda t: 0, "x_k": lambda t: 0}


@pytest.mark.parametrize("initial", [{"F_k": 10, "v_M": 0}, {}], ids=["given", "steady-state"])
def test_constant_weight_at_equilibrium_stays(initial):
    # F = 10 on for all t; no displacement given, so x is measured from 0-:
    # F_k = F_k(0-) + k x = 10 + 4x and  M x'' + b x' + 10 + 4 x = 10  with x(0) = x'(0) = 0
    # => x = v = 0, F_k = 10, F_b = 0.  With no [initial] the 0- state is the steady state
    # under F = 10 (v = 0, F_k = 10): the same.
    sol = _solve(_weight_elements("constant"), WEIGHT_OUTPUTS, initial)
    _check_outputs(sol, AT_REST_PRELOADED)


def test_step_force_on_preloaded_spring_stays():
    # a step is zero before 0: at 0- the spring pushes with 10 and no force holds it (it is
    # given so), x = v = 0.  For t > 0: M x'' + b x' + 4x + 10 = 10  =>  rest, F_k = 10.
    sol = _solve(_weight_elements("step"), WEIGHT_OUTPUTS, {"F_k": 10, "v_M": 0})
    _check_outputs(sol, AT_REST_PRELOADED)


def test_constant_weight_released_from_unstretched():
    # x_M = 0 given: displacements from the unstretched spring, so F_k(0-) = 0 while the
    # weight F = 10 acts: x'' + x' + 4x = 10, x(0) = x'(0) = 0.  x_f = 5/2, wd = sqrt(15)/2:
    # x = 5/2 - e^{-t/2} (5/2 cos wd t + (5/4)/wd sin wd t),  F_k = 4x,  F_b = x'.
    wd = math.sqrt(15) / 2

    def x(t):
        return 2.5 - math.exp(-t / 2) * (2.5 * math.cos(wd * t) + 1.25 / wd * math.sin(wd * t))

    def v(t):   # x' = e^{-t/2} (5/(8 wd) + 5 wd/2) sin wd t = (4 sqrt15/3) e^{-t/2} sin wd t
        return math.exp(-t / 2) * (0.625 / wd + 2.5 * wd) * math.sin(wd * t)

    sol = _solve(_weight_elements("constant"), WEIGHT_OUTPUTS, {"x_M": 0})
    _check_outputs(sol, {"x_M": x, "v_M": v, "F_k": lambda t: 4 * x(t), "F_b": v, "x_k": x})


def test_parallel_springs_share_a_constant_load():
    # F = 8 on for all t, M = 1 on [1], k1 = 1 and k2 = 3 both on [1, g], b = 1 on [1, g]; no
    # [initial].  Force balance alone only fixes F_k1 + F_k2 = 8; the steady state taken here
    # is the static equilibrium of the springs (one deflection x = F/(k1 + k2) = 2 of both):
    # F_k1 = 2, F_k2 = 6, and nothing moves after 0 (x_M measured from 0-: 0).
    els = [{"kind": "force_source", "name": "F", "nodes": ["g", "1"], "input": "constant", "amplitude": 8},
           {"kind": "mass", "name": "M", "nodes": ["1"], "value": 1},
           {"kind": "spring", "name": "k1", "nodes": ["1", "g"], "value": 1},
           {"kind": "spring", "name": "k2", "nodes": ["1", "g"], "value": 3},
           {"kind": "damper", "name": "b", "nodes": ["1", "g"], "value": 1}]
    sol = _solve(els, ["F_k1", "F_k2", "x_M"])
    _check_outputs(sol, {"F_k1": lambda t: 2, "F_k2": lambda t: 6, "x_M": lambda t: 0})


def test_parallel_springs_keep_independent_preloads():
    # rule 3: spring forces are storage variables of their own, so two parallel springs may
    # carry any preloads.  M = 1, k1 = 1 and k2 = 3 on [1, g], step F = 2, F_k1(0-) = 1,
    # F_k2(0-) = -1:  x'' + 4x + (1 - 1) = 2, x(0) = 0  =>  x = (1 - cos 2t)/2,
    # F_k1 = 1 + x,  F_k2 = -1 + 3x.
    els = [{"kind": "force_source", "name": "F", "nodes": ["g", "1"], "input": "step", "amplitude": 2},
           {"kind": "mass", "name": "M", "nodes": ["1"], "value": 1},
           {"kind": "spring", "name": "k1", "nodes": ["1", "g"], "value": 1},
           {"kind": "spring", "name": "k2", "nodes": ["1", "g"], "value": 3}]
    sol = _solve(els, ["x_M", "F_k1", "F_k2"], {"F_k1": 1, "F_k2": -1})

    def x(t):
        return (1 - math.cos(2 * t)) / 2

    _check_outputs(sol, {"x_M": x, "F_k1": lambda t: 1 + x(t), "F_k2": lambda t: -1 + 3 * x(t)})


def test_preloaded_spring_the_source_does_not_reach():
    # Two parts joined only through ground: a step F = 1 on M2 = 1 (damper b2 = 1 to ground),
    # and M1 = 1 on k1 = 1 with F_k1(0-) = 3 and no source.  Part 1: x'' + x + 3 = 0, x(0) = 0,
    # v(0) = 0  =>  x_M1 = x_k1 = 3 cos t - 3,  F_k1 = 3 + x = 3 cos t.  Part 2: v' + v = 1 =>
    # v_M2 = 1 - e^{-t}.
    els = [{"kind": "force_source", "name": "F", "nodes": ["g", "2"], "input": "step", "amplitude": 1},
           {"kind": "mass", "name": "M1", "nodes": ["1"], "value": 1},
           {"kind": "spring", "name": "k1", "nodes": ["1", "g"], "value": 1},
           {"kind": "mass", "name": "M2", "nodes": ["2"], "value": 1},
           {"kind": "damper", "name": "b2", "nodes": ["g", "2"], "value": 1}]
    sol = _solve(els, ["x_k1", "x_M1", "F_k1", "v_M2"], {"F_k1": 3})
    _check_outputs(sol, {"x_k1": lambda t: 3 * math.cos(t) - 3, "x_M1": lambda t: 3 * math.cos(t) - 3,
                         "F_k1": lambda t: 3 * math.cos(t), "v_M2": lambda t: 1 - math.exp(-t)})


RC_ELEMENTS = [
    {"kind": "voltage_source", "name": "Vs", "nodes": ["g", "1"], "input": "constant", "amplitude": 6},
    {"kind": "capacitor", "name": "C1", "nodes": ["1", "2"], "value": 1},
    {"kind": "capacitor", "name": "C2", "nodes": ["2"], "value": 2},
    {"kind": "resistor", "name": "R", "nodes": ["2", "g"], "value": 3},
]


def test_element_order_does_not_change_the_steady_state():
    # Vs = 6 on for all t.  Steady state before 0: no current anywhere (capacitors block),
    # so i_R = 0, v_2 = R i_R = 0, v_C2 = 0, v_C1 = v_1 - v_2 = 6 (and v_C1 + v_C2 = Vs holds:
    # C1, C2 are dependent storage with the source).  Nothing changes at 0: the state stays.
    failures = []
    for order in itertools.permutations(RC_ELEMENTS):
        names = [e["name"] for e in order]
        try:
            sol = _solve(order, ["v_C2", "i_R", "v_C1"])
            _check_outputs(sol, {"v_C2": lambda t: 0, "i_R": lambda t: 0, "v_C1": lambda t: 6})
        except (AssertionError, SymdynError) as exc:
            failures.append(f"order {names}: {type(exc).__name__}: {str(exc).splitlines()[0][:300]}")
    assert not failures, f"{len(failures)} of 24 orders differ:\n" + "\n".join(failures)


def _series_elements():
    return [{"kind": "force_source", "name": "F", "nodes": ["g", "1"], "input": "step", "amplitude": 8},
            {"kind": "spring", "name": "Ks", "nodes": ["1", "2"], "value": 4},
            {"kind": "damper", "name": "Bd", "nodes": ["2", "g"], "value": 2}]


@pytest.mark.parametrize("initial", [{}, {"x_Ks": 0}], ids=["rest", "x_Ks=0"])
def test_spring_damper_series_under_step_force(initial):
    # node 1 holds only the source and the spring: F_Ks = F = 8 for t > 0 (a jump: dependent
    # storage), x_Ks = F/k = 2, and the damper carries the same force, F_Bd = 8.  x_Ks = 0 at
    # 0- (unstretched, no force) is consistent with node 1's balance at 0- (F = 0 there).
    sol = _solve(_series_elements(), ["F_Ks", "x_Ks", "F_Bd"], initial)
    _check_outputs(sol, {"F_Ks": lambda t: 8, "x_Ks": lambda t: 2, "F_Bd": lambda t: 8})


def _raises_naming(elements, outputs, initial, names):
    with pytest.raises(SymdynError) as info:
        _solve(elements, outputs, initial)
    msg = str(info.value)
    assert any(n in msg for n in names), f"the error does not name {names}: {msg}"
    return msg


def test_stretched_spring_no_force_can_hold_is_an_error():
    # x_Ks = 1 at 0-: from the unstretched state, so the spring pulls with k*1 = 4 on node 1,
    # where only the source acts, and a step is 0 before 0: node 1 cannot balance -> error.
    _raises_naming(_series_elements(), ["F_Ks", "x_Ks"], {"x_Ks": 1}, ["Ks"])


def test_spring_force_contradicting_displacement_is_an_error():
    # M = 1 on [1], Kp = 2 on [1, g]: x_M = 1 fixes the spring force at 0- to 2; 5 is an error,
    # 2 is consistent: x'' + 2x = 1 (step F = 1), x(0) = 1  =>  x = 1/2 + cos(sqrt2 t)/2,
    # F_Kp = 2x = 1 + cos(sqrt2 t).
    els = [{"kind": "force_source", "name": "F", "nodes": ["g", "1"], "input": "step", "amplitude": 1},
           {"kind": "mass", "name": "M", "nodes": ["1"], "value": 1},
           {"kind": "spring", "name": "Kp", "nodes": ["1", "g"], "value": 2}]
    _raises_naming(els, ["x_M"], {"x_M": 1, "F_Kp": 5}, ["Kp"])
    sol = _solve(els, ["x_M", "F_Kp"], {"x_M": 1, "F_Kp": 2})
    r2 = math.sqrt(2)
    _check_outputs(sol, {"x_M": lambda t: 0.5 + math.cos(r2 * t) / 2,
                         "F_Kp": lambda t: 1 + math.cos(r2 * t)})


def test_unbalanced_spring_forces_at_massless_node_is_an_error():
    # M = 1 on [1], k1 = 2 on [1, 2], k2 = 2 on [2, g], step F = 3 on [g, 1]; no displacement
    # given.  Node 2 (no mass, no damper) needs F_k1 = F_k2 at 0-: 1 and 3 is an error.
    # 1 and 1 is consistent: X2 = X1/2 (balance), x'' + (k1 k2/(k1+k2)) x = F - 1 = 2, x(0) = 0
    # => x_M = 2 (1 - cos t),  F_k1 = F_k2 = 1 + x_M = 3 - 2 cos t,  x_k2 = X2 = 1 - cos t.
    els = [{"kind": "force_source", "name": "F", "nodes": ["g", "1"], "input": "step", "amplitude": 3},
           {"kind": "mass", "name": "M", "nodes": ["1"], "value": 1},
           {"kind": "spring", "name": "k1", "nodes": ["1", "2"], "value": 2},
           {"kind": "spring", "name": "k2", "nodes": ["2", "g"], "value": 2}]
    _raises_naming(els, ["x_M"], {"F_k1": 1, "F_k2": 3}, ["k1", "k2"])
    sol = _solve(els, ["x_M", "F_k1", "F_k2", "x_k2"], {"F_k1": 1, "F_k2": 1})
    _check_outputs(sol, {"x_M": lambda t: 2 * (1 - math.cos(t)), "F_k1": lambda t: 3 - 2 * math.cos(t),
                         "F_k2": lambda t: 3 - 2 * math.cos(t), "x_k2": lambda t: 1 - math.cos(t)})


# ===========================================================================
# C. Element order never changes a result (every example)
# ===========================================================================

EXAMPLE_FILES = [n + ".toml" for n in EXAMPLE_NAMES]
SLOW_SOLVE = 1.0      # seconds: an example slower than this (uncached) is skipped, for speed


def _orders(elements):
    n = len(elements)
    return {"reversed": elements[::-1], "rotated": elements[n // 2:] + elements[:n // 2]}


def _ode_coeffs(ode):
    return list(ode.lhs), {str(k): list(v) for k, v in dict(ode.rhs).items()}


@pytest.mark.parametrize("name", EXAMPLE_FILES)
def test_element_order_is_irrelevant(name):
    t0 = time.perf_counter()
    base = solved(name)
    if time.perf_counter() - t0 > SLOW_SOLVE:
        pytest.skip(f"{name} takes over {SLOW_SOLVE} s to solve")
    data = tomllib.loads((EXAMPLES / name).read_text(encoding="utf-8"))
    outputs = list(base.problem.outputs)
    failures = []
    for label, elements in _orders(data["element"]).items():
        sol = symdyn.solve(symdyn.problem_from_dict({**data, "element": elements}))
        for out in outputs:
            a, b = base.output(out), sol.output(out)
            lhs, rhs = _ode_coeffs(a.ode)
            if not ode_equal(b.ode, lhs, rhs):
                failures.append(f"{label} {out}: ODE {_ode_coeffs(b.ode)} != {lhs, rhs}")
            if (a.response is None) != (b.response is None):
                failures.append(f"{label} {out}: response {b.response} vs {a.response}")
            elif a.response is not None:
                try:
                    assert_response(b.response, lambda tv, e=a.response: value_at(e, tv), TIMES)
                except AssertionError as exc:
                    failures.append(f"{label} {out}: {exc}")
            sa, sb = a.response_symbolic, b.response_symbolic
            if (sa is None) != (sb is None):
                failures.append(f"{label} {out}: symbolic response {sb} vs {sa}")
            elif sa is not None and not expr_equal(sa, sb, tol=1e-8):
                failures.append(f"{label} {out}: symbolic response {sb} != {sa}")
    assert not failures, "\n".join(failures)
