"""The ``symdyn`` command line (DESIGN §3).

``symdyn solve PROBLEM.toml [--format md|tex|pdf|json] [-o PATH]``,
``symdyn check PROBLEM.toml --output VAR --ode "..."`` and
``symdyn build DIR -o OUTDIR``.

Exit codes: 0 success; 1 a problem in the input or a file that cannot be
read or written (for ``check``: the ODE is wrong); 2 a usage error (for
``check``: the input cannot be read); 130 on SIGINT, 143 on SIGTERM (128 +
the signal). Bad input gets a one-line message on stderr and no traceback
(``--debug`` shows it); no partial output file is ever left behind, even
when interrupted (:mod:`symdyn.interrupt`).
"""

from __future__ import annotations

import argparse
import gc
import os
import sys
import traceback
from pathlib import Path

from .errors import SymdynError
from .interrupt import Terminated, handle_signals
from .presentation.render import FORMATS
from .presentation.files import check_output, write_atomic, write_files

#: symdyn.solution.solve.METHODS (not imported here: the command line loads sympy only when
#: it solves)
METHODS = ("textbook", "dsolve")

__all__ = ["main", "run", "write_atomic"]      # write_atomic: kept for callers of symdyn.cli


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        self.print_usage(sys.stderr)
        print(f"symdyn: error: {message}", file=sys.stderr)
        sys.exit(2)


_METHOD_HELP = ("the route to each response: textbook (undetermined coefficients, the default) "
                "or dsolve (sympy's dsolve, checked against the textbook route, which it "
                "falls back to with a message where dsolve fails or takes too long)")


def _note(message):
    print(f"symdyn: note: {_printable(message)}", file=sys.stderr)


def _version():
    from . import __version__
    return __version__


def _parser():
    p = _Parser(prog="symdyn", description=f"symdyn {_version()}: worked solutions for system "
                "dynamics problems described as linear graphs.")
    p.add_argument("--debug", action="store_true", help="show tracebacks")
    p.add_argument("--version", action="version", version=f"symdyn {_version()}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    s = sub.add_parser("solve", help="write the worked solution of one problem")
    s.add_argument("problem", help="the problem file (TOML)")
    s.add_argument("--format", choices=FORMATS, default=None,
                   help="output format (default: from -o's suffix, else md)")
    s.add_argument("-o", "--output", help="the output file (default: stdout; pdf needs -o)")
    s.add_argument("--templates", help="a folder of templates that override the shipped ones")
    s.add_argument("--method", choices=METHODS, default="textbook", help=_METHOD_HELP)
    s.add_argument("-q", "--quiet", action="store_true",
                   help="no line on stderr saying what was written")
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
    b.add_argument("--jobs", type=int, default=None,
                   help="parallel processes (default: the processors here)")
    b.add_argument("--force", action="store_true",
                   help="rebuild every problem, even one unchanged since its outputs were written")
    b.add_argument("--formats", default="md,tex,pdf",
                   help="comma-separated formats (md, tex, pdf, json)")
    b.add_argument("--templates", help="a folder of templates that override the shipped ones")
    b.add_argument("--title", default=None, help="the answer key's title")
    b.add_argument("--method", choices=METHODS, default="textbook", help=_METHOD_HELP)
    b.add_argument("-q", "--quiet", action="store_true",
                   help="no progress and no summary on stderr")
    b.add_argument("--list", action="store_true",
                   help="print the path of every file written on stdout")
    b.add_argument("--debug", action="store_true", dest="debug_here", help=argparse.SUPPRESS)
    sub.add_parser("schema", help="print the JSON Schema of problem files (for editors)")
    return p


def _schema(args):
    import json
    from .model.schema import problem_schema
    print(json.dumps(problem_schema(), indent=2))
    return 0


def _fmt(args):
    if args.format:
        return args.format
    if args.output:
        suffix = Path(args.output).suffix.lower().lstrip(".")
        if suffix in FORMATS:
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
    if args.output is not None:
        check_output(args.output, inputs=[args.problem])   # before any work
    problem = load_problem(args.problem)
    _warn(problem)
    sol = solve(problem, method=args.method)
    for res in sol.outputs.values():
        if res.dsolve is not None and res.dsolve.status != "agreed":
            _note(res.dsolve.message)
    files = render_solution(sol, fmt, output=args.output, templates=args.templates)
    if args.output is None:
        sys.stdout.write(files[None])
        sys.stdout.flush()
        return 0
    write_files(files, inputs=[args.problem])
    if not args.quiet:
        main_file = str(args.output)
        figures = [str(k) for k in files if k is not None and str(k) != main_file]
        print(f"symdyn: wrote {_printable(main_file)}"
              + (f" and its figures {', '.join(_printable(f) for f in figures)}" if figures else ""),
              file=sys.stderr)
    return 0


def _warn(problem):
    """The problem's warnings on stderr (they stop nothing)."""
    for w in problem.warnings:
        print(f"symdyn: warning: {_printable(w)}", file=sys.stderr)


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
    from .presentation.build import MAX_JOBS, build_answer_key, job_count
    from .presentation.buildcache import CACHE_NAME

    formats = [f.strip() for f in args.formats.split(",") if f.strip()]
    bad = [f for f in formats if f not in FORMATS]
    if bad:
        print(f"symdyn: error: unknown format {bad[0]!r}", file=sys.stderr)
        return 2
    if args.jobs is not None and args.jobs < 1:
        print("symdyn: error: --jobs must be at least 1", file=sys.stderr)
        return 2
    jobs = job_count(args.jobs)
    if args.jobs is not None and jobs < args.jobs:
        print(f"symdyn: --jobs {args.jobs} capped to {jobs} (the processors here, at most "
              f"{MAX_JOBS})", file=sys.stderr)
    tty = sys.stderr.isatty()

    def progress(done, total, stem):
        if args.quiet:
            return
        line = f"symdyn: [{done}/{total}] {_printable(stem)}"
        if tty:
            sys.stderr.write("\r\x1b[K" + line + ("\n" if done == total else ""))
        else:
            sys.stderr.write(line + "\n")
        sys.stderr.flush()

    written = build_answer_key(args.folder, args.output, formats=formats, jobs=jobs,
                               templates=args.templates, title=args.title,
                               method=args.method, warn=_note, progress=progress,
                               force=args.force)
    if args.list:
        for path in written:
            print(path)
    if not args.quiet:
        names = [Path(p) for p in written if Path(p).name != CACHE_NAME]
        sheets = len({p.stem for p in names if p.suffix in (".md", ".tex", ".pdf", ".json")
                      and p.stem != "answer-key"})
        what = ["the answer key"] if any(p.stem == "answer-key" for p in names) else []
        what.append(f"{sheets} sheets and their figures")
        skipped = getattr(written, "skipped", 0)
        if skipped:
            what.append(f"{skipped} unchanged problems not rebuilt (--force rebuilds them)")
        if not names:
            print(f"symdyn: nothing to rebuild in {_printable(str(args.output))} ({skipped} "
                  "problems unchanged since their outputs were written; --force rebuilds "
                  "them)", file=sys.stderr)
        else:
            print(f"symdyn: wrote {len(written)} files to {_printable(str(args.output))} "
                  f"({', '.join(what)})", file=sys.stderr)
    return 0


def _printable(text):
    """A message with no control characters but newlines (a name read from a
    file cannot move the cursor or clear the terminal)."""
    return "".join(c if c == "\n" or c.isprintable() else f"\\x{ord(c):02x}" for c in text)


def _run(args):
    if args.command == "solve":
        return _solve(args)
    if args.command == "check":
        return _check(args)
    if args.command == "schema":
        return _schema(args)
    return _build(args)


def main(argv=None):
    """Run the command line; returns the exit code."""
    args = _parser().parse_args(argv)
    debug = args.debug or getattr(args, "debug_here", False)
    failed = 2 if args.command == "check" else 1
    # The objects of the modules imported so far (sympy's above all) are
    # moved out of the collector's sight: rescanning them at every
    # collection cost 10-20 % of a large problem (benchmarks/gc_modes.py);
    # what a run allocates is still collected.
    gc.freeze()
    try:
        with handle_signals():
            return _run(args)
    except SymdynError as exc:
        if debug:
            traceback.print_exc()
        print(f"symdyn: {_printable(str(exc))}", file=sys.stderr)
        return failed
    except KeyboardInterrupt:
        print("symdyn: interrupted", file=sys.stderr)
        return 130
    except Terminated as exc:
        print("symdyn: terminated", file=sys.stderr)
        return 128 + exc.signum
    except BrokenPipeError:              # stdout closed early (| head): nothing to say
        try:
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        except (OSError, ValueError):
            pass
        return failed
    except OSError as exc:               # the environment, not the input: say what and where
        if debug:
            traceback.print_exc()
        where = exc.filename or "a file"
        print(f"symdyn: {_printable(str(where))}: {exc.strerror or exc}", file=sys.stderr)
        return failed
    except Exception as exc:             # a bug, not bad input: say so briefly
        if debug:
            traceback.print_exc()
        print(f"symdyn: internal error ({type(exc).__name__}: {_printable(str(exc))}); please "
              "report it with the problem file (--debug shows the traceback)", file=sys.stderr)
        return failed
    finally:
        gc.unfreeze()


def run():
    """The console entry point: :func:`main`, then the process's exit. After
    an interrupt the process ends at once (its cleanup is done): the
    interpreter's own shutdown, joining the pool's threads, must not be
    interrupted by a second signal and print a traceback."""
    code = main()
    if code in (129, 130, 143):
        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except (OSError, ValueError):
                pass
        os._exit(code)
    return code


if __name__ == "__main__":  # pragma: no cover
    sys.exit(run())
