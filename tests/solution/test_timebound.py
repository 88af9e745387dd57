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
            # the bounded ones work 15 times their bound: a loaded machine's
            # scheduler may let the timer wait a while for the interpreter
            with time_bound(0.1 if i % 2 else 5, TooLong):
                spin(1.5 if i % 2 else 0.4)
            results[i] = "finished"
        except TooLong:
            results[i] = "stopped"

    workers = [threading.Thread(target=job, args=(i,)) for i in range(6)]
    for w in workers:
        w.start()
    for w in workers:
        w.join(30)
    assert results == {i: "stopped" if i % 2 else "finished" for i in range(6)}


# --- the memory bound of the same blocks ------------------------------------

def grow(megabytes):
    """Hold ``megabytes`` more, a megabyte at a time in pure Python (as sympy
    grows its expressions), touching every page; then keep running."""
    held = []
    for _ in range(megabytes):
        held.append(bytearray(b"x" * (1 << 20)))
    spin(0.5)
    return len(held)


def bounded_grow(bound_mb, megabytes):
    with time_bound(30, TooLong, "the test's work", memory=bound_mb << 20):
        grow(megabytes)
    return "finished"


@pytest.mark.parametrize("where", ["main", "thread"])
def test_work_past_its_memory_bound_is_stopped_with_the_figure(where):
    from symdyn.errors import LimitError
    if where == "main":
        with pytest.raises(LimitError) as info:
            bounded_grow(40, 400)
        error = info.value
    else:
        error = in_thread(lambda: bounded_grow(40, 400))["error"]
    assert isinstance(error, LimitError)
    assert error.budget == "memory"
    assert "the test's work needed more than 40 MB of memory" in str(error)
    assert "SYMDYN_MEMORY_MB" in str(error)


@pytest.mark.parametrize("where", ["main", "thread"])
def test_work_within_its_memory_bound_finishes_and_nothing_is_raised_later(where):
    if where == "main":
        assert bounded_grow(400, 20) == "finished"
    else:
        assert in_thread(lambda: bounded_grow(400, 20)) == {"value": "finished"}
    spin(0.3)                                   # a late delivery would land here


def test_the_environment_sets_the_memory_bound(monkeypatch):
    from symdyn.errors import LimitError
    monkeypatch.setenv("SYMDYN_MEMORY_MB", "30")
    with pytest.raises(LimitError, match="more than 30 MB"):
        with time_bound(30, TooLong, "the test's work"):
            grow(300)
    monkeypatch.setenv("SYMDYN_MEMORY_MB", "0")         # no bound
    with time_bound(30, TooLong, "the test's work"):
        assert grow(60) == 60


def test_a_symbolic_response_past_the_memory_bound_is_given_in_numbers(monkeypatch, tmp_path):
    """The response in the symbols is the part of a solve that may grow; past
    the bound the sheet gives the response in numbers and says why."""
    import symdyn
    import symdyn.solution.timebound as tb
    calls = {"n": 0}
    real = tb.resident

    def resident():               # the process 'grows' 2 GB once the symbolic block is open
        calls["n"] += 1
        return real() + (0 if calls["n"] == 1 else 2 << 30)

    monkeypatch.setattr(tb, "resident", resident)
    import symdyn.solution.solve as solve_stage
    solve_one = solve_stage._solve_one

    def slow_symbolic(analysis, ps, out, subs, symbolic):       # long enough for a look
        if symbolic:
            spin(0.5)
        return solve_one(analysis, ps, out, subs, symbolic)

    monkeypatch.setattr(solve_stage, "_solve_one", slow_symbolic)
    path = tmp_path / "p.toml"
    path.write_text('title = "mass and spring"\n[parameters]\nm = 1\nk = 4\nF = 1\n'
                    '[[element]]\nkind = "force_source"\nname = "F"\nnodes = ["g", "a"]\n'
                    'input = "step"\n'
                    '[[element]]\nkind = "mass"\nname = "m"\nnodes = ["a"]\n'
                    '[[element]]\nkind = "spring"\nname = "k"\nnodes = ["a", "g"]\n'
                    '[solve]\noutputs = ["x_m"]\n')
    sol = symdyn.solve(symdyn.load_problem(path))
    out = sol.outputs["x_m"] if hasattr(sol, "outputs") else sol["x_m"]
    assert out.response is not None
    assert out.response_symbolic is None
    assert "needed more than" in out.note and "MB of memory" in out.note


def test_a_forked_child_bounds_its_own_memory():
    """A build's and grade's workers are forked: the parent's watch thread is
    not theirs, so the child's bound must start its own."""
    import os
    with time_bound(30, TooLong, "the parent's work", memory=400 << 20):
        pass                                    # the parent's watch thread is running
    pid = os.fork()
    if pid == 0:                                # the child: stopped past 40 MB, or exit 3
        code = 3
        try:
            bounded_grow(40, 400)
        except BaseException as exc:            # noqa: BLE001
            code = 0 if "needed more than 40 MB" in str(exc) else 4
        os._exit(code)
    _, status = os.waitpid(pid, 0)
    assert os.waitstatus_to_exitcode(status) == 0
