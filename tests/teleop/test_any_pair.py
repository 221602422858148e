"""Issue 18, must-show 1: the same high-level code over every (master, slave) pair.

One :class:`~handsdvi.teleop.bilateral.TeleopSession` per pair, built by name through the
registry, runs a power-grasp closing for 0.6 s: the slave's coordinates follow the master's
closure, the session stays healthy and the records carry the slave's ``k``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from handsdvi.devices.hands.procedural import random_hand_mjcf
from handsdvi.humans.calibration import calibrate_operator
from handsdvi.humans.operator import Grasp, GraspIntent, profile_for_user
from handsdvi.studies.teleop_scenarios import run_session
from handsdvi.teleop.bilateral import TeleopSession

SLAVES = ("softhand", "pneumatic", "allegro-right", "leap-right", "barrett", "schunk-svh-right")
MASTERS = ("hglove", "hexotrac", "glove")


@pytest.fixture(scope="module")
def operator() -> tuple[object, object]:
    profile = profile_for_user("operator")
    return calibrate_operator(profile, "simplified", "hglove"), profile


@pytest.fixture(scope="module")
def generated(tmp_path_factory: pytest.TempPathFactory) -> str:
    path = tmp_path_factory.mktemp("hand") / "generated_hand.xml"
    path.write_text(random_hand_mjcf(5))
    return str(path)


def _master(name: str, request: pytest.FixtureRequest) -> str:
    if name != "glove":
        return name
    wh: Path = request.getfixturevalue("west_hogan")
    return f"glove:{wh / 'X_R2G_SUBJECTbyOBJECT_raw.mat'}"


@pytest.mark.parametrize("master", MASTERS)
@pytest.mark.parametrize("hand", [*SLAVES, "generated"])
def test_every_master_drives_every_slave_through_the_same_session(
    hand: str,
    master: str,
    operator: tuple[object, object],
    generated: str,
    request: pytest.FixtureRequest,
) -> None:
    cal, profile = operator
    s = TeleopSession(
        cal,  # type: ignore[arg-type]
        profile,  # type: ignore[arg-type]
        "impedance",
        _master(master, request),
        hand=generated if hand == "generated" else hand,
    )
    intent = GraspIntent(profile, [Grasp(1.0, 0.0, 0.0, "power")], 0.5, 0.1, 0.0, 0.0)  # type: ignore[arg-type]
    rec = run_session(s, intent, 0.6)
    k = s.slave.k
    assert rec.sigma_s.shape == (rec.t.size, k) and rec.z_int.shape == (rec.t.size, k)
    assert s.healthy and s.fault is None
    assert s.slave.supervisor.state.value == "run"
    assert np.all(np.isfinite(rec.sigma_s)) and np.all(np.isfinite(rec.tip_force_desired))
    # the position channel: the slave's closure follows the master's command
    closed = float(np.max(rec.sigma1_cmd))
    if master != "glove":  # the replayed trial's own motion may not close much in 0.6 s
        assert closed > 0.2
    assert float(rec.sigma_s[-1, 0]) > float(rec.sigma_s[0, 0]) + 0.5 * (closed - rec.sigma1_cmd[0])
