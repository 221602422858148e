"""The tendon-actuated biomorphic hand of seed 000 slides 25-33 (handsdvi.grasp.tendons)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from handsdvi.errors import DataError, ModelError
from handsdvi.grasp import Contact, cone_violation, grasp_matrix
from handsdvi.grasp.tendons import (
    JOINT_NAMES,
    ROUTINGS,
    TRAJECTORIES,
    Ball,
    BiomorphicHand,
    TendonLimits,
    TendonRouting,
    TendonTaskResult,
    ball_wrench,
    ellipse_trajectory,
    rotate_trajectory,
    routing_analysis,
    run_tendon_task,
    solve_tendon_equilibrium,
    tendon_routing,
)

HAND = BiomorphicHand()
BALL = Ball()


@pytest.fixture(scope="module")
def results() -> dict[str, TendonTaskResult]:
    return {name: run_tendon_task(name) for name in TRAJECTORIES}


def _nominal_q() -> np.ndarray:
    return HAND.inverse_kinematics(BALL.nominal_center + BALL.contact_points(HAND))


# ----------------------------------------------------------------------------- kinematics
def test_fingertip_jacobian_matches_finite_differences(rng: np.random.Generator) -> None:
    h = 1e-6
    for _ in range(5):
        q = HAND.q_preferred + rng.uniform(-0.3, 0.3, 12)
        J = HAND.jacobian(q)
        Jfd = np.empty((9, 12))
        for j in range(12):
            dq = np.zeros(12)
            dq[j] = h
            Jfd[:, j] = (HAND.fingertips(q + dq) - HAND.fingertips(q - dq)).ravel() / (2 * h)
        assert np.allclose(J, Jfd, atol=1e-8)
        # block diagonal: a finger's tip moves with its own four joints only
        for k in range(3):
            mask = np.ones(12, bool)
            mask[4 * k : 4 * k + 4] = False
            assert np.all(J[3 * k : 3 * k + 3, mask] == 0.0)


def test_finger_geometry_saddle_and_phalanges(rng: np.random.Generator) -> None:
    q = HAND.q_preferred + rng.uniform(-0.2, 0.2, 12)
    for k, chain in enumerate(HAND.chains):
        W = chain.frames(q[4 * k : 4 * k + 4])
        p = W[:, :3, 3]
        # the saddle MCP: two intersecting, perpendicular axes at the base on the palm circle
        assert np.allclose(p[0], p[1])
        assert math.isclose(float(np.hypot(*p[0, :2])), HAND.palm_radius, rel_tol=1e-12)
        assert p[0, 2] == pytest.approx(0.0)
        z0 = W[0, :3, :3] @ chain.axes[0]
        z1 = W[1, :3, :3] @ chain.axes[1]
        assert abs(float(z0 @ z1)) < 1e-12
        # the two hinges are parallel to the MCP flexion axis; links have the stated lengths
        for i in (2, 3):
            assert np.allclose(W[i, :3, :3] @ chain.axes[i], z1)
        lengths = np.linalg.norm(np.diff(p[1:], axis=0), axis=1)
        assert np.allclose(lengths, HAND.phalanges)
    assert len(JOINT_NAMES) == 12 and JOINT_NAMES[5] == "index_mcp"


def test_inverse_kinematics_puts_the_tips_on_the_ball() -> None:
    targets = BALL.nominal_center + BALL.contact_points(HAND)
    q = HAND.inverse_kinematics(targets)
    assert np.allclose(HAND.fingertips(q), targets, atol=1e-9)
    assert np.all(q >= HAND.lower_limits) and np.all(q <= HAND.upper_limits)
    # the redundancy is resolved towards the preferred posture, not by the start
    q2 = HAND.inverse_kinematics(targets, q + 0.05)
    assert np.allclose(q, q2, atol=1e-6)


def test_inverse_kinematics_out_of_reach_raises_a_clear_error() -> None:
    far = BALL.nominal_center + BALL.contact_points(HAND) + [0.0, 0.0, 0.2]
    with pytest.raises(ModelError, match="did not converge"):
        HAND.inverse_kinematics(far)
    with pytest.raises(ModelError, match="ellipse, step"):
        run_tendon_task(ellipse_trajectory(semi_axes=(0.1, 0.05)))


# -------------------------------------------------------------------------------- routing
def test_routing_matrix_shape_and_structure() -> None:
    rt = tendon_routing()
    R = rt.R
    assert rt.name == "biomorphic10" and R.shape == (12, 10) and rt.n_tendons == 10
    assert not R.flags.writeable
    assert np.linalg.matrix_rank(R) == 10
    assert len(set(rt.tendon_names)) == 10
    for k in range(3):  # FDP, EXT, INT of finger k act on finger k only
        cols = R[:, 3 * k : 3 * k + 3]
        outside = np.delete(cols, np.s_[4 * k : 4 * k + 4], axis=0)
        assert np.all(outside == 0.0)
        fdp, ext, intr = cols[4 * k : 4 * k + 4].T
        assert np.all(fdp[1:] > 0) and np.all(ext[1:] < 0)  # flexor / extensor share a route
        assert intr[0] > 0 and intr[1] > 0 and np.all(intr[2:] < 0)  # intrinsic
    add = R[:, 9]
    assert np.all(add[0::4] < 0) and np.all(np.delete(add, np.s_[0::4]) == 0)  # adductor
    assert np.all(np.abs(R) <= 0.0101)  # moment arms within 10 mm
    assert tendon_routing("slides8").R.shape == (12, 8)
    assert tendon_routing("determinate9").R.shape == (12, 9)
    assert set(ROUTINGS) == {"biomorphic10", "determinate9", "slides8"}


def test_controllability_counts() -> None:
    q, c = _nominal_q(), BALL.nominal_center
    a10 = routing_analysis(HAND, tendon_routing("biomorphic10"), q, c)
    assert (a10.rank, a10.force_space_dim, a10.wrench_rank, a10.homogeneous_dim) == (10, 7, 6, 1)
    assert a10.controllable
    a9 = routing_analysis(HAND, tendon_routing("determinate9"), q, c)
    assert a9.wrench_rank == 6 and a9.homogeneous_dim == 0 and not a9.controllable
    a8 = routing_analysis(HAND, tendon_routing("slides8"), q, c)
    assert a8.force_space_dim <= 5 and a8.wrench_rank < 6 and not a8.controllable
    # any 8 tendons: dim F = rank R - 3 <= 5 < 6, whatever the moment arms
    rng = np.random.default_rng(8)
    for _ in range(5):
        R = rng.normal(scale=0.005, size=(12, 8))
        a = routing_analysis(
            HAND, TendonRouting("random8", R, tuple(f"t{i}" for i in range(8))), q, c
        )
        assert a.force_space_dim == 5 and a.wrench_rank == 5 and not a.controllable


# ------------------------------------------------------------------------------- the tasks
def test_trajectories() -> None:
    e = ellipse_trajectory()
    assert e.n_steps == 100 and e.phase[0] == 0.0 and e.phase[-1] == 1.0
    d = e.centers - BALL.nominal_center
    assert np.allclose((d[:, 0] / 0.02) ** 2 + (d[:, 2] / 0.01) ** 2, 1.0)
    assert np.all(d[:, 1] == 0.0) and np.allclose(e.rotations, np.eye(3))
    r = rotate_trajectory()
    assert np.allclose(r.centers, BALL.nominal_center)
    psi = np.arctan2(r.rotations[:, 1, 0], r.rotations[:, 0, 0])
    assert np.degrees(psi.max()) == pytest.approx(25.0, abs=0.1)
    assert np.degrees(psi.min()) == pytest.approx(-25.0, abs=0.1)
    assert np.allclose(r.rotations[:, 2], [0.0, 0.0, 1.0])  # about the vertical axis


@pytest.mark.parametrize("name", TRAJECTORIES)
def test_every_step_feasible_within_bounds(results: dict[str, TendonTaskResult], name: str) -> None:
    r = results[name]
    lim = r.limits
    assert r.all_feasible and set(r.status) == {"solved"}
    assert r.tensions.shape == (100, 10) and r.contact_forces.shape == (100, 3, 3)
    assert np.all(r.tensions >= lim.tension_min - 1e-7)
    assert np.all(r.tensions <= lim.tension_max + 1e-7)
    assert r.min_tension == pytest.approx(float(r.tensions.min()))
    assert r.max_tension == pytest.approx(float(r.tensions.max()))
    assert 1.0 - 1e-6 <= r.min_tension and r.max_tension < 10.0
    assert np.all(r.normal_forces >= lim.normal_min - 1e-6)
    assert np.all(r.normal_forces <= lim.normal_max + 1e-6)
    assert np.all(r.homogeneous_dim == 1)


@pytest.mark.parametrize("name", TRAJECTORIES)
def test_cones_and_equilibrium_hold_at_every_step(
    results: dict[str, TendonTaskResult], name: str
) -> None:
    r = results[name]
    R = r.routing.R
    local = BALL.contact_points(HAND)
    assert r.max_cone_violation <= 1e-6 and r.equilibrium_residual <= 1e-6
    for i in range(r.n_steps):
        q, c, f, t = r.joint_angles[i], r.centers[i], r.contact_forces[i], r.tensions[i]
        # the fingertips carry the contact points fixed in the ball frame
        targets = c + local @ r.rotations[i].T
        assert np.allclose(HAND.fingertips(q), targets, atol=1e-9)
        # an independent check of the equilibrium of the ball and of every joint
        contacts = [
            Contact(fg, 3, targets[k], (c - targets[k]) / np.linalg.norm(c - targets[k]), mu=0.8)
            for k, fg in enumerate(("thumb", "index", "middle"))
        ]
        G = grasp_matrix(contacts, c)
        assert np.linalg.norm(G @ f.ravel() + r.wrenches[i]) <= 1e-6
        assert np.linalg.norm(HAND.jacobian(q).T @ f.ravel() - R @ t) <= 1e-6
        assert float(np.max(cone_violation(contacts, f.ravel(), 0.5, 20.0))) <= 1e-6


@pytest.mark.parametrize("name", TRAJECTORIES)
def test_tensions_vary_smoothly(results: dict[str, TendonTaskResult], name: str) -> None:
    r = results[name]
    jumps = np.abs(np.diff(r.tensions, axis=0))
    assert float(jumps.max()) < 0.5  # N per step, for tensions of 1..5 N
    # the tasks are periodic: the last step is back at the first
    assert np.allclose(r.tensions[0], r.tensions[-1], atol=1e-6)
    assert np.allclose(r.joint_angles[0], r.joint_angles[-1], atol=1e-8)


def test_wrench_includes_gravity_and_inertia() -> None:
    w = ball_wrench(BALL, [1.0, 0.0, 0.0], [0.0, 0.0, 2.0])
    assert np.allclose(w, [-0.1, 0.0, -0.981, 0.0, 0.0, -2.0 * 0.4 * 0.1 * 0.03**2])
    r = run_tendon_task("ellipse", inertia=False, n_steps=10)
    assert np.allclose(r.wrenches, [0.0, 0.0, -0.981, 0.0, 0.0, 0.0])


def test_determinate9_has_nothing_to_optimise() -> None:
    r = run_tendon_task("rotate", routing="determinate9", n_steps=20)
    assert r.all_feasible and np.all(r.homogeneous_dim == 0)
    assert r.max_tension > 20.0  # no co-contraction to choose: the tensions are what they are


# ------------------------------------------------------------------------------ infeasible
def test_infeasible_cases_are_flagged_not_answered() -> None:
    low_tmax = run_tendon_task("ellipse", limits=TendonLimits(tension_max=3.0), n_steps=20)
    assert not low_tmax.feasible.any()
    assert np.all(np.isnan(low_tmax.tensions)) and math.isnan(low_tmax.max_tension)
    assert set(low_tmax.status) == {"infeasible"}
    slippery = run_tendon_task("ellipse", limits=TendonLimits(mu=0.01), n_steps=20)
    assert not slippery.all_feasible
    bad = ~slippery.feasible
    assert np.all(np.isnan(slippery.contact_forces[bad]))
    assert np.all(np.isfinite(slippery.tensions[~bad]))
    eight = run_tendon_task("ellipse", routing="slides8", n_steps=20)
    assert not eight.feasible.any()
    assert "unbalanceable" in eight.status


def test_single_step_solution() -> None:
    q, c = _nominal_q(), BALL.nominal_center
    w = ball_wrench(BALL)
    s = solve_tendon_equilibrium(HAND, tendon_routing(), q, c, w)
    assert s.feasible and s.tensions.shape == (10,) and s.homogeneous_dim == 1
    assert np.all(s.normal_forces > 0.5 - 1e-6)
    # by symmetry at the nominal pose the three fingers share the load equally
    assert np.allclose(s.contact_forces[:, 2], 0.981 / 3)
    # a wrench the fingertips cannot resist without more squeeze than allowed
    big = solve_tendon_equilibrium(HAND, tendon_routing(), q, c, 50 * w)
    assert not big.feasible and np.all(np.isnan(big.tensions))


# ------------------------------------------------------------------------------ bad input
def test_bad_input_raises_data_error() -> None:
    with pytest.raises(DataError, match="radius"):
        Ball(radius=-0.01)
    with pytest.raises(DataError, match="mass"):
        Ball(mass=0.0)
    with pytest.raises(DataError, match="mu"):
        TendonLimits(mu=0.0)
    with pytest.raises(DataError, match="mu"):
        TendonLimits(mu=-0.5)
    with pytest.raises(DataError, match="tension_min > tension_max"):
        TendonLimits(tension_min=5.0, tension_max=1.0)
    with pytest.raises(DataError, match="tension_min"):
        TendonLimits(tension_min=-1.0)
    with pytest.raises(DataError, match="normal_min"):
        TendonLimits(normal_min=3.0, normal_max=2.0)
    with pytest.raises(DataError, match="trajectory"):
        run_tendon_task("square")
    with pytest.raises(DataError, match="routing"):
        tendon_routing("twelve")
    with pytest.raises(DataError, match=r"\(12, m\)"):
        TendonRouting("bad", np.zeros((10, 3)), ("a", "b", "c"))
    with pytest.raises(DataError, match="phalanges"):
        BiomorphicHand(phalanges=(0.05, -0.04, 0.03))
    with pytest.raises(DataError, match="n_steps"):
        ellipse_trajectory(n_steps=1)
    with pytest.raises(DataError, match="q"):
        HAND.jacobian(np.zeros(11))
