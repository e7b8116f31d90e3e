"""Bracketed refinement of many scalar functions at once: roots and maxima by Newton's method
on finite differences, safeguarded by the bracket.

Every function is ``f(x, n)`` on flat arrays: the values at points ``x`` (N,) of elements
``n`` (N,) (indices into the brackets), so that each round of the iteration is one call for
every element still active and every difference point of it — one batched eigen-solve for the
flutter solvers. Each element's iterates depend on its own values only, so an element's answer
is the same in any batch. Newton's steps converge quadratically (up to the differences'
relative error, 1e-7 or below), so a root to 1e-12 takes 2 or 3 rounds from a bracket of the
V-g grid, where a bracketing method without derivatives takes 10 or more; a step that would
leave the bracket is replaced by bisection (roots) or by sampling the bracket's larger side
(maxima).
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

Fn = Callable[[np.ndarray, np.ndarray], np.ndarray]

ROUNDS = 40
"""The most rounds of either iteration (bisection alone halves a bracket 40 times)."""
ROOT_STEP = 1e-7
"""The forward difference of the root iteration (absolute, in its variable)."""
ROOT_JUMP = 1e-6
"""A bracket that closes by bisection on a point where |f| exceeds this has closed on a
jump of f (another branch picked across it), not on a root."""
ROOT_NOISE = 1e-12
"""A root iteration still moving when its rounds run out has found a root where |f| is
below this."""
F_NOISE = 1e-15
"""The round-off of the functions refined (a damping g of order 1 or below): a root where
|f| is below it is as close as f can tell."""


@dataclass(frozen=True)
class Refined:
    """Refined points (c,): ``x``, the value ``f`` there and ``ok`` (converged, finite)."""

    x: np.ndarray
    f: np.ndarray
    ok: np.ndarray


def _values(f: Fn, x: np.ndarray, n: np.ndarray) -> np.ndarray:
    """``f`` at points ``x`` (c, p) of elements ``n`` (c,) -> (c, p), in one call."""
    c, p = x.shape
    return np.asarray(f(x.ravel(), np.repeat(n, p)), dtype=float).reshape(c, p)


def cubic_root(x: np.ndarray, f: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The root in (a, b) (c,) of the cubic through the samples ``x``, ``f`` (c, 4) (NaN
    where a sample is not finite, two coincide or the root leaves the bracket): Newton's
    method on the cubic from the secant point of (a, b), a starting point for :func:`roots`
    far closer than the secant's when the samples come from a grid around the bracket."""
    good = (np.all(np.isfinite(f), axis=1) & np.all(np.isfinite(x), axis=1)
            & np.all(np.diff(x, axis=1) != 0, axis=1))
    if not good.any():
        return np.full(len(a), np.nan)
    mid = 0.5 * (a + b)[:, None]
    t = np.where(good[:, None], x - mid, np.arange(4.0))         # centred, for conditioning
    V = t[:, :, None] ** np.arange(4)                               # (c, 4, 4) Vandermonde
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        coef = np.linalg.solve(V, np.where(good[:, None], f, 0.0)[:, :, None])[:, :, 0]
        lo, hi = a - mid[:, 0], b - mid[:, 0]

        def value(u):
            return coef[:, 0] + u * (coef[:, 1] + u * (coef[:, 2] + u * coef[:, 3]))

        fa, fb = value(lo), value(hi)
        r = lo + fa / (fa - fb) * (hi - lo)
        for _ in range(4):
            slope = coef[:, 1] + r * (2 * coef[:, 2] + 3 * r * coef[:, 3])
            r = r - value(r) / slope
    ok = good & np.isfinite(r) & (r > lo) & (r < hi)
    return np.where(ok, r + mid[:, 0], np.nan)


def roots(f: Fn, a: np.ndarray, b: np.ndarray, fa: np.ndarray, fb: np.ndarray,
          xtol: float, start: np.ndarray | None = None) -> Refined:
    """Roots of ``f`` in the brackets a < b (c,) where the values ``fa``, ``fb`` (c,) differ
    in sign (either may be ±inf: a side known only by its sign), to ``xtol`` in x. Starts at
    ``start`` where it is inside the bracket, else at the secant point of the bracket (its
    middle when a value is infinite); each round evaluates f at x and x + ROOT_STEP. It
    stops where |f| <= F_NOISE, or takes Newton's step unevaluated where the error after it
    (from f''/f' of the last two slopes) is below ``xtol`` or the step below 0.1 √xtol.
    ``ok`` False where f turned non-finite, the bracket closed on a jump of f instead of a
    root, or the rounds ran out with |f| above ROOT_NOISE."""
    a, b = a.astype(float).copy(), b.astype(float).copy()
    fa = fa.astype(float).copy()
    with np.errstate(invalid="ignore", divide="ignore"):
        t = fa / (fa - fb)
    x = np.where(np.isfinite(t) & (t > 0) & (t < 1), a + t * (b - a), 0.5 * (a + b))
    if start is not None:
        x = np.where(np.isfinite(start) & (start > a) & (start < b), start, x)
    fx = np.full(len(a), np.nan)
    ok = np.zeros(len(a), dtype=bool)
    x_prev, slope_prev = np.full(len(a), np.nan), np.full(len(a), np.nan)
    active = np.flatnonzero(np.isfinite(a))
    for _ in range(ROUNDS):
        if not len(active):
            break
        xa = x[active]
        v = _values(f, np.stack([xa, xa + ROOT_STEP], axis=1), active)
        f0, f1 = v[:, 0], v[:, 1]
        slope = (f1 - f0) / ROOT_STEP
        fx[active] = f0
        bad = ~np.isfinite(f0)
        same = np.sign(f0) == np.sign(fa[active])                   # the root is above x
        lo = np.where(same, xa, a[active])
        hi = np.where(same, b[active], xa)
        fa[active] = np.where(same, f0, fa[active])
        # a difference across the sign change that is no small root (a jump, or a root
        # too steep to take on trust): the bracket closes on the difference's interval
        across = (same & (np.sign(f1) != np.sign(f0)) & np.isfinite(f1)
                  & (np.maximum(np.abs(f0), np.abs(f1)) > ROOT_JUMP))
        hi = np.where(across, np.minimum(hi, xa + ROOT_STEP), hi)
        a[active], b[active] = lo, hi
        with np.errstate(invalid="ignore", divide="ignore"):
            step = -f0 / slope
            # the error after the step: C |step| (|step| + ROOT_STEP), C = |f''/2f'| from
            # the last two slopes (unknown in the first round: no step is taken unevaluated
            # unless it is below 0.1 √xtol)
            curv = np.abs((slope - slope_prev[active]) / (xa - x_prev[active]) / (2 * slope))
            after = curv * np.abs(step) * (np.abs(step) + ROOT_STEP)
        x_prev[active], slope_prev[active] = xa, slope
        inside = np.isfinite(step) & (xa + step > lo) & (xa + step < hi)
        small = np.abs(f0) <= F_NOISE                           # f at its round-off
        last = small | inside & ~across & ((np.abs(step) <= 0.1 * np.sqrt(xtol))
                                           | (np.isfinite(after) & (after <= xtol)))
        closed = ~last & (hi - lo <= xtol)
        ok[active] = ~bad & (last | closed & (np.abs(f0) <= ROOT_JUMP))
        x[active] = np.where(small | bad | closed, xa,                 # (last: inside)
                             np.where(inside, xa + step, 0.5 * (lo + hi)))
        active = active[~(last | closed | bad)]
    # rounds run out with f at the level of its round-off: a root all the same
    ok[active] = np.abs(fx[active]) <= ROOT_NOISE
    return Refined(x, fx, ok)


def maxima(f: Fn, x1: np.ndarray, x2: np.ndarray, x3: np.ndarray, xtol: float,
           values: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
           step_range: tuple[float, float] = (1e-6, 1e-3)) -> Refined:
    """Maximisers of ``f`` bracketed by x1 < x2 < x3 (c,) with f(x2) >= f(x1), f(x3), to
    ``xtol`` in x: from the vertex of the parabola through the bracket (its ``values`` if
    known, else evaluated), Newton's method on f' with central differences (x and x ± h,
    h a hundredth of the last step within ``step_range`` (min, max): their error, h², stays
    below that of x). The bracket keeps its best point: a point evaluated lower becomes the
    end on its side, a higher one the best with the old best an end, and a step that would
    leave the bracket (or a convex f there) is replaced by sampling the larger side at its
    quarters. It stops at a Newton step below 0.1 √xtol from the best point (taking it) or a
    bracket closed to xtol, or to the smallest difference step where f has a kink (the best
    point). ``f`` is the value at the best point evaluated. ``ok``
    False where f turned non-finite or the rounds ran out; x2 and f(x2) there."""
    c = len(x2)
    rows = np.arange(c)
    if values is None:
        v = _values(f, np.stack([x1, x2, x3], axis=1), rows)
        f1, f2, f3 = v[:, 0], v[:, 1], v[:, 2]
    else:
        f1, f2, f3 = values
    a, b = x1.astype(float).copy(), x3.astype(float).copy()
    best, f_best = x2.astype(float).copy(), f2.astype(float).copy()
    d1, d3 = x2 - x1, x3 - x2
    with np.errstate(invalid="ignore", divide="ignore"):
        num = d1 * d1 * (f2 - f3) - d3 * d3 * (f2 - f1)
        den = d1 * (f2 - f3) + d3 * (f2 - f1)
        x = x2 - 0.5 * num / den
    x = np.where(np.isfinite(x) & (x > a) & (x < b), x, x2)
    h = np.clip(0.01 * np.abs(x - x2), *step_range)
    out_x, out_f = x2.astype(float).copy(), f2.astype(float).copy()
    ok = np.zeros(c, dtype=bool)
    active = rows[np.isfinite(f1) & np.isfinite(f2) & np.isfinite(f3)]
    for _ in range(ROUNDS):
        if not len(active):
            break
        xa, ha = x[active], h[active]
        pts = np.stack([xa - ha, xa, xa + ha], axis=1)
        v = _values(f, pts, active)
        bad = ~np.all(np.isfinite(v), axis=1)
        fm, f0, fp = v[:, 0], v[:, 1], v[:, 2]
        d1f = (fp - fm) / (2 * ha)
        d2f = (fp - 2 * f0 + fm) / (ha * ha)
        # the bracket: the highest of the three points against the best so far
        top = np.argmax(np.where(np.isfinite(v), v, -np.inf), axis=1)
        xt, ft = pts[np.arange(len(active)), top], v[np.arange(len(active)), top]
        lo, hi, xb, fb = a[active], b[active], best[active], f_best[active]
        better = ft > fb
        end = np.where(better, xb, xt)                   # the point that becomes an end
        xb, fb = np.where(better, xt, xb), np.where(better, ft, fb)
        lo = np.where(end < xb, np.maximum(lo, end), lo)
        hi = np.where(end > xb, np.minimum(hi, end), hi)
        with np.errstate(invalid="ignore", divide="ignore"):
            step = -d1f / d2f
        newton = (d2f < 0) & np.isfinite(step) & (xa + step > lo) & (xa + step < hi)
        wide = (hi - xb) > (xb - lo)
        side = np.where(wide, hi - xb, xb - lo)           # no Newton step: the larger side,
        nxt = np.where(newton, xa + step, np.where(wide, xb, lo) + 0.5 * side)  # sampled at
        moved = np.abs(nxt - xa)                          # its quarters in the next round
        # converged: a Newton step from the best point whose square (the error after it)
        # is far below xtol, taken without evaluating, or a bracket closed to xtol (or, at
        # a kink, where the branch picked jumps, to the smallest difference step)
        settled = newton & (moved <= 0.1 * np.sqrt(xtol)) & (fb <= f0)
        done = ~bad & (settled | (hi - lo <= max(xtol, step_range[0])))
        out_x[active] = np.where(settled, nxt, np.where(done, xb, out_x[active]))
        out_f[active] = np.where(done, fb, out_f[active])
        ok[active] = done
        a[active], b[active], best[active], f_best[active] = lo, hi, xb, fb
        x[active] = nxt
        h[active] = np.where(newton, np.clip(0.01 * moved, *step_range), 0.25 * side)
        active = active[~(done | bad)]
    return Refined(out_x, out_f, ok)
