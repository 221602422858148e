"""Where a hand's fingertips and palm are, from its kinematic tree and geometry (the rules).

Fingertip bodies
    The kinematic *leaves* downstream of a hand joint: bodies without child bodies that at least
    one hand joint moves. Leaves that no hand joint moves (a fixed wrist or camera frame) are not
    fingers.
Fingertip point
    The distal end of the leaf body's geometry: with ``c`` the centre of its geoms (collision geoms,
    else visual ones) and ``u`` the unit direction from the nearest hand joint's anchor to ``c``
    (the finger's distal direction at the reference posture), the point ``c + t u`` with ``t``
    the largest extent of the geometry along ``u`` (exact support functions of spheres, capsules,
    cylinders, boxes, ellipsoids and mesh vertices). A leaf without geometry (a tip frame such as
    Schunk's ``thtip``) gives its body origin.
Palm
    The lowest common ancestor of the fingertip bodies (the body the fingers branch from); for a
    one-finger hand, the first body below it that no hand joint moves.

Which finger is which is :mod:`.fingers`' business.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from handsdvi.devices.hands._mjutil import ancestors

__all__ = ["distal_end", "leaf_bodies", "lowest_common_ancestor"]

FloatArray = NDArray[np.float64]


def leaf_bodies(model: Any, hand_joint_ids: Sequence[int]) -> list[int]:
    """Bodies without children that a hand joint moves, in body order.

    Parameters
    ----------
    model : mujoco.MjModel
        The compiled model.
    hand_joint_ids : sequence of int
        Joint ids of the hand joints.

    Returns
    -------
    list of int
        Body ids.
    """
    has_child = np.zeros(model.nbody, dtype=bool)
    has_child[model.body_parentid[1:]] = True
    moving = {int(model.jnt_bodyid[j]) for j in hand_joint_ids}
    return [
        b
        for b in range(1, model.nbody)
        if not has_child[b] and any(a in moving for a in ancestors(model, b))
    ]


def lowest_common_ancestor(model: Any, bodies: Sequence[int]) -> int:
    """The deepest body that is an ancestor (or self) of every body in ``bodies``.

    Returns 0 (the world) when they share no other ancestor.
    """
    paths = [list(reversed(ancestors(model, b))) for b in bodies]
    lca = 0
    for level in zip(*paths, strict=False):
        if all(x == level[0] for x in level):
            lca = level[0]
        else:
            break
    return lca


def _support(model: Any, data: Any, g: int, u: FloatArray) -> float | None:
    """``max x . u`` over geom ``g`` (world frame), or None for unbounded/unknown types."""
    mj_geom = model.geom_type[g]
    c = data.geom_xpos[g]
    R = data.geom_xmat[g].reshape(3, 3)
    ul = R.T @ u
    s = model.geom_size[g]
    base = float(c @ u)
    # mjtGeom: 0 plane, 1 hfield, 2 sphere, 3 capsule, 4 ellipsoid, 5 cylinder, 6 box, 7 mesh
    if mj_geom == 2:
        return base + float(s[0])
    if mj_geom == 3:
        return base + float(abs(s[1] * ul[2]) + s[0])
    if mj_geom == 4:
        return base + float(np.sqrt(np.sum((s * ul) ** 2)))
    if mj_geom == 5:
        return base + float(abs(s[1] * ul[2]) + s[0] * np.hypot(ul[0], ul[1]))
    if mj_geom == 6:
        return base + float(np.abs(s * ul).sum())
    if mj_geom == 7:
        mid = int(model.geom_dataid[g])
        adr, num = int(model.mesh_vertadr[mid]), int(model.mesh_vertnum[mid])
        return base + float((model.mesh_vert[adr : adr + num] @ ul).max())
    return None


def distal_end(
    model: Any, data: Any, body: int, hand_joint_ids: Sequence[int]
) -> tuple[FloatArray, bool]:
    """The fingertip point of a leaf body (module docstring), in the body's frame.

    Parameters
    ----------
    model, data : mujoco.MjModel, mujoco.MjData
        ``data`` after ``mj_kinematics`` at the reference posture.
    body : int
        The leaf body.
    hand_joint_ids : sequence of int
        The hand joints (to find the nearest one upstream).

    Returns
    -------
    point : ndarray, shape (3,)
        In the body frame (m).
    from_geometry : bool
        False when the body has no usable geometry and the point is its origin.
    """
    start, num = int(model.body_geomadr[body]), int(model.body_geomnum[body])
    geoms = [g for g in range(start, start + num) if model.geom_type[g] in (2, 3, 4, 5, 6, 7)]
    colliding = [g for g in geoms if model.geom_contype[g] or model.geom_conaffinity[g]]
    geoms = colliding or geoms
    if not geoms:
        return np.zeros(3), False
    c = data.geom_xpos[geoms].mean(axis=0)
    hand = set(int(j) for j in hand_joint_ids)
    anchors = []
    for b in ancestors(model, body):
        js = [j for j in range(model.body_jntadr[b], model.body_jntadr[b] + model.body_jntnum[b])]
        anchors += [data.xanchor[j].copy() for j in reversed(js) if j in hand]
    u = None
    for a in [*anchors, data.xpos[body]]:
        v = c - a
        if np.linalg.norm(v) > 1e-6:
            u = v / np.linalg.norm(v)
            break
    if u is None:
        return np.zeros(3), False
    ext = [h for g in geoms if (h := _support(model, data, g, u)) is not None]
    tip = c + (max(ext) - float(c @ u)) * u
    R = data.xmat[body].reshape(3, 3)
    out: FloatArray = R.T @ (tip - data.xpos[body])
    return out, True
