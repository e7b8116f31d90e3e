"""The editing session driven headlessly with Textual's pilot: keystrokes in, file and figures out."""
from __future__ import annotations

import math
import re
import threading
import time

import numpy as np
import pytest
from tui_sample import WING_TEXT

from solver.analysis import analyze
from solver.io.wingfile import load_wing
from wingviz.editor import app as tui
from wingviz.editor.app import ChoiceScreen, WingEditor
from wingviz.editor.document import WingDoc
from wingviz.text import speed_text

SIZE = (140, 44)


async def settle(pilot, app, timeout: float = 30.0) -> None:
    """Wait until the background solver has the figures of the current text."""
    start = time.monotonic()
    while app.solving or app.doc.text not in app.results:
        assert time.monotonic() - start < timeout, "the solver did not finish"
        await pilot.pause(0.05)
    await pilot.pause()


def shown(app, widget_id: str) -> str:
    return str(app.query_one(widget_id).render())


def angles(segment) -> list[float]:
    return [round(math.degrees(p.angle), 9) for p in segment]


async def test_keystrokes_edit_add_damage_undo_and_save(wing_file):
    app = WingEditor(WingDoc.load(wing_file))
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot, app)
        await pilot.press("g")                                    # scope: segment 1 (elements 1-3)
        assert "segment 1 (elements 1-3)" in shown(app, "#heading")
        await pilot.press("tab", "right", "right", "down", "enter")   # angle of top ply 2
        assert app.prompt is not None
        await pilot.press(*"30", "enter")
        assert app.prompt is None
        assert "laminate 'skin' copied inline" in shown(app, "#status")
        await pilot.press("a")                                    # a copy of ply 2 as ply 3
        assert app.table("top").row_count == 4
        assert app.table("top").cursor_row == 2
        await pilot.press("d")                                    # damage of the new ply 3
        await pilot.press(*"0.75", "enter")
        assert "elements 1-3 top ply 3: damage none -> 0.75" in shown(app, "#status")
        await pilot.press("x")                                    # remove it again ...
        assert app.table("top").row_count == 3
        await pilot.press("u")                                    # ... and undo that
        assert app.table("top").row_count == 4
        assert "modified" in app.sub_title
        await pilot.press("s")
        assert "saved" in shown(app, "#status") and not app.doc.dirty
        await pilot.press("q")                                    # nothing unsaved: quits
        await pilot.pause()
    assert app.return_code == 0 or app.return_code is None
    wing = load_wing(wing_file)                                   # the solver's own parser
    assert angles(wing.segments[0].section.top) == [0, 30, 30, -45]
    assert angles(wing.segments[0].section.bottom) == [0, 45, -45]
    assert {(d.elements, d.skin, d.plies, d.fraction) for d in wing.damage} == {
        ((4, 5), "top", (2,), 0.5), ((1, 2, 3), "top", (3,), 0.75)}
    text = wing_file.read_text()
    for comment in ("# Test wing: a tapered box", "# outer ply", "# keep me", "# an old impact",
                    "# shared by both covers of segment 1", "# inboard, tapered"):
        assert comment in text
    assert 'bottom = "skin"' in text
    assert (wing_file.parent / "wing.toml.bak").read_text() == WING_TEXT


async def test_invalid_values_are_refused_next_to_the_field(wing_file):
    app = WingEditor(WingDoc.load(wing_file))
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("tab", "right", "right", "right", "enter")  # thickness [mm] of top ply 1
        assert "thickness [mm]" in shown(app, "#prompt")
        await pilot.press(*"-1")
        assert "must be > 0" in shown(app, "#reason")
        assert "segment 1 top ply 1 thickness: must be > 0 mm, got -1 mm" in shown(app, "#reason")
        await pilot.press("enter")                                # refused: stays open
        assert app.prompt is not None and not app.doc.dirty
        await pilot.press("ctrl+a", "ctrl+k", *"abc")
        assert "'abc' is not a number" in shown(app, "#reason")
        await pilot.press("ctrl+a", "ctrl+k", *"0.7")
        assert shown(app, "#reason").startswith("✓")
        await pilot.press("escape")
        assert app.prompt is None and not app.doc.dirty
        await pilot.press("left", "left", "enter", *"steel", "enter")   # material
        assert 'unknown material "steel"' in shown(app, "#reason")
        await pilot.press("escape", "left", "down", "down", "x")  # remove ply 3 at element scope
        await pilot.press("down", "down", "down")                # stops at the last ply, 2
        await pilot.press("d", "ctrl+a", "ctrl+k", *"1.5")
        assert "must be <= 1, got 1.5" in shown(app, "#reason")
        await pilot.press("escape")
        assert app.doc.wing.segments[0].elements == 1            # the x split off element 1
        assert len(app.doc.wing.segments[0].section.top) == 2
    assert wing_file.read_text() == WING_TEXT                    # nothing was saved


async def test_live_figures_follow_edits_and_match_a_fresh_analysis_of_the_saved_file(wing_file):
    app = WingEditor(WingDoc.load(wing_file))
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot, app)
        saved = app.results[app.doc.saved_text]
        before = shown(app, "#results")
        assert f"V_f {saved.flutter_m_s:.1f} m/s" in before
        sections_before = app.current_sections[0].copy()
        await pilot.press("g", "g", "r", "ctrl+a", "ctrl+k", *"30", "enter")  # wing scope
        assert np.all(app.current_sections[0] != sections_before)  # at once, before the solve
        assert "B16" in shown(app, "#results")
        await settle(pilot, app)
        live = app.results[app.doc.text]
        after = shown(app, "#results")
        assert live.flutter_m_s != saved.flutter_m_s
        pct = 100 * (live.flutter_m_s - saved.flutter_m_s) / saved.flutter_m_s
        speed = speed_text(live.flutter_m_s, live.speed_of_sound_m_s)     # with its Mach number
        joined = " ".join(after.split())
        assert f"V_f {speed} ({pct:+.1f} %)".replace("-", "\u2212") in joined
        assert live.margin_text() is None or live.margin_text() in joined   # issue 11: margins shown
        await pilot.press("s")
        fresh = analyze(load_wing(wing_file))
        assert live.frequencies_hz == pytest.approx(fresh.modes.frequencies_hz, rel=1e-12)
        assert live.divergence_m_s == pytest.approx(fresh.divergence.speed_m_s, rel=1e-12)
        assert live.flutter_m_s == pytest.approx(fresh.flutter.speed_m_s, rel=1e-12)
        for e in range(load_wing(wing_file).n_elements):
            row = [fresh.sections.EI_eq[e], fresh.sections.GJ_eq[e], fresh.sections.K_eq[e],
                   fresh.sections.B16[e]]
            assert app.current_sections[e] == pytest.approx(row, rel=1e-12, abs=1e-6)
        await settle(pilot, app)
        wing = shown(app, "#results").split("Wing")[1].split("note")[0]
        assert not re.search(r"\([+−]\d|\(×|\(was ", wing)               # saved: no change left


async def test_typing_goes_on_while_the_wing_re_solves(wing_file, monkeypatch):
    real = tui.solve_for_display
    edited = threading.Event()

    def slow(wing):          # the solve ends only once the edits are typed, however slow they are
        edited.wait(timeout=60)
        return real(wing)

    monkeypatch.setattr(tui, "solve_for_display", slow)
    app = WingEditor(WingDoc.load(wing_file))
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause(0.1)
        assert app.solving
        await pilot.press("tab", "right", "right", "enter", *"10", "enter")   # top ply 1 angle
        await pilot.press("down", "enter", *"20", "enter")              # top ply 2 angle
        assert app.solving                                              # edits done meanwhile
        assert angles(app.doc.wing.segments[0].section.top) == [10, 20, -45]
        assert "re-solving" in shown(app, "#results")
        edited.set()
        await settle(pilot, app)
        assert "re-solving" not in shown(app, "#results")


async def test_the_tree_has_focus_first_and_enter_opens_the_plies(wing_file):
    """A new user reads left to right: arrows pick an element, enter opens its ply table."""
    app = WingEditor(WingDoc.load(wing_file))
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot, app)
        assert isinstance(app.focused, tui.Tree)
        await pilot.press("down", "down")
        assert app.element != 1
        chosen = app.element
        await pilot.press("enter")
        assert isinstance(app.focused, tui.DataTable) and app.focused.id == "top"
        assert app.element == chosen


async def test_quitting_with_unsaved_changes_asks_first(wing_file):
    app = WingEditor(WingDoc.load(wing_file))
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("g", "g", "r", "enter")                 # rotate the wing by 15
        assert app.doc.dirty
        await pilot.press("q")
        assert isinstance(app.screen, ChoiceScreen)
        await pilot.press("escape")                               # cancel: still editing
        assert not isinstance(app.screen, ChoiceScreen) and app.is_running
        await pilot.press("question_mark")                        # the help panel lists the keys
        assert isinstance(app.screen, tui.HelpScreen)
        await pilot.press("escape", "q", "d")                     # discard and quit
        await pilot.pause()
        assert not app.is_running
    assert wing_file.read_text() == WING_TEXT


async def test_saving_over_a_file_changed_on_disk_asks_first(wing_file):
    app = WingEditor(WingDoc.load(wing_file))
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("g", "g", "r", "enter")
        wing_file.write_text(WING_TEXT.replace("Test box wing", "Changed elsewhere"))
        await pilot.press("s")
        assert isinstance(app.screen, ChoiceScreen)
        await pilot.press("escape")
        assert "Changed elsewhere" in wing_file.read_text() and app.doc.dirty
        await pilot.press("s", "y")
        assert not app.doc.dirty
    assert "Changed elsewhere" not in wing_file.read_text()
    assert "Changed elsewhere" in (wing_file.parent / "wing.toml.bak").read_text()


async def test_save_and_quit_over_a_file_changed_on_disk_asks_first(wing_file):
    app = WingEditor(WingDoc.load(wing_file))
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("g", "g", "r", "enter")
        wing_file.write_text(WING_TEXT.replace("Test box wing", "Changed elsewhere"))
        await pilot.press("q", "s")                               # save and quit ...
        assert isinstance(app.screen, ChoiceScreen)               # ... asks about the change
        assert "changed on disk" in app.screen.question
        await pilot.press("escape")
        assert app.is_running and app.doc.dirty
        assert "Changed elsewhere" in wing_file.read_text()
        await pilot.press("q", "s", "y")                          # overwrite: saved, then quit
        await pilot.pause()
        assert not app.is_running
    assert load_wing(wing_file).name == "Test box wing"
    assert "Changed elsewhere" in (wing_file.parent / "wing.toml.bak").read_text()


async def test_a_solver_failure_is_shown_once_and_not_retried(wing_file, monkeypatch):
    calls = []

    def failing(wing):
        calls.append(wing)
        raise RuntimeError("no convergence")

    monkeypatch.setattr(tui, "solve_for_display", failing)
    app = WingEditor(WingDoc.load(wing_file))
    async with app.run_test(size=SIZE) as pilot:
        start = time.monotonic()
        while app.doc.text not in app.failures:
            assert time.monotonic() - start < 10, "the solve did not fail"
            await pilot.pause(0.05)
        await pilot.pause()
        panel = shown(app, "#results")
        assert "solver error: RuntimeError: no convergence" in panel
        assert "re-solving" not in panel                          # not waiting forever
        await pilot.press("g", "g", "r", "enter")                 # an edit: one new solve
        assert "angles" in shown(app, "#status")                  # its change line stays
        start = time.monotonic()
        while app.doc.text not in app.failures:
            assert time.monotonic() - start < 10, "the solve did not fail"
            await pilot.pause(0.05)
        await pilot.pause()
        assert len(calls) == 2                                    # the saved text not retried
        assert "angles" in shown(app, "#status")


def test_the_keys_of_the_session_are_documented():
    """Every key of the help panel appears in docs/editing.md's key table."""
    from pathlib import Path

    doc = (Path(__file__).resolve().parents[2] / "docs" / "editing.md").read_text()
    table = doc.split("### Keys")[1].split("###")[0]
    for _, key_shown, _, _ in tui.KEYS:
        for key in key_shown.split(" / "):
            assert f"`{key}`" in table or key == "arrows" and "arrows" in table, key


async def test_saving_a_read_only_file_says_so_and_asks(wing_file):
    """Issue 11, D15: a read-only file is not replaced behind the user's back."""
    import os

    os.chmod(wing_file, 0o444)
    app = WingEditor(WingDoc.load(wing_file))
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("g", "g", "r", "enter")
        await pilot.press("s")
        assert isinstance(app.screen, ChoiceScreen)
        assert "read-only (mode 0444)" in app.screen.question
        await pilot.press("escape")
        assert "not saved: the file is read-only" in shown(app, "#status")
        assert app.doc.dirty and wing_file.read_text() == WING_TEXT
        await pilot.press("s", "y")                               # replace it anyway
        await pilot.pause()
        assert not app.doc.dirty
    assert wing_file.read_text() != WING_TEXT and (wing_file.stat().st_mode & 0o777) == 0o444


async def test_hostile_names_show_as_text_in_the_editor(wing_file):
    """Issue 11, B7/C9: markup and control characters in names are shown, not obeyed."""
    text = WING_TEXT.replace('name = "Test box wing"', 'name = "[/]\\u001b[2J [bold]x"')
    assert text != WING_TEXT
    wing_file.write_text(text)
    app = WingEditor(WingDoc.load(wing_file))
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        label = str(app.query_one("#tree").root.label)
        assert label == "[/]\\x1b[2J [bold]x"
