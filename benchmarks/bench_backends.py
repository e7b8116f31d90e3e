"""Scaling of a study over its backends, all measured in one run (issue 15).

``python benchmarks/bench_backends.py [--points 181] [--tasks 200] [--designs 100000]
[--cluster-workers 64]``:

1. points per second of the ``--rotate-plies 0:180:1`` study of the default wing on 1 local
   worker (this process), 2 local worker processes and a 2-worker ``distributed.LocalCluster``
   (pool/cluster start-up timed separately), and that the three give identical points;
2. the overhead per task of each backend: chunks of one value of a task that carries the
   wing but does no analysis (what shipping a task and its result costs), the wall time of
   2 x ``--tasks`` of them less that of ``--tasks``, per task;
3. from these, the wall time of a ``--designs`` Monte Carlo on ``--cluster-workers`` Dask
   workers: chunks as :class:`wingviz.cluster.DaskExecutor` makes them, each worker's share
   of the chunks at the measured cost per design (one worker of this machine) plus the
   measured Dask overhead per task for each (the scheduler's share, serial), plus the
   measured scatter of the wing.

BLAS runs single-threaded, as under ``wingviz``. The machine's load average is printed:
another job on its cores slows every figure alike.
"""
from __future__ import annotations

import argparse
import math
import os
import time

from solver import PlyRotation, limit_blas_threads, load_wing, run_study
from solver.studies.executor import LocalProcesses, Serial
from wingviz.samples import default_wing_path


class EmptyTask:
    """Carries the wing like a study's task, analyses nothing: one None per value."""

    def __init__(self, wing):
        self.wing = wing

    def __call__(self, values):
        return [None] * len(values)


def _study(wing, values, executor):
    t0 = time.perf_counter()
    result = run_study(wing, PlyRotation(), values, executor=executor)
    return result, time.perf_counter() - t0


def _overhead(executor, wing, tasks: int) -> float:
    """Seconds per task of empty one-value tasks on ``executor``: the wall time of 2 x
    ``tasks`` of them less that of ``tasks`` (what a run costs once, such as a pool's
    start-up, cancels), over ``tasks``."""
    def wall(count: int) -> float:
        t0 = time.perf_counter()
        executor.map(EmptyTask(wing), [[float(i)] for i in range(count)], lambda i, r: None)
        return time.perf_counter() - t0

    return (wall(2 * tasks) - wall(tasks)) / tasks


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=181)
    parser.add_argument("--tasks", type=int, default=200)
    parser.add_argument("--designs", type=int, default=100_000)
    parser.add_argument("--cluster-workers", type=int, default=64)
    args = parser.parse_args()
    limit_blas_threads()
    from wingviz import cluster

    wing = load_wing(default_wing_path())
    values = [math.radians(180.0 * i / (args.points - 1)) for i in range(args.points)]
    run_study(wing, PlyRotation(), values[:1])       # the aerodynamic influence cache warmed
    print(f"{wing.name}: {args.points}-point ply-rotation study; {os.cpu_count()} CPUs, load "
          f"average {os.getloadavg()[0]:.2f}")
    rows = []
    serial, t_serial = _study(wing, values, Serial())
    rows.append(("1 local worker (this process)", t_serial, 0.0,
                 _overhead(Serial(), wing, args.tasks), serial))
    local = LocalProcesses(2)
    t0 = time.perf_counter()
    local.map(EmptyTask(wing), [[0.0], [1.0]], lambda i, r: None)   # a pool's start-up
    start_local = time.perf_counter() - t0
    result, t_local = _study(wing, values, local)
    rows.append(("2 local worker processes", t_local, start_local,
                 _overhead(local, wing, args.tasks), result))
    t0 = time.perf_counter()
    with cluster.start_local(2, dashboard="127.0.0.1:0") as dask:
        start_dask = time.perf_counter() - t0
        result, t_dask = _study(wing, values, dask)
        o_dask = _overhead(dask, wing, args.tasks)
        t0 = time.perf_counter()
        [shared] = dask.client.scatter([EmptyTask(wing)], broadcast=True, hash=False)
        scatter = time.perf_counter() - t0
        dask.client.cancel([shared])
    rows.append(("Dask LocalCluster, 2 workers", t_dask, start_dask, o_dask, result))
    print("study s: the study's wall time (for local processes with their pool's start-up; "
          "the cluster is started once, before)")
    print(f"{'backend':32s} {'study s':>8s} {'points/s':>9s} {'speed-up':>9s} "
          f"{'start-up s':>10s} {'overhead/task ms':>17s}  identical")
    for name, t, start, overhead, res in rows:
        print(f"{name:32s} {t:8.2f} {args.points / t:9.1f} {t_serial / t:9.2f} {start:10.2f} "
              f"{1e3 * overhead:17.3f}  {res.points == serial.points}")

    per_design = t_serial / args.points
    n, w = args.designs, args.cluster_workers
    size = max(1, min(cluster.MAX_CHUNK, math.ceil(n / (cluster.TASKS_PER_WORKER * w))))
    tasks = math.ceil(n / size)
    rounds = math.ceil(tasks / w)
    compute = rounds * size * per_design
    overhead = tasks * o_dask
    total = compute + overhead + scatter
    print(f"\nestimate: {n} designs on {w} Dask workers: chunks of {size} -> {tasks} tasks, "
          f"{rounds} rounds per worker")
    print(f"  compute  {rounds} x {size} designs x {1e3 * per_design:.1f} ms = {compute:8.1f} s")
    print(f"  overhead {tasks} tasks x {1e3 * o_dask:.2f} ms (serial at the scheduler) = "
          f"{overhead:8.1f} s")
    print(f"  scatter of the wing {scatter:.2f} s")
    print(f"  wall time about {total:.0f} s ({total / 60:.1f} min), against {n * per_design / 3600:.1f} h "
          "on one worker")


if __name__ == "__main__":
    main()
