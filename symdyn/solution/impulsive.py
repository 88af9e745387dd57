"""The part of a response that is a distribution at t = 0: impulses and
their derivatives.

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

import sympy

from ..model.elements import t
from .exppoly import at_zero_plus

__all__ = ["impulsive_from_states", "impulsive_from_ode", "delta_terms", "tidy"]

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
