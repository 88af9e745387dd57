"""The frequency response of every output of a solution, found once.

:func:`frequency_of` takes a :class:`~symdyn.solution.solve.Solution` and
returns ``{output: OutputFrequency}`` (None when the frequency response is
off for the problem: no ``[solve] frequency_response = true`` and no
``sin``/``cos`` input). The sheet and the JSON writer of one build ask for
it both; it is kept for as long as the solution lives.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass

from .response import frequency_on, output_responses
from .steady import steady_state

__all__ = ["OutputFrequency", "frequency_of", "frequency_figure"]


@dataclass(frozen=True)
class OutputFrequency:
    """One output's records: ``responses`` (the sinusoidal or first input's
    first, then the other inputs'), ``steady`` (a
    :class:`~.records.SteadyState`, or None without a sinusoidal input)."""

    output: str
    responses: tuple
    steady: object

    @property
    def main(self):
        return self.responses[0] if self.responses else None


_KEPT = {}


def _forget(key):
    _KEPT.pop(key, None)


def frequency_of(solution):
    """``{output: OutputFrequency}`` of a solution, or None when off."""
    if not frequency_on(solution.problem):
        return None
    key = id(solution)
    kept = _KEPT.get(key)
    if kept is not None and kept[0]() is solution:
        return kept[1]
    out = {}
    for name in solution.outputs:
        responses = tuple(output_responses(solution, name))
        out[name] = OutputFrequency(output=name, responses=responses,
                                    steady=steady_state(solution, name, responses))
    _KEPT[key] = (weakref.ref(solution), out)
    weakref.finalize(solution, _forget, key)
    return out


def frequency_figure(solution, output, name):
    """``bandwidth``, ``resonance`` (the highest peak's frequency) or
    ``dc_gain`` (``|G(0)|``) of an output's transfer function from the
    sinusoidal input (else the first declared), whether or not the sheet
    shows its frequency response; None where it does not apply."""
    responses = output_responses(solution, output)
    if not responses or not responses[0].numeric:
        return None
    fr = responses[0]
    if name == "bandwidth":
        return fr.bandwidth
    if name == "resonance":
        return None if fr.resonance is None else fr.resonance.w
    if name == "dc_gain":
        return None if fr.dc_gain_value is None else abs(fr.dc_gain_value)
    raise ValueError(name)
