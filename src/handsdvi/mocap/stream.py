"""Simulated marker streams: a motion replayed on a hand, sampled, noisy and occluded.

Seed 000 slide 41 describes an active-LED motion-capture system streaming "up to 480 Hz". The
stream here is that of a marker layout on a :class:`~handsdvi.mocap.model.MarkerModel`:

* the motion (joint angles over time, e.g. a West & Hogan reach recorded at about 33 Hz) is
  resampled at the stream rate by a shape-preserving cubic (PCHIP, no overshoot past the joint
  limits) -- :func:`resample_motion`;
* every coordinate gets independent Gaussian noise, ``noise`` m standard deviation (default
  0.5 mm, the order of a calibrated optical system's marker jitter);
* occlusions are per-marker dropouts in bursts: each marker follows a two-state Markov chain
  (visible / hidden) whose stationary hidden fraction is ``occlusion`` and whose mean hidden
  run is ``burst`` seconds (default 0.1 s), started from the stationary distribution. A hidden
  marker is NaN in :attr:`MarkerStream.X`.

Positions are in the palm frame: the stream stands for markers after the palm's rigid body
has been registered (the palm markers are still streamed, for the geometric constructions).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import PchipInterpolator

from handsdvi._checks import check_float
from handsdvi.errors import DataError
from handsdvi.mocap.model import MarkerModel

__all__ = [
    "MAX_RATE_HZ",
    "MarkerStream",
    "check_rate",
    "occlusion_mask",
    "resample_motion",
    "simulate_stream",
]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

MAX_RATE_HZ: float = 480.0
"""Highest stream rate (Hz) of the motion-capture system of seed 000 slide 41."""


@dataclass(frozen=True, eq=False)
class MarkerStream:
    """A simulated marker stream and its truth.

    Attributes
    ----------
    t : (N,) array
        Frame times (s), from 0 at ``1 / rate`` steps.
    X : (N, M, 3) array
        Measured marker positions (m, palm frame); NaN where hidden.
    visible : (N, M) bool array
        Which markers were seen.
    q_true : (N, 20) array
        The true joint angles (rad) that made the markers.
    rate : float
        Frames per second.
    noise : float
        Noise standard deviation (m) per coordinate.
    """

    t: FloatArray
    X: FloatArray
    visible: BoolArray
    q_true: FloatArray
    rate: float
    noise: float

    @property
    def occluded_fraction(self) -> float:
        """Fraction of marker samples hidden."""
        return float(1.0 - self.visible.mean())


def check_rate(rate: object) -> float:
    """Return ``rate`` (Hz) as a float in (0, 480], or raise a :class:`DataError`."""
    r = check_float("rate", rate, positive=True)
    if r > MAX_RATE_HZ:
        raise DataError(
            f"rate: expected at most {MAX_RATE_HZ:g} Hz (the system of seed 000 slide 41), "
            f"got {r:g}; lower it"
        )
    return r


def resample_motion(t: ArrayLike, q: ArrayLike, rate: float) -> tuple[FloatArray, FloatArray]:
    """Resample a motion at ``rate`` Hz with a shape-preserving cubic (PCHIP).

    Parameters
    ----------
    t : array_like, shape (n,)
        Strictly increasing sample times (s).
    q : array_like, shape (n, d)
        Joint angles (rad).
    rate : float
        Output rate (Hz), in (0, 480].

    Returns
    -------
    t_out : ndarray, shape (N,)
        ``0, 1/rate, ...`` up to the motion's duration.
    q_out : ndarray, shape (N, d)

    Raises
    ------
    DataError
        Shapes, non-finite values, fewer than 2 samples or non-increasing times.
    """
    r = check_rate(rate)
    tt = np.asarray(t, dtype=float).reshape(-1)
    qq = np.asarray(q, dtype=float)
    if qq.ndim != 2 or qq.shape[0] != tt.size or tt.size < 2:
        raise DataError(
            f"motion: expected t (n,) and q (n, d) with n >= 2, got {tt.shape} and {qq.shape}"
        )
    if not (np.all(np.isfinite(tt)) and np.all(np.isfinite(qq))):
        raise DataError("motion: expected finite values; drop the NaN samples first")
    if np.any(np.diff(tt) <= 0):
        raise DataError("motion: time stamps must increase strictly; split the trials first")
    tt = tt - tt[0]
    t_out = np.arange(0.0, tt[-1] + 1e-12, 1.0 / r)
    return t_out, PchipInterpolator(tt, qq, axis=0)(t_out)


def occlusion_mask(
    n_frames: int, n_markers: int, occlusion: float, burst_frames: float, rng: np.random.Generator
) -> BoolArray:
    """Visibility of each marker in each frame from a two-state Markov chain per marker.

    Parameters
    ----------
    n_frames, n_markers : int
        Output shape (N, M).
    occlusion : float
        Stationary hidden fraction P in [0, 1).
    burst_frames : float
        Mean length of a hidden run, in frames (>= 1).
    rng : numpy.random.Generator

    Returns
    -------
    ndarray of bool, shape (N, M)
        True where visible. Hidden -> visible with probability ``1 / burst_frames`` per frame,
        visible -> hidden with ``P / (1 - P) / burst_frames``, so that ``P`` is stationary.

    Raises
    ------
    DataError
        ``occlusion`` outside [0, 1) or ``burst_frames < 1``.
    """
    P = check_float("occlusion", occlusion, nonnegative=True)
    if P >= 1.0:
        raise DataError(f"occlusion: expected a probability in [0, 1), got {P}")
    b = check_float("burst", burst_frames, positive=True)
    if b < 1.0:
        raise DataError(
            f"burst: expected a mean hidden run of at least one frame, got {b:.3g} frames; "
            "lengthen the burst or raise the rate"
        )
    vis = np.ones((n_frames, n_markers), dtype=bool)
    if P == 0.0 or n_frames == 0:
        return vis
    p_show = 1.0 / b
    p_hide = min(1.0, P / (1.0 - P) * p_show)
    u = rng.random((n_frames, n_markers))
    state = rng.random(n_markers) >= P
    for i in range(n_frames):
        state = np.where(state, u[i] >= p_hide, u[i] < p_show)
        vis[i] = state
    return vis


def simulate_stream(
    model: MarkerModel,
    q: ArrayLike,
    rate: float,
    rng: np.random.Generator,
    noise: float = 0.0005,
    occlusion: float = 0.0,
    burst: float = 0.1,
    hidden: tuple[int, ...] = (),
) -> MarkerStream:
    """The marker stream of a motion already sampled at ``rate``.

    Parameters
    ----------
    model : MarkerModel
        The *true* hand (the subject's geometry) and its layout.
    q : array_like, shape (N, 20)
        Joint angles (rad) per frame (see :func:`resample_motion`).
    rate : float
        Frame rate (Hz), in (0, 480].
    rng : numpy.random.Generator
        Source of noise and occlusions (seed it).
    noise : float, optional
        Standard deviation (m) of the Gaussian noise on every coordinate; default 0.5 mm.
    occlusion : float, optional
        Stationary hidden fraction per marker in [0, 1); default 0.
    burst : float, optional
        Mean hidden run (s); default 0.1 s.
    hidden : tuple of int, optional
        Marker rows never seen (a marker left off the hand, or always occluded).

    Returns
    -------
    MarkerStream

    Raises
    ------
    DataError
        Bad ``q`` shape or values, rate, noise, occlusion or burst.
    """
    r = check_rate(rate)
    sd = check_float("noise", noise, nonnegative=True)
    Q = np.asarray(q, dtype=float)
    if Q.ndim != 2 or Q.shape[1] != 20 or not np.all(np.isfinite(Q)):
        raise DataError(f"q: expected finite joint angles of shape (N, 20), got {Q.shape}")
    n = Q.shape[0]
    X = model.positions(Q) + sd * rng.standard_normal((n, model.n_markers, 3))
    vis = occlusion_mask(n, model.n_markers, occlusion, burst * r, rng)
    if hidden:
        vis[:, list(hidden)] = False
    X[~vis] = np.nan
    return MarkerStream(np.arange(n) / r, X, vis, Q, r, sd)
