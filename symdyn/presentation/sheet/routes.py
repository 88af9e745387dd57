"""The sheet's part of the two routes beside the linear graph's: equivalent
elements reduced first (:mod:`symdyn.derivation.methods.reduce`) and impedances by
inspection (:mod:`symdyn.derivation.methods.impedance`), as plain data the
templates ``_reduce.j2`` and ``_impedance.j2`` lay out.

What is decided here: which formula each group's kind follows, how each
requested output of a reduced-away element is given back (its share), what
the full graph's dependent storage has to do with a group, each node row's
entries as the sum written by inspection, and how the determinant is
expanded on the page.
"""

from __future__ import annotations

import sympy

from ...model.domains import KINDS, VARIABLE_WORDS, is_ground
from .elimination import grouped_in_s

__all__ = ["reduction_context", "reduced_output", "impedance_context", "equivalent_record",
           "MAX_SHOWN_DET_TERMS"]

#: A determinant collected in s is printed when it has at most this many terms.
MAX_SHOWN_DET_TERMS = 80


def equivalent_record(e, problem, lg):
    """A group of like elements the full graph's sheet mentions in one sentence;
    ``dependent``: its members that are dependent energy storage (the sheet's
    note on them and this one state one another)."""
    dependent = [lg.branch(name).through if kind == "T" else lg.branch(name).across
                 for name, related, kind in lg.dependent
                 if name in e.elements and set(related) & set(e.elements)]
    return {"how": e.how, "kind": KINDS[e.kind].word + "s", "elements": list(e.elements),
            "value": e.value, "number": _number(e.value, problem), "dependent": dependent}


def _node(n):
    return "g" if is_ground(n) else n


def _number(value, problem):
    subs = problem.substitutions
    v = value.xreplace(subs) if subs else value
    return v if v != value and not v.free_symbols else None


def reduced_output(red, y, wo, ode_record):
    """What an output's part of the sheet says on the reduced route: the reduced
    system's variable ``wo.name`` whose equation ``ode_record`` is derived, and how
    ``y`` follows from it (the recovery's factor and its steps)."""
    rec = red.recoveries[y]
    return {"name": rec.of, "displacement": wo.displacement, "ode": ode_record,
            "factor": rec.factor, "cancelled": None,
            "steps": [{"variable": v, "factor": f, "of": o, "how": how}
                      for v, f, o, how in rec.steps],
            "velocity": next((b.across for b in red.analysis.graph.branches
                              if b.element.name == wo.of_element), None)}


def reduction_context(sol, graph_context):
    """``{"original", "groups", "skipped", "dependent"}`` for ``_reduce.j2``.
    ``graph_context`` builds a linear graph's part of a sheet (the caller's)."""
    red = sol.reduction
    an, problem = sol.analysis, sol.problem
    lg = an.graph
    groups = []
    for g in red.groups:
        lhs, terms = g.formula
        word = KINDS[g.kind].word
        groups.append({"how": g.how, "kind": word + "s", "word": word,
                       "elements": list(g.elements), "name": g.name,
                       "nodes": [_node(n) if n != "g" else "g" for n in g.nodes],
                       "lhs": lhs, "terms": list(terms), "value": g.value,
                       "plain": not g.reciprocal and tuple(terms) == tuple(g.values),
                       "number": _number(g.value, problem), "reciprocal": g.reciprocal,
                       "eliminated": g.eliminated,
                       "through_word": VARIABLE_WORDS[KINDS[g.kind].domain.name][0],
                       "across_word": VARIABLE_WORDS[KINDS[g.kind].domain.name][1],
                       "relations": [{"variable": v, "factor": f, "of": o}
                                     for v, f, o in g.relations]})
    members = {e for g in red.groups for e in g.elements}
    dependent = []
    for name, related, kind in lg.dependent:
        if name in members and set(related) & members:
            group = next(g for g in red.groups if name in g.elements)
            b = lg.branch(name)
            dependent.append({"element": name, "group": group.name,
                              "into": "a link" if kind == "A" else "the tree",
                              "variable": b.across if kind == "A" else b.through,
                              "order": lg.order,
                              "storage": sum(1 for x in lg.branches if x.category.is_storage)})
    B, N, P = lg.counts()
    rB, rN, _ = red.analysis.graph.counts()
    recovered = []
    for y, rec in red.recoveries.items():
        if rec.steps:
            recovered.append({"output": y, "of": rec.of, "factor": rec.factor,
                              "steps": [{"variable": v, "factor": f, "of": o, "how": how}
                                        for v, f, o, how in rec.steps]})
    return {"original": {"graph": graph_context(lg, problem),
                         "counts": {"branches": B, "nodes": N, "parts": P}},
            "groups": groups, "dependent": dependent, "recovered": recovered,
            "skipped": [{"elements": list(e), "why": why} for e, why in red.skipped],
            "reduced_counts": {"branches": rB, "nodes": rN}, "order": lg.order}


def _power(z):
    """``(c, k)`` with ``z = c s^k`` (one term of an impedance or admittance)."""
    s = sympy.Symbol("s")
    c, p = sympy.expand(z).as_independent(s, as_Add=False)
    k = sympy.degree(p, s) if p.is_polynomial(s) else -sympy.degree(sympy.cancel(1 / p), s)
    return c, k


def _diagonal(row):
    """A node's diagonal entry as written by inspection: per power of s the sum
    of what is connected, a reflected one as ``(factor)^2`` times its own."""
    s = sympy.Symbol("s")
    powers = {}
    for _, z, m in row.connected:
        if m is None:
            for t in sympy.Add.make_args(sympy.expand(z)):
                c, k = _power(t)
                powers.setdefault(k, []).append(c)
        else:
            c, k = _power(sympy.cancel(z / m ** 2))
            powers.setdefault(k, []).append(sympy.Mul(sympy.factor(m ** 2), c, evaluate=False))
    terms = []
    for k in sorted(powers, reverse=True):
        c = powers[k][0] if len(powers[k]) == 1 else sympy.Add(*powers[k], evaluate=False)
        terms.append(c if k == 0 else c * s ** k if k < 0 else
                     sympy.Mul(c, s ** k, evaluate=False) if c != 1 else s ** k)
    return terms[0] if len(terms) == 1 else sympy.Add(*terms, evaluate=False)


def _row(row, system):
    diag = sympy.Add(*[z for _, z, _ in row.connected])
    return {"node": row.node, "unknown": row.unknown,
            "connected": [{"element": e, "z": grouped_in_s(z), "reflected": m}
                          for e, z, m in row.connected],
            "between": [{"unknown": u, "terms": [{"element": e, "z": grouped_in_s(z),
                                                  "reflected": m} for e, z, m in terms],
                         "sum": grouped_in_s(sympy.Add(*[z for _, z, _ in terms]))}
                        for u, terms in row.between],
            "sources": [{"value": v, "element": e} for v, e in row.sources],
            "columns": [{"unknown": u, "diagonal": u == row.unknown,
                         "minus": u != row.unknown and _signed(-system.Z[i, j])[0] > 0,
                         **_factors(1, [diag if u == row.unknown
                                        else _signed(system.Z[i, j])[1]])["factors"][0],
                         **({"e": _diagonal(row)} if u == row.unknown else {})}
                        for j, u in enumerate(system.unknowns)
                        for i in [system.unknowns.index(row.unknown)]
                        if system.Z[i, j] != 0],
            "diagonal": grouped_in_s(diag),
            "rhs": sympy.Add(*[v for v, _ in row.sources])}


def impedance_context(sol):
    """``{"system", "outputs": {name: ...}}`` for ``_impedance.j2``."""
    routes = sol.impedance
    system = next(iter(routes.values())).system
    Z = system.Z.applyfunc(grouped_in_s)
    ctx = {"mechanical": system.mechanical,
           "letter": "Z" if system.mechanical else "Y",
           "domains": sorted({b.domain.name for b in sol.analysis.graph.branches}),
           "terms": [{"element": e, "kind": KINDS[k].word, "z": grouped_in_s(z)}
                     for e, k, z in system.terms],
           "rows": [_row(r, system) for r in system.rows],
           "Z": Z, "unknowns": list(system.unknowns), "rhs": system.rhs,
           "reflections": [{"element": r.element, "kind": r.kind.replace("_", " "),
                            "modulus": r.modulus, "node": r.node, "onto": r.onto,
                            "factor": r.factor, "square": sympy.factor(r.factor ** 2),
                            "unknown_from": _unknown_name(system, r.node, r.onto),
                            "unknown_onto": system.node_of[r.onto][0],
                            "moved": [{"element": e, "z": grouped_in_s(z),
                                       "reflected": sympy.Mul(sympy.factor(r.factor ** 2),
                                                              grouped_in_s(z),
                                                              evaluate=False)}
                                      for e, z, w in r.moved]}
                           for r in system.reflections],
           "set_by": [{"node": n, "unknown": u, "value": v, "source": src}
                      for n, u, v, src in system.set_by],
           "size": len(system.unknowns)}
    ctx["outputs"] = {name: _output(route, sol) for name, route in routes.items()}
    ctx["first"] = next(iter(routes))         # the output whose section expands det Z
    return ctx


def _unknown_name(system, node, onto):
    base = system.node_of[onto][0] or ""
    letter = base.split("_")[0] if base else "X"
    return f"{letter}_{node}"


def _output(route, sol):
    system = route.system
    det = route.det
    n = len(system.unknowns)
    terms = len(sympy.Add.make_args(det))
    collected = _collected(det)
    s = sympy.Symbol("s")
    tfs = []
    for u, (num, den) in route.tf.items():
        # over Delta(s) itself where the transfer function's denominator is Delta
        # times a constant (a gear's N2^2), else in lowest terms over D(s)
        over = sympy.cancel(den / det)
        tfs.append({"output": route.output, "input": u, "num": _ascending(num),
                    "den": _ascending(den), "den_name": "D(s)",
                    "num_over_det": None if over.has(s) else
                    _ascending(sympy.expand(sympy.cancel(num / over)))})
    single = len(route.combination) == 1 and not route.direct and route.combination[0][0] == 1
    return {"output": route.output, "size": n,
            "expansion": [_cofactor(sg, e, m, _minor(system.Z, e, k))
                          for k, (sg, e, m) in enumerate(route.expansion)],
            "det": collected, "det_shown": terms <= MAX_SHOWN_DET_TERMS, "det_terms": terms,
            "det_coeffs": _ascending(det) if sympy.expand(det).is_polynomial(s) else None,
            "solved": [{"unknown": x, "column": system.unknowns.index(x) + 1,
                        "numerator": num} for x, num in route.solved.items()],
            "combination": [dict(_factors(1, [_signed(sympy.factor(c))[1]])["factors"][0],
                                 minus=_signed(c)[0] < 0, unknown=x, one=_signed(c)[1] == 1)
                            for c, x in route.combination],
            "direct": [dict(_factors(1, [_signed(sympy.factor(c))[1]])["factors"][0],
                            minus=_signed(c)[0] < 0, input=u, one=_signed(c)[1] == 1)
                       for c, u in route.direct],
            "single": single, "tf": tfs, "s": s}


def _minor(Z, entry, k):
    """The submatrix of the k-th nonzero entry of Z's first row (None for 1 x 1)."""
    if Z.rows == 1:
        return None
    cols = [j for j in range(Z.cols) if Z[0, j] != 0]
    return Z.minor_submatrix(0, cols[k])


def _signed(e):
    """``(sign, |e|)``: a sum whose terms are all negative, its sign out front."""
    e = sympy.expand(e)
    return (-1, -e) if e.could_extract_minus_sign() else (1, e)


def _factors(sign, parts):
    """A product of grouped factors: ``{"sign", "factors": [{"e", "paren", "power"}]}``
    (a factor repeated is squared)."""
    out = []
    for p in parts:
        g = grouped_in_s(p)
        if out and out[-1]["raw"] == p:
            out[-1]["power"] += 1
            continue
        out.append({"e": g, "raw": p, "paren": isinstance(g, sympy.Add) or
                    len(parts) > 1 and not p.is_Symbol and not p.is_Number, "power": 1})
    return {"sign": sign, "factors": out}


def _cofactor(sign, entry, minor, sub):
    """One term of det Z along its first row, its minus signs taken out front;
    a 2 x 2 minor as the difference of its two products (Nise's form)."""
    se, entry = _signed(entry)
    products = None
    if sub is not None and sub.rows == 2:
        products = []
        for k, (p, q) in enumerate(((sub[0, 0], sub[1, 1]), (sub[0, 1], sub[1, 0]))):
            if p != 0 and q != 0:
                sp, p = _signed(p)
                sq, q = _signed(q)
                products.append(_factors((1 if k == 0 else -1) * sp * sq, [p, q]))
        minor_sign = 1
    else:
        minor_sign, minor = _signed(minor)
    return {"sign": sign * se * minor_sign, "entry": _factors(1, [entry])["factors"][0],
            "minor": _collected(minor), "products": products}


def _ascending(p):
    """The coefficients of a polynomial in s, ascending, each factored."""
    s = sympy.Symbol("s")
    return [sympy.factor(c) for c in reversed(sympy.Poly(sympy.expand(p), s).all_coeffs())]


def _collected(p):
    """A polynomial in s, the highest power first, each coefficient factored."""
    s = sympy.Symbol("s")
    p = sympy.expand(p)
    if not p.has(s):
        return sympy.factor(p)
    return grouped_in_s(p, factor=True)
