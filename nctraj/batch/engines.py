"""Where a batch's tasks run: a local process pool (pebble) or a Dask cluster (dask.distributed).

Both take the same :class:`~nctraj.batch.tasks.Task` objects and yield each
(task, outcome) as it finishes, in whatever order that is.  Neither lets one pair stop
the batch: a pair over the time limit or one whose worker dies is yielded as
that pair's outcome, with the reason, and the other pairs go on.

- :class:`LocalEngine`: ``pebble.ProcessPool`` (one process per core by default).
  Pebble kills a worker whose task exceeds its timeout and replaces a worker
  that dies, failing only the task it was running; ``concurrent.futures``'
  pool breaks as a whole when one worker dies.  On Linux the workers are forked
  from this process after the machines are loaded, so they start warm.
- :class:`DaskEngine`: a ``distributed.Client`` on a scheduler's address, or on a
  ``LocalCluster`` of N worker processes.  Each task ships all its inputs (the
  workers share no file system with us).  A Dask worker runs tasks in threads,
  which cannot be stopped, so under a time limit a task computes in a process
  forked from the worker and killed at the deadline.  Dask retries a task whose
  worker died on another worker up to the scheduler's
  ``distributed.scheduler.allowed-failures`` (a ``local:N`` cluster: 0) before
  it reports the task lost.
"""
from __future__ import annotations

import contextlib
import itertools
import os
import queue
import signal
import sys
import time
from dataclasses import replace
from typing import Iterable, Iterator

from nctraj.background import ignore_sigint, sigint_held, without_sigint
from nctraj.batch.tasks import Task, failure, run_task


def timeout_reason(timeout: float) -> str:
    return f"timed out after {timeout:g} s"


def died_reason(how: str) -> str:
    return f"the worker died while computing this pair ({how})"


def _exit_text(code: int | None) -> str:
    if code is not None and code < 0:
        try:
            return f"killed by {signal.Signals(-code).name}"
        except ValueError:
            return f"killed by signal {-code}"
    return f"exit code {code}"


def _fork_context():
    """The fork start method on Linux (workers inherit what is loaded); elsewhere the default."""
    import multiprocessing

    if sys.platform.startswith("linux") and "fork" in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context("fork")
    return multiprocessing.get_context()


def warm(tasks: Iterable[Task]) -> None:
    """Import the compiler and load each machine here, so forked workers inherit them."""
    import nctraj.pipeline  # noqa: F401

    for t in {t.machine.digest: t for t in tasks}.values():
        t.machine.load()
        if t.options.method == "toppra":  # the toppra method plans with toppra itself
            from planner.topp import import_toppra

            import_toppra()


_STARTED = None  # in a pool worker: the queue it reports (key, pid) on as it starts a task


def _init_worker(started) -> None:
    global _STARTED
    _STARTED = started
    ignore_sigint()  # Ctrl-C is the batch's to handle: it stops the pool


def _pool_task(task: Task) -> dict:
    if _STARTED is not None:
        _STARTED.put((task.key, os.getpid()))
    return run_task(task)


class LocalEngine:
    """``jobs`` worker processes on this computer (default: one per core)."""

    def __init__(self, jobs: int | None = None, timeout: float | None = None):
        self.jobs = max(1, int(jobs or os.cpu_count() or 1))
        self.timeout = timeout
        #: key -> pid of the worker computing it, for the pairs running now
        self.running: dict[str, int] = {}

    def describe(self) -> str:
        return f"{self.jobs} local process{'es' if self.jobs > 1 else ''}"

    def run(self, tasks: list[Task]) -> Iterator[tuple[Task, dict]]:
        import pebble

        if not tasks:
            return
        ctx = _fork_context()
        if ctx.get_start_method() == "fork":
            warm(tasks)
        started = ctx.Queue()
        finished: queue.Queue = queue.Queue()
        pool = pebble.ProcessPool(max_workers=min(self.jobs, len(tasks)), initializer=_init_worker,
                                  initargs=(started,), context=ctx)
        futures = {}
        try:
            # the first schedule forks the workers and starts pebble's threads (which fork the
            # replacements): Ctrl-C is held over it and the threads keep SIGINT blocked
            with sigint_held():
                for t in tasks:
                    f = pool.schedule(_pool_task, args=(t,), timeout=self.timeout)
                    futures[f] = t
                    f.add_done_callback(finished.put)
            for _ in range(len(futures)):
                while True:
                    try:
                        f = finished.get(timeout=0.1)
                        break
                    except queue.Empty:
                        self._note_started(started)
                self._note_started(started)
                task = futures.pop(f)
                self.running.pop(task.key, None)
                yield task, self._outcome(task, f)
            pool.close()
        finally:
            if futures:
                pool.stop()
            pool.join()
            started.close()

    def _note_started(self, started) -> None:
        try:
            while True:
                key, pid = started.get_nowait()
                self.running[key] = pid
        except queue.Empty:
            pass

    def _outcome(self, task: Task, f) -> dict:
        import pebble

        try:
            return f.result()
        except TimeoutError:
            return failure(task, timeout_reason(self.timeout), cache=True, timeout=self.timeout)
        except pebble.ProcessExpired as err:
            return failure(task, died_reason(_exit_text(err.exitcode)), cache=False)
        except Exception as err:  # noqa: BLE001 - e.g. a result that cannot be pickled: this pair's failure
            return failure(task, f"internal error: {type(err).__name__}: {err}", cache=False)


def dask_task(task: Task, machine, stock, tool_table, timeout: float | None) -> dict:
    """What a Dask worker runs: the task (its machine and attachments sent apart, once per
    batch, and put back here), in a forked process killed at the deadline when there is a
    ``timeout`` (a worker's threads cannot be stopped); here when there is none."""
    task = replace(task, machine=machine, stock=stock, tool_table=tool_table)
    if timeout is None or not hasattr(os, "fork"):
        return run_task(task)
    warm([task])  # the worker keeps the imports and the machine; each forked child inherits them
    return _forked(task, timeout)


def _forked(task: Task, timeout: float) -> dict:
    """run_task(task) in a child process; its outcome, or the timeout's or the child's death's.
    os.fork, not multiprocessing: a Dask worker is a daemonic process, which multiprocessing
    refuses children."""
    import pickle
    import select

    sys.stdout.flush()
    sys.stderr.flush()
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: compute, send, leave without running the worker's exit handlers
        code = 1
        try:
            os.close(r)
            with os.fdopen(w, "wb") as out:
                out.write(pickle.dumps(run_task(task)))
            code = 0
        finally:
            os._exit(code)
    os.close(w)
    chunks, deadline, status = [], time.monotonic() + timeout, None
    try:
        while True:
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([r], [], [], left)[0]:
                os.kill(pid, signal.SIGKILL)
                return failure(task, timeout_reason(timeout), cache=True, timeout=timeout)
            chunk = os.read(r, 1 << 20)
            if not chunk:
                break
            chunks.append(chunk)
    finally:
        os.close(r)
        status = os.waitpid(pid, 0)[1]
    code = os.waitstatus_to_exitcode(status)
    if code != 0 or not chunks:
        return failure(task, died_reason(_exit_text(code)), cache=False)
    return pickle.loads(b"".join(chunks))


def _start_resource_tracker() -> None:
    """Start multiprocessing's resource tracker here, with its standard error on /dev/null.
    Started by a Dask thread it would unblock SIGINT in that thread (and so in the workers it
    spawns); and after Ctrl-C during a LocalCluster's start it warns on the terminal of the
    semaphores it then removes, as it should."""
    from multiprocessing import resource_tracker

    saved, null = os.dup(2), os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, 2)
        resource_tracker.ensure_running()
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(null)


class DaskEngine:
    """Tasks on a Dask cluster: ``scheduler`` is ``tcp://HOST:PORT`` or ``local:N`` (a LocalCluster
    of N single-threaded worker processes); or pass a connected ``client``."""

    #: tasks on the cluster at once, per worker thread (at least MIN_WINDOW): the scheduler holds
    #: only these programs' texts, not a whole library's, and Ctrl-C has little to cancel
    WINDOW_PER_THREAD = 4
    MIN_WINDOW = 16

    def __init__(self, scheduler: str | None = None, *, client=None, timeout: float | None = None,
                 window: int | None = None):
        if (scheduler is None) == (client is None):
            raise ValueError("give a scheduler address or a client")
        self.scheduler, self.client, self.timeout, self.window = scheduler, client, timeout, window
        self.cluster = None

    def describe(self) -> str:
        return f"Dask scheduler {self.scheduler or self.client.scheduler.address}"

    def connect(self):
        """The client (connecting, or starting the local cluster, on first use)."""
        if self.client is None:
            import dask
            from distributed import Client, LocalCluster

            if self.scheduler.startswith("local:"):
                n = int(self.scheduler.split(":", 1)[1])
                # allowed-failures 0: a pair whose worker dies is that pair's result, as on the pool;
                # worker-saturation 1.0: a worker holds only the pair it computes (Dask's default 1.1
                # queues a second one on a single-threaded worker, and that pair died with it)
                # MALLOC_TRIM_THRESHOLD_ unset: the nanny's 64 KiB makes glibc hand every freed numpy
                # temporary back to the OS and fault it in again on the next one
                # the cluster's threads and worker processes are started with SIGINT blocked: Ctrl-C is
                # ours to answer (the workers printed tracebacks and warnings for it)
                def start():
                    with dask.config.set({"distributed.scheduler.allowed-failures": 0,
                                          "distributed.scheduler.worker-saturation": 1.0,
                                          "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None}):
                        # (port 0 and no dashboard: the scheduler's HTTP server otherwise takes 8787 and
                        # warns on the terminal when another cluster has it)
                        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                               dashboard_address=":0", scheduler_kwargs={"dashboard": False})
                    return cluster, Client(cluster)

                _start_resource_tracker()
                self.cluster, self.client = without_sigint(start)
            else:
                self.client = Client(self.scheduler)
        return self.client

    def close(self, *, interrupted: bool = False) -> None:
        """Shut a local cluster down.  ``interrupted`` (Ctrl-C): its workers are killed first, and
        the shutdown logs nothing; a graceful close with pairs computing waits 4 s per worker and
        logs their cancelled tasks, a dead heartbeat and tracebacks on the terminal."""
        if self.cluster is None:
            return
        if interrupted:
            import logging

            for name in ("distributed", "asyncio", "tornado"):
                logging.getLogger(name).setLevel(logging.CRITICAL + 1)
            for nanny in list(self.cluster.workers.values()):
                pid = getattr(nanny, "pid", None)
                if pid:
                    with contextlib.suppress(OSError):
                        os.kill(pid, signal.SIGKILL)
        try:
            self.client.close()
            self.cluster.close()
        except Exception:  # noqa: BLE001 - after Ctrl-C, workers killed: whatever the close says is moot
            if not interrupted:
                raise
        self.client = self.cluster = None

    def run(self, tasks: list[Task]) -> Iterator[tuple[Task, dict]]:
        from distributed import as_completed

        if not tasks:
            return
        client = self.connect()
        stamp = f"{time.time_ns():x}"
        # the machines, stock and tool table, the same for many tasks, go to each worker once (not inside
        # every task); to all of them, so the scheduler places tasks by load, not by where the data is
        shared: dict = {}

        def ship(x):
            if x is None:
                return None
            if id(x) not in shared:
                shared[id(x)] = (x, client.scatter([x], hash=False, broadcast=True)[0])  # whole, not per item
            return shared[id(x)][1]

        def submit(t: Task):
            light = replace(t, machine=None, stock=None, tool_table=None)
            f = client.submit(dask_task, light, ship(t.machine), ship(t.stock), ship(t.tool_table), self.timeout,
                              key=f"nctraj-{t.key}-{stamp}", pure=False)
            running[f.key] = (t, f)
            return f

        threads = sum(w["nthreads"] for w in client.scheduler_info()["workers"].values())
        window = self.window or max(self.MIN_WINDOW, self.WINDOW_PER_THREAD * threads)
        waiting, running = iter(tasks), {}
        done = as_completed([submit(t) for t in itertools.islice(waiting, window)])
        try:
            for f in done:
                task, _ = running.pop(f.key)
                outcome = self._outcome(task, f)
                f.release()
                for t in waiting:  # one in for each one out
                    done.add(submit(t))
                    break
                yield task, outcome
        finally:
            if running:  # stopped early (Ctrl-C): nothing left computing for nobody
                client.cancel([f for _, f in running.values()])

    def _outcome(self, task: Task, f) -> dict:
        from distributed import KilledWorker

        if f.status == "finished":
            try:
                return f.result()
            except Exception as err:  # noqa: BLE001 - the result could not come back: this pair's failure
                return failure(task, f"internal error: {type(err).__name__}: {err}", cache=False)
        if f.status == "error":
            err = f.exception()
            if isinstance(err, KilledWorker):
                return failure(task, died_reason("Dask: KilledWorker"), cache=False)
            return failure(task, f"internal error: {type(err).__name__}: {err}", cache=False)
        return failure(task, f"lost by the Dask cluster (future {f.status})", cache=False)
