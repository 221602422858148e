from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("mujoco")

from softhand_helpers import free_closure

from handsdvi.devices.softhand.mujoco.model import SoftHandParams


@pytest.fixture(scope="session")
def default_closure() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Slow free closure of the default hand: (tau, theta, q) per 1 ms step."""
    return free_closure(SoftHandParams())
