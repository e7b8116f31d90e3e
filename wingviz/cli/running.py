"""Running a study from the command line: a progress bar on stderr, the executor for
``--workers``, Ctrl-C and SIGTERM stopping it (and its workers) with nothing written."""
from __future__ import annotations

import os
from collections.abc import Callable
from typing import TypeVar

from wingviz.cli.common import refuse, say

T = TypeVar("T")


def executor_for(workers: int | None, points: int):
    """The executor of ``--workers`` (default: every CPU for 16 points or more, as ``sweep``)."""
    from solver.studies.executor import local

    if workers is not None and workers < 1:
        refuse(f"--workers: must be at least 1, not {workers}")
    return local(workers or ((os.cpu_count() or 1) if points >= 16 else 1))


def with_progress(command: str, description: str, total: int,
                  work: Callable[[Callable[[int, int], None]], T]) -> T:
    """``work(progress)`` under a progress bar of ``total`` points; a stop (Ctrl-C: exit 130,
    SIGTERM: 143) says that ``command`` stopped and that nothing was written."""
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from solver.studies.executor import Terminated, stopping_on_sigterm

    try:
        with stopping_on_sigterm(), Progress(
                TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
                TimeElapsedColumn(), console=Console(stderr=True), transient=True) as bar:
            task = bar.add_task(description, total=total)
            return work(lambda done, _total: bar.update(task, completed=done))
    except (KeyboardInterrupt, Terminated) as stop:
        signal_name = "SIGTERM" if isinstance(stop, Terminated) else "Ctrl-C"
        say(f"wingviz: {command} stopped ({signal_name}); nothing written", err=True)
        raise SystemExit(143 if isinstance(stop, Terminated) else 130) from None


def csv_folder(path: str | None) -> None:
    """Refuse a ``--csv`` file in a folder that does not exist."""
    from pathlib import Path

    if path and not Path(path).resolve().parent.is_dir():
        refuse(f"--csv: the folder of {path!r} does not exist")


def csv_cell(value) -> str:
    """A CSV cell as ``sweep`` writes them: "none" for None, true/false, repr of numbers."""
    return "none" if value is None else str(value).lower() if isinstance(value, bool) else (
        repr(value) if isinstance(value, float) else str(value))


def report(*, csv_path: str | None, write_csv: Callable[[str], None], plot: str | None,
           draw: Callable[[str], object], as_json: bool, document: Callable[[], dict],
           table: Callable[[], object]) -> None:
    """A study's outputs: the CSV and the plot first (an unwritable file refused), then the
    JSON on stdout (the "written" lines on stderr, so stdout stays pure JSON) or the table."""
    import json

    out = []
    try:
        if csv_path:
            write_csv(csv_path)
            out.append(f"CSV written to {csv_path}")
        if plot:
            draw(plot)
            out.append(f"plot written to {plot}")
    except OSError as err:
        refuse(f"cannot write {err.filename}: {err.strerror}")
    if as_json:
        import typer

        typer.echo(json.dumps(document(), indent=2))
    else:
        from rich.console import Console

        Console().print(table())
    for line in out:
        say(line, err=as_json)
