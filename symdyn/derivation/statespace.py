"""State equations ``x' = A x + B u + E u'`` from the normal tree.

The states are the across variables of the A-types in the tree and the
through variables of the T-types in the links. The primary-variable
equations are split, with ``s`` read as d/dt, into the unknowns
(state derivatives and the other primary variables) and the knowns (the
states and the inputs and their derivatives) and solved in one linear
solve over the field of rational functions of the parameters
(``DomainMatrix.rref``). Dependent storage makes some equations hold the
derivative of a non-state variable; then the purely algebraic equations
are differentiated too, so that an input derivative can reach the states
(the ``E`` matrix).
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy
from sympy.polys.matrices import DomainMatrix

from ..errors import TopologyError

__all__ = ["StateSpace", "state_space", "OutputEquation"]


@dataclass
class OutputEquation:
    """``y = C x + D u + F u'`` (row vectors as sympy Matrices)."""

    name: str
    C: sympy.Matrix
    D: sympy.Matrix
    F: sympy.Matrix


@dataclass
class StateSpace:
    """``x' = A x + B u + E u'`` with the algebraic variables solved too."""

    states: list
    inputs: list
    A: sympy.Matrix
    B: sympy.Matrix
    E: sympy.Matrix
    algebraic: dict          # primary variable -> (P row, Q row, R row)

    def output(self, name, form):
        """The output equation of a variable given as a LinearForm."""
        n, m = len(self.states), len(self.inputs)
        zero = sympy.Integer(0)
        C, D, F = [zero] * n, [zero] * m, [zero] * m
        sidx = {x: i for i, x in enumerate(self.states)}
        uidx = {u: i for i, u in enumerate(self.inputs)}
        for (tag, v), c in form.items():
            if tag == "u":
                D[uidx[v]] += c
            elif v in sidx:
                C[sidx[v]] += c
            else:
                # c times the nonzero entries of the rows (adding c * 0 changes nothing)
                for row, out in zip(self.algebraic[v], (C, D, F)):
                    for (_, j), x in row.todok().items():
                        out[j] += c * x
        return OutputEquation(name, *(sympy.Matrix(1, len(v), [_cancel(x) for x in v])
                                      for v in (C, D, F)))

    @property
    def has_input_derivative(self):
        return any(x != 0 for x in self.E)


def _cancel(x):
    """``sympy.cancel``, skipping the zeros (most entries of a large state
    matrix: 29,000 calls for a chain of 64 masses)."""
    return x if x == 0 else sympy.cancel(x)


def _split(expr, s):
    """``(a0, a1)`` with expr = a0 + a1 s; anything of higher degree is refused."""
    p = sympy.Poly(sympy.expand(expr), s)
    if p.degree() > 1:
        raise TopologyError("an equation holds a second derivative; the state equations "
                            "cannot be formed")
    return p.coeff_monomial(1), p.coeff_monomial(s)


def state_space(system, lg, problem):
    """The :class:`StateSpace` of an :class:`~symdyn.derivation.operators.OperatorSystem`."""
    s = system.s
    states = [v for v in lg.state_variables]
    state_set = set(states)
    inputs = list(system.inputs)
    others = [w for w in system.unknowns if w not in state_set]
    split_rows = []
    needs_dz = set()
    for r in system.rows:
        wc = {w: _split(c, s) for w, c in r.coeffs.items()}
        uc = {u: _split(c, s) for u, c in r.rhs.items()}
        split_rows.append((wc, uc))
        for w, (_, a1) in wc.items():
            if a1 != 0 and w not in state_set:
                needs_dz.add(w)
    unk = [("dx", x) for x in states] + [("z", z) for z in others]
    if needs_dz:
        unk += [("dz", z) for z in others]
    known = [("x", x) for x in states] + [("u", u) for u in inputs] + [("du", u) for u in inputs]
    ucol = {k: j for j, k in enumerate(unk)}
    kcol = {k: j for j, k in enumerate(known)}
    eqs = []

    def row(wterms, uterms):
        a = [sympy.Integer(0)] * len(unk)
        b = [sympy.Integer(0)] * len(known)
        for key, c in wterms:
            if c == 0:
                continue
            if key in ucol:
                a[ucol[key]] += c
            else:
                b[kcol[key]] -= c
        for key, c in uterms:
            b[kcol[key]] += c
        eqs.append((a, b))

    for wc, uc in split_rows:
        wterms, uterms = [], []
        for w, (a0, a1) in wc.items():
            if w in state_set:
                wterms += [(("x", w), a0), (("dx", w), a1)]
            else:
                wterms += [(("z", w), a0), (("dz", w), a1)]
        for u, (b0, b1) in uc.items():
            uterms += [(("u", u), b0), (("du", u), b1)]
        row(wterms, uterms)
    if needs_dz:
        for wc, uc in split_rows:
            if any(a1 != 0 for _, a1 in wc.values()) or any(b1 != 0 for _, b1 in uc.values()):
                continue
            wterms = [((("dx" if w in state_set else "dz"), w), a0) for w, (a0, _) in wc.items()]
            uterms = [(("du", u), b0) for u, (b0, _) in uc.items()]
            row(wterms, uterms)
    solution = _solve(eqs, unk, known, [("dx", x) for x in states] + [("z", z) for z in others],
                      problem)
    n, m = len(states), len(inputs)

    def parts(key):
        vec = solution[key]
        P = sympy.Matrix([[vec[kcol[("x", x)]] for x in states]]) if n else sympy.zeros(1, 0)
        Q = sympy.Matrix([[vec[kcol[("u", u)]] for u in inputs]]) if m else sympy.zeros(1, 0)
        R = sympy.Matrix([[vec[kcol[("du", u)]] for u in inputs]]) if m else sympy.zeros(1, 0)
        return P, Q, R

    A, B, E = sympy.zeros(n, n), sympy.zeros(n, m), sympy.zeros(n, m)
    for i, x in enumerate(states):
        P, Q, R = parts(("dx", x))
        A[i, :], B[i, :], E[i, :] = P, Q, R
    algebraic = {z: parts(("z", z)) for z in others}
    return StateSpace(states, inputs, A, B, E, algebraic)


def _solve(eqs, unk, known, wanted, problem):
    nu, nk = len(unk), len(known)
    if not eqs:
        return {}
    aug = sympy.Matrix([a + b for a, b in eqs])
    dm = DomainMatrix.from_Matrix(aug)
    dm = dm.to_field()
    rref, pivots = dm.rref()
    rows = rref.to_Matrix()
    pivot_row = {}
    for i, p in enumerate(pivots):
        if p < nu:
            pivot_row[p] = i
    for i in range(rows.rows):
        if i >= len(pivots) or pivots[i] >= nu:
            if any(rows[i, nu + j] != 0 for j in range(nk)) and all(
                    rows[i, j] == 0 for j in range(nu)):
                raise TopologyError("the equations constrain the state variables among "
                                    "themselves; the state equations cannot be formed",
                                    file=problem.file)
    free = [j for j in range(nu) if j not in pivot_row]
    out = {}
    col = {k: j for j, k in enumerate(unk)}
    for key in wanted:
        j = col[key]
        if j not in pivot_row:
            raise TopologyError(f"the variable {key[1]} is not determined by the equations",
                                file=problem.file)
        i = pivot_row[j]
        if any(rows[i, f] != 0 for f in free):
            raise TopologyError(f"the variable {key[1]} is not determined by the equations",
                                file=problem.file)
        out[key] = [_cancel(rows[i, nu + k]) for k in range(nk)]
    return out
