"""PNG plots of analysis results (matplotlib, drawn off-screen with the Agg canvas).

``vg_plot``: damping and frequency against speed for every tracked flutter branch.
``sweep_plot``: divergence and flutter speeds against a study's parameter (the paper's Figs. 7-12).
``flutter_plot``: the viewer's V-g or V-f image, ``flutter_figure`` both of them large,
with ``branch_at`` and ``plot_speed_limit`` for what they mark.
"""
from __future__ import annotations

import math
import os
import textwrap
from typing import Any

import numpy as np
from matplotlib import rc_context
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from solver import Analysis, StudyResult, Wing
from solver.stability.margins import NEAR_NEUTRAL, near_neutral
from solver.stability.validity import INCOMPRESSIBLE_MACH, OUTSIDE, SONIC_MACH, aero_text
from wingviz.text import format_int_list, mach_text, plot_text

DPI = 120
G_LIMIT = 0.5
"""The damping axis of a V-g plot never extends beyond ±G_LIMIT."""
SPEED_CAP = 4.0
"""A sweep plot's speed axis leaves out speeds above SPEED_CAP times the median speed plotted
(near-vertical divergence curves, where divergence is being eliminated, would flatten the rest)."""

_STYLE: Any = {"font.size": 11, "axes.titlesize": 13, "axes.labelsize": 12, "legend.fontsize": 9}
_DIV_COLOUR, _FLUTTER_COLOUR, _BAND_COLOUR = "#1f4e9c", "#c0392b", "#2e8b57"
_MODE_COLOURS = ("#ff7f0e", "#9467bd", "#17becf", "#8c564b", "#e377c2", "#bcbd22", "#7f7f7f", "#000000")


def _figure(height: float) -> Figure:
    fig = Figure(figsize=(10.0, height), dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


PLOT_FORMATS = ("png", "svg", "pdf")
"""The file formats the plots are written in, named by the file's suffix."""


def plot_format(path: str | os.PathLike) -> str:
    """The format of plot file ``path`` from its suffix (one of PLOT_FORMATS); ValueError
    for any other."""
    suffix = os.path.splitext(os.fspath(path))[1].lower().lstrip(".")
    if suffix not in PLOT_FORMATS:
        raise ValueError(f"must name a {', '.join('.' + f for f in PLOT_FORMATS[:-1])} or "
                         f".{PLOT_FORMATS[-1]} file, not {os.fspath(path)!r}")
    return suffix


def _save(fig: Figure, path: str | os.PathLike) -> None:
    fig.savefig(os.fspath(path), dpi=DPI, format=plot_format(path))


def _footnote(fig: Figure, notes) -> None:
    if notes:
        text = "\n".join(textwrap.fill(n, 150) for n in notes)
        fig.supxlabel(text, fontsize=8, ha="left", x=0.01, color="#555555")


# ----------------------------------------------------------------------------- Mach

def _mach_scale(ax, speed_of_sound: float, top: float, axis: str,
                aero: tuple[str, float] = ("strip", 0.0)) -> None:
    """A Mach scale beside the speed ``axis`` ("x" or "y") of ``ax`` (speeds up to ``top``),
    dashed where a speed leaves the band of Mach numbers its aerodynamics (``aero``: model and
    the Mach number it was computed at) hold at (:func:`~solver.stability.validity.mach_verdict`)
    and the supersonic range, outside the theory, hatched."""
    a = speed_of_sound
    to_mach = (lambda v: np.asarray(v) / a, lambda M: np.asarray(M) * a)
    if axis == "y":
        ax.secondary_yaxis("right", functions=to_mach).set_ylabel("Mach (ISA)")
    else:
        ax.secondary_xaxis("top", functions=to_mach).set_xlabel("Mach (ISA)")
    line, span = (ax.axhline, ax.axhspan) if axis == "y" else (ax.axvline, ax.axvspan)
    model, aero_mach = aero
    edges = [M for M in (aero_mach - INCOMPRESSIBLE_MACH, aero_mach + INCOMPRESSIBLE_MACH)
             if 0 < M < SONIC_MACH and M * a < top]
    side = "outside" if len(edges) > 1 else ("below" if edges and edges[0] < aero_mach else "above")
    for n, M in enumerate(edges):
        line(M * a, color="#777777", ls="--", lw=0.9,
             label=(f"{side} Mach {' and '.join(f'{e:g}' for e in edges)}: "
                    f"{aero_text(model, aero_mach)} leaves out compressibility" if n == 0 else None))
    if SONIC_MACH * a < top:
        span(SONIC_MACH * a, top, facecolor="none", edgecolor="#c8c8c8", hatch="//", lw=0,
             label=f"Mach > {SONIC_MACH:g}: {OUTSIDE}")


# ----------------------------------------------------------------------------- V-g

def _speed_window(analysis: Analysis) -> float:
    """Upper speed [m/s] of a V-g plot: 1.5 x the highest critical speed, at most the
    searched range."""
    v_max = analysis.wing.analysis.max_speed
    crit = [s for s in (analysis.flutter and analysis.flutter.speed_m_s,
                        analysis.divergence and analysis.divergence.speed_m_s) if s]
    crit = [s for s in crit if s < v_max]
    return min(v_max, 1.5 * max(crit)) if crit else v_max


def _damping_limits(damping: np.ndarray, speed: np.ndarray, v_top: float, g_s: float) -> tuple[float, float]:
    seen = damping[np.isfinite(damping) & np.isfinite(speed) & (speed <= v_top)]
    lo = min(seen.min() if seen.size else -0.1, -0.05, g_s)
    hi = max(seen.max() if seen.size else 0.1, 0.05, g_s)
    pad = 0.08 * (hi - lo)
    return max(lo - pad, -G_LIMIT), min(hi + pad, G_LIMIT)


def vg_plot(analysis: Analysis, path: str | os.PathLike) -> Figure:
    """Write the V-g / V-f plot of ``analysis`` to ``path`` (PNG, SVG or PDF by its suffix):
    damping g and frequency [Hz] against speed for every branch ("mode N"), the flutter point,
    the static divergence speed and the structural damping g_s; returns the figure. Raises
    ValueError when there are no curves."""
    with rc_context(_STYLE):
        return _vg_plot(analysis, path)


def _vg_plot(analysis: Analysis, path: str | os.PathLike) -> Figure:
    sol = analysis.solution
    if sol is None:
        raise ValueError("no flutter curves to plot: " + ("; ".join(n.text for n in analysis.notes)
                                                          or "no modes"))
    c = analysis.flutter_curves
    assert c is not None
    g_s = analysis.wing.analysis.structural_damping
    v_top = _speed_window(analysis)
    fig = _figure(8.5)
    ax_g, ax_f = fig.subplots(2, 1, sharex=True)
    colours = [f"C{i % 10}" for i in range(c.speed.shape[0])]
    for j, colour in enumerate(colours):
        ax_g.plot(c.speed[j], c.damping[j], color=colour, lw=1.6, label=f"mode {j + 1}")
        ax_f.plot(c.speed[j], c.frequency_hz[j], color=colour, lw=1.6)
    ax_g.axhline(0.0, color="black", lw=0.8)
    g_flutter = g_s if c.method == "vg" else 0.0        # p-k damping already includes g_s
    if g_s and c.method == "vg":
        ax_g.axhline(g_s, color="grey", ls=":", lw=1.4, label=f"g_s = {g_s:g}")
    g_lo, g_hi = _damping_limits(c.damping, c.speed, v_top, g_flutter)
    ax_g.set_ylim(g_lo, g_hi)
    visible = c.frequency_hz[np.isfinite(c.frequency_hz) & np.isfinite(c.speed) & (c.speed <= v_top)]
    ax_f.set_ylim(0.0, 1.08 * visible.max() if visible.size else 1.0)
    ax_f.set_xlim(0.0, v_top)
    status = []
    f = analysis.flutter
    if f is not None and f.speed_m_s > 0:
        for ax, y in ((ax_g, g_flutter), (ax_f, f.frequency_hz)):
            ax.plot([f.speed_m_s], [y], "o", ms=10, mfc="none", mec=_FLUTTER_COLOUR, mew=2.2,
                    label="flutter" if ax is ax_g else None, zorder=5)
        ax_g.annotate(f"flutter, mode {f.mode}\nV = {f.speed_m_s:.1f} m/s\n"
                      f"{mach_text(analysis.mach(f.speed_m_s))}\nf = {f.frequency_hz:.2f} Hz",
                      (f.speed_m_s, g_flutter), textcoords="offset points", ha="right",
                      xytext=(-18, 36 if g_flutter < g_lo + 0.6 * (g_hi - g_lo) else -70),
                      color=_FLUTTER_COLOUR, fontsize=10,
                      arrowprops={"arrowstyle": "-", "color": _FLUTTER_COLOUR},
                      bbox={"boxstyle": "round", "fc": "white", "ec": _FLUTTER_COLOUR, "alpha": 0.9})
        status.append(f"flutter {f.speed_m_s:.1f} m/s ({mach_text(analysis.mach(f.speed_m_s))}), "
                      f"{f.frequency_hz:.2f} Hz (mode {f.mode}" + (", hump)" if f.hump else ")"))
    else:
        below = "" if f is not None else f" below {analysis.wing.analysis.max_speed:g} m/s"
        status.append("no flutter" + below)
    d = analysis.divergence
    if d is not None and d.speed_m_s <= v_top:
        for ax in (ax_g, ax_f):
            ax.axvline(d.speed_m_s, color=_DIV_COLOUR, ls="--", lw=1.6,
                       label=f"divergence (static) {d.speed_m_s:.1f} m/s" if ax is ax_g else None)
        status.append(f"divergence {d.speed_m_s:.1f} m/s ({mach_text(analysis.mach(d.speed_m_s))})")
    else:
        status.append("no divergence" if d is None else f"divergence {d.speed_m_s:.4g} m/s (beyond the plot)")
    for k, m in enumerate(near_neutral(analysis.margins, analysis.neutral_damping)):
        ax_g.plot([m.speed_m_s], [m.damping], "v", ms=9, mfc="none", mec="black", mew=1.5, zorder=6,
                  label=f"least stable, within {NEAR_NEUTRAL:g} of instability" if k == 0 else None)
        ax_g.annotate(f"mode {m.mode}: g = {m.damping:.2g}", (m.speed_m_s, m.damping),
                      textcoords="offset points", xytext=(8, -14), fontsize=9)
    _mach_scale(ax_g, analysis.speed_of_sound_m_s, v_top, "x",
                (analysis.wing.aero.model, analysis.wing.flow.mach))
    method = {"vg": "V-g", "pk": "p-k"}.get(c.method, c.method)
    fig.suptitle(f"{plot_text(analysis.wing.name)} — {method} flutter analysis", fontsize=13)
    ax_g.set_title("\n".join(status), fontsize=10.5)
    ax_g.set_ylabel("damping g (required structural damping)" if c.method == "vg"
                    else "damping g = 2 Re p / Im p" + (f" (with g_s = {g_s:g})" if g_s else ""))
    ax_f.set_ylabel("frequency (Hz)")
    ax_f.set_xlabel("speed V (m/s)")
    for ax in (ax_g, ax_f):
        ax.grid(True, alpha=0.35)
    ax_g.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    _footnote(fig, [n.text for n in analysis.notes])
    _save(fig, path)
    return fig


# ----------------------------------------------------------------------------- parameter studies

def _series(result: StudyResult, key: str) -> np.ndarray:
    return np.array([np.nan if getattr(p, key) is None else getattr(p, key) for p in result.points], float)


def _speed_top(*series: np.ndarray) -> float:
    finite = np.concatenate([s[np.isfinite(s)] for s in series])
    if not finite.size:
        return 1.0
    return 1.08 * finite[finite <= SPEED_CAP * float(np.median(finite))].max()


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(first, last) index of every run of True in ``mask``."""
    runs, start = [], None
    for i, m in enumerate(mask):
        if m and start is None:
            start = i
        if not m and start is not None:
            runs.append((start, i - 1))
            start = None
    if start is not None:
        runs.append((start, len(mask) - 1))
    return runs


def _band_edges(x: np.ndarray, first: int, last: int) -> tuple[float, float]:
    """Half-way to the neighbouring points (half a step beyond the ends)."""
    step = float(np.median(np.abs(np.diff(x)))) if len(x) > 1 else 1.0
    lo = 0.5 * (x[first] + x[first - 1]) if first > 0 else x[first] - 0.5 * step
    hi = 0.5 * (x[last] + x[last + 1]) if last < len(x) - 1 else x[last] + 0.5 * step
    return lo, hi


def default_xlabel(result: StudyResult) -> str:
    """Axis label for a study's parameter (with the damaged plies of a damage study)."""
    s = getattr(result.study, "site", None)
    where = "" if s is None else (f", element{'s' if len(s.elements) > 1 else ''} "
                                  f"{format_int_list(s.elements)} {s.skin} plies {format_int_list(s.plies)}")
    return result.study.parameter + where


def sweep_plot(result: StudyResult, path: str | os.PathLike, xlabel: str | None = None,
               aero: tuple[str, float] = ("strip", 0.0)) -> Figure:
    """Write divergence and flutter speeds against the study's parameter to ``path`` (PNG,
    SVG or PDF by its suffix); ``aero``: the wing's aerodynamic model and the Mach number
    it is computed at, for the Mach scale.
    Missing speeds are gaps; where divergence is eliminated (none, or none below the top of
    the speed axis) the parameter range is shaded; flutter markers are coloured by mode.
    ``xlabel`` defaults to :func:`default_xlabel`. Returns the figure."""
    with rc_context(_STYLE):
        return _sweep_plot(result, path, xlabel, aero)


def _sweep_plot(result: StudyResult, path: str | os.PathLike, xlabel: str | None,
                aero: tuple[str, float]) -> Figure:
    if not result.points:
        raise ValueError("the study has no points to plot")
    x = np.array([result.display_value(p) for p in result.points])
    vd, vf = _series(result, "divergence_speed_m_s"), _series(result, "flutter_speed_m_s")
    modes = [p.flutter_mode for p in result.points]
    top = _speed_top(vd, vf)
    fig = _figure(6.5)
    ax = fig.subplots()
    eliminated = ~(vd <= top)                          # None (NaN) or beyond the axis
    label = ("divergence eliminated" if np.isnan(vd[eliminated]).all()
             else f"divergence eliminated (none below {top:.0f} m/s)")
    for k, (a, b) in enumerate(_runs(eliminated)):
        lo, hi = _band_edges(x, a, b)
        ax.axvspan(lo, hi, color=_BAND_COLOUR, alpha=0.18, lw=0, label=label if k == 0 else None)
    marker = "o" if len(x) <= 40 else None
    ax.plot(x, np.where(eliminated, np.nan, vd), color=_DIV_COLOUR, lw=2.0, marker=marker, ms=4,
            label="divergence speed")
    switches = np.flatnonzero(result.mode_switches)
    if np.isfinite(vf).any():                     # no line across a switch of the critical branch
        xs, ys = np.insert(x, switches, np.nan), np.insert(vf, switches, np.nan)
        ax.plot(xs, ys, color=_FLUTTER_COLOUR, lw=2.0, label="flutter speed")
    for k, i in enumerate(switches):
        ax.axvline(0.5 * (x[i - 1] + x[i]), color="#555555", ls=(0, (1, 2)), lw=1.2,
                   label="critical branch switches" if k == 0 else None)
    hump = np.array([p.margin_speed_m_s if p.near_neutral and p.margin_speed_m_s is not None
                     else np.nan for p in result.points], float)
    near = np.isfinite(hump)
    if near.any():
        ax.plot(x[near], hump[near], ls="none", marker="v", ms=7, mfc="none", mec="black", mew=1.3,
                label=f"near-neutral hump (within {NEAR_NEUTRAL:g} of instability)")
    limit = result.flutter_limit_m_s
    if limit is not None and limit < top:
        ax.axhline(limit, color="grey", ls=":", lw=1.3, label=f"flutter searched up to {limit:g} m/s")
    for m in sorted({m for m in modes if m is not None}):
        sel = np.array([mm == m for mm in modes])
        ax.plot(x[sel], vf[sel], ls="none", marker="o", ms=4 if len(x) > 40 else 6,
                color=_MODE_COLOURS[(m - 1) % len(_MODE_COLOURS)], label=f"flutter in mode {m}")
    ax.set_ylim(0.0, top)
    ax.set_xlim(*_band_edges(x, 0, len(x) - 1) if len(x) > 1 else (x[0] - 1, x[0] + 1))
    if result.study.is_angle and len(x) > 1 and x.max() - x.min() >= 60:
        span = x.max() - x.min()
        ax.set_xticks(np.arange(math.ceil(x.min() / 15) * 15, x.max() + 1e-9, 30 if span > 120 else 15))
    ax.set_xlabel(xlabel or default_xlabel(result))
    ax.set_ylabel("speed (m/s)")
    ax.set_title(f"{plot_text(result.wing_name)} — {result.study.title}")
    ax.grid(True, alpha=0.35)
    sound = next((p.speed_of_sound_m_s for p in result.points if p.speed_of_sound_m_s), None)
    if sound is not None:
        _mach_scale(ax, sound, top, "y", aero)
    ax.legend(loc="upper left", bbox_to_anchor=(1.1 if sound else 1.01, 1.0), frameon=False)
    if np.isnan(vf).all():
        below = "" if limit is None else f" below {limit:g} m/s"
        ax.text(0.02, 0.97, f"no flutter{below} at any point", transform=ax.transAxes, va="top",
                color=_FLUTTER_COLOUR, bbox={"boxstyle": "round", "fc": "white", "ec": _FLUTTER_COLOUR})
    _save(fig, path)
    return fig


# ----------------------------------------------------------------------------- GUI images

BRANCH_COLOURS = ("#1f77b4", "#2ca02c", "#9467bd", "#8c564b", "#17becf", "#bcbd22",
                  "#7f7f7f", "#e377c2", "#ff7f0e", "#393b79",
                  "#000075", "#469990", "#808000", "#9a6324", "#f032e6", "#42d4f4",
                  "#911eb4", "#7cb518", "#a9a9a9", "#3cb44b")
"""Colours of the tracked branches, all distinct and none red (the flutter point's): the
first ten drawn solid, the next ten dashed; beyond twenty they repeat dotted."""
_BRANCH_STYLES = ("-", "--", ":")
FLUTTER_POINT_COLOR = (214, 39, 40)
"""RGB of the flutter-point marker on the V-g and V-f plots (no branch uses it)."""
DIVERGENCE_LINE_COLOR = (31, 78, 156)
"""RGB of the divergence-speed line on the V-g and V-f plots."""
PLOT_PX = (690, 560)
"""(width, height) [px] of the viewer's V-g and V-f images (drawn at twice the size the
panel shows them, so that they stay sharp)."""
PLOT_AXES = (0.15, 0.32, 0.82, 0.62)
"""(left, bottom, width, height) of the plot area in the V-g and V-f images, as fractions
(the tracked branches' legend sits below it)."""
LARGE_PLOT_PX = (1100, 820)
"""(width, height) [px] of the large V-g / V-f figure shown over the 3-D view."""


def branch_style(i: int) -> tuple[str, str]:
    """(colour, line style) of 0-based branch ``i``."""
    n = len(BRANCH_COLOURS)
    return BRANCH_COLOURS[i % n], _BRANCH_STYLES[min(i // 10, 2) if i < n else 2]


def plot_speed_limit(curves, wing: Wing) -> float:
    """Largest speed [m/s] on the plots: the searched range, or the curves' if less."""
    finite = curves.speed[np.isfinite(curves.speed)]
    return float(min(wing.analysis.max_speed, finite.max() if finite.size else 1.0))


def _rgb(c) -> np.ndarray:
    return np.asarray(c, float) / 255


def _branches_on(ax, curves, kind: str, flutter, divergence_m_s: float | None, v_max: float,
                 speed: float | None, fonts: dict) -> None:
    """Draw the V-g (``kind`` "g") or V-f ("f") branches, the flutter point, the divergence
    speed and the speed of the tracked-modes table on ``ax``."""
    values = curves.damping if kind == "g" else curves.frequency_hz
    for i in range(values.shape[0]):
        colour, style = branch_style(i)
        ax.plot(curves.speed[i], values[i], lw=1.5, color=colour, ls=style, label=f"{i + 1}")
    inside = (curves.speed <= v_max) & np.isfinite(values)
    if kind == "g":
        ax.axhline(0.0, color="0.55", lw=0.8)
        lo = max(float(values[inside].min()), -1.0) if inside.any() else -1.0
        hi = min(float(values[inside].max()), 1.0) if inside.any() else 1.0
        pad = 0.06 * ((hi - lo) or 1.0)
        ax.set_ylim(min(lo, 0.0) - pad, max(hi, 0.0) + pad)
    else:
        ax.set_ylim(0.0, 1.1 * float(values[inside].max()) if inside.any() else 1.0)
    ax.set_xlim(0.0, v_max)
    if speed is not None:
        ax.axvline(speed, color="0.45", lw=0.9, ls=(0, (1, 2)))
    if divergence_m_s is not None and divergence_m_s <= v_max:
        ax.axvline(divergence_m_s, color=_rgb(DIVERGENCE_LINE_COLOR), lw=1.6, ls="-.")
        right = divergence_m_s > 0.75 * v_max
        ax.annotate(f"V_d {divergence_m_s:.0f} m/s", (divergence_m_s, 1.0),
                    xycoords=("data", "axes fraction"), xytext=(-5 if right else 5, -4),
                    textcoords="offset points", ha="right" if right else "left", va="top",
                    color=_rgb(DIVERGENCE_LINE_COLOR), fontsize=fonts["note"],
                    bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": "none", "alpha": 0.85})
    if flutter is not None:
        y = 0.0 if kind == "g" else flutter.frequency_hz
        ax.plot([flutter.speed_m_s], [y], "o", ms=fonts["marker"], zorder=5,
                color=_rgb(FLUTTER_POINT_COLOR))
        right = flutter.speed_m_s > 0.6 * v_max                  # the label stays inside
        ax.annotate(f"V_f {flutter.speed_m_s:.0f} m/s", (flutter.speed_m_s, y),
                    xytext=(-8 if right else 8, 8), textcoords="offset points",
                    ha="right" if right else "left", fontsize=fonts["note"], zorder=6,
                    color="0.1",
                    bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": "none", "alpha": 0.85})
    ax.set_ylabel("damping g" if kind == "g" else "frequency f [Hz]", fontsize=fonts["label"])
    ax.tick_params(labelsize=fonts["tick"])
    ax.grid(True, lw=0.4, alpha=0.6)


def _image(fig: Figure) -> np.ndarray:
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3].copy()


def flutter_plot(curves, flutter, kind: str, *, v_max: float, speed: float | None = None,
                 divergence_m_s: float | None = None,
                 size: tuple[int, int] = PLOT_PX) -> np.ndarray:
    """A V-g (``kind`` "g") or V-f ("f") plot as an RGB image (h, w, 3) uint8: each tracked
    branch in its own k order (so turning branches draw right) in its own colour and style
    (:func:`branch_style`), the flutter point as a red dot, the divergence speed as a
    dash-dot line, ``speed`` as a dotted line; the plot area is PLOT_AXES of the image for
    0..``v_max``, the branches' legend below it; |g| clipped at 1; every label inside."""
    if kind not in ("g", "f"):
        raise ValueError(f"kind must be 'g' or 'f', not {kind!r}")
    fonts = {"tick": 13, "label": 14, "note": 13, "legend": 12, "marker": 11}
    fig = Figure(figsize=(size[0] / 100, size[1] / 100), dpi=100)
    ax = fig.add_axes(PLOT_AXES)
    _branches_on(ax, curves, kind, flutter, divergence_m_s, v_max, speed, fonts)
    ax.set_xlabel("speed V [m/s]", fontsize=fonts["label"])
    n = curves.speed.shape[0]
    fig.legend(*ax.get_legend_handles_labels(), loc="lower center", ncol=min(n, 8),
               fontsize=fonts["legend"], title="tracked mode", title_fontsize=fonts["legend"],
               frameon=False, handlelength=1.8, columnspacing=1.0, borderaxespad=0.3)
    return _image(fig)


def flutter_figure(curves, flutter, *, v_max: float, speed: float | None = None,
                   divergence_m_s: float | None = None, title: str = "",
                   size: tuple[int, int] = LARGE_PLOT_PX) -> np.ndarray:
    """The V-g and V-f plots one above the other, large (RGB image (h, w, 3) uint8), with
    the branches' legend at the right: the viewer shows it over the 3-D view."""
    fonts = {"tick": 12, "label": 13, "note": 12, "legend": 11, "marker": 10}
    fig = Figure(figsize=(size[0] / 100, size[1] / 100), dpi=100, layout="constrained")
    ax_g, ax_f = fig.subplots(2, 1, sharex=True)
    for ax, kind in ((ax_g, "g"), (ax_f, "f")):
        _branches_on(ax, curves, kind, flutter, divergence_m_s, v_max, speed, fonts)
    ax_f.set_xlabel("speed V [m/s]", fontsize=fonts["label"])
    if title:
        fig.suptitle(title, fontsize=14)
    fig.legend(*ax_g.get_legend_handles_labels(), loc="outside right upper",
               fontsize=fonts["legend"], title="tracked\nmode", title_fontsize=fonts["legend"],
               frameon=False, ncol=1 if curves.speed.shape[0] <= 16 else 2)
    return _image(fig)


def branch_at(speed: np.ndarray, values: np.ndarray, V: float) -> float:
    """``values`` of one tracked branch (p,) where its ``speed`` (p,) first passes ``V``,
    following the branch in its own order (its speed need not be monotonic); NaN if it
    never does."""
    speed, values = np.asarray(speed, float), np.asarray(values, float)
    a, b = speed[:-1], speed[1:]
    ok = np.isfinite(a) & np.isfinite(b) & np.isfinite(values[:-1]) & np.isfinite(values[1:])
    hit = np.flatnonzero(ok & (np.minimum(a, b) <= V) & (V <= np.maximum(a, b)))
    if hit.size == 0:
        return float("nan")
    j = hit[0]
    t = 0.0 if b[j] == a[j] else (V - a[j]) / (b[j] - a[j])
    return float(values[j] + t * (values[j + 1] - values[j]))


# ----------------------------------------------------------------------------- tailoring

def convergence_plot(result, path: str | os.PathLike) -> Figure:
    """Write the tailoring history to the PNG ``path``: the scan's objective along its common
    line (left), and the objective, V_d and V_f of every gradient run against its iterations
    (right), with the initial design and the scan's best marked. Returns the figure."""
    with rc_context(_STYLE):
        return _convergence_plot(result, path)


def _convergence_plot(result, path) -> Figure:
    problem = result.problem
    top = problem.top
    fig = _figure(5.5)
    scan_ax, run_ax = fig.subplots(1, 2, width_ratios=(1.0, 1.3))
    line = result.line
    if line:
        t = result.line_values
        scan_ax.plot(t, [p.objective_m_s for p in line], color="#444444", lw=2.6, alpha=0.55,
                     marker="o" if len(line) <= 40 else None, ms=3, label="objective", zorder=1)
        scan_ax.plot(t, [np.nan if p.divergence_m_s is None else p.divergence_m_s for p in line],
                     color=_DIV_COLOUR, lw=1.0, alpha=0.7, label="divergence speed")
        scan_ax.plot(t, [np.nan if p.flutter_m_s is None else p.flutter_m_s for p in line],
                     color=_FLUTTER_COLOUR, lw=1.0, alpha=0.7, label="flutter speed")
    scan_ax.axhline(result.best.objective_m_s, color="#2e8b57", ls="--", lw=1.2,
                    label=f"optimised {result.best.objective_m_s:.2f} m/s")
    scan_ax.set_ylim(0.0, top * 1.02)
    scan_ax.set_xlabel(result.line_label)
    scan_ax.set_ylabel("speed (m/s)")
    scan_ax.set_title("global stage: the scan")
    scan_ax.grid(True, alpha=0.35)
    scan_ax.legend(loc="lower right", frameon=False)
    best_scan = max(result.scan, key=lambda p: (p.feasible, p.objective_m_s)).objective_m_s
    low = min([result.initial.objective_m_s, best_scan]
              + [it.objective_m_s for r in result.runs for it in r.history] + [top])
    for k, run in enumerate(result.runs):
        colour = _MODE_COLOURS[k % len(_MODE_COLOURS)]
        its = [0] + [it.iteration for it in run.history]
        obj = [run.first.objective_m_s] + [it.objective_m_s for it in run.history]
        best = result.best_run == k
        run_ax.plot(its, obj, color=colour, lw=2.4 if best else 1.4, marker="o", ms=4,
                    label=f"run {k + 1}: {obj[-1]:.2f} m/s" + (" (best)" if best else ""))
    run_ax.axhline(result.initial.objective_m_s, color="grey", ls=":", lw=1.2,
                   label=f"initial design {result.initial.objective_m_s:.2f} m/s")
    run_ax.axhline(best_scan, color="#444444", ls="--", lw=1.2,
                   label=f"scan's best {best_scan:.2f} m/s")
    b = result.best.objective_m_s
    pad = max(0.02 * b, 1.0)
    run_ax.set_ylim(max(0.0, min(low, b) - pad), max(b, best_scan) + pad)
    run_ax.set_xlabel("SLSQP iteration")
    run_ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    run_ax.set_ylabel({"min-speed": "min(V_d, V_f)", "flutter-speed": "V_f",
                       "divergence-speed": "V_d"}[problem.objective] + " (m/s)")
    run_ax.set_title("gradient stage: every start")
    run_ax.grid(True, alpha=0.35)
    run_ax.legend(loc="lower right", frameon=False)
    fig.suptitle(f"{problem.space.wing.name} — tailoring over {problem.space.n} variable"
                 f"{'s' if problem.space.n != 1 else ''}: {b:.2f} m/s")
    _save(fig, path)
    return fig



# ----------------------------------------------------------------------------- tolerance and robustness

TOLERANCE_CMAP = "RdBu"
"""The tolerance heat map's diverging colour map: red where a lost ply lowers min(V_d, V_f),
blue where it raises it, white at no change."""


def tolerance_plot(m, path: str | os.PathLike) -> Figure:
    """Write the heat maps of a damage-tolerance map (:class:`~solver.studies.tolerance.
    ToleranceMap`) to ``path``: one panel per laminate, element across and ply down (ply 1,
    the outermost, on top), coloured by the change of min(V_d, V_f) [%] on a diverging map
    centred on zero (one scale for every panel); the worst site is circled. Returns the
    figure."""
    with rc_context(_STYLE):
        return _tolerance_plot(m, path)


def _tolerance_plot(m, path) -> Figure:
    from matplotlib.colors import CenteredNorm

    skins = m.skins
    grids = [m.grid(s) for s in skins]
    change = [-100.0 * g for _, g in grids]
    half = max(float(np.nanmax(np.abs(np.concatenate([c.ravel() for c in change])))), 1e-9)
    norm = CenteredNorm(0.0, half)
    fig = _figure(1.2 + 3.6 * len(skins) if len(skins) > 1 else 5.0)
    axes = fig.subplots(len(skins), 1, squeeze=False)[:, 0]
    worst = m.worst(1)[0].site
    images = []
    for ax, skin, (elements, _), c in zip(axes, skins, grids, change):
        images.append(ax.imshow(np.ma.masked_invalid(c.T), cmap=TOLERANCE_CMAP, norm=norm,
                                aspect="auto", interpolation="nearest"))
        ax.set_xticks(range(len(elements)), [str(e) for e in elements])
        plies = c.shape[1]
        ax.set_yticks(range(plies), [str(p) for p in range(1, plies + 1)])
        if len(elements) > 30:
            ax.xaxis.set_major_locator(MaxNLocator(15, integer=True))
        if plies > 20:
            ax.yaxis.set_major_locator(MaxNLocator(12, integer=True))
        ax.set_xlabel("element")
        name = f"{skin} cover" if skin in ("top", "bottom") else f"web {skin[3:]}"
        ax.set_ylabel(f"{name}: ply")
        if worst.skin == skin:
            ax.plot(elements.index(worst.element), worst.ply - 1, marker="o", ms=14, mfc="none",
                    mec="black", mew=1.6, ls="none", label=f"worst: {worst}")
            ax.legend(loc="lower right", fontsize=9, framealpha=0.9)
    bar = fig.colorbar(images[0], ax=list(axes), shrink=0.9)
    bar.set_label("change of min(V_d, V_f) (%)")
    axes[0].set_title(f"{plot_text(m.wing_name)} — damage tolerance, each ply {m.fraction:.0%} "
                      f"lost (intact {m.intact_speed_m_s:.1f} m/s)")
    _save(fig, path)
    return fig


def robust_plot(r, path: str | os.PathLike, below: tuple[float, ...] = ()) -> Figure:
    """Write the histograms of a Monte Carlo (:class:`~solver.studies.robust.Robustness`) to
    ``path``: V_d and V_f side by side, the nominal speed and the 5 % / 95 % quantiles marked,
    the ``below`` speeds as dashed lines; samples with none in range are counted in the
    title. Returns the figure."""
    with rc_context(_STYLE):
        return _robust_plot(r, path, below)


def _robust_plot(r, path, below) -> Figure:
    fig = _figure(4.8)
    axes = fig.subplots(1, 2)
    for ax, label, d, nominal, colour in (
            (axes[0], "divergence speed", r.divergence, r.nominal.divergence_speed_m_s, _DIV_COLOUR),
            (axes[1], "flutter speed", r.flutter, r.nominal.flutter_speed_m_s, _FLUTTER_COLOUR)):
        v = d.speeds[np.isfinite(d.speeds)]
        if v.size:
            ax.hist(v, bins=min(40, max(5, int(np.sqrt(v.size)))), color=colour, alpha=0.75)
        else:
            ax.text(0.5, 0.5, f"none below {r.top_m_s:g} m/s", transform=ax.transAxes,
                    ha="center", color=colour)
        if nominal is not None:
            ax.axvline(nominal, color="black", lw=1.6, label=f"nominal {nominal:.1f} m/s")
        for q, ls in ((0.05, ":"), (0.95, ":")):
            x = d.quantile(q)
            if x is not None:
                ax.axvline(x, color="#555555", ls=ls, lw=1.3, label=f"{q:.0%} quantile {x:.1f} m/s")
        for s in below:
            ax.axvline(s, color="#c47a00", ls="--", lw=1.3, label=f"P(< {s:g} m/s) = {d.below(s):.3f}")
        beyond = f", {d.beyond_range} beyond {r.top_m_s:g} m/s" if d.beyond_range else ""
        ax.set_title(f"{label} ({len(d.speeds)} samples{beyond})")
        ax.set_xlabel("speed (m/s)")
        ax.set_ylabel("samples")
        ax.yaxis.set_major_locator(MaxNLocator(integer=True))
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper left", fontsize=8, frameon=False)
    s = r.scatter
    thick = f", thickness σ {s.thickness_sigma:g} (log)" if s.thickness_sigma else ""
    fig.suptitle(f"{plot_text(r.wing_name)} — ply misalignment σ {math.degrees(s.angle_sigma):g}°"
                 f"{thick}, seed {s.seed}")
    _save(fig, path)
    return fig
