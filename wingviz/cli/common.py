"""What every command shares: the typer app and its command class, ``--version``, wing
arguments (read with their unit-slip warnings), plot paths, bad-input exits."""
from __future__ import annotations

from typing import NoReturn

import typer
from typer.core import TyperCommand, TyperGroup, TyperOption


def _bare_flags(command, ctx) -> None:
    """Show the on/off flags of ``command`` bare in its help (``--json``, not ``--json <bool>``)."""
    for param in command.get_params(ctx):
        if isinstance(param, TyperOption) and param.is_bool_flag and param.metavar is None:
            param.metavar = ""


class Command(TyperCommand):
    """A wingviz command: its help shows on/off flags bare."""

    def format_help(self, ctx, formatter) -> None:
        _bare_flags(self, ctx)
        super().format_help(ctx, formatter)


class Group(TyperGroup):
    """The ``wingviz`` command group: its help shows on/off flags bare."""

    def format_help(self, ctx, formatter) -> None:
        _bare_flags(self, ctx)
        super().format_help(ctx, formatter)


app = typer.Typer(add_completion=False, no_args_is_help=True, cls=Group,
                  help="Aeroelastic analysis of composite wings.")


def command(*args, **kwargs):
    """``app.command`` with the wingviz :class:`Command` class."""
    return app.command(*args, cls=Command, **kwargs)


def version() -> str:
    """The installed wingviz version ("unknown" when it is not installed)."""
    from importlib.metadata import PackageNotFoundError
    from importlib.metadata import version as installed

    try:
        return installed("wingviz")
    except PackageNotFoundError:
        return "unknown"


def _print_version(value: bool) -> None:
    if value:
        import platform

        typer.echo(f"wingviz {version()} (Python {platform.python_version()})")
        raise typer.Exit()


@app.callback()
def _options(show_version: bool = typer.Option(
        False, "--version", is_eager=True, callback=_print_version,
        help="Print the version and exit.")) -> None:
    """Aeroelastic analysis of composite wings."""


def wing_path(wing: str | None):
    """A wing file argument: a path, a sample name (e.g. ``goland``), or None = the default."""
    from pathlib import Path

    from wingviz.samples import default_wing_path, find_sample

    if wing is None:
        return default_wing_path()
    path = Path(wing)
    return path if path.exists() or path.suffix else find_sample(wing)


def edit_path(wing: str):
    """A wing file to edit in place: a path, never a bundled sample (named, or its file)."""
    from pathlib import Path

    from wingviz.samples import bundled_sample

    path = Path(wing)
    sample = bundled_sample(wing)
    if sample is not None:
        refuse(f"{wing}: a bundled sample wing cannot be edited in place; copy it first: "
               f"cp {sample} {sample.name}, then edit {sample.name}")
    return path


def load_wing(path):
    """The wing file at ``path``, its unit-slip warnings printed to stderr; an invalid file
    is refused (its warnings first: they may be the cause)."""
    return checked_wing(path).wing


def checked_wing(path):
    """:func:`solver.io.wingfile.check_wing` of ``path``, its warnings printed to stderr;
    an invalid file is refused (its warnings first: they may be the cause)."""
    from solver.io.wingfile import WingFileError, check_wing

    try:
        checked = check_wing(path)
    except WingFileError as err:
        print_warnings(err.path or "", err.warnings, err.key)
        refuse(str(err))
    print_warnings(path, checked.warnings)
    return checked


def print_warnings(path, warnings, refused: str = "") -> None:
    """One ``warning: FILE: KEY: ...`` line on stderr per unit-slip warning, but for the key
    whose error is ``refused`` (its error already says what is wrong)."""
    prefix = f"{path}: " if str(path) else ""
    for w in warnings:
        if refused and w.key == refused:
            continue
        say(f"warning: {prefix}{w}", err=True)


def plot_path(plot: str | None, option: str = "--plot") -> None:
    """Refuse a plot file of a format the plots cannot write, or in a missing folder."""
    if not plot:
        return
    from pathlib import Path

    from wingviz.plots import plot_format

    try:
        plot_format(plot)
    except ValueError as err:
        refuse(f"{option}: {err}")
    if not Path(plot).resolve().parent.is_dir():
        refuse(f"{option}: the folder of {plot!r} does not exist")


def refuse(message: str) -> NoReturn:
    """Bad input: one line on stderr (terminal-safe: :func:`wingviz.text.plain`), exit code 2,
    no traceback."""
    from wingviz.text import plain

    typer.echo(f"error: {plain(message)}", err=True)
    raise SystemExit(2)


def with_notes(table, lines):
    """``table`` (a rich renderable) with ``lines`` beneath it as yellow ``note:`` lines
    (terminal-safe)."""
    from rich.console import Group
    from rich.text import Text

    from wingviz.text import plain

    return Group(table, *[Text(f"note: {plain(line)}", style="yellow") for line in lines])


def mach_lines(points, where, aero_model: str, aero_mach: float) -> list[str]:
    """For V_d and V_f of a study's ``points`` (StudyPoints), the analysis's validity rule
    (:func:`solver.stability.validity.mach_verdict`): the points whose speed is outside the
    theory, and those whose speed lies too far in Mach from the aerodynamics (``aero_model``
    computed at ``aero_mach``) for their compressibility, each line ending in
    ``where(those points)``."""
    from solver.stability.validity import (
        INCOMPRESSIBLE_MACH,
        OFF_DESIGN,
        OUTSIDE,
        SONIC_MACH,
        aero_text,
        mach_verdict,
    )

    lines = []
    for label, key in (("V_d", "divergence_speed_m_s"), ("V_f", "flutter_speed_m_s")):
        verdicts = [(p, "" if (m := p.mach(getattr(p, key))) is None else mach_verdict(m, aero_mach))
                    for p in points]
        beyond = [p for p, v in verdicts if v == OUTSIDE]
        off = [p for p, v in verdicts if v == OFF_DESIGN]
        if beyond:
            lines.append(f"{label} {OUTSIDE} (above Mach {SONIC_MACH:g}) {where(beyond)}")
        if off:
            lines.append(f"{label} at a Mach number more than {INCOMPRESSIBLE_MACH:g} from its "
                         f"aerodynamics' ({aero_text(aero_model, aero_mach)}): compressibility "
                         f"left out (wingviz analyze says how much), {where(off)}")
    return lines


def counted(reference, name: str, noun: str, total: int):
    """A ``where`` for :func:`mach_lines` over a study's ``reference`` point and its other
    ``total`` points: "for the {name} and 8 of {total} {noun}"."""
    def where(those) -> str:
        others = [p for p in those if p is not reference]
        parts = ([f"the {name}"] if len(others) < len(those) else []) + (
            [f"{len(others)} of {total} {noun}"] if others else [])
        return "for " + " and ".join(parts)

    return where


def say(message: str, err: bool = False) -> None:
    """One status line (paths and names in it made terminal-safe)."""
    from wingviz.text import plain

    typer.echo(plain(message), err=err)


def int_list(text: str, option: str) -> list[int]:
    from wingviz.text import InputError, parse_int_list

    try:
        return parse_int_list(text)
    except InputError as err:
        refuse(f"{option}: {err.message}")


# ----------------------------------------------------------------- where a study runs

SCHEDULER_ENV = "WINGVIZ_SCHEDULER"
"""The environment variable naming a Dask scheduler (as ``--scheduler`` does)."""

WORKERS_OPTION = typer.Option(None, "--workers", help="Local processes to use (default: every "
                              "CPU, once the first points show they pay).")

SCHEDULER_OPTION = typer.Option(None, "--scheduler", metavar="tcp://HOST:PORT",
                                help="Run on the Dask cluster of this scheduler (default: "
                                     f"${SCHEDULER_ENV}); needs the dask extra.")
DASK_LOCAL_OPTION = typer.Option(None, "--dask-local", metavar="N",
                                 help="Run on a Dask LocalCluster of N worker processes started "
                                      "here (its dashboard URL is printed on stderr).")
CHECKPOINT_OPTION = typer.Option(None, "--checkpoint", metavar="FILE",
                                 help="Append each finished point to this new JSON-lines file.")
RESUME_OPTION = typer.Option(None, "--resume", metavar="FILE",
                             help="Continue the checkpoint FILE: its points are not analysed "
                                  "again, new ones are appended (started if FILE is missing).")


def check_backend(workers: int | None, scheduler: str | None, dask_local: int | None
                  ) -> str | None:
    """Refuse at once (exit 2) backend options that cannot be used: a count below 1, more than
    one place to run, a cluster without Dask installed. Gives the scheduler the study goes to:
    ``--scheduler``, else ``$WINGVIZ_SCHEDULER`` unless ``--workers`` or ``--dask-local`` is
    given (None: local processes, or the ``--dask-local`` cluster)."""
    import os

    for option, value in (("--workers", workers), ("--dask-local", dask_local)):
        if value is not None and value < 1:
            refuse(f"{option}: must be at least 1, not {value}")
    given = [o for o, v in (("--workers", workers), ("--scheduler", scheduler),
                            ("--dask-local", dask_local)) if v is not None]
    if len(given) > 1:
        refuse(f"{' and '.join(given)} exclude each other: give one place to run the study")
    if not given and os.environ.get(SCHEDULER_ENV, "").strip():
        scheduler = os.environ[SCHEDULER_ENV].strip()
    if scheduler is not None or dask_local is not None:
        try:
            import wingviz.cluster  # noqa: F401  (the dask extra)
        except ImportError as err:
            refuse(f"{'--scheduler' if scheduler else '--dask-local'} needs Dask ({err}): "
                   'pip install "wingviz[dask]"')
    return scheduler


def study_executor(workers: int | None, scheduler: str | None, dask_local: int | None):
    """A context giving the executor the options ask for (:func:`check_backend`: bad ones are
    refused at once): a Dask cluster (the scheduler, or ``--dask-local N``: its dashboard URL
    printed on stderr), else ``workers`` local processes (default: every CPU, started only
    when the study's first chunks show they pay,
    :func:`~solver.studies.executor.default_executor`). An unusable cluster is refused when
    the context is entered (exit 2); a cluster started here ends with the block."""
    import contextlib

    from solver.studies.executor import default_executor, local

    scheduler = check_backend(workers, scheduler, dask_local)
    if scheduler is None and dask_local is None:
        return contextlib.nullcontext(local(workers) if workers else default_executor())
    return _dask_executor(scheduler, dask_local)


def _dask_executor(scheduler: str | None, dask_local: int | None):
    import contextlib

    from wingviz import cluster

    @contextlib.contextmanager
    def running():
        try:
            context = cluster.connect(scheduler) if scheduler else cluster.start_local(dask_local or 1)
            with context as executor:
                say(cluster.describe(executor.client), err=True)
                yield executor
        except cluster.ClusterError as err:
            refuse(str(err))

    return running()


def study_checkpoint(checkpoint: str | None, resume: str | None):
    """The checkpoint file the options name and whether it is resumed (None: no checkpoint);
    both options together, or a file in a missing folder, are refused."""
    from pathlib import Path

    if checkpoint is not None and resume is not None:
        refuse("--checkpoint starts a checkpoint and --resume continues one: give one of them")
    path = checkpoint if checkpoint is not None else resume
    if path is None:
        return None
    option = "--checkpoint" if checkpoint is not None else "--resume"
    if not Path(path).resolve().parent.is_dir():
        refuse(f"{option}: the folder of {path!r} does not exist")
    if Path(path).is_dir():
        refuse(f"{option}: {path!r} is a folder")
    return Path(path), resume is not None


def open_checkpoint(saved, wing, study, values):
    """The :class:`~solver.studies.checkpoint.Checkpoint` of :func:`study_checkpoint`'s
    ``saved`` for this study (None for none), opened before any work starts; one that
    cannot be used is refused (exit 2). Says on stderr what a resume starts from."""
    if saved is None:
        return None
    from solver.studies.checkpoint import Checkpoint, CheckpointError

    path, resume = saved
    existed = path.exists()
    try:
        checkpoint = Checkpoint.open(path, wing, study, values, resume)
    except CheckpointError as err:
        refuse(str(err))
    except OSError as err:
        refuse(f"cannot write {path}: {err.strerror}")
    if resume and not existed:
        say(f"wingviz: {path} did not exist: a new checkpoint is started", err=True)
    elif resume:
        say(f"wingviz: {len(checkpoint.done)} of {len(values)} points resumed from {path}",
            err=True)
    return checkpoint
