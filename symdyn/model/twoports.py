"""Named two-ports: physical parameterisations of transformers and gyrators.

Each named two-port reduces to a :class:`~symdyn.model.elements.TwoPort` with a
law (transformer or gyrator), a modulus and the domains of its two ports.
Port 1 is ``nodes[0:2]``, port 2 is ``nodes[2:4]``, both with the passive
sign convention; write a port as ``[node, "g"]`` so that a positive through
variable leaving the two-port drives that node positively.

============================  ==========================  =========================
kind (keys)                   ports                       law
============================  ==========================  =========================
transformer (modulus)         any, any                    v2 = n v1, f2 = -f1/n
gyrator (modulus)             any, any                    v2 = r f1, f2 = -v1/r
lever (l1, l2, pivot)         translational, translational n = -l2/l1 (pivot
                                                          "between"), +l2/l1 ("end")
gear_pair (n1, n2 | r1, r2,   rotational, rotational      n = -n1/n2 (external mesh
reverse)                                                  reverses; reverse=false:
                                                          internal gear, +n1/n2)
belt (r1, r2, crossed)        rotational, rotational      n = r1/r2 (crossed: -r1/r2)
rack_pinion (radius)          rotational, translational   n = radius: v = r Omega,
                                                          F = -T/r
piston (area)                 fluid, translational        gyrator r = 1/A: v = Q/A,
                                                          F = -A P
dc_motor (constant)           electrical, rotational      n = 1/K: Omega = v/K,
                                                          T = -K i
electrical_transformer        electrical, electrical      n = n2/n1 (or ratio)
(n1, n2 | ratio)
============================  ==========================  =========================
"""

from __future__ import annotations

import sympy  # noqa: F401  (used by the doctests)

from ..errors import ProblemError
from .domains import DOMAINS
from .elements import PortLaw

__all__ = ["TWO_PORTS", "TwoPortSpec", "two_port_law"]


class TwoPortSpec:
    """How one named two-port kind is parameterised."""

    def __init__(self, kind, domains, keys, law):
        self.kind = kind
        self.domains = domains            # (port1, port2) domain names or None
        self.keys = keys                  # accepted parameter keys
        self.law = law                    # function(values: dict) -> (law, modulus, text)


def _ratio(values, a, b, what):
    if a in values and b in values:
        return values[a] / values[b]
    raise ProblemError(f"give both {a} and {b} ({what})")


def _transformer(v):
    return PortLaw.TRANSFORMER, v["modulus"], "v_2 = n v_1,\\ f_2 = -f_1/n"


def _gyrator(v):
    return PortLaw.GYRATOR, v["modulus"], "v_2 = r f_1,\\ f_2 = -v_1/r"


def _lever(v):
    ratio = _ratio(v, "l2", "l1", "the arm lengths")
    pivot = v.get("pivot", "between")
    if pivot not in ("between", "end"):
        raise ProblemError('pivot must be "between" or "end"')
    n = -ratio if pivot == "between" else ratio
    return PortLaw.TRANSFORMER, n, f"lever, pivot {pivot}: v_2 = {'-' if pivot == 'between' else ''}(l_2/l_1) v_1"


def _gear(v):
    if "n1" in v or "n2" in v:
        ratio = _ratio(v, "n1", "n2", "the numbers of teeth")
    else:
        ratio = _ratio(v, "r1", "r2", "the pitch radii")
    reverse = v.get("reverse", True)
    n = -ratio if reverse else ratio
    return PortLaw.TRANSFORMER, n, "gear pair" + (" (the mesh reverses the direction)" if reverse else "")


def _belt(v):
    ratio = _ratio(v, "r1", "r2", "the pulley radii")
    crossed = v.get("crossed", False)
    return PortLaw.TRANSFORMER, (-ratio if crossed else ratio), "belt drive" + (" (crossed)" if crossed else "")


def _rack(v):
    if "radius" not in v:
        raise ProblemError("give radius (the pinion's pitch radius)")
    return PortLaw.TRANSFORMER, v["radius"], "rack and pinion: v = r Omega"


def _piston(v):
    if "area" not in v:
        raise ProblemError("give area (the piston area)")
    return PortLaw.GYRATOR, 1 / v["area"], "piston: v = Q/A, F = A P"


def _motor(v):
    if "constant" not in v:
        raise ProblemError("give constant (the motor constant K: T = K i, e = K Omega)")
    return PortLaw.TRANSFORMER, 1 / v["constant"], "DC motor: T = K i, e = K Omega"


def _etrans(v):
    if "ratio" in v:
        n = v["ratio"]
    else:
        n = _ratio(v, "n2", "n1", "the numbers of turns")
    return PortLaw.TRANSFORMER, n, "electrical transformer: v_2 = (N_2/N_1) v_1"


TWO_PORTS = {
    "transformer": TwoPortSpec("transformer", None, ("modulus", "domains"), _transformer),
    "gyrator": TwoPortSpec("gyrator", None, ("modulus", "domains"), _gyrator),
    "lever": TwoPortSpec("lever", ("translational", "translational"),
                         ("l1", "l2", "pivot"), _lever),
    "gear_pair": TwoPortSpec("gear_pair", ("rotational", "rotational"),
                             ("n1", "n2", "r1", "r2", "reverse"), _gear),
    "belt": TwoPortSpec("belt", ("rotational", "rotational"), ("r1", "r2", "crossed"), _belt),
    "rack_pinion": TwoPortSpec("rack_pinion", ("rotational", "translational"), ("radius",),
                               _rack),
    "piston": TwoPortSpec("piston", ("fluid", "translational"), ("area",), _piston),
    "dc_motor": TwoPortSpec("dc_motor", ("electrical", "rotational"), ("constant",), _motor),
    "electrical_transformer": TwoPortSpec("electrical_transformer",
                                          ("electrical", "electrical"),
                                          ("n1", "n2", "ratio"), _etrans),
}

#: keys of two-ports whose value is a flag or word, not an expression
FLAG_KEYS = {"pivot": str, "reverse": bool, "crossed": bool, "domains": list}


def two_port_law(kind, values):
    """``(law, modulus, description, domains)`` of a named two-port.

    >>> l1, l2 = sympy.symbols("l1 l2")
    >>> law, n = two_port_law("lever", {"l1": l1, "l2": l2})[:2]
    >>> str(law), n
    ('transformer', -l2/l1)
    """
    spec = TWO_PORTS[kind]
    law, modulus, text = spec.law(values)
    domains = spec.domains
    if domains is None and "domains" in values:
        domains = tuple(values["domains"])
    doms = None if domains is None else tuple(DOMAINS[d] for d in domains)
    return law, modulus, text, doms
