"""The HTML of a problem set: each problem's parts of the key, the whole key
in one page (``answer-key.html``) and the index (``index.html``).

Reads each problem's Markdown part of the key and its summary rows (the
same the Markdown key is made of) and its figures; writes HTML through
:mod:`symdyn.presentation.writers.html_page`. Every id of a problem's part
is prefixed with its stem, so that the parts share one page; the contents
of the key link to each problem's heading and to its sections' headings.
"""

from __future__ import annotations

from pathlib import Path

from ..writers.html_page import markdown_html, svg_files
from ..writers.render import render_template
from ..text.usertext import one_line

__all__ = ["html_parts", "html_documents", "INDEX_NAME"]

INDEX_NAME = "index"        #: ``index.html``: the problems in order, their sheets and answers


def html_parts(stem, part_md, summary_md, md_files):
    """A problem's parts of the HTML key: its part (HTML, its headings) and its
    summary rows (HTML), from the Markdown parts and the sheet's figures."""
    figures = svg_files(md_files)
    body, headings = markdown_html(part_md, figures, prefix=f"{stem}--")
    summary = markdown_html(summary_md, prefix=f"{stem}--summary-")[0] if summary_md else None
    return {"html": body, "html_headings": [list(h) for h in headings], "summary_html": summary}


def html_documents(outdir, results, title, templates, name, student):
    """``{path: HTML}``: the whole key (or problem sheet) in one page, and, for a
    key, the index of the set."""
    title = one_line(title)
    problems = []
    for r in results:
        heads = [tuple(h) for h in r["html_headings"]]
        top = next((h for h in heads if h[0] == 2), None)
        problems.append({"stem": r["stem"], "heading": r["heading"],
                         "id": top[1] if top else None, "title_html": top[2] if top else "",
                         "sections": [h for h in heads if h[0] == 3],
                         "html": r["html"], "summary": r["summary_html"]})
    files = {Path(outdir) / f"{name}.html": render_template(
        templates, "key.html.j2", title=title, problems=problems, student=student,
        summary=not student and any(p["summary"] for p in problems))}
    if not student:
        files[Path(outdir) / f"{INDEX_NAME}.html"] = render_template(
            templates, "index.html.j2", title=title, problems=problems, key=f"{name}.html")
    return files
