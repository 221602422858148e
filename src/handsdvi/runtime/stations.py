"""Master and slave stations: the two ends of the bilateral step, over any link (issue 7).

The bilateral step of :mod:`handsdvi.teleop.bilateral` split where a network would split it:

* :class:`SlaveStation` (the robot's machine): the SoftHand behind its 1 kHz motor loop. Every
  period it takes the newest valid ``COMMAND`` (older, duplicated and undecodable datagrams are
  counted and dropped; a closure outside [0, 1] is refused), steps the hand, and sends a
  ``STATE`` (normalised closure ``u_s``, interaction torque ``tau_int``, its fault flags).
* :class:`MasterStation` (the operator's machine): the operator, the worn exoskeleton and the
  synergy port (:class:`~handsdvi.teleop.bilateral.MasterSide`). Every period it sends a ``COMMAND``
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
(:meth:`~handsdvi.teleop.bilateral.MasterSide._passive`). The slave is the admittance end: its port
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

Refusals (issue 17): a station validates a message completely before it touches any state.
A ``COMMAND`` or ``STATE`` is refused, and changes nothing (sequence number, watchdog timing,
passivity books, channel statistics), when a field is outside the station's range (the
slave's one closure in [0, 1], the master's one synergy), when its ``e_in`` grew by more than
the peer's port can have put in since the last accepted message (:data:`PEER_POWER_MAX` times
the periods its sequence number advanced: ``E(m) - E(j) <= P_max dT (m - j)``, since
``E_in(n) = E_in(n-1) + dT max(P(n), 0)`` and ``P(n) <= P_max``), or when its sequence number
lies beyond the window ``(last, last + seq_window]`` of the last accepted one while the peer
is alive (a jump after a silence longer than the watchdog re-synchronises: the watchdog has
tripped by then).

Sessions (issue 17, items 2-4; :mod:`handsdvi.runtime.pairing`): every message carries its
sender's session id (random at the station's start) and the tag of the peer session it
answers. A station pairs with the first peer session it hears and refuses every other while
the paired one has been heard within :data:`PAIR_RELEASE_WATCHDOGS` watchdog periods
(``another peer's session``): a second master with valid keys gets no say, a stranger one
sequence number ahead is a stranger. A session silent that long is released; the next one to
speak is paired (a restart: an event, the books and the clock estimate start again, a tripped
hand stays tripped until re-armed) and the old one is retired: its messages are stale for the
station's life. The slave obeys a command only if it answers the slave's present session
(``stale session`` otherwise: commands recorded in an earlier session replay to nothing); one
that answers none (a master that has not heard a state yet) waits, and after
:data:`UNACKED_LOG` of them the slave says why. The master renders a state only if it answers
the master's session, or none yet: a slave that answers another master is heard, not
rendered. Once the peer's clock is estimated (the ``SYNC`` exchanges), a message older than
:data:`MAX_AGE` plus the estimate's error bound is refused (``too old``). ``SYNC`` requests
are answered to anyone (the reply says only the time); replies, and ``REARM`` requests (a
sequence number above the last acted on), count only from the paired session. The session id
is not secret from someone who reads the wire: against such a reader, who could forge the
paired session, the channel's protection is TLS (``--keys``), which hides and authenticates it.
A station that stops on purpose says so (:meth:`_Station.goodbye`: a ``BYE`` of its session);
its peer records that it left (``peer_left``) rather than that it was lost (``peer_lost``).
Refusals are counted by class (:data:`~handsdvi.runtime.
messages.REJECT_CLASSES`), each class logged at its first occurrence (with the first
example, truncated) and at every tenfold count, and reported as ``rejected`` (class ->
count) and ``rejected_first`` (class -> first example): bounded whatever arrives.

An ``ESTOP`` latches from any state, a watchdog's safe state included; auto re-arm never
clears it, only :meth:`SlaveStation.rearm` (an operator's decision) does: called on the
slave's machine, or asked for by a ``REARM`` message from the master (``rearm=True``, the
master's ``--rearm``: it repeats the request every 100 periods while the slave's states carry
a latched flag, and stops once they clear). The slave records the request as an event and
re-arms only while valid commands come (a request without them is counted in
``rearm_refused`` and logged once).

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
from handsdvi.devices.base import Slave, Supervisor
from handsdvi.errors import DataError
from handsdvi.runtime.clocksync import OffsetEstimator
from handsdvi.runtime.link import ChannelStats, Link
from handsdvi.runtime.messages import (
    IMPLAUSIBLE_ENERGY,
    MAX_SYNERGIES,
    OTHER_SESSION,
    OUT_OF_RANGE,
    OUT_OF_SEQUENCE,
    STALE_SESSION,
    TOO_OLD,
    Fault,
    MessageError,
    MessageType,
    decode,
    encode,
    message_size,
    session_tag,
)
from handsdvi.runtime.pairing import NEW, SAME, Pairing
from handsdvi.runtime.record import Channel, Recorder

__all__ = ["MasterStation", "SlaveStation"]

logger = logging.getLogger(__name__)

PAIR_RELEASE_WATCHDOGS = 3
"""A paired peer session silent for this many watchdog periods (150 ms at 50 ms) is released:
another session may pair (:mod:`handsdvi.runtime.pairing`). Longer than the watchdog, so that
a hiccup trips the hand before anyone else could speak to it, and short beside a restart."""

MAX_AGE = 1.0
"""The age bound (s): a message whose send time, on this station's clock (the offset
estimated by the clock exchanges, :mod:`handsdvi.runtime.clocksync`), lies further back than
this plus the estimate's error bound is refused as too old. Twenty watchdog periods: far above
the channel's latency (a delay that long leaves the hand tripped anyway), and an hour-old or
replayed command is refused."""

UNACKED_LOG = 1000
"""Commands that acknowledge no slave session after which the slave says why it does not obey
(a master that hears no states); a starting master sends a few before the first state."""

SEQ_ACCEPT_WINDOW = 64
"""The least sequence window (periods): a message is acted on only with ``seq`` in
``(last, last + W]``; ``W = max(SEQ_ACCEPT_WINDOW, ceil(watchdog / dT) + 16)``, so that a loss
burst shorter than the watchdog never locks the peer out (64 periods: 64 ms at 1 kHz)."""

PEER_POWER_MAX = 100.0
"""The largest power (W) a peer's passivity port can book, the bound on its ``e_in`` growth
(``dE <= P_max dT`` per period). The slave's port power ``|tau_int theta_ref_dot|`` is at most
the motor's torque ``K_t i_max`` (0.023 N m) times the rate-limited reference velocity
``max_rate q_closed`` (4 /s x 239 rad), about 22 W; the master's fingertip power
``|F . X_dot|`` peaks at 1.2 W in a simulated power grasp (the slave's at 7.6 W closing on a
rigid ball). 100 W is above both with margin, and refuses ``e_in = 1e300`` or any jump of
more than 0.1 J per period. The peer's period is taken to be this station's (``dT``; both run
at the same rate, and the margin covers a peer at a few times the period)."""

REJECT_EXAMPLE = 80
"""Characters of a refusal's text kept as its class's first example (report and log)."""

_FLAGS = tuple((str(f.name), int(f)) for f in Fault if f)
_OUT_OF_RANGE, _WATCHDOG, _ESTOP = int(Fault.OUT_OF_RANGE), int(Fault.WATCHDOG), int(Fault.ESTOP)
_SATURATED, _RATE_LIMITED, _SENSOR = (
    int(Fault.SATURATED),
    int(Fault.RATE_LIMITED),
    int(Fault.SENSOR),
)
_LATCHED = _WATCHDOG | _ESTOP | _SENSOR  # the slave's flags that only a re-arm clears
REARM_EVERY = 100
"""Periods between a master's repeated ``REARM`` requests (a datagram can be lost)."""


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
        session: int | None = None,
        max_age: float = MAX_AGE,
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
        self.pairing = Pairing(PAIR_RELEASE_WATCHDOGS * self.watchdog, session)
        self.max_age = check_float("max_age", max_age, positive=True)
        self._rearm_seq = -1  # the paired session's last REARM acted on
        self.peer_left = False  # the paired peer said goodbye (BYE)
        self._sync_due = False  # a clock request at the next period (a new peer)
        self.recorder = recorder
        self.k, self.now = 0, clock.now()
        self.clock_sync = OffsetEstimator()
        self.sync_every = 100  # periods between clock requests
        self._sync_seq = 0
        self._sync_buf = bytearray(message_size(MessageType.SYNC))
        self.stats = ChannelStats()
        self.rejected: Counter[str] = Counter()  # class (REJECT_CLASSES) -> count
        self.rejected_first: dict[str, str] = {}  # class -> its first example, truncated
        self._log_at: dict[str, int] = {}  # class -> the count at which to log it next
        self.peer_power_max = PEER_POWER_MAX
        self.seq_window = max(SEQ_ACCEPT_WINDOW, math.ceil(self.watchdog / dt) + 16)
        self._e_peer = 0.0  # the e_in of the last accepted message (J)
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
        if k % self.sync_every == 0 or self._sync_due:
            self._sync_due = False
            self._emit(MessageType.SYNC, self._sync_seq, phase=0)
            self._sync_seq += 1

    def _sync(self, m: Any, arrived: float) -> None:
        """Answer a clock request; take a reply that answers ours into the offset estimate.

        Anyone's request is answered (the reply says only our time); a reply counts when it
        comes from the paired session.
        """
        if m.phase == 0:
            self._emit(
                MessageType.SYNC,
                m.seq,
                ack=session_tag(m.session),
                phase=1,
                t_origin=m.send_time,
                t_receive=arrived,
            )
            return
        p = self.pairing
        if not p.peer or m.session != p.peer or m.ack != p.tag:
            return  # not paired yet, another pair's exchange (the key is shared), a stranger's
        if self.clock_sync.update(m.t_origin, m.t_receive, m.send_time, arrived):
            est = self.clock_sync
            # an offset within its error bound is indistinguishable from none (one machine)
            self.stats.offset = est.offset if abs(est.offset) > est.error_bound else 0.0

    def _refuse(self, m: Any) -> str | None:
        """What is wrong with a decoded message's fields for this station (None: nothing)."""
        return None

    def _receive(self, kind: MessageType) -> Any:
        """Decode what arrived; return the newest valid message of ``kind`` (or None)."""
        newest = None
        rec = self.recorder
        for data, arrived in self.link.receive_timed():
            if rec is not None:
                rec.add(Channel.RX, self.k, arrived, data)
            try:
                m = decode(data)
            except MessageError as e:
                self._reject(e.kind, str(e))
                continue
            if m.type is kind:
                if self._take(m, arrived):
                    newest = m
            elif m.type is MessageType.ESTOP:
                self._estop(m.reason)  # from any peer the link admits: it only makes safe
            elif m.type is MessageType.SYNC:
                self._sync(m, arrived)
            elif m.type is MessageType.REARM:
                if self._paired_fresh(m, self._rearm_seq):
                    self._rearm_seq = m.seq
                    self._rearm_request(m.reason)
            elif m.type is MessageType.BYE:
                if self._paired_fresh(m, -1) and not self.peer_left:
                    self.peer_left = True
                    self._event(f"{self._peer} stopped (goodbye)")
        return newest

    def goodbye(self) -> None:
        """Tell the peer this station stops on purpose (a ``BYE``, sent three times)."""
        for i in range(3):
            self._emit(MessageType.BYE, i, reason=0)

    @property
    def peer_lost(self) -> bool:
        """Whether the peer fell silent past the watchdog without saying goodbye."""
        silent = self.last_rx is not None and self.clock.now() - self.last_rx > self.watchdog
        return silent and not self.peer_left

    def _paired_fresh(self, m: Any, last_seq: int) -> bool:
        """Whether a control message (REARM) is the paired session's and new.

        It must answer this station's session and be newer than ``last_seq``: a replayed
        one is stale.
        """
        p = self.pairing
        if p.peer and m.session == p.peer and m.ack == p.tag and m.seq > last_seq:
            return True
        self._reject(
            OTHER_SESSION if m.session != p.peer else STALE_SESSION,
            f"{m.type.name}: expected one from the paired {self._peer} session "
            f"{p.peer:016x} with sequence > {last_seq}, got session {m.session:016x}, "
            f"sequence {m.seq}",
        )
        return False

    def _take(self, m: Any, arrived: float) -> bool:
        """Validate a COMMAND or STATE completely (module docstring, Refusals); then accept it.

        True when it was accepted (the newest so far); a refused or old one changes nothing.
        """
        now, kind = self.now, m.type
        bad = self._refuse(m)
        if bad is not None:
            self._reject(OUT_OF_RANGE, bad)
            return False
        if self._check_ack(m, before_pairing=True) is not None:
            return False
        p = self.pairing
        verdict = p.verdict(m.session, now)
        if verdict is not SAME and verdict is not NEW:
            self._reject(
                verdict,
                f"{kind.name}: expected the paired {self._peer} session {p.peer:016x} (heard "
                f"{1e3 * (now - (p.heard or now)):.0f} ms ago), got session {m.session:016x}",
            )
            return False
        new = verdict is NEW
        silent = self.last_rx is not None and now - self.last_rx > self.watchdog
        last = -1 if new else self._last_seq
        seq = m.seq
        if seq <= last:  # older than what we act on, or a duplicate
            self.stats.update(seq, m.send_time, arrived)
            return False
        if last >= 0 and seq - last > self.seq_window and not silent:
            self._reject(
                OUT_OF_SEQUENCE,
                f"{kind.name}: expected a sequence number in ({last}, "
                f"{last + self.seq_window}], got {seq}",
            )
            return False
        e_last = 0.0 if new else self._e_peer
        e_max = e_last + self.peer_power_max * self.tdpa.dt * (seq - last)
        if m.e_in > e_max:
            self._reject(
                IMPLAUSIBLE_ENERGY,
                f"{kind.name}: expected e_in <= {e_max:.6g} J ({self.peer_power_max:g} W "
                f"over {seq - last} periods), got {m.e_in:.6g} J",
            )
            return False
        sync = self.clock_sync
        if not new and sync.exchanges:  # the age bound, once the peer's clock is known
            age = arrived - (m.send_time - sync.offset)
            if age > self.max_age + sync.error_bound:
                self._reject(
                    TOO_OLD,
                    f"{kind.name}: got one {age:.3f} s old, expected at most "
                    f"{1e3 * self.max_age:.0f} ms (clock offset {1e3 * sync.offset:.3f} ms)",
                )
                return False
        if new:
            self._pair(m)
        p.heard = now
        if self._check_ack(m, before_pairing=False) is not None:
            return False  # a slave that serves another master: heard, not obeyed
        self.stats.update(seq, m.send_time, arrived)
        if self._books:
            self.tdpa.receive(m.e_in)  # the newest (largest) counts
        if m.e_in > self._e_peer:
            self._e_peer = m.e_in
        self._last_seq = seq
        self.last_rx = now
        self.peer_faults = int(m.faults)
        return True

    def _check_ack(self, m: Any, before_pairing: bool) -> str | None:
        """Whether ``m`` answers this station (the slave's and the master's rules differ)."""
        return None

    def _pair(self, m: Any) -> None:
        """Pair the session of ``m``: a restarted peer starts from zero (module docstring)."""
        old = self.pairing.pair(m.session)
        self._rearm_seq = -1
        self.peer_left = False
        self.clock_sync.reset()
        self.stats.offset = 0.0
        self._sync_due = True  # learn the new peer's clock at once
        if old:
            self._event(f"{self._peer} restarted (new session {m.session:016x} after {old:016x})")
            self.stats.restart()
            self.tdpa.reset()  # a new peer starts its energies from zero: so do we
            self._e_peer = 0.0

    def _reject(self, kind: str, text: str) -> None:
        """Count a refused datagram by class; log a class's first and every tenfold count.

        ``kind`` is one of :data:`~handsdvi.runtime.messages.REJECT_CLASSES`, ``text`` what was
        expected and what came (kept, truncated, as the class's first example only): a storm of
        ``n`` datagrams logs at most ``1 + log10(n)`` lines a class.
        """
        n = self.rejected[kind] + 1
        self.rejected[kind] = n
        if n == 1:
            example = text[:REJECT_EXAMPLE]
            self.rejected_first[kind] = example
            self._log_at[kind] = 10
            logger.warning("%s station: message rejected (%s): %s", self._role, kind, example)
        elif n == self._log_at[kind]:
            self._log_at[kind] = 10 * n
            logger.warning(
                "%s station: %d messages rejected so far as %s (first: %s)",
                self._role,
                n,
                kind,
                self.rejected_first[kind],
            )

    def _estop(self, reason: int) -> None:
        """Emergency stop (the slave overrides it)."""

    def _rearm_request(self, reason: int) -> None:
        """The master asks for a re-arm (the slave overrides it)."""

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
        p = self.pairing
        payload.setdefault("ack", p.peer_tag)
        n = encode(buf, kind, seq, t, self.faults, session=p.session, **payload)
        data = bytes(buf[:n])
        self.link.send(data)
        if self.recorder is not None:
            self.recorder.add(Channel.TX, self.k, t, data)

    def report(self) -> dict[str, Any]:
        """Channel statistics, rejected datagrams by class, safe-state events, faults.

        ``rejected``: class (:data:`~handsdvi.runtime.messages.REJECT_CLASSES`) -> count;
        ``rejected_first``: class -> the first refusal's text (at most
        :data:`REJECT_EXAMPLE` characters), so the report stays bounded whatever arrived.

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
            "rejected_first": dict(self.rejected_first),
            "safe_state_events": list(self.events),
            "clock": self.clock_sync.as_json(),
            "pairing": self.pairing.as_json(),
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
    hand : Slave, optional
        The hand (a :class:`~handsdvi.devices.base.Slave` of one coordinate; default: the
        simulated SoftHand with its motor loop, no object).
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
    session : int, optional
        This station's session id (default: a fresh random one; a replay gives the
        recorded one).
    max_age : float
        The age bound (s, :data:`MAX_AGE`).
    """

    def __init__(
        self,
        link: Link,
        clock: Any,
        hand: Slave | None = None,
        watchdog: float = 0.05,
        recorder: Recorder | None = None,
        max_rate: float = 4.0,
        dt: float = 1e-3,
        auto_rearm: float | None = None,
        passivity: str = "tdpa",
        session: int | None = None,
        max_age: float = MAX_AGE,
    ) -> None:
        dt = check_float("dt", dt, positive=True)
        super().__init__(
            link, clock, watchdog, MessageType.STATE, recorder, passivity, dt, session, max_age
        )
        self.unacknowledged = 0  # commands that answer no slave session (module docstring)
        self.dt = dt
        self.max_step = check_float("max_rate", max_rate, positive=True) * dt
        self.auto_rearm = None if auto_rearm is None else check_float("auto_rearm", auto_rearm)
        self.target: NDArray[np.float64] | None = None  # the newest valid command (k,)
        self._steady_since: float | None = None  # valid commands again after a trip, since
        self._tau_int = 0.0
        self._starved = 0  # periods the TDPA port acted with no remote energy at all
        self._last_valid: float | None = None
        if hand is None:
            from handsdvi.devices.registry import make_slave

            hand = make_slave("softhand")
        if not 1 <= hand.k <= MAX_SYNERGIES:
            raise DataError(
                f"hand: expected 1..{MAX_SYNERGIES} synergy coordinates (the wire's room), got "
                f"k = {hand.k} ({', '.join(hand.coordinates)})"
            )
        self.hand: Slave = hand
        k = hand.k
        self._target = np.zeros(k)
        self._cmd = np.zeros(k)  # the reference sent to the hand
        self._step = np.zeros(k)
        self._sigma = np.zeros(k)
        self._z = np.zeros(k)  # the interaction in the laws' scale (z_int z_scale): sent
        self._z_own = np.zeros(k)  # in the hand's own units: the TDPA's power
        self._tau_own = 0.0
        self._z_scale = np.array(hand.z_scale, dtype=np.float64)
        self._power = np.array(hand.power_scale, dtype=np.float64)
        self.started = False
        self._tripped = False
        self.rearm_refused = 0  # REARM requests that came while the master was silent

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
        self.faults &= ~(_WATCHDOG | _SENSOR | _ESTOP)  # the operator's decision clears all
        self._event("re-armed")
        return True

    def _estop(self, reason: int) -> None:
        """Latch the e-stop from any state, a safe state included (auto re-arm never clears it).

        The supervisor keeps its first reason (a tripped hand goes on opening); the latch is
        the ``ESTOP`` flag, which only :meth:`rearm` clears.
        """
        if self.faults & _ESTOP:
            return  # latched already (an e-stop is repeated)
        self.supervisor.trip(f"emergency stop (reason {reason})")
        self._tripped = True
        self._steady_since = None
        self.faults |= _ESTOP
        self._event(f"emergency stop (reason {reason})")

    def _rearm_request(self, reason: int) -> None:
        """A ``REARM`` from the master: record it, re-arm while commands come (docstring)."""
        if not self._tripped:
            return  # running already (a repeated request)
        alive = self.last_rx is not None and self.now - self.last_rx <= self.watchdog
        if not alive:
            self.rearm_refused += 1
            if self.rearm_refused == 1:
                logger.warning(
                    "slave station: re-arm requested (reason %d) but no valid command in the "
                    "last %.0f ms; expected a live master: not re-armed",
                    reason,
                    1e3 * self.watchdog,
                )
            return
        self._event(f"re-arm requested by the master (reason {reason})")
        self.rearm()

    def _refuse(self, m: Any) -> str | None:
        """A command must be the hand's ``k`` coordinates, each in [0, 1] (seed 001 §4)."""
        k = self.hand.k
        if m.sigma.size == k and bool(np.all((m.sigma >= 0.0) & (m.sigma <= 1.0))):
            return None
        return (
            f"COMMAND: expected k = {k} ({', '.join(self.hand.coordinates)}) each in [0, 1], "
            f"got k = {m.sigma.size}, sigma = {m.sigma.tolist()}"
        )

    def _reject(self, kind: str, text: str) -> None:
        if kind == OUT_OF_RANGE:
            self.faults |= _OUT_OF_RANGE
        super()._reject(kind, text)

    def _check_ack(self, m: Any, before_pairing: bool) -> str | None:
        """Whether a command answers this slave's session.

        One recorded in an earlier session (a replay) is stale; one that answers none (a
        master that has not heard a state yet) is counted and waits, and after
        :data:`UNACKED_LOG` of them the slave says why.
        """
        tag = self.pairing.tag
        if not before_pairing or m.ack == tag:
            return None
        if m.ack == 0:
            self.unacknowledged += 1
            if self.unacknowledged == UNACKED_LOG:
                logger.warning(
                    "slave station: %d commands from master session %016x answer no slave "
                    "session: that master hears none of this slave's states (check the route "
                    "and the keys from this slave to the master); not obeyed",
                    UNACKED_LOG,
                    m.session,
                )
            return "unacknowledged"
        self._reject(
            STALE_SESSION,
            f"COMMAND: recorded in an earlier session: expected ack {tag:016x} (this "
            f"slave's session), got {m.ack:016x}",
        )
        return STALE_SESSION

    def step(self, k: int, t: float) -> None:
        """One 1 kHz period (a :class:`~handsdvi.runtime.loop.FixedRateLoop` step)."""
        self._begin(k)
        self.faults &= ~(_OUT_OF_RANGE | _RATE_LIMITED | _SATURATED)  # this period's flags
        m = self._receive(MessageType.COMMAND)  # a refused command flags OUT_OF_RANGE
        hand = self.hand
        if m is not None:  # validated: k coordinates in [0, 1]
            self._target[:] = m.sigma
            self.target = self._target
            if self._tripped:
                self._maybe_rearm()
            if not self.started:  # the first command: from the hand's own closure
                hand.command(hand.sigma())
            self.started = True
        if self.target is not None and not self._tripped:
            step = self._step
            np.subtract(self.target, hand.sigma_ref, out=step)
            wanted = float(np.abs(step).max())
            np.clip(step, -self.max_step, self.max_step, out=step)
            if wanted > self.max_step:
                self.faults |= _RATE_LIMITED
            if self._books:  # the parallel controller on the reference's velocity
                self._passive(step)
                if self.tdpa.acting and self.tdpa.e_in_remote == 0.0:
                    self._starved += 1
                    if self._starved == round(1.0 / self.dt):
                        logger.warning(
                            "slave station: the master sends no passivity energy (e_in 0) and "
                            "the TDPA port has held the hand back for 1 s; give the master a "
                            "port, or run this slave with passivity off (--passivity off)"
                        )
            np.add(hand.sigma_ref, step, out=self._cmd)
            hand.command(self._cmd)
        elif self._books:
            self.tdpa.admittance(-self._tau_own, 0.0, 0.0, False)  # no motion: no power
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
        sigma, z = hand.sigma(), hand.z_int()
        if bool(np.all(np.isfinite(sigma)) and np.all(np.isfinite(z))):  # else: the last good
            self._sigma[:] = sigma
            self._z_own[:] = z
            self._tau_own = float(z[0])
            np.multiply(z, self._z_scale, out=self._z)
            self._tau_int = float(self._z[0])
        else:
            self.faults |= _SENSOR
        self._send(sigma=self._sigma, z=self._z, tau_int=self._tau_int)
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

    def _passive(self, step: NDArray[np.float64]) -> None:
        """The TDPA's parallel controller on the reference's step (k,), in place.

        One coordinate: its velocity ``power_scale du/dt`` against ``-z_int``, as seed 001's
        one-motor port. Several: the scalar port on the motion's speed ``s = |w|``, ``w_i =
        power_scale_i du_i/dt``, with the effort along it ``f = -z_int . w / s``; the port's
        speed scales the whole step (the direction is kept). ``z_int`` in the hand's own units
        (before ``z_scale``), so that the booked power is the hand's physical one.
        """
        scale = self._power / self.dt
        if step.size == 1:
            v = self.tdpa.admittance(-self._tau_own, float(step[0] * scale[0]), 0.0, self._act)
            step[0] = v / scale[0]
            return
        w = step * scale
        s = math.sqrt(float(w @ w))
        if s == 0.0:
            self.tdpa.admittance(0.0, 0.0, 0.0, self._act)
            return
        f = -float(self._z_own @ w) / s
        v = self.tdpa.admittance(f, s, 0.0, self._act)
        step *= v / s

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
        Operator, worn master and port (:class:`~handsdvi.teleop.bilateral.MasterSide`), settled.
    intent : callable
        ``intent(t) -> q`` (20,), the operator's intended posture at time ``t`` (s).
    watchdog : float
        Silence (s) after which the master renders zero force.
    recorder : Recorder, optional
        Records the session's ticks, datagrams and events.
    passivity : {"tdpa", "observe", "off"}
        The channel's passivity port (module docstring).
    rearm : bool
        If the slave's first states carry a latched flag (``WATCHDOG``, ``ESTOP``,
        ``SENSOR``), ask it to re-arm (a ``REARM`` message, repeated every
        :data:`REARM_EVERY` periods until its flags clear); once, at the start: the
        operator's decision (the CLI's ``--rearm``).
    session : int, optional
        This station's session id (default: a fresh random one).
    max_age : float
        The age bound (s, :data:`MAX_AGE`).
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
        rearm: bool = False,
        session: int | None = None,
        max_age: float = MAX_AGE,
    ) -> None:
        super().__init__(
            link,
            clock,
            watchdog,
            MessageType.COMMAND,
            recorder,
            passivity,
            float(side.dt),
            session,
            max_age,
        )
        self.side, self.intent = side, intent
        side.passivity = self.tdpa if self._books else None
        side.passivity_act = self._act
        self.tau_int = 0.0
        k = int(side.port.k)  # the slave's coordinates, as the port was built for
        self._sigma = np.zeros(k)
        self._u_s = np.zeros(k)  # the newest state: the slave's coordinates
        self._z_s = np.zeros(k)  # and its interaction (the laws' scale)
        self._silent = False
        self._t0: float | None = None
        self.rearm_pending = bool(rearm)
        self.rearm_sent = 0  # REARM requests sent
        self._rearm_k = -REARM_EVERY

    def _refuse(self, m: Any) -> str | None:
        """A state must carry the slave's ``k`` coordinates (those the port was built for)."""
        if m.sigma.size == self._sigma.size and m.z.size == self._sigma.size:
            return None
        return (
            f"STATE: expected k = {self._sigma.size} (the port's slave coordinates; start the "
            f"master with the slave's --hand), got k = {m.sigma.size}"
        )

    def _check_ack(self, m: Any, before_pairing: bool) -> str | None:
        """Whether a state answers this master's session, or none (a slave not yet paired).

        One that answers another is from a slave that obeys another master: heard (this
        master answers it, so that the slave can pair with it once the other is gone), not
        rendered.
        """
        if before_pairing or m.ack == 0 or m.ack == self.pairing.tag:
            return None
        self._reject(
            OTHER_SESSION,
            f"STATE: the slave obeys another master, not rendered (its states answer "
            f"{m.ack:016x}, this master is {self.pairing.tag:016x})",
        )
        return OTHER_SESSION

    @property
    def u_s(self) -> float:
        """The slave's closure in its newest state (0 before any)."""
        return float(self._u_s[0])

    def _command(self, u: NDArray[np.float64]) -> None:
        self._sigma[:] = u
        self._send(sigma=self._sigma)

    def _state(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        return self._z_s, self._u_s

    def _rearm(self) -> None:
        """Ask for a re-arm while the slave's state is latched; done once it clears."""
        if not self.peer_faults & _LATCHED:  # running: re-armed, or nothing to re-arm
            self.rearm_pending = False
            if self.rearm_sent:
                self._event("slave re-armed on request")
            return
        if self.seq > 0 and self.k - self._rearm_k >= REARM_EVERY:  # after a command
            self._emit(MessageType.REARM, self.rearm_sent, reason=0)
            self.rearm_sent += 1
            self._rearm_k = self.k

    def step(self, k: int, t: float) -> None:
        """One haptic period (a :class:`~handsdvi.runtime.loop.FixedRateLoop` step)."""
        self._begin(k)
        if self._t0 is None:
            self._t0 = t
        m = self._receive(MessageType.STATE)
        now = self.now
        if m is not None:
            self.tau_int = m.tau_int
            self._u_s[:] = m.sigma
            self._z_s[:] = m.z
            if self._silent:
                self._silent = False
                self.faults &= ~_WATCHDOG
            if self.rearm_pending:
                self._rearm()
        elif self.last_rx is not None and now - self.last_rx > self.watchdog and not self._silent:
            self._silent = True
            self.faults |= _WATCHDOG
            self._event(f"watchdog: no slave message for {1e3 * self.watchdog:.0f} ms")
        q_int = self.intent(t - self._t0)
        side = self.side
        heard = self.last_rx is not None and not self._silent  # nothing heard: no force
        side.step(q_int, None, self._command, self._state, render=heard)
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
