"""What the loader adds to a hand's MuJoCo spec: servos, coupling constraints, contacts, sites.

Every rule here is applied to an ``mujoco.MjSpec`` before its final compilation; the source file
is never touched.

Position servos (the gain rule)
    Each independent joint (actuator coordinate ``a_k``, column ``c_k`` of ``C``) gets a position
    actuator with ``kp_k = I_k w^2`` and ``kv_k = 2 zeta I_k w``, ``w = 2 pi f``, ``zeta = 1``:
    a critically damped servo of bandwidth ``f`` (``bandwidth_hz``, default 10 Hz) whatever
    the link masses. ``I_k = c_k^T M c_k`` is the inertia the actuator moves, from MuJoCo's
    joint-space inertia ``M`` at the mid-range posture (it grows with the subtree's mass and the
    square of its reach, and includes the coupled joints and any armature). The command range is
    the joint's range, narrowed so that no coupled joint is driven past its own limits.
Gravity
    Every hand body gets ``gravcomp="1"``: the hand's own controllers are assumed to hold its
    weight (as servo-hand controllers typically do), so a position target is reached without a
    gravity sag; objects still fall.
Springs
    For the same reason a servo compensates the joint springs along its column (a tendon hand's
    return springs, MJCF ``stiffness`` / ``springref``): with stiffnesses ``K`` and rest angles
    ``q_s``, the springs' generalised force on ``a_k`` is ``-c_k^T K (C a + d - q_s)``; the
    servo's bias adds it back, ``k_k a_k + b_k`` with ``k_k = c_k^T K c_k`` and
    ``b_k = c_k^T K (d - q_s)`` (the columns' cross terms, zero when no joint follows two
    actuators, are left out), so that a position target is held without a spring sag. Where a
    drive's torque limit (``actuatorfrcrange``) or a contact stops the servo, the springs act.
Couplings
    A joint equality per coupled joint, ``q_f - q_f0 = a0 + a1 (q_l - q_l0)`` with ``a1`` the
    multiplier and ``a0`` the offset corrected for the reference posture ``qpos0``, and a stiff
    constraint (``solref`` time constant 5 ms, damping ratio 1). Where the model already holds a
    coupling as a joint equality (an MJCF's own, or the ones MuJoCo 4 makes from URDF
    ``<mimic>``), that equality is kept; the URDF ones get the same stiff ``solref``.
Contacts
    Collision geoms of the hand get ``contype=1, conaffinity=2`` (the SoftHand's convention: the
    hand does not collide with itself; a geom collides with the hand when ``contype & 2`` or
    ``conaffinity & 1`` is non-zero, e.g. an object with ``contype=2, conaffinity=3``, which
    also collides with other such objects), ``condim=4`` and friction ``1, 0.005, 0.0001`` for
    URDF models (which carry no contact parameters). A body that has only visual meshes gets them
    as collision geoms (reported as a guess). ``self_collision: true`` in the hand file sets
    ``conaffinity=3`` (hand geoms then collide with each other; MuJoCo still skips parent-child
    pairs).
Fingertips
    One site per fingertip (``fingertip_<finger>``), at the point :mod:`.fingertips` found.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from handsdvi.devices.hands._mjutil import names, subtree
from handsdvi.devices.hands.fingers import Tips
from handsdvi.devices.hands.handfile import HandFile
from handsdvi.devices.hands.model import Coupling

__all__ = [
    "EQUALITY_SOLREF",
    "HAND_CONAFFINITY",
    "HAND_CONTYPE",
    "actuator_inertias",
    "add_coupling_equality",
    "add_position_servo",
    "add_site",
    "augment_spec",
    "prepare_contacts",
    "servo_gains",
]

FloatArray = NDArray[np.float64]

HAND_CONTYPE = 1
"""``contype`` of every hand collision geom."""
HAND_CONAFFINITY = 2
"""``conaffinity`` of every hand collision geom (no self-collision)."""
EQUALITY_SOLREF = (0.005, 1.0)
"""``solref`` of the coupling equalities: 5 ms time constant, damping ratio 1."""
_URDF_FRICTION = (1.0, 0.005, 0.0001)


def unique_name(taken: set[str], base: str) -> str:
    """Return ``base`` or ``base_2``, ``base_3``... not in ``taken`` (and add it)."""
    name, k = base, 2
    while name in taken:
        name, k = f"{base}_{k}", k + 1
    taken.add(name)
    return name


def actuator_inertias(M: FloatArray, C: FloatArray) -> FloatArray:
    """Inertia moved by each actuator coordinate, ``diag(C^T M C)`` (kg m^2 or kg).

    Parameters
    ----------
    M : ndarray, shape (n, n)
        Joint-space inertia of the hand joints.
    C : ndarray, shape (n, n_a)
        Coupling matrix.

    Returns
    -------
    ndarray, shape (n_a,)
    """
    out: FloatArray = np.einsum("ia,ij,ja->a", C, M, C)
    return out


def servo_gains(inertia: FloatArray, bandwidth_hz: float) -> tuple[FloatArray, FloatArray]:
    """The gain rule: ``kp = I w^2``, ``kv = 2 I w`` with ``w = 2 pi f`` (module docstring).

    Parameters
    ----------
    inertia : ndarray, shape (n_a,)
        Moved inertia per actuator (kg m^2 for hinges, kg for slides).
    bandwidth_hz : float
        Servo bandwidth ``f`` (Hz).

    Returns
    -------
    kp : ndarray, shape (n_a,)
        N m/rad (or N/m).
    kv : ndarray, shape (n_a,)
        N m s/rad (or N s/m).
    """
    w = 2.0 * np.pi * bandwidth_hz
    inertia = np.maximum(inertia, 1e-9)
    return inertia * w**2, 2.0 * inertia * w


def add_position_servo(
    spec: Any,
    mj: Any,
    name: str,
    joint: str,
    kp: float,
    kv: float,
    ctrl: Sequence[float],
    spring: tuple[float, float] = (0.0, 0.0),
) -> None:
    """Add a position actuator on ``joint`` with gains ``kp``, ``kv`` and range ``ctrl``.

    ``spring = (k, b)`` adds ``k q + b`` to its force (the spring compensation of the module
    docstring, ``q`` the joint's position).
    """
    act = spec.add_actuator(name=name, target=joint, trntype=mj.mjtTrn.mjTRN_JOINT)
    act.set_to_position(kp=float(kp), kv=float(kv))
    if spring != (0.0, 0.0):
        bias = list(act.biasprm)
        bias[0] += float(spring[1])
        bias[1] += float(spring[0])
        act.biasprm = bias
    act.ctrlrange = [float(ctrl[0]), float(ctrl[1])]
    act.ctrllimited = mj.mjtLimited.mjLIMITED_TRUE


def add_coupling_equality(
    spec: Any, mj: Any, name: str, joint: str, leader: str | None, a0: float, a1: float
) -> None:
    """Add ``q_joint - q0 = a0 + a1 (q_leader - q0)`` as a joint equality (stiff ``solref``)."""
    eq = spec.add_equality(name=name)
    eq.type = mj.mjtEq.mjEQ_JOINT
    eq.objtype = mj.mjtObj.mjOBJ_JOINT
    eq.name1 = joint
    if leader is not None:
        eq.name2 = leader
    eq.data[0:5] = [float(a0), float(a1 if leader is not None else 0.0), 0.0, 0.0, 0.0]
    eq.solref = list(EQUALITY_SOLREF)


def add_site(spec: Any, body: str, name: str, pos: Sequence[float]) -> None:
    """Add a small fingertip site to ``body`` at ``pos`` (body frame, m)."""
    spec.body(body).add_site(
        name=name, pos=[float(x) for x in pos], size=[0.003, 0.003, 0.003], rgba=[1, 0.2, 0.2, 1]
    )


def prepare_contacts(
    spec: Any, hand_bodies: set[str], *, urdf: bool, self_collision: bool
) -> list[str]:
    """Make the hand's geoms contact-ready (module docstring).

    Parameters
    ----------
    spec : mujoco.MjSpec
        Edited in place.
    hand_bodies : set of str
        Names of the hand's bodies.
    urdf : bool
        The model came from a URDF (then friction and condim are set too).
    self_collision : bool
        Let hand geoms collide with each other.

    Returns
    -------
    list of str
        Bodies whose visual geoms were made to collide (they had no collision geometry).
    """
    conaff = HAND_CONAFFINITY | (HAND_CONTYPE if self_collision else 0)
    by_body: dict[str, list[Any]] = {}
    for g in spec.geoms:
        if g.parent is not None and g.parent.name in hand_bodies:
            by_body.setdefault(g.parent.name, []).append(g)
    promoted = []
    mesh_type = 7
    for body, geoms in by_body.items():
        colliding = [g for g in geoms if g.contype or g.conaffinity]
        if not colliding:
            colliding = [g for g in geoms if int(g.type) == mesh_type]
            if colliding:
                promoted.append(body)
        for g in colliding:
            g.contype = HAND_CONTYPE
            g.conaffinity = conaff
            if urdf:
                g.condim = 4
                g.friction = list(_URDF_FRICTION)
    return promoted


def augment_spec(
    spec: Any,
    mj: Any,
    model0: Any,
    *,
    joints: Sequence[str],
    hand_jids: Sequence[int],
    C: FloatArray,
    d: FloatArray,
    couplings: Sequence[Coupling],
    independent: Sequence[str],
    ctrl: FloatArray,
    tips: Tips,
    palm: int,
    hf: HandFile,
    urdf: bool,
    eq_ids: Mapping[str, int],
    replaced_eqs: Mapping[str, int],
    limits: Mapping[str, tuple[float, float]],
) -> tuple[list[str], list[str], bool, list[str]]:
    """Add servos, equalities, gravity compensation, contacts and sites (module docstring).

    ``model0`` is ``spec`` compiled before the additions; everything here is decided by the
    loader (:func:`~handsdvi.devices.hands.load.build_hand`), whose variables the parameters
    are. ``eq_ids`` are the model's joint equalities by follower joint, ``replaced_eqs`` those to
    deactivate, ``limits`` the joint limits to write into the spec (rad or m).

    Returns
    -------
    actuator_names : list of str
        One per independent joint.
    site_names : list of str
        One per fingertip.
    servo : bool
        Every actuator is a position servo.
    warnings : list of str
    """
    warn: list[str] = []
    body_names = names(model0, mj, mj.mjtObj.mjOBJ_BODY, model0.nbody)
    # hand bodies: the whole tree the palm hangs in (below the world body)
    top = palm
    while top > 0 and int(model0.body_parentid[top]) > 0:
        top = int(model0.body_parentid[top])
    hand_bodies = {body_names[b] for b in subtree(model0, top)} if top > 0 else set(body_names[1:])
    for b in spec.bodies:
        if b.name in hand_bodies and b.gravcomp == 0:
            b.gravcomp = 1.0
    promoted = prepare_contacts(spec, hand_bodies, urdf=urdf, self_collision=hf.self_collision)
    if promoted:
        warn.append(
            f"links {promoted} have only visual meshes; those meshes collide instead (contype/"
            "conaffinity set). Give them collision geometry in the model if that is wrong."
        )
    # joint limits from the hand file and coupling conflicts (spec units: degrees if the MJCF
    # says so)
    degree = bool(spec.compiler.degree) and not urdf
    for j, (lo, hi) in limits.items():
        js = spec.joint(j)
        scale = 180.0 / np.pi if degree and int(js.type) == int(mj.mjtJoint.mjJNT_HINGE) else 1.0
        js.range = [lo * scale, hi * scale]
        js.limited = mj.mjtLimited.mjLIMITED_TRUE
    # couplings
    qpos0 = model0.qpos0
    qadr = {j: int(model0.jnt_qposadr[k]) for j, k in zip(joints, hand_jids, strict=True)}
    for e in replaced_eqs.values():
        spec.equalities[e].active = False
    if urdf:  # equalities MuJoCo made from <mimic>: as stiff as the ones added here
        for e in eq_ids.values():
            spec.equalities[e].solref = list(EQUALITY_SOLREF)
    taken_eq = {e.name for e in spec.equalities if e.name}
    for c in couplings:
        if c.joint in eq_ids and c.joint not in replaced_eqs:
            continue  # the model's own equality holds it (possibly through a chain)
        qf = float(qpos0[qadr[c.joint]])
        ql = float(qpos0[qadr[c.leader]]) if c.leader is not None else 0.0
        a0 = c.offset + c.multiplier * ql - qf
        add_coupling_equality(
            spec,
            mj,
            unique_name(taken_eq, f"coupling_{c.joint}"),
            c.joint,
            c.leader,
            a0,
            c.multiplier,
        )
    # servos
    data0 = mj.MjData(model0)
    a_mid = ctrl.mean(axis=1)
    data0.qpos[[qadr[j] for j in joints]] = C @ a_mid + d
    mj.mj_forward(model0, data0)
    M = np.zeros((model0.nv, model0.nv))
    mj.mj_fullM(model0, data0, M)
    dofs = [int(model0.jnt_dofadr[k]) for k in hand_jids]
    kp, kv = servo_gains(actuator_inertias(M[np.ix_(dofs, dofs)], C), hf.bandwidth_hz)
    K = np.array([float(model0.jnt_stiffness[k]) for k in hand_jids])
    q_s = np.array([float(model0.qpos_spring[model0.jnt_qposadr[k]]) for k in hand_jids])
    k_spring = np.einsum("jk,j,jk->k", C, K, C)
    b_spring = C.T @ (K * (d - q_s))
    existing: dict[str, str] = {}
    position_like: dict[str, bool] = {}
    taken_act = {a.name for a in spec.actuators if a.name}
    for a in range(model0.nu):
        if int(model0.actuator_trntype[a]) == int(mj.mjtTrn.mjTRN_JOINT):
            jn = mj.mj_id2name(model0, mj.mjtObj.mjOBJ_JOINT, int(model0.actuator_trnid[a, 0]))
            an = mj.mj_id2name(model0, mj.mjtObj.mjOBJ_ACTUATOR, a)
            if not an:  # name it, so that it can be found again
                an = unique_name(taken_act, f"{jn}_actuator")
                spec.actuators[a].name = an
            existing[jn] = an
            gain, bias = model0.actuator_gainprm[a], model0.actuator_biasprm[a]
            position_like[jn] = bool(
                int(model0.actuator_gaintype[a]) == int(mj.mjtGain.mjGAIN_FIXED)
                and int(model0.actuator_biastype[a]) == int(mj.mjtBias.mjBIAS_AFFINE)
                and bias[0] == 0.0
                and gain[0] > 0.0
                and abs(bias[1] + gain[0]) <= 1e-9 * gain[0]
                and model0.actuator_gear[a, 0] == 1.0
            )
    others = model0.nu - len(existing)
    if others:
        warn.append(
            f"the model has {others} actuator(s) without a joint transmission (tendon, site...); "
            "they are kept but not part of the hand's actuation model."
        )
    act_names = []
    servo = True
    for k, j in enumerate(independent):
        if j in existing:
            act_names.append(existing[j])
            kind = "a position servo" if position_like[j] else "NOT a position servo"
            servo = servo and position_like[j]
            warn.append(
                f"joint {j!r} keeps the model's own actuator {existing[j]!r} ({kind}; no servo "
                "added)."
            )
            continue
        an = unique_name(taken_act, j)
        # the servo's joint carries a_k: q_j = C[j, k] a_k + d_j
        row = joints.index(j)
        c_jk, d_j = float(C[row, k]), float(d[row])
        spring = (float(k_spring[k]) / c_jk, float(b_spring[k]) - float(k_spring[k]) * d_j / c_jk)
        add_position_servo(spec, mj, an, j, kp[k], kv[k], ctrl[k], spring)
        act_names.append(an)
    # fingertip sites
    taken_site = {s.name for s in spec.sites if s.name}
    site_names = []
    for name, body, pt, site in zip(tips.names, tips.bodies, tips.points, tips.sites, strict=True):
        if site is not None:
            site_names.append(site)
            continue
        assert pt is not None
        sn = unique_name(taken_site, f"fingertip_{name}")
        add_site(spec, body_names[body], sn, [float(v) for v in pt])
        site_names.append(sn)
    return act_names, site_names, servo, warn
