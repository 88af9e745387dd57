"""The analogies between energy domains, as one table.

Every domain has a through variable and an across variable, and the same
five one-port element types: an A-type (across storage), a T-type (through
storage), a D-type (dissipator), a through source and an across source.
Nothing else in symdyn hard-codes ``"F"`` or ``"v"``: it asks this table.

>>> DOMAINS["translational"].through, DOMAINS["translational"].across
('F', 'v')
>>> KINDS["inductor"].domain.name, KINDS["inductor"].role
('electrical', 'T')
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Domain", "Kind", "DOMAINS", "KINDS", "ROLES", "TWO_PORT_KINDS",
           "kind_of", "GROUND_NAMES"]

#: Element roles: A-, T-, D-type stores/dissipators, and the two sources.
ROLES = ("A", "T", "D", "through_source", "across_source")

#: The names that mean "the ground node of this domain".
GROUND_NAMES = ("g", "0", "ground")


@dataclass(frozen=True)
class Domain:
    """One energy domain and how its variables are named and printed."""

    name: str
    through: str            # variable letter: F, T, i, Q, q
    across: str             # variable letter: v, Omega, v, P, T
    through_name: str       # in words
    across_name: str
    through_unit: str
    across_unit: str
    through_latex: str
    across_latex: str
    displacement: str | None = None      # x / theta: integral of the across variable
    displacement_latex: str | None = None
    displacement_unit: str | None = None


@dataclass(frozen=True)
class Kind:
    """One element kind: its domain, its role and how its parameter enters.

    The elemental equation of every passive kind is written
    ``alpha * f = beta * v`` with ``f`` the through and ``v`` the across
    variable and ``s`` standing for d/dt; ``form`` says which:

    ``"f=p s v"``  A-type (mass, inertia, capacitors): f = p dv/dt
    ``"s f=p v"``  mechanical T-type (springs):        df/dt = p v
    ``"v=p s f"``  other T-types (inductor, inertor):  v = p df/dt
    ``"f=p v"``    mechanical D-type (dampers):        f = p v
    ``"v=p f"``    other D-types (resistors):          v = p f
    """

    name: str
    domain: Domain
    role: str
    form: str | None = None
    word: str = ""

    @property
    def is_source(self):
        return self.role in ("through_source", "across_source")

    @property
    def is_storage(self):
        return self.role in ("A", "T")


DOMAINS = {
    "translational": Domain(
        "translational", "F", "v", "force", "velocity", "N", "m/s",
        "F", "v", "x", "x", "m"),
    "rotational": Domain(
        "rotational", "T", "Omega", "torque", "angular velocity", "N m", "rad/s",
        "T", r"\Omega", "theta", r"\theta", "rad"),
    "electrical": Domain(
        "electrical", "i", "v", "current", "voltage", "A", "V", "i", "v"),
    "fluid": Domain(
        "fluid", "Q", "P", "volume flow rate", "pressure", "m^3/s", "Pa", "Q", "P"),
    "thermal": Domain(
        "thermal", "q", "T", "heat flow rate", "temperature", "W", "K", "q", "T"),
}

_TABLE = [
    # kind,                    domain,          role,   form,       words
    ("mass", "translational", "A", "f=p s v", "mass"),
    ("spring", "translational", "T", "s f=p v", "spring"),
    ("damper", "translational", "D", "f=p v", "damper"),
    ("force_source", "translational", "through_source", None, "force source"),
    ("velocity_source", "translational", "across_source", None, "velocity source"),
    ("inertia", "rotational", "A", "f=p s v", "rotational inertia"),
    ("torsional_spring", "rotational", "T", "s f=p v", "torsional spring"),
    ("rotational_damper", "rotational", "D", "f=p v", "rotational damper"),
    ("torque_source", "rotational", "through_source", None, "torque source"),
    ("angular_velocity_source", "rotational", "across_source", None,
     "angular velocity source"),
    ("capacitor", "electrical", "A", "f=p s v", "capacitor"),
    ("inductor", "electrical", "T", "v=p s f", "inductor"),
    ("resistor", "electrical", "D", "v=p f", "resistor"),
    ("current_source", "electrical", "through_source", None, "current source"),
    ("voltage_source", "electrical", "across_source", None, "voltage source"),
    ("fluid_capacitor", "fluid", "A", "f=p s v", "fluid capacitor"),
    ("fluid_inertor", "fluid", "T", "v=p s f", "fluid inertor"),
    ("fluid_resistor", "fluid", "D", "v=p f", "fluid resistor"),
    ("flow_source", "fluid", "through_source", None, "flow source"),
    ("pressure_source", "fluid", "across_source", None, "pressure source"),
    ("thermal_capacitor", "thermal", "A", "f=p s v", "thermal capacitor"),
    ("thermal_resistor", "thermal", "D", "v=p f", "thermal resistor"),
    ("heat_source", "thermal", "through_source", None, "heat source"),
    ("temperature_source", "thermal", "across_source", None, "temperature source"),
]

KINDS = {name: Kind(name, DOMAINS[dom], role, form, word)
         for name, dom, role, form, word in _TABLE}

#: Two-port kinds (their physics lives in :mod:`symdyn.model.twoports`).
TWO_PORT_KINDS = ("transformer", "gyrator", "lever", "gear_pair", "belt",
                  "rack_pinion", "piston", "dc_motor", "electrical_transformer")


def kind_of(name):
    """The :class:`Kind` called ``name``, or None."""
    return KINDS.get(name)
