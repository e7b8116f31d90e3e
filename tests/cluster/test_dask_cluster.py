"""Studies on a real ``distributed.LocalCluster`` of 2 worker processes (issue 15): results
identical to the local backend, also when a worker is killed mid-study; a failing point
reported alone; a stop cancels every task; the CLI on a running scheduler and on a cluster
it starts. One cluster serves the module.

Each study kind is one entry of ``CASES`` (name -> the study's JSON on an executor): sweeps,
damage levels, the optimiser's populations, the tolerance map and the Monte Carlo."""
from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time

import pytest

pytest.importorskip("distributed")

import cloudpickle  # noqa: E402  (a dependency of distributed)
import failing_study  # noqa: E402  (tests/: on the path, tests/conftest.py)
from where_task import native_threads  # noqa: E402

from solver import DamageLevel, DamageSite, PlyRotation, load_wing, run_study, study_json  # noqa: E402
from solver.studies.executor import LocalProcesses  # noqa: E402
from wingviz import cluster  # noqa: E402
from wingviz.cli.common import SCHEDULER_ENV  # noqa: E402
from wingviz.samples import default_wing_path  # noqa: E402

pytestmark = pytest.mark.xdist_group("dask-clusters")   # see docs/testing.md

ROTATIONS = [math.radians(v) for v in range(0, 181, 12)]            # 16 points
FRACTIONS = [round(0.1 * i, 12) for i in range(10)]
DAMAGE = DamageLevel(DamageSite((1, 2), "top", (1, 2)))


def _rotation_sweep(wing, executor):
    return study_json(run_study(wing, PlyRotation(), ROTATIONS, executor=executor))


def _damage_level(wing, executor):
    return study_json(run_study(wing, DAMAGE, FRACTIONS, executor=executor))


def _optimiser_populations(wing, executor):
    """The optimiser's scan and gradient runs (a one-variable plate: quick) on ``executor``."""
    from solver.design import DesignSpace, Problem, cover_groups, optimize, ply_variables
    from wingviz.samples import find_sample

    plate = load_wing(find_sample("plate_pm45_n1"))
    space = DesignSpace(plate, ply_variables(plate, "angle", cover_groups(plate, "segment"),
                                             balanced=True))
    r = optimize(Problem(space, "divergence-speed"), scan_step=math.radians(15.0), starts=2,
                 max_iterations=5, executor=executor)
    return {"scan": [p.objective_m_s for p in r.line], "best": r.best.x.tolist(),
            "runs": [run.last.objective_m_s for run in r.runs], "notes": r.notes}


def _tolerance_map(wing, executor):
    """The damage-tolerance map of two elements' covers (16 sites)."""
    from solver.io.results import tolerance_json
    from solver.studies.tolerance import tolerance_map

    return tolerance_json(tolerance_map(wing, ("top", "bottom"), (3, 7), executor=executor))


def _monte_carlo(wing, executor):
    """16 samples of 2° ply misalignment and 5 % thickness scatter."""
    from solver.io.results import robust_json
    from solver.studies.robust import PlyScatter, robustness

    return robust_json(robustness(wing, PlyScatter(math.radians(2.0), 0.05, seed=3), 16,
                                  executor=executor), below=(150.0,))


CASES = {"rotation sweep": _rotation_sweep, "damage level": _damage_level,
         "optimiser populations": _optimiser_populations, "tolerance map": _tolerance_map,
         "Monte Carlo": _monte_carlo}
"""Each study kind: its JSON, run on the executor given."""


@pytest.fixture(scope="module")
def wing():
    return load_wing(default_wing_path())


@pytest.fixture(scope="module")
def dask():
    """The DaskExecutor of a LocalCluster of 2 one-thread workers (dashboard on any port)."""
    with cluster.start_local(2, dashboard="127.0.0.1:0") as executor:
        yield executor


@pytest.fixture(scope="module")
def local_results(wing):
    """Every case on the local backend (2 worker processes)."""
    return {name: case(wing, LocalProcesses(2)) for name, case in CASES.items()}


def _two_workers(client):
    client.wait_for_workers(2, timeout=60)


@pytest.mark.parametrize("name", list(CASES))
def test_results_on_the_cluster_are_identical_to_the_local_backend(dask, wing, local_results, name):
    assert CASES[name](wing, dask) == local_results[name]


def test_the_chunks_are_several_per_worker_the_task_scattered_once_results_streamed(dask, wing):
    chunks = dask.chunks(ROTATIONS)
    assert [v for c in chunks for v in c] == ROTATIONS
    assert len(chunks) == math.ceil(len(ROTATIONS) / math.ceil(len(ROTATIONS) / 8))
    events = []
    original = dask.client.scatter

    def scatter(data, **kw):
        events.append(kw)
        return original(data, **kw)

    dask.client.scatter = scatter
    seen = []
    try:
        run_study(wing, PlyRotation(), ROTATIONS, executor=dask,
                  progress=lambda done, total: seen.append(done))
    finally:
        del dask.client.scatter
    assert events == [{"broadcast": True, "hash": False}]       # one scatter, to every worker
    assert len(seen) == len(chunks) and seen == sorted(seen)    # streamed: one step a chunk
    assert seen[-1] == len(ROTATIONS)


@pytest.mark.skipif(not os.path.isdir("/proc/self/task"), reason="needs /proc")
def test_the_workers_run_no_blas_thread_of_their_own(dask):
    """Forked from our fork server, they load their BLAS with one thread (see
    tests/unit/test_executor_threads.py): none of a worker's threads is one Python did
    not start."""
    _two_workers(dask.client)
    seen = dask.client.run(native_threads, [0.0])
    assert len(seen) == 2 and all(out[0][1] == 0 for out in seen.values())


def test_a_worker_killed_mid_study_still_gives_the_full_identical_result(dask, wing, local_results):
    _two_workers(dask.client)
    pids = list(dask.client.run(os.getpid).values())
    killed = []

    def progress(done, total):
        if not killed:
            os.kill(pids[0], signal.SIGKILL)       # a worker lost while it holds chunks
            killed.append(done)

    result = run_study(wing, PlyRotation(), ROTATIONS, executor=dask, progress=progress)
    assert killed and killed[0] < len(ROTATIONS)
    assert study_json(result) == local_results["rotation sweep"]
    _two_workers(dask.client)                     # the nanny restarts it
    assert pids[0] not in dask.client.run(os.getpid).values()


def test_a_failing_point_is_retried_then_reported_alone(dask, wing, local_results):
    cloudpickle.register_pickle_by_value(failing_study)   # workers cannot import tests
    try:
        result = run_study(wing, failing_study.FailsAway(bad=ROTATIONS[5], home=os.getpid()),
                           ROTATIONS, executor=dask)
    finally:
        cloudpickle.unregister_pickle_by_value(failing_study)
    rows = study_json(result)["points"]
    assert [i for i, r in enumerate(rows) if "error" in r] == [5]
    assert rows[5]["error"] == "FloatingPointError: cannot analyse this point"
    expected = local_results["rotation sweep"]["points"]

    def others(points):       # the branch switch compares with the previous point: not after 5
        return [{k: v for k, v in r.items() if not (i == 6 and k == "mode_switch")}
                for i, r in enumerate(points) if i != 5]

    assert others(rows) == others(expected)


def test_a_stop_cancels_every_task_and_leaves_no_worker_busy(dask, wing):
    _two_workers(dask.client)

    def stop(done, total):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_study(wing, PlyRotation(), ROTATIONS, executor=dask, progress=stop)

    def idle() -> bool:
        tasks = dask.client.run_on_scheduler(lambda dask_scheduler: len(dask_scheduler.tasks))
        busy = dask.client.run(lambda dask_worker: len(dask_worker.state.executing))
        return tasks == 0 and not any(busy.values())

    end = time.monotonic() + 20
    while not idle() and time.monotonic() < end:
        time.sleep(0.1)
    assert idle()


def _cli(args, env=None, timeout=240):
    return subprocess.run([sys.executable, "-m", "wingviz", *args], capture_output=True, text=True,
                          timeout=timeout, env={**os.environ, **(env or {})})


def test_the_cli_runs_on_the_scheduler_named_by_the_environment(dask, local_results):
    address = dask.client.scheduler.address
    run = _cli(["sweep", "builtup_fsw", "--rotate-plies", "0:180:12", "--json"],
               env={SCHEDULER_ENV: address})
    assert run.returncode == 0, run.stderr
    assert json.loads(run.stdout) == json.loads(json.dumps(local_results["rotation sweep"]))
    assert f"Dask scheduler {address}: 2 workers, 2 threads; dashboard http://" in run.stderr


def test_dask_local_prints_the_dashboard_on_stderr_and_keeps_stdout_json():
    run = _cli(["sweep", "builtup_fsw", "--rotate-plies", "0:20:10", "--dask-local", "2", "--json"])
    assert run.returncode == 0, run.stderr
    assert len(json.loads(run.stdout)["points"]) == 3
    line = next(s for s in run.stderr.splitlines() if s.startswith("Dask scheduler"))
    assert ": 2 workers, 2 threads; dashboard http://127.0.0.1:" in line
    assert line.endswith("/status")


def test_an_unreachable_scheduler_is_a_clear_error(monkeypatch):
    monkeypatch.setattr(cluster, "CONNECT_TIMEOUT", 1.0)
    with pytest.raises(cluster.ClusterError, match="cannot reach the Dask scheduler at tcp://"):
        with cluster.connect("tcp://127.0.0.1:1"):
            pass
