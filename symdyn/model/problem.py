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

import math
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import sympy

from .elements import Passive, Source, output_names
from ..errors import ExpressionError, ProblemError
from ..parsing.expressions import MAX_NODES, parse_expression, plain_index
from .figure import read_figure
from .sheetkeys import read_number, read_route, read_sheet
from .units import UnitReading, is_quantity
from .numbers import MAX_MAGNITUDE, MIN_MAGNITUDE, brief, out_of_range, tree_size
from .variants import read_variants
from .usage import output_hint, typed_decimals, unused_parameters
from .elements_reader import INPUT_SHAPES, ElementReading
from .structure import (IDENT, MAX_ELEMENTS, MAX_FAULTS, MAX_FILE_SIZE, RESERVED_NAMES,
                        SOLVE_KEYS, TOP_KEYS, check_structure, nearest, read_bytes, read_toml)

__all__ = ["Problem", "load_problem", "read_toml", "read_bytes", "problem_from_dict",
           "INPUT_SHAPES", "MAX_FILE_SIZE", "MAX_ELEMENTS", "MAX_FAULTS", "MIN_MAGNITUDE",
           "MAX_MAGNITUDE", "RESERVED_NAMES"]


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
    #: sentences about the file that do not stop it (a parameter nothing uses)
    warnings: tuple = ()
    #: the parameters the author typed as decimals (``0.003``), as typed: the
    #: sheet prints their numbers as decimals too, not as fractions
    decimals: dict = field(default_factory=dict)
    #: the ``[variants]`` table (a :class:`~symdyn.model.variants.VariantSpec`), or None;
    #: the problem itself is solved with its own ``[parameters]``
    variants: object = None
    figure: dict = field(default_factory=dict)    # [figure]: the drawing's layout hints
    #: ``number``: its number in a problem set ("Problem 3"; build orders by it), or None
    number: str | None = None
    #: ``[sheet] student_graph``: the student's sheet shows the linear graph
    student_graph: bool = False
    #: ``{(element or None, key): Quantity}`` of values typed with units; parameters' expressions
    units: dict = field(default_factory=dict, repr=False)
    expressions: dict = field(default_factory=dict, repr=False)
    #: ``[operating_point]``: ``{source name: constant input}`` to linearize about (nonlinear)
    operating_point: dict = field(default_factory=dict)
    #: ``[solve] reduce``: like elements in series and in parallel reduced first;
    #: ``[solve] method``: the route (one of SOLVE_METHODS)
    reduce: bool = False
    method: str = "textbook"
    #: ``[solve] frequency_response``: the sheet's frequency-response section (on anyway
    #: for a sin/cos input)
    frequency_response: bool = False

    @property
    def nonlinear(self):          # an element with a nonlinear law, or dry friction
        return any(isinstance(e, Passive) and e.nonlinear for e in self.elements)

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


class _Names(dict):
    """The declared names, with the index the parser uses for ``b_1`` (built
    once for the file, not once per value)."""

    @cached_property
    def plain_index(self):
        return plain_index(self)


class _ProblemReader(ElementReading, UnitReading):
    """Turns the raw dict of a problem file into a Problem, collecting faults."""

    def __init__(self, data, file=None, text=None):
        super().__init__(data, file=file, text=text)    # the faults (StructureReading)
        self._subs = {}         # parameter symbol -> value
        self.units = {}         # (element, key) -> Quantity of a value typed with a unit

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
                if is_quantity(raw) and not allow_t:       # "5 kg": a value with a unit
                    return self._quantity(raw, element, key)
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
        d = self.table()                      # the checks of structure: StructureReading
        title, statement = self.texts(d)
        if not title:
            title = Path(self.file).stem if self.file else "Problem"
        number = read_number(self, d.get("number"))
        student_graph = read_sheet(self, d.get("sheet", {}))
        raw_elements = self.raw_elements(d)
        params = self.parameters(d)
        self._symbols(params, raw_elements)
        self._param_exprs = {}
        values = self._values(params)
        self._pv = values
        self._subs = {self.symbols[k]: v for k, v in values.items()}
        elements = self._elements(raw_elements)
        elements = self._check_nodes(elements, raw_elements)
        initial = self._initial(d.get("initial", {}), elements)
        outputs, t_end = self._solve(d.get("solve", {}), elements)
        variants = read_variants(
            d.get("variants"), symbols={k: self.symbols[k] for k in params if k in self.symbols},
            params=params, outputs=outputs, fail=self.fail,
            line=lambda k: self.loc.key("variants", k) if k else self.loc.key("variants"))
        figure = read_figure(self, d.get("figure", {}), elements)
        operating_point = self._operating_point(d.get("operating_point", {}), elements)
        problem = None if self.errors else Problem(
            title=title, statement=statement, elements=tuple(elements),
            symbols=dict(self.symbols), values=values, initial=initial,
            outputs=tuple(outputs), t_end=t_end, file=self.file,
            parameter_order=tuple(params), text=self.text,
            decimals=typed_decimals(params, values),
            warnings=tuple(unused_parameters(
                params, self.symbols, self._param_exprs, elements, initial, t_end,
                self.file, lambda name: self.loc.key("parameters", name))),
            units=dict(self.units), expressions=dict(self._param_exprs),
            variants=variants, figure=figure, number=number, student_graph=student_graph,
            operating_point=operating_point, **read_route(self, d.get("solve", {})))
        self._unit_faults(problem)          # a unit that does not fit its role
        self.raise_faults()
        return problem


    def _symbols(self, params, raw_elements):
        """Every declared name becomes a plain symbol (never a built-in meaning)."""
        self.symbols = {}
        for name, val in params.items():
            if not self.parameter_name(name):
                continue
            positive = not (isinstance(val, (int, float)) and not isinstance(val, bool)
                            and val <= 0) and not (is_quantity(val) and val.strip()[0] in "-0")
            self.symbols[name] = sympy.Symbol(name, positive=True) if positive else \
                sympy.Symbol(name, real=True)
        for e in raw_elements:
            name = e.get("name")
            if isinstance(name, str) and IDENT.fullmatch(name) and name not in self.symbols \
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
        self._param_exprs = exprs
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

    def _storage_variables(self, elements):
        names = {}
        for el in elements:
            if isinstance(el, Passive):
                if el.role.is_storage:
                    names[el.energy_variable()] = el
                if el.domain.displacement:
                    names[f"{el.domain.displacement}_{el.name}"] = el
                if el.law is not None and el.role.is_storage:      # lambda_L, Gamma_I
                    names[f"{el.law_symbol.name}_{el.name}"] = el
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
                          hint=nearest(var, allowed, self) or "one of " + ", ".join(allowed))
                continue
            v = self.expr(val, key=f"initial.{var}", line=line)
            if self.number(v, "initial value", key=f"initial.{var}", line=line) is not None:
                out[var] = v
        return out

    def _solve(self, raw, elements):
        if not self.solve_keys(raw):
            return [], None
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
                          hint=None if self.full else (output_hint(o, elements, known) or (
                              known and "outputs are variables such as "
                              + ", ".join(list(known)[:6]))))
            elif o not in good:
                good.append(o)
        t_end = None
        if "t_end" in raw:
            line = self.loc.key("solve", "t_end")
            t_end = self.expr(raw["t_end"], key="solve.t_end", line=line)
            t_end = self.number(t_end, "end time", positive=True, key="solve.t_end", line=line,
                                symbolic=False)
        return list(dict.fromkeys(good)), t_end


def problem_from_dict(data, *, file=None, text=None):
    """Validate a problem given as a dict (the parsed TOML) into a Problem: its
    structure first (:func:`~symdyn.model.structure.check_structure`), then its values."""
    check_structure(data, file=file, text=text)
    return _ProblemReader(data, file=file, text=text).build()


def load_problem(path):
    """Read and validate a problem file (TOML, DESIGN §2).

    Raises
    ------
    ProblemError
        naming the file, the line, the element or key, and what is wrong.
    """
    name = str(path)
    text, data = read_toml(path)
    return problem_from_dict(data, file=name, text=text)
