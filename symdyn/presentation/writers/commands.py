"""What the command line reads before anything heavy is imported: the names
of what a sheet can be written as and for whom, and the commands that write
a problem's figure or the schema without solving anything: ``symdyn draw``
(the drawing of the system, SVG or TikZ) and ``symdyn schema`` (the JSON
Schema of problem files).

Reads the parsed arguments; writes the file (atomically) or stdout, and
returns the exit code, as the rest of the command line (``symdyn/cli.py``)."""

from __future__ import annotations

import argparse
import json
import sys

from ...terminal import printable
from .files import check_output, write_atomic

__all__ = ["FORMATS", "AUDIENCES", "draw_parser", "run_draw", "run_schema"]

#: The output formats of a sheet.
FORMATS = ("md", "tex", "pdf", "json", "html")
#: Who a sheet is for: ``key`` (the worked solution) or ``student`` (the
#: problem alone: :mod:`symdyn.presentation.sheet.student`).
AUDIENCES = ("key", "student")


def draw_parser(sub):
    """``symdyn draw`` (README: Drawing the system)."""
    dr = sub.add_parser("draw", help="draw the physical system of a problem (SVG)")
    dr.add_argument("problem", help="the problem file (TOML)")
    dr.add_argument("-o", "--output", help="the SVG file (default: stdout)")
    dr.add_argument("--values", action="store_true",
                    help="show the parameters' values on the figure (k = 50 N/m)")
    dr.add_argument("--format", choices=("svg", "tikz"), default=None,
                    help="svg (the default) or tikz (a tikzpicture for LaTeX; default for -o "
                         "*.tex)")
    dr.add_argument("-q", "--quiet", action="store_true", help="no line on stderr")
    dr.add_argument("--debug", action="store_true", dest="debug_here", help=argparse.SUPPRESS)


def run_draw(args):
    from ...model.problem import load_problem
    from ..schematics.drawing import schematic_svg, schematic_tikz

    fmt = args.format or ("tikz" if args.output and args.output.lower().endswith(".tex")
                          else "svg")
    if args.output is not None:
        check_output(args.output, inputs=[args.problem])
    problem = load_problem(args.problem)
    for w in problem.warnings:        # they stop nothing
        print(f"symdyn: warning: {printable(w)}", file=sys.stderr)
    text = (schematic_tikz if fmt == "tikz" else schematic_svg)(problem, values=args.values)
    if args.output is None:
        sys.stdout.write(text)
        sys.stdout.flush()
        return 0
    write_atomic(args.output, text, inputs=[args.problem])
    if not args.quiet:
        print(f"symdyn: wrote {printable(str(args.output))}", file=sys.stderr)
    return 0


def run_schema(args):
    from .problem_schema import problem_schema
    print(json.dumps(problem_schema(), indent=2))
    return 0
