"""The system equations: elemental, continuity and compatibility.

Two views of the same equations come out of this stage:

* :class:`Equation` records (a sympy ``Eq`` in functions of ``t``, tagged
  elemental / continuity / compatibility / two-port, with its element, node
  or loop) for the sheet;
* the *primary-variable* form the elimination works on: every branch's
  through and across variable written as a linear combination of the
  primary variables (across variables of tree branches, through variables
  of links) and the source inputs.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy

from ..errors import ProblemError

from ..lazyimport import lazy
from ..model.domains import Role, is_ground
from ..model.elements import Passive, TwoPort, t

__all__ = ["Equation", "SystemEquations", "build_equations", "LinearForm"]

nx = lazy("networkx")


@dataclass(frozen=True)
class Equation:
    """One numbered equation of the sheet."""

    kind: str          # elemental | two-port | continuity | compatibility
    eq: sympy.Eq
    label: str         # element name, "node 1", "loop of b"
    number: int = 0
    branch: str | None = None   # the tree branch (cut set) or link (loop) it was written for


class LinearForm(dict):
    """``{("w", var) | ("u", source): coefficient}``: a linear combination."""

    def scaled(self, c):
        return LinearForm({k: c * v for k, v in self.items()})

    def __add__(self, other):
        return self.plus(other)

    def __sub__(self, other):
        return self.plus(other, -1)

    def __rmul__(self, c):
        return self.scaled(c)

    def plus(self, other, c=1):
        out = LinearForm(self)
        for k, v in other.items():
            out[k] = out.get(k, 0) + c * v
            if out[k] == 0:
                del out[k]
        return out


@dataclass
class SystemEquations:
    """The equations of a linear graph and the primary-variable bookkeeping."""

    equations: list
    primaries: list            # primary variable names, in branch order
    through: dict              # branch name -> LinearForm of its through variable
    drop: dict                 # branch name -> LinearForm of its drop (tail - head)
    functions: dict            # variable or input name -> sympy Function(t)
    unknowns: int

    def by_kind(self, kind):
        return [e for e in self.equations if e.kind == kind]

    def variable_form(self, lg, name):
        """The LinearForm of any branch variable (through or across) by name."""
        for b in lg.branches:
            if b.through == name:
                return self.through[b.name]
            if b.across == name:
                return self.drop[b.name].scaled(b.sign)
        raise KeyError(name)


def _fn(functions, name):
    if name not in functions:
        functions[name] = sympy.Function(name)(t)
    return functions[name]


def build_equations(lg, problem):
    """The equations of ``lg`` (a :class:`~symdyn.derivation.graph.LinearGraph`).

    Raises
    ------
    ProblemError
        for a nonlinear element: the linear route has no elemental equation
        for it (the nonlinear stage, ``symdyn.nonlinear``, solves such problems).
    """
    odd = next((b.element for b in lg.branches if isinstance(b.element, Passive)
                and b.element.nonlinear), None)
    if odd is not None:
        raise ProblemError(f"{odd.kind} {odd.name!r} is nonlinear: this step takes linear "
                           "problems only (a nonlinear problem's sheet, and check's --ode, "
                           "--state-equations, --operating-point and --linearization, go by "
                           "the nonlinear stage)",
                           file=problem.file, element=odd.name)
    functions = {}
    tree = set(lg.tree)
    through, drop, primaries = {}, {}, []
    for b in lg.branches:
        if b.name in tree:
            if b.category == Role.ACROSS_SOURCE:
                drop[b.name] = LinearForm({("u", b.element.name): -1})
            else:
                drop[b.name] = LinearForm({("w", b.across): 1})
                primaries.append(b.across)
        else:
            if b.category == Role.THROUGH_SOURCE:
                through[b.name] = LinearForm({("u", b.element.name): 1})
            else:
                through[b.name] = LinearForm({("w", b.through): 1})
                primaries.append(b.through)
    for name in lg.links:
        form = LinearForm()
        for e, sgn in lg.loops[name]:
            form = form.plus(drop[e], sgn)
        drop[name] = form
    for name in lg.tree:
        form = LinearForm()
        for link, sgn in lg.cutsets[name]:
            form = form.plus(through[link], sgn)
        through[name] = form

    def value(b, which):
        """The displayed function of a branch variable (inputs by source name)."""
        if which == "through":
            if b.category == Role.THROUGH_SOURCE:
                return _fn(functions, b.element.name)
            return _fn(functions, b.through)
        if b.category == Role.ACROSS_SOURCE:
            return _fn(functions, b.element.name)
        return _fn(functions, b.across)

    eqs = []
    done_tp = set()
    for b in lg.branches:
        el = b.element
        if isinstance(el, Passive):
            eqs.append(Equation("elemental", el.elemental_equation(value(b, "through"),
                                                                   value(b, "across")), el.name))
        elif isinstance(el, TwoPort) and el.name not in done_tp:
            done_tp.add(el.name)
            p1, p2 = lg.ports(el)
            for eq in el.equations(value(p1, "through"), value(p1, "across"),
                                   value(p2, "through"), value(p2, "across")):
                eqs.append(Equation("two-port", eq, el.name))
    # continuity: one equation per tree branch (its fundamental cut set)
    by = {b.name: b for b in lg.branches}
    for name in lg.tree:
        b = by[name]
        rhs = sum((sgn * value(by[lk], "through") for lk, sgn in lg.cutsets[name]),
                  sympy.Integer(0))
        eqs.append(Equation("continuity", sympy.Eq(value(b, "through"), rhs, evaluate=False),
                            _cut_label(lg, b), branch=name))
    # compatibility: one equation per link (its fundamental loop)
    for name in lg.links:
        b = by[name]
        lhs = b.sign * value(b, "across")
        rhs = sum((sgn * by[e].sign * value(by[e], "across") for e, sgn in lg.loops[name]),
                  sympy.Integer(0))
        if b.sign < 0:
            lhs, rhs = -lhs, -rhs
        eqs.append(Equation("compatibility", sympy.Eq(lhs, rhs, evaluate=False), f"loop of {name}",
                            branch=name))
    order = {"elemental": 0, "two-port": 1, "continuity": 2, "compatibility": 3}
    eqs.sort(key=lambda e: order[e.kind])
    eqs = [Equation(e.kind, e.eq, e.label, i + 1, e.branch) for i, e in enumerate(eqs)]
    n_sources = sum(1 for b in lg.branches if b.category.is_source)
    return SystemEquations(eqs, primaries, through, drop, functions,
                           2 * len(lg.branches) - n_sources)


def _cut_label(lg, b):
    """``"node 1"`` when the cut set of tree branch b isolates one node."""
    side = _tree_side(lg, b)
    inner = [n for n in side if not is_ground(n)]
    if len(inner) == 1 and len(side) == 1:
        return f"node {inner[0]}"
    return f"cut set of {b.name}"


def _tree_side(lg, b):
    """The nodes on the smaller side of the tree when branch b is removed."""
    forest = nx.Graph()
    forest.add_nodes_from(lg.graph.nodes)
    forest.add_edges_from((lg.branch(name).tail, lg.branch(name).head) for name in lg.tree
                          if name != b.name)
    sides = [nx.node_connected_component(forest, end) for end in (b.tail, b.head)]
    grounded = [any(is_ground(n) for n in side) for side in sides]
    if grounded[0] != grounded[1]:
        return sorted(sides[1] if grounded[0] else sides[0])
    return sorted(min(sides, key=len))
