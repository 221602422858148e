from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

pytest.importorskip("mujoco")


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "handsdvi", "softhand", *args],
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, "MPLBACKEND": "Agg"},
    )


def test_observe_json_contract(tmp_path: object) -> None:
    r = run("observe", "--scenario", "stiff-object", "--filter", "fir", "--json")
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    for key in (
        "t",
        "tau_int_est",
        "tau_int_true",
        "contact_true",
        "nrmse_contact",
        "free_motion_peak_ratio",
    ):
        assert key in doc, key
    n = len(doc["t"])
    assert n == len(doc["tau_int_est"]) == len(doc["tau_int_true"]) == len(doc["contact_true"])
    assert all(isinstance(c, bool) for c in doc["contact_true"][:10])
    assert doc["nrmse_contact"] <= 0.10


def test_identify_and_classify_json() -> None:
    r = run("identify", "--json")
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert set(doc["identified"]) == set(doc["true"])
    r = run("classify", "--json")
    assert r.returncode == 0, r.stderr
    objs = json.loads(r.stdout)["objects"]
    assert len(objs) >= 6
    for o in objs:
        assert {"stiffness_est", "stiffness_true", "label_est", "label_true"} <= o.keys()
        assert o["label_est"] in ("stiff", "compliant")


def test_observe_plot_and_bad_options(tmp_path: object) -> None:
    from pathlib import Path

    png = Path(str(tmp_path)) / "obs.png"
    r = run("observe", "--scenario", "no-object", "--plot", str(png))
    assert r.returncode == 0, r.stderr
    assert png.read_bytes()[:4] == b"\x89PNG"
    r = run("observe", "--filter", "kalman")
    assert r.returncode == 2 and "--filter" in r.stderr


def test_teleimpedance_json_contract() -> None:
    r = run("teleimpedance", "--scenario", "mug", "--mode", "compliant", "--json")
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["lifted"] is False and doc["slip"] is True
    assert doc["peak_interaction_torque"] > 0


@pytest.mark.parametrize(
    "args", [("--scenario", "cup"), ("--mode", "floppy")], ids=["scenario", "mode"]
)
def test_teleimpedance_bad_options_exit_2(args: tuple[str, str]) -> None:
    r = run("teleimpedance", *args)
    assert r.returncode == 2 and args[0] in r.stderr and not r.stdout
