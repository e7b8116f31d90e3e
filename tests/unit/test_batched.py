"""Batched evaluation of many designs (issue 15): a study's chunk analysed together
(``Stages.analyze_many``, ``flutter.vg_many``) gives every point the answer it has alone."""
from __future__ import annotations

import math
from dataclasses import fields, replace

import numpy as np
import pytest

from solver import AeroOptions, Stages, load_wing
from solver.notes import Note
from solver.stability import flutter as fl
from solver.studies.study import (
    AirDensity,
    DamageLevel,
    DamageSite,
    PlyRotation,
    StudyPoint,
    StudyTask,
)
from wingviz.samples import find_sample


def _same(a, b, path: str) -> list[str]:
    """Where two values differ by more than 1e-9 (relative, 1e-12 absolute floor)."""
    if isinstance(a, float) and isinstance(b, float):
        return [] if abs(a - b) <= 1e-9 * max(abs(a), abs(b)) + 1e-12 else [f"{path}: {a!r} != {b!r}"]
    if isinstance(a, tuple) and isinstance(b, tuple) and len(a) == len(b):
        return [d for n, (x, y) in enumerate(zip(a, b)) for d in _same(x, y, f"{path}[{n}]")]
    if isinstance(a, Note) and isinstance(b, Note):
        return [] if a == b else [f"{path}: {a.text!r} != {b.text!r}"]
    return [] if a == b else [f"{path}: {a!r} != {b!r}"]


def _differences(batched: list[StudyPoint], alone: list[StudyPoint]) -> list[str]:
    """Every StudyPoint field of every point, batched against alone."""
    assert len(batched) == len(alone)
    return [d for n, (p, q) in enumerate(zip(batched, alone)) for f in fields(StudyPoint)
            for d in _same(getattr(p, f.name), getattr(q, f.name), f"point {n}.{f.name}")]


def _batched_and_alone(wing, study, values):
    batched = StudyTask(wing, study)(values)
    alone = [StudyTask(wing, study)([v])[0] for v in values]
    return batched, alone


def test_the_181_point_rotation_study_batched_equals_each_point_alone():
    """The default wing's 0..180 deg study in one batch, against every point analysed by
    itself (a batch of one: the one-design path), every StudyPoint field to 1e-9."""
    wing = load_wing(find_sample("builtup_fsw"))
    values = [math.radians(i) for i in range(181)]
    batched, alone = _batched_and_alone(wing, PlyRotation(), values)
    assert _differences(batched, alone) == []
    assert sum(p.flutter_speed_m_s is not None for p in batched) > 100      # not vacuous
    assert sum(p.divergence_speed_m_s is not None for p in batched) > 100
    assert any(p.flutter_hump for p in batched) and any(p.margin is not None for p in batched)


def test_a_damage_study_batched_equals_each_point_alone():
    wing = load_wing(find_sample("builtup_fsw"))
    study = DamageLevel(DamageSite((5,), "top", (3,)))
    values = list(np.linspace(0.0, 1.0, 11))
    batched, alone = _batched_and_alone(wing, study, values)
    assert _differences(batched, alone) == []
    assert batched[0].divergence_speed_m_s != batched[-1].divergence_speed_m_s


def test_a_doublet_lattice_study_batched_equals_each_point_alone():
    """Doublet-lattice designs go through the same batched V-g; their generalised forces
    are evaluated design by design (ForceBatch's general path), on one lattice."""
    wing = load_wing(find_sample("box_beam_ud"))
    wing = replace(wing, aero=AeroOptions(model="dlm", chordwise_boxes=4, spanwise_boxes=8))
    values = [math.radians(v) for v in (0.0, 20.0, 45.0, 90.0, 135.0)]
    batched, alone = _batched_and_alone(wing, PlyRotation(), values)
    assert _differences(batched, alone) == []
    # not vacuous: every design flutters (at 45 deg at 388.3 m/s, where p-k and a
    # 3000-point V-g grid put it too)
    assert all(p.flutter_speed_m_s is not None for p in batched)


def test_a_density_study_shares_the_structure_and_batches_the_flutter_problems():
    wing = load_wing(find_sample("goland"))
    values = [0.4, 0.8, 1.225, 2.0]
    batched, alone = _batched_and_alone(wing, AirDensity(), values)
    assert _differences(batched, alone) == []
    speeds = [p.flutter_speed_m_s for p in batched]
    assert speeds == sorted(speeds, reverse=True)          # denser air flutters sooner


def test_mixed_methods_and_mode_counts_in_one_batch_fall_back_where_they_must():
    """p-k designs are solved one by one, V-g designs of different modal sizes in separate
    batches: each still equals its own analysis."""
    w = load_wing(find_sample("goland"))
    wings = [w, replace(w, analysis=replace(w.analysis, method="pk")),
             replace(w, analysis=replace(w.analysis, modes=6)), w]
    many = Stages().analyze_many(wings)
    for a, wing in zip(many, wings):
        alone = Stages().analyze(wing)
        assert a.flutter.speed_m_s == pytest.approx(alone.flutter.speed_m_s, rel=1e-12)
        assert a.method == wing.analysis.method and len(a.modes) == wing.analysis.modes


def test_vg_many_is_each_vg_alone_on_synthetic_problems():
    """Two unrelated synthetic one-mode problems (a hump and a plain crossing) in one batch."""
    def problem(g_of_k):
        return lambda k: np.asarray(k, dtype=float)[:, None, None] ** 2 * (
            1j * g_of_k(np.atleast_1d(k)))[:, None, None]
    hump = problem(lambda k: 0.004 - 10.0 * np.log(k / 0.5) ** 2)
    plain = problem(lambda k: 0.1 - 0.2 * k)
    omega = [np.array([10.0]), np.array([12.0])]
    grid = np.geomspace(5, 0.02, 40)
    both = fl.vg_many(omega, [hump, plain], [2.0, 2.0], [1.0, 1.0], v_max=[1e4, 1e4],
                      structural_damping=[0.0, 0.0], k_grid=grid)
    for sol, om, Q in zip(both, omega, [hump, plain]):
        alone = fl.vg(om, Q, 2.0, 1.0, v_max=1e4, k_grid=grid)
        assert [(c.speed_m_s, c.onset) for c in sol.crossings] == \
            [(c.speed_m_s, c.onset) for c in alone.crossings]
    assert [c.onset for c in both[0].crossings] == [True, False]
