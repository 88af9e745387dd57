"""The ``[variants]`` table of a problem file: how to draw per-student values.

Read and validated with the rest of the file (:mod:`symdyn.model.problem`);
drawing and solving the variants is :mod:`symdyn.course.variants`.  For each
varied parameter a range ``{ min, max, step }`` (without ``step``: values
drawn to 2 significant figures) or a list of choices; ``require``, a list of
conditions every variant's solution meets, each a comparison chain of
numbers, parameters and key figures of the problem's outputs; and
``statement``, the problem's statement for a variant, with ``{{name}}``
standing for the variant's value of a parameter.

Conditions are read by the safe parser (:func:`~symdyn.parsing.expressions.parse_expression`):
a key figure ``zeta(x_M)`` becomes a placeholder symbol before parsing, the
comparisons are split off first, nothing is ever evaluated as Python.

>>> import sympy
>>> c = parse_condition("0.2 <= zeta(x_M) <= 0.7", {"k": sympy.Symbol("k")}, ["x_M"])
>>> c.ops, [f for f, _ in c.figures.values()]
(('<=', '<='), ['zeta'])
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from difflib import get_close_matches
from fractions import Fraction

import sympy

from ..errors import ExpressionError
from ..parsing.expressions import DEFAULT_FUNCTIONS, UnknownNameError, parse_expression

__all__ = ["KEY_FIGURES", "FREQUENCY_FIGURES", "VARIANT_KEYS", "Range", "Choices", "Condition", "VariantSpec",
           "parse_condition", "read_variants", "ConditionError", "fill_statement",
           "two_figures"]

#: The key figures a ``require`` condition can name, and what each is.
KEY_FIGURES = {
    "zeta": "the damping ratio (a second-order output)",
    "wn": "the natural frequency omega_n, rad/s",
    "wd": "the damped natural frequency omega_d, rad/s",
    "tau": "the slowest time constant, s (1/(zeta omega_n) for an oscillation)",
    "final": "the final value",
    "overshoot": "the overshoot, percent of the step (0 when the response does not pass its "
                 "final value)",
    "peak_time": "the time of the peak, s",
    "settling_time": "the 2 % settling time, s",
}
#: The frequency-response figures a condition can name too (symdyn.frequency; not columns
#: of the variants' summary): of the output's transfer function from the sinusoidal input,
#: else the first declared.
FREQUENCY_FIGURES = {
    "bandwidth": "the -3 dB bandwidth, rad/s",
    "resonance": "the frequency of the highest peak of |G(jw)|, rad/s",
    "dc_gain": "the gain at w = 0, |G(0)|",
}
_FIGURES = {**KEY_FIGURES, **FREQUENCY_FIGURES}
#: The keys of ``[variants]`` that are not parameters.
VARIANT_KEYS = ("require", "statement")
#: Most choices of one parameter, and most conditions.
MAX_CHOICES = 1000
MAX_CONDITIONS = 50
#: A 2-significant-figure draw spans at most this many decades.
MAX_DECADES = 30

_OPS = re.compile(r"(<=|>=|==|!=|<|>)")
_CALL = re.compile(r"\b([A-Za-z][A-Za-z0-9_]*)\s*\(\s*([A-Za-z][A-Za-z0-9_]*)\s*\)")
_OPEN = re.compile(r"\b([A-Za-z][A-Za-z0-9_]*)\s*\(")
_PLACE = re.compile(r"\{\{\s*([A-Za-z][A-Za-z0-9_]*)\s*\}\}")


class ConditionError(ExpressionError):
    """A ``require`` condition that cannot be read."""


@dataclass(frozen=True)
class Range:
    """Values from ``low`` to ``high``: every ``step`` from ``low``, or (no step)
    any number with 2 significant figures."""

    name: str
    low: Fraction
    high: Fraction
    step: Fraction | None = None

    def count(self):
        """How many values a stepped range holds (None without a step)."""
        if self.step is None:
            return None
        return int((self.high - self.low) // self.step) + 1


@dataclass(frozen=True)
class Choices:
    """One of ``values`` (numbers or expression strings, as the file gives them)."""

    name: str
    values: tuple


@dataclass(frozen=True)
class Condition:
    """``operands[0] ops[0] operands[1] ...``; ``figures`` maps each placeholder
    symbol in the operands to its ``(key figure, output)``."""

    text: str
    operands: tuple
    ops: tuple
    figures: dict = field(default_factory=dict)


@dataclass(frozen=True)
class VariantSpec:
    """A validated ``[variants]`` table."""

    parameters: tuple           # Range and Choices, in the file's order
    require: tuple = ()         # Condition
    statement: str | None = None

    @property
    def names(self):
        return tuple(p.name for p in self.parameters)


def two_figures(x):
    """``x`` rounded to 2 significant figures, exactly (a Fraction).

    >>> two_figures(Fraction(1234)), two_figures(Fraction(-0.0456))
    (Fraction(1200, 1), Fraction(-23, 500))
    """
    x = Fraction(x)
    if x == 0:
        return x
    sign, a = (1 if x > 0 else -1), abs(x)
    e = len(str(a.numerator)) - len(str(a.denominator))     # 10^(e-1) <= a < 10^(e+1)
    while Fraction(10) ** e > a:
        e -= 1
    while Fraction(10) ** (e + 1) <= a:
        e += 1
    q = Fraction(10) ** (e - 1)                             # 10^e <= a < 10^(e+1)
    n = a / q
    r = int(n)                                              # round half up, exactly
    if n - r >= Fraction(1, 2):
        r += 1
    return sign * r * q


def _number(raw):
    """A TOML number as an exact Fraction (a float as it is typed: 0.1 is 1/10)."""
    if isinstance(raw, bool) or not isinstance(raw, (int, float)):
        return None
    if isinstance(raw, float) and (raw != raw or raw in (float("inf"), float("-inf"))):
        return None
    return Fraction(repr(raw)) if isinstance(raw, float) else Fraction(raw)


def parse_condition(text, symbols, outputs):
    """A ``require`` condition read into a :class:`Condition`.

    ``symbols`` are the names a condition may use (the parameters),
    ``outputs`` the outputs whose key figures it may name.

    Raises
    ------
    ConditionError
        naming the unknown name, key figure or output, or what else is wrong.
    """
    if not isinstance(text, str):
        raise ConditionError(f"a condition is a string, not {type(text).__name__}")
    if len(text) > 500:
        raise ConditionError("the condition is longer than 500 characters")
    parts = _OPS.split(text)
    operands, ops = parts[0::2], parts[1::2]
    if not ops:
        raise ConditionError(f"{text!r} is no comparison (write e.g. \"0.2 <= zeta(x_M) <= "
                             "0.7\" with <, <=, > or >=)")
    for op in ops:
        if op in ("==", "!="):
            raise ConditionError(f"{text!r}: {op} is not allowed (a drawn value is never "
                                 "exactly equal; use <, <=, > or >=)")
    figures, names_of, syms = {}, {}, {}
    taken = set(symbols)

    def place(m):
        fig, out = m.group(1), m.group(2)
        if fig not in _FIGURES:
            return m.group(0)
        if out not in outputs:
            raise ConditionError(f"{text!r}: {fig}({out}) names no output of the problem (the "
                                 f"outputs are {', '.join(outputs) or 'none'})")
        if (fig, out) not in names_of:
            name = f"keyfigure{len(names_of)}"
            while name in taken:
                name += "x"
            taken.add(name)
            names_of[(fig, out)] = name
            syms[name] = sympy.Dummy(name)
            figures[syms[name]] = (fig, out)
        return names_of[(fig, out)]

    read = []
    for operand in operands:
        replaced = _CALL.sub(place, operand)
        for m in _OPEN.finditer(replaced):
            name = m.group(1)
            if name in _FIGURES:
                raise ConditionError(f"{text!r}: write {name}(OUTPUT) with one output of the "
                                     f"problem ({', '.join(outputs) or 'none'})")
            if name not in DEFAULT_FUNCTIONS:
                raise ConditionError(f"{text!r}: unknown key figure or function {name!r} (the "
                                     f"key figures are {', '.join(_FIGURES)})")
        names = {**symbols, **syms}
        try:
            e = parse_expression(replaced, names)
        except UnknownNameError as exc:
            raise ConditionError(f"{text!r}: unknown name {exc.name!r} (a condition may use "
                                 f"numbers, the parameters {', '.join(symbols) or '(none)'} "
                                 f"and the key figures {', '.join(_FIGURES)} of an "
                                 "output)") from None
        except ExpressionError as exc:
            raise ConditionError(f"{text!r}: {exc.message}") from None
        read.append(e)
    return Condition(text, tuple(read), tuple(ops), figures)


def fill_statement(template, values):
    """``template`` with each ``{{name}}`` replaced by ``values[name]`` (text);
    a name without a value is left as it is.

    >>> fill_statement("M = {{M}} kg, b = {{ b }}", {"M": "5", "b": "0.5"})
    'M = 5 kg, b = 0.5'
    """
    return _PLACE.sub(lambda m: values.get(m.group(1), m.group(0)), template)


def read_variants(raw, *, symbols, params, outputs, fail, line):
    """Validate the raw ``[variants]`` table; faults go to ``fail(message,
    key=..., line=..., hint=...)``. Returns a :class:`VariantSpec` or None.

    ``symbols`` the parameters' symbols, ``params`` the raw ``[parameters]``
    table, ``outputs`` the problem's outputs, ``line(key)`` the line of a key
    of ``[variants]``.
    """
    if raw is None:
        return None
    if not isinstance(raw, dict):
        fail("expected a [variants] table", key="variants", line=line(None))
        return None
    spec, require, statement = [], [], None
    for name, val in raw.items():
        key, ln = f"variants.{name}", line(name)
        if name == "require":
            conds = [val] if isinstance(val, str) else val
            if not isinstance(conds, list):
                fail("require is a list of conditions (strings)", key=key, line=ln)
                continue
            if len(conds) > MAX_CONDITIONS:
                fail(f"more than {MAX_CONDITIONS} conditions", key=key, line=ln)
                continue
            for c in conds:
                try:
                    require.append(parse_condition(c, symbols, outputs))
                except ConditionError as exc:
                    fail(exc.message, key=key, line=ln)
            continue
        if name == "statement":
            if not isinstance(val, str):
                fail("expected a string", key=key, line=ln)
            else:
                statement = val
            continue
        if name not in params:
            near = get_close_matches(str(name), list(params) + list(VARIANT_KEYS), n=1)
            fail(f"{name!r} is not a parameter of the problem (only parameters declared in "
                 "[parameters] can vary)", key=key, line=ln,
                 hint=f"did you mean {near[0]!r}?" if near else None)
            continue
        if isinstance(val, dict):
            unknown = [k for k in val if k not in ("min", "max", "step")]
            if unknown:
                fail(f"unknown key {unknown[0]!r} in a range (a range has min, max and "
                     "optionally step)", key=key, line=ln)
                continue
            lo, hi = _number(val.get("min")), _number(val.get("max"))
            if lo is None or hi is None:
                fail("a range needs numbers min and max", key=key, line=ln)
                continue
            if lo > hi:
                fail(f"min {val['min']} is larger than max {val['max']}", key=key, line=ln)
                continue
            step = None
            if "step" in val:
                step = _number(val["step"])
                if step is None or step <= 0:
                    fail("step must be a positive number", key=key, line=ln)
                    continue
                if (hi - lo) / step > 10 ** 9:
                    fail("the range holds more than 10^9 steps", key=key, line=ln)
                    continue
            else:
                if 0 not in (lo, hi) and max(abs(lo), abs(hi)) / min(abs(lo), abs(hi)) \
                        > Fraction(10) ** MAX_DECADES:
                    fail(f"the range spans more than {MAX_DECADES} decades", key=key, line=ln)
                    continue
                if not _has_two_figure_value(lo, hi):
                    fail(f"no number with 2 significant figures lies between {val['min']} and "
                         f"{val['max']}", key=key, line=ln, hint="give a step")
                    continue
            spec.append(Range(name, lo, hi, step))
        elif isinstance(val, list):
            if not val or len(val) > MAX_CHOICES:
                fail(f"a list of choices needs 1 to {MAX_CHOICES} values", key=key, line=ln)
                continue
            if not all(isinstance(v, (int, float, str)) and not isinstance(v, bool)
                       for v in val):
                fail("each choice is a number or an expression (a string)", key=key, line=ln)
                continue
            spec.append(Choices(name, tuple(val)))
        else:
            fail("expected a range { min = ..., max = ..., step = ... } or a list of choices",
                 key=key, line=ln)
    if not spec:
        fail("[variants] varies no parameter", key="variants", line=line(None))
        return None
    return VariantSpec(tuple(spec), tuple(require), statement)


def _has_two_figure_value(lo, hi):
    """Whether some number with 2 significant figures lies in [lo, hi]."""
    for x in (lo, hi):
        r = two_figures(x)
        if lo <= r <= hi:
            return True
    if lo <= 0 <= hi:
        return True
    # between the two roundings: the next 2-figure number above lo
    return lo <= _next_up(lo) <= hi


def _next_up(x):
    """The smallest number with 2 significant figures at or above ``x``."""
    r = two_figures(x)
    if r >= x:
        return r
    a = abs(r)
    e = 0
    while Fraction(10) ** (e + 1) <= a:
        e += 1
    while Fraction(10) ** e > a:
        e -= 1
    q = Fraction(10) ** (e - 1)
    return r + q                        # (-0.24 -> -0.23: larger too)
