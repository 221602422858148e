"""Velocity from a quantised encoder: least-squares slope over a sliding window.

Differencing a 12-bit encoder at 1 kHz gives steps of a whole count per millisecond; a
least-squares line through the last ``W`` samples is the FIR differentiator with weights
``w_i = (t_i - t_mean) / sum (t_j - t_mean)^2``. For quantisation step ``D`` (uniform error,
std ``D / sqrt(12)``) its noise is ``D / (dt sqrt(W (W^2 - 1)))`` and its delay ``(W - 1) dt / 2``.
The ring buffer is stored twice over, so each step is one contiguous ``dot``: no allocation.
"""

from __future__ import annotations

import numpy as np

from handsdvi.errors import DataError

__all__ = ["SlopeVelocityEstimator"]


class SlopeVelocityEstimator:
    """Sliding-window least-squares velocity (rad/s) of an angle sampled every ``dt``."""

    def __init__(self, dt: float, window: int = 25) -> None:
        if not dt > 0 or int(window) < 2:
            raise DataError(f"expected dt > 0 and window >= 2, got dt={dt}, window={window}")
        self.dt, self.window = float(dt), int(window)
        t = np.arange(self.window, dtype=np.float64) * self.dt
        tc = t - t.mean()
        self._w = tc / np.sum(tc**2)  # oldest .. newest
        self._buf = np.zeros(2 * self.window)
        self._i = 0
        self._n = 0

    @property
    def delay(self) -> float:
        """Group delay (s)."""
        return 0.5 * (self.window - 1) * self.dt

    def reset(self, angle: float = 0.0) -> None:
        """Fill the window with a constant angle (velocity zero)."""
        self._buf.fill(angle)
        self._i = 0
        self._n = self.window

    def update(self, angle: float) -> float:
        """Push one sample; return the velocity estimate."""
        W = self.window
        if self._n == 0:
            self._buf.fill(angle)
            self._n = W
        self._buf[self._i] = angle
        self._buf[self._i + W] = angle
        self._i = (self._i + 1) % W
        return float(np.dot(self._w, self._buf[self._i : self._i + W]))
