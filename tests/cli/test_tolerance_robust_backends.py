"""`wingviz tolerance` and `wingviz robust` on the study engine's backends (issues 13 and 15):
a checkpoint resumed gives the identical JSON, a failed site or sample is reported alone
(exit 1, its "error" in the JSON) while the rest is complete, bad backend options are
refused before any work. (Their results on a Dask cluster: tests/cluster.)"""
from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from solver.studies import study as study_module
from wingviz.cli import app

pytestmark = pytest.mark.xdist_group("dask-clusters")   # see docs/testing.md

runner = CliRunner()
TOLERANCE = ["tolerance", "box_beam_ud", "--elements", "6", "--skins", "top", "--json",
             "--workers", "1"]                                    # 10 sites
ROBUST = ["robust", "plate_pm45_n1", "--angle-sigma", "2", "--samples", "6", "--seed", "4",
          "--json", "--workers", "1"]
BAD = 3.0
"""The value (site or sample index) whose analysis fails in the failure tests."""


def _run(args):
    res = runner.invoke(app, args)
    return res.exit_code, res.stdout, res.stderr


@pytest.mark.parametrize("args, count", [(TOLERANCE, 10), (ROBUST, 6)], ids=["tolerance", "robust"])
def test_a_checkpoint_resumed_gives_the_identical_result(tmp_path, args, count):
    code, plain, _ = _run(args)
    assert code == 0
    path = tmp_path / "study.jsonl"
    code, first, _ = _run(args + ["--checkpoint", str(path)])
    assert code == 0 and first == plain
    assert path.read_text().count("\n") == 1 + count
    lines = path.read_text().splitlines(keepends=True)
    path.write_text("".join(lines[:1 + count // 2]))             # as if killed half way
    code, resumed, err = _run(args + ["--resume", str(path)])
    assert code == 0, err
    assert resumed == plain
    assert f"{count // 2} of {count} points resumed from {path}" in err
    assert path.read_text().count("\n") == 1 + count


def _failing_at(monkeypatch, bad: float) -> None:
    """Every analysis of the value ``bad`` raises (also when retried alone)."""
    original = study_module.StudyTask.__call__

    def call(self, values):
        if bad in values:
            raise FloatingPointError(f"cannot analyse {bad:g}")
        return original(self, values)

    monkeypatch.setattr(study_module.StudyTask, "__call__", call)


def test_a_failed_site_is_reported_alone_and_left_out_of_the_ranking(monkeypatch):
    _, good, _ = _run(TOLERANCE)
    _failing_at(monkeypatch, BAD)
    code, out, err = _run(TOLERANCE)
    assert code == 1
    assert "the analysis failed at 1 of 10 sites" in err
    sites = json.loads(out)["sites"]
    bad = sites[int(BAD)]
    assert bad["error"] == f"FloatingPointError: cannot analyse {BAD:g}"
    assert bad["loss"] is None and bad["rank"] is None and bad["divergence_speed_m_s"] is None
    others = [s for i, s in enumerate(sites) if i != int(BAD)]
    assert sorted(s["rank"] for s in others) == list(range(1, 10))
    expected = [s for i, s in enumerate(json.loads(good)["sites"]) if i != int(BAD)]
    assert [s["loss"] for s in others] == [s["loss"] for s in expected]
    code, table, _ = _run([a for a in TOLERANCE if a != "--json"])
    assert code == 1 and "failed" in table


def test_a_failed_sample_is_reported_alone_and_left_out_of_the_statistics(monkeypatch):
    _failing_at(monkeypatch, BAD)
    code, out, err = _run(ROBUST)
    assert code == 1
    assert "the analysis failed at 1 of 6 samples" in err
    doc = json.loads(out)
    assert doc["failed_count"] == 1 and doc["samples_count"] == 6
    assert doc["samples"][int(BAD)]["error"] == f"FloatingPointError: cannot analyse {BAD:g}"
    kept = [s["divergence_speed_m_s"] for i, s in enumerate(doc["samples"]) if i != int(BAD)]
    mean = doc["statistics"]["divergence_speed_m_s"]["mean"]
    assert mean == pytest.approx(sum(kept) / len(kept), rel=1e-12)


@pytest.mark.parametrize("command", [TOLERANCE[:2], ROBUST[:4]], ids=["tolerance", "robust"])
@pytest.mark.parametrize("options, message", [
    (["--workers", "2", "--dask-local", "2"], "--workers and --dask-local exclude each other"),
    (["--dask-local", "0"], "--dask-local: must be at least 1"),
    (["--checkpoint", "a.jsonl", "--resume", "b.jsonl"], "--checkpoint starts a checkpoint"),
])
def test_bad_backend_options_are_refused(command, options, message):
    code, out, err = _run(command + options)
    assert code == 2 and out == ""
    assert message in err
