"""A sheet's Markdown as one self-contained HTML page.

Reads the Markdown the sheet's templates write (the same steps, in the same
order, as the PDF) and the SVG figures beside it; returns the HTML page:
the Markdown read by ``markdown-it-py`` (raw HTML in it is never passed
on: it shows as text), every ``$...$`` span and display converted from the
printer's LaTeX to MathML (:mod:`.mathml`), every figure inlined as labelled
SVG (:mod:`.svg_inline`), every heading given an id and the page a list of
contents linking to them. A link may only lead inside the page or to a file
the caller names (the key's sheets): any other link keeps its text and
loses its target, so no URL of a problem file reaches the page. Nothing is
fetched by the page and no script is needed (its Content-Security-Policy
allows none).
"""

from __future__ import annotations

import functools
import html
import re
from pathlib import Path

from .mathml import tex_mathml
from .render import render_template
from .svg_inline import inline_svg

__all__ = ["markdown_html", "html_document", "slug", "markdown_page", "svg_files"]


def slug(text):
    """A heading's id: as GitHub forms a Markdown heading's anchor (so the
    Markdown key's contents links work in its HTML too).

    >>> slug("Problem 1 — Force source, mass and damper")
    'problem-1--force-source-mass-and-damper'
    """
    return re.sub(r"[^a-z0-9 -]", "", text.lower()).strip().replace(" ", "-") or "section"


@functools.lru_cache(maxsize=1)
def _parser():
    from markdown_it import MarkdownIt
    from mdit_py_plugins.dollarmath import dollarmath_plugin

    md = MarkdownIt("commonmark", {"html": False, "linkify": False, "typographer": False})
    md.enable("table")
    md.use(dollarmath_plugin, allow_labels=False, allow_space=True, allow_digits=True,
           double_inline=True)
    return md


def _plain(inline):
    """A heading's text as its anchor is formed from (math spans by their LaTeX)."""
    return "".join(c.content for c in inline.children or () if c.type in
                   ("text", "math_inline", "code_inline", "math_inline_double"))


class _Renderer:
    """The page's parts from the Markdown's tokens."""

    def __init__(self, figures, links, prefix=""):
        self.prefix = prefix            # of every id (a part of a page of many)
        self.figures = figures          # {file name: SVG text}
        self.links = links              # the hrefs allowed besides in-page ones
        self.count = 0
        self.headings = []              # (level, id, inner HTML)

    def inline(self, tokens):
        out, stack = [], []
        for t in tokens:
            kind = t.type
            if kind == "text":
                out.append(html.escape(t.content, quote=False))
            elif kind in ("softbreak",):
                out.append("\n")
            elif kind == "hardbreak":
                out.append("<br>\n")
            elif kind == "code_inline":
                out.append(f"<code>{html.escape(t.content, quote=False)}</code>")
            elif kind == "math_inline":
                out.append(f'<span class="imath">{tex_mathml(t.content)}</span>')
            elif kind == "math_inline_double":
                out.append(f'<span class="dmath">{tex_mathml(t.content, True)}</span>')
            elif kind in ("strong_open", "em_open"):
                out.append(f"<{t.tag}>")
            elif kind in ("strong_close", "em_close"):
                out.append(f"</{t.tag}>")
            elif kind == "link_open":
                href = t.attrGet("href") or ""
                ok = href.startswith("#") or href in self.links
                stack.append(ok)
                if ok:
                    out.append(f'<a href="{html.escape(href)}">')
            elif kind == "link_close":
                if stack.pop():
                    out.append("</a>")
            elif kind == "image":
                out.append(self.figure(t))
            else:                       # html_inline cannot occur (html off)
                out.append(html.escape(t.content, quote=False))
        return "".join(out)

    def figure(self, t):
        src = t.attrGet("src") or ""
        alt = _plain(t) or t.content
        svg = self.figures.get(Path(src).name) if "/" not in src else None
        if svg is None:
            return f'<span class="missing">[{html.escape(alt, quote=False)}]</span>'
        self.count += 1
        return f'<span class="fig">{inline_svg(svg, alt, f"{self.prefix}f{self.count}")}</span>'

    def render(self, tokens):
        out, ids, i = [], {}, 0
        while i < len(tokens):
            t = tokens[i]
            kind = t.type
            if kind == "heading_open":
                inline = tokens[i + 1]
                base = self.prefix + slug(_plain(inline))
                n = ids.get(base, 0)
                ids[base] = n + 1
                hid = base if n == 0 else f"{base}-{n}"
                inner = self.inline(inline.children or [])
                self.headings.append((int(t.tag[1]), hid, inner))
                out.append(f'<{t.tag} id="{hid}">{inner}</{t.tag}>\n')
                i += 3
                continue
            if kind == "inline":
                out.append(self.inline(t.children or []))
            elif kind == "math_block":
                out.append(f'<div class="math">{tex_mathml(t.content, True)}</div>\n')
            elif kind == "thead_open" and _blank_head(tokens, i):
                # a table without a header row (Markdown needs one, blank): none
                # in HTML, where a blank header cell is a fault to a screen reader
                while tokens[i].type != "thead_close":
                    i += 1
            elif kind == "table_open":
                out.append('<div class="table"><table>\n')
            elif kind == "table_close":
                out.append("</table></div>\n")
            elif kind == "hr":
                out.append("<hr>\n")
            elif kind in ("fence", "code_block"):
                out.append(f"<pre><code>{html.escape(t.content, quote=False)}</code></pre>\n")
            elif kind.endswith("_open"):
                attrs = ""
                style = t.attrGet("style")
                if style in ("text-align:left", "text-align:right", "text-align:center"):
                    attrs = f' style="{style}"'
                if t.tag == "ol" and t.attrGet("start"):
                    attrs += f' start="{int(t.attrGet("start"))}"'
                if not t.hidden:
                    out.append(f"<{t.tag}{attrs}>")
            elif kind.endswith("_close"):
                if not t.hidden:
                    out.append(f"</{t.tag}>\n")
            i += 1
        return "".join(out)


def _blank_head(tokens, i):
    """Whether the table head opened at ``tokens[i]`` has only blank cells."""
    for t in tokens[i + 1:]:
        if t.type == "thead_close":
            return True
        if t.type == "inline" and t.content.strip():
            return False
    return False


def markdown_html(text, figures=None, links=(), prefix=""):
    """``(body HTML, headings)`` of a sheet's Markdown ``text``; ``figures``:
    ``{file name: SVG text}`` of the images it shows; ``links``: the hrefs it
    may link to besides its own headings; ``prefix``: of every id (a part of a
    page of many). ``headings``: ``(level, id, HTML)``."""
    r = _Renderer(figures or {}, frozenset(links), prefix)
    body = r.render(_parser().parse(text))
    return body, r.headings


def html_document(title, body, contents=(), templates=None, note=None):
    """The whole page: ``title`` (plain text), ``body`` (HTML), ``contents``:
    ``(level, id, HTML)`` of the headings its contents list links to."""
    head, sep, rest = body.partition("</h1>\n")
    if not sep:
        head, rest = "", body
    return render_template(templates, "page.html.j2", title=title, head=head + sep, body=rest,
                           contents=list(contents), note=note)


def svg_files(files):
    """``{file name: SVG text}`` of a writer's ``{path: text}``."""
    return {Path(p).name: t for p, t in files.items()
            if p is not None and str(p).endswith(".svg")}


def markdown_page(files, md_path, title, templates=None, links=(), contents=True):
    """One page from a Markdown writer's ``{path: text}`` (its sheet under
    ``md_path``, its SVG figures beside it)."""
    body, headings = markdown_html(files[md_path], svg_files(files), links)
    toc = [h for h in headings if h[0] in (2, 3)] if contents else []
    return html_document(title, body, toc, templates)
