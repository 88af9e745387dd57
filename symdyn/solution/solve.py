"""The solution stage: 0+ conditions, responses, key figures.

:func:`solve` analyses a problem, solves every requested output for
t > 0 and verifies each response (:mod:`symdyn.solution.verify`) before returning
it: a response that fails a check raises
:class:`~symdyn.errors.VerificationError` and is never printed.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import sympy

from .timebound import time_bound
from ..lazyimport import lazy
from ..derivation.analysis import analyze
from ..derivation.operators import s_degree
from ..derivation.methods.impedance import node_route, node_system
from ..derivation.methods.reduce import reduce_problem
from ..errors import LimitError, RouteError, SolveError, UnknownOutputError
from ..model.elements import t
from .response import (NUMERIC_DIGITS, NoClosedForm, char_roots, derivative_values,
                       solve_linear_ode, value_at_zero)
from .initial import impulsive_from_states
from .initial import as_array, initial_values, numeric_system
from .prestate import PreState, prestate
from .keyfigures import key_figures
from .records import Check, Jump, KeyFigures, TransferFunction
from .dsolve_route import DSOLVE_SECONDS, DsolveOutcome, compare_routes
from .numresponse import NumericResponse
from .steps import solution_steps
from .verify import probe_values, verify_output

np = lazy("numpy")

__all__ = ["Solution", "OutputSolution", "solve", "METHODS"]

#: The routes to a response: the textbook's (undetermined coefficients, the
#: constants from the 0+ values) or sympy's dsolve (checked against it);
#: "impedance", the textbook's with the input-output equations derived by
#: impedances by inspection (node equations, Cramer's rule) on the sheet; and
#: "energy", the energy method (Lagrange's equations to each ODE, checked
#: against the graph route's; the response is the textbook route's).
METHODS = ("textbook", "dsolve", "impedance", "energy")

#: Symbolic responses are attempted up to this order.
MAX_SYMBOLIC_ORDER = 4


@dataclass
class OutputSolution:
    """One output solved: the ODE used, 0+ values, the response, its checks.

    Built by the solution stage and complete when :func:`solve` returns.
    """

    name: str
    analysis: object                          # the OutputAnalysis
    ode_lhs: list = field(default_factory=list)   # coefficients used (values substituted)
    ode_rhs: dict = field(default_factory=dict)
    full_order: bool = False                  # the uncancelled ODE (energy stored at 0-)
    initial: list = field(default_factory=list)   # y^(k)(0+), k = 0..n-1
    initial_before: list = field(default_factory=list)  # y^(k)(0-), k = 0..n-1
    jumps: list = field(default_factory=list)     # Jump records
    forcing: sympy.Expr | None = None
    solution: object | None = None            # OdeSolution with numbers
    symbolic: object | None = None            # OdeSolution with symbols
    response: sympy.Expr | None = None
    response_symbolic: sympy.Expr | None = None
    impulsive: sympy.Expr | None = None       # the distribution part at t = 0 (numbers)
    impulsive_symbolic: sympy.Expr | None = None   # the same in the symbols
    figures: KeyFigures | None = None
    checks: list = field(default_factory=list)    # Check records
    note: str | None = None
    transfer: list = field(default_factory=list)  # TransferFunction records
    values_given: bool = False                # every value the numeric response needs
    steps: object | None = None               # SolutionSteps: the working, for the sheet
    dsolve: object | None = None              # DsolveOutcome (method="dsolve")

    @property
    def ode(self):
        return self.analysis.ode


@dataclass(frozen=True)
class _Solved:
    """What solving one output's ODE gives (with numbers or with symbols)."""

    lhs: list
    rhs: dict
    full: bool
    initial: list
    before: list
    jumps: list
    forcing: sympy.Expr
    solution: object
    impulsive: sympy.Expr


@dataclass
class Solution:
    """A solved problem."""

    problem: object
    analysis: object
    outputs: dict
    prestate: PreState
    #: the route that derived the input-output equations on the sheet, beside the
    #: linear graph's (checked against it): a Reduction (equivalent elements
    #: reduced first) or, with method="impedance", {output: NodeRoute}
    reduction: object = None
    impedance: dict | None = None
    method: str = "textbook"
    energy: object = None          # the EnergyRoute (method="energy")

    @property
    def order(self):
        return self.analysis.order

    @property
    def state_variables(self):
        return self.analysis.state_variables

    @property
    def state_space(self):
        return self.analysis.state_space

    def output(self, name):
        """The :class:`OutputSolution` of one solved output.

        Raises
        ------
        UnknownOutputError
            naming the outputs that were solved.
        """
        try:
            return self.outputs[name]
        except KeyError:
            raise UnknownOutputError(
                f"{name!r} was not solved; the solved outputs are "
                f"{', '.join(self.outputs) or 'none'}", file=self.problem.file) from None


def _forcing(rhs, ns):
    g = sympy.Integer(0)
    for k, name in enumerate(ns.inputs):
        for j, c in enumerate(rhs.get(name, [])):
            if c != 0:
                g += c * sympy.diff(ns.u[k], t, j)
    return sympy.expand(g)


def _ode_used(out, subs, full):
    ode = out.ode
    if subs and all(g in subs for g in ode.system.gens[1:]):
        lhs, rhs = ode.numeric(subs, full)
    else:
        lhs, rhs = ode.full() if full else (ode.lhs, ode.rhs)
        lhs = [sympy.expand(c.xreplace(subs)) for c in lhs]
        rhs = {u: [sympy.expand(c.xreplace(subs)) for c in cs] for u, cs in rhs.items()}
    if full or subs:
        # a constant common factor is no mode: divide it out (with numbers,
        # the integer content, so that 12500 s^5 + 300000 s^4 reads s^5 + 24 s^4)
        g = sympy.gcd_list([c for c in lhs + [x for cs in rhs.values() for x in cs] if c != 0])
        top = next((c for c in reversed(lhs) if c != 0), 1)
        if g != 0 and not g.has(t):
            if top.could_extract_minus_sign():
                g = -g
            lhs = [sympy.cancel(c / g) for c in lhs]
            rhs = {u: [sympy.cancel(c / g) for c in cs] for u, cs in rhs.items()}
    return lhs, rhs


def _solve_one(analysis, ps, out, subs, symbolic):
    problem = analysis.problem
    # with energy stored at 0-, every mode may appear: the ODE before
    # cancellation (when cancelling removed a factor in s)
    stored = any(v != 0 for v in ps.values.values()) or \
        any(v != 0 for v in ps.inputs_before.values())
    full = stored and s_degree(out.ode.full_lhs_poly) > out.ode.order
    lhs, rhs = _ode_used(out, subs, full)
    ns = numeric_system(analysis, ps, out, subs)
    order = len(lhs) - 1
    while order > 0 and lhs[order] == 0:
        order -= 1
    y0, jumps, _ = initial_values(ns, order)
    if order == 0:
        y0 = []
    before = sympy.Integer(0)
    if ns.states:
        before += (ns.C * ns.x0)[0]
    before += sum((ns.D[0, k] * ns.u_before[k] for k in range(len(ns.inputs))),
                  sympy.Integer(0))
    if any(not _finite(v) for v in y0):
        raise NoClosedForm("the input (or a derivative of it the initial values need) is "
                           "unbounded at t = 0+")
    g = _forcing(rhs, ns)
    sol = solve_linear_ode(lhs[:order + 1], g, y0, symbolic=symbolic,
                           hint=problem.substitutions if symbolic else None,
                           estimates=None if symbolic else _root_estimates(ns, order))
    after = value_at_zero(sol)
    if sympy.expand(after - before) != 0:
        jumps = jumps + [Jump(variable=out.name, before=sympy.expand(before), after=after,
                              cause="output")]
    return _Solved(lhs=lhs, rhs=rhs, full=full, initial=y0,
                   before=_values_before(ns, sympy.expand(before), order), jumps=jumps,
                   forcing=g, solution=sol, impulsive=impulsive_from_states(ns))


def _root_estimates(ns, order):
    """The eigenvalues of the numeric state matrix (the characteristic roots
    are among them), as estimates for a high order; None when not numeric."""
    if order <= 8 or not ns.states:
        return None
    try:
        A = as_array(ns.A, 17, np)
    except (TypeError, ValueError):
        return None
    if not np.all(np.isfinite(A)):
        return None
    # a real matrix by the real eigensolver (its pairs exact conjugates; the
    # complex one took 20 times as long at 128 states)
    return list(np.linalg.eigvals(A.real if not A.imag.any() else A))


def _values_before(ns, y, order):
    """``[y(0-), y'(0-), ...]`` (``order`` of them): the inputs are constant
    before t = 0, so ``y^(k)(0-) = C A^(k-1) (A x + B u)`` for k >= 1."""
    out = [y][:order]
    if not ns.states or order < 2:
        return out + [sympy.Integer(0)] * (order - len(out))
    u = sympy.Matrix(len(ns.u_before), 1, list(ns.u_before))
    rate = ns.A * ns.x0 + (ns.B * u if ns.u_before else sympy.zeros(len(ns.states), 1))
    for _ in range(1, order):
        out.append(sympy.expand((ns.C * rate)[0]))
        rate = ns.A * rate
    return out


def _finite(v):
    return not isinstance(v, sympy.Basic) or not v.has(sympy.zoo, sympy.nan, sympy.oo, -sympy.oo)


def _probe_symbolic(analysis, ps, out, res):
    """A symbolic-only response, checked like a numeric one: every parameter
    given a generic value, solved with numbers by the independent numeric
    route (state equations, numeric roots) and compared at several times.
    Returns the :class:`Check`, None when it failed (the response is then
    dropped), or ``False`` when the numeric route could not be taken."""
    syms = set()
    for g in out.ode.system.gens[1:]:
        syms.add(g)
    syms |= {s_ for s_ in res.response_symbolic.free_symbols if s_ != t}
    for src in analysis.problem.sources:
        syms |= src.input.smooth_part().free_symbols - {t}
    probe = probe_values(sorted(syms, key=str))
    try:
        sol = _solve_one(analysis, ps, out, probe, False).solution
    except SolveError:
        return False
    y_sym = res.response_symbolic.xreplace(probe)
    worst = 0.0
    times = (0.3, 0.9, 1.7, 3.1)
    nums = derivative_values(sol.response, 0, times, 20)
    try:
        syms = derivative_values(y_sym, 0, times, 20)
    except (TypeError, ValueError, ZeroDivisionError, SolveError):
        syms = [[complex("nan")]] * len(times)
    for (a,), (b,) in zip(syms, nums):
        worst = max(worst, abs(a - b) / max(abs(b), 1e-12))
    if not worst < 1e-8:
        return None
    return Check(name="symbolic_response_generic_values", passed=True, value=float(worst),
                 tolerance=1e-8, detail="(against the numeric route at generic parameter values)")


def _transfer(out, subs, poles=None):
    """The transfer function of the output for each input, with its poles
    and zeros (numbers when every parameter has a value)."""
    ode = out.ode
    items = []
    for u, rhs in ode.rhs_poly.items():
        found = {}
        if subs is not None and rhs:
            lhs_n, rhs_n = ode.numeric(subs)
            found = {"poles": poles or char_roots(lhs_n), "zeros": char_roots(rhs_n[u])}
        items.append(TransferFunction(input=u, ode=ode, displacement=out.displacement,
                                      **found))
    return items


def _take(res, done):
    """Copy what solving the ODE gave onto the output's record (the solution
    itself goes to ``solution`` or ``symbolic`` by the caller)."""
    res.ode_lhs, res.ode_rhs, res.full_order = done.lhs, done.rhs, done.full
    res.initial, res.jumps, res.forcing = done.initial, done.jumps, done.forcing
    res.initial_before = done.before


def _drop_symbolic(res, why):
    res.symbolic = res.response_symbolic = res.impulsive_symbolic = None
    res.note = why


def _reason(exc):
    text = getattr(exc, "message", None) or str(exc) or type(exc).__name__
    return text if len(text) <= 120 else text[:117] + "..."


def _has_values(problem, exprs):
    names = set(problem.values)
    for e in exprs:
        for s in e.free_symbols:
            if s != t and s.name not in names:
                return False
    return True


def _dsolve_route(res, seconds):
    """Solve the output's ODE with sympy's dsolve (method="dsolve"): when it
    agrees with the textbook route, its response replaces that one (and is
    verified like it) and a ``dsolve`` :class:`Check` is returned."""
    if res.solution is None or isinstance(res.response, NumericResponse):
        why = "every parameter's value" if res.solution is None else \
            "an input whose response has a closed form"
        res.dsolve = DsolveOutcome("skipped", f"{res.name}: the dsolve route needs {why}; "
                                   "the textbook route's response is given")
        return None
    n = len(res.ode_lhs) - 1
    while n > 0 and res.ode_lhs[n] == 0:
        n -= 1
    res.dsolve = out = compare_routes(res.name, res.ode_lhs[:n + 1], res.forcing,
                                      res.initial[:n], res.response, seconds)
    if out.status != "agreed":
        return None
    res.response = out.response
    return Check(name="dsolve", passed=True, value=float(out.error), tolerance=1e-12,
                 detail="(sympy's dsolve with the 0+ values as ics, against the textbook "
                        "route)")


#: The time the response in the symbols may take (seconds; the examples take
#: well under one): past it the response is given in numbers only.
SYMBOLIC_SECONDS = 30.0


class _SymbolicTimeout(BaseException):
    """The response in the symbols took longer than :data:`SYMBOLIC_SECONDS`."""

    def __init__(self, seconds):
        super().__init__(f"its simplification took longer than {seconds:g} s")


def solve(problem, outputs=None, *, verify=True, symbolic=True, method=None,
          dsolve_seconds=DSOLVE_SECONDS, reduce=None):
    """Analyse ``problem`` and solve each output for t > 0, verified.

    Returns a :class:`Solution`; ``response`` is None for an output whose
    parameters lack values, ``response_symbolic`` None where no closed
    form was found. With ``method="dsolve"`` each response with numbers is
    also found by sympy's ``dsolve`` (within ``dsolve_seconds``) and, where
    it agrees with the textbook route, given as the response; elsewhere the
    output's ``dsolve`` outcome says in one line why not. With
    ``method="impedance"`` each output's input-output equation is also
    derived by impedances by inspection (:mod:`symdyn.derivation.methods.impedance`),
    and with ``reduce`` (default: the problem's ``[solve] reduce``) from the
    system with like elements in series and in parallel reduced first
    (:mod:`symdyn.derivation.methods.reduce`); with ``method="energy"`` the ODEs are
    derived again by the energy method (``Solution.energy``, an
    :class:`~symdyn.derivation.methods.energy.EnergyRoute`). ``method`` None is the
    problem's ``[solve] method`` ("textbook" unless it says); every route is
    checked against the linear graph's, and a route that does not apply raises
    :class:`~symdyn.errors.RouteError`.
    """
    method = problem.method if method is None else method
    if method not in METHODS:
        raise ValueError(f"unknown method {method!r}: the methods are {', '.join(METHODS)}")
    reduce = problem.reduce if reduce is None else reduce
    analysis = analyze(problem, outputs)
    reduction, impedance = _routes(problem, analysis, method, reduce)
    route = _energy(problem, analysis) if method == "energy" else None
    ps = prestate(analysis)
    subs = problem.substitutions
    results = {}
    checked_before = None
    for name, out in analysis.outputs.items():
        res = OutputSolution(name=name, analysis=out)
        exprs = list(out.ode.system.gens[1:])
        for src in problem.sources:
            exprs.append(src.input.smooth_part())
            exprs.append(src.input.impulse_area())
        exprs += list(problem.initial.values())
        numeric_ok = res.values_given = _has_values(problem, exprs)
        if numeric_ok:
            try:
                done = _solve_one(analysis, ps, out, subs, False)
            except NoClosedForm as exc:
                # an input the response cannot be given for (unbounded): the
                # ODE and the state equations stand, the response is not given
                res.note = f"no response for t > 0: {exc.message}"
                numeric_ok = False
            else:
                _take(res, done)
                res.solution = done.solution
                res.response = done.solution.response
                res.impulsive = done.impulsive
        if ps.values_only and res.note is None:
            res.note = ("no response in the symbols (the values in [initial] hold together "
                        "only with the given values of the parameters)")
        if symbolic and out.ode.order <= MAX_SYMBOLIC_ORDER and not ps.values_only:
            try:
                # bounded: simplifying constants in several symbols can take
                # sympy minutes (the response is then in numbers only)
                with time_bound(SYMBOLIC_SECONDS, _SymbolicTimeout,
                                "the response in the symbols"):
                    done = _solve_one(analysis, ps, out, {}, True)
            except (_SymbolicTimeout, LimitError) as exc:
                if getattr(exc, "budget", "memory") != "memory":
                    raise                   # past the memory bound: in numbers only
                why = getattr(exc, "message", exc)
                if not numeric_ok and res.note is None:
                    res.note = f"no closed form in the symbols: {why}"
                elif res.note is None:
                    res.note = f"no response in the symbols ({why})"
            except NoClosedForm as exc:
                if not numeric_ok and res.note is None:
                    res.note = f"no closed form in the symbols: {exc.message}"
            except (SolveError, NotImplementedError, ValueError, TypeError) as exc:
                # sympy could not give the roots or constants in the symbols:
                # the response is given in numbers only, and the sheet says why
                if res.note is None:
                    res.note = f"no response in the symbols ({_reason(exc)})"
            else:
                res.symbolic = done.solution
                res.response_symbolic = done.solution.response
                res.impulsive_symbolic = done.impulsive
                if not numeric_ok:
                    _take(res, done)
                    res.ode_lhs, res.ode_rhs = list(out.ode.lhs), dict(out.ode.rhs)
        same = res.solution is not None and not res.full_order and \
            len(res.ode_lhs) - 1 == out.ode.order
        res.transfer = _transfer(out, subs if numeric_ok else None,
                                 res.solution.roots if same else None)
        agreed = _dsolve_route(res, dsolve_seconds) if method == "dsolve" else None
        if numeric_ok and res.solution is not None:
            res.figures = key_figures(res, problem.t_end)
        if verify:
            res.checks, agrees = verify_output(analysis, ps, res, subs, numeric_ok,
                                               checked_before)
            checked_before = res.checks[0]         # the state at 0- is the problem's
            if not agrees:
                _drop_symbolic(res, "the symbolic response did not agree with the numeric "
                                    "one and was dropped")
            elif not numeric_ok and res.response_symbolic is not None:
                probe = _probe_symbolic(analysis, ps, out, res)
                if probe is None:
                    _drop_symbolic(res, "the symbolic response failed its check at generic "
                                        "values and was dropped")
                elif probe:
                    res.checks.append(probe)
        if agreed is not None:
            res.checks.append(agreed)
        if numeric_ok:
            res.steps = solution_steps(res, problem, analysis.state_space.states)
        results[name] = res
    return Solution(problem, analysis, results, ps, reduction=reduction, impedance=impedance,
                    method=method, energy=route)


def _routes(problem, analysis, method, reduce):
    """The Reduction and the impedance routes asked for (before any solving:
    a route that does not apply stops the run at once)."""
    if reduce and method in ("impedance", "energy"):
        raise RouteError(f"--reduce and --method {method} are two routes to the equations: "
                         "ask for one", file=problem.file)
    reduction = impedance = None
    if reduce:
        reduction = reduce_problem(problem, analysis)
    if method == "impedance":
        system = node_system(analysis)
        impedance = {name: node_route(analysis, name, system) for name in analysis.outputs}
    return reduction, impedance


def _energy(problem, analysis):
    """The energy method's route, each output's ODE checked against the graph
    route's (a :class:`~symdyn.errors.VerificationError` where they differ)."""
    from ..derivation.methods.energy import energy_route
    from ..derivation.methods.lagrange import mechanics_check, output_odes
    route = energy_route(problem, analysis.graph)
    route.mechanics = mechanics_check(route)
    output_odes(route, analysis)
    return route


__all__ += ["MAX_SYMBOLIC_ORDER", "NUMERIC_DIGITS"]
