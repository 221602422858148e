"""Static-pose calibration of the hand model's segment lengths (seed 000 slide 41).

"Kinematic hand model that best fits experimental data ... model parameters estimation"
(seed 000 slide 41): with the hand held in a known posture ``q0`` (the flat hand, ``q = 0``)
for a few frames, the markers are averaged over the frames (hidden samples left out) and the
model's parameters ``theta`` -- the 15 moving segment lengths and the 15 base coordinates of a
:class:`~handsdvi.mocap.geometry.HandGeometry` -- are fitted by least squares::

    min_theta  sum_m | x_m(q0; theta) - x_bar_m |^2

At a known posture every marker is affine in ``theta`` (lengths and bases enter as
translations of frames whose rotations depend on ``q0`` only), so one linear least-squares
solve is exact: the columns of ``A = dx / dtheta`` are obtained by unit steps from the nominal
geometry. Parameters the layout cannot see (a column of ``A`` in the span of the others, e.g.
a segment without a marker beyond it) keep their nominal value and are reported.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handsdvi.errors import DataError
from handsdvi.mocap.geometry import HandGeometry
from handsdvi.mocap.layout import MarkerLayout
from handsdvi.mocap.model import MarkerModel

__all__ = ["CalibrationResult", "calibrate_geometry", "parameter_names"]

FloatArray = NDArray[np.float64]

_CHAINS = ("thumb", "index", "middle", "ring", "little")
_SEGMENTS = (("metacarpal", "proximal", "distal"), ("proximal", "middle", "distal"))


def parameter_names() -> tuple[str, ...]:
    """Names of the 30 calibrated parameters: 15 lengths then 15 base coordinates."""
    lengths = [f"{c}_{s}_length" for k, c in enumerate(_CHAINS) for s in _SEGMENTS[min(k, 1)]]
    bases = [f"{c}_base_{a}" for c in _CHAINS for a in "xyz"]
    return (*lengths, *bases)


@dataclass(frozen=True)
class CalibrationResult:
    """A calibrated geometry and how well it fits.

    Attributes
    ----------
    geometry : HandGeometry
        The fitted geometry.
    residual_rms : float
        RMS distance (m) between the averaged markers and the fitted model.
    unidentified : tuple of str
        Parameters the layout does not determine (kept nominal).
    n_frames : int
        Frames averaged.
    """

    geometry: HandGeometry
    residual_rms: float
    unidentified: tuple[str, ...]
    n_frames: int

    def length_errors(self, truth: HandGeometry) -> FloatArray:
        """Fitted minus true segment lengths (m), shape (5, 3)."""
        out: FloatArray = self.geometry.lengths - truth.lengths
        return out


def _pack(g: HandGeometry) -> FloatArray:
    return np.concatenate([g.lengths.ravel(), g.bases.ravel()])


def _unpack(theta: FloatArray, L: float) -> HandGeometry:
    return HandGeometry(theta[:15].reshape(5, 3), theta[15:].reshape(5, 3), L)


def calibrate_geometry(
    layout: MarkerLayout,
    frames: ArrayLike,
    nominal: HandGeometry,
    q0: ArrayLike | None = None,
) -> CalibrationResult:
    """Fit segment lengths and bases to a static pose.

    Parameters
    ----------
    layout : MarkerLayout
        The markers' sites.
    frames : array_like, shape (F, M, 3) or (M, 3)
        Marker positions (m, palm frame) while the hand holds ``q0``; NaN = hidden.
    nominal : HandGeometry
        Starting geometry (e.g. :meth:`HandGeometry.nominal` of the measured hand length); it
        fixes the hand length and the values of unidentified parameters.
    q0 : array_like, shape (20,), optional
        The known posture (rad); default the flat hand ``q = 0``.

    Returns
    -------
    CalibrationResult

    Raises
    ------
    DataError
        Wrong shapes, a marker hidden in every frame that the fit needs, or a fitted length
        outside (0, 0.15] m (markers mislabelled, or the hand not in ``q0``).
    """
    M = np.asarray(frames, dtype=float)
    if M.ndim == 2:
        M = M[None]
    if M.ndim != 3 or M.shape[1:] != (layout.n_markers, 3):
        raise DataError(
            f"frames: expected shape (F, {layout.n_markers}, 3) for the {layout.name!r} layout, "
            f"got {M.shape}"
        )
    q = np.zeros(20) if q0 is None else np.asarray(q0, dtype=float)
    if q.shape != (20,) or not np.all(np.isfinite(q)):
        raise DataError(f"q0: expected 20 finite joint angles (rad), got shape {q.shape}")
    seen = np.isfinite(M).all(axis=2)
    counts = seen.sum(axis=0)
    with np.errstate(invalid="ignore"):
        xbar = (
            np.where(counts[:, None] > 0, np.nansum(M, axis=0), np.nan)
            / np.maximum(counts, 1)[:, None]
        )
    L = nominal.hand_length
    theta0 = _pack(nominal)
    x0 = MarkerModel(nominal, layout).positions(q)
    A = np.empty((3 * layout.n_markers, theta0.size))
    step = 0.01  # m: the model is affine in theta, any step gives the exact column
    for i in range(theta0.size):
        th = theta0.copy()
        th[i] += step
        A[:, i] = (MarkerModel(_unpack(th, L), layout).positions(q) - x0).ravel() / step
    rows = np.repeat(counts > 0, 3)
    b = (xbar - x0).ravel()[rows]
    Ar = A[rows]
    names = parameter_names()
    # Identifiable parameters: those in the row space of A (e_i has no null-space component).
    _, sv, Vt = np.linalg.svd(Ar, full_matrices=True)
    tol = 1e-9 * max(sv[0], 1e-300) if sv.size else 1.0
    rank = int(np.sum(sv > tol))
    null = Vt[rank:]
    unident = tuple(names[i] for i in range(theta0.size) if np.linalg.norm(null[:, i]) > 1e-6)
    dtheta = np.linalg.lstsq(Ar, b, rcond=None)[0]  # minimum norm: unseen directions stay 0
    keep = np.array([n not in unident for n in names])
    theta = theta0 + np.where(keep, dtheta, 0.0)
    lengths = theta[:15]
    if np.any(lengths <= 0.0) or np.any(lengths > 0.15):
        raise DataError(
            f"calibration: fitted segment lengths {lengths.round(4).tolist()} m are not "
            "physical; check that the hand held the calibration posture and the marker labels"
        )
    geometry = _unpack(theta, L)
    fit = MarkerModel(geometry, layout).positions(q)
    d = np.linalg.norm(fit - xbar, axis=1)[counts > 0]
    return CalibrationResult(
        geometry, float(np.sqrt(np.mean(d**2))) if d.size else float("nan"), unident, M.shape[0]
    )
