"""Scenarios of the closed bilateral loop (seed 002 §IV-A; seed 001 §4.2).

``balls``
    The operator closes a power grasp fully on balls of 5, 8 and 11 cm held in the SoftHand
    (rigid, fixed; one run each: close 1.5 s, hold 1.5 s, open 1 s). Seed 002 §IV-A / Fig. 8:
    with ``brygo`` the fingertip force keeps one direction whatever the closure; with
    ``impedance`` it opposes each finger's closing motion during contact.
    :func:`force_directions` measures both: per finger, the spread of the desired force's
    direction over the contact, and the share of contact steps in which it opposes the finger's
    closing direction (the tangent of the PC1 setpoint path at the master's closure).
``deviate``
    No object. The operator half-closes and holds; from 1.5 to 2.5 s an external push of
    1.5 N lifts the index fingertip dorsally, off the PC1 path (the master can render forces in
    that direction: the HGlove's flexion plane, HEXOTRAC's flexion circle).
    :func:`path_deviation` measures the index's distance from the PC1 path: with ``impedance``
    the position term ``z_pos = k_v (sigma_s - sigma_m)`` pushes it back during the push and it
    deviates less than with ``brygo`` (which renders nothing in free air).

Both return a :class:`ScenarioRun` per run; :func:`steps_json` and :func:`run_json` build the
``handsdvi teleop --json`` object.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from handsdvi._progress import Progress, Steps
from handsdvi.devices.objects import ObjectSpec
from handsdvi.errors import DataError
from handsdvi.humans.operator import FINGERS, Grasp, GraspIntent, OperatorProfile
from handsdvi.synergy.calibration import Calibration
from handsdvi.teleop.bilateral import TeleopRecord, TeleopSession

__all__ = [
    "BALL_DIAMETERS",
    "MAX_JSON_STEPS",
    "SCENARIOS",
    "ScenarioRun",
    "force_directions",
    "path_deviation",
    "run_balls",
    "run_deviate",
    "run_json",
    "run_session",
    "steps_json",
]

FloatArray = NDArray[np.float64]

SCENARIOS = ("balls", "deviate", "benchmark")
BALL_DIAMETERS = (0.05, 0.08, 0.11)
"""Ball diameters of seed 002 §IV-A (m)."""
MAX_JSON_STEPS = 2000
"""``--json`` subsamples the steps to at most this many records."""

PUSH = (1.5, 2.5)
"""``deviate``: the push on the index fingertip (s)."""
PUSH_FORCE = 1.5
"""``deviate``: its magnitude (N), dorsal (+z of the operator frame)."""


@dataclass
class ScenarioRun:
    """One run of a scenario: its record and what it measured."""

    name: str
    obj: dict[str, Any]
    record: TeleopRecord
    metrics: dict[str, Any] = field(default_factory=dict)


def run_session(
    session: TeleopSession,
    intent: Callable[[float], FloatArray],
    duration: float,
    push: Callable[[float], FloatArray | None] | None = None,
    on_step: Callable[[int, TeleopSession], None] | None = None,
) -> TeleopRecord:
    """Run a session for ``duration`` s on an intended motion; return the record."""
    n = round(duration / session.dt)
    rec = TeleopRecord.empty(n, session.port.calibration.basis.n_components, session.slave.k)
    session.settle(intent(0.0))
    dt = session.dt
    for k in range(n):
        t = k * dt
        session.step(intent(t), rec, k, None if push is None else push(t))
        if on_step is not None:
            on_step(k, session)
    return rec


def _closing_tangent(cal: Calibration, u: float, du: float = 0.02) -> FloatArray:
    """Fingertip closing direction (9,) of the PC1 setpoint path at closure ``u``."""
    lo = min(max(u, 0.0), 1.0 - du)
    a, b = cal.setpoint(lo), cal.setpoint(lo + du)
    return np.asarray(cal.basis.S @ (b - a))


def force_directions(
    rec: TeleopRecord, cal: Calibration, t_max: float = math.inf
) -> dict[str, Any]:
    """Per finger, how the desired force is directed during contact.

    ``spread_deg``: the largest angle between a contact step's force direction and their mean;
    ``opposing_fraction``: the share of contact steps whose force opposes the finger's closing
    direction; ``opposing_closing_fraction``: the same over the contact steps in which the
    finger is closing (its velocity along the closing direction positive: issue 18's
    "closing contact samples"). Contact steps up to ``t_max`` (s) count: the closing and the
    squeeze, before the operator lets go.
    """
    F = rec.tip_force_desired
    norm = np.linalg.norm(F.reshape(-1, 3, 3), axis=-1)  # (n, 3)
    out: dict[str, Any] = {
        "spread_deg": {},
        "opposing_fraction": {},
        "opposing_closing_fraction": {},
        "contact_steps": 0,
    }
    sel = rec.contact & (norm.max(axis=1) > 0.05 * max(float(norm.max()), 1e-12))
    sel &= rec.t <= t_max
    out["contact_steps"] = int(sel.sum())
    if not sel.any():
        for f in FINGERS:
            out["spread_deg"][f] = out["opposing_fraction"][f] = None
            out["opposing_closing_fraction"][f] = None
        return out
    idx = np.flatnonzero(sel)
    tang = np.stack([_closing_tangent(cal, float(rec.u_m[i])) for i in idx]).reshape(-1, 3, 3)
    Fs = F[idx].reshape(-1, 3, 3)
    Vs = rec.tip_vel[idx].reshape(-1, 3, 3)
    for j, f in enumerate(FINGERS):
        d = Fs[:, j]
        n = np.linalg.norm(d, axis=1)
        ok = n > 1e-9
        closing = ok & (np.einsum("ij,ij->i", Vs[:, j], tang[:, j]) > 0)
        out["opposing_closing_fraction"][f] = (
            float(np.mean(np.einsum("ij,ij->i", d[closing], tang[closing, j]) < 0))
            if closing.any()
            else None
        )
        if not ok.any():
            out["spread_deg"][f] = out["opposing_fraction"][f] = None
            continue
        u = d[ok] / n[ok, None]
        mean = u.mean(axis=0)
        mean /= max(float(np.linalg.norm(mean)), 1e-12)
        out["spread_deg"][f] = float(np.degrees(np.max(np.arccos(np.clip(u @ mean, -1, 1)))))
        out["opposing_fraction"][f] = float(np.mean(np.einsum("ij,ij->i", d[ok], tang[ok, j]) < 0))
    return out


def _ball(d: float) -> ObjectSpec:
    return ObjectSpec("sphere", (d / 2,), name=f"ball-{round(100 * d)}cm")


def observer_truth(
    rec: TeleopRecord, truth: FloatArray, touching: NDArray[np.bool_]
) -> dict[str, Any]:
    """The slave's observed ``z_int`` against the simulator's truth over the touching samples.

    ``nrmse_contact``: RMS of (observed - truth) over the samples in which the simulator has
    the hand touching the object, over the truth's peak magnitude (per coordinate, the
    largest), both of the truth low-passed as the observer is (30 rad/s, first order): the
    contacts' own chatter and impacts lie above the observer's band.
    """
    out: dict[str, Any] = {"touch_steps": int(touching.sum()), "nrmse_contact": None}
    if not touching.any():
        return out
    alpha = 1.0 - math.exp(-30.0 * float(rec.t[1] - rec.t[0]))
    f = np.empty_like(truth)
    f[0] = truth[0]
    for i in range(1, truth.shape[0]):
        f[i] = f[i - 1] + alpha * (truth[i] - f[i - 1])
    err = rec.z_int[touching] - f[touching]
    peak = np.maximum(np.abs(f[touching]).max(axis=0), 1e-12)
    out["nrmse_contact"] = float(np.max(np.sqrt(np.mean(err**2, axis=0)) / peak))
    out["peak_z_true"] = np.abs(f[touching]).max(axis=0).tolist()
    return out


class _TruthRecorder:
    """The simulator's truth of a slave that offers it (``z_int_true``, ``in_contact``)."""

    def __init__(self, session: TeleopSession, n: int) -> None:
        slave = session.slave
        self.available = hasattr(slave, "z_int_true") and hasattr(slave, "in_contact")
        self.z = np.zeros((n, slave.k))
        self.touching = np.zeros(n, dtype=bool)

    def on_step(self, k: int, session: TeleopSession) -> None:
        if self.available:
            slave: Any = session.slave
            self.z[k] = slave.z_int_true()
            self.touching[k] = slave.in_contact()


def run_balls(
    cal: Calibration,
    profile: OperatorProfile,
    law: str = "impedance",
    master: str = "hglove",
    diameters: tuple[float, ...] = BALL_DIAMETERS,
    progress: Progress | None = None,
    decimation: int = 1,
    hand: str = "softhand",
) -> list[ScenarioRun]:
    """Seed 002 §IV-A: close on balls of several diameters; measure the force directions.

    A slave that offers the simulator's truth (``z_int_true`` and ``in_contact``, as an
    imported hand does) is also measured against it: ``touched`` (the hand touched the ball),
    and :func:`observer_truth`.
    """
    runs = []
    intent = GraspIntent(profile, [Grasp(1.0, 0.0, 0.0, "power")], 1.5, 1.5, 1.0, 0.3)
    bar = Steps(progress, len(diameters))
    try:
        for i, d in enumerate(diameters):
            if not (math.isfinite(d) and 0.02 <= d <= 0.14):
                raise DataError(f"ball diameter: expected 0.02-0.14 m, got {d}")
            obj = _ball(d)
            s = TeleopSession(
                cal, profile, law, master, obj, haptic_decimation=decimation, hand=hand
            )
            truth = _TruthRecorder(s, round(intent.duration / s.dt))
            rec = run_session(s, intent, intent.duration, on_step=truth.on_step)
            run = ScenarioRun(obj.name, {"name": obj.name, "diameter": d}, rec)
            t_squeeze_end = intent.phases[0] + intent.phases[1]
            run.metrics = force_directions(rec, cal, t_squeeze_end)
            if truth.available:
                run.metrics["touched"] = bool(truth.touching.any())
                run.metrics.update(observer_truth(rec, truth.z, truth.touching))
            run.metrics["peak_tau_int"] = float(np.max(rec.tau_int))
            run.metrics["peak_force"] = float(np.max(np.abs(rec.tip_force)))
            runs.append(run)
            bar.update(i + 1)
    finally:
        bar.close()
    return runs


def path_deviation(rec: TeleopRecord, cal: Calibration, finger: int = 1) -> FloatArray:
    """Distance (m) of a master fingertip from the PC1 path point at the master's closure."""
    b = cal.basis
    out = np.zeros(rec.t.size)
    for k in range(rec.t.size):
        X_path = b.reconstruct(cal.setpoint(float(rec.u_m[k])))
        out[k] = float(
            np.linalg.norm(
                rec.tip_pos[k, 3 * finger : 3 * finger + 3] - X_path[3 * finger : 3 * finger + 3]
            )
        )
    return out


def run_deviate(
    cal: Calibration,
    profile: OperatorProfile,
    law: str = "impedance",
    master: str = "hglove",
    progress: Progress | None = None,
    decimation: int = 1,
    hand: str = "softhand",
) -> list[ScenarioRun]:
    """A push lifts the index off the PC1 path; measure how far it goes and the restoring force."""
    intent = GraspIntent(profile, [Grasp(0.5, 0.0, 0.0, "half")], 1.0, 3.0, 0.0, 0.0)
    push = np.zeros(9)
    push[5] = PUSH_FORCE  # index z: dorsal

    def f_ext(t: float) -> FloatArray | None:
        return push if PUSH[0] <= t < PUSH[1] else None

    bar = Steps(progress, 1)
    try:
        s = TeleopSession(cal, profile, law, master, None, haptic_decimation=decimation, hand=hand)
        rec = run_session(s, intent, 3.5, f_ext)
        bar.update(1)
    finally:
        bar.close()
    dev = path_deviation(rec, cal)
    t = rec.t
    during = (t >= PUSH[0]) & (t < PUSH[1])
    before = (t >= PUSH[0] - 0.3) & (t < PUSH[0])
    after = t >= PUSH[1] + 0.5
    base = float(np.mean(dev[before]))
    F_idx = rec.tip_force[:, 3:6]
    restoring = float(np.mean(F_idx[during, 2]))  # z-component: negative pushes back down
    run = ScenarioRun("deviate", {"name": "none", "diameter": None}, rec)
    run.metrics = {
        "deviation_before": base,
        "deviation_peak": float(np.max(dev[during])),
        "deviation_mean_push": float(np.mean(dev[during])),
        "deviation_after": float(np.mean(dev[after])),
        "restoring_force_z": restoring,
    }
    return [run]


# ---------------------------------------------------------------------- JSON
def steps_json(run: ScenarioRun, max_steps: int = MAX_JSON_STEPS) -> list[dict[str, Any]]:
    """Per-step records of a run, subsampled to at most ``max_steps``."""
    rec = run.record
    n = rec.t.size
    stride = max(1, math.ceil(n / max_steps))
    out = []
    for k in range(0, n, stride):
        fingers = {
            f: {
                "tip_pos": rec.tip_pos[k, 3 * j : 3 * j + 3].tolist(),
                "tip_vel": rec.tip_vel[k, 3 * j : 3 * j + 3].tolist(),
                "tip_force": rec.tip_force[k, 3 * j : 3 * j + 3].tolist(),
            }
            for j, f in enumerate(FINGERS)
        }
        out.append(
            {
                "t": float(rec.t[k]),
                "sigma_m": rec.sigma_m[k].tolist(),
                "sigma1_cmd": float(rec.sigma1_cmd[k]),
                "tau_int": float(rec.tau_int[k]),
                "sigma_s": rec.sigma_s[k].tolist(),  # the slave's k coordinates
                "z_int": rec.z_int[k].tolist(),  # its interaction in synergy space (own units)
                "contact": bool(rec.contact[k]),
                "fingers": fingers,
                "object": run.obj,
            }
        )
    return out


def run_json(runs: list[ScenarioRun], summary: dict[str, Any]) -> dict[str, Any]:
    """The ``--json`` object: all runs' steps (subsampled together) and the summary."""
    per = max(1, MAX_JSON_STEPS // max(len(runs), 1))
    steps = [s for r in runs for s in steps_json(r, per)]
    return {"steps": steps, "summary": summary}
