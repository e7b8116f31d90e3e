"""The default executor (issue 15): local workers started only when they pay. A study of a
few seconds stays in this process (a pool's start-up would make it slower); a long one hands
the chunks after its first ones to the pool. Results, their order and failures are the same
either way."""
from __future__ import annotations

import os

import pytest
from where_task import Where  # tests/: on the path (tests/conftest.py)

from solver.studies import executor as ex
from solver.studies.executor import Adaptive, Failed


def _run(executor, task, values):
    chunks = executor.chunks(values)
    seen: list[int] = []
    out = executor.map(task, chunks, lambda i, r: seen.append(i))
    assert sorted(seen) == list(range(len(chunks)))              # each chunk reported once
    return chunks, out


def test_the_pool_starts_only_when_the_rest_would_gain_more_than_its_start_up(monkeypatch):
    monkeypatch.setattr(ex, "_STARTED", set())          # as a process that has no fork server yet
    two = Adaptive(2)                      # 2 workers: a speed-up of 1.5, so 1/3 of the rest saved
    assert not two.pays(spent=1.0, done=1, left=2)           # 2 s left: saves 0.67 s < 0.7 s
    assert two.pays(spent=1.0, done=1, left=3)               # 3 s left: saves 1 s
    assert not two.pays(spent=10.0, done=1, left=1)          # one chunk left: nothing to share
    assert not Adaptive(1).pays(spent=10.0, done=1, left=9)
    assert Adaptive(8).pays(spent=0.1, done=1, left=9)       # 0.9 s left on 8 workers: 0.75 s saved
    monkeypatch.setattr(ex, "_STARTED", {os.getpid()})  # its fork server running: 0.05 s
    assert two.pays(spent=1.0, done=1, left=2) and not two.pays(spent=0.1, done=1, left=1)


def test_a_short_study_stays_in_this_process():
    values = [float(v) for v in range(40)]
    chunks, out = _run(Adaptive(2), Where(), values)
    assert len(chunks) > 2
    assert [r for c in out for r in c] == [(os.getpid(), v) for v in values]


def test_a_long_study_hands_the_rest_to_the_pool_with_the_same_results(monkeypatch):
    monkeypatch.setattr(ex, "POOL_START_S", 0.01)
    values = [float(v) for v in range(16)]
    chunks, out = _run(Adaptive(2), Where(seconds=0.05), values)
    assert [v for c in out for _, v in c] == values
    here = [c[0][0] == os.getpid() for c in out]
    # the first chunk here, and the next while the workers start; the rest on the workers
    n = here.index(False)
    assert n >= 1 and not any(here[n:])


def test_a_second_pool_counts_the_fork_server_already_running():
    ex.LocalProcesses(2).map(Where(), [[0.0], [1.0]], lambda i, r: None)
    assert ex.pool_start_cost() == ex.POOL_RESTART_S < ex.POOL_START_S


@pytest.mark.parametrize("bad", [0.0, 9.0])     # in the first chunk (here), in a later one (pool)
def test_a_failed_chunk_is_reported_for_itself_in_either_phase(monkeypatch, bad):
    monkeypatch.setattr(ex, "POOL_START_S", 0.01)
    values = [float(v) for v in range(16)]
    chunks, out = _run(Adaptive(2), Where(seconds=0.05, bad=bad), values)
    failed = [i for i, r in enumerate(out) if isinstance(r, Failed)]
    assert failed == [next(i for i, c in enumerate(chunks) if bad in c)]
    assert out[failed[0]] == Failed(f"ArithmeticError: cannot do {bad}")


@pytest.mark.parametrize("count", [0, 1, 7, 16, 17, 181])
def test_chunks_are_even_runs_of_the_values_in_order(count):
    """As few chunks as the most a chunk may hold allows, their sizes differing by one at
    most, so no worker is left with a stub to wait on at the end."""
    values = [float(v) for v in range(count)]
    for executor, most in ((ex.Serial(), ex.SERIAL_CHUNK),
                           (ex.LocalProcesses(2), -(-count // 16)), (Adaptive(2), -(-count // 16))):
        chunks = executor.chunks(values)
        sizes = [len(c) for c in chunks]
        assert [v for c in chunks for v in c] == values
        assert len(chunks) == (-(-count // most) if count else 0)
        assert not sizes or (max(sizes) <= most and max(sizes) - min(sizes) <= 1)
    assert [len(c) for c in ex.LocalProcesses(2).chunks(list(range(181)))] == [12] * 5 + [11] * 11
