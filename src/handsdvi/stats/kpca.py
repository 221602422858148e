"""Nonlinear dimension reduction: kernel PCA with pre-images (seed 000 slide 42).

Slide 42: "data dimension reduction ... using linear and nonlinear PCA".

Kernel PCA (Schoelkopf, Smola & Mueller 1998) with the RBF kernel ``k(x, y) = exp(-gamma
|x - y|^2)``: the centred kernel matrix ``Kc = (I - 1/N) K (I - 1/N)`` of N training postures
is diagonalised, ``Kc a_j = lambda_j a_j`` with ``a_j`` scaled so that ``lambda_j |a_j|^2 = 1``;
a posture's j-th coordinate is ``beta_j = sum_i a_ij kc(x, x_i)``. A point of feature space
has no exact pre-image in general; the reconstruction of x from its q coordinates is the
posture z that minimises the feature-space distance to the projection, found by the
fixed-point iteration of Mika et al. (1999, eq. 10)::

    z <- sum_i g_i k(z, x_i) x_i / sum_i g_i k(z, x_i),   g_i = sum_j beta_j a_ij + (1 - sum_l
         sum_j beta_j a_lj) / N

(``g`` includes the centring), started from the linear-PCA reconstruction; a step whose
denominator vanishes keeps the previous z.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handsdvi._checks import check_float
from handsdvi.errors import DataError
from handsdvi.stats.gmm import check_samples
from handsdvi.synergy import SynergyBasis

__all__ = ["KernelPCA", "ReductionResult", "compare_reduction", "fit_kpca"]

FloatArray = NDArray[np.float64]


def _sqdist(A: FloatArray, B: FloatArray) -> FloatArray:
    d: FloatArray = np.sum(A * A, axis=1)[:, None] + np.sum(B * B, axis=1)[None, :] - 2.0 * A @ B.T
    return np.maximum(d, 0.0)


@dataclass(frozen=True, eq=False)
class KernelPCA:
    """RBF kernel PCA of training postures (a frozen value).

    Attributes
    ----------
    X : ndarray, shape (N, n)
        Training postures (rad).
    gamma : float
        Kernel width (1 / rad^2).
    alphas : ndarray, shape (N, q)
        Expansion coefficients, scaled so that the components have unit norm in feature space.
    lambdas : ndarray, shape (q,)
        Eigenvalues of the centred kernel matrix.
    col_mean : ndarray, shape (N,)
        Column means of the training kernel matrix.
    total_mean : float
        Mean of the training kernel matrix.
    linear : SynergyBasis
        The linear PCA of the same postures with q components (the pre-image's start).
    """

    X: FloatArray
    gamma: float
    alphas: FloatArray
    lambdas: FloatArray
    col_mean: FloatArray
    total_mean: float
    linear: SynergyBasis

    @property
    def n_components(self) -> int:
        """Number q of components."""
        return int(self.alphas.shape[1])

    def transform(self, Y: ArrayLike) -> FloatArray:
        """Kernel-PCA coordinates of postures, shape (M, q)."""
        A = check_samples(Y, "Y")
        if A.shape[1] != self.X.shape[1]:
            raise DataError(f"Y: expected {self.X.shape[1]} columns, got {A.shape[1]}")
        Kt = np.exp(-self.gamma * _sqdist(A, self.X))  # (M, N)
        Kc = Kt - Kt.mean(axis=1, keepdims=True) - self.col_mean[None, :] + self.total_mean
        out: FloatArray = Kc @ self.alphas
        return out

    def preimage(self, beta: ArrayLike, start: ArrayLike, iterations: int = 100) -> FloatArray:
        """Pre-images of kernel-PCA coordinates by the Mika et al. (1999) fixed point.

        Parameters
        ----------
        beta : array_like, shape (M, q)
        start : array_like, shape (M, n)
            Initial postures (rad).
        iterations : int
            Fixed-point iterations.

        Returns
        -------
        ndarray, shape (M, n)
        """
        B = np.asarray(beta, dtype=np.float64)
        Z = np.array(start, dtype=np.float64)
        N = self.X.shape[0]
        G = B @ self.alphas.T  # (M, N)
        G += (1.0 - G.sum(axis=1, keepdims=True)) / N
        for _ in range(iterations):
            W = G * np.exp(-self.gamma * _sqdist(Z, self.X))  # (M, N)
            den = W.sum(axis=1)
            ok = np.abs(den) > 1e-12
            Z[ok] = (W[ok] @ self.X) / den[ok, None]
        return Z

    def reconstruct(self, Y: ArrayLike, iterations: int = 100) -> FloatArray:
        """Postures projected on the q components and mapped back (pre-images), shape (M, n)."""
        A = check_samples(Y, "Y")
        start = self.linear.reconstruct(self.linear.project(A))
        return self.preimage(self.transform(A), start, iterations)


def fit_kpca(X: ArrayLike, n_components: int, gamma: float | None = None) -> KernelPCA:
    """Fit RBF kernel PCA (Schoelkopf et al. 1998).

    Parameters
    ----------
    X : array_like, shape (N, n)
        Training postures (rad); the cost is O(N^3), keep N to a few thousand.
    n_components : int
        Components q kept, 1 .. min(n, N - 1).
    gamma : float, optional
        Kernel width (1 / rad^2); default ``1 / median(|x_i - x_j|^2)``.

    Returns
    -------
    KernelPCA

    Raises
    ------
    DataError
        Bad postures or parameters.
    """
    A = check_samples(X, "X", min_rows=3)
    N, n = A.shape
    if isinstance(n_components, bool) or not isinstance(n_components, int | np.integer):
        raise DataError(f"n_components: expected an integer, got {n_components!r}")
    q = int(n_components)
    if not 1 <= q <= min(n, N - 1):
        raise DataError(f"n_components: expected 1..{min(n, N - 1)}, got {q}")
    D2 = _sqdist(A, A)
    if gamma is None:
        med = float(np.median(D2[np.triu_indices(N, 1)]))
        if med <= 0.0:
            raise DataError("X: the postures are (almost) all identical; nothing to reduce")
        g = 1.0 / med
    else:
        g = check_float("gamma", gamma, positive=True)
    K = np.exp(-g * D2)
    col = K.mean(axis=0)
    tot = float(col.mean())
    Kc = K - col[None, :] - col[:, None] + tot
    lam, V = np.linalg.eigh(Kc)
    order = np.argsort(lam)[::-1][:q]
    lam, V = lam[order], V[:, order]
    if np.any(lam <= 1e-12):
        raise DataError(f"X: only {int(np.sum(lam > 1e-12))} nonzero kernel components; lower q")
    alphas = V / np.sqrt(lam)[None, :]
    return KernelPCA(A.copy(), g, alphas, lam, col, tot, SynergyBasis.fit(A, q))


@dataclass(frozen=True, eq=False)
class ReductionResult:
    """Leave-one-subject-out reconstruction error of linear PCA and kernel PCA at equal q.

    Attributes
    ----------
    n_components : int
        q, the same for both.
    rmse_linear, rmse_kernel : float
        RMSE (rad) of the held-out postures reconstructed from q coordinates.
    fold_rmse_linear, fold_rmse_kernel : ndarray, shape (n_folds,)
    subjects : tuple of int
    """

    n_components: int
    rmse_linear: float
    rmse_kernel: float
    fold_rmse_linear: FloatArray
    fold_rmse_kernel: FloatArray
    subjects: tuple[int, ...]


def compare_reduction(
    postures: Sequence[ArrayLike],
    n_components: int,
    *,
    max_train: int = 200,
    max_test: int = 200,
    iterations: int = 100,
    gamma: float | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> ReductionResult:
    """Linear against kernel PCA on held-out subjects (each subject held out in turn).

    Parameters
    ----------
    postures : sequence of array_like, each shape (N_s, n)
        One posture matrix per subject (at least 2).
    n_components : int
        q for both methods.
    max_train, max_test : int
        Postures per subject used (evenly spaced): the kernel matrix is (6 max_train)^2.
    iterations : int
        Pre-image fixed-point iterations.
    gamma : float, optional
        Kernel width (default: the median heuristic of :func:`fit_kpca`).
    progress : callable(done, total), optional

    Returns
    -------
    ReductionResult

    Raises
    ------
    DataError
        Fewer than 2 subjects or bad sizes.
    """
    Xs = [check_samples(X, f"postures[{i}]", min_rows=2) for i, X in enumerate(postures)]
    if len(Xs) < 2:
        raise DataError(
            f"leave-one-subject-out needs at least 2 subjects, got {len(Xs)}; give a data set "
            "of several subjects"
        )
    for name, v in (("max_train", max_train), ("max_test", max_test)):
        if isinstance(v, bool) or not isinstance(v, int | np.integer) or v < 2:
            raise DataError(f"{name}: expected an integer >= 2, got {v!r}")

    def pick(X: FloatArray, m: int) -> FloatArray:
        rows: FloatArray = X[np.linspace(0, X.shape[0] - 1, min(m, X.shape[0])).astype(int)]
        return rows

    lin, ker = [], []
    sq_l = sq_k = 0.0
    count = 0
    for f in range(len(Xs)):
        train = np.concatenate([pick(X, max_train) for g, X in enumerate(Xs) if g != f])
        test = pick(Xs[f], max_test)
        model = fit_kpca(train, n_components, gamma)
        Xl = model.linear.reconstruct(model.linear.project(test))
        Xk = model.reconstruct(test, iterations)
        el = float(np.sum((Xl - test) ** 2))
        ek = float(np.sum((Xk - test) ** 2))
        lin.append(np.sqrt(el / test.size))
        ker.append(np.sqrt(ek / test.size))
        sq_l += el
        sq_k += ek
        count += test.size
        if progress is not None:
            progress(f + 1, len(Xs))
    return ReductionResult(
        int(n_components),
        float(np.sqrt(sq_l / count)),
        float(np.sqrt(sq_k / count)),
        np.array(lin),
        np.array(ker),
        tuple(range(1, len(Xs) + 1)),
    )
