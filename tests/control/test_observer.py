from __future__ import annotations

import numpy as np
import pytest

from handsdvi.control.disturbance import HandModel
from handsdvi.control.observer import InteractionTorqueObserver
from handsdvi.errors import DataError

MODEL = HandModel.from_physical(K_te=2e-4, n_s_close=0.1, n_s_open=0.1, D_close=1e-5, D_open=1e-5)
K_T, J = 0.0115, 5e-6


def _plant(
    tau_int: np.ndarray, dt: float, tension: bool = False
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Motor obeying J q'' = K_t I - tau_model - g tau_int exactly (g: friction on tension)."""
    n = tau_int.size
    t = np.arange(n) * dt
    q = 100 * (1 - np.cos(2 * np.pi * 0.25 * t))  # motor angle (rad)
    v = np.gradient(q, dt)
    a = np.gradient(v, dt)
    g = np.where(v > 0, MODEL.K_close, MODEL.K_open) / MODEL.K_te if tension else 1.0
    cur = (J * a + MODEL.torques(q, v) + g * tau_int) / K_T
    return q, v, cur


@pytest.mark.parametrize("tension", [False, True])
@pytest.mark.parametrize("kind", ["iir", "fir"])
def test_observer_tracks_a_step_of_interaction_torque(kind: str, tension: bool) -> None:
    dt = 1e-3
    n = 4000
    tau = np.where(np.arange(n) > 1500, 3e-3, 0.0)
    q, v, cur = _plant(tau, dt, tension)
    obs = InteractionTorqueObserver(
        K_T, J, MODEL, dt, kind=kind, cutoff=30.0, window=100, tension_friction=tension
    )
    est = np.array([obs.update(cur[k], q[k], v[k]) for k in range(n)])
    settle = int(5 * obs.delay / dt) + 1600
    # at a reversal of motion dry friction may take any value in its band: the observer only
    # reports what exceeds the band there (HandModel.interaction), so skip +-0.15 s around it
    moving = np.abs(np.arange(n) - 2000) > 150
    np.testing.assert_allclose(est[settle:][moving[settle:]], 3e-3, atol=1e-4)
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
