"""Benchmark of the synergy port (issue 5): one full step, both channels, 9-D, impedance law.

Target: median <= 10 us, p99 <= 50 us. Baseline: the same arithmetic written plainly with
allocating numpy expressions, measured in the same run.
"""

from __future__ import annotations

import functools

import numpy as np

from _timing import measure, report
from handsdvi.control.force_laws import make_law
from handsdvi.control.port import SynergyPort
from handsdvi.synergy.calibration import calibrate_full


def main() -> list[str]:
    rng = np.random.default_rng(0)
    A = rng.normal(size=(9, 9)) * np.geomspace(0.03, 0.001, 9)
    X = rng.normal(size=(500, 9)) @ A.T
    motion = np.outer(np.linspace(-2, 2, 400), A[:, 0])
    cal = calibrate_full(X, motion[0], motion[-1], motion)
    port = SynergyPort(cal, make_law("impedance", cal))
    x = X[3].copy()
    S, mean, db = cal.basis.S, cal.basis.mean, cal.database
    lo, hi = cal.sigma1_open, cal.sigma1_closed

    def naive() -> None:
        sigma = S.T @ (x - mean)
        u = min(max((sigma[0] - lo) / (hi - lo), 0.0), 1.0)
        s = db[round(u * 99)]
        v = db[round(max(u - 0.05, 0.0) * 99)] - sigma
        z = 50.0 * (s - sigma) + 100.0 * 0.01 * v / np.linalg.norm(v)
        S @ z

    ours = measure(
        "SynergyPort.step (impedance)",
        functools.partial(port.step, x, 0.01, 0.4),
        calls=20000,
        inner=10,
    )
    base = measure("plain numpy, allocating", naive, calls=20000, inner=10)
    return [report("synergy port step, 9-D, impedance law with database", ours, base)]


if __name__ == "__main__":
    main()
