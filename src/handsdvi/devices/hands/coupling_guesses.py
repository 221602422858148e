"""Couplings a model does not state, or states wrongly: the guesses, each reported.

Mirrored pairs (the Barrett hand's spread)
------------------------------------------
A URDF may couple two joints without saying so: the Barrett BH8 spreads fingers 1 and 2 about the
palm by one motor, and its URDF gives them only mirrored ranges (``[-pi, 0]`` and ``[0, pi]``).
:func:`mirrored_pairs` guesses such a coupling when two otherwise independent joints hang from the
same body, share their type and axis direction (parallel within 0.5 degrees), and have mirrored,
one-sided ranges: ``(lo_b, hi_b) = (-hi_a, -lo_a)`` within 1 % of the range, with the range off
centre (``|lo + hi| > 0.25 (hi - lo)``; symmetric ranges such as the abduction joints of Allegro or
LEAP are never paired). The guess is ``q_b = -q_a`` and the loader reports it as a warning;
``detect_couplings: false`` in the hand file turns it off, ``couplings`` there overrides it.

Mirrored mimics (the left Schunk SVH)
-------------------------------------
A mirrored model (a left hand made from a right one) may negate a coupled joint's range but keep
the mimic's multiplier: the leader's range then maps entirely outside the follower's limits,
while with the opposite sign it maps onto them (90 % overlap both ways). Such a multiplier,
declared by the model (not the hand file), is negated; :func:`fix_mirrored_mimics` says so.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from handsdvi.devices.hands.couplings import DeclaredCoupling
from handsdvi.devices.hands.model import Coupling

__all__ = ["JointFacts", "fix_mirrored_mimics", "joint_facts", "mirrored_pairs"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class JointFacts:
    """What :func:`mirrored_pairs` needs of a joint (compiled model, reference posture)."""

    name: str
    kind: int
    parent_body: int
    axis: tuple[float, float, float]
    lower: float
    upper: float
    limited: bool


def joint_facts(
    model: Any, mj: Any, names: Sequence[str], joint_ids: Sequence[int], lim: FloatArray
) -> list[JointFacts]:
    """:class:`JointFacts` of the given joints (axes in their parent body's frame).

    Parameters
    ----------
    model : mujoco.MjModel
    mj : module
        ``mujoco``.
    names : sequence of str
        Joint names.
    joint_ids : sequence of int
        Their ids.
    lim : ndarray, shape (len(names), 2)
        Their limits.
    """
    out = []
    for i, (j, k) in enumerate(zip(names, joint_ids, strict=True)):
        body = int(model.jnt_bodyid[k])
        R = np.empty(9)
        mj.mju_quat2Mat(R, model.body_quat[body])
        axis = R.reshape(3, 3) @ model.jnt_axis[k]
        out.append(
            JointFacts(
                j,
                int(model.jnt_type[k]),
                int(model.body_parentid[body]),
                (float(axis[0]), float(axis[1]), float(axis[2])),
                float(lim[i, 0]),
                float(lim[i, 1]),
                True,
            )
        )
    return out


def mirrored_pairs(facts: Sequence[JointFacts]) -> list[tuple[str, str]]:
    """Guess mirrored coupled pairs (see the module docstring).

    Parameters
    ----------
    facts : sequence of JointFacts
        The candidate (independent) joints, in joint order; axes in the world frame at the
        reference posture.

    Returns
    -------
    list of (leader, follower)
        Each pair means ``q[follower] = -q[leader]``; a joint is in at most one pair.
    """
    used: set[str] = set()
    pairs = []
    for ia, a in enumerate(facts):
        if a.name in used or not a.limited:
            continue
        span = a.upper - a.lower
        if span <= 0 or abs(a.lower + a.upper) <= 0.25 * span:
            continue
        for b in facts[ia + 1 :]:
            if (
                b.name in used
                or not b.limited
                or (b.kind, b.parent_body) != (a.kind, a.parent_body)
            ):
                continue
            if float(np.dot(a.axis, b.axis)) < np.cos(np.radians(0.5)):
                continue
            tol = 0.01 * span + 1e-9
            if abs(b.lower + a.upper) <= tol and abs(b.upper + a.lower) <= tol:
                pairs.append((a.name, b.name))
                used.update((a.name, b.name))
                break
    return pairs


def _overlap(
    m: float, o: float, leader: tuple[float, float], follower: tuple[float, float]
) -> tuple[float, float, float]:
    """Overlap of ``m * leader + o`` with ``follower``, and the two interval lengths."""
    a, b = sorted((m * leader[0] + o, m * leader[1] + o))
    return min(b, follower[1]) - max(a, follower[0]), b - a, follower[1] - follower[0]


def fix_mirrored_mimics(
    declared: dict[str, DeclaredCoupling],
    couplings: Sequence[Coupling],
    lim: FloatArray,
    joints: Sequence[str],
    warn: list[str],
) -> bool:
    """Flip the sign of model mimics whose follower limits are the mirror image of the leader's.

    A mirrored model (a left hand made from a right one) may negate a coupled joint's range but
    keep the mimic's multiplier: then the leader's range maps entirely outside the follower's
    limits, while with the opposite sign it maps onto them (90 % overlap both ways). Such a
    multiplier (declared by the model, not the hand file) is negated, with a warning. Returns
    whether anything changed.
    """
    idx = {j: i for i, j in enumerate(joints)}
    changed = False
    for c in couplings:
        dc = declared.get(c.joint)
        if c.leader is None or dc is None or dc.leader != c.leader or dc.source == "the hand file":
            continue
        flo, fhi = lim[idx[c.joint]]
        llo, lhi = lim[idx[c.leader]]

        ov, span_img, span_f = _overlap(c.multiplier, c.offset, (llo, lhi), (flo, fhi))
        if ov > 0.0 or span_img <= 0.0 or span_f <= 0.0:
            continue
        ov2, _, _ = _overlap(-c.multiplier, c.offset, (llo, lhi), (flo, fhi))
        if ov2 >= 0.9 * span_img and ov2 >= 0.9 * span_f:
            declared[c.joint] = DeclaredCoupling(
                c.joint, c.leader, -dc.multiplier, dc.offset, f"{dc.source}, sign corrected"
            )
            warn.append(
                f"the {dc.source} of {c.joint!r} (multiplier {dc.multiplier:g} on {c.leader!r}) "
                f"drives it outside its limits [{flo:.4g}, {fhi:.4g}], which are the mirror "
                f"image of the range the leader gives: the sign looks wrong (a mirrored model). "
                f"Using multiplier {-dc.multiplier:g}; set `couplings` in the hand file to "
                "override."
            )
            changed = True
    return changed
