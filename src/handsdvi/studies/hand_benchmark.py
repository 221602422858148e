"""The seed 002 grasp benchmark on any imported hand, teleoperated through the port (issue 18).

Seed 002 §III-B scores each of eight objects, 10 attempts each: 0 not grasped, 0.5 lost in
transit, 1 grasp cycle completed (eq. 9; :mod:`handsdvi.studies.benchmark` has the objects and
the SoftHand's version). Here the slave is an imported servo hand
(:class:`~handsdvi.devices.hands.slave.ImportedHandSlave`, its first synergy inherited from the
human's through ``auto``) in the grasp suite's scene (:mod:`handsdvi.studies.grasp_suite`: the
hand on a mount carried by an ideal arm, the object presented in the air by an assistant who
lets go once the hand has closed), and the closure comes from a simulated operator wearing
HGlove, through the synergy port (:class:`~handsdvi.teleop.bilateral.MasterSide`), every 1 ms;
the operator feels the hand's interaction through the force law.

Per object the grasp suite's planner chooses where the hand meets it (once, from the slave's
closing motion, with its simulated tries); each trial then presents the object displaced from
that place by ``U(-jitter, jitter)`` along each axis (seeded per object and trial; the hand
is moved, the presenter keeping the object where it is). Phases:
settle 0.3 s, descend (10 cm/s, minimum jerk, until the first contact), the operator closes
(1 s, then holds the fist), squeeze 0.5 s, the assistant lets go, lift 10 cm (1 s), transport
20 cm along world ``x`` (1.5 s), hold 1 s. Scoring as :class:`~handsdvi.studies.benchmark.
TrialJudge`: grasped when the object rose by at least 80 % of the lift, completed when it then
stayed within 2 cm of where the hand held it at the end of the lift (relative to the mount)
through transport and hold.

The objects keep their sizes, masses and frictions; the two compliant ones (sponge, t-shirt)
are rigid here (the suite's scene has no per-object compliance), and the cylinders lie along
world ``y``, presented across the hand's opposition axis.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from handsdvi._mujoco import require_mujoco
from handsdvi._progress import Progress, Steps
from handsdvi.devices.hands.planner import HAND_PREFIX, GraspPlan
from handsdvi.devices.hands.slave import ImportedHandSlave
from handsdvi.devices.hands.synergy_drive import HandSynergies
from handsdvi.devices.objects import ObjectSpec
from handsdvi.errors import DataError
from handsdvi.humans.operator import Grasp, GraspIntent, OperatorProfile
from handsdvi.kinematics.profiles import minimum_jerk
from handsdvi.studies.benchmark import BENCHMARK_OBJECTS, HOLD_TOLERANCE, LIFT_FRACTION
from handsdvi.studies.grasp_suite import SuiteObject, SuiteParams, choose_plan
from handsdvi.synergy.calibration import Calibration
from handsdvi.teleop.bilateral import MasterSide

__all__ = ["HandBenchmarkParams", "benchmark_object", "run_hand_benchmark"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class HandBenchmarkParams:
    """Phases (s), distances (m) and the placement jitter (m) of a trial (module docstring)."""

    t_settle: float = 0.3
    t_close: float = 1.0
    t_squeeze: float = 0.5
    t_lift: float = 1.0
    t_transport: float = 1.5
    t_hold: float = 1.0
    lift: float = 0.10
    transport: float = 0.20
    descent_speed: float = 0.10
    jitter: float = 0.003


def benchmark_object(spec: ObjectSpec) -> SuiteObject:
    """A benchmark object (seed 002 §III-B) as the grasp suite presents it."""
    return SuiteObject(
        spec.name,
        spec.kind,
        tuple(float(x) for x in spec.size),
        float(spec.mass),
        float(spec.friction if spec.friction is not None else 1.0),
        precision=False,
    )


def _trial(
    hand: Any,
    syn: HandSynergies,
    plan: GraspPlan,
    model: Any,
    suite: SuiteParams,
    p: HandBenchmarkParams,
    side: MasterSide,
    intent: GraspIntent,
    offset: FloatArray,
) -> tuple[float, dict[str, Any]]:
    """One teleoperated trial: ``(score, extra)``."""
    mj = require_mujoco()
    d = mj.MjData(model)
    slave = ImportedHandSlave(hand, model, syn, R=plan.R, data=d)
    dt = slave.dt
    obj_body = int(mj.mj_name2id(model, mj.mjtObj.mjOBJ_BODY, "object"))
    obj_geom = int(mj.mj_name2id(model, mj.mjtObj.mjOBJ_GEOM, "object"))
    presenter = int(mj.mj_name2id(model, mj.mjtObj.mjOBJ_EQUALITY, "presenter"))
    mount_q = int(model.jnt_qposadr[mj.mj_name2id(model, mj.mjtObj.mjOBJ_JOINT, "mount_free")])
    hand_geoms = np.array([model.body(i).name.startswith(HAND_PREFIX) for i in range(model.nbody)])[
        model.geom_bodyid
    ]
    R = plan.R
    quat = np.zeros(4)
    mj.mju_mat2Quat(quat, np.ascontiguousarray(R).ravel())
    d.mocap_quat[0] = quat
    # the presenter holds the object where the planner expects it; the jitter moves the hand
    goal = np.array([0.0, 0.0, suite.present_height]) - R @ plan.center - offset

    def touching() -> bool:
        for c in d.contact[: d.ncon]:
            g1, g2 = int(c.geom1), int(c.geom2)
            if (g1 == obj_geom and hand_geoms[g2]) or (g2 == obj_geom and hand_geoms[g1]):
                return True
        return False

    def mount_at(x: float, z: float, teleport: bool = False) -> None:
        d.mocap_pos[0] = [goal[0] + x, goal[1], goal[2] + z]
        if teleport:
            d.qpos[mount_q : mount_q + 3] = d.mocap_pos[0]
            d.qpos[mount_q + 3 : mount_q + 7] = quat
            d.qvel[:] = 0.0

    rise = suite.clearance
    while True:
        mount_at(0.0, rise, teleport=True)
        mj.mj_forward(model, d)
        if not touching() or rise >= 0.3:
            break
        rise += 0.01
    t = [0.0]
    q_open = intent(0.0)

    def run(duration: float, wrist: Any = None, closing: bool = False) -> int:
        n = max(1, round(duration / dt))
        for i in range(n):
            if wrist is not None:
                wrist((i + 1) / n)
            q_int = intent(t[0]) if closing else q_open
            side.step(q_int, None, slave.command, state)
            slave.step()
            if closing:
                t[0] += dt
        return n

    z_scale = np.array(slave.z_scale, dtype=np.float64)
    z = np.zeros(slave.k)

    def state() -> tuple[FloatArray, FloatArray]:
        np.multiply(slave.z_int(), z_scale, out=z)
        return z, slave.sigma()

    side.settle(q_open)
    run(p.t_settle)
    n = max(1, round(max(0.2, rise / p.descent_speed) / dt))
    zz = rise
    for i in range(n):
        zz = rise * (1.0 - minimum_jerk((i + 1) / n))
        mount_at(0.0, zz)
        side.step(q_open, None, slave.command, state)
        slave.step()
        if touching():
            break
    run(p.t_close + p.t_squeeze, closing=True)
    d.eq_active[presenter] = 0  # the assistant lets go
    z0_obj = float(d.xpos[obj_body][2])
    z0_hand = float(d.qpos[mount_q + 2])
    run(p.t_lift, lambda s: mount_at(0.0, zz + p.lift * minimum_jerk(s)), closing=True)
    rose = float(d.xpos[obj_body][2]) - z0_obj
    hand_rose = float(d.qpos[mount_q + 2]) - z0_hand
    grasped = math.isfinite(rose) and rose >= LIFT_FRACTION * hand_rose
    extra: dict[str, Any] = {"rose": rose, "hand_rose": hand_rose, "deviation": None}
    if not grasped:
        return 0.0, extra
    held = R.T @ (d.xpos[obj_body] - d.qpos[mount_q : mount_q + 3])
    worst = [0.0]

    def watch() -> None:
        rel = R.T @ (d.xpos[obj_body] - d.qpos[mount_q : mount_q + 3])
        worst[0] = max(worst[0], float(np.linalg.norm(rel - held)))

    top = zz + p.lift

    def carry(s: float) -> None:
        mount_at(p.transport * minimum_jerk(s), top)
        watch()

    run(p.t_transport, carry, closing=True)
    run(p.t_hold, lambda s: watch(), closing=True)
    extra["deviation"] = worst[0]
    ok = math.isfinite(worst[0]) and worst[0] <= HOLD_TOLERANCE
    return (1.0 if ok else 0.5), extra


def run_hand_benchmark(
    cal: Calibration,
    profile: OperatorProfile,
    hand: str,
    law: str = "impedance",
    master: str = "hglove",
    trials: int = 10,
    objects: Sequence[str] | None = None,
    progress: Progress | None = None,
    params: HandBenchmarkParams | None = None,
    seed: int = 0,
    closure: float = 1.0,
) -> dict[str, Any]:
    """Run the benchmark on the imported hand ``hand`` (a name or a model path).

    ``closure``: how far the operator means to close (1: the power grasp; 0: not at all).

    Returns
    -------
    dict
        ``scores`` {object: [trials values]}, ``mean_score``, ``hand``, ``synergies``,
        ``wall_time``, ``trials`` (per trial: object, score, placement offset, what was
        measured).

    Raises
    ------
    DataError
        ``trials`` < 1 or an unknown object.
    ModelError
        The hand cannot be a slave (no servos, fingers without human correspondence).
    """
    from handsdvi.devices.hands import open_hand

    if isinstance(trials, bool) or int(trials) != trials or trials < 1:
        raise DataError(f"trials: expected an integer >= 1, got {trials!r}")
    names = list(BENCHMARK_OBJECTS) if objects is None else list(objects)
    for n in names:
        if n not in BENCHMARK_OBJECTS:
            raise DataError(f"object: expected one of {list(BENCHMARK_OBJECTS)}, got {n!r}")
    p = params or HandBenchmarkParams()
    t0 = time.perf_counter()
    h = open_hand(hand)
    syn = HandSynergies(h, k=1)
    motion = syn.closing_motion()  # the planner's and its probes'
    suite = SuiteParams(timestep=1e-3, t_hold=1.0)
    intent = GraspIntent(profile, [Grasp(closure, 0.0, 0.0, "power")], p.t_close, 1e3, 0.0, 0.0)
    scores: dict[str, list[float]] = {}
    rows: list[dict[str, Any]] = []
    bar = Steps(progress, len(names) * int(trials))
    done = 0
    try:
        for i, name in enumerate(names):
            obj = benchmark_object(BENCHMARK_OBJECTS[name])
            chosen = choose_plan(h, obj, motion, suite)
            scores[name] = []
            for j in range(int(trials)):
                rng = np.random.default_rng((seed, i, j))
                offset = rng.uniform(-p.jitter, p.jitter, 3)
                if isinstance(chosen, str):  # no placement: not grasped
                    score, extra = 0.0, {"reason": chosen}
                else:
                    plan, model = chosen
                    side = MasterSide(cal, profile, law, master, dt=1e-3, k=1)
                    score, extra = _trial(h, syn, plan, model, suite, p, side, intent, offset)
                scores[name].append(score)
                rows.append({"object": name, "score": score, "offset": offset.tolist(), **extra})
                done += 1
                bar.update(done)
    finally:
        bar.close()
    mean = float(np.mean([s for v in scores.values() for s in v]))
    return {
        "hand": hand,
        "synergies": syn.k,
        "scores": scores,
        "mean_score": mean,
        "trials": rows,
        "wall_time": time.perf_counter() - t0,
    }
