"""Equivalent elements: like elements in series or in parallel (modeling
chapter, section B).

Two elements of the same kind between the same two nodes are in parallel;
two elements of the same kind meeting at a node that nothing else touches
are in series (a chain of them, too). Where the elemental law reads
``f = p (.) v`` (springs, dampers, masses, capacitors) parallel parameters
add and series ones combine as reciprocals; where it reads ``v = p (.) f``
(resistors, inductors, inertors) it is the other way round.

>>> from symdyn.model.problem import problem_from_dict
>>> p = problem_from_dict({"title": "x", "element": [
...     {"kind": "force_source", "name": "F", "nodes": ["g", "1"]},
...     {"kind": "spring", "name": "K1", "nodes": ["1", "g"]},
...     {"kind": "spring", "name": "K2", "nodes": ["1", "g"]}],
...     "solve": {"outputs": []}})
>>> [(e.how, e.elements, str(e.value)) for e in equivalent_elements(p)]
[('parallel', ('K1', 'K2'), 'K1 + K2')]
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy

from ..model.domains import GROUND_NAMES, Role
from ..model.elements import Passive

__all__ = ["Equivalent", "equivalent_elements"]


@dataclass(frozen=True)
class Equivalent:
    """Like elements that combine: ``how`` is "series" or "parallel"."""

    how: str
    kind: str
    elements: tuple
    value: sympy.Expr


def _equivalent_value(law, how, values):
    adds = (how == "parallel") == law.adds_in_parallel
    if adds:
        return sympy.Add(*values)
    return sympy.factor(1 / sympy.Add(*[1 / v for v in values]))


def _ground(n):
    return "g" if n in GROUND_NAMES else n


def equivalent_elements(problem):
    """The groups of like elements in series or in parallel, in declaration order."""
    passives = [e for e in problem.elements if isinstance(e, Passive)]
    out = []
    # parallel: same kind, same pair of nodes
    groups = {}
    for e in passives:
        key = (e.kind, frozenset(_ground(n) for n in e.nodes))
        groups.setdefault(key, []).append(e)
    for (kind, _), els in groups.items():
        if len(els) > 1 and els[0].role != Role.A:     # like masses on a node: dependent
            out.append(Equivalent("parallel", kind, tuple(e.name for e in els),
                                  _equivalent_value(els[0].info.law, "parallel",
                                           [e.value for e in els])))
    # series: a node touched by exactly two elements of one kind and nothing else
    touching = {}
    for e in problem.elements:
        for n in set(e.nodes):
            if n not in GROUND_NAMES:
                touching.setdefault(n, []).append(e)
    chains = []
    for n, els in touching.items():
        if len(els) == 2 and all(isinstance(e, Passive) for e in els) and \
                els[0].kind == els[1].kind and els[0].role != Role.A:
            for chain in chains:
                if chain[-1] is els[0] or chain[0] is els[1] or chain[-1] is els[1] or \
                        chain[0] is els[0]:
                    for e in els:
                        if e not in chain:
                            chain.append(e)
                    break
            else:
                chains.append(list(els))
    for chain in chains:
        order = sorted(chain, key=passives.index)
        out.append(Equivalent("series", order[0].kind, tuple(e.name for e in order),
                              _equivalent_value(order[0].info.law, "series",
                                       [e.value for e in order])))
    return out
