"""The simulated SoftHand as a controller sees it: MuJoCo mechanics, motor, sensors, 1 kHz loop.

:func:`make_rig` builds the simulated hand (:class:`~handsdvi.devices.softhand.mujoco.sim.
SoftHandSim`), the motor, encoder and current sensor around it (:class:`~handsdvi.devices.
softhand.simulated.SimulatedSoftHandBackend`), the :class:`~handsdvi.devices.softhand.slave.
SoftHandSlave` adapter and the :class:`~handsdvi.control.softhand_loop.SoftHandMotorLoop`:
exactly what a controller of the real hand would have, the simulator's truth kept beside it.
:func:`drive` runs a closure profile through it and records both.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from handsdvi._progress import Progress, Steps
from handsdvi.control.disturbance import HandModel
from handsdvi.control.observer import FilterKind
from handsdvi.control.safety import SAFETY_CODES, SafetySupervisor
from handsdvi.control.softhand_loop import SoftHandMotorLoop
from handsdvi.devices.objects import ObjectSpec
from handsdvi.devices.one_motor import OneMotorSlave
from handsdvi.devices.softhand.motor import MotorParams, SensorModel
from handsdvi.devices.softhand.mujoco.sim import SoftHandSim
from handsdvi.devices.softhand.simulated import SimulatedSoftHandBackend
from handsdvi.devices.softhand.slave import SoftHandSlave

__all__ = ["DT", "OBSERVER_CUTOFF", "SoftHandRig", "drive", "make_rig"]

DT = 1e-3
OBSERVER_CUTOFF = 30.0  # rad/s: IIR delay 33 ms, close to the FIR window of 100 ms (delay 50 ms)


@dataclass
class SoftHandRig(OneMotorSlave):
    """A simulated SoftHand with its adapter and motor loop.

    A one-motor :class:`~handsdvi.devices.base.Slave`
    (:class:`~handsdvi.devices.one_motor.OneMotorSlave`).
    """

    sim: SoftHandSim
    backend: SimulatedSoftHandBackend
    slave: SoftHandSlave
    loop: SoftHandMotorLoop

    @property
    def gear_ratio(self) -> float:
        """Gearbox reduction N."""
        return float(self.backend.motor.gear_ratio)

    def tau_int_true(self) -> float:
        """The simulator's contact torque on the motor axis (N m, motor side)."""
        return self.sim.contact_torque_on_motor() / self.gear_ratio

    # --- the Slave (devices.base): nothing but the adapter and its loop
    @property
    def dt(self) -> float:
        """The motor loop's period (s)."""
        return float(self.backend.dt)

    @property
    def q_closed(self) -> float:
        """Motor angle of full closure (rad)."""
        return self.slave.q_closed

    @property
    def closure_ref(self) -> float:
        """The closure reference in force."""
        return self.slave.closure_ref

    @property
    def supervisor(self) -> SafetySupervisor:
        """The motor loop's safety supervisor."""
        return self.loop.supervisor

    def command_closure(self, closure: float) -> None:
        """Closure reference for the next step (clamped to [0, 1])."""
        self.slave.command(closure)

    def step(self) -> None:
        """One motor loop period."""
        self.slave.step()

    def closure(self) -> float:
        """Measured closure ``q / q_closed``."""
        return self.slave.measurement.q / self.slave.q_closed

    def tau_int(self) -> float:
        """The observer's interaction torque (N m, motor side)."""
        return float(self.loop.tau_int)

    def contact(self) -> bool:
        """The motor loop's contact detector (seed 004 §III)."""
        return bool(self.loop.contact.in_contact)

    def saturated(self) -> bool:
        """Whether the last current command was at the motor's limit."""
        return abs(self.slave.last_current_cmd) >= self.slave.motor.i_max

    def rearm(self) -> None:
        """Reset the motor loop (its supervisor too); the reference is the measured closure."""
        self.loop.reset()
        self.slave.command(self.closure())

    def state(self) -> tuple[float, ...]:
        """:data:`~handsdvi.runtime.record.HAND_FIELDS` after the last step."""
        meas = self.slave.measurement
        return (
            self.slave.closure_ref,
            meas.q,
            meas.current,
            float(self.loop.tau_int),
            meas.q / self.slave.q_closed,
            SAFETY_CODES[self.loop.supervisor.state.value],
        )


def make_rig(
    obj: ObjectSpec | None = None,
    model: HandModel | None = None,
    filter: FilterKind = "iir",
    seed: int = 0,
    transport: bool = False,
) -> SoftHandRig:
    """Build a simulated SoftHand driven by its 1 kHz motor loop.

    Parameters
    ----------
    obj : ObjectSpec, optional
        Object in the hand.
    model : HandModel, optional
        Identified hand model for feed-forward and observer; ``None`` uses a zero model (the
        observer then estimates the whole disturbance, seed 004 eq. 5).
    filter : {"iir", "fir"}
        Observer form.
    seed : int
        Current-sensor noise seed.
    transport : bool
        Give the hand the horizontal transport slide ``hand_x`` (:class:`SoftHandSim`).
    """
    sim = SoftHandSim(obj=obj, transport=transport)
    sim.reset()
    motor = MotorParams(gear_ratio=sim.params.gear_ratio)
    backend = SimulatedSoftHandBackend(sim, motor, SensorModel(seed=seed))
    q_closed = motor.gear_ratio * sim.params.theta_closed
    loop = SoftHandMotorLoop(
        HandModel(0.0, 0.0, 0.0, 0.0) if model is None else model,
        K_tn=motor.K_t,
        J_n=sim.true_params()["J_n"],
        i_max=motor.i_max,
        dt=DT,
        filter=filter,
        cutoff=OBSERVER_CUTOFF,
        q_max=q_closed,
        q_ref_min=0.01 * q_closed,
    )
    return SoftHandRig(sim, backend, SoftHandSlave(backend, q_closed, loop), loop)


def drive(
    rig: SoftHandRig,
    closure: Callable[[float], float],
    T: float,
    on_step: Callable[[int, float], None] | None = None,
    progress: Progress | None = None,
) -> dict[str, np.ndarray]:
    """Drive ``rig`` with ``closure(t)`` for ``T`` seconds; record estimates and truth.

    Returns the per-step record (``t``, ``u``, ``q``, ``q_dot``, ``current``, ``tau_int_est``,
    ``tau_int_true``, ``contact_true``, ``contact_est``, ``q_true``), the simulator's truth
    beside what the motor loop sees.
    """
    n = round(T / DT)
    keys = (
        "t",
        "u",
        "q",
        "q_dot",
        "current",
        "tau_int_est",
        "tau_int_true",
        "contact_true",
        "contact_est",
        "q_true",
    )
    rec = {k: np.zeros(n) for k in keys}
    slave, loop, N = rig.slave, rig.loop, rig.gear_ratio
    bar = Steps(progress, n)
    try:
        for k in range(n):
            t = k * DT
            if on_step is not None:
                on_step(k, t)
            u = closure(t)
            slave.command(u)
            slave.step()
            m = slave.measurement
            rec["t"][k] = t
            rec["u"][k] = u
            rec["q"][k] = m.q
            rec["q_dot"][k] = m.q_dot
            rec["current"][k] = m.current
            rec["tau_int_est"][k] = loop.tau_int
            rec["tau_int_true"][k] = rig.tau_int_true()
            rec["contact_true"][k] = rig.sim.contact_active()
            rec["contact_est"][k] = loop.contact.in_contact
            rec["q_true"][k] = N * rig.sim.theta
            if k % 500 == 0:
                bar.update(k)
    finally:
        bar.close()
    return rec
