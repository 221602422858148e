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

from handsdvi.errors import DataError

__all__ = ["SAFETY_CODES", "SafetyState", "SafetySupervisor"]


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
