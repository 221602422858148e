"""The device line in synergy coordinates (issue 18, item 2): one-motor hands as a Slave."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("mujoco")

from handsdvi.devices.base import Slave
from handsdvi.devices.softhand.rig import make_rig
from handsdvi.errors import DataError
from handsdvi.runtime.link import InProcessLink
from handsdvi.runtime.loop import SimulatedClock
from handsdvi.runtime.stations import SlaveStation


def test_the_simulated_softhand_is_a_one_coordinate_slave() -> None:
    rig = make_rig()
    assert isinstance(rig, Slave)
    assert (rig.k, rig.coordinates) == (1, ("closure",))
    assert rig.power_scale.shape == (1,) and rig.power_scale[0] == pytest.approx(rig.q_closed)
    sigma = rig.sigma()
    for _ in range(300):  # close to 0.3 through the interface
        rig.command(np.array([0.3]))
        rig.step()
    assert rig.sigma() is sigma  # the same view every period: nothing allocated
    assert rig.sigma_ref[0] == pytest.approx(0.3) and rig.sigma()[0] == pytest.approx(0.3, abs=0.05)
    assert rig.z_int().shape == (1,) and np.isfinite(rig.z_int()[0])
    rig.command(np.array([1.7]))  # clamped by the adapter
    assert rig.sigma_ref[0] == 1.0


class _TwoSynergies(Slave):
    """A slave of two coordinates (the pneumatic hand's, seed 003), enough for the refusal."""

    k = 2  # type: ignore[assignment]
    coordinates = ("sigma_1", "sigma_2")  # type: ignore[assignment]
    dt = 1e-3  # type: ignore[assignment]
    power_scale = sigma_ref = np.ones(2)  # type: ignore[assignment]
    supervisor = None  # type: ignore[assignment]

    def command(self, sigma: np.ndarray) -> None: ...
    def step(self) -> None: ...
    def sigma(self) -> np.ndarray: return np.zeros(2)  # fmt: skip

    def z_int(self) -> np.ndarray: return np.zeros(2)  # fmt: skip

    def saturated(self) -> bool: return False  # fmt: skip

    def rearm(self) -> None: ...
    def state(self) -> tuple[float, ...]: return ()  # fmt: skip


def test_the_station_says_which_slaves_it_drives() -> None:
    """Any k the wire has room for (issue 18): two synergies are driven, nine refused."""
    clock = SimulatedClock()
    _, b = InProcessLink.pair(clock)
    assert SlaveStation(b, clock, hand=_TwoSynergies(), passivity="off").hand.k == 2
    nine = _TwoSynergies()
    nine.k = 9  # type: ignore[misc]
    _, b2 = InProcessLink.pair(clock)
    with pytest.raises(DataError, match=r"expected 1..8 synergy coordinates .* got k = 9"):
        SlaveStation(b2, clock, hand=nine)
