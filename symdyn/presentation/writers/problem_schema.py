"""A JSON Schema (draft 2020-12) of the problem file, for editors.

Built from the reader's own tables (the kinds, their keys, the input shapes,
the top-level and ``[solve]`` keys), so the schema and the validator cannot
drift apart; ``symdyn schema`` prints it. An editor that reads JSON Schemas
for TOML (Taplo, and VS Code's Even Better TOML extension that uses it)
completes and checks keys while typing when the file starts with
``#:schema ./problem.schema.json`` and the schema is saved there.

The schema checks the shape of a file (keys, types, kinds, node counts);
what it cannot say (an expression that does not parse, a node named twice,
an output that names nothing) the reader still reports.
"""

from __future__ import annotations

from ...model.domains import FRICTION_KINDS, KINDS, LAW_LETTERS, Role
from ...model.elements_reader import (COMMON_KEYS, FRICTION_KEYS, IDENT, INPUT_SHAPES, LAW_KEYS,
                                      SOURCE_KEYS)
from ...model.figure import FIGURE_DIRECTIONS, MAX_LABEL
from ...model.problem import MAX_ELEMENTS
from ...model.sheetkeys import MAX_NUMBER_LENGTH
from ...model.twoports import FLAG_KEYS, TWO_PORTS

__all__ = ["problem_schema"]

_VALUE = {"type": ["number", "string"],
          "description": "a number (SI), a number with a unit (\"5 kg\", \"2 kN/m\"), or an "
                         "expression in the parameters (a string)"}
_TYPES = {str: "string", bool: "boolean", list: "array"}


def problem_schema():
    """The JSON Schema of a problem file, as a dict."""
    ident = {"type": "string", "pattern": f"^{IDENT.pattern}$"}
    node = {"type": ["string", "integer"], "description": "a node name; g (or 0, ground) is "
            "the ground of the element's domain"}
    branches = []
    one_port = [k for k in KINDS if not KINDS[k].is_source]
    a_types = [k for k in one_port if KINDS[k].role == Role.A]
    sources = [k for k in KINDS if KINDS[k].is_source]

    def element(kinds, keys, nodes, extra=None):
        props = {k: _VALUE for k in keys if k not in ("kind", "name", "nodes", "description")}
        props.update(extra or {})
        props.update({"kind": {"enum": kinds}, "name": ident, "nodes": nodes,
                      "description": {"type": "string"}})
        return {"if": {"properties": {"kind": {"enum": kinds}}, "required": ["kind"]},
                "then": {"properties": props, "additionalProperties": False}}

    def nodes(lo, hi=None):
        return {"type": "array", "items": node, "minItems": lo, "maxItems": hi or lo}

    branches.append(element(a_types, COMMON_KEYS, nodes(1, 2)))
    law = {"type": "string", "description": "a nonlinear law: the through variable as an "
           "expression in the element's own variable (a D-type's across drop v, Omega, P, T; "
           "a T-type's displacement x, theta, lambda, Gamma) and the parameters"}
    lawful = [k for k in one_port if k not in a_types and k not in FRICTION_KINDS
              and (KINDS[k].domain.name, KINDS[k].role) in LAW_LETTERS]
    plain = [k for k in one_port if k not in a_types and k not in FRICTION_KINDS
             and k not in lawful]
    branches.append(element(lawful, LAW_KEYS, nodes(2), {"law": law}))
    if plain:
        branches.append(element(plain, COMMON_KEYS, nodes(2)))
    branches.append(element(list(FRICTION_KINDS), FRICTION_KEYS, nodes(2)))
    branches.append(element(sources, SOURCE_KEYS, nodes(2),
                            {"input": {"enum": list(INPUT_SHAPES)},
                             "expression": {"type": "string",
                                            "description": "the input as a function of t "
                                            "(input = \"expression\")"}}))
    for kind, spec in TWO_PORTS.items():
        extra = {k: {"type": _TYPES[FLAG_KEYS[k]]} for k in spec.keys if k in FLAG_KEYS}
        branches.append(element([kind], ("kind", "name", "nodes", "description") + spec.keys,
                                nodes(4), extra))
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": "symdyn problem file",
        "description": "A lumped-parameter system as a linear graph (the README's \"A problem "
                       "file\").",
        "type": "object",
        "additionalProperties": False,
        "required": ["element"],
        "properties": {
            "title": {"type": "string"},
            "statement": {"type": "string", "description": "printed at the head of the sheet"},
            "notes": {"type": "string", "description": "for the author: never printed"},
            "number": {"oneOf": [{"type": "integer", "minimum": 1},
                                 {"type": "string", "minLength": 1,
                                  "maxLength": MAX_NUMBER_LENGTH}],
                       "description": "the problem's number in its problem set (3 is "
                                      "\"Problem 3\"); symdyn build orders by it"},
            "sheet": {"type": "object", "additionalProperties": False,
                      "properties": {"student_graph": {
                          "type": "boolean",
                          "description": "the student's sheet shows the linear graph "
                                         "(default false: drawing it is part of the "
                                         "solution)"}}},
            "parameters": {"type": "object", "propertyNames": ident,
                           "additionalProperties": _VALUE},
            "element": {"type": "array", "minItems": 1, "maxItems": MAX_ELEMENTS,
                        "items": {"type": "object", "required": ["kind", "name", "nodes"],
                                  "properties": {"kind": {"enum": list(KINDS) + list(TWO_PORTS)},
                                                 "name": ident},
                                  "allOf": branches}},
            "initial": {"type": "object", "propertyNames": ident, "additionalProperties": _VALUE,
                        "description": "values at t = 0- of storage variables and "
                                       "displacements (v_M, F_K, x_M, ...)"},
            "operating_point": {"type": "object", "propertyNames": ident,
                                "additionalProperties": _VALUE,
                                "description": "the sources' constant inputs to linearize a "
                                               "nonlinear problem about"},
            "figure": {"type": "object", "additionalProperties": False,
                       "description": "layout hints for symdyn draw",
                       "properties": {
                           "order": {"type": "array", "items": {"type": ["string", "integer"]},
                                     "description": "bodies (nodes or masses) left to right"},
                           "below": {"type": "array", "items": ident,
                                     "description": "elements to ground drawn to a floor"},
                           "above": {"type": "array", "items": ident,
                                     "description": "elements to ground drawn to a ceiling"},
                           "direction": {"enum": list(FIGURE_DIRECTIONS)},
                           "labels": {"type": "object", "propertyNames": ident,
                                      "additionalProperties": {"type": "string",
                                                               "maxLength": MAX_LABEL}}}},
            "solve": {"type": "object", "additionalProperties": False,
                      "properties": {"outputs": {"type": ["array", "string"],
                                                 "items": {"type": "string"}},
                                     "t_end": _VALUE,
                                     "method": {"enum": ["textbook", "dsolve", "impedance",
                                                         "energy"],
                                                "description": "the route (--method "
                                                "overrides it)"},
                                     "reduce": {"type": "boolean",
                                                "description": "reduce like elements in "
                                                "series and in parallel first"},
                                     "frequency_response": {
                                         "type": "boolean",
                                         "description": "the sheet's frequency-response "
                                                        "section (on anyway for a sin or cos "
                                                        "input)"}}},
            "variants": {
                "type": "object",
                "description": "per-student variants (symdyn variants): for each parameter a "
                               "range or a list of choices",
                "properties": {"require": {"type": ["array", "string"], "items": {"type": "string"},
                                           "description": "conditions every variant meets, e.g. "
                                                          "\"0.2 <= zeta(x_M) <= 0.7\""},
                               "statement": {"type": "string",
                                             "description": "the statement of a variant; "
                                                            "{{name}} is a parameter's value"}},
                "additionalProperties": {"oneOf": [
                    {"type": "object", "required": ["min", "max"], "additionalProperties": False,
                     "properties": {"min": {"type": "number"}, "max": {"type": "number"},
                                    "step": {"type": "number", "exclusiveMinimum": 0}}},
                    {"type": "array", "minItems": 1, "items": _VALUE}]}},
        },
    }
