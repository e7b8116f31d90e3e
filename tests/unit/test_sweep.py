"""solver.studies: the wing variations and the parameter studies built on them."""
from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from solver.analysis import analyze
from solver.io.results import study_json
from solver.io.wingfile import load_wing
from solver.model import BoxSection, Damage, PlateSection
from solver.studies.executor import LocalProcesses
from solver.studies.study import (
    DamageLevel,
    DamageSite,
    PlyRotation,
    StudyPoint,
    StudyResult,
    SweepAngle,
    check_study,
    run_study,
)
from solver.studies.variations import rotate_plies, with_damage, with_sweep

SAMPLES = Path(__file__).resolve().parents[2] / "sample_wings"
KEYS = ("divergence_speed_m_s", "flutter_speed_m_s", "flutter_frequency_hz")


@pytest.fixture(scope="module")
def angleply():
    return load_wing(SAMPLES / "box_fsw_angleply.toml")


@pytest.fixture(scope="module")
def ud_box():
    return load_wing(SAMPLES / "box_beam_ud.toml")


def _close(a, b, rel):
    return (a is None and b is None) or (a is not None and b is not None and abs(a - b) <= rel * abs(a))


# ----------------------------------------------------------------------------- transformations

def test_rotate_plies_turns_every_ply_of_every_cover(angleply):
    turned = rotate_plies(angleply, 0.3)
    for old, new in zip(angleply.segments, turned.segments):
        assert isinstance(new.section, BoxSection)
        for a, b in zip(old.section.top + old.section.bottom, new.section.top + new.section.bottom):
            assert b.angle == pytest.approx(a.angle + 0.3, abs=1e-15)
            assert (b.material, b.thickness) == (a.material, a.thickness)
        assert (new.sweep, new.length, new.section.webs) == (old.sweep, old.length, old.section.webs)


def test_rotate_plies_turns_plate_laminates_and_leaves_beams_alone():
    plate = load_wing(SAMPLES / "plate_pm45_n1.toml")
    turned = rotate_plies(plate, -0.2)
    sec = turned.segments[0].section
    assert isinstance(sec, PlateSection)
    assert [p.angle for p in sec.laminate] == pytest.approx(
        [p.angle - 0.2 for p in plate.segments[0].section.laminate])
    goland = load_wing(SAMPLES / "goland.toml")
    assert rotate_plies(goland, 1.0) == goland


def test_rotation_by_zero_gives_exactly_the_analysis_of_the_original(angleply):
    (point,) = run_study(angleply, PlyRotation(), [0.0]).points
    a = analyze(angleply)
    assert point.divergence_speed_m_s == a.divergence.speed_m_s
    assert point.flutter_speed_m_s == a.flutter.speed_m_s
    assert point.flutter_frequency_hz == a.flutter.frequency_hz
    assert point.notes == a.notes


@pytest.mark.parametrize("sample", ["box_fsw_angleply", "builtup_fsw"])
def test_half_turn_of_every_ply_changes_nothing(sample):
    wing = load_wing(SAMPLES / f"{sample}.toml")
    result = run_study(wing, PlyRotation(), [0.0, math.pi])
    v0, v180 = result.points
    assert v0.divergence_speed_m_s is not None
    for key in KEYS:
        assert _close(getattr(v0, key), getattr(v180, key), 1e-9), key
    assert v0.flutter_mode == v180.flutter_mode


def test_with_damage_adds_replaces_and_clears_one_entry(ud_box):
    one = with_damage(ud_box, [5], "top", [1, 2, 3], 0.5)
    assert one.damage == (Damage((5,), "top", (1, 2, 3), 0.5),)
    again = with_damage(one, (5,), "top", (3, 2, 1), 0.9)               # same site: replaced
    assert again.damage == (Damage((5,), "top", (1, 2, 3), 0.9),)
    other = with_damage(again, [4, 5], "bottom", [1], 1.0)              # another site: added
    assert len(other.damage) == 2
    assert with_damage(other, [5], "top", [1, 2, 3], 0.0).damage == (Damage((4, 5), "bottom", (1,), 1.0),)


@pytest.mark.parametrize("elements, skin, plies, fraction, message", [
    ([7], "top", [1], 0.5, "element 7 does not exist"),
    ([5], "top", [11], 0.5, "ply 11 does not exist"),
    ([5], "side", [1], 0.5, 'must be one of "top", "bottom", "web1", "web2", "web3", "web4", got "side"'),
    ([5], "top", [1], 1.5, "must be <= 1, got 1.5"),
    ([], "top", [1], 0.5, "at least one element"),
])
def test_with_damage_names_what_is_wrong(ud_box, elements, skin, plies, fraction, message):
    with pytest.raises(ValueError, match=message):
        with_damage(ud_box, elements, skin, plies, fraction)


def test_with_damage_refuses_beams_and_plate_bottoms():
    with pytest.raises(ValueError, match="beam section"):
        with_damage(load_wing(SAMPLES / "goland.toml"), [1], "top", [1], 0.5)
    with pytest.raises(ValueError, match="plate"):
        with_damage(load_wing(SAMPLES / "plate_pm45_n1.toml"), [1], "bottom", [1], 0.5)


def test_with_sweep_sets_every_segment_and_keeps_the_file_limit():
    wing = load_wing(SAMPLES / "builtup_fsw.toml")
    assert {s.sweep for s in wing.segments} != {0.2}
    assert {s.sweep for s in with_sweep(wing, 0.2).segments} == {0.2}
    with pytest.raises(ValueError, match="between -80 and 80"):
        with_sweep(wing, math.radians(80.0))


# ----------------------------------------------------------------------------- studies

@pytest.mark.parametrize("theory", ["paper", "thin-walled"])
def test_damage_lowers_both_speeds_steadily_to_a_few_percent(ud_box, theory):
    """Under the paper's theory the covers carry everything, so losing the whole top cover
    leaves a few per cent; under the thin-walled one the webs and the bottom cover remain a
    channel, open in torsion: divergence falls to about half (flutter then changes branch)."""
    wing = replace(ud_box, analysis=replace(ud_box.analysis, box_theory=theory))
    fractions = [0.0, 0.2, 0.4, 0.6, 0.8, 0.9, 0.95, 1.0]
    site = DamageSite((5,), "top", tuple(range(1, 11)))
    result = run_study(wing, DamageLevel(site), fractions)
    intact = analyze(wing)
    vd = [p.divergence_speed_m_s for p in result.points]
    vf = [p.flutter_speed_m_s for p in result.points]
    assert vd[0] == pytest.approx(intact.divergence.speed_m_s, rel=1e-12)
    assert vf[0] == pytest.approx(intact.flutter.speed_m_s, rel=1e-9)
    assert all(np.diff(vd) < 0) and all(np.diff(vf[:-1]) < 0)
    if theory == "paper":
        assert vf[-1] < vf[-2]
        assert vd[-1] < 0.15 * vd[0] and vf[-1] < 0.15 * vf[0]   # the whole top cover lost
    else:
        assert vd[-1] < 0.6 * vd[0]


def test_divergence_falls_with_forward_sweep_and_rises_with_sweepback(ud_box):
    degrees = [-30, -20, -10, 0, 10, 15, 30]
    result = run_study(ud_box, SweepAngle(), [math.radians(d) for d in degrees])
    vd = [p.divergence_speed_m_s for p in result.points]
    finite = [v for v in vd if v is not None]
    assert vd[:6] == finite[:6]                                   # none missing up to 15 deg aft
    assert all(np.diff(finite[:6]) > 0)
    assert vd[-1] is None or vd[-1] > vd[-2]                      # eliminated, or still rising


def test_parallel_runs_match_the_serial_run_in_order(ud_box):
    values = [math.radians(d) for d in (0, 15, 30, 45, 60, 75, 90, 105, 120)]
    serial = run_study(ud_box, PlyRotation(), values)
    calls = []
    parallel = run_study(ud_box, PlyRotation(), values, executor=LocalProcesses(2),
                         progress=lambda d, t: calls.append((d, t)))
    assert [p.value for p in parallel.points] == values
    for a, b in zip(serial.points, parallel.points):
        for key in KEYS:
            assert _close(getattr(a, key), getattr(b, key), 1e-10), key
        assert (a.flutter_mode, a.notes) == (b.flutter_mode, b.notes)
    assert calls[-1] == (len(values), len(values))
    assert [d for d, _ in calls] == sorted(d for d, _ in calls)


def test_serial_progress_counts_every_chunk(ud_box):
    """In this process the points run in even batches of at most SERIAL_CHUNK: progress
    after each."""
    from solver.studies.executor import SERIAL_CHUNK

    calls = []
    values = [0.01 * i for i in range(SERIAL_CHUNK + 3)]
    run_study(ud_box, PlyRotation(), values, progress=lambda d, t: calls.append((d, t)))
    first = (SERIAL_CHUNK + 4) // 2
    assert calls == [(first, len(values)), (len(values), len(values))]


def test_bad_studies_fail_before_any_work(ud_box, monkeypatch):
    def no_work(self, wing):
        raise AssertionError("analyze ran for a bad study")

    monkeypatch.setattr("solver.analysis.Stages.analyze", no_work)
    with pytest.raises(ValueError, match="between -80 and 80"):
        run_study(ud_box, SweepAngle(), [0.0, 0.1, math.radians(85.0)])
    with pytest.raises(ValueError, match="ply 11 does not exist"):
        run_study(ud_box, DamageLevel(DamageSite((5,), "top", (11,))), [0.5])
    with pytest.raises(ValueError, match="between -80 and 80"):
        check_study(ud_box, SweepAngle(), [0.0, math.radians(85.0)])
    with pytest.raises(ValueError, match="workers"):
        LocalProcesses(0)


# ----------------------------------------------------------------------------- JSON

def _point(value, vd=100.0, vf=None):
    return StudyPoint(value, vd, vf, None if vf is None else 10.0, None if vf is None else 2, ())


def test_json_gives_degrees_and_rotation_only_for_ply_rotation():
    rot = StudyResult(PlyRotation(), "w", (_point(math.radians(1.5)), _point(math.pi / 2, None, 300.0)))
    d = study_json(rot)
    assert list(d) == ["points", "units"]
    assert d["units"] == {"value": "deg", "rotation_deg": "deg", "divergence_speed_m_s": "m/s",
                          "flutter_speed_m_s": "m/s", "flutter_frequency_hz": "Hz",
                          "flutter_mode": "", "divergence_mach": "1", "flutter_mach": "1",
                          "flutter_hump": "", "mode_switch": "", "near_neutral": "",
                          "margin": "1", "margin_mode": "", "margin_speed_m_s": "m/s"}
    assert d["points"][0] == {"value": 1.5, "rotation_deg": 1.5, "divergence_speed_m_s": 100.0,
                              "flutter_speed_m_s": None, "flutter_frequency_hz": None,
                              "flutter_mode": None, "divergence_mach": None, "flutter_mach": None,
                              "flutter_hump": None, "mode_switch": False, "near_neutral": False,
                              "margin": None, "margin_mode": None, "margin_speed_m_s": None}
    assert d["points"][1]["value"] == 90.0 and d["points"][1]["divergence_speed_m_s"] is None
    site = DamageSite((1,), "top", (1,))
    dmg = study_json(StudyResult(DamageLevel(site), "w", (_point(0.25),)))
    assert dmg["points"][0]["value"] == 0.25 and "rotation_deg" not in dmg["points"][0]
    assert dmg["units"]["value"] == "1" and "rotation_deg" not in dmg["units"]
    swp = study_json(StudyResult(SweepAngle(), "w", (_point(math.radians(-30.0)),)))
    assert swp["points"][0]["value"] == -30.0 and "rotation_deg" not in swp["points"][0]
