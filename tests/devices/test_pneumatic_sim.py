"""The pneumatic hand of seed 003 in MuJoCo (issue 8, item 3): model, regulators, tripod."""

from __future__ import annotations

import itertools
import math
import tracemalloc

import numpy as np
import pytest

pytest.importorskip("mujoco")

import mujoco

from handsdvi.devices.objects import ObjectSpec
from handsdvi.devices.pneumatic import (
    IAD_DEG,
    JOINT_NAMES,
    MODELS,
    P_MAX,
    angles,
    joints_from_actuators,
    staged_schedule,
)
from handsdvi.devices.pneumatic.kinematics import ACTUATOR_OF_JOINT, DEFAULT_SHARES
from handsdvi.devices.pneumatic.mujoco.model import (
    ABDUCTION_JOINT_NAMES,
    MOUNT_HEIGHT,
    PneumaticHandParams,
    pneumatic_hand_mjcf,
)
from handsdvi.devices.pneumatic.mujoco.sim import (
    PING_PONG,
    TRIPOD_KPA,
    TRIPOD_PLACEMENT,
    PneumaticHandSim,
    hold_test,
)
from handsdvi.devices.pneumatic.regulator import PressureRegulator, RegulatorParams
from handsdvi.errors import DataError, ModelError

FREE = PneumaticHandParams(self_contact=False)  # the characterisation bench: nothing in the way


def test_model_names_and_size() -> None:
    m = mujoco.MjModel.from_xml_string(pneumatic_hand_mjcf())
    for name in (*JOINT_NAMES, *ABDUCTION_JOINT_NAMES):
        assert m.joint(name).id >= 0
    assert m.nu == 6 and m.ntendon == 6
    # §2.1: 90 mm wide, 190 mm from the wrist with the fingers (straight: all joints at 0)
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)
    palm = m.geom("palm")
    assert 2 * palm.size[1] == pytest.approx(0.090)
    assert d.site("middle_tip").xpos[0] == pytest.approx(0.190, abs=1e-9)
    # the abduction joints are passive: no actuator acts on them
    assert np.all(m.actuator_trntype == mujoco.mjtTrn.mjTRN_TENDON)


def test_calibration_is_exact_by_construction() -> None:
    p = PneumaticHandParams()
    a = list(ACTUATOR_OF_JOINT)
    w = np.asarray(DEFAULT_SHARES)
    # k_j w_j = K_i: one torque per actuator; rest angles spread by the shares
    np.testing.assert_allclose(p.joint_stiffness * w, p.gain[a], rtol=1e-12)
    np.testing.assert_allclose(np.degrees(p.rest_angles), np.asarray(IAD_DEG)[a] * w, rtol=1e-12)
    # the gains give the chosen torque at 80 kPa
    q80 = np.radians(angles(np.full(6, P_MAX)) - np.asarray(IAD_DEG))
    np.testing.assert_allclose(p.gain * q80, p.torque_at_pmax, rtol=1e-12)


def test_rest_shape_has_the_initial_angle_deviations() -> None:
    sim = PneumaticHandSim(params=FREE)
    sim.run(0.3)
    np.testing.assert_allclose(sim.actuator_angles(), IAD_DEG, atol=1e-6)
    np.testing.assert_allclose(sim.joint_angles(), joints_from_actuators(IAD_DEG), atol=1e-6)


@pytest.mark.parametrize("p", [0.0, 20.0, 40.0, 60.0, 80.0])
def test_free_bending_follows_the_pressure_angle_curves(p: float) -> None:
    # Static free bending at a held pressure (ideal source: the mechanics alone). Linear joint
    # springs make the equilibrium exact (pneumatic_model docstring); what is left after 1 s is
    # the settling of a 20 ms joint time constant, far below the 0.05 deg asserted (the brief
    # allowed 1-2 deg; the measured error is below 1e-3 deg).
    sim = PneumaticHandSim(params=FREE, regulated=False)
    sim.set_pressure_references(np.full(6, p))
    sim.run(1.0)
    expected = angles(np.full(6, p))
    np.testing.assert_allclose(sim.actuator_angles(), expected, atol=0.05)
    # the bending is spread over the joints by the shares (MCP = PIP, DIP = 2/3 PIP)
    np.testing.assert_allclose(sim.joint_angles(), joints_from_actuators(expected), atol=0.05)
    np.testing.assert_allclose(sim.abduction_angles(), 0.0, atol=1e-6)


@pytest.mark.parametrize("p", [20.0, 60.0])
def test_free_bending_with_the_regulators_in_the_loop(p: float) -> None:
    sim = PneumaticHandSim(params=FREE)
    sim.set_pressure_references(np.full(6, p))
    sim.run(0.5)
    n = 1000
    q, pr = np.empty((n, 6)), np.empty((n, 6))
    for k in range(n):
        sim.step()
        q[k], pr[k] = sim.actuator_angles(), sim.pressures
    # the mean bending is the curve at the mean (regulated) pressure ...
    at_mean = [MODELS[i].angle(float(pr[:, i].mean())) for i in range(6)]
    np.testing.assert_allclose(q.mean(axis=0), at_mean, atol=0.5)
    # ... which the regulator keeps within 1 kPa of the reference: the curve's slope times that
    # (fingers 1.9-4 deg/kPa at 20-60 kPa) bounds the error against the reference
    assert np.all(np.abs(pr.mean(axis=0) - p) < 1.0)
    assert np.all(np.abs(q.mean(axis=0) - angles(np.full(6, p))) < 3.0)


def _step_response(ref: float, p0: float = 0.0, n: int = 1500) -> np.ndarray:
    reg = PressureRegulator(p0=p0)
    reg.set_reference(np.full(6, ref))
    return np.array([reg.step()[0] for _ in range(n)])


@pytest.mark.parametrize(("p0", "ref"), [(0.0, 41.2), (0.0, 73.7), (80.0, 20.0), (0.0, 5.0)])
def test_regulator_tracks_a_step_within_its_ripple(p0: float, ref: float) -> None:
    P = _step_response(ref, p0)
    tail = P[500:]  # after 0.5 s
    ripple = float(tail.max() - tail.min())
    assert 1.0 <= ripple <= 5.0  # "a few kPa" (Fig. 14(b)); measured 1.7-3.0 kPa
    assert abs(float(tail.mean()) - ref) < 1.0
    # settled: the last sample outside the steady band (its min..max, +-0.25 kPa)
    outside = np.nonzero((tail.min() - 0.25 > P) | (tail.max() + 0.25 < P))[0]
    t_settle = (int(outside[-1]) + 1) * 1e-3 if outside.size else 0.0
    assert t_settle < 0.3  # measured 8-70 ms


def test_regulator_parameters_and_allocation_free_step() -> None:
    rp = RegulatorParams()
    assert 0.03 <= rp.tau <= 0.08  # 53 ms from 80 LPM, 60 mL, 120 kPa supply
    reg = PressureRegulator(rp)
    reg.set_reference(np.array(TRIPOD_KPA))
    for _ in range(100):
        reg.step()
    tracemalloc.start()
    for _ in range(2000):
        reg.step()
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert peak < 2048  # no arrays: a few Python scalars at most
    with pytest.raises(ValueError, match="read-only"):
        reg.pressure[0] = 1.0


def test_regulator_with_a_valve_delay_chatters() -> None:
    # the limit cycle of the module docstring: a 1 ms valve delay makes the valves chatter
    reg = PressureRegulator(RegulatorParams(valve_delay=0.001, deadband=1.0))
    reg.set_reference(np.full(6, 41.2))
    P = np.array([reg.step()[0] for _ in range(3000)])[1000:]
    spectrum = np.abs(np.fft.rfft(P - P.mean()))
    f = np.fft.rfftfreq(P.size, 1e-3)[1 + int(np.argmax(spectrum[1:]))]
    assert f > 20.0 and P.max() - P.min() > 2.5


def test_tripod_schedule_runs_in_stages_and_bends_the_hand() -> None:
    sim = PneumaticHandSim()
    run = sim.run_schedule(staged_schedule(TRIPOD_KPA), 1.6)  # delays 0.3 / 0.5 s (§4.3)
    assert run.q.shape == (1600, 6) and run.t[-1] == pytest.approx(1.6)
    q = run.q
    rest = np.asarray(IAD_DEG)
    # stage 1 (0-0.3 s): only the thumb-palm connection moves
    np.testing.assert_allclose(q[249, 1:], rest[1:], atol=0.5)
    assert q[249, 0] > rest[0] + 10.0
    # stage 2 (0.3-0.8 s): the fingers flex, the thumb waits
    assert abs(q[749, 1] - rest[1]) < 0.5
    assert np.all(q[749, 2:] > rest[2:] + 30.0)
    # stage 3: the thumb flexes; the final shape follows the curves within the ripple's reach
    final = q[-300:].mean(axis=0)
    np.testing.assert_allclose(final, angles(TRIPOD_KPA), atol=3.0)
    assert np.all(np.abs(run.p[-300:].mean(axis=0) - TRIPOD_KPA) < 1.0)


@pytest.mark.parametrize("mount", ["horizontal", "vertical"])
def test_ping_pong_ball_held_10_s_in_a_tripod(mount: str) -> None:
    r = hold_test(staged_schedule(TRIPOD_KPA), PING_PONG, TRIPOD_PLACEMENT, 10.0, mount=mount)
    assert r.held, r
    assert r.time_held == 10.0
    assert r.max_displacement < 0.010  # settles ~7 mm into the soft grasp, then stays
    assert r.contacts >= 3  # thumb, index and middle


def test_object_is_presented_and_released() -> None:
    sim = PneumaticHandSim(PING_PONG, placement=TRIPOD_PLACEMENT)
    np.testing.assert_allclose(sim.object_position(), TRIPOD_PLACEMENT, atol=1e-9)
    sim.run(0.2)  # the assistant holds it still
    np.testing.assert_allclose(sim.object_position(), TRIPOD_PLACEMENT, atol=1e-4)
    sim.release_object()
    sim.run(0.2)  # the open hand does not hold it: it drops onto the palm (mount palm up)
    assert sim.object_position()[2] < TRIPOD_PLACEMENT[2] - 0.02
    sim.reset()  # presented again
    np.testing.assert_allclose(sim.object_position(), TRIPOD_PLACEMENT, atol=1e-9)
    vertical = PneumaticHandSim(PING_PONG, mount="vertical", placement=TRIPOD_PLACEMENT)
    z = vertical.data.geom_xpos[vertical.model.geom("object").id][2]
    assert z == pytest.approx(MOUNT_HEIGHT + TRIPOD_PLACEMENT[0])  # palm x is world up


def test_abduction_is_passive_and_stiffens_with_pressure() -> None:
    p = PneumaticHandParams()
    sim = PneumaticHandSim(params=p, regulated=False)
    sim.set_pressure_references([0, 0, 80.0, 0, 0, 0])
    sim.step()
    k = sim.model.jnt_stiffness
    assert k[sim.model.joint("index_abd").id] == pytest.approx(3.0 * p.abduction_stiffness)
    assert k[sim.model.joint("middle_abd").id] == pytest.approx(p.abduction_stiffness)


def test_bad_inputs_are_refused() -> None:
    sim = PneumaticHandSim()
    for bad in ([90.0, 0, 0, 0, 0, 0], [math.nan, 0, 0, 0, 0, 0], [-1.0, 0, 0, 0, 0, 0]):
        with pytest.raises(DataError, match="0..80 kPa"):
            sim.set_pressure_references(bad)
    with pytest.raises(DataError, match="shape"):
        sim.set_pressure_references([10.0] * 5)
    with pytest.raises(DataError, match="0..80 kPa"):
        PressureRegulator().set_reference(np.full(6, 90.0))
    with pytest.raises(DataError, match="supply"):
        RegulatorParams(supply=50.0)
    with pytest.raises(DataError, match="whole number"):
        RegulatorParams(valve_delay=0.0015)
    with pytest.raises(DataError, match="mount"):
        PneumaticHandSim(mount="diagonal")
    with pytest.raises(DataError, match="placement"):
        PneumaticHandSim(PING_PONG)
    with pytest.raises(DataError, match="fixed"):
        hold_test(staged_schedule(TRIPOD_KPA), ObjectSpec("sphere", (0.02,)), TRIPOD_PLACEMENT)
    with pytest.raises(ModelError, match="no free"):
        sim.release_object()
    with pytest.raises(ModelError, match="intersects"):
        PneumaticHandSim(PING_PONG, placement=(0.05, 0.0, 0.015))
    with pytest.raises(DataError, match="torque_at_pmax"):
        PneumaticHandParams(torque_at_pmax=(0.1,) * 5)


@pytest.mark.slow
@pytest.mark.parametrize("mount", ["horizontal", "vertical"])
def test_tripod_hold_tolerates_placement_errors(mount: str) -> None:
    # the assistant's placement off by up to 4 mm along each palm axis (27 placements)
    sch = staged_schedule(TRIPOD_KPA)
    held = [
        hold_test(sch, PING_PONG, np.add(TRIPOD_PLACEMENT, d), 10.0, mount=mount).held
        for d in itertools.product((-0.004, 0.0, 0.004), repeat=3)
    ]
    assert sum(held) >= 24, held
