"""Initial conditions at 0+ from the state at 0- (DESIGN §4).

An energy-storage variable is continuous at t = 0 unless the input forces
a jump: an impulse (through ``B``, and through ``A E`` when it reaches
dependent storage: the state then also holds the impulse itself) or a step
reaching dependent storage through an input-derivative term (``E``). The output's own derivatives at
0+ then follow from the state equations for t > 0, where every input is
smooth; the output itself may jump through its direct terms ``D u + F u'``.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy

from ..model.elements import t
from .exppoly import at_zero_plus
from .records import Jump

__all__ = ["NumericSystem", "numeric_system", "initial_values"]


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
        # distribution part, see impulsive.py) and a step moves x by E du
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
