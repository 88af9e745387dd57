"""Reading the ``[[element]]`` tables of a problem file: each element's
kind, name, nodes and keys, its value, input or two-port parameters, and
the checks on its nodes (distinct, one domain each, ports' domains).
A part of the problem reader (:mod:`symdyn.model.problem`), kept apart
because it is most of it.
"""

from __future__ import annotations

from dataclasses import replace

import sympy

from .domains import DOMAINS, FRICTION_KINDS, GROUND_NAMES, KINDS, LAW_LETTERS, Role, is_ground
from .elements import Input, Passive, Source, TwoPort
from ..errors import ExpressionError, ProblemError
from ..parsing.bounds import input_cost
from ..parsing.expressions import TIME, parse_expression
from .numbers import constants, out_of_range
from .structure import (COMMON_KEYS, ELEMENT_KEYS, FRICTION_KEYS, IDENT, KIND_SYNONYMS, LAW_KEYS,
                        RESERVED_NAMES, SOURCE_KEYS, StructureReading, kind_hint, nearest,
                        reserved_name)
from .twoports import FLAG_KEYS, TWO_PORTS, two_port_law

__all__ = ["ElementReading", "INPUT_SHAPES", "COMMON_KEYS", "SOURCE_KEYS", "IDENT",
           "RESERVED_NAMES", "nearest", "canonical_node", "reserved_name", "kind_hint",
           "LAW_KEYS", "FRICTION_KEYS", "ELEMENT_KEYS", "KIND_SYNONYMS"]



INPUT_SHAPES = ("step", "impulse", "ramp", "sin", "cos", "exp", "constant", "expression")

def canonical_node(name):
    """A node name with the ground aliases read as g."""
    return "g" if name in GROUND_NAMES else name


class ElementReading(StructureReading):
    """The element-reading methods of the problem reader (a mixin: they use
    the reader's ``fail``, ``expr``, ``number``, ``loc`` and ``symbols``)."""

    def _elements(self, raw_elements):
        elements = []
        seen = {}
        for i, e in enumerate(raw_elements):
            head = self.element_head(i, e, seen)     # name, kind and nodes (StructureReading)
            if head is None:
                continue
            name, kind, nodes = head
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
                          line=self.loc.element(i, k), hint=nearest(k, allowed, self))

    def _passive(self, i, name, kind, nodes, e):
        info = KINDS[kind]
        if kind in FRICTION_KINDS:
            return self._friction(i, name, kind, nodes, e)
        self._unknown_keys(i, name, e, LAW_KEYS if (info.domain.name, info.role) in LAW_LETTERS
                           else COMMON_KEYS)
        if "law" in e:
            if "value" in e:
                self.fail("give a value or a law, not both", element=name, key="law",
                          line=self.loc.element(i, "law"))
                return None
            return self._law(i, name, kind, nodes, e)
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

    def _operating_point(self, raw, elements):
        """``[operating_point]``: each source's constant input to linearize about."""
        if not isinstance(raw, dict):
            self.fail("expected a table of the inputs' constant values", key="operating_point")
            return {}
        sources = [e.name for e in elements if isinstance(e, Source)]
        out = {}
        for name, val in raw.items():
            where = dict(key=f"operating_point.{name}", line=self.loc.key("operating_point", name))
            if name not in sources:
                self.fail(f"{name!r} is no source of the problem (the operating point gives "
                          "the sources' constant values)", hint=nearest(name, sources, self),
                          **where)
                continue
            e = self.expr(val, **where)
            if e is not None and self.number(e, "operating value", **where) is not None:
                out[name] = e
        if out and not any(isinstance(e, Passive) and e.nonlinear for e in elements):
            self.fail("an operating point is given but every element is linear (there is "
                      "nothing to linearize)", key="operating_point")
        return out

    def _friction(self, i, name, kind, nodes, e):
        """Coulomb friction: ``kinetic`` F_k (required) and ``static`` F_s >= F_k."""
        info = KINDS[kind]
        self._unknown_keys(i, name, e, FRICTION_KEYS)
        if "kinetic" not in e:
            self.fail("dry friction needs its kinetic force", element=name, key="kinetic",
                      line=self.loc.element(i), hint='give kinetic = 2 (or "mu*N")')
            return None
        forces = {}
        for key in ("kinetic", "static"):
            if key not in e:
                continue
            where = dict(element=name, key=key, line=self.loc.element(i, key))
            value = self.expr(e[key], **where)
            if value is None or self.number(value, f"{key} friction", positive=True,
                                            **where) is None:
                return None
            forces[key] = value
        kinetic = forces["kinetic"]
        static = forces.get("static", kinetic)
        gap = (static - kinetic).xreplace(self._subs)
        if gap.is_number and gap < 0:
            self.fail(f"the static friction {static} is less than the kinetic {kinetic} "
                      "(a body breaks free at F_s >= F_k)", element=name, key="static",
                      line=self.loc.element(i, "static"))
            return None
        return Passive(name, kind, nodes, info, None, kinetic=kinetic, static=static)

    def _law(self, i, name, kind, nodes, e):
        """A nonlinear law: the through variable as an expression in the element's
        own variable (:data:`~symdyn.model.domains.LAW_LETTERS`) and the parameters.
        A law that is a parameter times its variable is the linear element."""
        info = KINDS[kind]
        letter = LAW_LETTERS[(info.domain.name, info.role)]
        where = dict(element=name, key="law", line=self.loc.element(i, "law"))
        raw = e["law"]
        if not isinstance(raw, (str, int, float)) or isinstance(raw, bool):
            self.fail("the law must be an expression (a string)", **where)
            return None
        if letter in self.symbols:
            self.fail(f"the law's variable {letter!r} is also the name of a parameter or an "
                      f"element; rename that one", **where)
            return None
        x = sympy.Symbol(letter, real=True)
        names = dict(self.symbols)
        names[letter] = x
        try:
            law = parse_expression(raw, names)
        except ExpressionError as exc:
            self.fail(f"cannot read the law {raw!r}: {exc.message}", hint=exc.hint, **where)
            return None
        others = sorted(str(s) for s in law.free_symbols
                        if s != x and s.name in {el.get("name") for el in self.data.get(
                            "element", []) if isinstance(el, dict)}
                        - set(self.data.get("parameters", {}) or {}))
        if others:
            self.fail(f"the law names the element {others[0]!r}: a law is written in the "
                      f"element's own variable {letter!r} and the parameters", **where)
            return None
        if x not in law.free_symbols:
            self.fail(f"the law does not depend on its variable {letter!r}", **where)
            return None
        slope = sympy.diff(law, x)
        if x not in slope.free_symbols and law.xreplace({x: 0}) == 0 and not law.has(
                sympy.Abs, sympy.sign, sympy.Heaviside):
            # "k*x": the linear element, solved as any other
            value = slope if info.law.parameter_on == "across" else 1 / slope
            if self.number(value, f"{info.word} value", positive=True, **where) is None:
                return None
            return Passive(name, kind, nodes, info, sympy.simplify(value))
        return Passive(name, kind, nodes, info, None, law=law, law_symbol=x)

    def _source(self, i, name, kind, nodes, e):
        info = KINDS[kind]
        self._unknown_keys(i, name, e, SOURCE_KEYS)
        shape = e.get("input", "step")
        if shape not in INPUT_SHAPES:
            self.fail(f"unknown input {shape!r}", element=name, key="input",
                      line=self.loc.element(i, "input"),
                      hint=nearest(shape, INPUT_SHAPES) or "one of " + ", ".join(INPUT_SHAPES))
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
            if canonical_node(a) != canonical_node(b):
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
            thermal = [k + 1 for k, d in enumerate(doms) if d is not None and d.name == "thermal"]
            if thermal:
                self.fail(f"port {thermal[0]} of a {el.kind} is thermal: a two-port conserves "
                          "power (through times across), and a thermal port's heat flow is a "
                          "power by itself, so no two-port joins a thermal port",
                          element=el.name, key="nodes",
                          hint="join the thermal network through its elements, or model the "
                               "coupling as a source driven by the other domain")
                continue
            if None not in doms and el.domains is None:
                inferred[el.name] = replace(el, domains=tuple(doms))
        return [inferred.get(el.name, el) for el in given]
