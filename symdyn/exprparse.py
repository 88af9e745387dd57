"""Safe parsing of user text into sympy expressions.

This is the only place where text from a problem file or a hand-derived ODE
becomes a sympy expression.  No Python is ever evaluated: the text is split
into tokens here, rewritten (``^`` to ``**``, LaTeX, derivative notations,
implicit products) into a string of numbers, operators and placeholder
names only, parsed with ``ast.parse(..., mode="eval")``, and the tree is
walked with an allow-list of node types that builds sympy objects directly.
Sizes are bounded by :data:`MAX_LENGTH`, :data:`MAX_DEPTH`,
:data:`MAX_NODES`, :data:`MAX_EXPONENT`, :data:`MAX_DIGITS` and
:data:`MAX_ORDER`.

Every fault raises :class:`~symdyn.errors.ExpressionError`.  ``where`` says
where the text came from: a mapping of that error's fields (``file``,
``element``, ``key``, ``line``), or a string put before the message.

>>> import sympy
>>> parse_expression("2*b^2 + 0.5", {"b": sympy.Symbol("b")})
2*b**2 + 1/2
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

TIME = sympy.Symbol("t")  #: the time symbol of every parsed expression
MAX_LENGTH = 2000    #: longest accepted text, in characters
MAX_DEPTH = 50       #: deepest nesting (a chain of + or of * counts once)
MAX_NODES = 2000     #: most expression nodes in the syntax tree
MAX_EXPONENT = 1000  #: largest |n| of a numeric exponent
MAX_DIGITS = 100     #: most digits of a number literal (and of its e-exponent)
MAX_ORDER = 10       #: highest derivative order
_MAX_BITS = 10000    # largest number built (about 3000 digits)
_MAX_ROOT_BITS = 1024  # largest base of a fractional numeric power

_MATH = {f.__name__: f for f in (
    sympy.exp, sympy.sin, sympy.cos, sympy.tan, sympy.sqrt, sympy.log,
    sympy.sinh, sympy.cosh, sympy.tanh, sympy.atan, sympy.asin, sympy.acos,
    sympy.Abs, sympy.Heaviside, sympy.DiracDelta)}
#: Functions an expression may call unless told otherwise.
DEFAULT_FUNCTIONS = tuple(n for n in _MATH if n not in ("Heaviside", "DiracDelta"))
#: Every function the parser knows; an ODE may use all of them.
KNOWN_FUNCTIONS = tuple(_MATH)

_TOKEN_RE = re.compile(r"""
 (?P<ws>[ \t\r\n]+)
|(?P<num>(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?)
|(?P<name>[A-Za-z][A-Za-z0-9]*(?:_[A-Za-z0-9]+)*)
|(?P<cmd>\\(?:[A-Za-z]+|[,;:!\ ]))
|(?P<op>\*\*|[-+*/^(),=])
|(?P<prime>')|(?P<lbrace>\{)|(?P<rbrace>\})|(?P<brack>[][])|(?P<sub>_)
""", re.X)
_BAD_CHARS = {".": "'.' is not allowed (no attribute access; write decimals as 0.5)",
              '"': "strings are not allowed"}
_GREEK = frozenset(
    "alpha beta gamma delta epsilon zeta eta theta iota kappa lambda mu nu xi pi "
    "rho sigma tau upsilon phi chi psi omega Gamma Delta Theta Lambda Xi Pi Sigma "
    "Upsilon Phi Psi Omega".split())
_LATEX_NAMES = {"varepsilon": "epsilon", "vartheta": "theta", "varphi": "phi",
                "ln": "log", "arctan": "atan", "arcsin": "asin", "arccos": "acos",
                **{n: n for n in "sin cos tan exp log sinh cosh tanh sqrt".split()}}
_LATEX_SKIP = frozenset([",", ";", ":", "!", " ", *"quad qquad left right big Big "
                         "bigl bigr Bigl Bigr displaystyle".split()])
_LATEX_TEXT = frozenset("mathrm operatorname mathit text rm".split())
_FRAC = frozenset(("\\frac", "\\dfrac", "\\tfrac"))
_DOTS = {"\\dot": 1, "\\ddot": 2, "\\dddot": 3}
_ALLOWED_NODES = (ast.Expression, ast.BinOp, ast.UnaryOp, ast.Constant, ast.Name,
                  ast.Load, ast.Call, ast.Tuple, ast.Add, ast.Sub, ast.Mult,
                  ast.Div, ast.Pow, ast.USub, ast.UAdd)
_CHAINS = {ast.Add: 1, ast.Sub: 1, ast.Mult: 2, ast.Div: 2}
_NOT_IN_PLAIN = {"cmd": "LaTeX is not accepted here", "prime": "quotes are not allowed",
                 "lbrace": "braces are not allowed; use ( )",
                 "rbrace": "braces are not allowed", "brack": "subscripts [] are not allowed",
                 "sub": "names may not start with '_'"}


@dataclass
class _Tok:
    kind: str  # num name cmd op prime lbrace rbrace brack sub, then dop leaf func
    text: str
    pos: int
    order: int = 0      # derivative order of a name
    value: tuple = ()   # what a leaf or func token stands for


def _op(tok, text):
    return tok.kind == "op" and tok.text == text


class _Context:
    """The text being read and where it came from; makes the errors."""

    def __init__(self, text, where):
        self.text, self.prefix, self.fields = text, None, {}
        if isinstance(where, str):
            self.prefix = where
        elif isinstance(where, Mapping):   # file, element, key, line
            self.fields = dict(where)
        elif where is not None:
            raise TypeError("where must be None, a str or a mapping")

    def error(self, message, pos=None, hint=None):
        text = str(self.text)   # text, or the sympy expression of linear_terms
        text = text if len(text) <= 60 else text[:57] + "..."
        at = f" at character {pos + 1} of" if pos is not None else " in"
        message = f"{message}{at} {text!r}"
        if self.prefix:
            message = f"{self.prefix}: {message}"
        return ExpressionError(message, hint=hint, **self.fields)


class _Names:
    """Resolves names: time functions, then declared symbols, aliases, ``t``,
    functions, ``pi``, and last a unique match ignoring underscores."""

    def __init__(self, symbols, functions, aliases, math, *, allow_t, ode):
        self.symbols, self.aliases = dict(symbols or {}), dict(aliases or {})
        if not all(isinstance(n, str) and isinstance(s, sympy.Basic)
                   for n, s in self.symbols.items()):
            raise TypeError("symbols must map names to sympy objects")
        self.functions = tuple(dict.fromkeys(functions or ()))
        self.math, self.allow_t, self.ode = tuple(math), allow_t, ode
        for alias, target in self.aliases.items():
            if target not in self.functions and target not in self.symbols:
                raise ValueError(f"alias {alias!r} names unknown {target!r}")
        self.known = [*self.functions, *self.symbols, *self.aliases, *self.math,
                      "pi", *(["t"] if allow_t else [])]
        self.atoms = sorted(set(self.known), key=len, reverse=True)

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
        if "_" in text:     # b_1 for the declared b1
            found = [n for n in self.functions + tuple(self.symbols)
                     if n.replace("_", "") == text.replace("_", "")]
            return self.atom(found[0]) if len(found) == 1 else None
        return None

    def time_function(self, text):
        """The time function that ``text`` names, or None."""
        found = self.atom(text)
        return found[1] if found and found[0] == "tf" else None

    def split(self, text):
        """Split ``text`` into known names, longest first, or None."""
        best = [None] * len(text) + [[]]
        for i in range(len(text) - 1, -1, -1):
            best[i] = next(([a] + best[i + len(a)] for a in self.atoms
                            if text.startswith(a, i) and best[i + len(a)] is not None), None)
        return best[0]

    def unknown(self, tok, ctx):
        known = ", ".join(self.known[:40]) + (", ..." if len(self.known) > 40 else "")
        return ctx.error(f"unknown name {tok.text!r}", tok.pos, hint=f"known names: {known}")

    def resolve(self, tok, ctx):
        """Turn a ``name`` token into a ``leaf`` or ``func`` token."""
        found = self.atom(tok.text)
        if found is None:
            raise self.unknown(tok, ctx)
        kind, payload = found
        if tok.order and kind != "tf":
            raise ctx.error(f"{tok.text!r} is not a function of time and cannot be "
                            "differentiated", tok.pos)
        if kind == "tf":
            payload, kind = _function(payload, tok.order, ctx, tok.pos), "sym"
        return _Tok("leaf" if kind == "sym" else "func", tok.text, tok.pos,
                    value=("value" if kind == "sym" else kind, payload, tok.text))


def _function(name, order, ctx, pos=None):
    if order > MAX_ORDER:
        raise ctx.error(f"derivative of order {order} is too high", pos)
    f = sympy.Function(name)(TIME)
    return sympy.Derivative(f, (TIME, order)) if order else f


def _tokenize(text, ctx):
    if not isinstance(text, str):
        raise ctx.error(f"expected text, got {type(text).__name__}")
    if len(text) > MAX_LENGTH:
        raise ctx.error(f"text is longer than {MAX_LENGTH} characters")
    toks, pos = [], 0
    while pos < len(text):
        m = _TOKEN_RE.match(text, pos)
        if m is None:
            raise ctx.error(_BAD_CHARS.get(text[pos], f"{text[pos]!r} is not allowed"), pos)
        kind, s = m.lastgroup, m.group()
        if kind == "num":
            mantissa, _, exponent = s.lower().partition("e")
            if (sum(c.isdigit() for c in mantissa) > MAX_DIGITS or len(exponent) > 4
                    or abs(int(exponent or 0)) > MAX_DIGITS):
                raise ctx.error("number literal is too large", pos)
        if kind != "ws":
            toks.append(_Tok(kind, "**" if s == "^" else s, pos))
        pos = m.end()
    if not toks:
        raise ctx.error("empty expression")
    return toks


def _group(toks, i, ctx, cmd):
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
    raise ctx.error(f"{cmd.text} needs an argument in braces", cmd.pos)


def _plain_text(inner, ctx, cmd):
    if not inner or any(t.kind not in ("name", "num") for t in inner):
        raise ctx.error(f"{cmd.text} must hold a plain name or number", cmd.pos)
    return "".join(t.text for t in inner)


def _words(toks, ctx):
    """LaTeX names and spacing, subscripts (``x_{M}``, ``\\Omega_J``) and dots
    (``\\dot{x}_M``, ``\\ddot x``)."""
    out, i = [], 0
    while i < len(toks):
        tok, i = toks[i], i + 1
        cmd = tok.text[1:] if tok.kind == "cmd" else None
        if tok.kind == "sub":
            if not out or out[-1].kind != "name":
                raise ctx.error("names may not start with '_'", tok.pos)
            inner, i = _group(toks, i, ctx, replace(tok, text="'_'"))
            sub = _plain_text(_words(inner, ctx), ctx, tok)
            out[-1] = replace(out[-1], text=f"{out[-1].text}_{sub}")
        elif tok.text in _DOTS and cmd:
            inner, i = _group(toks, i, ctx, tok)
            inner = _words(inner, ctx)
            if len(inner) != 1 or inner[0].kind != "name":
                raise ctx.error(f"{tok.text} must be applied to one variable", tok.pos)
            out.append(replace(inner[0], order=inner[0].order + _DOTS[tok.text]))
        elif cmd in _LATEX_SKIP:
            if cmd in ("left", "right") and i < len(toks) and toks[i].kind == "brack":
                toks[i] = _Tok("op", "(" if toks[i].text == "[" else ")", toks[i].pos)
        elif cmd in ("cdot", "times"):
            out.append(_Tok("op", "*", tok.pos))
        elif cmd in _GREEK or cmd in _LATEX_NAMES:
            out.append(_Tok("name", _LATEX_NAMES.get(cmd, cmd), tok.pos))
        elif cmd in _LATEX_TEXT:
            inner, i = _group(toks, i, ctx, tok)
            out.append(_Tok("name", _plain_text(inner, ctx, tok), tok.pos))
        elif cmd is None or tok.text in _FRAC:
            out.append(tok)
        else:
            raise ctx.error(f"unknown LaTeX command {tok.text}", tok.pos)
    return out


def _match_order(toks, j):
    """An order ``2``, ``{2}`` or ``(2)`` at ``j``: (order, next) or None."""
    if j < len(toks) and toks[j].kind == "num" and toks[j].text.isdigit():
        return int(toks[j].text), j + 1
    if (j + 2 < len(toks) and toks[j].text in ("(", "{") and toks[j + 2].text in (")", "}")
            and toks[j + 1].kind == "num" and toks[j + 1].text.isdigit()):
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
            if _match_order(toks, j + 1) is None:
                return None
            order, j = _match_order(toks, j + 1)
        name = j < len(toks) and toks[j].kind == "name" and names.time_function(toks[j].text)
        if name and not toks[j].order:
            return order, name, _skip_call_t(toks, j + 1)
        return order, None, j
    m = re.fullmatch(r"d([0-9]*)([A-Za-z].*)", tok.text)
    name = m and names.atom(tok.text) is None and names.time_function(m.group(2))
    if name:
        return int(m.group(1)) if m.group(1) else None, name, _skip_call_t(toks, j + 1)
    return None


def _match_denominator(toks, j):
    """``dt``, ``d t``, ``dt^2``, ``dt^{2}``, ``dt2``: (order, next) or None."""
    text = toks[j].text if j < len(toks) and toks[j].kind == "name" else ""
    if re.fullmatch(r"dt[0-9]+", text):
        return int(text[2:]), j + 1
    if text == "dt":
        j += 1
    elif text == "d" and j + 1 < len(toks) and toks[j + 1].text == "t":
        j += 2
    else:
        return None
    return _match_order(toks, j + 1) if j < len(toks) and _op(toks[j], "**") else (1, j)


def _derivative(num, den, pos, ctx):
    order = num[0] or 1
    if order != den[0]:
        raise ctx.error(f"derivative orders differ: d^{order} over dt^{den[0]}", pos)
    return _Tok("dop" if num[1] is None else "name", num[1] or "d/dt", pos, order=order)


def _collapse_calls(toks, names, ctx):
    """``v_M(t)``, ``v_M'(t)``: drop the ``(t)`` after a time function."""
    out, i = [], 0
    while i < len(toks):
        tok, i = toks[i], i + 1
        out.append(tok)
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
    """``\\frac{a}{b}``: a Leibniz derivative, or else ``(a)/(b)``."""
    out, i = [], 0
    while i < len(toks):
        tok = toks[i]
        if tok.kind != "cmd":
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
            out.append(_derivative(num, den, tok.pos, ctx))
        else:
            left, right, slash = (_Tok("op", s, tok.pos) for s in "()/")
            out += [left, *top, right, slash, left, *bottom, right]
    return out


def _ode_tokens(toks, names, ctx):
    """Rewrite one side of an ODE into leaf, func, num and op tokens."""
    toks = [_Tok("op", "(" if t.kind == "lbrace" else ")", t.pos)
            if t.kind in ("lbrace", "rbrace") else t
            for t in _fracs(_words(toks, ctx), names, ctx)]
    out, i = [], 0
    while i < len(toks):            # Leibniz inline: dv_M/dt, d^2 x/dt^2, d/dt
        num = _match_numerator(toks, i, names)
        den = (_match_denominator(toks, num[2] + 1)
               if num and num[2] < len(toks) and _op(toks[num[2]], "/") else None)
        if den:
            out.append(_derivative(num, den, toks[i].pos, ctx))
            i = den[1]
        else:
            out.append(toks[i])
            i += 1
    toks = []
    for tok in out:                 # products inside one word: bx is b*x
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
    for i, tok in enumerate(toks):  # d/dt x, d/dt (...)
        dop = toks[i - 1] if i and toks[i - 1].kind == "dop" else None
        if dop and tok.kind == "name" and names.time_function(tok.text):
            tok = replace(tok, order=tok.order + dop.order)
        elif dop and _op(tok, "("):
            out.append(_Tok("func", "d/dt", dop.pos, value=("dop", dop.order, "d/dt")))
        elif dop or (tok.kind == "dop" and i + 1 == len(toks)):
            raise ctx.error("d/dt must be followed by a variable or by ( )", tok.pos)
        if tok.kind != "dop":
            out.append(names.resolve(tok, ctx) if tok.kind == "name" else tok)
    return out


def _emit(toks, ctx, implicit):
    """Join tokens into Python source of placeholders; return (source, table)."""
    parts, table, depth, prev = [], {}, 0, None
    for tok in toks + [None]:
        if prev is not None and prev.kind == "func" and (tok is None or not _op(tok, "(")):
            raise ctx.error(f"function {prev.text} needs its argument in ( )", prev.pos)
        if tok is None:
            break
        if tok.kind not in ("num", "op", "leaf", "func"):
            raise ctx.error(f"unexpected {tok.text!r}", tok.pos)
        if (implicit and prev is not None and (prev.kind in ("num", "leaf") or _op(prev, ")"))
                and (tok.kind in ("leaf", "func") or _op(tok, "(")
                     or (tok.kind == "num" and prev.kind != "num"))):
            parts.append("*")
        depth += _op(tok, "(") - _op(tok, ")")
        if depth > MAX_DEPTH:
            raise ctx.error("expression is nested too deeply", tok.pos)
        if tok.kind in ("leaf", "func"):
            parts.append(f"_{tok.kind[0]}{len(table)}")
            table[parts[-1]] = tok.value
        else:
            parts.append(str(int(tok.text)) if tok.text.isdigit() else tok.text)
        prev = tok
    return " ".join(parts), table


class _Builder:
    """Check a syntax tree against the allow-list, then build it in sympy."""

    def __init__(self, source, table, ctx):
        self.source, self.table, self.ctx = source, table, ctx
        self.budget = 2 * MAX_ORDER   # total order of diff() and d/dt (...)

    def check(self, tree):
        count, stack = 0, [(tree, 1)]
        while stack:
            node, depth = stack.pop()
            count += isinstance(node, ast.expr)
            if not isinstance(node, _ALLOWED_NODES):
                raise self.ctx.error(f"{type(node).__name__} is not allowed")
            if count > MAX_NODES or depth > MAX_DEPTH:
                raise self.ctx.error("expression is too large or nested too deeply")
            for child in ast.iter_child_nodes(node):
                same = (isinstance(node, ast.BinOp) and child is node.left
                        and isinstance(child, ast.BinOp)
                        and _CHAINS.get(type(child.op), 0) == _CHAINS.get(type(node.op)))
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
                args.append(-value if op is ast.Sub else
                            self.power(value, sympy.S.NegativeOne) if op is ast.Div else value)
            return sympy.Add(*args) if group == 1 else sympy.Mul(*args)
        if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Pow):
            return self.power(self.build(node.left), self.build(node.right))
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
            value = self.build(node.operand)
            return -value if isinstance(node.op, ast.USub) else value
        if isinstance(node, ast.Constant) and type(node.value) in (int, float):
            exact = Fraction(ast.get_source_segment(self.source, node))  # "0.1" is 1/10
            return sympy.Rational(exact.numerator, exact.denominator)
        if isinstance(node, ast.Name) and node.id in self.table:
            kind, value, text = self.table[node.id]
            if kind != "value":
                raise self.ctx.error(f"function {text} needs its argument in ( )")
            return value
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
        if not isinstance(node.func, ast.Name) or node.func.id not in self.table:
            raise self.ctx.error("only the known functions may be called")
        kind, payload, text = self.table[node.func.id]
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
        """``diff(f, t, 2)``, ``diff(f, t, t)``, ``Derivative(f, (t, 2))``."""
        if not nodes or isinstance(nodes[0], ast.Tuple):
            raise self.ctx.error(f"{text}() needs an expression to differentiate")
        expr, order, after_t = self.build(nodes[0]), 0, False
        for arg in nodes[1:]:
            items = arg.elts if isinstance(arg, ast.Tuple) else [arg]
            if isinstance(arg, ast.Tuple) and len(items) != 2:
                raise self.ctx.error(f"{text}(): write (t, n)")
            for value in map(self.build, items):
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
        """Differentiate by linearity: sums of constants times variables."""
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
                and len(dep.variable_count) == 1 and dep.variable_count[0][0] == TIME):
            return _function(dep.expr.func.__name__, dep.variable_count[0][1] + order, self.ctx)
        if not dep.atoms(AppliedUndef) and sympy.count_ops(dep) * order <= 40:
            return sympy.diff(dep, (TIME, order))
        raise self.ctx.error(f"cannot differentiate {dep}: only sums of variables "
                             "times constants")


def _to_sympy(toks, ctx, implicit):
    source, table = _emit(toks, ctx, implicit)
    try:
        tree = ast.parse(source, mode="eval")
    except (SyntaxError, ValueError, MemoryError, RecursionError):
        raise ctx.error("invalid syntax") from None
    builder = _Builder(source, table, ctx)
    builder.check(tree)
    expr = builder.build(tree)
    if not isinstance(expr, sympy.Expr):
        raise ctx.error("not an expression")
    if expr.has(sympy.zoo, sympy.nan, sympy.oo, -sympy.oo):
        raise ctx.error("division by zero or an infinite value")
    if any(max(abs(r.p).bit_length(), r.q.bit_length()) > _MAX_BITS
           for r in expr.atoms(sympy.Rational)):
        raise ctx.error("a number in the expression is too large")
    return expr


def parse_expression(text, symbols, *, where=None, allow_t=False, functions=None):
    """Parse an expression in declared names, without evaluating any Python.

    Parameters
    ----------
    text : str, int or float
        Python-like syntax, ``^`` also a power, products with ``*``.
        Decimals are exact (``"0.5"`` is ``1/2``).
    symbols : Mapping[str, sympy.Symbol]
        Declared names.  A declared name always means its symbol, even
        ``I``, ``E``, ``N``, ``S``, ``Q``, ``gamma`` or ``lambda``.
    where : Mapping or str, optional
        The ``file``, ``element``, ``key``, ``line`` fields of the error,
        or a string put before its message.
    allow_t : bool
        Whether the undeclared name ``t`` means :data:`TIME`.
    functions : iterable of str, optional
        Callable functions, from :data:`KNOWN_FUNCTIONS`; default
        :data:`DEFAULT_FUNCTIONS`.  ``pi`` is the only constant; any other
        undeclared name is an error that lists the known names.

    Returns
    -------
    sympy.Expr

    Raises
    ------
    ExpressionError
        For text that is not such an expression, or that is too large.

    Examples
    --------
    >>> import sympy
    >>> parse_expression("lambda*E/3", {"lambda": sympy.Symbol("lambda"), "E": sympy.Symbol("E")})
    E*lambda/3
    """
    functions = DEFAULT_FUNCTIONS if functions is None else tuple(functions)
    if set(functions) - set(_MATH):
        raise ValueError(f"unknown functions: {sorted(set(functions) - set(_MATH))}")
    if isinstance(text, (int, float)) and not isinstance(text, bool):
        text = repr(text)
    ctx = _Context(text if isinstance(text, str) else repr(text), where)
    names = _Names(symbols, (), None, functions, allow_t=allow_t, ode=False)
    toks = _tokenize(text, ctx)
    for tok in toks:
        if tok.kind in _NOT_IN_PLAIN or _op(tok, "="):
            raise ctx.error(_NOT_IN_PLAIN.get(tok.kind, "'=' is not allowed here"), tok.pos)
    toks = [names.resolve(t, ctx) if t.kind == "name" else t for t in toks]
    return _to_sympy(toks, ctx, implicit=False)


def parse_ode(text, symbols, functions, *, aliases=None, where=None):
    """Parse a hand-derived ODE ``lhs = rhs`` and return ``lhs - rhs``.

    A time function ``f`` becomes ``f(t)``, its derivatives
    ``Derivative(f(t), (t, k))``, written as primes (``x''``), calls
    (``v_M'(t)``), Leibniz (``dv_M/dt``, ``d^2 x_M/dt^2``, ``d2x/dt2``,
    ``d/dt (...)``), ``diff(x_M, t, 2)``, ``Derivative(x_M(t), (t, 2))`` or
    LaTeX (``\\frac{d^2 x_M}{dt^2}``, ``\\frac{d}{dt} x``, ``\\dot{x}_M``,
    ``\\ddot x``).  Also read: implicit products (``5v_M'``, ``2 b x``,
    ``bx``), ``\\Omega_J``, ``T_{b1}``, ``b_1`` for the declared ``b1``,
    ``\\cdot``, ``\\left( \\right)`` and braces.  A Leibniz form is a
    derivative even where ``d`` is declared.

    Parameters
    ----------
    text : str
        The equation, or an expression equal to zero.
    symbols : Mapping[str, sympy.Symbol]
        Declared names (parameters, elements).
    functions : iterable of str
        The time functions: outputs such as ``v_M``, inputs such as ``F``.
        A time function wins over a symbol of the same name.
    aliases : Mapping[str, str], optional
        Short names, e.g. ``{"x": "x_M"}``; ``x`` is unknown without one.
    where : Mapping or str, optional
        As in :func:`parse_expression`.

    Returns
    -------
    sympy.Expr
        ``lhs - rhs``; it may hold ``t``, ``pi`` and :data:`KNOWN_FUNCTIONS`.

    Raises
    ------
    ExpressionError

    Examples
    --------
    >>> parse_ode(r"5 \\frac{dx}{dt} = F", {}, ["x_M", "F"], aliases={"x": "x_M"})
    -F(t) + 5*Derivative(x_M(t), t)
    """
    ctx = _Context(text if isinstance(text, str) else repr(text), where)
    names = _Names(symbols, functions, aliases, KNOWN_FUNCTIONS, allow_t=True, ode=True)
    toks = _tokenize(text, ctx)
    cuts = [i for i, tok in enumerate(toks) if _op(tok, "=")]
    if len(cuts) > 1:
        raise ctx.error("an equation has one '='", toks[cuts[1]].pos)
    sides = [toks[:cuts[0]], toks[cuts[0] + 1:]] if cuts else [toks]
    if not all(sides):
        raise ctx.error("one side of '=' is empty")
    values = [_to_sympy(_ode_tokens(s, names, ctx), ctx, implicit=True) for s in sides]
    return values[0] - values[1] if cuts else values[0]


def linear_terms(expr, functions, *, where=None):
    """Split a linear ODE ``lhs - rhs`` into its coefficients.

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
        ``{(name, k): coefficient of d^k name/dt^k}`` for each nonzero one,
        by ``functions`` then ``k``, and last ``{(None, 0): the rest}``.
        A coefficient may hold ``t``.

    Raises
    ------
    ExpressionError
        When ``expr`` is not linear in the functions and their derivatives.

    Examples
    --------
    >>> linear_terms(parse_ode("5 v_M' + 2 v_M = 10", {}, ["v_M"]), ["v_M"])
    {('v_M', 0): 2, ('v_M', 1): 5, (None, 0): -10}
    """
    if not isinstance(expr, sympy.Expr):
        raise TypeError("linear_terms needs a sympy expression")
    ctx = _Context(expr, where)
    names = list(dict.fromkeys(functions))
    classes = {sympy.Function(n): n for n in names}
    dummies, keys = {}, {}
    for d in expr.atoms(sympy.Derivative):
        if isinstance(d.expr, AppliedUndef) and d.expr.func in classes:
            (var, count), *more = d.variable_count
            if more or var != TIME or d.expr.args != (TIME,):
                raise ctx.error(f"{d} is not a derivative in t")
            dummies[d] = sympy.Dummy()
            keys[dummies[d]] = (classes[d.expr.func], int(count))
    for f in expr.atoms(AppliedUndef):
        if f.func in classes and f.args == (TIME,):
            dummies[f] = sympy.Dummy()
            keys[dummies[f]] = (classes[f.func], 0)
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
            c = sympy.expand(c)     # e.g. b*(x + 1)**2 - b*x**2
        if c.has(*zs):
            raise ctx.error(f"the ODE is not linear in {keys[z][0]} and its derivatives")
        if c != 0:
            coeffs[keys[z]] = c
    rest = e.xreplace({z: sympy.S.Zero for z in zs})
    if rest.has(sympy.nan, sympy.zoo) or rest.has(*zs):
        rest = sympy.expand(e - sum(coeffs.get(keys[z], 0) * z for z in zs))
        if rest.has(*zs):
            raise ctx.error("the ODE is not linear in its variables")
    coeffs[(None, 0)] = rest
    return coeffs
