"""The grasp suite on the issue-10 built-ins ``dlr-hit-ii`` and ``first-hand``, unchanged.

Issue 10 must-show: each hand reaches a success rate >= 0.8 on the default objects with at
least one mapping (the joint mapping for both; ``handsdvi grasp-suite --hand NAME --mapping
all --json`` for the others). A whole default set takes 25-60 s per hand on 2 cores, so those
runs are ``slow``; the default run grasps one power and one precision object per hand.
"""

from __future__ import annotations

import pytest

pytest.importorskip("mujoco")

from handsdvi.studies.grasp_suite import DEFAULT_OBJECTS, SUITE_MAPPINGS, run_grasp_suite

BEST = {"dlr-hit-ii": "joint", "first-hand": "joint"}
KEYS = {"object", "mapping", "success", "lift_height", "hold_time", "shape_error"}


def _check(res: dict[str, object], n: int) -> None:
    results = res["results"]
    assert isinstance(results, list) and len(results) == n
    for r in results:
        assert KEYS <= r.keys()
        assert 0.0 <= r["hold_time"] <= 3.0 and r["shape_error"] >= 0.0
        if r["success"]:
            assert 0.08 <= r["lift_height"] <= 0.2 and r["hold_time"] == 3.0


@pytest.mark.parametrize("name", list(BEST))
def test_new_hand_grasps_a_power_and_a_precision_object(name: str) -> None:
    res = run_grasp_suite(name, BEST[name], objects="cylinder-5,box-4")
    _check(res, 2)
    assert res["success_rate"] == 1.0, res["results"]


@pytest.mark.slow
@pytest.mark.parametrize("name", list(BEST))
def test_new_hand_grasps_the_default_set(name: str) -> None:
    """Issue 10 must-show: success >= 0.8 on the default objects with one mapping."""
    res = run_grasp_suite(name, BEST[name])
    _check(res, len(DEFAULT_OBJECTS))
    assert res["success_rate"] >= 0.8, res["results"]


@pytest.mark.slow
@pytest.mark.parametrize("name", list(BEST))
def test_new_hand_every_mapping(name: str) -> None:
    res = run_grasp_suite(name, "all")
    _check(res, len(DEFAULT_OBJECTS))
    assert set(res["by_mapping"]) == set(SUITE_MAPPINGS)
    assert res["success_rate"] == max(res["by_mapping"].values()) >= 0.8
    assert res["by_mapping"][BEST[name]] >= 0.8
