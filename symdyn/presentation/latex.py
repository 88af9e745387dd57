"""LaTeX as a textbook prints it: one ``LatexPrinter`` subclass.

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
from sympy.printing.latex import LatexPrinter

from ..parsing.notation import GREEK_LETTERS

__all__ = ["SheetPrinter", "latex", "name_latex", "number", "dot_latex", "term_list_latex",
           "text_math", "GREEK_NAMES", "LINE", "FILTERS", "ode_latex", "ode_lines",
           "deriv_latex", "port_latex", "ref_latex", "sub_latex", "given_latex", "matrix_latex",
           "vector_latex", "terms_latex", "root_latex", "char_eq_lines", "response_lines",
           "transfer_lines"]

#: names that print as Greek letters (``tau`` as ``\\tau``): the parser's table
GREEK_NAMES = frozenset(n for n in GREEK_LETTERS if not n.startswith("var"))
_GREEK = GREEK_NAMES


#: characters of a name printed as they are inside ``\\mathrm{...}``
_PLAIN_MATH = frozenset("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789.,;:()+-=/!?@")
#: the others that have a math-mode command LaTeX and MathJax both know
_MATH_SPECIAL = {" ": "\\ ", "_": "\\_", "#": "\\#", "$": "\\$", "%": "\\%", "&": "\\&{}",
                 "{": "\\{", "}": "\\}", "\\": "\\backslash{}", "^": "\\hat{}",
                 "~": "\\sim{}", "<": "{<}", ">": "{>}", "|": "\\vert{}", "`": "\\grave{}",
                 "*": "\\ast{}", "[": "\\lbrack{}", "]": "\\rbrack{}", "'": "\\prime{}",
                 '"': "\\text{\"}"}


def text_math(text):
    """Any string as upright math-mode LaTeX (``\\mathrm{...}``), safe in LaTeX,
    MathJax and HTML: TeX specials become their commands, ``<`` is followed by
    ``}`` (never a tag), other non-ASCII text is put in ``\\text{}``, and
    control characters are dropped.

    >>> text_math("a b<c>")
    '\\\\mathrm{a\\\\ b{<}c{>}}'
    """
    out = []
    for c in str(text):
        if c in _PLAIN_MATH:
            out.append(c)
        elif c in _MATH_SPECIAL:
            out.append(_MATH_SPECIAL[c])
        elif c.isprintable() and ord(c) > 127:
            out.append(f"\\text{{{c}}}")
    return "\\mathrm{" + "".join(out) + "}"


def _atom(word):
    """One name part: ``b1`` -> ``b_{1}``, ``Omega`` -> ``\\Omega``,
    ``fv3`` -> ``f_{v3}``, ``Km`` -> ``K_{m}``, ``beam`` -> ``\\mathrm{beam}``;
    anything else (a name that is no identifier) goes through :func:`text_math`."""
    word = "".join(c for c in word if c.isprintable())
    m = re.fullmatch(r"([A-Za-z]+?)(\d*)", word)
    if not m:
        return text_math(word)
    letters, digits = m.group(1), m.group(2)
    if letters in _GREEK:
        head = "\\" + letters
        return f"{head}_{{{digits}}}" if digits else head
    if len(letters) == 1:
        return f"{letters}_{{{digits}}}" if digits else letters
    if len(letters) == 2:
        return f"{letters[0]}_{{{letters[1]}{digits}}}"
    head = "\\mathrm{" + letters + "}"
    return f"{head}_{{{digits}}}" if digits else head


def name_latex(name):
    """LaTeX of a variable or parameter name.

    >>> name_latex("v_M"), name_latex("Omega_J"), name_latex("T_b1"), name_latex("k_2")
    ('v_{M}', '\\\\Omega_{J}', 'T_{b_{1}}', 'k_{2}')
    """
    parts = name.split("_")
    head = parts[0]
    rest = [p for p in parts[1:] if p]
    if not rest:
        return _atom(head)
    sub = ",".join(_sub_atom(p) for p in rest)
    return f"{_atom(head)}_{{{sub}}}"


def _sub_atom(p):
    """A part of a subscript: as :func:`_atom`, but short words stay words."""
    if p.isdigit():
        return p
    m = re.fullmatch(r"([A-Za-z]+?)(\d*)", p)
    if m and len(m.group(1)) >= 3 and m.group(1) not in _GREEK and len(p) <= 4:
        return p if not m.group(2) else f"{m.group(1)}_{{{m.group(2)}}}"
    return _atom(p)


def dot_latex(name, k=1):
    """``\\dot{v}_{M}``: the dots on the letter, not on its subscript."""
    dots = {1: "\\dot", 2: "\\ddot", 3: "\\dddot"}[k]
    parts = name.split("_", 1)
    head = _atom(parts[0])
    if len(parts) == 1 or not parts[1]:
        return f"{dots}{{{head}}}"
    sub = name_latex(name)[len(head):]
    return f"{dots}{{{head}}}{sub}"


def number(x, digits=4):
    """A number as text with ``digits`` significant figures (exact ints stay)."""
    x = float(x)
    if x == int(x) and abs(x) < 1e6:
        return str(int(x))
    s = f"{x:.{digits}g}"
    if "e" in s:
        mant, exp = s.split("e")
        return f"{mant}\\times 10^{{{int(exp)}}}"
    return s


class SheetPrinter(LatexPrinter):
    """The printer of every formula on a sheet."""

    printmethod = "_symdyn_latex"

    def __init__(self, settings=None):
        settings = dict(settings or {})
        self._dstyle = settings.pop("derivative", "frac")
        settings.setdefault("mul_symbol", None)
        settings.setdefault("ln_notation", False)
        super().__init__(settings)

    def _print_Symbol(self, expr, style="plain"):
        return name_latex(expr.name)

    def _print_Dummy(self, expr, style="plain"):
        return name_latex(expr.name)

    def _print_Function(self, expr, exp=None):
        if isinstance(expr, sympy.core.function.AppliedUndef):
            base = name_latex(expr.func.__name__)
            return base if exp is None else f"{base}^{{{exp}}}"
        return super()._print_Function(expr, exp)

    def _print_Derivative(self, expr):
        f = expr.expr
        var_count = sum(c for _, c in expr.variable_count)
        inner = self._print(f)
        if self._dstyle == "dot" and var_count <= 3 and \
                isinstance(f, sympy.core.function.AppliedUndef):
            return dot_latex(f.func.__name__, var_count)
        if not isinstance(f, (sympy.core.function.AppliedUndef, sympy.Symbol)):
            inner = f"\\left({inner}\\right)"
            if var_count == 1:
                return f"\\frac{{d}}{{dt}}{inner}"
            return f"\\frac{{d^{{{var_count}}}}}{{dt^{{{var_count}}}}}{inner}"
        if var_count == 1:
            return f"\\frac{{d {inner}}}{{dt}}"
        return f"\\frac{{d^{{{var_count}}} {inner}}}{{dt^{{{var_count}}}}}"

    def _print_Atom(self, expr):
        # pi, I, oo, nan: sympy's own LaTeX, which ``printmethod`` would bypass
        # (it printed ``\\text{\\Pi}``)
        own = getattr(type(expr), "_latex", None)
        return own(expr, self) if own is not None else self._print_Basic(expr)

    def _print_Float(self, expr):
        return number(expr)

    def _print_Heaviside(self, expr, exp=None):
        return "1"


def latex(expr, **settings):
    """LaTeX of a sympy object (or a plain number or string) for a sheet."""
    if isinstance(expr, str):
        return expr
    if isinstance(expr, float):
        return number(expr)
    if isinstance(expr, sympy.Eq):
        p = SheetPrinter(settings)
        return f"{p.doprint(expr.lhs)} = {p.doprint(expr.rhs)}"
    if isinstance(expr, int):
        expr = sympy.Integer(expr)
    return SheetPrinter(settings).doprint(expr)


def _needs_parens(c):
    return isinstance(c, sympy.Add) and len(c.args) > 1


def term_list_latex(terms, width=None):
    """Join ``[(coefficient, operand_latex)]`` in the given order, with signs.

    ``operand_latex`` may be "" (a pure coefficient). With ``width`` the
    result is a list of lines of at most about that many characters.

    >>> term_list_latex([(sympy.Integer(5), r"\\dot{v}"), (sympy.Integer(-2), "v")])
    '5 \\\\dot{v} - 2 v'
    """
    pieces = []
    for coeff, operand in terms:
        coeff = sympy.Integer(coeff) if isinstance(coeff, int) else coeff
        if coeff == 0:
            continue
        neg = coeff.could_extract_minus_sign() and not _needs_parens(coeff)
        c = -coeff if neg else coeff
        if operand:
            if c == 1:
                body = operand
            elif _needs_parens(c):
                body = f"\\left({latex(c)}\\right) {operand}"
            else:
                body = f"{latex(c)} {operand}"
        else:
            body = latex(c)
        pieces.append(("-" if neg else "+", body))
    if not pieces:
        return "0" if width is None else ["0"]
    lines, cur = [], ""
    for i, (sgn, body) in enumerate(pieces):
        if i == 0:
            piece = ("-" if sgn == "-" else "") + body
        else:
            piece = f" {sgn} {body}"
        if width is not None and cur and len(cur) + len(piece) > width:
            lines.append(cur)
            cur = piece.strip() if piece.strip().startswith(("+", "-")) else "+ " + piece.strip()
        else:
            cur += piece
    lines.append(cur)
    return lines[0] if width is None else lines


# --- the pieces of a sheet: the Jinja filters ---------------------------------
#
# The sheet's context (:mod:`symdyn.presentation.sheet`) holds sympy objects,
# names and plain records; these functions print them, and render.py
# registers them (:data:`FILTERS`) in its one Environment.

LINE = 64          #: characters of LaTeX per displayed line, about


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


def matrix_latex(M):
    """A sympy Matrix as a ``bmatrix`` (``[\\ ]`` when empty)."""
    if M.rows == 0 or M.cols == 0:
        return "[\\ ]"
    rows = [" & ".join(latex(x) for x in M.row(i)) for i in range(M.rows)]
    return "\\begin{bmatrix} " + " \\\\ ".join(rows) + " \\end{bmatrix}"


def vector_latex(names, dot=False):
    """A column of names (with ``dot``, of their derivatives) as a ``bmatrix``."""
    if not names:
        return "[\\ ]"
    show = dot_latex if dot else name_latex
    return "\\begin{bmatrix} " + " \\\\ ".join(show(n) for n in names) + " \\end{bmatrix}"


def terms_latex(terms):
    """``[(coefficient, name, k)]`` joined with signs, ``k`` dots on the name."""
    return term_list_latex([(c, dot_latex(y, k) if k else name_latex(y)) for c, y, k in terms])


def root_latex(root):
    """A root record: ``{"value": a, "imag": b}`` prints ``a \\pm b\\ j`` (b None: real)."""
    if root.get("imag") is None:
        return latex(root["value"])
    return f"{latex(root['value'])} \\pm {latex(root['imag'])}\\ j"


def ode_latex(y, lhs, rhs, width=None):
    """``(lhs_lines, rhs_lines)`` of an input-output ODE, derivatives descending."""
    left = [(lhs[k], deriv_latex(y, k)) for k in range(len(lhs) - 1, -1, -1)]
    right = []
    for u, cs in rhs.items():
        right += [(cs[k], deriv_latex(u, k)) for k in range(len(cs) - 1, -1, -1)]
    whole_l, whole_r = term_list_latex(left), term_list_latex(right)
    if width is None or len(whole_l) + len(whole_r) < 2.2 * width:
        return [whole_l], [whole_r]
    return term_list_latex(left, width), term_list_latex(right, width)


def ode_lines(ode, width=LINE):
    """Lines of an aligned display of an ODE record (``output``, ``lhs``,
    ``rhs``), one line when it is short."""
    lhs_lines, rhs_lines = ode_latex(ode["output"], ode["lhs"], ode["rhs"], width)
    if len(lhs_lines) == 1 and len(rhs_lines) == 1:
        return [f"{lhs_lines[0]} &= {rhs_lines[0]}"]
    return ([f"&{lhs_lines[0]}"] + [f"&\\quad {x}" for x in lhs_lines[1:]] +
            [f"&= {rhs_lines[0]}"] + [f"&\\quad {x}" for x in rhs_lines[1:]])


def _powers(coeffs, var="s"):
    return [(coeffs[k], (var if k == 1 else f"{var}^{{{k}}}") if k else "")
            for k in range(len(coeffs) - 1, -1, -1)]


def char_eq_lines(coeffs, width=LINE):
    """The characteristic equation of ``coeffs`` (ascending powers of s), in lines."""
    lines = term_list_latex(_powers(coeffs), width)
    lines[-1] += " = 0"
    return lines


def response_lines(expr, width=LINE):
    """The terms of a response (or any sum), broken into display lines; None stays None."""
    if expr is None:
        return None
    terms = [(term, "") for term in sympy.Add.make_args(expr)]
    if len(terms) > 1:
        terms = [(term, "") for term in expr.as_ordered_terms()]
    return term_list_latex(terms, width)


def transfer_lines(tf, width=LINE):
    """Aligned lines of a transfer function record (``output``, ``input``,
    ``num``, ``den``: coefficients in ascending powers of s)."""
    num = term_list_latex(_powers(tf["num"]))
    den = term_list_latex(_powers(tf["den"]))
    ratio = f"\\frac{{{name_latex(tf['output'])}(s)}}{{{name_latex(tf['input'])}(s)}}"
    if len(num) + len(den) < 2 * width:
        return [f"{ratio} &= \\frac{{{num}}}{{{den}}}"]
    nl = term_list_latex(_powers(tf["num"]), width)
    dl = term_list_latex(_powers(tf["den"]), width)
    return ([f"{ratio} &= \\frac{{N(s)}}{{\\Delta(s)}}", f"N(s) &= {nl[0]}"] +
            [f"&\\quad {x}" for x in nl[1:]] + [f"\\Delta(s) &= {dl[0]}"] +
            [f"&\\quad {x}" for x in dl[1:]])


#: The printer's Jinja filters (registered by :func:`symdyn.presentation.render.environment`).
FILTERS = {"latex": latex, "name": ref_latex, "sub": sub_latex, "dot": dot_latex,
           "number": number, "given": given_latex, "matrix": matrix_latex,
           "vector": vector_latex, "terms": terms_latex, "root": root_latex,
           "ode_lines": ode_lines, "char_eq": char_eq_lines, "response_lines": response_lines,
           "transfer_lines": transfer_lines}
