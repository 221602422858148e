"""Master adapters: HGlove (seed 002 §I-D) and HEXOTRAC (seed 001 §2.1) behind the device line."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import least_squares

from handsdvi.devices import Master
from handsdvi.devices import masters as masters_pkg
from handsdvi.devices.masters import (
    HEXOTRAC,
    ExoskeletonMaster,
    HexotracLinkage,
    HexotracParams,
    HGlove,
    HGloveFinger,
    HGloveParams,
    TorqueLoop,
)
from handsdvi.devices.masters import hexotrac as hexotrac_mod
from handsdvi.devices.masters import hglove as hglove_mod
from handsdvi.errors import DataError, DeviceError
from handsdvi.kinematics.chain import SerialChain, transform
from handsdvi.kinematics.paradigmatic import BUCHHOLZ_RATIOS

DEVICES = ["hglove", "hexotrac"]


def make(name: str) -> ExoskeletonMaster:
    return HGlove() if name == "hglove" else HEXOTRAC()


def random_postures(dev: ExoskeletonMaster, rng: np.random.Generator, count: int) -> np.ndarray:
    lo, hi = dev.joint_limits
    # stay a little inside the range (and off the HGlove's straight-finger flex2 = 0 bound)
    margin = 0.1 * (hi - lo)
    return rng.uniform(lo + margin, hi - margin, size=(count, dev.n_joints))


def finger_blocks(dev: ExoskeletonMaster, M: np.ndarray, f: int) -> np.ndarray:
    """Rows of finger f, columns of finger f."""
    k = dev.joints_per_finger
    return M[3 * f : 3 * f + 3, k * f : k * f + k]


# ---------------------------------------------------------------------- interface
def test_public_names_and_interface() -> None:
    for attr in masters_pkg.__all__:
        assert hasattr(masters_pkg, attr)
    for dev in (HGlove(), HEXOTRAC()):
        assert isinstance(dev, Master)
        assert dev.finger_names == ("thumb", "index", "middle")
    assert HGlove().n_joints == 9 and HEXOTRAC().n_joints == 18
    np.testing.assert_array_equal(HGlove().actuated, np.tile([False, True, True], 3))
    np.testing.assert_array_equal(HEXOTRAC().actuated, np.tile([True] + [False] * 5, 3))


@pytest.mark.parametrize("name", DEVICES)
def test_read_quantises_encoders_and_stacks_fingertips(name: str) -> None:
    dev = make(name)
    q = random_postures(dev, np.random.default_rng(1), 1)[0]
    dev.set_encoders(q)
    meas = dev.read()
    res = dev.encoder_resolution
    assert np.all(np.abs(meas.q - q) <= res / 2 + 1e-15)
    np.testing.assert_allclose(meas.q / res, np.round(meas.q / res), atol=1e-9)
    np.testing.assert_allclose(meas.X, dev.fingertips(meas.q))
    tips = meas.X.reshape(3, 3)
    for f, chain in enumerate(dev.chains):
        np.testing.assert_allclose(tips[f], chain.tip_position(meas.q.reshape(3, -1)[f]))
    frames = dev.fingertip_frames(meas.q)
    assert frames.shape == (3, 4, 4)
    np.testing.assert_allclose(frames[:, :3, 3], tips)


# ---------------------------------------------------------------------- kinematics
@pytest.mark.parametrize("name", DEVICES)
def test_jacobian_matches_finite_differences(name: str) -> None:
    dev = make(name)
    h = 1e-6
    for q in random_postures(dev, np.random.default_rng(2), 5):
        J = dev.jacobian(q)
        assert J.shape == (9, dev.n_joints)
        fd = np.empty_like(J)
        for i in range(dev.n_joints):
            dq = np.zeros(dev.n_joints)
            dq[i] = h
            fd[:, i] = (dev.fingertips(q + dq) - dev.fingertips(q - dq)) / (2 * h)
        np.testing.assert_allclose(J, fd, atol=1e-9)


@pytest.mark.parametrize("name", DEVICES)
def test_jacobian_block_diagonal_and_actuated_columns(name: str) -> None:
    dev = make(name)
    q = random_postures(dev, np.random.default_rng(3), 1)[0]
    J, Ja = dev.jacobian(q), dev.actuated_jacobian(q)
    k = dev.joints_per_finger
    for f in range(3):
        for g in range(3):
            if f != g:
                assert np.all(J[3 * f : 3 * f + 3, k * g : k * g + k] == 0.0)
    act = dev.actuated
    assert np.all(Ja[:, ~act] == 0.0)
    np.testing.assert_array_equal(Ja[:, act], J[:, act])
    assert np.all(np.linalg.norm(Ja[:, act], axis=0) > 1e-3)  # actuated columns are live


def test_hglove_batch_kinematics() -> None:
    dev = HGlove()
    qs = random_postures(dev, np.random.default_rng(4), 4)
    X = dev.fingertips(qs)
    J = dev.jacobian(qs)
    assert X.shape == (4, 9) and J.shape == (4, 9, 9)
    np.testing.assert_allclose(J[2], dev.jacobian(qs[2]))


# ---------------------------------------------------------------------- human-hand workspace
def human_fingertip(
    L: float, finger: str, mcp: float, pip: float, abd: float, mcp_pos: tuple[float, ...]
) -> np.ndarray:
    """Fingertip of a human finger of length L (Buchholz proportions, DIP = 2/3 PIP) in the
    device's finger base frame (x distal, z dorsal: flexion goes towards -z)."""
    r = np.array(BUCHHOLZ_RATIOS[finger][1:])
    seg = L * r / r.sum()
    ang = np.cumsum([mcp, pip, 2.0 / 3.0 * pip])
    x, z = float(np.sum(seg * np.cos(ang))), -float(np.sum(seg * np.sin(ang)))
    p: np.ndarray = np.array(mcp_pos) + np.array([x * math.cos(abd), x * math.sin(abd), z])
    return p


def reachable(chain: SerialChain, target: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> float:
    """Smallest distance (m) from target of the tip within the joint range (bounded IK)."""
    best = math.inf
    mid = 0.5 * (lo + hi)
    for x0 in (mid, lo + 0.25 * (hi - lo), lo + 0.75 * (hi - lo)):
        r = least_squares(lambda q: chain.tip_position(q) - target, x0, bounds=(lo, hi))
        best = min(best, float(np.linalg.norm(chain.tip_position(r.x) - target)))
        if best < 1e-5:
            break
    return best


HUMAN_POSTURES = [
    # (MCP, PIP, abduction) in degrees; ab/adduction only with the MCP joint not flexed far
    # (the collateral ligaments lock it in flexion)
    (mcp, pip, abd)
    for mcp in (-10, 0, 45, 90)
    for pip in (0, 60, 105)
    for abd in ((-15, 0, 15) if mcp <= 45 else (0,))
]


@pytest.mark.parametrize(
    ("finger", "lengths"), [("index", (0.083, 0.099)), ("middle", (0.093, 0.110))]
)
def test_hglove_reaches_human_fingertips(finger: str, lengths: tuple[float, float]) -> None:
    # seed 001 §6: index 8.3-9.9 cm, middle 9.3-11 cm; seed 002: "users of any hand size"
    dev = HGlove()
    f = dev.finger_names.index(finger)
    chain = dev.chains[f]
    lo, hi = (a[3 * f : 3 * f + 3] for a in dev.joint_limits)
    T = chain.origins[0]
    for L in lengths:
        for mcp, pip, abd in HUMAN_POSTURES:
            a = np.radians([mcp, pip, abd])
            p = human_fingertip(L, finger, a[0], a[1], a[2], hglove_mod.MCP_FROM_BASE)
            err = reachable(chain, T[:3, :3] @ p + T[:3, 3], lo, hi)
            assert err < 1e-4, (finger, L, mcp, pip, abd, err)


def test_hexotrac_reaches_human_fingertips() -> None:
    dev = HEXOTRAC()
    lo, hi = (a[6:12] for a in dev.joint_limits)
    chain = dev.chains[1]
    T = chain.origins[0]
    for L in (0.083, 0.099):
        for mcp, pip, abd in HUMAN_POSTURES[::3]:
            a = np.radians([mcp, pip, abd])
            p = human_fingertip(L, "index", a[0], a[1], a[2], hexotrac_mod.MCP_FROM_BASE)
            assert reachable(chain, T[:3, :3] @ p + T[:3, 3], lo, hi) < 1e-4


# ---------------------------------------------------------------------- rendering
@pytest.mark.parametrize("name", DEVICES)
def test_render_within_limits_is_JaT_F(name: str) -> None:
    dev = make(name)
    rng = np.random.default_rng(5)
    for q in random_postures(dev, rng, 5):
        F = rng.normal(size=9) * 0.2  # N: small enough to stay within the limits
        res = dev.render(F, q)
        assert not res.saturated
        np.testing.assert_array_equal(res.scale, np.ones(3))
        np.testing.assert_allclose(res.tau, dev.actuated_jacobian(q).T @ F, rtol=1e-12, atol=1e-15)
        assert np.all(res.tau[~dev.actuated] == 0.0)
        assert np.all(np.abs(res.tau) <= dev.torque_limits)
        np.testing.assert_array_equal(dev.command, res.tau)


@pytest.mark.parametrize("name", DEVICES)
def test_render_saturates_and_keeps_direction(name: str) -> None:
    dev = make(name)
    rng = np.random.default_rng(6)
    for q in random_postures(dev, rng, 5):
        F = rng.normal(size=9) * 50.0  # N: far beyond a few N m / 0.1 m
        res = dev.render(F, q)
        tau_des = dev.actuated_jacobian(q).T @ F
        assert res.saturated
        assert np.all(np.abs(res.tau) <= dev.torque_limits + 1e-15)
        k = dev.joints_per_finger
        for f in range(3):
            sl = slice(k * f, k * f + k)
            if res.scale[f] < 1.0:
                # one joint of the finger at its limit, the finger's torques scaled as a whole
                lim = dev.torque_limits[sl]
                act = dev.actuated[sl]
                assert np.isclose(np.max(np.abs(res.tau[sl][act]) / lim[act]), 1.0)
            np.testing.assert_allclose(res.tau[sl], res.scale[f] * tau_des[sl], rtol=1e-12)
        assert np.all(res.scale > 0.0) and np.any(res.scale < 1.0)


@pytest.mark.parametrize("name", DEVICES)
def test_felt_force_is_F_when_renderable_else_its_projection(name: str) -> None:
    dev = make(name)
    rng = np.random.default_rng(7)
    k = dev.joints_per_finger
    for q in random_postures(dev, rng, 5):
        Ja = dev.actuated_jacobian(q)
        # a renderable force: F_f in range(J_a,f)
        F_ok = np.concatenate([finger_blocks(dev, Ja, f) @ rng.normal(size=k) for f in range(3)])
        F_ok *= 0.5 / np.max(np.abs(F_ok))
        res = dev.render(F_ok, q)
        assert not res.saturated
        np.testing.assert_allclose(res.F_felt, F_ok, atol=1e-12)
        # any force: felt = orthogonal projection onto range(J_a,f)
        F = rng.normal(size=9) * 0.2
        res = dev.render(F, q)
        assert not res.saturated
        for f in range(3):
            A = finger_blocks(dev, Ja, f)
            A = A[:, np.linalg.norm(A, axis=0) > 0]
            P = A @ np.linalg.solve(A.T @ A, A.T)
            Ff, felt = F[3 * f : 3 * f + 3], res.F_felt[3 * f : 3 * f + 3]
            np.testing.assert_allclose(felt, P @ Ff, atol=1e-12)
            np.testing.assert_allclose(A.T @ (Ff - felt), 0.0, atol=1e-12)  # residual unfelt


def test_hexotrac_renders_along_one_direction_per_finger() -> None:
    dev = HEXOTRAC()
    rng = np.random.default_rng(8)
    for q in random_postures(dev, rng, 5):
        bases = dev.renderable_basis(q)
        assert [b.shape for b in bases] == [(3, 1)] * 3
        Ja = dev.actuated_jacobian(q)
        F = rng.normal(size=9) * 0.5
        res = dev.render(F, q)
        for f in range(3):
            j = Ja[3 * f : 3 * f + 3, 6 * f]  # the flex0 column
            felt = res.F_felt[3 * f : 3 * f + 3]
            np.testing.assert_allclose(np.cross(felt, j), 0.0, atol=1e-12)  # along j
            expected = res.scale[f] * j * (j @ F[3 * f : 3 * f + 3]) / (j @ j)
            np.testing.assert_allclose(felt, expected, atol=1e-12)
            np.testing.assert_allclose(abs(bases[f][:, 0] @ j), np.linalg.norm(j))


def test_hglove_renders_in_the_flexion_plane_only() -> None:
    # seed 002 §I-D: complete feedback in the plane of flexure, none in ab/adduction
    dev = HGlove()
    rng = np.random.default_rng(9)
    for q in random_postures(dev, rng, 5):
        bases = dev.renderable_basis(q)
        assert [b.shape for b in bases] == [(3, 2)] * 3
        for f, chain in enumerate(dev.chains):
            W = chain.frames(q[3 * f : 3 * f + 3])
            flex_axis = W[1, :3, :3] @ chain.axes[1]  # normal of the flexion plane
            np.testing.assert_allclose(bases[f].T @ flex_axis, 0.0, atol=1e-12)
            F = np.zeros(9)
            F[3 * f : 3 * f + 3] = flex_axis  # push along the finger's flexion axis
            res = dev.render(F, q)
            np.testing.assert_allclose(res.tau, 0.0, atol=1e-12)
            np.testing.assert_allclose(res.F_felt, 0.0, atol=1e-12)


def test_render_at_a_singular_posture_projects_on_the_remaining_direction() -> None:
    # a straight finger whose tip lies on the link line: both flexion columns are parallel
    fingers = tuple(
        HGloveFinger(name, pos, thimble_depth=0.0)
        for name, pos in (
            ("thumb", (0.0, 0.04, 0.0)),
            ("index", (0.0, 0.02, 0.0)),
            ("middle", (0.0, 0.0, 0.0)),
        )
    )
    dev = HGlove(HGloveParams(fingers=fingers), q_home=np.tile([0.0, 0.3, 0.0], 3))
    q = dev.read().q
    bases = dev.renderable_basis(q)
    assert [b.shape for b in bases] == [(3, 1)] * 3
    F = np.random.default_rng(12).normal(size=9) * 0.2
    res = dev.render(F, q)
    assert np.all(np.isfinite(res.F_felt))
    for f in range(3):
        u = bases[f][:, 0]
        np.testing.assert_allclose(
            res.F_felt[3 * f : 3 * f + 3], u * (u @ F[3 * f : 3 * f + 3]), atol=1e-10
        )


@pytest.mark.parametrize("name", DEVICES)
def test_power_is_consistent_on_actuated_motions(name: str) -> None:
    dev = make(name)
    rng = np.random.default_rng(10)
    for q, scale in zip(random_postures(dev, rng, 6), (0.2, 50.0) * 3, strict=True):
        res = dev.render(rng.normal(size=9) * scale, q)
        q_dot = rng.normal(size=dev.n_joints) * dev.actuated  # actuated joints only
        X_dot = dev.jacobian(q) @ q_dot
        assert res.tau @ q_dot == pytest.approx(res.F_felt @ X_dot, rel=1e-10, abs=1e-14)


def test_hglove_step_applies_the_command() -> None:
    dev = HGlove()
    q = dev.read().q
    res = dev.render(np.tile([0.0, 0.0, -1.0], 3), q)
    np.testing.assert_array_equal(dev.motor_torques, 0.0)
    dev.step()
    np.testing.assert_array_equal(dev.motor_torques, res.tau)


# ---------------------------------------------------------------------- HEXOTRAC torque loop
def step_response(loop: TorqueLoop, ref: float, dt: float, t_end: float) -> np.ndarray:
    n = round(t_end / dt)
    out = np.empty(n + 1)
    out[0] = loop.torque[0]
    r = np.full(loop.n, ref)
    for i in range(n):
        loop.step(r, dt)
        out[i + 1] = loop.torque[0]
    return out


@pytest.mark.parametrize(("kp", "kd"), [(3.0, 0.001), (1.0, 0.004), (5.0, 0.0)])
def test_torque_loop_tracks_a_step_with_its_time_constant(kp: float, kd: float) -> None:
    loop = TorqueLoop(3, kp=kp, kd=kd, noise_std=0.0)
    T = loop.time_constant
    assert T == pytest.approx((0.010 + kd) / (1.0 + kp))
    dt = 1e-4  # sample the response at the loop rate
    ref = 0.1  # N m: u = (1 + kp) ref stays below the 0.6 N m motor limit for kp <= 3
    if (1 + kp) * ref > loop.u_max:
        ref = 0.5 * loop.u_max / (1 + kp)
    y = step_response(loop, ref, dt, 10 * T)
    t = np.arange(y.size) * dt
    t63 = float(np.interp(1 - math.exp(-1), y / ref, t))  # y rises monotonically
    assert t63 == pytest.approx(T, rel=0.05)
    assert y[-1] == pytest.approx(ref, rel=1e-3)
    assert np.all(np.diff(y) >= -1e-12) and np.max(y) <= ref * (1 + 1e-6)  # no overshoot


def test_torque_loop_at_the_host_rate_noise_and_saturation() -> None:
    loop = TorqueLoop(3, noise_std=0.001, seed=3)
    ref = np.array([0.05, -0.1, 0.2])
    for _ in range(30):  # 30 ms at 1 kHz: >10 time constants
        loop.step(ref, 1e-3)
    np.testing.assert_allclose(loop.torque, ref, atol=2e-3)
    errs = [loop.step(ref, 1e-3) - loop.torque for _ in range(400)]
    assert np.std(errs) == pytest.approx(0.001, rel=0.15)
    big = TorqueLoop(1, noise_std=0.0)
    big.step(np.array([5.0]), 1e-3)
    assert big.motor_command[0] == pytest.approx(big.u_max)
    for _ in range(100):
        big.step(np.array([5.0]), 1e-3)
    assert big.torque[0] <= big.u_max + 1e-12


# ---------------------------------------------------------------------- HEXOTRAC gravity
def test_gravity_torques_are_the_gradient_of_the_potential_energy() -> None:
    dev = HEXOTRAC()
    h = 1e-6
    for q in random_postures(dev, np.random.default_rng(11), 3):
        tau_g = dev.gravity_torques(q)
        fd = np.empty_like(tau_g)
        for i in range(dev.n_joints):
            dq = np.zeros(dev.n_joints)
            dq[i] = h
            fd[i] = (dev.potential_energy(q + dq) - dev.potential_energy(q - dq)) / (2 * h)
        np.testing.assert_allclose(tau_g, fd, atol=1e-10)
    dev.set_gravity((0.0, 0.0, 0.0))
    np.testing.assert_array_equal(dev.gravity_torques(q), 0.0)


def run(dev: HEXOTRAC, steps: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    sg, inter, true = [], [], []
    for _ in range(steps):
        dev.step()
        sg.append(dev.strain_gauges())
        inter.append(dev.interaction_torques())
        true.append(dev.loop.torque - dev.gravity_torques(dev.read().q)[dev.actuated])
    return np.mean(sg[-100:], 0), np.mean(inter[-100:], 0), np.mean(true[-100:], 0)


def test_gravity_compensation_cancels_the_linkage_weight_at_rest() -> None:
    q_home = np.tile([0.1, 0.0, 0.2, 0.3, 0.0, 0.0], 3)  # links near horizontal
    dev = HEXOTRAC(q_home=q_home)
    tau_g = dev.gravity_torques(dev.read().q)[dev.actuated]
    assert np.all(np.abs(tau_g) > 0.01)  # a few 10 mN m to cancel
    dev.render(np.zeros(9), dev.read().q)
    # compensation on: the loop holds the weight, the operator feels ~nothing
    sg, inter, true = run(dev, 200)
    np.testing.assert_allclose(sg, tau_g, atol=5e-4)
    np.testing.assert_allclose(inter, 0.0, atol=5e-4)
    np.testing.assert_allclose(true, 0.0, atol=5e-4)
    # compensation off: the gauges read ~0 and the fingertip carries the linkage
    dev.gravity_compensation = False
    sg, inter, true = run(dev, 200)
    np.testing.assert_allclose(sg, 0.0, atol=5e-4)
    np.testing.assert_allclose(inter, -tau_g, atol=5e-4)
    np.testing.assert_allclose(true, -tau_g, atol=5e-4)


def test_rendered_force_reaches_the_fingertip_through_the_torque_loop() -> None:
    dev = HEXOTRAC()
    q = dev.read().q
    res = dev.render(np.tile([0.0, 0.0, 1.5], 3), q)  # push the fingertips dorsally
    _, inter, true = run(dev, 200)
    np.testing.assert_allclose(true, res.tau[dev.actuated], atol=5e-4)
    np.testing.assert_allclose(inter, res.tau[dev.actuated], atol=5e-4)


# ---------------------------------------------------------------------- bad inputs
@pytest.mark.parametrize("name", DEVICES)
def test_bad_inputs_raise(name: str) -> None:
    dev = make(name)
    q = dev.read().q
    with pytest.raises(DataError, match="shape"):
        dev.set_encoders(q[:-1])
    with pytest.raises(DataError, match="NaN or inf"):
        dev.set_encoders(np.where(np.arange(q.size) == 2, np.nan, q))
    with pytest.raises(DeviceError, match="mechanical range"):
        dev.set_encoders(q + 10.0)
    np.testing.assert_array_equal(dev.read().q, q)  # the last good reading is kept
    with pytest.raises(DataError, match="shape"):
        dev.fingertips(np.zeros(4))
    with pytest.raises(DataError, match="finite"):
        dev.jacobian(np.full(dev.n_joints, np.inf))
    dev.render(np.full(9, 0.1), q)
    before = dev.command
    with pytest.raises(DataError, match=r"shape \(9,\)"):
        dev.render(np.zeros(6), q)
    with pytest.raises(DataError, match="NaN or inf"):
        dev.render(np.full(9, np.nan), q)
    with pytest.raises(DataError, match="shape"):
        dev.render(np.zeros(9), np.zeros((2, dev.n_joints)))
    np.testing.assert_array_equal(dev.command, before)


def test_invalid_parameters_raise_at_construction() -> None:
    with pytest.raises(DataError, match=r"index\.l1"):
        HGloveFinger("index", (0.0, 0.0, 0.0), l1=-0.01)
    with pytest.raises(DataError, match="base_position"):
        HGloveFinger("index", (0.0, 0.0))  # type: ignore[arg-type]
    with pytest.raises(DataError, match="torque_limits"):
        HGloveParams(torque_limits=(0.25, 0.0))
    with pytest.raises(DataError, match="q_lower < q_upper"):
        HGloveParams(q_lower=(0.0, 0.0, 0.0), q_upper=(0.0, 1.0, 1.0))
    with pytest.raises(DataError, match="encoder_resolution"):
        HGloveParams(encoder_resolution=0.0)
    with pytest.raises(DataError, match="q_home"):
        HGlove(q_home=np.full(9, 3.0))
    with pytest.raises(DataError, match="a2"):
        HexotracLinkage("index", (0.0, 0.0, 0.0), a2=0.0)
    with pytest.raises(DataError, match="link_masses"):
        HexotracLinkage("index", (0.0, 0.0, 0.0), link_masses=(0.01,) * 5 + (-0.01,))
    with pytest.raises(DataError, match="torque_limit"):
        HexotracParams(torque_limit=0.0)
    with pytest.raises(DataError, match="gravity"):
        HexotracParams(gravity=(0.0, 0.0, math.nan))
    with pytest.raises(DataError, match="dt"):
        HexotracParams(dt=-1e-3)
    with pytest.raises(DeviceError, match="TorqueLoop of 3"):
        HEXOTRAC(loop=TorqueLoop(2))
    with pytest.raises(DataError, match="kp"):
        TorqueLoop(3, kp=-1.0)
    with pytest.raises(DataError, match="motor_torque_limit"):
        TorqueLoop(3, motor_torque_limit=0.0)
    with pytest.raises(DataError, match="gravity"):
        HEXOTRAC().set_gravity((0.0, math.inf, 0.0))


class Dummy(ExoskeletonMaster):
    def step(self) -> None:
        pass


def dummy(joints: tuple[int, ...], actuated: list[bool] | list[int], limits: list[int]) -> Dummy:
    chains = [
        SerialChain([transform(translation=(0.05, 0, 0))] * n, [(0, 1, 0)] * n) for n in joints
    ]
    n = sum(joints)
    return Dummy(
        chains,
        ["a", "b"],
        actuated,
        limits,
        q_lower=-np.ones(n),
        q_upper=np.ones(n),
        encoder_resolution=1e-3,
        q_home=np.zeros(n),
    )


def test_generic_master_validates_its_chains_and_limits() -> None:
    assert dummy((2, 2), [True, False, True, True], [1, 0, 1, 1]).n_joints == 4
    with pytest.raises(DeviceError, match="do not form a device"):
        dummy((2, 3), [True] * 5, [1] * 5)
    with pytest.raises(DeviceError, match="at least one actuated"):
        dummy((2, 2), [True, True, False, False], [1, 1, 0, 0])
    with pytest.raises(DataError, match="torque_limits"):
        dummy((2, 2), [True, False, True, True], [1, 0, 0, 1])
    with pytest.raises(DataError, match="bool mask"):
        dummy((2, 2), [1, 0, 1, 1], [1, 0, 1, 1])
