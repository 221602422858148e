"""Controllers above the device line: motor loops, observers, identification, safety."""

from __future__ import annotations

from handsdvi.control.contact import ContactDetector, StiffnessEstimate, estimate_grasp_stiffness
from handsdvi.control.disturbance import HandModel, Identification, identify_hand_model
from handsdvi.control.emg import EMGNormaliser, EMGPipeline, OnlineEMGEnvelope
from handsdvi.control.force_laws import BrygoLaw, ForceLaw, ImpedanceLaw, law_names, make_law
from handsdvi.control.observer import InteractionTorqueObserver
from handsdvi.control.pi import PIPositionController
from handsdvi.control.port import SynergyPort
from handsdvi.control.safety import SafetyState, SafetySupervisor
from handsdvi.control.softhand_loop import SoftHandMotorLoop
from handsdvi.control.teleimpedance import (
    ControllerMode,
    TeleimpedanceModel,
    VariableStiffnessController,
    VibrotactileMap,
    identify_teleimpedance,
)

__all__ = [
    "BrygoLaw",
    "ContactDetector",
    "ControllerMode",
    "EMGNormaliser",
    "EMGPipeline",
    "ForceLaw",
    "HandModel",
    "Identification",
    "ImpedanceLaw",
    "InteractionTorqueObserver",
    "OnlineEMGEnvelope",
    "PIPositionController",
    "SafetyState",
    "SafetySupervisor",
    "SoftHandMotorLoop",
    "StiffnessEstimate",
    "SynergyPort",
    "TeleimpedanceModel",
    "VariableStiffnessController",
    "VibrotactileMap",
    "estimate_grasp_stiffness",
    "identify_hand_model",
    "identify_teleimpedance",
    "law_names",
    "make_law",
]
