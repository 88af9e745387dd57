"""Checking a student's order of the system (``symdyn check --order N``).

The order is the number of independent energy-storage elements: the states of the
normal tree (:mod:`symdyn.checker.storage`). A wrong count is explained from the
graph: which storage elements there are, and why a dependent one does not count.

>>> from symdyn.model.problem import problem_from_dict
>>> p = problem_from_dict({"parameters": {"M": 5, "b": 2, "K": 3, "F": 1}, "element": [
...     {"kind": "force_source", "name": "F", "nodes": ["g", "1"], "input": "step"},
...     {"kind": "mass", "name": "M", "nodes": ["1"]},
...     {"kind": "spring", "name": "K", "nodes": ["1", "g"]},
...     {"kind": "damper", "name": "b", "nodes": ["1", "g"]}]})
>>> check_order(p, "2").text()
'correct'
>>> print(check_order(p, "1").findings[0].kind)
order
"""

from __future__ import annotations

from ..errors import ExpressionError
from .storage import structure
from .verdict import Finding, Verdict

__all__ = ["check_order", "read_order"]


def read_order(text):
    """The integer a student wrote for the order.

    Raises
    ------
    ExpressionError
        When it is no non-negative whole number.
    """
    s = str(text).strip()
    if not s.isdigit() or len(s) > 4:
        raise ExpressionError(f"the order: {s[:40]!r} is not a whole number (write e.g. 2)")
    return int(s)


def check_order(problem, text):
    """Check the order ``text`` (a whole number) of a problem's system."""
    given = read_order(text)
    st = structure(problem)
    n = st.order
    if given == n:
        return Verdict(None, "order", [])
    names = [f"{st.storage[x].element.name}: {x}" for x in st.states]
    dependent = [x for x in st.storage if x not in st.states]
    why = [st.why_dependent(x) for x in dependent]
    why = [w[0].upper() + w[1:] + "." for w in why if w]
    listing = f" ({', '.join(names)})" if names else ""
    counted = ""
    if dependent and given == n + len(dependent):
        counted = f" You counted {', '.join(st.storage[x].element.name for x in dependent)} too."
    message = (f"The system is of order {n}, not {given}: it has {n} independent "
               f"energy-storage element{'s' * (n != 1)}{listing}.{counted}"
               + "".join(f" {w}" for w in why))
    hint = f"The order is not {given}." + (
        " Count only the energy-storage elements that are independent." * bool(dependent))
    return Verdict(None, "order", [Finding("order", message, term="order", expected=str(n),
                                           given=str(given), hint=hint)])
