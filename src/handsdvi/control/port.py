"""The bilateral synergy port (seed 001 §3-4; seed 002 §II): one step, both channels.

Position channel (seed 001 eq. 2): ``sigma_m = S_x^-1 (X - mean)``; its first ``k`` coordinates
(the slave's ``k``: 1 for the SoftHand), normalised by the operator's calibration to the
slave's range [0, 1] (:meth:`~handsdvi.synergy.calibration.Calibration.normalise`: the first
is the closure), clamped (and flagged when one had to be) and rate-limited, are the slave's
command.

Force channel (seed 001 eq. 7, seed 002 eq. 8): a :class:`~handsdvi.control.force_laws.ForceLaw`
gives the synergy force ``z`` from the slave's ``k`` interactions ``z_int`` and coordinates;
the port renders ``F = S_x^-T z`` in the master's fingertip space, optionally scaled finger by
finger (seed 001 §4). Saturation and ``tau = J_a^T F`` are the master device's business
(below the device line).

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
    """Position and force channels between a master's fingertips and a slave of ``k`` synergies.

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
    k : int
        The slave's synergy coordinates (1 <= k <= the basis' synergies).
    """

    def __init__(
        self,
        calibration: Calibration,
        law: ForceLaw,
        dt: float = 1e-3,
        rate_limit: float = 2.0,
        finger_scale: Sequence[float] | None = None,
        k: int = 1,
    ) -> None:
        self.calibration, self.law = calibration, law
        self.dt = check_float("dt", dt, positive=True)
        self.max_step = check_float("rate_limit", rate_limit, positive=True) * self.dt
        b = calibration.basis
        n = b.n_dims
        if n % 3:
            raise DataError(f"basis: expected 3 coordinates per fingertip, got n = {n}")
        m = n // 3
        scale = np.ones(m) if finger_scale is None else np.asarray(finger_scale, dtype=float)
        if scale.shape != (m,) or not np.all(np.isfinite(scale)) or np.any(scale < 0):
            raise DataError(f"finger_scale: expected {m} non-negative numbers, got {scale}")
        self._scale = np.repeat(scale, 3)
        self._unit_scale = bool(np.all(scale == 1.0))
        if isinstance(k, bool) or int(k) != k or not 1 <= k <= b.n_components:
            raise DataError(
                f"k: expected the slave's 1..{b.n_components} synergy coordinates (the "
                f"calibration's basis has {b.n_components}), got {k!r}"
            )
        self.k = int(k)
        self.sigma_m = np.zeros(b.n_components)
        self.z = np.zeros(b.n_components)
        self.F = np.zeros(n)
        self.u_master = np.zeros(self.k)  # the master's normalised coordinates (not clamped)
        self.u = np.zeros(self.k)  # the command (clamped, rate-limited)
        self._target = np.zeros(self.k)
        self._du = np.zeros(self.k)
        self._z1, self._u1 = np.zeros(1), np.zeros(1)
        self.clamped = False
        self.clamp_count = 0

    @property
    def u_m(self) -> float:
        """The master's closure (normalised, not clamped)."""
        return float(self.u_master[0])

    @property
    def u_cmd(self) -> float:
        """The closure command."""
        return float(self.u[0])

    def reset(self, u: float | FloatArray = 0.0) -> None:
        """Start the command at ``u`` (a closure, or the slave's ``k`` coordinates)."""
        np.clip(u, 0.0, 1.0, out=self.u)
        self.clamp_count = 0

    def position(self, X: FloatArray) -> FloatArray:
        """The command (k,) from the master's fingertips (3m,) (seed 001 eq. 2; a view)."""
        self.calibration.basis.project(X, out=self.sigma_m)
        if self.k == 1:  # the one-motor hand: scalars (a numpy call costs a microsecond)
            return self._position_closure()
        um = self.calibration.normalise(self.sigma_m, out=self.u_master)
        t = self._target
        np.clip(um, 0.0, 1.0, out=t)
        clamped = not np.array_equal(t, um)
        if clamped:
            self.clamp_count += 1
        self.clamped = clamped
        np.subtract(t, self.u, out=self._du)
        np.clip(self._du, -self.max_step, self.max_step, out=self._du)
        self.u += self._du
        return self.u

    def _position_closure(self) -> FloatArray:
        u = self.calibration.closure(float(self.sigma_m[0]))
        self.u_master[0] = u
        clamped = u < 0.0 or u > 1.0
        if clamped:
            u = 0.0 if u < 0.0 else 1.0
            self.clamp_count += 1
        self.clamped = clamped
        u0 = float(self.u[0])
        du = u - u0
        if du > self.max_step:
            du = self.max_step
        elif du < -self.max_step:
            du = -self.max_step
        self.u[0] = u0 + du
        return self.u

    def force(self, z_int: FloatArray | float, u_s: FloatArray | float) -> FloatArray:
        """Fingertip forces (3m,) for the slave's interaction (k,) and coordinates (k,).

        A one-coordinate slave may give two floats (its ``tau_int`` and closure).
        """
        if isinstance(z_int, float | int):
            self._z1[0] = z_int
            z_int = self._z1
        if isinstance(u_s, float | int):
            self._u1[0] = u_s
            u_s = self._u1
        self.law.z(self.sigma_m, self.u_master, u_s, z_int, self.z)
        self.calibration.basis.force_from_synergy(self.z, out=self.F)
        if not self._unit_scale:
            self.F *= self._scale
        return self.F

    def step(
        self, X: FloatArray, z_int: FloatArray | float, u_s: FloatArray | float
    ) -> tuple[FloatArray, FloatArray]:
        """Both channels: ``(command (k,), fingertip forces)``."""
        u = self.position(X)
        return u, self.force(z_int, u_s)
