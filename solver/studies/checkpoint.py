"""Checkpoints: a study's finished points appended to a JSON-lines file as they come, so a
study stopped at any moment (a crash, Ctrl-C, even SIGKILL) resumes where it was.

The first line is the header: the format, the wing's name and the SHA-256 of its model (its
``repr``: every value the analysis reads), the study and the values. Each further line is
one point: its index into the values, its value and every field of its
:class:`~solver.studies.study.StudyPoint` (floats in JSON's shortest exact form, so a
resumed point is bit-identical to the one computed). Lines are written whole, then flushed
and fsynced, one batch per finished chunk; a torn last line (the process killed while
writing it) is dropped on resume. Failed points are not recorded: a resume tries them
again. A resume with another wing, study or values is refused (:class:`CheckpointError`).
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import os
from collections.abc import Callable, Sequence
from pathlib import Path

from solver.model import Wing
from solver.notes import Note
from solver.studies.executor import Executor
from solver.studies.study import Progress, Study, StudyPoint, StudyResult, run_study

FORMAT = "wingviz study checkpoint"
VERSION = 1


class CheckpointError(ValueError):
    """A checkpoint file that cannot be used: another study's, or not a checkpoint."""


def wing_hash(wing: Wing) -> str:
    """The SHA-256 (hex) of the wing model: equal for equal wings, whatever file they came from."""
    return hashlib.sha256(repr(wing).encode("utf-8")).hexdigest()


def header(wing: Wing, study: Study, values: Sequence[float]) -> dict:
    """What identifies a study: the checkpoint's first line."""
    return {"format": FORMAT, "version": VERSION, "wing": wing.name, "wing_sha256": wing_hash(wing),
            "study": study.kind, "study_repr": repr(study), "values": [float(v) for v in values]}


def point_json(index: int, point: StudyPoint) -> dict:
    """One checkpoint line: the point's index and every field (notes as [topic, text])."""
    fields = {f.name: getattr(point, f.name) for f in dataclasses.fields(point)}
    fields["notes"] = [[n.topic, n.text] for n in point.notes]
    return {"index": index, **fields}


def point_of(line: dict) -> tuple[int, StudyPoint]:
    """The index and point of a checkpoint line (KeyError/TypeError/ValueError if it is not one)."""
    fields = dict(line)
    index = fields.pop("index")
    if not isinstance(index, int):
        raise TypeError("index is not an integer")
    fields["notes"] = tuple(Note(topic, text) for topic, text in fields["notes"])
    return index, StudyPoint(**fields)


def _whole_lines(path: Path) -> tuple[list[str], int]:
    """The complete (newline-ended) lines of ``path`` and the byte length they take."""
    data = path.read_bytes()
    end = data.rfind(b"\n") + 1
    return data[:end].decode("utf-8", errors="replace").splitlines(), end


def _refusal(path: Path, got: dict, want: dict) -> str | None:
    """Why the checkpoint with header ``got`` is not of the study ``want`` (None: it is)."""
    if got.get("format") != FORMAT or got.get("version") != VERSION:
        return f"{path}: not a wingviz study checkpoint (version {VERSION})"
    if got.get("wing_sha256") != want["wing_sha256"]:
        return (f"{path}: the checkpoint is of another wing ({got.get('wing')!r}, model hash "
                f"{str(got.get('wing_sha256'))[:12]}; this wing's is {want['wing_sha256'][:12]}): "
                "resume with the wing it was started with, or start a new checkpoint")
    if (got.get("study"), got.get("study_repr")) != (want["study"], want["study_repr"]):
        return (f"{path}: the checkpoint is of another study ({got.get('study_repr')}, not "
                f"{want['study_repr']}): resume with the same study options")
    if got.get("values") != want["values"]:
        return (f"{path}: the checkpoint is of other study values ({len(got.get('values') or [])} "
                f"points, not these {len(want['values'])}): resume with the same range")
    return None


class Checkpoint:
    """An open checkpoint: the points it already holds (``done``, by index) and
    :meth:`record` to append more. Use :meth:`open`; close it (or use it as a context)."""

    def __init__(self, path: Path, done: dict[int, StudyPoint], handle, of: dict):
        self.path, self.done, self._handle, self._of = path, done, handle, of

    @classmethod
    def open(cls, path: str | os.PathLike, wing: Wing, study: Study, values: Sequence[float],
             resume: bool) -> Checkpoint:
        """The checkpoint of this study at ``path``. ``resume``: continue the file (started
        anew if it does not exist or holds no whole line yet); otherwise the file must not
        hold a checkpoint already. CheckpointError when it cannot be used."""
        path = Path(path)
        want = header(wing, study, values)
        lines, end = _whole_lines(path) if path.exists() else ([], 0)
        if lines and not resume:
            raise CheckpointError(f"{path}: already holds a checkpoint; continue it with --resume "
                                  f"{path}, or give a new file")
        done: dict[int, StudyPoint] = {}
        if lines:
            try:
                got = json.loads(lines[0])
            except json.JSONDecodeError:
                raise CheckpointError(f"{path}: line 1 is not a checkpoint header") from None
            why = _refusal(path, got if isinstance(got, dict) else {}, want)
            if why:
                raise CheckpointError(why)
            for n, text in enumerate(lines[1:], start=2):
                try:
                    index, point = point_of(json.loads(text))
                    ok = 0 <= index < len(values) and point.value == float(values[index])
                except (json.JSONDecodeError, KeyError, TypeError, ValueError, AttributeError):
                    ok = False
                if not ok:
                    raise CheckpointError(f"{path}: line {n} is not a point of this study")
                done[index] = point
        handle = open(path, "r+b" if path.exists() else "wb")  # noqa: SIM115 (closed by close())
        handle.truncate(end)                                  # a torn last line dropped
        handle.seek(end)
        checkpoint = cls(path, done, handle, want)
        if not lines:
            checkpoint._write([json.dumps(want)])
        return checkpoint

    def record(self, indices: list[int], points: list[StudyPoint]) -> None:
        """Append these points (whole lines, flushed and fsynced)."""
        self._write([json.dumps(point_json(i, p)) for i, p in zip(indices, points)])
        self.done.update(zip(indices, points))

    def _write(self, lines: list[str]) -> None:
        self._handle.write("".join(line + "\n" for line in lines).encode("utf-8"))
        self._handle.flush()
        os.fsync(self._handle.fileno())

    def recorder(self, wing: Wing, study: Study, values: Sequence[float]) -> Checkpoint:
        """This checkpoint as the :data:`Recorder` of the study it was opened for (ValueError
        for another: its points would be misread)."""
        if header(wing, study, values) != self._of:
            raise ValueError(f"{self.path}: opened for another study than the one run")
        return self

    def close(self) -> None:
        self._handle.close()

    def __enter__(self) -> Checkpoint:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def run_checkpointed(wing: Wing, study: Study, values: Sequence[float],
                     checkpoint: Checkpoint | None, *, executor: Executor | None = None,
                     progress: Progress | None = None) -> StudyResult:
    """:func:`~solver.studies.study.run_study` skipping the points ``checkpoint`` holds and
    recording there each point analysed as it comes (no checkpoint: a plain run)."""
    if checkpoint is None:
        return run_study(wing, study, values, executor=executor, progress=progress)
    return run_study(wing, study, values, executor=executor, progress=progress,
                     done=dict(checkpoint.done), finished=checkpoint.record)


Recorder = Callable[[Wing, Study, Sequence[float]], "Checkpoint | None"]
"""Gives the checkpoint of a study (wing, study, values), or None; its owner closes it."""


def run_recorded(wing: Wing, study: Study, values: Sequence[float], recorder: Recorder | None,
                 *, executor: Executor | None = None, progress: Progress | None = None
                 ) -> StudyResult:
    """:func:`run_checkpointed` on the checkpoint ``recorder`` gives for this study (None, or
    a recorder giving None: no checkpoint)."""
    checkpoint = recorder(wing, study, values) if recorder else None
    return run_checkpointed(wing, study, values, checkpoint, executor=executor, progress=progress)
