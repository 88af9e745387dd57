"""``symdyn build``: the answer key of a whole folder of problems.

Every problem is solved and rendered first (in parallel processes with
``jobs > 1``); only when all of them succeed is anything written, so a bad
problem never leaves half an answer key behind. The key is one combined
document (Markdown and/or PDF, with a contents list and a summary page)
plus a sheet per problem, in the problem set's order
(:mod:`symdyn.presentation.problemset.order`). The TeX runs come after each
problem is rendered: the same workers compile the sheets and the key's
body, then the key's PDF is assembled (:mod:`symdyn.presentation.problemset.jobs`,
:mod:`symdyn.presentation.problemset.key_pdf`). With ``audience="student"`` it is
a problem sheet instead: the students' sheets, in order, and one document
of them all. A problem unchanged since its outputs were written is not
solved again (:mod:`symdyn.presentation.problemset.cache`).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from ...errors import FileError, ProblemError, RouteError
from ...model.problem import load_problem
from ...solution.solve import solve
from .cache import (CACHE_NAME, cache_text, inputs_digest, key_digest, load_cache,
                         problem_key, record, reuse, cache_changed)
from ..writers.files import check_folder, check_output, write_files
from .order import problem_set
from .workers import MAX_JOBS, job_count, processors  # noqa: F401  (build's names)
from .jobs import run_tasks
from .key_pdf import key_parts, key_tex
from ..writers.frequency_figures import frequency_names
from .key_html import INDEX_NAME, html_documents, html_parts
from ..writers.html_sheet import sheet_page
from ..writers.render import (AUDIENCES, FORMATS, anchor, figure_names, render_latex,
                     render_markdown, render_solution, render_student_latex,
                     render_student_markdown, render_template, system_figure,
                              system_name)
from ..sheet.content import sheet_context, with_number
from ..sheet.nonlinear import nonlinear_context
from ..writers.nonlinear import render_nonlinear
from ...nonlinear.solve import solve_nonlinear
from ..sheet.student import student_context, student_json
from ..text.usertext import one_line

__all__ = ["build_answer_key", "job_count", "KEY_NAME", "STUDENT_NAME", "STUDENT_SUFFIX",
           "MAX_JOBS"]

KEY_NAME = "answer-key"
#: The students' combined problem sheet (``build --audience student``).
STUDENT_NAME = "problem-sheet"
#: A student's sheet of ``STEM.toml`` is ``STEM-student.md`` (beside a key's ``STEM.md``).
STUDENT_SUFFIX = "-student"


def _one(args):
    """Solve and render one problem; returns plain data (picklable)."""
    path, outdir, formats, templates, method, number, audience, checks, reduce = args
    stem = Path(path).stem
    problem = load_problem(path)
    for w in problem.warnings:      # they stop nothing (the console entry's format)
        print(f"symdyn: warning: {w}", file=sys.stderr)
    warnings = [str(w) for w in problem.warnings]
    if problem.nonlinear:
        return dict(_one_nonlinear(problem, stem, outdir, formats, templates, number, audience,
                                   method or problem.method), warnings=warnings)
    sol, fallback = _solved(problem, method, reduce, stem)
    if audience == "student":
        return dict(_one_student(sol, stem, outdir, formats, templates, number),
                    warnings=warnings)
    ctx = sheet_context(sol)
    if number is not None:
        ctx = with_number(ctx, number)
    files = {}
    md_path = Path(outdir) / f"{stem}.md"
    md_files = render_markdown(sol, str(md_path), templates, ctx=ctx, checks=checks) \
        if "md" in formats or "html" in formats else {}
    if "md" in formats:
        files.update(md_files)
    if "html" in formats:
        files[Path(outdir) / f"{stem}.html"] = sheet_page(md_files, md_path, ctx["title"],
                                                          templates)
    body = render_latex(sol, templates, standalone=False, ctx=ctx, checks=checks)  # key's part
    tex = render_template(templates, "sheet.tex.j2", s=ctx, standalone=True, body=body)
    if "tex" in formats:
        files[Path(outdir) / f"{stem}.tex"] = tex
    if "json" in formats:
        files.update(render_solution(sol, "json", str(Path(outdir) / f"{stem}.json")))
    # the key's part, one heading level down, links to the figures the sheet wrote
    graph_file, sketch_files = figure_names(stem, ctx)
    system_file = system_name(stem)
    part_md = render_template(
        templates, "sheet.md.j2", s=ctx, figures=bool(md_files), graph_file=graph_file,
        sketch_files=sketch_files, h="##", checks=checks,
        frequency_files=frequency_names(stem, ctx),
        system_file=system_file if Path(outdir) / system_file in md_files else None)
    notes = fallback + [f"{stem}: {res.dsolve.message}" for res in sol.outputs.values()
                        if res.dsolve is not None and res.dsolve.status != "agreed"]
    summary = _summary_parts(ctx, templates, formats)
    return {"stem": stem, "title": ctx["title"], "heading": ctx["heading"], "files": files,
            "md": part_md, "tex": body, "notes": notes, "pages": None, "warnings": warnings,
            "pdf": _pdf_job(outdir, stem, tex, formats), **summary,
            **_html(stem, part_md, summary["summary_md"], md_files, formats)}


def _html(stem, part_md, summary_md, md_files, formats):
    """A problem's parts of the HTML key (none without html in ``formats``)."""
    if "html" not in formats:
        return {"html": None, "html_headings": [], "summary_html": None}
    return html_parts(stem, part_md, summary_md, md_files)


def _solved(problem, method, reduce, stem):
    """``(Solution, notes)``: a route the command line asks of every problem
    (``--method impedance``, ``--method energy``, ``--reduce``) that does not
    apply to this one gives way to the linear graph's with a note; one the
    problem's own ``[solve] reduce`` or ``method`` asks for stops the build
    (RouteError)."""
    try:
        return solve(problem, method=method, reduce=reduce), []
    except RouteError as exc:
        if method not in ("impedance", "energy") and not reduce:
            raise                   # the problem's own [solve] route
        note = f"{stem}: {exc.message}; derived by the linear graph alone"
        return solve(problem, method="textbook" if method in ("impedance", "energy") else method,
                     reduce=False if reduce else None), [note]


def _one_nonlinear(problem, stem, outdir, formats, templates, number, audience,
                   method="textbook"):
    """A nonlinear problem's sheets and its parts of the key (the nonlinear stage;
    ``method="energy"`` adds the energy method's section)."""
    sol = solve_nonlinear(problem, method=method)
    if audience == "student":
        return _one_student(sol, stem, outdir, formats, templates, number)
    ctx = nonlinear_context(sol)
    if number is not None:
        ctx = with_number(ctx, number)
    files = {}
    md_path = Path(outdir) / f"{stem}.md"
    md_files = render_nonlinear(sol, "md", str(md_path), templates, ctx=ctx) \
        if "md" in formats or "html" in formats else {}
    if "md" in formats:
        files.update(md_files)
    if "html" in formats:
        files[Path(outdir) / f"{stem}.html"] = sheet_page(md_files, md_path, ctx["title"],
                                                          templates)
    tikz = system_figure(problem, "tikz")
    tex = render_template(templates, "nonlinear.tex.j2", s=ctx, standalone=True, checks=True,
                          system_tikz=tikz)
    body = render_template(templates, "nonlinear.tex.j2", s=ctx, standalone=False, checks=True,
                           system_tikz=tikz)
    if "tex" in formats:
        files[Path(outdir) / f"{stem}.tex"] = tex
    if "json" in formats:
        files.update(render_nonlinear(sol, "json", str(Path(outdir) / f"{stem}.json")))
    system_file = system_name(stem)
    part_md = render_template(templates, "nonlinear.md.j2", s=ctx, figures=bool(md_files),
                              sketch_files={o["name"]: f"{stem}-{o['name']}.svg"
                                            for o in ctx["outputs"]}, h="##", checks=True,
                              graph_file=f"{stem}-graph.svg",
                              system_file=system_file if Path(outdir) / system_file in md_files
                              else None)
    out = {"summary_md": None, "summary_tex": None}
    if "md" in formats or "html" in formats:
        out["summary_md"] = render_template(templates, "summary_nonlinear.md.j2", s=ctx,
                                            heading=ctx["heading"], h="###")
    if "tex" in formats or "pdf" in formats:
        out["summary_tex"] = render_template(templates, "summary_nonlinear.tex.j2", s=ctx,
                                             heading=ctx["heading"], standalone=False)
    notes = [f"{stem}: {sol.simulation.stopped}"] if sol.simulation.stopped else []
    return {"stem": stem, "title": ctx["title"], "heading": ctx["heading"], "files": files,
            "md": part_md, "tex": body, "notes": notes, "pages": None,
            "pdf": _pdf_job(outdir, stem, tex, formats), **out,
            **_html(stem, part_md, out["summary_md"], md_files, formats)}


def _pdf_job(outdir, name, tex, formats):
    """``(path, LaTeX)`` of a sheet's PDF, compiled later (:mod:`~symdyn.presentation.problemset.jobs`), or None."""
    return (str(Path(outdir) / f"{name}.pdf"), tex) if "pdf" in formats else None


def _summary_parts(ctx, templates, formats):
    """One problem's part of the key's summary page (per output its ODE with
    the given values and its key figures: the sheet's own context, printed
    by the templates summary.md.j2 and summary.tex.j2)."""
    out = {"summary_md": None, "summary_tex": None}
    if "md" in formats or "html" in formats:
        out["summary_md"] = render_template(templates, "summary.md.j2", s=ctx,
                                            heading=ctx["heading"], h="###")
    if "tex" in formats or "pdf" in formats:
        out["summary_tex"] = render_template(templates, "summary.tex.j2", s=ctx,
                                             heading=ctx["heading"], standalone=False)
    return out


def _one_student(sol, stem, outdir, formats, templates, number):
    """A student's sheet of one problem (no solution) and its part of the
    combined problem sheet; plain data, like :func:`_one`'s."""
    ctx = student_context(sol, number=number)
    name = f"{stem}{STUDENT_SUFFIX}"
    files = {}
    md_path = Path(outdir) / f"{name}.md"
    md_files = render_student_markdown(sol, str(md_path), templates, ctx=ctx) \
        if "md" in formats or "html" in formats else {}
    if "md" in formats:
        files.update(md_files)
    if "html" in formats:
        files[Path(outdir) / f"{name}.html"] = sheet_page(md_files, md_path, ctx["title"],
                                                          templates)
    if "tex" in formats:
        files[Path(outdir) / f"{name}.tex"] = render_student_latex(sol, templates, ctx=ctx)
    pdf = _pdf_job(outdir, name, render_student_latex(sol, templates, ctx=ctx, pdf=True),
                   formats) if "pdf" in formats else None
    if "json" in formats:
        files[Path(outdir) / f"{name}.json"] = student_json(ctx)
    # the combined document shows the figures the sheets wrote beside it
    fig = ctx["figure"]
    md_figure = fig.for_markdown(name) if fig is not None and md_files else None
    part_md = render_template(templates, "student.md.j2", s=ctx, figures=bool(md_files),
                              graph_file=f"{name}-graph.svg",
                              figure_file=md_figure[0] if md_figure else None, h="##")
    body = render_template(templates, "student.tex.j2", s=ctx, standalone=False,
                           figure=fig.for_latex(pdf="pdf" in formats) if fig is not None
                           else None)
    return {"stem": stem, "title": ctx["title"], "heading": ctx["heading"], "files": files,
            "md": part_md, "tex": body, "notes": [], "pages": None, "pdf": pdf,
            "summary_md": None, "summary_tex": None,
            **_html(name, part_md, None, md_files, formats)}


def build_answer_key(folder, outdir, *, formats=("md", "tex", "pdf"), jobs=1, templates=None,
                     title=None, method=None, warn=None, progress=None, audience="key",
                     checks=True, warning=None, force=False, reduce=None):
    """Solve every problem of ``folder`` into ``outdir``; returns the paths written
    (a list with ``skipped``: the problems reused unchanged).

    The problems are read in the problem set's order
    (:func:`~symdyn.presentation.problemset.order.problem_set`: ``index.toml``,
    else the files' ``number`` keys, else their names). ``method`` is
    :func:`~symdyn.solution.solve.solve`'s, and ``reduce`` (True: ``--reduce``;
    None: each problem's ``[solve] reduce``); a route asked of every problem
    that does not apply to one solves that one by the linear graph alone,
    with a note to ``warn``. ``warn``, when given, is called
    with each one-line message of a dsolve route that fell back to the
    textbook one, ``warning`` with each warning about the set's order (a
    file the index does not list); ``progress(done, total, stem)`` as each
    problem is solved and rendered. ``jobs`` None: one per processor.
    ``checks`` False leaves the lines of the checks out of the key;
    ``audience="student"`` writes the students' problem sheet instead of a
    key (``STEM-student.*`` and ``problem-sheet.*``).

    A problem whose file, its number, the formats, the audience, the
    templates and symdyn are unchanged since its outputs were written, and
    whose outputs are still there as written, is not solved again
    (:mod:`~symdyn.presentation.problemset.cache`; ``force`` solves every problem).

    Nothing is written unless every problem is solved and rendered, and no
    output would replace a problem file, a folder or a device, or another
    output (a problem named ``answer-key.toml`` is refused: its sheet would
    be the answer key).
    """
    if audience not in AUDIENCES:
        raise ProblemError(f"unknown audience {audience!r} (one of {', '.join(AUDIENCES)})")
    folder = Path(folder)
    if not folder.is_dir():
        raise ProblemError(f"{folder} is not a folder")
    pset = problem_set(folder)
    for w in pset.warnings if warning is not None else ():
        warning(w)
    paths = pset.paths
    outdir = Path(outdir)
    check_folder(outdir)
    student = audience == "student"
    combined = STUDENT_NAME if student else KEY_NAME
    suffix = STUDENT_SUFFIX if student else ""
    for p in paths:
        if p.stem + suffix == combined:
            raise ProblemError(f"its sheet would be written over the "
                               f"{'problem sheet' if student else 'answer key'} "
                               f"({combined}.md); rename the problem file", file=str(p))
        if "html" in formats and not student and p.stem == INDEX_NAME:
            raise ProblemError(f"its sheet would be written over the set's index "
                               f"({INDEX_NAME}.html); rename the problem file", file=str(p))
    inputs = paths + ([pset.index] if pset.index is not None else [])
    key_formats = [f for f in formats if f in FORMATS and f != "json"]
    for out in [outdir / f"{p.stem}{suffix}.{f}" for p in paths for f in formats] + \
            [outdir / f"{combined}.{f}" for f in key_formats] + [outdir / CACHE_NAME] + \
            ([outdir / f"{INDEX_NAME}.html"] if "html" in formats and not student else []):
        check_output(out, inputs=inputs)          # refused before anything is solved
    common = inputs_digest(templates)
    # what else a problem's outputs depend on: its number, the audience, the checks
    keys = [problem_key(e.path, common, formats,
                        f"{method}\0{audience}\0{checks}\0{e.number}"
                        + ({True: "\0reduce", False: "\0no-reduce"}.get(reduce, "")))
            for e in pset.entries]
    cache = load_cache(outdir) if not force else {"problems": {}, "key": None}
    kept = _reusable(cache, [e.path for e in pset.entries], keys, outdir, suffix)
    work = [(str(e.path), str(outdir), tuple(formats), templates, method, e.number, audience,
             checks, reduce) for e, k in zip(pset.entries, kept) if k is None]
    title = one_line(title or _default_title(folder, pset, student))
    whole = key_digest(common, title, formats, keys)
    key_entry = cache["key"] if all(k is not None for k in kept) else None
    key_entry = reuse(key_entry, whole, outdir) if key_formats else None
    key_pdf = key_entry is None and "pdf" in key_formats
    results = list(kept)

    def parts_of(fresh):            # every problem rendered: the key's parts, in order
        it = iter(fresh)
        results[:] = [k if k is not None else next(it) for k in kept]
        return key_parts(results, title, student) if key_pdf else None
    _, key_latex = run_tasks(job_count(jobs, len(work) + int(key_pdf) or 1), work, _one,
                             templates, parts_of, progress)
    for k in kept:
        for w in k["warnings"] if k is not None else ():
            print(f"symdyn: warning: {w}", file=sys.stderr)
    for r in results:
        for note in r["notes"] if warn is not None else ():
            warn(note)
    files = _gather(paths, results, outdir)
    entries = {p.stem + suffix: (_entry(k, r) if c is None else cache["problems"][p.stem + suffix])
               for p, k, r, c in zip(paths, keys, results, kept)}
    if key_entry is None and key_formats:
        key_files = _combined_documents(outdir, results, title, templates, formats, student,
                                        key_latex)
        files.update(key_files)
        key_entry = record(whole, key_files)
    text = cache_text(entries, key_entry)
    if files or cache_changed(outdir, text):
        files[outdir / CACHE_NAME] = text
    written = _Written(write_files(files, inputs=inputs))
    written.skipped = sum(k is not None for k in kept)
    return written


class _Written(list):
    """The paths written; ``skipped``: the problems reused unchanged."""
    skipped = 0


_PARTS = frozenset({"title", "heading", "md", "tex", "pages", "notes", "warnings", "outputs",
                    "summary_md", "summary_tex", "html", "html_headings", "summary_html"})


def _reusable(cache, paths, keys, outdir, suffix=""):
    """Each problem's recorded result when it can be reused unchanged, else None."""
    kept = []
    for p, k in zip(paths, keys):
        entry = reuse(cache["problems"].get(p.stem + suffix), k, outdir)
        if entry is not None and not _PARTS.issubset(entry):
            entry = None                # a record of another layout: built again
        kept.append(None if entry is None else dict(entry, files={}, stem=p.stem))
    return kept


def _entry(key, r):
    """A freshly built problem's record (its outputs' hashes and key parts)."""
    return record(key, r["files"], title=r["title"], heading=r["heading"], md=r["md"],
                  tex=r["tex"], pages=r["pages"], notes=r["notes"], warnings=r["warnings"],
                  summary_md=r["summary_md"], summary_tex=r["summary_tex"], html=r["html"],
                  html_headings=r["html_headings"], summary_html=r["summary_html"])


def _default_title(folder, pset, student):
    """The combined document's title without --title: the index file's (the
    key's "Answer key: ..."), else the folder's name."""
    name = pset.title or folder.name
    return name if student and pset.title else (f"Problems: {name}" if student
                                                else f"Answer key: {name}")


def _gather(paths, results, outdir):
    """Every problem's files in one dict; two problems writing one file are refused
    (a reused problem's files are those it recorded)."""
    files, made_by = {}, {}
    for p, r in zip(paths, results):
        for f in r["files"] or [outdir / n for n in r.get("outputs", ())]:
            if f in made_by:
                raise FileError(f"cannot write {f}: both {made_by[f]} and {p} would write it "
                                "(rename one of them)")
            made_by[f] = p
        files.update(r["files"])
    return files


def _combined_documents(outdir, results, title, templates, formats, student, key_latex):
    """``{path: data}`` of the one document of all problems, in order: the
    answer key (contents, summary page, each problem on a page of its own)
    or, for students, the problem sheet (the same without the summary).
    ``key_latex``: its LaTeX and PDF, when a PDF is asked for."""
    name = STUDENT_NAME if student else KEY_NAME
    files = {}
    if "md" in formats:
        problems = [{"title": r["title"], "heading": r["heading"]} for r in results]
        files[outdir / f"{name}.md"] = render_template(
            templates, "problems.md.j2" if student else "key.md.j2", title=title,
            problems=problems, parts=[r["md"] for r in results],
            anchors=[anchor(r["heading"]) for r in results],
            summaries=[] if student else [r["summary_md"] for r in results])
    if key_latex is not None:           # the PDF asked for (and the .tex it is stamped with)
        tex, files[outdir / f"{name}.pdf"] = key_latex
    elif "tex" in formats:              # no page known: \tableofcontents, two passes
        tex = key_tex(templates, key_parts(results, title, student), None)
    if "tex" in formats:
        files[outdir / f"{name}.tex"] = tex
    if "html" in formats:
        files.update(html_documents(outdir, results, title, templates, name, student))
    return files
