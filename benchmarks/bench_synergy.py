"""Benchmarks of the synergy core (issue 2).

1. Fitting the West & Hogan reach-and-grasp set (4000 x 23 x 7) subject by subject.
2. Projecting 10^6 postures (23 joints) onto a basis.
3. The future 1 kHz hot path: one ``project`` + ``force_from_synergy`` pair on a 9-D basis.

Each is compared with a plain-numpy baseline measured in the same run.
"""

from __future__ import annotations

import numpy as np
import scipy.io

from _timing import measure, report
from handsdvi._shared import shared_dir
from handsdvi.synergy import SynergyBasis


def west_hogan() -> tuple[np.ndarray, str]:
    d = shared_dir()
    if d is not None and (d / "data/west_hogan_2024/X_R2G_bySubject.mat").is_file():
        f = d / "data/west_hogan_2024/X_R2G_bySubject.mat"
        return scipy.io.loadmat(f)["X_R2G_bySubject"], "West & Hogan"
    rng = np.random.default_rng(0)
    print("(../shared absent: synthetic data of the same shape)")
    return rng.normal(size=(4000, 23, 7)), "synthetic 4000x23x7"


def numpy_fit(X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    mean = X.mean(axis=0)
    _, s, vt = np.linalg.svd(X - mean, full_matrices=False)
    return vt.T, s**2 / np.sum(s**2)


def main() -> list[str]:
    rows = []
    X, label = west_hogan()

    def fit_all() -> None:
        for s in range(X.shape[2]):
            SynergyBasis.fit(X[:, :, s])

    def np_fit_all() -> None:
        for s in range(X.shape[2]):
            numpy_fit(X[:, :, s])

    rows.append(
        report(
            f"fit {label}, 7 subjects (4000x23 each)",
            measure("SynergyBasis.fit x7", fit_all, calls=30),
            measure("numpy mean+svd x7", np_fit_all, calls=30),
        )
    )

    rng = np.random.default_rng(1)
    basis = SynergyBasis.fit(X[:, :, 0])
    P = rng.normal(size=(1_000_000, 23))
    S, mean = basis.S.copy(), basis.mean.copy()
    rows.append(
        report(
            "project 10^6 postures (23-D, k=23)",
            measure("SynergyBasis.project", lambda: basis.project(P), calls=15),
            measure("numpy (X - mean) @ S", lambda: (P - mean) @ S, calls=15),
        )
    )

    b9 = SynergyBasis.fit(rng.normal(size=(500, 9)) @ rng.normal(size=(9, 9)))
    x = rng.normal(size=9)
    sigma = np.empty(9)
    F = np.empty(9)
    S9, m9 = b9.S.copy(), b9.mean.copy()

    def hot() -> None:
        b9.project(x, out=sigma)
        b9.force_from_synergy(sigma, out=F)

    def np_hot() -> None:
        s = S9.T @ (x - m9)
        S9 @ s

    rows.append(
        report(
            "hot path: project + force_from_synergy (9-D)",
            measure("SynergyBasis (out=, no allocation)", hot, calls=20000, inner=10),
            measure("numpy S.T @ (x - mean); S @ z", np_hot, calls=20000, inner=10),
        )
    )
    return rows


if __name__ == "__main__":
    main()
