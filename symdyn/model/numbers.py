"""The numbers a problem may hold: finite, real, and 0 or of a magnitude from
:data:`MIN_MAGNITUDE` to :data:`MAX_MAGNITUDE` (SI units), each evaluated
safely (:func:`~symdyn.parsing.bounds.mp_value`: a number beyond floating
point is refused before it is computed).

>>> import sympy
>>> out_of_range(sympy.Rational(5, 2), "value") is None
True
>>> out_of_range(sympy.Integer(10) ** 20, "amplitude")[:42]
'the amplitude 1.0e+20 is out of range: the'
>>> out_of_range(sympy.exp(1000), "value")
'the value exp(1000) is too large (its magnitude passes 1e308)'
"""

from __future__ import annotations

import mpmath
import sympy

from ..parsing.bounds import OutOfRange, mp_value

__all__ = ["MIN_MAGNITUDE", "MAX_MAGNITUDE", "out_of_range", "constants", "tree_size", "brief"]

#: Every number of a problem (a parameter, an element's value, an amplitude,
#: frequency or rate, a number in an input expression, an initial value,
#: t_end), in SI units, is 0 or of a magnitude within these bounds.
MIN_MAGNITUDE = 1e-12
MAX_MAGNITUDE = 1e12


def brief(e, n=60):
    text = str(e)
    return text if len(text) <= n else text[:n - 3] + "..."


def constants(e):
    """The maximal parts of ``e`` without symbols (the numbers of an input
    such as ``2*exp(-3*t)*sin(pi*t)``: 2, -3, pi), exponents of t aside."""
    out, stack = [], [e]
    while stack:
        x = stack.pop()
        if not x.free_symbols:
            if x not in (sympy.S.NegativeOne, sympy.S.One):
                out.append(x)
            continue
        if x.is_Pow and x.exp.is_Integer:
            stack.append(x.base)
            continue
        stack.extend(x.args)
    return out


def tree_size(e, cap):
    """The number of nodes of ``e`` as a tree, counted up to ``cap + 1`` only
    (a value built from a chain of parameters may share subtrees: counting
    them all could take exponential time)."""
    count, stack = 0, [e]
    while stack and count <= cap:
        x = stack.pop()
        count += 1
        stack.extend(x.args)
    return count


def out_of_range(num, what, *, positive=False, nonzero=False):
    """Why the number ``num`` (no symbols) is no value a problem may hold,
    or None: it must be finite, real, 0 or of a magnitude from
    :data:`MIN_MAGNITUDE` to :data:`MAX_MAGNITUDE`, and positive or
    nonzero where asked."""
    try:
        z = mp_value(num)
    except OutOfRange as exc:
        return f"the {what} {exc}"
    re_, im_ = (mpmath.re(z), mpmath.im(z))
    if abs(im_) > 1e-12 * abs(z):
        return f"the {what} {brief(num)} is not a real number"
    if positive and not (num != 0 and re_ > 0):
        shown = brief(num) if not num.is_Float else mpmath.nstr(re_, 3)
        return f"the {what} is {shown}; it must be positive"
    if nonzero and num == 0:
        return f"the {what} is zero"
    if num != 0 and not MIN_MAGNITUDE <= abs(re_) <= MAX_MAGNITUDE:
        shown = mpmath.nstr(re_, 3) if num.is_Number else f"{brief(num)} = {mpmath.nstr(re_, 3)}"
        return (f"the {what} {shown} is out of range: the numbers of a problem are 0 or of a "
                f"magnitude from {MIN_MAGNITUDE:g} to {MAX_MAGNITUDE:g} (SI units)")
    return None
