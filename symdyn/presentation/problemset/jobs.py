"""Running ``symdyn build``'s tasks: in turn here (one job), or in worker
processes, the most urgent first.

A build's tasks: each problem solved and rendered (no TeX), then TeX runs:
every problem's sheet, each problem's part of the key's body once every
problem is rendered (:mod:`symdyn.presentation.problemset.key_pdf`), and
the key's front pass here once the parts are there. With workers, a free
worker takes the next problem to solve; with none left, the key's parts as
soon as they can be made, else a rendered problem's sheet (so the workers
that finish solving first are not idle while the last problems are
solved). While the front pass runs here, the workers compile the sheets
left. An error or a signal stops the workers at once and kills their TeX
(:func:`~symdyn.interrupt.stop_pool`); nothing is written before every task
has succeeded (the caller writes).
"""

from __future__ import annotations

from collections import deque
from concurrent.futures import FIRST_COMPLETED, wait
from pathlib import Path

from ...interrupt import stop_pool, worker_pool, worker_task
from ..writers.tex import keeps_outputs
from .key_pdf import assemble, body_tex, compile_job, key_tex, part_tex, parts_alone

__all__ = ["run_tasks"]


def run_tasks(jobs, work, solve, templates, parts_of, progress=None):
    """Solve ``work`` with ``solve`` (each returns a problem's result; a
    sheet to compile is its ``"pdf"``: ``(path, LaTeX)``), compile the
    sheets (each PDF joins the result's ``"files"``, its page count its
    ``"pages"``) and, when ``parts_of(results)`` gives the key's parts (else
    None: no key PDF to make), the key's PDF. ``progress(done, total,
    stem)`` as each problem is solved, in order. Returns ``(results, key)``
    with ``key`` ``(the key's one-file LaTeX, its PDF)`` or None."""
    if jobs <= 1:
        return _in_turn(work, solve, templates, parts_of, progress)
    pool = worker_pool(jobs)
    try:
        out = _Pooled(pool, jobs, work, solve, templates, parts_of, progress).run()
    except BaseException:
        stop_pool(pool)
        raise
    pool.shutdown()
    return out


def _sheet(r, compiled):
    pdf, r["pages"] = compiled
    r["files"][Path(r["pdf"][0])] = pdf


def _key(templates, parts, jobs, compiled):
    """``(the key's one-file LaTeX, its PDF)`` from the body's TeX runs
    (:func:`_body_jobs`): each problem's part compiled alone, else the whole
    body (compiled here when a part carries a counter over to the next)."""
    alone = None if jobs and jobs[0][0] == "body" else parts_alone(templates, parts, compiled)
    if alone is not None:
        body_pdf, pages, anchors = alone
    else:
        body_pdf, pages, anchors = compiled[0] if jobs and jobs[0][0] == "body" else \
            compile_job(_body_job(templates, parts))
    whole = key_tex(templates, parts, pages)
    return whole, assemble(templates, parts, pages, body_pdf, whole, anchors)


def _body_job(templates, parts):
    return ("body", body_tex(templates, parts), len(parts["bodies"]))


def _body_jobs(templates, parts):
    """The TeX runs of the key's body: a part per problem where TeX's outputs
    are kept (an edit then compiles its part alone, the others come from the
    cache), else the whole body in one run (each run pays the preamble)."""
    if not keeps_outputs() or not parts["bodies"]:
        return [_body_job(templates, parts)]
    return [("part", part_tex(templates, parts, i), 1) for i in range(len(parts["bodies"]))]


def _in_turn(work, solve, templates, parts_of, progress):
    results = []
    for w in work:
        results.append(solve(w))
        if progress is not None:
            progress(len(results), len(work), results[-1]["stem"])
    parts = parts_of(results)
    jobs = None if parts is None else _body_jobs(templates, parts)
    key = None if parts is None else _key(templates, parts, jobs,
                                          [compile_job(j) for j in jobs])
    for r in results:
        if r.get("pdf"):
            _sheet(r, compile_job(("sheet", r["pdf"][1], 0)))
    return results, key


class _Pooled:
    """One build's tasks over a process pool, at most ``jobs`` at a time
    (so that the most urgent task is the next one a worker takes)."""

    def __init__(self, pool, jobs, work, solve, templates, parts_of, progress):
        self.pool, self.jobs, self.solve = pool, jobs, solve
        self.templates, self.parts_of, self.progress = templates, parts_of, progress
        self.work = work
        self.todo = deque(enumerate(work))      # problems to solve
        self.sheets = deque()                   # rendered problems whose sheet waits
        self.results = [None] * len(work)
        self.pending = {}                       # future -> (kind, index)
        self.told = 0
        self.parts = self.key = None
        self.body_jobs, self.compiled = [], []  # the body's TeX runs, and what they gave

    def submit(self, func, arg, tag):
        self.pending[self.pool.submit(worker_task, func, arg)] = tag

    def submit_sheet(self):
        i = self.sheets.popleft()
        self.submit(compile_job, ("sheet", self.results[i]["pdf"][1], 0), ("sheet", i))

    def all_solved(self):
        self.parts = self.parts_of(self.results)
        if self.parts is not None:          # ahead of every sheet not yet handed out
            self.body_jobs = _body_jobs(self.templates, self.parts)
            self.compiled = [None] * len(self.body_jobs)
            for i, job in enumerate(self.body_jobs):
                self.submit(compile_job, job, ("part", i))

    def run(self):
        if not self.work:
            self.all_solved()
        while True:
            while len(self.pending) < self.jobs and (self.todo or self.sheets):
                if self.todo:
                    i, w = self.todo.popleft()
                    self.submit(self.solve, w, ("solve", i))
                else:
                    self.submit_sheet()
            if not self.pending:
                return self.results, self.key
            done, _ = wait(self.pending, return_when=FIRST_COMPLETED)
            for f in done:
                kind, i = self.pending.pop(f)
                self.finished(kind, i, f.result())

    def finished(self, kind, i, result):
        if kind == "solve":
            self.results[i] = result
            while self.told < len(self.work) and self.results[self.told] is not None:
                self.told += 1
                if self.progress is not None:
                    self.progress(self.told, len(self.work), self.results[self.told - 1]["stem"])
            if result.get("pdf"):
                self.sheets.append(i)
            if self.told == len(self.work) and not self.todo:
                self.all_solved()
        elif kind == "part":
            self.compiled[i] = result
            if all(c is not None for c in self.compiled):
                while self.sheets:          # nothing else waits: all to the workers,
                    self.submit_sheet()
                self.key = _key(self.templates, self.parts, self.body_jobs,   # the front
                                self.compiled)                                # here
        else:
            _sheet(self.results[i], result)
