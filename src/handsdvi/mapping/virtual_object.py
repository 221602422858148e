"""The virtual-object mapping of Gioioso et al. (2013): a sphere through the fingertips.

Gioioso, Salvietti, Malvezzi, Prattichizzo, "Mapping synergies from human to robotic hands
with dissimilar kinematics: an approach in the object domain", IEEE T-RO 29(4), 2013. A virtual
sphere is fitted to the human fingertips (centre ``o_h``: their centroid; radius ``r_h``: their
mean distance from it) and another to the robot's. A motion of the human fingertips is read as
a motion of the sphere, ``dx_h = A_h w`` with ``w = (do, dtheta, dr)`` (translation, rotation,
change of radius) and, per fingertip ``i``, ``A_h,i = [I, -[p_i - o_h]x, (p_i - o_h) / r_h]``;
``w = A_h^+ dx_h``. The robot's sphere does the same motion, scaled by the ratio of radii
``k = r_r / r_h`` in its translation and radius change and rotated into the robot's palm frame
(``Sc``), and the robot joints follow by the damped pseudo-inverse of its fingertip Jacobian::

    dq_r = J_r^+ A_r Sc A_h^+ J_h dq_h        (so that S_r = J_r^+ A_r Sc A_h^+ J_h S_h)

The map is incremental: it integrates from the open postures of both hands, in sub-steps of
at most ``max_step`` of human fingertip travel.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from handsdvi.mapping.base import HandMapping, HandPair
from handsdvi.mapping.fingertip import tips_and_jacobian

__all__ = ["VirtualSphereMapping", "sphere_matrix"]

FloatArray = NDArray[np.float64]


def sphere_matrix(P: FloatArray) -> tuple[FloatArray, float, FloatArray]:
    """Centre, radius and ``A`` (3m, 7) of the virtual sphere through fingertips ``P`` (m, 3)."""
    A = _sphere_buffer(P.shape[0])
    o, r = _sphere_into(P, A)
    return o, r, A.reshape(3 * P.shape[0], 7)


def _sphere_buffer(m: int) -> FloatArray:
    """An ``A`` buffer (m, 3, 7) with its constant translation block set."""
    A = np.zeros((m, 3, 7))
    A[:, 0, 0] = A[:, 1, 1] = A[:, 2, 2] = 1.0
    return A


def _sphere_into(P: FloatArray, A: FloatArray) -> tuple[FloatArray, float]:
    """Fill the posture-dependent columns of ``A`` (m, 3, 7); return the centre and radius."""
    o = P.mean(axis=0)
    d = P - o
    r = max(float(np.mean(np.sqrt(np.einsum("ij,ij->i", d, d)))), 1e-6)
    x, y, z = d[:, 0], d[:, 1], d[:, 2]
    A[:, 0, 4], A[:, 0, 5] = z, -y  # -[d]x
    A[:, 1, 3], A[:, 1, 5] = -z, x
    A[:, 2, 3], A[:, 2, 4] = y, -x
    np.divide(d, r, out=A[:, :, 6])
    return o, r


class VirtualSphereMapping(HandMapping):
    """Gioioso et al. 2013 in the object domain (a sphere).

    Parameters
    ----------
    pair : HandPair
    damping : float
        Damping (m) of the robot's pseudo-inverse.
    max_step : float
        Largest human fingertip travel per integration sub-step (m).
    """

    name = "virtual-sphere"

    def __init__(self, pair: HandPair, damping: float = 5e-3, max_step: float = 0.005) -> None:
        super().__init__(pair)
        self._lam2 = float(damping) ** 2
        self.max_step = float(max_step)
        m = len(pair.robot.human_fingers)
        self._Ah = _sphere_buffer(m)
        self._Ar = _sphere_buffer(m)
        self._w = np.empty(7)
        self.reset()

    def reset(self) -> None:
        """Restart both hands at their open postures."""
        self._q = self.pair.q_robot_open.copy()
        self._qh = self.pair.q_human_open.copy()
        self._Ph = self.pair.human_tips(self._qh)

    def _substep(self, q_h: FloatArray, P_h: FloatArray) -> None:
        pair, robot = self.pair, self.robot
        dX_h = (P_h - self._Ph).reshape(-1)
        _, r_h = _sphere_into(self._Ph, self._Ah)
        A_h = self._Ah.reshape(-1, 7)
        # w = A_h^+ dX_h (damped normal equations: also for two fingers, where A_h is wide)
        N = A_h.T @ A_h
        N.reshape(-1)[::8] += 1e-10
        w = np.linalg.solve(N, A_h.T @ dX_h)
        P_r, J_r = tips_and_jacobian(robot, self._q)
        _, r_r = _sphere_into(P_r, self._Ar)
        k = r_r / r_h
        w_r = self._w
        w_r[:3] = pair.R @ w[:3]
        w_r[:3] *= k
        w_r[3:6] = pair.R @ w[3:6]
        w_r[6] = k * w[6]
        dx_r = self._Ar.reshape(-1, 7) @ w_r
        M = J_r @ J_r.T
        M.reshape(-1)[:: M.shape[0] + 1] += self._lam2
        self._q += J_r.T @ np.linalg.solve(M, dx_r)
        np.clip(self._q, robot.lower, robot.upper, out=self._q)
        self._qh[:] = q_h
        self._Ph = P_h

    def map(self, q_h: FloatArray, out: FloatArray | None = None) -> FloatArray:
        """Integrate the sphere's motion from the last human posture to ``q_h``."""
        pair = self.pair
        P_h = pair.human_tips(q_h)
        travel = float(np.max(np.linalg.norm(P_h - self._Ph, axis=1)))
        n = max(1, math.ceil(travel / self.max_step))
        if n == 1:
            self._substep(q_h, P_h)
        else:
            q0 = self._qh.copy()
            for i in range(1, n + 1):
                q_i = q0 + (q_h - q0) * (i / n)
                self._substep(q_i, P_h if i == n else pair.human_tips(q_i))
        if out is None:
            return np.array(self._q)
        out[:] = self._q
        return out
