"""The sheet's LaTeX as MathML, for the HTML writer.

Reads the LaTeX the printer writes (:mod:`symdyn.presentation.text.latex`,
the same formulas the PDF sets) and returns MathML through ``latex2mathml``.
That converter does not lay out ``aligned``: it would leave each ``&`` as a
stray ``<mi>&amp;</mi>``, so an aligned display is split here into its rows and
columns (at the top level only: a matrix inside keeps its own) and set as an
``<mtable>``, its columns aligned right, left as amsmath aligns them (the
attributes for MathML's renderers, the classes ``r`` and ``l`` for the
page's style: MathML Core, as Chromium has it, aligns by CSS); the tag
column (after ``&&``) is set apart at the right. The few macros the
Markdown dialect writes that the converter does not know are rewritten
first (``\\_`` inside ``\\text``).

>>> "mtable" in tex_mathml(r"\\begin{aligned}a &= b \\\\ c &= d\\end{aligned}", True)
True
>>> "merror" in tex_mathml(r"\\frac{1}{s + 1}")
False
"""

from __future__ import annotations

import re

__all__ = ["tex_mathml", "split_top", "MATHML_NS"]

MATHML_NS = "http://www.w3.org/1998/Math/MathML"
_ALIGNED = re.compile(r"^\s*\\begin\{aligned\}(.*)\\end\{aligned\}\s*$", re.S)
_TEXT = re.compile(r"\\text\{([^{}]*)\}")
_OUTER = re.compile(r"^<math[^>]*>(.*)</math>$", re.S)
_ROMAN_LETTER = re.compile(r"\\mathrm\{([A-Za-z])\}")


def _prepare(tex):
    """What the converter does not read (or reads wrongly), rewritten:
    ``\\_`` in ``\\text``; ``\\mathrm{s}`` (one letter, which it sets
    italic) as text."""
    tex = _TEXT.sub(lambda m: "\\text{" + m.group(1).replace("\\_", "_") + "}", tex)
    return _ROMAN_LETTER.sub(r"\\text{\1}", tex)


def split_top(tex, sep):
    """``tex`` split at each ``sep`` (``\\\\`` or ``&``) outside braces and
    environments.

    >>> split_top(r"a & \\begin{bmatrix} 1 & 2 \\end{bmatrix} & {x & y}", "&")
    ['a ', ' \\\\begin{bmatrix} 1 & 2 \\\\end{bmatrix} ', ' {x & y}']
    """
    parts, depth, env, start, i = [], 0, 0, 0, 0
    while i < len(tex):
        c = tex[i]
        if c == "\\":
            if tex.startswith("\\begin{", i):
                env += 1
            elif tex.startswith("\\end{", i):
                env -= 1
            elif depth == 0 and env == 0 and tex.startswith(sep, i):
                parts.append(tex[start:i])
                i += len(sep)
                start = i
                continue
            i += 2
            continue
        if c == "{":
            depth += 1
        elif c == "}":
            depth -= 1
        elif c == sep and depth == 0 and env == 0:
            parts.append(tex[start:i])
            start = i + 1
        i += 1
    parts.append(tex[start:])
    return parts


_FUNCTION = re.compile(r"(?<!^)<mi>(sin|cos|tan|cot|sec|csc|sinh|cosh|tanh|arcsin|arccos|arctan|"
                       r"exp|log|ln)</mi>")
_NESTED = re.compile(r"\\begin\{aligned\}(\[[tcb]\])?")
_SLOT = "symdynslot"


def _nested(tex):
    """``tex`` with each ``aligned`` inside it (a long factor broken in its
    parentheses, ``\\begin{aligned}[t]``) taken out: ``(tex, [bodies])``, each
    body's place marked ``\\text{symdynslotN}``."""
    bodies, out, pos = [], [], 0
    while (m := _NESTED.search(tex, pos)) is not None:
        depth, i = 1, m.end()
        while depth and i < len(tex):
            if tex.startswith("\\begin{aligned}", i):
                depth, i = depth + 1, i + len("\\begin{aligned}")
            elif tex.startswith("\\end{aligned}", i):
                depth, i = depth - 1, i + len("\\end{aligned}")
            else:
                i += 1
        out.append(tex[pos:m.start()] + f"\\text{{{_SLOT}{len(bodies)}}}")
        bodies.append(tex[m.end():i - len("\\end{aligned}")])
        pos = i
    out.append(tex[pos:])
    return "".join(out), bodies


def _inner(tex):
    """The MathML of ``tex`` without its ``<math>`` element."""
    from latex2mathml.converter import convert

    tex, bodies = _nested(tex.strip())
    if not tex:
        return "<mrow></mrow>"
    out = convert(_prepare(tex))
    m = _OUTER.match(out)
    out = m.group(1) if m else out
    # a function's name set apart from a factor before it by a thin space, as TeX sets it
    out = _FUNCTION.sub(r'<mspace width="0.1667em"></mspace><mi>\1</mi>', out)
    for k, body in enumerate(bodies):
        out = out.replace(f"<mtext>{_SLOT}{k}</mtext>", _aligned(body, inner=True))
    return out


def _aligned(body, inner=False):
    """The rows of an aligned display as an ``<mtable>`` (``inner``: inside a
    formula, its rows closer)."""
    rows = [split_top(r, "&") for r in split_top(body, "\\\\") if r.strip()]
    width = max(len(r) for r in rows)
    tagged = width >= 4
    cols = 2 if tagged else width
    out = []
    for cells in rows:
        main, tag = (cells[:2], cells[3:]) if tagged else (cells, [])
        tds = [f'<mtd columnalign="{side}" class="{side[0]}">{_inner(c)}</mtd>'
               for k, c in enumerate(main + [""] * (cols - len(main)))
               for side in ["right" if k % 2 == 0 else "left"]]
        if tagged:
            tds.append(f'<mtd columnalign="left" class="tag">{_inner("&".join(tag))}</mtd>')
        out.append("<mtr>" + "".join(tds) + "</mtr>")
    align = " ".join("right" if k % 2 == 0 else "left" for k in range(cols))
    if tagged:
        align += " left"
    spacing = "0.2em" if inner else "0.5em"
    kind = "inner" if inner else "aligned"
    return (f'<mtable class="{kind}" displaystyle="true" columnalign="{align}" '
            f'columnspacing="0 2em" rowspacing="{spacing}">{"".join(out)}</mtable>')


def tex_mathml(tex, display=False):
    """``tex`` (one formula, or an ``aligned`` display) as a ``<math>`` element."""
    m = _ALIGNED.match(tex)
    inner = _aligned(m.group(1)) if m else _inner(tex)
    mode = "block" if display else "inline"
    return f'<math xmlns="{MATHML_NS}" display="{mode}">{inner}</math>'
