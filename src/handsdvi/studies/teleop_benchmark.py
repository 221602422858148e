"""The grasp benchmark of seed 002 §III-B, teleoperated through the bilateral synergy port.

Each trial of :mod:`handsdvi.studies.benchmark` (the object, its placement jitter, the scripted
wrist, the judge of eq. 9), with the SoftHand's closure coming not from a script but from a
:class:`~handsdvi.teleop.bilateral.TeleopSession`: the simulated operator closes a power grasp as
the script's intent says (the person sees the object and closes on it, then holds), the worn
master reads the fingertips, the port turns them into the SoftHand's reference and renders the
force law's feedback, which pushes back on the operator's fingers.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from handsdvi._progress import Progress, Steps
from handsdvi.devices.softhand.rig import SoftHandRig
from handsdvi.errors import DataError
from handsdvi.humans.operator import Grasp, GraspIntent, OperatorProfile
from handsdvi.studies.benchmark import BENCHMARK_OBJECTS, TrialJudge, benchmark_summary, trial_setup
from handsdvi.studies.teleop_scenarios import ScenarioRun
from handsdvi.synergy.calibration import Calibration
from handsdvi.teleop.bilateral import TeleopRecord, TeleopSession

__all__ = ["TeleopBenchmark", "run_teleop_benchmark", "run_teleop_trial"]


@dataclass
class TeleopBenchmark:
    """Scores of a teleoperated benchmark and one recorded trial per object."""

    law: str
    master: str
    scores: dict[str, list[float]]
    outcomes: dict[str, list[str]]
    example_runs: list[ScenarioRun] = field(default_factory=list)
    wall_time: float = 0.0
    sim_time: float = 0.0

    @property
    def mean_score(self) -> float:
        """Mean ``s_g`` over all trials."""
        return float(np.mean([s for v in self.scores.values() for s in v]))

    def summary(self) -> dict[str, Any]:
        """JSON-ready summary: scores, outcomes, per-object statistics, mean, timing."""
        return {
            "scores": self.scores,
            "outcomes": self.outcomes,
            "statistics": benchmark_summary(self.scores),
            "mean_score": self.mean_score,
            "wall_time": self.wall_time,
            "real_time_factor": self.sim_time / self.wall_time if self.wall_time else None,
        }


def run_teleop_trial(
    cal: Calibration,
    profile: OperatorProfile,
    name: str,
    trial: int,
    law: str = "impedance",
    master: str = "hglove",
    seed: int = 0,
    record: bool = False,
    haptic_decimation: int = 1,
) -> tuple[float, str, ScenarioRun | None, float]:
    """One teleoperated trial: ``(score, outcome, run or None, simulated seconds)``."""
    setup = trial_setup(name, trial, seed)
    sc = setup.script
    session = TeleopSession(
        cal,
        profile,
        law,
        master,
        setup.obj,
        transport=True,
        seed=setup.noise_seed,
        haptic_decimation=haptic_decimation,
    )
    rig = session.slave
    if not isinstance(rig, SoftHandRig):
        raise DataError(f"teleoperated benchmark: expected the SoftHand, got {type(rig).__name__}")
    sim = rig.sim
    grasp = GraspIntent(profile, [Grasp(1.0, 0.0, 0.0, "power")], 1.0, 1.0, 0.0, 0.0)
    fist = grasp.grasps[0]
    judge = TrialJudge(sc)
    n = sc.n_steps
    rec = TeleopRecord.empty(n, cal.basis.n_components, 1) if record else None
    session.settle(grasp.posture(fist, 0.0))
    dt = session.dt
    k = 0
    for k in range(n):
        t = k * dt
        x, z = sc.wrist(t)
        sim.set_hand_x(x)
        sim.set_hand_height(z)
        session.step(grasp.posture(fist, sc.intent(t)), rec, k)
        judge.update((k + 1) * dt, sim)
        if judge.decided and rec is None:
            break
    run = None
    if rec is not None:
        run = ScenarioRun(f"{name} #{trial}", {"name": name, "diameter": None}, rec)
        run.metrics = {"score": judge.score, "outcome": judge.outcome}
    return judge.score, judge.outcome, run, (k + 1) * dt


def run_teleop_benchmark(
    cal: Calibration,
    profile: OperatorProfile,
    law: str = "impedance",
    master: str = "hglove",
    n_trials: int = 10,
    seed: int = 0,
    progress: Progress | None = None,
    objects: list[str] | None = None,
    haptic_decimation: int = 1,
) -> TeleopBenchmark:
    """Seed 002 §III-B through the port: every object ``n_trials`` times (trial 0 recorded).

    ``haptic_decimation``: the haptic side runs every this many 1 ms SoftHand periods.
    """
    if isinstance(n_trials, bool) or not isinstance(n_trials, int) or n_trials < 1:
        raise DataError(f"trials: expected an integer >= 1, got {n_trials!r}")
    names = list(BENCHMARK_OBJECTS) if objects is None else list(objects)
    out = TeleopBenchmark(law, master, {}, {})
    t0 = time.perf_counter()
    bar = Steps(progress, len(names) * n_trials)
    try:
        for name in names:
            for i in range(n_trials):
                score, outcome, run, t_sim = run_teleop_trial(
                    cal, profile, name, i, law, master, seed, i == 0, haptic_decimation
                )
                out.scores.setdefault(name, []).append(score)
                out.outcomes.setdefault(name, []).append(outcome)
                out.sim_time += t_sim
                if run is not None:
                    out.example_runs.append(run)
                bar.advance()
    finally:
        bar.close()
    out.wall_time = time.perf_counter() - t0
    return out
