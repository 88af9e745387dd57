"""Drawn nonlinear problems and the test's own model of them (issue 34, part 2).

A drawn :class:`Net` is a lumped network of one domain as docs/problem-file.md
describes it: 1 to 4 nodes, each with its A-type store to ground (a mass, an
inertia, a capacitor, a tank), T-type and D-type branches between neighbouring
nodes or to ground, each linear (its ``value``) or with a ``law`` of the ones the
docs name (a hardening or softening cubic spring, a sine spring as the
pendulum's gravity torque, a quadratic or cubic damper, a tank's orifice),
dry friction to ground on some masses, and through sources (a force, a torque,
a current, a flow) of a drawn shape. :meth:`Net.toml` writes its problem file
from the documented format only; nothing here imports symdyn.

The model (:func:`simulate`, :func:`residual`, :func:`jacobian`) is written
from the physics, not from symdyn's equations: the balance of through
variables at each node (Newton's second law on a mass, the continuity of flow
at a tank), each element's law with the documented sign convention (on
``nodes = [a, b]`` the through variable flows from a to b through the element
and the across drop is v_a - v_b; a through source on ``["g", i]`` drives into
node i), and Coulomb friction's stick and slip rule worked out event by event
(scipy's DOP853 between the events, at rtol 1e-10).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np
from scipy.integrate import solve_ivp

__all__ = ["DOMAINS", "Net", "Branch", "Source", "Reference", "simulate", "residual",
           "jacobian", "through_of", "RejectExample"]

#: per domain: the kinds of its A, T and D elements, friction and through source, its
#: letters (across, through, the integral of the across drop) and name prefixes
DOMAINS = {
    "translational": dict(A="mass", T="spring", D="damper", friction="dry_friction",
                          source="force_source", across="v", through="F", disp="x",
                          names=("M", "K", "B")),
    "rotational": dict(A="inertia", T="torsional_spring", D="rotational_damper",
                       friction="rotational_dry_friction", source="torque_source",
                       across="Omega", through="T", disp="theta", names=("J", "K", "B")),
    "electrical": dict(A="capacitor", T="inductor", D="resistor", friction=None,
                       source="current_source", across="v", through="i", disp="lambda",
                       names=("C", "L", "R")),
    "fluid": dict(A="fluid_capacitor", T="fluid_inertor", D="fluid_resistor", friction=None,
                  source="flow_source", across="P", through="Q", disp="Gamma",
                  names=("C", "I", "R")),
}

MECHANICAL = ("translational", "rotational")


class RejectExample(Exception):
    """The drawn problem is outside what the test's model decides (a softening spring
    driven over its hill, friction chattering at a tie with its static limit)."""


def _q(x: Fraction) -> str:
    return str(x.numerator) if x.denominator == 1 else f'"{x.numerator}/{x.denominator}"'


@dataclass
class Branch:
    """A T-type or D-type on [a, b] ("g" is ground): linear (``law`` None; ``value`` its
    parameter: a stiffness k, or an inductance/inertance, a damping b or a resistance)
    or with a law named in :data:`LAWS` and its parameters."""
    kind: str                     # "T" or "D"
    name: str
    a: str
    b: str
    law: str | None
    params: dict = field(default_factory=dict)
    value: Fraction | None = None
    initial: Fraction = Fraction(0)   # a linear T's through variable at 0- (not mechanical)


@dataclass
class Source:
    name: str
    node: str
    shape: str                    # step, ramp, sin, cos, exp, constant, zero
    amplitude: Fraction
    rate: Fraction = Fraction(1)  # sin/cos frequency or exp rate

    def at(self, t: float) -> float:
        A, w = float(self.amplitude), float(self.rate)
        return {"step": A, "constant": A, "zero": 0.0, "ramp": A * t,
                "sin": A * math.sin(w * t), "cos": A * math.cos(w * t),
                "exp": A * math.exp(-w * t)}[self.shape]

    def before(self) -> float:
        """Its value before t = 0 (the operating input without [operating_point])."""
        return float(self.amplitude) if self.shape == "constant" else 0.0


#: the laws: their text (X the law's letter, names of their parameters in braces) and
#: the through variable and its derivative as functions of the variable
LAWS = {
    "hardening": ("T", "{k}*X + {k3}*X^3", lambda p, x: p["k"] * x + p["k3"] * x ** 3,
                  lambda p, x: p["k"] + 3 * p["k3"] * x ** 2),
    "softening": ("T", "{k}*X - {k3}*X^3", lambda p, x: p["k"] * x - p["k3"] * x ** 3,
                  lambda p, x: p["k"] - 3 * p["k3"] * x ** 2),
    "sine": ("T", "{k}*sin(X)", lambda p, x: p["k"] * math.sin(x),
             lambda p, x: p["k"] * math.cos(x)),
    "quadratic": ("D", "{c}*X*abs(X)", lambda p, v: p["c"] * v * abs(v),
                  lambda p, v: 2 * p["c"] * abs(v)),
    "cubic": ("D", "{c}*X + {c3}*X^3", lambda p, v: p["c"] * v + p["c3"] * v ** 3,
              lambda p, v: p["c"] + 3 * p["c3"] * v ** 2),
    "orifice": ("D", "{c}*sqrt(X)", lambda p, v: p["c"] * math.sqrt(max(v, 0.0)),
                lambda p, v: p["c"] / (2 * math.sqrt(v)) if v > 0 else math.inf),
}


@dataclass
class Net:
    domain: str
    stores: list                  # per node "1".."n": its A-type's value (Fraction)
    branches: list
    frictions: dict               # node -> (kinetic, static or None)
    sources: list
    across0: list                 # per node: its across variable at 0-
    outputs: list
    t_end: Fraction
    displacements: list | None = None   # mechanical: each mass's x at 0- (else 0)

    @property
    def d(self):
        return DOMAINS[self.domain]

    def store_name(self, i: int) -> str:
        return f"{self.d['names'][0]}{i + 1}"

    def friction_name(self, node: str) -> str:
        return f"f{node}"

    # -- the problem file -----------------------------------------------------------

    def law_text(self, br: Branch) -> str:
        letter = self.d["disp"] if br.kind == "T" else self.d["across"]
        text = LAWS[br.law][1].replace("X", letter)
        return text.format(**{k: f"{k}_{br.name}" for k in br.params})

    def toml(self) -> str:
        d = self.d
        par, els = {}, []
        for i, C in enumerate(self.stores):
            par[self.store_name(i)] = C
            els.append(f'kind = "{d["A"]}"\nname = "{self.store_name(i)}"\nnodes = ["{i + 1}"]')
        for br in self.branches:
            kind = d["T"] if br.kind == "T" else d["D"]
            text = f'kind = "{kind}"\nname = "{br.name}"\nnodes = ["{br.a}", "{br.b}"]'
            if br.law is None:
                par[br.name] = br.value
            else:
                par.update({f"{k}_{br.name}": v for k, v in br.params.items()})
                text += f'\nlaw = "{self.law_text(br)}"'
            els.append(text)
        for node, (Fk, Fs) in self.frictions.items():
            text = (f'kind = "{d["friction"]}"\nname = "{self.friction_name(node)}"\n'
                    f'nodes = ["{node}", "g"]\nkinetic = {_q(Fk)}')
            els.append(text + (f"\nstatic = {_q(Fs)}" if Fs is not None else ""))
        for s in self.sources:
            par[s.name] = s.amplitude
            shape = "step" if s.shape == "zero" else s.shape
            text = (f'kind = "{d["source"]}"\nname = "{s.name}"\nnodes = ["g", "{s.node}"]\n'
                    f'input = "{shape}"')
            if s.shape in ("sin", "cos"):
                text += f"\nfrequency = {_q(s.rate)}"
            if s.shape == "exp":
                text += f"\nrate = {_q(s.rate)}"
            els.append(text)
        lines = ['title = "A drawn nonlinear network"', "", "[parameters]"]
        lines += [f"{k} = {_q(v)}" for k, v in par.items()]
        for e in els:
            lines += ["", "[[element]]", e]
        lines += ["", "[initial]"]
        for i, v0 in enumerate(self.across0):
            lines.append(f"{d['across']}_{self.store_name(i)} = {_q(v0)}")
            if self.domain in MECHANICAL:     # displacements from the unstretched springs
                x0 = self.displacements[i] if self.displacements else Fraction(0)
                lines.append(f"{d['disp']}_{self.store_name(i)} = {_q(x0)}")
        if self.domain not in MECHANICAL:
            for br in self.branches:
                if br.kind == "T":
                    var = d["through"] if br.law is None else d["disp"]
                    lines.append(f"{var}_{br.name} = {_q(br.initial if br.law is None else Fraction(0))}")
        outs = ", ".join(f'"{o}"' for o in self.outputs)
        lines += ["", "[solve]", f"outputs = [{outs}]", f"t_end = {_q(self.t_end)}", ""]
        return "\n".join(lines)

    # -- the test's own model -----------------------------------------------------

    def index(self, node: str):
        return None if node == "g" else int(node) - 1

    def tees(self):
        return [br for br in self.branches if br.kind == "T"]


def through_of(net: Net, br: Branch, arg: float) -> float:
    """A branch's through variable: a T-type's from its state (its through variable
    itself when linear, else its deflection), a D-type's from its across drop."""
    if br.law is None:
        if br.kind == "T":
            return arg
        cond = float(br.value) if net.domain in MECHANICAL else 1 / float(br.value)
        return cond * arg
    p = {k: float(v) for k, v in br.params.items()}
    return LAWS[br.law][2](p, arg)


def _stiffness(net: Net, br: Branch) -> float:
    return float(br.value) if net.domain in MECHANICAL else 1 / float(br.value)


def _drops(net, v, br):
    ia, ib = net.index(br.a), net.index(br.b)
    return (v[ia] if ia is not None else 0.0) - (v[ib] if ib is not None else 0.0)


def node_balance(net: Net, v, s, u):
    """Per node: the through variables driven into it by sources and passive branches
    (friction left out): what its store and its friction share."""
    n = len(net.stores)
    net_in = np.zeros(n)
    for src, val in zip(net.sources, u):
        net_in[net.index(src.node)] += val
    tees = net.tees()
    for br in net.branches:
        if br.kind == "T":
            f = through_of(net, br, s[tees.index(br)])
        else:
            f = through_of(net, br, _drops(net, v, br))
        ia, ib = net.index(br.a), net.index(br.b)
        if ia is not None:
            net_in[ia] -= f
        if ib is not None:
            net_in[ib] += f
    return net_in


def derivatives(net: Net, v, s, u, friction_force):
    """dv/dt per node and ds/dt per T-type (``friction_force``: per friction node, the
    through variable of its friction, from the node to ground)."""
    net_in = node_balance(net, v, s, u)
    for node, f in friction_force.items():
        net_in[net.index(node)] -= f
    dv = net_in / np.array([float(C) for C in net.stores])
    ds = np.array([(_stiffness(net, br) if br.law is None else 1.0) * _drops(net, v, br)
                   for br in net.tees()])
    return dv, ds


@dataclass
class Reference:
    """The test model's response: ``at(name, times)`` and where it stopped."""
    net: Net
    pieces: list                  # (t0, t1, dense solution)
    stop: float | None            # a tank's orifice running dry
    sticks: list

    def state(self, t):
        for t0, t1, sol in self.pieces:
            if t0 - 1e-12 <= t <= t1 + 1e-12:
                return sol(min(max(t, t0), t1))
        raise ValueError(f"t = {t} is past the reference's end {self.pieces[-1][1]}")


def simulate(net: Net, t_end: float, max_events: int = 400) -> Reference:
    """Integrate the network's equations from its state at 0- to t_end, stick and slip
    of each friction event by event, the run stopping where a tank's orifice runs dry."""
    n, m = len(net.stores), len(net.tees())
    y = np.zeros(2 * n + m)
    y[:n] = [float(v) for v in net.across0]
    y[n:n + m] = [float(br.initial) if br.law is None else 0.0 for br in net.tees()]
    if net.displacements:              # rule 4: each spring's deflection from the nodes'
        X = [float(x) for x in net.displacements]
        y[n + m:] = X
        for j, br in enumerate(net.tees()):
            defl = _drops(net, X, br)
            y[n + j] = _stiffness(net, br) * defl if br.law is None else defl
    fric = {node: (float(k), float(s if s is not None else k))
            for node, (k, s) in net.frictions.items()}
    orifice = [net.index(br.a) for br in net.branches if br.law == "orifice"]

    def u_at(t):
        return [src.at(t) for src in net.sources]

    def holding(t, y, node):           # what friction must hold for the node to stay at rest
        return node_balance(net, y[:n], y[n:n + m], u_at(t))[net.index(node)]

    def scale():
        return 1.0 + max([abs(float(s.amplitude)) for s in net.sources]
                         + [abs(float(v)) for v in net.across0])

    mode = {}                          # node -> +1/-1 sliding, 0 stuck
    for node, (Fk, Fs) in fric.items():
        vi = y[net.index(node)]
        if vi != 0:
            mode[node] = 1 if vi > 0 else -1
        else:
            R = holding(0.0, y, node)
            if abs(abs(R) - Fs) < 1e-9 * scale():
                raise RejectExample("friction at 0+ at a tie with its static limit")
            mode[node] = 0 if abs(R) <= Fs else (1 if R > 0 else -1)

    def rhs(t, y):
        v, s = y[:n].copy(), y[n:n + m]
        ff = {}
        for node, dirn in mode.items():
            if dirn:
                ff[node] = fric[node][0] * dirn
        dv, ds = derivatives(net, v, s, u_at(t), ff)
        for node, dirn in mode.items():
            if not dirn:
                dv[net.index(node)] = 0.0
        return np.concatenate([dv, ds, v])

    pieces, t0, stop, sticks = [], 0.0, None, []
    for _ in range(max_events):
        evs, what = _events(net, mode, fric, holding, n, orifice)
        sol = solve_ivp(rhs, (t0, t_end), y, method="DOP853", rtol=1e-10, atol=1e-12,
                        dense_output=True, events=evs or None)
        t1 = float(sol.t[-1])
        pieces.append((t0, t1, sol.sol))
        if sol.status != 1:
            if sol.status < 0:
                raise RejectExample(f"the reference integrator failed: {sol.message}")
            return Reference(net, pieces, stop, sticks)
        y = sol.y[:, -1].copy()
        k = next(j for j, te in enumerate(sol.t_events) if len(te))
        kind, node = what[k]
        if kind == "dry":
            return Reference(net, pieces, t1, sticks)
        i = net.index(node)
        if kind == "stop":             # a sliding body comes to rest: stick or reverse
            y[i] = 0.0
            R = holding(t1, y, node)
            if abs(abs(R) - fric[node][1]) < 1e-7 * scale():
                raise RejectExample("a body stops at a tie with its static limit")
            mode[node] = 0 if abs(R) <= fric[node][1] else (1 if R > 0 else -1)
            if mode[node] == 0:
                sticks.append(t1)
        else:                          # a stuck body breaks free towards the holding force
            mode[node] = 1 if holding(t1, y, node) > 0 else -1
        t0 = t1
        if t0 >= t_end:
            return Reference(net, pieces, stop, sticks)
    raise RejectExample("friction events chatter (more than max_events)")


def _events(net, mode, fric, holding, n, orifice):
    evs, what = [], []
    for node, dirn in mode.items():
        i = net.index(node)
        if dirn:
            ev = (lambda i: lambda t, y: y[i])(i)
            ev.direction = -dirn
            what.append(("stop", node))
        else:
            ev = (lambda nd, Fs: lambda t, y: abs(holding(t, y, nd)) - Fs)(node, fric[node][1])
            ev.direction = 1
            what.append(("break", node))
        ev.terminal = True
        evs.append(ev)
    for i in orifice:
        ev = (lambda i: lambda t, y: y[i])(i)
        ev.direction, ev.terminal = -1, True
        evs.append(ev)
        what.append(("dry", str(i + 1)))
    return evs, what


def residual(net: Net, v, s, u):
    """The equilibrium conditions of the network without friction (each store's and each
    T-type's rate), as one vector."""
    dv, ds = derivatives(net, np.asarray(v, float), np.asarray(s, float), u, {})
    return np.concatenate([dv, ds])


def slope_of(net: Net, br: Branch, arg: float) -> float:
    """d(through)/d(its argument) of a branch (see :func:`through_of`), from the law's
    derivative written with it."""
    if br.law is None:
        return 1.0 if br.kind == "T" else _stiffness(net, br)
    p = {k: float(v) for k, v in br.params.items()}
    return LAWS[br.law][3](p, arg)


def jacobian(net: Net, v, s, u=None):
    """The Jacobians A = df/dz and B = df/du of z = (v per node, T states), by hand: a
    branch's through variable enters its nodes' balances with its slope, each store's
    row divided by its capacity; a T-type's rate is its drop (times k when linear)."""
    n, tees = len(net.stores), net.tees()
    k = n + len(tees)
    A, B = np.zeros((k, k)), np.zeros((k, len(net.sources)))
    for br in net.branches:
        ia, ib = net.index(br.a), net.index(br.b)
        if br.kind == "T":
            j = n + tees.index(br)
            cols, dfs = [j], [slope_of(net, br, s[j - n])]
            rate = _stiffness(net, br) if br.law is None else 1.0
            for i, sign in ((ia, 1.0), (ib, -1.0)):
                if i is not None:
                    A[j, i] += sign * rate
        else:
            g = slope_of(net, br, _drops(net, v, br))
            cols, dfs = [c for c in (ia, ib) if c is not None], \
                [g if c == ia else -g for c in (ia, ib) if c is not None]
        for c, df in zip(cols, dfs):          # f leaves node a, enters node b
            if ia is not None:
                A[ia, c] -= df
            if ib is not None:
                A[ib, c] += df
    for j, src in enumerate(net.sources):
        B[net.index(src.node), j] = 1.0
    C = np.array([float(c) for c in net.stores])
    A[:n] /= C[:, None]
    B[:n] /= C[:, None]
    return A, B
