"""What every platform's export reads: the problems of a folder (or one file),
their variants drawn as ``symdyn variants`` draws them, each solved once.

:func:`collect` returns a list of :class:`Question` (one per problem), each
with its :class:`Item` list (one per variant; a problem without a
``[variants]`` table is its own single variant). An item holds plain data
only (numbers, the checker's notation, the problem file's text), so the
platforms' writers and the scripts they ship (PrairieLearn's ``server.py``,
Gradescope's ``run_autograder``) read the same answers.
"""

from __future__ import annotations

import functools
import tomllib
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

from ...errors import ProblemError
from ...interrupt import stop_pool, worker_init, worker_task
from ...model.problem import load_problem, problem_from_dict
from ...presentation.problemset.workers import job_count
from ...presentation.problemset.order import problem_set
from ..variants import draw_variants
from .answers import SYMBOLIC_KINDS, variant_answers

__all__ = ["Question", "Item", "collect", "problem_paths", "answer_fields"]


@dataclass
class Item:
    """One variant of a problem: its id, drawn values, problem file text and
    answers (:func:`~symdyn.course.export.answers.variant_answers`)."""

    id: str
    values: dict            # name -> the value as the variant's file has it (plain)
    text: str               # the variant's problem file
    file: str               # its name (problem1-07.toml)
    title: str
    statement: str
    answers: dict = field(default_factory=dict)
    solution_md: dict = field(default_factory=dict)     # {name: text} sheet and figures


@dataclass
class Question:
    """One problem: its stem, title, outputs, the seed and count its variants
    were drawn with, and its items."""

    stem: str
    title: str
    outputs: tuple
    seed: int
    count: int
    varied: bool            # drawn from a [variants] table (else the problem as it is)
    items: list
    schematic: str | None = None        # the system's drawing (SVG), the same for every item


def problem_paths(source):
    """The problem files of ``source``: a folder (in its set's order,
    :func:`~symdyn.presentation.problemset.order.problem_set`) or one file."""
    source = Path(source)
    if source.is_dir():
        return problem_set(source).paths
    return [source]         # read as variants reads it: the same message when it is missing


def _plain(v):
    from fractions import Fraction
    if isinstance(v, Fraction):
        return v.numerator if v.denominator == 1 else float(v)
    return v


def _solve_item(args):
    """Solve one variant (a worker's task): its answers, and its worked
    solution in Markdown when asked for."""
    text, name, sheet = args
    problem = problem_from_dict(tomllib.loads(text), file=name, text=text)
    return variant_answers(problem, sheet=sheet)


def _run(work, jobs):
    if jobs <= 1 or len(work) <= 1:
        return [_solve_item(w) for w in work]
    pool = ProcessPoolExecutor(max_workers=jobs, initializer=worker_init)
    try:
        out = list(pool.map(functools.partial(worker_task, _solve_item), work, chunksize=4))
    except BaseException:
        stop_pool(pool)
        raise
    pool.shutdown()
    return out


def collect(source, *, count, seed, sheets=False, schematic=False, jobs=1, warn=None):
    """The :class:`Question` of every linear problem of ``source`` with
    ``count`` variants each (drawn from ``seed``); ``sheets`` renders each
    variant's worked solution (Markdown and its figures), ``schematic`` the
    drawing of the system. A nonlinear problem is left out with a warning."""
    from ..variants import MAX_VARIANTS

    if not 1 <= count <= MAX_VARIANTS:
        raise ProblemError(f"--count must be from 1 to {MAX_VARIANTS}, not {count}")
    questions, work = [], []
    for path in problem_paths(source):
        problem = load_problem(path)
        if problem.nonlinear:
            if warn:
                warn(f"{path}: a nonlinear problem is not exported (its sheet is a "
                     "simulation, not a formula the platforms grade)")
            continue
        stem = Path(path).stem
        if problem.variants is not None:
            drawn = draw_variants(problem, count, seed, stem=stem)
            items = [Item(v.id, {k: _plain(x) for k, x in v.values.items()}, v.text,
                          v.problem_file, "", "") for v in drawn]
        else:
            if problem.text is None:
                raise ProblemError("the problem file's text is needed", file=str(path))
            items = [Item("01", {}, problem.text, Path(path).name, "", "")]
        fig = None
        if schematic:
            from ...presentation.schematics.drawing import schematic_svg
            fig = schematic_svg(problem, values=False)
        q = Question(stem, problem.title, tuple(problem.outputs), seed,
                     len(items), problem.variants is not None, items, fig)
        questions.append(q)
        work += [(it.text, it.file, sheets) for it in items]
    if not questions:
        raise ProblemError(f"{source} holds no linear problem to export")
    results = iter(_run(work, job_count(jobs, len(work))))
    for q in questions:
        for it in q.items:
            got = next(results)
            it.title, it.statement = got["title"], got["statement"]
            it.answers, it.solution_md = got["answers"], got.get("sheet", {})
    return questions


def answer_fields(question):
    """``[{name, kind, output, input}]``: the answers a question asks, the same
    for every variant (each output's ODE, response, transfer function from
    each input)."""
    first = question.items[0].answers
    fields = []
    for y in question.outputs:
        for kind in SYMBOLIC_KINDS:
            if kind == "transfer_function":
                for tf in first[y]["transfer"]:
                    fields.append({"name": f"tf_{y}_{tf['input']}", "kind": kind, "output": y,
                                   "input": tf["input"]})
            elif kind != "response" or first[y]["response"] is not None:
                fields.append({"name": f"{kind}_{y}", "kind": kind, "output": y,
                               "input": None})
    return fields
