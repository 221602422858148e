"""The grasp suite: the same human grasp commands drive any imported hand to grasp and lift.

Issue 6, item 4. One human command, the built-in generator's closing motion of the paradigmatic
hand (:class:`~handsdvi.sim.operator.GraspIntent`: from :data:`~handsdvi.sim.operator.Q_OPEN`
to :data:`~handsdvi.sim.operator.Q_POWER`, or :data:`~handsdvi.sim.operator.Q_PRECISION` for
small objects), is carried onto a robot hand by a mapping (:func:`~handsdvi.mapping.make_mapping`
on the hand in actuation coordinates, :class:`~handsdvi.mapping.ActuatedHand`) and the robot
grasps, lifts 10 cm and holds 3 s each object of a set, in MuJoCo, with real contact physics.

Status: the pipeline runs on every hand, but no hand lifts an object yet (success rate 0 on
Allegro, Barrett and the paradigmatic hand with every mapping). Two causes were found: the
open-hand pairing of :class:`~handsdvi.mapping.HandPair` at ``a = 0`` is poor for some hands
(Allegro's thumb points down and back: scale 3.3, fingertip-shape errors of 14-20 cm), and the
object placement under a loose fist lets the fingers curl distal of the object and push it
towards the wrist. Both are open work (issue 6).

Scene
-----
The hand's MJCF (``ImportedHand.mjcf``) is attached (:meth:`mujoco.MjSpec.attach`) under a
*mocap* body, the mount, that the script moves (a stiff, ideal arm); below it a floor and one
free object. The scene's options: time step 2 ms (the hand's own when smaller), implicit-fast
integration, elliptic friction cones with ``impratio`` 10 (stable grasps without creep).
Objects touch every hand geometry and the floor (``contype = conaffinity = 3``: the importer's
hand geoms have ``contype 1, conaffinity 2``, the floor ``1, 1``).

Servo gains: the importer tunes each position servo to a 10 Hz bandwidth on the hand's own
link inertia (``kp = I w^2``), which is a few tenths of N m/rad on light fingers: too soft to
squeeze a 300 g object. The scene multiplies the bandwidth by ``gain_scale`` (default 3, i.e.
30 Hz): ``kp`` by ``gain_scale**2`` and ``kv`` by ``gain_scale``, still critically damped.
The importer's model is not changed. The SoftHand (``servo`` False) is driven by its torque
motor: the closing torque ramps with the closure to ``torque_fraction`` of its upper limit.

Hand pose (the approach rule)
-----------------------------
Everything is computed from the fingertips at the open and the closed commanded posture
(``a_open``, ``a_closed``: the first and last mapped postures of the closing motion), in the
frame of the hand's root body:

* ``u`` = centroid of the closed fingertips - centroid of the open ones (the closing motion);
* ``f`` = centroid of the open fingertips - the palm body's origin (the fingers' direction).

If the closing motion has a component across the fingers (``|u_perp| >= 0.3 |u|`` with
``u_perp = u - (u . f^) f^``: fingers that curl towards the palm, as in anthropomorphic hands),
the *palm normal* is ``n = u_perp^`` and the hand comes palm down, fingers horizontal along
world ``+x``. Otherwise (fingers that stick out of the palm and close towards its axis: Barrett,
three-finger, parallel jaws) ``n = f^`` and the hand comes fingers down, the thumb on the
``-x`` side. ``n`` points down (world ``-z``) in both cases.

The object is put under the centroid of the closed fingertips (world ``x, y``). The hand starts
with its lowest point 3 cm above the object and descends (minimum jerk, 10 cm/s mean) until the
object's centre is level with the midpoint of the open and closed fingertip centroids (so that
the object lies between the fingers), or until the first hand-object contact, whichever comes
first.

Trial
-----
Settle 0.3 s; descend; close 1 s (the human posture goes from open to the grasp, minimum jerk;
the mapped actuator targets are sent to the servos, ``ctrl = a``); squeeze 0.5 s; lift 10 cm
(minimum jerk, 1 s); hold 3 s. ``lift_height`` is the object's rise at the end of the lift;
``hold_time`` how long, after the lift, the object stays within 2 cm of its position relative
to the mount at the end of the lift (up to 3 s). Success: ``lift_height >= 0.08`` m and the
object held for the whole 3 s.

``shape_error`` is the fingertip-shape error of the mapping against the human posture: the
RMS over the closing motion (101 samples) and the fingertips of ``|| x_r(a) - x_h* ||``, with
``x_r(a)`` the robot fingertips of the mapped posture (kinematics, without contact) and
``x_h* = pair.to_robot(human fingertips)`` (m).
"""

from __future__ import annotations

import math
import sys
import time
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from handsdvi._checks import check_float
from handsdvi.errors import DataError, ModelError
from handsdvi.sim._mujoco import require_mujoco
from handsdvi.sim.operator import Grasp, GraspIntent, OperatorProfile
from handsdvi.sim.profiles import minimum_jerk

__all__ = [
    "DEFAULT_OBJECTS",
    "SUITE_MAPPINGS",
    "SuiteObject",
    "SuiteParams",
    "TrialResult",
    "approach_pose",
    "build_scene",
    "resolve_objects",
    "run_grasp_suite",
    "run_trial",
]

FloatArray = NDArray[np.float64]

SUITE_MAPPINGS: tuple[str, ...] = ("joint", "fingertip", "virtual-sphere")
"""The mappings the suite runs (``auto`` tries each and keeps the best)."""

_HAND_PREFIX = "hand/"


@dataclass(frozen=True)
class SuiteObject:
    """One object of the suite.

    Parameters
    ----------
    name : str
        Its name on the command line.
    kind : {"sphere", "cylinder", "box"}
    size : tuple of float
        MuJoCo half-sizes (m): sphere ``(r,)``, cylinder ``(r, half_length)`` (lying, its axis
        along world ``y``), box ``(hx, hy, hz)``.
    mass : float
        kg.
    friction : float
        Sliding friction coefficient (MuJoCo takes the larger of the two geoms').
    precision : bool
        Grasp it with the precision primitive (small objects) instead of the power one.
    """

    name: str
    kind: str
    size: tuple[float, ...]
    mass: float
    friction: float = 1.0
    precision: bool = False

    @property
    def half_height(self) -> float:
        """Height of its centre above the floor when it rests (m)."""
        return float(self.size[2] if self.kind == "box" else self.size[0])


DEFAULT_OBJECTS: tuple[SuiteObject, ...] = (
    SuiteObject("sphere-4", "sphere", (0.020,), 0.05, precision=True),
    SuiteObject("sphere-6", "sphere", (0.030,), 0.12),
    SuiteObject("sphere-8", "sphere", (0.040,), 0.25),
    SuiteObject("cylinder-5", "cylinder", (0.025, 0.06), 0.15),
    SuiteObject("cylinder-7", "cylinder", (0.035, 0.06), 0.30),
    SuiteObject("box-4", "box", (0.020, 0.020, 0.020), 0.08, precision=True),
    SuiteObject("box-6", "box", (0.030, 0.030, 0.030), 0.20),
)
"""The default object set: spheres 4, 6, 8 cm; cylinders 5 and 7 cm in diameter, 12 cm long,
lying; cubes 4 and 6 cm; 50-300 g; friction 1. The 4 cm objects use the precision grasp."""


@dataclass(frozen=True)
class SuiteParams:
    """Timing, gains and thresholds of a trial (see the module docstring).

    Parameters
    ----------
    gain_scale : float
        Servo bandwidth multiplier over the importer's 10 Hz rule.
    torque_fraction : float
        Closing torque of a torque-driven hand (SoftHand), fraction of its upper limit.
    timestep : float
        Largest simulation step (s).
    t_settle, t_close, t_squeeze, t_lift, t_hold : float
        Phase durations (s).
    lift : float
        Lift height (m).
    descent_speed : float
        Mean descent speed (m/s).
    clearance : float
        Start gap between the hand's lowest point and the object's top (m).
    approach : {"auto", "palm-down", "fingers-down"}
        The approach rule's case (``auto``: chosen from the fingertip motion).
    success_lift : float
        Least object rise at the end of the lift for a success (m).
    hold_tolerance : float
        Largest drift of the object relative to the mount during the hold (m).
    """

    gain_scale: float = 3.0
    torque_fraction: float = 0.8
    timestep: float = 0.002
    t_settle: float = 0.3
    t_close: float = 1.0
    t_squeeze: float = 0.5
    t_lift: float = 1.0
    t_hold: float = 3.0
    lift: float = 0.10
    descent_speed: float = 0.10
    clearance: float = 0.03
    approach: str = "auto"
    success_lift: float = 0.08
    hold_tolerance: float = 0.02

    def __post_init__(self) -> None:
        for key in (
            "gain_scale",
            "torque_fraction",
            "timestep",
            "t_close",
            "t_lift",
            "lift",
            "descent_speed",
            "hold_tolerance",
        ):
            check_float(key, getattr(self, key), positive=True)
        for key in ("t_settle", "t_squeeze", "t_hold", "clearance", "success_lift"):
            check_float(key, getattr(self, key), nonnegative=True)


@dataclass
class TrialResult:
    """The outcome of one trial (``as_json`` gives the suite's result entry)."""

    object: str
    mapping: str
    success: bool
    lift_height: float
    hold_time: float
    shape_error: float
    contact_at_descent: bool = False
    wall_time: float = 0.0
    extra: dict[str, Any] = field(default_factory=dict)

    def as_json(self) -> dict[str, Any]:
        """The keys ``object, mapping, success, lift_height, hold_time, shape_error`` (+ more)."""
        return {
            "object": self.object,
            "mapping": self.mapping,
            "success": bool(self.success),
            "lift_height": float(self.lift_height),
            "hold_time": float(self.hold_time),
            "shape_error": float(self.shape_error),
            "wall_time": float(self.wall_time),
        }


# ---------------------------------------------------------------------- inputs
def resolve_objects(objects: Sequence[str] | str | None) -> tuple[SuiteObject, ...]:
    """The suite objects named in ``objects`` (default: :data:`DEFAULT_OBJECTS`).

    Parameters
    ----------
    objects : sequence of str, str or None
        Names, or one comma-separated string of names.

    Returns
    -------
    tuple of SuiteObject

    Raises
    ------
    DataError
        An unknown or repeated name, or an empty list (the message lists the known names).
    """
    if objects is None:
        return DEFAULT_OBJECTS
    names = [s.strip() for s in objects.split(",")] if isinstance(objects, str) else list(objects)
    names = [n for n in names if n]
    known = {o.name: o for o in DEFAULT_OBJECTS}
    if not names:
        raise DataError(f"objects: expected at least one name from {list(known)}, got none")
    bad = [n for n in names if n not in known]
    if bad:
        raise DataError(
            f"objects: unknown {bad}; expected comma-separated names from {list(known)}"
        )
    if len(set(names)) != len(names):
        raise DataError(f"objects: each object once, got {names}")
    return tuple(known[n] for n in names)


def _check_mapping(mapping: str) -> tuple[str, ...]:
    if mapping == "auto":
        return SUITE_MAPPINGS
    if mapping not in SUITE_MAPPINGS:
        raise DataError(
            f"mapping: unknown {mapping!r}; expected one of {[*SUITE_MAPPINGS, 'auto']}"
        )
    return (mapping,)


def _open(hand: Any) -> Any:
    if not isinstance(hand, str) and hasattr(hand, "mjcf"):
        return hand
    from handsdvi.devices.hands import open_hand

    return open_hand(str(hand))


# ---------------------------------------------------------------------- commands
class _Command:
    """The closing motion of one grasp type, mapped onto the hand (sampled, 101 points)."""

    def __init__(self, hand: Any, mapping: str, precision: bool, n: int = 101) -> None:
        from handsdvi.mapping import ActuatedHand, HandPair, make_mapping

        robot = ActuatedHand(hand)
        pair = HandPair(robot)
        mp = make_mapping(mapping, pair)
        intent = GraspIntent(OperatorProfile("suite", style_deg=0.0, repeat_deg=0.0), [Grasp(1.0)])
        grasp = Grasp(1.0, precision=1.0 if precision else 0.0)
        self.c = np.linspace(0.0, 1.0, n)
        mp.reset()
        A = np.empty((n, robot.lower.size))
        err2 = 0.0
        for i, c in enumerate(self.c):
            q_h = intent.posture(grasp, float(c))
            # a warm-started mapping gets a few passes per sample (stream-like convergence)
            for _ in range(5 if i == 0 else 2):
                mp.map(q_h, A[i])
            x_r = robot.fingertip_positions(A[i])
            x_h = pair.to_robot(pair.human_tips(q_h))
            err2 += float(np.mean(np.sum((x_r - x_h) ** 2, axis=1)))
        self.A = A
        self.shape_error = math.sqrt(err2 / n)

    def at(self, s: float) -> FloatArray:
        """Actuator targets at closure ``s`` in [0, 1] (linear between samples)."""
        x = min(max(s, 0.0), 1.0) * (len(self.c) - 1)
        i = min(int(x), len(self.c) - 2)
        w = x - i
        out: FloatArray = (1.0 - w) * self.A[i] + w * self.A[i + 1]
        return out


# ---------------------------------------------------------------------- pose
def _root_kinematics(hand: Any, a: FloatArray) -> tuple[FloatArray, FloatArray, Any]:
    """Fingertips (m, 3) and palm origin (3,) in the root frame at actuation ``a``."""
    mj = require_mujoco()
    model = hand.model
    d = mj.MjData(model)
    d.qpos[:] = model.qpos0
    d.qpos[hand.qpos_indices] = hand.joints_from_actuators(a)
    mj.mj_kinematics(model, d)
    sid = [mj.mj_name2id(model, mj.mjtObj.mjOBJ_SITE, s) for s in hand.fingertip_sites]
    pid = mj.mj_name2id(model, mj.mjtObj.mjOBJ_BODY, hand.palm_body)
    return np.array(d.site_xpos[sid]), np.array(d.xpos[pid]), d


def approach_pose(
    hand: Any, a_open: FloatArray, a_closed: FloatArray, approach: str = "auto"
) -> tuple[FloatArray, str]:
    """The mount's orientation for a grasp from above (the rule of the module docstring).

    Parameters
    ----------
    hand : ImportedHand
    a_open, a_closed : ndarray, shape (n_a,)
        Open and closed commanded actuation.

    Returns
    -------
    R : ndarray, shape (3, 3)
        World-from-root rotation of the mount.
    style : {"palm-down", "fingers-down"}
        Which case of the rule applied.
    approach : {"auto", "palm-down", "fingers-down"}
        Force one case of the rule (``auto``: the rule decides).
    """
    X_o, palm, _ = _root_kinematics(hand, a_open)
    X_c, _, _ = _root_kinematics(hand, a_closed)
    u = X_c.mean(axis=0) - X_o.mean(axis=0)
    f = X_o.mean(axis=0) - palm
    f_hat = f / max(float(np.linalg.norm(f)), 1e-9)
    u_perp = u - float(u @ f_hat) * f_hat
    curls = float(np.linalg.norm(u_perp)) >= 0.3 * float(np.linalg.norm(u)) > 1e-6
    if approach == "palm-down" and float(np.linalg.norm(u_perp)) > 1e-6:
        curls = True
    elif approach == "fingers-down":
        curls = False
    if curls:
        n = u_perp / float(np.linalg.norm(u_perp))
        e1 = f_hat
        style = "palm-down"
    else:
        n = f_hat
        # thumb -> other fingers, across the approach axis (the thumb's side is world -x)
        thumb = [i for i, h in enumerate(hand.human_fingers) if h == "thumb"]
        k = thumb[0] if thumb else 0
        others = [i for i in range(X_o.shape[0]) if i != k]
        v = X_o[others].mean(axis=0) - X_o[k] if others else np.array([1.0, 0.0, 0.0])
        v = v - float(v @ n) * n
        if float(np.linalg.norm(v)) < 1e-6:  # any direction across n
            v = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
        e1 = v / float(np.linalg.norm(v))
        style = "fingers-down"
    e1 = e1 - float(e1 @ n) * n
    e1 /= float(np.linalg.norm(e1))
    H = np.column_stack([e1, np.cross(n, e1), n])
    F = np.column_stack([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])
    return F @ H.T, style


# ---------------------------------------------------------------------- scene
def build_scene(
    hand: Any, obj: SuiteObject, params: SuiteParams | None = None, R: FloatArray | None = None
) -> Any:
    """The MuJoCo scene of one trial: mount (mocap) + hand, floor, one free object.

    Parameters
    ----------
    hand : ImportedHand
    obj : SuiteObject
    params : SuiteParams, optional
    R : ndarray, shape (3, 3), optional
        Mount orientation (world from hand root); default identity.

    Returns
    -------
    mujoco.MjModel
        Bodies ``mount``, ``object``; the hand's elements prefixed ``hand/``.

    Raises
    ------
    ModelError
        The hand MJCF cannot be attached or the scene does not compile.
    """
    mj = require_mujoco()
    p = params or SuiteParams()
    spec = mj.MjSpec()
    spec.modelname = f"grasp_suite_{hand.name}"
    spec.option.timestep = min(p.timestep, float(hand.model.opt.timestep))
    spec.option.integrator = mj.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mj.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = 10.0
    world = spec.worldbody
    world.add_light(pos=[0, 0, 1.5], dir=[0, 0, -1])
    world.add_geom(
        name="floor", type=mj.mjtGeom.mjGEOM_PLANE, size=[1, 1, 0.05], contype=1, conaffinity=1
    )
    quat = np.zeros(4)
    mj.mju_mat2Quat(quat, np.ascontiguousarray(R if R is not None else np.eye(3)).ravel())
    mount = world.add_body(name="mount", mocap=True, pos=[0, 0, 0.5], quat=quat)
    try:
        child = mj.MjSpec.from_string(hand.mjcf)
    except ValueError as e:
        raise ModelError(f"grasp suite: the hand MJCF of {hand.name!r} does not parse: {e}") from e
    try:
        spec.attach(child, prefix=_HAND_PREFIX, frame=mount.add_frame())
    except ValueError as e:
        raise ModelError(f"grasp suite: MuJoCo refused hand {hand.name!r}: {e}") from e
    if hand.servo:
        s = p.gain_scale
        for act in spec.actuators:
            if act.name.startswith(_HAND_PREFIX):
                g, b = np.array(act.gainprm), np.array(act.biasprm)
                g[0] *= s * s
                b[1] *= s * s
                b[2] *= s
                act.gainprm, act.biasprm = g, b
    body = world.add_body(name="object", pos=[0, 0, obj.half_height + 0.001])
    body.add_freejoint(name="object_free")
    kind = {
        "sphere": mj.mjtGeom.mjGEOM_SPHERE,
        "cylinder": mj.mjtGeom.mjGEOM_CYLINDER,
        "box": mj.mjtGeom.mjGEOM_BOX,
    }[obj.kind]
    size = [*obj.size, 0.0, 0.0][:3]
    gquat = [math.sqrt(0.5), math.sqrt(0.5), 0.0, 0.0] if obj.kind == "cylinder" else [1, 0, 0, 0]
    body.add_geom(
        name="object",
        type=kind,
        size=size,
        quat=gquat,
        mass=obj.mass,
        friction=[obj.friction, 0.005, 0.0001],
        contype=3,
        conaffinity=3,
        condim=4,
        rgba=[0.85, 0.45, 0.2, 1.0],
    )
    try:
        with warnings.catch_warnings():  # the hand's own <option> yields to the scene's
            warnings.filterwarnings("ignore", message="Attach conflict", category=UserWarning)
            return spec.compile()
    except ValueError as e:
        raise ModelError(
            f"grasp suite: the scene of hand {hand.name!r} does not compile: {e}"
        ) from e


# ---------------------------------------------------------------------- trial
def run_trial(
    hand: Any,
    obj: SuiteObject,
    mapping: str = "fingertip",
    params: SuiteParams | None = None,
    _command: _Command | None = None,
) -> TrialResult:
    """Grasp, lift and hold one object with one hand and one mapping.

    Parameters
    ----------
    hand : ImportedHand or str
        The hand, or its name / model path.
    obj : SuiteObject
    mapping : {"joint", "fingertip", "virtual-sphere"}
    params : SuiteParams, optional

    Returns
    -------
    TrialResult

    Raises
    ------
    DataError
        Unknown mapping.
    ModelError
        The hand cannot be mapped (fingers without a human correspondence) or simulated.
    """
    t0 = time.perf_counter()
    mj = require_mujoco()
    p = params or SuiteParams()
    h = _open(hand)
    _check_mapping(mapping)
    if mapping == "auto":
        raise DataError("run_trial: pass one mapping; 'auto' is run_grasp_suite's")
    cmd = _command or _Command(h, mapping, obj.precision)
    R, style = approach_pose(h, cmd.A[0], cmd.A[-1], p.approach)
    model = build_scene(h, obj, p, R)
    d = mj.MjData(model)
    dt = float(model.opt.timestep)

    # hand joints and actuators in the scene
    def jid(name: str) -> int:
        return int(mj.mj_name2id(model, mj.mjtObj.mjOBJ_JOINT, _HAND_PREFIX + name))

    qadr = np.array([model.jnt_qposadr[jid(j)] for j in h.joint_names], dtype=np.intp)
    aid = np.array(
        [
            mj.mj_name2id(model, mj.mjtObj.mjOBJ_ACTUATOR, _HAND_PREFIX + a)
            for a in h.actuator_names
        ],
        dtype=np.intp,
    )
    obj_body = int(mj.mj_name2id(model, mj.mjtObj.mjOBJ_BODY, "object"))
    obj_geom = int(mj.mj_name2id(model, mj.mjtObj.mjOBJ_GEOM, "object"))
    hand_bodies = np.array(
        [model.body(i).name.startswith(_HAND_PREFIX) for i in range(model.nbody)]
    )
    hand_geoms = hand_bodies[model.geom_bodyid]
    hand_geoms &= (model.geom_contype != 0) | (model.geom_conaffinity != 0)

    # heights along the approach, in world coordinates relative to the mount
    X_o, _palm, dk = _root_kinematics(h, cmd.A[0])
    X_c, _, _ = _root_kinematics(h, cmd.A[-1])
    g_c = R @ X_c.mean(axis=0)
    z_mid = 0.5 * float((R @ X_o.mean(axis=0))[2] + g_c[2])
    coll = (h.model.geom_contype != 0) | (h.model.geom_conaffinity != 0)
    low = float(np.min((dk.geom_xpos[coll] @ R.T)[:, 2] - h.model.geom_rbound[coll]))
    z_obj = obj.half_height
    mount_xy = -g_c[:2]
    z_start = z_obj + obj.half_height + p.clearance - low
    z_goal = min(z_obj - z_mid, z_start)

    def command(s: float) -> None:
        if h.servo:
            d.ctrl[aid] = cmd.at(s)
        else:
            hi = np.asarray(h.ctrl_range)[:, 1]
            d.ctrl[aid] = p.torque_fraction * min(max(s, 0.0), 1.0) * hi

    d.qpos[qadr] = h.joints_from_actuators(cmd.A[0])
    d.mocap_pos[0] = [mount_xy[0], mount_xy[1], z_start]
    command(0.0)
    mj.mj_forward(model, d)

    def steps(duration: float) -> int:
        return max(1, round(duration / dt))

    def touching() -> bool:
        for c in d.contact[: d.ncon]:
            g1, g2 = int(c.geom1), int(c.geom2)
            if (g1 == obj_geom and hand_geoms[g2]) or (g2 == obj_geom and hand_geoms[g1]):
                return True
        return False

    def mount_pos(z: float) -> None:
        d.mocap_pos[0] = [mount_xy[0], mount_xy[1], z]

    for _ in range(steps(p.t_settle)):
        mj.mj_step(model, d)
    rest_z = float(d.xpos[obj_body][2])
    # descent
    t_desc = max(0.2, (z_start - z_goal) / p.descent_speed)
    z = z_start
    contact = False
    n = steps(t_desc)
    for i in range(n):
        z = z_start + (z_goal - z_start) * minimum_jerk((i + 1) / n)
        mount_pos(z)
        mj.mj_step(model, d)
        if touching():
            contact = True
            break
    # close, squeeze
    n = steps(p.t_close)
    for i in range(n):
        command(minimum_jerk((i + 1) / n))
        mj.mj_step(model, d)
    for _ in range(steps(p.t_squeeze)):
        mj.mj_step(model, d)
    # lift
    n = steps(p.t_lift)
    for i in range(n):
        mount_pos(z + p.lift * minimum_jerk((i + 1) / n))
        mj.mj_step(model, d)
    lift_height = float(d.xpos[obj_body][2]) - rest_z
    z_top = z + p.lift

    def rel() -> FloatArray:
        out: FloatArray = R.T @ (d.xpos[obj_body] - np.array([mount_xy[0], mount_xy[1], z_top]))
        return out

    held = rel()
    n = steps(p.t_hold)
    hold_time = p.t_hold
    for i in range(n):
        mj.mj_step(model, d)
        if float(np.linalg.norm(rel() - held)) > p.hold_tolerance:
            hold_time = i * dt
            break
    if not np.all(np.isfinite(d.qpos)):
        raise ModelError(
            f"grasp suite: the simulation of hand {h.name!r} diverged (non-finite state); "
            "lower SuiteParams.gain_scale or timestep"
        )
    success = lift_height >= p.success_lift and hold_time >= p.t_hold - 1e-9
    return TrialResult(
        object=obj.name,
        mapping=mapping,
        success=bool(success),
        lift_height=lift_height,
        hold_time=float(hold_time),
        shape_error=cmd.shape_error,
        contact_at_descent=contact,
        wall_time=time.perf_counter() - t0,
        extra={"style": style},
    )


# ---------------------------------------------------------------------- suite
def run_grasp_suite(
    hand_name_or_path: Any,
    mapping: str = "fingertip",
    objects: Sequence[str] | str | None = None,
    progress: bool = False,
    params: SuiteParams | None = None,
) -> dict[str, Any]:
    """Run the grasp suite of one hand.

    Parameters
    ----------
    hand_name_or_path : str, Path or ImportedHand
        A name of :func:`~handsdvi.devices.hands.hand_names`, a URDF / MJCF path, or a hand.
    mapping : {"joint", "fingertip", "virtual-sphere", "auto"}
        ``auto`` runs every mapping and keeps the one of highest success rate (ties: the
        smaller mean shape error).
    objects : sequence of str or str, optional
        Object names (default: all of :data:`DEFAULT_OBJECTS`).
    progress : bool
        Print one line per trial on stderr.
    params : SuiteParams, optional

    Returns
    -------
    dict
        ``hand``, ``mapping`` (the one kept), ``results`` (one entry per object: ``object,
        mapping, success, lift_height, hold_time, shape_error, wall_time``), ``success_rate``;
        with ``auto`` also ``by_mapping`` (mapping -> success rate) and ``all_results``.

    Raises
    ------
    DataError
        Unknown object or mapping.
    ModelError
        The hand cannot be opened, mapped or simulated (e.g. a path that does not exist).
    """
    names = _check_mapping(mapping)
    objs = resolve_objects(objects)
    h = _open(hand_name_or_path)
    p = params or SuiteParams()
    runs: dict[str, list[TrialResult]] = {}
    for mname in names:
        cache: dict[bool, _Command] = {}
        rs = []
        for o in objs:
            if o.precision not in cache:
                cache[o.precision] = _Command(h, mname, o.precision)
            r = run_trial(h, o, mname, p, _command=cache[o.precision])
            rs.append(r)
            if progress:
                print(
                    f"{h.name} {mname:>14} {o.name:>10}: {'ok  ' if r.success else 'fail'} "
                    f"lift {100 * r.lift_height:5.1f} cm, hold {r.hold_time:.2f} s "
                    f"({r.wall_time:.1f} s)",
                    file=sys.stderr,
                )
        runs[mname] = rs

    def score(m: str) -> tuple[float, float]:
        rs = runs[m]
        return (
            float(np.mean([r.success for r in rs])),
            -float(np.mean([r.shape_error for r in rs])),
        )

    best = max(names, key=score)
    out: dict[str, Any] = {
        "hand": h.name,
        "mapping": best,
        "results": [r.as_json() for r in runs[best]],
        "success_rate": score(best)[0],
    }
    if mapping == "auto":
        out["by_mapping"] = {m: score(m)[0] for m in names}
        out["all_results"] = [r.as_json() for m in names for r in runs[m]]
    return out
