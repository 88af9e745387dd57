"""The working of a response, step by step, as a textbook shows it.

From one output's ODE with numbers (``a_n y^(n) + ... + a_0 y = f(t)``),
its forcing for t > 0 and its 0+ values, and computed here again, apart
from :mod:`symdyn.solution.response` (which uses the shift rule and one
matrix solve):

1. the characteristic equation, its roots (exact, ``sympy.roots``, where
   every factor over the rationals has degree <= 2; else to 30 digits by
   ``nroots``), its factored form, and each second-order factor classified
   with ``wn`` and ``zeta``;
2. the homogeneous solution, one term per root with the reason for its form;
3. undetermined coefficients: the trial form of each forcing term
   (multiplied by ``t^m`` when its exponent is an m-fold root), the trial's
   derivatives substituted into the ODE, the equations from equating like
   terms, solved by ``sympy.linsolve`` (exact, whatever the roots);
4. the 0+ values with their reasons (continuity, a jump and its size, an
   impulse), the linear system for C_1..C_n, solved by ``sympy.linsolve``.

The y(t) so found must equal the engine's response, else
:class:`~symdyn.errors.VerificationError`. Steps are given for an
exponential-polynomial forcing with numbers only (else
:func:`solution_steps` returns None and the sheet shows the results alone).
"""

from __future__ import annotations

import sympy

from ..errors import SolveError, VerificationError
from ..model.elements import t
from .exppoly import exp_poly_terms, is_exp_poly
from .steprecords import (CharacteristicStep, CoefficientEquations, ConstantsSystem,
                          HomogeneousTerm, ImpulseStep, InitialValue, SecondOrderFactor,
                          SolutionSteps, TrialForm)

__all__ = ["SecondOrderFactor", "CharacteristicStep", "HomogeneousTerm", "TrialForm",
           "CoefficientEquations", "InitialValue", "ImpulseStep", "ConstantsSystem",
           "SolutionSteps", "solution_steps", "MAX_STEP_ORDER"]

#: Steps are written out up to this order (the systems stay small to read).
MAX_STEP_ORDER = 6
#: ... and for at most this many undetermined coefficients.
MAX_UNKNOWNS = 12

S = sympy.Symbol("s")
_LETTERS = "ABDEGHJKLMNPQRSTUVW"     # no C (the constants C_1..C_n)


def _classify(a, b, c):
    wn = sympy.sqrt(sympy.nsimplify(c / a))
    zeta = sympy.radsimp(sympy.nsimplify(b / (2 * a)) / wn)
    wd = None
    if zeta.is_negative:
        kind = "unstable"
    elif zeta == 0:
        kind, wd = "undamped", wn
    elif zeta < 1:
        kind, wd = "underdamped", sympy.radsimp(wn * sympy.sqrt(1 - zeta ** 2))
    elif zeta == 1:
        kind = "critically damped"
    else:
        kind = "overdamped"
    return wn, zeta, kind, wd


def characteristic(coeffs):
    """The :class:`CharacteristicStep` of ``sum coeffs[k] s^k`` (exact
    coefficients), or None when its roots have no closed form here.

    >>> st = characteristic([2, 3, 1])
    >>> st.factored, st.roots, st.quadratics[0].classification
    ((s + 1)*(s + 2), ((-1, 1), (-2, 1)), 'overdamped')
    """
    poly = sympy.Poly(sum(c * S ** k for k, c in enumerate(coeffs)), S)
    n = poly.degree()
    # exact where every factor over the rationals has degree <= 2 (the
    # quartic and cubic formulas give no roots a student can read)
    exact = all(sympy.Poly(f, S).degree() <= 2 for f, _m in sympy.factor_list(poly)[1])
    found = sympy.roots(poly) if exact else {}
    exact = exact and sum(found.values()) == n
    if not exact:
        found = _numeric_roots(poly)
        if found is None:
            return None
    real, pairs = [], []
    for r, m in found.items():
        re, im = r.as_real_imag()
        if exact:
            re, im = sympy.radsimp(re), sympy.radsimp(im)
        if im == 0:
            real.append((re, m))
        elif im.is_positive:
            pairs.append((re + sympy.I * im, m))
        elif not im.is_negative:
            return None                 # a root whose imaginary part has no sign here
    real.sort(key=lambda x: -sympy.N(x[0]))
    pairs.sort(key=lambda x: (-sympy.N(sympy.re(x[0])), sympy.N(sympy.im(x[0]))))
    expr = poly.as_expr()
    _, factors = sympy.factor_list(expr, S)
    # factored only when it shows more than one factor (a constant is no factor)
    readable = sum(m for _f, m in factors) > 1
    fac = sympy.Mul(*[f ** m for f, m in factors]) if readable else None
    quads = []
    # a quadratic is classified by wn and zeta when wn^2 = c/a > 0 (no root
    # at s = 0, no pair of real roots of opposite signs)
    if n == 2:
        a2, a1, a0 = poly.all_coeffs()
        if (a0 / a2).is_positive:
            quads.append(SecondOrderFactor(expr, *_classify(a2, a1, a0), monic=a2 == 1))
    else:
        for f, _m in sympy.factor_list(expr, S)[1]:
            fp = sympy.Poly(f, S)
            if fp.degree() == 2 and (fp.all_coeffs()[2] / fp.LC()).is_positive:
                quads.append(SecondOrderFactor(f, *_classify(*fp.all_coeffs()),
                                               monic=fp.LC() == 1))
    return CharacteristicStep(expr, fac, tuple(real + pairs),
                              tuple(quads), n == 2, exact)


def _numeric_roots(poly):
    """``{root: 1}`` to 30 digits (mpmath's polyroots through sympy's
    nroots, apart from the engine's numpy-and-Newton route), a root's
    imaginary part below 1e-20 of its size set to 0; None when two roots
    lie within 1e-8 of each other (a repeated root known only numerically:
    its terms t e^{rt} could not be told from two exponentials)."""
    try:
        rs = poly.nroots(n=30, maxsteps=200)
    except (sympy.polys.polyerrors.NoConvergence, NotImplementedError, ValueError):
        return None
    out = {}
    big = max(abs(r) for r in rs)
    for r in rs:
        re, im = r.as_real_imag()
        if abs(im) <= sympy.Float("1e-20") * max(abs(r), 1):
            im = sympy.Integer(0)
        if abs(re) <= sympy.Float("1e-20") * max(big, 1):
            re = sympy.Integer(0)
        out[re + sympy.I * im] = 1
    keys = list(out)
    for i, a in enumerate(keys):
        for b in keys[:i]:
            if abs(a - b) <= sympy.Float("1e-8") * max(abs(a), 1):
                return None
    return out if len(out) == poly.degree() else None


def _homogeneous(ch):
    """The homogeneous terms in a fixed order (real roots, then pairs), with
    constants C_1..C_n, and the basis functions in the same order."""
    terms, basis = [], []
    k = 0

    def const():
        nonlocal k
        k += 1
        return sympy.Symbol(f"C{k}")

    for r, m in ch.roots:
        re, im = sympy.re(r), sympy.im(r)
        if im == 0:
            fs = [t ** j * sympy.exp(re * t) for j in range(m)]
            kind = "real" if m == 1 else "repeated"
            imag = None
        else:
            fs = []
            for j in range(m):
                fs += [t ** j * sympy.exp(re * t) * sympy.cos(im * t),
                       t ** j * sympy.exp(re * t) * sympy.sin(im * t)]
            kind = "pair" if m == 1 else "repeated_pair"
            imag = im
        cs = [const() for _ in fs]
        expr = sympy.Add(*[c * f for c, f in zip(cs, fs)])
        if imag is not None and m == 1:
            expr = sympy.exp(re * t) * (cs[0] * sympy.cos(im * t) + cs[1] * sympy.sin(im * t))
        terms.append(HomogeneousTerm(kind, re, imag, m, expr, sympy.exp(re * t), tuple(cs)))
        basis += list(zip(cs, fs))
    return terms, basis


def _unknowns(count, used):
    names = _LETTERS if count <= len(_LETTERS) else None
    for i in range(count):
        name = names[i + used] if names and i + used < len(names) else f"A_{i + used + 1}"
        yield sympy.Symbol(name)


def _multiplicity(coeffs, a):
    """How often ``a`` is a root of ``sum coeffs[k] s^k``: how many of the
    polynomial and its derivatives vanish at ``a`` (exact numbers, compared
    to 40 digits where radicals need not cancel under expand)."""
    q = sympy.Poly(sum(c * S ** k for k, c in enumerate(coeffs)), S)
    m = 0
    while q.degree() > 0:
        d = sympy.expand(q.as_expr().subs(S, a))
        if not (d == 0 or abs(sympy.N(d, 40)) < sympy.Float("1e-30", 40)):
            break
        m += 1
        q = q.diff(S)
    return m


def _trials(coeffs, forcing):
    """A :class:`TrialForm` per exponent of the forcing (a conjugate pair as one)."""
    terms = exp_poly_terms(forcing)
    out, used, done = [], 0, set()
    total = 0
    for a, P in terms.items():
        if a in done:
            continue
        re, im = sympy.re(a), sympy.im(a)
        deg = sympy.degree(P, t) if P.has(t) else 0
        m = _multiplicity(coeffs, a)
        if im == 0:
            done.add(a)
            us = list(_unknowns(deg + 1, used))
            used += deg + 1
            part = sympy.Add(*[u * t ** j for j, u in enumerate(us)])
            plain = sympy.exp(re * t) * part
            shown = sympy.expand(P * sympy.exp(a * t))
            out.append(TrialForm(shown, re, None, deg, m, t ** m * plain, tuple(us), plain, t ** m))
        else:
            conj = sympy.conjugate(a)
            Pc = terms.get(conj, 0)
            done.update({a, conj})
            w = abs(im)
            deg = max(deg, sympy.degree(Pc, t) if Pc != 0 and Pc.has(t) else 0)
            us = list(_unknowns(2 * (deg + 1), used))
            used += 2 * (deg + 1)
            pc = sympy.Add(*[us[j] * t ** j for j in range(deg + 1)])
            ps = sympy.Add(*[us[deg + 1 + j] * t ** j for j in range(deg + 1)])
            plain = sympy.exp(re * t) * (pc * sympy.cos(w * t) + ps * sympy.sin(w * t))
            shown = _real_form(P * sympy.exp(a * t) + Pc * sympy.exp(conj * t))
            out.append(TrialForm(shown, re, w, deg, m, t ** m * plain, tuple(us), plain, t ** m))
        total = used
    if total > MAX_UNKNOWNS:
        return None
    return out


def _real_form(expr):
    """A real exponential polynomial written with e^{sigma t}, cos and sin:
    ``P e^{(sigma + i w) t} + Q e^{(sigma - i w) t}`` is
    ``e^{sigma t} ((P + Q) cos wt + i (P - Q) sin wt)``.

    >>> _real_form(sympy.exp(2 * sympy.I * t) + sympy.exp(-2 * sympy.I * t))
    2*cos(2*t)
    """
    terms = exp_poly_terms(expr)
    out, done = [], set()
    for a, P in terms.items():
        if a in done:
            continue
        re, im = sympy.re(a), sympy.im(a)
        done.add(a)
        if im == 0:
            out.append(P * sympy.exp(re * t))
            continue
        conj = sympy.conjugate(a)
        Q = terms.get(conj, sympy.Integer(0))
        done.add(conj)
        if im < 0:
            P, Q, im = Q, P, -im
        out.append(sympy.exp(re * t) * (sympy.expand(P + Q) * sympy.cos(im * t) +
                                        sympy.expand(sympy.I * (P - Q)) * sympy.sin(im * t)))
    return sympy.expand(sympy.Add(*out))


def _like_terms(expr):
    """``{function of t: coefficient}`` of an expanded sum."""
    groups = {}
    for term in sympy.Add.make_args(sympy.expand(expr)):
        coeff, func = term.as_independent(t, as_Add=False)
        groups[func] = groups.get(func, 0) + coeff
    return groups


def _coefficients(coeffs, trials, forcing):
    yp = sympy.Add(*[tr.trial for tr in trials])
    unknowns = [u for tr in trials for u in tr.unknowns]
    n = len(coeffs) - 1
    ders = [yp]
    for _ in range(n):
        ders.append(sympy.expand(sympy.diff(ders[-1], t)))
    lhs = sympy.expand(sum(c * d for c, d in zip(coeffs, ders)))
    f = _real_form(forcing)
    left, right = _like_terms(lhs), _like_terms(f)
    keys = list(left) + [k for k in right if k not in left]
    eqs = []
    for k in keys:
        lv, rv = sympy.expand(left.get(k, 0)), sympy.expand(right.get(k, 0))
        if lv == 0 and rv == 0:
            continue
        eqs.append((k, sympy.Eq(lv, rv, evaluate=False)))
    found = sympy.linsolve([e.lhs - e.rhs for _, e in eqs], unknowns)
    if not found or len(found) != 1:
        raise VerificationError("the undetermined coefficients have no unique solution")
    vals = next(iter(found))
    if any(v.free_symbols & set(unknowns) for v in vals):
        raise VerificationError("the undetermined coefficients are not all fixed")
    sol = dict(zip(unknowns, [sympy.radsimp(v) for v in vals]))
    particular = sympy.expand(yp.xreplace(sol))
    gathered = sympy.Add(*[sympy.factor(c) * k for k, c in left.items()])
    return CoefficientEquations(yp, tuple(ders[1:]), gathered, f, tuple(eqs),
                                tuple(sol.items()), particular)


def _initial(res, state_names, order):
    """The 0+ values with their reasons, read off the engine's jump records."""
    y = res.name
    jumps = list(res.jumps)
    out = []
    before = list(res.initial_before) + [None] * order
    own = next((j for j in jumps if j.variable == y and j.cause == "output"), None)
    state_jump = next((j for j in jumps if j.variable == y and j.cause != "output"), None)
    is_state = y in state_names or res.analysis.displacement
    moved = any(j.cause != "output" for j in jumps)
    for k in range(order):
        v = res.initial[k]
        if k == 0:
            if state_jump is not None:
                out.append(InitialValue(0, v, state_jump.before, "state_jump",
                                        state_jump.cause, state_jump.source,
                                        sympy.expand(v - state_jump.before)))
            elif own is not None:
                # through the direct terms, or through a state the input made jump
                reason = "output_after_jump" if moved else "output_jump"
                out.append(InitialValue(0, v, own.before, reason, "output",
                                        change=sympy.expand(v - own.before)))
            elif is_state:
                out.append(InitialValue(0, v, before[0], "continuous"))
            else:
                out.append(InitialValue(0, v, before[0], "output_equation"))
        else:
            out.append(InitialValue(k, v, None, "state_equations"))
    return out


def _impulses(res, problem, subs):
    areas = {src.name: src.input.impulse_area().xreplace(subs) for src in problem.sources}
    stores = {}
    for el in problem.elements:
        energy = getattr(el, "energy_variable", None)
        if energy is not None and getattr(el, "role", None) is not None:
            stores.setdefault(energy(), el)
    out = []
    for j in res.jumps:
        if j.cause != "impulse":
            continue
        el = stores.get(j.variable)
        change = sympy.expand(j.after - j.before)
        value = getattr(el, "value", None)
        stored = sympy.expand(value.xreplace(subs) * change) \
            if isinstance(value, sympy.Basic) else None
        out.append(ImpulseStep(j.source, areas.get(j.source, sympy.Integer(0)), j.variable,
                               j.before, j.after, change,
                               el.kind if el is not None else None,
                               el.name if el is not None else None,
                               stored if stored is not None and not stored.free_symbols
                               else None))
    return out


def _constants(basis, yp, initial):
    n = len(basis)
    yh = sympy.Add(*[c * f for c, f in basis])
    general = yh + yp
    eqs = []
    d = general
    for k in range(n):
        at0 = sympy.expand(d.subs(t, 0))
        eqs.append(sympy.Eq(at0, initial[k], evaluate=False))
        d = sympy.diff(d, t)
    cs = [c for c, _ in basis]
    found = sympy.linsolve([e.lhs - e.rhs for e in eqs], cs)
    if not found or len(found) != 1:
        raise VerificationError("the constants' linear system has no unique solution")
    vals = [sympy.radsimp(v) for v in next(iter(found))]
    if any(v.free_symbols & set(cs) for v in vals):
        raise VerificationError("the constants' linear system does not fix every constant")
    floats = [abs(v) for v in vals if v.has(sympy.Float)]
    if floats:                      # numeric roots: round-off of an exact zero is 0
        tiny = max(floats) * sympy.Float("1e-20")
        vals = [sympy.Integer(0) if v.has(sympy.Float) and abs(v) < tiny else v for v in vals]
    return ConstantsSystem(general, tuple(eqs), tuple(zip(cs, vals)))


def _same(a, b, tol="1e-25"):
    """True when two closed forms in t agree: exactly, else to ``tol``
    (relative) at several times."""
    diff = sympy.expand(a - b)
    if diff == 0:
        return True
    for x in (sympy.Rational(3, 10), sympy.Rational(9, 10), sympy.Rational(17, 10),
              sympy.Rational(31, 10)):
        va, vb = sympy.N(a.subs(t, x), 40), sympy.N(b.subs(t, x), 40)
        if not (abs(va - vb) <= sympy.Float(tol, 40) * max(1, abs(vb))):
            return False
    return True


def solution_steps(res, problem, state_names):
    """The :class:`SolutionSteps` of a solved output, or None when its
    working is not written out here (numeric roots, no numbers, a forcing
    that is no exponential polynomial, an order above MAX_STEP_ORDER).

    Raises
    ------
    VerificationError
        when the y(t) of the steps differs from the engine's response.
    """
    sol = res.solution
    if sol is None or sol.convolution is not None:
        return None
    coeffs = list(res.ode_lhs)
    n = len(coeffs) - 1
    while n > 0 and coeffs[n] == 0:
        n -= 1
    coeffs = coeffs[:n + 1]
    if n > MAX_STEP_ORDER or any(c.has(sympy.Float) or c.free_symbols for c in coeffs):
        return None
    forcing = res.forcing if res.forcing is not None else sympy.Integer(0)
    if forcing.free_symbols - {t} or forcing.has(sympy.Float) or \
            (forcing != 0 and not is_exp_poly(forcing)):
        return None
    if n == 0:
        return None
    try:
        ch = characteristic(coeffs)
    except (NotImplementedError, sympy.PolynomialError):
        ch = None
    if ch is None:
        return None
    homogeneous, basis = _homogeneous(ch)
    trials, coefs = (), None
    yp = sympy.Integer(0)
    if forcing != 0:
        found = _trials(coeffs, forcing)
        if found is None:
            return None
        trials = tuple(found)
        try:
            coefs = _coefficients(coeffs, trials, forcing)
        except (SolveError, NotImplementedError) as exc:
            raise VerificationError(f"output {res.name}: the undetermined coefficients could "
                                    f"not be found ({exc})") from None
        yp = coefs.particular
    initial = _initial(res, state_names, n)
    consts = _constants(basis, yp, [iv.value for iv in initial])
    y = sympy.expand(consts.general.xreplace(dict(consts.solution)))
    # numeric roots: the constants from a 30-digit solve, the response
    # rounded to 16 digits
    if not _same(y, res.response, "1e-25" if ch.exact else "1e-9"):
        raise VerificationError(f"output {res.name}: the step-by-step solution differs from "
                                "the response")
    return SolutionSteps(n, ch, tuple(homogeneous), trials, coefs, tuple(initial),
                         tuple(_impulses(res, problem, problem.substitutions)), consts, y,
                         sympy.Add(*[h.expr for h in homogeneous]))
