"""Dimensions (issue #16): of every element kind, two-port and source from
physics (written here by hand as exponents of kg, m, s, A, K), the engine's
dimension check of every equation it writes (on every example and on random
networks), and the checker's per-term dimension findings."""

from __future__ import annotations

import dataclasses
import random
from pathlib import Path

import pytest
import sympy

from symdyn.checker.ode import check_ode, check_response
from symdyn.derivation.analysis import analyze
from symdyn.derivation.dimcheck import DimensionBug, assert_dimensions
from symdyn.errors import SymdynError
from symdyn.model.dimensions import KIND_DIMENSIONS, Dim, readable
from symdyn.model.roles import symbol_dimensions
from symdyn.model.domains import KINDS
from symdyn.model.problem import load_problem, problem_from_dict
from conftest import EXAMPLE_FILES

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = EXAMPLE_FILES

# --- the dimension of every element kind, from its law, by hand -----------------------
# N = kg m s^-2, V = kg m^2 s^-3 A^-1, Pa = kg m^-1 s^-2, W = kg m^2 s^-3; rad = 1
BY_HAND = {
    "mass": dict(M=1),                                   # F = m dv/dt: N/(m/s^2) = kg
    "spring": dict(M=1, T=-2),                           # dF/dt = k v: (N/s)/(m/s) = N/m
    "damper": dict(M=1, T=-1),                           # F = b v: N s/m = kg/s
    "dry_friction": dict(M=1, L=1, T=-2),                # F_k, F_s: forces, N
    "rotational_dry_friction": dict(M=1, L=2, T=-2),     # torques, N m
    "inertia": dict(M=1, L=2),                           # T = J dOmega/dt: N m s^2 = kg m^2
    "torsional_spring": dict(M=1, L=2, T=-2),            # N m/rad
    "rotational_damper": dict(M=1, L=2, T=-1),           # N m s/rad
    "capacitor": dict(M=-1, L=-2, T=4, I=2),             # F = A s/V
    "inductor": dict(M=1, L=2, T=-2, I=-2),              # H = V s/A
    "resistor": dict(M=1, L=2, T=-3, I=-2),              # ohm = V/A
    "fluid_capacitor": dict(M=-1, L=4, T=2),             # m^3/Pa
    "fluid_inertor": dict(M=1, L=-4),                    # Pa s^2/m^3
    "fluid_resistor": dict(M=1, L=-4, T=-1),             # Pa s/m^3
    "thermal_capacitor": dict(M=1, L=2, T=-2, K=-1),     # J/K
    "thermal_resistor": dict(M=-1, L=-2, T=3, K=1),      # K/W
}
SOURCES = {   # what a source delivers: its domain's through or across variable
    "force_source": dict(M=1, L=1, T=-2), "velocity_source": dict(L=1, T=-1),
    "torque_source": dict(M=1, L=2, T=-2), "angular_velocity_source": dict(T=-1),
    "current_source": dict(I=1), "voltage_source": dict(M=1, L=2, T=-3, I=-1),
    "flow_source": dict(L=3, T=-1), "pressure_source": dict(M=1, L=-1, T=-2),
    "heat_source": dict(M=1, L=2, T=-3), "temperature_source": dict(K=1),
}


def test_the_table_covers_every_kind():
    assert set(BY_HAND) | set(SOURCES) == set(KINDS)


@pytest.mark.parametrize("kind", sorted(k for k in BY_HAND if "dry_friction" not in k))
def test_passive_kind_dimension(kind):
    assert KIND_DIMENSIONS[kind] == Dim(**BY_HAND[kind])
    # and through a problem: the element's parameter takes it from its role
    dom = KINDS[kind].domain.name
    src = next(k for k, v in KINDS.items() if v.domain.name == dom and v.role == "through_source")
    p = problem_from_dict({"parameters": {"p": 2, "u": 1}, "element": [
        {"kind": src, "name": "u", "nodes": ["g", "1"]},
        {"kind": kind, "name": "X", "nodes": ["1", "g"], "value": "p"}]})
    dims = symbol_dimensions(p)
    assert dims.symbols[p.symbols["p"]] == Dim(**BY_HAND[kind])
    assert dims.symbols[p.symbols["u"]] == Dim(**SOURCES[src])


@pytest.mark.parametrize("kind", sorted(SOURCES))
@pytest.mark.parametrize("shape, scale", [("step", {}), ("impulse", {"T": 1}),
                                          ("ramp", {"T": -1}), ("sin", {})])
def test_source_amplitude_dimension(kind, shape, scale):
    dom = KINDS[kind].domain.name
    load = next(k for k, v in KINDS.items() if v.domain.name == dom and v.role == "D")
    src = {"kind": kind, "name": "u", "nodes": ["g", "1"], "input": shape, "amplitude": "U"}
    if shape == "sin":
        src["frequency"] = "w"
    p = problem_from_dict({"parameters": {"U": 1, "w": 3, "R": 2}, "element": [
        src, {"kind": load, "name": "R", "nodes": ["1", "g"]}]})
    dims = symbol_dimensions(p)
    want = dict(SOURCES[kind])
    for k, v in scale.items():     # an impulse's area is the source's times s; a ramp's slope /s
        want[k] = want.get(k, 0) + v
    assert dims.symbols[p.symbols["U"]] == Dim(**want)
    if shape == "sin":
        assert dims.symbols[p.symbols["w"]] == Dim(T=-1)


# two-ports: (kind, keys, port domains (from the nodes), {key: dimension by hand})
TWO_PORTS = [
    ("lever", {"l1": "a", "l2": "c"}, ("1", "2"), ("mass", "mass"), {"a": dict(L=1),
                                                                     "c": dict(L=1)}),
    ("gear_pair", {"n1": "a", "n2": "c"}, ("1", "2"), ("inertia", "inertia"),
     {"a": {}, "c": {}}),
    ("gear_pair", {"r1": "a", "r2": "c"}, ("1", "2"), ("inertia", "inertia"),
     {"a": dict(L=1), "c": dict(L=1)}),
    ("belt", {"r1": "a", "r2": "c"}, ("1", "2"), ("inertia", "inertia"),
     {"a": dict(L=1), "c": dict(L=1)}),
    # v = r Omega: (m/s)/(rad/s) = m/rad = m
    ("rack_pinion", {"radius": "a"}, ("1", "2"), ("inertia", "mass"), {"a": dict(L=1)}),
    # v = Q/A: A = (m^3/s)/(m/s) = m^2
    ("piston", {"area": "a"}, ("1", "2"), ("fluid_capacitor", "mass"), {"a": dict(L=2)}),
    # T = K i: K = N m/A = V s/rad = kg m^2 s^-2 A^-1
    ("dc_motor", {"constant": "a"}, ("1", "2"), ("capacitor", "inertia"),
     {"a": dict(M=1, L=2, T=-2, I=-1)}),
    ("electrical_transformer", {"n1": "a", "n2": "c"}, ("1", "2"), ("capacitor", "capacitor"),
     {"a": {}, "c": {}}),
    ("electrical_transformer", {"ratio": "a"}, ("1", "2"), ("capacitor", "capacitor"),
     {"a": {}}),
    # transformer v2 = n v1, translational to rotational: n = (1/s)/(m/s) = 1/m
    ("transformer", {"modulus": "a"}, ("1", "2"), ("mass", "inertia"), {"a": dict(L=-1)}),
    # gyrator v2 = r f1, electrical to rotational: r = (1/s)/A
    ("gyrator", {"modulus": "a"}, ("1", "2"), ("capacitor", "inertia"),
     {"a": dict(T=-1, I=-1)}),
    # gyrator fluid to translational: r = (m/s)/(m^3/s) = 1/m^2
    ("gyrator", {"modulus": "a"}, ("1", "2"), ("fluid_capacitor", "mass"), {"a": dict(L=-2)}),
]


@pytest.mark.parametrize("kind, keys, nodes, storage, want", TWO_PORTS,
                         ids=[f"{t[0]}-{'-'.join(t[1])}" for t in TWO_PORTS])
def test_two_port_dimensions(kind, keys, nodes, storage, want):
    s1, s2 = storage
    dom1 = KINDS[s1].domain.name
    src = next(k for k, v in KINDS.items() if v.domain.name == dom1 and v.role == "through_source")
    el = {"kind": kind, "name": "TP", "nodes": [nodes[0], "g", nodes[1], "g"], **keys}
    if kind in ("transformer", "gyrator"):
        el["domains"] = [dom1, KINDS[s2].domain.name]
    p = problem_from_dict({"parameters": {"a": 2, "c": 3, "S1": 1, "S2": 1, "u": 1},
                           "element": [{"kind": src, "name": "u", "nodes": ["g", nodes[0]]},
                                       {"kind": s1, "name": "S1", "nodes": [nodes[0]]}, el,
                                       {"kind": s2, "name": "S2", "nodes": [nodes[1]]}]})
    dims = symbol_dimensions(p)
    for name, d in want.items():
        assert dims.symbols[p.symbols[name]] == Dim(**d), name
    assert_dimensions(analyze(p))       # and the equations through it are consistent


def test_derived_and_unused_parameters():
    p = problem_from_dict({"parameters": {"b": 2, "M": 1, "F": 1, "z": 4, "wn": "sqrt(k/M)",
                                          "k": 3},
                           "element": [
        {"kind": "force_source", "name": "F", "nodes": ["g", "1"]},
        {"kind": "mass", "name": "M", "nodes": ["1"]},
        {"kind": "spring", "name": "k", "nodes": ["1", "g"]},
        {"kind": "damper", "name": "b2", "nodes": ["1", "g"], "value": "2*b"}]})
    d = symbol_dimensions(p)
    assert d.symbols[p.symbols["b"]] == Dim(M=1, T=-1)      # 2*b is a damping: so is b
    assert d.symbols[p.symbols["wn"]] == Dim(T=-1)          # sqrt((N/m)/kg) = 1/s
    assert p.symbols["z"] not in d.symbols                  # in no role: not judged


def test_readable_si():
    assert [readable(Dim(**d)) for d in (dict(M=1, T=-1), dict(M=1, L=1, T=-1), dict(L=1, T=-2),
                                          dict(M=1, L=2, T=-3, I=-1), dict(M=1, L=-1, T=-2),
                                          dict(K=1), dict(M=1, L=2))] == \
        ["N·s/m", "N·s", "m/s²", "V", "Pa", "K", "kg·m²"]


# --- the engine's check ---------------------------------------------------------------

@pytest.mark.parametrize("path", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_every_example_is_dimensionally_consistent(path):
    p = load_problem(path)
    an = analyze(p)
    assert symbol_dimensions(p).numbers         # judged, not skipped
    assert assert_dimensions(an) is an


def test_a_wrong_equation_is_caught():
    an = analyze(load_problem(ROOT / "examples" / "ps3/example2_spring_mass_damper.toml"))
    eqs = an.equations.equations
    i = next(k for k, e in enumerate(eqs) if e.kind == "elemental" and e.label == "M")
    eq = eqs[i].eq                                  # F_M = M dv_M/dt
    assert eq.rhs.has(sympy.Derivative)
    no_derivative = eq.rhs.replace(lambda e: isinstance(e, sympy.Derivative), lambda e: e.expr)
    # F_M = M v_M: kg m/s is no force
    an.equations.equations[i] = dataclasses.replace(eqs[i], eq=sympy.Eq(eq.lhs, no_derivative,
                                                                         evaluate=False))
    with pytest.raises(DimensionBug, match="elemental equation .* dimensionally inconsistent"):
        assert_dimensions(an)


def test_a_wrong_state_matrix_is_caught():
    an = analyze(load_problem(ROOT / "examples" / "ps3/example2_spring_mass_damper.toml"))
    an.state_space.A[0, 0] = an.state_space.A[0, 0] * an.problem.symbols["M"]
    with pytest.raises(DimensionBug, match="state equation"):
        assert_dimensions(an)


def test_a_wrong_ode_is_caught():
    an = analyze(load_problem(ROOT / "examples" / "ps3/example2_spring_mass_damper.toml"))
    out = an.outputs["x_M"]
    s = out.ode.system.ring.gens[0]
    # the left side times s, the right side not: M x''' + ... = F mixes N/s and N
    out.ode = dataclasses.replace(out.ode, lhs_poly=out.ode.lhs_poly * s)
    with pytest.raises(DimensionBug, match="the ODE of x_M"):
        assert_dimensions(an)


def _random_network(rng, domain):
    """A random connected network of one domain: a storage element on every node,
    random passive elements between nodes, one source."""
    kinds = {k: v for k, v in KINDS.items() if v.domain.name == domain}
    A = next(k for k, v in kinds.items() if v.role == "A")
    others = [k for k, v in kinds.items() if v.role in ("T", "D")]
    role = rng.choice(["through_source", "across_source"])
    src = next(k for k, v in kinds.items() if v.role == role)
    n = rng.randint(1, 3)
    nodes = [str(i) for i in range(1, n + 1)]
    els, params = [], {}

    def add(kind, a, b):
        name = f"{kind[:2]}{len(els)}"
        params[name] = rng.randint(1, 9)
        els.append({"kind": kind, "name": name, "nodes": [a, b]})
    for i, nd in enumerate(nodes):
        add(A, nd, "g")
        add(rng.choice(others), nodes[i - 1] if i else "g", nd)      # a path keeps it connected
    for _ in range(rng.randint(0, 3)):
        a, b = rng.sample(nodes + ["g"], 2)
        add(rng.choice(others), a, b)
    els.append({"kind": src, "name": "u", "nodes": ["g", nodes[-1] if "across" not in
                                                     KINDS[src].role else nodes[0]]})
    params["u"] = 1
    if KINDS[src].role == "across_source":        # an across source in parallel with its A-type
        els = [e for e in els if not (e["kind"] == A and e["nodes"] == [nodes[0], "g"])]
    return {"parameters": params, "element": els}


@pytest.mark.parametrize("seed", range(24))
def test_random_networks_are_dimensionally_consistent(seed):
    rng = random.Random(seed)
    domain = ["translational", "rotational", "electrical", "fluid", "thermal"][seed % 5]
    data = _random_network(rng, domain)
    try:
        p = problem_from_dict(data)
        an = analyze(p, outputs=[n for e in p.elements for n in (e.through, e.across)][:4])
    except SymdynError:
        pytest.skip("an ill-posed random network")
    assert symbol_dimensions(p).numbers
    assert_dimensions(an)


@pytest.mark.parametrize("seed", range(6))
def test_random_two_domain_networks_are_dimensionally_consistent(seed):
    rng = random.Random(100 + seed)
    kind, d1, d2, keys = [("dc_motor", "electrical", "rotational", {"constant": "K0"}),
                          ("rack_pinion", "rotational", "translational", {"radius": "K0"}),
                          ("piston", "fluid", "translational", {"area": "K0"}),
                          ("lever", "translational", "translational", {"l1": "K0", "l2": "K1"}),
                          ("gyrator", "electrical", "translational", {"modulus": "K0"}),
                          ("transformer", "fluid", "rotational", {"modulus": "K0"})][seed]
    left, right = _random_network(rng, d1), _random_network(rng, d2)
    for e in right["element"]:       # the right side's nodes apart, and its source dropped
        e["nodes"] = [n if n == "g" else f"r{n}" for n in e["nodes"]]
        e["name"] = "R_" + e["name"]
    right["element"] = [e for e in right["element"] if not KINDS[e["kind"]].is_source]
    tp = {"kind": kind, "name": "TP", "nodes": ["1", "g", "r1", "g"], **keys}
    if kind in ("gyrator", "transformer"):
        tp["domains"] = [d1, d2]
    params = {**left["parameters"], **{"R_" + k: v for k, v in right["parameters"].items()},
              "K0": 2, "K1": 3}
    try:
        p = problem_from_dict({"parameters": params,
                               "element": left["element"] + [tp] + right["element"]})
        an = analyze(p, outputs=[n for e in p.elements if not e.is_two_port
                                 for n in (e.through, e.across)][-3:])
    except SymdynError:
        pytest.skip("an ill-posed random network")
    assert symbol_dimensions(p).numbers
    assert_dimensions(an)


def test_numbers_on_elements_skip_the_check():
    p = problem_from_dict({"parameters": {"F": 1}, "element": [
        {"kind": "force_source", "name": "F", "nodes": ["g", "1"]},
        {"kind": "mass", "name": "M", "nodes": ["1"], "value": 5},
        {"kind": "damper", "name": "b", "nodes": ["1", "g"], "value": 2}]})
    assert not symbol_dimensions(p).numbers      # 5 stands for kg: nothing to judge
    assert_dimensions(analyze(p))


# --- the checker: a term of the wrong dimension is found first -----------------------------

def _ex(name):
    return load_problem(ROOT / "examples" / f"{name}.toml")


# (example, output, a right ODE by hand, in several forms)
RIGHT = [
    ("ps3/example2_spring_mass_damper", "x_M", [
        "M x'' + b x' + K x = F", "x'' + (b/M) x' + (K/M) x = F/M", "(M D^2 + b D + K) x = F",
        "M*d^2x/dt^2 + b*dx/dt + K*x - F = 0", "x'' + 3 x' + 2 x = F", "F = M x'' + b x' + K x"]),
    ("ps3/problem3", "Omega_J", [            # J Omega' + (b1 + b2) Omega = b1 Omega_source
        "J*Omega_J' + (b1 + b2)*Omega_J = b1*Omega", "J/b1*Omega_J' + (1 + b2/b1)*Omega_J = Omega",
        "4 Omega_J' + 3 Omega_J = Omega"]),
    ("domains/rlc_series", "v_C", [                  # L C v'' + R C v' + v = E
        "L*C*v_C'' + R*C*v_C' + v_C = E", "v_C'' + R/L*v_C' + v_C/(L*C) = E/(L*C)"]),
    ("domains/fluid_tank", "P_C", [                  # C P' + P/R = Qin
        "C*P_C' + P_C/R = Qin", "R*C*P_C' + P_C = R*Qin", "6 P_C' + P_C = 3 Qin"]),
    ("domains/thermal_heater", "T_C", [              # C T' + T/R = qin
        "C*T_C' + T_C/R = qin", "R*C*T_C' + T_C = R*qin"]),
    ("two-ports/lever_two_masses", "x_M2", [           # (M2 + M1 l1²/l2²) x'' + b x' + k x = -(l1/l2) F
        "(M2 + M1*l1^2/l2^2)*x'' + b*x' + k*x = -(l1/l2)*F",
        "(M2*l2^2 + M1*l1^2)*x'' + b*l2^2*x' + k*l2^2*x = -l1*l2*F"]),
]


@pytest.mark.parametrize("name, output, texts", RIGHT, ids=[r[0] for r in RIGHT])
def test_right_answers_have_no_dimension_finding(name, output, texts):
    p = _ex(name)
    for text in texts:
        v = check_ode(p, output, text)
        assert v.correct, (text, v.text())


# (example, output, wrong ODE, the term named, its dimension, the others', the fix or None)
WRONG = [
    ("ps3/example2_spring_mass_damper", "x_M", "M*x'' + b*x + K*x = F", "b*x_M", "N·s",
     "N", "b*x_M'"),
    ("ps3/example2_spring_mass_damper", "x_M", "M*x'' + b*x' + K*x' = F", "K*x_M'", "N/s",
     "N", "K*x_M"),
    ("ps3/problem3", "Omega_J", "J*Omega_J'' + (b1 + b2)*Omega_J = b1*Omega", "J*Omega_J''",
     "W", "N·m", "J*Omega_J'"),
    ("ps3/problem3", "Omega_J", "J*Omega_J' + (b1 + b2)*Omega_J = Omega", "Omega", "1/s",
     "N·m", None),
    # R v_C' is Ω·V/s; times a capacitance (Ω·F = s) it is V, and C is the only one
    ("domains/rlc_series", "v_C", "L*C*v_C'' + R*v_C' + v_C = E", "R*v_C'", None, "V", "C*R*v_C'"),
    ("domains/fluid_tank", "P_C", "C*P_C' + R*P_C = Qin", "P_C*R", None, "m³/s", None),
    ("domains/thermal_heater", "T_C", "C*T_C'' + T_C/R = qin", "C*T_C''", "W/s", "W", "C*T_C'"),
    # two arms of dimension m: which to divide by is left open
    ("two-ports/lever_two_masses", "x_M2", "(M2 + M1)*x'' + b*x' + k*x = -l1*F", "F*l1", "N·m", "N",
     None),
    # a missing stiffness: K is the only parameter of dimension N/m
    ("ps3/example2_spring_mass_damper", "x_M", "M*x'' + b*x' + x = F", "x_M", "m", "N",
     "K*x_M"),
    ("ps3/example2_spring_mass_damper", "x_M", "M*x'' + b*x' + K*M*x = F", "K*M*x_M", "N·kg",
     "N", "K*x_M"),
]


@pytest.mark.parametrize("name, output, text, term, got, want, fix", WRONG,
                         ids=[f"{w[0]}-{w[3]}" for w in WRONG])
def test_a_term_of_the_wrong_dimension_is_found_first(name, output, text, term, got, want, fix):
    v = check_ode(_ex(name), output, text)
    assert not v.correct
    f = v.findings[0]
    assert f.kind == "dimension" and f.term == term and f.expected == want
    assert got is None or f.given == got
    assert f"`{term}` has dimension" in f.message and f"has {want}" in f.message
    assert (f"did you mean `{fix}`?" in f.message) if fix else "did you mean" not in f.message
    assert sum(x.kind == "dimension" for x in v.findings) == 1


def test_the_message_works_out_the_dimension_factor_by_factor():
    v = check_ode(_ex("ps3/example2_spring_mass_damper"), "x_M", "M*x'' + b*x = F")
    assert v.findings[0].message == ("The term `b*x_M` has dimension N·s/m·m = N·s, but "
                                     "`M*x_M''` has N; did you mean `b*x_M'`?")


def test_a_sum_inside_a_term_and_an_exponent_are_judged():
    p = _ex("ps3/example2_spring_mass_damper")
    (f, *_) = check_ode(p, "x_M", "M*(x'' + b*x') + K*x = F").findings
    assert f.kind == "dimension" and f.message.startswith("Inside `")
    (f, *_) = check_response(p, "x_M", "F/K*(1 - exp(-b*t))").findings
    assert f.kind == "dimension" and "must be dimensionless" in f.message


def test_responses_are_judged_against_the_output():
    p = _ex("domains/fluid_tank")       # P_C = R Qin (1 - exp(-t/(R C))) by hand
    assert check_response(p, "P_C", "R*Qin*(1 - exp(-t/(R*C)))").correct
    assert check_response(p, "P_C", "3*(1 - exp(-t/6))").correct      # numbers: not judged
    v = check_response(p, "P_C", "Qin*(1 - exp(-t/(R*C)))")
    assert v.findings[0].kind == "dimension" and v.findings[0].expected == "Pa"
    assert v.findings[0].given == "m³/s"


def test_numbers_stand_for_values():
    """A student who writes numbers is not judged on them: 5 x'' may be M x''."""
    p = _ex("ps3/example2_spring_mass_damper")
    v = check_ode(p, "x_M", "2 x'' + 3 x' + 2 x = F")
    assert v.findings and all(f.kind != "dimension" for f in v.findings)


@pytest.mark.parametrize("value", ["k + b", "b + 1", "2*k", "k/b", "b"])
def test_an_authors_inconsistent_value_is_no_internal_error(value):
    """A value that mixes dimensions (``k + b`` on a damper) is the author's: the
    engine does not blame itself for the equations it carries into."""
    p = problem_from_dict({"parameters": {"M": 1, "k": 2, "b": 3, "F": 1}, "element": [
        {"kind": "force_source", "name": "F", "nodes": ["g", "1"]},
        {"kind": "mass", "name": "M", "nodes": ["1"]},
        {"kind": "spring", "name": "k", "nodes": ["1", "g"]},
        {"kind": "damper", "name": "d", "nodes": ["1", "g"], "value": value}]})
    assert_dimensions(analyze(p))
    assert symbol_dimensions(p).numbers == (value in ("k/b", "b"))
