from __future__ import annotations

import tracemalloc

import numpy as np
import pytest

from handsdvi.errors import DataError
from handsdvi.stats import (
    PostureEstimator,
    PostureSet,
    check_joint_names,
    evaluate_reconstruction,
    fit_regression,
    fit_synergy_prior,
    mean_fill,
    select_sensors,
)

NAMES = tuple(f"j{i}" for i in range(8))


def _synergy_data(rng: np.random.Generator, n: int = 3000, offset: float = 0.0) -> np.ndarray:
    W = np.linspace(-1.0, 1.0, 16).reshape(8, 2)  # two synergies over 8 joints
    W[:, 1] = np.sin(np.arange(8))
    s = rng.normal(size=(n, 2))
    return offset + s @ W.T + rng.normal(0.0, 0.05, size=(n, 8))


def test_prior_keeps_each_joints_variance_and_the_leading_covariance() -> None:
    rng = np.random.default_rng(0)
    X = _synergy_data(rng)
    prior = fit_synergy_prior(X, 2, NAMES)
    Sigma = np.cov(X, rowvar=False)
    C = prior.covariance
    np.testing.assert_allclose(np.diag(C), np.diag(Sigma), rtol=1e-10)
    np.testing.assert_allclose(C, Sigma, atol=0.01)  # two synergies explain it all but noise
    assert np.all(prior.psi > 0)


def test_estimator_is_the_gaussian_conditional_mean() -> None:
    rng = np.random.default_rng(1)
    prior = fit_synergy_prior(_synergy_data(rng), 2, NAMES)
    C, mu = prior.covariance, prior.mean
    s, r = [1, 4, 6], 0.01
    est = PostureEstimator(prior, ["j1", "J4", "j6"], noise_var=r)
    y = rng.normal(size=3)
    u = [i for i in range(8) if i not in s]
    # textbook form: x_u = mu_u + C_us (C_ss + R)^-1 (y - mu_s)
    ref_u = mu[u] + C[np.ix_(u, s)] @ np.linalg.solve(C[np.ix_(s, s)] + r * np.eye(3), y - mu[s])
    x = est.estimate(y)
    np.testing.assert_allclose(x[u], ref_u, rtol=1e-10, atol=1e-12)
    # posterior covariance is what is left: smaller than the prior's, symmetric, PSD
    P = est.posterior_cov
    np.testing.assert_allclose(P, P.T, atol=1e-12)
    assert np.all(np.linalg.eigvalsh(P) > -1e-10)
    assert np.trace(P) < np.trace(C)
    np.testing.assert_allclose(est.estimate_batch(y[None, :])[0], x)


def test_exact_sensors_are_reproduced_and_noisy_ones_shrunk() -> None:
    rng = np.random.default_rng(2)
    prior = fit_synergy_prior(_synergy_data(rng), 2, NAMES)
    y = np.array([0.7, -0.4])
    exact = PostureEstimator(prior, [0, 5], 0.0).estimate(y)
    np.testing.assert_allclose(exact[[0, 5]], y, atol=1e-9)
    noisy = PostureEstimator(prior, [0, 5], 10.0).estimate(y)
    assert np.all(np.abs(noisy[[0, 5]] - prior.mean[[0, 5]]) < np.abs(y - prior.mean[[0, 5]]))


def test_online_estimate_does_not_allocate() -> None:
    rng = np.random.default_rng(3)
    est = PostureEstimator(fit_synergy_prior(_synergy_data(rng), 2, NAMES), [0, 3, 7], 1e-4)
    y = rng.normal(size=3)
    out = np.empty(8)
    assert est.estimate(y, out) is out
    est.estimate(y, out)
    tracemalloc.start()
    before = tracemalloc.take_snapshot()
    for _ in range(1000):
        est.estimate(y, out)
    after = tracemalloc.take_snapshot()
    tracemalloc.stop()
    grown = sum(s.size_diff for s in after.compare_to(before, "filename") if s.size_diff > 0)
    assert grown < 2048  # bytes: nothing per call (tracemalloc's own bookkeeping aside)


def test_baselines() -> None:
    rng = np.random.default_rng(4)
    X = _synergy_data(rng)
    Xm = mean_fill(X.mean(axis=0), [2], X[:5, [2]])
    np.testing.assert_allclose(Xm[:, 2], X[:5, 2])
    np.testing.assert_allclose(Xm[:, 0], X[:, 0].mean())
    B, c = fit_regression(X, [2, 5])
    np.testing.assert_allclose(X[:, [2, 5]] @ B[:, [2, 5]] + c[[2, 5]], X[:, [2, 5]], atol=1e-9)


def test_loso_on_a_shared_structure_beats_mean_fill_and_noise_is_handled() -> None:
    rng = np.random.default_rng(5)
    ps = PostureSet(
        tuple(_synergy_data(rng, 800, offset=0.02 * s) for s in range(4)), (1, 2, 3, 4), NAMES, ""
    )
    clean = evaluate_reconstruction(ps, "j0,j7", n_synergies=2)
    assert clean.reduction > 0.8  # two sensors pin down two synergies
    noisy = evaluate_reconstruction(ps, ["j0", "j7"], n_synergies=2, noise_std=0.3)
    assert noisy.rmse_synergy < noisy.rmse_regression < noisy.rmse_mean_fill
    assert noisy.rmse_per_joint.shape == (8,) and noisy.fold_rmse_synergy.shape == (4,)


def test_greedy_sensor_placement_uses_the_informative_joints() -> None:
    rng = np.random.default_rng(6)
    X = _synergy_data(rng)
    X[:, 3] = rng.normal(0.0, 0.01, size=X.shape[0])  # a joint that carries nothing
    chosen = select_sensors(fit_synergy_prior(X, 2, NAMES), 2)
    assert len(set(chosen)) == 2 and "j3" not in chosen


def test_unknown_sensor_names_are_refused_with_the_valid_ones() -> None:
    with pytest.raises(DataError, match=r"unknown joint name\(s\) 'I_FOO'.*T_Rot, T_MCP"):
        check_joint_names("T_Rot,I_FOO")
    with pytest.raises(DataError, match="repeated"):
        check_joint_names(["I_MCP", "i_mcp"])
    with pytest.raises(DataError, match="at least one joint name"):
        check_joint_names(" , ")
    prior = fit_synergy_prior(_synergy_data(np.random.default_rng(7), 50), 2, NAMES)
    with pytest.raises(DataError, match="expected names from j0, j1"):
        PostureEstimator(prior, ["j1", "x9"])
    with pytest.raises(DataError, match="noise_var"):
        PostureEstimator(prior, ["j1"], noise_var=-1.0)
