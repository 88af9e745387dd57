"""The routes to the equations (docs/routes.md, docs/energy.md) on every drawn
network (tests/fuzz/networks.py): impedances by inspection (`method="impedance"`),
the energy method (`method="energy"`) and equivalent elements (`reduce=True`) each
either give the equations of the independent Laplace model (tests/fuzz/laplace_model.py)
-- the route's own transfer function from every source, exactly, and the solution's
JSON against the model as in test_fuzz_linear -- or refuse in the documented one line
(a thermal network by energy: exactly the sentence docs/energy.md prints). A
disagreement between a route and the linear graph's would stop the solve with a
VerificationError, which fails here as well."""

from __future__ import annotations

import json
from pathlib import Path

import sympy
from hypothesis import HealthCheck, event, given, note, settings

import symdyn
from checks import check_against_model
from laplace_model import s
from networks import fuzz_examples, networks
from symdyn.errors import RouteError

SLOW = [HealthCheck.too_slow, HealthCheck.filter_too_much, HealthCheck.function_scoped_fixture]
THERMAL = ("the energy method does not apply: a thermal network stores no energy of motion (heat "
           "flow has no kinetic or potential energy, so there is no Lagrangian)")
#: the documented refusals (docs/routes.md, docs/energy.md), the start of each message
REFUSALS = {
    "impedance": ("impedances by inspection do not apply: ",),
    "energy": (THERMAL, "the energy method cannot express the output "),
    "reduce": ("there are no like elements in series or in parallel to reduce",),
}


def by_name(expr, values):
    """An expression of symdyn's with the parameters' values put in by name."""
    expr = sympy.sympify(expr)
    rep = {x: values[x.name] for x in expr.free_symbols if x.name in values}
    rep |= {x: s for x in expr.free_symbols if x.name == "s"}
    return sympy.cancel(expr.xreplace(rep))


def solve_by(sy, tmp_path, route):
    text = sy.toml()
    note(text)
    path = tmp_path / "p.toml"
    path.write_text(text)
    kw = {"reduce": True} if route == "reduce" else {"method": route}
    try:
        sol = symdyn.solve(symdyn.load_problem(str(path)), **kw)
    except RouteError as err:
        event(f"{route}: refused ({err.message[:70]})")
        if route == "energy" and {d for d, _ in sy.subnets} == {"therm"}:
            assert err.message == THERMAL, (err.message, text)
        assert err.message.startswith(REFUSALS[route]), f"undocumented refusal: {err}\n{text}"
        assert "\n" not in str(err)
        return None, None
    assert not (route == "energy" and {d for d, _ in sy.subnets} == {"therm"}), \
        f"the energy method took a thermal network\n{text}"
    event(f"{route}: solved")
    return sol, json.loads(json.dumps(symdyn.to_json(sol)))


def model_transfer(sy):
    model, _ = sy.laplace()
    return {o: H for o, (_, H, _) in model.items()}


@settings(max_examples=fuzz_examples(10), suppress_health_check=SLOW)
@given(sy=networks(max_stores=6))
def test_impedance_route_gives_the_model_or_refuses(sy, tmp_path):
    sol, result = solve_by(sy, tmp_path, "impedance")
    if sol is None:
        return
    values = getattr(sy, "parameter_values", {})
    assert "impedance" in result and result["impedance"]["unknowns"], result.keys()
    for y, H in model_transfer(sy).items():
        tf = sol.impedance[y].tf
        for u, h in H.items():
            n, d = tf.get(u, (0, 1))
            got = sympy.cancel(by_name(n, values) / by_name(d, values))
            assert sympy.cancel(got - h) == 0, f"{y} from {u}: impedances {got}, model {h}\n{sy.toml()}"
    check_against_model(sy, "impedance route", tmp_path, result)


@settings(max_examples=fuzz_examples(10), suppress_health_check=SLOW)
@given(sy=networks(max_stores=5))
def test_energy_route_gives_the_model_or_refuses(sy, tmp_path):
    sol, result = solve_by(sy, tmp_path, "energy")
    if sol is None:
        return
    values = getattr(sy, "parameter_values", {})
    agreement = result["energy"]["agreement"]
    for y, H in model_transfer(sy).items():
        ode = agreement[y]["ode"]
        lhs = sum(by_name(c, values) * s**k for k, c in enumerate(ode["lhs"]))
        for u, h in H.items():
            rhs = sum(by_name(c, values) * s**k for k, c in enumerate(ode["rhs"].get(u, [])))
            got = sympy.cancel(rhs / lhs)
            assert sympy.cancel(got - h) == 0, f"{y} from {u}: energy {got}, model {h}\n{sy.toml()}"
    check_against_model(sy, "energy route", tmp_path, result)


@settings(max_examples=fuzz_examples(6), suppress_health_check=SLOW)
@given(sy=networks(max_stores=6))
def test_reduce_route_gives_the_model_or_refuses(sy, tmp_path):
    sol, result = solve_by(sy, tmp_path, "reduce")
    if sol is None:
        return
    check_against_model(sy, "reduce route", tmp_path, result)


def test_the_refusals_are_the_documented_lines():
    """The refusals accepted above are the docs' own sentences (a refusal reworded in
    the code without the docs would otherwise pass unnoticed)."""
    docs = Path(__file__).resolve().parents[2] / "docs"
    text = " ".join(((docs / "routes.md").read_text() + (docs / "energy.md").read_text()).split())
    for sentence in (THERMAL, "impedances by inspection do not apply: ", REFUSALS["reduce"][0],
                     "an output the coordinates cannot express"):
        assert sentence in text, sentence
