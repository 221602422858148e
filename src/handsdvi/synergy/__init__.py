"""Postural synergies: the basis, its file format, and operator calibration of the port."""

from __future__ import annotations

from handsdvi.synergy.basis import Space, SynergyBasis
from handsdvi.synergy.calibration import (
    Calibration,
    calibrate_full,
    calibrate_simplified,
    load_calibration,
    save_calibration,
    setpoint_database,
)
from handsdvi.synergy.fileformat import FORMAT_NAME, FORMAT_VERSION, load_basis, save_basis

__all__ = [
    "FORMAT_NAME",
    "FORMAT_VERSION",
    "Calibration",
    "Space",
    "SynergyBasis",
    "calibrate_full",
    "calibrate_simplified",
    "load_basis",
    "load_calibration",
    "save_basis",
    "save_calibration",
    "setpoint_database",
]
