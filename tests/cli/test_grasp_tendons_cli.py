from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
from typer.testing import CliRunner

from handsdvi.cli.grasp import app


def test_tendons_json_via_the_entry_point() -> None:
    cmd = [
        sys.executable,
        "-m",
        "handsdvi",
        "grasp",
        "tendons",
        "--trajectory",
        "ellipse",
        "--json",
    ]
    r = subprocess.run(cmd, capture_output=True, text=True, check=True, timeout=120)
    doc = json.loads(r.stdout)  # exactly one JSON object on stdout
    assert isinstance(doc, dict)
    T = np.array(doc["tensions"], dtype=float)
    assert T.shape == (100, doc["n_tendons"]) and doc["n_tendons"] == 10
    assert len(doc["tendon_names"]) == 10
    assert doc["all_feasible"] and all(doc["feasible"])
    assert doc["min_tension"] == min(min(row) for row in doc["tensions"])
    assert doc["min_tension"] >= doc["limits"]["tension_min"] - 1e-7
    assert doc["max_tension"] <= doc["limits"]["tension_max"] + 1e-7
    assert doc["max_cone_violation"] <= 1e-6 and doc["equilibrium_residual"] <= 1e-6


def test_tendons_summary_and_plot(tmp_path: Path) -> None:
    png = tmp_path / "tensions.png"
    r = CliRunner().invoke(app, ["tendons", "--trajectory", "rotate", "--plot", str(png)])
    assert r.exit_code == 0, (r.output, r.exception)
    assert "100/100 steps feasible" in r.output and "ADD" in r.output
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(tmp_path.glob(".*.tmp"))  # written atomically, no leftovers


def test_tendons_infeasible_routing_is_reported_in_json() -> None:
    args = ["tendons", "--trajectory", "ellipse", "--routing", "slides8", "--steps", "10", "--json"]
    r = CliRunner().invoke(app, args)
    assert r.exit_code == 0, (r.output, r.exception)
    doc = json.loads(r.stdout)
    assert doc["n_tendons"] == 8 and not doc["all_feasible"]
    assert doc["min_tension"] is None and doc["tensions"][0] == [None] * 8


def test_tendons_bad_trajectory_exits_2() -> None:
    cmd = [sys.executable, "-m", "handsdvi", "grasp", "tendons", "--trajectory", "square"]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "--trajectory" in r.stderr and not r.stdout
