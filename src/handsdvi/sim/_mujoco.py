"""The one place that imports MuJoCo, lazily, with an install hint when it is missing.

``handsdvi.sim`` imports without MuJoCo (its parameter and object values are plain Python);
only building a simulation calls :func:`require_mujoco`.
"""

from __future__ import annotations

import importlib
from types import ModuleType

from handsdvi.errors import ModelError

__all__ = ["require_mujoco"]


def require_mujoco() -> ModuleType:
    """Import and return the ``mujoco`` module.

    Returns
    -------
    module
        The imported ``mujoco`` package.

    Raises
    ------
    ModelError
        MuJoCo is not installed (the hint names the install command).
    """
    try:
        return importlib.import_module("mujoco")
    except ImportError as e:
        raise ModelError(
            "the SoftHand simulation needs MuJoCo, which is not installed "
            f"({e}); install it with `pip install mujoco` (or `pip install handsdvi[sim]`)"
        ) from e
