"""``handsdvi station``: two processes over Zenoh on loopback, and the endpoint rules."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip("mujoco")
pytest.importorskip("zenoh")


def _cmd(*args: str) -> list[str]:
    return [sys.executable, "-m", "handsdvi", "station", *args]


def test_two_processes_and_a_killed_master(
    tmp_path: Path, wait_for_periods, free_port: int
) -> None:  # type: ignore[no-untyped-def]
    from handsdvi.humans.calibration import calibrate_operator
    from handsdvi.humans.operator import profile_for_user
    from handsdvi.synergy.calibration import save_calibration

    cal_file = tmp_path / "station.calibration.npz"  # made here: the master starts at once
    save_calibration(
        calibrate_operator(profile_for_user("station"), "simplified", "hglove"), cal_file
    )
    ep = f"tcp/127.0.0.1:{free_port}"
    slave = subprocess.Popen(
        _cmd("slave", "--sim", "--listen", ep, "--duration", "14", "--session", "t1", "--json"),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    time.sleep(1.0)
    master = subprocess.Popen(
        _cmd(
            "master",
            "--sim",
            "--connect",
            ep,
            "--duration",
            "30",
            "--session",
            "t1",
            "--operator",
            str(cal_file),
            "--record",
            str(tmp_path / "master.hdrec"),
            "--json",
        ),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    from handsdvi.runtime.record import Channel

    # the master has heard its slave 1.5 s (any load, however long Zenoh takes to connect)
    wait_for_periods(tmp_path / "master.hdrec", 1500, channel=Channel.RX)
    master.kill()  # the operator's machine dies mid-session
    out, err = slave.communicate(timeout=60)
    master.communicate(timeout=10)
    from handsdvi.cli.station import PEER_LOST

    assert slave.returncode == PEER_LOST, err  # killed: it never said goodbye
    assert "slave: the master fell silent at" in err and "without saying goodbye" in err
    res = json.loads(out)
    assert {"steps", "rate_hz", "deadline_miss_ratio", "latency_ms", "loss_ratio",
            "safe_state_events"} <= res.keys()  # fmt: skip
    assert res["received"] > 500  # the master's commands arrived
    assert res["scheduling"]["frozen"] > 0 and res["scheduling"]["policy"] in {"fifo", "normal"}
    evs = res["safe_state_events"]
    assert len(evs) == 1, evs
    (ev,) = evs
    assert "watchdog" in ev["reason"] and ev["reaction_ms"] <= 100.0


@pytest.mark.parametrize(
    ("args", "match"),
    [
        (("slave", "--sim", "--listen", "tcp/10.1.2.3:7447"), "not on loopback"),
        (("slave", "--sim", "--listen", "localhost"), "tcp/HOST:PORT"),
        (("slave", "--listen", "tcp/127.0.0.1:7447"), "--sim"),
        (("master", "--sim", "--connect", "tcp/192.168.0.9:7447"), "--insecure"),
        (("slave", "--sim", "--rt-priority", "150"), "--rt-priority: expected 0"),
        (("master", "--sim", "--passivity", "on"), "--passivity: expected one of tdpa"),
        (("master", "--sim", "--master", "glove"), "--master: expected one of hglove, hexotrac"),
        (("master", "--sim", "--hand", "nope"), "--hand: expected one of softhand, pneumatic"),
    ],
)
def test_refusals(args: tuple[str, ...], match: str) -> None:
    r = subprocess.run(_cmd(*args), capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and match in r.stderr and not r.stdout


def test_passivity_bench_cli(tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from handsdvi.cli.main import app

    r = CliRunner().invoke(
        app, ["station", "passivity", "--round-trip-ms", "200", "--json", "--plot", str(tmp_path)]
    )
    assert r.exit_code == 0, r.output
    out = json.loads(r.output)
    assert Path(out["figure"]).stat().st_size > 10_000
    on, off = out["with_controller"], out["without_controller"]
    assert on["decaying"] and not off["decaying"]
    r = CliRunner().invoke(app, ["station", "passivity", "--loss", "1.5"])
    assert r.exit_code != 0


def test_master_offers_an_explicit_rearm() -> None:
    """Issue 17, item 7: the operator's re-arm (a REARM message) is the master's --rearm."""
    from typer.testing import CliRunner

    from handsdvi.cli.main import app

    r = CliRunner().invoke(app, ["station", "master", "--help"], env={"COLUMNS": "200"})
    assert r.exit_code == 0, r.output
    assert "--rearm" in r.output and "e-stop" in r.output


def test_a_station_that_never_meets_its_peer_fails(tmp_path: Path, free_port: int) -> None:
    """Issue 17, item 8: a slave alone (or a master with a wrong CA) exited 0 with 0 received."""
    from handsdvi.cli.station import NO_PEER

    ep = f"tcp/127.0.0.1:{free_port}"  # nobody connects
    cmd = _cmd("slave", "--sim", "--listen", ep, "--duration", "0.5", "--session", "alone")
    r = subprocess.run([*cmd, "--json"], capture_output=True, text=True, timeout=60)
    assert r.returncode == NO_PEER == 3, r.stderr[-2000:]
    assert json.loads(r.stdout)["received"] == 0  # the report still comes, then the verdict
    assert "expected messages from the master, got none in 0.5 s" in r.stderr
    assert f"listened on {ep}" in r.stderr


def test_rearm_refuses_a_pid_that_is_not_a_running_master(
    capsys: pytest.CaptureFixture[str],
) -> None:
    """`station rearm PID` signals a master station only (issue 17, item 7)."""
    import os

    from handsdvi.cli.main import main

    with pytest.raises(SystemExit) as e:
        main(["station", "rearm", "999999999"])
    assert e.value.code == 2 and "expected the pid of a running master" in capsys.readouterr().err
    if Path("/proc/self/cmdline").exists():
        with pytest.raises(SystemExit) as e:
            main(["station", "rearm", str(os.getpid())])  # pytest itself
        err = capsys.readouterr().err
        assert e.value.code == 2 and "expected the pid of `handsdvi station master`" in err
