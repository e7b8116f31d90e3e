"""`wingviz tolerance`: the JSON contract (docs/cli.md "tolerance --json"), agreement with
`wingviz damage` then `wingviz analyze`, the ranked table, CSV, heat map, bad input."""
from __future__ import annotations

import csv
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from wingviz.cli import app
from wingviz.samples import find_sample

ROOT = Path(__file__).resolve().parents[2]
SITE_KEYS = {"element", "skin", "ply", "fraction", "divergence_speed_m_s", "flutter_speed_m_s",
             "loss"}
runner = CliRunner()


def _run(*args: str):
    return runner.invoke(app, ["tolerance", *args])


def test_the_json_contract_and_a_site_against_damage_then_analyze(tmp_path):
    res = _run("box_beam_ud", "--elements", "5", "--skins", "top", "--fraction", "0.5", "--json")
    assert res.exit_code == 0, res.stderr
    doc = json.loads(res.stdout)
    assert {"divergence_speed_m_s", "flutter_speed_m_s"} <= set(doc["intact"])
    assert [(s["element"], s["skin"], s["ply"]) for s in doc["sites"]] == \
        [(5, "top", p) for p in range(1, 11)]
    assert all(SITE_KEYS <= set(s) and s["fraction"] == 0.5 for s in doc["sites"])
    wing = tmp_path / "box.toml"
    shutil.copy(find_sample("box_beam_ud"), wing)
    damaged = runner.invoke(app, ["damage", str(wing), "--elements", "5", "--skin", "top",
                                  "--plies", "3", "--fraction", "0.5"])
    assert damaged.exit_code == 0, damaged.stderr
    direct = json.loads(runner.invoke(app, ["analyze", str(wing), "--json"]).stdout)
    site = doc["sites"][2]
    assert site["divergence_speed_m_s"] == pytest.approx(direct["divergence"]["speed_m_s"], rel=1e-6)
    assert site["flutter_speed_m_s"] == pytest.approx(direct["flutter"]["speed_m_s"], rel=1e-6)


def test_table_csv_and_plot(tmp_path):
    out, plot = tmp_path / "map.csv", tmp_path / "map.png"
    res = _run("box_beam_ud", "--elements", "1,6", "--top", "3", "--csv", str(out),
               "--plot", str(plot), "--workers", "1")
    assert res.exit_code == 0, res.stderr
    assert "damage tolerance" in res.stdout and "3 of 40 sites" in res.stdout
    out_text = " ".join(res.stdout.split())     # the box flies near Mach 0.7 on incompressible aero
    for label in ("V_d", "V_f"):
        assert (f"note: {label} at a Mach number more than 0.3 from its aerodynamics' "
                "(incompressible strip theory): compressibility left out (wingviz analyze says "
                "how much), for the intact wing and 40 of 40 sites") in out_text
    lines = [line.split() for line in res.stdout.splitlines()]
    first = next(line for line in lines if line[:1] == ["1"])
    assert first[1:4] == ["1", "top", "1"]            # root, outermost ply first
    rows = list(csv.DictReader(out.open(encoding="utf-8")))
    assert len(rows) == 40 and [r["rank"] for r in rows] == [str(i) for i in range(1, 41)]
    assert rows[0]["element"] == "1" and rows[-1]["element"] == "6"
    assert float(rows[0]["loss"]) > float(rows[-1]["loss"]) > 0
    assert plot.stat().st_size > 10_000


@pytest.mark.parametrize("args, message", [
    (["--skins", "side"], "unknown skin 'side'"),
    (["--elements", "7"], "element 7 does not exist (the wing has elements 1-6)"),
    (["--elements", "0-2"], "--elements"),
    (["--fraction", "0"], "must be in (0, 1]"),
    (["--fraction", "1.5"], "must be in (0, 1]"),
    (["--top", "0"], "at least 1"),
    (["--workers", "0"], "at least 1"),
    (["--plot", "out.jpg"], ".png, .svg or .pdf"),
    (["--csv", "/no/such/folder/m.csv"], "does not exist"),
])
def test_bad_input_exits_2_with_a_message(args, message):
    res = _run("box_beam_ud", *args)
    assert res.exit_code == 2, res.stdout
    assert message in res.stderr and res.stderr.startswith("error:")
    assert res.stdout == ""


def test_a_plate_has_no_webs_to_map():
    res = _run("plate_pm45_n1", "--skins", "webs")
    assert res.exit_code == 2 and "no plies to damage" in res.stderr


def test_the_real_command_keeps_stdout_pure_json_and_errors_clean():
    cmd = [sys.executable, "-m", "wingviz", "tolerance", "box_beam_ud", "--elements", "6",
           "--skins", "bottom"]
    ok = subprocess.run(cmd + ["--json"], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert ok.returncode == 0, ok.stderr
    assert len(json.loads(ok.stdout)["sites"]) == 10
    bad = subprocess.run(cmd[:-2] + ["--skins", "top,nowhere"], capture_output=True, text=True,
                         cwd=ROOT, timeout=120)
    assert bad.returncode == 2 and "Traceback" not in bad.stderr and "unknown skin" in bad.stderr
