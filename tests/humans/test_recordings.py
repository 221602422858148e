"""A real reach-to-grasp recording drives the simulated operator through the port (issue 5)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("mujoco")

from handsdvi.errors import DataError
from handsdvi.humans.calibration import calibrate_operator
from handsdvi.humans.operator import OperatorProfile, SimulatedOperator
from handsdvi.humans.recordings import west_hogan_reaches
from handsdvi.studies.teleop_scenarios import run_session
from handsdvi.teleop.bilateral import TeleopSession


def test_recordings_split_into_trials(west_hogan: Path) -> None:
    hand = SimulatedOperator().hand
    reaches = west_hogan_reaches(west_hogan, 1, 3, hand)  # subject 1, screwdriver
    assert len(reaches) == 4
    for r in reaches:
        assert 5.0 < r.duration < 15.0 and r.q.shape[1] == 20
        assert hand.within_limits(r.q).all()  # clipped to the model's range


def test_a_recorded_reach_drives_the_softhand(west_hogan: Path) -> None:
    prof = OperatorProfile("subject1", 0.09)
    reach = west_hogan_reaches(west_hogan, 1, 3, SimulatedOperator(prof).hand)[0]
    cal = calibrate_operator(prof, "simplified", "hglove")
    s = TeleopSession(cal, prof, "impedance", "hglove", None)
    rec = run_session(s, reach, min(reach.duration, 6.0))
    assert s.healthy
    assert np.ptp(rec.sigma1_cmd) > 0.2  # the recorded grasp closes the SoftHand
    assert np.max(rec.u_s) > 0.2
    assert np.max(rec.residual) < 0.03  # the worn master stays on the recorded fingertips


def test_bad_subject_is_refused(west_hogan: Path) -> None:
    with pytest.raises(DataError):
        west_hogan_reaches(west_hogan, 9, 1)
