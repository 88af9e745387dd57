"""The common factor of an ODE's sides with floating coefficients (a linearized
model's slopes, in sympy's EX domain, where the gcd cannot tell zero: it raised
PolynomialDivisionFailed). The factor is built by hand here, so the answer is known."""

from __future__ import annotations

import sympy
from sympy.polys.domains import EX
from sympy.polys.rings import ring

from symdyn.derivation.cancel import cancel_common


def _value(p, **at):
    return complex(sympy.N(p.as_expr().subs(at)))


def test_a_mode_no_input_excites_cancels_with_float_coefficients():
    R, s, C, L = ring("s,C,L", EX)
    shared = C * L * s ** 2 + 1                       # the LC loop of its own
    rest = EX.convert(sympy.Float("1.74470099131", 12)) * C * s ** 3 + 3 * s + 7
    num = EX.convert(sympy.Float("1.74470099131", 12)) * s
    lhs, rhs, g = cancel_common(R, shared * rest, {"U": shared * num}, lambda *a: None)
    # what is left is rest and num, to within one common constant
    at = dict(s=0.37 + 0.9j, C=1.3, L=0.7)
    assert abs(_value(lhs, **at) / _value(rhs["U"], **at)
               - _value(rest, **at) / _value(num, **at)) < 1e-9
    assert sympy.Poly(lhs.as_expr(), *[sympy.Symbol(n) for n in "sCL"]).degree(0) == 3
    other = dict(s=-1.1 + 0.2j, C=0.4, L=2.5)             # g is the shared factor
    ratio = _value(g, **at) / _value(shared, **at)
    assert abs(_value(g, **other) / _value(shared, **other) - ratio) < 1e-9 * abs(ratio)


def test_no_shared_factor_leaves_float_sides_whole():
    R, s, C = ring("s,C", EX)
    lhs0 = EX.convert(sympy.Float("1.5", 12)) * C * s ** 2 + 2 * s + 1
    rhs0 = EX.convert(sympy.Float("0.25", 12)) * s + 3
    lhs, rhs, g = cancel_common(R, lhs0, {"U": rhs0}, lambda *a: None)
    at = dict(s=0.3 + 1.1j, C=2.0)
    assert abs(_value(lhs, **at) / _value(rhs["U"], **at)
               - _value(lhs0, **at) / _value(rhs0, **at)) < 1e-9
    assert sympy.Poly(lhs.as_expr(), sympy.Symbol("s"), sympy.Symbol("C")).degree(0) == 2
