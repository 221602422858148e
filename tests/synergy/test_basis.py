from __future__ import annotations

import numpy as np
import pytest

from handsdvi.errors import DataError, HandsDviWarning
from handsdvi.synergy import SynergyBasis


def _data(rng: np.random.Generator, N: int = 200, n: int = 9) -> np.ndarray:
    # anisotropic data with distinct variances so that the synergies are well defined
    A = rng.normal(size=(n, n)) * np.geomspace(3.0, 0.1, n)
    return rng.normal(size=(N, n)) @ A.T + rng.normal(size=n)


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261213)


def test_fit_is_orthonormal_sorted_and_sums_to_one(rng: np.random.Generator) -> None:
    X = _data(rng)
    b = SynergyBasis.fit(X)
    assert b.orthonormal
    np.testing.assert_allclose(b.S.T @ b.S, np.eye(9), atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(b.S, axis=0), 1.0, atol=1e-12)
    assert np.all(np.diff(b.variances) <= 0)
    np.testing.assert_allclose(b.explained_variance_ratio.sum(), 1.0, atol=1e-12)
    np.testing.assert_allclose(b.cumulative[-1], 1.0, atol=1e-12)
    np.testing.assert_allclose(b.mean, X.mean(axis=0))
    # variances are those of the projected data
    np.testing.assert_allclose(b.variances, b.project(X).var(axis=0, ddof=1), rtol=1e-10)
    assert b.n_samples == 200 and b.n_dims == 9 and b.n_components == 9


def test_sign_rule_largest_entry_positive(rng: np.random.Generator) -> None:
    b = SynergyBasis.fit(_data(rng))
    idx = np.argmax(np.abs(b.S), axis=0)
    assert np.all(b.S[idx, np.arange(9)] > 0)
    # deterministic: flipping the data's sign does not flip the rule's outcome
    X = _data(rng)
    b1, b2 = SynergyBasis.fit(X), SynergyBasis.fit(-X)
    np.testing.assert_allclose(b1.S, b2.S, atol=1e-10)


def test_orient_makes_closing_increase_sigma1(rng: np.random.Generator) -> None:
    b = SynergyBasis.fit(_data(rng))
    d = -b.S[:, 0] + 0.1 * b.S[:, 1]
    o = b.orient(d)
    assert o.S[:, 0] @ d > 0
    np.testing.assert_allclose(o.S[:, 0], -b.S[:, 0])
    np.testing.assert_allclose(o.S[:, 1:], b.S[:, 1:])
    assert o.orient(d) is o
    with pytest.raises(DataError, match="orthogonal"):
        b.orient(b.S[:, 1])
    with pytest.raises(DataError, match="expected a finite"):
        b.orient(np.ones(3))


def test_project_reconstruct_round_trip_single_and_batch(rng: np.random.Generator) -> None:
    X = _data(rng)
    b = SynergyBasis.fit(X)
    sigma = b.project(X)
    assert sigma.shape == (200, 9)
    np.testing.assert_allclose(b.reconstruct(sigma), X, atol=1e-10)
    np.testing.assert_allclose(b.project(X[3]), sigma[3], atol=1e-12)
    np.testing.assert_allclose(b.reconstruct(sigma[3]), X[3], atol=1e-10)
    np.testing.assert_allclose(b.project(b.mean), 0.0, atol=1e-12)
    # truncated reconstruction is the orthogonal projection onto the first k synergies
    t = b.truncate(3)
    Xr = t.reconstruct(t.project(X))
    resid = X - Xr
    np.testing.assert_allclose(resid @ t.S, 0.0, atol=1e-9)
    np.testing.assert_allclose(b.reconstruct(sigma, k=3), Xr, atol=1e-10)


def test_project_out_is_allocation_free_and_equal(rng: np.random.Generator) -> None:
    b = SynergyBasis.fit(_data(rng))
    x = rng.normal(size=9)
    out = np.empty(9)
    r = b.project(x, out=out)
    assert r is out
    np.testing.assert_allclose(out, b.project(x))
    f = np.empty(9)
    assert b.force_from_synergy(out, out=f) is f
    np.testing.assert_allclose(f, b.force_from_synergy(out))


def test_truncate_keeps_ratios_relative_to_total(rng: np.random.Generator) -> None:
    b = SynergyBasis.fit(_data(rng))
    t = b.truncate(2)
    assert t.n_components == 2
    np.testing.assert_allclose(t.explained_variance_ratio, b.explained_variance_ratio[:2])
    assert t.cumulative[-1] < 1.0
    with pytest.raises(DataError, match="expected 1..9"):
        b.truncate(10)


def test_power_balance_square_and_truncated(rng: np.random.Generator) -> None:
    b = SynergyBasis.fit(_data(rng))
    for basis in (b, b.truncate(3)):
        k = basis.n_components
        z = rng.normal(size=k)
        sigma_dot = rng.normal(size=k)
        X_dot = basis.S @ sigma_dot  # motion along the synergies
        F = basis.force_from_synergy(z)
        np.testing.assert_allclose(z @ sigma_dot, F @ X_dot, rtol=1e-12)
        np.testing.assert_allclose(basis.force_to_synergy(F), z, atol=1e-12)
        np.testing.assert_allclose(basis.project_velocity(X_dot), sigma_dot, atol=1e-12)
        # and from the force side: z = S^T F for any F
        F2 = rng.normal(size=9)
        np.testing.assert_allclose(basis.force_to_synergy(F2) @ sigma_dot, F2 @ X_dot)
    # square orthonormal: F = S^-T z = S z
    z = rng.normal(size=9)
    np.testing.assert_allclose(b.force_from_synergy(z), np.linalg.solve(b.S.T, z), atol=1e-12)


def test_from_matrix_non_orthonormal_uses_pseudo_inverse(rng: np.random.Generator) -> None:
    S = rng.normal(size=(20, 15)) * 1.2
    mean = rng.normal(size=20)
    b = SynergyBasis.from_matrix(S, mean)
    assert not b.orthonormal
    np.testing.assert_array_equal(b.S, S)  # columns kept as given
    sigma = rng.normal(size=15)
    X = mean + S @ sigma
    np.testing.assert_allclose(b.project(X), sigma, atol=1e-10)
    z = rng.normal(size=15)
    F = b.force_from_synergy(z)
    np.testing.assert_allclose(S.T @ F, z, atol=1e-10)  # S^T F = z exactly
    np.testing.assert_allclose(F, np.linalg.pinv(S.T) @ z, atol=1e-10)  # minimum norm
    sd = rng.normal(size=15)
    np.testing.assert_allclose(F @ (S @ sd), z @ sd, rtol=1e-10)
    assert np.all(np.isnan(b.variances))
    # square non-orthonormal: exact inverse of seed 001 eq. 2 / eq. 7
    Sq = rng.normal(size=(9, 9))
    bq = SynergyBasis.from_matrix(Sq, np.zeros(9))
    x = rng.normal(size=9)
    np.testing.assert_allclose(bq.project(x), np.linalg.solve(Sq, x), atol=1e-10)
    np.testing.assert_allclose(bq.force_from_synergy(x), np.linalg.solve(Sq.T, x), atol=1e-10)


def test_value_is_frozen_and_read_only(rng: np.random.Generator) -> None:
    b = SynergyBasis.fit(_data(rng))
    with pytest.raises(AttributeError):
        b.space = "cartesian"  # type: ignore[misc]
    with pytest.raises(ValueError, match="read-only"):
        b.S[0, 0] = 1.0
    X = _data(rng)
    b2 = SynergyBasis.fit(X)
    X[:] = 0.0  # the basis does not alias the caller's data
    assert np.any(b2.mean != 0.0)


@pytest.mark.parametrize(
    ("X", "match"),
    [
        (np.ones(9), "2-D"),
        (np.ones((1, 9)), "at least 2 samples"),
        (np.ones((5, 3)), "identical"),
        (np.array([[0.0, np.nan], [1.0, 2.0], [np.inf, 1.0]]), "2 rows with NaN/Inf"),
        ([["a", "b"], ["c", "d"]], "numeric"),
    ],
)
@pytest.mark.filterwarnings("ignore:constant columns")
def test_fit_rejects_bad_data(X: object, match: str) -> None:
    with pytest.raises(DataError, match=match):
        SynergyBasis.fit(X)  # type: ignore[arg-type]


def test_fit_rejects_bad_options_and_warns_on_constant(rng: np.random.Generator) -> None:
    X = _data(rng, N=5, n=9)
    with pytest.raises(DataError, match=r"expected 1..4 for 5 samples"):
        SynergyBasis.fit(X, n_components=5)
    with pytest.raises(DataError, match="expected 9 names"):
        SynergyBasis.fit(X, names=["a"])
    with pytest.raises(DataError, match="space"):
        SynergyBasis.fit(X, space="wrist")  # type: ignore[arg-type]
    Xc = _data(rng)
    Xc[:, 4] = 2.0
    with pytest.warns(HandsDviWarning, match="constant columns.*x4"):
        SynergyBasis.fit(Xc)


def test_constructor_validates(rng: np.random.Generator) -> None:
    S = np.linalg.qr(rng.normal(size=(4, 2)))[0]
    ok = {
        "mean": np.zeros(4),
        "S": S,
        "variances": [2.0, 1.0],
        "explained_variance_ratio": [0.6, 0.3],
        "names": ("a", "b", "c", "d"),
    }
    SynergyBasis(**ok)  # type: ignore[arg-type]
    cases = [
        ({"mean": np.zeros(3)}, "mean: expected shape"),
        ({"S": np.c_[S[:, 0], 2 * S[:, 0]]}, "full column rank"),
        ({"S": np.where(S > 0, np.nan, S)}, "non-finite"),
        ({"variances": [1.0]}, "variances: expected shape"),
        ({"variances": [np.nan, 1.0]}, "all NaN"),
        ({"names": ("a",)}, "expected 4 names"),
    ]
    for change, match in cases:
        with pytest.raises(DataError, match=match):
            SynergyBasis(**{**ok, **change})  # type: ignore[arg-type]


def test_shape_errors_name_expected_and_received(rng: np.random.Generator) -> None:
    b = SynergyBasis.fit(_data(rng)).truncate(4)
    with pytest.raises(DataError, match=r"expected shape \(9,\) or \(N, 9\), got \(8,\)"):
        b.project(np.zeros(8))
    with pytest.raises(DataError, match=r"m <= 4"):
        b.reconstruct(np.zeros(5))
    with pytest.raises(DataError, match=r"\(4,\) or \(N, 4\)"):
        b.force_from_synergy(np.zeros(9))
    with pytest.raises(DataError, match="k: expected 0..2"):
        b.reconstruct(np.zeros(2), k=3)
