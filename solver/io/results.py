"""Results as the JSON the command line prints (the contracts of ``docs/cli.md``).

Each document ends with ``"units"``: the unit of every numeric key (by key name, wherever it
occurs; "1" for a dimensionless number), so the JSON states its own units.
"""
from __future__ import annotations

import numpy as np

from solver.analysis import Analysis, MatchedPoint
from solver.stability import validity
from solver.studies.robust import QUANTILES, Distribution, Robustness
from solver.studies.study import StudyPoint, StudyResult
from solver.studies.tolerance import ToleranceMap, critical

ANALYSIS_UNITS = {
    "frequency_hz": "Hz", "frequency_rad_s": "rad/s", "speed_m_s": "m/s",
    "dynamic_pressure_pa": "Pa", "reduced_frequency": "1",
    "EI_eq": "N m^2", "GJ_eq": "N m^2", "K_eq": "N m^2", "B16": "N m",
    "mass_per_length": "kg/m", "warping_factor": "1", "GJ_eff": "N m^2", "EA": "N",
    "extension_twist": "N m", "cover_B16": "N m", "GA": "N", "y": "m", "z": "m",
    "beam_stiffness": "N, N m, N m^2 (rows and columns: axial strain, flap curvature, chord "
                      "curvature, twist rate)",
    "mach": "1", "speed_of_sound_m_s": "m/s", "altitude_m": "m", "least_damping": "1",
}
"""The unit of every physical quantity of :func:`analysis_json` ("1": dimensionless; the
counts ``number``, ``element`` and ``mode`` have none)."""

_STUDY_VALUE_UNITS = {"damage": "1", "density": "kg/m^3"}


def aero_json(a: Analysis) -> dict:
    """The ``"aero"`` entry: which model ran, at what Mach number, on how many lifting-surface
    boxes (null for strip theory), and whether its influence matrices came from a cache
    (null when it has none)."""
    s = a.aero
    if s is None:
        return {"model": a.wing.aero.model, "mach": a.wing.flow.mach, "boxes": None,
                "cache_hit": None}
    return {"model": s.model, "mach": s.mach, "boxes": s.boxes, "cache_hit": s.cache_hit}


def _speed(a: Analysis, speed_m_s: float) -> dict:
    """The Mach number of a critical speed and whether it is outside the theory."""
    mach = a.mach(speed_m_s)
    return {"mach": mach, "outside_theory": validity.outside_theory(mach)}


def analysis_json(a: Analysis) -> dict:
    """``wingviz analyze --json``: name, modes, divergence, flutter (each critical speed with
    its Mach number), margins, the aerodynamic model, notes and sections."""
    out: dict = {"name": a.wing.name, "modes": [], "divergence": None, "flutter": None}
    if a.modes is not None:
        out["modes"] = [{"number": i + 1, "frequency_hz": float(f / (2 * np.pi)),
                         "frequency_rad_s": float(f), "character": c}
                        for i, (f, c) in enumerate(zip(a.modes.frequencies_rad_s,
                                                       a.modes.characters))]
    if a.divergence is not None:
        out["divergence"] = {"speed_m_s": a.divergence.speed_m_s,
                             "dynamic_pressure_pa": a.divergence.dynamic_pressure_pa,
                             **_speed(a, a.divergence.speed_m_s)}
    if a.flutter is not None:
        f = a.flutter
        out["flutter"] = {"speed_m_s": f.speed_m_s, "frequency_rad_s": f.frequency_rad_s,
                          "frequency_hz": f.frequency_hz, "reduced_frequency": f.reduced_frequency,
                          "mode": f.mode, "method": f.method, "hump": f.hump,
                          **_speed(a, f.speed_m_s)}
    out["aero"] = aero_json(a)
    for key in ("divergence", "flutter"):
        # a missing result is explained by its own notes, or else by the structure's
        note = a.notes_on(key) or (a.notes_on("structure") if out[key] is None else [])
        if note:
            out[f"{key}_note"] = " ".join(note)
    out["margins"] = [{"mode": m.mode, "least_damping": m.damping, "speed_m_s": m.speed_m_s}
                      for m in a.margins]
    out["speed_of_sound_m_s"] = a.speed_of_sound_m_s
    out["notes"] = [n.text for n in a.notes]
    out["box_theory"] = a.wing.analysis.box_theory
    out["sections"] = [_section(a.sections, e) for e in range(len(a.sections.mass))]
    out["units"] = dict(ANALYSIS_UNITS)
    return out


def _section(s, e: int) -> dict:
    """One element's midpoint section (docs/cli.md "Sections"): the contract keys first."""
    def point(p) -> dict:   # to the picometre: round-off on a zero coordinate is not printed
        return {"y": round(float(p[0]), 12) + 0.0, "z": round(float(p[1]), 12) + 0.0}

    return {"element": e + 1, "EI_eq": float(s.EI_eq[e]), "GJ_eq": float(s.GJ_eq[e]),
            "K_eq": float(s.K_eq[e]), "B16": float(s.B16[e]), "mass_per_length": float(s.mass[e]),
            "warping_factor": float(s.warping_factor[e]), "GJ_eff": float(s.GJ_effective[e]),
            "EA": float(s.EA[e]), "extension_twist": float(s.extension_twist[e]),
            "cover_B16": float(s.B16[e]), "GA": float(s.GA[e]) if np.isfinite(s.GA[e]) else None,
            "centroid": point(s.centroid[e]), "shear_centre": point(s.shear_centre[e]),
            "beam_stiffness": [[float(v) for v in row] for row in s.beam[e]]}


def matched_json(m: MatchedPoint) -> dict:
    """``wingviz analyze --match-mach --json``: the analysis at the matched Mach number, with
    ``"matched_point"``: that Mach number, the speed of sound and altitude it is matched at,
    the analyses it took and whether it converged."""
    out = analysis_json(m.analysis)
    out["matched_point"] = {"mach": m.mach, "speed_of_sound_m_s": m.speed_of_sound,
                            "altitude_m": m.analysis.wing.flow.altitude,
                            "iterations": m.iterations, "converged": m.converged}
    return out


def study_json(result: StudyResult) -> dict:
    """``wingviz sweep --json``: ``{"points": [...]}``, angles in degrees; each point with its
    speeds and their Mach numbers, the flutter mode and hump flag, whether the critical speed
    switched branch from the previous point, and the closest approach to instability; a point
    whose analysis failed has every result null and ``"error"`` saying why (the key is
    present only on failed points)."""
    points = []
    for p, switch in zip(result.points, result.mode_switches):
        row: dict = {"value": result.display_value(p)}
        if result.study.kind == "rotate":
            row["rotation_deg"] = row["value"]
        row.update(divergence_speed_m_s=p.divergence_speed_m_s, flutter_speed_m_s=p.flutter_speed_m_s,
                   flutter_frequency_hz=p.flutter_frequency_hz, flutter_mode=p.flutter_mode,
                   divergence_mach=p.mach(p.divergence_speed_m_s),
                   flutter_mach=p.mach(p.flutter_speed_m_s), flutter_hump=p.flutter_hump,
                   mode_switch=switch, near_neutral=p.near_neutral, margin=p.margin,
                   margin_mode=p.margin_mode, margin_speed_m_s=p.margin_speed_m_s)
        if p.error is not None:
            row["error"] = p.error
        points.append(row)
    study = result.study
    value = "deg" if study.is_angle else _STUDY_VALUE_UNITS.get(study.kind, "")
    units = {"value": value, **({"rotation_deg": "deg"} if study.kind == "rotate" else {}),
             "divergence_speed_m_s": "m/s", "flutter_speed_m_s": "m/s",
             "flutter_frequency_hz": "Hz", "flutter_mode": "", "divergence_mach": "1",
             "flutter_mach": "1", "flutter_hump": "", "mode_switch": "", "near_neutral": "",
             "margin": "1", "margin_mode": "", "margin_speed_m_s": "m/s",
             **({"error": ""} if result.failed else {})}
    return {"points": points, "units": units}


def _point_json(p: StudyPoint) -> dict:
    """What the tolerance map and the Monte Carlo give of each analysis: speeds (None: none
    in range), the flutter mode and hump flag, and the damping margin; ``error`` (only on a
    failed analysis, whose results are all None) says why it failed."""
    return {"divergence_speed_m_s": p.divergence_speed_m_s,
            "flutter_speed_m_s": p.flutter_speed_m_s, "critical": critical(p),
            "flutter_mode": p.flutter_mode, "flutter_hump": p.flutter_hump, "margin": p.margin,
            "no_stiffness": p.no_stiffness, **({"error": p.error} if p.error is not None else {})}


_POINT_UNITS = {"divergence_speed_m_s": "m/s", "flutter_speed_m_s": "m/s", "critical": "",
                "flutter_mode": "", "flutter_hump": "", "margin": "1", "no_stiffness": ""}


def tolerance_json(m: ToleranceMap) -> dict:
    """``wingviz tolerance --json``: the ``intact`` wing and one entry per site (element, ply
    1-based, in site order, with its ``rank``, 1 = worst), ``loss`` the fraction of
    min(V_d, V_f) lost against intact (negative: gained); a failed site has ``loss`` and
    ``rank`` None and its ``error``."""
    rank = {r.site: i + 1 for i, r in enumerate(m.ranked())}
    sites = [{"element": r.site.element, "skin": r.site.skin, "ply": r.site.ply,
              "fraction": m.fraction, **_point_json(r.point), "speed_m_s": r.speed_m_s,
              "loss": r.loss, "rank": rank.get(r.site)} for r in m.sites]
    return {"intact": {**_point_json(m.intact), "speed_m_s": m.intact_speed_m_s},
            "fraction": m.fraction, "max_speed_m_s": m.top_m_s, "sites": sites,
            "units": {**_POINT_UNITS, "element": "", "skin": "", "ply": "", "fraction": "1",
                      "speed_m_s": "m/s", "loss": "1", "rank": "", "max_speed_m_s": "m/s"}}


def _distribution_json(d: Distribution, quantiles, below) -> dict:
    return {"mean": d.mean, "std": d.std, "standard_error": d.standard_error,
            "beyond_range": d.beyond_range,
            "quantiles": {f"{q:g}": d.quantile(q) for q in quantiles},
            "below": {f"{v:g}": d.below(v) for v in below}}


def robust_json(r: Robustness, quantiles=QUANTILES, below=()) -> dict:
    """``wingviz robust --json``: the ``nominal`` wing, the scatter, per speed (divergence,
    flutter and the critical min of both) its statistics — quantiles (None: beyond the range)
    and the probability of falling below each ``below`` speed [m/s] — and every sample
    (numbered from 1)."""
    s = r.scatter
    stats = {key: _distribution_json(d, quantiles, below) for key, d in
             (("divergence_speed_m_s", r.divergence), ("flutter_speed_m_s", r.flutter),
              ("critical_speed_m_s", r.critical))}
    samples = [{"sample": i + 1, **_point_json(p)} for i, p in enumerate(r.points)]
    # statistics are of the analysed samples: samples_count - failed_count of them
    return {"nominal": _point_json(r.nominal), "angle_sigma_deg": round(float(np.degrees(s.angle_sigma)), 9),
            "thickness_sigma": s.thickness_sigma, "seed": s.seed, "samples_count": len(samples),
            "failed_count": len(r.failed),
            "max_speed_m_s": r.top_m_s, "statistics": stats, "samples": samples,
            "units": {**_POINT_UNITS, "angle_sigma_deg": "deg", "thickness_sigma": "1",
                      "seed": "", "samples_count": "", "failed_count": "", "max_speed_m_s": "m/s",
                      "critical_speed_m_s": "m/s", "mean": "m/s", "std": "m/s",
                      "standard_error": "m/s", "beyond_range": "", "quantiles": "m/s",
                      "below": "1 (probability; keys in m/s)", "sample": ""}}
