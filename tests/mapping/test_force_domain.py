"""The force-domain synergy mapping and its comparison with the kinematic mappings (issue 10)."""

from __future__ import annotations

import warnings
from functools import cache

import numpy as np
import pytest

pytest.importorskip("mujoco")

from handsdvi.devices.hands import open_hand, shared_hand_path
from handsdvi.errors import DataError, HandsDviWarning, ModelError
from handsdvi.grasp import (
    Grasp,
    ashtray_grasp,
    cherry_grasp,
    compliance,
    contact_stiffness,
    controllable_internal_forces,
    joint_stiffness,
    paradigmatic_synergies,
    quasi_static,
)
from handsdvi.grasp.forces import _principal_cosines
from handsdvi.mapping import ActuatedHand, HandPair
from handsdvi.mapping.compare import (
    FORCE_ANCHORED,
    FORCE_DOMAIN,
    KINEMATIC_MAPPINGS,
    MappingComparison,
    compare_mappings,
    kinematic_synergies,
)
from handsdvi.mapping.force_domain import (
    ForceDomainMapping,
    RobotGrasp,
    align_rotation,
    contact_transfer,
    force_domain_synergies,
    internal_force_map,
    reproduce_internal_forces,
    robot_grasp,
)

HANDS = ["three-finger", "allegro-right", "barrett"]
GRASPS = {"cherry": cherry_grasp, "ashtray": ashtray_grasp}


def _pair(name: str) -> HandPair:
    if name != "three-finger" and shared_hand_path(name) is None:
        pytest.skip("../shared/hands not found (set HANDSDVI_SHARED to its path)")
    return _pair_cached(name)


@cache
def _pair_cached(name: str) -> HandPair:
    return HandPair(ActuatedHand(open_hand(name)))


@cache
def _human(grasp: str) -> Grasp:
    return GRASPS[grasp]()


@cache
def _S() -> np.ndarray:
    return np.asarray(paradigmatic_synergies()[0].S)  # SynGrasp, or the fallback basis


@cache
def _rg(hand: str, grasp: str) -> RobotGrasp:
    return robot_grasp(_pair_cached(hand), _human(grasp))


@cache
def _comparison(hand: str, grasp: str) -> MappingComparison:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", HandsDviWarning)
        return compare_mappings(_pair_cached(hand), _human(grasp), _S(), rg=_rg(hand, grasp))


# --------------------------------------------------------------------- eq. (1): P J S


@pytest.mark.parametrize("grasp", list(GRASPS))
def test_internal_force_map_is_the_quasi_static_response(grasp: str) -> None:
    """``P J S dsigma`` equals the hand-object quasi-statics of stiffness.py (slides 8-12) and
    spans the controllable subspace E of forces.py (slide 14)."""
    g = _human(grasp)
    S = _S()[:, :4]
    PJ = internal_force_map(g, 1000.0, 1.0)
    assert np.allclose(g.G @ PJ, 0.0, atol=1e-9 * np.abs(PJ).max())
    Kc = contact_stiffness(g.contacts, 1000.0)
    Kq = joint_stiffness(1.0, 20)
    dsigma = np.array([0.02, -0.01, 0.005, 0.01])
    qs = quasi_static(g.G, g.J, Kc, Kq, S, dsigma, np.zeros(6))
    assert np.allclose(PJ @ S @ dsigma, qs.dlam, rtol=1e-7, atol=1e-10)
    E = controllable_internal_forces(g.G, g.J, S, compliance(Kc, g.J, Kq))
    U, sv, _ = np.linalg.svd(PJ @ S, full_matrices=False)
    mine = U[:, sv > 1e-9 * sv[0]]
    assert mine.shape[1] == E.shape[1]
    assert np.allclose(_principal_cosines(mine, E), 1.0, atol=1e-7)


def test_align_rotation_takes_a_onto_b() -> None:
    rng = np.random.default_rng(10)
    for _ in range(20):
        a, b = (v / np.linalg.norm(v) for v in rng.normal(size=(2, 3)))
        Q = align_rotation(a, b)
        assert np.allclose(Q @ a, b, atol=1e-12)
        assert np.allclose(Q.T @ Q, np.eye(3), atol=1e-12) and np.linalg.det(Q) == pytest.approx(1)
    a = np.array([0.0, 0.0, 1.0])
    Q = align_rotation(a, -a)  # opposite: a half turn
    assert np.allclose(Q @ a, -a) and np.linalg.det(Q) == pytest.approx(1.0)
    assert np.allclose(align_rotation(a, a), np.eye(3))


def test_reproduce_internal_forces_recovers_reachable_targets() -> None:
    """Eq. (2) with targets the robot can produce: the forces are reproduced exactly."""
    rng = np.random.default_rng(3)
    A = rng.normal(size=(12, 7)) @ np.diag([1, 1, 1, 1, 1, 0.1, 0.0])  # rank 6
    S_true = rng.normal(size=(7, 4))
    S = reproduce_internal_forces(A, A @ S_true)
    assert np.allclose(A @ S, A @ S_true, rtol=1e-6, atol=1e-9)
    assert np.linalg.norm(S) <= np.linalg.norm(S_true) + 1e-9  # the smallest among equals
    with pytest.raises(DataError, match="same d"):
        reproduce_internal_forces(A, np.zeros((5, 2)))
    with pytest.raises(DataError, match="ridge"):
        reproduce_internal_forces(A, A @ S_true, ridge=0.0)


# --------------------------------------------------------------------- the same object


@pytest.mark.parametrize("hand", ["three-finger", "allegro-right"])
def test_link_point_jacobian_matches_finite_differences(hand: str) -> None:
    from handsdvi.mapping.force_domain import _LinkPoints

    pair = _pair(hand)
    pts = _LinkPoints(pair.robot.hand)  # type: ignore[attr-defined]
    rng = np.random.default_rng(7)
    lo, hi = pair.robot.lower, pair.robot.upper
    a = lo + (hi - lo) * rng.uniform(0.2, 0.8, size=lo.size)
    pts.pose(a)
    for j in range(len(pair.robot.human_fingers)):
        for body, b0, b1 in pts.links(j):
            pts.add(body, b0 + 0.3 * (b1 - b0))
    J = pts.jacobian(a, pts.positions(a))
    h = 1e-6
    fd = np.column_stack(
        [
            (pts.positions(a + h * e) - pts.positions(a - h * e)).ravel() / (2 * h)
            for e in np.eye(a.size)
        ]
    )
    assert np.allclose(J, fd, atol=1e-7)


@pytest.mark.parametrize("grasp", list(GRASPS))
def test_robot_grasp_puts_the_three_finger_hand_on_the_same_object(grasp: str) -> None:
    pair = _pair("three-finger")
    human = _human(grasp)
    rg = _rg("three-finger", grasp)
    g = rg.grasp
    shared = [c for c in human.contacts if c.finger in pair.robot.human_fingers]
    assert len(g.contacts) == len(shared) == len(rg.human_contacts)  # cherry 3, ashtray 7
    assert rg.placement_error < 5e-3  # m off the sphere
    assert g.object_radius == pytest.approx(pair.s * human.object_radius)
    for c in g.contacts:  # normals into the object, through its centre
        d = g.center - c.point
        assert np.allclose(c.normal, d / np.linalg.norm(d))
        assert c.finger in _body_names(pair)
    # the same external wrench, seen from the robot's palm
    assert np.allclose(g.wrench[:3], pair.R @ human.wrench[:3])
    assert np.linalg.norm(g.wrench) == pytest.approx(np.linalg.norm(human.wrench))
    assert np.allclose(rg.a, np.clip(rg.a, pair.robot.lower, pair.robot.upper))
    T = contact_transfer(rg, pair.R)
    assert np.allclose(g.G @ T, 0.0, atol=1e-12)


def _body_names(pair: HandPair) -> set[str]:
    model = pair.robot.hand.model  # type: ignore[attr-defined]
    return {model.body(i).name for i in range(model.nbody)}


def test_the_transfer_is_the_rotation_where_the_directions_match() -> None:
    """Allegro on the cherry reaches the human's contact directions: T_0 = R on each contact,
    and the human's internal forces stay internal (their norm is kept)."""
    pair = _pair("allegro-right")
    rg = _rg("allegro-right", "cherry")
    assert rg.placement_error < 1e-3 and rg.direction_error < 20.0
    human = rg.human
    Bh = internal_force_map(human) @ _S()
    B = contact_transfer(rg, pair.R) @ Bh
    kept = np.linalg.norm(B, axis=0) / np.linalg.norm(Bh, axis=0)
    assert np.all(kept > 0.9), kept


def test_three_finger_reproduces_the_cherry_forces_exactly() -> None:
    """Three contacts: ker G_r is 3-D and every internal force is controllable, so eq. (2)
    reproduces the transferred human forces to round-off."""
    pair = _pair("three-finger")
    rg = _rg("three-finger", "cherry")
    S_r = force_domain_synergies(pair, rg, _S())
    A = internal_force_map(rg.grasp) @ rg.C
    B = contact_transfer(rg, pair.R) @ internal_force_map(rg.human) @ _S()
    assert np.linalg.norm(A @ S_r - B) <= 1e-6 * np.linalg.norm(B)


def test_bad_inputs_are_refused() -> None:
    pair = _pair("three-finger")
    with pytest.raises(DataError, match=r"\(20, k\)"):
        force_domain_synergies(pair, _rg("three-finger", "cherry"), np.zeros((15, 3)))
    with pytest.raises(DataError, match="paradigmatic"):
        robot_grasp(pair, _rg("three-finger", "cherry").grasp)  # a robot grasp is no human one
    jaw = HandPair(ActuatedHand(open_hand("parallel-jaw")))  # thumb + index
    ring_only = Grasp(
        hand=_human("ashtray").hand,
        q=_human("ashtray").q,
        contacts=tuple(c for c in _human("ashtray").contacts if c.finger in ("ring", "little")),
        center=_human("ashtray").center,
        wrench=np.zeros(6),
    )
    with pytest.raises(ModelError, match="fewer than two"):
        robot_grasp(jaw, ring_only)
    with pytest.raises(DataError, match="unknown"):
        compare_mappings(pair, _human("cherry"), _S(), mappings=["no-such-mapping"])
    with pytest.raises(DataError, match="step"):
        kinematic_synergies(
            ForceDomainMapping(pair, _human("cherry"), _S()), _human("cherry").q, _S(), step=0
        )


def test_force_domain_mapping_is_linear_about_the_grasp() -> None:
    pair = _pair("three-finger")
    human = _human("cherry")
    m = ForceDomainMapping(pair, human, _S()[:, :3])
    assert np.allclose(m.map(np.asarray(human.q)), m.robot_grasp.a)
    # a small move along the human synergies moves the robot along S_r
    z = np.array([1e-3, -2e-3, 5e-4])
    a = m.map(np.asarray(human.q) + _S()[:, :3] @ z)
    a_g = m.robot_grasp.a
    inside = (a_g > pair.robot.lower + 0.05) & (a_g < pair.robot.upper - 0.05)
    assert inside.sum() >= 2
    assert np.allclose((a - a_g)[inside], (m.S_r @ z)[inside], atol=1e-12)
    J = kinematic_synergies(m, human.q, _S()[:, :3], step=1e-4)
    assert np.allclose(J[inside], m.S_r[inside], rtol=1e-6, atol=1e-9)


# --------------------------------------------------------------------- the must-show


@pytest.mark.parametrize("grasp", list(GRASPS))
@pytest.mark.parametrize("hand", HANDS)
def test_force_domain_keeps_force_closure_at_no_higher_cost(hand: str, grasp: str) -> None:
    """Issue 10's must-show: wherever a kinematic mapping is force closure, the force-domain
    mapping is too, at a cost no higher. With every synergy engaged it holds for eq. (2); the
    anchored variant holds it at every count (by design: its first synergy is the robot's own
    optimal squeeze). Eq. (2) count by count does not always: see the next test."""
    _pair(hand)
    cmp = _comparison(hand, grasp)
    assert set(KINEMATIC_MAPPINGS) <= set(cmp.names)
    plain = cmp.dominance(FORCE_DOMAIN)
    assert plain.full_set, plain.violations
    anchored = cmp.dominance(FORCE_ANCHORED)
    assert anchored.every_count, anchored.violations
    # nobody beats independent actuators; the anchored variant reaches them within 2 %
    ind = cmp.independent
    for name in cmp.names:
        fc, cost = cmp.force_closure(name), cmp.cost(name)
        if ind.force_closure:
            assert np.all(cost[fc] >= ind.cost * (1 - 1e-6))
        else:
            assert not fc.any()  # no synergies can do what independent actuators cannot
    if ind.force_closure:
        assert cmp.first_force_closure(FORCE_ANCHORED) == 1
        assert cmp.cost(FORCE_ANCHORED)[0] <= 1.02 * ind.cost


@pytest.mark.parametrize("hand", HANDS)
def test_on_the_cherry_eq2_is_force_closure_from_one_synergy(hand: str) -> None:
    """The precision grasp: eq. (2) alone (the human's internal forces reproduced, in the
    contact frames) is force closure from one synergy on every hand, so wherever a kinematic
    mapping is, count by count. (Its cost is not always the lowest: a kinematic mapping can
    be a few per cent cheaper at one count, e.g. ``auto`` on the three-finger hand at 2.)"""
    _pair(hand)
    cmp = _comparison(hand, "cherry")
    assert cmp.first_force_closure(FORCE_DOMAIN) == 1
    assert cmp.force_closure(FORCE_DOMAIN).all()
    for name in cmp.kinematic:
        fc = cmp.force_closure(name)
        assert np.all(cmp.cost(FORCE_DOMAIN)[fc] <= 1.1 * cmp.cost(name)[fc]), name


def test_ashtray_on_hands_with_seven_actuators_is_never_force_closure() -> None:
    """A real limit, not a tuning: the three-finger hand holds the ashtray with 7 link contacts
    (15 internal-force directions) and 7 actuators; with the 0.1 N normal bound no choice of
    synergies, independent actuators included, makes it force closure."""
    cmp = _comparison("three-finger", "ashtray")
    assert len(cmp.robot_grasp.grasp.contacts) == 7
    assert not cmp.independent.force_closure
    assert all(cmp.first_force_closure(n) is None for n in cmp.names)
