"""``handsdvi station``: the master and the slave station as separate processes over Zenoh."""

from __future__ import annotations

import contextlib
import ipaddress
import math
import os
import signal
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Annotated, Any

import typer

from handsdvi._paths import output_dir, output_file
from handsdvi.cli._group import choices, one_of
from handsdvi.cli.output import err_console, print_json
from handsdvi.errors import DataError

app = typer.Typer(
    help="Master (operator) and slave (hand) stations, one process each, over Zenoh.",
    no_args_is_help=True,
)

_KEY = "handsdvi/{session}/{channel}"
NO_PEER = 3
"""Exit status of a station that ran but never heard its peer (wrong CA or name, no route)."""
PEER_LOST = 4
"""Exit status of a station whose peer fell silent without saying goodbye (a ``BYE``: a peer
that stops on purpose sends one) and had not come back when this station stopped."""
_ACL_LOG = "zenoh::net::routing::interceptor::access_control"

_KEYS_HELP = "Directory of this station's TLS identity (handsdvi keys): mutual TLS."
_PASSIVITY = choices(("tdpa", "observe", "off"))
_PASSIVITY_HELP = (
    "The force channel's time-domain passivity port: tdpa (controller on), observe (energies "
    "booked, nothing changed) or off."
)
_RT_HELP = (
    "SCHED_FIFO priority of the loop thread (1-99; 0: normal scheduling); without the "
    "privilege the station runs normally and says why."
)


def _check_endpoint(endpoint: str, insecure: bool, keys: Path | None = None) -> str:
    """The endpoint to use: ``tls/`` with keys, else ``tcp/`` on loopback (or ``--insecure``)."""
    try:
        proto, rest = endpoint.split("/", 1)
        host, port = rest.rsplit(":", 1)
        int(port)
    except ValueError:
        raise DataError(
            f"endpoint: expected tcp/HOST:PORT (e.g. tcp/127.0.0.1:7447), got {endpoint!r}"
        ) from None
    if proto not in ("tcp", "udp", "tls"):
        raise DataError(f"endpoint: expected a tcp/, tls/ or udp/ endpoint, got {endpoint!r}")
    if keys is not None:
        return f"tls/{rest}"
    if proto == "tls":
        raise DataError(f"endpoint {endpoint!r}: a tls/ endpoint needs --keys DIR")
    try:
        loopback = ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        loopback = host == "localhost"
    if not loopback and not insecure:
        raise DataError(
            f"endpoint {endpoint!r} is not on loopback and no keys were given: outside "
            "127.0.0.0/8 the stations run over mutual TLS: make keys with `handsdvi keys --out "
            "DIR --host HOST` and pass --keys DIR (or --insecure to run unencrypted on a network "
            "you trust)"
        )
    return endpoint


def _zenoh_log_to_stderr() -> None:
    """Zenoh's own log (refused handshakes: warn; access-control denials: info) on stderr.

    Zenoh's logger writes to file descriptor 1; stdout is the JSON report's. File descriptor 1
    is pointed at stderr and Python's ``sys.stdout`` moved to a copy of the original.
    """
    import zenoh

    try:
        fd = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):  # not a real file (a test runner's capture)
        fd = -1
    if fd == 1:
        sys.stdout.flush()
        saved = os.dup(1)
        os.dup2(2, 1)
        sys.stdout = os.fdopen(saved, "w", buffering=1)
    if not sys.stderr.isatty():
        os.environ.setdefault("NO_COLOR", "1")  # plain text in log files
    zenoh.init_log_from_env_or(f"warn,{_ACL_LOG}=info")


def _summary(stats: Any, station: Any) -> dict[str, Any]:
    loop = stats.as_json()
    rep = station.report()
    ch = rep["channel"]
    return {
        "steps": loop["steps"],
        "rate_hz": loop["achieved_rate_hz"],
        "deadline_miss_ratio": loop["deadline_miss_ratio"],
        "latency_ms": {"p50": ch["latency_ms"]["p50"], "p99": ch["latency_ms"]["p99"]},
        "loss_ratio": ch["loss_ratio"],
        "safe_state_events": rep["safe_state_events"],
        "received": ch["received"],
        "rejected": rep["rejected"],  # class -> count: bounded (issue 17, item 9)
        "rejected_first": rep["rejected_first"],
        "faults": rep["faults"],
        "clock": rep["clock"],
        "pairing": rep["pairing"],
        "loop": loop,
    }


def _check_passivity(mode: str) -> None:
    from handsdvi.runtime.stations import PASSIVITY_MODES

    one_of("--passivity", mode, PASSIVITY_MODES)


def _check(
    sim: bool,
    endpoint: str,
    insecure: bool,
    duration: float,
    keys: Path | None,
    rate: float = 1000.0,
    qb: str | None = None,
    record: Path | None = None,
) -> str:
    """The options both stations share; return the endpoint to use."""
    if record is not None:
        output_file(record, "--record", "session.hdrec")
        if record.exists():
            raise DataError(
                f"--record: expected a new file, got the existing '{record}'; a recording is "
                "never overwritten: choose a new file name or move the old one"
            )
    if sim and qb is not None:
        raise DataError("--sim and --qb: choose one (the simulated hand or a qbrobotics hand)")
    if not (sim or qb is not None):
        raise DataError(
            "--sim: the simulated devices (or, for the slave, --qb PORT: a qbrobotics hand on "
            "a serial port); pass one"
        )
    if not (math.isfinite(rate) and 1.0 <= rate <= 10_000.0):
        raise DataError(f"--rate: expected a loop rate in 1..10000 Hz, got {rate}")
    if not duration > 0:
        raise DataError(f"--duration: expected a positive time (s), got {duration}")
    return _check_endpoint(endpoint, insecure, keys)


def _serve(
    role: str,
    session: str,
    endpoint: str,
    make: Any,
    duration: float,
    json: bool,
    record: Path | None = None,
    keys: Path | None = None,
    allow: str | None = None,
    rt_priority: int = 50,
    passivity: str = "tdpa",
    rate: float = 1000.0,
    rig: str = "softhand-identified",
    finish: Any = None,
) -> None:
    """Run ``role``'s station over Zenoh at 1 kHz for ``duration`` s; report at exit.

    The slave listens on ``endpoint``, the master connects to it; ``make(link, clock,
    recorder)`` builds the station; ``record`` is the session's recording file; ``keys`` the
    directory of this station's TLS identity, ``allow`` the one peer the slave admits;
    ``rt_priority`` the loop thread's SCHED_FIFO priority (0: the normal policy), see
    :mod:`handsdvi.runtime.realtime`; ``rate`` the loop's (Hz); ``rig`` names the hand in the
    record; ``finish(station)`` runs at the end, whatever happened (e.g. switch a hand off).
    """
    from handsdvi.runtime.keys import load_identity
    from handsdvi.runtime.link import ZenohLink
    from handsdvi.runtime.loop import FixedRateLoop
    from handsdvi.runtime.realtime import prepare_realtime, set_fifo
    from handsdvi.runtime.record import Recorder, wall_clock_meta

    if not (isinstance(rt_priority, int) and 0 <= rt_priority <= 99):
        raise DataError(f"--rt-priority: expected 0 (normal scheduling) or 1-99, got {rt_priority}")
    _zenoh_log_to_stderr()
    tls = load_identity(keys, role) if keys is not None else None
    out_ch, in_ch = ("state", "command") if role == "slave" else ("command", "state")
    loop = FixedRateLoop(rate)
    key_exprs = (
        _KEY.format(session=session, channel=out_ch),
        _KEY.format(session=session, channel=in_ch),
    )
    io_note = set_fifo(max(1, rt_priority - 10)) if rt_priority else None  # Zenoh's threads
    if role == "slave":
        link = ZenohLink(*key_exprs, listen=[endpoint], tls=tls, allow=allow if tls else None)
    else:
        link = ZenohLink(*key_exprs, connect=[endpoint], tls=tls)
    recorder = station = None
    try:
        if record is not None:
            meta = {"role": role, "session": session, "endpoint": endpoint, "rate_hz": rate}
            meta |= {"watchdog_s": 0.05, "rig": rig, "passivity": passivity}
            meta |= wall_clock_meta()
            recorder = Recorder(record, meta, loop.clock)
        station = make(link, loop.clock, recorder)
        scheduling = prepare_realtime(rt_priority or None)
        start = loop.clock.now()  # event times are shown from here, not from the host's boot
        if role == "master":
            err_console.print(
                f"master: pid {os.getpid()} (`handsdvi station rearm {os.getpid()}` re-arms "
                "its slave)",
                highlight=False,
            )
        with _stop_on_signals(station if role == "master" else None) as stopped:

            def step(k: int, t: float) -> bool:
                station.step(k, t)
                return bool(stopped)

            stats = loop.run(step, duration=duration)
        station.goodbye()  # the peer records that this station left (not after a crash)
    finally:
        link.close()
        if recorder is not None:
            recorder.close()
        if finish is not None and station is not None:
            finish(station)
    if rt_priority:
        scheduling["io_priority"] = None if io_note else max(1, rt_priority - 10)
    out: dict[str, Any] = {**_summary(stats, station), "scheduling": scheduling}
    out["start_s"] = start
    out["stopped_by"] = stopped[0] if stopped else None
    out["safe_state_events"] = [{**e, "t": e["t"] - start} for e in out["safe_state_events"]]
    out["passivity"] = station.report()["passivity"]
    if json:
        print_json(out)
    else:
        _print_summary(role, out, scheduling)
    if out["received"] == 0:  # issue 17: a station that never met its peer has failed
        _no_peer(role, endpoint, duration, tls is not None, station)
    if station.peer_lost:
        peer = "slave" if role == "master" else "master"
        lost = [e for e in out["safe_state_events"] if e["reason"].startswith("watchdog")]
        at = f" at {lost[-1]['t']:.3f} s" if lost else ""
        safe = "no force rendered since" if role == "master" else "the hand in its safe state"
        err_console.print(
            f"[red]error:[/red] {role}: the {peer} fell silent{at} without saying goodbye and "
            f"had not come back when this station stopped ({safe}); check the {peer}'s log: "
            "it was killed or crashed, or the route to it broke",
            highlight=False,
            soft_wrap=True,
        )
        raise typer.Exit(PEER_LOST)


@contextlib.contextmanager
def _stop_on_signals(master: Any = None) -> Iterator[list[str]]:
    """SIGINT (Ctrl-C) and SIGTERM end the run at the next period: the report still comes.

    With a ``master`` station, SIGUSR1 (``handsdvi station rearm PID``) is the operator's
    re-arm: the master asks its slave to re-arm (:class:`~handsdvi.runtime.stations.
    MasterStation`, ``rearm``). Yields a list that holds the stopping signal's name once one
    came. Outside the main thread (a test runner's) nothing is installed.
    """
    stopped: list[str] = []

    def handler(signum: int, frame: Any) -> None:
        if not stopped:
            stopped.append(signal.Signals(signum).name)

    def rearm(signum: int, frame: Any) -> None:
        master.rearm_pending = True

    handlers: dict[signal.Signals, Any] = {signal.SIGINT: handler, signal.SIGTERM: handler}
    if master is not None and hasattr(signal, "SIGUSR1"):
        handlers[signal.SIGUSR1] = rearm
    kept = {}
    try:
        for sig, h in handlers.items():
            kept[sig] = signal.signal(sig, h)
    except ValueError:  # not the main thread
        pass
    try:
        yield stopped
    finally:
        for sig, old in kept.items():
            signal.signal(sig, old)


def _no_peer(role: str, endpoint: str, duration: float, tls: bool, station: Any) -> None:
    """Say why a station heard nothing from its peer for its whole run; exit with NO_PEER."""
    from handsdvi.runtime.messages import OTHER_SESSION, STALE_SESSION

    peer = "master" if role == "slave" else "slave"
    where = f"{'listened on' if role == 'slave' else 'connected to'} {endpoint}"
    others = station.rejected.get(OTHER_SESSION, 0)
    unacked = getattr(station, "unacknowledged", 0)
    if role == "master" and others:
        hints = [
            f"the slave answered ({others} states refused), but it obeys another master: a "
            "slave pairs with one master session at a time; stop the other master, or start "
            "this one once it is gone"
        ]
    elif role == "slave" and station.rejected.get(STALE_SESSION, 0):
        hints = [
            f"{station.rejected[STALE_SESSION]} commands came from sessions that are over (an "
            "earlier session of this slave, or a master replaced): a replay, not a master; "
            "start the master"
        ]
    elif role == "slave" and unacked:
        hints = [
            f"{unacked} commands came, none answering this slave's session: the master hears "
            "none of this slave's states (the route or the keys from this slave to the master)"
        ]
    else:
        hints = [
            f"that the {peer} runs and {'connects to' if role == 'slave' else 'listens on'} "
            "this endpoint",
            "that both stations use the same --session",
        ]
        if tls:
            hints.append(
                f"that the {peer}'s --keys come from the same `handsdvi keys` authority and "
                "its certificate name is the one this station admits (a TLS handshake "
                "refused is logged above as 'invalid peer certificate' or 'fatal alert'; "
                "'received corrupt message of type InvalidContentType' is a peer speaking "
                f"plain tcp/, a {peer} run with --insecure, whatever Zenoh's hint about the "
                "open file limit says)"
            )
        else:
            hints.append(f"that the {peer} runs without --keys too (a TLS {peer} refuses tcp/)")
    err_console.print(
        f"[red]error:[/red] {role}: expected messages from the {peer}, got none in "
        f"{duration:g} s ({where}); check {'; '.join(hints)}",
        highlight=False,
        soft_wrap=True,
    )
    raise typer.Exit(NO_PEER)


def _print_summary(role: str, out: dict[str, Any], scheduling: dict[str, Any]) -> None:
    typer.echo(
        f"{role}: {out['steps']} steps at {out['rate_hz']:.0f} Hz, misses "
        f"{100 * out['deadline_miss_ratio']:.2f} %, latency p99 {out['latency_ms']['p99']:.2f}"
        f" ms, loss {100 * out['loss_ratio']:.2f} %, safe-state events "
        f"{len(out['safe_state_events'])}; scheduling {scheduling['policy']}"
    )
    if "note" in scheduling:
        typer.echo(f"  {scheduling['note']}")
    f = out["faults"]
    if f["periods"] or f["peer"]:
        periods = ", ".join(f"{k} {v}" for k, v in f["periods"].items()) or "none"
        typer.echo(
            f"  faults now: {', '.join(f['current']) or 'none'}; peer's: "
            f"{', '.join(f['peer']) or 'none'}; periods set: {periods}"
        )
    for e in out["safe_state_events"]:
        typer.echo(f"  safe state at t={e['t']:.3f} s: {e['reason']} ({e['reaction_ms']:.1f} ms)")


@app.command("slave")
def slave(
    sim: Annotated[bool, typer.Option("--sim", help="The simulated SoftHand.")] = False,
    qb: Annotated[
        str | None,
        typer.Option(
            "--qb", help="Serial port of a qbrobotics SoftHand to drive instead (pyserial)."
        ),
    ] = None,
    hand: Annotated[
        str,
        typer.Option(
            metavar="NAME|PATH",
            help="With --sim: the simulated hand, by its name in the device registry.",
        ),
    ] = "softhand",
    rate: Annotated[float, typer.Option(help="Loop rate (Hz).")] = 1000.0,
    listen: Annotated[str, typer.Option(help="Zenoh endpoint to listen on.")] = (
        "tcp/127.0.0.1:7447"
    ),
    duration: Annotated[float, typer.Option(help="Run time (s).")] = 10.0,
    session: Annotated[str, typer.Option(help="Session name (the key expressions).")] = "demo",
    insecure: Annotated[
        bool, typer.Option("--insecure", help="Allow a non-loopback endpoint without TLS.")
    ] = False,
    keys: Annotated[Path | None, typer.Option(help=_KEYS_HELP)] = None,
    master_name: Annotated[
        str, typer.Option(help="With --keys: the only master identity admitted.")
    ] = "master",
    auto_rearm: Annotated[
        float | None,
        typer.Option(
            help="Leave the safe state by itself once the hand is open and commands have come "
            "again for this long (s); default: stay safe (never after an e-stop)."
        ),
    ] = None,
    record: Annotated[
        Path | None, typer.Option(help="Record the session (append-only, crash-safe).")
    ] = None,
    passivity: Annotated[str, typer.Option(metavar=_PASSIVITY, help=_PASSIVITY_HELP)] = "tdpa",
    rt_priority: Annotated[int, typer.Option(help=_RT_HELP)] = 50,
    json: Annotated[bool, typer.Option("--json", help="Print one JSON object at exit.")] = False,
) -> None:
    """Run the hand's station: commands in, states out, watchdog 50 ms."""
    endpoint = _check(sim, listen, insecure, duration, keys, rate, qb, record)
    _check_passivity(passivity)
    from handsdvi.devices.registry import check_slave, make_slave

    check_slave(hand)
    from handsdvi.runtime.stations import SlaveStation

    def make(link: Any, clock: Any, recorder: Any) -> SlaveStation:
        if qb is not None:
            from handsdvi.devices.softhand.qb import QbSoftHandDriver, QbStationHand

            slave: Any = QbStationHand(QbSoftHandDriver(qb), dt=1.0 / rate)
        else:
            slave = make_slave(hand)
        return SlaveStation(
            link, clock, hand=slave, recorder=recorder, dt=1.0 / rate, auto_rearm=auto_rearm,
            passivity=passivity,
        )  # fmt: skip

    def finish(station: SlaveStation) -> None:
        close = getattr(station.hand, "close", None)  # a real hand: motor off, port closed
        if close is not None:
            close()

    rig = f"{hand}-identified" if qb is None else f"qbrobotics:{qb}"
    _serve(
        "slave", session, endpoint, make, duration, json, record, keys, master_name, rt_priority,
        passivity, rate, rig, finish,
    )  # fmt: skip


@app.command("master")
def master(
    sim: Annotated[bool, typer.Option("--sim", help="Simulated operator (and --master).")] = False,
    rate: Annotated[float, typer.Option(help="Loop rate (Hz).")] = 1000.0,
    connect: Annotated[str, typer.Option(help="Zenoh endpoint of the slave.")] = (
        "tcp/127.0.0.1:7447"
    ),
    duration: Annotated[float, typer.Option(help="Run time (s).")] = 10.0,
    session: Annotated[str, typer.Option(help="Session name (the key expressions).")] = "demo",
    operator: Annotated[
        Path | None, typer.Option(help="Calibration file (default: calibrate now).")
    ] = None,
    law: Annotated[
        str, typer.Option(metavar=choices(("impedance", "brygo")), help="Force law.")
    ] = "impedance",
    insecure: Annotated[
        bool, typer.Option("--insecure", help="Allow a non-loopback endpoint without TLS.")
    ] = False,
    keys: Annotated[Path | None, typer.Option(help=_KEYS_HELP)] = None,
    record: Annotated[
        Path | None, typer.Option(help="Record the session (append-only, crash-safe).")
    ] = None,
    passivity: Annotated[str, typer.Option(metavar=_PASSIVITY, help=_PASSIVITY_HELP)] = "tdpa",
    rt_priority: Annotated[int, typer.Option(help=_RT_HELP)] = 50,
    json: Annotated[bool, typer.Option("--json", help="Print one JSON object at exit.")] = False,
    rearm: Annotated[
        bool,
        typer.Option(
            "--rearm",
            help="If the slave is in its safe state (an e-stop included) when this master "
            "starts, ask it to re-arm: the operator's decision.",
        ),
    ] = False,
    hand: Annotated[
        str,
        typer.Option(
            metavar="NAME|PATH",
            help="The slave's hand (its synergy count sets the port's): as its --hand.",
        ),
    ] = "softhand",
    master_device: Annotated[
        str,
        typer.Option(
            "--master",
            metavar=choices(("hglove", "hexotrac", "glove:FILE")),
            help="The master: an exoskeleton worn by the simulated operator, or a data glove "
            "replaying a West & Hogan recording.",
        ),
    ] = "hglove",
) -> None:
    """Run the operator's station: grasp and release repeatedly, render the slave's force."""
    endpoint = _check(sim, connect, insecure, duration, keys, rate, record=record)
    _check_passivity(passivity)
    from handsdvi.cli.teleop import calibration_master, load_or_calibrate
    from handsdvi.devices.registry import check_master, check_slave, slave_sensing
    from handsdvi.humans.operator import Grasp, GraspIntent
    from handsdvi.runtime.stations import MasterStation
    from handsdvi.teleop.bilateral import MasterSide

    check_slave(hand)
    check_master(master_device)
    cal, profile = load_or_calibrate(operator, "station", calibration_master(master_device))
    grasps = [Grasp(0.9), Grasp(0.6, precision=0.5)] * max(1, int(duration / 4.0) + 1)
    intent = GraspIntent(profile, grasps)
    k = slave_sensing(hand)[0]
    side = MasterSide(cal, profile, law, master_device, dt=1.0 / rate, k=k)
    side.settle(intent(0.0))

    def make(link: Any, clock: Any, recorder: Any) -> MasterStation:
        return MasterStation(
            link, clock, side, intent, recorder=recorder, passivity=passivity, rearm=rearm
        )

    _serve(
        "master", session, endpoint, make, duration, json, record, keys, None, rt_priority,
        passivity, rate,
    )  # fmt: skip


def keys(
    out: Annotated[Path, typer.Option(help="Directory to write the keys into (new or empty).")],
    master_name: Annotated[str, typer.Option(help="The master station's identity.")] = "master",
    slave_name: Annotated[str, typer.Option(help="The slave station's identity.")] = "slave",
    host: Annotated[
        list[str] | None,
        typer.Option(help="A name or address the slave is reached at (repeatable)."),
    ] = None,
    days: Annotated[int, typer.Option(help="Validity (days).")] = 365,
) -> None:
    """Make a deployment's authority and both stations' certificates (mutual TLS)."""
    from handsdvi.runtime.keys import generate_keys

    output_dir(out, "--out")
    hosts = tuple(host) if host else ("localhost", "127.0.0.1")
    paths = generate_keys(out, master_name, slave_name, hosts, days)
    typer.echo(f"authority {paths['ca']} (keep {out / 'ca.key'} off the stations)")
    typer.echo(f"slave:  copy ca.pem, slave.pem, slave.key to the hand's machine ({slave_name})")
    typer.echo(f"master: copy ca.pem, master.pem, master.key to the operator's ({master_name})")


@app.command("rearm")
def rearm(
    pid: Annotated[int, typer.Argument(help="The master station's process id (it prints it).")],
) -> None:
    """Re-arm a slave after an e-stop or a trip: ask its running master (the operator's decision).

    The master sends the request in its own session (a slave obeys its paired master only),
    repeats it until the slave's states clear, and records it; the slave re-arms only while
    that master's commands come.
    """
    if not hasattr(signal, "SIGUSR1"):
        raise DataError("station rearm: needs POSIX signals; run the master with --rearm instead")
    cmdline = Path(f"/proc/{pid}/cmdline")
    if cmdline.parent.parent.is_dir():  # Linux: check it is a master station first
        try:
            argv = cmdline.read_bytes().split(b"\0")
        except OSError:
            argv = None
        if argv is None or argv == [b""]:  # none, or one that has exited (a zombie)
            raise DataError(f"station rearm: expected the pid of a running master, got {pid}: "
                            "no such process")  # fmt: skip
        if not (b"station" in argv and b"master" in argv):
            shown = b" ".join(argv).decode(errors="replace")[:120]
            raise DataError(f"station rearm: expected the pid of `handsdvi station master`, "
                            f"got {pid}: {shown}")  # fmt: skip
    try:
        os.kill(pid, signal.SIGUSR1)
    except ProcessLookupError:
        raise DataError(
            f"station rearm: expected the pid of a running master, got {pid}: no such process"
        ) from None
    except PermissionError:
        raise DataError(f"station rearm: process {pid} belongs to another user; run this as "
                        "the master's user") from None  # fmt: skip
    typer.echo(f"asked master {pid} to re-arm its slave (see the master's events)")


@app.command("passivity")
def passivity(
    round_trip_ms: Annotated[float, typer.Option(help="Round-trip delay (ms).")] = 200.0,
    jitter_ms: Annotated[float, typer.Option(help="Extra delay per datagram (ms).")] = 0.0,
    loss: Annotated[float, typer.Option(help="Loss probability per direction.")] = 0.0,
    duration: Annotated[float, typer.Option(help="Simulated time (s).")] = 5.0,
    json: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
    plot: Annotated[Path | None, typer.Option(help="Directory for the PNG figure.")] = None,
) -> None:
    """The delayed 1-DoF bench with and without the time-domain passivity controllers."""
    from handsdvi.studies.delayed_bench import run_delayed

    if plot is not None:
        output_dir(plot, "--plot", must_exist=True)
    for name, v in (("--round-trip-ms", round_trip_ms), ("--jitter-ms", jitter_ms)):
        if not v >= 0:
            raise DataError(f"{name}: expected a non-negative delay, got {v}")
    if not 0.0 <= loss < 1.0:
        raise DataError(f"--loss: expected a probability in [0, 1), got {loss}")
    runs = {
        label: run_delayed(
            1e-3 * round_trip_ms, 1e-3 * jitter_ms, loss, passivity=on, duration_s=duration
        )
        for label, on in (("with_controller", True), ("without_controller", False))
    }
    out: dict[str, Any] = {label: r.summary() for label, r in runs.items()}
    if plot is not None:
        from handsdvi.viz.plots import plot_passivity

        out["figure"] = str(plot_passivity(runs, plot / "passivity.png", round_trip_ms))
    if json:
        print_json(out)
        return
    for label, r in runs.items():
        e = r.e_channel
        typer.echo(
            f"{label.replace('_', ' ')}: channel energy min {e.min():.3g} J, final {e[-1]:.3g} J;"
            f" master oscillation {1e3 * r.osc_master_early:.2f} -> {1e3 * r.osc_master_last:.2f}"
            f" mm ({'decaying' if r.decaying else 'not decaying'}); wall force max "
            f"{r.f_e_max:.1f} N"
        )
