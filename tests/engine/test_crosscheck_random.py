"""A randomized cross-check of symdyn's mechanical responses against an
independent model, where the state at 0- has displacements (README, the state at
0-, rule 4), and hand-derived cases of dependent storage.

Seeded random systems are written as problem files from the README's format only
and solved through the documented Python API (`symdyn.load_problem`, `symdyn.solve`,
`symdyn.to_json`); each output's JSON `response` (and its `initial_values`,
`transfer_functions` poles) is compared with a model written here from the physics:

* translational systems with displacements given at 0- (every spring's force at
  0- is k times its deflection): Newton's second law on every mass and the spring
  laws `F_k' = k (v_a - v_b)`, as first-order equations in (v, F_k, x), by the
  matrix exponential of the system augmented with the input's own generator;
  under a constant force, the steady state of x' = A x + B u;
* nodes without a mass (springs in series, a spring and a damper in series):
  `(M s^2 + B s + K) X = F(s) + M (s x(0-) + v(0-)) + B x(0-)` in rationals, with the
  README's rule 4 for the displacements at 0-.

By hand: a step into a capacitor loop and into an inductor cut set (the jumps at
0), the Laplace model of tests/fuzz on the capacitor loop, inconsistent loop values
refused.

The seeded electrical networks (RLC, one source on ground or between nodes, every
input shape, at rest, given in full or in part, capacitor loops and inductor cut
sets from rest and charged, constant inputs given in full or from their steady
state, a third in named parameters) and the mechanical ones at rest or given in
full are drawn by the hypothesis strategy of tests/fuzz/networks.py now
(tests/fuzz/test_fuzz_linear.py, in every domain), which shrinks a failure to the
smallest network. Nothing here reads symdyn's derivation or solution code.
"""

from __future__ import annotations

import json
import math
import random
import sys
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
import sympy
from scipy.linalg import expm

import symdyn

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "fuzz"))
from laplace_model import Element, System  # noqa: E402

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


def as_complex(text):
    return complex(sympy.N(sympy.sympify(text)))


def sample_times(poles, w):
    rates = [abs(p.real) for p in poles if abs(p.real) > 1e-9]
    span = 5.0 / min(rates) if rates else 10.0
    span = min(max(span, 2.0), 30.0)
    if w is not None:
        span = min(span, 12 * math.pi / float(w))
    return np.linspace(0.0, span, 31)


SHAPES = ["step", "impulse", "step", "ramp", "sin", "exp", "step", "cos"]
PARAMETRIC = {"sin": "frequency", "cos": "frequency", "exp": "rate"}


def mechanical_cases():
    """The displacements given at 0- (rule 4: the unstretched configuration); the
    rest and the whole state given are drawn by tests/fuzz/networks.py now."""
    cases = []
    for k in range(10):
        seed = 2000 + k
        shape = SHAPES[k % len(SHAPES)]
        initial = ["rest", "all", "disp"][k % 3]
        if initial == "disp":
            cases.append(pytest.param(seed, shape, initial, id=f"mech-{seed}-{shape}-{initial}"))
    return cases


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
    """The Laplace model of tests/fuzz (which the strategy's networks are checked
    against) on the hand-derived capacitor loop."""
    sy = System(0, "capacitor loop")
    sy.elements += [Element("V", "elec", "U", "g", "1", shape="step", amp=Fraction(3)),
                    Element("A", "elec", "C1", "1", "2", Fraction(1)),
                    Element("A", "elec", "C2", "2", "g", Fraction(2)),
                    Element("D", "elec", "R", "2", "g", Fraction(1))]
    sy.outputs = ["v_C2"]
    parts, _, _ = sy.laplace()[0]["v_C2"]
    assert sympy.simplify(sum(parts) - 1 / (s + sympy.Rational(1, 3))) == 0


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
