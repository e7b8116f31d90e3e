"""The flutter solvers on synthetic modal problems and degenerate wings."""
import json
import math
from dataclasses import replace

import numpy as np
import pytest

from solver import AnalysisOptions, Damage, PlyRotation, Stages, analysis_json
from solver.model import SKINS, element_sections, laminates
from solver.analysis import analyze
from solver.io.wingfile import load_wing
from solver.stability import flutter as fl
from wingviz.samples import find_sample


def _per_q(A):
    """Q(k) with A(k) = ρ b_ref² Q / (2 k²) at ρ = 2, b_ref = 1: the solvers' own form."""
    return lambda k: np.asarray(k, dtype=float)[:, None, None] ** 2 * A(k)


def test_branches_are_tracked_through_a_frequency_crossing():
    """Two uncoupled branches whose frequencies cross as k falls: sorting would swap them,
    eigenvector correlation keeps each branch on its own mode."""
    omega = np.array([10.0, 12.0])

    def aero(k):
        k = np.atleast_1d(k)
        A = np.zeros((len(k), 2, 2), complex)
        A[:, 0, 0] = 0.5 / k            # branch 0's apparent mass grows at low k: its frequency falls
        A[:, 1, 1] = 0.01 - 0.02j
        return A

    sol = fl.vg(omega, _per_q(aero), 2.0, 1.0, v_max=1e4, k_grid=np.geomspace(10, 0.01, 200))
    f = sol.curves.frequency_rad_s
    assert f[0, 0] < f[1, 0] and f[0, -1] < f[1, -1] * 0.5
    assert np.all(np.abs(np.diff(f[1])) < 1e-9)     # branch 1 is constant: never swapped


def _single_mode(g_of_k):
    """One mode whose required damping is g(k): A = -i g / (1 + i g)... chosen so g is exact."""
    omega = np.array([10.0])

    def aero(k):
        k = np.atleast_1d(k)
        g = g_of_k(k)
        return (1j * g)[:, None, None] * np.ones((len(k), 1, 1))   # λ = (1 + i g)/ω²

    return omega, aero


def test_hump_crossings_are_reported():
    omega, aero = _single_mode(lambda k: 0.02 - 0.5 * (np.log(k) + 1.0) ** 2 * 0.1)
    sol = fl.vg(omega, _per_q(aero), 2.0, 1.0, v_max=1e4, k_grid=np.geomspace(5, 0.02, 300))
    kinds = [c.onset for c in sol.crossings]
    assert kinds == [True, False]                    # unstable, then stable again
    assert sol.critical is sol.crossings[0]


def test_a_hump_between_two_grid_points_is_found():
    """A narrow hump (peak g = 0.004 over ±2 % of k) that lies wholly between two points
    of a coarse k grid: the coarse grid sees only negative g, the probe finds both crossings."""
    k0 = 0.5
    omega, aero = _single_mode(lambda k: 0.004 - 10.0 * np.log(k / k0) ** 2)
    grid = np.geomspace(5, 0.02, 40)                  # 16 % steps; k0 sits between two points
    coarse = 0.004 - 10.0 * np.log(grid / k0) ** 2
    assert np.all(coarse < 0) and coarse.max() > -fl.HUMP_PROBE
    sol = fl.vg(omega, _per_q(aero), 2.0, 1.0, v_max=1e4, k_grid=grid)
    assert [c.onset for c in sol.crossings] == [True, False]
    for c in sol.crossings:
        assert 0.004 - 10.0 * np.log(c.reduced_frequency / k0) ** 2 == pytest.approx(0.0, abs=1e-9)


def test_structural_damping_delays_flutter():
    w = load_wing(find_sample("goland"))
    base = analyze(w).flutter.speed_m_s
    damped = analyze(w, AnalysisOptions(structural_damping=0.03)).flutter.speed_m_s
    assert damped > base
    pk = analyze(w, AnalysisOptions(structural_damping=0.03, method="pk")).flutter.speed_m_s
    assert pk == pytest.approx(damped, rel=1e-5)     # the same point g = g_s in both methods


def test_no_flutter_in_range_gives_null_with_note():
    w = load_wing(find_sample("goland"))
    a = analyze(w, AnalysisOptions(max_speed=100.0))
    d = analysis_json(a)
    assert d["flutter"] is None and "below 100 m/s" in d["flutter_note"]
    assert d["divergence"] is None and "Eq. 25 gives" in d["divergence_note"]


def _every_ply_lost(w, elements):
    """``w`` with every ply of every laminate (covers and webs) of ``elements`` lost."""
    damage = []
    for e in elements:
        for skin, lam in zip(SKINS, laminates(element_sections(w.segments)[e - 1])):
            if lam:
                damage.append(Damage((e,), skin, tuple(range(1, len(lam) + 1)), 1.0))
    return replace(w, damage=tuple(damage))


@pytest.mark.parametrize("sample", ["plate_pm45_n1", "box_beam_ud", "builtup_fsw"])
def test_a_wing_with_every_ply_lost_has_null_speeds_and_one_note(sample):
    """Issue 11, item 4: no fake 0.0 speeds; one note that says why (not "the other cover's
    own bending remains" when both covers are gone); the JSON keeps its shape. Every ply:
    the covers' and, under the thin-walled box theory, the webs' (which carry load)."""
    w = load_wing(find_sample(sample))
    w = _every_ply_lost(w, range(1, w.n_elements + 1))
    a = analyze(w)
    assert a.divergence is None and a.flutter is None and a.modes is None and a.margins == ()
    d = json.loads(json.dumps(analysis_json(a), allow_nan=False))
    assert d["divergence"] is None and d["flutter"] is None and d["margins"] == []
    (note,) = d["notes"]
    assert note.startswith("no stiffness: every ply of every element has lost its stiffness")
    assert "other cover" not in note and d["divergence_note"] == d["flutter_note"] == note
    assert len(d["sections"]) == w.n_elements


def test_lost_covers_leave_the_webs_of_a_thin_walled_box():
    """Both covers of every element lost: the thin-walled box keeps its webs' stiffness (real,
    small speeds, and a note saying so), the paper's box (webs without axial or bending
    stiffness) has none left."""
    w = load_wing(find_sample("box_beam_ud"))
    w = replace(w, damage=tuple(Damage(tuple(range(1, w.n_elements + 1)), skin,
                                       tuple(range(1, 11)), 1.0) for skin in ("top", "bottom")))
    a = analyze(w)
    assert a.divergence is not None and 0 < a.divergence.speed_m_s < 0.2 * analyze(
        load_wing(find_sample("box_beam_ud"))).divergence.speed_m_s
    assert any("both covers have lost their stiffness; only the webs" in n.text for n in a.notes)
    paper = analyze(w, box_theory="paper")
    assert paper.divergence is None and paper.modes is None


def test_cutting_one_element_gives_null_speeds_naming_it():
    w = _every_ply_lost(load_wing(find_sample("box_beam_ud")), [5])
    a = analyze(w)
    assert a.divergence is None and a.flutter is None
    assert [n.text for n in a.notes] == [
        "no stiffness: every ply of element 5 has lost its stiffness (100 % damage), so the "
        "structure cannot resist some motion (its stiffness matrix is singular); it has no "
        "natural modes and no divergence or flutter speed"]


def test_no_stiffness_is_none_with_its_reason_on_the_console():
    from rich.console import Console

    from wingviz.console import print_analysis

    w = load_wing(find_sample("plate_pm45_n1"))
    w = replace(w, damage=(Damage(tuple(range(1, 11)), "top", (1, 2), 1.0),))
    console = Console(width=200, record=True)
    print_analysis(analyze(w), console)
    text = console.export_text()
    assert "Divergence  none — no stiffness: every ply of every element" in text
    assert "Flutter     none — as above" in text
    assert "0.00 m/s" not in text and "V_f =" not in text


def test_json_contract_keys_and_no_nan():
    a = analyze(load_wing(find_sample("builtup_fsw")))
    d = json.loads(json.dumps(analysis_json(a), allow_nan=False))
    assert set(d) >= {"name", "modes", "divergence", "flutter", "sections", "margins",
                      "speed_of_sound_m_s"}
    assert set(d["modes"][0]) == {"number", "frequency_hz", "frequency_rad_s", "character"}
    contract = {"element", "EI_eq", "GJ_eq", "K_eq", "B16", "mass_per_length"}
    added = {"warping_factor", "GJ_eff", "EA", "extension_twist", "cover_B16", "GA", "centroid",
             "shear_centre", "beam_stiffness"}
    assert set(d["sections"][0]) == contract | added
    assert d["box_theory"] == "thin-walled"
    for s in d["sections"]:
        assert s["GJ_eff"] == pytest.approx(s["warping_factor"] * s["GJ_eq"], rel=1e-12)
        assert s["cover_B16"] == s["B16"] and s["EA"] == s["beam_stiffness"][0][0]
        assert set(s["centroid"]) == set(s["shear_centre"]) == {"y", "z"}
    assert len(d["sections"]) == 8
    assert d["modes"][0]["frequency_rad_s"] == pytest.approx(2 * math.pi * d["modes"][0]["frequency_hz"])


def test_vg_and_pk_agree_on_a_laminated_plate():
    w = load_wing(find_sample("plate_pm45_n1"))
    vg = analyze(w, AnalysisOptions(method="vg")).flutter
    pk = analyze(w, AnalysisOptions(method="pk")).flutter
    assert pk.speed_m_s == pytest.approx(vg.speed_m_s, rel=1e-5)
    assert pk.mode == vg.mode


def test_a_half_its_middle_set_leaves_clear_gets_no_quarter_point():
    """An unclear V-g interval is followed through its middle set, and through a quarter point
    only in a half that still is unclear: a quarter point in a half the middle set leaves
    clear would change no match (the default wing at orientations whose modes veer)."""
    wing = load_wing(find_sample("builtup_fsw"))
    found = Stages().analyze_many([PlyRotation().wing_at(wing, math.radians(a))
                                   for a in (0, 45, 90, 112, 150)])
    p = fl.VgProblem(np.array([a.modes.frequencies_rad_s for a in found]),
                     fl.ForceBatch([a.forces for a in found]),
                     np.array([a.wing.flow.density for a in found]),
                     np.array([a.b_ref for a in found]),
                     np.array([a.wing.analysis.max_speed for a in found]), np.zeros(len(found)))
    d = np.arange(len(found))
    k = np.array([fl.reduced_frequency_grid(p.omega[n], p.b_ref[n], p.v_max[n]) for n in d])
    lam, vec = p.eig(d, k)
    where = np.nonzero(fl._unclear(p, d, k[:, :-1], lam[:, :-1], fl._correlations(vec)))
    checked = 0
    for sub in fl._between(p, k, lam, vec, *where):
        quarters = np.geomspace(k[sub.design, sub.index], k[sub.design, sub.index + 1], 5,
                                axis=1)[:, 1:-1]                     # ¼, ½, ¾ of each interval
        assert np.all(np.isin(sub.k, quarters))
        if sub.k.shape[1] != 2:
            continue
        missing = np.array([[q for q in row if q not in kept][0]
                            for row, kept in zip(quarters, sub.k)])[:, None]
        lam_q, vec_q = p.eig(sub.design, missing)
        early = missing[:, 0] > sub.k[:, 0]           # k falls: the missing one comes first
        full = fl._SubSets(sub.design, sub.index, quarters,
                           np.where(early[:, None, None],
                                    np.concatenate([lam_q, sub.lam], axis=1),
                                    np.concatenate([sub.lam, lam_q], axis=1)),
                           np.where(early[:, None, None, None],
                                    np.concatenate([vec_q, sub.vec], axis=1),
                                    np.concatenate([sub.vec, vec_q], axis=1)))
        np.testing.assert_array_equal(fl._through(vec, full)[0], fl._through(vec, sub)[0])
        checked += len(sub.design)
    assert checked >= 5                    # intervals with one half clear, one not: measured 10
