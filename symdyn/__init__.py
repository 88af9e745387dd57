"""symdyn: textbook-quality worked solutions for lumped-parameter system dynamics.

>>> import symdyn
>>> p = symdyn.load_problem("examples/ps3_problem1.toml")   # doctest: +SKIP
>>> sol = symdyn.solve(p)                                     # doctest: +SKIP
>>> sol.output("v_M").response                                # doctest: +SKIP
5 - 5*exp(-2*t/5)
>>> symdyn.check_ode(p, "v_M", "5*v_M' + 2*v_M = F").correct  # doctest: +SKIP
True
"""

from .checker.ode import check_ode
from .checker.response import check_response
from .derivation.analysis import analyze
from .errors import SymdynError
from .model.problem import Problem, ProblemBuilder, load_problem, problem_from_dict
from .presentation import notebook
from .presentation.jsonout import to_json
from .presentation.render import render_solution
from .solution.solve import solve

notebook.register()

__all__ = ["load_problem", "problem_from_dict", "Problem", "ProblemBuilder", "analyze",
           "solve", "check_ode", "check_response", "render_solution", "to_json",
           "SymdynError", "__version__"]
__version__ = "0.1.0"
