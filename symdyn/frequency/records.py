"""The records the frequency stage hands on: the factors of a transfer
function, its straight-line asymptotes, its peaks and its sinusoidal steady
state. Frozen, built by keyword; the sheet, the JSON writer and the checker
read their attributes. Exact values are sympy expressions; the numbers beside
them (``w``, ``zeta_value``, ...) are floats, None when a parameter has no value."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Factor", "FactorResonance", "Segment", "Peak", "FrequencyResponse",
           "SteadyState", "SteadyTerm"]


@dataclass(frozen=True)
class FactorResonance:
    """The resonance of one underdamped second-order pole factor, from the
    formulas ``w_r = w_n sqrt(1 - 2 zeta^2)``, ``M_r = 1/(2 zeta sqrt(1 - zeta^2))``
    (``M_r`` relative to the factor's value at w = 0); ``exists`` False when
    ``zeta >= 1/sqrt(2)`` (then ``w_r`` and ``M_r`` are None). ``why``, when
    there is none: ``"no_peak"`` (zeta >= 1/sqrt(2)), ``"undamped"`` (zeta = 0:
    poles on the jw axis, |G| infinite at w_n) or ``"unstable"`` (zeta < 0)."""

    exists: bool
    w_r: object = None
    M_r: object = None
    w_value: float | None = None
    M_value: float | None = None
    why: str | None = None


@dataclass(frozen=True)
class Factor:
    """One factor of G(s) in Bode form.

    ``kind``: ``"origin"`` (s itself), ``"first"`` (``1 + s/w_c``),
    ``"second"`` (``s^2/w_n^2 + 2 zeta s/w_n + 1``) or ``"higher"`` (an
    irreducible factor in the symbols of degree above two: no corner).
    ``role``: ``"zero"`` (numerator) or ``"pole"``. ``expr``: the factor
    normalised to 1 at s = 0 (``s`` for the origin). ``corner``: w_c or w_n
    (exact), ``zeta`` (second order). ``slope_change`` in dB/decade and
    ``phase_change`` in degrees are what the factor adds above its corner
    (the phase's sign None when the side of the plane is unknown);
    ``lhp``: the root in the left half-plane (None when unknown).
    """

    kind: str
    role: str
    multiplicity: int
    expr: object
    order: int
    corner: object = None
    zeta: object = None
    w: float | None = None
    zeta_value: float | None = None
    slope_change: int = 0
    phase_change: int | None = None
    lhp: bool | None = True
    resonance: FactorResonance | None = None


@dataclass(frozen=True)
class Segment:
    """One stretch of the straight-line magnitude between two corners:
    ``w_from`` (0 for the first) to ``w_to`` (None for infinity), its slope
    in dB/decade, the asymptote's value at ``w_from`` (dB; None from 0 when
    it is infinite there) and the straight-line phase at both ends (degrees)."""

    w_from: float
    w_to: float | None
    slope: int
    db_from: float | None
    phase_from: float | None
    phase_to: float | None


@dataclass(frozen=True)
class Peak:
    """A local maximum of |G(jw)| at w > 0, solved: ``w``, ``M`` = |G(jw)|."""

    w: float
    M: float


@dataclass(frozen=True)
class FrequencyResponse:
    """The frequency response of one output from one input.

    ``G``: G(s); ``G_jw``: G(jw) written out as (real + j imaginary) over
    (real + j imaginary); ``magnitude`` and ``phase`` (radians) formulas in
    w; ``gain``: K of the Bode form; ``origin``: zeros minus poles at s = 0;
    ``dc_gain``: G(0) exact (``sympy.oo`` for a pole at the origin);
    ``hf_slope``: dB/decade as w goes to infinity. ``numeric``: every
    parameter has a value (then the floats, asymptotes, peaks, bandwidth and
    samples are filled; None or empty otherwise).
    """

    output: str
    input: str
    s: object
    w_symbol: object
    G: object
    G_jw: object
    magnitude: object
    phase: object
    gain: object
    origin: int
    factors: tuple
    dc_gain: object
    hf_slope: int
    numeric: bool
    dc_gain_value: float | None = None
    dc_gain_db: float | None = None
    asymptote_magnitude: tuple = ()
    asymptote_phase: tuple = ()
    segments: tuple = ()
    peaks: tuple = ()
    bandwidth: float | None = None
    bandwidth_note: str | None = None
    samples: dict | None = None
    poles: tuple = ()
    zeros: tuple = ()

    @property
    def resonance(self):
        """The highest peak at w > 0, or None."""
        return max(self.peaks, key=lambda p: p.M) if self.peaks else None

    @property
    def corners(self):
        """The factors that have a corner frequency, ascending in w."""
        have = [f for f in self.factors if f.kind in ("first", "second")]
        if all(f.w is not None for f in have):
            return tuple(sorted(have, key=lambda f: f.w))
        return tuple(have)


@dataclass(frozen=True)
class SteadyTerm:
    """One sinusoidal source's part of the steady state: the input
    ``A sin(w0 t)`` (or cos) gives ``|G(j w0)| A sin(w0 t + phi)``."""

    source: str
    shape: str
    amplitude: object
    w0: object
    gain: object
    phase: object
    gain_value: float
    phase_deg: float
    term: object


@dataclass(frozen=True)
class SteadyState:
    """The response split: ``steady`` (the sum of the terms), ``transient``
    (the response less it) and the check that the two add up to the
    response (``error``: the largest difference at the sample times, made
    of the homogeneous solution found independently)."""

    output: str
    terms: tuple
    steady: object
    transient: object
    error: float
    stable: bool
