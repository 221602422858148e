from __future__ import annotations

import numpy as np
import pytest

from handsdvi.errors import DataError
from handsdvi.kinematics import JOINT_NAMES_20, ParadigmaticHand
from handsdvi.mocap import HandGeometry, MarkerModel, forward_fill, geometric_angles, marker_layout

J = {n: i for i, n in enumerate(JOINT_NAMES_20)}


def postures(n: int, seed: int) -> np.ndarray:
    lim = ParadigmaticHand().limits
    return np.random.default_rng(seed).uniform(lim[:, 0], lim[:, 1], size=(n, 20))


@pytest.mark.parametrize(("name", "offset"), [("phalanges", 0.04), ("joints", 0.0)])
def test_constructions_are_exact_on_bone_parallel_markers(name: str, offset: float) -> None:
    """Every joint, the whole range (MCP past 90 deg, hyperextension, T_ROT < 0), seed 003
    eq. 16-18 with signs: exact when each marker pair is parallel to its bone."""
    layout = marker_layout(name, offset)
    Q = postures(300, 0)
    assert (Q[:, J["I_MCP"]] > np.radians(90)).any() and (Q[:, J["T_ROT"]] < 0).any()
    A = geometric_angles(layout, MarkerModel(HandGeometry.nominal(), layout).positions(Q))
    assert np.degrees(np.abs(A - Q)).max() < 1e-8


def test_skin_knuckle_markers_lag_the_bones() -> None:
    """Seed 003's chord error: knuckle markers over flexed joints read less flexion."""
    layout = marker_layout("joints")  # 0.04 L above the bones
    q = np.zeros(20)
    for f in "IMRL":
        q[J[f"{f}_MCP"]], q[J[f"{f}_PIP"]] = np.radians(45), np.radians(60)
    A = geometric_angles(layout, MarkerModel(HandGeometry.nominal(), layout).positions(q))
    for f in "IMRL":
        lag = np.degrees(q[J[f"{f}_MCP"]] - A[J[f"{f}_MCP"]])
        assert 0.3 < lag < 4.0  # e(45 deg) = atan2(h (1 - cos), l + h sin): 1-3 deg
        assert abs(A[J[f"{f}_ABD"]]) < 1e-9  # abduction does not enter


def test_hidden_markers_hold_the_last_value() -> None:
    layout = marker_layout("phalanges")
    model = MarkerModel(HandGeometry.nominal(), layout)
    t = np.linspace(0, 1, 20)
    Q = np.zeros((20, 20))
    Q[:, J["I_PIP"]] = Q[:, J["I_DIP"]] = t
    Q[:, J["M_PIP"]] = t
    X = model.positions(Q)
    X[5:10, layout.index("I_M1")] = np.nan  # the index middle phalanx: PIP and DIP lost
    A = geometric_angles(layout, X)
    assert np.allclose(A[5:10, J["I_PIP"]], Q[4, J["I_PIP"]])
    assert np.allclose(A[5:10, J["I_DIP"]], Q[4, J["I_DIP"]])
    assert np.allclose(A[:, J["M_PIP"]], Q[:, J["M_PIP"]])  # other fingers unaffected
    assert np.allclose(A[10:, J["I_PIP"]], Q[10:, J["I_PIP"]])
    raw = geometric_angles(layout, X, hold=False)
    assert np.isnan(raw[5:10, J["I_PIP"]]).all() and np.isfinite(raw[5:10, J["I_MCP"]]).all()


def test_forward_fill() -> None:
    a = np.array([[np.nan, 1.0], [2.0, np.nan], [np.nan, np.nan], [4.0, 5.0]])
    assert np.array_equal(forward_fill(a), [[2, 1], [2, 1], [2, 1], [4, 5]])
    assert np.array_equal(forward_fill(a, initial=0.0)[0], [0, 1])
    assert np.array_equal(forward_fill(np.full((2, 1), np.nan)), [[0], [0]])


def test_geometric_bad_shape() -> None:
    with pytest.raises(DataError, match=r"\(N, 36, 3\)"):
        geometric_angles(marker_layout("phalanges"), np.zeros((3, 29, 3)))
