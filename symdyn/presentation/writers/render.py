"""Rendering: jinja2 templates to Markdown, LaTeX and PDF.

One Environment factory (:func:`environment`), ``StrictUndefined``, the
user's template folder searched before the shipped one. The shipped
templates are the top-level ``templates/`` folder, installed inside the
package as ``symdyn/templates``.
"""

from __future__ import annotations

import functools
import hashlib
import re
from pathlib import Path

from .commands import AUDIENCES, FORMATS
from .template_cache import bytecode_cache
from ...errors import RenderError
from ...errors import DrawError
from ..figures.graph import graph_svg
from ..schematics.drawing import schematic_svg, schematic_tikz
from ..figures.sketch import sketch_svg
from ..figures.sketch_tikz import tikz_panel
from .frequency_figures import bode_filter, frequency_names, frequency_svgs, pole_zero_filter
from .json_result import dumps
from ..text.latex import FILTERS, name_latex, number, ref_latex
from ..sheet.content import sheet_context
from ..sheet.student import SheetFigure, student_context, student_json
from .tex import run_latex
from ..text.usertext import (md_block, md_literal, md_math_text, md_rich, md_url, prose_name,
                       tex_literal, tex_rich)

__all__ = ["environment", "render_template", "render_solution", "render_markdown", "render_latex",
           "compile_pdf", "shipped_templates", "tex_escape", "md_escape", "anchor", "tex_digest",
           "pdf_digest", "figure_names", "system_name", "system_figure", "FORMATS",
           "AUDIENCES", "render_student_markdown", "render_student_latex", "SheetFigure"]



def shipped_templates():
    """The folder of the shipped templates (installed or in a checkout)."""
    package = Path(__file__).resolve().parents[2]
    for cand in (package / "templates", package.parent / "templates"):
        if (cand / "sheet.md.j2").is_file():
            return cand
    raise RenderError("the shipped templates are missing (reinstall symdyn)")


def tex_escape(text):
    """A title or statement made safe for LaTeX (:func:`symdyn.presentation.text.usertext.tex_rich`):
    ``$...$`` math is re-printed from the safe parser, everything else escaped."""
    return tex_rich(text)


def md_escape(text):
    """A name made safe for Markdown tables and headings
    (:func:`symdyn.presentation.text.usertext.md_literal`)."""
    return md_literal(text)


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
    options = dict(undefined=jinja2.StrictUndefined, trim_blocks=True, lstrip_blocks=True,
                   keep_trailing_newline=True, autoescape=False, extensions=["jinja2.ext.do"])
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(paths), **options)
    # user text (title, statement, names) only ever through these (symdyn.presentation.text.usertext)
    env.filters["tex"] = tex_rich
    env.filters["texstr"] = tex_literal
    env.filters["md"] = md_rich
    env.filters["mdblock"] = md_block
    env.filters["mdstr"] = md_literal
    env.filters["mdtext"] = md_math_text
    env.filters["mdurl"] = md_url
    env.filters["num"] = number
    env.filters["prose"] = prose_name            # a node name inside a sentence
    # the one printer's filters: every formula of a sheet (symdyn.presentation.text.latex)
    env.filters.update(FILTERS)
    env.filters["fixed"] = lambda x, d=3: f"{float(x):.{d}f}"
    env.filters["coord"] = lambda x: f"{float(x):.6g}"
    env.filters["tikz_panel"] = tikz_panel      # a sketch's panel in its picture's cm
    env.filters["bode_tikz"] = bode_filter      # a transfer function's Bode figure
    env.filters["pole_zero_tikz"] = pole_zero_filter     # and its pole-zero map
    env.filters["point"] = lambda p: f"({float(p[0]):.3f},{float(p[1]):.3f})"
    # compiled templates kept between runs (keyed by these options and filters' names)
    env.bytecode_cache = bytecode_cache(f"{sorted(options.items(), key=str)}"
                                        f"{sorted(env.filters)}")
    return env


def render_template(templates, name, **context):
    """Render template ``name`` (the user's folder first, then the shipped one).

    A fault in a template (syntax, an undefined variable, an include that is
    not found or leaves the template folders, an error raised while the
    user's template runs) is a :class:`RenderError` naming the template file
    and line.
    """
    env = environment(templates)
    try:
        return env.get_template(name).render(**context)
    except Exception as exc:
        err = _template_fault(exc, templates, name)
        if err is None:
            raise
        raise err from None


def _template_fault(exc, templates, name):
    import jinja2

    where, line = None, None
    if isinstance(exc, jinja2.TemplateSyntaxError):
        where, line = exc.filename or exc.name, exc.lineno
    else:
        folders = tuple(str(p) for p in environment(templates).loader.searchpath)
        tb = exc.__traceback__
        while tb is not None:           # the innermost frame of a template file
            f = tb.tb_frame.f_code.co_filename
            if f.startswith(folders):
                where, line = f, tb.tb_lineno
            tb = tb.tb_next
    user = str(Path(templates).resolve()) + "/" if templates else None
    in_user = bool(user and where and str(where).startswith(user))
    if isinstance(exc, jinja2.TemplateNotFound):
        msg = (f"template {exc.name!r} not found (templates are looked up inside the "
               "template folders only)")
    elif isinstance(exc, jinja2.TemplateError):
        msg = f"template error: {exc.message}"
    elif in_user:
        msg = f"template error: {type(exc).__name__}: {exc}"
    else:
        return None                     # a fault of symdyn itself
    return RenderError(msg, file=str(where or name), line=line)


def _stem(output, sol):
    if output:
        return Path(output).stem
    return re.sub(r"[^A-Za-z0-9_-]+", "-", sol.problem.title).strip("-").lower() or "sheet"


def _ylabel(o):
    unit = f" ({o['unit']})" if o["unit"] else ""
    return f"${name_latex(o['name'])}${unit}"


def graph_names(ctx):
    """``{branch: LaTeX}``: the labels of the linear graph's figure."""
    return {k: ref_latex(v) for k, v in ctx["graph"]["names"].items()}


def figure_names(stem, ctx):
    """``(graph file, {output: sketch file})``: the figures' names beside a sheet."""
    return (f"{stem}-graph.svg",
            {o["name"]: f"{stem}-{o['name']}.svg" for o in ctx["outputs"]
             if o["sketch"] is not None})


def system_name(stem):
    """The file name of the drawing of the system beside a Markdown sheet."""
    return f"{stem}-system.svg"


def system_figure(problem, fmt="svg"):
    """The drawing of the system at the top of a worked solution: SVG text
    (``fmt="svg"``) or a tikzpicture (``"tikz"``); None when the layout cannot
    draw it cleanly (the sheet then has no drawing; ``symdyn draw`` says why)."""
    try:
        return (schematic_svg if fmt == "svg" else schematic_tikz)(problem)
    except DrawError:
        return None


def render_markdown(sol, output=None, templates=None, heading=1, ctx=None, prefix=None,
                    checks=True):
    """``{path: text}``: the Markdown sheet and its SVG figures.

    With ``output`` None the figures are not written and the sheet is
    returned under the key None (for stdout). ``checks`` False leaves the
    lines of the solution's checks out (a key meant for students).
    """
    ctx = ctx or sheet_context(sol)
    stem = prefix or _stem(output, sol)
    files = {}
    folder = Path(output).parent if output else None
    graph_name, sketches = figure_names(stem, ctx)
    system_file = None
    if folder is not None:
        svg = system_figure(sol.problem)
        if svg is not None:
            system_file = system_name(stem)
            files[folder / system_file] = svg
        full = ctx["reduction"]["original"] if ctx.get("reduction") else ctx
        files[folder / graph_name] = graph_svg(full["graph"]["layout"], graph_names(full))
        if ctx.get("reduction"):          # the reduced route's graph, beside the full one
            files[folder / graph_name.replace("-graph.svg", "-reduced-graph.svg")] = \
                graph_svg(ctx["graph"]["layout"], graph_names(ctx))
        for o in ctx["outputs"]:
            if o["name"] in sketches:
                files[folder / sketches[o["name"]]] = sketch_svg(o["sketch"], _ylabel(o))
        for name, svg in frequency_svgs(stem, ctx).items():
            files[folder / name] = svg
    text = render_template(templates, "sheet.md.j2", s=ctx, figures=folder is not None,
                           graph_file=graph_name, sketch_files=sketches, h="#" * heading,
                           frequency_files=frequency_names(stem, ctx),
                           system_file=system_file, checks=checks)
    files[Path(output) if output else None] = text
    return files


def render_latex(sol, templates=None, standalone=True, ctx=None, checks=True):
    """The LaTeX sheet as a string (``checks`` False: without the checks' lines)."""
    ctx = ctx or sheet_context(sol)
    return render_template(templates, "sheet.tex.j2", s=ctx, standalone=standalone,
                           system_tikz=system_figure(sol.problem, "tikz"), checks=checks)


def render_student_markdown(sol, output=None, templates=None, heading=1, ctx=None,
                            prefix=None, figure=None):
    """``{path: text}``: a student's Markdown sheet (the problem, no solution),
    with its figure (``figure``, a :class:`SheetFigure`, written beside it as
    ``STEM-figure.svg`` when it is SVG text) and the linear graph when the
    problem shows it. With ``output`` None the sheet is under the key None
    and no figure file is written or shown."""
    ctx = ctx or student_context(sol, figure)
    stem = prefix or _stem(output, sol)
    folder = Path(output).parent if output else None
    files = {}
    graph_name = f"{stem}-graph.svg"
    figure_file = None
    fig = ctx["figure"].for_markdown(stem) if ctx["figure"] is not None else None
    if folder is not None:
        if ctx["graph"] is not None:
            files[folder / graph_name] = graph_svg(ctx["graph"]["layout"], graph_names(ctx))
        if fig is not None:
            figure_file, svg = fig
            if svg is not None:
                files[folder / figure_file] = svg
    text = render_template(templates, "student.md.j2", s=ctx, figures=folder is not None,
                           graph_file=graph_name, figure_file=figure_file, h="#" * heading)
    files[Path(output) if output else None] = text
    return files


def render_student_latex(sol, templates=None, standalone=True, ctx=None, figure=None,
                         pdf=False):
    """A student's LaTeX sheet as a string (``pdf``: to be compiled here, so a
    figure must be TikZ code)."""
    ctx = ctx or student_context(sol, figure)
    fig = ctx["figure"].for_latex(pdf=pdf) if ctx["figure"] is not None else None
    return render_template(templates, "student.tex.j2", s=ctx, standalone=standalone,
                           figure=fig)


def compile_pdf(tex, name="sheet", *, with_log=False):
    """Compile LaTeX to PDF bytes with pdflatex; deterministic.

    TeX runs sandboxed and time-limited (:mod:`symdyn.presentation.writers.tex`); ``name`` is
    kept for compatibility and does not reach TeX. With ``with_log`` returns
    ``(pdf, log_text)``.
    """
    stamp = f"\\pdfinfo{{/Keywords (symdyn-tex-sha256:{tex_digest(tex)})}}\n"
    tex = tex.replace("\\begin{document}", stamp + "\\begin{document}", 1)
    data, log = run_latex(tex)
    return (data, log) if with_log else data


def tex_digest(tex):
    """The SHA-256 of a sheet's LaTeX, stamped into its PDF (to spot stale PDFs)."""
    return hashlib.sha256(tex.encode("utf-8")).hexdigest()


def pdf_digest(pdf):
    """The LaTeX digest stamped into a PDF by :func:`compile_pdf`, or None."""
    m = re.search(rb"symdyn-tex-sha256:([0-9a-f]{64})", pdf)
    return m.group(1).decode() if m else None


def render_solution(sol, fmt, output=None, templates=None, audience="key", checks=True,
                    figure=None):
    """``{path: data}`` for one solved problem in ``fmt`` (md, tex, pdf, json).

    ``audience`` "key" is the worked solution (``checks`` False leaves the
    lines of its checks out); "student" the problem alone (title, statement,
    given values, what to find, ``figure``: the problem's :class:`SheetFigure`
    or None), whose JSON holds what the problem gives and asks and nothing
    derived. The path None (no ``output``) holds what goes to stdout.
    """
    if audience not in AUDIENCES:
        raise RenderError(f"unknown audience {audience!r} (one of {', '.join(AUDIENCES)})")
    if audience == "student":
        return _render_student(sol, fmt, output, templates, figure)
    if fmt == "json":
        return {Path(output) if output else None: dumps(sol)}
    if fmt == "md":
        return render_markdown(sol, output, templates, checks=checks)
    tex = render_latex(sol, templates, checks=checks)
    if fmt == "tex":
        return {Path(output) if output else None: tex}
    if fmt == "pdf":
        return {Path(output): compile_pdf(tex, _stem(output, sol))}
    raise RenderError(f"unknown format {fmt!r}")


def _render_student(sol, fmt, output, templates, figure):
    ctx = student_context(sol, figure)
    if fmt == "json":
        return {Path(output) if output else None: student_json(ctx)}
    if fmt == "md":
        return render_student_markdown(sol, output, templates, ctx=ctx)
    if fmt in ("tex", "pdf"):
        tex = render_student_latex(sol, templates, ctx=ctx, pdf=fmt == "pdf")
        if fmt == "tex":
            return {Path(output) if output else None: tex}
        return {Path(output): compile_pdf(tex, _stem(output, sol))}
    raise RenderError(f"unknown format {fmt!r}")


def anchor(title):
    """The Markdown heading anchor GitHub gives a title."""
    return re.sub(r"[^a-z0-9 -]", "", title.lower()).strip().replace(" ", "-")
