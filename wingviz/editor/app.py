"""The terminal editing session of ``wingviz edit WING`` (Textual).

A tree of segments and elements; for the selected element the top and bottom cover ply
tables, webs and stringers; live section properties of the element and, re-solved in a
background thread, the wing's natural frequencies, divergence and flutter speeds, each with
its change from the saved file. Every edit goes through :class:`wingviz.wingdoc.WingDoc`
(validated by the solver's own parser, undoable, saved atomically with a ``.bak``).
The keys are listed in :data:`KEYS` (the help panel, ``?``) and in ``docs/editing.md``.
"""
from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from rich.table import Table
from rich.text import Text
from textual import work
from textual.app import App, ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical, VerticalScroll
from textual.screen import ModalScreen
from textual.widgets import DataTable, Footer, Header, Input, Label, Static, Tree

from wingviz.display import (
    SECTION_FIGURES,
    Summary,
    change,
    critical_speed_text,
    section_figures,
    solve_for_display,
)
from wingviz.editor import document as wd
from wingviz.editor.messages import ui_message
from wingviz.text import InputError, format_int_list, parse_int_list, plain, rich_text

SCOPES = ("element", "segment", "wing")
WIDE = 120
"""From this many columns the results pane stands beside the tables; below, a summary strip."""
COLUMNS = (("ply", "Ply"), ("material", "Material"), ("angle", "Angle [°]"),
           ("thickness", "t [mm]"), ("damage", "Damage"))
FREQUENCIES_SHOWN = 6
SUMMARY_FREQUENCIES = 2
"""Natural frequencies in the results strip of a narrow screen."""
WORST_SHOWN = 5
"""Ply sites listed by ``w`` (the worst of the damage-tolerance map)."""

# (binding keys, key as shown, action, description); the help panel and the footer read it.
KEYS: tuple[tuple[str, str, str, str], ...] = (
    ("question_mark,f1", "?", "help", "show / hide this help"),
    ("tab", "tab", "", "next pane (tree, top cover, bottom cover); enter on an element opens its plies"),
    ("up,down,left,right", "arrows", "", "move in the tree or the ply table"),
    ("enter,e", "enter / e", "edit_cell", "edit the value under the cursor (material, angle, "
     "thickness in mm, damage fraction)"),
    ("a", "a", "add_ply", "add a ply after the selected one (a copy of it)"),
    ("i", "i", "insert_ply", "insert a ply before the selected one (a copy of it)"),
    ("x,delete", "x / del", "remove_ply", "remove the selected ply"),
    ("left_square_bracket", "[", "move_ply(-1)", "move the selected ply outwards (up)"),
    ("right_square_bracket", "]", "move_ply(1)", "move the selected ply inwards (down)"),
    ("d", "d", "damage_ply", "mark damage of the selected ply (fraction of stiffness lost)"),
    ("D", "D", "damage_range", "mark damage of a range of plies, e.g. 1-3 0.9"),
    ("c", "c", "clear_ply", "clear the damage of the selected ply"),
    ("C", "C", "clear_range", "clear the damage of a range of plies, e.g. 1-3"),
    ("r", "r", "rotate", "rotate every ply of both covers by an angle (orientation parameter)"),
    ("g", "g", "scope", "apply edits to: the element -> its segment -> the whole wing (for one "
     "edit: the scope then returns to the element)"),
    ("v", "v", "toggle_results", f"below {WIDE} columns: the full results instead of the "
     "tables, and back"),
    ("w", "w", "worst_sites", f"the {WORST_SHOWN} worst ply sites of the current layup (the "
     "damage-tolerance map: each ply of both covers lost in turn, in the background)"),
    ("u", "u", "undo", "undo"),
    ("U,ctrl+r", "U / ctrl+r", "redo", "redo"),
    ("s", "s", "save", "save (atomic; the previous version goes to WING.bak)"),
    ("q,ctrl+q", "q", "quit", "quit (asks first if there are unsaved changes)"),
    ("escape", "esc", "cancel", "cancel the value being typed"),
)


FOOTER = {"help": "help", "edit_cell": "edit", "damage_ply": "damage", "rotate": "rotate",
          "scope": "scope", "undo": "undo", "save": "save", "quit": "quit"}
"""Actions shown in the footer, with their short labels."""


# --------------------------------------------------------------------------- screens


def skin_label(skin: str) -> str:
    """"Top cover", "Bottom cover" or "Web N (plies from its forward face, angles towards +z)"."""
    if skin.startswith("web"):
        return f"Web {skin[3:]} (plies from its forward face; angle from x towards the top)"
    return f"{skin.capitalize()} cover"

class HelpScreen(ModalScreen[None]):
    """The list of keys."""

    BINDINGS = [Binding("escape,question_mark,f1,q", "dismiss", "close")]

    def compose(self) -> ComposeResult:
        table = Table(title="wingviz edit: keys", show_header=False, box=None, padding=(0, 2))
        for _, shown, _, text in KEYS:
            table.add_row(Text(shown, style="bold cyan"), text)
        with Vertical(id="help"):
            yield Static(table)
            yield Static("Edits apply to the scope shown at the top (g changes it). A layup "
                        "edit of one element of a longer segment splits the segment; a shared "
                        "laminate is copied inline unless every user is edited. "
                        "esc closes this panel.")


class ChoiceScreen(ModalScreen[str]):
    """A question answered with one key; dismisses with the key's name ("" for esc)."""

    def __init__(self, question: str, choices: dict[str, str]) -> None:
        super().__init__()
        self.question = question
        self.choices = choices

    def compose(self) -> ComposeResult:
        keys = Text()
        for key, text in [*self.choices.items(), ("esc", "cancel")]:
            keys.append(key, style="bold").append(f" {text}   ")
        with Vertical(id="choice"):
            yield Label(Text(plain(self.question)))
            yield Label(keys)

    def on_key(self, event) -> None:
        if event.key in self.choices:
            event.stop()
            self.dismiss(event.key)
        elif event.key == "escape":
            event.stop()
            self.dismiss("")


def _speed(v: float | None) -> str:
    return "none" if v is None else f"{v:.1f}"


class WorstSitesScreen(ModalScreen[None]):
    """The worst sites of the damage-tolerance map of the current layup."""

    BINDINGS = [Binding("escape,w,q", "dismiss", "close")]

    def __init__(self, tolerance) -> None:
        super().__init__()
        self.tolerance = tolerance

    def worst_table(self) -> Table:
        """The worst sites: ply site, V_d, V_f [m/s], which is critical, the loss [%]."""
        m = self.tolerance
        table = Table(title=f"The {WORST_SHOWN} worst ply sites (each lost in turn, "
                            f"{m.fraction:.0%})", box=None, padding=(0, 1))
        for col in ("#", "ply site", "V_d m/s", "V_f m/s", "critical", "loss %"):
            table.add_column(col, justify="left" if col in ("ply site", "critical") else "right")

        for n, r in enumerate(m.worst(WORST_SHOWN), 1):
            table.add_row(str(n), str(r.site), _speed(r.point.divergence_speed_m_s),
                          _speed(r.point.flutter_speed_m_s), r.critical or "none",
                          f"{100 * r.loss:.3f}")
        return table

    def compose(self) -> ComposeResult:
        m = self.tolerance
        i = m.intact
        with Vertical(id="worst"):
            yield Static(self.worst_table())
            yield Static(f"intact: V_d {_speed(i.divergence_speed_m_s)} m/s, V_f "
                         f"{_speed(i.flutter_speed_m_s)} m/s; loss: of min(V_d, V_f), of "
                         f"{len(m.sites)} sites; wingviz tolerance gives the whole map. "
                         "esc closes this panel.")


# --------------------------------------------------------------------------- the app

@dataclass
class Prompt:
    """A value being typed: ``build(text)`` turns it into ``(edit function, args)`` or raises
    :class:`~wingviz.wingdoc.EditError`. ``current``: the text of the value now under the
    cursor, if the prompt edits one (submitting it unchanged then changes nothing)."""

    label: str
    initial: str
    build: Callable[[str], tuple[Callable, tuple]]
    current: str | None = None
    edited: bool = False

    def unchanged(self, text: str) -> bool:
        """True when the field still shows the current value, untouched: enter then changes
        nothing (not even at a wider scope, where it would copy the value to every element).
        A value typed again on purpose counts as typed."""
        return (self.current is not None and not self.edited and text == self.initial
                and self.current == self.initial)


class WingEditor(App):
    """``wingviz edit``: edit layups and damage of the wing file ``doc.path``."""

    TITLE = "wingviz edit"
    # Three panes from WIDE columns; below that the tree narrows, the results pane gives way
    # to a summary strip under the tables (v shows the full pane instead of the tables), and
    # the reason of a typed value goes under the field. Short screens lose the blank lines.
    HORIZONTAL_BREAKPOINTS = [(0, "-narrow"), (100, "-medium"), (WIDE, "-wide")]
    VERTICAL_BREAKPOINTS = [(0, "-short"), (30, "-tall")]
    CSS = """
    #tree { width: 34; border: round $primary; }
    .-medium #tree { width: 28; }
    .-narrow #tree { width: 22; }
    #detail { width: 1fr; }
    #results { width: 44; border: round $primary; padding: 0 1; }
    .-narrow #results, .-medium #results { display: none; width: 1fr; }
    .-narrow.full-results #results, .-medium.full-results #results { display: block; }
    .-narrow.full-results #detail, .-medium.full-results #detail { display: none; }
    #summary { display: none; height: auto; max-height: 6; padding: 0 1;
               border-top: solid $primary; }
    .-narrow #summary, .-medium #summary { display: block; }
    .cover-title { margin: 1 0 0 1; text-style: bold; }
    .-short .cover-title { margin: 0 0 0 1; }
    DataTable { height: auto; max-height: 16; margin: 0 1; }
    #structure { margin: 1 1 0 1; }
    #heading { margin: 0 1; }
    #editbar { height: 3; display: none; }
    #editbar.open { display: block; }
    .-narrow #editbar, .-medium #editbar { layout: grid; grid-size: 2; grid-columns: auto 1fr;
                                           grid-rows: 3 1; height: 4; }
    .-narrow #reason, .-medium #reason { column-span: 2; padding: 0 1; }
    #prompt { width: auto; padding: 1 1 0 1; }
    #value { width: 24; }
    #reason { width: 1fr; padding: 1 1 0 1; }
    #reason.bad { color: $error; }
    #reason.good { color: $success; }
    #status { height: 2; padding: 0 1; color: $text-muted; }
    .-short #status { height: 1; }
    #status.bad { color: $error; }
    HelpScreen, ChoiceScreen, WorstSitesScreen { align: center middle; }
    #worst { width: 90; height: auto; border: thick $primary; background: $surface; padding: 1 2; }
    #help { width: 90; height: auto; border: thick $primary; background: $surface; padding: 1 2; }
    #choice { width: 70; height: auto; border: thick $warning; background: $surface; padding: 1 2; }
    """
    BINDINGS = [Binding(keys, action, FOOTER.get(action, text), show=action in FOOTER)
                for keys, _, action, text in KEYS if action]

    def __init__(self, doc: wd.WingDoc) -> None:
        super().__init__()
        self.doc = doc
        self.element = 1
        self.scope = "element"
        self.skin = "top"
        self.prompt: Prompt | None = None
        self.results: dict[str, Summary] = {}
        self.failures: dict[str, str] = {}         # text -> why the solver failed on it
        self.solving = False
        self.tolerance: dict[str, object] = {}     # text -> its tolerance map, or why none
        self.mapping: str | None = None            # the text whose map is being computed
        self._wanted: list[str] = []
        self._lock = threading.Lock()
        self._saved_sections = section_figures(doc.wing)
        self._sections, self._sections_for = self._saved_sections, doc.text

    # ----------------------------------------------------------------- layout
    def compose(self) -> ComposeResult:
        yield Header()
        with Horizontal():
            tree: Tree = Tree("wing", id="tree")
            tree.auto_expand = False              # enter opens the plies; space folds
            yield tree
            with Vertical(id="detail"):
                with VerticalScroll(id="plies", can_focus=False):
                    yield Static(id="heading")
                    for skin in wd.SKINS:   # the covers, then the webs (shown when present)
                        yield Label(skin_label(skin), id=f"{skin}-title", classes="cover-title")
                        yield DataTable(id=skin, cursor_type="cell", zebra_stripes=True)
                    yield Static(id="structure")
                yield Static(id="summary")
            yield Static(id="results")
        with Horizontal(id="editbar"):
            yield Label(id="prompt")
            yield Input(id="value")
            yield Label(id="reason")
        yield Static(id="status")
        yield Footer()

    def on_mount(self) -> None:
        for skin in wd.SKINS:
            table = self.query_one(f"#{skin}", DataTable)
            for key, label in COLUMNS:
                table.add_column(Text(label), key=key)
        self.rebuild_tree()
        self.refresh_all()
        self.query_one("#tree", Tree).focus()       # left to right: pick an element first
        self.request_solve()

    # ----------------------------------------------------------------- helpers
    @property
    def document(self):
        """The current tomlkit document, to read (edits go through :meth:`commit`)."""
        return self.doc.view

    def segment_index(self) -> int:
        return wd.element_map(self.document)[self.element - 1][0]

    def scope_elements(self) -> list[int]:
        d = self.document
        if self.scope == "element":
            return [self.element]
        if self.scope == "segment":
            return wd.segment_elements(d, self.segment_index())
        return wd.all_elements(d)

    def scope_text(self) -> str:
        if self.scope == "element":
            return f"element {self.element}"
        if self.scope == "segment":
            els = wd.segment_elements(self.document, self.segment_index())
            return f"segment {self.segment_index() + 1} (elements {format_int_list(els)})"
        return "the whole wing"

    def table(self, skin: str | None = None) -> DataTable:
        return self.query_one(f"#{skin or self.skin}", DataTable)

    def selected_ply(self) -> int:
        """The 1-based ply under the cursor of the current cover; EditError when none."""
        table = self.table()
        if not table.display or table.row_count == 0:
            raise wd.EditError(f"element {self.element} has no {self.skin} laminate")
        return table.cursor_row + 1

    def status(self, text: str, bad: bool = False) -> None:
        widget = self.query_one("#status", Static)
        widget.update(Text(plain(text)))
        widget.set_class(bad, "bad")

    # ----------------------------------------------------------------- tree
    def rebuild_tree(self) -> None:
        tree = self.query_one("#tree", Tree)
        tree.clear()
        d = self.document
        tree.root.set_label(rich_text(d.get("name", "wing")))
        tree.root.expand()
        damaged = {e for e, _, _ in wd.damage_map(d)}
        selected = None
        for i, seg in enumerate(wd.segments(d)):
            els = wd.segment_elements(d, i)
            node = tree.root.add(Text(f"Seg. {i + 1} · {seg['section']['kind']}"),
                                 data=("segment", i), expand=True)
            for e in els:
                leaf = node.add_leaf(f"Element {e}" + (" ✱" if e in damaged else ""),
                                     data=("element", e))
                if e == self.element:
                    selected = leaf
        if selected is not None:
            tree.call_after_refresh(tree.move_cursor, selected)

    def on_tree_node_selected(self, event: Tree.NodeSelected) -> None:
        if event.node.data is not None:       # an element, or a segment: its first element
            self.focus_cover()

    def on_tree_node_highlighted(self, event: Tree.NodeHighlighted) -> None:
        data = event.node.data
        if data is None:
            return
        kind, value = data
        element = value if kind == "element" else wd.segment_elements(self.document, value)[0]
        if element != self.element:
            self.element = element
            self.refresh_all()

    # ----------------------------------------------------------------- display
    def refresh_all(self) -> None:
        self.sub_title = f"{plain(self.doc.path.name)}{' ● modified' if self.doc.dirty else ''}"
        self.refresh_tables()
        self.refresh_results()

    def refresh_tables(self) -> None:
        d = self.document
        seg = self.segment_index()
        kind = wd.section_kind(d, seg)
        els = wd.segment_elements(d, seg)
        dmg = wd.damage_map(d)
        heading = Text.assemble(
            (f"Element {self.element}", "bold"),
            f" of {len(wd.element_map(d))} · segment {seg + 1} ({kind}, elements "
            f"{format_int_list(els)})\n", ("Scope [g]: ", "bold"),
            (self.scope_text(), "bold reverse"))
        self.query_one("#heading", Static).update(heading)
        for skin in wd.SKINS:
            table, title = self.table(skin), self.query_one(f"#{skin}-title", Label)
            has = wd.cover_key(d, seg, skin) is not None
            table.display = title.display = has
            if not has:
                continue
            name = wd.laminate_name(d, seg, skin)
            label = "Laminate" if kind == "plate" else skin_label(skin)
            title.update(Text(label + (f" — laminate '{plain(name, cut=True)}'" if name else "")))
            row, col = table.cursor_coordinate
            table.clear()
            for n, ply in enumerate(wd.cover_plies(d, seg, skin), 1):
                f = dmg.get((self.element, skin, n), 0.0)
                table.add_row(str(n), rich_text(ply.get("material")), f"{ply.get('angle'):g}",
                              f"{float(ply['thickness']) * 1e3:.4g}",
                              Text(f"{f:g}", style="bold red") if f else "", key=str(n))
            table.move_cursor(row=min(row, table.row_count - 1), column=col)
        if self.skin not in wd.covers(d, seg):
            self.skin = "top"
        if isinstance(self.focused, DataTable) and not self.focused.display:
            self.focus_cover()
        self.query_one("#structure", Static).update(self.structure_text(seg))

    def structure_text(self, seg: int) -> Text:
        from solver.model import BeamSection, BoxSection

        sec = self.doc.wing.segments[seg].section
        if isinstance(sec, BeamSection):
            return Text(f"Beam section (no plies): EI {sec.EI:.4g} N·m², GJ {sec.GJ:.4g} N·m², "
                        f"K {sec.K:.4g} N·m², mass {sec.mass:.4g} kg/m")
        if not isinstance(sec, BoxSection):
            return Text("Plate section: no webs or stringers", style="dim")
        webs = "  ".join(f"{i}: {_web_name(w)} {w.total_thickness * 1e3:.3g} mm"
                         for i, w in enumerate(sec.webs, 1) if w is not None) or "none"
        strs = "  ".join(f"{i}: {plain(s.material.name, cut=True)} {s.area * 1e6:.3g} mm²"
                         for i, s in enumerate(sec.stringers, 1) if s is not None) or "none"
        text = Text.assemble(("Webs ", "bold"), webs, "\n", ("Stringers ", "bold"), strs)
        if sec.nonstructural_mass:
            text.append(f"\nNon-structural mass {sec.nonstructural_mass:.4g} kg/m")
        return text

    def refresh_results(self) -> None:
        e = self.element - 1
        now = self.current_sections[e]
        saved = self._saved_sections[e] if e < len(self._saved_sections) else [None] * 4
        lines = [Text(f"Element {self.element} section", style="bold")]
        for (label, unit), v, s in zip(SECTION_FIGURES, now, saved):
            lines.append(Text(f"  {label:<6}{v:11.4g} {unit}{change(v, s)}"))
        res = self.results.get(self.doc.text)
        base = self.results.get(self.doc.saved_text)
        failure = self.failures.get(self.doc.text)
        state = " (re-solving…)" if self.solving or (res is None and failure is None) else ""
        lines += [Text(""), Text("Wing" + state, style="bold")]
        if failure is not None:
            lines.append(Text(f"  solver error: {plain(failure)}", style="bold red"))
        if res is not None:
            for i, f in enumerate(res.frequencies_hz[:FREQUENCIES_SHOWN]):
                b = base.frequencies_hz[i] if base and i < len(base.frequencies_hz) else None
                lines.append(Text(f"  f{i + 1:<3}{f:9.3f} Hz{change(f, b)}"))
            lines.append(Text("  " + critical_speed_text("V_d", res.divergence_m_s,
                                              base.divergence_m_s if base else None,
                                              res.max_speed, res.speed_of_sound_m_s), style="bold"))
            lines.append(Text("  " + critical_speed_text("V_f", res.flutter_m_s,
                                              base.flutter_m_s if base else None,
                                              res.max_speed, res.speed_of_sound_m_s), style="bold"))
            margin = res.margin_text()
            if margin is not None:
                lines.append(Text(f"  {margin}", style="bold yellow" if res.near_neutral else ""))
            for note in res.notes:
                lines.append(Text(f"  {plain(note)}", style="dim"))
        lines.append(Text("changes: from the saved file", style="dim"))
        self.query_one("#results", Static).update(Text("\n").join(lines))
        self.query_one("#summary", Static).update(self.summary_text(now, saved, res, base, state))

    def summary_text(self, now, saved, res: Summary | None, base: Summary | None,
                     state: str) -> Text:
        """The results strip of a narrow screen: the element's section figures, then V_d,
        V_f and the first frequencies, each with its change from the saved file."""
        figures = "  ".join(f"{label} {_short(v)}{change(v, s)}"
                            for (label, _), v, s in zip(SECTION_FIGURES, now, saved))
        text = Text.assemble((f"El. {self.element} ", "bold"), figures, "\n",
                             (f"Wing{state} ", "bold"))
        failure = self.failures.get(self.doc.text)
        if failure is not None:
            text.append(f"solver error: {failure}", style="bold red")
        if res is None:
            return text
        vd, vf = (None, None) if base is None else (base.divergence_m_s, base.flutter_m_s)
        saved_hz = () if base is None else base.frequencies_hz
        text.append(critical_speed_text("V_d", res.divergence_m_s, vd, res.max_speed,
                                        res.speed_of_sound_m_s) + "  "
                    + critical_speed_text("V_f", res.flutter_m_s, vf, res.max_speed,
                                          res.speed_of_sound_m_s), style="bold")
        for i, f in enumerate(res.frequencies_hz[:SUMMARY_FREQUENCIES]):
            b = saved_hz[i] if i < len(saved_hz) else None
            text.append(f"  f{i + 1} {f:.4g} Hz{change(f, b)}")
        text.append("  (v: all results)", style="dim")
        return text

    # ----------------------------------------------------------------- solving
    @property
    def current_sections(self) -> np.ndarray:
        """(e, 4) EI_eq, GJ_eq, K_eq, B16 of the current text, computed once per text."""
        if self._sections_for != self.doc.text:
            self._sections = section_figures(self.doc.wing)
            self._sections_for = self.doc.text
        return self._sections

    def request_solve(self) -> None:
        """Queue the current (and, if unknown, the saved) text for the background solver."""
        with self._lock:
            self._wanted = [t for t in dict.fromkeys([self.doc.text, self.doc.saved_text])
                            if t not in self.results and t not in self.failures]
            if not self._wanted or self.solving:
                return
            self.solving = True
        self.solve_loop()

    @work(thread=True, group="solve")
    def solve_loop(self) -> None:
        """Solve queued texts one after another, newest first, until none is left."""
        from solver.io.wingfile import parse_wing

        while True:
            with self._lock:
                if not self._wanted:
                    self.solving = False
                    break
                text = self._wanted.pop(0)
            result: Summary | str
            try:
                result = Summary.of(solve_for_display(parse_wing(text, str(self.doc.path))))
            except Exception as exc:  # a solver failure is shown, never fatal
                result = f"{type(exc).__name__}: {exc}"
            self.call_from_thread(self.solved, text, result)
        self.call_from_thread(self.refresh_results)

    def solved(self, text: str, result: Summary | str) -> None:
        """Keep the figures of ``text`` (or why they failed), on the app's thread; they are
        shown only while ``text`` is the current or the saved text."""
        if isinstance(result, str):
            _remember(self.failures, text, result)
        else:
            _remember(self.results, text, result)
        self.refresh_results()

    # ----------------------------------------------------------------- editing
    def commit(self, edit: Callable, *args) -> bool:
        """Apply an edit through the document layer; show its changes or why it was refused."""
        segs_before = [int(s["elements"]) for s in wd.segments(self.document)]
        try:
            notes = self.doc.apply(edit, *args)
        except InputError as err:
            self.status(f"refused: {ui_message(err)}", bad=True)
            return False
        message = _shortened(notes) or "no change"
        if self.scope == "wing":          # a whole-wing edit is one edit, not a mode
            self.scope = "element"
            message += f" · scope back to element {self.element} (g: segment, wing)"
        self.after_change(message, segs_before)
        return True

    def after_change(self, message: str, segs_before: list[int]) -> None:
        if [int(s["elements"]) for s in wd.segments(self.document)] != segs_before:
            self.rebuild_tree()
        else:
            self.rebuild_tree_labels()
        self.refresh_all()
        self.status(message)
        self.request_solve()

    def rebuild_tree_labels(self) -> None:
        damaged = {e for e, _, _ in wd.damage_map(self.document)}
        for node in self.query_one("#tree", Tree).root.children:
            for leaf in node.children:
                assert leaf.data is not None
                e = leaf.data[1]
                leaf.set_label(f"Element {e}" + (" ✱" if e in damaged else ""))

    def open_prompt(self, prompt: Prompt) -> None:
        self.prompt = prompt
        self.query_one("#prompt", Label).update(Text(prompt.label))
        box = self.query_one("#value", Input)
        box.value = prompt.initial
        self.query_one("#editbar").add_class("open")
        box.focus()
        self.check_prompt(prompt.initial)

    def close_prompt(self) -> None:
        self.prompt = None
        self.query_one("#editbar").remove_class("open")
        self.focus_cover()

    def focus_cover(self) -> None:
        """Focus the current cover's table, or the tree when the element has no laminate."""
        table = self.table()
        (table if table.display else self.query_one("#tree", Tree)).focus()

    def check_prompt(self, text: str) -> tuple[Callable, tuple] | None:
        """Validate the typed value against the whole wing; show why it is refused."""
        reason = self.query_one("#reason", Label)
        assert self.prompt is not None
        try:
            edit, args = self.prompt.build(text)
            notes = self.doc.check(edit, *args)
        except InputError as err:
            reason.update(Text(f"✗ {plain(ui_message(err))}"))
            reason.set_classes("bad")
            return None
        if self.prompt.unchanged(text):
            reason.update(Text("✓ unchanged: enter changes nothing"))
        else:
            reason.update(Text("✓ " + (plain(notes[-1]) if notes else "no change")))
        reason.set_classes("good")
        return edit, args

    def on_input_changed(self, event: Input.Changed) -> None:
        if self.prompt is not None:
            self.prompt.edited = self.prompt.edited or event.value != self.prompt.initial
            self.check_prompt(event.value)

    def on_input_submitted(self, event: Input.Submitted) -> None:
        if self.prompt is None:
            return
        if self.prompt.unchanged(event.value):
            self.close_prompt()
            self.status("unchanged: nothing done")
            return
        checked = self.check_prompt(event.value)
        if checked is None:
            return  # refused: the reason stays next to the field
        edit, args = checked
        self.close_prompt()
        self.commit(edit, *args)

    def on_data_table_cell_selected(self, event: DataTable.CellSelected) -> None:
        self.action_edit_cell()

    def on_descendant_focus(self, event) -> None:
        widget = event.widget
        if isinstance(widget, DataTable) and widget.id in wd.SKINS:
            self.skin = widget.id

    # ----------------------------------------------------------------- actions
    def guarded(self, fn: Callable[[], object]) -> None:
        if self.prompt is not None:
            return
        try:
            fn()
        except InputError as err:
            self.status(f"refused: {ui_message(err)}", bad=True)

    def action_edit_cell(self) -> None:
        def go() -> None:
            ply = self.selected_ply()
            column = COLUMNS[self.table().cursor_column][0]
            field = "angle" if column == "ply" else column
            if field == "damage":
                self.action_damage_ply()
                return
            skin, elements, d = self.skin, self.scope_elements(), self.document
            current = wd.cover_plies(d, self.segment_index(), skin)[ply - 1][field]
            initial = f"{float(current) * 1e3:.6g}" if field == "thickness" else f"{current}"
            hint = {"angle": "[deg]", "thickness": "[mm]",
                    "material": "(" + ", ".join(d.get("materials", {})) + ")"}[field]

            def build(text: str):
                value: object = text.strip()
                if field == "thickness":
                    value = wd.parse_field("thickness", text) / 1e3
                return wd.set_ply, (elements, skin, ply, field, value)

            self.open_prompt(Prompt(f"{field} {hint} of {skin} ply {ply}, {self.scope_text()}:",
                                    initial, build, current=initial))
        self.guarded(go)

    def action_add_ply(self, before: bool = False) -> None:
        def go() -> None:
            ply = self.selected_ply()
            position = ply if before else ply + 1
            d = self.document
            source = dict(wd.cover_plies(d, self.segment_index(), self.skin)[ply - 1])
            if self.commit(wd.insert_ply, self.scope_elements(), self.skin, position, source):
                self.table().move_cursor(row=position - 1)
        self.guarded(go)

    def action_insert_ply(self) -> None:
        self.action_add_ply(before=True)

    def action_remove_ply(self) -> None:
        self.guarded(lambda: self.commit(wd.remove_ply, self.scope_elements(), self.skin,
                                         self.selected_ply()))

    def action_move_ply(self, delta: int) -> None:
        def go() -> None:
            ply = self.selected_ply()
            if self.commit(wd.move_ply, self.scope_elements(), self.skin, ply, delta):
                self.table().move_cursor(row=ply - 1 + delta)
        self.guarded(go)

    def action_damage_ply(self) -> None:
        def go() -> None:
            ply, skin, elements = self.selected_ply(), self.skin, self.scope_elements()
            current = wd.damage_map(self.document).get((self.element, skin, ply), 0.0)

            def build(text: str):
                return wd.set_damage, (elements, skin, [ply], _fraction(text))

            self.open_prompt(Prompt(f"damage fraction (0-1, 0 clears) of {skin} ply {ply}, "
                                    f"{self.scope_text()}:", f"{current or 1.0:g}", build,
                                    current=f"{current:g}"))
        self.guarded(go)

    def action_damage_range(self) -> None:
        def go() -> None:
            skin, elements = self.skin, self.scope_elements()
            self.selected_ply()

            def build(text: str):
                parts = text.split()
                if len(parts) != 2:
                    raise wd.EditError("type the plies and the fraction, e.g. 1-3 0.9")
                return wd.set_damage, (elements, skin, parse_int_list(parts[0]),
                                       _fraction(parts[1]))

            self.open_prompt(Prompt(f"{skin} plies and damage fraction, {self.scope_text()}:",
                                    f"1-{self.table().row_count} 1.0", build))
        self.guarded(go)

    def action_clear_ply(self) -> None:
        self.guarded(lambda: self.commit(wd.clear_damage, self.scope_elements(), self.skin,
                                         [self.selected_ply()]))

    def action_clear_range(self) -> None:
        def go() -> None:
            skin, elements = self.skin, self.scope_elements()
            self.selected_ply()
            self.open_prompt(Prompt(f"clear damage of {skin} plies, {self.scope_text()}:",
                                    f"1-{self.table().row_count}",
                                    lambda text: (wd.clear_damage,
                                                  (elements, skin, parse_int_list(text)))))
        self.guarded(go)

    def action_rotate(self) -> None:
        def go() -> None:
            elements = self.scope_elements()
            self.open_prompt(Prompt(f"rotate every ply of both covers by [deg], "
                                    f"{self.scope_text()}:", "15",
                                    lambda text: (wd.rotate, (elements, text))))
        self.guarded(go)

    def action_scope(self) -> None:
        if self.prompt is None:
            self.scope = SCOPES[(SCOPES.index(self.scope) + 1) % len(SCOPES)]
            self.refresh_tables()
            self.status(f"edits now apply to {self.scope_text()}")

    def action_toggle_results(self) -> None:
        if self.prompt is not None:
            return
        if self.size.width >= WIDE:
            self.status(f"the results pane is already shown ({WIDE} columns or more)")
            return
        showing = not self.screen.has_class("full-results")
        if showing:                  # the tables hide: the tree still picks the element
            self.query_one("#tree", Tree).focus()
        self.screen.set_class(showing, "full-results")
        self.status("all results; the tree picks the element (v: back to the plies)" if showing
                    else "the plies")
        if not showing:
            self.focus_cover()

    def action_worst_sites(self) -> None:
        """Show the worst sites of the current layup's tolerance map, computing it first (in
        a worker thread, like the solves) when it is not known."""
        if self.prompt is not None:
            return
        text = self.doc.text
        known = self.tolerance.get(text)
        if isinstance(known, str):
            self.status(f"no tolerance map: {known}", bad=True)
        elif known is not None:
            self.push_screen(WorstSitesScreen(known))
        elif self.mapping is not None:
            self.status("the damage-tolerance map is being computed…")
        else:
            self.mapping = text
            self.status("computing the damage-tolerance map: every ply of both covers lost in "
                        "turn… (w shows it when ready)")
            self.tolerance_job(text)

    @work(thread=True, group="tolerance")
    def tolerance_job(self, text: str) -> None:
        """The tolerance map of ``text`` (this process, site after site)."""
        from solver.io.wingfile import parse_wing
        from solver.studies.tolerance import tolerance_map

        result: object
        try:
            result = tolerance_map(parse_wing(text, str(self.doc.path)))
        except Exception as exc:  # a solver failure is shown, never fatal
            result = f"{type(exc).__name__}: {exc}"
        self.call_from_thread(self.mapped, text, result)

    def mapped(self, text: str, result) -> None:
        """Keep the map of ``text`` (on the app's thread); show it if the layup is unchanged."""
        self.mapping = None
        _remember(self.tolerance, text, result)
        if text != self.doc.text:
            self.status("the layup changed while its tolerance map was computed: w maps the "
                        "current one")
        elif isinstance(result, str):
            self.status(f"no tolerance map: {result}", bad=True)
        else:
            self.status("damage-tolerance map ready")
            self.push_screen(WorstSitesScreen(result))

    def action_undo(self) -> None:
        self._step(self.doc.undo, self.doc.undo_changes, "undone", "nothing to undo")

    def action_redo(self) -> None:
        self._step(self.doc.redo, self.doc.redo_changes, "redone", "nothing to redo")

    def _step(self, step: Callable[[], bool], changes: list[str], done: str, none: str) -> None:
        """Undo or redo one edit and say which (its change lines)."""
        if self.prompt is not None:
            return
        segs_before = [int(s["elements"]) for s in wd.segments(self.document)]
        if step():
            self.element = min(self.element, len(wd.element_map(self.document)))
            self.after_change(f"{done}: {_shortened(changes) or 'an edit'}", segs_before)
        else:
            self.status(none)

    def action_save(self) -> None:
        if self.prompt is not None:
            return
        if not self.doc.dirty:
            self.status("nothing to save")
            return
        self.save_asking()

    def save_asking(self, then: Callable[[], None] | None = None) -> None:
        """Save, asking first if the file changed on disk; call ``then`` once it is saved."""
        def go() -> None:
            if self.save(then=then) and then is not None:
                then()

        if self.doc.disk_changed():
            self.push_screen(ChoiceScreen(f"{self.doc.path.name} changed on disk since it was "
                                          "opened. Overwrite it?", {"y": "overwrite"}),
                             lambda key: go() if key == "y" else None)
        else:
            go()

    def save(self, force: bool = False, then: Callable[[], None] | None = None) -> bool:
        """Save; a read-only file (or one whose owner would change) is replaced only when the
        user says so (then ``then`` runs once it is saved)."""
        from wingviz.editor.safe_save import SaveRefused, backup_path

        try:
            written = self.doc.save(force=force)
        except SaveRefused as err:
            self.status(f"not saved: {err.strerror}", bad=True)
            def answer(key: str | None) -> None:
                if key == "y" and self.save(force=True) and then is not None:
                    then()
            self.push_screen(ChoiceScreen(f"{self.doc.path.name}: {err.strerror}. Replace it "
                                          "anyway?", {"y": "replace it"}), answer)
            return False
        except OSError as err:
            self.status(f"not saved: {err.strerror or err}", bad=True)
            return False
        self._saved_sections = self.current_sections
        self.refresh_all()
        self.status(f"saved {written} (previous version: {backup_path(written)})")
        self.request_solve()
        return True

    async def action_quit(self) -> None:
        if self.prompt is not None:
            self.close_prompt()
        if not self.doc.dirty:
            self.exit()
            return

        def answer(key: str | None) -> None:
            if key == "d":
                self.exit()
            elif key == "s":
                self.save_asking(then=self.exit)

        self.push_screen(ChoiceScreen(f"{self.doc.path.name} has unsaved changes.",
                                      {"s": "save and quit", "d": "discard and quit"}), answer)

    def action_help(self) -> None:
        self.push_screen(HelpScreen())

    def action_cancel(self) -> None:
        if self.prompt is not None:
            self.close_prompt()
            self.status("cancelled")


def _web_name(web) -> str:
    """A web's material, or its ply count when it is a laminate."""
    return plain(web.material.name, cut=True) if web.material else f"{len(web.laminate)} plies"
def _shortened(notes: list[str]) -> str:
    """Change lines for the status line: at most three, the rest counted."""
    shown = notes if len(notes) <= 3 else notes[:2] + [f"… and {len(notes) - 2} more changes"]
    return "; ".join(shown)


def _short(value: float) -> str:
    """``value`` in 4 significant digits with a short exponent (``4.838e6``)."""
    return f"{value:.4g}".replace("e+0", "e").replace("e+", "e").replace("e-0", "e-")


def _remember(store: dict, text: str, value) -> None:
    """Keep ``value`` for ``text`` in ``store``, at most 64 texts (the oldest goes first)."""
    if len(store) > 64:
        store.pop(next(iter(store)))
    store[text] = value


def _fraction(text: str) -> float:
    """The typed damage fraction as a number (:func:`wingviz.wingdoc.set_damage` checks 0-1)."""
    try:
        return float(text)
    except ValueError:
        raise wd.EditError(f"'{text}' is not a number (a fraction 0-1)") from None


def run_editor(path: str | Path) -> None:
    """Open ``path`` in the editing session; an invalid file raises ``WingFileError`` first."""
    WingEditor(wd.WingDoc.load(path)).run()
