"""The damage-tolerance map's parts (solver.studies.tolerance): its sites, its study, the
loss, the ranking and the JSON contract (docs/cli.md "wingviz tolerance")."""
import math

import numpy as np
import pytest

from solver import Material, PlateSection, Ply, Segment, Wing, load_wing
from solver.io.results import tolerance_json
from solver.rules import ModelError
from solver.studies import tolerance as tol
from solver.studies.study import StudyPoint
from solver.studies.tolerance import PlyLoss, PlySite, counted_speed, critical, ply_sites, tolerance_map
from wingviz.samples import find_sample

PLATE = Material.orthotropic("plate", E1=6.9e10, E2=5.0e9, G12=1.5e10, nu12=0.30, density=2710.0)


def _plate(plies: int, elements: int = 2) -> Wing:
    lam = tuple(Ply(PLATE, math.radians(a), 0.0049 / plies) for a in (45, -45, -45, 45)[:plies])
    return Wing("plate", (Segment(1.5, 0.0, elements, 0.1, 0.1, PlateSection(lam)),))


@pytest.fixture(scope="module")
def box():
    return load_wing(find_sample("box_beam_ud"))


def test_the_sites_are_every_ply_of_every_chosen_cover_and_element(box):
    sites = ply_sites(box)
    assert len(sites) == 6 * 2 * 10 and sites[0] == PlySite(1, "top", 1)
    assert sites[10] == PlySite(1, "bottom", 1) and sites[-1] == PlySite(6, "bottom", 10)
    assert ply_sites(box, ("bottom",), [5, 2]) == tuple(
        PlySite(e, "bottom", p) for e in (2, 5) for p in range(1, 11))
    assert str(PlySite(5, "top", 1)) == "element 5 top cover ply 1"
    assert str(PlySite(3, "web2", 4)) == "element 3 web 2 ply 4"


def test_bad_sites_are_refused_with_the_key(box):
    with pytest.raises(ModelError, match="element 7 does not exist.*1-6") as err:
        ply_sites(box, elements=[1, 7])
    assert err.value.key == "elements[1]"
    with pytest.raises(ModelError, match="must be one of") as err:
        ply_sites(box, ("side",))
    assert err.value.key == "skins[0]"
    assert len(ply_sites(box, ("webs",))) == 6 * 2    # two one-ply webs (side walls)
    with pytest.raises(ModelError, match="no plies to damage"):
        ply_sites(_plate(2), ("webs",))               # a plate has no webs
    with pytest.raises(ModelError, match="no plies to damage"):
        ply_sites(_plate(2), ("bottom",))             # a plate's one laminate is "top"


def test_the_site_count_is_bounded_before_the_sites_are_built(box, monkeypatch):
    monkeypatch.setattr(tol, "MAX_SITES", 119)
    with pytest.raises(ModelError, match="120 ply sites is more than the 119"):
        ply_sites(box)


def test_a_site_compounds_with_the_damage_in_the_file(box):
    study = PlyLoss(ply_sites(box), 0.5)
    w = study.wing_at(box, 44.0)
    assert w.damage[-1].elements == (3,) and w.damage[-1].skin == "top"
    assert w.damage[-1].plies == (5,) and w.damage[-1].fraction == 0.5
    assert w.damage[:-1] == box.damage
    for bad in (-1.0, 120.0, 2.5):
        with pytest.raises(ModelError, match="does not exist"):
            study.wing_at(box, bad)
    for fraction in (0.0, 1.5, math.nan):
        with pytest.raises(ModelError):
            PlyLoss(study.sites, fraction)


def _point(vd, vf, no_stiffness=False):
    return StudyPoint(0.0, vd, vf, None, None, (), no_stiffness=no_stiffness)


def test_the_counted_speed_and_the_critical_instability():
    assert counted_speed(_point(200.0, 300.0), 1000.0) == 200.0
    assert counted_speed(_point(None, 300.0), 1000.0) == 300.0
    assert counted_speed(_point(None, None), 1000.0) == 1000.0   # none in range: the top
    assert counted_speed(_point(None, None, True), 1000.0) == 0.0
    assert critical(_point(200.0, 300.0)) == "divergence"
    assert critical(_point(None, 300.0)) == "flutter" and critical(_point(400.0, 300.0)) == "flutter"
    assert critical(_point(None, None)) is None


def test_a_site_that_leaves_no_stiffness_loses_everything():
    m = tolerance_map(_plate(1))                      # one ply: losing it leaves nothing
    assert [r.loss for r in m.sites] == [1.0, 1.0]
    assert all(r.point.no_stiffness and r.speed_m_s == 0.0 for r in m.sites)
    row = tolerance_json(m)["sites"][0]
    assert row["no_stiffness"] is True and row["divergence_speed_m_s"] is None


@pytest.fixture(scope="module")
def plate_map():
    return tolerance_map(_plate(4, 3))


def test_the_ranking_grid_and_worst_sites(plate_map):
    m = plate_map
    ranked = m.ranked()
    assert [r.loss for r in ranked] == pytest.approx(sorted((r.loss for r in m.sites),
                                                            reverse=True), abs=1e-12)
    assert m.worst(5) == ranked[:5] and m.skins == ("top",)
    elements, grid = m.grid("top")
    assert elements == [1, 2, 3] and grid.shape == (3, 4)
    assert grid[1, 2] == next(r.loss for r in m.sites if r.site == PlySite(2, "top", 3))
    worst = m.worst_by_laminate()
    assert set(worst) == {(1, "top"), (2, "top"), (3, "top")}
    assert worst[(1, "top")] == next(r for r in ranked if r.site.element == 1)


def test_the_json_contract(plate_map):
    doc = tolerance_json(plate_map)
    assert {"divergence_speed_m_s", "flutter_speed_m_s"} <= set(doc["intact"])
    assert len(doc["sites"]) == 12
    for row, r in zip(doc["sites"], plate_map.sites):
        assert {"element", "skin", "ply", "fraction", "divergence_speed_m_s",
                "flutter_speed_m_s", "loss"} <= set(row)
        assert (row["element"], row["skin"], row["ply"]) == (r.site.element, r.site.skin, r.site.ply)
        assert row["fraction"] == 1.0 and row["loss"] == r.loss
    assert doc["intact"]["divergence_speed_m_s"] == plate_map.intact.divergence_speed_m_s
    assert sorted(row["rank"] for row in doc["sites"]) == list(range(1, 13))
    assert set(doc["units"]) >= {"loss", "divergence_speed_m_s", "fraction"}
    assert np.isfinite([row["loss"] for row in doc["sites"]]).all()
