from __future__ import annotations

import numpy as np
import pytest

from handsdvi.errors import DataError
from handsdvi.kinematics import JOINT_NAMES_20, ParadigmaticHand
from handsdvi.mocap import (
    HandGeometry,
    MarkerModel,
    PostureEKF,
    geometric_angles,
    marker_layout,
    simulate_stream,
)
from handsdvi.synergy import SynergyBasis

RATE = 120.0
J = {n: i for i, n in enumerate(JOINT_NAMES_20)}
DIPS = [J[f"{f}_DIP"] for f in "IMRL"]


def motion(seconds: float, seed: int) -> np.ndarray:
    """Smooth synthetic reaches inside the limits, DIP = 2/3 PIP + a little independent motion."""
    rng = np.random.default_rng(seed)
    lim = ParadigmaticHand().limits
    mid, half = lim.mean(axis=1), 0.35 * np.diff(lim, axis=1)[:, 0]
    t = np.arange(0.0, seconds, 1.0 / RATE)[:, None]
    close = 0.5 - 0.5 * np.cos(2 * np.pi * 0.4 * t + rng.uniform(0, 2 * np.pi))  # one synergy
    wobble = np.sin(2 * np.pi * rng.uniform(0.2, 0.8, 20) * t + rng.uniform(0, 6, 20))
    Q = mid + half * (1.6 * close - 0.8 + 0.25 * wobble)
    for f in "IMRL":
        Q[:, J[f"{f}_DIP"]] = 2 / 3 * Q[:, J[f"{f}_PIP"]] + 0.03 * wobble[:, J[f"{f}_DIP"]]
    return np.clip(Q, lim[:, 0], lim[:, 1])


def rmse_deg(a: np.ndarray, b: np.ndarray, axis: int | None = None) -> np.ndarray:
    return np.degrees(np.sqrt(np.mean((a - b) ** 2, axis=axis)))


@pytest.fixture(scope="module")
def subject() -> tuple[HandGeometry, HandGeometry]:
    nominal = HandGeometry.nominal()
    return nominal, nominal.perturbed(np.random.default_rng(0))


@pytest.mark.parametrize("name", ["phalanges", "joints"])
def test_ekf_beats_the_geometric_constructions_under_occlusion(
    subject: tuple[HandGeometry, HandGeometry], name: str
) -> None:
    _, truth = subject
    layout = marker_layout(name)
    s = simulate_stream(
        MarkerModel(truth, layout), motion(3.0, 1), RATE, np.random.default_rng(1), occlusion=0.2
    )
    q_ekf = PostureEKF(MarkerModel(truth, layout), RATE).run(s.X)
    q_geo = geometric_angles(layout, s.X)
    # After 0.5 s: the start is flexed and a joint hidden in the first frame takes ~0.2 s.
    k = int(0.5 * RATE)
    e_ekf, e_geo = rmse_deg(q_ekf[k:], s.q_true[k:]), rmse_deg(q_geo[k:], s.q_true[k:])
    assert e_ekf < 2.0 and e_ekf < 0.4 * e_geo, (e_ekf, e_geo)


def test_information_form_equals_the_textbook_update(
    subject: tuple[HandGeometry, HandGeometry],
) -> None:
    """One step of the filter against K = P H^T (H P H^T + R)^-1, with and without the prior."""
    nominal, truth = subject
    layout = marker_layout("phalanges")
    model = MarkerModel(nominal, layout)
    Q = motion(2.0, 2)
    basis = SynergyBasis.fit(Q, names=JOINT_NAMES_20)
    frame = MarkerModel(truth, layout).positions(Q[10])
    frame[[3, 17, 30]] = np.nan
    for prior in (None, basis):
        f = PostureEKF(model, RATE, prior=prior, q0=Q[9])
        f.P = f.P + 0.01 * np.ones((40, 40))  # correlated angles and rates
        f.predict()
        x, P = f.x.copy(), f.P.copy()
        f.update(frame)
        Xh, H = model.positions_and_jacobian(x[:20])
        rows = np.repeat(np.isfinite(frame[:, 0]), 3)
        Hx = np.hstack([H[rows], np.zeros((int(rows.sum()), 20))])
        R = f.r * np.eye(Hx.shape[0])
        nu = (frame - Xh).ravel()[rows]
        if prior is not None:  # the pseudo-measurement q = mu, covariance inv(prior info)
            Hx = np.vstack([Hx, np.hstack([np.eye(20), np.zeros((20, 20))])])
            cov = np.linalg.inv(f._prior_info)
            R = np.block([[R, np.zeros((R.shape[0], 20))], [np.zeros((20, R.shape[0])), cov]])
            nu = np.r_[nu, prior.mean - x[:20]]
        K = P @ Hx.T @ np.linalg.inv(Hx @ P @ Hx.T + R)
        x_ref = x + K @ nu
        lim = ParadigmaticHand().limits
        x_ref[:20] = np.clip(x_ref[:20], lim[:, 0], lim[:, 1])
        assert np.allclose(f.x, x_ref, atol=1e-9, rtol=0)
        assert np.allclose(f.P, P - K @ Hx @ P, atol=1e-9, rtol=1e-7)


def test_a_frame_without_markers_is_a_pure_prediction(
    subject: tuple[HandGeometry, HandGeometry],
) -> None:
    nominal, _ = subject
    model = MarkerModel(nominal, marker_layout("joints"))
    f = PostureEKF(model, RATE, tau=None, q0=np.full(20, 0.2))
    f.x[20:] = 0.1
    q = f.step(np.full((model.n_markers, 3), np.nan))
    assert np.allclose(q, 0.2 + 0.1 / RATE)
    assert np.allclose(f.x[20:], 0.1)


def test_synergy_prior_fills_in_unobservable_joints(
    subject: tuple[HandGeometry, HandGeometry],
) -> None:
    """Fingertips hidden: the DIPs are unobservable; the prior (fitted on other motions)
    recovers them from the PIPs (seed 000 slide 42: reconstruction with a-priori information)."""
    _, truth = subject
    layout = marker_layout("joints")
    model = MarkerModel(truth, layout)
    train = np.concatenate([motion(4.0, s) for s in (10, 11, 12)])
    basis = SynergyBasis.fit(train, names=JOINT_NAMES_20)
    tips = tuple(layout.indices(["I_TIP", "M_TIP", "R_TIP", "L_TIP"]))
    s = simulate_stream(model, motion(3.0, 3), RATE, np.random.default_rng(3), hidden=tips)
    plain = PostureEKF(model, RATE).run(s.X)
    prior = PostureEKF(model, RATE, prior=basis).run(s.X)
    e_plain = rmse_deg(plain[:, DIPS], s.q_true[:, DIPS])
    e_prior = rmse_deg(prior[:, DIPS], s.q_true[:, DIPS])
    assert e_prior < 0.4 * e_plain and e_prior < 6.0, (e_prior, e_plain)
    seen = [j for j in range(20) if j not in DIPS]  # the prior does not spoil what is seen
    assert rmse_deg(prior[:, seen], s.q_true[:, seen]) < 1.2 * rmse_deg(
        plain[:, seen], s.q_true[:, seen]
    )


def test_ekf_bad_input(subject: tuple[HandGeometry, HandGeometry]) -> None:
    nominal, _ = subject
    model = MarkerModel(nominal, marker_layout("joints"))
    with pytest.raises(DataError, match="rate"):
        PostureEKF(model, 0.0)
    wrong = SynergyBasis.fit(np.random.default_rng(0).normal(size=(50, 20)))
    with pytest.raises(DataError, match="20-DoF hand"):
        PostureEKF(model, RATE, prior=wrong)
    with pytest.raises(DataError, match=r"\(N, 26, 3\)"):
        PostureEKF(model, RATE).run(np.zeros((4, 36, 3)))
