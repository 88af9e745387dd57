"""Checking hand-derived initial values (``--initial "v_M(0+) = 0, v_M'(0+) = F/M"``).

Any subset of values at ``0+`` (or ``0-``) of the output and its derivatives, or of any
other variable of the problem, comma-separated: ``y(0+)``, ``y'(0+)``, ``y''(0^+)``,
``dy/dt(0+)``. The engine's values come from the state at 0- and the state equations
(:mod:`symdyn.solution.prestate`, :mod:`symdyn.solution.initial`), with the symbols
kept; a wrong value is explained from the same structure: a state that an impulse
makes jump (its momentum), an output that holds the input directly (``y = C x + D u``:
it jumps with a step, e.g. the force through a damper driven by a velocity source),
a variable that only follows the states and so cannot jump, or a derivative that the
state equations give at 0+.
"""

from __future__ import annotations

import re

import sympy

from ..derivation.analysis import analyze
from ..errors import ExpressionError
from ..model.domains import KINDS, Role
from ..model.problem import output_names
from ..parsing.expressions import TIME, parse_ode
from ..solution.exppoly import at_zero_plus
from ..solution.initial import initial_values, numeric_system
from ..solution.prestate import prestate
from .verdict import (Finding, Verdict, check_numbers, read_answer, same_function,
                      unknown_findings, vocabulary)

__all__ = ["check_initial", "read_initial"]

_NAME = r"[A-Za-z][A-Za-z0-9]*(?:_[A-Za-z0-9]+)*"
_AT = r"\(\s*0\s*(?:\^\s*)?(?:_\s*)?(?:\{\s*)?([+-])(?:\s*\})?\s*\)"
_PRIME = re.compile(rf"^({_NAME})\s*('*)\s*{_AT}$")
_LEIBNIZ = re.compile(rf"^d\s*(?:\^\s*(\d+))?\s*({_NAME})\s*/\s*dt\s*(?:\^\s*(\d+))?\s*{_AT}$")
#: What an impulse's area becomes in an A-type (a through impulse) and a T-type (an
#: across impulse), by domain.
_STORED_A = {"translational": "momentum", "rotational": "angular momentum",
             "electrical": "charge", "fluid": "volume", "thermal": "heat"}
_STORED_T = {"translational": "stretch", "rotational": "twist", "electrical": "flux linkage",
             "fluid": "pressure momentum"}
_MAX_ITEMS = 20
_MAX_DERIVATIVE = 8


def _items(text):
    """Split at the commas (and semicolons) outside parentheses."""
    out, depth, cur = [], 0, ""
    for ch in text:
        depth += (ch == "(") - (ch == ")")
        if ch in ",;" and depth == 0:
            out.append(cur)
            cur = ""
        else:
            cur += ch
    out.append(cur)
    return [p.strip() for p in out if p.strip()]


def read_initial(text):
    """``[(name, k, side, value text)]`` of ``y^(k)(0side) = value`` items.

    Raises
    ------
    ExpressionError
        For an item that is not of that form.
    """
    if not isinstance(text, str) or len(text) > 2000:
        raise ExpressionError("the initial values: expected a text of at most 2000 characters")
    items = _items(text)
    if not items:
        raise ExpressionError("the initial values: nothing given (write e.g. "
                              "\"v_M(0+) = 0, v_M'(0+) = F/M\")")
    if len(items) > _MAX_ITEMS:
        raise ExpressionError(f"the initial values: more than {_MAX_ITEMS} values")
    out = []
    for item in items:
        lhs, eq, rhs = item.partition("=")
        lhs, rhs = lhs.strip(), rhs.strip()
        m = _PRIME.match(lhs)
        if m:
            name, k, side = m.group(1), len(m.group(2)), m.group(3)
        else:
            m = _LEIBNIZ.match(lhs)
            if not m or (m.group(1) or "1") != (m.group(3) or "1"):
                m = None
            if m is None or not eq or not rhs:
                raise ExpressionError(f"the initial values: {item[:60]!r} is not of the form "
                                      "y(0+) = value, y'(0+) = value or dy/dt(0+) = value")
            name, k, side = m.group(2), int(m.group(1) or 1), m.group(4)
        if not eq or not rhs:
            raise ExpressionError(f"the initial values: {item[:60]!r} has no '= value'")
        if k > _MAX_DERIVATIVE:
            raise ExpressionError(f"the initial values: a derivative of order {k} is too high")
        out.append((name, k, side, rhs))
    return out


def _term(name, k, side="+"):
    return f"{name}{chr(39) * k}(0{side})"


def check_initial(problem, output, text):
    """Check values at 0+ (or 0-) of ``output``, its derivatives and other variables."""
    vocab = vocabulary(problem, output)
    items = read_initial(text)
    names = output_names(problem.elements)
    findings, parsed = [], []
    for name, k, side, rhs in items:
        var = vocab.aliases.get(name, name)
        if var not in names:
            findings += unknown_findings([name], vocab)
            continue
        value, unknown = read_answer(lambda extra: parse_ode(
            rhs, vocab.symbols, extra, where=f"the value of {_term(name, k, side)}"))
        if unknown:
            findings += unknown_findings(unknown, vocab)
            continue
        if value.has(TIME) or value.atoms(sympy.Function):
            raise ExpressionError(f"the value of {_term(name, k, side)}: a value at 0+ is a "
                                  "number or a formula in the parameters (no t, no functions)")
        value = value.xreplace(vocab.definitions)
        check_numbers(value, problem, f"the value of {_term(name, k, side)}")
        parsed.append((var, k, side, value))
    if findings:
        return Verdict(output, "initial", findings)
    wanted = list(dict.fromkeys(v for v, _, _, _ in parsed))
    analysis = analyze(problem, outputs=wanted)
    ps = prestate(analysis)
    engines = {}
    for var in wanted:
        top = max(k for v, k, _, _ in parsed if v == var) + 1
        engines[var] = _Values(analysis, ps, var, top)
    for var, k, side, value in parsed:
        e = engines[var]
        subs = {s: v for s, v in problem.substitutions.items() if s not in value.free_symbols}
        right = (e.after if side == "+" else e.before)[k]
        if same_function(value.xreplace(subs), right.xreplace(subs)):
            continue
        findings.append(e.finding(k, side, value, right, subs))
    return Verdict(output, "initial", findings)


class _Values:
    """One variable's values at 0- and 0+, and the structure behind them."""

    def __init__(self, analysis, ps, var, top):
        self.var, self.problem, self.graph = var, analysis.problem, analysis.graph
        self.engine_states = list(analysis.state_space.states)
        self.out = analysis.output(var)
        self.ns = ns = numeric_system(analysis, ps, self.out, {})
        self.after, self.jumps, self.x_plus = initial_values(ns, top)
        self.after = [sympy.expand(v) for v in self.after]
        self.u_before = list(ns.u_before)
        self.u_plus = [at_zero_plus(u) for u in ns.u]
        before = (ns.C * ns.x0)[0] if ns.states else sympy.S.Zero
        before += sum((ns.D[0, j] * ns.u_before[j] for j in range(len(ns.inputs))),
                      sympy.S.Zero)
        self.before = [sympy.expand(before)]
        rate = (ns.A * ns.x0 + ns.B * sympy.Matrix(ns.u_before)) if ns.states and ns.inputs \
            else (ns.A * ns.x0 if ns.states else None)
        for _ in range(1, top):     # constant inputs before 0: y^(k)(0-) = C A^(k-1) x'(0-)
            self.before.append(sympy.expand((ns.C * rate)[0]) if rate is not None
                               else sympy.S.Zero)
            rate = ns.A * rate if rate is not None else None

    def _state_row(self):
        """``(C, D, F)`` of the variable in the states (its output equation)."""
        ns = self.ns
        return ns.C, ns.D, ns.F

    def _relation(self):
        ns = self.ns
        C, D, F = self._state_row()
        rhs = sum((C[0, i] * sympy.Symbol(x) for i, x in enumerate(ns.states)), sympy.S.Zero)
        rhs += sum((D[0, j] * sympy.Symbol(u) for j, u in enumerate(ns.inputs)), sympy.S.Zero)
        rhs += sum((F[0, j] * sympy.Symbol(f"{u}'") for j, u in enumerate(ns.inputs)),
                   sympy.S.Zero)
        return f"{self.var} = {sympy.factor_terms(rhs)}"

    def _why_value(self, subs):
        """Why y(0+) is what it is: jumps of the states, direct input terms, or neither."""
        ns, var = self.ns, self.var
        C, D, F = self._state_row()
        parts = []
        is_state = var in self.engine_states
        for j in self.jumps:
            i = ns.states.index(j.variable)
            if C[0, i] == 0:
                continue
            src = j.source
            how = (f"the impulse of {src} at t = 0 changes {j.variable} at once: its area goes "
                   f"into {self._stored(j.variable)}, so {j.variable} jumps "
                   f"from {j.before} to {j.after}" if j.cause == "impulse" else
                   f"the step of {src} reaches {j.variable} through a derivative of the input "
                   f"(dependent storage: x' = A x + B u + E u'), so {j.variable} jumps from "
                   f"{j.before} to {j.after}")
            parts.append(how)
        direct = [(u, D[0, k]) for k, u in enumerate(ns.inputs)
                  if D[0, k] != 0 and sympy.expand(self.u_plus[k] - self.u_before[k]) != 0]
        if direct:
            el = self.out.of_element
            word = KINDS[self.problem.element(el).kind].word if el and \
                self.problem.element(el).kind in KINDS else "element"
            us = ", ".join(u for u, _ in direct)
            parts.append(f"{self._relation()} holds the input {us} itself (no energy storage "
                         f"between the source {us} and the {word} {el}): when {us} steps at "
                         f"t = 0, {var} jumps with it")
        if not parts and self.out.displacement and not direct:
            parts.append(f"{var} is a displacement, the integral of a velocity that stays "
                         f"finite at t = 0: it cannot jump, so {var}(0+) = {var}(0-) = "
                         f"{self.before[0]}")
        if not parts:
            what = ("an energy-storage variable (a state)" if is_state else
                    f"a combination of the states ({self._relation()})")
            parts.append(f"{var} is {what}, and no impulse and no input term reaches it at "
                         f"t = 0: it cannot jump, so {var}(0+) = {var}(0-) = {self.before[0]}")
        return "; ".join(parts)

    def _stored(self, state):
        """What an impulse's area becomes in the storage element of ``state``."""
        for b in self.graph.branches:
            if state in (b.across, b.through) and b.category.is_storage:
                words = _STORED_A if b.category == Role.A else _STORED_T
                what = words.get(b.domain.name, "its stored energy")
                return f"the {what} of {b.element.name}"
        return "its storage"

    def _why_derivative(self, k):
        ns, var = self.ns, self.var
        jumped = "".join(f"{j.variable} jumped from {j.before} to {j.after} at t = 0 (the "
                         f"{'impulse' if j.cause == 'impulse' else 'step'} of {j.source}); "
                         for j in self.jumps if j.variable != var)
        states = ", ".join(f"{x}(0+) = {sympy.expand(v)}" for x, v in zip(ns.states, self.x_plus))
        inputs = ", ".join(f"{u}(0+) = {v}" for u, v in zip(ns.inputs, self.u_plus))
        given = "; ".join(p for p in (states, inputs) if p)
        if k == 1 and ns.states:
            C, D, F = self._state_row()
            X = sympy.Matrix([sympy.Symbol(x) for x in ns.states])
            U = sympy.Matrix([sympy.Symbol(u) for u in ns.inputs]) if ns.inputs else None
            rate = ns.A * X + (ns.B * U if U is not None else sympy.zeros(len(ns.states), 1))
            expr = (C * rate)[0]
            if U is not None:
                expr += sum((D[0, j] * sympy.Symbol(f"{u}'") for j, u in enumerate(ns.inputs)),
                            sympy.S.Zero)
            return (f"{jumped}at t = 0+ the state equations give {var}' = "
                    f"{sympy.factor_terms(expr)}, with {given}")
        return (f"{jumped}it follows from the state equations at t = 0+ (x' = A x + B u, "
                f"differentiated {k - 1} more time{'s' * (k > 2)}), with {given}")

    def finding(self, k, side, value, right, subs):
        term = _term(self.var, k, side)
        took_before = side == "+" and same_function(value.xreplace(subs),
                                                    self.before[k].xreplace(subs))
        if side == "-":
            why = "before t = 0 the system holds its state at 0- and the inputs are constant"
        elif k == 0:
            why = self._why_value(subs)
        else:
            why = self._why_derivative(k)
        note = f" (you gave its value at 0-, {self.before[k]})" if took_before and \
            not same_function(self.before[k], right) else ""
        kind = ("jump", "initial_slope")[k] if k < 2 else "initial_derivative"
        return Finding(kind, f"{term} is {right}, not {value}{note}: {why}.", term=term,
                       expected=str(right), given=str(value),
                       hint=f"{term} is wrong: " + ("think about what happens to the storage "
                                                    "elements and the input at t = 0."
                                                    if k == 0 else
                                                    "use the state equations at t = 0+."))
