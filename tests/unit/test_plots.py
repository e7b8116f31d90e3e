"""wingviz.plots: what the V-g and sweep plots show, and that they are written as PNG."""
from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from solver.analysis import analyze
from solver.io.wingfile import load_wing
from solver.model import AnalysisOptions
from solver.studies.study import (
    DamageLevel,
    DamageSite,
    PlyRotation,
    StudyPoint,
    StudyResult,
    SweepAngle,
    run_study,
)
from wingviz.plots import G_LIMIT, default_xlabel, sweep_plot, vg_plot

SAMPLES = Path(__file__).resolve().parents[2] / "sample_wings"
PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def goland():
    return analyze(load_wing(SAMPLES / "goland.toml"))


def _png(path: Path) -> None:
    data = path.read_bytes()
    assert data[:8] == PNG and len(data) > 20_000


def _labels(ax) -> list[str]:
    return [h.get_label() for h in ax.get_legend().legend_handles]


def test_vg_plot_shows_every_branch_the_flutter_point_and_divergence(goland, tmp_path):
    fig = vg_plot(goland, tmp_path / "vg.png")
    _png(tmp_path / "vg.png")
    ax_g, ax_f = fig.axes
    m = goland.solution.curves.speed.shape[0]
    labels = _labels(ax_g)
    assert [f"mode {j + 1}" for j in range(m)] == labels[:m]
    assert "flutter" in labels
    assert any(lab.startswith("divergence (static) 252") for lab in labels)
    lo, hi = ax_g.get_ylim()
    assert -G_LIMIT <= lo < 0 < hi <= G_LIMIT
    v_f, v_d = goland.flutter.speed_m_s, goland.divergence.speed_m_s
    assert ax_f.get_xlim()[1] > v_d > v_f
    marks = [ln for ln in ax_f.get_lines() if ln.get_marker() == "o"]
    assert marks and marks[0].get_xdata()[0] == v_f and marks[0].get_ydata()[0] == goland.flutter.frequency_hz
    assert "137.0 m/s" in ax_g.get_title()


@pytest.mark.parametrize("method, threshold", [("vg", 0.03), ("pk", 0.0)])
def test_vg_plot_with_structural_damping(method, threshold, tmp_path):
    """V-g flutters where g reaches g_s (drawn); p-k damping includes g_s: flutter at g = 0."""
    wing = load_wing(SAMPLES / "goland.toml")
    a = analyze(wing, AnalysisOptions(method=method, structural_damping=0.03))
    fig = vg_plot(a, tmp_path / "gs.png")
    _png(tmp_path / "gs.png")
    ax_g = fig.axes[0]
    assert ("g_s = 0.03" in _labels(ax_g)) == (method == "vg")
    assert {"vg": "V-g", "pk": "p-k"}[method] in fig.get_suptitle()
    flutter = [ln for ln in ax_g.get_lines() if ln.get_label() == "flutter"]
    assert flutter[0].get_xdata()[0] == a.flutter.speed_m_s
    assert flutter[0].get_ydata()[0] == threshold


def test_vg_plot_refuses_an_analysis_without_curves(goland, tmp_path):
    with pytest.raises(ValueError, match="no flutter curves"):
        vg_plot(replace(goland, solution=None), tmp_path / "none.png")
    assert not (tmp_path / "none.png").exists()


def _study():
    """Ply rotation 0..100 deg in 10s: divergence eliminated at 40-60 deg (none) and beyond
    any sensible axis at 70 deg; flutter missing at 0-10 deg, a mode switch at 50 deg."""
    vd = [300, 320, 400, 700, None, None, None, 5e9, 500, 350, 300]
    vf = [None, None, 600, 620, 640, 500, 480, 470, 460, 455, 450]
    pts = tuple(StudyPoint(math.radians(10 * i), d, f, None if f is None else 20.0,
                           None if f is None else (4 if i < 5 else 2), ())
                for i, (d, f) in enumerate(zip(vd, vf)))
    return StudyResult(PlyRotation(), "test wing", pts, 1000.0)


def test_sweep_plot_gaps_bands_and_modes(tmp_path):
    fig = sweep_plot(_study(), tmp_path / "s.png")
    _png(tmp_path / "s.png")
    ax = fig.axes[0]
    div = next(ln for ln in ax.get_lines() if ln.get_label() == "divergence speed")
    y = np.asarray(div.get_ydata(), float)
    assert np.isnan(y[4:8]).all() and np.isfinite(y[:4]).all()        # None (and 5e9) drawn as a gap
    top = ax.get_ylim()[1]
    assert 700 < top < 5e9                                             # not flattened by 5e9
    bands = [p for p in ax.patches if p.get_label() == "divergence eliminated (none below "
             f"{top:.0f} m/s)"]
    assert len(bands) == 1
    x0, x1 = bands[0].get_x(), bands[0].get_x() + bands[0].get_width()
    assert (x0, x1) == pytest.approx((35.0, 75.0))                     # 40-70 deg, half a step out
    labels = _labels(ax)
    assert {"flutter in mode 2", "flutter in mode 4", "flutter speed", "divergence speed"} <= set(labels)
    assert ax.get_xlim() == pytest.approx((-5.0, 105.0))


@pytest.mark.parametrize("aero, edges, label", [
    (("strip", 0.0), [0.3], "above Mach 0.3: incompressible strip theory leaves out compressibility"),
    (("strip", 0.5), [0.2, 0.8], "outside Mach 0.2 and 0.8: strip theory at Mach 0.5 leaves out "
                                 "compressibility"),
    (("dlm", 0.8), [0.5], "below Mach 0.5: dlm at Mach 0.8 leaves out compressibility"),
])
def test_the_mach_scale_marks_where_the_aerodynamics_hold(tmp_path, aero, edges, label):
    """The dashed lines are the edges of the band of Mach numbers within 0.3 of the one the
    aerodynamics are computed at (the validity rule), not a fixed Mach 0.3."""
    a = 340.0
    pts = tuple(StudyPoint(math.radians(10 * i), 300.0 + 10 * i, 330.0, 20.0, 2, (),
                           speed_of_sound_m_s=a) for i in range(3))
    ax = sweep_plot(StudyResult(PlyRotation(), "w", pts, 1000.0), tmp_path / "m.png", aero=aero).axes[0]
    dashed = sorted(ln.get_ydata()[0] / a for ln in ax.get_lines() if ln.get_linestyle() == "--")
    assert dashed == pytest.approx(edges)
    assert label in _labels(ax)


def test_sweep_plot_without_flutter_says_so(tmp_path):
    pts = tuple(StudyPoint(f, 300.0 - 100 * f, None, None, None, ()) for f in (0.0, 0.5, 1.0))
    result = StudyResult(DamageLevel(DamageSite((5,), "top", (1, 2, 3))), "box", pts, 800.0)
    fig = sweep_plot(result, tmp_path / "d.png")
    ax = fig.axes[0]
    assert any("no flutter below 800 m/s" in t.get_text() for t in ax.texts)
    assert "flutter speed" not in _labels(ax)
    assert ax.get_xlabel() == default_xlabel(result) == "fraction of stiffness lost, element 5 top plies 1-3"


def test_sweep_plot_of_a_real_study(tmp_path):
    wing = load_wing(SAMPLES / "box_beam_ud.toml")
    result = run_study(wing, SweepAngle(), [math.radians(d) for d in (-30, 0, 30)])
    fig = sweep_plot(result, tmp_path / "real.png", xlabel="sweep (deg)")
    _png(tmp_path / "real.png")
    ax = fig.axes[0]
    assert ax.get_xlabel() == "sweep (deg)"
    lines = {ln.get_label(): ln for ln in ax.get_lines()}
    vd = np.array([np.nan if p.divergence_speed_m_s is None else p.divergence_speed_m_s
                   for p in result.points])
    vf = np.array([p.flutter_speed_m_s for p in result.points], float)
    for label, expected in (("divergence speed", vd), ("flutter speed", vf)):
        np.testing.assert_allclose(lines[label].get_xdata(), [-30.0, 0.0, 30.0])
        np.testing.assert_allclose(lines[label].get_ydata(), expected)     # NaN where none
    # aft sweep (30 deg) has no divergence: its point lies in the shaded band
    assert vd[0] < vd[1] and np.isnan(vd[2])
    (band,) = [p for p in ax.patches if p.get_label() == "divergence eliminated"]
    assert band.get_x() < 30.0 < band.get_x() + band.get_width() and band.get_x() > 0.0


def test_convergence_plot_shows_the_scan_and_every_run(tmp_path):
    from solver.design import DesignSpace, Problem, optimize, rotation
    from wingviz.plots import convergence_plot

    wing = load_wing(SAMPLES / "plate_pm45_n1.toml")
    result = optimize(Problem(DesignSpace(wing, (rotation(wing),)), "flutter-speed"),
                      scan_step=math.radians(20.0), starts=2)
    fig = convergence_plot(result, tmp_path / "c.png")
    _png(tmp_path / "c.png")
    scan_ax, run_ax = fig.axes
    assert scan_ax.get_xlabel() == "common rotation of the plies (deg)"
    assert list(scan_ax.get_lines()[0].get_xdata()) == pytest.approx(list(range(0, 181, 20)))
    labels = _labels(run_ax)
    assert labels[0].startswith("run 1: ") and labels[1].startswith("run 2: ")
    assert any(lab.endswith("(best)") for lab in labels)
    assert any(lab.startswith("scan's best") for lab in labels)
    assert fig.get_suptitle().endswith(f"{result.best.objective_m_s:.2f} m/s")


def test_the_tolerance_heat_map_is_centred_on_zero_change(tmp_path):
    from solver.studies.tolerance import tolerance_map
    from wingviz.plots import TOLERANCE_CMAP, tolerance_plot

    m = tolerance_map(load_wing(SAMPLES / "box_beam_ud.toml"), elements=[1, 6])
    out = tmp_path / "map.png"
    fig = tolerance_plot(m, out)
    assert out.read_bytes()[:8] == PNG
    images = [ax.images[0] for ax in fig.axes if ax.images]
    assert len(images) == 2                                   # one panel per cover
    for image, skin in zip(images, ("top", "bottom")):
        norm = image.norm
        assert norm.vmin == -norm.vmax and image.get_cmap().name == TOLERANCE_CMAP
        assert norm.vmax == pytest.approx(100 * max(r.loss for r in m.sites))
        data = image.get_array()
        assert data.shape == (10, 2)                          # ply down, element across
        assert data[0, 0] == pytest.approx(-100 * m.grid(skin)[1][0, 0])   # a loss is red


def test_the_robustness_histograms(tmp_path):
    from solver.studies.robust import PlyScatter, robustness
    from wingviz.plots import robust_plot

    r = robustness(load_wing(SAMPLES / "box_beam_ud.toml"), PlyScatter(math.radians(1)), 12)
    out = tmp_path / "mc.png"
    fig = robust_plot(r, out, below=(240.0,))
    assert out.read_bytes()[:8] == PNG
    titles = [ax.get_title() for ax in fig.axes]
    assert titles == ["divergence speed (12 samples)", "flutter speed (12 samples)"]
    assert sum(p.get_height() for p in fig.axes[0].patches) == 12
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert any(label.startswith("nominal 246.3") for label in labels)
    assert any(label.startswith("P(< 240 m/s)") for label in labels)
