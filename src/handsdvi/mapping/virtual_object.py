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


def _offsets_and_radius(
    P: list[list[float]],
) -> tuple[list[float], list[tuple[float, float, float]], float]:
    """The points' centroid, their offsets from it and their mean distance from it."""
    m = len(P)
    ox = oy = oz = 0.0
    for x, y, z in P:
        ox += x
        oy += y
        oz += z
    ox, oy, oz = ox / m, oy / m, oz / m
    d = [(x - ox, y - oy, z - oz) for x, y, z in P]
    rs = 0.0
    for x, y, z in d:
        rs += math.sqrt(x * x + y * y + z * z)
    return [ox, oy, oz], d, max(rs / m, 1e-6)


def _sphere_motion(
    P0: list[list[float]], P1: list[list[float]]
) -> tuple[list[float], float, list[float], list[float], float]:
    """The sphere through ``P0`` (m fingertips) and its motion ``w = A^+ (P1 - P0)``.

    Returns the centre, the radius, ``do``, ``dtheta`` and ``dr`` (module docstring, closed
    form); plain Python arithmetic in two passes, faster than numpy calls on m <= 5 points.
    """
    m = len(P0)
    o, d, r = _offsets_and_radius(P0)
    ex_s = ey_s = ez_s = 0.0
    sxx = syy = szz = sxy = sxz = syz = 0.0
    tx = ty = tz = de = 0.0
    for (x, y, z), (x0, y0, z0), (x1, y1, z1) in zip(d, P0, P1, strict=True):
        ex, ey, ez = x1 - x0, y1 - y0, z1 - z0
        ex_s += ex
        ey_s += ey
        ez_s += ez
        sxx += x * x
        syy += y * y
        szz += z * z
        sxy += x * y
        sxz += x * z
        syz += y * z
        tx += y * ez - z * ey  # sum d x e
        ty += z * ex - x * ez
        tz += x * ey - y * ex
        de += x * ex + y * ey + z * ez
    # I = sum(|d|^2 I - d d^T) (damped for two fingers), solved by its adjugate
    a11, a22, a33 = syy + szz + 1e-10, sxx + szz + 1e-10, sxx + syy + 1e-10
    a12, a13, a23 = -sxy, -sxz, -syz
    c11, c12, c13 = a22 * a33 - a23 * a23, a13 * a23 - a12 * a33, a12 * a23 - a13 * a22
    c22, c23, c33 = a11 * a33 - a13 * a13, a12 * a13 - a11 * a23, a11 * a22 - a12 * a12
    det = a11 * c11 + a12 * c12 + a13 * c13
    dth = [
        (c11 * tx + c12 * ty + c13 * tz) / det,
        (c12 * tx + c22 * ty + c23 * tz) / det,
        (c13 * tx + c23 * ty + c33 * tz) / det,
    ]
    s2 = sxx + syy + szz
    dr = r * de / s2 if s2 > 0 else 0.0
    return o, r, [ex_s / m, ey_s / m, ez_s / m], dth, dr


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
        self._R = pair.R.tolist()
        self.reset()

    def reset(self) -> None:
        """Restart both hands at their open postures."""
        self._q = self.pair.q_robot_open.copy()
        self._qh = self.pair.q_human_open.copy()
        self._Ph = self.pair.human_tips_list(self._qh)

    def _substep(self, q_h: FloatArray, P_h: list[list[float]]) -> None:
        robot = self.robot
        _, r_h, do, dth, dr = _sphere_motion(self._Ph, P_h)
        P_r, J_r = tips_and_jacobian(robot, self._q)
        _, d_r, r_r = _offsets_and_radius(P_r.tolist())
        k = r_r / r_h
        (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = self._R
        vx = k * (r00 * do[0] + r01 * do[1] + r02 * do[2])
        vy = k * (r10 * do[0] + r11 * do[1] + r12 * do[2])
        vz = k * (r20 * do[0] + r21 * do[1] + r22 * do[2])
        wx = r00 * dth[0] + r01 * dth[1] + r02 * dth[2]
        wy = r10 * dth[0] + r11 * dth[1] + r12 * dth[2]
        wz = r20 * dth[0] + r21 * dth[1] + r22 * dth[2]
        g = k * dr / r_r
        dx_list: list[float] = []
        for x, y, z in d_r:  # v + w x d + g d
            dx_list += (
                vx + wy * z - wz * y + g * x,
                vy + wz * x - wx * z + g * y,
                vz + wx * y - wy * x + g * z,
            )
        dx = np.array(dx_list)
        M = J_r @ J_r.T
        M.reshape(-1)[:: M.shape[0] + 1] += self._lam2
        self._q += J_r.T @ spd_solve(M, dx)
        np.clip(self._q, robot.lower, robot.upper, out=self._q)
        self._qh[:] = q_h
        self._Ph = P_h

    def map(self, q_h: FloatArray, out: FloatArray | None = None) -> FloatArray:
        """Integrate the sphere's motion from the last human posture to ``q_h``."""
        pair = self.pair
        P_h = pair.human_tips_list(q_h)
        travel2 = 0.0
        for (a, c, f), (b, e, g) in zip(P_h, self._Ph, strict=True):
            travel2 = max(travel2, (a - b) ** 2 + (c - e) ** 2 + (f - g) ** 2)
        travel = math.sqrt(travel2)
        n = max(1, math.ceil(travel / self.max_step))
        if n == 1:
            self._substep(q_h, P_h)
        else:
            q0 = self._qh.copy()
            for i in range(1, n + 1):
                q_i = q0 + (q_h - q0) * (i / n)
                self._substep(q_i, P_h if i == n else pair.human_tips_list(q_i))
        if out is None:
            return np.array(self._q)
        out[:] = self._q
        return out
