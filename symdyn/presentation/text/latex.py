"""LaTeX as a textbook prints it: the sheet's one ``LatexPrinter`` subclass
(:mod:`symdyn.presentation.text.printer`, re-exported here) and the Jinja filters
that print a sheet's formulas with it, displays broken to fit the page
(:mod:`symdyn.presentation.text.pagefit`).

* variables ``v_M``, ``Omega_J``, ``T_b1`` print as :math:`v_{M}`,
  :math:`\\Omega_{J}`, :math:`T_{b_{1}}`; the functions of ``t`` print
  without ``(t)``;
* derivatives print as ``\\frac{d v_{M}}{dt}`` (or dots, ``style="dot"``);
* floats print with 4 significant figures, exact numbers stay exact;
* ``Heaviside(t)`` (t > 0) prints as 1.

>>> import sympy
>>> latex(sympy.Symbol("b1") * sympy.Symbol("Omega_J"))
'\\\\Omega_{J} b_{1}'
"""

from __future__ import annotations

import re

import sympy

from .pagefit import (QUAD, ROW_WIDTH, SIDE_WIDTH, TOO_LONG, TOO_LONG_INLINE, aligned, fit_lines,
                      fit_pieces, fits, unsettable)
from .response_terms import textbook_terms
from .texwidth import TEXT_WIDTH, tex_width
from .printer import GREEK_NAMES, SheetPrinter, dot_latex, latex, name_latex, number, text_math

__all__ = ["SheetPrinter", "latex", "name_latex", "number", "dot_latex", "term_list_latex",
           "text_math", "GREEK_NAMES", "LINE", "FILTERS", "ode_latex", "ode_lines",
           "deriv_latex", "port_latex", "ref_latex", "sub_latex", "given_latex", "matrix_latex",
           "vector_latex", "terms_latex", "impulses_latex", "root_latex", "char_eq_lines",
           "response_lines", "transfer_lines", "fitted_latex", "poly_lines"]


def _needs_parens(c):
    return isinstance(c, sympy.Add) and len(c.args) > 1


def _term_pieces(terms):
    """``[(coefficient, operand_latex)]`` as signed pieces for
    :func:`symdyn.presentation.text.pagefit.fit_pieces`."""
    out = []
    for coeff, operand in terms:
        coeff = sympy.Integer(coeff) if isinstance(coeff, int) else coeff
        if coeff == 0:
            continue
        neg = coeff.could_extract_minus_sign() and not _needs_parens(coeff)
        c = -coeff if neg else coeff
        if operand:
            if c == 1:
                body, expr = operand, None
            elif _needs_parens(c):
                body, expr = f"\\left({latex(c)}\\right) {operand}", (c, operand)
            else:
                body, expr = f"{latex(c)} {operand}", (c, operand)
        else:
            body, expr = latex(c), c
        out.append(("-" if neg else "+", body, expr))
    return out


def term_list_latex(terms, width=None):
    """Join ``[(coefficient, operand_latex)]`` in the given order, with signs.

    ``operand_latex`` may be "" (a pure coefficient). With ``width`` (pt) the
    result is a list of lines that fit that width
    (:func:`symdyn.presentation.text.pagefit.fit_pieces`: as many as it takes, each
    coefficient in at most :data:`symdyn.presentation.text.pagefit.MAX_LINES`), or
    None when a coefficient is too long for the page.

    >>> term_list_latex([(sympy.Integer(5), r"\\dot{v}"), (sympy.Integer(-2), "v")])
    '5 \\\\dot{v} - 2 v'
    """
    if width is not None and unsettable(c for c, _ in terms):
        return None
    items = _term_pieces(terms)
    if width is None:
        if not items:
            return "0"
        return " ".join((("-" if s == "-" else "") if i == 0 else f"{s} ") + b
                        for i, (s, b, _) in enumerate(items))
    return fit_pieces(items, width)


# --- the pieces of a sheet: the Jinja filters ---------------------------------
#
# The sheet's context (:mod:`symdyn.presentation.sheet.content`) holds sympy objects,
# names and plain records; these functions print them, and render.py
# registers them (:data:`FILTERS`) in its one Environment.

LINE = 0.97 * TEXT_WIDTH   #: the width of a display line, pt (a little under the text width)


def fitted_latex(expr, **settings):
    """The ``latex`` filter: :func:`latex` (with the printer's ``settings``,
    e.g. ``fold_short_frac``), and a formula wider than a display
    row's side (:data:`symdyn.presentation.text.pagefit.SIDE_WIDTH`)
    broken into a top-aligned block of lines; a short sentence for one too long
    for the page (it may stand inside a sentence)."""
    text = latex(expr, **settings)
    if not isinstance(expr, sympy.Basic) or isinstance(expr, sympy.Eq) or fits(text, SIDE_WIDTH):
        return text
    lines = fit_lines(expr, SIDE_WIDTH)
    return TOO_LONG_INLINE if lines is None else aligned(lines)


def deriv_latex(name, k):
    """``d^k y / dt^k`` of a named function.

    >>> deriv_latex("v_M", 2)
    '\\\\frac{d^{2} v_{M}}{dt^{2}}'
    """
    y = name_latex(name)
    if k == 0:
        return y
    if k == 1:
        return f"\\frac{{d {y}}}{{dt}}"
    return f"\\frac{{d^{{{k}}} {y}}}{{dt^{{{k}}}}}"


def sub_latex(name, sub):
    """A name with one more subscript, braced (``{v_{M}}_h``): no double subscript."""
    return f"{{{ref_latex(name)}}}_{sub}"


def port_latex(element, port):
    """Port k of a two-port: ``{G}_{(1)}``, braced so that a subscripted name
    (``T_{r}``) takes the port number without a double subscript."""
    return sub_latex(element, f"{{({port})}}")


def ref_latex(ref):
    """A name, or a two-port's port (``{"element": G, "port": 1}``)."""
    if isinstance(ref, dict):
        return port_latex(ref["element"], ref["port"])
    return name_latex(ref)


def given_latex(v):
    """A given value: exact as given; very large or small ones in powers of ten."""
    if v.is_Rational and v != 0 and (abs(v) >= 10 ** 6 or abs(v) < sympy.Rational(1, 10 ** 4)):
        return number(v, 6)
    return latex(v)


_UNIT_NAMES = {"µ": "\\mu ", "μ": "\\mu ", "Ω": "\\Omega", "°": "^{\\circ}"}


def unit_latex(unit):
    """A unit as typed (``"N*s/m"``, ``"kg*m^2"``, ``"uF"``, ``"m/s"``) in upright
    LaTeX: ``\\mathrm{N\\cdot s/m}``, ``\\mathrm{kg\\cdot m^{2}}``, ``\\mathrm{\\mu F}``.

    >>> print(unit_latex("kg*m^2"))
    \\mathrm{kg\\cdot m^{2}}
    """
    out = []
    for tok in re.findall(r"[A-Za-zµμΩ°]+|\^\s*\(?\s*[+-]?\d+\s*\)?|[*·/()]|\d+|\s+", unit):
        if tok[0] == "^":
            out.append("^{" + re.sub(r"[\s()]", "", tok[1:]) + "}")
        elif tok in ("*", "·") or tok.isspace():
            if out and out[-1] != "\\cdot ":
                out.append("\\cdot ")
        elif tok[0].isalpha() or tok[0] in "µμΩ°":
            if len(tok) > 1 and tok[0] in "uµμ" and tok[1:] in ("F", "H", "m", "s", "A", "V", "W",
                                                                "g", "L", "Pa", "N"):
                tok = "\\mu " + tok[1:]
            if tok.endswith("ohm") and len(tok) <= 4:
                tok = tok[:-3] + "Ω"
            out.append("".join(_UNIT_NAMES.get(c, c) for c in tok))
        else:
            out.append(tok)
    return "\\mathrm{" + "".join(out).strip() + "}"


def quantity_latex(q):
    """A value as the author typed it, with its unit: ``5\\ \\mathrm{kg}``."""
    num = q.number
    m = re.fullmatch(r"([+-]?[0-9.]+)[eE]([+-]?[0-9]+)", num)
    if m:
        num = f"{m.group(1)} \\times 10^{{{int(m.group(2))}}}"
    elif "/" in num:
        a, b = num.split("/")
        num = f"{'-' if a.startswith('-') else ''}\\frac{{{a.lstrip('+-')}}}{{{b}}}"
    return f"{num}\\ {unit_latex(q.unit)}"


def matrix_latex(M, **settings):
    """A sympy Matrix as a ``bmatrix`` (``[\\ ]`` when empty); ``settings``
    as the printer's (``order="none"``: each entry's terms as they are)."""
    if M.rows == 0 or M.cols == 0:
        return "[\\ ]"
    rows = [" & ".join(latex(x, **settings) for x in M.row(i)) for i in range(M.rows)]
    return "\\begin{bmatrix} " + " \\\\ ".join(rows) + " \\end{bmatrix}"


def vector_latex(names, dot=False):
    """A column of names (with ``dot``, of their derivatives) as a ``bmatrix``."""
    if not names:
        return "[\\ ]"
    show = dot_latex if dot else name_latex
    return "\\begin{bmatrix} " + " \\\\ ".join(show(n) for n in names) + " \\end{bmatrix}"


def terms_latex(terms):
    """``[(coefficient, name, k)]`` joined with signs, ``k`` dots on the name."""
    return term_list_latex([(c, dot_latex(y, k) if k else (name_latex(y) if y else ""))
                            for c, y, k in terms])


def impulses_latex(terms):
    """``[(j, weight)]`` of ``sum weight delta^(j)(t)`` joined with signs:
    ``\\frac{5}{3} \\delta(t) + 2 \\delta'(t)``."""
    def op(j):
        return "\\delta" + ("'" * j if j <= 2 else f"^{{({j})}}") + "(t)"
    return term_list_latex([(w, op(j)) for j, w in terms])


def root_latex(root):
    """A root record: ``{"value": a, "imag": b}`` prints ``a \\pm b\\ j`` (b None: real)."""
    if root.get("imag") is None:
        return fitted_latex(root["value"])
    return f"{fitted_latex(root['value'])} \\pm {fitted_latex(root['imag'])}\\ j"


def ode_latex(y, lhs, rhs, width=None):
    """``(lhs_lines, rhs_lines)`` of an input-output ODE, derivatives descending:
    one line each, or with ``width`` (pt) lines of that width when the whole
    does not fit in one (None for a side too long for the page)."""
    left = [(lhs[k], deriv_latex(y, k)) for k in range(len(lhs) - 1, -1, -1)]
    right = []
    for u, cs in rhs.items():
        right += [(cs[k], deriv_latex(u, k)) for k in range(len(cs) - 1, -1, -1)]
    if width is not None and unsettable(c for c, _ in left + right):
        return term_list_latex(left, width), term_list_latex(right, width)
    whole_l, whole_r = term_list_latex(left), term_list_latex(right)
    if width is None or fits(f"{whole_l} = {whole_r}", width):
        return [whole_l], [whole_r]
    return term_list_latex(left, width), term_list_latex(right, width)


_EQ = 12.0          # "= " at the head of a line, pt


def _block(head, lines):
    """Aligned rows ``head &= line0``, then ``&\\quad line1`` ... (or the too-long sentence)."""
    if lines is None:
        return [f"{head} &= {TOO_LONG}"]
    return [f"{head} &= {lines[0]}"] + [f"&\\quad {x}" for x in lines[1:]]


def ode_lines(ode, width=LINE):
    """Lines of an aligned display of an ODE record (``output``, ``lhs``,
    ``rhs``): one line when it fits ``width`` pt, else each side broken."""
    lhs_lines, rhs_lines = ode_latex(ode["output"], ode["lhs"], ode["rhs"], width - QUAD - _EQ)
    if lhs_lines is None or rhs_lines is None:
        return [f"&{TOO_LONG}"]
    if len(lhs_lines) == 1 and len(rhs_lines) == 1 and \
            fits(f"{lhs_lines[0]} = {rhs_lines[0]}", width):
        return [f"{lhs_lines[0]} &= {rhs_lines[0]}"]
    return ([f"&{lhs_lines[0]}"] + [f"&\\quad {x}" for x in lhs_lines[1:]] +
            [f"&= {rhs_lines[0]}"] + [f"&\\quad {x}" for x in rhs_lines[1:]])


def _powers(coeffs, var="s"):
    return [(coeffs[k], (var if k == 1 else f"{var}^{{{k}}}") if k else "")
            for k in range(len(coeffs) - 1, -1, -1)]


def poly_lines(coeffs, width=LINE):
    """A polynomial in s (``coeffs`` ascending), the highest power first, in
    lines of ``width`` pt (one row of an aligned display each)."""
    lines = term_list_latex(_powers(coeffs), width - QUAD - 2 * _EQ)
    return [TOO_LONG] if lines is None else lines


def char_eq_lines(coeffs, width=LINE):
    """The characteristic equation of ``coeffs`` (ascending powers of s), in lines."""
    lines = term_list_latex(_powers(coeffs), width - QUAD - 2 * _EQ)
    if lines is None:
        return [TOO_LONG]
    lines[-1] += " = 0"
    return lines


def response_lines(expr, width=ROW_WIDTH):
    """The terms of a response (or any sum), broken into display lines of
    ``width`` pt (:data:`TOO_LONG` for one too long for the page); None stays None."""
    if expr is None:
        return None
    lines = fit_lines(_textbook(expr), width)
    return [TOO_LONG] if lines is None else lines


def _textbook(expr):
    """The terms of a response in their textbook grouping
    (:func:`~symdyn.presentation.text.response_terms.textbook_terms`), or the expression
    itself where the grouping would not be the same function (checked at
    two times) or does not apply."""
    try:
        terms = textbook_terms(expr)
    except (TypeError, ValueError, sympy.PolynomialError):
        return expr
    if len(terms) == 1 and terms[0] is expr:
        return expr
    syms = sorted(expr.free_symbols, key=str)
    for k in (1, 2):
        at = {x: sympy.Rational(37 * k + 13 * i, 100) for i, x in enumerate(syms)}
        try:
            a = complex(sympy.N(expr.xreplace(at), 20))
            b = complex(sympy.N(sympy.Add(*terms).xreplace(at), 20))
        except (TypeError, ValueError):
            return expr
        if abs(a - b) > 1e-9 * max(1.0, abs(a)):
            return expr
    return terms


def transfer_lines(tf, width=LINE):
    """Aligned lines of a transfer function record (``output``, ``input``,
    ``num``, ``den``: coefficients in ascending powers of s): one fraction when
    it fits ``width`` pt, else ``N(s)`` and ``\\Delta(s)`` (``tf["den_name"]``, where
    the record names its denominator otherwise) on lines of their own."""
    ratio = f"\\frac{{{name_latex(tf['output'])}(s)}}{{{name_latex(tf['input'])}(s)}}"
    if not unsettable(list(tf["num"]) + list(tf["den"])):
        num = term_list_latex(_powers(tf["num"]))
        den = term_list_latex(_powers(tf["den"]))
        whole = f"{ratio} = \\frac{{{num}}}{{{den}}}"
        if fits(whole, width):
            return [whole.replace(" = ", " &= ", 1)]
    room = width - QUAD - _EQ - max(tex_width(ratio), 30)
    den = tf.get("den_name", "\\Delta(s)")
    return ([f"{ratio} &= \\frac{{N(s)}}{{{den}}}"] +
            _block("N(s)", term_list_latex(_powers(tf["num"]), room)) +
            _block(den, term_list_latex(_powers(tf["den"]), room)))


#: The printer's Jinja filters (registered by :func:`symdyn.presentation.writers.render.environment`).
FILTERS = {"latex": fitted_latex, "name": ref_latex, "sub": sub_latex, "dot": dot_latex,
           "number": number, "given": given_latex, "matrix": matrix_latex,
           "vector": vector_latex, "terms": terms_latex, "impulses": impulses_latex, "root": root_latex,
           "ode_lines": ode_lines, "char_eq": char_eq_lines, "response_lines": response_lines,
           "transfer_lines": transfer_lines, "unit": unit_latex, "quantity": quantity_latex,
           "poly_lines": poly_lines, "flat": latex}
