"""The damage-tolerance map of the paper's damaged box: Kapania & Castel, "A Simple Element
for Aeroelastic Analysis of Undamaged and Damaged Wings", AIAA J. 28(2), 1990, Fig. 9 and
text (the unswept box of unidirectional ten-ply covers, six elements, `box_beam_ud`).

- Every site of the map is the same analysis as damaging that ply directly (the wing file's
  ``[[damage]]`` entry, what ``wingviz damage`` writes) and analysing: equal to 1e-6 (the
  same computation; the tolerance leaves room only for round-off in a different order).
- Element 5, top ply 1 lost gives the README's one-ply ratios (V_d 0.999, V_f 0.998 of
  intact), as the paper's Fig. 9 reports small losses for one ply.
- The ranking: a ply's loss follows its share of the critical mode's strain energy (per unit
  length ½(EI_eq κ² + 2 K_eq κ τ′ + GJ_eq τ′²), docs/formulation.md): the stiffness it
  takes away times the curvature or twist rate squared where it lies. The cantilever's
  bending moment and torque, and so its curvature and twist rate, are largest at the root
  and fall to zero at the tip: root plies rank first, tip plies last, monotonically along
  the span. Within a cover the outermost ply (ply 1) is farthest from the box's neutral
  plane (bending stiffness ~ z²; the enclosed area of the torsion cell is largest), so it
  costs most, ply 10 least. The unidirectional box is symmetric: a top ply and its bottom
  mirror cost the same.
"""
import pytest

from solver import load_wing
from solver.analysis import analyze
from solver.studies.tolerance import PlySite, tolerance_map
from solver.studies.variations import with_damage
from wingviz.samples import find_sample


@pytest.fixture(scope="module")
def wing():
    return load_wing(find_sample("box_beam_ud"))


@pytest.fixture(scope="module")
def tmap(wing):
    return tolerance_map(wing)


def test_every_site_equals_a_direct_damage_and_analysis(wing, tmap):
    assert len(tmap.sites) == 120
    for r in tmap.sites:
        s = r.site
        direct = analyze(with_damage(wing, [s.element], s.skin, [s.ply], 1.0))
        assert r.point.divergence_speed_m_s == pytest.approx(direct.divergence.speed_m_s, rel=1e-6)
        assert r.point.flutter_speed_m_s == pytest.approx(direct.flutter.speed_m_s, rel=1e-6)
        assert r.point.flutter_mode == direct.flutter.mode


def test_element_5_top_ply_1_gives_the_one_ply_ratios(wing, tmap):
    intact = analyze(wing)
    assert tmap.intact.divergence_speed_m_s == pytest.approx(intact.divergence.speed_m_s, rel=1e-12)
    r = next(r for r in tmap.sites if r.site == PlySite(5, "top", 1))
    assert round(r.point.divergence_speed_m_s / intact.divergence.speed_m_s, 3) == 0.999
    assert round(r.point.flutter_speed_m_s / intact.flutter.speed_m_s, 3) == 0.998
    assert r.critical == "divergence"                 # V_d < V_f: the loss is V_d's
    assert r.loss == pytest.approx(1 - r.point.divergence_speed_m_s / intact.divergence.speed_m_s)


def test_the_ranking_puts_the_root_and_the_outer_plies_first(tmap):
    worst = tmap.worst(2)
    assert [r.site for r in worst] == [PlySite(1, "top", 1), PlySite(1, "bottom", 1)]
    assert tmap.ranked()[-1].site.element == 6
    for skin in ("top", "bottom"):
        elements, grid = tmap.grid(skin)
        assert elements == [1, 2, 3, 4, 5, 6]
        assert (grid > 0).all()                        # every lost ply costs speed
        assert (grid[:-1] > grid[1:]).all()            # root to tip, each ply
        assert (grid[:, :-1] > grid[:, 1:]).all()      # outer to inner, each element
    assert tmap.grid("top")[1] == pytest.approx(tmap.grid("bottom")[1], rel=1e-9)
