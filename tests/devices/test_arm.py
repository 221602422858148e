from __future__ import annotations

import math

import numpy as np
import pytest

from handsdvi.devices.hands import shared_hand_path

pytest.importorskip("mujoco")

import mujoco

from handsdvi.control.wrist import quat_conjugate, quat_multiply, rotvec_from_quat
from handsdvi.devices.arm.arm import ArmSim
from handsdvi.devices.arm.model import (
    ARM_JOINT_NAMES,
    BOX_CENTER,
    BOX_INNER,
    ArmHand,
    ArmParams,
    PickObject,
    arm_hand,
    arm_mjcf,
    attach_hand,
    build_arm_spec,
    default_objects,
)
from handsdvi.errors import DataError, ModelError
from handsdvi.studies.arm_demo import run_arm_demo


@pytest.fixture(scope="module")
def sim() -> ArmSim:
    return ArmSim()


def _angle(qa: np.ndarray, qb: np.ndarray) -> float:
    return float(np.linalg.norm(rotvec_from_quat(quat_multiply(quat_conjugate(qa), qb))))


def test_scene_compiles_with_arm_box_and_objects() -> None:
    objs = default_objects(5, seed=0)
    m = build_arm_spec(objects=objs).compile()
    names = [m.joint(i).name for i in range(m.njnt)]
    assert names[:7] == list(ARM_JOINT_NAMES)
    assert {"hand/jaw_left", "hand/jaw_right"} <= set(names)
    assert m.nu == 7 + 7 + 1 and m.neq == 1  # servos, velocity servos, grip; jaw coupling
    assert mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "hand_mount") >= 0
    lim = np.degrees(m.jnt_range[:7, 1])
    np.testing.assert_allclose(lim, [170, 120, 170, 120, 170, 120, 170])
    # the box's inside is 21 x 18 x 15 cm
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)

    def geom(name: str) -> tuple[np.ndarray, np.ndarray]:
        g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, name)
        return d.geom_xpos[g], m.geom_size[g]

    (xm, sxm), (xp, _) = geom("box_wall_xm"), geom("box_wall_xp")
    (ym, sym), (yp, _) = geom("box_wall_ym"), geom("box_wall_yp")
    (fl, sfl) = geom("box_floor")
    assert (xp[0] - xm[0]) - 2 * sxm[0] == pytest.approx(BOX_INNER[0])
    assert (yp[1] - ym[1]) - 2 * sym[1] == pytest.approx(BOX_INNER[1])
    assert (xm[2] + sxm[2]) - (fl[2] + sfl[2]) == pytest.approx(BOX_INNER[2])
    assert (xm[0] + xp[0]) / 2 == pytest.approx(BOX_CENTER[0])
    # LWR 4 link lengths: flange 0.31 + 0.40 + 0.39 + 0.078 m above the base, arm straight up
    d.qpos[:] = m.qpos0
    mujoco.mj_forward(m, d)
    s = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "flange")
    np.testing.assert_allclose(d.site_xpos[s], [0, 0, 0.31 + 0.40 + 0.39 + 0.078], atol=1e-12)


def test_any_hand_mjcf_is_grafted_at_the_mount() -> None:
    hand = """<mujoco model="probe"><compiler angle="degree"/>
      <worldbody><body name="palm"><geom type="box" size="0.03 0.03 0.01" mass="0.2"/>
        <body name="f1" pos="0 0 0.02" euler="0 90 0"><joint name="j1" axis="0 1 0"
          range="0 90"/><geom type="capsule" fromto="0 0 0 0 0 0.05" size="0.008" mass="0.02"/>
        </body></body></worldbody>
      <actuator><position name="m1" joint="j1" kp="2"/></actuator></mujoco>"""
    spec = mujoco.MjSpec.from_string(arm_mjcf())
    m = attach_hand(spec, hand, prefix="probe/").compile()
    j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "probe/j1")
    np.testing.assert_allclose(m.jnt_range[j], [0, math.pi / 2])  # the hand's degrees kept
    assert mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, "probe/m1") >= 0
    b = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "probe/palm")
    assert m.body(b).parentid[0] == mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "hand_mount")
    assert m.body_gravcomp[b] == 1.0
    # an ArmHand around it drives its actuator through the closure command
    sim = ArmSim(ArmHand("probe", hand, ("m1",), (0.0,), (1.2,), tcp=(0, 0, 0.05)))
    sim.set_closure(0.5)
    assert sim.data.ctrl[mujoco.mj_name2id(sim.model, mujoco.mjtObj.mjOBJ_ACTUATOR, "hand/m1")] == (
        pytest.approx(0.6)
    )
    two = hand.replace("</worldbody>", '<body name="extra"/></worldbody>')
    with pytest.raises(ModelError, match="exactly one root body"):
        attach_hand(mujoco.MjSpec.from_string(arm_mjcf()), two)
    with pytest.raises(ModelError, match="hand actuator"):
        ArmSim(ArmHand("probe", hand, ("nope",), (0.0,), (1.0,)))


def test_jacobian_matches_finite_differences(sim: ArmSim) -> None:
    rng = np.random.default_rng(3)
    q = sim.params.home + rng.uniform(-0.3, 0.3, 7)
    ik = sim.ik
    p0, q0 = ik.forward(q)
    ik.step(q.copy(), p0, q0, 1e-3)  # fills ik._J at q
    J = ik._J.copy()  # (6, 7)
    h = 1e-6
    for i in range(7):
        dq = np.zeros(7)
        dq[i] = h
        p1, q1 = ik.forward(q + dq)
        np.testing.assert_allclose((p1 - p0) / h, J[:3, i], atol=1e-5)
        w = rotvec_from_quat(quat_multiply(q1, quat_conjugate(q0))) / h  # world frame
        np.testing.assert_allclose(w, J[3:, i], atol=1e-5)


def test_diff_ik_reaches_random_reachable_poses(sim: ArmSim) -> None:
    rng = np.random.default_rng(0)
    lim = sim.params.limits
    home = sim.params.home
    errs = []
    for _ in range(10):
        while True:  # a reachable pose above the table: the forward kinematics of a posture
            q = np.clip(home + rng.uniform(-0.6, 0.6, 7), lim[:, 0] + 0.1, lim[:, 1] - 0.1)
            p, qq = sim.ik.forward(q)
            if p[2] > 0.2:
                break
        sim.reset()
        sim.set_target(p, qq)
        for _ in range(5):
            sim.run(500)
            qa = sim.q
            assert np.all(qa >= lim[:, 0]) and np.all(qa <= lim[:, 1])
        pa, qa4 = sim.flange_pose()
        errs.append((np.linalg.norm(pa - p), _angle(qa4, qq)))
    e = np.array(errs)
    assert e[:, 0].max() < 0.005  # 5 mm (measured < 0.1 mm)
    assert math.degrees(e[:, 1].max()) < 2.0  # 2 deg (measured < 0.01 deg)


def test_joint_limits_hold_for_an_unreachable_target(sim: ArmSim) -> None:
    sim.reset()
    p0, q0 = sim.flange_pose()
    sim.set_target(np.array([2.0, -1.5, 1.5]), q0)  # 2.8 m away: far out of reach
    lim = sim.params.limits
    margin = math.radians(sim.ik.params.limit_margin_deg)
    for _ in range(6):
        sim.run(500)
        assert np.all(np.isfinite(sim.q))
        assert np.all(sim.q_ref >= lim[:, 0] + margin - 1e-12)
        assert np.all(sim.q_ref <= lim[:, 1] - margin + 1e-12)
        assert np.all(sim.q >= lim[:, 0]) and np.all(sim.q <= lim[:, 1])
    p1, _ = sim.flange_pose()  # stretched towards it as far as the flange-down pose allows
    assert np.linalg.norm(p1 - [2.0, -1.5, 1.5]) < np.linalg.norm(p0 - [2.0, -1.5, 1.5]) - 0.2
    with pytest.raises(DataError, match="joint limits"):
        sim.reset(np.radians([0, 130, 0, 0, 0, 0, 0]))
    sim.reset()


def test_gripper_closes_symmetrically_and_grips_an_object() -> None:
    ball = PickObject("ball", "sphere", (0.03,), (0.5, 0.0), mass=0.1)
    sim = ArmSim(objects=[ball])
    _, q = sim.flange_pose()
    # TCP (0.10 m below the flange) to the ball's centre, then close and lift 15 cm
    sim.set_target_checked([0.5, 0.0, 0.13 + 0.12], q)
    sim.run(1500)
    sim.set_target_checked([0.5, 0.0, 0.13], q)
    sim.run(1500)
    np.testing.assert_allclose(sim.tcp_position(), [0.5, 0.0, 0.03], atol=2e-3)
    sim.set_closure(1.0)
    sim.run(600)

    def jaw(name: str) -> float:
        j = mujoco.mj_name2id(sim.model, mujoco.mjtObj.mjOBJ_JOINT, name)
        return float(sim.data.qpos[sim.model.jnt_qposadr[j]])

    jl, jr = jaw("hand/jaw_left"), jaw("hand/jaw_right")
    assert jl == pytest.approx(0.03, abs=2e-3) and jr == pytest.approx(jl, abs=1e-3)
    assert sim.hand_contacts(0) >= 2
    sim.set_target_checked([0.5, 0.0, 0.28], q)
    sim.run(1500)
    assert sim.object_height(0) == pytest.approx(0.18, abs=0.01)  # carried, not teleported
    with pytest.raises(DataError, match="3 finite"):
        sim.set_target_checked([0.5, math.nan, 0.2], q)


def test_unknown_hand_lists_the_available_ones() -> None:
    with pytest.raises(DataError, match="parallel-jaw"):
        arm_hand("allegro")
    with pytest.raises(DataError, match="home posture"):
        ArmParams(home_deg=(0, 125, 0, 0, 0, 0, 0))


def test_demo_places_objects_seed0() -> None:
    res = run_arm_demo("parallel-jaw", n_objects=5, seed=0)
    assert res.attempted == 5
    assert res.placed >= 4  # measured 5/5
    assert res.tracking_rms < 0.005
    assert {o.outcome for o in res.outcomes} <= {"placed", "dropped", "missed"}
    assert res.n_held > 0  # the tracker's drop-outs were held by the guard
    assert res.wall_time < 60.0


def test_an_imported_hand_rides_the_arm() -> None:
    """Issue 6, item 5: a hand from the importer, mapped and planned, no hand-specific code."""
    from handsdvi.devices.hands import open_hand
    from handsdvi.studies.arm_hands import imported_arm_hand

    h = imported_arm_hand(open_hand("three-finger"), "joint")
    assert h.actuators == tuple("imported_" + a for a in open_hand("three-finger").actuator_names)
    assert 0.01 <= h.max_width <= 0.2 and np.all(np.isfinite(h.tcp))
    res = run_arm_demo(h, n_objects=5, seed=0)
    assert res.attempted >= 2  # the objects narrower than its 5 cm opening
    assert res.attempted + sum(o.outcome == "skipped" for o in res.outcomes) == 5
    assert {o.outcome for o in res.outcomes} <= {"placed", "dropped", "missed", "skipped"}


@pytest.mark.skipif(shared_hand_path("barrett") is None, reason="../shared absent")
def test_the_barrett_hand_on_the_arm_places_objects() -> None:
    from handsdvi.devices.hands import open_hand
    from handsdvi.studies.arm_hands import imported_arm_hand

    res = run_arm_demo(imported_arm_hand(open_hand("barrett"), "joint"), n_objects=5, seed=0)
    assert res.attempted == 5
    assert res.placed >= 4  # measured 5/5


@pytest.mark.slow
@pytest.mark.parametrize("seed", [1, 2, 3, 4])
def test_demo_places_objects_other_seeds(seed: int) -> None:
    res = run_arm_demo("parallel-jaw", n_objects=5, seed=seed)
    assert res.placed >= 4
