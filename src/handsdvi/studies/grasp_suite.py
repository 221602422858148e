"""The grasp suite: the same human grasp commands drive any imported hand to grasp and lift.

Issue 6, item 4. One human command, the closing motion of the paradigmatic hand spanned by the
grasp primitives (:func:`~handsdvi.kinematics.grasp_postures.primitive_posture` towards
``Q_POWER``, or ``Q_PRECISION`` for small objects), is carried onto a robot hand by
a mapping (:func:`~handsdvi.mapping.make_mapping` on the hand in actuation coordinates,
:class:`~handsdvi.mapping.ActuatedHand`) and the robot grasps, lifts 10 cm and holds 3 s each
object of a set, in MuJoCo, with real contact physics.

Results (tests/studies/test_grasp_suite.py, default object set): Allegro with the joint mapping
7/7, LEAP with the virtual sphere 7/7, Schunk SVH with the joint mapping 6/7, Barrett with the
virtual sphere 7/7; ``handsdvi grasp-suite --hand NAME --mapping all`` runs the four mappings.
The outcome of one trial is sensitive to small changes of the planned placement (objects
squeezed between a few point-like contacts); the planner's simulated tries (below) are what
makes it reliable.

The command
-----------
The human pre-shapes (closure -0.5: wider than the relaxed hand, as the grip aperture of a
reach-to-grasp opens wider than the object), closes through the grasp posture (closure 1) and
on to closure 1.4 (squeezing), clipped to the human joint limits; 101 samples, each mapped onto
the robot (a warm-started mapping gets 3 passes per sample).

Scene
-----
The hand's MJCF (``ImportedHand.mjcf``) is attached (:meth:`mujoco.MjSpec.attach`) under a
free body, the mount, welded (stiffly) to a *mocap* target that the script moves (an ideal arm;
the weld gives the hand real velocities, which friction needs); a floor far below; one free
object *presented* 30 cm up: held by a weld (``presenter``) until the hand has closed and
squeezed, then let go, as the experimenter presents and releases the object in seed 003 §4.3.
Options: time step 2 ms (the hand's own when smaller; a trial that MuJoCo finds unstable is
rerun at half the step, down to 0.25 ms: ``extra["timestep"]``), implicit-fast integration,
elliptic friction cones with ``impratio`` 10. The object's contacts are stiff (``solref``
4 ms, priority over the hand's): MuJoCo's default lets a squeezed 4 cm cube sink 7 mm into the
fingers. Objects touch every hand geometry
(``contype = conaffinity = 3``). Servo gains: the importer's 10 Hz rule (``kp = I w^2``) times
``gain_scale**2`` (default 3: 30 Hz), ``kv`` times ``gain_scale``, still critically damped;
the importer's model is not changed. The SoftHand (``servo`` False) is driven by its torque
motor (``torque_fraction`` of its upper limit, ramped with the closure).

The planner (:func:`plan_grasp`, then the trial's own checks)
-------------------------------------------------------------
1. *Point cloud.* The hand's collision geometry is reduced to points (each geom's centre and
   two points along the longest axis of its bounding box, with its smallest half-size as
   thickness), labelled by finger (or palm), at 51 samples of the closing motion. The object is
   taken as a sphere of its half width ``r``. Candidate centres on a grid over the hand's reach
   are kept when the open hand clears them (every point more than ``r`` + thickness + 5 mm
   away) and at least two groups (fingers, palm) touch them during the closure; their score is
   the number of groups touching (+1 with the thumb), minus 4 times the *balance* (``|mean of
   the groups' unit pushes|``: 0 when the pushes cancel), minus a penalty for contacts after
   closure 0.8. For each candidate the thumb's opposition axis (open hand) lies along world
   ``x`` and world down points from the open hand's centroid to the object, across that axis.
   No candidate at all is a failed trial (``extra["reason"]``).
2. *MuJoCo's geometry.* The best 20 are re-ranked in the trial's scene with ``mj_geomDistance``
   between the object and every hand geom: the open hand must clear the object at the grasp and
   on the way down; along the closing motion (every 5th sample) each geom's first touch gives
   its group and its push; same score.
3. *Simulated tries.* The best ``plan_trials`` (3) are each grasped in a short simulated trial
   (close, squeeze, release, lift 3 cm, hold 0.5 s) and the trial proper runs the one that held
   best. This is planning with the simulator as the planner's model (a robot with a perfect
   model of the scene could do the same); the trial itself is one attempt.

Trial
-----
Start 3 cm above the planned pose (raised further until the open hand clears the object);
settle 0.3 s; descend (minimum jerk, 10 cm/s mean) until the pose or the first hand-object
contact; close 1 s (minimum jerk; the mapped actuator targets go to the servos, ``ctrl = a``);
squeeze 0.5 s; release; lift 10 cm (minimum jerk, 1 s); hold 3 s. ``lift_height`` is the
object's rise from its release to the end of the lift; ``hold_time`` how long, after the lift,
the object stays within 2 cm of its position relative to the mount (up to 3 s). Success:
``lift_height >= 0.08`` m and the object held for the whole 3 s.

``shape_error`` is the fingertip-shape error of the mapping against the human posture: the
RMS over the closing motion and the fingertips of ``|| x_r(a) - x_h* ||``, with ``x_r(a)`` the
robot fingertips of the mapped posture (kinematics, without contact) and
``x_h* = pair.to_robot(human fingertips)`` (m).
"""

from __future__ import annotations

import logging
import math
import time
import warnings
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from handsdvi._checks import check_float
from handsdvi._mujoco import require_mujoco
from handsdvi._progress import Progress, Steps
from handsdvi.devices.hands.planner import (
    HAND_PREFIX,
    ClosingMotion,
    GraspPlan,
    NoPlacementError,
    plan_grasp,
    rank_plans,
)
from handsdvi.devices.hands.scene import attach_hand, stiffen_servos
from handsdvi.errors import DataError, ModelError
from handsdvi.kinematics.profiles import minimum_jerk

logger = logging.getLogger(__name__)

__all__ = [
    "DEFAULT_OBJECTS",
    "SUITE_MAPPINGS",
    "ClosingMotion",
    "GraspPlan",
    "SuiteObject",
    "SuiteParams",
    "TrialResult",
    "build_scene",
    "choose_plan",
    "plan_grasp",
    "resolve_objects",
    "run_grasp_suite",
    "run_trial",
    "stiffen_servos",
]

FloatArray = NDArray[np.float64]

SUITE_MAPPINGS: tuple[str, ...] = ("joint", "fingertip", "virtual-sphere", "auto")
"""The mappings the suite runs (``all`` runs each and keeps the best); ``auto`` is the
synergy-space mapping (:class:`~handsdvi.mapping.SynergyMapping`)."""

_MAX_RISE = 0.2  # m: the highest start above the grasp
_HALVINGS = 3  # an unstable trial is rerun with half the step, this many times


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
        """Height of its centre above its support when it rests (m)."""
        return float(self.size[2] if self.kind == "box" else self.size[0])

    @property
    def half_width(self) -> float:
        """Half its width across the grasp (world ``x``) (m)."""
        return float(self.size[0])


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
    present_height : float
        Height at which the object is presented (m).
    preshape, squeeze : float
        The human command's first and last closure (module docstring).
    plan_trials : int
        How many of the best-ranked placements the planner tries in a short simulated grasp
        before the trial (1: the best-ranked, untried).
    arm_timeconst : float
        Time constant of the weld that carries the mount to its target (s; at least two
        steps).
    contact_timeconst : float
        Time constant of the object's contacts (s; at least two steps; MuJoCo's default is
        0.02, which lets a squeezed 4 cm cube sink 7 mm into the fingers).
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
    present_height: float = 0.3
    preshape: float = -0.5
    squeeze: float = 1.4
    plan_trials: int = 3
    arm_timeconst: float = 0.004
    contact_timeconst: float = 0.004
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
            "present_height",
            "arm_timeconst",
            "contact_timeconst",
        ):
            check_float(key, getattr(self, key), positive=True)
        for key in ("t_settle", "t_squeeze", "t_hold", "clearance", "success_lift"):
            check_float(key, getattr(self, key), nonnegative=True)
        if not (isinstance(self.plan_trials, int) and self.plan_trials >= 1):
            raise DataError(f"plan_trials: expected an integer >= 1, got {self.plan_trials!r}")
        if not check_float("preshape", self.preshape) < 1.0 < check_float("squeeze", self.squeeze):
            raise DataError(
                f"preshape, squeeze: expected preshape < 1 < squeeze, got {self.preshape}, "
                f"{self.squeeze}"
            )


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
    if mapping == "all":
        return SUITE_MAPPINGS
    if mapping not in SUITE_MAPPINGS:
        raise DataError(f"mapping: unknown {mapping!r}; expected one of {[*SUITE_MAPPINGS, 'all']}")
    return (mapping,)


def _open(hand: Any) -> Any:
    if not isinstance(hand, str) and hasattr(hand, "mjcf"):
        return hand
    from handsdvi.devices.hands import open_hand

    return open_hand(str(hand))


# ---------------------------------------------------------------------- commands
class _Command(ClosingMotion):
    """The closing motion of one grasp type, mapped onto the hand (sampled, 101 points).

    The human pre-shapes (opens beyond the relaxed hand, closure ``preshape`` < 0, as the grip
    aperture of a reach-to-grasp opens wider than the object), then closes through the grasp
    posture (closure 1) on to closure ``squeeze`` (all clipped to the human joint limits): an
    operator squeezing the object, so that the robot's servos press on it wherever it is
    touched first.
    """

    def __init__(
        self,
        hand: Any,
        mapping: str,
        precision: bool,
        n: int = 101,
        preshape: float = -0.5,
        squeeze: float = 1.4,
    ) -> None:
        from handsdvi.kinematics.grasp_postures import primitive_posture
        from handsdvi.kinematics.paradigmatic import ParadigmaticHand
        from handsdvi.mapping import ActuatedHand, HandPair, make_mapping

        robot = ActuatedHand(hand)
        pair = HandPair(robot)
        mp = make_mapping(mapping, pair)
        p = 1.0 if precision else 0.0
        lim = ParadigmaticHand().limits
        self.c = np.linspace(0.0, 1.0, n)
        mp.reset()
        A = np.empty((n, robot.lower.size))
        err2 = 0.0
        for i, c in enumerate(self.c):
            closure = preshape + float(c) * (squeeze - preshape)
            q_h = np.clip(primitive_posture(closure, p), lim[:, 0], lim[:, 1])
            # a warm-started mapping gets a few passes per sample (stream-like convergence)
            for _ in range(10 if i == 0 else 3):
                mp.map(q_h, A[i])
            x_r = robot.fingertip_positions(A[i])
            x_h = pair.to_robot(pair.human_tips(q_h))
            err2 += float(np.mean(np.sum((x_r - x_h) ** 2, axis=1)))
        super().__init__(A, self.c, math.sqrt(err2 / n))


# ---------------------------------------------------------------------- pose
# ---------------------------------------------------------------------- scene
def build_scene(
    hand: Any, obj: SuiteObject, params: SuiteParams | None = None, R: FloatArray | None = None
) -> Any:
    """The MuJoCo scene of one trial: the hand on a mount, floor, one presented free object.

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
        Bodies ``target`` (mocap), ``mount`` (free, welded to the target by ``arm``), ``object``
        (held by the weld ``presenter``, active); the hand's elements prefixed ``hand/``.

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
    # the mount is a free body welded to a mocap target: moving the target moves the hand with
    # real velocities (a mocap body itself is teleported, and its contacts see no velocity:
    # friction could never drag an object along)
    world.add_body(name="target", mocap=True, pos=[0, 0, 0.5], quat=quat)
    mount = world.add_body(name="mount", pos=[0, 0, 0.5], quat=quat)
    mount.add_freejoint(name="mount_free")
    mount.explicitinertial = True  # a wrist flange of its own (hands whose root moves)
    mount.mass, mount.inertia = 1.0, [1e-2, 1e-2, 1e-2]
    arm = spec.add_equality()
    arm.name, arm.type, arm.objtype = "arm", mj.mjtEq.mjEQ_WELD, mj.mjtObj.mjOBJ_BODY
    arm.name1, arm.name2 = "mount", "target"
    arm_data = np.zeros(12)
    arm_data[6] = 1.0  # relpose: identity
    arm_data[10] = 1.0
    arm.data = arm_data
    arm.solref = [max(p.arm_timeconst, 2.0 * spec.option.timestep), 1.0]
    arm.solimp = [0.99, 0.999, 0.001, 0.5, 2.0]
    attach_hand(spec, hand, mount)
    if hand.servo:
        stiffen_servos(spec, p.gain_scale, HAND_PREFIX)
    body = world.add_body(name="object", pos=[0.0, 0.0, p.present_height])
    body.add_freejoint(name="object_free")
    weld = spec.add_equality()
    weld.name, weld.type, weld.objtype = "presenter", mj.mjtEq.mjEQ_WELD, mj.mjtObj.mjOBJ_BODY
    weld.name1 = "object"
    data = np.zeros(12)
    data[10] = 1.0  # relpose zero: the reference pose; torque scale 1
    weld.data = data
    weld.solref = [2.0 * spec.option.timestep, 1.0]  # as stiff as the step allows
    weld.solimp = [0.99, 0.999, 0.001, 0.5, 2.0]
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
        priority=1,  # its contact parameters win over the hand's
        solref=[max(p.contact_timeconst, 2.0 * spec.option.timestep), 1.0],
        solimp=[0.95, 0.99, 0.001, 0.5, 2.0],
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
    observer: Callable[[str, Any, Any], None] | None = None,
) -> TrialResult:
    """Grasp, lift and hold one object with one hand and one mapping.

    Parameters
    ----------
    hand : ImportedHand or str
        The hand, or its name / model path.
    obj : SuiteObject
    mapping : {"joint", "fingertip", "virtual-sphere"}
    params : SuiteParams, optional
    observer : callable, optional
        ``observer(phase, model, data)`` after every step of the phases ``descend``,
        ``close``, ``lift``, ``hold``: to render or inspect the trial.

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
    p = params or SuiteParams()
    h = _open(hand)
    _check_mapping(mapping)
    if mapping == "all":
        raise DataError("run_trial: pass one mapping; 'all' is run_grasp_suite's")
    cmd = _command or _Command(h, mapping, obj.precision, preshape=p.preshape, squeeze=p.squeeze)
    chosen = choose_plan(h, obj, cmd, p, mapping)
    if isinstance(chosen, str):  # the mapped motion cannot close on this object: a failure
        return TrialResult(
            object=obj.name,
            mapping=mapping,
            success=False,
            lift_height=0.0,
            hold_time=0.0,
            shape_error=cmd.shape_error,
            wall_time=time.perf_counter() - t0,
            extra={"reason": chosen},
        )
    best, model = chosen
    return _stable_run(h, obj, mapping, cmd, best, p, model, observer, t0)


def choose_plan(
    h: Any, obj: SuiteObject, cmd: Any, p: SuiteParams, mapping: str = "auto"
) -> tuple[GraspPlan, Any] | str:
    """The planner's three stages (module docstring) for a closing motion ``cmd``.

    ``cmd`` has ``A``, ``c``, ``at(s)`` and ``shape_error``. Returns the chosen plan and the
    trial's scene, or the reason no placement closes on the object.
    """
    try:
        plans = plan_grasp(h, cmd, obj)
    except NoPlacementError as e:
        return str(e)
    model = build_scene(h, obj, p, plans[0].R)
    p_obj = np.array([0.0, 0.0, p.present_height])
    ranked = rank_plans(model, h, cmd, plans, p.clearance, p_obj)
    best = ranked[0]
    if p.plan_trials > 1 and len(ranked) > 1:
        # the planner's own check: each of the best few grasped in a short simulated trial
        # (close, squeeze, release, lift 3 cm, hold 0.5 s); the trial proper runs the best
        probe = replace(p, lift=0.03, t_hold=0.5, success_lift=0.02, t_settle=0.1)
        t0 = time.perf_counter()
        scored = []
        for k, cand in enumerate(ranked[: p.plan_trials]):
            r = _stable_run(h, obj, mapping, cmd, cand, probe, model, None, t0)
            scored.append(((r.success, r.hold_time, r.lift_height, -k), cand))
        best = max(scored, key=lambda sc: sc[0])[1]
    return best, model


def _stable_run(
    h: Any,
    obj: SuiteObject,
    mapping: str,
    cmd: _Command,
    plan: GraspPlan,
    p: SuiteParams,
    model: Any,
    observer: Callable[[str, Any, Any], None] | None,
    t0: float,
) -> TrialResult:
    """One trial, rerun at half the step while MuJoCo finds it unstable."""
    mj = require_mujoco()
    for k in range(_HALVINGS + 1):
        if k:
            model.opt.timestep = float(model.opt.timestep) / 2.0
        with _mujoco_warnings_caught(mj):
            out = _simulate(h, obj, mapping, cmd, plan, p, model, observer, t0)
        if out is not None:
            return out
    raise ModelError(
        f"grasp suite: the simulation of hand {h.name!r} is unstable down to a step of "
        f"{model.opt.timestep:.2g} s; lower SuiteParams.gain_scale"
    )


@contextmanager
def _mujoco_warnings_caught(mj: Any) -> Iterator[None]:
    """MuJoCo's instability warnings are handled (the step is halved), not printed."""
    previous = mj.get_mju_user_warning()
    mj.set_mju_user_warning(lambda msg: None)
    try:
        yield
    finally:
        mj.set_mju_user_warning(previous)


def _simulate(
    h: Any,
    obj: SuiteObject,
    mapping: str,
    cmd: _Command,
    plan: GraspPlan,
    p: SuiteParams,
    model: Any,
    observer: Callable[[str, Any, Any], None] | None,
    t0: float,
) -> TrialResult | None:
    """One trial at the model's time step (run_trial); None where MuJoCo finds it unstable."""
    mj = require_mujoco()
    d = mj.MjData(model)
    dt = float(model.opt.timestep)

    def jid(name: str) -> int:
        return int(mj.mj_name2id(model, mj.mjtObj.mjOBJ_JOINT, HAND_PREFIX + name))

    qadr = np.array([model.jnt_qposadr[jid(j)] for j in h.joint_names], dtype=np.intp)
    aid = np.array(
        [mj.mj_name2id(model, mj.mjtObj.mjOBJ_ACTUATOR, HAND_PREFIX + a) for a in h.actuator_names],
        dtype=np.intp,
    )
    obj_body = int(mj.mj_name2id(model, mj.mjtObj.mjOBJ_BODY, "object"))
    obj_geom = int(mj.mj_name2id(model, mj.mjtObj.mjOBJ_GEOM, "object"))
    hand_bodies = np.array([model.body(i).name.startswith(HAND_PREFIX) for i in range(model.nbody)])
    hand_geoms = hand_bodies[model.geom_bodyid]
    hand_geoms &= (model.geom_contype != 0) | (model.geom_conaffinity != 0)

    p_obj = np.array([0.0, 0.0, p.present_height])
    presenter = int(mj.mj_name2id(model, mj.mjtObj.mjOBJ_EQUALITY, "presenter"))

    def command(s: float) -> None:
        if h.servo:
            d.ctrl[aid] = cmd.at(s)
        else:
            hi = np.asarray(h.ctrl_range)[:, 1]
            d.ctrl[aid] = p.torque_fraction * min(max(s, 0.0), 1.0) * hi

    def touching() -> bool:
        for c in d.contact[: d.ncon]:
            g1, g2 = int(c.geom1), int(c.geom2)
            if (g1 == obj_geom and hand_geoms[g2]) or (g2 == obj_geom and hand_geoms[g1]):
                return True
        return False

    mount_q = int(model.jnt_qposadr[mj.mj_name2id(model, mj.mjtObj.mjOBJ_JOINT, "mount_free")])

    def mount_at(z: float, teleport: bool = False) -> None:
        d.mocap_pos[0] = [goal[0], goal[1], goal[2] + z]
        if teleport:  # the mount too, at rest (before the trial starts)
            d.qpos[mount_q : mount_q + 3] = d.mocap_pos[0]
            d.qpos[mount_q + 3 : mount_q + 7] = d.mocap_quat[0]
            d.qvel[:] = 0.0

    # the candidate MuJoCo's own geometry ranks best, then the start: above it, raised further
    # until the open hand clears the object on the way down
    d.qpos[qadr] = h.joints_from_actuators(cmd.A[0])
    command(0.0)
    quat = np.zeros(4)
    R = plan.R
    mj.mju_mat2Quat(quat, np.ascontiguousarray(R).ravel())
    d.mocap_quat[0] = quat
    rise = p.clearance
    goal = p_obj - R @ plan.center
    while True:
        mount_at(rise, teleport=True)
        mj.mj_forward(model, d)
        if not touching() or rise >= _MAX_RISE:
            break
        rise += 0.01

    def steps(duration: float) -> int:
        return max(1, round(duration / dt))

    for _ in range(steps(p.t_settle)):
        mj.mj_step(model, d)
    # descent: to the grasp, or to the first hand-object contact
    n = steps(max(0.2, rise / p.descent_speed))
    z = rise
    contact = False
    for i in range(n):
        z = rise * (1.0 - minimum_jerk((i + 1) / n))
        mount_at(z)
        mj.mj_step(model, d)
        if observer:
            observer("descend", model, d)
        if touching():
            contact = True
            break
    # close, squeeze
    n = steps(p.t_close)
    for i in range(n):
        command(minimum_jerk((i + 1) / n))
        mj.mj_step(model, d)
        if observer:
            observer("close", model, d)
    for _ in range(steps(p.t_squeeze)):
        mj.mj_step(model, d)
        if observer:
            observer("close", model, d)
    d.eq_active[presenter] = 0  # the presenter lets go
    rest_z = float(d.xpos[obj_body][2])
    # lift
    n = steps(p.t_lift)
    for i in range(n):
        mount_at(z + p.lift * minimum_jerk((i + 1) / n))
        mj.mj_step(model, d)
        if observer:
            observer("lift", model, d)
    lift_height = float(d.xpos[obj_body][2]) - rest_z

    def rel() -> FloatArray:
        out: FloatArray = R.T @ (d.xpos[obj_body] - d.qpos[mount_q : mount_q + 3])
        return out

    held = rel()
    n = steps(p.t_hold)
    hold_time = p.t_hold
    for i in range(n):
        mj.mj_step(model, d)
        if observer:
            observer("hold", model, d)
        if float(np.linalg.norm(rel() - held)) > p.hold_tolerance:
            hold_time = i * dt
            break
    bad = d.warning[mj.mjtWarning.mjWARN_BADQACC].number > 0
    if bad or not np.all(np.isfinite(d.qpos)):
        return None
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
        extra={
            "s_contact": plan.s_contact,
            "groups": plan.groups,
            "balance": plan.balance,
            "timestep": dt,
        },
    )


# ---------------------------------------------------------------------- suite
def run_grasp_suite(
    hand_name_or_path: Any,
    mapping: str = "fingertip",
    objects: Sequence[str] | str | None = None,
    progress: Progress | None = None,
    params: SuiteParams | None = None,
) -> dict[str, Any]:
    """Run the grasp suite of one hand.

    Parameters
    ----------
    hand_name_or_path : str, Path or ImportedHand
        A name of :func:`~handsdvi.devices.hands.hand_names`, a URDF / MJCF path, or a hand.
    mapping : {"joint", "fingertip", "virtual-sphere", "auto", "all"}
        ``auto`` is the synergy-space mapping; ``all`` runs every mapping and keeps the one
        of highest success rate (ties: the
        smaller mean shape error).
    objects : sequence of str or str, optional
        Object names (default: all of :data:`DEFAULT_OBJECTS`).
    progress : callable, optional
        ``progress(done, total)`` after each trial (:mod:`handsdvi._progress`); each trial's
        outcome is also logged (``logging``, INFO).
    params : SuiteParams, optional

    Returns
    -------
    dict
        ``hand``, ``mapping`` (the one kept), ``results`` (one entry per object: ``object,
        mapping, success, lift_height, hold_time, shape_error, wall_time``), ``success_rate``;
        with ``all`` also ``by_mapping`` (mapping -> success rate) and ``all_results``.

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
    steps = Steps(progress, len(names) * len(objs))
    for mname in names:
        cache: dict[bool, _Command] = {}
        rs = []
        for o in objs:
            if o.precision not in cache:
                cache[o.precision] = _Command(
                    h, mname, o.precision, preshape=p.preshape, squeeze=p.squeeze
                )
            r = run_trial(h, o, mname, p, _command=cache[o.precision])
            rs.append(r)
            logger.info(
                "%s %14s %10s: %s lift %5.1f cm, hold %.2f s (%.1f s)",
                h.name, mname, o.name, "ok  " if r.success else "fail",
                100 * r.lift_height, r.hold_time, r.wall_time,
            )  # fmt: skip
            steps.advance()
        runs[mname] = rs
    steps.close()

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
    if mapping == "all":
        out["by_mapping"] = {m: score(m)[0] for m in names}
        out["all_results"] = [r.as_json() for m in names for r in runs[m]]
    return out
