"""The problem file's keys about its sheets: ``number`` (its place in a
problem set), the ``[sheet]`` table (what a student's sheet shows) and the
route its derivation takes (``[solve] method`` and ``reduce``).

>>> number_label(3), number_label(" Problem 3b ")
(('Problem 3', None), ('Problem 3b', None))
>>> number_label(True)[1]
'expected a whole number or a string such as "Problem 3", not bool'
"""

from __future__ import annotations

from .elements_reader import nearest

__all__ = ["SHEET_KEYS", "MAX_NUMBER_LENGTH", "SOLVE_METHODS", "number_label", "read_number",
           "read_sheet", "read_route"]

#: ``[solve] method``: the problem's own route (the command line's --method overrides it)
SOLVE_METHODS = ("textbook", "dsolve", "impedance", "energy")

#: The keys of the ``[sheet]`` table.
SHEET_KEYS = ("student_graph",)
#: The longest ``number`` label (``"Problem 3b"``), in characters.
MAX_NUMBER_LENGTH = 40


def number_label(raw):
    """``(label, None)`` for a ``number`` value (a positive whole number ``n``
    is ``"Problem n"``, a short one-line string is itself), or ``(None, fault)``."""
    if isinstance(raw, int) and not isinstance(raw, bool):
        if 1 <= raw <= 10 ** 6:
            return f"Problem {raw}", None
        return None, (f"expected a positive whole number (or a string such as \"Problem 3\"), "
                      f"not {raw}")
    if not isinstance(raw, str):
        return None, (f"expected a whole number or a string such as \"Problem 3\", not "
                      f"{type(raw).__name__}")
    label = raw.strip()
    if not label or not label.isprintable() or len(label) > MAX_NUMBER_LENGTH:
        return None, (f"expected a label of one line, 1 to {MAX_NUMBER_LENGTH} characters "
                      "(such as \"Problem 3\")")
    return label, None


def read_number(reader, raw):
    """The ``number`` key of a problem file, or None (absent, or a fault
    reported through ``reader.fail``)."""
    if raw is None:
        return None
    label, fault = number_label(raw)
    if fault:
        reader.fail(fault, key="number", line=reader.loc.key(None, "number"))
    return label


def read_sheet(reader, raw):
    """``student_graph`` of the ``[sheet]`` table (default False); faults
    through ``reader.fail``, each naming its key."""
    if not isinstance(raw, dict):
        reader.fail("expected a [sheet] table", key="sheet", line=reader.loc.key(None, "sheet"))
        return False
    for k in raw:
        if k not in SHEET_KEYS:
            reader.fail(f"unknown key {k!r}", key=f"sheet.{k}", line=reader.loc.key("sheet", k),
                        hint=nearest(k, SHEET_KEYS, reader))
    graph = raw.get("student_graph", False)
    if not isinstance(graph, bool):
        reader.fail(f"expected true or false, not {graph!r}", key="sheet.student_graph",
                    line=reader.loc.key("sheet", "student_graph"))
        return False
    return graph


def read_route(reader, raw):
    """``{"reduce", "method", "frequency_response"}`` of the ``[solve]`` table
    (a fault to ``reader.fail``)."""
    raw = raw if isinstance(raw, dict) else {}
    flags = {}
    for key in ("reduce", "frequency_response"):
        flags[key] = raw.get(key, False)
        if not isinstance(flags[key], bool):
            reader.fail(f"{key} must be true or false", key=f"solve.{key}",
                        line=reader.loc.key("solve", key))
            flags[key] = False
    method = raw.get("method", "textbook")
    if not isinstance(method, str) or method not in SOLVE_METHODS:
        reader.fail(f"method must be one of {', '.join(SOLVE_METHODS)}", key="solve.method",
                    line=reader.loc.key("solve", "method"))
        method = "textbook"
    return {**flags, "method": method}
