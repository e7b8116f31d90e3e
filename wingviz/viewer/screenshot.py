"""Render the viewer's scene headless to a PNG: the server in-process, Debian's Chromium
driven by playwright (never ``playwright install``), a title and a legend or colour bar
drawn on top. Front and side views are cropped to the wing (a thin wing seen edge-on fills
a strip, not a page)."""
from __future__ import annotations

import contextlib
import threading
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from wingviz.text import plot_text
from wingviz.viewer.camera import VIEWS
from wingviz.viewer.colouring import NEUTRAL, Scale, legend_rows
from wingviz.viewer.server import CUTAWAY, DEFAULT_AMPLITUDE, WingViewer

__all__ = ["CHROMIUM", "CHROMIUM_ARGS", "DEFAULT_SIZE", "TIGHT_VIEWS", "browser", "connect",
           "stable_render", "screenshot", "tight_rows"]

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = ("--enable-unsafe-swiftshader", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--no-first-run",
                 "--disable-quic")
DEFAULT_SIZE = (1600, 1000)
"""(width, height) [px] of a screenshot unless told otherwise."""
TIGHT_VIEWS = ("front", "side")
"""Views cropped to the wing's rows when no size is given."""
_BACKGROUND = 245
_MARGIN = 0.06
"""Rows kept above and below the wing when cropping, as a fraction of the image width."""
_ROOM = 160
"""Rows [px] a cropped image keeps at least, for the title and the legend."""
_FIXED_DPR = "/?fixedDpr=1"
"""viser's page otherwise lowers its canvas resolution to 0.875 or 0.75 when frames are
slow (software WebGL on a busy machine): a render then comes from a coarser buffer, its
edges a pixel off the same render taken at full resolution."""


@contextlib.contextmanager
def browser() -> Iterator[object]:
    """A headless playwright Chromium browser (the system one at CHROMIUM)."""
    from playwright.sync_api import sync_playwright

    with sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=CHROMIUM, args=list(CHROMIUM_ARGS))
        try:
            yield b
        finally:
            b.close()


def connect(viewer: WingViewer, browser_, *, width: int, height: int,
            timeout: float = 30.0):
    """Open ``viewer`` in a new page of ``browser_`` (viewport ``width`` x ``height`` px);
    returns (page, client handle). The page renders at one device pixel per pixel, so a
    render does not depend on how busy the machine is; it is closed again if no client
    arrives."""
    arrived = threading.Event()
    known = set(viewer.server.get_clients())
    found: list = []

    def on_connect(client) -> None:
        if client.client_id not in known:
            found.append(client)
            arrived.set()

    viewer.server.on_client_connect(on_connect)
    page = browser_.new_page(viewport={"width": width, "height": height})
    try:
        page.goto(viewer.url + _FIXED_DPR)
        if not arrived.wait(timeout):
            raise TimeoutError(f"no browser connected to {viewer.url} within {timeout:g} s")
    except BaseException:
        page.close()
        raise
    return page, found[0]


def stable_render(viewer: WingViewer, client, view: str, *, width: int, height: int,
                  tries: int = 8) -> np.ndarray:
    """An RGB (height, width, 3) uint8 render of ``view``, once two successive frames agree
    and the wing shows (the scene has arrived); the last of ``tries`` renders otherwise."""
    last = viewer.render(client, view, height=height, width=width)
    for _ in range(tries):
        img = viewer.render(client, view, height=height, width=width)
        if np.abs(img.astype(int) - last.astype(int)).max() <= 3 and img.min() < 250:
            return img
        last = img
    return last


def tight_rows(img: np.ndarray, *, margin: int, room: int) -> slice:
    """The rows of ``img`` (h, w, 3) holding anything but background, with ``margin`` rows
    either side and at least ``room`` rows in all (centred on the content)."""
    rows = np.flatnonzero((img < _BACKGROUND).any(axis=(1, 2)))
    h = img.shape[0]
    if rows.size == 0:
        return slice(0, h)
    lo, hi = max(rows[0] - margin, 0), min(rows[-1] + 1 + margin, h)
    if hi - lo < room:
        grow = room - (hi - lo)
        lo = max(lo - grow // 2, 0)
        hi = min(lo + room, h)
        lo = max(hi - room, 0)
    return slice(int(lo), int(hi))


def screenshot(wing: str | Path, out: str | Path, *, mode: int | None = None,
               flutter: bool = False, divergence: bool = False, phase: float = 0.0,
               cutaway: bool = False, view: str = "iso", size: tuple[int, int] | None = None,
               amplitude: float = DEFAULT_AMPLITUDE, legend: bool = True,
               selection: bool = True, colour_by: str = "laminate", aids: bool = True,
               aero: str = "hidden", model: str | None = None, tolerance=None) -> Path:
    """Write a PNG of the wing file ``wing``, with a title and a legend (or, coloured by a
    quantity, a colour bar), to ``out`` and return its path.

    Shows natural ``mode`` (1-based), or the ``flutter`` or ``divergence`` mode, at
    ``phase`` [deg] of its cycle and ``amplitude`` (the viewer's slider), else the
    undeformed wing; ``cutaway`` hides the top cover (ValueError for a wing without one);
    ``view`` one of VIEWS; ``size`` (width, height) [px], by default DEFAULT_SIZE, and for
    the TIGHT_VIEWS cropped to the wing's rows; ``legend``, ``selection`` (the selected
    element's outline) and ``aids`` (triad, root, leading edge, flow, scale bar) drawn or
    not; ``colour_by`` one of the viewer's colourings; ``aero`` what of the doublet-lattice
    boxes shows (one of :data:`~wingviz.viewer.pressure.AERO`); ``model`` an aerodynamic
    model instead of the file's; ``tolerance`` the damage-tolerance map for ``colour_by =
    "tolerance"`` (computed here, in this process, when None). Raises ValueError for a mode,
    a colouring or a cut-away the wing does not have.
    """
    if sum([mode is not None, flutter, divergence]) > 1:
        raise ValueError("give at most one of mode, flutter, divergence")
    if view not in VIEWS:
        raise ValueError(f"unknown view {view!r}; choose one of {', '.join(VIEWS)}")
    if not 0.0 <= amplitude <= 1.0:
        raise ValueError(f"amplitude must be 0..1 (a fraction of the span), got {amplitude:g}")
    width, height = size or DEFAULT_SIZE
    out = Path(out)
    viewer = WingViewer(wing, port=0, watch=False, log=lambda _: None, aero=model)
    try:
        viewer.set_playing(False)
        viewer.set_cutaway(CUTAWAY[1] if cutaway else CUTAWAY[0])
        if colour_by == "tolerance":
            from solver.studies.tolerance import tolerance_map

            viewer.set_tolerance(tolerance or tolerance_map(viewer.solved.wing))
        viewer.set_colour_by(colour_by)
        viewer.set_selection_visible(selection)
        viewer.set_aids(aids)
        viewer.set_amplitude(amplitude)
        if mode is not None:
            viewer.show_mode(mode)
        elif flutter:
            viewer.show_flutter()
        elif divergence:
            viewer.show_divergence()
        viewer.set_phase(phase)
        viewer.show_aero(aero)
        with browser() as b:
            page, client = connect(viewer, b, width=width + 40, height=height + 40)
            img = stable_render(viewer, client, view, width=width, height=height)
            page.close()
        title = f"{viewer.solved.wing.name} — {viewer.showing}"
        if cutaway:
            title += " (top cover hidden)"
        if colour_by == "tolerance":
            t = viewer.tolerance
            worst = t.worst(1)[0]
            title += (f" — damage tolerance, each ply {t.fraction:.0%} lost (worst: "
                      f"{worst.site}, {100 * worst.loss:.2f} %)")
        if aero.startswith("pressure"):
            title += f" — doublet-lattice Δc_p ({viewer.solved.wing.aero.model})"
        m = viewer.motion
        subtitle = "" if m is None else m.scale_text(amplitude, viewer.solved.span)
        scale = viewer.colour_scale
        rows = legend_rows(viewer.solved.parts) if scale is None else []
        rows += [(label, (colour,)) for label, colour in viewer.aero_legend()]
    finally:
        viewer.stop()
    if size is None and view in TIGHT_VIEWS:
        img = img[tight_rows(img, margin=int(_MARGIN * width), room=_ROOM)]
    out.parent.mkdir(parents=True, exist_ok=True)
    _annotated(img, title, subtitle, rows if legend else [], scale if legend else None, out)
    return out


def _annotated(img: np.ndarray, title: str, subtitle: str, rows, scale: Scale | None,
               out: Path) -> None:
    """Save ``img`` with ``title`` (and ``subtitle``) at the top left and the legend
    ``rows`` or the colour bar of ``scale`` at the bottom left (text from the wing file
    made plain for matplotlib: :func:`~wingviz.text.plot_text`)."""
    from matplotlib import colormaps
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.colorbar import ColorbarBase
    from matplotlib.colors import Normalize
    from matplotlib.figure import Figure
    from matplotlib.legend_handler import HandlerTuple
    from matplotlib.patches import Patch

    h, w = img.shape[:2]
    fig = Figure(figsize=(w / 100, h / 100), dpi=100)
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0, 0, 1, 1))
    ax.imshow(img, interpolation="nearest")
    ax.set_axis_off()
    fig.text(12 / w, 1 - 10 / h, plot_text(title, cut=False), ha="left", va="top", fontsize=13,
             weight="bold")
    if subtitle:
        fig.text(12 / w, 1 - 32 / h, subtitle, ha="left", va="top", fontsize=10, color="0.25")
    if rows:
        handles = [tuple(Patch(facecolor=tuple(x / 255 for x in c), edgecolor="0.3")
                         for c in colours[:12]) for _, colours in rows]
        ax.legend(handles=handles, labels=[plot_text(label, cut=False) for label, _ in rows],
                  loc="lower left", fontsize=8, framealpha=0.85, borderpad=0.6,
                  handler_map={tuple: HandlerTuple(ndivide=None, pad=0.0)},
                  handlelength=max(2.0, 0.9 * max(len(c[:12]) for _, c in rows)))
    if scale is not None:
        bar = fig.add_axes((14 / w, 40 / h, min(360 / w, 0.45), 14 / h))
        ColorbarBase(bar, cmap=colormaps[scale.cmap], norm=Normalize(scale.lo, scale.hi),
                     orientation="horizontal")
        bar.tick_params(labelsize=8)
        bar.set_title(f"{scale.title} [{scale.unit}]", fontsize=9, loc="left")
        if scale.partial:
            fig.text(14 / w, 8 / h, "grey: does not apply", fontsize=7, color="0.35",
                     bbox={"fc": tuple(c / 255 for c in NEUTRAL), "ec": "none", "pad": 1.5})
    fig.savefig(out, dpi=100)
