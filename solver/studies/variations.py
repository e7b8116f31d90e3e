"""Wing variations that studies step through: every ply rotated, plies damaged, every segment
swept, the air density changed. Each returns a new :class:`~solver.model.Wing` (which checks
itself: a bad value raises :class:`~solver.rules.ModelError`)."""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from typing import Any

from solver import rules
from solver.model import BoxSection, Damage, Laminate, PlateSection, Wing, check_damage_site, element_sections


def _rotated(laminate: Laminate, angle: float, done: dict[int, Any]) -> Laminate:
    """``laminate`` with every ply angle increased by ``angle`` [rad]; ``done`` holds the
    laminates and plies already rotated, by identity (a wing repeats them from segment to
    segment; by value, hashing them cost more than rotating)."""
    if id(laminate) not in done:
        for p in laminate:
            if id(p) not in done:
                done[id(p)] = replace(p, angle=p.angle + angle)
        done[id(laminate)] = tuple(done[id(p)] for p in laminate)
    return done[id(laminate)]


def rotate_plies(wing: Wing, angle_rad: float) -> Wing:
    """``wing`` with every ply of every cover (box top and bottom, plate laminates) rotated by
    ``angle_rad``; beam sections are untouched. Rotating by 0 returns equal plies."""
    segments = []
    done: dict[int, Any] = {}
    for seg in wing.segments:
        sec = seg.section
        if isinstance(sec, BoxSection):
            sec = replace(sec, top=_rotated(sec.top, angle_rad, done),
                          bottom=_rotated(sec.bottom, angle_rad, done))
        elif isinstance(sec, PlateSection):
            sec = replace(sec, laminate=_rotated(sec.laminate, angle_rad, done))
        segments.append(replace(seg, section=sec))
    return replace(wing, segments=tuple(segments))


def check_site(wing: Wing, elements: Sequence[int], skin: str, plies: Sequence[int]) -> None:
    """Raise :class:`~solver.rules.ModelError` naming what is wrong unless the plies (1-based)
    of ``skin`` of the elements (1-based, global) all exist in ``wing`` (the wing file's
    own rule)."""
    probe = Damage(tuple(elements), skin, tuple(plies), 0.0)     # the entry's own checks
    check_damage_site(element_sections(wing.segments), probe.elements, probe.skin, probe.plies)


def with_damage(wing: Wing, elements: Sequence[int], skin: str, plies: Sequence[int],
                fraction: float) -> Wing:
    """``wing`` with ``fraction`` (0..1) of the stiffness of ``plies`` of the ``skin`` cover
    of ``elements`` lost. An existing entry for the same elements, skin and plies is
    replaced (others compound with it); fraction 0 just removes that entry."""
    check_site(wing, elements, skin, plies)
    fraction = rules.number(fraction, "fraction", ge=0, le=1)
    site = (frozenset(elements), skin, frozenset(plies))
    kept = tuple(d for d in wing.damage if (frozenset(d.elements), d.skin, frozenset(d.plies)) != site)
    if fraction > 0.0:
        kept += (Damage(tuple(sorted(set(elements))), skin, tuple(sorted(set(plies))), fraction),)
    return replace(wing, damage=kept)


def with_sweep(wing: Wing, angle_rad: float) -> Wing:
    """``wing`` with every segment's sweep set to ``angle_rad`` (positive = tip aft)."""
    return replace(wing, segments=tuple(replace(s, sweep=float(angle_rad)) for s in wing.segments))


def with_density(wing: Wing, density: float) -> Wing:
    """``wing`` in air of ``density`` [kg/m³] (a ``[flow] altitude`` no longer applies; the
    Mach number is kept)."""
    return replace(wing, flow=replace(wing.flow, density=density, altitude=None))
