"""``wingviz tolerance``: the damage-tolerance map (:mod:`solver.studies.tolerance`), every
ply of the chosen covers and elements lost in turn, ranked worst first."""
from __future__ import annotations

import typer

from wingviz.cli.common import (
    CHECKPOINT_OPTION,
    DASK_LOCAL_OPTION,
    RESUME_OPTION,
    SCHEDULER_OPTION,
    WORKERS_OPTION,
    check_backend,
    command,
    counted,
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

CSV_COLUMNS = ("rank", "element", "skin", "ply", "fraction", "divergence_speed_m_s",
               "flutter_speed_m_s", "critical", "flutter_mode", "flutter_hump", "margin", "loss")


def tolerance_table(m, count: int | None = None):
    """A rich table of the map's sites worst first (``count`` of them; None: all): V_d, V_f,
    which is critical, the flutter mode, hump flag, damping margin, and the loss [%]."""
    from rich import box
    from rich.table import Table
    from rich.text import Text

    from wingviz.text import plain

    ranked = m.ranked()
    shown = ranked if count is None else ranked[:count]
    t = Table(title=Text(f"{plain(m.wing_name, cut=True)}: damage tolerance, each ply "
                         f"{m.fraction:.0%} lost"), title_style="bold", box=box.SIMPLE_HEAD,
              pad_edge=False, collapse_padding=True)
    for col in ("#", "elem", "skin", "ply", "V_d m/s", "V_f m/s", "crit", "mode", "hump",
                "margin", "loss %"):
        t.add_column(col, justify="left" if col in ("skin", "crit") else "right", no_wrap=True)
    i = m.intact

    def fmt(v, spec):
        return "[dim]none[/dim]" if v is None else format(v, spec)

    for n, r in enumerate(shown, 1):
        p = r.point
        t.add_row(str(n), str(r.site.element), r.site.skin, str(r.site.ply),
                  fmt(p.divergence_speed_m_s, ".2f"), fmt(p.flutter_speed_m_s, ".2f"),
                  {"divergence": "V_d", "flutter": "V_f"}.get(r.critical or "", "[dim]none[/dim]"),
                  fmt(p.flutter_mode, "d"), "yes" if p.flutter_hump else "",
                  fmt(p.margin, ".2g"), f"{100 * (r.loss or 0.0):.3f}",
                  style="yellow" if p.near_neutral or p.flutter_hump else None)
    for r in m.failed:
        t.add_row("", str(r.site.element), r.site.skin, str(r.site.ply),
                  *["[red]failed[/red]"] + [""] * 6, style="red")
    t.caption = (f"intact: V_d {fmt(i.divergence_speed_m_s, '.2f')} m/s, V_f "
                 f"{fmt(i.flutter_speed_m_s, '.2f')} m/s · {len(shown)} of {len(ranked)} sites · "
                 + (f"[red]{len(m.failed)} failed[/red] (their errors: --json) · " if m.failed else "")
                 +
                 f"loss: of min(V_d, V_f) against intact, none in range counted as "
                 f"{m.top_m_s:g} m/s · margin: of the branch closest to instability below V_f")
    return t


def _mach_notes(m, wing) -> list[str]:
    """The Mach notes (:func:`~wingviz.cli.common.mach_lines`) of the intact wing and the
    ranked sites of the map ``m`` of ``wing``."""
    sites = [s.point for s in m.ranked()]
    return mach_lines([m.intact, *sites], counted(m.intact, "intact wing", "sites", len(sites)),
                      wing.aero.model, wing.flow.mach)


def _write_csv(m, path: str) -> None:
    from solver.io.results import tolerance_json

    study_csv(path, CSV_COLUMNS, sorted(tolerance_json(m)["sites"],
                                        key=lambda row: row["rank"] or len(m.sites) + 1))


def parse_skins(text: str) -> tuple[str, ...]:
    from solver.studies.tolerance import SKIN_GROUPS

    names = tuple(s.strip() for s in text.split(",") if s.strip())
    for s in names:
        if s not in SKIN_GROUPS:
            refuse(f"--skins: unknown skin {s!r}; choose from {', '.join(SKIN_GROUPS)}")
    if not names:
        refuse("--skins: name at least one of top, bottom, webs")
    return names


def compute_map(model, path, skins=("top", "bottom"), elements=None, fraction: float = 1.0, *,
                workers: int | None = None, scheduler: str | None = None,
                dask_local: int | None = None, saved=None):
    """The tolerance map of ``model`` (read from ``path``) under a progress bar, where the
    backend options put it (:func:`~wingviz.cli.common.study_executor`) and recording the
    checkpoint ``saved`` (:func:`~wingviz.cli.common.study_checkpoint`) names; bad sites
    refused with their option."""
    from solver.rules import ModelError
    from solver.studies.tolerance import PlyLoss, ply_sites, tolerance_map
    from wingviz.text import markup

    try:
        sites = ply_sites(model, skins, elements)
    except ModelError as err:
        option = "--skins" if err.key.startswith("skins") else "--elements"
        refuse(f"{path}: {option}: {err.message}")
    backend = study_executor(workers, scheduler, dask_local)
    checkpoint = open_checkpoint(saved, model, PlyLoss(sites, fraction),
                                 [float(i) for i in range(len(sites))])
    return run_with_progress(
        "tolerance", f"{markup(model.name)}: ply sites", len(sites), backend, checkpoint,
        lambda executor, progress, recorder: tolerance_map(
            model, skins, elements, fraction, executor=executor, progress=progress,
            recorder=recorder))


@command()
def tolerance(
    wing: str = typer.Argument(..., metavar="WING",
                               help="Wing file (TOML), or a sample name such as builtup_fsw."),
    fraction: float = typer.Option(1.0, "--fraction", metavar="F",
                                   help="Fraction of each ply's stiffness lost, 0 < F <= 1."),
    skins: str = typer.Option("top,bottom", "--skins",
                              help="Laminates to map: top, bottom, webs (every web) or web1..web4."),
    elements: str = typer.Option(None, "--elements", metavar="RANGE",
                                 help="Elements to map, e.g. 1-3,6 (default: every element)."),
    top: int = typer.Option(None, "--top", help="Show only the N worst sites in the table."),
    as_json: bool = typer.Option(False, "--json", help="Print the map as JSON on stdout."),
    csv_path: str = typer.Option(None, "--csv", help="Also write the ranked sites to this CSV file."),
    plot: str = typer.Option(None, "--plot",
                             help="Also draw a heat map per cover (.png, .svg or .pdf)."),
    workers: int = WORKERS_OPTION,
    scheduler: str = SCHEDULER_OPTION,
    dask_local: int = DASK_LOCAL_OPTION,
    checkpoint: str = CHECKPOINT_OPTION,
    resume: str = RESUME_OPTION,
) -> None:
    """Damage-tolerance map: every ply of every chosen element and cover lost in turn, ranked.
    Exit code 1 when the analysis of a site failed (the other sites are all reported)."""
    from solver.io.results import tolerance_json

    if not 0.0 < fraction <= 1.0:
        refuse(f"--fraction: must be in (0, 1] (the fraction of a ply's stiffness lost), not {fraction:g}")
    if top is not None and top < 1:
        refuse(f"--top: must be at least 1, not {top}")
    chosen_skins = parse_skins(skins)
    chosen = None if elements is None else int_list(elements, "--elements")
    plot_path(plot)
    csv_folder(csv_path)
    check_backend(workers, scheduler, dask_local)           # bad options refused before any work
    saved = study_checkpoint(checkpoint, resume)
    path = wing_path(wing)
    model = load_wing(path)
    m = compute_map(model, path, chosen_skins, chosen, fraction, workers=workers,
                    scheduler=scheduler, dask_local=dask_local, saved=saved)
    from wingviz.plots import tolerance_plot

    report(csv_path=csv_path, write_csv=lambda f: _write_csv(m, f), plot=plot,
           draw=lambda f: tolerance_plot(m, f), as_json=as_json,
           document=lambda: tolerance_json(m),
           table=lambda: with_notes(tolerance_table(m, top), _mach_notes(m, model)))
    report_failures(len(m.failed), len(m.sites), "sites", as_json)
