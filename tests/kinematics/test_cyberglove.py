from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from handsdvi._shared import shared_dir
from handsdvi.errors import DataError
from handsdvi.kinematics import (
    CYBERGLOVE_DROPPED,
    CYBERGLOVE_JOINTS,
    CYBERGLOVE_OFFSET,
    CYBERGLOVE_SOURCE,
    CYBERGLOVE_TO_PARADIGMATIC,
    FINGER_NAMES,
    JOINT_NAMES_20,
    ParadigmaticHand,
    cyberglove_to_paradigmatic,
)

EXPECTED_GLOVE = (
    "T_Rot T_MCP T_IP T_ABD I_MCP I_PIP I_DIP I_ABD M_MCP M_PIP M_DIP M_ABD "
    "R_MCP R_PIP R_DIP R_ABD L_MCP L_PIP L_DIP L_ABD PA W_Pitch W_Yaw"
).split()

# Paradigmatic joint -> (glove joint, sign), written out independently of the module.
EXPECTED_MAP = {
    "T_ROT": ("T_Rot", -1),
    "T_ABD": ("T_ABD", 1),
    "T_MCP": ("T_MCP", -1),
    "T_IP": ("T_IP", -1),
    "I_ABD": ("I_ABD", 1),
    "I_MCP": ("I_MCP", -1),
    "I_PIP": ("I_PIP", -1),
    "I_DIP": ("I_DIP", -1),
    "M_ABD": ("M_ABD", 1),
    "M_MCP": ("M_MCP", -1),
    "M_PIP": ("M_PIP", -1),
    "M_DIP": ("M_DIP", -1),
    "R_ABD": ("R_ABD", -1),
    "R_MCP": ("R_MCP", -1),
    "R_PIP": ("R_PIP", -1),
    "R_DIP": ("R_DIP", -1),
    "L_ABD": ("L_ABD", -1),
    "L_MCP": ("L_MCP", -1),
    "L_PIP": ("L_PIP", -1),
    "L_DIP": ("L_DIP", -1),
}

WEST_HOGAN = Path("data") / "west_hogan_2024" / "X_R2G_bySubject.mat"


def test_glove_joint_names() -> None:
    assert CYBERGLOVE_JOINTS == tuple(EXPECTED_GLOVE)
    assert len(CYBERGLOVE_JOINTS) == 23
    assert CYBERGLOVE_DROPPED == ("PA", "W_Pitch", "W_Yaw")


def test_map_shape_and_structure() -> None:
    M = CYBERGLOVE_TO_PARADIGMATIC
    assert M.shape == (20, 23)
    assert CYBERGLOVE_OFFSET.shape == (20,)
    assert np.all(np.count_nonzero(M, axis=1) == 1)
    assert set(np.unique(M[M != 0])) <= {-1.0, 1.0}
    for name in CYBERGLOVE_DROPPED:
        assert np.all(M[:, CYBERGLOVE_JOINTS.index(name)] == 0.0)
    # Each kept glove joint feeds exactly one paradigmatic joint.
    kept = [j for j, n in enumerate(CYBERGLOVE_JOINTS) if n not in CYBERGLOVE_DROPPED]
    assert np.all(np.count_nonzero(M[:, kept], axis=0) == 1)
    with pytest.raises(ValueError):
        M[0, 0] = 2.0


@pytest.mark.parametrize("target", JOINT_NAMES_20)
def test_each_glove_joint_maps_to_its_target(target: str) -> None:
    glove, sign = EXPECTED_MAP[target]
    assert CYBERGLOVE_SOURCE[target] == (glove, float(sign))
    x = np.zeros(23)
    x[CYBERGLOVE_JOINTS.index(glove)] = 0.4
    q = cyberglove_to_paradigmatic(x)
    expected = np.zeros(20)
    expected[JOINT_NAMES_20.index(target)] = sign * 0.4
    np.testing.assert_allclose(q, expected + CYBERGLOVE_OFFSET)


def test_dropped_joints_do_not_move_the_hand() -> None:
    x = np.zeros(23)
    for name in CYBERGLOVE_DROPPED:
        x[CYBERGLOVE_JOINTS.index(name)] = 0.7
    np.testing.assert_array_equal(cyberglove_to_paradigmatic(x), CYBERGLOVE_OFFSET)


def test_batches_and_bad_shapes() -> None:
    rng = np.random.default_rng(8)
    X = rng.normal(size=(6, 23))
    Q = cyberglove_to_paradigmatic(X)
    assert Q.shape == (6, 20)
    for i in range(6):
        np.testing.assert_allclose(Q[i], cyberglove_to_paradigmatic(X[i]))
    np.testing.assert_allclose(Q, X @ CYBERGLOVE_TO_PARADIGMATIC.T + CYBERGLOVE_OFFSET)
    with pytest.raises(DataError, match=r"shape \(23,\) or \(N, 23\).*received shape \(22,\)"):
        cyberglove_to_paradigmatic(np.zeros(22))
    with pytest.raises(DataError, match="transposed"):
        cyberglove_to_paradigmatic(np.zeros((23, 5)))
    with pytest.raises(DataError, match=r"received shape \(2, 3, 23\)"):
        cyberglove_to_paradigmatic(np.zeros((2, 3, 23)))


def test_glove_flexion_closes_the_model_hand() -> None:
    """The glove reads flexion negative; the mapped hand must curl towards the palm."""
    hand = ParadigmaticHand()
    x = np.zeros(23)
    for f in "IMRL":
        for j in ("MCP", "PIP", "DIP"):
            x[CYBERGLOVE_JOINTS.index(f"{f}_{j}")] = -0.6
    tips = hand.fingertips(cyberglove_to_paradigmatic(x))
    assert np.all(tips[1:, 2] > 0.03)


@pytest.mark.shared
def test_west_hogan_postures_are_plausible() -> None:
    root = shared_dir()
    if root is None or not (root / WEST_HOGAN).is_file():
        pytest.skip(f"../shared/data not found: needs {WEST_HOGAN} (set HANDSDVI_SHARED)")
    from scipy.io import loadmat

    X = loadmat(root / WEST_HOGAN)["X_R2G_bySubject"]  # (4000, 23, 7)
    assert X.shape == (4000, 23, 7)
    X23 = np.transpose(X, (2, 0, 1)).reshape(-1, 23)
    Q = cyberglove_to_paradigmatic(X23)  # (28000, 20)
    hand = ParadigmaticHand(0.19)
    inside = hand.within_limits(Q)
    # Measured: 95.0 % of the joint values and 43.0 % of the postures are inside the limits;
    # the rest are glove MCP / thumb-rotation readings beyond physiological ranges.
    assert inside.mean() > 0.93
    assert inside.all(axis=1).mean() > 0.40
    # Grasps flex the fingers (positive, model convention) and oppose the thumb.
    med = np.median(Q, axis=0)
    for f in "IMRL":
        assert med[JOINT_NAMES_20.index(f"{f}_MCP")] > np.radians(30)
        assert med[JOINT_NAMES_20.index(f"{f}_PIP")] > np.radians(20)
    assert med[JOINT_NAMES_20.index("T_ROT")] > np.radians(45)
    # Fingertips sit on the palm side, and no in-limit posture puts a finger through the palm.
    tips = hand.fingertips(Q)  # (28000, 5, 3)
    assert np.all(np.median(tips[:, :, 2], axis=0) > 0.03)
    frames = hand.segment_frames(Q[inside.all(axis=1)])
    for k, f in enumerate(FINGER_NAMES[1:], start=1):
        P = frames[f][:, 2:, :3, 3]  # PIP, DIP and tip, (N, 3, 3)
        over_palm = (P[..., 0] > 0.0) & (P[..., 0] < hand.base_positions[k, 0])
        assert not np.any(over_palm & (P[..., 2] < -1e-3)), f
