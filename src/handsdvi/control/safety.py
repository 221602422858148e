"""Safety supervisor of an actuator loop: a bad value never reaches the motor.

A small, documented state machine that sits between a controller and a motor current::

    RUN --(non-finite or out-of-range input)--> HOLD --(hold_time elapsed)--> OPEN --> OPENED
     ^                                                                                  |
     +---------------------------------- reset() ---------------------------------------+

* ``RUN``: the controller's current passes, clamped to ``+-i_max``.
* ``HOLD``: the last good current is held for ``hold_time`` seconds (the hand keeps its grasp
  while a transient fault may be looked at).
* ``OPEN``: the held current ramps linearly to zero over ``open_time`` seconds; the hand's own
  elasticity opens it slowly (a SoftHand is back-drivable and springs open without current).
* ``OPENED``: zero current until :meth:`SafetySupervisor.reset`.

A fault latches: once tripped, the supervisor stays out of ``RUN`` until reset, and its
``reason`` says why (first fault wins). All methods work on floats; no allocation.
"""

from __future__ import annotations

import math
from enum import Enum

import numpy as np
from numpy.typing import NDArray

from handsdvi.errors import DataError

__all__ = ["SAFETY_CODES", "ReferenceSupervisor", "SafetyState", "SafetySupervisor"]


class SafetyState(Enum):
    """States of :class:`SafetySupervisor`."""

    RUN = "run"
    HOLD = "hold"
    OPEN = "open"
    OPENED = "opened"


SAFETY_CODES = {"run": 0.0, "hold": 1.0, "open": 2.0, "opened": 3.0}
"""A state's number in records (``SafetyState.value`` -> code)."""


class SafetySupervisor:
    """Hold-then-open supervisor of one motor current.

    Parameters
    ----------
    dt : float
        Loop period (s).
    i_max : float
        Current limit (A).
    hold_time : float
        Time the last good current is held after a fault (s).
    open_time : float
        Time over which the current ramps to zero afterwards (s).
    """

    def __init__(
        self, dt: float, i_max: float, hold_time: float = 0.5, open_time: float = 2.0
    ) -> None:
        for name, v in (("dt", dt), ("i_max", i_max), ("open_time", open_time)):
            if not (math.isfinite(v) and v > 0):
                raise DataError(f"{name}: expected a positive finite value, got {v!r}")
        if not (math.isfinite(hold_time) and hold_time >= 0):
            raise DataError(f"hold_time: expected a non-negative finite value, got {hold_time!r}")
        self.dt, self.i_max = float(dt), float(i_max)
        self.hold_time, self.open_time = float(hold_time), float(open_time)
        self.reset()

    def reset(self) -> None:
        """Back to ``RUN``; clears the fault."""
        self.state = SafetyState.RUN
        self.reason = ""
        self.trips = 0
        self._t = 0.0
        self._last = 0.0
        self._ramp_from = 0.0

    def trip(self, reason: str) -> None:
        """Declare a fault (ignored if already tripped: the first reason is kept)."""
        if self.state is SafetyState.RUN:
            self.state = SafetyState.HOLD
            self.reason = reason
            self.trips += 1
            self._t = 0.0

    def filter(self, current: float) -> float:
        """Pass, hold or ramp the controller's current; the result is always finite."""
        if self.state is SafetyState.RUN:
            if not math.isfinite(current):
                self.trip("non-finite current command")
                return self.filter(0.0)
            c = min(max(current, -self.i_max), self.i_max)
            self._last = c
            return c
        self._t += self.dt
        if self.state is SafetyState.HOLD:
            if self._t >= self.hold_time:
                self.state = SafetyState.OPEN
                self._t = 0.0
                self._ramp_from = self._last
            return self._last
        if self.state is SafetyState.OPEN:
            frac = self._t / self.open_time
            if frac >= 1.0:
                self.state = SafetyState.OPENED
                return 0.0
            return self._ramp_from * (1.0 - frac)
        return 0.0


class ReferenceSupervisor:
    """Hold-then-open supervisor of a hand's synergy reference (k,), for position-servo hands.

    The same state machine as :class:`SafetySupervisor`, on the reference a servo hand follows
    rather than on a motor current: ``RUN`` passes the reference, clamped to [0, 1]; a
    non-finite one trips it; ``HOLD`` keeps the last good reference for ``hold_time``; ``OPEN``
    moves it linearly to ``open_at`` over ``open_time``; ``OPENED`` stays there until
    :meth:`reset`. The output is always finite. No allocation in :meth:`filter`.

    Parameters
    ----------
    k : int
        Number of coordinates.
    dt, hold_time, open_time : float
        As :class:`SafetySupervisor` (s).
    open_at : float
        The open hand's coordinate (0: open along every synergy).
    """

    def __init__(
        self,
        k: int,
        dt: float,
        hold_time: float = 0.5,
        open_time: float = 2.0,
        open_at: float = 0.0,
    ) -> None:
        if isinstance(k, bool) or int(k) != k or k < 1:
            raise DataError(f"k: expected an integer >= 1, got {k!r}")
        self._current = SafetySupervisor(dt, 1.0, hold_time, open_time)  # the timing
        self.open_at = float(open_at)
        self._last = np.full(int(k), self.open_at)
        self._from = self._last.copy()
        self.out = self._last.copy()

    @property
    def state(self) -> SafetyState:
        """The present state."""
        return self._current.state

    @property
    def reason(self) -> str:
        """Why it tripped (empty while running)."""
        return self._current.reason

    @property
    def trips(self) -> int:
        """How many times it tripped since the last reset."""
        return self._current.trips

    def reset(self, start: NDArray[np.float64] | None = None) -> None:
        """Back to ``RUN``; the last good reference becomes ``start`` (default: open)."""
        self._current.reset()
        if start is None or not np.all(np.isfinite(start)):
            self._last.fill(self.open_at)
        else:
            np.clip(start, 0.0, 1.0, out=self._last)

    def trip(self, reason: str) -> None:
        """Declare a fault (the first reason is kept)."""
        if self._current.state is SafetyState.RUN:
            self._from[:] = self._last
        self._current.trip(reason)

    def filter(self, ref: NDArray[np.float64]) -> NDArray[np.float64]:
        """The reference to send (a view of :attr:`out`)."""
        sup = self._current
        if sup.state is SafetyState.RUN:
            if math.isfinite(float(ref.sum())):  # NaN and inf survive a sum (hot path)
                np.maximum(ref, 0.0, out=self._last)
                np.minimum(self._last, 1.0, out=self._last)
                sup.filter(1.0)  # the timing supervisor's last good value: the whole way
                self.out[:] = self._last
                return self.out
            self.trip("non-finite synergy reference")
        share = sup.filter(1.0)  # 1 while holding, then ramping to 0: the way still to go
        np.subtract(self._from, self.open_at, out=self.out)
        self.out *= share
        self.out += self.open_at
        return self.out
