"""A real-time bound on work that sympy may take minutes over (sympy's
``dsolve``, the simplification of a response in the symbols, equilibria):
past its seconds the block raises ``timeout(seconds)``, a ``BaseException``
subclass (so that no ``except Exception`` inside sympy swallows it).

In the main thread the bound is an alarm (``SIGALRM``), which also cuts a
blocking system call short. In any other thread (symdyn as a library in a
worker thread, a Jupyter kernel's comm thread, a web server's request
thread) no signal reaches the work, so a timer thread delivers the deadline
as an asynchronous exception (``PyThreadState_SetAsyncExc``): the
interpreter raises it in the working thread at its next bytecode, which is
where sympy spends its time (pure Python). Neither can cut one long C call
short; a child process could, but would pay for its own imports of sympy
(0.3 s) and a copy of the problem for every bound, on every run, to cover a
case neither the symbolic routes nor the checker reach."""

from __future__ import annotations

import ctypes
import signal
import threading
from contextlib import contextmanager

__all__ = ["time_bound"]


class _Deadline(BaseException):
    """Delivered to a worker thread when its bound has passed (never escapes)."""


def _deliver(thread_id, exc):
    """Raise ``exc`` (a class, or None to take a pending one back) in the thread."""
    return ctypes.pythonapi.PyThreadState_SetAsyncExc(ctypes.c_ulong(thread_id),
                                                      ctypes.py_object(exc) if exc else None)


@contextmanager
def time_bound(seconds, timeout):
    """Run the block within ``seconds``; past them raise ``timeout(seconds)``.
    An alarm already set in the main thread is restored after."""
    if threading.current_thread() is threading.main_thread():
        with _alarm(seconds, timeout):
            yield
    else:
        with _async_deadline(seconds, timeout):
            yield


@contextmanager
def _alarm(seconds, timeout):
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


@contextmanager
def _async_deadline(seconds, timeout):
    target = threading.get_ident()
    deadline = type("_Deadline", (_Deadline,), {})     # this bound's own: nested bounds stay apart
    lock = threading.Lock()
    state = {"open": True, "fired": False}

    def fire():
        with lock:
            if state["open"]:
                state["fired"] = True
                _deliver(target, deadline)

    timer = threading.Timer(seconds, fire)
    timer.daemon = True
    try:
        try:
            timer.start()               # a loaded machine may let the bound pass in here
            yield
        finally:
            with lock:
                state["open"] = False
            timer.cancel()
    except deadline:
        raise timeout(seconds) from None
    finally:
        if state["fired"]:
            try:
                _deliver(target, None)  # fired as the block ended: taken back, not raised later
            except deadline:
                pass                    # raised on the way here: the block had finished
