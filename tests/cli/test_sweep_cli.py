"""`wingviz sweep`: the three studies, JSON (docs/cli.md "sweep --json"), CSV, plot, and bad specifications."""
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
POINT_KEYS = ["value", "divergence_speed_m_s", "flutter_speed_m_s", "flutter_frequency_hz",
              "flutter_mode", "divergence_mach", "flutter_mach", "flutter_hump", "mode_switch",
              "near_neutral", "margin", "margin_mode", "margin_speed_m_s"]
"""Every point's keys (docs/cli.md "sweep --json"): the first four the original contract."""
runner = CliRunner()


def _run(*args: str):
    return runner.invoke(app, ["sweep", *args])


def _json(*args: str) -> list[dict]:
    res = _run(*args, "--json")
    assert res.exit_code == 0, res.stderr
    return json.loads(res.stdout)["points"]


def test_ranges_include_stop():
    from wingviz.cli.study import _sweep_range

    assert _sweep_range("0:180:1", "--rotate-plies") == [float(v) for v in range(181)]
    tenths = _sweep_range("0:1:0.1", "--fraction")
    assert len(tenths) == 11 and tenths[3] == 0.3 and tenths[-1] == 1.0
    assert _sweep_range("30:-30:-15", "--sweep-angle") == [30.0, 15.0, 0.0, -15.0, -30.0]
    assert _sweep_range("0:10:4", "--rotate-plies") == [0.0, 4.0, 8.0]      # STOP not on the grid
    assert _sweep_range("5:5:1", "--rotate-plies") == [5.0]


def test_ply_rotation_json_has_the_contract_keys_and_stop_is_inclusive():
    points = _json("box_fsw_angleply", "--rotate-plies", "0:180:90")
    assert [p["value"] for p in points] == [0.0, 90.0, 180.0]
    for p in points:
        assert sorted(p) == sorted(POINT_KEYS + ["rotation_deg"])
        assert p["rotation_deg"] == p["value"]
    for key in ("divergence_speed_m_s", "flutter_speed_m_s", "flutter_frequency_hz",
                "divergence_mach", "flutter_mach", "margin"):
        a, b = points[0][key], points[2][key]            # None (e.g. no margin) at both or neither
        assert (a is None and b is None) or b == pytest.approx(a, rel=1e-9), (key, a, b)


def test_damage_study_json_in_fractions_with_lists_and_ranges():
    points = _json("box_beam_ud", "--damage", "5:top:1,2-10", "--fraction", "0:1:0.5")
    assert [p["value"] for p in points] == [0.0, 0.5, 1.0]
    assert all(sorted(p) == sorted(POINT_KEYS) for p in points)
    vd = [p["divergence_speed_m_s"] for p in points]
    assert vd[0] > vd[1] > vd[2] > 0


def test_sweep_angle_study_accepts_a_negative_start():
    points = _json("box_beam_ud", "--sweep-angle", "-30:0:15")
    assert [p["value"] for p in points] == [-30.0, -15.0, 0.0]
    vd = [p["divergence_speed_m_s"] for p in points]
    assert vd[0] < vd[1] < vd[2]


def test_table_csv_and_plot(tmp_path):
    table, plot = tmp_path / "s.csv", tmp_path / "s.png"
    res = _run("box_beam_ud", "--rotate-plies", "0:90:45", "--csv", str(table), "--plot", str(plot),
               "--workers", "2")
    assert res.exit_code == 0, res.stderr
    assert "Unidirectional box beam" in res.stdout and "V_d m/s" in res.stdout and "Mach" in res.stdout
    rows = list(csv.DictReader(table.open()))
    assert list(rows[0]) == ["value", "rotation_deg"] + POINT_KEYS[1:]
    assert [float(r["value"]) for r in rows] == [0.0, 45.0, 90.0]
    assert float(rows[0]["divergence_speed_m_s"]) > 0 and float(rows[0]["flutter_mode"]) >= 1
    flags = ("flutter_hump", "mode_switch", "near_neutral")
    assert all(r[k] == "none" or float(r[k]) > 0 for r in rows for k in list(r)[2:] if k not in flags)
    assert all(r[k] in ("true", "false", "none") for r in rows for k in flags)
    data = plot.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000


def test_speeds_off_their_aerodynamics_mach_are_flagged_as_analyze_notes_them(tmp_path):
    """The default wing flutters near Mach 0.55 and diverges near 0.35 on incompressible strip
    theory: the sweep says so under its table, as `analyze` does in its validity notes (the
    same rule); with [flow] mach = 0.45 both lie within 0.3 of it and neither is flagged."""
    from wingviz.samples import find_sample

    args = ("--rotate-plies", "0:180:90")
    out = " ".join(_run("builtup_fsw", *args).stdout.split())
    for label in ("V_d", "V_f"):
        assert (f"note: {label} at a Mach number more than 0.3 from its aerodynamics' "
                "(incompressible strip theory): compressibility left out (wingviz analyze says how "
                "much), at 0–180") in out
    text = find_sample("builtup_fsw").read_text()
    wing = tmp_path / "m045.toml"
    wing.write_text(text.replace("density = 1.225 ", "density = 1.225\nmach = 0.45 ", 1))
    assert "\nmach = 0.45" in wing.read_text()
    res = _run(str(wing), *args)
    assert res.exit_code == 0, res.output
    points = _json(str(wing), *args)
    assert all(abs(p["divergence_mach"] - 0.45) <= 0.3 and abs(p["flutter_mach"] - 0.45) <= 0.3
               for p in points)
    assert "Mach number more than" not in res.stdout


def test_missing_speeds_are_none_in_the_csv(tmp_path):
    table = tmp_path / "s.csv"
    assert _run("box_beam_ud", "--sweep-angle", "0:45:45", "--csv", str(table)).exit_code == 0
    rows = list(csv.DictReader(table.open()))
    none = [r for r in rows if r["divergence_speed_m_s"] == "none"]
    assert none and none[0]["value"] == "45.0"         # divergence eliminated by sweepback


@pytest.mark.parametrize("args, message", [
    ([], "exactly one study"),
    (["--rotate-plies", "0:10:5", "--sweep-angle", "0:10:5"], "exactly one study"),
    (["--rotate-plies", "0:180"], "START:STOP:STEP"),
    (["--rotate-plies", "0:180:0"], "never reaches STOP"),
    (["--rotate-plies", "10:0:1"], "never reaches STOP"),
    (["--rotate-plies", "0:1:1e-7"], "at most"),
    (["--rotate-plies", "0:180:1e-320"], "at most"),          # (STOP - START) / STEP = inf
    (["--damage", "5:top:1-10"], "go together"),
    (["--fraction", "0:1:0.5"], "exactly one study"),
    (["--damage", "5:top", "--fraction", "0:1:0.5"], "ELEMS:SKIN:PLIES"),
    (["--damage", "5:middle:1", "--fraction", "0:1:0.5"], 'must be one of "top", "bottom"'),
    (["--damage", "9:top:1", "--fraction", "0:1:0.5"], "element 9 does not exist"),
    (["--damage", "5:top:3-1", "--fraction", "0:1:0.5"], "run backwards"),
    (["--damage", "5:top:12", "--fraction", "0:1:0.5"], "ply 12 does not exist"),
    (["--damage", "5:top:1", "--fraction", "0:1.5:0.5"], "must be <= 1, got 1.5"),
    (["--sweep-angle", "0:90:45"], "between -80 and 80"),
    (["--rotate-plies", "0:10:5", "--plot", "out.jpg"], ".png, .svg or .pdf"),
    (["--rotate-plies", "0:10:5", "--workers", "0"], "at least 1"),
    (["--rotate-plies", "0:10:5", "--csv", "/no/such/folder/s.csv"], "does not exist"),
])
def test_bad_specifications_exit_2_with_a_message(args, message):
    res = _run("box_beam_ud", *args)
    assert res.exit_code == 2
    assert message in res.stderr and res.stderr.startswith("error:")
    assert res.stdout == ""


def test_an_unreadable_wing_file_exits_2(tmp_path):
    res = _run(str(tmp_path / "missing.toml"), "--rotate-plies", "0:10:5")
    assert res.exit_code == 2 and "missing.toml" in res.stderr


def test_the_real_command_keeps_stdout_pure_json_and_errors_clean():
    cmd = [sys.executable, "-m", "wingviz", "sweep", "box_beam_ud", "--rotate-plies", "0:30:15"]
    ok = subprocess.run(cmd + ["--json"], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert ok.returncode == 0, ok.stderr
    assert len(json.loads(ok.stdout)["points"]) == 3
    bad = subprocess.run(cmd[:-1] + ["0:30"], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert bad.returncode == 2 and "Traceback" not in bad.stderr and "START:STOP:STEP" in bad.stderr
