"""Classical lamination theory: ply stiffness Q, its rotation Q̄(θ) and ABD of a stack.

Angles are in radians, positive from the x axis towards the leading edge (-y). In the
x-y frame of the wing (y aft) that is a rotation of -θ, which is what the textbook Q̄
formulas (angle measured from x towards +y) receive.
"""
from __future__ import annotations

import numpy as np

from solver.model import Material


def _values(values) -> np.ndarray:
    """``values`` as a float array, or a complex one when any is complex (complex-step
    derivatives, :mod:`solver.design`)."""
    out = np.asarray(values)
    return out.astype(np.result_type(out, float), copy=False)


def reduced_stiffness(material: Material) -> np.ndarray:
    """Plane-stress reduced stiffness Q [Pa], shape (3, 3), in the ply axes (1, 2, 6)."""
    E1, E2, nu12, G12 = material.E1, material.E2, material.nu12, material.G12
    nu21 = nu12 * E2 / E1
    den = 1.0 - nu12 * nu21
    return np.array([[E1 / den, nu12 * E2 / den, 0.0],
                     [nu12 * E2 / den, E2 / den, 0.0],
                     [0.0, 0.0, G12]])


def transformed_stiffness(Q: np.ndarray, angle) -> np.ndarray:
    """Q̄ [Pa] of plies at ``angle`` (rad, wing convention), shape (*angle.shape, 3, 3).

    ``Q`` is an orthotropic ply stiffness in its material axes (Q16 = Q26 = 0), shape (3, 3)
    or (*angle.shape, 3, 3).
    """
    t = -_values(angle)  # wing convention -> textbook convention
    m, n = np.cos(t), np.sin(t)
    Q = np.broadcast_to(Q, t.shape + (3, 3))
    Q11, Q12, Q22, Q66 = Q[..., 0, 0], Q[..., 0, 1], Q[..., 1, 1], Q[..., 2, 2]
    m2, n2 = m * m, n * n
    out = np.empty(t.shape + (3, 3), dtype=np.result_type(t, Q))
    out[..., 0, 0] = Q11 * m2 * m2 + 2 * (Q12 + 2 * Q66) * m2 * n2 + Q22 * n2 * n2
    out[..., 1, 1] = Q11 * n2 * n2 + 2 * (Q12 + 2 * Q66) * m2 * n2 + Q22 * m2 * m2
    out[..., 0, 1] = out[..., 1, 0] = (Q11 + Q22 - 4 * Q66) * m2 * n2 + Q12 * (m2 * m2 + n2 * n2)
    out[..., 0, 2] = out[..., 2, 0] = ((Q11 - Q12 - 2 * Q66) * m2 * m * n
                                       + (Q12 - Q22 + 2 * Q66) * m * n2 * n)
    out[..., 1, 2] = out[..., 2, 1] = ((Q11 - Q12 - 2 * Q66) * m * n2 * n
                                       + (Q12 - Q22 + 2 * Q66) * m2 * m * n)
    out[..., 2, 2] = (Q11 + Q22 - 2 * Q12 - 2 * Q66) * m2 * n2 + Q66 * (m2 * m2 + n2 * n2)
    return out


def ply_arrays(plies) -> dict[str, np.ndarray]:
    """Stack ``plies`` (sequence of :class:`Ply`, any number of laminates' in a row) into
    arrays over the plies: one rotation for all, each material's Q formed once.

    Returns ``Qbar`` (P, 3, 3) [Pa], ``thickness`` (P,) [m], ``density`` (P,) [kg/m^3] and
    ``Gxz`` (P,) [Pa], the transverse shear modulus in the x-z plane, G13 cos² + G23 sin².
    """
    plies = tuple(plies)
    found = [p.material for p in plies]
    index: dict[int, int] = {}           # by identity: every material is alive in ``found``
    which = np.array([index.setdefault(id(m), len(index)) for m in found], dtype=int)
    materials = list({id(m): m for m in found}.values())       # in the order of ``index``
    Q = np.array([reduced_stiffness(m) for m in materials]).reshape(-1, 3, 3)[which]
    angle = _values([p.angle for p in plies])
    c2, s2 = np.cos(angle) ** 2, np.sin(angle) ** 2

    def per_ply(name: str) -> np.ndarray:
        return np.array([getattr(m, name) for m in materials], dtype=float).reshape(-1)[which]

    return {
        "Qbar": transformed_stiffness(Q, angle),
        "thickness": _values([p.thickness for p in plies]),
        "density": per_ply("density"),
        "Gxz": per_ply("G13") * c2 + per_ply("G23") * s2,
    }


def ply_faces(thickness: np.ndarray, surface, *, downward: bool = True
              ) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper face heights (..., P) [m] of plies of ``thickness`` (P,) [m] stacked
    from the outer ``surface`` height(s) [m] (any shape broadcasting to (..., 1)): downwards
    for a top cover or a laminate listed top down, upwards for a bottom cover."""
    t = _values(thickness)
    offsets = np.concatenate([[0.0], np.cumsum(t)[:-1]])
    if downward:
        hi = surface - offsets
        return hi - t, hi
    lo = surface + offsets
    return lo, lo + t


def thickness_moments(lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """∫dz, ∫z dz, ∫z² dz over each ply from ``lo`` to ``hi`` (same shapes)."""
    return hi - lo, (hi**2 - lo**2) / 2, (hi**3 - lo**3) / 3


def abd(plies, z_top: float | None = None, factors=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A [N/m], B [N], D [N m] per unit width of ``plies`` listed from the top down.

    ``z_top`` is the top surface height (default: half the thickness, i.e. z = 0 at the
    mid-plane); ``factors`` (P,) scales each ply's stiffness (1 - damage fraction).
    """
    arr = ply_arrays(plies)
    t = arr["thickness"]
    z_lo, z_hi = ply_faces(t, 0.5 * t.sum() if z_top is None else z_top)
    m0, m1, m2 = thickness_moments(z_lo, z_hi)
    Qb = arr["Qbar"] * (1.0 if factors is None else np.asarray(factors, dtype=float)[:, None, None])
    A = np.einsum("p,pij->ij", m0, Qb)
    B = np.einsum("p,pij->ij", m1, Qb)
    D = np.einsum("p,pij->ij", m2, Qb)
    return A, B, D
