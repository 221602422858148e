from __future__ import annotations

import math

import numpy as np
import pytest
from _grasp_helpers import sphere_contacts, spread_contacts

from handsdvi.errors import DataError
from handsdvi.grasp import (
    Contact,
    ashtray_grasp,
    cherry_grasp,
    contact_on_segment,
    grasp_matrix,
    hand_jacobian,
    internal_force_basis,
    is_force_closure,
    isotropy,
    manipulability_volume,
    min_singular_value,
    optimize_grasp_forces,
    primitive_wrenches,
    singularity_distance,
)
from handsdvi.kinematics import ParadigmaticHand


def test_singular_value_indices(rng: np.random.Generator) -> None:
    G = grasp_matrix(spread_contacts(4, radius=0.05), np.zeros(3))
    s = np.linalg.svd(G, compute_uv=False)
    assert min_singular_value(G) == pytest.approx(s[-1])
    assert isotropy(G) == pytest.approx(s[-1] / s[0])
    assert 0.0 < isotropy(G) <= 1.0
    # scaling the moment rows by the object size makes the index size-independent
    G2 = grasp_matrix(spread_contacts(4, radius=0.10), np.zeros(3))
    assert isotropy(G, length=0.05) == pytest.approx(isotropy(G2, length=0.10))
    G_line = grasp_matrix(
        [
            Contact("index", 3, [0.02, 0, 0], [-1, 0, 0]),
            Contact("thumb", 3, [-0.02, 0, 0], [1, 0, 0]),
        ],
        np.zeros(3),
    )
    assert min_singular_value(G_line) == pytest.approx(0.0, abs=1e-12)
    assert isotropy(G_line) == pytest.approx(0.0, abs=1e-12)
    with pytest.raises(DataError, match="length"):
        isotropy(G, length=0.0)
    with pytest.raises(DataError, match="grasp matrix"):
        min_singular_value(np.ones((5, 3)))


def test_manipulability_volume_and_singularity_distance() -> None:
    J = np.diag([1.0, 2.0, 3.0])
    assert manipulability_volume(J) == pytest.approx(4.0 / 3.0 * math.pi * 6.0)
    assert manipulability_volume(np.array([[2.0, 0.0]])) == pytest.approx(2.0 * 2.0)  # a segment
    assert singularity_distance(J) == pytest.approx(1.0)
    assert singularity_distance(np.array([[1.0, 1.0], [1.0, 1.0]])) == pytest.approx(0.0, abs=1e-12)
    with pytest.raises(DataError, match="2-D"):
        singularity_distance(np.ones(3))
    # a joint that moves nothing makes J rank-deficient unless it is dropped
    Jz = np.hstack([J, np.zeros((3, 1))])
    assert singularity_distance(Jz) == pytest.approx(1.0)  # 3 rows: min(d, n) = 3
    Jt = np.vstack([np.hstack([J, np.zeros((3, 1))]), np.zeros((1, 4))]).T  # (4, 4)
    assert singularity_distance(Jt) == 0.0
    assert singularity_distance(Jt, active_only=True) == pytest.approx(1.0)
    assert manipulability_volume(Jt, active_only=True) == pytest.approx(manipulability_volume(J))
    with pytest.raises(DataError, match="every entry is zero"):
        singularity_distance(np.zeros((2, 2)), active_only=True)


def test_a_straight_finger_is_at_distance_zero_from_a_singularity() -> None:
    hand = ParadigmaticHand()
    tip = contact_on_segment(hand, np.zeros(20), "index", 3, t=1.0, radius=0.0)
    J = hand_jacobian(hand, np.zeros(20), [tip], check=False)[:, 4:8]
    assert singularity_distance(J) < 1e-12
    Jf = hand_jacobian(hand, np.full(20, 0.6), [tip], check=False)[:, 4:8]
    assert singularity_distance(Jf) > 1e-3


def test_classical_force_closure_cases() -> None:
    # two opposed hard fingers: rank 5, never force closure
    two = [
        Contact("index", 3, [0.02, 0, 0], [-1, 0, 0]),
        Contact("thumb", 3, [-0.02, 0, 0], [1, 0, 0]),
    ]
    t = is_force_closure(two, np.zeros(3))
    assert not t.force_closure and t.rank == 5
    # two opposed soft fingers: the torsion closes the gap
    soft = [Contact(c.finger, 3, c.point, c.normal, type="soft", mu_torsion=0.005) for c in two]
    assert is_force_closure(soft, np.zeros(3)).force_closure
    # three evenly spread hard fingers on the equator with friction
    eq = [
        Contact(
            "index", 3, [0.03 * math.cos(a), 0.03 * math.sin(a), 0], [-math.cos(a), -math.sin(a), 0]
        )
        for a in (0, 2 * math.pi / 3, 4 * math.pi / 3)
    ]
    assert is_force_closure(eq, np.zeros(3)).force_closure
    # the same contacts all on one side of the object are not
    side = [
        Contact(
            "index", 3, [0.03 * math.cos(a), 0.03 * math.sin(a), 0], [-math.cos(a), -math.sin(a), 0]
        )
        for a in (0, 0.3, 0.6)
    ]
    assert not is_force_closure(side, np.zeros(3)).force_closure
    assert primitive_wrenches(eq, np.zeros(3), sides=6).shape == (6, 18)


def test_the_cherry_and_the_ashtray_are_force_closure_with_independent_joints() -> None:
    for g in (cherry_grasp(), ashtray_grasp()):
        t = is_force_closure(g.contacts, g.center)
        assert t.force_closure and t.margin > 0 and t.rank == 6


def test_force_closure_test_agrees_with_the_optimiser(rng: np.random.Generator) -> None:
    """Force closure <=> rank G = 6 and an internal force strictly inside the pyramids."""
    agree = {True: 0, False: 0}
    for _ in range(40):
        nc = int(rng.integers(2, 5))
        cs = sphere_contacts(rng, nc, mu=float(rng.uniform(0.2, 0.8)))
        center = (0.1, 0.0, 0.05)
        G = grasp_matrix(cs, center)
        N = internal_force_basis(G)
        fc = is_force_closure(cs, center, sides=8).force_closure
        # strictly inside: a unit normal force everywhere, inside an 8-pyramid shrunk by 1 %
        shrunk = [Contact(c.finger, 3, c.point, c.normal, mu=0.99 * c.mu) for c in cs]
        r = optimize_grasp_forces(
            shrunk,
            G,
            np.zeros(6),
            N,
            np.zeros(G.shape[1]),
            normal_min=1.0,
            method="lp",
            pyramid_sides=8,
        )
        expected = bool(np.linalg.matrix_rank(G) == 6 and r.force_closure)
        assert fc == expected
        agree[fc] += 1
    assert agree[True] >= 3 and agree[False] >= 3
