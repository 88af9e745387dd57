"""The nonlinear state equations x' = f(x, u) of a problem, from its linear graph.

The graph, the normal tree and the state variables are the linear ones, with
one change: a T-type with a nonlinear law keeps its displacement (``x_K``,
``theta_K``, ``lambda_L``, ``Gamma_I``) as its state, since its through
variable is a function of that (``F_K = k x_K + k3 x_K^3``), not of time's
integral of its across drop times a constant.

The continuity and compatibility equations, the two-ports' and the linear
elements' laws are linear in the branch variables; so, with the states and the
inputs known and each nonlinear D-type's through variable held as a symbol
``phi``, they are solved once as a linear system. A nonlinear D-type whose
across drop then depends on the states and inputs alone has its law put in
(``phi_b = law(v_b)``); dry friction keeps its ``phi``, set by the simulation
to ``F_k sign(v)`` while it slides and to what holds ``v = 0`` while it sticks.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import sympy

from ..derivation.graph import build_graph
from ..errors import ProblemError
from ..model.domains import FRICTION_KINDS, LAW_LETTERS, Role
from ..model.elements import Passive, Source, TwoPort

__all__ = ["NonlinearModel", "Friction", "nonlinear_model", "state_symbol", "as_expr"]


@dataclass(frozen=True)
class Friction:
    """A dry-friction element: its through symbol ``phi``, its across drop as a
    linear form in the states (``drop``: {state symbol: coefficient}), F_k, F_s."""

    name: str
    phi: sympy.Symbol
    drop: dict
    kinetic: sympy.Expr
    static: sympy.Expr


@dataclass
class NonlinearModel:
    """x' = f(x, u, phi) and y = g(x, u, phi), with everything a sheet shows.

    ``states`` are symbols named by the state variables; ``inputs`` the sources'
    symbols (by source name); ``f`` maps each state to its derivative;
    ``outputs`` each requested output to its expression; ``laws`` the elemental
    equations of the nonlinear elements as ``Eq``; ``frictions`` the dry
    frictions whose ``phi`` the simulation sets; ``integrals`` the states that
    are displacements added for an output (``x_M`` with ``x_M' = v_M``).
    """

    problem: object
    graph: object
    states: list
    inputs: dict
    f: dict
    outputs: dict
    laws: list
    frictions: list = field(default_factory=list)
    integrals: list = field(default_factory=list)
    variables: dict = field(default_factory=dict)
    #: {state symbol: value at 0-} (symdyn/nonlinear/prestate.py: the rules of the state at 0-)
    before: dict = field(default_factory=dict)

    @property
    def state_names(self):
        return [s.name for s in self.states]

    def substituted(self, expr):
        """``expr`` with the parameters' values put in."""
        return as_expr(expr).xreplace(self.problem.substitutions)


def as_expr(x):
    """A number or sympy object as a sympy expression (never text: nothing is parsed)."""
    if isinstance(x, sympy.Basic):
        return x
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        raise TypeError(f"not a number: {x!r}")
    return sympy.Integer(x) if isinstance(x, int) else sympy.Float(x)


def state_symbol(name):
    return sympy.Symbol(name, real=True)


def _input_symbol(name, sym, var, problem):
    """A source's input: never the symbol of its amplitude, the parameter of the same
    name (one of no sign, a negative or zero value, is a real symbol as the input is:
    putting the values in would then turn the input into its amplitude, a sine into a
    constant)."""
    s = var(name)
    if s in problem.substitutions:
        s = sym[name] = sympy.Symbol(name, extended_real=True)
    return s


def _law_letter(el):
    return LAW_LETTERS[(el.domain.name, el.role)]


def nonlinear_model(problem):
    """The :class:`NonlinearModel` of a problem with nonlinear elements.

    Raises
    ------
    ProblemError
        where the state equations cannot be written explicitly: dependent
        energy storage, an impulse, a nonlinear law whose across drop depends
        on its own through variable, friction not between a body and its
        surroundings (its drop is no combination of the states).
    """
    lg = build_graph(problem)
    where = dict(file=problem.file)
    if lg.dependent:
        names = ", ".join(d[0] for d in lg.dependent)
        raise ProblemError(f"dependent energy storage ({names}) in a nonlinear problem: symdyn "
                           "writes nonlinear state equations only when every store is "
                           "independent", **where)
    for src in problem.sources:
        if src.input.shape == "impulse":
            raise ProblemError("an impulse into a nonlinear system: give the state it leaves "
                               "as [initial] values instead", element=src.name, key="input",
                               **where)
    by = {b.name: b for b in lg.branches}
    tree = set(lg.tree)
    sym = {}

    def var(name):
        if name not in sym:
            sym[name] = state_symbol(name)
        return sym[name]

    inputs = {s.name: _input_symbol(s.name, sym, var, problem) for s in problem.sources}
    states, deriv, eqs, laws = [], {}, [], []
    phis, frictions_raw = {}, []

    def f_of(b):
        if b.category == Role.THROUGH_SOURCE:
            return inputs[b.element.name]
        return var(b.through)

    def v_of(b):
        if b.category == Role.ACROSS_SOURCE:
            return inputs[b.element.name]
        return var(b.across)

    t = sympy.Symbol("t")
    for b in lg.branches:
        el = b.element
        if not isinstance(el, Passive):
            continue
        fb, vb = var(b.through), var(b.across)
        if b.category == Role.A:
            x, dx = vb, var(f"d_{b.across}")
            alpha, beta = el.info.law.coefficients(el.value, sympy.Integer(1))
            eqs.append(alpha * fb - beta * dx)
            states.append(x)
            deriv[x] = dx
            laws.append(("linear", el, el.elemental_equation(sympy.Function(b.through)(t),
                                                             sympy.Function(b.across)(t))))
        elif b.category == Role.T:
            if el.law is not None:
                x = var(f"{_law_letter(el)}_{el.name}")
                dx = var(f"d_{x.name}")
                eqs.append(fb - el.law.xreplace({el.law_symbol: x}))
                eqs.append(dx - vb)
                laws.append(("law", el, sympy.Eq(sympy.Symbol(b.through),
                                                 el.law.xreplace({el.law_symbol: sympy.Symbol(x.name)}))))
            else:
                x, dx = fb, var(f"d_{b.through}")
                alpha, beta = el.info.law.coefficients(el.value, sympy.Integer(1))
                eqs.append(alpha * dx - beta * vb)
                laws.append(("linear", el, el.elemental_equation(sympy.Function(b.through)(t),
                                                                 sympy.Function(b.across)(t))))
            states.append(x)
            deriv[x] = dx
        elif el.kind in FRICTION_KINDS:
            phi = var(f"phi_{el.name}")
            phis[el.name] = phi
            eqs.append(fb - phi)
            frictions_raw.append((el, b, phi))
            laws.append(("friction", el, None))
        elif el.law is not None:
            phi = var(f"phi_{el.name}")
            phis[el.name] = phi
            eqs.append(fb - phi)
            laws.append(("law", el, sympy.Eq(sympy.Symbol(b.through),
                                             el.law.xreplace({el.law_symbol: sympy.Symbol(b.across)}))))
        else:
            alpha, beta = el.info.law.coefficients(el.value, sympy.Integer(1))
            eqs.append(alpha * fb - beta * vb)
            laws.append(("linear", el, el.elemental_equation(sympy.Function(b.through)(t),
                                                             sympy.Function(b.across)(t))))
    done = set()
    for b in lg.branches:
        el = b.element
        if isinstance(el, TwoPort) and el.name not in done:
            done.add(el.name)
            p1, p2 = lg.ports(el)
            eqs += el.law.residuals(el.modulus, f_of(p1), v_of(p1), f_of(p2), v_of(p2))
    for name in lg.tree:                                     # continuity
        b = by[name]
        eqs.append(f_of(b) - sum((s * f_of(by[lk]) for lk, s in lg.cutsets[name]),
                                 sympy.Integer(0)))
    for name in lg.links:                                    # compatibility
        b = by[name]
        eqs.append(b.sign * v_of(b) - sum((s * by[e].sign * v_of(by[e]) for e, s in lg.loops[name]),
                                          sympy.Integer(0)))
    known = set(states) | set(inputs.values()) | set(phis.values())
    unknowns = sorted({s for e in eqs for s in e.free_symbols if isinstance(s, sympy.Symbol)
                       and s in sym.values()} - known, key=lambda s: s.name)
    params = set(problem.symbols.values())
    unknowns = [u for u in unknowns if u not in params]
    solution = sympy.solve(eqs, unknowns, dict=True, rational=True)
    if len(solution) != 1 or set(solution[0]) != set(unknowns):
        raise ProblemError("the equations of this nonlinear problem do not determine its "
                           "variables from the states (a loop or cut set of sources and "
                           "nonlinear elements?)", **where)
    sol = solution[0]
    # each nonlinear D-type: phi = law(its drop), where the drop is free of every phi
    pending = {name: phi for name, phi in phis.items()
               if problem.element(name).kind not in FRICTION_KINDS}
    put = {}
    while pending:
        progress = False
        for name, phi in list(pending.items()):
            el = problem.element(name)
            drop = sympy.expand(sol[var(el.across)].xreplace(put))
            if drop.free_symbols & set(pending.values()):
                continue
            put[phi] = el.law.xreplace({el.law_symbol: drop})
            del pending[name]
            progress = True
        if not progress:
            name = sorted(pending)[0]
            raise ProblemError("the across drop of this nonlinear element depends on its own "
                               "through variable (it is in series with what sets its through "
                               "variable): symdyn needs its law the other way round, the drop as "
                               "a function of the through variable, which it does not take yet",
                               element=name, key="law", **where)
    full = {k: sympy.simplify(v.xreplace(put)) for k, v in sol.items()}
    f = {x: full[deriv[x]] if deriv[x] in full else sympy.Integer(0) for x in states}
    frictions = []
    for el, b, phi in frictions_raw:
        drop = sympy.expand(full[var(b.across)])
        coeffs = {x: drop.coeff(x) for x in states if drop.has(x)}
        rest = sympy.expand(drop - sum(c * x for x, c in coeffs.items()))
        if rest != 0 or any(c.free_symbols & set(states) for c in coeffs.values()):
            raise ProblemError("dry friction must act between a body and what its velocity is "
                               "measured against (its velocity drop a combination of the "
                               "states, not of an input)", element=el.name, **where)
        frictions.append(Friction(el.name, phi, coeffs, el.kinetic, el.static))
    variables = dict(full)
    for x in states:
        variables[x] = x
    for s in inputs.values():
        variables[s] = s
    model = NonlinearModel(problem, lg, states, inputs, f, {}, laws, frictions, [], variables)
    for out in problem.outputs:
        model.outputs[out] = _output(model, out)
    from .prestate import state_before
    model.before = state_before(model)
    return model


def _output(model, name):
    """The expression of output ``name``; a displacement not among the states
    becomes a state of its own (``x_M' = v_M``)."""
    by_name = {s.name: s for s in model.variables}
    if name in by_name:
        return model.variables[by_name[name]]
    letter, _, element = name.partition("_")
    el = model.problem.element(element)
    if letter in ("x", "theta") and isinstance(el, (Passive, Source)):
        x = state_symbol(name)
        rate = model.variables[state_symbol(el.across)]
        model.states.append(x)
        model.f[x] = rate
        model.integrals.append(x)
        model.variables[x] = x
        return x
    if isinstance(el, Passive) and el.role == Role.T and el.law is None and letter in (
            "x", "theta"):
        return model.variables[state_symbol(el.through)] / el.value
    raise ProblemError(f"the output {name!r} is not a variable of this nonlinear problem",
                       file=model.problem.file, key="solve.outputs")
