from __future__ import annotations

from pathlib import Path

import pytest

from handsdvi._shared import shared_dir


@pytest.fixture(scope="session")
def shared() -> Path:
    """The ../shared reference folder; skips the test when it is absent (a user's clone)."""
    d = shared_dir()
    if d is None:
        pytest.skip("../shared reference data not found (set HANDSDVI_SHARED to its path)")
    return d


@pytest.fixture(scope="session")
def west_hogan(shared: Path) -> Path:
    d = shared / "data" / "west_hogan_2024"
    if not d.is_dir():
        pytest.skip(f"West & Hogan data not found in {d}")
    return d
