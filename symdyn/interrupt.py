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

No worker outlives its parent, even one killed with SIGKILL (as a platform's
timeout does): :func:`worker_pool` makes the pool, and its workers ask the
kernel for SIGTERM when their parent dies (Linux ``PR_SET_PDEATHSIG``) and
watch the parent themselves (a ``pidfd``, else its pid every
:data:`WATCH_PERIOD` seconds) where that is not to be had. The kernel's
signal comes when the *thread* that forked the worker ends, not the
process: it is asked for only when the pool is made in the main thread
(which lasts as long as the process), and only with the ``fork`` start
method (a worker forked by a fork server has that server as its parent);
the watch covers the rest. :func:`die_with_parent` gives a child such as
TeX the same (SIGKILL, in ``preexec_fn``).
"""

from __future__ import annotations

import contextlib
import os
import select
import signal
import sys
import threading
import time

from .lazyimport import lazy

#: imported on first use (a pool of workers, a child's death signal): the command
#: line's start, and a bad-input error above all, do not pay for them
ctypes = lazy("ctypes")
multiprocessing = lazy("multiprocessing")

__all__ = ["Terminated", "handle_signals", "worker_init", "worker_task", "stop_pool", "GRACE",
           "worker_pool", "die_with_parent", "WATCH_PERIOD"]

GRACE = 10.0            #: seconds a stopped worker has to clean up before SIGKILL
WATCH_PERIOD = 0.25     #: seconds between two looks at the parent (without a pidfd)
_PR_SET_PDEATHSIG = 1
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


def _load_prctl():
    """libc's ``prctl`` (Linux), or None."""
    if not sys.platform.startswith("linux"):
        return None
    fn = None
    for lib in (None, "libc.so.6"):      # the process's own symbols first (no ldconfig run)
        try:
            fn = ctypes.CDLL(lib, use_errno=True).prctl
            break
        except (OSError, AttributeError):     # pragma: no cover - no libc to be had
            continue
    if fn is None:                            # pragma: no cover
        return None
    fn.argtypes = [ctypes.c_int, ctypes.c_ulong, ctypes.c_ulong, ctypes.c_ulong,
                   ctypes.c_ulong]
    fn.restype = ctypes.c_int
    return fn


_PRCTL = _load_prctl()      # looked up here, never between fork and exec


def parent_death_signal(signum):
    """Ask the kernel for ``signum`` when this process's parent thread ends;
    True when granted (Linux only)."""
    return _PRCTL is not None and _PRCTL(_PR_SET_PDEATHSIG, int(signum), 0, 0, 0) == 0


def die_with_parent():
    """``preexec_fn`` of a child that must not outlive its parent (TeX): SIGKILL
    when the thread that started it ends (it waits for the child, so that is
    when the process ends or is killed). Only an already looked-up C call runs
    between fork and exec."""
    if _PRCTL is not None:
        _PRCTL(_PR_SET_PDEATHSIG, 9, 0, 0, 0)


def _parent_gone(parent):
    """Stop this worker: its parent has died (cleanup as for SIGTERM, then
    out, whatever the main thread is doing)."""
    with contextlib.suppress(OSError):
        os.kill(os.getpid(), signal.SIGTERM)
    time.sleep(2 * WATCH_PERIOD + 1.0)
    os._exit(128 + signal.SIGTERM)


def _watch(parent):
    """Return when the process ``parent`` has ended (a daemon thread's loop)."""
    fd = None
    with contextlib.suppress(AttributeError, OSError):
        fd = os.pidfd_open(parent)
    if fd is not None:
        poller = select.poll()
        poller.register(fd, select.POLLIN)
        while not poller.poll(None):
            pass
        return
    while True:                             # pragma: no cover - kernels before 5.3
        if os.getppid() != parent:
            try:
                os.kill(parent, 0)
            except ProcessLookupError:
                return
            except PermissionError:
                pass
        time.sleep(WATCH_PERIOD)


def worker_init(parent=None, main_thread=False):
    """Initializer of a pool worker: SIGINT, SIGTERM and SIGHUP stop it; with
    ``parent`` (its pid) it also stops when that process dies, SIGKILL
    included (the kernel's parent-death signal when the pool was made in the
    parent's main thread and the worker is its child, and a watch thread)."""
    for s in (signal.SIGINT, *_SIGNALS):
        signal.signal(s, _worker_signal)
    if parent is None:
        return
    if main_thread and os.getppid() == parent:
        parent_death_signal(signal.SIGTERM)
    if os.getppid() == parent or _alive(parent):
        threading.Thread(target=lambda: (_watch(parent), _parent_gone(parent)),
                         name="symdyn-parent-watch", daemon=True).start()
    else:                           # the parent died before the signal was asked for
        os._exit(128 + signal.SIGTERM)


def _alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:         # pragma: no cover - another user's pid
        return True
    return True


def worker_pool(jobs):
    """A ProcessPoolExecutor of ``jobs`` workers that stop with their parent
    (:func:`worker_init`); use it from one thread, and stop it with
    :func:`stop_pool` on an error or a signal."""
    from concurrent.futures import ProcessPoolExecutor
    ctx = None
    if "fork" in multiprocessing.get_all_start_methods() and sys.platform.startswith("linux"):
        ctx = multiprocessing.get_context("fork")   # the workers are this process's children
    main = threading.current_thread() is threading.main_thread()
    return ProcessPoolExecutor(max_workers=jobs, mp_context=ctx, initializer=worker_init,
                               initargs=(os.getpid(), main))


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
