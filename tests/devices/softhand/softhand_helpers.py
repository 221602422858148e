"""Shared helpers of the SoftHand simulation tests."""

from __future__ import annotations

import numpy as np

from handsdvi.devices.softhand.mujoco.model import SoftHandParams
from handsdvi.devices.softhand.mujoco.sim import SoftHandSim


def ramp(sim: SoftHandSim, tau_end: float, n_steps: int, tau_start: float = 0.0) -> None:
    """Ramp the output torque linearly from tau_start to tau_end over n_steps steps."""
    for i in range(n_steps):
        sim.step(tau_start + (tau_end - tau_start) * (i + 1) / n_steps)


def free_closure(
    params: SoftHandParams, n_steps: int = 4000, gravity: bool = True
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Slow torque ramp to 1.1x the closing torque; returns (tau, theta, q) per step."""
    sim = SoftHandSim(params)
    if not gravity:
        sim.model.opt.gravity[:] = 0.0
    tau_end = 1.1 * params.tau_closed * (1.0 + params.n_s_close)
    tau = tau_end * np.arange(1, n_steps + 1) / n_steps
    theta = np.empty(n_steps)
    q = np.empty((n_steps, 19))
    for i, t in enumerate(tau):
        sim.step(float(t))
        theta[i] = sim.theta
        q[i] = sim.q_hand
    return tau, theta, q
