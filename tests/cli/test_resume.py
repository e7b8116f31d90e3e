"""Checkpoint and resume from the command line (issue 15): a sweep killed by SIGKILL at any
moment resumes to the identical result; a checkpoint of another wing is refused."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest
from test_sweep_signals import _session, _wait  # tests/cli: the sweep's processes

pytestmark = pytest.mark.xdist_group("dask-clusters")   # see docs/testing.md

SWEEP = [sys.executable, "-m", "wingviz", "sweep", "builtup_fsw", "--rotate-plies", "0:180:6",
         "--json"]
POINTS = 31


def _run(args, timeout=300):
    return subprocess.run(args, capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def uninterrupted():
    run = _run(SWEEP + ["--workers", "1"])
    assert run.returncode == 0, run.stderr
    return run.stdout


def _lines(path) -> int:
    try:
        return path.read_bytes().count(b"\n")
    except FileNotFoundError:
        return -1


def _dask() -> list[str]:
    pytest.importorskip("distributed")
    return ["--dask-local", "2"]


@pytest.mark.parametrize("backend, kill_after", [
    (lambda: ["--workers", "1"], 0), (lambda: ["--workers", "2"], 8), (_dask, 5)],
    ids=["serial-as-the-file-appears", "2-workers-mid-study", "dask-local-mid-study"])
def test_a_sweep_killed_by_sigkill_resumes_to_the_identical_result(tmp_path, uninterrupted,
                                                                    backend, kill_after):
    path = tmp_path / "study.jsonl"
    proc = subprocess.Popen(SWEEP + backend() + ["--checkpoint", str(path)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    try:
        end = time.monotonic() + 120
        while _lines(path) < kill_after and proc.poll() is None and time.monotonic() < end:
            time.sleep(0.005)
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        proc.wait(timeout=30)
    assert proc.returncode == -signal.SIGKILL, "the sweep finished before it was killed"
    assert _wait(lambda: _session(proc.pid) == [], timeout=15), "a worker outlived the sweep"
    kept = max(_lines(path) - 1, 0)
    assert kept < POINTS
    resumed = _run(SWEEP + ["--workers", "1", "--resume", str(path)])
    assert resumed.returncode == 0, resumed.stderr
    assert resumed.stdout == uninterrupted
    if kept:
        assert f"wingviz: {kept} of {POINTS} points resumed from {path}" in resumed.stderr
    assert _lines(path) == 1 + POINTS


def test_a_checkpoint_of_another_wing_or_study_is_refused(tmp_path):
    path = tmp_path / "study.jsonl"
    first = _run([sys.executable, "-m", "wingviz", "sweep", "goland", "--sweep-angle", "0:10:10",
                  "--checkpoint", str(path)])
    assert first.returncode == 0, first.stderr
    before = path.read_text()
    for args, words in ((["builtup_fsw", "--sweep-angle", "0:10:10"], "another wing"),
                        (["goland", "--sweep-angle", "0:20:10"], "other study values")):
        run = _run([sys.executable, "-m", "wingviz", "sweep", *args, "--resume", str(path)])
        assert run.returncode == 2 and run.stdout == ""
        assert run.stderr.startswith(f"error: {path}: the checkpoint is of {words}")
        assert "Traceback" not in run.stderr
    again = _run([sys.executable, "-m", "wingviz", "sweep", "goland", "--sweep-angle", "0:10:10",
                  "--checkpoint", str(path)])
    assert again.returncode == 2 and "already holds a checkpoint; continue it with --resume" \
        in again.stderr
    assert path.read_text() == before
    both = _run([sys.executable, "-m", "wingviz", "sweep", "goland", "--sweep-angle", "0:10:10",
                 "--checkpoint", str(path), "--resume", str(path)])
    assert both.returncode == 2 and "give one of them" in both.stderr
