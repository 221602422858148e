"""PI position controller producing motor current, with disturbance feed-forward.

The inner loop of the SoftHand (seed 004 Fig. 1): at 1 kHz, the motor position reference is
tracked by a PI law whose output current is added to the feed-forward ``I_dist`` that cancels
the identified hand model torque (``I_dist = tau_model_hat / K_tn``)::

    I = K_p e + K_i sum(e) dt - K_d q_dot + I_dist,        e = q_ref - q   (motor side, rad)

The velocity term damps the motor: a current-regulated motor has no back-EMF damping, and the
SoftHand's own viscous friction is tiny (damping ratio of a few per cent with a P gain alone).
It acts on the measured velocity, not on the error, so reference steps do not kick the current.

The current is saturated at ``I_max``; the integrator is clamped while the output saturates
(conditional integration), so it does not wind up when the hand is blocked by an object.
"""

from __future__ import annotations

import math

from handsdvi.errors import DataError

__all__ = ["PIPositionController"]


class PIPositionController:
    """PI position loop with feed-forward and anti-windup (hot path: floats only).

    Parameters
    ----------
    kp : float
        Proportional gain (A/rad, motor side).
    ki : float
        Integral gain (A/(rad s)).
    kd : float
        Velocity damping gain (A s/rad), on the measured velocity.
    dt : float
        Loop period (s).
    i_max : float
        Current limit (A), symmetric.
    """

    def __init__(self, kp: float, ki: float, dt: float, i_max: float, kd: float = 0.0) -> None:
        for name, v in (("kp", kp), ("ki", ki), ("kd", kd)):
            if not (math.isfinite(v) and v >= 0):
                raise DataError(f"{name}: expected a non-negative finite gain, got {v!r}")
        for name, v in (("dt", dt), ("i_max", i_max)):
            if not (math.isfinite(v) and v > 0):
                raise DataError(f"{name}: expected a positive finite value, got {v!r}")
        self.kp, self.ki, self.dt, self.i_max = float(kp), float(ki), float(dt), float(i_max)
        self.kd = float(kd)
        self.integral = 0.0
        self.saturated = False

    def reset(self) -> None:
        """Clear the integrator."""
        self.integral = 0.0
        self.saturated = False

    def update(
        self,
        q_ref: float,
        q: float,
        i_ff: float = 0.0,
        kp: float | None = None,
        q_dot: float = 0.0,
    ) -> float:
        """One step; returns the current command (A).

        ``kp`` overrides the proportional gain for this step (variable stiffness control);
        ``q_dot`` is the measured motor velocity (rad/s) for the damping term.
        """
        e = q_ref - q
        k = self.kp if kp is None else kp
        trial = self.integral + self.ki * e * self.dt
        u = k * e + trial - self.kd * q_dot + i_ff
        if u > self.i_max:
            self.saturated = True
            if e < 0:  # integrating would bring the output back inside: allow it
                self.integral = trial
            return self.i_max
        if u < -self.i_max:
            self.saturated = True
            if e > 0:
                self.integral = trial
            return -self.i_max
        self.saturated = False
        self.integral = trial
        return u
