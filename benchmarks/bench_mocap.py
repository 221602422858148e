"""Benchmark of motion-capture posture tracking (issue 10, part 3): one frame of markers.

A synthetic reach of the paradigmatic hand (the phalanges layout, 36 markers, 0.5 mm noise,
20 % occluded) is streamed at 120 Hz; each call consumes the next frame. Measured:

1. ``PostureEKF.step`` (predict + information-form update with the synergy prior) against a
   textbook EKF step on the same model in the same run: the same prediction, then
   ``K = P H^T (H P H^T + R)^-1`` on the stacked visible markers and the prior rows
   (``np.linalg.solve`` on the (3 m + 20)-square innovation covariance).
2. ``PostureEKF.step`` against the geometric baseline on one frame
   (:func:`~handsdvi.mocap.geometric.geometric_angles` of seed 003 eq. 16-18, no filtering),
   and against the same baseline vectorised over the whole stream, per frame (offline use).

At 480 Hz (seed 000 slide 41) a frame lasts 2.08 ms.
"""

from __future__ import annotations

import itertools

import numpy as np

from _timing import Timing, measure, report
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


def synthetic_motion(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    lim = ParadigmaticHand().limits
    t = np.arange(n)[:, None] / RATE
    phase = rng.uniform(0, 2 * np.pi, 20)
    q = lim.mean(axis=1) + 0.3 * np.diff(lim, axis=1)[:, 0] * np.sin(2 * np.pi * 0.5 * t + phase)
    return np.asarray(q)


def textbook_step(f: PostureEKF, frame: np.ndarray) -> None:
    """The same filter, updated with the dense Kalman gain (the baseline)."""
    f.predict()
    X, H = f.model.positions_and_jacobian(f.x[:20])
    vis = np.repeat(~np.isnan(frame[:, 0]), 3)
    Hq = np.vstack([H[vis], np.eye(20)])
    Hx = np.hstack([Hq, np.zeros((Hq.shape[0], 20))])
    m = int(vis.sum())
    R = np.zeros((m + 20, m + 20))
    R[:m, :m] = f.r * np.eye(m)
    R[m:, m:] = np.linalg.inv(f._prior_info)
    nu = np.r_[(frame - X).ravel()[vis], f._prior_mean - f.x[:20]]
    PHt = f.P @ Hx.T
    K = np.linalg.solve(Hx @ PHt + R, PHt.T).T
    f.x = f.x + K @ nu
    f.P = f.P - K @ Hx @ f.P


def main() -> list[str]:
    layout = marker_layout("phalanges")
    nominal = HandGeometry.nominal()
    model = MarkerModel(nominal, layout)
    rng = np.random.default_rng(0)
    Q = synthetic_motion(2400, 1)
    stream = simulate_stream(model, Q, RATE, rng, occlusion=0.2)
    basis = SynergyBasis.fit(synthetic_motion(2000, 2), names=JOINT_NAMES_20)
    rows = []

    ours_f = PostureEKF(model, RATE, prior=basis)
    ours_f.initialise(stream.X[0])
    frames_a = itertools.cycle(stream.X[1:])
    base_f = PostureEKF(model, RATE, prior=basis)
    base_f.initialise(stream.X[0])
    frames_b = itertools.cycle(stream.X[1:])
    frames_c = itertools.cycle(stream.X[1:])

    ours = measure("PostureEKF.step", lambda: ours_f.step(next(frames_a)), calls=2000)
    dense = measure("textbook EKF step", lambda: textbook_step(base_f, next(frames_b)), calls=1000)
    rows.append(report("mocap EKF step, 36 markers, 20 % hidden, prior", ours, dense))
    geo = measure(
        "geometric_angles, one frame", lambda: geometric_angles(layout, next(frames_c)), calls=2000
    )
    rows.append(report("mocap EKF step vs geometric eq. 16-18, one frame", ours, geo))
    batch = measure("geometric_angles, 2400 frames", lambda: geometric_angles(layout, stream.X), 30)
    per_frame = Timing("geometric, batched, per frame", batch.samples / stream.X.shape[0])
    rows.append(report("mocap EKF step vs geometric eq. 16-18, batched per frame", ours, per_frame))
    return rows


if __name__ == "__main__":
    main()
