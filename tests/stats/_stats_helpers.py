"""Synthetic West & Hogan-like trajectory files for the stats tests."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import scipy.io


def write_reaches(
    folder: Path,
    n_subjects: int = 3,
    n_objects: int = 2,
    trials: int = 2,
    empty: set[tuple[int, int]] | None = None,
    seed: int = 0,
) -> Path:
    """Write X_/t_ cell files: object k's trials close the hand along a different synergy."""
    rng = np.random.default_rng(seed)
    X = np.empty((n_subjects, n_objects), dtype=object)
    T = np.empty((n_subjects, n_objects), dtype=object)
    dirs = rng.normal(size=(n_objects, 23))
    for s in range(n_subjects):
        offset = rng.normal(0.0, 0.05, 23)
        for k in range(n_objects):
            if empty and (s, k) in empty:
                X[s, k] = np.zeros((0, 23))
                T[s, k] = np.zeros((0, 1))
                continue
            xs, ts = [], []
            for _ in range(trials):
                n = int(rng.integers(30, 50))
                t = np.sort(rng.uniform(0.0, 5.0, n)) + np.arange(n) * 1e-3
                closure = 1.0 / (1.0 + np.exp(-(t - 2.5) * 3.0))
                xs.append(offset + np.outer(closure, dirs[k]) + rng.normal(0.0, 0.02, (n, 23)))
                ts.append(t[:, None])
            X[s, k] = np.concatenate(xs)
            T[s, k] = np.concatenate(ts)
    scipy.io.savemat(folder / "X_R2G_SUBJECTbyOBJECT_raw.mat", {"X_R2G_SUBJECTbyOBJECT": X})
    scipy.io.savemat(folder / "t_R2G_SUBJECTbyOBJECT_raw.mat", {"t_R2G_SUBJECTbyOBJECT": T})
    return folder / "X_R2G_SUBJECTbyOBJECT_raw.mat"
