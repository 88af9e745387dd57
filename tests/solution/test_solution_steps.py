"""The worked solution step by step (#13 §2): the characteristic equation
and its classification, the homogeneous terms, undetermined coefficients in
full, the 0+ values with their reasons and the constants' linear system;
and the dsolve route. Every expected value is derived by hand in the test."""

from __future__ import annotations

import glob
import shutil
import time

import pytest
import sympy as sp

import symdyn
from symdyn.model.problem import problem_from_dict
from symdyn.presentation.writers.render import compile_pdf, render_latex, render_markdown
from symdyn.solution.dsolve_route import DsolveTimeout, dsolve_response

from conftest import EXAMPLES
from conftest import solved as example_solution
from conftest import EXAMPLE_FILES

needs_tex = pytest.mark.skipif(shutil.which("pdflatex") is None, reason="TeX Live missing")
t = sp.Symbol("t")


def by_name(expr):
    """expr with every symbol replaced by a plain one of the same name."""
    return expr.xreplace({s: sp.Symbol(s.name) for s in expr.free_symbols})


def same(a, b):
    return sp.simplify(by_name(sp.sympify(a)) - by_name(sp.sympify(b))) == 0


def mechanical(params, source=None, spring=True, damper=True, outputs=("x_M",), initial=None):
    els = []
    if source:
        els.append({"kind": "force_source", "name": "F", "nodes": ["g", "1"], **source})
    els.append({"kind": "mass", "name": "M", "nodes": ["1"]})
    if spring:
        els.append({"kind": "spring", "name": "K", "nodes": ["1", "g"]})
    if damper:
        els.append({"kind": "damper", "name": "b", "nodes": ["1", "g"]})
    d = {"title": "test", "parameters": params, "element": els,
         "solve": {"outputs": list(outputs)}}
    if initial:
        d["initial"] = initial
    return problem_from_dict(d)


def solved(problem, name):
    sol = symdyn.solve(problem)
    res = sol.outputs[name]
    md = render_markdown(sol)[None]
    return sol, res, res.steps, md


def equation_map(eqs):
    """{like term: lhs - rhs} of the coefficient equations."""
    return {by_name(k): by_name(e.lhs - e.rhs) for k, e in eqs}


def test_step_force_on_mass_spring_damper():
    # 2 x'' + 6 x' + 4 x = 8: trial A (s = 0 no root), 4 A = 8, A = F/K = 2;
    # x(0+) = x'(0+) = 0: C1 + C2 + 2 = 0, -C1 - 2 C2 = 0 -> C1 = -4, C2 = 2
    p = mechanical({"M": 2, "b": 6, "K": 4, "F": 8}, {"input": "step"})
    _, res, st, md = solved(p, "x_M")
    ch = st.characteristic
    assert same(ch.factored, "(s + 1)*(s + 2)")
    q = ch.quadratics[0]
    assert q.classification == "overdamped"
    assert same(q.wn, "sqrt(2)") and same(q.zeta, "6/(2*sqrt(2*4))")
    assert [h.kind for h in st.homogeneous] == ["real", "real"]
    (tr,) = st.trials
    A = sp.Symbol("A")
    assert by_name(tr.trial) == A and tr.resonance == 0
    eqs = st.coefficients.equations
    assert len(eqs) == 1 and eqs[0][0] == 1
    assert sp.solve(by_name(eqs[0][1].lhs - eqs[0][1].rhs), A) == [2]     # A = F/K
    assert dict((by_name(u), v) for u, v in st.coefficients.solution) == {A: 2}
    C1, C2 = sp.symbols("C1 C2")
    system = [by_name(e.lhs - e.rhs) for e in st.constants.equations]
    assert sp.solve(system, [C1, C2]) == {C1: -4, C2: 2}
    assert same(system[0], C1 + C2 + 2) and same(system[1], -C1 - 2 * C2)
    assert same(st.response, "2 - 4*exp(-t) + 2*exp(-2*t)")
    assert "overdamped" in md and "Particular solution (undetermined coefficients)" in md
    assert "&= 8 && \\text{(constant terms)}" in md
    assert "A = 2" in md and "C_{1} = -4" in md and "C_{2} = 2" in md
    assert "C_{1} + C_{2} + 2 &= 0" in md


def test_resonance_sine_on_undamped_mass_spring():
    # x'' + x = sin t: s = +-j are roots -> trial t (A cos t + B sin t);
    # x_p'' + x_p = -2 A sin t + 2 B cos t = sin t -> A = -1/2, B = 0;
    # x(0) = C1 = 0, x'(0) = C2 - 1/2 = 0
    p = mechanical({"M": 1, "K": 1, "F": 1, "w": 1}, {"input": "sin", "frequency": "w"},
                   damper=False)
    _, res, st, md = solved(p, "x_M")
    A, B, C1, C2 = sp.symbols("A B C1 C2")
    (tr,) = st.trials
    assert tr.resonance == 1
    assert sp.expand(by_name(tr.trial) - t * (A * sp.cos(t) + B * sp.sin(t))) == 0
    eqs = equation_map(st.coefficients.equations)
    assert set(eqs) == {sp.sin(t), sp.cos(t)}
    assert sp.expand(eqs[sp.sin(t)] - (-2 * A - 1)) == 0
    assert sp.expand(eqs[sp.cos(t)] - 2 * B) == 0
    assert dict((by_name(u), v) for u, v in st.coefficients.solution) == {A: sp.Rational(-1, 2),
                                                                          B: 0}
    assert st.characteristic.quadratics[0].classification == "undamped"
    system = [by_name(e.lhs - e.rhs) for e in st.constants.equations]
    assert sp.solve(system, [C1, C2]) == {C1: 0, C2: sp.Rational(1, 2)}
    assert same(st.response, "sin(t)/2 - t*cos(t)/2")
    assert "(resonance)" in md and "multiplied by $t$" in md
    assert "A = - \\frac{1}{2}" in md and "B = 0" in md
    assert "- 2 A &= 1" in md and "2 B &= 0" in md


def test_repeated_root():
    # x'' + 2 x' + x = 1: s = -1 twice -> C1 e^{-t} + C2 t e^{-t}; A = 1;
    # C1 + 1 = 0, -C1 + C2 = 0 -> C1 = C2 = -1
    p = mechanical({"M": 1, "b": 2, "K": 1, "F": 1}, {"input": "step"})
    _, res, st, md = solved(p, "x_M")
    (h,) = st.homogeneous
    assert h.kind == "repeated" and h.multiplicity == 2 and h.root == -1
    C1, C2 = sp.symbols("C1 C2")
    assert sp.expand(by_name(h.expr) - (C1 * sp.exp(-t) + C2 * t * sp.exp(-t))) == 0
    assert st.characteristic.quadratics[0].classification == "critically damped"
    assert same(st.characteristic.factored, "(s + 1)**2")
    system = [by_name(e.lhs - e.rhs) for e in st.constants.equations]
    assert sp.solve(system, [C1, C2]) == {C1: -1, C2: -1}
    assert "is repeated (2 times)" in md and "critically damped" in md


def test_impulse_moves_the_state():
    # 2 v' + 4 v = 6 delta(t): momentum M (v(0+) - v(0-)) = 6 -> v(0+) = 3;
    # no forcing for t > 0: v = 3 e^{-2t}
    p = mechanical({"M": 2, "b": 4, "F": 6}, {"input": "impulse"}, spring=False,
                   outputs=("v_M", "F_b"))
    sol, res, st, md = solved(p, "v_M")
    # F_b = b v_M is no state: it jumps with v_M, from 0 to 4 * 3 = 12
    (fb,) = sol.outputs["F_b"].steps.initial
    assert fb.reason == "output_after_jump" and fb.before == 0 and fb.value == 12
    assert same(sol.outputs["F_b"].steps.response, "12*exp(-2*t)")
    assert "jumps from $0$ at $0^-$ to $12$ at $0^+$" in md
    assert st.trials == () and st.coefficients is None
    (imp,) = st.impulses
    assert imp.source == "F" and imp.area == 6 and imp.variable == "v_M"
    assert imp.before == 0 and imp.after == 3 and imp.change == 3
    (iv,) = st.initial
    assert iv.reason == "state_jump" and iv.cause == "impulse" and iv.value == 3
    assert [(by_name(c), v) for c, v in st.constants.solution] == [(sp.Symbol("C1"), 3)]
    assert same(st.response, "3*exp(-2*t)")
    assert "The impulse $F$ (area $6$) acts at $t = 0$ only" in md
    assert "momentum of $M$ changes by $M\\,\\Delta v_{M} = 6$, the impulse's area" in md


def rc_problem():
    # voltage source Vs = 10 (step) -> R = 2 -> C = 1/2 to ground: RC = 1
    return problem_from_dict({
        "title": "RC", "parameters": {"R": 2, "C": "1/2", "Vs": 10},
        "element": [{"kind": "voltage_source", "name": "Vs", "nodes": ["g", "1"],
                     "input": "step"},
                    {"kind": "resistor", "name": "R", "nodes": ["1", "2"]},
                    {"kind": "capacitor", "name": "C", "nodes": ["2"]}],
        "solve": {"outputs": ["v_C", "i_C"]}})


def test_first_order_rc():
    # R C v' + v = Vs: trial A, A = Vs = 10; v(0+) = v(0-) = 0 -> C1 = -10.
    # i_C = C v': no state, jumps from 0 to Vs/R = 5; for t > 0 no forcing
    sol = symdyn.solve(rc_problem())
    st = sol.outputs["v_C"].steps
    A, C1 = sp.symbols("A C1")
    assert st.characteristic.quadratics == () and len(st.homogeneous) == 1
    assert st.homogeneous[0].root == -1
    (k, eq), = st.coefficients.equations
    assert sp.solve(by_name(eq.lhs - eq.rhs), A) == [10]
    (iv,) = st.initial
    assert iv.reason == "continuous" and iv.value == 0
    assert sp.solve([by_name(e.lhs - e.rhs) for e in st.constants.equations], [C1]) == {C1: -10}
    si = sol.outputs["i_C"].steps
    (iv,) = si.initial
    assert iv.reason == "output_jump" and iv.before == 0 and iv.value == 5 and iv.change == 5
    assert same(si.response, "5*exp(-t)")
    md = render_markdown(sol)[None]
    assert "jumps from $0$ at $0^-$ to $5$ at $0^+$ (by $5$)" in md


def test_underdamped_constants_from_initial_values():
    # M x'' + b x' + K x = 0 with x(0-) = 1, v(0-) = 3 (M = 1, b = 2, K = 5): energy stored
    # at 0-, so the ODE before cancelling, x^(3) + 2 x'' + 5 x' = 0, roots 0 and -1 +- 2j:
    # x = C1 + e^{-t}(C2 cos 2t + C3 sin 2t). The 0+ values: x = 1, x' = v = 3 (states,
    # continuous), x'' = -(b v + K x)/M = -11. At t = 0: C1 + C2 = 1; -C2 + 2 C3 = 3;
    # (sigma^2 - w^2) C2 + 2 sigma w C3 = -3 C2 - 4 C3 = -11 -> C1 = 0, C2 = 1, C3 = 2
    p = mechanical({"M": 1, "b": 2, "K": 5}, None, initial={"x_M": 1, "v_M": 3})
    _, res, st, md = solved(p, "x_M")
    assert [h.kind for h in st.homogeneous] == ["real", "pair"]
    h = st.homogeneous[1]
    assert h.root == -1 and h.imag == 2
    assert st.homogeneous[0].root == 0
    q = st.characteristic.quadratics[0]
    assert q.classification == "underdamped"
    assert same(q.wn, "sqrt(5)") and same(q.zeta, "1/sqrt(5)") and same(q.wd, 2)
    C1, C2, C3 = sp.symbols("C1 C2 C3")
    assert [iv.value for iv in st.initial] == [1, 3, -11]
    assert [iv.reason for iv in st.initial] == ["continuous", "state_equations",
                                                "state_equations"]
    system = [by_name(e.lhs - e.rhs) for e in st.constants.equations]
    assert same(system[0], C1 + C2 - 1) and same(system[1], -C2 + 2 * C3 - 3)
    assert same(system[2], -3 * C2 - 4 * C3 + 11)
    assert sp.solve(system, [C1, C2, C3]) == {C1: 0, C2: 1, C3: 2}
    assert "- C_{2} + 2 C_{3} &= 3" in md and "underdamped" in md
    assert "C_{3} = 2" in md and "a linear system for $C_{1}$, $C_{2}$, $C_{3}$" in md


def test_steps_are_checked_against_the_response(monkeypatch):
    """A wrong step (here: a wrong 0+ value) must not pass silently."""
    from symdyn.errors import VerificationError
    from symdyn.solution import steps as steps_mod
    p = mechanical({"M": 1, "b": 3, "K": 2, "F": 1}, {"input": "step"})
    sol = symdyn.solve(p)
    res = sol.outputs["x_M"]
    real = steps_mod._initial

    def wrong(res_, names, order):
        out = real(res_, names, order)
        return [steps_mod.InitialValue(iv.k, iv.value + 1, iv.before, iv.reason)
                for iv in out]

    monkeypatch.setattr(steps_mod, "_initial", wrong)
    with pytest.raises(VerificationError, match="step-by-step"):
        steps_mod.solution_steps(res, p, sol.analysis.state_space.states)


def test_dsolve_method_gives_a_check_and_the_same_response():
    p = mechanical({"M": 1, "b": 2, "K": 1, "F": 1}, {"input": "step"})
    sol = symdyn.solve(p, method="dsolve")
    res = sol.outputs["x_M"]
    assert res.dsolve.status == "agreed"
    assert any(c.name == "dsolve" and c.passed for c in res.checks)
    assert same(res.response, "1 - exp(-t) - t*exp(-t)")
    with pytest.raises(ValueError, match="unknown method"):
        symdyn.solve(p, method="laplace")


def test_dsolve_falls_back_past_its_time_bound():
    p = mechanical({"M": 1, "b": 2, "K": 1, "F": 1}, {"input": "step"})
    sol = symdyn.solve(p, method="dsolve", dsolve_seconds=1e-6)
    res = sol.outputs["x_M"]
    assert res.dsolve.status == "timeout" and "textbook route" in res.dsolve.message
    assert "\n" not in res.dsolve.message
    assert not any(c.name == "dsolve" for c in res.checks)
    assert same(res.response, "1 - exp(-t) - t*exp(-t)")


def test_dsolve_agrees_with_the_textbook_route_on_every_example():
    """Every example's every output with numbers: dsolve (with its ics, the
    0+ values) against the textbook route, wherever dsolve answers within
    20 s (the slow ones are skipped by the measured bound)."""
    compared, slow = 0, []
    for path in EXAMPLE_FILES:
        sol = example_solution(path.relative_to(EXAMPLES).as_posix())
        for name, res in sol.outputs.items():
            if res.solution is None or not isinstance(res.response, sp.Basic):
                continue
            lhs = list(res.ode_lhs)
            while len(lhs) > 1 and lhs[-1] == 0:
                lhs.pop()
            n = len(lhs) - 1
            start = time.perf_counter()
            try:
                y = dsolve_response(lhs, res.forcing, res.initial[:n], seconds=20)
            except DsolveTimeout:
                slow.append((path, name, time.perf_counter() - start))
                continue
            except (NotImplementedError, sp.polys.polyerrors.NotAlgebraic):
                continue                 # sympy cannot solve it (no closed roots: a quartic,
                #                          examples/routes/impedance_3dof's sextic)
            for x in (0.2, 0.7, 1.5, 3.0):
                a = complex(sp.N(y.subs(t, x), 30))
                b = complex(sp.N(by_name(res.response).subs(t, x), 30))
                assert abs(a - b) <= 1e-10 * max(1.0, abs(b)), (path, name, x, a, b)
            compared += 1
    assert compared >= 30, (compared, slow)


@needs_tex
def test_steps_compile_in_latex():
    """The worked steps (resonance: the longest derivative lines) compile in
    one LaTeX run without errors or overfull lines."""
    import re
    p = mechanical({"M": 1, "K": 1, "F": 1, "w": 1}, {"input": "sin", "frequency": "w"},
                   damper=False)
    tex = render_latex(symdyn.solve(p, method="dsolve"))
    assert "undetermined coefficients" in tex and "(resonance)" in tex
    pdf, log = compile_pdf(tex, "steps", with_log=True)
    assert pdf.startswith(b"%PDF")
    assert "Overfull \\hbox" not in log, re.findall(r"Overfull \\hbox.*", log)[:3]


def test_cli_method_flag():
    import json
    import subprocess
    import sys
    run = [sys.executable, "-m", "symdyn", "solve", str(EXAMPLES / "domains/rlc_series.toml")]
    done = subprocess.run(run + ["--method", "dsolve", "--format", "json"],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    outs = json.loads(done.stdout)["outputs"]
    assert all(any(c["name"] == "dsolve" and c["passed"] for c in o["checks"]) for o in outs)
    assert done.stderr == ""
    bad = subprocess.run(run + ["--method", "laplace"], capture_output=True, text=True,
                         timeout=120)
    assert bad.returncode == 2 and "--method" in bad.stderr


def test_dsolve_is_bounded_outside_the_main_thread():
    """In a worker thread (a library user's, a notebook's, a web server's)
    dsolve runs under its bound as in the main thread: it answers, and past
    a bound too small for it the textbook route stands."""
    import threading
    p = mechanical({"M": 1, "b": 2, "K": 1, "F": 1}, {"input": "step"})
    box = {}

    def work():
        box["free"] = symdyn.solve(p, method="dsolve")
        box["tight"] = symdyn.solve(p, method="dsolve", dsolve_seconds=1e-6)
    worker = threading.Thread(target=work)
    worker.start()
    worker.join(120)
    free, tight = box["free"].outputs["x_M"], box["tight"].outputs["x_M"]
    assert free.dsolve.status == "agreed"
    assert tight.dsolve.status == "timeout" and "within" in tight.dsolve.message
    for res in (free, tight):
        assert same(res.response, "1 - exp(-t) - t*exp(-t)")


def test_numeric_roots_steps():
    """A quartic factor with no readable roots (the quarter car): roots to
    30 digits, checked here by Vieta's formula and by the polynomial itself;
    the constants' system is satisfied by its solution."""
    sol = example_solution("mechanical/quarter_car.toml")
    res = sol.outputs["x_m2"]
    st = res.steps
    ch = st.characteristic
    assert not ch.exact
    coeffs = [by_name(c) for c in res.ode_lhs]
    s = sp.Symbol("s")
    q = sum(c * s ** k for k, c in enumerate(coeffs))
    roots = []
    for h in st.homogeneous:
        roots += [h.root] if h.imag is None else [h.root + sp.I * h.imag, h.root - sp.I * h.imag]
    assert len(roots) == len(coeffs) - 1
    scale = max(abs(c) for c in coeffs)
    for r in roots:
        assert abs(sp.N(q.subs(s, r), 30)) < 1e-15 * scale * max(1, abs(r)) ** 5
    assert abs(sp.N(sum(roots) + coeffs[-2] / coeffs[-1], 30)) < 1e-20
    sub = dict(st.constants.solution)
    for e in st.constants.equations:
        lhs, rhs = e.lhs.xreplace(sub), e.rhs
        assert abs(sp.N(lhs - rhs, 30)) < 1e-9 * max(1, abs(sp.N(rhs)))
    md = render_markdown(sol)[None]
    assert "found numerically to 30 digits" in md
