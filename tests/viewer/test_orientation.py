"""What a new user needs to read the scene, in a real headless Chromium: the orientation
aids, colour by thickness with its colour bar, the selection on the moving wing, the mode
controls, a beam wing's axes, the large V-g / V-f, and a busy port."""
from __future__ import annotations

import socket

import numpy as np
import pytest

from wingviz.plots import DIVERGENCE_LINE_COLOR, PLOT_AXES, plot_speed_limit
from wingviz.samples import default_wing_path
from wingviz.viewer.geometry import COLORS, outline_lines
from wingviz.viewer.overlays import AID_COLORS
from wingviz.viewer.panels import mode_label
from wingviz.viewer.server import WingViewer

from .conftest import SAMPLES, H, W, mask, open_viewer, project, render, wait_for


@pytest.fixture(scope="module")
def scene(browser):
    with open_viewer(browser, default_wing_path()) as opened:
        yield opened


def _near(img, rgb, points, half=6, tol=10):
    """How many pixels of colour ``rgb`` lie within ``half`` px of each projected point."""
    out = []
    for c, r in np.round(points).astype(int):
        win = img[max(r - half, 0):r + half + 1, max(c - half, 0):c + half + 1]
        out.append(int(mask(win, rgb, tol=tol, min_sat=0.3).sum()))
    return out


def test_the_triad_flow_arrow_and_scale_bar_show_where_they_are(scene):
    viewer, _, client = scene
    viewer.show_undeformed()
    viewer.set_aids(True)
    img = render(viewer, client, "iso")
    a = viewer._aids.aids
    seen = {}
    for name in ("x", "y", "z"):
        (o, end), = a.arrows[f"triad/{name}"][0]
        mid = project(viewer, "iso", ((o + end) / 2)[None])
        seen[name] = _near(img, AID_COLORS[name], mid)[0]
        assert seen[name] > 10, name
    (tail, tip), = a.arrows["flow"][0]
    assert _near(img, AID_COLORS["flow"], project(viewer, "iso", ((tail + tip) / 2)[None]))[0] > 10
    (o, end), = a.arrows["triad/x"][0]
    viewer.set_aids(False)
    try:
        bare = render(viewer, client, "iso")
        where = project(viewer, "iso", ((o + end) / 2)[None])     # hidden: nothing there
    finally:
        viewer.set_aids(True)
    assert _near(bare, AID_COLORS["x"], where)[0] < 0.25 * seen["x"]


def test_colour_by_thickness_paints_thick_roots_and_thin_tips_with_a_colour_bar(scene):
    viewer, page, client = scene
    viewer.show_undeformed()
    viewer.set_colour_by("thickness")
    try:
        img = render(viewer, client, "top")
        scale = viewer.colour_scale
        assert scale is not None and scale.unit == "mm"
        page.get_by_text("wall thickness [mm]").first.wait_for(timeout=15000)
        tops = {p.elements[0]: p for p in viewer.solved.parts if p.component == "top"}
        for e in (0, 4):                                   # thick at the root, thinner out
            part = tops[e]
            t = sum(ply.thickness for ply in part.laminate) * 1e3
            centre = project(viewer, "top", part.mesh.vertices[part.element == e].mean(0)[None])
            assert _near(img, scale.colour(t), centre, half=3, tol=12)[0] > 25, e
            other = scale.colour(scale.hi if e else scale.lo)
            assert _near(img, other, centre, half=3, tol=12)[0] < 10, e
        assert scale.colour(scale.hi) != scale.colour(scale.lo)
    finally:
        viewer.set_colour_by("laminate")
    page.get_by_text("Top covers [45/-45/90/0] 4 plies").first.wait_for(timeout=15000)


def test_the_selection_outline_moves_with_the_mode(scene):
    viewer, _, client = scene
    n = viewer.solved.wing.n_elements
    viewer.select_element(n)
    viewer.set_amplitude(0.1)
    viewer.show_mode(1)
    viewer.set_phase(0.0)
    try:
        viewer.flush()
        lines, handle, _ = viewer._selection
        m = viewer.motion
        expected = lines.points + 0.1 * np.real(m.lines(viewer.solved, lines))
        assert np.allclose(np.asarray(handle.points), expected, atol=1e-5)
        tip_lift = expected[..., 2].max() - lines.points[..., 2].max()
        assert tip_lift > 0.3                                     # 0.6 m at the tip, mostly
        img = render(viewer, client, "front")
        yellow = project(viewer, "front", expected.reshape(-1, 3)[::7])
        assert sum(k > 0 for k in _near(img, COLORS["selection"], yellow, half=3)) > 0.6 * len(yellow)
    finally:
        viewer.show_undeformed()
        viewer.select_element(1)


def test_choosing_a_mode_shows_and_plays_it_and_show_mode_does_too(scene):
    viewer, page, _ = scene
    viewer.show_undeformed()
    viewer.set_playing(False)
    label = mode_label(viewer.solved.analysis, 2)
    page.get_by_role("combobox", name="Mode", exact=True).click()
    page.get_by_role("option", name=label, exact=True).click()
    assert wait_for(lambda: viewer.showing == label)
    assert wait_for(lambda: viewer._play.value)          # chosen: it moves
    page.get_by_text("amplitude 0.1: largest deflection").first.wait_for(timeout=15000)
    page.get_by_role("button", name="Undeformed").click()
    assert wait_for(lambda: viewer.showing == "undeformed")
    viewer.set_playing(False)
    page.get_by_role("button", name="Show mode").click()
    assert wait_for(lambda: viewer.showing == label and viewer._play.value)
    viewer.set_playing(False)
    viewer.show_undeformed()


def test_the_vg_plot_marks_v_d_and_the_large_figure_opens_over_the_view(scene):
    viewer, page, _ = scene
    a = viewer.solved.analysis
    from io import BytesIO

    import matplotlib.image

    images = page.locator("img")
    assert wait_for(lambda: images.count() >= 2)
    shown = [images.nth(i) for i in range(images.count())
             if (images.nth(i).bounding_box() or {"width": 0})["width"] > 200]
    vg = (matplotlib.image.imread(BytesIO(shown[0].screenshot()), "png")[..., :3] * 255
          ).astype(np.uint8)
    blue = mask(vg, DIVERGENCE_LINE_COLOR, tol=8, min_sat=0.5)
    line = int(blue.sum(0).argmax())                              # the tallest blue column
    v_max = plot_speed_limit(a.flutter_curves, viewer.solved.wing)
    left, _, width, _ = PLOT_AXES
    expected = (left + width * a.divergence.speed_m_s / v_max) * vg.shape[1]
    assert blue[:, line].sum() > 15
    assert abs(line - expected) < 0.02 * vg.shape[1]
    viewer.set_large_plots(True)
    try:
        large = page.locator("img[alt*='damping and frequency of every tracked mode']")
        large.wait_for(timeout=10000)
        box = large.bounding_box()
        assert box["width"] > 0.55 * (W + 40) and box["x"] < 50   # over the 3-D view, large
    finally:
        viewer.set_large_plots(False)
    assert wait_for(lambda: page.locator("img[alt*='tracked mode']").count() == 0)
    page.get_by_text("— : the branch was not traced at this speed").first.wait_for(timeout=15000)


def test_a_beam_wing_shows_its_axes_and_no_cover_legend(browser):
    with open_viewer(browser, SAMPLES / "goland.toml") as (viewer, page, client):
        page.get_by_text("no covers to colour").first.wait_for(timeout=15000)
        assert page.get_by_text("Beam (given properties)").count() == 0
        img = render(viewer, client, "top")
        a = viewer._aids.aids
        for name in ("elastic axis", "mass axis"):
            lines = a.anchored[name][0]
            mids = project(viewer, "top", lines.points.mean(axis=1))
            assert sum(k > 0 for k in _near(img, AID_COLORS[name], mids, half=3)) >= 0.8 * len(mids)
        with pytest.raises(ValueError, match="no top cover"):
            viewer.set_cutaway("hide top cover")
        assert viewer.colour_choices() == ("laminate", "EI_eq", "GJ_eq", "strain energy")


def test_a_busy_port_is_reported(tmp_path):
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        lines: list[str] = []
        viewer = WingViewer(SAMPLES / "goland.toml", port=port, watch=False, log=lines.append)
        try:
            assert viewer.server.get_port() != port
            assert viewer.port_note.startswith(f"port {port} is in use")
            assert any(f"port {port} is in use" in line for line in lines)
        finally:
            viewer.stop()


def test_the_outline_of_an_element_is_anchored_to_it(scene):
    viewer, _, _ = scene
    lay = viewer.solved.analysis.layout
    lines = outline_lines(viewer.solved.wing, lay, elements=[3])
    assert (lines.element == 3).all()
    rebuilt = lay.origin[lines.element] + lay.axis[lines.element] * (
        lay.length[lines.element] * lines.xi)[..., None] + lines.offset
    assert np.allclose(rebuilt, lines.points)
    assert W > 0 and H > 0
