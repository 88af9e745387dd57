"""What the order and state checks read from the engine: the storage elements of the
linear graph, which of them are independent (the normal tree's states), and, for a
dependent one, why (:mod:`symdyn.derivation.graph`, :mod:`symdyn.derivation.statespace`).

Every variable ``z`` of the problem is ``C x + D u + F u'`` in the engine's states
``x`` (:meth:`~symdyn.derivation.statespace.StateSpace.output`): a set of storage
variables is a valid set of states when their ``C`` rows are independent and they
hold no input (``D = F = 0``) -- exactly the sets that a normal tree gives.
"""

from __future__ import annotations

import random
from dataclasses import dataclass

import sympy

from ..derivation.analysis import analyze, output_form
from ..model.domains import KINDS, Role

__all__ = ["Structure", "structure", "relation_text", "generic_values"]

#: The physical words of each domain's through and across variables.
THROUGH_WORDS = {"translational": "force", "rotational": "torque", "electrical": "current",
                 "fluid": "flow", "thermal": "heat flow"}
ACROSS_WORDS = {"translational": "velocity", "rotational": "angular velocity",
                "electrical": "voltage", "fluid": "pressure", "thermal": "temperature"}


def _kind_words(domain, role):
    return [k.word for k in KINDS.values() if k.domain.name == domain.name and k.role == role]


@dataclass
class Structure:
    """The analysis of a problem as the order and state checks read it."""

    analysis: object
    storage: dict       # storage variable -> its branch
    rows: dict          # variable -> (C, D, F) rows of its output equation

    @property
    def graph(self):
        return self.analysis.graph

    @property
    def order(self):
        return self.graph.order

    @property
    def states(self):
        return list(self.analysis.state_variables)

    def row(self, name):
        """``(C, D, F)`` of a variable in the engine's states, or None (no such variable)."""
        if name not in self.rows:
            try:
                form, _, _ = output_form(self.graph, self.analysis.equations, name)
            except KeyError:
                return None
            oe = self.analysis.state_space.output(name, form)
            self.rows[name] = (oe.C, oe.D, oe.F)
        return self.rows[name]

    def dependence(self, branch):
        """``(related branches, role)`` when ``branch`` is dependent storage, else None."""
        for name, related, role in self.graph.dependent:
            if name == branch:
                return related, role
        return None

    def why_dependent(self, var):
        """A sentence on why the storage variable ``var`` is no independent state (from its
        place in the graph), or None when it is independent."""
        b = self.storage[var]
        dep = self.dependence(b.name)
        if dep is None:
            return None
        related, role = dep
        lg = self.graph
        ports = [lg.branch(r).element for r in related if lg.branch(r).port is not None]
        labels = list(dict.fromkeys(
            [lg.branch(r).element.name for r in related if lg.branch(r).port is None]
            + [f"the {e.kind.replace('_', ' ')} {e.name}" for e in ports]))
        rel = relation_text(var, *self.row(var), self)
        owner = (labels[0] if ports else f"{labels[0]}'s") if len(labels) == 1 else "theirs"
        dom = b.domain
        if role == Role.T:
            between = " or ".join(_kind_words(dom, Role.A)) or "energy storage"
            return (f"{b.element.name} is in series with {_join(labels)} with no {between} "
                    f"between (its cut set holds only {_join(labels)}): its "
                    f"{THROUGH_WORDS.get(dom.name, 'through variable')} is fixed by {owner}, "
                    f"{rel}, so it is not an independent state")
        between = " or ".join(_kind_words(dom, Role.T) + _kind_words(dom, Role.D)) or "element"
        return (f"{b.element.name} is joined to {_join(labels)} with no {between} between (they "
                f"close a loop of their own): its {ACROSS_WORDS.get(dom.name, 'across variable')} "
                f"is fixed by {owner}, {rel}, so it is not an independent state")


def _join(items):
    items = list(items)
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


def structure(problem):
    """The :class:`Structure` of a problem (its analysis without any ODE)."""
    analysis = analyze(problem, outputs=[])
    storage = {}
    for b in analysis.graph.branches:
        if b.category == Role.A:
            storage[b.across] = b
        elif b.category == Role.T:
            storage[b.through] = b
    return Structure(analysis, storage, {})


def relation_text(name, C, D, F, st, states=None):
    """``name = ...`` from its row in the states (default the engine's) and the inputs."""
    states = states if states is not None else st.states
    inputs = st.analysis.state_space.inputs
    rhs = sum((c * sympy.Symbol(x) for c, x in zip(C, states)), sympy.S.Zero)
    rhs += sum((d * sympy.Symbol(u) for d, u in zip(D, inputs)), sympy.S.Zero)
    rhs += sum((f * sympy.Symbol(f"{u}'") for f, u in zip(F, inputs)), sympy.S.Zero)
    return f"{name} = {sympy.factor_terms(rhs)}"


def generic_values(symbols, seed=7):
    """Random rational values for ``symbols``: a rank at them is the generic rank."""
    rng = random.Random(seed)
    return {s: sympy.Rational(rng.randint(101, 997), rng.randint(11, 97)) for s in symbols}
