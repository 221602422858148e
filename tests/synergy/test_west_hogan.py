"""Reproduce West & Hogan 2024 (reach-and-grasp synergies of 7 subjects, CyberGlove, 23 joints)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import scipy.io

from handsdvi.synergy import SynergyBasis

SUBJECTS = range(7)


@pytest.fixture(scope="module")
def published(west_hogan: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    X = scipy.io.loadmat(west_hogan / "X_R2G_bySubject.mat")["X_R2G_bySubject"]
    V = scipy.io.loadmat(west_hogan / "V_R2G_bySubject.mat")["V_R2G_bySubject"]
    VAF = scipy.io.loadmat(west_hogan / "VAF_R2G_bySubject.mat")["VAF_R2G_bySubject"]
    return X, V, VAF


@pytest.mark.parametrize("s", SUBJECTS)
def test_variance_accounted_for_matches_published(published: tuple, s: int) -> None:
    X, _, VAF = published
    b = SynergyBasis.fit(X[:, :, s])
    assert b.n_components == 23
    np.testing.assert_allclose(b.explained_variance_ratio, VAF[:, s], atol=1e-4)


@pytest.mark.parametrize("s", SUBJECTS)
def test_first_three_synergies_match_published(published: tuple, s: int) -> None:
    X, V, _ = published
    b = SynergyBasis.fit(X[:, :, s], n_components=3)
    cos = np.abs(np.sum(b.S * V[:, :3, s], axis=0))  # both unit norm; sign is a convention
    assert np.all(cos > 0.999), cos
