"""The default wing's scene in a real headless Chromium: covers, cut-away, modes, plots,
several browsers. Pixels are checked where the fixed camera projects each part."""
from __future__ import annotations

import numpy as np
import pytest

from wingviz.plots import FLUTTER_POINT_COLOR, PLOT_AXES, plot_speed_limit
from wingviz.samples import default_wing_path, find_sample
from wingviz.text import mach_text
from wingviz.viewer.geometry import COLORS
from wingviz.viewer.panels import mode_label
from wingviz.viewer.server import CUTAWAY

from .conftest import H, W, box_of, inside, mask, open_viewer, project, render, wait_for


@pytest.fixture(scope="module")
def scene(browser):
    """The default wing without its orientation aids (the pixel checks here are about the
    wing; test_aids.py has the aids)."""
    with open_viewer(browser, default_wing_path()) as opened:
        opened[0].set_aids(False)
        yield opened


@pytest.fixture(scope="module")
def original_scene(browser):
    """The default wing as first sized: stringers of four times the area, about a pixel
    wide in these renders (the re-sized wing's are below a pixel, too thin to count); without
    its orientation aids, as :func:`scene`."""
    with open_viewer(browser, find_sample("builtup_fsw_original")) as opened:
        opened[0].set_aids(False)
        yield opened


def _outer_centres(part):
    """Centre of each element's cover (mean of its vertices), (n, 3)."""
    return np.array([part.mesh.vertices[part.element == e].mean(0) for e in part.elements])


def _window(img, cr, half=3):
    c, r = np.round(cr).astype(int)
    return img[max(r - half, 0):r + half + 1, max(c - half, 0):c + half + 1]


def test_binds_loopback_by_default(scene):
    viewer, _, _ = scene
    assert viewer.server.get_host() == "127.0.0.1"
    assert viewer.url.startswith("http://127.0.0.1:")


def test_the_page_renders_at_full_resolution_however_slow_its_frames(scene):
    """viser lowers a slow page's resolution (to 0.875 or 0.75 of a device pixel): renders
    taken before and after such a drop differed by a pixel at every edge. The pinned page
    keeps its canvas buffer at its CSS size."""
    _, page, _ = scene
    assert page.url.endswith("?fixedDpr=1")
    sizes = page.evaluate("[...document.querySelectorAll('canvas')].filter(c => c.width)"
                          ".map(c => [c.width, c.height, c.clientWidth, c.clientHeight])")
    assert sizes and all(w == cw and h == ch for w, h, cw, ch in sizes)


def test_top_covers_visible_where_the_camera_projects_them(scene):
    viewer, _, client = scene
    viewer.set_cutaway("off")
    viewer.show_undeformed()
    img = render(viewer, client, "top")
    tops = [p for p in viewer.solved.parts if p.component == "top"]
    assert len(tops) == viewer.solved.wing.n_elements          # one layup per element
    for part in tops:
        (centre,) = project(viewer, "top", _outer_centres(part))
        assert 0 <= centre[0] < W and 0 <= centre[1] < H
        win = _window(img, centre)
        assert mask(win, part.color, tol=8).mean() > 0.8, part.label
    # webs and stringers are inside the box: from (almost straight) above only the spar
    # walls at the box edges show, edge-on
    wing_px = (img < 240).any(-1).sum()
    assert mask(img, COLORS["web"]).sum() < 0.01 * wing_px
    assert mask(img, COLORS["stringer"]).sum() < 20
    # background around the wing
    assert (img[:5, :5] > 245).all() and (img[-5:, -5:] > 245).all()


def _mid_points(part, up=0.5):
    """Per element, a point mid-way along it, ``up`` of the way from the bottom to the top
    of the part, (n, 3)."""
    out = []
    for e in part.elements:
        v = part.mesh.vertices[(part.element == e) & (part.xi > 0.1) & (part.xi < 0.9)]
        lo, hi = v[v[:, 2] < v[:, 2].mean()].mean(0), v[v[:, 2] >= v[:, 2].mean()].mean(0)
        out.append(lo + up * (hi - lo))
    return np.array(out)


def test_cutaway_shows_webs_and_stringers(original_scene):
    viewer, _, client = original_scene
    viewer.show_undeformed()
    viewer.set_cutaway("off")
    closed = render(viewer, client, "iso")
    viewer.set_cutaway(CUTAWAY[1])                                  # hide the top cover
    try:
        opened = render(viewer, client, "iso")
    finally:
        viewer.set_cutaway("off")
    parts = {p.name: p for p in viewer.solved.parts}
    # all web and stringer pixels lie where the camera projects those parts
    for component, colour, least in (("web", COLORS["web"], 2000),
                                     ("stringer", COLORS["stringer"], 120)):
        verts = np.concatenate([p.mesh.vertices for p in parts.values()
                                if p.component == component])
        m = mask(opened, colour)
        assert m.sum() > least, component
        assert inside(m, box_of(project(viewer, "iso", verts))) > 0.97, component
        assert m.sum() > 2 * mask(closed, colour).sum(), component
    # the inner webs, hidden by the top cover, now show in every element
    for name in ("webs/2", "webs/3"):
        points = _mid_points(parts[name], up=0.7)
        seen = [mask(_window(img, cr, 1), COLORS["web"]).any()
                for img in (opened, closed) for cr in project(viewer, "iso", points)]
        n = len(parts[name].elements)
        assert sum(seen[:n]) >= 0.75 * n, name                   # cut away: visible
        assert sum(seen[n:]) == 0, name                          # closed: hidden
    # and the top covers' colours are gone from the middle of the box
    for part in [p for p in parts.values() if p.component == "top"]:
        (centre,) = project(viewer, "iso", _outer_centres(part))
        # hue within the mask's usual 10°: shading shifts a lit face's hue by up to ~9°
        # (element 5's cover at this view); neighbouring covers differ by > 30°
        assert mask(_window(closed, centre), part.color).mean() > 0.8
        assert mask(_window(opened, centre), part.color).mean() < 0.5


def test_translucent_top_cover_lets_the_webs_through(scene):
    viewer, _, client = scene
    viewer.show_undeformed()
    viewer.set_cutaway(CUTAWAY[2])
    try:
        img = render(viewer, client, "top")
    finally:
        viewer.set_cutaway("off")
    assert mask(img, COLORS["web"], min_sat=0.2).sum() > 100


def test_mode_dropdown_lists_the_solver_frequencies(scene):
    viewer, page, _ = scene
    a = viewer.solved.analysis
    expected = [mode_label(a, i) for i in range(len(a.modes.frequencies_hz))]
    assert expected[0].startswith("Mode 1 — ")
    assert expected[0].endswith(f"({a.modes.characters[0]})")
    page.get_by_role("combobox", name="Mode", exact=True).click()
    options = page.get_by_role("option")
    options.first.wait_for(timeout=15000)
    assert options.all_inner_texts() == expected
    page.keyboard.press("Escape")


def test_mode_phases_move_the_tip_as_the_shape_says(scene):
    """Mode 1 (bending, tip w > 0 at phase 0 by the solver's sign convention): from the
    front, the tip is higher at phase 0 than at 180 deg; the root stays put."""
    from solver import fields

    viewer, _, client = scene
    a = viewer.solved.analysis
    tip_w = float(fields(a.model, a.modes.shapes[:, 0]).w[-1])
    assert tip_w > 0 and a.modes.characters[0] == "bending"
    viewer.set_amplitude(0.1)
    viewer.show_mode(1)
    frames = {}
    for phase in (0.0, 180.0):
        viewer.set_phase(phase)
        frames[phase] = render(viewer, client, "front")
    viewer.show_undeformed()
    assert np.abs(frames[0.0].astype(int) - frames[180.0].astype(int)).max() > 100

    tip_cover = next(p for p in viewer.solved.parts
                     if p.component == "top" and viewer.solved.wing.n_elements - 1 in p.elements)
    def tip_row(img):
        m = mask(img, tip_cover.color, tol=8)
        cols = np.nonzero(m.any(0))[0]
        right = m[:, cols.max() - 8:cols.max() + 1]        # the outermost columns: the tip
        return np.nonzero(right.any(1))[0].mean()
    assert tip_row(frames[0.0]) < tip_row(frames[180.0]) - 10   # image rows grow downwards


def test_a_playing_mode_changes_the_frames(scene):
    viewer, _, client = scene
    viewer.show_mode(2)
    viewer.set_playing(True)
    try:
        f0 = client.get_render(H, W, transport_format="png")
        n0 = viewer.frames
        assert wait_for(lambda: viewer.frames > n0 + 5)
        f1 = client.get_render(H, W, transport_format="png")
    finally:
        viewer.set_playing(False)
        viewer.show_undeformed()
    assert np.abs(f0.astype(int) - f1.astype(int)).max() > 50


def test_vg_plot_shows_the_flutter_point(scene):
    viewer, page, _ = scene
    a = viewer.solved.analysis
    assert a.flutter is not None
    images = page.locator("img")
    assert wait_for(lambda: images.count() >= 2)
    from io import BytesIO

    import matplotlib.image

    shots = []
    for i in range(images.count()):
        box = images.nth(i).bounding_box()
        if box and box["width"] > 200:
            shots.append(matplotlib.image.imread(BytesIO(images.nth(i).screenshot()), "png"))
    assert len(shots) == 2                                         # V-g and V-f
    vg = (np.asarray(shots[0])[..., :3] * 255).astype(np.uint8)
    red = mask(vg, FLUTTER_POINT_COLOR, tol=6, min_sat=0.6)
    assert red.sum() > 20                                          # the flutter marker
    cols = np.nonzero(red)[1]
    v_max = plot_speed_limit(a.flutter_curves, viewer.solved.wing)
    left, _, width, _ = PLOT_AXES                                 # the plot area, 0..v_max
    expected = (left + width * a.flutter.speed_m_s / v_max) * vg.shape[1]
    assert abs(cols.mean() - expected) < 0.03 * vg.shape[1]
    assert page.get_by_text(f"V_f = {a.flutter.speed_m_s:.1f} m/s").count() >= 1
    # issue 11: with its Mach number, and the branch closest to instability in the panel text
    mach = mach_text(a.mach(a.flutter.speed_m_s))
    assert page.get_by_text(f"V_f = {a.flutter.speed_m_s:.1f} m/s ({mach})").count() >= 1
    m = a.least_margin
    assert page.get_by_text(f"Least stable: mode {m.mode}, g = {m.damping:+.2g}").count() >= 1


def test_several_browsers_share_the_state(scene, browser):
    from wingviz.viewer.screenshot import connect

    viewer, page, client = scene
    page2, client2 = connect(viewer, browser, width=W + 40, height=H + 40)
    try:
        viewer.show_mode(3)
        viewer.set_phase(45.0)
        label = mode_label(viewer.solved.analysis, 2)
        for p in (page, page2):
            p.get_by_text(f"Showing: {label}").first.wait_for(timeout=15000)
        a = render(viewer, client, "iso")
        b = render(viewer, client2, "iso")
        assert np.abs(a.astype(int) - b.astype(int)).mean() < 1.0
    finally:
        viewer.show_undeformed()
        page2.close()


def test_flutter_and_divergence_shapes_and_the_tracked_modes(scene):
    viewer, page, client = scene
    a = viewer.solved.analysis
    viewer.show_undeformed()
    still = render(viewer, client, "iso")
    viewer.show_flutter()
    frames = []
    for phase in (0.0, 90.0):
        viewer.set_phase(phase)
        frames.append(render(viewer, client, "iso"))
    viewer.show_divergence()
    viewer.set_phase(0.0)
    diverged = render(viewer, client, "iso")
    viewer.show_undeformed()
    for img in frames + [diverged]:
        assert np.abs(img.astype(int) - still.astype(int)).max() > 100
    assert np.abs(frames[0].astype(int) - frames[1].astype(int)).max() > 100
    page.get_by_text(f"V_d = {a.divergence.speed_m_s:.1f} m/s").first.wait_for(timeout=15000)
    # the speed slider lists every tracked branch at that speed
    from wingviz.plots import branch_at

    V = 300.0
    viewer.set_track_speed(V)
    page.get_by_text(f"Tracked modes at {V:.0f} m/s:").wait_for(timeout=15000)
    c = a.flutter_curves
    for i in range(c.speed.shape[0]):
        g = branch_at(c.speed[i], c.damping[i], V)
        cell = "—" if not np.isfinite(g) else f"{g:+.4f}"
        assert page.get_by_role("cell", name=cell, exact=True).count() >= 1


def test_clicking_a_cover_selects_its_element(scene, browser):
    """A real click on the canvas, where the camera shows an element's top cover, selects
    that element for the Layup folder."""
    import viser.transforms as vtf

    from wingviz.viewer.camera import FOV, camera_pose, scene_bounds
    from wingviz.viewer.screenshot import connect
    from wingviz.viewer.server import GUI_PANEL

    viewer, _, _ = scene
    viewer.show_undeformed()
    viewer.set_cutaway("off")
    page, client = connect(viewer, browser, width=1280, height=800)
    try:
        page.add_style_tag(content=".mantine-Notifications-root { display: none !important; }")
        viewer.set_view(client, "top")
        assert wait_for(lambda: np.allclose(client.camera.fov, FOV))
        render(viewer, client, "top")                         # the scene has arrived
        position, wxyz, _ = camera_pose("top", scene_bounds(viewer.solved.parts), aspect=1280 / 800,
                                        panel=GUI_PANEL)
        R = vtf.SO3(np.asarray(wxyz)).as_matrix()
        f = 400 / np.tan(FOV / 2)
        for e in (7, 4):
            part = next(p for p in viewer.solved.parts if p.component == "top" and e in p.elements)
            cam = (part.mesh.vertices[part.element == e].mean(0) - position) @ R
            x, y = 640 + f * cam[0] / cam[2], 400 + f * cam[1] / cam[2]
            assert 0 < x < 900 and 0 < y < 800                   # left of the GUI panel
            page.mouse.click(x, y)
            page.get_by_text(f"Element {e + 1} (plies outermost first)").wait_for(timeout=15000)
    finally:
        page.close()
