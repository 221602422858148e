"""Fault injection on the link between real stations: the hand follows, or goes safe."""

from __future__ import annotations

import pytest

pytest.importorskip("mujoco")

from reliability_helpers import pair, run

from handsdvi.runtime.link import Faults


@pytest.mark.parametrize(
    "faults",
    [
        Faults(delay=0.02, jitter=0.01, seed=1),  # 20-30 ms, reordered
        Faults(loss=0.2, seed=2),
        Faults(duplicate=0.2, corrupt=0.1, seed=3),
        Faults(delay=0.01, jitter=0.005, loss=0.2, duplicate=0.1, corrupt=0.05, seed=4),
    ],
    ids=["delay-jitter", "loss20", "dup-corrupt", "all"],
)
def test_the_hand_follows_through_faults(faults: Faults) -> None:
    clock, _, _, master, slave = pair(faults)
    run(clock, [master, slave], 0, 1.6)
    u_cmd = master.side.port.u_cmd
    assert u_cmd > 0.5  # the operator closed
    assert master.u_s == pytest.approx(u_cmd, abs=0.1)  # and the hand with it
    assert not slave.events and not master.events  # no safe state for these faults
    rep = slave.report()
    if faults.loss:
        assert rep["channel"]["loss_ratio"] == pytest.approx(faults.loss, abs=0.05)
    if faults.corrupt:
        assert sum(rep["rejected"].values()) > 0
    if faults.jitter:
        assert rep["channel"]["reordered"] > 0


def test_a_stalled_master_sends_the_hand_to_its_safe_state() -> None:
    """The master's process stalls 150 ms (a pause, a swap): the slave holds, then opens."""
    clock, _, _, master, slave = pair()
    k = run(clock, [master, slave], 0, 1.2)
    k = run(clock, [slave], k, 0.15)
    (ev,) = slave.events
    assert "watchdog" in ev["reason"] and 50.0 <= ev["reaction_ms"] <= 52.0
    closure = slave.hand.closure_ref
    run(clock, [master, slave], k, 1.0)  # the master is back: the slave stays safe (latched)
    assert slave.supervisor.state.value in ("hold", "open")
    assert "WATCHDOG" in slave.report()["faults"]["current"]
    assert slave.hand.closure_ref == closure  # its commands were not applied
