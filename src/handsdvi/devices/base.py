"""The device line: the interfaces every master and slave adapter implements.

High-level code (synergy port, force laws, scenarios) talks to devices only through these
interfaces; a new hand or exoskeleton is a new adapter, and nothing above this line changes
(see docs/architecture.md).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

if TYPE_CHECKING:
    from numpy.typing import ArrayLike, NDArray

    from handsdvi.devices.masters.base import MasterMeasurement, RenderResult

__all__ = ["FIRM_TORQUE", "HandAdapter", "InnerLoop", "Master", "Slave", "Supervisor"]

FIRM_TORQUE = 0.05
"""The SoftHand's motor torque of a firm grasp (N m): the scale the force laws were tuned on,
to which every slave's :attr:`Slave.z_scale` brings its interaction."""


class InnerLoop(Protocol):
    """A device-side position loop injected into an adapter (e.g. firmware PI + feed-forward).

    Adapters never import controllers; the host configures the loop and hands it over.
    """

    def step(self, q_ref: float, q: float, q_dot: float, current: float) -> float:
        """Return the current command (A) for one loop period from motor-side measurements."""
        ...


class Supervisor(Protocol):
    """A hand's safety supervisor as a station sees it: trip it, read its state and reason.

    E.g. :class:`~handsdvi.control.safety.SafetySupervisor`.
    """

    @property
    def state(self) -> Any:
        """An enum whose ``value`` is ``"run"``, ``"hold"``, ``"open"`` or ``"opened"``."""
        ...

    @property
    def reason(self) -> str:
        """Why it tripped (empty while running)."""
        ...

    def trip(self, reason: str) -> None:
        """Leave ``run``: hold, then open slowly (the first reason is kept)."""
        ...


class Slave(ABC):
    """A robot hand seen from above the device line, in synergy coordinates (issue 18).

    A slave says how many synergy coordinates it takes (:attr:`k` >= 1) and their names;
    each is normalised to [0, 1] (0 open, 1 closed along that synergy). Every control period
    (:meth:`step`) it follows the reference set by :meth:`command` and then offers, from its
    own sensing only (never a simulator's truth): the measured coordinates :meth:`sigma`, the
    interaction in synergy space :meth:`z_int` (k values: for the SoftHand the observer's
    torque from the motor current, for a servo hand joint torque or current estimates, for the
    pneumatic hand chamber pressures), contact and saturation flags, and a supervisor that
    holds, then opens the hand. :attr:`power_scale` makes the force channel's power physical:
    ``P = sum_i z_int_i power_scale_i dsigma_i/dt`` (W).

    :class:`~handsdvi.runtime.stations.SlaveStation` and
    :class:`~handsdvi.teleop.bilateral.TeleopSession` drive a slave through this interface
    alone. Implementations: the SoftHand with its host-side motor loop
    (:class:`~handsdvi.devices.softhand.rig.SoftHandRig`, simulated or on any
    :class:`~handsdvi.devices.softhand.slave.SoftHandBackend`), a qbrobotics hand on its
    serial port with the firmware's position loop
    (:class:`~handsdvi.devices.softhand.qb.hand.QbStationHand`), any imported servo hand
    (:class:`~handsdvi.devices.hands.slave.ImportedHandSlave`) and the pneumatic hand
    (:class:`~handsdvi.devices.pneumatic.slave.PneumaticSlave`).
    """

    @property
    @abstractmethod
    def k(self) -> int:
        """The number of synergy coordinates."""

    @property
    @abstractmethod
    def coordinates(self) -> tuple[str, ...]:
        """The coordinates' names (k), e.g. ``("closure",)``."""

    @property
    @abstractmethod
    def dt(self) -> float:
        """The control period (s)."""

    @property
    @abstractmethod
    def power_scale(self) -> NDArray:
        """(k,) the conjugate motion of one unit of each coordinate (SoftHand: ``q_closed``)."""

    @property
    @abstractmethod
    def sigma_ref(self) -> NDArray:
        """(k,) the reference in force (read-only view)."""

    @property
    @abstractmethod
    def supervisor(self) -> Supervisor:
        """The hand's safety supervisor."""

    @abstractmethod
    def command(self, sigma: NDArray) -> None:
        """Set the reference (k,) for the next :meth:`step` (each clamped to [0, 1])."""

    @abstractmethod
    def step(self) -> None:
        """One control period: the hand's loop, then its measurements."""

    @abstractmethod
    def sigma(self) -> NDArray:
        """(k,) the measured coordinates (a view; non-finite when a sensor fails)."""

    @abstractmethod
    def z_int(self) -> NDArray:
        """(k,) the interaction in synergy space (a view; may be non-finite)."""

    @abstractmethod
    def saturated(self) -> bool:
        """Whether the last period's drive was at its limit."""

    @abstractmethod
    def rearm(self) -> None:
        """Leave the safe state: the loop starts again from the measured coordinates."""

    @property
    def z_scale(self) -> NDArray:
        """(k,) the factor that brings :meth:`z_int` to the SoftHand's motor-torque scale.

        The force laws' gains were tuned on the SoftHand's ``tau_int`` (N m, a firm grasp about
        0.05); a slave whose interaction has other units or sizes says how to bring it there
        (the port renders ``z_int * z_scale``). Ones by default.
        """
        return np.ones(self.k)

    def contact(self) -> bool:
        """Whether the hand's own sensing says it touches something (False if it cannot tell)."""
        return False

    @abstractmethod
    def state(self) -> tuple[float, ...]:
        """The hand's record after the last step (:data:`~handsdvi.runtime.record.HAND_FIELDS`).

        Closure reference, motor angle (rad), current (A), tau_int, closure, supervisor code
        (0 run, 1 hold, 2 open, 3 opened).
        """


class HandAdapter(ABC):
    """A hand's actuators as its own inner loop drives them (below the :class:`Slave`).

    It takes a normalised closure command per degree of actuation (0 open, 1 closed) and
    reports its actuator measurements; it advances by one control period per :meth:`step`
    (e.g. :class:`~handsdvi.devices.softhand.slave.SoftHandSlave`, the SoftHand's motor).
    """

    @property
    @abstractmethod
    def n_actuators(self) -> int:
        """Number of independent actuation inputs."""

    @abstractmethod
    def command(self, closure: float) -> bool:
        """Set the closure reference in [0, 1]; returns True when the value had to be clamped."""

    @abstractmethod
    def step(self) -> None:
        """Advance the device (and its inner loop) by one control period."""


# --- the master interface (appended; its value types live in handsdvi.devices.masters.base and
# are imported for type checking only, so that this module still imports nothing of ours)


class Master(ABC):
    """A hand exoskeleton (haptic master) seen from above the device line.

    A master has ``n`` joints spread over ``m`` fingers (thumb, index, middle, ...), all sensed
    by encoders, some of them actuated. Above the line it offers the fingertip positions
    ``X`` (3m,), stacked finger by finger in the master's *operator frame*, their Jacobian, and
    the rendering of desired fingertip forces ``F`` (3m,) into actuated joint torques
    ``tau = J_a^T F`` (``J_a`` the Jacobian with its unactuated columns zeroed), saturated to
    the device's torque limits (../shared/DESIGN.md, the bilateral step).

    The shared implementation (kinematics from one serial chain per finger, encoder input,
    rendering) is :class:`handsdvi.devices.masters.base.ExoskeletonMaster`; a device adapter
    (HGlove, HEXOTRAC) adds its geometry and what happens to the torques below the line.
    """

    @property
    @abstractmethod
    def finger_names(self) -> tuple[str, ...]:
        """The ``m`` fingers, in the stacking order of ``X`` and ``F`` (thumb first)."""

    @property
    @abstractmethod
    def n_joints(self) -> int:
        """Number of joints ``n`` (all sensed), finger by finger."""

    @property
    @abstractmethod
    def actuated(self) -> NDArray:
        """Mask of the actuated joints, shape (n,), bool, read-only."""

    @abstractmethod
    def read(self) -> MasterMeasurement:
        """The latest encoder angles (n,) (rad) and fingertip positions (3m,) (m)."""

    @abstractmethod
    def fingertips(self, q: ArrayLike) -> NDArray:
        """Fingertip positions (3m,) (m, operator frame) at joint angles ``q`` (n,) (rad)."""

    @abstractmethod
    def jacobian(self, q: ArrayLike) -> NDArray:
        """Fingertip position Jacobian (3m, n) (m/rad) at ``q`` (n,) (rad), all joints."""

    @abstractmethod
    def render(self, F: ArrayLike, q: ArrayLike) -> RenderResult:
        """Command the torques rendering fingertip forces ``F`` (3m,) (N) at posture ``q``.

        Returns the saturated actuated torques (n,) (N m, zero on unactuated joints), the
        force actually felt at the fingertips (3m,) (N) and whether saturation occurred.
        """

    @abstractmethod
    def step(self) -> None:
        """Advance the device (its torque loop, if any) by one control period."""
