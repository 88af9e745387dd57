"""Values with units: ``"5 kg"``, ``"2 kN/m"``, ``"30 mm"``, ``"10 Hz"``, converted to SI.

The rule that tells a value with a unit from an expression: a value is a
*quantity* when its text is a number (``5``, ``-2.5``, ``1e3``, ``1/3``)
followed by a unit, which begins with a letter (``"5 kg"``, ``"30mm"``,
``"2 kN/m"``) or is ``1/...`` after a space (``"2 1/s"``). Anything else is
an expression in the parameters (``"3*E*I/L^3"``, ``"1/3"``, ``"2*b"``): an
expression never has a number followed by a name, since the parser has no
implicit product.

The unit text must pass a whitelist before it reaches pint (no definitions,
no expressions beyond units): at most :data:`MAX_UNIT_LENGTH` characters of
letters (µ, Ω and ° included), ``*``, ``·``, ``/``, ``^`` with an integer
exponent, parentheses and spaces; a space between two units is a product.
pint (one :class:`pint.UnitRegistry`, built once on first use, with its own
definitions only) reads it and gives the factor to SI, kept exact: a
decimal factor as a fraction (``"30 mm"`` is 3/100 m), a factor with π as
π times a fraction (``"90 deg"`` is π/2). pint is imported only when a
value has a unit.

A value in hertz is a frequency in cycles per second: symdyn's frequencies
and angular velocities are in rad/s, so ``"10 Hz"`` is 2π·10 = 20π rad/s
(pint's own hertz is 1/s, which would drop the 2π). An offset or logarithmic
unit (degC, degF, dB) is refused: a temperature is given in K.

>>> q = parse_quantity("30 mm")
>>> q.value, str(q.dimension)
(3/100, 'm')
>>> parse_quantity("10 Hz").value
20*pi
>>> parse_quantity("3*E*I/L^3") is None
True
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from fractions import Fraction
from functools import lru_cache

import sympy

from ..errors import ExpressionError
from .dimensions import Dim
from .roles import dimension_faults

__all__ = ["Quantity", "parse_quantity", "is_quantity", "UnitReading", "MAX_UNIT_LENGTH"]

#: Longest unit text accepted (after the number).
MAX_UNIT_LENGTH = 40
_MAX_NAME = 24
_MAX_DEPTH = 3

_NUMBER = r"[+-]?(?:[0-9]{1,100}\.?[0-9]{0,100}|\.[0-9]{1,100})(?:[eE][+-]?[0-9]{1,3})?"
_QUANTITY = re.compile(rf"\s*(?P<num>{_NUMBER})(?:/(?P<den>[0-9]{{1,30}}))?"
                       rf"(?:\s*(?P<unit>[A-Za-zµμΩ°].*?)|\s+(?P<inv>1\s*/.*?))\s*", re.S)
_PLAIN = re.compile(rf"\s*{_NUMBER}\s*")
_UNIT_TOKEN = re.compile(r"\s*(?:(?P<name>[A-Za-zµμΩ°]+)|(?P<op>[*·/()])|"
                         r"(?P<pow>\^\s*\(?\s*(?P<exp>[+-]?[0-9]{1,2})\s*\)?)|(?P<one>1))")


@dataclass(frozen=True)
class Quantity:
    """A value as typed (``text``) and in SI (``value``, exact), with the
    ``dimension`` of its unit; ``cycles`` when the unit has hertz (read as
    cycles per second: 2π rad/s each)."""

    text: str
    value: sympy.Expr
    dimension: Dim
    unit: str
    cycles: bool = False
    number: str = ""        # the number as typed ("0.02", "1/3")


def is_quantity(text):
    """True when ``text`` is a number followed by a unit (the rule above)."""
    return isinstance(text, str) and _QUANTITY.fullmatch(text) is not None \
        and _PLAIN.fullmatch(text) is None


def _clean_unit(unit, text):
    """The unit text in pint's syntax, after the whitelist; ExpressionError if refused."""
    if len(unit) > MAX_UNIT_LENGTH:
        raise ExpressionError(f"the unit of {text!r} is longer than {MAX_UNIT_LENGTH} characters")
    out, pos, depth, prev = [], 0, 0, None
    while pos < len(unit):
        m = _UNIT_TOKEN.match(unit, pos)
        if m is None or m.end() == pos:
            bad = unit[pos:].strip()[:1] or unit[pos]
            raise ExpressionError(f"the unit {unit.strip()!r} of {text!r} has {bad!r}: a unit "
                                  "is made of unit names, *, /, ^ with an integer exponent, "
                                  "parentheses and spaces")
        pos = m.end()
        if m["name"]:
            if len(m["name"]) > _MAX_NAME:
                raise ExpressionError(f"the unit name {m['name'][:_MAX_NAME]}... in {text!r} "
                                      "is too long")
            if prev in ("name", ")", "pow", "one"):
                out.append("*")
            out.append(m["name"].replace("μ", "µ"))
            prev = "name"
        elif m["one"]:
            if prev not in (None, "(", "op"):
                raise ExpressionError(f"the unit {unit.strip()!r} of {text!r} has a number "
                                      "where a unit name belongs")
            out.append("1")
            prev = "one"
        elif m["pow"]:
            if prev not in ("name", ")"):
                raise ExpressionError(f"the unit {unit.strip()!r} of {text!r} has ^ after no unit")
            out.append(f"**({int(m['exp'])})")
            prev = "pow"
        else:
            op = "*" if m["op"] == "·" else m["op"]
            if op == "(":
                depth += 1
                if depth > _MAX_DEPTH:
                    raise ExpressionError(f"the unit of {text!r} nests parentheses too deeply")
                if prev in ("name", ")", "pow", "one"):
                    out.append("*")
                prev = "("
            elif op == ")":
                depth -= 1
                if depth < 0 or prev in ("op", "("):
                    raise ExpressionError(f"the unit {unit.strip()!r} of {text!r} has an "
                                          "unbalanced ')'")
                prev = ")"
            else:
                if prev in (None, "op", "("):
                    raise ExpressionError(f"the unit {unit.strip()!r} of {text!r} has {op!r} "
                                          "with no unit before it")
                prev = "op"
            out.append(op)
    if depth != 0 or prev in ("op", "("):
        raise ExpressionError(f"the unit {unit.strip()!r} of {text!r} is incomplete")
    return "".join(out)


@lru_cache(maxsize=1)
def _registry():
    """The one unit registry (pint's own definitions, exact fractions)."""
    import pint     # slow to import (about 0.3 s): only for a value that has a unit
    return pint.UnitRegistry(non_int_type=Fraction, autoconvert_offset_to_baseunit=False)


def _exact(factor):
    """A pint factor (a Fraction) as an exact sympy number: a fraction, or π
    times a short fraction when it is one (degrees, revolutions)."""
    f = Fraction(factor)
    if f.denominator <= 10 ** 15:
        return sympy.Rational(f.numerator, f.denominator)
    r = Fraction(float(f) / math.pi).limit_denominator(100000)
    if r and abs(float(r) * math.pi - float(f)) <= 1e-14 * abs(float(f)):
        return sympy.pi * sympy.Rational(r.numerator, r.denominator)
    return sympy.Rational(f.numerator, f.denominator)


@lru_cache(maxsize=256)
def _unit_factor(clean, text):
    """``(factor to SI, Dim, cycles)`` of a cleaned unit text."""
    import pint
    ureg = _registry()
    try:
        q = ureg.Quantity(Fraction(1), clean)
        multiplicative = q._is_multiplicative
        base = q.to_base_units() if multiplicative else None
    except pint.errors.UndefinedUnitError as exc:
        name = getattr(exc, "unit_names", None) or ""
        name = name[0] if isinstance(name, (tuple, list)) and name else name
        raise ExpressionError(f"unknown unit {name or clean!r} in {text!r}") from None
    except (pint.errors.PintError, AttributeError, KeyError, ValueError, TypeError, SyntaxError,
            ArithmeticError, RecursionError):     # a logarithmic unit, a malformed product
        raise ExpressionError(f"cannot read the unit of {text!r}") from None
    if not multiplicative:
        raise ExpressionError(f"the unit of {text!r} is an offset or logarithmic unit (degC, "
                              "degF, dB): give a temperature, or a temperature change, in K")
    dim = Dim.from_pint(base.dimensionality)
    if dim is None:
        other = ", ".join(k.strip("[]") for k in dict(base.dimensionality)
                          if k not in ("[mass]", "[length]", "[time]", "[current]",
                                       "[temperature]"))
        raise ExpressionError(f"the unit of {text!r} has a dimension no element has ({other})")
    cycles = sum(Fraction(k) for n, k in q.units._units.items() if n.endswith("hertz"))
    factor = _exact(base.magnitude)
    if cycles:
        factor *= (2 * sympy.pi) ** sympy.Rational(cycles.numerator, cycles.denominator)
    return factor, dim, bool(cycles)


def parse_quantity(text):
    """A :class:`Quantity` when ``text`` is a number with a unit, else None
    (an expression: read it with the expression parser).

    Raises
    ------
    ExpressionError
        A unit that is refused by the whitelist, unknown to pint, or offset.
    """
    if not isinstance(text, str):
        return None
    m = _QUANTITY.fullmatch(text)
    if m is None or _PLAIN.fullmatch(text):       # "-2.5e3" is a number, not -2.5 "e3"
        return None
    unit = m["unit"] if m["unit"] is not None else m["inv"]
    num = sympy.Rational(m["num"])
    if m["den"] is not None:
        if int(m["den"]) == 0:
            raise ExpressionError(f"division by zero in {text!r}")
        num /= int(m["den"])
    clean = _clean_unit(unit, text.strip())
    factor, dim, cycles = _unit_factor(clean, text.strip())
    typed = m["num"] + (f"/{m['den']}" if m["den"] is not None else "")
    return Quantity(text.strip(), num * factor, dim, unit.strip(), cycles, typed)


class UnitReading:
    """The problem reader's part for values with units (a mixin: it uses the
    reader's ``fail``, ``loc``, ``data`` and its ``units`` dict)."""

    def _quantity(self, raw, element, key):
        """The SI value of ``raw`` (a quantity), recorded with where it was typed."""
        q = parse_quantity(raw)
        self.units[(element, key)] = q
        return q.value

    def _unit_faults(self, problem):
        """A fault for each value whose unit does not fit its role (none to check
        when ``problem`` is None: the file had faults already)."""
        if problem is None:
            return
        for fault in dimension_faults(problem):
            if fault.element is None:
                line = self.loc.key(*fault.key.split(".", 1))
            else:
                index = next((i for i, e in enumerate(self.data.get("element", []))
                              if isinstance(e, dict) and e.get("name") == fault.element), None)
                line = self.loc.element(index, fault.key) if index is not None else None
            self.fail(fault.message, element=fault.element, key=fault.key, line=line)
