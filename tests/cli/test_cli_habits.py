"""Issue 22, tried as a new user would: help habits and one error style."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from handsdvi import __version__
from handsdvi.cli._group import PANELS


def run(*args: str | Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "handsdvi", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, "MPLBACKEND": "Agg", "COLUMNS": "200"},
    )


def cli(capsys: pytest.CaptureFixture[str], *args: str | Path) -> tuple[int, str, str]:
    """Run ``handsdvi ARGS`` in this process (as the entry point does): status, stdout, stderr."""
    from handsdvi.cli.main import main

    with pytest.raises(SystemExit) as e:
        main([*map(str, args)])
        raise SystemExit(0)
    out, err = capsys.readouterr()
    return int(e.value.code or 0), out, err


@pytest.fixture(autouse=True)
def _wide(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("COLUMNS", "200")


@pytest.fixture
def csv_file(tmp_path: Path) -> Path:
    p = tmp_path / "postures.csv"
    p.write_text("a,b,c,d\n1,2,3,4\n2,3,4,1\n3,1,2,2\n4,4,1,3\n")
    return p


# ----------------------------------------------------------------------------- help habits
def test_the_entry_point_help_version_and_bare_command() -> None:
    r = run("synergies", "fit", "-h")
    assert r.returncode == 0 and "Usage: handsdvi synergies fit" in r.stdout, r.stderr
    r = run()
    assert r.returncode == 0 and "Usage: handsdvi" in r.stdout and r.stderr == ""
    r = run("--version")
    assert r.returncode == 0 and r.stdout.strip() == __version__


@pytest.mark.parametrize(
    "args",
    [(), ("synergies",), ("synergies", "fit"), ("mapping", "compare"), ("demo",), ("teleop",)],
)
def test_dash_h_is_help_everywhere(
    capsys: pytest.CaptureFixture[str], args: tuple[str, ...]
) -> None:
    code, out, err = cli(capsys, *args, "-h")
    assert code == 0, err
    assert "Usage: handsdvi" in out and "--help" in out and "-h" in out


@pytest.mark.parametrize("args", [(), ("synergies",), ("station",), ("record",)])
def test_a_bare_group_prints_its_help_and_exits_0(
    capsys: pytest.CaptureFixture[str], args: tuple[str, ...]
) -> None:
    code, out, err = cli(capsys, *args)
    assert code == 0, err
    assert "Usage: handsdvi" in out and err == ""


def test_version_command(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = cli(capsys, "version")
    assert code == 0 and out.strip() == __version__


def test_commands_are_grouped_in_the_stated_order(capsys: pytest.CaptureFixture[str]) -> None:
    _, out, _ = cli(capsys, "--help")
    at = [out.index(f"─ {p} ─") for p in PANELS]
    assert at == sorted(at), "panels out of the order of PANELS"
    assert "grouped in this order" in out
    main_job = out[at[0] : at[1]]
    assert "demo" in main_job and "synergies" not in main_job
    assert re.search(r"│ version\s", out[at[-1] :])


@pytest.mark.parametrize(
    "args", [(), ("synergies", "fit"), ("grasp", "analyze"), ("station", "slave"), ("demo",)]
)
def test_flags_show_no_bool_placeholder(
    capsys: pytest.CaptureFixture[str], args: tuple[str, ...]
) -> None:
    code, out, err = cli(capsys, *args, "--help")
    assert code == 0, err
    assert "<bool>" not in out
    assert re.search(r"--help\s+-h\s+Show this message", out), out


def _choices_shown(help_text: str, option: str) -> set[str]:
    m = re.search(re.escape(option) + r"\s+<([^>]+)>", help_text)
    assert m is not None, f"{option}: no placeholder in\n{help_text}"
    return set(m.group(1).split("|"))


def test_choice_options_list_their_choices(capsys: pytest.CaptureFixture[str]) -> None:
    from handsdvi.control.force_laws import law_names
    from handsdvi.devices.registry import MASTERS
    from handsdvi.grasp.tendons import ROUTINGS, TRAJECTORIES
    from handsdvi.runtime.stations import PASSIVITY_MODES
    from handsdvi.studies.grasp_suite import SUITE_MAPPINGS
    from handsdvi.studies.softhand_teleimpedance import MODES
    from handsdvi.studies.teleop_scenarios import SCENARIOS

    cases = [
        (("synergies", "fit"), "--space", {"joint", "cartesian", "actuator"}),
        (("demo",), "--law", set(law_names())),
        (("teleop",), "--law", set(law_names())),
        (("teleop",), "--master", {*MASTERS, "glove:FILE"}),
        (("teleop",), "--scenario", set(SCENARIOS)),
        (("calibrate",), "--master", set(MASTERS)),
        (("station", "master"), "--passivity", set(PASSIVITY_MODES)),
        (("station", "master"), "--law", set(law_names())),
        (("softhand", "teleimpedance"), "--mode", set(MODES)),
        (("grasp", "tendons"), "--trajectory", set(TRAJECTORIES)),
        (("grasp", "tendons"), "--routing", set(ROUTINGS)),
        (("grasp-suite",), "--mapping", {*SUITE_MAPPINGS, "all"}),
        (("arm", "demo"), "--mapping", set(SUITE_MAPPINGS)),
        (("record", "export"), "--to", {"csv", "mat"}),
    ]
    for args, option, expected in cases:
        code, out, err = cli(capsys, *args, "-h")
        assert code == 0, err
        assert _choices_shown(out, option) == expected, (args, option)


# --------------------------------------------------------------------------- one error style
@pytest.mark.parametrize(
    ("args", "start"),
    [
        (("demo", "--law", "spring"), "--law: expected one of brygo, impedance; got 'spring'"),
        (("teleop", "--sim", "--master", "glove"), "--master: expected one of hglove, hexotrac"),
        (("teleop", "--sim", "--hand", "nope"), "--hand: expected one of softhand, pneumatic"),
        (("calibrate", "--user", "x", "--full", "--master", "glove"), "--master: expected one of"),
        (("grasp-suite", "--hand", "three-finger", "--mapping", "x"), "--mapping: expected one of"),
        (("arm", "demo", "--hand", "three-finger", "--mapping", "all"), "--mapping: expected"),
        (("calibrate", "--user", "x"), "--full/--simplified: expected exactly one"),
        (("teleop",), "--sim: expected --sim"),
        (("synergies", "fit", "{csv}", "--space", "wrist"), "--space: expected one of joint"),
        (("synergies", "fit", "{csv}", "--object", "3"), "--object: expected --subject"),
        (("synergies", "fit", "{csv}", "--components", "9"), "--components: expected 1..3"),
        (("synergies", "fit", "{csv}", "--components", "x"), "--components: expected <int>"),
        (("synergies", "fit", "{csv}", "--spac", "joint"), "--spac: expected an option"),
        (("synergies", "fit"), "FILE: expected <path>, got nothing"),
        (("calibrate", "--full"), "--user: expected <str>, got nothing; pass --user <str>"),
    ],
)
def test_errors_name_the_option_as_typed(
    capsys: pytest.CaptureFixture[str], csv_file: Path, args: tuple[str, ...], start: str
) -> None:
    code, out, err = cli(capsys, *(a.format(csv=csv_file) for a in args))
    assert code == 2, (out, err)
    assert err.startswith(f"error: {start}"), err
    assert len(err.strip().splitlines()) == 1, err  # one line, no framed box
    assert "Traceback" not in err and not out


@pytest.mark.parametrize(
    ("args", "fix"),
    [
        (("--key", "x"), "leave out the key (--key)"),
        (("--subject", "2"), "leave out the subject (--subject"),
    ],
)
def test_reader_errors_say_no_internal_names(
    capsys: pytest.CaptureFixture[str], csv_file: Path, args: tuple[str, ...], fix: str
) -> None:
    code, _, err = cli(capsys, "synergies", "fit", csv_file, *args)
    assert code == 2 and fix in err, err
    assert not re.search(r"\b(key|subject|obj)=", err), err


def test_the_cli_starts_without_the_heavy_libraries() -> None:
    """Any command loads what it needs: scipy's optimisers, readers and MuJoCo only on use
    (importing them all made every `handsdvi` call, `station rearm` included, take 2.5 s)."""
    import subprocess
    import sys

    code = (
        "import sys, handsdvi.cli.main; "
        "print(sorted(m for m in ('scipy.optimize', 'scipy.io', 'mujoco', 'zenoh') "
        "if m in sys.modules))"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert r.stdout.strip() == "[]", r.stdout
