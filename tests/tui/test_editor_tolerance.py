"""`w` in the editing session: the five worst ply sites of the current layup, computed in a
worker thread (Textual's pilot drives it)."""
from __future__ import annotations

import io
import time

from rich.console import Console

from solver.io.wingfile import load_wing
from solver.studies.tolerance import tolerance_map
from wingviz.editor.app import WORST_SHOWN, WingEditor, WorstSitesScreen
from wingviz.editor.document import WingDoc

SIZE = (140, 44)


async def _wait_for_map(pilot, app, timeout: float = 120.0) -> None:
    start = time.monotonic()
    while app.mapping is not None:
        assert time.monotonic() - start < timeout, "the tolerance map did not finish"
        await pilot.pause(0.1)
    await pilot.pause()


async def test_w_lists_the_five_worst_sites_of_the_current_layup(wing_file):
    expected = tolerance_map(load_wing(wing_file)).worst(WORST_SHOWN)
    app = WingEditor(WingDoc.load(wing_file))
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("w")
        await _wait_for_map(pilot, app)
        assert isinstance(app.screen, WorstSitesScreen)
        shown = app.screen.tolerance.worst(WORST_SHOWN)
        assert [r.site for r in shown] == [r.site for r in expected]
        assert [r.loss for r in shown] == [r.loss for r in expected]
        console = Console(width=120, record=True, file=io.StringIO())
        console.print(app.screen.worst_table())
        text = console.export_text()
        for r in expected:
            assert str(r.site) in text and f"{100 * r.loss:.3f}" in text
        await pilot.press("escape")
        assert not isinstance(app.screen, WorstSitesScreen)
        await pilot.press("w")                          # known: shown at once
        assert isinstance(app.screen, WorstSitesScreen) and app.mapping is None
        await pilot.press("escape")


async def test_an_edit_while_mapping_leaves_the_old_map_unshown(wing_file, monkeypatch):
    import threading

    from solver.studies import tolerance

    edited, real = threading.Event(), tolerance.tolerance_map

    def held(*args, **kwargs):                          # the map finishes after the edit
        assert edited.wait(60)
        return real(*args, **kwargs)

    monkeypatch.setattr(tolerance, "tolerance_map", held)
    app = WingEditor(WingDoc.load(wing_file))
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("w")
        assert app.mapping == app.doc.text
        assert "computing the damage-tolerance map" in str(app.query_one("#status").render())
        await pilot.press("w")
        assert "being computed" in str(app.query_one("#status").render())
        await pilot.press("tab", "d", *"0.5", "enter")  # damage top ply 1 of element 1
        assert app.mapping != app.doc.text
        edited.set()
        await _wait_for_map(pilot, app)
        assert not isinstance(app.screen, WorstSitesScreen)
        assert "the layup changed" in str(app.query_one("#status").render())
