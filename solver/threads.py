"""One BLAS thread per process: the solver's matrices are small (tens to hundreds of DOF),
so a threaded BLAS spends more time waking threads than computing (measured: 34 ms against
1 ms for one 64-DOF divergence solve), and studies run in parallel over processes instead."""
from __future__ import annotations

import contextlib
import os
import threading
from collections.abc import Iterator

from threadpoolctl import threadpool_limits

ONE_THREAD_ENVIRON = ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "OMP_NUM_THREADS")
"""What a BLAS reads as it loads to start with one thread (the variables Dask's nanny sets
for its workers too)."""


def limit_blas_threads() -> None:
    """Limit every BLAS loaded in this process to one thread (for the rest of its life)."""
    threadpool_limits(limits=1, user_api="blas")


_ENVIRON = threading.RLock()
"""Held while the environment is changed: two threads starting workers at once would
otherwise restore each other's change."""


@contextlib.contextmanager
def one_blas_thread_children() -> Iterator[None]:
    """Processes started meanwhile load their BLAS with one thread (:data:`ONE_THREAD_ENVIRON`
    set in the environment they inherit; this process's is restored after). Limited only
    after loading, an OpenBLAS has already started its threads, and in a fresh worker they
    spun on the other core through its first task (measured: 0.03–0.04 s of CPU each, two
    BLAS libraries, numpy's and scipy's: the first task took 0.20 s against 0.14 s)."""
    with _ENVIRON:
        before = {name: os.environ.get(name) for name in ONE_THREAD_ENVIRON}
        os.environ.update(dict.fromkeys(ONE_THREAD_ENVIRON, "1"))
        try:
            yield
        finally:
            for name, value in before.items():
                if value is None:
                    os.environ.pop(name, None)
                else:
                    os.environ[name] = value
