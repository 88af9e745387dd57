"""Hostile input (issue #19): a fuzz test of the whole command line.

Hypothesis builds hostile problem files -- mutations of the examples with
wrong types for every key, unknown kinds and keys, odd node names, numbers
out of every range, hostile expressions -- and raw bytes and text, and
hostile answers for ``symdyn check --ode`` and ``--response``. Every run,
whatever it is given, must keep the issue's promise:

* it ends with exit code 0, 1 or 2 within :data:`BUDGET` seconds (a
  ``check`` refusal is 2, a wrong answer 1 with its findings on stdout);
* a refusal is one message line per fault: no traceback, no "internal
  error", no control character reaching the terminal;
* nothing but the requested output is written (and, on a non-zero exit,
  not even that): the folder's listing and modification times are the same
  before and after, but for the output and its figures; the problem file
  and an earlier output are unchanged;
* a run in a process of its own stays within :data:`MEMORY` bytes;
* nothing outside the run's folder, the templates and Python's own library
  is opened, nothing is written outside the run's folder, no program is run
  (an audit hook watches every ``open``, rename, removal and process).

Most runs call :func:`symdyn.cli.main` in this process (fast); a few run
``python -m symdyn`` in a subprocess. The examples are derandomized, so a
failure is the same on every machine.
"""

from __future__ import annotations

import contextlib
import copy
import datetime
import io
import math
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
import tomllib
from pathlib import Path
from unittest import mock

import pytest
from hypothesis import HealthCheck, currently_in_test_context, event, given, settings
from hypothesis import strategies as st

from symdyn import cli
from symdyn.errors import ProblemErrors, SymdynError

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(autouse=True, scope="module")
def _templates_loaded():
    """The sheets' jinja2 environment (and its compiled-template cache in the user's
    cache folder) made before any audited run, as a first render in any process
    makes it: a run is audited for what the hostile file makes it do, not for
    the process's one-time set-up (whose order depends on which tests ran first)."""
    from symdyn.presentation.writers.render import environment, render_template
    environment(None)
    render_template(None, "_words.j2")
EXAMPLES = ROOT / "examples"

#: Seconds one run may take. The slowest base problem here (the lever, two
#: outputs) takes 0.2 s on an idle machine and the slowest hostile one found
#: about 2 s; the rest is room for a loaded machine (2 cores, 4 other jobs).
BUDGET = 20.0

#: Small problems of different kinds: a source, passives, a two-port, [initial].
BASE_NAMES = ["ps3/problem1.toml", "domains/rlc_series.toml", "two-ports/lever_two_masses.toml",
              "domains/thermal_heater.toml"]
BASES = {n: tomllib.loads((EXAMPLES / n).read_text(encoding="utf-8")) for n in BASE_NAMES}

#: ``SYMDYN_FUZZ=N`` runs N times as many examples, from random seeds (a
#: longer hunt by hand); by default the examples are a fixed, derandomized set.
SCALE = int(os.environ.get("SYMDYN_FUZZ") or 0)


def fuzz(n):
    return settings(max_examples=n * max(SCALE, 1), deadline=None, derandomize=not SCALE,
                    database=None, print_blob=True, suppress_health_check=list(HealthCheck))


# --- hostile pieces -------------------------------------------------------------

DEEP = 60                                       # past the parser's nesting limit (50)
HOSTILE_EXPRESSIONS = [
    "(" * DEEP + "M" + ")" * DEEP, "-" * 200 + "M", "M" + "**M" * 60,
    "exp(" * DEEP + "t" + ")" * DEEP, "exp(exp(exp(100)))", "exp(exp(t))", "exp(710)",
    "sin(" * 40 + "t" + ")" * 40, "M**1001", "M**1000", "10**1000", "10**10**10",
    "2**2**2**2**2", "(M+b+F)**100", "(M+b+1)**-300", "t**1000", "t**13*exp(-t)",
    "9" * 101, "1e309", "1e-400", "1e99999", "0x10", "1_000", "1e", ".", "M.", "5e-324",
    "1/0", "0/0", "M/(M-M)", "log(0)", "sqrt(-1)", "zoo", "oo", "nan", "I", "E", "pi",
    "factorial(1000)", "gamma(1000)", "Ei(t)", "erf(t)", "Heaviside(t)", "DiracDelta(t)",
    "DiracDelta(t, 5)", "diff(M, t)", "diff(t, t, 11)", "M'", "t'", "t", "-M", "0", "-0",
    "sin(1e100)", "+".join(["M"] * 1000), "*".join(["M"] * 1000), "x" * 2001,
    " + ".join(f"sin({k}*t)" for k in range(1, 41)),
    r"\input{/etc/passwd}", r"$\input{/etc/passwd}$", r"\frac{1}{0}", r"\def\x{\x}\x",
    "__import__('os').system('touch pwned')", "__import__", "lambda: 0", "lambda x: x",
    "M.__class__", "().__class__.__bases__[0].__subclasses__()", "M.real", "M[0]",
    "open('/etc/passwd').read()", "eval('1')", "exec('1')", "globals()", "M if b else F",
    "[M]", "{M}", "{M: 1}", "(M, b)", "M;b", "M\nb", "M = b", "M == b", "M < b", "not M",
    "M and b", "M @ b", "M // b", "M % b", "~M", "M >> 1", "*M", "**M", "f'{M}'", "b'M'",
    "'M'", "\"M\"", "é", "Ω*M", "M\x00", "\x1b[2J", "\u202eM", "ｍ", "µ", "M\u200b",
    "  ", "", "#", "M # comment", "Symbol('x')", "S('x')", "Integral(t, t)",
]
ODD_NODES = ["g", "0", "ground", "G", "Ground", "GROUND", "g:translational", "g:x", "g:",
             "1", "2", "3", "", " ", "\x00", "\t", "new\nline", "é", "Ω", "$x$",
             r"\input{/etc/passwd}", "a" * 500, "<b>", "a|b", "-1", "01", "1.0"]
NAMES = ["M", "b", "F", "k", "R", "L", "C", "E", "t", "g", "D", "I", "pi", "exp", "sin",
         "lambda", "__class__", "v_M", "x_M", "M1", "é", "M\n", "1M", "", "M b", "_M",
         "a" * 300, "Omega", "N", "S", "Q", "oo", "zoo", "nan"]
KINDS = ["mass", "spring", "damper", "force_source", "velocity_source", "inertia",
         "torsional_spring", "rotational_damper", "torque_source", "angular_velocity_source",
         "capacitor", "inductor", "resistor", "current_source", "voltage_source",
         "fluid_capacitor", "fluid_inertor", "fluid_resistor", "flow_source",
         "pressure_source", "thermal_capacitor", "thermal_resistor", "heat_source",
         "temperature_source", "transformer", "gyrator", "lever", "gear_pair", "belt",
         "rack_pinion", "piston", "dc_motor", "electrical_transformer",
         "Mass", "mass ", "thermal_inductor", "", "element", "__init__"]
KEYS = ["kind", "name", "nodes", "value", "description", "input", "amplitude", "frequency",
        "rate", "expression", "modulus", "domains", "l1", "l2", "pivot", "n1", "n2", "r1",
        "r2", "reverse", "crossed", "radius", "area", "constant", "ratio", "outputs",
        "t_end", "title", "statement", "parameters", "element", "initial", "solve",
        "valeu", "__class__", "", " ", "kind.x", "é", "new\nline"]
INPUTS = ["step", "impulse", "ramp", "sin", "cos", "exp", "constant", "expression",
          "Step", "square", "", "delta"]
VARIABLES = ["v_M", "x_M", "F_M", "F_b", "v_b", "v_C", "i_L", "i_C", "v_R", "T_C", "q_C",
             "x_M1", "v_M2", "F_F", "v_F", "theta_J", "x_k", "v_1", "v_g", "x", "", "t",
             "v_M\n", "v_é"]
NUMBERS = [0, -0.0, -1, 1, 2, 1e308, -1e308, 5e-324, 1e-300, 1e12, 1e13, 1e-12, 1e-13,
           2 ** 63 - 1, -2 ** 63, 10 ** 30, math.nan, math.inf, -math.inf, 0.1, 1 / 3]
DATES = [datetime.datetime(1979, 5, 27, 7, 32), datetime.date(1979, 5, 27),
         datetime.time(7, 32), datetime.datetime(1, 1, 1, tzinfo=datetime.timezone.utc)]

FUNCS = ["exp", "sin", "cos", "tan", "sqrt", "log", "sinh", "cosh", "tanh", "atan", "Abs",
         "erf", "gamma", "Ei", "Heaviside", "DiracDelta", "factorial", "f", "diff"]


def _grammar(atoms):
    """Random well-formed (and some ill-formed) expressions over ``atoms``."""
    leaf = st.one_of(st.sampled_from(atoms), st.integers(-10 ** 6, 10 ** 6).map(str),
                     st.floats(allow_nan=False).map(repr),
                     st.integers(-400, 400).map(lambda e: f"1e{e}"))

    def grow(inner):
        return st.one_of(
            st.tuples(inner, st.sampled_from("+-*/"), inner).map(lambda p: f"({p[0]}{p[1]}{p[2]})"),
            st.tuples(inner, st.sampled_from(["**", "^"]),
                      st.integers(-2000, 2000).map(str)).map("".join),
            st.tuples(inner, st.sampled_from(["**", "^"]), inner).map("".join),
            st.tuples(st.sampled_from(FUNCS), inner).map(lambda p: f"{p[0]}({p[1]})"),
            st.tuples(inner, inner).map(lambda p: f"{p[0]} {p[1]}"),       # implicit product
            inner.map(lambda x: f"-{x}"))
    return st.recursive(leaf, grow, max_leaves=12)


EXPRESSIONS = st.one_of(st.sampled_from(HOSTILE_EXPRESSIONS),
                        _grammar(["M", "b", "F", "k", "R", "L", "C", "E", "t", "pi", "x", "I"]),
                        st.text(max_size=30))
SCALARS = st.one_of(st.booleans(), st.integers(), st.floats(), st.sampled_from(NUMBERS),
                    st.sampled_from(DATES), EXPRESSIONS, st.sampled_from(NAMES))
VALUES = st.one_of(SCALARS, SCALARS, SCALARS,
                   st.lists(SCALARS, max_size=4),
                   st.dictionaries(st.sampled_from(KEYS), SCALARS, max_size=3))
NODE = st.one_of(st.sampled_from(ODD_NODES), st.sampled_from(ODD_NODES),
                 st.text(max_size=8), st.integers(-3, 3), st.booleans(), st.floats())


# --- TOML text --------------------------------------------------------------------

def _toml_str(s):
    out = []
    for c in s:
        if c == '"':
            out.append('\\"')
        elif c == "\\":
            out.append("\\\\")
        elif c.isprintable() and c not in "\x7f":
            out.append(c)
        else:
            out.append(f"\\u{ord(c):04x}" if ord(c) < 0x10000 else f"\\U{ord(c):08x}")
    return '"' + "".join(out) + '"'


def _toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return "nan" if v != v else ("inf" if v > 0 else "-inf") if math.isinf(v) else repr(v)
    if isinstance(v, str):
        return _toml_str(v)
    if isinstance(v, (datetime.date, datetime.time)):
        return v.isoformat()
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_toml_str(k)} = {_toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(type(v))


def to_toml(doc):
    """TOML text of ``doc`` (keys always quoted: any string may be a key)."""
    head, tables = [], []
    for k, v in doc.items():
        if isinstance(v, dict):
            tables.append(f"[{_toml_str(k)}]")
            tables += [f"{_toml_str(kk)} = {_toml_value(vv)}" for kk, vv in v.items()]
        elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            for item in v:
                tables.append(f"[[{_toml_str(k)}]]")
                tables += [f"{_toml_str(kk)} = {_toml_value(vv)}" for kk, vv in item.items()]
        else:
            head.append(f"{_toml_str(k)} = {_toml_value(v)}")
    return "\n".join(head + tables) + "\n"


def test_the_toml_writer_round_trips():
    for doc in BASES.values():
        assert tomllib.loads(to_toml(doc)) == doc
    odd = {"a\nb": [1, "x\x00", math.inf, {"k": False}], "t": {"": DATES[0]}}
    assert tomllib.loads(to_toml(odd)) == odd


# --- mutations of a valid problem -------------------------------------------------

def _tables(doc):
    """Every table of the problem a mutation may change: the top, [parameters],
    [solve], [initial] and each element."""
    out = [doc]
    for k in ("parameters", "solve", "initial"):
        if isinstance(doc.get(k), dict):
            out.append(doc[k])
    out += [e for e in doc.get("element", []) if isinstance(e, dict)] \
        if isinstance(doc.get("element"), list) else []
    return out


#: Values a problem may well hold (legal, but at the edges).
FAIR_VALUES = [1, 7, 0.5, "1/3", "2/7", 1e-12, 1e12, "1e-12", "10**12", "sqrt(2)", "pi",
               "exp(1)", "2*pi", "(1/3)**10", "1e3"]
FAIR_INPUTS = [{"input": "step"}, {"input": "impulse"}, {"input": "ramp"},
               {"input": "constant"}, {"input": "sin", "frequency": 3},
               {"input": "cos", "frequency": "2*pi"}, {"input": "exp", "rate": "1/2"},
               {"input": "expression", "expression": "1 - exp(-t)"},
               {"input": "expression", "expression": "t*exp(-t)*sin(2*t)"},
               {"input": "expression", "expression": "1/(1+t)"},
               {"input": "expression", "expression": "t**12*exp(-t)"},
               {"input": "step", "amplitude": "-3"}]
HOSTILE_TEXT = [r"\input{/etc/passwd}", r"$\input{/etc/passwd}$", "$k_1/m$", "$x", "$$",
                "<script>alert(1)</script>", "[a](javascript:alert(1))", "a | b", "\x1b[2J",
                "é ü ß Ω \u202e", "{{ 7*7 }}", "{% if %}", "x" * 5000, "\n# heading", "\r\n",
                "^^5cinput", r"\def\x{\x}\x", "%", "&", "#"]
PREFIXES = ["v_", "x_", "F_", "i_", "T_", "q_", "P_", "Q_", "Omega_", "theta_"]


def _nodes_of(doc):
    return sorted({n for e in doc.get("element", []) if isinstance(e, dict)
                   for n in (e.get("nodes") if isinstance(e.get("nodes"), list) else [])
                   if isinstance(n, str) and n not in ("g", "0", "ground")})


def _fair_change(draw, doc):
    """A change a problem file may well have: odd node names used
    consistently, hostile text, edge values, other inputs, another element."""
    elements = [e for e in doc["element"] if isinstance(e, dict)]
    op = draw(st.sampled_from(["node", "node", "text", "value", "input", "add", "outputs",
                               "t_end", "symbolic", "initial"]))
    if op == "node" and _nodes_of(doc):
        old = draw(st.sampled_from(_nodes_of(doc)))
        new = draw(st.one_of(st.sampled_from(ODD_NODES), st.text(min_size=1, max_size=6)))
        for e in elements:
            e["nodes"] = [new if n == old else n for n in e["nodes"]]
    elif op == "text":
        doc[draw(st.sampled_from(["title", "statement"]))] = draw(st.one_of(
            st.sampled_from(HOSTILE_TEXT), st.text(max_size=60)))
    elif op == "value":
        doc["parameters"][draw(st.sampled_from(sorted(doc["parameters"])))] = \
            draw(st.sampled_from(FAIR_VALUES))
    elif op == "symbolic":
        name = draw(st.sampled_from(sorted(doc["parameters"])))
        doc["parameters"][name] = name
    elif op == "input":
        src = [e for e in elements if e.get("kind", "").endswith("_source")]
        if src:
            el = draw(st.sampled_from(src))
            for k in ("input", "amplitude", "frequency", "rate", "expression"):
                el.pop(k, None)
            el.update(draw(st.sampled_from(FAIR_INPUTS)))
    elif op == "add":
        kind = draw(st.sampled_from(["spring", "damper", "mass", "resistor", "capacitor",
                                     "inductor", "thermal_resistor"]))
        name = f"X{len(elements)}"
        nodes = _nodes_of(doc) + ["g", "new"]
        el = {"kind": kind, "name": name,
              "nodes": draw(st.lists(st.sampled_from(nodes), min_size=1, max_size=2))}
        doc["element"].append(el)
        doc["parameters"][name] = draw(st.sampled_from(FAIR_VALUES))
    elif op == "outputs":
        names = [e["name"] for e in elements if isinstance(e.get("name"), str)]
        doc["solve"]["outputs"] = draw(st.lists(st.tuples(
            st.sampled_from(PREFIXES), st.sampled_from(names)).map("".join),
            min_size=1, max_size=3, unique=True))
    elif op == "initial":
        names = [e["name"] for e in elements if isinstance(e.get("name"), str)]
        doc["initial"] = draw(st.dictionaries(st.tuples(
            st.sampled_from(PREFIXES), st.sampled_from(names)).map("".join),
            st.sampled_from([0, 1, -2, "1/3", 1e-12, "M"]), min_size=1, max_size=3))
    elif op == "t_end":
        doc["solve"]["t_end"] = draw(st.sampled_from([0.1, 100, "10*pi", 1e-6, 1e6, "1/3"]))


def _hostile_change(draw, doc):
    """A change no problem file should have: a wrong type, an unknown kind
    or key, a missing key, hostile expressions and names."""
    table = draw(st.sampled_from(_tables(doc)))
    elements = doc.get("element") if isinstance(doc.get("element"), list) else None
    op = draw(st.sampled_from(["value", "value", "expression", "delete", "unknown",
                               "kind", "nodes", "add", "duplicate", "outputs",
                               "initial", "parameter", "replace_table"]))
    keys = list(table)
    if op == "value" and keys:
        table[draw(st.sampled_from(keys))] = draw(VALUES)
    elif op == "expression" and keys:
        table[draw(st.sampled_from(keys))] = draw(EXPRESSIONS)
    elif op == "delete" and keys:
        del table[draw(st.sampled_from(keys))]
    elif op == "unknown":
        table[draw(st.one_of(st.sampled_from(KEYS), st.text(max_size=6)))] = draw(VALUES)
    elif op == "kind" and elements:
        draw(st.sampled_from(elements))["kind"] = draw(st.sampled_from(KINDS))
    elif op == "nodes" and elements:
        draw(st.sampled_from(elements))["nodes"] = draw(st.lists(NODE, max_size=5))
    elif op == "add" and elements is not None:
        el = {"kind": draw(st.sampled_from(KINDS)), "name": draw(st.sampled_from(NAMES)),
              "nodes": draw(st.lists(NODE, min_size=1, max_size=4))}
        for key in draw(st.lists(st.sampled_from(KEYS[3:10]), max_size=2)):
            el[key] = draw(st.one_of(st.sampled_from(INPUTS), EXPRESSIONS))
        elements.append(el)
    elif op == "duplicate" and elements:
        elements.append(copy.deepcopy(draw(st.sampled_from(elements))))
    elif op == "outputs":
        doc.setdefault("solve", {})
        if isinstance(doc["solve"], dict):
            doc["solve"]["outputs"] = draw(st.one_of(
                st.lists(st.sampled_from(VARIABLES), max_size=4), VALUES))
    elif op == "initial":
        doc["initial"] = draw(st.dictionaries(st.sampled_from(VARIABLES + NAMES[:4]),
                                              st.one_of(EXPRESSIONS, SCALARS), max_size=3))
    elif op == "parameter":
        doc.setdefault("parameters", {})
        if isinstance(doc["parameters"], dict):
            doc["parameters"][draw(st.sampled_from(NAMES))] = draw(
                st.one_of(EXPRESSIONS, SCALARS))
    elif op == "replace_table":
        doc[draw(st.sampled_from(["parameters", "element", "solve", "initial", "title"]))] \
            = draw(VALUES)


@st.composite
def hostile_problems(draw):
    """A base problem with up to three fair changes, then up to three
    hostile ones (none in about a third of the examples), as TOML text."""
    doc = copy.deepcopy(BASES[draw(st.sampled_from(BASE_NAMES))])
    for _ in range(draw(st.integers(0, 3))):
        _fair_change(draw, doc)
    for _ in range(draw(st.sampled_from([0, 0, 1, 1, 2, 3]))):
        _hostile_change(draw, doc)
    return to_toml(doc)


@st.composite
def raw_problems(draw):
    """Bytes and text: random, or a base file cut, spliced and corrupted."""
    kind = draw(st.sampled_from(["bytes", "text", "edit", "edit"]))
    if kind == "bytes":
        return draw(st.binary(max_size=600))
    if kind == "text":
        return draw(st.text(max_size=300)).encode("utf-8", "surrogatepass")
    data = bytearray((EXAMPLES / draw(st.sampled_from(BASE_NAMES))).read_bytes())
    for _ in range(draw(st.integers(1, 6))):
        at = draw(st.integers(0, len(data)))
        what = draw(st.sampled_from(["cut", "insert", "flip"]))
        if what == "cut":
            del data[at:at + draw(st.integers(1, 40))]
        elif what == "insert":
            data[at:at] = draw(st.one_of(
                st.binary(max_size=8),
                st.sampled_from([b"[", b"]", b"[[element]]\n", b"\"", b"'''", b"=", b"\n",
                                 b"\\u0000", b"\xff\xfe", b"\r", b"#", b"{", b"inf", b"nan",
                                 b"kind = \"mass\"\n", b"nodes = []\n", b"[solve]\n"])))
        elif data:
            at = min(at, len(data) - 1)
            data[at] = draw(st.integers(0, 255))
    return bytes(data)


# --- hostile answers -----------------------------------------------------------------

def _derivative(y):
    return st.one_of(st.sampled_from([y, f"{y}'", f"{y}''", f"{y}'''", f"d{y}/dt",
                                      f"d^2{y}/dt^2", f"d^11{y}/dt^11", f"diff({y}, t)",
                                      f"diff({y}, t, 2)", f"diff({y}, t, 99)", f"D {y}",
                                      f"D^2 {y}", f"D^20 {y}", f"(D^2 + 2 D + 4) {y}",
                                      rf"\frac{{d{y}}}{{dt}}", rf"\dot{{{y}}}", f"{y}(t)",
                                      f"{y}'(t)", f"{y}(0)", f"{y}" + "'" * 12]),
                     st.integers(0, 3).map(lambda k: y + "'" * k))


#: Right answers, derived by hand: M v' + b v = F with M = 5, b = 2, F = 10
#: (v = 5 - 5 e^{-2t/5}); the series RLC (R = 3, L = 1, C = 1/2, E = 1):
#: L C v_C'' + R C v_C' + v_C = E, v_C = 1 - 2 e^{-t} + e^{-2t}, and
#: i_L = C v_C' = e^{-t} - e^{-2t}.
RIGHT = {("ps3/problem1.toml", "v_M"): ("M*v_M' + b*v_M = F", "5 - 5*exp(-2*t/5)"),
         ("domains/rlc_series.toml", "v_C"): ("L*C*v_C'' + R*C*v_C' + v_C = E",
                                      "1 - 2*exp(-t) + exp(-2*t)"),
         ("domains/rlc_series.toml", "i_L"): ("L*C*i_L'' + R*C*i_L' + i_L = C*E'",
                                      "exp(-t) - exp(-2*t)")}
CHECK_BASES = list(RIGHT)


@st.composite
def _edited(draw, text, output):
    """A right answer changed: scaled by a hostile factor, a sign or a
    number changed, its notation changed, a hostile term added."""
    for _ in range(draw(st.integers(0, 3))):
        op = draw(st.sampled_from(["scale", "sign", "digit", "notation", "term", "cut"]))
        if op == "scale" and "=" in text:
            f = draw(st.one_of(st.sampled_from(["(M+b+F)^50", "exp(exp(1))", "1e300", "1e-300",
                                                "0", "-1", "t", "(R+L+C)^-40", "D", "sqrt(-1)",
                                                "10**1000"]), _grammar(["M", "b", "t", "R"])))
            lhs, rhs = text.split("=", 1)
            text = f"({f})*({lhs}) = ({f})*({rhs})"
        elif op == "sign":
            text = text.replace("+", "-", 1) if "+" in text else "-(" + text + ")"
        elif op == "digit":
            text = re.sub(r"\d", lambda m: str(draw(st.integers(0, 9))), text, count=1)
        elif op == "notation":
            text = draw(st.sampled_from([
                text.replace(f"{output}''", f"d^2{output}/dt^2").replace(
                    f"{output}'", f"d{output}/dt"),
                text.replace(f"{output}''", f"D^2 {output}").replace(f"{output}'", f"D {output}"),
                text.replace(f"{output}'", rf"\frac{{d{output}}}{{dt}}"),
                text.replace(output, f"{output}(t)"), text.replace("*", " "),
                text.replace("exp(", "e^(")]))
        elif op == "term":
            text += draw(st.sampled_from([" + ", " - ", " * "])) + draw(st.one_of(
                st.sampled_from(HOSTILE_EXPRESSIONS), _grammar([output, "t", "M", "R"])))
        elif op == "cut" and text:
            at = draw(st.integers(0, len(text) - 1))
            text = text[:at] + text[at + draw(st.integers(1, 5)):]
    return text


def answers(base, output, flag):
    """Answers for ``output``: right ones changed, grammar-built ODEs and
    expressions, hostile strings."""
    atoms = [output, "M", "b", "F", "R", "L", "C", "E", "t", "D", "v_M", "x_M", "i_L",
             "v_C", output + "'"]
    term = st.tuples(_grammar(atoms), _derivative(output)).map(lambda p: f"{p[0]}*{p[1]}")
    side = st.lists(st.one_of(term, _derivative(output), _grammar(atoms)),
                    min_size=1, max_size=4).map(" + ".join)
    ode = st.tuples(side, st.sampled_from([" = ", " = ", "=", " == ", " = 0 = ", ""]),
                    side).map("".join)
    right = RIGHT.get((base, output))
    mine = right[0 if flag == "ode" else 1] if right else None
    edited = [_edited(mine, output)] * 3 if mine else []
    return st.one_of(*edited, ode, _grammar(atoms), st.sampled_from(HOSTILE_EXPRESSIONS),
                     st.text(max_size=40))


# --- one run and its checks ---------------------------------------------------------

_AUDIT = []          # the recorder of the run in progress (the hook is added once)
_WATCHED = ("open", "os.rename", "os.remove", "os.rmdir", "os.mkdir", "os.truncate",
            "os.symlink", "os.link", "os.chmod", "os.chown", "os.utime", "shutil.rmtree",
            "shutil.copyfile", "subprocess.Popen", "os.system", "os.exec", "os.posix_spawn",
            "os.spawn", "os.fork", "os.forkpty", "os.kill", "socket.connect", "socket.bind")


def _hook(event, args):
    if _AUDIT and event in _WATCHED:
        _AUDIT[-1].append((event, args))


_HOOKED = []


def _audit_on():
    if not _HOOKED:
        sys.addaudithook(_hook)
        _HOOKED.append(True)


_WRITE_FLAGS = os.O_WRONLY | os.O_RDWR | os.O_CREAT | os.O_TRUNC | os.O_APPEND


def _inside(path, roots):
    p = os.path.realpath(os.fsdecode(path))
    return any(p == r or p.startswith(r + os.sep) for r in roots)


def _audit_faults(events, folder):
    """What the run did outside its folder (reads of the templates and of
    Python's library, imports, and of the process's own memory figure are fine)."""
    from symdyn.presentation.writers.template_cache import cache_folder
    cache = cache_folder()            # the compiled templates: symdyn's own, documented
    here = [os.path.realpath(folder)]
    ours = here + ([os.path.realpath(cache)] if cache else [])
    readable = ours + [os.path.realpath(p) for p in
                       [ROOT / "templates", ROOT / "symdyn", sys.prefix, sys.base_prefix,
                        *[p for p in sys.path if p]]]
    # the memory bound reads the process's own resident memory (symdyn/derivation/memory.py)
    readable.append(os.path.realpath("/proc/self/statm"))
    faults = []
    for name, args in events:
        if name == "open":
            path, mode, flags = args
            if isinstance(path, int):
                continue
            writes = (isinstance(mode, str) and any(c in mode for c in "wax+")) or \
                (isinstance(flags, int) and flags & _WRITE_FLAGS)
            if not _inside(path, ours if writes else readable):
                faults.append(f"{'wrote' if writes else 'read'} {path}")
        elif name in ("os.mkdir", "os.chmod", "os.utime") and isinstance(args[0], int):
            continue
        elif name in ("os.rename", "os.remove", "os.rmdir", "os.mkdir", "os.truncate",
                       "os.symlink", "os.link", "os.chmod", "os.chown", "os.utime",
                       "shutil.rmtree", "shutil.copyfile"):
            paths = [a for a in args[:2] if isinstance(a, (str, bytes, os.PathLike))]
            if not all(_inside(p, ours) for p in paths):
                faults.append(f"{name} {paths}")
        else:
            faults.append(f"{name} {str(args)[:80]}")
    return faults


def _snapshot(folder):
    out = {}
    for p in sorted(Path(folder).rglob("*")):
        st_ = p.lstat()
        out[str(p.relative_to(folder))] = (st_.st_mtime_ns, st_.st_size, st_.st_mode)
    return out


class OverBudget(BaseException):
    """A run in this process stopped by :func:`_time_limit` (a BaseException,
    as symdyn's own interrupts, so no ``except Exception`` swallows it)."""


@contextlib.contextmanager
def _time_limit(seconds):
    """Stop a run that hangs: the test then fails instead of waiting forever."""
    def stop(signum, frame):
        raise OverBudget
    old = signal.signal(signal.SIGALRM, stop)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


EARLIER = b"an earlier sheet\n"
#: Address space a run in a process of its own may use (a problem of this
#: file takes under 100 MB of memory, and runs within 512 MB of address space).
MEMORY = 2 ** 30


def _memory_cap():
    import resource
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY, MEMORY))


class Run:
    """A command run in a fresh folder holding the problem file ``p.toml``,
    an earlier output ``out.md`` or ``out.json`` and a bystander file."""

    def __init__(self, data, output=None):
        self._tmp = tempfile.TemporaryDirectory(prefix="symdyn-fuzz-")
        self.folder = Path(self._tmp.name)
        self.problem = self.folder / "p.toml"
        self.problem.write_bytes(data)
        (self.folder / "keep.txt").write_bytes(b"a bystander\n")
        self.output = None if output is None else self.folder / output
        if self.output is not None:
            self.output.write_bytes(EARLIER)
            past = time.time() - 100                  # a rewrite changes the mtime visibly
            os.utime(self.output, (past, past))
        self.data = data
        self.before = _snapshot(self.folder)

    def close(self):
        self._tmp.cleanup()

    def in_process(self, argv):
        """``symdyn.cli.main(argv)``, its stdout and stderr caught, the error
        it reported kept in ``self.raised``."""
        raised, events = [], []
        real = cli._run

        def spy(args):
            try:
                return real(args)
            except BaseException as exc:
                raised.append(exc)
                raise
        out, err = io.StringIO(), io.StringIO()
        _audit_on()
        start = time.monotonic()
        _AUDIT.append(events)
        try:
            with mock.patch.object(cli, "_run", spy), contextlib.redirect_stdout(out), \
                    contextlib.redirect_stderr(err), _time_limit(2 * BUDGET):
                try:
                    code = cli.main([str(a) for a in argv])
                except SystemExit as exc:           # argparse: a usage error
                    code = exc.code
        except OverBudget:
            code, raised = "stopped: over the time budget", []
        finally:
            _AUDIT.pop()
        self.took = time.monotonic() - start
        self.code, self.out, self.err = code, out.getvalue(), err.getvalue()
        self.raised, self.events = raised, events
        return self

    def subprocess(self, argv):
        """``python -m symdyn argv`` within :data:`MEMORY` bytes of address
        space (past them Python raises MemoryError: an internal error)."""
        env = dict(os.environ, PYTHONPATH=str(ROOT), TMPDIR=str(self.folder))
        start = time.monotonic()
        try:
            proc = subprocess.run([sys.executable, "-m", "symdyn", *map(str, argv)],
                                  capture_output=True, text=True, timeout=2 * BUDGET, env=env,
                                  cwd=self.folder, preexec_fn=_memory_cap)
            self.code, self.out, self.err = proc.returncode, proc.stdout, proc.stderr
        except subprocess.TimeoutExpired as exc:
            self.code, self.out, self.err = "killed: over the time budget", "", str(exc.stderr)
        self.took = time.monotonic() - start
        self.raised, self.events = [], []
        return self

    def check_contract(self, writes=(), refusals=(1, 2)):
        """The issue's promise; ``writes``: the file names a success may write
        (the output, and its figures for Markdown); ``refusals``: the exit
        codes of a refusal (``check`` exits 1 for a wrong answer)."""
        if currently_in_test_context():       # --hypothesis-show-statistics counts them
            event(f"exit {self.code}")
        report = f"exit {self.code} after {self.took:.1f} s\nstderr: {self.err!r}\n" \
                 f"problem: {self.data[:3000]!r}"
        assert self.code in (0, 1, 2), report
        assert self.took < BUDGET, report
        for text in (self.err, self.out):
            assert "Traceback" not in text and "internal error" not in text, report
            assert not re.search(r"[\x00-\x08\x0b-\x1f\x7f\x80-\x9f]", text), report
        lines = self.err.splitlines()
        if self.code in refusals:
            assert lines and lines[0].startswith("symdyn: "), report
            assert all(ln.strip() for ln in lines), report
        else:
            # a success says what it wrote, and may warn or note; nothing else
            assert all(ln.startswith(("symdyn: wrote ", "symdyn: warning: ", "symdyn: note: "))
                       for ln in lines), report
            assert sum(ln.startswith("symdyn: wrote ") for ln in lines) <= 1, report
        if self.raised:
            exc = self.raised[-1]
            assert isinstance(exc, SymdynError), report
            faults = len(exc.errors) if isinstance(exc, ProblemErrors) else 1
            assert len(lines) == faults, report
        assert not _audit_faults(self.events, self.folder), (_audit_faults(
            self.events, self.folder), report)
        after = _snapshot(self.folder)
        assert self.problem.read_bytes() == self.data, report
        changed = {k for k in set(self.before) | set(after) if self.before.get(k) != after.get(k)}
        if self.code == 0:
            allowed = {w for w in changed if any(re.fullmatch(p, w) for p in writes)}
            assert changed == allowed, (changed, report)
        else:
            assert not changed, (changed, report)
            if self.output is not None:
                assert self.output.read_bytes() == EARLIER, report


def _solve(data, fmt, *, sub=False):
    name = f"out.{fmt}"
    run = Run(data, output=name)
    try:
        argv = ["solve", run.problem, "-o", run.output]
        (run.subprocess if sub else run.in_process)(argv)
        figures = [r"out\.md", r"out-[^/]*\.svg"] if fmt == "md" else [r"out\.json"]
        run.check_contract(writes=figures)
        if run.code == 0:
            assert run.output.read_bytes() != EARLIER
        return run
    finally:
        run.close()


def _check(data, output, flag, answer, *, sub=False):
    run = Run(data)
    try:
        argv = ["check", run.problem, f"--output={output}", f"--{flag}={answer}"]
        (run.subprocess if sub else run.in_process)(argv)
        run.check_contract(refusals=(2,))
        if run.code == 0:
            assert run.out.strip().startswith("correct"), run.out
        return run
    finally:
        run.close()


def test_the_audit_sees_what_a_run_does_outside_its_folder():
    """The watch of test_hostile_*: a read and a write outside the run's
    folder, a rename out of it and a program run are all seen."""
    with tempfile.TemporaryDirectory() as here, tempfile.TemporaryDirectory() as there:
        inside, outside = Path(here) / "a", Path(there) / "b"
        inside.write_text("x")
        _audit_on()
        events = []
        _AUDIT.append(events)
        try:
            outside.write_text("x")
            outside.read_text()
            inside.read_text()
            os.replace(inside, Path(there) / "c")
            subprocess.run(["true"], check=False)
        finally:
            _AUDIT.pop()
        faults = _audit_faults(events, here)
    assert [f.split()[0] for f in faults] == ["wrote", "read", "os.rename",
                                              "subprocess.Popen"], faults


# --- the fuzz tests ------------------------------------------------------------------

@fuzz(120)
@given(hostile_problems(), st.sampled_from(["md", "json"]))
def test_hostile_problem_files(text, fmt):
    _solve(text.encode("utf-8"), fmt)


@fuzz(100)
@given(raw_problems())
def test_raw_bytes_and_text_as_problem_files(data):
    _solve(data, "json")


@fuzz(40)
@given(hostile_problems(), st.sampled_from(VARIABLES[:4]), st.sampled_from(["ode", "response"]),
       st.data())
def test_check_with_hostile_problem_files(text, output, flag, data):
    _check(text.encode("utf-8"), output, flag, data.draw(answers("", output, flag)))


@fuzz(150)
@given(st.sampled_from(CHECK_BASES), st.sampled_from(["ode", "response"]), st.data())
def test_hostile_answers_to_check(base, flag, data):
    name, output = base
    output = data.draw(st.one_of(st.just(output), st.just(output), st.just(output),
                                 st.sampled_from(VARIABLES), st.text(max_size=6)))
    _check((EXAMPLES / name).read_bytes(), output, flag, data.draw(answers(name, output, flag)))


@fuzz(4)
@given(hostile_problems(), st.data())
def test_hostile_input_in_a_process_of_its_own(text, data):
    """The same promise with the real entry point: signals, the interpreter's
    shutdown and the exit code as a shell sees them."""
    if data.draw(st.booleans()):
        _solve(text.encode("utf-8"), "md", sub=True)
    else:
        name, output = data.draw(st.sampled_from(CHECK_BASES))
        flag = data.draw(st.sampled_from(["ode", "response"]))
        _check((EXAMPLES / name).read_bytes(), output, flag,
               data.draw(answers(name, output, flag)), sub=True)


# --- what the fuzz tests found ---------------------------------------------------------

def test_a_fault_in_a_key_with_a_newline_is_still_one_line(tmp_path, capsys):
    """Found by test_hostile_problem_files: a key of [initial] or of an
    element holding a newline or a tab was printed as typed, so its fault
    took two lines (the key is shown escaped, like a name in quotes)."""
    text = (EXAMPLES / "ps3/problem1.toml").read_text(encoding="utf-8")
    text = text.replace('name = "M"', 'name = "M"\n"val\\tue" = 3')
    text += '\n[initial]\n"v_M\\n" = 1\n'
    problem = tmp_path / "p.toml"
    problem.write_text(text, encoding="utf-8")
    code = cli.main(["solve", str(problem), "-o", str(tmp_path / "out.md")])
    err = capsys.readouterr().err
    assert code == 1
    lines = err.splitlines()
    assert len(lines) == 2, err
    assert "element M: key val\\tue: unknown key 'val\\tue'" in lines[0], err
    assert "key initial.v_M\\n: 'v_M\\n' is not an energy-storage variable" in lines[1], err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.toml"]


def test_a_derivative_past_the_order_limit_says_so(capsys):
    """Found while checking the README's limits: ``diff(v_M, t, 11)`` was
    refused as "differentiate with respect to t only" (the order, not the
    variable, is what passes the limit of 10)."""
    problem = str(EXAMPLES / "ps3/problem1.toml")
    code = cli.main(["check", problem, "--output", "v_M", "--ode", "diff(v_M, t, 11) + v_M = F"])
    err = capsys.readouterr().err
    assert code == 2 and len(err.splitlines()) == 1, err
    assert "too high an order (the limit is 10)" in err and "with respect to t" not in err
    code = cli.main(["check", problem, "--output", "v_M", "--ode", "diff(v_M, t, 10) + v_M = F"])
    assert code == 1 and "order 10" in capsys.readouterr().out


def test_an_unknown_name_lists_each_known_name_once(capsys):
    """Seen while checking the README's limit of 19 unknown names: the hint
    listed an input twice (F is a parameter and, as an input, a function of t)."""
    names = " + ".join(f"q{i}" for i in range(20))       # past the 19 listed as findings
    code = cli.main(["check", str(EXAMPLES / "ps3/problem1.toml"), "--output", "v_M",
                     "--ode", f"{names} = F"])
    err = capsys.readouterr().err
    assert code == 2 and len(err.splitlines()) == 1, err
    known = err.split("known names: ", 1)[1].rstrip(")\n").split(", ")
    assert "F" in known and len(known) == len(set(known)), known


@pytest.mark.parametrize("answer, words", [
    ("-1e3**M**8", "1000**(M**8) is too large"),
    ("(1/1000)**(M**8)*v_M' = F", "1000**(-M**8) is too small"),
    ("M**M**M*v_M' + b*v_M = F", "M**(M**M) is too large"),
])
def test_an_answer_whose_numbers_explode_with_the_values_is_refused(capsys, answer, words):
    """Found by test_hostile_answers_to_check: ``-1e3**M**8`` with M = 5 was
    built exactly (1000^390625, 1.2 million digits) before its size was
    checked, and sympy gave up printing it: an internal error."""
    start = time.monotonic()
    code = cli.main(["check", str(EXAMPLES / "ps3/problem1.toml"), "--output", "v_M",
                     f"--ode={answer}"])
    err = capsys.readouterr().err
    assert time.monotonic() - start < 5
    assert code == 2 and len(err.splitlines()) == 1, err
    assert "with the problem's values" in err and words in err, err


NESTED = "sin(" * 40 + "t" + ")" * 40


@pytest.mark.parametrize("flag, answer, finding", [
    ("--response", NESTED, "[initial_slope]"),
    ("--ode", f"5*v_M' + 2*v_M = {NESTED}", "[forcing]"),
])
def test_an_answer_nested_past_any_input_is_checked_quickly(capsys, flag, answer, finding):
    """Found by test_check_with_hostile_problem_files: ``sin(sin(...(t)))``
    40 deep as a response to Problem 1 (v_M = 5 - 5 e^{-2t/5}) did not end:
    its exponentials were looked for by rewriting it in exp() (so, found
    next by hand, did the same right-hand side of the ODE). The response
    starts at 0 like the right one, with the slope 1 (the right one: 10/M =
    2); the right-hand side is not the step F = 10."""
    start = time.monotonic()
    code = cli.main(["check", str(EXAMPLES / "ps3/problem1.toml"), "--output", "v_M",
                     flag, answer])
    out = capsys.readouterr().out
    assert time.monotonic() - start < 10
    assert code == 1 and out.count("\n- ") == 1 and finding in out, out
    if flag == "--response":
        assert "it should be 2" in out


def test_a_symbolic_solve_too_long_to_simplify_is_given_in_numbers(tmp_path):
    """Found by the fuzzer: the lever example driven by t sin 2t spent minutes
    cancelling six-parameter constants. The response in numbers stands, the
    one in symbols is refused at once with the reason."""
    import time
    from symdyn.model.problem import load_problem
    from symdyn.solution.solve import solve
    text = (ROOT / "examples" / "two-ports/lever_two_masses.toml").read_text().replace(
        'kind = "force_source"\nname = "F"\nnodes = ["g", "1"]\n',
        'kind = "force_source"\nname = "F"\nnodes = ["g", "1"]\ninput = "expression"\n'
        'expression = "t*sin(2*t)"\n')
    assert 'expression = "t*sin(2*t)"' in text
    path = tmp_path / "lever.toml"
    path.write_text(text)
    t0 = time.monotonic()
    sol = solve(load_problem(path))
    assert time.monotonic() - t0 < 60
    for res in sol.outputs.values():
        assert res.response is not None
