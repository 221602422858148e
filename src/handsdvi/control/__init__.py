"""Controllers above the device line: motor loops, observers, identification, safety."""

from __future__ import annotations

from handsdvi.control.contact import ContactDetector, StiffnessEstimate, estimate_grasp_stiffness
from handsdvi.control.disturbance import HandModel, Identification, identify_hand_model
from handsdvi.control.observer import InteractionTorqueObserver
from handsdvi.control.pi import PIPositionController
from handsdvi.control.safety import SafetyState, SafetySupervisor
from handsdvi.control.softhand_loop import SoftHandMotorLoop

__all__ = [
    "ContactDetector",
    "HandModel",
    "Identification",
    "InteractionTorqueObserver",
    "PIPositionController",
    "SafetyState",
    "SafetySupervisor",
    "SoftHandMotorLoop",
    "StiffnessEstimate",
    "estimate_grasp_stiffness",
    "identify_hand_model",
]
