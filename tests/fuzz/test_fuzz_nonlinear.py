"""Differential fuzzing of the nonlinear stage (issue 34, part 2).

Hypothesis draws valid nonlinear problems (tests/fuzz/nonlinear_models.py: 1 to
4 stores of one domain, linear or nonlinear springs and dampers, dry friction,
through sources of the documented shapes but the impulse and an expression,
random rational values), writes each as a problem file and runs ``symdyn solve --format json`` on it. The
JSON's simulation is compared at its own sample times with the test's own
integration of the physics (stick and slip of dry friction event by event),
each operating point it lists is checked to be an equilibrium of the test's
equations with the eigenvalues of the test's Jacobian there, and its
linearization (A, B, C, D) must have the transfer functions of the test's
Jacobians at that point. The problem file is ``note()``d, so a failure shows
the smallest problem hypothesis found.

A few examples, derandomized, run in the suite (the default profile);
``pytest --hypothesis-profile long`` draws the long profile's many more.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import sys
import tempfile
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, example, given, note, settings
from hypothesis import strategies as st
from hypothesis.errors import InvalidArgument
from scipy import optimize
from sympy.parsing.sympy_parser import parse_expr

sys.path.insert(0, str(Path(__file__).parent))

from networks import fuzz_examples  # noqa: E402
from nonlinear_models import (DOMAINS, MECHANICAL, Branch, Net, RejectExample, Source,  # noqa: E402
                              jacobian, residual, simulate, through_of)

#: examples per test in the suite's default profile (each is a solve of a few seconds)
CI_EXAMPLES = 12


def _settings(n=CI_EXAMPLES):
    """The loaded profile's settings; in the suite's (CI) profile, ``n`` examples."""
    extra = dict(deadline=None, database=None, print_blob=True,
                 suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
    return settings(parent=settings.default, max_examples=fuzz_examples(n), **extra)


# -- drawing -------------------------------------------------------------------------

def rationals(lo, hi, signed=False):
    def make(den):
        ints = st.integers(math.ceil(lo * den), math.floor(hi * den))
        return ints.map(lambda k: Fraction(k, den))
    dens = [m for m in (1, 2, 4, 5, 3, 10) if math.ceil(lo * m) <= math.floor(hi * m)]
    q = st.sampled_from(dens).flatmap(make)
    if signed:
        q = st.tuples(q, st.booleans()).map(lambda p: -p[0] if p[1] else p[0])
    return q


T_LAWS = {"hardening": dict(k=(1, 8), k3=(Fraction(1, 10), 4)),
          "softening": dict(k=(2, 8), k3=(Fraction(1, 10), Fraction(1, 2))),
          "sine": dict(k=(1, 10))}
D_LAWS = {"quadratic": dict(c=(Fraction(1, 10), 2)),
          "cubic": dict(c=(Fraction(1, 10), 2), c3=(Fraction(1, 10), 1)),
          "orifice": dict(c=(Fraction(1, 2), 3))}
SHAPES = ["step", "constant", "zero", "ramp", "sin", "cos", "exp"]


def _law(draw, kind, domain, to_ground):
    laws = dict(T_LAWS) if kind == "T" else dict(D_LAWS)
    if not (domain == "fluid" and to_ground):
        laws.pop("orifice", None)
    if domain not in MECHANICAL:   # see test_two_open_quadratic_resistors_linearized
        laws.pop("quadratic", None)
    name = draw(st.sampled_from(sorted(laws)))
    return name, {k: draw(rationals(*r)) for k, r in laws[name].items()}


@st.composite
def nets(draw, displaced=False):
    """A valid nonlinear network (see nonlinear_models): ``displaced`` gives the
    masses nonzero initial displacements too."""
    domain = draw(st.sampled_from(sorted(DOMAINS)))
    d = DOMAINS[domain]
    n = draw(st.integers(1, 4))
    stores = [draw(rationals(Fraction(1, 2), 4)) for _ in range(n)]
    pairs = [(str(i + 1), "g") for i in range(n)] + [(str(i + 1), str(i + 2))
                                                     for i in range(n - 1)]
    branches, counts = [], {"T": 0, "D": 0}
    # neighbours are joined (no subnetwork on its own); a lone store without a branch
    # is held by friction alone, or gets a nonlinear branch below
    for a, b in pairs:
        kinds = st.sampled_from([(), ("T",), ("D",), ("T", "D")] if b == "g"
                                else [("T",), ("D",), ("T", "D")])
        for kind in draw(kinds):
            counts[kind] += 1
            name = f"{d['names'][1 if kind == 'T' else 2]}{counts[kind]}"
            br = Branch(kind, name, a, b, None)
            if draw(st.booleans()):
                br.law, br.params = _law(draw, kind, domain, b == "g")
            else:
                br.value = draw(rationals(Fraction(1, 5), 8))
            if kind == "T" and domain not in MECHANICAL and br.law is None:
                br.initial = draw(rationals(0, 1, signed=True))
            branches.append(br)
    frictions = {}
    if domain in MECHANICAL:
        for i in range(n):
            if draw(st.integers(0, 2)) == 0:
                Fk = draw(rationals(Fraction(1, 10), 2))
                Fs = draw(st.none() | rationals(0, 1).map(lambda e: Fk + e))
                frictions[str(i + 1)] = (Fk, Fs)
    if not frictions and not any(br.law for br in branches):
        br = branches[0] if branches else Branch("T", f"{d['names'][1]}9", "1", "g", None)
        br.law, br.params = _law(draw, br.kind, domain, br.b == "g")
        br.value = None
        if not branches:
            branches.append(br)
    sources = []
    for j in range(draw(st.integers(0, 2))):
        shape = draw(st.sampled_from(SHAPES))
        amp = Fraction(0) if shape == "zero" else draw(rationals(Fraction(1, 10), 3, signed=True))
        rate = draw(rationals(Fraction(1, 2), 3))
        sources.append(Source(f"U{j + 1}", str(draw(st.integers(1, n))), shape, amp, rate))
    dry = {br.a for br in branches if br.law == "orifice"}
    across0 = [draw(rationals(Fraction(1, 2), 3)) if str(i + 1) in dry
               else draw(rationals(0, 2, signed=True)) for i in range(n)]
    names = [f"{d['across']}_{d['names'][0]}{i + 1}" for i in range(n)]
    if domain in MECHANICAL:
        names += [f"{d['disp']}_{d['names'][0]}{i + 1}" for i in range(n)]
    for br in branches:
        names.append(f"{d['through']}_{br.name}")
        if br.kind == "T" and br.law:
            names.append(f"{d['disp']}_{br.name}")
    outputs = draw(st.lists(st.sampled_from(names), min_size=1, max_size=3, unique=True))
    t_end = draw(st.sampled_from([Fraction(1), Fraction(2), Fraction(3), Fraction(5)]))
    net = Net(domain, stores, branches, frictions, sources, across0, outputs, t_end)
    if displaced and domain in MECHANICAL:
        net.displacements = [draw(rationals(0, 1, signed=True)) for _ in range(n)]
    return net


def reject_if(condition):
    """Reject a drawn example the test's model does not decide (see RejectExample)."""
    if condition:
        assume(False)


# -- the engine ----------------------------------------------------------------------

def solve_json(text):
    """``symdyn solve --format json`` of a problem file's text: (exit code, the JSON result
    or None, what it wrote on stderr)."""
    from symdyn.cli import main
    err = io.StringIO()
    with tempfile.TemporaryDirectory() as tmp, contextlib.redirect_stderr(err):
        src, out = Path(tmp) / "drawn.toml", Path(tmp) / "drawn.json"
        src.write_text(text, encoding="utf-8")
        code = main(["solve", str(src), "--format", "json", "-o", str(out), "-q"])
        data = json.loads(out.read_text(encoding="utf-8")) if code == 0 else None
    return code, data, err.getvalue()


def an_equilibrium(net, u):
    """An equilibrium of the test's equations at the inputs u (without friction), by
    Newton's method from a few starts, or None."""
    n, m = len(net.stores), len(net.tees())
    starts = [np.zeros(n + m), np.ones(n + m), -np.ones(n + m), 3 * np.ones(n + m)]
    for z0 in starts:
        try:
            sol = optimize.root(lambda z: residual(net, z[:n], z[n:], u), z0, tol=1e-13)
        except (ValueError, FloatingPointError, ZeroDivisionError):
            continue
        z = sol.x
        if np.all(np.isfinite(z)) and np.max(np.abs(residual(net, z[:n], z[n:], u)),
                                                initial=0) < 1e-9 * (1 + np.max(np.abs(z))):
            return z
    return None


def solved(net):
    """The JSON result of the drawn problem; a refusal for want of an equilibrium is
    checked against the test's own search (an example with none is rejected)."""
    text = net.toml()
    try:
        note(text)
    except InvalidArgument:        # a pinned example, outside a property test
        pass
    code, data, err = solve_json(text)
    if code == 1 and "no equilibrium" in err and not net.frictions:
        z = an_equilibrium(net, [s.before() for s in net.sources])
        assert z is None, f"symdyn finds no equilibrium, the test finds one: {z}\n{err}"
        reject_if(True)
    assert code == 0, err
    assert data["nonlinear"] is True
    return data


def num(text):
    return complex(parse_expr(str(text)).evalf(20))


# -- the test's model's outputs --------------------------------------------------------

def output_of(net: Net, name: str, z, u=None):
    """An output variable from the test model's state z = (v per node, T states, X per node)."""
    d, n, tees = net.d, len(net.stores), net.tees()
    var, _, element = name.partition("_")
    stores = [net.store_name(i) for i in range(n)]
    if element in stores:
        i = stores.index(element)
        return z[i] if var == d["across"] else z[n + len(tees) + i]
    br = next(b for b in net.branches if b.name == element)
    if br.kind == "T":
        s = z[n + tees.index(br)]
        return s if var == d["disp"] or br.law is None else through_of(net, br, s)
    ia, ib = net.index(br.a), net.index(br.b)
    drop = (z[ia] if ia is not None else 0.0) - (z[ib] if ib is not None else 0.0)
    return through_of(net, br, drop)


def engine_point(net: Net, values):
    """The engine's equilibrium in the test's variables (v per node, T states)."""
    d = net.d
    v = [num(values[f"{d['across']}_{net.store_name(i)}"]).real for i in range(len(net.stores))]
    s = [num(values[(d["through"] if br.law is None else d["disp"]) + "_" + br.name]).real
         for br in net.tees()]
    return v, s


def softening_over_the_hill(net, ref, times):
    for br in net.tees():
        if br.law == "softening":
            hill = math.sqrt(br.params["k"] / br.params["k3"])
            j = len(net.stores) + net.tees().index(br)
            end = ref.pieces[-1][1]
            if max(abs(ref.state(min(t, end))[j]) for t in times) > 0.8 * hill:
                return True
    return False


def check_simulation(net, sim):
    t = np.array(sim["t"])
    try:
        ref = simulate(net, float(t[-1]))
    except RejectExample:
        ref = None
    reject_if(ref is None or softening_over_the_hill(net, ref, t))
    if ref.stop is not None:       # a tank ran dry: the engine stops there and says so
        assert sim["stopped"], f"the reference's tank runs dry at t = {ref.stop}; symdyn runs on"
        assert sim["events"][-1]["t"] == pytest.approx(ref.stop, rel=1e-5, abs=1e-6)
    else:
        assert not sim["stopped"] or "took longer" in sim["stopped"], sim["stopped"]
        assert t[-1] == pytest.approx(float(net.t_end)) or sim["stopped"]
    end = ref.pieces[-1][1]
    for name in net.outputs:
        got = np.array(sim["y"][name], dtype=float)
        want = np.array([output_of(net, name, ref.state(min(tt, end))) for tt in t])
        size = 1.0 + float(np.max(np.abs(want)))
        err = np.abs(got - want)
        worst = int(np.argmax(err))
        assert err[worst] <= 1e-6 * size, (
            f"{name}: symdyn {got[worst]!r} against the reference {want[worst]!r} at "
            f"t = {t[worst]} (largest difference {err[worst]:.3g}, size {size:.3g})")


def check_operating_points(net, data):
    inputs0 = [s.before() for s in net.sources]
    if net.frictions:
        assert data["linearization"]["differentiable"] is False
        return
    for p in data["operating_points"]:
        for s in net.sources:
            assert num(p["inputs"][s.name]).real == pytest.approx(s.before(), abs=1e-12)
        v, s = engine_point(net, p["values"])
        size = 1.0 + max([abs(x) for x in v + s] + [abs(x) for x in inputs0])
        r = residual(net, v, s, inputs0)
        assert np.max(np.abs(r), initial=0.0) <= 1e-8 * size, (
            f"the operating point {p['values']} is no equilibrium: the rates {r}")
        if any(br.law == "orifice" and abs(v[net.index(br.a)]) < 1e-9 for br in net.branches):
            continue               # an orifice at an empty tank: no Jacobian
        A, _ = jacobian(net, v, s, inputs0)
        mine = np.linalg.eigvals(A)
        theirs = np.array([complex(re, im) for re, im in p["eigenvalues"]])
        assert len(theirs) == len(mine)
        scale = 1.0 + float(np.max(np.abs(mine), initial=0.0))
        left = list(mine)
        for a in theirs:             # each of symdyn's eigenvalues is one of the test's
            j = int(np.argmin([abs(a - b) for b in left]))
            assert abs(a - left[j]) <= 1e-6 * scale, (
                f"eigenvalue {a} at {p['values']}: the test's are {list(mine)}")
            left.pop(j)
        if p["stable"] is True:
            assert max(z.real for z in mine) < 0
        if p["stable"] is False:
            assert max(z.real for z in mine) > 0
    check_linearization(net, data, inputs0)


def check_linearization(net, data, inputs0):
    lin = data["linearization"]
    point = next((p for p in data["operating_points"] if p["linearized_about"]), None)
    if not lin["differentiable"]:
        assert point is None or any(
            br.law == "orifice" for br in net.branches), lin["why"]
        return
    v, s = engine_point(net, point["values"])
    A, B = jacobian(net, v, s, inputs0)
    n = len(net.stores)
    k = A.shape[0]
    # the displacements of the masses are integrals of their velocities: X' = v
    Af = np.zeros((k + n, k + n))
    Af[:k, :k] = A
    Af[k:, :n] = np.eye(n)
    Bf = np.vstack([B, np.zeros((n, B.shape[1]))])
    z0 = np.concatenate([v, s, np.zeros(n)])
    C = np.zeros((len(net.outputs), k + n))
    for r, name in enumerate(net.outputs):
        for j in range(k + n):
            e = np.zeros(k + n)
            e[j] = 1e-6 * max(1.0, abs(z0[j]))
            C[r, j] = (output_of(net, name, z0 + e) - output_of(net, name, z0 - e)) / (2 * e[j])
    names = [src.name for src in net.sources]
    mat = lambda m: np.array([[num(x).real for x in row] for row in m], dtype=float)  # noqa
    EA, EB, EC, ED = (mat(lin[x]) for x in "ABCD")
    assert lin["outputs"] == net.outputs
    for sv in (0.31 + 1.17j, 2.3 + 0.4j, -0.05 + 3.1j):
        mine = C @ np.linalg.solve(sv * np.eye(k + n) - Af, Bf) if names else None
        if not names or EB.size == 0:
            break
        theirs = EC @ np.linalg.solve(sv * np.eye(EA.shape[0]) - EA, EB) + ED
        for j, src in enumerate(lin["inputs"]):
            col = names.index(src)
            diff = np.abs(theirs[:, j] - mine[:, col])
            assert np.all(diff <= 1e-6 * (1 + np.abs(mine[:, col]))), (
                f"H(s) from {src} at s = {sv}: symdyn {theirs[:, j]} against {mine[:, col]}")


# -- the properties -------------------------------------------------------------------

Q = Fraction


def _one_mass(law_branches, sources=(), across0=(Q(0),), outputs=("x_M1",), **more):
    return Net("translational", [Q(1)], list(law_branches), {}, list(sources), list(across0),
               list(outputs), Q(2), **more)


#: found by this test (fixed): a source whose amplitude is negative (or zero) had the
#: symbol of its amplitude as its input, so putting the values in made a sine a constant
#: (the simulation, the equilibria and the Jacobian B all saw the amplitude, not the input)
NEGATIVE_SINE = _one_mass([Branch("T", "K1", "1", "g", "hardening", dict(k=Q(4), k3=Q(1))),
                           Branch("D", "B1", "1", "g", None, value=Q(1, 2))],
                          [Source("U1", "1", "sin", Q(-3), Q(2))])
ZERO_STEP = Net("translational", [Q(2), Q(2)],
                [Branch("T", "K1", "1", "g", "sine", dict(k=Q(27, 4))),
                 Branch("T", "K2", "1", "2", None, value=Q(7))], {},
                [Source("U1", "1", "step", Q(11, 5)), Source("U2", "2", "zero", Q(0))],
                [Q(-1, 5), Q(3, 4)], ["v_M2", "x_M2", "v_M1"], Q(5))
#: found by this test (fixed): an undamped linearized model with float coefficients
#: (0.0 damping about an equilibrium of a hardening spring) and a sine input: its
#: resonance, a double root of |den(jw)|^2 that rounding split into a complex pair,
#: went unnoticed and its height sqrt(P/Q) was complex (an internal error)
UNDAMPED_SINE = Net("rotational", [Q(16, 5)],
                    [Branch("T", "K1", "1", "g", "hardening", dict(k=Q(11, 2), k3=Q(2, 3)))],
                    {}, [Source("U1", "1", "sin", Q(-2), Q(11, 5))], [Q(-1, 2)],
                    ["theta_J1"], Q(1))


#: found by this test (fixed): a loop of T-types (L1, L3, L2 through ground) makes the
#: equilibria a continuum and the Jacobian singular: the numeric search from the state
#: at 0- failed ("found no equilibrium ... (residual 1.5)") though v = 0, lambda = 0 is
#: one; and a root the solver landed on (residual 4.9e-324) was refused for its flag
T_LOOP = Net("electrical", [Q(1), Q(1)],
             [Branch("T", "L1", "1", "g", "hardening", dict(k=Q(1), k3=Q(1))),
              Branch("T", "L2", "2", "g", "sine", dict(k=Q(11, 5))),
              Branch("T", "L3", "1", "2", "sine", dict(k=Q(13, 4))),
              Branch("D", "R1", "1", "2", None, value=Q(4))], {},
             [Source("U1", "1", "cos", Q(-4, 3), Q(5, 2))], [Q(-2, 5), Q(-3, 2)],
             ["v_C2", "lambda_L1", "i_L3"], Q(5))

ROOT_NOT_FLAGGED = Net("electrical", [Q(1)] * 4,
                       [Branch("T", "L1", "1", "g", None, value=Q(8), initial=Q(1)),
                        Branch("T", "L2", "2", "g", "sine", dict(k=Q(10))),
                        Branch("D", "R1", "2", "g", "cubic", dict(c=Q(4, 3), c3=Q(1))),
                        Branch("D", "R2", "4", "g", "cubic", dict(c=Q(5, 4), c3=Q(9, 10))),
                        Branch("D", "R3", "1", "2", None, value=Q(22, 3)),
                        Branch("D", "R4", "1", "2", "cubic", dict(c=Q(2), c3=Q(1, 2))),
                        Branch("D", "R5", "2", "3", None, value=Q(3)),
                        Branch("T", "L3", "3", "4", "hardening", dict(k=Q(22, 5), k3=Q(3))),
                        Branch("D", "R6", "3", "4", "cubic", dict(c=Q(1), c3=Q(1)))], {}, [],
                       [Q(3, 5), Q(-1, 5), Q(0), Q(-1, 10)], ["v_C4", "v_C1", "lambda_L2"], Q(1))


@_settings()
@example(ROOT_NOT_FLAGGED)
@example(T_LOOP)
@example(NEGATIVE_SINE)
@example(ZERO_STEP)
@example(UNDAMPED_SINE)
@given(st.booleans().flatmap(lambda displaced: nets(displaced=displaced)))
def test_the_nonlinear_simulation_agrees_with_the_tests_own_integration(net):
    data = solved(net)
    check_simulation(net, data["simulation"])
    check_operating_points(net, data)


def _checked(net):
    data = solved(net)
    check_simulation(net, data["simulation"])
    check_operating_points(net, data)


#: found by this test (fixed): the nonlinear route started its simulation from the
#: [initial] values read as its states, 0 for the rest; with a displacement given,
#: docs/problem-file.md's rule 4 makes each spring's force at 0- K times its deflection
#: (F_K1 = 4*(1/2) = 2 here, as the linear route has it), not 0
def test_a_displacement_given_stretches_the_springs_at_0_minus():
    _checked(_one_mass([Branch("T", "K1", "1", "g", None, value=Q(4)),
                        Branch("D", "B1", "1", "g", "quadratic", dict(c=Q(1, 2)))],
                       outputs=["x_M1", "F_K1"], displacements=[Q(1, 2)]))


#: found by this test (fixed): a body held by nothing but dry friction has the equation
#: v_M1' = 0 at rest (phi = 0), identically true, which sympy.solve answered with no
#: solution, and the problem was refused; at rest (its friction's drop 0) it is one
def test_a_body_held_by_friction_alone_is_at_equilibrium_at_rest():
    _checked(Net("translational", [Q(1)], [], {"1": (Q(1), None)}, [], [Q(0)], ["v_M1"],
                 Q(1)))


#: found by this test (fixed): a resistor's law i = c*v*abs(v) has slope 0 at v = 0, and
#: the linearized problem gave the resistor R = 1/0 = zoo, an internal error; its linear
#: element is an open circuit, left out of the linear incremental problem
def test_a_quadratic_resistor_at_rest_is_linearized():
    _checked(Net("electrical", [Q(1)], [Branch("D", "R1", "1", "g", "quadratic",
                                               dict(c=Q(1, 2)))], {}, [], [Q(1)],
                 ["v_C1"], Q(2)))


#: found by this test (fixed): the linearized problem's float coefficients
#: (1.74470099131, the slope of L2's law at its equilibrium) put its polynomials in
#: sympy's EX domain, where the common factor's gcd (symdyn/derivation/cancel.py)
#: failed: 'internal error (PolynomialDivisionFailed ...)'. Node 1 is a network of its
#: own (the strategy joins neighbours, so it draws this rarely)
def test_a_linearized_model_with_a_mode_of_its_own_solves():
    _checked(Net("electrical", [Q(1), Q(5, 3), Q(3, 5)],
                 [Branch("T", "L1", "1", "g", None, value=Q(10, 3), initial=Q(1, 2)),
                  Branch("T", "L2", "2", "g", "softening", dict(k=Q(12, 5), k3=Q(1, 5))),
                  Branch("D", "R1", "3", "g", "cubic", dict(c=Q(7, 4), c3=Q(1))),
                  Branch("D", "R2", "2", "3", None, value=Q(5))], {},
                 [Source("U1", "1", "constant", Q(23, 10)), Source("U2", "2", "constant", Q(-1))],
                 [Q(0), Q(1), Q(9, 5)], ["v_C3"], Q(5)))


@pytest.mark.xfail(strict=True, raises=AssertionError, reason=(
    "engine bug (issue 34's fuzzing, found once the quadratic resistor at rest was "
    "linearized as an open circuit): with R1 and R3 open (slope 0) the linearized "
    "problem's own check fails: 'output i_L1: the simulation check failed (5.45e-06 > "
    "1e-06) (the state equations solved by their matrix exponential)'. The strategy "
    "draws the quadratic law in the mechanical domains only until it is fixed"))
def test_two_open_quadratic_resistors_linearized():
    _checked(Net("electrical", [Q(1), Q(11, 5), Q(3)],
                 [Branch("T", "L1", "1", "g", "sine", dict(k=Q(8))),
                  Branch("D", "R1", "1", "g", "quadratic", dict(c=Q(3, 5))),
                  Branch("T", "L2", "2", "g", None, value=Q(1), initial=Q(1, 2)),
                  Branch("D", "R2", "2", "g", "cubic", dict(c=Q(2), c3=Q(2, 5))),
                  Branch("T", "L3", "1", "2", "softening", dict(k=Q(5), k3=Q(2, 5))),
                  Branch("D", "R3", "2", "3", "quadratic", dict(c=Q(1, 2)))], {},
                 [Source("U1", "3", "zero", Q(0), Q(3)), Source("U2", "2", "step", Q(-17, 10), Q(3))],
                 [Q(8, 5), Q(-4, 3), Q(1)], ["i_R1", "lambda_L3"], Q(3)))
