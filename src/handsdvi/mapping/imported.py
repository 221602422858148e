"""An imported robot hand (URDF / MJCF) seen by the mappings, in its actuation space.

:class:`ActuatedHand` exposes an :class:`~handsdvi.devices.hands.ImportedHand` through the
:class:`~handsdvi.mapping.robot.RobotHand` protocol with the *actuators* as its coordinates:
``q = C a + d`` (the hand's couplings: URDF mimics, coupled spreads, the SoftHand's single
motor), fingertips ``x(C a + d)``, Jacobian ``J C``. A mapping onto it therefore never asks
for a posture the hand cannot take. A finger's "joints" are the actuators that move its
fingertip (an actuator that moves several fingers, as the SoftHand's motor, belongs to each).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from handsdvi.errors import ModelError
from handsdvi.kinematics.paradigmatic import FINGER_NAMES

__all__ = ["ActuatedHand"]

FloatArray = NDArray[np.float64]


class ActuatedHand:
    """An imported hand in actuation coordinates (a :class:`RobotHand`).

    Parameters
    ----------
    hand : ImportedHand
        From :func:`handsdvi.devices.hands.open_hand` (or ``load_hand`` / ``builtin_hand``).

    Raises
    ------
    ModelError
        A finger without a human correspondence (give ``human`` for it in the hand file), or
        two fingers standing for the same human finger.
    """

    def __init__(self, hand: Any) -> None:
        self.hand = hand
        hf = tuple(hand.human_fingers)
        if any(f is None or f not in FINGER_NAMES for f in hf) or len(set(hf)) != len(hf):
            raise ModelError(
                f"{hand.name if hasattr(hand, 'name') else 'hand'}: every finger needs its own "
                f"human finger for a mapping; got {list(zip(hand.finger_names, hf, strict=True))}"
                ". Name them in the hand file (fingers: - {tip: ..., human: index})"
            )
        self.human_fingers: tuple[str, ...] = tuple(str(f) for f in hf)
        self.joint_names: tuple[str, ...] = tuple(hand.actuator_names)
        rng = np.asarray(hand.actuation_range, dtype=np.float64)
        self.lower, self.upper = rng[:, 0].copy(), rng[:, 1].copy()
        self._C = np.asarray(hand.C, dtype=np.float64)
        self._identity = self._C.shape[0] == self._C.shape[1] and bool(
            np.array_equal(self._C, np.eye(self._C.shape[0]))
        )
        model = hand.model
        jid = [model.joint(name).id for name in hand.joint_names]
        self._hinge = np.asarray(model.jnt_type[jid] == 3, dtype=bool)  # mjJNT_HINGE
        self._d = np.asarray(hand.d, dtype=np.float64)
        m = len(hf)
        self._tips = np.empty((m, 3))
        self._J = np.empty((3 * m, self._C.shape[0]))
        Ja = self.fingertip_jacobian(np.asarray(hand.mid_actuation(), dtype=np.float64))
        norms = np.linalg.norm(Ja.reshape(m, 3, -1), axis=1)  # (m, n_a)
        scale = max(float(norms.max()), 1e-12)
        self.finger_joints: tuple[tuple[int, ...], ...] = tuple(
            tuple(int(k) for k in np.flatnonzero(norms[i] > 1e-6 * scale)) for i in range(m)
        )

    def _q(self, a: FloatArray) -> FloatArray:
        return a + self._d if self._identity else self._C @ a + self._d

    def fingertip_positions(self, a: FloatArray) -> FloatArray:
        """Fingertips (m, 3), palm frame, for actuator positions ``a``."""
        return np.array(self.hand.fingertip_positions(self._q(a), out=self._tips))

    def fingertip_jacobian(self, a: FloatArray) -> FloatArray:
        """``d x / d a = J C`` (3m, n_a)."""
        return np.asarray(self.hand.fingertip_jacobians(self._q(a), out=self._J) @ self._C)

    def fingertips_and_jacobian(self, a: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Both, from one kinematic evaluation of the posture."""
        tips, J = self.hand.fingertips_and_jacobians(self._q(a), self._tips, self._J)
        return np.array(tips), (np.array(J) if self._identity else np.asarray(J @ self._C))

    def finger_lengths(self, a: FloatArray) -> FloatArray:
        """Each finger's length (m,) at actuation ``a``.

        The fingertip's largest lever arm about one of its hinges: the largest column norm of
        the joint-space fingertip Jacobian (NaN for a finger of slides only).
        """
        m = len(self.human_fingers)
        Jq = self.hand.fingertip_jacobians(self._q(a)).reshape(m, 3, -1)
        norms = np.linalg.norm(Jq, axis=1)[:, self._hinge]
        lengths: FloatArray = norms.max(axis=1) if norms.shape[1] else np.full(m, np.nan)
        return lengths
