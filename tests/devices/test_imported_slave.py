"""Issue 18: any imported servo hand as a Slave (synergies inherited through ``auto``)."""

from __future__ import annotations

import numpy as np
import pytest

from handsdvi.devices.base import Slave
from handsdvi.devices.hands import open_hand
from handsdvi.devices.hands.scene import fixed_hand_scene
from handsdvi.devices.hands.slave import ImportedHandSlave
from handsdvi.devices.hands.synergy_drive import HandSynergies
from handsdvi.devices.objects import ObjectSpec
from handsdvi.devices.registry import check_slave, make_slave, slave_sensing
from handsdvi.errors import DataError, ModelError


def test_a_named_hand_is_a_slave_that_closes_along_its_first_synergy() -> None:
    s = make_slave("allegro-right")
    assert isinstance(s, Slave) and s.k == 1 and s.coordinates == ("closure",)
    assert s.dt == pytest.approx(1e-3) and s.power_scale.shape == (1,)
    start = float(s.sigma()[0])
    for _ in range(1500):
        s.command(np.array([0.6]))
        s.step()
    assert float(s.sigma_ref[0]) == pytest.approx(0.6)  # rate-limited to 2/s, then there
    assert float(s.sigma()[0]) == pytest.approx(0.6, abs=0.03) and start < 0.05
    assert abs(float(s.z_int()[0])) < 0.05 * 0.05 / float(s.z_scale[0])  # free air: no contact
    assert not s.contact() and s.state()[5] == 0.0


def test_two_synergies_and_the_second_moves_the_hand() -> None:
    h = open_hand("leap-right")
    syn = HandSynergies(h, k=2)
    assert syn.names == ("closure", "precision") and syn.E.shape == (h.n_actuators, 2)
    a0, a1 = np.empty(h.n_actuators), np.empty(h.n_actuators)
    syn.actuators(np.array([0.5, 0.2]), a0)
    syn.actuators(np.array([0.5, 0.8]), a1)
    assert np.linalg.norm(a1 - a0) > 0.05
    u = np.empty(2)
    np.testing.assert_allclose(syn.coordinates(a0, u), [0.5, 0.2], atol=0.05)


def test_bad_commands_trip_or_refuse_and_nan_holds_then_opens() -> None:
    s = make_slave("leap-right")
    with pytest.raises(DataError, match=r"expected 1 synergy coordinates \('closure',\), got"):
        s.command(np.array([0.5, 0.5]))
    for _ in range(400):
        s.command(np.array([0.8]))
        s.step()
    held = float(s.sigma_ref[0])
    s.command(np.array([np.nan]))
    for _ in range(300):  # within the 0.5 s hold
        s.step()
    assert s.supervisor.state.value == "hold" and "non-finite" in s.supervisor.reason
    assert float(s.sigma_ref[0]) == pytest.approx(held)
    for _ in range(2500):  # then it opens over 2 s
        s.step()
    assert s.supervisor.state.value == "opened" and float(s.sigma()[0]) < 0.1
    s.rearm()
    assert s.supervisor.state.value == "run"


def test_a_ball_is_felt_by_the_observer_as_the_simulator_has_it() -> None:
    s = make_slave("schunk-svh-right", obj=ObjectSpec("sphere", (0.04,), name="ball"))
    est, true = [], []
    for i in range(2500):
        s.command(np.array([min(1.0, i / 1200)]))
        s.step()
        est.append(float(s.z_int()[0]))
        true.append(float(s.z_int_true()[0]))
    assert s.in_contact() and s.contact()  # type: ignore[attr-defined]
    assert est[-1] > 0 and est[-1] == pytest.approx(true[-1], rel=0.05)  # static: the same


def test_hands_the_slave_cannot_drive_are_refused_with_a_reason() -> None:
    with pytest.raises(ModelError, match="expected position servos"):
        h = open_hand("softhand")
        ImportedHandSlave(h, fixed_hand_scene(h))
    with pytest.raises(DataError, match="fixed ball"):
        make_slave("allegro-right", obj=ObjectSpec("box", (0.02, 0.02, 0.02)))
    with pytest.raises(DataError, match="--hand: expected one of"):
        check_slave("no-such-hand")
    assert slave_sensing("pneumatic")[0] == 2 and slave_sensing("leap-right")[0] == 1


def test_the_period_is_1_ms_of_whole_mujoco_steps() -> None:
    h = open_hand("leap-right")
    for step, n in ((1e-3, 1), (4e-4, 3)):
        m = fixed_hand_scene(h, timestep=step)
        s = ImportedHandSlave(h, m)
        assert s.dt == 1e-3 and m.opt.timestep == pytest.approx(1e-3 / n)
        t0 = s.data.time
        s.step()
        assert s.data.time - t0 == pytest.approx(1e-3)
