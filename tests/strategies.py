"""Hypothesis strategies for symdyn's input: valid problem files, hostile
ones, and answers (issue 34).

* :func:`valid_problems` draws translational networks as a user writes them:
  1 to 4 masses, a spring or damper chain joining them (so the graph is
  connected), extra springs and dampers between any two nodes or ground, a
  force source on a mass with a step, impulse, ramp or sinusoid, random
  rational values, outputs a mass velocity and a spring force. Each draw is a
  ``Drawn`` with the TOML text and what it holds; it shrinks towards one mass
  and one damper.
* :func:`hostile_problems` draws one valid problem and breaks it in one
  place (a key's type or value, an element's kind, nodes or name, a
  parameter's expression, the TOML itself), and says where: the file's
  element and key a refusal must name (``Drawn.where``).
* :func:`answers` draws ODE and response answers for ``check`` and
  ``grade``: right-looking ones with random coefficients and hostile text.

Nothing here imports symdyn: the strategies write text as a user would,
from the README's format.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from fractions import Fraction

from hypothesis import settings
from hypothesis import strategies as st

__all__ = ["Drawn", "valid_problems", "hostile_problems", "answers", "HOSTILE_TEXT",
           "examples"]


def examples(n):
    """``n`` examples, or the profile's when a longer profile is loaded
    (``pytest --hypothesis-profile long``: see tests/conftest.py)."""
    return max(n, settings.default.max_examples) if settings.default.max_examples > 100 else n


@dataclass
class Drawn:
    """A drawn problem file: its text, its element names, its outputs, and,
    for a broken one, ``where``: the names a refusal must give (the element,
    the key; any one of them in the message is enough when ``any_of``)."""
    text: str
    elements: list = field(default_factory=list)
    outputs: list = field(default_factory=list)
    where: tuple = ()
    what: str = ""


#: Expressions a hostile user writes where a value or an answer goes.
HOSTILE_TEXT = [
    "(" * 60 + "M1" + ")" * 60, "10**10**10", "exp(exp(exp(100)))", "M1**1001", "1/0",
    "__import__('os').system('true')", "lambda: 0", "open('/etc/passwd')", "M1.__class__",
    "x" * 2001, "+".join(["M1"] * 1000), "\x00", "\x1b[2J", "", "  ", "nan", "oo", "zoo",
    "1e309", "sqrt(-1)", "log(0)", "M1 = b", "M1 if b else F", "[M1]", "'M1'", "é",
    r"\input{/etc/passwd}", "diff(t, t, 11)", "t**1000", "(M1+b+F)**100", "9" * 101,
]

_RATIONALS = st.fractions(min_value=Fraction(1, 10), max_value=Fraction(50),
                          max_denominator=12).filter(lambda q: q > 0)


def _value(q):
    return str(q.numerator) if q.denominator == 1 else f'"{q.numerator}/{q.denominator}"'


_INPUTS = st.sampled_from(['"step"', '"impulse"', '"ramp"', '"sin"\nfrequency = 2',
                           '"cos"\nfrequency = "3/2"', '"exp"\nrate = 2'])


@st.composite
def valid_problems(draw):
    """A valid translational problem file (see the module's docstring)."""
    n = draw(st.integers(1, 4))
    nodes = [str(i + 1) for i in range(n)]
    params, elements = {}, []

    def add(kind, name, ends, value):
        params[name] = value
        elements.append((kind, name, ends))

    for i, node in enumerate(nodes):
        add("mass", f"M{i + 1}", [node], draw(_RATIONALS))
    links = 0
    for i in range(n):                      # a chain, the last to ground
        far = nodes[i + 1] if i + 1 < n else "g"
        links += 1
        kind = draw(st.sampled_from(["spring", "damper"]))
        add(kind, f"{'k' if kind == 'spring' else 'b'}{links}", [nodes[i], far],
            draw(_RATIONALS))
    for _ in range(draw(st.integers(0, 2))):
        a, b = draw(st.lists(st.sampled_from([*nodes, "g"]), min_size=2, max_size=2,
                             unique=True))
        links += 1
        kind = draw(st.sampled_from(["spring", "damper"]))
        add(kind, f"{'k' if kind == 'spring' else 'b'}{links}", [a, b], draw(_RATIONALS))
    at = draw(st.sampled_from(nodes))
    amp = draw(st.fractions(min_value=-20, max_value=20, max_denominator=4)
               .filter(lambda q: q != 0))
    lines = ['title = "A drawn network"', "", "[parameters]"]
    lines += [f"{k} = {_value(v)}" for k, v in params.items()]
    lines.append(f"F = {_value(amp)}")
    lines += ["", "[[element]]", 'kind = "force_source"', 'name = "F"',
              f'nodes = ["g", "{at}"]', f"input = {draw(_INPUTS)}"]
    for kind, name, ends in elements:
        lines += ["", "[[element]]", f'kind = "{kind}"', f'name = "{name}"',
                  "nodes = [" + ", ".join(f'"{e}"' for e in ends) + "]"]
    springs = [name for kind, name, _ in elements if kind == "spring"]
    outputs = [f"v_M{draw(st.integers(1, n))}"] + ([f"F_{springs[0]}"] if springs else [])
    lines += ["", "[solve]", "outputs = [" + ", ".join(f'"{o}"' for o in outputs) + "]", ""]
    return Drawn("\n".join(lines), ["F", *(e[1] for e in elements)], outputs)


def _replace_line(text, old, new):
    assert old in text, old
    return text.replace(old, new, 1)


@st.composite
def hostile_problems(draw):
    """A valid problem broken in one place; ``where`` names it."""
    base = draw(valid_problems())
    text = base.text
    how = draw(st.sampled_from(["value", "kind", "nodes", "name", "key", "output", "toml",
                                "expression", "input"]))
    if how == "value":                      # a parameter's value of a wrong type or range
        bad = draw(st.sampled_from(['"abc"', "-1", "0", "1e400", "[1, 2]", "{ a = 1 }",
                                    "true", '"1e13"', '"-5"', '""']))
        return Drawn(_replace_line(text, "M1 = ", f"M1 = {bad}\nX_ = "), where=("M1",),
                     what=f"parameter M1 = {bad}")
    if how == "expression":
        bad = draw(st.sampled_from(HOSTILE_TEXT))
        return Drawn(_replace_line(text, "M1 = ", f"M1 = {json.dumps(bad)}\nX_ = "),
                     where=("M1",), what=f"parameter M1 = {bad!r}")
    if how == "kind":
        bad = draw(st.sampled_from(["masss", "Spring", "", "resistor ", "1", "__class__"]))
        return Drawn(_replace_line(text, 'kind = "mass"', f'kind = "{bad}"'),
                     where=("M1", "kind"), what=f"kind {bad!r}")
    if how == "nodes":
        bad = draw(st.sampled_from(['[]', '["1", "1"]', '"1"', '[1]', '["1", "2", "3"]']))
        return Drawn(_replace_line(text, 'nodes = ["g", ', f'nodes = {bad}\nx_ = ['),
                     where=("F", "nodes"), what=f"force source nodes {bad}")
    if how == "name":
        bad = draw(st.sampled_from(["", "1M", "M b", "t", "M2\n"]))  # each refused, checked
        return Drawn(_replace_line(text, 'name = "F"', f"name = {json.dumps(bad)}"),
                     where=("name", "F"), what=f"force source named {bad!r}")
    if how == "key":                        # an unknown key in an element
        return Drawn(_replace_line(text, 'name = "M1"', 'name = "M1"\nmasss = 3'),
                     where=("M1", "masss"), what="unknown key masss")
    if how == "output":
        bad = draw(st.sampled_from(["v_Q", "F_M1", "", "x_", "v_M9"]))
        return Drawn(_replace_line(text, "outputs = [", f'outputs = ["{bad}", '),
                     where=("outputs",), what=f"output {bad!r}")
    if how == "input":
        bad = draw(st.sampled_from(['"stepp"', "3", '{ kind = "sin" }', '"sin"\nfrequency = -1',
                                    '"sin"\nfrequency = "1e13"', '"exp"\nrate = "abc"',
                                    '"expression"\nexpression = "t**13"',
                                    '"expression"\nexpression = "exp(exp(exp(t)))"']))
        head, sep, rest = text.partition("input = ")
        rest = rest.split("\n", 1)[1]
        if rest.startswith(("frequency = ", "rate = ")):   # the drawn input's own key
            rest = rest.split("\n", 1)[1]
        return Drawn(f"{head}{sep}{bad}\n{rest}", where=("F", "input"),
                     what=f"input {bad}")
    cut = draw(st.integers(1, len(text) - 1))       # broken TOML: a file cut short + junk
    return Drawn(text[:cut] + draw(st.sampled_from(['"', "[[", "= =", "\x00", "[parameters]"])),
                 where=(), what="broken TOML")


_COEF = st.fractions(min_value=-20, max_value=20, max_denominator=5)


def _num(q):
    return str(q) if q.denominator == 1 else f"({q.numerator}/{q.denominator})"


@st.composite
def answers(draw, output="v_M"):
    """``(kind, text)``: an ODE or a response, plausible or hostile."""
    kind = draw(st.sampled_from(["ode", "response"]))
    how = draw(st.sampled_from(["plausible", "plausible", "hostile", "mangled"]))
    if how == "hostile":
        return kind, draw(st.sampled_from(HOSTILE_TEXT))
    if kind == "ode":
        a, b, c = draw(_COEF), draw(_COEF), draw(_COEF)
        text = f"{_num(a)}*{output}' + {_num(b)}*{output} = {_num(c)}*F"
    else:
        a, r = draw(_COEF), draw(_COEF)
        text = f"{_num(a)}*(1 - exp({_num(r)}*t))"
    if how == "mangled":                    # a plausible answer cut or spliced
        i = draw(st.integers(0, len(text)))
        text = text[:i] + draw(st.sampled_from(["", "(", "'", "=", "**", "*exp(", "\n"])) \
            + text[i + draw(st.integers(0, 3)):]
    return kind, text
