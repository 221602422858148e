"""The fixed-rate loop of a station (issue 7, item 1).

:class:`FixedRateLoop` calls ``step(k, t)`` once per period ``T = 1 / rate`` on an absolute
schedule (period ``k`` is due at ``t0 + k T``: a late step does not shift the ones after it).
Between steps it *sleeps, then spins*: it sleeps until ``spin`` before the next deadline (the OS
wakes a thread late by tens of microseconds to milliseconds), then polls the clock until the
deadline. The clock is injectable (:class:`Clock`): :class:`MonotonicClock` for real time,
:class:`SimulatedClock` for tests and accelerated simulation (its sleep advances time, and a
step can advance it to model its own duration).

Measured per period (:class:`LoopStats`): the achieved period ``dt`` (from one step's start to
the next), the *slack* (how much of the period was left when the step returned; negative: an
overrun), overruns (a step that ended after its next deadline), late starts (a step started more
than ``late_tolerance`` after its due time: a deadline miss), a histogram of the start
lateness in fractions of ``T`` (bins ``[0, 0.1)``, ``[0.1, 0.5)``, ``[0.5, 1)``, ``[1, inf)``),
skipped periods (a loop that fell more than ``max_behind`` periods behind drops the periods
gone by instead of bursting through them: a controller wants its periods evenly spaced),
and the process CPU time over the run. The per-period figures (``dt``, slack) are kept in
constant memory (:class:`~handsdvi.runtime.spread.Spread`: count, exact minimum, maximum and
mean, percentiles from a histogram): a station runs for hours.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from handsdvi._checks import check_float
from handsdvi.errors import DataError
from handsdvi.runtime.spread import Spread

__all__ = ["Clock", "FixedRateLoop", "LoopStats", "MonotonicClock", "SimulatedClock", "Spread"]

FloatArray = NDArray[np.float64]

LATENESS_BINS: tuple[float, ...] = (0.0, 0.1, 0.5, 1.0, float("inf"))
"""Edges of the start-lateness histogram, in periods."""


class Clock(Protocol):
    """What the loop needs of a clock (seconds, monotonic)."""

    def now(self) -> float:
        """The current time (s)."""
        ...

    def sleep(self, dt: float) -> None:
        """Wait ``dt`` seconds (or return early; the loop then spins)."""
        ...


class MonotonicClock:
    """Real time: ``time.perf_counter`` and ``time.sleep``; the loop busy-waits its ``spin``."""

    busy_wait = True

    def now(self) -> float:
        """``time.perf_counter()``."""
        return time.perf_counter()

    def sleep(self, dt: float) -> None:
        """``time.sleep(dt)`` (nothing for ``dt <= 0``)."""
        if dt > 0.0:
            time.sleep(dt)


class SimulatedClock:
    """Simulated time: sleeping advances it; :meth:`advance` models work that takes time."""

    def __init__(self, t0: float = 0.0) -> None:
        self.t = float(t0)

    def now(self) -> float:
        """The simulated time (s)."""
        return self.t

    def sleep(self, dt: float) -> None:
        """Advance by ``dt`` (if positive)."""
        if dt > 0.0:
            self.t += dt

    def advance(self, dt: float) -> None:
        """Let ``dt`` seconds pass (a step's own duration)."""
        self.t += max(0.0, float(dt))


@dataclass
class LoopStats:
    """What one run of the loop measured (module docstring)."""

    rate_hz: float
    steps: int = 0
    duration: float = 0.0
    dt: Spread = field(default_factory=lambda: Spread(0.0, 1.0))
    slack: Spread = field(default_factory=lambda: Spread(-1.0, 1.0))
    overruns: int = 0
    late_starts: int = 0
    skipped: int = 0
    lateness_hist: tuple[int, ...] = (0, 0, 0, 0)
    cpu_s: float = 0.0

    @property
    def deadline_miss_ratio(self) -> float:
        """Late starts and skipped periods over all periods."""
        n = self.steps + self.skipped
        return (self.late_starts + self.skipped) / n if n else 0.0

    @property
    def achieved_rate_hz(self) -> float:
        """Steps per second of run time."""
        return self.steps / self.duration if self.duration > 0 else 0.0

    def as_json(self) -> dict[str, Any]:
        """The stats as JSON.

        Keys ``steps, rate_hz, achieved_rate_hz, deadline_miss_ratio, overruns, dt_ms,
        slack_ms, lateness_hist, cpu_ratio``.
        """

        def pct(x: Spread) -> dict[str, float]:
            if not x.n:
                return {"p50": 0.0, "p99": 0.0, "max": 0.0, "min": 0.0}
            return {
                "p50": 1e3 * x.percentile(50.0),
                "p99": 1e3 * x.percentile(99.0),
                "max": 1e3 * x.max,
                "min": 1e3 * x.min,
            }

        return {
            "steps": self.steps,
            "rate_hz": self.rate_hz,
            "achieved_rate_hz": self.achieved_rate_hz,
            "deadline_miss_ratio": self.deadline_miss_ratio,
            "overruns": self.overruns,
            "skipped": self.skipped,
            "dt_ms": pct(self.dt),
            "slack_ms": pct(self.slack),
            "lateness_hist": list(self.lateness_hist),
            "cpu_ratio": self.cpu_s / self.duration if self.duration > 0 else 0.0,
        }


class FixedRateLoop:
    """Call ``step(k, t)`` at a fixed rate (module docstring).

    Parameters
    ----------
    rate_hz : float
        Target rate (default 1 kHz).
    clock : Clock, optional
        Default :class:`MonotonicClock`.
    spin : float
        How long before a deadline the loop stops sleeping and polls (s).
    late_tolerance : float
        A start later than this fraction of the period after its due time is a deadline miss.
    max_behind : int
        A loop more than this many periods behind its schedule drops the periods already gone
        (each a deadline miss, counted in ``skipped``) instead of running them in a burst.

    Raises
    ------
    DataError
        A rate or spin that is not a finite positive number (spin: non-negative, below T).
    """

    def __init__(
        self,
        rate_hz: float = 1000.0,
        clock: Clock | None = None,
        spin: float = 2e-4,
        late_tolerance: float = 0.5,
        max_behind: int = 3,
    ) -> None:
        self.rate_hz = check_float("rate_hz", rate_hz, positive=True)
        self.period = 1.0 / self.rate_hz
        self.clock: Clock = MonotonicClock() if clock is None else clock
        self.spin = check_float("spin", spin, nonnegative=True)
        if self.spin >= self.period:
            raise DataError(
                f"spin: expected less than the period {self.period:.3g} s, got {self.spin}"
            )
        self.late_tolerance = check_float("late_tolerance", late_tolerance, positive=True)
        if not (isinstance(max_behind, int) and max_behind >= 1):
            raise DataError(f"max_behind: expected an integer >= 1, got {max_behind!r}")
        self.max_behind = max_behind

    def run(
        self,
        step: Callable[[int, float], bool | None],
        n_steps: int | None = None,
        duration: float | None = None,
    ) -> LoopStats:
        """Run until ``n_steps`` steps, ``duration`` seconds, or ``step`` returns True.

        ``step(k, t)`` gets the period index and its due time (s, on the loop's clock).

        Raises
        ------
        DataError
            Neither or a non-positive ``n_steps`` / ``duration``.
        """
        if n_steps is None and duration is None:
            raise DataError("run: give n_steps or duration (or both)")
        if n_steps is not None and n_steps < 1:
            raise DataError(f"n_steps: expected a positive count, got {n_steps}")
        if duration is not None:
            check_float("duration", duration, positive=True)
        limits = [n_steps] if n_steps is not None else []
        if duration is not None:
            limits.append(int(np.ceil(duration * self.rate_hz)))
        limit = min(limits)
        T, clock = self.period, self.clock
        busy = bool(getattr(clock, "busy_wait", False))
        dts = Spread(0.0, 10.0 * T)  # 5 us bins at 1 kHz
        slack = Spread(-10.0 * T, T)
        last_start: float | None = None
        hist = [0, 0, 0, 0]
        overruns = late = skipped = 0
        cpu0 = time.process_time()
        t0 = clock.now()
        k = i = 0  # the period due next, the steps run
        while k < limit:
            due = t0 + k * T
            start = clock.now()
            if last_start is not None:
                dts.add(start - last_start)
            last_start = start
            lateness = (start - due) / T
            hist[min(3, int(np.searchsorted(LATENESS_BINS, lateness, side="right")) - 1)] += 1
            if lateness > self.late_tolerance:
                late += 1
            done = step(k, due)
            end = clock.now()
            nxt = due + T
            slack.add(nxt - end)
            if end > nxt:
                overruns += 1
            k += 1
            i += 1
            if done:
                break
            behind = (end - nxt) / T
            if behind > self.max_behind:  # drop the periods already gone rather than burst
                jump = min(int(behind), limit - k)
                k += jump
                skipped += jump
                nxt = t0 + k * T
            # sleep, then spin to the next deadline (a late loop does not wait at all)
            rest = nxt - clock.now()
            if rest > self.spin:
                clock.sleep(rest - self.spin)
            while (now := clock.now()) < nxt:
                if not busy:
                    clock.sleep(nxt - now)
        t_end = clock.now()
        return LoopStats(
            rate_hz=self.rate_hz,
            steps=i,
            duration=t_end - t0,
            dt=dts,
            slack=slack,
            overruns=overruns,
            late_starts=late,
            skipped=skipped,
            lateness_hist=(hist[0], hist[1], hist[2], hist[3]),
            cpu_s=time.process_time() - cpu0,
        )
