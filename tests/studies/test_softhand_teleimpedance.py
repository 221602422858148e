"""Seed 004 Fig. 5 on the simulated SoftHand: the mug under Stiff, Compliant, Teleimpedance."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("mujoco")

from handsdvi.control.teleimpedance import K_MAX, K_MIN_DEFAULT
from handsdvi.errors import DataError
from handsdvi.studies import softhand_teleimpedance as ti


@pytest.fixture(scope="module")
def runs() -> dict[str, ti.MugResult]:
    return {mode: ti.run_mug(mode) for mode in ti.MODES}  # type: ignore[arg-type]


def test_fig5_outcome_pattern(runs: dict[str, ti.MugResult]) -> None:
    """Seed 004 §VII: Stiff lifts it squeezing hard, Compliant lets it slip on lift,
    Teleimpedance lifts it with a moderate force (between the two)."""
    stiff, compliant, tele = runs["stiff"], runs["compliant"], runs["teleimpedance"]
    assert stiff.lifted and not stiff.slip
    assert not compliant.lifted and compliant.slip
    assert tele.lifted and not tele.slip
    # a mug that stays on the floor slips by the whole lift; a held one moves < 1 mm
    assert compliant.slip_distance > 0.8 * ti.LIFT_HEIGHT
    assert stiff.slip_distance < 1e-3 and tele.slip_distance < 1e-3
    sq = {m: r.squeeze_interaction_torque for m, r in runs.items()}
    assert sq["compliant"] < 0.7 * sq["stiff"]
    assert sq["compliant"] < sq["teleimpedance"] < 0.95 * sq["stiff"]
    assert tele.peak_interaction_torque < stiff.peak_interaction_torque


def test_observer_tracks_the_grip_during_the_lift(runs: dict[str, ti.MugResult]) -> None:
    for r in runs.values():
        # the peak of the estimate within 25 % of the (equally filtered) truth
        ratio = r.peak_interaction_torque / r.peak_interaction_torque_true
        assert 0.75 < ratio < 1.25, (r.mode, ratio)
        # no contact is reported before the hand starts closing
        assert not r.contact_est[r.t < ti.T_REST].any()


def test_gains_and_feedback_stay_in_their_ranges(runs: dict[str, ti.MugResult]) -> None:
    assert np.all(runs["stiff"].stiffness == 40.0)
    assert np.all(runs["compliant"].stiffness == 10.0)
    k = runs["teleimpedance"].stiffness
    assert k.min() >= K_MIN_DEFAULT and k.max() <= K_MAX
    # the operator's co-contraction raises the gain from the floor before the lift
    tele = runs["teleimpedance"]
    assert k[tele.t < ti.T_REST].max() == pytest.approx(K_MIN_DEFAULT)
    assert 15.0 < tele.stiffness_at_lift < K_MAX
    for r in runs.values():
        v = r.vibro_voltage
        assert v.min() >= 0.0 and v.max() <= ti.VIBROTACTILE.v_max
        assert np.all(v[r.t < ti.T_REST] == 0.0)  # no vibration in free air
        assert v.max() > 1.0  # the grasp is felt
        assert np.all(np.isfinite(r.current)) and np.abs(r.current).max() <= 2.0


def test_teleimpedance_maps_are_identified_not_copied(runs: dict[str, ti.MugResult]) -> None:
    m = runs["teleimpedance"].teleimpedance_model
    assert m is not None
    s = ti.SUBJECT
    assert m.a_q == pytest.approx(s.a_q, rel=0.2) and m.a_q != s.a_q
    assert m.a_k == pytest.approx(s.a_k, rel=0.2) and m.a_k != s.a_k
    assert m.nrmse_q < 0.2 and m.nrmse_k < 0.2
    env = runs["teleimpedance"].emg_envelope
    assert env is not None and env.shape == (2, ti.N_STEPS) and np.all(np.isfinite(env))


def test_json_contract_and_plot(runs: dict[str, ti.MugResult], tmp_path) -> None:
    doc = runs["teleimpedance"].as_json()
    assert isinstance(doc["lifted"], bool) and isinstance(doc["slip"], bool)
    assert doc["peak_interaction_torque"] > 0
    assert set(doc["teleimpedance_model"]) >= {"a_q", "b_q", "a_k", "b_k"}
    assert "teleimpedance_model" not in runs["stiff"].as_json()
    png = ti.plot_mug(runs["compliant"], tmp_path / "mug.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(DataError, match="does not exist"):
        ti.plot_mug(runs["stiff"], tmp_path / "missing" / "mug.png")


def test_unknown_mode_is_refused() -> None:
    with pytest.raises(DataError, match="mode"):
        ti.run_mug("floppy")  # type: ignore[arg-type]
