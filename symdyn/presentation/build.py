"""``symdyn build``: the answer key of a whole folder of problems.

Every problem is solved and rendered first (in parallel processes with
``jobs > 1``); only when all of them succeed is anything written, so a bad
problem never leaves half an answer key behind. The key is one combined
document (Markdown and/or PDF, with a contents list) plus a sheet per
problem.
"""

from __future__ import annotations

import functools
import os
import re
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from ..errors import FileError, ProblemError
from ..interrupt import stop_pool, worker_init, worker_task
from ..model.problem import load_problem
from ..solution.solve import solve
from .buildcache import (CACHE_NAME, cache_text, inputs_digest, key_digest, load_cache,
                         problem_key, record, reuse, cache_changed)
from .files import check_folder, check_output, write_files
from .render import (FORMATS, anchor, compile_pdf, figure_names, render_latex, render_markdown,
                     render_solution, render_template)
from .sheet import sheet_context
from .usertext import one_line

__all__ = ["build_answer_key", "job_count", "KEY_NAME", "MAX_JOBS"]

KEY_NAME = "answer-key"
MAX_JOBS = 64          #: most worker processes, whatever --jobs asks


def _one(args):
    """Solve and render one problem; returns plain data (picklable)."""
    path, outdir, formats, templates, method = args
    stem = Path(path).stem
    problem = load_problem(path)
    for w in problem.warnings:      # they stop nothing (the console entry's format)
        print(f"symdyn: warning: {w}", file=sys.stderr)
    sol = solve(problem, method=method)
    ctx = sheet_context(sol)
    files = {}
    if "md" in formats:
        files.update(render_markdown(sol, str(Path(outdir) / f"{stem}.md"), templates,
                                     ctx=ctx))
    body = render_latex(sol, templates, standalone=False, ctx=ctx)    # the key's part
    tex = render_template(templates, "sheet.tex.j2", s=ctx, standalone=True, body=body)
    if "tex" in formats:
        files[Path(outdir) / f"{stem}.tex"] = tex
    pages = None
    if "pdf" in formats:
        pdf, log = compile_pdf(tex, stem, with_log=True)
        files[Path(outdir) / f"{stem}.pdf"] = pdf
        pages = page_count(log)
    if "json" in formats:
        files.update(render_solution(sol, "json", str(Path(outdir) / f"{stem}.json")))
    # the key's part, one heading level down, links to the figures the sheet wrote
    graph_file, sketch_files = figure_names(stem, ctx)
    part_md = render_template(
        templates, "sheet.md.j2", s=ctx, figures="md" in formats, graph_file=graph_file,
        sketch_files=sketch_files, h="##")
    notes = [f"{stem}: {res.dsolve.message}" for res in sol.outputs.values()
             if res.dsolve is not None and res.dsolve.status != "agreed"]
    return {"stem": stem, "title": ctx["title"], "files": files, "md": part_md, "tex": body,
            "notes": notes, "pages": pages, "warnings": [str(w) for w in problem.warnings]}


def page_count(log):
    """The pages of a PDF, from pdflatex's log ("Output written on ... (N pages")."""
    m = re.search(r"Output written on .*?\((\d+) pages?", log, flags=re.S)
    return int(m.group(1)) if m else None


def first_pages(pages):
    """Each problem's first page in the key (numbered from 1 after the
    contents), from its sheet's page count; None when one is unknown.

    >>> first_pages([3, 5, 2])
    [1, 4, 9]
    """
    if not pages or any(p is None for p in pages):
        return None
    return [1 + sum(pages[:i]) for i in range(len(pages))]


def _key_pdf(key_tex, starts):
    """``(tex, pdf)`` of the answer key: one pdflatex pass with the contents
    list typeset from ``starts`` (the sheets' page counts); if a problem
    began on another page than its sheet predicts (the log's
    ``symdyn-problem-page`` lines), the key is set again with the pages it
    found (a problem's first page does not depend on the contents list)."""
    tex = key_tex(starts)
    pdf, log = compile_pdf(tex, KEY_NAME, with_log=True)
    found = [int(n) for _, n in sorted(
        (int(i), n) for i, n in re.findall(r"symdyn-problem-page:(\d+):(\d+)", log))]
    if starts is not None and found and found != starts:
        tex = key_tex(found)
        pdf = compile_pdf(tex, KEY_NAME)
    return tex, pdf


def processors():
    """The processors this process may run on (its CPU affinity, else the machine's)."""
    try:
        return len(os.sched_getaffinity(0)) or 1
    except (AttributeError, OSError):     # pragma: no cover - not on Linux
        return os.cpu_count() or 1


def job_count(jobs=None, problems=None):
    """The worker processes ``jobs`` asks for (None: one per processor), at
    most the processors here (and :data:`MAX_JOBS`), at most one per
    problem; at least 1."""
    cap = min(processors(), MAX_JOBS)
    n = cap if jobs is None else max(1, min(int(jobs), cap))
    return min(n, problems) if problems else n


def _solve_all(work, jobs, progress=None):
    """Every problem's rendered files, in order; with ``jobs > 1`` in worker
    processes, stopped at once (and their TeX killed) on an error or a signal.
    ``progress(done, total, stem)`` is called as each problem is finished."""
    def tell(results, r):
        results.append(r)
        if progress is not None:
            progress(len(results), len(work), r["stem"])

    results = []
    if jobs <= 1:
        for w in work:
            tell(results, _one(w))
        return results
    pool = ProcessPoolExecutor(max_workers=jobs, initializer=worker_init)
    try:
        for r in pool.map(functools.partial(worker_task, _one), work):
            tell(results, r)
    except BaseException:
        stop_pool(pool)
        raise
    pool.shutdown()
    return results


def build_answer_key(folder, outdir, *, formats=("md", "tex", "pdf"), jobs=1, templates=None,
                     title=None, method="textbook", warn=None, progress=None, force=False):
    """Solve every ``*.toml`` in ``folder`` into ``outdir``; returns the paths written
    (a list with ``skipped``: the problems reused unchanged).

    ``method`` is :func:`~symdyn.solution.solve.solve`'s; ``warn``, when
    given, is called with each one-line message of a dsolve route that fell
    back to the textbook one; ``progress(done, total, stem)`` as each
    problem is solved and rendered. ``jobs`` None: one per processor.

    A problem whose file, the formats, the templates and symdyn are
    unchanged since its outputs were written, and whose outputs are still
    there as written, is not solved again (:mod:`~symdyn.presentation.buildcache`;
    ``force`` solves every problem).

    Nothing is written unless every problem is solved and rendered, and no
    output would replace a problem file, a folder or a device, or another
    output (a problem named ``answer-key.toml`` is refused: its sheet would
    be the answer key).
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise ProblemError(f"{folder} is not a folder")
    paths = sorted(folder.glob("*.toml"))
    if not paths:
        raise ProblemError(f"{folder} holds no problem files (*.toml)")
    outdir = Path(outdir)
    check_folder(outdir)
    for p in paths:
        if p.stem == KEY_NAME:
            raise ProblemError(f"its sheet would be written over the answer key "
                               f"({KEY_NAME}.md); rename the problem file", file=str(p))
    key_formats = [f for f in formats if f in FORMATS and f != "json"]
    for out in [outdir / f"{p.stem}.{f}" for p in paths for f in formats] + \
            [outdir / f"{KEY_NAME}.{f}" for f in key_formats] + [outdir / CACHE_NAME]:
        check_output(out, inputs=paths)           # refused before anything is solved
    common = inputs_digest(templates)
    keys = [problem_key(p, common, formats, method) for p in paths]
    cache = load_cache(outdir) if not force else {"problems": {}, "key": None}
    kept = _reusable(cache, paths, keys, outdir)
    work = [(str(p), str(outdir), tuple(formats), templates, method)
            for p, k in zip(paths, kept) if k is None]
    fresh = iter(_solve_all(work, job_count(jobs, len(work)), progress))
    results = [k if k is not None else next(fresh) for k in kept]
    for k in kept:
        for w in k["warnings"] if k is not None else ():
            print(f"symdyn: warning: {w}", file=sys.stderr)
    for r in results:
        for note in r["notes"] if warn is not None else ():
            warn(note)
    title = one_line(title or f"Answer key: {folder.name}")
    anchors = [anchor(r["title"]) for r in results]
    files, made_by = {}, {}
    for p, r in zip(paths, results):
        for f in r["files"] or [outdir / n for n in r["outputs"]]:
            if f in made_by:
                raise FileError(f"cannot write {f}: both {made_by[f]} and {p} would write it "
                                "(rename one of them)")
            made_by[f] = p
        files.update(r["files"])
    entries = {p.stem: (_entry(k, r) if c is None else cache["problems"][p.stem])
               for p, k, r, c in zip(paths, keys, results, kept)}
    whole = key_digest(common, title, formats, keys)
    key_entry = cache["key"] if all(k is not None for k in kept) else None
    key_entry = reuse(key_entry, whole, outdir) if key_formats else None
    if key_entry is None and key_formats:
        key_files = _key_files(outdir, formats, templates, title, results, anchors)
        files.update(key_files)
        key_entry = record(whole, key_files)
    text = cache_text(entries, key_entry)
    if files or cache_changed(outdir, text):
        files[outdir / CACHE_NAME] = text
    written = _Written(write_files(files, inputs=paths))
    written.skipped = sum(k is not None for k in kept)
    return written


class _Written(list):
    """The paths written; ``skipped``: the problems reused unchanged."""
    skipped = 0


_PARTS = frozenset({"title", "md", "tex", "pages", "notes", "warnings", "outputs"})


def _reusable(cache, paths, keys, outdir):
    """Each problem's recorded result when it can be reused unchanged, else None."""
    kept = []
    for p, k in zip(paths, keys):
        entry = reuse(cache["problems"].get(p.stem), k, outdir)
        if entry is not None and not _PARTS.issubset(entry):
            entry = None                # a record of another layout: built again
        kept.append(None if entry is None else dict(entry, files={}, stem=p.stem))
    return kept


def _entry(key, r):
    """A freshly built problem's record (its outputs' hashes and key parts)."""
    return record(key, r["files"], title=r["title"], md=r["md"], tex=r["tex"],
                  pages=r["pages"], notes=r["notes"], warnings=r["warnings"])


def _key_files(outdir, formats, templates, title, results, anchors):
    """``{path: data}`` of the combined key (Markdown, LaTeX, PDF)."""
    files = {}
    if "md" in formats:
        files[outdir / f"{KEY_NAME}.md"] = render_template(
            templates, "key.md.j2", title=title,
            problems=[{"title": r["title"]} for r in results],
            parts=[r["md"] for r in results], anchors=anchors)
    if "tex" in formats or "pdf" in formats:
        def key_tex(pages):
            return render_template(
                templates, "key.tex.j2", title=title,
                problems=[{"title": r["title"]} for r in results],
                bodies=[r["tex"] for r in results], pages=pages)
        starts = first_pages([r["pages"] for r in results])
        tex, pdf = _key_pdf(key_tex, starts) if "pdf" in formats else (key_tex(starts), None)
        if "tex" in formats:
            files[outdir / f"{KEY_NAME}.tex"] = tex
        if pdf is not None:
            files[outdir / f"{KEY_NAME}.pdf"] = pdf
    return files
