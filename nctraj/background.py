"""Run a function in a forked process while this one goes on working.

For CPU-bound stages that hold the GIL (toppra's per-grid-point Python loops),
a thread would not overlap; a forked process inherits everything already
imported and computed, so starting it costs milliseconds.  Where fork is not
available (Windows, macOS defaults) or the process dies, the function simply
runs here when its result is asked for.
"""
from __future__ import annotations

import multiprocessing
import sys
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool


class Background:
    """``fn(*args)`` started now; :meth:`result` waits for it (exceptions are raised there)."""

    def __init__(self, fn, *args):
        self.fn, self.args = fn, args
        self.pool = self.future = None
        if "fork" in multiprocessing.get_all_start_methods():
            sys.stdout.flush()  # a forked child must not write our buffered output a second time
            sys.stderr.flush()
            self.pool = ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("fork"))
            self.future = self.pool.submit(fn, *args)

    def result(self):
        if self.future is None:
            return self.fn(*self.args)
        try:
            return self.future.result()
        except BrokenProcessPool:
            return self.fn(*self.args)
        finally:
            self.pool.shutdown()
