"""The common factor of an ODE's two sides, found and cancelled.

A factor in ``s`` shared by every determinant of an output (the modes the
input does not excite in it) is found from the determinants of the
matrices specialised modulo a prime, then divided out exactly; the content
in the parameters is cancelled smallest first. With floating coefficients,
where a gcd cannot tell zero, only the power of ``s`` is cancelled: the ODE
stays true, of higher order where a mode is unexcited.
"""

from __future__ import annotations

from sympy.polys.domains import GF, ZZ
from sympy.polys.polyerrors import BasePolynomialError
from sympy.polys.rings import ring as poly_ring

from .operators import s_degree

__all__ = ["cancel_common", "shift"]


def _s_low(p):
    """The lowest power of s in p: that of the lex-smallest monomial."""
    return min(p.itermonoms())[0]


def cancel_common(R, lhs, rhs, specialised, extra=0):
    """Divide ``s**extra * lhs`` and ``rhs`` by their greatest common divisor;
    fix the sign.

    The common factor of Cramer's numerators and determinant is nearly always
    a power of ``s`` and a factor free of ``s``; a specialisation of the
    parameters to numbers (the determinants of the specialised matrices,
    from ``specialised``) tells cheaply whether anything else is shared (the
    gcd of the specialised polynomials can only be larger), and only then is
    the full multivariate gcd computed. Powers of s are moved by exponent
    arithmetic, and not at all when none cancels.
    """
    if not lhs:
        return lhs, rhs, R.one
    if not _floating(R):
        return _cancel(R, lhs, rhs, specialised, extra)
    try:
        return _cancel(R, lhs, rhs, specialised, extra, strict=True)
    except BasePolynomialError:
        # floating coefficients (a linearized model's slopes, in sympy's EX domain),
        # where the gcd could not tell zero: over the rationals, else no factor but the
        # power of s (a true ODE, of higher order where a mode is unexcited)
        done = _rationalized(R, lhs, rhs, specialised, extra)
        return done if done is not None else _cancel(R, lhs, rhs, specialised, extra)


def _cancel(R, lhs, rhs, specialised, extra, strict=False):
    """:func:`cancel_common`'s work; ``strict``: a failing gcd raises (else, with
    floating coefficients, nothing but the power of s is cancelled)."""
    nonzero = [p for p in rhs.values() if p]
    if not nonzero:
        if extra:
            lhs = shift(R, lhs, -extra)
        try:
            g = _content_only(R, lhs)
        except BasePolynomialError:
            if strict or not _floating(R):
                raise
            g = R.one
    else:
        k = min([_s_low(lhs) + extra] + [_s_low(p) for p in nonzero])
        if k != extra:
            lhs = shift(R, lhs, k - extra)
        if k:
            rhs = {u: shift(R, p, k) for u, p in rhs.items()}
        polys = [lhs] + [p for p in rhs.values() if p]
        keys = [u for u, p in rhs.items() if p]
        try:
            if _share_s_factor(R, polys, specialised, k, keys):
                c = _gcd_all(polys)
            else:
                c = _common_content(R, polys)
        except BasePolynomialError:
            if strict or not _floating(R):
                raise
            c = R.one
        if c != R.one and c:
            lhs = lhs.exquo(c)
            rhs = {u: (p.exquo(c) if p else p) for u, p in rhs.items()}
        g = c * R.gens[0] ** k
    if not nonzero and g != R.one and g:
        lhs = lhs.exquo(g)
    if R.domain.is_negative(lhs.LC):
        lhs = -lhs
        rhs = {u: -p for u, p in rhs.items()}
        g = -g
    return lhs, rhs, g


def _rationalized(R, lhs, rhs, specialised, extra):
    """The cancellation of floating coefficients (sympy's EX domain, where a gcd
    cannot tell zero) done over the rationals: each float taken as the rational it
    is, the sides divided there and taken back, or None when a coefficient is no
    number (a symbol in the domain) or nothing but a power of s is shared."""
    import sympy
    from sympy.polys.domains import QQ

    Q = R.clone(domain=QQ)

    def to_q(p):
        out = {}
        for m, c in p.iterterms():
            e = R.domain.to_sympy(c)
            if not e.is_number:
                raise ValueError(e)
            out[m] = QQ.from_sympy(sympy.nsimplify(e, rational=True))
        return Q.from_dict(out)

    def back(p):
        out = {}
        for m, c in p.iterterms():
            r = sympy.Rational(int(c.numerator), int(c.denominator))
            out[m] = R.domain.from_sympy(r if r.q <= 10 ** 4 else sympy.Float(r, 12))
        return R.from_dict(out)

    try:
        lq, rq = to_q(lhs), {u: to_q(p) for u, p in rhs.items()}
    except (ValueError, TypeError, BasePolynomialError):
        return None
    low, low_rhs, g = _cancel(Q, lq, rq, specialised, extra)
    if s_degree(g) == 0 and len(g.terms()) == 1:
        return None                      # only a constant: the floats' own route below
    return back(low), {u: back(p) for u, p in low_rhs.items()}, back(g)


def _floating(R):
    """True for a ring whose coefficients may be floats (sympy's EX or RR domain)."""
    return bool(getattr(R.domain, "is_EX", False) or getattr(R.domain, "is_RR", False))


def shift(R, p, k):
    """p / s^k for p divisible by s^k, or p * s^-k for k < 0 (exponent
    arithmetic, no division)."""
    if not p:
        return p
    return R.from_dict({(m[0] - k,) + m[1:]: c for m, c in p.iterterms()})


def _gcd_all(polys):
    g = polys[0]
    for p in sorted(polys[1:], key=len):
        g = g.gcd(p)
        if g == 1:
            break
    return g


_PRIME = 2_147_483_629          # a prime below 2**31: products fit in int64 after reduction


def _share_s_factor(R, polys, specialised, k, keys):
    """False when a specialisation proves the polynomials share no factor in s.

    The parameters are set to numbers modulo a prime; the gcd in s of the
    specialised polynomials can only be larger than the specialised true
    gcd, so degree 0 there proves there is no common factor in s (provided
    no leading coefficient vanished). ``specialised(U, values)`` computes
    the specialisations from the (small) matrix entries, not from the
    expanded polynomials; ``polys`` are ``[lhs] + [rhs[u] for u in keys]``
    divided by ``s**k``.
    """
    if len(R.gens) == 1 or R.domain != ZZ:
        return True
    F = GF(_PRIME)
    U, _ = poly_ring("x", F)
    degrees = [s_degree(p) for p in polys]
    for seed in (0, 1, 2):
        vals = [F(((7919 * (i + 3) + 104729 * seed) % 99991) + 2)
                for i in range(len(R.gens) - 1)]
        q, r = specialised(U, vals)
        specs = [shift(U, p, k) if p and k else p for p in [q] + [r[u] for u in keys]]
        if any(not u or u.degree() != d for u, d in zip(specs, degrees)):
            continue                      # a leading coefficient vanished: another point
        g = specs[0]
        for u in specs[1:]:
            g = g.gcd(u)
        return g.degree() > 0
    return True


def _common_content(R, polys):
    """The common factor free of s (parameters and integers) of all polys,
    the smallest first (the gcd is nearly always 1 before a large one is
    reached)."""
    g = None
    for p in sorted(polys, key=len):
        by = {}
        for m, c in p.iterterms():
            by.setdefault(m[0], {})[(0,) + m[1:]] = c
        for q in sorted((R.from_dict(d) for d in by.values()), key=len):
            g = q if g is None else g.gcd(q)
            if g == 1 or g == -1:
                return R.one
    return g


def _content_only(R, p):
    """The factor of p free of s (its content as a polynomial in s)."""
    parts = {}
    for m, c in p.iterterms():
        parts.setdefault(m[0], {})[m] = c
    g = None
    for d in parts.values():
        q = R.from_dict({(0,) + m[1:]: c for m, c in d.items()})
        g = q if g is None else g.gcd(q)
    return g or R.one
