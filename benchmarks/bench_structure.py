"""Structural solver timings (not a test):
``python benchmarks/bench_structure.py [--designs N] [--repeat R] [--baseline DIR] [--no-refinement]``

Sections, assembly and 10 natural modes of a built-up wing, one BLAS thread (as the CLI runs).
The wing is the bundled built-up double-swept box (sample_wings/builtup_fsw.toml: eight
segments of one element, four webs, eight stringers, unsymmetric covers). It is refined by
giving every segment k elements, k = 1, 2, 4, ..., 64, 125 (8 to 1000 elements, the most a wing may have). Each timing is the
median of repeated runs (at least 5, until about 0.5 s has been spent, at most 200).

Then the structures of the N designs (default 181) of the default wing's ply-rotation study
(0..180 deg), the CPU time, fastest of R: built together (``assemble_many``) and one by one
(``assemble`` per design), and with ``--baseline DIR`` (a checkout of the code before, e.g. a
``git worktree`` of main) one by one under that code, in a subprocess of this run.
"""
import argparse
import dataclasses
import json
import math
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from solver import PlyRotation, assemble, limit_blas_threads, natural_modes
from solver.io.wingfile import load_wing
from solver.structure.assembly import station_properties
from solver.structure.element import gauss_rule
from solver.structure.layout import layout
from solver.structure.modes import DENSE_LIMIT

WING_FILE = Path(__file__).resolve().parents[1] / "sample_wings" / "builtup_fsw.toml"
MODES = 10
BUDGET_S = 0.5


def median_ms(fn) -> float:
    """Median wall time [ms] of ``fn()`` over repeated runs."""
    times = []
    start = time.perf_counter()
    while len(times) < 5 or (time.perf_counter() - start < BUDGET_S and len(times) < 200):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return 1e3 * statistics.median(times)


def refined(wing, per_segment: int):
    """The wing with every segment split into ``per_segment`` elements."""
    segs = tuple(dataclasses.replace(s, elements=per_segment) for s in wing.segments)
    return dataclasses.replace(wing, segments=segs)


def _cpu(fn, repeat: int) -> float:
    """Fastest CPU seconds of ``repeat`` calls of ``fn``."""
    best = math.inf
    for _ in range(repeat):
        c0 = time.process_time()
        fn()
        best = min(best, time.process_time() - c0)
    return best


def _designs(count: int):
    """The default wing's ply-rotation designs, ``count`` angles over 0..180 deg."""
    base = load_wing(WING_FILE)
    return [PlyRotation().wing_at(base, math.radians(180.0 * i / (count - 1))) for i in range(count)]


def one_by_one(count: int, repeat: int) -> float:
    """CPU seconds of ``assemble`` design by design (any version of the code)."""
    limit_blas_threads()
    wings = _designs(count)
    return _cpu(lambda: [assemble(w) for w in wings], repeat)


def designs(count: int, repeat: int, baseline: Path | None) -> None:
    """The structures of ``count`` designs together and one by one (and under ``baseline``)."""
    from solver import assemble_many

    wings = _designs(count)
    t_many = _cpu(lambda: assemble_many(wings), repeat)
    t_alone = one_by_one(count, repeat)
    print(f"\n{count} ply-rotation designs of {WING_FILE.name}, CPU s, fastest of {repeat}, "
          f"load average {os.getloadavg()[0]:.2f}")
    print(f"  assemble_many (together): {t_many:6.3f} s  {1e3 * t_many / count:6.2f} ms/design")
    print(f"  assemble one by one:      {t_alone:6.3f} s  {1e3 * t_alone / count:6.2f} ms/design"
          f"  ({t_alone / t_many:4.1f}x)")
    if baseline:
        env = dict(os.environ, PYTHONPATH=str(baseline.resolve()))
        out = subprocess.run([sys.executable, __file__, "--one-by-one-json", "--designs",
                              str(count), "--repeat", str(repeat)], env=env, check=True,
                             capture_output=True, text=True).stdout
        t_base = json.loads(out.strip().splitlines()[-1])["cpu_s"]
        print(f"  baseline {baseline}, one by one: {t_base:6.3f} s  "
              f"{1e3 * t_base / count:6.2f} ms/design  (together: {t_base / t_many:4.1f}x faster)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--designs", type=int, default=181, help="ply-rotation designs (default 181)")
    parser.add_argument("--repeat", type=int, default=5, help="repeats; the fastest counts (default 5)")
    parser.add_argument("--baseline", type=Path, help="a checkout of the code to compare with")
    parser.add_argument("--no-refinement", action="store_true", help="skip the refinement table")
    parser.add_argument("--one-by-one-json", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.one_by_one_json:                      # the baseline's side, in its own process
        print(json.dumps({"cpu_s": one_by_one(args.designs, args.repeat)}))
        return
    limit_blas_threads()
    if not args.no_refinement:
        refinement()
    designs(args.designs, args.repeat, args.baseline)


def refinement() -> None:
    """Sections, assembly and modes of the default wing refined to 8..1024 elements."""
    base = load_wing(WING_FILE)
    sg, _ = gauss_rule()
    stations = np.concatenate([[0.0], sg, [1.0]])
    print(f"{base.name}: {base.n_elements} elements, {len(base.segments)} segments; "
          f"{MODES} modes, median ms")
    print(f"{'elements':>8} {'DOFs':>6} {'sections ms':>12} {'assemble ms':>12} "
          f"{'modes ms':>10} {'eigen':>7} {'total ms':>10} {'ms/element':>11}  first 3 ω [rad/s]")
    for k in (1, 2, 4, 8, 16, 32, 64, 125):    # 125: the most elements a wing may have
        wing = refined(base, k)
        lay = layout(wing)
        t_sec = median_ms(lambda: station_properties(wing, lay, stations))
        t_asm = median_ms(lambda: assemble(wing))
        model = assemble(wing)
        t_modes = median_ms(lambda: natural_modes(model, MODES))
        omega = natural_modes(model, MODES).frequencies_rad_s[:3]
        total = t_asm + t_modes
        path = "dense" if model.n_dof <= DENSE_LIMIT else "Lanczos"
        print(f"{wing.n_elements:>8} {model.n_dof:>6} {t_sec:>12.2f} {t_asm:>12.2f} "
              f"{t_modes:>10.2f} {path:>7} {total:>10.2f} {total / wing.n_elements:>11.3f}  "
              + " ".join(f"{w:8.2f}" for w in omega))
    print("sections: station_properties alone (7 stations per element); assemble includes it.")


if __name__ == "__main__":
    main()
