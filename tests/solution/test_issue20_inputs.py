"""Issue #20: input the engine refused or misread.

Every expected answer below is derived here from the physics, by hand or by
integrating hand-written state equations with scipy; none is taken from
symdyn's output.

1. Values that are no ratio of polynomials in the parameters (roots,
   exponentials) are constants of the ODE.
   Mass M, spring k and damper b = 2 sqrt(k M) on node 1, force F on it:
   M v'' + b v' + k v = F' and M x'' + b x' + k x = F, characteristic
   polynomial M (s + w)^2 with w = sqrt(k/M) (critical damping). With
   M, k, F = 1, 4, 1 (w = 2):
   * impulse of area F: v(0+) = F/M = 1, x(0+) = 0, so x = A t e^{-2t} with
     x'(0+) = 1: x = t e^{-2t}, v = x' = (1 - 2t) e^{-2t};
     symbolically x = (F/M) t e^{-w t}, v = (F/M)(1 - w t) e^{-w t};
   * step F: x = F/k + (C1 + C2 t) e^{-2t} with x(0) = x'(0) = 0:
     x = 1/4 - (1/4 + t/2) e^{-2t}, v = t e^{-2t}.
2. A branch whose two nodes are one node (after the aliases 0 and ground of
   g) is refused, as is a two-port port on one node.
3. ``t`` is the time: no parameter or element may be called t.
4. ``symdyn check`` reads the D operator (D = d/dt) unless the problem
   declares a symbol D.
5. Messages name a two-port as the problem file writes it, never one of its
   port branches.
"""

from __future__ import annotations

import json
import math

import pytest
import sympy as sp
from scipy.integrate import solve_ivp

import symdyn
from symdyn.checker.ode import check_ode
from symdyn.cli import main
from symdyn.errors import IllPosedError, ProblemError, TopologyError
from symdyn.model.problem import problem_from_dict

try:
    from conftest import assert_ode, assert_response, parse, subs_by_name
except ImportError:  # tests imported as a package
    from .conftest import assert_ode, assert_response, parse, subs_by_name  # type: ignore

TIMES = [0.05, 0.3, 0.8, 1.5, 2.5, 4.0]


def _simulate(f, y0, times, args=()):
    """Integrate hand-written state equations y' = f(t, y)."""
    sol = solve_ivp(f, (0.0, max(times)), y0, t_eval=sorted(times), args=args,
                    rtol=1e-11, atol=1e-13, method="LSODA")
    assert sol.success
    return dict(zip(sorted(times), sol.y.T))


def _critical(shape="impulse", values=True, b="2*sqrt(k*M)"):
    params = {"M": 1, "k": 4, "F": 1} if values else {"M": "M", "k": "k", "F": "F"}
    return {"title": "Critically damped", "parameters": params, "element": [
        {"kind": "force_source", "name": "F", "nodes": ["g", "1"], "input": shape},
        {"kind": "mass", "name": "M", "nodes": ["1"]},
        {"kind": "spring", "name": "k", "nodes": ["1", "g"]},
        {"kind": "damper", "name": "b", "nodes": ["1", "g"], "value": b}],
        "solve": {"outputs": ["v_M", "x_M"]}}


def _toml(data):
    """A problem dict as TOML text (flat values, [[element]] tables)."""
    def val(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, (int, float)):
            return repr(v)
        if isinstance(v, list):
            return "[" + ", ".join(val(x) for x in v) + "]"
        return json.dumps(v)
    lines = [f"title = {val(data.get('title', 'p'))}", "[parameters]"]
    lines += [f"{k} = {val(v)}" for k, v in data.get("parameters", {}).items()]
    for el in data["element"]:
        lines.append("[[element]]")
        lines += [f"{k} = {val(v)}" for k, v in el.items()]
    lines += ["[solve]", f"outputs = {val(data['solve']['outputs'])}"]
    return "\n".join(lines) + "\n"


def _file(tmp_path, data, name="p.toml"):
    path = tmp_path / name
    path.write_text(_toml(data))
    return path


# --- 1. values that are no polynomials ------------------------------------------------

def _msd(t, y, M, b, k):
    """x' = v, M v' = F - b v - k x with F = 0 for t > 0 (state equations by hand)."""
    x, v = y
    return [v, (-b * v - k * x) / M]


def test_critical_damping_impulse_response():
    sol = symdyn.solve(problem_from_dict(_critical("impulse")))
    # by hand: v = (1 - 2t) e^{-2t}, x = t e^{-2t}
    assert_response(sol.output("v_M").response, lambda t: (1 - 2 * t) * math.exp(-2 * t), TIMES)
    assert_response(sol.output("x_M").response, lambda t: t * math.exp(-2 * t), TIMES)
    # independently: the impulse F gives v(0+) = F/M = 1, then free motion
    sim = _simulate(_msd, [0.0, 1.0], TIMES, args=(1.0, 4.0, 4.0))
    assert_response(sol.output("v_M").response, lambda t: sim[t][1], TIMES, rtol=1e-7)
    # the ODE in the symbols: M v'' + 2 sqrt(k M) v' + k v = F'
    assert_ode(sol.output("v_M").ode, ["k", "2*sqrt(k*M)", "M"], {"F": ["0", "1"]})
    assert_ode(sol.output("x_M").ode, ["k", "2*sqrt(k*M)", "M"], {"F": ["1"]})
    # symbolically: v = (F/M)(1 - w t) e^{-w t}, w = sqrt(k/M)
    for values in ({"M": 1, "k": 4, "F": 1}, {"M": 3, "k": 5, "F": 2}):
        w = math.sqrt(values["k"] / values["M"])
        a = values["F"] / values["M"]
        assert_response(sol.output("v_M").response_symbolic,
                        lambda t: a * (1 - w * t) * math.exp(-w * t), TIMES, values=values)
        assert_response(sol.output("x_M").response_symbolic,
                        lambda t: a * t * math.exp(-w * t), TIMES, values=values)


def test_critical_damping_step_response():
    sol = symdyn.solve(problem_from_dict(_critical("step")))
    assert_response(sol.output("x_M").response,
                    lambda t: 0.25 - (0.25 + t / 2) * math.exp(-2 * t), TIMES)
    assert_response(sol.output("v_M").response, lambda t: t * math.exp(-2 * t), TIMES)


def test_critical_damping_symbolic_only():
    sol = symdyn.solve(problem_from_dict(_critical("impulse", values=False)))
    out = sol.output("v_M")
    assert out.response is None           # no numbers to give
    assert_ode(out.ode, ["k", "2*sqrt(k*M)", "M"], {"F": ["0", "1"]})
    values = {"M": 2, "k": 7, "F": 3}
    w, a = math.sqrt(7 / 2), 3 / 2
    assert_response(out.response_symbolic, lambda t: a * (1 - w * t) * math.exp(-w * t),
                    TIMES, values=values)


@pytest.mark.parametrize("fmt", ["md", "json", "tex"])
def test_critical_damping_every_format(tmp_path, fmt):
    path = _file(tmp_path, _critical("impulse"))
    out = tmp_path / f"sheet.{fmt}"
    assert main(["solve", str(path), "-o", str(out)]) == 0
    text = out.read_text()
    if fmt == "json":
        data = json.loads(text)
        v = next(o for o in data["outputs"] if o["variable"] == "v_M")
        assert_ode(v["ode"], ["k", "2*sqrt(k*M)", "M"], {"F": ["0", "1"]})
        assert_response(v["response"], lambda t: (1 - 2 * t) * math.exp(-2 * t), TIMES)
    else:
        assert "sqrt" in text


@pytest.mark.parametrize("ode, code", [
    ("M*v_M'' + 2*sqrt(M*k)*v_M' + k*v_M = F'", 0),
    ("v_M'' + 4*v_M' + 4*v_M = F'", 0),
    ("M*v_M'' + 2*sqrt(M)*v_M' + k*v_M = F'", 1),
    ("v_M'' + 2*v_M' + 4*v_M = F'", 1),
])
def test_critical_damping_check(tmp_path, capsys, ode, code):
    path = _file(tmp_path, _critical("impulse"))
    assert main(["check", str(path), "--output", "v_M", "--ode", ode]) == code
    assert ("incorrect" in capsys.readouterr().out) == bool(code)
    sym = _file(tmp_path, _critical("impulse", values=False), "sym.toml")
    if "4*v_M'" not in ode and "2*v_M'" not in ode:
        assert main(["check", str(sym), "--output", "v_M", "--ode", ode]) == code


def test_root_of_a_ratio():
    """b = sqrt(k/M): M x'' + sqrt(k/M) x' + k x = F; with M, k, F = 2, 3, 1 the
    step response against the state equations integrated."""
    data = _critical("step", b="sqrt(k/M)")
    data["parameters"] = {"M": 2, "k": 3, "F": 1}
    sol = symdyn.solve(problem_from_dict(data))
    assert_ode(sol.output("x_M").ode, ["k", "sqrt(k/M)", "M"], {"F": ["1"]})
    b = math.sqrt(3 / 2)

    def forced(t, y):
        x, v = y
        return [v, (1.0 - b * v - 3.0 * x) / 2.0]
    sim = _simulate(forced, [0.0, 0.0], TIMES)
    assert_response(sol.output("x_M").response, lambda t: sim[t][0], TIMES, rtol=1e-7)
    assert_response(sol.output("v_M").response, lambda t: sim[t][1], TIMES, rtol=1e-7)


def test_exponential_of_a_parameter():
    """R = exp(a) in an RC circuit: R C v_C' + v_C = V, v_C = V (1 - e^{-t/(R C)})."""
    data = {"parameters": {"a": "1/2", "C": 2, "V": 3}, "element": [
        {"kind": "voltage_source", "name": "V", "nodes": ["g", "1"], "input": "step"},
        {"kind": "resistor", "name": "R", "nodes": ["1", "2"], "value": "exp(a)"},
        {"kind": "capacitor", "name": "C", "nodes": ["2"]}], "solve": {"outputs": ["v_C"]}}
    sol = symdyn.solve(problem_from_dict(data))
    out = sol.output("v_C")
    assert_ode(out.ode, ["1", "exp(a)*C"], {"V": ["1"]})
    tau = math.exp(0.5) * 2
    assert_response(out.response, lambda t: 3 * (1 - math.exp(-t / tau)), TIMES)
    values = {"a": 1, "C": 1, "V": 1}
    assert_response(out.response_symbolic, lambda t: 1 - math.exp(-t / math.e), TIMES,
                    values=values)
    assert not check_ode(problem_from_dict(data), "v_C", "exp(a)*C*v_C' + v_C = V").findings


def test_root_in_a_two_port_modulus():
    """A transformer of modulus n' = sqrt(n M1) between M1 (with the force F) and
    M2, b. By hand: M1 v1' = F - f1, v2 = n' v1, f1 = -n' f2, f2 = -(M2 v2' + b v2):
    (M1 + n'^2 M2) v2' + n'^2 b v2 = n' F, n'^2 = n M1."""
    data = {"parameters": {"M1": 1, "M2": 2, "b": 3, "F": 1, "n": 2}, "element": [
        {"kind": "force_source", "name": "F", "nodes": ["g", "1"], "input": "step"},
        {"kind": "mass", "name": "M1", "nodes": ["1"]},
        {"kind": "transformer", "name": "T1", "nodes": ["1", "g", "2", "g"],
         "modulus": "sqrt(n*M1)"},
        {"kind": "mass", "name": "M2", "nodes": ["2"]},
        {"kind": "damper", "name": "b", "nodes": ["2", "g"]}],
        "solve": {"outputs": ["v_M2", "v_M1"]}}
    sol = symdyn.solve(problem_from_dict(data))
    assert_ode(sol.output("v_M2").ode, ["n*M1*b", "M1 + n*M1*M2"], {"F": ["sqrt(n*M1)"]})
    # with numbers: 5 v2' + 6 v2 = sqrt(2): v2 = sqrt(2)/6 (1 - e^{-6t/5}), v1 = v2/sqrt(2)
    assert_response(sol.output("v_M2").response,
                    lambda t: math.sqrt(2) / 6 * (1 - math.exp(-1.2 * t)), TIMES)
    assert_response(sol.output("v_M1").response,
                    lambda t: (1 - math.exp(-1.2 * t)) / 6, TIMES)


@pytest.mark.parametrize("b", ["sqrt(k + M)", "M**(1/3) + sqrt(M)", "sqrt(2*M)"])
def test_other_shapes_against_simulation(b):
    """Any value: M x'' + b x' + k x = F, the step response integrated."""
    data = _critical("step", b=b)
    data["parameters"] = {"M": 2, "k": 3, "F": 1}
    sol = symdyn.solve(problem_from_dict(data))
    bv = float(subs_by_name(parse(b), {"k": 3, "M": 2}))
    assert_ode(sol.output("x_M").ode, ["k", b, "M"], {"F": ["1"]})

    def forced(t, y):
        x, v = y
        return [v, (1.0 - bv * v - 3.0 * x) / 2.0]
    sim = _simulate(forced, [0.0, 0.0], TIMES)
    assert_response(sol.output("x_M").response, lambda t: sim[t][0], TIMES, rtol=1e-7)


def test_a_double_root_with_irrational_coefficients():
    """(sqrt(a) s + sqrt(b))^2 = a s^2 + 2 sqrt(a b) s + b has the double root
    -sqrt(b/a), even where factoring over the coefficients' domain misses the
    square (the generic values the symbolic response is checked at)."""
    from symdyn.solution.response import char_roots
    a, b = sp.Rational(28, 11), sp.Rational(29, 5)
    roots = char_roots([b, 2 * sp.sqrt(a) * sp.sqrt(b), a])
    assert len(roots.real) == 1 and not roots.pairs
    (r, m), = roots.real
    assert m == 2 and abs(complex(r) + math.sqrt(b / a)) < 1e-12


# --- 2. a branch on one node ----------------------------------------------------------

def _msd_elements():
    return [{"kind": "force_source", "name": "F", "nodes": ["g", "1"]},
            {"kind": "mass", "name": "M", "nodes": ["1"]},
            {"kind": "damper", "name": "b", "nodes": ["1", "g"]}]


@pytest.mark.parametrize("element, words", [
    ({"kind": "velocity_source", "name": "V", "nodes": ["g", "0"]},
     r"element V: key nodes: its nodes 'g' and '0' are the same node"),
    ({"kind": "velocity_source", "name": "V", "nodes": ["ground", "0"]},
     r"element V: key nodes: its nodes 'ground' and '0' are the same node"),
    ({"kind": "force_source", "name": "F2", "nodes": ["1", "1"]},
     r"element F2: key nodes: its nodes '1' and '1' are the same node"),
    ({"kind": "damper", "name": "b2", "nodes": ["1", "1"]},
     r"element b2: key nodes: its nodes '1' and '1' are the same node"),
    ({"kind": "mass", "name": "M2", "nodes": ["0"]},
     r"element M2: key nodes: its one node '0' is the ground g.*same node"),
    ({"kind": "transformer", "name": "T1", "nodes": ["1", "g", "2", "2"], "modulus": 2},
     r"element T1: key nodes: its nodes '2' and '2' of port 2 are the same node"),
    ({"kind": "transformer", "name": "T1", "nodes": ["0", "g", "2", "g"], "modulus": 2},
     r"element T1: key nodes: its nodes '0' and 'g' of port 1 are the same node"),
])
def test_a_branch_on_one_node_is_refused(tmp_path, capsys, element, words):
    data = {"title": "loop", "parameters": {"M": 1, "b": 2, "F": 1},
            "element": _msd_elements() + [element], "solve": {"outputs": ["v_M"]}}
    with pytest.raises(ProblemError, match=words):
        problem_from_dict(data)
    path = _file(tmp_path, data)
    assert main(["solve", str(path)]) == 1
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and str(path) in err and "same node" in err
    assert "internal error" not in err


def test_every_branch_on_one_node_is_reported_at_once():
    data = {"title": "loops", "parameters": {"M": 1, "b": 2, "F": 1},
            "element": _msd_elements() + [
                {"kind": "velocity_source", "name": "V", "nodes": ["g", "0"]},
                {"kind": "damper", "name": "b2", "nodes": ["1", "1"], "value": 3}],
            "solve": {"outputs": ["v_M"]}}
    with pytest.raises(ProblemError) as exc:
        problem_from_dict(data)
    lines = str(exc.value).splitlines()
    assert len(lines) == 2
    assert "element V" in lines[0] and "element b2" in lines[1]


def test_the_ground_aliases_still_join_the_ground():
    """'0' and 'ground' on different elements are the one ground g:
    M v' + (b1 + b2) v = F, v = F/(b1 + b2) (1 - e^{-(b1 + b2) t/M})."""
    data = {"parameters": {"M": 1, "b1": 2, "b2": 3, "F": 5}, "element": [
        {"kind": "force_source", "name": "F", "nodes": ["0", "1"]},
        {"kind": "mass", "name": "M", "nodes": ["1"]},
        {"kind": "damper", "name": "b1", "nodes": ["1", "ground"]},
        {"kind": "damper", "name": "b2", "nodes": ["1", "g"]}], "solve": {"outputs": ["v_M"]}}
    out = symdyn.solve(problem_from_dict(data)).output("v_M")
    assert_response(out.response, lambda t: 1 - math.exp(-5 * t), TIMES)


# --- 3. t is the time ------------------------------------------------------------------

@pytest.mark.parametrize("params, elements, where", [
    ({"M": 5, "t": 2, "F": 10}, [{"kind": "damper", "name": "b", "nodes": ["1", "g"],
                                  "value": 2}], r"key parameters\.t"),
    ({"M": 5, "F": 10}, [{"kind": "damper", "name": "t", "nodes": ["1", "g"], "value": 2}],
     r"element t: key name"),
    ({"M": 5, "F": 10, "t": "t"}, [{"kind": "damper", "name": "b", "nodes": ["1", "g"],
                                    "value": 2}], r"key parameters\.t"),
])
def test_t_is_reserved_for_time(tmp_path, capsys, params, elements, where):
    data = {"title": "t", "parameters": params, "element": [
        {"kind": "force_source", "name": "F", "nodes": ["g", "1"]},
        {"kind": "mass", "name": "M", "nodes": ["1"]}] + elements,
        "solve": {"outputs": ["v_M"]}}
    with pytest.raises(ProblemError, match=where + r": the name 't' is reserved for time"):
        problem_from_dict(data)
    path = _file(tmp_path, data)
    assert main(["solve", str(path)]) == 1
    err = capsys.readouterr().err
    assert str(path) in err and "'t' is reserved for time" in err


def test_a_name_containing_t_is_a_name():
    """tau, t1 are ordinary names: M v' + t1 v = F, v = F/t1 (1 - e^{-t1 t/M})."""
    data = {"parameters": {"M": 2, "t1": 4, "F": 8}, "element": [
        {"kind": "force_source", "name": "F", "nodes": ["g", "1"]},
        {"kind": "mass", "name": "M", "nodes": ["1"]},
        {"kind": "damper", "name": "t1", "nodes": ["1", "g"]}], "solve": {"outputs": ["v_M"]}}
    out = symdyn.solve(problem_from_dict(data)).output("v_M")
    assert_response(out.response, lambda t: 2 * (1 - math.exp(-2 * t)), TIMES)
    assert_response(out.response_symbolic, lambda t: 8 / 4 * (1 - math.exp(-4 * t / 2)), TIMES,
                    values={"M": 2, "t1": 4, "F": 8})


# --- 4. the D operator in symdyn check ---------------------------------------------

def _rlc(extra_params=None):
    """Series loop Vs, R, L, C. By hand: i the loop current, v_R = R i, i = C v_C',
    v_L = L i', Vs = v_R + v_L + v_C; differentiating and multiplying by R C:
    L C v_R'' + R C v_R' + v_R = R C Vs'. With R, L, C = 2, 1, 1/4:
    v_R'' + 2 v_R' + 4 v_R = 2 Vs'."""
    params = {"R": 2, "L": 1, "C": "1/4", "Vs": 1, **(extra_params or {})}
    return {"title": "RLC", "parameters": params, "element": [
        {"kind": "voltage_source", "name": "Vs", "nodes": ["g", "1"], "input": "step"},
        {"kind": "resistor", "name": "R", "nodes": ["1", "2"]},
        {"kind": "inductor", "name": "L", "nodes": ["2", "3"]},
        {"kind": "capacitor", "name": "C", "nodes": ["3"]}], "solve": {"outputs": ["v_R"]}}


def _mck():
    """M x'' + b x' + k x = F (mass, spring, damper on node 1, force F); with
    M, b, k = 1, 3, 2: x'' + 3 x' + 2 x = F."""
    return {"title": "MCK", "parameters": {"M": 1, "b": 3, "k": 2, "F": 1}, "element": [
        {"kind": "force_source", "name": "F", "nodes": ["g", "1"], "input": "step"},
        {"kind": "mass", "name": "M", "nodes": ["1"]},
        {"kind": "spring", "name": "k", "nodes": ["1", "g"]},
        {"kind": "damper", "name": "b", "nodes": ["1", "g"]}], "solve": {"outputs": ["x_M"]}}


@pytest.mark.parametrize("make, output, ode, code", [
    (_rlc, "v_R", "(D^2 + 2D + 4) v_R = 2 D Vs", 0),
    (_rlc, "v_R", "(L*C*D^2 + R*C*D + 1) v_R = R*C*D Vs", 0),
    (_rlc, "v_R", "D^2 v_R + 2 D v_R + 4 v_R = 2 D Vs", 0),
    (_rlc, "v_R", "(D^2 + 2D + 4) v_R = 2 Vs", 1),          # the D of the input dropped
    (_rlc, "v_R", "(D^2 + 4D + 4) v_R = 2 D Vs", 1),
    (_mck, "x_M", "D^2 x + 3 D x + 2 x = F", 0),
    (_mck, "x_M", "(M D^2 + b D + k) x_M = F", 0),
    (_mck, "x_M", "D^{2} x_M + 3 Dx_M + 2 x_M = F", 0),
    (_mck, "x_M", "(D + 1)(D + 2) x_M = F", 0),
    (_mck, "x_M", "D^2 x + 2 D x + 3 x = F", 1),
    (_mck, "x_M", "(M D^2 + k D + b) x_M = F", 1),
])
def test_the_d_operator(tmp_path, capsys, make, output, ode, code):
    path = _file(tmp_path, make())
    assert main(["check", str(path), "--output", output, "--ode", ode]) == code
    out = capsys.readouterr().out
    assert ("incorrect" in out) == bool(code) and ("correct" in out)


@pytest.mark.parametrize("ode", ["x + D = F", "x/D = F", "sin(D) x = F", "D^11 x = F"])
def test_a_misused_d_operator_is_unreadable(tmp_path, capsys, ode):
    path = _file(tmp_path, _mck())
    assert main(["check", str(path), "--output", "x_M", "--ode", ode]) == 2
    assert "D" in capsys.readouterr().err


def test_a_declared_d_is_a_plain_symbol():
    """With a parameter D the text D x is D times x: x'' + 3 x' + D x = F is the
    right ODE for the spring k = D, and D x' means D times x' there."""
    data = _mck()
    data["parameters"] = {"M": 1, "b": 3, "D": 2, "F": 1}
    data["element"][2]["value"] = "D"
    problem = problem_from_dict(data)
    assert check_ode(problem, "x_M", "x'' + 3 x' + D x = F").correct
    assert not check_ode(problem, "x_M", "D^2 x + 3 D x + 2 x = F").correct
    # an element named D is declared too
    data = _mck()
    data["element"][2]["name"] = "D"
    data["parameters"] = {"M": 1, "b": 3, "D": 2, "F": 1}
    assert check_ode(problem_from_dict(data), "x_M", "x'' + 3 x' + D x = F").correct


# --- 5. messages name a two-port as the problem file writes it -----------------------

def _no_port_branch_names(text, name):
    for k in (1, 2):
        for internal in (f"{name}_{k}", f"{name}.{k}", f"{name}:port{k}"):
            assert f"{internal} " not in text + " " and f"{internal}," not in text, text


@pytest.mark.parametrize("kind, name", [("transformer", "T1"), ("gyrator", "G1")])
def test_a_through_source_cut_set_through_a_two_port(tmp_path, capsys, kind, name):
    """Force F1 on port 1, force F2 on port 2, nothing else. A transformer
    gives f2 = -f1/n = -F1/n while F2 sets f2 = -F2: both cannot hold. A gyrator
    behind the velocity source V1 gives f2 = -v1/r = -V1/r against F2 likewise."""
    first = ({"kind": "force_source", "name": "F1", "nodes": ["g", "1"]} if kind == "transformer"
             else {"kind": "velocity_source", "name": "V1", "nodes": ["g", "1"]})
    data = {"title": "cut", "parameters": {first["name"]: 1, "F2": 2}, "element": [
        first, {"kind": kind, "name": name, "nodes": ["1", "g", "2", "g"], "modulus": 2},
        {"kind": "force_source", "name": "F2", "nodes": ["g", "2"]}],
        "solve": {"outputs": [f"v_{name}_2"]}}
    with pytest.raises(IllPosedError) as info:
        symdyn.solve(problem_from_dict(data))
    text = str(info.value)
    assert "through source F2 and port 2 of " + name + " form a cut set" in text
    assert f"{name} fixes the flow of its port 2" in text
    _no_port_branch_names(text, name)
    path = _file(tmp_path, data)
    assert main(["solve", str(path)]) == 1
    err = capsys.readouterr().err
    assert "cut set" in err and str(path) in err
    _no_port_branch_names(err, name)


def test_a_floating_two_port_port_is_named_by_its_element():
    """Port 2 of T1 on nodes 2, 3 with only the damper b between them: nothing
    joins that part to the ground."""
    data = {"title": "float", "parameters": {"F1": 1, "M": 1, "b": 2}, "element": [
        {"kind": "force_source", "name": "F1", "nodes": ["g", "1"]},
        {"kind": "mass", "name": "M", "nodes": ["1"]},
        {"kind": "transformer", "name": "T1", "nodes": ["1", "g", "2", "3"], "modulus": 2},
        {"kind": "damper", "name": "b", "nodes": ["2", "3"]}], "solve": {"outputs": ["v_M"]}}
    with pytest.raises(TopologyError, match="not connected to the ground") as info:
        symdyn.solve(problem_from_dict(data))
    assert "elements b and port 2 of T1 are" in str(info.value)
    assert info.value.element in ("b", "T1")
    _no_port_branch_names(str(info.value), "T1")


def test_a_cut_set_lists_its_own_sources_only():
    """Node 5 holds only F5 and F6 (continuity: F5 = F6), node 1 only F1 and F2:
    two separate cut sets; the message names the one it found, not both."""
    data = {"title": "cuts", "parameters": {"F1": 1, "F2": 1, "F5": 1, "F6": 1, "M": 1},
            "element": [
                {"kind": "force_source", "name": "F5", "nodes": ["g", "5"]},
                {"kind": "force_source", "name": "F6", "nodes": ["5", "6"]},
                {"kind": "mass", "name": "M6", "nodes": ["6"]},
                {"kind": "force_source", "name": "F1", "nodes": ["g", "1"]},
                {"kind": "force_source", "name": "F2", "nodes": ["1", "2"]},
                {"kind": "mass", "name": "M", "nodes": ["2"]}], "solve": {"outputs": ["v_M"]}}
    with pytest.raises(IllPosedError, match=r"through sources F5, F6 form a cut set"):
        symdyn.solve(problem_from_dict(data))
