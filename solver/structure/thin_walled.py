"""Closed-section thin-walled theory of a built-up box (``docs/formulation.md`` §3.7).

Each wall (a cover piece between two stations, or a web) is a laminated plate strip with its
own axes: x along the span, s along the wall, n = x × s. Covers have s = +y along their cubic
mid-line (n ≈ +z), webs s = +z (n = -y). The section is rigid in its own plane; warping is
free (Saint-Venant). The beam strains are e = (ε, κ_w, κ_v, τ′) about an origin (y₀, z₀):

    ε_x = ε + z κ_w + y κ_v,   κ_x = n_z κ_w + n_y κ_v,   κ_xs = 2 τ′               (wall strains)

The hoop force vanishes in every wall (N_s = 0). Around each closed cell c the shear flow
N_xs = q_c and the hoop moment M_s = μ_c are constant (their differences in a shared web),
and zero on open branches; they are fixed by the cell's compatibility,

    ∮ γ_xs ds = -2 A_c τ′   (the warping closes),      ∮ κ_s ds = 0   (the contour closes),

which is Kollár & Pluzsik's (2002) closed-section theory. Eliminating q, μ gives the 4×4
stiffness S = K* + Gᵀ F⁻¹ G, K* the walls with N_s = N_xs = M_s = 0, F the cells'
flexibilities, G the free strains the beam strains cause around each cell.

Everything is vectorised over n stations; a box has at most 3 + 3 cover pieces, 4 webs and 3
cells.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np

from solver.structure.laminate import ply_arrays, ply_faces, thickness_moments
from solver.structure.linalg import solve_or_pinv

COVER_POINTS = 4
"""Gauss points per wall (a cover piece between two stations, or a web): 4 integrate the
default wing's cubic covers to 1e-11 of 10 points."""

_KIN = [0, 3, 5]      # wall strains set by the beam: ε_x, κ_x, κ_xs
_FREE = [1, 2, 4]     # wall strains left free: ε_s, γ_xs, κ_s (N_s = 0; N_xs, M_s per cell)
_KK, _KF, _FF = np.ix_(_KIN, _KIN), np.ix_(_KIN, _FREE), np.ix_(_FREE, _FREE)


@dataclass(frozen=True)
class WallMatrices:
    """Laminates split by what the beam fixes, for any leading shape (..., e.g. (n, walls)):
    ``W`` (..., 3, 3) the stiffness of (ε_x, κ_x, κ_xs) with N_s = N_xs = M_s = 0; ``C``
    (..., 2, 2) the compliance of (γ_xs, κ_s) to (N_xs, M_s); ``H`` (..., 2, 3) the
    (γ_xs, κ_s) that (ε_x, κ_x, κ_xs) cause with N_s = N_xs = M_s = 0 (entering with a minus
    sign); ``alive`` (...) False where every ply is lost (a cell through it is open)."""

    W: np.ndarray
    C: np.ndarray
    H: np.ndarray
    alive: np.ndarray

    @classmethod
    def of(cls, abd: np.ndarray) -> WallMatrices:
        kk, kf, ff = abd[..., _KK[0], _KK[1]], abd[..., _KF[0], _KF[1]], abd[..., _FF[0], _FF[1]]
        alive = abd[..., 0, 0] + abd[..., 2, 2] + abd[..., 1, 1] > 0.0   # A11 + A22 + A66
        ff = np.where(alive[..., None, None], ff, np.eye(3))     # a lost wall: no stiffness
        inv = np.linalg.inv(ff)
        fk = np.swapaxes(kf, -1, -2)
        return cls(kk - kf @ inv @ fk, inv[..., 1:, 1:], (inv @ fk)[..., 1:, :], alive)

    @property
    def shear(self) -> np.ndarray:
        """The membrane shear stiffness 1/C_γγ [N/m] (...), 0 where every ply is lost."""
        c = self.C[..., 0, 0]
        return np.where(self.alive & (c > 0), 1.0 / np.where(c > 0, c, 1.0), 0.0)


@dataclass(frozen=True)
class Walls:
    """The walls of a box at n stations, stacked (n, w, g): mid-line points ``y``, ``z`` [m,
    from the origin], the s-tangent (``sy``, ``sz``), Gauss arc-length weights ``ds`` [m] and
    ``node`` (w, 2) the section nodes each wall runs between (0-3 top, 4-7 bottom, along s).
    Walls 0-2 are the top cover's pieces between stations 0-1, 1-2, 2-3; 3-5 the bottom's;
    then the webs at ``webs`` (station indices, increasing)."""

    y: np.ndarray
    z: np.ndarray
    sy: np.ndarray
    sz: np.ndarray
    ds: np.ndarray
    webs: tuple[int, ...]

    def at(self, rows: np.ndarray) -> Walls:
        """The walls at stations ``rows`` (n,) of these."""
        return Walls(self.y[rows], self.z[rows], self.sy[rows], self.sz[rows], self.ds[rows],
                     self.webs)

    def strain_map(self) -> np.ndarray:
        """(n, w, g, 3, 4): the wall strains (ε_x, κ_x, κ_xs) from e = (ε, κ_w, κ_v, τ′)."""
        M = np.zeros(self.y.shape + (3, 4), dtype=np.result_type(self.y, self.z, self.sy, self.sz))
        M[..., 0, 0] = 1.0
        M[..., 0, 1] = self.z
        M[..., 0, 2] = self.y
        M[..., 1, 1] = self.sy           # n_z = s_y
        M[..., 1, 2] = -self.sz          # n_y = -s_z
        M[..., 2, 3] = 2.0
        return M


@dataclass(frozen=True)
class Section:
    """The thin-walled section at n stations: ``S`` (n, 4, 4) the stiffness of
    (ε, κ_w, κ_v, τ′) about the origin; ``shear_centre`` (n, 2) its (y, z) from the origin
    (Trefftz: the pole of the principal warping function, walls weighted by their axial
    stiffness); ``warping_rigidity`` (n,) EΓ = ∫ EA ω² ds [N m⁴] of that warping;
    ``polar_shear`` (n,) ∫ G t r_n² ds [N m²] about the shear centre (Benscoter's I_p);
    ``cells`` the number of closed cells."""

    S: np.ndarray
    shear_centre: np.ndarray
    warping_rigidity: np.ndarray
    polar_shear: np.ndarray
    cells: int


@cache
def _gauss(g: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights on [-1, 1] and the matrix of cumulative integrals
    ∫_{-1}^{x_i} ℓ_j (exact at the nodes for polynomials of degree < g)."""
    x, w = np.polynomial.legendre.leggauss(g)
    cumulative = np.zeros((g, g))
    for j in range(g):
        lj = np.polynomial.polynomial.Polynomial.fromroots(np.delete(x, j))
        lj = lj / lj(x[j])
        integral = lj.integ()
        cumulative[:, j] = integral(x) - integral(-1.0)
    return x, w, cumulative


def box_walls(ys: np.ndarray, ct: np.ndarray, cb: np.ndarray, zt: np.ndarray, zb: np.ndarray,
              webs: tuple[int, ...], origin: tuple[np.ndarray, np.ndarray]) -> Walls:
    """The walls of a box: stations ``ys`` (n, 4) [m from the leading edge], the covers' cubic
    mid-lines ``ct``, ``cb`` (n, 4) (file datum) and their heights ``zt``, ``zb`` (n, 4) at the
    stations, webs at station indices ``webs``; coordinates from ``origin`` (y₀, z₀) (n,)."""
    x, w, _ = _gauss(COVER_POINTS)
    lo, hi = ys[:, None, :3, None], ys[:, None, 1:, None]               # (n, 1, 3, 1)
    half = 0.5 * (hi - lo)
    y = 0.5 * (hi + lo) + half * x                                      # (n, 1, 3, g)
    c = np.stack([ct, cb], 1)[:, :, None, :]                            # (n, 2, 1, 4): top, bottom
    z = c[..., :1] + y * (c[..., 1:2] + y * (c[..., 2:3] + y * c[..., 3:4]))
    slope = c[..., 1:2] + y * (2 * c[..., 2:3] + 3 * y * c[..., 3:4])
    root = np.sqrt(1.0 + slope**2)
    n, g = ys.shape[0], len(x)
    shape = (n, 6, g)
    cover = (np.broadcast_to(y, (n, 2, 3, g)).reshape(shape), z.reshape(shape),
             (1.0 / root).reshape(shape), (slope / root).reshape(shape),
             (half * w * root).reshape(shape))
    at = list(webs)
    z_lo, z_hi = zb[:, at, None], zt[:, at, None]
    web_half = 0.5 * (z_hi - z_lo)
    wz = 0.5 * (z_hi + z_lo) + web_half * x                             # (n, k, g)
    ones = np.ones_like(wz)
    web = (ys[:, at, None] * ones, wz, 0.0 * ones, ones, web_half * w * ones)
    y0, z0 = origin[0][:, None, None], origin[1][:, None, None]
    Y, Z, SY, SZ, DS = (np.concatenate([a, b], 1) for a, b in zip(cover, web))
    return Walls(Y - y0, Z - z0, SY, SZ, DS, tuple(webs))


def _incidence(webs: tuple[int, ...]) -> np.ndarray:
    """(walls, cells): +1 where a wall's s runs along its cell's counter-clockwise contour
    (in the y-z plane), -1 against it, 0 outside it. Cells lie between consecutive webs."""
    cells = list(zip(webs[:-1], webs[1:]))
    sign = np.zeros((6 + len(webs), len(cells)))
    for c, (lo, hi) in enumerate(cells):
        sign[lo:hi, c] = -1.0                    # top pieces: the contour runs -y
        sign[3 + lo:3 + hi, c] = 1.0             # bottom pieces: +y
        sign[6 + webs.index(hi), c] = 1.0        # right web: +z
        sign[6 + webs.index(lo), c] = -1.0       # left web: -z
    sign.setflags(write=False)
    return sign


@cache
def _pairs(webs: tuple[int, ...]) -> np.ndarray:
    """(cells², walls): σ_wc σ_wd, the cell pairs a wall's flexibility couples."""
    sign = _incidence(webs)
    out = np.einsum("wc,wd->cdw", sign, sign).reshape(-1, sign.shape[0])
    out.setflags(write=False)
    return out


K_CHUNK = 1024
"""Stations whose wall terms (90 x 16 each, 11.5 kB) are formed, and rows for which they are
gathered, at once when K is formed (about 12 MB each)."""


def box_section(walls: Walls, mats: WallMatrices, booms: tuple | None = None,
                rows: np.ndarray | None = None) -> Section:
    """The thin-walled section of a box of ``walls`` with laminates ``mats`` (n, w) (see
    :meth:`WallMatrices.of`); ``booms`` (y, z (n, b) from the origin, EA (n, b) or (b,) [N], node (b,)
    0-7) axial members (stringers) at the section nodes (0-3 top, 4-7 bottom). ``rows`` (n,):
    the station of ``walls`` (given at u distinct stations) of each row (None: n = u, in order);
    the geometry's own terms are formed once a station."""
    u, w, g = walls.ds.shape
    rows = np.arange(u) if rows is None else rows
    n = len(rows)
    M = walls.strain_map()                                              # (u, w, g, 3, 4)
    # K = Σ_wg ds Mᵀ W M = Σ_w Σ_ij W_ij G_wij, G_wij = Σ_g ds M_i ⊗ M_j of each station
    # (the geometry's, formed once a station), K_CHUNK stations and rows at a time
    Wf = mats.W.reshape(n, 1, w * 9)
    K = np.empty((n, 16), dtype=np.result_type(Wf, M))          # complex W: complex steps
    for lo in range(0, u, K_CHUNK):
        Mf = M[lo:lo + K_CHUNK].reshape(-1, g, 12)
        G = np.swapaxes(Mf * walls.ds[lo:lo + K_CHUNK].reshape(-1, g, 1), 1, 2) @ Mf
        G = G.reshape(-1, w, 3, 4, 3, 4).transpose(0, 1, 2, 4, 3, 5).reshape(-1, w * 9, 16)
        mine = np.flatnonzero((rows >= lo) & (rows < lo + K_CHUNK))
        for first in range(0, len(mine), K_CHUNK):
            at = mine[first:first + K_CHUNK]
            K[at] = (Wf[at] @ G[rows[at] - lo])[:, 0]
    K = K.reshape(n, 4, 4)
    if booms is not None:
        by, bz, EA, _ = booms
        h = np.stack([np.ones_like(by), bz, by, np.zeros_like(by)], axis=-1)   # (n, b, 4)
        K += np.einsum("nb,nbi,nbj->nij", np.broadcast_to(EA, by.shape), h, h)
    sign = _incidence(walls.webs)
    nc = sign.shape[1]
    flows = np.zeros((n, 0, 4))
    S = K
    if nc:
        length = walls.ds.sum(2)[rows]                                  # (n, w)
        J = mats.H @ (walls.ds[..., None, None] * M).sum(2)[rows]        # (n, w, 2, 4)
        LC = (length[..., None, None] * mats.C).reshape(n, -1, 4)        # (n, w, 2·2)
        F = (_pairs(walls.webs) @ LC).reshape(n, nc, nc, 2, 2).transpose(0, 1, 3, 2, 4)
        G = (sign.T @ J.reshape(n, -1, 8)).reshape(n, nc, 2, 4)
        top, bottom = slice(0, 3), slice(3, 6)
        strip = (walls.ds[:, top] * walls.sy[:, top] * (walls.z[:, top] - walls.z[:, bottom])).sum(2)
        G[:, :, 0, 3] -= 2.0 * strip[rows] @ np.abs(sign[:3])           # 2 A_c
        F = F.reshape(n, 2 * nc, 2 * nc)
        G = G.reshape(n, 2 * nc, 4)
        if not mats.alive.all():    # a cell through a wall that lost every ply is open
            open_cell = ((~mats.alive)[:, :, None] & (sign != 0)[None]).any(1)
            open_cell = np.repeat(open_cell, 2, 1)                      # (n, 2 nc)
            F = np.where(open_cell[:, :, None] | open_cell[:, None, :], 0.0, F)
            F[:, np.arange(2 * nc), np.arange(2 * nc)] += open_cell
            G = np.where(open_cell[:, :, None], 0.0, G)
        flows = solve_or_pinv(F, G)                                     # (q, μ) per unit e
        S = K + np.swapaxes(G, 1, 2) @ flows
        S = 0.5 * (S + np.swapaxes(S, 1, 2))
    centre, rigidity, polar = _warping(walls.at(rows), mats, sign, flows, booms)
    return Section(S, centre, rigidity, polar, nc)


@cache
def _paths(webs: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray]:
    """How ω at each wall's start (w, w) and at each section node (8, w) follows from the
    walls' rises ω(end) - ω(start): from top node 0 along the top cover, down the first web,
    then along the bottom cover both ways (without webs, the bottom starts afresh at node 4)."""
    w = 6 + len(webs)
    rise = np.eye(w)
    top = [np.zeros(w)]
    for k in range(3):
        top.append(top[k] + rise[k])
    bottom: list = [None] * 4
    first = webs[0] if webs else 0
    bottom[first] = top[first] - rise[6] if webs else np.zeros(w)
    for k in range(first, 3):
        bottom[k + 1] = bottom[k] + rise[3 + k]
    for k in range(first - 1, -1, -1):
        bottom[k] = bottom[k + 1] - rise[3 + k]
    starts = np.stack(top[:3] + bottom[:3] + [top[st] - rise[6 + j] for j, st in enumerate(webs)])
    nodes = np.stack(top + bottom)
    for a in (starts, nodes):
        a.setflags(write=False)
    return starts, nodes


def _warping(walls: Walls, mats: WallMatrices, sign, flows, booms) -> tuple[np.ndarray, ...]:
    """Trefftz shear centre (n, 2), EΓ (n,) from the warping of a unit twist rate, and the
    walls' polar shear rigidity ∫ G t r² ds (n,) [N m²] about the shear centre.

    ∂ω/∂s = γ_xs + r_n along each wall (r_n = y s_z - z s_y), integrated from the first top
    node along the top cover, down the first web and along the bottom cover (the cells'
    compatibility makes every other path agree); without webs the bottom cover starts
    afresh. ω is made orthogonal to 1, ȳ, z̄ with the walls' axial stiffness as weight; the
    linear part removed gives the pole."""
    n = walls.y.shape[0]
    _, w_gauss, cumulative = _gauss(COVER_POINTS)
    q = flows[..., 3].reshape(n, -1, 2)                                 # (q, μ) per cell
    p = sign @ q                                                        # per wall (N_xs, M_s)
    gamma = (mats.C[..., 0, :] * p).sum(-1) - 2.0 * mats.H[..., 0, 2]
    rate = gamma[..., None] + walls.y * walls.sz - walls.z * walls.sy   # (n, w, g)
    rise = (walls.ds * rate).sum(2)                                     # ω(end) - ω(start)
    local = (walls.ds / w_gauss * rate) @ cumulative.T                  # ω - ω(start), (n, w, g)
    starts, nodes_of = _paths(walls.webs)
    start = rise @ starts.T                                             # ω at each wall's start
    omega = start[..., None] + local                                    # (n, w, g)
    Wt = mats.W[..., None, 0, 0] * walls.ds
    Y, Z = walls.y, walls.z
    flat = [a.reshape(n, -1) for a in (Wt, Y, Z, omega)]
    if booms is not None:
        by, bz, EA, nodes = booms
        node_omega = rise @ nodes_of[nodes].T
        flat = [np.concatenate([a, b], 1) for a, b in zip(flat, (np.broadcast_to(EA, by.shape),
                                                                  by, bz, node_omega))]
    Wt, Y, Z, omega = flat
    total = np.maximum(Wt.sum(1), 1e-300)

    def mean(f: np.ndarray) -> np.ndarray:
        return ((Wt * f).sum(1) / total)[:, None]

    yb, zb = Y - mean(Y), Z - mean(Z)
    Iyy, Izz, Iyz = ((Wt * a * b).sum(1) for a, b in ((yb, yb), (zb, zb), (yb, zb)))
    # ω_S = ω_O - y_S z + z_S y + C orthogonal to ȳ and z̄:
    # [-Iyz Iyy; -Izz Iyz] (y_S, z_S) = -(∫ω ȳ, ∫ω z̄), solved by Cramer's rule
    Oy, Oz = (Wt * omega * yb).sum(1), (Wt * omega * zb).sum(1)
    det = Iyy * Izz - Iyz**2
    safe = np.where(det > 0, det, 1.0)
    yS = np.where(det > 0, (Iyy * Oz - Iyz * Oy) / safe, 0.0)
    zS = np.where(det > 0, (Iyz * Oz - Izz * Oy) / safe, 0.0)
    OS = omega - yS[:, None] * Z + zS[:, None] * Y
    OS = OS - mean(OS)
    arm = (walls.y - yS[:, None, None]) * walls.sz - (walls.z - zS[:, None, None]) * walls.sy
    polar = (walls.ds * mats.shear[..., None] * arm**2).sum((1, 2))
    return np.stack([yS, zS], 1), (Wt * OS**2).sum(1), polar


def laminate_abd(plies, factors: np.ndarray, *, downward: bool = True,
                 web: bool = False) -> np.ndarray:
    """ABD (n, 6, 6) of ``plies`` about their mid-surface at n stations, each ply's stiffness
    scaled by ``factors`` (n, P) (see :func:`stack_abd`); ``web``: the plies' angles are a
    web's (see :func:`web_stiffness`)."""
    arr = ply_arrays(plies)
    Qbar = web_stiffness(arr["Qbar"]) if web else arr["Qbar"]
    factors = np.asarray(factors)
    return stack_abd(np.broadcast_to(Qbar, factors.shape + (3, 3)), arr["thickness"], factors,
                     downward=downward)


def web_stiffness(Qbar: np.ndarray) -> np.ndarray:
    """Q̄ (..., 3, 3) [Pa] of web plies from the covers' Q̄ (..., 3, 3) at the same angles.
    Cover angles are positive from x towards the leading edge (-s), web angles from x towards
    the top (+s): a web ply's Q̄ is the cover formula's at -θ, whose Q̄16 and Q̄26 (odd in θ)
    change sign, exactly."""
    return Qbar * _MIRROR


_MIRROR = np.array([[1.0, 1.0, -1.0], [1.0, 1.0, -1.0], [-1.0, -1.0, 1.0]])


def stack_abd(Qbar: np.ndarray, thickness: np.ndarray, factors: np.ndarray, *,
              downward: bool = True) -> np.ndarray:
    """ABD (n, 6, 6) about their mid-surface of n laminates of plies ``Qbar`` (n, P, 3, 3)
    [Pa] and ``thickness`` (P,) [m], each ply's stiffness scaled by ``factors`` (n, P). Plies
    are listed from the +n face (``downward``: covers' top, webs' forward face) or from the
    -n face (bottom cover). Cover angles are positive from x towards the leading edge (-s);
    a web's Q̄ is :func:`web_stiffness`'s."""
    t = thickness
    lo, hi = ply_faces(t, t.sum() / 2 if downward else -t.sum() / 2, downward=downward)
    A, B, D = (m[:, None, None] * Qbar for m in thickness_moments(lo, hi))     # (n, P, 3, 3)
    terms = np.concatenate([np.concatenate([A, B], -1), np.concatenate([B, D], -1)], -2)
    return np.einsum("np,npij->nij", factors, terms)
