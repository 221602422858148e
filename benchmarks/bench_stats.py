"""Benchmarks of the statistical tools (issue 9).

1. The online posture estimate (seed 000 slide 42, sensory synergies): 6 glove sensors to 23
   joints with the 3-synergy prior, one frame, ``PostureEstimator.estimate(y, out)``, against
   the same MMSE estimate solved per frame with numpy (``mu + C_us solve(C_ss + R, y - mu_s)``).
   The issue's budget is 20 us per frame.
2. The same estimate allocating its result (``K @ y + b``), to show what ``out=`` saves.

Each is compared with a plain-numpy baseline measured in the same run.
"""

from __future__ import annotations

import numpy as np

from _timing import measure, report
from handsdvi._shared import shared_dir
from handsdvi.stats import PostureEstimator, fit_synergy_prior, load_postures

SENSORS = ("T_Rot", "T_IP", "I_MCP", "R_MCP", "R_PIP", "PA")
BUDGET_S = 20e-6


def postures() -> tuple[np.ndarray, tuple[str, ...], str]:
    d = shared_dir()
    f = None if d is None else d / "data/west_hogan_2024/X_R2G_bySubject.mat"
    if f is not None and f.is_file():
        ps = load_postures(f)
        return np.concatenate(ps.X), ps.names, "West & Hogan"
    from handsdvi.kinematics import CYBERGLOVE_JOINTS

    print("(../shared absent: synthetic postures of the same shape)")
    rng = np.random.default_rng(0)
    X = rng.normal(size=(28000, 5)) @ rng.normal(size=(5, 23)) + rng.normal(0, 0.1, (28000, 23))
    return X, CYBERGLOVE_JOINTS, "synthetic"


def main() -> list[str]:
    X, names, label = postures()
    prior = fit_synergy_prior(X, 3, names)
    noise = 1e-4
    est = PostureEstimator(prior, SENSORS, noise)
    s = np.array(est.sensor_index)
    rng = np.random.default_rng(1)
    frames = X[rng.integers(0, X.shape[0], 1024)][:, s].copy()  # (1024, 6) real readings
    out = np.empty(len(names))
    C, mu = prior.covariance, prior.mean
    C_us, C_ss = C[:, s].copy(), C[np.ix_(s, s)] + noise * np.eye(len(s))
    mu_s = mu[s].copy()
    i = 0

    def ours() -> None:
        nonlocal i
        est.estimate(frames[i & 1023], out)
        i += 1

    def np_solve() -> None:
        nonlocal i
        y = frames[i & 1023]
        mu + C_us @ np.linalg.solve(C_ss, y - mu_s)
        i += 1

    K, b = est.K, est.b

    def np_alloc() -> None:
        nonlocal i
        K @ frames[i & 1023] + b
        i += 1

    t_ours = measure("PostureEstimator.estimate (out=)", ours, calls=20000, inner=10)
    rows = [
        report(
            f"online posture estimate, 6 -> 23 joints ({label} prior, k=3)",
            t_ours,
            measure("numpy solve per frame", np_solve, calls=20000, inner=10),
        ),
        report(
            "online posture estimate vs allocating K @ y + b",
            t_ours,
            measure("numpy K @ y + b (allocates)", np_alloc, calls=20000, inner=10),
        ),
    ]
    verdict = "within" if t_ours.p99 <= BUDGET_S else "OVER"
    print(f"  budget 20 us per frame: p99 {t_ours.p99 * 1e6:.2f} us, {verdict} budget")
    return rows


if __name__ == "__main__":
    main()
