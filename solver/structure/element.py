"""The 24-DOF beam element (six Hermite-cubic fields) and its condensation to 12 DOF.

Local DOF order (24): for each field of ``FIELDS`` the four Hermite values
``(f1, f1', f2, f2')``; field ``i`` occupies ``4 i .. 4 i + 3``. Strains (``docs/formulation.md`` §3):
eps_x0 = u', gamma_xy0 = beta (beta is the in-plane shear strain itself), kappa_w = -w_b'',
kappa_xy = 2 tau', kappa_v = -v'', gamma_xz = w_s'. Kinetic energy from w = w_b + w_s, tau
and the section rotation w_b' (rotary inertia); u, beta, v are condensed per element and,
being defined only up to a rigid motion there, carry no inertia.

Retained DOF order (12): ``(w_b1, w_b1', w_b2, w_b2', w_s1, w_s1', w_s2, w_s2', tau1, tau1', tau2, tau2')``.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cache, lru_cache

import numpy as np

from solver.structure.linalg import solve_or_pinv

FIELDS = ("u", "w_b", "w_s", "tau", "beta", "v")
RETAINED = np.r_[4:16]                    # w_b, w_s, tau
PINNED = np.array([0, 20, 21])            # u1, v1, v1': the condensed fields' rigid motion
CONDENSED = np.setdiff1d(np.r_[0:4, 16:24], PINNED)
GAUSS_POINTS = 5
"""Spanwise Gauss points: exact for polynomial strains (deg <= 3) times a cubic taper."""


def hermite(s: np.ndarray, L: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Hermite cubics at fractions ``s`` (g,) of elements of length ``L`` (e,).

    Returns N, dN/dx, d²N/dx², each of shape (e, g, 4), for DOFs (f1, f1', f2, f2'): the
    cubics of ``s`` once, scaled by each element's length. Read-only arrays, kept for the
    last few (s, L) asked for (a wing's stiffness, mass, strips and mode shapes all ask
    for its own, and a study's every design for the same).
    """
    s, L = np.asarray(s, dtype=float), np.asarray(L, dtype=float)
    if s.ndim != 1 or L.ndim != 1:
        raise ValueError(f"hermite: fractions and lengths must be 1-D, got {s.shape}, {L.shape}")
    return _hermite(s.tobytes(), L.tobytes())


@lru_cache(maxsize=16)
def _hermite(s_bytes: bytes, L_bytes: bytes) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    s, L = np.frombuffer(s_bytes), np.frombuffer(L_bytes)
    N = np.stack([1 - 3 * s**2 + 2 * s**3, s - 2 * s**2 + s**3, 3 * s**2 - 2 * s**3,
                  s**3 - s**2], axis=-1)
    dN = np.stack([6 * s**2 - 6 * s, 1 - 4 * s + 3 * s**2, 6 * s - 6 * s**2, 3 * s**2 - 2 * s],
                  axis=-1)
    d2N = np.stack([12 * s - 6, 6 * s - 4, 6 - 12 * s, 6 * s - 2], axis=-1)
    one, L2 = np.ones_like(L), L**2

    def per_element(*columns):
        return np.stack(columns, axis=-1)[:, None, :]                 # (e, 1, 4)

    out = (N * per_element(one, L, one, L), dN / per_element(L, one, L, one),
           d2N / per_element(L2, L, L2, L))
    for a in out:
        a.flags.writeable = False
    return out


@cache
def gauss_rule(n: int = GAUSS_POINTS) -> tuple[np.ndarray, np.ndarray]:
    """Gauss points as fractions of the element (n,) and weights summing to 1 (n,); one
    read-only pair per ``n``."""
    x, w = np.polynomial.legendre.leggauss(n)
    s, w = (x + 1) / 2, w / 2
    s.flags.writeable = w.flags.writeable = False
    return s, w


def _place(field: str, rows: np.ndarray) -> np.ndarray:
    """Embed per-field rows (..., 4) into the 24-DOF layout (..., 24)."""
    out = np.zeros(rows.shape[:-1] + (24,))
    i = 4 * FIELDS.index(field)
    out[..., i:i + 4] = rows
    return out


def strain_operator(L: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Generalised strains from the 24 DOFs at fractions ``s`` (g,) of elements ``L`` (e,).

    Returns B (e, g, 5, 24) for the 5x5 section stiffness and b_s (e, g, 24) for w_s'.
    """
    N, dN, d2N = hermite(s, L)
    B = np.stack([_place("u", dN), _place("beta", N), _place("w_b", -d2N),
                  _place("tau", 2 * dN), _place("v", -d2N)], axis=-2)
    return B, _place("w_s", dN)


def stiffness(L: np.ndarray, s: np.ndarray, w: np.ndarray, C5: np.ndarray, GA: np.ndarray) -> np.ndarray:
    """Element stiffness (e, 24, 24) from Eq. (16): ∫ (Bᵀ C5 B + GA w_s'²) dx by Gauss.

    ``C5`` (e, g, 5, 5) and ``GA`` (e, g) at the points ``s`` (g,) with weights ``w`` (g,).
    Infinite GA (Euler-Bernoulli) contributes nothing: its w_s DOFs are removed at assembly.
    """
    B, bs = strain_operator(L, s)
    wx = w[None, :] * L[:, None]
    Bt = np.swapaxes(B, -1, -2)
    K = np.einsum("eg,egij->eij", wx, Bt @ (C5 @ B))
    ga = np.where(np.isfinite(GA), GA, 0.0)
    return K + _outer(wx * ga, bs, bs)


def mass(L: np.ndarray, s: np.ndarray, w: np.ndarray, m, S, Ip, Ir) -> np.ndarray:
    """Element mass (e, 24, 24): ∫ [m w² - 2 S w τ + I_p τ² + I_r w_b'²] dx (consistent).

    ``m`` mass, ``S`` static moment, ``Ip`` polar and ``Ir`` rotary inertia, each (e, g).
    """
    N, dN, _ = hermite(s, L)
    Nw = _place("w_b", N) + _place("w_s", N)
    Nt = _place("tau", N)
    Nr = _place("w_b", dN)
    wx = w[None, :] * L[:, None]

    def outer(c, a, b):
        return _outer(wx * c, a, b)

    Mws = outer(S, Nw, Nt)
    return outer(m, Nw, Nw) - Mws - np.swapaxes(Mws, 1, 2) + outer(Ip, Nt, Nt) + outer(Ir, Nr, Nr)


def _outer(c: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Σ_g c a_i b_j (e, 24, 24) for weights c (e, g) and rows a, b (e, g, 24), formed only on
    the columns where a and b are not all zero (their fields')."""
    ia, ib = (np.flatnonzero(x.any((0, 1))) for x in (a, b))
    out = np.zeros(a.shape[:1] + (24, 24), dtype=np.result_type(c, a, b))
    out[:, ia[:, None], ib] = np.einsum("eg,egi,egj->eij", c, a[..., ia], b[..., ib])
    return out


@dataclass(frozen=True)
class Condensed:
    """Element matrices reduced to the 12 retained DOFs, with the recovery of the others.

    ``K``, ``M`` (e, 12, 12); ``recovery`` (e, 9, 12) gives the condensed DOFs
    (``CONDENSED``: u1', u2, u2', beta..., v2, v2') from the retained ones; u1, v1, v1' = 0.
    """

    K: np.ndarray
    M: np.ndarray
    recovery: np.ndarray


def condense(K24: np.ndarray, M24: np.ndarray) -> Condensed:
    """Static condensation K_r = K_rr - K_rc K_cc⁻¹ K_cr; M keeps its retained block (the
    condensed fields carry no inertia, so Guyan's transformation leaves M_rr unchanged)."""
    r, c = RETAINED, CONDENSED
    Kcc = K24[:, c][:, :, c]
    Kcr = K24[:, c][:, :, r]
    R = -solve_or_pinv(Kcc, Kcr)
    Kr = K24[:, r][:, :, r] + np.swapaxes(Kcr, 1, 2) @ R
    Kr = 0.5 * (Kr + np.swapaxes(Kr, 1, 2))
    return Condensed(Kr, M24[:, r][:, :, r], R)
