"""Signals: an interrupted command cleans up like one that failed.

SIGTERM and SIGHUP raise :class:`Terminated` in the main thread (as SIGINT
raises ``KeyboardInterrupt``), so every ``finally`` runs: TeX's process group
is killed (:mod:`symdyn.presentation.writers.tex`), temporary files and scratch folders are
removed (:mod:`symdyn.presentation.writers.files`), and the command line exits 128 + the signal
(130 for SIGINT, 143 for SIGTERM).

Worker processes of ``build --jobs N`` (:func:`worker_init`) do the same
cleanup, then exit at once instead of taking the next problem;
:func:`stop_pool` stops them from the parent (SIGTERM, then SIGKILL after
:data:`GRACE` seconds).
"""

from __future__ import annotations

import contextlib
import os
import signal
import threading

__all__ = ["Terminated", "handle_signals", "worker_init", "worker_task", "stop_pool", "GRACE"]

GRACE = 10.0            #: seconds a stopped worker has to clean up before SIGKILL
_SIGNALS = tuple(s for s in (getattr(signal, "SIGTERM", None), getattr(signal, "SIGHUP", None))
                 if s is not None)
_IN_TASK = [False]      # in a worker: whether a problem is being solved


class Terminated(BaseException):
    """SIGTERM or SIGHUP arrived (a BaseException, like KeyboardInterrupt:
    ``except Exception`` does not swallow it)."""

    def __init__(self, signum):
        super().__init__(f"terminated by signal {signum}")
        self.signum = signum


def _raise(signum, frame):
    raise Terminated(signum)


@contextlib.contextmanager
def handle_signals():
    """SIGTERM and SIGHUP raise :class:`Terminated` inside the block (main
    thread only; the previous handlers come back after it)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = {s: signal.signal(s, _raise) for s in _SIGNALS}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)


def _worker_signal(signum, frame):
    if _IN_TASK[0]:
        if signum == signal.SIGINT:
            raise KeyboardInterrupt
        raise Terminated(signum)
    os._exit(128 + signum)          # idle: nothing to clean up


def worker_init():
    """Initializer of a pool worker: SIGINT, SIGTERM and SIGHUP stop it."""
    for s in (signal.SIGINT, *_SIGNALS):
        signal.signal(s, _worker_signal)


def worker_task(func, arg):
    """Run ``func(arg)`` in a worker; when a signal stops it, the cleanup of
    ``func`` runs and the worker exits (it takes no further problem)."""
    _IN_TASK[0] = True
    try:
        return func(arg)
    except Terminated as exc:
        os._exit(128 + exc.signum)
    except KeyboardInterrupt:
        os._exit(128 + signal.SIGINT)
    finally:
        _IN_TASK[0] = False


def stop_pool(pool):
    """Stop a ProcessPoolExecutor now: queued problems cancelled, running
    workers sent SIGTERM (they kill their TeX and remove their temporary
    files), then SIGKILL after :data:`GRACE` seconds."""
    block = {signal.SIGINT, *_SIGNALS}      # a second Ctrl-C waits for the cleanup
    old = signal.pthread_sigmask(signal.SIG_BLOCK, block)
    try:
        procs = list((getattr(pool, "_processes", None) or {}).values())
        pool.shutdown(wait=False, cancel_futures=True)
        for p in procs:
            with contextlib.suppress(OSError, ValueError, AttributeError):
                p.terminate()
        for p in procs:
            with contextlib.suppress(OSError, ValueError, AttributeError):
                p.join(GRACE)
                if p.is_alive():
                    p.kill()
                    p.join(1.0)
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)
