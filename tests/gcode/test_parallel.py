"""gcode/parallel.py: chunks on threads give the loop's results, in order, and its errors."""
import threading

import numpy as np
import pytest

from gcode import parallel


@pytest.fixture
def two_workers(monkeypatch):
    monkeypatch.setattr(parallel, "workers", lambda: 2)  # threads even on a one-core runner


def test_results_come_in_the_order_of_the_items(two_workers):
    rng = np.random.default_rng(3)
    chunks = [rng.normal(size=(int(n), 6)) for n in rng.integers(1, 50_000, 9)]
    out = parallel.parallel_map(lambda a: np.sort(a, axis=0).sum(axis=0), chunks)
    assert len(out) == len(chunks)
    for got, a in zip(out, chunks):
        assert np.array_equal(got, np.sort(a, axis=0).sum(axis=0))


def test_chunks_run_on_threads_and_serial_keeps_them_here(two_workers):
    seen = []
    parallel.parallel_map(lambda x: seen.append(threading.current_thread().name), range(4))
    assert all(name.startswith("nctraj-chunk") for name in seen)
    seen.clear()
    with parallel.serial():
        parallel.parallel_map(lambda x: seen.append(threading.current_thread().name), range(4))
    assert seen == [threading.current_thread().name] * 4
    assert parallel.THREADS  # restored


def test_one_item_or_one_core_runs_here(monkeypatch):
    here = threading.current_thread().name
    assert parallel.parallel_map(lambda x: threading.current_thread().name, [0]) == [here]
    monkeypatch.setattr(parallel, "workers", lambda: 1)
    assert parallel.parallel_map(lambda x: threading.current_thread().name, range(3)) == [here] * 3


def test_an_error_of_a_chunk_is_raised_here(two_workers):
    def fn(x):
        if x == 2:
            raise ValueError("chunk 2")
        return x

    with pytest.raises(ValueError, match="chunk 2"):
        parallel.parallel_map(fn, range(5))


def test_workers_is_the_affinity():
    import os

    if hasattr(os, "sched_getaffinity"):
        assert parallel.workers() == len(os.sched_getaffinity(0))
    assert parallel.workers() >= 1
