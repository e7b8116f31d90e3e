"""The thin-walled box kernel (solver.structure.thin_walled) and the warping factor that goes
with it (docs/formulation.md §3.6-3.7): the warping function's limits, Benscoter's factor,
the reduction to the element's 5×5, and invariants (symmetry, origin, damage)."""
from __future__ import annotations

import numpy as np
import pytest

from solver.model import BoxSection, BoxStation, Material, Ply, Segment, Web
from solver.rules import idealised
from solver.structure.section import (
    beam_stiffness,
    closed_section_warping_factor,
    five_by_five,
    section_properties,
    warping_factor,
)

AL = Material.from_isotropic("al", E=71.0e9, nu=0.33, density=2800.0)
GR = Material.orthotropic("gr", E1=131.0e9, E2=13.03e9, G12=6.41e9, nu12=0.38, density=1600.0)
C, H = 0.6, 0.15


def box(t_cover, t_web, web_material=AL, z_shift=0.0):
    st = BoxStation((0.1, 0.1 + C / 3, 0.1 + 2 * C / 3, 0.1 + C), (H / 2 + z_shift,) * 4,
                    (-H / 2 + z_shift,) * 4)
    cover = (Ply(AL, 0.0, t_cover),)
    webs = (Web(web_material, t_web), None, None, Web(web_material, t_web))
    return Segment(2.0, 0.0, 1, 1.0, 1.0, BoxSection(st, st, cover, cover, webs))


def warping_of(seg):
    """(EΓ, I_p, GJ) of the thin-walled section, from the kernel behind section_properties."""
    from solver.model import laminates
    from solver.structure import section as S
    from solver.structure.box_geometry import cubic_coefficients, station_arrays

    sec = seg.section
    ys, zt, zb = station_arrays(sec.root, sec.tip, [0.0])
    p = section_properties(seg, [0.0])
    f = tuple(np.ones((1, len(lam))) for lam in laminates(sec))
    tw = S._thin_walled([S._Kernel(sec, ys, zt, zb, cubic_coefficients(ys, zt),
                                   cubic_coefficients(ys, zb), p.y_reference, p.z_centroid,
                                   np.arange(1), np.arange(1), f, S._section_plies([sec], [1]))])[0]
    return tw.section.warping_rigidity[0], tw.section.polar_shear[0], p


def test_a_neuber_box_does_not_warp():
    """c/t_cover = h/t_web: the Bredt shear strain is uniform and ω ≡ 0 (no restraint): κ_w = 1."""
    t = 1.5e-3
    EG, _, p = warping_of(box(t, t * H / C))
    assert EG < 1e-12 * p.EI_eq[0] * C**2
    on = section_properties(box(t, t * H / C), [0.0], span=3.0, warping=True)
    assert on.warping_factor[0] == pytest.approx(1.0, abs=1e-9)


def test_rigid_webs_warp_like_the_papers_plate():
    """Webs rigid in shear: ω = y z, so EΓ = EI_covers c²/12, the warping Crawley & Dugundji's
    factor assumes (the paper's box)."""
    t = 1.5e-3
    with idealised():                            # beyond the physical ranges of a file
        ideal = Material("ideal", 1e-3, 1e-3, 1e24, 0.0, 1.0, 1.0, 1.0)
        EG, _, p = warping_of(box(t, 1e-9, ideal))
    EI_covers = 2 * AL.E * (C * t * (H / 2) ** 2)
    assert EG == pytest.approx(EI_covers * C**2 / 12, rel=1e-6)


def test_benscoter_factor_limits():
    """μ = 1 (I_p → ∞, open) is Vlasov's = Crawley & Dugundji's with the same λ; μ → 0
    (GJ = I_p, a circular tube) gives 1; κ_w falls towards 1 with span."""
    GJ, EI, c = np.array([2e6]), np.array([4e6]), np.array([0.8])
    EG = EI * c**2 / 12                          # the plate's: λ² = 12 GJ/(EI c²) = GJ/EΓ
    vlasov = closed_section_warping_factor(GJ, EG, np.array([np.inf]), 5.0)
    assert vlasov[0] == pytest.approx(warping_factor(EI, GJ, c, 5.0)[0], rel=1e-12)
    lam = np.sqrt(GJ / EG) * 5.0
    assert vlasov[0] == pytest.approx(1 / (1 - np.tanh(lam[0]) / lam[0]), rel=1e-12)
    assert closed_section_warping_factor(GJ, EG, GJ, 5.0)[0] == 1.0
    longer = closed_section_warping_factor(GJ, EG, 3 * GJ, 50.0)[0]
    assert 1.0 < longer < closed_section_warping_factor(GJ, EG, 3 * GJ, 5.0)[0]


def test_five_by_five_condenses_back_to_the_beam_stiffness():
    """The element's 5×5 with γ_xy⁰ uncoupled returns the thin-walled 4×4 when γ_xy⁰ is
    condensed (N_xy = 0)."""
    p = section_properties(box(1.5e-3, 2e-3), [0.0])
    C5 = five_by_five(p.beam, np.array([1e8]))
    assert np.allclose(beam_stiffness(C5), p.beam, rtol=1e-13, atol=1e-13 * np.abs(p.beam).max())


def test_stiffness_is_symmetric_and_moves_with_the_datum():
    """S is symmetric positive definite; moving the file's z datum moves the centroid and the
    shear centre by the same amount and changes no stiffness."""
    a = section_properties(box(1.5e-3, 2e-3), [0.0])
    b = section_properties(box(1.5e-3, 2e-3, z_shift=0.4), [0.0])
    assert np.allclose(a.beam[0], a.beam[0].T) and np.all(np.linalg.eigvalsh(a.beam[0]) > 0)
    assert np.allclose(b.beam, a.beam, rtol=1e-10, atol=1e-10 * np.abs(a.beam).max())
    assert b.centroid[0, 1] - a.centroid[0, 1] == pytest.approx(0.4, rel=1e-12)
    assert b.shear_centre[0, 1] - a.shear_centre[0, 1] == pytest.approx(0.4, rel=1e-9)


def test_a_lost_spar_opens_the_cell():
    """Every ply of the rear web lost: the section is open (a channel), GJ falls to the walls'
    own torsion, Σ G b t³/3 of the remaining walls."""
    t, tw = 1.5e-3, 2e-3
    seg = box(t, tw)
    factors = (np.ones((1, 1)), np.ones((1, 1)), np.ones((1, 1)), np.ones((1, 0)),
               np.ones((1, 0)), np.zeros((1, 1)))
    p = section_properties(seg, [0.0], factors=factors)
    assert p.GJ_eq[0] == pytest.approx(AL.G12 * (2 * C * t**3 + H * tw**3) / 3, rel=1e-8)
    assert p.GA[0] == pytest.approx(AL.G12 * tw * H, rel=1e-12)


def test_boxes_solved_together_equal_one_at_a_time():
    """sections_properties solves boxes of the same web and stringer positions in one kernel
    call: the result equals section_properties of each segment alone."""
    from solver.io.wingfile import load_wing
    from solver.structure.section import sections_properties
    from wingviz.samples import find_sample

    wing = load_wing(find_sample("builtup_fsw"))
    s = np.array([0.0, 0.3, 1.0])
    together = sections_properties([(seg, s, None) for seg in wing.segments], span=wing.span,
                                   warping=True)
    for seg, p in zip(wing.segments, together):
        alone = section_properties(seg, s, span=wing.span, warping=True)
        for name in ("stiffness", "beam", "GA", "warping_factor", "shear_centre", "mass"):
            assert np.allclose(getattr(p, name), getattr(alone, name), rtol=1e-12, atol=0)


def test_stiffness_in_chunks_equals_it_at_once(monkeypatch):
    """K is formed K_CHUNK stations and rows at a time: chunks of 3 (stations and rows
    split across chunks) give the stiffness of one pass, with the stations shared between
    rows as a study's batch shares them."""
    from solver.io.wingfile import load_wing
    from solver.structure import thin_walled
    from solver.structure.section import sections_properties
    from wingviz.samples import find_sample

    wing = load_wing(find_sample("builtup_fsw"))
    s = np.linspace(0.0, 1.0, 7)
    items = [(seg, s, None) for seg in wing.segments[:3]] * 2

    def stiffness():
        return [p.stiffness for p in sections_properties(items, span=wing.span, warping=True)]

    whole = stiffness()
    monkeypatch.setattr(thin_walled, "K_CHUNK", 3)
    for a, b in zip(stiffness(), whole):
        assert np.allclose(a, b, rtol=1e-13, atol=0)
