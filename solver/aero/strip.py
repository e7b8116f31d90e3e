"""Strip theory (the paper's, Eqs. 19-25): strips normal to the reference axis at the
elements' Gauss stations, with Theodorsen's unsteady loads and Yates's swept-strip terms,
optionally with Weissinger lift slopes. The first model behind :mod:`solver.aero.base`.

Loads per unit length along the axis: L = ρω² [L_w w + L_τ τ + L_θ w' + L_τ' τ'] (up) and
M likewise (leading edge up), w = w_b + w_s. Virtual work δW = ∫ (δw L + δτ M) dx gives the
generalised force ω² ρ Ã q; per unit dynamic pressure q = ½ρV² with V = ω b_ref / k that is
Q(k) = 2 (k / b_ref)² Ã(k). The steady loads L = ρV² [...] give q · 2 Ã_stat.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np
import scipy.sparse as sp

from solver.aero import strip_theory as theory
from solver.aero.base import AeroSummary
from solver.aero.planform import lifting_planform, planform_quads
from solver.aero.weissinger import lift_slope_at, weissinger
from solver.kept import Kept
from solver.model import Wing
from solver.structure import element
from solver.structure.assembly import Model
from solver.structure.layout import chord_at, element_fractions, layout, planform_key, reference_offset


@dataclass(frozen=True)
class Strips:
    """Strip data at ``ns`` stations: ``weight`` (ns,) [m] quadrature length, ``b`` semichord
    [m], ``a`` reference axis and ``a_c`` aerodynamic centre (semichords aft of midchord),
    ``lift_slope`` [1/rad], ``sweep`` [rad], ``element`` (ns,) and ``shape`` (4, ns, 12) rows
    giving (w, τ, w', τ') from the element's retained DOFs; ``b_ref`` the reference semichord
    (mean normal semichord) [m]."""

    weight: np.ndarray
    b: np.ndarray
    a: np.ndarray
    a_c: np.ndarray
    lift_slope: np.ndarray
    sweep: np.ndarray
    element: np.ndarray
    shape: np.ndarray
    b_ref: float

    def __post_init__(self) -> None:
        # checked once here, so that the coefficients in the solvers' loops need not be
        theory.check_strips(self.b, self.a, self.a_c, self.lift_slope, self.sweep)

    def local_reduced_frequency(self, k) -> np.ndarray:
        """k_loc = k (b / b_ref) / cos Λ for wing reduced frequencies ``k`` (any shape) ->
        (*k.shape, ns); ValueError unless every k is finite and > 0."""
        k = np.asarray(k, dtype=float)
        if k.size and not (k.min() > 0 and k.max() < np.inf):      # NaN fails the first
            raise ValueError("strip coefficients: reduced frequencies must be finite and > 0")
        return k[..., None] * self.k_factor

    @cached_property
    def k_factor(self) -> np.ndarray:
        """(b / b_ref) / cos Λ (ns,): a strip's reduced frequency over the wing's."""
        return self.b / self.b_ref / np.cos(self.sweep)

    @cached_property
    def steady_by_dofs(self) -> Kept[tuple[object, sp.csr_matrix]]:
        """A₀ of these strips on the last STEADY_KEPT DOF maps it was formed for
        (:meth:`StripOperator.steady`), by the map's id: (map, A₀), the map held so that its
        id names no other while kept."""
        return Kept(STEADY_KEPT)

    @cached_property
    def groups(self) -> tuple[Strips, np.ndarray] | None:
        """The strips with equal (b, a, a_c, c_lα, Λ), which share their coefficients: one
        strip of each group (a :class:`Strips` of G) and each strip's group (ns,); None
        when no two strips share."""
        params = (self.b, self.a, self.a_c, self.lift_slope, self.sweep)
        order = np.lexsort(params[::-1])                   # rows in order, b first; stable
        rows = np.column_stack(params)[order]
        starts = np.r_[True, np.any(rows[1:] != rows[:-1], axis=1)]
        if starts.all():
            return None
        first = order[starts]                              # each group's first strip
        group = np.empty(len(order), dtype=int)
        group[order] = np.cumsum(starts) - 1
        reps = replace(self, shape=self.shape[:, first],
                       **{name: getattr(self, name)[first] for name in _STRIP_FIELDS})
        return reps, group

    @cached_property
    def weights(self) -> np.ndarray:
        """The coefficients' weights (8, 5, ns) on their basis functions of k
        (:func:`~solver.aero.strip_theory.coefficient_weights`)."""
        return theory.coefficient_weights(self.b, self.a, self.a_c, self.lift_slope, self.sweep)

    def coefficients(self, k) -> np.ndarray:
        """Unsteady coefficients (8, nk, ns) at wing reduced frequencies ``k`` (nk,)."""
        k_loc = self.local_reduced_frequency(k)                             # (nk, ns)
        return np.einsum("jts,tks->jks", self.weights, theory.coefficient_basis(k_loc))

    def steady_coefficients(self) -> np.ndarray:
        """The k -> 0 coefficients (8, ns) per unit ρV²."""
        return theory.checked_steady_strip_coefficients(self.b, self.a, self.a_c,
                                                        self.lift_slope, self.sweep)


def prandtl_glauert(mach: float) -> float:
    """The compressibility factor 1/√(1 - M²) on a section lift slope (exactly 1 at M = 0)."""
    return 1.0 / math.sqrt(1.0 - mach * mach)


def strips(wing: Wing, lift_slope: np.ndarray | None = None) -> Strips:
    """Strips of ``wing`` at its elements' Gauss stations; ``lift_slope`` (e, g) overrides the
    file's 2-D value (e.g. from the Weissinger method). The section lift slope is raised by
    the Prandtl-Glauert factor of ``[flow] mach`` (:func:`prandtl_glauert`). Depends on the
    planform, ``[aero]`` and the Mach number only."""
    lay = layout(wing)
    sg, wg = element.gauss_rule()
    frac = element_fractions(lay, sg)                                  # (e, g)
    chord = np.empty_like(frac)
    y_ref = np.empty_like(frac)
    for i, seg in enumerate(wing.segments):
        e = lay.segment == i
        chord[e] = chord_at(seg, frac[e].ravel()).reshape(frac[e].shape)
        y_ref[e] = reference_offset(seg, frac[e].ravel()).reshape(frac[e].shape)
    N, dN, _ = element.hermite(sg, lay.length)                        # (e, g, 4)
    zero = np.zeros_like(N)
    shape = np.stack([np.concatenate([N, N, zero], -1),                 # w = w_b + w_s
                      np.concatenate([zero, zero, N], -1),              # tau
                      np.concatenate([dN, dN, zero], -1),               # w'
                      np.concatenate([zero, zero, dN], -1)])            # tau'
    b = chord / 2
    ne, ng = b.shape
    cla = np.full((ne, ng), wing.aero.lift_slope) if lift_slope is None else lift_slope
    cla = cla * prandtl_glauert(wing.flow.mach)
    weight = wg[None, :] * lay.length[:, None]
    return Strips(
        weight=weight.ravel(), b=b.ravel(), a=((y_ref - b) / b).ravel(),
        a_c=np.full(ne * ng, 2.0 * wing.aero.aerodynamic_center - 1.0), lift_slope=cla.ravel(),
        sweep=np.repeat(lay.sweep, ng), element=np.repeat(np.arange(ne), ng),
        shape=shape.reshape(4, ne * ng, 12),
        b_ref=float((weight * b).sum() / weight.sum()))


def weissinger_strips(wing: Wing) -> Strips:
    """Strips with the spanwise lift slopes of Weissinger's L-method on the wing's planform."""
    lay = layout(wing)
    result = weissinger(lifting_planform(planform_quads(wing, lay)),
                        sweep=np.array([s.sweep for s in wing.segments]),
                        mirror=wing.aero.root == "symmetric")
    frac = element_fractions(lay, element.gauss_rule()[0])
    cla = lift_slope_at(result, np.broadcast_to(lay.segment[:, None], frac.shape), frac)
    return strips(wing, lift_slope=cla)


def modal_rows(model: Model, st: Strips, phi: np.ndarray) -> np.ndarray:
    """(w, τ, w', τ') of the modes ``phi`` (n, m) at the strips -> (4, ns, m)."""
    r = model.element_dofs(phi)                                       # (e, 12, m)
    return np.einsum("fsk,skm->fsm", st.shape, r[st.element])


CHUNK_ENTRIES = 500_000
"""Complex entries (8 MB) of the per-strip modal loads held at once when Q(k) is evaluated."""
GROUPED_BYTES = 64 * 2**20
"""The most memory [bytes] the per-group modal products may take (8 G m² doubles, and 5 G m²
complex with the coefficients' weights folded in)."""

_STRIP_FIELDS = ("weight", "b", "a", "a_c", "lift_slope", "sweep", "element")


def _blocks(rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """From modal rows (..., 4, ns, m): the trial block R (..., ns, 2m, 8), whose product
    with a strip's eight coefficients is its lift (first m) and moment (last m) of each
    mode, and the weightless test rows T (..., m, 2 ns) that meet them, (w, τ) of each
    strip side by side."""
    *lead, _, ns, m = rows.shape
    trial = np.moveaxis(rows, -3, -1)                                  # (..., ns, m, 4)
    R = np.zeros((*lead, ns, 2 * m, 8))
    R[..., :m, :4] = trial
    R[..., m:, 4:] = trial
    T = np.stack([rows[..., 0, :, :], rows[..., 1, :, :]], axis=-2)    # (..., ns, 2, m)
    return R, np.moveaxis(T.reshape(*lead, 2 * ns, m), -1, -2)


def _generalized(R: np.ndarray, T: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Σ_s w_s (test ⊗ load) (c, p, m, m) of c modal bases, each strip's loads of each mode
    R x (c, ns, 2m, p) (lift, then moment) tested with the weighted rows T (c, m, 2 ns):
    two matrix products (:func:`_blocks`; R on the coefficients, or on their basis
    functions with the weights folded in, :meth:`ModalStrips.blocks`)."""
    c, ns, m2, _ = R.shape
    m, p = m2 // 2, x.shape[-1]
    loads = (R @ x).reshape(c, 2 * ns, m * p)                          # (c, 2 ns, m p)
    if np.iscomplexobj(loads):        # the real T on the loads' real and imaginary parts
        Q = (T @ loads.view(float)).view(complex)                          # (c, m, m p)
    else:
        Q = T @ loads
    return np.moveaxis(Q.reshape(c, m, m, p), 3, 1)


@dataclass(frozen=True)
class ModalStrips:
    """Generalised aerodynamic forces of a modal basis by strip theory, fast in k.

    ``rows`` (4, ns, m): (w, τ, w', τ') of the modes at the strips. Q(k) = Σ_s w_s Σ_j
    c_j(k)_s (test_j)_sa (row_j)_sb, test_j the w row for the four lift coefficients and the
    τ row for the four moment ones. Strips with equal (b, a, a_c, c_lα, Λ) share their
    coefficients (a uniform segment: one group), so when the groups are few the k-independent
    products P_gj = Σ_{s in g} w_s test_j row_jᵀ (G, 8, m, m) are formed once, and with
    the coefficients' weights on their basis functions of k folded in (c_j = Σ_t w_jt
    basis_t(k)), Q(k) = Σ_gt basis_t(k_g) Σ_j w_jtg P_gj is one small product. Otherwise
    (tapered or Weissinger strips) the strip loads Σ_j c_j(k)_s (row_j)_sb of every k are
    tested with the weighted rows (:func:`_generalized`: two matrix products), in chunks of
    k: memory O(ns m), never O(ns m²).
    """

    strips: Strips
    rows: np.ndarray
    _groups: tuple[Strips, np.ndarray, np.ndarray] | None = field(init=False, default=None,
                                                                  repr=False)

    def __post_init__(self) -> None:
        st, m = self.strips, self.rows.shape[2]
        if st.groups is None:
            return
        reps, group = st.groups
        n = len(reps.b)
        if (8 + 2 * 5) * n * m * m * 8 > GROUPED_BYTES:                # P and its complex fold
            return
        weight = np.where(group[:, None] == np.arange(n), st.weight[:, None], 0.0)   # (ns, G)
        tests = self.rows[[0, 0, 0, 0, 1, 1, 1, 1]]                    # (8, ns, m): w, then τ
        trials = self.rows[[0, 1, 2, 3, 0, 1, 2, 3]]
        weighted = np.einsum("sg,jsa->gjas", weight, tests)            # (G, 8, m, ns)
        P = weighted @ trials                                          # (G, 8, m, m)
        on_basis = np.einsum("jtg,gjab->gtab", reps.weights, P).reshape(5 * n, m * m)
        object.__setattr__(self, "_groups", (reps, P.reshape(8 * n, m * m), on_basis))

    def blocks(self) -> tuple[np.ndarray, np.ndarray]:
        """R (ns, 2m, 8) and the weighted T (m, 2 ns) of :func:`_blocks`."""
        R, T = _blocks(self.rows)
        return R, T * np.repeat(self.strips.weight, 2)

    @cached_property
    def basis_blocks(self) -> tuple[np.ndarray, np.ndarray]:
        """R with the coefficients' weights folded in, (ns, 2m, 5) complex: its product with
        a strip's :func:`~solver.aero.strip_theory.coefficient_basis` is its loads; and T
        (formed once: every Q(k) of the p-k iteration uses them)."""
        R, T = self.blocks()
        return R @ np.moveaxis(self.strips.weights, -1, 0), T        # (ns, 2m, 8) (ns, 8, 5)

    def __call__(self, k) -> np.ndarray:
        """Q(k) (nk, m, m) per unit dynamic pressure at wing reduced frequencies ``k`` (nk,)."""
        k = np.atleast_1d(np.asarray(k, dtype=float))
        alone = np.zeros(1, dtype=int)
        if self._groups is not None:
            reps, _, on_basis = self._groups
            return _grouped(reps, on_basis[None], alone, k[None])[0]
        R, T = self.basis_blocks
        return _unsteady(self.strips, R[None], T[None], alone, k[None])[0]

    @classmethod
    def stacked(cls, forces: list[ModalStrips]):
        """Q of several modal bases on the same strips at once: a callable (design (c,),
        k (c, p)) -> (c, p, m, m), the strip coefficients of every k computed together and
        each design's strip loads tested with its own rows (chunked as :meth:`__call__`), or
        where the strips fall in few groups each design's products P_gj; None when the
        forces are not all on the same strips."""
        st = forces[0].strips
        if any(f.strips is not st or f.rows.shape != forces[0].rows.shape for f in forces):
            return None
        groups = [f._groups for f in forces if f._groups is not None]
        if len(groups) == len(forces):
            reps = groups[0][0]                         # the groups are the strips': shared
            on_basis = np.stack([g[2] for g in groups])                   # (d, G 5, m m)
            return lambda design, k: _grouped(reps, on_basis, design, k)
        blocks = [f.basis_blocks for f in forces]
        R = np.stack([b[0] for b in blocks])                               # (d, ns, 2m, 5)
        T = np.stack([b[1] for b in blocks])                               # (d, m, 2 ns)
        return lambda design, k: _unsteady(st, R, T, design, k)

    def steady(self) -> np.ndarray:
        """Q(0) (m, m) per unit dynamic pressure."""
        m = self.rows.shape[2]
        if self._groups is not None:
            reps, P, _ = self._groups
            return 2.0 * (reps.steady_coefficients().T.reshape(-1) @ P).reshape(m, m)
        R, T = self.blocks()
        coeff = self.strips.steady_coefficients().T[None, :, :, None]      # (1, ns, 8, 1)
        return 2.0 * _generalized(R[None], T[None], coeff)[0, 0]


def _grouped(reps: Strips, on_basis: np.ndarray, design: np.ndarray, k: np.ndarray) -> np.ndarray:
    """Q (c, p, m, m) of the modal bases ``design`` (c,) whose strips fall in the groups of
    ``reps`` (one strip each), from their products with the coefficients' weights folded in,
    ``on_basis`` (d, G 5, m m) (Σ_j w_jtg P_gj), at their wing reduced frequencies ``k``
    (c, p): Σ_gt basis_t(k_g) on_basis_gt, one small product."""
    c, p = k.shape
    m = math.isqrt(on_basis.shape[-1])
    basis = theory.coefficient_basis(reps.local_reduced_frequency(k), axis=-1)   # (c, p, G, 5)
    Q = basis.reshape(c, p, -1) @ on_basis[design]
    return (2.0 * (k / reps.b_ref) ** 2)[..., None, None] * Q.reshape(c, p, m, m)


def _unsteady(st: Strips, R: np.ndarray, T: np.ndarray, design: np.ndarray,
              k: np.ndarray) -> np.ndarray:
    """Q (c, p, m, m) of the modal bases ``design`` (c,) of the basis blocks R, T (d, ...)
    (:attr:`ModalStrips.basis_blocks`) at their wing reduced frequencies ``k`` (c, p), in
    chunks of CHUNK_ENTRIES modal loads."""
    c, p = k.shape
    ns, m = R.shape[1], R.shape[2] // 2
    k_loc = np.moveaxis(st.local_reduced_frequency(k), -1, 1)           # (c, ns, p)
    out = np.empty((c, p, m, m), dtype=complex)
    rows_step = max(1, CHUNK_ENTRIES // (2 * ns * m * p))
    cols_step = p if rows_step > 1 else max(1, CHUNK_ENTRIES // (2 * ns * m))
    for lo in range(0, c, rows_step):
        r = slice(lo, lo + rows_step)
        for lo_k in range(0, p, cols_step):
            q = slice(lo_k, lo_k + cols_step)
            kk = k[r, q]
            basis = theory.coefficient_basis(k_loc[r, :, q], axis=2)           # (c, ns, 5, p)
            Q = _generalized(R[design[r]], T[design[r]], basis)
            out[r, q] = (2.0 * (kk / st.b_ref) ** 2)[..., None, None] * Q
    return out


@dataclass(frozen=True)
class StripOperator:
    """Strip theory linked to one structural model (an :class:`~solver.aero.base.AeroOperator`)."""

    strips: Strips
    model: Model

    @property
    def b_ref(self) -> float:
        return self.strips.b_ref

    def steady(self) -> sp.csr_matrix:
        """A₀ (n, n) per unit dynamic pressure (Eq. 25), sparse (element-banded), not
        symmetric; formed once for the strips and DOF map (every layup of a planform shares
        both): not to be changed in place."""
        dofs = self.model.dofs
        return self.strips.steady_by_dofs.get(id(dofs), lambda: (
            dofs, self._assembled(self.strips.steady_coefficients(), 2.0)))[1]

    def unsteady(self, k: float) -> sp.csr_matrix:
        """The physical Q̃(k) (n, n) per unit dynamic pressure at one reduced frequency k > 0,
        sparse, complex: Φᵀ Q̃(k) Φ is ``generalized(Φ)(k)`` for any basis Φ. The design
        sensitivities (:mod:`solver.design`) apply it to mode-shape derivatives."""
        st = self.strips
        return self._assembled(st.coefficients(np.array([float(k)]))[:, 0],
                               2.0 * (float(k) / st.b_ref) ** 2)

    def _assembled(self, c: np.ndarray, scale: float) -> sp.csr_matrix:
        """Σ over strips of scale·w_s (N_wᵀ Σ_j c_j N_j + N_τᵀ Σ_j c_{4+j} N_j) on the free DOFs,
        from strip coefficients ``c`` (8, ns)."""
        st = self.strips
        loads = np.einsum("ajs,jsk->sak", c.reshape(2, 4, -1), st.shape)   # (ns, 2, 12)
        tests = (scale * st.weight)[:, None, None] * np.moveaxis(st.shape[:2], 0, -1)  # (ns, 12, 2)
        local = tests @ loads                              # lift on w, moment on τ: (ns, 12, 12)
        ne = self.model.layout.n_elements
        starts = np.flatnonzero(np.r_[True, st.element[1:] != st.element[:-1]])
        if np.array_equal(st.element[starts], np.arange(ne)):   # every element's strips in a run
            Ae = np.add.reduceat(local, starts, axis=0)
        else:
            Ae = np.zeros((ne, 12, 12), dtype=local.dtype)
            np.add.at(Ae, st.element, local)
        return self.model.dofs.scatter(Ae)

    def generalized(self, shapes: np.ndarray) -> ModalStrips:
        return ModalStrips(self.strips, modal_rows(self.model, self.strips, shapes))


STEADY_KEPT = 4
"""DOF maps (a wing's elements, kinks and fixed DOFs) whose A₀ each strips keep."""
_STRIPS: Kept[Strips] = Kept(16)
"""The strips of the last planforms (with their ``[aero]`` table and Mach number) asked for."""


class StripModel:
    """Swept strip theory; ``[aero] finite_span = "weissinger"`` takes its lift slopes from
    Weissinger's L-method (with the mirror image unless ``[aero] root = "free"``)."""

    name = "strip"

    def geometry_key(self, wing: Wing) -> tuple:
        return planform_key(wing), wing.aero, wing.flow.mach

    def geometry(self, wing: Wing) -> Strips:
        """The wing's strips, kept for the last planforms asked for in this process
        (:data:`_STRIPS`, a few kB each): every analysis of a layup on one planform shares them."""
        build = weissinger_strips if wing.aero.finite_span == "weissinger" else strips
        return _STRIPS.get(self.geometry_key(wing), lambda: build(wing))

    def operator(self, geometry: object, model: Model) -> StripOperator:
        assert isinstance(geometry, Strips)
        return StripOperator(geometry, model)

    def summary(self, geometry: object, wing: Wing) -> AeroSummary:
        return AeroSummary(self.name, wing.flow.mach)


MODEL = StripModel()
