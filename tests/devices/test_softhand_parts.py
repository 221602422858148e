from __future__ import annotations

import numpy as np
import pytest

from handsdvi.devices.softhand import MotorParams, SensorModel, SlopeVelocityEstimator
from handsdvi.errors import DataError


def test_motor_defaults_match_seed_004() -> None:
    m = MotorParams()
    assert m.gear_ratio == 84
    assert m.max_output_torque == pytest.approx(2.0, rel=0.05)  # 2 N m holding torque
    s = SensorModel()
    assert np.degrees(s.encoder_resolution) == pytest.approx(0.0875, rel=0.01)
    for bad in ({"K_t": 0.0}, {"gear_ratio": 0.0}, {"i_max": -1.0}, {"K_t": float("nan")}):
        with pytest.raises(DataError, match="positive finite"):
            MotorParams(**bad)
    with pytest.raises(DataError, match="encoder_bits"):
        SensorModel(encoder_bits=2)


def test_slope_velocity_on_a_quantised_ramp() -> None:
    dt, step = 1e-3, 0.128  # motor-side encoder count of a 12-bit output encoder x 84
    est = SlopeVelocityEstimator(dt, window=25)
    est.reset(0.0)
    t = np.arange(3000) * dt
    q = 25.0 * t  # 25 rad/s (10 % closure per second)
    v = np.array([est.update(float(np.round(x / step) * step)) for x in q])
    assert np.mean(v[500:]) == pytest.approx(25.0, rel=0.01)
    predicted = step / np.sqrt(12) * np.sqrt(12 / (25 * (25**2 - 1))) / dt
    assert np.std(v[500:]) < 2.5 * predicted + 0.5
    assert est.delay == pytest.approx(0.012)
