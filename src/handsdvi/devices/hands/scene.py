"""MuJoCo scenes of an imported hand: the hand fixed in the world, an optional fixed ball.

:func:`fixed_hand_scene` attaches the hand's MJCF (``ImportedHand.mjcf``) under a static body
at ``pos`` with orientation ``R`` (world from hand root), its elements prefixed
:data:`~handsdvi.devices.hands.planner.HAND_PREFIX`, its servos as imported (the importer's
10 Hz rule; ``gain_scale`` stiffens them, :func:`stiffen_servos`), and an optional rigid ball
fixed in the world (the teleoperation ``balls`` scenario of seed 002 §IV-A). Options as the
grasp suite's scene (:mod:`handsdvi.studies.grasp_suite`): implicit-fast integration, the
ball's contacts stiff (``solref`` 4 ms) and winning over the hand's; pyramidal friction cones
(see the code).
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
from numpy.typing import NDArray

from handsdvi._mujoco import require_mujoco
from handsdvi.devices.hands.planner import HAND_PREFIX
from handsdvi.errors import ModelError

__all__ = ["BALL_GEOM", "attach_hand", "fixed_hand_scene", "stiffen_servos"]

FloatArray = NDArray[np.float64]

BALL_GEOM = "ball"
"""The ball's geom name in a :func:`fixed_hand_scene`."""


def stiffen_servos(spec: Any, gain_scale: float, prefix: str = "") -> None:
    """Multiply the bandwidth of the position servos named ``prefix...`` by ``gain_scale``.

    ``kp`` by ``gain_scale**2`` and ``kv`` by ``gain_scale`` (still critically damped).
    """
    s = float(gain_scale)
    for act in spec.actuators:
        if act.name.startswith(prefix):
            g, b = np.array(act.gainprm), np.array(act.biasprm)
            g[0] *= s * s
            b[1] *= s * s
            b[2] *= s
            act.gainprm, act.biasprm = g, b


def attach_hand(spec: Any, hand: Any, parent: Any) -> None:
    """Attach ``hand``'s MJCF under the body ``parent`` of ``spec`` (prefix ``hand/``).

    Raises
    ------
    ModelError
        The MJCF does not parse or MuJoCo refuses to attach it.
    """
    mj = require_mujoco()
    try:
        child = mj.MjSpec.from_string(hand.mjcf)
    except ValueError as e:
        raise ModelError(f"hand {hand.name!r}: its MJCF does not parse: {e}") from e
    for g in list(child.worldbody.geoms):  # the hand's own scenery (floors): not the hand
        child.delete(g)
    try:
        spec.attach(child, prefix=HAND_PREFIX, frame=parent.add_frame())
    except ValueError as e:
        raise ModelError(f"MuJoCo refused hand {hand.name!r}: {e}") from e


def fixed_hand_scene(
    hand: Any,
    ball_center: FloatArray | None = None,
    ball_radius: float = 0.04,
    R: FloatArray | None = None,
    pos: tuple[float, float, float] = (0.0, 0.0, 0.3),
    timestep: float = 1e-3,
    gain_scale: float = 1.0,
) -> Any:
    """The hand fixed at ``pos``/``R``, with a rigid ball at ``ball_center`` (hand root frame).

    Returns
    -------
    mujoco.MjModel

    Raises
    ------
    ModelError
        The hand cannot be attached or the scene does not compile.
    """
    mj = require_mujoco()
    spec = mj.MjSpec()
    spec.modelname = f"fixed_{hand.name}"
    spec.option.timestep = min(float(timestep), float(hand.model.opt.timestep))
    spec.option.integrator = mj.mjtIntegrator.mjINT_IMPLICITFAST
    # pyramidal cones: with elliptic ones a finger's first touch of the fixed ball (links of
    # a few grams on an immovable body) blows up within one step on the Allegro hand
    spec.option.cone = mj.mjtCone.mjCONE_PYRAMIDAL
    Rm = np.eye(3) if R is None else np.asarray(R, dtype=np.float64)
    quat = np.zeros(4)
    mj.mju_mat2Quat(quat, np.ascontiguousarray(Rm).ravel())
    world = spec.worldbody
    world.add_light(pos=[0, 0, 1.5], dir=[0, 0, -1])
    mount = world.add_body(name="mount", pos=list(pos), quat=quat)
    attach_hand(spec, hand, mount)
    if hand.servo:
        stiffen_servos(spec, gain_scale, HAND_PREFIX)
    if ball_center is not None:
        c = np.asarray(pos) + Rm @ np.asarray(ball_center, dtype=np.float64)
        ball = world.add_body(name="ball", pos=c.tolist())
        ball.add_geom(
            name=BALL_GEOM,
            type=mj.mjtGeom.mjGEOM_SPHERE,
            size=[float(ball_radius), 0.0, 0.0],
            contype=3,
            conaffinity=3,
            condim=3,
            priority=1,
            friction=[0.8, 0.005, 0.0001],
            solref=[max(0.004, 2.0 * spec.option.timestep), 1.0],
            solimp=[0.95, 0.99, 0.001, 0.5, 2.0],
            rgba=[0.85, 0.45, 0.2, 1.0],
        )
    try:
        with warnings.catch_warnings():  # the hand's own <option> yields to the scene's
            warnings.filterwarnings("ignore", message="Attach conflict", category=UserWarning)
            return spec.compile()
    except ValueError as e:
        raise ModelError(f"the scene of hand {hand.name!r} does not compile: {e}") from e
