"""Observability of the joint angles under a marker layout (seed 000 slide 41).

At a posture ``q`` the markers seen determine the angles to first order through the stacked
Jacobian ``H`` (3 m, 20) of :class:`~handsdvi.mocap.model.MarkerModel`. Joint ``j`` is
*observable* when ``e_j`` lies in the row space of ``H``: no direction of the null space of
``H`` (the motions the markers cannot see) moves it. Numerically, with the SVD ``H = U diag(s)
V^T`` and the null directions ``V_0`` (singular values at most ``rtol * s_max``), joint ``j`` is
unobservable when ``|V_0^T e_j| > 1e-6``. A zero column (a joint that moves no visible marker)
and two dependent columns (two joints that move the markers alike) are both caught.

For the observable joints the single-frame Cramer-Rao bound ``sigma * sqrt((H^T H)^+_jj)``
(rad) says how well one frame pins them down with marker noise ``sigma``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handsdvi.errors import DataError
from handsdvi.kinematics import JOINT_NAMES_20
from handsdvi.mocap.model import MarkerModel

__all__ = ["Observability", "observability", "unobservable_fraction"]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]


@dataclass(frozen=True, eq=False)
class Observability:
    """The observability of the 20 joints at one posture.

    Attributes
    ----------
    rank : int
        Rank of the visible markers' Jacobian (at most 20).
    unobservable : tuple of str
        Joint names the markers cannot determine.
    observable : (20,) bool array
        Per joint.
    crlb : (20,) array
        Single-frame Cramer-Rao bound (rad) per joint for the given noise; inf if unobservable.
    singular_values : (<=20,) array
        Of ``H`` (m/rad).
    """

    rank: int
    unobservable: tuple[str, ...]
    observable: BoolArray
    crlb: FloatArray
    singular_values: FloatArray


def _null_check(H: FloatArray, rtol: float) -> tuple[int, BoolArray, FloatArray, FloatArray]:
    _, s, Vt = np.linalg.svd(H, full_matrices=True)
    tol = rtol * (s[0] if s.size and s[0] > 0 else 1.0)
    rank = int(np.sum(s > tol))
    null = Vt[rank:]  # (20 - rank, 20)
    observable = np.linalg.norm(null, axis=0) <= 1e-6
    return rank, observable, s, Vt


def observability(
    model: MarkerModel,
    q: ArrayLike | None = None,
    visible: ArrayLike | None = None,
    noise: float = 0.0005,
    rtol: float = 1e-8,
) -> Observability:
    """Which joints a layout can see at a posture.

    Parameters
    ----------
    model : MarkerModel
        Layout on a geometry.
    q : array_like, shape (20,), optional
        Posture (rad); default the flat hand.
    visible : array_like of bool, shape (M,), optional
        Markers seen; default all.
    noise : float, optional
        Marker noise (m) for the Cramer-Rao bound; default 0.5 mm.
    rtol : float, optional
        Relative singular-value threshold of the rank; default 1e-8.

    Returns
    -------
    Observability

    Raises
    ------
    DataError
        Wrong shapes or non-finite ``q``.
    """
    qa = np.zeros(20) if q is None else np.asarray(q, dtype=float)
    if qa.shape != (20,) or not np.all(np.isfinite(qa)):
        raise DataError(f"q: expected 20 finite joint angles (rad), got shape {qa.shape}")
    vis = np.ones(model.n_markers, bool) if visible is None else np.asarray(visible, bool)
    if vis.shape != (model.n_markers,):
        raise DataError(f"visible: expected {model.n_markers} flags, got shape {vis.shape}")
    _, H = model.positions_and_jacobian(qa)
    Hv = H[np.repeat(vis, 3)]
    if Hv.shape[0] == 0:
        Hv = np.zeros((1, 20))
    rank, observable, s, _ = _null_check(Hv, rtol)
    cov = np.linalg.pinv(Hv.T @ Hv, rcond=rtol**2)
    crlb = np.where(observable, noise * np.sqrt(np.maximum(np.diag(cov), 0.0)), np.inf)
    names = tuple(n for n, ok in zip(JOINT_NAMES_20, observable, strict=True) if not ok)
    return Observability(rank, names, observable, crlb, s)


def unobservable_fraction(
    model: MarkerModel, q: ArrayLike, visible: ArrayLike, rtol: float = 1e-8, stride: int = 1
) -> FloatArray:
    """Fraction of frames in which each joint is unobservable from the markers then visible.

    Parameters
    ----------
    model : MarkerModel
        Layout on a geometry.
    q : array_like, shape (N, 20)
        Postures (rad), e.g. the true motion.
    visible : array_like of bool, shape (N, M)
        Visibility per frame (:attr:`~handsdvi.mocap.stream.MarkerStream.visible`).
    rtol : float, optional
        As in :func:`observability`.
    stride : int, optional
        Evaluate every ``stride``-th frame (default every frame).

    Returns
    -------
    ndarray, shape (20,)
        Per joint, in [0, 1].

    Raises
    ------
    DataError
        Mismatched shapes.
    """
    Q = np.asarray(q, dtype=float)
    V = np.asarray(visible, dtype=bool)
    if Q.ndim != 2 or Q.shape[1] != 20 or V.shape != (Q.shape[0], model.n_markers):
        raise DataError(
            f"q and visible: expected (N, 20) and (N, {model.n_markers}), got {Q.shape} and "
            f"{V.shape}"
        )
    idx = np.arange(0, Q.shape[0], max(1, int(stride)))
    bad = np.zeros(20)
    for i in idx:
        _, H = model.positions_and_jacobian(Q[i])
        Hv = H[np.repeat(V[i], 3)]
        if Hv.shape[0] == 0:
            bad += 1.0
            continue
        bad += ~_null_check(Hv, rtol)[1]
    out: FloatArray = bad / max(idx.size, 1)
    return out
