from __future__ import annotations

import numpy as np
import pytest

import handsdvi.kinematics as kin
from handsdvi.errors import DataError, ModelError
from handsdvi.kinematics.chain import ChainStack, SerialChain, rot_x, rot_y, rot_z, transform

RTOL = 1e-6
ATOL = 1e-10


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    Q, R = np.linalg.qr(rng.normal(size=(3, 3)))
    Q = Q * np.sign(np.diag(R))
    if np.linalg.det(Q) < 0:
        Q[:, 0] = -Q[:, 0]
    return Q


def random_chain(rng: np.random.Generator, n: int) -> SerialChain:
    origins = np.stack(
        [transform(random_rotation(rng), rng.normal(scale=0.05, size=3)) for _ in range(n)]
    )
    axes = rng.normal(size=(n, 3))
    return SerialChain(origins, axes, tip=rng.normal(scale=0.03, size=3))


def fd_jacobian(f, q: np.ndarray, h: float = 1e-6) -> np.ndarray:
    cols = []
    for i in range(q.size):
        dq = np.zeros_like(q)
        dq[i] = h
        cols.append((f(q + dq) - f(q - dq)) / (2 * h))
    return np.stack(cols, axis=-1)


def planar_two_link(l1: float = 0.3, l2: float = 0.2) -> SerialChain:
    origins = np.stack([np.eye(4), transform(translation=(l1, 0.0, 0.0))])
    return SerialChain(origins, [(0, 0, 1), (0, 0, 1)], tip=(l2, 0.0, 0.0))


def test_public_names_exist() -> None:
    for name in kin.__all__:
        assert hasattr(kin, name), name


def test_elementary_rotations_are_proper() -> None:
    for R in (rot_x(0.3), rot_y(-1.2), rot_z(2.0)):
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-14)
        assert np.linalg.det(R) == pytest.approx(1.0)
    np.testing.assert_allclose(rot_z(np.pi / 2) @ [1, 0, 0], [0, 1, 0], atol=1e-15)
    np.testing.assert_allclose(rot_x(np.pi / 2) @ [0, 1, 0], [0, 0, 1], atol=1e-15)
    np.testing.assert_allclose(rot_y(np.pi / 2) @ [0, 0, 1], [1, 0, 0], atol=1e-15)


def test_planar_two_link_matches_closed_form() -> None:
    rng = np.random.default_rng(0)
    l1, l2 = 0.3, 0.2
    chain = planar_two_link(l1, l2)
    for q in rng.uniform(-np.pi, np.pi, size=(10, 2)):
        a, b = q
        p = [l1 * np.cos(a) + l2 * np.cos(a + b), l1 * np.sin(a) + l2 * np.sin(a + b), 0.0]
        np.testing.assert_allclose(chain.tip_position(q), p, atol=1e-14)
        J = [
            [-l1 * np.sin(a) - l2 * np.sin(a + b), -l2 * np.sin(a + b)],
            [l1 * np.cos(a) + l2 * np.cos(a + b), l2 * np.cos(a + b)],
            [0.0, 0.0],
        ]
        np.testing.assert_allclose(chain.jacobian(q), J, atol=1e-14)


@pytest.mark.parametrize("n", [1, 3, 6])
def test_jacobian_matches_central_differences(n: int) -> None:
    rng = np.random.default_rng(10 + n)
    chain = random_chain(rng, n)
    for q in rng.uniform(-np.pi, np.pi, size=(5, n)):
        J = chain.jacobian(q)  # (3, n)
        assert J.shape == (3, n)
        np.testing.assert_allclose(J, fd_jacobian(chain.tip_position, q), rtol=RTOL, atol=ATOL)
        p, J2 = chain.tip_and_jacobian(q)
        np.testing.assert_allclose(p, chain.tip_position(q))
        np.testing.assert_allclose(J2, J)


def test_frames_are_rigid_and_consistent() -> None:
    rng = np.random.default_rng(1)
    chain = random_chain(rng, 4)
    q = rng.uniform(-2, 2, size=4)
    T = chain.frames(q)
    assert T.shape == (5, 4, 4)
    R = T[:, :3, :3]
    np.testing.assert_allclose(
        np.swapaxes(R, -1, -2) @ R, np.broadcast_to(np.eye(3), R.shape), atol=1e-12
    )
    np.testing.assert_allclose(T[:, 3], np.broadcast_to([0, 0, 0, 1], (5, 4)))
    np.testing.assert_allclose(T[-1, :3, 3], chain.tip_position(q))
    np.testing.assert_allclose(chain.joint_positions(q), T[:, :3, 3])
    # Recompose by hand: T_i = T_{i-1} O_i Rot(a_i, q_i).
    Tm = np.eye(4)
    for i in range(4):
        a = chain.axes[i]
        K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
        Rq = np.eye(3) + np.sin(q[i]) * K + (1 - np.cos(q[i])) * K @ K
        Tm = Tm @ chain.origins[i] @ transform(Rq)
        np.testing.assert_allclose(T[i], Tm, atol=1e-12)


def test_batches_match_single_calls() -> None:
    rng = np.random.default_rng(2)
    chain = random_chain(rng, 3)
    Q = rng.uniform(-2, 2, size=(2, 4, 3))
    F = chain.frames(Q)
    P = chain.tip_position(Q)
    J = chain.jacobian(Q)
    assert F.shape == (2, 4, 4, 4, 4)
    assert P.shape == (2, 4, 3)
    assert J.shape == (2, 4, 3, 3)
    for i in range(2):
        for k in range(4):
            np.testing.assert_allclose(F[i, k], chain.frames(Q[i, k]), atol=1e-14)
            np.testing.assert_allclose(P[i, k], chain.tip_position(Q[i, k]), atol=1e-14)
            np.testing.assert_allclose(J[i, k], chain.jacobian(Q[i, k]), atol=1e-14)


def test_axes_are_normalised_and_arrays_read_only() -> None:
    chain = SerialChain(np.eye(4)[None], [(0, 0, 2.0)], joint_names=["z"])
    np.testing.assert_allclose(chain.axes, [[0, 0, 1]])
    assert chain.joint_names == ("z",)
    assert chain.n_joints == 1
    with pytest.raises(ValueError):
        chain.axes[0, 0] = 1.0
    assert "SerialChain" in repr(chain)


def test_bad_models_raise_model_error() -> None:
    eye = np.eye(4)[None]
    with pytest.raises(ModelError, match=r"origins must have shape \(n, 4, 4\)"):
        SerialChain(np.eye(3)[None], [(0, 0, 1)])
    with pytest.raises(ModelError, match=r"axes must have shape \(1, 3\)"):
        SerialChain(eye, [(0, 0, 1), (0, 1, 0)])
    with pytest.raises(ModelError, match=r"tip must have shape \(3,\)"):
        SerialChain(eye, [(0, 0, 1)], tip=(0, 0))
    with pytest.raises(ModelError, match="finite"):
        SerialChain(eye, [(0, 0, np.nan)])
    with pytest.raises(ModelError, match="non-zero"):
        SerialChain(eye, [(0, 0, 0)])
    sheared = np.eye(4)
    sheared[0, 1] = 0.5
    with pytest.raises(ModelError, match="not proper rotations"):
        SerialChain(sheared[None], [(0, 0, 1)])
    mirror = np.diag([1.0, 1.0, -1.0, 1.0])
    with pytest.raises(ModelError, match="not proper rotations"):
        SerialChain(mirror[None], [(0, 0, 1)])
    bottom = np.eye(4)
    bottom[3, 0] = 1.0
    with pytest.raises(ModelError, match=r"last row \[0, 0, 0, 1\]"):
        SerialChain(bottom[None], [(0, 0, 1)])
    with pytest.raises(ModelError, match="unique names"):
        SerialChain(np.stack([np.eye(4)] * 2), [(0, 0, 1)] * 2, joint_names=["a", "a"])


def test_check_q() -> None:
    chain = planar_two_link()
    np.testing.assert_array_equal(chain.check_q([0.1, 0.2]), [0.1, 0.2])
    assert chain.check_q(np.zeros((5, 2))).shape == (5, 2)
    with pytest.raises(DataError, match=r"shape \(2,\) or \(\.\.\., 2\); received shape \(3,\)"):
        chain.check_q([0.0, 0.0, 0.0])
    with pytest.raises(DataError, match="finite"):
        chain.check_q([0.0, np.inf])


def test_chain_stack_matches_individual_chains() -> None:
    rng = np.random.default_rng(9)
    chains = [random_chain(rng, 3) for _ in range(4)]
    stack = ChainStack(chains)
    assert stack.shape == (4, 3)
    assert stack.chains == tuple(chains)
    Q = rng.uniform(-2, 2, size=(6, 4, 3))
    F = stack.frames(Q)
    P, J = stack.tips_and_jacobians(Q)
    assert F.shape == (6, 4, 4, 4, 4)
    assert P.shape == (6, 4, 3) and J.shape == (6, 4, 3, 3)
    np.testing.assert_allclose(stack.tip_positions(Q), P)
    for i in range(6):
        for k, c in enumerate(chains):
            np.testing.assert_allclose(F[i, k], c.frames(Q[i, k]), atol=1e-14)
            np.testing.assert_allclose(J[i, k], c.jacobian(Q[i, k]), atol=1e-14)
    with pytest.raises(ModelError, match=r"equal length; received joint counts \[3, 2\]"):
        ChainStack([chains[0], random_chain(rng, 2)])
    with pytest.raises(ModelError, match="at least one chain"):
        ChainStack([])
