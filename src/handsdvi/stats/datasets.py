"""Recorded hand motion as data sets for the statistical tools (seed 000 slide 42).

Two layouts of the West & Hogan (2024) recordings (../shared/data/west_hogan_2024, CyberGlove,
23 joint angles in rad, :data:`~handsdvi.kinematics.CYBERGLOVE_JOINTS`) are read, through the
project's readers (:mod:`handsdvi.io`):

* trajectories, ``X_R2G_SUBJECTbyOBJECT_raw.mat``: a subjects x objects cell array, each cell an
  (n, 23) recording; its time stamps, ``t_R2G_SUBJECTbyOBJECT_raw.mat`` beside it, restart at
  each reach-to-grasp trial (4 per cell in the data), which is how a cell is cut into trials
  (:func:`load_reaches` -> :class:`ReachSet`);
* postures, ``X_R2G_bySubject.mat``: an (N, 23, S) array, samples x joints x subject
  (:func:`load_postures` -> :class:`PostureSet`); a trajectory file is also accepted there, each
  subject's trials then pooled.

:func:`phase_resample` puts a trial on a grid of normalised time (phase 0 at the first sample, 1
at the last), so that trials of different durations and sampling rates (33 Hz to 200 Hz in the
data) can be compared sample by sample.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handsdvi.errors import DataError, HandsDviWarning
from handsdvi.io import Dataset, read_variable
from handsdvi.kinematics import CYBERGLOVE_JOINTS

__all__ = [
    "REACH_OBJECTS",
    "PostureSet",
    "ReachSet",
    "ReachTrial",
    "check_joint_names",
    "load_postures",
    "load_reaches",
    "phase_resample",
]

FloatArray = NDArray[np.float64]

REACH_OBJECTS: tuple[str, ...] = (
    "scissors",
    "zip tie",
    "screwdriver",
    "wire harness tied",
    "wire harness untied",
)
"""The five objects of the West & Hogan reach-to-grasp recordings, in column order."""


@dataclass(frozen=True, eq=False)
class ReachTrial:
    """One reach-to-grasp trial of one subject and object.

    Attributes
    ----------
    subject, obj : int
        1-based subject (row of the cell array) and object (column).
    t : ndarray, shape (T,)
        Time stamps (s), strictly increasing.
    X : ndarray, shape (T, n)
        Joint angles (rad), finite.
    """

    subject: int
    obj: int
    t: FloatArray
    X: FloatArray


@dataclass(frozen=True, eq=False)
class ReachSet:
    """The reach-to-grasp trials of a trajectory file.

    Attributes
    ----------
    trials : tuple of ReachTrial
        In subject, object, trial order.
    names : tuple of str
        The n joint names (columns of each trial's X).
    objects : tuple of str
        Object names, one per column of the file (``REACH_OBJECTS`` for 5 columns, else
        ``object 1`` ...).
    source : str
        The files read.
    """

    trials: tuple[ReachTrial, ...]
    names: tuple[str, ...]
    objects: tuple[str, ...]
    source: str

    @property
    def subjects(self) -> tuple[int, ...]:
        """The subjects present, 1-based, sorted."""
        return tuple(sorted({tr.subject for tr in self.trials}))

    @property
    def labels(self) -> NDArray[np.int64]:
        """0-based object index of every trial, shape (n_trials,)."""
        return np.array([tr.obj - 1 for tr in self.trials], dtype=np.int64)

    def of_subject(self, subject: int) -> list[ReachTrial]:
        """The trials of one subject (1-based), in object order."""
        return [tr for tr in self.trials if tr.subject == subject]


@dataclass(frozen=True, eq=False)
class PostureSet:
    """Hand postures of several subjects (samples x joints each).

    Attributes
    ----------
    X : tuple of ndarray, each shape (N_s, n)
        Postures (rad) of each subject, finite, N_s >= 2.
    subjects : tuple of int
        1-based subject numbers, one per entry of X.
    names : tuple of str
        The n joint names.
    source : str
        The file read.
    """

    X: tuple[FloatArray, ...]
    subjects: tuple[int, ...]
    names: tuple[str, ...]
    source: str


def check_joint_names(
    requested: Sequence[str] | str, names: Sequence[str] = CYBERGLOVE_JOINTS
) -> tuple[int, ...]:
    """Column indices of joint names (case-insensitive), with an error listing the valid ones.

    Parameters
    ----------
    requested : str or sequence of str
        Names, or one comma-separated string (``"T_Rot,I_MCP"``).
    names : sequence of str
        The valid names in column order (default the 23 CyberGlove joints).

    Returns
    -------
    tuple of int
        0-based column indices, in the order requested.

    Raises
    ------
    DataError
        An unknown or repeated name, or none at all.
    """
    items = (
        [s.strip() for s in requested.split(",") if s.strip()]
        if isinstance(requested, str)
        else [str(s).strip() for s in requested]
    )
    if not items:
        raise DataError(
            f"sensors: expected at least one joint name, got none; choose from {', '.join(names)}"
        )
    lower = {n.lower(): i for i, n in enumerate(names)}
    unknown = [s for s in items if s.lower() not in lower]
    if unknown:
        raise DataError(
            f"sensors: unknown joint name(s) {', '.join(repr(u) for u in unknown)}; expected "
            f"names from {', '.join(names)} (comma-separated, e.g. --sensors T_Rot,I_MCP)"
        )
    idx = tuple(lower[s.lower()] for s in items)
    if len(set(idx)) != len(idx):
        dupes = sorted({names[i] for i in idx if idx.count(i) > 1})
        raise DataError(f"sensors: each joint once, got {', '.join(dupes)} repeated")
    return idx


def phase_resample(t: ArrayLike, X: ArrayLike, n_points: int) -> FloatArray:
    """A trial on ``n_points`` equally spaced phases from its first to its last sample.

    Parameters
    ----------
    t : array_like, shape (T,)
        Time stamps (s), strictly increasing, T >= 2.
    X : array_like, shape (T, n)
        Samples.
    n_points : int
        Grid size P >= 2.

    Returns
    -------
    ndarray, shape (P, n)
        ``X`` linearly interpolated at ``t_0 + phi (t_end - t_0)``, ``phi = 0, 1/(P-1) .. 1``.

    Raises
    ------
    DataError
        Shapes that disagree, fewer than 2 samples, non-increasing time, or P < 2.
    """
    ta = np.asarray(t, dtype=np.float64).ravel()
    Xa = np.asarray(X, dtype=np.float64)
    if Xa.ndim != 2 or Xa.shape[0] != ta.shape[0]:
        raise DataError(
            f"phase_resample: expected X of shape ({ta.shape[0]}, n) to match t, got {Xa.shape}"
        )
    if ta.shape[0] < 2 or np.any(np.diff(ta) <= 0):
        raise DataError(
            "phase_resample: expected at least 2 samples with strictly increasing time stamps"
        )
    if isinstance(n_points, bool) or not isinstance(n_points, int | np.integer) or n_points < 2:
        raise DataError(f"n_points: expected an integer >= 2, got {n_points!r}")
    grid = np.linspace(ta[0], ta[-1], int(n_points))
    out = np.empty((int(n_points), Xa.shape[1]))
    for j in range(Xa.shape[1]):
        out[:, j] = np.interp(grid, ta, Xa[:, j])
    return out


def _mat_path(path: str | os.PathLike[str], what: str) -> Path:
    p = Path(path)
    if p.suffix.lower() != ".mat":
        raise DataError(f"{what}: expected a MATLAB .mat file, got {p}")
    if not p.is_file():
        raise DataError(f"{what}: file {p} not found; check the path")
    return p


def _times_path(path: Path) -> Path:
    name = path.name
    if name.startswith("X_"):
        return path.with_name("t_" + name[2:])
    raise DataError(
        f"{path}: cannot guess the time-stamp file (expected a name starting with 'X_', whose "
        "'t_' twin holds the times); pass the times file explicitly (--times FILE)"
    )


def _check_names(names: Sequence[str], n: int, what: str) -> tuple[str, ...]:
    out = tuple(names)
    if len(out) != n:
        raise DataError(
            f"{what}: the data has {n} columns but {len(out)} joint names were given; expected "
            f"{len(out)} columns (the CyberGlove's 23 joints)"
        )
    return out


def load_reaches(
    path: str | os.PathLike[str],
    times: str | os.PathLike[str] | None = None,
    names: Sequence[str] = CYBERGLOVE_JOINTS,
    min_samples: int = 10,
) -> ReachSet:
    """Read a subjects x objects cell array of trajectories and cut it into trials.

    Parameters
    ----------
    path : path-like
        A ``.mat`` file holding one (S, K) cell array of (n_i, 23) trajectories, such as
        ``X_R2G_SUBJECTbyOBJECT_raw.mat``.
    times : path-like, optional
        The matching cell array of (n_i, 1) time stamps (s); default the ``t_`` twin of
        ``path`` (``t_R2G_SUBJECTbyOBJECT_raw.mat``).
    names : sequence of str
        Joint names, one per column.
    min_samples : int
        Trials with fewer samples are dropped with a warning.

    Returns
    -------
    ReachSet

    Raises
    ------
    DataError
        Missing files, not a cell array, cells of different shapes, joint and time cells of
        different lengths, non-finite values, or a subject whose cells are all empty (a subject
        with no data).

    Warns
    -----
    HandsDviWarning
        An empty cell (one subject and object without data), or a trial dropped as too short.
    """
    p = _mat_path(path, "trajectories")
    tp = _mat_path(times if times is not None else _times_path(p), "time stamps")
    C, kind, source = read_variable(p)
    Ct, kind_t, source_t = read_variable(tp)
    for arr, kd, what in ((C, kind, source), (Ct, kind_t, source_t)):
        if kd != "cell" or arr.ndim != 2:
            raise DataError(
                f"{what}: expected a subjects x objects cell array of trajectories, got a "
                f"{kd} of shape {arr.shape}; for an (N, 23, S) posture array use load_postures "
                "(CLI: stats reconstruct)"
            )
    if C.shape != Ct.shape:
        raise DataError(
            f"{source_t}: expected a {C.shape[0]} x {C.shape[1]} cell array like {source}, got "
            f"{Ct.shape[0]} x {Ct.shape[1]}; pass the matching times file"
        )
    n_subj, K = C.shape
    objects = (
        REACH_OBJECTS if K == len(REACH_OBJECTS) else tuple(f"object {k + 1}" for k in range(K))
    )
    col_names: tuple[str, ...] | None = None
    trials: list[ReachTrial] = []
    for s in range(n_subj):
        n_before = len(trials)
        for k in range(K):
            X = np.asarray(C[s, k], dtype=np.float64)
            t = np.asarray(Ct[s, k], dtype=np.float64).ravel()
            if X.size == 0:
                warnings.warn(
                    f"{p.name}: subject {s + 1}, object {k + 1} has no samples; skipped",
                    HandsDviWarning,
                    stacklevel=2,
                )
                continue
            where = f"{p.name}, subject {s + 1}, object {k + 1}"
            if X.ndim != 2:
                raise DataError(f"{where}: expected an (n, joints) trajectory, got {X.shape}")
            if col_names is None:
                col_names = _check_names(names, X.shape[1], where)
            ds = Dataset(np.ascontiguousarray(X), _check_names(col_names, X.shape[1], where), where)
            if t.shape[0] != ds.X.shape[0] or not np.isfinite(t).all():
                raise DataError(
                    f"{where}: expected {ds.X.shape[0]} finite time stamps (one per posture), got "
                    f"{t.shape[0]}; pass the matching times file"
                )
            cuts = np.flatnonzero(np.diff(t) <= 0) + 1
            for seg in np.split(np.arange(t.size), cuts):
                if seg.size < min_samples:
                    warnings.warn(
                        f"{where}: a trial of {seg.size} samples (< {min_samples}) dropped",
                        HandsDviWarning,
                        stacklevel=2,
                    )
                    continue
                trials.append(ReachTrial(s + 1, k + 1, t[seg].copy(), np.array(ds.X[seg])))
        if len(trials) == n_before:
            raise DataError(
                f"{p.name}: subject {s + 1} has no data (all {K} cells empty or too short); "
                f"expected at least one trial of >= {min_samples} samples per subject; remove "
                "the subject's row or record it"
            )
    assert col_names is not None  # S >= 1 and every subject has a trial
    return ReachSet(tuple(trials), col_names, objects, f"{source}; times {source_t}")


def load_postures(
    path: str | os.PathLike[str], names: Sequence[str] = CYBERGLOVE_JOINTS
) -> PostureSet:
    """Read the postures of several subjects from a ``.mat`` file.

    Parameters
    ----------
    path : path-like
        An (N, n, S) array (samples x joints x subject, ``X_R2G_bySubject.mat``), or an (S, K)
        cell array of (n_i, n) trajectories (each subject's cells stacked).
    names : sequence of str
        Joint names, one per column.

    Returns
    -------
    PostureSet
        Rows with NaN/Inf are dropped per subject.

    Raises
    ------
    DataError
        A missing file, a layout other than the two above, or a subject with fewer than two
        finite postures (a subject with no data).
    """
    p = _mat_path(path, "postures")
    A, kind, source = read_variable(p)
    per: list[np.ndarray] = []
    if kind == "array":
        if A.ndim != 3:
            raise DataError(
                f"{source}: expected an (N, joints, subjects) array or a subjects x objects cell "
                f"array, got an array of shape {A.shape}"
            )
        per = [np.asarray(A[:, :, s], dtype=np.float64) for s in range(A.shape[2])]
    else:
        if A.ndim != 2:
            raise DataError(f"{source}: expected a subjects x objects cell array, got {A.shape}")
        for s in range(A.shape[0]):
            cells = [np.asarray(c, dtype=np.float64) for c in A[s] if np.asarray(c).size]
            if any(c.ndim != 2 for c in cells) or len({c.shape[1] for c in cells}) > 1:
                raise DataError(
                    f"{source}: subject {s + 1}'s cells are not (n, joints) trajectories of one "
                    "width"
                )
            per.append(np.concatenate(cells) if cells else np.empty((0, len(names))))
    out: list[FloatArray] = []
    col_names: tuple[str, ...] = tuple(names)
    for s, X in enumerate(per):
        good = X[np.isfinite(X).all(axis=1)] if X.ndim == 2 else X
        if X.ndim != 2 or good.shape[0] < 2:
            raise DataError(
                f"{p.name}: subject {s + 1} has no data ({0 if X.ndim != 2 else good.shape[0]} "
                "finite postures); expected at least 2 per subject; remove the subject or record "
                "it"
            )
        col_names = _check_names(names, good.shape[1], f"{p.name}, subject {s + 1}")
        out.append(Dataset(np.ascontiguousarray(good), col_names, source).X)
    return PostureSet(tuple(out), tuple(range(1, len(out) + 1)), col_names, source)
