"""``symdyn build``: the answer key of a whole folder of problems.

Every problem is solved and rendered first (in parallel processes with
``jobs > 1``); only when all of them succeed is anything written, so a bad
problem never leaves half an answer key behind. The key is one combined
document (Markdown and/or PDF, with a contents list) plus a sheet per
problem.
"""

from __future__ import annotations

import gc
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from ..errors import ProblemError
from .files import write_atomic
from ..model.problem import load_problem
from .render import (anchor, compile_pdf, environment, render_latex, render_markdown,
                     render_solution)
from .sheet import sheet_context
from ..solution.solve import solve

__all__ = ["build_answer_key", "KEY_NAME"]

KEY_NAME = "answer-key"
_SOLVED = [0]                  # problems solved in this process


def _one(args):
    """Solve and render one problem; returns plain data (picklable)."""
    path, outdir, formats, templates = args
    stem = Path(path).stem
    sol = solve(load_problem(path))
    ctx = sheet_context(sol)
    files = {}
    if "md" in formats:
        files.update(render_markdown(sol, str(Path(outdir) / f"{stem}.md"), templates,
                                     ctx=ctx))
    tex = render_latex(sol, templates, ctx=ctx)
    if "tex" in formats:
        files[Path(outdir) / f"{stem}.tex"] = tex
    if "pdf" in formats:
        files[Path(outdir) / f"{stem}.pdf"] = compile_pdf(tex, stem)
    if "json" in formats:
        files.update(render_solution(sol, "json", str(Path(outdir) / f"{stem}.json")))
    # the key's part, one heading level down, links to the figures the sheet wrote
    part_md = environment(templates).get_template("sheet.md.j2").render(
        s=ctx, figures="md" in formats, graph_file=f"{stem}-graph.svg",
        sketch_files={o["name"]: f"{stem}-{o['name']}.svg" for o in ctx["outputs"]
                      if o["sketch"] is not None}, h="##")
    body = render_latex(sol, templates, standalone=False, ctx=ctx)
    _SOLVED[0] += 1
    if _SOLVED[0] % 8 == 0 and not gc.isenabled():
        gc.collect()           # the command line runs without the automatic collector
    return {"stem": stem, "title": ctx["title"], "files": files, "md": part_md, "tex": body}


def build_answer_key(folder, outdir, *, formats=("md", "tex", "pdf"), jobs=1, templates=None,
                     title=None):
    """Solve every ``*.toml`` in ``folder`` into ``outdir``; returns the paths written."""
    folder = Path(folder)
    if not folder.is_dir():
        raise ProblemError(f"{folder} is not a folder")
    paths = sorted(folder.glob("*.toml"))
    if not paths:
        raise ProblemError(f"{folder} holds no problem files (*.toml)")
    outdir = Path(outdir)
    work = [(str(p), str(outdir), tuple(formats), templates) for p in paths]
    if jobs > 1 and len(work) > 1:
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            results = list(pool.map(_one, work))
    else:
        results = [_one(w) for w in work]
    title = title or f"Answer key: {folder.name}"
    env = environment(templates)
    anchors = [anchor(r["title"]) for r in results]
    files = {}
    for r in results:
        files.update(r["files"])
    if "md" in formats:
        files[outdir / f"{KEY_NAME}.md"] = env.get_template("key.md.j2").render(
            title=title, problems=[{"title": r["title"]} for r in results],
            parts=[r["md"] for r in results], anchors=anchors)
    if "tex" in formats or "pdf" in formats:
        key_tex = env.get_template("key.tex.j2").render(
            title=title, problems=[{"title": r["title"]} for r in results],
            bodies=[r["tex"] for r in results])
        if "tex" in formats:
            files[outdir / f"{KEY_NAME}.tex"] = key_tex
        if "pdf" in formats:
            files[outdir / f"{KEY_NAME}.pdf"] = compile_pdf(key_tex, KEY_NAME)
    for p in sorted(files, key=str):
        write_atomic(p, files[p])
    return sorted(str(p) for p in files)
