"""Static divergence, Eq. (25): (A₀ - μ K) u = 0 with A₀ the steady aerodynamic stiffness per
unit dynamic pressure, μ = 1/q_d; the largest positive real μ. Density enters only to turn
q_d into a speed, V_d = √(2 q_d / ρ)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from solver.structure.modes import start_vector

REAL_TOL = 1e-7
"""An eigenvalue counts as real when |Im λ| <= REAL_TOL |λ| (A_stat is not symmetric)."""

DENSE_LIMIT = 400
"""Up to this many DOFs the dense eigenproblem is solved whole (all eigenvalues, LAPACK);
above it, Arnoldi on K⁻¹A₀ with a sparse factorisation of K finds the eigenvalues of
largest real part only (a 1000-element wing: 6000 DOFs, dense 30 s, Arnoldi well under 1 s)."""

_FIRST_BATCH = 12


@dataclass(frozen=True)
class Divergence:
    """Divergence speed [m/s], dynamic pressure ½ρV² [Pa] and mode shape (n,) (its largest
    component +1)."""

    speed_m_s: float
    dynamic_pressure_pa: float
    shape: np.ndarray


def largest_real_eigenvalue(A, K) -> tuple[float | None, np.ndarray | None]:
    """Largest positive real eigenvalue λ of A x = λ K x (K symmetric positive definite;
    each dense or sparse) and its vector; (None, None) when there is none."""
    if K.shape[0] > DENSE_LIMIT and sp.issparse(K):
        return _largest_real_sparse(A, K)
    A = A.toarray() if sp.issparse(A) else np.asarray(A)
    K = K.toarray() if sp.issparse(K) else np.asarray(K)
    L = np.linalg.cholesky(K)
    S = sla.solve_triangular(L, sla.solve_triangular(L, A, lower=True, check_finite=False).T,
                             lower=True, check_finite=False).T
    lam = np.linalg.eigvals(S)
    real = (lam.real > 0) & (np.abs(lam.imag) <= REAL_TOL * np.abs(lam))
    if not real.any():
        return None, None
    mu = float(lam.real[np.flatnonzero(real)[np.argmax(lam.real[real])]])
    y = _inverse_iteration(S, mu)
    return mu, sla.solve_triangular(L.T, y, lower=False, check_finite=False)


def _inverse_iteration(S: np.ndarray, mu: float) -> np.ndarray:
    """The eigenvector (n,) of ``S`` for its real eigenvalue ``mu``: two steps of inverse
    iteration shifted a hair off ``mu`` (half the cost of computing every eigenvector)."""
    lu = sla.lu_factor(S - mu * (1.0 + 1e-10) * np.eye(len(S)), check_finite=False)
    y = np.ones(len(S))
    for _ in range(2):
        y = sla.lu_solve(lu, y, check_finite=False)
        y = y / np.abs(y).max()
    return y


def _largest_real_sparse(A, K) -> tuple[float | None, np.ndarray | None]:
    """:func:`largest_real_eigenvalue` by Arnoldi (ARPACK) on K⁻¹A, the eigenvalues of
    largest real part first: a real positive one among them is the largest of all; while
    none is and the last found still has a positive real part, ask for twice as many."""
    n = K.shape[0]
    solve = spla.splu(sp.csc_matrix(K)).solve
    op = spla.LinearOperator((n, n), matvec=lambda x: solve(A @ x), dtype=float)
    count = _FIRST_BATCH
    while True:
        count = min(count, n - 2)
        lam, vec = spla.eigs(op, k=count, which="LR", tol=1e-12, v0=start_vector(n))
        real = (lam.real > 0) & (np.abs(lam.imag) <= REAL_TOL * np.abs(lam))
        if real.any():
            i = np.flatnonzero(real)[np.argmax(lam.real[real])]
            return float(lam.real[i]), vec[:, i].real
        if count >= n - 2 or lam.real.min() <= 0:
            return None, None
        count *= 2


def divergence(A0, K, density: float) -> Divergence | None:
    """Divergence from the steady aerodynamic stiffness per unit dynamic pressure ``A0`` and
    the stiffness ``K`` ((n, n), physical or modal, dense or sparse) in air of ``density``
    [kg/m³]. None when no real positive eigenvalue exists."""
    mu, x = largest_real_eigenvalue(A0, K)
    if mu is None or x is None:
        return None
    q = 1.0 / mu
    return Divergence(float(np.sqrt(2.0 * q / density)), float(q), x / x[np.argmax(np.abs(x))])
