"""The factors of a transfer function in Bode form.

``G(s) = K s^n prod(1 + s/w_c) prod(s^2/w_n^2 + 2 zeta s/w_n + 1) / ...``:
each side of G is split over the rationals (exact corners for factors of
degree one and two, the roots of higher ones to 30 digits) or, in the
symbols, over the parameters' polynomials (a factor above degree two has
no corner then). :func:`bode_factors` returns the gain K, the net power of
s at the origin and the :class:`~.records.Factor` records.
"""

from __future__ import annotations

import sympy

from .records import Factor, FactorResonance

__all__ = ["bode_factors", "poly_expr", "DIGITS"]

#: Digits the roots of factors above degree two are found to.
DIGITS = 30


def poly_expr(coeffs, s):
    """``sum coeffs[k] s^k`` (coefficients lowest power first)."""
    return sympy.Add(*[c * s**k for k, c in enumerate(coeffs) if c != 0])


def _trim(coeffs):
    cs = list(coeffs)
    while cs and cs[-1] == 0:
        cs.pop()
    low = 0
    while low < len(cs) and cs[low] == 0:
        low += 1
    return low, cs[low:]


def _float(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return None


def _phase_sign(role, lhp):
    if lhp is None:
        return None
    up = (role == "zero") == bool(lhp)
    return 1 if up else -1


def _resonance(role, order, wn, zeta, numeric):
    """The formulas' resonance of an underdamped second-order pole factor."""
    if role != "pole" or order != 2:
        return None
    z = _float(zeta) if numeric else None
    if numeric and z is not None:
        if not 0 < z < 2 ** -0.5:
            why = "undamped" if z == 0 else "unstable" if z < 0 else "no_peak"
            return FactorResonance(exists=False, why=why)
        w_r = sympy.radsimp(wn * sympy.sqrt(1 - 2 * zeta**2))
        M_r = sympy.radsimp(1 / (2 * zeta * sympy.sqrt(1 - zeta**2)))
        return FactorResonance(exists=True, w_r=w_r, M_r=M_r, w_value=float(w_r),
                               M_value=float(M_r))
    # in the symbols: the formulas, when zeta < 1/sqrt(2)
    return FactorResonance(exists=True, w_r=wn * sympy.sqrt(1 - 2 * zeta**2),
                           M_r=1 / (2 * zeta * sympy.sqrt(1 - zeta**2)))


def _first(role, m, root, s, numeric):
    """The factor of a real root ``root`` (exact) of multiplicity ``m``."""
    corner = sympy.Abs(root) if numeric else sympy.cancel(-root)
    lhp = bool(root < 0) if numeric else (True if (-root).is_positive else
                                          (False if (-root).is_negative else None))
    if not numeric and lhp is False:
        corner = sympy.cancel(root)
    sign = _phase_sign(role, lhp)
    expr = 1 + s / corner if lhp is not False else 1 - s / corner
    return Factor(kind="first", role=role, multiplicity=m, expr=expr, order=1, corner=corner,
                  w=_float(corner) if numeric else None,
                  slope_change=(20 if role == "zero" else -20) * m,
                  phase_change=None if sign is None else sign * 90 * m, lhp=lhp)


def _second(role, m, wn, zeta, s, numeric):
    """The factor ``s^2/wn^2 + 2 zeta s/wn + 1`` of multiplicity ``m``."""
    lhp = (bool(zeta >= 0) if numeric else (True if zeta.is_nonnegative else None))
    sign = _phase_sign(role, lhp)
    expr = s**2 / wn**2 + 2 * zeta * s / wn + 1
    return Factor(kind="second", role=role, multiplicity=m, expr=expr, order=2, corner=wn,
                  zeta=zeta, w=_float(wn) if numeric else None,
                  zeta_value=_float(zeta) if numeric else None,
                  slope_change=(40 if role == "zero" else -40) * m,
                  phase_change=None if sign is None else sign * 180 * m, lhp=lhp,
                  resonance=_resonance(role, 2, wn, zeta, numeric))


def _quadratic(a, b, c):
    """w_n and zeta of ``a s^2 + b s + c`` (with a > 0 after a sign change)."""
    if (a.is_number and a < 0) or (not a.is_number and a.could_extract_minus_sign()):
        a, b, c = -a, -b, -c
    wn = sympy.sqrt(sympy.cancel(c / a))
    zeta = sympy.cancel(b / (2 * sympy.sqrt(a) * sympy.sqrt(c)))
    if not a.is_number:
        zeta = sympy.powsimp(b / (2 * sympy.sqrt(sympy.expand(a * c))), force=False)
    return wn, zeta


def _numeric_side(coeffs, role, s):
    """The factors of one side with numbers: exact to degree two, the
    roots of higher irreducible factors to :data:`DIGITS` digits."""
    low, rest = _trim(coeffs)
    out, roots = [], []
    if len(rest) <= 1:
        return low, (rest[0] if rest else sympy.Integer(0)), out, roots
    poly = sympy.Poly(list(reversed(rest)), s)
    exact = poly.domain.is_QQ or poly.domain.is_ZZ
    pieces = poly.factor_list()[1] if exact else [(poly, 1)]
    for f, m in pieces:
        deg = f.degree()
        c = f.all_coeffs()
        if exact and deg == 1:
            r = -c[1] / c[0]
            out.append(_first(role, m, r, s, True))
            roots += [r] * m
        elif exact and deg == 2:
            a, b, cc = c
            disc = b * b - 4 * a * cc
            if disc < 0:
                wn, zeta = _quadratic(a, b, cc)
                out.append(_second(role, m, wn, zeta, s, True))
                re, im = -b / (2 * a), sympy.sqrt(-disc) / (2 * abs(a))
                roots += [re + sympy.I * im, re - sympy.I * im] * m
            else:
                for r in sorted({(-b + sympy.sqrt(disc)) / (2 * a),
                                 (-b - sympy.sqrt(disc)) / (2 * a)}, key=float):
                    out.append(_first(role, m, sympy.radsimp(r), s, True))
                    roots += [sympy.radsimp(r)] * m
        else:
            for r in _numeric_roots(f):
                if r.is_real:
                    out.append(_first(role, m, r, s, True))
                    roots += [r] * m
                elif sympy.im(r) > 0:
                    wn = sympy.sqrt(sympy.re(r)**2 + sympy.im(r)**2)
                    out.append(_second(role, m, wn, -sympy.re(r) / wn, s, True))
                    roots += [r, sympy.conjugate(r)] * m
    lead = rest[0]
    return low, lead, out, roots


def _numeric_roots(f):
    """The roots of an irreducible factor to :data:`DIGITS` digits, a
    real root as a real Float (its imaginary part below the precision)."""
    out = []
    for r in f.nroots(n=DIGITS, maxsteps=200):
        re, im = sympy.re(r), sympy.im(r)
        if abs(im) <= sympy.Float(10) ** (5 - DIGITS) * max(1, abs(r)):
            out.append(sympy.Float(re, DIGITS))
        else:
            out.append(sympy.Float(re, DIGITS) + sympy.I * sympy.Float(im, DIGITS))
    return out


def _symbolic_side(coeffs, role, s):
    """The factors of one side in the symbols (assumed positive)."""
    low, rest = _trim(coeffs)
    out = []
    if len(rest) <= 1:
        return low, (rest[0] if rest else sympy.Integer(0)), out, []
    poly = sympy.Poly(poly_expr(rest, s), s)
    _, pieces = poly.factor_list()
    for f, m in pieces:
        deg = f.degree()
        c = [sympy.factor(x) for x in f.all_coeffs()]
        if deg == 1:
            out.append(_first(role, m, sympy.cancel(-c[1] / c[0]), s, False))
        elif deg == 2:
            wn, zeta = _quadratic(*c)
            out.append(_second(role, m, wn, zeta, s, False))
        else:
            expr = sympy.expand(f.as_expr() / f.as_expr().subs(s, 0))
            out.append(Factor(kind="higher", role=role, multiplicity=m, expr=expr, order=deg,
                              slope_change=(20 if role == "zero" else -20) * deg * m,
                              phase_change=None, lhp=None))
    return low, rest[0], out, []


def _origin(role, n, s):
    sign = 1 if role == "zero" else -1
    return Factor(kind="origin", role=role, multiplicity=n, expr=s, order=1,
                  slope_change=20 * sign * n, phase_change=90 * sign * n, lhp=None)


def bode_factors(num, den, s, numeric):
    """``(K, n0, factors, zeros, poles)`` of ``G = num/den`` (coefficient
    lists, lowest power first): the Bode gain K (G with every factor at 1),
    the zeros less the poles at the origin n0, the factors (zeros first,
    each side in the order found: ascending corners with numbers) and, with
    numbers, the zeros and poles (each as often as its multiplicity)."""
    side = _numeric_side if numeric else _symbolic_side
    nz0, n_low, zf, zeros = side(num, "zero", s)
    np0, d_low, pf, poles = side(den, "pole", s)
    K = sympy.cancel(n_low / d_low)
    factors = []
    if nz0:
        factors.append(_origin("zero", nz0, s))
    if np0:
        factors.append(_origin("pole", np0, s))
    key = (lambda f: f.w) if numeric else (lambda f: 0)
    factors += sorted(zf, key=key) + sorted(pf, key=key)
    zeros = [sympy.Integer(0)] * nz0 + zeros
    poles = [sympy.Integer(0)] * np0 + poles
    return K, nz0 - np0, tuple(factors), tuple(zeros), tuple(poles)
