"""Batched evaluation of many designs (issue 15): a study's chunk analysed together
(``Stages.analyze_many``, ``flutter.vg_many``, ``assemble_many``) gives every point the answer
it has alone."""
from __future__ import annotations

import math
from dataclasses import fields, replace

import numpy as np
import pytest

from solver import AeroOptions, Stages, load_wing
from solver.design.variables import DesignSpace, cover_groups, ply_variables
from solver.notes import Note
from solver.stability import flutter as fl
from solver.structure import assembly as assembly_module
from solver.structure import section as section_module
from solver.structure.assembly import assemble, assemble_many
from solver.structure.section import SectionProperties, section_properties, sections_properties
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


# ----------------------------------------------------------------------------- structures

def _theory(wing, theory: str):
    return replace(wing, analysis=replace(wing.analysis, box_theory=theory))


def _close(a: np.ndarray, b: np.ndarray, what: str, rel: float = 1e-12) -> None:
    """a equals b to ``rel`` relative to b's largest finite entry (infinities where b has them)."""
    a, b = np.asarray(a), np.asarray(b)
    finite = np.isfinite(b)
    assert np.array_equal(finite, np.isfinite(a)) and np.array_equal(a[~finite], b[~finite]), what
    scale = np.abs(b[finite]).max() if finite.any() else 0.0
    assert np.abs(a[finite] - b[finite]).max(initial=0.0) <= rel * scale, what


def _assert_same_models(many, alone) -> None:
    """Every model of ``many`` equals its one-design counterpart: K, M, every section
    property at every station, the recovery and the DOF map."""
    assert len(many) == len(alone)
    for n, (a, b) in enumerate(zip(many, alone)):
        _close(a.K.toarray(), b.K.toarray(), f"design {n}: K")
        _close(a.M.toarray(), b.M.toarray(), f"design {n}: M")
        for f in fields(SectionProperties):
            _close(getattr(a.props, f.name), getattr(b.props, f.name), f"design {n}: {f.name}")
        _close(a.recovery, b.recovery, f"design {n}: recovery")
        assert np.array_equal(a.dofs.loc, b.dofs.loc) and a.dofs.n == b.dofs.n, n


@pytest.mark.parametrize("theory", ["thin-walled", "paper"])
def test_assemble_many_of_a_rotation_batch_equals_each_design_alone(theory):
    wing = _theory(load_wing(find_sample("builtup_fsw")), theory)
    wings = [PlyRotation().wing_at(wing, math.radians(v)) for v in range(0, 181, 15)]
    _assert_same_models(assemble_many(wings), [assemble(w) for w in wings])


def test_a_rotation_batch_computes_each_segment_of_all_designs_as_one_section_stack(monkeypatch):
    """Designs that differ only in their ply angles share one box call per segment."""
    calls = []
    box = section_module._box
    monkeypatch.setattr(section_module, "_box", lambda *args: calls.append(len(args[2])) or box(*args))
    wing = load_wing(find_sample("builtup_fsw"))
    wings = [PlyRotation().wing_at(wing, math.radians(v)) for v in range(0, 181, 20)]
    assemble_many(wings)
    assert len(calls) == len(wing.segments)
    assert sum(calls) == len(wings) * wing.n_elements * 8        # 8 stations an element


def _thicker(wing, segment: int, ply: int, factor: float):
    """``wing`` with one top-cover ply of one segment ``factor`` times thicker (a section
    shape no other design shares)."""
    seg = wing.segments[segment]
    top = list(seg.section.top)
    top[ply] = replace(top[ply], thickness=top[ply].thickness * factor)
    segments = list(wing.segments)
    segments[segment] = replace(seg, section=replace(seg.section, top=tuple(top)))
    return replace(wing, segments=tuple(segments))


@pytest.mark.parametrize("theory", ["thin-walled", "paper"])
def test_assemble_many_of_a_mixed_batch_equals_each_design_alone(theory):
    """Damage levels up to a destroyed ply, a ply made thicker (unmergeable), the paper's
    first sizing, a plate wing, a beam wing and a design without warping correction, all in
    one call, in an order that interleaves them."""
    wing = _theory(load_wing(find_sample("builtup_fsw")), theory)
    damaged = [DamageLevel(DamageSite((5, 6), "top", (3,))).wing_at(wing, f) for f in (0.5, 1.0)]
    web = DamageLevel(DamageSite((2,), "web1", (1,))).wing_at(wing, 1.0)
    wings = [damaged[0], load_wing(find_sample("plate_pm45_n2")), _thicker(wing, 3, 2, 1.5),
             load_wing(find_sample("goland")), damaged[1], web,
             _theory(load_wing(find_sample("builtup_fsw_original")), theory),
             replace(wing, analysis=replace(wing.analysis, warping_correction=False)),
             _thicker(wing, 0, 0, 2.0), PlyRotation().wing_at(wing, 0.4),
             load_wing(find_sample("box_beam_ud"))]
    _assert_same_models(assemble_many(wings), [assemble(w) for w in wings])


def test_assemble_many_keeps_element_chunks_bounded(monkeypatch):
    """Batches larger than ELEMENT_CHUNK elements are built in chunks, with the same results."""
    monkeypatch.setattr(assembly_module, "ELEMENT_CHUNK", 20)
    wing = load_wing(find_sample("builtup_fsw"))
    wings = [PlyRotation().wing_at(wing, math.radians(v)) for v in range(0, 90, 10)]
    _assert_same_models(assemble_many(wings), [assemble(w) for w in wings])


def test_complex_plies_flow_through_a_stack_shared_with_real_designs():
    """A complex-step segment (solver.design) computed in one stack with a real design of the
    same shape: its properties, real and imaginary parts, are the ones it has alone; the real
    design's too, to round-off (its rows are computed in complex arithmetic; the ε-τ′
    coupling, a difference of products, keeps 1e-11 of them)."""
    wing = load_wing(find_sample("builtup_fsw"))
    space = DesignSpace(wing, ply_variables(wing, "angle", cover_groups(wing, "wing")))
    steps = np.zeros(space.n, dtype=complex)
    steps[0] = 1e-20j
    _, i, seg = next(iter(space.perturbed_segments(space.x0, steps)))
    real = PlyRotation().wing_at(wing, 0.3).segments[i]
    s = np.linspace(0.0, 1.0, 5)
    stepped, turned = sections_properties([(seg, s, None), (real, s, None)], span=wing.span,
                                          warping=True)
    alone = section_properties(seg, s, span=wing.span, warping=True)
    for f in fields(SectionProperties):
        a, b = getattr(stepped, f.name), getattr(alone, f.name)
        _close(a.real, b.real, f.name)
        _close(a.imag, b.imag, f.name)
        _close(getattr(turned, f.name).real, getattr(
            section_properties(real, s, span=wing.span, warping=True), f.name), f.name, 1e-10)
    assert np.abs(stepped.stiffness.imag).max() > 0


def test_analyze_many_builds_each_structure_once_and_keeps_one_object_per_key():
    wing = load_wing(find_sample("builtup_fsw"))
    turned = PlyRotation().wing_at(wing, 0.5)
    stages = Stages()
    first = stages.analyze_many([wing, turned, wing])
    assert first[0].model is first[2].model and first[0].model is not first[1].model
    again = stages.analyze_many([turned, wing])          # both in the memory
    assert again[0].model is first[1].model and again[1].model is first[0].model
