"""The ``wingviz`` command line (typer). Exit codes: 0 ok, 2 bad input, 1 internal error.

One module per group of commands; :mod:`wingviz.cli.common` holds what they share.
"""
from __future__ import annotations

from wingviz.cli import analyze, cache, edit, optimize, robust, study, tolerance, view  # noqa: F401  (they add their commands)
from wingviz.cli.common import app, print_warnings, refuse

__all__ = ["app", "main"]


def main() -> None:
    """Console entry point: typer handles usage errors (exit 2) and ``typer.Exit``; a wing
    file or model error (:class:`~solver.rules.ModelError`) prints one clear line (after any
    unit-slip warnings of the file) and exits 2, with no traceback."""
    from solver import WingFileError, limit_blas_threads
    from solver.rules import ModelError

    limit_blas_threads()
    try:
        app()
    except ModelError as err:
        if isinstance(err, WingFileError):
            print_warnings(err.path or "", err.warnings, err.key)
        refuse(str(err))
    except MemoryError:
        refuse("out of memory: this analysis needs more than the process may allocate (free "
               "memory, or its limit: ulimit -v); use fewer elements or modes")


