"""Gaussian mixture regression of a movement against its phase (seed 000 slide 42).

Slide 42: "task replication using regression techniques: Gaussian Mixture Regression".

A Gaussian mixture is fitted to the joint samples ``(phi, x)`` of the training movements
(phase ``phi`` in [0, 1], :func:`~handsdvi.stats.datasets.phase_resample`; x the joint angles or
synergy coordinates) and conditioned on the phase (Ghahramani & Jordan 1994; Calinon et al.
2007, eq. 2-4)::

    h_k(phi)  = w_k N(phi | mu_phi,k, s_phi,k) / sum_j w_j N(phi | mu_phi,j, s_phi,j)
    x_hat_k   = mu_x,k + Sigma_x phi,k / s_phi,k (phi - mu_phi,k)
    x_hat     = sum_k h_k(phi) x_hat_k
    Sigma_hat = sum_k h_k(phi) (Sigma_xx,k - Sigma_x phi,k Sigma_phi x,k / s_phi,k
                                + x_hat_k x_hat_k^T) - x_hat x_hat^T

The regression replays the task: ``x_hat(phi)`` is the reproduced movement, ``Sigma_hat`` its
spread across the demonstrations.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handsdvi.errors import DataError
from handsdvi.stats.datasets import ReachSet, phase_resample
from handsdvi.stats.gmm import GaussianMixture, check_samples, fit_gmm

__all__ = ["GMR", "ReplicationResult", "fit_gmr", "replicate_loso"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class GMR:
    """A Gaussian mixture over (phase, x) that regresses x on the phase (a frozen value).

    Attributes
    ----------
    gmm : GaussianMixture
        Over ``d + 1`` dimensions, the phase first.
    """

    gmm: GaussianMixture

    @property
    def n_dims(self) -> int:
        """Dimension d of the regressed x."""
        return self.gmm.n_dims - 1

    def predict(self, phase: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Conditional mean and covariance of x at each phase.

        Parameters
        ----------
        phase : array_like, shape (T,)
            Phases (usually in [0, 1]).

        Returns
        -------
        mean : ndarray, shape (T, d)
        cov : ndarray, shape (T, d, d)
        """
        p = np.asarray(phase, dtype=np.float64).ravel()
        if not np.isfinite(p).all():
            raise DataError("phase: expected finite values")
        g = self.gmm
        mu_p = g.means[:, 0]  # (K,)
        s_p = g.covariances[:, 0, 0]  # (K,)
        logh = (
            np.log(g.weights)[None, :]
            - 0.5 * np.log(2.0 * np.pi * s_p)[None, :]
            - 0.5 * (p[:, None] - mu_p[None, :]) ** 2 / s_p[None, :]
        )  # (T, K)
        logh -= logh.max(axis=1, keepdims=True)
        h = np.exp(logh)
        h /= h.sum(axis=1, keepdims=True)
        gain = g.covariances[:, 1:, 0] / s_p[:, None]  # (K, d)
        xk = g.means[None, :, 1:] + gain[None, :, :] * (p[:, None] - mu_p[None, :])[:, :, None]
        mean = np.einsum("tk,tkd->td", h, xk)  # (T, d)
        cond = g.covariances[:, 1:, 1:] - np.einsum("kd,ke->kde", gain, g.covariances[:, 0, 1:])
        cov = np.einsum("tk,kde->tde", h, cond)
        cov += np.einsum("tk,tkd,tke->tde", h, xk, xk) - np.einsum("td,te->tde", mean, mean)
        return mean, cov


def fit_gmr(
    trajectories: Sequence[ArrayLike],
    n_components: int,
    *,
    reg: float = 1e-4,
    max_iter: int = 100,
    seed: int = 0,
) -> GMR:
    """Fit GMR to phase-normalised trajectories.

    Parameters
    ----------
    trajectories : sequence of array_like, each shape (P_i, d)
        Demonstrations sampled at equally spaced phases 0 .. 1 (P_i >= 2).
    n_components : int
        Gaussians K of the joint mixture.
    reg : float
        Covariance regularisation (units of x squared; the phase is in [0, 1]).
    max_iter : int
        EM iterations.
    seed : int
        Seed of the k-means++ start.

    Returns
    -------
    GMR

    Raises
    ------
    DataError
        No trajectories, different widths, or fewer samples than components.
    """
    trs = [check_samples(t, f"trajectories[{i}]", min_rows=2) for i, t in enumerate(trajectories)]
    if not trs:
        raise DataError("trajectories: expected at least one demonstration, got none")
    widths = {t.shape[1] for t in trs}
    if len(widths) != 1:
        raise DataError(f"trajectories: expected one width, got widths {sorted(widths)}")
    data = np.concatenate(
        [np.column_stack([np.linspace(0.0, 1.0, t.shape[0]), t]) for t in trs]
    )  # (sum P_i, d + 1)
    return GMR(fit_gmm(data, n_components, reg=reg, max_iter=max_iter, seed=seed))


@dataclass(frozen=True, eq=False)
class ReplicationResult:
    """Leave-one-subject-out replication of each object's reach by GMR.

    Attributes
    ----------
    objects : tuple of str
    rmse : float
        RMSE (rad) of the GMR reproduction against every held-out trial, all joints and phases.
    rmse_baseline : float
        The same for the mean phase-normalised trajectory of the training trials.
    rmse_per_object, rmse_baseline_per_object : ndarray, shape (K,)
    example : tuple of ndarray
        Phases (P,), one held-out trial (P, n), its GMR reproduction (P, n) and the baseline
        (P, n), for plots.
    """

    objects: tuple[str, ...]
    rmse: float
    rmse_baseline: float
    rmse_per_object: FloatArray
    rmse_baseline_per_object: FloatArray
    example: tuple[FloatArray, FloatArray, FloatArray, FloatArray]


def replicate_loso(
    reaches: ReachSet,
    *,
    n_components: int = 10,
    n_points: int = 50,
    reg: float = 1e-4,
    max_iter: int = 100,
    seed: int = 0,
    progress: Callable[[int, int], None] | None = None,
) -> ReplicationResult:
    """For every object and subject: GMR on the other subjects' trials, tested on this one's.

    Parameters
    ----------
    reaches : ReachSet
        At least 2 subjects.
    n_components : int
        Gaussians of each GMR.
    n_points : int
        Phase grid.
    reg, max_iter, seed
        See :func:`fit_gmr`.
    progress : callable(done, total), optional
        Called after each (object, subject) fold.

    Returns
    -------
    ReplicationResult

    Raises
    ------
    DataError
        Fewer than 2 subjects, or an object without training trials in a fold.
    """
    subjects = reaches.subjects
    if len(subjects) < 2:
        raise DataError(
            f"leave-one-subject-out needs at least 2 subjects, got {len(subjects)}; give a data "
            "set of several subjects"
        )
    phase = np.linspace(0.0, 1.0, n_points)
    res = [(tr.subject, tr.obj, phase_resample(tr.t, tr.X, n_points)) for tr in reaches.trials]
    K = len(reaches.objects)
    sq = np.zeros(K)
    sq_b = np.zeros(K)
    cnt = np.zeros(K)
    total = K * len(subjects)
    done = 0
    n = len(reaches.names)
    example = (phase, np.empty((0, n)), np.empty((0, n)), np.empty((0, n)))
    for k in range(1, K + 1):
        for s in subjects:
            train = [X for (si, o, X) in res if o == k and si != s]
            test = [X for (si, o, X) in res if o == k and si == s]
            if test:
                if not train:
                    raise DataError(
                        f"object {k} ({reaches.objects[k - 1]}): no trials of other subjects "
                        f"than {s} to learn from; expected at least one"
                    )
                model = fit_gmr(train, n_components, reg=reg, max_iter=max_iter, seed=seed)
                mean, _ = model.predict(phase)
                base = np.mean(train, axis=0)
                for X in test:
                    sq[k - 1] += np.sum((mean - X) ** 2)
                    sq_b[k - 1] += np.sum((base - X) ** 2)
                    cnt[k - 1] += X.size
                example = (phase, test[0], mean, base)
            done += 1
            if progress is not None:
                progress(done, total)
    with np.errstate(invalid="ignore", divide="ignore"):
        per = np.sqrt(sq / cnt)
        per_b = np.sqrt(sq_b / cnt)
    return ReplicationResult(
        reaches.objects,
        float(np.sqrt(sq.sum() / cnt.sum())),
        float(np.sqrt(sq_b.sum() / cnt.sum())),
        per,
        per_b,
        example,
    )
