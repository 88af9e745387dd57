"""The time bound holds in every thread: the main thread by its alarm, any
other (a library user's worker, a Jupyter kernel, a web server) by a
deadline the interpreter raises in the working thread."""

import threading
import time

import pytest


from symdyn.solution.timebound import time_bound

#: a deadline that lands in the wrong thread, or after its block, fails the test
pytestmark = pytest.mark.filterwarnings("error::pytest.PytestUnhandledThreadExceptionWarning")


class TooLong(BaseException):
    def __init__(self, seconds):
        super().__init__(seconds)
        self.seconds = seconds


def spin(seconds):
    """Pure-Python work for ``seconds`` (as sympy's is)."""
    end = time.perf_counter() + seconds
    n = 0
    while time.perf_counter() < end:
        n += 1
    return n


def in_thread(fn):
    box = {}

    def run():
        try:
            box["value"] = fn()
        except BaseException as exc:            # noqa: BLE001 - handed back to the test
            box["error"] = exc

    worker = threading.Thread(target=run)
    worker.start()
    worker.join(30)
    assert not worker.is_alive()
    return box


def bounded_spin(bound, work):
    with time_bound(bound, TooLong):
        spin(work)
    return "finished"


@pytest.mark.parametrize("where", ["main", "thread"])
def test_work_past_its_bound_is_stopped(where):
    start = time.perf_counter()
    if where == "main":
        with pytest.raises(TooLong) as info:
            bounded_spin(0.2, 10)
        error = info.value
    else:
        error = in_thread(lambda: bounded_spin(0.2, 10))["error"]
    assert isinstance(error, TooLong) and error.seconds == 0.2
    assert time.perf_counter() - start < 3


@pytest.mark.parametrize("where", ["main", "thread"])
def test_work_within_its_bound_finishes_and_nothing_fires_later(where):
    def job():
        out = bounded_spin(0.3, 0.05)
        spin(0.6)                          # past the bound, outside it: nothing is raised
        return out
    assert (job() if where == "main" else in_thread(job)["value"]) == "finished"


def test_nested_bounds_in_a_thread_are_told_apart():
    class Outer(TooLong):
        pass

    def job():
        try:
            with time_bound(0.2, Outer):
                with time_bound(5, TooLong):
                    spin(10)
        except Outer as exc:
            return ("outer", exc.seconds)
    assert in_thread(job)["value"] == ("outer", 0.2)


def test_many_threads_each_keep_their_own_bound():
    results = {}

    def job(i):
        try:
            with time_bound(0.1 if i % 2 else 5, TooLong):
                spin(0.4)
            results[i] = "finished"
        except TooLong:
            results[i] = "stopped"

    workers = [threading.Thread(target=job, args=(i,)) for i in range(6)]
    for w in workers:
        w.start()
    for w in workers:
        w.join(30)
    assert results == {i: "stopped" if i % 2 else "finished" for i in range(6)}
