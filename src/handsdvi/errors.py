"""The one exception tree of handsdvi.

Every error the library raises on purpose derives from :class:`HandsDviError`, so that callers can
catch the library's failures apart from programming errors. Messages say what was expected, what
was received, and how to fix it.

This is a leaf module: every sub-package may import it.
"""

from __future__ import annotations

__all__ = [
    "CalibrationError",
    "DataError",
    "DeviceError",
    "HandsDviError",
    "HandsDviWarning",
    "ModelError",
    "SafetyError",
]


class HandsDviError(Exception):
    """Base class of every error raised by handsdvi."""


class DataError(HandsDviError, ValueError):
    """Input data has the wrong shape, type or values (non-finite, too few samples, bad key)."""


class CalibrationError(HandsDviError):
    """A synergy basis or calibration file cannot be used (truncated, corrupt, foreign, newer)."""


class ModelError(HandsDviError):
    """A kinematic or simulation model is inconsistent or lacks something required."""


class DeviceError(HandsDviError):
    """A device adapter cannot be built or has failed."""


class SafetyError(HandsDviError):
    """The safety supervisor refused a command or tripped."""


class HandsDviWarning(UserWarning):
    """Base class of the warnings handsdvi emits (constant columns, dropped rows, ...)."""
