"""symdyn: textbook-quality worked solutions for lumped-parameter system dynamics.

>>> import symdyn
>>> p = symdyn.load_problem("examples/ps3_problem1.toml")   # doctest: +SKIP
>>> sol = symdyn.solve(p)                                     # doctest: +SKIP
>>> sol.output("v_M").response                                # doctest: +SKIP
5 - 5*exp(-2*t/5)
>>> symdyn.check_ode(p, "v_M", "5*v_M' + 2*v_M = F").correct  # doctest: +SKIP
True
"""

from ._lazy import lazy
from .derivation.analysis import analyze
from .errors import SymdynError
from .model.problem import Problem, ProblemBuilder, load_problem, problem_from_dict
from .presentation import notebook
from .solution.solve import solve

notebook.register()

#: the rest of the public API, imported on first use (``import symdyn`` stays quick)
_LATER = {"check_ode": lazy("symdyn.checker.ode"),
          "check_response": lazy("symdyn.checker.response"),
          "render_solution": lazy("symdyn.presentation.render"),
          "to_json": lazy("symdyn.presentation.jsonout")}


def __getattr__(name):
    if name in _LATER:
        return getattr(_LATER[name], name)
    raise AttributeError(f"module 'symdyn' has no attribute {name!r}")

__all__ = ["load_problem", "problem_from_dict", "Problem", "ProblemBuilder", "analyze",
           "solve", "check_ode", "check_response", "render_solution", "to_json",
           "SymdynError", "__version__"]
__version__ = "0.1.0"
