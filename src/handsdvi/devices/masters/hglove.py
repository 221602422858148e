"""The Haption HGlove: a 3-finger hand exoskeleton, 3 joints per finger, 2 of them motorised.

Seed 002 §I-D: one serial manipulator each for the thumb, the index and the middle finger;
per finger, joint 1 is the ab/adduction (ulnar deviation) articulation, sensed only, and joints
2 and 3 follow the phalanges, sensed and driven by DC motors, so that force feedback is
complete in the finger's plane of flexion and absent in ab/adduction. Each finger has its own
base frame (seed 002 App. C; there the index and middle fingers are identical and the thumb
has its own offsets), and the device fits users of any hand size.

The dimensions below are not Haption's (the seed measured its own and gives none); they are
chosen here so that the fingertip workspace covers a human index of 8.3-9.9 cm and middle
finger of 9.3-11 cm (the users of seed 001 §6), which the tests check by inverse kinematics.

Operator frame
--------------
Attached to the glove's mounting plate on the back of the hand (right hand): origin on the
dorsal skin over the middle of the metacarpals, about 4.5 cm proximal of the knuckles of a
mid-size hand; ``x`` distal along the middle finger's metacarpal, ``y`` radial (towards the
thumb), ``z`` dorsal (out of the back of the hand). Palm down, ``z`` points up.

Finger chain (each finger, in its own base frame)
-------------------------------------------------
The finger's base frame is placed in the operator frame by ``base_position`` and the rotation
``rot_z(base_yaw) @ rot_x(base_roll)``; in it ``x`` points along the finger, ``z`` away from
its nail side (dorsal). Then:

====  ===========  ==========  ======================================  =========
 #    name         axis        origin (in the previous joint's frame)  actuated
====  ===========  ==========  ======================================  =========
 1    ``abd``      ``z``       base origin                             no
 2    ``flex1``    ``y``       ``(l0, 0, 0)``                          yes
 3    ``flex2``    ``y``       ``(l1, 0, 0)``                          yes
 tip  (thimble)                ``(l2, 0, -thimble_depth)``
====  ===========  ==========  ======================================  =========

Positive flexion turns ``x`` towards ``-z`` (towards the palm); positive ab/adduction turns
the finger towards ``+y`` of its base (radially, for index and middle). The links run above
the finger (dorsal), the thimble sits on the finger pad's far side, and the tip point is the
centre of the distal phalanx inside the thimble.

Default dimensions (m)
----------------------
=======  ========================  ==========  ==========  =====  =====  =====  =====
finger   base_position             base_yaw    base_roll   l0     l1     l2     depth
=======  ========================  ==========  ==========  =====  =====  =====  =====
thumb    (-0.005, 0.040, 0.010)    40 deg      -60 deg     0.012  0.055  0.055  0.010
index    (0.015, 0.020, 0.020)     0           0           0.012  0.070  0.080  0.010
middle   (0.015, 0.000, 0.020)     0           0           0.012  0.070  0.080  0.010
=======  ========================  ==========  ==========  =====  =====  =====  =====

The index and middle bases sit 3 cm proximal and 3.2 cm dorsal of the centre of the MCP joint
of a mid-size hand (:data:`MCP_FROM_BASE`): far enough back that a curled fingertip never
passes under the ab/adduction axis (a singularity of the yaw), with links long enough (reach
0.012 + 0.070 + 0.081 m) for a straight 11 cm middle finger pointing down. Joint ranges (all
fingers): ``abd`` -30..30 deg, ``flex1`` -60..110 deg, ``flex2`` 0..150 deg.

Actuation and sensing
---------------------
* Torque limits (continuous, at the joints): 0.25 N m on ``flex1``, 0.15 N m on ``flex2``,
  the class of small geared DC motors that Haption-type gloves carry (a few newtons at the
  fingertip). These are our assumptions, not Haption's data sheet.
* No torque sensor: the motors are current driven, so the applied torque is the commanded
  one (:attr:`HGlove.motor_torques` after :meth:`HGlove.step`).
* Encoders on all 9 joints, 0.01 deg (1.745e-4 rad) per count at the joint (assumption).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handsdvi._checks import check_float
from handsdvi.devices.masters.base import ExoskeletonMaster, check_vector
from handsdvi.errors import DataError
from handsdvi.kinematics.chain import SerialChain, rot_x, rot_z, transform

__all__ = ["MCP_FROM_BASE", "HGlove", "HGloveFinger", "HGloveParams"]

FloatArray = NDArray[np.float64]

MCP_FROM_BASE = (0.030, 0.0, -0.032)
"""Centre of the MCP joint of a mid-size hand in the index / middle finger base frame (m)."""

_JOINTS = ("abd", "flex1", "flex2")
_ACTUATED = (False, True, True)


@dataclass(frozen=True)
class HGloveFinger:
    """Geometry of one HGlove finger (see the module docstring for the chain).

    Parameters
    ----------
    name : str
        Finger name (``"thumb"``, ``"index"``, ``"middle"``).
    base_position : tuple of 3 floats
        Origin of the finger's base frame in the operator frame (m).
    base_yaw, base_roll : float
        Orientation of the base frame, ``rot_z(base_yaw) @ rot_x(base_roll)`` (rad).
    l0 : float
        Ab/adduction axis to the first flexion axis (m), >= 0.
    l1, l2 : float
        First and second flexion links (m), > 0.
    thimble_depth : float
        Fingertip centre below the end of the last link (m), >= 0.

    Raises
    ------
    DataError
        A non-finite value or a negative (zero for ``l1``, ``l2``) length.
    """

    name: str
    base_position: tuple[float, float, float]
    base_yaw: float = 0.0
    base_roll: float = 0.0
    l0: float = 0.012
    l1: float = 0.070
    l2: float = 0.080
    thimble_depth: float = 0.010

    def __post_init__(self) -> None:
        check_vector(f"{self.name}.base_position", self.base_position, 3, "x, y, z (m)")
        check_float(f"{self.name}.base_yaw", self.base_yaw)
        check_float(f"{self.name}.base_roll", self.base_roll)
        check_float(f"{self.name}.l0", self.l0, nonnegative=True)
        check_float(f"{self.name}.l1", self.l1, positive=True)
        check_float(f"{self.name}.l2", self.l2, positive=True)
        check_float(f"{self.name}.thimble_depth", self.thimble_depth, nonnegative=True)

    def base_transform(self) -> FloatArray:
        """The finger's base frame in the operator frame, shape (4, 4) (m)."""
        R = rot_z(self.base_yaw) @ rot_x(self.base_roll)
        return transform(R, self.base_position)

    def chain(self) -> SerialChain:
        """The finger as a 3-joint chain from the operator frame to the fingertip."""
        origins = [
            self.base_transform(),
            transform(translation=(self.l0, 0.0, 0.0)),
            transform(translation=(self.l1, 0.0, 0.0)),
        ]
        axes = [(0.0, 0.0, 1.0), (0.0, 1.0, 0.0), (0.0, 1.0, 0.0)]
        return SerialChain(origins, axes, (self.l2, 0.0, -self.thimble_depth), _JOINTS)


def _default_fingers() -> tuple[HGloveFinger, ...]:
    return (
        HGloveFinger(
            "thumb",
            (-0.005, 0.040, 0.010),
            base_yaw=math.radians(40.0),
            base_roll=math.radians(-60.0),
            l1=0.055,
            l2=0.055,
        ),
        HGloveFinger("index", (0.015, 0.020, 0.020)),
        HGloveFinger("middle", (0.015, 0.0, 0.020)),
    )


@dataclass(frozen=True)
class HGloveParams:
    """HGlove dimensions, ranges, torque limits and encoders.

    Parameters
    ----------
    fingers : tuple of HGloveFinger
        Finger geometries in stacking order; default thumb, index, middle.
    q_lower, q_upper : tuple of 3 floats
        Range (rad) of ``abd``, ``flex1``, ``flex2``, the same for every finger.
    torque_limits : tuple of 2 floats
        Continuous torque (N m) of the ``flex1`` and ``flex2`` motors, > 0.
    encoder_resolution : float
        Joint angle per count (rad), > 0.

    Raises
    ------
    DataError
        Wrong lengths, non-finite values, an empty range, a torque limit or resolution <= 0,
        or no finger.
    """

    fingers: tuple[HGloveFinger, ...] = field(default_factory=_default_fingers)
    q_lower: tuple[float, float, float] = (math.radians(-30), math.radians(-60), 0.0)
    q_upper: tuple[float, float, float] = (math.radians(30), math.radians(110), math.radians(150))
    torque_limits: tuple[float, float] = (0.25, 0.15)
    encoder_resolution: float = math.radians(0.01)

    def __post_init__(self) -> None:
        if len(self.fingers) < 1 or not all(isinstance(f, HGloveFinger) for f in self.fingers):
            raise DataError(f"fingers: expected one or more HGloveFinger; got {self.fingers!r}")
        lo = check_vector("q_lower", self.q_lower, 3, "abd, flex1, flex2 (rad)")
        hi = check_vector("q_upper", self.q_upper, 3, "abd, flex1, flex2 (rad)")
        if np.any(lo >= hi):
            raise DataError(f"joint ranges: expected q_lower < q_upper; got {lo} and {hi}")
        lim = check_vector("torque_limits", self.torque_limits, 2, "flex1, flex2 (N m)")
        if np.any(lim <= 0):
            raise DataError(
                f"torque_limits: expected > 0 N m for flex1 and flex2; got {lim.tolist()}"
            )
        check_float("encoder_resolution", self.encoder_resolution, positive=True)


class HGlove(ExoskeletonMaster):
    """The HGlove behind the device line (seed 002 §I-D).

    Parameters
    ----------
    params : HGloveParams, optional
        Dimensions and limits; the defaults of the module docstring.
    q_home : array_like, shape (n,), optional
        Initial encoder reading (rad); default ``(0, 0.2, 0.8)`` per finger (a relaxed hand).

    Raises
    ------
    DataError
        ``q_home`` has the wrong shape, is not finite or is outside the joint ranges.

    Notes
    -----
    Joints are ordered finger by finger, ``abd, flex1, flex2`` within a finger; ``n = 3 m``.
    :meth:`step` hands the last rendered torques to the current-driven motors.
    """

    def __init__(self, params: HGloveParams | None = None, q_home: ArrayLike | None = None) -> None:
        self.params = params if params is not None else HGloveParams()
        p = self.params
        m = len(p.fingers)
        home = np.tile([0.0, 0.2, 0.8], m) if q_home is None else q_home
        super().__init__(
            chains=[f.chain() for f in p.fingers],
            finger_names=[f.name for f in p.fingers],
            actuated=np.tile(_ACTUATED, m),
            torque_limits=np.tile([0.0, *p.torque_limits], m),
            q_lower=np.tile(p.q_lower, m),
            q_upper=np.tile(p.q_upper, m),
            encoder_resolution=p.encoder_resolution,
            q_home=home,
        )
        self._applied = np.zeros(self.n_joints)

    @property
    def motor_torques(self) -> FloatArray:
        """Torques the motors apply since the last :meth:`step` (N m), shape (n,), a copy."""
        return self._applied.copy()

    def step(self) -> None:
        """Apply the last rendered torques (open loop: the HGlove has no torque sensor)."""
        self._applied[:] = self._tau_cmd

    @staticmethod
    def finger_joint_names() -> Sequence[str]:
        """The joint names within one finger: ``("abd", "flex1", "flex2")``."""
        return _JOINTS
