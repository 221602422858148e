"""SynGrasp's postural synergies of the 20-DoF paradigmatic hand as a :class:`SynergyBasis`.

SynGrasp 2.2 (University of Siena) ships ``S_matrix.mat`` (variable ``S``, 20 x 15, derived from
Santello et al. 1998) and ``qm.mat`` (variable ``qm``, 1 x 20, the mean posture, rad). Rows follow
SynGrasp's paradigmatic hand: thumb 4, index 4, middle 4, ring 4, little 4 joints, each finger
(abduction, MCP, PIP, DIP) — the joint order of
:class:`handsdvi.kinematics.ParadigmaticHand` (20 DoF). The angles are in SynGrasp's own
zero and sign conventions (e.g. its abduction angles share one direction across fingers), so
they are synergy coordinates of that model, not angles of our kinematic model.

The columns are not normalised (norms about 0.97-1.27); they are kept as given, so projection
uses the pseudo-inverse (see :meth:`SynergyBasis.from_matrix`).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import scipy.io

from handsdvi.errors import DataError
from handsdvi.kinematics import ParadigmaticHand
from handsdvi.synergy import SynergyBasis

__all__ = ["load_syngrasp_synergies"]


def _load_var(path: Path, var: str, shape: tuple[int, int]) -> np.ndarray:
    if not path.is_file():
        raise DataError(f"{path}: file not found (expected SynGrasp's {path.name})")
    try:
        data = scipy.io.loadmat(path)
    except Exception as e:  # scipy raises several unrelated types on a damaged file
        raise DataError(f"{path}: could not be read as a MATLAB file ({e})") from e
    if var not in data:
        keys = sorted(k for k in data if not k.startswith("__"))
        raise DataError(f"{path}: expected variable {var!r}, found {keys}")
    a = np.asarray(data[var], dtype=np.float64)
    if a.shape != shape:
        raise DataError(f"{path}: expected {var} of shape {shape}, got {a.shape}")
    return a


def load_syngrasp_synergies(folder: str | os.PathLike[str]) -> SynergyBasis:
    """Load ``S_matrix.mat`` and ``qm.mat`` from ``folder`` as a joint-space basis.

    Parameters
    ----------
    folder : path-like
        Directory holding SynGrasp's ``S_matrix.mat`` (S, 20 x 15) and ``qm.mat`` (qm, 1 x 20).

    Returns
    -------
    SynergyBasis
        n = 20 joints (names of the 20-DoF paradigmatic hand), k = 15 synergies, non-orthonormal,
        variances unknown (NaN).

    Raises
    ------
    DataError
        A file is missing, unreadable, lacks its variable or has the wrong shape.
    """
    d = Path(folder)
    S = _load_var(d / "S_matrix.mat", "S", (20, 15))
    qm = _load_var(d / "qm.mat", "qm", (1, 20))
    return SynergyBasis.from_matrix(S, qm[0], names=ParadigmaticHand().joint_names, space="joint")
