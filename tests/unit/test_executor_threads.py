"""Local workers start with one BLAS thread (issue 15): an OpenBLAS loaded with more starts
its own threads, which spin on the other core through a fresh worker's first task however
it is limited after; a worker runs only the threads Python started (its task and the
watchdog on the parent), whichever way it is started."""
from __future__ import annotations

import multiprocessing
import os

import pytest
from where_task import native_threads  # tests/: on the path (tests/conftest.py)

from solver.studies import executor as ex
from solver.threads import ONE_THREAD_ENVIRON, one_blas_thread_children

pytestmark = pytest.mark.skipif(not os.path.isdir("/proc/self/task"), reason="needs /proc")


@pytest.mark.parametrize("method", ["forkserver", "spawn"])
def test_a_worker_runs_no_thread_python_did_not_start(monkeypatch, method):
    if method not in multiprocessing.get_all_start_methods():
        pytest.skip(f"no {method} here")
    if method == "spawn":
        monkeypatch.setattr(ex, "_context", lambda: multiprocessing.get_context("spawn"))
    for name in ONE_THREAD_ENVIRON:
        monkeypatch.setenv(name, "4")                 # what a user's shell may have set
    pool = ex.LocalProcesses(2)
    out = pool.map(native_threads, pool.chunks([0.0, 1.0, 2.0, 3.0]), lambda i, r: None)
    assert [n for chunk in out for n in chunk] == [(2, 0)] * 4   # the task's and the watchdog
    assert all(os.environ[name] == "4" for name in ONE_THREAD_ENVIRON)   # ours is restored


def test_the_environment_is_restored_after_the_children_start(monkeypatch):
    monkeypatch.setenv(ONE_THREAD_ENVIRON[0], "3")
    for name in ONE_THREAD_ENVIRON[1:]:
        monkeypatch.delenv(name, raising=False)
    with one_blas_thread_children():
        assert all(os.environ[name] == "1" for name in ONE_THREAD_ENVIRON)
    assert os.environ[ONE_THREAD_ENVIRON[0]] == "3"
    assert not any(name in os.environ for name in ONE_THREAD_ENVIRON[1:])


def test_two_threads_starting_workers_at_once_restore_the_environment(monkeypatch):
    """The second waits for the first: had it entered while the first was inside, it would
    restore the first's "1" after the first had restored the user's environment."""
    import threading
    import time

    for name in ONE_THREAD_ENVIRON:
        monkeypatch.delenv(name, raising=False)
    inside, second = threading.Event(), threading.Event()

    def first():
        with one_blas_thread_children():
            inside.set()
            second.wait()
            time.sleep(0.1)                     # leaves while the second would be inside

    t = threading.Thread(target=first)
    t.start()
    inside.wait()
    second.set()
    with one_blas_thread_children():
        assert os.environ[ONE_THREAD_ENVIRON[0]] == "1"
        time.sleep(0.3)
    t.join()
    assert not any(name in os.environ for name in ONE_THREAD_ENVIRON)
