"""The Pisa/IIT SoftHand: one motor, one tendon, 19 elastic joints (seed 004 §II)."""

from __future__ import annotations

from handsdvi.devices.softhand.motor import MotorParams, SensorModel
from handsdvi.devices.softhand.slave import SoftHandBackend, SoftHandMeasurement, SoftHandSlave
from handsdvi.devices.softhand.velocity import SlopeVelocityEstimator

__all__ = [
    "MotorParams",
    "SensorModel",
    "SlopeVelocityEstimator",
    "SoftHandBackend",
    "SoftHandMeasurement",
    "SoftHandSlave",
]
