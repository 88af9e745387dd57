"""Checking a student's energy expressions (``symdyn check --energy "T = ...; V = ...; D = ..."``).

The answer gives the kinetic energy ``T``, the potential energy ``V`` and the
Rayleigh dissipation function ``D`` (any of them: a partial answer checks what
it gives), each in the problem's parameters and either the element variables
(``v_M1``, ``x_K2``, ``Omega_J``, ``i_L``) or the node coordinates of the energy
method (``x_1``, ``x_2``, their rates ``x_1'``). Each is read by the safe parser
and put into the coordinates of :mod:`symdyn.derivation.methods.energy`; a wrong one is
taken apart term by term, and the finding names the element whose energy is
missing, has the wrong coefficient or the wrong form, or stands in the wrong
function (a spring's energy in ``T``).

>>> from symdyn.model.problem import problem_from_dict
>>> p = problem_from_dict({"element": [
...     {"kind": "force_source", "name": "F", "nodes": ["g", "1"], "input": "step"},
...     {"kind": "mass", "name": "M", "nodes": ["1"]},
...     {"kind": "spring", "name": "k", "nodes": ["1", "g"]}]})
>>> check_energy(p, "T = 1/2*M*v_M^2; V = 1/2*k*x_1^2").text()
'correct'
>>> print(check_energy(p, "T = M*x_1'^2").findings[0].message)
T has the mass M's kinetic energy with the wrong coefficient: M*x_1'**2 instead of M*x_1'**2/2.
"""

from __future__ import annotations

import itertools
import re

import sympy

from ..derivation.methods.energy import energy_route
from ..derivation.graph import build_graph
from ..derivation.methods.lagrange import in_coordinates, variable_expression
from ..errors import ExpressionError
from ..model.domains import KINDS
from ..model.elements import output_names, t
from ..parsing.expressions import parse_ode
from .verdict import Finding, Verdict, read_answer, same_function

__all__ = ["check_energy", "read_energies", "PARTS"]

#: The functions an answer may give, in words.
PARTS = {"T": "the kinetic energy", "V": "the potential energy",
         "D": "the dissipation function"}
#: The longest answer read.
MAX_ANSWER = 4000


def read_energies(text):
    """``{"T": text, ...}`` from ``"T = ...; V = ...; D = ..."`` (``;`` or new lines).

    Raises
    ------
    ExpressionError
        for a part that is not ``T = ...``, ``V = ...`` or ``D = ...``, a part given
        twice, or no part at all.
    """
    if len(text) > MAX_ANSWER:
        raise ExpressionError(f"the energies: the answer is longer than {MAX_ANSWER} characters")
    parts = {}
    for piece in re.split(r"[;\n]", text):
        piece = piece.strip()
        if not piece:
            continue
        m = re.fullmatch(r"([A-Za-z]\w*)\s*=(.*)", piece, flags=re.S)
        if not m or m.group(1) not in PARTS:
            raise ExpressionError(f"the energies: {piece[:40]!r} is not 'T = ...', 'V = ...' or "
                                  "'D = ...' (separate them with ';')")
        name, body = m.group(1), m.group(2).strip()
        if name in parts:
            raise ExpressionError(f"the energies: {name} is given twice")
        if not body:
            raise ExpressionError(f"the energies: {name} = has no expression")
        parts[name] = body
    if not parts:
        raise ExpressionError("the energies: give at least one of 'T = ...', 'V = ...', "
                              "'D = ...'")
    return parts


def _plain(expr):
    """An expression in the coordinates as text a student reads (``x_1'`` for a rate)."""
    reps = {}
    for d in expr.atoms(sympy.Derivative):
        k = sum(c for _, c in d.variable_count)
        reps[d] = sympy.Symbol(d.expr.func.__name__ + "'" * k)
    e = expr.xreplace(reps)
    e = e.xreplace({f: sympy.Symbol(f.func.__name__)
                    for f in e.atoms(sympy.core.function.AppliedUndef)})
    return sympy.sstr(sympy.factor(e))


def _who(problem, name):
    el = problem.element(name)
    return f"the {KINDS[el.kind].word} {name}"


class _Reader:
    """Reads a student's expression into the route's coordinates."""

    def __init__(self, problem, route):
        self.problem = problem
        self.route = route
        self.coords = {sym.func.__name__: sym for sym in route.node_of.values()}
        names = [n for n in output_names(problem.elements) if n not in self.coords]
        self.variables = names
        self.inputs = [s.name for s in problem.sources]
        self.functions = list(dict.fromkeys([*self.coords, *names, *self.inputs]))

    def read(self, name, text):
        expr, unknown = read_answer(lambda extra: parse_ode(
            text, self.problem.symbols, self.functions + extra, where=f"the energies ({name})"))
        if unknown:
            listing = (f"the coordinates {', '.join(self.coords)} (and their rates, "
                       f"{next(iter(self.coords), 'x_1')}'), the element variables, the "
                       f"parameters {', '.join(self.problem.symbols) or '(none)'}")
            raise ExpressionError(f"the energies ({name}): {unknown[0]!r} is not a name in this "
                                  f"problem; the names you can use: {listing}")
        reps = {}
        for f in expr.atoms(sympy.core.function.AppliedUndef):
            n = f.func.__name__
            if n in self.coords:
                reps[f] = self.coords[n]
            elif n in self.inputs:
                reps[f] = self.route.inputs[n]
            else:
                e = variable_expression(self.route, n)
                if e is None:
                    raise ExpressionError(f"the energies ({name}): {n} cannot be written in "
                                          "the energy method's coordinates")
                reps[f] = e
        expr = expr.subs(reps).doit() if reps else expr
        return in_coordinates(self.route, expr)


def _own(problem, name):
    """The parameters of element ``name``'s own value (``{J2}``)."""
    value = getattr(problem.element(name), "value", None)
    return value.free_symbols if isinstance(value, sympy.Basic) else set()


def _equal(a, b, subs):
    if sympy.expand(a - b) == 0:
        return True
    return bool(subs) and same_function(sympy.expand(a.xreplace(subs)),
                                        sympy.expand(b.xreplace(subs)))


def _ratio(given, term):
    """``given / term`` when it is free of the coordinates (and nonzero), else None."""
    r = sympy.cancel(given / term)
    if r == 0 or r.has(t) or r.atoms(sympy.core.function.AppliedUndef):
        return None
    return r


def _part_findings(problem, route, part, given, subs):
    """The findings of one of T, V, D (none when it is right)."""
    terms = [(e.element, e.coordinates) for e in route.energies if e.store == part]
    right = sympy.Add(*[c for _, c in terms])
    what = PARTS[part]
    if _equal(given, right, subs):
        return []
    word = {e.element: e.word for e in route.energies}
    for name, term in terms:                         # one element's term left out
        if _equal(given, right - term, subs):
            return [Finding("missing_term", f"{_who(problem, name)}'s {word[name]} "
                            f"{_plain(term)} is missing from {part}.", term=name,
                            expected=_plain(term), hint=f"{part} misses an element's energy.")]
    wrong = []
    for name, term in terms:                         # one element's term wrong
        mine = sympy.expand(given - (right - term))
        r = _ratio(mine, term) or (_ratio(mine.xreplace(subs), term.xreplace(subs))
                                   if subs else None)
        if r is not None:
            wrong.append((name, term, mine))
    if wrong:
        # with one coordinate every term has the same form: the wrong element is
        # the one whose own parameter the difference holds (J2 without the gear's
        # ratio squared: J2 (1 - n1^2/n2^2) theta_1'^2 / 2 names J2, not J1)
        extra = sympy.expand(given - right).free_symbols
        owned = [w for w in wrong if _own(problem, w[0]) & extra]
        name, term, mine = owned[0] if len(owned) == 1 else wrong[0]
        return [Finding("coefficient", f"{part} has {_who(problem, name)}'s {word[name]} "
                        f"with the wrong coefficient: {_plain(mine)} instead of "
                        f"{_plain(term)}.", term=name, expected=_plain(term),
                        given=_plain(mine),
                        hint=f"The coefficient of {name}'s energy in {part} is wrong.")]
    extra = sympy.expand(given - right)
    for e in route.energies:                         # another function's term put here
        if e.store != part and _equal(extra, e.coordinates, subs):
            return [Finding("extra_term", f"{part} holds {_who(problem, e.element)}'s "
                            f"{e.word} {_plain(e.coordinates)}, which belongs in {e.store} "
                            f"({PARTS[e.store]}).", term=e.element,
                            hint=f"{part} holds an energy that belongs elsewhere.")]
    for size in range(2, min(3, len(terms)) + 1):    # several elements' terms left out
        for left in itertools.combinations(terms, size):
            if _equal(given, right - sympy.Add(*[c for _, c in left]), subs):
                return [Finding("missing_term", f"{_who(problem, name)}'s {word[name]} "
                                f"{_plain(term)} is missing from {part}.", term=name,
                                expected=_plain(term),
                                hint=f"{part} misses an element's energy.")
                        for name, term in left]
    touched = []
    for name, term in terms:                         # one element's term of the wrong form
        mine = sympy.expand(given - (right - term))
        own = term.atoms(sympy.core.function.AppliedUndef)
        if mine != 0 and mine.atoms(sympy.core.function.AppliedUndef) == own:
            touched.append((name, term, mine))
    if len(touched) == 1:
        name, term, mine = touched[0]
        return [Finding("energy_term", f"{_who(problem, name)}'s {word[name]} in {part} is "
                        f"wrong: it is {_plain(term)}, yours gives {_plain(mine)}.",
                        term=name, expected=_plain(term), given=_plain(mine),
                        hint=f"{name}'s energy in {part} is wrong.")]
    return [Finding("energy_term", f"{part} is not {what} of this system: it is {_plain(right)}, "
                    f"yours differs from it by {_plain(extra)}.", term=part,
                    expected=_plain(right), given=_plain(given),
                    hint=f"{part} is wrong.")]


def check_energy(problem, text):
    """Check a student's ``T``, ``V`` and ``D`` (any of them) against the energy method.

    Returns
    -------
    Verdict
        ``checked="energy"``; one finding per wrong function, naming the element.

    Raises
    ------
    ExpressionError
        for an answer that cannot be read.
    RouteError
        for a problem the energy method does not apply to (a thermal network,
        dry friction).
    """
    parts = read_energies(text)
    route = energy_route(problem, build_graph(problem))
    reader = _Reader(problem, route)
    subs = problem.substitutions
    findings = []
    for part, body in parts.items():
        given = reader.read(part, body)
        for f in _part_findings(problem, route, part, given, subs):
            findings.append(Finding(f.kind, f.message[0].upper() + f.message[1:], f.term,
                                    f.expected, f.given, f.hint))
    return Verdict(None, "energy", findings)
