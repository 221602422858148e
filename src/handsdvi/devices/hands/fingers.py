"""Which robot finger is which: fingertips named by a hand file, or guessed (and said so).

Human fingers (a guess, reported as one)
    From names first: the leaf's name, then the names of the bodies and joints of the finger's
    own branch, matched against ``thumb``/``th``, ``index``/``ff`` (first finger), ``middle``/
    ``mf``, ``ring``/``rf``, ``little``/``pinky``/``lf``. When that does not give every finger a
    distinct human finger, and the hand has three fingers or more, the *thumb* is the finger
    that stands out of the row the others form: the one maximising ``dist / (rms + 1 mm)``,
    where ``dist`` is the distance of its branch point (where its branch leaves the rest of the
    hand) from the line fitted through the other fingers' branch points and ``rms`` is how far
    those lie from that line. The others become index, middle, ring, little in model order.
    Two fingers (a gripper's jaws) become thumb and index, in model order.
Order
    Fingertips are stacked thumb first (handsdvi's convention) when every finger has a human
    finger; otherwise in model order, named ``finger_<k>``. A hand file's ``fingers`` give names,
    order and human fingers outright.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from handsdvi.devices.hands._mjutil import ancestors, lookup, names
from handsdvi.devices.hands.fingertips import distal_end, leaf_bodies, lowest_common_ancestor
from handsdvi.devices.hands.handfile import FingerSpec
from handsdvi.devices.hands.model import HUMAN_FINGERS
from handsdvi.errors import ModelError

__all__ = [
    "Tips",
    "finger_branches",
    "guess_human_fingers",
    "guess_palm",
    "guess_tips",
    "missing_name_error",
    "tips_from_hand_file",
]

FloatArray = NDArray[np.float64]

_LINE_TOL = 1e-3  # m: how far from collinear the other fingers' branch points may be

_PATTERNS = {
    "thumb": re.compile(r"thumb|(^|[^a-z])th(tip|[^a-z]|$)"),
    "index": re.compile(r"index|forefinger|(^|[^a-z])ff(tip|[^a-z]|$)"),
    "middle": re.compile(r"middle|(^|[^a-z])mf(tip|[^a-z]|$)"),
    "ring": re.compile(r"ring|(^|[^a-z])rf(tip|[^a-z]|$)"),
    "little": re.compile(r"little|pinky|pinkie|(^|[^a-z])lf(tip|[^a-z]|$)"),
}


@dataclass
class Tips:
    """The fingertips decided on, in stacking order.

    ``points[k]`` is the site position in body ``bodies[k]`` (m), or None where ``sites[k]``
    names an existing site.
    """

    bodies: list[int]
    points: list[FloatArray | None]
    sites: list[str | None]
    names: list[str]
    humans: list[str | None]


def finger_branches(model: Any, leaves: Sequence[int]) -> list[list[int]]:
    """For each leaf, the bodies of its own branch (not shared with another leaf), leaf first."""
    paths = [ancestors(model, b) for b in leaves]
    branches = []
    for i, p in enumerate(paths):
        others = {x for k, q in enumerate(paths) if k != i for x in q}
        branches.append([b for b in p if b not in others] or p[:1])
    return branches


def _name_matches(names: Sequence[str]) -> str | None:
    for n in names:
        low = n.lower()
        hits = [h for h, pat in _PATTERNS.items() if pat.search(low)]
        if len(hits) == 1:
            return hits[0]
    return None


def guess_human_fingers(
    branch_names: Sequence[Sequence[str]], branch_points: FloatArray
) -> tuple[list[str | None], str]:
    """Guess the human finger of every robot finger (module docstring).

    Parameters
    ----------
    branch_names : sequence of sequence of str
        Per finger, the names along its branch, leaf first (bodies and joints).
    branch_points : ndarray, shape (m, 3)
        Per finger, where its branch leaves the rest of the hand (world frame, m).

    Returns
    -------
    humans : list of str or None
        One entry of :data:`HUMAN_FINGERS` per finger, or None.
    how : str
        ``"names"``, ``"geometry"``, ``"pair"`` or ``"none"``: which rule gave the answer.
    """
    m = len(branch_names)
    by_name = [_name_matches(ns) for ns in branch_names]
    if all(h is not None for h in by_name) and len(set(by_name)) == m:
        return by_name, "names"
    if m == 2:  # two opposed fingers (a gripper's jaws): thumb and index, in model order
        return ["thumb", "index"], "pair"
    if m < 2 or m > len(HUMAN_FINGERS):
        return [None] * m, "none"
    P = np.asarray(branch_points, dtype=float)
    score = np.zeros(m)
    for k in range(m):
        rest = np.delete(P, k, axis=0)
        mu = rest.mean(axis=0)
        _, sv, Vt = np.linalg.svd(rest - mu)
        w = P[k] - mu
        dist = np.linalg.norm(w - (w @ Vt[0]) * Vt[0])
        resid = float(np.sqrt(np.sum(sv[1:] ** 2) / len(rest)))  # rms distance from the line
        score[k] = dist / (resid + _LINE_TOL)
    thumb = int(np.argmax(score))
    others = iter(HUMAN_FINGERS[1:])
    return [("thumb" if k == thumb else next(others)) for k in range(m)], "geometry"


def missing_name_error(kind: str, name: str, key: str, model: Any, mj: Any) -> ModelError:
    """The error for a hand-file entry that names a body or site the model lacks."""
    objs = {
        "body": (mj.mjtObj.mjOBJ_BODY, model.nbody),
        "site": (mj.mjtObj.mjOBJ_SITE, model.nsite),
    }
    avail: list[str] = []
    for k in ("body", "site"):
        if k in kind:
            avail += [n for n in names(model, mj, *objs[k]) if n and n != "world"]
    shown = ", ".join(avail[:30]) + (" ..." if len(avail) > 30 else "")
    return ModelError(
        f"the hand file's `{key}` names {kind} {name!r}, which the model does not have; "
        f"expected one of: {shown}. Fix `{key}` in the hand file."
    )


def tips_from_hand_file(
    model: Any, mj: Any, data: Any, hand_jids: Sequence[int], fingers: Sequence[FingerSpec]
) -> Tips:
    """Fingertips as a hand file names them (``data`` at the reference posture).

    Raises
    ------
    ModelError
        A named body or site is not in the model.
    """
    tips = Tips([], [], [], [], [])
    for f in fingers:
        site, body = f.site, f.body
        if f.target is not None:
            if lookup(model, mj, mj.mjtObj.mjOBJ_SITE, f.target) >= 0:
                site = f.target
            else:
                body = f.target
        if site is not None:
            sid = lookup(model, mj, mj.mjtObj.mjOBJ_SITE, site)
            if sid < 0:
                raise missing_name_error("site", site, f"fingers.{f.name}", model, mj)
            tips.bodies.append(int(model.site_bodyid[sid]))
            tips.points.append(None)
            tips.sites.append(site)
        else:
            assert body is not None
            bid = lookup(model, mj, mj.mjtObj.mjOBJ_BODY, body)
            if bid < 0:
                kind = "body or site" if f.target else "body"
                raise missing_name_error(kind, body, f"fingers.{f.name}", model, mj)
            if f.offset is not None:
                pt = np.array(f.offset, dtype=float)
            else:
                pt = distal_end(model, data, bid, hand_jids)[0]
            tips.bodies.append(bid)
            tips.points.append(pt)
            tips.sites.append(None)
        tips.names.append(f.name)
        tips.humans.append(f.human)
    return tips


def guess_tips(
    model: Any, mj: Any, data: Any, hand_jids: Sequence[int], origin: str
) -> tuple[Tips, list[str]]:
    """Fingertips at the kinematic leaves, with their human fingers guessed.

    Returns
    -------
    tips : Tips
    warnings : list of str
        What was guessed.

    Raises
    ------
    ModelError
        No kinematic leaf downstream of a hand joint.
    """
    leaves = leaf_bodies(model, hand_jids)
    if not leaves:
        raise ModelError(
            f"{origin}: no kinematic leaf downstream of a hand joint, so no fingertip can be "
            "guessed. Expected fingers ending in leaf links; name the fingertips in the hand "
            "file: `fingers: {thumb: <body or site>, index: ...}`."
        )
    body_names = names(model, mj, mj.mjtObj.mjOBJ_BODY, model.nbody)
    jnt_names = names(model, mj, mj.mjtObj.mjOBJ_JOINT, model.njnt)
    points, from_geom = [], []
    for b in leaves:
        p, g = distal_end(model, data, b, hand_jids)
        points.append(p)
        from_geom.append(g)
    branches = finger_branches(model, leaves)
    branch_names = []
    for br in branches:
        ns = []
        for b in br:
            ns.append(body_names[b])
            start, num = int(model.body_jntadr[b]), int(model.body_jntnum[b])
            ns += [jnt_names[j] for j in range(start, start + max(num, 0))]
        branch_names.append(ns)
    branch_points = np.array([data.xpos[br[-1]] for br in branches])
    humans, how = guess_human_fingers(branch_names, branch_points)
    lnames = [body_names[b] for b in leaves]
    geo = [n for n, g in zip(lnames, from_geom, strict=True) if g]
    bare = [n for n, g in zip(lnames, from_geom, strict=True) if not g]
    where = []
    if geo:
        where.append(f"at the distal end of the geometry of {geo}")
    if bare:
        where.append(f"at the body origin of {bare} (no geometry)")
    warn = [
        f"fingertips guessed at the {len(leaves)} kinematic leaves downstream of hand joints: "
        f"points {' and '.join(where)}. Name them with `fingers` in the hand file."
    ]
    pairs = ", ".join(f"{n} -> {h}" for n, h in zip(lnames, humans, strict=True))
    if how == "names":
        warn.append(f"human fingers guessed from names: {pairs}.")
    elif how == "geometry":
        thumb = lnames[humans.index("thumb")]
        warn.append(
            f"human fingers guessed from geometry: {thumb} is the thumb (its branch stands out of "
            f"the row the other fingers form), the others index, middle, ... in model order: "
            f"{pairs}. Set `human` per finger in the hand file."
        )
    elif how == "pair":
        warn.append(
            f"human fingers guessed for two opposed fingers: {pairs} (model order). Set "
            "`human` per finger in the hand file."
        )
    else:
        warn.append(
            f"human fingers unknown for {lnames}; set `fingers: {{<name>: {{body: ..., human: "
            "thumb}}, ...}` in the hand file to map them."
        )
    order = list(range(len(leaves)))
    if all(h is not None for h in humans):
        order.sort(key=lambda k: HUMAN_FINGERS.index(str(humans[k])))
    tips = Tips(
        bodies=[leaves[k] for k in order],
        points=[points[k] for k in order],
        sites=[None] * len(order),
        names=[humans[k] or f"finger_{i}" for i, k in enumerate(order)],
        humans=[humans[k] for k in order],
    )
    return tips, warn


def guess_palm(model: Any, tip_bodies: Sequence[int], hand_jids: Sequence[int]) -> int:
    """The palm: the lowest common ancestor of the fingertips (a one-finger hand: its base).

    Returns
    -------
    int
        A body id (0, the world, when the fingers share no body).
    """
    palm = lowest_common_ancestor(model, tip_bodies)
    moving = {int(model.jnt_bodyid[j]) for j in hand_jids}
    if palm in tip_bodies:  # one finger: the first body above it that no hand joint moves
        while palm > 0 and any(b in moving for b in ancestors(model, palm)):
            palm = int(model.body_parentid[palm])
    return palm
