"""The ``symdyn`` command line (DESIGN §3).

``symdyn solve PROBLEM.toml [--format md|tex|pdf|json] [-o PATH]``,
``symdyn check PROBLEM.toml --output VAR --ode "..."`` and
``symdyn build DIR -o OUTDIR``.

Exit codes: 0 success; 1 a problem in the input (for ``check``: the ODE is
wrong); 2 a usage error (for ``check``: the input cannot be read).
Bad input gets a one-line message on stderr and no traceback
(``--debug`` shows it); no partial output file is ever left behind.
"""

from __future__ import annotations

import argparse
import gc
import sys
import traceback
from pathlib import Path

from .errors import SymdynError
from .presentation.files import write_atomic

__all__ = ["main", "write_atomic"]


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        self.print_usage(sys.stderr)
        print(f"symdyn: error: {message}", file=sys.stderr)
        sys.exit(2)


def _parser():
    p = _Parser(prog="symdyn", description="Worked solutions for system dynamics "
                "problems described as linear graphs.")
    p.add_argument("--debug", action="store_true", help="show tracebacks")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    s = sub.add_parser("solve", help="write the worked solution of one problem")
    s.add_argument("problem", help="the problem file (TOML)")
    s.add_argument("--format", choices=("md", "tex", "pdf", "json"), default=None,
                   help="output format (default: from -o's suffix, else md)")
    s.add_argument("-o", "--output", help="the output file (default: stdout; pdf needs -o)")
    s.add_argument("--templates", help="a folder of templates that override the shipped ones")
    s.add_argument("--debug", action="store_true", dest="debug_here", help=argparse.SUPPRESS)
    c = sub.add_parser("check", help="check a hand-derived ODE or response")
    c.add_argument("problem")
    c.add_argument("--output", required=True, help="the output variable, e.g. v_M")
    g = c.add_mutually_exclusive_group(required=True)
    g.add_argument("--ode", help="the hand-derived ODE, e.g. \"5*v_M' + 2*v_M = F\"")
    g.add_argument("--response", help="the hand-solved response y(t) for t > 0")
    c.add_argument("--format", choices=("text", "json"), default="text")
    c.add_argument("--debug", action="store_true", dest="debug_here", help=argparse.SUPPRESS)
    b = sub.add_parser("build", help="solve every problem in a folder into an answer key")
    b.add_argument("folder")
    b.add_argument("-o", "--output", required=True, help="the output folder")
    b.add_argument("--jobs", type=int, default=1, help="parallel processes")
    b.add_argument("--formats", default="md,tex,pdf",
                   help="comma-separated formats (md, tex, pdf, json)")
    b.add_argument("--templates", help="a folder of templates that override the shipped ones")
    b.add_argument("--title", default=None, help="the answer key's title")
    b.add_argument("--debug", action="store_true", dest="debug_here", help=argparse.SUPPRESS)
    return p


def _fmt(args):
    if args.format:
        return args.format
    if args.output:
        suffix = Path(args.output).suffix.lower().lstrip(".")
        if suffix in ("md", "tex", "pdf", "json"):
            return suffix
    return "md"


def _solve(args):
    from .model.problem import load_problem
    from .presentation.render import render_solution
    from .solution.solve import solve

    fmt = _fmt(args)
    if fmt == "pdf" and not args.output:
        print("symdyn: error: --format pdf needs -o PATH", file=sys.stderr)
        return 2
    problem = load_problem(args.problem)
    sol = solve(problem)
    files = render_solution(sol, fmt, output=args.output, templates=args.templates)
    if args.output is None:
        sys.stdout.write(files[None])
        return 0
    for path, data in files.items():
        write_atomic(path, data)
    return 0


def _check(args):
    from .checker.ode import check_ode, check_response
    from .model.problem import load_problem

    problem = load_problem(args.problem)
    if args.ode is not None:
        verdict = check_ode(problem, args.output, args.ode)
    else:
        verdict = check_response(problem, args.output, args.response)
    if args.format == "json":
        import json
        print(json.dumps(verdict.as_dict(), indent=2))
    else:
        print(verdict.text())
    return 0 if verdict.correct else 1


def _build(args):
    from .presentation.build import build_answer_key

    formats = [f.strip() for f in args.formats.split(",") if f.strip()]
    bad = [f for f in formats if f not in ("md", "tex", "pdf", "json")]
    if bad:
        print(f"symdyn: error: unknown format {bad[0]!r}", file=sys.stderr)
        return 2
    written = build_answer_key(args.folder, args.output, formats=formats, jobs=args.jobs,
                               templates=args.templates, title=args.title)
    for path in written:
        print(path)
    return 0


def main(argv=None):
    """Run the command line; returns the exit code."""
    args = _parser().parse_args(argv)
    debug = args.debug or getattr(args, "debug_here", False)
    # A command is a short process that builds large polynomials: the cyclic
    # garbage collector would rescan them again and again (about a tenth of
    # the time of a large problem) for little memory (peak +1% measured on
    # the 8-mass chain; `build` collects every few problems).
    collecting = gc.isenabled()
    gc.disable()
    try:
        if args.command == "solve":
            return _solve(args)
        if args.command == "check":
            return _check(args)
        return _build(args)
    except SymdynError as exc:
        if debug:
            traceback.print_exc()
        print(f"symdyn: {exc}", file=sys.stderr)
        if args.command == "check":
            return 2
        return 1
    except KeyboardInterrupt:
        print("symdyn: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:             # a bug, not bad input: say so briefly
        if debug:
            traceback.print_exc()
        print(f"symdyn: internal error ({type(exc).__name__}: {exc}); please report it "
              "with the problem file (--debug shows the traceback)", file=sys.stderr)
        return 2 if args.command == "check" else 1
    finally:
        if collecting:
            gc.enable()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
