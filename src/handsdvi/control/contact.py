"""Contact onset detection and grasped-object stiffness from the interaction torque.

Seed 002 (§III, Fig. 6) could not tell a soft object from a stiff one from the magnitude of the
observed interaction torque. What does tell them apart is how the torque *grows with motor
travel* after contact: squeezing a compliant object lets the motor keep turning while
``tau_int`` rises slowly; a stiff object stops the motor while ``tau_int`` rises steeply. The
motor-axis grasp stiffness is the slope::

    k_grasp = d tau_int / d q           (N m/rad, motor side)

estimated by least squares over the samples after contact onset while the hand is closing.
It is the series combination of the object and of the hand's own compliance (phalanges,
tendon), so it saturates at the hand's stiffness for rigid objects; the classification threshold
sits between the two regimes.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from handsdvi.errors import DataError

__all__ = ["ContactDetector", "StiffnessEstimate", "estimate_grasp_stiffness"]


class ContactDetector:
    """Hysteresis threshold on ``tau_int`` with a minimum duration (floats only, hot path).

    Parameters
    ----------
    on, off : float
        Torque thresholds (N m) for contact onset and release, ``off < on``.
    min_steps : int
        Consecutive steps above ``on`` needed to declare contact (debounce).
    """

    def __init__(self, on: float, off: float, min_steps: int = 5) -> None:
        if not (math.isfinite(on) and math.isfinite(off) and 0 <= off < on):
            raise DataError(f"thresholds: expected 0 <= off < on, got on={on!r}, off={off!r}")
        if int(min_steps) < 1:
            raise DataError(f"min_steps: expected >= 1, got {min_steps}")
        self.on, self.off, self.min_steps = float(on), float(off), int(min_steps)
        self.reset()

    def reset(self) -> None:
        """No contact."""
        self.in_contact = False
        self._count = 0

    def update(self, tau_int: float) -> bool:
        """Feed one sample; returns whether the hand is in contact."""
        if self.in_contact:
            if tau_int < self.off:
                self.in_contact = False
                self._count = 0
        elif tau_int > self.on:
            self._count += 1
            if self._count >= self.min_steps:
                self.in_contact = True
        else:
            self._count = 0
        return self.in_contact


class StiffnessEstimate(NamedTuple):
    """Motor-axis grasp stiffness from a squeeze."""

    stiffness: float  # N m/rad, motor side
    q_contact: float  # motor angle at contact onset (rad)
    travel: float  # motor travel after contact used in the fit (rad)
    n_samples: int
    r2: float


def estimate_grasp_stiffness(
    q: ArrayLike,
    tau_int: ArrayLike,
    contact: ArrayLike,
    q_dot: ArrayLike | None = None,
    tau_range: tuple[float, float] = (0.2, 0.9),
    q_max: float = np.inf,
) -> StiffnessEstimate:
    """Fit ``tau_int = k (q - q_c) + c`` over the squeeze (the longest run of contact).

    Only samples of that run, while the hand is closing (``q_dot > 0`` if given) and
    while ``tau_int`` lies between the fractions ``tau_range`` of its maximum in that squeeze,
    are used: the lower bound skips the onset transient, the upper bound the saturation of the
    motor current.

    Parameters
    ----------
    q, tau_int : (N,) arrays
        Motor angle (rad) and interaction torque (N m), motor side.
    contact : (N,) bool array
        Contact flags (e.g. from :class:`ContactDetector`).
    q_dot : (N,) array, optional
        Motor velocity (rad/s).
    tau_range : (float, float)
        Fractions of the squeeze's peak torque bounding the fitted samples.
    q_max : float
        Largest motor angle used (rad): beyond the range where the hand model was identified
        (near full closure free fingers reach their joint limits) the estimate is not an
        interaction any more.

    Returns
    -------
    StiffnessEstimate

    Raises
    ------
    DataError
        No contact, or too few samples in the squeeze to fit a slope.
    """
    qa = np.asarray(q, dtype=np.float64).reshape(-1)
    ta = np.asarray(tau_int, dtype=np.float64).reshape(-1)
    ca = np.asarray(contact, dtype=bool).reshape(-1)
    if not (qa.shape == ta.shape == ca.shape):
        raise DataError(
            f"q, tau_int, contact: expected equal lengths, got {qa.shape}, {ta.shape}, {ca.shape}"
        )
    if not ca.any():
        raise DataError("no contact in the record: the hand never touched the object")
    # the longest run of contact is the squeeze (short runs are touches or noise)
    edges = np.flatnonzero(np.diff(np.r_[0, ca.astype(np.int8), 0]))
    starts, ends = edges[::2], edges[1::2]
    longest = int(np.argmax(ends - starts))
    start, end = int(starts[longest]), int(ends[longest])
    sl = slice(start, end)
    mask = np.ones(end - start, dtype=bool)
    if q_dot is not None:
        mask &= np.asarray(q_dot, dtype=np.float64).reshape(-1)[sl] > 0
    peak = float(np.max(ta[sl]))
    mask &= (ta[sl] >= tau_range[0] * peak) & (ta[sl] <= tau_range[1] * peak) & (qa[sl] < q_max)
    n = int(mask.sum())
    if n < 5:
        raise DataError(f"squeeze too short to fit a stiffness: {n} usable samples (need 5)")
    x, y = qa[sl][mask], ta[sl][mask]
    A = np.column_stack([x - qa[start], np.ones(n)])
    coef, *_ = np.linalg.lstsq(A, y, rcond=None)
    resid = y - A @ coef
    ss = float(np.sum((y - y.mean()) ** 2))
    r2 = 1.0 - float(np.sum(resid**2)) / ss if ss > 0 else 0.0
    return StiffnessEstimate(float(coef[0]), float(qa[start]), float(np.ptp(x)), n, r2)
