"""Master and slave stations: the two ends of the bilateral step, over any link (issue 7).

The bilateral step of :mod:`handsdvi.sim.teleop` split where a network would split it:

* :class:`SlaveStation` (the robot's machine): the SoftHand behind its 1 kHz motor loop. Every
  period it takes the newest valid ``COMMAND`` (older, duplicated and undecodable datagrams are
  counted and dropped; a closure outside [0, 1] is refused), steps the hand, and sends a
  ``STATE`` (normalised closure ``u_s``, interaction torque ``tau_int``, its fault flags).
* :class:`MasterStation` (the operator's machine): the operator, the worn exoskeleton and the
  synergy port (:class:`~handsdvi.sim.teleop.MasterSide`). Every period it sends a ``COMMAND``
  (the position channel's closure) and renders the force of the newest ``STATE``.

Watchdogs (the safety rules of issue 7): a slave with no valid command for ``watchdog``
(50 ms) trips its motor loop's supervisor (the hand holds, then opens slowly); a master with no
state for ``watchdog`` renders zero force until states come again. Every trip is an event
``{t, reason, reaction_ms}``: ``reaction_ms`` is the time from the last message to the trip.
An ``ESTOP`` message latches the slave's supervisor at once.

A station is stepped by :class:`~handsdvi.runtime.loop.FixedRateLoop` (``station.step`` is
its ``step``); the clock is the loop's, so the same station runs in real time over Zenoh and
in simulated time over an :class:`~handsdvi.runtime.link.InProcessLink`.
"""

from __future__ import annotations

from collections import Counter
from typing import Any

import numpy as np
from numpy.typing import NDArray

from handsdvi.runtime.link import ChannelStats, Link
from handsdvi.runtime.messages import (
    Fault,
    MessageError,
    MessageType,
    decode,
    encode,
    message_size,
)

__all__ = ["MasterStation", "SlaveStation"]

FloatArray = NDArray[np.float64]


class _Station:
    """What both stations share: the link, the clock, the receive statistics, the events."""

    def __init__(self, link: Link, clock: Any, watchdog: float, out_kind: MessageType) -> None:
        self.link, self.clock, self.watchdog = link, clock, float(watchdog)
        self.stats = ChannelStats()
        self.rejected: Counter[str] = Counter()
        self.events: list[dict[str, Any]] = []
        self.faults = Fault.NONE
        self.seq = 0
        self.last_rx: float | None = None
        self._last_seq = -1
        self._buf = bytearray(message_size(out_kind))
        self._out_kind = out_kind
        self._sigma = np.zeros(1)

    def _receive(self, kind: MessageType) -> Any:
        """Decode what arrived; return the newest valid message of ``kind`` (or None)."""
        now = self.clock.now()
        newest = None
        for data, arrived in self.link.receive_timed():
            try:
                m = decode(data)
            except MessageError as e:
                self.rejected[str(e).split(";")[0][:60]] += 1
                continue
            if m.type is MessageType.ESTOP:
                self._estop(m.reason)
                continue
            if m.type is not kind:
                continue
            self.stats.update(m.seq, m.send_time, arrived)
            if m.seq <= self._last_seq:  # older than what we act on, or a duplicate
                continue
            self._last_seq = m.seq
            self.last_rx = now
            newest = m
        return newest

    def _estop(self, reason: int) -> None:
        """Emergency stop (the slave overrides it)."""

    def _event(self, reason: str) -> None:
        now = self.clock.now()
        since = now - self.last_rx if self.last_rx is not None else float("nan")
        self.events.append({"t": now, "reason": reason, "reaction_ms": 1e3 * since})

    def _send(self, **payload: Any) -> None:
        n = encode(
            self._buf, self._out_kind, self.seq, self.clock.now(), int(self.faults), **payload
        )
        self.link.send(bytes(self._buf[:n]))
        self.seq += 1

    def report(self) -> dict[str, Any]:
        """Channel statistics, rejected datagrams by reason, safe-state events."""
        return {
            "channel": self.stats.as_json(),
            "rejected": dict(self.rejected),
            "safe_state_events": list(self.events),
        }


class SlaveStation(_Station):
    """The SoftHand's station (module docstring).

    Parameters
    ----------
    link : Link
    clock : Clock
        The loop's clock.
    rig : SoftHandRig, optional
        The simulated SoftHand (default: a fresh one, no object).
    watchdog : float
        Silence (s) after which the hand's supervisor trips.
    """

    def __init__(self, link: Link, clock: Any, rig: Any = None, watchdog: float = 0.05) -> None:
        super().__init__(link, clock, watchdog, MessageType.STATE)
        if rig is None:
            from handsdvi.sim.softhand_scenarios import identified_model, make_rig

            rig = make_rig(None, identified_model())
        self.rig = rig
        self.started = False
        self._tripped = False

    @property
    def supervisor(self) -> Any:
        """The motor loop's safety supervisor."""
        return self.rig.loop.supervisor

    def _estop(self, reason: int) -> None:
        if not self._tripped:
            self.supervisor.trip(f"emergency stop (reason {reason})")
            self._tripped = True
            self.faults |= Fault.ESTOP
            self._event(f"emergency stop (reason {reason})")

    def step(self, k: int, t: float) -> None:
        """One 1 kHz period (a :class:`~handsdvi.runtime.loop.FixedRateLoop` step)."""
        m = self._receive(MessageType.COMMAND)
        if m is not None and not self._tripped:
            u = float(m.sigma[0]) if m.sigma.size else float("nan")
            if m.sigma.size == 1 and 0.0 <= u <= 1.0:
                self.rig.slave.command(u)
                self.started = True
            else:
                self.faults |= Fault.OUT_OF_RANGE
                self.rejected[f"closure command outside [0, 1] (k = {m.sigma.size})"] += 1
        now = self.clock.now()
        silent = self.started and self.last_rx is not None and now - self.last_rx > self.watchdog
        if silent and not self._tripped:
            reason = f"watchdog: no master message for {1e3 * self.watchdog:.0f} ms"
            self.supervisor.trip(reason)
            self._tripped = True
            self.faults |= Fault.WATCHDOG
            self._event(reason)
        self.rig.slave.step()
        slave = self.rig.slave
        self._sigma[0] = slave.measurement.q / slave.q_closed
        self._send(sigma=self._sigma, z=np.zeros(1), tau_int=float(self.rig.loop.tau_int))


class MasterStation(_Station):
    """The operator's station (module docstring).

    Parameters
    ----------
    link : Link
    clock : Clock
    side : MasterSide
        Operator, worn master and port (:class:`~handsdvi.sim.teleop.MasterSide`), settled.
    intent : callable
        ``intent(t) -> q`` (20,), the operator's intended posture at time ``t`` (s).
    watchdog : float
        Silence (s) after which the master renders zero force.
    """

    def __init__(
        self, link: Link, clock: Any, side: Any, intent: Any, watchdog: float = 0.05
    ) -> None:
        super().__init__(link, clock, watchdog, MessageType.COMMAND)
        self.side, self.intent = side, intent
        self.tau_int, self.u_s = 0.0, 0.0
        self._silent = False
        self._t0: float | None = None

    def _command(self, u: float) -> None:
        self._sigma[0] = u
        self._send(sigma=self._sigma)

    def _state(self) -> tuple[float, float]:
        return self.tau_int, self.u_s

    def step(self, k: int, t: float) -> None:
        """One haptic period (a :class:`~handsdvi.runtime.loop.FixedRateLoop` step)."""
        if self._t0 is None:
            self._t0 = t
        m = self._receive(MessageType.STATE)
        now = self.clock.now()
        if m is not None:
            self.u_s = float(m.sigma[0]) if m.sigma.size else self.u_s
            self.tau_int = m.tau_int
            if self._silent:
                self._silent = False
                self.faults &= ~Fault.WATCHDOG
        elif self.last_rx is not None and now - self.last_rx > self.watchdog and not self._silent:
            self._silent = True
            self.faults |= Fault.WATCHDOG
            self._event(f"watchdog: no slave message for {1e3 * self.watchdog:.0f} ms")
        q_int = self.intent(t - self._t0)
        self.side.step(q_int, None, self._command, self._state, render=not self._silent)
