from __future__ import annotations

import numpy as np
import pytest

from handsdvi.errors import DataError, HandsDviWarning
from handsdvi.grasp import (
    Contact,
    cherry_grasp,
    compliance,
    contact_stiffness,
    grasp_matrix,
    grasp_stiffness,
    joint_stiffness,
    quasi_static,
    soft_synergy_reference,
    synergy_stiffness,
)


def _spd(rng: np.random.Generator, n: int) -> np.ndarray:
    A = rng.normal(size=(n, n))
    return A @ A.T + n * np.eye(n)


def test_contact_stiffness_is_block_diagonal_per_type() -> None:
    cs = [
        Contact("index", 3, [0, 0, 0], [0, 0, 1]),
        Contact("thumb", 3, [0, 0, 0.01], [0, 0, -1], type="soft", mu_torsion=0.01),
        Contact("middle", 3, [0, 0.01, 0], [0, -1, 0], type="complete"),
    ]
    K = contact_stiffness(cs, [100.0, 200.0, 300.0], k_torsion=[1.0, 2.0, 3.0])
    assert np.allclose(np.diag(K), [100] * 3 + [200] * 3 + [2.0] + [300] * 3 + [3.0] * 3)
    K = contact_stiffness(cs, 1000.0)
    assert K.shape == (13, 13)
    assert K[6, 6] == pytest.approx(1000.0 * 0.01**2)


@pytest.mark.parametrize("kc", [0.0, -1.0, np.inf, np.nan, [1.0, 2.0]])
def test_contact_stiffness_refuses_bad_values(kc: object) -> None:
    cs = [Contact("index", 3, [0, 0, 0], [0, 0, 1])] * 3
    with pytest.raises(DataError, match="kc"):
        contact_stiffness(cs, kc)  # type: ignore[arg-type]


def test_joint_and_synergy_stiffness_forms(rng: np.random.Generator) -> None:
    assert np.array_equal(joint_stiffness(2.0, 3), 2.0 * np.eye(3))
    assert np.array_equal(joint_stiffness([1.0, 2.0, 3.0], 3), np.diag([1.0, 2.0, 3.0]))
    K = _spd(rng, 4)
    assert np.array_equal(joint_stiffness(K, 4), K)
    assert synergy_stiffness(5.0, 2).shape == (2, 2)
    with pytest.raises(DataError, match="positive definite"):
        joint_stiffness(-np.eye(3), 3)
    with pytest.raises(DataError, match="symmetric"):
        joint_stiffness(np.triu(np.ones((3, 3))), 3)
    with pytest.raises(DataError, match="shape"):
        joint_stiffness(np.ones(4), 3)
    with pytest.raises(DataError, match="> 0"):
        joint_stiffness(0.0, 3)


def test_compliance_is_the_series_sum(rng: np.random.Generator) -> None:
    d, n, k = 9, 7, 3
    Kc, Kq, Kz = _spd(rng, d), _spd(rng, n), _spd(rng, k)
    J, S = rng.normal(size=(d, n)), rng.normal(size=(n, k))
    C = compliance(Kc, J, Kq, S, Kz)
    expect = np.linalg.inv(Kc) + J @ np.linalg.inv(Kq) @ J.T + J @ S @ np.linalg.inv(Kz) @ S.T @ J.T
    assert np.allclose(C, expect)
    assert np.allclose(compliance(np.diag([2.0] * d), J, None), np.eye(d) / 2)
    with pytest.raises(DataError, match="Kc"):
        compliance(np.eye(3), J, Kq)
    with pytest.raises(DataError, match="Kz"):
        compliance(Kc, J, Kq, None, Kz)


def test_grasp_stiffness_formula(rng: np.random.Generator) -> None:
    g = cherry_grasp()
    Kc = contact_stiffness(g.contacts, 1000.0)
    Kq = joint_stiffness(1.0, 20)
    S = rng.normal(size=(20, 2))
    Kz = synergy_stiffness(3.0, 2)
    C = compliance(Kc, g.J, Kq, S, Kz)
    K = grasp_stiffness(g.G, C)
    inner = (
        np.linalg.inv(Kc)
        + g.J @ np.linalg.inv(Kq) @ g.J.T
        + g.J @ S @ np.linalg.inv(Kz) @ S.T @ g.J.T
    )
    assert np.allclose(K, g.G @ np.linalg.inv(inner) @ g.G.T)
    assert np.all(np.linalg.eigvalsh(K) > 0)


def test_soft_synergy_reference() -> None:
    q = soft_synergy_reference([0.1, 0.2], [[1.0], [2.0]], [0.5])
    assert np.allclose(q, [0.6, 1.2])
    with pytest.raises(DataError, match="dsigma"):
        soft_synergy_reference([0.1, 0.2], [[1.0], [2.0]], [0.5, 1.0])


def _brute_force(G, J, Kc, Kq, S, Kz, dsr, dw):  # type: ignore[no-untyped-def]
    """Solve the stacked linear system of the four equations directly."""
    d, n = J.shape
    k = S.shape[1]
    m = 6 + n + d + k  # du, dq, dlam, dsigma
    A = np.zeros((m, m))
    b = np.zeros(m)
    iu, iq, il, iz = 0, 6, 6 + n, 6 + n + d
    A[0:6, il : il + d] = G  # G dlam = -dw
    b[0:6] = -dw
    r = 6  # dlam - Kc (J dq - G^T du) = 0
    A[r : r + d, il : il + d] = np.eye(d)
    A[r : r + d, iq : iq + n] = -Kc @ J
    A[r : r + d, iu : iu + 6] = Kc @ G.T
    r += d  # J^T dlam - Kq (S dsigma - dq) = 0
    A[r : r + n, il : il + d] = J.T
    A[r : r + n, iz : iz + k] = -Kq @ S
    A[r : r + n, iq : iq + n] = Kq
    r += n  # S^T J^T dlam + Kz dsigma = Kz dsr
    A[r : r + k, il : il + d] = S.T @ J.T
    A[r : r + k, iz : iz + k] = Kz
    b[r : r + k] = Kz @ dsr
    x = np.linalg.solve(A, b)
    return x[iu : iu + 6], x[iq : iq + n], x[il : il + d], x[iz : iz + k]


def test_quasi_static_solves_the_hand_object_equations(rng: np.random.Generator) -> None:
    g = cherry_grasp()
    S = rng.normal(size=(20, 3))
    Kc = contact_stiffness(g.contacts, rng.uniform(500, 2000, size=3))
    Kq = joint_stiffness(rng.uniform(0.5, 2.0, size=20), 20)
    Kz = synergy_stiffness([2.0, 3.0, 4.0], 3)
    dsr, dw = rng.normal(size=3) * 0.01, rng.normal(size=6) * 0.1
    qs = quasi_static(g.G, g.J, Kc, Kq, S, dsr, dw, Kz)
    du, dq, dlam, dz = _brute_force(g.G, g.J, Kc, Kq, S, Kz, dsr, dw)
    assert np.allclose(qs.du, du, atol=1e-12)
    assert np.allclose(qs.dq, dq, atol=1e-10)
    assert np.allclose(qs.dlam, dlam, atol=1e-10)
    assert np.allclose(qs.dsigma, dz, atol=1e-10)
    assert np.allclose(g.G @ qs.dlam + dw, 0.0, atol=1e-12)
    assert np.allclose(qs.dq_r, S @ qs.dsigma)


def test_rigid_synergies_and_the_grasp_stiffness(rng: np.random.Generator) -> None:
    g = cherry_grasp()
    S = rng.normal(size=(20, 2))
    Kc = contact_stiffness(g.contacts, 1000.0)
    Kq = joint_stiffness(1.0, 20)
    dw = rng.normal(size=6)
    qs = quasi_static(g.G, g.J, Kc, Kq, S, np.zeros(2), dw)
    K = grasp_stiffness(g.G, compliance(Kc, g.J, Kq))
    assert np.allclose(qs.du, np.linalg.solve(K, dw))
    assert qs.du @ dw > 0  # the object yields along the load
    assert np.array_equal(qs.dsigma, np.zeros(2))
    # rigid joints: the joints do not move
    qs = quasi_static(g.G, g.J, Kc, None, S, np.zeros(2), dw)
    assert np.array_equal(qs.dq, np.zeros(20))


def test_a_synergy_displacement_alone_produces_internal_forces(rng: np.random.Generator) -> None:
    g = cherry_grasp()
    S = rng.normal(size=(20, 1))
    Kc, Kq = contact_stiffness(g.contacts, 1000.0), joint_stiffness(1.0, 20)
    qs = quasi_static(g.G, g.J, Kc, Kq, S, [0.01], np.zeros(6))
    assert np.allclose(g.G @ qs.dlam, 0.0, atol=1e-12)
    assert np.linalg.norm(qs.dlam) > 1e-3


def test_singular_grasp_stiffness_warns() -> None:
    cs = [
        Contact("index", 3, [0.02, 0, 0], [-1, 0, 0]),
        Contact("thumb", 3, [-0.02, 0, 0], [1, 0, 0]),
    ]
    G = grasp_matrix(cs, np.zeros(3))
    J = np.eye(6)
    with pytest.warns(HandsDviWarning, match="singular"):
        quasi_static(
            G,
            J,
            contact_stiffness(cs, 100.0),
            np.eye(6),
            np.eye(6)[:, :1],
            [0.0],
            [0, 1, 0, 0, 0, 0],
        )


def test_quasi_static_validates_shapes(rng: np.random.Generator) -> None:
    g = cherry_grasp()
    Kc, Kq = contact_stiffness(g.contacts, 1000.0), joint_stiffness(1.0, 20)
    with pytest.raises(DataError, match="dsigma_r"):
        quasi_static(g.G, g.J, Kc, Kq, np.ones((20, 2)), [0.0], np.zeros(6))
