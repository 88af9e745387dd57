"""The drawing of nonlinear elements: dry friction and elements with a ``law``.

Dry friction to ground is the body resting on a rough floor (the friction
lining under it, the hatched floor), or a disk on a brake; between two bodies
a pad sliding on a plate, or a clutch between two disks. An element with a
nonlinear law keeps its symbol and is named as a function of its variable:
``k(x)``, ``c(v)``, ``K(θ)``. Every nonlinear example and every problem of
tests/data/draw with friction or a law draws cleanly with its own layout (no
fallback), in SVG and TikZ, and each friction symbol is where its element is.
"""

from __future__ import annotations

import random
from pathlib import Path

import pytest

from symdyn.model.problem import load_problem, problem_from_dict
from symdyn.presentation.schematics import friction as sym
from symdyn.presentation.schematics.checks import _on_segment
from symdyn.presentation.schematics.drawing import (_Layout, check_drawing, schematic,
                                                    schematic_svg, schematic_tikz)

ROOT = Path(__file__).resolve().parents[3]
DATA = ROOT / "tests" / "data" / "draw"
NONLINEAR = sorted((ROOT / "examples" / "nonlinear").glob("*.toml"))
NEW = [DATA / f"{n}.toml" for n in ("friction_ground", "friction_two_masses", "brake",
                                      "clutch", "pendulum_driven", "hardening_base")]
GROUND = ("g", "0", "ground")
EPS = 1e-6


def _matches_model(problem, s):
    """Each element is drawn, its ends on the bodies of its own nodes."""
    for el in problem.elements:
        assert el.name in s.ends, f"{el.name} is not drawn"
        drawn = {"g" if n in GROUND else n for n, _ in s.ends[el.name]}
        want = {"g" if n in GROUND else n for n in el.nodes}
        if el.is_two_port:        # a port's ground is its frame
            drawn, want = drawn - {"g"}, want - {"g"}
        if len(want) == 2 and "g" in want and drawn == want - {"g"}:
            continue          # a mass or an arrow: drawn on its body, ground implied
        assert drawn == want, f"{el.name}: drawn on {drawn}, the file says {want}"


def _box(s, name, cls=None):
    """The box of the symbol drawn for element ``name`` (of class ``cls``)."""
    boxes = [e.get_bbox(transform=True) for kind, n, e in s.parts
             if kind == "element" and n == name and (cls is None or isinstance(e, cls))]
    assert boxes, f"no symbol drawn for {name}"
    return (min(b[0] for b in boxes), min(b[1] for b in boxes), max(b[2] for b in boxes),
            max(b[3] for b in boxes))


def _part(s, name):
    (e,) = [e for kind, n, e in s.parts if kind == "element" and n == name]
    return e


def _labels(s):
    return [t for t, _, _ in s.labels]


def _label_box(s, text):
    (r,) = [r for t, r, _ in s.labels if t == text]
    return r


def _build(elements, figure=None, parameters=None):
    d = {"title": "t", "parameters": parameters or {}, "element": elements,
         "solve": {"outputs": []}}
    if figure:
        d["figure"] = figure
    return problem_from_dict(d)


def _e(kind, name, nodes, **kw):
    return dict(kind=kind, name=name, nodes=nodes, **kw)


FR = {"kinetic": 2, "static": 3}


@pytest.mark.parametrize("path", NONLINEAR + NEW, ids=[p.stem for p in NONLINEAR + NEW])
@pytest.mark.parametrize("values", [False, True])
def test_nonlinear_problems_draw_cleanly_with_their_own_layout(path, values):
    problem = load_problem(path)
    own = _Layout(problem, values).run()            # the problem's own [figure], no fallback
    assert check_drawing(own, problem) == []
    s = schematic(problem, values=values)
    assert check_drawing(s, problem) == []
    _matches_model(problem, s)
    svg = schematic_svg(problem, values=values)
    assert svg.startswith("<svg") and "</svg>" in svg
    tikz = schematic_tikz(problem, values=values)
    assert "\\begin{tikzpicture}" in tikz and "\\end{tikzpicture}" in tikz


def test_the_seed_example_rests_on_a_rough_floor():
    p = load_problem(ROOT / "examples" / "nonlinear" / "seed_kinetic_friction.toml")
    s = schematic(p)
    assert isinstance(_part(s, "f"), sym.RoughSurface)
    x0, y0, x1, y1 = s.bodies["1"]
    bx0, by0, bx1, by1 = _box(s, "f")
    assert by1 == pytest.approx(y0)                 # right under the mass
    assert bx0 <= x0 + EPS and bx1 >= x1 - EPS       # along all of its face
    assert y0 - by0 < 0.5


def test_a_block_on_a_rough_floor_joined_to_its_wall():
    p = load_problem(DATA / "friction_ground.toml")
    s = schematic(p)
    x0, y0, x1, y1 = s.bodies["1"]
    bx0, by0, bx1, by1 = _box(s, "f", sym.RoughSurface)
    assert by1 == pytest.approx(y0) and bx0 <= x0 and bx1 >= x1
    ends = dict(s.ends["f"])
    assert ends["1"][1] == pytest.approx(y0) and x0 < ends["1"][0] < x1
    assert any(_on_segment(ends["g"], g) for g in s.grounds)
    floor = ends["g"][1]
    # the floor runs on to the wall of the spring k, and the wall down to it
    (wall,) = [pt for n, pt in s.ends["k"] if n == "g"]
    assert any(_on_segment((wall[0] + 0.1, floor), g) for g in s.grounds)
    assert any(_on_segment((wall[0], floor + 0.05), g) for g in s.grounds)
    # the friction's name under the floor, under its body
    lx0, ly0, lx1, ly1 = _label_box(s, "$f$")
    assert ly1 < by0 and x0 < (lx0 + lx1) / 2 < x1


def test_friction_between_two_masses_is_a_pad_between_them():
    p = load_problem(DATA / "friction_two_masses.toml")
    s = schematic(p)
    a, b = s.bodies["1"], s.bodies["2"]
    assert isinstance(_part(s, "f"), sym.FrictionPad)
    bx0, by0, bx1, by1 = _box(s, "f")
    assert a[2] <= bx0 and bx1 <= b[0]                        # in the gap between them
    assert max(a[1], b[1]) <= by0 and by1 <= min(a[3], b[3])  # on the level of both
    assert dict(s.ends["f"]).keys() == {"1", "2"}


def test_a_brake_on_a_disk_and_a_clutch_between_two():
    p = load_problem(DATA / "brake.toml")
    s = schematic(p)
    brake = _part(s, "brake")
    assert isinstance(brake, sym.Brake)
    x0, y0, x1, y1 = s.bodies["1"]
    bx0, by0, bx1, by1 = _box(s, "brake")
    assert by1 == pytest.approx(y0) and bx0 <= x0 and bx1 >= x1    # on the disk's rim
    assert dict(s.ends["brake"])["g"] == pytest.approx(brake.foot)
    assert brake.frame in s.grounds
    p = load_problem(DATA / "clutch.toml")
    s = schematic(p)
    assert isinstance(_part(s, "C"), sym.Clutch)
    a, b = s.bodies["1"], s.bodies["2"]
    bx0, by0, bx1, by1 = _box(s, "C")
    assert a[2] <= bx0 and bx1 <= b[0] and a[1] <= by0 and by1 <= a[3]


def test_nonlinear_laws_are_named_as_functions():
    s = schematic(load_problem(DATA / "hardening_base.toml"), values=True)
    labels = _labels(s)
    assert "$k(x)$" in labels and "$c(v)$" in labels       # no value: a law, not a number
    assert "$M$ = 1 kg" in labels
    s = schematic(load_problem(DATA / "pendulum_driven.toml"))
    assert "$K(\\theta)$" in _labels(s)
    assert "K(\\theta)" in schematic_tikz(load_problem(DATA / "pendulum_driven.toml"))
    p = _build([_e("voltage_source", "V", ["g", "1"]), _e("resistor", "R", ["1", "g"],
                                                          law="v^3/R0")], parameters={"R0": 2})
    assert "$R(v)$" in _labels(schematic(p))
    # a user's label is kept as written; a law that is linear is the linear element
    p = _build([_e("mass", "M", ["1"]), _e("spring", "k", ["1", "g"], law="k0*x + x^3"),
                _e("damper", "b", ["1", "g"], law="b0*v")],
               figure={"labels": {"k": "hardening spring"}}, parameters={"M": 1, "k0": 1, "b0": 1})
    assert "hardening spring" in _labels(schematic(p)) and "$b$" in _labels(schematic(p))


def test_friction_values():
    s = schematic(load_problem(DATA / "friction_ground.toml"), values=True)
    assert "$f$: $F_{k}$ = 4 N, $F_{s}$ = 6 N" in _labels(s)
    s = schematic(load_problem(DATA / "brake.toml"), values=True)
    assert "$brake$: $T_{k}$ = 1 N m, $T_{s}$ = 1.5 N m" in _labels(s)     # a torque
    p = _build([_e("mass", "M", ["1"]), _e("dry_friction", "f", ["1", "g"], kinetic=2)],
               parameters={"M": 1})
    assert "$f$: $F_{k}$ = 2 N" in _labels(schematic(p, values=True))    # F_s = F_k


@pytest.mark.parametrize("direction", ["down", "up"])
def test_a_vertical_row_rubs_on_a_wall_beside_it(direction):
    p = _build([_e("mass", "M", ["1"]), _e("spring", "k", ["1", "g"]),
                _e("dry_friction", "f", ["1", "g"], **FR), _e("force_source", "F", ["g", "1"])],
               figure={"direction": direction}, parameters={"M": 1, "k": 1, "F": 1})
    s = _Layout(p).run()
    assert check_drawing(s, p) == []
    x0, y0, x1, y1 = s.bodies["1"]
    bx0, by0, bx1, by1 = _box(s, "f", sym.RoughSurface)
    assert bx1 == pytest.approx(x0) and by0 <= y0 and by1 >= y1      # left of it, along it


def test_neighbours_on_one_floor():
    p = _build([_e("mass", "M1", ["1"]), _e("mass", "M2", ["2"]), _e("spring", "k1", ["1", "g"]),
                _e("spring", "k2", ["1", "2"]), _e("dry_friction", "f1", ["1", "g"], **FR),
                _e("dry_friction", "f2", ["2", "g"], **FR), _e("force_source", "F", ["g", "2"])],
               parameters={"M1": 1, "M2": 3, "k1": 1, "k2": 1, "F": 1})
    s = _Layout(p).run()
    assert check_drawing(s, p) == []
    f1, f2 = dict(s.ends["f1"])["g"], dict(s.ends["f2"])["g"]
    assert f1[1] == pytest.approx(f2[1])                     # one level
    between = ((s.bodies["1"][2] + s.bodies["2"][0]) / 2, f1[1])
    assert any(_on_segment(between, g) for g in s.grounds)   # one floor under both


def test_friction_on_a_body_with_elements_to_the_floor_is_one_of_them():
    """M2 in the middle of its row has a damper to the floor: its friction hangs
    from it to the floor too, a pad on a plate, beside the damper."""
    p = _build([_e("mass", "M1", ["1"]), _e("mass", "M2", ["2"]), _e("mass", "M3", ["3"]),
                _e("spring", "k1", ["1", "2"]), _e("spring", "k2", ["2", "3"]),
                _e("damper", "b", ["2", "g"]), _e("dry_friction", "f", ["2", "g"], **FR),
                _e("force_source", "F", ["g", "1"])],
               parameters={"M1": 1, "M2": 1, "M3": 1, "k1": 1, "k2": 1, "b": 1, "F": 1})
    s = _Layout(p).run()
    assert check_drawing(s, p) == []
    assert isinstance(_part(s, "f"), sym.FrictionPad)
    x0, y0, x1, y1 = s.bodies["2"]
    bx0, by0, bx1, by1 = _box(s, "f")
    assert x0 < bx0 and bx1 < x1 and by1 <= y0 + EPS


def test_rotational_friction_everywhere():
    """A brake on a massless shaft end, a brake beside a damper to the floor (a
    clutch to the frame), a clutch carried over a disk, brakes on both sides of
    a gear pair."""
    cases = [               # (elements, the symbol of each friction)
        ([_e("torque_source", "T", ["g", "1"]), _e("inertia", "J", ["1"]),
         _e("torsional_spring", "K", ["1", "2"]),
         _e("rotational_dry_friction", "Fr", ["2", "g"], **FR)], {"Fr": sym.Brake}),
        ([_e("torque_source", "T", ["g", "1"]), _e("inertia", "J1", ["1"]),
         _e("torsional_spring", "K1", ["1", "2"]), _e("inertia", "J2", ["2"]),
         _e("torsional_spring", "K2", ["2", "3"]), _e("inertia", "J3", ["3"]),
         _e("rotational_dry_friction", "Fr", ["2", "g"], **FR),
         _e("rotational_damper", "B", ["2", "g"]),
         _e("rotational_dry_friction", "Fc", ["1", "3"], **FR)],
         {"Fr": sym.Clutch, "Fc": sym.Clutch}),
        ([_e("torque_source", "T", ["g", "a"]), _e("inertia", "J1", ["a"]),
         _e("gear_pair", "G", ["a", "g", "b", "g"], n1=1, n2=2), _e("inertia", "J2", ["b"]),
         _e("rotational_dry_friction", "Fb", ["b", "g"], **FR),
         _e("rotational_dry_friction", "Fa", ["a", "g"], **FR)],
         {"Fa": sym.Brake, "Fb": sym.Brake}),
    ]
    for els, symbols in cases:
        prm = {e["name"]: 1 for e in els if "kinetic" not in e and e["kind"] != "gear_pair"}
        p = _build(els, parameters=prm)
        for values in (False, True):
            s = _Layout(p, values).run()
            assert check_drawing(s, p) == [], els
            _matches_model(p, s)
        for name, cls in symbols.items():
            assert isinstance(_part(s, name), cls), name
        for name in symbols:
            if isinstance(_part(s, name), sym.Brake):       # under its disk, on its rim
                (node,) = [n for n, _ in s.ends[name] if n != "g"]
                x0, y0, x1, y1 = s.bodies[node]
                bx0, by0, bx1, by1 = _box(s, name)
                assert by1 == pytest.approx(y0) and bx0 <= x0 and bx1 >= x1


def _random_friction_chain(rng, n):
    """A chain of n masses (some massless), springs, dampers and dry friction
    between neighbours and to ground, a force or a velocity source."""
    els, k = [], 0

    def add(kind, nodes, **kw):
        nonlocal k
        k += 1
        els.append(dict(kind=kind, name=f"{kind[0]}{k}", nodes=nodes, **kw))

    nodes = [str(i + 1) for i in range(n)]
    for a in nodes:
        if rng.random() < 0.85:
            add("mass", [a])
    kinds = ["spring", "damper", "dry_friction"]
    for a, b in zip(nodes, nodes[1:]):
        for _ in range(rng.randint(1, 2)):
            kind = rng.choice(kinds)
            add(kind, [a, b], **(FR if kind == "dry_friction" else {}))
    for a in nodes:
        for _ in range(rng.choice([0, 1, 1, 2])):
            kind = rng.choice(kinds)
            add(kind, [a, "g"], **(FR if kind == "dry_friction" else {}))
    if rng.random() < 0.7:
        add("force_source", ["g", rng.choice(nodes)])
    else:
        els = [e for e in els if e["nodes"] != [nodes[0]]]
        add("velocity_source", ["g", nodes[0]])
    prm = {e["name"]: 1 for e in els if e["kind"] != "dry_friction"}
    fig = {"direction": rng.choice(["right", "right", "up", "down"])}
    return _build(els, figure=fig, parameters=prm)


@pytest.mark.parametrize("seed", range(16))
def test_random_chains_with_friction_draw_cleanly(seed):
    rng = random.Random(900 + seed)
    p = _random_friction_chain(rng, rng.randint(1, 4))
    s = schematic(p, values=bool(seed % 2))
    assert check_drawing(s, p) == []
    _matches_model(p, s)
    schematic_tikz(p)
