"""Closed-loop SoftHand experiments of seeds 002 and 004 on the simulated hand (issue 3)."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("mujoco")

from handsdvi.control.safety import SafetyState
from handsdvi.studies import softhand_scenarios as sc


@pytest.fixture(scope="module")
def identification() -> dict:
    return sc.run_identification()


def test_identification_within_10_percent_of_the_simulator(identification: dict) -> None:
    # seed 004 eq. 4 coefficients of both branches (seed 002 Table I lists the same pairs),
    # the tendon stiffness and the Coulomb coefficient, against SoftHandSim.true_params()
    rel = identification["relative_error"]
    assert set(identification["identified"]) == set(identification["true"])
    for key, err in rel.items():
        assert err < 0.10, (key, err)
    assert rel["K_close"] < 0.01 and rel["K_open"] < 0.01


def test_fig3_contact_only_on_the_2nd_and_3rd_closures() -> None:
    r = sc.run_observe("sine-soft-ball", "iir")
    period = sc.SINE_PERIOD
    for i in range(4):
        seg = (r.t >= i * period) & (r.t < (i + 1) * period)
        touched = bool(r.contact_true[seg].any())
        assert touched == (i in (1, 2)), i
        peak = float(np.max(r.tau_int_est[seg]))
        if i in (1, 2):
            assert peak > 0.5 * float(np.max(r.tau_int_true))
        else:
            assert peak < 0.15 * float(np.max(r.tau_int_true))
    assert r.nrmse_contact <= 0.10


@pytest.mark.parametrize("scenario", sc.SCENARIOS)
@pytest.mark.parametrize("kind", ["iir", "fir"])
def test_observer_accuracy_in_contact_and_in_free_motion(scenario: str, kind: str) -> None:
    """Issue 3: NRMSE in contact <= 10 % of the peak true torque; free motion (the start of
    closure and every reversal included) |estimate| <= 5 % of a typical contact peak."""
    r = sc.run_observe(scenario, kind)  # type: ignore[arg-type]
    assert r.contact_true.any() == (scenario != "no-object")
    assert r.nrmse_contact <= 0.10, r.nrmse_contact
    assert r.free_motion_peak_ratio <= 0.05, r.free_motion_peak_ratio


def test_stiff_and_compliant_objects_are_told_apart() -> None:
    rows = sc.run_classify()
    assert len(rows) >= 6
    assert {r["label_true"] for r in rows} == {"stiff", "compliant"}
    for r in rows:
        assert r["label_est"] == r["label_true"], r
        # within 30 %: soft objects come out 15-25 % high (see docs/validation.md)
        assert r["stiffness_est"] == pytest.approx(r["stiffness_true"], rel=0.30)
    est = [r["stiffness_est"] for r in rows]
    assert est == sorted(est)  # monotonic in the object's stiffness


def test_nan_measurement_holds_then_opens_and_never_reaches_the_motor() -> None:
    rig = sc.make_rig(model=sc.identified_model())
    slave, backend, loop = rig.slave, rig.backend, rig.loop
    currents = []
    for k in range(6000):
        slave.command(0.6)
        if k == 2000:  # encoder fault: the measurement becomes NaN from now on
            backend.read_encoder = lambda: math.nan  # type: ignore[method-assign]
        slave.step()
        currents.append(backend.current)
        if k == 1999:
            theta_before = rig.sim.theta
        if k == 2450:
            theta_held = rig.sim.theta
    c = np.array(currents)
    assert np.all(np.isfinite(c))
    assert loop.supervisor.reason == "non-finite measurement"
    held = c[2001:2450]
    assert np.ptp(held) < 1e-12  # hold: the last good current
    assert theta_held == pytest.approx(theta_before, rel=0.1)  # the grasp is held
    assert c[-1] == 0.0 and loop.supervisor.state is SafetyState.OPENED
    opening = c[2600:4400]
    assert np.all(np.diff(opening) <= 1e-12)  # slowly ramped down, never up
    assert rig.sim.theta < 0.5 * theta_before  # the elastic hand opened


def test_out_of_range_commands_are_clamped_and_flagged() -> None:
    rig = sc.make_rig()
    assert rig.slave.command(1.7) is True
    assert rig.slave.closure_ref == 1.0
    assert rig.slave.command(-0.2) is True and rig.slave.closure_ref == 0.0
    assert rig.slave.command(float("nan")) is True and rig.slave.closure_ref == 0.0
    assert rig.slave.command(0.4) is False
    assert rig.slave.clamped_commands == 2 and rig.slave.rejected_commands == 1
