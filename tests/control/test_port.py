"""Synergy port: calibration, position channel, force laws (issue 5 items 3-5)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from handsdvi.control.force_laws import ForceLaw, law_names, make_law
from handsdvi.control.port import SynergyPort
from handsdvi.errors import CalibrationError, DataError
from handsdvi.kinematics import ParadigmaticHand
from handsdvi.synergy.calibration import (
    Calibration,
    calibrate_full,
    calibrate_simplified,
    load_calibration,
)

FINGERS = ("thumb", "index", "middle")


def _closing(
    hand: ParadigmaticHand,
    u: np.ndarray,
    rng: np.random.Generator | None = None,
    spread: float = 0.0,
) -> np.ndarray:
    """Fingertips of postures along a closing pattern (u in [0, 1]), optional variation."""
    flex = np.array([0.0 if n.endswith(("ABD", "ROT")) else 1.0 for n in hand.joint_names])
    rot = np.array([1.0 if n == "T_ROT" else 0.0 for n in hand.joint_names])
    Q = np.outer(u, 1.1 * flex + 0.8 * rot)
    if rng is not None:
        Q += spread * rng.normal(size=Q.shape)
    Q = np.clip(Q, hand.limits[:, 0], hand.limits[:, 1])
    return np.asarray(hand.fingertip_vector(Q, fingers=FINGERS))


@pytest.fixture(scope="module")
def cal() -> Calibration:
    rng = np.random.default_rng(0)
    hand = ParadigmaticHand()
    X = _closing(hand, rng.uniform(0, 1, 400), rng, 0.05)
    motion = _closing(hand, np.linspace(0, 1, 500))
    return calibrate_full(X, motion[0], motion[-1], motion, user="alice")


def test_full_calibration_orients_and_normalises(cal: Calibration) -> None:
    hand = ParadigmaticHand()
    X = _closing(hand, np.linspace(0, 1, 11))
    u = [cal.closure(float(cal.basis.project(x)[0])) for x in X]
    assert u[0] == pytest.approx(0.0, abs=1e-9) and u[-1] == pytest.approx(1.0, abs=1e-9)
    assert np.all(np.diff(u) > 0)  # closing increases sigma_1
    assert cal.database.shape == (100, 9)
    # the database follows the recorded motion: its pose at u reconstructs the motion's tips
    np.testing.assert_allclose(cal.setpoint(0.0), cal.basis.project(X[0]), atol=2e-3)
    np.testing.assert_allclose(cal.setpoint(1.0), cal.basis.project(X[-1]), atol=2e-3)


def test_coinciding_open_and_closed_poses_are_rejected(cal: Calibration) -> None:
    x = _closing(ParadigmaticHand(), np.array([0.3]))[0]
    with pytest.raises(CalibrationError, match="coincide"):
        calibrate_simplified(cal.basis, x, x)
    with pytest.raises(CalibrationError, match="coincide or are reversed"):
        Calibration(cal.basis, 0.1, 0.1, cal.database)


def test_simplified_calibration_reuses_a_reference_basis(cal: Calibration) -> None:
    big = ParadigmaticHand(hand_length=0.21)  # another operator
    motion = _closing(big, np.linspace(0, 1, 300))
    other = calibrate_simplified(cal.basis, motion[0], motion[-1], motion, user="bob")
    assert other.basis is cal.basis and other.user == "bob"
    assert other.sigma1_closed != pytest.approx(cal.sigma1_closed)


def test_calibration_file_round_trip_and_missing_file(cal: Calibration, tmp_path: Path) -> None:
    p = tmp_path / "alice.npz"
    cal.save(p)
    back = load_calibration(p)
    np.testing.assert_array_equal(back.database, cal.database)
    np.testing.assert_array_equal(back.basis.S, cal.basis.S)
    assert (back.user, back.sigma1_open, back.sigma1_closed) == (
        "alice",
        cal.sigma1_open,
        cal.sigma1_closed,
    )
    with pytest.raises(CalibrationError, match="handsdvi calibrate --user NAME"):
        load_calibration(tmp_path / "nobody.npz")
    data = bytearray(p.read_bytes())
    p.write_bytes(bytes(data[: len(data) // 2]))
    with pytest.raises(CalibrationError, match="truncated or corrupted"):
        load_calibration(p)


def test_position_channel_clamps_flags_and_rate_limits(cal: Calibration) -> None:
    hand = ParadigmaticHand()
    port = SynergyPort(cal, make_law("brygo", cal), dt=1e-3, rate_limit=2.0)
    closed = _closing(hand, np.array([1.0]))[0]
    u = [float(port.position(closed)[0]) for _ in range(600)]
    assert u[0] == pytest.approx(0.002) and u[-1] == pytest.approx(1.0)  # 2 /s, then there
    beyond = closed + 2.0 * (closed - _closing(hand, np.array([0.9]))[0])
    port.position(beyond)
    assert port.clamped and port.u_cmd == 1.0 and port.clamp_count == 1
    port.position(closed)
    assert not port.clamped


def test_brygo_direction_is_fixed_whatever_the_closure(cal: Calibration) -> None:
    """Seed 002 §II-B1: F = S^-T [tau_int, 0, ...] has one direction at every closure."""
    hand = ParadigmaticHand()
    port = SynergyPort(cal, make_law("brygo", cal, gain=100.0))
    dirs = []
    for u in (0.2, 0.5, 0.8):
        port.position(_closing(hand, np.array([u]))[0])
        F = port.force(0.01, u).copy()
        dirs.append(F / np.linalg.norm(F))
    for d in dirs[1:]:
        assert abs(float(d @ dirs[0])) == pytest.approx(1.0, abs=1e-12)
    # the rendered force is the reaction: it resists the operator's closing
    X = _closing(hand, np.array([0.5]))[0]
    closing_dir = _closing(hand, np.array([0.51]))[0] - X
    assert float(port.force(0.01, 0.5) @ closing_dir) < 0


def test_impedance_opposes_closure_and_guides_back_to_pc1(cal: Calibration) -> None:
    """Seed 002 eq. 6-8: z_int points towards a more open pose; z_pos pulls onto PC1."""
    hand = ParadigmaticHand()
    port = SynergyPort(cal, make_law("impedance", cal, k_v=50.0, k_int=100.0, c=0.05))
    for u in (0.3, 0.5, 0.8):
        X = _closing(hand, np.array([u]))[0]
        port.position(X)
        F = port.force(0.01, port.u_m).copy()  # slave at the master's closure: z_pos ~ 0
        closing_dir = _closing(hand, np.array([u + 0.01]))[0] - X
        assert float(F @ closing_dir) < 0  # opposes closure, at every closure
    X = _closing(hand, np.array([0.5]))[0]
    port.position(X)
    F_free = port.force(0.0, port.u_m).copy()
    assert np.linalg.norm(F_free) < 0.05  # on PC1, no interaction: almost nothing
    X_dev = X.copy()
    X_dev[3:6] += np.array([0.0, 0.0, 0.01])  # index tip pushed 1 cm off the path
    port.position(X_dev)
    F_dev = port.force(0.0, port.u_m)
    assert float(F_dev[3:6] @ np.array([0.0, 0.0, 1.0])) < 0  # guided back


def test_laws_register_themselves_and_bad_names_fail(cal: Calibration) -> None:
    class Zero(ForceLaw):
        name = "zero-test"

        def z(self, sigma_m, u_m, u_s, tau_int, out):  # type: ignore[no-untyped-def]
            out.fill(0.0)
            return out

    assert {"brygo", "impedance", "zero-test"} <= set(law_names())
    port = SynergyPort(cal, make_law("zero-test", cal))
    assert np.all(port.force(1.0, 0.5) == 0.0)
    with pytest.raises(DataError, match="unknown force law 'spring'"):
        make_law("spring", cal)
    with pytest.raises(DataError, match="k_v"):
        make_law("impedance", cal, k_v=-1.0)
    with pytest.raises(DataError, match="finger_scale"):
        SynergyPort(cal, make_law("brygo", cal), finger_scale=[1.0, 2.0])


def test_finger_scaling(cal: Calibration) -> None:
    port = SynergyPort(cal, make_law("brygo", cal), finger_scale=[1.0, 0.5, 0.0])
    ref = SynergyPort(cal, make_law("brygo", cal))
    X = _closing(ParadigmaticHand(), np.array([0.5]))[0]
    port.position(X)
    ref.position(X)
    F, R = port.force(0.01, 0.5), ref.force(0.01, 0.5)
    np.testing.assert_allclose(F[:3], R[:3])
    np.testing.assert_allclose(F[3:6], 0.5 * R[3:6])
    np.testing.assert_allclose(F[6:], 0.0)


def test_the_port_over_k_synergies_normalises_each_coordinate_and_renders_each_effort(
    cal: Calibration,
) -> None:
    """Issue 18, item 4: k = 2 commands the closure and the second synergy (mean 0.5, plus and
    minus two standard deviations 1 and 0); each slave effort pushes against its coordinate."""
    hand = ParadigmaticHand()
    port = SynergyPort(cal, make_law("brygo", cal), k=2, rate_limit=1e6)
    X = _closing(hand, np.array([0.5]))[0]
    u = port.position(X).copy()
    sigma = cal.basis.project(X)
    assert u[0] == pytest.approx(cal.closure(float(sigma[0])))
    assert u[1] == pytest.approx(0.5 + sigma[1] / (4 * np.sqrt(cal.basis.variances[1])))
    one = SynergyPort(cal, make_law("brygo", cal), rate_limit=1e6)
    assert float(one.position(X)[0]) == pytest.approx(u[0])  # k = 1: the closure, as before
    z = port.force(np.array([0.0, 0.02]), u)
    np.testing.assert_allclose(port.z, [0.0, -2.0, *np.zeros(7)])  # brygo gain 100
    assert np.linalg.norm(z) > 0
    imp = SynergyPort(cal, make_law("impedance", cal), k=2, rate_limit=1e6)
    imp.position(X)
    free = imp.force(np.zeros(2), imp.u_master.copy()).copy()
    pushed = imp.force(np.array([0.0, 0.01]), imp.u_master.copy())
    assert imp.z[1] < 0 and np.linalg.norm(pushed - free) > 0
    # the pose of the slave's coordinates inverts the normalisation
    pose = cal.pose(np.clip(imp.u_master, 0, 1), np.zeros(9))
    assert pose[1] == pytest.approx(sigma[1], rel=1e-9)
    with pytest.raises(DataError, match="k: expected the slave's 1..9"):
        SynergyPort(cal, make_law("brygo", cal), k=10)
