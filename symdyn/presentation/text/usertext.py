"""Text from a problem file, made safe for each output format.

A problem file is untrusted: its title, statement and node names (any
strings) must never reach TeX, Markdown, HTML or SVG as markup. Every piece
of such text goes through one of the functions here, chosen by where it is
printed:

* :func:`tex_rich` / :func:`md_rich` - a title or a statement. Math between
  ``$...$`` is read by the safe expression parser (:mod:`symdyn.parsing.expressions`,
  any name a plain symbol) and printed by the sheet's LaTeX printer
  (:mod:`symdyn.presentation.text.latex`); math that does not parse, and all other text, is
  escaped and shows as typed (dollars included). No user text reaches TeX
  raw, so ``\\input``, ``\\def`` or ``^^5c`` are just characters.
* :func:`tex_literal` / :func:`md_literal` - a name: everything escaped.
* :func:`md_block` - a statement in Markdown: as :func:`md_rich`, keeping its
  lines, with nothing at the start of a line read as a heading, list, quote,
  rule or code block.
* :func:`md_math_text` - text inside ``\\text{...}`` of a Markdown formula.
* :func:`prose_name` - a node name inside a sentence of the sheet (the same
  sentence goes to Markdown and LaTeX): plain when it is letters and digits,
  else upright math through :func:`symdyn.presentation.text.latex.text_math`.
* :func:`xml_text` - SVG text: escaped, and characters XML 1.0 does not
  allow replaced.
* :func:`md_url` - a link target (a file name), percent-encoded.
* :func:`html_rich` / :func:`html_literal` - a statement or a name in HTML for a
  learning platform (``symdyn export``): math as MathJax's ``\\(...\\)``, every
  other ``$`` and backslash inside a span MathJax ignores, ``{`` and ``}`` as
  character references (Moodle reads ``{1:NUMERICAL:...}`` in a question's text).

Control characters never pass: U+FFFD in Markdown and SVG, ``?`` in TeX.

>>> tex_rich(r"$\\input{/etc/passwd}$ and $k_1/m$")
'\\\\$\\\\textbackslash{}input\\\\{/etc/passwd\\\\}\\\\$ and $\\\\frac{k_{1}}{m}$'
>>> md_literal("<script>|x")
'&lt;script>\\\\|x'
"""

from __future__ import annotations

import re
import urllib.parse

import sympy

from ...errors import SymdynError
from ...model.units import parse_quantity
from ...parsing.expressions import DEFAULT_FUNCTIONS, parse_expression
from .latex import GREEK_NAMES, latex, quantity_latex, text_math

__all__ = ["tex_rich", "tex_literal", "md_rich", "md_literal", "md_block", "md_math_text",
           "md_url", "prose_name", "xml_text", "plain_text", "html_rich", "html_literal",
           "html_text",
           "MAX_MATH", "MAX_MATH_SPANS"]

MAX_MATH = 200           #: longest ``$...$`` span read as math (longer is text)
MAX_MATH_SPANS = 200     #: most spans read as math in one text (the rest is text)

# C0 controls but tab and newline, DEL, C1 controls, lone surrogates, non-characters
_CONTROL = re.compile("[\x00-\x08\x0b-\x1f\x7f-\x9f\ud800-\udfff\ufffe\uffff]")
_MATH_SPAN = re.compile(r"\$([^$]+)\$")
_NAME = re.compile(r"[A-Za-z][A-Za-z0-9]*(?:_[A-Za-z0-9]+)*")
_CONSTANTS = frozenset(DEFAULT_FUNCTIONS) | {"pi", "t"}


def _clean(text, replacement):
    text = str(text).replace("\r\n", "\n").replace("\r", "\n").replace("\t", " ")
    return _CONTROL.sub(replacement, text)


def one_line(text):
    """Whitespace (newlines included) collapsed to single spaces."""
    return " ".join(str(text).split())


#: the relations a ``$...$`` span may hold between its sides (``t < 0``, ``t \\geq 0``)
_RELATION = re.compile(r"(<=|>=|\\leq?(?![A-Za-z])|\\geq?(?![A-Za-z])|<|>|=)")
#: each relation as LaTeX and as Markdown math (``\\lt``: no ``<`` for HTML to read)
_RELATION_TEX = {"=": ("=", "="), "<": ("<", "\\lt"), ">": (">", "\\gt"),
                 "<=": ("\\leq", "\\leq"), ">=": ("\\geq", "\\geq")}


def math_latex(src, md=False):
    """``src`` (the inside of ``$...$``) as the sheet prints it, or None when it
    is not an expression, or expressions joined by up to two relations (``=``,
    ``<``, ``>``, ``<=``, ``>=``, ``\\leq``, ``\\geq``), of the safe parser. A
    side may be a number with a unit, as a problem file's values are
    (``$J = 0.01 kg*m^2$``): it prints as the sheet's given values do; or a
    name at an argument (``$v_M(0) = 3 m/s$``, ``$F(t)$``).
    ``md``: for Markdown math (``<`` as ``\\lt``).

    >>> math_latex("F = M*a"), math_latex(r"\\tau = M/b"), math_latex(r"\\def\\x{\\x}\\x")
    ('F = M a', '\\\\tau = \\\\frac{M}{b}', None)
    >>> math_latex("t < 0"), math_latex("t < 0", md=True), math_latex(r"0 \\leq t")
    ('t < 0', 't \\\\lt 0', '0 \\\\leq t')
    >>> math_latex("v_M(0) = 3 m/s"), math_latex("F(t) < 1"), math_latex("sin(t)")
    ('v_{M}(0) = 3\\\\ \\\\mathrm{m/s}', 'F(t) < 1', '\\\\sin{\\\\left(t \\\\right)}')
    >>> math_latex("J_1 = 0.01 kg*m^2"), math_latex("b = 2 N s/m"), math_latex("M = 5 gallons of")
    ('J_{1} = 0.01\\\\ \\\\mathrm{kg\\\\cdot m^{2}}', 'b = 2\\\\ \\\\mathrm{N\\\\cdot s/m}', None)
    """
    if len(src) > MAX_MATH:
        return None
    # a Greek letter may be written as LaTeX (\tau, \omega_n): it is that name
    src = re.sub(r"\\([A-Za-z]+)", lambda m: m.group(1) if m.group(1) in GREEK_NAMES
                 else m.group(0), src)
    parts = _RELATION.split(src)
    sides, relations = parts[::2], parts[1::2]
    if len(sides) > 3:
        return None
    relations = [{"\\le": "<=", "\\leq": "<=", "\\ge": ">=", "\\geq": ">="}.get(r, r)
                 for r in relations]
    symbols = {n: sympy.Symbol(n) for n in _NAME.findall(src) if n not in _CONSTANTS}
    try:
        exprs = [_side_latex(side, symbols) for side in sides]
    except (SymdynError, ValueError, TypeError, ArithmeticError, RecursionError):
        return None
    out = exprs[0]
    for rel, expr in zip(relations, exprs[1:]):
        out += f" {_RELATION_TEX[rel][md]} {expr}"
    return out


#: a side that is a name at an argument: ``v_M(0)``, ``F(t)``
_APPLIED = re.compile(r"\s*([A-Za-z][A-Za-z0-9]*(?:_[A-Za-z0-9]+)*)\s*\(([^()]*)\)\s*")


def _side_latex(side, symbols):
    """A side of a ``$...$`` span as LaTeX: an expression, a number with a
    unit, or a name (not a function's) at an argument, ``v_M(0)``."""
    q = parse_quantity(side)            # None (quickly, without pint) when it has no unit
    if q is not None:
        return quantity_latex(q)
    m = _APPLIED.fullmatch(side)
    if m and m.group(1) not in _CONSTANTS:
        arg = latex(parse_expression(m.group(2), symbols, allow_t=True))
        return f"{latex(sympy.Symbol(m.group(1)))}({arg})"
    return latex(parse_expression(side, symbols, allow_t=True))


def _rich(text, escape, newlines, md=False):
    """Text with ``$math$``: math re-printed, the rest through ``escape``."""
    text = _clean(text, "\ufffd")
    if not newlines:
        text = text.replace("\n", " ")
    out, pos = [], 0
    for i, m in enumerate(_MATH_SPAN.finditer(text)):
        if i >= MAX_MATH_SPANS:          # a bound on the time a long text takes
            break
        tex = math_latex(m.group(1), md=md)
        if tex is None:
            continue
        out.append(escape(text[pos:m.start()]))
        out.append(f"${tex}$")
        pos = m.end()
    out.append(escape(text[pos:]))
    return "".join(out)


# --- LaTeX -------------------------------------------------------------------

_TEX = {"&": r"\&", "%": r"\%", "$": r"\$", "#": r"\#", "_": r"\_", "{": r"\{", "}": r"\}",
        "~": r"\textasciitilde{}", "^": r"\textasciicircum{}", "\\": r"\textbackslash{}",
        "\ufffd": "?"}


def _tex_escape(text):
    return "".join(_TEX.get(c, c) for c in text)


def tex_literal(text):
    """A name as LaTeX text: every special character escaped, on one line."""
    return _tex_escape(_clean(text, "?").replace("\n", " "))


def tex_rich(text):
    """A title or statement as LaTeX: ``$math$`` re-printed, the rest escaped.
    Lines are kept (a blank line is a new paragraph)."""
    return _rich(text, _tex_escape, newlines=True)


# --- Markdown ----------------------------------------------------------------

_MD = {"\\": "\\\\", "`": "\\`", "*": "\\*", "[": "\\[", "]": "\\]", "|": "\\|", "$": "\\$"}
# HTML: "<" only opens markup before a letter, "/", "!" or "?" (a tag, comment,
# declaration or an autolink), "&" only before an entity name; those are escaped
# ("t < 0" and "g -> 1" stay as typed)
_HTML = re.compile(r"<(?=[A-Za-z/!?])|&(?=#?[A-Za-z0-9]+;)")
# what would start a block: heading, quote, list, rule, fence, setext underline
_BLOCK_START = re.compile(r"^(#|>|=|-|\+|~|\d+[.)])")


def _md_escape(text):
    text = "".join(_MD.get(c, c) for c in text)
    return _HTML.sub(lambda m: "&lt;" if m.group() == "<" else "&amp;", text)


def md_literal(text):
    """A name as Markdown text: HTML and Markdown specials escaped (``|`` too,
    so it fits a table cell), on one line."""
    return _md_escape(_clean(text, "\ufffd").replace("\n", " "))


def md_rich(text):
    """A title as Markdown: ``$math$`` re-printed, the rest escaped, one line."""
    return _rich(text, _md_escape, newlines=False, md=True)


def md_block(text):
    """A statement as Markdown: as :func:`md_rich`, line by line; a line never
    starts a heading, list, quote, rule or code block."""
    lines = []
    for line in _rich(text, _md_escape, newlines=True, md=True).split("\n"):
        body = line.lstrip()
        indent = line[:min(len(line) - len(body), 3)]     # 4 spaces would be code
        line = body
        m = _BLOCK_START.match(line)
        if m:
            head = m.group(1)
            line = (head[:-1] + "\\" + head[-1] if head[0].isdigit() else "\\" + head) + \
                line[len(head):]
        lines.append(indent + line)
    return "\n".join(lines)


#: characters printed as they are inside ``\text{}`` of a Markdown formula
_TEXT_SAFE = re.compile(r"[A-Za-z0-9 .,;:()+\-=/!?@']")


def md_math_text(text):
    """Text inside ``\\text{...}`` of a Markdown (MathJax) formula: ``_`` as
    ``\\_``; any other special character leaves the ``\\text`` group for its
    math command (``}\\lt\\text{``), so nothing is read as markup by TeX,
    Markdown or HTML."""
    out, in_text = [], True
    for c in _clean(text, "\ufffd").replace("\n", " "):
        if _TEXT_SAFE.fullmatch(c) or (ord(c) > 127 and c.isprintable()) or c == "_":
            piece = "\\_" if c == "_" else c
            out.append(piece if in_text else "\\text{" + piece)
            in_text = True
        else:
            cmd = {"<": "\\lt{}", ">": "\\gt{}"}.get(c) or text_math(c)[len("\\mathrm{"):-1]
            out.append(("}" if in_text else "") + cmd)
            in_text = False
    if not in_text:
        out.append("\\text{")
    return "".join(out)


def md_url(name):
    """A relative link target (a file name) percent-encoded: spaces, newlines,
    brackets and the like cannot end the link.

    >>> md_url("my sheet-graph.svg")
    'my%20sheet-graph.svg'
    """
    return urllib.parse.quote(str(name), safe="/-._~")


# --- prose shared by Markdown and LaTeX --------------------------------------

def prose_name(name):
    """A node name inside a sentence that goes to both Markdown and LaTeX.

    >>> prose_name("2"), prose_name("a|b")
    ('2', '$\\\\mathrm{a\\\\vert{}b}$')
    """
    name = str(name)
    if re.fullmatch(r"[A-Za-z0-9]+", name):
        return name
    return f"${text_math(name)}$"


# --- SVG ---------------------------------------------------------------------

_NOT_XML = re.compile("[^\t\n\r\x20-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]")


def xml_text(text):
    """Text for an XML text node or double-quoted attribute: ``& < > "``
    escaped and the characters XML 1.0 does not allow (controls, lone
    surrogates, U+FFFE/U+FFFF) replaced by U+FFFD."""
    text = _NOT_XML.sub("\ufffd", str(text))
    return (text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
            .replace('"', "&quot;"))


# --- HTML (learning platforms) -------------------------------------------------

#: MathJax 2 and 3 leave the text of an element of these classes alone
IGNORED_BY_MATHJAX = '<span class="tex2jax_ignore mathjax_ignore">{}</span>'
_HTML_TEXT = {"&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;", "'": "&#39;",
              "{": "&#123;", "}": "&#125;",
              "$": IGNORED_BY_MATHJAX.format("&#36;"), "\\": IGNORED_BY_MATHJAX.format("&#92;")}


def html_text(text):
    """Plain text as HTML that no platform reads as markup: ``& < > " '``
    escaped, ``{ }`` as references, ``$`` and backslashes in spans MathJax
    ignores (no formula starts in it), controls replaced.

    >>> html_text("$x$ <b>")
    '<span class="tex2jax_ignore mathjax_ignore">&#36;</span>x<span \
class="tex2jax_ignore mathjax_ignore">&#36;</span> &lt;b&gt;'
    """
    return "".join(_HTML_TEXT.get(c, c) for c in _NOT_XML.sub("\ufffd", str(text)))


def plain_text(text):
    """A name or title as one line of plain text for a writer that escapes it
    itself (``xml.etree``): controls and what XML 1.0 does not allow replaced."""
    return one_line(_NOT_XML.sub("\ufffd", _clean(text, "\ufffd")))


def html_literal(text):
    """A name as HTML text, on one line."""
    return html_text(_clean(text, "\ufffd").replace("\n", " "))


def _html_math(tex, display=False):
    body = (tex.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;"))
    return f"\\[{body}\\]" if display else f"\\({body}\\)"


def html_rich(text):
    r"""A statement as HTML paragraphs: ``$math$`` re-printed by the sheet's LaTeX
    printer inside ``\(...\)``, the rest through :func:`html_text` (math that
    does not parse shows as typed); a blank line starts a paragraph.

    >>> print(html_rich("Find $k_1/m$."))
    <p>Find \(\frac{k_{1}}{m}\).</p>
    >>> "input" in html_rich(r"$\input{x}$") and "\\" not in html_rich(r"$\input{x}$")
    True
    """
    marked = _rich(text, html_text, newlines=True, md=True)
    # escaped text holds no "$": every "$...$" left is a formula of the printer
    marked = re.sub(r"\$([^$]*)\$", lambda m: _html_math(m.group(1)), marked)
    paragraphs = [p.strip() for p in re.split(r"\n\s*\n", marked) if p.strip()]
    return "\n".join(f"<p>{' '.join(p.split(chr(10)))}</p>" for p in paragraphs)
