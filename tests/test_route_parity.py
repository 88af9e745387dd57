"""Issue #28: no route disagrees with the linear graph's on the examples.

benchmarks/routes.py prints the whole parity table (every route, every example,
with times); here the cheap routes (impedances by inspection, equivalent elements)
run on every example, and the slow ones (dsolve; the energy method, once the
command line accepts it) on a few."""

import importlib.util
import sys
from pathlib import Path

import pytest
import sympy

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("bench_routes", ROOT / "benchmarks" / "routes.py")
bench = importlib.util.module_from_spec(_spec)
sys.modules["bench_routes"] = bench          # its dataclass looks its module up
_spec.loader.exec_module(bench)

EXAMPLES = bench.examples()
SLOW_FEW = [ROOT / "examples" / p for p in ("routes/reduce_series_springs.toml",
                                           "two-ports/lever_two_masses.toml")]


def _ids(paths):
    return [str(p.relative_to(ROOT / "examples")) for p in paths]


def _no_disagreement(cells):
    bad = {r: c for r, c in cells.items() if c.status in ("DISAGREE", "ERROR")}
    assert not bad, {r: (c.status, c.why) for r, c in bad.items()}


@pytest.mark.parametrize("path", EXAMPLES, ids=_ids(EXAMPLES))
def test_impedance_and_reduce_agree_with_the_graph_or_refuse(path):
    _no_disagreement(bench.parity(path, ("graph", "impedance", "reduce")))


@pytest.mark.parametrize("path", SLOW_FEW, ids=_ids(SLOW_FEW))
def test_dsolve_and_energy_agree_or_refuse(path):
    routes = ("graph", "dsolve") + (("energy",) if bench.energy_accepted() else ())
    _no_disagreement(bench.parity(path, routes))


def test_every_route_applies_somewhere():
    """The examples exercise each route (not only its refusals)."""
    seen = {}
    for name in ("routes/reduce_dampers.toml", "routes/impedance_gear.toml",
                 "two-ports/electrical_transformer.toml"):
        for r, c in bench.parity(ROOT / "examples" / name, ("graph", "impedance", "reduce")).items():
            seen.setdefault(r, set()).add(c.status)
    assert "agree" in seen["impedance"] and "agree" in seen["reduce"]
    assert "refused" in seen["reduce"]          # a gear pair has nothing to reduce


def test_the_comparison_sees_a_wrong_route():
    """The table's comparison is not vacuous: 1/(M s^2 + b s + k) against the same with
    the damper's coefficient doubled, and the same transfer function with a
    characteristic polynomial of another shape, are told apart."""
    M, b, k, s = sympy.symbols("M b k s")
    right = {"F": (sympy.Integer(1), M * s**2 + b * s + k)}
    assert bench.same_equations(right, {"F": (2 * M, 2 * M * (M * s**2 + b * s + k))}, {})
    assert not bench.same_equations(right, {"F": (sympy.Integer(1), M * s**2 + 2 * b * s + k)},
                                    {})
    cancelled = {"F": ((s + 1), (s + 1) * (M * s**2 + b * s + k))}
    assert bench.same_equations(cancelled, right, {})
    assert not bench.same_equations(cancelled, right, {}, char=True)
