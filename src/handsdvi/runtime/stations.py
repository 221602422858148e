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

Limits (the supervisor's other rules): the slave slews its closure reference by at most
``max_rate`` per second (``RATE_LIMITED`` while it does; the master's port already limits its
command, this guards against a jump after a gap); the motor current is clamped to the motor's
``i_max`` by the motor loop (``SATURATED`` while it is); the master renders forces within its
actuators' torque limits (``SATURATED`` while a finger is scaled down); a master whose
exoskeleton reading is invalid (a sensor dropout, a non-finite or out-of-range encoder) sends
nothing, renders zero force (``SENSOR``), and the slave's watchdog takes over.
Fault flags: latched ones (``WATCHDOG`` on the slave, ``ESTOP``, ``SENSOR``) stay set; the
others describe the current period. Every message carries the sender's flags; each station
counts the periods every flag was set (``faults`` of :meth:`report`) and keeps the peer's.

Passivity under delay (issue 7, item 5): each station runs one end of the time-delay
passivity approach on the bilateral channel (:class:`~handsdvi.control.passivity.TdpaPort`,
Ryu, Artigas & Preusche 2010). Every message carries the sender's input energy ``e_in``. The
master is the impedance end: its port power is the operator's power into the channel,
``-F . X_dot`` over the rendered fingertip forces, and its series controller adds damping along
the motion when the channel would put out more than the slave's input energy allows
(:meth:`~handsdvi.sim.teleop.MasterSide._passive`). The slave is the admittance end: its port
power is ``-tau_int theta_ref_dot`` (the hand's interaction torque against the motor angle
reference's velocity, ``theta_ref = q_closed u_ref``), and its parallel controller shortens the
reference's step. ``passivity``: ``"tdpa"`` (default), ``"observe"`` (the same books, nothing
changed: the loop without the controller) or ``"off"`` (no books; ``e_in`` 0). A peer restart
resets the books (both ends start from zero energy). A master that runs no port sends
``e_in`` 0 and so leaves the slave no energy to put out: the hand would not close on anything;
the slave logs this once (after 1 s of a controller acting on no remote energy), and such a
master is run against a slave with ``passivity="off"``. The units differ on the two ends (N m
and rad at the motor, N and m at the fingertips): each end's energy is physical (J), and the
port's force and position scalings are part of the master (a constant power scaling outside
the channel).

A step reads its clock once (``now``) and decides with that time alone, so that a recorded
session (:mod:`handsdvi.runtime.record`: each period's ``now``, every datagram received and
sent, the hand's state, the events) replays exactly (:mod:`handsdvi.runtime.replay`).

A station is stepped by :class:`~handsdvi.runtime.loop.FixedRateLoop` (``station.step`` is
its ``step``); the clock is the loop's, so the same station runs in real time over Zenoh and
in simulated time over an :class:`~handsdvi.runtime.link.InProcessLink`.
"""

from __future__ import annotations

import logging
import math
from collections import Counter
from typing import Any

import numpy as np
from numpy.typing import NDArray

from handsdvi._checks import check_float
from handsdvi.control.passivity import TdpaPort
from handsdvi.devices.base import StationHand, Supervisor
from handsdvi.errors import DataError
from handsdvi.runtime.clocksync import OffsetEstimator
from handsdvi.runtime.link import ChannelStats, Link
from handsdvi.runtime.messages import (
    Fault,
    MessageError,
    MessageType,
    decode,
    encode,
    message_size,
)
from handsdvi.runtime.record import Channel, Recorder

__all__ = ["MasterStation", "SlaveStation"]

logger = logging.getLogger(__name__)

RESTART_GAP = 1000
"""A sequence number this far below the newest seen, or below this after a silence longer
than the watchdog, means the peer process started again."""

_FLAGS = tuple((str(f.name), int(f)) for f in Fault if f)
_OUT_OF_RANGE, _WATCHDOG, _ESTOP = int(Fault.OUT_OF_RANGE), int(Fault.WATCHDOG), int(Fault.ESTOP)
_SATURATED, _RATE_LIMITED, _SENSOR = (
    int(Fault.SATURATED),
    int(Fault.RATE_LIMITED),
    int(Fault.SENSOR),
)


def _names(flags: int) -> list[str]:
    return [name for name, bit in _FLAGS if flags & bit]


PASSIVITY_MODES = ("tdpa", "observe", "off")

FloatArray = NDArray[np.float64]


class _Station:
    """What both stations share: the link, the clock, the receive statistics, the events."""

    def __init__(
        self,
        link: Link,
        clock: Any,
        watchdog: float,
        out_kind: MessageType,
        recorder: Recorder | None = None,
        passivity: str = "tdpa",
        dt: float = 1e-3,
    ) -> None:
        if passivity not in PASSIVITY_MODES:
            raise DataError(
                f"passivity: expected one of {', '.join(PASSIVITY_MODES)}, got {passivity!r}"
            )
        self.passivity = passivity
        self.tdpa = TdpaPort(dt)
        self._act = passivity == "tdpa"
        self._books = passivity != "off"
        self.link, self.clock, self.watchdog = link, clock, float(watchdog)
        self.recorder = recorder
        self.k, self.now = 0, clock.now()
        self.clock_sync = OffsetEstimator()
        self.sync_every = 100  # periods between clock requests
        self._sync_seq = 0
        self._sync_buf = bytearray(message_size(MessageType.SYNC))
        self.stats = ChannelStats()
        self.rejected: Counter[str] = Counter()
        self.events: list[dict[str, Any]] = []
        self.faults = 0  # Fault bits, as an int (IntFlag arithmetic costs microseconds)
        self.peer_faults = 0
        self.fault_periods: Counter[str] = Counter()
        self.seq = 0
        self.last_rx: float | None = None
        self._last_seq = -1
        self._buf = bytearray(message_size(out_kind))
        self._out_kind = out_kind
        self._role = "slave" if out_kind is MessageType.STATE else "master"
        self._peer = "master" if self._role == "slave" else "slave"
        self._sigma = np.zeros(1)

    def _begin(self, k: int) -> None:
        """Start period ``k``: read the clock once, record the tick, ask for the peer's time."""
        self.k, self.now = k, self.clock.now()
        if self.recorder is not None:
            self.recorder.add(Channel.TICK, k, self.now)
        if k % self.sync_every == 0:
            self._emit(MessageType.SYNC, self._sync_seq, phase=0)
            self._sync_seq += 1

    def _sync(self, m: Any, arrived: float) -> None:
        """Answer a clock request; take a reply into the offset estimate."""
        if m.phase == 0:
            self._emit(MessageType.SYNC, m.seq, phase=1, t_origin=m.send_time, t_receive=arrived)
        elif self.clock_sync.update(m.t_origin, m.t_receive, m.send_time, arrived):
            est = self.clock_sync
            # an offset within its error bound is indistinguishable from none (one machine)
            self.stats.offset = est.offset if abs(est.offset) > est.error_bound else 0.0

    def _restarted(self, seq: int, now: float) -> bool:
        """The peer's numbering began again (a new process): far back, or low after silence."""
        if seq >= self._last_seq:
            return False
        silent = self.last_rx is not None and now - self.last_rx > self.watchdog
        return self._last_seq - seq > RESTART_GAP or (silent and seq < RESTART_GAP)

    def _receive(self, kind: MessageType) -> Any:
        """Decode what arrived; return the newest valid message of ``kind`` (or None)."""
        now = self.now
        newest = None
        rec = self.recorder
        for data, arrived in self.link.receive_timed():
            if rec is not None:
                rec.add(Channel.RX, self.k, arrived, data)
            try:
                m = decode(data)
            except MessageError as e:
                self._reject(str(e).split(";")[0][:60])
                continue
            if m.type is MessageType.ESTOP:
                self._estop(m.reason)
                continue
            if m.type is MessageType.SYNC:
                self._sync(m, arrived)
                continue
            if m.type is not kind:
                continue
            if self._restarted(m.seq, now):
                self._event(f"{self._peer} restarted (sequence {m.seq} after {self._last_seq})")
                self._last_seq = -1
                self.stats.restart()
                self.tdpa.reset()  # a new peer starts its energies from zero: so do we
            self.stats.update(m.seq, m.send_time, arrived)
            if self._books:
                self.tdpa.receive(m.e_in)  # the newest (largest) counts, whatever the order
            if m.seq <= self._last_seq:  # older than what we act on, or a duplicate
                continue
            self._last_seq = m.seq
            self.last_rx = now
            self.peer_faults = int(m.faults)
            newest = m
        return newest

    def _reject(self, reason: str) -> None:
        """Count a refused datagram; log the first of each reason (a storm logs once)."""
        if reason not in self.rejected:
            logger.warning("%s station: message rejected: %s", self._role, reason)
        self.rejected[reason] += 1

    def _estop(self, reason: int) -> None:
        """Emergency stop (the slave overrides it)."""

    def _event(self, reason: str) -> None:
        now = self.now
        since = now - self.last_rx if self.last_rx is not None else float("nan")
        event = {"t": now, "reason": reason, "reaction_ms": 1e3 * since}
        self.events.append(event)
        if self.recorder is not None:
            self.recorder.event(self.k, now, event)

    def _tally(self) -> None:
        """Count the period for every fault flag set."""
        if self.faults:
            for name, bit in _FLAGS:
                if self.faults & bit:
                    self.fault_periods[name] += 1

    def _send(self, **payload: Any) -> None:
        """Send this station's message of the period (COMMAND or STATE)."""
        self._emit(self._out_kind, self.seq, e_in=self.tdpa.e_in, **payload)
        self.seq += 1

    def _emit(self, kind: MessageType, seq: int, **payload: Any) -> None:
        t = self.clock.now()  # the send time on the wire (latency), not a decision
        buf = self._buf if kind is self._out_kind else self._sync_buf
        n = encode(buf, kind, seq, t, self.faults, **payload)
        data = bytes(buf[:n])
        self.link.send(data)
        if self.recorder is not None:
            self.recorder.add(Channel.TX, self.k, t, data)

    def report(self) -> dict[str, Any]:
        """Channel statistics, rejected datagrams by reason, safe-state events, faults.

        ``faults``: ``current`` (this station's flags at the end), ``peer`` (the last flags the
        peer sent), ``periods`` (flag name -> periods it was set). ``passivity``: the mode and
        this end's books (J): ``e_in``, ``e_out``, ``e_in_remote``, ``observed`` (``W``),
        ``dissipated``, ``acting_periods``.
        """
        t = self.tdpa
        return {
            "passivity": {
                "mode": self.passivity,
                "e_in": t.e_in,
                "e_out": t.e_out,
                "e_in_remote": t.e_in_remote,
                "observed": t.observed,
                "dissipated": t.dissipated,
                "acting_periods": t.n_acting,
            },
            "channel": self.stats.as_json(),
            "rejected": dict(self.rejected),
            "safe_state_events": list(self.events),
            "clock": self.clock_sync.as_json(),
            "faults": {
                "current": _names(self.faults),
                "peer": _names(self.peer_faults),
                "periods": dict(self.fault_periods),
            },
        }


class SlaveStation(_Station):
    """The SoftHand's station (module docstring).

    Parameters
    ----------
    link : Link
    clock : Clock
        The loop's clock.
    hand : StationHand, optional
        The hand (:class:`~handsdvi.devices.base.StationHand`; default: the simulated SoftHand
        with its motor loop, no object).
    watchdog : float
        Silence (s) after which the hand's supervisor trips.
    recorder : Recorder, optional
        Records the session (module docstring).
    max_rate : float
        Largest closure rate the slave applies (1/s).
    dt : float
        The period (s).
    auto_rearm : float, optional
        Re-arm by itself once the hand has opened after a trip and valid commands have come
        for this long (s); ``None`` (default): only :meth:`rearm` does. Never after an
        emergency stop.
    passivity : {"tdpa", "observe", "off"}
        The channel's passivity port (module docstring).
    """

    def __init__(
        self,
        link: Link,
        clock: Any,
        hand: StationHand | None = None,
        watchdog: float = 0.05,
        recorder: Recorder | None = None,
        max_rate: float = 4.0,
        dt: float = 1e-3,
        auto_rearm: float | None = None,
        passivity: str = "tdpa",
    ) -> None:
        dt = check_float("dt", dt, positive=True)
        super().__init__(link, clock, watchdog, MessageType.STATE, recorder, passivity, dt)
        self.dt = dt
        self.max_step = check_float("max_rate", max_rate, positive=True) * dt
        self.auto_rearm = None if auto_rearm is None else check_float("auto_rearm", auto_rearm)
        self.target: float | None = None  # the newest valid closure command
        self._steady_since: float | None = None  # valid commands again after a trip, since
        self._tau_int = 0.0
        self._starved = 0  # periods the TDPA port acted with no remote energy at all
        self._z = np.zeros(1)  # the synergy force field: the SoftHand sends tau_int instead
        self._last_valid: float | None = None
        if hand is None:
            from handsdvi.sim.softhand_scenarios import identified_model, make_rig

            hand = make_rig(None, identified_model())
        self.hand: StationHand = hand
        self.started = False
        self._tripped = False

    @property
    def supervisor(self) -> Supervisor:
        """The hand's safety supervisor."""
        return self.hand.supervisor

    def rearm(self) -> bool:
        """Leave the safe state (an operator's decision): False while the master is silent.

        The motor loop restarts from the hand's present closure (the rate limit then takes
        it to the master's command); the latched flags clear.
        """
        alive = self.last_rx is not None and self.now - self.last_rx <= self.watchdog
        if not (self._tripped and alive):
            return False
        self.hand.rearm()
        self._tripped = False
        self._steady_since = None
        self.faults &= ~(_WATCHDOG | _SENSOR)
        self._event("re-armed")
        return True

    def _estop(self, reason: int) -> None:
        if not self._tripped:
            self.supervisor.trip(f"emergency stop (reason {reason})")
            self._tripped = True
            self.faults |= _ESTOP
            self._event(f"emergency stop (reason {reason})")

    def step(self, k: int, t: float) -> None:
        """One 1 kHz period (a :class:`~handsdvi.runtime.loop.FixedRateLoop` step)."""
        self._begin(k)
        m = self._receive(MessageType.COMMAND)
        self.faults &= ~(_OUT_OF_RANGE | _RATE_LIMITED | _SATURATED)
        hand = self.hand
        if m is not None:
            u = float(m.sigma[0]) if m.sigma.size else float("nan")
            if m.sigma.size == 1 and 0.0 <= u <= 1.0:
                self.target = u
                if self._tripped:
                    self._maybe_rearm()
                if not self.started:  # the first command: from the hand's own closure
                    hand.command(hand.closure())
                self.started = True
            else:
                self.faults |= _OUT_OF_RANGE
                self._reject(f"closure command outside [0, 1] (k = {m.sigma.size})")
        if self.target is not None and not self._tripped:
            ref = hand.closure_ref
            step = min(max(self.target - ref, -self.max_step), self.max_step)
            if step != self.target - ref:
                self.faults |= _RATE_LIMITED
            if self._books:  # the parallel controller on the reference's velocity
                scale = hand.q_closed / self.dt
                v = self.tdpa.admittance(-self._tau_int, step * scale, 0.0, self._act)
                step = v / scale
                if self.tdpa.acting and self.tdpa.e_in_remote == 0.0:
                    self._starved += 1
                    if self._starved == round(1.0 / self.dt):
                        logger.warning(
                            "slave station: the master sends no passivity energy (e_in 0) and "
                            "the TDPA port has held the hand back for 1 s; give the master a "
                            "port, or run this slave with passivity off (--passivity off)"
                        )
            hand.command(ref + step)
        elif self._books:
            self.tdpa.admittance(-self._tau_int, 0.0, 0.0, False)  # no motion: no power
        now = self.now
        silent = self.started and self.last_rx is not None and now - self.last_rx > self.watchdog
        if silent and not self._tripped:
            reason = f"watchdog: no master message for {1e3 * self.watchdog:.0f} ms"
            self.supervisor.trip(reason)
            self._tripped = True
            self.faults |= _WATCHDOG
            self._event(reason)
        hand.step()
        sup = hand.supervisor
        if sup.state.value != "run" and not self._tripped:  # the motor loop tripped itself
            self._tripped = True
            self.faults |= _SENSOR if "measurement" in sup.reason else _OUT_OF_RANGE
            self._event(f"hand supervisor: {sup.reason}")
        if hand.saturated():
            self.faults |= _SATURATED
        self._tally()
        closure = hand.closure()
        tau_int = hand.tau_int()
        if math.isfinite(closure) and math.isfinite(tau_int):  # else: the last good ones
            self._sigma[0] = closure
            self._tau_int = tau_int
        else:
            self.faults |= _SENSOR
        tau_int = self._tau_int
        self._send(sigma=self._sigma, z=self._z, tau_int=tau_int)
        if self.recorder is not None:
            self.recorder.hand(k, now, *self.hand_state())

    def _maybe_rearm(self) -> None:
        """Auto re-arm (``auto_rearm``): hand opened, no e-stop, commands steady long enough."""
        if self.auto_rearm is None or self.faults & _ESTOP:
            return
        now, opened = self.now, self.supervisor.state.value == "opened"
        gap = self._last_valid is None or now - self._last_valid > self.watchdog
        if not opened or self._steady_since is None or gap:
            self._steady_since = now if opened else None
        elif now - self._steady_since >= self.auto_rearm:
            self.rearm()
        self._last_valid = now

    def hand_state(self) -> tuple[float, ...]:
        """The hand's state (:data:`~handsdvi.runtime.record.HAND_FIELDS`) after the step."""
        return self.hand.state()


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
    recorder : Recorder, optional
        Records the session's ticks, datagrams and events.
    passivity : {"tdpa", "observe", "off"}
        The channel's passivity port (module docstring).
    """

    def __init__(
        self,
        link: Link,
        clock: Any,
        side: Any,
        intent: Any,
        watchdog: float = 0.05,
        recorder: Recorder | None = None,
        passivity: str = "tdpa",
    ) -> None:
        super().__init__(
            link, clock, watchdog, MessageType.COMMAND, recorder, passivity, float(side.dt)
        )
        self.side, self.intent = side, intent
        side.passivity = self.tdpa if self._books else None
        side.passivity_act = self._act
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
        self._begin(k)
        if self._t0 is None:
            self._t0 = t
        m = self._receive(MessageType.STATE)
        now = self.now
        if m is not None:
            self.u_s = float(m.sigma[0]) if m.sigma.size else self.u_s
            self.tau_int = m.tau_int
            if self._silent:
                self._silent = False
                self.faults &= ~_WATCHDOG
        elif self.last_rx is not None and now - self.last_rx > self.watchdog and not self._silent:
            self._silent = True
            self.faults |= _WATCHDOG
            self._event(f"watchdog: no slave message for {1e3 * self.watchdog:.0f} ms")
        q_int = self.intent(t - self._t0)
        side = self.side
        side.step(q_int, None, self._command, self._state, render=not self._silent)
        self.faults &= ~_SATURATED
        if side.saturated:
            self.faults |= _SATURATED
        if side.fault is not None and not self.faults & _SENSOR:
            self.faults |= _SENSOR  # no command goes out: the slave's watchdog trips
            self._event(f"master sensor: {side.fault}")
        self._tally()
        if self.recorder is not None:
            u_cmd = side.port.u_cmd
            self.recorder.master(k, now, u_cmd, self.u_s, self.tau_int, *side.F_des, *side.X)
