"""The elimination route of an output as the sheet's plain data: the
equations of each step, lettered (a), (b), ... so each line can name the
ones it uses (:mod:`symdyn.derivation.routes` computes them)."""

from __future__ import annotations

import string

import sympy

from ...derivation.routes import (D, DeterminantRoute, ImpedanceRoute, MAX_PRINTED_TERMS,
                                 SubstitutionRoute, elimination_route)

__all__ = ["route_context", "grouped_in_s"]


def route_context(analysis, name):
    """``{"kind", ...}`` for the template, or None when no route is shown."""
    route = elimination_route(analysis, name)
    if route is None:
        return None
    if isinstance(route, SubstitutionRoute):
        return _substitution(route)
    if isinstance(route, ImpedanceRoute):
        return _impedance(route)
    return _determinants(route)


def _letters():
    for c in string.ascii_lowercase:
        yield c
    for c in string.ascii_lowercase:
        for d in string.ascii_lowercase:
            yield c + d


def _who(label):
    """What an equation of the operator system is: an element's, or the
    output's own (its definition in the primary variables)."""
    base = label.rstrip("'")
    return ("output", base[len("output "):]) if base.startswith("output ") else ("element", base)


def _substitution(route):
    letters = _letters()
    tag = {}
    start = []
    for label, eq in route.equations:
        tag[label] = next(letters)
        kind, who = _who(label)
        start.append({"tag": tag[label], "kind": kind, "who": who, "eq": eq})
    steps = []
    for st in route.steps:
        made = []
        for label, eq in st.result:
            tag[label] = next(letters)
            made.append({"tag": tag[label], "eq": eq,
                         "sources": f"({tag[st.pivot]}), ({tag[label[:-1]]})"})
        steps.append({"removes": st.removes, "pivot": tag[st.pivot],
                      "into": [tag[x] for x in st.into], "operated": st.operated, "eqs": made})
    return {"kind": "substitution", "start": start, "steps": steps, "final": route.final,
            "cancelled": route.cancelled, "output": route.output}


def _impedance(route):
    Z = route.Z
    n = Z.rows
    coupling = None
    if n == 2:      # Nise's form: the product of the diagonal minus the coupling squared
        a, b, c = Z[0, 0], Z[1, 1], Z[0, 1]
        delta = sympy.Mul(_grouped(a), _grouped(b), evaluate=False)
        coupling = sympy.Pow(_grouped(-c), 2, evaluate=False)
    else:       # det Z is the input-output equation's left side, shown next
        delta = None
    return {"kind": "impedances", "Z": Z.applyfunc(_grouped), "motions": list(route.motions),
            "forces": route.forces, "output": route.output, "motion": route.motions[route.index],
            "column": route.index + 1, "numerator": route.numerator, "delta": delta,
            "coupling": coupling,
            "velocity": route.velocity, "size": n}


def grouped_in_s(e, factor=False):
    """An impedance sum ordered as Nise writes it: M s^2 + (b1 + b2) s + (k1 + k2)
    (the highest power of s first; an admittance's 1/(L s) last); ``factor``:
    each coefficient factored."""
    s = sympy.Symbol("s")
    e = sympy.expand(e)
    if e != 0 and all(t.could_extract_minus_sign() for t in sympy.Add.make_args(e)):
        return sympy.Mul(-1, grouped_in_s(-e, factor), evaluate=False)   # -(K2 + fv3 s)
    powers = {}
    for t in sympy.Add.make_args(e):
        c, k = t.as_independent(s, as_Add=False)
        k = sympy.degree(k, s) if k.is_polynomial(s) else -sympy.degree(sympy.cancel(1 / k), s)
        powers[k] = powers.get(k, 0) + c
    terms = []
    for k in sorted(powers, reverse=True):       # the highest power first
        c = sympy.factor(powers[k]) if factor else powers[k]
        if k == 0:
            terms.append(c)
        elif k > 0:
            terms.append(sympy.Mul(c, s ** k, evaluate=False) if c != 1 else s ** k)
        else:
            terms.append(c * s ** k)
    if len(terms) == 1:
        return terms[0]
    return sympy.Add(*terms, evaluate=False)


_grouped = grouped_in_s


def _determinants(route: DeterminantRoute):
    return {"kind": "determinants", "row": route.row + 1,
            "expansion": [{"sign": sgn, "entry": e, "minor": sympy.collect(m, D),
                           "group_entry": isinstance(e, sympy.Add),
                           "group_minor": isinstance(sympy.collect(m, D), sympy.Add)}
                          for sgn, e, m in route.expansion],
            "det": route.det, "det_terms": route.det_terms, "numerator": route.numerator,
            "numerator_terms": route.numerator_terms, "shown": route.shown,
            "limit": MAX_PRINTED_TERMS, "output": route.output}
