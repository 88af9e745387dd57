"""A real-time bound on work that sympy may take minutes over (sympy's
``dsolve``, the simplification of a response in the symbols): an alarm in
the main thread that raises a ``BaseException`` (so that no ``except
Exception`` inside sympy swallows it). Outside the main thread no alarm
can be set; ``strict`` then raises at once, else the work runs unbounded."""

from __future__ import annotations

import signal
import threading
from contextlib import contextmanager

__all__ = ["time_bound"]


@contextmanager
def time_bound(seconds, timeout, *, strict=True):
    """Run the block within ``seconds``; past them raise ``timeout(seconds)``
    (a BaseException subclass). An alarm already set is restored after."""
    if threading.current_thread() is not threading.main_thread():
        if strict:
            raise timeout(None)
        yield
        return

    def alarm(signum, frame):
        raise timeout(seconds)

    old = signal.signal(signal.SIGALRM, alarm)
    before = signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
        if before[0]:
            signal.setitimer(signal.ITIMER_REAL, *before)
