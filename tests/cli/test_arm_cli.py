from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("mujoco")


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "handsdvi", "arm", *args],
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, "MPLBACKEND": "Agg"},
    )


def test_demo_json_contract_and_plot(tmp_path: Path) -> None:
    png = tmp_path / "arm.png"
    r = run("demo", "--hand", "parallel-jaw", "--objects", "2", "--seed", "1", "--json",
            "--plot", str(png))  # fmt: skip
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)  # exactly one JSON object on stdout
    assert isinstance(doc, dict)
    assert isinstance(doc["placed"], int) and isinstance(doc["attempted"], int)
    assert doc["attempted"] == 2 and 0 <= doc["placed"] <= doc["attempted"]
    assert doc["placed"] >= 1
    assert len(doc["objects"]) == 2
    for o in doc["objects"]:
        assert {"name", "shape", "start", "final", "lifted", "placed", "outcome"} <= o.keys()
        assert o["outcome"] in ("placed", "dropped", "missed", "skipped")
        assert len(o["final"]) == 3
    assert doc["placed"] == sum(o["placed"] for o in doc["objects"])
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_bad_hand_name_exits_2_with_the_available_hands() -> None:
    r = run("demo", "--hand", "allegro", "--json")
    assert r.returncode == 2
    assert "allegro" in r.stderr and "parallel-jaw" in r.stderr
    assert not r.stdout


@pytest.mark.parametrize(
    ("args", "match"),
    [(("--objects", "0"), "--objects"), (("--plot", "/nonexistent/dir/a.png"), "--plot")],
    ids=["objects", "plot-dir"],
)
def test_bad_options_exit_2(args: tuple[str, str], match: str) -> None:
    r = run("demo", *args)
    assert r.returncode == 2 and match in r.stderr and not r.stdout
