"""The dimension of every parameter of a problem, from its role.

The value of a mass is kg, of a spring N/m; the amplitude of a force source
N (an impulse's area N·s, a ramp's slope N/s); the frequency and the rate of
an input 1/s; a two-port's keys follow from its law
(:func:`~symdyn.model.dimensions.two_port_dimensions`). A value that is an
expression gives the dimension to the one symbol of it that has none yet
(``value = "2*b"`` makes b a damping); a parameter that is used in no role
takes the dimension of its unit, or of its own expression
(``k = "3*E*I/L^3"`` with E, I, L in units); a parameter with no role, no
unit and no expression has none, and the terms it is in are not judged. A
symbol given two different dimensions by two roles has none either.

:func:`symbol_dimensions` gives the :class:`~symdyn.model.dimensions.Dimensions`
of a problem; :func:`dimension_faults` the values typed with a unit that does
not fit their role (a mass of ``"5 m"``).
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import sympy

from ..parsing.expressions import TIME
from .dimensions import (DIMENSIONLESS, Dim, KIND_DIMENSIONS, SECOND, UNKNOWN, DimensionMismatch,
                         Dimensions, readable, source_dimension, two_port_dimensions,
                         variable_dimensions)
from .domains import Role
from .elements import Passive, Source, TwoPort

__all__ = ["problem_roles", "symbol_dimensions", "dimension_faults", "DimensionFault",
           "variable_unit", "given_values"]


@dataclass(frozen=True)
class ValueRole:
    """A value in a role: ``expr`` must have ``dim``; ``words`` say which role."""

    expr: object
    dim: Dim
    words: str
    element: str | None
    key: str
    rate: bool = False


def _input_roles(el):
    """The roles of a source's input: amplitude, frequency, rate, expression."""
    inp, d = el.input, source_dimension(el.info)
    shape = inp.shape
    amp = {"impulse": d * SECOND, "ramp": d / SECOND}.get(shape, d)
    what = f"{el.info.word} {el.name}"
    out = []
    if shape == "expression" and inp.amplitude == 1:
        out.append(ValueRole(inp.expression, d, f"the input of {what}", el.name, "expression"))
    else:
        note = {"impulse": " (an impulse's area)", "ramp": " (a ramp's slope)"}.get(shape, "")
        out.append(ValueRole(inp.amplitude, amp, f"the amplitude of {what}{note}", el.name,
                             "amplitude"))
        if shape == "expression":
            out.append(ValueRole(inp.expression, DIMENSIONLESS, f"the input shape of {what}",
                                 el.name, "expression"))
    if inp.frequency is not None:
        out.append(ValueRole(inp.frequency, SECOND ** -1, f"the frequency of {what}", el.name,
                             "frequency"))
    if inp.rate is not None:
        out.append(ValueRole(inp.rate, SECOND ** -1, f"the rate of {what}", el.name, "rate",
                             rate=True))
    return out


def problem_roles(problem):
    """Every value of the problem in its role, in declaration order."""
    roles = []
    for el in problem.elements:
        if isinstance(el, Passive):
            roles.append(ValueRole(el.value, KIND_DIMENSIONS[el.kind],
                                   f"the value of the {el.info.word} {el.name}", el.name,
                                   "value"))
        elif isinstance(el, Source):
            roles += _input_roles(el)
        elif isinstance(el, TwoPort) and el.domains and None not in el.domains:
            table = two_port_dimensions(el.kind, el.domains)
            word = el.kind.replace("_", " ")
            keys = dict(el.parameters)
            if el.kind in ("transformer", "gyrator"):
                keys.setdefault("modulus", el.modulus)
            for key, value in keys.items():
                if key in table and isinstance(value, sympy.Basic):
                    roles.append(ValueRole(value, table[key],
                                           f"the {key} of the {word} {el.name}", el.name, key))
    var = variable_dimensions(problem)
    for name, value in problem.initial.items():
        if name in var:
            roles.append(ValueRole(value, var[name], f"the initial value of {name}", None,
                                   f"initial.{name}"))
    return roles


def _solve_for(expr, dim, known):
    """``(symbol, Dim)`` when ``expr`` (a product) has one factor in a symbol of
    unknown dimension, as the symbol or a power of it; else None."""
    rest, unknown = DIMENSIONLESS, []
    dims = Dimensions(known, {})
    for f in sympy.Mul.make_args(expr):
        if f.free_symbols - set(known):
            unknown.append(f)
            continue
        try:
            d = dims.of(f)
        except DimensionMismatch:
            return None
        if d is UNKNOWN:
            return None
        rest = rest * d
    if len(unknown) != 1:
        return None
    u = unknown[0]
    if u.is_Symbol:
        return u, dim / rest
    if isinstance(u, sympy.Pow) and u.base.is_Symbol and u.exp.is_Rational and u.exp != 0:
        return u.base, (dim / rest) ** (1 / Fraction(int(u.exp.p), int(u.exp.q)))
    return None


def _role_dimensions(roles):
    """``({Symbol: Dim}, {Symbol: words}, conflicted)`` from the roles: a symbol
    that is a role's whole value takes its dimension; then the one unknown
    symbol of a product; then each term of a sum."""
    known, words, conflicted = {}, {}, set()

    def give(sym, dim, why):
        if sym in conflicted:
            return
        if sym in known and known[sym] != dim:
            conflicted.add(sym)
            del known[sym]
            return
        known.setdefault(sym, dim)
        words.setdefault(sym, why)

    pending = []
    for r in roles:
        if getattr(r.expr, "is_Symbol", False):
            give(r.expr, r.dim, r.words)
        elif isinstance(r.expr, sympy.Basic) and r.expr.free_symbols:
            pending.append((r.expr, r.dim, r.words))
    for _ in range(4):
        later = []
        for expr, dim, why in pending:
            if isinstance(expr, sympy.Add):
                later += [(a, dim, why) for a in expr.args if a.free_symbols]
                continue
            if not (expr.free_symbols - set(known)):
                continue
            found = _solve_for(expr, dim, known)
            if found:
                give(found[0], found[1], why)
            else:
                later.append((expr, dim, why))
        if len(later) == len(pending):
            break
        pending = later
    return known, words, conflicted


def symbol_dimensions(problem):
    """The :class:`Dimensions` of a problem: its variables, and each
    parameter's dimension from its role, else from its unit, else from its
    own expression."""
    roles = problem_roles(problem)
    known, words, conflicted = _role_dimensions(roles)
    by_name = {s.name: s for s in problem.symbols.values()}
    for (element, key), q in problem.units.items():
        if element is None and key.startswith("parameters."):
            sym = by_name.get(key.split(".", 1)[1])
            if sym is not None and sym not in known and sym not in conflicted:
                known[sym], words[sym] = q.dimension, f"in {q.unit}"
    dims = Dimensions(known, {})
    for _ in range(3):
        grew = False
        for name, e in problem.expressions.items():
            sym = by_name.get(name)
            if sym is None or sym in known or sym in conflicted or not e.free_symbols \
                    or e.free_symbols - set(known):
                continue
            try:
                d = dims.of(e)
            except DimensionMismatch:
                continue
            if d is not UNKNOWN:
                known[sym], words[sym], grew = d, f"from {e}", True
                dims = Dimensions(known, {})
        if not grew:
            break
    dims = Dimensions(known, {})
    in_equations = [r for r in roles if r.element is not None and r.key not in _INPUT_KEYS]
    # numbers are dimensionless when no value hides a dimension in a number, and the
    # values as written fit their roles (a value "k + 1" or "2*k" on a damper does not:
    # then the equations carry the author's inconsistency, not the engine's)
    fits = all(_fits(dims, r) for r in in_equations)
    numbers = fits and all(_number_fits(r) for r in in_equations)
    return Dimensions(known, variable_dimensions(problem), words, numbers, TIME, fits)


def _fits(dims, role):
    e = role.expr
    if not isinstance(e, sympy.Basic) or not e.free_symbols:
        return True
    try:
        d = dims.of(e)
    except DimensionMismatch:
        return False
    return d is UNKNOWN or d == role.dim


_INPUT_KEYS = ("amplitude", "frequency", "rate", "expression")


def _number_fits(role):
    """A value with no symbol stands for a dimensionless number only where the
    role is dimensionless (a lever's ratio): else numbers hide a dimension."""
    e = role.expr
    if not isinstance(e, sympy.Basic) or e.free_symbols:
        return True
    return role.dim.dimensionless


def _expression_faults(problem, roles, known, words, by_name):
    """A value that is an expression in parameters typed with units
    (``3*E*I/L^3``), whose dimension is not its role's."""
    typed = {by_name[k.split(".", 1)[1]] for (el, k) in problem.units
             if el is None and k.startswith("parameters.") and k.split(".", 1)[1] in by_name}
    if not typed:
        return []
    dims = symbol_dimensions(problem).with_numbers(True)
    checks = [(r.expr, r.dim, r.words, r.element, r.key, None) for r in roles]
    checks += [(e, known[by_name[n]], words[by_name[n]], None, f"parameters.{n}", n)
               for n, e in problem.expressions.items() if n in by_name and by_name[n] in known]
    out = []
    for e, want, why, element, key, name in checks:
        if not isinstance(e, sympy.Basic) or not (e.free_symbols & typed) \
                or e.free_symbols - set(dims.symbols):
            continue
        try:
            got = dims.of(e)
        except DimensionMismatch as exc:
            out.append(DimensionFault(f"the value {e} mixes dimensions: {exc}", element, key))
            continue
        if got is not UNKNOWN and got != want:
            who = f"{name} = {e}" if name else f"the value {e}"
            out.append(DimensionFault(f"{who} has dimension {readable(got)} (from the units of "
                                      f"its parameters), but it is {why}, of dimension "
                                      f"{readable(want)}", element, key))
    return out


@dataclass(frozen=True)
class DimensionFault:
    """A value whose unit does not fit its role (a mass typed in m)."""

    message: str
    element: str | None
    key: str


def dimension_faults(problem):
    """One :class:`DimensionFault` for each value typed with a unit whose
    dimension is not its role's (a mass of ``"5 m"``, a frequency in N), or a
    value in Hz used as an exponential rate (Hz is a cycle frequency)."""
    if not problem.units:
        return []
    roles = problem_roles(problem)
    known, words, conflicted = _role_dimensions(roles)
    by_key = {(r.element, r.key): r for r in roles}
    rate_symbols = {r.expr for r in roles if r.rate and getattr(r.expr, "is_Symbol", False)}
    by_name = {s.name: s for s in problem.symbols.values()}
    faults = []
    for (element, key), q in problem.units.items():
        if element is None and key.startswith("parameters."):
            name = key.split(".", 1)[1]
            sym = by_name.get(name)
            want, why, rate = known.get(sym), words.get(sym), sym in rate_symbols
        elif element is None and key == "solve.t_end":
            name, want, why, rate = "t_end", SECOND, "the end time of the response", False
        else:
            r = by_key.get((element, key))
            if r is None:
                continue
            name = key.split(".", 1)[1] if element is None else f"{element}.{key}"
            want, why, rate = r.dim, r.words, r.rate
        if rate and q.cycles:
            faults.append(DimensionFault(
                f"{name} = {q.text!r} is {why}: a rate in Hz (cycles per second) is "
                "ambiguous; give it in 1/s", element, key))
        elif want is not None and q.dimension != want:
            if key.startswith("initial."):
                faults.append(DimensionFault(
                    f"the unit {q.unit!r} of the initial value {name} = {q.text!r} has "
                    f"dimension {readable(q.dimension)}, but {name} has dimension "
                    f"{readable(want)}", element, key))
                continue
            faults.append(DimensionFault(
                f"the unit {q.unit!r} of {name} = {q.text!r} has dimension "
                f"{readable(q.dimension)}, but {name} is {why}, of dimension {readable(want)}",
                element, key))
    if not faults:
        faults += _expression_faults(problem, roles, known, words, by_name)
    return faults


def variable_unit(problem, name):
    """The SI unit a variable is printed in (its domain's: ``"m/s"``, ``"rad/s"``,
    ``"N m"``), or ``""`` for a name that is no variable of the problem."""
    for el in problem.elements:
        if isinstance(el, TwoPort):
            for k, d in enumerate(el.domains or (), start=1):
                if d is not None and name in el.port_variables(k):
                    return d.through_unit if name == el.port_variables(k)[0] else d.across_unit
            continue
        d = el.domain
        if name == el.through or (isinstance(el, Source) and name == el.name
                                  and el.role == Role.THROUGH_SOURCE):
            return d.through_unit
        if name == el.across or (isinstance(el, Source) and name == el.name):
            return d.across_unit
        if d.displacement and name == f"{d.displacement}_{el.name}":
            return d.displacement_unit
    return ""


def given_values(problem):
    """The values the problem gives, for the JSON result: ``[{"name", "what",
    "value" (SI, exact), "unit" (SI, readable; "" when its dimension is not
    known), "typed" (as the author typed it with a unit, or None)}]``."""
    dims = symbol_dimensions(problem)
    rows = []
    for name in problem.parameter_order:
        if name not in problem.values:
            continue
        q = problem.units.get((None, f"parameters.{name}"))
        d = dims.symbols.get(problem.symbols.get(name))
        rows.append({"name": name, "what": "parameter", "value": sympy.sstr(problem.values[name]),
                     "unit": "" if d is None else readable(d), "typed": q.text if q else None})
    for var, val in problem.initial.items():
        q = problem.units.get((None, f"initial.{var}"))
        rows.append({"name": var, "what": "initial", "value": sympy.sstr(val),
                     "unit": variable_unit(problem, var), "typed": q.text if q else None})
    return rows
