"""Grading a class's answers (``symdyn grade``).

Each row of the answers file (``student,problem,output,kind,answer``) is
checked by :mod:`symdyn.checker` (the engine and diagnosis of ``symdyn
check``) against that student's variant: the ``--assignments`` give a
student's variant id, ``variants.json`` of the variants folder its problem
file; without an assignment, the problem file the row names (a problem's stem
or a variant's).  Each problem file is read and derived once per run
(:class:`Reference`), every answer to it reuses the derivation.

A row that cannot be graded never stops the batch: it gets its own verdict
(:data:`VERDICTS`) and a message.  Student text is only ever read by the safe
parser.
"""

from __future__ import annotations

import functools
import json
from dataclasses import dataclass, field
from pathlib import Path

from ..checker.frequency import check_frequency
from ..checker.ode import check_ode, check_response
from ..checker.verdict import Finding
from ..derivation.analysis import analyze
from ..errors import ExpressionError, ProblemError, SymdynError
from ..interrupt import stop_pool, worker_pool, worker_task
from ..model.problem import load_problem, output_names, read_bytes
from ..parsing.expressions import MAX_LENGTH
from ..presentation.problemset.workers import job_count
from ..presentation.writers.files import check_folder, check_output, write_files
from ..solution.solve import solve
from .bounded import MEMORY_BOUND, TIME_BOUND, Bounded
from .csvfile import read_table
from .report import grades_csv, report_html, report_json, report_md, students_csv
from .roster import read_assignments
from .rubric import Rubric, read_rubric


#: The largest variants.json read (a thousand variants take some 300 kB).
MAX_VARIANTS_BYTES = 16_000_000

__all__ = ["grade_class", "grade_rows", "read_answers", "check_answer", "Answer", "Grade",
           "Reference",
           "ProblemFolder", "VERDICTS", "KINDS", "MAX_ANSWER", "ANSWER_COLUMNS"]

#: Every verdict of a row: right, wrong, unreadable (the answer cannot be read),
#: and those of rows that cannot be graded.
VERDICTS = {
    "right": "the answer is right",
    "wrong": "the answer is wrong (the findings say how)",
    "unreadable": "the answer cannot be read as an ODE or a response",
    "too_large": f"the answer is longer than {MAX_LENGTH} characters",
    "unknown_problem": "the row names no problem of the folder (or the student has no variant)",
    "unknown_output": "the row names no variable of the problem",
    "unknown_kind": "the kind is neither ode nor response",
    "not_checked": "the engine could not check the answer (the message says why)",
}
#: What an answer may be.
#: the kinds of answer a class hands in (the nonlinear ones: ``check``'s own flags)
KINDS = ("ode", "response", "state_equations", "operating_point", "linearization", "frequency")
#: Longest answer checked, in characters (the safe parser's limit).
MAX_ANSWER = MAX_LENGTH
#: The columns of the answers file.
ANSWER_COLUMNS = ("student", "problem", "output", "kind", "answer")


@dataclass(frozen=True)
class Answer:
    line: int
    student: str
    problem: str
    output: str
    kind: str
    answer: str


@dataclass
class Grade:
    """The grading of one answer; ``findings`` are the checker's Finding objects."""

    verdict: str
    findings: tuple = ()
    message: str = ""
    problem: str = ""           # the problem's stem (a variant's base problem)
    variant: str = ""
    problem_file: str = ""
    score: float = 0


def read_answers(path):
    """The rows of an answers file, in order (:class:`Answer`)."""
    return [Answer(line, *(row[c] if c == "answer" else row[c].strip() for c in ANSWER_COLUMNS))
            for line, row in read_table(path, list(ANSWER_COLUMNS))]


# --- the problems folder ------------------------------------------------------------

@dataclass
class _VariantSet:
    folder: Path
    problem: str
    files: dict                         # variant id -> problem file path
    assignments: dict = field(default_factory=dict)


class ProblemFolder:
    """What ``--problems DIR`` holds: problem files (``*.toml``), and variants
    folders (``variants.json``, in DIR itself or one level down)."""

    def __init__(self, folder, assignments=None):
        folder = Path(folder)
        if not folder.is_dir():
            raise ProblemError(f"{folder} is not a folder", key="--problems")
        self.folder = folder
        self.sets = {}                  # problem stem -> _VariantSet
        self.files = {}                 # stem -> path (problem and variant files)
        self.variant_of = {}            # variant file stem -> (problem stem, id)
        for sub in [folder, *sorted(p for p in folder.iterdir() if p.is_dir())]:
            for p in sorted(sub.glob("*.toml")):
                self.files.setdefault(p.stem, p)
            if (sub / "variants.json").is_file():
                self._read_set(sub)
        given = [Path(a) for a in assignments or ()]
        if not given:
            given = [s.folder / "assignments.csv" for s in self.sets.values()
                     if (s.folder / "assignments.csv").is_file()]
        for a in given:
            self._assign(a)

    def _read_set(self, sub):
        name = str(sub / "variants.json")
        raw = read_bytes(sub / "variants.json", MAX_VARIANTS_BYTES, "variants file")
        try:
            data = json.loads(raw.decode("utf-8-sig"))
        except (UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise ProblemError(f"cannot read the variants: {exc}", file=name) from None
        ok = (isinstance(data, dict) and isinstance(data.get("problem"), str)
              and isinstance(data.get("variants"), list)
              and all(isinstance(v, dict) and isinstance(v.get("id"), str)
                      and isinstance(v.get("problem_file"), str) for v in data["variants"]))
        if not ok:
            raise ProblemError("not a variants file (problem, and variants each with id and "
                               "problem_file)", file=name)
        stem = data["problem"]
        if stem in self.sets:
            raise ProblemError(f"two variants folders of {stem}: {self.sets[stem].folder} and "
                               f"{sub}", file=name)
        files = {}
        for v in data["variants"]:
            p = (sub / v["problem_file"])
            if Path(v["problem_file"]).is_absolute() or ".." in Path(v["problem_file"]).parts:
                raise ProblemError(f"the problem file {v['problem_file']!r} is not in the "
                                   "folder", file=name)
            files[v["id"]] = p
            self.variant_of[p.stem] = (stem, v["id"])
            self.files[p.stem] = p
        self.sets[stem] = _VariantSet(sub, stem, files)

    def _assign(self, path):
        table = read_assignments(path)
        owner = next((s for s in self.sets.values() if s.folder.resolve() == path.parent.resolve()),
                     None)
        if owner is None and len(self.sets) == 1:
            owner = next(iter(self.sets.values()))
        if owner is None:
            raise ProblemError("no variants folder to go with (put it beside its variants.json)"
                               if self.sets else "the problems folder holds no variants "
                               "(variants.json)", file=str(path), key="--assignments")
        for student, vid in table.items():
            if vid not in owner.files:
                raise ProblemError(f"the variant {vid!r} of {student!r} is not in "
                                   f"{owner.folder / 'variants.json'}", file=str(path))
        owner.assignments.update(table)

    def resolve(self, student, problem):
        """``(path, base stem, variant id, note)``; path None (and a message as
        note) when the row names no problem."""
        base, vid = problem, ""
        if problem in self.variant_of:
            base, vid = self.variant_of[problem]
        vs = self.sets.get(base)
        if vs is not None and student in vs.assignments:
            mine = vs.assignments[student]
            note = (f"checked against the assigned variant {mine} (the row names {vid})"
                    if vid and vid != mine else "")
            return vs.files[mine], base, mine, note
        if vid:
            return vs.files[vid], base, vid, ""
        if vs is not None and problem not in self.files:
            return None, base, "", (f"{student!r} has no variant of {problem} in the "
                                    "assignments")
        if problem in self.files:
            return self.files[problem], base, "", ""
        known = sorted(set(self.sets) | {s for s in self.files if s not in self.variant_of})
        return None, base, "", (f"no problem {problem!r} in {self.folder} (the problems are "
                                f"{', '.join(known) or 'none'})")


# --- checking -----------------------------------------------------------------------

class _Analyses:
    """What :func:`~symdyn.checker.ode.check_ode` takes as its ``reference``: each
    variable's :func:`~symdyn.derivation.analysis.analyze` (as ``check_ode`` calls
    it: that variable alone), derived when first asked for and kept; the ODE of
    another variable (an answer written for the wrong output) too."""

    def __init__(self, problem, names):
        self.problem, self.names, self._done = problem, names, {}
        self.outputs = self

    def __contains__(self, name):
        return name in self.names

    def output(self, name):
        if name not in self._done:
            try:
                self._done[name] = analyze(self.problem, outputs=[name]).output(name)
            except SymdynError as exc:
                self._done[name] = exc
        got = self._done[name]
        if isinstance(got, SymdynError):
            raise got
        return got


class Reference:
    """One problem file read once, each output derived (``check --ode``) and
    solved (``check --response``) at most once; the checker reuses them."""

    def __init__(self, path):
        self.path = str(path)
        self.error = None
        try:
            self.problem = load_problem(path)
            self.names = set(output_names(self.problem.elements))
        except SymdynError as exc:
            self.problem, self.error = None, exc
            return
        self._analyses, self._solutions = _Analyses(self.problem, self.names), {}

    @classmethod
    def of_problem(cls, problem):
        """The reference of a problem already read (the graders of ``symdyn export``)."""
        ref = cls.__new__(cls)
        ref.path, ref.error, ref.problem = str(problem.file), None, problem
        ref.names = set(output_names(problem.elements))
        ref._analyses, ref._solutions = _Analyses(problem, ref.names), {}
        return ref

    def warm(self, kind, output):
        """Derive (``kind`` "ode") or solve ("response") what the answers of
        that kind for ``output`` will reuse, now; an error is kept for the
        answer's check to report (never raised here). Other kinds, a
        nonlinear problem and an unknown output need nothing in advance."""
        if self.error is not None or self.problem.nonlinear or output not in self.names:
            return
        try:
            if kind == "ode":
                self._analyses.output(output)
            elif kind == "response":
                self._solved(output)
        except Exception:       # the answer's check reports it
            pass

    def _solved(self, output):
        if output not in self._solutions:
            try:
                self._solutions[output] = solve(self.problem, outputs=[output])
            except SymdynError as exc:
                self._solutions[output] = exc
        got = self._solutions[output]
        if isinstance(got, SymdynError):
            raise got
        return got

    def check(self, kind, output, text):
        """The checker's Verdict for one answer."""
        if kind in ("state_equations", "operating_point", "linearization") or (
                self.problem.nonlinear and kind == "ode"):
            from ..checker.equilibrium import check_linearization, check_operating_point
            from ..checker.nonlinear import check_nonlinear_ode, check_nonlinear_state_equations
            if kind == "ode":
                return check_nonlinear_ode(self.problem, output, text)
            if kind == "state_equations":
                if not self.problem.nonlinear:
                    from ..checker.stateeq import check_state_equations
                    return check_state_equations(self.problem, text)
                return check_nonlinear_state_equations(self.problem, text)
            if kind == "operating_point":
                return check_operating_point(self.problem, text)
            return check_linearization(self.problem, text)
        if kind == "frequency" and not self.problem.nonlinear:
            return check_frequency(self.problem, output, text)
        if self.problem.nonlinear:
            raise ProblemError("the response or frequency response of a nonlinear problem is not graded (its sheet "
                               "has the simulation, not a formula); hand in its ODE, state "
                               "equations, operating point or linearization",
                               file=self.problem.file)
        if kind == "ode":
            if output in self.names:
                self._analyses.output(output)       # its fault, if any, is the answer's
            return check_ode(self.problem, output, text, reference=self._analyses)
        return check_response(self.problem, output, text, reference=self._solved(output))


def check_answer(ref, a):
    """``(verdict, findings, message)`` of one :class:`Answer` to the problem of
    a :class:`Reference`."""
    kind = a.kind.strip().lower()
    if kind not in KINDS:
        return "unknown_kind", (), (f"the kind {a.kind!r} is none of "
                                    f"{', '.join(KINDS)}")
    if len(a.answer) > MAX_ANSWER:
        return "too_large", (), (f"the answer has {len(a.answer)} characters, more than "
                                 f"{MAX_ANSWER}")
    if ref.error is not None:
        return "not_checked", (), f"the problem file cannot be read: {ref.error}"
    if a.output not in ref.names and kind not in ("state_equations", "operating_point",
                                                  "linearization"):
        return "unknown_output", (), (f"{a.output!r} is no variable of the problem (its "
                                      f"outputs are {', '.join(ref.problem.outputs)})")
    if not a.answer.strip():
        return "unreadable", (), "the answer is empty"
    try:
        v = ref.check(kind, a.output, a.answer)
    except ExpressionError as exc:
        return "unreadable", (), str(exc)
    except SymdynError as exc:
        return "not_checked", (), str(exc)
    except MemoryError:             # past the answer's bound (course/bounded.py says so)
        raise
    except Exception as exc:        # a fault of the checker on one answer: the batch goes on
        return "not_checked", (), f"internal error ({type(exc).__name__}: {exc})"
    if v.correct:
        return "right", (), "" if v.scale is None else f"(your ODE is the right one times " \
                                                       f"{v.scale})"
    return "wrong", v.findings, " ".join(f.message for f in v.findings)


def _grade_group(args):
    """Grade the answers to one problem file: ``[(index, verdict, findings, message)]``;
    each answer within its own time and memory (:mod:`~symdyn.course.bounded`).
    An answer the same as one already checked (kind, output and text, character
    for character) gets that one's verdict without a second check: a class hands
    in the same few answers many times."""
    path, items, (seconds, memory) = args
    ref = Reference(path)
    _derive(ref, items)
    out, seen = [], {}
    with Bounded(functools.partial(check_answer, ref), seconds, memory) as bounded:
        for i, a in items:
            key = (a.kind.strip().lower(), a.output, a.answer)
            if key not in seen:
                status, got = bounded(a)
                seen[key] = got if status == "ok" else _past_bound(status, bounded)
            out.append((i, *seen[key]))
    return out


def _derive(ref, items):
    """Derive and solve in the grader what the answers to ``ref`` will reuse
    (the problem's own work, within the problem's budgets), so that no
    answer's bound pays for it and a fresh checking child inherits it."""
    for kind, output in sorted({(a.kind.strip().lower(), a.output) for _, a in items}):
        ref.warm(kind, output)


def _past_bound(status, bounded):
    """``(verdict, findings, message)`` of an answer whose check passed a bound."""
    if status == "time":
        kind, why = TIME_BOUND, (f"checking this answer took longer than {bounded.seconds:g} s "
                                 "(the time bound per answer) and was stopped")
    else:
        kind, why = MEMORY_BOUND, (f"checking this answer needed more than "
                                   f"{bounded.memory / 2**20:,.0f} MB (the memory bound per "
                                   "answer) and was stopped")
    return "unreadable", (Finding(kind, why),), why


def _run_groups(groups, jobs):
    if jobs <= 1 or len(groups) <= 1:
        return [r for g in groups for r in _grade_group(g)]
    pool = worker_pool(jobs)
    try:
        out = [r for rs in pool.map(functools.partial(worker_task, _grade_group), groups)
               for r in rs]
    except BaseException:
        stop_pool(pool)
        raise
    pool.shutdown()
    return out


def grade_rows(answers, folder, *, rubric=None, jobs=1, bounds=(None, None)):
    """A :class:`Grade` per answer, in order; ``folder`` a :class:`ProblemFolder`;
    ``bounds``: (seconds, bytes) one answer's check may take (None: the defaults
    of :mod:`~symdyn.course.bounded`)."""
    rubric = rubric or Rubric()
    grades, groups = [None] * len(answers), {}
    for i, a in enumerate(answers):
        path, base, vid, note = folder.resolve(a.student, a.problem)
        if path is None:
            grades[i] = Grade("unknown_problem", message=note, problem=base)
            continue
        try:
            shown = str(Path(path).relative_to(folder.folder))
        except ValueError:
            shown = str(path)
        grades[i] = Grade("", problem=base, variant=vid, problem_file=shown, message=note)
        groups.setdefault(str(path), []).append((i, a))
    work = [(path, items, tuple(bounds)) for path, items in groups.items()]
    for i, verdict, findings, message in _run_groups(work, job_count(jobs, len(work))):
        g = grades[i]
        g.verdict, g.findings = verdict, tuple(findings)
        g.message = " ".join(m for m in (message, g.message) if m)
    for g in grades:
        g.score = rubric.score(g.verdict, [f.kind for f in g.findings])
    return grades


def grade_class(answers_path, problems, outdir, *, assignments=None, rubric=None, jobs=1,
                bounds=(None, None)):
    """Grade an answers file into ``outdir`` (grades.csv, students.csv,
    report.md, report.html, report.json); returns a short summary dict. Nothing is
    written when a file given cannot be read."""
    outdir = Path(outdir)
    check_folder(outdir)
    names = ("grades.csv", "students.csv", "report.md", "report.html", "report.json")
    inputs = [answers_path, *(assignments or ())] + ([rubric] if rubric else [])
    for n in names:
        check_output(outdir / n, inputs=inputs)
    rub = read_rubric(rubric) if rubric else Rubric()
    answers = read_answers(answers_path)
    folder = ProblemFolder(problems, assignments)
    grades = grade_rows(answers, folder, rubric=rub, jobs=jobs, bounds=bounds)
    files = {outdir / "grades.csv": grades_csv(answers, grades),
             outdir / "students.csv": students_csv(answers, grades, rub),
             outdir / "report.md": report_md(answers, grades, rub),
             outdir / "report.html": report_html(report_md(answers, grades, rub)),
             outdir / "report.json": report_json(answers, grades, rub)}
    write_files(files, inputs=inputs)
    counts = {}
    for g in grades:
        counts[g.verdict] = counts.get(g.verdict, 0) + 1
    return {"answers": len(grades), "verdicts": counts}
