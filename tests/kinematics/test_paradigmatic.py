from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from handsdvi.errors import DataError
from handsdvi.kinematics import (
    BUCHHOLZ_RATIOS,
    DIP_PIP_RATIO,
    FINGER_NAMES,
    JOINT_NAMES_15,
    JOINT_NAMES_20,
    ParadigmaticHand,
)

RTOL = 1e-6
ATOL = 1e-10
VARIANTS = ("20dof", "15dof")

EXPECTED_20 = (
    "T_ROT T_ABD T_MCP T_IP I_ABD I_MCP I_PIP I_DIP M_ABD M_MCP M_PIP M_DIP "
    "R_ABD R_MCP R_PIP R_DIP L_ABD L_MCP L_PIP L_DIP"
).split()
EXPECTED_15 = (
    "T_ROT T_ABD T_MCP T_IP I_ABD I_MCP I_PIP M_MCP M_PIP R_ABD R_MCP R_PIP L_ABD L_MCP L_PIP"
).split()


def random_postures(hand: ParadigmaticHand, rng: np.random.Generator, k: int) -> np.ndarray:
    lo, hi = hand.limits[:, 0], hand.limits[:, 1]
    return rng.uniform(lo, hi, size=(k, hand.n_joints))


def fd_jacobian(f, q: np.ndarray, h: float = 1e-6) -> np.ndarray:
    cols = []
    for i in range(q.size):
        dq = np.zeros_like(q)
        dq[i] = h
        cols.append((f(q + dq) - f(q - dq)) / (2 * h))
    return np.stack(cols, axis=-1)


def test_joint_names_and_sizes() -> None:
    h20 = ParadigmaticHand()
    h15 = ParadigmaticHand(variant="15dof")
    assert h20.joint_names == tuple(EXPECTED_20) == JOINT_NAMES_20
    assert h15.joint_names == tuple(EXPECTED_15) == JOINT_NAMES_15
    assert (h20.n_joints, h15.n_joints) == (20, 15)
    assert h20.finger_names == FINGER_NAMES == ("thumb", "index", "middle", "ring", "little")
    assert h20.limits.shape == (20, 2)
    assert h15.limits.shape == (15, 2)
    assert np.all(h20.limits[:, 0] < h20.limits[:, 1])
    assert np.all(h20.limits[:, 0] <= 0.0) and np.all(h20.limits[:, 1] > 0.0)
    for j, name in enumerate(h15.joint_names):
        np.testing.assert_array_equal(h15.limits[j], h20.limits[h20.joint_index(name)])
    assert h20.joint_index("M_ABD") == 8
    with pytest.raises(DataError, match="no joint 'M_ABD' in the 15dof hand"):
        h15.joint_index("M_ABD")


def test_value_semantics() -> None:
    a, b = ParadigmaticHand(0.19), ParadigmaticHand(0.19)
    assert a == b and hash(a) == hash(b)
    assert a != ParadigmaticHand(0.2)
    assert a != ParadigmaticHand(0.19, "15dof")
    with pytest.raises(dataclasses.FrozenInstanceError):
        a.hand_length = 0.2  # type: ignore[misc]
    with pytest.raises(ValueError):
        a.limits[0, 0] = 0.0
    assert isinstance(ParadigmaticHand(np.float32(0.2)).hand_length, float)
    assert "hand_length=0.19" in repr(a)


@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize(
    "fingers", [FINGER_NAMES, ("thumb", "index", "middle"), ("little", "thumb"), "ring"]
)
def test_jacobian_matches_central_differences(variant: str, fingers) -> None:
    rng = np.random.default_rng(42)
    hand = ParadigmaticHand(0.19, variant)  # type: ignore[arg-type]
    for q in random_postures(hand, rng, 6):
        J = hand.jacobian(q, fingers)
        m = 1 if isinstance(fingers, str) else len(fingers)
        assert J.shape == (3 * m, hand.n_joints)
        J_fd = fd_jacobian(lambda x: hand.fingertip_vector(x, fingers), q)
        np.testing.assert_allclose(J, J_fd, rtol=RTOL, atol=ATOL)


def test_jacobian_is_zero_for_joints_of_other_fingers() -> None:
    hand = ParadigmaticHand()
    q = random_postures(hand, np.random.default_rng(3), 1)[0]
    J = hand.jacobian(q, ("index",))
    own = [hand.joint_index(n) for n in ("I_ABD", "I_MCP", "I_PIP", "I_DIP")]
    others = [j for j in range(20) if j not in own]
    assert np.all(J[:, others] == 0.0)
    assert np.all(np.linalg.norm(J[:, own], axis=0) > 1e-3)


def test_15dof_coupling() -> None:
    h15 = ParadigmaticHand(variant="15dof")
    h20 = ParadigmaticHand()
    C = h15.coupling
    assert C.shape == (20, 15)
    np.testing.assert_array_equal(h20.coupling, np.eye(20))
    rng = np.random.default_rng(4)
    for q15 in random_postures(h15, rng, 5):
        q20 = h15.expand(q15)
        np.testing.assert_allclose(q20, C @ q15)
        for f in "IMRL":
            pip = q15[h15.joint_index(f"{f}_PIP")]
            assert q20[h20.joint_index(f"{f}_DIP")] == pytest.approx(DIP_PIP_RATIO * pip)
            assert q20[h20.joint_index(f"{f}_PIP")] == pytest.approx(pip)
        assert q20[h20.joint_index("M_ABD")] == 0.0
        for name in h15.joint_names:
            assert q20[h20.joint_index(name)] == q15[h15.joint_index(name)]
        np.testing.assert_allclose(h15.fingertips(q15), h20.fingertips(q20), atol=1e-15)
        np.testing.assert_allclose(
            h15.jacobian(q15, FINGER_NAMES), h20.jacobian(q20, FINGER_NAMES) @ C, atol=1e-15
        )
    assert DIP_PIP_RATIO == pytest.approx(2.0 / 3.0)


def test_segment_lengths_scale_linearly_with_hand_length() -> None:
    a, b = ParadigmaticHand(0.15), ParadigmaticHand(0.24)
    s = 0.24 / 0.15
    for f in FINGER_NAMES:
        np.testing.assert_allclose(a.segment_lengths[f], np.multiply(BUCHHOLZ_RATIOS[f], 0.15))
        np.testing.assert_allclose(b.segment_lengths[f], np.multiply(a.segment_lengths[f], s))
    np.testing.assert_allclose(b.base_positions, s * a.base_positions)
    q = random_postures(a, np.random.default_rng(5), 4)
    np.testing.assert_allclose(b.fingertips(q), s * a.fingertips(q), atol=1e-15)
    np.testing.assert_allclose(b.jacobian(q[0]), s * a.jacobian(q[0]), atol=1e-15)
    assert BUCHHOLZ_RATIOS["index"] == (0.374, 0.265, 0.143, 0.097)
    assert BUCHHOLZ_RATIOS["thumb"] == (0.251, 0.196, 0.158)


@pytest.mark.parametrize("variant", VARIANTS)
def test_open_hand_has_straight_fingers(variant: str) -> None:
    L = 0.19
    hand = ParadigmaticHand(L, variant)  # type: ignore[arg-type]
    q0 = np.zeros(hand.n_joints)
    frames = hand.segment_frames(q0)
    tips = hand.fingertips(q0)
    for k, f in enumerate(FINGER_NAMES):
        P = frames[f][:, :3, 3]  # joint origins then tip, (5, 3)
        lengths = hand.segment_lengths[f]
        phalanx_sum = sum(lengths[1:])
        # Thumb: frames ROT, ABD at the CMC, MCP, IP, tip. Fingers: ABD, MCP at the MCP, PIP, DIP.
        mcp = P[2] if f == "thumb" else P[1]
        assert np.linalg.norm(tips[k] - mcp) == pytest.approx(phalanx_sum, rel=1e-12)
        assert np.linalg.norm(tips[k] - P[0]) == pytest.approx(
            sum(lengths) if f == "thumb" else phalanx_sum, rel=1e-12
        )
        # Straight: every joint on one line, all in the palm plane of their base.
        d = (tips[k] - P[0]) / np.linalg.norm(tips[k] - P[0])
        for p in P[2:-1]:
            v = p - P[0]
            np.testing.assert_allclose(v - (v @ d) * d, 0.0, atol=1e-15)
        np.testing.assert_allclose(P[:, 2], P[0, 2], atol=1e-15)
        if f == "thumb":
            assert 20.0 < np.degrees(np.arctan2(d[1], d[0])) < 50.0
        else:
            assert d[0] > np.cos(np.radians(15.0))  # along +x, spread slightly
    # Middle fingertip at x = hand length; fingers fan out; thumb radial.
    np.testing.assert_allclose(tips[2], [L, 0.0, 0.0], atol=1e-15)
    y = tips[:, 1]
    assert y[0] > y[1] > y[2] > y[3] > y[4]
    np.testing.assert_allclose(hand.base_positions[1:, 2], 0.0)


@pytest.mark.parametrize("finger", ["index", "middle", "ring", "little"])
def test_flexion_curls_fingers_towards_the_palm(finger: str) -> None:
    hand = ParadigmaticHand()
    k = FINGER_NAMES.index(finger)
    letter = finger[0].upper()
    base = hand.base_positions[k]
    for joint in ("MCP", "PIP", "DIP"):
        q = np.zeros(20)
        q[hand.joint_index(f"{letter}_{joint}")] = 0.5
        tip = hand.fingertips(q)[k]
        assert tip[2] > 0.005  # palmar side
    # Full flexion: the fingertip curls back over the palm, on its palmar side.
    q = np.zeros(20)
    for joint, a in (("MCP", 90.0), ("PIP", 100.0), ("DIP", 70.0)):
        q[hand.joint_index(f"{letter}_{joint}")] = np.radians(a)
    tip = hand.fingertips(q)[k]
    assert tip[0] < base[0] and tip[2] > 0.0
    # Hyperextension lifts it to the dorsal side.
    q = np.zeros(20)
    q[hand.joint_index(f"{letter}_MCP")] = -0.3
    assert hand.fingertips(q)[k][2] < 0.0


def test_abduction_moves_away_from_the_middle_finger() -> None:
    hand = ParadigmaticHand()
    tips0 = hand.fingertips(np.zeros(20))
    for finger, direction in (("index", 1.0), ("ring", -1.0), ("little", -1.0), ("middle", 1.0)):
        k = FINGER_NAMES.index(finger)
        q = np.zeros(20)
        q[hand.joint_index(f"{finger[0].upper()}_ABD")] = 0.2
        dy = hand.fingertips(q)[k, 1] - tips0[k, 1]
        assert direction * dy > 0.005


def test_thumb_conventions() -> None:
    hand = ParadigmaticHand()
    t0 = hand.fingertips(np.zeros(20))[0]
    q = np.zeros(20)
    q[hand.joint_index("T_ROT")] = np.radians(60)
    assert hand.fingertips(q)[0][2] > t0[2] + 0.03  # opposition: in front of the palm
    q = np.zeros(20)
    q[hand.joint_index("T_ABD")] = 0.3
    t = hand.fingertips(q)[0]
    assert t[1] > t0[1] and t[0] < t0[0]  # away from the index
    for joint in ("T_MCP", "T_IP"):
        q = np.zeros(20)
        q[hand.joint_index(joint)] = 0.5
        t = hand.fingertips(q)[0]
        assert t[1] < t0[1] - 0.005  # across the palm (ulnar)
        assert t[2] > t0[2] + 0.005  # and towards the palm side


def test_fingertip_vector_order_and_batches() -> None:
    hand = ParadigmaticHand(variant="15dof")
    rng = np.random.default_rng(6)
    Q = random_postures(hand, rng, 7)
    tips = hand.fingertips(Q)
    assert tips.shape == (7, 5, 3)
    for i in range(7):
        np.testing.assert_allclose(tips[i], hand.fingertips(Q[i]), atol=1e-15)
    v = hand.fingertip_vector(Q[0], ("little", "thumb"))
    np.testing.assert_allclose(v, np.concatenate([tips[0, 4], tips[0, 0]]))
    default = hand.fingertip_vector(Q[0])
    np.testing.assert_allclose(default, tips[0, :3].ravel())
    V = hand.fingertip_vector(Q)
    assert V.shape == (7, 9)
    J = hand.jacobian(Q)
    assert J.shape == (7, 9, 15)
    np.testing.assert_allclose(J[3], hand.jacobian(Q[3]), atol=1e-15)
    np.testing.assert_allclose(hand.fingertip_vector(Q[0], "index"), tips[0, 1])


def test_segment_frames_structure() -> None:
    hand = ParadigmaticHand()
    q = random_postures(hand, np.random.default_rng(7), 1)[0]
    frames = hand.segment_frames(q)
    assert tuple(frames) == FINGER_NAMES
    tips = hand.fingertips(q)
    for k, f in enumerate(FINGER_NAMES):
        T = frames[f]
        assert T.shape == (5, 4, 4)
        np.testing.assert_allclose(T[-1, :3, 3], tips[k])
        np.testing.assert_allclose(T[0, :3, 3], hand.base_positions[k])
        R = T[:, :3, :3]
        np.testing.assert_allclose(
            np.swapaxes(R, -1, -2) @ R, np.broadcast_to(np.eye(3), R.shape), atol=1e-12
        )
        # Bones run along the local x axis of each frame.
        for i in range(1, 4):
            bone = T[i + 1, :3, 3] - T[i, :3, 3]
            np.testing.assert_allclose(np.cross(bone, T[i, :3, 0]), 0.0, atol=1e-15)
    batch = hand.segment_frames(np.stack([q, q]))
    assert batch["ring"].shape == (2, 5, 4, 4)
    assert hand.chains["index"].joint_names == ("I_ABD", "I_MCP", "I_PIP", "I_DIP")


def test_within_limits_and_clip() -> None:
    hand = ParadigmaticHand()
    lo, hi = hand.limits.T
    assert hand.within_limits((lo + hi) / 2).all()
    q = hi + 0.1
    assert not hand.within_limits(q).any()
    np.testing.assert_allclose(hand.clip(q), hi)


@pytest.mark.parametrize(
    ("value", "match"),
    [
        (0.05, r"in \[0\.1, 0\.3\] m .*received 0\.05"),
        (0.31, "received 0.31"),
        (19.0, "centimetres"),
        (190, "millimetres"),
        (float("nan"), "finite"),
        (float("inf"), "finite"),
        ("0.19", "must be a number of metres"),
        (True, "must be a number of metres"),
        (None, "must be a number of metres"),
    ],
)
def test_bad_hand_length_raises(value, match: str) -> None:
    with pytest.raises(DataError, match=match):
        ParadigmaticHand(value)


def test_bad_variant_raises() -> None:
    with pytest.raises(DataError, match="variant must be '20dof' or '15dof'; received '16dof'"):
        ParadigmaticHand(0.19, "16dof")  # type: ignore[arg-type]


def test_check_q() -> None:
    hand = ParadigmaticHand()
    q = hand.check_q([0.0] * 20)
    assert q.dtype == np.float64 and q.shape == (20,)
    with pytest.raises(DataError, match=r"shape \(20,\) .*received shape \(19,\)"):
        hand.check_q(np.zeros(19))
    with pytest.raises(DataError, match="15dof configuration"):
        hand.check_q(np.zeros(15))
    with pytest.raises(DataError, match=r"received shape \(3, 20\)"):
        hand.check_q(np.zeros((3, 20)))
    assert hand.check_q(np.zeros((3, 20)), allow_batch=True).shape == (3, 20)
    bad = np.zeros(20)
    bad[5] = np.nan
    with pytest.raises(DataError, match=r"finite.*\['I_MCP'\]"):
        hand.check_q(bad)
    with pytest.raises(ValueError, match="numeric array"):
        hand.check_q(["a"] * 20)
    h15 = ParadigmaticHand(variant="15dof")
    with pytest.raises(DataError, match=r"shape \(15,\).*20dof configuration"):
        h15.check_q(np.zeros(20))


def test_unknown_finger_raises() -> None:
    hand = ParadigmaticHand()
    with pytest.raises(DataError, match="unknown finger 'pinky'"):
        hand.fingertip_vector(np.zeros(20), ("thumb", "pinky"))
    with pytest.raises(DataError, match="at least one"):
        hand.jacobian(np.zeros(20), ())
