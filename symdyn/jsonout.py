"""The JSON result of DESIGN §3 (``symdyn solve --format json``)."""

from __future__ import annotations

import json

import sympy

from .ode import coefficient_strings
from .response import NumericResponse

__all__ = ["to_json", "dumps"]


def _str(e):
    """A response as a sympy string; None for none, and for one that exists
    only numerically (its integral has no closed form)."""
    return None if e is None or isinstance(e, NumericResponse) else sympy.sstr(e)


def to_json(solution):
    """The DESIGN §3 result of a :class:`~symdyn.solution.Solution` as a dict."""
    an = solution.analysis
    system = an.system
    outs = []
    for name, res in solution.outputs.items():
        ode = res.analysis.ode
        lhs = coefficient_strings(system, ode.lhs_poly)
        rhs = {u: coefficient_strings(system, p) for u, p in ode.rhs_poly.items()}
        outs.append({"variable": name, "ode": {"lhs": lhs, "rhs": rhs},
                     "response": _str(res.response),
                     "response_symbolic": _str(res.response_symbolic)})
    ss = an.state_space

    def mat(M):
        return [[sympy.sstr(M[i, j]) for j in range(M.cols)] for i in range(M.rows)]

    return {
        "title": solution.problem.title,
        "order": an.order,
        "state_variables": list(an.state_variables),
        "outputs": outs,
        "state_space": {"states": list(ss.states), "inputs": list(ss.inputs),
                        "A": mat(ss.A), "B": mat(ss.B), "E": mat(ss.E)},
    }


def dumps(solution):
    """The JSON text (indented, key order as DESIGN §3)."""
    return json.dumps(to_json(solution), indent=2, ensure_ascii=False) + "\n"
