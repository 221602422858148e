"""The pneumatic hand of seed 003 as a two-coordinate Slave (devices/pneumatic/slave.py)."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("mujoco")

from handsdvi.control.safety import SafetyState
from handsdvi.devices.base import Slave
from handsdvi.devices.objects import ObjectSpec
from handsdvi.devices.pneumatic.actuation import pressures
from handsdvi.devices.pneumatic.mujoco.sim import PING_PONG, TRIPOD_PLACEMENT, PneumaticHandSim
from handsdvi.devices.pneumatic.slave import (
    FIRM_TORQUE,
    PneumaticSlave,
    PneumaticSynergies,
    firm_grasp_z,
    make_pneumatic_slave,
)
from handsdvi.devices.pneumatic.synergies import PAPER_MEAN_DEG
from handsdvi.errors import DataError

BALL = ObjectSpec("sphere", (0.020,), fixed=True, name="ball")  # 40 mm, before index and middle


def _state(hand: PneumaticSlave) -> SafetyState:
    return hand.supervisor.state


def _run(hand: PneumaticSlave, ref: tuple[float, float], n: int) -> None:
    cmd = np.array(ref)
    for _ in range(n):
        hand.command(cmd)
        hand.step()


def test_interface_basics_and_the_normalisation() -> None:
    hand = make_pneumatic_slave(seed=1)
    assert isinstance(hand, Slave)
    assert (hand.k, hand.coordinates, hand.dt) == (2, ("closure", "precision"), 1e-3)
    sigma, z = hand.sigma(), hand.z_int()
    for a in (sigma, z, hand.power_scale, hand.sigma_ref, hand.z_scale):
        assert a.shape == (2,) and np.all(np.isfinite(a))
    assert not hand.sigma_ref.flags.writeable
    np.testing.assert_allclose(sigma, 0.0, atol=0.01)  # the open hand, 0 kPa
    _run(hand, (0.3, 0.2), 5)
    assert hand.sigma() is sigma and hand.z_int() is z  # the same views: nothing reallocated
    state = hand.state()
    assert len(state) == 6 and state[0] == pytest.approx(0.3) and state[2] == 0.0
    assert state[3] == z[0] and state[4] == sigma[0] and state[5] == 0.0
    # the commanded posture: eq. 14, clipped, eq. 23 (what the regulators were given)
    syn = hand.syn
    q = np.clip(syn.posture(np.array([0.3, 0.2]), np.zeros(6)), syn.lo, syn.hi)
    np.testing.assert_allclose(hand.sim.references, pressures(q, clamp=True)[0], atol=1e-12)

    # the normalisation: 0 the open hand on both, 1 the box's top; the closure rises with every
    # actuator; the mean posture of the paper at (0.716, 0.212)
    out = np.zeros(2)
    np.testing.assert_allclose(syn.coordinates(syn.lo, out), 0.0, atol=1e-12)
    assert syn.coordinates(syn.hi, out)[0] == pytest.approx(1.0)
    assert np.all(syn.R[0] > 0)
    np.testing.assert_allclose(
        syn.coordinates(np.array(PAPER_MEAN_DEG), out), (0.716, 0.212), atol=1e-3
    )
    # the power: z_j power_scale_j = E_j . tau, so sum_j z_j ps_j dsigma_j = tau . dq
    tau = np.random.default_rng(0).normal(size=6)
    np.testing.assert_allclose((syn.E_unit.T @ tau) * syn.power_scale, syn.E.T @ tau)
    np.testing.assert_allclose(hand.power_scale, (6.71, 3.62), atol=0.01)  # rad
    with pytest.raises(DataError, match="closure"):
        PneumaticSynergies(V=-syn.V)
    # a free object is presented where the tripod's ball is, held by the assistant
    ball = make_pneumatic_slave(PING_PONG)
    np.testing.assert_allclose(ball.sim.object_position(), TRIPOD_PLACEMENT, atol=1e-9)


def test_closing_the_command_closes_the_hand() -> None:
    """Closure ramped 0 -> 0.45 in 1 s (precision 0), free space. Measured (seeds 0-3): the
    closure lags the reference by at most 0.017 on the ramp (regulators and soft joints) and,
    settled, stays within 0.015 of it (mean -0.004: the regulators' saw-tooth about their
    references; 0.002 with ideal pressures). Beyond 0.5 the thumb meets the middle finger."""
    hand = make_pneumatic_slave()
    err = []
    for k in range(1500):
        r = 0.45 * min(1.0, k / 1000)
        hand.command(np.array([r, 0.0]))
        hand.step()
        err.append(hand.sigma()[0] - r)
    e = np.abs(np.array(err))
    assert e[100:1000].max() < 0.03
    assert e[1300:].max() < 0.025
    assert abs(hand.sigma()[1]) < 0.03 and not hand.saturated()
    assert not hand.contact()
    _run(hand, (0.0, 0.0), 1500)  # and opens again (the thumb-palm pad stays opposed)
    assert hand.sigma()[0] < 0.03
    _run(hand, (1.0, 1.0), 5)
    assert hand.saturated()  # the box's corner: angles clipped, 80 kPa


def test_a_nan_command_holds_then_opens_and_rearm_restarts() -> None:
    hand = make_pneumatic_slave()
    _run(hand, (0.4, 0.1), 800)
    held = hand.sigma().copy()
    _run(hand, (np.nan, 0.1), 1)  # not an error: the supervisor trips
    sup = hand.supervisor
    assert _state(hand) is SafetyState.HOLD and "non-finite" in sup.reason
    _run(hand, (0.9, 0.9), 480)  # ignored while tripped: the hand holds
    assert _state(hand) is SafetyState.HOLD
    np.testing.assert_allclose(hand.sigma_ref, (0.4, 0.1))
    np.testing.assert_allclose(hand.sigma(), held, atol=0.02)
    _run(hand, (0.9, 0.9), 1000)  # opening: the reference ramps to (0, 0) over 2 s
    assert _state(hand) is SafetyState.OPEN and 0.0 < hand.sigma_ref[0] < 0.4
    _run(hand, (0.9, 0.9), 2000)
    assert _state(hand) is SafetyState.OPENED
    np.testing.assert_allclose(hand.sigma_ref, 0.0)
    assert hand.sigma()[0] < 0.05 and hand.state()[5] == 3.0
    hand.rearm()
    assert _state(hand) is SafetyState.RUN
    np.testing.assert_allclose(hand.sigma_ref, np.clip(hand.sigma(), 0, 1))


def test_bad_input_and_failed_sensors() -> None:
    hand = make_pneumatic_slave()
    for bad in (np.zeros(3), np.zeros((2, 1)), [0.1]):
        with pytest.raises(DataError, match=r"expected 2 synergy coordinates.*got shape"):
            hand.command(bad)  # type: ignore[arg-type]
    hand.bending_offset[3] = np.nan  # the middle finger's bending sensor fails
    _run(hand, (0.2, 0.0), 3)  # never raises
    assert not np.all(np.isfinite(hand.sigma())) and not np.all(np.isfinite(hand.z_int()))
    assert _state(hand) is SafetyState.HOLD and "measurement" in hand.supervisor.reason
    hand.bending_offset[3] = 0.0
    hand.pressure_offset[0] = np.inf  # a pressure sensor: the coordinates stay good
    hand.rearm()
    _run(hand, (0.2, 0.0), 3)
    assert np.all(np.isfinite(hand.sigma())) and not np.all(np.isfinite(hand.z_int()))
    assert _state(hand) is SafetyState.HOLD


def test_z_int_on_a_grasped_ball_against_the_truth() -> None:
    """A 40 mm ball fixed at the tripod's placement; the closure ramped 0 -> 1 in 1.5 s, held
    1 s, opened in 1 s (precision 0). Over the samples in contact (the truth non-zero), NRMSE =
    RMS error / range of the truth: measured 3.6-3.7 % (closure) and 2.9-3.0 % (precision) with
    the default sensor noise (0.2 kPa, 0.3 deg; seeds 0-3), 5.3 % and 4.5 % of the truth's RMS;
    the static law (timeconst=0) 5.9 % and 2.7 %."""
    hand = PneumaticSlave(PneumaticHandSim(BALL, placement=TRIPOD_PLACEMENT))
    n = 3700
    z, zt, touch = np.zeros((n, 2)), np.zeros((n, 2)), np.zeros(n, dtype=bool)
    for k in range(n):
        t = k * 1e-3
        r = min(1.0, t / 1.5) if t < 2.5 else max(0.0, 1.0 - (t - 2.5))
        hand.command(np.array([r, 0.0]))
        hand.step()
        z[k], zt[k], touch[k] = hand.z_int(), hand.z_int_true(), hand.contact()
    on = np.any(np.abs(zt) > 1e-6, axis=1)
    assert on.sum() > 2000
    rms = np.sqrt(np.mean((z[on] - zt[on]) ** 2, axis=0))
    nrmse = rms / np.ptp(zt[on], axis=0)
    assert np.all(nrmse <= 0.15), nrmse
    assert np.all(zt[2000:2400] > 0.01) and np.all(z[2000:2400] > 0.01)  # squeezing: > 0
    assert touch[2000:2400].all() and not touch[:150].any()
    # the firm grasp behind z_scale
    z_firm = firm_grasp_z()
    np.testing.assert_allclose(z_firm, (0.0188, 0.0516), rtol=0.05)  # N m
    np.testing.assert_allclose(hand.z_scale * z_firm, FIRM_TORQUE)
