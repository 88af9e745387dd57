"""symdyn: textbook-quality worked solutions for lumped-parameter system dynamics.

>>> import symdyn
>>> p = symdyn.load_problem("examples/ps3_problem1.toml")   # doctest: +SKIP
>>> sol = symdyn.solve(p)                                     # doctest: +SKIP
>>> sol.output("v_M").response                                # doctest: +SKIP
5 - 5*exp(-2*t/5)
"""

from .derivation.analysis import analyze
from .errors import SymdynError
from .presentation.jsonout import to_json
from .model.problem import Problem, ProblemBuilder, load_problem, problem_from_dict
from .solution.solve import solve

__all__ = ["load_problem", "problem_from_dict", "Problem", "ProblemBuilder", "analyze",
           "solve", "to_json", "SymdynError", "__version__"]
__version__ = "0.1.0"
