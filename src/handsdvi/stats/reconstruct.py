"""Whole-hand posture from a few noisy joint sensors with a synergy prior (seed 000 slide 42).

Slide 42: "hand posture reconstruction with inaccurate data using a-priori information and its
application to a low cost glove (sensory synergies)".

The prior is a k-synergy Gaussian over the n joints, probabilistic PCA with a diagonal residual
(Tipping & Bishop 1999, with a per-joint residual as in factor analysis)::

    x = mu + W s + e,   s ~ N(0, I_k),   e ~ N(0, diag(psi))   =>   x ~ N(mu, C),
    C = W W^T + diag(psi),   W = U_k Lambda_k^(1/2),   psi = diag(Sigma - W W^T)

with ``U_k, Lambda_k`` the first k principal directions and variances of the training
postures (``Sigma`` their covariance): the synergies carry the covariance, the residual keeps
each joint's own variance. A glove measures m joints ``y = H x + v``, ``v ~ N(0, R)``, ``H`` the
selection of the sensed joints, ``R = diag(noise_var)``. The minimum mean-square error estimate
is the Gaussian conditional mean (e.g. Kay 1993, Thm. 10.2)::

    x_hat = mu + K (y - H mu),   K = C H^T (H C H^T + R)^-1   (n x m),
    P = C - K H C                (posterior covariance)

:class:`PostureEstimator` precomputes ``K`` and ``b = mu - K H mu`` for one sensor set so that
an estimate is one matrix-vector product and one addition (``x_hat = K y + b``, allocation-free
with ``out=``): the online form for the teleoperation loop.

Baselines: mean fill (sensed joints as measured, the others at the training mean) and per-joint
linear regression of every joint on the sensed ones (ordinary least squares with intercept).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handsdvi._checks import check_float
from handsdvi.errors import DataError
from handsdvi.stats.datasets import PostureSet, check_joint_names
from handsdvi.stats.gmm import check_samples

__all__ = [
    "PostureEstimator",
    "ReconstructionResult",
    "SynergyPrior",
    "evaluate_reconstruction",
    "fit_regression",
    "fit_synergy_prior",
    "mean_fill",
    "select_sensors",
]

FloatArray = NDArray[np.float64]
Progress = Callable[[int, int], None]


@dataclass(frozen=True, eq=False)
class SynergyPrior:
    """A k-synergy Gaussian prior over hand postures (a frozen value).

    Attributes
    ----------
    mean : ndarray, shape (n,)
        Mean posture mu (rad).
    W : ndarray, shape (n, k)
        Scaled synergies ``U_k Lambda_k^(1/2)`` (rad per unit synergy coordinate).
    psi : ndarray, shape (n,)
        Residual variance of each joint (rad^2), > 0.
    names : tuple of str
        The n joint names.
    """

    mean: FloatArray
    W: FloatArray
    psi: FloatArray
    names: tuple[str, ...]

    @property
    def n_synergies(self) -> int:
        """Number k of synergies."""
        return int(self.W.shape[1])

    @property
    def covariance(self) -> FloatArray:
        """``C = W W^T + diag(psi)``, shape (n, n) (rad^2)."""
        C = self.W @ self.W.T
        C.flat[:: C.shape[0] + 1] += self.psi
        return C


def fit_synergy_prior(
    X: ArrayLike,
    n_synergies: int,
    names: Sequence[str] | None = None,
    min_var: float = 1e-8,
) -> SynergyPrior:
    """Fit the probabilistic-PCA prior with a diagonal residual to postures.

    Parameters
    ----------
    X : array_like, shape (N, n)
        Training postures (rad), N > n_synergies.
    n_synergies : int
        Number k of synergies, 1 .. n.
    names : sequence of str, optional
        Joint names; default ``x0 ..``.
    min_var : float
        Floor of each residual variance (rad^2), > 0, so that C is positive definite.

    Returns
    -------
    SynergyPrior

    Raises
    ------
    DataError
        Bad postures, too few of them, or k out of range.
    """
    A = check_samples(X, "X", min_rows=2)
    N, n = A.shape
    if isinstance(n_synergies, bool) or not isinstance(n_synergies, int | np.integer):
        raise DataError(f"n_synergies: expected an integer, got {n_synergies!r}")
    k = int(n_synergies)
    if not 1 <= k <= min(n, N - 1):
        raise DataError(
            f"n_synergies: expected 1..{min(n, N - 1)} for {N} postures of {n} joints, got {k}"
        )
    floor = check_float("min_var", min_var, positive=True)
    nm = tuple(f"x{i}" for i in range(n)) if names is None else tuple(names)
    if len(nm) != n:
        raise DataError(f"names: expected {n} joint names, got {len(nm)}")
    mean = A.mean(axis=0)
    Sigma = np.cov(A, rowvar=False).reshape(n, n)
    lam, U = np.linalg.eigh(Sigma)
    order = np.argsort(lam)[::-1][:k]
    W = U[:, order] * np.sqrt(np.maximum(lam[order], 0.0))
    psi = np.maximum(np.diag(Sigma) - np.sum(W * W, axis=1), floor)
    return SynergyPrior(mean, W, psi, nm)


def _noise_vector(noise_var: float | ArrayLike, m: int) -> FloatArray:
    r = np.asarray(noise_var, dtype=np.float64)
    if r.ndim == 0:
        r = np.full(m, check_float("noise_var", float(r), nonnegative=True))
    if r.shape != (m,) or not np.isfinite(r).all() or np.any(r < 0):
        raise DataError(
            f"noise_var: expected a variance >= 0 (rad^2) or {m} of them (one per sensor), got "
            f"{np.asarray(noise_var).tolist()}"
        )
    return r


@dataclass(frozen=True, eq=False)
class PostureEstimator:
    """The MMSE posture estimate for a fixed set of sensed joints (online form).

    Parameters
    ----------
    prior : SynergyPrior
        The synergy prior ``N(mu, C)``.
    sensors : sequence of str or int
        The sensed joints (names of ``prior.names``, case-insensitive, or 0-based indices).
    noise_var : float or array_like, shape (m,)
        Sensor noise variance (rad^2), one for all or one per sensor; 0 for exact sensors.

    Attributes
    ----------
    sensor_index : tuple of int
        0-based joint index of each sensor.
    K : ndarray, shape (n, m)
        Gain ``C H^T (H C H^T + R)^-1``.
    b : ndarray, shape (n,)
        Offset ``mu - K H mu``.
    posterior_cov : ndarray, shape (n, n)
        ``C - K H C`` (rad^2): the uncertainty left.

    Raises
    ------
    DataError
        Unknown or repeated sensors, or bad noise variances.
    """

    prior: SynergyPrior
    sensors: Sequence[str | int]
    noise_var: float | ArrayLike = 0.0
    sensor_index: tuple[int, ...] = field(init=False)
    K: FloatArray = field(init=False, repr=False)
    b: FloatArray = field(init=False, repr=False)
    posterior_cov: FloatArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        names = self.prior.names
        n = len(names)
        if all(isinstance(s, int | np.integer) and not isinstance(s, bool) for s in self.sensors):
            idx = tuple(int(s) for s in self.sensors)
            if not idx or any(not 0 <= i < n for i in idx) or len(set(idx)) != len(idx):
                raise DataError(
                    f"sensors: expected distinct joint indices in 0..{n - 1}, got {list(idx)}"
                )
        else:
            idx = check_joint_names([str(s) for s in self.sensors], names)
        R = _noise_vector(self.noise_var, len(idx))
        C = self.prior.covariance  # (n, n)
        s = np.array(idx)
        Css = C[np.ix_(s, s)] + np.diag(R)  # (m, m)
        K = np.linalg.solve(Css, C[s, :]).T  # (n, m): C H^T Css^-1, Css symmetric
        K = np.ascontiguousarray(K)
        b = self.prior.mean - K @ self.prior.mean[s]
        P = C - K @ C[s, :]
        for a in (K, b, P):
            a.setflags(write=False)
        object.__setattr__(self, "sensor_index", idx)
        object.__setattr__(self, "K", K)
        object.__setattr__(self, "b", b)
        object.__setattr__(self, "posterior_cov", P)
        object.__setattr__(self, "sensors", tuple(self.sensors))

    def estimate(self, y: FloatArray, out: FloatArray | None = None) -> FloatArray:
        """The posture from one frame of sensor readings: ``x_hat = K y + b``.

        No checks (validate at the boundary): with ``out`` given, allocation-free.

        Parameters
        ----------
        y : ndarray, shape (m,)
            Sensor readings (rad), in the order of ``sensors``, float64.
        out : ndarray, shape (n,), optional
            Where to write the estimate (float64, C-contiguous).

        Returns
        -------
        ndarray, shape (n,)
            The estimated posture (rad): ``out`` when given.
        """
        if out is None:
            out = np.empty(self.b.shape[0])
        np.dot(self.K, y, out=out)
        np.add(out, self.b, out=out)
        return out

    def estimate_batch(self, Y: ArrayLike) -> FloatArray:
        """Postures from many frames, shape (N, n), from readings of shape (N, m) (rad)."""
        A = check_samples(Y, "Y")
        if A.shape[1] != len(self.sensor_index):
            raise DataError(
                f"Y: expected {len(self.sensor_index)} columns (one per sensor), got {A.shape[1]}"
            )
        return A @ self.K.T + self.b


def select_sensors(prior: SynergyPrior, m: int, noise_var: float = 1e-6) -> tuple[str, ...]:
    """Greedy sensor placement: add, one at a time, the joint that most lowers ``trace(P)``.

    ``trace(P)`` is the expected squared error of the MMSE estimate under the prior (rad^2), so
    the choice uses the training prior only, never held-out data.

    Parameters
    ----------
    prior : SynergyPrior
    m : int
        Number of sensors, 1 .. n.
    noise_var : float
        Sensor noise variance assumed (rad^2), > 0 keeps the conditioning well posed.

    Returns
    -------
    tuple of str
        The chosen joint names, in the order chosen.

    Raises
    ------
    DataError
        ``m`` out of range.
    """
    n = len(prior.names)
    if isinstance(m, bool) or not isinstance(m, int | np.integer) or not 1 <= m <= n:
        raise DataError(f"m: expected 1..{n} sensors, got {m!r}")
    chosen: list[int] = []
    for _ in range(int(m)):
        best = min(
            (j for j in range(n) if j not in chosen),
            key=lambda j: float(
                np.trace(PostureEstimator(prior, [*chosen, j], noise_var).posterior_cov)
            ),
        )
        chosen.append(best)
    return tuple(prior.names[j] for j in chosen)


def mean_fill(mean: ArrayLike, sensors: Sequence[int], Y: ArrayLike) -> FloatArray:
    """Baseline: the sensed joints as measured, every other joint at the training mean.

    Parameters
    ----------
    mean : array_like, shape (n,)
    sensors : sequence of int
        0-based joint index of each column of Y.
    Y : array_like, shape (N, m)

    Returns
    -------
    ndarray, shape (N, n)
    """
    Ya = np.asarray(Y, dtype=np.float64)
    out = np.tile(np.asarray(mean, dtype=np.float64), (Ya.shape[0], 1))
    out[:, list(sensors)] = Ya
    return out


def fit_regression(X: ArrayLike, sensors: Sequence[int]) -> tuple[FloatArray, FloatArray]:
    """Baseline: per-joint least squares of every joint on the sensed ones, with intercept.

    Parameters
    ----------
    X : array_like, shape (N, n)
        Training postures.
    sensors : sequence of int
        0-based joint indices (m of them).

    Returns
    -------
    B : ndarray, shape (m, n)
    c : ndarray, shape (n,)
        The prediction is ``Y @ B + c``.
    """
    A = check_samples(X, "X", min_rows=len(sensors) + 1)
    Ys = A[:, list(sensors)]
    D = np.column_stack([Ys, np.ones(A.shape[0])])  # (N, m + 1)
    coef, *_ = np.linalg.lstsq(D, A, rcond=None)  # (m + 1, n)
    B: FloatArray = np.asarray(coef[:-1], dtype=np.float64)
    c: FloatArray = np.asarray(coef[-1], dtype=np.float64)
    return B, c


@dataclass(frozen=True, eq=False)
class ReconstructionResult:
    """Leave-one-subject-out posture reconstruction from a few sensors.

    RMSEs in rad, over every joint of every held-out posture (sensed joints included: the
    synergy estimate also corrects noisy sensors), and per joint.

    Attributes
    ----------
    names : tuple of str
        The n joints.
    sensors : tuple of str
        The sensed joints.
    n_synergies : int
    noise_std : float
        Standard deviation of the noise added to the held-out sensor readings (rad).
    rmse_synergy, rmse_mean_fill, rmse_regression : float
        Overall RMSE of the synergy-prior estimate and of the two baselines.
    rmse_per_joint, rmse_per_joint_mean_fill, rmse_per_joint_regression : ndarray, shape (n,)
    fold_rmse_synergy, fold_rmse_mean_fill : ndarray, shape (n_folds,)
        Per held-out subject.
    subjects : tuple of int
        Held-out subject of each fold.
    example : tuple of ndarray
        The last fold's true postures, synergy estimates and mean-fill estimates, each (N, n),
        for plots.
    """

    names: tuple[str, ...]
    sensors: tuple[str, ...]
    n_synergies: int
    noise_std: float
    rmse_synergy: float
    rmse_mean_fill: float
    rmse_regression: float
    rmse_per_joint: FloatArray
    rmse_per_joint_mean_fill: FloatArray
    rmse_per_joint_regression: FloatArray
    fold_rmse_synergy: FloatArray
    fold_rmse_mean_fill: FloatArray
    subjects: tuple[int, ...]
    example: tuple[FloatArray, FloatArray, FloatArray] = field(repr=False)

    @property
    def reduction(self) -> float:
        """``1 - rmse_synergy / rmse_mean_fill``: the fraction of the mean-fill error removed."""
        return 1.0 - self.rmse_synergy / self.rmse_mean_fill


def evaluate_reconstruction(
    postures: PostureSet,
    sensors: Sequence[str] | str,
    *,
    n_synergies: int = 5,
    noise_std: float = 0.0,
    seed: int = 0,
    max_samples: int | None = None,
    progress: Progress | None = None,
) -> ReconstructionResult:
    """Leave-one-subject-out: fit on the others, estimate every posture of the held-out subject.

    Parameters
    ----------
    postures : PostureSet
        At least 2 subjects.
    sensors : str or sequence of str
        The sensed joints (names, or one comma-separated string).
    n_synergies : int
        Synergies of the prior.
    noise_std : float
        Gaussian noise (rad, standard deviation) added to the held-out readings; the estimator
        is told its variance.
    seed : int
        Seed of the noise.
    max_samples : int, optional
        Use at most this many postures per subject (evenly spaced), for quick runs.
    progress : callable(done, total), optional
        Called after each fold.

    Returns
    -------
    ReconstructionResult

    Raises
    ------
    DataError
        Unknown sensors, fewer than 2 subjects, or bad parameters.
    """
    idx = check_joint_names(sensors, postures.names)
    noise = check_float("noise_std", noise_std, nonnegative=True)
    if len(postures.X) < 2:
        raise DataError(
            f"leave-one-subject-out needs at least 2 subjects, got {len(postures.X)}; give a "
            "data set of several subjects"
        )
    Xs = list(postures.X)
    if max_samples is not None:
        if max_samples < 2:
            raise DataError(f"max_samples: expected >= 2, got {max_samples}")
        Xs = [
            X[np.linspace(0, X.shape[0] - 1, min(max_samples, X.shape[0])).astype(int)] for X in Xs
        ]
    rng = np.random.default_rng(seed)
    n = len(postures.names)
    sq = {key: np.zeros(n) for key in ("syn", "mean", "reg")}
    count = 0
    fold_syn, fold_mean = [], []
    example: tuple[FloatArray, FloatArray, FloatArray] = (np.empty((0, n)),) * 3
    for f in range(len(Xs)):
        train = np.concatenate([X for g, X in enumerate(Xs) if g != f])
        test = Xs[f]
        prior = fit_synergy_prior(train, n_synergies, postures.names)
        est = PostureEstimator(prior, idx, noise**2)
        Y = test[:, list(idx)] + (rng.normal(0.0, noise, (test.shape[0], len(idx))) if noise else 0)
        X_syn = est.estimate_batch(Y)
        X_mean = mean_fill(prior.mean, idx, Y)
        B, c = fit_regression(train, idx)
        X_reg = Y @ B + c
        for key, Xh in (("syn", X_syn), ("mean", X_mean), ("reg", X_reg)):
            sq[key] += np.sum((Xh - test) ** 2, axis=0)
        count += test.shape[0]
        fold_syn.append(float(np.sqrt(np.mean((X_syn - test) ** 2))))
        fold_mean.append(float(np.sqrt(np.mean((X_mean - test) ** 2))))
        example = (test, X_syn, X_mean)
        if progress is not None:
            progress(f + 1, len(Xs))
    per = {key: np.sqrt(v / count) for key, v in sq.items()}
    overall = {key: float(np.sqrt(np.sum(v) / (count * n))) for key, v in sq.items()}
    return ReconstructionResult(
        names=postures.names,
        sensors=tuple(postures.names[i] for i in idx),
        n_synergies=int(n_synergies),
        noise_std=noise,
        rmse_synergy=overall["syn"],
        rmse_mean_fill=overall["mean"],
        rmse_regression=overall["reg"],
        rmse_per_joint=per["syn"],
        rmse_per_joint_mean_fill=per["mean"],
        rmse_per_joint_regression=per["reg"],
        fold_rmse_synergy=np.array(fold_syn),
        fold_rmse_mean_fill=np.array(fold_mean),
        subjects=postures.subjects,
        example=example,
    )
