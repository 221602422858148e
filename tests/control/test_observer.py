from __future__ import annotations

import numpy as np
import pytest

from handsdvi.control.disturbance import HandModel
from handsdvi.control.observer import InteractionTorqueObserver
from handsdvi.errors import DataError

MODEL = HandModel.from_physical(K_te=2e-4, n_s_close=0.1, n_s_open=0.1, D_close=1e-5, D_open=1e-5)
K_T, J = 0.0115, 5e-6


def _plant(tau_int: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Motor driven by a smooth current, obeying J q'' = K_t cur - tau_model - tau_int exactly."""
    n = tau_int.size
    t = np.arange(n) * dt
    q = 100 * (1 - np.cos(2 * np.pi * 0.25 * t))  # motor angle (rad)
    v = np.gradient(q, dt)
    a = np.gradient(v, dt)
    cur = (J * a + MODEL.torques(q, v) + tau_int) / K_T
    return q, v, cur


@pytest.mark.parametrize("kind", ["iir", "fir"])
def test_observer_tracks_a_step_of_interaction_torque(kind: str) -> None:
    dt = 1e-3
    n = 4000
    tau = np.where(np.arange(n) > 1500, 3e-3, 0.0)
    q, v, cur = _plant(tau, dt)
    obs = InteractionTorqueObserver(K_T, J, MODEL, dt, kind=kind, cutoff=30.0, window=100)
    est = np.array([obs.update(cur[k], q[k], v[k]) for k in range(n)])
    settle = int(5 * obs.delay / dt) + 1600
    np.testing.assert_allclose(est[settle:], 3e-3, atol=1e-4)
    assert np.max(np.abs(est[200:1500])) < 1e-4  # free motion: model and inertia cancelled
    # delay: the estimate crosses half the step about one delay after the step
    k_half = 1500 + int(np.argmax(est[1500:] > 1.5e-3))
    expected = obs.delay if kind == "fir" else np.log(2) / 30.0
    assert (k_half - 1500) * dt == pytest.approx(expected, abs=3e-3)


@pytest.mark.parametrize("kind", ["iir", "fir"])
def test_observer_noise_gain(kind: str) -> None:
    rng = np.random.default_rng(0)
    obs = InteractionTorqueObserver(K_T, 0.0, HandModel(0, 0, 0, 0), 1e-3, kind=kind)
    sigma = 0.02  # A rms current noise
    est = np.array([obs.update(rng.normal(0, sigma), 0.0, 0.0) for _ in range(20000)])
    measured = np.var(est[1000:]) / (K_T * sigma) ** 2
    assert measured == pytest.approx(obs.noise_gain, rel=0.15)


def test_observer_validates() -> None:
    with pytest.raises(DataError, match="K_tn"):
        InteractionTorqueObserver(0.0, J, MODEL)
    with pytest.raises(DataError, match="kind"):
        InteractionTorqueObserver(K_T, J, MODEL, kind="kalman")  # type: ignore[arg-type]
    with pytest.raises(DataError, match="window"):
        InteractionTorqueObserver(K_T, J, MODEL, kind="fir", window=0)
