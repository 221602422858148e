from __future__ import annotations

import numpy as np
import pytest

from handsdvi.errors import DataError
from handsdvi.stats import GMR, GaussianMixture, compare_reduction, fit_gmr, fit_kpca
from handsdvi.synergy import SynergyBasis


def test_gmr_of_one_gaussian_is_the_gaussian_conditional() -> None:
    mean = np.array([0.5, 1.0, -2.0])
    cov = np.array([[0.1, 0.05, -0.02], [0.05, 0.4, 0.1], [-0.02, 0.1, 0.3]])
    g = GMR(GaussianMixture(np.array([1.0]), mean[None, :], cov[None, :, :]))
    phase = np.array([0.0, 0.3, 1.0])
    m, c = g.predict(phase)
    ref_m = mean[1:] + np.outer(phase - mean[0], cov[1:, 0] / cov[0, 0])
    np.testing.assert_allclose(m, ref_m, rtol=1e-12)
    ref_c = cov[1:, 1:] - np.outer(cov[1:, 0], cov[0, 1:]) / cov[0, 0]
    for t in range(3):
        np.testing.assert_allclose(c[t], ref_c, atol=1e-12)


def test_gmr_reproduces_a_demonstrated_curve() -> None:
    rng = np.random.default_rng(0)
    phase = np.linspace(0.0, 1.0, 60)
    truth = np.column_stack([np.sin(2 * np.pi * phase), phase**2])
    demos = [truth + rng.normal(0.0, 0.05, truth.shape) for _ in range(12)]
    model = fit_gmr(demos, 8, seed=0)
    m, c = model.predict(phase)
    assert np.sqrt(np.mean((m - truth) ** 2)) < 0.04
    # the conditional spread matches the demonstrations' noise (0.05 rad std)
    assert 0.02 < float(np.sqrt(np.median(c[:, 0, 0]))) < 0.1
    with pytest.raises(DataError, match="at least n_components"):
        fit_gmr([truth[:3]], 5)


def test_kpca_coordinates_and_preimage_of_training_points() -> None:
    rng = np.random.default_rng(1)
    t = rng.uniform(0.0, np.pi, 150)
    X = np.column_stack([np.cos(t), np.sin(t), 0.1 * t]) + rng.normal(0.0, 0.01, (150, 3))
    kp = fit_kpca(X, 3)
    B = kp.transform(X)  # (N, q): centred, with variance lambda / N along each component
    np.testing.assert_allclose(B.mean(axis=0), 0.0, atol=1e-9)
    np.testing.assert_allclose(np.sum(B**2, axis=0), kp.lambdas, rtol=1e-8)
    # with every component the projection moves the point little; the pre-image is near it
    full = fit_kpca(X, 3)
    Z = full.reconstruct(X[:20], iterations=200)
    assert np.sqrt(np.mean((Z - X[:20]) ** 2)) < 0.1
    with pytest.raises(DataError, match="n_components"):
        fit_kpca(X, 4)


def test_kernel_pca_preimages_denoise_clusters_better_than_linear_pca() -> None:
    # Mika et al. 1999's experiment in small: noisy samples of 3 centres in 5-D; at q = 2 both
    # keep the plane of the centres, but only the kernel pre-images pull points onto them
    rng = np.random.default_rng(3)
    centres = rng.normal(0.0, 2.0, (3, 5))
    X = centres[rng.integers(0, 3, 300)] + rng.normal(0.0, 0.3, (300, 5))
    clean = centres[rng.integers(0, 3, 100)]
    Y = clean + rng.normal(0.0, 0.3, clean.shape)
    Z = fit_kpca(X, 2).reconstruct(Y, iterations=200)
    lin = SynergyBasis.fit(X, 2)
    L = lin.reconstruct(lin.project(Y))
    rmse = lambda A: float(np.sqrt(np.mean((A - clean) ** 2)))  # noqa: E731
    assert rmse(Z) < 0.5 * rmse(L) < 0.5 * rmse(Y)


def test_compare_reduction_reports_linear_pca_exactly() -> None:
    rng = np.random.default_rng(2)
    subjects = [rng.normal(size=(40, 4)) @ np.diag([2.0, 1.0, 0.3, 0.1]) for _ in range(3)]
    res = compare_reduction(subjects, 2, max_train=40, max_test=40, iterations=20)
    sq = 0.0
    for f in range(3):
        b = SynergyBasis.fit(np.concatenate([X for g, X in enumerate(subjects) if g != f]), 2)
        err = b.reconstruct(b.project(subjects[f])) - subjects[f]
        assert res.fold_rmse_linear[f] == pytest.approx(np.sqrt(np.mean(err**2)), rel=1e-9)
        sq += float(np.sum(err**2))
    assert res.rmse_linear == pytest.approx(np.sqrt(sq / (3 * 40 * 4)), rel=1e-9)
    assert np.isfinite(res.rmse_kernel) and res.fold_rmse_kernel.shape == (3,)
    with pytest.raises(DataError, match="at least 2 subjects"):
        compare_reduction(subjects[:1], 1)
