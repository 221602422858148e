"""What a mapping needs of a robot hand, and a robot hand made of serial chains.

A mapping from the paradigmatic human hand to a robot hand (seed 000 slides 2-5: synergies
defined once on the human hand, mapped onto each robot below the device line) needs of the
robot only: its joints (names, limits, per-finger grouping), which human finger each robot
finger stands for, and the fingertips' positions and Jacobian in the robot's palm frame.
:class:`RobotHand` is that protocol; an imported URDF / MJCF hand, or :class:`ChainHand` (fingers
given as :class:`~handsdvi.kinematics.chain.SerialChain`), provides it.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg.lapack import dposv as _dposv

from handsdvi.errors import ModelError
from handsdvi.kinematics.chain import ChainStack, SerialChain
from handsdvi.kinematics.mj_chains import MjChains
from handsdvi.kinematics.paradigmatic import FINGER_NAMES

__all__ = ["ChainHand", "RobotHand", "spd_solve"]

FloatArray = NDArray[np.float64]


def spd_solve(A: FloatArray, b: FloatArray) -> FloatArray:
    """``A^-1 b`` for a small symmetric positive definite ``A`` (LAPACK ``dposv``).

    The mappings' damped least-squares systems; a quarter of ``numpy.linalg.solve``'s
    overhead at these sizes. ``A`` and ``b`` are not modified. Falls back to a general solve
    where ``A`` is not numerically positive definite.
    """
    _, x, info = _dposv(A, b, lower=0, overwrite_a=0, overwrite_b=0)
    if info != 0:
        return np.asarray(np.linalg.solve(A, b))
    return np.asarray(x)


@runtime_checkable
class RobotHand(Protocol):
    """The robot side of a mapping.

    Attributes
    ----------
    joint_names : tuple of str
        ``n`` joints, in the order of ``q``.
    finger_joints : tuple of tuple of int
        For each robot finger, its joint indices from the root to the tip.
    human_fingers : tuple of str
        For each robot finger, the human finger it stands for (``thumb`` ... ``little``).
    lower, upper : ndarray, shape (n,)
        Joint limits (rad or m).
    """

    joint_names: tuple[str, ...]
    finger_joints: tuple[tuple[int, ...], ...]
    human_fingers: tuple[str, ...]
    lower: FloatArray
    upper: FloatArray

    def fingertip_positions(self, q: FloatArray) -> FloatArray:
        """Fingertips (m, 3) in the robot's palm frame at ``q`` (n,)."""
        ...

    def fingertip_jacobian(self, q: FloatArray) -> FloatArray:
        """``d fingertips / d q``, (3m, n), fingertips stacked finger by finger."""
        ...


class ChainHand:
    """A robot hand whose fingers are serial chains on a rigid palm.

    Parameters
    ----------
    chains : sequence of SerialChain
        One per finger, expressed in the palm frame.
    human_fingers : sequence of str
        The human finger each chain stands for (unique, from ``thumb, index, middle, ring,
        little``).
    lower, upper : array_like, shape (n,)
        Joint limits, finger by finger.
    name : str

    Raises
    ------
    ModelError
        Empty hand, unknown or repeated human fingers, limits of the wrong size or empty ranges.
    """

    def __init__(
        self,
        chains: Sequence[SerialChain],
        human_fingers: Sequence[str],
        lower: ArrayLike,
        upper: ArrayLike,
        name: str = "chain hand",
    ) -> None:
        self.chains = tuple(chains)
        if not self.chains:
            raise ModelError("a robot hand needs at least one finger chain")
        hf = tuple(str(f) for f in human_fingers)
        if len(hf) != len(self.chains) or len(set(hf)) != len(hf):
            raise ModelError(
                f"human_fingers: expected {len(self.chains)} distinct names, got {list(hf)}"
            )
        bad = [f for f in hf if f not in FINGER_NAMES]
        if bad:
            raise ModelError(f"human_fingers: unknown {bad}; expected names from {FINGER_NAMES}")
        self.human_fingers = hf
        self.name = name
        counts = [c.n_joints for c in self.chains]
        starts = np.concatenate([[0], np.cumsum(counts)])
        self.finger_joints = tuple(
            tuple(range(int(starts[i]), int(starts[i + 1]))) for i in range(len(counts))
        )
        self.joint_names = tuple(
            f"{hf[i]}_{j}" for i, c in enumerate(self.chains) for j in c.joint_names
        )
        n = int(starts[-1])
        lo = np.asarray(lower, dtype=np.float64).reshape(-1)
        hi = np.asarray(upper, dtype=np.float64).reshape(-1)
        if lo.shape != (n,) or hi.shape != (n,) or np.any(lo >= hi):
            raise ModelError(
                f"limits: expected lower < upper, {n} values each; got {lo.shape}, {hi.shape}"
            )
        self.lower, self.upper = lo, hi
        self._slices = [slice(int(starts[i]), int(starts[i + 1])) for i in range(len(counts))]
        # fingers of equal joint counts: one vectorised pass for all of them
        self._stack = ChainStack(self.chains) if len(set(counts)) == 1 else None
        self._k = counts[0]
        try:  # MuJoCo evaluates the chains at C speed; numpy otherwise
            self._fast: MjChains | None = MjChains(self.chains)
        except ImportError:  # pragma: no cover - mujoco is a dependency
            self._fast = None

    @property
    def n_joints(self) -> int:
        """Number of joints."""
        return len(self.joint_names)

    def fingertip_positions(self, q: FloatArray) -> FloatArray:
        """Fingertips (m, 3), palm frame."""
        if self._fast is not None:
            return self._fast.tips(q)
        if self._stack is not None:
            return self._stack.tip_positions(q.reshape(len(self.chains), self._k))
        return np.stack(
            [c.tip_position(q[s]) for c, s in zip(self.chains, self._slices, strict=True)]
        )

    def fingertip_jacobian(self, q: FloatArray) -> FloatArray:
        """Fingertip Jacobian (3m, n), block diagonal."""
        return self.fingertips_and_jacobian(q)[1]

    def fingertips_and_jacobian(self, q: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Fingertips (m, 3) and their Jacobian (3m, n) from one kinematic pass."""
        if self._fast is not None:
            tips, Jf = self._fast.tips_and_jacobian(q)
            return np.array(tips), np.array(Jf)
        m = len(self.chains)
        J = np.zeros((3 * m, self.n_joints))
        if self._stack is not None:
            p, Jf = self._stack.tips_and_jacobians(q.reshape(m, self._k))
            for i, s in enumerate(self._slices):
                J[3 * i : 3 * i + 3, s] = Jf[i]
            return p, J
        tips = np.empty((m, 3))
        for i, (c, s) in enumerate(zip(self.chains, self._slices, strict=True)):
            tips[i], J[3 * i : 3 * i + 3, s] = c.tip_and_jacobian(q[s])
        return tips, J
