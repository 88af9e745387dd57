"""Safe parsing of user text into sympy expressions.

This is the only place where text from a problem file or a hand-derived ODE
becomes a sympy expression.  No Python is ever evaluated: the text is split
into tokens here, rewritten (``^`` to ``**``, LaTeX, derivative notations,
implicit products) into a string that holds only numbers, operators and
placeholder names, parsed with ``ast.parse(..., mode="eval")``, and the tree
is walked with an allow-list of node types that builds sympy objects
directly.  Sizes are bounded (:data:`MAX_LENGTH`, :data:`MAX_DEPTH`,
:data:`MAX_NODES`, :data:`MAX_EXPONENT`, :data:`MAX_DIGITS`).

Every fault raises :class:`~symdyn.errors.ExpressionError`.  Where the text
came from is given by ``where``: a mapping of that error's fields (``file``,
``element``, ``key``, ``line``), or a string that prefixes the message.

>>> import sympy
>>> b = sympy.Symbol("b")
>>> parse_expression("2*b^2 + 0.5", {"b": b})
2*b**2 + 1/2
>>> parse_ode("5 v_M' + 2 v_M = F", {}, ["v_M", "F"])
-F(t) + 2*v_M(t) + 5*Derivative(v_M(t), t)
"""

from __future__ import annotations

import ast
import re
from collections.abc import Mapping
from dataclasses import dataclass, replace
from fractions import Fraction

import sympy
from sympy.core.function import AppliedUndef

from symdyn.errors import ExpressionError

__all__ = [
    "TIME", "DEFAULT_FUNCTIONS", "KNOWN_FUNCTIONS", "MAX_LENGTH", "MAX_DEPTH",
    "MAX_NODES", "MAX_EXPONENT", "MAX_DIGITS", "MAX_ORDER",
    "parse_expression", "parse_ode", "linear_terms",
]

#: The time symbol of every parsed expression.
TIME = sympy.Symbol("t")
MAX_LENGTH = 2000    #: longest accepted text, in characters
MAX_DEPTH = 50       #: deepest nesting (a chain of + or * counts once)
MAX_NODES = 2000     #: most syntax-tree nodes
MAX_EXPONENT = 1000  #: largest |n| of a numeric exponent
MAX_DIGITS = 100     #: most digits of a number literal (and of its e-exponent)
MAX_ORDER = 10       #: highest derivative order
_MAX_BITS = 10000    # largest number built (about 3000 digits)
_MAX_ROOT_BITS = 1024  # largest base of a fractional numeric power

_MATH = {
    "exp": sympy.exp, "sin": sympy.sin, "cos": sympy.cos, "tan": sympy.tan,
    "sqrt": sympy.sqrt, "log": sympy.log, "sinh": sympy.sinh,
    "cosh": sympy.cosh, "tanh": sympy.tanh, "atan": sympy.atan,
    "asin": sympy.asin, "acos": sympy.acos, "Abs": sympy.Abs,
    "Heaviside": sympy.Heaviside, "DiracDelta": sympy.DiracDelta,
}
#: Functions an expression may call unless told otherwise.
DEFAULT_FUNCTIONS = tuple(n for n in _MATH if n not in ("Heaviside", "DiracDelta"))
#: Every function the parser knows (an ODE may use all of them).
KNOWN_FUNCTIONS = tuple(_MATH)

_TOKEN_RE = re.compile(r"""
 (?P<ws>[ \t\r\n]+)
|(?P<num>(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?)
|(?P<name>[A-Za-z][A-Za-z0-9]*(?:_[A-Za-z0-9]+)*)
|(?P<cmd>\\(?:[A-Za-z]+|[,;:!\ ]))
|(?P<op>\*\*|[-+*/^(),=])
|(?P<prime>')
|(?P<lbrace>\{)|(?P<rbrace>\})|(?P<lbrack>\[)|(?P<rbrack>\])|(?P<sub>_)
""", re.X)
_BAD_CHARS = {
    ".": "'.' is not allowed (no attribute access; write decimals as 0.5)",
    '"': "strings are not allowed", ":": "':' is not allowed",
    "[": "subscripts [] are not allowed",
}
_GREEK = frozenset(
    "alpha beta gamma delta epsilon zeta eta theta iota kappa lambda mu nu xi "
    "pi rho sigma tau upsilon phi chi psi omega Gamma Delta Theta Lambda Xi Pi "
    "Sigma Upsilon Phi Psi Omega".split())
_LATEX_NAMES = {
    "varepsilon": "epsilon", "vartheta": "theta", "varphi": "phi",
    "ln": "log", "arctan": "atan", "arcsin": "asin", "arccos": "acos",
    **{n: n for n in ("sin", "cos", "tan", "exp", "log", "sinh", "cosh",
                      "tanh", "sqrt")},
}
_LATEX_SKIP = frozenset([",", ";", ":", "!", " ", *"quad qquad left right big Big bigl "
                          "bigr Bigl Bigr displaystyle".split()])
_LATEX_TEXT = frozenset(("mathrm", "operatorname", "mathit", "text", "rm"))
_FRAC = frozenset(("\\frac", "\\dfrac", "\\tfrac"))
_DOTS = {"\\dot": 1, "\\ddot": 2, "\\dddot": 3}
_ALLOWED_NODES = (ast.Expression, ast.BinOp, ast.UnaryOp, ast.Constant,
                  ast.Name, ast.Load, ast.Call, ast.Tuple, ast.Add, ast.Sub,
                  ast.Mult, ast.Div, ast.Pow, ast.USub, ast.UAdd)
_CHAINS = {ast.Add: 1, ast.Sub: 1, ast.Mult: 2, ast.Div: 2}


@dataclass
class _Tok:
    kind: str    # num name cmd op prime lbrace rbrace lbrack rbrack sub dop leaf func
    text: str
    pos: int
    order: int = 0
    value: object = None


def _op(tok, text):
    return tok.kind == "op" and tok.text == text


class _Context:
    """The text being read and where it came from; makes the errors."""

    def __init__(self, text, where):
        self.text, self.prefix, self.fields = text, None, {}
        if isinstance(where, str):
            self.prefix = where
        elif isinstance(where, Mapping):
            unknown = set(where) - {"file", "element", "key", "line"}
            if unknown:
                raise TypeError(f"unknown where fields: {sorted(unknown)}")
            self.fields = dict(where)
        elif where is not None:
            raise TypeError("where must be None, a str or a mapping")

    def error(self, message, pos=None, hint=None):
        text = self.text if len(self.text) <= 60 else self.text[:57] + "..."
        if pos is None:
            message = f"{message} in {text!r}"
        else:
            message = f"{message} at character {pos + 1} of {text!r}"
        if self.prefix:
            message = f"{self.prefix}: {message}"
        return ExpressionError(message, hint=hint, **self.fields)


class _Names:
    """Resolves names: time functions, declared symbols, aliases, t, built-ins."""

    def __init__(self, symbols, functions, aliases, math, *, allow_t, ode):
        self.symbols = dict(symbols or {})
        for name, sym in self.symbols.items():
            if not isinstance(name, str) or not isinstance(sym, sympy.Basic):
                raise TypeError("symbols must map names to sympy objects")
        self.functions = tuple(dict.fromkeys(functions or ()))
        self.aliases = dict(aliases or {})
        self.math, self.allow_t, self.ode = tuple(math), allow_t, ode
        for alias, target in self.aliases.items():
            if target not in self.functions and target not in self.symbols:
                raise ValueError(f"alias {alias!r} names unknown {target!r}")
        self.atoms = sorted(set(self.functions) | set(self.symbols)
                            | set(self.aliases) | set(self.math) | {"pi"}
                            | ({"t"} if allow_t else set()), key=len, reverse=True)

    def _normalized(self, text, pool):
        if "_" not in text:
            return None
        key = text.replace("_", "")
        found = [n for n in pool if n.replace("_", "") == key]
        return found[0] if len(found) == 1 else None

    def time_function(self, text):
        """The time function that ``text`` names, or None."""
        if text in self.functions:
            return text
        if text in self.symbols:
            return None
        if self.aliases.get(text) in self.functions:
            return self.aliases[text]
        return self._normalized(text, self.functions)

    def is_declared(self, text):
        return text in self.functions or text in self.symbols

    def atom(self, text):
        """``(kind, payload)`` for ``text``, or None when it is unknown."""
        if text in self.functions:
            return "tf", text
        if text in self.symbols:
            return "sym", self.symbols[text]
        if text in self.aliases:
            return self.atom(self.aliases[text])
        if text == "t" and self.allow_t:
            return "sym", TIME
        if text in self.math:
            return "math", text
        if text == "pi":
            return "sym", sympy.pi
        if self.ode and text in ("diff", "Derivative"):
            return "diff", text
        other = self._normalized(text, self.functions + tuple(self.symbols))
        return self.atom(other) if other else None

    def split(self, text):
        """Split ``text`` into known names (longest first), or None."""
        best = [None] * len(text) + [[]]
        for i in range(len(text) - 1, -1, -1):
            for atom in self.atoms:
                rest = best[i + len(atom)] if i + len(atom) <= len(text) else None
                if rest is not None and text.startswith(atom, i):
                    best[i] = [atom] + rest
                    break
        return best[0]

    def unknown(self, tok, ctx):
        names = list(self.functions) + list(self.symbols) + list(self.aliases)
        names += list(self.math) + ["pi"] + (["t"] if self.allow_t else [])
        known = ", ".join(names[:40]) + (", ..." if len(names) > 40 else "")
        return ctx.error(f"unknown name {tok.text!r}", tok.pos,
                         hint=f"known names: {known}")

    def resolve(self, tok, ctx):
        """Turn a ``name`` token into a ``leaf`` or ``func`` token."""
        found = self.atom(tok.text)
        if found is None:
            raise self.unknown(tok, ctx)
        kind, payload = found
        if tok.order and kind != "tf":
            raise ctx.error(f"{tok.text!r} is not a function of time and "
                            "cannot be differentiated", tok.pos)
        if kind == "tf":
            return _Tok("leaf", tok.text, tok.pos,
                        value=("value", _function(payload, tok.order, ctx, tok.pos)))
        if kind == "sym":
            return _Tok("leaf", tok.text, tok.pos, value=("value", payload))
        return _Tok("func", tok.text, tok.pos, value=(kind, payload))


def _function(name, order, ctx, pos=None):
    if order > MAX_ORDER:
        raise ctx.error(f"derivative of order {order} is too high", pos)
    f = sympy.Function(name)(TIME)
    return sympy.Derivative(f, (TIME, order)) if order else f


def _number(text):
    frac = Fraction(text)
    return sympy.Rational(frac.numerator, frac.denominator)


def _check_text(text, ctx):
    if not isinstance(text, str):
        raise ctx.error(f"expected text, got {type(text).__name__}")
    if len(text) > MAX_LENGTH:
        raise ctx.error(f"text is longer than {MAX_LENGTH} characters")
    if not text.strip():
        raise ctx.error("empty expression")


def _tokenize(text, ctx):
    toks, pos = [], 0
    while pos < len(text):
        m = _TOKEN_RE.match(text, pos)
        if m is None:
            char = text[pos]
            raise ctx.error(_BAD_CHARS.get(char, f"character {char!r} is not allowed"), pos)
        kind, s = m.lastgroup, m.group()
        if kind == "num":
            mantissa, _, exponent = s.lower().partition("e")
            if (sum(c.isdigit() for c in mantissa) > MAX_DIGITS
                    or len(exponent.lstrip("+-")) > 3 or abs(int(exponent or 0)) > MAX_DIGITS):
                raise ctx.error("number literal is too large", pos)
        if kind != "ws":
            toks.append(_Tok(kind, "**" if s == "^" else s, pos))
        pos = m.end()
    return toks


def _group(toks, i, ctx, where_tok):
    """Read a ``{...}`` group or a single token at ``i``; return (tokens, next)."""
    if i < len(toks) and toks[i].kind == "lbrace":
        depth = 0
        for j in range(i, len(toks)):
            depth += {"lbrace": 1, "rbrace": -1}.get(toks[j].kind, 0)
            if depth == 0:
                return toks[i + 1:j], j + 1
        raise ctx.error("unbalanced braces", toks[i].pos)
    if i < len(toks) and toks[i].kind in ("name", "num"):
        return [toks[i]], i + 1
    raise ctx.error(f"{where_tok.text} needs an argument in braces", where_tok.pos)


def _latex_simple(toks, ctx):
    """Drop spacing, map operators, Greek letters and function names."""
    out, i = [], 0
    while i < len(toks):
        tok = toks[i]
        cmd = tok.text[1:] if tok.kind == "cmd" else None
        i += 1
        if cmd is None or tok.text in _FRAC or tok.text in _DOTS:
            out.append(tok)
        elif cmd in _LATEX_SKIP:
            if cmd in ("left", "right") and i < len(toks) and toks[i].kind in ("lbrack", "rbrack"):
                toks[i] = _Tok("op", "(" if toks[i].kind == "lbrack" else ")", toks[i].pos)
        elif cmd in ("cdot", "times"):
            out.append(_Tok("op", "*", tok.pos))
        elif cmd in _GREEK or cmd in _LATEX_NAMES:
            out.append(_Tok("name", _LATEX_NAMES.get(cmd, cmd), tok.pos))
        elif cmd in _LATEX_TEXT:
            inner, i = _group(toks, i, ctx, tok)
            if not inner or any(t.kind not in ("name", "num") for t in inner):
                raise ctx.error(f"{tok.text} must hold a plain name", tok.pos)
            out.append(_Tok("name", "".join(t.text for t in inner), tok.pos))
        else:
            raise ctx.error(f"unknown LaTeX command {tok.text}", tok.pos)
    return out


def _merge_subscripts(toks, ctx, strict=True):
    """``x_{M}``, ``\\Omega_J``, ``\\dot{x}_M``: join a subscript to its name."""
    out, i = [], 0
    while i < len(toks):
        tok = toks[i]
        i += 1
        if tok.kind != "sub" or (not strict and out and out[-1].kind == "rbrace"):
            out.append(tok)
            continue
        if not out or out[-1].kind != "name":
            raise ctx.error("names may not start with '_'", tok.pos)
        inner, i = _group(toks, i, ctx, _Tok("sub", "'_'", tok.pos))
        if not inner or any(t.kind not in ("name", "num") for t in inner):
            raise ctx.error("a subscript must be a name or a number", tok.pos)
        out[-1] = replace(out[-1], text=out[-1].text + "_" + "".join(t.text for t in inner))
    return out


def _dots(toks, ctx):
    """``\\dot{x}``, ``\\ddot x``: raise the derivative order of a name."""
    out, i = [], 0
    while i < len(toks):
        tok = toks[i]
        i += 1
        if tok.text in _DOTS and tok.kind == "cmd":
            inner, i = _group(toks, i, ctx, tok)
            if len(inner) != 1 or inner[0].kind != "name":
                raise ctx.error(f"{tok.text} must be applied to one variable", tok.pos)
            tok = replace(inner[0], order=inner[0].order + _DOTS[tok.text])
        out.append(tok)
    return out


def _match_order(toks, j):
    """An order ``2``, ``{2}`` or ``(2)`` at ``j``: return (order, next) or None."""
    if j < len(toks) and toks[j].kind == "num" and toks[j].text.isdigit():
        return int(toks[j].text), j + 1
    if (j + 2 < len(toks) and toks[j + 1].kind == "num" and toks[j + 1].text.isdigit()
            and (toks[j].kind, toks[j + 2].kind) in (("lbrace", "rbrace"), ("op", "op"))
            and toks[j].text in "({" and toks[j + 2].text in ")}"):
        return int(toks[j + 1].text), j + 3
    return None


def _skip_call_t(toks, j):
    if (j + 2 < len(toks) and _op(toks[j], "(") and toks[j + 1].kind == "name"
            and toks[j + 1].text == "t" and _op(toks[j + 2], ")")):
        return j + 3
    return j


def _match_numerator(toks, j, names):
    """``d``, ``d^2``, ``d x``, ``d^2 x``, ``dx``, ``d2x``: (order, name, next)."""
    tok = toks[j]
    if tok.kind != "name" or tok.order:
        return None
    if tok.text == "d":
        order, j = None, j + 1
        if j < len(toks) and _op(toks[j], "**"):
            found = _match_order(toks, j + 1)
            if found is None:
                return None
            order, j = found
        if j < len(toks) and toks[j].kind == "name" and not toks[j].order:
            name = names.time_function(toks[j].text)
            if name:
                return order, name, _skip_call_t(toks, j + 1)
        return order, None, j
    m = re.fullmatch(r"d([0-9]*)([A-Za-z].*)", tok.text)
    if m and not names.is_declared(tok.text):
        name = names.time_function(m.group(2))
        if name:
            return int(m.group(1)) if m.group(1) else None, name, _skip_call_t(toks, j + 1)
    return None


def _match_denominator(toks, j):
    """``dt``, ``d t``, ``dt^2``, ``dt^{2}``, ``dt2``: (order, next) or None."""
    if j >= len(toks) or toks[j].kind != "name":
        return None
    text = toks[j].text
    if re.fullmatch(r"dt[0-9]+", text):
        return int(text[2:]), j + 1
    if text == "dt":
        j += 1
    elif text == "d" and j + 1 < len(toks) and toks[j + 1].kind == "name" and toks[j + 1].text == "t":
        j += 2
    else:
        return None
    if j < len(toks) and _op(toks[j], "**"):
        return _match_order(toks, j + 1)
    return 1, j


def _derivative_token(num, den, pos, ctx):
    order = num[0] or 1
    if order != den[0]:
        raise ctx.error(f"derivative orders differ: d^{order} over dt^{den[0]}", pos)
    if num[1] is None:
        return _Tok("dop", "d/dt", pos, order=order)
    return _Tok("name", num[1], pos, order=order)


def _collapse_calls(toks, names, ctx):
    """``v_M(t)``, ``v_M'(t)``: drop the ``(t)`` after a time function."""
    out, i = [], 0
    while i < len(toks):
        tok = toks[i]
        out.append(tok)
        i += 1
        if tok.kind == "name" and names.time_function(tok.text):
            j = i
            while j < len(toks) and toks[j].kind == "prime":
                j += 1
            if j < len(toks) and _op(toks[j], "("):
                if _skip_call_t(toks, j) == j:
                    raise ctx.error(f"write {tok.text} or {tok.text}(t)", tok.pos)
                out.extend(toks[i:j])
                i = j + 3
    return out


def _fracs(toks, names, ctx):
    """``\\frac{a}{b}``: a Leibniz derivative, or ``(a)/(b)``."""
    out, i = [], 0
    while i < len(toks):
        tok = toks[i]
        if tok.kind != "cmd" or tok.text not in _FRAC:
            out.append(tok)
            i += 1
            continue
        top, i = _group(toks, i + 1, ctx, tok)
        bottom, i = _group(toks, i, ctx, tok)
        top = _collapse_calls(_fracs(top, names, ctx), names, ctx)
        bottom = _fracs(bottom, names, ctx)
        num = _match_numerator(top, 0, names) if top else None
        den = _match_denominator(bottom, 0)
        if num and den and num[2] == len(top) and den[1] == len(bottom):
            out.append(_derivative_token(num, den, tok.pos, ctx))
        else:
            out += [_Tok("op", "(", tok.pos), *top, _Tok("op", ")", tok.pos),
                    _Tok("op", "/", tok.pos), _Tok("op", "(", tok.pos), *bottom,
                    _Tok("op", ")", tok.pos)]
    return out


def _ode_tokens(toks, names, ctx):
    """Rewrite the tokens of one side of an ODE into leaves, funcs, nums, ops."""
    toks = _merge_subscripts(_dots(_merge_subscripts(_latex_simple(toks, ctx), ctx, False), ctx), ctx)
    toks = _fracs(toks, names, ctx)
    toks = [_Tok("op", "(" if t.kind == "lbrace" else ")", t.pos)
            if t.kind in ("lbrace", "rbrace") else t for t in toks]
    out, i = [], 0        # Leibniz written inline: dv_M/dt, d^2 x/dt^2, d/dt
    while i < len(toks):
        num = _match_numerator(toks, i, names) if toks[i].kind == "name" else None
        if num and num[2] < len(toks) and _op(toks[num[2]], "/"):
            den = _match_denominator(toks, num[2] + 1)
            if den:
                out.append(_derivative_token(num, den, toks[i].pos, ctx))
                i = den[1]
                continue
        out.append(toks[i])
        i += 1
    toks = []
    for tok in out:       # implicit products inside one word: bx -> b x
        if tok.kind == "name" and names.atom(tok.text) is None:
            parts = names.split(tok.text)
            if parts is None:
                raise names.unknown(tok, ctx)
            toks += [_Tok("name", p, tok.pos) for p in parts[:-1]]
            tok = replace(tok, text=parts[-1])
        toks.append(tok)
    out = []
    for tok in _collapse_calls(toks, names, ctx):
        if tok.kind == "prime":
            if not out or out[-1].kind != "name":
                raise ctx.error("a prime (') must follow the name of a variable", tok.pos)
            out[-1] = replace(out[-1], order=out[-1].order + 1)
        else:
            out.append(tok)
    toks, out = out, []
    for i, tok in enumerate(toks):
        if i and toks[i - 1].kind == "dop":
            dop = toks[i - 1]
            if tok.kind == "name" and names.time_function(tok.text):
                tok = replace(tok, order=tok.order + dop.order)
            elif _op(tok, "("):
                out.append(_Tok("func", "d/dt", dop.pos, value=("dop", dop.order)))
            else:
                raise ctx.error("d/dt must be followed by a variable or by ( )", dop.pos)
        if tok.kind == "dop":
            if i + 1 == len(toks):
                raise ctx.error("d/dt must be followed by a variable or by ( )", tok.pos)
            continue
        out.append(names.resolve(tok, ctx) if tok.kind == "name" else tok)
    return out


def _plain_tokens(toks, names, ctx):
    messages = {"cmd": "LaTeX is not accepted here", "prime": "quotes are not allowed",
                "lbrace": "braces are not allowed; use ( )", "rbrace": "braces are not allowed",
                "lbrack": "subscripts [] are not allowed", "rbrack": "subscripts [] are not allowed",
                "sub": "names may not start with '_'"}
    out = []
    for tok in toks:
        if tok.kind in messages:
            raise ctx.error(messages[tok.kind], tok.pos)
        if _op(tok, "="):
            raise ctx.error("'=' is not allowed in an expression", tok.pos)
        out.append(names.resolve(tok, ctx) if tok.kind == "name" else tok)
    return out


def _emit(toks, ctx, implicit):
    """Join tokens into Python source of placeholders; return (source, table)."""
    parts, table, depth, prev = [], {}, 0, None
    for tok in toks:
        if tok.kind not in ("num", "op", "leaf", "func"):
            raise ctx.error(f"unexpected {tok.text!r}", tok.pos)
        if (implicit and prev is not None and (prev.kind in ("num", "leaf") or _op(prev, ")"))
                and (tok.kind in ("leaf", "func") or _op(tok, "(")
                     or (tok.kind == "num" and prev.kind != "num"))):
            parts.append("*")
        if prev is not None and prev.kind == "func" and not _op(tok, "("):
            raise ctx.error(f"function {prev.text} needs its argument in ( )", prev.pos)
        depth += _op(tok, "(") - _op(tok, ")")
        if depth > MAX_DEPTH:
            raise ctx.error("expression is nested too deeply", tok.pos)
        if tok.kind in ("leaf", "func"):
            key = f"_{tok.kind[0]}{len(table)}"
            table[key] = tok.value + (tok.text,)
            parts.append(key)
        elif tok.kind == "num":
            parts.append(str(int(tok.text)) if tok.text.isdigit() else tok.text)
        else:
            parts.append(tok.text)
        prev = tok
    if prev is not None and prev.kind == "func":
        raise ctx.error(f"function {prev.text} needs its argument in ( )", prev.pos)
    if not parts:
        raise ctx.error("empty expression")
    return " ".join(parts), table


class _Builder:
    """Walk an allow-listed syntax tree and build the sympy expression."""

    def __init__(self, source, table, names, ctx):
        self.source, self.table, self.names, self.ctx = source, table, names, ctx
        self.budget = 2 * MAX_ORDER

    def check(self, tree):
        count, stack = 0, [(tree, 1)]
        while stack:
            node, depth = stack.pop()
            count += 1
            if not isinstance(node, _ALLOWED_NODES):
                raise self.ctx.error(f"{type(node).__name__} is not allowed")
            if count > MAX_NODES or depth > MAX_DEPTH:
                raise self.ctx.error("expression is too large or nested too deeply")
            for child in ast.iter_child_nodes(node):
                same = (isinstance(node, ast.BinOp) and child is node.left
                        and isinstance(child, ast.BinOp)
                        and _CHAINS.get(type(child.op), 0) == _CHAINS.get(type(node.op), -1))
                stack.append((child, depth if same else depth + 1))

    def build(self, node):
        if isinstance(node, ast.Expression):
            return self.build(node.body)
        if isinstance(node, ast.BinOp) and type(node.op) in _CHAINS:
            group, items = _CHAINS[type(node.op)], []
            while isinstance(node, ast.BinOp) and _CHAINS.get(type(node.op)) == group:
                items.append((type(node.op), node.right))
                node = node.left
            args = [self.build(node)]
            for op, right in reversed(items):
                value = self.build(right)
                if op is ast.Sub:
                    value = -value
                elif op is ast.Div:
                    value = self.power(value, sympy.S.NegativeOne)
                args.append(value)
            return sympy.Add(*args) if group == 1 else sympy.Mul(*args)
        if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Pow):
            return self.power(self.build(node.left), self.build(node.right))
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
            value = self.build(node.operand)
            return -value if isinstance(node.op, ast.USub) else value
        if isinstance(node, ast.Constant):
            if type(node.value) not in (int, float):
                raise self.ctx.error("only numbers are allowed as constants")
            return _number(ast.get_source_segment(self.source, node))
        if isinstance(node, ast.Name) and node.id in self.table:
            entry = self.table[node.id]
            if entry[0] != "value":
                raise self.ctx.error(f"function {entry[-1]} needs its argument in ( )")
            return entry[1]
        if isinstance(node, ast.Call):
            return self.call(node)
        raise self.ctx.error(f"{type(node).__name__} is not allowed here")

    def power(self, base, exp):
        if exp.is_Number:
            if abs(exp) > MAX_EXPONENT:
                raise self.ctx.error(f"exponent {exp} is larger than {MAX_EXPONENT}")
            if base.is_Rational and exp.is_Rational and base not in (0, 1, -1):
                bits = max(abs(base.p).bit_length(), base.q.bit_length())
                if bits * abs(exp) > _MAX_BITS or (not exp.is_Integer and bits > _MAX_ROOT_BITS):
                    raise self.ctx.error("a power of numbers is too large")
        return sympy.Pow(base, exp)

    def call(self, node):
        func = node.func
        if not isinstance(func, ast.Name) or func.id not in self.table:
            raise self.ctx.error("only the known functions may be called")
        kind, payload, text = self.table[func.id]
        if kind == "value":
            raise self.ctx.error(f"{text!r} is not a function")
        if node.keywords or any(isinstance(a, ast.Starred) for a in node.args):
            raise self.ctx.error(f"{text}() takes positional arguments only")
        if kind == "diff":
            return self.diff(node.args, text)
        if any(isinstance(a, ast.Tuple) for a in node.args):
            raise self.ctx.error(f"{text}() does not take a tuple")
        args = [self.build(a) for a in node.args]
        if len(args) != 1 and not (payload == "log" and len(args) == 2):
            raise self.ctx.error(f"{text}() takes one argument, got {len(args)}")
        if kind == "dop":
            return self.differentiate(args[0], payload)
        if payload == "sqrt":
            return self.power(args[0], sympy.S.Half)
        return _MATH[payload](*args)

    def diff(self, nodes, text):
        if not nodes or isinstance(nodes[0], ast.Tuple):
            raise self.ctx.error(f"{text}() needs an expression to differentiate")
        expr, order, after_t = self.build(nodes[0]), 0, False
        for arg in nodes[1:]:
            items = arg.elts if isinstance(arg, ast.Tuple) else [arg]
            if isinstance(arg, ast.Tuple) and len(items) != 2:
                raise self.ctx.error(f"{text}(): write (t, n)")
            for value in (self.build(a) for a in items):
                if value == TIME:
                    order, after_t = order + 1, True
                elif value.is_Integer and after_t and 0 <= value <= MAX_ORDER:
                    order, after_t = order + int(value) - 1, False
                else:
                    raise self.ctx.error(f"{text}(): differentiate with respect to t only")
        return self.differentiate(expr, order or 1)

    def differentiate(self, expr, order):
        self.budget -= order
        if self.budget < 0 or order > MAX_ORDER:
            raise self.ctx.error("derivatives of too high an order")
        return self._diff(expr, order)

    def _diff(self, expr, order):
        if not expr.has(TIME):
            return sympy.S.Zero
        if expr.is_Add:
            return sympy.Add(*[self._diff(a, order) for a in expr.args])
        const, dep = expr.as_independent(TIME, as_Add=False)
        if const != 1:
            return const * self._diff(dep, order)
        if isinstance(dep, AppliedUndef) and dep.args == (TIME,):
            return _function(dep.func.__name__, order, self.ctx)
        if (isinstance(dep, sympy.Derivative) and isinstance(dep.expr, AppliedUndef)
                and len(dep.variable_count) == 1):
            total = int(dep.variable_count[0][1]) + order
            return _function(dep.expr.func.__name__, total, self.ctx)
        if not dep.atoms(AppliedUndef) and sympy.count_ops(dep) * order <= 40:
            return sympy.diff(dep, (TIME, order))
        raise self.ctx.error(f"cannot differentiate {dep}: only sums of variables "
                             "times constants")


def _to_sympy(toks, names, ctx, implicit):
    source, table = _emit(toks, ctx, implicit)
    try:
        tree = ast.parse(source, mode="eval")
    except (SyntaxError, ValueError, MemoryError, RecursionError):
        raise ctx.error("invalid syntax") from None
    builder = _Builder(source, table, names, ctx)
    builder.check(tree)
    expr = builder.build(tree)
    if not isinstance(expr, sympy.Expr):
        raise ctx.error("not an expression")
    if expr.has(sympy.zoo, sympy.nan, sympy.oo, -sympy.oo):
        raise ctx.error("division by zero or an infinite value")
    for r in expr.atoms(sympy.Rational):
        if max(abs(r.p).bit_length(), r.q.bit_length()) > _MAX_BITS:
            raise ctx.error("a number in the expression is too large")
    return expr


def parse_expression(text, symbols, *, where=None, allow_t=False, functions=None):
    """Parse an expression in declared names, without evaluating any Python.

    Parameters
    ----------
    text : str or int or float
        The expression, in Python-like syntax; ``^`` also means power.
        Decimals are exact (``"0.5"`` is ``1/2``).  No implicit products.
    symbols : Mapping[str, sympy.Symbol]
        Declared names.  A declared name always means its symbol, even
        ``I``, ``E``, ``N``, ``S``, ``Q``, ``gamma`` or ``lambda``.
    where : Mapping or str, optional
        Where the text came from, for the error: ``{"file":..., "element":...,
        "key":..., "line":...}``, or a prefix of the message.
    allow_t : bool
        Whether the undeclared name ``t`` means :data:`TIME`.
    functions : iterable of str, optional
        The functions that may be called (from :data:`KNOWN_FUNCTIONS`);
        default :data:`DEFAULT_FUNCTIONS`.  ``pi`` is the only constant.

    Returns
    -------
    sympy.Expr

    Raises
    ------
    ExpressionError
        For any text that is not such an expression, or is too large.

    Examples
    --------
    >>> import sympy
    >>> lam, E = sympy.symbols("lambda E")
    >>> parse_expression("lambda*E/3", {"lambda": lam, "E": E})
    E*lambda/3
    >>> parse_expression("exp(-2*t)", {}, allow_t=True)
    exp(-2*t)
    """
    functions = DEFAULT_FUNCTIONS if functions is None else tuple(functions)
    if set(functions) - set(_MATH):
        raise ValueError(f"unknown functions: {sorted(set(functions) - set(_MATH))}")
    if isinstance(text, (int, float)) and not isinstance(text, bool):
        text = repr(text)
    ctx = _Context(text if isinstance(text, str) else repr(text), where)
    _check_text(text, ctx)
    names = _Names(symbols, (), None, functions, allow_t=allow_t, ode=False)
    toks = _plain_tokens(_tokenize(text, ctx), names, ctx)
    return _to_sympy(toks, names, ctx, implicit=False)


def parse_ode(text, symbols, functions, *, aliases=None, where=None):
    """Parse a hand-derived ODE ``lhs = rhs`` and return ``lhs - rhs``.

    Each time function ``f`` named in ``functions`` becomes ``f(t)`` and its
    derivatives ``Derivative(f(t), (t, k))``.  Accepted: primes (``x''``),
    calls (``v_M(t)``, ``v_M'(t)``), Leibniz (``dv_M/dt``, ``d^2 x_M/dt^2``,
    ``d2x/dt2``, ``d/dt (...)``), ``diff(x_M, t, 2)``, ``Derivative(x_M(t),
    (t, 2))``, implicit products (``5v_M'``, ``2 b x``, ``bx`` when ``b``
    and ``x`` are known), and LaTeX (``\\frac{d^2 x_M}{dt^2}``,
    ``\\frac{d}{dt} x``, ``\\dot{x}_M``, ``\\ddot x``, ``\\Omega_J``,
    ``T_{b1}``, ``\\cdot``, ``\\left( \\right)``, braces).  A subscript
    written ``b_1`` finds the declared ``b1`` when that is the only match.

    Parameters
    ----------
    text : str
        The equation, or an expression equal to zero.
    symbols : Mapping[str, sympy.Symbol]
        Declared names (parameters, elements).
    functions : iterable of str
        Names of the time functions (outputs such as ``v_M``, inputs such
        as ``F``).  A time function wins over a symbol of the same name.
    aliases : Mapping[str, str], optional
        Short names, e.g. ``{"x": "x_M"}``; ``x`` is unknown without one.
    where : Mapping or str, optional
        As in :func:`parse_expression`.

    Returns
    -------
    sympy.Expr
        ``lhs - rhs``.  The undeclared names ``t`` and ``pi`` and the
        functions of :data:`KNOWN_FUNCTIONS` may appear.

    Raises
    ------
    ExpressionError

    Examples
    --------
    >>> import sympy
    >>> M, b = sympy.symbols("M b")
    >>> parse_ode(r"M \\frac{dv_M}{dt} + b v_M = F", {"M": M, "b": b}, ["v_M", "F"])
    M*Derivative(v_M(t), t) + b*v_M(t) - F(t)
    """
    ctx = _Context(text if isinstance(text, str) else repr(text), where)
    _check_text(text, ctx)
    names = _Names(symbols, functions, aliases, KNOWN_FUNCTIONS, allow_t=True, ode=True)
    toks = _tokenize(text, ctx)
    cuts = [i for i, tok in enumerate(toks) if _op(tok, "=")]
    if len(cuts) > 1:
        raise ctx.error("an equation has one '='", toks[cuts[1]].pos)
    sides = [toks[:cuts[0]], toks[cuts[0] + 1:]] if cuts else [toks]
    if any(not side for side in sides):
        raise ctx.error("one side of '=' is empty")
    values = [_to_sympy(_ode_tokens(side, names, ctx), names, ctx, implicit=True)
              for side in sides]
    return values[0] - values[1] if cuts else values[0]


def linear_terms(expr, functions, *, where=None):
    """Split a linear ODE ``lhs - rhs`` into coefficients.

    Parameters
    ----------
    expr : sympy.Expr
        As returned by :func:`parse_ode`.
    functions : iterable of str
        The time functions.
    where : Mapping or str, optional
        As in :func:`parse_expression`.

    Returns
    -------
    dict
        ``{(name, k): coefficient of d^k name/dt^k}`` for each nonzero
        coefficient, in the order of ``functions`` and of ``k``, then
        ``{(None, 0): the remaining term}``.  A coefficient may contain
        ``t`` (a time-varying ODE); the caller decides.

    Raises
    ------
    ExpressionError
        When ``expr`` is not linear in the functions and their derivatives.

    Examples
    --------
    >>> e = parse_ode("5 v_M' + 2 v_M = 10", {}, ["v_M"])
    >>> linear_terms(e, ["v_M"])
    {('v_M', 0): 2, ('v_M', 1): 5, (None, 0): -10}
    """
    if not isinstance(expr, sympy.Expr):
        raise TypeError("linear_terms needs a sympy expression")
    ctx = _Context(str(expr), where)
    names = list(dict.fromkeys(functions))
    classes = {sympy.Function(n): n for n in names}
    dummies, keys = {}, {}

    def dummy(obj, key):
        if obj not in dummies:
            dummies[obj] = sympy.Dummy(f"{key[0]}_{key[1]}")
            keys[dummies[obj]] = key

    for d in expr.atoms(sympy.Derivative):
        if isinstance(d.expr, AppliedUndef) and d.expr.func in classes:
            (var, count), *rest = d.variable_count
            if rest or var != TIME or d.expr.args != (TIME,):
                raise ctx.error(f"{d} is not a derivative in t")
            dummy(d, (classes[d.expr.func], int(count)))
    for f in expr.atoms(AppliedUndef):
        if f.func in classes and f.args == (TIME,):
            dummy(f, (classes[f.func], 0))
    e = expr.xreplace(dummies)
    if any(f.func in classes for f in e.atoms(AppliedUndef)):
        raise ctx.error("a variable appears other than as a function of t")
    zs = sorted(keys, key=lambda z: (names.index(keys[z][0]), keys[z][1]))
    coeffs = {}
    for z in zs:
        c = sympy.diff(e, z)
        if c.has(*zs) and sympy.count_ops(c) <= 200 and all(
                not p.base.has(*zs) or (p.exp.is_Integer and abs(p.exp) <= 8)
                for p in c.atoms(sympy.Pow)):
            c = sympy.expand(c)
        if c.has(*zs):
            raise ctx.error(f"the ODE is not linear in {keys[z][0]} and its derivatives")
        if c != 0:
            coeffs[keys[z]] = c
    rest = e.xreplace({z: 0 for z in zs})
    if rest.has(sympy.nan, sympy.zoo):
        rest = sympy.expand(e - sum(coeffs.get(keys[z], 0) * z for z in zs))
        if rest.has(*zs):
            raise ctx.error("the ODE is not linear in its variables")
    coeffs[(None, 0)] = rest
    return coeffs
