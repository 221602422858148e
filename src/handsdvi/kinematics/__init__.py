"""Kinematics: serial chains of revolute joints and the paradigmatic human hand (numpy only).

* :mod:`~handsdvi.kinematics.chain` -- :class:`SerialChain`, URDF-like forward kinematics and
  the analytic position Jacobian; :class:`ChainStack`, equal-length chains in one pass.
* :mod:`~handsdvi.kinematics.paradigmatic` -- :class:`ParadigmaticHand`, the 20- and 15-DoF
  human hand scaled by its hand length (palm frame and conventions documented there).
* :mod:`~handsdvi.kinematics.cyberglove` -- the map from the 23 CyberGlove joints of West &
  Hogan (2024) onto the 20-DoF hand.
"""

from __future__ import annotations

from handsdvi.kinematics.chain import ChainStack, SerialChain, rot_x, rot_y, rot_z, transform
from handsdvi.kinematics.cyberglove import (
    CYBERGLOVE_DROPPED,
    CYBERGLOVE_JOINTS,
    CYBERGLOVE_OFFSET,
    CYBERGLOVE_SOURCE,
    CYBERGLOVE_TO_PARADIGMATIC,
    cyberglove_to_paradigmatic,
)
from handsdvi.kinematics.paradigmatic import (
    BUCHHOLZ_RATIOS,
    DIP_PIP_RATIO,
    FINGER_NAMES,
    HAND_LENGTH_RANGE,
    JOINT_NAMES_15,
    JOINT_NAMES_20,
    ParadigmaticHand,
)

__all__ = [
    "BUCHHOLZ_RATIOS",
    "CYBERGLOVE_DROPPED",
    "CYBERGLOVE_JOINTS",
    "CYBERGLOVE_OFFSET",
    "CYBERGLOVE_SOURCE",
    "CYBERGLOVE_TO_PARADIGMATIC",
    "DIP_PIP_RATIO",
    "FINGER_NAMES",
    "HAND_LENGTH_RANGE",
    "JOINT_NAMES_15",
    "JOINT_NAMES_20",
    "ChainStack",
    "ParadigmaticHand",
    "SerialChain",
    "cyberglove_to_paradigmatic",
    "rot_x",
    "rot_y",
    "rot_z",
    "transform",
]
