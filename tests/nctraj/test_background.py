"""nctraj.background: a function computed in a forked process gives what it gives here, errors included."""
import multiprocessing
import os
import sys
import time

import pytest

from nctraj.background import Background


def _square_and_pid(x):
    return x * x, os.getpid()


def _fail(message):
    raise ValueError(message)


def test_result_comes_from_another_process_where_fork_exists():
    value, pid = Background(_square_and_pid, 7).result()
    assert value == 49
    if sys.platform.startswith("linux"):
        assert pid != os.getpid()


def test_errors_are_raised_when_the_result_is_asked_for():
    job = Background(_fail, "no parametrisation")
    with pytest.raises(ValueError, match="no parametrisation"):
        job.result()


def test_a_cancelled_job_is_stopped_not_waited_for():
    job = Background(time.sleep, 600)
    child = job.process
    job.cancel()
    if child is not None:
        assert child.exitcode is not None and child.exitcode < 0  # ended by a signal, not by finishing


def test_without_fork_it_runs_here(monkeypatch):
    monkeypatch.setattr(multiprocessing, "get_all_start_methods", lambda: ["spawn"])
    value, pid = Background(_square_and_pid, 3).result()
    assert (value, pid) == (9, os.getpid())


def test_inside_inline_it_runs_here_and_forks_again_after():
    from nctraj import background

    with background.inline():
        job = Background(_square_and_pid, 4)
        assert job.process is None
        assert job.result() == (16, os.getpid())
    if sys.platform.startswith("linux"):
        job = Background(_square_and_pid, 5)
        assert job.process is not None
        assert job.result()[0] == 25


def test_inside_inline_the_stages_chunks_run_in_one_thread():
    """A batch worker keeps its core busy with its pair: no threads for the chunks (gcode.parallel)."""
    from gcode import parallel
    from nctraj import background

    with background.inline():
        assert not parallel.THREADS
    assert parallel.THREADS


def _daemon_child(outbox):
    job = Background(_square_and_pid, 6)
    outbox.send((job.process is None, job.result() == (36, os.getpid())))


def test_a_daemonic_process_runs_it_here():
    # multiprocessing refuses children to a daemonic process (a Dask worker is one)
    inbox, outbox = multiprocessing.Pipe(duplex=False)
    p = multiprocessing.Process(target=_daemon_child, args=(outbox,), daemon=True)
    p.start()
    assert inbox.recv() == (True, True)
    p.join()


def _spin(n):
    return sum(i * i for i in range(n))


def test_timings_are_kept_for_a_benchmark(monkeypatch):
    """With background.TIMINGS a list, each answered job appends its name, the CPU its function
    took where it ran, its wall time from start to answer and the caller's wait, forked or not."""
    from nctraj import background

    monkeypatch.setattr(background, "TIMINGS", [])
    assert Background(_spin, 200_000).result() == _spin(200_000)
    with background.inline():
        Background(_spin, 1000).result()
    forked, here = background.TIMINGS
    assert (forked.name, here.name) == ("_spin", "_spin")
    assert forked.forked == sys.platform.startswith("linux") and not here.forked
    for t in (forked, here):
        assert t.cpu >= 0.0 and 0.0 <= t.waited <= t.wall
    assert forked.cpu > 0.0  # the child's own CPU time, sent with its answer


def _killed():
    os.kill(os.getpid(), 9)


def test_a_job_that_lets_go_of_its_arguments_is_not_run_again_here():
    # rerun=False: the arguments are the child's alone once it is forked; a child that dies is an error
    job = Background(_square_and_pid, 8, rerun=False)
    assert job.result()[0] == 64
    job = Background(_killed, rerun=False)
    if job.process is not None:
        assert job.args is None
        with pytest.raises(ValueError, match="died"):
            job.result()
