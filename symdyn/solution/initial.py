"""Initial conditions at 0+ from the state at 0- (DESIGN §4).

An energy-storage variable is continuous at t = 0 unless the input forces
a jump: an impulse (through ``B``, and through ``A E`` when it reaches
dependent storage: the state then also holds the impulse itself) or a step
reaching dependent storage through an input-derivative term (``E``). The
output's own derivatives at 0+ then follow from the state equations for
t > 0, where every input is smooth; the output itself may jump through its
direct terms ``D u + F u'``.

Beside its response for t > 0, an output may hold a distribution at t = 0:
impulses and their derivatives.

An output holds an impulse at t = 0 when an impulse reaches it without
passing through storage (a damper's force when an impulsive force drives it
alone, a spring held only by an impulsive force), or when a step reaches it
through a derivative (a mass's force ``M v'`` when a velocity step drives
it). The response for t > 0 is then the whole answer only with this part
beside it: ``y(t) = sum c_j delta^(j)(t) + y_+(t)``.

Two routes give the part, and the solution stage checks one against the
other:

* the state equations ``x' = A x + B u + E u'``, ``y = C x + D u + F u'``:
  with ``z = x - E u`` (regular: ``z' = A z + (A E + B) u`` holds no
  derivative of ``u``), ``y = C z + (C E + D) u + F u'``, so for an input
  ``u = a delta(t) + u_+(t)`` that steps by ``du`` at 0 the part is
  ``(C E + D) a delta + F (a delta' + du delta)``;
* the input-output ODE, by the Laplace transform from 0-: ``Y(s)`` is
  ``N(s)/A(s)`` plus a strictly proper part, where ``N`` is the polynomial
  part of ``sum_j b_j L{u^(j)}``; the quotient of ``N`` by ``A`` is the
  distribution ``sum q_j delta^(j)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy

from ..model.elements import t
from .exppoly import at_zero_plus
from .records import Jump

__all__ = ["NumericSystem", "numeric_system", "as_array", "initial_values", "impulsive_from_states",
           "impulsive_from_ode", "delta_terms", "tidy", "is_zero"]


@dataclass
class NumericSystem:
    """State equations of one output with values substituted (maybe symbolic)."""

    states: list
    inputs: list
    A: sympy.Matrix
    B: sympy.Matrix
    E: sympy.Matrix
    C: sympy.Matrix
    D: sympy.Matrix
    F: sympy.Matrix
    x0: sympy.Matrix             # state at 0-
    u: list                      # smooth input functions for t > 0
    u_before: list               # u(0-)
    impulses: list               # impulse areas at t = 0


def as_array(M, digits=20, np=None):
    """A numeric sympy matrix as a complex numpy array: each nonzero entry
    evaluated to ``digits`` digits, then rounded (the same numbers as
    ``M.evalf(digits)``, without evaluating every zero of a large, sparse
    state matrix: 1.5 s at 128 states)."""
    if np is None:
        import numpy as np
    out = np.zeros(M.shape, dtype=complex)
    for (i, j), x in M.todok().items():
        out[i, j] = complex(x.evalf(digits))
    return out


def numeric_system(analysis, prestate, out, subs):
    """The state equations behind output ``out`` with ``subs`` applied."""
    ss = analysis.state_space
    problem = analysis.problem
    A, B, E = ss.A, ss.B, ss.E
    oe = out.output_equation
    C, D, F = oe.C, oe.D, oe.F
    states = list(ss.states)
    if out.displacement:
        n, m = A.rows, B.cols
        A = A.row_join(sympy.zeros(n, 1)).col_join(C.row_join(sympy.zeros(1, 1)))
        B = B.col_join(D)
        E = E.col_join(F)
        C = sympy.zeros(1, n).row_join(sympy.ones(1, 1))
        D, F = sympy.zeros(1, m), sympy.zeros(1, m)
        states.append(out.name)
    init = prestate.values
    x0 = sympy.Matrix([init.get(x, 0) for x in states]) if states else \
        sympy.zeros(0, 1)

    def sub(M):
        return M.xreplace(subs) if subs else M

    u, before, imp = [], [], []
    for src in problem.sources:
        inp = src.input
        u.append(inp.smooth_part().xreplace(subs))
        before.append(inp.value_before().xreplace(subs))
        imp.append(inp.impulse_area().xreplace(subs))
    return NumericSystem(states, list(ss.inputs), sub(A), sub(B), sub(E), sub(C), sub(D),
                         sub(F), sub(x0), u, before, imp)


def initial_values(ns, order):
    """``(y0, jumps, x0plus)``: y^(k)(0+) for k < order and the state jumps."""
    n = len(ns.states)
    x = ns.x0
    jumps = []
    for k, name in enumerate(ns.inputs):
        du = sympy.expand(at_zero_plus(ns.u[k]) - ns.u_before[k])
        area = ns.impulses[k]
        if n == 0:
            continue
        # x = z + E u with z' = A z + (A E + B) u regular: an impulse moves z
        # by (A E + B) a, the state holds E a delta(t) (the output's
        # distribution part, below) and a step moves x by E du
        dx = (ns.B[:, k] + ns.A * ns.E[:, k]) * area + ns.E[:, k] * du
        for i in range(n):
            if dx[i] != 0:
                cause = "impulse" if area != 0 else "input_derivative"
                jumps.append(Jump(variable=ns.states[i], before=x[i],
                                  after=sympy.expand(x[i] + dx[i]), cause=cause, source=name))
        x = x + dx
    x = x.applyfunc(sympy.expand)
    y0 = []
    X = x
    m = len(ns.inputs)

    def ud(k, j):
        return at_zero_plus(sympy.diff(ns.u[k], t, j))

    def times(coeff, k, j):
        # a derivative the equations do not use is not evaluated (sqrt(t)
        # has no derivative at 0, and 0 * zoo would be nan)
        return coeff * ud(k, j) if any(c != 0 for c in coeff) else coeff

    for j in range(order):
        if j > 0 and n:
            X = ns.A * X + sum((times(ns.B[:, k], k, j - 1) + times(ns.E[:, k], k, j)
                                for k in range(m)), sympy.zeros(n, 1))
        val = (ns.C * X)[0] if n else sympy.Integer(0)
        val += sum((times(ns.D[:, k], k, j)[0] + times(ns.F[:, k], k, j + 1)[0]
                    for k in range(m)), sympy.Integer(0))
        y0.append(sympy.expand(val))
    return y0, jumps, x


_s = sympy.Symbol("s")


def _delta(j):
    return sympy.DiracDelta(t) if j == 0 else sympy.DiracDelta(t, j)


def impulsive_from_states(ns):
    """The output's distribution part at t = 0 from its state equations
    (:class:`~symdyn.solution.initial.NumericSystem`); 0 when it has none."""
    y = sympy.Integer(0)
    for k in range(len(ns.inputs)):
        area = ns.impulses[k]
        du = sympy.expand(at_zero_plus(ns.u[k]) - ns.u_before[k])
        ce = (ns.C * ns.E[:, k])[0] if ns.states else sympy.Integer(0)
        y += (ce + ns.D[0, k]) * area * _delta(0)
        y += ns.F[0, k] * (area * _delta(1) + du * _delta(0))
    return tidy(y)


def impulsive_from_ode(lhs, rhs, ns):
    """The same part from the ODE ``sum lhs[k] y^(k) = sum rhs[u][j] u^(j)``
    alone (``ns`` gives only the inputs: their impulses, steps and
    derivatives at 0+)."""
    a = sympy.Poly(sum(c * _s**k for k, c in enumerate(lhs)), _s)
    numer = sympy.Integer(0)
    for k, name in enumerate(ns.inputs):
        area = ns.impulses[k]
        du = sympy.expand(at_zero_plus(ns.u[k]) - ns.u_before[k])
        for j, b in enumerate(rhs.get(name, [])):
            if b == 0:
                continue
            # the polynomial part of L{u^(j)}(s) from 0-, u constant before 0
            part = area * _s**j
            if j >= 1:
                part += du * _s**(j - 1)
            for i in range(1, j):
                part += at_zero_plus(sympy.diff(ns.u[k], t, i)) * _s**(j - 1 - i)
            numer += b * part
    if numer == 0:
        return sympy.Integer(0)
    q, _ = sympy.div(sympy.Poly(sympy.expand(numer), _s), a)
    return tidy(sum((c * _delta(j) for (j,), c in q.terms()), sympy.Integer(0)))


def tidy(expr):
    """``sum w_j delta^(j)(t)`` with each weight in lowest terms (0 when none)."""
    return sympy.Add(*[sympy.factor(w) * _delta(j) for j, w in delta_terms(expr)])


def delta_terms(expr):
    """``[(j, weight)]`` of ``sum weight delta^(j)(t)``, ascending in j."""
    out = {}
    for term in sympy.Add.make_args(sympy.expand(expr)):
        if term == 0:
            continue
        deltas = [f for f in sympy.Mul.make_args(term) if isinstance(f, sympy.DiracDelta)]
        if len(deltas) != 1:
            raise ValueError(f"not a sum of impulses at t = 0: {term}")
        d = deltas[0]
        j = int(d.args[1]) if len(d.args) > 1 else 0
        out[j] = out.get(j, 0) + term / d
    return [(j, sympy.expand(w)) for j, w in sorted(out.items()) if sympy.expand(w) != 0]


def is_zero(expr):
    """Whether ``expr`` (a sum of impulses, say) is 0: expanded, cancelled, only
    then simplified (slow)."""
    return any(f(expr) == 0 for f in (sympy.expand, sympy.cancel, sympy.simplify))
