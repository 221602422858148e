"""The grasp matrix G and the hand Jacobian J of a set of contacts (seed 000, slide 8).

With ``lambda`` (d,) the stacked transmitted contact components of :mod:`.contacts` (forces and
moments the hand applies to the object, world frame), ``w`` (6,) the external wrench on the
object, ``tau`` (n,) the joint torques, ``nu`` (6,) the object twist and ``q_dot`` (n,) the joint
velocities, the fundamental equations of slide 8 are::

    G lambda + w = 0          (object equilibrium)       tau = J^T lambda   (hand equilibrium)
    G^T nu                    (object contact twists)    J q_dot           (hand contact twists)

Contact ``i`` contributes the blocks ``G_i = Gt_i H_i^T`` and ``J_i = H_i Jt_i`` with ``H_i`` its
selection matrix (:func:`~.contacts.selection_matrix`) and

* ``Gt_i = [[I3, 0], [[c_i - o]x, I3]]`` (6 x 6): a force ``f`` at ``c_i`` and a moment ``m``
  give the wrench ``[f; (c_i - o) x f + m]`` about the object centre ``o``;
* ``Jt_i = [Jv_i; Jw_i]`` (6 x n): the velocity of the point of the link at ``c_i`` and the
  angular velocity of the link, ``Jv[:, j] = z_j x (c_i - p_j)``, ``Jw[:, j] = z_j`` for the
  joints ``j`` of the contact's finger up to its segment (zero columns elsewhere), with ``z_j``
  the joint axis and ``p_j`` its origin in the palm frame.

The contact point is fixed on its link, so ``J`` is the derivative of that material point's
position (and of the link's orientation), which the finite-difference tests check.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handsdvi.errors import DataError, HandsDviWarning
from handsdvi.grasp.contacts import (
    Contact,
    check_contacts_on_hand,
    contact_offsets,
    selection_matrix,
)
from handsdvi.kinematics.paradigmatic import FINGER_NAMES, ParadigmaticHand

__all__ = [
    "contact_points_moved",
    "grasp_matrix",
    "hand_jacobian",
    "skew",
]

FloatArray = NDArray[np.float64]

_JOINTS_PER_FINGER = 4
_SINGULAR_RATIO = 1e-3  # sigma_min / sigma_max of a contact's own Jacobian block


def skew(v: ArrayLike) -> FloatArray:
    """Cross-product matrix ``[v]x`` with ``[v]x a = v x a``; (3,) -> (3, 3)."""
    x, y, z = np.asarray(v, dtype=np.float64)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def _check_contacts(contacts: Sequence[Contact]) -> tuple[Contact, ...]:
    cs = tuple(contacts)
    if not cs:
        raise DataError("contacts: expected at least one Contact, got none.")
    for i, c in enumerate(cs):
        if not isinstance(c, Contact):
            raise DataError(
                f"contacts[{i}]: expected a handsdvi.grasp.Contact, got {type(c).__name__}."
            )
    return cs


def grasp_matrix(contacts: Sequence[Contact], center: ArrayLike) -> FloatArray:
    """Grasp matrix G: object wrench from the stacked contact components (seed 000 slide 8).

    Parameters
    ----------
    contacts : sequence of Contact
        ``nc`` contacts with ``d = sum(d_i)`` transmitted components.
    center : array_like, shape (3,)
        Object reference point ``o`` (m), palm frame, about which moments are taken.

    Returns
    -------
    ndarray, shape (6, d)
        ``w_contacts = G lambda``: rows force (N) then moment about ``o`` (N m); the columns
        follow the stacked components (contact by contact, forces ``x, y, z`` first).

    Raises
    ------
    DataError
        No contacts, or a centre that is not 3 finite numbers.
    """
    cs = _check_contacts(contacts)
    o = np.asarray(center, dtype=np.float64).reshape(-1)
    if o.shape != (3,) or not np.all(np.isfinite(o)):
        raise DataError(f"center: expected 3 finite numbers (m), got {center!r}.")
    off = contact_offsets(cs)
    G = np.zeros((6, off[-1]))
    for i, c in enumerate(cs):
        Gt = np.eye(6)
        Gt[3:, :3] = skew(c.point - o)
        G[:, off[i] : off[i + 1]] = Gt @ selection_matrix(c).T
    return G


def _expand_columns(hand: ParadigmaticHand, J20: FloatArray) -> FloatArray:
    return J20 if hand.variant == "20dof" else J20 @ hand.coupling


def body_hand_jacobian(hand: Any, q: ArrayLike, contacts: Sequence[Contact]) -> FloatArray:
    """Hand Jacobian of an imported hand: contacts on its named bodies (slide 8).

    ``hand`` provides ``joint_names`` and ``point_jacobians(q, bodies, points)`` (the twist of
    each contact's body at the contact point, palm frame), as
    :class:`~handsdvi.devices.hands.ImportedHand` does through MuJoCo's ``mj_jac``.

    Returns
    -------
    ndarray, shape (d, n)
        Selected contact twists per joint velocity, ``n`` = the hand's joints.

    Raises
    ------
    DataError
        A posture of the wrong size or not finite; a contact given as a finger segment.
    """
    n = len(hand.joint_names)
    qa = np.asarray(q, dtype=np.float64).reshape(-1)
    if qa.shape != (n,) or not np.all(np.isfinite(qa)):
        raise DataError(f"q: expected {n} finite joint positions of {hand.name}, got {qa.shape}")
    bad = [c.name for c in contacts if c.on_paradigmatic]
    if bad:
        raise DataError(
            f"contacts {bad} name paradigmatic finger segments; on {hand.name} give the body "
            "(Contact.on_body(name, point, normal))"
        )
    Jt = hand.point_jacobians(qa, [c.finger for c in contacts], [c.point for c in contacts])
    off = contact_offsets(contacts)
    J = np.zeros((off[-1], n))
    for i, c in enumerate(contacts):
        J[off[i] : off[i + 1]] = selection_matrix(c) @ Jt[i]
    return J


def hand_jacobian(
    hand: ParadigmaticHand | Any,
    q: ArrayLike,
    contacts: Sequence[Contact],
    *,
    check: bool = True,
) -> FloatArray:
    """Hand Jacobian J: contact-point twists (selected) from joint velocities (slide 8).

    Parameters
    ----------
    hand : ParadigmaticHand or ImportedHand
        20- or 15-DoF human hand (contacts on finger segments), or an imported robot hand
        (contacts on its bodies, :func:`body_hand_jacobian`).
    q : array_like, shape (n,)
        Posture (rad) at which the contacts are given.
    contacts : sequence of Contact
        ``nc`` contacts, ``d`` components in total.
    check : bool, optional
        Validate ``q`` and warn (:class:`HandsDviWarning`) about contacts far from their link
        and about contacts at a kinematic singularity (default True).

    Returns
    -------
    ndarray, shape (d, n)
        ``H Jt``: rows as the stacked components (velocity m/s per rad/s, then angular velocity
        for soft/complete contacts), columns the hand's joints (``J20 @ C`` for 15 DoF). A contact
        on segment ``s`` of a finger has non-zero entries only in that finger's joints ``0..s``;
        a palm contact has a zero row block.

    Raises
    ------
    DataError
        Bad posture or contact list.

    Warns
    -----
    HandsDviWarning
        A contact point more than 3 cm from its segment's axis; a contact whose own Jacobian
        block (its finger's joints up to the segment) has ``sigma_min / sigma_max < 1e-3`` or
        lower rank than ``min(3, joints)`` (a singular configuration, e.g. a straight finger:
        the contact cannot move along the finger).
    """
    cs = _check_contacts(contacts)
    if not isinstance(hand, ParadigmaticHand):
        return body_hand_jacobian(hand, q, cs)
    off_hand = [c.name for c in cs if not c.on_paradigmatic]
    if off_hand:
        raise DataError(
            f"contacts {off_hand} name bodies, not finger segments: the paradigmatic hand needs "
            "finger + segment (e.g. Contact('index', 'distal', ...))"
        )
    qa = hand.check_q(q) if check else np.asarray(q, dtype=np.float64)
    if check:
        check_contacts_on_hand(hand, qa, cs)
    frames = hand.segment_frames(qa)
    chains = hand.chains
    off = contact_offsets(cs)
    J20 = np.zeros((off[-1], _JOINTS_PER_FINGER * len(FINGER_NAMES)))
    for i, c in enumerate(cs):
        if c.finger == "palm":
            continue
        W = frames[c.finger]
        k = FINGER_NAMES.index(c.finger)
        njs = c.segment_index + 1
        R = W[:njs, :3, :3]
        z = np.einsum("jab,jb->ja", R, chains[c.finger].axes[:njs])  # (njs, 3) world axes
        p = W[:njs, :3, 3]
        Jt = np.zeros((6, njs))
        Jt[:3] = np.cross(z, c.point - p).T
        Jt[3:] = z.T
        if check:
            _warn_singular(i, c, Jt[:3])
        J20[off[i] : off[i + 1], 4 * k : 4 * k + njs] = selection_matrix(c) @ Jt
    return _expand_columns(hand, J20)


def _warn_singular(i: int, c: Contact, Jv: FloatArray) -> None:
    sv = np.linalg.svd(Jv, compute_uv=False)
    expected = min(3, Jv.shape[1])
    smax = float(sv[0]) if sv.size else 0.0
    smin = float(sv[expected - 1]) if sv.size >= expected else 0.0
    if smax <= 0.0 or smin < _SINGULAR_RATIO * smax:
        warnings.warn(
            f"contact {i} ({c.name}) is at a singular configuration: the position Jacobian of "
            f"its {Jv.shape[1]} joints has singular values {np.round(sv, 6).tolist()} (m/rad), "
            f"rank below {expected}; the contact cannot move in some direction (a straight "
            "finger?). Flex the finger a little or accept that no joint can load that direction",
            HandsDviWarning,
            stacklevel=3,
        )


def contact_points_moved(
    hand: ParadigmaticHand, q0: ArrayLike, contacts: Sequence[Contact], q: ArrayLike
) -> FloatArray:
    """Positions at posture ``q`` of the material points of the links at the contacts at ``q0``.

    Each contact point is fixed in its segment's frame at ``q0`` and carried to ``q`` (a palm
    contact stays put). Used to check :func:`hand_jacobian` by finite differences.

    Parameters
    ----------
    hand : ParadigmaticHand
    q0 : array_like, shape (n,)
        Posture (rad) at which the contacts are given.
    contacts : sequence of Contact
    q : array_like, shape (n,)
        Another posture (rad).

    Returns
    -------
    ndarray, shape (nc, 3)
        Points (m), palm frame.
    """
    cs = _check_contacts(contacts)
    F0 = hand.segment_frames(np.asarray(q0, dtype=np.float64))
    F1 = hand.segment_frames(np.asarray(q, dtype=np.float64))
    out = np.empty((len(cs), 3))
    for i, c in enumerate(cs):
        if c.finger == "palm":
            out[i] = c.point
            continue
        T0, T1 = F0[c.finger][c.segment_index], F1[c.finger][c.segment_index]
        local = T0[:3, :3].T @ (c.point - T0[:3, 3])
        out[i] = T1[:3, :3] @ local + T1[:3, 3]
    return out
