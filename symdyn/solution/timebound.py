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
case neither the symbolic routes nor the checker reach.

The same block is bounded in memory as the elimination is
(:mod:`symdyn.derivation.memory`: 1,536 MB beyond what the process held
when the block began, unless ``SYMDYN_MEMORY_MB``): a watch thread looks at
the process's resident memory every :data:`MEMORY_LOOK` seconds (one
thread for every open bound of the process) and, past
the bound, delivers the same kind of asynchronous exception to the working
thread (main or not), which leaves the block as a
:class:`~symdyn.errors.LimitError` that gives the figure (``budget`` is
``"memory"``)."""

from __future__ import annotations

import ctypes
import os
import signal
import threading
import time
from contextlib import contextmanager

from ..derivation.memory import memory_bound, over_memory, resident

__all__ = ["time_bound", "MEMORY_LOOK"]

#: Seconds between two looks at the process's memory inside a bound.
MEMORY_LOOK = 0.05


class _Deadline(BaseException):
    """Delivered to a worker thread when its bound has passed (never escapes)."""


def _deliver(thread_id, exc):
    """Raise ``exc`` (a class, or None to take a pending one back) in the thread."""
    return ctypes.pythonapi.PyThreadState_SetAsyncExc(ctypes.c_ulong(thread_id),
                                                      ctypes.py_object(exc) if exc else None)


@contextmanager
def time_bound(seconds, timeout, what="the symbolic work", memory=...):
    """Run the block within ``seconds``; past them raise ``timeout(seconds)``.
    An alarm already set in the main thread is restored after. The block may
    add at most ``memory`` bytes to the process (by default
    :func:`~symdyn.derivation.memory.memory_bound`; None: unbounded); past
    them it is stopped with a LimitError naming ``what`` and the bound."""
    bound = memory_bound() if memory is ... else memory
    with _memory_watch(bound, what):
        if threading.current_thread() is threading.main_thread():
            with _alarm(seconds, timeout):
                yield
        else:
            with _async_deadline(seconds, timeout):
                yield


class _Watch:
    """One bounded block's memory watch: its thread, its base and bound."""

    def __init__(self, bound):
        self.target = threading.get_ident()
        self.base = resident()
        self.bound = bound
        self.over = type("_Deadline", (_Deadline,), {})    # this block's own
        self.open = True
        self.fired = False


#: The open watches, looked at by one watch thread for the whole process
#: (started at the first bound; it sleeps while there is none).
_watches: set[_Watch] = set()
_watch_lock = threading.Lock()
_watch_wake = threading.Event()
_watcher: list[threading.Thread] = []


def _watch_all():
    while True:
        _watch_wake.wait()
        time.sleep(MEMORY_LOOK)
        used = resident()
        with _watch_lock:
            if not _watches:
                _watch_wake.clear()
                continue
            for w in list(_watches):
                if used is not None and w.open and used - w.base > w.bound:
                    w.fired, w.open = True, False
                    _watches.discard(w)
                    _deliver(w.target, w.over)


def _after_fork():
    """A forked child (a build's or grade's worker) has no watch thread: its
    first bound starts its own."""
    global _watch_lock
    _watch_lock = threading.Lock()
    _watches.clear()
    _watcher.clear()
    _watch_wake.clear()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_after_fork)


@contextmanager
def _memory_watch(bound, what):
    w = _Watch(bound) if bound is not None else None
    if w is None or w.base is None:         # unbounded, or no figure to be had here
        yield
        return
    with _watch_lock:
        _watches.add(w)
        _watch_wake.set()
        if not _watcher:
            _watcher.append(threading.Thread(target=_watch_all, daemon=True,
                                             name="symdyn-memory-watch"))
            _watcher[0].start()
    try:
        try:
            yield
        finally:
            with _watch_lock:
                w.open = False
                _watches.discard(w)
    except w.over:
        raise over_memory(bound, what) from None
    finally:
        if w.fired:
            try:
                _deliver(w.target, None)    # fired as the block ended: taken back
            except w.over:
                pass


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
