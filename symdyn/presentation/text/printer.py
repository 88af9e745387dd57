"""The sheet's LaTeX printer: one ``LatexPrinter`` subclass and the names it prints.

Re-exported by :mod:`symdyn.presentation.text.latex` (the filters); see there.
"""

from __future__ import annotations

import re

import sympy
from sympy.printing.latex import LatexPrinter

from ...parsing.notation import GREEK_LETTERS

__all__ = ["SheetPrinter", "latex", "name_latex", "number", "dot_latex", "text_math", "GREEK_NAMES"]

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
    """A part of a subscript: a lower-case word of two letters or more is a
    word, set upright (``V_in`` -> ``V_{\\mathrm{in}}``, ``J_load``,
    ``k_eq``); anything else as :func:`_atom`, so that an element's name
    prints in its variables' subscripts as it prints alone (``M1`` ->
    ``M_{1}``, ``fv3`` -> ``f_{v3}``, ``Km`` -> ``K_{m}``)."""
    if p.isdigit():
        return p
    if re.fullmatch(r"[a-z]{2,}", p) and p not in _GREEK:
        return "\\mathrm{" + p + "}"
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
        settings.setdefault("imaginary_unit", "j")      # the engineer's j, as s = jw is written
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

    def _print_atan2(self, expr, exp=None):
        # atan2(y, x) is the angle of x + j y: written as that angle, arg(x + j y)
        y, x = expr.args
        sign, y = ("-", -y) if y.could_extract_minus_sign() else ("+", y)
        im = self._print(y)
        if isinstance(y, sympy.Add):
            im = f"\\left({im}\\right)"
        out = f"\\arg\\left({self._print(x)} {sign} j\\,{im}\\right)"
        return out if exp is None else f"{out}^{{{exp}}}"

    def _print_DiracDelta(self, expr, exp=None):
        j = int(expr.args[1]) if len(expr.args) > 1 else 0
        mark = "'" * j if j <= 2 else f"^{{({j})}}"
        return f"\\delta{mark}\\left({self._print(expr.args[0])}\\right)"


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
