"""Issue #28 §1: the energy method (Lagrange's equations) as a route of its own.

Each test derives its answer by hand from the physics (the energies, the
Lagrangian, the equations of motion, Cramer's rule), never from the engine;
the parity test runs the route on every example and asserts agreement with
the linear-graph route or a clean one-line refusal."""

from pathlib import Path

import pytest
import sympy

from symdyn.cli import main
from symdyn.derivation.analysis import analyze
from symdyn.derivation.methods.energy import energy_route
from symdyn.derivation.graph import build_graph
from symdyn.derivation.methods.lagrange import mechanics_check, output_odes
from symdyn.errors import ProblemError, RouteError, SymdynError
from symdyn.model.elements import t
from symdyn.model.problem import load_problem, problem_from_dict
from symdyn.solution.solve import solve

EX = Path(__file__).resolve().parents[2] / "examples"


def _el(kind, name, nodes, **kw):
    return {"kind": kind, "name": name, "nodes": nodes, **kw}


def _route(problem):
    route = energy_route(problem, build_graph(problem))
    return route


def _syms(problem, names):
    """The problem's own symbols (with the assumptions the reader gives them)."""
    return [problem.symbols[n] for n in names.split()]


def _poly(coeffs, s):
    return sum((c * s**k for k, c in enumerate(coeffs)), sympy.Integer(0))


def _proportional(a, b, s):
    """a = c b for a nonzero c free of s."""
    r = sympy.cancel(sympy.expand(a) / sympy.expand(b))
    return r != 0 and not r.has(s)


CHAIN = problem_from_dict({"element": [
    _el("force_source", "F", ["g", "1"], input="step"),
    _el("mass", "M1", ["1"]), _el("spring", "k1", ["1", "g"]), _el("spring", "k2", ["1", "2"]),
    _el("mass", "M2", ["2"]), _el("damper", "b", ["2", "g"])],
    "solve": {"outputs": ["x_M2", "v_M1"]}})


def test_two_mass_chain_by_lagrange_by_hand():
    """T = M1 x1'^2/2 + M2 x2'^2/2, V = k1 x1^2/2 + k2 (x1 - x2)^2/2,
    D = b x2'^2/2, Q1 = F: Lagrange gives M1 x1'' + (k1 + k2) x1 - k2 x2 = F and
    M2 x2'' + b x2' + k2 x2 - k2 x1 = 0; Cramer's rule gives
    [(M1 s^2 + k1 + k2)(M2 s^2 + b s + k2) - k2^2] X2 = k2 F."""
    M1, M2, k1, k2, b = _syms(CHAIN, "M1 M2 k1 k2 b")
    s = sympy.Symbol("s")
    r = _route(CHAIN)
    x1, x2 = r.q
    F = r.inputs["F"]
    d = sympy.diff
    assert sympy.expand(r.T - (M1 * d(x1, t)**2 + M2 * d(x2, t)**2) / 2) == 0
    assert sympy.expand(r.V - (k1 * x1**2 + k2 * (x1 - x2)**2) / 2) == 0
    assert sympy.expand(r.D - b * d(x2, t)**2 / 2) == 0
    hand = [M1 * d(x1, t, 2) + (k1 + k2) * x1 - k2 * x2 - F,
            M2 * d(x2, t, 2) + b * d(x2, t) + k2 * x2 - k2 * x1]
    for eq, h in zip(r.equations, hand):
        assert sympy.expand(eq.motion.lhs - eq.motion.rhs - h) == 0
    assert r.forces == {x1: F, x2: 0}
    output_odes(r, analyze(CHAIN))
    ode = r.outputs["x_M2"]
    delta = (M1 * s**2 + k1 + k2) * (M2 * s**2 + b * s + k2) - k2**2
    assert _proportional(_poly(ode.lhs, s), delta, s)
    ratio = sympy.cancel(_poly(ode.lhs, s) / sympy.expand(delta))
    assert sympy.expand(_poly(ode.rhs["F"], s) - ratio * k2) == 0
    # v_M1 = x1': (M2 s^2 + b s + k2) s F / delta
    v = r.outputs["v_M1"]
    assert sympy.expand(_poly(v.lhs, s) * (M2 * s**2 + b * s + k2) * s
                        - _poly(v.rhs["F"], s) * delta) == 0
    assert "LagrangesMethod" in mechanics_check(r)


def test_pendulum_by_energy_by_hand():
    """V = m g l (1 - cos theta), T = m l^2 theta'^2 / 2, D = B theta'^2 / 2:
    m l^2 theta'' + B theta' + m g l sin theta = 0 (J = m l^2), the nonlinear
    engine's state equations follow from it."""
    from symdyn.nonlinear.energymatch import energy_for_nonlinear
    from symdyn.nonlinear.equations import nonlinear_model
    p = load_problem(EX / "nonlinear/pendulum.toml")
    r = energy_for_nonlinear(p, nonlinear_model(p))
    m, g, l, B, J = _syms(p, "m g l B J")
    (th,) = r.q
    assert sympy.simplify(r.V - m * g * l * (1 - sympy.cos(th))) == 0
    hand = m * l**2 * sympy.diff(th, t, 2) + B * sympy.diff(th, t) + m * g * l * sympy.sin(th)
    eom = r.equations[0].motion
    assert sympy.simplify((eom.lhs - eom.rhs).subs(J, m * l**2) - hand) == 0
    assert "state equations" in r.agreement


def test_a_velocity_source_prescribes_its_node():
    """V_s drives node 1; a spring k joins it to the mass M at node 2:
    x1 = x_Vs (eliminated), M x2'' + k x2 = k x_Vs, so with x_Vs = Vs/s,
    (M s^2 + k) v_M = k Vs."""
    p = problem_from_dict({"element": [
        _el("velocity_source", "Vs", ["g", "1"], input="step"),
        _el("spring", "k", ["1", "2"]), _el("mass", "M", ["2"])],
        "solve": {"outputs": ["v_M", "F_Vs"]}})
    r = _route(p)
    M, k = _syms(p, "M k")
    s = sympy.Symbol("s")
    assert len(r.q) == 1 and r.constraints[0].element == "Vs"
    (x2,) = r.q
    w = r.prescribed["Vs"]
    eom = r.equations[0].motion
    assert sympy.expand(eom.lhs - eom.rhs - (M * sympy.diff(x2, t, 2) + k * x2 - k * w)) == 0
    output_odes(r, analyze(p))
    ode = r.outputs["v_M"]
    ratio = sympy.cancel(_poly(ode.lhs, s) / (M * s**2 + k))
    assert not ratio.has(s) and sympy.expand(_poly(ode.rhs["Vs"], s) - ratio * k) == 0
    # the source's force is the spring's: (M s^2 + k) F = k M s^2 ... F_Vs = k (x_Vs - x2)
    f = r.outputs["F_Vs"]
    ratio = sympy.cancel(_poly(f.lhs, s) / (M * s**2 + k))
    assert sympy.expand(_poly(f.rhs["Vs"], s) - ratio * k * M * s) == 0


def test_a_lever_is_a_constraint_and_the_ode_agrees():
    """The lever ties x2 = -(l2/l1) x1: one coordinate, with
    (M1 + M2 (l2/l1)^2) x1'' + b (l2/l1)^2 x1' + k (l2/l1)^2 x1 = F."""
    p = load_problem(EX / "two-ports/lever_two_masses.toml")
    r = _route(p)
    M1, M2, k, b, l1, l2 = _syms(p, "M1 M2 k b l1 l2")
    (x1,) = r.q
    n2 = (l2 / l1)**2
    hand = (M1 + M2 * n2) * sympy.diff(x1, t, 2) + b * n2 * sympy.diff(x1, t) + k * n2 * x1 \
        - r.inputs["F"]
    eom = r.equations[0].motion
    assert sympy.simplify(eom.lhs - eom.rhs - hand) == 0


def test_the_shortcut_for_one_conservative_coordinate():
    """J theta'' + K theta = Td from d/dt(J theta'^2/2 + K theta^2/2) = Td theta'."""
    p = load_problem(EX / "routes/energy_torsional_oscillator.toml")
    r = _route(p)
    J, K = _syms(p, "J K")
    (th,) = r.q
    sc = r.shortcut
    assert sc is not None
    assert sympy.expand(sc["motion"].lhs - sc["motion"].rhs
                        - (J * sympy.diff(th, t, 2) + K * th - r.inputs["Td"])) == 0
    assert _route(CHAIN).shortcut is None          # two coordinates and a damper


def _examples():
    return sorted(p for p in EX.rglob("*.toml") if p.name != "index.toml"
                  and "course" not in p.parts)


@pytest.mark.parametrize("path", _examples(), ids=lambda p: str(p.relative_to(EX)))
def test_energy_route_agrees_with_the_graph_route_on_every_example(path):
    """Every example: the energy route's ODE equals the graph route's up to a
    nonzero factor (a nonlinear one: its state equations follow), or the
    route refuses it in one line (a thermal network, dry friction, an ill-posed
    problem)."""
    p = load_problem(path)
    try:
        route = _route(p)
    except RouteError as exc:
        text = str(exc)
        assert "\n" not in text and "does not apply" in text
        assert any(el.domain.name == "thermal" or "friction" in el.kind
                   for el in p.elements if not el.is_two_port)
        return
    except ProblemError as exc:             # ill-posed: refused before any route
        assert "invalid" in path.parts and "\n" not in str(exc)
        return
    if p.nonlinear:
        from symdyn.nonlinear.energymatch import state_agreement
        from symdyn.nonlinear.equations import nonlinear_model
        assert "follow" in state_agreement(route, nonlinear_model(p))
        return
    an = analyze(p)
    outs = output_odes(route, an)
    assert set(outs) == set(an.outputs)
    for o in outs.values():
        assert o.factor != 0 and not o.factor.free_symbols & {sympy.Symbol("s")}


def test_different_odes_fail_loudly(monkeypatch):
    """A graph-route ODE that differs from the energy route's is a VerificationError."""
    from symdyn.derivation.methods import lagrange
    from symdyn.errors import VerificationError
    r = _route(CHAIN)
    an = analyze(CHAIN)
    ode = an.outputs["x_M2"].ode
    wrong = dict(ode.rhs)
    wrong["F"] = [2 * c for c in wrong["F"]]
    monkeypatch.setattr(type(ode), "rhs", property(lambda self: wrong))
    with pytest.raises(VerificationError, match="different ODEs"):
        lagrange.output_odes(r, an)


@pytest.mark.parametrize("example, why", [
    ("domains/thermal_wall.toml", "thermal network stores no energy of motion"),
    ("nonlinear/coulomb_oscillator.toml", "dry friction"),
])
def test_refused_in_one_line_without_a_partial_file(tmp_path, capsys, example, why):
    out = tmp_path / "sheet.md"
    assert main(["solve", str(EX / example), "--method", "energy", "-o", str(out)]) == 1
    err = capsys.readouterr().err.strip()
    assert why in err and "\n" not in err
    assert not out.exists()


def test_solve_with_method_energy_keeps_the_textbook_response():
    """The response is the textbook route's; the route rides along."""
    sol = solve(CHAIN, method="energy")
    assert sol.energy is not None and set(sol.energy.outputs) == {"x_M2", "v_M1"}
    assert solve(CHAIN).energy is None


def test_unknown_method_is_refused():
    with pytest.raises(ValueError):
        solve(CHAIN, method="lagrangian")
    assert issubclass(RouteError, SymdynError)


def test_a_disagreement_fails_the_command_loudly_without_a_file(tmp_path, capsys, monkeypatch):
    """`solve --method energy` where the routes' ODEs differ (the graph route's
    forcing doubled here, as a bug would): exit 1, the message says the two
    routes differ, and no sheet is written."""
    from symdyn.derivation.methods import lagrange
    real = lagrange._agreement

    def doubled(problem, name, e_lhs, e_rhs, g_lhs, g_rhs, s):
        return real(problem, name, e_lhs, e_rhs, g_lhs, {u: 2 * p for u, p in g_rhs.items()}, s)
    monkeypatch.setattr(lagrange, "_agreement", doubled)
    out = tmp_path / "chain.md"
    code = main(["solve", str(EX / "routes/energy_two_mass_chain.toml"), "--method", "energy",
                 "-o", str(out)])
    err = capsys.readouterr().err
    assert code == 1 and "give different ODEs for x_M2" in err and "\n" not in err.strip()
    assert not out.exists()
