from __future__ import annotations

import numpy as np
import pytest

from handsdvi.errors import DataError
from handsdvi.mocap import (
    HandGeometry,
    MarkerModel,
    calibrate_geometry,
    marker_layout,
    occlusion_mask,
    parameter_names,
    resample_motion,
    simulate_stream,
)


def runs(hidden: np.ndarray) -> np.ndarray:
    """Lengths of the hidden runs of one marker's boolean series."""
    d = np.diff(np.r_[0, hidden.astype(int), 0])
    return np.flatnonzero(d == -1) - np.flatnonzero(d == 1)


def test_occlusion_fraction_and_burst_length() -> None:
    rng = np.random.default_rng(0)
    vis = occlusion_mask(20_000, 30, 0.2, 12.0, rng)
    assert abs((~vis).mean() - 0.2) < 0.01
    mean_run = np.mean(np.concatenate([runs(~vis[:, m]) for m in range(30)]))
    assert 11.0 < mean_run < 13.0  # geometric runs of mean 12 frames
    assert occlusion_mask(50, 4, 0.0, 5.0, rng).all()


@pytest.mark.parametrize(
    ("args", "match"),
    [((1.0, 5.0), r"\[0, 1\)"), ((-0.1, 5.0), ">= 0"), ((0.2, 0.5), "at least one frame")],
)
def test_occlusion_bad_input(args: tuple[float, float], match: str) -> None:
    with pytest.raises(DataError, match=match):
        occlusion_mask(10, 3, *args, np.random.default_rng(0))


def test_stream_noise_hidden_and_rate() -> None:
    rng = np.random.default_rng(1)
    model = MarkerModel(HandGeometry.nominal(), marker_layout("joints"))
    Q = np.tile(np.radians(np.r_[30, 0, 10, 10, np.tile([0, 40, 30, 20], 4)]), (2000, 1))
    hid = model.layout.index("I_TIP")
    s = simulate_stream(model, Q, 480.0, rng, noise=0.001, occlusion=0.1, hidden=(hid,))
    assert s.X.shape == (2000, model.n_markers, 3) and s.t[1] == pytest.approx(1 / 480)
    assert not s.visible[:, hid].any() and np.isnan(s.X[:, hid]).all()
    err = (s.X - model.positions(Q))[s.visible]
    assert err.std() == pytest.approx(0.001, rel=0.03)
    assert 0.1 < s.occluded_fraction < 0.16  # 10 % plus one marker of 26 always hidden
    with pytest.raises(DataError, match="at most 480"):
        simulate_stream(model, Q, 960.0, rng)
    with pytest.raises(DataError, match=r"\(N, 20\)"):
        simulate_stream(model, Q[:, :15], 120.0, rng)


def test_resample_motion() -> None:
    t = np.array([0.0, 0.1, 0.2, 0.35])
    q = np.column_stack([np.sin(t), t**2])
    tt, qq = resample_motion(t, q, 100.0)
    assert tt[0] == 0.0 and tt[-1] == pytest.approx(0.35) and tt.size == 36
    assert np.allclose(qq[[0, 10, 20, 35]], q, atol=1e-12)  # passes through the samples
    assert qq[:, 1].min() >= 0.0  # PCHIP: no overshoot below the data
    with pytest.raises(DataError, match="increase strictly"):
        resample_motion(t[::-1], q, 100.0)


@pytest.mark.parametrize("name", ["phalanges", "joints"])
def test_calibration_recovers_the_subject(name: str) -> None:
    rng = np.random.default_rng(2)
    nominal = HandGeometry.nominal()
    subject = nominal.perturbed(rng)
    layout = marker_layout(name)
    truth = MarkerModel(subject, layout)
    # Noise-free, one frame: exact (the markers are affine in the parameters).
    exact = calibrate_geometry(layout, truth.positions(np.zeros(20)), nominal)
    assert np.abs(exact.length_errors(subject)).max() < 1e-10
    assert np.abs(exact.geometry.bases - subject.bases).max() < 1e-10
    assert exact.unidentified == () and exact.residual_rms < 1e-10
    # One second at 120 Hz, 0.5 mm noise, 20 % occluded: sub-millimetre lengths.
    s = simulate_stream(truth, np.zeros((120, 20)), 120.0, rng, occlusion=0.2)
    cal = calibrate_geometry(layout, s.X, nominal)
    assert np.abs(nominal.lengths - subject.lengths).max() > 3e-3
    assert np.abs(cal.length_errors(subject)).max() < 0.5e-3
    assert cal.residual_rms < 0.15e-3 and cal.n_frames == 120


def test_calibration_reports_what_it_cannot_see() -> None:
    nominal = HandGeometry.nominal()
    subject = nominal.perturbed(np.random.default_rng(3))
    layout = marker_layout("phalanges")
    X = MarkerModel(subject, layout).positions(np.zeros(20))
    X[layout.indices(["I_D1", "I_D2"])] = np.nan  # no marker on the index distal phalanx
    cal = calibrate_geometry(layout, X, nominal)
    assert cal.unidentified == ("index_distal_length",)
    assert cal.geometry.lengths[1, 2] == nominal.lengths[1, 2]  # kept nominal
    assert abs(cal.geometry.lengths[1, 1] - subject.lengths[1, 1]) < 1e-10
    assert len(parameter_names()) == 30


def test_calibration_bad_input() -> None:
    layout = marker_layout("joints")
    nominal = HandGeometry.nominal()
    with pytest.raises(DataError, match=r"\(F, 26, 3\)"):
        calibrate_geometry(layout, np.zeros((5, 29, 3)), nominal)
    X = MarkerModel(nominal, layout).positions(np.zeros(20)) * 1000.0  # millimetres
    with pytest.raises(DataError, match="not physical"):
        calibrate_geometry(layout, X, nominal)
