"""``wingviz serve`` and ``wingviz screenshot``: the viewer is imported inside the commands."""
from __future__ import annotations

import typer

from wingviz.cli.common import command, load_wing, refuse, say, wing_path

_TOLERANCE = typer.Option(False, "--tolerance",
                          help="Compute the damage-tolerance map first and colour the box by it "
                               "(as --colour-by tolerance: each laminate the loss of its worst "
                               "ply).")
_WORKERS = typer.Option(None, "--workers", help="Processes for --tolerance (default: every CPU).")


@command()
def serve(
    wing: str = typer.Argument(None, metavar="[WING]",
                               help="Wing file (TOML) or sample name; default: the "
                                    "bundled built-up forward-swept wing."),
    host: str = typer.Option("127.0.0.1", "--host", help="Address to listen on (anything but "
                             "loopback exposes the viewer: a warning says what)."),
    port: int = typer.Option(8080, "--port", help="Port (0 = any free port)."),
    allow_origin: list[str] | None = typer.Option(  # noqa: B008  (typer's idiom)
        None, "--allow-origin", metavar="ORIGIN",
        help="Also accept browsers at this origin, e.g. http://mybox.lan:8080 (repeatable); "
             "by default only loopback hosts and origins may connect."),
    tolerance: bool = _TOLERANCE,
    workers: int = _WORKERS,
) -> None:
    """The 3-D browser viewer; re-solves and updates every browser when the file changes."""
    import time

    from wingviz.viewer.origin import exposure_warning, parse_origin
    from wingviz.viewer.server import WingViewer

    if not 0 <= port <= 65535:
        refuse(f"--port: must be 0..65535, not {port}")
    allow_origin = allow_origin or []
    for origin in allow_origin:
        try:
            parse_origin(origin)
        except ValueError as err:
            refuse(f"--allow-origin: {err}")
    path = wing_path(wing)
    model = load_wing(path)             # refused with its warnings before the server starts
    tmap = _tolerance_first(model, path, workers) if tolerance else None
    viewer = WingViewer(path, host=host, port=port, allow_origins=allow_origin,
                        log=lambda msg: say(msg, err=True))
    # from here on a Ctrl-C stops the viewer cleanly, one sent the moment its URL is out too
    try:
        if tmap is not None:
            if viewer.solved.wing == model:  # the file did not change meanwhile
                viewer.set_tolerance(tmap)
            viewer.set_colour_by("tolerance")
        warning = exposure_warning(host, path, viewer.server.get_port())
        if warning:
            say(warning, err=True)
        say(f"wingviz: serving {path} at {viewer.url} (Ctrl-C to stop)")
        while True:
            time.sleep(0.5)
    except KeyboardInterrupt:
        typer.echo("wingviz: stopping", err=True)
    finally:
        viewer.stop()


def _tolerance_first(model, path, workers: int | None, aero: str | None = None):
    """The damage-tolerance map of ``model`` (with the aerodynamic model ``aero`` the viewer
    uses instead of the file's, if given) for ``--tolerance``; refused for a beam wing."""
    from dataclasses import replace

    from wingviz.cli.tolerance import compute_map
    from wingviz.viewer.colouring import choices

    if "tolerance" not in choices(model):
        refuse(f"--tolerance: {model.name} has no laminates (beam sections): no plies to lose")
    if aero is not None:
        model = replace(model, aero=replace(model.aero, model=aero))
    return compute_map(model, path, workers=workers)


def _size(text: str | None) -> tuple[int, int] | None:
    """``--size WxH`` in pixels."""
    if text is None:
        return None
    parts = text.lower().split("x")
    try:
        width, height = (int(p) for p in parts)
    except ValueError:
        refuse(f"--size: expected WIDTHxHEIGHT in pixels (e.g. 1600x1000), not {text!r}")
    if not (64 <= width <= 8192 and 64 <= height <= 8192):
        refuse(f"--size: width and height must be 64..8192 pixels, not {text!r}")
    return width, height


@command()
def screenshot(
    wing: str = typer.Argument(..., metavar="WING", help="Wing file (TOML) or sample name."),
    out: str = typer.Option(..., "--out", help="PNG file to write."),
    mode: int = typer.Option(None, "--mode", help="Show natural mode N (1-based)."),
    flutter: bool = typer.Option(False, "--flutter", help="Show the flutter mode."),
    divergence: bool = typer.Option(False, "--divergence", help="Show the divergence shape."),
    phase: float = typer.Option(0.0, "--phase", help="Phase of the motion, in degrees."),
    amplitude: float = typer.Option(0.1, "--amplitude",
                                    help="Largest deflection as a fraction of the span "
                                         "(0..1; as the viewer's slider)."),
    cutaway: bool = typer.Option(False, "--cutaway", help="Hide the top cover (box wings)."),
    view: str = typer.Option("iso", "--view", help="iso, top, front or side."),
    pressure: bool = typer.Option(False, "--pressure",
                                  help="Paint the doublet-lattice pressure jump Δc_p on the "
                                       "boxes: of the flutter mode (default, shown moving), or "
                                       "of the divergence shape with --divergence."),
    boxes: bool = typer.Option(False, "--boxes", help="Show the doublet-lattice boxes."),
    aero: str = typer.Option(None, "--aero", help="Aerodynamic model for this render: strip "
                                                  "or dlm (default: the file's)."),
    size: str = typer.Option(None, "--size", metavar="WxH",
                             help="Image size in pixels (default 1600x1000; front and side "
                                  "views are then cropped to the wing)."),
    colour_by: str = typer.Option("laminate", "--colour-by",
                                  help="laminate, thickness, EI_eq, GJ_eq, damage, "
                                       "'strain energy' (of the mode shown) or tolerance."),
    tolerance: bool = _TOLERANCE,
    workers: int = _WORKERS,
    no_legend: bool = typer.Option(False, "--no-legend", help="No legend or colour bar."),
    no_selection: bool = typer.Option(False, "--no-selection",
                                      help="No outline of the selected element."),
    no_aids: bool = typer.Option(False, "--no-aids",
                                 help="No axis triad, root, leading edge, flow or scale bar."),
) -> None:
    """Render the viewer's scene headless (Chromium) to a PNG."""
    from solver import model_names
    from wingviz.viewer.camera import VIEWS
    from wingviz.viewer.colouring import COLOUR_BY, choices
    from wingviz.viewer.pressure import AERO
    from wingviz.viewer.screenshot import screenshot as render

    if sum([mode is not None, flutter, divergence]) > 1:
        refuse("give at most one of --mode, --flutter, --divergence")
    if view not in VIEWS:
        refuse(f"--view: must be one of {', '.join(VIEWS)}, not {view!r}")
    if not out.lower().endswith(".png"):
        refuse(f"--out: must name a .png file, not {out!r}")
    if aero is not None and aero not in model_names():
        refuse(f"--aero: must be one of {', '.join(model_names())}, not {aero!r}")
    if pressure and mode is not None:
        refuse("--pressure paints the flutter mode or, with --divergence, the divergence "
               "shape: not with --mode")
    shown = AERO[3] if pressure and divergence else AERO[2] if pressure else \
        AERO[1] if boxes else AERO[0]
    if pressure and not divergence:
        flutter = True
    if not 0.0 <= amplitude <= 1.0:
        refuse(f"--amplitude: must be 0..1 (a fraction of the span), not {amplitude:g}")
    if tolerance:
        if colour_by not in ("laminate", "tolerance"):
            refuse(f"--tolerance colours by the tolerance map: not with --colour-by {colour_by}")
        colour_by = "tolerance"
    if colour_by not in COLOUR_BY:
        refuse(f"--colour-by: must be one of {', '.join(COLOUR_BY)}, not {colour_by!r}")
    pixels = _size(size)
    path = wing_path(wing)
    model = load_wing(path)
    if colour_by not in choices(model):
        refuse(f"--colour-by {colour_by}: {model.name} has no laminates (beam sections); "
               f"choose one of {', '.join(choices(model))}")
    if cutaway and not any(s.section.kind == "box" for s in model.segments):
        refuse(f"--cutaway: {model.name} has no box top cover to hide (its sections are "
               f"{', '.join(sorted({s.section.kind for s in model.segments}))})")
    tmap = _tolerance_first(model, path, workers, aero) if colour_by == "tolerance" else None
    try:
        written = render(path, out, mode=mode, flutter=flutter, divergence=divergence,
                         phase=phase, cutaway=cutaway, view=view, size=pixels,
                         amplitude=amplitude, legend=not no_legend, selection=not no_selection,
                         colour_by=colour_by, aids=not no_aids, aero=shown, model=aero,
                         tolerance=tmap)
    except ValueError as err:
        if type(err) is not ValueError:   # WingFileError: reported by main()
            raise
        refuse(str(err))
    say(f"screenshot written to {written}")
