"""Gaussian mixture models fitted by expectation-maximisation (seed 000 slide 42, "GMM").

A mixture of K Gaussians in d dimensions,

    p(x) = sum_k w_k N(x | mu_k, Sigma_k),

is fitted to N samples by EM (Dempster, Laird & Rubin 1977) from a k-means++ start (Arthur &
Vassilvitskii 2007) drawn with a fixed seed, so that a fit is reproducible. Every covariance
gets ``reg`` added to its diagonal (it keeps a component that collapses onto a few samples
invertible). All probabilities are handled as logarithms (log-sum-exp), so that
high-dimensional or far-away samples do not underflow.

The mixture is the building block of the per-class posture classifier (a bag of frames),
of Gaussian mixture regression (:mod:`handsdvi.stats.gmr`) and of the HMM's initial guess.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import logsumexp

from handsdvi._checks import check_float
from handsdvi.errors import DataError, ModelError

__all__ = [
    "GaussianMixture",
    "check_samples",
    "fit_gmm",
    "kmeans_pp",
    "log_gaussian",
]

FloatArray = NDArray[np.float64]
CovarianceType = Literal["full", "diag"]
_LOG_2PI = float(np.log(2.0 * np.pi))


def check_samples(X: ArrayLike, name: str = "X", min_rows: int = 1) -> FloatArray:
    """Validate and convert a (N, d) sample matrix.

    Parameters
    ----------
    X : array_like, shape (N, d)
        Samples, finite.
    name : str
        The argument's name, for the message.
    min_rows : int
        The fewest rows accepted.

    Returns
    -------
    ndarray, shape (N, d)
        A float64 C-contiguous copy-or-view.

    Raises
    ------
    DataError
        Not numeric, not 2-D, non-finite, or fewer than ``min_rows`` rows.
    """
    try:
        A = np.ascontiguousarray(X, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise DataError(f"{name}: expected a numeric (N, d) array, got {type(X).__name__}") from exc
    if A.ndim != 2 or A.shape[1] < 1:
        raise DataError(
            f"{name}: expected a 2-D (samples, dimensions) array, got shape {A.shape}; "
            "reshape a single sample with x[None, :]"
        )
    if A.shape[0] < min_rows:
        raise DataError(
            f"{name}: expected at least {min_rows} samples, got {A.shape[0]}; give more data "
            "or a smaller model"
        )
    if not np.isfinite(A).all():
        rows = np.flatnonzero(~np.isfinite(A).all(axis=1))
        raise DataError(
            f"{name}: expected finite values, got NaN/Inf in {rows.size} rows (first "
            f"{rows[:5].tolist()}); drop those rows first"
        )
    return A


def log_gaussian(X: FloatArray, mean: FloatArray, cov: FloatArray) -> FloatArray:
    """Log density of N(mean, cov) at each row of ``X``, through a Cholesky factor.

    Parameters
    ----------
    X : ndarray, shape (N, d)
    mean : ndarray, shape (d,)
    cov : ndarray, shape (d, d)
        Symmetric positive definite.

    Returns
    -------
    ndarray, shape (N,)
        ``-0.5 (d log 2 pi + log|cov| + (x - mean)^T cov^-1 (x - mean))``.

    Raises
    ------
    ModelError
        ``cov`` is not positive definite (raise the regularisation).
    """
    try:
        L = np.linalg.cholesky(cov)  # (d, d), lower
    except np.linalg.LinAlgError as exc:
        raise ModelError(
            "covariance is not positive definite; raise the regularisation (reg) or reduce "
            "the dimension"
        ) from exc
    Z = np.linalg.inv(L) @ (X - mean).T  # (d, N), whitened residuals (d is small)
    logdet = 2.0 * float(np.sum(np.log(np.diag(L))))
    quad = np.einsum("dn,dn->n", Z, Z)
    out: FloatArray = -0.5 * (X.shape[1] * _LOG_2PI + logdet + quad)
    return out


def kmeans_pp(X: FloatArray, k: int, rng: np.random.Generator) -> FloatArray:
    """k-means++ seeding: k distinct rows of ``X`` drawn with probability ~ squared distance.

    Parameters
    ----------
    X : ndarray, shape (N, d)
    k : int
        Number of centres, 1 <= k <= N.
    rng : numpy.random.Generator
        The source of randomness (seeded by the caller).

    Returns
    -------
    ndarray, shape (k, d)
        The centres.
    """
    N = X.shape[0]
    centres = np.empty((k, X.shape[1]))
    centres[0] = X[rng.integers(N)]
    d2 = np.sum((X - centres[0]) ** 2, axis=1)  # (N,)
    for j in range(1, k):
        total = float(d2.sum())
        i = int(rng.integers(N)) if total <= 0.0 else int(rng.choice(N, p=d2 / total))
        centres[j] = X[i]
        np.minimum(d2, np.sum((X - centres[j]) ** 2, axis=1), out=d2)
    return centres


@dataclass(frozen=True, eq=False)
class GaussianMixture:
    """A fitted Gaussian mixture (a frozen value).

    Attributes
    ----------
    weights : ndarray, shape (K,)
        Mixing weights, summing to 1.
    means : ndarray, shape (K, d)
        Component means.
    covariances : ndarray, shape (K, d, d)
        Component covariances (diagonal ones stored as full matrices), regularised.
    log_likelihood : float
        Mean log-likelihood per sample of the training data at the last iteration (nats).
    n_iter : int
        EM iterations run.
    converged : bool
        Whether the mean log-likelihood changed by less than ``tol`` before ``max_iter``.
    """

    weights: FloatArray
    means: FloatArray
    covariances: FloatArray
    log_likelihood: float = float("nan")
    n_iter: int = 0
    converged: bool = False

    @property
    def n_components(self) -> int:
        """Number of components K."""
        return int(self.weights.shape[0])

    @property
    def n_dims(self) -> int:
        """Dimension d of the samples."""
        return int(self.means.shape[1])

    def component_log_prob(self, X: ArrayLike) -> FloatArray:
        """``log w_k + log N(x | mu_k, Sigma_k)`` for every sample and component, shape (N, K)."""
        A = self._samples(X)
        out = np.empty((A.shape[0], self.n_components))
        for k in range(self.n_components):
            out[:, k] = np.log(self.weights[k]) + log_gaussian(
                A, self.means[k], self.covariances[k]
            )
        return out

    def score_samples(self, X: ArrayLike) -> FloatArray:
        """Log density ``log p(x)`` of each sample, shape (N,)."""
        return np.asarray(logsumexp(self.component_log_prob(X), axis=1))

    def predict_proba(self, X: ArrayLike) -> FloatArray:
        """Posterior responsibilities ``p(k | x)``, shape (N, K), rows summing to 1."""
        lp = self.component_log_prob(X)
        return np.asarray(np.exp(lp - logsumexp(lp, axis=1, keepdims=True)))

    def _samples(self, X: ArrayLike) -> FloatArray:
        A = check_samples(X)
        if A.shape[1] != self.n_dims:
            raise DataError(
                f"X: expected {self.n_dims} columns (the mixture's dimension), got {A.shape[1]}"
            )
        return A


def _check_int(name: str, value: int, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < low:
        raise DataError(f"{name}: expected an integer >= {low}, got {value!r}")
    return int(value)


def fit_gmm(
    X: ArrayLike,
    n_components: int,
    *,
    covariance: CovarianceType = "full",
    reg: float = 1e-6,
    max_iter: int = 100,
    tol: float = 1e-6,
    seed: int = 0,
) -> GaussianMixture:
    """Fit a Gaussian mixture by EM from a k-means++ start.

    E-step: responsibilities ``r_nk = w_k N(x_n | k) / sum_j w_j N(x_n | j)``; M-step:
    ``w_k = N_k / N``, ``mu_k = sum_n r_nk x_n / N_k``, ``Sigma_k = sum_n r_nk (x_n - mu_k)
    (x_n - mu_k)^T / N_k + reg I`` with ``N_k = sum_n r_nk``.

    Parameters
    ----------
    X : array_like, shape (N, d)
        Samples, finite, N >= n_components.
    n_components : int
        Number K of Gaussians.
    covariance : {"full", "diag"}
        Full covariances, or diagonal ones (fewer parameters: d per component).
    reg : float
        Added to every covariance's diagonal (units of X squared), > 0.
    max_iter : int
        Most EM iterations.
    tol : float
        Stop when the mean log-likelihood per sample improves by less than this (nats).
    seed : int
        Seed of the k-means++ start.

    Returns
    -------
    GaussianMixture

    Raises
    ------
    DataError
        Bad samples, fewer samples than components, or bad parameters.
    """
    K = _check_int("n_components", n_components, 1)
    A = check_samples(X)
    N = A.shape[0]
    if N < K:
        raise DataError(
            f"X: expected at least n_components = {K} samples, got {N}; give more samples or "
            "fewer components"
        )
    if covariance not in ("full", "diag"):
        raise DataError(f"covariance: expected 'full' or 'diag', got {covariance!r}")
    reg = check_float("reg", reg, positive=True)
    tol = check_float("tol", tol, nonnegative=True)
    max_iter = _check_int("max_iter", max_iter, 1)
    rng = np.random.default_rng(seed)
    centres = kmeans_pp(A, K, rng)
    # Hard assignment to the nearest centre gives the first responsibilities.
    d2 = np.sum((A[:, None, :] - centres[None, :, :]) ** 2, axis=2)  # (N, K)
    R = np.zeros((N, K))
    R[np.arange(N), np.argmin(d2, axis=1)] = 1.0
    gmm = _m_step(A, R, covariance, reg)
    previous = -np.inf
    converged = False
    ll = -np.inf
    it = 0
    for it in range(1, max_iter + 1):  # noqa: B007 - it is reported
        lp = gmm.component_log_prob(A)  # (N, K)
        norm = logsumexp(lp, axis=1, keepdims=True)  # (N, 1)
        ll = float(np.mean(norm))
        R = np.exp(lp - norm)
        gmm = _m_step(A, R, covariance, reg)
        if abs(ll - previous) < tol:
            converged = True
            break
        previous = ll
    return GaussianMixture(gmm.weights, gmm.means, gmm.covariances, ll, it, converged)


def _m_step(
    A: FloatArray, R: FloatArray, covariance: CovarianceType, reg: float
) -> GaussianMixture:
    d = A.shape[1]
    Nk = R.sum(axis=0) + 1e-12  # (K,)
    weights = Nk / Nk.sum()
    means = (R.T @ A) / Nk[:, None]  # (K, d)
    covs = np.empty((R.shape[1], d, d))
    for k in range(R.shape[1]):
        D = A - means[k]
        if covariance == "diag":
            covs[k] = np.diag((R[:, k] @ (D * D)) / Nk[k] + reg)
        else:
            covs[k] = (D.T * R[:, k]) @ D / Nk[k]
            covs[k].flat[:: d + 1] += reg
    return GaussianMixture(weights, means, covs)
