"""The dimension check of every equation the engine writes.

Each elemental, two-port, continuity and compatibility equation, each
input-output ODE, each state equation and output equation must be
dimensionally consistent, its terms of one dimension
(:mod:`symdyn.model.dimensions`). An inconsistency is a bug in symdyn, never a
fault of the problem file: :func:`assert_dimensions` raises
:class:`DimensionBug`.

The check is cheap: dimensions are added up term by term, never by
expanding; a sum or a polynomial of many terms is judged on a bounded
sample of them (:data:`~symdyn.model.dimensions.MAX_SAMPLED_TERMS`, and
:data:`MAX_POLY_TERMS` monomials of each side of an ODE). It is skipped
where the symbols are gone: an ODE derived with the parameters' numbers put
in, or a problem whose elements have bare numbers for dimensional values
(a number carries no dimension).
"""

from __future__ import annotations

from itertools import islice


from ..model.dimensions import UNKNOWN, DimensionMismatch, readable
from ..model.roles import symbol_dimensions

__all__ = ["DimensionBug", "assert_dimensions", "MAX_POLY_TERMS"]

#: Monomials of each side of an ODE whose dimension is checked.
MAX_POLY_TERMS = 48


class DimensionBug(AssertionError):
    """An equation symdyn wrote is dimensionally inconsistent (an internal error)."""

    def __init__(self, what, detail, problem=None):
        where = f" in {problem.file}" if problem is not None and problem.file else ""
        super().__init__(f"internal error (a bug in symdyn){where}: {what} is dimensionally "
                         f"inconsistent: {detail}")


def assert_dimensions(analysis):
    """Check every equation of an :class:`~symdyn.derivation.analysis.Analysis`;
    returns it (so that the call is one line), or raises :class:`DimensionBug`."""
    problem = analysis.problem
    dims = symbol_dimensions(problem)
    if not dims.numbers:
        return analysis
    for eq in analysis.equations.equations:
        try:
            dims.of(eq.eq)
        except DimensionMismatch as exc:
            raise DimensionBug(f"the {eq.kind} equation ({eq.number}) {eq.eq}", exc,
                               problem) from None
    _state_equations(dims, analysis.state_space, problem)
    for name, out in analysis.outputs.items():
        if analysis.numeric_elimination is None:
            _ode(dims, out.ode, name, problem)
        oe = out.output_equation
        if oe is not None:
            # a displacement's output equation is its velocity's: x' = C x + D u + F u'
            _rows(dims, [(name, int(out.displacement))], [oe.C], [oe.D], [oe.F],
                  analysis.state_space, problem, f"the output equation of {name}")
    return analysis


def _state_equations(dims, ss, problem):
    if not ss.states:
        return
    n = len(ss.states)
    rows = [(x, 1) for x in ss.states]
    _rows(dims, rows, [ss.A.row(i) for i in range(n)], [ss.B.row(i) for i in range(n)],
          [ss.E.row(i) for i in range(n)], ss, problem, "the state equation of")


def _rows(dims, lefts, A, B, E, ss, problem, what):
    """Row i: ``d^k left_i = sum A_ij x_j + B_ik u_k + E_ik u_k'``."""
    for (left, k), a, b, e in zip(lefts, A, B, E):
        want = dims.variables.get(left)
        if want is None:
            continue
        want = want / _time(dims) ** k
        label = f"{what} {left}" if what.endswith("of") else what
        terms = [(c, dims.variables.get(x), 0) for c, x in zip(a, ss.states)]
        terms += [(c, dims.variables.get(u), 0) for c, u in zip(b, ss.inputs)]
        terms += [(c, dims.variables.get(u), 1) for c, u in zip(e, ss.inputs)]
        for c, xd, order in terms:
            if c == 0 or xd is None:
                continue
            try:
                cd = dims.of(c)
            except DimensionMismatch as exc:
                raise DimensionBug(label, exc, problem) from None
            if cd is UNKNOWN:
                continue
            got = cd * xd / _time(dims) ** order
            if got != want:
                raise DimensionBug(label, f"the coefficient {c} gives a term of dimension "
                                   f"{readable(got)}, the left side is {readable(want)}",
                                   problem)


def _safe(dims, e):
    try:
        return dims.of(e)
    except DimensionMismatch:
        return UNKNOWN


def _time(dims):
    return dims.of(dims.time)


def _ode(dims, ode, name, problem):
    """Each sampled monomial of each side of the ODE has the dimension of the
    first known one."""
    y = dims.variables.get(name)
    if y is None or ode is None:
        return
    gens = ode.system.gens
    gdims = [_safe(dims, g) for g in ode.system.stands_for]
    T = _time(dims)
    seen = []

    def side(poly, var):
        for mono, _c in islice(poly.items(), MAX_POLY_TERMS):
            powers = [(gd, e) for e, gd in zip(mono[1:], gdims) if e]
            if any(gd is UNKNOWN for gd, _ in powers):
                continue
            d = var.scaled_sum([(T, -mono[0])] + powers)
            seen.append((mono, var, d))
    side(ode.lhs_poly, y)
    for u, poly in ode.rhs_poly.items():
        ud = dims.variables.get(u)
        if ud is not None and poly:
            side(poly, ud)
    def shown(mono):
        return ode.system.ring({mono: 1}).as_expr(*gens)
    for mono, var, d in seen[1:]:
        if d != seen[0][2]:
            raise DimensionBug(f"the ODE of {name}", f"the term in {shown(mono)} has dimension "
                               f"{readable(d)}, the term in {shown(seen[0][0])} "
                               f"{readable(seen[0][2])}", problem)
