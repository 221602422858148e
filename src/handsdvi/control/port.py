"""The bilateral synergy port (seed 001 §3-4; seed 002 §II): one step, both channels.

Position channel (seed 001 eq. 2): ``sigma_m = S_x^-1 (X - mean)``; its first coordinate,
normalised by the operator's calibration to the slave's closure ``u in [0, 1]``, clamped (and
flagged when it had to be) and rate-limited, is the SoftHand's command.

Force channel (seed 001 eq. 7, seed 002 eq. 8): a :class:`~handsdvi.control.force_laws.ForceLaw`
gives the synergy force ``z``; the port renders ``F = S_x^-T z`` in the master's fingertip
space, optionally scaled finger by finger (seed 001 §4). Saturation and ``tau = J_a^T F`` are the
master device's business (below the device line).

Everything is preallocated: :meth:`SynergyPort.step` allocates nothing and validates nothing
(its inputs come from a validated device adapter and a supervised slave).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from handsdvi._checks import check_float
from handsdvi.control.force_laws import ForceLaw
from handsdvi.errors import DataError
from handsdvi.synergy.calibration import Calibration

__all__ = ["SynergyPort"]

FloatArray = NDArray[np.float64]


class SynergyPort:
    """Position and force channels between a master's fingertips and a one-motor slave.

    Parameters
    ----------
    calibration : Calibration
        The operator's basis, closure range and setpoint database.
    law : ForceLaw
        The force law.
    dt : float
        Period (s).
    rate_limit : float
        Largest closure change per second of the command (1/s).
    finger_scale : sequence of float, optional
        Per-finger force scaling (m values, seed 001 §4); default 1 for every finger.
    """

    def __init__(
        self,
        calibration: Calibration,
        law: ForceLaw,
        dt: float = 1e-3,
        rate_limit: float = 2.0,
        finger_scale: Sequence[float] | None = None,
    ) -> None:
        self.calibration, self.law = calibration, law
        self.dt = check_float("dt", dt, positive=True)
        self.max_step = check_float("rate_limit", rate_limit, positive=True) * self.dt
        b = calibration.basis
        n, k = b.n_dims, b.n_components
        if n % 3:
            raise DataError(f"basis: expected 3 coordinates per fingertip, got n = {n}")
        m = n // 3
        scale = np.ones(m) if finger_scale is None else np.asarray(finger_scale, dtype=float)
        if scale.shape != (m,) or not np.all(np.isfinite(scale)) or np.any(scale < 0):
            raise DataError(f"finger_scale: expected {m} non-negative numbers, got {scale}")
        self._scale = np.repeat(scale, 3)
        self._unit_scale = bool(np.all(scale == 1.0))
        self.sigma_m = np.zeros(k)
        self.z = np.zeros(k)
        self.F = np.zeros(n)
        self.u_m = 0.0
        self.u_cmd = 0.0
        self.clamped = False
        self.clamp_count = 0

    def reset(self, u: float = 0.0) -> None:
        """Start the command at closure ``u``."""
        self.u_cmd = min(max(u, 0.0), 1.0)
        self.clamp_count = 0

    def position(self, X: FloatArray) -> float:
        """Closure command from the master's fingertips (3m,) (seed 001 eq. 2)."""
        b = self.calibration.basis
        b.project(X, out=self.sigma_m)
        u = self.calibration.closure(float(self.sigma_m[0]))
        self.u_m = u
        clamped = u < 0.0 or u > 1.0
        if clamped:
            u = 0.0 if u < 0.0 else 1.0
            self.clamp_count += 1
        self.clamped = clamped
        du = u - self.u_cmd
        if du > self.max_step:
            du = self.max_step
        elif du < -self.max_step:
            du = -self.max_step
        self.u_cmd += du
        return self.u_cmd

    def force(self, tau_int: float, u_s: float) -> FloatArray:
        """Fingertip forces (3m,) for the slave's interaction torque and closure."""
        self.law.z(self.sigma_m, self.u_m, u_s, tau_int, self.z)
        self.calibration.basis.force_from_synergy(self.z, out=self.F)
        if not self._unit_scale:
            self.F *= self._scale
        return self.F

    def step(self, X: FloatArray, tau_int: float, u_s: float) -> tuple[float, FloatArray]:
        """Both channels: ``(closure command, fingertip forces)``."""
        u = self.position(X)
        return u, self.force(tau_int, u_s)
