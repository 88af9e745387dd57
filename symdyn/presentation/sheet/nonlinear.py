"""A nonlinear problem's sheet as plain data: the normal tree and states, the
nonlinear elemental and state equations, the operating points with their
stability, the Jacobian entry by entry, the linear model's answers, and the
simulation with the largest difference from the linearized response."""

from __future__ import annotations

import math

import sympy

from ...nonlinear.equations import as_expr

from ...model.elements import t as TIME
from ..figures.sketch import finish_panel
from ..text.latex import latex, name_latex
from ..text.usertext import one_line
from .content import graph_context, sheet_context
from .energy import energy_context
from .heading import heading
from ...nonlinear.linearize import tidy

__all__ = ["nonlinear_context", "simulation_sketch"]


def _sym(name):
    return sympy.Symbol(name)


def _plain(expr):
    """An expression with the model's real symbols as the printer's plain ones."""
    expr = as_expr(expr)
    return expr.xreplace({s: sympy.Symbol(s.name) for s in expr.free_symbols})


def _num(x):
    text = f"{x:.4g}"
    if "e" in text:
        mant, exp = text.split("e")
        return f"{mant} \\times 10^{{{int(exp)}}}"
    return text


def _complex(z):
    """A complex number as the sheet prints it, to four figures."""
    re, im = float(z.real), float(z.imag)
    if abs(im) < 1e-12 * max(1.0, abs(re)):
        return _num(re)
    return f"{_num(re)} {'+' if im >= 0 else '-'} {_num(abs(im))}\\,j"


def _closed_values(closed):
    """The closed form's numbers as the sheet prints them (4 figures) and its
    formulas as sympy (the printer prints them)."""
    out = {}
    for k, v in closed.values.items():
        if isinstance(v, bool) or v is None:
            out[k] = v
        elif isinstance(v, float):
            out[k] = _num(v)
        elif k == "half_cycles":
            out[k] = [[str(n), _num(a), _num(b), _num(x), _num(c), _num(x1)]
                      for n, a, b, x, c, x1 in v]
        elif isinstance(v, (int, str)):
            out[k] = v
        else:
            out[k] = _plain(v)
    return out


def simulation_sketch(sol, output):
    """The figure's panel: the simulation (curve) and the linearized response
    (dashed), with the samples the SVG and TikZ both draw."""
    sim = sol.simulation
    t, y = sim.t, sim.y[output]
    lines = [{"style": "curve", "pts": [[a, b] for a, b in zip(t, y) if math.isfinite(b)]}]
    lin = sol.linearized(output, t)
    values = list(y)
    if lin is not None:
        lines.append({"style": "final", "pts": [[a, b] for a, b in zip(t, lin)]})
        values += lin
    model_curve = getattr(sol.closed, "model", {}).get(output) if sol.closed else None
    if model_curve is not None:        # the seed's constant-force model, past where it holds
        fn = sympy.lambdify(TIME, model_curve, "math")
        pts = [[a, float(fn(a))] for a in t]
        lines.append({"style": "mark", "pts": pts})
        values += [b for _, b in pts]
    T = max(t) if t else sol.t_end
    panel = finish_panel(None, T, lines, [], [], [], values, True)
    return {"panels": [panel]}


def nonlinear_context(sol):
    problem = sol.problem
    model = sol.model
    lg = model.graph
    laws = []
    for kind, el, eq in model.laws:
        if kind == "friction":
            laws.append({"element": el.name, "friction": True, "through": el.through,
                         "across": el.across,
                         "kinetic": el.kinetic.xreplace(problem.substitutions),
                         "static": el.static.xreplace(problem.substitutions)})
        elif kind == "law":
            laws.append({"element": el.name, "lhs": eq.lhs, "rhs": eq.rhs, "nonlinear": True,
                         "friction": False})
        else:
            laws.append({"element": el.name, "lhs": eq.lhs, "rhs": eq.rhs, "nonlinear": False,
                         "friction": False})
    state_eqs = [{"lhs": sympy.Derivative(sympy.Function(x.name)(_sym("t")), _sym("t")),
                  "state": x.name, "rhs": _plain(model.f[x])} for x in model.states]
    points = []
    for i, p in enumerate(sol.equilibria):
        points.append({"values": ", ".join(f"${name_latex(x.name)} = {latex(tidy(_plain(v)))}$"
                                           for x, v in p.values.items()),
                       "eigenvalues": ", ".join(f"${_complex(e)}$" for e in p.eigenvalues),
                       "stability": p.stability, "how": p.how, "residual": p.residual,
                       "chosen": p is sol.point})
    lin = sol.linearization
    xs = [x.name for x in model.states]
    jac = [[_plain(lin.A[i, j]) for j in range(lin.A.shape[1])] for i in range(lin.A.shape[0])]
    # each entry: the derivative of f_i (in the symbols) and its value at the point
    entries = []
    for i, xi in enumerate(model.states):
        for j, xj in enumerate(model.states):
            d = sympy.diff(model.f[xi], xj)
            entries.append({"row": xi.name, "column": xj.name, "derivative": _plain(d),
                            "value": jac[i][j]})
    linear = {}
    if sol.linear is not None:               # the linear stages' own sheet of the linear model
        linear = {o["name"]: o for o in sheet_context(sol.linear)["outputs"]}
    outputs = []
    for out in problem.outputs:
        res = sol.linear.outputs.get(out) if sol.linear is not None else None
        outputs.append({"name": out, "sketch": simulation_sketch(sol, out), "unit": None,
                        "difference": sol.differences.get(out),
                        "linear_ode": None if res is None else {
                            "lhs": [sympy.nsimplify(c) for c in res.ode_lhs]},
                        "linear_response": None if res is None else res.response,
                        "y_star": lin.y_star.get(out), "linear": linear.get(out)})
    frictions = [{"name": f.name, "kinetic": f.kinetic, "static": f.static}
                 for f in model.frictions]
    return {
        "title": one_line(problem.title), "number": problem.number,
        "heading": heading(problem.number, one_line(problem.title)),
        "statement": problem.statement,
        "graph": graph_context(lg, problem),
        "given": [[f"${name_latex(name)}$",
                   f"${problem.decimals.get(name) or latex(problem.values[name])}$"]
                  for name in problem.parameter_order if name in problem.values],
        "tree": {"tree": list(lg.tree), "links": list(lg.links), "states": xs,
                 "displacement_states": [x.name for x in model.states
                                         if x.name.split("_")[0] in ("x", "theta", "lambda",
                                                                     "Gamma")
                                         and x not in model.integrals],
                 "integrals": [x.name for x in model.integrals]},
        "laws": laws, "state_equations": state_eqs,
        "inputs": [(name, problem.operating_point.get(name)) for name in model.inputs],
        "points": points, "notes": list(sol.notes),
        "jacobian": {"states": xs, "A": sympy.Matrix(jac) if jac else None, "why": lin.why,
                     "entries": entries,
                     "slopes": [{"element": k, "variable": str(v[0]), "at": tidy(v[1]), "slope": v[2],
                                 "through": problem.element(k).through}
                                for k, v in lin.slopes.items()]},
        "frictions": frictions,
        "simulation": {"method": sol.simulation.method, "rtol": sol.simulation.rtol,
                       "atol": sol.simulation.atol, "t_end": sol.t_end,
                       "events": [(round(t, 9), what) for t, what in sol.simulation.events],
                       "stopped": sol.simulation.stopped},
        "outputs": outputs,
        "energy": energy_context(sol.energy) if getattr(sol, "energy", None) else None,
        "closed": None if sol.closed is None else {
            "kind": sol.closed.kind, "v": _closed_values(sol.closed), "what": sol.closed.what,
            "differences": [(o, d) for o, d in sol.closed_differences.items()]},
    }
