"""The mapping interface: paradigmatic human hand postures -> robot hand joint positions.

A :class:`HandMapping` maps a posture ``q_h`` (20,) of the 20-DoF paradigmatic hand
(:class:`~handsdvi.kinematics.paradigmatic.ParadigmaticHand`) to a robot posture ``q_r`` (n,)
within the robot's limits (seed 000 slides 2-5: the high level speaks the human hand's
synergies; the mapping carries them onto whatever hand is below). Subclasses with a ``name``
register themselves (:func:`make_mapping`), so a new mapping needs no change elsewhere.

All mappings share a calibration of the two hands against each other (:class:`HandPair`):
the similarity ``x_r ~ s R (x_h - c_h) + c_r`` that carries human fingertip points into the
robot's palm frame and size. It is found from the two hands' kinematics alone:

* the scale ``s`` is the median, over the fingers other than the thumb, of the ratio of finger
  lengths (a finger's length: its fingertip's largest lever arm about one of its joints, the
  largest column norm of its joint-space fingertip Jacobian at the open posture); where a hand
  offers no lengths, the Procrustes scale of the point sets below;
* the rotation ``R`` and the centroids are a Kabsch fit (Umeyama 1991, scale fixed) of two
  point sets per hand: the fingertips at the open posture, and the fingertips of the fingers
  other than the thumb at a *curled* posture. The curled points fix which side of the palm the
  fingers close towards, which the open fingertips alone (near a plane) cannot. The human curls
  its MCP, PIP and DIP joints by 40 % of their flexion range; the robot moves each of its
  *curl actuators* 40 % of the way to the far end of its range (an actuator that moves one
  finger only and whose range is at least 1.5 times longer on one side of the open posture
  than on the other: a finger bends much further than it hyperextends). Spreads, abductions and
  actuators shared by several fingers stay open.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handsdvi.errors import DataError, ModelError
from handsdvi.kinematics.chain import ChainStack
from handsdvi.kinematics.mj_chains import MjChains
from handsdvi.kinematics.paradigmatic import FINGER_NAMES, ParadigmaticHand
from handsdvi.mapping.robot import RobotHand

__all__ = [
    "HUMAN_OPEN",
    "HandMapping",
    "HandPair",
    "make_mapping",
    "mapping_names",
    "robot_curl_posture",
]

FloatArray = NDArray[np.float64]

_REGISTRY: dict[str, type[HandMapping]] = {}


def _human_open() -> FloatArray:
    q = np.zeros(20)
    for f in range(1, 5):  # slightly flexed fingers, thumb a little opposed (degrees)
        q[4 * f + 1 : 4 * f + 4] = np.radians([10.0, 10.0, 5.0])
    q[0:4] = np.radians([25.0, -10.0, 10.0, 10.0])
    q.setflags(write=False)
    return q


HUMAN_OPEN = _human_open()
"""The human reference posture: a relaxed open hand (20-DoF, rad)."""


class HandPair:
    """The human hand, a robot hand, and the similarity between their open-hand fingertips.

    Parameters
    ----------
    robot : RobotHand
    human : ParadigmaticHand, optional
        Default a 0.19 m, 20-DoF hand.
    q_robot_open : array_like, optional
        The robot's reference (open) posture; default 0 clipped to the limits.
    q_human_open : array_like, optional
        The human posture that stands for the robot's reference posture; default the
        extended hand (all joints 0), as a robot's zero posture usually is.

    Raises
    ------
    ModelError
        The robot's fingers do not span a plane (fewer than 3 fingertips not on a line: the
        palm frames cannot be aligned from fingertips; give the palm frame in a hand file).
    """

    def __init__(
        self,
        robot: RobotHand,
        human: ParadigmaticHand | None = None,
        q_robot_open: ArrayLike | None = None,
        q_human_open: ArrayLike | None = None,
    ) -> None:
        self.robot = robot
        self.human = human if human is not None else ParadigmaticHand()
        if self.human.variant != "20dof":
            raise DataError("human: the mappings work on the 20-DoF paradigmatic hand")
        self.ids = [FINGER_NAMES.index(f) for f in robot.human_fingers]
        chains = [self.human.chains[f] for f in robot.human_fingers]
        self._stack = ChainStack(chains)
        self._take = np.array([4 * i + j for i in self.ids for j in range(4)], dtype=np.intp)
        self._q_sel = np.empty(self._take.size)
        try:  # MuJoCo evaluates the chains at C speed; numpy otherwise
            self._fast: MjChains | None = MjChains(chains)
        except ImportError:  # pragma: no cover - mujoco is a dependency
            self._fast = None
        lo, hi = robot.lower, robot.upper
        q0 = np.zeros(lo.size) if q_robot_open is None else np.asarray(q_robot_open, float)
        self.q_robot_open = np.clip(q0, lo, hi)
        qh0 = np.zeros(20) if q_human_open is None else np.asarray(q_human_open, float)
        if qh0.shape != (20,) or not np.all(np.isfinite(qh0)):
            raise DataError(f"q_human_open: expected 20 finite angles, got shape {qh0.shape}")
        self.q_human_open = qh0
        self.q_robot_curl = robot_curl_posture(robot, self.q_robot_open)
        self.q_human_curl = _human_curl(self.human, qh0)
        fingers = [k for k, f in enumerate(robot.human_fingers) if f != "thumb"]
        tips_h = self.human.fingertips
        Xh = np.vstack(
            [
                tips_h(self.q_human_open)[self.ids],
                tips_h(self.q_human_curl)[self.ids][fingers],
            ]
        )
        Xr = np.vstack(
            [
                robot.fingertip_positions(self.q_robot_open),
                robot.fingertip_positions(self.q_robot_curl)[fingers],
            ]
        )
        self.s, self.R, self.c_h, self.c_r = _similarity(
            Xh, Xr, self._length_ratio(fingers), rotate=len(self.ids) >= 3
        )
        # x_r = s R (x_h - c_h) + c_r = x_h (s R^T) + (c_r - s R c_h), as one affine map
        self._sRt = self.s * self.R.T
        self._shift = self.c_r - self.c_h @ self._sRt

    def _length_ratio(self, fingers: list[int]) -> float | None:
        """Median robot / human finger length over the non-thumb fingers (None: unknown)."""
        lengths = getattr(self.robot, "finger_lengths", None)
        if lengths is None:
            return None
        Lr = np.asarray(lengths(self.q_robot_open), dtype=np.float64)
        Jh = self.human.jacobian(self.q_human_open, list(self.robot.human_fingers))
        Lh = np.linalg.norm(Jh.reshape(len(self.ids), 3, -1), axis=1).max(axis=1)
        use = fingers if fingers else list(range(len(self.ids)))
        ratio = Lr[use] / Lh[use]
        ratio = ratio[np.isfinite(ratio) & (ratio > 0)]
        return float(np.median(ratio)) if ratio.size else None

    def human_tips(self, q_h: FloatArray) -> FloatArray:
        """The human fingertips (m, 3) that the robot's fingers stand for."""
        if self._fast is None:
            return self._stack.tip_positions(q_h.reshape(5, 4)[self.ids])
        np.take(q_h, self._take, out=self._q_sel)
        return self._fast.tips(self._q_sel)

    def human_tips_list(self, q_h: FloatArray) -> list[list[float]]:
        """:meth:`human_tips` as nested lists."""
        if self._fast is None:
            out: list[list[float]] = self.human_tips(q_h).tolist()
            return out
        np.take(q_h, self._take, out=self._q_sel)
        return self._fast.tips_list(self._q_sel)

    def to_robot(self, X_h: FloatArray) -> FloatArray:
        """Human fingertip points (..., 3) carried into the robot's palm frame and scale."""
        return np.asarray(X_h @ self._sRt + self._shift)


def robot_curl_posture(robot: RobotHand, q_open: FloatArray, fraction: float = 0.4) -> FloatArray:
    """The robot's curled posture of the pairing (module docstring).

    Each curl actuator is moved ``fraction`` of the way from ``q_open`` to the far end of its
    range; the others stay at ``q_open``.
    """
    lo, hi = robot.lower, robot.upper
    owners = np.zeros(lo.size, dtype=np.intp)
    for joints in robot.finger_joints:
        owners[list(joints)] += 1
    up, down = hi - q_open, q_open - lo
    q = np.array(q_open, dtype=np.float64)
    for j in range(lo.size):
        if owners[j] != 1:
            continue
        if up[j] >= 1.5 * down[j]:
            q[j] += fraction * up[j]
        elif down[j] >= 1.5 * up[j]:
            q[j] -= fraction * down[j]
    return q


def _human_curl(human: ParadigmaticHand, q_open: FloatArray, fraction: float = 0.4) -> FloatArray:
    q = np.array(q_open)
    lim = human.limits
    for f in range(1, 5):
        j = slice(4 * f + 1, 4 * f + 4)
        q[j] += fraction * (lim[j, 1] - q[j])
    return q


def _similarity(
    A: FloatArray, B: FloatArray, scale: float | None = None, rotate: bool = True
) -> tuple[float, FloatArray, FloatArray, FloatArray]:
    """Scale, rotation and centroids with ``B ~ s R (A - cA) + cB`` (Umeyama 1991).

    ``scale`` fixes ``s`` (the rotation of a Kabsch fit does not depend on it); ``rotate``
    False keeps the two frames' orientation (two fingers: the rotation about their line is
    undetermined).
    """
    cA, cB = A.mean(axis=0), B.mean(axis=0)
    A0, B0 = A - cA, B - cB
    m = A.shape[0]
    if m < 2:
        return scale or 1.0, np.eye(3), cA, cB
    H = B0.T @ A0 / m
    U, S, Vt = np.linalg.svd(H)
    d = np.sign(np.linalg.det(U @ Vt)) or 1.0
    D = np.diag([1.0, 1.0, d])
    var_A = float(np.sum(A0 * A0) / m)
    if var_A <= 1e-12:
        raise ModelError("the human reference fingertips coincide; cannot scale the mapping")
    if not rotate or m < 3 or S[1] < 1e-6 * max(S[0], 1e-300):
        # collinear points: the rotation about their line is undetermined;
        # keep the frames' own orientation and only scale
        spread_B = float(np.sqrt(np.sum(B0 * B0) / m))
        return scale or spread_B / np.sqrt(var_A), np.eye(3), cA, cB
    R = U @ D @ Vt
    s = float(np.trace(np.diag(S) @ D) / var_A)
    return scale or s, R, cA, cB


class HandMapping(ABC):
    """Human posture -> robot posture; subclasses with a ``name`` register themselves."""

    name: ClassVar[str] = ""

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if cls.name:
            _REGISTRY[cls.name] = cls

    def __init__(self, pair: HandPair) -> None:
        self.pair = pair
        self.robot = pair.robot

    @abstractmethod
    def map(self, q_h: FloatArray, out: FloatArray | None = None) -> FloatArray:
        """The robot posture (n,) for the human posture ``q_h`` (20,), within limits."""

    def map_many(self, Q_h: ArrayLike) -> FloatArray:
        """Map postures (N, 20) in order (stateful mappings are warm-started along them)."""
        Q = np.asarray(Q_h, dtype=np.float64)
        if Q.ndim != 2 or Q.shape[1] != 20 or not np.all(np.isfinite(Q)):
            raise DataError(
                f"postures: expected a finite (N, 20) array of paradigmatic postures, got "
                f"shape {Q.shape}"
            )
        out = np.empty((Q.shape[0], self.robot.lower.size))
        for i in range(Q.shape[0]):
            self.map(Q[i], out[i])
        return out

    def reset(self) -> None:  # noqa: B027 (a default that stateless mappings keep)
        """Forget any warm start (stateless mappings: nothing to do)."""


def mapping_names() -> tuple[str, ...]:
    """Names of the registered mappings."""
    return tuple(sorted(_REGISTRY))


def make_mapping(name: str, pair: HandPair, **params: Any) -> HandMapping:
    """Build the registered mapping ``name``.

    Raises
    ------
    DataError
        Unknown name (the message lists the known ones).
    """
    try:
        cls = _REGISTRY[name]
    except KeyError:
        raise DataError(f"unknown mapping {name!r}; expected one of {mapping_names()}") from None
    return cls(pair, **params)
