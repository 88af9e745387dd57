"""Names and where text came from, for the safe parser (:mod:`.expressions`).

:class:`NameTable` resolves the names of an expression or ODE (declared
symbols, time functions, aliases, ``t``, functions, ``pi``, ``b_1`` for a
declared ``b1``) without copying or scanning the declared names, so that a
problem of 40,000 parameters parses each value in time independent of the
others. :class:`ParseContext` holds the text and makes the errors.
"""

from __future__ import annotations

import functools
import itertools
from collections.abc import Mapping

import sympy

from ..errors import ExpressionError
from .notation import Tok

__all__ = ["TIME", "MAX_ORDER", "UnknownNameError", "ParseContext", "NameTable", "plain_index",
           "function_of_time"]

TIME = sympy.Symbol("t")  #: the time symbol of every parsed expression
MAX_ORDER = 10       #: highest derivative order


class UnknownNameError(ExpressionError):
    """An expression that uses a name nobody declared; ``name`` is that name."""

    def __init__(self, message, *, name, **fields):
        super().__init__(message, **fields)
        self.name = name


class ParseContext:
    """The text being read and where it came from; makes the errors."""

    def __init__(self, text, where):
        self.text, self.prefix, self.fields = text, None, {}
        if isinstance(where, str):
            self.prefix = where
        elif isinstance(where, Mapping):   # file, element, key, line
            self.fields = dict(where)
        elif where is not None:
            raise TypeError("where must be None, a str or a mapping")

    def error(self, message, pos=None, hint=None, **extra):
        text = str(self.text)   # text, or the sympy expression of linear_terms
        text = text if len(text) <= 60 else text[:57] + "..."
        at = f" at character {pos + 1} of" if pos is not None else " in"
        message = f"{message}{at} {text!r}"
        if self.prefix:
            message = f"{self.prefix}: {message}"
        cls = UnknownNameError if "name" in extra else ExpressionError
        return cls(message, hint=hint, **extra, **self.fields)


class NameTable:
    """Resolves names: time functions, then declared symbols, aliases, ``t``,
    functions, ``pi``, and last a unique match ignoring underscores."""

    def __init__(self, symbols, functions, aliases, math, *, allow_t, ode, operator=None):
        # read in place, never copied or scanned: a value parses in time independent of
        # the number of declared names (a ``plain_index`` attribute, if any, is used)
        self.symbols = symbols if isinstance(symbols, Mapping) else dict(symbols or {})
        self.aliases = dict(aliases or {})
        self.functions = tuple(dict.fromkeys(functions or ()))
        self.math, self.allow_t, self.ode = tuple(math), allow_t, ode
        for alias, target in self.aliases.items():
            if target not in self.functions and target not in self.symbols:
                raise ValueError(f"alias {alias!r} names unknown {target!r}")
        # the operator d/dt, unless the name is declared (a declared name is a plain symbol)
        declared = operator in self.functions or operator in self.symbols or \
            operator in self.aliases
        self.operator = operator if operator and not declared else None
        self.operator_symbol = sympy.Dummy(operator) if self.operator else None

    def names(self):
        """Every name, in order (a generator)."""
        yield from itertools.chain(self.functions, self.symbols, self.aliases, self.math, ["pi"],
                                   ["t"] * self.allow_t, [self.operator] * bool(self.operator))

    @functools.cached_property
    def _atoms(self):
        names = frozenset(self.names())
        return names, max(map(len, names), default=0)

    @functools.cached_property
    def _plain(self):       # names by their spelling without underscores
        index = getattr(self.symbols, "plain_index", None) or plain_index(self.symbols)
        extra = plain_index(self.functions)
        return {k: extra.get(k, []) + index.get(k, []) for k in set(extra) | set(index)} \
            if extra else index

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
        if text == self.operator:
            return "sym", self.operator_symbol
        if text in self.math:
            return "math", text
        if text == "pi":
            return "sym", sympy.pi
        if self.ode and text in ("diff", "Derivative"):
            return "diff", text
        if "_" in text:     # b_1 for the declared b1
            found = self._plain.get(text.replace("_", ""), [])
            return self.atom(found[0]) if len(found) == 1 else None
        return None

    def time_function(self, text):
        """The time function that ``text`` names, or None."""
        found = self.atom(text)
        return found[1] if found and found[0] == "tf" else None

    def split(self, text):
        """Split ``text`` into known names, longest first, or None."""
        names, longest = self._atoms
        best = [None] * len(text) + [[]]
        for i in range(len(text) - 1, -1, -1):
            best[i] = next(([text[i:j]] + best[j]
                            for j in range(min(len(text), i + longest), i, -1)
                            if best[j] is not None and text[i:j] in names), None)
        return best[0]

    def unknown(self, tok, ctx):
        first = list(itertools.islice(dict.fromkeys(self.names()), 41))   # each name once
        known = ", ".join(first[:40]) + (", ..." if len(first) > 40 else "")
        return ctx.error(f"unknown name {tok.text!r}", tok.pos, hint=f"known names: {known}",
                         name=tok.text)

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
            payload, kind = function_of_time(payload, tok.order, ctx, tok.pos), "sym"
        return Tok("leaf" if kind == "sym" else "func", tok.text, tok.pos,
                   value=("value" if kind == "sym" else kind, payload, tok.text))


def plain_index(names):
    """``{name without underscores: [names]}`` (what ``b_1`` may stand for)."""
    index = {}
    for n in names:
        index.setdefault(n.replace("_", ""), []).append(n)
    return index


def function_of_time(name, order, ctx, pos=None):
    if order > MAX_ORDER:
        raise ctx.error(f"derivative of order {order} is too high", pos)
    f = sympy.Function(name)(TIME)
    return sympy.Derivative(f, (TIME, order)) if order else f
