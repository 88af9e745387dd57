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

__all__ = ["OutputFrequency", "frequency_of"]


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
