"""The issue's evidence on the real recordings (../shared/data/west_hogan_2024)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from handsdvi.stats import (
    PostureEstimator,
    classify_loso,
    evaluate_reconstruction,
    fit_synergy_prior,
    load_postures,
    load_reaches,
    mean_fill,
    replicate_loso,
    select_sensors,
)

GLOVE6 = "T_Rot,T_IP,I_MCP,R_MCP,R_PIP,PA"


@pytest.fixture(scope="module")
def reaches(west_hogan: Path):  # type: ignore[no-untyped-def]
    return load_reaches(west_hogan / "X_R2G_SUBJECTbyOBJECT_raw.mat")


@pytest.fixture(scope="module")
def hmm_result(reaches):  # type: ignore[no-untyped-def]
    return classify_loso(reaches, method="hmm")  # 7 folds, 140 reaches, 5 objects


@pytest.fixture(scope="module")
def postures(west_hogan: Path):  # type: ignore[no-untyped-def]
    return load_postures(west_hogan / "X_R2G_bySubject.mat")


def test_hmm_classifies_objects_at_least_twice_chance_on_held_out_subjects(hmm_result) -> None:  # type: ignore[no-untyped-def]
    res = hmm_result
    assert res.chance == pytest.approx(0.2)
    assert res.confusion.sum() == 140 and res.confusion.shape == (5, 5)
    assert res.fold_accuracy.shape == (7,)
    assert res.accuracy >= 2 * res.chance  # measured 0.50
    assert 0.0 < res.accuracy_std < 0.2  # the spread across held-out subjects (measured 0.053)
    assert res.fold_accuracy.min() > res.chance  # better than chance on every subject


def test_frame_gmm_baseline_is_above_chance_but_below_the_hmm(reaches, hmm_result) -> None:  # type: ignore[no-untyped-def]
    gmm = classify_loso(reaches, method="gmm")
    assert 1.5 * gmm.chance < gmm.accuracy < hmm_result.accuracy  # measured 0.436 vs 0.500


def test_six_sensors_with_the_synergy_prior_beat_mean_fill_by_30_percent(postures) -> None:  # type: ignore[no-untyped-def]
    res = evaluate_reconstruction(postures, GLOVE6, n_synergies=3)
    assert res.reduction >= 0.30  # measured 0.335 (0.157 vs 0.236 rad)
    assert np.all(res.fold_rmse_synergy < res.fold_rmse_mean_fill)  # on every held-out subject
    sensed = [res.names.index(s) for s in res.sensors]
    assert np.all(res.rmse_per_joint[sensed] < 1e-6)


def test_sensor_choice_made_inside_each_fold_also_beats_mean_fill_by_30_percent(postures) -> None:  # type: ignore[no-untyped-def]
    # the 6 sensors are picked by greedy posterior-trace placement on the training subjects
    # only, so the held-out subject plays no part in the choice
    sq_syn = sq_mean = 0.0
    for f in range(len(postures.X)):
        train = np.concatenate([X for g, X in enumerate(postures.X) if g != f])
        test = postures.X[f]
        chosen = select_sensors(fit_synergy_prior(train, 23, postures.names), 6)
        prior = fit_synergy_prior(train, 3, postures.names)
        est = PostureEstimator(prior, chosen)
        idx = list(est.sensor_index)
        sq_syn += float(np.sum((est.estimate_batch(test[:, idx]) - test) ** 2))
        sq_mean += float(np.sum((mean_fill(prior.mean, idx, test[:, idx]) - test) ** 2))
    assert 1.0 - np.sqrt(sq_syn / sq_mean) >= 0.30  # measured 0.328


def test_gmr_replicates_held_out_subjects_as_well_as_the_mean_trajectory(reaches) -> None:  # type: ignore[no-untyped-def]
    res = replicate_loso(reaches, n_components=6, n_points=30, max_iter=50)
    assert np.isfinite(res.rmse_per_object).all() and res.rmse_per_object.shape == (5,)
    # GMR is a smoothed, compact mean: it must not lose to the raw mean by more than 3 %
    assert res.rmse <= 1.03 * res.rmse_baseline
    assert res.rmse < 0.4  # rad; measured 0.302 (mean 0.302) at 6 Gaussians, 30 phases
