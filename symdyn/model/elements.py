"""Elements of a linear graph: one-ports, sources and two-ports.

Each element is a frozen dataclass and owns its elemental equation.

Sign convention (DESIGN §1) for an element on ``nodes = [a, b]``::

        f -->
    a o---[ element ]---o b        f: through variable, positive a -> b
      v = v_a - v_b                v: across variable, the drop a -> b

A source reports what it delivers: a through source on ``[a, b]`` drives
its through variable out of ``a`` and into ``b``; an across source on
``[a, b]`` holds ``v_b - v_a`` at its value.

A two-port joins port 1 (``nodes[0:2]``) and port 2 (``nodes[2:4]``), each
with the passive convention above; it conserves power
(``f1 v1 + f2 v2 = 0``):

* transformer, modulus n:  ``v2 = n v1``,  ``f2 = -f1 / n``
* gyrator, modulus r:      ``v2 = r f1``,  ``f2 = -v1 / r``
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum

import sympy

from ..parsing.expressions import TIME
from .domains import Domain, Kind, Role

__all__ = ["output_names", "Element", "Passive", "Source", "TwoPort", "PortLaw", "Input", "t", "variable_name"]

#: The time variable of every expression symdyn produces (the parser's).
t = TIME


def variable_name(letter, element):
    """``variable_name("v", "M") == "v_M"`` (DESIGN §1 variable names)."""
    return f"{letter}_{element}"


@dataclass(frozen=True)
class Input:
    """The time function of a source, for t >= 0 (zero before unless constant).

    ``shape`` is one of step, impulse, ramp, sin, cos, exp, constant,
    expression. ``amplitude`` multiplies the shape; ``frequency`` (sin, cos),
    ``rate`` (exp: ``A e^{-a t}``) and ``expression`` (a function of ``t``)
    complete it.
    """

    shape: str
    amplitude: sympy.Expr
    frequency: sympy.Expr | None = None
    rate: sympy.Expr | None = None
    expression: sympy.Expr | None = None

    def smooth_part(self):
        """The input for t > 0 as an expression in ``t`` (impulse: zero)."""
        a = self.amplitude
        match self.shape:
            case "step" | "constant":
                return a
            case "impulse":
                return sympy.Integer(0)
            case "ramp":
                return a * t
            case "sin":
                return a * sympy.sin(self.frequency * t)
            case "cos":
                return a * sympy.cos(self.frequency * t)
            case "exp":
                return a * sympy.exp(-self.rate * t)
            case "expression":
                return a * self.expression
        raise ValueError(self.shape)

    def impulse_area(self):
        """The area of the Dirac impulse at t = 0 (zero but for impulses)."""
        return self.amplitude if self.shape == "impulse" else sympy.Integer(0)

    def value_before(self):
        """u(0-): the input just before t = 0 (only a constant is on before)."""
        return self.amplitude if self.shape == "constant" else sympy.Integer(0)


@dataclass(frozen=True)
class Element:
    """What every element has: a name, a kind and its nodes (as written)."""

    name: str
    kind: str
    nodes: tuple[str, ...]

    @property
    def is_two_port(self):
        return False


class _OnePort:
    """What a one-port reads from its :class:`~symdyn.model.domains.Kind`: its domain,
    role and the names of its through and across variables."""

    @property
    def domain(self) -> Domain:
        return self.info.domain

    @property
    def role(self):
        return self.info.role

    @property
    def through(self):
        return variable_name(self.domain.through, self.name)

    @property
    def across(self):
        return variable_name(self.domain.across, self.name)


@dataclass(frozen=True)
class Passive(_OnePort, Element):
    """An A-, T- or D-type one-port with its parameter ``value``."""

    info: Kind = field(default=None, repr=False)
    value: sympy.Expr = None
    #: a nonlinear ``law``: the through variable as an expression in ``law_symbol``
    #: (a D-type's across drop, a T-type's displacement); None for a linear element
    law: sympy.Expr | None = None
    law_symbol: sympy.Symbol | None = None
    #: Coulomb friction (dry_friction kinds): the kinetic force F_k and the static limit F_s
    kinetic: sympy.Expr | None = None
    static: sympy.Expr | None = None

    @property
    def nonlinear(self):
        """True for an element whose law is not a parameter times its variable."""
        return self.law is not None or self.kinetic is not None

    def law_value(self, x):
        """The through variable at ``x`` (the law's own variable): the law, or the
        linear law's ``p x`` (mechanical) or ``x / p`` (the others)."""
        if self.law is not None:
            return self.law.xreplace({self.law_symbol: x})
        return self.value * x if self.info.law.parameter_on == "across" else x / self.value

    def operator_coefficients(self, s):
        """``(alpha, beta)`` with the elemental equation ``alpha f = beta v``.

        ``s`` stands for d/dt. For a mass: ``(1, M s)``; a spring
        ``(s, K)``; a damper ``(1, b)``; an inductor ``(L s, 1)``;
        a resistor ``(R, 1)``.

        >>> from symdyn.model.domains import KINDS
        >>> s, M = sympy.symbols("s M")
        >>> Passive("M", "mass", ("1",), KINDS["mass"], M).operator_coefficients(s)
        (1, M*s)
        """
        return self.info.law.coefficients(self.value, s)

    def elemental_equation(self, f, v):
        """The elemental equation as a sympy ``Eq`` in the functions f(t), v(t).

        Written as a textbook does: ``F = M dv/dt``, ``dF/dt = K v``,
        ``v = L di/dt``, ``F = b v``, ``v = R i``.
        """
        return self.info.law.equation(self.value, f, v, t)

    def energy_variable(self):
        """The variable whose value is the stored energy's (A: across, T: through)."""
        return self.across if self.role == Role.A else self.through


@dataclass(frozen=True)
class Source(_OnePort, Element):
    """A through or across source with its input function."""

    info: Kind = field(default=None, repr=False)
    input: Input = None

    @property
    def given(self):
        """The variable the source fixes (its through or its across)."""
        return self.through if self.role == Role.THROUGH_SOURCE else self.across


class PortLaw(StrEnum):
    """The law of a two-port (power-conserving, passive sign convention)::

        transformer, modulus n:  v2 = n v1,  f2 = -f1 / n
        gyrator, modulus r:      v2 = r f1,  f2 = -v1 / r
    """

    TRANSFORMER = "transformer"
    GYRATOR = "gyrator"

    def equations(self, n, f1, v1, f2, v2):
        """The two laws as sympy ``Eq``, as a textbook writes them."""
        if self is PortLaw.TRANSFORMER:
            return [sympy.Eq(v2, n * v1, evaluate=False), sympy.Eq(f2, -f1 / n, evaluate=False)]
        return [sympy.Eq(v2, n * f1, evaluate=False), sympy.Eq(f2, -v1 / n, evaluate=False)]

    def residuals(self, n, f1, v1, f2, v2):
        """The two laws as expressions that vanish, linear in the port
        variables (which may be sympy expressions or linear forms)."""
        if self is PortLaw.TRANSFORMER:
            return [v2 - n * v1, n * f2 + f1]
        return [v2 - n * f1, n * f2 + v1]

    @property
    def relates_displacements(self):
        """A transformer relates its ports' displacements as their velocities."""
        return self is PortLaw.TRANSFORMER


@dataclass(frozen=True)
class TwoPort(Element):
    """A transformer or gyrator between two ports, possibly of two domains.

    ``law`` is a :class:`PortLaw`; ``modulus`` is n or r;
    ``domains`` the domains of port 1 and port 2; ``description`` records
    the physical parameterisation (for the sheet).
    """

    law: PortLaw = PortLaw.TRANSFORMER
    modulus: sympy.Expr = None
    domains: tuple[Domain, Domain] = None
    description: str = ""
    parameters: tuple = ()

    @property
    def is_two_port(self):
        return True

    def port_name(self, k):
        return f"{self.name}_{k}"

    def port_variables(self, k):
        """(through, across) variable names of port k (1 or 2): ``F_L_1``, ``v_L_1``."""
        d = self.domains[k - 1]
        return (variable_name(d.through, self.port_name(k)),
                variable_name(d.across, self.port_name(k)))

    def equations(self, f1, v1, f2, v2):
        """The two two-port equations as sympy ``Eq``."""
        return self.law.equations(self.modulus, f1, v1, f2, v2)


def output_names(elements):
    """Every variable a problem can ask for, in declaration order."""
    names = []
    for el in elements:
        if el.is_two_port:
            if el.domains and None not in el.domains:
                for k in (1, 2):
                    names.extend(el.port_variables(k))
            continue
        names += [el.through, el.across]
        if el.domain.displacement:
            names.append(f"{el.domain.displacement}_{el.name}")
        elif getattr(el, "law", None) is not None and el.role == Role.T:
            names.append(f"{el.law_symbol.name}_{el.name}")      # lambda_L, Gamma_I
    return names
