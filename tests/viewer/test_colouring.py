"""Colour by a physical quantity and the orientation aids, without a browser: the pieces,
the values behind each colour, the scales, and where the aids are."""
from __future__ import annotations

import numpy as np
import pytest

from solver.structure.modes import element_strain_energy
from wingviz.viewer.colouring import NEUTRAL, choices, colour_bar_html, colours, pieces
from wingviz.viewer.overlays import aids, scale_length
from wingviz.viewer.scene import motion_of, solve

from .conftest import SAMPLES


def test_pieces_split_every_part_by_element_without_losing_a_face(fsw):
    whole = pieces(fsw.parts, by_element=False)
    assert [p.name for p in whole] == [p.name for p in fsw.parts]
    split = pieces(fsw.parts, by_element=True)
    for part in fsw.parts:
        mine = [p for p in split if p.part is part]
        assert sorted(p.element for p in mine) == sorted(part.elements)
        assert sum(len(p.faces) for p in mine) == len(part.mesh.faces)
        for p in mine:
            v = np.arange(len(part.element)) if p.vertices is None else p.vertices
            assert (part.element[v] == p.element).all()
            assert p.faces.max() < len(v)


def test_thickness_colours_follow_the_covers_and_webs(fsw):
    split = pieces(fsw.parts, by_element=True)
    col, scale = colours(fsw, "thickness", split)
    tops = sorted((p for p in split if p.part.component == "top"), key=lambda p: p.element)
    t = [sum(ply.thickness for ply in p.part.laminate) * 1e3 for p in tops]
    assert t == sorted(t, reverse=True)                            # thinning outboard
    assert scale.unit == "mm" and scale.lo <= min(t) and scale.hi >= max(t)
    assert col[tops[0].name] == scale.colour(t[0]) and col[tops[-1].name] == scale.colour(t[-1])
    web = next(p for p in split if p.part.component == "web" and p.element == 0)
    assert col[web.name] == scale.colour(fsw.wing.segments[0].section.webs[0].thickness * 1e3)
    assert all(col[p.name] == NEUTRAL for p in split if p.part.component == "stringer")
    assert scale.partial and "does not apply" in colour_bar_html(scale)
    assert "wall thickness [mm]" in colour_bar_html(scale)


def test_stiffness_and_damage_colours_are_the_solver_figures(fsw, tmp_path):
    split = pieces(fsw.parts, by_element=True)
    col, scale = colours(fsw, "EI_eq", split)
    EI = fsw.analysis.sections.EI_eq
    assert (scale.lo, scale.hi) == (pytest.approx(EI.min()), pytest.approx(EI.max()))
    for p in split:
        assert col[p.name] == scale.colour(EI[p.element])
    assert not scale.partial
    path = tmp_path / "w.toml"
    path.write_text((SAMPLES / "builtup_fsw.toml").read_text() + '\n[[damage]]\nelements = [5]\n'
                    'skin = "top"\nplies = [3]\nfraction = 0.9\n')
    damaged = solve(path)
    split = pieces(damaged.parts, by_element=True)
    col, scale = colours(damaged, "damage", split)
    cover = next(p for p in split if p.part.component == "top" and p.element == 4)
    t = np.array([ply.thickness for ply in cover.part.laminate])
    expected = 100 * 0.9 * t[2] / t.sum()                          # thickness-weighted
    assert scale.lo == 0 and scale.hi == pytest.approx(expected) and scale.unit == "%"
    assert col[cover.name] == scale.colour(expected)
    intact = next(p for p in split if p.part.component == "top" and p.element == 3)
    assert col[intact.name] == scale.colour(0.0)


def test_strain_energy_density_shares_add_up_and_the_shape_is_named(fsw):
    a = fsw.analysis
    q = a.modes.shapes[:, 0]
    U = element_strain_energy(a.model, q)
    assert U.sum() == pytest.approx(0.5 * q @ (a.model.K @ q), rel=1e-10)
    split = pieces(fsw.parts, by_element=True)
    m = motion_of(fsw, ("mode", 0))
    col, scale = colours(fsw, "strain energy", split, m.q, m.label)
    density = 100 * U / U.sum() / a.layout.length                  # % of the total per m
    assert (density * a.layout.length).sum() == pytest.approx(100.0)
    assert scale.hi == pytest.approx(density.max()) and scale.title.endswith(m.label)
    root = next(p for p in split if p.part.component == "top" and p.element == 0)
    assert col[root.name] == scale.colour(density[0])
    assert density[0] == density.max()                             # bending: the root works
    with pytest.raises(ValueError, match="needs a mode"):
        colours(fsw, "strain energy", split)


def test_a_beam_wing_offers_no_laminate_quantities(goland, fsw):
    assert choices(goland.wing) == ("laminate", "EI_eq", "GJ_eq", "strain energy")
    assert choices(fsw.wing) == ("laminate", "thickness", "EI_eq", "GJ_eq", "damage",
                                 "strain energy", "tolerance")


def test_aids_sit_at_the_root_and_the_axes_only_on_beams(fsw, goland):
    for solved in (fsw, goland):
        a = aids(solved)
        (o, x_end), = a.arrows["triad/x"][0]
        assert np.allclose(x_end - o, [np.linalg.norm(x_end - o), 0, 0])   # x outboard
        (_, y_end), = a.arrows["triad/y"][0]
        assert (y_end - o)[1] > 0                                  # y aft
        root_le = a.anchored["leading edge"][0].points[0, 0]
        assert o[1] < root_le[1] and o[0] < 0.0                   # ahead and inboard
        (tail, tip), = a.arrows["flow"][0]
        assert tip[1] > tail[1]                                    # the flow goes aft
        arms = a.lines["scale"][0]
        assert np.linalg.norm(arms[0, 1] - arms[0, 0]) == pytest.approx(a.scale_m)
        assert np.linalg.norm(arms[2, 1] - arms[2, 0]) == pytest.approx(a.scale_m)
    assert "elastic axis" not in aids(fsw).anchored
    ea = aids(goland).anchored["elastic axis"][0]
    sec = goland.wing.segments[0].section
    chord = goland.wing.segments[0].root_chord
    le = aids(goland).anchored["leading edge"][0].points[0, 0]
    assert ea.points[0, 0, 1] - le[1] == pytest.approx(sec.elastic_axis * chord, rel=1e-6)
    texts = [label.text for label in aids(goland).labels]
    assert "elastic axis (33 % chord)" in texts and "mass axis (43 % chord)" in texts


def test_the_scale_bar_is_a_round_length_near_a_fifth_of_the_span():
    assert scale_length(6.0) == 1.0
    assert scale_length(1.5) == 0.2
    assert scale_length(40.0) == 10.0
    assert scale_length(0.3) == 0.05


def test_a_motion_states_what_its_amplitude_means(fsw):
    m = motion_of(fsw, ("mode", 0))
    text = m.scale_text(0.1, fsw.span)
    assert text.startswith("amplitude 0.1: largest deflection 0.60 m (0.10 span), rotation ")
    assert m.scale_text(0.2, fsw.span).startswith("amplitude 0.2: largest deflection 1.20 m")


def test_tolerance_colours_are_each_laminates_worst_ply_on_a_centred_scale(fsw):
    from solver.studies.tolerance import tolerance_map

    m = tolerance_map(fsw.wing, ("top", "bottom", "webs"), elements=[1, 2])
    split = pieces(fsw.parts, by_element=True)
    with pytest.raises(ValueError, match="not been computed"):
        colours(fsw, "tolerance", split)
    col, scale = colours(fsw, "tolerance", split, tolerance=m)
    assert scale.lo == -scale.hi and scale.cmap == "RdBu_r" and scale.unit == "%"
    worst = m.worst_by_laminate()
    assert scale.hi == pytest.approx(max(abs(100 * r.loss) for r in worst.values()))
    for p in split:
        skin = {"top": "top", "bottom": "bottom"}.get(p.part.component)
        if p.part.component == "web":
            skin = "web" + p.part.name.rsplit("/", 1)[1]
        r = worst.get((p.element + 1, skin)) if skin else None
        assert col[p.name] == (NEUTRAL if r is None else scale.colour(100 * r.loss)), p.name
    assert any(p.part.component == "web" and col[p.name] != NEUTRAL for p in split)
    assert all(col[p.name] == NEUTRAL for p in split if p.element >= 2)   # not in the map
    r, g, b = scale.colour(0.0)
    assert min(r, g, b) > 235                                 # zero change is white
    assert "tolerance" in choices(fsw.wing)


def test_the_viewer_computes_the_tolerance_map_in_the_background():
    import time

    from wingviz.viewer.server import WingViewer

    viewer = WingViewer(SAMPLES / "box_beam_ud.toml", port=0, watch=False, log=lambda _: None)
    try:
        viewer.set_colour_by("tolerance")
        deadline = time.monotonic() + 120
        while viewer.colour_scale is None and time.monotonic() < deadline:
            time.sleep(0.2)
        assert viewer.tolerance is not None and len(viewer.tolerance.sites) == 120
        assert viewer.colour_scale.lo == -viewer.colour_scale.hi
    finally:
        viewer.stop()
