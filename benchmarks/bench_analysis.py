"""Aeroelastic solver timings (not a test): python benchmarks/bench_analysis.py [--baseline DIR]

Reports, median of repeated runs, one BLAS thread (as the CLI runs):
- the whole analysis of Goland, the default built-up wing and its first sizing (assembly,
  modes, divergence, V-g with its crossings, peaks and margins);
- the bare batched eigen-solve of the V-g problem as it was before the grid was coarsened
  (200 reduced frequencies on the wing's modal basis, aerodynamic matrices precomputed) and
  the analysis over it (the issue-15 goal for Goland: at most 1.5x), the two timed in turn
  and the ratio the median of each pair's;
- the V-g solve over the time of the bare batched eigenvalue solves of its own grid;
- the refinement of every branch's least-stable point (solver.stability.margins) after a
  V-g and after a p-k solve, against the solve itself.
With ``--baseline DIR`` (a checkout of the code before) the analyses are timed under that
code too, in a subprocess of the same run.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import time

import numpy as np

from solver import Stages, analyze, limit_blas_threads, load_wing
from solver.stability import flutter as fl
from solver.stability import margins as mg
from wingviz.samples import find_sample


def interleaved_ms(fns, repeat=60):
    """Median milliseconds of each of ``fns``, timed in turn within each of ``repeat`` rounds,
    and the median of each round's ratio of the first to the second: on a host whose speed
    drifts from second to second (a shared machine) the ratio of neighbouring calls holds
    where two medians taken a minute apart do not."""
    for fn in fns:
        fn()
    times = [[] for _ in fns]
    for _ in range(repeat):
        for fn, t in zip(fns, times):
            t0 = time.perf_counter()
            fn()
            t.append(time.perf_counter() - t0)
    ratio = statistics.median(a / b for a, b in zip(times[0], times[1]))
    return [1e3 * statistics.median(t) for t in times], ratio


def median_ms(fn, repeat=30):
    fn()
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return 1e3 * statistics.median(times)


NAMES = ("goland", "builtup_fsw", "builtup_fsw_original")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", help="a checkout of the code to compare with")
    parser.add_argument("--analyze-json", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    limit_blas_threads()
    if args.analyze_json:                        # the baseline's side, in its own process
        print(json.dumps({n: median_ms(lambda n=n: analyze(load_wing(find_sample(n))))
                          for n in NAMES}))
        return
    base = {}
    if args.baseline:
        env = dict(os.environ, PYTHONPATH=os.path.abspath(args.baseline))
        out = subprocess.run([sys.executable, __file__, "--analyze-json"], env=env, check=True,
                             capture_output=True, text=True).stdout
        base = json.loads(out.strip().splitlines()[-1])
    for name in NAMES:
        wing = load_wing(find_sample(name))
        stages = Stages()
        modes, Q = stages.modes(wing), stages.forces(wing)
        b_ref, rho = stages.operator(wing).b_ref, wing.flow.density
        aero = fl.inertial_form(Q, rho, b_ref)
        omega = modes.frequencies_rad_s
        vmax = wing.analysis.max_speed
        k = fl.reduced_frequency_grid(omega, b_ref, vmax)
        D = (np.eye(len(omega)) + aero(k)) / (omega**2)[:, None]
        t_vg = median_ms(lambda: fl.vg(omega, Q, rho, b_ref, v_max=vmax))
        t_pk = median_ms(lambda: fl.pk(omega, Q, rho, b_ref, v_max=vmax), repeat=5)
        t_eig = median_ms(lambda: np.linalg.eig(D))
        k200 = fl.reduced_frequency_grid(omega, b_ref, vmax, count=200)
        D200 = (np.eye(len(omega)) + aero(k200)) / (omega**2)[:, None]
        (total, t_eig200), ratio = interleaved_ms([lambda: analyze(wing),
                                                   lambda: np.linalg.eig(D200)])
        was = f" (baseline {base[name]:6.1f} ms)" if name in base else ""
        print(f"{name:20s} analyze {total:6.1f} ms{was} | bare batched eig over 200 k x "
              f"{len(omega)} modes {t_eig200:5.2f} ms: analyze / eig200 = {ratio:4.2f} "
              f"(median of interleaved pairs)")
        t_aero = median_ms(lambda: aero(k))
        vg, pk = fl.vg(omega, Q, rho, b_ref, v_max=vmax), fl.pk(omega, Q, rho, b_ref, v_max=vmax)
        lim_vg, lim_pk = (vmax if s.critical is None else s.critical.speed_m_s for s in (vg, pk))
        t_mvg = median_ms(lambda: mg.vg_margins(omega, Q, rho, b_ref, vg, lim_vg))
        t_mpk = median_ms(lambda: mg.pk_margins(omega, Q, rho, b_ref, pk, lim_pk), repeat=10)
        print(f"{'':20s} V-g {t_vg:6.1f} ms over {len(k)} k "
              f"(bare batched eig {t_eig:5.2f} ms, aero matrices {t_aero:5.2f} ms; "
              f"V-g / (eig + aero) = {t_vg / (t_eig + t_aero):4.2f}) | p-k {t_pk:6.1f} ms | "
              f"margins after V-g {t_mvg:5.1f} ms, after p-k {t_mpk:6.1f} ms")


if __name__ == "__main__":
    main()
