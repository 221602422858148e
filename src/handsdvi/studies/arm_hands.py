"""Any imported hand on the arm (issue 6, item 5): an :class:`ArmHand` from a hand model.

:func:`imported_arm_hand` turns an :class:`~handsdvi.devices.hands.ImportedHand` (URDF, MJCF or a
built-in) into the :class:`~handsdvi.devices.arm.model.ArmHand` that
:func:`~handsdvi.studies.arm_demo.run_arm_demo` carries, with no hand-specific code:

* the closing command is the grasp suite's (:class:`~handsdvi.studies.grasp_suite`): the human
  power closing motion mapped onto the hand by ``mapping``; closure 0 and 1 of the arm's
  command are its first and last postures;
* how the hand meets an object comes from the suite's planner (:func:`plan_grasp`) for a
  sphere of ``plan_radius`` (with ``on_table``, resting on the table: no finger below it):
  its world-down direction becomes the flange's ``z`` (out of the flange, towards the
  object), its opposition axis (thumb to fingers) the flange's ``y`` (the axis the arm demo
  turns along the box's long side), and the planned object centre the tool centre point;
* ``max_width`` is the open hand's opposition width less 1 cm;
* the servo gains are stiffened as in the grasp suite (``gain_scale``), the hand's own scenery
  (floors) dropped, and the hand wrapped in one root body ``handsdvi_wrist`` that carries the
  rotation.
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np

from handsdvi._mujoco import require_mujoco
from handsdvi.devices.arm.model import ArmHand
from handsdvi.devices.hands.planner import HandCloud, plan_grasp
from handsdvi.devices.hands.scene import stiffen_servos
from handsdvi.errors import ModelError
from handsdvi.studies.grasp_suite import SuiteObject, _Command

__all__ = ["imported_arm_hand"]

_PREFIX = "imported_"  # on every name of the hand inside the wrapper


def imported_arm_hand(
    hand: Any,
    mapping: str = "joint",
    plan_radius: float = 0.03,
    gain_scale: float = 3.0,
    on_table: bool = False,
) -> ArmHand:
    """The arm's view of an imported hand (module docstring).

    Parameters
    ----------
    hand : ImportedHand
    mapping : str
        A mapping name (``joint``, ``fingertip``, ``virtual-sphere``, ``auto``).
    plan_radius : float
        Radius of the sphere the grasp is planned for (m).
    gain_scale : float
        Servo bandwidth multiplier (as :class:`~handsdvi.studies.grasp_suite.SuiteParams`).
    on_table : bool
        Plan for an object resting on a table (no finger below its bottom). Measured on the
        arm demo, 5 objects: Allegro 4/5 with it (2/3 without), Barrett 1/5 (5/5 without).

    Raises
    ------
    ModelError
        The hand cannot be mapped, no grasp of the sphere is found, or MuJoCo refuses the model.
    """
    mj = require_mujoco()
    cmd = _Command(hand, mapping, precision=False)
    obj = SuiteObject("plan", "sphere", (plan_radius,), 0.1)
    plan = plan_grasp(hand, cmd, obj, support=plan_radius if on_table else None)[0]
    o = plan.R.T @ np.array([1.0, 0.0, 0.0])  # the opposition axis, root frame
    n = plan.R.T @ np.array([0.0, 0.0, -1.0])  # world down at the grasp, root frame
    Q = np.vstack([np.cross(o, n), o, n])  # flange from root
    quat = np.zeros(4)
    mj.mju_mat2Quat(quat, np.ascontiguousarray(Q).ravel())
    spec = mj.MjSpec()
    spec.modelname = f"{hand.name}_on_arm"
    wrist = spec.worldbody.add_body(name="handsdvi_wrist", quat=quat)
    try:
        child = mj.MjSpec.from_string(hand.mjcf)
    except ValueError as e:
        raise ModelError(f"arm hand: the MJCF of {hand.name!r} does not parse: {e}") from e
    for g in list(child.worldbody.geoms):
        child.delete(g)
    spec.meshdir, spec.texturedir = child.meshdir, child.texturedir  # absolute: files resolve
    spec.compiler.degree = child.compiler.degree
    if hand.servo:
        stiffen_servos(child, gain_scale)
    try:
        with warnings.catch_warnings():  # the hand's own <option> yields to the arm's
            warnings.filterwarnings("ignore", message=".*Attach conflict", category=UserWarning)
            spec.attach(child, prefix=_PREFIX, frame=wrist.add_frame())
            text = spec.to_xml()
    except ValueError as e:
        raise ModelError(f"arm hand: MuJoCo refused hand {hand.name!r}: {e}") from e
    cloud = HandCloud(hand, cmd.A[:1])
    thumb = [i for i, f in enumerate(hand.human_fingers) if f == "thumb"]
    k = thumb[0] if thumb else 0
    tips = [int(np.flatnonzero(cloud.label == f)[0]) for f in range(len(hand.fingertip_sites))]
    others = [tips[f] for f in range(len(tips)) if f != k]
    width = float(np.linalg.norm(cloud.points[0, others].mean(axis=0) - cloud.points[0, tips[k]]))
    return ArmHand(
        name=hand.name,
        mjcf=text,
        actuators=tuple(_PREFIX + a for a in hand.actuator_names),
        ctrl_open=tuple(float(v) for v in cmd.A[0]),
        ctrl_closed=tuple(float(v) for v in cmd.A[-1]),
        tcp=tuple(float(v) for v in Q @ plan.center),  # type: ignore[arg-type]
        max_width=max(width - 0.01, 0.01),
    )
