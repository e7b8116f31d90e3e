"""The browser viewer: one :class:`WingViewer` owns a viser server showing a solved wing.

Scene names: ``/wing/box/top/*``, ``/wing/box/bottom/*``, ``/wing/webs/*``,
``/wing/stringers/*``, ``/wing/plate/*``, ``/wing/beam/*`` (coloured by a quantity, each
element of a part is its own piece: ``.../N-eK``), ``/wing/selection``; ``/modes/undeformed``
is the undeformed outline, shown while the wing moves; ``/aids/*`` the orientation aids
(:mod:`wingviz.viewer.overlays`). Every GUI
control lives on the server, so all open browsers share one state. The wing file is
watched; a change is re-solved in the background and pushed to every browser, and an
invalid file keeps the last good model and shows the error.
"""
from __future__ import annotations

import contextlib
import io
import math
import sys
import threading
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import viser

from solver import Wing, WingFileError
from wingviz.plots import PLOT_PX, flutter_plot, plot_speed_limit
from wingviz.text import plain
from wingviz.viewer import colouring
from wingviz.viewer.camera import FOV, VIEWS, box_corners, camera_pose, scene_bounds
from wingviz.viewer.flutter_view import large_plot_html
from wingviz.viewer.geometry import COLORS, deformed_vertices, moved, outline_lines
from wingviz.viewer.origin import OriginPolicy, guarding
from wingviz.viewer.overlays import AidHandles
from wingviz.viewer.panels import (
    divergence_summary,
    error_markdown,
    flutter_summary,
    layup_markdown,
    mode_label,
    model_summary,
    tracked_table,
)
from wingviz.viewer.pressure import PressureLayer
from wingviz.viewer.scene import ROTATION_PER_AMPLITUDE, Motion, Solved, motion_of, solve
from wingviz.viewer.watch import PathWatcher

__all__ = ["WingViewer", "CUTAWAY", "GUI_PANEL"]

GUI_PANEL = 0.25
"""The share of a browser window's width that viser's control panel covers (right side)."""

CUTAWAY = ("off", "hide top cover", "translucent top cover")
"""Cut-away choices: the top covers shown, hidden, or drawn translucent."""

DEFAULT_AMPLITUDE = 0.1
"""The amplitude a motion starts at (see :meth:`WingViewer.set_amplitude`)."""

_FRAME_DT = 1.0 / 30.0
_TRANSLUCENT = 0.25
_NO_MODES = "(no modes)"


# ----------------------------------------------------------------------------- the viewer

class WingViewer:
    """A viser server showing the wing file at ``path``, re-solved when the file changes.

    ``host`` 127.0.0.1 unless told otherwise; ``port`` 0 picks a free one. Only loopback
    hosts and origins, and ``allow_origins`` (``scheme://host:port``), may connect
    (:mod:`wingviz.viewer.origin`). ``watch``: poll the file every ``poll_interval`` s.
    ``log``: where status lines go (default stderr). ``aero``: an aerodynamic model to use
    instead of the file's ``[aero] model``.
    Raises WingFileError (or the solver's error) if the file cannot be solved at start.
    """

    def __init__(self, path: str | Path, *, host: str = "127.0.0.1", port: int = 8080,
                 watch: bool = True, poll_interval: float = 0.25,
                 log: Callable[[str], None] | None = None, allow_origins: Sequence[str] = (),
                 aero: str | None = None):
        self.path = Path(path)
        self._aero_model = aero          # replaces the file's [aero] model when given
        self._log = log or (lambda msg: print(msg, file=sys.stderr, flush=True))
        solved = solve(self.path, aero)
        self._lock = threading.RLock()
        self._wake = threading.Event()
        self._stopped = threading.Event()
        self.solved: Solved = solved
        self.error: str | None = None
        self.generation = 0            # bumped on every scene (re)build
        self.frames = 0                # vertex updates pushed while a motion shows
        self._motion: Motion | None = None
        self._handles: dict[str, viser.MeshHandle] = {}
        self._pieces: list[colouring.Piece] = []
        self._tolerance: tuple[Wing, object] | None = None    # (the wing, its map)
        self._tolerance_job: threading.Thread | None = None
        self._aids: AidHandles | None = None
        self._selection: tuple | None = None   # (Lines, handle, (motion, its displacement))
        self._phase = 0.0
        self._dirty = False
        self._filling = False
        # rebased by _install to the file as solve() read it, started once the scene is up
        self._watcher = (PathWatcher(self.path, self._on_file_change, interval=poll_interval)
                         if watch else None)
        policy = OriginPolicy(allow_origins, host, self._log)
        with contextlib.redirect_stdout(io.StringIO()), guarding(policy):  # viser's banner: ours
            self.server = viser.ViserServer(host=host, port=port, verbose=False)
        self.port_note = busy_port_note(port, self.server.get_port())
        if self.port_note:
            self._log(f"wingviz: {self.port_note}")
        try:
            self._add_lights()
            self._build_gui()
            self._install(solved)
        except BaseException:
            self._stop_server()
            raise
        self.server.on_client_connect(lambda client: self.set_view(client, "iso"))
        self._animator = threading.Thread(target=self._animate, name="wingviz-animate",
                                          daemon=True)
        self._animator.start()
        if self._watcher is not None:
            self._watcher.start()

    # ------------------------------------------------------------------ public controls

    @property
    def url(self) -> str:
        host = self.server.get_host()
        shown = "localhost" if host in ("0.0.0.0", "::") else host
        return f"http://{shown}:{self.server.get_port()}"

    def stop(self) -> None:
        """Stop the watcher, the animation and the server."""
        self._stopped.set()
        self._wake.set()
        if self._watcher is not None:
            self._watcher.stop()
        self._animator.join(timeout=2.0)
        self._stop_server()

    def _stop_server(self) -> None:
        with contextlib.redirect_stdout(io.StringIO()):
            self.server.stop()

    @property
    def motion(self) -> Motion | None:
        """The motion shown (None: the undeformed wing)."""
        return self._motion

    @property
    def showing(self) -> str:
        """What the scene shows: a motion's label, or "undeformed"."""
        m = self._motion
        return m.label if m is not None else "undeformed"

    def show_undeformed(self) -> None:
        self._show(None)

    def show_mode(self, number: int) -> None:
        """Show natural mode ``number`` (1-based); ValueError if there is none."""
        m = self._show(("mode", number - 1))
        assert m is not None
        self._mode.value = m.label          # the dropdown follows (its callback: a no-op)

    def set_colour_by(self, quantity: str) -> None:
        """Colour the wing by ``quantity`` (one of :func:`colour_choices`)."""
        if quantity not in self.colour_choices():
            raise ValueError(f"cannot colour {self.solved.wing.name} by {quantity!r}; choose "
                             f"one of {', '.join(self.colour_choices())}")
        self._colour_by.value = quantity

    def set_tolerance(self, tolerance) -> None:
        """Use ``tolerance`` (:class:`~solver.studies.tolerance.ToleranceMap`, of the wing now
        shown) for the ``tolerance`` colouring instead of computing it."""
        with self._lock:
            self._tolerance = (self.solved.wing, tolerance)
        self._recolour()

    @property
    def tolerance(self):
        """The damage-tolerance map of the wing shown (None: not computed for it yet)."""
        t = self._tolerance
        return t[1] if t is not None and t[0] is self.solved.wing else None

    def _compute_tolerance(self) -> None:
        """Compute the map of the wing shown in the background (this process, one site after
        another), then recolour; a wing changed meanwhile starts it again."""
        if self._tolerance_job is not None and self._tolerance_job.is_alive():
            return
        wing = self.solved.wing

        def job() -> None:
            from solver.studies.tolerance import ply_sites, tolerance_map

            try:
                count = len(ply_sites(wing))
                self._log(f"wingviz: computing the damage-tolerance map ({count} ply sites)")
                m = tolerance_map(wing)
            except ValueError as err:
                self._notify("Cannot colour by tolerance", str(err))
                return
            with self._lock:
                self._tolerance = (wing, m)
            self._log("wingviz: damage-tolerance map ready")
            if not self._stopped.is_set():
                self._recolour()

        self._tolerance_job = threading.Thread(target=job, name="wingviz-tolerance", daemon=True)
        self._tolerance_job.start()

    def colour_choices(self) -> tuple[str, ...]:
        """What this wing can be coloured by (:data:`colouring.COLOUR_BY` that apply)."""
        return colouring.choices(self.solved.wing)

    @property
    def colour_scale(self) -> colouring.Scale | None:
        """The colour scale now shown (None: coloured by laminate)."""
        return self._scale

    def set_aids(self, visible: bool) -> None:
        """Show or hide the orientation aids (triad, root, leading edge, flow, scale bar)."""
        self._aids_box.value = bool(visible)

    def set_selection_visible(self, visible: bool) -> None:
        """Show or hide the outline of the selected element."""
        self._selection_box.value = bool(visible)

    def set_large_plots(self, visible: bool) -> None:
        """Show or hide the large V-g / V-f figure over the 3-D view."""
        self._large_box.value = bool(visible)

    def show_flutter(self) -> None:
        """Animate the complex flutter mode (ValueError if the wing has none)."""
        self._show(("flutter",))

    def show_divergence(self) -> None:
        """Show the divergence mode shape (ValueError if the wing has none)."""
        self._show(("divergence",))

    def set_phase(self, degrees: float) -> None:
        """Pause and show the motion at ``degrees`` of its cycle."""
        self._play.value = False
        self._phase_slider.value = float(degrees) % 360.0
        with self._lock:
            self._phase = math.radians(self._phase_slider.value)
            self._dirty = True
        self._wake.set()

    def set_playing(self, playing: bool) -> None:
        self._play.value = bool(playing)

    def set_amplitude(self, amplitude: float) -> None:
        """Scale of the motion: largest displacement ``amplitude`` x span, or largest
        rotation ``amplitude`` x ROTATION_PER_AMPLITUDE [rad], whichever is reached first."""
        self._amplitude.value = float(amplitude)

    def show_aero(self, what: str) -> None:
        """Show the doublet-lattice boxes or their pressure (one of
        :data:`~wingviz.viewer.pressure.AERO`); ValueError if there is none to show."""
        self._aero.show(what)
        self._mark_dirty()

    def aero_legend(self) -> list:
        """Legend entries of the doublet-lattice boxes or pressure shown (none if hidden)."""
        return self._aero.entries(self._phase)

    def set_cutaway(self, mode: str) -> None:
        if mode not in CUTAWAY:
            raise ValueError(f"unknown cut-away {mode!r}; choose one of {', '.join(CUTAWAY)}")
        if mode != CUTAWAY[0] and not self.has_top_cover:
            raise ValueError(f"{self.solved.wing.name} has no top cover to cut away (its "
                             "sections are beams or plates)")
        self._cutaway.value = mode

    @property
    def has_top_cover(self) -> bool:
        """True when the wing has a box top cover (what the cut-away hides)."""
        return any(p.component == "top" for p in self.solved.parts)

    def set_track_speed(self, speed_m_s: float) -> None:
        """Show the tracked flutter branches at ``speed_m_s`` (Flutter folder)."""
        self._track_speed.value = float(speed_m_s)

    def select_element(self, number: int) -> None:
        """Select element ``number`` (1-based) for the Layup folder."""
        self._element.value = int(number)

    def set_view(self, client: viser.ClientHandle, view: str) -> None:
        """Move ``client``'s camera to a fixed view."""
        position, _, look_at = camera_pose(view, self._bounds(), aspect=client.camera.aspect,
                                           panel=GUI_PANEL)
        with client.atomic():
            client.camera.up_direction = (0.0, 0.0, 1.0)
            client.camera.fov = FOV
            client.camera.position = position
            client.camera.look_at = look_at

    def render(self, client: viser.ClientHandle, view: str, *, height: int, width: int,
               timeout: float = 20.0) -> np.ndarray:
        """An RGB (height, width, 3) uint8 render of the scene from a fixed ``view``."""
        self.flush()
        position, wxyz = self.camera(view, width=width, height=height)
        img = client.get_render(height, width, wxyz=wxyz, position=position, fov=FOV,
                                transport_format="png", timeout=timeout)
        rgb = img[..., :3].astype(float)
        alpha = img[..., 3:4].astype(float) / 255.0
        return (rgb * alpha + 255.0 * (1.0 - alpha)).round().astype(np.uint8)

    def camera(self, view: str, *, width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
        """Position (3,) and wxyz (4,) of the fixed ``view`` that :meth:`render` uses now
        (framing the undeformed and the shown wing, and the aids that show, tightly: by
        their points, not their bounding box); vertical field of view FOV."""
        position, wxyz, _ = camera_pose(view, self._frame_points(), aspect=width / height)
        return position, wxyz

    def _frame_points(self) -> np.ndarray:
        """The points (n, 3) a render frames: the undeformed and the currently shown wing,
        and the orientation aids when they show."""
        with self._lock:
            pts = [np.asarray(p.mesh.vertices) for p in self.solved.parts]
            pts += [np.asarray(h.vertices) for h in self._handles.values()]
            pts.append(self._aero.vertices().reshape(-1, 3))
            if self._aids is not None and self._aids_box.value:
                pts.append(self._aids.aids.corners())
            return np.concatenate(pts)

    def _bounds(self) -> np.ndarray:
        """Corners (8, 3) of the undeformed wing, with the orientation aids if they show."""
        corners = scene_bounds(self.solved.parts)
        if self._aids is not None and self._aids_box.value:
            corners = box_corners(np.concatenate([corners, self._aids.aids.corners()]))
        return corners

    def flush(self) -> None:
        """Push the current frame now (the animation thread would within 1/30 s)."""
        with self._lock:
            self._push_frame()
        self.server.flush()

    def reload(self) -> bool:
        """Re-solve the file now; True if the new model was installed."""
        try:
            solved = solve(self.path, self._aero_model)
        except Exception as err:  # the file is invalid, or the solver rejects it
            message = str(err) if isinstance(err, WingFileError) else f"{type(err).__name__}: {err}"
            self._report_error(message)
            return False
        if self._stopped.is_set():       # stopped while solving: the server is gone
            return False
        self._install(solved)
        self._log(f"wingviz: reloaded {self.path}")
        return True

    def _add_lights(self) -> None:
        """Even lighting from above and ahead, below saturation, so that every face keeps
        its hue (the colours are what the legend and the tests read). No HDRI: it washes
        the laminate colours out and costs seconds in software WebGL."""
        scene = self.server.scene
        scene.set_up_direction("+z")
        scene.configure_default_lights(enabled=False, cast_shadow=False)
        scene.configure_environment_map(hdri=None)
        scene.add_light_ambient("/lights/ambient", intensity=0.5)
        scene.add_light_hemisphere("/lights/sky", sky_color=(255, 255, 255),
                                   ground_color=(150, 150, 150), intensity=0.45)
        for i, (pos, power) in enumerate((((5.0, -8.0, 10.0), 0.85), ((-6.0, 3.0, 4.0), 0.35),
                                          ((4.0, 4.0, -6.0), 0.2))):
            scene.add_light_directional(f"/lights/sun{i}", position=pos, intensity=power)

    # ------------------------------------------------------------------ GUI

    def _build_gui(self) -> None:
        gui = self.server.gui
        gui.configure_theme(control_width="large", dark_mode=False, show_logo=False)
        with gui.add_folder("Model"):
            self._info = gui.add_markdown("")
            self._error_md = gui.add_markdown("", visible=False)
            self._colour_by = gui.add_dropdown(
                "Colour by", colouring.COLOUR_BY, initial_value="laminate",
                hint="the laminates as built, or a quantity per element on a colour scale")
            self._cutaway = gui.add_dropdown("Cut-away", CUTAWAY, initial_value="off")
            self._outline_box = gui.add_checkbox("Undeformed outline", True)
            self._selection_box = gui.add_checkbox("Selected element", True,
                                                   hint="outline the element of the Layup folder")
            self._aids_box = gui.add_checkbox(
                "Orientation aids", True,
                hint="axis triad, clamped root, leading edge, flow direction, scale bar")
            self._views = gui.add_button_group("View", [v.capitalize() for v in VIEWS])
        with gui.add_folder("Modes"):
            self._showing = gui.add_markdown("")
            self._mode = gui.add_dropdown("Mode", (_NO_MODES,))
            self._show_mode_btn = gui.add_button("Show mode")
            self._undeformed_btn = gui.add_button("Undeformed")
            self._amplitude = gui.add_slider(
                "Amplitude", min=0.0, max=0.3, step=0.005, initial_value=DEFAULT_AMPLITUDE,
                hint="largest deflection as a fraction of the span (rotations at most "
                     f"{ROTATION_PER_AMPLITUDE:g} rad per unit)")
            self._play = gui.add_checkbox("Play", True)
            self._speed = gui.add_slider("Speed", min=0.1, max=3.0, step=0.05,
                                         initial_value=0.5, hint="cycles per second")
            self._phase_slider = gui.add_slider("Phase [deg]", min=0.0, max=360.0, step=1.0,
                                                initial_value=0.0)
        with gui.add_folder("Flutter"):
            self._flutter_md = gui.add_markdown("")
            self._flutter_btn = gui.add_button("Animate flutter mode")
            self._large_box = gui.add_checkbox("Large V-g / V-f", False,
                                               hint="both plots, large, over the 3-D view")
            blank = np.full((PLOT_PX[1], PLOT_PX[0], 3), 255, np.uint8)
            self._vg = gui.add_image(blank, label="V-g", format="png")
            self._vf = gui.add_image(blank, label="V-f", format="png")
            self._track_speed = gui.add_slider("Speed [m/s]", min=0.0, max=1.0, step=1.0,
                                               initial_value=0.0)
            self._tracked_md = gui.add_markdown("")
        with gui.add_folder("Divergence"):
            self._divergence_md = gui.add_markdown("")
            self._divergence_btn = gui.add_button("Show divergence shape")
        with gui.add_folder("Layup"):
            self._element = gui.add_slider("Element", min=1, max=2, step=1, initial_value=1)
            self._layup_md = gui.add_markdown("")
        self._aero = PressureLayer(self.server)
        with gui.add_folder("Legend"):
            self._legend = gui.add_html("")
        self._large_html = gui.add_html("", visible=False)      # fixed over the 3-D view
        self._scale: colouring.Scale | None = None

        self._cutaway.on_update(lambda _: self._apply_visibility())
        self._outline_box.on_update(lambda _: self._apply_visibility())
        self._selection_box.on_update(lambda _: self._apply_visibility())
        self._aids_box.on_update(lambda _: self._apply_visibility())
        self._colour_by.on_update(lambda _: self._recolour(rebuild=True))
        self._large_box.on_update(lambda _: self._update_tracked())
        self._views.on_click(self._on_view_click)
        self._mode.on_update(self._on_mode_chosen)
        self._show_mode_btn.on_click(lambda _: self._show_selected_mode(play=True))
        self._undeformed_btn.on_click(lambda _: self.show_undeformed())
        self._amplitude.on_update(self._on_amplitude)
        self._play.on_update(lambda _: self._wake.set())     # start without a 0.5 s lag
        self._phase_slider.on_update(self._on_phase)
        self._flutter_btn.on_click(lambda _: self._guarded(self.show_flutter))
        self._divergence_btn.on_click(lambda _: self._guarded(self.show_divergence))
        self._track_speed.on_update(lambda _: self._update_tracked())
        self._element.on_update(lambda _: self._update_selection())
        self._aero.choice.on_update(lambda _: self._mark_dirty())

    def _on_view_click(self, event) -> None:
        if event.client is not None:
            self.set_view(event.client, event.target.value.lower())

    def _guarded(self, action: Callable[[], None]) -> None:
        try:
            action()
        except ValueError as err:
            self._notify("Nothing to show", str(err))

    def _on_amplitude(self, _event) -> None:
        self._update_showing()
        self._mark_dirty()

    def _on_phase(self, event) -> None:
        if event.client is not None:      # a user dragged it: pause there
            self._play.value = False
        with self._lock:
            self._phase = math.radians(self._phase_slider.value)
        self._mark_dirty()

    def _mark_dirty(self) -> None:
        with self._lock:
            self._dirty = True
        self._wake.set()

    def _notify(self, title: str, body: str) -> None:
        for client in self.server.get_clients().values():     # plain text in viser
            client.add_notification(title, plain(body), auto_close_seconds=10.0, color="red")

    def _report_error(self, message: str) -> None:
        with self._lock:
            self.error = message
        self._error_md.content = error_markdown(message)
        self._error_md.visible = True
        self._notify("Wing file invalid", message)
        self._log(f"wingviz: error: {plain(message)} (keeping the last good model)")

    def _on_mode_chosen(self, event) -> None:
        """A mode picked in the dropdown shows at once, playing (a change the server made,
        e.g. :meth:`show_mode`, only shows it)."""
        self._show_selected_mode(play=event.client is not None)

    def _show_selected_mode(self, play: bool = False) -> None:
        """Show the dropdown's mode (kept if it already shows, or while the GUI is being
        refilled); ``play``: and set it moving, as "Show mode" does."""
        options = list(self._mode.options)
        if self._filling or self._mode.value not in options or self._mode.value == _NO_MODES:
            return
        key = ("mode", options.index(self._mode.value))
        if self._motion is None or self._motion.key != key:
            self._show(key)
        if play:
            self._play.value = True

    # ------------------------------------------------------------------ model -> GUI

    def _fill_gui(self, solved: Solved, keep: tuple | None) -> None:
        """GUI contents for ``solved``; the dropdown keeps the mode of ``keep`` if any."""
        a, wing = solved.analysis, solved.wing
        self._info.content = model_summary(solved.path, a)
        self._error_md.visible = False
        count = 0 if a.modes is None else len(a.modes.frequencies_hz)
        labels = tuple(mode_label(a, i) for i in range(count)) or (_NO_MODES,)
        index = list(self._mode.options).index(self._mode.value)
        if keep is not None and keep[0] == "mode":
            index = keep[1]
        self._mode.options = labels
        self._mode.value = labels[index if index < len(labels) else 0]
        self._flutter_md.content = flutter_summary(a)
        self._flutter_btn.disabled = a.flutter is None
        self._divergence_md.content = divergence_summary(a)
        self._divergence_btn.disabled = a.divergence is None
        self._fill_plots(a, wing)
        n = wing.n_elements
        self._element.max = max(n, 2)
        if self._element.value > n:
            self._element.value = n
        choices = colouring.choices(wing)
        self._colour_by.options = choices
        if self._colour_by.value not in choices:
            self._colour_by.value = choices[0]
        self._cutaway.disabled = not any(p.component == "top" for p in solved.parts)
        if self._cutaway.disabled:
            self._cutaway.value = CUTAWAY[0]

    def _fill_plots(self, a, wing: Wing) -> None:
        curves = a.flutter_curves
        for handle in (self._vg, self._vf, self._track_speed):
            handle.visible = curves is not None
        if curves is None:
            self._tracked_md.content = ""
            return
        v_max = plot_speed_limit(curves, wing)
        self._track_speed.max = max(round(v_max), 1)
        self._track_speed.step = max(round(v_max / 200), 1)
        target = round(a.flutter.speed_m_s) if a.flutter is not None else 0
        if self._track_speed.value == target:
            self._update_tracked()
        else:
            self._track_speed.value = target      # calls _update_tracked

    def _update_tracked(self) -> None:
        """Plots with the selected speed marked, and the tracked modes at that speed."""
        solved = self.solved
        a = solved.analysis
        curves = a.flutter_curves
        if curves is None:
            return
        V = float(self._track_speed.value)
        v_max = plot_speed_limit(curves, solved.wing)
        vd = None if a.divergence is None else a.divergence.speed_m_s
        self._vg.image = flutter_plot(curves, a.flutter, "g", v_max=v_max, speed=V,
                                      divergence_m_s=vd)
        self._vf.image = flutter_plot(curves, a.flutter, "f", v_max=v_max, speed=V,
                                      divergence_m_s=vd)
        self._tracked_md.content = tracked_table(curves, V)
        large = bool(self._large_box.value)
        self._large_html.content = large_plot_html(a, v_max, V) if large else ""
        self._large_html.visible = large

    def _update_selection(self) -> None:
        solved = self.solved
        e = int(self._element.value) - 1
        if e >= solved.wing.n_elements:
            return
        self._layup_md.content = layup_markdown(solved.analysis, e)
        lines = outline_lines(solved.wing, solved.analysis.layout, elements=[e])
        with self._lock:     # replacing the handle removes the old one: not mid-frame
            handle = self.server.scene.add_line_segments(
                "/wing/selection", lines.points, colors=COLORS["selection"], thickness=3.0,
                thickness_units="screen", visible=bool(self._selection_box.value))
            self._selection = (lines, handle, (None, None))
            self._dirty = True
        self._wake.set()

    # ------------------------------------------------------------------ scene

    def _install(self, solved: Solved) -> None:
        """Replace the scene and the GUI contents with ``solved``, keeping what shows."""
        with self._lock:
            previous = None if self._motion is None else self._motion.key
            self.solved = solved
            self.error = None
            self._motion = None
            scene = self.server.scene
            self._filling = True
            try:
                with self.server.atomic():
                    self._outline = scene.add_line_segments(
                        "/modes/undeformed", solved.outline, colors=COLORS["outline"],
                        thickness=1.5, thickness_units="screen")
                    if self._aids is not None:
                        self._aids.remove()
                    self._aids = AidHandles(scene, solved, visible=bool(self._aids_box.value))
                    self._fill_gui(solved, previous)
                    self._build_meshes()
                    self._aero.install(solved)
                    self._update_selection()
                    self._apply_visibility()
                    position, _, look_at = camera_pose("iso", self._bounds(), aspect=1.5,
                                                       panel=GUI_PANEL)
                    self.server.initial_camera.position = position
                    self.server.initial_camera.look_at = look_at
                    self.server.initial_camera.fov = FOV
            finally:
                self._filling = False
            self.generation += 1
            if previous is not None:
                try:
                    self._motion = motion_of(solved, previous)
                except ValueError:       # the new model has no such mode, flutter...
                    self._motion = None
            self._dirty = True
            self._update_showing()
            self._recolour()
        self._wake.set()
        if self._watcher is not None:
            self._watcher.rebase(solved.signature)

    def _apply_visibility(self) -> None:
        cut = self._cutaway.value
        with self._lock, self.server.atomic():      # not while _install swaps the handles
            for piece in self._pieces:
                handle = self._handles.get(piece.name)
                if handle is None:
                    continue
                is_top = piece.part.component == "top"
                handle.visible = not (is_top and cut == "hide top cover")
                handle.opacity = _TRANSLUCENT if is_top and cut == "translucent top cover" else None
            self._outline.visible = self._outline_box.value
            if self._selection is not None:
                self._selection[1].visible = bool(self._selection_box.value)
            if self._aids is not None:
                self._aids.set_visible(bool(self._aids_box.value))

    def _show(self, key: tuple | None) -> Motion | None:
        """Show the motion ``key`` (see :func:`motion_of`; None: undeformed) of the current
        model and return it. Built under the lock, so a reload cannot slip in between and
        leave a motion of the old meshes showing on the new ones."""
        with self._lock:
            m = None if key is None else motion_of(self.solved, key)
            self._motion, self._dirty = m, True
            self._update_showing()
            if self._colour_by.value == "strain energy":
                self._recolour()
        self._wake.set()
        return m

    def _update_showing(self) -> None:
        m = self._motion
        scale = "" if m is None else \
            f"  \n{m.scale_text(float(self._amplitude.value), self.solved.span)}"
        self._showing.content = f"Showing: **{self.showing}**{scale}"
        self._play.disabled = m is None           # nothing to play while undeformed

    def _build_meshes(self) -> None:
        """(Re)create the wing's mesh handles: a piece per part, or per part and element
        when coloured by a quantity (lock held)."""
        for handle in self._handles.values():
            handle.remove()
        by_element = self._colour_by.value != "laminate"
        self._pieces = colouring.pieces(self.solved.parts, by_element)
        self._handles = {}
        for piece in self._pieces:
            verts = np.asarray(piece.part.mesh.vertices)
            if piece.vertices is not None:
                verts = verts[piece.vertices]
            handle = self.server.scene.add_mesh_simple(
                f"/wing/{piece.name}", verts.astype(np.float32), piece.faces.astype(np.uint32),
                color=piece.part.color, flat_shading=True, side="double", cast_shadow=False,
                receive_shadow=False)
            handle.on_click(self._on_click)
            self._handles[piece.name] = handle
        self._dirty = True

    def _recolour(self, rebuild: bool = False) -> None:
        """Colour the pieces by the chosen quantity and show its legend or colour bar;
        ``rebuild``: the pieces may have to change first (a new choice)."""
        if self._filling:
            return
        with self._lock, self.server.atomic():
            quantity = self._colour_by.value
            if rebuild and (quantity == "laminate") != all(p.element is None
                                                           for p in self._pieces):
                self._build_meshes()
                self._apply_visibility()
            q, about = self._energy_shape()
            if quantity == "tolerance" and self.tolerance is None:
                self._legend.content = ("Computing the damage-tolerance map (every ply of "
                                        "every cover lost in turn)…")
                self._compute_tolerance()
                return
            try:
                colours, self._scale = colouring.colours(self.solved, quantity, self._pieces,
                                                         q, about, self.tolerance)
            except ValueError as err:
                self._notify("Cannot colour by " + quantity, str(err))
                return
            for name, colour in colours.items():
                self._handles[name].color = colour
            self._legend.content = (colouring.legend_html(self.solved.parts)
                                    if self._scale is None
                                    else colouring.colour_bar_html(self._scale))
        self._wake.set()

    def _energy_shape(self) -> tuple[np.ndarray | None, str]:
        """The deflection whose strain energy the colours show, and its name: the motion
        shown, else the mode chosen in the dropdown."""
        m, a = self._motion, self.solved.analysis
        if m is not None and m.q is not None:
            return m.q, m.label
        options = list(self._mode.options)
        if a.modes is None or self._mode.value not in options or self._mode.value == _NO_MODES:
            return None, ""
        i = options.index(self._mode.value)
        return a.modes.shapes[:, i], mode_label(a, i)

    def _push_frame(self) -> None:
        """Send the vertices of every piece, the selection and the anchored aids at the
        current phase (lock held)."""
        m, solved = self._motion, self.solved
        scale = float(self._amplitude.value)
        with self.server.atomic():
            verts = {part.name: deformed_vertices(part, None if m is None else
                                                  m.disp.get(part.name), scale=scale,
                                                  phase=self._phase) for part in solved.parts}
            for piece in self._pieces:
                handle = self._handles.get(piece.name)
                if handle is None:
                    continue
                v = verts[piece.part.name]
                handle.vertices = (v if piece.vertices is None
                                   else v[piece.vertices]).astype(np.float32)
            if self._selection is not None:
                lines, handle, (of, disp) = self._selection
                if of is not m:                   # its displacement once per motion
                    disp = None if m is None else m.lines(solved, lines)
                    self._selection = (lines, handle, (m, disp))
                handle.points = moved(lines.points, disp, scale=scale,
                                      phase=self._phase).astype(np.float32)
            if self._aids is not None:
                self._aids.move(m, scale, self._phase)
            self._aero.frame(m, scale, self._phase, playing=bool(self._play.value))
        self._dirty = False
        if m is not None:
            self.frames += 1

    def _animate(self) -> None:
        """Advance the phase and push frames at 1/_FRAME_DT while playing; otherwise push
        only what changed, when woken."""
        last = tick = time.perf_counter()
        while not self._stopped.is_set():
            playing = self._play.value and self._motion is not None
            self._wake.wait(max(tick - time.perf_counter(), 0.0) if playing else 0.5)
            self._wake.clear()
            now = time.perf_counter()
            with self._lock:
                if self._play.value and self._motion is not None:
                    self._phase = (self._phase + 2 * math.pi * self._speed.value
                                   * (now - last)) % (2 * math.pi)
                    self._dirty = True
                if self._dirty:
                    self._push_frame()
            last = now
            if now >= tick:
                tick = max(tick + _FRAME_DT, now)

    def _on_click(self, event) -> None:
        e = _element_under_ray(self.solved, np.asarray(event.ray_origin),
                               np.asarray(event.ray_direction))
        self._element.value = e + 1

    def _on_file_change(self) -> None:
        self._log(f"wingviz: {self.path} changed, re-solving…")
        try:
            self.reload()
        except Exception as err:    # a failed rebuild must not end the watch
            self._log(f"wingviz: error: rebuilding the scene of {self.path} failed: "
                      f"{type(err).__name__}: {err}")


def busy_port_note(asked: int, bound: int) -> str:
    """What to tell the user when the server could not have the port ``asked`` for and
    bound ``bound`` instead ("" when it has it, or any port would do)."""
    if asked == 0 or asked == bound:
        return ""
    return (f"port {asked} is in use (another wingviz serve?), so the viewer is on port "
            f"{bound}; pass --port to choose one")


# ----------------------------------------------------------------------------- picking

def _element_under_ray(solved: Solved, origin: np.ndarray, direction: np.ndarray) -> int:
    """The element whose reference axis passes closest to a click ray."""
    lay = solved.analysis.layout
    d = direction / np.linalg.norm(direction)
    s = np.linspace(0.0, 1.0, 9)
    pts = (lay.origin[:, None, :] + lay.axis[:, None, :] * (lay.length[:, None, None]
           * s[None, :, None]))
    pts[..., 2] += solved.z_ref[:, None]
    rel = pts - origin
    dist = np.linalg.norm(rel - (rel @ d)[..., None] * d, axis=-1)
    return int(np.argmin(dist.min(axis=1)))
