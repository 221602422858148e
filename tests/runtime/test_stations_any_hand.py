"""Issue 18: the stations drive any slave through the device line, its k coordinates on the wire."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("mujoco")

from handsdvi.devices.registry import make_slave
from handsdvi.humans.calibration import calibrate_operator
from handsdvi.humans.operator import Grasp, GraspIntent, OperatorProfile
from handsdvi.runtime.link import Faults, InProcessLink
from handsdvi.runtime.loop import SimulatedClock
from handsdvi.runtime.stations import MasterStation, SlaveStation
from handsdvi.synergy.calibration import Calibration
from handsdvi.teleop.bilateral import MasterSide

PROFILE = OperatorProfile("tester", 0.09)
DT = 1e-3


@pytest.fixture(scope="module")
def cal() -> Calibration:
    return calibrate_operator(PROFILE, "simplified", "hglove")


def _run(hand: str, cal: Calibration, k_master: int, seconds: float = 1.2):  # type: ignore[no-untyped-def]
    clock = SimulatedClock()
    a, b = InProcessLink.pair(clock, Faults(delay=0.002))
    intent = GraspIntent(PROFILE, [Grasp(0.9)], t_close=0.6, t_hold=1.0)
    side = MasterSide(cal, PROFILE, "impedance", "hglove", k=k_master)
    side.settle(intent(0.0))
    master = MasterStation(a, clock, side, intent)
    slave = SlaveStation(b, clock, hand=make_slave(hand))
    for k in range(round(seconds / DT)):
        master.step(k, k * DT)
        slave.step(k, k * DT)
        clock.advance(DT)
    return master, slave


@pytest.mark.parametrize(("hand", "k"), [("leap-right", 1), ("pneumatic", 2)])
def test_a_slave_of_any_hand_follows_the_operator(hand: str, k: int, cal: Calibration) -> None:
    master, slave = _run(hand, cal, k)
    assert slave.started and not slave.events and not master.events
    assert slave.hand.k == k
    u = master.side.port.u
    assert u[0] > 0.5 and u.shape == (k,)
    # the master hears the slave's k coordinates and renders its interaction
    assert master._u_s.shape == (k,)
    # LEAP follows within 0.15; the pneumatic hand's fingers meet each other before closing
    # fully (its free-space closure tops out near 0.8, and the operator's second synergy
    # moves the thumb): it closes, well behind
    assert master.u_s > (u[0] - 0.15 if hand == "leap-right" else 0.5 * u[0])
    assert np.all(np.isfinite(master.side.F_des))
    assert slave.report()["channel"]["loss_ratio"] == 0.0


def test_a_master_built_for_another_k_refuses_the_slaves_states(cal: Calibration) -> None:
    master, _ = _run("pneumatic", cal, 1, seconds=0.3)
    rej = master.report()["rejected"]
    assert sum(rej.values()) > 100  # every state refused, counted by class
    assert "expected k = 1" in str(master.report()["rejected_first"])
    assert not np.any(master.side.F_des)  # nothing heard, nothing rendered
