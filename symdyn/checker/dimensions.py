"""The dimension check of a student's ODE or response, term by term.

Before any algebra, each term of a hand-derived ODE must have the dimension
of the others (a force balance is in N throughout): a term that does not is
named with its dimension, worked out factor by factor, and with the one a
right term has, e.g. "the term `b*x_M` has dimension N·s/m·m = N·s, but
`M*x_M''` has N; did you mean `b*x_M'`?". A response must have the
dimension of its output in every term, and the argument of exp, sin or cos
must be dimensionless. A dimensionally inconsistent answer is wrong whatever
its numbers say.

The dimension of each symbol comes from its role in the problem
(:mod:`symdyn.model.dimensions`); a number the student writes stands for a
value of unknown dimension, so a term with a number in it (``2*x_M``), or a
parameter of no role, is not judged.
"""

from __future__ import annotations

from collections import Counter

import sympy
from sympy.core.function import AppliedUndef

from ..model.elements import Passive
from ..model.dimensions import UNKNOWN, DimensionMismatch, readable
from ..model.roles import symbol_dimensions
from ..parsing.expressions import TIME
from .verdict import Finding, Verdict

__all__ = ["dimension_findings", "response_dimension_findings", "with_dimension_findings"]

t = TIME


def _student(e):
    """``e`` as a student writes it: ``x_M''`` for the second derivative, ``F`` for F(t)."""
    reps = {}
    for d in e.atoms(sympy.Derivative):
        f = d.expr
        if isinstance(f, AppliedUndef) and all(v == t for v, _ in d.variable_count):
            k = sum(int(n) for _, n in d.variable_count)
            reps[d] = sympy.Symbol(f.func.__name__ + "'" * k)
    e = e.xreplace(reps)
    e = e.xreplace({f: sympy.Symbol(f.func.__name__) for f in e.atoms(AppliedUndef)
                    if f.args == (t,)})
    if e.could_extract_minus_sign():
        e = -e
    return str(e).replace("**", "^")


def _factors_text(dims, term, d):
    """``N·s/m·m = N·s``: the dimensions of the factors, then the product."""
    parts = []
    for f in sympy.Mul.make_args(term):
        if f.is_Number:
            continue
        try:
            fd = dims.of(f)
        except DimensionMismatch:
            fd = UNKNOWN
        if fd is not UNKNOWN and not fd.dimensionless:
            parts.append(readable(fd))
    total = readable(d)
    if len(parts) > 1:
        return f"{'·'.join(parts)} = {total}"
    return total


def _order_change(dims, term, want):
    """The term with a derivative one or two orders up or down, when that has
    the dimension ``want`` (``b*x_M`` for ``b*x_M'``), else None."""
    fns = [f for f in sympy.Mul.make_args(term)
           if isinstance(f, (AppliedUndef, sympy.Derivative))]
    if len(fns) != 1:
        return None
    f = fns[0]
    base = f.expr if isinstance(f, sympy.Derivative) else f
    k = sum(int(n) for _, n in f.variable_count) if isinstance(f, sympy.Derivative) else 0
    for k2 in (k + 1, k - 1, k + 2, k - 2):
        if k2 < 0:
            continue
        g = sympy.Derivative(base, (t, k2)) if k2 else base
        new = term.xreplace({f: g})
        try:
            if dims.of(new) == want:
                return new
        except DimensionMismatch:
            continue
    return None


def _one_factor(dims, term, d, want, expr):
    """The term times (or over) the one parameter whose dimension makes it
    ``want`` (``R*v_C'`` for ``R*C*v_C'``), when exactly one such parameter
    exists; else None (two springs, or two arms, leave the choice open)."""
    ratio = want / d
    fixes = []
    for sym, sd in dims.symbols.items():
        if sd == ratio and not sd.dimensionless:
            fixes.append(term * sym)
        elif sd == ratio ** -1 and not sd.dimensionless:
            fixes.append(term / sym)
    return fixes[0] if len(fixes) == 1 else None


def _inner(dims, exc, where):
    """A finding for a sum inside a term (or a function's argument) that is inconsistent."""
    if exc.what == "argument of":
        (arg, d), = exc.terms
        fn = exc.expr.func.__name__ if hasattr(exc.expr, "func") else "the function"
        return Finding("dimension", f"The argument `{_student(arg)}` of {fn} in {where} has "
                       f"dimension {_factors_text(dims, arg, d)}; it must be dimensionless.",
                       term=_student(exc.expr), expected="1", given=readable(d))
    (a, da), (b, db) = exc.terms[0], next(x for x in exc.terms if x[1] != exc.terms[0][1])
    return Finding("dimension", f"Inside `{_student(exc.expr)}` in {where}, the term "
                   f"`{_student(b)}` has dimension {_factors_text(dims, b, db)}, but "
                   f"`{_student(a)}` has {readable(da)}: terms that are added must have one "
                   "dimension.", term=_student(b), expected=readable(da), given=readable(db))


def _written_numbers(e):
    """The numbers a student wrote as factors or terms (not exponents, not the
    order of a derivative)."""
    if e.is_Number:
        return [e]
    if isinstance(e, sympy.Derivative):
        return _written_numbers(e.expr)
    if isinstance(e, sympy.Pow):
        return _written_numbers(e.base)
    return [n for a in e.args for n in _written_numbers(a)]


def _bare_judged(problem, expr):
    """Whether a term with no parameter in it (``x_M''``, ``F``) is judged: not
    when the student writes numbers (``x'' + 3x' + 2x = F`` has M = 1 in
    ``x''``), nor when a parameter the student does not write has the value 1."""
    if any(n not in (1, -1) for n in _written_numbers(expr)):
        return False
    written = expr.free_symbols
    coefficients = set()        # the symbols of the values that multiply a variable
    for el in problem.elements:
        value = el.value if isinstance(el, Passive) else el.modulus if el.is_two_port else None
        if isinstance(value, sympy.Basic):
            coefficients |= value.free_symbols
    return not any(v in (1, -1) and s not in written and s in coefficients
                   for s, v in problem.substitutions.items())


def _term_dims(dims, expr, where, bare=True):
    """``([(term, Dim)], findings)`` for the top-level terms of ``expr``; a term
    with no symbol but t is not judged unless ``bare``."""
    known, findings = [], []
    for term in sympy.Add.make_args(expr):
        if not bare and not (term.free_symbols - {t}):
            continue
        try:
            d = dims.of(term)
        except DimensionMismatch as exc:
            findings.append(_inner(dims, exc, where))
            continue
        if d is not UNKNOWN:
            known.append((term, d))
    return known, findings


def _dimensions(problem):
    return symbol_dimensions(problem).with_numbers(False)


def dimension_findings(problem, vocab, expr):
    """Findings of kind ``dimension`` for a student's ODE ``expr`` (its two sides
    as one expression): each term whose dimension is not that of most terms
    (on a tie, that of the term in the output's highest derivative)."""
    dims = _dimensions(problem)
    if not dims.fits:       # the problem's own values mix dimensions: nothing to judge by
        return []
    known, findings = _term_dims(dims, expr, "your ODE", _bare_judged(problem, expr))
    if len({d for _, d in known}) < 2:
        return findings
    count = Counter(d for _, d in known)
    top = max(count.values())
    output = vocab.output

    def order(term):
        ks = [sum(int(n) for _, n in x.variable_count) if isinstance(x, sympy.Derivative) else 0
              for x in sympy.Mul.make_args(term)
              if (x.expr if isinstance(x, sympy.Derivative) else x) == sympy.Function(output)(t)]
        return max(ks, default=-1)
    best = max((term for term, d in known if count[d] == top), key=order)
    want = dict(known)[best]
    for term, d in known:
        if d == want:
            continue
        fix = _order_change(dims, term, want)
        fix = fix if fix is not None else _one_factor(dims, term, d, want, expr)
        hint = f"; did you mean `{_student(fix)}`?" if fix is not None else \
            ": every term of the ODE must have one dimension."
        findings.append(Finding(
            "dimension", f"The term `{_student(term)}` has dimension "
            f"{_factors_text(dims, term, d)}, but `{_student(best)}` has {readable(want)}{hint}",
            term=_student(term), expected=readable(want), given=readable(d)))
    return findings


def response_dimension_findings(problem, output, y):
    """Findings of kind ``dimension`` for a student's response ``y`` of ``output``:
    each term must have the output's dimension, each exponent be dimensionless."""
    dims = _dimensions(problem)
    want = dims.variables.get(output)
    if not dims.fits:
        return []
    # a term with no parameter in it is numbers (sin(t) has an amplitude 1): not judged
    known, findings = _term_dims(dims, y, "your response", bare=False)
    if want is None:
        return findings
    for term, d in known:
        if d != want:
            findings.append(Finding(
                "dimension", f"The term `{_student(term)}` of your response has dimension "
                f"{_factors_text(dims, term, d)}, but {output} has dimension {readable(want)}.",
                term=_student(term), expected=readable(want), given=readable(d)))
    return findings


def with_dimension_findings(findings, verdict):
    """``verdict`` with the dimension ``findings`` first."""
    if not findings:
        return verdict
    return Verdict(verdict.output, verdict.checked, list(findings) + list(verdict.findings),
                   verdict.scale)
