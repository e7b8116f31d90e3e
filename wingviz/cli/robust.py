"""``wingviz robust``: Monte Carlo of ply misalignment (and thickness scatter), the
distributions of V_d and V_f (:mod:`solver.studies.robust`)."""
from __future__ import annotations

import typer

from wingviz.cli.common import (
    CHECKPOINT_OPTION,
    DASK_LOCAL_OPTION,
    RESUME_OPTION,
    SCHEDULER_OPTION,
    WORKERS_OPTION,
    command,
    counted,
    load_wing,
    mach_lines,
    open_checkpoint,
    plot_path,
    refuse,
    say,
    study_checkpoint,
    study_executor,
    wing_path,
    with_notes,
)
from wingviz.cli.running import csv_folder, report, report_failures, run_with_progress, study_csv

CSV_COLUMNS = ("sample", "divergence_speed_m_s", "flutter_speed_m_s", "critical", "flutter_mode",
               "flutter_hump", "margin", "no_stiffness")


def _speeds(text: str | None, option: str) -> tuple[float, ...]:
    """``--below 240,250`` -> the speeds [m/s] (positive, finite)."""
    import math

    if not text:
        return ()
    out = []
    for part in text.split(","):
        try:
            v = float(part)
        except ValueError:
            refuse(f"{option}: expected speeds in m/s separated by commas, not {part.strip()!r}")
        if not (math.isfinite(v) and v > 0):
            refuse(f"{option}: a speed must be positive and finite, not {part.strip()}")
        out.append(v)
    return tuple(out)


def robust_table(r, below: tuple[float, ...] = ()):
    """A rich table of the Monte Carlo's statistics: per speed (V_d, V_f, min of both) its
    nominal value, mean ± standard error, standard deviation, quantiles, the samples beyond the
    range, and P(V < each ``below`` speed)."""
    import math

    from rich import box
    from rich.table import Table
    from rich.text import Text

    from solver.studies.robust import QUANTILES
    from wingviz.text import plain

    s = r.scatter
    thick = f", thickness σ {s.thickness_sigma:g}" if s.thickness_sigma else ""
    t = Table(title=Text(f"{plain(r.wing_name, cut=True)}: {len(r.points)} samples, ply "
                         f"misalignment σ {math.degrees(s.angle_sigma):g}°{thick}, seed {s.seed}"),
              title_style="bold", box=box.SIMPLE_HEAD, pad_edge=False)
    t.add_column("m/s", justify="left", no_wrap=True)
    for label in ("V_d", "V_f", "min(V_d, V_f)"):
        t.add_column(label, justify="right", no_wrap=True)

    def fmt(v, spec=".2f"):
        return "[dim]beyond[/dim]" if v is None else format(v, spec)

    nominal = r.nominal
    n_min = min((v for v in (nominal.divergence_speed_m_s, nominal.flutter_speed_m_s)
                 if v is not None), default=None)
    dists = (r.divergence, r.flutter, r.critical)
    t.add_row("nominal", fmt(nominal.divergence_speed_m_s), fmt(nominal.flutter_speed_m_s),
              fmt(n_min))
    t.add_row("mean ± s.e.", *[fmt(d.mean) + ("" if d.standard_error is None else
                                              f" ± {d.standard_error:.2f}") for d in dists])
    t.add_row("std", *[fmt(d.std) if d.beyond_range or d.std is not None else "[dim]–[/dim]"
                       for d in dists])
    for q in QUANTILES:
        t.add_row(f"{q:.0%} quantile", *[fmt(d.quantile(q)) for d in dists])
    t.add_row("beyond range", *[str(d.beyond_range) for d in dists])
    for v in below:
        t.add_row(f"P(V < {v:g})", *[fmt(d.below(v), ".4f") for d in dists])
    t.caption = ((f"[red]{len(r.failed)} samples failed[/red] (left out; their errors: --json) · "
                  if r.failed else "")
                 + f"beyond: no speed below {r.top_m_s:g} m/s · s.e.: standard error of the mean "
                 "(std/√N)")
    return t


def _write_csv(r, path: str) -> None:
    from solver.io.results import robust_json

    study_csv(path, CSV_COLUMNS, robust_json(r)["samples"])


@command()
def robust(
    wing: str = typer.Argument(..., metavar="WING",
                               help="Wing file (TOML), or a sample name such as builtup_fsw."),
    angle_sigma: float = typer.Option(..., "--angle-sigma", metavar="DEG",
                                      help="Standard deviation of each ply's misalignment (deg)."),
    samples: int = typer.Option(200, "--samples", metavar="N", help="Monte Carlo samples."),
    seed: int = typer.Option(0, "--seed", metavar="S",
                             help="Seed of the draws (the same seed gives the same samples)."),
    thickness_sigma: float = typer.Option(0.0, "--thickness-sigma", metavar="S",
                                          help="Log-normal scatter of each ply's thickness "
                                               "(about its coefficient of variation; 0: none)."),
    below: str = typer.Option(None, "--below", metavar="SPEEDS",
                              help="Report P(V < speed) for these speeds (m/s), e.g. 240,250."),
    as_json: bool = typer.Option(False, "--json", help="Print the statistics and samples as JSON."),
    csv_path: str = typer.Option(None, "--csv", help="Also write every sample to this CSV file."),
    plot: str = typer.Option(None, "--plot",
                             help="Also draw the histograms of V_d and V_f (.png, .svg or .pdf)."),
    workers: int = WORKERS_OPTION,
    scheduler: str = SCHEDULER_OPTION,
    dask_local: int = DASK_LOCAL_OPTION,
    checkpoint: str = CHECKPOINT_OPTION,
    resume: str = RESUME_OPTION,
) -> None:
    """Monte Carlo robustness: V_d and V_f under random ply misalignment (and thickness scatter).
    Exit code 1 when the analysis of a sample failed (left out of the statistics)."""
    import math

    from solver.io.results import robust_json
    from solver.rules import ModelError
    from solver.studies.robust import MAX_SAMPLES, MAX_THICKNESS_SIGMA, PlyScatter, robustness
    from wingviz.text import markup

    if not (math.isfinite(angle_sigma) and angle_sigma >= 0):
        refuse(f"--angle-sigma: must be a finite angle >= 0 deg, not {angle_sigma:g}")
    if not (math.isfinite(thickness_sigma) and 0 <= thickness_sigma <= MAX_THICKNESS_SIGMA):
        refuse(f"--thickness-sigma: must be between 0 and {MAX_THICKNESS_SIGMA:g}, "
               f"not {thickness_sigma:g}")
    if not 1 <= samples <= MAX_SAMPLES:
        refuse(f"--samples: must be between 1 and {MAX_SAMPLES}, not {samples}")
    if seed < 0:
        refuse(f"--seed: must be >= 0, not {seed}")
    speeds = _speeds(below, "--below")
    plot_path(plot)
    csv_folder(csv_path)
    backend = study_executor(workers, scheduler, dask_local)
    saved = study_checkpoint(checkpoint, resume)
    path = wing_path(wing)
    model = load_wing(path)
    scatter = PlyScatter(math.radians(angle_sigma), thickness_sigma, seed)
    try:
        scatter.wing_at(model, 0)
    except ModelError as err:
        refuse(f"{path}: {err}")
    recorded = open_checkpoint(saved, model, scatter, [float(i) for i in range(samples)])
    r = run_with_progress("robust", f"{markup(model.name)}: samples", samples, backend, recorded,
                          lambda executor, progress, recorder: robustness(
                              model, scatter, samples, executor=executor, progress=progress,
                              recorder=recorder))
    if not r.analysed:
        say(f"wingviz: the analysis failed at every sample (the first: {r.failed[0].error})",
            err=True)
        raise SystemExit(1)
    from wingviz.plots import robust_plot

    report(csv_path=csv_path, write_csv=lambda f: _write_csv(r, f), plot=plot,
           draw=lambda f: robust_plot(r, f, speeds), as_json=as_json,
           document=lambda: robust_json(r, below=speeds),
           table=lambda: with_notes(robust_table(r, speeds), mach_lines(
               [r.nominal, *r.analysed], counted(r.nominal, "nominal wing", "samples", len(r.analysed)),
               model.aero.model, model.flow.mach)))
    report_failures(len(r.failed), samples, "samples", as_json)
