"""Each answer of a class checked within its own bounds (``symdyn grade``).

Takes the answers to one problem file and checks them one at a time in a
child process forked from the grader after the problem has been derived
(so the derivation is shared, never redone per answer): the child runs
with an address-space limit of :data:`ANSWER_MEMORY` bytes above what the
grader already uses (``RLIMIT_AS``), and the grader waits at most
:data:`ANSWER_SECONDS` seconds for each verdict. An answer past either
bound is graded ``unreadable`` with a finding that names the bound, the
child is killed and a fresh one takes the next answer: one pathological
answer in a class of 300 costs its own bound and no more. The child dies
with the grader (:func:`~symdyn.interrupt.worker_init`), and where fork or
``RLIMIT_AS`` is not to be had (not POSIX) the answers are checked in the
grader itself, unbounded.
"""

from __future__ import annotations

import contextlib
import os
import signal
import threading
from multiprocessing.connection import Pipe

from ..interrupt import worker_init

__all__ = ["Bounded", "ANSWER_SECONDS", "ANSWER_MEMORY", "TIME_BOUND", "MEMORY_BOUND"]

#: Wall-clock seconds one answer's check may take.
ANSWER_SECONDS = 20.0
#: Bytes of memory (address space) one answer's check may add to the grader's.
ANSWER_MEMORY = 1 << 30
#: The finding kinds of an answer past its bounds.
TIME_BOUND, MEMORY_BOUND = "over_time_bound", "over_memory_bound"

try:
    import resource
except ImportError:                 # pragma: no cover - not POSIX
    resource = None


def _address_space():
    """This process's virtual memory in bytes (Linux; else None)."""
    try:
        with open("/proc/self/statm") as f:
            return int(f.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError, IndexError):
        return None


#: The signals that stop symdyn (:mod:`symdyn.interrupt`).
_STOPPING = {signal.SIGINT, signal.SIGTERM, signal.SIGHUP}


def block_stopping(signals=None):
    """Block the stopping signals (or ``signals``) in this thread around a
    fork, so that one that comes meanwhile is taken after it (inside fork's
    own hooks Python could only print it as ignored); the mask before (None:
    not POSIX), for :func:`unblock`."""
    try:
        return signal.pthread_sigmask(signal.SIG_BLOCK, _STOPPING if signals is None else signals)
    except (AttributeError, OSError, ValueError):     # pragma: no cover - not POSIX
        return None


def unblock(masked):
    if masked is not None:
        signal.pthread_sigmask(signal.SIG_SETMASK, masked)


def _child(conn, func, memory, parent, masked=None):
    """The checking child's loop: a request in, ``("ok", result)`` or
    ``("memory", None)`` out, until the pipe closes."""
    worker_init(parent, main_thread=threading.current_thread() is threading.main_thread())
    unblock(masked)
    used = _address_space()
    if used is not None and resource is not None:
        with contextlib.suppress(ValueError, OSError):
            resource.setrlimit(resource.RLIMIT_AS, (used + memory, resource.RLIM_INFINITY))
    while True:
        try:
            item = conn.recv()
        except EOFError:
            return
        try:
            out = ("ok", func(item))
        except MemoryError:
            out = ("memory", None)
        conn.send(out)


class Bounded:
    """``bounded(item)`` is ``("ok", func(item))``, ``("time", None)`` past
    ``seconds`` or ``("memory", None)`` past ``memory`` bytes; ``func`` runs
    in a child process (plain in this one without ``os.fork``). Use it as a
    context manager: the child is stopped at the end, or on an error."""

    def __init__(self, func, seconds=None, memory=None):
        self.func = func
        self.seconds = ANSWER_SECONDS if seconds is None else seconds
        self.memory = ANSWER_MEMORY if memory is None else memory
        self.pid = self.conn = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def _start(self):
        ours, theirs = Pipe()
        parent = os.getpid()
        # no stopping signal inside fork's own hooks (where Python could only print
        # it as ignored): one that comes meanwhile is taken once the fork is done
        masked = block_stopping()
        try:
            pid = os.fork()
        except BaseException:
            unblock(masked)
            raise
        if pid == 0:                # the child: never returns into the grader's code
            code = 0
            try:
                ours.close()
                _child(theirs, self.func, self.memory, parent, masked)
            except BaseException:
                code = 1
            finally:
                os._exit(code)
        unblock(masked)
        theirs.close()
        self.pid, self.conn = pid, ours

    def close(self):
        """Stop the child (SIGKILL: it holds nothing to clean up)."""
        if self.pid is None:
            return
        with contextlib.suppress(OSError):
            self.conn.close()
        with contextlib.suppress(OSError):
            os.kill(self.pid, signal.SIGKILL)
        with contextlib.suppress(OSError):
            os.waitpid(self.pid, 0)
        self.pid = self.conn = None

    def __call__(self, item):
        if not hasattr(os, "fork"):         # pragma: no cover - not POSIX
            return "ok", self.func(item)
        if self.pid is None:
            self._start()
        try:
            self.conn.send(item)
            if self.conn.poll(self.seconds):
                return self.conn.recv()
            self.close()
            return "time", None
        except (EOFError, OSError):         # it died: past its memory (or a crash in C)
            self.close()
            return "memory", None
        except BaseException:
            self.close()
            raise
