"""Checking an operating point and a linearization of a nonlinear problem
(``--operating-point "x_K = 0.4735, v_M = 0, stable"``; ``--linearization "A = [[...]]"``
or the incremental state equations ``"dx_K' = dv_M; dv_M' = -4.67*dx_K + dF"``).

An operating point is right when it is an equilibrium at the operating inputs: each state
within :data:`~symdyn.checker.nonlinear.VALUE_RTOL` of the root of f(x, u*) = 0 that
Newton's method finds from it (with dry friction: its rates vanish, friction at rest
holding what keeps the body there, at most F_s). A stated stability is judged by the
eigenvalues of the Jacobian there. A linearization is compared entry by entry, to the
same tolerance, with the Jacobians A = df/dx, B = df/du about the equilibrium the sheet
linearizes about (the one nearest the state at 0-), or the one the answer names
(``at theta_K = pi``).
"""

from __future__ import annotations

import itertools
import re

import sympy

from ..errors import ExpressionError, ProblemError
from ..nonlinear.linearize import linearize
from ..nonlinear.operating import equilibria, jacobians, operating_values, stability
from ..parsing.expressions import linear_terms, parse_expression, parse_ode
from .nonlinear import (VALUE_RTOL, NonlinearVerdict, cached, model_of, real_value, shown,
                        slip_velocity, spring_states)
from .verdict import Finding, check_numbers, read_answer

__all__ = ["check_operating_point", "check_linearization"]

_WORDS = {"stable": "stable", "asymptotically stable": "stable", "unstable": "unstable",
          "marginal": "marginal", "marginally stable": "marginal"}
_MAX_ITEMS = 400


def _split(text, what, seps):
    """The parts of ``text`` between the separators outside ( ) and [ ]."""
    if not isinstance(text, str) or len(text) > 10_000:
        raise ExpressionError(f"{what}: expected a text of at most 10000 characters")
    parts, depth, cur = [], 0, []
    for ch in text:
        depth += (ch in "([") - (ch in ")]")
        if ch in seps and depth == 0:
            parts.append("".join(cur))
            cur = []
        else:
            cur.append(ch)
    parts = [p.strip() for p in [*parts, "".join(cur)] if p.strip()]
    if not parts or len(parts) > _MAX_ITEMS:
        raise ExpressionError(f"{what}: expected 1 to {_MAX_ITEMS} items, separated by "
                              f"{' or '.join(repr(s) for s in seps)}")
    return parts


def _number(text, problem, what):
    value = parse_expression(text, problem.symbols, where=what)
    check_numbers(value, problem, what)
    x = real_value(value.xreplace(problem.substitutions), {})
    if x is None:
        raise ExpressionError(f"{what}: {text.strip()!r} is not a real number with the "
                              "problem's values")
    return x


def _fmt(x):
    return "0" if abs(x) < 1e-12 else f"{x:.6g}"


def _point(xs):
    return ", ".join(f"{s.name} = {_fmt(v)}" for s, v in xs.items())


def _near(a, b, scale):
    return abs(a - b) <= VALUE_RTOL * max(abs(b), 1e-3 * scale, 1e-9)


def _same(x, e):
    scale = max([abs(v) for v in e.values()] + [0.0])
    return all(_near(x[s], e[s], scale) for s in e)


def _read_point(problem, model, text, what):
    """({state: value}, {input: value}, stated stability or None, findings)."""
    states, springs = {s.name: s for s in model.states}, spring_states(problem, model)
    x, u, claim, findings = {}, {}, None, []
    for item in _split(text, what, ",;\n"):
        if item.strip("() ").lower() in _WORDS:
            claim = _WORDS[item.strip("() ").lower()]
            continue
        name, eq, value = (part.strip() for part in item.partition("="))
        if not eq or not re.fullmatch(r"[A-Za-z]\w*", name):
            raise ExpressionError(f"{what}: write each value as NAME = VALUE (e.g. "
                                  f"{model.states[0].name} = 0), not {item!r}")
        v = _number(value, problem, f"{what}, {name}")
        if name in states:
            x[states[name]] = v
        elif name in model.inputs:
            u[name] = v
        else:
            findings.append(Finding("not_storage", springs[name][0] + ".", term=name, given=name)
                            if name in springs else Finding(
                "unknown_name", f"{name!r} is not a state or an input of this model: its states "
                f"are {', '.join(states)}" + f"; its inputs {', '.join(model.inputs)}"
                * bool(model.inputs) + ".", term=name, given=name))
    findings += [Finding("missing_state", f"Your point gives no value of {n}: an equilibrium "
                         "gives every state.", term=n) for n, s in states.items() if s not in x]
    return x, u, claim, findings


def _rates(model, at):
    """({state: its rate}, {friction: the force it holds}) at ``at``: dry friction slides
    at F_k against its slip velocity, or at rest holds what keeps the body there."""
    f = {x: model.substituted(e).xreplace(at) for x, e in model.f.items()}
    held = {}
    for fr in model.frictions:
        d = real_value(model.substituted(slip_velocity(fr)), at)
        if d:
            f = {x: e.xreplace({fr.phi: model.substituted(fr.kinetic) * (1 if d > 0 else -1)})
                 for x, e in f.items()}
    rest = [fr for fr in model.frictions if any(e.has(fr.phi) for e in f.values())]
    if rest:
        sol = sympy.solve([sum(c * f[x] for x, c in fr.drop.items()) for fr in rest],
                          [fr.phi for fr in rest], dict=True)
        held = {fr.phi: sol[0].get(fr.phi, 0) if sol else 0 for fr in rest}
        f = {x: e.xreplace(held) for x, e in f.items()}
    return ({x: real_value(e, {}) for x, e in f.items()},
            {fr.name: real_value(held[fr.phi], {}) for fr in rest})


def _root(model, u, x):
    """The equilibrium Newton's method finds from ``x`` (no dry friction), or None."""
    import numpy as np
    from scipy.optimize import root

    xs = model.states
    f = [model.substituted(model.f[s]).xreplace(u) for s in xs]
    if any(e.free_symbols - set(xs) for e in f):
        missing = sorted({str(s) for e in f for s in e.free_symbols - set(xs)})
        raise ProblemError("the operating point needs the values of " + ", ".join(missing),
                           file=model.problem.file, key="parameters")
    fn = sympy.lambdify(xs, f, "numpy")
    with np.errstate(all="ignore"):
        res = root(lambda z: np.array(fn(*z), dtype=float), [x[s] for s in xs], tol=1e-13)
        resid = np.max(np.abs(np.array(fn(*res.x), dtype=float)))
    return {s: float(v) for s, v in zip(xs, res.x)} if res.success and resid < 1e-8 else None


def _equilibria(problem):
    """The engine's equilibria (the first is the sheet's operating point), or None."""
    def make():
        try:
            return equilibria(model_of(problem))
        except (ArithmeticError, TypeError, ValueError):   # e.g. at a law's infinite slope
            return None
    return cached(problem, "equilibria", make)


def _listed(problem):
    """The engine's equilibria as {state: float}, the sheet's first (or [])."""
    return [{s: float(sympy.N(v)) for s, v in p.values.items()}
            for p in _equilibria(problem) or ()]


def check_operating_point(problem, text):
    """Check that a point is an equilibrium at the operating inputs (and its stability)."""
    model = model_of(problem)
    verdict = lambda fs, notes=(): NonlinearVerdict(None, "operating_point", fs, None,  # noqa: E731
                                                    tuple(notes))
    x, given, claim, findings = _read_point(problem, model, text, "the operating point")
    if findings:
        return verdict(findings)
    u = operating_values(model)
    inputs = ", ".join(f"{s.name} = {_fmt(float(v))}" for s, v in u.items())
    findings = [Finding("value", f"At the operating point the input {n} is "
                        f"{_fmt(float(u[model.inputs[n]]))}, not {_fmt(v)}.", term=n,
                        expected=_fmt(float(u[model.inputs[n]])), given=_fmt(v))
                for n, v in given.items() if not _near(v, float(u[model.inputs[n]]), 1.0)]
    rates, held = _rates(model, {**u, **x})
    listed = _listed(problem)
    static = {fr.name: float(model.substituted(fr.static)) for fr in model.frictions}
    if model.frictions:
        sizes = {s: sum(abs(real_value(t, {}) or 0) for t in sympy.Add.make_args(sympy.expand(
            model.substituted(model.f[s]).xreplace({**u, **x, **{
                fr.phi: held.get(fr.name, 0) for fr in model.frictions}}))))
                 for s in model.states}
        ok = all(r is not None and abs(r) <= 1e-9 * (1 + sizes[s]) for s, r in rates.items())
        ok = ok and all(v is not None and abs(v) <= static[n] * (1 + 1e-12)
                        for n, v in held.items())
        eq, near = (x if ok else None), None
    else:
        near = _root(model, u, x)
        eq = near if near is not None and _same(x, near) else None
        near = near or min(listed, key=lambda e: sum((x[s] - e[s]) ** 2 for s in e), default=None)
    if eq is None:
        moving = ", ".join(f"{s.name}' = {_fmt(r)}" for s, r in rates.items() if r is None or r)
        slips = [f"{n} would have to hold {_fmt(v)}, more than its static limit "
                 f"{_fmt(static[n])}, so it slides" for n, v in held.items()
                 if v is not None and abs(v) > static[n]]
        why = "; ".join([f"there {moving}, not 0"] * bool(moving) + slips)
        off = [s.name for s in x if near is None or not _same({s: x[s]}, {s: near[s]})]
        return verdict(findings + [Finding(
            "value", f"Your point is not an equilibrium: {why}" + f" (with {inputs})" * bool(u)
            + (f"; the nearest equilibrium is {_point(near)}" if near else "") + ".",
            term=", ".join(off) or None, expected=_point(near) if near else None,
            given=_point(x), hint="Your point is not an equilibrium" + f" (check {', '.join(off)})"
            * bool(off) + ".")])
    at = f" at {inputs}" if u else ""
    index = next((i for i, e in enumerate(listed) if _same(x, e)), None)
    notes = [f"it is an equilibrium{at}: " + "; ".join(
                 f"{n} sticks there, its force {_fmt(v)} within its static limit"
                 for n, v in held.items()) if model.frictions else
             f"it is the only equilibrium{at}" if len(listed) == 1 and index == 0 else
             f"it is equilibrium {index + 1} of the {len(listed)}{at} the sheet lists"
             if index is not None else f"it is an equilibrium{at}" + (
                 f" (the sheet linearizes about {_point(listed[0])})" if listed else "")]
    if claim is not None:
        findings += _stability(model, {**u, **eq}, claim, notes)
    return verdict(findings, notes)


def _stability(model, at, claim, notes):
    A = jacobians(model, {**at, **{fr.phi: 0 for fr in model.frictions}})[0]
    try:
        eig, stable = stability(A)
    except (TypeError, ValueError):         # an infinite slope there (sqrt at 0)
        eig, stable = (), None
    word = {True: "stable", False: "unstable", None: "marginal"}[
        None if model.frictions else stable]
    eigs = ", ".join(f"{e.real:.4g}" if abs(e.imag) < 1e-12 else f"{e.real:.4g}{e.imag:+.4g}j"
                     for e in eig)
    if word == "marginal" and claim != "marginal" or model.frictions:
        notes.append("the stability is not judged: " + (
            "dry friction has no linearization at rest" if model.frictions else
            "the linearization cannot tell" + f" (its eigenvalues are {eigs})" * bool(eigs)))
        return []
    if claim == word:
        return []
    side = {"stable": " (all with negative real parts)", "unstable": " (one with a positive "
            "real part)", "marginal": " (on the imaginary axis)"}[word]
    return [Finding("pole", f"The equilibrium is {word}, not {claim}: the eigenvalues of the "
                    f"linearization there are {eigs}{side}.", term="stability", expected=word,
                    given=claim, hint="The stability is wrong.")]


# --- the linearization --------------------------------------------------------------

def _matrix(text, problem, what):
    s = text.strip()
    inner = s[1:-1].strip() if s.startswith("[") and s.endswith("]") else None
    if inner is None:
        rows = [[s]]
    elif inner.startswith("["):
        rows = []
        for part in _split(inner, what, ","):
            if not (part.startswith("[") and part.endswith("]")):
                raise ExpressionError(f"{what}: write each row in [ ], e.g. [[0, 1], [-2, 0]]")
            rows.append(_split(part[1:-1], what, ","))
    else:
        rows = [_split(r, what, ",") for r in _split(inner, what, ";")]
    if len({len(r) for r in rows}) != 1:
        raise ExpressionError(f"{what}: its rows are not all of the same length")
    return [[_number(e, problem, what) for e in r] for r in rows]


def _incremental(problem, model, eqs, findings):
    """{state: {state or input: coefficient, None: constant}} of incremental equations."""
    states, inputs = [s.name for s in model.states], list(model.inputs)
    dev = {p + n: n for n in states + inputs for p in ("d", "delta_", "Delta_", "")}
    rows = {}
    for i, eq in enumerate(eqs, 1):
        where = f"incremental equation {i}"
        expr, unknown = read_answer(lambda extra: parse_ode(eq, problem.symbols, [*dev, *extra],
                                                            where=where))
        findings += [Finding("unknown_name", f"{n!r} is not a name here: write the deviations "
                             f"{', '.join('d' + m for m in states + inputs)}.", term=n, given=n)
                     for n in unknown]
        if unknown:
            continue
        check_numbers(expr, problem, where)
        try:
            terms = linear_terms(expr, list(dev))
        except ExpressionError:
            findings.append(Finding("not_linear", f"Incremental equation {i} is not linear: a "
                                    "linearization adds the deviations, each times a constant.",
                                    term=f"equation {i}"))
            continue
        ders = [key for key in terms if key[0] is not None and key[1] >= 1]
        if len(ders) != 1 or ders[0][1] != 1 or dev[ders[0][0]] not in states:
            findings.append(Finding("state_equation", f"Incremental equation {i} is not in state "
                                    "form: it should give the first derivative of one state's "
                                    "deviation.", term=f"equation {i}", given=eq))
            continue
        z, c = dev[ders[0][0]], terms.pop(ders[0])
        row = rows.setdefault(z, {})
        for (n, _), v in terms.items():
            value = real_value((-v / c).xreplace(problem.substitutions), {})
            if value is None:
                raise ExpressionError(f"{where}: the coefficient {shown(-v / c)} is not a "
                                      "number with the problem's values")
            row[dev.get(n)] = row.get(dev.get(n), 0.0) + value
    return rows


def check_linearization(problem, text):
    """Check a linearization, as matrices (``A = [[...]]; B = [[...]]``, optionally with
    ``x = [...]``, the states' order, and ``at x_K = ...``) or incremental state equations."""
    model, what = model_of(problem), "the linearization"
    names, inputs, springs = [s.name for s in model.states], list(model.inputs), spring_states(
        problem, model)
    verdict = lambda fs, notes=(): NonlinearVerdict(None, "linearization", fs, None,  # noqa: E731
                                                    tuple(notes))
    mats, orders, at, eqs, findings = {}, {}, None, [], []
    for part in _split(text, what, ";\n"):
        m = re.fullmatch(r"(A|B|C|D|x|u)\s*=\s*(.+)", part, re.S)
        if re.match(r"at\s", part):
            at = part[2:]
        elif m is None:
            eqs.append(part)
        elif m[1] in "CD":
            raise ExpressionError(f"{what}: C and D are not checked; give A and B (or the "
                                  "incremental state equations)")
        elif m[1] in "xu":
            given = [n.strip() for n in m[2].strip().strip("[]").split(",") if n.strip()]
            want = names if m[1] == "x" else inputs
            if sorted(given) == sorted(want):
                orders[m[1]] = [want.index(n) for n in given]
                continue
            findings += [Finding("not_storage", springs[n][0] + ".", term=n, given=n)
                         for n in given if n in springs]
            findings.append(Finding("missing_state", f"{m[1]} = [{', '.join(given)}] is not the "
                                    f"model's {'states' if m[1] == 'x' else 'inputs'} in some "
                                    f"order: they are {', '.join(want)}.", term=m[1],
                                    given=", ".join(given)))
        else:
            mats[m[1]] = _matrix(m[2], problem, f"{what}, {m[1]}")
    if bool(mats) == bool(eqs):
        raise ExpressionError(f"{what}: give the matrices (A = [[...]], B = [[...]]) or the "
                              f"incremental state equations ({names[0]}' = ...), "
                              + ("not both" if mats else "none given"))
    GA, GB = mats.get("A"), mats.get("B")
    if eqs:
        rows = _incremental(problem, model, eqs, findings)
        findings += [Finding("extra_term", f"The equation of d{z}' has the constant term "
                             f"{_fmt(r[None])}: about an equilibrium the deviations' equations "
                             "have none.", term=f"d{z}'", expected="0", given=_fmt(r[None]))
                     for z, r in rows.items() if r.get(None)]
        findings += [Finding("missing_equation", f"There is no equation for d{z}'.", term=z)
                     for z in names if z not in rows and not findings]
        if not findings:
            GA = [[rows[z].get(w, 0.0) for w in names] for z in names]
            GB = [[rows[z].get(v, 0.0) for v in inputs] for z in names] if inputs else None
    n, m = len(names), len(inputs)
    for key, G, shape in (("A", GA, (n, n)), ("B", GB, (n, m))):
        if G is not None and (len(G), len(G[0])) != shape:
            findings.append(Finding("order", f"Your {key} is {len(G)}x{len(G[0])}; the model has "
                                    f"{n} states ({', '.join(names)})" + (
                                        f" and {m} inputs ({', '.join(inputs)})" if key == "B"
                                        else "") + f", so {key} is {shape[0]}x{shape[1]}.",
                                    term=key, expected=f"{shape[0]}x{shape[1]}",
                                    given=f"{len(G)}x{len(G[0])}"))
    if findings:
        return verdict(findings)
    points = _listed(problem)
    if not points:
        raise ProblemError("symdyn finds no equilibrium of this problem to linearize about",
                           file=problem.file, key="operating_point")
    target = 0
    if at is not None:
        x, _, _, bad = _read_point(problem, model, at, f"{what}, at")
        target = next((i for i, e in enumerate(points) if not bad and _same(x, e)), None)
        if target is None:
            return verdict(bad or [Finding(
                "value", f"The point you linearize about, {_point(x)}, is not one of the "
                f"equilibria the sheet lists ({'; '.join(map(_point, points))}).", term="at",
                given=_point(x), hint="The point you linearize about is not an equilibrium.")])
    lins = cached(problem, "linearizations",
                  lambda: [linearize(model, p) for p in _equilibria(problem)[:6]])
    if lins[target].why:
        return verdict([Finding("coefficient", f"This system has no linearization about "
                                f"{_point(points[target])}: {lins[target].why.replace('$', '')}.",
                                term="linearization", hint="This system has no linearization.")])
    cols = orders.get("u", list(range(m)))
    perms = ([orders["x"]] if "x" in orders else [list(range(n))] if eqs or n > 4
             else [list(p) for p in itertools.permutations(range(n))])

    floats = [[[[float(sympy.N(v)) for v in row] for row in M.tolist()] for M in (lin.A, lin.B)]
              if not lin.why else None for lin in lins]

    def entries(t, perm):
        FA, FB = floats[t]
        RA, RB = [[FA[p][q] for q in perm] for p in perm], [[FB[p][q] for q in cols] for p in perm]
        out = []
        for key, G, R in (("A", GA, RA), ("B", GB, RB)):
            for i, j in itertools.product(range(len(G or ())), range(len(G[0]) if G else 0)):
                big = max(map(abs, RA[i] + RB[i]), default=0.0)
                out.append((key, i, j, G[i][j], R[i][j], big, _near(G[i][j], R[i][j], big)))
        return out

    def right(t, perm):
        return floats[t] is not None and all(e[-1] for e in entries(t, perm))
    best = max(perms, key=lambda p: sum(e[-1] for e in entries(target, p)))
    order = [names[k] for k in best]
    if right(target, best):
        return verdict([], [f"read with the states in the order {', '.join(order)}"] * (
            "x" not in orders and best != perms[0]) + ["B is not checked (give B = [[...]] "
                                                       "too)"] * (GB is None and m > 0))
    other = next((t for t in range(len(lins)) if t != target and any(right(t, p) for p in perms)),
                 None)
    if other is not None:
        return verdict([Finding("value", f"Your linearization is the one about "
                                f"{_point(points[other])}, not about {_point(points[target])}"
                                + (", the equilibrium nearest the state at 0-, which the sheet "
                                   "linearizes about" if at is None else "") + ".", term="at",
                                expected=_point(points[target]), given=_point(points[other]),
                                hint="Your linearization is about another equilibrium.")])
    for key, i, j, g, x, big, ok in entries(target, best):
        if ok:
            continue
        col = order[j] if key == "A" else inputs[cols[j]]
        label = (f"the coefficient of d{col} in the equation of d{order[i]}'" if eqs else
                 f"{key}[{i + 1}, {j + 1}] (row {order[i]}', column {col})")
        kind = ("sign" if x and _near(-g, x, big) else "missing_term" if g == 0 else
                "extra_term" if abs(x) <= 1e-12 * (1 + big) else "coefficient")
        about = "" if findings else (f" (about {_point(points[target])}" + (
            f"; rows and columns in the order {', '.join(order)}" if not eqs else "") + ")")
        findings.append(Finding(kind, f"{label[0].upper()}{label[1:]} is {_fmt(g)}; it should "
                                f"be {_fmt(x)}{about}.", term=f"{key}[{i + 1}, {j + 1}]",
                                expected=_fmt(x), given=_fmt(g),
                                hint=f"{label[0].upper()}{label[1:]} is wrong."))
    return verdict(findings)
