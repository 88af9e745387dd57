"""The HTML writer: a sheet (key or student's, linear or nonlinear) as one
self-contained page.

Reads a solution (or a nonlinear one) and writes ``{path: HTML}``: the
Markdown writers' sheet and figures (:mod:`.render`, :mod:`.nonlinear`)
turned into one page by :mod:`.html_page`, so the HTML shows what the
Markdown and the PDF show, in the same order. No figure file is written
beside it: the figures are inside the page.
"""

from __future__ import annotations

from pathlib import Path

from ...errors import RenderError
from ..text.usertext import one_line
from .html_page import markdown_page
from .nonlinear import render_nonlinear
from .render import AUDIENCES, render_markdown, render_student_markdown

__all__ = ["render_html", "render_nonlinear_html", "sheet_page", "render_format"]


def _md_path(output):
    """Where the Markdown writer would put the sheet: beside the page, same stem
    (its figures are named for it; none is written)."""
    return Path(output).with_suffix(".md") if output else Path("sheet.md")


def sheet_page(files, md_path, title, templates=None):
    """The page of a Markdown writer's ``{path: text}``."""
    return markdown_page(files, md_path, one_line(title), templates)


def render_html(sol, output=None, templates=None, audience="key", checks=True, figure=None,
                ctx=None):
    """``{path: HTML}`` of a linear problem's sheet (the path None without
    ``output``: for stdout). ``audience``, ``checks`` and ``figure`` as
    :func:`~symdyn.presentation.writers.render.render_solution`'s."""
    if audience not in AUDIENCES:
        raise RenderError(f"unknown audience {audience!r} (one of {', '.join(AUDIENCES)})")
    md = _md_path(output)
    if audience == "student":
        files = render_student_markdown(sol, str(md), templates, ctx=ctx, figure=figure)
    else:
        files = render_markdown(sol, str(md), templates, ctx=ctx, checks=checks)
    return {Path(output) if output else None: sheet_page(files, md, sol.problem.title,
                                                         templates)}


def render_nonlinear_html(sol, output=None, templates=None, ctx=None):
    """``{path: HTML}`` of a nonlinear problem's sheet."""
    md = _md_path(output)
    files = render_nonlinear(sol, "md", str(md), templates, ctx=ctx)
    return {Path(output) if output else None: sheet_page(files, md, sol.problem.title,
                                                         templates)}


def render_format(sol, fmt, output=None, templates=None, audience="key"):
    """``{path: data}`` of a linear or nonlinear problem's sheet in any format,
    HTML included (:func:`~symdyn.presentation.writers.render.render_solution`
    and :func:`~symdyn.presentation.writers.nonlinear.render_nonlinear` for the others)."""
    from .render import render_solution

    nonlinear = type(sol).__name__ == "NonlinearSolution"
    if fmt == "html":
        if nonlinear and audience == "key":
            return render_nonlinear_html(sol, output, templates)
        return render_html(sol, output, templates, audience=audience)
    if nonlinear and audience == "key":
        return render_nonlinear(sol, fmt, output=output, templates=templates)
    return render_solution(sol, fmt, output=output, templates=templates, audience=audience)
