"""The grasp suite's planner: where a hand should meet an object, from its closing motion.

Three stages (the grasp suite's module docstring, :mod:`handsdvi.studies.grasp_suite`, tells how the
trial uses them): :func:`plan_grasp` proposes placements from a point cloud of the hand's
collision geometry along the closing motion; :func:`rank_plans` re-ranks them in the trial's
MuJoCo scene with ``mj_geomDistance``; the trial then tries the best few in short simulations.
A *closing motion* is anything with ``A`` (actuator postures, (N, n_a)) and ``c`` (their
closures, (N,)); an *object* anything with ``half_width`` (m).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from handsdvi._mujoco import require_mujoco
from handsdvi.errors import ModelError

__all__ = [
    "HAND_PREFIX",
    "ClosingMotion",
    "GraspPlan",
    "HandCloud",
    "NoPlacementError",
    "plan_grasp",
    "rank_plans",
]

FloatArray = NDArray[np.float64]

HAND_PREFIX = "hand/"
"""The prefix of the hand's elements in a grasp-suite scene."""

_OPEN_CLEARANCE = 0.005  # m: the open hand's least clearance from a planned object
_PATH_CHECKS = 6  # poses checked along the descent of a candidate
_REFINE_CANDIDATES = 20  # planner candidates re-ranked with MuJoCo's geometry
_REFINE_STRIDE = 5  # closure samples (of 101) between two geometry checks
_SUPPORT_MARGIN = 0.004  # m: the hand's least clearance above a supporting plane


class NoPlacementError(ModelError):
    """The planner found no placement (a failed trial, not a broken hand)."""


@dataclass(frozen=True)
class GraspPlan:
    """Where the hand goes for one object (the planner of the module docstring).

    Attributes
    ----------
    R : ndarray, shape (3, 3)
        World-from-root rotation of the mount.
    center : ndarray, shape (3,)
        The object's centre in the hand's root frame at the grasp.
    s_contact : float
        The closure at which the last finger group of the plan touches the object.
    groups : int
        Finger groups (fingers, and the palm) the plan expects to touch the object.
    balance : float
        ``|mean of the groups' unit contact normals|`` (0: the pushes cancel).
    """

    R: FloatArray
    center: FloatArray
    s_contact: float
    groups: int
    balance: float


class ClosingMotion:
    """A closing motion sampled at closures ``c`` (n,): actuator postures ``A`` (n, n_a).

    What the planner reads (``A``, ``c``) and the trial commands (:meth:`at`);
    ``shape_error`` is the mapping's (m; 0 where the motion is the robot's own).
    """

    def __init__(self, A: FloatArray, c: FloatArray, shape_error: float = 0.0) -> None:
        self.A, self.c, self.shape_error = A, c, float(shape_error)

    def at(self, s: float) -> FloatArray:
        """Actuator targets at closure ``s`` in [0, 1] (linear between samples)."""
        x = min(max(s, 0.0), 1.0) * (len(self.c) - 1)
        i = min(int(x), len(self.c) - 2)
        w = x - i
        out: FloatArray = (1.0 - w) * self.A[i] + w * self.A[i + 1]
        return out


class HandCloud:
    """Points on the hand's collision geometry along the closing motion, with finger labels.

    Each collision geom gives its centre and two points along the longest axis of its
    bounding box (at 0.7 of its half-length), with a thickness (the smallest half-size); the
    label is the finger whose fingertip body descends from the geom's body (-1: the palm).
    """

    def __init__(self, hand: Any, A: FloatArray) -> None:
        mj = require_mujoco()
        model = hand.model
        d = mj.MjData(model)
        coll = np.flatnonzero((model.geom_contype != 0) | (model.geom_conaffinity != 0))
        finger_of = _finger_labeller(model, hand, "")

        local, thick, label, gid = [], [], [], []
        for g in coll:
            centre, half = model.geom_aabb[g, :3], model.geom_aabb[g, 3:]
            ax = int(np.argmax(half))
            e = np.zeros(3)
            e[ax] = 0.7 * half[ax]
            for off in (np.zeros(3), e, -e):
                local.append(centre + off)
                thick.append(float(np.min(half)))
                label.append(finger_of(int(model.geom_bodyid[g])))
                gid.append(int(g))
        self.thickness = np.array(thick)
        self.label = np.array(label, dtype=np.intp)
        L = np.array(local)
        G = np.array(gid, dtype=np.intp)
        self.points = np.empty((A.shape[0], L.shape[0], 3))
        for i, a in enumerate(A):
            d.qpos[:] = model.qpos0
            d.qpos[hand.qpos_indices] = hand.joints_from_actuators(a)
            mj.mj_kinematics(model, d)
            Rg = d.geom_xmat[G].reshape(-1, 3, 3)
            self.points[i] = d.geom_xpos[G] + np.einsum("kij,kj->ki", Rg, L)


def plan_grasp(
    hand: Any, cmd: Any, obj: Any, max_plans: int = 40, support: float | None = None
) -> list[GraspPlan]:
    """Candidate grasps of ``obj`` for the closing motion ``cmd``, best first (see the suite).

    ``support``: the object rests on a horizontal plane this far below its centre (m; None:
    presented in the air); placements whose hand would reach below it are dropped.

    Raises
    ------
    ModelError
        No placement where two finger groups close on the object (or none above its support).
    """
    step = max(1, (len(cmd.c) - 1) // 50)
    idx = np.arange(0, len(cmd.c), step)
    cloud = HandCloud(hand, cmd.A[idx])
    Y, t, lab = cloud.points, cloud.thickness, cloud.label
    r = obj.half_width
    lo = Y.reshape(-1, 3).min(axis=0)
    hi = Y.reshape(-1, 3).max(axis=0)
    spacing = max(0.004, min(0.5 * r, float(np.max(hi - lo)) / 24.0))
    axes = [np.arange(lo[k], hi[k] + 1e-9, spacing) for k in range(3)]
    P = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    groups = np.unique(lab)
    thumb = [i for i, f in enumerate(hand.human_fingers) if f == "thumb"]
    found: list[tuple[tuple[float, int, float, float], FloatArray]] = []
    for chunk in np.array_split(P, max(1, P.shape[0] // 1500)):
        # D: (S, K, C) clearance of each hand point from the object sphere
        diff = Y[:, :, None, :] - chunk[None, None, :, :]
        dist = np.linalg.norm(diff, axis=-1)
        D = dist - t[None, :, None] - r
        clear = np.all(D[0] > _OPEN_CLEARANCE, axis=0)  # (C,)
        hit = D <= 0.0
        first = np.where(hit.any(axis=0), hit.argmax(axis=0), -1)  # (K, C)
        for c in np.flatnonzero(clear):
            fk = first[:, c]
            touched = fk >= 0
            if not touched.any():
                continue
            normals = []
            s_last = 0.0
            n_groups = 0
            has_thumb = False
            for g in groups:
                sel = touched & (lab == g)
                if not sel.any():
                    continue
                k = np.flatnonzero(sel)
                u = -diff[fk[k], k, c] / dist[fk[k], k, c][:, None]  # pushes on the object
                m = u.mean(axis=0)
                normals.append(m / max(float(np.linalg.norm(m)), 1e-9))
                s_last = max(s_last, float(cmd.c[idx[int(fk[k].min())]]))
                n_groups += 1
                has_thumb |= bool(thumb) and g == thumb[0]
            if n_groups < 2:
                continue
            balance = float(np.linalg.norm(np.mean(normals, axis=0)))
            score = n_groups + float(has_thumb) - 4.0 * balance - 2.0 * max(0.0, s_last - 0.8)
            found.append(((score, n_groups, -balance, -s_last), chunk[c]))
    if not found:
        raise NoPlacementError(
            f"grasp suite: no placement of {obj.name} where two finger groups of hand "
            f"{hand.name!r} close on it; the mapped closing motion does not close around an "
            "object of that size"
        )
    found.sort(key=lambda kp: kp[0], reverse=True)
    tips = [int(np.flatnonzero(lab == f)[0]) for f in range(len(hand.fingertip_sites))]
    k0 = thumb[0] if thumb else 0
    others = [tips[f] for f in range(len(tips)) if f != k0]
    o0 = Y[0, others].mean(axis=0) - Y[0, tips[k0]]  # open: the tips are apart
    if float(np.linalg.norm(o0)) < 1e-9:
        o0 = np.array([1.0, 0.0, 0.0])
    W = np.column_stack([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])
    plans: list[GraspPlan] = []
    for key, p in found:
        if len(plans) >= max_plans:
            break
        # the opposition axis along world x exactly (a gripper's jaw faces stay vertical);
        # world down: from the open hand towards the object, across that axis
        o = o0 / max(float(np.linalg.norm(o0)), 1e-12)
        n = p - Y[0].mean(axis=0)
        n = n - float(n @ o) * o
        if float(np.linalg.norm(n)) < 1e-6:
            n = np.cross(o, [1.0, 0.0, 0.0] if abs(o[0]) < 0.9 else [0.0, 1.0, 0.0])
        n = n / float(np.linalg.norm(n))
        H = np.column_stack([o, np.cross(n, o), n])
        R = W @ H.T
        if support is not None:  # the object rests on a plane ``support`` below its centre
            z = (Y - p) @ R[2] - t  # every hand point's lowest extent, world z from the centre
            if float(z.min()) < -support + _SUPPORT_MARGIN:
                continue
        plans.append(GraspPlan(R, p, -key[3], key[1], -key[2]))
    if not plans:
        raise NoPlacementError(
            f"grasp suite: every placement of {getattr(obj, 'name', 'the object')} for hand "
            f"{hand.name!r} reaches below the object's support"
        )
    return plans


def rank_plans(
    model: Any,
    h: Any,
    cmd: Any,
    plans: list[GraspPlan],
    clearance: float,
    p_obj: FloatArray,
) -> list[GraspPlan]:
    """Re-rank the planner's candidates with MuJoCo's exact geometry (module docstring).

    For each candidate: the open hand must clear the object at the grasp pose and on the way
    down (``mj_geomDistance`` > 0); then, along the closing motion, each hand geom's first
    touch gives its group and its push on the object (towards the object's centre from the
    touching point). Score as the planner's; the clear candidates best first, or the
    planner's first alone when none is clear.
    """
    mj = require_mujoco()
    d = mj.MjData(model)
    mount_q = int(model.jnt_qposadr[mj.mj_name2id(model, mj.mjtObj.mjOBJ_JOINT, "mount_free")])
    obj_geom = int(mj.mj_name2id(model, mj.mjtObj.mjOBJ_GEOM, "object"))
    qadr = np.array(
        [
            model.jnt_qposadr[mj.mj_name2id(model, mj.mjtObj.mjOBJ_JOINT, HAND_PREFIX + j)]
            for j in h.joint_names
        ],
        dtype=np.intp,
    )
    geoms, labels = _hand_geom_labels(model, h)
    thumb = [i for i, f in enumerate(h.human_fingers) if f == "thumb"]
    samples = list(range(0, len(cmd.c), _REFINE_STRIDE))
    if samples[-1] != len(cmd.c) - 1:
        samples.append(len(cmd.c) - 1)
    joints = [h.joints_from_actuators(cmd.A[i]) for i in samples]
    quat = np.zeros(4)
    fromto = np.zeros(6)
    ranked: list[tuple[tuple[float, int, float, float], GraspPlan]] = []

    def place(R: FloatArray, pos: FloatArray) -> None:
        mj.mju_mat2Quat(quat, np.ascontiguousarray(R).ravel())
        d.qpos[mount_q : mount_q + 3] = pos
        d.qpos[mount_q + 3 : mount_q + 7] = quat

    for cand in plans[:_REFINE_CANDIDATES]:
        goal = p_obj - cand.R @ cand.center
        d.qpos[qadr] = joints[0]
        clear = True
        for k in range(_PATH_CHECKS + 1):
            place(cand.R, goal + np.array([0.0, 0.0, clearance * k / _PATH_CHECKS]))
            mj.mj_kinematics(model, d)
            margin = _OPEN_CLEARANCE if k == 0 else 0.0
            if any(mj.mj_geomDistance(model, d, obj_geom, g, 0.05, None) <= margin for g in geoms):
                clear = False
                break
        if not clear:
            continue
        place(cand.R, goal)
        first: dict[int, tuple[float, FloatArray]] = {}
        for i, q in zip(samples, joints, strict=True):
            d.qpos[qadr] = q
            mj.mj_kinematics(model, d)
            for g in geoms:
                if g in first:
                    continue
                if mj.mj_geomDistance(model, d, obj_geom, g, 0.05, fromto) <= 0.0:
                    u = p_obj - fromto[3:]
                    first[g] = (float(cmd.c[i]), u / max(float(np.linalg.norm(u)), 1e-9))
        normals, s_last, has_thumb = [], 0.0, False
        for lab in np.unique(labels):
            hits = [
                first[g] for g, gl in zip(geoms, labels, strict=True) if gl == lab and g in first
            ]
            if not hits:
                continue
            m_u = np.mean([u for _, u in hits], axis=0)
            normals.append(m_u / max(float(np.linalg.norm(m_u)), 1e-9))
            s_last = max(s_last, min(sc for sc, _ in hits))
            has_thumb |= bool(thumb) and lab == thumb[0]
        if len(normals) < 2:
            continue
        balance = float(np.linalg.norm(np.mean(normals, axis=0)))
        score = len(normals) + float(has_thumb) - 4.0 * balance - 2.0 * max(0.0, s_last - 0.8)
        key = (score, len(normals), -balance, -s_last)
        ranked.append((key, GraspPlan(cand.R, cand.center, s_last, len(normals), balance)))
    ranked.sort(key=lambda kp: kp[0], reverse=True)
    return [kp[1] for kp in ranked] or [plans[0]]


def _finger_labeller(model: Any, hand: Any, prefix: str) -> Callable[[int], int]:
    """``body id -> finger label`` for ``hand``'s bodies named ``prefix + name`` in ``model``.

    The label is the finger whose fingertip body descends from the body (-1: the palm or above).
    """
    parent = model.body_parentid
    palm = model.body(prefix + hand.palm_body).id
    tips = [model.body(prefix + b).id for b in hand.fingertip_bodies]

    def finger_of(body: int) -> int:
        for f, tb in enumerate(tips):
            b = tb
            while b > 0 and b != palm:
                if b == body:
                    return f
                b = int(parent[b])
        return -1

    return finger_of


def _hand_geom_labels(model: Any, h: Any) -> tuple[list[int], list[int]]:
    """The scene's colliding hand geoms and their finger labels (-1: the palm)."""
    finger_of = _finger_labeller(model, h, HAND_PREFIX)

    geoms, labels = [], []
    for g in range(model.ngeom):
        body = int(model.geom_bodyid[g])
        if not model.body(body).name.startswith(HAND_PREFIX):
            continue
        if model.geom_contype[g] == 0 and model.geom_conaffinity[g] == 0:
            continue
        geoms.append(g)
        labels.append(finger_of(body))
    return geoms, labels
