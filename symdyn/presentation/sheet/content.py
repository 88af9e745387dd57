"""The sheet's content: plain data the templates lay out.

The context holds sympy objects, names and plain records, never LaTeX: the
templates print them through the filters of the one printer
(:data:`symdyn.presentation.text.latex.FILTERS`), and the words are the
templates' (Markdown and LaTeX share one body). What is decided here, from
the data the stages recorded, is what the sheet says: which case applies,
why a value jumps, why the right-hand side vanishes, which rows a table of
key figures has.
"""

from __future__ import annotations

import sympy

from ...model.domains import KINDS, is_ground
from ...model.elements import Passive, TwoPort
from ...derivation.operators import coefficients, term_counts
from ...solution.convolution import SPECIAL
from ...solution.initial import delta_terms
from ...solution.response import response_expr
from .elimination import route_context
from .energy import energy_context
from .routes import (equivalent_record as _equivalent, impedance_context, reduced_output,
                     reduction_context)
from .frequency import frequency_context, steady_overlay
from .heading import given_rows, heading, with_number
from .keyrows import figure_rows as _figure_rows, root_records as _roots
from ..figures.graph import graph_layout
from ..text.pagefit import MAX_SET_TERMS, TooLong
from ..text.printer import latex as _printed
from ..figures.sketch import sketch_data
from ..text.usertext import one_line

__all__ = ["sheet_context", "given_rows", "graph_context", "heading", "with_number"]


def _kind_word(el):
    if isinstance(el, TwoPort):
        return el.kind.replace("_", " ")
    return el.info.word


def graph_context(lg, problem):
    """The linear graph's part of a sheet: its layout, the branches' names
    (a two-port's port as ``{"element", "port"}``), their rows and the counts."""
    B, N, P = lg.counts()
    names = {b.name: _ref(lg, b.name) for b in lg.branches}
    names.update({el.name: el.name for el in problem.elements if el.is_two_port})
    return {"layout": graph_layout(lg), "names": names, "branches": _branch_rows(lg),
            "B": B, "N": N, "P": P}


def _ref(lg, name):
    """A branch by name, a two-port's port as ``{"element", "port"}``."""
    b = lg.branch(name)
    if b.port is None:
        return name
    return {"element": b.element.name, "port": b.port}


def _branch_rows(lg):
    rows = []
    for b in lg.branches:
        el = b.element

        def show(n):
            return "g" if is_ground(n) else n
        rows.append({"name": b.name if b.port is None else f"{el.name}, port {b.port}",
                     "kind": _kind_word(el), "from": show(b.tail), "to": show(b.head),
                     "through": b.through, "across": b.across,
                     "tree": b.name in set(lg.tree), "domain": b.domain.name,
                     "category": b.category})
    return rows


def _dependent(lg):
    out = []
    for name, related, kind in lg.dependent:
        b = lg.branch(name)
        out.append({"element": name, "kind": kind,
                    "variable": b.across if kind == "A" else b.through,
                    "related": [_ref(lg, r) for r in related]})
    return out


def _factored(M):
    return M.applyfunc(sympy.factor)


def _operator(system):
    n = len(system.unknowns)
    if n > 6 or n == 0:
        return None
    D = sympy.Symbol("D")
    Mx, Nx = system.matrix()
    Mx = Mx.subs(system.s, D)
    Nx = Nx.subs(system.s, D)
    return {"M": _factored(Mx), "w": list(system.unknowns), "N": _factored(Nx),
            "u": list(system.inputs), "size": n}


def _state_space(ss):
    if not ss.states:
        return None
    return {"states": list(ss.states), "A": _factored(ss.A), "B": _factored(ss.B),
            "E": _factored(ss.E), "inputs": list(ss.inputs),
            "has_E": ss.has_input_derivative, "has_inputs": bool(ss.inputs)}


def _output_equation(oe, ss, name):
    """``y = C x + D u + F u'`` as ``{"output", "terms": [(coefficient, name, k)]}``."""
    terms = []
    for i, x in enumerate(ss.states):
        terms.append((sympy.factor(oe.C[0, i]), x, 0))
    for j, u in enumerate(ss.inputs):
        terms.append((sympy.factor(oe.D[0, j]), u, 0))
        terms.append((sympy.factor(oe.F[0, j]), u, 1))
    return {"output": name, "terms": terms}


def _prestate(an, ps, problem):
    """Where each value at 0- comes from, as data (the words are the templates')."""
    subs = problem.substitutions

    def val(v):
        return sympy.expand(v.xreplace(subs)) if subs else v

    storage = [b.element.energy_variable() for b in an.graph.branches
               if b.category.is_storage]
    values = {x: ps.value(an, x) for x in storage}
    unstretched = ps.measured_from == "unstretched"
    return {"unstretched": unstretched,
            "balanced": [{"node": n, "value": val(ps.nodes[n])} for n in ps.balanced]
            if unstretched else [],
            "steady": bool(ps.steady),
            "steady_inputs": [u for u, v in ps.inputs_before.items() if v != 0],
            "storage": [{"name": x, "value": val(v)} for x, v in values.items()],
            "at_rest": not (any(v != 0 for v in values.values()) or ps.steady)}


def _no_forcing_reasons(res, problem):
    """Why the right-hand side of the ODE vanishes for t > 0: records
    ``{"why", "source"}`` (why: no_input, not_reached, impulse, zero,
    constant, cancel)."""
    rhs = res.ode_rhs or res.analysis.ode.rhs
    if not problem.sources:
        return [{"why": "no_input", "source": None}]
    driving = [src for src in problem.sources if any(c != 0 for c in rhs.get(src.name, []))]
    if not driving:
        return [{"why": "not_reached", "source": None}]
    why = []
    for src in driving:
        inp = src.input
        smooth = inp.smooth_part().xreplace(problem.substitutions)
        if inp.shape == "impulse":
            reason = "impulse"
        elif smooth == 0:
            reason = "zero"
        elif rhs[src.name] and rhs[src.name][0] == 0:
            reason = "constant"
        else:
            reason = "cancel"
        why.append({"why": reason, "source": src.name})
    return why


def _unit(problem, name, lg):
    for b in lg.branches:
        if name == b.through:
            return b.domain.through_unit
        if name == b.across:
            return b.domain.across_unit
        if b.domain.displacement and name == f"{b.domain.displacement}_{b.element.name}":
            return b.domain.displacement_unit
    return ""


def _output(sol, res):
    an = sol.analysis
    problem = sol.problem
    out = res.analysis
    ode = out.ode
    y = res.name
    # the reduced route derives the equation of the reduced system's variable first
    shown, w = (sol.reduction.analysis, sol.reduction.recoveries[y].of) if sol.reduction \
        else (an, y)
    wo = shown.output(w)
    d = {"name": y, "unit": _unit(problem, y, an.graph),
         "ode": _ode_record(y, ode),
         "displacement": out.displacement, "element": out.of_element,
         "output_equation": _output_equation(wo.output_equation, shown.state_space, w)
         if not wo.displacement and w not in shown.state_space.states else None,
         "route": route_context(shown, w) if sol.impedance is None else None,
         "reduced": None if sol.reduction is None else reduced_output(
             sol.reduction, y, wo, _ode_record(w, wo.ode)),
         "cancelled": None, "numeric_ode": None, "solution": None, "symbolic": None,
         "cancelled_zero": False,
         "figures": None, "checks": res.checks, "sketch": None, "note": res.note,
         "values_given": res.values_given}
    if d["reduced"] is not None:
        d["reduced"]["route"] = d["route"]
    if out.displacement:
        el = out.of_element
        b = next(b for b in an.graph.branches if b.element.name == el)
        d["velocity"] = b.across
    g = ode.cancelled
    if g is not None and g != 1 and g != -1:
        gexpr = sympy.factor(ode.system.as_expr(g))
        gexpr = gexpr.subs(ode.system.s, sympy.Symbol("D"))
        if gexpr.has(sympy.Symbol("D")):
            gexpr = sympy.factor(gexpr)
            if gexpr.could_extract_minus_sign():
                gexpr = -gexpr
            d["cancelled"] = gexpr
            d["cancelled_zero"] = bool(sympy.Poly(gexpr, sympy.Symbol("D")).as_expr().subs(
                sympy.Symbol("D"), 0) == 0 and sympy.Poly(gexpr, sympy.Symbol("D")).is_monomial)
    if res.ode_lhs and problem.values and not (an.numeric_elimination and
                                               _same_ode(d["ode"], res)):
        dec = _decimals if problem.decimals else (lambda e: e)
        d["numeric_ode"] = {"output": y, "lhs": [dec(c) for c in res.ode_lhs],
                            "rhs": {u: [dec(c) for c in cs] for u, cs in res.ode_rhs.items()},
                            "full": res.full_order}
    d["transfer"] = [_transfer(y, tf) for tf in res.transfer]
    solved = res.solution or res.symbolic
    if solved is not None:
        d["solution"] = _solution_part(res, solved, problem)
    if res.symbolic is not None and res.solution is not None:
        d["symbolic"] = res.response_symbolic
    if res.figures:
        d["figures"] = [dict(r, unit=d["unit"]) if r["key"] in ("initial", "final", "peak")
                        else r for r in _figure_rows(res.figures)]     # in the output's SI unit
        d["classification"] = res.figures.classification
        d["sketch"] = sketch_data(res, overlay=steady_overlay(sol, y))
    return d


#: A coefficient is factored for the sheet up to this many terms (beyond, as it is).
MAX_FACTORED_TERMS = 16


def _grouped(c):
    """A coefficient grouped as the transfer function and the state matrices
    group it (factored: ``K (b1 + b2)``, not ``K b1 + K b2``), the same on the
    whole sheet; a long one (more than 16 terms) stays expanded: factoring a
    polynomial of many terms in many parameters costs seconds (a chain of 8
    masses spent 13 s here at 60)."""
    if not isinstance(c, sympy.Basic) or len(sympy.Add.make_args(c)) > MAX_FACTORED_TERMS:
        return c
    return sympy.factor(c)


def _same_ode(record, res):
    """True when the ODE with the values put in is the one already shown (a
    numeric elimination derives it in numbers): the sheet shows it once."""
    return (list(record["lhs"]) == list(res.ode_lhs) and
            {u: list(cs) for u, cs in record["rhs"].items()} ==
            {u: list(cs) for u, cs in res.ode_rhs.items()})


def _settable(*polys):
    """Whether no coefficient of these polynomials (in the operator ring) has
    more than :data:`~symdyn.presentation.text.pagefit.MAX_SET_TERMS` terms."""
    return all(max(term_counts(p), default=0) <= MAX_SET_TERMS for p in polys)


def _shown(ode, p, settable=True):
    """The coefficients of ``p`` (an ODE's side in the operator ring) as the
    sheet shows them (:func:`_grouped`). A formula holding a coefficient of
    more than :data:`~symdyn.presentation.text.pagefit.MAX_SET_TERMS` terms is
    too long for any page: that coefficient is a :class:`TooLong` (never
    built as an expression: at 44,000 terms that took seconds; the JSON
    result keeps it), and with ``settable`` False (the formula holds one)
    the others are not factored either (they are not printed)."""
    if _settable(p):
        cs = ode.lhs if p is ode.lhs_poly else coefficients(ode.system, p)
        return [_grouped(c) for c in cs] if settable else cs
    return [TooLong(n) if c is None else c
            for c, n in zip(coefficients(ode.system, p, limit=MAX_SET_TERMS), term_counts(p))]


def _ode_record(y, ode):
    """``{"output", "lhs", "rhs", "order"}`` of the ODE in the parameters."""
    whole = _settable(ode.lhs_poly, *ode.rhs_poly.values())
    return {"output": y, "lhs": _shown(ode, ode.lhs_poly, whole),
            "rhs": {u: _shown(ode, p, whole) for u, p in ode.rhs_poly.items()},
            "order": ode.order}


def _transfer(y, tf):
    """``{"output", "input", "num", "den"}`` (factored coefficients, ascending
    powers of s) and the poles and zeros, each root as often as its multiplicity."""
    ode = tf.ode
    out = {"output": y, "input": tf.input, "poles": None, "zeros": None,
           "num": _shown(ode, ode.rhs_poly[tf.input]),
           "den": _shown(ode, ode.lhs_poly)}
    if tf.poles is not None:
        out["poles"] = [r for r in _roots(tf.poles) for _ in range(r["multiplicity"])]
        out["zeros"] = [r for r in _roots(tf.zeros) for _ in range(r["multiplicity"])]
    return out


def _solution_part(res, solved, problem):
    lhs = res.ode_lhs
    n = len(lhs) - 1
    while n > 0 and lhs[n] == 0:
        n -= 1
    part = {"order": n, "char_poly": lhs[:n + 1] if n else None,
            "roots": _roots(solved.roots), "exact": solved.roots.exact,
            "homogeneous": solved.homogeneous if n else None,
            "particular": solved.particular,
            "forcing": _forcing_shown(res.forcing, solved) if res.forcing
            is not None and res.forcing != 0 else None,
            "initial": [{"k": k, "value": v} for k, v in enumerate(res.initial[:n])],
            "jumps": list(res.jumps),
            "constants": [{"name": c, "value": v} for c, v in solved.constants.items()],
            "response": response_expr(solved.response), "numeric": res.solution is not None,
            "full_order": res.full_order,
            "no_forcing": _no_forcing_reasons(res, problem)
            if res.forcing is None or res.forcing == 0 else None,
            "convolution": _convolution_part(solved, n) if solved.convolution else None}
    imp = res.impulsive if part["numeric"] else res.impulsive_symbolic
    part["impulsive"] = delta_terms(imp) if imp is not None and imp != 0 else None
    part.update(_steps_part(res))
    if problem.decimals and part["numeric"]:
        part["response"] = _decimals(part["response"])
    part.update(_surds(part["response"]) if part["numeric"] else {"decimal": None})
    return part


def _surds(y):
    """``decimal``: the response in 4-figure decimals when its exact form has
    surds (``sqrt(239)``); ``decimal_only`` when the exact form is the longer
    (then only the decimals are shown; both otherwise)."""
    surds = [a for a in y.atoms(sympy.Pow) if a.base.is_Number and not a.exp.is_Integer] \
        if isinstance(y, sympy.Expr) else []
    if not surds:
        return {"decimal": None, "decimal_only": False}
    decimal = sympy.N(y.xreplace({a: sympy.Float(a.evalf(20), 4) for a in surds}), 4)
    return {"decimal": decimal, "decimal_only": len(_printed(y)) > len(_printed(decimal))}


def _decimals(expr, digits=4):
    """``expr`` with its fractions written as decimals of ``digits``
    significant figures (the author typed decimals: 0.003, not 3/1000)."""
    if not isinstance(expr, sympy.Basic):
        return expr
    rep = {r: sympy.Float(f"{float(r):.{digits}g}", digits)
           for r in expr.atoms(sympy.Rational) if not r.is_Integer}
    return expr.xreplace(rep) if rep else expr


def _steps_part(res):
    """The working of the response (:mod:`symdyn.solution.steps`) and the
    dsolve route's outcome; with dsolve agreeing, its response is the one shown."""
    out = {"steps": res.steps, "dsolve": res.dsolve}
    if res.dsolve is not None and res.dsolve.status == "agreed":
        out["response"] = response_expr(res.response)
    return out


def _forcing_shown(forcing, solved):
    """The right-hand side as the solver split it (its non-exponential-
    polynomial rest as a product again, e^{-t}/(t+1) and not 1/(t e^t + e^t))."""
    conv = solved.convolution
    if conv is None:
        return forcing
    return sympy.expand(forcing - conv.rest) + conv.rest


def _convolution_part(solved, n):
    """The convolution route of an input that is no exponential polynomial:
    what the sheet says about it, from what the solver recorded."""
    conv = solved.convolution
    exp_forcing = sympy.expand(solved.forcing - conv.rest)
    return {"rest": conv.rest, "impulse": conv.impulse,
            "exp_forcing": exp_forcing if exp_forcing != 0 else None,
            "exp_particular": conv.exp_particular if exp_forcing != 0 else None,
            "order": n, "integral": conv.integral, "closed": conv.closed,
            "functions": [SPECIAL[f] for f in conv.functions],
            "numeric": conv.closed is None}


def _derivation(an, problem):
    """The linear graph's derivation as the sheet shows it: graph, tree,
    equations, the substituted and operator equations, the state equations."""
    lg, se = an.graph, an.equations
    B, N, P = lg.counts()
    eqs = {k: [{"number": e.number, "lhs": e.eq.lhs, "rhs": e.eq.rhs, "label": e.label}
               for e in se.by_kind(k)]
           for k in ("elemental", "two-port", "continuity", "compatibility")}
    names = {b.name: _ref(lg, b.name) for b in lg.branches}
    names.update({el.name: el.name for el in problem.elements if el.is_two_port})
    return {
        "graph": graph_context(lg, problem),
        "tree": {"tree": [names[x] for x in lg.tree], "links": [names[x] for x in lg.links],
                 "states": list(lg.state_variables), "order": lg.order,
                 "dependent": _dependent(lg), "storage": sum(
                     1 for b in lg.branches if b.category.is_storage)},
        "equations": eqs,
        "counts": {"branches": B, "nodes": N, "parts": P, "sources": len(problem.sources),
                   "unknowns": se.unknowns, "elemental": len(eqs["elemental"]) +
                   len(eqs["two-port"]), "continuity": len(eqs["continuity"]),
                   "compatibility": len(eqs["compatibility"])},
        "substituted": [{"element": x.element, "lhs": x.eq.lhs, "rhs": x.eq.rhs,
                         "uses": list(x.uses)} for x in an.steps.substituted],
        "operator": _operator(an.system),
        "numeric_elimination": an.numeric_elimination,
        "state_space": _state_space(an.state_space),
        "two_ports": [{"name": el.name, "kind": el.kind.replace("_", " "),
                       "law": el.law, "modulus": el.modulus,
                       "description": el.description}
                      for el in problem.elements if isinstance(el, TwoPort)],
        "passives": [el.name for el in problem.elements if isinstance(el, Passive)],
    }


def sheet_context(sol):
    """Everything a sheet shows, as plain data: sympy objects, names, records.
    With the reduced route (``sol.reduction``) the derivation is the reduced
    system's and ``reduction`` holds the groups and the full graph; with
    impedances by inspection (``sol.impedance``) ``impedance`` holds the node
    equations and each output's Cramer's rule."""
    an = sol.analysis
    problem = sol.problem
    red = sol.reduction
    ctx = {
        "title": one_line(problem.title),
        "number": problem.number,
        "heading": heading(problem.number, one_line(problem.title)),
        "statement": problem.statement,
        "given": given_rows(problem),
        **_derivation(red.analysis if red else an, red.problem if red else problem),
        "default_outputs": an.default_outputs,
        "outputs": [_output(sol, res) for res in sol.outputs.values()],
        "equivalents": [] if red else [_equivalent(e, problem, an.graph)
                                        for e in an.equivalents],
        "prestate": _prestate(an, sol.prestate, problem),
        "reduction": reduction_context(sol, graph_context) if red else None,
        "impedance": impedance_context(sol) if sol.impedance else None,
        "energy": energy_context(sol.energy) if getattr(sol, "energy", None) else None,
        "frequency": frequency_context(sol),
    }
    return ctx
