"""Hand import: any robot hand from its URDF or MJCF file, through MuJoCo (issue 6, item 1).

Seed 000's device independence starts here: a hand handsdvi has never seen becomes an
:class:`ImportedHand` (joints, limits, the coupling ``q = C a + d``, fingertips, palm, fingertip
kinematics) from its model file alone, with an optional YAML hand file for what the file cannot
say. Every guess the loader makes is listed in :attr:`ImportedHand.warnings`.

* :mod:`~handsdvi.devices.hands.model` -- :class:`ImportedHand`, :class:`Coupling`.
* :mod:`~handsdvi.devices.hands.load` -- :func:`load_hand` (URDF, MJCF) and the import steps.
* :mod:`~handsdvi.devices.hands.builtins` -- :func:`builtin_hand` (paradigmatic, parallel-jaw,
  three-finger, softhand), :func:`hand_names`, :func:`open_hand` (name or path).
* :mod:`~handsdvi.devices.hands.handfile` -- the YAML hand file.
* :mod:`~handsdvi.devices.hands.couplings`, :mod:`~handsdvi.devices.hands.coupling_guesses`,
  :mod:`~handsdvi.devices.hands.fingertips`, :mod:`~handsdvi.devices.hands.fingers`,
  :mod:`~handsdvi.devices.hands.augment`, :mod:`~handsdvi.devices.hands.modelfile` -- the rules.

MuJoCo is imported only when a hand is loaded.
"""

from __future__ import annotations

from handsdvi.devices.hands.builtins import (
    BUILTIN_HANDS,
    SHARED_HANDS,
    builtin_hand,
    hand_names,
    open_hand,
    shared_hand_path,
)
from handsdvi.devices.hands.handfile import (
    CouplingSpec,
    FingerSpec,
    HandFile,
    hand_file_from_dict,
    read_hand_file,
)
from handsdvi.devices.hands.load import load_hand
from handsdvi.devices.hands.model import HUMAN_FINGERS, Coupling, ImportedHand

__all__ = [
    "BUILTIN_HANDS",
    "HUMAN_FINGERS",
    "SHARED_HANDS",
    "Coupling",
    "CouplingSpec",
    "FingerSpec",
    "HandFile",
    "ImportedHand",
    "builtin_hand",
    "hand_file_from_dict",
    "hand_names",
    "load_hand",
    "open_hand",
    "read_hand_file",
    "shared_hand_path",
]
