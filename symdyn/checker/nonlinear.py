"""Checking a nonlinear problem's ODE and state equations (a ``law`` or dry friction; an
operating point and a linearization: :mod:`.equilibrium`).

No input-output ODE is derived: y, y', ... are written in the states and the inputs by
differentiating along x' = f(x, u) (Lie derivatives; the inputs' derivatives free
symbols) and put into the student's ``lhs - rhs``, which must vanish: where sympy's
expansion gives 0, else at :data:`SAMPLES` random points of the states, the inputs and
the parameters the student wrote (the others at their values), to :data:`IDENTITY_RTOL`
of its terms' size; the right ODE times a nonzero constant, of the order y needs (the
rank of the Jacobian of y, y', ... in the states). Dry friction is F_k sign(v) while it
slides (the points keep the slip velocity off 0). A wrong answer is compared term by
term with the right ODE where y, y', ... give the states linearly; state equations with f.
"""

from __future__ import annotations

import itertools
import math
import random
import weakref
from dataclasses import dataclass, replace

import sympy
from sympy.core.function import AppliedUndef

from ..errors import ProblemError, SymdynError
from ..model.domains import Role
from ..model.elements import Passive
from ..model.problem import output_names
from ..nonlinear.equations import as_expr, nonlinear_model
from ..parsing.expressions import TIME, parse_ode
from .stateeq import read_equations
from .verdict import (CHECKED, Finding, Verdict, as_number, check_numbers, read_answer,
                      unknown_findings, vocabulary)

__all__ = ["NonlinearVerdict", "check_nonlinear_ode", "check_nonlinear_state_equations",
           "SAMPLES", "IDENTITY_RTOL", "VALUE_RTOL"]

SAMPLES = 10            #: random points an identity is tested at
IDENTITY_RTOL = 1e-9    #: an ODE's or a rate's residual, relative to the size of its terms
VALUE_RTOL = 5e-3       #: an operating point's or a linearization's numbers (3 figures)
CHECKED.setdefault("operating_point", "operating point")
CHECKED.setdefault("linearization", "linearization")
_CACHE = {}


@dataclass(frozen=True)
class NonlinearVerdict(Verdict):
    """A :class:`Verdict` with notes (dry friction: the answer holds while it slides;
    which equilibrium it is), each a line ``note: ...`` after the verdict's."""

    notes: tuple = ()

    def text(self):
        return "\n".join([super().text(), *(f"note: {n}" for n in self.notes)])

    def hinted(self):
        v = super().hinted()
        return NonlinearVerdict(v.output, v.checked, v.findings, v.scale, self.notes)

    def as_dict(self):
        return {**super().as_dict(), "notes": list(self.notes)}


# --- the model, its names, random points ----------------------------------------------

def cached(problem, what, make):
    """``make()``, made once for each problem object (while it lives)."""
    for key in [k for k, (ref, _) in _CACHE.items() if ref() is None]:
        del _CACHE[key]
    hit = _CACHE.get((id(problem), what))
    if hit is None or hit[0]() is not problem:
        hit = _CACHE[(id(problem), what)] = (weakref.ref(problem), make())
    return hit[1]


def model_of(problem):
    """The problem's nonlinear model (its states only: no output added), made once."""
    return cached(problem, "model", lambda: nonlinear_model(replace(problem, outputs=())))


def _jet(name, k):
    return sympy.Symbol(name + "'" * k, real=True)


def shown(e):
    return str(e).replace("Abs(", "abs(")


def slip_velocity(fr):
    return sympy.Add(*[c * x for x, c in fr.drop.items()])


def _sliding(model):
    return {fr.phi: fr.kinetic * sympy.sign(slip_velocity(fr)) for fr in model.frictions}


def _friction_notes(model):
    return tuple(f"this holds while {fr.name} slides ({v} is not 0; its force is then "
                 f"{shown(fr.kinetic)}*sign({v})); while it sticks, {v} = 0 and it holds the "
                 f"body with what that takes, up to {shown(fr.static)}"
                 for fr in model.frictions for v in [shown(slip_velocity(fr))])


def _delivered(problem):
    return {(s.through if s.role == Role.THROUGH_SOURCE else s.across): s.name
            for s in problem.sources}


def spring_states(problem, model):
    """{F_K: sentence} for each T-type with a law, whose state is its deflection."""
    out, states = {}, {s.name for s in model.states}
    for el in problem.elements:
        if isinstance(el, Passive) and el.law is not None and el.role == Role.T:
            x = next(n for n in states if n.endswith(f"_{el.name}") and n != el.through)
            law = shown(el.law.xreplace({el.law_symbol: sympy.Symbol(x)}))
            out[el.through] = (f"{el.through} is not a state of this model: the law of "
                               f"{el.name}, {el.through} = {law}, is nonlinear, so its state is "
                               f"its deflection {x} ({x}' = {el.across}), and {el.through} "
                               "follows from it", law)
    return out


def real_value(e, point):
    """A real number from ``e`` at ``point``, or None (undefined, complex, infinite)."""
    try:
        z = as_number(as_expr(e).xreplace(point))
    except (TypeError, ValueError, ArithmeticError):
        return None
    ok = math.isfinite(z.real) and math.isfinite(z.imag)
    return z.real if ok and abs(z.imag) <= 1e-12 * (1 + abs(z.real)) else None


def _points(problem, symbols, musts, free, drops=(), seed=1):
    """Random points: ``symbols`` in +-[1/4, 2], the parameters of ``free`` (and those
    with no value) in [1/2, 3], the others at their values, derived ones from their
    definitions; kept where each of ``musts`` is defined and every drop is off 0."""
    rng, out = random.Random(seed), []
    derived = {problem.symbols[k]: e for k, e in problem.expressions.items()
               if isinstance(e, sympy.Basic) and e.free_symbols}
    for _ in range(10 * SAMPLES):
        p = {s: (sympy.Rational(rng.randint(50, 300), 100) if s in free or n not in problem.values
                 else problem.values[n]) for n, s in problem.symbols.items()}
        for _ in range(len(derived)):
            p.update({s: e.xreplace(p) for s, e in derived.items()})
        p.update({s: sympy.Rational(rng.choice((-1, 1)) * rng.randint(25, 200), 100)
                  for s in symbols})
        p[TIME] = sympy.Rational(rng.randint(25, 300), 100)
        if all(real_value(e, p) is not None for e in musts) and all(
                abs(real_value(d, p) or 0) > 1e-2 for d in drops):
            out.append(p)
            if len(out) == SAMPLES:
                return out
    raise ProblemError("the model is defined at too few random states to check the answer")


def _terms(e):      # the terms of a sum, products over sums multiplied out
    return [b for a in sympy.Add.make_args(e)
            for b in sympy.Add.make_args(sympy.expand_mul(a, deep=False)) if b != 0]


def _values(exprs, points):
    return [[real_value(e, p) for p in points] for e in exprs]


def _holds(residual, terms, points):
    """Whether ``residual`` is 0 at every point, to IDENTITY_RTOL of its terms' size."""
    for p, col in zip(points, zip(*_values(terms, points))):
        r = real_value(residual, p)
        if r is None or None in col or abs(r) > IDENTITY_RTOL * sum(map(abs, col)):
            return False
    return True


# --- comparing terms ----------------------------------------------------------------

def _kind(a, b):
    """How one term's values compare with another's: same, sign, switch (the same size,
    the sign not always), a constant ratio, or None."""
    if None in a or None in b or 0 in b:
        return None
    r = [x / y for x, y in zip(a, b)]
    near = lambda u, v: abs(u - v) <= 1e-8 * max(abs(u), abs(v))  # noqa: E731
    if all(near(x, r[0]) for x in r):
        return "same" if near(r[0], 1) else "sign" if near(r[0], -1) else r[0]
    return "switch" if all(near(abs(x), abs(r[0])) for x in r) else None


def _pairs(mine, right):
    """(pairs (i, j, kind) of the student's terms with the right ones, extra, missing)."""
    kinds = {(i, j): _kind(a, b) for i, a in enumerate(mine) for j, b in enumerate(right)}
    rank = {"same": 0, "sign": 1, "switch": 2}
    used, pairs = (set(), set()), []
    for (i, j), k in sorted(((ij, k) for ij, k in kinds.items() if k is not None),
                            key=lambda item: rank.get(str(item[1]), 3)):
        if i not in used[0] and j not in used[1]:
            pairs.append((i, j, k))
            used[0].add(i)
            used[1].add(j)
    return (pairs, [i for i in range(len(mine)) if i not in used[0]],
            [j for j in range(len(right)) if j not in used[1]])


def _var(e, params):
    part = sympy.Mul(*[f for f in sympy.Mul.make_args(e) if f.free_symbols - params])
    return shown(part) if part != 1 else "a constant"


_SAY = {     # what differs: (finding kind, message, hint)
    "symbolic": ("symbolic", "In {place}, the term {m} has the right value with the problem's "
                 "numbers, but not the right formula in its symbols: it should be {q}.",
                 "In {place}, the term in {v} is not the right formula."),
    "sign": ("sign", "In {place}, the term {m} has the wrong sign: it should be {q}.",
             "In {place}, the term in {v} has the wrong sign."),
    "switch": ("sign", "In {place}, the term {m} has the wrong sign for some of the motion: it "
               "should be {q}.", "In {place}, the term in {v} has the wrong sign at times."),
    "scale": ("coefficient", "In {place}, the term {m} should be {q}.",
              "In {place}, the coefficient of {v} is wrong."),
    "extra": ("extra_term", "In {place}, the term {m} should not be there.",
              "In {place}, the term in {v} should not be there."),
    "missing": ("missing_term", "{Place} is missing the term {q}.",
                "{Place} is missing a term in {v}."),
}


def _term_findings(mine, right, values, place, params, formulas=None):
    """What differs between the student's terms and the right ones, paired by their values
    at the points, ``values[0]``; with ``values[1]`` (random parameters) too, the pairs the
    second set tells apart are the symbolic findings. ``formulas``: the right ones in symbols."""
    (mv, rv), again = values[0], values[1:]
    im, jr = ([i for i, v in enumerate(vals) if any(x is None or abs(x) > 1e-30 for x in v)]
              for vals in (mv, rv))
    pairs, extra, missing = _pairs([mv[i] for i in im], [rv[j] for j in jr])
    items = [("scale" if not isinstance(k, str) else k, im[i], jr[j]) for i, j, k in pairs]
    if again:
        items = [("symbolic" if _kind(again[0][0][i], again[0][1][j]) != "same" else k, i, j)
                 for k, i, j in items]
    items = [item for item in items if item[0] != "same"]
    items += [("extra", im[i], None) for i in extra] + [("missing", None, jr[j]) for j in missing]
    out = []
    for what, i, j in items:
        kind, message, hint = _SAY[what]
        q = "0" if j is None else shown(right[j])
        that = q + (f", that is {shown(formulas[j])}" if j is not None and formulas
                    and shown(formulas[j]) != q else "")
        words = dict(place=place, Place=place[0].upper() + place[1:], q=that,
                     m="0" if i is None else shown(mine[i]),
                     v=_var(right[j] if j is not None else mine[i], params))
        out.append(Finding(kind, message.format(**words), words["v"], q, words["m"],
                           hint=hint.format(**words)))
    return out


# --- the ODE ------------------------------------------------------------------------

def _symbolize(expr, rename):
    """Each variable of t and its derivatives as symbols y, y', y'' (F_F written F)."""
    rep = {}
    for d in expr.atoms(sympy.Derivative):
        if isinstance(d.expr, AppliedUndef):
            name = d.expr.func.__name__
            rep[d] = _jet(rename.get(name, name), sum(c for _, c in d.variable_count))
    for fn in expr.atoms(AppliedUndef):
        rep.setdefault(fn, _jet(rename.get(fn.func.__name__, fn.func.__name__), 0))
    return expr.xreplace(rep)


def _output(problem, model, name):
    """(y in the states, {a displacement added as a state: its rate}): a displacement is
    its element's T-type state over its slope where one moves with it (x_M = F_K/K)."""
    by, slide = {s.name: e for s, e in model.variables.items()}, _sliding(model)
    if name in _delivered(problem):
        return model.inputs[_delivered(problem)[name]], {}
    if name in by:
        return by[name].xreplace(slide), {}
    letter, _, el = name.partition("_")
    rate = by.get(getattr(problem.element(el), "across", None))
    if letter not in ("x", "theta") or rate is None:
        raise ProblemError(f"the output {name!r} is not a variable of this nonlinear model",
                           file=problem.file, key="--output")
    moving = set(model.states) | set(model.inputs.values()) | set(slide)
    for s in model.states:
        c = sympy.cancel(model.f[s] / rate)
        if c != 0 and not c.free_symbols & moving:
            return s / c, {}
    return _jet(name, 0), {_jet(name, 0): rate}


def _lie(g, f, inputs, top):
    out = sum((sympy.diff(g, x) * r for x, r in f.items()), sympy.S.Zero)
    for u, k in itertools.product(inputs, range(top + 1)):
        if g.has(_jet(u, k)):
            out += sympy.diff(g, _jet(u, k)) * _jet(u, k + 1)
    return out


def _needed(lie, states, point):
    import numpy as np
    J = np.array([[real_value(sympy.diff(e, x), point) or 0.0 for x in states]
                  for e in lie[:len(states)]], dtype=float)
    return int(np.linalg.matrix_rank(J, tol=1e-9 * max(1.0, float(np.abs(J).max()))))


def _reference(y, lie, r, states):
    """``y^(r) - g(y, ..., y^(r-1), u)``, where y..y^(r-1) give the states linearly; or None."""
    ys = [sympy.Dummy() for _ in range(r)]        # (y itself may be a state)
    eqs = [z - e for z, e in zip(ys, lie)]
    unknown = [x for x in states if any(e.has(x) for e in eqs)]
    if len(unknown) != r or any(sympy.diff(e, x).has(*unknown) for e in eqs for x in unknown):
        return None
    sol = sympy.solve(eqs, unknown, dict=True)
    top = lie[r].xreplace(sol[0]) if len(sol) == 1 else None
    if top is None or top.has(*states):
        return None
    return _jet(y, r) - top.xreplace({z: _jet(y, k) for k, z in enumerate(ys)})


def check_nonlinear_ode(problem, output, text):
    """Check a hand-derived ODE of ``output`` for a nonlinear problem (see the module)."""
    model, vocab = model_of(problem), vocabulary(problem, output)
    expr, unknown = read_answer(lambda extra: parse_ode(
        text, vocab.symbols, vocab.functions + extra, aliases=vocab.aliases, where="the ODE",
        operator="D"))
    verdict = lambda fs, notes=(): NonlinearVerdict(output, "ode", fs, None, notes)  # noqa: E731
    if unknown:
        return verdict(unknown_findings(unknown, vocab))
    expr = expr.xreplace(vocab.definitions)
    check_numbers(expr, problem, "the ODE")
    rename, inputs = _delivered(problem), list(model.inputs)
    used = {f.func.__name__ for f in expr.atoms(AppliedUndef)}
    others = [n for n in vocab.functions if n in used - {output, *inputs, *rename}]
    if output not in used:
        return verdict(_wrong_output(problem, output, text, others))
    springs = spring_states(problem, model)
    if others:
        return verdict([Finding(
            "extra_term", f"Your ODE still contains {n}: eliminate it, so that only {output}, "
            "its derivatives and the inputs remain" + (f" ({n} = {springs[n][1]})."
                                                       if n in springs else "."),
            term=n, given=n) for n in others])
    h, added = _output(problem, model, output)
    f = {**{x: model.f[x].xreplace(_sliding(model)) for x in model.states}, **added}
    states, R = list(f), _symbolize(expr, rename)
    n = max(k for k in range(11) if R.has(_jet(output, k)))
    top = max(min(n, len(states) + 1), len(states))     # past it: an order finding below
    lie = [h]
    for _ in range(top):
        lie.append(_lie(lie[-1], f, inputs, top))
    if inputs and not used & {*inputs, *rename}:    # "= 2": the inputs' own functions of t
        signal = {_jet(s.name, k): sympy.diff(s.input.smooth_part(), TIME, k)
                  for s in problem.sources for k in range(top + 2)}
        lie = [e.xreplace(signal) for e in lie]
    sub = {_jet(output, k): e for k, e in enumerate(lie)}
    syms = [*states, *(_jet(u, k) for u in inputs for k in range(top + 2))]
    written = expr.free_symbols & set(problem.symbols.values())
    drops = [slip_velocity(fr) for fr in model.frictions]
    numbers = _points(problem, syms, lie, set(), drops)
    formulas = _points(problem, syms, lie, written, drops, seed=2) if written else numbers
    r = _needed(lie, states, numbers[0])
    Rs, terms = R.xreplace(sub), [t.xreplace(sub) for t in _terms(R)]
    exact = sympy.count_ops(Rs) <= 300 and sympy.expand(Rs) == 0
    holds = [exact or _holds(Rs, terms, pts) for pts in (numbers, formulas)]
    names = ", ".join(x.name for x in states)
    if holds[0] and n > r:
        return verdict([Finding("order", f"Your ODE holds, but it is of order {n} in {output}; "
                                f"{output} needs {r} of the states ({names}), so the lowest-order "
                                f"ODE, of order {r}, is the answer: do not differentiate it.",
                                term=output + "'" * r, expected=str(r), given=str(n))])
    if n != r:
        return verdict([Finding("order", f"Your ODE is of order {n} in {output}; the right one "
                                f"is of order {r} ({output} needs {r} of the states: {names}).",
                                term=output + "'" * r, expected=str(r), given=str(n))])
    lead = sympy.diff(R, _jet(output, n))
    if all(holds):
        c = [real_value(lead.xreplace(sub), p) for p in numbers]
        if None in c or abs(c[0]) < 1e-12 or any(abs(x - c[0]) > 1e-9 * abs(c[0]) for x in c):
            return verdict([Finding("coefficient", f"Your ODE holds only as the right one times "
                                    f"{shown(lead)}, the factor of {output + chr(39) * n}, which "
                                    "is not a nonzero constant.", term=output + "'" * n,
                                    hint="Your ODE has a factor that is not a constant.")])
        return verdict([], _friction_notes(model))
    ref = _reference(output, lie, r, states)
    found, params = [], set(problem.symbols.values())
    if ref is not None and not lead.free_symbols - params:
        right = sorted(_terms(ref), key=lambda q: not q.has(_jet(output, r)))
        unwritten = {s: v for s, v in problem.substitutions.items() if s not in written}
        show = [(lead * q).xreplace(unwritten) for q in right]
        values = [(_values(terms, p), _values([(lead * q).xreplace(sub) for q in right], p))
                  for p in ([numbers, formulas] if holds[0] else [numbers])]
        found = _term_findings(_terms(R), show, values, "your ODE (every term on the left of =)",
                               params, [lead * q for q in right])
    if not found:
        p = next(p for p in (formulas if holds[0] else numbers) if not _holds(Rs, terms, [p]))
        at = ", ".join(f"{s} = {float(p[s]):.4g}" for s in [*states, *map(_jet, inputs, [0] * 9)])
        found = [Finding("symbolic" if holds[0] else "coefficient",
                         f"Your ODE does not hold along the motion{' in the symbols' * holds[0]}: "
                         f"at {at}, its two sides differ by {real_value(Rs, p):.4g}.",
                         hint="Your ODE does not hold.")]
    return verdict(found)


def _wrong_output(problem, output, text, others):
    if len(others) != 1:
        return [Finding("missing_term", f"Your equation does not contain {output}"
                        f"{' but ' * bool(others)}{', '.join(others)}.", term=output,
                        given=", ".join(others) or None)]
    try:
        right = check_nonlinear_ode(problem, others[0], text).correct
    except SymdynError:
        right = False
    note = f" It is the right ODE for {others[0]}, but the question asks for {output}." * right
    return [Finding("wrong_output", f"Your ODE is written for {others[0]}, not for {output}."
                    + note, term=others[0], expected=output, given=others[0])]


# --- the state equations --------------------------------------------------------------

def check_nonlinear_state_equations(problem, text):
    """Check a nonlinear problem's state equations: one for each of the model's states,
    each rate equal to the model's f at random points (see the module)."""
    model, eqs = model_of(problem), read_equations(text)
    names, inputs = output_names(problem.elements), list(model.inputs)
    states = {s.name: s for s in model.states}
    vocab = vocabulary(problem, next((n for n in names if n in states), names[0]))
    rename = {**_delivered(problem), **{s.name: e.name for s, e in model.variables.items()
                                        if e in model.states and s.name != e.name}}
    springs, rows, findings = spring_states(problem, model), {}, []
    verdict = lambda fs, notes=(): NonlinearVerdict(None, "state_equations", fs, None,  # noqa: E731
                                                    notes)
    for i, eq in enumerate(eqs, 1):
        where = f"state equation {i}"
        expr, unknown = read_answer(lambda extra: parse_ode(
            eq, vocab.symbols, list(dict.fromkeys(names + inputs)) + extra, where=where))
        if unknown:
            findings += unknown_findings(unknown, vocab)
            continue
        expr = expr.xreplace(vocab.definitions)
        check_numbers(expr, problem, where)
        ders = {d for d in expr.atoms(sympy.Derivative) if isinstance(d.expr, AppliedUndef)}
        d, lhs = (next(iter(ders)) if len(ders) == 1 else None), sympy.Dummy()
        e = expr.xreplace({d: lhs}) if d is not None else expr
        c = sympy.diff(e, lhs)
        if d is None or d.variable_count[0][1] != 1 or c == 0 or c.has(lhs):
            findings.append(Finding("state_equation", f"State equation {i} is not in state form: "
                                    "it should give the first derivative of one state from the "
                                    "states and the inputs.", term=f"equation {i}", given=eq,
                                    hint=f"State equation {i} is not in state form."))
            continue
        z = rename.get(d.expr.func.__name__, d.expr.func.__name__)
        if z in rows:
            findings.append(Finding("state_equation", f"You wrote two equations for {z}'.",
                                    term=f"{z}'", given=eq))
            continue
        rows[z] = _symbolize(-e.xreplace({lhs: 0}) / c, rename)
    if findings:
        return verdict(findings)
    wrong, params = {}, set(problem.symbols.values())
    for z, rate in rows.items():
        for n in [z, *sorted({s.name for s in rate.free_symbols - params if s != TIME})]:
            if n in springs:
                wrong.setdefault(n, Finding("not_storage", springs[n][0] + ".", term=n, given=n))
            elif n == z and n not in states:
                wrong[n] = Finding("not_storage", f"{n} is not a state of this model: its states "
                                   f"are {', '.join(states)}.", term=n, given=n)
            elif n not in states and n not in inputs and n not in wrong:
                wrong.setdefault(f"{z}: {n}", Finding(
                    "extra_term", f"The equation of {z}' holds {n}, which is no state and no "
                    "input: write it in the states and the inputs.", term=f"{z}': {n}", given=n))
    findings = [*wrong.values()] + [Finding("missing_equation", f"{z} is a state, but there is "
                                            f"no equation for {z}'.", term=z)
                                    for z in states if z not in rows]
    if findings:
        return verdict(findings)
    f = {z: model.f[states[z]].xreplace(_sliding(model)) for z in states}
    written = set().union(*(r.free_symbols for r in rows.values())) & params
    syms, drops = [*model.states, *map(_jet, inputs, [0] * len(inputs))], [
        slip_velocity(r) for r in model.frictions]
    numbers, formulas = (_points(problem, syms, list(f.values()), free, drops, seed=1 + bool(free))
                         for free in (set(), written))
    unwritten = {s: v for s, v in problem.substitutions.items() if s not in written}
    for z in states:
        mine, right = _terms(rows[z]), _terms(f[z])
        exact = sympy.expand(rows[z] - f[z]) == 0
        ok = [exact or _holds(rows[z] - f[z], mine + right, pts) for pts in (numbers, formulas)]
        if all(ok):
            continue
        values = [(_values(mine, p), _values(right, p))
                  for p in ([numbers, formulas] if ok[0] else [numbers])]
        findings += _term_findings(mine, [q.xreplace(unwritten) for q in right], values,
                                   f"the equation of {z}'", params, right) or [Finding(
            "symbolic" if ok[0] else "state_equation", f"The equation of {z}' is wrong: it "
            f"should be {z}' = {shown(f[z].xreplace(unwritten))}.", term=f"{z}'",
            expected=shown(f[z]), given=shown(rows[z]), hint=f"The equation of {z}' is wrong.")]
    return verdict(findings, () if findings else _friction_notes(model))
