"""``handsdvi calibrate``, ``handsdvi teleop`` and the main job ``handsdvi demo`` (issue 5)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("mujoco")


def run(*args: str, timeout: float = 600) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "handsdvi", *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        env={**os.environ, "MPLBACKEND": "Agg"},
    )


def test_calibrate_writes_a_versioned_file(tmp_path: Path) -> None:
    r = run("calibrate", "--user", "erin", "--simplified", "--out", str(tmp_path), "--json")
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    path = Path(doc["path"])
    assert path.is_file() and path.parent == tmp_path and doc["procedure"] == "simplified"
    from handsdvi.synergy.calibration import load_calibration

    assert load_calibration(path).user == "erin"
    r = run("teleop", "--sim", "--scenario", "deviate", "--operator", str(path), "--json")
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["summary"]["user"] == "erin" and doc["summary"]["runs"]["deviate"]
    assert 0 < len(doc["steps"]) <= 2000
    assert (doc["summary"]["hand"], doc["summary"]["synergies"]) == ("softhand", 1)
    step = doc["steps"][-1]
    assert len(step["sigma_s"]) == len(step["z_int"]) == 1 and step["z_int"][0] == step["tau_int"]


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (("calibrate", "--user", "x"), "--full/--simplified: expected exactly one"),
        (("calibrate", "--user", "x", "--full", "--simplified"), "exactly one"),
        (("calibrate", "--user", "x", "--simplified", "--master", "glove"), "--master: expected"),
        (("teleop", "--scenario", "balls"), "--sim"),
        (("teleop", "--sim", "--law", "spring"), "--law"),
        (("teleop", "--sim", "--scenario", "juggle"), "--scenario"),
        (("teleop", "--sim", "--operator", "nowhere.npz"), "handsdvi calibrate --user"),
        (("demo", "--law", "spring"), "--law"),
        (("demo", "--hand", "no-such-hand"), "--hand: expected one of softhand, pneumatic"),
        (("demo", "--hand", "pneumatic"), "--hand pneumatic: the benchmark needs a hand that"),
        (("teleop", "--sim", "--haptic-rate", "300"), "--haptic-rate"),
        (("teleop", "--sim", "--hand", "no-such-hand"), "--hand: expected one of softhand"),
        (("teleop", "--sim", "--master", "glove"), "--master: expected one of hglove, hexotrac, "),
    ],
)
def test_bad_usage_exits_2_with_a_hint(args: tuple[str, ...], needle: str) -> None:
    r = run(*args, timeout=120)
    assert r.returncode == 2, (r.stdout, r.stderr)
    assert needle in r.stderr and not r.stdout


def test_teleop_plots(tmp_path: Path) -> None:
    r = run("teleop", "--sim", "--scenario", "balls", "--law", "brygo", "--plot", str(tmp_path))
    assert r.returncode == 0, r.stderr
    for name in ("balls_sigma.png", "balls_forces.png"):
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_main_job_demo(tmp_path: Path) -> None:
    """The main job: calibrate, run the benchmark teleoperated, report (issue 5, item 8)."""
    r = run("demo", "--out", str(tmp_path), "--json")
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    scores = doc["scores"]
    assert len(scores) == 8 and all(len(v) == 10 for v in scores.values())
    assert doc["mean_score"] >= 0.9 and doc["hand"] == "softhand", scores
    for name, v in scores.items():
        assert sum(1 for s in v if s == 1.0) >= 8, (name, v)
    report = json.loads((tmp_path / "demo" / "report.json").read_text())
    assert report["mean_score"] == doc["mean_score"]
    for name in ("sigma.png", "forces.png", "scores.png"):
        assert (tmp_path / "demo" / name).read_bytes()[:4] == b"\x89PNG"


def test_teleop_on_an_imported_hand_json() -> None:
    """Issue 18's interface: ``--hand NAME``; summary.hand, summary.synergies, per-step k lists
    (the balls on imported hands: tests/teleop/test_balls_imported.py)."""
    r = run("teleop", "--sim", "--hand", "allegro-right", "--scenario", "deviate", "--json")
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    s = doc["summary"]
    assert (s["hand"], s["synergies"]) == ("allegro-right", 1)
    assert s["runs"]["deviate"]["deviation_peak"] > 0
    step = doc["steps"][-1]
    assert len(step["sigma_s"]) == len(step["z_int"]) == 1


@pytest.mark.slow
def test_main_job_demo_on_an_imported_hand(tmp_path: Path) -> None:
    r = run("demo", "--hand", "allegro-right", "--trials", "2", "--out", str(tmp_path), "--json")
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["hand"] == "allegro-right" and len(doc["scores"]) == 8
    assert all(len(v) == 2 for v in doc["scores"].values()) and doc["mean_score"] >= 0.8
    assert (tmp_path / "demo" / "scores.png").read_bytes()[:4] == b"\x89PNG"
