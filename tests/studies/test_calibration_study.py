"""Seed 001 §5 on simulated users: full vs simplified calibration (issue 5, item 6)."""

from __future__ import annotations

import numpy as np
import pytest

from handsdvi.errors import CalibrationError, DataError
from handsdvi.humans.calibration import (
    calibrate_operator,
    compare_calibrations,
    imagined_grasps,
    reference_calibration,
)
from handsdvi.humans.operator import OperatorProfile, operator_roster
from handsdvi.synergy.calibration import calibrate_simplified, load_calibration

PAPER_NRMSE_MEAN = 0.0232  # seed 001 Table 1, 7 users
PAPER_NRMSE_MAX = 0.0425
PAPER_FORCE_NORM_ERROR = 0.0473  # seed 001 Table 2


@pytest.fixture(scope="module")
def study() -> list:
    return compare_calibrations(operator_roster(7), "hexotrac")


def test_full_calibration_has_57_objects_and_a_dominant_first_synergy() -> None:
    assert len(imagined_grasps()) == 57
    ref = reference_calibration("hexotrac")
    # 5 repetitions of 57 motions of 2.5 s, sampled at 25 Hz
    assert ref.basis.n_samples == 5 * np.arange(0.0, 57 * 2.5, 1 / 25).size
    evr = ref.basis.explained_variance_ratio
    # seed 001 §3.2: PC1 71.8 % on average, the first two > 85 %; our operators are more
    # stereotyped than people (PC1 about 91 %): documented in docs/validation.md
    assert evr[0] > 0.6 and evr[0] + evr[1] > 0.85
    assert ref.closure(ref.sigma1_closed) == pytest.approx(1.0)


def test_simplified_calibration_position_nrmse(study: list) -> None:
    """Seed 001 Table 1: NRMSE of sigma_1 (own S_x) vs sigma'_1 (reference S_x), normalised."""
    nrmse = np.array([c.nrmse for c in study])
    assert len(study) == 7
    assert nrmse.mean() <= PAPER_NRMSE_MEAN  # ours 0.57 %
    assert nrmse.max() <= PAPER_NRMSE_MAX  # ours 1.78 %
    assert nrmse.min() > 0  # the bases do differ between users
    for c in study:
        assert np.ptp(c.u_own) > 0.8  # the motion spans the closure range


def test_simplified_calibration_force_norm_error(study: list) -> None:
    """Seed 001 Table 2 (eq. 19): force-norm error after projection on HEXOTRAC's actuated
    joints. The paper's mean is 4.73 %; ours is 13.7 %, driven by the thumb (docs/validation.md)."""
    err = np.array([c.force_norm_error for c in study])
    assert 0.5 * PAPER_FORCE_NORM_ERROR <= err.mean() <= 4 * PAPER_FORCE_NORM_ERROR


def test_calibration_round_trip_and_reuse(tmp_path) -> None:
    prof = OperatorProfile("dana", 0.088)
    cal = calibrate_operator(prof, "simplified", "hglove")
    ref = reference_calibration("hglove")
    np.testing.assert_array_equal(cal.basis.S, ref.basis.S)  # another user's S_x, reused
    assert cal.sigma1_open != ref.sigma1_open  # this user's own range
    cal.save(tmp_path / "dana.npz")
    back = load_calibration(tmp_path / "dana.npz")
    assert back.user == "dana" and back.sigma1_closed == cal.sigma1_closed
    with pytest.raises(CalibrationError, match="handsdvi calibrate --user"):
        load_calibration(tmp_path / "nobody.npz")


def test_coinciding_open_and_closed_poses_are_rejected() -> None:
    ref = reference_calibration("hglove")
    X = ref.basis.mean
    with pytest.raises(CalibrationError, match="coincide"):
        calibrate_simplified(ref.basis, X, X)


def test_bad_procedure_and_master() -> None:
    with pytest.raises(DataError, match="procedure"):
        calibrate_operator(OperatorProfile(), "quick")  # type: ignore[arg-type]
    with pytest.raises(DataError, match="master"):
        calibrate_operator(OperatorProfile(), "simplified", "cyberglove")
