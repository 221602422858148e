from __future__ import annotations

import itertools

import numpy as np
import pytest
from scipy.stats import multivariate_normal

from handsdvi.errors import DataError
from handsdvi.stats import GaussianHMM, fit_gmm, fit_hmm, fit_sequence_classifier, log_gaussian
from handsdvi.stats.gmm import kmeans_pp


def test_log_gaussian_matches_scipy() -> None:
    rng = np.random.default_rng(0)
    A = rng.normal(size=(4, 4))
    cov = A @ A.T + 0.5 * np.eye(4)
    mean = rng.normal(size=4)
    X = rng.normal(size=(50, 4))
    ref = multivariate_normal(mean, cov).logpdf(X)
    np.testing.assert_allclose(log_gaussian(X, mean, cov), ref, rtol=1e-10)


def test_kmeans_pp_picks_distinct_rows_of_the_data() -> None:
    rng = np.random.default_rng(1)
    X = np.concatenate([rng.normal(c, 0.01, size=(30, 2)) for c in (-5.0, 0.0, 5.0)])
    C = kmeans_pp(X, 3, np.random.default_rng(0))
    assert all(any(np.array_equal(c, x) for x in X) for c in C)
    # the squared-distance weighting lands one centre in each well-separated cluster
    assert sorted(np.round(C[:, 0] / 5.0).astype(int).tolist()) == [-1, 0, 1]


def test_gmm_recovers_a_known_mixture() -> None:
    rng = np.random.default_rng(2)
    means = np.array([[0.0, 0.0], [6.0, 1.0], [-2.0, 7.0]])
    covs = [np.diag([1.0, 0.3]), np.array([[0.5, 0.3], [0.3, 0.8]]), np.eye(2) * 0.2]
    w = np.array([0.5, 0.3, 0.2])
    n = (4000 * w).astype(int)
    X = np.concatenate(
        [rng.multivariate_normal(m, c, size=k) for m, c, k in zip(means, covs, n, strict=True)]
    )
    g = fit_gmm(X, 3, seed=0)
    order = [int(np.argmin(np.linalg.norm(g.means - m, axis=1))) for m in means]
    assert sorted(order) == [0, 1, 2]
    np.testing.assert_allclose(g.means[order], means, atol=0.1)
    np.testing.assert_allclose(g.weights[order], w, atol=0.02)
    for k, c in zip(order, covs, strict=True):
        np.testing.assert_allclose(g.covariances[k], c, atol=0.1)
    P = g.predict_proba(X[:10])
    np.testing.assert_allclose(P.sum(axis=1), 1.0)
    # the same seed gives the same fit
    np.testing.assert_array_equal(fit_gmm(X, 3, seed=0).means, g.means)


def test_gmm_refuses_fewer_samples_than_components() -> None:
    with pytest.raises(DataError, match="at least n_components = 4 samples, got 3"):
        fit_gmm(np.zeros((3, 2)), 4)
    with pytest.raises(DataError, match="finite"):
        fit_gmm(np.array([[0.0, np.nan], [1.0, 2.0]]), 1)


def _toy_hmm() -> GaussianHMM:
    return GaussianHMM(
        startprob=np.array([0.6, 0.3, 0.1]),
        transmat=np.array([[0.7, 0.2, 0.1], [0.1, 0.8, 0.1], [0.3, 0.3, 0.4]]),
        means=np.array([[0.0], [2.0], [-1.5]]),
        covariances=np.array([[[0.5]], [[0.3]], [[1.0]]]),
    )


def test_forward_likelihood_equals_the_sum_over_all_state_paths() -> None:
    m = _toy_hmm()
    seq = np.array([[0.1], [1.9], [2.2], [-1.0], [0.3]])
    logB = m.emission_log_prob(seq)
    total = 0.0
    for path in itertools.product(range(3), repeat=len(seq)):
        p = m.startprob[path[0]] * np.exp(logB[0, path[0]])
        for t in range(1, len(seq)):
            p *= m.transmat[path[t - 1], path[t]] * np.exp(logB[t, path[t]])
        total += p
    assert m.score(seq) == pytest.approx(np.log(total), rel=1e-10)


def test_forward_survives_far_away_samples() -> None:
    seq = np.full((200, 1), 40.0)  # each emission ~ exp(-1000): underflows without scaling
    ll = _toy_hmm().score(seq)
    assert np.isfinite(ll) and ll < -1e5


def _left_right_sequences(rng: np.random.Generator, levels: list[float], n: int) -> list:
    out = []
    for _ in range(n):
        lengths = rng.integers(5, 12, size=len(levels))
        out.append(
            np.concatenate(
                [rng.normal(v, 0.2, size=(k, 2)) for v, k in zip(levels, lengths, strict=True)]
            )
        )
    return out


def test_baum_welch_recovers_a_left_right_chain_and_keeps_its_topology() -> None:
    rng = np.random.default_rng(3)
    seqs = _left_right_sequences(rng, [0.0, 3.0, -2.0], 20)
    m1 = fit_hmm(seqs, 3, max_iter=1)
    m = fit_hmm(seqs, 3, max_iter=30)
    assert m.log_likelihood >= m1.log_likelihood  # EM does not decrease the likelihood
    np.testing.assert_allclose(m.means[:, 0], [0.0, 3.0, -2.0], atol=0.1)
    assert np.all(np.tril(m.transmat, -1) == 0.0) and np.all(np.triu(m.transmat, 2) == 0.0)
    np.testing.assert_allclose(m.transmat.sum(axis=1), 1.0)
    # expected dwell 8 samples: self-transition near 1 - 1/8
    assert 0.8 < m.transmat[0, 0] < 0.93


def test_ergodic_hmm_learns_switching_between_two_regimes() -> None:
    rng = np.random.default_rng(5)
    seqs = []
    for _ in range(10):
        z = np.repeat(rng.integers(0, 2, size=8), 6)  # regimes held for 6 samples
        seqs.append(np.where(z[:, None] == 0, -2.0, 2.0) + rng.normal(0.0, 0.3, (z.size, 1)))
    m = fit_hmm(seqs, 2, topology="ergodic", max_iter=40)
    np.testing.assert_allclose(np.sort(m.means[:, 0]), [-2.0, 2.0], atol=0.1)
    assert np.all(np.diag(m.transmat) > 0.7)  # regimes persist
    assert np.all(m.transmat > 0.0)  # and every switch is possible


def test_hmm_tells_order_apart_where_a_frame_gmm_cannot() -> None:
    rng = np.random.default_rng(4)
    a = _left_right_sequences(rng, [0.0, 3.0], 30)  # same postures, opposite order
    b = _left_right_sequences(rng, [3.0, 0.0], 30)
    train = a[:20] + b[:20]
    y = np.array([0] * 20 + [1] * 20)
    test = a[20:] + b[20:]
    yt = np.array([0] * 10 + [1] * 10)
    hmm = fit_sequence_classifier(train, y, 2, method="hmm", n_dims=2, n_states=2)
    gmm = fit_sequence_classifier(train, y, 2, method="gmm", n_dims=2, n_components=2)
    assert np.mean(hmm.predict(test) == yt) == 1.0
    assert np.mean(gmm.predict(test) == yt) < 0.8


def test_classifier_refuses_fewer_samples_than_classes_and_empty_classes() -> None:
    seqs = [np.zeros((5, 2)) + i for i in range(3)]
    with pytest.raises(DataError, match="at least as many samples as classes \\(5\\), got 3"):
        fit_sequence_classifier(seqs, np.array([0, 1, 2]), 5)
    with pytest.raises(DataError, match=r"class\(es\) \[2\] have no training sequence"):
        fit_sequence_classifier(seqs, np.array([0, 1, 1]), 3)
    with pytest.raises(DataError, match="at least n_states = 4 samples"):
        fit_hmm([np.zeros((3, 1))], 4)
