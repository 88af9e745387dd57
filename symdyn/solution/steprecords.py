"""The records of a worked solution's steps (:mod:`symdyn.solution.steps`
computes them; the sheet lays them out). Frozen, built by keyword or position."""

from __future__ import annotations

from dataclasses import dataclass

import sympy

__all__ = ["SecondOrderFactor", "CharacteristicStep", "HomogeneousTerm", "TrialForm",
           "CoefficientEquations", "InitialValue", "ImpulseStep", "ConstantsSystem",
           "SolutionSteps"]


@dataclass(frozen=True)
class SecondOrderFactor:
    """``a s^2 + b s + c`` as ``s^2 + 2 zeta wn s + wn^2`` (times a)."""

    factor: sympy.Expr
    wn: sympy.Expr
    zeta: sympy.Expr
    classification: str          # overdamped | critically damped | underdamped | undamped | unstable
    wd: sympy.Expr | None = None
    monic: bool = True           # leading coefficient 1


@dataclass(frozen=True)
class CharacteristicStep:
    """The characteristic polynomial (in ``s``), its factored form (None when
    factoring does not make it easier to read), roots and quadratic factors."""

    polynomial: sympy.Expr
    factored: sympy.Expr | None
    roots: tuple                 # ((root, multiplicity), ...): real first, then a + i b with b > 0
    quadratics: tuple            # SecondOrderFactor records
    whole: bool                  # the quadratic is the whole (second-order) polynomial
    exact: bool = True           # False: the roots are numeric (30 digits)


@dataclass(frozen=True)
class HomogeneousTerm:
    """The terms one root (or conjugate pair) gives the homogeneous solution.

    ``kind``: ``real`` (C e^{rt}), ``repeated`` (t^j e^{rt}), ``pair``
    (e^{sigma t}(C cos wd t + D sin wd t)) or ``repeated_pair``."""

    kind: str
    root: sympy.Expr             # the real root, or sigma of a pair
    imag: sympy.Expr | None      # wd of a pair
    multiplicity: int
    expr: sympy.Expr             # the terms, with their constants
    exponential: sympy.Expr      # e^{root t} (e^{sigma t} of a pair)
    constants: tuple = ()        # its C_k, in order


@dataclass(frozen=True)
class TrialForm:
    """The trial for one forcing term ``P(t) e^{a t}`` (or a real sinusoidal pair)."""

    forcing: sympy.Expr          # the forcing term the trial answers
    exponent: sympy.Expr         # a (sigma of a pair)
    imag: sympy.Expr | None      # omega of a pair
    degree: int                  # of P
    resonance: int               # multiplicity of the exponent as a characteristic root
    trial: sympy.Expr
    unknowns: tuple
    plain: sympy.Expr            # the trial before the factor t^resonance
    factor: sympy.Expr           # t^resonance


@dataclass(frozen=True)
class CoefficientEquations:
    """The trial substituted into the ODE and its coefficients found."""

    trial: sympy.Expr
    derivatives: tuple           # (y_p', y_p'', ...) of the trial
    substituted: sympy.Expr      # the left side with the trial put in, like terms gathered
    forcing: sympy.Expr
    equations: tuple             # ((like term, Eq), ...)
    solution: tuple              # ((unknown, value), ...)
    particular: sympy.Expr


@dataclass(frozen=True)
class InitialValue:
    """``y^(k)(0+)`` and why. ``reason``: ``continuous`` (a state variable,
    no jump), ``state_jump`` (a state variable that the input makes jump),
    ``output_jump`` (an output that is no state, jumping through its direct
    terms), ``output_after_jump`` (an output that is no state, jumping as
    the states it depends on jump), ``output_equation`` (from the states at
    0+ by the output equation), ``state_equations`` (a derivative: the state equations at 0+)."""

    k: int
    value: sympy.Expr
    before: sympy.Expr | None
    reason: str
    cause: str | None = None     # of a jump: impulse | input_derivative | output
    source: str | None = None
    change: sympy.Expr | None = None   # of a jump: y(0+) - y(0-)


@dataclass(frozen=True)
class ImpulseStep:
    """An impulse of ``area`` in ``source`` moves a state at once:
    integrating the state equations across t = 0 adds ``B area``."""

    source: str
    area: sympy.Expr
    variable: str
    before: sympy.Expr
    after: sympy.Expr
    change: sympy.Expr
    storage: str | None = None   # the kind of the element storing it (mass, capacitor, ...)
    element: str | None = None   # its name
    stored: sympy.Expr | None = None   # its value times the change (momentum, charge)


@dataclass(frozen=True)
class ConstantsSystem:
    """``y^(k)(0+)`` of the general solution equated to the 0+ values."""

    general: sympy.Expr          # y_h + y_p with C_1..C_n
    equations: tuple             # Eq per k
    solution: tuple              # ((C_k, value), ...)


@dataclass(frozen=True)
class SolutionSteps:
    """Every step of one output's response, for the sheet."""

    order: int
    characteristic: CharacteristicStep | None
    homogeneous: tuple
    trials: tuple
    coefficients: CoefficientEquations | None
    initial: tuple
    impulses: tuple
    constants: ConstantsSystem | None
    response: sympy.Expr
    yh: sympy.Expr               # the homogeneous solution, with C_1..C_n
