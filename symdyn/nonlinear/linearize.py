"""Linearization about an operating point: the Jacobians, and the linear
incremental problem they make, solved by the linear stages.

Each nonlinear element becomes the linear element of its slope there (a
spring of stiffness dF/dx at x*, a damper of db = dF/dv at v*); the states
become deviations (δx = x - x*) and the inputs deviations from their operating
values. A law that is not differentiable at the operating point (|v| at
v = 0, dry friction at rest) has no linearization: said, with why.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import sympy

from .equations import as_expr

from ..model.domains import FRICTION_KINDS, Role
from ..model.elements import Passive
from .operating import jacobians, operating_values

__all__ = ["Linearization", "linearize"]


@dataclass
class Linearization:
    """x' ≈ A δx + B δu, y ≈ y* + C δx + D δu about ``point``.

    ``slopes`` {element: (variable, value at the point, slope)}; ``problem``
    the linear incremental problem (None when not differentiable, with
    ``why``); ``y_star`` each output's value at the point."""

    point: object
    A: sympy.Matrix
    B: sympy.Matrix
    C: sympy.Matrix
    D: sympy.Matrix
    slopes: dict
    y_star: dict
    problem: object = None
    why: str | None = None
    dropped: tuple = ()
    #: the elements of slope 0 whose linear element is an open circuit (left out)
    opened: tuple = ()


#: an exact slope or deviation longer than this (nested radicals of a cubic's root) is
#: carried as its 12-digit decimal: the linear model is an approximation already
MAX_EXACT_OPS = 12


def tidy(x):
    """``x`` exact when it is short, else its value to 12 significant digits."""
    x = sympy.nsimplify(x) if x.is_number else x
    if x.is_number and sympy.count_ops(x) > MAX_EXACT_OPS:
        return sympy.Float(f"{float(x):.12g}", 12)
    return x


def _where(model, el, at):
    """The law's variable at the point: a D-type's drop, a T-type's state."""
    b = model.graph.branch(el.name)
    if el.role == Role.T:
        x = next(s for s in model.states if s.name == f"{el.law_symbol.name}_{el.name}")
        return x, at[x]
    drop = model.variables[sympy.Symbol(b.across, real=True)]
    return sympy.Symbol(b.across, real=True), sympy.nsimplify(model.substituted(drop).xreplace(at))


def _differentiable(law, var, at):
    """None when the law is differentiable at ``at``, else why not."""
    f = sympy.lambdify(var, law, "math")
    x0 = float(at)
    h = 1e-6 * max(1.0, abs(x0))
    try:
        right = (f(x0 + h) - f(x0)) / h
        left = (f(x0) - f(x0 - h)) / h
        right2 = (f(x0 + h / 10) - f(x0)) / (h / 10)
    except (ValueError, ZeroDivisionError, OverflowError):
        return (f"the law is not defined on both sides of ${sympy.latex(var)} = "
                f"{sympy.latex(sympy.nsimplify(at))}$")
    if not all(map(lambda d: d == d and abs(d) < 1e300, (left, right))):
        return f"its slope is infinite at ${sympy.latex(var)} = {sympy.latex(sympy.nsimplify(at))}$"
    scale = max(1.0, abs(left), abs(right))
    if abs(right - left) > 1e-3 * scale or abs(right2 - right) > 1e-3 * scale:
        return (f"its slope jumps at ${sympy.latex(var)} = {sympy.latex(sympy.nsimplify(at))}$ "
                f"(from {left:.4g} on the "
                f"left to {right:.4g} on the right)")
    return None


def linearize(model, point):
    """The :class:`Linearization` of ``model`` about ``point`` (an OperatingPoint)."""
    u = operating_values(model)
    at = dict(u)
    at.update(point.values)
    for x in model.integrals:
        at[x] = model.before[x]
    for fr in model.frictions:
        at[fr.phi] = 0
    A, B = (M.applyfunc(tidy) for M in jacobians(model, at))
    ys = [model.substituted(model.outputs[o]) for o in model.problem.outputs]
    Y = sympy.Matrix(ys) if ys else sympy.zeros(0, 1)
    us = list(model.inputs.values())
    C = Y.jacobian(model.states).xreplace(at) if ys else sympy.zeros(0, len(model.states))
    D = Y.jacobian(us).xreplace(at) if ys and us else sympy.zeros(len(ys), len(us))
    y_star = {o: sympy.nsimplify(y.xreplace(at)) for o, y in zip(model.problem.outputs, ys)}
    lin = Linearization(point, A, B, C, D, {}, y_star)
    if model.frictions:
        names = ", ".join(f.name for f in model.frictions)
        lin.why = (f"dry friction ({names}) is not differentiable at rest: its force jumps "
                   "from $-F_k$ to $+F_k$ as the velocity passes 0, and while it sticks it is "
                   "whatever holds the body; the sheet goes straight to the simulation")
        return lin
    for el in model.problem.elements:
        if not (isinstance(el, Passive) and el.law is not None):
            continue
        var, value = _where(model, el, at)
        law = model.substituted(el.law.xreplace({el.law_symbol: var}))
        why = _differentiable(law, var, value)
        if why:
            lin.why = (f"the law of ${el.name}$, ${sympy.latex(el.law)}$, is not differentiable "
                       f"there: {why}")
            return lin
        slope = tidy(sympy.diff(law, var).xreplace({var: value}))
        lin.slopes[el.name] = (var, value, slope)
    lin.problem, lin.dropped = _linear_problem(model, lin, at)
    return lin


def _linear_problem(model, lin, at):
    """The linear incremental problem: each nonlinear element by its slope,
    the [initial] values as deviations from the point."""
    problem = model.problem
    elements, opened = [], set()
    for el in problem.elements:
        if isinstance(el, Passive) and el.name in lin.slopes:
            slope = lin.slopes[el.name][2]
            if el.info.law.parameter_on != "across" and slope == 0:
                # no through variable for any small drop (i = c v|v| at v = 0): the
                # element of slope 0 is an open circuit, left out of the linear problem
                opened.add(el.name)
                continue
            value = slope if el.info.law.parameter_on == "across" else 1 / slope
            elements.append(replace(el, value=value, law=None, law_symbol=None))
        else:
            elements.append(el)
    lin.opened = tuple(sorted(opened))
    initial = {}
    for x in model.states:
        if x in model.integrals or x.name.partition("_")[2] in opened:
            continue
        x0 = model.before[x]
        dx = tidy(model.substituted(x0 - at[x]))
        el = problem.element(x.name.partition("_")[2])
        if isinstance(el, Passive) and el.name in lin.slopes and el.role == Role.T:
            b = model.graph.branch(el.name)           # the linear spring's state: its force
            initial[b.through] = lin.slopes[el.name][2] * dx
            if el.domain.displacement:                # and its deflection, which it sets
                initial[x.name] = dx
        else:
            initial[x.name] = dx
    outputs, dropped = [], []
    for o in problem.outputs:
        letter, _, name = o.partition("_")
        el = problem.element(name) if name in {e.name for e in problem.elements} else None
        if isinstance(el, Passive) and (el.kind in FRICTION_KINDS or el.name in opened):
            dropped.append(o)
        elif letter in ("lambda", "Gamma"):
            dropped.append(o)            # no linear output of that name
        else:
            outputs.append(o)
    lp = replace(problem, elements=tuple(elements), initial=initial, outputs=tuple(outputs),
                 operating_point={}, title=f"{problem.title} (linearized)",
                 variants=None)
    return lp, tuple(dropped)
