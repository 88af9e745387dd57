"""The operator D = d/dt of hand-derived ODEs, for :mod:`symdyn.parsing.expressions`.

Textbooks write ``(D^2 + 2 D + 4) v_R = 2 D V_s`` or ``D^2 x + 3 D x + 2 x =
F``. The parser reads the operator's name as a placeholder symbol; here an
expression in it is split into ``sum_k D^k c_k``, distributing products only
over the sums that hold D, so that the caller can differentiate each ``c_k``
k times. Nothing is evaluated and nothing is expanded beyond that.

>>> import sympy
>>> D, x, b = sympy.symbols("D x b")
>>> operator_terms((D**2 + b*D + 4) * x, D, 10)
[(0, 4*x), (1, b*x), (2, x)]
"""

from __future__ import annotations

import sympy

__all__ = ["OperatorMisuse", "operator_terms"]


class OperatorMisuse(Exception):
    """A use of D that is no polynomial in D applied to variables."""

    def __init__(self, kind):
        super().__init__(kind)
        self.kind = kind

    def message(self, name):
        if self.kind == "order":
            return "derivatives of too high an order"
        if self.kind == "unapplied":
            return (f"the operator {name} (d/dt) must be applied to a variable or an input: "
                    f"{name} x, {name}^2 x, ({name}^2 + 2 {name} + 4) x")
        return (f"the operator {name} (d/dt) may only multiply what it is applied to "
                f"({name} x, {name}^2 x, ({name} + 1) x): not divide it, stand in an exponent "
                "or inside a function")


def operator_terms(expr, dop, top):
    """``[(k, c_k)]`` with ``expr = sum c_k dop^k``, no dop in the c_k, k at
    most ``top``, lowest k first (zero c_k left out). Raises
    :class:`OperatorMisuse`."""
    return [(k, c) for k, c in sorted(_terms(expr, dop, top).items()) if c != 0]


def _terms(e, dop, top):
    if not e.has(dop):
        return {0: e}
    if e == dop:
        return {1: sympy.S.One}
    if e.is_Add:
        out = {}
        for a in e.args:
            for k, c in _terms(a, dop, top).items():
                out[k] = out.get(k, 0) + c
        return out
    if e.is_Pow and e.exp.is_Integer and e.exp > top:
        raise OperatorMisuse("order")
    if e.is_Pow and e.exp.is_Integer and e.exp > 0:
        factors = [e.base] * int(e.exp)
    elif e.is_Mul:
        factors = e.args
    else:
        raise OperatorMisuse("misuse")
    out = {0: sympy.S.One}
    for f in factors:
        new = {}
        for i, a in out.items():
            for j, b in _terms(f, dop, top).items():
                if i + j > top:
                    raise OperatorMisuse("order")
                new[i + j] = new.get(i + j, 0) + a * b
        out = new
    return out
