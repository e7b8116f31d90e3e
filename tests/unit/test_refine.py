"""Bracketed refinement by Newton's method on differences (solver/stability/refine.py): roots
and maxima of many functions at once, to their tolerances, each independent of its batch."""
from __future__ import annotations

import numpy as np
import pytest

from solver.stability import refine


def _counted(f):
    """``f`` and the number of rounds it was called in."""
    calls = []

    def g(x, n):
        calls.append(len(x))
        return f(x, n)

    return g, calls


SHIFT = np.array([0.3, -1.2, 2.5, 0.05])


def test_roots_of_smooth_functions_in_few_rounds():
    """tanh(x - s) + 0.1 (x - s)³ on brackets around s: to 1e-12 within 4 rounds."""
    f, calls = _counted(lambda x, n: np.tanh(x - SHIFT[n]) + 0.1 * (x - SHIFT[n]) ** 3)
    a, b = SHIFT - 0.7, SHIFT + 0.2
    out = refine.roots(f, a, b, np.full(4, -1.0), np.full(4, 1.0), 1e-12)
    assert out.ok.all()
    assert np.max(np.abs(out.x - SHIFT)) < 1e-12
    assert len(calls) <= 4


def test_a_root_is_the_same_in_any_batch():
    def f(x, n):
        return np.sin(3 * x) - 0.2 * SHIFT[n]

    a, b = np.full(4, -0.4), np.full(4, 0.5)
    fa, fb = f(a, np.arange(4)), f(b, np.arange(4))
    whole = refine.roots(f, a, b, fa, fb, 1e-12)
    for n in range(4):
        alone = refine.roots(lambda x, i: f(x, i + n), a[n:n + 1], b[n:n + 1], fa[n:n + 1],
                             fb[n:n + 1], 1e-12)
        assert alone.x[0] == whole.x[n]


def test_a_jump_across_the_bracket_is_no_root():
    """A sign change by a jump (another branch picked) closes the bracket without |f| -> 0."""
    def f(x, n):
        return np.where(x < 0.3, -1.0 - x, 1.0 + x)

    out = refine.roots(f, np.array([0.0]), np.array([1.0]), np.array([-1.0]), np.array([2.0]),
                       1e-12)
    assert not out.ok[0] and abs(out.x[0] - 0.3) < 1e-11


def test_a_side_known_by_its_sign_only():
    """An infinite end value (a hump's stable side): started from the middle, still found."""
    out = refine.roots(lambda x, n: 1.0 - x * x, np.array([0.0]), np.array([3.0]),
                       np.array([1.0]), np.array([-np.inf]), 1e-12)
    assert out.ok[0] and abs(out.x[0] - 1.0) < 1e-12


def test_a_non_finite_value_fails_the_root():
    out = refine.roots(lambda x, n: np.where(x > 0.2, np.nan, x - 0.5), np.array([0.0]),
                       np.array([1.0]), np.array([-0.5]), np.array([0.5]), 1e-12)
    assert not out.ok[0]


def test_the_cubic_start_is_close():
    x = np.log(np.array([[4.0, 3.0, 2.0, 1.5]]))
    f = np.cos(x) - 0.6
    r = refine.cubic_root(x, f, np.array([x[0, 2]]), np.array([x[0, 1]]))
    assert abs(r[0] - np.arccos(0.6)) < 1e-3
    assert np.isnan(refine.cubic_root(x, f, np.array([x[0, 3]]), np.array([x[0, 2]])))[0]


@pytest.mark.parametrize("width", [1.0, 0.05])
def test_maxima_to_their_tolerance_in_few_rounds(width):
    """-cosh((x - s)/w) peaks at s: from a bracket of the grid's spacing, to 1e-8."""
    def g(x, n):
        return -np.cosh((x - SHIFT[n]) / width) + 0.3 * ((x - SHIFT[n]) / width) ** 3

    f, calls = _counted(g)
    h = 0.2 * width
    x2 = SHIFT + 0.3 * h
    out = refine.maxima(f, x2 - h, x2, x2 + h, 1e-8, step_range=(1e-5 * width, 1e-3 * width))
    assert out.ok.all()
    assert np.max(np.abs(out.x - SHIFT)) < 1e-8 * max(1.0, 1 / width)
    assert len(calls) <= 5


def test_a_maximum_at_a_kink_is_closed_by_the_bracket():
    """A peak where the picked branch jumps (no zero of the derivative): found to within the
    smallest difference steps (1e-6 here), where the differences stop seeing the kink, and
    never below the best sample."""
    out = refine.maxima(lambda x, n: np.where(x < 0.4, x, 0.2 - x), np.array([0.0]),
                        np.array([0.3]), np.array([1.0]), 1e-8)
    assert out.ok[0] and abs(out.x[0] - 0.4) < 1e-5 and out.f[0] >= 0.3


def test_a_non_finite_maximum_keeps_its_sample():
    out = refine.maxima(lambda x, n: np.where(x > 0.45, np.nan, -(x - 0.5) ** 2),
                        np.array([0.0]), np.array([0.4]), np.array([1.0]), 1e-8)
    assert not out.ok[0] and out.x[0] == 0.4
