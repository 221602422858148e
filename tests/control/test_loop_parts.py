from __future__ import annotations

import math

import numpy as np
import pytest

from handsdvi.control.contact import ContactDetector, estimate_grasp_stiffness
from handsdvi.control.disturbance import HandModel
from handsdvi.control.pi import PIPositionController
from handsdvi.control.safety import SafetyState, SafetySupervisor
from handsdvi.control.softhand_loop import SoftHandMotorLoop
from handsdvi.errors import DataError


def test_pi_saturates_without_windup() -> None:
    pi = PIPositionController(kp=0.1, ki=5.0, dt=1e-3, i_max=1.0)
    for _ in range(5000):  # blocked: huge error for 5 s
        assert pi.update(100.0, 0.0) == 1.0
    assert pi.saturated
    integral_blocked = pi.integral
    assert abs(integral_blocked) < 1.0 + 1e-9  # integrator stayed bounded
    # once the error reverses the output leaves saturation at once
    assert pi.update(0.0, 20.0) < 0.0
    with pytest.raises(DataError, match="kp"):
        PIPositionController(-1.0, 0.0, 1e-3, 1.0)
    with pytest.raises(DataError, match="i_max"):
        PIPositionController(1.0, 0.0, 1e-3, 0.0)


def test_supervisor_holds_then_opens_slowly_and_latches() -> None:
    sup = SafetySupervisor(dt=1e-3, i_max=2.0, hold_time=0.5, open_time=2.0)
    assert sup.filter(5.0) == 2.0  # clamped
    assert sup.filter(1.5) == 1.5
    sup.trip("non-finite measurement")
    out = np.array([sup.filter(3.0) for _ in range(3000)])
    assert np.all(out[:499] == 1.5)  # hold
    ramp = out[500:2499]
    assert np.all(np.diff(ramp) < 0) and ramp[0] < 1.5 and ramp[-1] > 0  # slow, monotonic
    assert np.all(out[2500:] == 0.0) and sup.state is SafetyState.OPENED
    sup.trip("another")
    assert sup.reason == "non-finite measurement" and sup.trips == 1
    assert sup.filter(float("nan")) == 0.0
    sup.reset()
    assert sup.state is SafetyState.RUN
    assert sup.filter(float("nan")) == 0.0 and sup.state is SafetyState.HOLD


def test_motor_loop_never_passes_a_non_finite_value() -> None:
    loop = SoftHandMotorLoop(
        HandModel(1e-4, 1e-4, 0, 0), K_tn=0.0115, J_n=1e-6, i_max=2.0, q_max=300.0
    )
    for _ in range(100):
        c = loop.step(100.0, 50.0, 0.0, 0.5)
        assert math.isfinite(c)
    held = loop.step(100.0, float("nan"), 0.0, 0.5)
    assert loop.supervisor.reason == "non-finite measurement"
    assert math.isfinite(held)
    outs = [loop.step(100.0, float("nan"), float("inf"), float("nan")) for _ in range(4000)]
    assert all(math.isfinite(o) for o in outs) and outs[-1] == 0.0
    loop.reset()
    loop.step(100.0, 1000.0, 0.0, 0.0)
    assert "out of range" in loop.supervisor.reason


def test_contact_detector_hysteresis_and_debounce() -> None:
    det = ContactDetector(on=1.0, off=0.5, min_steps=3)
    seq = [0.0, 1.2, 0.0, 1.2, 1.2, 1.2, 0.8, 0.6, 0.4, 0.8]
    got = [det.update(x) for x in seq]
    assert got == [False, False, False, False, False, True, True, True, False, False]
    with pytest.raises(DataError, match="off < on"):
        ContactDetector(on=1.0, off=1.0)


def test_grasp_stiffness_slope() -> None:
    q = np.linspace(0, 10, 1001)
    qc = 4.0
    tau = np.where(q > qc, 0.3 * (q - qc), 0.0)
    contact = tau > 0.05
    est = estimate_grasp_stiffness(q, tau, contact, q_dot=np.ones_like(q))
    assert est.stiffness == pytest.approx(0.3, rel=1e-6)
    assert est.r2 > 0.999
    with pytest.raises(DataError, match="no contact"):
        estimate_grasp_stiffness(q, tau, np.zeros_like(contact))
