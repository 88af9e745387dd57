"""The head of a sheet, a key's and a student's alike: its heading (the
problem's number and title) and the rows of its given values."""

from __future__ import annotations

import re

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


#: a number's numeral: ``3``, ``3b``, ``3.9``
_NUMERAL = r"\d+(?:\.\d+)*[A-Za-z]?"
#: the number ends here (``Problem 10``, ``Problem 1b``, ``Problem 1.5`` are not ``Problem 1``),
#: then the punctuation that parts it from the rest (a colon, full stop, closing
#: parenthesis, comma or dash, before a space or the end), then spaces
_AFTER = r"(?![A-Za-z0-9]|\.\d)(\s*[:.),\u2013\u2014-](?=\s|$))?\s*"


def _own_number(number, title):
    """How many characters at the head of ``title`` are a number that the
    sheet's ``number`` makes redundant, with the punctuation after it (0 when
    none). That is, the title begins with

    * the sheet's number itself, letter case and spacing aside, before
      punctuation, a space or the end (``"Problem 1: Mass"``, ``"problem 1
      Mass"``, ``"Problem 1"`` numbered ``"Problem 1"``);
    * a number of its kind, its word(s) and another numeral, before
      punctuation or the end (``"Problem 2: Mass"`` numbered ``"Problem 1"``
      by an index that renumbered the set: the sheet's number replaces it);
    * its numeral alone before punctuation (``"1. Mass"`` numbered
      ``"Problem 1"``);
    * a label that ends with the sheet's number, before a colon (``"Problem
      Set 3, Problem 1: Mass"``: the set is the index's title, the number the
      sheet's).

    A title that only mentions a number later is kept as it is (``"Problem
    Set 3"``, ``"Mass of Problem 1"``)."""
    words = number.split()
    exact = r"\s+".join(map(re.escape, words))
    label = re.match(rf"[^:]*?[\s,;]{exact}\s*:\s*", title, flags=re.I)
    if label:
        return label.end()
    heads = [(exact, False)]                    # (pattern, punctuation needed)
    if re.fullmatch(_NUMERAL, words[-1]):
        if len(words) > 1:
            heads.append((r"\s+".join(map(re.escape, words[:-1])) + r"\s+" + _NUMERAL, True))
        heads.append((re.escape(words[-1]), True))
    for head, punctuation in heads:
        m = re.match(rf"(?:{head}){_AFTER}", title, flags=re.I)
        if m and (m.group(1) or m.end() == len(title)
                  or (not punctuation and m.group(0)[-1].isspace())):
            return m.end()
    return 0


def heading(number, title):
    """A sheet's heading: its title, after its number when it has one
    (``"Problem 3 — Mass and damper"``). A title that itself begins with a
    number of the kind (an older file's ``"Problem 3: Mass and damper"``)
    prints the number once, the sheet's: ``"Problem 3 — Mass and damper"``;
    a title that is only its number is the number alone."""
    if not number:
        return title
    number = " ".join(str(number).split())
    rest = title[_own_number(number, title):].strip()
    return f"{number} \N{EM DASH} {rest}" if rest else number


def with_number(ctx, number):
    """A sheet's (or a student sheet's) context with another number (an
    index file's), its heading made again."""
    return dict(ctx, number=number, heading=heading(number, ctx["title"]))
