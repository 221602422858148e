from __future__ import annotations

import math

import numpy as np
import pytest

from handsdvi.control.wrist import (
    OneEuroFilter,
    QuaternionOneEuroFilter,
    WristMap,
    WristPipeline,
    check_quaternion,
    matrix_from_quat,
    one_euro_alpha,
    quat_conjugate,
    quat_from_matrix,
    quat_from_rotvec,
    quat_multiply,
    rotvec_from_quat,
)
from handsdvi.errors import DataError

FS = 120.0  # Optitrack rate


def _angle(qa: np.ndarray, qb: np.ndarray) -> float:
    """Angle between two rotations, rad (sign-tolerant)."""
    return float(np.linalg.norm(rotvec_from_quat(quat_multiply(quat_conjugate(qa), qb))))


def _run(f: OneEuroFilter, x: np.ndarray, t: np.ndarray) -> np.ndarray:
    return np.array([f.step(xi, ti).copy() for xi, ti in zip(x, t, strict=True)])


# ---------------------------------------------------------------------- helpers
def test_quaternion_helpers_round_trip() -> None:
    rng = np.random.default_rng(0)
    for _ in range(20):
        r = rng.normal(0, 1.0, 3)
        r *= min(1.0, 3.0 / np.linalg.norm(r))  # angle < pi
        q = quat_from_rotvec(r)
        assert np.linalg.norm(q) == pytest.approx(1.0, abs=1e-12)
        np.testing.assert_allclose(rotvec_from_quat(q), r, atol=1e-10)
        R = matrix_from_quat(q)
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
        q2 = quat_from_matrix(R)
        assert abs(float(np.dot(q, q2))) == pytest.approx(1.0, abs=1e-12)
        # q and -q give the same rotation vector
        np.testing.assert_allclose(rotvec_from_quat(-q), r, atol=1e-10)
    a, b = quat_from_rotvec([0.3, 0, 0]), quat_from_rotvec([0, 0.5, 0])
    np.testing.assert_allclose(
        matrix_from_quat(quat_multiply(a, b)), matrix_from_quat(a) @ matrix_from_quat(b), atol=1e-12
    )


def test_check_quaternion_normalises_and_refuses() -> None:
    np.testing.assert_allclose(check_quaternion("q", [2.0, 0, 0, 0]), [1, 0, 0, 0])
    with pytest.raises(DataError, match="norm"):
        check_quaternion("q", [0.0, 0.0, 0.0, 1e-4])
    with pytest.raises(DataError, match="4 finite"):
        check_quaternion("q", [1.0, math.nan, 0.0, 0.0])


# ---------------------------------------------------------------------- one-euro on vectors
def test_alpha_formula() -> None:
    # alpha = 1 / (1 + tau / Te), tau = 1 / (2 pi fc)  (Casiez 2012)
    tau = 1.0 / (2 * math.pi * 3.0)
    assert one_euro_alpha(3.0, 0.01) == pytest.approx(1.0 / (1.0 + tau / 0.01))


def test_one_euro_reduces_jitter_on_a_noisy_constant() -> None:
    rng = np.random.default_rng(0)
    n = int(10 * FS)
    t = np.arange(n) / FS
    x = np.array([0.3, -0.1, 0.5]) + rng.normal(0.0, 0.002, (n, 3))  # 2 mm per axis
    y = _run(OneEuroFilter(1.0, 20.0, 1.0), x, t)
    ratio = y[120:].std(axis=0).mean() / x[120:].std(axis=0).mean()
    assert ratio < 0.25  # measured 0.20: 2.0 mm -> 0.40 mm
    np.testing.assert_allclose(y[120:].mean(axis=0), [0.3, -0.1, 0.5], atol=3e-4)


def test_one_euro_lags_little_on_a_ramp() -> None:
    n = int(10 * FS)
    t = np.arange(n) / FS
    v = 0.2  # m/s
    x = np.stack([v * t, -0.5 * v * t, np.zeros(n)], axis=1)
    f = OneEuroFilter(1.0, 20.0, 1.0)
    lag = float(np.linalg.norm(x[-1] - _run(f, x, t)[-1]))
    speed = v * math.hypot(1.0, 0.5)
    # steady lag of an exponential smoother: v tau, tau = 1 / (2 pi (fc_min + beta |v|))
    assert lag == pytest.approx(speed / (2 * math.pi * (1.0 + 20.0 * speed)), rel=0.01)
    fixed = float(np.linalg.norm(x[-1] - _run(OneEuroFilter(1.0, 0.0, 1.0), x, t)[-1]))
    assert fixed == pytest.approx(speed / (2 * math.pi), rel=0.01)
    assert lag < 0.2 * fixed  # 6.9 mm instead of 35.6 mm
    assert f.cutoff == pytest.approx(1.0 + 20.0 * speed, rel=1e-3)


def test_one_euro_first_sample_repeated_time_and_buffers() -> None:
    f = OneEuroFilter(1.0, 0.0, 1.0, dim=2)
    out = f.step(np.array([1.0, 2.0]), 0.0)
    np.testing.assert_array_equal(out, [1.0, 2.0])  # passed through
    out2 = f.step(np.array([5.0, 5.0]), 0.0)  # same time stamp: ignored
    np.testing.assert_array_equal(out2, [1.0, 2.0])
    out3 = f.step(np.array([5.0, 5.0]), 0.01)
    assert np.shares_memory(out, out3)  # one buffer, no allocation per step
    assert not out3.flags.writeable
    assert 1.0 < out3[0] < 5.0
    with pytest.raises(DataError, match="min_cutoff"):
        OneEuroFilter(0.0)
    with pytest.raises(DataError, match="beta"):
        OneEuroFilter(1.0, -1.0)


# ---------------------------------------------------------------------- one-euro on quaternions
def test_quaternion_filter_unit_norm_sign_flips_and_jitter() -> None:
    rng = np.random.default_rng(1)
    n = int(10 * FS)
    t = np.arange(n) / FS
    q0 = quat_from_rotvec([0.3, -0.2, 1.0])
    sig = math.radians(1.0) / math.sqrt(3.0)  # 1 degree rms
    noisy = [quat_multiply(q0, quat_from_rotvec(rng.normal(0, sig, 3))) for _ in range(n)]
    fa, fb = QuaternionOneEuroFilter(1.0, 2.0, 1.0), QuaternionOneEuroFilter(1.0, 2.0, 1.0)
    err_in, err_out = [], []
    for k in range(n):
        qa = fa.step(noisy[k], t[k])
        qb = fb.step(-noisy[k] if k % 2 else noisy[k], t[k])  # every other sample flipped
        assert np.linalg.norm(qb) == pytest.approx(1.0, abs=1e-12)
        np.testing.assert_allclose(qb, qa, atol=1e-12)  # flips invisible, no hemisphere jump
        if k > 120:
            err_in.append(_angle(q0, noisy[k]))
            err_out.append(_angle(q0, qa))
    rms_in = math.degrees(math.sqrt(np.mean(np.square(err_in))))
    rms_out = math.degrees(math.sqrt(np.mean(np.square(err_out))))
    assert rms_in == pytest.approx(1.0, rel=0.1)
    assert rms_out < 0.25  # measured 0.17 deg


def test_quaternion_filter_tracks_a_steady_rotation_with_small_lag() -> None:
    n = int(5 * FS)
    t = np.arange(n) / FS
    w = 1.0  # rad/s about a fixed axis
    axis = np.array([0.0, 0.6, 0.8])
    f = QuaternionOneEuroFilter(1.0, 2.0, 1.0)
    for k in range(n):
        out = f.step(quat_from_rotvec(w * t[k] * axis), t[k])
    lag = _angle(quat_from_rotvec(w * t[-1] * axis), out)
    assert lag == pytest.approx(w / (2 * math.pi * (1.0 + 2.0 * w)), rel=0.02)  # 0.053 rad
    np.testing.assert_allclose(f.angular_velocity, w * axis, atol=1e-3)


# ---------------------------------------------------------------------- map and clamp
def _map(**kw: object) -> WristMap:
    q_bt = quat_from_rotvec([0.0, 0.0, math.pi / 2])  # tracker turned 90 deg about z
    args: dict[str, object] = {
        "rotation": q_bt,
        "translation": (1.0, 0.0, 0.5),
        "scale": 2.0,
        "reference": (0.5, 0.0, 0.5),
        "workspace_lo": (0.0, -1.0, 0.1),
        "workspace_hi": (1.0, 1.0, 1.0),
    }
    args.update(kw)
    return WristMap(**args)  # type: ignore[arg-type]


def test_wrist_map_transforms_scales_and_clamps_with_a_flag() -> None:
    m = _map()
    p, q = np.zeros(3), np.zeros(4)
    # tracker (0.1, 0, 0) -> base R p + t = (1, 0.1, 0.5) -> scaled about c: (1.5, 0.2, 0.5)
    clamped = m.map(np.array([0.1, 0.0, 0.0]), np.array([1.0, 0, 0, 0]), p, q)
    assert clamped
    np.testing.assert_allclose(p, [1.0, 0.2, 0.5], atol=1e-12)  # x clipped to 1.0
    clamped = m.map(np.array([0.0, 0.6, 0.0]), np.array([1.0, 0, 0, 0]), p, q)
    # (0, 0.6, 0) -> (1 - 0.6, 0, 0.5) = (0.4, 0, 0.5) -> c + 2 (p - c) = (0.3, 0, 0.5)
    assert not clamped
    np.testing.assert_allclose(p, [0.3, 0.0, 0.5], atol=1e-12)
    np.testing.assert_allclose(q, m.q_bt, atol=1e-12)  # identity wrist -> the frame rotation
    # the reference point is fixed under scaling
    pt, qt = m.inverse([0.5, 0.0, 0.5], [1.0, 0, 0, 0])
    assert not m.map(pt, qt, p, q)
    np.testing.assert_allclose(p, [0.5, 0.0, 0.5], atol=1e-12)
    # a rotation matrix works like its quaternion
    m2 = _map(rotation=matrix_from_quat(m.q_bt))
    np.testing.assert_allclose(m2.R_bt, m.R_bt, atol=1e-12)


def test_wrist_map_inverse_round_trip_with_offset() -> None:
    rng = np.random.default_rng(2)
    m = _map(orientation_offset=quat_from_rotvec([math.pi, 0, 0]), scale=1.3)
    p, q = np.zeros(3), np.zeros(4)
    for _ in range(10):
        pb = rng.uniform([0.1, -0.9, 0.2], [0.9, 0.9, 0.9])
        qb = quat_from_rotvec(rng.normal(0, 1, 3))
        pt, qt = m.inverse(pb, qb)
        assert not m.map(pt, qt, p, q)
        np.testing.assert_allclose(p, pb, atol=1e-12)
        assert _angle(q, qb) < 1e-9


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"rotation": np.diag([1.0, 1.0, -1.0])}, "proper rotation"),
        ({"rotation": (0.0, 0.0, 0.0, 0.0)}, "norm"),
        ({"scale": 0.0}, "scale"),
        ({"workspace_lo": (2.0, -1.0, 0.1)}, "workspace_lo < workspace_hi"),
        ({"translation": (0.0, math.nan, 0.0)}, "translation"),
    ],
)
def test_wrist_map_refuses_bad_parameters(kw: dict[str, object], match: str) -> None:
    with pytest.raises(DataError, match=match):
        _map(**kw)


# ---------------------------------------------------------------------- pipeline guard
def test_pipeline_holds_on_nan_and_refuses_zero_quaternions() -> None:
    pipe = WristPipeline(WristMap(workspace_lo=(-5, -5, -5), workspace_hi=(5, 5, 5)))
    assert not pipe.ready
    assert not pipe.step([math.nan, 0, 0], [1, 0, 0, 0], 0.0)  # nothing to hold yet
    assert not pipe.ready and pipe.held
    assert pipe.step([0.1, 0.2, 0.3], [1, 0, 0, 0], 0.01)
    assert pipe.ready and not pipe.held
    good_p, good_q = pipe.position.copy(), pipe.quaternion.copy()
    for k, (p, q) in enumerate(
        [
            ([math.nan, 0.2, 0.3], [1, 0, 0, 0]),
            ([0.1, 0.2, 0.3], [math.nan, 0, 0, 0]),
            ([0.1, math.inf, 0.3], [1, 0, 0, 0]),
            ([0.1, 0.2, 0.3], [1e-3, 0, 0, 0]),  # near zero: refused
        ]
    ):
        assert not pipe.step(p, q, 0.02 + 0.01 * k)
        assert pipe.held
        np.testing.assert_array_equal(pipe.position, good_p)  # the last good pose is held
        np.testing.assert_array_equal(pipe.quaternion, good_q)
    assert pipe.n_held == 5
    assert pipe.held_for == pytest.approx(0.04)
    # a non-unit quaternion is normalised and flagged; the stream resumes
    assert pipe.step([0.1, 0.2, 0.3], [0.0, 0.0, 0.0, 2.0], 0.1)
    assert pipe.normalised and not pipe.held
    assert np.linalg.norm(pipe.quaternion) == pytest.approx(1.0, abs=1e-12)
    assert pipe.held_for == 0.0


def test_pipeline_flags_clamping() -> None:
    pipe = WristPipeline(WristMap(workspace_lo=(0, 0, 0), workspace_hi=(1, 1, 1)))
    assert pipe.step([0.5, 0.5, 0.5], [1, 0, 0, 0], 0.0) and not pipe.clamped
    assert pipe.step([0.5, 0.5, -3.0], [1, 0, 0, 0], 1.0) and pipe.clamped
    assert pipe.position[2] == 0.0 and pipe.n_clamped == 1
