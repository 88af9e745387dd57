"""Equivalent elements as a route: like elements in series or in parallel
reduced first, then the smaller system derived by the normal engine.

:func:`reduce_problem` takes a problem and the analysis of its requested
outputs, and reads the groups to reduce one at a time (parallel groups
first, then series pairs, until none is left, so a chain of three springs
or a spring in parallel with two in series reduce in turn). Each group
becomes one element of the same kind (``K_eq``, ``b_eq``, ...) whose
parameter is the group's equivalent value:

* laws ``f = p (.) v`` (springs, dampers, capacitors; the parameter on the
  across side) add in parallel, ``p_eq = p1 + p2``, and combine as
  reciprocals in series, ``1/p_eq = 1/p1 + 1/p2``;
* laws ``v = p (.) f`` (resistors, inductors, inertors) the other way round.

An original element's variables are given back by the reduced system's:
in parallel the across variable is the equivalent's and the through
variable its share (``F_K1 = K1/(K1 + K2) F_Keq``); in series the through
variable is the equivalent's and the across variable its share (the node
between is eliminated; its motion follows from the share). A requested
output of a reduced-away element is answered through these relations, and
the reduced route's input-output equation of every output is checked
against the full graph's: a disagreement raises
:class:`~symdyn.errors.VerificationError`.

Masses and inertias are never reduced (two masses on one node are one body
already: the dependent-storage case), nor nonlinear elements, nor elements
whose values at ``0-`` the problem gives in ``[initial]``.
"""

from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass

import sympy

from ...errors import RouteError, VerificationError
from ...model.domains import GROUND_NAMES
from ...model.elements import Passive
from ..analysis import analyze

__all__ = ["Group", "Recovery", "Reduction", "reduce_problem", "reducible", "KEPT_KINDS"]

#: A-type kinds never reduced: a mass's across is measured from the inertial ground.
KEPT_KINDS = ("mass", "inertia")


@dataclass(frozen=True)
class Group:
    """One reduction: ``elements`` (names; earlier equivalents among them)
    of one ``kind`` in ``how`` ("series" or "parallel") become ``name`` on
    ``nodes``, of parameter ``value``. ``reciprocal``: the parameters combine
    as reciprocals. ``eliminated``: the node a series pair joined.
    ``values``: the members' parameters, in order. ``signs``: +1 where a
    member is oriented as the equivalent, -1 where against it."""

    how: str
    kind: str
    elements: tuple
    name: str
    nodes: tuple
    value: sympy.Expr
    values: tuple
    reciprocal: bool
    signs: tuple
    eliminated: str | None = None
    #: ``((variable, factor, of), ...)``: each member's through and across
    #: variables from the equivalent's
    relations: tuple = ()
    #: the members' parameters as the formula writes them (an earlier
    #: equivalent by its name)
    shown: tuple = ()

    @property
    def formula(self):
        """``(lhs, terms)``: the rule as a textbook writes it, ``1/K_eq`` (or
        ``K_eq``) the sum of ``terms`` (the reciprocals, or the parameters)."""
        eq = sympy.Symbol(self.name)
        terms = self.shown or self.values
        if self.reciprocal:
            return (1 / eq, tuple(1 / v for v in terms))
        return (eq, terms)


@dataclass(frozen=True)
class Recovery:
    """An original element's variable from the reduced system's:
    ``variable = factor * of`` (``steps``: the chain, one relation per group,
    ``(variable, factor, of, how)``, each factor in the formula's terms)."""

    variable: str
    factor: sympy.Expr
    of: str
    steps: tuple


@dataclass(frozen=True)
class Reduction:
    """The route: the groups in order, the groups left alone and why
    (``(elements, why)``), the reduced problem and its analysis, and for
    each requested output the reduced variable that gives it back
    (``recoveries``: output -> :class:`Recovery`, identity included)."""

    groups: tuple
    skipped: tuple
    problem: object
    analysis: object
    recoveries: dict


def reducible(el, problem):
    """True when element ``el`` may be merged with like elements."""
    if not isinstance(el, Passive) or el.nonlinear or el.kind in KEPT_KINDS:
        return False
    own = {el.through, el.across, el.energy_variable()}
    if el.domain.displacement:
        own.add(f"{el.domain.displacement}_{el.name}")
    return not (own & set(problem.initial))


def _ground(n):
    return "g" if n in GROUND_NAMES else n


def _ends(el):
    nodes = [_ground(n) for n in el.nodes]
    return (nodes[0], "g") if len(nodes) == 1 else (nodes[0], nodes[1])


def _prefix(names):
    """The common letters of the members' names without their digits (K1, K2 -> K)."""
    stems = [re.sub(r"[_\d]+$", "", re.sub(r"_eq\d*$", "", n)) or n for n in names]
    common = stems[0]
    for s in stems[1:]:
        while not s.startswith(common):
            common = common[:-1]
    return common.rstrip("_") or "eq"


def _name(names, taken):
    base = _prefix(names)
    base = base if base == "eq" else base + "_eq"
    name, k = base, 2
    while name in taken:
        name, k = f"{base}_{k}", k + 1
    taken.add(name)
    return name


def _combine(values, reciprocal):
    if reciprocal:
        return sympy.factor(1 / sympy.Add(*[1 / v for v in values]))
    return sympy.Add(*values)


def _parallel(elements, ok):
    groups = {}
    for e in elements:
        if ok(e):
            a, b = _ends(e)
            groups.setdefault((e.kind, frozenset((a, b))), []).append(e)
    for els in groups.values():
        if len(els) > 1:
            return "parallel", els, None
    return None


def _series(elements, ok):
    touching = {}
    for e in elements:
        for n in set(_ends(e)) - {"g"}:
            touching.setdefault(n, []).append(e)
    for n, els in touching.items():
        if len(els) == 2 and all(ok(e) for e in els) and els[0].kind == els[1].kind:
            others = [next(m for m in _ends(e) if m != n) for e in els]
            if others[0] != others[1] and n not in others:
                return "series", els, n
    return None


def _group(how, els, node, taken, made=()):
    first = els[0]
    a, b = _ends(first)
    if how == "parallel":
        nodes = (a, b)
        signs = tuple(1 if _ends(e) == (a, b) else -1 for e in els)
    else:
        ends = [next(m for m in _ends(e) if m != node) for e in els]
        nodes = (ends[0], ends[1])
        # along a -> node -> c: the first member runs a -> node, the second node -> c
        signs = (1 if _ends(els[0])[1] == node else -1, 1 if _ends(els[1])[0] == node else -1)
    reciprocal = (how == "parallel") != first.info.law.adds_in_parallel
    values = tuple(e.value for e in els)
    name = _name([e.name for e in els], taken)
    if len(first.nodes) == 1 and nodes[1] == "g":
        nodes = (nodes[0],)                # a one-node element stays one (to its ground)
    group = Group(how=how, kind=first.kind, elements=tuple(e.name for e in els), name=name,
                  nodes=nodes,
                  value=_combine(values, reciprocal), values=values, reciprocal=reciprocal,
                  signs=signs, eliminated=node)
    eq = dataclasses.replace(first, name=name, nodes=group.nodes, value=group.value)
    group = dataclasses.replace(group, shown=tuple(
        sympy.Symbol(e.name) if e.name in made else e.value for e in els))
    relations = []
    for k, e in enumerate(els):
        through, across = _member_share(group, k, e, shown=True)
        relations += [(e.through, through, eq.through), (e.across, across, eq.across)]
    return dataclasses.replace(group, relations=tuple(relations)), eq


def reduce_problem(problem, analysis, check=True):
    """The :class:`Reduction` of ``problem`` (whose outputs ``analysis``
    derived). Raises :class:`~symdyn.errors.RouteError` when there is
    nothing to reduce, and :class:`~symdyn.errors.VerificationError` when
    the reduced system's input-output equations disagree with the full
    graph's (``check=False``: not compared, for benchmarks/routes.py)."""
    elements = list(problem.elements)
    skipped = []
    taken = set(problem.symbols) | {e.name for e in elements}
    groups = []
    made = {}                       # equivalent name -> (group, member elements)

    def ok(e):
        return e.name in made or reducible(e, problem)

    while True:
        found = _parallel(elements, ok) or _series(elements, ok)
        if found is None:
            break
        how, els, node = found
        group, eq = _group(how, els, node, taken, made)
        at = min(elements.index(e) for e in els)
        elements = [e for e in elements if e not in els]
        elements.insert(at, eq)
        groups.append(group)
        made[group.name] = (group, els)
    def linear(e):
        return isinstance(e, Passive) and not e.nonlinear and e.kind not in KEPT_KINDS
    left = _parallel(elements, linear) or _series(elements, linear)
    if left is not None:            # like elements left whole because of [initial]
        skipped.append((tuple(e.name for e in left[1]), "a value at 0- is given in [initial]"))
    if not groups:
        raise RouteError("there are no like elements in series or in parallel to reduce",
                         file=problem.file, key="solve.reduce")
    recoveries = {y: _recover(y, problem, made) for y in analysis.outputs}
    outputs = tuple(dict.fromkeys(r.of for r in recoveries.values()))
    reduced = dataclasses.replace(problem, elements=tuple(elements), outputs=outputs,
                                  figure={}, variants=None)
    ran = analyze(reduced, list(outputs))
    for y, rec in recoveries.items() if check else ():
        _check(y, rec, analysis.output(y).ode, ran.output(rec.of).ode, problem,
               bool(analysis.numeric_elimination or ran.numeric_elimination))
    return Reduction(groups=tuple(groups), skipped=tuple(skipped), problem=reduced,
                     analysis=ran, recoveries=recoveries)


def _variables(el):
    """``{name: "through" | "across"}`` of a passive's variables (displacement as across)."""
    out = {el.through: "through", el.across: "across"}
    if el.domain.displacement:
        out[f"{el.domain.displacement}_{el.name}"] = "across"
    return out


def _rename(variable, old, new):
    letter = variable[: -len(old) - 1]
    return f"{letter}_{new}"


def _recover(y, problem, made):
    steps = []
    factor = sympy.Integer(1)
    current = y
    while True:
        owner = None
        for gname, (group, els) in made.items():
            for k, e in enumerate(els):
                if isinstance(e, Passive) and current in _variables(e):
                    owner = (group, k, e)
        if owner is None:
            break
        group, k, e = owner
        which = _variables(e)[current]
        through, across = _member_share(group, k, e)
        f = through if which == "through" else across
        shown = _member_share(group, k, e, shown=True)[0 if which == "through" else 1]
        target = _rename(current, e.name, group.name)
        steps.append((current, shown, target, group.how))
        factor = factor * f
        current = target
    return Recovery(variable=y, factor=sympy.factor(factor), of=current, steps=tuple(steps))


def _member_share(group, k, e, shown=False):
    """``(through factor, across factor)``: member k's variables over the
    equivalent's (``shown``: in the formula's terms, an earlier equivalent by
    its name, rather than in the parameters)."""
    sign = group.signs[k]
    own, eq = group.values[k], group.value
    if shown:
        own, eq = group.shown[k], _combine(group.shown, group.reciprocal)
    across_side = e.info.law.adds_in_parallel        # f = p (.) v: the conductance is p
    conductance_ratio = own / eq if across_side else eq / own     # G_k / G_eq
    if group.how == "parallel":
        return sign * sympy.factor(conductance_ratio), sympy.Integer(sign)
    return sympy.Integer(sign), sign * sympy.factor(1 / conductance_ratio)


def _as_expr(ode, p, subs):
    e = ode.system.as_expr(p).subs(ode.system.s, _S) if p else sympy.Integer(0)
    return e.xreplace(subs) if subs else e


_S = sympy.Symbol("s")


def _check(y, rec, full, reduced, problem, numeric):
    """The reduced equation of ``rec.of``, times the recovery factor, is the
    full graph's equation of ``y`` (the same transfer function from every
    input and the same characteristic polynomial up to a constant)."""
    subs = problem.substitutions if numeric else None
    L1, L2 = _as_expr(full, full.lhs_poly, subs), _as_expr(reduced, reduced.lhs_poly, subs)
    bad = sympy.cancel(L1 / L2).has(_S) if L2 != 0 else L1 != 0
    for u in set(full.rhs_poly) | set(reduced.rhs_poly):
        R1 = _as_expr(full, full.rhs_poly.get(u), subs)
        R2 = rec.factor * _as_expr(reduced, reduced.rhs_poly.get(u), subs)
        if subs:
            R2 = R2.xreplace(subs)
        if sympy.expand(sympy.cancel(R1 * L2 - R2 * L1)) != 0:
            bad = True
    if bad:
        raise VerificationError(f"output {y}: the reduced system (equivalent elements) does "
                                "not lead to the input-output equation of the full graph",
                                file=problem.file)

