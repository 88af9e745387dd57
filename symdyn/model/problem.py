"""Problem files: TOML in, a validated :class:`Problem` out.

The format is fixed by DESIGN §2. Validation reports every fault at once,
each with the file, the line where it can be found, the element or key,
and what is wrong.

>>> p = problem_from_dict({
...     "title": "RC", "parameters": {"R": 2, "C": "1/4", "V": 1},
...     "element": [
...         {"kind": "voltage_source", "name": "V", "nodes": ["g", "1"], "input": "step"},
...         {"kind": "resistor", "name": "R", "nodes": ["1", "2"]},
...         {"kind": "capacitor", "name": "C", "nodes": ["2"]}],
...     "solve": {"outputs": ["v_C"]}})
>>> [e.name for e in p.elements], p.values["C"]
(['V', 'R', 'C'], 1/4)
"""

from __future__ import annotations

import difflib
import math
import os
import re
import stat
import tomllib
from dataclasses import dataclass, field, replace
from functools import cached_property
from pathlib import Path

import sympy

from .domains import DOMAINS, GROUND_NAMES, KINDS, Role, is_ground
from .elements import Input, Passive, Source, TwoPort
from ..errors import ExpressionError, ProblemError, ProblemErrors
from ..parsing.bounds import input_cost
from ..parsing.expressions import MAX_NODES, TIME, parse_expression, plain_index
from .locator import Locator
from .numbers import MAX_MAGNITUDE, MIN_MAGNITUDE, brief, constants, out_of_range, tree_size
from .twoports import FLAG_KEYS, TWO_PORTS, two_port_law

__all__ = ["Problem", "load_problem", "problem_from_dict", "ProblemBuilder",
           "INPUT_SHAPES", "MAX_FILE_SIZE", "MAX_ELEMENTS", "MAX_FAULTS", "MIN_MAGNITUDE",
           "MAX_MAGNITUDE", "RESERVED_NAMES"]

INPUT_SHAPES = ("step", "impulse", "ramp", "sin", "cos", "exp", "constant", "expression")
TOP_KEYS = ("title", "statement", "parameters", "element", "initial", "solve")
SOLVE_KEYS = ("outputs", "t_end")
COMMON_KEYS = ("kind", "name", "nodes", "value", "description")
SOURCE_KEYS = ("kind", "name", "nodes", "input", "amplitude", "frequency", "rate",
               "expression", "description")
MAX_FILE_SIZE = 1_000_000
MAX_ELEMENTS = 400
#: Most faults listed (a line more says how many were left out).
MAX_FAULTS = 50
_IDENT = re.compile(r"[A-Za-z][A-Za-z0-9_]*")      # fullmatch: no "M\n"
#: Names no problem may declare: ``t`` is the time of every expression.
RESERVED_NAMES = ("t",)


@dataclass(frozen=True)
class Problem:
    """A validated problem: what the file says, with expressions parsed.

    ``symbols`` maps every declared name (parameters and element names used
    as values) to its sympy symbol; ``values`` maps parameter names to
    their numeric values (only those that have one).
    """

    title: str
    statement: str
    elements: tuple
    symbols: dict
    values: dict
    initial: dict
    outputs: tuple
    t_end: sympy.Expr | None = None
    file: str | None = None
    parameter_order: tuple = ()
    text: str | None = field(default=None, repr=False)

    @property
    def sources(self):
        return tuple(e for e in self.elements if isinstance(e, Source))

    @property
    def substitutions(self):
        """``{Symbol: value}`` for every parameter that has a value."""
        return {self.symbols[k]: v for k, v in self.values.items()}

    def element(self, name):
        for e in self.elements:
            if e.name == name:
                return e
        raise KeyError(name)


def _nearest(word, choices, reader=None):
    if reader is not None and reader.full:      # only counted: no hint looked for
        return None
    m = difflib.get_close_matches(str(word), list(choices), n=1, cutoff=0.6)
    return f"did you mean {m[0]!r}?" if m else None


class _Names(dict):
    """The declared names, with the index the parser uses for ``b_1`` (built
    once for the file, not once per value)."""

    @cached_property
    def plain_index(self):
        return plain_index(self)


class _ProblemReader:
    """Turns the raw dict of a problem file into a Problem, collecting faults."""

    def __init__(self, data, file=None, text=None):
        self.data = data
        self.file = file
        self.text = text
        self.loc = Locator(text)
        self.errors = []
        self.faults = 0         # every fault found; the first MAX_FAULTS are kept
        self._subs = {}         # parameter symbol -> value
        self.skipped = False    # values left unread once MAX_FAULTS faults were found

    def fail(self, message, *, element=None, key=None, line=None, hint=None):
        self.faults += 1
        if len(self.errors) < MAX_FAULTS:
            self.errors.append(ProblemError(message, file=self.file, element=element, key=key,
                                            line=line, hint=hint))

    @property
    def full(self):
        """True once MAX_FAULTS faults are kept: the rest are only counted
        (their lines and hints are not looked for)."""
        return len(self.errors) >= MAX_FAULTS

    # -- expressions --------------------------------------------------------
    def expr(self, raw, *, element=None, key=None, line=None, allow_t=False):
        """Parse a number or an expression string; None (after a fault) if bad."""
        if isinstance(raw, bool):
            self.fail(f"expected a number or an expression, not {raw!r}", element=element,
                      key=key, line=line)
            return None
        if isinstance(raw, int):
            if abs(raw) > 10 ** 30:
                self.fail("the number is too large", element=element, key=key, line=line)
                return None
            return sympy.Integer(raw)
        if isinstance(raw, float):
            if not math.isfinite(raw):
                self.fail(f"the value {raw} is not finite", element=element, key=key, line=line)
                return None
            return sympy.Rational(repr(raw))
        if isinstance(raw, str):
            if self.full:           # refused already: the rest is not read
                self.skipped = True
                return None
            try:
                return parse_expression(raw, self.symbols, allow_t=allow_t)
            except ExpressionError as exc:
                self.fail(f"cannot read {raw!r}: {exc.message}", element=element, key=key,
                          line=line, hint=exc.hint)
                return None
        self.fail(f"expected a number or an expression, not {type(raw).__name__}",
                  element=element, key=key, line=line)
        return None

    def number(self, e, what, *, positive=False, nonzero=False, symbolic=True, element=None,
               key=None, line=None):
        """``e`` with the parameter values put in, when it is a number in range
        (:data:`MIN_MAGNITUDE` to :data:`MAX_MAGNITUDE`, or 0); None after a
        fault. With ``symbolic``, an expression in parameters without values
        is returned as it is."""
        if e is None:
            return None
        num = e.xreplace(self._subs) if self._subs and e.free_symbols else e
        where = dict(element=element, key=key, line=line)
        if num.free_symbols:
            if symbolic:
                return e
            self.fail(f"the {what} must be a number (or an expression in parameters that "
                      f"have values), not {brief(num)}", **where)
            return None
        fault = out_of_range(num, what, positive=positive, nonzero=nonzero)
        if fault:
            self.fail(fault, **where)
            return None
        return num

    # -- the whole file -----------------------------------------------------
    def build(self):
        d = self.data
        if not isinstance(d, dict):
            raise ProblemError("the problem is not a table", file=self.file)
        for k in d:
            if k not in TOP_KEYS:
                self.fail(f"unknown key {k!r}", key=k,
                          line=self.loc.key(None, k) or self.loc.key(k),
                          hint=_nearest(k, TOP_KEYS, self))
        title = d.get("title", "")
        statement = d.get("statement", "")
        for key, val in (("title", title), ("statement", statement)):
            if not isinstance(val, str):
                self.fail("expected a string", key=key, line=self.loc.key(None, key))
        title = title if isinstance(title, str) else ""
        statement = statement if isinstance(statement, str) else ""
        if not title:
            title = Path(self.file).stem if self.file else "Problem"

        raw_elements = d.get("element", [])
        if not isinstance(raw_elements, list) or not all(isinstance(e, dict) for e in raw_elements):
            self.fail("expected [[element]] tables", key="element")
            raw_elements = []
        if not raw_elements:
            self.fail("the problem has no elements", key="element",
                      hint="add [[element]] tables with kind, name and nodes")
        if len(raw_elements) > MAX_ELEMENTS:
            raise ProblemError(f"{len(raw_elements)} elements is more than the limit of "
                               f"{MAX_ELEMENTS}", file=self.file, key="element")

        params = d.get("parameters", {})
        if not isinstance(params, dict):
            self.fail("expected a table of parameters", key="parameters")
            params = {}
        self._symbols(params, raw_elements)
        values = self._values(params)
        self._pv = values
        self._subs = {self.symbols[k]: v for k, v in values.items()}
        elements = self._elements(raw_elements)
        elements = self._check_nodes(elements, raw_elements)
        initial = self._initial(d.get("initial", {}), elements)
        outputs, t_end = self._solve(d.get("solve", {}), elements)
        if self.errors:
            if len(self.errors) == 1:
                raise self.errors[0]
            errors = list(self.errors)
            if self.faults > len(errors) or self.skipped:
                errors.append(ProblemError(f"only the first {MAX_FAULTS} faults are listed",
                                           file=self.file))
            raise ProblemErrors(errors, file=self.file)
        return Problem(title=title, statement=statement, elements=tuple(elements),
                       symbols=dict(self.symbols), values=values, initial=initial,
                       outputs=tuple(outputs), t_end=t_end, file=self.file,
                       parameter_order=tuple(params), text=self.text)

    def _symbols(self, params, raw_elements):
        """Every declared name becomes a plain symbol (never a built-in meaning)."""
        self.symbols = {}
        for name, val in params.items():
            if not _IDENT.fullmatch(str(name)):
                self.fail(f"{name!r} is not a name (letters, digits, underscore, starting "
                          "with a letter)", key=str(name), line=self.loc.key("parameters", name))
                continue
            if name in RESERVED_NAMES:
                self.fail(_reserved(name, "parameter"), key=f"parameters.{name}",
                          line=self.loc.key("parameters", name))
                continue
            positive = not (isinstance(val, (int, float)) and not isinstance(val, bool)
                            and val <= 0)
            self.symbols[name] = sympy.Symbol(name, positive=True) if positive else \
                sympy.Symbol(name, real=True)
        for e in raw_elements:
            name = e.get("name")
            if isinstance(name, str) and _IDENT.fullmatch(name) and name not in self.symbols \
                    and name not in RESERVED_NAMES:
                self.symbols[name] = sympy.Symbol(name, positive=True)
        self.symbols = _Names(self.symbols)

    def _values(self, params):
        """The values of the parameters, each resolved once, in an order where
        a parameter comes after those its value names (a depth-first
        topological order of the dependency graph: linear in the file)."""
        exprs = {}
        for name, raw in params.items():
            if name not in self.symbols:
                continue
            e = self.expr(raw, key=f"parameters.{name}", line=self.loc.key("parameters", name))
            if e is not None:
                exprs[name] = e
        owner = {self.symbols[n]: n for n in exprs}
        deps = {n: [owner[x] for x in sorted(e.free_symbols, key=str) if x in owner]
                for n, e in exprs.items()}
        values, done = {}, set()
        for root in exprs:
            if root in done:
                continue
            stack, active = [(root, iter(deps[root]))], {root}
            while stack:
                name, it = stack[-1]
                nxt = next((d for d in it if d not in done), None)
                if nxt is not None and nxt not in active:
                    stack.append((nxt, iter(deps[nxt])))
                    active.add(nxt)
                    continue
                if nxt is not None:          # a cycle: left without a value
                    continue
                stack.pop()
                active.discard(name)
                done.add(name)
                self._resolve(name, exprs[name], deps[name], values)
        return values

    def _resolve(self, name, e, deps, values):
        """The value of one parameter from those of the parameters it names."""
        key, line = f"parameters.{name}", None
        subs = {self.symbols[d]: values[d] for d in deps if d in values}
        v = e.xreplace(subs) if subs else e
        if v.free_symbols:
            missing = sorted(s.name for s in v.free_symbols)
            if e != self.symbols[name]:
                self.fail(f"the value depends on {', '.join(missing)}, which have no value "
                          "(or depend on each other)", key=key,
                          line=self.loc.key("parameters", name))
            return
        if tree_size(v, MAX_NODES) > MAX_NODES:
            self.fail(f"the value is an expression of more than {MAX_NODES} parts once the "
                      "values of its parameters are put in", key=key,
                      line=self.loc.key("parameters", name))
            return
        fault = out_of_range(v, "value")
        if fault:
            self.fail(fault, key=key, line=line or self.loc.key("parameters", name))
            return
        values[name] = v

    def _elements(self, raw_elements):
        elements = []
        seen = {}
        for i, e in enumerate(raw_elements):
            name = e.get("name")
            label = name if isinstance(name, str) and _IDENT.fullmatch(name) else f"#{i + 1}"
            kind = e.get("kind")
            if not isinstance(name, str) or not _IDENT.fullmatch(name):
                self.fail(f"the name {name!r} is not an identifier (letters, digits, "
                          "underscore, starting with a letter)" if name is not None else
                          "the element has no name", element=label, key="name",
                          line=self.loc.element(i, "name"))
                continue
            if name in RESERVED_NAMES:
                self.fail(_reserved(name, "element"), element=name, key="name",
                          line=self.loc.element(i, "name"))
                continue
            if name in seen:
                self.fail(f"the name {name!r} is used twice (also element {seen[name]})",
                          element=name, key="name", line=self.loc.element(i, "name"))
                continue
            seen[name] = f"#{i + 1}"
            if not isinstance(kind, str) or (kind not in KINDS and kind not in TWO_PORTS):
                self.fail(f"unknown kind {kind!r}", element=name, key="kind",
                          line=self.loc.element(i, "kind"),
                          hint=_nearest(kind, list(KINDS) + list(TWO_PORTS), self))
                continue
            nodes = e.get("nodes")
            nnodes = 4 if kind in TWO_PORTS else ((1, 2) if KINDS[kind].role == Role.A else 2)
            if nodes is None:
                self.fail("the element has no nodes", element=name, key="nodes",
                          line=self.loc.element(i), hint='give nodes = ["1", "g"]')
                continue
            if not (isinstance(nodes, list) and all(isinstance(n, (str, int)) and
                                                    not isinstance(n, bool) for n in nodes)):
                self.fail("nodes must be a list of node names", element=name, key="nodes",
                          line=self.loc.element(i, "nodes"))
                continue
            nodes = tuple(str(n) for n in nodes)
            bad = next((n for n in nodes if is_ground(n)), None)
            if bad is not None:     # g:translational and the like are the grounds' own
                self.fail(f"the node name {bad!r} begins with 'g:', which is kept for the "
                          "grounds of the domains (write g for the ground)", element=name,
                          key="nodes", line=self.loc.element(i, "nodes"))
                continue
            ok = len(nodes) in nnodes if isinstance(nnodes, tuple) else len(nodes) == nnodes
            if not ok:
                want = "1 or 2" if isinstance(nnodes, tuple) else str(nnodes)
                self.fail(f"a {kind} takes {want} nodes, not {len(nodes)}", element=name,
                          key="nodes", line=self.loc.element(i, "nodes"))
                continue
            if kind in TWO_PORTS:
                el = self._two_port(i, name, kind, nodes, e)
            elif KINDS[kind].is_source:
                el = self._source(i, name, kind, nodes, e)
            else:
                el = self._passive(i, name, kind, nodes, e)
            if el is not None:
                elements.append(el)
        return elements

    def _unknown_keys(self, i, name, e, allowed):
        for k in e:
            if k not in allowed:
                self.fail(f"unknown key {k!r}", element=name, key=k,
                          line=self.loc.element(i, k), hint=_nearest(k, allowed, self))

    def _passive(self, i, name, kind, nodes, e):
        info = KINDS[kind]
        self._unknown_keys(i, name, e, COMMON_KEYS)
        if len(nodes) == 1:
            if info.role != Role.A:
                self.fail(f"a {kind} needs two nodes (only masses, inertias and capacitors "
                          "may be written with one node, to ground)", element=name,
                          key="nodes", line=self.loc.element(i, "nodes"))
                return None
            nodes = (nodes[0], "g")
        raw = e.get("value", name)
        value = self.expr(raw, element=name, key="value", line=self.loc.element(i, "value"))
        if value is None:
            return None
        if self.number(value, f"{info.word} value", positive=True, element=name, key="value",
                       line=self.loc.element(i, "value")) is None:
            return None
        return Passive(name, kind, nodes, info, value)

    def _source(self, i, name, kind, nodes, e):
        info = KINDS[kind]
        self._unknown_keys(i, name, e, SOURCE_KEYS)
        shape = e.get("input", "step")
        if shape not in INPUT_SHAPES:
            self.fail(f"unknown input {shape!r}", element=name, key="input",
                      line=self.loc.element(i, "input"),
                      hint=_nearest(shape, INPUT_SHAPES) or "one of " + ", ".join(INPUT_SHAPES))
            return None
        amp = self.expr(e.get("amplitude", name), element=name, key="amplitude",
                        line=self.loc.element(i, "amplitude"))
        if self.number(amp, "amplitude", element=name, key="amplitude",
                       line=self.loc.element(i, "amplitude")) is None:
            amp = None
        freq = rate = expr = None
        if shape in ("sin", "cos"):
            if "frequency" not in e:
                self.fail(f"a {shape} input needs frequency", element=name, key="frequency",
                          line=self.loc.element(i))
                return None
            line = self.loc.element(i, "frequency")
            freq = self.expr(e["frequency"], element=name, key="frequency", line=line)
            if self.number(freq, "frequency", element=name, key="frequency", line=line) is None:
                freq = None
        if shape == "exp":
            if "rate" not in e:
                self.fail("an exp input needs rate (u = A exp(-rate t))", element=name,
                          key="rate", line=self.loc.element(i))
                return None
            line = self.loc.element(i, "rate")
            rate = self.expr(e["rate"], element=name, key="rate", line=line)
            if self.number(rate, "rate", element=name, key="rate", line=line) is None:
                rate = None
        if shape == "expression":
            if "expression" not in e:
                self.fail("an expression input needs expression (a function of t)",
                          element=name, key="expression", line=self.loc.element(i))
                return None
            line = self.loc.element(i, "expression")
            expr = self.expr(e["expression"], element=name, key="expression", line=line,
                             allow_t=True)
            expr = self._input_expression(expr, name, line)
            if "amplitude" not in e:
                amp = sympy.Integer(1)
        for k, extra in (("frequency", freq), ("rate", rate), ("expression", expr)):
            if k in e and extra is None and not self.errors:
                self.fail(f"{k} is not used by a {shape} input", element=name, key=k,
                          line=self.loc.element(i, k))
        if amp is None or (shape in ("sin", "cos") and freq is None) or \
                (shape == "exp" and rate is None) or (shape == "expression" and expr is None):
            return None
        return Source(name, kind, nodes, info, Input(shape, amp, freq, rate, expr))

    def _input_expression(self, expr, name, line):
        """The input function, when it is one the solver handles in bounded
        work (:func:`~symdyn.parsing.bounds.input_cost`) and its numbers are
        in range; None after a fault."""
        if expr is None:
            return None
        where = dict(element=name, key="expression", line=line)
        why = input_cost(expr, TIME)
        if why:
            self.fail(f"the input is too costly to solve: {why}", **where,
                      hint="write a simpler input, or split it over several sources")
            return None
        num = expr.xreplace(self._subs) if self._subs else expr
        for part in constants(num):
            fault = out_of_range(part, "number")
            if fault:
                self.fail(f"{fault} (in the expression)", **where)
                return None
        return expr

    def _two_port(self, i, name, kind, nodes, e):
        spec = TWO_PORTS[kind]
        allowed = ("kind", "name", "nodes", "description") + spec.keys
        self._unknown_keys(i, name, e, allowed)
        values = {}
        for k in spec.keys:
            if k not in e:
                continue
            if k in FLAG_KEYS:
                want = FLAG_KEYS[k]
                if not isinstance(e[k], want):
                    self.fail(f"expected {want.__name__}", element=name, key=k,
                              line=self.loc.element(i, k))
                    return None
                if k == "domains":
                    if len(e[k]) != 2 or any(d not in DOMAINS for d in e[k]):
                        self.fail("domains must list two of " + ", ".join(DOMAINS),
                                  element=name, key=k, line=self.loc.element(i, k))
                        return None
                values[k] = e[k]
            else:
                line = self.loc.element(i, k)
                v = self.expr(e[k], element=name, key=k, line=line)
                if self.number(v, k, nonzero=True, element=name, key=k, line=line) is None:
                    return None
                values[k] = v
        if kind in ("transformer", "gyrator") and "modulus" not in values:
            values["modulus"] = self.symbols.get(name, sympy.Symbol(name))
        try:
            law, modulus, text, doms = two_port_law(kind, values)
        except ProblemError as exc:
            self.fail(exc.message, element=name, key=exc.key or "kind", line=self.loc.element(i))
            return None
        if modulus == 0:
            self.fail("the modulus is zero", element=name, key="modulus",
                      line=self.loc.element(i))
            return None
        return TwoPort(name, kind, nodes, law, modulus, doms, text,
                       tuple(sorted((k, v) for k, v in values.items() if k != "domains")))

    def _same_node(self, el, raw_elements):
        """A fault for each branch of ``el`` (a one-port, or a two-port's port)
        whose two nodes are one node once the ground aliases are read as g;
        True when there was one."""
        index = next((i for i, e in enumerate(raw_elements) if e.get("name") == el.name), None)
        line = self.loc.element(index, "nodes") if index is not None else None
        ports = [el.nodes[0:2], el.nodes[2:4]] if el.is_two_port else [el.nodes]
        found = False
        for k, (a, b) in enumerate(ports):
            if _canonical_node(a) != _canonical_node(b):
                continue
            found = True
            one = not el.is_two_port and index is not None and \
                len(raw_elements[index].get("nodes", ())) == 1
            if one:
                what = (f"its one node {a!r} is the ground g, where a one-node {el.kind} is "
                        "also joined: its two ends are the same node")
            else:
                port = f" of port {k + 1}" if el.is_two_port else ""
                what = f"its nodes {a!r} and {b!r}{port} are the same node"
            if a != b and not one:
                what += f" ({' and '.join(repr(n) for n in GROUND_NAMES[1:])} are names of " \
                    "the ground g)"
            self.fail(f"{what}; a branch must join two different nodes", element=el.name,
                      key="nodes", line=line)
        return found

    def _check_nodes(self, elements, raw_elements):
        """Each branch joins two different nodes; each node belongs to one
        domain. Returns the elements, each two-port with the domains of its
        ports (inferred from their nodes where not given)."""
        bad = {el.name for el in elements if self._same_node(el, raw_elements)}
        given = elements
        elements = [el for el in elements if el.name not in bad]
        inferred = {}
        node_domain = {}
        for el in elements:
            if el.is_two_port:
                continue
            for n in el.nodes:
                if n in GROUND_NAMES:
                    continue
                d = el.domain.name
                prev = node_domain.setdefault(n, (d, el.name))
                if prev[0] != d:
                    self.fail(f"node {n!r} is a {d} node here but a {prev[0]} node of "
                              f"element {prev[1]}; join domains with a two-port",
                              element=el.name, key="nodes")
        for idx, el in enumerate(elements):
            if not el.is_two_port:
                continue
            doms = list(el.domains) if el.domains else [None, None]
            for k, port in enumerate((el.nodes[0:2], el.nodes[2:4])):
                seen = {node_domain[n][0] for n in port if n in node_domain}
                if doms[k] is None:
                    if len(seen) == 1:
                        doms[k] = DOMAINS[seen.pop()]
                    else:
                        self.fail(f"the domain of port {k + 1} cannot be inferred from its "
                                  "nodes", element=el.name, key="nodes",
                                  hint='give domains = ["electrical", "rotational"]')
                        continue
                else:
                    for n in port:
                        if n in node_domain and node_domain[n][0] != doms[k].name:
                            self.fail(f"node {n!r} of port {k + 1} is a {node_domain[n][0]} "
                                      f"node, but port {k + 1} of a {el.kind} is "
                                      f"{doms[k].name}", element=el.name, key="nodes")
                for n in port:
                    if n not in GROUND_NAMES:
                        node_domain.setdefault(n, (doms[k].name, el.name))
            if None not in doms and el.domains is None:
                inferred[el.name] = replace(el, domains=tuple(doms))
        return [inferred.get(el.name, el) for el in given]

    def _storage_variables(self, elements):
        names = {}
        for el in elements:
            if isinstance(el, Passive):
                if el.role.is_storage:
                    names[el.energy_variable()] = el
                if el.domain.displacement:
                    names[f"{el.domain.displacement}_{el.name}"] = el
        return names

    def _initial(self, raw, elements):
        if not isinstance(raw, dict):
            self.fail("expected a table of initial values", key="initial")
            return {}
        allowed = self._storage_variables(elements)
        out = {}
        for var, val in raw.items():
            line = self.loc.key("initial", var)
            if var not in allowed:
                self.fail(f"{var!r} is not an energy-storage variable or displacement of "
                          "this problem", key=f"initial.{var}", line=line,
                          hint=_nearest(var, allowed, self) or "one of " + ", ".join(allowed))
                continue
            v = self.expr(val, key=f"initial.{var}", line=line)
            if self.number(v, "initial value", key=f"initial.{var}", line=line) is not None:
                out[var] = v
        return out

    def _solve(self, raw, elements):
        if not isinstance(raw, dict):
            self.fail("expected a [solve] table", key="solve")
            return [], None
        for k in raw:
            if k not in SOLVE_KEYS:
                self.fail(f"unknown key {k!r}", key=f"solve.{k}", line=self.loc.key("solve", k),
                          hint=_nearest(k, SOLVE_KEYS, self))
        outs = raw.get("outputs", [])
        if isinstance(outs, str):
            outs = [outs]
        if not isinstance(outs, list) or not all(isinstance(o, str) for o in outs):
            self.fail("outputs must be a list of variable names", key="solve.outputs")
            return [], None
        known = output_names(elements)
        known_set, good = set(known), []
        for o in outs:
            if o not in known_set:
                self.fail(f"the output {o!r} names nothing in the problem",
                          key="solve.outputs", line=self.loc.key("solve", "outputs"),
                          hint=_nearest(o, known, self) or "outputs are variables such as "
                          + ", ".join(list(known)[:6]))
            elif o not in good:
                good.append(o)
        t_end = None
        if "t_end" in raw:
            line = self.loc.key("solve", "t_end")
            t_end = self.expr(raw["t_end"], key="solve.t_end", line=line)
            t_end = self.number(t_end, "end time", positive=True, key="solve.t_end", line=line,
                                symbolic=False)
        return list(dict.fromkeys(good)), t_end


def _reserved(name, what):
    return (f"the name {name!r} is reserved for time (t is the time variable of every "
            f"expression); give the {what} another name")


def _canonical_node(name):
    """A node name with the ground aliases read as g."""
    return "g" if name in GROUND_NAMES else name


def output_names(elements):
    """Every variable a problem can ask for, in declaration order."""
    names = []
    for el in elements:
        if el.is_two_port:
            if el.domains and None not in el.domains:
                for k in (1, 2):
                    names.extend(el.port_variables(k))
            continue
        names += [el.through, el.across]
        if el.domain.displacement:
            names.append(f"{el.domain.displacement}_{el.name}")
    return names


def problem_from_dict(data, *, file=None, text=None):
    """Validate a problem given as a dict (the parsed TOML) into a Problem."""
    return _ProblemReader(data, file=file, text=text).build()


def load_problem(path):
    """Read and validate a problem file (TOML, DESIGN §2).

    Raises
    ------
    ProblemError
        naming the file, the line, the element or key, and what is wrong.
    """
    path = Path(path)
    name = str(path)
    not_regular = ProblemError("not a regular file (a folder, device or FIFO)", file=name)
    try:        # a device, FIFO or folder is refused unopened (a FIFO would block)
        if not stat.S_ISREG(os.stat(path).st_mode):
            raise not_regular
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_NOCTTY", 0))
        with os.fdopen(fd, "rb") as fh:
            if not stat.S_ISREG(os.fstat(fd).st_mode):
                raise not_regular
            raw = fh.read(MAX_FILE_SIZE + 1)      # never more than the limit
    except OSError as exc:
        raise ProblemError(f"cannot read the file: {exc.strerror}", file=name) from None
    if len(raw) > MAX_FILE_SIZE:
        raise ProblemError(f"the file is larger than {MAX_FILE_SIZE} bytes", file=name)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ProblemError(f"the file is not UTF-8 text (byte {exc.start})", file=name) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        msg = str(exc)
        m = re.search(r"\(at line (\d+), column (\d+)\)", msg)
        line = int(m.group(1)) if m else None
        msg = re.sub(r"\s*\(at line \d+, column \d+\)", "", msg)
        raise ProblemError(f"TOML syntax error: {msg}", file=name, line=line) from None
    return problem_from_dict(data, file=name, text=text)


class ProblemBuilder:
    """Build a problem in Python code; validated exactly like a file.

    >>> b = ProblemBuilder("Mass and damper", "A step force.")
    >>> b.parameter("M", 5).parameter("b", 2).parameter("F", 10)  # doctest: +ELLIPSIS
    <...>
    >>> b.element("force_source", "F", ["g", "1"], input="step")  # doctest: +ELLIPSIS
    <...>
    >>> b.element("mass", "M", ["1"]).element("damper", "b", ["1", "g"])  # doctest: +ELLIPSIS
    <...>
    >>> p = b.output("v_M").build()
    >>> p.outputs
    ('v_M',)
    """

    def __init__(self, title="", statement=""):
        self.data = {"title": title, "statement": statement, "parameters": {},
                     "element": [], "initial": {}, "solve": {"outputs": []}}

    def parameter(self, name, value=None):
        """Declare a parameter (``value`` None keeps it symbolic)."""
        self.data["parameters"][name] = name if value is None else value
        return self

    def element(self, kind, name, nodes, **keys):
        """Add an element: ``kind``, ``name``, ``nodes`` and any DESIGN §2 keys."""
        self.data["element"].append({"kind": kind, "name": name, "nodes": list(nodes), **keys})
        return self

    def initial(self, variable, value):
        self.data["initial"][variable] = value
        return self

    def output(self, *names):
        self.data["solve"]["outputs"].extend(names)
        return self

    def build(self):
        return problem_from_dict(self.data)
