"""Issue 18, item 6: the seed 002 grasp benchmark on an imported hand, through the port.

Measured (this machine, 2026-12-25): Allegro 80 of 80 trials completed (mean 1.00; see the
slow test and README), one trial per object 8 of 8 (48 s).
"""

from __future__ import annotations

import pytest

from handsdvi.humans.calibration import calibrate_operator
from handsdvi.humans.operator import profile_for_user
from handsdvi.studies.hand_benchmark import run_hand_benchmark


@pytest.fixture(scope="module")
def operator() -> tuple[object, object]:
    profile = profile_for_user("operator")
    return calibrate_operator(profile, "simplified", "hglove"), profile


def test_the_allegro_hand_grasps_lifts_and_carries_through_the_port(
    operator: tuple[object, object],
) -> None:
    cal, profile = operator
    r = run_hand_benchmark(cal, profile, "allegro-right", trials=1, objects=["pliers"])  # type: ignore[arg-type]
    assert r["scores"] == {"pliers": [1.0]} and r["mean_score"] == 1.0
    for row in r["trials"]:
        assert row["rose"] >= 0.8 * row["hand_rose"] and row["deviation"] <= 0.02


def test_an_operator_who_does_not_close_grasps_nothing(operator: tuple[object, object]) -> None:
    cal, profile = operator
    r = run_hand_benchmark(
        cal,  # type: ignore[arg-type]
        profile,  # type: ignore[arg-type]
        "allegro-right",
        trials=1,
        objects=["cup"],
        closure=0.0,
    )
    assert r["scores"] == {"cup": [0.0]}
    assert r["trials"][0]["rose"] < 0.8 * r["trials"][0]["hand_rose"]


@pytest.mark.slow
def test_demo_on_allegro_scores_at_least_0_8(operator: tuple[object, object]) -> None:
    """The must-show: ``handsdvi demo --hand allegro-right`` mean >= 0.8 (8 objects x 10)."""
    cal, profile = operator
    r = run_hand_benchmark(cal, profile, "allegro-right")  # type: ignore[arg-type]
    assert all(len(v) == 10 for v in r["scores"].values()) and len(r["scores"]) == 8
    assert r["mean_score"] >= 0.8
