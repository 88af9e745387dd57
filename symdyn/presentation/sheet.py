"""The sheet's content: a plain dict the templates lay out.

Every formula is turned into LaTeX here with the one printer of
:mod:`symdyn.presentation.latex`; the templates only place the pieces (Markdown and
LaTeX share this content). Words that depend on the case (why an initial
value jumps, what dependent storage does) are chosen here from the data
the stages recorded.
"""

from __future__ import annotations

import sympy

from ..model.domains import is_ground
from ..model.elements import Passive, Source, TwoPort
from ..solution.convolution import SPECIAL
from ..solution.response import response_expr
from .figures import graph_layout, sketch_data
from .latex import dot_latex, latex, name_latex, number, term_list_latex
from .usertext import one_line, prose_name

__all__ = ["sheet_context", "ode_latex", "deriv_latex"]

LINE = 64          # characters of LaTeX per displayed line, about


def deriv_latex(name, k):
    """``d^k y / dt^k`` of a named function."""
    y = name_latex(name)
    if k == 0:
        return y
    if k == 1:
        return f"\\frac{{d {y}}}{{dt}}"
    return f"\\frac{{d^{{{k}}} {y}}}{{dt^{{{k}}}}}"


def ode_latex(y, lhs, rhs, width=None):
    """``(lhs_lines, rhs_lines)`` of an input-output ODE, derivatives descending."""
    left = [(lhs[k], deriv_latex(y, k)) for k in range(len(lhs) - 1, -1, -1)]
    right = []
    for u, cs in rhs.items():
        right += [(cs[k], deriv_latex(u, k)) for k in range(len(cs) - 1, -1, -1)]
    whole_l, whole_r = term_list_latex(left), term_list_latex(right)
    if width is None or len(whole_l) + len(whole_r) < 2.2 * width:
        return [whole_l], [whole_r]
    return term_list_latex(left, width), term_list_latex(right, width)


def ode_lines(lhs_lines, rhs_lines):
    """Lines of an aligned display of an ODE (one line when it is short)."""
    if len(lhs_lines) == 1 and len(rhs_lines) == 1:
        return [f"{lhs_lines[0]} &= {rhs_lines[0]}"]
    return ([f"&{lhs_lines[0]}"] + [f"&\\quad {x}" for x in lhs_lines[1:]] +
            [f"&= {rhs_lines[0]}"] + [f"&\\quad {x}" for x in rhs_lines[1:]])


def _kind_word(el):
    if isinstance(el, TwoPort):
        return el.kind.replace("_", " ")
    return el.info.word


def _given(problem):
    rows = []
    for name in problem.parameter_order:
        if name in problem.values:
            rows.append({"name": name_latex(name), "value": _given_number(problem.values[name])})
    for el in problem.elements:
        if isinstance(el, Source):
            inp = el.input
            rows.append({"name": name_latex(el.name) + "(t)",
                         "value": _input_latex(inp), "input": True})
    for var, val in problem.initial.items():
        rows.append({"name": name_latex(var) + "(0^-)", "value": _given_number(val)})
    return rows


def _given_number(v):
    """Exact values as given; very large or small ones in powers of ten."""
    if v.is_Rational and v != 0 and (abs(v) >= 10 ** 6 or abs(v) < sympy.Rational(1, 10 ** 4)):
        return number(v, 6)
    return latex(v)


def _input_latex(inp):
    a = latex(inp.amplitude)
    match inp.shape:
        case "step":
            return f"{a}\\ u_s(t)"
        case "impulse":
            return f"{a}\\ \\delta(t)"
        case "constant":
            return a + " \\text{ (for all } t)"
    return latex(inp.smooth_part()) + "\\quad (t > 0)"


def _branch_rows(lg):
    rows = []
    for b in lg.branches:
        el = b.element
        def show(n):
            return "g" if is_ground(n) else n
        rows.append({"name": b.name if b.port is None else f"{el.name}, port {b.port}",
                     "kind": _kind_word(el), "from": show(b.tail), "to": show(b.head),
                     "through": name_latex(b.through), "across": name_latex(b.across),
                     "tree": b.name in set(lg.tree), "domain": b.domain.name,
                     "category": b.category})
    return rows


def port_latex(element, port):
    """Port k of a two-port: ``{G}_{(1)}``, braced so that a subscripted name
    (``T_{r}``) takes the port number without a double subscript."""
    return f"{{{name_latex(element)}}}_{{({port})}}"


def _branch_latex(lg, name):
    b = lg.branch(name)
    if b.port is None:
        return name_latex(name)
    return port_latex(b.element.name, b.port)


def _dependent(lg):
    out = []
    for name, related, kind in lg.dependent:
        b = lg.branch(name)
        if kind == "A":
            out.append({"element": name_latex(name), "kind": "A",
                        "variable": name_latex(b.across),
                        "related": [_branch_latex(lg, r) for r in related]})
        else:
            out.append({"element": name_latex(name), "kind": "T",
                        "variable": name_latex(b.through),
                        "related": [_branch_latex(lg, r) for r in related]})
    return out


def _matrix_latex(M):
    if M.rows == 0 or M.cols == 0:
        return "[\\ ]"
    rows = [" & ".join(latex(sympy.factor(x)) for x in M.row(i)) for i in range(M.rows)]
    return "\\begin{bmatrix} " + " \\\\ ".join(rows) + " \\end{bmatrix}"


def _vector_latex(names):
    if not names:
        return "[\\ ]"
    return "\\begin{bmatrix} " + " \\\\ ".join(name_latex(n) for n in names) + \
        " \\end{bmatrix}"


def _operator(system):
    n = len(system.unknowns)
    if n > 6 or n == 0:
        return None
    D = sympy.Symbol("D")
    Mx, Nx = system.matrix()
    Mx = Mx.subs(system.s, D)
    Nx = Nx.subs(system.s, D)
    return {"M": _matrix_latex(Mx), "w": _vector_latex(system.unknowns),
            "N": _matrix_latex(Nx), "u": _vector_latex(system.inputs), "size": n}


def _state_space(ss):
    if not ss.states:
        return None
    dx = "\\begin{bmatrix} " + " \\\\ ".join(dot_latex(x) for x in ss.states) + \
        " \\end{bmatrix}"
    return {"dx": dx, "x": _vector_latex(ss.states), "A": _matrix_latex(ss.A),
            "B": _matrix_latex(ss.B), "E": _matrix_latex(ss.E),
            "u": _vector_latex(ss.inputs), "du": "\\begin{bmatrix} " + " \\\\ ".join(
                dot_latex(u) for u in ss.inputs) + " \\end{bmatrix}"
            if ss.inputs else "", "has_E": ss.has_input_derivative,
            "has_inputs": bool(ss.inputs)}


def _output_equation(oe, ss, name):
    terms = []
    for i, x in enumerate(ss.states):
        terms.append((sympy.factor(oe.C[0, i]), name_latex(x)))
    for j, u in enumerate(ss.inputs):
        terms.append((sympy.factor(oe.D[0, j]), name_latex(u)))
        terms.append((sympy.factor(oe.F[0, j]), dot_latex(u)))
    return f"{name_latex(name)} = {term_list_latex(terms)}"


def _jump_words(j):
    v = name_latex(j.variable)
    before, after = latex(j.before), latex(j.after)
    if j.cause == "output":
        return (f"The output ${v}$ itself jumps from ${before}$ at $0^-$ to ${after}$ at "
                "$0^+$: its output equation holds the input (or its derivative) directly, "
                "so the naive $y(0^+) = y(0^-)$ does not hold.")
    src = name_latex(j.source)
    if j.cause == "impulse":
        why = f"the impulse in ${src}$ changes it at once"
    else:
        why = (f"the step in ${src}$ reaches dependent storage through the input-derivative "
               "term $E\\dot{u}$ of the state equations")
    return f"${v}$ jumps from ${before}$ at $0^-$ to ${after}$ at $0^+$: {why}."


def _prestate_words(an, ps, problem):
    """Sentences on the state at 0-: where each value comes from."""
    subs = problem.substitutions

    def val(v):
        return latex(sympy.expand(v.xreplace(subs)) if subs else v)

    words = []
    if ps.measured_from == "unstretched":
        words.append("Displacements are measured from the unstretched configuration (a "
                     "displacement is given in [initial]): each spring's force at $0^-$ is its "
                     "stiffness times its deflection.")
        for n in ps.balanced:
            words.append(f"Node {prose_name(n)} carries no mass: at $0^-$ it sits where the forces on it "
                         f"balance, displaced by ${val(ps.nodes[n])}$.")
    if ps.steady:
        names = [name_latex(u) for u, v in ps.inputs_before.items() if v != 0]
        plural = len(names) > 1
        words.append(f"The constant input{'s' if plural else ''} "
                     f"{', '.join(f'${x}$' for x in names)} act{'' if plural else 's'} "
                     "before $t = 0$: storage not given in [initial] starts in "
                     f"{'their' if plural else 'its'} steady state.")
    storage = [b.element.energy_variable() for b in an.graph.branches
               if b.category.is_storage]
    values = {x: ps.value(an, x) for x in storage}
    if any(v != 0 for v in values.values()) or ps.steady:
        words.append("The energy-storage variables at $0^-$: " + ", ".join(
            f"${name_latex(x)}(0^-) = {val(v)}$" for x, v in values.items()) + ".")
    else:
        words.append("The system is at rest at $0^-$.")
    return " ".join(words)


def _no_forcing_reason(res, problem):
    """Why the right-hand side of the ODE vanishes for t > 0."""
    rhs = res.ode_rhs or res.analysis.ode.rhs
    if not problem.sources:
        return "there is no input"
    driving = [src for src in problem.sources if any(c != 0 for c in rhs.get(src.name, []))]
    if not driving:
        return "no input reaches this output"
    why = []
    for src in driving:
        name = f"${name_latex(src.name)}$"
        inp = src.input
        smooth = inp.smooth_part().xreplace(problem.substitutions)
        if inp.shape == "impulse":
            why.append(f"the impulse {name} acts at $t = 0$ only (its effect is carried by the "
                       "$0^+$ values)")
        elif smooth == 0:
            why.append(f"the input {name} is zero")
        elif rhs[src.name] and rhs[src.name][0] == 0:
            why.append(f"the input {name} is constant for $t > 0$ and the right-hand side holds "
                       "only its derivatives")
        else:
            why.append(f"the terms of the input {name} cancel")
    return "; ".join(why)


def _roots_latex(roots):
    out = []
    for r, m in roots.real + roots.generic:
        out.append({"value": latex(r), "multiplicity": m})
    for (a, b), m in roots.pairs:
        out.append({"value": f"{latex(a)} \\pm {latex(b)}\\ j", "multiplicity": m})
    return out


def _char_eq(lhs):
    lam = [(lhs[k], ("s" if k == 1 else f"s^{{{k}}}") if k else "")
           for k in range(len(lhs) - 1, -1, -1)]
    lines = term_list_latex(lam, LINE)
    lines[-1] += " = 0"
    return lines


def _figures_rows(fig):
    rows = []
    if fig.time_constants:
        rows.append(("time constant" + ("s" if len(fig.time_constants) > 1 else ""),
                     ",\\ ".join(f"\\tau = {number(x)}\\ \\mathrm{{s}}"
                                 for x in fig.time_constants)))
    if fig.wn is not None:
        rows.append(("natural frequency", f"\\omega_n = {number(fig.wn)}\\ "
                     "\\mathrm{rad/s}"))
    if fig.zeta is not None:
        rows.append(("damping ratio", f"\\zeta = {number(fig.zeta)}"))
    if fig.wd is not None:
        rows.append(("damped frequency", f"\\omega_d = {number(fig.wd)}\\ "
                     "\\mathrm{rad/s}"))
    for o in fig.oscillations if fig.wn is None else []:
        rows.append(("mode", f"\\omega_n = {number(o.wn)}\\ \\mathrm{{rad/s}},\\ "
                     f"\\zeta = {number(o.zeta)}"))
    rows.append(("value at $0^+$", number(fig.initial_value)))
    if fig.final_value is not None:
        rows.append(("final value", number(fig.final_value)))
    how = fig.how

    def word(key):
        text = how.get(key, "")
        return f"\\quad \\text{{({text.split(' (')[0]})}}" if text else ""

    if fig.peak_time is not None:
        rows.append(("peak" if fig.overshoot is not None else "first peak",
                     f"{number(fig.peak_value)} \\text{{ at }} t_p = "
                     f"{number(fig.peak_time)}\\ \\mathrm{{s}}" + word("peak")))
    if fig.overshoot is not None:
        rows.append(("overshoot (percent)", number(fig.overshoot) + word("overshoot")))
    if fig.decrement is not None:
        rows.append(("logarithmic decrement", f"\\delta = {number(fig.decrement)}"))
    if fig.rise_time is not None:
        rows.append(("rise time (10 to 90 percent)", f"t_r = {number(fig.rise_time)}\\ "
                     "\\mathrm{s}" + word("rise_time")))
    if fig.settling_time is not None:
        est = ""
        if fig.settling_estimate is not None:
            est = (f";\\ \\text{{estimate }} 4/(\\zeta\\omega_n) = "
                   f"{number(fig.settling_estimate)}\\ \\mathrm{{s}}")
        rows.append(("settling time (2 percent band)", f"t_s = {number(fig.settling_time)}\\ "
                     "\\mathrm{s}" + word("settling_time") + est))
    return [{"name": a, "value": b} for a, b in rows]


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
    lhs_l, rhs_l = ode_latex(y, ode.lhs, ode.rhs, LINE)
    d = {"name": y, "latex": name_latex(y), "unit": _unit(problem, y, an.graph),
         "hom": "{" + name_latex(y) + "}_h", "par": "{" + name_latex(y) + "}_p",
         "ode": {"lines": ode_lines(lhs_l, rhs_l), "order": ode.order},
         "displacement": out.displacement, "element": out.of_element,
         "output_equation": _output_equation(out.output_equation, an.state_space, y)
         if not out.displacement and y not in an.state_space.states else None,
         "cancelled": None, "numeric_ode": None, "solution": None, "symbolic": None,
         "symbolic_lines": None, "cancelled_zero": False,
         "figures": None, "checks": res.checks, "sketch": None, "note": res.note,
         "values_given": res.values_given}
    if out.displacement:
        el = out.of_element
        b = next(b for b in an.graph.branches if b.element.name == el)
        d["velocity"] = name_latex(b.across)
    g = ode.cancelled
    if g is not None and g != 1 and g != -1:
        gexpr = sympy.factor(ode.system.as_expr(g))
        gexpr = gexpr.subs(ode.system.s, sympy.Symbol("D"))
        if gexpr.has(sympy.Symbol("D")):
            gexpr = sympy.factor(gexpr)
            if gexpr.could_extract_minus_sign():
                gexpr = -gexpr
            d["cancelled"] = latex(gexpr)
            d["cancelled_zero"] = bool(sympy.Poly(gexpr, sympy.Symbol("D")).as_expr().subs(
                sympy.Symbol("D"), 0) == 0 and sympy.Poly(gexpr, sympy.Symbol("D")).is_monomial)
    if res.ode_lhs and problem.values:
        nl, nr = ode_latex(y, res.ode_lhs, res.ode_rhs, LINE)
        d["numeric_ode"] = {"lines": ode_lines(nl, nr), "full": res.full_order}
    elif res.ode_lhs:
        d["numeric_ode"] = None
    d["transfer"] = [_transfer_latex(y, tf) for tf in res.transfer]
    solved = res.solution or res.symbolic
    if solved is not None:
        d["solution"] = _solution_part(res, solved, y, res.solution is not None, problem)
    if res.symbolic is not None and res.solution is not None:
        d["symbolic"] = latex(response_expr(res.response_symbolic))
        lines = response_lines(res.response_symbolic)
        d["symbolic_lines"] = lines if len(lines) <= 3 else None
    if res.figures:
        d["figures"] = _figures_rows(res.figures)
        d["classification"] = res.figures.classification
        d["sketch"] = sketch_data(res)
    return d


def _poly_latex(coeffs, var="s"):
    terms = [(coeffs[k], (var if k == 1 else f"{var}^{{{k}}}") if k else "")
             for k in range(len(coeffs) - 1, -1, -1)]
    return term_list_latex([(sympy.factor(c), o) for c, o in terms])


def _poly_lines(coeffs, var="s"):
    terms = [(sympy.factor(coeffs[k]), (var if k == 1 else f"{var}^{{{k}}}") if k else "")
             for k in range(len(coeffs) - 1, -1, -1)]
    return term_list_latex(terms, LINE)


def _transfer_latex(y, tf):
    ode = tf.ode
    num = _poly_latex(ode.rhs[tf.input])
    den = _poly_latex(ode.lhs)
    ratio = f"\\frac{{{name_latex(y)}(s)}}{{{name_latex(tf.input)}(s)}}"
    out = {"input": name_latex(tf.input), "poles": None, "zeros": None}
    if len(num) + len(den) < 2 * LINE:
        out["lines"] = [f"{ratio} &= \\frac{{{num}}}{{{den}}}"]
    else:
        nl = _poly_lines(ode.rhs[tf.input])
        dl = _poly_lines(ode.lhs)
        out["lines"] = ([f"{ratio} &= \\frac{{N(s)}}{{\\Delta(s)}}", f"N(s) &= {nl[0]}"] +
                        [f"&\\quad {x}" for x in nl[1:]] + [f"\\Delta(s) &= {dl[0]}"] +
                        [f"&\\quad {x}" for x in dl[1:]])
    if tf.poles is not None:
        out["poles"] = [r["value"] for r in _roots_latex(tf.poles) for _ in
                        range(r["multiplicity"])]
        out["zeros"] = [r["value"] for r in _roots_latex(tf.zeros) for _ in
                        range(r["multiplicity"])]
    return out


def response_lines(expr, width=LINE):
    """The terms of a response, broken into display lines."""
    terms = [(term, "") for term in sympy.Add.make_args(expr)]
    if len(terms) > 1:
        terms = [(term, "") for term in expr.as_ordered_terms()]
    return term_list_latex(terms, width)


def _solution_part(res, solved, y, numeric, problem):
    lhs = res.ode_lhs
    n = len(lhs) - 1
    while n > 0 and lhs[n] == 0:
        n -= 1
    part = {"order": n, "char_eq": _char_eq(lhs[:n + 1]) if n else None,
            "roots": _roots_latex(solved.roots), "exact": solved.roots.exact,
            "homogeneous": response_lines(solved.homogeneous) if n else None,
            "particular": response_lines(solved.particular),
            "forcing": response_lines(_forcing_shown(res.forcing, solved)) if res.forcing
            is not None and res.forcing != 0 else None,
            "initial": [{"k": k, "lhs": (name_latex(y) if k == 0 else
                                         (dot_latex(y) if k == 1 else
                                          f"{name_latex(y)}^{{({k})}}")) + "(0^+)",
                         "value": latex(v)} for k, v in enumerate(res.initial[:n])],
            "jumps": [_jump_words(j) for j in res.jumps],
            "constants": [{"name": latex(c), "value": latex(v)}
                          for c, v in solved.constants.items()],
            "response": latex(response_expr(solved.response)), "numeric": numeric,
            "response_lines": response_lines(response_expr(solved.response)),
            "full_order": res.full_order,
            "no_forcing_reason": _no_forcing_reason(res, problem)
            if res.forcing is None or res.forcing == 0 else None,
            "convolution": _convolution_part(solved, y, n) if solved.convolution else None}
    return part


def _forcing_shown(forcing, solved):
    """The right-hand side as the solver split it (its non-exponential-
    polynomial rest as a product again, e^{-t}/(t+1) and not 1/(t e^t + e^t))."""
    conv = solved.convolution
    if conv is None:
        return forcing
    return sympy.expand(forcing - conv.rest) + conv.rest


def _convolution_part(solved, y, n):
    """The convolution route of an input that is no exponential polynomial:
    what the sheet says about it, from what the solver recorded."""
    conv = solved.convolution
    exp_forcing = sympy.expand(solved.forcing - conv.rest)
    yc = "{" + name_latex(y) + "}_c"
    return {"rest": latex(conv.rest), "impulse": latex(conv.impulse),
            "exp_forcing": response_lines(exp_forcing) if exp_forcing != 0 else None,
            "exp_particular": response_lines(conv.exp_particular)
            if exp_forcing != 0 and conv.exp_particular is not None else None,
            "name": yc, "order": n,
            "integral": latex(conv.integral),
            "closed": response_lines(conv.closed) if conv.closed is not None else None,
            "functions": [SPECIAL[f] for f in conv.functions],
            "numeric": conv.closed is None}


def _equivalent(e, problem):
    from ..model.domains import KINDS
    value = e.value.xreplace(problem.substitutions)
    return {"how": e.how, "kind": KINDS[e.kind].word + "s",
            "elements": [name_latex(n) for n in e.elements],
            "value": latex(e.value), "number": latex(value) if value != e.value and
            not value.free_symbols else None}


def sheet_context(sol):
    """Everything a sheet shows, as plain data (LaTeX strings and numbers)."""
    an = sol.analysis
    lg = an.graph
    se = an.equations
    problem = sol.problem
    B, N, P = lg.counts()
    n_src = len(problem.sources)
    eqs = {k: [{"number": e.number, "lhs": latex(e.eq.lhs), "rhs": latex(e.eq.rhs),
                "label": e.label}
               for e in se.by_kind(k)]
           for k in ("elemental", "two-port", "continuity", "compatibility")}
    names = {b.name: (name_latex(b.name) if b.port is None else
                      port_latex(b.element.name, b.port)) for b in lg.branches}
    names.update({el.name: name_latex(el.name) for el in problem.elements if el.is_two_port})
    subst = [{"element": name_latex(s.element), "lhs": latex(s.eq.lhs),
              "rhs": latex(s.eq.rhs),
              "uses": list(s.uses)} for s in an.steps.substituted]
    ctx = {
        "title": one_line(problem.title),
        "statement": problem.statement,
        "given": _given(problem),
        "graph": {"layout": graph_layout(lg), "names": names, "branches": _branch_rows(lg),
                  "B": B, "N": N, "P": P},
        "tree": {"tree": [names[x] for x in lg.tree], "links": [names[x] for x in lg.links],
                 "states": [name_latex(x) for x in lg.state_variables], "order": lg.order,
                 "dependent": _dependent(lg), "storage": sum(
                     1 for b in lg.branches if b.category.is_storage)},
        "equations": eqs,
        "counts": {"branches": B, "nodes": N, "parts": P, "sources": n_src,
                   "unknowns": se.unknowns, "elemental": len(eqs["elemental"]) +
                   len(eqs["two-port"]), "continuity": len(eqs["continuity"]),
                   "compatibility": len(eqs["compatibility"])},
        "substituted": subst,
        "operator": _operator(an.system),
        "state_space": _state_space(an.state_space),
        "outputs": [_output(sol, res) for res in sol.outputs.values()],
        "two_ports": [{"name": name_latex(el.name), "kind": el.kind.replace("_", " "),
                       "law": el.law, "modulus": latex(el.modulus),
                       "description": el.description}
                      for el in problem.elements if isinstance(el, TwoPort)],
        "passives": [el.name for el in problem.elements if isinstance(el, Passive)],
        "equivalents": [_equivalent(e, problem) for e in an.equivalents],
        "prestate": _prestate_words(an, sol.prestate, problem),
    }
    return ctx

