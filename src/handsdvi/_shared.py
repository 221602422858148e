"""Locate the project's reference folder ``../shared`` (leaf module).

The reference data and hand models live beside the repository, never inside it. The folder is
found from the ``HANDSDVI_SHARED`` environment variable (authoritative when set), else as
``shared/`` next to the repository that holds this package (an editable install), else next to
the current directory.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["shared_dir"]


def shared_dir() -> Path | None:
    """Return the ``shared`` reference folder, or ``None`` when it is absent.

    Returns
    -------
    Path or None
        A directory that contains ``data/`` (and usually ``hands/`` and ``seeds/``).
    """
    env = os.environ.get("HANDSDVI_SHARED")
    if env:  # an explicit setting is authoritative, even when it points at nothing
        return Path(env) if (Path(env) / "data").is_dir() else None
    candidates = []
    here = Path(__file__).resolve()
    # src/handsdvi/_shared.py -> repository root is parents[2]; shared sits beside it.
    if len(here.parents) > 3:
        candidates.append(here.parents[3] / "shared")
    cwd = Path.cwd().resolve()
    candidates += [cwd.parent / "shared", cwd / "shared"]
    for c in candidates:
        if (c / "data").is_dir():
            return c
    return None
