"""Issue #20, item 7: inputs that are no exponential polynomials, and
round-off zero roots.

An input such as ``1/(1+t)`` has no particular solution by undetermined
coefficients; its response is the convolution with the impulse response,
given in the special functions sympy knows where the integral has such a
form (here the exponential integral Ei), else computed numerically. Every
expected answer below is derived here: by hand (the convolution integral
done on paper) or by scipy's ``solve_ivp`` of the state equations written
out here.
"""

from __future__ import annotations

import functools
import json

import numpy as np
import pytest
import sympy
from scipy.integrate import solve_ivp
from scipy.special import expi          # Ei

from symdyn.cli import main
from symdyn.presentation.figures.sketch import sketch_data
from symdyn.model.problem import problem_from_dict
from symdyn.solution.solve import solve

T = sympy.Symbol("t")
TIMES = (0.1, 0.5, 1.3, 2.4, 4.0)


def _problem(expression, params, *, spring=False, outputs=("v_M",)):
    """A force source (input ``expression``) on a mass M with a damper b
    (and a spring k) to ground."""
    els = [{"kind": "force_source", "name": "F", "nodes": ["g", "1"], "input": "expression",
            "expression": expression},
           {"kind": "mass", "name": "M", "nodes": ["1"]},
           {"kind": "damper", "name": "b", "nodes": ["1", "g"]}]
    if spring:
        els.append({"kind": "spring", "name": "k", "nodes": ["1", "g"]})
    return problem_from_dict({"title": f"Input {expression}", "parameters": params,
                              "element": els, "solve": {"outputs": list(outputs)}})


@functools.lru_cache(maxsize=None)
def _solved(expression, spring=False, outputs=("v_M",), **params):
    return solve(_problem(expression, params, spring=spring, outputs=outputs))


def _values(y, times):
    """The engine's response at ``times``, through its own evaluator."""
    from symdyn.solution.response import derivative_values
    return np.array([row[0].real for row in derivative_values(y, 0, times)])


def _ivp(force, M, b, k=0.0, t_end=4.0, times=TIMES):
    """Hand-written state equations x' = v, M v' = F(t) - b v - k x, at rest at 0."""
    sol = solve_ivp(lambda s, z: [z[1], (force(s) - b * z[1] - k * z[0]) / M], (0, t_end),
                    [0.0, 0.0], t_eval=sorted(times), rtol=1e-11, atol=1e-13)
    return sol.y[0], sol.y[1]


# -- 1/(1+t): the exponential integral ---------------------------------------

def _v_first_order(x):
    # M v' + b v = 1/(1+t), M = 1, b = 2, v(0) = 0:
    # v = e^{-2t} int_0^t e^{2 tau}/(1 + tau) dtau = e^{-2(t+1)} (Ei(2(t+1)) - Ei(2))
    return np.exp(-2 * (x + 1)) * (expi(2 * (x + 1)) - expi(2))


def test_inverse_input_first_order_is_given_with_ei():
    out = _solved("1/(1+t)", M=1, b=2, F=1).output("v_M")
    assert out.response is not None and out.response.has(sympy.Ei)
    assert out.initial == [0]                                   # v(0+) = v(0-) = 0
    assert out.figures.initial_value == 0
    got = _values(out.response, TIMES)
    assert np.allclose(got, _v_first_order(np.array(TIMES)), rtol=1e-12, atol=1e-14)
    _, v = _ivp(lambda s: 1 / (1 + s), 1, 2)
    assert np.allclose(got, v, rtol=1e-8, atol=1e-10)
    assert {c.name for c in out.checks} >= {"ode_residual", "initial_conditions",
                                                "simulation", "symbolic_response"}
    assert all(c.passed for c in out.checks)
    # the symbolic route finds the same form: e^{-b(t+1)/M} (Ei(b(t+1)/M) - Ei(b/M)) / M
    M, b = sympy.symbols("M b", positive=True)
    sym = out.response_symbolic.xreplace({s: {"M": 1, "b": 2}[s.name]
                                          for s in out.response_symbolic.free_symbols
                                          if s.name in ("M", "b")})
    assert np.allclose(_values(sym, TIMES), _v_first_order(np.array(TIMES)), rtol=1e-12)


def test_inverse_input_sketch_samples_are_the_response():
    out = _solved("1/(1+t)", M=1, b=2, F=1).output("v_M")
    data = sketch_data(out)
    ts = np.array(data["t"])
    assert data["t_end"] == pytest.approx(2.5)                  # 5 time constants
    assert np.allclose(data["y"], _v_first_order(ts), rtol=1e-10, atol=1e-12)


def test_exponential_times_inverse_input():
    """e^{-t}/(1+t): sympy's expand writes it 1/(t e^t + e^t); by hand
    v = e^{-2t} int_0^t e^{tau}/(1 + tau) dtau = e^{-2t-1} (Ei(t+1) - Ei(1))."""
    out = _solved("exp(-t)/(1+t)", M=1, b=2, F=1).output("v_M")
    ts = np.array(TIMES)
    assert out.response.has(sympy.Ei)
    assert np.allclose(_values(out.response, TIMES),
                       np.exp(-2 * ts - 1) * (expi(ts + 1) - expi(1)), rtol=1e-12, atol=1e-14)


def test_removable_singularity_is_no_unbounded_input():
    """sin(t)/t is 1 at t = 0+ (a limit, not a value): a numeric response, not
    a refusal."""
    out = _solved("sin(t)/t", M=1, b=2, F=1).output("v_M")
    assert out.response is not None and out.initial == [0]
    _, v = _ivp(lambda s: np.sinc(s / np.pi), 1, 2)
    assert np.allclose(_values(out.response, TIMES), v, rtol=1e-8, atol=1e-10)


def test_second_order_inverse_input():
    # M x'' + b x' + k x = 1/(1+t), M = 1, b = 3, k = 2: h = e^{-t} - e^{-2t}, so
    # x = e^{-(t+1)} (Ei(t+1) - Ei(1)) - e^{-2(t+1)} (Ei(2(t+1)) - Ei(2)) and
    # v = x' = -e^{-(t+1)} (Ei(t+1) - Ei(1)) + 2 e^{-2(t+1)} (Ei(2(t+1)) - Ei(2))
    sol = _solved("1/(1+t)", spring=True, outputs=("x_M", "v_M"), M=1, b=3, k=2, F=1)
    ts = np.array(TIMES)
    a = np.exp(-(ts + 1)) * (expi(ts + 1) - expi(1))
    c = np.exp(-2 * (ts + 1)) * (expi(2 * (ts + 1)) - expi(2))
    x, v = sol.output("x_M"), sol.output("v_M")
    assert x.initial == [0, 0] and v.initial == [0, 1]          # v'(0+) = F(0+)/M = 1
    assert np.allclose(_values(x.response, TIMES), a - c, rtol=1e-11, atol=1e-14)
    assert np.allclose(_values(v.response, TIMES), -a + 2 * c, rtol=1e-11, atol=1e-14)
    xi, vi = _ivp(lambda s: 1 / (1 + s), 1, 3, 2)
    assert np.allclose(_values(x.response, TIMES), xi, rtol=1e-8, atol=1e-10)
    assert np.allclose(_values(v.response, TIMES), vi, rtol=1e-8, atol=1e-10)
    assert all(c.passed for o in (x, v) for c in o.checks)


def test_underdamped_with_complex_poles_of_the_input():
    """1/(1+t^2) on an underdamped system: Ei of complex arguments, on the
    branch the path of integration needs; against solve_ivp."""
    out = _solved("1/(1+t**2)", spring=True, outputs=("x_M",), M=1, b=1, k=4, F=1).output("x_M")
    assert isinstance(out.response, sympy.Expr) and out.response.has(sympy.Ei)
    xi, _ = _ivp(lambda s: 1 / (1 + s * s), 1, 1, 4)
    assert np.allclose(_values(out.response, TIMES), xi, rtol=1e-8, atol=1e-10)


def test_gaussian_input_is_given_with_erf():
    """What sympy does with exp(-t^2) cos(t): combined into e^{-t^2 +- i t}, the
    integral is an erf of complex argument; against solve_ivp."""
    out = _solved("exp(-t**2)*cos(t)", M=1, b=2, F=1).output("v_M")
    assert isinstance(out.response, sympy.Expr) and out.response.has(sympy.erf)
    _, v = _ivp(lambda s: np.exp(-s * s) * np.cos(s), 1, 2)
    assert np.allclose(_values(out.response, TIMES), v, rtol=1e-8, atol=1e-10)


# -- no special-function form: a numeric response ------------------------------

def test_numeric_response_when_no_form_is_found():
    """tanh(t): neither undetermined coefficients nor the integrator find a
    form; the response is the convolution computed numerically."""
    from symdyn.solution.response import NumericResponse
    out = _solved("tanh(t)", M=1, b=2, F=1).output("v_M")
    assert isinstance(out.response, NumericResponse)
    _, v = _ivp(np.tanh, 1, 2)
    assert np.allclose(_values(out.response, TIMES), v, rtol=1e-8, atol=1e-10)
    assert out.figures.initial_value == 0
    assert list(out.figures.time_constants) == [pytest.approx(0.5)]
    data = sketch_data(out)
    _, vs = _ivp(np.tanh, 1, 2, t_end=data["t_end"], times=data["t"])
    assert np.allclose(data["y"], vs, rtol=1e-7, atol=1e-9)
    assert all(c.passed for c in out.checks)
    assert "simulation" in {c.name for c in out.checks}


def test_numeric_response_second_order_with_input_derivative():
    """v_M of a mass-spring-damper: the right-hand side is dF/dt = sech^2 t,
    so the numeric response's derivatives need g(t) at the top order."""
    out = _solved("tanh(t)", spring=True, outputs=("v_M",), M=1, b=3, k=2, F=1).output("v_M")
    _, v = _ivp(np.tanh, 1, 3, 2)
    assert np.allclose(_values(out.response, TIMES), v, rtol=1e-8, atol=1e-10)
    assert all(c.passed for c in out.checks)


def test_unbounded_input_is_refused_with_its_reason(tmp_path, capsys):
    out = _solved("1/(2-t)", M=1, b=2, F=1).output("v_M")
    assert out.response is None and "unbounded at t = 2" in out.note
    path = tmp_path / "p.toml"
    path.write_text(_toml("1/(2-t)"))
    assert main(["solve", str(path)]) == 0
    text = capsys.readouterr().out
    assert "Not all parameters have values" not in text
    assert "No response is given" in text and "unbounded at t = 2" in text


# -- the sheet and the JSON --------------------------------------------------

def _toml(expression):
    return f'''title = "Force 1/(1+t)"
[parameters]
M = 1
b = 2
F = 1

[[element]]
kind = "force_source"
name = "F"
nodes = ["g", "1"]
input = "expression"
expression = "{expression}"

[[element]]
kind = "mass"
name = "M"
nodes = ["1"]

[[element]]
kind = "damper"
name = "b"
nodes = ["1", "g"]

[solve]
outputs = ["v_M"]
'''


def test_sheet_states_the_real_reason(tmp_path, capsys):
    path = tmp_path / "p.toml"
    path.write_text(_toml("1/(1+t)"))
    assert main(["solve", str(path)]) == 0
    text = capsys.readouterr().out
    assert "Not all parameters have values" not in text
    assert "It is not an exponential polynomial" in text
    assert "undetermined coefficients give no particular solution" in text
    assert "the exponential integral Ei" in text
    assert "\\operatorname{Ei}" in text
    assert "simulation: passed" in text and "ode residual: passed" in text
    assert "**Key figures**" in text


def test_sheet_of_a_numeric_response(tmp_path, capsys):
    path = tmp_path / "p.toml"
    path.write_text(_toml("tanh(t)"))
    assert main(["solve", str(path), "-o", str(tmp_path / "p.md")]) == 0
    text = (tmp_path / "p.md").read_text()
    assert "computed numerically" in text and "Here the integral is evaluated numerically" in text
    assert "\\int" in text
    assert (tmp_path / "p-v_M.svg").exists()                    # the sketch is drawn


def test_json_response_strings(tmp_path, capsys):
    path = tmp_path / "p.toml"
    path.write_text(_toml("1/(1+t)"))
    assert main(["solve", str(path), "--format", "json"]) == 0
    out = json.loads(capsys.readouterr().out)["outputs"][0]
    assert "Ei(" in out["response"] and "Ei(" in out["response_symbolic"]
    path.write_text(_toml("tanh(t)"))
    assert main(["solve", str(path), "--format", "json"]) == 0
    out = json.loads(capsys.readouterr().out)["outputs"][0]
    assert out["response"] is None and out["response_symbolic"] is None  # numeric only


# -- exact zero roots (round-off exponents) ------------------------------------

def _free_chain(damper):
    """Three free masses joined by springs (and a damper between the first
    two), a unit step force on the first; displacement of the last."""
    els = [{"kind": "force_source", "name": "F", "nodes": ["g", "1"], "input": "step"}]
    for i in (1, 2, 3):
        els.append({"kind": "mass", "name": f"M{i}", "nodes": [str(i)]})
    els += [{"kind": "spring", "name": "k1", "nodes": ["1", "2"]},
            {"kind": "spring", "name": "k2", "nodes": ["2", "3"]}]
    params = {"M1": 1, "M2": 2, "M3": 3, "k1": 5, "k2": 7, "F": 1}
    if damper:
        els.append({"kind": "damper", "name": "b", "nodes": ["1", "2"]})
        params["b"] = 1
    return problem_from_dict({"title": "free chain", "parameters": params, "element": els,
                              "solve": {"outputs": ["x_M3"]}})


def _chain_ivp(damper, times):
    """x1..x3, v1..v3 by hand: M_i v_i' = spring and damper forces."""
    M = np.array([1.0, 2.0, 3.0])
    b = 1.0 if damper else 0.0

    def f(s, z):
        x, v = z[:3], z[3:]
        f12 = 5 * (x[0] - x[1]) + b * (v[0] - v[1])
        f23 = 7 * (x[1] - x[2])
        return np.concatenate([v, [(1 - f12) / M[0], (f12 - f23) / M[1], f23 / M[2]]])
    return solve_ivp(f, (0, max(times)), np.zeros(6), t_eval=times, rtol=1e-11,
                     atol=1e-13).y[2]


def _exponent_floats(expr):
    return [abs(f) for g in expr.atoms(sympy.exp, sympy.cos, sympy.sin)
            for f in g.args[0].atoms(sympy.Float)]


@pytest.mark.parametrize("damper", [False, True], ids=["undamped", "damped"])
def test_zero_roots_are_exact(damper):
    """The characteristic polynomial is s^2 times a quartic with numeric
    roots: the zero root is exactly 0 (from the zero constant coefficients),
    undamped pairs have real part exactly 0, and no exponent is round-off
    (as exp(4.2e-112 t) was)."""
    out = solve(_free_chain(damper)).output("x_M3")
    roots = out.solution.roots
    assert not roots.exact
    assert (0, 2) in roots.real and all(r != 0 or r.is_Integer for r, _ in roots.real)
    if not damper:
        assert all(a == 0 and a.is_Integer for (a, _), _ in roots.pairs)
    assert all(f > 1e-10 for f in _exponent_floats(out.response))
    times = [0.5, 2.0, 5.0]
    assert np.allclose(_values(out.response, times), _chain_ivp(damper, times),
                       rtol=1e-8, atol=1e-10)


def test_char_roots_snap_round_off_real_parts():
    from symdyn.solution.response import char_roots
    r = char_roots([0, 3, 0, 5, 0, 1])          # s (s^4 + 5 s^2 + 3): two undamped pairs
    assert r.real == [(0, 1)]
    assert all(a == 0 and a.is_Integer for (a, _), _ in r.pairs)
    for (_, w), _ in r.pairs:                    # w^4 - 5 w^2 + 3 = 0
        assert abs(float(w) ** 4 - 5 * float(w) ** 2 + 3) < 1e-12


def test_check_response_against_a_numeric_response():
    """`symdyn check --response` on a problem whose response is only numeric
    compares values (it crashed on the numeric response)."""
    from symdyn.checker.response import check_response
    verdict = check_response(_problem("tanh(t)", {"M": 1, "b": 2, "F": 1}), "v_M", "t**2/2")
    assert [f.kind for f in verdict.findings] == ["value"]


def test_exponential_integral_on_the_other_side_of_its_cut():
    """1/(4+(t-3)^2) on an underdamped system: for some modes the path of
    z = c (tau - p) crosses Ei's branch cut, and -E1(-z) is used instead;
    against solve_ivp."""
    out = _solved("1/(4+(t-3)**2)", spring=True, outputs=("x_M",), M=1, b=1, k=4,
                  F=1).output("x_M")
    assert isinstance(out.response, sympy.Expr)
    assert "E1" in out.solution.convolution.functions
    times = (0.5, 2.0, 4.0, 7.0)
    xi, _ = _ivp(lambda s: 1 / (4 + (s - 3) ** 2), 1, 1, 4, t_end=7.0, times=times)
    assert np.allclose(_values(out.response, times), xi, rtol=1e-8, atol=1e-10)
