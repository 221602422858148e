"""A subject's hand geometry: the paradigmatic hand with its own segment lengths and bases.

The :class:`~handsdvi.kinematics.paradigmatic.ParadigmaticHand` scales every segment by one
hand length with the Buchholz ratios. A real hand does not follow the ratios exactly, and the
motion-capture tracker of seed 000 slide 41 ("kinematic hand model that best fits experimental
data", "model parameters estimation") needs the subject's own lengths. :class:`HandGeometry`
keeps the paradigmatic hand's joint axes, fan angles and the thumb's pronation, and replaces

* ``lengths`` (5, 3): per chain (thumb, index, middle, ring, little), the lengths (m) of the
  three moving segments: thumb metacarpal, proximal, distal; finger proximal, middle, distal;
* ``bases`` (5, 3): the position (m, palm frame) of each chain's first joint: the thumb CMC and
  the finger MCP joints (the finger metacarpals are part of the rigid palm).

Segment row ``r`` of :meth:`~handsdvi.kinematics.paradigmatic.ParadigmaticHand.segment_frames`
(``r = 1, 2, 3``) runs along the local ``x`` axis of frame ``r`` for ``lengths[k, r - 1]``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handsdvi.errors import DataError
from handsdvi.kinematics import ChainStack, ParadigmaticHand, SerialChain

__all__ = ["HandGeometry"]

FloatArray = NDArray[np.float64]


def _frozen(a: ArrayLike, name: str) -> FloatArray:
    arr = np.array(a, dtype=float)
    if arr.shape != (5, 3):
        raise DataError(
            f"{name}: expected shape (5, 3) (thumb, index, middle, ring, little x 3), "
            f"got {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        raise DataError(f"{name}: expected finite values, got {arr.tolist()}")
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class HandGeometry:
    """Segment lengths and chain bases of one hand (a frozen value).

    Parameters
    ----------
    lengths : array_like, shape (5, 3)
        Moving segment lengths (m), rows thumb .. little; each in (0, 0.15].
    bases : array_like, shape (5, 3)
        First-joint positions (m) in the palm frame.
    hand_length : float
        Hand length (m) of the paradigmatic hand it derives from (scales the palm markers).

    Raises
    ------
    DataError
        Wrong shapes, non-finite values, or a length outside (0, 0.15] m.

    Notes
    -----
    A value: equal when the hand length and both arrays are equal.
    """

    lengths: FloatArray
    bases: FloatArray
    hand_length: float = 0.19
    _stack: ChainStack = field(init=False, repr=False, compare=False)
    _axes: FloatArray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        lengths = _frozen(self.lengths, "lengths")
        bases = _frozen(self.bases, "bases")
        if np.any(lengths <= 0.0) or np.any(lengths > 0.15):
            raise DataError(
                f"lengths: expected segment lengths in (0, 0.15] m, got {lengths.round(4).tolist()}"
                "; give metres"
            )
        hand = ParadigmaticHand(self.hand_length)
        chains = []
        for k, chain in enumerate(hand.chains.values()):
            origins = np.array(chain.origins)  # (4, 4, 4)
            origins[0, :3, 3] = bases[k]
            origins[2, :3, 3] = (lengths[k, 0], 0.0, 0.0)
            origins[3, :3, 3] = (lengths[k, 1], 0.0, 0.0)
            tip = (lengths[k, 2], 0.0, 0.0)
            chains.append(SerialChain(origins, chain.axes, tip, chain.joint_names))
        axes = np.stack([c.axes for c in chains])  # (5, 4, 3)
        axes.setflags(write=False)
        object.__setattr__(self, "lengths", lengths)
        object.__setattr__(self, "bases", bases)
        object.__setattr__(self, "hand_length", hand.hand_length)
        object.__setattr__(self, "_stack", ChainStack(chains))
        object.__setattr__(self, "_axes", axes)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, HandGeometry):
            return NotImplemented
        return (
            self.hand_length == other.hand_length
            and np.array_equal(self.lengths, other.lengths)
            and np.array_equal(self.bases, other.bases)
        )

    def __hash__(self) -> int:
        return hash((self.hand_length, self.lengths.tobytes(), self.bases.tobytes()))

    @classmethod
    def nominal(cls, hand: ParadigmaticHand | None = None) -> HandGeometry:
        """The geometry of a paradigmatic hand (Buchholz ratios; default 0.19 m)."""
        hand = hand if hand is not None else ParadigmaticHand()
        seg = hand.segment_lengths
        lengths = [seg["thumb"], *(seg[f][1:] for f in hand.finger_names[1:])]
        return cls(np.array(lengths), hand.base_positions, hand.hand_length)

    def perturbed(
        self, rng: np.random.Generator, length_sd: float = 0.06, base_sd: float = 0.002
    ) -> HandGeometry:
        """A simulated subject: lengths times ``1 + N(0, length_sd)``, bases + ``N(0, base_sd)`` m.

        The relative length spread (default 6 %) is of the order of the residuals of
        Buchholz et al.'s length regressions; the base spread (2 mm) of a knuckle's position.
        """
        scale = 1.0 + length_sd * rng.standard_normal((5, 3))
        return HandGeometry(
            self.lengths * np.clip(scale, 0.7, 1.3),
            self.bases + base_sd * rng.standard_normal((5, 3)),
            self.hand_length,
        )

    @property
    def stack(self) -> ChainStack:
        """The five 4-joint chains (thumb first) in the palm frame."""
        return self._stack

    @property
    def axes(self) -> FloatArray:
        """Joint axes in their own frames, shape (5, 4, 3), read-only."""
        return self._axes

    def frames(self, q: ArrayLike) -> FloatArray:
        """Joint and tip frames, shape (..., 5, 5, 4, 4), for angles ``q`` (..., 20) in rad."""
        qa = np.asarray(q, dtype=float)
        return self._stack.frames(qa.reshape(*qa.shape[:-1], 5, 4))
