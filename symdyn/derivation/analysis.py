"""The analysis stage: graph, equations, elimination and state equations.

:func:`analyze` runs the stages in order and returns plain data that the
solution stage and the sheet read.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import sympy

from ..model.elements import Passive, TwoPort, t
from .equations import LinearForm, build_equations
from .determinant import Budget, sparse_det
from .dimcheck import assert_dimensions
from .equivalents import equivalent_elements
from ..errors import LimitError, ProblemError
from .graph import build_graph
from .ode import derive_ode
from .operators import operator_system
from .statespace import state_space

__all__ = ["Analysis", "OutputAnalysis", "Elimination", "Substitution", "analyze", "output_form"]


@dataclass(frozen=True)
class Substitution:
    """One primary-variable equation: an element's law with the continuity
    and compatibility equations (numbered ``uses``) substituted."""

    element: str
    eq: sympy.Eq
    uses: tuple = ()


@dataclass(frozen=True)
class Elimination:
    """The steps of the elimination, as records (the sheet formats them):
    the tree and its primary variables, the substituted equations, and the
    unknowns and inputs of the operator system."""

    tree: tuple
    links: tuple
    primaries: tuple
    substituted: tuple
    unknowns: tuple
    inputs: tuple


@dataclass
class OutputAnalysis:
    """One requested output: its linear form, ODE and output equation."""

    name: str
    form: LinearForm
    displacement: bool
    ode: object
    output_equation: object
    of_element: str | None = None


@dataclass
class Analysis:
    """Everything derived before solving.

    ``system`` is the operator system in the parameters' symbols (the
    sheet's operator matrix, the state equations). ``numeric_elimination``
    is None, or the reason the ODEs were derived with the parameters'
    values put in first (each ODE's ``system`` is then the operator system
    in ``s`` alone): the symbolic elimination would have passed its budget.
    """

    problem: object
    graph: object
    equations: object
    system: object
    state_space: object
    outputs: dict
    numeric_elimination: str | None = None
    default_outputs: bool = False      # no outputs asked for: the state variables

    @cached_property
    def equivalents(self):
        """Like elements in series or in parallel, with their equivalent value."""
        return equivalent_elements(self.problem)

    @cached_property
    def steps(self):
        """The :class:`Elimination` (made when a sheet asks for it)."""
        return elimination_steps(self.graph, self.equations, self.system, self.problem)

    @property
    def order(self):
        return self.graph.order

    @property
    def state_variables(self):
        return self.graph.state_variables

    def output(self, name):
        return self.outputs[name]


def output_form(lg, se, name):
    """``(form, displacement, element)`` of an output variable name."""
    for b in lg.branches:
        d = b.domain.displacement
        if d and name == f"{d}_{b.element.name}" and not isinstance(b.element, TwoPort):
            return se.drop[b.name].scaled(b.sign), True, b.element.name
    for b in lg.branches:
        if name in (b.through, b.across):
            return se.variable_form(lg, name), False, b.element.name
    raise KeyError(name)


def analyze(problem, outputs=None):
    """Derive the equations, ODEs and state equations of a problem.

    Parameters
    ----------
    problem : Problem
    outputs : list of str, optional
        The outputs (default: the problem's ``[solve] outputs``).
    """
    lg = build_graph(problem)
    se = build_equations(lg, problem)
    system = operator_system(lg, se, problem)
    ss = state_space(system, lg, problem)
    names = list(outputs if outputs is not None else problem.outputs)
    default = not names and outputs is None
    if default:
        names = list(lg.state_variables)
    forms = {}
    for name in names:
        try:
            forms[name] = output_form(lg, se, name)
        except KeyError:
            raise ProblemError(f"the output {name!r} names nothing in the problem",
                               file=problem.file, key="solve.outputs") from None
    numeric = None
    values = _exact_values(problem, system)
    try:
        # with numbers for every parameter, a symbolic ODE too long for a
        # sheet is not worth its memory: the values go in first instead
        odes = _eliminate(system, forms, Budget() if values is None else
                          Budget(terms=MAX_SHOWN_TERMS, total=MAX_SHOWN_TERMS * 4))
    except LimitError as exc:
        if values is None or getattr(exc, "budget", None) != "terms":
            raise
        numeric = (f"the symbolic ODE would have more than {MAX_SHOWN_TERMS:,} terms in one "
                   "determinant")
        odes = _eliminate(operator_system(lg, se, problem, s=system.s, values=values), forms,
                          Budget(terms=MAX_NUMERIC_TERMS, total=MAX_NUMERIC_TERMS * 4))
    outs = {}
    for name, (form, disp, elname) in forms.items():
        ode = odes[name]
        oeq = ss.output(name, form)
        if disp and not any(ode.rhs_poly.values()) and _is_state_derivative(ss, oeq):
            # x = w.x + const: the integrator the displacement adds is no mode
            s = ode.system.ring.gens[0]
            if ode.lhs_poly and ode.lhs_poly.rem(s) == 0:
                ode = ode.without_integrator()
        outs[name] = OutputAnalysis(name, form, disp, ode, oeq, elname)
    return assert_dimensions(Analysis(problem, lg, se, system, ss, outs, numeric, default))


#: The symbolic elimination of a problem with numbers for every parameter
#: gives way to the numeric one past this many terms in a determinant: its
#: ODE is too long for a sheet (past 20,000 terms, an ODE of order under 50
#: has a coefficient of more than the 400 terms a page can set), and a
#: numeric chain of 8 masses (43,691 terms) spent half its time on them.
MAX_SHOWN_TERMS = 20_000
#: The numeric elimination's polynomials are in s alone: their terms are few,
#: but a hostile topology could still grow the partial sums.
MAX_NUMERIC_TERMS = 200_000


def _eliminate(system, forms, budget):
    """Every output's ODE, ``det M`` computed once for them all."""
    den = sparse_det(system.M, len(system.unknowns), system.ring, budget) if forms else None
    return {name: derive_ode(system, form, name, displacement=disp, budget=budget,
                             denominator=den)
            for name, (form, disp, _) in forms.items()}


def _exact_values(problem, system):
    """``{parameter: Rational}`` when every parameter of the operator system
    has a numeric value (a number that is no rational, such as ``pi`` or
    ``sqrt(2)``, as the rational of its 30 significant digits), else None."""
    subs = problem.substitutions
    out = {}
    for g in system.gens[1:]:
        v = subs.get(g)
        if v is None or getattr(v, "free_symbols", True):
            return None
        out[g] = v if v.is_Rational else sympy.Rational(str(sympy.N(v, 30)))
    return out


def _is_state_derivative(ss, oeq):
    """True when y = C x + D u + F u' is d/dt (w x) for some row w."""
    n = ss.A.rows
    if n == 0:
        return False
    M = ss.A.row_join(ss.B).row_join(ss.E)
    target = oeq.C.row_join(oeq.D).row_join(oeq.F)
    w = sympy.symbols(f"w0:{n}")
    eqs = list(sympy.Matrix([w]) * M - target)
    return bool(sympy.linsolve(eqs, w))


def form_expression(form, functions, power=0):
    """The expression of a LinearForm in the functions of t, differentiated
    ``power`` times (termwise, as a textbook writes it)."""
    terms = []
    for (tag, name), c in form.items():
        f = functions.get(name) or sympy.Function(name)(t)
        terms.append(c * (sympy.Derivative(f, (t, power)) if power else f))
    return sympy.Add(*terms)


def _operator_times(coeff, form, functions, s):
    """coeff(s) * form with s^k read as the k-th derivative."""
    p = sympy.Poly(sympy.expand(coeff), s)
    out = sympy.Integer(0)
    for (k,), c in p.terms():
        out += c * form_expression(form, functions, k)
    return out


def elimination_steps(lg, se, system, problem):
    """Records of the elimination for the sheet (no text formatting here)."""
    s = system.s
    fns = dict(se.functions)
    for b in lg.branches:
        for v in (b.through, b.across):
            fns.setdefault(v, sympy.Function(v)(t))
    for src in problem.sources:
        fns[src.name] = sympy.Function(src.name)(t)
    # the primary-variable equations, written as the elemental law
    subst = []
    done = set()
    numbers = {(e.kind, e.label): e.number for e in se.equations}
    cont = {e.branch: e.number for e in se.by_kind("continuity")}
    comp = {e.branch: e.number for e in se.by_kind("compatibility")}
    tree = set(lg.tree)
    for b in lg.branches:
        el = b.element
        if isinstance(el, Passive):
            alpha, beta = el.operator_coefficients(s)
            lhs = _operator_times(alpha, se.through[b.name], fns, s)
            rhs = _operator_times(beta, se.drop[b.name], fns, s)
            uses = [numbers[("elemental", el.name)]]
            if b.name in tree:
                uses += [cont[b.name]]
            else:
                uses += [comp[b.name]]
            subst.append(Substitution(element=el.name, eq=sympy.Eq(lhs, rhs, evaluate=False),
                                      uses=tuple(uses)))
        elif isinstance(el, TwoPort) and el.name not in done:
            done.add(el.name)
            p1, p2 = lg.ports(el)
            f1 = form_expression(se.through[p1.name], fns)
            d1 = form_expression(se.drop[p1.name], fns)
            f2 = form_expression(se.through[p2.name], fns)
            d2 = form_expression(se.drop[p2.name], fns)
            for eq in el.equations(f1, d1, f2, d2):
                subst.append(Substitution(element=el.name, eq=eq))
    return Elimination(tree=tuple(lg.tree), links=tuple(lg.links),
                       primaries=tuple(se.primaries), substituted=tuple(subst),
                       unknowns=tuple(system.unknowns), inputs=tuple(system.inputs))
