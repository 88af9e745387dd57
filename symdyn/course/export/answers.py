"""The answers of one solved variant, as every platform asks for them.

Symbolic answers (graded by the checker): each output's input-output ODE,
its response for t > 0 and its transfer function from each input, in the
notation ``symdyn check`` reads. Numeric answers (graded within a
tolerance by any platform): the ODE's coefficients at the variant's values
with the highest derivative's coefficient 1, the values at 0+, and the key
figures (:data:`~symdyn.model.variants.KEY_FIGURES`).

Everything is plain data (floats and strings), from the same engine as the
sheets: :func:`~symdyn.solution.solve.solve`, the ODE's coefficients and the
0+ values of its result, :func:`~symdyn.course.variants.key_figure_values`.
"""

from __future__ import annotations

import math
from pathlib import Path

import sympy

from ...model.roles import variable_unit
from ...model.variants import KEY_FIGURES
from ...solution.solve import solve
from ..variants import key_figure_values, ode_text

__all__ = ["variant_answers", "tolerance", "SYMBOLIC_KINDS", "RELATIVE_TOLERANCE", "FIGURE_LABELS"]

#: The symbolic answers of an output, in the order a question asks them.
SYMBOLIC_KINDS = ("ode", "response", "transfer_function")
#: The relative tolerance of a numeric answer (the sheets print 3 to 4 figures).
RELATIVE_TOLERANCE = 0.01
#: The absolute tolerance of an answer whose right value is 0.
ZERO_TOLERANCE = 1e-3

_FIGURE_UNITS = {"zeta": "", "wn": "rad/s", "wd": "rad/s", "tau": "s", "overshoot": "%",
                 "peak_time": "s", "settling_time": "s"}
#: What a question calls each key figure (KEY_FIGURES says what it is).
FIGURE_LABELS = {"zeta": "the damping ratio zeta", "wn": "the natural frequency omega_n",
                 "wd": "the damped natural frequency omega_d",
                 "tau": "the slowest time constant tau", "final": "the final value",
                 "overshoot": "the overshoot (percent of the step; 0 when the response does not "
                              "pass its final value)",
                 "peak_time": "the time of the peak", "settling_time": "the 2 % settling time"}


def tolerance(value):
    """The absolute tolerance of a numeric answer ``value``: 1 % of it, or
    :data:`ZERO_TOLERANCE` for 0.

    >>> tolerance(250.0), tolerance(0.0)
    (2.5, 0.001)
    """
    return abs(value) * RELATIVE_TOLERANCE if value != 0 else ZERO_TOLERANCE


def _expr(c):
    """An ODE coefficient (an int or a sympy expression, never text) as sympy."""
    return sympy.Integer(c) if isinstance(c, int) else c


def _number(expr, subs):
    """A float of an expression at the values, or None when it is not a real number."""
    try:
        z = complex(sympy.N(_expr(expr).xreplace(subs), 17))
    except (TypeError, ValueError):
        return None
    if z.imag != 0 or not math.isfinite(z.real):
        return None
    return z.real


def _deriv(name, k):
    return name + "'" * k


def _transfer_text(res, u, subs):
    """``G(s) = (N)/(D)`` at the values, in the notation ``check --transfer-function`` reads."""
    s = sympy.Symbol("s")
    ode = res.analysis.ode
    num = sum((_expr(c).xreplace(subs) * s ** k
               for k, c in enumerate(ode.rhs.get(u, []))), sympy.S.Zero)
    den = sum((_expr(c).xreplace(subs) * s ** k for k, c in enumerate(ode.lhs)),
              sympy.S.Zero)
    return f"G(s) = ({sympy.sstr(sympy.expand(num))})/({sympy.sstr(sympy.expand(den))})"


def _numbers(res, name, unit, subs):
    """The numeric answers of one output: ``[{key, label, value, tolerance, unit}]``."""
    out = []

    def add(key, label, value, u=""):
        if value is not None and math.isfinite(value):
            value = 0.0 if value == 0 else value
            out.append({"key": key, "label": label, "value": value,
                        "tolerance": tolerance(value), "unit": u})

    ode = res.analysis.ode
    lhs = [_number(c, subs) for c in ode.lhs]
    n = len(lhs) - 1
    lead = lhs[-1]
    if lead:
        top = _deriv(name, n)
        for k in range(n):
            if lhs[k] is not None:
                add(f"a{k}", f"the coefficient of {_deriv(name, k)} in the ODE (with {top} "
                    "written with coefficient 1)", lhs[k] / lead)
        for u, cs in ode.rhs.items():
            for k, c in enumerate(cs):
                v = _number(c, subs)
                if v is not None and v != 0:
                    add(f"b{k}_{u}", f"the coefficient of {_deriv(u, k)} on the right-hand side "
                        f"of the ODE (with {top} written with coefficient 1)", v / lead)
    for k, v in enumerate(res.initial):
        du = unit if k == 0 else (f"{unit}/s^{k}" if k > 1 else f"{unit}/s") if unit else ""
        add(f"initial{k}", f"{_deriv(name, k)}(0+)", _number(v, subs), du)
    figures = key_figure_values(res)
    for key in KEY_FIGURES:
        u = unit if key == "final" else _FIGURE_UNITS.get(key, "")
        add(key, FIGURE_LABELS[key], figures.get(key), u)
    return out


def variant_answers(problem, *, sheet=False):
    """``{"title", "statement", "answers": {output: {...}}, "sheet": {name: text}}``
    of a linear problem (a variant's): per output its ``unit``, the symbolic
    answers (``ode``, ``response``, ``transfer``: ``[{input, text}]``) and the
    numeric ones (``numbers``); with ``sheet`` its worked solution in
    Markdown and the figures it links (``{file name: text}``)."""
    sol = solve(problem)
    subs = problem.substitutions
    answers = {}
    for name, res in sol.outputs.items():
        unit = variable_unit(problem, name) or ""
        transfer = [{"input": u, "text": _transfer_text(res, u, subs)}
                    for u in res.analysis.ode.rhs if res.analysis.ode.rhs[u]]
        answers[name] = {
            "unit": unit,
            "ode": ode_text(res, problem),
            "response": None if res.response is None else sympy.sstr(res.response),
            "transfer": transfer,
            "numbers": _numbers(res, name, unit, subs),
        }
    out = {"title": problem.title, "statement": problem.statement, "answers": answers}
    if sheet:
        from ...presentation.writers.render import render_solution
        stem = Path(problem.file).stem if problem.file else "problem"
        files = render_solution(sol, "md", output=f"{stem}.md", checks=False)
        out["sheet"] = {Path(p).name: (t if isinstance(t, str) else t.decode("utf-8"))
                        for p, t in files.items() if p is not None}
    return out
