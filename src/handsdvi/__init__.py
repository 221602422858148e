"""handsdvi: device-independent programming and control of robotic hands through synergies."""

from __future__ import annotations

from handsdvi.errors import (
    CalibrationError,
    DataError,
    DeviceError,
    HandsDviError,
    HandsDviWarning,
    ModelError,
    SafetyError,
)

__version__ = "0.1.0"

__all__ = [
    "CalibrationError",
    "DataError",
    "DeviceError",
    "HandsDviError",
    "HandsDviWarning",
    "ModelError",
    "SafetyError",
    "__version__",
]
