from __future__ import annotations

import warnings

import numpy as np
import pytest
from _grasp_helpers import spread_contacts

from handsdvi.errors import DataError, HandsDviWarning
from handsdvi.grasp import (
    Contact,
    contact_on_segment,
    contact_points_moved,
    grasp_matrix,
    hand_jacobian,
    internal_force_basis,
    skew,
)
from handsdvi.kinematics import ParadigmaticHand

FINGERS = ("thumb", "index", "middle", "ring", "little")


def test_three_hard_fingers_give_a_rank_6_grasp_matrix_with_3_internal_forces() -> None:
    cs = spread_contacts(3)
    G = grasp_matrix(cs, np.zeros(3))
    assert G.shape == (6, 9)
    assert np.linalg.matrix_rank(G) == 6
    assert internal_force_basis(G).shape == (9, 3)


@pytest.mark.parametrize(("n", "kind", "d"), [(2, "soft", 8), (4, "pcwf", 12), (2, "complete", 12)])
def test_dimensions_follow_the_contact_types(n: int, kind: str, d: int) -> None:
    kw = {"mu_torsion": 0.01} if kind == "soft" else {}
    cs = [Contact("index", 3, c.point, c.normal, type=kind, **kw) for c in spread_contacts(n)]  # type: ignore[arg-type]
    G = grasp_matrix(cs, np.zeros(3))
    assert G.shape == (6, d)
    # theory: two soft fingers -> rank 6 (the torsions resist the rotation about their line),
    # two complete contacts -> rank 6, four hard fingers -> rank 6
    assert np.linalg.matrix_rank(G) == 6
    assert internal_force_basis(G).shape[1] == d - 6


def test_two_hard_fingers_cannot_resist_a_torque_about_their_line() -> None:
    cs = [
        Contact("index", 3, [0.02, 0, 0], [-1, 0, 0]),
        Contact("thumb", 3, [-0.02, 0, 0], [1, 0, 0]),
    ]
    G = grasp_matrix(cs, np.zeros(3))
    assert np.linalg.matrix_rank(G) == 5
    # the missing direction is the moment about x
    _, _, Vt = np.linalg.svd(G.T)
    assert abs(Vt[-1] @ [0, 0, 0, 1, 0, 0]) == pytest.approx(1.0)


def test_grasp_matrix_columns_are_force_and_moment_about_the_centre(
    rng: np.random.Generator,
) -> None:
    o = rng.normal(size=3)
    cs = spread_contacts(3)
    soft = Contact("index", 2, [0.1, 0.2, 0.3], [0, 1, 0], type="soft", mu_torsion=0.01)
    full = Contact("index", 2, [0.1, 0.2, 0.3], [0, 1, 0], type="complete")
    G = grasp_matrix([*cs, soft, full], o)
    lam = rng.normal(size=G.shape[1])
    f, m = np.zeros(3), np.zeros(3)
    for i, c in enumerate(cs):
        fi = lam[3 * i : 3 * i + 3]
        f += fi
        m += np.cross(c.point - o, fi)
    fs, ms = lam[9:12], lam[12] * soft.normal
    fc, mc = lam[13:16], lam[16:19]
    f += fs + fc
    m += np.cross(soft.point - o, fs) + ms + np.cross(full.point - o, fc) + mc
    assert np.allclose(G @ lam, np.concatenate([f, m]))


def test_grasp_matrix_transpose_gives_the_contact_point_velocities(
    rng: np.random.Generator,
) -> None:
    o = rng.normal(size=3)
    cs = spread_contacts(4)
    G = grasp_matrix(cs, o)
    v, w = rng.normal(size=3), rng.normal(size=3)
    vel = G.T @ np.concatenate([v, w])
    for i, c in enumerate(cs):
        assert np.allclose(vel[3 * i : 3 * i + 3], v + np.cross(w, c.point - o))


def test_skew() -> None:
    a, b = np.array([1.0, 2.0, 3.0]), np.array([-1.0, 0.5, 2.0])
    assert np.allclose(skew(a) @ b, np.cross(a, b))


def test_grasp_matrix_validates() -> None:
    with pytest.raises(DataError, match="at least one"):
        grasp_matrix([], np.zeros(3))
    with pytest.raises(DataError, match="center"):
        grasp_matrix(spread_contacts(3), [0, 0])
    with pytest.raises(DataError, match="Contact"):
        grasp_matrix(["index"], np.zeros(3))  # type: ignore[list-item]


def _random_contacts(
    hand: ParadigmaticHand, q: np.ndarray, rng: np.random.Generator
) -> list[Contact]:
    cs = []
    for finger in FINGERS:
        for seg in (1, 2, 3):
            cs.append(
                contact_on_segment(
                    hand, q, finger, seg, t=rng.uniform(0.1, 0.9), roll=rng.uniform(-1, 1)
                )
            )
    return cs


@pytest.mark.parametrize("variant", ["20dof", "15dof"])
def test_hand_jacobian_matches_finite_differences(variant: str, rng: np.random.Generator) -> None:
    hand = ParadigmaticHand(0.18, variant=variant)  # type: ignore[arg-type]
    lo, hi = hand.limits.T
    for _ in range(3):
        q = rng.uniform(lo + 0.2, hi - 0.2)
        cs = _random_contacts(hand, q, rng)
        J = hand_jacobian(hand, q, cs, check=False)
        assert J.shape == (3 * len(cs), hand.n_joints)
        h = 1e-6
        Jfd = np.zeros_like(J)
        for j in range(hand.n_joints):
            dq = np.zeros(hand.n_joints)
            dq[j] = h
            Jfd[:, j] = (
                contact_points_moved(hand, q, cs, q + dq)
                - contact_points_moved(hand, q, cs, q - dq)
            ).ravel() / (2 * h)
        assert np.allclose(J, Jfd, atol=1e-8)


def test_jacobian_rows_depend_only_on_the_finger_joints_up_to_the_segment(
    rng: np.random.Generator,
) -> None:
    hand = ParadigmaticHand()
    q = rng.uniform(*hand.limits.T)
    cs = _random_contacts(hand, q, rng)
    J = hand_jacobian(hand, q, cs, check=False)
    for i, c in enumerate(cs):
        k = FINGERS.index(c.finger)
        rows = J[3 * i : 3 * i + 3]
        allowed = np.zeros(20, dtype=bool)
        allowed[4 * k : 4 * k + c.segment_index + 1] = True
        assert np.all(rows[:, ~allowed] == 0.0)
        assert np.all(np.linalg.norm(rows[:, allowed], axis=0) > 0)


def test_rotational_rows_of_soft_and_complete_contacts_match_finite_differences(
    rng: np.random.Generator,
) -> None:
    hand = ParadigmaticHand()
    q = rng.uniform(*hand.limits.T)
    base = contact_on_segment(hand, q, "middle", 3, t=0.6, roll=0.3)
    soft = Contact("middle", 3, base.point, base.normal, type="soft", mu_torsion=0.01)
    full = Contact("middle", 3, base.point, base.normal, type="complete")
    J = hand_jacobian(hand, q, [soft, full], check=False)
    assert J.shape == (10, 20)
    h = 1e-6
    for j in (8, 9, 10, 11):
        dq = np.zeros(20)
        dq[j] = h
        Rp = hand.segment_frames(q + dq)["middle"][3, :3, :3]
        Rm = hand.segment_frames(q - dq)["middle"][3, :3, :3]
        Wx = (Rp - Rm) / (2 * h) @ hand.segment_frames(q)["middle"][3, :3, :3].T
        omega = np.array([Wx[2, 1], Wx[0, 2], Wx[1, 0]])
        assert J[3, j] == pytest.approx(base.normal @ omega, abs=1e-8)
        assert np.allclose(J[7:10, j], omega, atol=1e-8)
    assert np.allclose(J[:3], J[4:7])


def test_palm_contacts_have_zero_jacobian_rows() -> None:
    hand = ParadigmaticHand()
    J = hand_jacobian(hand, np.full(20, 0.3), [Contact("palm", 0, [0.05, 0, 0.01], [0, 0, 1])])
    assert J.shape == (3, 20) and not J.any()


def test_power_balance_tau_is_j_transpose_lambda(rng: np.random.Generator) -> None:
    hand = ParadigmaticHand()
    q = rng.uniform(*hand.limits.T)
    cs = _random_contacts(hand, q, rng)
    J = hand_jacobian(hand, q, cs, check=False)
    lam, qdot = rng.normal(size=J.shape[0]), rng.normal(size=20)
    assert (J.T @ lam) @ qdot == pytest.approx(lam @ (J @ qdot))


def test_a_straight_finger_is_reported_as_singular() -> None:
    hand = ParadigmaticHand()
    q = np.zeros(20)
    c = contact_on_segment(hand, q, "index", 3, radius=0.0)  # on the bone axis
    with pytest.warns(HandsDviWarning, match="singular configuration"):
        hand_jacobian(hand, q, [c])


def test_a_flexed_finger_gives_no_warning() -> None:
    hand = ParadigmaticHand()
    q = np.full(20, 0.5)
    c = contact_on_segment(hand, q, "index", 3)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        hand_jacobian(hand, q, [c])


def test_a_contact_far_from_its_link_is_reported() -> None:
    hand = ParadigmaticHand()
    q = np.full(20, 0.5)
    far = Contact("index", 3, [0.0, -0.2, 0.0], [0, 0, 1])
    with pytest.warns(HandsDviWarning, match="mm from the axis of its segment"):
        hand_jacobian(hand, q, [far])


def test_hand_jacobian_validates_the_posture() -> None:
    hand = ParadigmaticHand()
    c = contact_on_segment(hand, np.full(20, 0.5), "index", 3)
    with pytest.raises(DataError, match="shape"):
        hand_jacobian(hand, np.zeros(3), [c])
    with pytest.raises(DataError, match="finite"):
        hand_jacobian(hand, np.full(20, np.nan), [c])
