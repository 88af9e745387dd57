"""The memory bound of a run: how much memory the symbolic work may hold.

Reads the process's resident memory (``/proc/self/statm`` on Linux, else
the peak from ``getrusage``) and the bound on what the work may add to it
(so a long-lived process, a Python session or ``grade``, is not held to what
earlier work left), :data:`MEMORY_MB` megabytes
unless the environment variable ``SYMDYN_MEMORY_MB`` sets another (``0``:
no bound); writes nothing. The symbolic elimination checks it as it checks
its time (:class:`~symdyn.derivation.determinant.Budget`): a problem whose
determinants would grow the process past the bound is refused with a
:class:`~symdyn.errors.LimitError` that gives the figure, before a
platform's container (typically 2 to 4 GB) kills the process without a word.
"""

from __future__ import annotations

import os
import sys

from ..errors import LimitError

__all__ = ["MEMORY_MB", "ENV", "memory_bound", "resident", "check_memory", "over_memory"]

#: Megabytes of resident memory one elimination may add to the process's: with
#: the interpreter and sympy (about 150 MB) inside a 2 GB container.
MEMORY_MB = 1536
#: The environment variable that sets another bound, in megabytes (0: none).
ENV = "SYMDYN_MEMORY_MB"

try:
    import resource
except ImportError:                 # pragma: no cover - not POSIX
    resource = None

_PAGE = os.sysconf("SC_PAGE_SIZE") if hasattr(os, "sysconf") else 4096


def memory_bound():
    """The bound in bytes, or None for no bound; a value of ``SYMDYN_MEMORY_MB``
    that is not a whole number of megabytes is refused naming the variable.

    >>> memory_bound() is None or memory_bound() >= 2**20
    True
    """
    text = os.environ.get(ENV, "").strip()
    if not text:
        return MEMORY_MB << 20
    try:
        mb = int(text)
    except ValueError:
        mb = -1
    if mb < 0:
        raise LimitError(f"the environment variable {ENV} is {text[:40]!r}: give a whole "
                         "number of megabytes (0 for no bound)")
    return (mb << 20) or None


def resident():
    """This process's resident memory in bytes (its peak where the current
    figure is not to be had), or None."""
    try:
        with open("/proc/self/statm", "rb") as f:
            return int(f.read().split()[1]) * _PAGE
    except (OSError, ValueError, IndexError):
        pass
    if resource is None:            # pragma: no cover - not POSIX
        return None
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak if sys.platform == "darwin" else peak * 1024


def check_memory(bound, what, hint=None, base=0):
    """Raise a LimitError when the process holds more than ``bound`` bytes
    beyond ``base`` (what it held before the work began; None: never):
    "``what`` needed more than N MB of memory"."""
    if bound is None:
        return
    used = resident()
    if used is not None and used - base > bound:
        raise over_memory(bound, what, hint)


def over_memory(bound, what, hint=None):
    """The LimitError of work that needed more than ``bound`` bytes: "``what``
    needed more than N MB of memory" (its ``budget`` is ``"memory"``)."""
    exc = LimitError(f"{what} needed more than {bound >> 20:,} MB of memory (the memory "
                     f"bound; {ENV} sets it)", hint=hint)
    exc.budget = "memory"
    return exc
