"""From a wing to its aeroelastic results, in public stages that studies can cache.

The stages, each a function of what it needs and nothing more:

1. :func:`build_structure` — sections, K, M (depends on the layup, damage, planform);
2. :func:`solve_modes` — natural modes (the structure and the number of modes);
3. :func:`build_aero` — the aerodynamic operator (the planform and ``[aero]``, through the
   model's geometry, and the structure's DOF map);
4. :func:`solve_divergence` and :func:`solve_flutter` — the final solves (density, speed
   range, damping, method); :func:`solve_margins` — every flutter branch's least-stable
   point below the critical speed; :func:`validity_notes` — the critical speeds' Mach numbers
   against the range of the theory.

:func:`analyze` runs them all. :class:`Stages` runs them with memory: a stage is rebuilt
only when its own inputs change, so a layup study builds the aerodynamic geometry once and
a density study builds the structure, the modes and the aerodynamic operator once.
"""
from __future__ import annotations

from collections.abc import Callable, Hashable, Sequence
from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import cast

import numpy as np

from solver import aero, resources, rules
from solver.aero.base import AeroOperator, AeroSummary, GeneralizedForces
from solver.kept import Kept
from solver.model import AnalysisOptions, BoxSection, Wing, element_sections
from solver.notes import Note, texts
from solver.rules import ModelError
from solver.stability import divergence as div
from solver.stability import flutter as fl
from solver.stability import margins as mg
from solver.stability import validity
from solver.structure.assembly import Model, assemble_many
from solver.structure.damage import damage_factors
from solver.structure.modes import Modes, NoStiffnessError, natural_modes
from solver.structure.section import SectionProperties


@dataclass(frozen=True)
class Flutter:
    """The critical flutter point: speed [m/s], frequency, reduced frequency k = ω b_ref/V,
    the natural mode (1-based) whose branch goes unstable, the method, ``hump`` (the branch
    returns stable at a higher speed) and the complex mode shape (n,) (largest DOF = 1)."""

    speed_m_s: float
    frequency_rad_s: float
    reduced_frequency: float
    mode: int
    method: str
    hump: bool
    shape: np.ndarray

    @property
    def frequency_hz(self) -> float:
        return self.frequency_rad_s / (2 * np.pi)


@dataclass(frozen=True)
class Structure:
    """Stage 1: the assembled ``model`` and the ``sections`` at the element midpoints (e,)."""

    model: Model
    sections: SectionProperties
    notes: tuple[Note, ...]


@dataclass(frozen=True)
class Analysis:
    """Everything ``analyze`` found. ``sections`` are at the element midpoints (e,);
    ``solution`` holds the flutter curves and every crossing; ``margins`` each tracked
    branch's least-stable point (:mod:`solver.stability.margins`); ``notes`` explain missing,
    degenerate or doubtful results; ``speed_of_sound_m_s`` gives every speed its Mach number;
    ``aero`` says which aerodynamic model ran and how; ``forces`` and ``b_ref`` are its
    generalised forces and reference length, kept for :attr:`flutter_curves`."""

    wing: Wing
    model: Model
    sections: SectionProperties
    modes: Modes | None
    divergence: div.Divergence | None
    flutter: Flutter | None
    solution: fl.FlutterSolution | None
    method: str
    notes: tuple[Note, ...]
    margins: tuple[mg.Margin, ...]
    speed_of_sound_m_s: float
    aero: AeroSummary | None = None
    forces: GeneralizedForces | None = field(default=None, repr=False, compare=False)
    b_ref: float | None = field(default=None, repr=False, compare=False)

    @property
    def layout(self):
        return self.model.layout

    @cached_property
    def flutter_curves(self) -> fl.Curves | None:
        """The tracked branches to draw: V-g's on :data:`~solver.stability.flutter.DISPLAY_POINTS`
        reduced frequencies (:func:`~solver.stability.flutter.vg_curves`, computed once: the
        solve's own grid is coarser), p-k's as solved; None without a flutter solution."""
        if self.solution is None:
            return None
        if self.method != "vg" or self.forces is None or self.b_ref is None or self.modes is None:
            return self.solution.curves
        return fl.vg_curves(self.modes.frequencies_rad_s, self.forces, self.wing.flow.density,
                            self.b_ref, v_max=self.wing.analysis.max_speed)

    @property
    def mass(self) -> float:
        """Structural plus non-structural mass [kg]."""
        return self.model.mass

    def notes_on(self, topic: str) -> list[str]:
        """The texts of the notes on ``topic`` ("structure", "divergence", "flutter", ...)."""
        return texts(self.notes, topic)  # type: ignore[arg-type]

    def mach(self, speed_m_s: float) -> float:
        """The Mach number of ``speed_m_s`` [m/s] in the wing's flow."""
        return speed_m_s / self.speed_of_sound_m_s

    @property
    def neutral_damping(self) -> float:
        """The damping at which a branch is neutrally stable: g_s for V-g (its g is the
        damping required), 0 for p-k (its g already includes g_s)."""
        return mg.neutral_level(self.method, self.wing.analysis.structural_damping)

    @property
    def least_margin(self) -> mg.Margin | None:
        """The tracked branch that comes closest to instability below the critical speed
        without reaching it (the smallest positive distance to the neutral damping), or None."""
        return mg.closest(self.margins, self.neutral_damping)


# ----------------------------------------------------------------------------- stages

def build_structure(wing: Wing) -> Structure:
    """Stage 1: sections at the Gauss stations and element midpoints, element matrices, K, M."""
    return build_structures([wing])[0]


def build_structures(wings: Sequence[Wing]) -> list[Structure]:
    """:func:`build_structure` of every wing of ``wings``, built together
    (:func:`~solver.structure.assembly.assemble_many`): each equals the one built alone."""
    return [Structure(model, model.midpoint_props, tuple(_destroyed_covers(wing)))
            for wing, model in zip(wings, assemble_many(wings))]


def solve_modes(structure: Structure, count: int) -> Modes:
    """Stage 2: the ``count`` lowest natural modes (NoStiffnessError if K is singular)."""
    return natural_modes(structure.model, count)


def build_aero(wing: Wing, structure: Structure, geometry: object = None) -> AeroOperator:
    """Stage 3: the wing's aerodynamic operator (``[aero] model``) on ``structure``;
    ``geometry`` is the model's planform part when already built for this planform."""
    model = aero.aero_model(wing.aero.model)
    if geometry is None:
        geometry = model.geometry(wing)
    return model.operator(geometry, structure.model)


def solve_divergence(operator: AeroOperator, structure: Structure, density: float,
                     max_speed: float) -> tuple[div.Divergence | None, tuple[Note, ...]]:
    """Stage 4a: static divergence (Eq. 25) and what to note about it."""
    A0 = operator.steady()
    rules.finite(A0, "the steady aerodynamic stiffness")
    found = div.divergence(A0, structure.model.K, density)
    if found is None:
        return None, (Note("divergence", "divergence: none at any speed (Eq. 25 has no "
                                         "positive real eigenvalue)"),)
    if found.speed_m_s > max_speed:
        return None, (Note("divergence", f"divergence: none below {max_speed:g} m/s "
                                         f"(Eq. 25 gives {found.speed_m_s:.5g} m/s)"),)
    return found, ()


def solve_flutter(structure: Structure, modes: Modes, forces: GeneralizedForces, b_ref: float,
                  density: float, options: AnalysisOptions,
                  solution: fl.FlutterSolution | None = None
                  ) -> tuple[fl.FlutterSolution, Flutter | None, tuple[Note, ...]]:
    """Stage 4b: flutter by V-g or p-k (``options.method``) on the modal basis; ``solution``
    is the method's solution when already solved (a batch of designs, :meth:`Stages.analyze_many`)."""
    if solution is None:
        solve = fl.pk if options.method == "pk" else fl.vg
        solution = solve(modes.frequencies_rad_s, forces, density, b_ref,
                         v_max=options.max_speed, structural_damping=options.structural_damping)
    sol = solution
    flutter = _flutter_point(modes, sol, options.method)
    if flutter is None:
        note = Note("flutter", f"flutter: none below {options.max_speed:g} m/s in the "
                               f"{len(modes)}-mode basis")
        return sol, None, (note,) + set_aside_note(sol)
    if flutter.hump:
        hump = _hump_note(sol, flutter, modes, forces, b_ref, density, options)
        return sol, flutter, (hump,) + set_aside_note(sol)
    return sol, flutter, set_aside_note(sol)


def solve_margins(modes: Modes, forces: GeneralizedForces, b_ref: float, density: float,
                  options: AnalysisOptions, sol: fl.FlutterSolution, speed_of_sound: float
                  ) -> tuple[tuple[mg.Margin, ...], tuple[Note, ...]]:
    """Stage 4c: every branch's least-stable point below the critical flutter speed (the
    searched range when there is none), and a note on those within NEAR_NEUTRAL of it."""
    c = sol.critical
    limit = options.max_speed if c is None else c.speed_m_s
    if options.method == "pk":
        margins = mg.pk_margins(modes.frequencies_rad_s, forces, density, b_ref, sol, limit,
                                options.structural_damping)
    else:
        margins = mg.vg_margins(modes.frequencies_rad_s, forces, density, b_ref, sol, limit)
    neutral = mg.neutral_level(options.method, options.structural_damping)
    close = mg.near_neutral(margins, neutral)
    if not close:
        return margins, ()
    parts = []
    for m in close:
        assert m.damping is not None and m.speed_m_s is not None
        mach = m.speed_m_s / speed_of_sound
        outside = f", {validity.OUTSIDE}" if validity.outside_theory(mach) else ""
        parts.append(("" if len(close) == 1 else f"mode {m.mode} ")
                     + f"g = {m.damping:.2g} at {m.speed_m_s:.4g} m/s (Mach {mach:.2f}{outside})")
    level = f"g_s = {neutral:g}" if options.method == "vg" else "g = 0"
    where = "in the searched range" if c is None else "below the flutter speed"
    who = (f"mode {close[0].mode} comes" if len(close) == 1
           else f"modes {', '.join(str(m.mode) for m in close)} come")
    text = (f"margin: {who} within {mg.NEAR_NEUTRAL:g} of instability ({level}) {where} "
            f"without crossing it, least stable at {'; '.join(parts)}; a change of that size "
            "(damage, mass, less structural damping) can move the flutter point there")
    return margins, (Note("margin", text),)


def validity_notes(wing: Wing, divergence: div.Divergence | None, flutter: Flutter | None
                   ) -> tuple[Note, ...]:
    """Notes on the critical speeds whose Mach number is not the one their aerodynamics hold at."""
    notes = []
    for what, found in (("V_d", divergence), ("V_f", flutter)):
        text = (None if found is None else
                validity.speed_note(what, found.speed_m_s, wing.flow, wing.aero.model))
        if text:
            notes.append(Note("validity", text))
    return tuple(notes)


def set_aside_note(sol: fl.FlutterSolution) -> tuple[Note, ...]:
    """A note on the crossings of g = g_s set aside as numerically meaningless."""
    gone = sol.set_aside
    if not gone:
        return ()
    c = gone[0]
    more = f" (and {len(gone) - 1} more)" if len(gone) > 1 else ""
    return (Note("flutter", f"flutter: {len(gone)} crossing{'s' if len(gone) > 1 else ''} of the "
                            f"neutral damping set aside as numerically meaningless, not flutter: "
                            f"mode {c.branch + 1} at {c.speed_m_s:.4g} m/s (k = "
                            f"{c.reduced_frequency:.3g}, {c.frequency_rad_s / (2 * np.pi):.4g} Hz): "
                            f"{c.set_aside}{more}"),)


def _destroyed_covers(wing: Wing) -> list[Note]:
    """Structure notes on elements that have lost a whole cover (or laminate)."""
    notes: list[Note] = []
    if not wing.damage:
        return notes
    for e, (sec, factors) in enumerate(zip(element_sections(wing.segments), damage_factors(wing))):
        gone = [name for name, f in zip(("top", "bottom"), factors[:2])
                if len(f) and np.all(f == 0.0)]
        if not gone:
            continue
        if not isinstance(sec, BoxSection):
            text = f"element {e + 1}: the whole laminate has lost its stiffness"
        elif len(gone) == 2:
            text = (f"element {e + 1}: both covers have lost their stiffness; only the webs and "
                    "stringers remain")
        else:
            text = (f"element {e + 1}: the whole {gone[0]} cover has lost its stiffness; only the "
                    "other cover's own bending remains (speeds fall to a few % of intact)")
        notes.append(Note("structure", text))
    return notes


def _no_stiffness_note(wing: Wing) -> Note:
    """The one note of a wing without stiffness: where every ply is lost, if that is why."""
    lost = [e + 1 for e, factors in enumerate(damage_factors(wing))
            if sum(len(f) for f in factors) and all(np.all(f == 0.0) for f in factors)]
    if lost and len(lost) == wing.n_elements:
        where = "every ply of every element has lost its stiffness (100 % damage), so "
    elif lost:
        s = "s" if len(lost) > 1 else ""
        where = (f"every ply of element{s} {', '.join(map(str, lost))} has lost its stiffness "
                 "(100 % damage), so ")
    else:
        where = ""
    return Note("structure", f"no stiffness: {where}the structure cannot resist some motion (its "
                             "stiffness matrix is singular); it has no natural modes and no "
                             "divergence or flutter speed")


def _flutter_point(modes: Modes, sol: fl.FlutterSolution, method: str) -> Flutter | None:
    c = sol.critical
    if c is None:
        return None
    hump = sol.recovery is not None
    q = modes.shapes @ c.vector
    q = q / q[np.argmax(np.abs(q))]
    return Flutter(c.speed_m_s, c.frequency_rad_s, c.reduced_frequency, c.branch + 1, method, hump, q)


def _hump_note(sol: fl.FlutterSolution, flutter: Flutter, modes: Modes,
               forces: GeneralizedForces, b_ref: float, density: float,
               options: AnalysisOptions) -> Note:
    """How far a hump mode's branch goes unstable: its refined peak damping between onset and
    recovery."""
    c, end = sol.critical, sol.recovery
    assert c is not None and end is not None
    peak = mg.hump_peak(options.method, modes.frequencies_rad_s, forces, density, b_ref,
                        options.structural_damping, sol, c, end)
    return Note("flutter", f"flutter: mode {flutter.mode} is a hump mode, unstable from "
                           f"{c.speed_m_s:.4g} to {end.speed_m_s:.4g} m/s with a peak g of "
                           f"{peak:.3g}; structural damping above that suppresses it")


def _no_stiffness(wing: Wing, structure: Structure) -> Analysis:
    """The analysis of a wing without stiffness: no modes, speeds or margins; one note why."""
    return Analysis(wing, structure.model, structure.sections, None, None, None, None,
                    wing.analysis.method, (_no_stiffness_note(wing),), (),
                    validity.speed_of_sound(wing.flow), AeroSummary(wing.aero.model, wing.flow.mach))


# ----------------------------------------------------------------------------- running

@dataclass(frozen=True)
class _Keys:
    """What each stage of one wing depends on."""

    structure: Hashable
    modes: Hashable
    geometry: Hashable
    operator: Hashable
    forces: Hashable

    @classmethod
    def of(cls, wing: Wing) -> _Keys:
        structure = _Key((wing.segments, wing.damage, wing.analysis.warping_correction,
                          wing.analysis.box_theory))
        modes = _Key((structure, wing.analysis.modes))
        model = aero.aero_model(wing.aero.model)
        geometry = _Key((model.name, model.geometry_key(wing)))
        return cls(structure, modes, geometry, _Key((geometry, structure)),
                   _Key((geometry, modes)))


class _Key:
    """A stage key that hashes its (deeply nested, frozen) value once."""

    __slots__ = ("value", "_hash")

    def __init__(self, value: Hashable):
        self.value, self._hash = value, hash(value)

    def __hash__(self) -> int:
        return self._hash

    def __eq__(self, other: object) -> bool:
        return (isinstance(other, _Key) and self._hash == other._hash
                and (self.value is other.value or self.value == other.value))


class Stages:
    """:func:`analyze` with memory: each stage is kept, by the inputs it depends on, and
    rebuilt only when they change. ``size``: how many values of each stage are kept."""

    def __init__(self, size: int = 2):
        self._memo: dict[str, Kept[object]] = {
            name: Kept(size) for name in ("structure", "modes", "geometry", "operator", "forces")}

    def _get(self, stage: str, key: Hashable, build: Callable[[], object]):
        return self._memo[stage].get(key, build)

    def structure(self, wing: Wing, keys: _Keys | None = None) -> Structure:
        """Stage 1 of ``wing`` (see :func:`build_structure`)."""
        keys = keys or _Keys.of(wing)
        return self._get("structure", keys.structure, lambda: build_structure(wing))

    def modes(self, wing: Wing, keys: _Keys | None = None) -> Modes:
        """Stage 2 of ``wing`` (see :func:`solve_modes`)."""
        keys = keys or _Keys.of(wing)
        return self._get("modes", keys.modes,
                         lambda: solve_modes(self.structure(wing, keys), wing.analysis.modes))

    def geometry(self, wing: Wing, keys: _Keys | None = None) -> object:
        """The planform part of stage 3 (the model's ``geometry``), shared by every wing of
        the same planform, ``[aero]`` table and Mach number."""
        keys = keys or _Keys.of(wing)
        return self._get("geometry", keys.geometry,
                         lambda: aero.aero_model(wing.aero.model).geometry(wing))

    def operator(self, wing: Wing, keys: _Keys | None = None) -> AeroOperator:
        """Stage 3 of ``wing`` (see :func:`build_aero`), on its shared geometry."""
        keys = keys or _Keys.of(wing)
        geometry = self.geometry(wing, keys)
        return self._get("operator", keys.operator,
                         lambda: build_aero(wing, self.structure(wing, keys), geometry))

    def forces(self, wing: Wing, keys: _Keys | None = None) -> GeneralizedForces:
        """The generalised aerodynamic forces of ``wing``'s modal basis."""
        keys = keys or _Keys.of(wing)
        return self._get("forces", keys.forces, lambda: self.operator(wing, keys).generalized(
            self.modes(wing, keys).shapes))

    def analyze(self, wing: Wing) -> Analysis:
        """Sections, natural modes, divergence (Eq. 25) and flutter (V-g or p-k) of ``wing``:
        :meth:`analyze_many` of one design."""
        return self.analyze_many([wing])[0]

    def analyze_many(self, wings: Sequence[Wing]) -> list[Analysis]:
        """:meth:`analyze` of every wing of ``wings``, in order. The V-g problems of all the
        wings with the same number of modes are solved as one batch
        (:func:`~solver.stability.flutter.vg_many`: each design's answer is the one it has
        alone); the stages before are each wing's own, shared through the memory of these
        stages (a layup study builds its aerodynamic geometry once); p-k runs design by
        design. The structures not in the memory are built together (:func:`build_structures`)."""
        keys = [_Keys.of(w) for w in wings]
        if wings:                           # the one that needs most: if it fits, all do
            big = max(wings, key=lambda w: resources.analysis_bytes(w.n_elements,
                                                                      w.analysis.modes))
            resources.check_memory(big.n_elements, big.analysis.modes)
        structures = self._structures(wings, keys)
        fronts = [self._front(w, k, s) for w, k, s in zip(wings, keys, structures)]
        batches: dict[int, list[int]] = {}
        for n, f in enumerate(fronts):
            if isinstance(f, _Front) and f.wing.analysis.method == "vg":
                batches.setdefault(len(f.modes), []).append(n)
        solutions: dict[int, fl.FlutterSolution] = {}
        for members in batches.values():
            fs = [f for f in (fronts[n] for n in members) if isinstance(f, _Front)]
            found = fl.vg_many([f.modes.frequencies_rad_s for f in fs], [f.forces for f in fs],
                               [f.wing.flow.density for f in fs], [f.b_ref for f in fs],
                               v_max=[f.wing.analysis.max_speed for f in fs],
                               structural_damping=[f.wing.analysis.structural_damping
                                                   for f in fs])
            solutions.update(zip(members, found))
        return [f if isinstance(f, Analysis) else _finish(f, solutions.get(n))
                for n, f in enumerate(fronts)]

    def _structures(self, wings: Sequence[Wing], keys: list[_Keys]) -> list[Structure]:
        """Stage 1 of every wing: the memory's where it has it, the others built together (one
        per key: the same key, the same object)."""
        memo = self._memo["structure"].items
        known: dict[Hashable, Structure] = {k.structure: cast(Structure, memo[k.structure])
                                            for k in keys if k.structure in memo}
        missing: dict[Hashable, Wing] = {}
        for w, k in zip(wings, keys):
            if k.structure not in known:
                missing.setdefault(k.structure, w)
        known.update(zip(missing, build_structures(list(missing.values()))))
        return [known[k.structure] for k in keys]

    def _front(self, wing: Wing, keys: _Keys, structure: Structure) -> Analysis | _Front:
        """Stages 1-4a of ``wing`` on its ``structure`` (kept in the memory for the stages
        after), or its whole analysis when it has no stiffness."""
        opts = wing.analysis
        structure = self._get("structure", keys.structure, lambda: structure)
        try:
            modes = self.modes(wing, keys)
        except NoStiffnessError:
            return _no_stiffness(wing, structure)
        operator = self.operator(wing, keys)
        summary = aero.aero_model(wing.aero.model).summary(self.geometry(wing, keys), wing)
        divergence, d_notes = solve_divergence(operator, structure, wing.flow.density,
                                               opts.max_speed)
        return _Front(wing, structure, modes, self.forces(wing, keys), operator.b_ref, summary,
                      divergence, d_notes)


@dataclass(frozen=True)
class _Front:
    """What one wing's analysis has before its flutter solve."""

    wing: Wing
    structure: Structure
    modes: Modes
    forces: GeneralizedForces
    b_ref: float
    summary: AeroSummary
    divergence: div.Divergence | None
    d_notes: tuple[Note, ...]


def _finish(f: _Front, solution: fl.FlutterSolution | None) -> Analysis:
    """The analysis of ``f`` from its flutter ``solution`` (solved here if None)."""
    wing, opts, structure, modes = f.wing, f.wing.analysis, f.structure, f.modes
    sol, flutter, f_notes = solve_flutter(structure, modes, f.forces, f.b_ref, wing.flow.density,
                                          opts, solution)
    a = validity.speed_of_sound(wing.flow)
    margins, m_notes = solve_margins(modes, f.forces, f.b_ref, wing.flow.density, opts, sol, a)
    notes = (structure.notes + f.summary.notes + f.d_notes + f_notes + m_notes
             + validity_notes(wing, f.divergence, flutter))
    return Analysis(wing, structure.model, structure.sections, modes, f.divergence, flutter,
                    sol, opts.method, notes, margins, a, f.summary, f.forces, f.b_ref)


def analyze(wing: Wing, options: AnalysisOptions | None = None, **changes) -> Analysis:
    """Sections, natural modes, divergence (Eq. 25) and flutter (V-g or p-k) of ``wing``.

    ``options`` replaces the file's ``[analysis]`` table as a whole; ``changes`` (e.g.
    ``method="pk"``) change single fields of it, keeping the rest as the file has them.
    """
    if options is not None or changes:
        wing = replace(wing, analysis=replace(options or wing.analysis, **changes))
    return Stages(size=1).analyze(wing)


# ----------------------------------------------------------------------------- matched point

@dataclass(frozen=True)
class MatchedPoint:
    """Matched-point flutter: the ``analysis`` at the Mach number ``mach`` that equals its own
    flutter speed over the speed of sound [m/s] of the flow's altitude, found in
    ``iterations`` analyses (``converged`` False when there is no flutter, or it would be
    at Mach >= 1); ``history`` the (Mach, flutter speed [m/s] or None) of each analysis."""

    analysis: Analysis
    mach: float
    speed_of_sound: float
    iterations: int
    converged: bool
    history: tuple[tuple[float, float | None], ...]


MATCH_TOLERANCE = 1e-3
"""The matched point is converged when the Mach number changes by less than this."""
MAX_MATCH_MACH = 0.99
"""The largest Mach number the matched-point iteration analyses at (subsonic theory)."""


def match_mach(wing: Wing, *, tolerance: float = MATCH_TOLERANCE, iterations: int = 12,
               stages: Stages | None = None) -> MatchedPoint:
    """Iterate the Mach number to V_f / a(altitude) until it changes by less than
    ``tolerance`` (the secant method on M - V_f(M)/a after the first step). The wing must
    give ``[flow] altitude`` (ModelError at ``flow.altitude`` otherwise)."""
    if wing.flow.altitude is None:
        raise ModelError("the matched point needs [flow] altitude: the speed of sound comes from "
                         "the standard atmosphere there (the file gives a density only)",
                         "flow.altitude")
    stages = stages or Stages(size=1)
    sound = wing.flow.speed_of_sound
    mach = wing.flow.mach
    history: list[tuple[float, float | None]] = []
    previous: tuple[float, float] | None = None
    for i in range(1, iterations + 1):
        a = stages.analyze(replace(wing, flow=replace(wing.flow, mach=mach)))
        speed = None if a.flutter is None else a.flutter.speed_m_s
        history.append((mach, speed))
        if speed is None:
            return _matched(a, mach, sound, i, False, history,
                            "matched point: none, there is no flutter at Mach "
                            f"{mach:.3f}")
        residual = speed / sound - mach
        if abs(residual) < tolerance:
            return _matched(a, mach, sound, i, True, history,
                            f"matched point: Mach {mach:.4f} = V_f/a at {wing.flow.altitude:g} m "
                            f"(a = {sound:.5g} m/s) after {i} analyses")
        step = residual
        if previous is not None and residual != previous[1]:
            step = -residual * (mach - previous[0]) / (residual - previous[1])
        previous = (mach, residual)
        if mach + step >= MAX_MATCH_MACH:
            if mach >= MAX_MATCH_MACH:
                return _matched(a, mach, sound, i, False, history,
                                f"matched point: none below Mach {MAX_MATCH_MACH:g} (flutter "
                                f"at {speed:.4g} m/s is Mach {speed / sound:.3f}: outside "
                                "subsonic theory)")
            step = MAX_MATCH_MACH - mach
        mach = max(mach + step, 0.0)
    return _matched(a, history[-1][0], sound, iterations, False, history,
                    f"matched point: not converged in {iterations} analyses (last Mach "
                    f"{history[-1][0]:.4f})")


def _matched(a: Analysis, mach: float, sound: float, iterations: int, converged: bool,
             history: list, text: str) -> MatchedPoint:
    a = replace(a, notes=a.notes + (Note("flutter", text),))
    return MatchedPoint(a, mach, sound, iterations, converged, tuple(history))


# ----------------------------------------------------------------------------- mesh extrapolation

@dataclass(frozen=True)
class MeshExtrapolation:
    """Richardson extrapolation of the doublet-lattice flutter point in the spanwise boxes:
    the ``fine`` analysis (the wing's own mesh), a ``coarse`` one with about half its
    spanwise boxes, their ``ratio`` of spanwise boxes, and the speed [m/s] and frequency
    [rad/s] extrapolated to infinitely many (None without flutter on both meshes)."""

    fine: Analysis
    coarse: Analysis
    ratio: float
    speed_m_s: float | None
    frequency_rad_s: float | None


def mesh_extrapolation(wing: Wing, stages: Stages | None = None) -> MeshExtrapolation:
    """The flutter point of ``wing`` (``[aero] model = "dlm"``) extrapolated to an infinitely
    fine spanwise mesh from its own mesh and one with half as many spanwise boxes per
    segment (rounded up): flutter speed converges at first order in them, so
    f_∞ = f_h + (f_h - f_H) / (r - 1), r the ratio of box counts."""
    from solver.aero.panels import box_counts

    if wing.aero.model != "dlm":
        raise ModelError('mesh extrapolation needs the doublet lattice ([aero] model = "dlm")',
                         "aero.model")
    stages = stages or Stages(size=1)
    chordwise, spanwise = box_counts(wing)
    half = tuple(-(-n // 2) for n in spanwise)
    if sum(half) == sum(spanwise):
        raise ModelError("mesh extrapolation needs at least 2 spanwise boxes in a segment",
                         "aero.spanwise_boxes")
    coarse_wing = replace(wing, aero=replace(wing.aero, chordwise_boxes=chordwise,
                                             spanwise_boxes=half))
    fine, coarse = stages.analyze(wing), stages.analyze(coarse_wing)
    r = sum(spanwise) / sum(half)
    if fine.flutter is None or coarse.flutter is None:
        return MeshExtrapolation(fine, coarse, r, None, None)
    f, c = fine.flutter, coarse.flutter
    return MeshExtrapolation(fine, coarse, r, f.speed_m_s + (f.speed_m_s - c.speed_m_s) / (r - 1),
                             f.frequency_rad_s + (f.frequency_rad_s - c.frequency_rad_s) / (r - 1))


# ----------------------------------------------------------------------------- box pressures

def box_pressures(a: Analysis, shape: str, stages: Stages | None = None):
    """The doublet lattice's Δc_p (nb,) on the boxes of its mesh of the analysis' ``shape``:
    "flutter" (complex, the flutter mode at its reduced frequency, per unit of the mode's
    largest DOF) or "divergence" (real, the steady lattice on the divergence shape). Returns
    (mesh, Δc_p); ValueError when the wing's model is not the doublet lattice or it has no
    such shape."""
    from solver.aero.dlm import DLMOperator

    if a.wing.aero.model != "dlm":
        raise ValueError('box pressures need the doublet lattice ([aero] model = "dlm")')
    op = (stages or Stages(size=1)).operator(a.wing)
    assert isinstance(op, DLMOperator)
    mesh = op.lattice.mesh
    if shape == "flutter":
        if a.flutter is None:
            raise ValueError(f"{a.wing.name}: no flutter in the searched range")
        return mesh, op.pressures(a.flutter.shape)(a.flutter.reduced_frequency)[0]
    if shape == "divergence":
        if a.divergence is None:
            raise ValueError(f"{a.wing.name}: no divergence in the searched range")
        return mesh, (op.lattice.aic[0] @ (-op.spline.slope @ a.divergence.shape)).real
    raise ValueError(f"unknown shape {shape!r}: flutter or divergence")
