"""Flutter on a modal basis: the V-g method (the paper's) and the p-k method.

Both take the natural frequencies ω_i of a mass-normalised modal basis, its generalised
aerodynamic forces per unit dynamic pressure Q(k) (:mod:`solver.aero.base`), the air density ρ
and the reference semichord b_ref: density enters here and nowhere before. With
q = ½ρV² and V = ω b_ref / k the aerodynamic force q Q x is ω² A(k) x with
A(k) = ρ b_ref² Q(k) / (2 k²), and the modal equations are (Ω² - ω² (I + A(k))) x = 0,
Ω² = diag(ω_i²).

V-g: for each k, (I + A(k)) x = λ Ω² x, λ = (1 + i g)/ω², V = ω b_ref / k; g is the
structural damping the motion needs; flutter where it crosses the available g_s.
p-k: at each speed, p² x + [Ω² (1 + i g_s) - (k V/b_ref)² A(k)] x = 0 with k = Im(p) b_ref/V
iterated to convergence; flutter where Re p crosses 0. Both agree where g = g_s.
Branches are followed by eigenvector correlation (MAC), not by sorting.
"""
from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, fields, replace

import numpy as np
from scipy.optimize import brentq, linear_sum_assignment

from solver.stability import refine

AeroFn = Callable[[np.ndarray], np.ndarray]
"""Maps reduced frequencies (nk,) to generalised aerodynamic matrices (nk, m, m): Q(k) per
unit dynamic pressure as the aero models give it, A(k) inside the V-g solver."""


def inertial_form(Q: AeroFn, density: float, b_ref: float) -> AeroFn:
    """A(k) = ρ b_ref² Q(k) / (2 k²): the aerodynamic force as ω² A x (the V-g form)."""
    def A(k: np.ndarray) -> np.ndarray:
        k = np.asarray(k, dtype=float)
        return (density * b_ref**2 / (2.0 * k**2))[:, None, None] * Q(k)
    return A

SLOW_BRANCH = 0.02
"""A crossing below this fraction of its branch's natural frequency is divergence, not flutter."""

G_RESOLUTION = 1e-6
"""A crossing whose branch never rises this far above g_s on its unstable side is not
flutter: a damping excess below it is round-off or a touch (a structure has 1e-3 or more of
damping), as when the aerodynamic forces are numerically invisible (density 1e-30) or a
spurious mode's g hovers about zero at k of 10⁴. It is set aside with its reason."""

K_FLOOR = 1e-10
"""The smallest reduced frequency the p-k iteration uses; a crossing that reaches it has left
the range where k can be resolved, and is set aside."""


@dataclass(frozen=True)
class Curves:
    """Tracked branches (m of them) at p parameter values, for plotting: ``speed`` [m/s],
    ``damping`` g (V-g: required structural damping; p-k: 2 Re p / Im p), ``frequency_rad_s``,
    ``reduced_frequency``, each (m, p); NaN where a V-g branch has no real frequency."""

    method: str
    speed: np.ndarray
    damping: np.ndarray
    frequency_rad_s: np.ndarray
    reduced_frequency: np.ndarray

    @property
    def frequency_hz(self) -> np.ndarray:
        return self.frequency_rad_s / (2 * np.pi)


@dataclass(frozen=True)
class Crossing:
    """Where branch ``branch`` (0-based, numbered by its natural mode) crosses g = g_s:
    ``onset`` True going unstable with rising speed, False returning stable (a hump ends).
    ``rise``: the highest g - g_s seen on its unstable side (the grid and bracket points, a
    lower bound of the peak); ``set_aside``: why the crossing is not flutter ("" if it is)."""

    speed_m_s: float
    frequency_rad_s: float
    reduced_frequency: float
    branch: int
    onset: bool
    vector: np.ndarray
    rise: float
    set_aside: str = ""


def _items(rows, sel):
    """``rows`` (a dataclass of per-item arrays (c,), ``refs`` (m, c) by column) at ``sel``."""
    return type(rows)(*(getattr(rows, f.name)[:, sel] if f.name == "refs"
                        else getattr(rows, f.name)[sel] for f in fields(rows)))


HUMP_PROBE = 0.02
"""A branch's damping maximum within this of g_s on the k grid is refined on the branch: a
narrow hump can cross g_s between two grid points."""


@dataclass(frozen=True)
class Peaks:
    """Every interior local maximum of g along a V-g branch on the grid (speed at most
    ``v_max``, frequency at least SLOW_BRANCH of the branch's natural frequency), refined
    on the branch, and those the grid misses that the sets tracking a branch through an
    unclear interval show: the ``design``, ``branch`` and grid ``index`` of each (the
    interval's start for the latter), its ``damping`` g, ``frequency_rad_s``, ``speed_m_s``
    and ``reduced_frequency``, the ``sampled`` g it was refined from and the bracket ``lo``
    < ``hi`` in k (each (c,)), and the reference vectors ``refs`` (m, c) it was followed by.
    Those that rise within HUMP_PROBE of g_s at any speed up to ``v_max``, the others up to
    the critical flutter speed (FlutterSolution.peak_limit), and those of the critical
    hump."""

    design: np.ndarray
    branch: np.ndarray
    index: np.ndarray
    damping: np.ndarray
    frequency_rad_s: np.ndarray
    speed_m_s: np.ndarray
    reduced_frequency: np.ndarray
    sampled: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    refs: np.ndarray

    def __getitem__(self, sel) -> Peaks:
        return _items(self, sel)

    @staticmethod
    def join(a: Peaks, b: Peaks) -> Peaks:
        return Peaks(*(np.concatenate([getattr(a, f.name), getattr(b, f.name)],
                                      axis=1 if f.name == "refs" else 0) for f in fields(a)))


@dataclass(frozen=True)
class FlutterSolution:
    """Curves, every crossing found (sorted by speed), for V-g the speed the branch whose
    frequency falls to zero tends to as k -> 0 (V-g's view of divergence), and ``vectors``
    (m, p, m): each branch's eigenvector at each curve point (what a refinement on a branch
    starts from, :mod:`solver.stability.margins`); V-g's refined damping maxima ``peaks``,
    every one whose grid point lies at most at ``peak_limit`` [m/s] (the critical speed),
    and the critical hump's (on its branch between its onset and its recovery)."""

    curves: Curves
    crossings: tuple[Crossing, ...]
    divergence_speed: float | None
    vectors: np.ndarray
    peaks: Peaks | None = None
    peak_limit: float = 0.0

    @property
    def critical(self) -> Crossing | None:
        """The lowest-speed onset that is flutter (not set aside), or None."""
        return critical_onset(self.crossings)

    @property
    def recovery(self) -> Crossing | None:
        """Where the critical onset's branch returns stable (a hump's end), or None."""
        c = self.critical
        return None if c is None else recovery(self.crossings, c)

    @property
    def set_aside(self) -> tuple[Crossing, ...]:
        """The onsets set aside as numerically meaningless, by speed."""
        return tuple(c for c in self.crossings if c.onset and c.set_aside)


def critical_onset(crossings: Sequence[Crossing]) -> Crossing | None:
    """The lowest-speed onset of ``crossings`` that is flutter (not set aside), or None."""
    return min((c for c in crossings if c.onset and not c.set_aside),
               key=lambda c: c.speed_m_s, default=None)


def recovery(crossings: Sequence[Crossing], onset: Crossing) -> Crossing | None:
    """The first of ``crossings`` above ``onset`` where its branch returns stable (not set
    aside): the end of a hump, or None."""
    return min((r for r in crossings if not r.onset and not r.set_aside
                and r.branch == onset.branch and r.speed_m_s > onset.speed_m_s),
               key=lambda r: r.speed_m_s, default=None)


def unstable_rise(excess: np.ndarray, start: int, step: int) -> float:
    """The highest of ``excess`` (p,) (one branch's g - g_s along its points) over the run of
    positive values from index ``start`` going by ``step`` (+1 or -1); -inf when none."""
    top, i = -np.inf, start
    while 0 <= i < len(excess) and excess[i] > 0:
        top = max(top, float(excess[i]))
        i += step
    return top


def resolution_reason(rise: float, reduced_frequency: float = np.inf) -> str:
    """Why a crossing is not flutter ("" if it is): its ``rise`` above g_s below
    :data:`G_RESOLUTION`, or its reduced frequency at the p-k floor :data:`K_FLOOR`."""
    if rise < G_RESOLUTION:
        return (f"its damping rises only {max(rise, 0.0):.2g} above the neutral level, below the "
                f"{G_RESOLUTION:g} the solvers resolve")
    if reduced_frequency <= 2 * K_FLOOR:
        return f"its reduced frequency fell to the p-k floor {K_FLOOR:g}, where k is unresolved"
    return ""


def _vg_eig(omega2: np.ndarray, aero: AeroFn, k: np.ndarray):
    """λ (nk, m) and vectors (nk, m, m) of Ω⁻² (I + A(k))."""
    m = len(omega2)
    D = (np.eye(m) + aero(k)) / omega2[:, None]
    return np.linalg.eig(D)


def _vg_state(lam: np.ndarray, k, b_ref):
    """Frequency, damping and speed from V-g eigenvalues (NaN where Re λ <= 0)."""
    re = np.where(lam.real > 0, lam.real, np.nan)
    omega = 1.0 / np.sqrt(re)
    return omega, lam.imag / re, omega * b_ref / k


GRID_POINTS = 56
"""Reduced frequencies of the V-g grid where crossings can be (about a third of the 200 the
method used before its crossings and humps were refined by root-finding and maximisation)."""
TAIL_POINTS = 1
"""More below them, down to V-g's k -> 0 limit (the divergence branch's speed). One is
enough: below the grid every branch at a speed up to v_max has fallen below SLOW_BRANCH of
the lowest natural frequency, where no crossing, maximum or unclear match counts, so the
limit needs only its own eigen-set (eight, as before, gave the same answers on every sample
wing and every design of the default wing's rotation study)."""


def reduced_frequency_grid(omega: np.ndarray, b_ref: float, v_max: float,
                           count: int | None = None) -> np.ndarray:
    """Log-spaced k, decreasing: :data:`GRID_POINTS` from the lowest speeds of the highest
    mode (0.5 % of ``v_max``) down to where every branch at ``v_max`` has fallen below
    SLOW_BRANCH of the lowest natural frequency (no flutter crossing lies lower), then
    :data:`TAIL_POINTS` more to far below the slowest branch at ``v_max`` (the V-g k -> 0
    limit: the last point). ``count`` points log-spaced over the whole range instead, if given."""
    k_hi = omega.max() * b_ref / (0.005 * v_max)
    k_lo = min(1e-4, 0.01 * omega.min() * b_ref / v_max)
    if count is not None:
        return np.geomspace(k_hi, k_lo, count)
    k_mid = max(SLOW_BRANCH * omega.min() * b_ref / v_max, k_lo)
    return np.concatenate([np.geomspace(k_hi, k_mid, GRID_POINTS),
                           np.geomspace(k_mid, k_lo, TAIL_POINTS + 1)[1:]])


MAC_CLEAR = 0.97
"""Two successive V-g eigen-sets whose best correlations all reach this match unambiguously;
where one does not (modes veering or crossing between grid points), the branches are
followed through more sets between them (:func:`_between`)."""
SUB_POINTS = 3
"""The sets a damping maximum's bracket is sampled on where its branch's vector cannot pick
it all along (:func:`_refine_maxima`)."""


def _steps(corr: np.ndarray) -> np.ndarray:
    """Raw-to-raw maps (..., m) from correlations (..., m, m) of successive eigen-sets:
    argmax, or a Hungarian assignment where the best matches collide."""
    raw = np.argmax(corr, axis=-1)
    collide = np.any(np.diff(np.sort(raw, axis=-1), axis=-1) == 0, axis=-1)
    for at in zip(*np.nonzero(collide)):
        raw[at] = linear_sum_assignment(-corr[at])[1]
    return raw


def _correlations(vec: np.ndarray) -> np.ndarray:
    """|u_aᴴ u_b|² (..., p-1, m, m) of the unit eigenvectors of successive sets (..., p, m, m)."""
    unit = vec / np.linalg.norm(vec, axis=-2, keepdims=True)
    return np.abs(np.swapaxes(unit[..., :-1, :, :], -1, -2).conj() @ unit[..., 1:, :, :]) ** 2


def _unclear(p: VgProblem, design: np.ndarray, k: np.ndarray, lam: np.ndarray,
             corr: np.ndarray) -> np.ndarray:
    """Whether the match of each set (c, s) of ``design`` (c,) at ``k`` (c, s), λ (c, s, m),
    to the next one (correlations (c, s, m, m)) is unclear: a best correlation below
    MAC_CLEAR on a branch that can matter there (a speed up to v_max, a frequency not below
    SLOW_BRANCH of the lowest natural one: a swap beyond v_max or on the divergence branch's
    tail changes no crossing, maximum or limit)."""
    re = lam.real
    w = np.where(re > 0, 1.0 / np.sqrt(np.where(re > 0, re, 1.0)), 0.0)
    matters = ((w * p.b_ref[design, None, None] / k[..., None] <= p.v_max[design, None, None])
               & (w >= SLOW_BRANCH * p.omega[design].min(axis=1)[:, None, None]))
    return np.any((np.max(corr, axis=-1) < MAC_CLEAR) & matters, axis=-1)


def _between(p: VgProblem, k: np.ndarray, lam: np.ndarray, vec: np.ndarray, d: np.ndarray,
             i: np.ndarray) -> tuple[_SubSets, ...]:
    """The sets inside the unclear intervals from grid point i to i + 1 of design d (grid
    sets λ (d, nk, m), vectors (d, nk, m, m) at ``k`` (d, nk)): each interval's middle set
    (ln k), and the middle set of each half that leaves unclear (:func:`_unclear`; a clear
    half's match is as unambiguous as a clear grid interval's). One group of each count, in
    raw order."""
    if not len(d):
        return ()
    ks = np.geomspace(k[d, i], k[d, i + 1], 5, axis=1)[:, 1:-1]      # (c, 3): ¼, ½, ¾ of ln k
    mid_lam, mid_vec = p.eig(d, ks[:, 1:2])
    halves = _correlations(np.concatenate([vec[d, i][:, None], mid_vec,
                                           vec[d, i + 1][:, None]], axis=1))   # (c, 2, m, m)
    unclear = _unclear(p, d, np.stack([k[d, i], ks[:, 1]], axis=1),
                       np.concatenate([lam[d, i][:, None], mid_lam], axis=1), halves)  # (c, 2)
    clear = ~unclear.any(axis=1)
    groups = [_SubSets(d[clear], i[clear], ks[clear, 1:2], mid_lam[clear], mid_vec[clear])]
    one = np.flatnonzero(unclear.sum(axis=1) == 1)
    if len(one):
        early = unclear[one, 0]                                   # its first half unclear
        q_k = ks[one, np.where(early, 0, 2)][:, None]
        q_lam, q_vec = p.eig(d[one], q_k)

        def in_order(q, mid):
            """The quarter's and the middle's (c, 1, ...) side by side, in ln k order."""
            first = early.reshape((-1,) + (1,) * (q.ndim - 1))
            return np.where(first, np.concatenate([q, mid], axis=1),
                            np.concatenate([mid, q], axis=1))

        groups.append(_SubSets(d[one], i[one], in_order(q_k, ks[one, 1:2]),
                               in_order(q_lam, mid_lam[one]), in_order(q_vec, mid_vec[one])))
    both = np.flatnonzero(unclear.all(axis=1))
    if len(both):
        q_lam, q_vec = p.eig(d[both], ks[both][:, [0, 2]])
        groups.append(_SubSets(d[both], i[both], ks[both],
                               np.insert(q_lam, 1, mid_lam[both, 0], axis=1),
                               np.insert(q_vec, 1, mid_vec[both, 0], axis=1)))
    return tuple(g for g in groups if len(g.design))


def _through(vec: np.ndarray, sub: _SubSets) -> tuple[np.ndarray, _SubSets]:
    """The raw-to-raw maps (c, m) from each of ``sub``'s grid sets (``vec`` (d, nk, m, m)) to
    the next through its sets between them, and those sets in the order of the raw set at
    the interval's start."""
    d, i = sub.design, sub.index
    chain = np.concatenate([vec[d, i][:, None], sub.vec, vec[d, i + 1][:, None]], axis=1)
    fine = _steps(_correlations(chain))                                # (c, s + 1, m)
    comp = fine[:, 0]
    maps = []
    for s in range(1, fine.shape[1]):
        maps.append(comp)
        comp = np.take_along_axis(fine[:, s], comp, axis=1)
    return comp, sub.permuted(np.stack(maps, axis=1))


def _follow(p: VgProblem, k: np.ndarray, lam: np.ndarray, vec: np.ndarray
            ) -> tuple[np.ndarray, tuple[_SubSets, ...]]:
    """Branch order (d, nk, m) of the V-g eigen-sets of d designs (d, nk, m), (d, nk, m, m)
    at ``k`` (d, nk): each set is matched to the next by MAC (:func:`_steps`; through the
    sets of :func:`_between` where the match is unclear, :func:`_unclear`), and the raw-to-raw
    maps are composed from the first set, ordered by frequency. Also the sets between, in
    branch order."""
    corr = _correlations(vec)                                          # (d, nk-1, m, m)
    raw = _steps(corr)
    nd = len(k)
    d, i = np.nonzero(_unclear(p, np.arange(nd), k[:, :-1], lam[:, :-1], corr))
    groups = []
    for sub in _between(p, k, lam, vec, d, i):
        raw[sub.design, sub.index], sub = _through(vec, sub)
        groups.append(sub)
    order = np.argsort(-lam[:, 0].real, axis=1)
    orders = np.empty(lam.shape, dtype=order.dtype)
    orders[:, 0] = order
    rows = np.arange(nd)[:, None]
    for n in range(raw.shape[1]):
        order = raw[:, n][rows, order]
        orders[:, n + 1] = order
    return orders, tuple(g.permuted(orders[g.design, g.index][:, None, :]) for g in groups)


@dataclass(frozen=True)
class _SubSets:
    """Eigen-sets inside unclear grid intervals (design ``design``, from grid point
    ``index`` to the next) at ``k`` (c, s): λ (c, s, m), vectors (c, s, m, m)."""

    design: np.ndarray
    index: np.ndarray
    k: np.ndarray
    lam: np.ndarray
    vec: np.ndarray

    def permuted(self, at: np.ndarray) -> _SubSets:
        """The sets with their eigenpairs reordered by ``at`` (c, s or 1, m)."""
        return replace(self, lam=np.take_along_axis(self.lam, at, axis=2),
                       vec=np.take_along_axis(self.vec, at[:, :, None, :], axis=3))


def _pick(lam: np.ndarray, vec: np.ndarray, refs: np.ndarray):
    """The eigenpair of each set (c, p, m), (c, p, m, m) that best correlates with its
    reference vector ``refs`` (m, c): λ (c, p), vectors (c, p, m)."""
    corr = np.abs(np.einsum("mc,cpmn->cpn", refs.conj(), vec)) ** 2
    pick = np.argmax(corr / np.sum(np.abs(vec) ** 2, axis=2), axis=2)
    lj = np.take_along_axis(lam, pick[..., None], 2)[..., 0]
    vj = np.take_along_axis(vec, pick[:, :, None, None], 3)[..., 0]
    return lj, vj


def _damping(lam: np.ndarray) -> np.ndarray:
    """g = Im λ / Re λ (NaN where Re λ <= 0)."""
    return np.where(lam.real > 0, lam.imag / np.where(lam.real > 0, lam.real, 1.0), np.nan)


def branch_excess(omega2, aero, ks, refs, target):
    """V-g at reduced frequencies ``ks`` (c, p) on the branches that best correlate with
    ``refs`` (m, c): g - ``target`` (c, p) (NaN where Re λ <= 0), λ (c, p), vectors (c, p, m)."""
    c, m = ks.shape[0], refs.shape[0]
    lam, vec = _vg_eig(omega2, aero, ks.ravel())
    lj, vj = _pick(lam.reshape(c, -1, m), vec.reshape(c, -1, m, m), refs)
    return _damping(lj) - target, lj, vj


PEAK_XTOL = 1e-8
"""Refinement of a V-g damping maximum: ln k to this (:func:`refine.maxima`)."""
PEAK_STEP = (1e-5, 1e-3)
"""Its central differences in ln k (their round-off in g' stays below 1e-10)."""
ROOT_XTOL = 1e-12
"""Refinement of a crossing g = g_s: ln k, so k relatively, to this (:func:`refine.roots`)."""


class ForceBatch:
    """The generalised forces Q(k) of d designs, evaluated together: ``forces`` (d,), each
    maps reduced frequencies (nk,) to (nk, m, m). A force type with a ``stacked(forces)``
    class method returning a callable (design (c,), k (c, p)) -> (c, p, m, m) (or None when
    it cannot, e.g. different geometries) is evaluated by it in one go; others design by
    design."""

    def __init__(self, forces: Sequence[AeroFn]):
        self.forces = list(forces)
        stack = getattr(type(self.forces[0]), "stacked", None)
        same = all(type(f) is type(self.forces[0]) for f in self.forces)
        self._stacked = stack(self.forces) if stack is not None and same else None

    def __call__(self, design: np.ndarray, k: np.ndarray) -> np.ndarray:
        """Q (c, p, m, m) of ``design`` (c,) at its reduced frequencies ``k`` (c, p)."""
        if self._stacked is not None:
            return self._stacked(design, k)
        out = None
        for d in np.unique(design):
            rows = np.flatnonzero(design == d)
            Q = self.forces[d](k[rows].ravel())
            if out is None:
                out = np.empty(k.shape + Q.shape[1:], dtype=complex)
            out[rows] = Q.reshape(len(rows), k.shape[1], *Q.shape[1:])
        assert out is not None
        return out


@dataclass(frozen=True)
class VgProblem:
    """The V-g problems of d designs of one modal size m: natural frequencies ``omega``
    (d, m) [rad/s], their forces, ``density`` [kg/m³], ``b_ref`` [m], ``v_max`` [m/s] and
    ``structural_damping`` g_s, each (d,)."""

    omega: np.ndarray
    forces: ForceBatch
    density: np.ndarray
    b_ref: np.ndarray
    v_max: np.ndarray
    structural_damping: np.ndarray

    def eig(self, design: np.ndarray, k: np.ndarray):
        """λ (c, p, m) and vectors (c, p, m, m) of Ω⁻² (I + A(k)) of ``design`` (c,) at
        ``k`` (c, p), one batched solve."""
        scale = self.density[design, None] * self.b_ref[design, None] ** 2 / (2.0 * k**2)
        A = scale[..., None, None] * self.forces(design, k)
        m = self.omega.shape[1]
        return np.linalg.eig((np.eye(m) + A) / (self.omega[design] ** 2)[:, None, :, None])

    def excess(self, design: np.ndarray, k: np.ndarray, refs: np.ndarray, target: np.ndarray):
        """:func:`branch_excess` of each ``design`` (c,) at ``k`` (c, p), on the branch of
        ``refs`` (m, c), less ``target`` (c,): g - target (c, p), λ (c, p), vectors (c, p, m)."""
        lam, vec = self.eig(design, k)
        lj, vj = _pick(lam, vec, refs)
        return _damping(lj) - target[:, None], lj, vj


def vg(omega: np.ndarray, Q: AeroFn, density: float, b_ref: float, *, v_max: float,
       structural_damping: float = 0.0, k_grid: np.ndarray | None = None) -> FlutterSolution:
    """The V-g method. ``omega`` (m,) natural frequencies [rad/s] of the modal basis, ``Q``
    its generalised forces per unit dynamic pressure, ``density`` [kg/m³], ``b_ref`` [m]:
    :func:`vg_many` of one design."""
    return vg_many([omega], [Q], [density], [b_ref], v_max=[v_max],
                   structural_damping=[structural_damping], k_grid=k_grid)[0]


DISPLAY_POINTS = 200
"""Reduced frequencies of the V-g curves drawn (:func:`vg_curves`)."""


def vg_curves(omega: np.ndarray, Q: AeroFn, density: float, b_ref: float, *, v_max: float,
              count: int = DISPLAY_POINTS) -> Curves:
    """The V-g branches of one design tracked on ``count`` log-spaced reduced frequencies
    (:func:`reduced_frequency_grid`), for drawing: curves as dense as a plot needs, without
    the solve's crossings and refinements (the answers come from :func:`vg` on its coarser
    grid, whose curves these pass through). Arguments as :func:`vg`."""
    p = VgProblem(np.array([omega], dtype=float), ForceBatch([Q]), np.array([density], dtype=float),
                  np.array([b_ref], dtype=float), np.array([v_max], dtype=float), np.zeros(1))
    k = reduced_frequency_grid(p.omega[0], float(b_ref), float(v_max), count)[None, :]
    w, g, V, _, _ = _tracked(p, k)
    return _curves(w[0], g[0], V[0], k[0])


def _tracked(p: VgProblem, k: np.ndarray):
    """The V-g eigen-sets of every design of ``p`` at its ``k`` (d, nk), in branch order
    (:func:`_follow`): frequency, damping and speed (d, nk, m), the vectors (d, nk, m, m) and
    the sub-sets of the unclear intervals."""
    lam, vec = p.eig(np.arange(p.omega.shape[0]), k)
    orders, subsets = _follow(p, k, lam, vec)
    lam = np.take_along_axis(lam, orders, axis=2)
    vec = np.take_along_axis(vec, orders[:, :, None, :], axis=3)
    w, g, V = _vg_state(lam, k[:, :, None], p.b_ref[:, None, None])
    return w, g, V, vec, subsets


def _curves(w: np.ndarray, g: np.ndarray, V: np.ndarray, k: np.ndarray) -> Curves:
    """The :class:`Curves` of one design's tracked sets (nk, m) at ``k`` (nk,)."""
    return Curves("vg", V.T, g.T, w.T, np.broadcast_to(k, (w.shape[1], len(k))).copy())


def vg_many(omega: Sequence[np.ndarray], Q: Sequence[AeroFn], density: Sequence[float],
            b_ref: Sequence[float], *, v_max: Sequence[float],
            structural_damping: Sequence[float], k_grid: np.ndarray | None = None
            ) -> list[FlutterSolution]:
    """The V-g method for d designs of one modal size m at once (each argument one entry
    per design, as :func:`vg` takes them): every eigen-solve of every design's grid,
    peaks and crossings is one batched solve. Each design's answer depends on its own data
    only (its grid from its own frequencies, each refinement elementwise), so it is the
    same in any batch.

    On the grid (:func:`reduced_frequency_grid`, or ``k_grid``) branches are tracked by MAC;
    every interior damping maximum is refined on its branch (:class:`Peaks`: the margins,
    and humps narrower than the grid — a maximum within HUMP_PROBE below g_s whose refined
    peak rises above it gives an onset and a recovery); every sign change of g - g_s is
    converged by bracketed root-finding on the branch's damping in k."""
    p = VgProblem(np.array(omega, dtype=float), ForceBatch(Q), np.array(density, dtype=float),
                  np.array(b_ref, dtype=float), np.array(v_max, dtype=float),
                  np.array(structural_damping, dtype=float))
    nd = p.omega.shape[0]
    if k_grid is None:
        k = np.array([reduced_frequency_grid(p.omega[d], p.b_ref[d], p.v_max[d])
                      for d in range(nd)])
    else:
        k = np.broadcast_to(np.asarray(k_grid, dtype=float), (nd, len(k_grid))).copy()
    w, g, V, vec, subsets = _tracked(p, k)                             # (d, nk, m[, m])
    g_s = p.structural_damping
    excess = g - g_s[:, None, None]
    maxima = _maxima(p, k, g, w, V, vec, subsets)
    # first the maxima that may rise above g_s where no grid sign change brackets the
    # crossings (those of an unstable grid point are the grid's)
    with np.errstate(invalid="ignore"):
        gs_m = g_s[maxima.design]
        near = (maxima.sampled - gs_m > -HUMP_PROBE) & ~(maxima.grid_top - gs_m > 0)
    peaks = _refine_maxima(p, maxima[near])

    # brackets lo < hi in k: every sign change of g - g_s on the grid ...
    a, b = excess[:, :-1], excess[:, 1:]                              # grid i and i + 1
    with np.errstate(invalid="ignore"):
        change = (a * b < 0) & (np.minimum(V[:, :-1], V[:, 1:]) <= p.v_max[:, None, None])
    d, i, j = np.nonzero(change)
    lo, hi, g_lo, g_hi = k[d, i + 1], k[d, i], b[d, i, j], a[d, i, j]
    refs = vec[d, i, :, j].T
    # each starting from the root of the cubic through the grid points i - 1 .. i + 2
    around = np.clip(i[:, None] + np.arange(-1, 3), 0, k.shape[1] - 1)
    with np.errstate(divide="ignore", invalid="ignore"):
        x0 = refine.cubic_root(np.log(k[d[:, None], around]),
                               excess[d[:, None], around, j[:, None]], np.log(lo), np.log(hi))
    x0[(i == 0) | (i + 2 >= k.shape[1])] = np.nan
    # ... and both sides of every hump that rises above g_s only between grid points
    # (a maximum that rises above g_s: from it to the grid points either side; those the
    # grid's sign changes already bracket are found twice and kept once, those whose grid
    # point is unstable too are no bracket and dropped)
    with np.errstate(invalid="ignore"):
        hidden = peaks.damping - g_s[peaks.design] > 0
    hp = peaks[hidden]
    hd = hp.design
    hk, hj, htop = hp.reduced_frequency, hp.branch, hp.damping - g_s[hd]
    at = np.array([np.searchsorted(-k[dn], -kn) for dn, kn in zip(hd, hk)], dtype=int)
    nk = k.shape[1]
    grid_hi = k[hd, np.clip(at - 1, 0, nk - 1)]                   # the grid's k above k*
    grid_lo = k[hd, np.clip(at, 0, nk - 1)]                       # and below it
    outer = np.full(len(hd), -np.inf)                 # stable beyond the bracket, if a root
    hrefs = hp.refs
    d, j = np.concatenate([d, hd, hd]), np.concatenate([j, hj, hj])
    lo = np.concatenate([lo, grid_lo, hk])                        # recovery, then onset
    hi = np.concatenate([hi, hk, grid_hi])
    g_lo = np.concatenate([g_lo, outer, htop])
    g_hi = np.concatenate([g_hi, htop, outer])
    refs = np.concatenate([refs, hrefs, hrefs], axis=1)
    x0 = np.concatenate([x0, np.full(2 * len(hd), np.nan)])
    kc, lc, vc = _roots(p, d, lo, hi, g_lo, g_hi, refs, x0)

    crossings: list[list[Crossing]] = [[] for _ in range(nd)]
    for n in range(len(d)):
        dn, jn = int(d[n]), int(j[n])
        if not np.isfinite(kc[n]) or lc[n].real <= 0:
            continue
        wc = 1.0 / np.sqrt(lc[n].real)
        if wc < SLOW_BRANCH * p.omega[dn, jn] or wc * p.b_ref[dn] / kc[n] > p.v_max[dn]:
            continue
        # speed rises as k falls: an onset has the lower-k end (lo) unstable
        onset = bool(g_lo[n] > 0)
        if onset:
            start = int(np.searchsorted(-k[dn], -lo[n], side="left"))        # first k <= lo
            rise = max(float(g_lo[n]), unstable_rise(excess[dn, :, jn], start, 1))
        else:
            start = int(np.searchsorted(-k[dn], -hi[n], side="right")) - 1   # last k >= hi
            rise = max(float(g_hi[n]), unstable_rise(excess[dn, :, jn], start, -1))
        kn = float(kc[n])
        if any(c.branch == jn and c.onset == onset and abs(c.reduced_frequency - kn) <= 1e-9 * kn
               for c in crossings[dn]):
            continue                   # the same crossing from two brackets of one maximum
        crossings[dn].append(Crossing(float(wc * p.b_ref[dn] / kc[n]), float(wc), float(kc[n]),
                                      jn, onset, vc[:, n], rise, resolution_reason(rise)))

    # then the maxima below each design's critical speed (its margins), and those of the
    # critical hump, between its onset and its recovery (its peak, for the hump's note)
    limit = p.v_max.copy()
    hump = np.full((nd, 3), [-1.0, np.inf, -np.inf])          # branch, k from, k to
    for n in range(nd):
        crossings[n].sort(key=lambda c: c.speed_m_s)
        first = critical_onset(crossings[n])
        if first is not None:
            limit[n] = first.speed_m_s
            end = recovery(crossings[n], first)
            if end is not None:
                hump[n] = first.branch, end.reduced_frequency, first.reduced_frequency
    k2 = np.exp(maxima.x2)
    h = hump[maxima.design]
    with np.errstate(invalid="ignore"):
        below = ~near & ((maxima.speed <= limit[maxima.design])
                         | ((maxima.branch == h[:, 0]) & (k2 > h[:, 1]) & (k2 < h[:, 2])))
    peaks = Peaks.join(peaks, _refine_maxima(p, maxima[below]))
    out = []
    for n in range(nd):
        last = w[n, -1]
        slow = np.isfinite(last) & (last < 0.05 * p.omega[n])
        div = float(np.min(V[n, -1][slow])) if slow.any() else None
        out.append(FlutterSolution(_curves(w[n], g[n], V[n], k[n]), tuple(crossings[n]), div,
                                   vec[n].transpose(2, 0, 1), peaks[peaks.design == n],
                                   float(limit[n])))
    return out


def _maxima(p: VgProblem, k: np.ndarray, g: np.ndarray, w: np.ndarray, V: np.ndarray,
            vec: np.ndarray, subsets: tuple[_SubSets, ...]) -> _Maxima:
    """Every interior local maximum of g along each tracked branch (d, nk, m) at speeds up
    to the design's ``v_max`` and frequencies at least SLOW_BRANCH of the branch's natural
    frequency, among the grid points and the sub-sets of the unclear intervals, each
    against its nearest samples (not yet refined: :func:`_refine_maxima`)."""
    states = [_vg_state(t.lam, t.k[:, :, None], p.b_ref[t.design, None, None]) for t in subsets]
    # each grid point's nearest samples in k: the grid's neighbours, or the sub-sets of an
    # unclear interval next to it
    left, right = np.full(g.shape, np.nan), np.full(g.shape, np.nan)
    k_left, k_right = np.full(k.shape, np.nan), np.full(k.shape, np.nan)
    left[:, 1:], k_left[:, 1:] = g[:, :-1], k[:, :-1]
    right[:, :-1], k_right[:, :-1] = g[:, 1:], k[:, 1:]
    for t, (_, gs, _) in zip(subsets, states):
        right[t.design, t.index], k_right[t.design, t.index] = gs[:, 0], t.k[:, 0]
        left[t.design, t.index + 1], k_left[t.design, t.index + 1] = gs[:, -1], t.k[:, -1]
    with np.errstate(invalid="ignore"):
        peak = (np.isfinite(left) & np.isfinite(g) & np.isfinite(right)
                & (g > left) & (g >= right) & (V <= p.v_max[:, None, None])
                & (w >= SLOW_BRANCH * p.omega[:, None, :]))
    d, i, j = np.nonzero(peak)
    on_grid = len(d)
    # k falls along a V-g branch: the bracket runs from the right neighbour to the left;
    # per maximum: design, branch, grid index, x1 < x2 < x3 (ln k), g there
    parts = [(d, j, i, np.log(k_right[d, i]), np.log(k[d, i]), np.log(k_left[d, i]),
              g[d, i, j], right[d, i, j], left[d, i, j])]
    refs = [vec[d, i, :, j].T]
    for t, (ws, gs, Vs) in zip(subsets, states):   # and the maxima among the sub-sets
        seq = np.concatenate([g[t.design, t.index][:, None], gs,
                              g[t.design, t.index + 1][:, None]], axis=1)   # (c, s + 2, m)
        with np.errstate(invalid="ignore"):
            inner = (np.isfinite(seq[:, :-2]) & np.isfinite(gs) & np.isfinite(seq[:, 2:])
                     & (gs > seq[:, :-2]) & (gs >= seq[:, 2:])
                     & (Vs <= p.v_max[t.design, None, None])
                     & (ws >= SLOW_BRANCH * p.omega[t.design, None, :]))
        c_, s_, j_ = np.nonzero(inner)
        full = np.log(np.concatenate([k[t.design, t.index][:, None], t.k,
                                      k[t.design, t.index + 1][:, None]], axis=1))  # (c, s + 2)
        parts.append((t.design[c_], j_, t.index[c_], full[c_, s_ + 2], full[c_, s_ + 1],
                      full[c_, s_], gs[c_, s_, j_], seq[c_, s_ + 2, j_], seq[c_, s_, j_]))
        refs.append(t.vec[c_, s_, :, j_].T)
    d, j, index, x1, x2, x3, sampled, g1, g3 = (np.concatenate(c) for c in zip(*parts))
    # the highest grid point of each maximum's bracket (a sub-set's: its interval's ends)
    after = np.where(np.arange(len(d)) < on_grid, index, np.minimum(index + 1, g.shape[1] - 1))
    grid_top = np.fmax(g[d, index, j], g[d, after, j])
    return _Maxima(d, j, index, x1, x2, x3, sampled, g1, g3, np.concatenate(refs, axis=1),
                   V[d, index, j], grid_top)


@dataclass(frozen=True)
class _Maxima:
    """Sampled damping maxima (c,): design, branch, grid index, the bracket x1 < x2 < x3 in
    ln k, the sampled g at x2 and the tracked g at x1 and x3, reference vectors (m, c), the
    speed of the grid point and the highest g of the grid points it lies on or between."""

    design: np.ndarray
    branch: np.ndarray
    index: np.ndarray
    x1: np.ndarray
    x2: np.ndarray
    x3: np.ndarray
    sampled: np.ndarray
    g1: np.ndarray
    g3: np.ndarray
    refs: np.ndarray
    speed: np.ndarray
    grid_top: np.ndarray

    def __getitem__(self, sel) -> _Maxima:
        return _items(self, sel)


def _refine_maxima(p: VgProblem, found_: _Maxima) -> Peaks:
    """The maxima refined on their branches (in ln k within their brackets, each root
    picked by correlation with its reference vector), all designs at once."""
    d, j, index, sampled = found_.design, found_.branch, found_.index, found_.sampled
    x1, x2, x3, refs = found_.x1, found_.x2, found_.x3, found_.refs.copy()
    zero = np.zeros(len(d))
    if not len(d):
        return Peaks(d, j, index, zero, zero, zero, zero, sampled, zero, zero, refs)

    def damping(x, n):
        return p.excess(d[n], np.exp(x)[:, None], refs[:, n], zero[n])[0][:, 0]

    first = refine.maxima(damping, x1, x2, x3, PEAK_XTOL, (found_.g1, sampled, found_.g3),
                          PEAK_STEP)
    found, ok = first.x, first.ok
    if not ok.all():
        # a bracket too wide for the branch's vector to pick it all along: sampled on
        # SUB_POINTS between the grid points (one solve), followed by MAC outward from the
        # middle, then refined from the best sample
        f = np.flatnonzero(~ok)
        xs = np.linspace(x1[f], x3[f], SUB_POINTS + 2, axis=1)            # (c, s)
        lam_s, vec_s = p.eig(d[f], np.exp(xs))
        middle = (SUB_POINTS + 1) // 2
        gs = np.full(xs.shape, np.nan)
        vs = np.empty(xs.shape + (refs.shape[0],), complex)
        for side in (range(middle, xs.shape[1]), range(middle, -1, -1)):
            ref = refs[:, f]
            for s in side:
                lj, vj = _pick(lam_s[:, s:s + 1], vec_s[:, s:s + 1], ref)
                gs[:, s], vs[:, s] = _damping(lj[:, 0]), vj[:, 0]
                ref = vj[:, 0].T
        best = np.clip(np.nanargmax(np.where(np.isfinite(gs), gs, -np.inf), axis=1), 1,
                       SUB_POINTS)
        rows = np.arange(len(f))
        refs[:, f] = vs[rows, best].T
        found[f] = refine.maxima(lambda x, n: damping(x, f[n]), xs[rows, best - 1],
                                 xs[rows, best], xs[rows, best + 1], PEAK_XTOL,
                                 step_range=PEAK_STEP).x
    kp = np.exp(found)
    gp, lam, _ = p.excess(d, kp[:, None], refs, zero)
    re = lam[:, 0].real
    wp = np.where(re > 0, 1.0 / np.sqrt(np.where(re > 0, re, 1.0)), np.nan)
    return Peaks(d, j, index, gp[:, 0], wp, wp * p.b_ref[d] / kp, kp, sampled, np.exp(x1),
                 np.exp(x3), refs)


def _roots(p: VgProblem, design: np.ndarray, lo: np.ndarray, hi: np.ndarray,
           g_lo: np.ndarray, g_hi: np.ndarray, refs: np.ndarray, start: np.ndarray):
    """Where the branches of ``refs`` (m, c) reach g = g_s of their ``design`` (c,) inside
    [lo, hi] (c,), where g - g_s is ``g_lo`` and ``g_hi`` (opposite signs; ±inf: known by
    sign only), all at once (:func:`refine.roots` in ln k from ``start`` where finite, each
    evaluation picking the root that correlates with the reference vector). Returns k (c,),
    λ (c,), vectors (m, c); k is NaN where the branch was lost (the bracket closed on a jump
    from one branch to another, or Re λ <= 0)."""
    c = len(design)
    if not c:
        return np.zeros(0), np.zeros(0, complex), np.zeros((p.omega.shape[1], 0), complex)
    g_s = p.structural_damping[design]

    def excess(x, n):
        return p.excess(design[n], np.exp(x)[:, None], refs[:, n], g_s[n])[0][:, 0]

    with np.errstate(invalid="ignore"):
        found = refine.roots(excess, np.log(lo), np.log(hi), g_lo, g_hi, ROOT_XTOL, start)
    root = np.exp(found.x)
    lost = ~found.ok | ~np.isfinite(root)
    _, lam, vec = p.excess(design, np.where(lost, lo, root)[:, None], refs, g_s)
    return np.where(lost, np.nan, root), lam[:, 0], vec[:, 0].T


def pk_step(omega2, Q, density, b_ref, V, k, refs, g_s, tol=1e-9, iterations=60):
    """Converge c tracked p-k roots: each at speed V (scalar or (c,)) from reduced frequency
    ``k`` (c,) on the root that best correlates with its reference vector ``refs`` (m, c)
    (every branch at one speed: c = m, ``refs`` the previous vectors). Returns p (c,),
    k (c,), vectors (m, c)."""
    tracks = np.arange(len(k))
    V = np.asarray(V, dtype=float)
    q = (0.5 * density * V * V)[..., None, None] if V.ndim else 0.5 * density * V * V
    stiff = np.diag(omega2 * (1 + 1j * g_s))[None]
    pref = refs / np.linalg.norm(refs, axis=0)
    k_old = r_old = None
    for _ in range(iterations):
        Keff = stiff - q * Q(k)                                            # one per track
        nu, X = np.linalg.eig(Keff)
        corr = np.abs(np.einsum("ij,jic->jc", pref.conj(), X)) ** 2       # (track, candidate)
        c = np.argmax(corr / np.sum(np.abs(X) ** 2, axis=1), axis=1)
        nu_j = nu[tracks, c]
        p = 1j * np.sqrt(nu_j)
        static = p.imag <= 1e-9 * np.sqrt(omega2.max())      # static branch: the unstable real root
        p = np.where(static, np.sqrt(np.maximum(-nu_j.real, 0.0)) + 0j, p)
        residual = np.maximum(p.imag * b_ref / V, K_FLOOR) - k
        if np.max(np.abs(residual) / np.maximum(k, 1e-6)) < tol:
            break
        step = residual.copy()                     # fixed point, accelerated by secant
        if k_old is not None:
            slope = (residual - r_old) / np.where(k != k_old, k - k_old, 1.0)
            ok = (k != k_old) & (np.abs(slope) > 1e-3) & ~static
            step = np.where(ok, -residual / np.where(ok, slope, 1.0), residual)
        k_old, r_old = k, residual
        k = np.maximum(k + step, K_FLOOR)
    return p, k, X[tracks, :, c].T


PK_GUESS_STEP = 0.05
"""The most the p-k sweep's extrapolated guess may move a track's frequency from one speed
to the next (relatively); beyond it the guess keeps the frequency."""


def pk(omega: np.ndarray, Q: AeroFn, density: float, b_ref: float, *, v_max: float,
       structural_damping: float = 0.0, count: int = 120) -> FlutterSolution:
    """The p-k method over speeds up to ``v_max``, crossings refined by Brent's method on V;
    arguments as :func:`vg`."""
    omega2 = omega**2
    m = len(omega)
    speeds = np.linspace(v_max / count, v_max, count)
    k = omega * b_ref / speeds[0]
    prev = np.eye(m, dtype=complex)
    ps, ks, vecs = [], [], []
    for n, V in enumerate(speeds):
        p, k, prev = pk_step(omega2, Q, density, b_ref, V, k, prev, structural_damping)
        ps.append(p)
        ks.append(k)
        vecs.append(prev)
        # the next speed's guess: each track's frequency (k V, ∝ ω) extrapolated from this
        # speed and up to two before it (equal speed steps: the parabola through them);
        # held where that moves it more than PK_GUESS_STEP (a branch falling towards
        # divergence: a bolder guess can land on the static root instead)
        w = [kk * vv for kk, vv in zip(ks[-3:], speeds[max(n - 2, 0):n + 1])]
        guess = (w[-1] if len(w) == 1 else 2.0 * w[-1] - w[-2] if len(w) == 2
                 else 3.0 * w[-1] - 3.0 * w[-2] + w[-3])
        guess = np.where(np.abs(guess - w[-1]) <= PK_GUESS_STEP * w[-1], guess, w[-1])
        k = np.maximum(guess / (V + speeds[0]), K_FLOOR)
    P, Ks = np.array(ps), np.array(ks)                                  # (nv, m)
    sigma = P.real
    damping = 2 * sigma / np.maximum(P.imag, 1e-300)
    crossings = []
    for j in range(m):
        for i in range(count - 1):
            a, b = sigma[i, j], sigma[i + 1, j]
            if np.sign(a) == np.sign(b) or a == b:
                continue
            onset = bool(a < 0 < b)
            rise = unstable_rise(damping[:, j], i + 1, 1) if onset else unstable_rise(damping[:, j], i, -1)
            reason = resolution_reason(rise)
            start = (speeds[i], speeds[i + 1], Ks[i] * speeds[i], Ks[i + 1] * speeds[i + 1],
                     vecs[i])

            def solve(s, start=start):
                # from the frequencies (k V) of the two speeds around, interpolated at s
                v0, v1, w0, w1, refs = start
                t = (s - v0) / (v1 - v0)
                guess = np.maximum((1.0 - t) * w0 + t * w1, K_FLOOR * s)
                return pk_step(omega2, Q, density, b_ref, s, guess / s, refs, structural_damping)

            if not reason:
                try:
                    mid = brentq(lambda s, j=j, solve=solve: solve(s)[0][j].real, speeds[i],
                                 speeds[i + 1], xtol=1e-10 * speeds[i + 1], rtol=1e-12)
                except ValueError:       # the re-solved ends do not change sign: round-off
                    reason = "its sign change does not survive re-solving (round-off)"
            if reason:                   # not refined: where the grid's sign change puts it
                t = a / (a - b)
                mid = speeds[i] + t * (speeds[i + 1] - speeds[i])
                wc = P.imag[i, j] + t * (P.imag[i + 1, j] - P.imag[i, j])
                kc, vc = Ks[i, j] + t * (Ks[i + 1, j] - Ks[i, j]), vecs[i][:, j]
            else:
                pm, km, vm = solve(mid)
                wc, kc, vc = pm[j].imag, km[j], vm[:, j]
                reason = resolution_reason(rise, kc)
            if wc < SLOW_BRANCH * omega[j]:
                continue
            crossings.append(Crossing(float(mid), float(wc), float(kc), j, onset, vc, rise, reason))
    crossings.sort(key=lambda c: c.speed_m_s)
    curves = Curves("pk", np.broadcast_to(speeds, (m, count)).copy(), damping.T, P.imag.T, Ks.T)
    return FlutterSolution(curves, tuple(crossings), None, np.array(vecs).transpose(2, 0, 1))
