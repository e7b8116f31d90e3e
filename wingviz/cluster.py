"""Studies on a Dask cluster (the optional ``dask`` extra: ``pip install "wingviz[dask]"``):
an executor with the protocol of :mod:`solver.studies.executor`, for a running cluster
(:func:`connect`) or one started here (:func:`start_local`).

The study's task (the wing and the study) is scattered to every worker once; the chunks of
values are the tasks, each retried by Dask (``RETRIES``) when it fails or its worker is
lost; results come back as they complete. Stopping (Ctrl-C, SIGTERM, an error) cancels
every task not yet finished: queued tasks never start, a running chunk finishes on its
worker (Dask cannot interrupt a running task) and its result is dropped; a cluster started
here is closed, its workers ended.
"""
from __future__ import annotations

import contextlib
import logging
import math
import signal
import threading
import weakref
from collections.abc import Iterator, Sequence
from typing import Any

import distributed

from solver.studies.executor import Failed, runs, start_fork_server_deaf_to_ctrl_c, stops_held

RETRIES = 2
"""How many times Dask reruns a chunk that raised or whose worker was lost."""

TASKS_PER_WORKER = 4
"""Chunks per worker thread: enough for balance and a streaming progress bar."""

MAX_CHUNK = 64
"""The most values in one chunk (a lost or failed chunk costs at most this much work)."""

CONNECT_TIMEOUT = 10.0
"""Seconds to reach a scheduler."""

WORKER_TIMEOUT = 60.0
"""Seconds to wait for a scheduler's first worker."""


class ClusterError(RuntimeError):
    """The cluster cannot be used (the scheduler is unreachable, no workers, workers without
    wingviz): one line saying why."""


_copies = threading.local()


def _run_chunk(task, chunk: Sequence[float]) -> Any:
    """``task(chunk)`` on a worker: each worker thread keeps its own copy of the scattered
    task (its caches are not shared between threads), made the first time it runs one."""
    import copy

    mine = getattr(_copies, "tasks", None)
    if mine is None:
        mine = _copies.tasks = weakref.WeakKeyDictionary()
    if task not in mine:
        mine[task] = copy.copy(task)
    return mine[task](chunk)


def dask_setup(worker) -> None:
    """Each worker of a cluster started here (this module is its ``preload``): one BLAS
    thread; Ctrl-C left to the study's process, which cancels and closes the cluster (a
    terminal sends SIGINT to the whole process group); and no error logs on the terminal
    they share with it (a heartbeat cut as the cluster closes, say): the study reports each
    failed point itself, and Dask retries what a lost connection or worker cost. The
    aerodynamic models are imported now, not in the first task."""
    from solver import aero
    from solver.threads import limit_blas_threads

    limit_blas_threads()
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    aero.model_names()
    logging.disable(logging.ERROR)


def _wingviz_version() -> str:
    """The installed wingviz version ("unknown" where it is importable but not installed);
    ImportError where the solver cannot be imported (on a worker without wingviz)."""
    from importlib.metadata import PackageNotFoundError, version

    import solver.studies.study  # noqa: F401

    try:
        return version("wingviz")
    except PackageNotFoundError:
        return "unknown"


class DaskExecutor:
    """The executor of a Dask ``client``: chunks of up to MAX_CHUNK values, about
    TASKS_PER_WORKER per worker thread."""

    def __init__(self, client: distributed.Client, retries: int = RETRIES):
        self.client, self.retries = client, retries

    @property
    def threads(self) -> int:
        """Worker threads of the cluster now (at least 1)."""
        return max(1, sum(self.client.nthreads().values()))

    def chunks(self, values: Sequence[float]) -> list[list[float]]:
        per_task = math.ceil(len(values) / (TASKS_PER_WORKER * self.threads))
        return runs(values, min(MAX_CHUNK, per_task))

    def map(self, task, chunks, finished):
        if not chunks:
            return []
        client = self.client
        [shared] = client.scatter([task], broadcast=True, hash=False)
        futures = [client.submit(_run_chunk, shared, c, retries=self.retries, pure=False)
                   for c in chunks]
        index = {f.key: i for i, f in enumerate(futures)}
        results: list[Any] = [None] * len(chunks)
        try:
            for fut in distributed.as_completed(futures, loop=client.loop):
                i = index[fut.key]
                if fut.status == "finished":
                    results[i] = fut.result()
                else:
                    err = fut.exception() if fut.status == "error" else None
                    results[i] = (Failed.of(err) if isinstance(err, BaseException)
                                  else Failed(f"the task was {fut.status}"))
                finished(i, results[i])
        except BaseException:       # Ctrl-C, SIGTERM, an error: nothing left queued
            with contextlib.suppress(Exception):
                client.cancel(futures + [shared], force=True)
            raise
        client.cancel([shared])
        return results


def describe(client: distributed.Client) -> str:
    """One line: the scheduler, its workers and the dashboard URL."""
    workers = client.nthreads()
    link = client.dashboard_link if _has_dashboard(client) else "none (install bokeh)"
    threads = sum(workers.values())
    return (f"Dask scheduler {client.scheduler.address}: {len(workers)} worker"
            f"{'s' if len(workers) != 1 else ''}, {threads} thread{'s' if threads != 1 else ''}; "
            f"dashboard {link}")


def _has_dashboard(client: distributed.Client) -> bool:
    try:
        return bool(client.scheduler_info().get("services", {}).get("dashboard"))
    except Exception:
        return False


def _check_workers(client: distributed.Client) -> None:
    """Every worker imports wingviz, the version this process runs (ClusterError if not)."""
    try:
        versions = client.run(_wingviz_version)
    except ImportError as err:
        raise ClusterError(f"a worker cannot import wingviz ({err}); install wingviz (with the "
                           "same version) where the workers run") from None
    mine = _wingviz_version()
    other = sorted({v for v in versions.values() if v != mine})
    if other:
        raise ClusterError(f"workers run wingviz {', '.join(other)}, this is {mine}: install "
                           "the same version everywhere")


@contextlib.contextmanager
def connect(address: str) -> Iterator[DaskExecutor]:
    """An executor on the running cluster whose scheduler is at ``address``
    (``tcp://HOST:PORT``); its first worker awaited WORKER_TIMEOUT s. ClusterError if it
    cannot be used. A Ctrl-C or SIGTERM while connecting (at most CONNECT_TIMEOUT s) is held
    until the attempt ends (:func:`stops_held`)."""
    client = None
    try:
        with stops_held():
            try:
                client = distributed.Client(address, timeout=CONNECT_TIMEOUT,
                                            set_as_default=False)
            except (OSError, TimeoutError, ValueError) as err:
                raise ClusterError(f"cannot reach the Dask scheduler at {address}: "
                                   f"{' '.join(str(err).split()) or type(err).__name__}"
                                   ) from None
        try:
            client.wait_for_workers(1, timeout=WORKER_TIMEOUT)
        except TimeoutError:
            raise ClusterError(f"the Dask scheduler at {address} has no workers (waited "
                               f"{WORKER_TIMEOUT:g} s)") from None
        _check_workers(client)
        yield DaskExecutor(client)
    finally:
        if client is not None:
            with contextlib.suppress(Exception):
                client.close()


@contextlib.contextmanager
def start_local(workers: int, dashboard: str = "127.0.0.1:8787") -> Iterator[DaskExecutor]:
    """An executor on a ``distributed.LocalCluster`` started here: ``workers`` processes of
    one thread, the dashboard at ``dashboard`` (another free port if it is taken), all on
    this machine's loopback. Closed (its workers ended) when the block ends, however.

    A Ctrl-C or SIGTERM while the cluster starts or closes is held until that step ends
    (:func:`stops_held`), then acted on: interrupted half-way, Dask's start-up leaves a
    cluster nothing closes, and the process may hang at exit."""
    if workers < 1:
        raise ValueError(f"workers must be at least 1, got {workers}")
    import dask

    with dask.config.set({"distributed.worker.multiprocessing-method": "forkserver"}):
        cluster = client = None
        try:
            with stops_held():
                _forkserver_deaf_to_ctrl_c()
                with warnings_quiet():
                    cluster = distributed.LocalCluster(
                        n_workers=workers, threads_per_worker=1, processes=True,
                        host="127.0.0.1", dashboard_address=dashboard,
                        silence_logs=logging.ERROR, preload=[__name__])
                client = distributed.Client(cluster, set_as_default=False)
            yield DaskExecutor(client)
        finally:
            with stops_held():
                for part in (client, cluster):
                    if part is not None:
                        with contextlib.suppress(Exception):
                            part.close()


def _forkserver_deaf_to_ctrl_c() -> None:
    """Start the forkserver the workers are forked from, with Dask's preload, SIGINT blocked
    (:func:`~solver.studies.executor.start_fork_server_deaf_to_ctrl_c`; the forkserver also
    ignores SIGINT, and so do the workers, :func:`dask_setup`): restarted workers included,
    none sees the terminal's Ctrl-C, even while it starts. A Ctrl-C meanwhile is noted
    (:func:`stops_held`), not lost."""
    from distributed.utils import get_mp_context

    get_mp_context()                       # Dask's preload of the forkserver, set first
    start_fork_server_deaf_to_ctrl_c()


@contextlib.contextmanager
def warnings_quiet():
    """Dask's start-up warnings (a dashboard port taken: another is used) silenced."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        yield
