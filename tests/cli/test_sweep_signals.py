"""A sweep with worker processes leaves nothing behind (issue 11, D14): its workers end when
it is killed (SIGKILL included), SIGTERM stops the pool, Ctrl-C prints one line; the same
for the optimiser's populations."""
from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

pytestmark = [pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc"),
              pytest.mark.xdist_group("dask-clusters")]   # see docs/testing.md

SWEEP = [sys.executable, "-m", "wingviz", "sweep", "builtup_fsw", "--rotate-plies", "0:180:0.25",
         "--workers", "2", "--json"]
"""721 points: a sweep the tests stop long before it could end, however fast the machine."""


def _session(sid: int) -> list[int]:
    """Live (not zombie) processes of session ``sid``."""
    out = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rpartition(")")[2].split()
        except OSError:
            continue
        if len(fields) > 3 and int(fields[3]) == sid and fields[0] not in ("Z", "X"):
            out.append(int(stat.parent.name))
    return out


def _ignores_sigint(pid: int) -> bool:
    """Process ``pid`` ignores SIGINT (bit 2 of /proc/PID/status SigIgn); False once gone."""
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return False
    mask = next((line.split()[1] for line in status.splitlines() if line.startswith("SigIgn:")), "0")
    return bool(int(mask, 16) & (1 << (signal.SIGINT - 1)))


def _wait(predicate, timeout: float) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(0.1)
    return predicate()


@contextlib.contextmanager
def _own_session(args: list[str], stdout=subprocess.DEVNULL):
    """``args`` run in a session of its own (stderr piped, text), every process of it
    killed after."""
    proc = subprocess.Popen(args, stdout=stdout, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    try:
        yield proc
    finally:
        for pid in _session(proc.pid):
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGKILL)
        proc.wait(timeout=10)


def _workers_started(proc) -> bool:
    """The CLI, the fork server, the resource tracker and two workers are up, each past its
    initializer (which leaves Ctrl-C to the parent)."""
    others = [p for p in _session(proc.pid) if p != proc.pid]
    return len(others) >= 4 and all(_ignores_sigint(p) for p in others)


BACKENDS = [
    "2-workers",
    pytest.param("default", marks=pytest.mark.skipif((os.cpu_count() or 1) < 2,
                                                     reason="one CPU: the default starts no pool")),
]


def _args(backend: str) -> list[str]:
    """The sweep on ``--workers 2`` or on the default executor."""
    return SWEEP if backend == "2-workers" else [a for a in SWEEP if a not in ("--workers", "2")]


@pytest.fixture(params=BACKENDS)
def sweep(request):
    """A running sweep in its own session, once its workers have started
    (:func:`_workers_started`); killed after. On ``--workers 2``, or on the default executor
    (which starts its pool after its first chunk and runs chunks itself meanwhile). A stop
    while the workers start is :func:`test_ctrl_c_while_the_workers_start_prints_one_line`'s."""
    with _own_session(_args(request.param)) as proc:
        assert _wait(lambda: _workers_started(proc), timeout=60), _session(proc.pid)
        yield proc


def test_sigkill_of_the_sweep_ends_its_workers(sweep):
    os.kill(sweep.pid, signal.SIGKILL)
    sweep.wait(timeout=10)
    assert _wait(lambda: _session(sweep.pid) == [], timeout=10), _session(sweep.pid)


def test_sigterm_stops_the_pool(sweep):
    os.kill(sweep.pid, signal.SIGTERM)
    assert sweep.wait(timeout=20) == 143
    assert _wait(lambda: _session(sweep.pid) == [], timeout=10), _session(sweep.pid)
    lines = [line for line in sweep.stderr.read().splitlines() if line.strip()]
    assert lines == ["wingviz: sweep stopped (SIGTERM); nothing written"]


def test_ctrl_c_prints_one_line(sweep):
    os.killpg(sweep.pid, signal.SIGINT)          # as a terminal does: the whole group
    assert sweep.wait(timeout=20) == 130
    assert _wait(lambda: _session(sweep.pid) == [], timeout=10), _session(sweep.pid)
    lines = [line for line in sweep.stderr.read().splitlines() if line.strip()]
    assert lines == ["wingviz: sweep stopped (Ctrl-C); nothing written"]


@pytest.mark.parametrize("stop, code, name", [(signal.SIGINT, 130, "Ctrl-C"),
                                              (signal.SIGTERM, 143, "SIGTERM")])
def test_optimize_stopped_on_its_workers_prints_one_line_and_writes_nothing(tmp_path, stop,
                                                                            code, name):
    """The optimiser's populations on 2 workers, stopped once they have started (Ctrl-C
    to the group, as a terminal sends it; SIGTERM to the command): its one stop line, no
    optimised wing written, no process left."""
    out = tmp_path / "optimised.toml"
    with _own_session([sys.executable, "-m", "wingviz", "optimize", "builtup_fsw", "--vary",
                       "rotation", "--workers", "2", "--out", str(out)]) as proc:
        assert _wait(lambda: _workers_started(proc), timeout=60), _session(proc.pid)
        (os.killpg if stop == signal.SIGINT else os.kill)(proc.pid, stop)
        _, err = proc.communicate(timeout=60)
        assert proc.returncode == code, err[-2000:]
        assert _wait(lambda: _session(proc.pid) == [], timeout=10), _session(proc.pid)
        assert [line for line in err.splitlines() if line.strip()] == [
            f"wingviz: optimize stopped ({name}); nothing written"]
        assert not out.exists()


@pytest.mark.parametrize("backend", BACKENDS)
def test_ctrl_c_while_the_workers_start_prints_one_line(backend):
    """A Ctrl-C the moment the pool's fork server is born (its imports and the workers'
    start still to come, the first chunks' submission held until they have started): the
    stop line alone, no traceback of a fork server or worker cut half started, nothing
    left."""
    with _own_session(_args(backend)) as proc:
        # the CLI, the resource tracker, the fork server
        assert _wait(lambda: len(_session(proc.pid)) >= 3, timeout=60), _session(proc.pid)
        os.killpg(proc.pid, signal.SIGINT)
        _, err = proc.communicate(timeout=60)
        assert proc.returncode == 130, err[-2000:]
        assert _wait(lambda: _session(proc.pid) == [], timeout=10), _session(proc.pid)
        assert [line for line in err.splitlines() if line.strip()] == [
            "wingviz: sweep stopped (Ctrl-C); nothing written"]


@pytest.mark.parametrize("when", ["running", "starting"])
def test_ctrl_c_stops_a_sweep_on_a_dask_local_cluster_and_ends_its_workers(when):
    """Issue 15: the workers never see the terminal's SIGINT (forked from a forkserver that
    blocks it); the sweep's process holds it while the cluster starts, then cancels its
    tasks and closes the cluster, printing only the stop line (and the dashboard line, once
    started)."""
    pytest.importorskip("distributed")
    args = [a if a != "--workers" else "--dask-local" for a in SWEEP]
    with _own_session(args, stdout=subprocess.PIPE) as proc:
        if when == "running":     # the cluster's line: it has started, the tasks are going
            first = []
            reader = threading.Thread(target=lambda: first.append(proc.stderr.readline()),
                                      daemon=True)
            reader.start()
            reader.join(timeout=120)
            assert first and first[0].startswith("Dask scheduler tcp://127.0.0.1:"), first
            time.sleep(1.0)
        else:                     # the CLI, the resource tracker, the forkserver: workers coming
            assert _wait(lambda: len(_session(proc.pid)) >= 3, timeout=60), _session(proc.pid)
        os.killpg(proc.pid, signal.SIGINT)
        # read while it runs: a lost Ctrl-C lets the sweep finish, and its JSON would fill an
        # unread pipe and hang; 90 s is an upper bound (a loaded machine is slow)
        out, err = proc.communicate(timeout=90)
        assert proc.returncode == 130, err[-2000:]
        assert _wait(lambda: _session(proc.pid) == [], timeout=15), _session(proc.pid)
        lines = [line for line in err.splitlines()
                 if line.strip() and not line.startswith("Dask scheduler tcp://127.0.0.1:")]
        assert lines == ["wingviz: sweep stopped (Ctrl-C); nothing written"]
        assert out == ""
