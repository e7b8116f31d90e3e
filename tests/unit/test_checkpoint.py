"""Checkpoints (issue 15): finished points appended as JSON lines; a resume gives the
identical result, skips what the file holds, drops a torn last line and refuses another
wing, study or set of values."""
from __future__ import annotations

import json
import math

import pytest

from solver import DamageLevel, DamageSite, PlyRotation, load_wing, run_study
from solver.studies import checkpoint as cp
from solver.studies.checkpoint import Checkpoint, CheckpointError, run_checkpointed
from solver.studies.study import StudyTask
from solver.studies.variations import rotate_plies
from wingviz.samples import default_wing_path

VALUES = [math.radians(v) for v in (0.0, 45.0, 90.0, 135.0)]


def _run(wing, values, path, resume=False):
    """The study run on the checkpoint at ``path``; the result and how many points it held."""
    with Checkpoint.open(path, wing, PlyRotation(), values, resume) as checkpoint:
        held = len(checkpoint.done)
        return run_checkpointed(wing, PlyRotation(), values, checkpoint), held


@pytest.fixture(scope="module")
def wing():
    return load_wing(default_wing_path())


@pytest.fixture(scope="module")
def reference(wing):
    return run_study(wing, PlyRotation(), VALUES)


def test_a_checkpointed_study_records_every_point_and_resumes_to_the_identical_result(
        tmp_path, wing, reference):
    path = tmp_path / "study.jsonl"
    result, resumed = _run(wing, VALUES, path)
    assert resumed == 0 and result == reference
    lines = path.read_text().splitlines()
    assert len(lines) == 1 + len(VALUES)
    head = json.loads(lines[0])
    assert head["format"] == cp.FORMAT and head["values"] == VALUES
    assert head["wing_sha256"] == cp.wing_hash(wing)
    again, resumed = _run(wing, VALUES, path, resume=True)
    assert resumed == len(VALUES) and again == reference      # bit-identical floats and notes
    assert path.read_text().splitlines() == lines              # nothing analysed, nothing added


def test_a_resume_analyses_only_the_missing_points_and_drops_a_torn_last_line(
        tmp_path, wing, reference, monkeypatch):
    path = tmp_path / "study.jsonl"
    _run(wing, VALUES, path)
    lines = path.read_text().splitlines(keepends=True)
    # points 0 and 2 kept, point 3's line torn as by a kill while it was written
    path.write_text(lines[0] + lines[1] + lines[3] + lines[4][:25])
    analysed = []
    original = StudyTask.__call__

    def counting(self, values):
        analysed.extend(values)
        return original(self, values)

    monkeypatch.setattr(StudyTask, "__call__", counting)
    result, resumed = _run(wing, VALUES, path, resume=True)
    assert resumed == 2 and result == reference
    assert analysed == [VALUES[1], VALUES[3]]
    text = path.read_text()
    assert text.endswith("\n") and len(text.splitlines()) == 1 + len(VALUES)
    assert all(json.loads(line) for line in text.splitlines())   # the torn fragment is gone


@pytest.mark.parametrize("torn", ["", '{"format": "wingviz st'])
def test_a_file_without_a_whole_header_starts_afresh(tmp_path, wing, torn):
    path = tmp_path / "study.jsonl"
    path.write_text(torn)
    with Checkpoint.open(path, wing, PlyRotation(), VALUES, resume=True) as c:
        assert c.done == {}
    assert json.loads(path.read_text().splitlines()[0]) == cp.header(wing, PlyRotation(), VALUES)


def test_another_wing_study_or_values_are_refused(tmp_path, wing):
    path = tmp_path / "study.jsonl"
    Checkpoint.open(path, wing, PlyRotation(), VALUES, resume=False).close()
    before = path.read_text()
    damage = DamageLevel(DamageSite((1,), "top", (1,)))
    for args, words in (((rotate_plies(wing, 0.1), PlyRotation(), VALUES), "another wing"),
                        ((wing, damage, VALUES), "another study"),
                        ((wing, PlyRotation(), VALUES[:2]), "other study values")):
        with pytest.raises(CheckpointError, match=words):
            Checkpoint.open(path, *args, resume=True)
    with pytest.raises(CheckpointError, match="already holds a checkpoint"):
        Checkpoint.open(path, wing, PlyRotation(), VALUES, resume=False)
    assert path.read_text() == before                          # a refusal changes nothing


def test_a_damaged_line_in_the_middle_is_refused(tmp_path, wing):
    path = tmp_path / "study.jsonl"
    _run(wing, VALUES[:2], path)
    lines = path.read_text().splitlines(keepends=True)
    path.write_text(lines[0] + '{"index": 7}\n' + lines[2])
    with pytest.raises(CheckpointError, match="line 2 is not a point of this study"):
        Checkpoint.open(path, wing, PlyRotation(), VALUES[:2], resume=True)
    path.write_text("not json\n")
    with pytest.raises(CheckpointError, match="line 1 is not a checkpoint header"):
        Checkpoint.open(path, wing, PlyRotation(), VALUES[:2], resume=True)
