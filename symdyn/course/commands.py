"""The command line of a course: ``symdyn variants`` and ``symdyn grade``
(their parsers and handlers, read by :mod:`symdyn.cli`; README: Running a
course). Nothing heavy is imported until a command runs."""

from __future__ import annotations

import argparse
import sys

from ..presentation.writers.commands import FORMATS
from ..terminal import printable

__all__ = ["course_parsers", "run_variants", "run_grade", "run_export", "EXPORT_PLATFORMS"]

#: symdyn.course.export.platforms.PLATFORMS's keys (not imported here: the command line
#: loads the export only when it runs)
EXPORT_PLATFORMS = ("prairielearn", "gradescope", "moodle", "qti")


def course_parsers(sub):
    """``symdyn variants`` and ``symdyn grade`` (README: Running a course)."""
    v = sub.add_parser("variants", help="draw per-student variants of a problem, each with its "
                       "problem file, worked solution and student sheet")
    v.add_argument("problem", help="the problem file (TOML) with a [variants] table")
    v.add_argument("--count", type=int, required=True, help="how many variants")
    v.add_argument("--seed", type=int, required=True, help="the seed (an integer): the same "
                   "seed gives the same variants")
    v.add_argument("-o", "--output", required=True, help="the output folder")
    v.add_argument("--roster", help="a CSV with a student column: writes assignments.csv")
    v.add_argument("--formats", default="md",
                   help="comma-separated formats of the sheets (md, tex, pdf, json, html; md always)")
    v.add_argument("--audience", choices=("key", "student"), default=None,
                   help="write only the worked solutions (key) or only the student sheets "
                   "(student); default: both")
    v.add_argument("--templates", help="a folder of templates that override the shipped ones")
    v.add_argument("--jobs", type=int, default=None,
                   help="parallel processes (default: the processors here, as for build)")
    v.add_argument("-q", "--quiet", action="store_true", help="no summary on stderr")
    v.add_argument("--debug", action="store_true", dest="debug_here", help=argparse.SUPPRESS)
    g = sub.add_parser("grade", help="grade a class's answers (ANSWERS.csv) against their "
                       "variants")
    g.add_argument("answers", help="a CSV with columns student,problem,output,kind,answer")
    g.add_argument("--problems", required=True, help="the folder of the problem files (or of "
                   "symdyn variants' output folders)")
    g.add_argument("--assignments", action="append", default=None,
                   help="an assignments.csv (default: each variants folder's own); may be "
                   "given once per variants folder")
    g.add_argument("--rubric", help="a TOML file of points and deductions per finding kind")
    g.add_argument("--jobs", type=int, default=1, help="parallel processes")
    g.add_argument("--answer-seconds", type=float, default=None, metavar="S",
                   help="seconds one answer's check may take (default 20)")
    g.add_argument("--answer-memory", type=int, default=None, metavar="MB",
                   help="megabytes one answer's check may add (default 1024)")
    g.add_argument("-o", "--output", required=True, help="the output folder")
    g.add_argument("-q", "--quiet", action="store_true", help="no summary on stderr")
    g.add_argument("--debug", action="store_true", dest="debug_here", help=argparse.SUPPRESS)
    _export_parser(sub)


def _export_parser(sub):
    """``symdyn export`` (docs/export.md)."""
    e = sub.add_parser("export", help="export problems, their variants, keys and checker to a "
                       "course platform (PrairieLearn, Gradescope, Moodle, Canvas QTI)")
    e.add_argument("problems", help="a problem folder (or one problem file)")
    e.add_argument("--to", required=True, choices=EXPORT_PLATFORMS, help="the platform")
    e.add_argument("--count", type=int, required=True, help="how many variants of each "
                   "problem with a [variants] table")
    e.add_argument("--seed", type=int, required=True, help="the seed (an integer): the same "
                   "seed gives the same variants as symdyn variants")
    e.add_argument("-o", "--output", required=True, help="the output folder (new, empty, or "
                   "an earlier export, which is replaced)")
    e.add_argument("--roster", help="a CSV with a student column: the assignments "
                   "(gradescope: inside the autograder; others: assignments.csv)")
    e.add_argument("--rubric", help="a TOML file of points and deductions per finding kind "
                   "(prairielearn, gradescope; default: partial credit, docs/export.md)")
    e.add_argument("--jobs", type=int, default=1, help="parallel processes")
    e.add_argument("-q", "--quiet", action="store_true", help="no summary on stderr")
    e.add_argument("--debug", action="store_true", dest="debug_here", help=argparse.SUPPRESS)


def _formats(text, always=()):
    formats = list(dict.fromkeys([*always, *[f.strip() for f in text.split(",") if f.strip()]]))
    bad = [f for f in formats if f not in FORMATS]
    return formats, (f"unknown format {bad[0]!r}" if bad else None)


def run_variants(args):
    from .variants import make_variants

    formats, bad = _formats(args.formats, always=("md",))
    if bad or (args.jobs is not None and args.jobs < 1):
        print(f"symdyn: error: {bad or '--jobs must be at least 1'}", file=sys.stderr)
        return 2
    written = make_variants(args.problem, args.output, count=args.count, seed=args.seed,
                            formats=formats, templates=args.templates, roster=args.roster,
                            jobs=args.jobs, audience=args.audience, warn=lambda m: print(f"symdyn: warning: "
                                                                 f"{printable(m)}",
                                                                 file=sys.stderr))
    if not args.quiet:
        print(f"symdyn: wrote {args.count} variants ({len(written)} files) to "
              f"{printable(str(args.output))}", file=sys.stderr)
    return 0


def run_grade(args):
    from .grade import grade_class

    bad = ("--jobs must be at least 1" if args.jobs < 1 else
           "--answer-seconds must be positive" if args.answer_seconds is not None
           and not 0 < args.answer_seconds < float("inf") else
           "--answer-memory must be at least 1 (MB)" if args.answer_memory is not None
           and args.answer_memory < 1 else None)
    if bad:
        print(f"symdyn: error: {bad}", file=sys.stderr)
        return 2
    memory = None if args.answer_memory is None else args.answer_memory << 20
    summary = grade_class(args.answers, args.problems, args.output,
                          assignments=args.assignments, rubric=args.rubric, jobs=args.jobs,
                          bounds=(args.answer_seconds, memory))
    if not args.quiet:
        counts = ", ".join(f"{n} {v}" for v, n in summary["verdicts"].items())
        print(f"symdyn: graded {summary['answers']} answers ({counts}); wrote "
              f"{printable(str(args.output))}/grades.csv, students.csv, report.md, "
              "report.html and report.json", file=sys.stderr)
    return 0


def run_export(args):
    from .export.platforms import export_course

    if args.jobs < 1:
        print("symdyn: error: --jobs must be at least 1", file=sys.stderr)
        return 2
    written = export_course(args.problems, args.to, args.output, count=args.count,
                            seed=args.seed, roster=args.roster, rubric=args.rubric,
                            jobs=args.jobs, warn=lambda m: print(f"symdyn: warning: "
                                                                 f"{printable(m)}",
                                                                 file=sys.stderr))
    if not args.quiet:
        print(f"symdyn: exported to {args.to}: {len(written)} files in "
              f"{printable(str(args.output))}", file=sys.stderr)
    return 0
