"""Section stiffness and inertia of beam, plate and box sections (paper Eqs. 9-14).

Everything is vectorised over ``n`` rows (spanwise stations of one segment, or of the same
segment of several designs whose plies differ only in their angles and elastic constants: see
:func:`stacked_sections_properties`), ``G`` chordwise Gauss points and ``P`` plies.
Coordinates inside: y from the reference axis (positive aft), z from the section's geometric
(area) centroid (positive up).

Generalised strains, in this order everywhere (the 5x5 ``stiffness``):
``(eps_x0, gamma_xy0, kappa_x^w, kappa_xy, kappa_x^v)`` with kappa_x^w = -w_b'',
kappa_xy = 2 tau', kappa_x^v = -v''. The 7x7 ``DL`` of Eq. (9) also has eps_y0 (index 1)
and kappa_y (index 4).

Complex-step safe: complex ply angles or thicknesses (:mod:`solver.design`) flow through to
complex properties whose imaginary parts are the derivatives; every branch decides on real
parts and no array is created real where a complex value lands in it.
"""
from __future__ import annotations

from collections.abc import Generator
from dataclasses import dataclass
from dataclasses import fields as dc_fields
from functools import cache

import numpy as np

from solver.model import BeamSection, BoxSection, PlateSection, Segment, laminates
from solver.structure import thin_walled
from solver.structure.box_geometry import cubic_coefficients, eval_cubic, station_arrays
from solver.structure.laminate import ply_arrays, ply_faces, thickness_moments
from solver.structure.layout import chord_at, reference_offset
from solver.structure.linalg import solve_or_pinv

SHEAR_CORRECTION = 5.0 / 6.0
"""Transverse shear correction factor of laminated covers and plates."""

CHORDWISE_POINTS = 8
"""Gauss points across the box: exact for the cubic covers' D terms (degree 9 < 15)."""

_RETAINED = [0, 2, 3, 5, 6]   # DL indices kept by the N_y = M_y = 0 condensation
_CONDENSED = [1, 4]           # eps_y0, kappa_y
_OTHERS = [0, 1, 4]           # in the 5x5: eps_x0, gamma_xy0, kappa_v (free: N = 0)
_BENDING_TORSION = [2, 3]     # in the 5x5: kappa_w, kappa_xy


@dataclass(frozen=True)
class SectionProperties:
    """Section properties at ``n`` stations (leading dimension of every array).

    stiffness (n, 5, 5) condensed constitutive matrix (warping factor applied);
    DL (n, 7, 7) Eq. (9) (the paper's covers: plates, and boxes under ``theory="paper"``;
    zeros otherwise); GA (n,) transverse shear [N]; mass (n,) [kg/m]; static_moment (n,)
    [kg m/m] = ∫ρ y dA about the reference axis; polar_inertia (n,) [kg m²/m] about the
    reference axis; rotary_inertia (n,) [kg m²/m] = ∫ρ z² dA; EI_eq, GJ_eq, K_eq [N m²]
    without warping correction; B16 [N m] the covers' raw N_x-κ_xy entry (DL₁₆);
    warping_factor (n,); z_centroid (n,) [m, file datum] the geometric centroid (the z
    origin); y_reference (n,) [m from the airfoil leading edge]; chord (n,) [m]; width (n,)
    [m] of the structure; beam (n, 4, 4) [N, N m, N m²] the stiffness of (ε, κ_w, κ_v, τ′)
    about (y_reference, z_centroid), no warping correction; EA (n,) [N]; extension_twist
    (n,) [N m] the ε-τ′ coupling with both bending moments free; centroid (n, 2) the elastic
    (axial-stiffness) centroid and shear_centre (n, 2), (y [m from the airfoil leading edge],
    z [m, file datum]).
    """

    stiffness: np.ndarray
    DL: np.ndarray
    GA: np.ndarray
    mass: np.ndarray
    static_moment: np.ndarray
    polar_inertia: np.ndarray
    rotary_inertia: np.ndarray
    EI_eq: np.ndarray
    GJ_eq: np.ndarray
    K_eq: np.ndarray
    B16: np.ndarray
    warping_factor: np.ndarray
    z_centroid: np.ndarray
    y_reference: np.ndarray
    chord: np.ndarray
    width: np.ndarray
    beam: np.ndarray
    EA: np.ndarray
    extension_twist: np.ndarray
    centroid: np.ndarray
    shear_centre: np.ndarray

    @property
    def GJ_effective(self) -> np.ndarray:
        """κ_w GJ_eq [N m²]: the torsional stiffness the element uses."""
        return self.warping_factor * self.GJ_eq

    def __getitem__(self, index) -> SectionProperties:
        """The same properties at a subset of stations."""
        return SectionProperties(**{k: v[index] for k, v in self.__dict__.items()})


def condense_plane_stress(DL: np.ndarray) -> np.ndarray:
    """Eqs. (12)-(14): eliminate eps_y0 and kappa_y with N_y = M_y = 0. (n,7,7) -> (n,5,5)."""
    rr = DL[..., _RETAINED, :][..., :, _RETAINED]
    rc = DL[..., _RETAINED, :][..., :, _CONDENSED]
    cc = DL[..., _CONDENSED, :][..., :, _CONDENSED]
    return rr - rc @ solve_or_pinv(cc, np.swapaxes(rc, -1, -2))


def equivalent_stiffness(C5: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """EI_eq = D11*, GJ_eq = 4 D66*, K_eq = 2 D16* [N m²] from the 5x5 with N_x = N_xy = M_x^v = 0.

    Energy per length: ½ (EI κ² + 2 K κ τ' + GJ τ'²) with κ = -w_b''.
    """
    bb = C5[..., _BENDING_TORSION, :][..., :, _BENDING_TORSION]
    bo = C5[..., _BENDING_TORSION, :][..., :, _OTHERS]
    oo = C5[..., _OTHERS, :][..., :, _OTHERS]
    star = bb - bo @ solve_or_pinv(oo, np.swapaxes(bo, -1, -2))
    return star[..., 0, 0], 4.0 * star[..., 1, 1], 2.0 * star[..., 0, 1]


_BEAM_FROM_C5 = [0, 2, 4, 3]     # (ε, κ_w, κ_v, τ′) <- C5 indices; τ′ = κ_xy / 2
_TAU_SCALE = np.array([1.0, 1.0, 1.0, 2.0])


def beam_stiffness(C5: np.ndarray) -> np.ndarray:
    """(n, 4, 4) stiffness of (ε, κ_w, κ_v, τ′) from the 5×5, the in-plane shear γ_xy⁰ free
    (N_xy = 0)."""
    keep = [0, 2, 3, 4]
    kk = C5[..., keep, :][..., :, keep]
    kb = C5[..., keep, 1:2]
    cond = kk - kb @ np.swapaxes(kb, -1, -2) / np.maximum(C5[..., 1:2, 1:2], 1e-300)
    order = [0, 1, 3, 2]                   # (ε, κ_w, κ_xy, κ_v) -> (ε, κ_w, κ_v, κ_xy)
    return cond[..., order, :][..., :, order] * np.outer(_TAU_SCALE, _TAU_SCALE)


def five_by_five(S: np.ndarray, chordwise_shear: np.ndarray) -> np.ndarray:
    """The element's 5×5 from a beam stiffness S (n, 4, 4), γ_xy⁰ uncoupled with the stiffness
    ``chordwise_shear`` (n,) [N] (condensing it returns S exactly)."""
    at = np.array(_BEAM_FROM_C5)
    C5 = np.zeros(S.shape[:-2] + (5, 5), dtype=np.result_type(S, chordwise_shear))
    C5[..., at[:, None], at] = S / np.outer(_TAU_SCALE, _TAU_SCALE)
    C5[..., 1, 1] = chordwise_shear
    return C5


def extension_twist(S: np.ndarray) -> np.ndarray:
    """The ε-τ′ coupling [N m] of S (n, 4, 4) with both bending moments free."""
    a, b, c = S[..., 1, 1], S[..., 1, 2], S[..., 2, 2]
    det = a * c - b * b
    u, v = S[..., 0, 1], S[..., 0, 2]          # ε-κ_w, ε-κ_v; and κ_w-τ′, κ_v-τ′:
    p, q = S[..., 1, 3], S[..., 2, 3]
    safe = np.where(det > 0, det, 1.0)
    return S[..., 0, 3] - np.where(det > 0, (u * (c * p - b * q) + v * (a * q - b * p)) / safe, 0.0)


def warping_factor(EI: np.ndarray, GJ: np.ndarray, width: np.ndarray, span: float) -> np.ndarray:
    """Crawley & Dugundji's κ_w = 1 / (1 - tanh(λℓ)/(λℓ)), λ = √(48 D66/D11)/c = √(12 GJ/EI)/c."""
    if np.any(EI.real <= 0.0):     # no bending stiffness: nothing for warping restraint to add
        out = np.ones_like(EI)
        ok = EI.real > 0.0
        out[ok] = warping_factor(EI[ok], GJ[ok], width[ok], span)
        return out
    x = np.sqrt(12.0 * np.where(GJ.real > 0.0, GJ, 0.0) / EI) / width * span
    small = x.real < 1e-3
    xs = np.where(small, 1.0, x)
    ratio = np.where(small, 1.0 - x**2 / 3.0, np.tanh(xs) / xs)
    return 1.0 / np.where(small, x**2 / 3.0 + 1e-300, 1.0 - ratio)


def closed_section_warping_factor(GJ: np.ndarray, warping_rigidity: np.ndarray,
                                  polar_shear: np.ndarray, span: float) -> np.ndarray:
    """Benscoter's root-warping factor of a thin-walled section (docs/formulation.md §3.6):
    κ_w = 1 / (1 - μ tanh(λℓ)/(λℓ)), μ = 1 - GJ/I_p, λ² = μ GJ/EΓ. μ = 1 is Vlasov's
    (Crawley & Dugundji's plate); a section that does not warp (EΓ = 0) or has μ = 0 gets 1."""
    mu = np.clip(1.0 - GJ / np.where(polar_shear > 0, polar_shear, np.inf), 0.0, 1.0)
    out = np.ones_like(GJ)
    ok = (mu > 0) & (warping_rigidity > 0) & (GJ > 0)
    x = np.sqrt(mu[ok] * GJ[ok] / warping_rigidity[ok]) * span
    xs = np.maximum(x, 1e-3)
    ratio = np.where(x < 1e-3, 1.0 - x**2 / 3.0, np.tanh(xs) / xs)
    out[ok] = 1.0 / (1.0 - mu[ok] * ratio)
    return out


@cache
def _legendre(n: int) -> tuple[np.ndarray, np.ndarray]:
    return np.polynomial.legendre.leggauss(n)


def _gauss(lo: np.ndarray, hi: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss points and weights on [lo, hi] for each row: (m,) -> (m, n), (m, n)."""
    xg, wg = _legendre(n)
    half = 0.5 * (hi - lo)[:, None]
    return 0.5 * (hi + lo)[:, None] + half * xg, half * wg


@dataclass(frozen=True)
class _Plies:
    """One laminate at n rows: ``Qbar`` (n, P, 3, 3) [Pa] (a web's by
    :func:`~solver.structure.thin_walled.web_stiffness`) and ``Gxz`` (n, P) [Pa];
    ``density`` [kg/m³] and ``thickness`` [m] (P,), the same in every row."""

    Qbar: np.ndarray
    Gxz: np.ndarray
    density: np.ndarray
    thickness: np.ndarray

    def at(self, rows: np.ndarray) -> _Plies:
        """The laminate at ``rows`` of these."""
        return _Plies(self.Qbar[rows], self.Gxz[rows], self.density, self.thickness)

    def abd(self, factors: np.ndarray, *, downward: bool = True) -> np.ndarray:
        """ABD (n, 6, 6) about the mid-surface, plies scaled by ``factors`` (n, P) (see
        :func:`~solver.structure.thin_walled.stack_abd`)."""
        return thin_walled.stack_abd(self.Qbar, self.thickness, factors, downward=downward)


def _section_plies(sections, counts: list[int]) -> tuple[_Plies | None, ...]:
    """The :class:`_Plies` of each laminate (:data:`~solver.model.SKINS` order; None where
    there is none) of ``sections`` (k, of one shape, so of the same ply thicknesses and
    densities), each over ``counts`` (k,) rows: one ply rotation for all of them."""
    stacks = list(zip(*(laminates(sec) for sec in sections)))          # per laminate: k stacks
    arr = ply_arrays([p for lams in stacks for lam in lams for p in lam])
    out: list[_Plies | None] = []
    start = 0
    for j, lams in enumerate(stacks):
        size = len(lams) * len(lams[0])
        if not size:
            out.append(None)
            continue
        part = {k: v[start:start + size].reshape((len(lams), -1) + v.shape[1:])
                for k, v in arr.items()}
        start += size
        Qbar = thin_walled.web_stiffness(part["Qbar"]) if j >= 2 else part["Qbar"]
        out.append(_Plies(np.repeat(Qbar, counts, axis=0), np.repeat(part["Gxz"], counts, axis=0),
                          part["density"][0], part["thickness"][0]))
    return tuple(out)


@dataclass(frozen=True)
class _Sums:
    """Accumulated integrals of one section at n stations (internal)."""

    DL: np.ndarray
    GA: np.ndarray
    mass: np.ndarray
    Sy: np.ndarray
    Iyy: np.ndarray
    Izz: np.ndarray

    def __add__(self, other: _Sums) -> _Sums:
        return _Sums(*(a + b for a, b in zip(self.__dict__.values(), other.__dict__.values())))


def _stack_sums(y, wy, moments, plies: _Plies, factors, stiffness: bool = True) -> _Sums:
    """Integrate a ply stack over the chord: y, wy (n, G); the plies' thickness ``moments``
    ∫dz, ∫z dz, ∫z² dz (n, G, P) (:func:`~solver.structure.laminate.thickness_moments`);
    factors (n, P). ``stiffness=False``: the inertia and the transverse shear only (DL zero)."""
    m0, m1, m2 = moments
    rho = plies.density
    mass = np.einsum("ng,ngp,p->n", wy, m0, rho)
    Sy = np.einsum("ng,ng,ngp,p->n", wy, y, m0, rho)
    Iyy = np.einsum("ng,ng,ngp,p->n", wy, y**2, m0, rho)
    Izz = np.einsum("ng,ngp,p->n", wy, m2, rho)
    n = y.shape[0]
    GA = SHEAR_CORRECTION * np.einsum("ng,ngp,np,np->n", wy, m0, factors, plies.Gxz)
    if not stiffness:
        return _Sums(np.zeros((n, 7, 7)), GA, mass, Sy, Iyy, Izz)
    Qb = plies.Qbar * factors[:, :, None, None]                       # (n, P, 3, 3)
    A = np.einsum("ng,ngp,npij->nij", wy, m0, Qb)
    B = np.einsum("ng,ngp,npij->nij", wy, m1, Qb)
    D = np.einsum("ng,ngp,npij->nij", wy, m2, Qb)
    YA = np.einsum("ng,ng,ngp,npi->ni", wy, y, m0, Qb[..., :, 0])
    YB = np.einsum("ng,ng,ngp,npi->ni", wy, y, m1, Qb[..., :, 0])
    YD = np.einsum("ng,ng,ngp,np->n", wy, y**2, m0, Qb[..., 0, 0])
    n = y.shape[0]
    DL = np.zeros((n, 7, 7), dtype=np.result_type(A, YA, YD))
    DL[:, :3, :3] = A
    DL[:, :3, 3:6] = B
    DL[:, 3:6, :3] = np.swapaxes(B, 1, 2)
    DL[:, 3:6, 3:6] = D
    DL[:, :3, 6] = DL[:, 6, :3] = YA
    DL[:, 3:6, 6] = DL[:, 6, 3:6] = YB
    DL[:, 6, 6] = YD
    return _Sums(DL, GA, mass, Sy, Iyy, Izz)


def _point_sums(y, z, EA, rho_A) -> _Sums:
    """Axial members (stringers) at (y, z) (n, S) with E·A [N] and ρ·A [kg/m] (S,) (E·A all
    0: the inertia only, as under the thin-walled theory, which takes their stiffness itself)."""
    DL = np.zeros((len(y), 7, 7), dtype=np.result_type(y, z))
    if np.any(EA):
        h = np.zeros(y.shape + (7,), dtype=np.result_type(y, z))
        h[..., 0], h[..., 3], h[..., 6] = 1.0, z, y
        DL = np.einsum("s,nsi,nsj->nij", EA, h, h)
    return _Sums(DL, np.zeros(len(y)), np.full(len(y), rho_A.sum()), y @ rho_A,
                 (y**2) @ rho_A, (z**2) @ rho_A)


def _web_sums(y, hi, lo, G_t, rho_t) -> _Sums:
    """Shear webs at y (n, W) from z = lo to hi (n, W): G·t [N/m] (n, W) and ρ·t [kg/m²] (W,)."""
    h = hi - lo
    return _Sums(np.zeros((len(y), 7, 7)), (h * G_t).sum(1), h @ rho_t, (h * y) @ rho_t,
                 (h * y**2) @ rho_t, ((hi**3 - lo**3) / 3) @ rho_t)


def _finish(segment: Segment, s, sums: _Sums, z_c, y_ref, width, span, warping, *,
            B16=None, thin=None, chordwise=None) -> SectionProperties:
    """Equivalent stiffnesses, warping factor and the beam figures: the paper's (the 5×5
    condensed from ``sums.DL``, Crawley & Dugundji's factor), or with ``thin`` the thin-walled
    section's (its 4×4, shear centre and warping factor; ``chordwise`` the γ_xy⁰ stiffness of
    the element's 5×5); ``B16`` default DL₁₆."""
    paper = thin is None or chordwise is None
    if paper:
        C5 = condense_plane_stress(sums.DL)
        S = beam_stiffness(C5)
    else:
        S = thin.S
        C5 = five_by_five(S, chordwise)
    EI, GJ, K = equivalent_stiffness(C5)
    if not warping:
        kw = np.ones_like(EI)
    elif paper:
        kw = warping_factor(EI, GJ, width, span)
    else:
        kw = closed_section_warping_factor(GJ, thin.warping_rigidity, thin.polar_shear, span)
    C5 = C5.copy()
    C5[:, 3, 3] += (kw - 1.0) * GJ / 4.0   # GJ_eff = κ_w GJ_eq, coupling unchanged
    EA = S[:, 0, 0]
    safe = np.where(EA.real > 0, EA, 1.0)
    origin = np.stack([y_ref, z_c], 1)
    centroid = origin + np.where(EA.real > 0, 1.0, 0.0)[:, None] * np.stack(
        [S[:, 0, 2], S[:, 0, 1]], 1) / safe[:, None]
    return SectionProperties(
        stiffness=C5, DL=sums.DL, GA=sums.GA, mass=sums.mass, static_moment=sums.Sy,
        polar_inertia=sums.Iyy + sums.Izz, rotary_inertia=sums.Izz, EI_eq=EI, GJ_eq=GJ, K_eq=K,
        B16=sums.DL[:, 0, 5] if B16 is None else B16, warping_factor=kw, z_centroid=z_c,
        y_reference=y_ref, chord=chord_at(segment, s), width=width, beam=S, EA=EA,
        extension_twist=extension_twist(S), centroid=centroid,
        shear_centre=origin if thin is None else origin + thin.shear_centre)


def _plate(segment: Segment, s, factors, plies, span, warping) -> SectionProperties:
    n = len(s)
    chord = chord_at(segment, s)
    y, wy = _gauss(-chord / 2, chord / 2, 2)
    t = plies[0].thickness
    z_lo, z_hi = (np.broadcast_to(z, (n, 2, len(t))) for z in ply_faces(t, t.sum() / 2))
    sums = _stack_sums(y, wy, thickness_moments(z_lo, z_hi), plies[0], factors[0])
    return _finish(segment, s, sums, np.zeros(n), chord / 2, chord, span, warping)


def _box(segment: Segment, sec: BoxSection, s, factors, plies, request, span, warping, theory
         ) -> Generator[_Kernel, _ThinWalledBox, SectionProperties]:
    """The box's properties, as a generator: under the thin-walled theory it yields its
    :class:`_Kernel` request once and is sent the :class:`_ThinWalledBox` back (so that
    :func:`sections_properties` can solve the boxes of a wing together); it returns the
    :class:`SectionProperties`. ``request`` (n,): which of the group's requests each row is
    (rows of one request and the same damage factors have the same laminates)."""
    paper = theory == "paper"
    tt, tb = plies[0].thickness, plies[1].thickness
    webs = [(i, w) for i, w in enumerate(sec.webs) if w is not None]
    strs = [(j, st) for j, st in enumerate(sec.stringers) if st is not None]
    s, rows = np.unique(s, return_inverse=True)   # the geometry at each distinct station
    ys, zt, zb = station_arrays(sec.root, sec.tip, s)                # (u, 4)
    ct, cb = cubic_coefficients(ys, zt), cubic_coefficients(ys, zb)
    y, wy = _gauss(ys[:, 0], ys[:, 3], CHORDWISE_POINTS)            # (u, G), from the LE
    mid_t, mid_b = eval_cubic(ct, y), eval_cubic(cb, y)             # (u, G)
    top_lo, top_hi = ply_faces(tt, mid_t[..., None] + tt.sum() / 2)
    bot_lo, bot_hi = ply_faces(tb, mid_b[..., None] - tb.sum() / 2, downward=False)
    node_y = np.concatenate([ys, ys], axis=1)                       # (u, 8)
    node_z = np.concatenate([zt, zb], axis=1)

    # geometric centroid of all structural material (file datum)
    area = (wy * (tt.sum() + tb.sum())).sum(1)
    moment = (wy * (mid_t * tt.sum() + mid_b * tb.sum())).sum(1)
    for i, w in webs:
        h = zt[:, i] - zb[:, i]
        area = area + w.total_thickness * h
        moment = moment + w.total_thickness * h * (zt[:, i] + zb[:, i]) / 2
    for j, st in strs:
        area = area + st.area
        moment = moment + st.area * node_z[:, j]
    z_c = moment / area
    y_ref = reference_offset(segment, s)
    tw = None
    if not paper:
        first, laminate = _laminate_rows(request, factors)
        tw = yield _Kernel(sec, ys, zt, zb, ct, cb, y_ref, z_c, rows, laminate,
                           tuple(f[first] for f in factors),
                           tuple(None if p is None else p.at(first) for p in plies))
    zc = z_c[:, None, None]
    top = [m[rows] for m in thickness_moments(top_lo - zc, top_hi - zc)]   # (n, G, P)
    bottom = [m[rows] for m in thickness_moments(bot_lo - zc, bot_hi - zc)]
    yr = (y - y_ref[:, None])[rows]
    ys, zt, zb, ct, cb, wy, node_y, node_z, z_c, y_ref, s = (
        a[rows] for a in (ys, zt, zb, ct, cb, wy, node_y, node_z, z_c, y_ref, s))   # every row
    sums = (_stack_sums(yr, wy, top, plies[0], factors[0], paper)
            + _stack_sums(yr, wy, bottom, plies[1], factors[1], paper))
    if tw is not None and webs:   # thin-walled: the spars carry the vertical shear, not the covers
        sums = _Sums(sums.DL, np.zeros_like(sums.GA), sums.mass, sums.Sy, sums.Iyy, sums.Izz)
    if strs:   # (the thin-walled theory takes the stringers' stiffness itself: EA 0 here)
        at = [j for j, _ in strs]
        EA = np.array([st.material.E1 * st.area for _, st in strs]) if paper else np.zeros(len(at))
        sums = sums + _point_sums(node_y[:, at] - y_ref[:, None], node_z[:, at] - z_c[:, None], EA,
                                  np.array([st.material.density * st.area for _, st in strs]))
    if webs:
        at = [i for i, _ in webs]
        shear = [plies[2 + i].abd(factors[2 + i])[:, 2, 2] if tw is None else tw.web_shear[i]
                 for i in at]                                       # the paper's A66
        sums = sums + _web_sums(ys[:, at] - y_ref[:, None], zt[:, at] - z_c[:, None],
                                zb[:, at] - z_c[:, None], np.stack(shear, 1),
                                np.array([sum(p.material.density * p.thickness for p in w.laminate)
                                          for _, w in webs]))
    if sec.nonstructural_mass:
        yn = (y_ref if sec.nonstructural_position is None
              else np.full(len(s), sec.nonstructural_position)) - y_ref
        m = np.full(len(s), sec.nonstructural_mass)
        zero = np.zeros(len(s))
        sums = sums + _Sums(np.zeros((len(s), 7, 7)), zero, m, m * yn,
                            m * yn**2 + sec.nonstructural_inertia, zero)
    width = ys[:, 3] - ys[:, 0]
    if tw is None:   # the paper's box twists about the reference axis: its shear centre is there
        return _finish(segment, s, sums, z_c, y_ref, width, span, warping)
    return _finish(segment, s, sums, z_c, y_ref, width, span, warping, B16=tw.B16,
                   thin=tw.section, chordwise=tw.chordwise_shear)


def _laminate_rows(request: np.ndarray, factors: tuple) -> tuple[np.ndarray, np.ndarray]:
    """The laminates of rows of ``request`` (n,) ids with damage ``factors`` (n, P) each, one
    for each run of rows of the same request and factors (a request's stations of one
    element): the first row of each (m,), and each row's laminate (n,)."""
    ident = np.concatenate([request[:, None].astype(float), *factors], axis=1)
    new = np.concatenate([[True], (ident[1:] != ident[:-1]).any(1)])
    return np.flatnonzero(new), np.cumsum(new) - 1


@dataclass(frozen=True)
class _ThinWalledBox:
    """The thin-walled section, the covers' chordwise shear stiffness [N] (γ_xy⁰'s, uncoupled),
    their raw B16 [N m] and each web's membrane shear stiffness G·t [N/m] {station: (n,)}."""

    section: thin_walled.Section
    chordwise_shear: np.ndarray
    B16: np.ndarray
    web_shear: dict


@dataclass(frozen=True)
class _Kernel:
    """What the thin-walled kernel needs of one box (see :func:`_box`): its geometry at u
    distinct stations (``ys`` ... ``z_c``), the station of each of its n ``rows``, the
    ``laminate`` (n,) of each row among m distinct ones, and their damage ``factors`` (m, P)
    and ``plies`` (:class:`_Plies` of m rows)."""

    sec: BoxSection
    ys: np.ndarray
    zt: np.ndarray
    zb: np.ndarray
    ct: np.ndarray
    cb: np.ndarray
    y_ref: np.ndarray
    z_c: np.ndarray
    rows: np.ndarray
    laminate: np.ndarray
    factors: tuple
    plies: tuple

    @property
    def webs(self) -> tuple[int, ...]:
        return tuple(i for i, w in enumerate(self.sec.webs) if w is not None)

    @property
    def nodes(self) -> tuple[int, ...]:
        return tuple(j for j, st in enumerate(self.sec.stringers) if st is not None)

    def laminates(self) -> np.ndarray:
        """ABD (m, 2 + webs, 6, 6) of the top, the bottom and each web of each laminate."""
        p, f = self.plies, self.factors
        abd = [p[0].abd(f[0]), p[1].abd(f[1], downward=False)]
        abd += [p[2 + i].abd(f[2 + i]) for i in self.webs]
        return np.stack(abd, 1)

    def stringer_EA(self) -> np.ndarray:
        """E·A [N] (n, b) of the stringers."""
        EA = [st.material.E1 * st.area for st in self.sec.stringers if st is not None]
        return np.broadcast_to(np.array(EA, dtype=float), (len(self.rows), len(EA)))


def _thin_walled(boxes: list[_Kernel]) -> list[_ThinWalledBox]:
    """The boxes by the closed-section theory (module ``thin_walled``), each about its
    (y_ref, z_c): those with webs and stringers at the same positions in one call, the walls'
    geometry formed once a distinct station."""
    out: list = [None] * len(boxes)
    groups: dict[tuple, list[int]] = {}
    for k, b in enumerate(boxes):
        groups.setdefault((b.webs, b.nodes), []).append(k)
    for (at, nodes), members in groups.items():
        def cat(name: str, members=members) -> np.ndarray:
            return np.concatenate([getattr(boxes[k], name) for k in members])
        ys, zt, zb, y_ref, z_c = (cat(k) for k in ("ys", "zt", "zb", "y_ref", "z_c"))
        first = np.cumsum([0] + [len(boxes[k].ys) for k in members[:-1]])
        rows = np.concatenate([boxes[k].rows + f for k, f in zip(members, first)])
        walls = thin_walled.box_walls(ys, cat("ct"), cat("cb"), zt, zb, at, (y_ref, z_c))
        abd = np.concatenate([boxes[k].laminates() for k in members])
        first = np.cumsum([0] + [len(boxes[k].factors[0]) for k in members[:-1]])
        laminate = np.concatenate([boxes[k].laminate + f for k, f in zip(members, first)])
        unique = thin_walled.WallMatrices.of(abd)
        wall = [0, 0, 0, 1, 1, 1] + [2 + k for k in range(len(at))]    # each wall's laminate
        mats = thin_walled.WallMatrices(*(getattr(unique, f)[laminate][:, wall]
                                          for f in ("W", "C", "H", "alive")))
        booms = None
        if nodes:
            ix = np.array(nodes)
            booms = ((np.concatenate([ys, ys], axis=1)[:, ix] - y_ref[:, None])[rows],
                     (np.concatenate([zt, zb], axis=1)[:, ix] - z_c[:, None])[rows],
                     np.concatenate([boxes[k].stringer_EA() for k in members]), ix)
        section = thin_walled.box_section(walls, mats, booms, rows)
        covers = slice(0, 6)
        shear = mats.shear                                              # (n, walls)
        ds = walls.ds[:, covers]
        chordwise = ((ds * walls.sy[:, covers] ** 2).sum(2)[rows] * shear[:, covers]).sum(1)
        a16, a13 = (abd[:, wall[:6], 0, j][laminate][:, :, None] for j in (5, 2))   # (n, 6, 1)
        B16 = (ds[rows] * (a16 + walls.z[:, covers][rows] * a13)).sum((1, 2))
        start = 0
        for k in members:
            part = slice(start, start + len(boxes[k].rows))
            start = part.stop
            out[k] = _ThinWalledBox(
                thin_walled.Section(section.S[part], section.shear_centre[part],
                                    section.warping_rigidity[part], section.polar_shear[part],
                                    section.cells),
                chordwise[part], B16[part], {i: shear[part, 6 + j] for j, i in enumerate(at)})
    return out


def _beam(segment: Segment, sec: BeamSection, s) -> SectionProperties:
    n = len(s)
    chord = chord_at(segment, s)
    EA = sec.EA if sec.EA is not None else 12.0 * sec.EI / chord**2
    EIc = sec.EI_chord if sec.EI_chord is not None else EA * chord**2 / 12.0
    C5 = np.zeros((n, 5, 5))
    C5[:, 0, 0] = EA
    C5[:, 1, 1] = EA / 2.6          # in-plane shear: uncoupled, does not enter bending/torsion
    C5[:, 2, 2] = sec.EI
    C5[:, 2, 3] = C5[:, 3, 2] = sec.K / 2.0
    C5[:, 3, 3] = sec.GJ / 4.0
    C5[:, 4, 4] = EIc

    def full(v):
        return np.full(n, float(v))

    return SectionProperties(
        stiffness=C5, DL=np.zeros((n, 7, 7)),
        GA=full(np.inf if sec.GA is None else sec.GA), mass=full(sec.mass),
        static_moment=sec.mass * (sec.mass_axis - sec.elastic_axis) * chord,
        polar_inertia=full(sec.inertia), rotary_inertia=full(0.0), EI_eq=full(sec.EI),
        GJ_eq=full(sec.GJ), K_eq=full(sec.K), B16=full(0.0), warping_factor=full(1.0),
        z_centroid=full(0.0), y_reference=sec.elastic_axis * chord, chord=chord, width=chord,
        beam=beam_stiffness(C5), EA=EA * np.ones(n), extension_twist=full(0.0),
        centroid=np.stack([sec.elastic_axis * chord, full(0.0)], 1),
        shear_centre=np.stack([sec.elastic_axis * chord, full(0.0)], 1))


def section_properties(segment: Segment, s, *, factors=None, span: float = 1.0,
                       warping: bool = False, theory: str = "thin-walled") -> SectionProperties:
    """Properties of ``segment``'s section at fractions ``s`` (n,) along it.

    ``factors``: per-ply stiffness multipliers (1 - damage), a tuple of arrays (n, P) for the
    laminates in :data:`~solver.model.SKINS` order (top, bottom, web1..web4; a plate's
    bottom and the webs ignored; missing trailing entries intact); None = intact.
    ``span`` [m] and ``warping`` control the root-warping factor (docs/formulation.md §3.6);
    ``theory`` is the box theory, "thin-walled" or "paper".
    """
    return sections_properties([(segment, s, factors)], span=span, warping=warping,
                               theory=theory)[0]


def sections_properties(requests, *, span: float = 1.0, warping: bool = False,
                        theory: str = "thin-walled") -> list[SectionProperties]:
    """:func:`section_properties` of several ``(segment, s, factors)`` at once (see
    :func:`stacked_sections_properties`), one result per request."""
    props = stacked_sections_properties(requests, span=span, warping=warping, theory=theory)
    ends = np.cumsum([np.size(s) for _, s, _ in requests])
    return [props[start:end] for start, end in zip(np.r_[0, ends[:-1]], ends)]


def stacked_sections_properties(requests, *, span: float = 1.0, warping: bool = False,
                                theory: str = "thin-walled") -> SectionProperties:
    """:func:`section_properties` of several ``(segment, s, factors)``, every request's rows
    joined in request order. Requests whose segments have the same :func:`_shape` (they may
    differ in their plies' angles and elastic constants: a layup study's designs) are computed
    as one stack of rows; under the thin-walled theory boxes of the same web and stringer
    positions are solved together."""
    groups: dict[tuple, list[int]] = {}
    for k, (segment, _, _) in enumerate(requests):
        groups.setdefault(_shape(segment), []).append(k)
    stations = [np.atleast_1d(np.asarray(s, dtype=float)) for _, s, _ in requests]
    out: dict[tuple, SectionProperties] = {}
    pending: dict[tuple, Generator[_Kernel, _ThinWalledBox, SectionProperties]] = {}
    kernels: dict[tuple, _Kernel] = {}
    for key, members in groups.items():
        segment = requests[members[0]][0]
        sec = segment.section
        s = np.concatenate([stations[k] for k in members])
        if isinstance(sec, BeamSection):
            out[key] = _beam(segment, sec, s)
            continue
        counts = [len(stations[k]) for k in members]
        factors = _group_factors([requests[k][2] for k in members], counts,
                                 [len(lam) for lam in laminates(sec)])
        plies = _section_plies([requests[k][0].section for k in members], counts)
        if isinstance(sec, PlateSection):
            out[key] = _plate(segment, s, factors, plies, span, warping)
            continue
        request = np.repeat(np.arange(len(members)), counts)
        steps = _box(segment, sec, s, factors, plies, request, span, warping, theory)
        try:
            kernels[key] = next(steps)
            pending[key] = steps
        except StopIteration as done:
            out[key] = done.value
    for key, result in zip(kernels, _thin_walled(list(kernels.values()))):
        try:
            pending[key].send(result)
        except StopIteration as done:
            out[key] = done.value
    return _in_request_order(groups, out, [len(s) for s in stations])


def _shape(segment: Segment) -> tuple:
    """What a segment's section properties depend on besides its plies' angles and stiffnesses
    (the stations and the damage factors come per row): the chords, and the beam; or the
    laminates' ply thicknesses and densities (the mass is the same in every row), and for a box
    its stations, stringers and non-structural mass."""
    sec = segment.section
    chords = (segment.root_chord, segment.tip_chord)
    if isinstance(sec, BeamSection):
        return ("beam", chords, sec)
    thicknesses = tuple(tuple([(p.thickness, p.material.density) for p in lam])
                        for lam in laminates(sec))
    if isinstance(sec, PlateSection):
        return ("plate", chords, thicknesses)
    stringers = tuple([None if st is None else (st.area, st.material.E1, st.material.density)
                       for st in sec.stringers])
    return ("box", chords, sec.root, sec.tip, thicknesses, stringers, sec.nonstructural_mass,
            sec.nonstructural_position, sec.nonstructural_inertia)


def _group_factors(given: list, counts: list[int], plies: list[int]) -> tuple[np.ndarray, ...]:
    """The damage factors (Σ counts, P) of each laminate of a group's requests, from each
    request's ``factors`` (a tuple of (n, P), possibly short, or None: intact)."""
    out = []
    for j, p in enumerate(plies):
        parts = [f[j] if f is not None and j < len(f) else None for f in given]
        if all(part is None for part in parts):
            out.append(np.ones((sum(counts), p)))
            continue
        out.append(np.concatenate([np.ones((n, p)) if part is None else np.asarray(part, dtype=float)
                                   for part, n in zip(parts, counts)]))
    return tuple(out)


def _in_request_order(groups: dict[tuple, list[int]], out: dict[tuple, SectionProperties],
                      counts: list[int]) -> SectionProperties:
    """The groups' properties ``out`` with their rows put back in the order of the requests
    (``counts`` rows each) that ``groups`` gathered."""
    start = np.r_[0, np.cumsum(counts)[:-1]]
    where = np.zeros(len(counts), dtype=int)      # each request's first row among the groups'
    offset = 0
    for members in groups.values():
        within = np.r_[0, np.cumsum([counts[k] for k in members])[:-1]]
        where[members] = offset + within
        offset += sum(counts[k] for k in members)
    order = np.repeat(where - start, counts) + np.arange(sum(counts))
    parts = [out[key] for key in groups]
    if len(parts) == 1 and np.array_equal(order, np.arange(len(order))):
        return parts[0]
    return SectionProperties(**{f.name: np.concatenate([getattr(p, f.name) for p in parts])[order]
                                for f in dc_fields(SectionProperties)})
