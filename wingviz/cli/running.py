"""Running a study from the command line: on the executor the backend options give, under
a progress bar on stderr, recording a checkpoint when asked; Ctrl-C and SIGTERM stop it (and
its workers), saying what was kept; failed points reported with exit code 1."""
from __future__ import annotations

import contextlib
import logging
from collections.abc import Callable, Iterator
from typing import TypeVar

from wingviz.cli.common import refuse, say

T = TypeVar("T")


def run_with_progress(command: str, description: str, total: int, backend, checkpoint,
                      work: Callable[..., T]) -> T:
    """``work(executor, progress, recorder)`` in the ``backend`` context (from
    :func:`~wingviz.cli.common.study_executor`) under a progress bar of ``total`` points;
    ``recorder`` gives ``checkpoint`` (opened beforehand by
    :func:`~wingviz.cli.common.open_checkpoint`, or None), closed at the end. A stop says
    that ``command`` stopped and what was kept (:func:`stopping`)."""
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    def kept() -> str:
        return ("nothing written" if checkpoint is None else
                f"the finished points are in {checkpoint.path}: --resume {checkpoint.path} continues")

    try:
        with stopping(command, kept), backend as executor, quiet_after_a_stop(), Progress(
                TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
                TimeElapsedColumn(), console=Console(stderr=True), transient=True) as bar:
            task = bar.add_task(description, total=total)
            return work(executor, lambda done, _total: bar.update(task, completed=done),
                        None if checkpoint is None else checkpoint.recorder)
    finally:
        if checkpoint is not None:
            checkpoint.close()


@contextlib.contextmanager
def stopping(command: str, kept: Callable[[], str] = lambda: "nothing written"
             ) -> Iterator[None]:
    """The block with SIGTERM raising :class:`~solver.studies.executor.Terminated`; a stop
    (Ctrl-C: exit 130, SIGTERM: 143), once the contexts within it have closed (the workers
    ended), says on stderr that ``command`` stopped and ``kept()``: one line."""
    from solver.studies.executor import Terminated, stopping_on_sigterm

    try:
        with stopping_on_sigterm():
            yield
    except (KeyboardInterrupt, Terminated) as stop:
        signal_name = "SIGTERM" if isinstance(stop, Terminated) else "Ctrl-C"
        say(f"wingviz: {command} stopped ({signal_name}); {kept()}", err=True)
        raise SystemExit(143 if isinstance(stop, Terminated) else 130) from None


@contextlib.contextmanager
def quiet_after_a_stop() -> Iterator[None]:
    """Within a backend's block (so before it is torn down): after a stop (Ctrl-C, SIGTERM)
    the command only ends, with its stop line, so what the teardown logs is not shown (Dask
    logs the errors of the operations the stop cut short, a scatter under way, say)."""
    from solver.studies.executor import Terminated

    try:
        yield
    except (KeyboardInterrupt, Terminated):
        logging.disable(logging.CRITICAL)
        raise


def report_failures(failed: int, total: int, what: str, as_json: bool) -> None:
    """Exit 1, saying so on stderr, when ``failed`` of ``total`` ``what`` (e.g. "points")
    could not be analysed (the others are complete and already shown)."""
    if failed:
        say(f"wingviz: the analysis failed at {failed} of {total} {what} ("
            + ('their "error" in the JSON says why' if as_json else "the notes say why")
            + f"; the other {what} are complete)", err=True)
        raise SystemExit(1)


def csv_folder(path: str | None) -> None:
    """Refuse a ``--csv`` file in a folder that does not exist."""
    from pathlib import Path

    if path and not Path(path).resolve().parent.is_dir():
        refuse(f"--csv: the folder of {path!r} does not exist")


def csv_cell(value) -> str:
    """A CSV cell of a study: "none" for None, true/false, repr of numbers."""
    return "none" if value is None else str(value).lower() if isinstance(value, bool) else (
        repr(value) if isinstance(value, float) else str(value))


def study_csv(path: str, columns, rows) -> None:
    """A study's JSON ``rows`` (dicts) as CSV ``columns`` (:func:`csv_cell` cells), with an
    ``error`` column (the failed rows' reasons, as text) when any row failed."""
    import csv

    rows = list(rows)
    columns = list(columns) + (["error"] if any("error" in row for row in rows) else [])
    with open(path, "w", newline="", encoding="utf-8") as fh:
        writer = csv.writer(fh)
        writer.writerow(columns)
        for row in rows:
            writer.writerow([row.get(c, "") if c == "error" else csv_cell(row[c]) for c in columns])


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
