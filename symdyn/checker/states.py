"""Checking a student's set of state variables (``symdyn check --states "v_M, F_K"``).

Any set that a normal tree gives is right: as many variables as the order, each the
across variable of an A-type (mass, capacitor...) or the through variable of a T-type
(spring, inductor...), none fixed by an input and all independent of each other (their
rows ``C`` in the engine's states are independent; :mod:`symdyn.checker.storage`).
A dependent one is explained from the graph.

>>> from symdyn.model.problem import problem_from_dict
>>> p = problem_from_dict({"parameters": {"M": 5, "b": 2, "K": 3, "F": 1}, "element": [
...     {"kind": "force_source", "name": "F", "nodes": ["g", "1"], "input": "step"},
...     {"kind": "mass", "name": "M", "nodes": ["1"]},
...     {"kind": "spring", "name": "K", "nodes": ["1", "g"]},
...     {"kind": "damper", "name": "b", "nodes": ["1", "g"]}]})
>>> check_states(p, "F_K, v_M").text()
'correct'
>>> [f.kind for f in check_states(p, "v_M, v_b").findings]
['not_storage']
"""

from __future__ import annotations

import difflib
import re

import sympy

from ..errors import ExpressionError
from ..model.domains import KINDS, Role
from ..model.problem import output_names
from .storage import generic_values, relation_text, structure
from .verdict import Finding, Verdict

__all__ = ["check_states", "read_names", "state_findings"]

_NAME = re.compile(r"[A-Za-z][A-Za-z0-9]*(?:_[A-Za-z0-9]+)*\Z")
_MAX_NAMES = 50


def read_names(text, what="the state variables"):
    """The names of a comma-separated list (``"v_M, F_K"``, ``"[v_M; F_K]"``, ``x = (...)``).

    Raises
    ------
    ExpressionError
        For a text that is no such list.
    """
    s = str(text).strip()
    if len(s) > 2000:
        raise ExpressionError(f"{what}: the text is longer than 2000 characters")
    s = re.sub(r"^[A-Za-z]\s*=\s*", "", s).strip()
    if s[:1] in "[({" and s[-1:] in "])}":
        s = s[1:-1]
    parts = [p.strip() for p in re.split(r"[,;]|\s+", s) if p.strip()]
    parts = [p[:-3] if p.endswith("(t)") else p for p in parts]
    if not parts:
        raise ExpressionError(f"{what}: no names given (write e.g. \"v_M, F_K\")")
    if len(parts) > _MAX_NAMES:
        raise ExpressionError(f"{what}: more than {_MAX_NAMES} names")
    for p in parts:
        if not _NAME.match(p):
            raise ExpressionError(f"{what}: {p[:40]!r} is not a variable name "
                                  "(write names such as v_M, F_K separated by commas)")
    return parts


def _unknown(name, names):
    near = difflib.get_close_matches(name, names, n=1, cutoff=0.7)
    near = [n for n in names if n.lower() == name.lower()] or near
    return Finding("unknown_name", f"{name!r} is not a variable of this problem."
                   + (f" Did you mean {near[0]}?" if near else "")
                   + f" Its variables: {', '.join(names)}.", term=name, given=name)


def _storage_rule(problem):
    kinds = {e.kind for e in problem.elements}
    a = sorted({KINDS[k].word for k in kinds if k in KINDS and KINDS[k].role == Role.A})
    t = sorted({KINDS[k].word for k in kinds if k in KINDS and KINDS[k].role == Role.T})
    parts = ([f"the across variables of the A-type elements ({', '.join(a)})"] * bool(a)
             + [f"the through variables of the T-type elements ({', '.join(t)})"] * bool(t))
    return " and ".join(parts) or "the variables of energy-storage elements"


def check_states(problem, text):
    """Check a student's choice of state variables (any normal tree's set is right)."""
    given = read_names(text)
    st = structure(problem)
    return Verdict(None, "states", state_findings(problem, given, st))


def state_findings(problem, given, st):
    """The findings on the state variables ``given`` (names), with ``st`` the problem's
    :class:`~symdyn.checker.storage.Structure`."""
    names = output_names(problem.elements)
    findings, seen, chosen = [], set(), []
    for name in given:
        if name not in names:
            findings.append(_unknown(name, names))
        elif name in seen:
            findings.append(Finding("dependent_state", f"You named {name} twice.", term=name,
                                    given=name))
        elif name not in st.storage:
            disp = name.split("_", 1)[0] in {e.domain.displacement for e in problem.elements
                                             if not e.is_two_port and e.domain.displacement}
            findings.append(Finding(
                "not_storage", f"{name} is {'a displacement, ' * disp}not an energy-storage "
                "variable: the state variables "
                f"are {_storage_rule(problem)}.", term=name, given=name))
        else:
            chosen.append(name)
        seen.add(name)
    rows = {x: st.row(x) for x in chosen}
    inputs = st.analysis.state_space.inputs
    free = []
    for x in chosen:
        C, D, F = rows[x]
        if any(v != 0 for v in list(D) + list(F)):
            fixed = [u for u, d, f in zip(inputs, D, F) if d != 0 or f != 0]
            findings.append(Finding(
                "dependent_state", f"{x} is fixed by the input {', '.join(fixed)} "
                f"({relation_text(x, C, D, F, st)}): it is no state.", term=x, given=x))
        else:
            free.append(x)
    values = generic_values(sorted(set().union(*[rows[x][0].free_symbols for x in free]),
                                   key=str))
    basis = []          # independent so far: names
    for x in free:
        M = sympy.Matrix.vstack(*[rows[y][0] for y in basis + [x]]).xreplace(values)
        if M.rank() > len(basis):
            basis.append(x)
            continue
        findings.append(_dependent(x, basis, rows, st, values))
    n = st.order
    if not findings and len(basis) < n:
        more = [x for x in st.states if sympy.Matrix.vstack(
            *[rows[y][0] for y in basis] + [st.row(x)[0]]).xreplace(values).rank() > len(basis)]
        missing = n - len(basis)
        findings.append(Finding(
            "missing_state", f"The system is of order {n}: it needs {n} state variables, you "
            f"named {len(basis)}. " + (f"Add {missing} independent of yours, e.g. "
                                       f"{', '.join(more[:missing])}." if more else ""),
            term="states", expected=str(n), given=str(len(basis)),
            hint=f"You named {len(basis)} state variables; the system needs more."))
    return findings


def _dependent(x, basis, rows, st, values):
    """The finding for ``x``, a combination of the states in ``basis``."""
    C = sympy.Matrix.vstack(*[rows[y][0] for y in basis]) if basis else None
    why = st.why_dependent(x)
    partner = next((y for y in basis if st.why_dependent(y)), None)
    if why is None and partner is not None:
        why = st.why_dependent(partner)
    rel = ""
    if C is not None:
        try:        # x = a . basis, exactly in the symbols
            a = C.T.solve(rows[x][0].T)
            rel = relation_text(x, list(a), [], [], st, states=basis)
        except (ValueError, sympy.matrices.common.NonInvertibleMatrixError):
            rel = ""
    text = f"{x} is not independent of {', '.join(basis)}"
    text += f": {why}." if why else (f" ({rel}): it is no independent state." if rel else
                                     ": it is no independent state.")
    return Finding("dependent_state", text, term=x, given=x,
                   hint=f"{x} is not independent of your other state variables.")
