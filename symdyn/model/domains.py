"""The analogies between energy domains, as one table.

Every domain has a through variable and an across variable, and the same
five one-port element types: an A-type (across storage), a T-type (through
storage), a D-type (dissipator), a through source and an across source.
Nothing else in symdyn hard-codes ``"F"`` or ``"v"``: it asks this table.

>>> DOMAINS["translational"].through, DOMAINS["translational"].across
('F', 'v')
>>> KINDS["inductor"].domain.name, str(KINDS["inductor"].role)
('electrical', 'T')
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

from ..lazyimport import lazy

#: sympy, imported on first use: the table is read before any mathematics (the
#: checks of a file's structure, :mod:`symdyn.model.structure`, need no sympy)
sympy = lazy("sympy")

__all__ = ["Domain", "Kind", "Role", "Law", "DOMAINS", "KINDS", "GROUND_NAMES", "ground_node", "is_ground",
           "VARIABLE_WORDS", "FRICTION_KINDS", "LAW_LETTERS"]

#: The names that mean "the ground node of this domain".
GROUND_NAMES = ("g", "0", "ground")


def ground_node(domain):
    """The graph node of a domain's ground (each domain has its own)."""
    return f"g:{domain.name}"


def is_ground(node):
    """True for a graph node that is a domain's ground (see :func:`ground_node`)."""
    return node.startswith("g:")


class Role(StrEnum):
    """What a branch is in the linear graph: an element's type, or a port."""

    A = "A"                          # across storage: mass, inertia, capacitors
    T = "T"                          # through storage: springs, inductor, inertor
    D = "D"                          # dissipator: dampers, resistors
    THROUGH_SOURCE = "through_source"
    ACROSS_SOURCE = "across_source"
    PORT = "two_port"                # a port of a transformer or gyrator

    @property
    def is_source(self):
        return self in (Role.THROUGH_SOURCE, Role.ACROSS_SOURCE)

    @property
    def is_storage(self):
        return self in (Role.A, Role.T)


@dataclass(frozen=True)
class Law:
    """An elemental law ``alpha f = beta v`` of a passive kind, with ``f`` the
    through and ``v`` the across variable: its parameter multiplies one side
    and d/dt (``s``) acts on one side, or on none.

    >>> s, p = sympy.symbols("s p")
    >>> Law("across", "across").coefficients(p, s)       # a mass: f = p dv/dt
    (1, p*s)
    """

    parameter_on: str                # "through" or "across"
    derivative_on: str | None        # "through", "across" or None

    def coefficients(self, p, s):
        """``(alpha, beta)`` of ``alpha f = beta v``."""
        one = sympy.Integer(1)
        alpha = (p if self.parameter_on == "through" else one) * \
            (s if self.derivative_on == "through" else one)
        beta = (p if self.parameter_on == "across" else one) * \
            (s if self.derivative_on == "across" else one)
        return alpha, beta

    def equation(self, p, f, v, t):
        """The law as a textbook writes it: the side without the parameter on
        the left (``F = M dv/dt``, ``dF/dt = K v``, ``v = L di/dt``)."""
        def side(x, which):
            return sympy.Derivative(x, t) if self.derivative_on == which else x
        if self.parameter_on == "across":
            return sympy.Eq(side(f, "through"), p * side(v, "across"), evaluate=False)
        return sympy.Eq(side(v, "across"), p * side(f, "through"), evaluate=False)

    @property
    def adds_in_parallel(self):
        """True when the parameters of like elements in parallel add (they
        multiply the across side: masses, springs, dampers, capacitors)."""
        return self.parameter_on == "across"


@dataclass(frozen=True)
class Domain:
    """One energy domain and how its variables are named."""

    name: str
    through: str            # variable letter: F, T, i, Q, q
    across: str             # variable letter: v, Omega, v, P, T
    through_unit: str
    across_unit: str
    displacement: str | None = None      # x / theta: integral of the across variable
    displacement_unit: str | None = None


@dataclass(frozen=True)
class Kind:
    """One element kind: its domain, its role, its law and its name in words."""

    name: str
    domain: Domain
    role: Role
    law: Law | None = None
    word: str = ""

    @property
    def is_source(self):
        return self.role.is_source


DOMAINS = {
    "translational": Domain("translational", "F", "v", "N", "m/s", "x", "m"),
    "rotational": Domain("rotational", "T", "Omega", "N m", "rad/s", "theta", "rad"),
    "electrical": Domain("electrical", "i", "v", "A", "V"),
    "fluid": Domain("fluid", "Q", "P", "m^3/s", "Pa"),
    "thermal": Domain("thermal", "q", "T", "W", "K"),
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
    # Coulomb friction between two nodes: a D-type whose law is not a parameter times v
    ("dry_friction", "translational", "D", None, "dry friction"),
    ("rotational_dry_friction", "rotational", "D", None, "rotational dry friction"),
]

#: The laws by the short names the table uses.
_LAWS = {
    "f=p s v": Law("across", "across"),       # A-types: f = p dv/dt
    "s f=p v": Law("across", "through"),      # mechanical T-types: df/dt = p v
    "v=p s f": Law("through", "through"),     # other T-types: v = p df/dt
    "f=p v": Law("across", None),             # mechanical D-types: f = p v
    "v=p f": Law("through", None),            # other D-types: v = p f
}

KINDS = {name: Kind(name, DOMAINS[dom], Role(role), _LAWS.get(form), word)
         for name, dom, role, form, word in _TABLE}

#: The kinds of Coulomb friction (``kinetic`` and ``static`` instead of a value).
FRICTION_KINDS = ("dry_friction", "rotational_dry_friction")

#: The variable a ``law`` is written in: a D-type's across drop (the domain's
#: across letter), a T-type's integral of it (deflection, angle, flux linkage,
#: pressure momentum).
LAW_LETTERS = {
    ("translational", "D"): "v", ("rotational", "D"): "Omega", ("electrical", "D"): "v",
    ("fluid", "D"): "P", ("thermal", "D"): "T",
    ("translational", "T"): "x", ("rotational", "T"): "theta", ("electrical", "T"): "lambda",
    ("fluid", "T"): "Gamma",
}

#: The through, across and displacement variables of each domain in words
#: (a student's sheet says what to find: "the velocity of the mass M").
VARIABLE_WORDS = {
    "translational": ("force", "velocity", "displacement"),
    "rotational": ("torque", "angular velocity", "angle"),
    "electrical": ("current", "voltage", None),
    "fluid": ("volume flow rate", "pressure", None),
    "thermal": ("heat flow rate", "temperature", None),
}
