"""Joint couplings: from declared mimics to the reduced actuation space ``q = C a + d``.

A coupling says ``q_f = multiplier * q_l + offset``: joint ``f`` follows joint ``l``. They come
from URDF ``<mimic>``, MJCF joint equalities (``polycoef`` ``a0 + a1 x``), the hand file's
``couplings``, or, as stated guesses, from :mod:`.coupling_guesses`. :func:`resolve_couplings`
follows chains (``f`` mimics ``g`` which mimics ``l``) to an independent joint and composes them,
``q_f = m_f (m_g q_l + o_g) + o_f``, then builds the coupling matrix: independent joints are the
actuator coordinates, in joint order, so ``C`` has one identity entry per independent joint and
``multiplier`` entries for the followers (seed 000: a device encapsulates how its reduced
coordinates become joints).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from handsdvi.devices.hands.model import Coupling
from handsdvi.errors import ModelError

__all__ = [
    "CouplingModel",
    "DeclaredCoupling",
    "actuation_ranges",
    "model_equalities",
    "resolve_couplings",
]

FloatArray = NDArray[np.float64]

_HINT = (
    "Add to the hand file `couplings: [{{joint: {j}, leader: <an independent movable joint>, "
    "multiplier: 1.0, offset: 0.0}}]`, or `{{joint: {j}, leader: null}}` to make {j} independent."
)


@dataclass(frozen=True)
class DeclaredCoupling:
    """A coupling as declared: ``q[joint] = multiplier * q[leader] + offset``.

    ``leader=None`` locks ``joint`` at ``offset``; ``source`` says where it was declared (for
    messages).
    """

    joint: str
    leader: str | None
    multiplier: float
    offset: float
    source: str


@dataclass(frozen=True)
class CouplingModel:
    """The resolved couplings of a hand.

    Attributes
    ----------
    independent : tuple of str
        The actuator coordinates (independent joints), in joint order.
    C : ndarray, shape (n, n_a)
        ``q = C a + d``.
    d : ndarray, shape (n,)
        Offsets (joint units).
    couplings : tuple of Coupling
        One per follower, its leader resolved to an independent joint.
    """

    independent: tuple[str, ...]
    C: FloatArray
    d: FloatArray
    couplings: tuple[Coupling, ...]


def resolve_couplings(
    joints: Sequence[str], declared: Mapping[str, DeclaredCoupling], non_hand: Mapping[str, str]
) -> CouplingModel:
    """Resolve declared couplings into ``q = C a + d``.

    Parameters
    ----------
    joints : sequence of str
        The ``n`` hand joints, in order.
    declared : mapping of str to DeclaredCoupling
        By follower joint (a hand joint).
    non_hand : mapping of str to str
        Joints of the model that are not hand joints, with the reason (``"fixed"``,
        ``"ignored"``...), for messages.

    Returns
    -------
    CouplingModel
        Independent joints, ``C``, ``d`` and the resolved couplings.

    Raises
    ------
    ModelError
        A leader that is not a movable hand joint (the chain never reaches an independent
        joint), a loop of mimics (``A`` mimics ``B`` mimics ``A``), or no independent joint.
    """
    index = {j: i for i, j in enumerate(joints)}
    resolved: dict[str, tuple[str | None, float, float]] = {}
    for f in joints:
        if f not in declared:
            continue
        chain = [f]
        mult, off = 1.0, 0.0
        cur = f
        while cur in declared:
            c = declared[cur]
            if c.leader is None:
                mult, off = 0.0, mult * c.offset + off
                leader: str | None = None
                break
            if c.leader not in index:
                why = non_hand.get(c.leader, "not a joint of the model")
                raise ModelError(
                    f"joint {cur!r} mimics {c.leader!r} ({c.source}), which is not a movable hand "
                    f"joint ({why}): the mimic chain {' -> '.join([*chain, c.leader])} never "
                    "reaches an independent joint. Expected every chain to end at a movable joint "
                    "that mimics nothing. " + _HINT.format(j=cur)
                )
            # q_cur = m q_leader + o, and q_f = mult q_cur + off
            mult, off = mult * c.multiplier, mult * c.offset + off
            if c.leader in chain:
                loop = " -> ".join([*chain[chain.index(c.leader) :], c.leader])
                raise ModelError(
                    f"mimic loop {loop}: these joints follow each other and none is "
                    "independent, so nothing can drive them. Expected every chain to end at a "
                    "joint that mimics nothing. " + _HINT.format(j=c.leader)
                )
            chain.append(c.leader)
            cur = c.leader
        else:
            leader = cur
        resolved[f] = (leader, mult, off)
    independent = tuple(j for j in joints if j not in resolved)
    if not independent:
        raise ModelError(
            f"every hand joint is coupled to another ({sorted(resolved)}); expected at least one "
            "independent joint to drive the hand. " + _HINT.format(j=joints[0])
        )
    col = {j: k for k, j in enumerate(independent)}
    n = len(joints)
    C = np.zeros((n, len(independent)))
    d = np.zeros(n)
    couplings = []
    for j in joints:
        i = index[j]
        if j in col:
            C[i, col[j]] = 1.0
            continue
        leader, mult, off = resolved[j]
        if leader is not None:
            C[i, col[leader]] = mult
        d[i] = off
        couplings.append(Coupling(j, leader, float(mult), float(off)))
    return CouplingModel(independent, C, d, tuple(couplings))


def model_equalities(
    model: Any, mj: Any, joint_names: Sequence[str]
) -> tuple[dict[str, DeclaredCoupling], dict[str, int], list[str]]:
    """The active joint equalities of a compiled model as declared couplings.

    MuJoCo's joint equality reads ``q1 - q1_0 = a0 + a1 (q2 - q2_0)`` (plus higher terms, which
    are dropped with a warning); with the reference posture ``qpos0`` that is the coupling
    ``q1 = a1 q2 + (q1_0 + a0 - a1 q2_0)``.

    Returns
    -------
    declared : dict of str to DeclaredCoupling
        By follower joint.
    eq_ids : dict of str to int
        The equality id of each.
    warnings : list of str
    """
    declared: dict[str, DeclaredCoupling] = {}
    eq_ids: dict[str, int] = {}
    warn = []
    for e in range(model.neq):
        if int(model.eq_type[e]) != int(mj.mjtEq.mjEQ_JOINT) or not model.eq_active0[e]:
            continue
        j1, j2 = int(model.eq_obj1id[e]), int(model.eq_obj2id[e])
        a = model.eq_data[e][:5]
        f = joint_names[j1]
        q1 = float(model.qpos0[model.jnt_qposadr[j1]])
        if j2 < 0:
            declared[f] = DeclaredCoupling(f, None, 0.0, q1 + float(a[0]), "model equality")
        else:
            q2 = float(model.qpos0[model.jnt_qposadr[j2]])
            off = q1 + float(a[0]) - float(a[1]) * q2
            declared[f] = DeclaredCoupling(f, joint_names[j2], float(a[1]), off, "model equality")
            if np.any(np.abs(a[2:5]) > 0):
                warn.append(
                    f"the joint equality of {f!r} is a polynomial; its coupling is linearised "
                    "to the constant and linear terms (a0, a1)."
                )
        eq_ids[f] = e
    return declared, eq_ids, warn


def actuation_ranges(
    C: FloatArray, d: FloatArray, lim: FloatArray, joints: Sequence[str], independent: Sequence[str]
) -> tuple[FloatArray, dict[str, tuple[float, float]], list[str]]:
    """Ranges of the actuator coordinates: the leaders' ranges, narrowed for coupled joints.

    A leader's range is narrowed so that no joint coupled to it leaves its own limits. A coupled
    joint whose limits its leader cannot reach at all (an inconsistent model) keeps the
    coupling: its limits become the image of the leader's range, returned as overrides (and
    written into ``lim``).

    Returns
    -------
    ranges : ndarray, shape (n_a, 2)
    overrides : dict of str to (float, float)
        New limits of coupled joints.
    warnings : list of str
    """
    idx = {j: i for i, j in enumerate(joints)}
    ctrl = np.array([lim[idx[j]] for j in independent], dtype=float).reshape(-1, 2)
    overrides: dict[str, tuple[float, float]] = {}
    warn = []
    for k, lead in enumerate(independent):
        lo, hi = ctrl[k]
        for i in (int(x) for x in np.flatnonzero(C[:, k])):
            if joints[i] == lead:
                continue
            m = C[i, k]
            a, b = sorted(((lim[i, 0] - d[i]) / m, (lim[i, 1] - d[i]) / m))
            if b <= ctrl[k, 0] or a >= ctrl[k, 1]:
                img = sorted((m * ctrl[k, 0] + d[i], m * ctrl[k, 1] + d[i]))
                warn.append(
                    f"joint {joints[i]!r} follows {lead!r} (multiplier {m:g}), but its limits "
                    f"[{lim[i, 0]:.4g}, {lim[i, 1]:.4g}] are out of reach of {lead!r}'s range "
                    f"[{ctrl[k, 0]:.4g}, {ctrl[k, 1]:.4g}]: the model is inconsistent. The "
                    f"coupling wins: its limits become [{img[0]:.4g}, {img[1]:.4g}]. Fix the "
                    "model, or set `limits` or `couplings` in the hand file."
                )
                overrides[joints[i]] = (float(img[0]), float(img[1]))
                lim[i] = img
                continue
            lo, hi = max(lo, a), min(hi, b)
        span = ctrl[k, 1] - ctrl[k, 0]
        if span - (hi - lo) > 0.02 * span:
            warn.append(
                f"the servo range of {lead!r} is narrowed to [{lo:.4g}, {hi:.4g}] so that the "
                "joints coupled to it stay within their limits."
            )
        ctrl[k] = lo, hi
    return ctrl, overrides, warn
