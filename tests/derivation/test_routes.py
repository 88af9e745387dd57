"""Issue #13 §1: the elimination is shown. Each route's result is checked
against equations derived by hand here (not against the engine)."""

from pathlib import Path

import pytest
import sympy

from symdyn.derivation.analysis import analyze
from symdyn.derivation.routes import (D, SubstitutionRoute, _check_against_ode,
                                      elimination_route)
from symdyn.errors import VerificationError
from symdyn.model.problem import load_problem
from conftest import EXAMPLE_NAMES

EX = Path(__file__).resolve().parents[2] / "examples"


def _route(example, output):
    an = analyze(load_problem(EX / f"{example}.toml"))
    return an, elimination_route(an, output)


def _sym(*names):
    return sympy.symbols(names, positive=True)


def test_substitution_of_the_bar_problem_by_hand():
    """PS3 problem 4: F = F_b1 + F_K, F_b1 = b1 v1, D F_K = K (v1 - v2),
    F_K = b2 v2. Eliminating v1, v2 and F_K by hand gives
    (b1 b2 D + K (b1 + b2)) F_b1 = b1 (b2 D + K) F."""
    an, r = _route("ps3/problem4", "F_b1")
    assert r.kind == "substitution"
    b1, b2, K = _sym("b1", "b2", "K")
    F, Fb1 = sympy.Symbol("F"), sympy.Symbol("F_b1")
    lhs = sympy.expand(r.final.lhs).coeff(Fb1)
    rhs = sympy.expand(r.final.rhs).coeff(F)
    expected_l, expected_r = b1 * b2 * D + K * (b1 + b2), b1 * (b2 * D + K)
    assert sympy.expand(lhs * expected_r - rhs * expected_l) == 0
    # each step removes one primary variable, naming the equation it uses
    assert [s.removes for s in r.steps] == ["v_b1", "v_b2", "F_K"]
    assert r.steps[0].pivot == "b1" and r.steps[0].into == ("K",)
    assert all(s.result for s in r.steps)
    # the intermediate equation after removing v1 and v2: (b1 b2 D + K b1 + K b2) F_K = K b2 F
    (label, eq), = r.steps[1].result
    FK = sympy.Symbol("F_K")
    assert sympy.expand(sympy.expand(eq.lhs).coeff(FK) * K * b2
                        - sympy.expand(eq.rhs).coeff(F) * (b1 * b2 * D + K * b1 + K * b2)) == 0


def test_a_displacement_by_substitution_cancels_the_integrator():
    """Shock absorber: m D v + b v + k x = f with D x = v gives
    (m D^2 + b D + k) x = f."""
    an, r = _route("mechanical/shock_absorber", "x_m")
    m, b, k = _sym("m", "b", "k")
    x, f = sympy.Symbol("x_m"), sympy.Symbol("f")
    lhs = sympy.expand(r.final.lhs).coeff(x)
    rhs = sympy.expand(r.final.rhs).coeff(f)
    assert sympy.expand(lhs * 1 - rhs * (m * D ** 2 + b * D + k)) == 0


def test_nise_two_dof_in_nise_form():
    """Nise Example 2.17: X2/F = (fv3 s + K2) / Delta, Delta =
    [M1 s^2 + (fv1+fv3) s + (K1+K2)][M2 s^2 + (fv2+fv3) s + (K2+K3)] - (fv3 s + K2)^2."""
    an, r = _route("mechanical/nise_2dof", "x_M2")
    assert r.kind == "impedances"
    s = sympy.Symbol("s")
    M1, M2, K1, K2, K3, fv1, fv2, fv3 = _sym("M1", "M2", "K1", "K2", "K3", "fv1", "fv2", "fv3")
    f = sympy.Symbol("f")
    Delta = (M1 * s ** 2 + (fv1 + fv3) * s + K1 + K2) * (M2 * s ** 2 + (fv2 + fv3) * s + K2 + K3) \
        - (fv3 * s + K2) ** 2
    assert sympy.expand(r.denominator - Delta) == 0
    assert sympy.expand(r.numerator - (fv3 * s + K2) * f) == 0
    # the rule: diagonal = sum of impedances on that motion, off-diagonal = minus those between
    assert sympy.expand(r.Z[0, 1] + (fv3 * s + K2)) == 0
    assert sympy.expand(r.Z[0, 0] - (M1 * s ** 2 + (fv1 + fv3) * s + K1 + K2)) == 0
    assert r.motions == ("x_M1", "x_M2") and r.index == 1


def test_a_larger_system_is_shown_by_its_determinants():
    an, r = _route("mechanical/quarter_car", "x_m2")
    assert r.kind == "determinants"
    # the cofactor expansion along the chosen row sums to the determinant
    Mx, _ = an.system.matrix()
    Mx = Mx.subs(an.system.s, D)
    total = sum(sign * entry * minor for sign, entry, minor in r.expansion)
    assert sympy.expand(total - Mx.det(method="berkowitz")) == 0
    assert r.det_terms == len(sympy.Add.make_args(sympy.expand(r.det)))


@pytest.mark.parametrize("example", EXAMPLE_NAMES)
def test_every_example_has_a_route_that_leads_to_its_ode(example):
    an = analyze(load_problem(EX / f"{example}.toml"))
    for name in an.outputs:
        elimination_route(an, name)          # raises if the route and the ODE disagree


def test_a_route_that_does_not_lead_to_the_ode_is_refused():
    an, r = _route("ps3/problem1", "v_M")
    M, b = _sym("M", "b")
    wrong = SubstitutionRoute(output="v_M", equations=r.equations, steps=r.steps,
                              final=sympy.Eq((M * D + 2 * b) * sympy.Symbol("v_M"),
                                             sympy.Symbol("F"), evaluate=False))
    with pytest.raises(VerificationError, match="does not lead"):
        _check_against_ode(wrong, an.output("v_M"), an)


def test_the_sheet_shows_each_step():
    from symdyn.presentation.writers.render import render_markdown
    from symdyn.solution.solve import solve
    md = render_markdown(solve(load_problem(EX / "ps3/problem4.toml")), None)[None]
    assert "Elimination for $F_{b_{1}}$, by substitution." in md
    assert "Equation (a) gives $v_{b_{1}}$; put into (b)" in md
    assert r"\text{(e, from (a), (b))}" in md            # each new equation names its sources
    md = render_markdown(solve(load_problem(EX / "mechanical/nise_2dof.toml")), None)[None]
    assert "by impedances." in md and r"\Delta(s) &=" in md
    assert r"- \left(K_{2} + f_{v3} s\right)^{2}" in md   # Nise's form: minus the coupling squared


def test_the_steps_are_the_same_whatever_the_hash_seed(tmp_path):
    """A sheet is the same on every run: an equation's sign once followed a
    set's order (PYTHONHASHSEED), and the committed sheet went stale."""
    import os
    import subprocess
    import sys
    outs = []
    for seed in ("1", "7"):
        env = dict(os.environ, PYTHONHASHSEED=seed)
        outs.append(subprocess.run([sys.executable, "-m", "symdyn", "solve",
                                    str(EX / "mechanical/dependent_series_springs.toml"), "-q"],
                                   capture_output=True, text=True, env=env, check=True).stdout)
    assert outs[0] == outs[1]
