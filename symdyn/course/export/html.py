"""HTML for learning platforms: a worked solution (the Markdown sheet) as
HTML with MathJax's delimiters, its figures linked through a callback.

The sheet's Markdown is already safe (every piece of problem-file text went
through :func:`~symdyn.presentation.text.usertext.md_block` and friends); its
formulas are set aside before Python-Markdown reads the rest (so ``_`` and
``\\`` inside them are not Markdown), then put back as ``\\(...\\)`` and
``\\[...\\]``; in the text around them, a ``$`` or a backslash goes inside a
span MathJax ignores and ``{ }`` become character references
(:func:`~symdyn.presentation.text.usertext.html_text`), so no text of the
problem file is read as a formula or a Cloze code.
"""

from __future__ import annotations

import re
import urllib.parse

from ...presentation.text.usertext import html_text

__all__ = ["sheet_html", "svg_data_uri"]

_TOKEN = "SYMDYNMATH{}X"
_TOKEN_RE = re.compile(r"SYMDYNMATH(\d+)X")
_TAG = re.compile(r"(<[^>]*>)")
_SRC = re.compile(r'(<img\b[^>]*?\bsrc=")([^"]*)(")')
_ENTITY = re.compile(r"&(#?[A-Za-z0-9]+);")


def _set_aside(md):
    """``(text with tokens, [(display, tex)])``: the formulas of a Markdown sheet
    (``$$...$$`` blocks and ``$...$`` spans; ``\\$`` is an escaped dollar)."""
    out, maths, i, n = [], [], 0, len(md)
    while i < n:
        c = md[i]
        if c == "\\" and i + 1 < n:
            out.append(md[i:i + 2])
            i += 2
            continue
        if c == "$":
            display = md.startswith("$$", i)
            close = md.find("$$" if display else "$", i + (2 if display else 1))
            if close > 0:
                maths.append((display, md[i + (2 if display else 1):close].strip()))
                out.append(_TOKEN.format(len(maths) - 1))
                i = close + (2 if display else 1)
                continue
        out.append(c)
        i += 1
    return "".join(out), maths


def _text(part):
    """A text node of Python-Markdown's HTML made safe for MathJax and Moodle: its
    entities kept, ``\\$`` a dollar, the rest through ``html_text``."""
    part = part.replace("\\$", "$")
    pieces, pos = [], 0
    for m in _ENTITY.finditer(part):
        pieces.append(html_text(part[pos:m.start()]))
        pieces.append(m.group())
        pos = m.end()
    pieces.append(html_text(part[pos:]))
    return "".join(pieces)


def _math(display, tex):
    body = tex.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
    return f"\\[{body}\\]" if display else f"\\({body}\\)"


def sheet_html(md, image_src):
    """The HTML of a Markdown sheet; ``image_src(name)`` gives the ``src`` of the
    figure file ``name`` it links (a data URI, ``@@PLUGINFILE@@/name``)."""
    import markdown

    text, maths = _set_aside(md)
    html = markdown.markdown(text, extensions=["tables"], output_format="html")
    parts = _TAG.split(html)
    for k in range(0, len(parts), 2):           # the text between tags
        parts[k] = _text(parts[k])
    html = "".join(parts)
    html = _SRC.sub(lambda m: m.group(1) + image_src(urllib.parse.unquote(m.group(2)))
                    + m.group(3), html)
    return _TOKEN_RE.sub(lambda m: _math(*maths[int(m.group(1))]), html)


def svg_data_uri(svg):
    """An SVG as a ``data:`` URI (percent-encoded, no base64 needed)."""
    return "data:image/svg+xml;charset=utf-8," + urllib.parse.quote(svg, safe="")
