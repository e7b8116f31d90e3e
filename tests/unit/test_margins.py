"""Issue 11, item 1: every tracked branch's least-stable point, refined on the branch; the
near-neutral note; sweeps that flag switches of the critical branch and near-neutral humps."""
import json
import math

import numpy as np
import pytest
from rich.console import Console

from solver import AnalysisOptions, DamageLevel, DamageSite, analysis_json, run_study, study_json
from solver.analysis import Stages, analyze
from solver.io.wingfile import load_wing
from solver.stability import flutter as fl
from solver.stability import margins as mg
from wingviz.console import print_analysis
from wingviz.display import Summary
from wingviz.plots import sweep_plot, vg_plot
from wingviz.samples import find_sample
from wingviz.viewer.panels import flutter_summary

K0, G0 = 0.5, -0.003


def _single_mode(g_of_k):
    """One mode of 10 rad/s whose V-g damping is exactly g(k) (I + A = 1 + i g), as Q per
    unit dynamic pressure at ρ = 2, b_ref = 1."""
    def Q(k):
        k = np.atleast_1d(np.asarray(k, float))
        return (k**2 * 1j * g_of_k(k))[:, None, None]
    return np.array([10.0]), Q


def _hump(k):
    return G0 - 10.0 * np.log(k / K0) ** 2


@pytest.fixture(scope="module")
def original():
    """The default wing as first sized (the issue's reproducer), by V-g and by p-k."""
    w = load_wing(find_sample("builtup_fsw_original"))
    return {m: analyze(w, method=m) for m in ("vg", "pk")}


def test_the_least_stable_point_is_refined_between_grid_points():
    omega, Q = _single_mode(_hump)
    grid = np.geomspace(5, 0.02, 40)                 # 16 % steps: K0 lies between two points
    sol = fl.vg(omega, Q, 2.0, 1.0, v_max=1e4, k_grid=grid)
    assert sol.crossings == () and np.max(sol.curves.damping) < G0 - 1e-4   # the grid misses it
    (m,) = mg.vg_margins(omega, Q, 2.0, 1.0, sol, limit=1e4)
    assert m.mode == 1 and m.damping == pytest.approx(G0, abs=1e-12)
    assert m.reduced_frequency == pytest.approx(K0, rel=1e-6)
    assert m.speed_m_s == pytest.approx(10.0 / K0, rel=1e-6)        # V = ω b_ref / k
    assert mg.near_neutral((m,), 0.0) == [m] and mg.near_neutral((m,), -0.01) == []


def test_no_interior_maximum_gives_an_empty_margin_and_limit_cuts():
    omega, Q = _single_mode(lambda k: -0.01 * k)      # g rises monotonically as k falls
    sol = fl.vg(omega, Q, 2.0, 1.0, v_max=1e4, k_grid=np.geomspace(5, 0.02, 60))
    assert mg.vg_margins(omega, Q, 2.0, 1.0, sol, limit=1e4) == (mg.Margin(0),)
    omega, Q = _single_mode(_hump)
    sol = fl.vg(omega, Q, 2.0, 1.0, v_max=1e4, k_grid=np.geomspace(5, 0.02, 60))
    assert mg.vg_margins(omega, Q, 2.0, 1.0, sol, limit=0.9 * 10.0 / K0)[0].damping is None


def test_original_default_wing_branch_2_as_the_issue_states(original):
    """Branch 2 peaks at g = -0.0002 at 584 m/s (V-g; the 200-point grid reads -0.0009 at
    577 m/s) and at -0.0004 at 583 m/s by p-k."""
    vg, pk = original["vg"], original["pk"]
    m = vg.margins[1]
    assert m.mode == 2 and m.damping == pytest.approx(-0.000227, abs=5e-6)
    assert m.speed_m_s == pytest.approx(583.7, abs=0.5)
    # on the 200-point grid the solver used before its grid was coarsened: the same refined
    # point, from a grid maximum well below it
    w, stages = vg.wing, Stages()
    omega, Q, b_ref = vg.modes.frequencies_rad_s, stages.forces(w), stages.operator(w).b_ref
    k200 = fl.reduced_frequency_grid(omega, b_ref, w.analysis.max_speed, count=200)
    dense = fl.vg(omega, Q, w.flow.density, b_ref, v_max=w.analysis.max_speed, k_grid=k200)
    c = dense.curves
    j, i = mg.grid_maxima(dense, omega, vg.flutter.speed_m_s)
    (on_grid,) = i[j == 1]                            # branch 2's interior maximum on the grid
    assert c.damping[1, on_grid] == pytest.approx(-0.000905, abs=5e-6)
    assert c.damping[1, on_grid] < m.damping
    assert c.speed[1, on_grid] == pytest.approx(576.7, abs=0.5)
    again = mg.vg_margins(omega, Q, w.flow.density, b_ref, dense, vg.flutter.speed_m_s)[1]
    assert again.damping == pytest.approx(m.damping, abs=1e-9)
    assert again.speed_m_s == pytest.approx(m.speed_m_s, rel=1e-7)
    p = pk.margins[1]
    assert p.damping == pytest.approx(-0.000398, abs=5e-6) and p.speed_m_s == pytest.approx(583.7, abs=0.5)
    for a, level in ((vg, "g_s = 0"), (pk, "g = 0")):
        (note,) = a.notes_on("margin")
        assert note.startswith(f"margin: mode 2 comes within 0.01 of instability ({level}) below "
                               "the flutter speed without crossing it")
        assert "Mach 1.72, outside the theory" in note


def test_margins_json_contract(original):
    d = json.loads(json.dumps(analysis_json(original["vg"]), allow_nan=False))
    assert [m["mode"] for m in d["margins"]] == list(range(1, 13))       # one per tracked branch
    assert all(set(m) == {"mode", "least_damping", "speed_m_s"} for m in d["margins"])
    assert d["margins"][1]["least_damping"] == pytest.approx(-0.0002, abs=5e-5)
    assert d["margins"][1]["speed_m_s"] == pytest.approx(584.0, abs=1.0)
    assert d["margins"][0] == {"mode": 1, "least_damping": None, "speed_m_s": None}
    assert any(n.startswith("margin: mode 2") for n in d["notes"])


def test_margins_lie_below_the_critical_speed_and_on_their_branches(original):
    for a in original.values():
        c = a.flutter_curves
        for m in a.margins:
            if m.damping is None:
                continue
            assert m.speed_m_s < a.flutter.speed_m_s
            # refined: at least as high as every curve point near it on its branch (within
            # 20 m/s, and the two nearest whatever the grid's spacing)
            gap = np.where(np.isfinite(c.damping[m.branch]),
                           np.abs(c.speed[m.branch] - m.speed_m_s), np.inf)
            near = (gap < 20) | (gap <= np.sort(gap)[1])
            assert m.damping >= c.damping[m.branch][near].max() - 1e-9


def test_structural_damping_clears_the_note(original):
    w = load_wing(find_sample("builtup_fsw_original"))
    damped = analyze(w, structural_damping=0.02)
    assert damped.margins[1].damping == pytest.approx(original["vg"].margins[1].damping, abs=1e-4)
    assert damped.notes_on("margin") == []                  # 0.0202 from g_s: outside the margin


def test_every_branch_with_an_interior_maximum_gets_one(original):
    found = [m.mode for m in original["vg"].margins if m.damping is not None]
    assert found == [2, 3, 4, 6]


def test_damage_study_flags_the_switch_and_the_near_neutral_point(tmp_path):
    w = load_wing(find_sample("builtup_fsw_original"))
    result = run_study(w, DamageLevel(DamageSite((5,), "top", (3,))), [0.0, 0.1, 0.2])
    assert result.mode_switches == (False, True, False)
    points = study_json(result)["points"]
    assert [p["flutter_mode"] for p in points] == [4, 2, 2]
    assert [p["near_neutral"] for p in points] == [True, False, False]
    assert [p["flutter_hump"] for p in points] == [False, True, True]
    assert points[0]["margin"] == pytest.approx(0.000227, abs=5e-6) and points[0]["margin_mode"] == 2
    assert points[0]["margin_speed_m_s"] == pytest.approx(583.7, abs=0.5)
    fig = sweep_plot(result, tmp_path / "d.png")
    ax = fig.axes[0]
    lines = {ln.get_label(): ln for ln in ax.get_lines()}
    y = np.asarray(lines["flutter speed"].get_ydata(), float)
    assert np.isnan(y[1]) and len(y) == 4             # no line across the switch
    assert "critical branch switches" in lines
    near = lines["near-neutral hump (within 0.01 of instability)"]
    assert list(near.get_xdata()) == [0.0]
    assert near.get_ydata()[0] == pytest.approx(583.7, abs=0.5)


def test_margins_reach_console_viewer_editor_and_plot(original, tmp_path):
    a = original["vg"]
    console = Console(width=200, record=True)
    print_analysis(a, console)
    text = console.export_text()
    assert "Least-stable points (below V_f = 884.1 m/s)" in text
    assert "note: margin: mode 2 comes within 0.01 of instability" in text
    panel = flutter_summary(a)
    assert "Least stable: mode 2, g = -0.00023 at 583.7 m/s (Mach 1.72, outside the theory)" in panel
    assert "margin: mode 2 comes within" in panel
    s = Summary.of(a)
    assert s.near_neutral and s.margin_mode == 2
    assert s.margin_text() == "margin 0.00023: mode 2 at 583.7 m/s (Mach 1.72, outside the theory)"
    fig = vg_plot(a, tmp_path / "vg.png")
    labels = [ln.get_label() for ln in fig.axes[0].get_lines()]
    assert "least stable, within 0.01 of instability" in labels


def test_hump_peak_is_refined_even_between_grid_points():
    """The hump note's peak g: the refined maximum of the branch between its crossings (a
    hump narrower than the grid used to report g_s itself)."""
    omega, Q = _single_mode(lambda k: 0.004 - 10.0 * np.log(k / K0) ** 2)
    sol = fl.vg(omega, Q, 2.0, 1.0, v_max=1e4, k_grid=np.geomspace(5, 0.02, 40))
    onset, recovery = sol.crossings
    peak = mg.hump_peak("vg", omega, Q, 2.0, 1.0, 0.0, sol, onset, recovery)
    assert peak == pytest.approx(0.004, abs=1e-10)


def test_sweep_cli_prints_the_flags():
    from typer.testing import CliRunner

    from wingviz.cli import app

    res = CliRunner().invoke(app, ["sweep", str(find_sample("builtup_fsw_original")), "--damage",
                                   "5:top:3", "--fraction", "0:0.2:0.1"])
    assert res.exit_code == 0, res.stderr
    out = " ".join(res.stdout.split())
    assert "note: the critical branch switches at 0.1" in out
    assert "note: near-neutral hump (a branch within 0.01 of instability below V_f, mode 2) at 0" in out
    assert "note: V_f outside the theory (above Mach 1) at 0–0.2" in out


def test_default_wing_margins_are_not_near_neutral():
    """The re-sized default wing (thin-walled box): V-g and p-k each find one interior maximum
    (mode 7, 0.012 and 0.017 below instability near 148 m/s); no near-neutral note."""
    w = load_wing(find_sample("builtup_fsw"))
    vg, pk = analyze(w), analyze(w, method="pk")
    found = [(m.mode, round(m.damping, 4)) for m in vg.margins if m.damping is not None]
    assert found == [(7, -0.0119)]
    assert [(m.mode, round(m.damping, 3)) for m in pk.margins if m.damping is not None] == \
        [(7, -0.017)]
    assert vg.notes_on("margin") == pk.notes_on("margin") == []
    assert math.isclose(vg.least_margin.distance(0.0), 0.0119, abs_tol=1e-4)
