"""How many worker processes a command runs (``--jobs``): reads the
processors this process may use, writes nothing. Kept apart from the build
so that a command that only counts its workers (``grade``, ``variants``,
``export``) does not import the build and its writers."""

from __future__ import annotations

import os

__all__ = ["job_count", "processors", "MAX_JOBS"]

MAX_JOBS = 64          #: most worker processes, whatever --jobs asks


def processors():
    """The processors this process may run on (its CPU affinity, else the machine's)."""
    try:
        return len(os.sched_getaffinity(0)) or 1
    except (AttributeError, OSError):     # pragma: no cover - not on Linux
        return os.cpu_count() or 1


def job_count(jobs=None, problems=None):
    """The worker processes ``jobs`` asks for (None: one per processor), at
    most the processors here (and :data:`MAX_JOBS`), at most one per
    problem; at least 1."""
    cap = min(processors(), MAX_JOBS)
    n = cap if jobs is None else max(1, min(int(jobs), cap))
    return min(n, problems) if problems else n
