"""Mapping paradigmatic-hand postures and synergies onto robot hands of any kinematics."""

from handsdvi.mapping.auto import SynergyMapping, default_human_postures, robot_synergies
from handsdvi.mapping.base import HUMAN_OPEN, HandMapping, HandPair, make_mapping, mapping_names
from handsdvi.mapping.fingertip import FingertipMapping
from handsdvi.mapping.imported import ActuatedHand
from handsdvi.mapping.joint import JointMapping, auto_table
from handsdvi.mapping.robot import ChainHand, RobotHand
from handsdvi.mapping.virtual_object import VirtualSphereMapping, sphere_matrix

__all__ = [
    "HUMAN_OPEN",
    "ActuatedHand",
    "ChainHand",
    "FingertipMapping",
    "HandMapping",
    "HandPair",
    "JointMapping",
    "RobotHand",
    "SynergyMapping",
    "VirtualSphereMapping",
    "auto_table",
    "default_human_postures",
    "make_mapping",
    "mapping_names",
    "robot_synergies",
    "sphere_matrix",
]
