"""symdyn: textbook-quality worked solutions for lumped-parameter system dynamics.

>>> import symdyn
>>> p = symdyn.load_problem("examples/ps3/problem1.toml")   # doctest: +SKIP
>>> sol = symdyn.solve(p)                                     # doctest: +SKIP
>>> sol.output("v_M").response                                # doctest: +SKIP
5 - 5*exp(-2*t/5)
>>> symdyn.check_ode(p, "v_M", "5*v_M' + 2*v_M = F").correct  # doctest: +SKIP
True
"""

import importlib
import sys

#: the public API, imported on first use: ``import symdyn`` (and the command
#: line's start, ``symdyn --version`` or ``--help``) loads no sympy
_WHERE = {"analyze": "symdyn.derivation.analysis",
          "SymdynError": "symdyn.errors",
          "Problem": "symdyn.model.problem",
          "ProblemBuilder": "symdyn.model.builder",
          "load_problem": "symdyn.model.problem",
          "problem_from_dict": "symdyn.model.problem",
          "solve": "symdyn.solution.solve",
          "check_ode": "symdyn.checker.ode",
          "check_response": "symdyn.checker.response",
          "render_solution": "symdyn.presentation.writers.render",
          "to_json": "symdyn.presentation.writers.json_result",
          "to_control": "symdyn.frequency.interop",
          "to_scipy": "symdyn.frequency.interop"}


def _register_display():
    """The records' notebook display (:mod:`symdyn.presentation.writers.notebook`)
    and a solution's ``to_control()`` and ``to_scipy()`` (:mod:`symdyn.frequency.interop`)."""
    importlib.import_module("symdyn.presentation.writers.notebook").register()
    importlib.import_module("symdyn.frequency.interop").register()


def __getattr__(name):
    if name in _WHERE:
        value = getattr(importlib.import_module(_WHERE[name]), name)
        _register_display()       # the records show themselves once the API is in use
        globals()[name] = value
        return value
    raise AttributeError(f"module 'symdyn' has no attribute {name!r}")


if "IPython" in sys.modules:      # in a notebook: every record displays, however imported
    _register_display()


__all__ = ["load_problem", "problem_from_dict", "Problem", "ProblemBuilder", "analyze",
           "solve", "check_ode", "check_response", "render_solution", "to_json",
           "to_control", "to_scipy", "SymdynError", "__version__"]
from .version import __version__  # noqa: E402
