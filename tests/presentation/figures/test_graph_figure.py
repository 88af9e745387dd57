"""The linear graph's figure (issue #14): clear labels, no branch through a
node it does not join, none along another, fonts never shrunk.

The checks measure the drawing independently of the layout's own placer:

* a label's box is centred on its ``label_at``; its width is
  ``svg.text_width`` of its text at the font size drawn (``label_pt`` for
  branches, ``small_pt`` for nodes, grounds and links), its height one em
  plus 0.3 em per level of subscript, both in layout units (``unit_pt``);
* a branch is the polyline drawn: a drop's points, an arc's cubic Bezier
  sampled (evaluated here by de Casteljau, not by the module), a ground
  line, a two-port's link;
* no label box meets another label box, any branch (its own included: a
  label stands clear of its own stroke, at an offset from its anchor), any
  node's dot, a source's circle or a port's box;
* no branch comes within a dot and a half of a node it does not join, and
  no two branches run along each other (share more than a crossing).
"""

import glob
import math
import random

import pytest

from symdyn.derivation.graph import build_graph
from symdyn.model.problem import load_problem, problem_from_dict
from symdyn.presentation.figures.graph import graph_layout, graph_svg, ground_tex, link_tex
from symdyn.presentation.text.latex import name_latex, port_latex
from symdyn.presentation.figures.svg import math_runs, text_width
from conftest import EXAMPLE_FILES, ROOT

EXAMPLES = [str(p.relative_to(ROOT)) for p in EXAMPLE_FILES]
DOT = 2.0           # the dot's radius in points (TikZ: circle (2pt); SVG: r=2)


def _bezier(p0, c1, c2, p1, n=60):
    out = []
    for i in range(n + 1):
        t = i / n
        pts = [p0, c1, c2, p1]
        while len(pts) > 1:
            pts = [((1 - t) * a[0] + t * b[0], (1 - t) * a[1] + t * b[1])
                   for a, b in zip(pts, pts[1:])]
        out.append(pts[0])
    return out


def _polyline(e):
    if e["curved"]:
        (p0, p1), (c1, c2) = e["points"], e["controls"]
        return _bezier(p0, c1, c2, p1)
    return [tuple(p) for p in e["points"]]


def _box(at, tex, pt, unit):
    runs = math_runs(tex)
    w = text_width(runs, pt) / unit
    sub = max((-r.level for r in runs if r.level < 0), default=0)
    h = pt * (1 + 0.3 * sub) / unit
    return (at[0] - w / 2, at[1] - h / 2, at[0] + w / 2, at[1] + h / 2)


def _seg_box(p, q, box, n=20):
    """Does segment pq come inside the box? (sampled finely)"""
    x0, y0, x1, y1 = box
    for i in range(n + 1):
        t = i / n
        x, y = p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])
        if x0 < x < x1 and y0 < y < y1:
            return True
    return False


def _dist_seg(pt, p, q):
    dx, dy = q[0] - p[0], q[1] - p[1]
    L = dx * dx + dy * dy
    t = 0 if L == 0 else max(0.0, min(1.0, ((pt[0] - p[0]) * dx + (pt[1] - p[1]) * dy) / L))
    return math.hypot(pt[0] - p[0] - t * dx, pt[1] - p[1] - t * dy)


def _dist(pt, line):
    return min(_dist_seg(pt, p, q) for p, q in zip(line, line[1:]))


def _meet(a, b):
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def _texts(lg):
    """Each label's LaTeX, as the sheet prints it."""
    t = {b.name: name_latex(b.name) if b.port is None else port_latex(b.element.name, b.port)
         for b in lg.branches}
    t.update({el.name: name_latex(el.name) for el, _, _ in lg.two_ports()})
    return t


def check(lay, lg):
    """A list of what is wrong with a layout (empty when it is clear)."""
    tex = _texts(lg)
    unit, pt, small = lay["unit_pt"], lay["label_pt"], lay["small_pt"]
    dot = DOT / unit
    labels = [(f"label {e['name']}", _box(e["label_at"], tex[e["name"]], pt, unit))
              for e in lay["edges"]]
    labels += [(f"node {n['name']}", _box(n["label_at"], f"\\mathrm{{{n['name']}}}", small,
                                          unit)) for n in lay["nodes"]]
    labels += [(f"ground {p['domain']}", _box(p["label_at"], ground_tex(p["domain"]), small, unit))
               for p in lay["planes"]]
    labels += [(f"link {c['name']}", _box(c["label_at"], link_tex(
        tex[c["name"]], c["law"], c["modulus"] if c["show_modulus"] else None), small, unit))
               for c in lay["couplings"]]
    lines = [(f"branch {e['name']}", _polyline(e)) for e in lay["edges"]]
    lines += [(f"ground line {p['domain']}", [(p["x1"], p["y"]), (p["x2"], p["y"])])
              for p in lay["planes"]]
    lines += [(f"link {c['name']}", [tuple(p) for p in c["points"]]) for c in lay["couplings"]]
    solids = [(f"dot {n['name']}", (n["x"] - dot, n["y"] - dot, n["x"] + dot, n["y"] + dot))
              for n in lay["nodes"]]
    for e in lay["edges"]:
        r = 0.2 if e["kind"] == "source" else 0.16 if e["kind"] == "two_port" else 0
        if r:
            mx, my = e["mid"]
            solids.append((f"symbol {e['name']}", (mx - r, my - r, mx + r, my + r)))
    bad = []
    for i, (na, a) in enumerate(labels):
        bad += [f"{na} meets {nb}" for nb, b in labels[i + 1:] if _meet(a, b)]
        bad += [f"{na} meets {nb}" for nb, b in solids if _meet(a, b)]
        bad += [f"{na} meets {nl}" for nl, line in lines
                if any(_seg_box(p, q, a) for p, q in zip(line, line[1:]))]
    ends = {}
    for e in lay["edges"]:
        ends[e["name"]] = {tuple(e["points"][0]), tuple(e["points"][-1])}
    for e, (nl, line) in zip(lay["edges"], lines):
        for n in lay["nodes"]:
            if (n["x"], n["y"]) not in ends[e["name"]] and _dist((n["x"], n["y"]), line) < 1.5 * dot:
                bad.append(f"{nl} passes through node {n['name']}")
    branch_lines = lines[:len(lay["edges"])]
    for i, (na, a) in enumerate(branch_lines):
        inner = [p for p in _resample(a) if min(math.dist(p, a[0]), math.dist(p, a[-1])) > 0.3]
        for nb, b in branch_lines[i + 1:]:
            close = sum(1 for p in inner if _dist(p, b) < 0.03)
            if close > 3:
                bad.append(f"{na} runs along {nb}")
    return bad


def _resample(line, step=0.05):
    out = []
    for p, q in zip(line, line[1:]):
        n = max(1, int(math.dist(p, q) / step))
        out += [(p[0] + (q[0] - p[0]) * i / n, p[1] + (q[1] - p[1]) * i / n) for i in range(n)]
    return out + [line[-1]]


@pytest.mark.parametrize("path", EXAMPLES)
def test_examples_are_clear(path):
    lg = build_graph(load_problem(path))
    lay = graph_layout(lg)
    assert check(lay, lg) == []
    # fonts are never scaled: branch labels \small, the rest \footnotesize (11pt body)
    assert lay["label_pt"] >= 9 and lay["small_pt"] >= 9 and lay["text_scale"] == 1.0
    assert lay["width"] * lay["unit_cm"] <= 16.6, "wider than the text"
    assert graph_svg(lay).startswith("<svg")


def _random_problem(rng):
    n = rng.randint(1, 6)
    nodes = [str(i) for i in range(1, n + 1)]
    els = [{"kind": "force_source", "name": "F", "nodes": ["g", "1"], "input": "step"}]
    count = {"spring": 0, "damper": 0, "mass": 0}

    def add(kind, nds):
        count[kind] += 1
        els.append({"kind": kind, "name": f"{'kbm'[list(count).index(kind)]}{count[kind]}",
                    "nodes": nds})

    add("mass", ["1"])
    for i in range(2, n + 1):            # a spanning tree
        add(rng.choice(["spring", "damper"]), [str(rng.randint(1, i - 1)), str(i)])
    while len(els) < rng.randint(len(els), 12):
        kind = rng.choice(["spring", "damper", "mass"])
        if kind == "mass":
            add("mass", [rng.choice(nodes)])
        else:
            a, b = rng.sample(nodes + ["g"], 2)
            add(kind, [a, b])
    return {"title": "random", "statement": "", "element": els, "solve": {"outputs": []}}


@pytest.mark.parametrize("seed", range(40))
def test_random_graphs_are_clear(seed):
    rng = random.Random(seed)
    lg = build_graph(problem_from_dict(_random_problem(rng)))
    assert len(lg.branches) <= 12
    assert check(graph_layout(lg), lg) == []


def test_checker_finds_faults():
    """The checks are not vacuous: a moved label, a branch through a node."""
    lg = build_graph(load_problem("examples/mechanical/three_dof.toml"))
    lay = graph_layout(lg)
    e = lay["edges"][1]
    e["label_at"] = list(e["mid"])
    assert any(f"label {e['name']} meets branch {e['name']}" in b for b in check(lay, lg))
    lay = graph_layout(lg)
    n1, n3 = (n for n in lay["nodes"] if n["name"] in "13" and len(n["name"]) == 1)
    wire = next(e for e in lay["edges"] if not e["curved"])
    wire["points"] = [[n1["x"], n1["y"]], [n3["x"] + 1, n3["y"]]]
    assert any("passes through node" in b for b in check(lay, lg))


def test_parallel_branches_are_separate_arcs():
    lg = build_graph(problem_from_dict({
        "title": "t", "statement": "", "solve": {"outputs": []}, "element": [
            {"kind": "force_source", "name": "F", "nodes": ["g", "1"]},
            {"kind": "mass", "name": "m", "nodes": ["2"]},
            {"kind": "spring", "name": "k", "nodes": ["1", "2"]},
            {"kind": "damper", "name": "b", "nodes": ["1", "2"]}]}))
    lay = graph_layout(lg)
    arcs = [e for e in lay["edges"] if e["curved"]]
    assert len(arcs) == 2 and arcs[0]["mid"][1] != arcs[1]["mid"][1]
    assert check(lay, lg) == []


def test_multi_domain_side_by_side_with_links():
    lay = graph_layout(build_graph(load_problem("examples/two-ports/dc_motor_gear.toml")))
    planes = sorted(lay["planes"], key=lambda p: p["x1"])
    assert [p["domain"] for p in planes] == ["electrical", "rotational"]
    assert planes[0]["x2"] < planes[1]["x1"] and planes[0]["y"] == planes[1]["y"]
    lg = build_graph(load_problem("examples/two-ports/dc_motor_gear.toml"))
    assert {c["name"]: c["law"] for c in lay["couplings"]} == {
        el.name: el.law.value for el, _, _ in lg.two_ports()}
    # the motor's link crosses from the last electrical node's drop to the first
    # rotational node's drop
    mot = next(c for c in lay["couplings"] if c["name"] == "mot")
    assert mot["points"][0][0] < planes[0]["x2"] < planes[1]["x1"] < mot["points"][-1][0]


def test_too_wide_goes_on_two_rows(monkeypatch):
    """On a narrower page the two subgraphs stack, unshrunk and still clear."""
    import symdyn.presentation.figures.graph as gf
    lg = build_graph(load_problem("examples/two-ports/dc_motor_gear.toml"))
    wide = graph_layout(lg)
    monkeypatch.setattr(gf, "PAGE_CM", 8.0)
    lay = graph_layout(lg)
    assert sorted(p["y"] for p in lay["planes"])[0] < 0 == max(p["y"] for p in lay["planes"])
    assert lay["width"] < wide["width"] and lay["unit_cm"] == wide["unit_cm"]
    assert lay["label_pt"] == wide["label_pt"]
    assert check(lay, lg) == []
