"""The README's two commands on a fresh clone, as a new user runs them (slow: installs a venv)."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_make_demo_and_make_test_on_a_fresh_clone(tmp_path: Path) -> None:
    if not (ROOT / ".git").exists() or shutil.which("git") is None:
        pytest.skip("not a git checkout")
    clone = tmp_path / "handsdvi"
    subprocess.run(["git", "clone", "-q", str(ROOT), str(clone)], check=True)
    env = {k: v for k, v in os.environ.items() if not k.startswith(("VIRTUAL_ENV", "PYTHON"))}
    env["PATH"] = os.pathsep.join(p for p in env["PATH"].split(os.pathsep) if ".venv" not in p)
    shared = ROOT.parent / "shared"
    if shared.is_dir():
        env["HANDSDVI_SHARED"] = str(shared)
    for target in ("demo", "test"):
        r = subprocess.run(
            ["make", target], cwd=clone, env=env, capture_output=True, text=True, timeout=1500
        )
        assert r.returncode == 0, f"make {target} failed:\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}"
    report = clone / "out" / "demo" / "report.json"
    assert report.is_file() and "mean_score" in report.read_text()
