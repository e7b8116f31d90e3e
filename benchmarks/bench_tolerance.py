"""Wall time of the damage-tolerance map and Monte Carlo samples per second on the default wing.

``python benchmarks/bench_tolerance.py [--workers 1,2] [--samples 64]``: the ``wingviz
tolerance`` map of sample_wings/builtup_fsw.toml (every ply of both covers of every
element) and a ``wingviz robust --angle-sigma 2`` Monte Carlo of ``--samples`` samples, each
with every worker count; prints seconds, ms per site, samples per second, the speed-up over
the first count and this process's CPU time, and checks that every worker count gives the
same results (the Monte Carlo's draws are the seed's, whoever runs them). BLAS runs
single-threaded, as under ``wingviz``. For scale, one plain analysis of the wing is timed
first (a site or a sample costs about one analysis: its structure and modes are new, the
aerodynamic geometry is shared).
"""
from __future__ import annotations

import argparse
import math
import os
import time
from pathlib import Path

from solver import analyze, limit_blas_threads, load_wing
from solver.studies.executor import local
from solver.studies.robust import PlyScatter, robustness
from solver.studies.tolerance import tolerance_map

WING = Path(__file__).resolve().parents[1] / "sample_wings" / "builtup_fsw.toml"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", default="1,2", help="comma-separated worker counts (default 1,2)")
    parser.add_argument("--samples", type=int, default=64, help="Monte Carlo samples (default 64)")
    args = parser.parse_args()
    counts = [int(w) for w in args.workers.split(",")]
    limit_blas_threads()
    wing = load_wing(WING)
    analyze(wing)                                   # warm: imports, influence-matrix cache
    t0 = time.perf_counter()
    analyze(wing)
    single = time.perf_counter() - t0
    print(f"{WING.name}: {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}; "
          f"one analysis {1e3 * single:.0f} ms")
    base, reference = None, None
    for n in counts:
        t0, c0 = time.perf_counter(), time.process_time()
        m = tolerance_map(wing, executor=local(n))
        dt, cpu = time.perf_counter() - t0, time.process_time() - c0
        base, reference = base or dt, reference or m
        same = [r.loss for r in m.sites] == [r.loss for r in reference.sites]
        print(f"tolerance map, workers={n}: {len(m.sites)} sites {dt:7.2f} s  "
              f"{1e3 * dt / len(m.sites):6.1f} ms/site  speed-up {base / dt:4.2f}  this "
              f"process's CPU {cpu:5.2f} s  same as workers={counts[0]}: {same}")
    scatter = PlyScatter(math.radians(2.0), seed=1)
    base, first = None, None
    for n in counts:
        t0, c0 = time.perf_counter(), time.process_time()
        r = robustness(wing, scatter, args.samples, executor=local(n))
        dt, cpu = time.perf_counter() - t0, time.process_time() - c0
        base, first = base or dt, first or r
        print(f"Monte Carlo, workers={n}: {args.samples} samples {dt:7.2f} s  "
              f"{args.samples / dt:6.2f} samples/s  speed-up {base / dt:4.2f}  this process's "
              f"CPU {cpu:5.2f} s  same as workers={counts[0]}: {r.points == first.points}")


if __name__ == "__main__":
    main()
