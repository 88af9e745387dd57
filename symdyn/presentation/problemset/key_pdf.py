"""The combined document's LaTeX and its PDF, built from several TeX documents.

The ``.tex`` written is the whole key in one file (``key.tex.j2``, part
"whole"): it compiles alone. Its PDF is made of documents of its parts
instead, so that ``build --jobs N`` spreads the TeX runs over its workers
and an edit recompiles only what changed (each run is kept in the TeX
cache, :mod:`symdyn.presentation.writers.tex`):

* each problem's *part* (part "body" with ``alone``, :func:`part_tex`): the
  key's preamble and that problem's part, set page for page as in the whole
  key, without page numbers; it needs nothing but the problem's LaTeX, so
  a worker compiles it beside the sheets. Its log gives its pages and the
  height of its heading on its first page (``symdyn-problem-y``), and the
  counters it would carry over to the next part (none in the shipped
  templates; when one does, the body is compiled as one document, part
  "body", so that the numbering runs through);
* the *front* (part "front"): the title, the contents list typeset from
  the parts' pages, the summary (pages i, ii, ...), then the parts' pages
  included with pdfpages (``\\includepdf[link, linkname=partI]``), their
  numbers 1, 2, ... printed by the front; on each problem's first page the
  destination ``problem.I`` is put where its heading is, so that the
  contents links and the PDF outline land on the heading, not on the top of
  the page. One pdflatex pass in the main process, once the parts are there.

The key's PDF is stamped with the digest of the whole key's LaTeX
(:func:`~symdyn.presentation.writers.render.tex_digest`), the ``.tex`` beside it.
"""

from __future__ import annotations

import re

from ...errors import RenderError
from ..writers.render import compile_pdf, render_template, tex_digest
from ..writers.tex import run_latex

__all__ = ["key_parts", "key_tex", "body_tex", "part_tex", "front_tex", "problem_pages",
           "compile_job", "parts_alone", "assemble", "BODY_FILE", "problem_heights"]

#: The body's file name in the front's scratch folder.
BODY_FILE = "body.pdf"


def key_parts(results, title, student=False):
    """The combined document's parts: its title, each problem's title and
    heading, LaTeX body and (for a key, not for students) summary rows."""
    return {"title": title,
            "problems": [{"title": r["title"], "heading": r["heading"]} for r in results],
            "bodies": [r["tex"] for r in results],
            "summaries": [] if student else [r["summary_tex"] for r in results]}


def key_tex(templates, parts, pages):
    """The whole key in one LaTeX file (the ``.tex`` written): with
    ``pages`` (each problem's first page) its contents list typeset, one
    pdflatex pass; without, ``\\tableofcontents`` (two passes)."""
    return render_template(templates, "key.tex.j2", part="whole", pages=pages, **parts)


def body_tex(templates, parts):
    """The body document: every problem's part, pages numbered from 1."""
    return render_template(templates, "key.tex.j2", part="body", pages=None, **parts)


def part_tex(templates, parts, i):
    """Problem ``i``'s part as a document of its own (the body of that problem
    alone, its pages without numbers: the front prints them), so that each
    part is compiled by itself, in parallel, and again only when it changed."""
    one = dict(parts, problems=[parts["problems"][i]], bodies=[parts["bodies"][i]],
               summaries=[])
    return render_template(templates, "key.tex.j2", part="body", pages=None, alone=True, **one)


def front_tex(templates, parts, pages, anchors=None):
    """The front document: title, contents, summary, then the body's pages
    (``anchors``: ``heights``, each problem's heading's height on its first
    page in pt, and ``total``, the body's pages)."""
    anchors = anchors or {}
    heights = anchors.get("heights") or [None] * len(pages)
    if not anchors.get("total"):
        heights = [None] * len(pages)
    return render_template(templates, "key.tex.j2", part="front", pages=pages,
                           heights=heights, total=anchors.get("total"),
                           part_pages=anchors.get("part_pages"),
                           body_pdf=BODY_FILE, **dict(parts, bodies=[]))


def problem_heights(log, count):
    """The height (pt, from the page's foot) of each problem's heading on its
    first page, from the body's log (its ``symdyn-problem-y:I:SP`` lines);
    None for a problem the log does not place.

    >>> problem_heights("symdyn-problem-y:1:45875200", 2)
    [700.0, None]
    """
    found = dict((int(i), int(y)) for i, y in re.findall(r"symdyn-problem-y:(\d+):(-?\d+)", log))
    return [round(found[i] / 65536, 2) if i in found else None for i in range(1, count + 1)]


def problem_pages(log, count):
    """Each problem's first page, from the body's log (its
    ``symdyn-problem-page:I:P`` lines), in order; ``count`` problems.

    >>> problem_pages("symdyn-problem-page:2:4\\nsymdyn-problem-page:1:1", 2)
    [1, 4]
    """
    found = dict((int(i), int(p)) for i, p in re.findall(r"symdyn-problem-page:(\d+):(\d+)", log))
    if sorted(found) != list(range(1, count + 1)):
        raise RenderError("LaTeX failed: the key's body did not report every problem's "
                          "first page")
    return [found[i] for i in range(1, count + 1)]


def page_count(log):
    """The pages of a PDF, from pdflatex's log ("Output written on ... (N pages")."""
    m = re.search(r"Output written on .*?\((\d+) pages?", log, flags=re.S)
    return int(m.group(1)) if m else None


def compile_job(job):
    """One TeX run of a build (a worker's task; plain data in and out):
    ``("sheet", tex, count)`` -> ``(pdf, its pages)`` (``tex`` compiled
    as :func:`~symdyn.presentation.writers.render.compile_pdf` does); ``("body",
    tex, count)`` -> ``(pdf, the first page of each of its count problems,
    {"heights": each one's heading's height on it, "total": the pages})``."""
    kind, tex, count = job
    if kind == "sheet":
        pdf, log = compile_pdf(tex, with_log=True)
        return pdf, page_count(log)
    pdf, log = run_latex(tex)
    out = {"heights": problem_heights(log, count), "total": page_count(log)}
    if kind == "part":              # ("part", tex, 1): what it would carry to the next part
        found = re.search(r"symdyn-part-counters:([\d,]+)", log)
        out["carried"] = found is None or found.group(1).strip(",0") != ""
    return pdf, problem_pages(log, count), out


def parts_alone(templates, parts, compiled):
    """The body as parts of their own: ``compiled`` is each problem's
    :func:`compile_job` of its :func:`part_tex`; ``(part PDFs, each problem's
    first page in the key's numbering, anchors)`` for :func:`assemble`, or
    None when a part carries a counter over to the next (then the body is
    compiled whole: its numbering runs through)."""
    if any(c[2].get("carried") or not c[2].get("total") for c in compiled):
        return None
    pages, first = [], 1
    for c in compiled:
        pages.append(first)
        first += c[2]["total"]
    anchors = {"heights": [c[2]["heights"][0] for c in compiled], "total": first - 1,
               "part_pages": [c[2]["total"] for c in compiled]}
    return [c[0] for c in compiled], pages, anchors


def assemble(templates, parts, pages, body_pdf, whole, anchors=None):
    """The key's PDF: the front document over ``body_pdf`` (one pass),
    stamped with the digest of ``whole`` (the key's one-file LaTeX)."""
    tex = front_tex(templates, parts, pages, anchors)
    stamp = f"\\pdfinfo{{/Keywords (symdyn-tex-sha256:{tex_digest(whole)})}}\n"
    tex = tex.replace("\\begin{document}", stamp + "\\begin{document}", 1)
    files = ({f"part-{i}.pdf": b for i, b in enumerate(body_pdf, 1)}
             if isinstance(body_pdf, list) else {BODY_FILE: body_pdf})
    pdf, _ = run_latex(tex, files=files)
    return pdf
