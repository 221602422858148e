"""Robot-hand synergies computed automatically: PCA of human postures mapped into the robot.

Postures of the paradigmatic hand (a recording, or the built-in reach-to-grasp generator)
are mapped one by one onto the robot (any :class:`~handsdvi.mapping.base.HandMapping`), and the
robot joint positions are fitted by :meth:`SynergyBasis.fit` (seed 003 eq. 5-10): the robot's
own postural synergies, in its joint space, inherited from the human's
(:func:`robot_synergies`).

:class:`SynergyMapping` (registered as ``auto``) maps in synergy space: the human synergies
``S_h`` (PCA of the human postures ``Q_h``, first ``k``) give each posture's coordinates
``z = S_h^T (q_h - mu_h)``; the robot synergies *inherited* from them are the least-squares
fit of the mapped postures on those same coordinates,
``S_r = argmin || (Q_r - mu_r) - Z S_r^T ||`` (so that the c-th robot synergy is what the
c-th human synergy becomes on the robot), and a human posture maps to
``q_r = clip(mu_r + S_r z)``. High-level code that speaks ``z`` thus drives any hand: this is
the synergy-level mapping of seed 000 slides 2-5 and seed 001 §1.2. One frame costs two small
matrix-vector products.
"""

from __future__ import annotations

import warnings

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handsdvi.errors import DataError
from handsdvi.kinematics.grasp_postures import primitive_posture
from handsdvi.kinematics.paradigmatic import ParadigmaticHand
from handsdvi.mapping.base import HandMapping, HandPair, make_mapping
from handsdvi.synergy import SynergyBasis

__all__ = ["SynergyMapping", "default_human_postures", "robot_synergies"]

FloatArray = NDArray[np.float64]


def robot_synergies(
    mapping: HandMapping, Q_human: ArrayLike, n_components: int | None = None
) -> SynergyBasis:
    """PCA of the human postures ``Q_human`` (N, 20) mapped onto the robot."""
    mapping.reset()
    Q_r = mapping.map_many(Q_human)
    return SynergyBasis.fit(
        Q_r, n_components=n_components, names=mapping.robot.joint_names, space="joint"
    )


def default_human_postures(n: int = 15) -> FloatArray:
    """Postures spanned by the grasp primitives (:mod:`handsdvi.kinematics.grasp_postures`).

    Power, intermediate and precision closings (precision 0, 0.5, 1), each with spreads
    -0.5, 0, 0.5, sampled at ``n`` closures from a pre-shape (-0.5) to a squeeze (1.4), clipped
    to the paradigmatic hand's limits: (9 n, 20) rad. The closure scales the spread too, as in
    the reach-to-grasp generator.
    """
    lim = ParadigmaticHand().limits
    Q = [
        np.clip(primitive_posture(float(c), p, sp * float(c)), lim[:, 0], lim[:, 1])
        for p in (0.0, 0.5, 1.0)
        for sp in (-0.5, 0.0, 0.5)
        for c in np.linspace(-0.5, 1.4, n)
    ]
    return np.array(Q)


class SynergyMapping(HandMapping):
    """Synergy-space mapping with robot synergies inherited from the human's (module docstring).

    Parameters
    ----------
    pair : HandPair
    postures : array_like, shape (N, 20), optional
        Human postures to learn from; default :func:`default_human_postures`.
    base : str
        The mapping that carries the postures onto the robot (``joint`` by default).
    n_synergies : int
        ``k``, the number of synergies kept.

    Raises
    ------
    DataError
        Postures of the wrong shape or non-finite, fewer than ``k + 1`` of them, ``k`` out of
        1..19, or ``base`` itself ``auto``.
    """

    name = "auto"

    def __init__(
        self,
        pair: HandPair,
        postures: ArrayLike | None = None,
        base: str = "joint",
        n_synergies: int = 3,
    ) -> None:
        super().__init__(pair)
        if base == self.name:
            raise DataError("auto mapping: base must be another mapping (joint, fingertip, ...)")
        Q_h = default_human_postures() if postures is None else np.asarray(postures, float)
        k = int(n_synergies)
        if Q_h.ndim != 2 or Q_h.shape[1] != 20 or not np.all(np.isfinite(Q_h)):
            raise DataError(
                f"postures: expected a finite (N, 20) array of paradigmatic postures, got shape "
                f"{Q_h.shape}"
            )
        if not 1 <= k <= 19 or Q_h.shape[0] <= k:
            raise DataError(
                f"n_synergies: expected 1..19 and fewer than the {Q_h.shape[0]} postures, got {k}"
            )
        inner = make_mapping(base, pair)
        inner.reset()
        Q_r = inner.map_many(Q_h)
        with warnings.catch_warnings():  # joints the postures keep still are expected
            warnings.filterwarnings("ignore", message="constant columns")
            self.human = SynergyBasis.fit(Q_h, n_components=k, space="joint")
        Z = self.human.project(Q_h)
        self.mean_r = Q_r.mean(axis=0)
        St, *_ = np.linalg.lstsq(Z - Z.mean(axis=0), Q_r - self.mean_r, rcond=None)
        self.mean_r = self.mean_r - Z.mean(axis=0) @ St  # the offset for z = 0
        self.S_r: FloatArray = np.ascontiguousarray(St.T)  # (n, k)
        self.base = base
        self._z = np.empty(k)

    def synergies(self) -> SynergyBasis:
        """The robot's inherited synergies, as a basis (columns not normalised)."""
        return SynergyBasis.from_matrix(
            self.S_r, self.mean_r, names=self.robot.joint_names, space="joint"
        )

    def map(self, q_h: FloatArray, out: FloatArray | None = None) -> FloatArray:
        """``clip(mu_r + S_r S_h^T (q_h - mu_h))``."""
        z = self.human.project(q_h, out=self._z)
        q: FloatArray = np.empty(self.mean_r.size) if out is None else out
        np.dot(self.S_r, z, out=q)
        q += self.mean_r
        np.clip(q, self.robot.lower, self.robot.upper, out=q)
        return q
