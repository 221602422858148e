"""The SoftHand model: parameters, MJCF, free closure along the synergy, the elastic curve."""

from __future__ import annotations

import importlib
import math

import mujoco
import numpy as np
import pytest
from softhand_helpers import free_closure

import handsdvi.devices.softhand.mujoco
from handsdvi.devices.softhand.mujoco.model import (
    CLOSURE_POSTURE,
    HAND_JOINT_NAMES,
    SoftHandParams,
    softhand_mjcf,
)
from handsdvi.devices.softhand.mujoco.sim import SoftHandSim
from handsdvi.errors import DataError


def test_every_name_in_all_exists() -> None:
    for name in (
        "handsdvi.devices.softhand.mujoco",
        "handsdvi.devices.objects",
        "handsdvi.devices.softhand.mujoco.model",
    ):
        mod = importlib.import_module(name)
        for attr in mod.__all__:
            assert hasattr(mod, attr), f"{name}.__all__ lists {attr!r}"
    assert "SoftHandSim" in handsdvi.devices.softhand.mujoco.__all__


def test_package_imports_without_mujoco() -> None:
    import subprocess
    import sys

    code = "import sys; import handsdvi.devices.softhand.mujoco; print('mujoco' in sys.modules)"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert r.stdout.strip() == "False"


def test_model_compiles_with_19_hand_joints_and_a_motor() -> None:
    m = mujoco.MjModel.from_xml_string(softhand_mjcf())
    names = [m.joint(i).name for i in range(m.njnt)]
    assert [n for n in names if n in HAND_JOINT_NAMES] == list(HAND_JOINT_NAMES)
    assert len(HAND_JOINT_NAMES) == 19
    assert "motor" in names and "hand_z" in names
    assert m.opt.timestep == pytest.approx(1e-3)
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    p = SoftHandParams()
    jm = m.joint("motor")
    assert m.dof_armature[jm.dofadr[0]] == pytest.approx(p.motor_inertia * 84**2)
    assert m.dof_damping[jm.dofadr[0]] == pytest.approx(p.motor_damping * 84**2)
    assert m.actuator("motor").gear[0] == 1.0
    assert m.actuator("motor").ctrlrange[1] > 2.0
    # tendon: L = r_p theta - r^T q, elastic k_t, slack below zero
    t = m.tendon("tendon")
    assert m.tendon_stiffness[t.id] == pytest.approx(p.tendon_stiffness)
    np.testing.assert_allclose(m.tendon_lengthspring[t.id], [-1.0, 0.0])
    # springs at the open posture, light links
    for j, name in enumerate(HAND_JOINT_NAMES):
        jj = m.joint(name)
        assert m.jnt_stiffness[jj.id] == pytest.approx(p.k[j])
        assert m.qpos_spring[jj.qposadr[0]] == 0.0
        assert jj.limited[0]
    hand_bodies = [
        b for b in range(m.nbody) if m.body(b).name[:2] in ("T_", "I_", "M_", "R_", "L_")
    ]
    assert len(hand_bodies) == 15
    assert max(m.body_mass[b] for b in hand_bodies) < 0.02


def test_hand_is_235_mm_from_wrist_to_middle_tip() -> None:
    sim = SoftHandSim()
    tip = sim.data.site_xpos[sim.model.site("M_tip").id]
    wrist_x = 0.0  # palm frame origin = world x 0
    assert tip[0] - wrist_x == pytest.approx(0.235, abs=1e-3)


def test_default_routing_follows_k_times_s_and_closes_at_the_limits() -> None:
    p = SoftHandParams()
    s = np.asarray(CLOSURE_POSTURE)
    c = p.pulley_radius / p.closure_torque
    np.testing.assert_allclose(p.r, c * p.k * s)
    # the free closure direction w is proportional to s and reaches s at theta_closed
    np.testing.assert_allclose(p.w * p.theta_closed, s, atol=1e-12)
    assert p.tau_closed == pytest.approx(p.closure_torque)
    assert 2.0 < p.theta_closed < 4.0
    # limits on the closing side at s
    for i, si in enumerate(s):
        if si > 0:
            assert p.joint_range[i, 1] == si
        elif si < 0:
            assert p.joint_range[i, 0] == si


def test_joint_stiffness_by_type_or_per_joint() -> None:
    p = SoftHandParams(joint_stiffness={"mcp": 0.2})
    mcp = [i for i, n in enumerate(HAND_JOINT_NAMES) if n.endswith("_MCP") and n[0] != "T"]
    assert all(p.k[i] == 0.2 for i in mcp)
    k19 = np.linspace(0.05, 0.3, 19)
    np.testing.assert_allclose(SoftHandParams(joint_stiffness=k19).k, k19)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"gear_ratio": 0.0}, "gear_ratio"),
        ({"tendon_stiffness": -1.0}, "tendon_stiffness"),
        ({"pulley_radius": float("nan")}, "pulley_radius"),
        ({"joint_stiffness": {"mcp": 0.0}}, "joint_stiffness"),
        ({"joint_stiffness": {"mcp": -0.1}}, "joint_stiffness"),
        ({"joint_stiffness": {"knee": 0.1}}, "unknown joint type"),
        ({"joint_stiffness": [0.1] * 18}, r"shape \(19,\)"),
        ({"routing": [0.0] * 19}, "routing"),
        ({"routing": [float("inf")] + [0.001] * 18}, "finite"),
        ({"motor_inertia": 0.0}, "motor_inertia"),
        ({"motor_damping": -1e-6}, "motor_damping"),
        ({"n_s_close": 1.5}, "n_s_close"),
        ({"finger_masses": (0.01, 0.01)}, "finger_masses"),
        ({"max_torque": float("inf")}, "max_torque"),
    ],
)
def test_invalid_params_raise(kwargs: dict[str, object], match: str) -> None:
    with pytest.raises(DataError, match=match):
        SoftHandParams(**kwargs)  # type: ignore[arg-type]


def test_params_are_frozen_and_comparable() -> None:
    p = SoftHandParams()
    with pytest.raises(AttributeError):
        p.gear_ratio = 10.0  # type: ignore[misc]
    assert p == SoftHandParams()
    assert hash(p) == hash(SoftHandParams())
    with pytest.raises(ValueError):
        p.k[0] = 1.0


def test_free_closure_is_monotonic_and_reaches_full_closure(default_closure) -> None:  # type: ignore[no-untyped-def]
    tau, theta, q = default_closure
    p = SoftHandParams()
    assert np.all(np.diff(theta) > -1e-9), "free closure under a rising torque is monotonic"
    # fully closed with well under 2 N m (the motor's holding torque, seed 004)
    assert tau[-1] < 1.0
    np.testing.assert_allclose(q[-1], p.s, atol=0.02)
    assert theta[-1] >= p.theta_closed


def test_free_closure_follows_the_synergy_direction(default_closure) -> None:  # type: ignore[no-untyped-def]
    _, theta, q = default_closure
    p = SoftHandParams()
    d = p.r / p.k
    d /= np.linalg.norm(d)
    sel = (theta > 0.1 * p.theta_closed) & (theta < 0.95 * p.theta_closed)
    Q = q[sel]
    off = np.linalg.norm(Q - np.outer(Q @ d, d), axis=1)
    # with gravity the light fingers sag by < 2 % of the synergy's range
    assert off.max() < 0.02 * np.linalg.norm(p.s)
    # without gravity q is proportional to K^-1 r within 2 % of |q| once it is under way
    _, th0, q0 = free_closure(p, gravity=False)
    sel0 = (th0 > 0.2 * p.theta_closed) & (th0 < 0.95 * p.theta_closed)
    Q0 = q0[sel0]
    rel = np.linalg.norm(Q0 - np.outer(Q0 @ d, d), axis=1) / np.linalg.norm(Q0, axis=1)
    assert rel.max() < 0.02
    # and q follows w theta (the free-motion map of the docs)
    np.testing.assert_allclose(Q0, np.outer(th0[sel0], p.w), atol=0.02 * np.linalg.norm(p.s))


def test_elastic_curve_slope_is_K_te() -> None:
    """Quasi-static torque vs angle: slope (1 + n_s) K_out; K_te = K_out / N^2 (seed 004 eq. 4)."""
    for ns in (0.0, 0.15):
        p = SoftHandParams(n_s_close=ns, n_s_open=ns)
        tau, theta, _ = free_closure(p, gravity=False)
        sel = (theta > 0.2 * p.theta_closed) & (theta < 0.9 * p.theta_closed)
        slope = np.polyfit(theta[sel], tau[sel], 1)[0]
        sim = SoftHandSim(p)
        K_te = sim.true_params()["K_te"]
        assert slope / 84.0**2 == pytest.approx((1.0 + ns) * K_te, rel=0.02)
        assert K_te == pytest.approx(p.output_stiffness / 84.0**2)


def test_true_params_are_motor_side() -> None:
    p = SoftHandParams()
    tp = SoftHandSim(p).true_params()
    assert set(tp) == {"K_te", "D", "n_s_close", "n_s_open", "J_n", "q_o", "gear_ratio"}
    N = 84.0
    assert tp["K_te"] == pytest.approx(
        p.pulley_radius**2 / (N**2 * (1 / p.tendon_stiffness + p.r @ (p.r / p.k)))
    )
    assert tp["D"] == pytest.approx(p.motor_damping + p.joint_damping * (p.w @ p.w) / N**2)
    assert tp["D"] > p.motor_damping
    # the reflected hand inertia is small next to the motor's own (seed 004 neglects it)
    assert p.motor_inertia < tp["J_n"] < 1.1 * p.motor_inertia
    assert tp["q_o"] == 0.0 and tp["gear_ratio"] == N


def test_gravity_torque_on_motor_is_negligible(default_closure) -> None:  # type: ignore[no-untyped-def]
    p = SoftHandParams()
    sim = SoftHandSim(p)
    worst = 0.0
    for frac in np.linspace(0.0, 1.0, 6):
        sim.data.qpos[sim._q0 : sim._q0 + 19] = frac * p.s
        worst = max(worst, abs(sim.gravity_torque_on_motor()))
    assert worst < 0.01 * p.tau_closed
    # and in the closure itself: gravity on vs off changes the elastic curve by < 1 %
    _, theta, _ = default_closure
    _, theta0, _ = free_closure(p, gravity=False)
    sel = theta0 > 0.3 * p.theta_closed
    assert np.max(np.abs(theta[sel] - theta0[sel]) / theta0[sel]) < 0.01


def test_motor_stops_at_the_open_end_and_reset_restores() -> None:
    sim = SoftHandSim()
    for _ in range(300):
        sim.step(-2.0)
    assert sim.theta > -0.01
    assert np.all(np.abs(sim.q_hand) < 0.15)
    for _ in range(300):
        sim.step(1.0)
    assert sim.theta > 1.0
    sim.reset()
    assert sim.theta == 0.0 and sim.time == 0.0
    assert math.isclose(sim.tendon_force, 0.0)
