"""Formulas that stay on the page: long sums broken at + and -, long products
and fractions opened around their widest sum, each line within a width in
points (measured by :func:`symdyn.presentation.text.texwidth.tex_width`).

A formula that cannot be set in :data:`MAX_LINES` lines of the text width
(it needs more, or it holds a part no break can shorten: an exponent, a root,
a denominator wider than a line) is *too long to be useful on paper*: the
filters print :data:`TOO_LONG` (in a sentence :data:`TOO_LONG_INLINE`) in its
place, which states that threshold; the sheet's JSON result keeps it whole.

>>> a, b = sympy.symbols("a b")
>>> fit_lines(a + b, 300)
['a + b']
"""

from __future__ import annotations

import sympy

from .printer import latex
from .texwidth import TEXT_WIDTH, tex_width

__all__ = ["MAX_LINES", "TOO_LONG", "TOO_LONG_INLINE", "fit_lines", "fit_pieces", "pieces",
           "fits", "aligned", "ROW_WIDTH", "SIDE_WIDTH", "QUAD", "MAX_SET_TERMS", "TooLong",
           "unsettable"]

#: most display lines one formula may take on a sheet (the threshold of "too long")
MAX_LINES = 8
#: what a sheet prints for a formula longer than that (math mode, any dialect)
TOO_LONG = (f"\\text{{(too long to set in {MAX_LINES} lines of the page: "
            "kept in the JSON result)}")
#: the same, short, for a formula inside a sentence
TOO_LONG_INLINE = f"\\text{{(too long to set in {MAX_LINES} lines: in the JSON result)}}"
QUAD = 11.0                     #: the indentation of a continuation line, pt
#: the width a formula may take in a display row beside its left side, pt
ROW_WIDTH = 0.97 * TEXT_WIDTH - 110
#: the width one side of an equation may take in a row of a list of equations
#: (left side, right side and label share the line: align* makes each column as
#: wide as its widest row), pt
SIDE_WIDTH = 0.45 * TEXT_WIDTH
_SAFETY = 0.92                  # the estimate's margin of error
#: A sum of more terms than this is never set: each term with its sign takes
#: at least 15 pt (one glyph and a spaced + or -), and MAX_LINES lines of the
#: text width hold about 250 such terms; deciding it before printing saves a
#: sheet of a numeric chain of 8 masses printing 44,000 symbolic terms only
#: to find them too long.
MAX_SET_TERMS = 400


class TooLong:
    """A coefficient of more than :data:`MAX_SET_TERMS` terms, in a sheet's
    record in place of the expression (which the JSON result keeps): the
    filters print :data:`TOO_LONG` for a formula that holds one."""

    def __init__(self, terms):
        self.terms = terms

    def __repr__(self):
        return f"TooLong({self.terms})"


def unsettable(coeffs):
    """True when one of ``coeffs`` is too long to set whatever the width (a
    :class:`TooLong`, or a sum of more than :data:`MAX_SET_TERMS` terms)."""
    return any(isinstance(c, TooLong) or (isinstance(c, sympy.Add) and len(c.args) > MAX_SET_TERMS)
               for c in coeffs)


def fits(text, width):
    """Whether LaTeX ``text`` fits in ``width`` pt (with the estimate's margin)."""
    return tex_width(text) <= width * _SAFETY


def _parens(inner_lines):
    big = any("\\frac" in x or "\\sqrt" in x for x in inner_lines)
    return ("\\Bigl(", "\\Bigr)") if big else ("\\bigl(", "\\bigr)")


def pieces(expr):
    """``[(sign, body_latex, body_expr)]``: the terms of a sum, in print order."""
    if isinstance(expr, (list, tuple)):        # terms already in their order
        terms = list(expr)
    else:
        if not isinstance(expr, sympy.Basic):       # a plain number
            expr = sympy.Integer(expr) if isinstance(expr, int) else sympy.Float(expr)
        terms = expr.as_ordered_terms() if isinstance(expr, sympy.Add) else [expr]
    out = []
    for t in terms:
        neg = t.could_extract_minus_sign()
        body = -t if neg else t
        out.append(("-" if neg else "+", latex(body), body))
    return out


def _open_term(body, width):
    """Lines of one term too wide for a line, opened around its widest sum:
    ``prefix \\bigl( ... \\bigr) suffix``; None when it cannot be."""
    if isinstance(body, sympy.Mul):
        num, den = sympy.fraction(body)
        factors = sympy.Mul.make_args(num)
        sums = [f for f in factors if isinstance(f, sympy.Add)]
        if not sums:
            return None
        big = max(sums, key=lambda f: len(latex(f)))
        prefix = latex(sympy.Mul(*[f for f in factors if f is not big], evaluate=False) / den) \
            if (len(factors) > 1 or den != 1) else ""
        if prefix == "1":
            prefix = ""
        return _wrapped(prefix, big, "", width)
    if isinstance(body, sympy.Add):
        return fit_pieces(pieces(body), width)
    return None


def _wrapped(prefix, inner, suffix, width):
    """``prefix ( inner ) suffix`` over lines, the inner sum broken."""
    pw = tex_width(prefix) + tex_width(suffix) + 12
    if pw > width * 0.6:
        return None
    lines = fit_pieces(pieces(inner), width - pw)
    if lines is None or len(lines) > MAX_LINES:
        return None
    lo, lc = _parens(lines)
    # lines inside the parentheses indented once more than the terms around them
    lines = [lines[0]] + [f"\\quad {x}" for x in lines[1:]]
    lines[0] = f"{prefix} {lo}{lines[0]}".strip()
    lines[-1] = f"{lines[-1]}{lc} {suffix}".rstrip()
    return lines if all(fits(x, width + QUAD) for x in lines) else None


def fit_pieces(items, width, first=None):
    """Pack signed pieces ``[(sign, body_latex, body_expr_or_None)]`` into lines
    of at most ``width`` pt (the first line ``first`` pt, default ``width``);
    a piece wider than a line is opened (:func:`_open_term`) or, with
    ``body_expr`` a pair ``(coefficient_sum, operand_latex)``, broken inside
    its parentheses. None when some piece cannot be made to fit."""
    if not items:
        return ["0"]
    lines, cur = [], ""
    limit = first if first is not None else width
    for i, (sgn, body, expr) in enumerate(items):
        lead = ("-" if sgn == "-" else "") if i == 0 else f"{sgn} "
        joint = " " if cur else ""
        if fits(cur + joint + lead + body, limit):
            cur = cur + joint + lead + body
            continue
        if cur and fits(lead + body, width):
            lines.append(cur)
            cur, limit = lead + body, width
            continue
        # too wide for any line: open it
        if isinstance(expr, tuple):
            coeff, operand = expr
            if isinstance(coeff, sympy.Add):
                sub = _wrapped("", coeff, operand, width - QUAD)
            else:
                sub = _open_term(coeff, width - QUAD - tex_width(operand))
                if sub is not None:
                    sub[-1] = f"{sub[-1]} {operand}".rstrip()
        else:
            sub = _open_term(expr, width - QUAD) if expr is not None else None
        if sub is None:
            return None
        if cur:
            lines.append(cur)
        sub[0] = lead + sub[0]
        lines += sub[:-1]
        cur, limit = sub[-1], width
    lines.append(cur)
    return lines


def fit_lines(expr, width):
    """The lines of a sum (or any expression) within ``width`` pt, or None
    when it is too long (more than :data:`MAX_LINES` lines, or unbreakable)."""
    lines = fit_pieces(pieces(expr), width)
    if lines is None or len(lines) > MAX_LINES:
        return None
    return lines


def aligned(lines):
    """Lines as one block usable inside any math (``aligned``, top-aligned)."""
    if len(lines) == 1:
        return lines[0]
    return ("\\begin{aligned}[t] &" + " \\\\ &\\quad ".join(lines) + " \\end{aligned}")
