"""`wingviz robust`: the statistics table, JSON (docs/cli.md "robust --json"), CSV,
histograms, reproducibility for a seed and whatever the workers, bad input."""
from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from wingviz.cli import app

ROOT = Path(__file__).resolve().parents[2]
runner = CliRunner()


def _run(*args: str):
    return runner.invoke(app, ["robust", *args])


def _json(*args: str) -> dict:
    res = _run("box_beam_ud", *args, "--json")
    assert res.exit_code == 0, res.stderr
    return json.loads(res.stdout)


def test_json_is_reproducible_for_a_seed_and_independent_of_the_workers():
    args = ("--angle-sigma", "2", "--samples", "20", "--seed", "7", "--below", "240,250")
    one, two = _json(*args, "--workers", "1"), _json(*args, "--workers", "2")
    assert one == two
    assert one["samples_count"] == 20 and one["angle_sigma_deg"] == 2.0 and one["seed"] == 7
    assert [s["sample"] for s in one["samples"]] == list(range(1, 21))
    stats = one["statistics"]["divergence_speed_m_s"]
    assert set(stats) == {"mean", "std", "standard_error", "beyond_range", "quantiles", "below"}
    assert set(stats["below"]) == {"240", "250"} and 0 <= stats["below"]["240"] <= stats["below"]["250"]
    assert stats["quantiles"]["0.05"] <= stats["quantiles"]["0.5"] <= stats["quantiles"]["0.95"]
    other = _json("--angle-sigma", "2", "--samples", "20", "--seed", "8", "--workers", "1")
    assert other["samples"] != one["samples"]


def test_zero_sigma_gives_the_nominal_answer():
    doc = _json("--angle-sigma", "0", "--samples", "2", "--workers", "1")
    for s in doc["samples"]:
        assert s["divergence_speed_m_s"] == doc["nominal"]["divergence_speed_m_s"]
        assert s["flutter_speed_m_s"] == doc["nominal"]["flutter_speed_m_s"]
    assert doc["statistics"]["flutter_speed_m_s"]["std"] == 0.0


def test_table_csv_and_plot(tmp_path):
    out, plot = tmp_path / "mc.csv", tmp_path / "mc.png"
    res = _run("box_beam_ud", "--angle-sigma", "1", "--samples", "8", "--thickness-sigma", "0.02",
               "--below", "245", "--csv", str(out), "--plot", str(plot), "--workers", "1")
    assert res.exit_code == 0, res.stderr
    for text in ("8 samples", "thickness σ 0.02", "mean ± s.e.", "95% quantile", "P(V < 245)"):
        assert text in res.stdout
    out_text = " ".join(res.stdout.split())     # the box flies near Mach 0.7 on incompressible aero
    for label in ("V_d", "V_f"):
        assert (f"note: {label} at a Mach number more than 0.3 from its aerodynamics' "
                "(incompressible strip theory): compressibility left out (wingviz analyze says "
                "how much), for the nominal wing and 8 of 8 samples") in out_text
    rows = list(csv.DictReader(out.open(encoding="utf-8")))
    assert len(rows) == 8 and rows[0]["sample"] == "1" and float(rows[0]["flutter_speed_m_s"]) > 0
    assert plot.stat().st_size > 10_000


@pytest.mark.parametrize("args, message", [
    (["--angle-sigma", "-1"], "--angle-sigma: must be a finite angle >= 0"),
    (["--angle-sigma", "nan"], "--angle-sigma"),
    (["--angle-sigma", "1", "--samples", "0"], "--samples: must be between 1 and"),
    (["--angle-sigma", "1", "--samples", "1000001"], "--samples: must be between 1 and"),
    (["--angle-sigma", "1", "--thickness-sigma", "-0.1"], "--thickness-sigma"),
    (["--angle-sigma", "1", "--seed", "-3"], "--seed"),
    (["--angle-sigma", "1", "--below", "abc"], "--below"),
    (["--angle-sigma", "1", "--below", "-5"], "positive"),
    (["--angle-sigma", "1", "--plot", "h.gif"], ".png, .svg or .pdf"),
    (["--angle-sigma", "1", "--workers", "0"], "at least 1"),
])
def test_bad_input_exits_2_with_a_message(args, message):
    res = _run("box_beam_ud", *args)
    assert res.exit_code == 2, res.stdout
    assert message in res.stderr and res.stderr.startswith("error:")


def test_a_beam_wing_has_no_plies_to_misalign():
    res = _run("goland", "--angle-sigma", "1", "--samples", "2")
    assert res.exit_code == 2 and "no plies to misalign" in res.stderr


def test_the_real_command_is_clean():
    cmd = [sys.executable, "-m", "wingviz", "robust", "box_beam_ud", "--angle-sigma", "1",
           "--samples", "3", "--workers", "1"]
    ok = subprocess.run(cmd + ["--json"], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert ok.returncode == 0, ok.stderr
    assert json.loads(ok.stdout)["samples_count"] == 3
    bad = subprocess.run(cmd[:4] + ["--angle-sigma", "-2"], capture_output=True, text=True,
                         cwd=ROOT, timeout=120)
    assert bad.returncode == 2 and "Traceback" not in bad.stderr
