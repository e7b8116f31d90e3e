"""The V-g curves drawn (Analysis.flutter_curves) are the solve's branches on a dense grid:
the solve itself runs on a coarser one, whose points lie on the drawn curves."""
from __future__ import annotations

import numpy as np
import pytest

from solver import analyze, load_wing
from solver.stability.flutter import DISPLAY_POINTS
from wingviz.samples import find_sample


@pytest.mark.parametrize("name", ["goland", "builtup_fsw"])
def test_drawn_curves_are_dense_and_pass_through_the_solved_ones(name):
    a = analyze(load_wing(find_sample(name)))
    solved, drawn = a.solution.curves, a.flutter_curves
    assert drawn.speed.shape == (len(a.modes), DISPLAY_POINTS) and solved.speed.shape[1] < 100
    assert a.flutter_curves is drawn                                   # computed once
    for j in range(len(a.modes)):
        kd, gd = drawn.reduced_frequency[j][::-1], drawn.damping[j][::-1]     # k increasing
        ks, gs = solved.reduced_frequency[j], solved.damping[j]
        # the speeds drawn (up to the searched range's top: the divergence branch's slow
        # tail beyond it is no plot's)
        ok = (np.isfinite(gs) & (ks >= kd[0]) & (ks <= kd[-1])
              & (solved.speed[j] <= a.wing.analysis.max_speed))
        inside = np.interp(np.log(ks[ok]), np.log(kd), gd)
        # the same branch (a swapped one is off by its whole damping); linear interpolation
        # between 200 log-spaced points leaves up to 0.005 where g rises steeply at high speed
        assert np.max(np.abs(inside - gs[ok])) < 1e-2 * max(1.0, np.nanmax(np.abs(gs))), j
    f = a.flutter
    j = f.mode - 1
    order = np.argsort(drawn.speed[j])
    g_at = np.interp(f.speed_m_s, drawn.speed[j][order], drawn.damping[j][order])
    assert g_at == pytest.approx(a.wing.analysis.structural_damping, abs=2e-3)


def test_pk_curves_are_drawn_as_solved():
    a = analyze(load_wing(find_sample("goland")), method="pk")
    assert a.flutter_curves is a.solution.curves
