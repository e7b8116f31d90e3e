"""Issue 11, item 2: every speed with its Mach number; a note when it is more than 0.3 from the
Mach number its aerodynamics were computed at (incompressible strip theory: above Mach 0.3),
"outside the theory" above Mach 1; the re-sized default wing."""
import json

import pytest
from rich.console import Console

from solver import Flow, analysis_json, atmosphere
from solver.analysis import analyze
from solver.io.wingfile import load_wing
from solver.stability import validity
from wingviz.console import print_analysis
from wingviz.display import Summary
from wingviz.samples import find_sample
from wingviz.text import mach_text, speed_text
from wingviz.viewer.panels import divergence_summary, flutter_summary, model_summary

A0 = atmosphere.speed_of_sound(0.0)


def test_speed_of_sound_comes_from_the_flow():
    assert validity.speed_of_sound(Flow()) == pytest.approx(340.294, abs=1e-3)
    high = Flow(altitude=3000.0)
    assert validity.speed_of_sound(high) == atmosphere.speed_of_sound(3000.0)
    assert validity.atmosphere_text(high) == "ISA 3000 m"
    assert validity.atmosphere_text(Flow()) == "ISA sea level"


CONSISTENT = "for a consistent answer set [flow] mach, or use --match-mach with [flow] altitude"


@pytest.mark.parametrize("mach, flow_mach, model, expected", [
    (0.3, 0.0, "strip", None),
    (0.45, 0.0, "strip", "but the aerodynamics are incompressible strip theory: compressibility "
                         f"at Mach 0.45 would raise the aerodynamic forces by about 12 % "
                         f"(Prandtl–Glauert); {CONSISTENT}"),
    (0.62, 0.6, "dlm", None),                         # the flow's Mach number: consistent
    (0.62, 0.2, "dlm", "but the aerodynamics are dlm at Mach 0.2: compressibility at Mach 0.62 "
                       f"would raise the aerodynamic forces by about 25 % (Prandtl–Glauert); "
                       f"{CONSISTENT}"),
    (1.2, 0.0, "strip", "supersonic, outside the theory; no prediction for the wing"),
])
def test_speed_notes_by_mach(mach, flow_mach, model, expected):
    flow = Flow(mach=flow_mach)
    note = validity.speed_note("V_f", mach * A0, flow, model)
    if expected is None:
        assert note is None
    else:
        sep = ": " if expected.startswith("supersonic") else ", "
        assert note == f"validity: V_f = {mach * A0:.4g} m/s is Mach {mach:.2f} (ISA sea level){sep}{expected}"


@pytest.mark.parametrize("mach, aero_mach, verdict", [
    (0.3, 0.0, ""), (0.31, 0.0, validity.OFF_DESIGN), (0.75, 0.5, ""), (0.1, 0.5, validity.OFF_DESIGN),
    (1.2, 0.0, validity.OUTSIDE), (1.2, 0.95, validity.OUTSIDE),
])
def test_the_mach_verdict_is_the_speed_notes_rule(mach, aero_mach, verdict):
    """One rule for the analysis's notes and the studies' note lines: a note exactly where
    the verdict is not empty."""
    assert validity.mach_verdict(mach, aero_mach) == verdict
    note = validity.speed_note("V_f", mach * A0, Flow(mach=aero_mach))
    assert (note is not None) == bool(verdict)


def test_speed_text():
    assert speed_text(231.41, A0) == "231.4 m/s (Mach 0.68)"
    assert mach_text(2.6) == "Mach 2.60, outside the theory"


def test_original_default_wing_is_outside_the_theory():
    """The issue's numbers: V_f 884 m/s is Mach 2.6, V_d 231 m/s is Mach 0.68."""
    a = analyze(load_wing(find_sample("builtup_fsw_original")))
    d = json.loads(json.dumps(analysis_json(a), allow_nan=False))
    assert d["speed_of_sound_m_s"] == pytest.approx(A0)
    assert d["flutter"]["mach"] == pytest.approx(2.598, abs=1e-3) and d["flutter"]["outside_theory"]
    assert d["divergence"]["mach"] == pytest.approx(0.680, abs=1e-3)
    assert not d["divergence"]["outside_theory"]
    assert [n for n in d["notes"] if n.startswith("validity:")] == [
        "validity: V_d = 231.4 m/s is Mach 0.68 (ISA sea level), but the aerodynamics are "
        "incompressible strip theory: compressibility at Mach 0.68 would raise the aerodynamic "
        f"forces by about 36 % (Prandtl–Glauert); {CONSISTENT}",
        "validity: V_f = 884.1 m/s is Mach 2.60 (ISA sea level): supersonic, outside the "
        "theory; no prediction for the wing"]
    console = Console(width=200, record=True)
    print_analysis(a, console)
    text = console.export_text()
    assert "V_f = 884.05 m/s (Mach 2.60, outside the theory)" in text
    assert "V_d = 231.41 m/s (Mach 0.68)" in text
    assert "884.1 m/s (Mach 2.60, outside the theory)" in flutter_summary(a)
    assert "V_f = 884.1 m/s (Mach 2.60, outside the theory) at 40.81 Hz" in model_summary(
        find_sample("builtup_fsw_original"), a)


def test_resized_default_wing_is_subsonic():
    """Below about Mach 0.6 at sea level, by V-g and p-k alike (and they agree), under the
    thin-walled box theory (the default)."""
    w = load_wing(find_sample("builtup_fsw"))
    vg, pk = analyze(w), analyze(w, method="pk")
    for a in (vg, pk):
        assert a.mach(a.divergence.speed_m_s) == pytest.approx(0.352, abs=1e-3)
        assert a.mach(a.flutter.speed_m_s) == pytest.approx(0.548, abs=1e-3)
    assert pk.flutter.speed_m_s == pytest.approx(vg.flutter.speed_m_s, rel=1e-6)
    assert w.analysis.max_speed == pytest.approx(A0, rel=1e-3)        # searched up to Mach 1
    assert "V_d = **119.9 m/s (Mach 0.35)**" in divergence_summary(vg)
    s = Summary.of(vg)
    assert s.speed_of_sound_m_s == pytest.approx(A0)


def test_a_slow_wing_has_no_validity_note():
    a = analyze(load_wing(find_sample("plate_pm45_n1")))
    assert a.mach(a.flutter.speed_m_s) < 0.3 and a.notes_on("validity") == []
