"""The elimination shown: how the sheet goes from the operator equations to
one input-output equation, as a student would write it.

Three routes, chosen automatically (:func:`elimination_route`):

* **impedances** (Nise §2.6, "by inspection"; :func:`.impedance.nise_route`):
  a translational system of masses, springs and dampers driven by force
  sources, whose output is the motion of a mass. ``[Z(s)] X(s) = F(s)``,
  ``X_i(s) = det Z_i / det Z``. Built from the elements themselves, not from
  the engine's elimination (``--method impedance`` writes the general node
  equations: :func:`.impedance.node_route`);
* **substitution** (Rowell & Wormley): up to three primary unknowns, one
  variable eliminated at a time, each step naming the equation it uses;
* **determinants**: otherwise, det Z(D) and det Z_y(D) expanded along a row
  (the first level shown, then the collected polynomial and its term count).

Every route's result is compared with the engine's ODE (both sides, up to
one nonzero factor): a route that disagrees raises
:class:`~symdyn.errors.VerificationError`, so the sheet never shows a
derivation that does not lead to its answer.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy

from ..errors import VerificationError
from .methods.impedance import MAX_IMPEDANCE_MOTIONS, ImpedanceRoute, nise_route

__all__ = ["SubstitutionStep", "SubstitutionRoute", "DeterminantRoute", "ImpedanceRoute",
           "elimination_route", "MAX_SUBSTITUTION_UNKNOWNS", "MAX_PRINTED_TERMS",
           "MAX_IMPEDANCE_MOTIONS", "MAX_DETERMINANT_UNKNOWNS"]

#: The substitution route is shown up to this many primary unknowns.
MAX_SUBSTITUTION_UNKNOWNS = 3
#: A collected determinant is printed when it has at most this many terms.
MAX_PRINTED_TERMS = 40

D = sympy.Symbol("D")


@dataclass(frozen=True)
class SubstitutionStep:
    """One variable removed: ``pivot`` (an equation's label) gives it, and
    each equation in ``into`` is rewritten without it (``operated``: the
    equations multiplied by an operator first, rather than a plain
    substitution). ``result``: the equations left, ``(label, Eq)``."""

    removes: str
    pivot: str
    into: tuple
    operated: bool
    result: tuple


@dataclass(frozen=True)
class SubstitutionRoute:
    kind = "substitution"
    output: str
    equations: tuple          # (label, Eq) in D: the start, the output's own equation last
    steps: tuple
    final: sympy.Eq           # P(D) y = Q(D) u
    cancelled: object = None  # a common factor of both sides, divided out


@dataclass(frozen=True)
class DeterminantRoute:
    kind = "determinants"
    output: str
    row: int                  # the row expanded along (0-based)
    expansion: tuple          # (sign, entry, minor) of det Z along ``row``
    det: object               # det Z(D), collected
    det_terms: int
    numerator: object         # det Z_y(D) u, collected (inputs as symbols)
    numerator_terms: int
    shown: bool               # both short enough to print in full


#: The most primary unknowns whose determinants are expanded (beyond them the
#: sheet states Cramer's rule and its result: the expansion would not fit a page).
MAX_DETERMINANT_UNKNOWNS = 6


def elimination_route(analysis, name):
    """The route the sheet shows for output ``name`` of an Analysis, or None
    (a system too large to show one, or eliminated with its values put in)."""
    if analysis.numeric_elimination:
        return None
    out = analysis.output(name)
    n = len(analysis.system.unknowns)
    route = nise_route(analysis, name)
    if route is None and n <= MAX_SUBSTITUTION_UNKNOWNS:
        route = _substitution_route(analysis, name)
    if route is None and n <= MAX_DETERMINANT_UNKNOWNS:
        route = _determinant_route(analysis, name)
    if route is not None:
        _check_against_ode(route, out, analysis)
    return route


# -- the operator equations in D ------------------------------------------------

def _rows(system):
    """``[(label, {var: coeff(D)}, {input: coeff(D)})]`` of M(D) w = N(D) u."""
    s = system.s
    return [(r.label, {w: sympy.expand(c.subs(s, D)) for w, c in r.coeffs.items()},
             {u: sympy.expand(c.subs(s, D)) for u, c in r.rhs.items()}) for r in system.rows]


def _eq(lhs, rhs):
    """``sum lhs[v] v = sum rhs[u] u`` as a sympy Eq of symbols (unevaluated)."""
    def side(terms):
        parts = [sympy.factor(c) * sympy.Symbol(v) for v, c in terms.items() if c != 0]
        return sympy.Add(*parts) if parts else sympy.Integer(0)
    return sympy.Eq(side(lhs), side(rhs), evaluate=False)


def _tidy(w, u):
    """An equation's coefficients without denominators (both sides multiplied
    by their least common one) and with a leading coefficient that is not
    negative: as a student would rewrite it."""
    w = {k: sympy.cancel(x) for k, x in w.items() if sympy.cancel(x) != 0}
    u = {k: sympy.cancel(x) for k, x in u.items() if sympy.cancel(x) != 0}
    dens = [sympy.fraction(x)[1] for x in list(w.values()) + list(u.values())]
    m = sympy.lcm(dens) if dens else sympy.Integer(1)
    w = {k: sympy.expand(sympy.cancel(x * m)) for k, x in w.items()}
    u = {k: sympy.expand(sympy.cancel(x * m)) for k, x in u.items()}
    # the sign of the first variable in name order (never of a set's order)
    lead = sympy.Poly(w[min(w)], D).coeffs()[0] if w else 1
    if sympy.Integer(1) * lead != 0 and (sympy.Integer(1) * lead).could_extract_minus_sign():
        w = {k: -x for k, x in w.items()}
        u = {k: -x for k, x in u.items()}
    return w, u


def _substitution_route(analysis, name):
    system = analysis.system
    out = analysis.output(name)
    rows = [(label, dict(w), dict(u)) for label, w, u in _rows(system)]
    y = name
    # the output's own equation, y - c w = d u (a primary variable is its own)
    form = dict(out.form.items())
    if len(form) == 1 and ("w", name) in form and form[("w", name)] == 1 and \
            not out.displacement:
        target = name
    else:
        target = y + "\u200b" if any(y in w for _, w, _ in rows) else y
        wc = {v: -sympy.expand(c) for (tag, v), c in form.items() if tag == "w"}
        uc = {v: sympy.expand(c) for (tag, v), c in form.items() if tag == "u"}
        # a displacement is the integral of its velocity's form: D x = c w + d u
        wc[target] = D if out.displacement else sympy.Integer(1)
        rows.append((f"output {name}", wc, uc))
    rows = [(label, *_tidy(w, u)) for label, w, u in rows]
    start = tuple((label, _eq(w, u)) for label, w, u in rows)
    steps = []
    while True:
        unknowns = sorted({v for _, w, _ in rows for v in w if v != target and w[v] != 0})
        if not unknowns:
            break
        best = None
        for v in unknowns:
            for i, (label, w, _) in enumerate(rows):
                a = w.get(v, 0)
                if a == 0:
                    continue
                others = [r for r in rows if r[1].get(v, 0) != 0 and r is not rows[i]]
                constant = not a.has(D)
                cost = (not constant, len(others), len(w), str(v), i)
                if best is None or cost < best[0]:
                    best = (cost, v, i, constant)
        if best is None:
            return None
        _, v, i, constant = best
        plabel, pw, pu = rows[i]
        a = pw[v]
        new_rows, into, made = [], [], set()
        for j, (label, w, u) in enumerate(rows):
            if j == i:
                continue
            c = w.get(v, 0)
            if c == 0:
                new_rows.append((label, w, u))
                continue
            into.append(label)
            if constant:
                f, g = sympy.Integer(1), c / a
            else:
                q = sympy.gcd(sympy.Poly(a, D), sympy.Poly(c, D)).as_expr()
                f, g = sympy.cancel(a / q), sympy.cancel(c / q)
            nw = {k: sympy.expand(f * w.get(k, 0) - g * pw.get(k, 0))
                  for k in sorted(set(w) | set(pw))}          # sorted: the same every run
            nu = {k: sympy.expand(f * u.get(k, 0) - g * pu.get(k, 0))
                  for k in sorted(set(u) | set(pu))}
            new_rows.append((f"{label}'", *_tidy(nw, nu)))
            made.add(f"{label}'")
        if not into:
            rows = new_rows          # the variable is only in its own equation: dropped
            continue
        rows = new_rows
        steps.append(SubstitutionStep(removes=v, pivot=plabel, into=tuple(into),
                                      operated=not constant,
                                      result=tuple((label, _eq(w, u)) for label, w, u in rows
                                                   if label in made)))
    final = [r for r in rows if r[1].get(target, 0) != 0]
    if len(final) != 1:
        return None
    _, w, u = final[0]
    P = sympy.expand(w[target])
    Q = {k: sympy.expand(x) for k, x in u.items()}
    # clear denominators, then a common factor of both sides
    den = sympy.lcm([sympy.fraction(sympy.together(x))[1] for x in [P, *Q.values()]])
    P = sympy.expand(sympy.cancel(P * den))
    Q = {k: sympy.expand(sympy.cancel(x * den)) for k, x in Q.items()}
    g = sympy.Poly(P, D)
    for x in Q.values():
        g = sympy.gcd(g, sympy.Poly(x, D)) if x != 0 else g
    g = g.monic() if g.degree() > 0 else sympy.Poly(1, D)
    cancelled = None
    if g.degree() > 0:
        cancelled = g.as_expr()
        P = sympy.expand(sympy.cancel(P / cancelled))
        Q = {k: sympy.expand(sympy.cancel(x / cancelled)) for k, x in Q.items()}
    w, Q = _tidy({name: P}, Q)
    final_eq = _eq(w, Q)
    return SubstitutionRoute(output=name, equations=start, steps=tuple(steps), final=final_eq,
                             cancelled=cancelled)


def _determinant_route(analysis, name):
    system = analysis.system
    out = analysis.output(name)
    n = len(system.unknowns)
    Mx, Nx = system.matrix()
    Mx = Mx.subs(system.s, D)
    Nx = Nx.subs(system.s, D)
    us = sympy.Matrix([sympy.Symbol(u) for u in system.inputs]) if system.inputs else \
        sympy.zeros(0, 1)
    rhs = Nx * us if system.inputs else sympy.zeros(n, 1)
    # the bordered matrix of y = c w + d u: [[M, N u], [c, -d u]] has det = -det(M) y + ...
    form = dict(out.form.items())
    col = {w: j for j, w in enumerate(system.unknowns)}
    c = sympy.zeros(1, n)
    du = sympy.Integer(0)
    for (tag, v), k in form.items():
        if tag == "w":
            c[0, col[v]] = k
        else:
            du += k * sympy.Symbol(v)
    # the row with the fewest nonzero entries is expanded along
    row = min(range(n), key=lambda i: (sum(1 for j in range(n) if Mx[i, j] != 0), i))
    expansion = []
    for j in range(n):
        if Mx[row, j] != 0:
            minor = Mx.minor_submatrix(row, j)
            expansion.append(((-1) ** (row + j), sympy.factor(Mx[row, j]),
                              sympy.expand(minor.det(method="berkowitz"))))
    det = sympy.expand(Mx.det(method="berkowitz"))
    bordered = Mx.row_join(rhs).col_join(c.row_join(sympy.Matrix([[-du]])))
    num = sympy.expand(-bordered.det(method="berkowitz"))
    dt, nt = len(sympy.Add.make_args(det)), len(sympy.Add.make_args(num))
    collected = sympy.collect(det, D)
    ncollected = sympy.collect(num, D)
    return DeterminantRoute(output=name, row=row, expansion=tuple(expansion), det=collected,
                            det_terms=dt, numerator=ncollected, numerator_terms=nt,
                            shown=dt <= MAX_PRINTED_TERMS and nt <= MAX_PRINTED_TERMS)


# -- the check: a route must lead to the engine's ODE -------------------------

def _sides(route, system):
    """``(P, {u: Q})`` in the symbol D (or s) of the route's result."""
    if isinstance(route, SubstitutionRoute):
        lhs, rhs = route.final.lhs, route.final.rhs
        y = sympy.Symbol(route.output)
        P = sympy.expand(lhs).coeff(y)
        Q = {u: sympy.expand(rhs).coeff(sympy.Symbol(u)) for u in system.inputs}
        return P, Q, D
    if isinstance(route, DeterminantRoute):
        P = route.det
        Q = {u: sympy.expand(route.numerator).coeff(sympy.Symbol(u)) for u in system.inputs}
        return P, Q, D
    s = sympy.Symbol("s")
    P = route.denominator
    num = route.numerator * (s if route.velocity else 1)     # V = s X
    Q = {u: sympy.expand(num).coeff(sympy.Symbol(u)) for u in system.inputs}
    return P, Q, s


def _check_against_ode(route, out, analysis):
    system = analysis.system
    P, Q, x = _sides(route, system)
    ode = out.ode
    L = ode.system.as_expr(ode.lhs_poly).subs(ode.system.s, x)
    # the determinants give the velocity's equation of a displacement: x = v / D
    shift = 1 if out.displacement and isinstance(route, DeterminantRoute) else 0
    Ls = sympy.expand(L)
    for u in system.inputs:
        R = ode.system.as_expr(ode.rhs_poly[u]).subs(ode.system.s, x) \
            if ode.rhs_poly.get(u) else sympy.Integer(0)
        q = Q.get(u, sympy.Integer(0))
        p = sympy.expand(P * x ** shift)
        # P y = Q u and L y = R u describe one ODE when P R = Q L (cancelled factors aside)
        if sympy.expand(p * R - q * Ls) != 0:
            raise VerificationError(f"output {route.output}: the {route.kind} route does not "
                                    "lead to the input-output equation found")
