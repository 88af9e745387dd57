"""A randomized cross-check of symdyn's responses against an independent model.

Seeded random systems are written as problem files from the README's format only
(sign conventions, `[initial]`, inputs), solved through the documented Python API
(`symdyn.load_problem`, `symdyn.solve`, `symdyn.to_json`), and each output's
JSON `response` (and its `initial_values`, `transfer_functions` poles and
`key_figures.final_value`) is compared with a model written here from the physics:

* electrical networks: modified nodal analysis in the Laplace domain, from 0-
  (a capacitor is `i = C s V - C v(0-)`, an inductor `V = L s I - L i(0-)`), solved
  exactly by Cramer's rule in rationals; the time response is `C e^{At} B` of a
  realisation of Y(s);
* translational systems: Newton's second law on every mass and the spring laws
  `F_k' = k (v_a - v_b)`, as first-order equations in (v, F_k) assembled here,
  the response by the matrix exponential of the system augmented with the input's
  own generator (exact, no step-size error).

* nodes without a mass (springs in series, a spring and a damper in series):
  `(M s^2 + B s + K) X = F(s) + M (s x(0-) + v(0-)) + B x(0-)` in rationals, with the
  README's rule 4 for the displacements at 0-.

Covered: networks of 3-6 nodes and order up to 6 with voltage or current sources
(on ground either way round, or between two nodes); step, impulse, ramp, sin, cos,
exp and constant inputs; outputs a capacitor voltage, an inductor current and a
resistor's current or voltage (which may jump), a mass velocity, a displacement, a
spring force and a damper force; states at rest, given in full or in part at 0-,
displacements from the unstretched configuration, a constant input's steady state;
capacitor loops and inductor cut sets, from rest and charged consistently; a third of
the cases written with named parameters (the symbolic derivation), whose
`response_symbolic` is checked with the values put in. Besides the response (at 31
times and at 40 of the sketch's samples, to 1e-6 of its scale) each output's 0- and 0+
values, its ODE's transfer function (exactly for networks), its poles and the final
value of a step response are compared.

Nothing here reads symdyn's derivation or solution code. Each assertion names the
generator's seed and the problem file's text.
"""

from __future__ import annotations

import json
import math
import random
from fractions import Fraction

import numpy as np
import pytest
import sympy
from scipy.linalg import expm

import symdyn

s = sympy.Symbol("s")
T = sympy.Symbol("t")

VALUES = [Fraction(1, 2), Fraction(1), Fraction(3, 2), Fraction(2), Fraction(3)]
AMPLITUDES = [Fraction(1), Fraction(2), Fraction(5), Fraction(-3)]
INITIALS = [Fraction(-2), Fraction(-1), Fraction(1, 2), Fraction(1), Fraction(3)]


def toml_value(q: Fraction) -> str:
    return str(q.numerator) if q.denominator == 1 else f'"{q.numerator}/{q.denominator}"'


# ---------------------------------------------------------------------------
# the independent models
# ---------------------------------------------------------------------------


def input_laplace(shape: str, amp: Fraction, w: Fraction | None):
    """U(s) of the input for t > 0 (zero before 0; a `constant` input is the same for
    t > 0), and u(t) as a python function."""
    a = sympy.Rational(amp.numerator, amp.denominator)
    if shape in ("step", "constant"):
        return a / s, lambda t: float(a)
    if shape == "ramp":
        return a / s**2, lambda t: float(a) * t
    if shape == "impulse":  # amplitude = the area
        return a + 0 * s, None
    ww = sympy.Rational(w.numerator, w.denominator)
    if shape == "exp":  # A e^{-a t}, w = the rate a
        return a / (s + ww), lambda t: float(a) * math.exp(-float(ww) * t)
    if shape == "cos":
        return a * s / (s**2 + ww**2), lambda t: float(a) * math.cos(float(ww) * t)
    return a * ww / (s**2 + ww**2), lambda t: float(a) * math.sin(float(ww) * t)


def strictly_proper(Y):
    """Y(s) less its polynomial part (the impulses at t = 0, which are no part of y for t > 0)."""
    num, den = sympy.fraction(sympy.cancel(sympy.together(Y)))
    return sympy.Poly(num, s).rem(sympy.Poly(den, s)).as_expr() / den


def rational_time_response(Y, times):
    """y(t) for the strictly proper rational Y(s) (exact rational coefficients),
    by the matrix exponential of its controllable companion realisation."""
    num, den = sympy.fraction(sympy.cancel(strictly_proper(Y)))
    num_p, den_p = sympy.Poly(num, s), sympy.Poly(den, s)
    lead = den_p.LC()
    dc = [c / lead for c in reversed(den_p.all_coeffs())]  # a0..a_{n-1}, 1
    nc = [c / lead for c in reversed(num_p.all_coeffs())]
    n = den_p.degree()
    if num_p.is_zero:
        return np.zeros(len(times))
    assert num_p.degree() < n, f"Y(s) not strictly proper: {Y}"
    A = np.zeros((n, n))
    A[:-1, 1:] = np.eye(n - 1)
    A[-1, :] = [-float(c) for c in dc[:-1]]
    B = np.zeros(n)
    B[-1] = 1.0
    C = np.zeros(n)
    C[: len(nc)] = [float(c) for c in nc]
    return expm(A[None] * np.asarray(times, float)[:, None, None]) @ B @ C


def poly_det(M):
    """det M for a matrix of polynomials in s with rational coefficients, exactly."""
    from sympy.polys.matrices import DomainMatrix

    ring = sympy.QQ[s]
    return ring.to_sympy(DomainMatrix.from_Matrix(M).convert_to(ring).det())


class Electrical:
    """A random RLC network with one source, built as edges (kind, name, a, b, value)."""

    def __init__(self, seed: int, shape: str, initial: str, degenerate: bool = False):
        rng = random.Random(seed)
        self.seed = seed
        while True:
            n = rng.randint(3, 6)
            nodes = ["g"] + [str(k) for k in range(1, n + 1)]
            order = nodes[:]
            rng.shuffle(order)
            pairs = []
            for k in range(1, len(order)):  # a random spanning tree
                pairs.append((order[k], order[rng.randrange(k)]))
            for _ in range(rng.randint(1, 3)):
                a, b = rng.sample(nodes, 2)
                if (a, b) not in pairs and (b, a) not in pairs:
                    pairs.append((a, b))
            # the degenerate cases lean to capacitor loops (even seeds) or inductor cut sets
            pool = ("RCCCL" if seed % 2 == 0 else "RCLLL") if degenerate else "RCL"
            kinds = [rng.choice(pool) for _ in pairs]
            storage = sum(k in "CL" for k in kinds)
            if "C" not in kinds or "L" not in kinds or storage > 6:
                continue
            src_kind = rng.choice(["voltage_source", "current_source"])
            # the source on ["g", node] mostly; reversed, or between two nodes, otherwise
            src_a, src_b = "g", rng.choice(nodes[1:])
            if rng.random() < 0.4:
                src_a, src_b = rng.sample(nodes, 2)
            edges = []
            count = {"R": 0, "C": 0, "L": 0}
            for (a, b), k in zip(pairs, kinds):
                count[k] += 1
                a, b = (a, b) if rng.random() < 0.5 else (b, a)
                edges.append((k, f"{k}{count[k]}", a, b, rng.choice(VALUES)))
            edges.append(("V" if src_kind == "voltage_source" else "I", "U", src_a, src_b, None))
            kind_of = self.degenerate(nodes, edges)
            if bool(kind_of) != bool(degenerate) or (degenerate in ("cloop", "lcut") and kind_of != degenerate):
                continue
            break
        self.nodes, self.edges, self.src_kind = nodes, edges, src_kind
        self.shape = shape
        self.amp = rng.choice(AMPLITUDES)
        self.w = rng.choice([Fraction(1, 2), Fraction(2), Fraction(3)]) if shape in PARAMETRIC else None
        caps = [e for e in edges if e[0] == "C"]
        inds = [e for e in edges if e[0] == "L"]
        self.outputs = [f"v_{rng.choice(caps)[1]}", f"i_{rng.choice(inds)[1]}"]
        # every other case also a resistor's current or voltage: no storage, it may jump
        # at 0 (its own generator, so that the systems above stay as they were)
        extra = random.Random(seed * 7 + 1)
        resistors = [e for e in edges if e[0] == "R"]
        if resistors and extra.random() < 0.5:
            self.outputs.append(extra.choice(["i_", "v_"]) + extra.choice(resistors)[1])
        # the state at 0-: "all" gives every capacitor voltage and inductor current
        self.init = {}
        storage = caps + inds
        if initial == "some":  # the others start at rest (README, rule 3)
            storage = rng.sample(storage, rng.randint(1, len(storage) - 1))
        if initial in ("all", "some"):
            for e in storage:
                self.init[("v_" if e[0] == "C" else "i_") + e[1]] = rng.choice(INITIALS)
        if initial == "circulation":
            # inductor currents from loop currents around the passive elements' cycles:
            # Kirchhoff's current law holds at 0- at every node, so around an inductor cut
            # set too (the source is zero before 0); the capacitors start at rest
            import networkx as nx

            graph = nx.Graph()
            graph.add_edges_from((e[2], e[3]) for e in edges if e[0] in "RCL")
            flow = {}
            for cycle in nx.cycle_basis(graph):
                amount = rng.choice(INITIALS)
                for u, v in zip(cycle, cycle[1:] + cycle[:1]):
                    flow[(u, v)] = flow.get((u, v), 0) + amount
                    flow[(v, u)] = flow.get((v, u), 0) - amount
            for e in inds:
                self.init[f"i_{e[1]}"] = Fraction(flow.get((e[2], e[3]), 0))
        if initial == "potentials":
            # every capacitor charged from node potentials at 0- (the source, zero before
            # 0, joins equal potentials): consistent around a capacitor loop (README rule 2);
            # the inductors start at rest
            phi = {v: Fraction(0) if v == "g" else rng.choice(INITIALS) for v in nodes}
            src = edges[-1]
            if src[0] == "V":
                phi[src[3]] = phi[src[2]]
            for e in caps:
                self.init[f"v_{e[1]}"] = phi[e[2]] - phi[e[3]]

    @staticmethod
    def degenerate(nodes, edges):
        """A loop of capacitors and the voltage source, or a cut set of inductors and
        the current source (dependent storage): excluded from the random cases."""
        parent = {v: v for v in nodes}

        def find(v):
            while parent[v] != v:
                v = parent[v]
            return v

        for k, _, a, b, _ in edges:
            if k in "CV":
                ra, rb = find(a), find(b)
                if ra == rb:
                    return "cloop"
                parent[ra] = rb
        parent = {v: v for v in nodes}
        for k, _, a, b, _ in edges:
            if k in "RCV":
                parent[find(a)] = find(b)
        return "lcut" if len({find(v) for v in nodes}) > 1 else None

    def toml(self) -> str:
        kind = {"R": "resistor", "C": "capacitor", "L": "inductor"}
        lines = [f'title = "crosscheck electrical seed {self.seed}"', ""]
        for k, name, a, b, val in self.edges:
            lines.append("[[element]]")
            if k in "VI":
                lines += [f'kind = "{self.src_kind}"', f'name = "{name}"', f'nodes = ["{a}", "{b}"]',
                          f'input = "{self.shape}"', f"amplitude = {toml_value(self.amp)}"]
                if self.w is not None:
                    lines.append(f"{PARAMETRIC[self.shape]} = {toml_value(self.w)}")
            else:
                # a capacitor to ground written on its one node, [a] (every other seed)
                where = f'["{a}"]' if (k == "C" and b == "g" and self.seed % 2) else f'["{a}", "{b}"]'
                lines += [f'kind = "{kind[k]}"', f'name = "{name}"', f'nodes = {where}',
                          f"value = {toml_value(val)}"]
            lines.append("")
        if self.init:
            lines.append("[initial]")
            lines += [f"{k} = {toml_value(v)}" for k, v in self.init.items()]
            lines.append("")
        lines += ["[solve]", "outputs = [" + ", ".join(f'"{o}"' for o in self.outputs) + "]", ""]
        return "\n".join(lines)

    def laplace(self, with_input=True, with_initial=True):
        """Y(s) of each output by modified nodal analysis from 0-."""
        idx = {v: k for k, v in enumerate(self.nodes[1:])}
        extra = [e for e in self.edges if e[0] in "LV"]
        size = len(idx) + len(extra)
        M = sympy.zeros(size, size)
        rhs = sympy.zeros(size, 1)
        U, _ = input_laplace(self.shape, self.amp, self.w)
        U = U if with_input else 0
        row = {e[1]: len(idx) + k for k, e in enumerate(extra)}

        def stamp_current(a, b, col_coeffs, const):
            # a current a -> b, sum(coeff * unknown) + const, leaves a and enters b
            for node, sign in ((a, 1), (b, -1)):
                if node == "g":
                    continue
                for col, c in col_coeffs:
                    M[idx[node], col] += sign * c
                rhs[idx[node]] -= sign * const

        def across(a, b):  # (column, coefficient) pairs of v_a - v_b
            return [(idx[n], sgn) for n, sgn in ((a, 1), (b, -1)) if n != "g"]

        for k, name, a, b, val in self.edges:
            v = sympy.Rational(val.numerator, val.denominator) if val is not None else None
            if k == "R":
                stamp_current(a, b, [(c, g / v) for c, g in across(a, b)], 0)
            elif k == "C":
                v0 = self.init.get(f"v_{name}", 0) if with_initial else 0
                v0 = sympy.Rational(v0.numerator, v0.denominator) if v0 else 0
                stamp_current(a, b, [(c, g * v * s) for c, g in across(a, b)], -v * v0)
            elif k == "L":
                i0 = self.init.get(f"i_{name}", 0) if with_initial else 0
                i0 = sympy.Rational(i0.numerator, i0.denominator) if i0 else 0
                r = row[name]
                stamp_current(a, b, [(r, 1)], 0)
                for c, g in across(a, b):  # v_a - v_b - L s I = -L i0
                    M[r, c] += g
                M[r, r] += -v * s
                rhs[r] = -v * i0
            elif k == "I":  # delivers U from a into b
                stamp_current(a, b, [], U)
            else:  # V: v_b - v_a = U, its current a -> b through it
                r = row[name]
                stamp_current(a, b, [(r, 1)], 0)
                for c, g in across(a, b):
                    M[r, c] -= g
                rhs[r] = U
        det = poly_det(M)
        assert det != 0, "a singular network"
        q = sympy.fraction(sympy.together(U))[1] if with_input else sympy.Integer(1)
        rhs = rhs.applyfunc(lambda e: sympy.cancel(e * q))  # polynomials in s
        out = {}
        for o in self.outputs:
            name = o.split("_", 1)[1]
            e = next(e for e in self.edges if e[1] == name)
            c = sympy.zeros(1, size)
            if e[0] == "C" or (e[0] == "R" and o.startswith("v_")):
                for col, g in across(e[2], e[3]):
                    c[0, col] += g
            elif e[0] == "R":  # i_R = (v_a - v_b)/R
                for col, g in across(e[2], e[3]):
                    c[0, col] += g / sympy.Rational(e[4].numerator, e[4].denominator)
            else:
                c[0, row[name]] = 1
            bordered = M.row_join(rhs).col_join(c.row_join(sympy.zeros(1, 1)))
            out[o] = sympy.cancel(-poly_det(bordered) / (det * q))
        return out, det


class Mechanical:
    """Random masses (one per node), springs and dampers between nodes or to ground,
    one force source on a mass."""

    def __init__(self, seed: int, shape: str, initial: str):
        rng = random.Random(seed)
        self.seed, self.shape = seed, shape
        n = rng.randint(1, 3)
        nodes = [str(k) for k in range(1, n + 1)]
        while True:
            springs, dampers = [], []
            for k in range(n):  # connect node k+1 to ground or an earlier node
                other = "g" if k == 0 else rng.choice(["g"] + nodes[:k])
                (springs if rng.random() < 0.6 else dampers).append((nodes[k], other))
            for _ in range(rng.randint(0, 2)):
                a, b = rng.sample(nodes + ["g"], 2)
                (springs if rng.random() < 0.5 else dampers).append((a, b))
            if springs and n + len(springs) <= 6:
                break

        def orient(pair):  # either end first: the sign conventions are what is tested
            return pair if rng.random() < 0.5 else (pair[1], pair[0])

        self.nodes = nodes
        self.masses = [(f"M{k}", nd, rng.choice(VALUES)) for k, nd in enumerate(nodes, 1)]
        self.springs = [(f"k{k}", *orient(p), rng.choice(VALUES) * 2) for k, p in enumerate(springs, 1)]
        self.dampers = [(f"b{k}", *orient(p), rng.choice(VALUES)) for k, p in enumerate(dampers, 1)]
        self.src = ("g", rng.choice(nodes))  # delivers F out of src[0] into src[1]
        if rng.random() < 0.4:
            self.src = tuple(rng.sample(nodes + ["g"], 2))
        self.amp = rng.choice(AMPLITUDES)
        self.w = rng.choice([Fraction(1, 2), Fraction(2), Fraction(3)]) if shape in PARAMETRIC else None
        self.outputs = [f"v_{rng.choice(self.masses)[0]}", f"F_{rng.choice(self.springs)[0]}"]
        if rng.random() < 0.5 or initial == "disp":
            self.outputs.append(f"x_{rng.choice(self.masses)[0]}")
        extra = random.Random(seed * 7 + 1)  # a damper's force, F_b = b (v_a - v_b), may jump
        if self.dampers and extra.random() < 0.5:
            self.outputs.append(f"F_{extra.choice(self.dampers)[0]}")
        self.init = {}
        if initial in ("all", "disp"):
            for m in self.masses:
                self.init[f"v_{m[0]}"] = rng.choice(INITIALS)
        if initial == "all":
            for k in self.springs:
                self.init[f"F_{k[0]}"] = rng.choice(INITIALS)
        if initial == "disp":
            # displacements from the unstretched configuration (README, rule 4): every
            # spring's force at 0- is k times its deflection, a node not given stays at 0
            for m in rng.sample(self.masses, rng.randint(1, len(self.masses))):
                self.init[f"x_{m[0]}"] = rng.choice(INITIALS)

    def toml(self) -> str:
        lines = [f'title = "crosscheck mechanical seed {self.seed}"', "", "[[element]]",
                 'kind = "force_source"', 'name = "F"', f'nodes = ["{self.src[0]}", "{self.src[1]}"]',
                 f'input = "{self.shape}"', f"amplitude = {toml_value(self.amp)}"]
        if self.w is not None:
            lines.append(f"{PARAMETRIC[self.shape]} = {toml_value(self.w)}")
        lines.append("")
        for name, nd, val in self.masses:
            lines += ["[[element]]", 'kind = "mass"', f'name = "{name}"', f'nodes = ["{nd}"]',
                      f"value = {toml_value(val)}", ""]
        for kind, group in (("spring", self.springs), ("damper", self.dampers)):
            for name, a, b, val in group:
                lines += ["[[element]]", f'kind = "{kind}"', f'name = "{name}"',
                          f'nodes = ["{a}", "{b}"]', f"value = {toml_value(val)}", ""]
        if self.init:
            lines.append("[initial]")
            lines += [f"{k} = {toml_value(v)}" for k, v in self.init.items()]
            lines.append("")
        lines += ["[solve]", "outputs = [" + ", ".join(f'"{o}"' for o in self.outputs) + "]", ""]
        return "\n".join(lines)

    def matrices(self):
        """x' = A x + B u with x = (v_1..v_n, F_k1..): Newton on each mass, the spring laws."""
        n, m = len(self.nodes), len(self.springs)
        idx = {nd: k for k, nd in enumerate(self.nodes)}
        A = np.zeros((n + m, n + m))
        B = np.zeros(n + m)
        mass = {nd: float(val) for _, nd, val in self.masses}
        # through variable positive a -> b: it leaves node a (a force -F on a) and enters b (+F)
        for j, (_, a, b, kval) in enumerate(self.springs):
            for nd, sign in ((a, -1), (b, 1)):
                if nd != "g":
                    A[idx[nd], n + j] += sign / mass[nd]
                    A[n + j, idx[nd]] += -sign * float(kval)  # F' = k (v_a - v_b)
        for _, a, b, bval in self.dampers:
            for nd, sign in ((a, -1), (b, 1)):
                if nd == "g":
                    continue
                for nd2, sign2 in ((a, 1), (b, -1)):  # F_b = b (v_a - v_b)
                    if nd2 != "g":
                        A[idx[nd], idx[nd2]] += sign * sign2 * float(bval) / mass[nd]
        for nd, sign in zip(self.src, (-1, 1)):  # it pulls src[0] back, pushes src[1] on
            if nd != "g":
                B[idx[nd]] += sign / mass[nd]
        return A, B

    def simulate(self, times, before=False):
        """Each output at the times: states (v, F_k, x), x' = v, by the matrix exponential
        (before=True: the values at 0-)."""
        A, B = self.matrices()
        n, nm = A.shape[0], len(self.masses)
        big_n = n + nm
        x0 = np.zeros(big_n)
        pos = {nd: float(self.init.get(f"x_{name}", 0)) for name, nd, _ in self.masses}
        pos["g"] = 0.0
        for k, (name, _, _) in enumerate(self.masses):
            x0[k] = float(self.init.get(f"v_{name}", 0))
            x0[n + k] = pos[self.masses[k][1]]
        for j, (name, a, b, kval) in enumerate(self.springs):
            if any(key.startswith("x_") for key in self.init):
                x0[nm + j] = float(kval) * (pos[a] - pos[b])
            else:
                x0[nm + j] = float(self.init.get(f"F_{name}", 0))
        col = {}
        for k, (name, _, _) in enumerate(self.masses):
            col[f"v_{name}"], col[f"x_{name}"] = k, n + k
        col.update({f"F_{name}": nm + j for j, (name, *_r) in enumerate(self.springs)})
        col_b = {f"F_{d[0]}" for d in self.dampers}
        if before:
            return {o: self.damper_force(o, x0) if o in col_b else x0[col[o]] for o in self.outputs}
        a = float(self.amp)
        # the input's own generator: z' = G z, u = z[0]
        if self.shape in ("step", "constant"):
            G, z0 = np.zeros((1, 1)), np.array([a])
        elif self.shape == "ramp":
            G, z0 = np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([0.0, a])
        elif self.shape == "impulse":  # the velocities jump by B times the area
            x0[:n] += B * a
            G, z0 = np.zeros((0, 0)), np.zeros(0)
        elif self.shape == "exp":
            G, z0 = np.array([[-float(self.w)]]), np.array([a])
        else:
            w = float(self.w)
            G, z0 = np.array([[0.0, w], [-w, 0.0]]), np.array([0.0, a] if self.shape == "sin" else [a, 0.0])
        q = G.shape[0]
        big = np.zeros((big_n + q, big_n + q))
        big[:n, :n] = A
        if q:
            big[:n, big_n] = B
        big[n:big_n, :nm] = np.eye(nm)  # x' = v
        big[big_n:, big_n:] = G
        X0 = np.concatenate([x0, z0])
        states = expm(big[None] * np.asarray(times, float)[:, None, None]) @ X0
        return {o: self.damper_force(o, states.T) if o in col_b else states[:, col[o]]
                for o in self.outputs}

    def damper_force(self, output, states):
        _, a, b, bval = next(d for d in self.dampers if f"F_{d[0]}" == output)
        vel = {nd: states[k] for k, (_, nd, _) in enumerate(self.masses)}
        vel["g"] = 0.0
        return float(bval) * (vel[a] - vel[b])


# ---------------------------------------------------------------------------
# running symdyn
# ---------------------------------------------------------------------------


def run_symdyn(text: str, tmp_path, tag: str):
    path = tmp_path / f"{tag}.toml"
    path.write_text(text)
    sol = symdyn.solve(symdyn.load_problem(str(path)))
    return json.loads(json.dumps(symdyn.to_json(sol)))


def named_parameters(text: str):
    """The same problem with each element's value and the source's amplitude moved into
    [parameters] under the element's name (README: a value defaults to the parameter of
    the element's name): symdyn then derives with symbols and puts the numbers in after.
    Returns the text and the values {name: number}."""
    lines, values, name = [], {}, None
    for line in text.splitlines():
        if line.startswith("name = "):
            name = line.split('"')[1]
        if name and line.startswith(("value = ", "amplitude = ")):
            values[name] = line.split(" = ", 1)[1]
            continue
        lines.append(line)
    params = ["[parameters]"] + [f"{k} = {v}" for k, v in values.items()] + [""]
    out = lines[:2] + params + lines[2:]
    return "\n".join(out), {k: sympy.Rational(v.strip('"')) for k, v in values.items()}


def assert_symbolic_agrees(tag, text, out, values, times):
    """response_symbolic with the values put in is the response."""
    if out.get("response_symbolic") is None:
        return
    expr = sympy.sympify(out["response_symbolic"], locals={k: sympy.Symbol(k) for k in values} | {"t": T})
    expr = expr.subs({sympy.Symbol(k): v for k, v in values.items()})
    f = sympy.lambdify(T, expr, modules=["numpy"])
    theirs = np.array([complex(f(x)).real for x in times], dtype=float)
    compare(tag + " response_symbolic", text, out["variable"], symdyn_curve(out, times)[0], theirs, times)


def ode_transfer_function(out: dict, values: dict):
    """rhs(s)/lhs(s) of symdyn's input-output ODE (its one source), the values put in."""
    names = {k: sympy.Symbol(k) for k in values}
    subs = {names[k]: v for k, v in values.items()}
    lhs = sum(sympy.sympify(c, locals=names).subs(subs) * s**k for k, c in enumerate(out["ode"]["lhs"]))
    (rhs_coeffs,) = out["ode"]["rhs"].values()
    rhs = sum(sympy.sympify(c, locals=names).subs(subs) * s**k for k, c in enumerate(rhs_coeffs))
    return sympy.cancel(rhs / lhs)


def symdyn_curve(out: dict, times):
    expr = sympy.sympify(out["response"], locals={"t": T})
    assert expr.free_symbols <= {T}, f"response has symbols {expr.free_symbols}"
    f = sympy.lambdify(T, expr, modules=["numpy"])
    return np.array([complex(f(t)).real for t in times], dtype=float), expr


def sketch_samples(out: dict):
    """The sketch's samples (at most 40 of them, spread over the curve drawn)."""
    st, sy = np.asarray(out["sketch"]["t"], float), np.asarray(out["sketch"]["y"], float)
    assert len(st) == len(sy) and len(st) >= 2
    pick = np.unique(np.linspace(0, len(st) - 1, min(40, len(st))).astype(int))
    return st[pick], sy[pick]


def compare(tag, text, name, mine, theirs, times):
    scale = max(1.0, float(np.max(np.abs(mine))))
    err = float(np.max(np.abs(mine - theirs)))
    if err > 1e-6 * scale:
        k = int(np.argmax(np.abs(mine - theirs)))
        raise AssertionError(
            f"{tag}: {name} differs by {err:.3g} (scale {scale:.3g}); at t = {times[k]:.4g} "
            f"symdyn {theirs[k]:.10g}, independent {mine[k]:.10g}\n--- problem file ---\n{text}")


def poly_roots(expr):
    """The distinct roots of a polynomial in s (numbers, to 30 digits)."""
    poly = sympy.Poly(expr, s)
    if poly.degree() <= 0:
        return []
    return [complex(r) for r in poly.sqf_part().nroots(n=30, maxsteps=500)]


def as_complex(text):
    return complex(sympy.N(sympy.sympify(text)))


def assert_poles(tag, text, name, symdyn_poles, required, allowed):
    """Every pole of the minimal transfer function is one of symdyn's, and every one
    of symdyn's is a natural frequency of the system."""
    got = [as_complex(p) for p in symdyn_poles]
    for r in required:
        assert any(abs(g - r) < 1e-7 * max(1, abs(r)) for g in got), (
            f"{tag}: {name}: pole {r} missing from symdyn's {got}\n{text}")
    for g in got:
        assert any(abs(g - r) < 1e-7 * max(1, abs(r)) for r in allowed), (
            f"{tag}: {name}: symdyn's pole {g} is no natural frequency {list(allowed)}\n{text}")


def sample_times(poles, w):
    rates = [abs(p.real) for p in poles if abs(p.real) > 1e-9]
    span = 5.0 / min(rates) if rates else 10.0
    span = min(max(span, 2.0), 30.0)
    if w is not None:
        span = min(span, 12 * math.pi / float(w))
    return np.linspace(0.0, span, 31)


SHAPES = ["step", "impulse", "step", "ramp", "sin", "exp", "step", "cos"]
PARAMETRIC = {"sin": "frequency", "cos": "frequency", "exp": "rate"}


def electrical_cases():
    cases = []
    for k in range(13):
        seed = 1000 + k
        shape = SHAPES[k % len(SHAPES)]
        initial = ["rest", "all", "some"][k % 3]
        cases.append(pytest.param(seed, shape, initial, id=f"elec-{seed}-{shape}-{initial}"))
    return cases


def mechanical_cases():
    cases = []
    for k in range(10):
        seed = 2000 + k
        shape = SHAPES[k % len(SHAPES)]
        initial = ["rest", "all", "disp"][k % 3]
        cases.append(pytest.param(seed, shape, initial, id=f"mech-{seed}-{shape}-{initial}"))
    return cases


def degenerate_cases():
    # capacitor loops (a source across a capacitor included) and inductor cut sets, from
    # rest: dependent storage, whose variables may jump at 0 under a step; the README
    # (Correctness rules, DESIGN 4) treats inputs as distributions from 0-, as the
    # Laplace model here does
    rest = [pytest.param(3000 + k, "step", "rest", True, id=f"elec-degenerate-{3000 + k}")
            for k in range(4)]
    # capacitor loops charged consistently at 0-
    charged = [pytest.param(3100 + k, shape, "potentials", "cloop", id=f"elec-cloop-{3100 + k}-{shape}-charged")
               for k, shape in enumerate(["step", "impulse", "sin"])]
    # inductor cut sets with currents at 0- that satisfy the current law
    charged += [pytest.param(3200 + k, shape, "circulation", "lcut", id=f"elec-lcut-{3200 + k}-{shape}-charged")
                for k, shape in enumerate(["step", "ramp"])]
    return rest + charged


def constant_cases():
    """A `constant` input with every storage value given at 0-: for t > 0 the input is
    the step's, and with no dependent storage nothing jumps, so the response is the
    step's from that state. (The steady-state start is tested below.)"""
    return [pytest.param(5000 + k, "constant", "all", False, id=f"elec-{5000 + k}-constant-all")
            for k in range(2)]


def steady_constant_seeds(count=2):
    """Seeds whose network has a unique DC state (det M(0) != 0)."""
    seeds, seed = [], 6000
    while len(seeds) < count:
        net = Electrical(seed, "constant", "rest")
        if net.laplace()[1].subs(s, 0) != 0:
            seeds.append(seed)
        seed += 1
    return seeds


@pytest.mark.parametrize("seed", steady_constant_seeds())
def test_random_electrical_constant_input_starts_in_steady_state(seed, tmp_path):
    """README, the state at 0-, rules 1 and 3: a constant input has its amplitude before
    0 and the storage starts in its steady state, so every output stays at its DC value
    A H(0) (capacitors open, inductors shorted) for all t."""
    net = Electrical(seed, "constant", "rest")
    text = net.toml()
    tag = f"electrical seed {seed} (constant, steady state)"
    result = run_symdyn(text, tmp_path, "c")
    H, _ = net.laplace(with_initial=False)
    U, _ = input_laplace("constant", net.amp, None)
    times = np.linspace(0, 10, 21)
    for out in result["outputs"]:
        name = out["variable"]
        dc = float(sympy.cancel(H[name] / U).subs(s, 0) * U * s)
        theirs, _ = symdyn_curve(out, times)
        compare(tag, text, name, np.full(len(times), dc), theirs, times)
        for v in out["initial_values"]["0-"][:1]:
            assert abs(float(sympy.sympify(v)) - dc) < 1e-9 * max(1, abs(dc)), f"{tag}: {name}(0-) {v} != {dc}\n{text}"


@pytest.mark.parametrize("seed,shape,initial,degenerate",
                         [pytest.param(*p.values, False, id=p.id) for p in electrical_cases()]
                         + degenerate_cases() + constant_cases())
def test_random_electrical(seed, shape, initial, degenerate, tmp_path):
    net = Electrical(seed, shape, initial, degenerate)
    text, values = net.toml(), {}
    if seed % 3 == 0:
        text, values = named_parameters(text)
    tag = f"electrical seed {seed} ({shape}, {initial}{', degenerate' if degenerate else ''})"
    result = run_symdyn(text, tmp_path, "e")
    Ys, det = net.laplace()
    Hs, _ = net.laplace(with_input=True, with_initial=False)
    U, _ = input_laplace(shape, net.amp, net.w)
    natural = poly_roots(det)
    times = sample_times(natural, net.w if shape in ("sin", "cos") else None)
    for out in result["outputs"]:
        name = out["variable"]
        Y = Ys[name]
        mine = rational_time_response(Y, times)
        theirs, _ = symdyn_curve(out, times)
        compare(tag, text, name, mine, theirs, times)
        assert_symbolic_agrees(tag, text, out, values, times)
        sk_t, sk_y = sketch_samples(out)
        compare(tag + " sketch", text, name, rational_time_response(Y, sk_t), sk_y, sk_t)
        # y(0+) = lim s Y(s), y(0-) the given initial value (an ODE of order 0, y = c u,
        # lists no initial values)
        if not out["initial_values"]["0+"]:
            assert len(out["ode"]["lhs"]) == 1, f"{tag}: {name}: no 0+ values\n{text}"
        else:
            y0p = float(sympy.limit(s * strictly_proper(Y), s, sympy.oo))
            got0p = float(sympy.sympify(out["initial_values"]["0+"][0]))
            assert abs(got0p - y0p) < 1e-9 * max(1, abs(y0p)), f"{tag}: {name}(0+) {got0p} != {y0p}\n{text}"
            y0m = float(net.init.get(name, 0))
            got0m = float(sympy.sympify(out["initial_values"]["0-"][0]))
            # a resistor's value at 0- follows from the state (at rest: 0), not checked here
            assert (name.split("_", 1)[1].startswith("R") and net.init) or abs(got0m - y0m) < 1e-12, f"{tag}: {name}(0-) {got0m} != {y0m}\n{text}"
        # the poles of the transfer function from the source
        H = sympy.cancel(Hs[name] / U)
        assert sympy.cancel(ode_transfer_function(out, values) - H) == 0, (
            f"{tag}: {name}: the ODE's transfer function {ode_transfer_function(out, values)} != {H}\n{text}")
        hden = sympy.fraction(H)[1]
        required = poly_roots(hden) if H != 0 else []
        tfs = out["transfer_functions"]
        assert len(tfs) == 1, f"{tag}: {name}: {len(tfs)} transfer functions"
        if H == 0:
            assert all(sympy.sympify(c) == 0 for c in tfs[0]["numerator"]), f"{tag}: {name}: H(s) = 0\n{text}"
        else:
            assert_poles(tag, text, name, tfs[0]["poles"], required, natural)
        # the final value of a step response when the response settles
        fv = out["key_figures"]["final_value"] if out["key_figures"] else None
        sY = sympy.cancel(s * Y)
        poles_sY = poly_roots(sympy.fraction(sY)[1])
        if shape in ("step", "constant") and all(p.real < -1e-9 for p in poles_sY):
            want = float(sY.subs(s, 0))
            assert fv is not None, f"{tag}: {name}: no final value, expected {want}\n{text}"
            assert abs(float(fv) - want) < 1e-7 * max(1, abs(want)), f"{tag}: {name}: final {fv} != {want}\n{text}"


def col_of(sysm, name):
    """The column of v_M or F_k in the state (v_1..v_n, F_k1..)."""
    names = [f"v_{m[0]}" for m in sysm.masses] + [f"F_{k[0]}" for k in sysm.springs]
    return names.index(name)


@pytest.mark.parametrize("seed,shape,initial", mechanical_cases())
def test_random_mechanical(seed, shape, initial, tmp_path):
    sysm = Mechanical(seed, shape, initial)
    text, values = sysm.toml(), {}
    if seed % 3 == 0:
        text, values = named_parameters(text)
    tag = f"mechanical seed {seed} ({shape}, {initial})"
    result = run_symdyn(text, tmp_path, "m")
    A, B = sysm.matrices()
    eig = np.linalg.eigvals(A)
    times = sample_times(eig, sysm.w if shape in ("sin", "cos") else None)
    mine = sysm.simulate(times)
    before = sysm.simulate(times, before=True)
    for out in result["outputs"]:
        name = out["variable"]
        theirs, _ = symdyn_curve(out, times)
        compare(tag, text, name, mine[name], theirs, times)
        assert_symbolic_agrees(tag, text, out, values, times)
        sk_t, sk_y = sketch_samples(out)
        compare(tag + " sketch", text, name, sysm.simulate(sk_t)[name], sk_y, sk_t)
        got0p = float(sympy.sympify(out["initial_values"]["0+"][0]))
        assert abs(got0p - mine[name][0]) < 1e-9 * max(1, abs(mine[name][0])), (
            f"{tag}: {name}(0+) {got0p} != {mine[name][0]}\n{text}")
        got0m = float(sympy.sympify(out["initial_values"]["0-"][0]))
        assert abs(got0m - before[name]) < 1e-9 * max(1, abs(before[name])), (
            f"{tag}: {name}(0-) {got0m} != {before[name]}\n{text}")
        # symdyn's ODE against c (sI - A)^-1 B at a few points s
        H = ode_transfer_function(out, values)
        for sv in (0.3 + 0.7j, 1.1 - 0.4j, 2.0 + 1.5j):
            z = np.linalg.solve(sv * np.eye(len(A)) - A, B)
            if name.startswith("x_"):
                want = z[col_of(sysm, "v_" + name[2:])] / sv
            elif name in {f"F_{d[0]}" for d in sysm.dampers}:
                want = sysm.damper_force(name, z)
            else:
                want = z[col_of(sysm, name)]
            got = complex(H.subs(s, sv))
            assert abs(got - want) < 1e-9 * max(1, abs(want)), (
                f"{tag}: {name}: the ODE's H({sv}) = {got}, Newton's {want}\n{text}")
        allowed = np.append(eig, 0.0) if name.startswith("x_") else eig  # x = integral of v
        for p in out["transfer_functions"][0]["poles"] or []:
            g = as_complex(p)
            assert np.min(np.abs(allowed - g)) < 1e-6 * max(1, abs(g)), f"{tag}: {name}: pole {g} not in {eig}\n{text}"


# ---------------------------------------------------------------------------
# dependent storage by hand: the jumps a step forces at 0 (README: inputs as
# distributions from 0-), derived without the Laplace model above
# ---------------------------------------------------------------------------

CAPACITOR_LOOP = """
title = "step source across two capacitors in series"
[[element]]
kind = "voltage_source"
name = "U"
nodes = ["g", "1"]
input = "step"
amplitude = 3
[[element]]
kind = "capacitor"
name = "C1"
nodes = ["1", "2"]
value = 1
[[element]]
kind = "capacitor"
name = "C2"
nodes = ["2", "g"]
value = 2
[[element]]
kind = "resistor"
name = "R"
nodes = ["2", "g"]
value = 1
[solve]
outputs = ["v_C2", "v_C1"]
"""

INDUCTOR_CUTSET = """
title = "step current into two inductors"
[[element]]
kind = "current_source"
name = "U"
nodes = ["g", "1"]
input = "step"
amplitude = 3
[[element]]
kind = "inductor"
name = "L1"
nodes = ["1", "g"]
value = 1
[[element]]
kind = "inductor"
name = "L2"
nodes = ["1", "2"]
value = 2
[[element]]
kind = "resistor"
name = "R"
nodes = ["2", "g"]
value = 1
[solve]
outputs = ["i_L2", "i_L1"]
"""


@pytest.mark.parametrize("text,expected", [
    # the loop U, C1, C2 at rest: the step's impulsive current charges C1 and C2 equally,
    # C1 v1 = C2 v2 and v1 + v2 = 3, so v_C2(0+) = 1; then (C1 + C2) v2' + v2/R = 0
    (CAPACITOR_LOOP, {"v_C2": lambda t: math.exp(-t / 3), "v_C1": lambda t: 3 - math.exp(-t / 3)}),
    # the cut set U, L1, L2: the impulsive voltage at node 1 is across L1 and L2 alike,
    # L1 i1 = L2 i2 and i1 + i2 = 3, so i_L2(0+) = 1; then (L1 + L2) i2' + R i2 = 0
    (INDUCTOR_CUTSET, {"i_L2": lambda t: math.exp(-t / 3), "i_L1": lambda t: 3 - math.exp(-t / 3)}),
], ids=["capacitor-loop", "inductor-cutset"])
def test_dependent_storage_jump_by_hand(text, expected, tmp_path):
    result = run_symdyn(text, tmp_path, "d")
    times = np.linspace(0, 10, 21)
    for out in result["outputs"]:
        name = out["variable"]
        theirs, _ = symdyn_curve(out, times)
        compare(f"hand case {name}", text, name, np.array([expected[name](t) for t in times]), theirs, times)


def test_capacitor_loop_laplace_agrees_with_hand():
    """The Laplace model of this file on the hand-derived capacitor loop."""
    net = Electrical.__new__(Electrical)
    net.nodes = ["g", "1", "2"]
    net.edges = [("V", "U", "g", "1", None), ("C", "C1", "1", "2", Fraction(1)),
                 ("C", "C2", "2", "g", Fraction(2)), ("R", "R", "2", "g", Fraction(1))]
    net.src_kind, net.shape, net.amp, net.w = "voltage_source", "step", Fraction(3), None
    net.outputs, net.init = ["v_C2"], {}
    Y, _ = net.laplace()
    assert sympy.simplify(Y["v_C2"] - 1 / (s + sympy.Rational(1, 3))) == 0


def test_inconsistent_capacitor_loop_initial_values_are_an_error(tmp_path):
    """README, the state at 0-, rules 2 and 5: a value of dependent storage must agree."""
    # U is zero before 0 (a step), so v_C1 + v_C2 = 0 at 0-: 1 + 1 cannot hold
    text = CAPACITOR_LOOP + "\n[initial]\nv_C1 = 1\nv_C2 = 1\n"
    with pytest.raises(symdyn.errors.SymdynError) as err:
        run_symdyn(text, tmp_path, "bad")
    assert "v_C1" in str(err.value) or "v_C2" in str(err.value), str(err.value)


def steady_mechanical_seeds(count=2):
    """Seeds whose state matrix is nonsingular: a unique steady state under a constant force."""
    seeds, seed = [], 7000
    while len(seeds) < count:
        A, _ = Mechanical(seed, "constant", "rest").matrices()
        if abs(np.linalg.det(A)) > 1e-9:
            seeds.append(seed)
        seed += 1
    return seeds


@pytest.mark.parametrize("seed", steady_mechanical_seeds())
def test_random_mechanical_constant_force_starts_in_steady_state(seed, tmp_path):
    """README, the state at 0-, rules 1, 3 and 4: under a constant force the system starts
    in the steady state of x' = A x + B u (A x = -B F: the springs carry the static load,
    a mass held only by dampers moves at constant speed) and stays there; a displacement is
    measured from the configuration at 0-, so x_M = v_M t."""
    sysm = Mechanical(seed, "constant", "rest")
    text = sysm.toml()
    tag = f"mechanical seed {seed} (constant, steady state)"
    result = run_symdyn(text, tmp_path, "c")
    A, B = sysm.matrices()
    xss = np.linalg.solve(A, -B * float(sysm.amp))
    col = {f"v_{name}": k for k, (name, _, _) in enumerate(sysm.masses)}
    col.update({f"F_{name}": len(sysm.masses) + j for j, (name, *_r) in enumerate(sysm.springs)})
    times = np.linspace(0, 10, 21)
    for out in result["outputs"]:
        name = out["variable"]
        if name.startswith("x_"):
            want = xss[col["v_" + name[2:]]] * times
        else:
            want = np.full(len(times), xss[col[name]])
        theirs, _ = symdyn_curve(out, times)
        compare(tag, text, name, want, theirs, times)


# ---------------------------------------------------------------------------
# nodes without a mass (springs in series, a spring and a damper in series):
# Newton in the Laplace domain from 0-, displacements from the unstretched
# configuration, (M s^2 + B s + K) X = F(s) + M (s x(0-) + v(0-)) + B x(0-)
# ---------------------------------------------------------------------------


class Junctions:
    def __init__(self, seed: int, shape: str):
        rng = random.Random(seed)
        self.seed, self.shape = seed, shape
        while True:
            n = rng.randint(2, 4)
            nodes = [str(k) for k in range(1, n + 1)]
            massive = set(rng.sample(nodes, rng.randint(1, n - 1)))
            elements = []
            for k, nd in enumerate(nodes):  # a spanning tree of springs and dampers
                other = "g" if k == 0 else rng.choice(["g"] + nodes[:k])
                elements.append((rng.choice("kkb"), nd, other) if rng.random() < 0.5 else
                                (rng.choice("kkb"), other, nd))
            for _ in range(rng.randint(0, 2)):
                a, b = rng.sample(nodes + ["g"], 2)
                elements.append((rng.choice("kb"), a, b))
            src = ("g", rng.choice(nodes))  # on a mass or on a junction
            springs = [e for e in elements if e[0] == "k"]
            if springs and len(massive) + len(springs) <= 6:
                break
        self.nodes, self.src, self.amp = nodes, src, rng.choice(AMPLITUDES)
        self.masses = {nd: rng.choice(VALUES) for nd in nodes if nd in massive}
        self.springs = [(f"k{j}", a, b, rng.choice(VALUES) * 2)
                        for j, (_, a, b) in enumerate([e for e in elements if e[0] == "k"], 1)]
        self.dampers = [(f"b{j}", a, b, rng.choice(VALUES))
                        for j, (_, a, b) in enumerate([e for e in elements if e[0] == "b"], 1)]
        mass_nodes = sorted(self.masses)
        self.init = {}
        for nd in mass_nodes:
            self.init[f"v_M{nd}"] = rng.choice(INITIALS)
        for nd in rng.sample(mass_nodes, rng.randint(1, len(mass_nodes))):
            self.init[f"x_M{nd}"] = rng.choice(INITIALS)
        junction_springs = [k for k in self.springs if k[1] not in massive or k[2] not in massive]
        self.outputs = [f"v_M{rng.choice(mass_nodes)}",
                        f"F_{rng.choice(junction_springs or self.springs)[0]}",
                        f"x_M{rng.choice(mass_nodes)}"]

    def toml(self):
        lines = [f'title = "crosscheck junctions seed {self.seed}"', "", "[[element]]",
                 'kind = "force_source"', 'name = "F"', f'nodes = ["{self.src[0]}", "{self.src[1]}"]',
                 f'input = "{self.shape}"', f"amplitude = {toml_value(self.amp)}", ""]
        for nd, val in self.masses.items():
            lines += ["[[element]]", 'kind = "mass"', f'name = "M{nd}"', f'nodes = ["{nd}"]',
                      f"value = {toml_value(val)}", ""]
        for kind, group in (("spring", self.springs), ("damper", self.dampers)):
            for name, a, b, val in group:
                lines += ["[[element]]", f'kind = "{kind}"', f'name = "{name}"',
                          f'nodes = ["{a}", "{b}"]', f"value = {toml_value(val)}", ""]
        lines += ["[initial]"] + [f"{k} = {toml_value(v)}" for k, v in self.init.items()] + [""]
        lines += ["[solve]", "outputs = [" + ", ".join(f'"{o}"' for o in self.outputs) + "]", ""]
        return "\n".join(lines)

    def positions(self):
        """x(0-) by the README's rule 4: given values; a node with a mass or a damper not
        given stays at 0; a node with neither sits where the spring forces on it balance."""
        R = sympy.Rational
        x = {"g": sympy.Integer(0)}
        for nd in self.nodes:
            key = f"x_M{nd}"
            if key in self.init:
                x[nd] = R(self.init[key].numerator, self.init[key].denominator)
            elif nd in self.masses or any(nd in d[1:3] for d in self.dampers):
                x[nd] = sympy.Integer(0)
        free = [nd for nd in self.nodes if nd not in x]
        unknowns = sympy.symbols(f"p0:{len(free)}")
        x.update(dict(zip(free, unknowns)))
        eqs = []
        for nd in free:
            eqs.append(sum(R(k.numerator, k.denominator) * (x[b] - x[a]) * (1 if a == nd else -1)
                           for _, a, b, k in self.springs if nd in (a, b)))
        sol = sympy.solve(eqs, unknowns, dict=True) if free else [{}]
        assert len(sol) == 1, f"no unique balance {sol}"
        return {nd: sympy.sympify(v).subs(sol[0]) for nd, v in x.items()}

    def laplace(self):
        R = sympy.Rational
        idx = {nd: k for k, nd in enumerate(self.nodes)}
        n = len(self.nodes)
        x0 = self.positions()
        M = sympy.zeros(n, n)
        rhs = sympy.zeros(n, 1)
        U, _ = input_laplace(self.shape, self.amp, None)
        for nd, m in self.masses.items():
            m = R(m.numerator, m.denominator)
            v0 = self.init[f"v_M{nd}"]
            M[idx[nd], idx[nd]] += m * s**2
            rhs[idx[nd]] += m * (s * x0[nd] + R(v0.numerator, v0.denominator))
        for group, law in ((self.springs, lambda c: c), (self.dampers, lambda c: c * s)):
            for _, a, b, c in group:
                c = R(c.numerator, c.denominator)
                for p, sp in ((a, 1), (b, -1)):
                    if p == "g":
                        continue
                    for q, sq in ((a, 1), (b, -1)):
                        if q != "g":
                            M[idx[p], idx[q]] += sp * sq * law(c)
                    if group is self.dampers:  # b (s X - x(0-)): its x(0-) term
                        rhs[idx[p]] += sp * c * (x0[a] - x0[b])
        for nd, sign in zip(self.src, (-1, 1)):
            if nd != "g":
                rhs[idx[nd]] += sign * U
        det = poly_det(M)
        assert det != 0
        X = M.LUsolve(rhs).applyfunc(sympy.cancel)
        out, before = {}, {}
        for o in self.outputs:
            kind, name = o.split("_", 1)
            if kind == "x":
                out[o], before[o] = X[idx[name[1:]]], x0[name[1:]]
            elif kind == "v":
                nd = name[1:]
                out[o] = sympy.cancel(s * X[idx[nd]] - x0[nd])
                before[o] = self.init[o]
            else:
                _, a, b, k = next(e for e in self.springs if e[0] == name)
                k = R(k.numerator, k.denominator)
                xa = X[idx[a]] if a != "g" else 0
                xb = X[idx[b]] if b != "g" else 0
                out[o] = sympy.cancel(k * (xa - xb))
                before[o] = k * (x0[a] - x0[b])
        return out, before, det


@pytest.mark.parametrize("seed,shape", [(8000 + k, ["step", "impulse", "ramp"][k % 3]) for k in range(5)])
def test_random_massless_junctions_from_displacements(seed, shape, tmp_path):
    sysm = Junctions(seed, shape)
    text, values = sysm.toml(), {}
    if seed % 3 == 0:
        text, values = named_parameters(text)
    tag = f"junctions seed {seed} ({shape})"
    result = run_symdyn(text, tmp_path, "j")
    Y, before, _ = sysm.laplace()
    times = np.linspace(0, 8, 33)
    for out in result["outputs"]:
        name = out["variable"]
        compare(tag, text, name, rational_time_response(Y[name], times), symdyn_curve(out, times)[0], times)
        assert_symbolic_agrees(tag, text, out, values, times)
        b = float(before[name])
        if out["initial_values"]["0-"]:
            got = float(sympy.sympify(out["initial_values"]["0-"][0]))
            assert abs(got - b) < 1e-9 * max(1, abs(b)), f"{tag}: {name}(0-) {got} != {b}\n{text}"
