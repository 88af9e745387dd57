"""Problems built in Python code (:class:`ProblemBuilder`), validated exactly
like a problem file."""

from __future__ import annotations

__all__ = ["ProblemBuilder"]


class ProblemBuilder:
    """Build a problem in Python code; validated exactly like a file.

    >>> b = ProblemBuilder("Mass and damper", "A step force.")
    >>> b.parameter("M", 5).parameter("b", 2).parameter("F", 10)  # doctest: +ELLIPSIS
    <...>
    >>> b.element("force_source", "F", ["g", "1"], input="step")  # doctest: +ELLIPSIS
    <...>
    >>> b.element("mass", "M", ["1"]).element("damper", "b", ["1", "g"])  # doctest: +ELLIPSIS
    <...>
    >>> p = b.output("v_M").build()
    >>> p.outputs
    ('v_M',)
    """

    def __init__(self, title="", statement=""):
        self.data = {"title": title, "statement": statement, "parameters": {},
                     "element": [], "initial": {}, "solve": {"outputs": []}}

    def parameter(self, name, value=None):
        """Declare a parameter (``value`` None keeps it symbolic)."""
        self.data["parameters"][name] = name if value is None else value
        return self

    def element(self, kind, name, nodes, **keys):
        """Add an element: ``kind``, ``name``, ``nodes`` and any DESIGN §2 keys."""
        self.data["element"].append({"kind": kind, "name": name, "nodes": list(nodes), **keys})
        return self

    def initial(self, variable, value):
        self.data["initial"][variable] = value
        return self

    def output(self, *names):
        self.data["solve"]["outputs"].extend(names)
        return self

    def build(self):
        from .problem import problem_from_dict
        return problem_from_dict(self.data)
