"""Validation of scalar parameters at construction (leaf module, importable everywhere).

Constructors and loaders validate once, at the boundary; the hot loop never re-checks.
"""

from __future__ import annotations

import math

from handsdvi.errors import DataError

__all__ = ["check_float"]


def check_float(
    name: str, value: object, *, positive: bool = False, nonnegative: bool = False
) -> float:
    """Return ``value`` as a finite float, or raise a :class:`DataError` naming ``name``.

    Parameters
    ----------
    name : str
        The parameter's name, for the message.
    value : object
        Anything ``float()`` accepts.
    positive, nonnegative : bool
        Also require ``value > 0`` or ``value >= 0``.

    Raises
    ------
    DataError
        Not a real number, non-finite, or out of the required range.
    """
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError) as exc:
        raise DataError(f"{name}: expected a real number, got {value!r}") from exc
    if not math.isfinite(v):
        raise DataError(f"{name}: expected a finite number, got {value!r}")
    if positive and v <= 0:
        raise DataError(f"{name}: expected a value > 0, got {v}; give a physical value")
    if nonnegative and v < 0:
        raise DataError(f"{name}: expected a value >= 0, got {v}; give a physical value")
    return v
