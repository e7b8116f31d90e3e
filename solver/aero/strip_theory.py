"""Swept-strip aerodynamic kernels: Theodorsen's function and the coefficients of Eq. (18).

Strip theory of Barmby, Cunningham & Garrick (NACA Rep. 1014) with Yates's modification
(NACA RM L57L10: section lift slope ``c_la`` and aerodynamic centre ``a_c`` from a steady
lifting-surface method, and the downwash point ``d = a_c + c_la/(2 pi)`` in place of the
three-quarter chord). Derivation and sources: ``docs/aerodynamics.md``.

Conventions: strips normal to the reference axis; ``b`` the semichord normal to the axis [m];
``a``, ``a_c``, ``d`` in semichords aft of the midchord; ``w`` up, ``tau`` leading edge up,
``theta = dw/dx`` and ``tau' = dtau/dx`` along the axis, root to tip; sweep positive aft, so
that the spanwise flow ``V sin(sweep)`` runs outboard on a swept-back wing. Harmonic motion
``e^{i omega t}``. Lift per unit span ``L`` [N/m] up, moment ``M`` [N m/m] about the reference
axis, leading edge up::

    L = rho omega^2 (L_w w + L_tau tau + L_theta theta + L_tau' tau')
    M = rho omega^2 (M_w w + M_tau tau + M_theta theta + M_tau' tau')

Pure numpy + scipy; arrays in, arrays out.
"""
from __future__ import annotations

import numpy as np
from scipy.special import j0, j1, y0, y1

#: Order of the first axis of :func:`strip_coefficients` and :func:`steady_strip_coefficients`.
COEFFICIENT_NAMES = ("L_w", "L_tau", "L_theta", "L_tau'", "M_w", "M_tau", "M_theta", "M_tau'")

# Below this reduced frequency Y_1(k) overflows; 1 - C(k) ~ k ln k is then far below eps.
_K_TINY = 1e-300


def theodorsen(k) -> np.ndarray:
    """Theodorsen's function C(k) = H1(2)(k) / (H1(2)(k) + i H0(2)(k)), exact.

    ``k`` [-]: reduced frequency omega b / V, any shape, k >= 0 (``inf`` allowed). Returns a
    complex array of the same shape; C(0) = 1 exactly, C(inf) = 1/2.
    Computed as 1 / (1 + i H0/H1), which stays finite as H1 grows like 2/(pi k), with
    H_n(2)(k) = J_n(k) - i Y_n(k) for real k (the real-argument Bessel functions, several times
    faster than the complex Hankel routine).
    """
    k = np.asarray(k, dtype=float)
    lo, hi = (k.min(), k.max()) if k.size else (1.0, 1.0)
    if np.isnan(lo):
        raise ValueError("theodorsen: reduced frequency k is NaN")
    if lo < 0:
        raise ValueError(f"theodorsen: reduced frequency k must be >= 0, got min {lo!r}")
    if lo >= _K_TINY and hi < np.inf:                # every k regular: the solvers' case
        return _regular_theodorsen(k)
    regular = (k >= _K_TINY) & np.isfinite(k)
    c = _regular_theodorsen(np.where(regular, k, 1.0))
    return np.where(regular, c, np.where(np.isinf(k), 0.5 + 0j, 1.0 + 0j))


def _regular_theodorsen(k: np.ndarray) -> np.ndarray:
    """C(k) of finite k >= _K_TINY: 1 / (1 + i H0/H1)."""
    h0 = j0(k) - 1j * y0(k)
    h1 = j1(k) - 1j * y1(k)
    return 1.0 / (1.0 + 1j * h0 / h1)


def downwash_point(a_c, lift_slope) -> np.ndarray:
    """Downwash (collocation) point d = a_c + c_la/(2 pi), semichords aft of midchord.

    ``a_c``: aerodynamic centre [semichords aft of midchord]; ``lift_slope`` c_la [1/rad].
    In 2-D (a_c = -1/2, c_la = 2 pi) d = 1/2, the three-quarter chord. Broadcasts.
    """
    return np.asarray(a_c, dtype=float) + np.asarray(lift_slope, dtype=float) / (2.0 * np.pi)


def _strip_inputs(b, a, a_c, lift_slope, sweep, *extra):
    """Broadcast and check the strip parameters; returns float arrays of one shape."""
    arrays = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (*extra, b, a, a_c,
                                                                         lift_slope, sweep)))
    names = ("k_loc",) * len(extra) + ("b", "a", "a_c", "lift_slope", "sweep")
    for name, v in zip(names, arrays):
        if not np.all(np.isfinite(v)):
            raise ValueError(f"strip coefficients: {name} must be finite")
    *_, b, _, _, cla, sweep = arrays
    if np.any(b <= 0):
        raise ValueError("strip coefficients: semichord b must be > 0")
    if np.any(cla <= 0):
        raise ValueError("strip coefficients: lift_slope must be > 0")
    if np.any(np.abs(sweep) >= np.pi / 2):
        raise ValueError("strip coefficients: |sweep| must be < pi/2")
    return arrays


def check_strips(b, a, a_c, lift_slope, sweep) -> None:
    """Raise ValueError, naming the parameter, unless the strip parameters are valid (finite,
    b > 0, c_la > 0, |sweep| < pi/2)."""
    _strip_inputs(b, a, a_c, lift_slope, sweep)


def strip_coefficients(k_loc, b, a, a_c, lift_slope, sweep) -> np.ndarray:
    """The eight unsteady coefficients of Eq. (18), shape (8, *broadcast shape), complex.

    ``k_loc`` = omega b / V_n, the strip's own reduced frequency (> 0; for k -> 0 use
    :func:`steady_strip_coefficients`); ``b`` semichord normal to the axis [m]; ``a`` reference
    axis, ``a_c`` aerodynamic centre [semichords aft of midchord]; ``lift_slope`` c_la normal to
    the axis [1/rad]; ``sweep`` [rad]. Order: :data:`COEFFICIENT_NAMES`. Units: L_w [m^2],
    L_tau, L_theta [m^3], L_tau' [m^4]; the M's one power of m higher.
    """
    k, b, a, a_c, cla, sweep = _strip_inputs(b, a, a_c, lift_slope, sweep, k_loc)
    if np.any(k <= 0):
        raise ValueError("strip_coefficients: k_loc must be > 0 (use steady_strip_coefficients)")
    return checked_strip_coefficients(k, b, a, a_c, cla, sweep)


COEFFICIENT_BASIS = ("1", "1/k", "1/k^2", "C/k", "C/k^2")
"""The functions of k every coefficient of Eq. (18) is a combination of
(:func:`coefficient_weights`, :func:`coefficient_basis`), C = C(k) Theodorsen's."""


def coefficient_weights(b, a, a_c, cla, sweep) -> np.ndarray:
    """The weights (8, 5, *broadcast shape), complex, of the eight coefficients of Eq. (18)
    on the functions :data:`COEFFICIENT_BASIS` of the strip's reduced frequency k, from
    strip parameters already checked (:func:`check_strips`): the k-independent half of
    :func:`checked_strip_coefficients`."""
    d = downwash_point(a_c, cla)
    t = np.tan(sweep)
    pi = np.pi
    e = a - a_c                       # aerodynamic centre ahead of the axis [semichords]
    r = 0.125 + a ** 2
    b2, b3, b4, b5 = b ** 2, b ** 3, b ** 4, b ** 5
    zero = np.zeros_like(b2 * a * cla * t)
    # (1, 1/k, 1/k², C/k, C/k²) of L_w, L_tau, L_theta, L_tau', M_w, M_tau, M_theta, M_tau'
    rows = [
        (pi * b2, zero, zero, -1j * cla * b2, zero),
        (pi * b3 * a, 1j * pi * b3, zero, 1j * cla * b3 * (d - a), cla * b3),
        (zero, -1j * pi * b3 * t, zero, zero, -cla * b3 * t),
        (zero, -1j * pi * a * b4 * t, zero, zero, cla * (d - a) * b4 * t),
        (pi * a * b3, zero, zero, -1j * cla * e * b3, zero),
        (pi * b4 * r, -1j * pi * b4 * (d - a), zero, 1j * cla * e * b4 * (d - a), cla * e * b4),
        (zero, -1j * pi * a * b4 * t, zero, zero, -cla * e * b4 * t),
        (zero, -1j * pi * b5 * r * t, -pi * b5 * d * t, zero, cla * e * (d - a) * b5 * t),
    ]
    return np.array([np.broadcast_arrays(*row) for row in rows], dtype=complex)


def coefficient_basis(k, axis: int = 0) -> np.ndarray:
    """The functions :data:`COEFFICIENT_BASIS` (5 along ``axis``), complex, of reduced
    frequencies ``k`` > 0 (finite, any shape)."""
    k = np.asarray(k, dtype=float)
    u = 1.0 / k
    cu = theodorsen(k) * u
    axis = axis % (k.ndim + 1)
    out = np.empty(k.shape[:axis] + (5,) + k.shape[axis:], dtype=complex)
    at = (slice(None),) * axis
    out[at + (0,)] = 1.0
    out[at + (1,)] = u
    out[at + (2,)] = u * u
    out[at + (3,)] = cu
    out[at + (4,)] = cu * u
    return out


def checked_strip_coefficients(k, b, a, a_c, cla, sweep) -> np.ndarray:
    """:func:`strip_coefficients` of arguments already checked (finite, k > 0, and
    :func:`check_strips`) and broadcastable: :func:`coefficient_weights` on
    :func:`coefficient_basis`."""
    w = coefficient_weights(b, a, a_c, cla, sweep)
    return np.einsum("jt...,t...->j...", w, coefficient_basis(k))


def steady_strip_coefficients(b, a, a_c, lift_slope, sweep) -> np.ndarray:
    """The k -> 0 limit of Eq. (18), shape (8, *broadcast shape), real.

    Normalised on the free-stream speed V: ``L = rho V^2 (Ls_w w + Ls_tau tau + Ls_theta w'
    + Ls_tau' tau')``, the same for M (rho omega^2 / k_loc^2 = rho V^2 cos^2(sweep) / b^2).
    Arguments as :func:`strip_coefficients`. Ls_w = Ms_w = 0. Units: Ls_tau, Ls_theta [m],
    Ls_tau' [m^2]; the M's one power of m higher.
    """
    return checked_steady_strip_coefficients(*_strip_inputs(b, a, a_c, lift_slope, sweep))


def checked_steady_strip_coefficients(b, a, a_c, cla, sweep) -> np.ndarray:
    """:func:`steady_strip_coefficients` of arguments already checked (:func:`check_strips`)
    and of one shape."""
    d = downwash_point(a_c, cla)
    cs = np.cos(sweep) ** 2
    sc = np.sin(sweep) * np.cos(sweep)
    e = b * (a - a_c)                 # aerodynamic centre ahead of the axis [m]
    zero = np.zeros_like(b)
    ltau = cla * b * cs
    ltheta = -cla * b * sc
    ltaup = cla * (d - a) * b ** 2 * sc
    mtaup = e * ltaup - np.pi * b ** 3 * d * sc
    return np.stack([zero, ltau, ltheta, ltaup, zero, e * ltau, e * ltheta, mtaup])
