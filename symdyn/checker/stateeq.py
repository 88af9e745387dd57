"""Checking hand-derived state equations (``--state-equations "v_M' = ...; F_K' = ..."``).

The equations are separated by ``;`` or new lines, each of the first order in one state
(``v_M' = (F - b*v_M - F_K)/M``, ``M*dv_M/dt = F - b*v_M - F_K``), with the states and
the inputs (and an input's derivative, for dependent storage) on the right. The student's
states are the variables differentiated (and any other storage variable the right sides
hold); they must be a valid set (:func:`symdyn.checker.states.state_findings`): any set
that a normal tree gives. With ``z = T x`` the student's states in the engine's ``x``
(their rows ``C``), the right equations are ``z' = T A T^-1 z + T B u + T E u'``; each
row is compared term by term, so that any valid choice of states is checked in its own
variables.
"""

from __future__ import annotations

import re

import sympy

from ..errors import ExpressionError
from ..model.domains import Role
from ..model.problem import output_names
from ..parsing.expressions import linear_terms, parse_ode
from .states import state_findings
from .storage import structure
from .verdict import (Finding, Verdict, check_numbers, read_answer, same_function,
                      unknown_findings, vocabulary)

__all__ = ["check_state_equations", "read_equations"]

_MAX_EQUATIONS = 30


def read_equations(text):
    """The equations of ``text``, split at ``;`` and new lines.

    Raises
    ------
    ExpressionError
    """
    if not isinstance(text, str) or len(text) > 10_000:
        raise ExpressionError("the state equations: expected a text of at most 10000 characters")
    eqs = [e.strip() for e in re.split(r"[;\n]", text) if e.strip()]
    if not eqs:
        raise ExpressionError("the state equations: none given (write e.g. "
                              "\"v_M' = (F - b*v_M - F_K)/M; F_K' = K*v_M\")")
    if len(eqs) > _MAX_EQUATIONS:
        raise ExpressionError(f"the state equations: more than {_MAX_EQUATIONS} equations")
    return eqs


def _show(c, name):
    c = sympy.factor_terms(c)
    if c == 1:
        return name
    if c == -1:
        return f"-{name}"
    return f"({c})*{name}" if c.is_Add else f"{c}*{name}"


def check_state_equations(problem, text):
    """Check state equations in the student's own choice of states."""
    eqs = read_equations(text)
    names = output_names(problem.elements)
    inputs = [s.name for s in problem.sources]
    st = structure(problem)
    vocab = vocabulary(problem, st.states[0] if st.states else names[0])
    functions = list(dict.fromkeys(names + inputs))
    delivered = {(s.through if s.role == Role.THROUGH_SOURCE else s.across): s.name
                 for s in problem.sources}
    rows, findings, order = {}, [], []      # state -> {(name, k): coefficient on the right}
    for i, eq in enumerate(eqs, 1):
        where = f"state equation {i}"
        expr, unknown = read_answer(lambda extra: parse_ode(
            eq, vocab.symbols, functions + extra, where=where))
        if unknown:
            findings += unknown_findings(unknown, vocab)
            continue
        expr = expr.xreplace(vocab.definitions)
        check_numbers(expr, problem, where)
        try:
            terms = linear_terms(expr, functions)
        except ExpressionError:
            findings.append(Finding("not_linear", f"State equation {i} is not linear: a state "
                                    "equation adds the states and inputs, each times a "
                                    "constant.", term=f"equation {i}"))
            continue
        derivs = [(n, k) for (n, k) in terms if n is not None and n not in inputs and k >= 1]
        if len(derivs) != 1 or derivs[0][1] != 1:
            findings.append(Finding(
                "state_equation", f"State equation {i} is not in state form: it should give "
                "the first derivative of one state variable from the states and the inputs "
                f"(it has {', '.join(f'{n}' + chr(39) * k for n, k in derivs) or 'none'}).",
                term=f"equation {i}", given=eq))
            continue
        (z, _), = derivs
        c = terms.pop((z, 1))
        if z in rows:
            findings.append(Finding("state_equation", f"You wrote two equations for {z}'.",
                                    term=f"{z}'", given=eq))
            continue
        row = {}
        for (n, k), v in terms.items():     # F_F of a force source F is F itself
            key = (delivered.get(n, n), k)
            row[key] = row.get(key, 0) + sympy.cancel(-v / c)
        rows[z] = {key: v for key, v in row.items() if v != 0}
        order.append(z)
    if findings:
        return Verdict(None, "state_equations", findings)
    # the student's states: the variables differentiated, and storage on the right
    states = list(order)
    for z in order:
        for (n, k) in rows[z]:
            if n is not None and n not in inputs and n not in states and n in st.storage:
                states.append(n)
    bad = state_findings(problem, states, st)
    if bad:
        return Verdict(None, "state_equations", bad)
    findings += [Finding("missing_equation", f"{z} is a state (your equations use it), but "
                         f"there is no equation for {z}'.", term=z)
                 for z in states if z not in rows]
    for z in order:
        extra = [n for (n, k) in rows[z] if n is not None and n not in states and n not in inputs]
        findings += [Finding("extra_term", f"The equation of {z}' holds {n}, which is no state "
                             "and no input: write it in the states and the inputs.",
                             term=f"{z}': {n}", given=n) for n in dict.fromkeys(extra)]
        rest = rows[z].get((None, 0), 0)
        if rest != 0:
            findings.append(Finding("extra_term", f"The equation of {z}' holds the term {rest}, "
                                    "which is no state and no input.", term=f"{z}': {rest}",
                                    given=str(rest)))
    if findings:
        return Verdict(None, "state_equations", findings)
    used = set().union(*[c.free_symbols for r in rows.values() for c in r.values()])
    subs = {s: v for s, v in problem.substitutions.items() if s not in used}
    right = _right(st, states)
    ss_inputs = st.analysis.state_space.inputs
    for i, z in enumerate(states):
        want = {}
        for j, w in enumerate(states):
            want[(w, 0)] = right[0][i, j]
        for j, u in enumerate(ss_inputs):
            want[(u, 0)] = right[1][i, j]
            want[(u, 1)] = right[2][i, j]
        findings += _row_findings(z, rows[z], want, subs)
    return Verdict(None, "state_equations", findings)


def _right(st, states):
    """``T A T^-1, T B, T E`` in the student's ``states``."""
    ss = st.analysis.state_space
    T = sympy.Matrix.vstack(*[st.row(z)[0] for z in states])
    Ti = T.inv()
    simp = lambda M: M.applyfunc(sympy.cancel)  # noqa: E731
    return simp(T * ss.A * Ti), simp(T * ss.B), simp(T * ss.E)


def _row_findings(z, mine, want, subs):
    out = []
    for key in list(dict.fromkeys([*want, *mine])):
        name, k = key
        formula = want.get(key, sympy.S.Zero)
        g, x = mine.get(key, sympy.S.Zero), sympy.cancel(formula.xreplace(subs))
        if same_function(g, x):
            continue
        label = name + "'" * k
        that = "" if same_function(formula, x) else f", that is {_show(formula, label)}"
        term = f"{z}': {label}"
        where = f"In the equation of {z}', the term in {label}"
        if x == 0:
            out.append(Finding("extra_term", f"{where}, {_show(g, label)}, should not be there.",
                               term=term, expected="0", given=str(g),
                               hint=f"In the equation of {z}', the term in {label} should not "
                               "be there."))
        elif g == 0:
            out.append(Finding("missing_term", f"The equation of {z}' is missing the term "
                               f"{_show(x, label)}{that}.", term=term, expected=str(x), given="0",
                               hint=f"The equation of {z}' is missing a term in {label}."))
        elif same_function(g, -x):
            out.append(Finding("sign", f"{where} has the wrong sign: it should be "
                               f"{_show(x, label)}{that}, not {_show(g, label)}.", term=term,
                               expected=str(x), given=str(g),
                               hint=f"{where} has the wrong sign."))
        else:
            out.append(Finding("state_equation", f"{where} is {_show(g, label)}; it should be "
                               f"{_show(x, label)}{that}.", term=term, expected=str(x),
                               given=str(g),
                               hint=f"{where} is wrong."))
    return out
