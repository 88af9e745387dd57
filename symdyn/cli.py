"""The ``symdyn`` command line (DESIGN §3).

``symdyn solve PROBLEM.toml [--format md|tex|pdf|json|html] [-o PATH]``,
``symdyn check PROBLEM.toml [--output VAR] (--ode | --response | --transfer-function | --frequency |
--initial | --state-equations | --order | --states | --operating-point | --linearization |
--energy)
"..." [--hint]`` and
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
from pathlib import Path

from .errors import SymdynError
from .lazyimport import lazy
from .terminal import printable
from .course.commands import course_parsers, run_export, run_grade, run_variants
from .interrupt import Terminated, handle_signals
from .presentation.writers.commands import AUDIENCES, FORMATS, draw_parser, run_draw, run_schema
from .presentation.writers.files import check_output, write_atomic, write_files

#: symdyn.solution.solve.METHODS (not imported here: the command line loads sympy only when
#: it solves)
METHODS = ("textbook", "dsolve", "impedance", "energy")
#: for --debug only (imported on first use: a run without it does not pay for it)
traceback = lazy("traceback")

__all__ = ["main", "run", "write_atomic"]      # write_atomic: kept for callers of symdyn.cli


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        self.print_usage(sys.stderr)
        print(f"symdyn: error: {message}", file=sys.stderr)
        sys.exit(2)


_AUDIENCE_HELP = ("key (the worked solution, the default) or student (the problem alone: "
                  "title, statement, given values, what to find; no derivation, no answers)")
_NO_CHECKS_HELP = "leave the lines of the solution's checks out of the key (md, tex, pdf)"


def _sheet_options(p):
    """--audience and --no-checks (solve and build)."""
    p.add_argument("--audience", choices=AUDIENCES, default="key", help=_AUDIENCE_HELP)
    p.add_argument("--no-checks", action="store_false", dest="checks", help=_NO_CHECKS_HELP)


_METHOD_HELP = ("the route to each response (default: the problem's [solve] method, else "
                "textbook): textbook (undetermined coefficients) "
                "or dsolve (sympy's dsolve, checked against the textbook route, which it "
                "falls back to with a message where dsolve fails or takes too long); "
                "impedance: the input-output equations by impedances by inspection (node "
                "equations, Cramer's rule), checked against the linear graph's; energy: the "
                "equations of motion by Lagrange's equations and each ODE from them, checked "
                "against the linear graph's")
_REDUCE_HELP = ("reduce like elements in series and in parallel to equivalent elements first "
                "(as [solve] reduce = true), then derive the smaller system")
_NO_REDUCE_HELP = "derive the whole system even where the problem says [solve] reduce = true"


def _note(message):
    print(f"symdyn: note: {printable(message)}", file=sys.stderr)


def _version():
    from .version import __version__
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
    s.add_argument("--method", choices=METHODS, default=None, help=_METHOD_HELP)
    s.add_argument("--reduce", action="store_true", default=None, help=_REDUCE_HELP)
    s.add_argument("--no-reduce", action="store_false", dest="reduce", help=_NO_REDUCE_HELP)
    _sheet_options(s)
    s.add_argument("-q", "--quiet", action="store_true",
                   help="no line on stderr saying what was written")
    s.add_argument("--debug", action="store_true", dest="debug_here", help=argparse.SUPPRESS)
    c = sub.add_parser("check", help="check a hand-derived step: ODE, response, transfer "
                       "function, initial values, state equations, order or states; an "
                       "operating point or a linearization")
    c.add_argument("problem")
    c.add_argument("--output", help="the output variable, e.g. v_M (not needed for --order, "
                   "--states, --state-equations, --operating-point, --linearization)")
    g = c.add_mutually_exclusive_group(required=True)
    g.add_argument("--ode", help="the hand-derived ODE, e.g. \"5*v_M' + 2*v_M = F\" or, in the "
                   "Laplace domain, \"(M*s + b)*V(s) = F(s)\"")
    g.add_argument("--response", help="the hand-solved response y(t) for t > 0")
    g.add_argument("--transfer-function", dest="transfer_function",
                   help="the transfer function, e.g. \"X(s)/F(s) = 1/(M*s^2 + b*s + k)\"")
    g.add_argument("--frequency", help="the frequency response: the magnitude "
                   "\"|G(jw)| = 1/sqrt((k - M*w^2)^2 + (b*w)^2)\", the corners \"corners: 2, 10\", "
                   "the resonance \"w_r = 3.1\", the bandwidth \"w_B = 5\" or the DC gain "
                   "\"G(0) = 0.5\"")
    g.add_argument("--initial", help="values at 0+, e.g. \"v_M(0+) = 0, v_M'(0+) = F/M\"")
    g.add_argument("--state-equations", dest="state_equations",
                   help="state equations separated by ';' or new lines, e.g. "
                   "\"v_M' = (F - b*v_M - F_K)/M; F_K' = K*v_M\", or @FILE to read them "
                   "from a file")
    g.add_argument("--energy", help="the energies of the energy method, e.g. \"T = 1/2*M*v_M^2; "
                   "V = 1/2*k*x_1^2; D = 1/2*b*x_1'^2\" (any of T, V, D; in the element "
                   "variables or the node coordinates x_1, x_2 and their rates x_1')")
    g.add_argument("--order", help="the order of the system (a whole number)")
    g.add_argument("--states", help="the state variables, e.g. \"v_M, F_K\"")
    g.add_argument("--operating-point", dest="operating_point",
                   help="an equilibrium at the operating inputs, each state's value and "
                   "optionally its stability, e.g. \"x_K = 0.4735, v_M = 0, marginal\"")
    g.add_argument("--linearization", help="the linearization about the operating point: "
                   "\"A = [[0, -4.67], [1, 0]]; B = [[1], [0]]\" (rows and columns in the "
                   "model's state order, or give it: \"x = [x_K, v_M]; A = ...\"; \"at "
                   "theta_K = pi; A = ...\" for another equilibrium), or the incremental state "
                   "equations \"dx_K' = dv_M; dv_M' = -4.67*dx_K + dF\", or @FILE")
    c.add_argument("--input", help="the input of --transfer-function or --frequency "
                   "(default: the one it names, else the problem's only source; --frequency: "
                   "the sinusoidal one, else the first)")
    c.add_argument("--hint", action="store_true", help="say only which part is wrong, not "
                   "the right form (for homework)")
    c.add_argument("--format", choices=("text", "json"), default="text")
    c.add_argument("--debug", action="store_true", dest="debug_here", help=argparse.SUPPRESS)
    b = sub.add_parser("build", help="solve every problem in a folder into an answer key")
    b.add_argument("folder")
    b.add_argument("-o", "--output", required=True, help="the output folder")
    b.add_argument("--jobs", type=int, default=None,
                   help="parallel processes (default: the processors here)")
    b.add_argument("--force", action="store_true",
                   help="rebuild every problem, even one unchanged since its outputs were written")
    b.add_argument("--formats", default="md,tex,pdf,html",
                   help="comma-separated formats (md, tex, pdf, json, html)")
    b.add_argument("--templates", help="a folder of templates that override the shipped ones")
    b.add_argument("--title", default=None, help="the answer key's title")
    b.add_argument("--method", choices=METHODS, default=None, help=_METHOD_HELP)
    b.add_argument("--reduce", action="store_true", default=None, help=_REDUCE_HELP)
    b.add_argument("--no-reduce", action="store_false", dest="reduce", help=_NO_REDUCE_HELP)
    _sheet_options(b)
    b.add_argument("-q", "--quiet", action="store_true",
                   help="no progress and no summary on stderr")
    b.add_argument("--list", action="store_true",
                   help="print the path of every file written on stdout")
    b.add_argument("--debug", action="store_true", dest="debug_here", help=argparse.SUPPRESS)
    sub.add_parser("schema", help="print the JSON Schema of problem files (for editors)")
    course_parsers(sub)
    draw_parser(sub)
    return p


def _fmt(args):
    if args.format:
        return args.format
    if args.output:
        suffix = Path(args.output).suffix.lower().lstrip(".")
        if suffix in FORMATS:
            return suffix
    return "md"


def _load(path):
    """The problem file read, refused before sympy is imported where it can be
    (:func:`~symdyn.model.structure.check_structure`), then validated in full."""
    from .model.structure import check_structure, read_toml

    text, data = read_toml(path)
    check_structure(data, file=str(path), text=text)
    from .model.problem import problem_from_dict
    return problem_from_dict(data, file=str(path), text=text)


def _solve(args):
    fmt = _fmt(args)
    if fmt == "pdf" and not args.output:
        print("symdyn: error: --format pdf needs -o PATH", file=sys.stderr)
        return 2
    if args.output is not None:
        check_output(args.output, inputs=[args.problem])   # before any work
    problem = _load(args.problem)
    from .presentation.writers.render import render_solution
    from .solution.solve import solve

    _warn(problem)
    if problem.nonlinear:
        files = _solve_nonlinear(args, problem, fmt)
    else:
        sol = solve(problem, method=args.method, reduce=args.reduce)
        for res in sol.outputs.values():
            if res.dsolve is not None and res.dsolve.status != "agreed":
                _note(res.dsolve.message)
        if fmt == "html":
            from .presentation.writers.html_sheet import render_html
            files = render_html(sol, args.output, args.templates, audience=args.audience,
                                checks=args.checks)
        else:
            files = render_solution(sol, fmt, output=args.output, templates=args.templates,
                                    audience=args.audience, checks=args.checks)
    if args.output is None:
        sys.stdout.write(files[None])
        sys.stdout.flush()
        return 0
    write_files(files, inputs=[args.problem])
    if not args.quiet:
        main_file = str(args.output)
        figures = [str(k) for k in files if k is not None and str(k) != main_file]
        print(f"symdyn: wrote {printable(main_file)}"
              + (f" and its figures {', '.join(printable(f) for f in figures)}" if figures else ""),
              file=sys.stderr)
    return 0


def _solve_nonlinear(args, problem, fmt):
    """A nonlinear problem's files (the nonlinear stage, then its writer)."""
    from .nonlinear.solve import solve_nonlinear
    from .presentation.writers.nonlinear import render_nonlinear

    if args.method == "impedance" or args.reduce:
        from .errors import RouteError
        raise RouteError("impedances by inspection and equivalent elements are routes for a "
                         "linear problem (this one is nonlinear)", file=problem.file)
    method = args.method or problem.method
    if method not in ("textbook", "energy"):
        _note("a nonlinear problem is solved by its own route (--method applies to the "
              "linearized model's textbook solution only)")
    sol = solve_nonlinear(problem, method=method)
    if fmt == "html":
        from .presentation.writers import html_sheet
        if args.audience != "key":
            return html_sheet.render_html(sol, args.output, args.templates,
                                          audience=args.audience)
        if sol.simulation.stopped:
            _note(sol.simulation.stopped)
        return html_sheet.render_nonlinear_html(sol, args.output, args.templates)
    if args.audience != "key":
        from .presentation.writers.render import render_solution
        return render_solution(sol, fmt, output=args.output, templates=args.templates,
                               audience=args.audience)
    if sol.simulation.stopped:
        _note(sol.simulation.stopped)
    return render_nonlinear(sol, fmt, output=args.output, templates=args.templates)


def _warn(problem):
    """The problem's warnings on stderr (they stop nothing)."""
    for w in problem.warnings:
        print(f"symdyn: warning: {printable(w)}", file=sys.stderr)


def _check(args):
    needs_output = ("ode", "response", "transfer_function", "frequency", "initial")
    kind = next(k for k in (*needs_output, "state_equations", "order", "states",
                            "operating_point", "linearization", "energy")
                if getattr(args, k) is not None)
    if kind in needs_output and not args.output:
        print(f"symdyn: error: --{kind.replace('_', '-')} needs --output VAR", file=sys.stderr)
        return 2
    text = getattr(args, kind)
    if kind in ("state_equations", "linearization") and text.startswith("@"):
        from .model.structure import read_answer
        text = read_answer(text[1:])
    problem = _load(args.problem)
    from .checker.ode import check_ode, check_response

    if kind == "energy":
        from .checker.energy import check_energy
        verdict = check_energy(problem, text)
    elif kind in ("operating_point", "linearization") or problem.nonlinear:
        verdict = _check_nonlinear(problem, kind, text, args.output)
    elif kind == "ode":
        verdict = check_ode(problem, args.output, text)
    elif kind == "response":
        verdict = check_response(problem, args.output, text)
    elif kind == "transfer_function":
        from .checker.transfer import check_transfer_function
        verdict = check_transfer_function(problem, args.output, text, source=args.input)
    elif kind == "frequency":
        from .checker.frequency import check_frequency
        verdict = check_frequency(problem, args.output, text, source=args.input)
    elif kind == "initial":
        from .checker.initial import check_initial
        verdict = check_initial(problem, args.output, text)
    elif kind == "state_equations":
        from .checker.stateeq import check_state_equations
        verdict = check_state_equations(problem, text)
    elif kind == "order":
        from .checker.order import check_order
        verdict = check_order(problem, text)
    else:
        from .checker.states import check_states
        verdict = check_states(problem, text)
    if args.hint:
        verdict = verdict.hinted()
    if args.format == "json":
        import json
        print(json.dumps(verdict.as_dict(), indent=2))
    else:
        print(verdict.text())
    return 0 if verdict.correct else 1


def _check_nonlinear(problem, kind, text, output):
    """The nonlinear checks (docs/checking.md, Nonlinear problems); --operating-point and
    --linearization take a linear problem too (its model is x' = A x + B u)."""
    if kind in ("operating_point", "linearization"):
        from .checker.equilibrium import check_linearization, check_operating_point
        return (check_operating_point if kind == "operating_point" else
                check_linearization)(problem, text)
    if kind not in ("ode", "state_equations"):
        from .errors import ProblemError
        raise ProblemError(f"--{kind.replace('_', '-')} is not checked for a nonlinear problem "
                           "yet: check its --ode, --state-equations, --operating-point or "
                           "--linearization", file=problem.file)
    from .checker.nonlinear import check_nonlinear_ode, check_nonlinear_state_equations
    if kind == "ode":
        return check_nonlinear_ode(problem, output, text)
    return check_nonlinear_state_equations(problem, text)


def _build(args):
    from .presentation.problemset.build import MAX_JOBS, STUDENT_SUFFIX, build_answer_key, job_count
    from .presentation.problemset.cache import CACHE_NAME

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
        line = f"symdyn: [{done}/{total}] {printable(stem)}"
        if tty:
            sys.stderr.write("\r\x1b[K" + line + ("\n" if done == total else ""))
        else:
            sys.stderr.write(line + "\n")
        sys.stderr.flush()

    written = build_answer_key(args.folder, args.output, formats=formats, jobs=jobs,
                               templates=args.templates, title=args.title,
                               method=args.method, reduce=args.reduce, warn=_note,
                               progress=progress,
                               audience=args.audience, checks=args.checks,
                               warning=lambda w: print(f"symdyn: warning: {printable(w)}",
                                                       file=sys.stderr),
                               force=args.force)
    if args.list:
        for path in written:
            print(path)
    if not args.quiet:
        student = args.audience == "student"
        names = [Path(p) for p in written if Path(p).name != CACHE_NAME]
        sheets = len({p.stem for p in names if p.suffix in (".md", ".tex", ".pdf", ".json", ".html")
                      and p.stem not in ("answer-key", "problem-sheet")
                      and not (p.suffix == ".html" and p.stem == "index")
                      and (not student or p.stem.endswith(STUDENT_SUFFIX))})
        combined = "problem-sheet" if student else "answer-key"
        what = ([f"the {combined.replace('-', ' ')}"] if any(p.stem == combined for p in names)
                else [])
        what.append(f"{sheets} {'student sheets' if student else 'sheets'} and their figures")
        skipped = getattr(written, "skipped", 0)
        if skipped:
            what.append(f"{skipped} unchanged problems not rebuilt (--force rebuilds them)")
        if not names:
            print(f"symdyn: nothing to rebuild in {printable(str(args.output))} ({skipped} "
                  "problems unchanged since their outputs were written; --force rebuilds "
                  "them)", file=sys.stderr)
        else:
            print(f"symdyn: wrote {len(written)} files to {printable(str(args.output))} "
                  f"({', '.join(what)})", file=sys.stderr)
    return 0



def _run(args):
    if args.command == "solve":
        return _solve(args)
    if args.command == "check":
        return _check(args)
    if args.command == "schema":
        return run_schema(args)
    if args.command == "variants":
        return run_variants(args)
    if args.command == "grade":
        return run_grade(args)
    if args.command == "export":
        return run_export(args)
    if args.command == "draw":
        return run_draw(args)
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
        print(f"symdyn: {printable(str(exc))}", file=sys.stderr)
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
        print(f"symdyn: {printable(str(where))}: {exc.strerror or exc}", file=sys.stderr)
        return failed
    except MemoryError:                  # the platform's own limit (ulimit -v), not ours
        print("symdyn: out of memory (the process's memory limit was reached; see "
              "docs/limits.md)", file=sys.stderr)
        return failed
    except Exception as exc:             # a bug, not bad input: say so briefly
        if debug:
            traceback.print_exc()
        print(f"symdyn: internal error ({type(exc).__name__}: {printable(str(exc))}); please "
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
