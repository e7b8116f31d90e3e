"""Stability margins: how close each tracked flutter branch comes to instability.

A branch's least-stable point is the highest interior local maximum of its damping g along
the branch (V-g: the structural damping it needs; p-k: 2 Re p / Im p) at speeds up to a
``limit`` (the critical flutter speed, or the searched range when there is none). It is
refined on the branch itself, not read off the grid: Newton's method on dg/dx by central
differences (:func:`solver.stability.refine.maxima`), started from the parabola through the
grid maximum and its two neighbours, every round one batched solve of the method's own
eigenproblem for all the maxima at once (V-g in log k, each root picked by correlation with
the branch's vector at the grid maximum; p-k in log V, each point a converged p-k
iteration). Points below ``SLOW_BRANCH`` of the branch's natural frequency (the divergence
branch beyond V_d) are not oscillatory and are left out. The functions work on any
:class:`~solver.stability.flutter.FlutterSolution` (its curves and branch vectors), whatever
grid produced it.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from solver.stability.flutter import (
    G_RESOLUTION,
    PEAK_STEP,
    PEAK_XTOL,
    SLOW_BRANCH,
    AeroFn,
    Crossing,
    FlutterSolution,
    branch_excess,
    inertial_form,
    pk_step,
)
from solver.stability.refine import maxima

NEAR_NEUTRAL = 0.01
"""A branch whose least-stable point comes within this of the neutral level (g_s for V-g, 0
for p-k) without crossing it is reported in a note: a change of that size (a little damage,
a mass change, less structural damping than assumed) moves the flutter point onto it. 0.01
is the low end of the structural damping (g = 0.01 to 0.03) flutter analyses commonly assume,
so a branch this close is decided by an assumption rather than by the design."""


@dataclass(frozen=True)
class Margin:
    """The least-stable point of tracked branch ``branch`` (0-based): its damping g, speed
    [m/s], frequency [rad/s] and reduced frequency; all None when the branch has no interior
    maximum below the limit."""

    branch: int
    damping: float | None = None
    speed_m_s: float | None = None
    frequency_rad_s: float | None = None
    reduced_frequency: float | None = None

    @property
    def mode(self) -> int:
        """The natural mode (1-based) the branch starts from."""
        return self.branch + 1

    def distance(self, neutral: float) -> float | None:
        """How far g must still rise to reach ``neutral`` (negative: above it), or None."""
        return None if self.damping is None else neutral - self.damping


def grid_maxima(solution: FlutterSolution, omega: np.ndarray, limit: float
                ) -> tuple[np.ndarray, np.ndarray]:
    """(branch, point) indices of every interior local maximum of g on the curves (along
    each branch's own order) at speeds <= ``limit`` [m/s] and frequencies at least
    SLOW_BRANCH of the branch's natural frequency ``omega`` (m,)."""
    c = solution.curves
    g, V, w = c.damping, c.speed, c.frequency_rad_s
    mid = g[:, 1:-1]
    ok = np.isfinite(g[:, :-2]) & np.isfinite(mid) & np.isfinite(g[:, 2:])
    with np.errstate(invalid="ignore"):
        peak = ok & (mid > g[:, :-2]) & (mid >= g[:, 2:]) & (V[:, 1:-1] <= limit) \
            & (w[:, 1:-1] >= SLOW_BRANCH * omega[:, None])
    j, i = np.nonzero(peak)
    return j, i + 1


@dataclass(frozen=True)
class BranchPoints:
    """Refined points on tracked branches (c,): damping g, frequency [rad/s], speed [m/s],
    reduced frequency."""

    damping: np.ndarray
    frequency_rad_s: np.ndarray
    speed_m_s: np.ndarray
    reduced_frequency: np.ndarray


def vg_maxima(omega: np.ndarray, Q: AeroFn, density: float, b_ref: float, refs: np.ndarray,
              k1: np.ndarray, k2: np.ndarray, k3: np.ndarray) -> BranchPoints:
    """V-g: the maxima of g on the branches that correlate with ``refs`` (m, c), each
    bracketed by reduced frequencies k1 < k2 < k3 (c,) with g(k2) >= g(k1), g(k3)."""
    aero = inertial_form(Q, density, b_ref)
    omega2 = omega**2

    def damping(x, n):
        return branch_excess(omega2, aero, np.exp(x)[:, None], refs[:, n], 0.0)[0][:, 0]

    k = np.exp(maxima(damping, np.log(k1), np.log(k2), np.log(k3), PEAK_XTOL,
                      step_range=PEAK_STEP).x)
    g, lam, _ = branch_excess(omega2, aero, k[:, None], refs, 0.0)
    re = lam[:, 0].real
    w = np.where(re > 0, 1.0 / np.sqrt(np.where(re > 0, re, 1.0)), np.nan)
    return BranchPoints(g[:, 0], w, w * b_ref / k, k)


def pk_maxima(omega: np.ndarray, Q: AeroFn, density: float, b_ref: float,
              structural_damping: float, refs: np.ndarray, frequency: np.ndarray,
              V1: np.ndarray, V2: np.ndarray, V3: np.ndarray) -> BranchPoints:
    """p-k: the maxima of g = 2 Re p / Im p on the roots that correlate with ``refs``
    (m, c), each bracketed by speeds V1 < V2 < V3 (c,) with g(V2) >= g(V1), g(V3); each
    iteration starts from ``frequency`` (c,) [rad/s]."""
    omega2 = omega**2

    def solve(V, n):
        return pk_step(omega2, Q, density, b_ref, V, frequency[n] * b_ref / V, refs[:, n],
                       structural_damping)

    def damping(V, n):
        p = solve(V, n)[0]
        return 2 * p.real / np.maximum(p.imag, 1e-300)

    V = np.exp(maxima(lambda x, n: damping(np.exp(x), n), np.log(V1), np.log(V2), np.log(V3),
                      PEAK_XTOL, step_range=PEAK_STEP).x)                         # in ln V
    p, k, _ = solve(V, np.arange(len(V)))
    return BranchPoints(2 * p.real / np.maximum(p.imag, 1e-300), p.imag, V, k)


def _best(count: int, branches: np.ndarray, found: BranchPoints, ok: np.ndarray
          ) -> tuple[Margin, ...]:
    """Per branch, the refined candidate with the highest damping (an empty Margin if none)."""
    out = []
    for j in range(count):
        sel = np.flatnonzero(ok & (branches == j))
        if not len(sel):
            out.append(Margin(j))
            continue
        n = sel[np.argmax(found.damping[sel])]
        out.append(Margin(j, float(found.damping[n]), float(found.speed_m_s[n]),
                          float(found.frequency_rad_s[n]), float(found.reduced_frequency[n])))
    return tuple(out)


def _kept(found: BranchPoints, omega: np.ndarray, branches: np.ndarray, limit: float) -> np.ndarray:
    """Refined candidates that stay in range: finite, at most ``limit``, oscillatory."""
    with np.errstate(invalid="ignore"):
        return (np.isfinite(found.damping) & (found.speed_m_s <= limit)
                & (found.frequency_rad_s >= SLOW_BRANCH * omega[branches]))


def vg_margins(omega: np.ndarray, Q: AeroFn, density: float, b_ref: float,
               solution: FlutterSolution, limit: float) -> tuple[Margin, ...]:
    """The least-stable point of every branch of a V-g ``solution`` (arguments as
    :func:`~solver.stability.flutter.vg`) at speeds up to ``limit`` [m/s]: of its refined
    maxima (:class:`~solver.stability.flutter.Peaks`, found with the solution) those whose
    grid point lies at most at ``limit``; refined here when the solution has not refined
    them that far."""
    m = solution.curves.speed.shape[0]
    peaks = solution.peaks
    if peaks is not None and limit <= solution.peak_limit:
        V = solution.curves.speed[peaks.branch, peaks.index]
        with np.errstate(invalid="ignore"):
            sel = peaks[V <= limit]
        found = BranchPoints(sel.damping, sel.frequency_rad_s, sel.speed_m_s,
                             sel.reduced_frequency)
        return _best(m, sel.branch, found, _kept(found, omega, sel.branch, limit))
    j, i = grid_maxima(solution, omega, limit)
    if not len(j):
        return tuple(Margin(b) for b in range(m))
    k = solution.curves.reduced_frequency
    # k falls along a V-g branch: the bracket runs from point i + 1 to i - 1
    found = vg_maxima(omega, Q, density, b_ref, solution.vectors[j, i].T,
                      k[j, i + 1], k[j, i], k[j, i - 1])
    return _best(m, j, found, _kept(found, omega, j, limit))


def pk_margins(omega: np.ndarray, Q: AeroFn, density: float, b_ref: float,
               solution: FlutterSolution, limit: float, structural_damping: float = 0.0
               ) -> tuple[Margin, ...]:
    """The least-stable point of every branch of a p-k ``solution`` (arguments as
    :func:`~solver.stability.flutter.pk`) at speeds up to ``limit`` [m/s]."""
    c = solution.curves
    m = c.speed.shape[0]
    j, i = grid_maxima(solution, omega, limit)
    if not len(j):
        return tuple(Margin(b) for b in range(m))
    found = pk_maxima(omega, Q, density, b_ref, structural_damping, solution.vectors[j, i].T,
                      c.frequency_rad_s[j, i], c.speed[j, i - 1], c.speed[j, i], c.speed[j, i + 1])
    return _best(m, j, found, _kept(found, omega, j, limit))


def hump_peak(method: str, omega: np.ndarray, Q: AeroFn, density: float, b_ref: float,
              structural_damping: float, solution: FlutterSolution, onset: Crossing,
              recovery: Crossing) -> float:
    """The highest damping g of a hump: its branch's maximum between the ``onset`` and the
    ``recovery`` crossings, started from the highest curve point between them (or, for a hump
    narrower than the grid, from their middle); arguments as
    :func:`~solver.stability.flutter.vg`."""
    c, j = solution.curves, onset.branch
    if method == "vg" and solution.peaks is not None:     # the maxima refined with the solution
        p = solution.peaks
        inside = ((p.branch == j) & (p.reduced_frequency > recovery.reduced_frequency)
                  & (p.reduced_frequency < onset.reduced_frequency))
        if inside.any():
            return float(p.damping[inside].max())
    # the bracket in the method's own variable: p-k's speed, V-g's k (which falls with speed)
    x = c.speed[j] if method == "pk" else c.reduced_frequency[j]
    lo, hi = ((onset.speed_m_s, recovery.speed_m_s) if method == "pk"
              else (recovery.reduced_frequency, onset.reduced_frequency))
    g = np.where((x > lo) & (x < hi) & np.isfinite(c.damping[j]), c.damping[j], -np.inf)
    if np.isfinite(g.max()):                  # from the highest curve point and its neighbours
        n = int(np.argmax(g))
        around = [float(x[n + d]) for d in (-1, 1) if 0 <= n + d < len(x)]
        bracket = [max([lo] + [a for a in around if a < x[n]]), float(x[n]),
                   min([hi] + [a for a in around if a > x[n]])]
        refs, frequency = solution.vectors[j, n][:, None], float(c.frequency_rad_s[j, n])
    else:                                     # narrower than the grid: from the middle
        bracket = [lo, 0.5 * (lo + hi) if method == "pk" else float(np.sqrt(lo * hi)), hi]
        refs, frequency = onset.vector[:, None], onset.frequency_rad_s
    x1, x2, x3 = (np.array([v], float) for v in bracket)
    if method == "pk":
        found = pk_maxima(omega, Q, density, b_ref, structural_damping, refs,
                          np.array([frequency]), x1, x2, x3)
    else:
        found = vg_maxima(omega, Q, density, b_ref, refs, x1, x2, x3)
    return float(found.damping[0])


def neutral_level(method: str, structural_damping: float) -> float:
    """The damping of neutral stability on a ``method``'s curves: g_s for V-g (its g is the
    damping required), 0 for p-k (its g already includes g_s)."""
    return structural_damping if method == "vg" else 0.0


def _resolved(margins: tuple[Margin, ...], neutral: float) -> list[tuple[float, Margin]]:
    """(distance, margin) of the margins at least G_RESOLUTION below ``neutral``: closer
    than that a branch is numerically neutral (its crossings are set aside, see
    :data:`~solver.stability.flutter.G_RESOLUTION`)."""
    return [(d, mg) for mg in margins if (d := mg.distance(neutral)) is not None
            and d >= G_RESOLUTION]


def closest(margins: tuple[Margin, ...], neutral: float) -> Margin | None:
    """The margin closest to ``neutral`` from below (the branch nearest to instability
    without reaching it), or None."""
    below = _resolved(margins, neutral)
    return min(below, key=lambda dm: dm[0])[1] if below else None


def near_neutral(margins: tuple[Margin, ...], neutral: float) -> list[Margin]:
    """The margins within NEAR_NEUTRAL below ``neutral`` (the branches that come close to
    instability without crossing it)."""
    return [mg for d, mg in _resolved(margins, neutral) if d < NEAR_NEUTRAL]
