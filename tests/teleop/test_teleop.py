"""The closed bilateral loop: operator, worn master, synergy port, SoftHand (issue 5)."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("mujoco")

from handsdvi.devices.objects import ObjectSpec
from handsdvi.humans.calibration import calibrate_operator
from handsdvi.humans.operator import Grasp, GraspIntent, OperatorProfile
from handsdvi.studies.teleop_scenarios import (
    MAX_JSON_STEPS,
    run_balls,
    run_deviate,
    run_json,
)
from handsdvi.synergy.calibration import Calibration
from handsdvi.teleop.bilateral import TeleopRecord, TeleopSession

PROFILE = OperatorProfile("tester", 0.09)


@pytest.fixture(scope="module")
def cal() -> Calibration:
    return calibrate_operator(PROFILE, "simplified", "hglove")


@pytest.fixture(scope="module")
def balls(cal: Calibration) -> dict:
    return {law: run_balls(cal, PROFILE, law, "hglove") for law in ("brygo", "impedance")}


def test_brygo_force_keeps_one_direction_whatever_the_closure(balls: dict) -> None:
    """Seed 002 §IV-A: F = S_x^-T [-k tau_int, 0, ...] has a fixed direction."""
    for run in balls["brygo"]:
        m = run.metrics
        assert m["contact_steps"] > 500, run.name
        for f in ("thumb", "index", "middle"):
            assert m["spread_deg"][f] < 1e-3, (run.name, f)


def test_impedance_force_opposes_closure_on_every_ball(balls: dict) -> None:
    """Seed 002 §IV-A: with z = z_int + z_pos the force opposes each finger's closing motion
    during contact, for balls of 5, 8 and 11 cm; its direction follows the closure."""
    for run in balls["impedance"]:
        m = run.metrics
        assert m["contact_steps"] > 500, run.name
        for f in ("thumb", "index", "middle"):
            assert m["opposing_fraction"][f] >= 0.85, (run.name, f, m["opposing_fraction"])
        if run.obj["diameter"] >= 0.08:
            assert max(m["spread_deg"].values()) > 20.0  # not one fixed direction


def test_bigger_balls_stop_the_hand_earlier_and_push_back(balls: dict) -> None:
    for law, runs in balls.items():
        u_s = [float(np.max(r.record.u_s)) for r in runs]
        assert u_s[0] > u_s[1] > u_s[2], (law, u_s)  # 5 > 8 > 11 cm closure reached
        assert runs[2].metrics["peak_tau_int"] > runs[0].metrics["peak_tau_int"]
        assert all(r.metrics["peak_force"] > 0.3 for r in runs[1:])  # the grasp is felt


def test_impedance_guides_a_pushed_finger_back_to_pc1(cal: Calibration) -> None:
    dev = {law: run_deviate(cal, PROFILE, law)[0].metrics for law in ("brygo", "impedance")}
    imp, bry = dev["impedance"], dev["brygo"]
    assert imp["restoring_force_z"] < -0.02  # pushes the index back down, against the push
    assert abs(bry["restoring_force_z"]) < 0.01  # brygo renders nothing in free air
    assert imp["deviation_peak"] < 0.85 * bry["deviation_peak"]
    for m in dev.values():
        assert m["deviation_peak"] > m["deviation_before"]  # the push did move the finger
        assert m["deviation_after"] < m["deviation_peak"]  # and it came back


def test_json_contract(balls: dict) -> None:
    doc = run_json(balls["impedance"], {"scenario": "balls"})
    steps = doc["steps"]
    assert 0 < len(steps) <= MAX_JSON_STEPS and doc["summary"]["scenario"] == "balls"
    s = steps[len(steps) // 2]
    assert {"t", "sigma_m", "sigma1_cmd", "tau_int", "contact", "fingers", "object"} <= set(s)
    assert len(s["sigma_m"]) == 9 and isinstance(s["contact"], bool)
    for f in ("thumb", "index", "middle"):
        for key in ("tip_pos", "tip_vel", "tip_force"):
            assert len(s["fingers"][f][key]) == 3
    assert s["object"]["diameter"] in (0.05, 0.08, 0.11)


@pytest.mark.parametrize("bad", [math.nan, 10.0], ids=["nan", "out-of-range"])
def test_bad_encoder_trips_the_supervisor(cal: Calibration, bad: float) -> None:
    """A non-finite or impossible master reading: zero force to the operator, the slave holds."""
    s = TeleopSession(cal, PROFILE, "impedance", "hglove", ObjectSpec("sphere", (0.04,)))
    g = GraspIntent(PROFILE, [Grasp(1.0)], 1.5, 1.5, 1.0, 0.3)
    s.settle(g(0.0))
    n = 2500
    rec = TeleopRecord.empty(n, 9)
    for k in range(1500):
        s.step(g(k * 1e-3), rec, k)
    assert s.healthy and np.abs(rec.tip_force[1400:1500]).max() > 0.1  # in contact, felt
    held = s.rig.slave.closure_ref
    s.encoder_fault = bad
    for k in range(1500, n):
        s.step(g(k * 1e-3), rec, k)
    assert s.fault is not None and "encoders" in s.fault and not s.healthy
    assert s.rig.slave.closure_ref == held  # the SoftHand holds its last valid reference
    assert np.all(s.master.command == 0.0)  # no torque to the operator
    assert np.all(np.isfinite(rec.tau_int)) and np.all(np.isfinite(rec.sigma1_cmd))
    s.encoder_fault = None
    s.step(g(2.5))
    assert s.fault is not None  # latched until reset
    s.reset_fault()
    s.step(g(2.5))
    assert s.healthy
