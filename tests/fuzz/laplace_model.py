"""The independent model of a linear network, written from the physics in the
Laplace domain from 0- (moved here from tests/engine/test_crosscheck_domains.py,
which keeps its hand-derived cases on it; tests/fuzz/networks.py draws systems of it).

* at every node other than ground the through variables balance: Newton's law
  on a mass, Euler's on an inertia, conservation of volume at a tank or junction,
  of energy at a thermal body, Kirchhoff's current law; the through variable of
  an element on [a, b] leaves a and enters b;
* A-type `f = C (s v - v(0-))` (mass, inertia, capacitor, tank, thermal
  capacitance), T-type `s f - f(0-) = k v` (springs) or `v = L (s f - f(0-))`
  (inductor, inertance), D-type `f = b v` (dampers) or `v = R f` (resistors);
* a through source on [a, b] delivers its input into b, an across source holds
  `v_b - v_a` at its input;
* a two-port as the README's table states it: port 1 is nodes[0:2], port 2
  nodes[2:4], passive convention, a transformer `v2 = n v1`, `f2 = -f1/n`, a
  gyrator `v2 = r f1`, `f2 = -v1/r`, with n and r of each named two-port from
  the table (:func:`twoport`).

The linear system is solved exactly over QQ(s); the state at 0- is drawn from
the solution space of the same balances at 0- (a `constant` input at its
amplitude, every other input zero: README, the state at 0-, rule 1), so
dependent storage gets values that agree; the steady state of a constant input
is the DC solution of the balances where it is unique; the time response is the
time response (tests/fuzz/checks.py) the matrix exponential of a realisation of
each rational Y(s). Nothing here imports symdyn.
"""

from __future__ import annotations

from fractions import Fraction

import sympy
from sympy.polys.matrices import DomainMatrix

s = sympy.Symbol("s")
PARAMETRIC = {"sin": "frequency", "cos": "frequency", "exp": "rate"}


def q(x) -> sympy.Rational:
    x = Fraction(x)
    return sympy.Rational(x.numerator, x.denominator)


def toml_value(x) -> str:
    x = Fraction(x)
    return str(x.numerator) if x.denominator == 1 else f'"{x.numerator}/{x.denominator}"'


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
    """A one-port: role A, T, D (stores and dampers), U (through source) or V
    (across source) on [a, b]; ``one_node``: an A-type to ground written [a]."""

    def __init__(self, role, domain, name, a, b, value=None, shape=None, amp=None, w=None,
                 one_node=True):
        self.role, self.domain, self.name, self.a, self.b = role, domain, name, a, b
        self.value, self.shape, self.amp, self.w, self.one_node = value, shape, amp, w, one_node

    @property
    def kind(self):
        d = DOMAINS[self.domain]
        return {"A": d["A"], "T": d["T"], "D": d["D"], "U": d["thr"], "V": d["acr"]}[self.role]


class TwoPort:
    """A named two-port with the README's keys, its ports' domains, and its
    transformer modulus n or gyrator modulus r as the README's table gives it."""

    def __init__(self, kind, name, nodes, keys, law, modulus, domains=("trans", "trans")):
        self.kind, self.name, self.nodes, self.keys = kind, name, nodes, keys
        self.law, self.modulus, self.domains = law, modulus, domains  # law "T" or "G"


def twoport(kind, name, nodes, keys, domains):
    """The two-port of the README's table from its keys: (law, modulus)."""
    k = {x: Fraction(v) for x, v in keys.items() if not isinstance(v, (bool, str))}
    if kind == "gear_pair":
        ratio = k["n1"] / k["n2"] if "n1" in k else k["r1"] / k["r2"]
        law, m = "T", ratio * (-1 if keys.get("reverse", True) else 1)
    elif kind == "lever":
        law, m = "T", k["l2"] / k["l1"] * (1 if keys.get("pivot") == "end" else -1)
    elif kind == "belt":
        law, m = "T", k["r1"] / k["r2"] * (-1 if keys.get("crossed", False) else 1)
    elif kind == "rack_pinion":
        law, m = "T", k["radius"]
    elif kind == "dc_motor":
        law, m = "T", 1 / k["constant"]
    elif kind == "electrical_transformer":
        law, m = "T", k["ratio"] if "ratio" in k else k["n2"] / k["n1"]
    elif kind in ("transformer", "gyrator"):
        law, m = ("T" if kind == "transformer" else "G"), k["modulus"]
    elif kind == "piston":
        law, m = "G", 1 / k["area"]
    else:
        raise ValueError(kind)
    return TwoPort(kind, name, nodes, keys, law, m, tuple(domains))


def input_laplace(shape, amp, w):
    """U(s) of an input for t > 0 (a `constant` one is its amplitude there too)."""
    a = q(amp)
    if shape in ("step", "constant"):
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


def _solve_rows(rows, size):
    """Solve sparse rational rows {col: c}, rhs exactly: (values or None per
    unknown: None where the rows leave it free), or None when inconsistent."""
    M = sympy.Matrix(len(rows), size, lambda r, c: 0)
    b = sympy.Matrix(len(rows), 1, lambda r, c: 0)
    for r, (row, rhs) in enumerate(rows):
        for col, c in row.items():
            M[r, col] += c
        b[r] = rhs
    aug = M.row_join(b)
    red, piv = aug.rref()
    if size in piv:
        return None
    rank = len(piv)
    out = [None] * size
    for i, col in enumerate(piv):
        if all(red[i, j] == 0 for j in range(size) if j != col):
            out[col] = red[i, size]
    return out, rank, red, piv


class System:
    """Elements and two-ports on named nodes (ground "g" in every domain)."""

    def __init__(self, seed, title):
        self.seed, self.title = seed, title
        self.elements: list[Element] = []
        self.twoports: list[TwoPort] = []
        self.init: dict[str, Fraction] = {}
        self.outputs: list[str] = []
        self.extra_solve: list[str] = []
        self.symbolic = False
        self.state_at_0minus = None  # the whole state at 0- where [initial] gives a part

    # ---- the problem file -------------------------------------------------
    def toml(self) -> str:
        """The problem file; with self.symbolic, every value, amplitude and two-port key
        is a named parameter (README: a value defaults to the parameter of the element's
        name; a two-port's keys may be expressions in parameters)."""
        params = {}

        def val(name, x):
            if not self.symbolic:
                return toml_value(x)
            params[name] = x
            return f'"{name}"'

        lines = [f'title = "{self.title}"', ""]
        for e in self.elements:
            lines += ["[[element]]", f'kind = "{e.kind}"', f'name = "{e.name}"']
            if e.role == "A" and e.b == "g" and e.one_node:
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
        lines += ["[solve]", "outputs = [" + ", ".join(f'"{o}"' for o in self.outputs) + "]"]
        lines += self.extra_solve + [""]
        self.parameter_values = {k: q(v) for k, v in params.items()}
        if params:
            head = ["[parameters]"] + [f"{k} = {toml_value(v)}" for k, v in params.items()] + [""]
            lines = lines[:2] + head + lines[2:]
        return "\n".join(lines)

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

    def at_0minus(self):
        """{source: its value before 0}: a constant input's amplitude, else 0 (rule 1)."""
        return {e.name: (q(e.amp) if e.shape == "constant" else 0) for e in self.sources()}

    # ---- the balances --------------------------------------------------------
    def equations(self, laplace: bool, inputs=None, initial=None, dc=False):
        """Rows (dict column -> coefficient, constant) in the unknowns (node across
        values, one through variable per element, two per two-port). laplace=True:
        the Laplace domain from 0-, `inputs` {source: U(s)}, `initial` {storage
        variable: value}; laplace=False: the balances at 0- with the sources at
        `inputs` and the storage values unknown (A-type through, T-type across free);
        dc=True besides: the steady state (A-type through and T-type across zero)."""
        inputs = inputs or {}
        initial = initial or {}
        nodes = self.nodes()
        unknown = {("n", n): k for k, n in enumerate(nodes)}
        for e in self.elements:
            unknown[("f", e.name)] = len(unknown)
        for tp in self.twoports:
            unknown[("f1", tp.name)] = len(unknown)
            unknown[("f2", tp.name)] = len(unknown)
        rows = []

        def across(a, b, scale=1):
            out = {}
            if a != "g":
                out[unknown[("n", a)]] = out.get(unknown[("n", a)], 0) + scale
            if b != "g":
                out[unknown[("n", b)]] = out.get(unknown[("n", b)], 0) - scale
            return out

        def add(row, col, c):
            row[col] = row.get(col, 0) + c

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
                elif dc:
                    rows.append(({f: 1}, 0))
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
                elif dc:
                    rows.append((across(e.a, e.b, 1), 0))
            elif e.role == "D":
                if d["dlaw"] == "b":  # f - b v = 0
                    row = across(e.a, e.b, -val)
                    add(row, f, 1)
                else:  # v - R f = 0
                    row = across(e.a, e.b, 1)
                    add(row, f, -val)
                rows.append((row, 0))
            elif e.role == "U":  # the source's through variable is its input
                rows.append(({f: 1}, inputs.get(e.name, 0)))
            else:  # v_b - v_a = input
                rows.append((across(e.b, e.a, 1), inputs.get(e.name, 0)))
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
        """The coefficients of the unknowns giving a variable (an element's, or a
        two-port port's `F_TP_1`, `v_TP_2`), and whether it is a displacement
        (the integral of that across variable)."""
        letter, el = name.split("_", 1)
        tp = next((t for t in self.twoports if el in (f"{t.name}_1", f"{t.name}_2")), None)
        if tp is not None:
            port = int(el[-1])
            d = DOMAINS[tp.domains[port - 1]]
            if letter == d["through"]:
                return {unknown[(f"f{port}", tp.name)]: 1}, False
            a, b = tp.nodes[2 * port - 2: 2 * port]
        else:
            e = next(x for x in self.elements if x.name == el)
            d = DOMAINS[e.domain]
            if letter == d["through"] and (e.role != "A" or letter != d["across"]):
                return {unknown[("f", e.name)]: 1}, False
            a, b = e.a, e.b
        row = {}
        for n, sg in ((a, 1), (b, -1)):
            if n != "g":
                row[unknown[("n", n)]] = row.get(unknown[("n", n)], 0) + sg
        return row, letter == d["disp"]

    # ---- the state at 0- -------------------------------------------------------
    def initial_space(self):
        """The storage values at 0- that satisfy the balances at 0- (the sources at
        their values before 0): ({storage variable: expression in free symbols},
        the free symbols)."""
        rows, unknown = self.equations(laplace=False, inputs=self.at_0minus())
        syms = sympy.symbols(f"w0:{len(unknown)}")
        eqs = [sum(c * syms[k] for k, c in row.items()) - rhs for row, rhs in rows]
        (sol,) = sympy.linsolve(eqs, syms)
        free = sorted(set().union(*(sympy.sympify(x).free_symbols for x in sol)), key=str)
        out = {}
        for name in self.storage():
            row, _ = self.variable(name, unknown)
            out[name] = sympy.expand(sum(c * sympy.sympify(sol[k]) for k, c in row.items()))
        return out, free

    def consistent_initial(self, rng):
        """Random consistent storage values at 0- (a random.Random picks the free ones)."""
        space, free = self.initial_space()
        choice = {f: q(rng.choice([-2, -1, 1, 2, 3, Fraction(1, 2)])) for f in free}
        return {k: Fraction(str(v.subs(choice))) for k, v in space.items()}

    def steady_initial(self):
        """The storage values of the steady state before 0 (constant inputs at their
        amplitudes, A-type through and T-type across zero), or None where the balances
        do not fix every one of them."""
        rows, unknown = self.equations(laplace=False, inputs=self.at_0minus(), dc=True)
        solved = _solve_rows(rows, len(unknown))
        if solved is None:
            return None
        values = solved[0]
        out = {}
        for name in self.storage():
            row, _ = self.variable(name, unknown)
            if any(values[k] is None for k in row):
                return None
            out[name] = Fraction(str(sum(c * values[k] for k, c in row.items())))
        return out

    def values_at_0minus(self, state):
        """{output: y(0-)} from the balances at 0- with every store at its value in
        ``state`` (a displacement starts at 0: rule 4); None where they leave it free."""
        rows, unknown = self.equations(laplace=False, inputs=self.at_0minus())
        for name, e in self.storage().items():
            row, _ = self.variable(name, unknown)
            rows.append((row, q(state.get(name, 0))))
        solved = _solve_rows(rows, len(unknown))
        assert solved is not None, "the state at 0- does not hold"
        values = solved[0]
        out = {}
        for o in self.outputs:
            row, disp = self.variable(o, unknown)
            if disp:
                out[o] = sympy.Integer(0)
            elif all(values[k] is not None for k in row):
                out[o] = sum(c * values[k] for k, c in row.items())
            else:
                out[o] = None
        return out

    # ---- the Laplace solution -----------------------------------------------
    def matrix(self):
        rows, unknown = self.equations(True, {e.name: 0 for e in self.sources()}, {})
        M = sympy.zeros(len(rows), len(unknown))
        for r, (row, _) in enumerate(rows):
            for col, c in row.items():
                M[r, col] += c
        return M, unknown

    def laplace(self):
        """{output: (the parts of Y(s), {source: H(s)}, Y0-(s) the free response)} and
        the determinant of the balances."""
        srcs = self.sources()
        cases = [({e.name: (1 if e is u else 0) for e in srcs}, {}) for u in srcs]
        state = self.init if self.state_at_0minus is None else self.state_at_0minus
        cases.append(({e.name: 0 for e in srcs}, {k: q(v) for k, v in state.items()}))
        key = (tuple(e.name for e in srcs), tuple(sorted(cases[-1][1].items())))
        if getattr(self, "_solved", (None,))[0] != key:   # solved once per state
            M, unknown = self.matrix()
            size = len(unknown)
            assert M.shape == (size, size), M.shape
            rhs = sympy.zeros(size, len(cases))
            for j, (inp, ini) in enumerate(cases):
                rows, _ = self.equations(True, inp, ini)
                for r, (_, b) in enumerate(rows):
                    rhs[r, j] = b
            ring, field = sympy.QQ[s], sympy.QQ.frac_field(s)
            det = ring.to_sympy(DomainMatrix.from_Matrix(M).convert_to(ring).det())
            assert det != 0, "a singular system"
            X = DomainMatrix.from_Matrix(M).convert_to(field).lu_solve(
                DomainMatrix.from_Matrix(rhs).convert_to(field)).to_Matrix()
            self._solved = (key, X, det, unknown)
        _, X, det, unknown = self._solved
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
