"""The live model in a real headless Chromium: a save on disk (an atomic rename, as the
editor does) re-solves and updates the browser; an invalid file keeps the last good scene
and shows the error."""
from __future__ import annotations

import numpy as np
import pytest

from wingviz.editor.safe_save import atomic_save
from wingviz.viewer.geometry import COLORS
from wingviz.viewer.panels import mode_label

from .conftest import mask, open_viewer, project, render, wait_for

DAMAGE = '\n[[damage]]\nelements = [5]\nskin = "top"\nplies = [3]\nfraction = 1.0\n'


@pytest.fixture()
def live(browser, wing_copy):
    path = wing_copy("builtup_fsw")
    lines: list[str] = []
    with open_viewer(browser, path, watch=True, log=lines.append) as (viewer, page, client):
        yield path, viewer, page, client, lines


def _centre(viewer, e, view="top"):
    part = next(p for p in viewer.solved.parts if p.component == "top" and e in p.elements)
    centre = part.mesh.vertices[part.element == e].mean(0)
    return part, project(viewer, view, centre[None])[0]


def _at(img, cr, half=3):
    c, r = np.round(cr).astype(int)
    return img[r - half:r + half + 1, c - half:c + half + 1]


def test_damage_saved_on_disk_shows_on_its_element(live):
    path, viewer, page, client, lines = live
    before = render(viewer, client, "top")
    assert mask(before, COLORS["damage"], tol=6, min_sat=0.6).sum() == 0    # intact: no red
    generation = viewer.generation
    atomic_save(path, path.read_text() + DAMAGE)                   # a new inode at the path
    assert wait_for(lambda: viewer.generation > generation, timeout=15)
    assert viewer.error is None
    after = render(viewer, client, "top")
    red = mask(after, COLORS["damage"], tol=6, min_sat=0.6)
    part, centre = _centre(viewer, 4)
    assert part.elements == (4,) and "damaged 100% (plies 3)" in part.label
    assert mask(_at(after, centre), COLORS["damage"], tol=6, min_sat=0.6).mean() > 0.8
    # red only on element 5's top cover: nowhere near the other elements' centres
    for e in (0, 1, 2, 3, 5, 6, 7):
        _, other = _centre(viewer, e)
        assert not mask(_at(after, other), COLORS["damage"], tol=6, min_sat=0.6).any()
    assert red.sum() > 200
    # the browser's GUI followed: the layup table and the re-solved mode labels
    viewer.select_element(5)
    page.get_by_text("Element 5 (plies outermost first)").wait_for(timeout=15000)
    assert page.get_by_text("100%").count() >= 1
    label = mode_label(viewer.solved.analysis, 0)
    assert page.get_by_role("combobox", name="Mode", exact=True).input_value() == label
    assert any("reloaded" in line for line in lines)


def test_invalid_file_keeps_the_last_good_scene_and_shows_the_error(live):
    path, viewer, page, client, lines = live
    good_text = path.read_text()
    before = render(viewer, client, "iso")
    solved = viewer.solved
    bad = good_text.replace("sweep = -30.0", "sweep = -95.0", 1)
    atomic_save(path, bad)
    assert wait_for(lambda: viewer.error is not None, timeout=15)
    assert "segments[3].sweep" in viewer.error and "-80 and 80" in viewer.error
    assert viewer.solved is solved                                   # the last good model
    # the scene stays the last good one: a render agrees with it (on a loaded machine a
    # single render may still be catching up with the page, so it is asked again)
    assert wait_for(lambda: np.abs(render(viewer, client, "iso").astype(int)
                                   - before.astype(int)).max() <= 3, timeout=15)
    page.get_by_text("Error — kept the last good model.").wait_for(timeout=15000)
    assert page.get_by_text("segments[3].sweep", exact=False).count() >= 1
    assert any("error:" in line and "segments[3].sweep" in line for line in lines)
    # a good save clears the error
    generation = viewer.generation
    atomic_save(path, good_text)
    assert wait_for(lambda: viewer.generation > generation, timeout=15)
    assert viewer.error is None
    page.get_by_text("Error — kept the last good model.").wait_for(state="hidden", timeout=15000)
