"""Independent chunks of array work on threads, one per core.

The stages already cut their long array work into chunks that share nothing (to
bound memory: a smoothing system, a block of Jacobians, a run of probes).  numpy
releases the GIL inside its loops and LAPACK calls, so such chunks run side by side
on threads where a core is idle: the main process of a compile leaves one idle
while it solves and plans (the forked TOPP bounds are short).  The result is the
list of the chunks' results in order, each computed exactly as alone: the same
numbers as a plain loop, bit for bit.

A process that already keeps every core busy with its own work (a batch worker, one
pair per core) turns the threads off with :func:`serial`.  Threads are made per call
and joined before it returns, so a process forked later (nctraj.background) inherits
no pool.  This module sits in the first stage so that every stage may use it; it
knows nothing of G-code.
"""
from __future__ import annotations

import contextlib
from concurrent.futures import ThreadPoolExecutor
import os

#: False inside :func:`serial`: every map runs in the calling thread.
THREADS = True


def workers() -> int:
    """The cores this process may run on (its CPU affinity), at least 1."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):  # (no affinity call off Linux)
        return max(1, os.cpu_count() or 1)


@contextlib.contextmanager
def serial():
    """Run every :func:`parallel_map` of this block in the calling thread."""
    global THREADS
    before, THREADS = THREADS, False
    try:
        yield
    finally:
        THREADS = before


def parallel_map(fn, items) -> list:
    """``[fn(x) for x in items]``, the items spread over one thread per core where there are
    two or more of each (else in this thread).  An exception of ``fn`` is raised here, after
    the chunks already running have finished."""
    items = list(items)
    n = min(workers(), len(items)) if THREADS else 1
    if n < 2:
        return [fn(x) for x in items]
    with ThreadPoolExecutor(max_workers=n, thread_name_prefix="nctraj-chunk") as pool:
        return list(pool.map(fn, items))
