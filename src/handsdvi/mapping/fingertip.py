"""Fingertip (point-to-point) mapping: the robot's fingertips follow the human's, scaled.

Each robot fingertip tracks the human fingertip of its finger carried into the robot's palm
frame by the pair's similarity (:class:`~handsdvi.mapping.base.HandPair`: ``x* = s R (x_h - c_h)
+ c_r``). The joint positions come from damped least squares (Levenberg-Marquardt), warm-started
from the previous frame::

    dq = J^T (J J^T + lambda^2 I)^-1 (x* - x(q)),    q <- clip(q + dq, lower, upper)

``iterations`` per frame (default 1): a stream at 30 Hz or more moves the target little
between frames.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from handsdvi._checks import check_float
from handsdvi.mapping.base import HandMapping, HandPair
from handsdvi.mapping.robot import RobotHand, spd_solve

__all__ = ["FingertipMapping", "tips_and_jacobian"]

FloatArray = NDArray[np.float64]


def tips_and_jacobian(robot: RobotHand, q: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Fingertips (m, 3) and Jacobian (3m, n), from one pass when the robot offers it."""
    both = getattr(robot, "fingertips_and_jacobian", None)
    if both is not None:
        p, J = both(q)
        return np.asarray(p), np.asarray(J)
    return robot.fingertip_positions(q), robot.fingertip_jacobian(q)


class FingertipMapping(HandMapping):
    """Point-to-point mapping by damped least squares.

    Parameters
    ----------
    pair : HandPair
    iterations : int
        Least-squares iterations per frame.
    damping : float
        ``lambda`` (m).
    """

    name = "fingertip"

    def __init__(self, pair: HandPair, iterations: int = 1, damping: float = 0.02) -> None:
        super().__init__(pair)
        self.iterations = max(1, int(iterations))
        self._lam2 = check_float("damping", damping, positive=True) ** 2
        m = len(pair.robot.human_fingers)
        self._A = np.empty((3 * m, 3 * m))
        self._e = np.empty(3 * m)
        self._q = pair.q_robot_open.copy()
        self.residual = 0.0

    def reset(self) -> None:
        """Restart from the robot's open posture."""
        self._q = self.pair.q_robot_open.copy()

    def target(self, q_h: FloatArray) -> FloatArray:
        """The robot fingertip targets (m, 3) for a human posture."""
        return self.pair.to_robot(self.pair.human_tips(q_h))

    def map(self, q_h: FloatArray, out: FloatArray | None = None) -> FloatArray:
        """Robot posture whose fingertips best reach the mapped human fingertips."""
        x_t = self.target(q_h).reshape(-1)
        q = self._q
        robot = self.robot
        A, e = self._A, self._e
        diag = A.reshape(-1)[:: A.shape[0] + 1]  # a view of A's diagonal
        for _ in range(self.iterations):
            p, J = tips_and_jacobian(robot, q)
            np.subtract(x_t, p.reshape(-1), out=e)
            np.dot(J, J.T, out=A)
            diag += self._lam2
            q += J.T @ spd_solve(A, e)
            np.clip(q, robot.lower, robot.upper, out=q)
        self.residual = math.sqrt(float(np.max(np.sum(e.reshape(-1, 3) ** 2, axis=1))))
        if out is None:
            return np.array(q)
        out[:] = q
        return out
