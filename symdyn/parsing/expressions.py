"""Safe parsing of user text into sympy expressions.

This is the only place where text from a problem file or a hand-derived ODE
becomes a sympy expression.  No Python is ever evaluated: the text is split
into tokens here, rewritten (``^`` to ``**``; for an ODE, LaTeX, derivative
notations and implicit products, by the private :mod:`symdyn.parsing.notation`)
into a string of numbers, operators and placeholder
names only, parsed with ``ast.parse(..., mode="eval")``, and the tree is
walked with an allow-list of node types that builds sympy objects directly.
Sizes are bounded by :data:`MAX_LENGTH`, :data:`MAX_DEPTH`,
:data:`MAX_NODES`, :data:`MAX_EXPONENT`, :data:`MAX_DIGITS` and
:data:`MAX_ORDER`, the cost of what is built by :mod:`symdyn.parsing.bounds`.

Every fault raises :class:`~symdyn.errors.ExpressionError` (an undeclared
name: its subclass :class:`UnknownNameError`, which holds the name).  ``where`` says
where the text came from: a mapping of that error's fields (``file``,
``element``, ``key``, ``line``), or a string put before the message.

>>> import sympy
>>> parse_expression("2*b^2 + 0.5", {"b": sympy.Symbol("b")})
2*b**2 + 1/2
"""

from __future__ import annotations

import ast
import re
from fractions import Fraction

import sympy
from sympy.core.function import AppliedUndef

from .bounds import too_costly
from .names import (MAX_ORDER, TIME, NameTable, ParseContext, UnknownNameError,
                    function_of_time, plain_index)
from .notation import Tok, is_op, ode_tokens
from .operator import OperatorMisuse, operator_terms

__all__ = [
    "TIME", "DEFAULT_FUNCTIONS", "KNOWN_FUNCTIONS", "MAX_LENGTH", "MAX_DEPTH",
    "MAX_NODES", "MAX_EXPONENT", "MAX_DIGITS", "MAX_ORDER",
    "UnknownNameError", "parse_expression", "parse_ode", "linear_terms",
    "ParseContext", "NameTable", "plain_index",
]

MAX_LENGTH = 2000    #: longest accepted text, in characters
MAX_DEPTH = 50       #: deepest nesting (a chain of + or of * counts once)
MAX_NODES = 2000     #: most expression nodes in the syntax tree
MAX_EXPONENT = 1000  #: largest |n| of a numeric exponent
MAX_DIGITS = 100     #: most digits of a number literal (and of its e-exponent)
_MAX_BITS = 10000    # largest number built (about 3000 digits)
_MAX_ROOT_BITS = 1024  # largest base of a fractional numeric power

_MATH = {f.__name__: f for f in (
    sympy.exp, sympy.sin, sympy.cos, sympy.tan, sympy.sqrt, sympy.log,
    sympy.sinh, sympy.cosh, sympy.tanh, sympy.atan, sympy.asin, sympy.acos,
    sympy.Abs, sympy.Heaviside, sympy.DiracDelta)}
_MATH["abs"] = sympy.Abs        # as a law is written: c2*v*abs(v)
_MATH["sign"] = sympy.sign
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
_ALLOWED_NODES = (ast.Expression, ast.BinOp, ast.UnaryOp, ast.Constant, ast.Name,
                  ast.Load, ast.Call, ast.Tuple, ast.Add, ast.Sub, ast.Mult,
                  ast.Div, ast.Pow, ast.USub, ast.UAdd)
_CHAINS = {ast.Add: 1, ast.Sub: 1, ast.Mult: 2, ast.Div: 2}
_NOT_IN_PLAIN = {"cmd": "LaTeX is not accepted here", "prime": "quotes are not allowed",
                 "lbrace": "braces are not allowed; use ( )",
                 "rbrace": "braces are not allowed", "brack": "subscripts [] are not allowed",
                 "sub": "names may not start with '_'"}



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
            toks.append(Tok(kind, "**" if s == "^" else s, pos))
        pos = m.end()
    if not toks:
        raise ctx.error("empty expression")
    return toks


def _emit(toks, ctx, implicit):
    """Join tokens into Python source of placeholders; return (source, table)."""
    parts, table, depth, prev = [], {}, 0, None
    for tok in toks + [None]:
        if prev is not None and prev.kind == "func" and (tok is None or not is_op(tok, "(")):
            raise ctx.error(f"function {prev.text} needs its argument in ( )", prev.pos)
        if tok is None:
            break
        if tok.kind not in ("num", "op", "leaf", "func"):
            raise ctx.error(f"unexpected {tok.text!r}", tok.pos)
        if (implicit and prev is not None and (prev.kind in ("num", "leaf") or is_op(prev, ")"))
                and (tok.kind in ("leaf", "func") or is_op(tok, "(")
                     or (tok.kind == "num" and prev.kind != "num"))):
            parts.append("*")
        depth += is_op(tok, "(") - is_op(tok, ")")
        if depth > MAX_DEPTH:
            raise ctx.error("expression is nested too deeply", tok.pos)
        if tok.kind in ("leaf", "func"):
            parts.append(f"_{tok.kind[0]}{len(table)}")
            table[parts[-1]] = tok.value
        else:
            parts.append(str(int(tok.text)) if tok.text.isdigit() else tok.text)
        prev = tok
    return " ".join(parts), table


class _TreeBuilder:
    """Check a syntax tree against the allow-list, then build it in sympy."""

    def __init__(self, source, table, ctx):
        self.source, self.table, self.ctx = source, table, ctx
        self.budget = 2 * MAX_ORDER   # total order of diff(), d/dt (...) and D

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
                elif value.is_Integer and after_t and value > MAX_ORDER:
                    raise self.ctx.error(f"{text}(): derivatives of too high an order (the "
                                         f"limit is {MAX_ORDER})")
                else:
                    raise self.ctx.error(f"{text}(): differentiate with respect to t only")
        return self.differentiate(expr, order or 1)

    def differentiate(self, expr, order):
        self.budget -= order
        if self.budget < 0 or order > MAX_ORDER:
            raise self.ctx.error(f"derivatives of too high an order (the limit is {MAX_ORDER}, "
                                 f"{2 * MAX_ORDER} in all)")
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
            return function_of_time(dep.func.__name__, order, self.ctx)
        if (isinstance(dep, sympy.Derivative) and isinstance(dep.expr, AppliedUndef)
                and len(dep.variable_count) == 1 and dep.variable_count[0][0] == TIME):
            return function_of_time(dep.expr.func.__name__, dep.variable_count[0][1] + order,
                                    self.ctx)
        if not dep.atoms(AppliedUndef) and sympy.count_ops(dep) * order <= 40:
            return sympy.diff(dep, (TIME, order))
        raise self.ctx.error(f"cannot differentiate {dep}: only sums of variables "
                             "times constants")

    def operate(self, expr, dop, name):
        """Apply the operator ``dop`` (D = d/dt) where ``expr`` holds it:
        ``sum_k D^k c_k`` becomes ``sum_k d^k c_k/dt^k``."""
        try:
            terms = operator_terms(expr, dop, MAX_ORDER)
        except OperatorMisuse as exc:
            raise self.ctx.error(exc.message(name)) from None
        out = []
        for k, c in terms:
            if k and not c.atoms(AppliedUndef):
                raise self.ctx.error(OperatorMisuse("unapplied").message(name))
            out.append(self.differentiate(c, k) if k else c)
        return sympy.Add(*out)


def _to_sympy(toks, ctx, implicit, names=None):
    source, table = _emit(toks, ctx, implicit)
    try:
        tree = ast.parse(source, mode="eval")
    except (SyntaxError, ValueError, MemoryError, RecursionError):
        raise ctx.error("invalid syntax") from None
    builder = _TreeBuilder(source, table, ctx)
    builder.check(tree)
    expr = builder.build(tree)
    if not isinstance(expr, sympy.Expr):
        raise ctx.error("not an expression")
    dop = names.operator_symbol if names is not None else None
    if dop is not None and expr.has(dop):
        expr = builder.operate(expr, dop, names.operator)
    if expr.has(sympy.zoo, sympy.nan, sympy.oo, -sympy.oo):
        raise ctx.error("division by zero or an infinite value")
    if any(max(abs(r.p).bit_length(), r.q.bit_length()) > _MAX_BITS
           for r in expr.atoms(sympy.Rational)):
        raise ctx.error("a number in the expression is too large")
    why = too_costly(expr)
    if why:
        raise ctx.error(why)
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
    ctx = ParseContext(text if isinstance(text, str) else repr(text), where)
    names = NameTable(symbols, (), None, functions, allow_t=allow_t, ode=False)
    toks = _tokenize(text, ctx)
    for tok in toks:
        if tok.kind in _NOT_IN_PLAIN or is_op(tok, "="):
            raise ctx.error(_NOT_IN_PLAIN.get(tok.kind, "'=' is not allowed here"), tok.pos)
    toks = [names.resolve(t, ctx) if t.kind == "name" else t for t in toks]
    return _to_sympy(toks, ctx, implicit=False)


def parse_ode(text, symbols, functions, *, aliases=None, where=None, operator=None):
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
    operator : str, optional
        A name for the operator d/dt, e.g. ``"D"``: ``D^k`` applied to the
        variable or input it multiplies (``D^2 x + 3 D x = F``,
        ``(M D^2 + b D + k) x_M = F``).  Ignored when the name is declared
        (a symbol, a time function or an alias): a declared name is a plain
        symbol.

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
    >>> parse_ode("(D^2 + 2D + 4) v = 2 D V", {}, ["v", "V"], operator="D")
    4*v(t) - 2*Derivative(V(t), t) + 2*Derivative(v(t), t) + Derivative(v(t), (t, 2))
    """
    ctx = ParseContext(text if isinstance(text, str) else repr(text), where)
    names = NameTable(symbols, functions, aliases, KNOWN_FUNCTIONS, allow_t=True, ode=True,
                   operator=operator)
    toks = _tokenize(text, ctx)
    cuts = [i for i, tok in enumerate(toks) if is_op(tok, "=")]
    if len(cuts) > 1:
        raise ctx.error("an equation has one '='", toks[cuts[1]].pos)
    sides = [toks[:cuts[0]], toks[cuts[0] + 1:]] if cuts else [toks]
    if not all(sides):
        raise ctx.error("one side of '=' is empty")
    values = [_to_sympy(ode_tokens(s, names, ctx), ctx, implicit=True, names=names)
              for s in sides]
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
    ctx = ParseContext(expr, where)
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
