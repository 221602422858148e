"""Interaction torque observer of the SoftHand (seed 004 eq. 5-6; seed 002 App. B eq. 11).

Motor side, SI units. The motor obeys ``J_n q_ddot = K_tn I - tau_model - tau_int``
(seed 004 eq. 1-2). A disturbance observer estimates the total external torque without
differentiating the velocity by filtering the momentum balance with a low-pass ``F(s)``::

    tau_dist_hat = F(s) (K_tn I - J_n s q_dot)

and the interaction torque is what remains after the identified hand model (eq. 6)::

    tau_int_hat = F(s) (K_tn I - tau_model_hat) - F(s) s J_n q_dot

Two discretisations at the loop period ``dt`` (seed 002 App. B names both):

``"iir"``
    ``F(s) = lambda / (s + lambda)``. Then ``F(s) s = lambda (1 - F(s))`` and eq. 6 takes the
    printed form ``F (K_tn I + lambda J_n q_dot - tau_model) - lambda J_n q_dot``. ``F`` is
    discretised exactly for a piecewise-constant input (zero-order hold):
    ``y_k = a y_{k-1} + (1 - a) u_k`` with ``a = exp(-lambda dt)``. Delay (group delay at low
    frequency) ``1 / lambda``; white input noise of variance s^2 leaves ``s^2 (1 - a)/(1 + a)``.
``"fir"``
    ``F(z)`` = moving average of ``M`` samples (seed 002: M = 100). The derivative term is then
    exact in discrete time: ``F(z) (1 - z^-1)/dt J_n q_dot = J_n (q_dot_k - q_dot_{k-M}) / (M dt)``,
    so no ``lambda`` appears. Delay ``(M - 1) dt / 2``; white noise variance ``s^2 / M``.

Friction. The observer filters the momentum balance into a total disturbance estimate
``tau_dist_hat`` and lets the hand model explain it (:meth:`HandModel.interaction`): eq. 6's
``tau_dist_hat - tau_model_hat`` while the motor moves; near standstill, where dry friction can
take any value between its closing and opening branches, only the part outside that band. And
because the SoftHand's Coulomb friction grows with the tendon tension (seed 004 eq. 3), an
interaction costs the motor ``(1 + n_s1) tau_int`` closing and ``(1 - n_s2) tau_int`` opening;
with ``tension_friction=True`` the estimate is divided by that gain and so measures the
interaction torque at the tendon itself (the simulator's virtual-work truth). With
``tension_friction=False`` and a moving motor the estimate is eq. 6 exactly as printed.

The per-step :meth:`InteractionTorqueObserver.update` works on Python floats and a preallocated
ring buffer: no allocation, no validation (the 1 kHz hot path). Its inputs are assumed finite;
non-finite measurements are the safety supervisor's business and must not reach it.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np

from handsdvi.control.disturbance import HandModel
from handsdvi.errors import DataError

__all__ = ["InteractionTorqueObserver"]

FilterKind = Literal["iir", "fir"]


class InteractionTorqueObserver:
    """Estimate ``tau_int`` from motor current and velocity (seed 004 eq. 6).

    Parameters
    ----------
    K_tn : float
        Motor torque constant (N m/A).
    J_n : float
        Motor-side inertia (kg m^2).
    model : HandModel
        Identified hand model ``tau_model(q, q_dot)``.
    dt : float
        Loop period (s), e.g. 1e-3.
    kind : {"iir", "fir"}
        Low-pass form, see the module docstring.
    cutoff : float
        ``lambda`` (rad/s) of the IIR form.
    window : int
        ``M`` of the FIR form.
    tension_friction : bool
        Divide by the friction gain of the interaction (see the module docstring).
    """

    def __init__(
        self,
        K_tn: float,
        J_n: float,
        model: HandModel,
        dt: float = 1e-3,
        kind: FilterKind = "iir",
        cutoff: float = 30.0,
        window: int = 100,
        tension_friction: bool = True,
    ) -> None:
        for name, v in (("K_tn", K_tn), ("dt", dt), ("cutoff", cutoff)):
            if not (math.isfinite(v) and v > 0):
                raise DataError(f"{name}: expected a positive finite number, got {v!r}")
        if not (math.isfinite(J_n) and J_n >= 0):
            raise DataError(f"J_n: expected a non-negative finite inertia, got {J_n!r}")
        if kind not in ("iir", "fir"):
            raise DataError(f"kind: expected 'iir' or 'fir', got {kind!r}")
        if int(window) < 1:
            raise DataError(f"window: expected at least 1 sample, got {window}")
        self.K_tn, self.J_n, self.model, self.dt = float(K_tn), float(J_n), model, float(dt)
        self.kind: FilterKind = kind
        self.cutoff, self.window = float(cutoff), int(window)
        self.tension_friction = bool(tension_friction)
        self._a = math.exp(-self.cutoff * self.dt)
        self._buf_u = np.zeros(self.window)
        self._buf_q = np.zeros(self.window)
        self._buf_v = np.zeros(self.window)
        self.reset()

    @property
    def delay(self) -> float:
        """Low-frequency group delay of the filter (s)."""
        return 1.0 / self.cutoff if self.kind == "iir" else 0.5 * (self.window - 1) * self.dt

    @property
    def noise_gain(self) -> float:
        """Output / input variance ratio of the filter for white noise."""
        if self.kind == "iir":
            return (1.0 - self._a) / (1.0 + self._a)
        return 1.0 / self.window

    def reset(self, q_dot: float = 0.0) -> None:
        """Forget the past; the hand is assumed at rest at ``q = q_o`` with no interaction."""
        q0 = self.model.q_o
        self._y = 0.0
        self._yq, self._yv = q0, q_dot
        self._sum = self._sum_q = self._sum_v = 0.0
        self._k = 0
        self._buf_u.fill(0.0)
        self._buf_q.fill(q0)
        self._buf_v.fill(q_dot)
        self._sum_q, self._sum_v = q0 * self.window, q_dot * self.window
        self.tau_int = 0.0
        self.tau_model = 0.0
        self.tau_dist = 0.0

    def update(self, current: float, q: float, q_dot: float) -> float:
        """One observer step; returns ``tau_int_hat`` (N m, motor side).

        The angle and velocity go through the same low-pass as the momentum balance, so the
        (piecewise linear) hand model is evaluated with the same delay as the disturbance it
        explains: ``F(tau_model(q, q_dot)) = tau_model(F q, F q_dot)`` on each branch.

        Parameters
        ----------
        current : float
            Motor current ``I`` (A), the measured (or reference) current.
        q, q_dot : float
            Motor angle (rad) and velocity estimate (rad/s), motor side.
        """
        if self.kind == "iir":
            a, b = self._a, 1.0 - self._a
            lj = self.cutoff * self.J_n * q_dot
            self._y = a * self._y + b * (self.K_tn * current + lj)
            self._yq = a * self._yq + b * q
            self._yv = a * self._yv + b * q_dot
            dist, qf, vf = self._y - lj, self._yq, self._yv
        else:
            W = self.window
            i = self._k % W
            u = self.K_tn * current
            self._sum += u - self._buf_u[i]
            self._sum_q += q - self._buf_q[i]
            v_old = self._buf_v[i]
            self._sum_v += q_dot - v_old
            self._buf_u[i], self._buf_q[i], self._buf_v[i] = u, q, q_dot
            self._k += 1
            if i == W - 1:  # re-sum once per window: no drift of the running sums
                self._sum = float(self._buf_u.sum())
                self._sum_q = float(self._buf_q.sum())
                self._sum_v = float(self._buf_v.sum())
            dist = self._sum / W - self.J_n * (q_dot - v_old) / (W * self.dt)
            qf, vf = self._sum_q / W, self._sum_v / W
        self.tau_model = self.model.torque(qf, vf)
        est = self.model.interaction(dist, qf, vf, self.tension_friction, q_dot, self.tau_int)
        self.tau_dist = dist
        self.tau_int = est
        return est
