"""The paper's orientation study (Fig. 10) on the default wing: compute time, batched and not.

``python benchmarks/bench_sweep.py [--points N] [--workers 1,2] [--repeat R] [--baseline DIR]``:
the ``wingviz sweep --rotate-plies 0:180:1`` study of sample_wings/builtup_fsw.toml (181
points). Reports, BLAS single-threaded as under ``wingviz``, the fastest of ``R`` repeats
(the machine is shared: the minimum is the solver's own cost):

- the CPU time of the whole study in this process as one batch (``StudyTask`` on every value:
  :meth:`solver.analysis.Stages.analyze_many`, what an executor's chunk runs) and point by
  point (chunks of one, the one-design path), and the largest relative difference between
  the two in any speed or frequency (they must agree to 1e-9);
- the process start-up (a fresh interpreter importing the solver and loading the wing), which
  a worker pays once and the compute time excludes;
- the wall time of ``run_study`` on each worker count (``--workers``; 0 skips), and with
  more than one the start-up of its pool (started as the study starts it, each worker
  answering a task that does nothing), measured after it: the study's compute is the rest;
  and on the default executor (one worker per CPU, started once they pay:
  :class:`~solver.studies.executor.Adaptive`), whose pool, in a fresh process, starts a fresh
  fork server, as a command's does;
- with ``--baseline DIR`` (a checkout of the code before, e.g. ``git worktree add`` of main),
  the same study point by point under that code, in a subprocess of this run, and the
  largest relative difference of its V_f and V_d from ours over every point.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path

WING = Path(__file__).resolve().parents[1] / "sample_wings" / "builtup_fsw.toml"
KEYS = ("divergence_speed_m_s", "flutter_speed_m_s", "flutter_frequency_hz")


def _values(points: int) -> list[float]:
    step = 180.0 / (points - 1)
    return [math.radians(i * step) for i in range(points)]


def _cpu(fn, repeat: int):
    """(fastest CPU seconds of ``repeat`` calls, the last result)."""
    best, out = math.inf, None
    for _ in range(repeat):
        c0 = time.process_time()
        out = fn()
        best = min(best, time.process_time() - c0)
    return best, out


def _point_by_point(points: int, repeat: int) -> tuple[float, list[dict]]:
    """CPU seconds of the study point by point in this process (any version of the code),
    and each point's speeds."""
    from solver import PlyRotation, limit_blas_threads, load_wing, run_study

    limit_blas_threads()
    wing = load_wing(WING)
    values = _values(points)
    t, result = _cpu(lambda: run_study(wing, PlyRotation(), values), repeat)
    return t, [{k: getattr(p, k) for k in KEYS} for p in result.points]


def _difference(a: list[dict], b: list[dict], keys=KEYS) -> float:
    """Largest relative difference of ``keys`` over the points (inf where one is None)."""
    worst = 0.0
    for p, q in zip(a, b):
        for key in keys:
            x, y = p[key], q[key]
            if (x is None) != (y is None):
                return math.inf
            if x is not None and x != y:
                worst = max(worst, abs(x - y) / abs(x))
    return worst


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=181, help="points over 0..180 deg (default 181)")
    parser.add_argument("--workers", default="1,2", help="comma-separated worker counts (default 1,2; 0: none)")
    parser.add_argument("--repeat", type=int, default=3, help="repeats; the fastest counts (default 3)")
    parser.add_argument("--baseline", type=Path, help="a checkout of the code to compare with")
    parser.add_argument("--point-by-point-json", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--default-executor-json", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.default_executor_json:                # a fresh process, as a command is
        from solver import PlyRotation, limit_blas_threads, load_wing, run_study
        from solver.studies.executor import default_executor

        limit_blas_threads()
        wing = load_wing(WING)
        t0 = time.perf_counter()
        run_study(wing, PlyRotation(), _values(args.points), executor=default_executor())
        print(json.dumps({"wall_s": time.perf_counter() - t0}))
        return
    if args.point_by_point_json:                  # the baseline's side, in its own process
        t, points = _point_by_point(args.points, args.repeat)
        print(json.dumps({"cpu_s": t, "points": points}))
        return

    from solver import PlyRotation, limit_blas_threads, load_wing, run_study
    from solver.studies.executor import local
    from solver.studies.study import StudyTask

    limit_blas_threads()
    wing = load_wing(WING)
    values = _values(args.points)
    print(f"{WING.name}: {args.points}-point ply-rotation study, {os.cpu_count()} CPUs, "
          f"load average {os.getloadavg()[0]:.2f}, fastest of {args.repeat}")
    start = [0.0]

    def fresh() -> None:
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", "import solver; solver.load_wing(" + repr(str(WING))
                        + ")"], check=True, env=dict(os.environ))
        start.append(time.perf_counter() - t0)

    for _ in range(args.repeat):
        fresh()
    print(f"process start-up (interpreter, solver import, wing load): {min(start[1:]):.2f} s wall")

    t_batch, batched = _cpu(lambda: StudyTask(wing, PlyRotation())(values), args.repeat)
    t_alone, alone = _point_by_point(args.points, args.repeat)
    ours = [{k: getattr(p, k) for k in KEYS} for p in batched]
    print(f"compute, one batch:     {t_batch:6.2f} s CPU  {1e3 * t_batch / args.points:5.1f} ms/point")
    print(f"compute, point by point: {t_alone:6.2f} s CPU  {1e3 * t_alone / args.points:5.1f} ms/point"
          f"  (batched / point by point {t_batch / t_alone:4.2f}; max relative difference "
          f"{_difference(ours, alone):.1e})")
    if args.baseline:
        env = dict(os.environ, PYTHONPATH=str(args.baseline.resolve()))
        out = subprocess.run([sys.executable, __file__, "--point-by-point-json", "--points",
                              str(args.points), "--repeat", str(args.repeat)], env=env,
                             check=True, capture_output=True, text=True).stdout
        base = json.loads(out.strip().splitlines()[-1])
        print(f"baseline {args.baseline}, point by point: {base['cpu_s']:6.2f} s CPU "
              f"{1e3 * base['cpu_s'] / args.points:5.1f} ms/point  (ours batched: "
              f"{base['cpu_s'] / t_batch:4.2f}x faster)")
        for key in KEYS[:2]:
            print(f"  max relative difference of {key} from the baseline over the points: "
                  f"{_difference(ours, base['points'], (key,)):.2e}")
    for n in (int(w) for w in args.workers.split(",") if int(w) > 0):
        walls, ups = [], []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            run_study(wing, PlyRotation(), values, executor=local(n))
            walls.append(time.perf_counter() - t0)
            ups.append(_pool_start_up(n) if n > 1 else 0.0)
        dt, up = min(walls), min(ups)
        print(f"run_study on {n} worker(s): {dt:6.2f} s wall  {1e3 * dt / args.points:5.1f} ms/point"
              + (f"; the pool's start-up {up:.2f} s, so {dt - up:.2f} s of compute" if n > 1 else ""))
    if args.workers != "0":
        walls = []
        for _ in range(args.repeat):
            out = subprocess.run([sys.executable, __file__, "--default-executor-json", "--points",
                                  str(args.points)], check=True, capture_output=True, text=True)
            walls.append(json.loads(out.stdout.strip().splitlines()[-1])["wall_s"])
        print(f"run_study on the default executor, in a fresh process: {min(walls):6.2f} s wall "
              f"{1e3 * min(walls) / args.points:5.1f} ms/point (its pool's start-up included)")


def _pool_start_up(n: int) -> float:
    """Wall seconds for ``n`` local workers to start (as LocalProcesses starts them) and each
    to answer a task that does nothing: what a study on them pays before its first point."""
    from concurrent.futures import ProcessPoolExecutor

    from solver.studies import executor as ex

    me = os.getpid()
    t0 = time.perf_counter()
    with ProcessPoolExecutor(max_workers=n, mp_context=ex._context(), initializer=ex._worker_start,
                             initargs=(me, ex._start_time(me))) as pool:
        list(pool.map(abs, range(n)))
    return time.perf_counter() - t0


if __name__ == "__main__":
    main()
