"""The built-in ``first-hand``: "THE First Hand" of seed 000 (slides 5, 34-36; issue 10).

Seed 000 presents the UNIPI "First Hand" as a 16-DoF, five-fingered, human-sized, tendon-driven
hand whose kinematic model "is very similar to the paradigmatic hand model" (slide 35), with
one rotational spring per joint so that one tendon per degree of freedom suffices, and
(slide 36): the middle finger has no abduction; the thumb's and the little finger's abductions
are controlled independently; a finger's proximal phalanx is controlled independently of its
intermediate and distal phalanges, which move together; the thumb's phalanges are controlled
independently; two rotational joints close the palm on itself.

The model here is the paradigmatic hand (:class:`~handsdvi.kinematics.ParadigmaticHand`,
hand length 0.20 m: every joint origin and axis of its chains) with those changes:

* no ``M_ABD`` (the middle finger's base has only its flexion);
* ``F_DIP`` coupled to ``F_PIP`` for F in I, M, R, L, ``DIP = (2/3) PIP`` (the paradigmatic
  ratio, :data:`~handsdvi.kinematics.paradigmatic.DIP_PIP_RATIO`; a MuJoCo joint equality):
  the free-motion ratio of one tendon over both joints with pulley radii 3 : 2;
* two palm joints: ``palm_thenar``, the paradigmatic thumb rotation ``T_ROT`` (palm ``+x`` axis
  through the thumb's CMC), carrying the thenar part and the thumb, and ``palm_hypothenar``,
  between the middle and ring metacarpals (axis along the ring metacarpal, 3 deg ulnar of
  ``x``, through ``(0.072, -0.0275, 0) L``), carrying ring and little; positive closes the palm
  (range 0..30 deg);
* a torsion spring (``stiffness``, rest angle 0: the open, flat hand) on every joint: 0.03 N m/rad
  on the flexions and the palm, 0.015 N m/rad on the abductions; the tendon that works against
  it is modelled as the position servo the importer adds per actuated DoF (what every handsdvi
  tool drives, and the "servo controlled" of slide 35); the spring takes a share
  ``k / (k + kp)`` of a servo's deflection from rest as steady error: under 1 % at the grasp
  suite's 30 Hz servos, 1-7 % at the importer's 10 Hz ones.

Joints (20): ``palm_thenar, T_ABD, T_MCP, T_IP``, ``I_ABD, I_MCP, I_PIP, I_DIP``,
``M_MCP, M_PIP, M_DIP``, ``palm_hypothenar``, ``R_ABD, R_MCP, R_PIP, R_DIP``,
``L_ABD, L_MCP, L_PIP, L_DIP``; 16 actuated, the slides' 16 DoF (the four DIPs follow):
palm 2, thumb 3, index 3, middle 2, ring 3, little 3. Ranges as the paradigmatic hand's
(``palm_thenar`` = ``T_ROT``: -20..100 deg).

Dimensions chosen: hand length 0.20 m (segments by the Buchholz ratios of the paradigmatic
hand: index 53, 29, 19 mm proximal, middle, distal; thumb metacarpal 50, proximal 39, distal
32 mm); phalanx capsules of radius 9 mm (thumb 10 mm), fingertip pads 9 mm; palm 0.30 kg
(central) + 0.10 kg (hypothenar) + 0.04 kg (thenar); phalanges 30, 20, 12 g (proximal, middle,
distal), knuckles 15 g.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from types import MappingProxyType
from typing import Any

import numpy as np

from handsdvi.devices.hands._chain_mjcf import HEADER, Link, chain_xml, fmt, mat_quat, vec

__all__ = ["FIRST_HAND_LENGTH", "FIRST_HAND_SPRINGS", "first_hand_mjcf"]

FIRST_HAND_LENGTH = 0.20
"""Hand length (m) of the paradigmatic hand the First Hand is built on."""

FIRST_HAND_SPRINGS: Mapping[str, float] = MappingProxyType(
    {"flexion": 0.03, "abduction": 0.015, "palm": 0.03}
)
"""Torsion-spring stiffness per joint kind (N m/rad), rest angle 0 (module docstring)."""

_HYPO_POINT = (0.072, -0.0275, 0.0)  # units of hand length
_HYPO_FAN_DEG = -3.0
_HYPO_RANGE = (0.0, math.radians(30.0))
_PALM_THENAR = "palm_thenar"
_PALM_HYPO = "palm_hypothenar"
_R_FINGER, _R_THUMB, _PAD = 0.009, 0.010, 0.009
_MASSES = (0.030, 0.020, 0.012)  # proximal, middle, distal phalanx (kg)
_M_KNUCKLE, _M_THENAR = 0.015, 0.04


def _spring(joint: str) -> float:
    if joint in (_PALM_THENAR, _PALM_HYPO):
        return FIRST_HAND_SPRINGS["palm"]
    return FIRST_HAND_SPRINGS["abduction" if joint.endswith("_ABD") else "flexion"]


def _links(finger: str, shift: np.ndarray) -> list[Link]:
    from handsdvi.kinematics import ParadigmaticHand

    hand = ParadigmaticHand(hand_length=FIRST_HAND_LENGTH)
    chain = hand.chains[finger]
    lim = hand.limits
    names = list(hand.joint_names)
    n = chain.n_joints
    links: list[Link] = []
    phalanx = 0
    for i in range(n):
        j = chain.joint_names[i]
        if j == "M_ABD":
            continue  # seed 000 slide 36: the middle finger has no abduction
        T0 = chain.origins[i]
        if j == "M_MCP":  # the abduction it followed is gone: take on its placement
            T0 = chain.origins[0] @ T0
        end = chain.origins[i + 1][:3, 3] if i + 1 < n else np.asarray(chain.tip)
        length = float(np.linalg.norm(end))
        pos = T0[:3, 3] - (shift if i == 0 or j == "M_MCP" else 0.0)
        rad = _R_THUMB if finger == "thumb" else _R_FINGER
        if length > 1e-9:
            mass = _MASSES[min(phalanx, 2)] * (1.3 if finger == "thumb" else 1.0)
            phalanx += 1
        else:
            mass = _M_THENAR if j == "T_ROT" else _M_KNUCKLE
        name = _PALM_THENAR if j == "T_ROT" else j
        q = mat_quat(T0[:3, :3])
        links.append(
            Link(
                name,
                (float(pos[0]), float(pos[1]), float(pos[2])),
                (float(q[0]), float(q[1]), float(q[2]), float(q[3])),
                (float(chain.axes[i][0]), float(chain.axes[i][1]), float(chain.axes[i][2])),
                (float(lim[names.index(j)][0]), float(lim[names.index(j)][1])),
                length,
                rad,
                mass,
                stiffness=_spring(name),
            )
        )
    return links


def first_hand_mjcf() -> tuple[str, dict[str, Any]]:
    """The MJCF text of ``first-hand`` and its hand-file description (module docstring).

    Returns
    -------
    text : str
        MJCF of the hand (no actuators: the importer adds one servo per actuated DoF).
    hand_file : dict
        Hand-file keys: joint order, fingertip sites, palm, ``detect_couplings: false``.
    """
    L = FIRST_HAND_LENGTH
    hypo = np.multiply(_HYPO_POINT, L)
    zero = np.zeros(3)
    x = ['<mujoco model="first_hand">', HEADER, "<worldbody>", '<body name="palm">']
    # central palm: from the thumb side to the hypothenar hinge line
    y0, y1 = hypo[1], 0.16 * L
    x.append(
        f'<geom name="palm" type="box" pos="{vec((0.22 * L, 0.5 * (y0 + y1), 0.0))}" '
        f'size="{vec((0.20 * L, 0.5 * (y1 - y0), 0.055 * L))}" mass="0.30" '
        'rgba="0.75 0.75 0.8 1"/>'
    )
    grey = "0.85 0.85 0.88 1"
    x.append(chain_xml(_links("thumb", zero), "thumb_tip", pad=_PAD, rgba=grey))
    for f in ("index", "middle"):
        x.append(chain_xml(_links(f, zero), f"{f}_tip", pad=_PAD, rgba=grey))
    fan = math.radians(_HYPO_FAN_DEG)
    axis = (-math.cos(fan), -math.sin(fan), 0.0)  # positive brings ring and little palmar
    x.append(
        f'<body name="{_PALM_HYPO}_link" pos="{vec(hypo)}">'
        f'<joint name="{_PALM_HYPO}" type="hinge" axis="{vec(axis)}" range="{vec(_HYPO_RANGE)}" '
        f'damping="0.02" armature="1e-4" stiffness="{fmt(FIRST_HAND_SPRINGS["palm"])}" '
        'springref="0"/>'
        f'<geom type="box" pos="{vec((0.16 * L, -0.095 * L, 0.0))}" '
        f'size="{vec((0.16 * L, 0.095 * L, 0.05 * L))}" mass="0.10" rgba="0.75 0.75 0.8 1"/>'
    )
    for f in ("ring", "little"):
        x.append(chain_xml(_links(f, hypo), f"{f}_tip", pad=_PAD, rgba=grey))
    x.append("</body></body></worldbody><equality>")
    from handsdvi.kinematics.paradigmatic import DIP_PIP_RATIO

    ratio = DIP_PIP_RATIO
    for f in "IMRL":
        x.append(
            f'<joint joint1="{f}_DIP" joint2="{f}_PIP" polycoef="0 {fmt(ratio)} 0 0 0" '
            'solref="0.005 1"/>'
        )
    x.append("</equality></mujoco>")
    joints = [_PALM_THENAR, "T_ABD", "T_MCP", "T_IP", "I_ABD", "I_MCP", "I_PIP", "I_DIP"]
    joints += ["M_MCP", "M_PIP", "M_DIP", _PALM_HYPO]
    joints += [f"{f}_{j}" for f in "RL" for j in ("ABD", "MCP", "PIP", "DIP")]
    cfg: dict[str, Any] = {
        "name": "first-hand",
        "joints": joints,
        "fingers": {
            f: {"site": f"{f}_tip"} for f in ("thumb", "index", "middle", "ring", "little")
        },
        "palm": "palm",
        "detect_couplings": False,
    }
    return "".join(x), cfg
