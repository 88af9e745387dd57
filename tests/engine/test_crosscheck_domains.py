"""A randomized cross-check of symdyn in the domains and elements that
tests/test_crosscheck_random.py does not reach: rotational, fluid and thermal
elements, across-variable sources in mechanical systems, the README's two-ports
(gear pair, lever, belt, rack and pinion, piston, DC motor, electrical
transformer) and several sources at a time.

Problem files are written from the README's format only ("A problem file",
"Two-ports", "The state at t = 0-") and solved through the documented API
(`symdyn.load_problem`, `symdyn.solve`, `symdyn.to_json`). The independent model
is written here from the physics, in the Laplace domain from 0-:

* at every node other than ground the through variables balance: Newton's law
  on a mass, Euler's on an inertia (the sum of the torques on it), conservation
  of volume at a tank or junction, of energy at a thermal body, Kirchhoff's
  current law; the through variable of an element on [a, b] leaves a and enters b;
* A-type `f = C (s v - v(0-))` (mass, inertia, capacitor, tank, thermal
  capacitance), T-type `s f - f(0-) = k v` (springs) or `v = L (s f - f(0-))`
  (inductor, inertance), D-type `f = b v` (dampers) or `v = R f` (resistors);
* a through source on [a, b] delivers its input into b, an across source holds
  `v_b - v_a` at its input;
* a two-port as the README's table states it: port 1 is nodes[0:2], port 2
  nodes[2:4], passive convention, a transformer `v2 = n v1`, `f2 = -f1/n`, a
  gyrator `v2 = r f1`, `f2 = -v1/r`, with n and r of each named two-port from
  the table (gear pair n = -n1/n2 reversed, +n1/n2 not; lever -l2/l1 with the
  pivot between, +l2/l1 at an end; belt r1/r2, crossed -r1/r2; rack and pinion
  n = radius; DC motor n = 1/K; electrical transformer n = n2/n1; piston
  r = 1/A).

The linear system is solved exactly over QQ(s), the state at 0- is drawn from
the solution space of the same balances at 0- (so dependent storage, e.g. the
inertias on both sides of a gear pair, is given consistent values), and the time
response is the matrix exponential of a realisation of each rational Y(s).
Hand-derived cases (reflected inertia and damping through a gear pair or a lever,
a rack, a piston, a DC motor, a transformer's reflected load) pin the sign and
modulus conventions down independently of the general model.

Covered: 16 random systems (order <= 6) over 13 scenarios -- one domain
(rotational, fluid, thermal, translational with velocity sources) or two domains
joined by a gear pair, lever, belt, rack and pinion, DC motor, piston, electrical
transformer, bare transformer or gyrator (a port written [node, "g"] or
["g", node]; an output on each side, so the modulus' sign shows) -- with one to
three through or across sources at once (step, impulse, ramp, sin, cos, exp), at
rest or with every store given consistent values at 0-, a third with named
parameters (the symbolic derivation; `response_symbolic` checked with the values
put in); a chain of three two-ports; inputs at a natural frequency. By hand: each
two-port's reflected load, under a step and an impulse (dependent inertias jump
together), a dependent inertia given on one side only, inconsistent ones refused,
a constant source's steady state under a step of another, displacements at 0-
related through a gear, a lever and a rack (rule 4), several sources of two domains.

Compared per output: the response at 31 times and at 40 sketch samples (to 1e-6
of its scale), the values at 0- and 0+ and the derivatives at 0+, and each
source's transfer function from the ODE (exactly). Each assertion names the seed
and the problem file's text. Nothing here reads symdyn's derivation, solution or
two-port code.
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
from sympy.polys.matrices import DomainMatrix

import symdyn
from symdyn.errors import ProblemError, SymdynError

s = sympy.Symbol("s")
T = sympy.Symbol("t")
R_ = sympy.Rational

VALUES = [Fraction(1, 2), Fraction(1), Fraction(3, 2), Fraction(2), Fraction(3)]
AMPLITUDES = [Fraction(1), Fraction(2), Fraction(5), Fraction(-3)]
PARAMETRIC = {"sin": "frequency", "cos": "frequency", "exp": "rate"}


def q(x) -> sympy.Rational:
    x = Fraction(x)
    return R_(x.numerator, x.denominator)


def toml_value(x) -> str:
    x = Fraction(x)
    return str(x.numerator) if x.denominator == 1 else f'"{x.numerator}/{x.denominator}"'


# ---------------------------------------------------------------------------
# the domains: kinds, the letters of their variables, and the element laws
# ---------------------------------------------------------------------------

# (A kind, T kind, D kind, through source, across source, across letter,
#  through letter, displacement letter, name prefixes A/T/D, T law, D law)
#  T law "k": s f - f0 = k v (a stiffness); "L": v = L (s f - f0)
#  D law "b": f = b v; "R": v = R f
DOMAINS = {
    "trans": dict(A="mass", T="spring", D="damper", thr="force_source", acr="velocity_source",
                  across="v", through="F", disp="x", names=("M", "k", "b"), tlaw="k", dlaw="b"),
    "rot": dict(A="inertia", T="torsional_spring", D="rotational_damper", thr="torque_source",
                acr="angular_velocity_source", across="Omega", through="T", disp="theta",
                names=("J", "K", "B"), tlaw="k", dlaw="b"),
    "elec": dict(A="capacitor", T="inductor", D="resistor", thr="current_source", acr="voltage_source",
                 across="v", through="i", disp=None, names=("C", "L", "R"), tlaw="L", dlaw="R"),
    "fluid": dict(A="fluid_capacitor", T="fluid_inertor", D="fluid_resistor", thr="flow_source",
                  acr="pressure_source", across="P", through="Q", disp=None, names=("Cf", "If", "Rf"),
                  tlaw="L", dlaw="R"),
    "therm": dict(A="thermal_capacitor", T=None, D="thermal_resistor", thr="heat_source",
                  acr="temperature_source", across="T", through="q", disp=None, names=("Ct", None, "Rt"),
                  tlaw=None, dlaw="R"),
}
PREFIX = {"trans": "m", "rot": "r", "elec": "e", "fluid": "f", "therm": "h"}


class Element:
    def __init__(self, role, domain, name, a, b, value=None, shape=None, amp=None, w=None):
        self.role, self.domain, self.name, self.a, self.b = role, domain, name, a, b
        self.value, self.shape, self.amp, self.w = value, shape, amp, w

    @property
    def kind(self):
        d = DOMAINS[self.domain]
        return {"A": d["A"], "T": d["T"], "D": d["D"], "U": d["thr"], "V": d["acr"]}[self.role]


class TwoPort:
    """A named two-port with the README's keys, and its transformer modulus n or
    gyrator modulus r as the README's table gives it."""

    def __init__(self, kind, name, nodes, keys, law, modulus):
        self.kind, self.name, self.nodes, self.keys = kind, name, nodes, keys
        self.law, self.modulus = law, modulus  # law "T" (transformer) or "G" (gyrator)


def make_twoport(kind, name, nodes, rng):
    pick = lambda: rng.choice([Fraction(1, 2), Fraction(2), Fraction(3, 2), Fraction(3)])  # noqa: E731
    if kind == "gear_pair":
        n1, n2 = rng.sample([10, 20, 30, 40], 2)
        reverse = rng.random() < 0.7
        keys = {"n1": n1, "n2": n2}
        if not reverse:
            keys["reverse"] = False
        return TwoPort(kind, name, nodes, keys, "T", Fraction(n1, n2) * (-1 if reverse else 1))
    if kind == "lever":
        l1, l2 = pick(), pick()
        end = rng.random() < 0.4
        keys = {"l1": l1, "l2": l2} | ({"pivot": "end"} if end else {})
        return TwoPort(kind, name, nodes, keys, "T", l2 / l1 * (1 if end else -1))
    if kind == "belt":
        r1, r2 = pick(), pick()
        crossed = rng.random() < 0.4
        keys = {"r1": r1, "r2": r2} | ({"crossed": True} if crossed else {})
        return TwoPort(kind, name, nodes, keys, "T", r1 / r2 * (-1 if crossed else 1))
    if kind == "rack_pinion":
        r = pick()
        return TwoPort(kind, name, nodes, {"radius": r}, "T", r)
    if kind == "dc_motor":
        k = pick()
        return TwoPort(kind, name, nodes, {"constant": k}, "T", 1 / k)
    if kind == "electrical_transformer":
        n1, n2 = rng.sample([1, 2, 3, 4], 2)
        return TwoPort(kind, name, nodes, {"n1": n1, "n2": n2}, "T", Fraction(n2, n1))
    if kind in ("transformer", "gyrator"):  # the bare two-ports, modulus of either sign
        m = pick() * rng.choice([1, -1])
        return TwoPort(kind, name, nodes, {"modulus": m}, "T" if kind == "transformer" else "G", m)
    if kind == "piston":
        a = pick()
        return TwoPort(kind, name, nodes, {"area": a}, "G", 1 / a)
    raise ValueError(kind)


def input_laplace(shape, amp, w):
    """U(s) of an input that is zero before 0 (README, the state at 0-, rule 1)."""
    a = q(amp)
    if shape == "step":
        return a / s
    if shape == "ramp":
        return a / s**2
    if shape == "impulse":
        return a + 0 * s
    ww = q(w)
    if shape == "exp":
        return a / (s + ww)
    if shape == "cos":
        return a * s / (s**2 + ww**2)
    return a * ww / (s**2 + ww**2)


class System:
    """Elements and two-ports on named nodes (ground "g" in every domain)."""

    def __init__(self, seed, title):
        self.seed, self.title = seed, title
        self.elements: list[Element] = []
        self.twoports: list[TwoPort] = []
        self.init: dict[str, Fraction] = {}
        self.outputs: list[str] = []

    # ---- the problem file -------------------------------------------------
    def toml(self) -> str:
        """The problem file; with self.symbolic, every value, amplitude and two-port key
        is a named parameter (README: a value defaults to the parameter of the element's
        name; a two-port's keys may be expressions in parameters), so symdyn derives with
        symbols and puts the numbers in after."""
        params = {}

        def val(name, x):
            if not getattr(self, "symbolic", False):
                return toml_value(x)
            params[name] = x
            return f'"{name}"'

        lines = [f'title = "{self.title}"', ""]
        body = lines
        for e in self.elements:
            lines += ["[[element]]", f'kind = "{e.kind}"', f'name = "{e.name}"']
            if e.role == "A" and e.b == "g":
                lines.append(f'nodes = ["{e.a}"]')
            else:
                lines.append(f'nodes = ["{e.a}", "{e.b}"]')
            if e.role in "UV":
                lines += [f'input = "{e.shape}"', f"amplitude = {val(e.name, e.amp)}"]
                if e.shape in PARAMETRIC:
                    lines.append(f"{PARAMETRIC[e.shape]} = {toml_value(e.w)}")
            else:
                lines.append(f"value = {val(e.name, e.value)}")
            lines.append("")
        for tp in self.twoports:
            lines += ["[[element]]", f'kind = "{tp.kind}"', f'name = "{tp.name}"',
                      "nodes = [" + ", ".join(f'"{n}"' for n in tp.nodes) + "]"]
            for k, v in tp.keys.items():
                if isinstance(v, bool):
                    lines.append(f"{k} = {'true' if v else 'false'}")
                elif isinstance(v, str):
                    lines.append(f'{k} = "{v}"')
                else:
                    lines.append(f"{k} = {val(tp.name + k, v)}")
            lines.append("")
        if self.init:
            lines.append("[initial]")
            lines += [f"{k} = {toml_value(v)}" for k, v in self.init.items()]
            lines.append("")
        lines += ["[solve]", "outputs = [" + ", ".join(f'"{o}"' for o in self.outputs) + "]", ""]
        if params:
            head = ["[parameters]"] + [f"{k} = {toml_value(v)}" for k, v in params.items()] + [""]
            body = lines[:2] + head + lines[2:]
        self.parameter_values = {k: q(v) for k, v in params.items()}
        return "\n".join(body)

    # ---- the variables ------------------------------------------------------
    def storage(self):
        """{variable name: element} of every energy store (A: across, T: through)."""
        out = {}
        for e in self.elements:
            d = DOMAINS[e.domain]
            if e.role == "A":
                out[f"{d['across']}_{e.name}"] = e
            elif e.role == "T":
                out[f"{d['through']}_{e.name}"] = e
        return out

    def sources(self):
        return [e for e in self.elements if e.role in "UV"]

    def nodes(self):
        seen = []
        for e in self.elements:
            for n in (e.a, e.b):
                if n != "g" and n not in seen:
                    seen.append(n)
        for tp in self.twoports:
            for n in tp.nodes:
                if n != "g" and n not in seen:
                    seen.append(n)
        return seen

    # ---- the balances --------------------------------------------------------
    def equations(self, laplace: bool, inputs=None, initial=None):
        """Rows of the linear system in the unknowns (node across values, one through
        variable per element, two per two-port). laplace=False: the balances at 0-
        with every input zero and the storage values unknown (A-type through and T-type
        across free); laplace=True: the Laplace domain from 0-, `inputs` {source: U(s)},
        `initial` {storage variable: value}."""
        nodes = self.nodes()
        unknown = {("n", n): k for k, n in enumerate(nodes)}
        for e in self.elements:
            unknown[("f", e.name)] = len(unknown)
        for tp in self.twoports:
            unknown[("f1", tp.name)] = len(unknown)
            unknown[("f2", tp.name)] = len(unknown)
        rows = []  # (dict column -> coefficient, constant rhs)

        def across(a, b, scale=1):
            out = {}
            if a != "g":
                out[unknown[("n", a)]] = out.get(unknown[("n", a)], 0) + scale
            if b != "g":
                out[unknown[("n", b)]] = out.get(unknown[("n", b)], 0) - scale
            return out

        def add(row, col, c):
            row[col] = row.get(col, 0) + c

        # continuity: the through variables leaving each node sum to zero
        balance = {n: {} for n in nodes}
        branches = [(e.a, e.b, ("f", e.name)) for e in self.elements]
        for tp in self.twoports:
            a, b, c, d = tp.nodes
            branches += [(a, b, ("f1", tp.name)), (c, d, ("f2", tp.name))]
        for a, b, key in branches:
            if a != "g":
                add(balance[a], unknown[key], 1)
            if b != "g":
                add(balance[b], unknown[key], -1)
        rows += [(balance[n], 0) for n in nodes]
        names = {id(e): n for n, e in self.storage().items()}
        for e in self.elements:
            f = unknown[("f", e.name)]
            val = q(e.value) if e.value is not None else None
            d = DOMAINS[e.domain]
            if e.role == "A":
                if laplace:  # f = C (s v - v0)
                    row = across(e.a, e.b, -val * s)
                    add(row, f, 1)
                    rows.append((row, -val * initial.get(names[id(e)], 0)))
                # at 0-: its through variable (C dv/dt) is free
            elif e.role == "T":
                if laplace:
                    f0 = initial.get(names[id(e)], 0)
                    if d["tlaw"] == "k":  # s f - k v = f0
                        row = across(e.a, e.b, -val)
                        add(row, f, s)
                        rows.append((row, f0))
                    else:  # v - L s f = -L f0
                        row = across(e.a, e.b, 1)
                        add(row, f, -val * s)
                        rows.append((row, -val * f0))
                # at 0-: its across variable is free, its through variable the stored one
            elif e.role == "D":
                if d["dlaw"] == "b":  # f - b v = 0
                    row = across(e.a, e.b, -val)
                    add(row, f, 1)
                else:  # v - R f = 0
                    row = across(e.a, e.b, 1)
                    add(row, f, -val)
                rows.append((row, 0))
            elif e.role == "U":  # the source's through variable is its input
                rows.append(({f: 1}, inputs[e.name] if laplace else 0))
            else:  # v_b - v_a = input
                rows.append((across(e.b, e.a, 1), inputs[e.name] if laplace else 0))
        for tp in self.twoports:
            a, b, c, d = tp.nodes
            f1, f2 = unknown[("f1", tp.name)], unknown[("f2", tp.name)]
            m = q(tp.modulus)
            if tp.law == "T":  # v2 - n v1 = 0, f2 + f1/n = 0
                row = across(c, d, 1)
                for col, cc in across(a, b, -m).items():
                    add(row, col, cc)
                rows.append((row, 0))
                rows.append(({f2: 1, f1: 1 / m}, 0))
            else:  # v2 - r f1 = 0, f2 + v1/r = 0
                row = across(c, d, 1)
                add(row, f1, -m)
                rows.append((row, 0))
                row = across(a, b, 1 / m)
                add(row, f2, 1)
                rows.append((row, 0))
        return rows, unknown

    def variable(self, name, unknown):
        """The coefficients of the unknowns giving an element variable (and, for a
        displacement, the element whose across variable it integrates)."""
        letter, el = name.split("_", 1)
        e = next(x for x in self.elements if x.name == el)
        d = DOMAINS[e.domain]
        if letter == d["through"] and (e.role != "A" or letter != d["across"]):
            return {unknown[("f", e.name)]: 1}, False
        row = {}
        for n, sg in ((e.a, 1), (e.b, -1)):
            if n != "g":
                row[unknown[("n", n)]] = row.get(unknown[("n", n)], 0) + sg
        return row, letter == d["disp"]

    # ---- the state at 0- -------------------------------------------------------
    def consistent_initial(self, rng):
        """Random storage values at 0- from the solution space of the balances at 0-
        (inputs zero): dependent storage gets values that agree."""
        rows, unknown = self.equations(laplace=False)
        syms = sympy.symbols(f"w0:{len(unknown)}")
        eqs = [sum(c * syms[k] for k, c in row.items()) - rhs for row, rhs in rows]
        (sol,) = sympy.linsolve(eqs, syms)
        free = sorted(set().union(*(sympy.sympify(x).free_symbols for x in sol)), key=str)
        choice = {f: q(rng.choice([-2, -1, 1, 2, 3, Fraction(1, 2)])) for f in free}
        values = [sympy.sympify(x).subs(choice) for x in sol]
        out = {}
        for name in self.storage():
            row, _ = self.variable(name, unknown)
            out[name] = Fraction(str(sum(c * values[k] for k, c in row.items())))
        return out

    # ---- the Laplace solution -----------------------------------------------
    def laplace(self):
        """{output: (Y(s) total, {source: H(s)}, Y0-(s) the free response)}."""
        srcs = self.sources()
        cases = [({e.name: (1 if e is u else 0) for e in srcs}, {}) for u in srcs]
        cases.append(({e.name: 0 for e in srcs}, {k: q(v) for k, v in self.init.items()}))
        rows0, unknown = self.equations(True, *cases[0])
        size = len(unknown)
        assert len(rows0) == size, (len(rows0), size)
        M = sympy.zeros(size, size)
        for r, (row, _) in enumerate(rows0):
            for col, c in row.items():
                M[r, col] += c
        rhs = sympy.zeros(size, len(cases))
        for j, (inp, ini) in enumerate(cases):
            rows, _ = self.equations(True, inp, ini)
            for r, (_, b) in enumerate(rows):
                rhs[r, j] = b
        field = sympy.QQ.frac_field(s)
        Md = DomainMatrix.from_Matrix(M).convert_to(field)
        det = Md.det()
        assert det != 0, "a singular system"
        det = field.to_sympy(det)
        X = Md.lu_solve(DomainMatrix.from_Matrix(rhs).convert_to(field)).to_Matrix()
        U = {e.name: input_laplace(e.shape, e.amp, e.w) for e in srcs}
        out = {}
        for o in self.outputs:
            row, integrate = self.variable(o, unknown)
            cols = [sympy.cancel(sum(c * X[k, j] for k, c in row.items())) for j in range(len(cases))]
            H = {e.name: cols[j] for j, e in enumerate(srcs)}
            free = cols[-1]
            if integrate:  # x = x(0-) + the integral of v; x(0-) = 0 (README, rule 4)
                H = {k: sympy.cancel(v / s) for k, v in H.items()}
                free = sympy.cancel(free / s)
            parts = [sympy.cancel(H[k] * U[k]) for k in H] + [free]
            out[o] = (parts, H, free)
        return out, det


# ---------------------------------------------------------------------------
# time responses of rational Y(s)
# ---------------------------------------------------------------------------


def strictly_proper(Y):
    num, den = sympy.fraction(sympy.cancel(sympy.together(Y)))
    return sympy.Poly(num, s).rem(sympy.Poly(den, s)).as_expr() / den


def time_response(Y, times):
    """y(t), t > 0, of Y(s) (rational coefficients): the matrix exponential of the
    controllable companion realisation of its strictly proper part."""
    num, den = sympy.fraction(sympy.cancel(strictly_proper(Y)))
    num_p, den_p = sympy.Poly(num, s), sympy.Poly(den, s)
    if num_p.is_zero:
        return np.zeros(len(times))
    lead = den_p.LC()
    dc = [c / lead for c in reversed(den_p.all_coeffs())]
    nc = [c / lead for c in reversed(num_p.all_coeffs())]
    n = den_p.degree()
    A = np.zeros((n, n))
    A[:-1, 1:] = np.eye(n - 1)
    A[-1, :] = [-float(c) for c in dc[:-1]]
    B = np.zeros(n)
    B[-1] = 1.0
    C = np.zeros(n)
    C[: len(nc)] = [float(c) for c in nc]
    return expm(A[None] * np.asarray(times, float)[:, None, None]) @ B @ C


def values_at_0plus(Y, count):
    """y(0+), y'(0+), ... by the initial value theorem on the strictly proper part."""
    F = strictly_proper(Y)
    out = []
    for _ in range(count):
        v = sympy.limit(s * F, s, sympy.oo)
        out.append(v)
        F = sympy.cancel(s * F - v)
    return out


def value_at_0minus(free):
    """y(0-): the free response (inputs zero) starts where the state at 0- puts it, and a
    consistent state does not jump without an input."""
    assert sympy.Poly(sympy.fraction(sympy.cancel(s * free))[0], s).degree() <= \
        sympy.Poly(sympy.fraction(sympy.cancel(s * free))[1], s).degree(), "an inconsistent state at 0-"
    return sympy.limit(s * free, s, sympy.oo)


# ---------------------------------------------------------------------------
# running symdyn and comparing
# ---------------------------------------------------------------------------


def run_symdyn(text, tmp_path, tag):
    path = tmp_path / f"{tag}.toml"
    path.write_text(text)
    sol = symdyn.solve(symdyn.load_problem(str(path)))
    return json.loads(json.dumps(symdyn.to_json(sol)))


def symdyn_curve(out, times):
    expr = sympy.sympify(out["response"], locals={"t": T})
    assert expr.free_symbols <= {T}, f"response has symbols {expr.free_symbols}"
    f = sympy.lambdify(T, expr, modules=["numpy"])
    return np.array([complex(f(t)).real for t in times], dtype=float)


def compare(tag, text, name, mine, theirs, times):
    scale = max(1.0, float(np.max(np.abs(mine))))
    err = float(np.max(np.abs(mine - theirs)))
    if err > 1e-6 * scale:
        k = int(np.argmax(np.abs(mine - theirs)))
        raise AssertionError(
            f"{tag}: {name} differs by {err:.3g} (scale {scale:.3g}); at t = {times[k]:.4g} "
            f"symdyn {theirs[k]:.10g}, independent {mine[k]:.10g}\n--- problem file ---\n{text}")


def sample_span(det_poly, srcs):
    poly = sympy.Poly(det_poly, s).sqf_part()
    roots = [complex(r) for r in np.roots([float(c) for c in poly.all_coeffs()])] if poly.degree() > 0 else []
    rates = [abs(r.real) for r in roots if abs(r.real) > 1e-9]
    span = 5.0 / min(rates) if rates else 10.0
    span = min(max(span, 2.0), 30.0)
    for e in srcs:
        if e.shape in ("sin", "cos"):
            span = min(span, 12 * math.pi / float(e.w))
    return span


def check_against_model(sysm: System, tag: str, tmp_path):
    text = sysm.toml()
    result = run_symdyn(text, tmp_path, "p")
    model, det = sysm.laplace()
    num, den = sympy.fraction(sympy.cancel(det))
    times = np.linspace(0.0, sample_span(num * den, sysm.sources()), 31)
    names = {e.name for e in sysm.sources()}
    values = getattr(sysm, "parameter_values", {})
    syms = {k: sympy.Symbol(k) for k in values}

    def number(c):
        return sympy.Rational(sympy.sympify(c, locals=syms).subs({syms[k]: v for k, v in values.items()}))

    for out in result["outputs"]:
        name = out["variable"]
        parts, H, free = model[name]
        mine = sum(time_response(p, times) for p in parts)
        compare(tag, text, name, mine, symdyn_curve(out, times), times)
        if values and out.get("response_symbolic"):
            expr = sympy.sympify(out["response_symbolic"], locals=syms | {"t": T})
            f = sympy.lambdify(T, expr.subs({syms[k]: v for k, v in values.items()}), modules=["numpy"])
            compare(tag + " response_symbolic", text, name, mine,
                    np.array([complex(f(x)).real for x in times]), times)
        st, sy = np.asarray(out["sketch"]["t"], float), np.asarray(out["sketch"]["y"], float)
        pick = np.unique(np.linspace(0, len(st) - 1, min(40, len(st))).astype(int))
        compare(tag + " sketch", text, name, sum(time_response(p, st[pick]) for p in parts), sy[pick], st[pick])
        # 0- and 0+ values (and the derivatives at 0+ symdyn lists)
        Y = sum(parts)
        plus = out["initial_values"]["0+"]
        want_plus = values_at_0plus(Y, len(plus))
        for k, (g, w) in enumerate(zip(plus, want_plus)):
            g = complex(sympy.N(sympy.sympify(g))).real
            assert abs(g - float(w)) < 1e-8 * max(1, abs(float(w))), (
                f"{tag}: d^{k}{name}/dt^{k}(0+) symdyn {g}, independent {w}\n--- problem file ---\n{text}")
        minus = out["initial_values"]["0-"]
        if minus:
            w = float(value_at_0minus(free))
            g = float(sympy.N(sympy.sympify(minus[0])))
            assert abs(g - w) < 1e-8 * max(1, abs(w)), (
                f"{tag}: {name}(0-) symdyn {g}, independent {w}\n--- problem file ---\n{text}")
        # each source's transfer function from the ODE, exactly
        lhs = sum(number(c) * s**k for k, c in enumerate(out["ode"]["lhs"]))
        assert set(out["ode"]["rhs"]) <= names, f"{tag}: {name}: rhs keys {list(out['ode']['rhs'])}\n{text}"
        for src, h in H.items():
            coeffs = out["ode"]["rhs"].get(src, [])
            rhs = sum(number(c) * s**k for k, c in enumerate(coeffs))
            got = sympy.cancel(rhs / lhs)
            assert sympy.cancel(got - h) == 0, (
                f"{tag}: {name}: transfer function from {src}: symdyn {got}, independent "
                f"{sympy.cancel(h)}\n--- problem file ---\n{text}")
    return result


# ---------------------------------------------------------------------------
# random systems
# ---------------------------------------------------------------------------

SHAPES = ["step", "impulse", "ramp", "sin", "exp", "cos", "step"]
SCENARIOS = [
    ("rot",), ("fluid",), ("therm",), ("trans",),
    ("rot", "gear_pair", "rot"), ("trans", "lever", "trans"), ("rot", "rack_pinion", "trans"),
    ("elec", "dc_motor", "rot"), ("fluid", "piston", "trans"), ("elec", "electrical_transformer", "elec"),
    ("rot", "belt", "rot"), ("rot", "transformer", "rot"), ("elec", "gyrator", "elec"),
]


class RandomSystem(System):
    def __init__(self, seed, scenario, initial):
        rng = random.Random(seed)
        for _attempt in range(200):
            super().__init__(seed, f"crosscheck domains seed {seed}")
            self.count = {}
            self.node_count = {}
            domains = [scenario[0]] + ([scenario[2]] if len(scenario) == 3 else [])
            subnets = [self.subnet(rng, d, rng.randint(1, 2 if len(domains) > 1 else 3)) for d in domains]
            if len(scenario) == 3:
                ends = []
                for nodes in subnets:
                    n = rng.choice(nodes)
                    ends += [n, "g"] if rng.random() < 0.8 else ["g", n]
                self.twoports.append(make_twoport(scenario[1], "TP", ends, rng))
            for k in range(rng.choice([1, 1, 2, 2, 2, 3])):
                dom_nodes = rng.choice(list(zip(domains, subnets)))
                self.add_source(rng, *dom_nodes, k)
            storage = self.storage()
            if not 1 <= len(storage) <= 6 or not self.well_posed():
                continue
            candidates = list(storage) + [f"{DOMAINS[e.domain]['through']}_{e.name}"
                                          for e in self.elements if e.role == "D"]
            disp = [f"{DOMAINS[e.domain]['disp']}_{e.name}" for e in self.elements
                    if e.role == "A" and DOMAINS[e.domain]["disp"]]
            self.outputs = rng.sample(candidates, min(len(candidates), 2))
            if len(subnets) == 2:
                # a variable on each side of the two-port: the sign of its modulus shows
                side = [[c for c in candidates if self.side(c, nodes)] for nodes in subnets]
                self.outputs = [rng.choice(side[0]), rng.choice(side[1])]
            if disp and rng.random() < 0.5:
                self.outputs.append(rng.choice(disp))
            if self.informative(subnets):
                break
        else:
            raise AssertionError(f"seed {seed}: no system drawn")
        if initial == "all":
            self.init = self.consistent_initial(rng)

    def informative(self, subnets):
        """Every output moves with some source, and across a two-port some output moves
        with a source on the other side (so that its modulus, sign included, shows)."""
        model, _ = self.laplace()
        if any(all(h == 0 for h in H.values()) for _, H, _ in model.values()):
            return False
        if len(subnets) < 2:
            return True
        for o, (_, H, _) in model.items():
            for e in self.sources():
                if H[e.name] != 0 and self.side(o, subnets[0]) != (e.a in subnets[0] or e.b in subnets[0]):
                    return True
        return False

    def side(self, variable, nodes):
        e = next(x for x in self.elements if x.name == variable.split("_", 1)[1])
        return e.a in nodes or e.b in nodes

    def name(self, domain, role):
        prefix = DOMAINS[domain]["names"]["ATD".index(role)]
        self.count[prefix] = self.count.get(prefix, 0) + 1
        return f"{prefix}{self.count[prefix]}"

    def subnet(self, rng, domain, n):
        p = PREFIX[domain]
        self.node_count[p] = self.node_count.get(p, 0)
        nodes = [f"{p}{self.node_count[p] + k + 1}" for k in range(n)]
        self.node_count[p] += n
        has_t = DOMAINS[domain]["T"] is not None
        for k, nd in enumerate(nodes):
            if rng.random() < 0.65 or k == 0 and n == 1:
                self.elements.append(Element("A", domain, self.name(domain, "A"), nd, "g", rng.choice(VALUES)))
            other = "g" if k == 0 else rng.choice(["g"] + nodes[:k])
            role = rng.choice("TD") if has_t else "D"
            a, b = (nd, other) if rng.random() < 0.5 else (other, nd)
            self.elements.append(Element(role, domain, self.name(domain, role), a, b, rng.choice(VALUES) * (2 if role == "T" and DOMAINS[domain]["tlaw"] == "k" else 1)))
        for _ in range(rng.randint(0, 1)):
            a, b = rng.sample(nodes + ["g"], 2)
            role = rng.choice("TD") if has_t else "D"
            self.elements.append(Element(role, domain, self.name(domain, role), a, b, rng.choice(VALUES)))
        return nodes

    def add_source(self, rng, domain, nodes, k):
        role = "V" if rng.random() < 0.35 else "U"
        a, b = "g", rng.choice(nodes)
        r = rng.random()
        if r < 0.2:
            a, b = b, a
        elif r < 0.3 and len(nodes) > 1:
            a, b = rng.sample(nodes, 2)
        shape = SHAPES[(self.seed + 3 * k) % len(SHAPES)]
        w = rng.choice([Fraction(1, 2), Fraction(2), Fraction(3)]) if shape in PARAMETRIC else None
        self.elements.append(Element(role, domain, f"U{k + 1}", a, b, shape=shape, amp=rng.choice(AMPLITUDES), w=w))

    def well_posed(self):
        """No loop of across sources, no cut set of through sources (README: ill-posed),
        a nonsingular system; a source that only drives a storage element alone
        (a through source in series with an inductor, ...) is fine."""
        rows, unknown = self.equations(True, {e.name: 0 for e in self.sources()}, {})
        M = sympy.zeros(len(unknown), len(unknown))
        for r, (row, _) in enumerate(rows):
            for col, c in row.items():
                M[r, col] += c
        M = M.subs(s, sympy.Rational(7, 3))
        if M.rank() < len(unknown):
            return False
        # an across source alone in parallel with an across source, or a source shorted
        seen = set()
        for e in self.sources():
            key = frozenset((e.a, e.b))
            if e.role == "V" and key in seen:
                return False
            seen.add(key)
        return True


def random_cases():
    cases = []
    for k in range(16):
        seed = 5000 + k
        scenario = SCENARIOS[k % len(SCENARIOS)]
        initial = ["rest", "all"][(k // len(SCENARIOS) + k) % 2]
        cases.append(pytest.param(seed, scenario, initial, id=f"{'-'.join(scenario)}-{seed}-{initial}"))
    return cases


@pytest.mark.parametrize("seed,scenario,initial", random_cases())
def test_random_domains(seed, scenario, initial, tmp_path):
    sysm = RandomSystem(seed, scenario, initial)
    sysm.symbolic = seed % 3 == 0  # a third with named parameters: the symbolic derivation
    check_against_model(sysm, f"seed {seed} ({'/'.join(scenario)}, {initial})", tmp_path)


# ---------------------------------------------------------------------------
# hand-derived cases: one per two-port (and several sources at once), each reduced
# by hand to one scalar equation, so that a sign or modulus convention mistake in
# the general model above or in symdyn shows against the other
# ---------------------------------------------------------------------------

def hand_check(text, expected, tmp_path, tag):
    result = run_symdyn(text, tmp_path, "h")
    times = np.linspace(0, 8, 33)
    got = {out["variable"]: out for out in result["outputs"]}
    assert set(got) == set(expected), f"{tag}: outputs {list(got)}\n{text}"
    for name, f in expected.items():
        compare(tag, text, name, np.array([f(t) for t in times]), symdyn_curve(got[name], times), times)
    return got


E = math.exp

SHAFTS = """
title = "{title}"
[[element]]
kind = "torque_source"
name = "T0"
nodes = ["g", "s1"]
input = "{shape}"
amplitude = {amp}
[[element]]
kind = "inertia"
name = "J1"
nodes = ["s1"]
value = 1
[[element]]
kind = "{kind}"
name = "G"
nodes = ["s1", "g", "s2", "g"]
{keys}
[[element]]
kind = "inertia"
name = "J2"
nodes = ["s2"]
value = 4
[[element]]
kind = "rotational_damper"
name = "B"
nodes = ["s2", "g"]
value = 8
[solve]
outputs = ["Omega_J1", "Omega_J2", "T_B"]
"""


@pytest.mark.parametrize("kind,keys,sign,shape", [
    ("gear_pair", "n1 = 20\nn2 = 40", -1, "step"),                      # an external mesh reverses
    ("gear_pair", "n1 = 20\nn2 = 40", -1, "impulse"),
    ("gear_pair", "n1 = 20\nn2 = 40\nreverse = false", 1, "impulse"),
    ("gear_pair", "r1 = 1\nr2 = 2", -1, "step"),
    ("belt", "r1 = 1\nr2 = 2", 1, "impulse"),
    ("belt", "r1 = 1\nr2 = 2\ncrossed = true", -1, "step"),
], ids=["gear-step", "gear-impulse", "gear-not-reversed-impulse", "gear-radii-step", "belt-impulse",
        "belt-crossed-step"])
def test_hand_gear_and_belt_reflect_inertia_and_damping(kind, keys, sign, shape, tmp_path):
    """Omega2 = sign (1/2) Omega1 (n1/n2 = r1/r2 = 1/2). The mesh (or belt) passes the
    power T Omega on, so the torque it puts on shaft 1 is -(sign/2) times what shaft 2
    needs, J2 Omega2' + B Omega2: Euler on shaft 1 gives
    (J1 + J2/4) Omega1' + (B/4) Omega1 = T0, J_eq = 1 + 4/4 = 2, B_eq = 8/4 = 2.
    A step T0 = 3: Omega1 = (3/2)(1 - e^-t); an impulse of area 4 (both inertias move
    together, J_eq Omega1(0+) = 4): Omega1 = 2 e^-t. T_B = B Omega2."""
    if shape == "step":
        w1 = lambda t: 1.5 * (1 - E(-t))  # noqa: E731
    else:
        w1 = lambda t: 2 * E(-t)  # noqa: E731
    text = SHAFTS.format(title=f"hand {kind} {shape}", shape=shape, amp=3 if shape == "step" else 4,
                         kind=kind, keys=keys)
    hand_check(text, {"Omega_J1": w1, "Omega_J2": lambda t: sign * w1(t) / 2,
                      "T_B": lambda t: 8 * sign * w1(t) / 2}, tmp_path, f"hand {kind} ({keys!r}, {shape})")


LEVER = """
title = "hand lever"
[[element]]
kind = "force_source"
name = "F"
nodes = ["g", "1"]
input = "step"
amplitude = 4
[[element]]
kind = "mass"
name = "M1"
nodes = ["1"]
value = 2
[[element]]
kind = "lever"
name = "Lv"
nodes = ["1", "g", "2", "g"]
l1 = 1
l2 = 2
{pivot}
[[element]]
kind = "mass"
name = "M2"
nodes = ["2"]
value = "1/2"
[[element]]
kind = "damper"
name = "b"
nodes = ["2", "g"]
value = 1
[solve]
outputs = ["v_M1", "v_M2", "x_M2"]
"""


@pytest.mark.parametrize("pivot,sign", [("", -1), ('pivot = "end"', 1)], ids=["between", "end"])
def test_hand_lever_reflects_mass_and_damping(pivot, sign, tmp_path):
    """v2 = sign (l2/l1) v1 = 2 sign v1; moments about the pivot: the force on end 1 is
    (l2/l1) times the force end 2 needs, so (M1 + 4 M2) v1' + 4 b v1 = F: 4 v1' + 4 v1 = 4,
    v1 = 1 - e^-t, v2 = 2 sign v1, x2 = 2 sign (t - 1 + e^-t)."""
    text = LEVER.format(pivot=pivot)
    hand_check(text, {"v_M1": lambda t: 1 - E(-t), "v_M2": lambda t: 2 * sign * (1 - E(-t)),
                      "x_M2": lambda t: 2 * sign * (t - 1 + E(-t))}, tmp_path, f"hand lever {pivot!r}")


RACK = """
title = "hand rack and pinion"
[[element]]
kind = "torque_source"
name = "T0"
nodes = ["g", "r"]
input = "step"
amplitude = 2
[[element]]
kind = "inertia"
name = "J"
nodes = ["r"]
value = 1
[[element]]
kind = "rack_pinion"
name = "RP"
nodes = ["r", "g", "x", "g"]
radius = "1/2"
[[element]]
kind = "mass"
name = "M"
nodes = ["x"]
value = 4
[[element]]
kind = "damper"
name = "b"
nodes = ["x", "g"]
value = 8
[solve]
outputs = ["Omega_J", "v_M", "F_b"]
"""


def test_hand_rack_and_pinion(tmp_path):
    """v = r Omega (r = 1/2); the rack needs F = M v' + b v, the pinion's torque r F:
    (J + r^2 M) Omega' + r^2 b Omega = T0: 2 Omega' + 2 Omega = 2, Omega = 1 - e^-t,
    v_M = (1 - e^-t)/2, F_b = b v = 4 (1 - e^-t)."""
    hand_check(RACK, {"Omega_J": lambda t: 1 - E(-t), "v_M": lambda t: 0.5 * (1 - E(-t)),
                      "F_b": lambda t: 4 * (1 - E(-t))}, tmp_path, "hand rack")


PISTON = """
title = "hand piston"
[[element]]
kind = "flow_source"
name = "Qs"
nodes = ["g", "p"]
input = "step"
amplitude = 1
[[element]]
kind = "fluid_capacitor"
name = "C"
nodes = ["p"]
value = 1
[[element]]
kind = "piston"
name = "pis"
nodes = ["p", "g", "x", "g"]
area = 1
[[element]]
kind = "mass"
name = "m"
nodes = ["x"]
value = 1
[[element]]
kind = "damper"
name = "b"
nodes = ["x", "g"]
value = "5/2"
[solve]
outputs = ["v_m", "P_C"]
"""


def test_hand_piston(tmp_path):
    """Volume: C P' = Qs - A v (the piston sweeps A v); Newton: m v' = A P - b v. So
    V/Qs = A/(C s (m s + b) + A^2) = 1/((s + 2)(s + 1/2)): for a unit step
    v = 1 - (4/3) e^{-t/2} + (1/3) e^{-2t}, and P = (Qs - A V)/(C s) =
    5/2 + (1/6) e^{-2t} - (8/3) e^{-t/2} (its final value b v/A = 5/2)."""
    hand_check(PISTON, {"v_m": lambda t: 1 - 4 / 3 * E(-t / 2) + E(-2 * t) / 3,
                        "P_C": lambda t: 2.5 + E(-2 * t) / 6 - 8 / 3 * E(-t / 2)}, tmp_path, "hand piston")


MOTOR = """
title = "hand DC motor"
[[element]]
kind = "voltage_source"
name = "Vs"
nodes = ["g", "a"]
input = "step"
amplitude = 4
[[element]]
kind = "resistor"
name = "R"
nodes = ["a", "b"]
value = 3
[[element]]
kind = "inductor"
name = "L"
nodes = ["b", "c"]
value = 1
[[element]]
kind = "dc_motor"
name = "mot"
nodes = ["c", "g", "s", "g"]
constant = 1
[[element]]
kind = "inertia"
name = "J"
nodes = ["s"]
value = 1
[[element]]
kind = "rotational_damper"
name = "B"
nodes = ["s", "g"]
value = 1
[solve]
outputs = ["Omega_J", "i_L"]
"""


def test_hand_dc_motor(tmp_path):
    """L i' + R i + K Omega = Vs (the back emf), J Omega' + B Omega = K i (the torque):
    Omega/Vs = K/((L s + R)(J s + B) + K^2) = 1/(s + 2)^2, a double root. Step 4:
    Omega = 1 - e^{-2t} - 2 t e^{-2t}, i = (J s + B) Omega/K: 1 - e^{-2t} + 2 t e^{-2t}."""
    hand_check(MOTOR, {"Omega_J": lambda t: 1 - E(-2 * t) - 2 * t * E(-2 * t),
                       "i_L": lambda t: 1 - E(-2 * t) + 2 * t * E(-2 * t)}, tmp_path, "hand motor")


TRANSFORMER = """
title = "hand transformer"
[[element]]
kind = "voltage_source"
name = "Vs"
nodes = ["g", "a"]
input = "step"
amplitude = 6
[[element]]
kind = "resistor"
name = "R1"
nodes = ["a", "p"]
value = 1
[[element]]
kind = "electrical_transformer"
name = "Tr"
nodes = ["p", "g", "s", "g"]
n1 = 1
n2 = 2
[[element]]
kind = "resistor"
name = "R2"
nodes = ["s", "q"]
value = 2
[[element]]
kind = "inductor"
name = "L"
nodes = ["q", "g"]
value = 3
[solve]
outputs = ["i_L", "i_R1"]
"""


def test_hand_electrical_transformer(tmp_path):
    """v2 = a v1, a = n2/n1 = 2; the secondary current i1/a flows out at s through R2
    and L. v1 = (R2 + L s) i_L / a and i1 = a i_L: Vs = (a^2 R1 + R2 + L s) i_L / a,
    i_L = 12/(s (3 s + 6)) = 2 (1 - e^{-2t}), i_R1 = i1 = 4 (1 - e^{-2t})."""
    hand_check(TRANSFORMER, {"i_L": lambda t: 2 * (1 - E(-2 * t)), "i_R1": lambda t: 4 * (1 - E(-2 * t))},
               tmp_path, "hand transformer")


SOURCES = """
title = "hand velocity and force sources"
[[element]]
kind = "velocity_source"
name = "V"
nodes = ["g", "1"]
input = "step"
amplitude = 1
[[element]]
kind = "damper"
name = "b"
nodes = ["1", "2"]
value = 2
[[element]]
kind = "mass"
name = "M"
nodes = ["2"]
value = 1
[[element]]
kind = "force_source"
name = "F"
nodes = ["2", "g"]
input = "step"
amplitude = -2
[[element]]
kind = "torque_source"
name = "Ta"
nodes = ["g", "r"]
input = "step"
amplitude = 3
[[element]]
kind = "torque_source"
name = "Tb"
nodes = ["r", "g"]
input = "step"
amplitude = 1
[[element]]
kind = "inertia"
name = "J"
nodes = ["r"]
value = 2
[[element]]
kind = "rotational_damper"
name = "B"
nodes = ["r", "g"]
value = 4
[solve]
outputs = ["v_M", "F_b", "Omega_J"]
"""


def test_hand_several_sources(tmp_path):
    """Node 1 moves at V = 1 from 0+; F on ["2", "g"] with amplitude -2 delivers -2 into
    g, i.e. pushes node 2 with +2: M v' = b (1 - v) + 2, v = 2 (1 - e^{-2t}); the damper's
    force b (v1 - v2) jumps to 2 at 0+: 2 (2 e^{-2t} - 1). Ta pushes the inertia with 3, Tb
    (on ["r", "g"]) pulls it back with 1: J Omega' + B Omega = 2, Omega = (1 - e^{-2t})/2."""
    got = hand_check(SOURCES, {"v_M": lambda t: 2 * (1 - E(-2 * t)), "F_b": lambda t: 2 * (2 * E(-2 * t) - 1),
                               "Omega_J": lambda t: 0.5 * (1 - E(-2 * t))}, tmp_path, "hand sources")
    assert float(sympy.sympify(got["F_b"]["initial_values"]["0+"][0])) == pytest.approx(2), SOURCES
    assert float(sympy.sympify(got["F_b"]["initial_values"]["0-"][0])) == pytest.approx(0), SOURCES
    # the shaft's ODE is untouched by the translational sources (a right-hand side per
    # source, DESIGN 2: theirs are zero); Ta and Tb enter with opposite signs
    rhs = {k: [sympy.sympify(c) for c in v] for k, v in got["Omega_J"]["ode"]["rhs"].items()}
    assert all(c == 0 for k in ("F", "V") for c in rhs.get(k, [])), (rhs, SOURCES)
    assert rhs["Ta"] == [-c for c in rhs["Tb"]] and any(c != 0 for c in rhs["Ta"]), (rhs, SOURCES)


GEAR_DISPLACEMENT = """
title = "hand gear pair released from a twist"
[[element]]
kind = "inertia"
name = "J1"
nodes = ["s1"]
value = 1
[[element]]
kind = "gear_pair"
name = "G"
nodes = ["s1", "g", "s2", "g"]
n1 = 20
n2 = 40
[[element]]
kind = "inertia"
name = "J2"
nodes = ["s2"]
value = 4
[[element]]
kind = "rotational_damper"
name = "B"
nodes = ["s2", "g"]
value = 8
[[element]]
kind = "torsional_spring"
name = "K"
nodes = ["s2", "g"]
value = 4
[initial]
theta_J1 = 2
[solve]
outputs = ["theta_J1", "T_K", "Omega_J2"]
"""


def test_hand_gear_pair_relates_displacements_at_0minus(tmp_path):
    """README, the state at 0-, rule 4: with a displacement given, a gear relates its
    shafts' angles as their speeds, theta2(0-) = -(1/2) theta1(0-) = -1, and the spring's
    torque is K theta2 = -4 at 0-. Reflected to shaft 1: J_eq = 2, B_eq = 2, K_eq = K/4 = 1:
    2 theta'' + 2 theta' + theta = 0 from theta1 = 2, theta1' = 0, so
    theta1 = 2 e^{-t/2} (cos(t/2) + sin(t/2)), T_K = K theta2 = -2 theta1,
    Omega_J2 = -theta1'/2 = e^{-t/2} sin(t/2)."""
    th = lambda t: 2 * E(-t / 2) * (math.cos(t / 2) + math.sin(t / 2))  # noqa: E731
    got = hand_check(GEAR_DISPLACEMENT, {"theta_J1": th, "T_K": lambda t: -2 * th(t),
                                         "Omega_J2": lambda t: E(-t / 2) * math.sin(t / 2)},
                     tmp_path, "hand gear displacement")
    assert float(sympy.sympify(got["T_K"]["initial_values"]["0-"][0])) == pytest.approx(-4), GEAR_DISPLACEMENT


@pytest.mark.parametrize("given", ["Omega_J1 = 2", "Omega_J2 = -1"], ids=["shaft1", "shaft2"])
def test_hand_gear_dependent_inertia_given_on_one_side(given, tmp_path):
    """README, the state at 0-, rule 2: the inertias on the two shafts are dependent
    storage, and a value given for either one fixes the other, Omega2 = -Omega1/2; then
    J_eq Omega1' + B_eq Omega1 = 0 (J_eq = B_eq = 2): Omega1 = 2 e^-t."""
    text = SHAFTS.format(title="hand gear, one inertia given", shape="step", amp=0, kind="gear_pair",
                         keys="n1 = 20\nn2 = 40").replace("[solve]", f"[initial]\n{given}\n[solve]")
    got = hand_check(text, {"Omega_J1": lambda t: 2 * E(-t), "Omega_J2": lambda t: -E(-t),
                            "T_B": lambda t: -8 * E(-t)}, tmp_path, f"hand gear {given}")
    assert float(sympy.sympify(got["Omega_J2"]["initial_values"]["0-"][0])) == pytest.approx(-1), text


def test_hand_gear_inconsistent_inertias_are_an_error(tmp_path):
    """README, the state at 0-, rules 2 and 5: Omega2 = -Omega1/2 cannot hold for 1 and 1."""
    text = SHAFTS.format(title="hand gear, inconsistent", shape="step", amp=1, kind="gear_pair",
                         keys="n1 = 20\nn2 = 40").replace("[solve]", "[initial]\nOmega_J1 = 1\nOmega_J2 = 1\n[solve]")
    with pytest.raises(SymdynError) as err:
        run_symdyn(text, tmp_path, "bad")
    assert "Omega_J1" in str(err.value) or "Omega_J2" in str(err.value), str(err.value)


def test_hand_gear_constant_and_step_sources(tmp_path):
    """README, the state at 0-, rules 1 and 3: a constant torque T0 = 3 on shaft 1 holds the
    steady state Omega1 = T0/B_eq = 3/2 before 0; a step torque 4 on shaft 2 reflects to
    shaft 1 as 4 Omega2/Omega1 = -2 (the power it delivers is the same), so after 0
    2 Omega1' + 2 Omega1 = 3 - 2: Omega1 = 1/2 + e^-t."""
    text = SHAFTS.format(title="hand gear, constant and step", shape="constant", amp=3, kind="gear_pair",
                         keys="n1 = 20\nn2 = 40").replace("[solve]", """[[element]]
kind = "torque_source"
name = "T1"
nodes = ["g", "s2"]
input = "step"
amplitude = 4
[solve]""")
    got = hand_check(text, {"Omega_J1": lambda t: 0.5 + E(-t), "Omega_J2": lambda t: -0.25 - E(-t) / 2,
                            "T_B": lambda t: -2 - 4 * E(-t)}, tmp_path, "hand gear constant and step")
    assert float(sympy.sympify(got["Omega_J1"]["initial_values"]["0-"][0])) == pytest.approx(1.5), text


LEVER_SPRINGS = """
title = "hand lever released from a displacement"
[[element]]
kind = "mass"
name = "M1"
nodes = ["1"]
value = 2
[[element]]
kind = "spring"
name = "k1"
nodes = ["1", "g"]
value = 1
[[element]]
kind = "lever"
name = "Lv"
nodes = ["1", "g", "2", "g"]
l1 = 1
l2 = 2
[[element]]
kind = "mass"
name = "M2"
nodes = ["2"]
value = "1/2"
[[element]]
kind = "spring"
name = "k2"
nodes = ["2", "g"]
value = "3/4"
[[element]]
kind = "damper"
name = "b"
nodes = ["2", "g"]
value = 1
[initial]
x_M1 = 1
[solve]
outputs = ["x_M1", "F_k2", "v_M2"]
"""


def test_hand_lever_relates_displacements_at_0minus(tmp_path):
    """README, the state at 0-, rule 4: x2(0-) = -(l2/l1) x1(0-) = -2, F_k2(0-) = k2 x2 =
    -3/2. Reflected to end 1: M_eq = M1 + 4 M2 = 4, b_eq = 4 b = 4, k_eq = k1 + 4 k2 = 4:
    x'' + x' + x = 0 from x1 = 1, v1 = 0: x1 = e^{-t/2} (cos wt + sin(wt)/sqrt 3),
    w = sqrt(3)/2; F_k2 = k2 x2 = -3/2 x1; v_M2 = -2 x1' = (2/w) e^{-t/2} sin wt."""
    w = math.sqrt(3) / 2
    x1 = lambda t: E(-t / 2) * (math.cos(w * t) + math.sin(w * t) / math.sqrt(3))  # noqa: E731
    got = hand_check(LEVER_SPRINGS, {"x_M1": x1, "F_k2": lambda t: -1.5 * x1(t),
                                     "v_M2": lambda t: 2 / w * E(-t / 2) * math.sin(w * t)},
                     tmp_path, "hand lever displacement")
    assert float(sympy.sympify(got["F_k2"]["initial_values"]["0-"][0])) == pytest.approx(-1.5), LEVER_SPRINGS


RACK_DISPLACEMENT = RACK.replace('input = "step"\namplitude = 2', 'input = "step"\namplitude = 0').replace(
    "[solve]", """[[element]]
kind = "spring"
name = "k"
nodes = ["x", "g"]
value = 4
[initial]
theta_J = 2
[solve]""").replace('outputs = ["Omega_J", "v_M", "F_b"]', 'outputs = ["theta_J", "x_M", "F_k"]')


def test_hand_rack_relates_displacements_at_0minus(tmp_path):
    """README, the state at 0-, rule 4, through a rack: x(0-) = r theta(0-) = 1, so
    F_k(0-) = k x = 4. Reflected to the pinion: J + r^2 M = 2, r^2 b = 2, r^2 k = 1:
    2 theta'' + 2 theta' + theta = 0 from theta = 2, theta' = 0:
    theta = 2 e^{-t/2} (cos(t/2) + sin(t/2)), x_M = theta/2, F_k = k x = 2 theta."""
    th = lambda t: 2 * E(-t / 2) * (math.cos(t / 2) + math.sin(t / 2))  # noqa: E731
    got = hand_check(RACK_DISPLACEMENT, {"theta_J": th, "x_M": lambda t: th(t) / 2, "F_k": lambda t: 2 * th(t)},
                     tmp_path, "hand rack displacement")
    assert float(sympy.sympify(got["F_k"]["initial_values"]["0-"][0])) == pytest.approx(4), RACK_DISPLACEMENT


def chain_system(seed):
    """A voltage source and an RL armature, a DC motor, a shaft spring between two
    inertias, a gear pair, a rack and pinion to a mass-spring-damper, a ramp torque on the
    load shaft and a sinusoidal force on the mass: three two-ports in a row, the last
    three inertias and the mass one dependent store, given consistent values at 0-."""
    rng = random.Random(seed)
    sy = System(seed, f"crosscheck chain of two-ports seed {seed}")
    F = Fraction
    sy.elements += [
        Element("V", "elec", "Vs", "g", "a", shape="step", amp=F(12)), Element("D", "elec", "R", "a", "b", F(2)),
        Element("T", "elec", "L", "b", "c", F(1, 2)), Element("A", "rot", "J1", "s1", "g", F(1, 2)),
        Element("T", "rot", "K", "s1", "s3", F(4)), Element("A", "rot", "J3", "s3", "g", F(1)),
        Element("A", "rot", "J2", "s2", "g", F(2)), Element("D", "rot", "B", "s2", "g", F(1, 2)),
        Element("U", "rot", "Tl", "s2", "g", shape="ramp", amp=F(1)),
        Element("A", "trans", "M", "x", "g", F(3)), Element("D", "trans", "b", "x", "g", F(2)),
        Element("T", "trans", "k", "x", "g", F(6)),
        Element("U", "trans", "F", "g", "x", shape="sin", amp=F(2), w=F(2))]
    sy.twoports += [make_twoport("dc_motor", "mot", ["c", "g", "s1", "g"], rng),
                    make_twoport("gear_pair", "G", ["s3", "g", "s2", "g"], rng),
                    make_twoport("rack_pinion", "RP", ["s2", "g", "x", "g"], rng)]
    sy.outputs = ["i_L", "Omega_J1", "T_K", "Omega_J2", "v_M", "x_M"]
    sy.init = sy.consistent_initial(rng)
    return sy


def test_chain_of_three_two_ports(tmp_path):
    check_against_model(chain_system(1), "chain of two-ports seed 1", tmp_path)


def resonant_system(which):
    F = Fraction
    sy = System(0, f"crosscheck resonance {which}")
    if which == "rot-undamped":  # J = 1, K = 4: w_n = 2, a torque cos(2t): t sin(2t) grows
        sy.elements += [Element("A", "rot", "J", "r1", "g", F(1)), Element("T", "rot", "K", "r1", "g", F(4)),
                        Element("U", "rot", "T0", "g", "r1", shape="cos", amp=F(2), w=F(2))]
        sy.outputs, sy.init = ["Omega_J", "T_K", "theta_J"], {"Omega_J": F(1)}
    elif which == "therm-exp":  # R C = 1, a heat flow e^{-t}: a double root
        sy.elements += [Element("A", "therm", "Ct", "h1", "g", F(2)), Element("D", "therm", "Rt", "h1", "g", F(1, 2)),
                        Element("U", "therm", "qs", "g", "h1", shape="exp", amp=F(3), w=F(1)),
                        Element("V", "therm", "Ts", "g", "h2", shape="step", amp=F(5)),
                        Element("D", "therm", "Rw", "h2", "h1", F(1))]
        sy.outputs, sy.init = ["T_Ct", "q_Rw"], {"T_Ct": F(-1)}
    else:  # fluid: a tank and a long pipe, undamped, flow sin at w_n = 1/sqrt(I C) = 1
        sy.elements += [Element("A", "fluid", "Cf", "f1", "g", F(2)), Element("T", "fluid", "If", "f1", "g", F(1, 2)),
                        Element("U", "fluid", "Qs", "g", "f1", shape="sin", amp=F(1), w=F(1))]
        sy.outputs, sy.init = ["P_Cf", "Q_If"], {"Q_If": F(1, 2)}
    return sy


@pytest.mark.parametrize("which", ["rot-undamped", "therm-exp", "fluid-undamped"])
def test_inputs_at_a_natural_frequency(which, tmp_path):
    """An input whose own pole is a pole of the system (resonance, t e^{-t} terms), in
    the rotational, thermal and fluid domains, against the Laplace model."""
    check_against_model(resonant_system(which), f"resonance {which}", tmp_path)


# ---------------------------------------------------------------------------
# A fault this file found, now fixed (symdyn.solution.prestate: values that hold
# together only with the parameters' values): consistent dependent [initial]
# values across a two-port whose modulus is a named parameter were refused.
# Each is the minimal case, derived by hand, with its numeric control.
# ---------------------------------------------------------------------------

NAMED_GEAR_GIVEN = """
title = "gear pair, named teeth, dependent inertias given"
[parameters]
n1 = 20
n2 = 40
[[element]]
kind = "torque_source"
name = "T0"
nodes = ["g", "s1"]
input = "step"
amplitude = 3
[[element]]
kind = "inertia"
name = "J1"
nodes = ["s1"]
value = 1
[[element]]
kind = "gear_pair"
name = "G"
nodes = ["s1", "g", "s2", "g"]
n1 = "n1"
n2 = "n2"
[[element]]
kind = "inertia"
name = "J2"
nodes = ["s2"]
value = 4
[[element]]
kind = "rotational_damper"
name = "B"
nodes = ["s2", "g"]
value = 8
[initial]
Omega_J1 = 2
Omega_J2 = -1
[solve]
outputs = ["Omega_J1"]
"""

NAMED_MOTOR_GIVEN = """
title = "DC motor, named constant, capacitor and inertia given"
[parameters]
Km = 2
[[element]]
kind = "current_source"
name = "Is"
nodes = ["g", "e"]
input = "step"
amplitude = 3
[[element]]
kind = "capacitor"
name = "C"
nodes = ["e"]
value = 1
[[element]]
kind = "dc_motor"
name = "mot"
nodes = ["e", "g", "s", "g"]
constant = "Km"
[[element]]
kind = "inertia"
name = "J"
nodes = ["s"]
value = 4
[[element]]
kind = "rotational_damper"
name = "B"
nodes = ["s", "g"]
value = 4
[initial]
v_C = 2
Omega_J = 1
[solve]
outputs = ["v_C", "Omega_J"]
"""


def named_modulus_case(which):
    if which == "gear":
        # Omega_J2(0-) = -(n1/n2) Omega_J1(0-) = -(20/40) 2 = -1: consistent. J_eq = 1 + 4/4 = 2,
        # B_eq = 8/4 = 2: 2 Omega1' + 2 Omega1 = 3 from 2, Omega1 = 3/2 + e^-t/2 (the same file
        # with n1 = 20, n2 = 40 written as numbers gives exactly this)
        return NAMED_GEAR_GIVEN, {"Omega_J1": lambda t: 1.5 + E(-t) / 2}
    # Omega_J(0-) = v_C(0-)/Km = 1: consistent. C v' = Is - i, Km i = J Omega' + B Omega with
    # Omega = v/Km: (C + J/Km^2) v' + (B/Km^2) v = Is, 2 v' + v = 3 from 2: v = 3 - e^{-t/2}
    return NAMED_MOTOR_GIVEN, {"v_C": lambda t: 3 - E(-t / 2), "Omega_J": lambda t: (3 - E(-t / 2)) / 2}


@pytest.mark.parametrize("which", ["gear", "motor"])
def test_numeric_modulus_accepts_consistent_dependent_values(which, tmp_path):
    """The control of the test below: the same files with the modulus written as a number."""
    text, expected = named_modulus_case(which)
    text = (text.replace('n1 = "n1"', "n1 = 20").replace('n2 = "n2"', "n2 = 40")
            .replace('constant = "Km"', "constant = 2").replace("[parameters]\nn1 = 20\nn2 = 40\n", "")
            .replace("[parameters]\nKm = 2\n", ""))
    hand_check(text, expected, tmp_path, f"numeric modulus {which}")


@pytest.mark.parametrize("which", ["gear", "motor"])
def test_named_modulus_accepts_consistent_dependent_values(which, tmp_path):
    text, expected = named_modulus_case(which)
    hand_check(text, expected, tmp_path, f"named modulus {which}")


def test_named_modulus_values_give_no_response_in_the_symbols(tmp_path):
    """The gear above: the state at 0- holds only with n1 = 20, n2 = 40, so no
    response is given in the symbols (a note says why); values that hold for
    no n1, n2 at all are still refused, naming them."""
    path = tmp_path / "gear.toml"
    path.write_text(NAMED_GEAR_GIVEN)
    res = symdyn.solve(symdyn.load_problem(path)).output("Omega_J1")
    assert res.response_symbolic is None and "only with the given values" in res.note
    path.write_text(NAMED_GEAR_GIVEN.replace("Omega_J2 = -1", "Omega_J2 = 1"))
    with pytest.raises(ProblemError, match="cannot all hold: Omega_J1, Omega_J2"):
        symdyn.solve(symdyn.load_problem(path))

