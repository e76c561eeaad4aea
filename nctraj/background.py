"""Run a function in a forked process while this one goes on working.

For CPU-bound stages that hold the GIL (the TOPP bounds, the limit checks),
a thread would not overlap; a forked process inherits everything already
imported and computed, so starting it costs milliseconds.  Off Linux (fork is
missing on Windows and unsafe with macOS system libraries) or where the child
dies, the function simply runs here when its result is asked for.

Ctrl-C during a fork is held (:func:`sigint_held`) and answered right after it: a
KeyboardInterrupt raised inside CPython's at-fork hooks (``os.register_at_fork``:
logging's and threading's lock re-initialisation) is printed as "Exception ignored"
and lost, so the parent ran on and exited 0, and the child, not yet ignoring SIGINT,
printed that traceback too.

Inside :func:`inline` (a batch's workers, which already keep every core busy
with one pair each) and in daemonic processes (a Dask worker: multiprocessing
refuses them children) the function runs here too.
"""
from __future__ import annotations

import contextlib
from dataclasses import dataclass
import multiprocessing
import signal
import sys
import threading
import time

from gcode.parallel import serial

#: False inside :func:`inline`: every Background runs its function when asked for the result.
FORK = True
#: When a list (a benchmark sets it), every Background answered appends a :class:`Timing`.
TIMINGS = None


@dataclass(frozen=True)
class Timing:
    """One Background: its function's name, the CPU seconds it took (in the child, or here when
    it ran here), the wall seconds from its start to its answer, and those of them the caller
    spent waiting in :meth:`Background.result`."""

    name: str
    cpu: float
    wall: float
    waited: float
    forked: bool


@contextlib.contextmanager
def inline():
    """Run every Background started in this block in this process, and every chunk map of the
    stages in its calling thread (gcode.parallel.serial)."""
    global FORK
    before, FORK = FORK, False
    try:
        with serial():
            yield
    finally:
        FORK = before


@contextlib.contextmanager
def sigint_held():
    """Hold Ctrl-C for the block (forking processes, starting threads that fork) and answer it
    with this process's handler when the block ends.  A child forked inside inherits SIGINT
    blocked and a handler that only notes it, so it can ignore SIGINT before any arrives;
    threads started inside inherit the block (their children too).  Only the main thread
    receives Python's signal handlers: elsewhere the block runs as it is."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    before = signal.getsignal(signal.SIGINT)
    if not callable(before):  # ignored, default or not Python's: nothing can be lost
        yield
        return
    caught = []
    signal.signal(signal.SIGINT, lambda signum, frame: caught.append(signum))
    mask = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT}) if hasattr(signal, "pthread_sigmask") else None
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, before)
        if mask is not None:
            signal.pthread_sigmask(signal.SIG_SETMASK, mask)  # one still pending reaches ``before`` now
        if caught:
            before(signal.SIGINT, None)


def ignore_sigint() -> None:
    """In a child forked inside :func:`sigint_held`: ignore SIGINT from now on (the parent alone
    answers Ctrl-C, which reaches the whole process group) and drop the inherited block."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


def without_sigint(fn, *args):
    """``fn(*args)`` in a thread with SIGINT blocked, so the threads and processes it starts (a
    Dask LocalCluster's event loop and the worker processes it spawns: the mask survives exec)
    never see a Ctrl-C, which the terminal sends to the whole process group; this thread waits
    for it and stays interruptible.  Its exception is raised here."""
    if not hasattr(signal, "pthread_sigmask"):
        return fn(*args)
    out: dict = {}

    def target():
        try:
            out["value"] = fn(*args)
        except BaseException as err:  # noqa: BLE001 - raised in the caller's thread
            out["error"] = err

    mask = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        thread = threading.Thread(target=target, name="without SIGINT", daemon=True)
        thread.start()
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, mask)
    while thread.is_alive():
        thread.join(0.1)
    if "error" in out:
        raise out["error"]
    return out["value"]


def _can_fork() -> bool:
    return (FORK and sys.platform.startswith("linux") and "fork" in multiprocessing.get_all_start_methods()
            and not multiprocessing.current_process().daemon)


class Background:
    """``fn(*args)`` started now; :meth:`result` waits for it (its exception is raised there),
    :meth:`cancel` stops it.

    With ``rerun=False`` a forked job's arguments are let go of here once the child has them (their
    memory is then the child's alone, copy-on-write, and this process may free it), so a child that
    dies cannot be run again here: :meth:`result` raises ValueError instead."""

    def __init__(self, fn, *args, rerun: bool = True):
        self.fn, self.args = fn, args
        self.process = self.inbox = None
        self.started = time.perf_counter()
        if _can_fork():
            sys.stdout.flush()  # a forked child must not write our buffered output a second time
            sys.stderr.flush()
            ctx = multiprocessing.get_context("fork")
            self.inbox, outbox = ctx.Pipe(duplex=False)
            self.process = ctx.Process(target=_run, args=(outbox, fn, args), daemon=True)
            with sigint_held():
                self.process.start()
            outbox.close()
            if not rerun:
                self.args = None

    def result(self):
        asked = time.perf_counter()
        if self.process is None:
            return self._here(asked)
        try:
            ok, value, cpu = self.inbox.recv()
        except EOFError:  # the child died without an answer
            if self.args is None:
                raise ValueError(f"the background job {getattr(self.fn, '__name__', self.fn)} died") from None
            return self._here(asked)
        finally:
            self.cancel()
        self._time(cpu, asked, True)
        if ok:
            return value
        raise value

    def _here(self, asked):
        c = time.process_time()
        try:
            return self.fn(*self.args)
        finally:
            self._time(time.process_time() - c, asked, False)

    def _time(self, cpu, asked, forked):
        if TIMINGS is not None:
            now = time.perf_counter()
            TIMINGS.append(Timing(getattr(self.fn, "__name__", str(self.fn)), cpu, now - self.started,
                                  now - asked, forked))

    def cancel(self) -> None:
        if self.process is not None:
            self.process.terminate()
            self.process.join()
            self.inbox.close()
            self.process = None


def _run(outbox, fn, args):
    # Ctrl-C reaches the whole process group: the parent alone answers it (and ends this
    # child); a KeyboardInterrupt here would print a worker's traceback
    ignore_sigint()
    try:
        value = fn(*args)
        outbox.send((True, value, time.process_time()))  # (a forked child's CPU time starts at 0)
    except Exception as err:  # noqa: BLE001 - handed to the parent, raised there
        outbox.send((False, err, time.process_time()))
    finally:
        outbox.close()
