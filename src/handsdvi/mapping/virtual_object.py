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

Closed form. With ``d_i = p_i - o`` (so that ``sum d_i = 0``) the normal equations of
``w = A^+ dx`` decouple: ``A^T A = diag(m I, sum(|d_i|^2 I - d_i d_i^T), sum |d_i|^2 / r^2)``,
so the translation is the mean fingertip motion, ``do = mean(dx_i)``, the rotation solves the
3 x 3 system ``(sum |d_i|^2 I - d_i d_i^T) dtheta = sum d_i x dx_i`` (damped by 1e-10 for two
fingers, whose line leaves the spin about it free) and the radius change is
``dr = r sum d_i . dx_i / sum |d_i|^2``. The robot's fingertip motions are then
``dx_r,i = k R do + (R dtheta) x d_r,i + k dr d_r,i / r_r``. :func:`sphere_matrix` builds the
explicit ``A`` (tests compare the two).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from handsdvi.mapping.base import HandMapping, HandPair
from handsdvi.mapping.fingertip import tips_and_jacobian
from handsdvi.mapping.robot import spd_solve

__all__ = ["VirtualSphereMapping", "sphere_matrix"]

FloatArray = NDArray[np.float64]


def sphere_matrix(P: FloatArray) -> tuple[FloatArray, float, FloatArray]:
    """Centre, radius and ``A`` (3m, 7) of the virtual sphere through fingertips ``P`` (m, 3)."""
    o = P.mean(axis=0)
    d = P - o
    r = max(float(np.mean(np.linalg.norm(d, axis=1))), 1e-6)
    m = P.shape[0]
    A = np.zeros((m, 3, 7))
    A[:, 0, 0] = A[:, 1, 1] = A[:, 2, 2] = 1.0
    x, y, z = d[:, 0], d[:, 1], d[:, 2]
    A[:, 0, 4], A[:, 0, 5] = z, -y  # -[d]x
    A[:, 1, 3], A[:, 1, 5] = -z, x
    A[:, 2, 3], A[:, 2, 4] = y, -x
    A[:, :, 6] = d / r
    return o, r, A.reshape(3 * m, 7)


def _sphere_motion(
    P0: list[list[float]], P1: list[list[float]]
) -> tuple[list[float], float, list[float], list[float], float]:
    """The sphere through ``P0`` (m fingertips) and its motion ``w = A^+ (P1 - P0)``.

    Returns the centre, the radius, ``do``, ``dtheta`` and ``dr`` (module docstring, closed
    form); plain Python arithmetic, faster than numpy calls on m <= 5 points.
    """
    m = len(P0)
    o = [sum(p[j] for p in P0) / m for j in range(3)]
    d = [(p[0] - o[0], p[1] - o[1], p[2] - o[2]) for p in P0]
    e = [(q[0] - p[0], q[1] - p[1], q[2] - p[2]) for p, q in zip(P0, P1, strict=True)]
    r = max(sum(math.sqrt(x * x + y * y + z * z) for x, y, z in d) / m, 1e-6)
    do = [sum(v[j] for v in e) / m for j in range(3)]
    # I = sum(|d|^2 I - d d^T), tau = sum d x e
    sxx = sum(x * x for x, _, _ in d)
    syy = sum(y * y for _, y, _ in d)
    szz = sum(z * z for _, _, z in d)
    sxy = sum(x * y for x, y, _ in d)
    sxz = sum(x * z for x, _, z in d)
    syz = sum(y * z for _, y, z in d)
    a11, a22, a33 = syy + szz + 1e-10, sxx + szz + 1e-10, sxx + syy + 1e-10
    a12, a13, a23 = -sxy, -sxz, -syz
    t = [
        sum(y * ez - z * ey for (_, y, z), (_, ey, ez) in zip(d, e, strict=True)),
        sum(z * ex - x * ez for (x, _, z), (ex, _, ez) in zip(d, e, strict=True)),
        sum(x * ey - y * ex for (x, y, _), (ex, ey, _) in zip(d, e, strict=True)),
    ]
    # symmetric 3 x 3 solve by the adjugate
    c11, c12, c13 = a22 * a33 - a23 * a23, a13 * a23 - a12 * a33, a12 * a23 - a13 * a22
    c22, c23, c33 = a11 * a33 - a13 * a13, a12 * a13 - a11 * a23, a11 * a22 - a12 * a12
    det = a11 * c11 + a12 * c12 + a13 * c13
    dth = [
        (c11 * t[0] + c12 * t[1] + c13 * t[2]) / det,
        (c12 * t[0] + c22 * t[1] + c23 * t[2]) / det,
        (c13 * t[0] + c23 * t[1] + c33 * t[2]) / det,
    ]
    s2 = sxx + syy + szz
    dr = r * sum(x * ex + y * ey + z * ez for (x, y, z), (ex, ey, ez) in zip(d, e, strict=True))
    dr = dr / s2 if s2 > 0 else 0.0
    return o, r, do, dth, dr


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
        self._R = pair.R.tolist()
        self._dx = np.empty(3 * m)
        self.reset()

    def reset(self) -> None:
        """Restart both hands at their open postures."""
        self._q = self.pair.q_robot_open.copy()
        self._qh = self.pair.q_human_open.copy()
        self._Ph = self.pair.human_tips(self._qh)

    def _substep(self, q_h: FloatArray, P_h: FloatArray) -> None:
        robot = self.robot
        _, r_h, do, dth, dr = _sphere_motion(self._Ph.tolist(), P_h.tolist())
        P_r, J_r = tips_and_jacobian(robot, self._q)
        rows = P_r.tolist()
        m = len(rows)
        ox = sum(p[0] for p in rows) / m
        oy = sum(p[1] for p in rows) / m
        oz = sum(p[2] for p in rows) / m
        d_r = [(x - ox, y - oy, z - oz) for x, y, z in rows]
        r_r = max(sum(math.sqrt(x * x + y * y + z * z) for x, y, z in d_r) / m, 1e-6)
        k = r_r / r_h
        R = self._R
        v = [k * (R[i][0] * do[0] + R[i][1] * do[1] + R[i][2] * do[2]) for i in range(3)]
        wx, wy, wz = (R[i][0] * dth[0] + R[i][1] * dth[1] + R[i][2] * dth[2] for i in range(3))
        g = k * dr / r_r
        dx = self._dx
        for i, (x, y, z) in enumerate(d_r):  # v + w x d + g d
            dx[3 * i] = v[0] + wy * z - wz * y + g * x
            dx[3 * i + 1] = v[1] + wz * x - wx * z + g * y
            dx[3 * i + 2] = v[2] + wx * y - wy * x + g * z
        M = J_r @ J_r.T
        M.reshape(-1)[:: M.shape[0] + 1] += self._lam2
        self._q += J_r.T @ spd_solve(M, dx)
        np.clip(self._q, robot.lower, robot.upper, out=self._q)
        self._qh[:] = q_h
        self._Ph = P_h

    def map(self, q_h: FloatArray, out: FloatArray | None = None) -> FloatArray:
        """Integrate the sphere's motion from the last human posture to ``q_h``."""
        pair = self.pair
        P_h = pair.human_tips(q_h)
        travel = math.sqrt(
            max(
                (a - b) ** 2 + (c - e) ** 2 + (f - g) ** 2
                for (a, c, f), (b, e, g) in zip(P_h.tolist(), self._Ph.tolist(), strict=True)
            )
        )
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
