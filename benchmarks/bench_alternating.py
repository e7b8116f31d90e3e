"""The issue-15 study goal against other versions of the code, in alternating processes.

``python benchmarks/bench_alternating.py DIR [DIR ...] [--rounds N] [--workers W]``: the
181-point ply-rotation study of sample_wings/builtup_fsw.toml (``wingviz sweep
--rotate-plies 0:180:1``) on W local workers (default 2), under this checkout and under each
DIR (a checkout of other code, e.g. ``git worktree add /tmp/base fe4510a``, the code when the
goal was set), each in a fresh process, one after another, N rounds (default 3). Each process
reports the fastest of 3 ``run_study`` wall times, after one in-process warm-up study (so
the fork server and the imports, the process start-up, are outside it), and the fastest
of 3 CPU times of the study in chunks of 12 in the process itself.

The host this project runs on changes speed by about 1.5x from minute to minute and one of
its CPUs is slower than the other, so a figure means something only beside the others of its
round: the ratios to the first checkout named are printed per round.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parents[1]

MEASURE = r'''
import json, math, sys, time
from solver import PlyRotation, limit_blas_threads, load_wing, run_study
from solver.studies.executor import local
from solver.studies.study import StudyTask

if __name__ == "__main__":
    limit_blas_threads()
    workers = int(sys.argv[1])
    wing = load_wing("sample_wings/builtup_fsw.toml")
    values = [math.radians(i) for i in range(181)]
    task = StudyTask(wing, PlyRotation())
    task(values[:12])
    cpu = math.inf
    for _ in range(3):
        c0 = time.process_time()
        for i in range(0, len(values), 12):
            task(values[i:i + 12])
        cpu = min(cpu, time.process_time() - c0)
    run_study(wing, PlyRotation(), values, executor=local(workers))      # warm-up
    wall = math.inf
    for _ in range(3):
        t0 = time.perf_counter()
        run_study(wing, PlyRotation(), values, executor=local(workers))
        wall = min(wall, time.perf_counter() - t0)
    print(json.dumps({"cpu_s": cpu, "wall_s": wall}))
'''


def measure(checkout: Path, workers: int) -> dict:
    """The figures of one fresh process running ``checkout``'s code (in its directory)."""
    env = dict(os.environ, PYTHONPATH=str(checkout))
    out = subprocess.run([sys.executable, "-c", MEASURE, str(workers)], env=env, cwd=checkout,
                         check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("others", nargs="+", type=Path, help="checkouts of the code to compare")
    parser.add_argument("--rounds", type=int, default=3, help="rounds (default 3)")
    parser.add_argument("--workers", type=int, default=2, help="local workers (default 2)")
    args = parser.parse_args()
    checkouts = [p.resolve() for p in args.others] + [HERE]
    names = [str(p) for p in checkouts[:-1]] + ["this checkout"]
    print(f"181-point rotation study of builtup_fsw.toml on {args.workers} local workers; "
          f"fastest of 3 per process, {os.cpu_count()} CPUs")
    for r in range(args.rounds):
        got = [measure(c, args.workers) for c in checkouts]
        first = got[0]["wall_s"]
        cells = [f"{n}: {g['wall_s']:.2f} s ({first / g['wall_s']:.2f}x; CPU in chunks of 12 "
                 f"{g['cpu_s']:.2f} s)" for n, g in zip(names, got)]
        print(f"round {r + 1}: " + " | ".join(cells), flush=True)


if __name__ == "__main__":
    main()
