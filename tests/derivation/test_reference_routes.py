"""Issue 28: every route to the ODE against derivations made by hand.

The hand derivations are in tests/derivation/reference_routes.py (Lagrange's
equations, equivalent elements, impedances by inspection and Cramer's rule). The
engine is called through its fixed interface only: ``symdyn.solve`` + ``symdyn.to_json``
for the default route (docs/python.md) and the command line for the others,
``solve FILE --method energy|impedance --format json``, ``solve FILE --reduce`` and
``check FILE --energy "T = ...; V = ...; D = ..."``. The problem files are in
tests/data/routes/. ODEs compare up to one nonzero factor (conftest's ``ode_equal``).
"""

from __future__ import annotations

import functools
import json
import os
import re
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
import sympy as sp

sys.path.insert(0, str(Path(__file__).resolve().parent))
import reference_routes as rr  # noqa: E402
from conftest import assert_ode, expr_equal, parse, subs_by_name  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data" / "routes"

HAND = {"two_mass_chain": rr.two_mass_chain, "three_dof": rr.three_dof,
        "gear_pair": rr.gear_pair}


def _mass_case(how):
    M, k1, k2, b1, b2 = rr.S("M k1 k2 b1 b2")
    combine = rr.series if how == "series" else rr.parallel
    k_eq, b_eq = combine(k1, k2), combine(b1, b2)
    return {"odes": {"x_M": {"lhs": rr.mass_on(M, b_eq, k_eq), "rhs": {"F": [1]}}},
            "equivalents": [("spring", {"k1", "k2"}, k_eq), ("damper", {"b1", "b2"}, b_eq)]}


HAND["series_springs_dampers"] = lambda: _mass_case("series")
HAND["parallel_springs_dampers"] = lambda: _mass_case("parallel")

ROUTES = {"energy": ["--method", "energy"], "impedance": ["--method", "impedance"],
          "reduce": ["--reduce"]}
RUNS = {"two_mass_chain": ["energy", "impedance"],
        "series_springs_dampers": ["energy", "impedance", "reduce"],
        "parallel_springs_dampers": ["energy", "impedance", "reduce"],
        "three_dof": ["energy", "impedance"],
        "gear_pair": ["energy", "impedance"]}
ROUTE_CASES = [(name, route) for name, routes in RUNS.items() for route in routes]

ENERGY = {   # (problem, energy text, the element it gets wrong or None)
    "right": ("two_mass_chain", "T = M1*v_M1^2/2 + M2*v_M2^2/2; "
              "V = k1*x_M1^2/2 + k2*(x_M2 - x_M1)^2/2; D = b*v_M2^2/2", None),
    "wrong_V": ("two_mass_chain", "T = M1*v_M1^2/2 + M2*v_M2^2/2; "
                "V = k1*x_M1^2/2 + k2*x_M2^2/2; D = b*v_M2^2/2", "k2"),
    "pendulum_right": ("pendulum", "T = J*Omega_J^2/2; V = m*g*l*(1 - cos(theta_K)); D = 0", None),
    "pendulum_wrong_V": ("pendulum", "T = J*Omega_J^2/2; V = m*g*l*sin(theta_K); D = 0", "K"),
}


def _argv(job):
    kind, name, extra = job
    if kind == "solve":
        # --no-checks: only the ODE is read here, and the runs are the suite's slow part
        return ["solve", str(DATA / f"{name}.toml"), *extra, "--format", "json", "--no-checks"]
    return ["check", str(DATA / f"{name}.toml"), "--energy", extra]


JOBS = ([("solve", n, tuple(ROUTES[r])) for n, r in ROUTE_CASES]
        + [("solve", "pendulum", tuple(ROUTES["energy"]))]
        + [("check", p, text) for p, text, _ in ENERGY.values()])


def _run_one(job):
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run([sys.executable, "-m", "symdyn", *_argv(job)], capture_output=True,
                          text=True, env=env, cwd=ROOT, timeout=300)


@functools.lru_cache(maxsize=None)
def _all_runs():
    """Every command line these tests need, run once, in parallel (they are slow to start)."""
    with ThreadPoolExecutor(max_workers=max(2, os.cpu_count() or 2)) as pool:
        return dict(zip(JOBS, pool.map(_run_one, JOBS)))


@functools.lru_cache(maxsize=None)
def _refusal(flag):
    """argparse's complaint when the command line does not know ``flag`` yet, else None
    (one quick run on a file that does not exist: argparse answers before any file is read)."""
    missing = str(DATA / "no-such-file.toml")
    argv = (["check", missing, "--energy", "T = 0"] if flag == "check --energy"
            else ["solve", missing, *flag.split(), "--format", "json"])
    proc = subprocess.run([sys.executable, "-m", "symdyn", *argv], capture_output=True, text=True,
                          env={**os.environ, "PYTHONPATH": str(ROOT)}, cwd=ROOT, timeout=120)
    if proc.returncode == 2 and "usage:" in proc.stderr and any(
            w in proc.stderr for w in ("invalid choice", "unrecognized arguments", "is required")):
        return proc.stderr.strip().splitlines()[-1]
    return None


def _run(job):
    """The finished command line of one job; the only place that skips."""
    # REMOVE-SKIP-AFTER-MERGE: until issue 28 lands, argparse refuses `--method energy`,
    # `--method impedance`, `--reduce` and `check --energy` (a usage error, exit 2).
    # Remove these three lines and the probe `_refusal` above with them.
    what = " ".join(job[2]) if job[0] == "solve" else "check --energy"
    if _refusal(what):
        pytest.skip(f"engine does not know `{what}` yet: {_refusal(what)}")
    return _all_runs()[job]


def _json(job):
    proc = _run(job)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout)


@functools.lru_cache(maxsize=None)
def _default(name):
    """The default (linear-graph) route, in-process."""
    import symdyn
    sol = symdyn.solve(symdyn.load_problem(str(DATA / f"{name}.toml")))
    return json.loads(json.dumps(symdyn.to_json(sol)))


def _ode(result, variable):
    return next(o for o in result["outputs"] if o["variable"] == variable)["ode"]


def _ratio_equal(a, b):
    """Two JSON ODEs equal up to one nonzero factor: every coefficient ratio the same."""
    assert_ode(a, b["lhs"], b["rhs"])


# -- the hand derivations checked against each other (no engine) ---------------------------

@pytest.mark.parametrize("name", ["two_mass_chain", "three_dof"])
def test_impedance_by_inspection_is_the_lagrangian_s(name):
    h = HAND[name]()
    Z = rr.impedance_from_energy(h["T"], h["V"], h["D"], h["q"])
    assert (Z - h["Z"]).applyfunc(sp.expand) == sp.zeros(*Z.shape)


def test_two_mass_chain_by_lagrange():
    h = rr.two_mass_chain()
    eom = rr.lagrange_equations(h["T"], h["V"], h["D"], h["Q"], h["q"])
    assert all(sp.expand(a - b) == 0 for a, b in zip(eom, h["eom"]))
    # the input-output ODEs by Cramer's rule on the Lagrangian's own matrix
    Z = rr.impedance_from_energy(h["T"], h["V"], h["D"], h["q"])
    F = h["force"]
    for i, var in enumerate(["x_M1", "x_M2"]):
        got = rr.ode_from_matrix(Z, [0, F], i, "F", F)
        want = h["odes"][var]
        assert all(sp.expand(a - b) == 0 for a, b in zip(got["lhs"], want["lhs"]))
        assert all(sp.expand(a - b) == 0 for a, b in zip(got["rhs"]["F"], want["rhs"]["F"]))


def test_three_dof_transfer_function_by_cramer_against_a_numeric_solve():
    h = rr.three_dof()
    vals = dict(M1=1, M2=2, M3=3, K1=4, K2=5, K3=6, fv1=1, fv2=2, fv3=3, fv4=4, f=1)
    Z = h["Z"].applyfunc(lambda e: subs_by_name(e, vals))
    for sv in (sp.Rational(1, 3), 2 + 3 * sp.I):
        X = Z.subs(rr.s, sv).LUsolve(sp.Matrix([1, 0, 0]))
        for i, var in ((0, "x_M1"), (2, "x_M3")):
            o = h["odes"][var]
            num = sum(subs_by_name(c, vals) * sv**k for k, c in enumerate(o["rhs"]["f"]))
            den = sum(subs_by_name(c, vals) * sv**k for k, c in enumerate(o["lhs"]))
            assert abs(complex(sp.N(num / den - X[i], 30))) < 1e-20


def test_gear_reflection_by_lagrange():
    h = rr.gear_pair()
    (eom,) = rr.lagrange_equations(h["T"], h["V"], h["D"], h["Q"], h["q"])
    th = h["q"][0]
    coeffs = [eom.coeff(sp.diff(th, rr.t, k)) if k else eom.coeff(th) for k in range(3)]
    for got, want in zip(coeffs, h["odes"]["theta_J1"]["lhs"]):
        assert sp.simplify(got - want) == 0
    J = h["reflected"]["J"]
    assert sp.simplify(J.subs({sp.Symbol("J1"): 1, sp.Symbol("J2"): 9, sp.Symbol("n1"): 10,
                               sp.Symbol("n2"): 30}) - 2) == 0


def test_series_and_parallel_rules():
    k1, k2, k3 = rr.S("k1 k2 k3")
    assert sp.simplify(rr.series(k1, k2) - k1 * k2 / (k1 + k2)) == 0
    assert sp.simplify(rr.series(k1, k2, k3) - rr.series(rr.series(k1, k2), k3)) == 0
    assert rr.parallel(k1, k2) == k1 + k2
    # two equal springs in series are half as stiff; in parallel twice
    assert rr.series(k1, k1) == k1 / 2 and rr.parallel(k1, k1) == 2 * k1


def test_pendulum_by_lagrange():
    eom, th = rr.pendulum_lagrange()
    m, l, g, Tin = rr.S("m l g Tin")
    assert sp.expand(eom - (m * l**2 * sp.diff(th, rr.t, 2) + m * g * l * sp.sin(th) - Tin)) == 0


# -- the engine against the hand derivations -----------------------------------------------

ODE_CASES = [(n, v) for n in HAND for v in HAND[n]()["odes"]]


@pytest.mark.parametrize("name,variable", ODE_CASES)
def test_default_route_gives_the_hand_ode(name, variable):
    want = HAND[name]()["odes"][variable]
    assert_ode(_ode(_default(name), variable), want["lhs"], want["rhs"])


@pytest.mark.parametrize("name,route", ROUTE_CASES)
def test_every_route_gives_the_hand_ode_and_the_default_route_s(name, route):
    result = _json(("solve", name, tuple(ROUTES[route])))
    for variable, want in HAND[name]()["odes"].items():
        got = _ode(result, variable)
        assert_ode(got, want["lhs"], want["rhs"])
        _ratio_equal(got, _ode(_default(name), variable))


def _value_equal(text, want, values):
    """An equivalent's value (a sympy string) against the hand one: symbolically where
    it keeps the symbols, else at the problem's values."""
    got = parse(text)
    if got.free_symbols:
        return expr_equal(got, want)
    return abs(complex(got) - complex(subs_by_name(want, values))) <= 1e-9 * abs(complex(got))


@pytest.mark.parametrize("name", ["series_springs_dampers", "parallel_springs_dampers"])
def test_reduce_lists_the_equivalents(name):
    result = _json(("solve", name, tuple(ROUTES["reduce"])))
    how = "series" if name.startswith("series") else "parallel"
    values = dict(M=2, k1=3, k2=6, b1=4, b2=12)
    groups = result["equivalents"]
    for kind, elements, want in HAND[name]()["equivalents"]:
        match = [g for g in groups if set(g["elements"]) == elements]
        assert len(match) == 1, (elements, groups)
        g = match[0]
        assert g["how"] == how and g["kind"] == kind, g
        assert _value_equal(g["value"], want, values), (g, want)


def _assert_pendulum(result):
    want = rr.pendulum_state_equations(dict(m=2, l="1/2", g="981/100"))
    got = result["state_equations"]
    assert set(got) == set(want), got
    for state, rhs in got.items():
        assert expr_equal(parse(rhs), want[state]), (state, rhs, want[state])


def test_pendulum_state_equations_by_the_default_route():
    proc = _run_one(("solve", "pendulum", ()))
    assert proc.returncode == 0, proc.stderr
    _assert_pendulum(json.loads(proc.stdout))


def test_pendulum_state_equations_by_energy():
    _assert_pendulum(_json(("solve", "pendulum", tuple(ROUTES["energy"]))))


@pytest.mark.parametrize("case", list(ENERGY))
def test_check_energy(case):
    problem, text, wrong = ENERGY[case]
    proc = _run(("check", problem, text))
    if wrong is None:
        assert proc.returncode == 0, proc.stdout + proc.stderr
    else:
        assert proc.returncode == 1, proc.stdout + proc.stderr
        assert re.search(rf"\b{wrong}\b", proc.stdout), (wrong, proc.stdout)
