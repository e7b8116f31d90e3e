"""``wingviz sweep``: one parameter study, run by :mod:`solver.studies`, plotted by
:mod:`wingviz.plots`."""
from __future__ import annotations

import typer

from wingviz.cli.common import (
    CHECKPOINT_OPTION,
    DASK_LOCAL_OPTION,
    RESUME_OPTION,
    SCHEDULER_OPTION,
    WORKERS_OPTION,
    command,
    int_list,
    load_wing,
    mach_lines,
    open_checkpoint,
    plot_path,
    refuse,
    study_checkpoint,
    study_executor,
    wing_path,
    with_notes,
)
from wingviz.cli.running import csv_folder, report, report_failures, run_with_progress, study_csv

_SWEEP_MAX_POINTS = 10000


def _sweep_range(text: str, option: str) -> list[float]:
    """``START:STOP:STEP`` -> the values from START to STOP inclusive (stepping by STEP)."""
    import math

    parts = text.split(":")
    try:
        start, stop, step = (float(p) for p in parts)
    except ValueError:
        refuse(f"{option}: expected START:STOP:STEP with three numbers (e.g. 0:180:1), not {text!r}")
    if not all(map(math.isfinite, (start, stop, step))) or step == 0 or (stop - start) * step < 0:
        refuse(f"{option}: {text!r} never reaches STOP (STEP must be non-zero and point from START to STOP)")
    steps = (stop - start) / step                    # inf when STEP is tiny against STOP - START
    if not steps + 1e-9 < _SWEEP_MAX_POINTS:
        refuse(f"{option}: {text!r} gives more than {_SWEEP_MAX_POINTS} points; at most "
                f"{_SWEEP_MAX_POINTS} are allowed")
    count = math.floor(steps + 1e-9) + 1
    values = [round(start + i * step, 12) for i in range(count)]
    if abs(values[-1] - stop) <= 1e-9 * abs(step):
        values[-1] = stop
    return values


def _sweep_flags(result, aero_model: str, aero_mach: float) -> list[str]:
    """Lines under the sweep table naming the points to read with care: where the critical
    branch switched, near-neutral branches, hump flutter modes, speeds outside the theory and
    speeds at a Mach number the aerodynamics (``aero_model`` at ``aero_mach``) do not hold at
    (:func:`~wingviz.cli.common.mach_lines`)."""
    from solver.stability.margins import NEAR_NEUTRAL

    pts = result.points
    index = {id(p): i for i, p in enumerate(pts)}

    def where(points) -> str:
        """The parameter values of ``points``, runs of neighbouring points as ranges."""
        runs: list[list[int]] = []
        for i in sorted(index[id(p)] for p in points):
            if runs and i == runs[-1][-1] + 1:
                runs[-1].append(i)
            else:
                runs.append([i])
        shown = [f"{result.display_value(pts[r[0]]):g}" + (
                 f"–{result.display_value(pts[r[-1]]):g}" if len(r) > 1 else "") for r in runs]
        return ", ".join(shown[:12]) + (f" and {len(shown) - 12} more" if len(shown) > 12 else "")

    lines = [f"analysis failed at {result.display_value(p):g}: {p.error}" for p in result.failed]
    switched = [p for p, s in zip(pts, result.mode_switches) if s]
    if switched:
        lines.append(f"the critical branch switches at {where(switched)} "
                     "(the flutter mode differs from the previous point's)")
    near = [p for p in pts if p.near_neutral]
    if near:
        modes = sorted({p.margin_mode for p in near if p.margin_mode is not None})
        lines.append(f"near-neutral hump (a branch within {NEAR_NEUTRAL:g} of instability below "
                     f"V_f, mode {', '.join(map(str, modes))}) at {where(near)}")
    humps = [p for p in pts if p.flutter_hump]
    if humps:
        lines.append(f"hump flutter mode (it turns stable again) at {where(humps)}")
    return lines + mach_lines(pts, lambda those: f"at {where(those)}", aero_model, aero_mach)


def _sweep_table(result):
    """A rich table of a study's points: speeds with their Mach numbers, the flutter mode and
    the closest approach to instability ("margin"); a caption of where divergence/flutter
    vanish. Switched and near-neutral points are yellow."""
    from rich.table import Table
    from rich.text import Text

    from wingviz.text import format_int_list, plain

    s = getattr(result.study, "site", None)
    where = ("" if s is None else
             f" of element {format_int_list(s.elements)} {s.skin} plies {format_int_list(s.plies)}")
    label = result.study.column
    t = Table(title=Text(f"{plain(result.wing_name, cut=True)}: {label}{where}"),
              title_style="bold")
    for col in (label, "V_d m/s", "Mach", "V_f m/s", "Mach", "f_f Hz", "mode", "margin"):
        t.add_column(col, justify="right")

    def fmt(v, spec):
        return "[dim]none[/dim]" if v is None else format(v, spec)

    for p, switch in zip(result.points, result.mode_switches):
        if p.error is not None:
            t.add_row(f"{result.display_value(p):g}", "[red]failed[/red]", *[""] * 6)
            continue
        t.add_row(f"{result.display_value(p):g}", fmt(p.divergence_speed_m_s, ".2f"),
                  fmt(p.mach(p.divergence_speed_m_s), ".2f"), fmt(p.flutter_speed_m_s, ".2f"),
                  fmt(p.mach(p.flutter_speed_m_s), ".2f"), fmt(p.flutter_frequency_hz, ".3f"),
                  fmt(p.flutter_mode, "d"), fmt(p.margin, ".2g"),
                  style="yellow" if p.near_neutral or switch else None)
    missing = []
    for key, what in (("divergence_speed_m_s", "no divergence"), ("flutter_speed_m_s", "no flutter")):
        idx = [i + 1 for i, p in enumerate(result.points)
               if getattr(p, key) is None and p.error is None]
        if idx:
            missing.append(f"{what} at point{'s' if len(idx) > 1 else ''} {format_int_list(idx)}")
    if result.failed:
        missing.append(f"[red]{len(result.failed)} failed[/red]")
    t.caption = (f"{len(result.points)} points" + "".join(f" · {m}" for m in missing)
                 + " · margin: how far the branch closest to instability below V_f stays from it")
    return t


def _sweep_csv(result, path: str) -> None:
    """The JSON points as CSV: "none" where there is none, true/false for the flags."""
    from solver import study_json

    rows = study_json(result)["points"]
    study_csv(path, [c for c in rows[0] if c != "error"], rows)


@command()
def sweep(
    wing: str = typer.Argument(..., metavar="WING",
                               help="Wing file (TOML), or a sample name such as builtup_fsw."),
    rotate_plies: str = typer.Option(None, "--rotate-plies", metavar="START:STOP:STEP",
                                     help="Rotate every ply of every cover by a common angle (deg); "
                                          "STOP inclusive, 0:180:1 = 181 points."),
    # the example avoids ":top:", which rich's help renders as an emoji
    damage_site: str = typer.Option(None, "--damage", metavar="ELEMS:SKIN:PLIES",
                                    help="Damage study of these plies; SKIN is top or bottom, "
                                         "e.g. 1,3-5:bottom:2; levels from --fraction."),
    fraction: str = typer.Option(None, "--fraction", metavar="START:STOP:STEP",
                                 help="Stiffness fractions lost (0..1) for --damage, e.g. 0:1:0.1."),
    sweep_angle: str = typer.Option(None, "--sweep-angle", metavar="START:STOP:STEP",
                                    help="Sweep of every segment (deg, positive = tip aft)."),
    as_json: bool = typer.Option(False, "--json", help="Print the points as JSON on stdout."),
    csv_path: str = typer.Option(None, "--csv", help="Also write the points to this CSV file."),
    plot: str = typer.Option(None, "--plot", help="Also plot the speeds against the parameter "
                                                  "(.png, .svg or .pdf)."),
    workers: int = WORKERS_OPTION,
    scheduler: str = SCHEDULER_OPTION,
    dask_local: int = DASK_LOCAL_OPTION,
    checkpoint: str = CHECKPOINT_OPTION,
    resume: str = RESUME_OPTION,
) -> None:
    """Divergence and flutter against ply rotation, damage level or sweep angle (one study).
    Exit code 1 when the analysis of a point failed (the other points are all reported)."""
    import math

    from solver import (
        DamageLevel,
        DamageSite,
        PlyRotation,
        SweepAngle,
        study_json,
    )
    from solver.studies.checkpoint import run_recorded
    from solver.studies.study import Study, check_study
    from wingviz.text import markup

    chosen = [o for o, v in (("--rotate-plies", rotate_plies), ("--damage", damage_site),
                             ("--sweep-angle", sweep_angle)) if v is not None]
    if len(chosen) != 1:
        refuse("give exactly one study: --rotate-plies, --damage (with --fraction) or --sweep-angle"
               + (f" (got {', '.join(chosen)})" if chosen else ""))
    if (damage_site is None) != (fraction is None):
        refuse("--damage and --fraction go together: --damage ELEMS:SKIN:PLIES --fraction START:STOP:STEP")
    plot_path(plot)
    saved = study_checkpoint(checkpoint, resume)
    chosen_study: Study
    if rotate_plies is not None:
        chosen_study = PlyRotation()
        values = [math.radians(v) for v in _sweep_range(rotate_plies, "--rotate-plies")]
    elif sweep_angle is not None:
        chosen_study = SweepAngle()
        values = [math.radians(v) for v in _sweep_range(sweep_angle, "--sweep-angle")]
    else:
        values = _sweep_range(fraction, "--fraction")
        parts = damage_site.split(":")
        if len(parts) != 3:
            refuse(f"--damage: expected ELEMS:SKIN:PLIES (e.g. 5:top:1-10), not {damage_site!r}")
        skin = parts[1].strip()
        chosen_study = DamageLevel(DamageSite(tuple(int_list(parts[0], "--damage elements")), skin,
                                              tuple(int_list(parts[2], "--damage plies"))))
    backend = study_executor(workers, scheduler, dask_local)   # checked now, run later
    csv_folder(csv_path)
    path = wing_path(wing)
    model = load_wing(path)
    try:
        check_study(model, chosen_study, values)
    except ValueError as err:
        refuse(f"{path}: {chosen[0]}: {err}")
    recorded = open_checkpoint(saved, model, chosen_study, values)
    result = run_with_progress(
        "sweep", f"{markup(model.name)}: {chosen_study.column.rstrip(' °')}", len(values),
        backend, recorded, lambda executor, progress, recorder: run_recorded(
            model, chosen_study, values, recorder, executor=executor, progress=progress))

    def draw(plot_file: str) -> None:
        import dataclasses

        from wingviz.plots import sweep_plot

        good = tuple(p for p in result.points if p.error is None)   # failed: not plotted
        sweep_plot(dataclasses.replace(result, points=good) if good else result, plot_file,
                   aero=(model.aero.model, model.flow.mach))

    def table():
        return with_notes(_sweep_table(result),
                          _sweep_flags(result, model.aero.model, model.flow.mach))

    report(csv_path=csv_path, write_csv=lambda f: _sweep_csv(result, f), plot=plot, draw=draw,
           as_json=as_json, document=lambda: study_json(result), table=table)
    report_failures(len(result.failed), len(values), "points", as_json)
