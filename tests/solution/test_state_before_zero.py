"""The state at t = 0-: preloads, creeping dampers, symbolic values, and
what the sheet says about it. Expected answers are derived here by hand."""

from __future__ import annotations

import sympy
import pytest

from symdyn import problem_from_dict, solve
from symdyn.errors import ProblemError
from symdyn.presentation.writers.render import render_markdown

from conftest import assert_response

t = sympy.Symbol("t")
TIMES = [0.0, 0.3, 1.1, 2.5, 4.0]


def _series(shape, initial=None, outputs=("F_k", "x_k", "x_b")):
    # force source F on node 1, spring k from 1 to 2, damper b from 2 to ground
    return problem_from_dict({
        "title": "spring and damper in series",
        "parameters": {"k": 2, "b": 1, "F": 3},
        "element": [
            {"kind": "force_source", "name": "F", "nodes": ["g", "1"], "input": shape},
            {"kind": "spring", "name": "k", "nodes": ["1", "2"]},
            {"kind": "damper", "name": "b", "nodes": ["2", "g"]}],
        "initial": initial or {}, "solve": {"outputs": list(outputs)}})


def test_step_on_spring_damper_series():
    # node 1 has no mass: F_k = F for t > 0; the spring stretches at once by
    # F/k = 3/2; the damper creeps at F/b = 3
    sol = solve(_series("step"))
    assert_response(sol.output("F_k").response, lambda x: 3.0, TIMES[1:])
    assert_response(sol.output("x_k").response, lambda x: 1.5, TIMES[1:])
    assert_response(sol.output("x_b").response, lambda x: 3.0 * x, TIMES)


def test_constant_force_on_spring_damper_series():
    # a constant force was on before t = 0: the spring is already stretched
    # (displacements measured from 0-), nothing changes but the creep
    sol = solve(_series("constant"))
    assert_response(sol.output("F_k").response, lambda x: 3.0, TIMES)
    assert_response(sol.output("x_k").response, lambda x: 0.0, TIMES)
    assert_response(sol.output("x_b").response, lambda x: 3.0 * x, TIMES)


def test_damper_end_displaced_before_a_step():
    # the damper's end starts at x_b = 1 (from the unstretched configuration);
    # node 1 carries no mass, so at 0- the unloaded spring is unstretched:
    # x_k(0-) = 0, then x_k = 3/2 and x_b = 1 + 3 t
    sol = solve(_series("step", {"x_b": 1}))
    assert_response(sol.output("x_k").response, lambda x: 1.5, TIMES[1:])
    assert_response(sol.output("x_b").response, lambda x: 1 + 3.0 * x, TIMES)


def test_spring_stretched_with_nothing_holding_it_is_an_error():
    # x_k = 1 at 0- needs a force k * 1 = 2, but node 1 holds only the source,
    # which is zero before t = 0
    with pytest.raises(ProblemError, match=r"initial.*x_k"):
        solve(_series("step", {"x_k": 1}))


def _weight(params, initial, shape="constant"):
    return problem_from_dict({
        "title": "weight on a spring",
        "parameters": params,
        "element": [
            {"kind": "force_source", "name": "F", "nodes": ["g", "1"], "input": shape},
            {"kind": "mass", "name": "M", "nodes": ["1"]},
            {"kind": "spring", "name": "k", "nodes": ["1", "g"]},
            {"kind": "damper", "name": "b", "nodes": ["1", "g"]}],
        "initial": initial, "solve": {"outputs": ["x_M", "v_M", "F_k"]}})


def test_symbolic_weight_in_equilibrium_stays_at_rest():
    # a constant F on M, k, b: the steady state before t = 0 has F_k = F and
    # v_M = 0; with every parameter a symbol the response is still exact
    sol = solve(_weight({"M": "M", "k": "k", "b": "b", "F": "F"}, {}))
    assert sympy.simplify(sol.output("x_M").response_symbolic) == 0
    assert sympy.simplify(sol.output("v_M").response_symbolic) == 0
    F = next(s for s in sol.output("F_k").response_symbolic.free_symbols if s.name == "F")
    assert sympy.simplify(sol.output("F_k").response_symbolic - F) == 0


def test_kicked_weight_keeps_its_preload():
    # constant weight F = 10 held by k = 5 (preload 10), the mass kicked to
    # v_M(0-) = 1, M = 1, b = 2: x'' + 2 x' + 5 x = 0, x(0) = 0, x'(0) = 1, so
    # x = e^{-t} sin(2t) / 2 and F_k = 10 + 5 x
    sol = solve(_weight({"M": 1, "k": 5, "b": 2, "F": 10}, {"v_M": 1}))

    def x_m(x):
        return sympy.exp(-x) * sympy.sin(2 * x) / 2
    assert_response(sol.output("x_M").response, x_m, TIMES)
    assert_response(sol.output("F_k").response, lambda x: 10 + 5 * x_m(x), TIMES)


def test_free_mass_under_constant_force_needs_its_velocity():
    # no steady state exists before t = 0: the velocity must be given
    p = problem_from_dict({
        "title": "free mass", "parameters": {"M": 2, "F": 4},
        "element": [
            {"kind": "force_source", "name": "F", "nodes": ["g", "1"], "input": "constant"},
            {"kind": "mass", "name": "M", "nodes": ["1"]}],
        "solve": {"outputs": ["v_M"]}})
    with pytest.raises(ProblemError, match="v_M"):
        solve(p)
    p2 = problem_from_dict({
        "title": "free mass", "parameters": {"M": 2, "F": 4},
        "element": [
            {"kind": "force_source", "name": "F", "nodes": ["g", "1"], "input": "constant"},
            {"kind": "mass", "name": "M", "nodes": ["1"]}],
        "initial": {"v_M": 1}, "solve": {"outputs": ["v_M"]}})
    assert_response(solve(p2).output("v_M").response, lambda x: 1 + 2 * x, TIMES)


def test_sheet_says_where_the_state_comes_from(tmp_path):
    sol = solve(_weight({"M": 1, "k": 4, "b": 1, "F": 10}, {}))
    md = render_markdown(sol, None)[None]
    assert "steady state" in md
    assert r"F_{k}(0^-) = 10" in md
    # x_M's right-hand side vanishes for t > 0 because F is constant there
    assert "is constant for $t > 0$" in md
    assert "at rest at $0^-$" not in md
    series = solve(problem_from_dict({
        "title": "released", "parameters": {"M": 1, "k1": 2, "k2": 2, "F": 0},
        "element": [
            {"kind": "force_source", "name": "F", "nodes": ["g", "1"]},
            {"kind": "mass", "name": "M", "nodes": ["1"]},
            {"kind": "spring", "name": "k1", "nodes": ["1", "2"]},
            {"kind": "spring", "name": "k2", "nodes": ["2", "g"]}],
        "initial": {"x_M": 1}, "solve": {"outputs": ["x_M"]}}))
    md = render_markdown(series, None)[None]
    assert "unstretched configuration" in md
    assert "Node 2 carries no mass" in md
    assert "the input $F$ is zero" in md
