"""The damage-tolerance map: every single ply of the chosen laminates of the chosen elements
lost in turn (``fraction`` of its stiffness), ranked by what it costs.

The map is a study (:class:`PlyLoss`) over site indices: ``wing_at(wing, i)`` damages site
``i`` of its :attr:`~PlyLoss.sites`, so :func:`~solver.studies.study.run_study` runs it on any
executor, sharing the aerodynamic geometry across sites. :func:`tolerance_map` adds the
intact wing and the loss of each site.

**The loss.** The speed a site leaves is min(V_d, V_f), a speed with none in the searched
range counted as the range's top (``[analysis] max_speed``), as the optimiser counts it
(:mod:`solver.design.optimize`): a map of a wing that does not diverge below the top still
ranks its sites by flutter, and a site that removes divergence from the range gains up to the
top, no more. A site that leaves the wing without stiffness leaves 0 m/s. The loss is
``1 - min_site / min_intact``: positive when the site lowers the speed (0.02 = 2 % lost),
negative when it raises it. "Intact" is the wing as given: damage already in the file stays,
and each site's damage compounds with it (a new entry, as the wing file's entries do).
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import ClassVar

import numpy as np

from solver import rules
from solver.analysis import Stages
from solver.model import SKINS, Damage, Wing, element_sections, laminates
from solver.rules import ModelError
from solver.studies.checkpoint import Recorder, run_recorded
from solver.studies.executor import Executor
from solver.studies.study import Progress, StudyPoint

SKIN_GROUPS = {"top": ("top",), "bottom": ("bottom",), "webs": SKINS[2:],
               **{s: (s,) for s in SKINS[2:]}}
"""What ``skins`` may name: a cover, every web (``webs``) or one web."""
DEFAULT_SKINS = ("top", "bottom")
MAX_SITES = 20000
"""A map has at most MAX_SITES ply sites (one analysis each), counted before any is built."""


@dataclass(frozen=True, order=True)
class PlySite:
    """One ply: ``element`` and ``ply`` 1-based (ply 1 outermost; a web's from its forward
    face), ``skin`` one of :data:`~solver.model.SKINS`."""

    element: int
    skin: str
    ply: int

    def __str__(self) -> str:
        where = f"{self.skin} cover" if self.skin in ("top", "bottom") else f"web {self.skin[3:]}"
        return f"element {self.element} {where} ply {self.ply}"


def ply_sites(wing: Wing, skins: Sequence[str] = DEFAULT_SKINS,
              elements: Sequence[int] | None = None) -> tuple[PlySite, ...]:
    """Every ply of the ``skins`` laminates (names of :data:`SKIN_GROUPS`) of ``elements``
    (1-based; None: all), element by element, laminates in :data:`~solver.model.SKINS` order.
    Laminates an element lacks (a plate's bottom, a missing web, a beam) are passed over;
    ModelError when nothing is left to damage or there are more than :data:`MAX_SITES`."""
    chosen: set[str] = set()
    for i, s in enumerate(skins):
        chosen.update(SKIN_GROUPS[rules.choice(s, f"skins[{i}]", tuple(SKIN_GROUPS))])
    sections = element_sections(wing.segments)
    n = len(sections)
    numbers = range(1, n + 1) if elements is None else elements
    for j, e in enumerate(numbers):
        if not 1 <= rules.integer(e, f"elements[{j}]") <= n:
            raise ModelError(f"element {e} does not exist (the wing has elements 1-{n})",
                             f"elements[{j}]")
    count = sum(len(lam) for e in set(numbers)
                for skin, lam in zip(SKINS, laminates(sections[e - 1])) if skin in chosen)
    if count > MAX_SITES:
        raise ModelError(f"{count} ply sites is more than the {MAX_SITES} a map may have "
                         "(one analysis each); choose fewer elements or skins", "elements")
    sites = tuple(PlySite(e, skin, p + 1) for e in sorted(set(numbers))
                  for skin, lam in zip(SKINS, laminates(sections[e - 1])) if skin in chosen
                  for p in range(len(lam)))
    if not sites:
        raise ModelError(f"no plies to damage: the chosen elements have no {', '.join(skins)} "
                         "laminates", "skins")
    return sites


@dataclass(frozen=True)
class PlyLoss:
    """Site ``i`` of ``sites`` loses ``fraction`` (0 < F <= 1) of its stiffness."""

    sites: tuple[PlySite, ...]
    fraction: float = 1.0
    kind: ClassVar[str] = "tolerance"
    is_angle: ClassVar[bool] = False
    title: ClassVar[str] = "damage-tolerance map"
    parameter: ClassVar[str] = "ply site (index into the map's sites)"
    column: ClassVar[str] = "site"

    def __post_init__(self) -> None:
        object.__setattr__(self, "fraction", rules.number(self.fraction, "fraction", gt=0, le=1))

    def wing_at(self, wing: Wing, value: float) -> Wing:
        i = int(value)
        if i != value or not 0 <= i < len(self.sites):
            raise ModelError(f"site {value:g} does not exist (the map has sites 0-"
                             f"{len(self.sites) - 1})", "site")
        s = self.sites[i]
        return replace(wing, damage=wing.damage + (Damage((s.element,), s.skin, (s.ply,),
                                                          self.fraction),))


def counted_speed(point: StudyPoint, top: float) -> float:
    """min(V_d, V_f) [m/s] of ``point``, a speed with none in range counted as ``top``; 0
    for a wing without stiffness."""
    if point.no_stiffness:
        return 0.0
    return min(top if v is None else min(v, top)
               for v in (point.divergence_speed_m_s, point.flutter_speed_m_s))


def critical(point: StudyPoint) -> str | None:
    """Which instability sets min(V_d, V_f): "divergence", "flutter", or None (neither in
    range)."""
    d, f = point.divergence_speed_m_s, point.flutter_speed_m_s
    if d is None and f is None:
        return None
    return "flutter" if d is None or (f is not None and f < d) else "divergence"


@dataclass(frozen=True)
class SiteResult:
    """One site of the map: its analysis ``point``, the speed it leaves [m/s] (see
    :func:`counted_speed`) and its ``loss`` against intact (fraction; negative: a gain); both
    None when its analysis failed (``point.error`` says why)."""

    site: PlySite
    point: StudyPoint
    speed_m_s: float | None
    loss: float | None

    @property
    def critical(self) -> str | None:
        return critical(self.point)


@dataclass(frozen=True)
class ToleranceMap:
    """The map of wing ``wing_name``: the ``intact`` point and its counted speed [m/s], one
    result per site (in site order), the damage ``fraction`` and the searched range's ``top``
    [m/s]."""

    wing_name: str
    fraction: float
    top_m_s: float
    intact: StudyPoint
    intact_speed_m_s: float
    sites: tuple[SiteResult, ...]

    def ranked(self) -> list[SiteResult]:
        """The sites worst first (largest loss; losses equal to 1e-12, as mirror-image sites
        are, in site order); failed sites are not ranked (:attr:`failed`)."""
        return sorted((r for r in self.sites if r.loss is not None),
                      key=lambda r: (-round(r.loss or 0.0, 12), r.site.element,
                                     SKINS.index(r.site.skin), r.site.ply))

    @property
    def failed(self) -> list[SiteResult]:
        """The sites whose analysis failed (also when retried), in site order."""
        return [r for r in self.sites if r.loss is None]

    def worst(self, count: int = 5) -> list[SiteResult]:
        return self.ranked()[:count]

    @property
    def skins(self) -> tuple[str, ...]:
        """The laminates in the map, in SKINS order."""
        have = {r.site.skin for r in self.sites}
        return tuple(s for s in SKINS if s in have)

    def grid(self, skin: str) -> tuple[list[int], np.ndarray]:
        """The elements of laminate ``skin`` in the map, and its losses (elements, plies)
        (NaN where an element's laminate has fewer plies)."""
        mine = [r for r in self.sites if r.site.skin == skin]
        elements = sorted({r.site.element for r in mine})
        grid = np.full((len(elements), max((r.site.ply for r in mine), default=0)), np.nan)
        for r in mine:
            if r.loss is not None:
                grid[elements.index(r.site.element), r.site.ply - 1] = r.loss
        return elements, grid

    def worst_by_laminate(self) -> dict[tuple[int, str], SiteResult]:
        """Per (element, skin): its worst site."""
        out: dict[tuple[int, str], SiteResult] = {}
        for r in self.ranked():
            out.setdefault((r.site.element, r.site.skin), r)
        return out


def tolerance_map(wing: Wing, skins: Sequence[str] = DEFAULT_SKINS,
                  elements: Sequence[int] | None = None, fraction: float = 1.0, *,
                  executor: Executor | None = None, progress: Progress | None = None,
                  recorder: Recorder | None = None) -> ToleranceMap:
    """The damage-tolerance map of ``wing`` (see the module docstring): every ply of
    :func:`ply_sites` (``skins``, ``elements``) losing ``fraction`` of its stiffness in turn,
    each an analysis run on ``executor`` with ``progress`` and, when ``recorder`` gives one,
    a checkpoint (:func:`~solver.studies.checkpoint.run_recorded`)."""
    study = PlyLoss(ply_sites(wing, skins, elements), fraction)
    top = wing.analysis.max_speed
    intact = StudyPoint.of(-1.0, Stages(size=1).analyze(wing))
    base = counted_speed(intact, top)
    if base <= 0.0:
        raise ModelError("the wing as given has no stiffness: there is nothing to lose")
    result = run_recorded(wing, study, [float(i) for i in range(len(study.sites))], recorder,
                          executor=executor, progress=progress)
    sites = []
    for site, p in zip(study.sites, result.points):
        v = None if p.error is not None else counted_speed(p, top)
        sites.append(SiteResult(site, p, v, None if v is None else 1.0 - v / base))
    return ToleranceMap(wing.name, study.fraction, top, intact, base, tuple(sites))
