"""The built-in ``dlr-hit-ii``: a DLR/HIT Hand II-like hand (issue 10; seed 000, slide 5).

Seed 000 maps the paradigmatic hand's synergies onto the "DLR/HIT Hand II" (slide 5); this is
a hand of that family, generated as MJCF and imported like any file
(:func:`~handsdvi.devices.hands.load.build_hand` with a hand-file description, so nothing is
guessed). What is taken from the public descriptions of the DLR hands: identical modular
fingers with four joints and three actuated degrees of freedom each (base abduction/adduction
and MCP flexion at one point, PIP flexion) and the distal joint coupled 1:1 to the PIP joint
(a steel coupling in the hand, a MuJoCo joint equality here); an extra actuated joint in the
palm that swings the thumb into opposition; fingers about 1.5 times a human finger; a heavy,
motor-filled structure (about 1.5 kg for the hand).

As the issue asks, the hand has *four* fingers (thumb, index, middle, ring) plus the thumb's
base joint: 17 joints, 13 actuated (position servos added by the importer), 4 coupled. (The
DLR/HIT Hand II itself has five such fingers, 15 actuated joints; DLR Hand II has the four
fingers and the palm joint described here, 13.)

Dimensions chosen (palm frame as the paradigmatic hand's: ``x`` distal, ``y`` radial, ``z``
palmar; right hand)
-----------------------------------------------------------------------------------------------
========================  ===============================================================
palm                      box 100 x 96 x 30 mm (x 0..0.100, y -0.048..0.048), 0.40 kg
finger bases (MCP)        x = 0.108 m, y = +0.033, 0, -0.033 m (index, middle, ring)
finger links              proximal 70 mm, medial 40 mm, distal 30 mm (140 mm: 1.5 times
                          the paradigmatic index finger, 95 mm at hand length 0.19 m);
                          capsule radii 11, 10, 9.5 mm (rounded fingertips)
finger masses             base 60 g, proximal 80 g, medial 40 g, distal 30 g (210 g a finger)
thumb base joint          at (0.030, 0.050, 0) m, axis palm ``+x``, 0..90 deg (0: the thumb
                          in the palm plane, 90: in front of the palm, flexing ulnarly)
thumb                     the same finger on the thumb base, pointing 45 deg radially of ``x``
ranges                    abduction -30..30 deg; MCP -10..90 deg; PIP and DIP 0..100 deg
drive torque limits       3 N m (abduction, MCP, thumb base), 1.5 N m (PIP): MuJoCo
                          ``actuatorfrcrange`` on the joints, about 20 N at a fingertip
                          (the DLR hands' 10-30 N); without them the 30 Hz servos of the
                          grasp suite squeezed with hundreds of newtons and shot objects out
                          of the grasp when they were released
========================  ===============================================================

Joints per finger ``F`` in thumb, index, middle, ring: ``F_abd``, ``F_mcp``, ``F_pip``,
``F_dip`` (``F_dip`` = ``F_pip``), and ``thumb_base`` before the thumb's.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from types import MappingProxyType
from typing import Any

from handsdvi.devices.hands._chain_mjcf import HEADER, Link, axis_quat, chain_xml, fmt, vec

__all__ = ["DLR_HIT_DIMENSIONS", "dlr_hit_mjcf"]

DLR_HIT_DIMENSIONS: Mapping[str, float] = MappingProxyType(
    {
        "proximal": 0.070,
        "medial": 0.040,
        "distal": 0.030,
        "r_proximal": 0.011,
        "r_medial": 0.010,
        "r_distal": 0.0095,
        "knuckle": 0.012,
        "m_base": 0.060,
        "m_proximal": 0.080,
        "m_medial": 0.040,
        "m_distal": 0.030,
        "m_palm": 0.40,
        "m_thumb_base": 0.10,
        "finger_x": 0.108,
        "finger_dy": 0.033,
        "thumb_base_x": 0.030,
        "thumb_base_y": 0.050,
        "thumb_angle": math.radians(45.0),
        "tau_base": 3.0,
        "tau_pip": 1.5,
    }
)
"""The chosen dimensions (m, kg, rad, N m): link lengths, radii, masses, palm layout, torque
limits."""

_FINGERS = ("thumb", "index", "middle", "ring")
_ABD = (-math.radians(30.0), math.radians(30.0))
_MCP = (-math.radians(10.0), math.radians(90.0))
_PIP = (0.0, math.radians(100.0))
_THUMB_BASE = (0.0, math.radians(90.0))
_FLEX = (0.0, -1.0, 0.0)  # flexion axis: positive curls the finger towards its +z (palmar)
_ONE = (1.0, 0.0, 0.0, 0.0)


def _finger(f: str, pos: tuple[float, float, float], quat: tuple[float, ...]) -> str:
    d = DLR_HIT_DIMENSIONS
    q4 = (quat[0], quat[1], quat[2], quat[3])
    links = [
        Link(f"{f}_abd", pos, q4, (0.0, 0.0, 1.0), _ABD, 0.0, d["knuckle"], d["m_base"],
             torque=d["tau_base"]),
        Link(f"{f}_mcp", (0, 0, 0), _ONE, _FLEX, _MCP, d["proximal"], d["r_proximal"],
             d["m_proximal"], torque=d["tau_base"]),
        Link(f"{f}_pip", (d["proximal"], 0, 0), _ONE, _FLEX, _PIP, d["medial"], d["r_medial"],
             d["m_medial"], torque=d["tau_pip"]),
        Link(f"{f}_dip", (d["medial"], 0, 0), _ONE, _FLEX, _PIP, d["distal"], d["r_distal"],
             d["m_distal"]),
    ]  # fmt: skip
    return chain_xml(links, f"{f}_tip", rgba="0.55 0.6 0.7 1")


def dlr_hit_mjcf() -> tuple[str, dict[str, Any]]:
    """The MJCF text of ``dlr-hit-ii`` and its hand-file description (module docstring).

    Returns
    -------
    text : str
        MJCF of the hand (no actuators: the importer adds the servos).
    hand_file : dict
        Hand-file keys (:func:`~handsdvi.devices.hands.handfile.hand_file_from_dict`):
        joint order, fingertip sites, palm, the three 1:1 couplings and the fourth
        (thumb), and ``detect_couplings: false`` (nothing to guess).
    """
    d = DLR_HIT_DIMENSIONS
    x = ['<mujoco model="dlr_hit_ii">', HEADER, "<worldbody>", '<body name="palm">']
    x.append(
        f'<geom name="palm" type="box" pos="0.05 0 0" size="0.05 0.048 0.015" '
        f'mass="{fmt(d["m_palm"])}" rgba="0.45 0.5 0.6 1"/>'
    )
    for i, f in enumerate(_FINGERS[1:]):
        pos = (d["finger_x"], d["finger_dy"] * (1 - i), 0.0)
        x.append(_finger(f, pos, _ONE))
    tau_thumb = (-d["tau_base"], d["tau_base"])
    # the thumb base: a palm joint about the palm's +x that swings the thumb into opposition
    x.append(
        f'<body name="thumb_base_link" pos="{vec((d["thumb_base_x"], d["thumb_base_y"], 0.0))}">'
        f'<joint name="thumb_base" type="hinge" axis="1 0 0" range="{vec(_THUMB_BASE)}" '
        'damping="0.05" armature="1e-4" '
        f'actuatorfrcrange="{vec(tau_thumb)}"/>'
        f'<geom type="box" pos="0 0.006 0" size="0.022 0.012 0.014" '
        f'mass="{fmt(d["m_thumb_base"])}" rgba="0.45 0.5 0.6 1"/>'
    )
    qt = axis_quat((0.0, 0.0, 1.0), d["thumb_angle"])
    x.append(_finger("thumb", (0.0, 0.02, 0.0), tuple(float(v) for v in qt)))
    x.append("</body></body></worldbody><equality>")
    for f in _FINGERS:
        x.append(
            f'<joint joint1="{f}_dip" joint2="{f}_pip" polycoef="0 1 0 0 0" solref="0.005 1"/>'
        )
    x.append("</equality></mujoco>")
    joints = ["thumb_base"] + [f"{f}_{j}" for f in _FINGERS for j in ("abd", "mcp", "pip", "dip")]
    cfg: dict[str, Any] = {
        "name": "dlr-hit-ii",
        "joints": joints,
        "fingers": {f: {"site": f"{f}_tip"} for f in _FINGERS},
        "palm": "palm",
        "detect_couplings": False,
    }
    return "".join(x), cfg
