"""The parity table of issue #28: every route to the equations over every example.

    python benchmarks/routes.py [--routes graph,impedance,...] [FILE_OR_FOLDER ...]

Routes (columns):

* ``graph``: the linear graph's input-output ODE of every output (the reference;
  for a nonlinear problem, its state equations);
* ``dsolve``: ``--method dsolve``: sympy's dsolve on the graph's ODE, against the
  textbook response (agree: every output's dsolve response agreed; refused: dsolve
  was skipped, failed or timed out, and the textbook route answered);
* ``impedance``: ``--method impedance``: the node equations by inspection and
  Cramer's rule (:func:`symdyn.derivation.methods.impedance.node_route`, its own check off);
* ``reduce``: ``--reduce``: like elements reduced first, the smaller system derived,
  each output given back by its share (:func:`symdyn.derivation.methods.reduce.reduce_problem`,
  its own check off);
* ``energy``: ``--method energy``, whenever the command line accepts it (probed:
  the energy method lands from another branch), through ``symdyn solve FILE --method
  energy --format json --no-checks`` (its time is the whole process's).

Each cell is ``agree`` (the same transfer function from every input as the graph's,
and for reduce and energy the same characteristic polynomial up to a constant;
compared in exact rationals at random values of the parameters and of s), ``refused``
(the route does not apply: its one-line reason is listed under the table),
``DISAGREE`` or ``ERROR`` (an unexpected exception), and the route's time. The script
exits 1 when a cell disagrees or errs (tests/test_route_parity.py runs a cheap subset).
"""

from __future__ import annotations

import argparse
import json
import os
import random
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import sympy  # noqa: E402
from sympy.parsing.sympy_parser import parse_expr  # noqa: E402

ROUTES = ("graph", "dsolve", "impedance", "reduce", "energy")
#: folders of examples/ that hold no solvable problem
NOT_PROBLEMS = ("invalid", "course")
S = sympy.Symbol("s")


@dataclass
class Cell:
    status: str            # agree | refused | DISAGREE | ERROR | reference
    why: str = ""
    seconds: float = 0.0


def examples(paths=()):
    """The problem files: ``paths`` (files or folders), else every example."""
    found = []
    for p in [Path(x) for x in paths] or [ROOT / "examples"]:
        files = [p] if p.is_file() else sorted(p.rglob("*.toml"))
        for f in files:
            rel = f.resolve().relative_to(ROOT) if f.resolve().is_relative_to(ROOT) else f
            if f.name == "index.toml" or any(part in NOT_PROBLEMS for part in rel.parts):
                continue
            found.append(f)
    return found


def energy_accepted():
    """True when the command line knows ``--method energy`` (its parser is asked: an
    unknown choice is argparse's usage error, a SystemExit)."""
    import contextlib
    import io
    from symdyn.cli import _parser
    try:
        with contextlib.redirect_stderr(io.StringIO()):
            _parser().parse_args(["solve", "p.toml", "--method", "energy"])
    except SystemExit:
        return False
    return True


# -- comparing two routes' equations --------------------------------------------------

def _plain(e):
    e = sympy.sympify(e)
    return e.xreplace({x: sympy.Symbol(x.name) for x in e.free_symbols})


def _poly(coeffs):
    return sum((_plain(c) * S**k for k, c in enumerate(coeffs)), sympy.Integer(0))


def _parsed(text):
    names = {}
    for tok in __import__("re").findall(r"[A-Za-z_][A-Za-z_0-9]*", str(text)):
        if not hasattr(sympy, tok):
            names[tok] = sympy.Symbol(tok)
    return parse_expr(str(text).replace("^", "**"), local_dict=names)


def _tf(lhs, rhs):
    """``{input: (num, den)}`` in s of an ODE's coefficient lists."""
    den = _poly(lhs)
    return {u: (_poly(c), den) for u, c in rhs.items()}


def same_equations(got, want, values, char=False, rng=None):
    """True when the transfer functions ``got`` and ``want`` (``{input: (num, den)}``)
    are equal from every input (and with ``char``, their denominators proportional),
    in exact rationals at three random points of the parameters (``values`` by name
    first where one side is numeric and the other is not) and two of s."""
    rng = rng or random.Random(28)
    exprs = [e for tf in (got, want) for pair in tf.values() for e in pair]
    if set(got) | set(want) != set(got) & set(want):
        missing = set(got) ^ set(want)
        if any(sympy.expand((got.get(u) or want.get(u))[0]) != 0 for u in missing):
            return False
    names = [{x.name for x in e.free_symbols} - {"s"} for e in exprs]
    if len({frozenset(n) for n in names}) > 1:
        sub = {sympy.Symbol(k): v for k, v in values.items()}
        got = {u: tuple(e.xreplace(sub) for e in p) for u, p in got.items()}
        want = {u: tuple(e.xreplace(sub) for e in p) for u, p in want.items()}
        exprs = [e for tf in (got, want) for pair in tf.values() for e in pair]
    free = sorted({x for e in exprs for x in e.free_symbols} - {S}, key=str)
    for _ in range(3):
        point = {x: sympy.Rational(rng.randint(1, 97), rng.randint(1, 13)) for x in free}
        ratios = []
        for sv in (sympy.Rational(rng.randint(1, 50), 7), sympy.Rational(rng.randint(51, 99), 11)):
            at = {**point, S: sv}
            for u in set(got) | set(want):
                gn, gd = (e.xreplace(at) for e in got.get(u, (0, 1)))
                wn, wd = (e.xreplace(at) for e in want.get(u, (0, 1)))
                if gd == 0 or wd == 0:
                    continue
                if not _zero(gn * wd - wn * gd, abs(gn * wd) + abs(wn * gd)):
                    return False
            g0 = next(iter(got.values()))[1].xreplace(at)
            w0 = next(iter(want.values()))[1].xreplace(at)
            ratios.append(None if w0 == 0 else g0 / w0)
        if char and None not in ratios and ratios[0] != ratios[1]:
            return False
    return True


def _zero(x, scale):
    x = sympy.expand(x)
    if x == 0:
        return True
    if not x.is_number:
        return False
    return abs(complex(sympy.N(x, 40))) <= 1e-25 * max(1.0, abs(complex(sympy.N(scale, 40))))


# -- the routes -----------------------------------------------------------------------

def _graph(problem):
    from symdyn.derivation.analysis import analyze
    an = analyze(problem)
    return an, {y: _tf(an.output(y).ode.lhs, an.output(y).ode.rhs) for y in an.outputs}


def _impedance(analysis):
    from symdyn.derivation.methods.impedance import node_route, node_system
    system = node_system(analysis)
    out = {}
    for y in analysis.outputs:
        r = node_route(analysis, y, system, check=False)
        out[y] = {u: (_plain(n), _plain(d)) for u, (n, d) in r.tf.items()}
    return out


def _reduce(problem, analysis):
    from symdyn.derivation.methods.reduce import reduce_problem
    red = reduce_problem(problem, analysis, check=False)
    out = {}
    for y, rec in red.recoveries.items():
        ode = red.analysis.output(rec.of).ode
        f = _plain(rec.factor)
        out[y] = {u: (f * n, d) for u, (n, d) in _tf(ode.lhs, ode.rhs).items()}
    return out


def _dsolve(problem):
    from symdyn.solution.solve import solve
    sol = solve(problem, method="dsolve", symbolic=False)
    outs = [r.dsolve for r in sol.outputs.values() if r.dsolve is not None]
    if any(o.status == "disagreed" for o in outs):
        return Cell("DISAGREE", next(o.message for o in outs if o.status == "disagreed"))
    bad = [o for o in outs if o.status != "agreed"]
    if bad or not outs:
        return Cell("refused", bad[0].message if bad else "no output has a response to solve")
    return Cell("agree")


def _cli_json(path, *extra):
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.run([sys.executable, "-m", "symdyn", "solve", str(path), *extra,
                           "--format", "json", "--no-checks"], capture_output=True, text=True,
                          env=env, cwd=ROOT, timeout=600)
    if proc.returncode != 0:
        lines = proc.stderr.strip().splitlines() or ["(no message)"]
        return None, lines[-1].removeprefix("symdyn: error: ").removeprefix(f"{path}: ")
    return json.loads(proc.stdout), None


def _energy(path, problem, graph):
    data, why = _cli_json(path, "--method", "energy")
    if data is None:
        return Cell("refused", why)
    if problem.nonlinear:
        base, why = _cli_json(path)
        if base is None:
            return Cell("ERROR", f"the graph route failed: {why}")
        got, want = data.get("state_equations") or {}, base.get("state_equations") or {}
        if set(got) != set(want):
            return Cell("DISAGREE", f"states {sorted(got)} against {sorted(want)}")
        tf_g = {k: (_parsed(v), sympy.Integer(1)) for k, v in got.items()}
        tf_w = {k: (_parsed(v), sympy.Integer(1)) for k, v in want.items()}
        ok = same_equations(tf_g, tf_w, problem_values(problem))
        return Cell("agree" if ok else "DISAGREE", "" if ok else "the state equations differ")
    for o in data["outputs"]:
        ode = o["ode"]
        tf = _tf([_parsed(c) for c in ode["lhs"]],
                 {u: [_parsed(c) for c in cs] for u, cs in ode["rhs"].items()})
        if not same_equations(tf, graph[o["variable"]], problem_values(problem), char=True):
            return Cell("DISAGREE", f"output {o['variable']}")
    return Cell("agree")


def problem_values(problem):
    return {k.name: v for k, v in problem.substitutions.items()}


def _timed(fn):
    t0 = time.perf_counter()
    try:
        cell = fn()
    except Exception as e:               # noqa: BLE001 -- a cell says what went wrong
        from symdyn.errors import RouteError
        what = "refused" if isinstance(e, RouteError) else "ERROR"
        text = getattr(e, "message", None) or str(e) or type(e).__name__
        if getattr(e, "element", None):
            text = f"{e.element}: {text}"
        cell = Cell(what, text.splitlines()[0])
    cell.seconds = time.perf_counter() - t0
    return cell


def _compare(name, fn, graph, values, char):
    def run():
        got = fn()
        bad = [y for y in graph if not same_equations(got[y], graph[y], values, char=char)]
        return Cell("DISAGREE", f"output {bad[0]}") if bad else Cell("agree")
    return run


def parity(path, routes=ROUTES):
    """``{route: Cell}`` of one problem file."""
    from symdyn.model.problem import load_problem
    problem = load_problem(path)
    cells = {}
    state = {}

    def graph_cell():
        if problem.nonlinear:
            return Cell("reference", "nonlinear: its state equations")
        state["an"], state["tf"] = _graph(problem)
        return Cell("reference")
    cells["graph"] = _timed(graph_cell)
    linear = "an" in state
    values = problem_values(problem)
    nonlinear_why = "the problem is nonlinear (a route for a linear problem)"
    for route in routes:
        if route == "graph":
            continue
        if route == "energy":
            cells[route] = (_timed(lambda: _energy(path, problem, state.get("tf")))
                            if energy_accepted() else Cell("refused", "--method energy is not "
                                                           "in this build (issue 28 §1)"))
        elif not linear:
            cells[route] = Cell("refused", nonlinear_why)
        elif route == "dsolve":
            cells[route] = _timed(lambda: _dsolve(problem))
        elif route == "impedance":
            cells[route] = _timed(_compare(route, lambda: _impedance(state["an"]), state["tf"],
                                           values, False))
        elif route == "reduce":
            cells[route] = _timed(_compare(route, lambda: _reduce(problem, state["an"]),
                                           state["tf"], values, True))
    return {r: cells[r] for r in routes if r in cells}


def table(rows, routes):
    """The Markdown table and the reasons under it."""
    reasons = []
    lines = ["| example | " + " | ".join(routes) + " |",
             "|---|" + "---|" * len(routes)]
    for name, cells in rows:
        out = []
        for r in routes:
            c = cells[r]
            text = c.status
            if c.why and c.status != "agree":
                if c.why not in reasons:
                    reasons.append(c.why)
                text += f" [{reasons.index(c.why) + 1}]"
            if c.seconds:
                text += f" {c.seconds:.2f} s"
            out.append(text)
        lines.append(f"| {name} | " + " | ".join(out) + " |")
    lines.append("")
    lines += [f"[{i}] {why}" for i, why in enumerate(reasons, 1)]
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("paths", nargs="*")
    ap.add_argument("--routes", default=",".join(ROUTES))
    args = ap.parse_args(argv)
    routes = ("graph",) + tuple(r for r in args.routes.split(",") if r and r != "graph")
    rows = []
    for f in examples(args.paths):
        name = str(f.resolve().relative_to(ROOT / "examples")) \
            if f.resolve().is_relative_to(ROOT / "examples") else str(f)
        rows.append((name, parity(f, routes)))
        print(f"  {name}", file=sys.stderr, flush=True)
    print(table(rows, routes))
    bad = [(n, r) for n, cells in rows for r, c in cells.items()
           if c.status in ("DISAGREE", "ERROR")]
    if bad:
        print(f"\n{len(bad)} cell(s) disagree or err: " + ", ".join(f"{n}:{r}" for n, r in bad))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
