"""Force decomposition of a grasp with synergies (seed 000, slides 13-14).

For a grasp resisting the external wrench ``w`` (``G lambda + w = 0``) the contact components
decompose as (slide 13)::

    lambda = -G_K^R w  +  E y  +  lambda_passive
             particular   active internal (synergy-controllable)   passive (preload)

* **Particular solution** ``lambda_p = -G_K^R w`` with ``G_K^R = C^-1 G^T (G C^-1 G^T)^-1`` the
  right inverse of G weighted by the stiffness ``C^-1`` (``C`` the compliance of
  :func:`~handsdvi.grasp.stiffness.compliance`): among all ``lambda`` with ``G lambda = -w`` it
  minimises the strain energy ``1/2 lambda^T C lambda`` stored in the contact, joint and
  synergy springs. :func:`particular_solution` computes it by the null-space method (a small
  ``(d - 6)`` system), never forming ``C^-1``.
* **Active internal forces** (slide 14): the internal forces (``ker G``) that a synergy
  displacement ``dsigma`` can change. From the quasi-statics, the synergies and the object
  motion produce ``d lambda = C^-1 (J S dsigma - G^T du)``; the reachable internal ones are
  therefore ::

        E = ker(G)  intersected with  range(C^-1 [J S, G^T])

  The slides write the same space as the range of ``(I - G_K^R G) C^-1 J S``, which needs the
  explicit inverse ``C^-1`` and ``(G C^-1 G^T)^-1`` (the naive formulation,
  :func:`controllable_internal_forces_explicit`, kept for tests and benchmarks). "A more
  efficient algorithm can be employed based on the intersection of subspaces" (slide 14):
  :func:`controllable_internal_forces` uses that ``lambda = N v`` (``N`` an orthonormal basis of
  ``ker G``) lies in ``C^-1 range(M)``, ``M = [J S, G^T]``, exactly when ``C N v`` lies in
  ``range(M)``, i.e. ``Q_perp^T C N v = 0`` with ``Q_perp`` an orthonormal basis of
  ``range(M)``'s complement. So ``E = ker G ∩ ker(Q_perp^T C)``, the null space of the stacked
  ``[G; Q_perp^T C]``: one pivoted QR of ``M`` (``d x (k + 6)``), one SVD of a
  ``(6 + d - rank M) x d`` matrix, a product with ``C`` and no inverse at all. The result is
  orthonormal and ``y`` are coordinates in it (slide 14: ``lambda_a = E y``).
* **Passive internal forces**: self-balanced forces that load no synergy,
  ``ker(G) ∩ ker(S^T J^T)``; they can only be present as a preload of the grasp and cannot be
  changed by the synergies. They are the ``C``-orthogonal complement of ``E`` inside ``ker G``
  (``ker G = E ⊕ passive``, since ``p^T C e = p^T (J S a + G^T b) = 0``), so
  ``dim E + dim passive = dim ker G``. With independent joints (``S = I``) they are Bicchi's
  passive internal forces ``ker G ∩ ker J^T`` of hyperstatic grasps.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from handsdvi.errors import DataError

__all__ = [
    "ForceDecomposition",
    "controllable_internal_forces",
    "controllable_internal_forces_explicit",
    "decompose_forces",
    "internal_force_basis",
    "particular_solution",
    "passive_internal_forces",
    "weighted_right_inverse",
]

FloatArray = NDArray[np.float64]

RANK_RTOL = 1e-9
"""Relative tolerance of every rank decision (singular values below ``RANK_RTOL * max``)."""


def _svd_split(A: FloatArray, rtol: float = RANK_RTOL) -> tuple[FloatArray, FloatArray, int]:
    """Return (U, Vt, rank) of a full SVD of ``A``."""
    U, s, Vt = np.linalg.svd(A, full_matrices=True)
    smax = float(s[0]) if s.size else 0.0
    r = int(np.count_nonzero(s > rtol * smax)) if smax > 0.0 else 0
    return U, Vt, r


def internal_force_basis(G: FloatArray) -> FloatArray:
    """Orthonormal basis of the internal forces ``ker G``.

    Parameters
    ----------
    G : ndarray, shape (6, d)

    Returns
    -------
    ndarray, shape (d, d - rank G)
    """
    _, Vt, r = _svd_split(G)
    return np.ascontiguousarray(Vt[r:].T)


def _check_w(G: FloatArray, w: ArrayLike) -> FloatArray:
    wa = np.asarray(w, dtype=np.float64).reshape(-1)
    if wa.shape != (G.shape[0],) or not np.all(np.isfinite(wa)):
        raise DataError(
            f"w: expected the external wrench as {G.shape[0]} finite numbers (force N, moment "
            f"N m), got {w!r}."
        )
    return wa


def particular_solution(G: FloatArray, C: FloatArray, w: ArrayLike) -> tuple[FloatArray, float]:
    """Minimum-strain-energy contact components that balance ``w``: ``-G_K^R w`` (slide 13).

    Solves ``min 1/2 lambda^T C lambda`` subject to ``G lambda = -w`` by the null-space method:
    ``lambda = lambda_0 + N z`` with ``lambda_0 = -G^+ w`` and
    ``(N^T C N) z = -N^T C lambda_0``.

    Parameters
    ----------
    G : ndarray, shape (6, d)
        Grasp matrix.
    C : ndarray, shape (d, d)
        Compliance at the contacts (symmetric positive definite).
    w : array_like, shape (6,)
        External wrench on the object (N, N m).

    Returns
    -------
    lambda_p : ndarray, shape (d,)
        The particular solution (N, N m).
    residual : float
        ``||G lambda_p + w||``; non-zero (beyond round-off) when ``w`` is not in ``range G``:
        no contact forces balance it.
    """
    return _particular(G, np.linalg.svd(G, full_matrices=True), C, _check_w(G, w))


def _particular(
    G: FloatArray,
    svd: tuple[FloatArray, FloatArray, FloatArray],
    C: FloatArray,
    wa: FloatArray,
) -> tuple[FloatArray, float]:
    U, s, Vt = svd
    smax = float(s[0]) if s.size else 0.0
    r = int(np.count_nonzero(s > RANK_RTOL * smax)) if smax > 0.0 else 0
    lam0 = -(Vt[:r].T @ ((U[:, :r].T @ wa) / s[:r]))
    N = Vt[r:].T
    if N.shape[1]:
        CN = C @ N
        z = np.linalg.solve(N.T @ CN, -(CN.T @ lam0))
        lam = lam0 + N @ z
    else:
        lam = lam0
    return lam, float(np.linalg.norm(G @ lam + wa))


def weighted_right_inverse(G: FloatArray, C: FloatArray) -> FloatArray:
    """The stiffness-weighted right inverse ``G_K^R = C^-1 G^T (G C^-1 G^T)^-1`` (slide 13).

    Explicit formula (two inverses), for reference and for the naive formulation; requires
    ``rank G = 6``.

    Parameters
    ----------
    G : ndarray, shape (6, d)
    C : ndarray, shape (d, d)

    Returns
    -------
    ndarray, shape (d, 6)
        ``G @ G_K^R = I``.
    """
    Keff = np.linalg.inv(C)
    KGt = Keff @ G.T
    return np.asarray(KGt @ np.linalg.inv(G @ KGt))


def controllable_internal_forces(
    G: FloatArray, J: FloatArray, S: FloatArray, C: FloatArray
) -> FloatArray:
    """Basis E of the active internal forces controllable by the synergies (subspace intersection).

    ``E = ker(G) ∩ range(C^-1 [J S, G^T])`` (see the module docstring; seed 000 slide 14),
    computed as the null space of the stacked ``[G; Q_perp^T C]`` (each block scaled by its
    norm), with ``Q_perp`` from a column-pivoted QR of ``M = [J S, G^T]``. No matrix is
    inverted. The rank decisions use the relative tolerance :data:`RANK_RTOL`; the result
    agrees with :func:`controllable_internal_forces_explicit` (tested for condition numbers of
    ``C`` up to about 1e7; beyond about 1e9, e.g. nearly rigid contacts with soft joints, both
    formulations degrade and the model should use rigid contacts instead).

    Parameters
    ----------
    G : ndarray, shape (6, d)
        Grasp matrix.
    J : ndarray, shape (d, n)
        Hand Jacobian.
    S : ndarray, shape (n, k)
        Engaged synergies (the identity for independent joints).
    C : ndarray, shape (d, d)
        Compliance at the contacts.

    Returns
    -------
    ndarray, shape (d, m)
        Orthonormal columns; ``m = dim E <= min(k, dim ker G)``.
    """
    d = G.shape[1]
    M = np.hstack([J @ S, G.T])
    Q, R, _ = scipy.linalg.qr(M, mode="full", pivoting=True, check_finite=False)
    dg = np.abs(np.diag(R))
    rM = int(np.count_nonzero(dg > RANK_RTOL * dg[0])) if dg.size and dg[0] > 0 else 0
    Qp = Q[:, rM:]
    gs = float(np.linalg.norm(G))
    cs = float(np.linalg.norm(C))
    if gs == 0.0 or cs == 0.0:
        raise DataError("G and C must be non-zero matrices.")
    A = np.vstack([G / gs, (Qp.T @ C) / cs])  # (6 + d - rank M, d)
    _, s, Vt = np.linalg.svd(A, full_matrices=True)
    r = int(np.count_nonzero(s > RANK_RTOL * s[0]))
    return np.ascontiguousarray(Vt[r:].T) if r < d else np.zeros((d, 0))


def controllable_internal_forces_explicit(
    G: FloatArray, J: FloatArray, S: FloatArray, C: FloatArray
) -> FloatArray:
    """The naive E: an orthonormal basis of ``range((I - G_K^R G) C^-1 J S)`` (slides 13-14).

    Forms ``C^-1`` and ``(G C^-1 G^T)^-1`` explicitly; for tests and benchmarks against
    :func:`controllable_internal_forces`. Requires ``rank G = 6``.

    Parameters
    ----------
    G, J, S, C
        As in :func:`controllable_internal_forces`.

    Returns
    -------
    ndarray, shape (d, m)
        Orthonormal columns.
    """
    Keff = np.linalg.inv(C)
    GKR = Keff @ G.T @ np.linalg.inv(G @ Keff @ G.T)
    P = (np.eye(G.shape[1]) - GKR @ G) @ Keff @ J @ S
    U, s, _ = np.linalg.svd(P, full_matrices=False)
    if not s.size or s[0] == 0.0:
        return np.zeros((G.shape[1], 0))
    r = int(np.count_nonzero(s > RANK_RTOL * s[0]))
    return np.ascontiguousarray(U[:, :r])


def passive_internal_forces(G: FloatArray, J: FloatArray, S: FloatArray) -> FloatArray:
    """Basis of the passive (preload) internal forces ``ker G ∩ ker(S^T J^T)``.

    Parameters
    ----------
    G : ndarray, shape (6, d)
    J : ndarray, shape (d, n)
    S : ndarray, shape (n, k)

    Returns
    -------
    ndarray, shape (d, p)
        Orthonormal columns; ``p = dim ker G - dim E``.
    """
    A = np.vstack([G, (J @ S).T])
    _, Vt, r = _svd_split(A)
    return np.ascontiguousarray(Vt[r:].T)


@dataclass(frozen=True)
class ForceDecomposition:
    """The force decomposition of slide 13 for one grasp, one set of synergies and one wrench.

    Attributes
    ----------
    f_p : ndarray, shape (d,)
        Particular (minimum strain energy) solution ``-G_K^R w`` (N, N m).
    E : ndarray, shape (d, m)
        Orthonormal basis of the synergy-controllable internal forces.
    passive : ndarray, shape (d, p)
        Orthonormal basis of the passive (preload) internal forces.
    internal : ndarray, shape (d, d - rank G)
        Orthonormal basis of all internal forces ``ker G``.
    rank_G : int
        Rank of the grasp matrix (6 when every wrench can be balanced).
    residual : float
        ``||G f_p + w||``: zero (to round-off) when ``w`` can be balanced by contact forces.
    """

    f_p: FloatArray
    E: FloatArray
    passive: FloatArray
    internal: FloatArray
    rank_G: int
    residual: float

    @property
    def controllable_dim(self) -> int:
        """``dim E``."""
        return int(self.E.shape[1])


def decompose_forces(
    G: FloatArray, J: FloatArray, S: FloatArray, C: FloatArray, w: ArrayLike
) -> ForceDecomposition:
    """Particular solution, active and passive internal-force bases (slides 13-14).

    Parameters
    ----------
    G : ndarray, shape (6, d)
        Grasp matrix.
    J : ndarray, shape (d, n)
        Hand Jacobian.
    S : ndarray, shape (n, k)
        Engaged synergies (``np.eye(n)`` for independent joint control).
    C : ndarray, shape (d, d)
        Compliance (:func:`~handsdvi.grasp.stiffness.compliance`).
    w : array_like, shape (6,)
        External wrench on the object (N, N m).

    Returns
    -------
    ForceDecomposition

    Raises
    ------
    DataError
        Shapes that do not match, or a non-finite wrench.
    """
    d = G.shape[1]
    if G.shape[0] != 6 or J.shape[0] != d or S.shape[0] != J.shape[1] or C.shape != (d, d):
        raise DataError(
            f"expected G (6, d), J (d, n), S (n, k), C (d, d); got G {G.shape}, J {J.shape}, "
            f"S {S.shape}, C {C.shape}."
        )
    _, Vt, r = _svd_split(G)
    N = np.ascontiguousarray(Vt[r:].T)
    f_p, res = particular_solution(G, C, w)
    E = controllable_internal_forces(G, J, S, C)
    P = passive_internal_forces(G, J, S)
    return ForceDecomposition(f_p=f_p, E=E, passive=P, internal=N, rank_G=r, residual=res)


def _principal_cosines(A: FloatArray, B: FloatArray) -> FloatArray:
    """Cosines of the principal angles between two orthonormal bases (for tests)."""
    if A.shape[1] == 0 or B.shape[1] == 0:
        return np.zeros(0)
    return np.asarray(scipy.linalg.svdvals(A.T @ B))
