"""The rational roots of an integer polynomial of high degree, without
factoring it: its roots modulo a prime (the gcd with x^p - x), each lifted
p-adically by Newton's method and read back as a fraction by rational
reconstruction, then checked exactly. A polynomial that is a product of
many linear factors (the numerator of a chain's transfer function, whose
roots stand a few units apart like Wilkinson's) defeats the numeric root
finders, and factoring over the rationals an irreducible one of degree 128
takes sympy 14 s; this takes a fraction of a second either way. (Exact
polynomial algebra modulo primes, beside :mod:`.cancel`; the characteristic
roots of :mod:`symdyn.solution.roots` use it.)

>>> rational_roots([2, -3, -3, 2])            # 2 s^3 - 3 s^2 - 3 s + 2
[Fraction(-1, 1), Fraction(1, 2), Fraction(2, 1)]
>>> rational_roots([1, 0, -2])                # s^2 - 2: none
[]
"""

from __future__ import annotations

from fractions import Fraction
from math import gcd

from sympy.polys.domains import ZZ
from sympy.polys.galoistools import (gf_diff, gf_from_int_poly, gf_gcd, gf_monic,
                                     gf_pow_mod, gf_sub, gf_edf_zassenhaus)

__all__ = ["rational_roots"]

#: Primes tried in turn until one keeps the polynomial square-free and its
#: leading coefficient nonzero (one nearly always does).
_PRIMES = (1000003, 1000033, 1000037, 1000039, 1000081, 1000099, 1000117, 1000121)


def rational_roots(coeffs):
    """The distinct rational roots of ``sum coeffs[i] s^(n-i)`` (integers,
    highest power first, square-free), as sorted Fractions. A root found
    modulo the prime but not a rational root is dropped (its check fails)."""
    f = [int(c) for c in coeffs]
    while f and f[0] == 0:
        f.pop(0)
    out = []
    while f and f[-1] == 0:              # s = 0
        f.pop()
        if not out:
            out.append(Fraction(0))
    if len(f) < 2:
        return out
    if len(f) == 2:
        return sorted(out + [Fraction(-f[1], f[0])])
    lead, tail = abs(f[0]), abs(f[-1])
    bound = 2 * lead * tail + 1           # a/b with |a| <= |tail|, 0 < b <= |lead|
    for p in _PRIMES:
        if f[0] % p == 0:
            continue
        fp = gf_monic(gf_from_int_poly(f, p), p, ZZ)[1]
        if len(gf_gcd(fp, gf_diff(fp, p, ZZ), p, ZZ)) != 1:
            continue                     # not square-free modulo p: another prime
        split = gf_gcd(fp, gf_sub(gf_pow_mod([1, 0], p, fp, p, ZZ), [1, 0], p, ZZ), p, ZZ)
        if len(split) < 2:
            return sorted(out)
        for lin in gf_edf_zassenhaus(split, 1, p, ZZ):
            r = _lift((-lin[1]) % p, f, p, bound)
            q = _reconstruct(r[0], r[1], tail, lead)
            if q is not None and _is_root(f, q):
                out.append(q)
        return sorted(out)
    return sorted(out)                    # no good prime among the few tried


def _horner(f, x, m):
    v = 0
    for c in f:
        v = (v * x + c) % m
    return v


def _lift(r, f, p, bound):
    """``(root mod M, M)`` with M = p^(2^j) >= bound, by Newton's method."""
    df = [c * (len(f) - 1 - i) for i, c in enumerate(f[:-1])]
    m = p
    while m < bound:
        m = m * m
        r = (r - _horner(f, r, m) * pow(_horner(df, r, m), -1, m)) % m
    return r, m


def _reconstruct(r, m, num_bound, den_bound):
    """The fraction a/b = r (mod m) with |a| <= num_bound and 0 < b <=
    den_bound, or None (Wang's rational reconstruction)."""
    r0, r1, t0, t1 = m, r, 0, 1
    while r1 > num_bound:
        q = r0 // r1
        r0, r1 = r1, r0 - q * r1
        t0, t1 = t1, t0 - q * t1
    if t1 == 0 or abs(t1) > den_bound or gcd(r1, abs(t1)) != 1:
        return None
    return Fraction(r1, t1)


def _is_root(f, q):
    a, b = q.numerator, q.denominator
    n = len(f) - 1
    return sum(c * a ** (n - i) * b ** i for i, c in enumerate(f)) == 0
