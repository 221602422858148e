"""The simulated operator and the worn exoskeleton (issue 5, item 2)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from handsdvi.devices.masters import HEXOTRAC, HGlove
from handsdvi.errors import DataError
from handsdvi.humans.operator import (
    Q_OPEN,
    Q_POWER,
    Q_PRECISION,
    Grasp,
    GraspIntent,
    OperatorProfile,
    RecordedIntent,
    SimulatedOperator,
    hand_length_for_index,
    operator_roster,
    profile_for_user,
)
from handsdvi.humans.worn import WornExoskeleton


def test_roster_spans_the_hand_sizes_of_seed_001() -> None:
    users = operator_roster(7)
    idx = [u.index_length for u in users]
    assert min(idx) == pytest.approx(0.083) and max(idx) == pytest.approx(0.099)
    for u in users:
        hand = SimulatedOperator(u).hand
        lengths = hand.segment_lengths
        assert sum(lengths["index"][1:]) == pytest.approx(u.index_length)
        assert 0.093 - 0.002 <= sum(lengths["middle"][1:]) <= 0.110 + 0.002
    assert hand_length_for_index(0.0905) == pytest.approx(0.0905 / 0.505)
    # a name always gives the same operator, different names differ
    assert profile_for_user("alice") == profile_for_user("alice")
    assert profile_for_user("alice").index_length != profile_for_user("bob").index_length
    assert 0.083 <= profile_for_user("carol").index_length <= 0.099


def test_primitives_are_within_the_joint_limits() -> None:
    hand = SimulatedOperator().hand
    for q in (Q_OPEN, Q_POWER, Q_PRECISION):
        assert hand.within_limits(q).all()


def test_reach_to_grasp_closes_holds_and_opens() -> None:
    prof = OperatorProfile("a", 0.09, style_deg=0.0, repeat_deg=0.0)
    g = GraspIntent(prof, [Grasp(1.0)], 1.0, 0.5, 0.8, 0.2)
    assert g.duration == pytest.approx(2.5)
    np.testing.assert_allclose(g(0.0), Q_OPEN)
    np.testing.assert_allclose(g(1.2), Q_POWER, atol=1e-12)
    np.testing.assert_allclose(g(2.4), Q_OPEN, atol=1e-12)
    assert 0 < g.closure(0.5)[1] < 1 and g.closure(0.5)[1] == pytest.approx(0.5)


def test_finger_impedance_moves_the_finger_under_a_force() -> None:
    op = SimulatedOperator(OperatorProfile("a", 0.09, style_deg=0.0))
    q0 = np.array(Q_OPEN)
    op.reset(q0)
    F = np.zeros(9)
    F[5] = 2.0  # 2 N dorsally on the index fingertip (operator frame z)
    X0 = op.fingertips()
    for _ in range(500):
        op.step(1e-3, q0, F)
    dX = op.fingertips() - X0
    assert dX[5] > 0.005  # the index tip moved dorsally by several mm
    assert np.abs(dX[[2, 8]]).max() < 1e-9  # thumb and middle did not move
    for _ in range(500):  # released: back to the intended posture
        op.step(1e-3, q0)
    np.testing.assert_allclose(op.fingertips(), X0, atol=2e-4)


@pytest.mark.parametrize("master", [HGlove, HEXOTRAC], ids=["hglove", "hexotrac"])
def test_worn_master_follows_every_operator(master: type) -> None:
    for prof in operator_roster(7):
        op = SimulatedOperator(prof)
        worn = WornExoskeleton(master(), op)
        worn.settle()
        g = GraspIntent(prof, [Grasp(1.0, 0.0), Grasp(1.0, 1.0), Grasp(0.6, 0.5, 0.5)])
        worst = 0.0
        for k in range(0, round(g.duration / 2e-3)):
            op.step(2e-3, g(2e-3 * k))
            worst = max(worst, worn.sync())
        assert worst < 0.006, (prof.name, worst)
        X = worn.master.read().X
        assert np.linalg.norm(X - op.fingertips()) < 0.01


def test_recorded_intent_interpolates_and_validates() -> None:
    t = np.array([0.0, 1.0, 2.0])
    q = np.stack([Q_OPEN, Q_POWER, Q_OPEN])
    r = RecordedIntent(t, q)
    np.testing.assert_allclose(r(0.5), 0.5 * (Q_OPEN + Q_POWER))
    np.testing.assert_allclose(r(5.0), Q_OPEN)
    with pytest.raises(DataError, match="increase"):
        RecordedIntent([0.0, 0.0, 1.0], q)
    bad = q.copy()
    bad[1, 3] = math.nan
    with pytest.raises(DataError, match="finite"):
        RecordedIntent(t, bad)
    with pytest.raises(DataError, match="expected t"):
        RecordedIntent(t, q[:, :5])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"index_length": 9.0}, "index_length"),
        ({"index_length": math.nan}, "index_length"),
        ({"style_deg": -1.0}, "style_deg"),
        ({"stiffness_scale": 0.0}, "stiffness_scale"),
    ],
)
def test_bad_profiles_are_refused(kwargs: dict, match: str) -> None:
    with pytest.raises(DataError, match=match):
        OperatorProfile("x", **kwargs)


def test_bad_grasps_are_refused() -> None:
    with pytest.raises(DataError, match="closure"):
        Grasp(1.5)
    with pytest.raises(DataError, match="spread"):
        Grasp(0.5, 0.0, 2.0)
    with pytest.raises(DataError, match="at least one"):
        GraspIntent(OperatorProfile(), [])
    with pytest.raises(DataError, match="user"):
        profile_for_user("  ")
