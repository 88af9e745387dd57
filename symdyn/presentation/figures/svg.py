"""A small SVG canvas for the sheet's two figures, with math labels.

The figures are a few lines, arcs, circles and labels, so they are written
as SVG directly: the output is deterministic, small (text stays text) and
costs milliseconds, where importing a plotting library alone would cost
more than solving a problem. Labels take the LaTeX that the sheet prints
(:func:`symdyn.presentation.text.latex.name_latex`): letters in italics, Greek letters,
``\\mathrm{...}``, dots, and nested sub- and superscripts.

>>> [(r.text, r.italic, r.level) for r in math_runs("T_{b_{1}}")]
[('T', True, 0), ('b', True, -1), ('1', False, -2)]
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ...parsing.notation import GREEK_LETTERS
from ..text.usertext import xml_text

__all__ = ["Canvas", "math_runs", "label_runs", "nice_ticks", "tick_text", "axis_ticks"]

GREEK = GREEK_LETTERS          #: (the parser's table)
ACCENTS = {"dot": "\u0307", "ddot": "\u0308", "dddot": "\u20db", "hat": "\u0302",
           "bar": "\u0304", "tilde": "\u0303"}
SPACES = {",": "\u2009", ";": " ", " ": " ", "quad": "\u2003", ":": " ", "!": ""}
SYMBOLS = {"angle": "\u2220", "circ": "\u2218", "infty": "\u221e", "cdot": "\u00b7",
           "times": "\u00d7", "pm": "\u00b1", "approx": "\u2248", "surd": "\u221a",
           "leq": "\u2264", "geq": "\u2265"}
FONT = "DejaVu Sans, Helvetica, Arial, sans-serif"
SUB_SCALE = 0.72


@dataclass
class Run:
    """A piece of label text: its characters, slant and script level
    (0 the baseline, -1 a subscript, +1 a superscript, ...)."""

    text: str
    italic: bool
    level: int


def _tokens(s):
    i = 0
    while i < len(s):
        c = s[i]
        if c == "\\":
            j = i + 1
            while j < len(s) and s[j].isalpha():
                j += 1
            if j == i + 1 and j < len(s):          # \, \; \  \!
                j += 1
            yield ("cmd", s[i + 1:j])
            i = j
        else:
            yield ("chr", c)
            i += 1


def _group(tokens, pos):
    """``(tokens of the group or single token at pos, next pos)``."""
    if pos >= len(tokens):
        return [], pos
    if tokens[pos] == ("chr", "{"):
        depth, j = 1, pos + 1
        while j < len(tokens) and depth:
            if tokens[j] == ("chr", "{"):
                depth += 1
            elif tokens[j] == ("chr", "}"):
                depth -= 1
            j += 1
        return tokens[pos + 1:j - 1], j
    return [tokens[pos]], pos + 1


def _runs(tokens, level, upright, out):
    pos = 0
    while pos < len(tokens):
        kind, val = tokens[pos]
        if kind == "chr" and val in "_^":
            grp, pos = _group(tokens, pos + 1)
            _runs(grp, level - 1 if val == "_" else level + 1, upright, out)
            continue
        if kind == "chr" and val in "{}":
            grp, pos = _group(tokens, pos) if val == "{" else ([], pos + 1)
            _runs(grp, level, upright, out)
            continue
        pos += 1
        if kind == "cmd":
            if val in GREEK:
                out.append(Run(GREEK[val], val[0].islower() and not upright, level))
            elif val in ("mathrm", "text", "operatorname", "rm"):
                grp, pos = _group(tokens, pos)
                _runs(grp, level, True, out)
            elif val in ACCENTS:
                grp, pos = _group(tokens, pos)
                inner = []
                _runs(grp, level, upright, inner)
                if inner:
                    inner[-1] = Run(inner[-1].text + ACCENTS[val], inner[-1].italic, level)
                out.extend(inner)
            elif val in SPACES:
                out.append(Run(SPACES[val], False, level))
            elif val in SYMBOLS:
                out.append(Run(SYMBOLS[val], False, level))
            else:
                out.append(Run(val, False, level))
            continue
        if val in "=<>" and not upright:
            val = f"\u2009{val}\u2009"               # thin spaces around a relation
        out.append(Run(val, val.isalpha() and not upright, level))


def math_runs(latex):
    """The runs of a LaTeX math label (adjacent alike characters merged)."""
    out = []
    _runs(list(_tokens(latex)), 0, False, out)
    merged = []
    for r in out:
        if merged and merged[-1].italic == r.italic and merged[-1].level == r.level:
            merged[-1] = Run(merged[-1].text + r.text, r.italic, r.level)
        else:
            merged.append(r)
    return merged


def label_runs(text):
    """Runs of a label mixing text and ``$math$`` (as ``"$v_{M}$ (m/s)"``)."""
    out = []
    for i, part in enumerate(text.split("$")):
        if not part:
            continue
        out.extend(math_runs(part) if i % 2 else [Run(part, False, 0)])
    return out


_esc = xml_text      # every text of a figure: escaped, only characters XML 1.0 allows


def _f(x):
    """A coordinate with two decimals, no trailing zeros ("-0" is "0")."""
    s = f"{x:.2f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def _cls(name):
    """`` class="name"`` (figures mark their parts for the tests), or nothing."""
    return f' class="{name}"' if name else ""


def text_width(runs, size):
    """An estimate of the width of runs in pixels (for margins)."""
    w = 0.0
    for r in runs:
        w += 0.6 * size * (SUB_SCALE ** abs(r.level)) * len(r.text)
    return w


class Canvas:
    """An SVG picture in pixel coordinates (y down), drawn in call order."""

    def __init__(self, width, height):
        self.width, self.height = width, height
        self.items = []

    def _stroke(self, color, width, dash):
        s = f'stroke="{color}" stroke-width="{_f(width)}"'
        if dash:
            s += f' stroke-dasharray="{" ".join(_f(d) for d in dash)}"'
        return s

    def polyline(self, pts, color="#000", width=1.0, dash=None, cap="butt", cls=None):
        p = " ".join(f"{_f(x)},{_f(y)}" for x, y in pts)
        self.items.append(f'<polyline{_cls(cls)} points="{p}" fill="none" '
                          f'{self._stroke(color, width, dash)}'
                          f' stroke-linecap="{cap}" stroke-linejoin="round"/>')

    def path(self, d, color="#000", width=1.0, dash=None, cls=None):
        """A path of SVG path data ``d`` (pixel coordinates), not filled."""
        self.items.append(f'<path{_cls(cls)} d="{d}" fill="none" '
                          f'{self._stroke(color, width, dash)}/>')

    def quad(self, p0, c, p1, color="#000", width=1.0, dash=None):
        d = f"M{_f(p0[0])},{_f(p0[1])} Q{_f(c[0])},{_f(c[1])} {_f(p1[0])},{_f(p1[1])}"
        self.items.append(f'<path d="{d}" fill="none" {self._stroke(color, width, dash)}/>')

    def cubic(self, p0, c1, c2, p1, color="#000", width=1.0, dash=None):
        d = (f"M{_f(p0[0])},{_f(p0[1])} C{_f(c1[0])},{_f(c1[1])} {_f(c2[0])},{_f(c2[1])} "
             f"{_f(p1[0])},{_f(p1[1])}")
        self.items.append(f'<path d="{d}" fill="none" {self._stroke(color, width, dash)}/>')

    def circle(self, x, y, r, fill="#000", stroke=None, width=1.0, cls=None):
        s = f' {self._stroke(stroke, width, None)}' if stroke else ""
        self.items.append(f'<circle{_cls(cls)} cx="{_f(x)}" cy="{_f(y)}" r="{_f(r)}" '
                          f'fill="{fill}"{s}/>')

    def rect(self, x, y, w, h, fill="#fff", stroke="#000", width=1.0):
        self.items.append(f'<rect x="{_f(x)}" y="{_f(y)}" width="{_f(w)}" height="{_f(h)}" '
                          f'fill="{fill}" {self._stroke(stroke, width, None)}/>')

    def polygon(self, pts, fill="#000"):
        p = " ".join(f"{_f(x)},{_f(y)}" for x, y in pts)
        self.items.append(f'<polygon points="{p}" fill="{fill}"/>')

    def arrowhead(self, tip, direction, length=9.0, half=3.4, fill="#000"):
        """A filled triangle with its tip at ``tip`` pointing along ``direction``
        (pixel coordinates)."""
        dx, dy = direction
        n = math.hypot(dx, dy) or 1.0
        ux, uy = dx / n, dy / n
        bx, by = tip[0] - ux * length, tip[1] - uy * length
        self.polygon([tip, (bx - uy * half, by + ux * half), (bx + uy * half, by - ux * half)],
                     fill)

    def text(self, x, y, runs, size=10.0, anchor="start", valign="baseline", color="#000",
             rotate=None, cls=None):
        """Runs of text at (x, y); ``valign`` is baseline, center, top or bottom."""
        shift = {"baseline": 0.0, "center": 0.35, "top": 0.78, "bottom": -0.22}[valign] * size
        if anchor not in ("start", "middle", "end"):
            raise ValueError(f"text anchor {anchor!r}")
        attrs = f'x="{_f(x)}" y="{_f(y + shift)}" font-size="{_f(size)}" text-anchor="{anchor}"'
        if color != "#000":
            attrs += f' fill="{color}"'
        if rotate is not None:
            attrs += f' transform="rotate({_f(rotate)} {_f(x)} {_f(y)})"'
        spans, offset = [], 0.0
        for r in runs:
            fs = size * SUB_SCALE ** abs(r.level)
            target = 0.0
            for lv in range(1, abs(r.level) + 1):
                step = size * SUB_SCALE ** (lv - 1) * (0.28 if r.level < 0 else 0.42)
                target += step if r.level < 0 else -step
            a = ""
            if abs(target - offset) > 1e-9:
                a += f' dy="{_f(target - offset)}"'
            offset = target
            if r.level:
                a += f' font-size="{_f(fs)}"'
            if r.italic:
                a += ' font-style="italic"'
            spans.append(f"<tspan{a}>{_esc(r.text)}</tspan>" if a else _esc(r.text))
        self.items.append(f'<text{_cls(cls)} xml:space="preserve" {attrs}>{"".join(spans)}</text>')

    def svg(self):
        head = (f'<svg xmlns="http://www.w3.org/2000/svg" width="{_f(self.width)}pt" '
                f'height="{_f(self.height)}pt" viewBox="0 0 {_f(self.width)} {_f(self.height)}" '
                f'font-family="{FONT}">\n')
        return head + '<rect width="100%" height="100%" fill="#fff"/>\n' + \
            "\n".join(self.items) + "\n</svg>\n"


def nice_ticks(lo, hi, target=8):
    """Round tick values covering [lo, hi] (1, 2, 2.5 or 5 times a power of ten)."""
    span = hi - lo
    if not span > 0:
        return [lo]
    raw = span / target
    mag = 10 ** math.floor(math.log10(raw))
    step = next(m * mag for m in (1, 2, 2.5, 5, 10) if m * mag >= raw)
    first = math.ceil(lo / step - 1e-9)
    ticks = []
    k = first
    while k * step <= hi + 1e-9 * step:
        ticks.append(k * step)
        k += 1
    return ticks


def tick_text(values):
    """Tick labels with one number of decimals for the whole axis."""
    if len(values) < 2:
        return [f"{v:g}" for v in values]
    decimals = 0
    while decimals < 8 and any(abs(round(v, decimals) - v) > 1e-9 * max(1.0, abs(v))
                               for v in values):
        decimals += 1
    big = max(abs(v) for v in values)
    if big >= 1e5 or 0 < big < 1e-3:
        return [_sci(v) for v in values]
    step = abs(values[1] - values[0])
    return [(f"{v:.{decimals}f}" if abs(v) > 1e-12 * step else f"{0:.{decimals}f}")
            .replace("-", "\u2212") for v in values]


def axis_ticks(values):
    """``(labels, e)``: tick labels of an axis in engineering notation, the
    values divided by ``10**e`` (e a multiple of 3, 0 unless the largest
    tick is under 0.01 or at least 10^4), with one number of decimals for
    the axis (ASCII minus signs).

    >>> axis_ticks([0, 2e-5, 4e-5])
    (['0', '20', '40'], -6)
    >>> axis_ticks([0, 50000.0, 100000.0])
    (['0', '50', '100'], 3)
    """
    big = max([abs(v) for v in values] + [0.0])
    e = 0
    if big >= 1e4 or 0 < big < 1e-2:
        e = 3 * math.floor(math.log10(big) / 3)
    scaled = [v / 10.0 ** e for v in values]
    decimals = 0
    while decimals < 8 and any(abs(round(v, decimals) - v) > 1e-9 * max(1.0, abs(v))
                               for v in scaled):
        decimals += 1
    step = abs(scaled[1] - scaled[0]) if len(scaled) > 1 else 1.0
    return [f"{v:.{decimals}f}" if abs(v) > 1e-12 * step else f"{0:.{decimals}f}"
            for v in scaled], e


def _sci(v):
    if v == 0:
        return "0"
    m, e = f"{v:.2e}".split("e")
    m = m.rstrip("0").rstrip(".")
    return f"{m}e{int(e)}".replace("-", "\u2212")
