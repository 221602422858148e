"""Issue 18, must-show 2: ``balls`` with the impedance law on imported hands.

Each shared hand (and a generated one) holds the three balls of seed 002 §IV-A where the grasp
planner puts them for its first inherited synergy, fixed; the simulated operator closes a power
grasp through HGlove. Measured (this machine, 2026-12-25): every hand touches every ball; the
rendered force opposes each finger's closing direction in 100 % of the contact samples on
Allegro, LEAP and Schunk (Barrett's thumb 0.81-0.94, the generated hand's 0.845 on the 11 cm
ball: the xfails); the joint observer's ``z_int`` against the simulator's contact
effort, NRMSE over the contact samples 0.0-4.3 % (Barrett 2.3-4.3 %, LEAP 5 cm 2.5 %).
"""

from __future__ import annotations

import pytest

from handsdvi.devices.hands.procedural import random_hand_mjcf
from handsdvi.humans.calibration import calibrate_operator
from handsdvi.humans.operator import profile_for_user
from handsdvi.studies.teleop_scenarios import run_balls

HANDS = [
    "allegro-right",  # the others are slow (make test-all): 50 s together
    pytest.param("leap-right", marks=pytest.mark.slow),
    pytest.param(
        "barrett",
        marks=[
            pytest.mark.slow,
            pytest.mark.xfail(
                strict=True,
                reason="issue 18: the thumb's rendered force opposes its closing in 81-89 % of "
                "the contact samples on the 8 and 11 cm balls (the others 100 %)",
            ),
        ],
    ),
    pytest.param("schunk-svh-right", marks=pytest.mark.slow),
    pytest.param(
        "generated",
        marks=[
            pytest.mark.slow,
            pytest.mark.xfail(
                strict=True,
                reason="issue 18: the 11 cm ball stops the generated hand at closure 0.16 while "
                "the master closes to 0.96; the position term's chord back to that pose along "
                "the curved PC1 path has a closing component at the thumb in 15.5 % of the "
                "samples (0.845)",
            ),
        ],
    ),
]


@pytest.fixture(scope="module")
def operator() -> tuple[object, object]:
    profile = profile_for_user("operator")
    return calibrate_operator(profile, "simplified", "hglove"), profile


@pytest.mark.parametrize("hand", HANDS)
def test_impedance_balls_on_imported_hands(
    hand: str, operator: tuple[object, object], tmp_path_factory: pytest.TempPathFactory
) -> None:
    if hand == "generated":
        path = tmp_path_factory.mktemp("hand") / "generated_hand.xml"
        path.write_text(random_hand_mjcf(5))
        hand = str(path)
    cal, profile = operator
    runs = run_balls(cal, profile, "impedance", "hglove", hand=hand)  # type: ignore[arg-type]
    assert len(runs) == 3
    for r in runs:
        m = r.metrics
        assert m["touched"], (hand, r.name)
        assert m["nrmse_contact"] is not None and m["nrmse_contact"] <= 0.15, (hand, r.name, m)
        assert m["contact_steps"] > 500, (hand, r.name)
        for f, share in m["opposing_fraction"].items():
            assert share is not None and share >= 0.85, (hand, r.name, f, share)
