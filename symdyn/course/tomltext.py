"""A variant's problem file as TOML text: the original text with the varied
values put in and the ``[variants]`` table taken out, everything else (comments
and layout too) kept.

The edit is checked by reading the result back: when it does not give exactly
the expected table (an unusual layout, an inline ``parameters = {...}``), the
file is written afresh from the table instead (:func:`dumps`), which keeps every
key and value but not the comments.

>>> text = 'title = "A"\\n[parameters]\\nM = 5  # kg\\n[variants]\\nM = [1, 2]\\n'
>>> print(variant_text(text, {"M": 2}), end="")
title = "A"
[parameters]
M = 2  # kg
"""

from __future__ import annotations

import copy
import math
import re
import tomllib
from fractions import Fraction

__all__ = ["variant_text", "dumps", "literal", "number_literal"]

_HEADER = re.compile(r"\s*\[\[?\s*([^\]]*?)\s*\]\]?\s*(#.*)?$")
_BARE = re.compile(r"[A-Za-z0-9_-]+")


def number_literal(x):
    """A TOML literal for an exact number: an integer, a decimal when it has a
    finite one, else a string (an expression, which the reader accepts).

    >>> number_literal(Fraction(5)), number_literal(Fraction(1, 4)), number_literal(Fraction(1, 3))
    ('5', '0.25', '"1/3"')
    """
    x = Fraction(x)
    if x.denominator == 1:
        return str(x.numerator)
    d, twos, fives = x.denominator, 0, 0
    while d % 2 == 0:
        d, twos = d // 2, twos + 1
    while d % 5 == 0:
        d, fives = d // 5, fives + 1
    if d != 1:
        return f'"{x.numerator}/{x.denominator}"'
    places = max(twos, fives)
    scaled = abs(x.numerator) * 10 ** places // x.denominator
    digits = str(scaled).rjust(places + 1, "0")
    text = f"{digits[:-places]}.{digits[-places:]}".rstrip("0").rstrip(".")
    return ("-" if x < 0 else "") + text


def _string(s):
    out = ['"']
    for c in s:
        if c == '"':
            out.append('\\"')
        elif c == "\\":
            out.append("\\\\")
        elif c == "\n":
            out.append("\\n")
        elif c == "\t":
            out.append("\\t")
        elif ord(c) < 0x20 or ord(c) == 0x7f:
            out.append(f"\\u{ord(c):04x}")
        else:
            out.append(c)
    return "".join(out) + '"'


def _key(k):
    return k if _BARE.fullmatch(k) else _string(k)


def literal(value):
    """A TOML literal for a value read from TOML (no tables)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, Fraction):
        return number_literal(value)
    if isinstance(value, str):
        return _string(value)
    if isinstance(value, list):
        return "[" + ", ".join(literal(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{_key(k)} = {literal(v)}" for k, v in value.items()) + "}"
    raise TypeError(f"no TOML literal for {type(value).__name__}")


def dumps(data):
    """TOML text for a table read from TOML (keys in order; tables and arrays
    of tables after the plain keys)."""
    lines = []

    def table(d, path):
        plain = {k: v for k, v in d.items() if not _is_table(v) and not _is_tables(v)}
        if path and (plain or not any(_is_table(v) for v in d.values())):
            lines.append(f"[{'.'.join(map(_key, path))}]")
        for k, v in plain.items():
            lines.append(f"{_key(k)} = {literal(v)}")
        for k, v in d.items():
            if _is_table(v):
                if lines and lines[-1] != "":
                    lines.append("")
                table(v, path + [k])
            elif _is_tables(v):
                for item in v:
                    if lines and lines[-1] != "":
                        lines.append("")
                    lines.append(f"[[{'.'.join(map(_key, path + [k]))}]]")
                    for kk, vv in item.items():
                        lines.append(f"{_key(kk)} = {literal(vv)}")

    table(data, [])
    return "\n".join(lines).strip("\n") + "\n"


def _is_table(v):
    return isinstance(v, dict)


def _is_tables(v):
    return isinstance(v, list) and bool(v) and all(isinstance(x, dict) for x in v)


def _lines(text):
    """``(line, inside)`` per line: ``inside`` when the line starts inside a
    multi-line string (no header or key is read there)."""
    inside = None
    for ln in text.splitlines(keepends=True):
        start = inside
        i = 0
        while i < len(ln):
            if inside:
                j = ln.find(inside, i)
                if j < 0:
                    break
                if inside == '"""':
                    k = j
                    while k > 0 and ln[k - 1] == "\\":
                        k -= 1
                    if (j - k) % 2:
                        i = j + 1
                        continue
                i, inside = j + 3, None
                continue
            c = ln[i]
            if c == "#":
                break
            if ln.startswith('"""', i) or ln.startswith("'''", i):
                inside, i = ln[i:i + 3], i + 3
                continue
            if c in "\"'":
                j = i + 1
                while j < len(ln) and ln[j] != c:
                    j += 2 if (c == '"' and ln[j] == "\\") else 1
                i = j + 1
                continue
            i += 1
        yield ln, start


def _replace_value(line, value_literal):
    """``key = VALUE  # comment`` with VALUE replaced, or None if the value is
    not a single-line one."""
    m = re.match(r"(\s*[^=]+?\s*=\s*)(.*?)(\r?\n)?$", line, re.S)
    if not m:
        return None
    head, rest, nl = m.group(1), m.group(2), m.group(3) or ""
    cuts = [i for i, c in enumerate(rest) if c == "#"] + [len(rest)]
    for cut in cuts:
        try:
            tomllib.loads("x = " + rest[:cut])
        except tomllib.TOMLDecodeError:
            continue
        tail = rest[cut:]
        value_end = len(rest[:cut].rstrip())
        return head + value_literal + rest[value_end:cut] + tail + nl
    return None


def variant_text(text, values, *, statement=None, title=None, comment=None):
    """The problem file ``text`` for a variant: ``values`` (name -> a TOML
    value or a Fraction) put into ``[parameters]``, the ``[variants]`` table
    removed, the statement and title replaced when given, and ``comment`` (a
    line) put first."""
    data = tomllib.loads(text)
    lits = {k: literal(v) for k, v in values.items()}
    expected = copy.deepcopy(data)
    expected.pop("variants", None)
    expected.setdefault("parameters", {})
    for k, lit in lits.items():
        expected["parameters"][k] = tomllib.loads("x = " + lit)["x"]
    top = {k: v for k, v in (("title", title), ("statement", statement)) if v is not None}
    expected.update(top)
    new = _edit(text, lits, top)
    if new is not None:
        try:
            ok = tomllib.loads(new) == expected
        except tomllib.TOMLDecodeError:
            ok = False
        if not ok:
            new = None
    if new is None:
        new = dumps(expected)
    new = new.rstrip() + "\n"
    if comment:
        new = f"# {comment}\n" + new
    return new


def _edit(text, lits, top):
    """The line edit of :func:`variant_text`, or None where it cannot be done.
    ``top``: top-level string keys to set (a key the file lacks is put first)."""
    out, section, drop, done = [], None, False, set()
    for ln, inside in _lines(text):
        if inside is not None:
            if not drop and section != "variants":
                out.append(ln)
            continue
        drop = False
        m = _HEADER.match(ln)
        if m and ln.lstrip().startswith("["):
            section = m.group(1).replace(" ", "")
            if section == "variants" or section.startswith("variants."):
                section = "variants"
                continue
        if section == "variants":
            continue
        if section == "parameters":
            k = re.match(r"\s*([A-Za-z][A-Za-z0-9_]*|\"[A-Za-z][A-Za-z0-9_]*\")\s*=", ln)
            if k and k.group(1).strip('"') in lits:
                new = _replace_value(ln, lits[k.group(1).strip('"')])
                if new is None:
                    return None
                ln = new
        k = re.match(r"\s*([A-Za-z]+)\s*=", ln) if section is None else None
        if k and k.group(1) in top:
            out.append(f"{k.group(1)} = {_multiline(top[k.group(1)])}\n")
            done.add(k.group(1))
            drop = True         # the old value's continuation lines go
            continue
        out.append(ln)
    head = [f"{k} = {_multiline(v)}\n" for k, v in top.items() if k not in done]
    return "".join(head + out)


def _multiline(s):
    """A TOML string for a statement: a multi-line basic string when it has
    newlines and nothing to escape there, else a basic string."""
    if "\n" in s and '"""' not in s and "\\" not in s and not any(
            ord(c) < 0x20 and c not in "\n\t" for c in s):
        body = s if s.startswith("\n") else "\n" + s
        if body.endswith('"'):
            body += "\\\n"
        return f'"""{body}"""'
    return _string(s)
