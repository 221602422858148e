from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from handsdvi.errors import DataError, HandsDviWarning
from handsdvi.grasp import (
    LIMB_RADII,
    Contact,
    contact_frame,
    contact_offsets,
    contact_on_segment,
    selection_matrix,
)
from handsdvi.kinematics import ParadigmaticHand

P = [0.1, 0.0, 0.05]
N = [0.0, 0.0, 1.0]


def test_contact_stores_validated_values() -> None:
    c = Contact("Index", "middle", P, N, mu=0.7)
    assert c.finger == "index" and c.segment == 2 and c.segment_index == 2
    assert c.segment_name == "middle" and c.name == "index middle"
    assert c.dims == 3 and c.type == "pcwf" and c.mu == 0.7 and c.mu_torsion is None
    assert not c.point.flags.writeable and not c.normal.flags.writeable
    assert Contact("thumb", "metacarpal", P, N).segment == 1
    assert Contact("palm", 0, P, N).segment_name == "palm"
    assert "index" in repr(c)


@pytest.mark.parametrize(
    ("finger", "segment", "match"),
    [
        ("pinky", 1, "no link 'pinky'"),
        ("index", 0, "segments 1..3"),
        ("index", 4, "segments 1..3"),
        ("index", "metacarpal", "no segment 'metacarpal'"),
        ("thumb", "middle", "no segment 'middle'"),
        ("palm", 2, "single segment 0"),
        ("index", True, "expected an index"),
        ("index", 1.5, "expected an int or a str"),
    ],
)
def test_unknown_links_and_segments_are_refused(finger: str, segment: object, match: str) -> None:
    with pytest.raises(DataError, match=match):
        Contact(finger, segment, P, N)  # type: ignore[arg-type]


def test_zero_normal_is_an_error() -> None:
    with pytest.raises(DataError, match="zero vector"):
        Contact("index", 3, P, [0.0, 0.0, 0.0])


def test_far_from_unit_normal_is_an_error() -> None:
    with pytest.raises(DataError, match="normalise it"):
        Contact("index", 3, P, [0.0, 0.0, 2.0])


def test_nearly_unit_normal_is_normalised_with_a_warning() -> None:
    with pytest.warns(HandsDviWarning, match="was normalised"):
        c = Contact("index", 3, P, [0.0, 0.0, 1.05])
    assert np.allclose(c.normal, N)


def test_unit_normal_within_round_off_gives_no_warning() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        c = Contact("index", 3, P, np.array([0.6, 0.8, 0.0]) * (1 + 1e-12))
    assert np.linalg.norm(c.normal) == pytest.approx(1.0, abs=1e-15)


@pytest.mark.parametrize("mu", [0.0, -0.3, math.inf, math.nan, "0.5", True])
def test_bad_friction_is_refused(mu: object) -> None:
    with pytest.raises(DataError, match="mu"):
        Contact("index", 3, P, N, mu=mu)  # type: ignore[arg-type]


def test_soft_contact_needs_torsional_friction() -> None:
    with pytest.raises(DataError, match="mu_torsion"):
        Contact("index", 3, P, N, type="soft")
    with pytest.raises(DataError, match="mu_torsion"):
        Contact("index", 3, P, N, type="soft", mu_torsion=0.0)
    c = Contact("index", 3, P, N, type="soft", mu_torsion=0.004)
    assert c.dims == 4 and c.mu_torsion == 0.004


@pytest.mark.parametrize(
    ("point", "match"), [([1.0, 2.0], "3 numbers"), ([0, 0, math.nan], "finite"), ("x", "3")]
)
def test_bad_points_are_refused(point: object, match: str) -> None:
    with pytest.raises(DataError, match=match):
        Contact("index", 3, point, N)  # type: ignore[arg-type]


def test_unknown_type_is_refused() -> None:
    with pytest.raises(DataError, match="type"):
        Contact("index", 3, P, N, type="sticky")  # type: ignore[arg-type]


def test_contact_frame_is_right_handed_orthonormal_and_deterministic(
    rng: np.random.Generator,
) -> None:
    for _ in range(50):
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        R = contact_frame(n)
        assert np.allclose(R.T @ R, np.eye(3), atol=1e-14)
        assert np.linalg.det(R) == pytest.approx(1.0)
        assert np.allclose(R[:, 2], n)
        assert np.array_equal(R, contact_frame(n.copy()))
    for axis in np.eye(3):  # the tie cases
        R = contact_frame(axis)
        assert np.allclose(R.T @ R, np.eye(3))


def test_selection_matrices_per_type() -> None:
    n = np.array([0.0, 0.6, 0.8])
    H = selection_matrix(Contact("index", 3, P, n))
    assert np.array_equal(H, np.hstack([np.eye(3), np.zeros((3, 3))]))
    H = selection_matrix(Contact("index", 3, P, n, type="soft", mu_torsion=0.01))
    assert H.shape == (4, 6) and np.allclose(H[3], [0, 0, 0, 0, 0.6, 0.8])
    assert np.array_equal(selection_matrix(Contact("index", 3, P, n, type="complete")), np.eye(6))
    cs = [
        Contact("index", 3, P, n),
        Contact("index", 3, P, n, type="soft", mu_torsion=0.01),
        Contact("index", 3, P, n, type="complete"),
    ]
    assert contact_offsets(cs) == (0, 3, 7, 13)


def test_contact_on_segment_lies_on_the_limb_cylinder(rng: np.random.Generator) -> None:
    hand = ParadigmaticHand()
    lo, hi = hand.limits.T
    for _ in range(20):
        q = rng.uniform(lo, hi)
        for finger in ("thumb", "index", "little"):
            for seg in (1, 2, 3):
                t, roll = rng.uniform(0, 1), rng.uniform(-1.5, 1.5)
                c = contact_on_segment(hand, q, finger, seg, t=t, roll=roll, mu=0.8)
                W = hand.segment_frames(q)[finger]
                a, b = W[seg, :3, 3], W[seg + 1, :3, 3]
                axis = (b - a) / np.linalg.norm(b - a)
                foot = a + ((c.point - a) @ axis) * axis
                assert np.linalg.norm(c.point - foot) == pytest.approx(LIMB_RADII[finger][seg - 1])
                assert abs(c.normal @ axis) < 1e-12  # normal perpendicular to the bone
                assert np.allclose(c.point - foot, LIMB_RADII[finger][seg - 1] * c.normal)
                assert c.mu == 0.8


def test_contact_on_segment_palmar_side_at_zero_roll() -> None:
    hand = ParadigmaticHand()
    c = contact_on_segment(hand, np.zeros(20), "index", "distal")
    assert np.allclose(c.normal, [0, 0, 1])  # the pad of a straight finger faces +z


def test_contact_on_segment_validates() -> None:
    hand = ParadigmaticHand()
    with pytest.raises(DataError, match="fraction"):
        contact_on_segment(hand, np.zeros(20), "index", 2, t=1.5)
    with pytest.raises(DataError, match="finger"):
        contact_on_segment(hand, np.zeros(20), "palm", 0)
    with pytest.raises(DataError, match="shape"):
        contact_on_segment(hand, np.zeros(15), "index", 2)
