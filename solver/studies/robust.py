"""Robustness to manufacturing error: Monte Carlo over independent ply misalignments (and,
as an option, ply thickness scatter), the distributions of V_d and V_f it gives.

The Monte Carlo is a study (:class:`PlyScatter`) over sample indices: ``wing_at(wing, i)``
is the wing of sample ``i``, drawn from its own generator,
``numpy.random.default_rng(SeedSequence(seed, spawn_key=(i,)))`` — the ``i``-th child that
``SeedSequence(seed).spawn`` gives. A sample is therefore the same whichever process draws
it, in whatever order: results are reproducible for a seed and independent of the number
of workers. :func:`robustness` runs it with :func:`~solver.studies.study.run_study`.

**The perturbation.** Every ply of every laminate of every segment (box covers and webs, a
plate's laminate; beams have none) has its own angle error, ``angle_sigma`` [rad] times a
standard normal draw, and with ``thickness_sigma`` > 0 its own thickness factor
``exp(thickness_sigma * z)`` (log-normal: always positive; its median is the nominal
thickness and, for small ``thickness_sigma``, its coefficient of variation is
``thickness_sigma``). A ply runs the length of its segment, so its error is one per ply per
segment, shared by the segment's elements. The angle draws come first, then the thickness
draws, so switching thickness scatter on leaves every angle draw as it was. With both
sigmas 0 each sample is the wing as given, exactly.

**The statistics** (:class:`Distribution`): a speed with none in the searched range counts
as +inf (above every speed asked about; quantiles falling there are None, "beyond the
range"); the mean, standard deviation and standard error of the mean are given when every
sample has a speed in range. The standard error s/sqrt(N) is how far the sample mean is
likely to be from the true mean: it halves for four times the samples.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import ClassVar

import numpy as np

from solver import rules
from solver.analysis import Stages
from solver.model import BoxSection, Laminate, PlateSection, Web, Wing
from solver.rules import ModelError
from solver.studies.checkpoint import Recorder, run_recorded
from solver.studies.executor import Executor
from solver.studies.study import Progress, StudyPoint

MAX_SAMPLES = 100_000
"""At most MAX_SAMPLES samples (one analysis each), checked before any is drawn."""
MAX_THICKNESS_SIGMA = 0.5
"""The log-normal thickness scatter is at most this (a factor exp(±0.5) at one sigma)."""
QUANTILES = (0.05, 0.25, 0.5, 0.75, 0.95)
"""The quantiles reported by default."""


def ply_count(wing: Wing) -> int:
    """The plies that can be misaligned: every ply of every laminate of every segment."""
    return sum(len(lam) for seg in wing.segments for lam in _laminates(seg.section))


def _laminates(section) -> list[Laminate]:
    if isinstance(section, BoxSection):
        return [section.top, section.bottom] + [w.laminate for w in section.webs if w is not None]
    if isinstance(section, PlateSection):
        return [section.laminate]
    return []


def _perturbed(lam: Laminate, angles: np.ndarray, factors: np.ndarray) -> Laminate:
    return tuple(replace(p, angle=p.angle + float(a), thickness=p.thickness * float(f))
                 for p, a, f in zip(lam, angles, factors))


def perturbed_wing(wing: Wing, angles: np.ndarray, factors: np.ndarray) -> Wing:
    """``wing`` with ply ``j`` (in the order of :func:`ply_count`: segment by segment, box top,
    bottom, then its webs forward to aft) turned by ``angles[j]`` [rad] and its thickness
    multiplied by ``factors[j]``."""
    at = 0

    def take(lam: Laminate) -> Laminate:
        nonlocal at
        out = _perturbed(lam, angles[at:at + len(lam)], factors[at:at + len(lam)])
        at += len(lam)
        return out

    segments = []
    for seg in wing.segments:
        sec = seg.section
        if isinstance(sec, BoxSection):
            top, bottom = take(sec.top), take(sec.bottom)
            webs = tuple(None if w is None else _web(w, take(w.laminate)) for w in sec.webs)
            sec = replace(sec, top=top, bottom=bottom, webs=webs)  # type: ignore[arg-type]
        elif isinstance(sec, PlateSection):
            sec = replace(sec, laminate=take(sec.laminate))
        segments.append(replace(seg, section=sec))
    return replace(wing, segments=tuple(segments))


def _web(web: Web, laminate: Laminate) -> Web:
    """``web`` with ``laminate`` (a material-and-thickness web kept as it is when unchanged)."""
    return web if laminate == web.laminate else Web(laminate=laminate)


@dataclass(frozen=True)
class PlyScatter:
    """Sample ``i`` of ply misalignments N(0, ``angle_sigma`` [rad]) and, with
    ``thickness_sigma`` > 0, log-normal thickness factors, drawn from ``seed`` (see the
    module docstring)."""

    angle_sigma: float
    thickness_sigma: float = 0.0
    seed: int = 0
    kind: ClassVar[str] = "robust"
    is_angle: ClassVar[bool] = False
    title: ClassVar[str] = "Monte Carlo robustness"
    parameter: ClassVar[str] = "sample (index from 0)"
    column: ClassVar[str] = "sample"

    def __post_init__(self) -> None:
        object.__setattr__(self, "angle_sigma", rules.number(self.angle_sigma, "angle_sigma", ge=0))
        object.__setattr__(self, "thickness_sigma", rules.number(
            self.thickness_sigma, "thickness_sigma", ge=0, le=MAX_THICKNESS_SIGMA))
        object.__setattr__(self, "seed", rules.integer(self.seed, "seed", ge=0))

    def draws(self, index: int, plies: int) -> tuple[np.ndarray, np.ndarray]:
        """Sample ``index``'s angle errors [rad] and thickness factors, one per ply."""
        rng = np.random.default_rng(np.random.SeedSequence(self.seed, spawn_key=(index,)))
        angles = self.angle_sigma * rng.standard_normal(plies)
        factors = np.exp(self.thickness_sigma * rng.standard_normal(plies))
        return angles, factors

    def wing_at(self, wing: Wing, value: float) -> Wing:
        i = int(value)
        if i != value or i < 0:
            raise ModelError(f"sample {value:g} does not exist (samples are numbered from 0)",
                             "sample")
        plies = ply_count(wing)
        if plies == 0:
            raise ModelError("the wing has no plies to misalign: every segment is a beam "
                             "section with given stiffnesses")
        return perturbed_wing(wing, *self.draws(i, plies))


def _speeds(points: Sequence[StudyPoint], key: str) -> np.ndarray:
    """The speeds [m/s] of ``key``, +inf where there is none in range (0 without stiffness)."""
    return np.array([0.0 if p.no_stiffness else math.inf if getattr(p, key) is None
                     else getattr(p, key) for p in points])


@dataclass(frozen=True)
class Distribution:
    """The sampled speeds [m/s] of one instability (+inf: none in range) and what they give
    (None throughout when there are no samples: every one failed)."""

    speeds: np.ndarray

    @property
    def beyond_range(self) -> int:
        """Samples with no speed in the searched range."""
        return int(np.isinf(self.speeds).sum())

    def quantile(self, q: float) -> float | None:
        """The ``q`` quantile [m/s] (a sample's speed: the inverted empirical distribution);
        None when it falls beyond the range."""
        if not len(self.speeds):
            return None
        v = float(np.quantile(self.speeds, q, method="inverted_cdf"))
        return None if math.isinf(v) else v

    def below(self, speed_m_s: float) -> float | None:
        """The fraction of samples with a speed below ``speed_m_s``."""
        return float(np.mean(self.speeds < speed_m_s)) if len(self.speeds) else None

    @property
    def mean(self) -> float | None:
        return None if self.beyond_range or not len(self.speeds) else float(self.speeds.mean())

    @property
    def std(self) -> float | None:
        """The sample standard deviation (ddof 1; None from a single sample, which cannot
        tell it)."""
        if self.beyond_range or len(self.speeds) < 2:
            return None
        return float(self.speeds.std(ddof=1))

    @property
    def standard_error(self) -> float | None:
        """std / sqrt(N): the likely error of :attr:`mean`."""
        s = self.std
        return None if s is None else s / math.sqrt(len(self.speeds))


@dataclass(frozen=True)
class Robustness:
    """The Monte Carlo of wing ``wing_name`` by ``scatter``: the ``nominal`` point (the wing as
    given) and every sample's point (in sample order; a failed one has ``error``)."""

    wing_name: str
    scatter: PlyScatter
    nominal: StudyPoint
    points: tuple[StudyPoint, ...]
    top_m_s: float

    @property
    def failed(self) -> list[StudyPoint]:
        """The samples whose analysis failed (also when retried): left out of the statistics."""
        return [p for p in self.points if p.error is not None]

    @property
    def analysed(self) -> list[StudyPoint]:
        """The samples the statistics are of: every one whose analysis succeeded."""
        return [p for p in self.points if p.error is None]

    @property
    def divergence(self) -> Distribution:
        return Distribution(_speeds(self.analysed, "divergence_speed_m_s"))

    @property
    def flutter(self) -> Distribution:
        return Distribution(_speeds(self.analysed, "flutter_speed_m_s"))

    @property
    def critical(self) -> Distribution:
        """min(V_d, V_f) of each sample."""
        return Distribution(np.minimum(self.divergence.speeds, self.flutter.speeds))


def check_samples(samples: int) -> int:
    return rules.integer(samples, "samples", ge=1, le=MAX_SAMPLES)


def robustness(wing: Wing, scatter: PlyScatter, samples: int, *,
               executor: Executor | None = None, progress: Progress | None = None,
               recorder: Recorder | None = None) -> Robustness:
    """``samples`` samples of ``scatter`` of ``wing`` (see the module docstring), each an
    analysis run on ``executor`` with ``progress`` and, when ``recorder`` gives one, a
    checkpoint (:func:`~solver.studies.checkpoint.run_recorded`)."""
    samples = check_samples(samples)
    nominal = StudyPoint.of(-1.0, Stages(size=1).analyze(wing))
    result = run_recorded(wing, scatter, [float(i) for i in range(samples)], recorder,
                          executor=executor, progress=progress)
    return Robustness(wing.name, scatter, nominal, result.points, wing.analysis.max_speed)
