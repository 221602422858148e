"""Joint-to-joint mapping with a correspondence table (found automatically or given).

``q_r[j] = q_r,open[j] + g_j (q_h[h_j] - q_h,open[h_j])`` for every robot joint ``j`` with a
human partner ``h_j``, clipped to the robot's limits; joints without a partner stay at the open
posture. The automatic table (:func:`auto_table`) pairs each robot finger's joints with the
joints of the human finger it stands for by what they do to the fingertip at the open postures:
the fingertip velocity of each robot joint, rotated into the human palm frame
(``R^T``, :class:`~handsdvi.mapping.base.HandPair`), is compared with the human joints' ones of
that finger; the joint that moves the tip sideways (abduction) is matched first, the others in
root-to-tip order with the human flexion joints (MCP, PIP, DIP; the thumb's rotation,
abduction, MCP, IP by best match). Only a joint that is not a *curl actuator* of the pairing
(:func:`~handsdvi.mapping.base.robot_curl_posture`) can be a finger's abduction, and a thumb
actuator whose range is at least 3 times longer on its curl side is never paired with the
thumb's abduction. The sign of ``g_j``:
a curl actuator paired with a flexion joint (or the thumb's rotation, MCP, IP) turns the way it
curls, as a human flexion is positive; any other pair takes the sign of the velocities' dot
product. Its size is the ratio of the joint ranges (a robot joint spanning half the human range
turns half as far).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from handsdvi.errors import ModelError
from handsdvi.kinematics.paradigmatic import FINGER_NAMES
from handsdvi.mapping.base import HandMapping, HandPair
from handsdvi.mapping.fingertip import tips_and_jacobian

__all__ = ["JointMapping", "auto_table"]

FloatArray = NDArray[np.float64]

_ABD_COS = 0.7  # |cos| with the human abduction direction above which a joint is abduction
_BENDS = 3.0  # a curl actuator this lopsided (far / near side) is a flexion, never an abduction


def auto_table(pair: HandPair) -> list[tuple[int, int, float]]:
    """The correspondence ``(robot joint, human joint, gain)`` found from the two hands."""
    robot, human = pair.robot, pair.human
    _, Jr = tips_and_jacobian(robot, pair.q_robot_open)
    Jh = human.jacobian(pair.q_human_open, list(robot.human_fingers))  # (3m, 20)
    lim_h = human.limits
    curl = np.sign(pair.q_robot_curl - pair.q_robot_open)
    up, down = robot.upper - pair.q_robot_open, pair.q_robot_open - robot.lower
    bends = curl * np.maximum(up, down) >= _BENDS * np.abs(curl) * np.maximum(
        np.minimum(up, down), 1e-9
    )
    abd_of = {f: 4 * FINGER_NAMES.index(f) for f in FINGER_NAMES if f != "thumb"}
    abd_of["thumb"] = 1  # T_ABD
    table: list[tuple[int, int, float]] = []
    for f, (joints, hf) in enumerate(zip(robot.finger_joints, robot.human_fingers, strict=True)):
        k = FINGER_NAMES.index(hf)
        h_joints = list(range(4 * k, 4 * k + 4))
        vr = {j: pair.R.T @ Jr[3 * f : 3 * f + 3, j] for j in joints}
        vh = {h: Jh[3 * f : 3 * f + 3, h] for h in h_joints}

        def cos(a: FloatArray, b: FloatArray) -> float:
            na, nb = float(np.linalg.norm(a)), float(np.linalg.norm(b))
            return 0.0 if na < 1e-12 or nb < 1e-12 else float(a @ b) / (na * nb)

        pairs: list[tuple[int, int]] = []
        moving = [j for j in joints if np.linalg.norm(vr[j]) > 1e-9]
        if hf == "thumb":
            free = list(h_joints)
            for j in moving:
                # a strongly lopsided curl actuator closes the thumb: rotation, MCP or IP, never
                # the abduction
                options = [h for h in free if not bends[j] or h != abd_of["thumb"]]
                if not options:
                    continue
                h = max(options, key=lambda h: abs(cos(vr[j], vh[h])))
                pairs.append((j, h))
                free.remove(h)
        else:
            abd, flex = h_joints[0], h_joints[1:]
            rest = list(moving)
            spread = [j for j in rest if curl[j] == 0.0]  # abduction: not a curl actuator
            if spread:
                j_abd = max(spread, key=lambda j: abs(cos(vr[j], vh[abd])))
                if abs(cos(vr[j_abd], vh[abd])) > _ABD_COS:
                    pairs.append((j_abd, abd))
                    rest.remove(j_abd)
            for i, j in enumerate(rest):
                pairs.append((j, flex[min(i, len(flex) - 1)]))
        for j, h in pairs:
            # a curl actuator paired with a flexion (or thumb opposition) joint closes the way it
            # curls; other pairs take the sign of their fingertip velocities' dot product
            if curl[j] != 0.0 and h != abd_of.get(hf, -1):
                sign = curl[j]
            else:
                sign = 1.0 if cos(vr[j], vh[h]) >= 0 else -1.0
            span_r = float(robot.upper[j] - robot.lower[j])
            span_h = float(lim_h[h, 1] - lim_h[h, 0])
            table.append((j, h, sign * span_r / span_h))
    if not table:
        raise ModelError(
            "joint mapping: no robot joint moves a fingertip at the open posture; give the "
            "correspondence table (robot joint, human joint, gain) explicitly"
        )
    return table


class JointMapping(HandMapping):
    """Joint-to-joint mapping.

    Parameters
    ----------
    pair : HandPair
    table : sequence of (int, int, float), optional
        ``(robot joint, human joint, gain)``; default :func:`auto_table`.
    """

    name = "joint"

    def __init__(
        self, pair: HandPair, table: Sequence[tuple[int, int, float]] | None = None
    ) -> None:
        super().__init__(pair)
        self.table = list(auto_table(pair) if table is None else table)
        n = pair.robot.lower.size
        self._rj = np.array([t[0] for t in self.table], dtype=np.intp)
        self._hj = np.array([t[1] for t in self.table], dtype=np.intp)
        self._g = np.array([t[2] for t in self.table], dtype=np.float64)
        if np.any((self._rj < 0) | (self._rj >= n)) or np.any((self._hj < 0) | (self._hj >= 20)):
            raise ModelError(
                f"table: robot joints must be in 0..{n - 1} and human joints in 0..19; got "
                f"{self.table}"
            )
        self._base = pair.q_robot_open.copy()
        self._h0 = pair.q_human_open[self._hj]

    def map(self, q_h: FloatArray, out: FloatArray | None = None) -> FloatArray:
        """Robot posture from the human joints of the table."""
        q = self._base.copy() if out is None else out
        if out is not None:
            q[:] = self._base
        q[self._rj] += self._g * (q_h[self._hj] - self._h0)
        np.clip(q, self.robot.lower, self.robot.upper, out=q)
        return q
