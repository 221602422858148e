from __future__ import annotations

import numpy as np
import pytest

from handsdvi.control.disturbance import HandModel, identify_hand_model
from handsdvi.errors import DataError


def test_model_branches_follow_seed_004_eq_3_4() -> None:
    m = HandModel.from_physical(K_te=2e-4, n_s_close=0.2, n_s_open=0.1, D_close=1e-5, D_open=2e-5)
    q = 30.0
    assert m.torque(q, 5.0) == pytest.approx(1.2 * 2e-4 * q + 1e-5 * 5.0)
    assert m.torque(q, -5.0) == pytest.approx(0.9 * 2e-4 * q - 2e-5 * 5.0)
    # continuous through standstill: the blend sits between the branches
    assert m.torque(q, 0.0) == pytest.approx(0.5 * (1.2 + 0.9) * 2e-4 * q)
    v = np.linspace(-1, 1, 201)
    t = m.torques(np.full_like(v, q), v)
    jump = m.torque(q, 1e-9 + m.v_blend) - m.torque(q, -m.v_blend)  # what a hard switch would do
    assert np.max(np.abs(np.diff(t))) < jump / 5
    np.testing.assert_allclose(t[[0, -1]], [m.torque(q, -1.0), m.torque(q, 1.0)])
    assert m.K_te == pytest.approx(2e-4 * 1.05)
    with pytest.raises(DataError, match="K_te: expected a value > 0"):
        HandModel.from_physical(-1.0, 0.1, 0.1, 0.0, 0.0)
    with pytest.raises(DataError, match="finite"):
        HandModel(np.nan, 0, 0, 0)


def test_identification_recovers_a_known_model() -> None:
    rng = np.random.default_rng(1)
    true = HandModel.from_physical(
        K_te=3e-4, n_s_close=0.15, n_s_open=0.15, D_close=2e-5, D_open=3e-5
    )
    # quasi-static sweep: 10 % closure per second, open -> closed -> open, motor side
    q_closed, dt = 250.0, 1e-3
    t = np.arange(0, 20, dt)
    q = q_closed * np.where(t < 10, t / 10, 2 - t / 10)
    v = np.gradient(q, dt) * (1 + 0.3 * np.sin(7 * t))  # speed varies a little
    tau = true.torques(q, v) + rng.normal(0, 1e-4, t.size)
    ident = identify_hand_model(q, v, tau)
    got = ident.model
    for name in ("K_close", "K_open", "D_close", "D_open"):
        assert getattr(got, name) == pytest.approx(getattr(true, name), rel=0.05), name
    assert got.n_s == pytest.approx(0.15, rel=0.05)
    assert ident.n_close > 9000 and ident.n_open > 9000


def test_identification_rejects_bad_records() -> None:
    q = np.linspace(0, 1, 100)
    with pytest.raises(DataError, match="equal lengths"):
        identify_hand_model(q, q[:-1], q)
    with pytest.raises(DataError, match="opening branch"):
        identify_hand_model(q, np.ones(100), q)
    bad = q.copy()
    bad[3] = np.nan
    with pytest.raises(DataError, match="finite"):
        identify_hand_model(bad, np.ones(100), q)
