"""A failed task (issue 15): the executor reports it for its chunk, run_tasks retries its
values one by one, a value that still fails is reported for that point alone and the rest
of the study is complete."""
from __future__ import annotations

import math
import os

import pytest
from failing_study import FailsAway  # tests/: on the path (tests/conftest.py)

from solver import PlyRotation, load_wing, run_study, study_json
from solver.studies.executor import Failed, LocalProcesses, Serial, run_tasks
from wingviz.samples import default_wing_path


class Flaky:
    """Fails on 2.0 always, and on the first chunk holding 3.0 once."""

    def __init__(self):
        self.calls: list[list[float]] = []

    def __call__(self, chunk):
        self.calls.append(list(chunk))
        if 2.0 in chunk or (3.0 in chunk and sum(3.0 in c for c in self.calls) == 1):
            raise ArithmeticError(f"bad chunk {chunk}")
        return [10 * v for v in chunk]


class Pairs(Serial):
    def chunks(self, values):
        return [list(values[i:i + 2]) for i in range(0, len(values), 2)]


def test_a_failed_chunk_is_retried_value_by_value_and_only_the_bad_value_fails():
    task, seen = Flaky(), []
    out = run_tasks(Pairs(), task, [0.0, 1.0, 2.0, 3.0, 4.0],
                    done=lambda where, results: seen.extend(where))
    assert out[:2] == [0.0, 10.0] and out[3:] == [30.0, 40.0]
    assert out[2] == Failed("ArithmeticError: bad chunk [2.0]")
    assert sorted(seen) == [0, 1, 2, 3, 4]                       # every value once, when final
    assert task.calls == [[0.0, 1.0], [2.0, 3.0], [4.0], [2.0], [3.0]]


def test_no_retry_reports_the_whole_chunk():
    out = run_tasks(Pairs(), Flaky(), [1.0, 2.0], retries=0)
    assert out == [Failed("ArithmeticError: bad chunk [1.0, 2.0]")] * 2


@pytest.mark.parametrize("executor", [Serial(), LocalProcesses(2)], ids=["serial", "local-2"])
def test_a_point_that_fails_is_reported_alone_and_the_rest_is_complete(executor):
    wing = load_wing(default_wing_path())
    values = [math.radians(v) for v in (0, 30, 60, 90, 120)]
    home = -1 if isinstance(executor, Serial) else os.getpid()      # serial: it fails here too
    study = FailsAway(bad=values[2], home=home)
    if home == -1:
        with pytest.raises(FloatingPointError):
            run_study(wing, study, values, executor=executor)        # caught by the checks
        return
    result = run_study(wing, study, values, executor=executor)
    good = run_study(wing, PlyRotation(), values)
    assert [p.error for p in result.points] == [None, None, "FloatingPointError: cannot analyse "
                                                "this point", None, None]
    assert result.failed == (result.points[2],)
    assert [p for i, p in enumerate(result.points) if i != 2] == \
        [p for i, p in enumerate(good.points) if i != 2]
    row = study_json(result)["points"][2]
    assert row["error"].startswith("FloatingPointError") and row["flutter_speed_m_s"] is None
    assert "error" not in study_json(good)["points"][0]              # only on failed points


def test_a_failing_serial_task_is_reported_per_point(monkeypatch):
    """In this process the analysis itself raising (not the checks) fails just that point."""
    from solver.studies import study as study_module

    wing = load_wing(default_wing_path())
    values = [0.0, 0.5, 1.0]
    original = study_module.StudyPoint.of

    def of(value, analysis):
        if value == 0.5:
            raise ZeroDivisionError("no")
        return original(value, analysis)

    monkeypatch.setattr(study_module.StudyPoint, "of", staticmethod(of))
    result = run_study(wing, PlyRotation(), values, executor=Serial())
    assert [p.error for p in result.points] == [None, "ZeroDivisionError: no", None]
