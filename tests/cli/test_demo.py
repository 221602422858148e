from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

from handsdvi.cli.demo import FINGERS, closing_direction
from handsdvi.kinematics import ParadigmaticHand
from handsdvi.synergy import load_basis


def run_demo(out: Path, shared: str | None) -> dict[str, object]:
    env = {**os.environ, "MPLBACKEND": "Agg"}
    if shared is not None:
        env["HANDSDVI_SHARED"] = shared
    r = subprocess.run(
        [sys.executable, "-m", "handsdvi", "synergies", "demo", "--out", str(out), "--json"],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert isinstance(doc, dict)
    return doc


def _closing_increases_sigma1(out: Path) -> None:
    hand = ParadigmaticHand()
    cart = load_basis(out / "cartesian.npz")
    assert cart.space == "cartesian" and cart.n_dims == 9
    q_half = np.clip(0.5 * closing_direction(hand), hand.limits[:, 0], hand.limits[:, 1])
    s_open = cart.project(hand.fingertip_vector(np.zeros(20), fingers=FINGERS))[0]
    s_half = cart.project(hand.fingertip_vector(q_half, fingers=FINGERS))[0]
    assert s_half > s_open


def test_demo_without_shared_uses_synthetic_postures(tmp_path: Path) -> None:
    doc = run_demo(tmp_path / "out", shared=str(tmp_path / "nowhere"))
    assert doc["shared"] is False
    assert (tmp_path / "out" / "synthetic_joint.png").is_file()
    _closing_increases_sigma1(tmp_path / "out")


def test_demo_on_real_data(shared: Path, tmp_path: Path) -> None:
    doc = run_demo(tmp_path / "out", shared=str(shared))
    assert doc["shared"] is True
    assert float(doc["west_hogan_max_vaf_error"]) < 1e-4  # type: ignore[arg-type]
    assert float(doc["west_hogan_min_cos"]) > 0.999  # type: ignore[arg-type]
    lo, hi = doc["syngrasp_column_norms"]  # type: ignore[misc]
    assert 0.95 < lo < hi < 1.28
    for name in (
        "west_hogan_s1_joint.npz",
        "west_hogan_s1_joint.png",
        "cartesian.png",
        "syngrasp.png",
    ):
        assert (tmp_path / "out" / name).is_file()
    _closing_increases_sigma1(tmp_path / "out")
    # the joint basis is oriented too: flexing the glove's MCP/PIP/DIP joints increases sigma_1
    from handsdvi.kinematics import CYBERGLOVE_TO_PARADIGMATIC

    joint = load_basis(tmp_path / "out" / "west_hogan_s1_joint.npz")
    d = CYBERGLOVE_TO_PARADIGMATIC.T @ closing_direction(ParadigmaticHand())
    assert joint.project_velocity(d)[0] > 0
