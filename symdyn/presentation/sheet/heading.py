"""The head of a sheet, a key's and a student's alike: its heading (the
problem's number and title) and the rows of its given values."""

from __future__ import annotations

import sympy

from ...model.elements import Source

__all__ = ["given_rows", "heading", "with_number"]


def given_rows(problem):
    """The rows of the given values, as a sheet's "Given" shows them (a
    student's sheet shows the same): parameters (with the text typed, units
    and all), inputs (``shape``, ``amplitude`` and ``smooth``, the input for
    t > 0) and values at 0-."""
    rows = []
    for name in problem.parameter_order:
        if name in problem.values:
            typed = problem.decimals.get(name)
            value = sympy.Float(typed, max(4, len(typed.lstrip("+-0.").split("e")[0])))\
                if typed else problem.values[name]
            rows.append({"name": name, "what": "parameter", "value": value,
                         "typed": problem.units.get((None, f"parameters.{name}"))})
    for el in problem.elements:
        if isinstance(el, Source):
            inp = el.input
            rows.append({"name": el.name, "what": "input", "shape": inp.shape,
                         "amplitude": inp.amplitude, "smooth": inp.smooth_part()})
    for var, val in problem.initial.items():
        rows.append({"name": var, "what": "initial", "value": val,
                     "typed": problem.units.get((None, f"initial.{var}"))})
    return rows


def heading(number, title):
    """A sheet's heading: its title, after its number when it has one
    (``"Problem 3 — Mass and damper"``)."""
    return f"{number} \N{EM DASH} {title}" if number else title


def with_number(ctx, number):
    """A sheet's (or a student sheet's) context with another number (an
    index file's), its heading made again."""
    return dict(ctx, number=number, heading=heading(number, ctx["title"]))
