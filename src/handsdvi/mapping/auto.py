"""Robot-hand synergies computed automatically: PCA of human postures mapped into the robot.

Postures of the paradigmatic hand (a recording, or the built-in reach-to-grasp generator)
are mapped one by one onto the robot (any :class:`~handsdvi.mapping.base.HandMapping`), and the
robot joint positions are fitted by :meth:`SynergyBasis.fit` (seed 003 eq. 5-10): the robot's
own postural synergies, in its joint space, inherited from the human's.
"""

from __future__ import annotations

from numpy.typing import ArrayLike

from handsdvi.mapping.base import HandMapping
from handsdvi.synergy import SynergyBasis

__all__ = ["robot_synergies"]


def robot_synergies(
    mapping: HandMapping, Q_human: ArrayLike, n_components: int | None = None
) -> SynergyBasis:
    """PCA of the human postures ``Q_human`` (N, 20) mapped onto the robot."""
    mapping.reset()
    Q_r = mapping.map_many(Q_human)
    return SynergyBasis.fit(
        Q_r, n_components=n_components, names=mapping.robot.joint_names, space="joint"
    )
