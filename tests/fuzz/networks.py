"""Hypothesis strategies drawing valid linear networks (issue 34, part 2) as
:class:`laplace_model.System` objects, written from the README's format only.

:func:`networks` draws, with every choice an ``st.integers``/``st.sampled_from``
so that hypothesis shrinks a failure to the smallest network that shows it:

* one to three subnets of any domain (electrical, translational, rotational,
  fluid, thermal) of 1 to 3 nodes, each node joined to ground or an earlier node
  by a T- or D-type element, an A-type store on it (a capacitor to ground written
  on its one node or on [node, "g"]), extra elements between any two nodes
  (two masses on one node, a capacitor between nodes: capacitor loops; springs or
  inductors meeting at a node with nothing else: springs in series, inductor cut
  sets);
* the subnets joined in a chain or a star by the README's two-ports: gear pair
  (teeth or radii, reversed or not), lever (pivot between or at an end), belt
  (open or crossed), rack and pinion, piston, DC motor, electrical transformer,
  bare transformer and gyrator (a modulus of either sign, any two domains), each
  port written [node, "g"] or ["g", node]; stores on both sides make dependent
  storage (inertias on both shafts of a gear);
* one to three through or across sources on ["g", n], [n, "g"] or [n, m], each a
  step, impulse, ramp, sin, cos, exp or constant input with random rational
  amplitude and frequency or rate;
* random rational values, all numbers or all named parameters (the symbolic
  derivation);
* the state at 0-: at rest (a constant input's steady state where the DC balances
  fix it), every store given consistent values (dependent storage agreeing), or
  some given and the rest at rest;
* 2 to 8 energy stores, a nonsingular network, and 1 to 3 outputs each moved by
  some source: storage variables, dampers' and resistors' through and across
  variables, displacements, two-port port variables.
"""

from __future__ import annotations

from fractions import Fraction

import sympy
from hypothesis import assume, settings
from hypothesis import strategies as st

from laplace_model import DOMAINS, PARAMETRIC, PREFIX, Element, System, s, twoport

__all__ = ["networks", "fuzz_examples", "TWOPORTS", "SHAPES"]

DOMAIN_ORDER = ["trans", "elec", "rot", "fluid", "therm"]
#: the two-ports of the README's table: their ports' domains (None: any two)
TWOPORTS = {"gear_pair": ("rot", "rot"), "lever": ("trans", "trans"), "belt": ("rot", "rot"),
            "rack_pinion": ("rot", "trans"), "piston": ("fluid", "trans"), "dc_motor": ("elec", "rot"),
            "electrical_transformer": ("elec", "elec"), "transformer": None, "gyrator": None}
POWER_DOMAINS = ["trans", "elec", "rot", "fluid"]
SHAPES = ["step", "impulse", "ramp", "sin", "cos", "exp", "constant"]
PICKS = [0, 1, -1, 2, Fraction(1, 2), -2, 3]


def fuzz_examples(n):
    """``n`` examples in CI (the default profile, derandomized), the profile's
    own count under a longer one (``--hypothesis-profile long``)."""
    return max(n, settings.default.max_examples) if settings.default.max_examples > 100 else n


def rational(draw, top=6, bottom=4):
    return Fraction(draw(st.integers(1, top)), draw(st.integers(1, bottom)))


def amplitude(draw):
    return Fraction(draw(st.integers(1, 5)) * draw(st.sampled_from([1, -1])), draw(st.integers(1, 2)))


def twoport_keys(draw, kind):
    if kind == "gear_pair":
        if draw(st.booleans()):
            keys = {"r1": rational(draw), "r2": rational(draw)}
        else:
            keys = {"n1": draw(st.sampled_from([20, 10, 30, 40, 15])),
                    "n2": draw(st.sampled_from([40, 20, 30, 10, 25]))}
        rev = draw(st.sampled_from([None, False, True]))
        return keys | ({} if rev is None else {"reverse": rev})
    if kind == "lever":
        pivot = draw(st.sampled_from([None, "end", "between"]))
        return {"l1": rational(draw), "l2": rational(draw)} | ({} if pivot is None else {"pivot": pivot})
    if kind == "belt":
        crossed = draw(st.sampled_from([None, True, False]))
        return {"r1": rational(draw), "r2": rational(draw)} | ({} if crossed is None else {"crossed": crossed})
    if kind == "rack_pinion":
        return {"radius": rational(draw)}
    if kind == "piston":
        return {"area": rational(draw)}
    if kind == "dc_motor":
        return {"constant": rational(draw)}
    if kind == "electrical_transformer":
        return {"n1": draw(st.integers(1, 4)), "n2": draw(st.integers(1, 4))}
    return {"modulus": rational(draw) * draw(st.sampled_from([1, -1]))}


class Drawn(System):
    """A drawn network: the System with what the strategy knows besides."""

    def __init__(self):
        super().__init__(0, "fuzz network")
        self.count, self.node_count, self.subnets = {}, {}, []
        self.mode = "rest"

    def name(self, prefix):
        self.count[prefix] = self.count.get(prefix, 0) + 1
        return f"{prefix}{self.count[prefix]}"

    def new_nodes(self, domain, n):
        p = PREFIX[domain]
        start = self.node_count.get(p, 0)
        self.node_count[p] = start + n
        return [f"{p}{start + k + 1}" for k in range(n)]

    def stores(self):
        return sum(e.role in "AT" for e in self.elements)

    def candidates(self):
        out = list(self.storage())
        for e in self.elements:
            d = DOMAINS[e.domain]
            if e.role == "D":
                out += [f"{d['through']}_{e.name}", f"{d['across']}_{e.name}"]
            if e.role in "ATD" and d["disp"]:
                out.append(f"{d['disp']}_{e.name}")
        for tp in self.twoports:
            for port, dom in ((1, tp.domains[0]), (2, tp.domains[1])):
                out += [f"{DOMAINS[dom]['through']}_{tp.name}_{port}",
                        f"{DOMAINS[dom]['across']}_{tp.name}_{port}"]
        return out


def subnet(draw, sy, domain):
    has_t = DOMAINS[domain]["T"] is not None
    names = DOMAINS[domain]["names"]
    nodes = sy.new_nodes(domain, draw(st.integers(1, 3)))

    def element(role, a, b):
        value = rational(draw) * (2 if role == "T" and DOMAINS[domain]["tlaw"] == "k" else 1)
        one = draw(st.booleans()) if role == "A" and b == "g" else True
        sy.elements.append(Element(role, domain, sy.name(names["ATD".index(role)]), a, b, value,
                                   one_node=one))

    for k, nd in enumerate(nodes):
        if draw(st.booleans()) or (k == 0 and len(nodes) == 1):
            element("A", nd, "g")
        other = "g" if k == 0 else draw(st.sampled_from(["g"] + nodes[:k]))
        role = draw(st.sampled_from("DT")) if has_t else "D"
        a, b = (nd, other) if draw(st.booleans()) else (other, nd)
        element(role, a, b)
    for _ in range(draw(st.integers(0, 2))):
        roles = "DTA" if has_t else "DA"
        role = draw(st.sampled_from(roles))
        if role == "A":
            # a second store on a node (two masses on one node), or a capacitor between nodes
            nd = draw(st.sampled_from(nodes))
            other = draw(st.sampled_from(["g"] + [n for n in nodes if n != nd])) if domain == "elec" else "g"
            element("A", nd, other)
            continue
        a = draw(st.sampled_from(nodes + ["g"]))
        b = draw(st.sampled_from([n for n in nodes + ["g"] if n != a]))
        element(role, a, b)
    sy.subnets.append((domain, nodes))
    return nodes


def join(draw, sy, k):
    """A two-port from subnet ``at`` (port 1 or 2 there) to a new subnet."""
    at = draw(st.integers(0, len(sy.subnets) - 1))
    here, nodes = sy.subnets[at]
    options = []
    for kind, doms in TWOPORTS.items():
        if doms is None:  # a bare one, between power domains (a thermal port: see
            # test_fuzz_linear.test_thermal_port_of_a_named_transformer, a bug found here)
            options += [(kind, 1, None)] if here in POWER_DOMAINS else []
        else:
            options += [(kind, p, doms) for p in (1, 2) if doms[p - 1] == here]
    if not options:
        return
    kind, port, doms = draw(st.sampled_from(options))
    if doms is None:
        doms = (here, draw(st.sampled_from(POWER_DOMAINS)))
    other = doms[2 - port]
    new = subnet(draw, sy, other)
    ends = {port: draw(st.sampled_from(nodes)), 3 - port: draw(st.sampled_from(new))}
    order = []
    for p in (1, 2):
        order += [ends[p], "g"] if draw(st.booleans()) else ["g", ends[p]]
    sy.twoports.append(twoport(kind, f"TP{k + 1}", order, twoport_keys(draw, kind), doms))


def source(draw, sy, k, shapes):
    domain, nodes = sy.subnets[draw(st.integers(0, len(sy.subnets) - 1))]
    role = draw(st.sampled_from("UV"))
    where = draw(st.sampled_from(["g-n", "n-g", "n-m"] if len(nodes) > 1 else ["g-n", "n-g"]))
    if where == "n-m":
        a = draw(st.sampled_from(nodes))
        b = draw(st.sampled_from([n for n in nodes if n != a]))
    else:
        n = draw(st.sampled_from(nodes))
        a, b = ("g", n) if where == "g-n" else (n, "g")
    shape = draw(st.sampled_from(shapes))
    w = rational(draw, 5, 2) if shape in PARAMETRIC else None
    sy.elements.append(Element(role, domain, f"U{k + 1}", a, b, shape=shape, amp=amplitude(draw), w=w))


def well_posed(sy):
    """A nonsingular network (no loop of across sources, no cut set of through
    sources, no node that nothing determines)."""
    M, unknown = sy.matrix()
    return M.shape[0] == len(unknown) and M.subs(s, sympy.Rational(7, 3)).rank() == len(unknown)


def initial_state(draw, sy):
    """The state at 0- (README, the state at 0-): what [initial] says, and the
    whole state the model starts from."""
    constant = any(e.shape == "constant" for e in sy.sources())
    mode = draw(st.sampled_from(["rest", "all", "some"]))
    if mode == "rest" and constant:
        steady = sy.steady_initial()
        mode = "all" if steady is None else mode
        sy.state_at_0minus = steady
    if mode == "rest":
        sy.init = {}
        sy.state_at_0minus = sy.state_at_0minus or {}
    else:
        space, free = sy.initial_space()
        picks = {f: draw(st.sampled_from(PICKS if mode == "some" and not constant else PICKS[1:]))
                 for f in free}
        values = {k: Fraction(str(v.subs(picks))) for k, v in space.items()}
        sy.state_at_0minus = values
        if mode == "some" and not constant:
            sy.init = {k: v for k, v in values.items() if v != 0 or draw(st.booleans())}
        else:
            mode = "all"
            sy.init = values
    sy.mode = mode


@st.composite
def networks(draw, max_stores=8, max_sources=3, shapes=SHAPES, symbolic=True, extra_solve=()):
    """A valid linear network with its outputs and its state at 0- (a ``Drawn``)."""
    sy = Drawn()
    first = draw(st.sampled_from(DOMAIN_ORDER))
    subnet(draw, sy, first)
    for k in range(draw(st.integers(0, 2))):
        join(draw, sy, k)
    assume(2 <= sy.stores() <= max_stores)
    for k in range(draw(st.integers(1, max_sources))):
        source(draw, sy, k, shapes)
    assume(well_posed(sy))
    initial_state(draw, sy)
    sy.outputs = sy.candidates()
    model, _ = sy.laplace()
    moving = [o for o in sy.outputs if any(h != 0 for h in model[o][1].values())]
    assume(moving)
    sy.outputs = draw(st.lists(st.sampled_from(moving), min_size=1, max_size=3, unique=True))
    sy.symbolic = symbolic and sy.stores() <= 4 and draw(st.booleans())
    sy.extra_solve = list(extra_solve)
    sy.title = f"fuzz {sy.mode} {'/'.join(d for d, _ in sy.subnets)}"
    return sy
