"""Where a study's tasks run: in this process, or in local worker processes (a Dask cluster:
:mod:`wingviz.cluster`, behind the same protocol).

An executor splits a study's values into chunks of consecutive values (:meth:`chunks`) and
runs a task on each (:meth:`map`), returning the results in chunk order and calling
``finished(i, result)`` as chunk ``i`` completes. A chunk whose task raised (or whose worker
was lost) gives a :class:`Failed` in place of its result: the other chunks go on.
:func:`run_tasks` retries the values of failed chunks one by one and returns one result (or
:class:`Failed`) per value.
"""
from __future__ import annotations

import contextlib
import itertools
import math
import multiprocessing
import os
import signal
import threading
import time
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass
from typing import Any, Protocol

from solver import aero
from solver.threads import limit_blas_threads, one_blas_thread_children

PARENT_POLL = 0.5
"""How often [s] a worker checks that the process that started it still runs."""


RETRIES = 1
"""How many times :func:`run_tasks` retries the values of a failed chunk (one value a task)."""


@dataclass(frozen=True)
class Failed:
    """A chunk (or value) whose task failed: what went wrong, as one line."""

    error: str

    @classmethod
    def of(cls, err: BaseException) -> Failed:
        text = " ".join(str(err).split())
        return cls(f"{type(err).__name__}: {text}" if text else type(err).__name__)


Finished = Callable[[int, Any], None]
"""Called with (chunk index, its result or :class:`Failed`) as a chunk completes."""


class Executor(Protocol):
    def chunks(self, values: Sequence[float]) -> list[list[float]]:
        """The values split into the units of work: runs of consecutive values, in order."""
        ...

    def map(self, task: Callable[[Sequence[float]], Any], chunks: list[list[float]],
            finished: Finished) -> list[Any]:
        """``task(chunk)`` of every chunk (a :class:`Failed` where it failed), in order;
        ``finished(i, result)`` as chunk i completes."""
        ...


def runs(values: Sequence[float], most: int) -> list[list[float]]:
    """``values`` in as few runs of consecutive values as hold at most ``most`` each, their
    sizes differing by one at most: 181 values at most 12 are 5 runs of 12 and 11 of 11,
    not 15 of 12 and one of 1 (a worker that draws that one idles while the other finishes
    a whole run, 0.08 s of the rotation study's 1 s on 2 workers, measured)."""
    count = math.ceil(len(values) / max(1, most))
    sizes = [len(values) // count + (i < len(values) % count) for i in range(count)]
    return [list(values[end - size:end]) for size, end in zip(sizes, itertools.accumulate(sizes))]


SERIAL_CHUNK = 16
"""The most values per chunk in this process: each chunk is analysed as one batch (the
designs' flutter problems solved together), progress after each."""


class Serial:
    """Every chunk in this process: even runs of at most :data:`SERIAL_CHUNK` consecutive
    values (:func:`runs`)."""

    def chunks(self, values: Sequence[float]) -> list[list[float]]:
        return runs(values, SERIAL_CHUNK)

    def map(self, task, chunks, finished):
        out = []
        for i, c in enumerate(chunks):
            out.append(_here(task, c))
            finished(i, out[-1])
        return out


def _here(task, chunk):
    """``task(chunk)`` in this process, or its :class:`Failed` (Ctrl-C passes through)."""
    try:
        return task(chunk)
    except Exception as err:              # reported for its values
        return Failed.of(err)


def _context():
    """A fresh-interpreter start method (forkserver where there is one); the server preloads
    the study module and the aerodynamic models once (imported in each worker's first task, they
    took it 0.04–0.05 s, measured)."""
    if "forkserver" in multiprocessing.get_all_start_methods():
        ctx = multiprocessing.get_context("forkserver")
        ctx.set_forkserver_preload(["solver.studies.study", *aero.model_modules()])
        return ctx
    return multiprocessing.get_context("spawn")


def start_fork_server_deaf_to_ctrl_c() -> None:
    """Start this process's fork server (unless it runs already; with the preload set
    before) with SIGINT blocked: it and the workers it forks inherit the block, so a Ctrl-C
    at the terminal (sent to the whole process group) never stops one half started, with a
    traceback of its imports, and reaches only this process. Blocked, not ignored, and in
    this thread only: a Ctrl-C meanwhile is this process's as ever, not lost. The resource
    tracker is started first: starting, it unblocks SIGINT in the thread that starts it.
    The server loads its BLAS with one thread (:func:`one_blas_thread_children`), and so
    do the workers it forks (Dask's too: they take their environment from it, not from
    their nanny)."""
    from multiprocessing import forkserver, resource_tracker

    resource_tracker.ensure_running()
    before = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        with one_blas_thread_children():
            forkserver.ensure_running()
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, before)


def _start_time(pid: int) -> str | None:
    """The start time of process ``pid`` (clock ticks since boot, /proc/PID/stat field 22),
    "Z" for a zombie, None where /proc cannot tell."""
    try:
        with open(f"/proc/{pid}/stat", encoding="ascii", errors="replace") as f:
            fields = f.read().rpartition(")")[2].split()
    except OSError:
        return None
    return "Z" if fields and fields[0] in ("Z", "X") else (fields[19] if len(fields) > 19 else None)


def _alive(pid: int, started: str | None) -> bool:
    """Process ``pid`` still runs and is the one that started at ``started``."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass
    now = _start_time(pid)
    return now != "Z" and (started is None or now is None or now == started)


def _watch_parent(pid: int, started: str | None) -> None:
    """End this worker at once when process ``pid`` is gone (killed, even by SIGKILL, which
    gives it no chance to stop its pool)."""
    while _alive(pid, started):
        time.sleep(PARENT_POLL)
    os._exit(1)


def _worker_start(parent: int, started: str | None) -> None:
    """Each worker: one BLAS thread, Ctrl-C left to the parent (which stops the pool), a
    watchdog on the parent, and the aerodynamic models imported (by the fork server's preload
    where there is one, else here) before the first task."""
    limit_blas_threads()
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    aero.model_names()
    threading.Thread(target=_watch_parent, args=(parent, started), daemon=True,
                     name="wingviz-parent-watch").start()


class LocalProcesses:
    """``workers`` local processes, each with one BLAS thread; several chunks per worker
    for balance and progress. Workers end when this process ends, however it ends: an
    error, Ctrl-C or SIGTERM (see :func:`stopping_on_sigterm`) stop the pool and its
    workers at once; a SIGKILL is noticed by each worker's watchdog within PARENT_POLL s."""

    def __init__(self, workers: int):
        if workers < 1:
            raise ValueError(f"workers must be at least 1, got {workers}")
        self.workers = workers

    def chunks(self, values: Sequence[float]) -> list[list[float]]:
        return runs(values, math.ceil(len(values) / (8 * self.workers)))

    def map(self, task, chunks, finished):
        results: list[Any | None] = [None] * len(chunks)
        workers = min(self.workers, max(len(chunks), 1))
        me = os.getpid()
        context = _context()
        if context.get_start_method() == "forkserver":
            start_fork_server_deaf_to_ctrl_c()
            _STARTED.add(me)              # its fork server runs from now on
        with ProcessPoolExecutor(max_workers=workers, mp_context=context,
                                 initializer=_worker_start, initargs=(me, _start_time(me))) as pool:
            try:
                # the submissions start the workers (spawned ones with one BLAS thread,
                # forked ones have the fork server's): never cut half-way
                with stops_held(), one_blas_thread_children():
                    pending = {pool.submit(task, c): i for i, c in enumerate(chunks)}
                while pending:
                    done, _ = wait(pending, return_when=FIRST_COMPLETED)
                    for fut in done:
                        i = pending.pop(fut)
                        err = fut.exception()   # a lost worker breaks the pool: every chunk left fails
                        results[i] = fut.result() if err is None else Failed.of(err)
                        finished(i, results[i])
            except BaseException:      # an error, Ctrl-C or SIGTERM: no waiting for chunks
                _stop(pool)
                raise
        return results


_STARTED: set[int] = set()
"""The processes (ids: a fork inherits the set, not the server) that have started a fork
server for their pools."""


def pool_start_cost() -> float:
    """What a pool started now costs this process before its first chunk [s]."""
    return POOL_RESTART_S if os.getpid() in _STARTED else POOL_START_S


def _stop(pool: ProcessPoolExecutor) -> None:
    """Drop the queued chunks and end the running workers now (not after their chunks). In
    that order: workers ended first break the pool, whose clean-up then closes its queue
    under its feeder thread, which prints the error."""
    processes = list(getattr(pool, "_processes", {}).values())   # no public handle to them
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        with contextlib.suppress(OSError, ValueError):
            process.terminate()
    for process in processes:
        with contextlib.suppress(OSError, ValueError, AssertionError):
            process.join(timeout=5.0)


_STOPS = (signal.SIGINT, signal.SIGTERM)


@contextlib.contextmanager
def stops_held():
    """Ctrl-C and SIGTERM noted, not acted on, within the block (a step that must not be cut
    half-way: starting workers); the first one noted is acted on as it ends (its handler,
    restored, raises KeyboardInterrupt or :class:`Terminated` there). Python runs signal
    handlers in the main thread only, whichever thread the signal reached, so this holds
    them wherever they land (a BLAS thread, say); in another thread it does nothing. A
    handler installed outside Python is left alone."""
    held = [s for s in _STOPS if signal.getsignal(s) is not None]
    if threading.current_thread() is not threading.main_thread() or not held:
        yield
        return
    noted: list[int] = []
    previous = {s: signal.signal(s, lambda signum, frame: noted.append(signum)) for s in held}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
        if noted:
            signal.raise_signal(noted[0])


class Terminated(BaseException):
    """Raised in the main thread by SIGTERM inside :func:`stopping_on_sigterm`."""


@contextlib.contextmanager
def stopping_on_sigterm():
    """Within the block SIGTERM raises :class:`Terminated` (so a running pool stops its
    workers); the previous handler afterwards. Main thread only."""
    def handler(signum, frame):
        raise Terminated()
    previous = signal.signal(signal.SIGTERM, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def run_tasks(executor: Executor, task: Callable[[Sequence[float]], list], values: Sequence[float],
              done: Callable[[list[int], list], None] | None = None, retries: int = RETRIES
              ) -> list:
    """``task`` over ``values`` on ``executor``: one result per value (``task`` returns one
    per value of its chunk), in order. The values of a failed chunk are tried again one by
    one, up to ``retries`` times; a value that still fails gives its :class:`Failed`.
    ``done(indices, results)`` is called as values are final (a completed chunk, a last
    failure)."""
    results: list = [None] * len(values)
    pending = list(range(len(values)))
    for attempt in range(retries + 1):
        if not pending:
            break
        pending = _attempt(executor, task, values, pending, attempt, attempt == retries,
                           results, done)
    return results


def _attempt(executor: Executor, task, values: Sequence[float], pending: list[int], attempt: int,
             last: bool, results: list, done) -> list[int]:
    """One pass of :func:`run_tasks` over the ``pending`` values (chunked by the executor
    on the first attempt, one value a chunk after); the indices that failed, unless
    ``last`` (then their :class:`Failed` is final)."""
    subset = [values[i] for i in pending]
    chunks = executor.chunks(subset) if attempt == 0 else [[v] for v in subset]
    positions, start = [], 0
    for c in chunks:
        positions.append(pending[start:start + len(c)])
        start += len(c)
    if start != len(pending):
        raise RuntimeError(f"the executor's chunks hold {start} values, not {len(pending)}")
    failed: list[int] = []

    def finished(k: int, result) -> None:
        where = positions[k]
        if isinstance(result, Failed) and not last:
            failed.extend(where)
            return
        final = [result] * len(where) if isinstance(result, Failed) else list(result)
        for i, r in zip(where, final):
            results[i] = r
        if done:
            done(where, final)

    executor.map(task, chunks, finished)
    return sorted(failed)


def local(workers: int) -> Executor:
    """The executor for ``workers`` local processes (1: this process)."""
    return Serial() if workers == 1 else LocalProcesses(workers)


POOL_START_S = 0.7
"""What starting local worker processes costs before their first chunk [s]: a fresh
interpreter for the fork server importing the solver, then the workers (0.68-0.77 s measured
on this project's 2-core machine, ``benchmarks/bench_backends.py``)."""
POOL_RESTART_S = 0.05
"""The same once this process has started a pool: its fork server runs on, and workers fork
from it (0.04-0.05 s measured, ``benchmarks/bench_sweep.py``)."""
POOL_EFFICIENCY = 0.75
"""The speed-up of w local workers over this process, per worker (1.41-1.59 measured on 2)."""


class Adaptive:
    """Up to ``workers`` local processes, started only when they pay: the chunks (as
    :class:`LocalProcesses` makes them) run in this process, in order, until the time they
    took projects the rest to take long enough that the workers' speed-up
    (:data:`POOL_EFFICIENCY` each) saves more than their start-up (:func:`pool_start_cost`:
    a fork server to start, or one already running);
    then the rest go to the workers. A study of a few seconds never waits for a pool it does
    not need; a long one starts its pool after its first chunk. The results are the same
    either way (each chunk's are its own)."""

    def __init__(self, workers: int):
        self.pool = LocalProcesses(workers)

    def chunks(self, values: Sequence[float]) -> list[list[float]]:
        return self.pool.chunks(values)

    def pays(self, spent: float, done: int, left: int) -> bool:
        """Whether ``left`` more chunks, at the ``spent`` seconds the first ``done`` took, run
        faster on the pool, its start-up included."""
        workers = self.pool.workers
        if workers < 2 or left < 2:
            return False
        rest = spent / done * left
        return rest * (1.0 - 1.0 / (POOL_EFFICIENCY * workers)) > pool_start_cost()

    def map(self, task, chunks, finished):
        out: list[Any] = []
        start = time.perf_counter()
        while len(out) < len(chunks):
            if out and self.pays(time.perf_counter() - start, len(out), len(chunks) - len(out)):
                return out + self._on_pool(task, chunks, len(out), finished)
            out.append(_here(task, chunks[len(out)]))
            finished(len(out) - 1, out[-1])
        return out

    def _on_pool(self, task, chunks, done: int, finished):
        """The chunks after the first ``done``, on the workers (indices as in ``chunks``).
        This process does not compute while they start: on a machine whose every core gets a
        worker, a chunk here then slows the workers' start and its own by 2-3x (measured)."""
        return self.pool.map(task, chunks[done:], lambda i, r: finished(done + i, r))


def default_executor() -> Executor:
    """Every CPU, started only when it pays (:class:`Adaptive`): what a study runs on unless
    told otherwise."""
    workers = os.cpu_count() or 1
    return Serial() if workers == 1 else Adaptive(workers)
