"""The SoftHand on objects: adaptive synergy, compliance, interaction torque truth, stability."""

from __future__ import annotations

import dataclasses
import itertools
import time

import numpy as np
import pytest
from softhand_helpers import ramp

from handsdvi.devices.objects import (
    OBJECT_PRESETS,
    ObjectSpec,
    contact_solref,
    preset,
    stiffness_series,
)
from handsdvi.devices.softhand.mujoco.model import HAND_JOINT_NAMES, SoftHandParams
from handsdvi.devices.softhand.mujoco.sim import SoftHandSim
from handsdvi.errors import DataError, ModelError

IDX = {n: i for i, n in enumerate(HAND_JOINT_NAMES)}


def _flexion(q: np.ndarray, finger: str) -> float:
    F = finger[0].upper()
    return float(q[IDX[f"{F}_MCP"]] + q[IDX[f"{F}_PIP"]] + q[IDX[f"{F}_DIP"]])


def test_adaptive_synergy_blocked_index_others_keep_closing() -> None:
    # a small rigid post in front of the index finger's proximal phalanx, clear of the middle finger
    post = ObjectSpec("sphere", (0.008,), position=(0.135, 0.036, 0.026), name="post")
    sim = SoftHandSim(obj=post)
    ramp(sim, 0.3, 800)
    assert sim.contact_active(), "the index finger reaches the post"
    q_a, th_a = sim.q_hand, sim.theta
    ramp(sim, 0.75, 1500, tau_start=0.3)
    for _ in range(300):
        sim.step(0.75)
    q_b, th_b = sim.q_hand, sim.theta
    assert th_b > th_a + 0.5
    for finger in ("middle", "ring", "little"):
        d = _flexion(q_b, finger) - _flexion(q_a, finger)
        assert d > 0.5, f"{finger} keeps closing (+{d:.2f} rad)"
        F = finger[0].upper()
        assert q_b[IDX[f"{F}_MCP"]] - q_a[IDX[f"{F}_MCP"]] > 0.3
    # the post holds the index MCP (its PIP and DIP may still curl round the post)
    assert abs(q_b[IDX["I_MCP"]] - q_a[IDX["I_MCP"]]) < 0.05
    assert q_b[IDX["M_MCP"]] > q_b[IDX["I_MCP"]] + 0.3


def test_soft_objects_deform_more_than_rigid() -> None:
    """Motor travel after contact and penetration grow as the object's stiffness falls."""
    travel, depth = [], []
    for obj in stiffness_series(6, k_min=100.0, k_max=10000.0):
        sim = SoftHandSim(obj=obj)
        theta_contact = None
        max_pen = 0.0
        for i in range(2500):
            sim.step(min(2.0, 2.0 * (i + 1) / 1500))
            if theta_contact is None and sim.contact_active():
                theta_contact = sim.theta
        assert theta_contact is not None
        for k in range(sim.data.ncon):
            c = sim.data.contact[k]
            if sim._obj_geom in (int(c.geom[0]), int(c.geom[1])):
                max_pen = max(max_pen, -float(c.dist))
        travel.append(sim.theta - theta_contact)
        depth.append(max_pen)
        assert np.all(np.isfinite(sim.q_hand))
    assert np.all(np.diff(travel) < 0), f"motor travel after contact falls with stiffness: {travel}"
    assert np.all(np.diff(depth) < 0), f"penetration falls with stiffness: {depth}"
    assert depth[0] > 0.01 and depth[-1] < 0.001


def test_contact_stiffness_is_physical() -> None:
    """Each contact of a compliant object behaves as k (N/m): penetration = normal force / k."""
    k = 500.0
    sim = SoftHandSim(obj=ObjectSpec("sphere", (0.04,), stiffness=k))
    ramp(sim, 1.5, 1500)
    for _ in range(1000):
        sim.step(1.5)
    d = sim.data
    checked = 0
    for i in sim._object_contacts():
        c = d.contact[i]
        fn = float(d.efc_force[c.efc_address])
        if fn > 1.0:
            assert -float(c.dist) == pytest.approx(fn / k, rel=0.1)
            checked += 1
    assert checked >= 3
    assert all(v == pytest.approx(k) for v in sim.pair_stiffness().values())


def test_contact_solref_formula() -> None:
    s = contact_solref(1000.0, None, 50.0, 0.99)
    assert s[0] == pytest.approx(-1000.0 * 0.01 * 50.0)
    assert s[1] == pytest.approx(-2.0 * np.sqrt(500.0))
    assert contact_solref(None, None, 50.0) == (0.002, 1.0)
    # clipped to the rigid reference stiffness
    assert contact_solref(1e12, None, 50.0)[0] == pytest.approx(-1.0 / 0.002**2)


@pytest.mark.parametrize("name", ["ball-8cm", "cylinder"])
def test_contact_torque_on_motor_matches_tendon_torque_excess(name: str) -> None:
    """w^T tau_c = r_p f - K_out theta in a quasi-static squeeze (virtual work)."""
    sim = SoftHandSim(obj=preset(name))
    p = sim.params
    est, ref = [], []
    for i in range(4000):
        sim.step(1.9 * (i + 1) / 4000)
        if i % 20 == 0:
            est.append(sim.contact_torque_on_motor())
            ref.append(sim.tendon_torque - p.output_stiffness * sim.theta)
    est_a, ref_a = np.array(est), np.array(ref)
    peak = np.max(np.abs(ref_a))
    assert peak > 0.5, "the hand squeezes the object"
    assert np.max(np.abs(est_a - ref_a)) < 0.10 * peak
    assert sim.n_contacts() >= 4
    assert sim.contact_force_norm_sum() > 10.0


def test_grip_force_is_about_20_newton() -> None:
    """2 N m at the output gives roughly 20 N of holding force (seed 004 section II)."""
    sim = SoftHandSim(obj=preset("ball-8cm"))
    ramp(sim, 2.0, 1000)
    for _ in range(1000):
        sim.step(2.0)
    F = sim.object_contact_force(include_palm=False)
    assert 12.0 < np.linalg.norm(F) < 35.0
    assert F[2] < -5.0  # the fingers press the ball towards the palm


def test_contact_torque_is_zero_without_contact() -> None:
    sim = SoftHandSim()
    ramp(sim, 0.5, 500)
    assert sim.contact_torque_on_motor() == 0.0
    assert not sim.contact_active()
    assert sim.n_contacts() == 0


@pytest.mark.parametrize("name", sorted(OBJECT_PRESETS))
def test_stable_at_full_torque_for_5_s(name: str) -> None:
    sim = SoftHandSim(obj=preset(name))
    p = sim.params
    for i in range(5000):
        sim.step(p.max_torque if i > 200 else p.max_torque * i / 200)
        if i % 500 == 0:
            assert np.all(np.isfinite(sim.data.qpos))
    assert np.all(np.isfinite(sim.data.qpos)) and np.all(np.isfinite(sim.data.qvel))
    assert np.all(np.abs(sim.qd_hand) < 5.0), "no joint flying about at the end"
    assert np.all(sim.q_hand <= p.joint_range[:, 1] + 0.02)
    if sim.obj is not None and sim.obj.fixed:
        assert sim.n_contacts() >= 2


def test_stable_at_full_torque_in_free_air() -> None:
    sim = SoftHandSim()
    for _ in range(5000):
        sim.step(sim.params.max_torque)
    assert np.all(np.isfinite(sim.data.qpos))
    np.testing.assert_allclose(sim.q_hand, sim.params.s, atol=0.02)


def test_step_rate_with_object_in_contact() -> None:
    """At least 10x real time (10 000 steps/s) with an object in contact."""
    sim = SoftHandSim(obj=preset("ball-8cm"))
    ramp(sim, 2.0, 1000)
    assert sim.n_contacts() >= 4
    best = 0.0
    for _ in range(3):
        t0 = time.perf_counter()
        for _ in range(2000):
            sim.step(2.0)
        best = max(best, 2000 / (time.perf_counter() - t0))
    assert best >= 10_000, f"{best:.0f} steps/s"


def test_hand_slide_moves_the_hand() -> None:
    sim = SoftHandSim(obj=preset("mug"))
    z0 = sim.hand_height
    for i in range(1000):
        sim.set_hand_height(z0 + 0.03 * min(1.0, i / 500))
        sim.step(0.0)
    assert sim.hand_height == pytest.approx(z0 + 0.03, abs=2e-3)
    with pytest.raises(DataError, match="set_hand_height"):
        sim.set_hand_height(5.0)


def test_objects_validate() -> None:
    with pytest.raises(DataError, match="kind"):
        ObjectSpec("cone", (0.1,))  # type: ignore[arg-type]
    with pytest.raises(DataError, match="takes 2"):
        ObjectSpec("cylinder", (0.03,))
    with pytest.raises(DataError, match="stiffness"):
        ObjectSpec("sphere", (0.04,), stiffness=-5.0)
    with pytest.raises(DataError, match="size"):
        ObjectSpec("box", (0.01, 0.0, 0.01))
    with pytest.raises(DataError, match="unknown object preset"):
        preset("teapot")
    series = stiffness_series(6)
    assert len(series) == 6 and series[-1].rigid
    ks = [o.stiffness for o in series[:-1]]
    assert all(a is not None and b is not None and a < b for a, b in itertools.pairwise(ks))
    assert preset("ball-8cm").size == (0.04,)
    assert preset("mug").mass == pytest.approx(0.35) and not preset("mug").fixed


def test_object_inside_the_hand_is_refused() -> None:
    with pytest.raises(ModelError, match="intersects"):
        SoftHandSim(obj=ObjectSpec("sphere", (0.04,), position=(0.06, 0.0, 0.03)))


def test_params_change_the_squeeze() -> None:
    """A stiffer tendon gives less motor travel on a rigid object."""
    thetas = []
    for kt in (1e4, 1e5):
        sim = SoftHandSim(SoftHandParams(tendon_stiffness=kt), obj=preset("ball-8cm"))
        ramp(sim, 2.0, 1500)
        thetas.append(sim.theta)
    assert thetas[1] < thetas[0]


def test_render_png(tmp_path) -> None:  # type: ignore[no-untyped-def]
    sim = SoftHandSim(obj=dataclasses.replace(preset("ball-8cm")))
    try:
        out = sim.render(tmp_path / "hand.png", width=160, height=120)
    except ModelError as e:
        pytest.skip(f"no OpenGL context here: {e}")
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(DataError, match="camera"):
        sim.render(tmp_path / "x.png", camera="nowhere")


def test_move_object_away_and_back() -> None:
    ball = preset("ball-8cm")
    sim = SoftHandSim(obj=ball)
    sim.move_object((0.0, 0.0, 1.0))
    ramp(sim, 0.5, 800)
    assert not sim.contact_active()
    sim.reset()
    sim.move_object(ball.center)
    ramp(sim, 0.5, 800)
    assert sim.contact_active()
    mug = SoftHandSim(obj=preset("mug"))
    c = preset("mug").center
    mug.move_object((c[0], c[1] + 0.01, c[2]))
    assert mug.object_position()[2] == pytest.approx(c[1] + 0.01 + 0.055, abs=1e-9)
    with pytest.raises(DataError):
        mug.move_object((0.0, float("nan"), 0.0))
    with pytest.raises(ModelError):
        SoftHandSim().move_object((0.0, 0.0, 0.0))
