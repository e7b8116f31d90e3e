"""The staged analysis: stages reused by what they depend on (counted builds), equal to
``analyze``; the midpoint sections evaluated explicitly."""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

import solver.analysis as stages_module
from solver import AirDensity, PlyRotation, Stages, analysis_json, analyze, load_wing, run_study
from solver.aero import strip
from solver.structure import assembly, element
from wingviz.samples import find_sample


class Counter:
    """Wraps a function and counts its calls (``each``: the items of its first argument,
    for a function of many designs)."""

    def __init__(self, fn, each: bool = False):
        self.fn, self.calls, self.each = fn, 0, each

    def __call__(self, *args, **kwargs):
        self.calls += len(args[0]) if self.each else 1
        return self.fn(*args, **kwargs)


@pytest.fixture
def counted(monkeypatch):
    """Counters on the strip geometry build and the structure (designs built), modes and aero
    stages."""
    counts = {name: Counter(getattr(owner, attr), attr == "build_structures")
              for name, owner, attr in (
                  ("geometry", strip.StripModel, "geometry"),
                  ("structure", stages_module, "build_structures"),
                  ("modes", stages_module, "solve_modes"), ("operator", stages_module, "build_aero"))}
    monkeypatch.setattr(strip.StripModel, "geometry", lambda self, wing: counts["geometry"](self, wing))
    for name, attr in (("structure", "build_structures"), ("modes", "solve_modes"),
                       ("operator", "build_aero")):
        monkeypatch.setattr(stages_module, attr, counts[name])
    return counts


def test_a_layup_study_builds_the_strip_geometry_once(counted):
    wing = load_wing(find_sample("builtup_fsw"))
    values = [math.radians(v) for v in (0, 20, 40, 60, 80)]
    run_study(wing, PlyRotation(), values)
    assert counted["geometry"].calls == 1
    assert counted["structure"].calls == len(values)       # the layup changes every point


def test_a_weissinger_layup_study_builds_its_lifting_surface_once(counted):
    plate = load_wing(find_sample("plate_pm45_n1"))
    plate = replace(plate, aero=replace(plate.aero, finite_span="weissinger"))
    run_study(plate, PlyRotation(), [0.0, 0.3, 0.6])
    assert counted["geometry"].calls == 1
    assert counted["structure"].calls == 3


def test_a_density_study_builds_structure_modes_and_aerodynamics_once(counted):
    wing = load_wing(find_sample("goland"))
    result = run_study(wing, AirDensity(), [1.225, 0.9, 0.6, 0.4])
    for stage in ("geometry", "structure", "modes", "operator"):
        assert counted[stage].calls == 1, stage
    speeds = [p.flutter_speed_m_s for p in result.points]
    assert all(np.diff(speeds) > 0)                        # thinner air, faster flutter


def test_a_density_study_equals_fresh_analyses():
    wing = load_wing(find_sample("goland"))
    result = run_study(wing, AirDensity(), [1.225, 0.5])
    for p in result.points:
        fresh = analyze(replace(wing, flow=replace(wing.flow, density=p.value)))
        assert p.flutter_speed_m_s == pytest.approx(fresh.flutter.speed_m_s, rel=1e-12)
        assert p.divergence_speed_m_s == pytest.approx(fresh.divergence.speed_m_s, rel=1e-12)


def test_stages_give_what_analyze_gives():
    wing = load_wing(find_sample("builtup_fsw"))
    stages = Stages()
    first = analysis_json(stages.analyze(wing))
    again = analysis_json(stages.analyze(wing))            # every stage from memory
    assert first == again == analysis_json(analyze(wing))


def test_midpoint_sections_do_not_depend_on_the_gauss_rule(monkeypatch):
    """The midpoint is a station of its own: with 4 Gauss points (none at 0.5) the reported
    sections are still the midpoint's."""
    wing = load_wing(find_sample("builtup_fsw"))
    five = analyze(wing).sections
    rule = element.gauss_rule
    monkeypatch.setattr(element, "gauss_rule", lambda n=4: rule(4))
    four = analyze(wing)
    assert len(four.model.weights) == 4
    assert np.array_equal(four.sections.EI_eq, five.EI_eq)
    assert np.array_equal(four.sections.EI_eq, assembly.midpoint_sections(wing).EI_eq)
