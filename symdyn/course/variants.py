"""Per-student variants of a problem (``symdyn variants``).

The ``[variants]`` table (read by :mod:`symdyn.model.variants`) says which
parameters vary and how; :func:`draw_variants` draws ``count`` variants from
a seed, each a complete problem file whose solution meets every ``require``
condition, and :func:`make_variants` solves and renders them: per variant its
problem file, its worked solution, its student sheet, and a summary
(``variants.md``/``.csv``/``.json``) of the values, I/O ODEs and key figures.

Every draw comes from SHA-256 of the seed, the variant's number, the draw's
number and the parameter's name (:func:`uniform`), never from ``hash()`` or
a generator whose algorithm may change: the same file, count and seed give the
same variants on any machine and Python version, and variant 3 is the same
whether 5 or 50 are drawn.

>>> uniform(7, "1", "0", "M") == uniform(7, "1", "0", "M")
True
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import tomllib
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path

import sympy

from ..errors import ProblemError
from ..interrupt import stop_pool, worker_pool, worker_task
from ..model.problem import problem_from_dict
from ..frequency.outputs import frequency_figure
from ..model.variants import FREQUENCY_FIGURES, KEY_FIGURES, Choices, fill_statement, two_figures
from ..presentation.problemset.workers import job_count
from ..presentation.writers.files import check_folder, check_output, write_files
from ..presentation.writers.html_sheet import render_format as render_solution
from ..solution.solve import solve
from .bounded import block_stopping, unblock
from .tomltext import literal, number_literal, variant_text

__all__ = ["draw_variants", "make_variants", "key_figure", "key_figure_values", "ode_text",
           "uniform", "Variant", "MAX_TRIES", "MAX_VARIANTS", "SUMMARY_NAME"]

#: Candidates drawn for one variant before the conditions are declared unmet.
MAX_TRIES = 40
#: Most variants one run draws.
MAX_VARIANTS = 1000
#: The summary files' name (``variants.md``, ``.csv``, ``.json``).
SUMMARY_NAME = "variants"


def _digest(seed, *labels):
    text = "\x00".join(["symdyn-variants", str(seed), *map(str, labels)])
    return hashlib.sha256(text.encode("utf-8")).digest()


def uniform(seed, *labels):
    """A number in [0, 1) (an exact Fraction of 53 bits) from the seed and labels."""
    return Fraction(int.from_bytes(_digest(seed, *labels)[:8], "big") >> 11, 2 ** 53)


def _index(seed, n, *labels):
    """An integer in [0, n) from the seed and labels (uniform to 2^-200)."""
    return int.from_bytes(_digest(seed, *labels), "big") % n


def _draw(param, seed, *labels):
    """One value of a varied parameter: a Fraction for a range, the file's
    value for a choice."""
    if isinstance(param, Choices):
        return param.values[_index(seed, len(param.values), *labels, param.name)]
    if param.step is not None:
        return param.low + param.step * _index(seed, param.count(), *labels, param.name)
    for j in range(64):             # a 2-figure rounding can leave the range at its ends
        x = two_figures(param.low + (param.high - param.low) * uniform(
            seed, *labels, param.name, j))
        if param.low <= x <= param.high:
            return x
    for x in (two_figures(param.low), two_figures(param.high), Fraction(0)):
        if param.low <= x <= param.high:
            return x
    return param.low


def _plain(v):
    """A drawn value as JSON/CSV data: an int, a float, or the choice's string."""
    if isinstance(v, Fraction):
        return v.numerator if v.denominator == 1 else float(v)
    return v


def _shown(v):
    if isinstance(v, Fraction):
        lit = number_literal(v)
        return lit.strip('"')
    return str(v)


# --- key figures ---------------------------------------------------------------------

def key_figure(res, name):
    """The key figure ``name`` (one of :data:`~symdyn.model.variants.KEY_FIGURES`)
    of a solved output, from the engine's :class:`~symdyn.solution.records.KeyFigures`;
    None where it does not apply.

    ``tau`` is the slowest time constant of the response's modes: -1/r of a
    real root r, 1/(zeta omega_n) = -1/sigma of a complex pair.  ``overshoot``
    is 0 for a response that settles without passing its final value.
    """
    fig = res.figures
    if fig is None:
        return None
    if name == "tau":
        taus = [float(x) for x in fig.time_constants]
        taus += [-1.0 / o.sigma for o in fig.oscillations if o.sigma < 0]
        return max(taus) if taus else None
    if name == "final":
        return None if fig.final_value is None else float(fig.final_value)
    if name == "overshoot":
        if fig.overshoot is not None:
            return float(fig.overshoot)
        return 0.0 if fig.final_value is not None and fig.order > 0 else None
    value = getattr(fig, name)
    return None if value is None else float(value)


def key_figure_values(res):
    """``{name: value or None}`` of every key figure of a solved output."""
    return {k: key_figure(res, k) for k in KEY_FIGURES}


def _number_text(c):
    c = sympy.nsimplify(c) if isinstance(c, sympy.Float) and c == int(c) else c
    if c.is_Rational:       # a decimal where it has one (4.1, as the sheet prints it), else p/q
        return number_literal(Fraction(int(c.p), int(c.q))).strip('"')
    return format(float(sympy.N(c, 20)), ".6g")


def _term(name, k):
    return name + "'" * k


def ode_text(res, problem):
    """The input-output ODE of a solved output with numbers, in the notation
    ``symdyn check --ode`` reads (``5*v_M' + 2*v_M = F``)."""
    ode = res.analysis.ode
    subs = problem.substitutions

    def side(coeffs_by_term):
        parts = []
        for term, c in coeffs_by_term:
            c = sympy.Integer(c) if isinstance(c, int) else c      # never text
            c = sympy.expand(c.xreplace(subs))
            if c == 0:
                continue
            neg = c.is_number and bool(c < 0) if c.is_real else False
            a = -c if neg else c
            text = term if a == 1 else f"{_number_text(a) if a.is_number else f'({a})'}*{term}"
            parts.append(("-" if neg else "+", text))
        if not parts:
            return "0"
        first = ("-" if parts[0][0] == "-" else "") + parts[0][1]
        return first + "".join(f" {s} {t}" for s, t in parts[1:])

    lhs = [(_term(res.name, k), c) for k, c in reversed(list(enumerate(ode.lhs)))]
    rhs = [(_term(u, k), c) for u, cs in ode.rhs.items()
           for k, c in reversed(list(enumerate(cs)))]
    return f"{side(lhs)} = {side(rhs)}"


# --- drawing -------------------------------------------------------------------------

@dataclass
class Variant:
    """One drawn variant: its id, values, problem file text and name."""

    number: int
    id: str
    values: dict            # name -> Fraction or the file's value
    text: str
    problem_file: str
    tries: int = 1
    data: dict = field(default_factory=dict)    # filled when solved (summary)


def _condition_holds(cond, values, sol):
    """``(True, None)``, or ``(False, why)`` for a condition and a solved variant."""
    subs = {}
    for sym, (fig, out) in cond.figures.items():
        v = frequency_figure(sol, out, fig) if fig in FREQUENCY_FIGURES else \
            key_figure(sol.output(out), fig)
        if v is None or not math.isfinite(v):
            return False, f"{fig}({out}) does not apply"
        subs[sym] = sympy.Float(v, 30)
    nums = []
    for e in cond.operands:
        x = e.xreplace(values).xreplace(subs)
        try:
            z = complex(sympy.N(x, 30))
        except (TypeError, ValueError):
            return False, "it holds a name without a value"
        if z.imag != 0 or not math.isfinite(z.real):
            return False, "a side is not a real number"
        nums.append(z.real)
    for a, op, b in zip(nums, cond.ops, nums[1:]):
        ok = {"<": a < b, "<=": a <= b, ">": a > b, ">=": a >= b}[op]
        if not ok:
            return False, "false"
    return True, None


def _load(text, name):
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:     # a bug of the writer, not of the input
        raise ProblemError(f"the variant's file is not TOML: {exc}", file=name) from None
    return problem_from_dict(data, file=name, text=text)


def draw_variants(problem, count, seed, *, stem=None):
    """``count`` variants of ``problem`` (which has a ``[variants]`` table),
    each meeting every ``require`` condition; a list of :class:`Variant`.

    Raises
    ------
    ProblemError
        When the problem has no ``[variants]`` table, or when a variant meeting
        the conditions is not found within :data:`MAX_TRIES` draws: the message
        says which condition failed how often.
    """
    return list(_drawn(problem, count, seed, stem))


def _drawn(problem, count, seed, stem=None):
    """:func:`draw_variants`, one variant at a time (each as soon as it is drawn)."""
    spec = problem.variants
    if spec is None:
        raise ProblemError("the problem has no [variants] table", file=problem.file,
                           key="variants")
    if not 1 <= count <= MAX_VARIANTS:
        raise ProblemError(f"--count must be from 1 to {MAX_VARIANTS}, not {count}")
    stem = stem or (Path(problem.file).stem if problem.file else "problem")
    width = max(2, len(str(count)))
    text = problem.text
    if text is None:
        raise ProblemError("variants are drawn from a problem file (its text is needed)")
    space = 1
    for p in spec.parameters:
        n = len(p.values) if isinstance(p, Choices) else p.count()
        space = None if n is None or space is None else space * n
    seen = set()
    for i in range(1, count + 1):
        vid = str(i).zfill(width)
        failed = {}             # condition text -> times failed
        found = fallback = None     # fallback: one meeting the conditions, an earlier's values
        again = "the values of an earlier variant"
        for k in range(MAX_TRIES):
            values = {p.name: _draw(p, seed, i, k) for p in spec.parameters}
            key = tuple(literal(values[n]) for n in spec.names)
            dup = key in seen and (space is None or space >= count)
            if dup and fallback is not None:
                failed[again] = failed.get(again, 0) + 1
                continue
            shown = {n: _shown(v) for n, v in values.items()}
            statement = fill_statement(spec.statement, shown) if spec.statement else None
            name = f"{stem}-{vid}.toml"
            vtext = variant_text(text, values, statement=statement,
                                 title=f"{problem.title} (variant {vid})",
                                 comment=f"variant {vid} of {stem}.toml (seed {seed}): "
                                         + ", ".join(f"{n} = {s}" for n, s in shown.items()))
            vp = _load(vtext, name)
            ok = True
            if spec.require:
                by_name = vp.values
                sol = None
                for cond in spec.require:
                    vals = {s: by_name[s.name] for e in cond.operands for s in e.free_symbols
                            if s.name in by_name and s not in cond.figures}
                    if cond.figures and sol is None:
                        sol = solve(vp, verify=False, symbolic=False)
                    holds, why = _condition_holds(cond, vals, sol)
                    if not holds:
                        reason = cond.text if why == "false" else f"{cond.text} ({why})"
                        failed[reason] = failed.get(reason, 0) + 1
                        ok = False
                        break
            if ok and not dup:
                found = Variant(i, vid, values, vtext, name, tries=k + 1)
                break
            if ok:
                fallback = Variant(i, vid, values, vtext, name, tries=k + 1)
                failed[again] = failed.get(again, 0) + 1
        found = found or fallback      # the conditions leave fewer sets than variants
        if found is None:
            how = "; ".join(f"{c!r} failed {n} time{'s' * (n != 1)}" for c, n in
                            sorted(failed.items(), key=lambda cn: -cn[1]))
            raise ProblemError(f"no variant {vid} met the conditions in {MAX_TRIES} draws: {how}"
                               " (widen the ranges or loosen the conditions)",
                               file=problem.file, key="variants.require")
        seen.add(tuple(literal(found.values[n]) for n in spec.names))
        yield found


# --- solving and rendering -----------------------------------------------------------

def _solve_variant(args):
    """Solve and render one variant; returns plain data (picklable). ``audience``
    None writes its worked solution and its student sheet, "key" the solution
    only, "student" the student's sheet only (no answer in the folder but the
    summary's)."""
    text, name, outdir, formats, templates, audience = args
    outdir = Path(outdir)
    problem = _load(text, str(outdir / name))
    if problem.nonlinear:
        return _solve_nonlinear_variant(problem, text, name, outdir, formats, templates,
                                        audience)
    sol = solve(problem)
    stem = Path(name).stem
    files = {outdir / name: text}
    order = ["md", *[f for f in formats if f != "md"]]
    solution, student = {}, {}
    for fmt in order if audience != "student" else ():
        solution.update(render_solution(sol, fmt, output=str(outdir / f"{stem}.{fmt}"),
                                        templates=templates))
    for fmt in order if audience != "key" else ():
        student.update(render_solution(sol, fmt, output=str(outdir / f"{stem}-student.{fmt}"),
                                       templates=templates, audience="student"))
    files.update(solution)
    files.update(student)
    outputs = {}
    for out, res in sol.outputs.items():
        outputs[out] = {"ode": ode_text(res, problem), "key_figures": key_figure_values(res),
                        "classification": res.figures.classification if res.figures else None}
    return {"files": files, "outputs": outputs,
            "solution_files": sorted(str(Path(p).name) for p in solution
                                     if Path(p).stem == stem),
            "student_files": sorted(str(Path(p).name) for p in student
                                    if Path(p).stem == f"{stem}-student")}


def _solve_nonlinear_variant(problem, text, name, outdir, formats, templates, audience):
    """A nonlinear variant: its sheet by the nonlinear stage, the summary's row from the
    linearized model where there is one."""
    from ..nonlinear.solve import solve_nonlinear

    sol = solve_nonlinear(problem)
    stem = Path(name).stem
    order = ["md", *[f for f in formats if f != "md"]]
    solution, student = {}, {}
    for fmt in order if audience != "student" else ():
        solution.update(render_solution(sol, fmt, output=str(outdir / f"{stem}.{fmt}"),
                                        templates=templates))
    for fmt in order if audience != "key" else ():
        student.update(render_solution(sol, fmt, output=str(outdir / f"{stem}-student.{fmt}"),
                                       templates=templates, audience="student"))
    files = {outdir / name: text, **solution, **student}
    outputs = {}
    for out in problem.outputs:
        res = sol.linear.outputs.get(out) if sol.linear is not None else None
        outputs[out] = {"ode": ("nonlinear; linearized: " + ode_text(res, sol.linear.problem))
                        if res is not None else "nonlinear (no linearization)",
                        "key_figures": key_figure_values(res) if res is not None else
                        {k: None for k in KEY_FIGURES},
                        "classification": res.figures.classification
                        if res is not None and res.figures else None}
    return {"files": files, "outputs": outputs,
            "solution_files": sorted(str(Path(p).name) for p in solution
                                     if Path(p).stem == stem),
            "student_files": sorted(str(Path(p).name) for p in student
                                    if Path(p).stem == f"{stem}-student")}


def _solve_all(drawn, job, jobs, check):
    """``(variants, results)``: each variant of ``drawn`` (an iterator) checked
    with ``check`` and solved; with workers, each is solved as soon as it is
    drawn, while the next ones are drawn here."""
    variants, results = [], []
    if jobs <= 1:
        for v in drawn:
            check(v)
            variants.append(v)
        return variants, [_solve_variant(job(v)) for v in variants]
    pool = worker_pool(jobs)
    try:
        for v in drawn:
            check(v)
            variants.append(v)
            masked = block_stopping()   # a submit may fork a worker: no signal in fork's hooks
            try:
                results.append(pool.submit(worker_task, _solve_variant, job(v)))
            finally:
                unblock(masked)
        results = [f.result() for f in results]
    except BaseException:
        stop_pool(pool)
        raise
    pool.shutdown()
    return variants, results


def make_variants(path, outdir, *, count, seed, formats=("md",), templates=None, roster=None,
                  jobs=1, warn=None, audience=None):
    """Draw, solve and render ``count`` variants of the problem file ``path``
    into ``outdir``; with ``roster`` (a CSV with a ``student`` column) also
    ``assignments.csv``. ``audience`` None writes each variant's worked
    solution and its student sheet; ``"key"`` the solutions only,
    ``"student"`` the student sheets only. Nothing is written unless every
    variant is solved and rendered. Returns the paths written."""
    from ..model.problem import load_problem
    from .roster import assign, read_roster

    path, outdir = Path(path), Path(outdir)
    problem = load_problem(path)
    students = read_roster(roster) if roster is not None else None
    check_folder(outdir)
    stem = path.stem
    if audience not in (None, "key", "student"):
        raise ProblemError(f"unknown audience {audience!r} (key or student)")
    drawn = _drawn(problem, count, seed, stem)
    variants, results = _solve_all(
        drawn, lambda v: (v.text, v.problem_file, str(outdir), tuple(formats), templates,
                          audience),
        job_count(jobs, count if 1 <= count <= MAX_VARIANTS else 1),
        lambda v: check_output(outdir / v.problem_file, inputs=[path]))
    files = {}
    rows = []
    for v, r in zip(variants, results):
        files.update(r["files"])
        rows.append({"id": v.id, "values": {k: _plain(x) for k, x in v.values.items()},
                     "problem_file": v.problem_file, "solution_files": r["solution_files"],
                     "student_files": r["student_files"], "tries": v.tries,
                     "outputs": r["outputs"]})
    summary = {"problem": stem, "seed": seed, "count": count,
               "parameters": list(problem.variants.names),
               "require": [c.text for c in problem.variants.require], "variants": rows}
    files[outdir / f"{SUMMARY_NAME}.json"] = json.dumps(summary, indent=2,
                                                        ensure_ascii=False) + "\n"
    files[outdir / f"{SUMMARY_NAME}.csv"] = _summary_csv(summary)
    files[outdir / f"{SUMMARY_NAME}.md"] = _summary_md(summary, problem.title)
    if students is not None:
        files[outdir / "assignments.csv"] = _assignments_csv(
            [(s, rows[assign(seed, s, count)]["id"]) for s in students])
    return write_files(files, inputs=[path] + ([roster] if roster is not None else []))


def _fig(v):
    return "" if v is None else format(v, ".4g")


def _summary_csv(summary):
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    names = summary["parameters"]
    w.writerow(["variant", "problem_file", *names, "output", "ode", *KEY_FIGURES])
    for row in summary["variants"]:
        for out, o in row["outputs"].items():
            w.writerow([row["id"], row["problem_file"], *[row["values"][n] for n in names], out,
                        o["ode"], *[_fig(o["key_figures"][k]) for k in KEY_FIGURES]])
    return buf.getvalue()


def _md_cell(text):
    return str(text).replace("|", "\\|").replace("\n", " ")


def _summary_md(summary, title):
    names = summary["parameters"]
    lines = [f"# Variants: {_md_cell(title)}", "",
             f"{len(summary['variants'])} variants of `{summary['problem']}.toml`, seed "
             f"{summary['seed']}."]
    if summary["require"]:
        lines += ["", "Every variant meets: " + "; ".join(f"`{c}`" for c in summary["require"])
                  + "."]
    lines += ["", "| variant | " + " | ".join(names) + " | output | I/O ODE | "
              + " | ".join(KEY_FIGURES) + " |",
              "|---" * (len(names) + 3 + len(KEY_FIGURES)) + "|"]
    for row in summary["variants"]:
        for out, o in row["outputs"].items():
            lines.append("| " + " | ".join(
                [row["id"], *[_md_cell(row["values"][n]) for n in names], f"`{out}`",
                 f"`{_md_cell(o['ode'])}`", *[_fig(o["key_figures"][k]) for k in KEY_FIGURES]])
                + " |")
    return "\n".join(lines) + "\n"


def _assignments_csv(pairs):
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["student", "variant"])
    for s, v in pairs:
        w.writerow([s, v])
    return buf.getvalue()
