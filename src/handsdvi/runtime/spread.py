"""The distribution of a per-period quantity in constant memory (loop timing, latency).

:class:`Spread` keeps a count, the exact minimum, maximum and mean, and a histogram of
``bins`` bins over ``[lo, hi)``: equal bins (percentiles to within ``(hi - lo) / bins``) or,
with ``log=True``, geometric ones (to within the ratio ``(hi / lo) ** (1 / bins)``). Values
outside go to two end bins, whose percentiles are clamped to the exact minimum and maximum.
A station runs for hours at 1 kHz: one float a period would be 29 MB an hour.
"""

from __future__ import annotations

import math

from handsdvi.errors import DataError

__all__ = ["Spread"]


class Spread:
    """Count, extremes, mean and histogram percentiles of a stream of floats (module docstring).

    Raises
    ------
    DataError
        ``lo >= hi``, non-finite bounds, ``bins < 1``, or ``lo <= 0`` with ``log``.
    """

    def __init__(self, lo: float, hi: float, bins: int = 2000, log: bool = False) -> None:
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi and bins >= 1):
            raise DataError(f"Spread: expected lo < hi and bins >= 1, got {lo}, {hi}, {bins}")
        if log and lo <= 0.0:
            raise DataError(f"Spread: geometric bins need lo > 0, got {lo}")
        self.lo, self.hi, self.bins, self.log = float(lo), float(hi), int(bins), log
        span = math.log(self.hi / self.lo) if log else self.hi - self.lo
        self._scale = self.bins / span
        self.hist = [0] * (self.bins + 2)  # [below lo, bins..., at or above hi]
        self.n = 0
        self.min, self.max = math.inf, -math.inf
        self._sum = 0.0

    def add(self, x: float) -> None:
        """Count one value (constant time and memory)."""
        self.n += 1
        self._sum += x
        if x < self.min:
            self.min = x
        if x > self.max:
            self.max = x
        if x < self.lo:
            self.hist[0] += 1
        elif x >= self.hi:
            self.hist[-1] += 1
        else:
            u = math.log(x / self.lo) if self.log else x - self.lo
            self.hist[1 + min(self.bins - 1, int(u * self._scale))] += 1

    @property
    def mean(self) -> float:
        """The mean (0 when empty)."""
        return self._sum / self.n if self.n else 0.0

    def percentile(self, p: float) -> float:
        """The ``p`` th percentile (0-100), from the histogram (0 when empty)."""
        if not self.n:
            return 0.0
        rank = p / 100.0 * (self.n - 1)
        acc = 0
        for i, c in enumerate(self.hist):
            if acc + c > rank:
                if i == 0:
                    return self.min
                if i == self.bins + 1:
                    return self.max
                u = (i - 1 + (rank - acc + 0.5) / c) / self._scale  # within the bin
                v = self.lo * math.exp(u) if self.log else self.lo + u
                return min(max(v, self.min), self.max)
            acc += c
        return self.max
