"""``wingviz optimize``: tailoring a layup with analytic gradients (:mod:`solver.design`); the
optimised wing is written through the editor's comment-keeping safe save."""
from __future__ import annotations

import typer

from wingviz.cli.common import (
    DASK_LOCAL_OPTION,
    SCHEDULER_OPTION,
    WORKERS_OPTION,
    app,
    refuse,
    study_executor,
    wing_path,
)
from wingviz.cli.running import quiet_after_a_stop, stopping

VARY = ("rotation", "segment-angles", "ply-angles", "thicknesses")
_VARY = typer.Option(..., "--vary", help="rotation, segment-angles, ply-angles or thicknesses "
                     "(repeat to vary ply angles and thicknesses).")
_CONSTRAINT = typer.Option([], "--constraint", metavar="Q<=V",
                           help="mass<=KG, divergence>=M/S, flutter>=M/S (repeat).")


def _pair(text: str, option: str, positive: bool = False) -> tuple[float, float]:
    """``LO:HI`` -> (LO, HI), finite, LO < HI (and > 0 when ``positive``)."""
    import math

    parts = text.split(":")
    try:
        lo, hi = (float(p) for p in parts)
    except ValueError:
        refuse(f"{option}: expected LO:HI with two numbers, not {text!r}")
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi) or (positive and lo <= 0):
        refuse(f"{option}: {text!r} must have LO < HI" + (" and LO > 0" if positive else ""))
    return lo, hi


def _variables(doc, vary: list[str], group: str, angle_bounds, thickness_bounds, balanced,
               symmetric):
    """The design space of the options (ModelError saying what is wrong)."""
    import math

    from solver.design import (
        DesignSpace,
        cover_groups,
        ply_variables,
        rotation,
        segment_rotations,
        separate_elements,
    )
    from wingviz.editor.document import laminate_users

    plies = [v for v in vary if v in ("ply-angles", "thicknesses")]
    wing = separate_elements(doc.wing) if plies and group == "element" else doc.wing
    bounds = None if angle_bounds is None else (math.radians(angle_bounds[0]),
                                                math.radians(angle_bounds[1]))
    rot = (0.0, math.pi) if bounds is None else bounds
    variables: tuple = ()
    if "rotation" in vary:
        variables = (rotation(wing, *rot),)
    elif "segment-angles" in vary:
        variables = segment_rotations(wing, *rot)
    groups = cover_groups(wing, group, laminate_users(doc.view)) if plies else []
    for kind in plies:
        variables += ply_variables(
            wing, "angle" if kind == "ply-angles" else "thickness", groups,
            bounds=bounds,
            factors=thickness_bounds, balanced=balanced, symmetric=symmetric)
    return DesignSpace(wing, variables)


def _header(source: str, result) -> str:
    """Comment lines for the top of the optimised file (printable characters only)."""
    p = result.problem
    what = {"min-speed": "min(V_d, V_f)", "flutter-speed": "V_f",
            "divergence-speed": "V_d"}[p.objective]
    b = result.best

    def clean(text: str) -> str:
        return "".join(c if c.isprintable() else "?" for c in text)

    def speed(v):
        return "none in range" if v is None else f"{v:.2f} m/s"

    lines = [f"Optimised by `wingviz optimize` from {clean(source)}: maximise {what} over "
             f"{p.space.n} variable{'s' if p.space.n != 1 else ''}"
             + (f" ({', '.join(str(c) for c in p.constraints)})" if p.constraints else "") + ".",
             f"Objective {b.objective_m_s:.3f} m/s (the original: "
             f"{result.initial.objective_m_s:.3f} m/s); V_d {speed(b.divergence_m_s)}, V_f "
             f"{speed(b.flutter_m_s)}, mass {b.mass_kg:.3f} kg."]
    return "".join(f"# {line}\n" for line in lines) + "#\n"


def _json(result, out: str, reanalysed: float) -> dict:
    import math

    space, b = result.problem.space, result.best
    variables = {}
    for v, value in zip(space.variables, b.x):
        key = f"{v.name}_{'deg' if v.is_angle else 'm'}"
        variables[key] = math.degrees(float(value)) if v.is_angle else float(value)
    return {"objective_m_s": b.objective_m_s, "variables": variables,
            "iterations": result.iterations, "converged": result.converged,
            "objective": result.problem.objective,
            "initial_objective_m_s": result.initial.objective_m_s,
            "divergence_speed_m_s": b.divergence_m_s, "flutter_speed_m_s": b.flutter_m_s,
            "mass_kg": b.mass_kg, "feasible": b.feasible, "evaluations": result.evaluations,
            "wall_time_s": result.wall_time_s, "out": out, "reanalysed_objective_m_s": reanalysed}


@app.command()
def optimize(
    wing: str = typer.Argument(..., help="Wing file (TOML), or a sample name such as builtup_fsw."),
    vary: list[str] = _VARY,
    objective: str = typer.Option("min-speed", "--objective",
                                  help="min-speed (max min(V_d, V_f)), flutter-speed or "
                                       "divergence-speed."),
    constraint: list[str] = _CONSTRAINT,
    group: str = typer.Option("segment", "--group",
                              help="How ply variables are shared: segment, element, laminate "
                                   "(named laminates) or wing."),
    angle_bounds: str = typer.Option(None, "--angle-bounds", metavar="LO:HI",
                                     help="Degrees. Rotations: default 0:180; ply angles: "
                                          "default each ply's angle ±90."),
    thickness_bounds: str = typer.Option("0.5:2", "--thickness-bounds", metavar="LO:HI",
                                         help="Factors of each ply's thickness."),
    balanced: bool = typer.Option(False, "--balanced", help="Keep ±θ pairs balanced."),
    symmetric: bool = typer.Option(False, "--symmetric", help="Keep laminates symmetric."),
    scan_step: float = typer.Option(1.0, "--scan-step", help="Degrees between scan points."),
    samples: int = typer.Option(None, "--samples",
                                help="Random designs in the scan (default 0 for one variable, "
                                     "16 otherwise)."),
    starts: int = typer.Option(3, "--starts", help="Gradient runs from the best scan points."),
    max_iterations: int = typer.Option(100, "--max-iterations", help="SLSQP iterations per run."),
    workers: int = WORKERS_OPTION,
    scheduler: str = SCHEDULER_OPTION,
    dask_local: int = DASK_LOCAL_OPTION,
    out: str = typer.Option(..., "--out", help="The optimised wing, a new TOML file."),
    plot: str = typer.Option(None, "--plot", help="The convergence plot (PNG; default: "
                             "NEW.convergence.png beside NEW.toml)."),
    no_plot: bool = typer.Option(False, "--no-plot", help="Write no convergence plot."),
    as_json: bool = typer.Option(False, "--json", help="Print the result as JSON on stdout."),
) -> None:
    """Tailor the layup: maximise a speed with a scan, then SLSQP on the analytic gradients."""
    import json
    import math
    from pathlib import Path

    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from solver import ModelError, WingFileError, analyze, parse_wing
    from solver.design import OBJECTIVES, Constraint, OptimizationError, Problem, objective_value
    from solver.design import optimize as run_optimizer
    from solver.design.variables import GROUPINGS
    from wingviz.editor.design import design_edit
    from wingviz.editor.document import EditError, WingDoc
    from wingviz.editor.safe_save import atomic_save

    bad = [v for v in vary if v not in VARY]
    if bad:
        refuse(f"--vary: {bad[0]!r} is not one of {', '.join(VARY)}")
    if len(set(vary)) != len(vary):
        refuse("--vary: each kind at most once")
    whole = [v for v in vary if v in ("rotation", "segment-angles")]
    if whole and len(vary) > 1:
        refuse(f"--vary {whole[0]} is a variable set of its own; combine only ply-angles and "
               "thicknesses")
    if (balanced or symmetric) and whole:
        refuse("--balanced and --symmetric tie plies of ply-angles and thicknesses; a rotation "
               "moves every ply alike")
    if objective not in OBJECTIVES:
        refuse(f"--objective: must be one of {', '.join(OBJECTIVES)}, not {objective!r}")
    if group not in GROUPINGS:
        refuse(f"--group: must be one of {', '.join(GROUPINGS)}, not {group!r}")
    try:
        constraints = tuple(Constraint.parse(c) for c in constraint)
    except ValueError as err:
        refuse(f"--constraint: {err}")
    angles = None if angle_bounds is None else _pair(angle_bounds, "--angle-bounds")
    factors = _pair(thickness_bounds, "--thickness-bounds", positive=True)
    if not (math.isfinite(scan_step) and 0 < scan_step <= 90):
        refuse(f"--scan-step: must be between 0 and 90 degrees, not {scan_step:g}")
    for option, value, least in (("--samples", samples, 0), ("--starts", starts, 1),
                                 ("--max-iterations", max_iterations, 1)):
        if value is not None and value < least:
            refuse(f"{option}: must be at least {least}, not {value}")
    if not out.lower().endswith(".toml"):
        refuse(f"--out: must name a .toml file, not {out!r}")
    if plot and no_plot:
        refuse("--plot and --no-plot exclude each other")
    if plot is None and not no_plot:
        plot = str(Path(out).with_name(Path(out).stem + ".convergence.png"))
    if plot and not plot.lower().endswith(".png"):
        refuse(f"--plot: must name a .png file, not {plot!r}")
    for option, target in (("--out", out), ("--plot", plot)):
        if target and not Path(target).resolve().parent.is_dir():
            refuse(f"{option}: the folder of {target!r} does not exist")
    backend = study_executor(workers, scheduler, dask_local)
    try:
        path = wing_path(wing)
        doc = WingDoc.load(path)
    except WingFileError as err:
        refuse(str(err))
    if Path(out).resolve() == Path(path).resolve():
        refuse("--out: must differ from WING (the optimised wing is written as a new file)")
    try:
        space = _variables(doc, vary, group, angles, factors, balanced, symmetric)
        problem = Problem(space, objective, constraints)
    except ModelError as err:
        refuse(f"{path}: {err}")

    err_console = Console(stderr=True)
    labels = {"scan": "scan", "gradient": "gradient runs"}
    try:
        with stopping("optimize"), backend as executor, quiet_after_a_stop(), \
                Progress(TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
                         TimeElapsedColumn(), console=err_console, transient=True) as bar:
            tasks: dict[str, object] = {}

            def progress(stage: str, done: int, total: int) -> None:
                if stage not in tasks:
                    tasks[stage] = bar.add_task(f"{labels[stage]}", total=total)
                bar.update(tasks[stage], completed=done)   # type: ignore[arg-type]

            result = run_optimizer(problem, scan_step=math.radians(scan_step), samples=samples,
                                   starts=starts, max_iterations=max_iterations,
                                   executor=executor, progress=progress)
    except OptimizationError as err:
        refuse(f"{path}: {err}")
    try:
        doc.apply(design_edit(space, result.best.x))
    except EditError as err:
        refuse(f"{path}: the optimised design cannot be written: {err}")
    text = _header(Path(path).name, result) + doc.text
    reanalysed = objective_value(problem, analyze(parse_wing(text, out)))
    try:
        atomic_save(out, text)
        if plot:
            from wingviz.plots import convergence_plot

            convergence_plot(result, plot)
    except OSError as err:
        refuse(f"cannot write {err.filename}: {err.strerror}")
    agree = abs(reanalysed - result.best.objective_m_s) <= 1e-6 * result.best.objective_m_s
    check = (f"{out} re-analysed: {reanalysed:.3f} m/s"
             + ("" if agree else f" (the optimiser's {result.best.objective_m_s:.3f} m/s: "
                                 "the file's rounding moved it)"))
    written = [f"optimised wing written to {out}"] + ([f"plot written to {plot}"] if plot else [])
    if as_json:
        typer.echo(json.dumps(_json(result, out, reanalysed), indent=2))
        for line in written + [check] + [f"note: {n}" for n in result.notes]:
            err_console.print(line, markup=False, highlight=False, soft_wrap=True)
        return
    from wingviz.console import design_table, history_table, optimization_panel

    console = Console()
    for k, run in enumerate(result.runs):
        console.print(history_table(run, f"Gradient run {k + 1} of {len(result.runs)}"))
    console.print(design_table(space, space.x0, result.best.x))
    console.print(optimization_panel(result))
    for line in written + [check]:
        console.print(line, markup=False, highlight=False, soft_wrap=True)

