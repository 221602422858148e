"""The SoftHand's 1 kHz motor loop: PI + disturbance feed-forward + observer + supervisor.

Seed 004 Fig. 1: the motor position reference ``q_ref`` is tracked by a PI current controller;
the identified hand model torque is fed forward as ``I_dist = tau_model_hat / K_tn``; the
interaction torque observer (eq. 6) runs on the same measurements; every input is checked for
finiteness and the safety supervisor decides the current that reaches the motor. The loop uses
only what the real hand measures: motor angle, estimated velocity and current (motor side).

It implements :class:`handsdvi.devices.base.InnerLoop`, so a device adapter can run it without
importing this module.
"""

from __future__ import annotations

import math

from handsdvi.control.contact import ContactDetector
from handsdvi.control.disturbance import HandModel
from handsdvi.control.observer import FilterKind, InteractionTorqueObserver
from handsdvi.control.pi import PIPositionController
from handsdvi.control.safety import SafetyState, SafetySupervisor

__all__ = ["SoftHandMotorLoop"]


class SoftHandMotorLoop:
    """PI position loop with ``I_dist`` feed-forward, interaction observer and supervisor.

    Parameters
    ----------
    model : HandModel
        Identified hand model (motor side); ``HandModel(0, 0, 0, 0)`` disables feed-forward.
    K_tn : float
        Motor torque constant (N m/A).
    J_n : float
        Motor-side inertia (kg m^2).
    i_max : float
        Current limit (A).
    dt : float
        Loop period (s).
    kp, ki, kd : float
        PI gains (A/rad, A/(rad s)) and velocity damping (A s/rad), motor side.
    filter : {"iir", "fir"}
        Observer low-pass form.
    contact_on : float
        Contact onset threshold on ``tau_int`` (N m, motor side); release at half of it.
    q_max : float
        Largest admissible motor angle (rad): a measurement beyond ``1.5 q_max`` or below
        ``-0.5 q_max`` is out of range and trips the supervisor.
    """

    def __init__(
        self,
        model: HandModel,
        K_tn: float,
        J_n: float,
        i_max: float,
        dt: float = 1e-3,
        kp: float = 0.05,
        ki: float = 0.5,
        kd: float = 3e-3,
        filter: FilterKind = "iir",
        cutoff: float = 30.0,
        window: int = 100,
        contact_on: float = 2e-3,
        q_max: float = math.inf,
        q_ref_min: float = 0.0,
    ) -> None:
        self.model, self.K_tn = model, float(K_tn)
        self.pi = PIPositionController(kp, ki, dt, i_max, kd)
        self.observer = InteractionTorqueObserver(K_tn, J_n, model, dt, filter, cutoff, window)
        self.supervisor = SafetySupervisor(dt, i_max)
        self.contact = ContactDetector(contact_on, 0.5 * contact_on)
        self.q_lo, self.q_hi = -0.5 * q_max, 1.5 * q_max
        self.q_ref_min = float(q_ref_min)
        self.kp_override: float | None = None
        self.tau_int = 0.0
        self.i_dist = 0.0

    def reset(self) -> None:
        """Reset the integrator, observer, detector and supervisor."""
        self.pi.reset()
        self.observer.reset()
        self.supervisor.reset()
        self.contact.reset()
        self.tau_int = 0.0

    def step(self, q_ref: float, q: float, q_dot: float, current: float) -> float:
        """One period: returns the current (A) that may reach the motor (always finite)."""
        sup = self.supervisor
        if sup.state is SafetyState.RUN:
            if not (math.isfinite(q) and math.isfinite(q_dot) and math.isfinite(current)):
                sup.trip("non-finite measurement")
            elif not math.isfinite(q_ref):
                sup.trip("non-finite position reference")
            elif not self.q_lo <= q <= self.q_hi:
                sup.trip(f"motor angle {q:.3g} rad out of range")
        if sup.state is not SafetyState.RUN:
            return sup.filter(0.0)
        self.tau_int = self.observer.update(current, q, q_dot)
        self.contact.update(self.tau_int)
        self.i_dist = self.model.torque(q, q_dot) / self.K_tn
        q_ref = max(q_ref, self.q_ref_min)  # never drive the motor into its open end stop
        return sup.filter(self.pi.update(q_ref, q, self.i_dist, self.kp_override, q_dot))
