"""Parameter studies: divergence and flutter as one design parameter varies.

A study is an object that makes the wing at each value of its parameter
(:class:`PlyRotation`, :class:`DamageLevel`, :class:`SweepAngle`, :class:`AirDensity`);
:func:`run_study` analyses the wing at every value, on an executor
(:mod:`solver.studies.executor`), sharing what the values do not change
(:class:`~solver.analysis.Stages`). Values are radians for angles, fractions for damage,
kg/m³ for density; degrees only at the JSON boundary (:mod:`solver.io.results`).
"""
from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import ClassVar, Protocol

from solver.analysis import Analysis, Stages
from solver.model import BeamSection, Wing
from solver.notes import Note
from solver.rules import ModelError
from solver.studies.executor import Executor, Failed, Serial, run_tasks
from solver.studies.variations import rotate_plies, with_damage, with_density, with_sweep

Progress = Callable[[int, int], None]
"""Called with (points done, total points) as a study advances."""


class Study(Protocol):
    """One design parameter: ``kind`` names it, ``is_angle`` says it is an angle [rad]
    (shown in degrees); ``title`` names the study, ``parameter`` describes the parameter
    with its display unit and ``column`` is its short table heading."""

    kind: ClassVar[str]
    is_angle: ClassVar[bool]
    title: ClassVar[str]
    parameter: ClassVar[str]
    column: ClassVar[str]

    def wing_at(self, wing: Wing, value: float) -> Wing:
        """``wing`` at parameter ``value`` (ValueError naming what is wrong if it can't be)."""
        ...


@dataclass(frozen=True)
class PlyRotation:
    """The paper's orientation parameter: every ply of every cover rotated by the value [rad]."""

    kind: ClassVar[str] = "rotate"
    is_angle: ClassVar[bool] = True
    title: ClassVar[str] = "ply orientation study"
    parameter: ClassVar[str] = "orientation parameter: rotation of every ply (deg)"
    column: ClassVar[str] = "ply rotation °"

    def wing_at(self, wing: Wing, value: float) -> Wing:
        if all(isinstance(s.section, BeamSection) for s in wing.segments):
            raise ModelError("the wing has no plies to rotate: every segment is a beam "
                             "section with given stiffnesses")
        return rotate_plies(wing, value)


@dataclass(frozen=True)
class DamageSite:
    """The plies a damage study weakens: elements and plies 1-based, skin "top" | "bottom"."""

    elements: tuple[int, ...]
    skin: str
    plies: tuple[int, ...]


@dataclass(frozen=True)
class DamageLevel:
    """The fraction of stiffness lost by the plies of ``site``."""

    site: DamageSite
    kind: ClassVar[str] = "damage"
    is_angle: ClassVar[bool] = False
    title: ClassVar[str] = "damage study"
    parameter: ClassVar[str] = "fraction of stiffness lost"
    column: ClassVar[str] = "fraction lost"

    def wing_at(self, wing: Wing, value: float) -> Wing:
        s = self.site
        return with_damage(wing, s.elements, s.skin, s.plies, value)


@dataclass(frozen=True)
class SweepAngle:
    """The sweep of every segment [rad]."""

    kind: ClassVar[str] = "sweep_angle"
    is_angle: ClassVar[bool] = True
    title: ClassVar[str] = "sweep angle study"
    parameter: ClassVar[str] = "sweep angle of every segment (deg, positive = tip aft)"
    column: ClassVar[str] = "sweep °"

    def wing_at(self, wing: Wing, value: float) -> Wing:
        return with_sweep(wing, value)


@dataclass(frozen=True)
class AirDensity:
    """The air density [kg/m³] (the structure, modes and aerodynamics are built once)."""

    kind: ClassVar[str] = "density"
    is_angle: ClassVar[bool] = False
    title: ClassVar[str] = "air density study"
    parameter: ClassVar[str] = "air density (kg/m³)"
    column: ClassVar[str] = "density kg/m³"

    def wing_at(self, wing: Wing, value: float) -> Wing:
        return with_density(wing, value)


@dataclass(frozen=True)
class StudyPoint:
    """One parameter value [rad, fraction or kg/m³] and what the analysis found there: speeds
    [m/s] and frequency [Hz] (None when there is none in the searched range), the flutter
    mode (1-based), the analysis notes; ``flutter_hump`` (the flutter branch returns stable
    at a higher speed); the closest approach to instability of any branch below the flutter
    speed (``margin``: how far its least-stable damping is below the neutral level, with its
    mode and speed [m/s]; None when no branch has one) and ``near_neutral`` (it is within
    NEAR_NEUTRAL); the speed of sound [m/s] that gives the Mach numbers; ``no_stiffness``:
    the wing cannot resist some motion (no modes, no speeds: every ply of an element lost)."""

    value: float
    divergence_speed_m_s: float | None
    flutter_speed_m_s: float | None
    flutter_frequency_hz: float | None
    flutter_mode: int | None
    notes: tuple[Note, ...]
    flutter_hump: bool | None = None
    margin: float | None = None
    margin_mode: int | None = None
    margin_speed_m_s: float | None = None
    near_neutral: bool = False
    speed_of_sound_m_s: float | None = None
    no_stiffness: bool = False
    error: str | None = None

    @classmethod
    def failed(cls, value: float, error: str) -> StudyPoint:
        """The point at ``value`` whose analysis failed with ``error``."""
        return cls(float(value), None, None, None, None, (), error=error)

    @classmethod
    def of(cls, value: float, a: Analysis) -> StudyPoint:
        d, f = a.divergence, a.flutter
        m = a.least_margin
        return cls(float(value), None if d is None else d.speed_m_s,
                   None if f is None else f.speed_m_s, None if f is None else f.frequency_hz,
                   None if f is None else f.mode, a.notes, None if f is None else f.hump,
                   None if m is None else m.distance(a.neutral_damping),
                   None if m is None else m.mode, None if m is None else m.speed_m_s,
                   any(n.topic == "margin" for n in a.notes), a.speed_of_sound_m_s,
                   a.modes is None)

    def mach(self, speed_m_s: float | None) -> float | None:
        """The Mach number of ``speed_m_s`` (None if either is unknown)."""
        a = self.speed_of_sound_m_s
        return None if speed_m_s is None or a is None else speed_m_s / a


@dataclass(frozen=True)
class StudyResult:
    """A ``study`` of the wing named ``wing_name``: its points in the order given and the
    highest speed [m/s] searched for flutter."""

    study: Study
    wing_name: str
    points: tuple[StudyPoint, ...]
    flutter_limit_m_s: float | None = None

    @property
    def failed(self) -> tuple[StudyPoint, ...]:
        """The points whose analysis failed (their ``error`` says why)."""
        return tuple(p for p in self.points if p.error is not None)

    @property
    def mode_switches(self) -> tuple[bool, ...]:
        """Per point, whether its flutter mode differs from the previous point's (the
        critical speed has switched branch; False where either has no flutter)."""
        modes = [p.flutter_mode for p in self.points]
        return tuple(i > 0 and None not in (a, b) and a != b
                     for i, (a, b) in enumerate(zip([None] + modes[:-1], modes)))

    def display_value(self, point: StudyPoint) -> float:
        """The parameter as shown to users: degrees for angles (radian round-off below 1e-9
        deg removed), the value itself otherwise."""
        return round(math.degrees(point.value), 9) if self.study.is_angle else point.value


class StudyTask:
    """The points of some values of a study of ``wing`` (the unit of work an executor runs),
    sharing one :class:`~solver.analysis.Stages` across the values it is given and solving
    their flutter problems as one batch (:meth:`~solver.analysis.Stages.analyze_many`)."""

    def __init__(self, wing: Wing, study: Study):
        self.wing, self.study = wing, study
        self._stages: Stages | None = None

    def __getstate__(self) -> dict:
        return {"wing": self.wing, "study": self.study, "_stages": None}

    def __call__(self, values: Sequence[float]) -> list[StudyPoint]:
        if self._stages is None:
            self._stages = Stages()
        wings = [self.study.wing_at(self.wing, v) for v in values]
        return [StudyPoint.of(v, a) for v, a in zip(values, self._stages.analyze_many(wings))]


def check_study(wing: Wing, study: Study, values: Sequence[float]) -> None:
    """Raise ValueError, naming what is wrong, when any point of the study is invalid."""
    for v in values:
        study.wing_at(wing, float(v))


def run_study(wing: Wing, study: Study, values: Sequence[float], *,
              executor: Executor | None = None, progress: Progress | None = None,
              done: Mapping[int, StudyPoint] | None = None,
              finished: Callable[[list[int], list[StudyPoint]], None] | None = None
              ) -> StudyResult:
    """Analyse ``wing`` at each of ``values`` of ``study`` on ``executor`` (default: this
    process); results keep the order of ``values``. Every value is checked before any work
    starts. ``progress(done, total)`` is called as points finish. ``done`` holds points
    already found (by index into ``values``, e.g. from a checkpoint): they are not analysed
    again. ``finished(indices, points)`` is called with the points analysed successfully as
    they come (a checkpoint records them). A point whose task fails, also when retried
    (:func:`~solver.studies.executor.run_tasks`), is a :meth:`StudyPoint.failed`: the rest
    of the study goes on."""
    values = [float(v) for v in values]
    check_study(wing, study, values)
    executor = executor or Serial()
    known = dict(done or {})
    todo = [i for i in range(len(values)) if i not in known]
    if todo and not isinstance(executor, Serial):
        # the aerodynamic geometry built once here: worker processes read its influence
        # matrices from the disk cache instead of each computing them
        Stages().geometry(study.wing_at(wing, values[todo[0]]))
    count = len(known)
    if progress and count:
        progress(count, len(values))

    def arrived(where: list[int], results: list) -> None:
        nonlocal count
        points = [StudyPoint.failed(values[todo[j]], r.error) if isinstance(r, Failed) else r
                  for j, r in zip(where, results)]
        for j, p in zip(where, points):
            known[todo[j]] = p
        good = [(todo[j], p) for j, p in zip(where, points) if p.error is None]
        if finished and good:
            finished([i for i, _ in good], [p for _, p in good])
        count += len(where)
        if progress:
            progress(count, len(values))

    run_tasks(executor, StudyTask(wing, study), [values[i] for i in todo], arrived)
    return StudyResult(study, wing.name, tuple(known[i] for i in range(len(values))),
                       wing.analysis.max_speed)
