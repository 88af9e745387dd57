"""Rendering: jinja2 templates to Markdown, LaTeX and PDF.

One Environment factory (:func:`environment`), ``StrictUndefined``, the
user's template folder searched before the shipped one. The shipped
templates are the top-level ``templates/`` folder, installed inside the
package as ``symdyn/templates``.
"""

from __future__ import annotations

import functools
import hashlib
import os
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

from ..errors import RenderError
from .figures import graph_svg, sketch_svg
from .jsonout import dumps
from .latex import number
from .sheet import sheet_context

__all__ = ["environment", "render_solution", "render_markdown", "render_latex", "compile_pdf",
           "shipped_templates", "tex_escape", "md_escape", "anchor", "tex_digest", "pdf_digest"]


def shipped_templates():
    """The folder of the shipped templates (installed or in a checkout)."""
    package = Path(__file__).resolve().parent.parent
    for cand in (package / "templates", package.parent / "templates"):
        if (cand / "sheet.md.j2").is_file():
            return cand
    raise RenderError("the shipped templates are missing (reinstall symdyn)")


_TEX_SPECIAL = {"&": r"\&", "%": r"\%", "$": r"\$", "#": r"\#", "_": r"\_", "{": r"\{",
                "}": r"\}", "~": r"\textasciitilde{}", "^": r"\textasciicircum{}",
                "\\": r"\textbackslash{}"}


def tex_escape(text):
    """Plain text made safe for LaTeX; ``$...$`` math in the text is kept."""
    parts = re.split(r"(\$[^$]+\$)", str(text))
    out = []
    for p in parts:
        if p.startswith("$") and p.endswith("$") and len(p) > 1:
            out.append(p)
        else:
            out.append("".join(_TEX_SPECIAL.get(c, c) for c in p))
    return "".join(out)


def md_escape(text):
    """Plain text made safe for Markdown tables and headings."""
    return str(text).replace("|", "\\|").replace("\n", " ")


def environment(templates=None):
    """The jinja2 Environment of symdyn's sheets (one per template folder,
    so each template is compiled once per process)."""
    return _environment(str(Path(templates).resolve()) if templates else None)


@functools.lru_cache(maxsize=8)
def _environment(templates):
    import jinja2

    paths = []
    if templates:
        p = Path(templates)
        if not p.is_dir():
            raise RenderError(f"the template folder {templates} does not exist")
        paths.append(str(p))
    paths.append(str(shipped_templates()))
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(paths),
                             undefined=jinja2.StrictUndefined, trim_blocks=True,
                             lstrip_blocks=True, keep_trailing_newline=True,
                             autoescape=False)
    env.filters["tex"] = tex_escape
    env.filters["md"] = md_escape
    env.filters["mdtext"] = lambda x: str(x).replace("_", "\\_")
    env.filters["num"] = number
    env.filters["fixed"] = lambda x, d=3: f"{float(x):.{d}f}"
    env.filters["coord"] = lambda x: f"{float(x):.6g}"
    return env


def _stem(output, sol):
    if output:
        return Path(output).stem
    return re.sub(r"[^A-Za-z0-9_-]+", "-", sol.problem.title).strip("-").lower() or "sheet"


def _ylabel(o):
    unit = f" ({o['unit']})" if o["unit"] else ""
    return f"${o['latex']}${unit}"


def render_markdown(sol, output=None, templates=None, heading=1, ctx=None, prefix=None):
    """``{path: text}``: the Markdown sheet and its SVG figures.

    With ``output`` None the figures are not written and the sheet is
    returned under the key None (for stdout).
    """
    ctx = ctx or sheet_context(sol)
    stem = prefix or _stem(output, sol)
    files = {}
    folder = Path(output).parent if output else None
    graph_name = f"{stem}-graph.svg"
    sketches = {}
    for o in ctx["outputs"]:
        if o["sketch"] is not None:
            sketches[o["name"]] = f"{stem}-{o['name']}.svg"
    if folder is not None:
        files[folder / graph_name] = graph_svg(ctx["graph"]["layout"], ctx["graph"]["names"])
        for o in ctx["outputs"]:
            if o["name"] in sketches:
                files[folder / sketches[o["name"]]] = sketch_svg(o["sketch"], _ylabel(o))
    env = environment(templates)
    text = env.get_template("sheet.md.j2").render(
        s=ctx, figures=folder is not None, graph_file=graph_name, sketch_files=sketches,
        h="#" * heading)
    files[Path(output) if output else None] = text
    return files


def render_latex(sol, templates=None, standalone=True, ctx=None):
    """The LaTeX sheet as a string."""
    ctx = ctx or sheet_context(sol)
    env = environment(templates)
    return env.get_template("sheet.tex.j2").render(s=ctx, standalone=standalone)


def compile_pdf(tex, name="sheet", *, with_log=False):
    """Compile LaTeX to PDF bytes with latexmk (pdflatex); deterministic.

    With ``with_log`` returns ``(pdf, log_text)``.
    """
    exe = shutil.which("latexmk")
    if exe is None:
        raise RenderError("PDF needs latexmk and pdflatex (TeX Live); install them, e.g. "
                          "apt-get install texlive-latex-base texlive-latex-extra "
                          "texlive-pictures latexmk")
    stamp = f"\\pdfinfo{{/Keywords (symdyn-tex-sha256:{tex_digest(tex)})}}\n"
    tex = tex.replace("\\begin{document}", stamp + "\\begin{document}", 1)
    with tempfile.TemporaryDirectory(prefix="symdyn-") as tmp:
        src = Path(tmp) / f"{name}.tex"
        src.write_text(tex, encoding="utf-8")
        env = dict(os.environ, SOURCE_DATE_EPOCH="0", FORCE_SOURCE_DATE="1")
        proc = subprocess.run([exe, "-pdf", "-interaction=nonstopmode", "-halt-on-error",
                               "-file-line-error", f"{name}.tex"], cwd=tmp, env=env,
                              capture_output=True, text=True, timeout=300)
        pdf = Path(tmp) / f"{name}.pdf"
        if proc.returncode != 0 or not pdf.is_file():
            log = (Path(tmp) / f"{name}.log")
            text = log.read_text(errors="replace") if log.is_file() else proc.stdout
            errs = [ln for ln in text.splitlines() if ln.startswith("!") or ":" in ln and
                    "error" in ln.lower()][:5]
            raise RenderError("LaTeX failed: " + (" | ".join(errs) or "see the log"))
        data = pdf.read_bytes()
        if with_log:
            log = Path(tmp) / f"{name}.log"
            return data, log.read_text(errors="replace") if log.is_file() else ""
        return data


def tex_digest(tex):
    """The SHA-256 of a sheet's LaTeX, stamped into its PDF (to spot stale PDFs)."""
    return hashlib.sha256(tex.encode("utf-8")).hexdigest()


def pdf_digest(pdf):
    """The LaTeX digest stamped into a PDF by :func:`compile_pdf`, or None."""
    m = re.search(rb"symdyn-tex-sha256:([0-9a-f]{64})", pdf)
    return m.group(1).decode() if m else None


def render_solution(sol, fmt, output=None, templates=None):
    """``{path: data}`` for one solved problem in ``fmt`` (md, tex, pdf, json)."""
    if fmt == "json":
        return {Path(output) if output else None: dumps(sol)}
    if fmt == "md":
        return render_markdown(sol, output, templates)
    tex = render_latex(sol, templates)
    if fmt == "tex":
        return {Path(output) if output else None: tex}
    if fmt == "pdf":
        return {Path(output): compile_pdf(tex, _stem(output, sol))}
    raise RenderError(f"unknown format {fmt!r}")


def anchor(title):
    """The Markdown heading anchor GitHub gives a title."""
    return re.sub(r"[^a-z0-9 -]", "", title.lower()).strip().replace(" ", "-")
