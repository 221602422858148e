"""Hidden Markov models with Gaussian emissions (seed 000 slide 42, "HMM").

A movement is a sequence ``x_1 .. x_T`` (d-dimensional, e.g. synergy coordinates of the hand
along a reach) emitted by a hidden state sequence ``z_1 .. z_T`` of a Markov chain with S
states: ``p(z_1 = i) = pi_i``, ``p(z_t = j | z_{t-1} = i) = A_ij``, ``x_t | z_t = i ~ N(mu_i,
Sigma_i)`` (Rabiner 1989). The likelihood is evaluated by the forward recursion with
per-step scaling (Rabiner 1989, eq. 91-93), ``log p(x_1..T) = sum_t log c_t``, and the model is
fitted to several sequences by Baum-Welch (EM): the scaled forward-backward pass gives the state
posteriors ``gamma_t(i)`` and the expected transitions ``xi_t(i, j)``, from which ``pi``, ``A``,
``mu`` and ``Sigma`` are re-estimated (Rabiner 1989, eq. 40a-c, 53, 109-110).

``topology="left-right"`` (Bakis) allows only ``i -> i`` and ``i -> i + 1`` and starts in state
0: the structure of a reach, which goes through its phases in order. Transitions that start at
zero stay zero under Baum-Welch, so the topology is kept. Emission covariances are diagonal or
full, with ``reg`` added to the diagonal.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handsdvi._checks import check_float
from handsdvi.errors import DataError
from handsdvi.stats.gmm import check_samples, fit_gmm, log_gaussian

__all__ = ["GaussianHMM", "fit_hmm"]

FloatArray = NDArray[np.float64]
Topology = Literal["left-right", "ergodic"]


@dataclass(frozen=True, eq=False)
class GaussianHMM:
    """A hidden Markov model with Gaussian emissions (a frozen value).

    Attributes
    ----------
    startprob : ndarray, shape (S,)
        Initial state distribution ``pi``.
    transmat : ndarray, shape (S, S)
        Transition matrix ``A`` (rows sum to 1).
    means : ndarray, shape (S, d)
        Emission means.
    covariances : ndarray, shape (S, d, d)
        Emission covariances (regularised).
    log_likelihood : float
        Total log-likelihood of the training sequences at the last iteration (nats).
    n_iter : int
        Baum-Welch iterations run.
    """

    startprob: FloatArray
    transmat: FloatArray
    means: FloatArray
    covariances: FloatArray
    log_likelihood: float = float("nan")
    n_iter: int = 0

    @property
    def n_states(self) -> int:
        """Number of hidden states S."""
        return int(self.startprob.shape[0])

    @property
    def n_dims(self) -> int:
        """Dimension d of the emissions."""
        return int(self.means.shape[1])

    def emission_log_prob(self, seq: FloatArray) -> FloatArray:
        """``log N(x_t | mu_i, Sigma_i)``, shape (T, S)."""
        out = np.empty((seq.shape[0], self.n_states))
        for i in range(self.n_states):
            out[:, i] = log_gaussian(seq, self.means[i], self.covariances[i])
        return out

    def score(self, seq: ArrayLike) -> float:
        """Log-likelihood ``log p(x_1..T)`` of one sequence (scaled forward recursion).

        Parameters
        ----------
        seq : array_like, shape (T, d)

        Returns
        -------
        float
            In nats; ``-inf`` when the sequence is impossible under the model (every path
            has zero probability). A left-right chain may end in any state, so a short
            sequence is possible.
        """
        A = check_samples(seq, "seq")
        if A.shape[1] != self.n_dims:
            raise DataError(f"seq: expected {self.n_dims} columns, got {A.shape[1]}")
        _, _, loglik = _forward(self, self.emission_log_prob(A))
        return loglik


def _forward(model: GaussianHMM, logB: FloatArray) -> tuple[FloatArray, FloatArray, float]:
    """Scaled forward pass: alpha_hat (T, S), scales c (T,) and log p (emissions max-rescaled)."""
    T, S = logB.shape
    m = logB.max(axis=1)  # (T,)
    B = np.exp(logB - m[:, None])  # (T, S), each row's max is 1
    alpha = np.empty((T, S))
    c = np.empty(T)
    a = model.startprob * B[0]
    for t in range(T):
        if t:
            a = (alpha[t - 1] @ model.transmat) * B[t]
        s = float(a.sum())
        if s <= 0.0 or not np.isfinite(s):
            alpha[t:] = 0.0
            c[t:] = 0.0
            return alpha, c, -np.inf
        alpha[t] = a / s
        c[t] = s
    return alpha, c, float(np.sum(np.log(c)) + np.sum(m))


def _expectations(
    model: GaussianHMM, seq: FloatArray
) -> tuple[FloatArray, FloatArray, float] | None:
    """E-step for one sequence: gamma (T, S), summed xi (S, S), log p; None if impossible."""
    logB = model.emission_log_prob(seq)
    alpha, c, loglik = _forward(model, logB)
    if not np.isfinite(loglik):
        return None
    T, S = logB.shape
    B = np.exp(logB - logB.max(axis=1, keepdims=True))
    beta = np.empty((T, S))
    beta[-1] = 1.0
    for t in range(T - 2, -1, -1):
        beta[t] = model.transmat @ (B[t + 1] * beta[t + 1]) / c[t + 1]
    gamma = alpha * beta  # (T, S), rows sum to 1
    gamma /= gamma.sum(axis=1, keepdims=True)
    xi = np.zeros((S, S))
    for t in range(1, T):
        xi += np.outer(alpha[t - 1], B[t] * beta[t]) / c[t]
    xi *= model.transmat
    return gamma, xi, loglik


def _check_int(name: str, value: int, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < low:
        raise DataError(f"{name}: expected an integer >= {low}, got {value!r}")
    return int(value)


def fit_hmm(
    sequences: Sequence[ArrayLike],
    n_states: int,
    *,
    topology: Topology = "left-right",
    covariance: Literal["full", "diag"] = "diag",
    reg: float = 1e-3,
    max_iter: int = 30,
    tol: float = 1e-4,
    seed: int = 0,
) -> GaussianHMM:
    """Fit a Gaussian HMM to several sequences by Baum-Welch (Rabiner 1989, eq. 109-110).

    Initial guess: for ``"left-right"`` each sequence is cut into S equal parts, part i
    giving state i's mean and covariance, and each state is left after its expected duration;
    for ``"ergodic"`` the emissions come from a Gaussian mixture of S components (k-means++
    start, ``seed``) and the transitions are uniform.

    Parameters
    ----------
    sequences : sequence of array_like, each shape (T_i, d)
        The training sequences (same d), each with T_i >= 1 samples.
    n_states : int
        Number S of hidden states.
    topology : {"left-right", "ergodic"}
        Bakis chain (``i -> i, i + 1``, start in 0) or fully connected.
    covariance : {"diag", "full"}
        Emission covariance structure.
    reg : float
        Added to each emission covariance's diagonal (units of x squared), > 0.
    max_iter : int
        Most Baum-Welch iterations.
    tol : float
        Stop when the total log-likelihood improves by less than ``tol`` times the number of
        samples (nats).
    seed : int
        Seed of the ergodic start.

    Returns
    -------
    GaussianHMM

    Raises
    ------
    DataError
        No sequences, sequences of different dimensions, non-finite values, fewer samples in
        all than states, or bad parameters.
    """
    S = _check_int("n_states", n_states, 1)
    max_iter = _check_int("max_iter", max_iter, 1)
    reg = check_float("reg", reg, positive=True)
    tol = check_float("tol", tol, nonnegative=True)
    if topology not in ("left-right", "ergodic"):
        raise DataError(f"topology: expected 'left-right' or 'ergodic', got {topology!r}")
    if covariance not in ("full", "diag"):
        raise DataError(f"covariance: expected 'full' or 'diag', got {covariance!r}")
    seqs = [check_samples(s, f"sequences[{i}]") for i, s in enumerate(sequences)]
    if not seqs:
        raise DataError("sequences: expected at least one (T, d) sequence, got none")
    d = seqs[0].shape[1]
    for i, s in enumerate(seqs):
        if s.shape[1] != d:
            raise DataError(
                f"sequences[{i}]: expected {d} columns like sequences[0], got {s.shape[1]}"
            )
    total = sum(s.shape[0] for s in seqs)
    if total < S:
        raise DataError(
            f"sequences: expected at least n_states = {S} samples in all, got {total}; give "
            "more data or fewer states"
        )
    model = _initial(seqs, S, topology, covariance, reg, seed)
    previous = -np.inf
    loglik = -np.inf
    it = 0
    for it in range(1, max_iter + 1):
        start = np.zeros(S)
        trans = np.zeros((S, S))
        w_sum = np.zeros(S)
        x_sum = np.zeros((S, d))
        loglik = 0.0
        stats = []
        for s in seqs:
            e = _expectations(model, s)
            if e is None:  # impossible under the current model: left out of this update
                continue
            gamma, xi, ll = e
            loglik += ll
            start += gamma[0]
            trans += xi
            w_sum += gamma.sum(axis=0)
            x_sum += gamma.T @ s
            stats.append((s, gamma))
        if not stats:
            break
        means = x_sum / (w_sum[:, None] + 1e-300)
        covs = np.empty((S, d, d))
        for i in range(S):
            acc = np.zeros((d, d)) if covariance == "full" else np.zeros(d)
            for s, gamma in stats:
                D = s - means[i]
                if covariance == "full":
                    acc += (D.T * gamma[:, i]) @ D
                else:
                    acc += gamma[:, i] @ (D * D)
            acc = acc / max(w_sum[i], 1e-300)
            covs[i] = acc if covariance == "full" else np.diag(acc)
            covs[i].flat[:: d + 1] += reg
        # A state no sequence visits keeps its old emission.
        empty = w_sum < 1e-8
        means[empty] = model.means[empty]
        covs[empty] = model.covariances[empty]
        rows = trans.sum(axis=1, keepdims=True)
        transmat = np.where(rows > 0, trans / np.where(rows > 0, rows, 1.0), model.transmat)
        model = GaussianHMM(start / start.sum(), transmat, means, covs, loglik, it)
        if loglik - previous < tol * total:
            break
        previous = loglik
    return GaussianHMM(model.startprob, model.transmat, model.means, model.covariances, loglik, it)


def _initial(
    seqs: list[FloatArray],
    S: int,
    topology: Topology,
    covariance: Literal["full", "diag"],
    reg: float,
    seed: int,
) -> GaussianHMM:
    d = seqs[0].shape[1]
    if topology == "ergodic":
        gmm = fit_gmm(
            np.concatenate(seqs), S, covariance=covariance, reg=reg, max_iter=20, seed=seed
        )
        order = np.argsort(gmm.means[:, 0])
        return GaussianHMM(
            np.full(S, 1.0 / S), np.full((S, S), 1.0 / S), gmm.means[order], gmm.covariances[order]
        )
    parts: list[list[FloatArray]] = [[] for _ in range(S)]
    for s in seqs:
        for i, chunk in enumerate(np.array_split(s, S)):
            if chunk.shape[0]:
                parts[i].append(chunk)
    pooled = np.concatenate(seqs)
    means = np.empty((S, d))
    covs = np.empty((S, d, d))
    for i in range(S):
        X = np.concatenate(parts[i]) if parts[i] else pooled
        means[i] = X.mean(axis=0)
        D = X - means[i]
        C = D.T @ D / max(X.shape[0], 1)
        covs[i] = C if covariance == "full" else np.diag(np.diag(C))
        covs[i].flat[:: d + 1] += reg
    stay = 1.0 - S / max(float(np.mean([s.shape[0] for s in seqs])), S + 1.0)
    transmat = np.zeros((S, S))
    for i in range(S - 1):
        transmat[i, i] = stay
        transmat[i, i + 1] = 1.0 - stay
    transmat[-1, -1] = 1.0
    startprob = np.zeros(S)
    startprob[0] = 1.0
    return GaussianHMM(startprob, transmat, means, covs)
