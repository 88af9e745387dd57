"""The records the solution stage hands on: jumps at t = 0, checks, transfer
functions and key figures. Frozen, built by keyword; the sheet, the JSON
writer and the checker read their attributes."""

from __future__ import annotations

from dataclasses import dataclass, field

__all__ = ["Jump", "Check", "TransferFunction", "Oscillation", "KeyFigures"]


@dataclass(frozen=True)
class Jump:
    """A variable whose value at 0+ differs from its value at 0-.

    ``cause`` is ``"impulse"`` (an impulse in ``source``), ``"input_derivative"``
    (a step reaching dependent storage through ``E u'``) or ``"output"``
    (the output's own direct terms ``D u + F u'``; ``source`` is None).
    """

    variable: str
    before: object
    after: object
    cause: str
    source: str | None = None


@dataclass(frozen=True)
class Check:
    """One verification a response passed: its error against its bound."""

    name: str
    passed: bool
    value: float
    tolerance: float
    detail: str = ""


@dataclass(frozen=True)
class TransferFunction:
    """The transfer function of an output from one input: the ODE's two
    sides, with poles and zeros when every parameter has a value."""

    input: str
    ode: object
    displacement: bool
    poles: object = None
    zeros: object = None


@dataclass(frozen=True)
class Oscillation:
    """One pair of complex roots ``sigma +- i wd``."""

    wn: float
    zeta: float
    wd: float
    sigma: float


@dataclass(frozen=True)
class KeyFigures:
    """The key figures of a numeric response, each from the roots or from the
    closed form (``how`` says how a timing figure was obtained); None where
    a figure does not apply."""

    classification: str
    order: int
    initial_value: float
    t_end: float
    time_constants: tuple = ()
    oscillations: tuple = ()
    wn: float | None = None
    zeta: float | None = None
    wd: float | None = None
    final_value: float | None = None
    peak_time: float | None = None
    peak_value: float | None = None
    overshoot: float | None = None
    settling_time: float | None = None
    settling_estimate: float | None = None
    rise_time: float | None = None
    decrement: float | None = None
    how: dict = field(default_factory=dict)
