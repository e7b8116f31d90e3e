"""Global stiffness and mass of a wing: sections at Gauss stations, element matrices,
kink transformations, clamped root, sparse assembly.

Global DOFs live at the nodes (root = node 0): w_b, w_b', w_s, tau, and w_s', tau'. The
slopes w_s' (shear strain) and tau' jump where GA or GJ jump, so at a node between elements
of different section properties, or at a kink, each side has its own w_s' and tau'.
Rotations (tau, w_b') at a node are expressed in the frame of the element inboard of it; an
element whose sweep differs by δ from its inboard neighbour sees
[tau, w_b']_local = [[cos δ, sin δ], [-sin δ, cos δ]] [tau, w_b']_node.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from dataclasses import fields as dc_fields
from functools import cached_property, partial

import numpy as np
import scipy.sparse as sp

from solver import rules
from solver.kept import Kept
from solver.model import Segment, Wing
from solver.structure import element
from solver.structure.damage import damage_factors
from solver.structure.layout import Layout, element_fractions, planform_key
from solver.structure.layout import layout as make_layout
from solver.structure.section import SectionProperties, stacked_sections_properties

NODE_DOFS = ("w_b", "w_b'", "w_s", "tau")
"""Names of the always-shared nodal DOFs (the slopes w_s', tau' may be split)."""

CLAMPED = ((0, "w_b"), (0, "w_b'"), (0, "w_s"), (0, "tau"))
"""The clamped root: w_s' (shear strain) and tau' stay free (no extra warping restraint)."""

_JUMP_TOL = 1e-9

_DOF_MAPS: Kept[DofMap] = Kept(64)
"""The last DOF maps built, by planform, section-jump pattern, Euler elements and fixed DOFs:
a study's designs share one, and its sparsity pattern."""

ELEMENT_CHUNK = 256
"""The most elements (of all designs) :func:`assemble_many` builds at once (a larger wing goes
alone): the thin-walled kernel holds about 0.15 MB per element, so a chunk stays near 40 MB;
the default wing's 181-design study is fastest in chunks of this size (its arrays stay in
cache)."""


@dataclass(frozen=True)
class DofMap:
    """Where each element's 12 retained DOFs sit among the free global DOFs.

    ``loc`` (e, 12): free DOF index of each retained element DOF (-1 = fixed); ``T``
    (e, 12, 12): element-from-nodal transformation (the kink rotations); ``node_index``
    (nodes, 4): the free DOF index of each name of ``NODE_DOFS`` at each node (-1 = fixed);
    ``n`` the number of free DOFs.
    """

    loc: np.ndarray
    T: np.ndarray
    node_index: np.ndarray
    n: int

    def element_dofs(self, q: np.ndarray) -> np.ndarray:
        """Retained local DOFs of every element from global ``q`` (n,) or (n, m) -> (e, 12[, m])."""
        q = np.asarray(q)
        ext = np.concatenate([q, np.zeros((1,) + q.shape[1:], dtype=q.dtype)])
        return np.einsum("eij,ej...->ei...", self.T, ext[self.loc])

    def scatter(self, Ae: np.ndarray) -> sp.csr_matrix:
        """Σ_e Tᵀ A_e T over the free DOFs, sparse (n, n), from element matrices (e, 12, 12)."""
        return self.scatter_many(Ae[None])[0]

    def scatter_many(self, Ae: np.ndarray) -> list[sp.csr_matrix]:
        """:meth:`scatter` of d sets of element matrices (d, e, 12, 12) at once."""
        d, e = Ae.shape[:2]
        Ag = Ae.reshape(d * e, 12, 12)
        kinked = (np.arange(d)[:, None] * e + self._kinked).ravel()
        if kinked.size:   # elsewhere T = I, and Tᵀ A T = A exactly
            T = np.tile(self.T[self._kinked], (d, 1, 1))
            turned = np.einsum("eki,ekl,elj->eij", T, Ag[kinked], T)   # (Ag's layout kept)
            Ag = Ag.copy()
            Ag[kinked] = turned
        keep, slot, indices, indptr = self._pattern
        nnz = len(indices)
        where = (slot[None] + nnz * np.arange(d)[:, None]).ravel()
        values = Ag.reshape(d, -1)[:, keep].ravel()
        data = np.bincount(where, values.real, minlength=d * nnz)
        if np.iscomplexobj(values):
            data = data + 1j * np.bincount(where, values.imag, minlength=d * nnz)
        return [sp.csr_matrix((row, indices, indptr), shape=(self.n, self.n))
                for row in data.reshape(d, nnz)]

    def scatter_vector(self, fe: np.ndarray) -> np.ndarray:
        """Σ_e Tᵀ f_e over the free DOFs (n,), from element vectors (e, 12)."""
        fg = np.einsum("eki,ek->ei", self.T, fe)
        f = np.zeros(self.n + 1)
        np.add.at(f, np.where(self.loc < 0, self.n, self.loc).ravel(), fg.ravel())
        return f[:-1]

    @cached_property
    def _kinked(self) -> np.ndarray:
        """The elements whose T is not the identity."""
        return np.flatnonzero((self.T != np.eye(12)).any((1, 2)))

    @cached_property
    def _pattern(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The sparsity of :meth:`scatter`: which of the e·144 element entries land on free
        DOFs (mask), the CSR data slot of each, and the CSR ``indices`` and ``indptr``. At
        most two elements share a DOF, so summing the entries in any order gives the same
        bits."""
        n = self.n
        loc = np.where(self.loc < 0, n, self.loc)
        rows = np.repeat(loc, 12, axis=1).ravel()
        cols = np.tile(loc, (1, 12)).ravel()
        keep = (rows < n) & (cols < n)
        flat, slot = np.unique(rows[keep] * n + cols[keep], return_inverse=True)
        indptr = np.concatenate([[0], np.cumsum(np.bincount(flat // n, minlength=n))])
        return keep, slot.ravel(), (flat % n).astype(np.int32), indptr.astype(np.int32)


@dataclass(frozen=True)
class Model:
    """The assembled structural model.

    ``K``, ``M``: sparse (n, n) over the free DOFs; ``dofs``: where element DOFs go;
    ``recovery`` (e, 9, 12): condensed DOFs from retained ones; ``props``: section properties
    at ``stations`` (e, s): fractions of each element, in this order: 0, the Gauss points,
    1, then the midpoint 0.5; ``weights``: the Gauss weights.
    """

    layout: Layout
    props: SectionProperties
    stations: np.ndarray
    weights: np.ndarray
    K: sp.csr_matrix
    M: sp.csr_matrix
    dofs: DofMap
    recovery: np.ndarray

    @property
    def n_dof(self) -> int:
        return self.K.shape[0]

    @property
    def gauss(self) -> slice:
        """The Gauss stations within ``stations``."""
        return slice(1, 1 + len(self.weights))

    @property
    def gauss_stations(self) -> np.ndarray:
        """The Gauss points as fractions of each element (g,)."""
        return self.stations[self.gauss]

    @property
    def gauss_props(self) -> SectionProperties:
        """Section properties at the Gauss stations (e, g)."""
        return self.props[:, self.gauss]

    @property
    def midpoint_props(self) -> SectionProperties:
        """Section properties at each element's midpoint (e,)."""
        return self.props[:, -1]

    @property
    def end_props(self) -> tuple[SectionProperties, SectionProperties]:
        """Section properties at the start and the end of each element (e,), (e,)."""
        return self.props[:, 0], self.props[:, len(self.weights) + 1]

    @property
    def mass(self) -> float:
        """Structural plus non-structural mass [kg], by the elements' Gauss rule."""
        return float((self.gauss_props.mass * self.weights * self.layout.length[:, None]).sum())

    def element_dofs(self, q: np.ndarray) -> np.ndarray:
        """Retained local DOFs (e, 12) of every element from global ``q`` (n,) or (n, m) -> (e, 12, m)."""
        return self.dofs.element_dofs(q)


def station_properties(wing: Wing, lay: Layout, stations: np.ndarray) -> SectionProperties:
    """Section properties at fractions ``stations`` (s,) of every element -> arrays (e, s, ...)."""
    return _stations([wing], [lay], stations)


def _stations(wings: Sequence[Wing], lays: Sequence[Layout], stations: np.ndarray
              ) -> SectionProperties:
    """:func:`station_properties` of ``wings`` (of the same span, warping correction and box
    theory) on their layouts, every wing's elements joined (Σ e, s, ...): one section call."""
    rep = len(stations)
    requests = []
    for wing, lay in zip(wings, lays):
        factors = damage_factors(wing) if wing.damage else None
        fractions = element_fractions(lay, stations)
        for i, seg in enumerate(wing.segments):
            elems = np.flatnonzero(lay.segment == i)
            requests.append(_request(seg, fractions[elems].ravel(), rep, factors, elems))
    return _reshaped(wings[0], requests, rep)


def segment_station_properties(wing: Wing, lay: Layout, stations: np.ndarray, index: int,
                               segment: Segment, factors: list[tuple[np.ndarray, ...]]
                               ) -> SectionProperties:
    """Section properties (e_i, s, ...) at fractions ``stations`` (s,) of the elements of segment
    ``index`` of ``wing``, with its section taken from ``segment`` (the wing's own, or a variant of
    it: :mod:`solver.design` passes one with complex ply values); ``factors`` are
    :func:`~solver.structure.damage.damage_factors` of the wing."""
    elems = np.flatnonzero(lay.segment == index)
    rep = len(stations)
    request = _request(segment, element_fractions(lay, stations)[elems].ravel(), rep, factors, elems)
    return _reshaped(wing, [request], rep)


def _request(segment: Segment, s: np.ndarray, rep: int, factors, elems: np.ndarray) -> tuple:
    """One segment's (segment, fractions, per-laminate damage factors or None: intact) for the
    section code."""
    if factors is None:
        return segment, s, None
    per_skin = tuple(np.repeat([factors[e][k] for e in elems], rep, axis=0).reshape(len(s), -1)
                     for k in range(len(factors[elems[0]])))
    return segment, s, per_skin


def _reshaped(wing: Wing, requests: list, rep: int) -> SectionProperties:
    """The sections of ``requests`` (one call for all, with ``wing``'s options), their
    (Σ n_e · rep, ...) rows as (Σ n_e, rep, ...)."""
    props = stacked_sections_properties(requests, span=wing.span,
                                        warping=wing.analysis.warping_correction,
                                        theory=wing.analysis.box_theory)
    return SectionProperties(**{f.name: getattr(props, f.name).reshape(
        (-1, rep) + getattr(props, f.name).shape[1:]) for f in dc_fields(props)})


def midpoint_sections(wing: Wing) -> SectionProperties:
    """Section properties (e,) at every element's midpoint, without assembling anything."""
    return station_properties(wing, make_layout(wing), np.array([0.5]))[:, 0]


def _jumps(start: SectionProperties, end: SectionProperties) -> np.ndarray:
    """(e,) True where the section at the start of element i differs from the end of element
    i - 1 (stiffness or transverse shear, relatively by ``_JUMP_TOL``); False at element 0."""
    a, b = end.stiffness[:-1], start.stiffness[1:]
    scale = np.maximum(np.maximum(np.abs(a).max((1, 2)), np.abs(b).max((1, 2))), 1e-300)
    ga, gb = end.GA[:-1], start.GA[1:]
    both = np.isfinite(ga) & np.isfinite(gb)
    ga, gb = np.where(both, ga, 0.0), np.where(both, gb, 0.0)
    shear = (np.isfinite(end.GA[:-1]) != np.isfinite(start.GA[1:])) | (
        np.abs(ga - gb) > _JUMP_TOL * np.maximum(np.maximum(np.abs(ga), np.abs(gb)), 1e-300))
    return np.concatenate([[False], (np.abs(a - b).max((1, 2)) > _JUMP_TOL * scale) | shear])


def _dof_map(lay: Layout, jumps: np.ndarray):
    """Global numbering (before fixing) and the kink transformations; ``jumps`` (e,) from
    :func:`_jumps`."""
    ne = lay.n_elements
    count = 0

    def new() -> int:
        nonlocal count
        count += 1
        return count - 1

    node = np.array([[new() for _ in NODE_DOFS] for _ in range(ne + 1)])
    left = np.zeros((ne + 1, 2), dtype=int)    # (w_s', tau') seen by the element ending here
    right = np.zeros((ne + 1, 2), dtype=int)   # ... by the element starting here
    T = np.tile(np.eye(12), (ne, 1, 1))
    for i in range(ne + 1):
        left[i] = right[i] = [new(), new()]
        if 0 < i < ne:
            kink = lay.sweep[i] - lay.sweep[i - 1]
            if kink != 0.0 or jumps[i]:
                right[i] = [new(), new()]
            if kink != 0.0:
                c, s = np.cos(kink), np.sin(kink)
                T[i][np.ix_([8, 1], [8, 1])] = [[c, s], [-s, c]]
    e = np.arange(ne)
    wb, wbp, ws, tau = (node[:, k] for k in range(4))
    loc = np.stack([wb[e], wbp[e], wb[e + 1], wbp[e + 1],
                    ws[e], right[e, 0], ws[e + 1], left[e + 1, 0],
                    tau[e], right[e, 1], tau[e + 1], left[e + 1, 1]], axis=1)
    return loc, T, node, count


def _dofs(lay: Layout, jumps: np.ndarray, euler: np.ndarray, fixed) -> DofMap:
    """The free DOFs of a wing on ``lay`` with section ``jumps`` (e,), Euler-Bernoulli
    elements ``euler`` (e,) (their w_s DOFs fixed) and the ``fixed`` (node, name) pairs."""
    loc_all, T, node, n_all = _dof_map(lay, jumps)
    is_fixed = np.zeros(n_all, dtype=bool)
    for n, name in fixed:
        is_fixed[node[n, NODE_DOFS.index(name)]] = True
    is_fixed[loc_all[euler][:, 4:8].ravel()] = True
    free_index = np.full(n_all, -1)
    free_index[~is_fixed] = np.arange((~is_fixed).sum())
    dofs = DofMap(free_index[loc_all], T, free_index[node], int((~is_fixed).sum()))
    for a in (dofs.loc, dofs.T, dofs.node_index):
        a.setflags(write=False)       # shared by every model of its layout and jumps
    return dofs


def assemble(wing: Wing, *, fixed=CLAMPED) -> Model:
    """Build sections, element matrices and the global K, M of ``wing``.

    ``fixed``: (node, name) pairs with names from ``NODE_DOFS``; default the clamped root.
    Elements with Euler-Bernoulli sections (beam without GA) lose their w_s DOFs.
    """
    return assemble_many([wing], fixed=fixed)[0]


def assemble_many(wings: Sequence[Wing], *, fixed=CLAMPED) -> list[Model]:
    """:func:`assemble` of every wing of ``wings``, in order, built together: the sections of
    all of them in one call per span, warping correction and box theory (designs differing only
    in their plies' angles share section rows), the element matrices of all in one call (at most
    ``ELEMENT_CHUNK`` elements at once), one layout per planform, one DOF map and sparsity
    pattern per layout and section-jump pattern. Each model equals the one assembled alone."""
    planforms = [planform_key(w) for w in wings]
    layouts: dict[tuple, Layout] = {}
    for w, key in zip(wings, planforms):
        if key not in layouts:
            layouts[key] = make_layout(w)
    lays = [layouts[key] for key in planforms]
    batches: dict[tuple, list[list[int]]] = {}
    filled: dict[tuple, int] = {}        # elements in each batch's last chunk
    for k, w in enumerate(wings):
        options = (w.span, w.analysis.warping_correction, w.analysis.box_theory)
        chunks = batches.setdefault(options, [[]])
        size = lays[k].n_elements
        if chunks[-1] and filled[options] + size > ELEMENT_CHUNK:
            chunks.append([])
            filled[options] = 0
        chunks[-1].append(k)
        filled[options] = filled.get(options, 0) + size
    out: list = [None] * len(wings)
    for members in (c for chunks in batches.values() for c in chunks):
        models = _assembled([wings[k] for k in members], [lays[k] for k in members],
                            [planforms[k] for k in members], fixed)
        for k, model in zip(members, models):
            out[k] = model
    return out


def _assembled(wings: list[Wing], lays: list[Layout], planforms: list[tuple], fixed
               ) -> list[Model]:
    """The models of ``wings`` (of one span, warping correction and box theory) on ``lays``
    (of :func:`~solver.structure.layout.planform_key` ``planforms``)."""
    sg, wg = element.gauss_rule()
    stations = np.concatenate([[0.0], sg, [1.0, 0.5]])
    props = _stations(wings, lays, stations)
    pg = props[:, 1:1 + len(sg)]
    L = np.concatenate([lay.length for lay in lays])
    K24 = element.stiffness(L, sg, wg, pg.stiffness, pg.GA)
    M24 = element.mass(L, sg, wg, pg.mass, pg.static_moment, pg.polar_inertia,
                       pg.rotary_inertia)
    red = element.condense(K24, M24)
    jumps = _jumps(props[:, 0], props[:, 1 + len(sg)])
    euler = ~np.isfinite(props.GA[:, 0])
    ends = np.cumsum([lay.n_elements for lay in lays])
    parts = [slice(a, b) for a, b in zip(np.r_[0, ends[:-1]], ends)]
    dofs = []
    for lay, planform, part in zip(lays, planforms, parts):
        key = (planform, jumps[part][1:].tobytes(), euler[part].tobytes(), tuple(fixed))
        dofs.append(_DOF_MAPS.get(key, partial(_dofs, lay, jumps[part], euler[part], fixed)))
    K: list = [None] * len(wings)
    M: list = [None] * len(wings)
    shared: dict[int, list[int]] = {}
    for k, d in enumerate(dofs):
        shared.setdefault(id(d), []).append(k)
    for members in shared.values():
        rows = np.concatenate([np.arange(parts[k].start, parts[k].stop) for k in members])
        d, e = dofs[members[0]], lays[members[0]].n_elements
        for out, Ae in ((K, red.K), (M, red.M)):
            for k, A in zip(members, d.scatter_many(Ae[rows].reshape(len(members), e, 12, 12))):
                out[k] = A
    models = []
    for k, (lay, part) in enumerate(zip(lays, parts)):
        rules.finite(K[k], "the stiffness matrix")
        rules.finite(M[k], "the mass matrix")
        models.append(Model(lay, props[part], stations, wg, K[k], M[k], dofs[k],
                            red.recovery[part]))
    return models
