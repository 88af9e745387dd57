"""The energy method against the linear-graph route on every example (issue #28):
prints a Markdown table, one row per problem in examples/, and exits 1 when a
cell disagrees.

    python benchmarks/energy_parity.py

For a linear problem each output's ODE by the energy method (Lagrange's
equations, Cramer's rule) is compared with the graph route's: equal up to one
nonzero factor (shown when it is not 1); a difference is a VerificationError
and the row says ``DIFFERS``. For a nonlinear one, every state equation of the
normal tree must follow from the equations of motion. A problem the route does
not apply to (a thermal network, dry friction) or an ill-posed one is listed
with its one-line reason. The time is the energy route's alone (its energies,
Lagrange's equations, the cross-check by sympy.physics.mechanics and the
outputs' ODEs), one run in this process.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from symdyn.derivation.analysis import analyze  # noqa: E402
from symdyn.derivation.methods.energy import energy_route  # noqa: E402
from symdyn.derivation.graph import build_graph  # noqa: E402
from symdyn.derivation.methods.lagrange import mechanics_check, output_odes  # noqa: E402
from symdyn.errors import ProblemError, RouteError, SymdynError  # noqa: E402
from symdyn.model.problem import load_problem  # noqa: E402


def _row(path):
    """``(cell, ok, seconds)`` for one problem file."""
    try:
        p = load_problem(path)
        start = time.perf_counter()
        route = energy_route(p, build_graph(p))
        mechanics_check(route)
        if p.nonlinear:
            from symdyn.nonlinear.energymatch import state_agreement
            from symdyn.nonlinear.equations import nonlinear_model
            cell = state_agreement(route, nonlinear_model(p))
            return f"nonlinear: {cell}", True, time.perf_counter() - start
        outs = output_odes(route, analyze(p))
        took = time.perf_counter() - start
        cells = [f"{n} equal" + ("" if o.factor == 1 else f" (x {o.factor})")
                 for n, o in outs.items()]
        return "; ".join(cells), True, took
    except (RouteError, ProblemError) as exc:
        return f"refused: {str(exc).splitlines()[0].replace(str(path) + ': ', '')}", True, 0.0
    except SymdynError as exc:           # a VerificationError: the routes differ
        return f"DIFFERS: {exc}", False, 0.0


def main():
    files = sorted(p for p in (ROOT / "examples").rglob("*.toml")
                   if p.name != "index.toml" and "course" not in p.parts)
    print("| example | energy method vs linear graph | time (s) |")
    print("|---|---|---|")
    bad = 0
    for path in files:
        cell, ok, took = _row(path)
        bad += not ok
        shown = cell.replace("|", "\\|")
        print(f"| {path.relative_to(ROOT / 'examples')} | {shown} | {took:.2f} |")
    print(f"\n{len(files)} examples, {bad} disagreeing")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
