"""The bilateral step: operator, master, synergy port, slave (any of each).

One :meth:`TeleopSession.step` (1 ms) is the bilateral step of ../shared/DESIGN.md with a
simulated person at one end and a simulated slave at the other (the SoftHand by default; any
:class:`~handsdvi.devices.base.Slave` of the registry, ``hand=``). :class:`MasterSide` is the
operator's end, the same in the in-process session, the master station and the delayed bench:

1. the operator's fingers move towards the intended posture under last step's rendered force
   (:class:`~handsdvi.humans.operator.SimulatedOperator`, finger impedance);
2. the worn master follows the fingertips (closed-chain IK) and its encoders are read
   (:class:`~handsdvi.humans.worn.WornExoskeleton`);
   A master that is not an exoskeleton (a data glove replaying a recording) is read as it is:
   no operator moves it, and it renders nothing;
3. position channel: fingertips -> ``sigma_m = S_x^-1 (X - mean)`` -> the slave's ``k``
   coordinates, clamped, rate-limited (:class:`~handsdvi.control.port.SynergyPort`) -> the
   slave's reference (:meth:`Slave.command`);
4. force channel, on the interaction the slave estimated in its last period (``z_int``, k
   values, brought to the laws' scale by :attr:`Slave.z_scale`): the force law's ``z`` ->
   ``F = S_x^-T z`` -> ``tau = J_a^T F`` saturated by the master (:meth:`Master.render`); what
   the actuated joints produce is the force felt at step 1 of the next period;
5. the slave runs one period on the new reference (:meth:`Slave.step`).

Steps 1-4 (the haptic side) may run at a lower rate than the SoftHand
(``haptic_decimation``); the reference and the force are held in between.

Safety (the master side; the SoftHand's own supervisor guards its motor). A master reading
that is not finite or lies outside the mechanical range (an encoder fault) trips the session's
supervisor, latched until :meth:`TeleopSession.reset_fault`: the operator gets zero force from
then on and the slave holds its last valid reference. The reason is kept in
:attr:`TeleopSession.fault`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from handsdvi.control.force_laws import make_law
from handsdvi.control.passivity import TdpaPort
from handsdvi.control.port import SynergyPort
from handsdvi.devices.base import Master, Slave
from handsdvi.devices.masters.base import ExoskeletonMaster
from handsdvi.devices.objects import ObjectSpec
from handsdvi.devices.registry import make_master, make_slave
from handsdvi.errors import DataError, DeviceError
from handsdvi.humans.operator import OperatorProfile, SimulatedOperator
from handsdvi.humans.worn import WornExoskeleton
from handsdvi.synergy.calibration import Calibration

DT = 1e-3
"""The session's period (s): the slaves' 1 kHz loop."""

__all__ = ["MasterSide", "TeleopRecord", "TeleopSession"]

FloatArray = NDArray[np.float64]


@dataclass
class TeleopRecord:
    """Per-step time series of a session (SI units, operator frame for the fingertips).

    Attributes
    ----------
    t : (n,)
    sigma_m : (n, k)
        Master synergy coordinates.
    sigma1_cmd : (n,)
        Closure command sent to the SoftHand (after clamp and rate limit).
    u_m, u_s : (n,)
        Master closure (unclamped) and the SoftHand's measured closure.
    tau_int : (n,)
        Observer's interaction torque (N m, motor side).
    contact : (n,) bool
        Contact detector of the SoftHand loop.
    tip_pos, tip_vel, tip_force, tip_force_desired : (n, 9)
        Master fingertips (m), their velocity (m/s), the force felt (rendered) and the port's
        desired force (N).
    residual : (n,)
        Largest fingertip residual of the worn master's IK (m; 0 for a master not worn).
    sigma_s, z_int : (n, k_s)
        The slave's measured coordinates and its interaction (its own units, before
        ``z_scale``); ``u_s`` and ``tau_int`` are their first columns in the laws' scale.
    """

    t: FloatArray
    sigma_m: FloatArray
    sigma1_cmd: FloatArray
    u_m: FloatArray
    u_s: FloatArray
    tau_int: FloatArray
    contact: NDArray[np.bool_]
    tip_pos: FloatArray
    tip_vel: FloatArray
    tip_force: FloatArray
    tip_force_desired: FloatArray
    residual: FloatArray
    sigma_s: FloatArray
    z_int: FloatArray

    @classmethod
    def empty(cls, n: int, k: int, k_s: int = 1) -> TeleopRecord:
        """Preallocated record for ``n`` steps, ``k`` synergies, a slave of ``k_s``."""
        z = np.zeros
        return cls(
            z(n), z((n, k)), z(n), z(n), z(n), z(n), np.zeros(n, dtype=bool),
            z((n, 9)), z((n, 9)), z((n, 9)), z((n, 9)), z(n), z((n, k_s)), z((n, k_s)),
        )  # fmt: skip


class MasterSide:
    """The operator's end of the bilateral step: operator, master and synergy port.

    Steps 1-4 of the module docstring, run once per haptic period by :meth:`step`, with the
    slave reached through two callables: ``command(u)`` sends the position channel's reference
    (k,), ``slave_state()`` returns ``(z_int, u_s)``, the slave's last interaction and
    coordinates (k each, or two floats for a one-coordinate slave), in the laws' scale.
    :class:`TeleopSession` wires them to a slave in the same process;
    :class:`~handsdvi.runtime.stations.MasterStation` to a link.

    Parameters
    ----------
    calibration, profile, law, law_params, rate_limit
        As :class:`TeleopSession`.
    master : str or Master
        A registered master (``hglove``, ``hexotrac``, ``glove:FILE``) or one built already.
        An exoskeleton is worn by a simulated operator; any other master is read as it is.
    dt : float
        The haptic period (s).
    k : int
        The slave's synergy coordinates.
    """

    def __init__(
        self,
        calibration: Calibration,
        profile: OperatorProfile,
        law: str = "impedance",
        master: str | Master = "hglove",
        law_params: dict[str, float] | None = None,
        rate_limit: float = 2.0,
        dt: float = DT,
        k: int = 1,
    ) -> None:
        if calibration.basis.n_dims != 9:
            raise DataError(
                f"calibration: expected a 9-D fingertip basis (thumb, index, middle), got "
                f"{calibration.basis.n_dims}-D; calibrate with `handsdvi calibrate`"
            )
        self.dt = dt
        self.master: Master = make_master(master, dt) if isinstance(master, str) else master
        self.operator: SimulatedOperator | None = None
        self.worn: WornExoskeleton | None = None
        if isinstance(self.master, ExoskeletonMaster):
            self.operator = SimulatedOperator(profile)
            self.worn = WornExoskeleton(self.master, self.operator)
        self.port = SynergyPort(
            calibration, make_law(law, calibration, **(law_params or {})), dt, rate_limit, k=k
        )
        self.fault: str | None = None
        self.saturated = False  # the last render scaled a finger down to its torque limits
        self.encoder_fault: float | None = None
        self.F_felt = np.zeros(9)
        self.F_des = np.zeros(9)
        self.X = np.zeros(9)
        self.X_dot = np.zeros(9)
        self._zero = np.zeros(9)
        self._dF = np.zeros(9)
        self.passivity: TdpaPort | None = None  # the force channel's TDPA port (stations)
        self.passivity_act = True  # False: book the channel's energy, change nothing

    @property
    def residual(self) -> float:
        """The worn master's largest IK residual (m; 0 for a master not worn)."""
        return 0.0 if self.worn is None else float(self.worn.residual)

    def settle(self, q: FloatArray) -> None:
        """Start with the operator at rest in posture ``q`` (20,) and the port at its closure."""
        if self.operator is not None and self.worn is not None:
            self.operator.reset(q)
            self.worn.settle()
        X = self.master.read().X
        self.port.position(X)
        self.port.reset(self.port.u_master)
        self.X[:] = X
        self.X_dot[:] = 0.0

    def _read_master(self) -> tuple[FloatArray, FloatArray] | None:
        if self.worn is not None and self.operator is not None:
            self.worn.track(self.operator.fingertips())
            q = self.worn.q
            if self.encoder_fault is not None:
                q[1] = self.encoder_fault  # a corrupted reading, as a broken encoder would give
            try:
                self.worn.master.set_encoders(q)
            except (DataError, DeviceError) as exc:
                self.fault = f"master encoders: {exc}"
                return None
            m = self.master.read()  # the encoders were checked as they were set
            return m.q, m.X
        m = self.master.read()  # a master not worn: its driver's reading, checked here
        if not (np.all(np.isfinite(m.q)) and np.all(np.isfinite(m.X))):
            self.fault = "master reading: non-finite joint angles or fingertips"
            return None
        return m.q, m.X

    def step(
        self,
        q_int: FloatArray,
        F_ext: FloatArray | None,
        command: Callable[[FloatArray], object],
        slave_state: Callable[[], tuple[FloatArray | float, FloatArray | float]],
        render: bool = True,
    ) -> None:
        """One haptic period towards the intended posture ``q_int`` (20,).

        ``render`` False: the position channel runs, the master renders zero force (a master
        that has lost its slave).
        """
        F_op = self.F_felt if self.fault is None else self._zero
        if F_ext is not None:
            F_op = F_op + F_ext
        if self.operator is not None:
            self.operator.step(self.dt, q_int, F_op)
        reading = None if self.fault is not None else self._read_master()
        if reading is None:  # supervisor: zero force to the operator, the slave holds
            self.F_felt[:] = 0.0
            self.F_des[:] = 0.0
            self.master.render(self._zero, self.master.read().q)
            self.master.step()
            return
        q, X = reading
        np.subtract(X, self.X, out=self.X_dot)
        self.X_dot /= self.dt
        self.X[:] = X
        port = self.port
        command(port.position(X))
        z_int, u_s = slave_state()
        self.F_des[:] = port.force(z_int, u_s) if render else 0.0
        if self.passivity is not None:
            self._passive(self.F_des)
        r = self.master.render(self.F_des, q)
        self.master.step()
        self.saturated = r.saturated
        self.F_felt[:] = r.F_felt

    def _passive(self, F: FloatArray) -> None:
        """The series passivity controller on the rendered forces ``F`` (9,), in place.

        The master is the channel's impedance-causality end (velocity in, force out; see
        :class:`~handsdvi.control.passivity.TdpaPort`). Its port power is the operator's power
        into the channel, ``P = -F . X_dot`` (the operator feels ``F``; by power continuity it
        equals ``-z . sigma_dot`` of the synergy port). The scalar port takes the speed
        ``s = |X_dot|`` and the force along the motion ``f = -F . X_dot / s``; a modified
        ``f'`` becomes ``F' = F - (f' - f) X_dot / s``, a damper along the motion only
        (``F' = F + alpha X_dot``, Ryu et al. 2010 §3).
        """
        port, v = self.passivity, self.X_dot
        assert port is not None
        s = math.sqrt(float(v @ v))
        if s == 0.0:
            port.impedance(0.0, 0.0, 0.0, self.passivity_act)
            return
        f = -float(F @ v) / s
        out = port.impedance(s, f, 0.0, self.passivity_act)
        if out != f:
            np.multiply(v, (out - f) / s, out=self._dF)
            F -= self._dF


class TeleopSession:
    """A simulated operator with a master, driving a slave (the simulated SoftHand by default).

    Parameters
    ----------
    calibration : Calibration
        The operator's port calibration.
    profile : OperatorProfile
        The operator.
    law : str
        Force law name (``brygo``, ``impedance``, or any registered one).
    master : str or Master
        ``hglove``, ``hexotrac``, ``glove:FILE`` (a recording replayed) or a built master.
    obj : ObjectSpec, optional
        Object at the slave.
    law_params : dict, optional
        Parameters of the law.
    rate_limit : float
        Rate limit of the position channel (1/s).
    transport : bool
        Give the SoftHand its horizontal transport slide.
    seed : int
        Sensor noise seed.
    haptic_decimation : int
        The haptic side runs every this many slave periods (1: 1 kHz, 2: 500 Hz).
    hand : str or Slave
        A registered slave (:func:`~handsdvi.devices.registry.make_slave`: ``softhand``,
        ``pneumatic``, an imported hand's name or model path) or one built already.
    """

    def __init__(
        self,
        calibration: Calibration,
        profile: OperatorProfile,
        law: str = "impedance",
        master: str | Master = "hglove",
        obj: ObjectSpec | None = None,
        law_params: dict[str, float] | None = None,
        rate_limit: float = 2.0,
        transport: bool = False,
        seed: int = 0,
        haptic_decimation: int = 1,
        hand: str | Slave = "softhand",
    ) -> None:
        if (
            isinstance(haptic_decimation, bool)
            or int(haptic_decimation) != haptic_decimation
            or (haptic_decimation < 1)
        ):
            raise DataError(
                f"haptic_decimation: expected an integer >= 1, got {haptic_decimation!r}"
            )
        self.haptic_decimation = int(haptic_decimation)
        if isinstance(hand, Slave):
            self.slave: Slave = hand
        else:
            self.slave = make_slave(hand, obj=obj, seed=seed, transport=transport)
        self.dt = self.slave.dt
        self.side = MasterSide(
            calibration,
            profile,
            law,
            master,
            law_params,
            rate_limit,
            self.dt * self.haptic_decimation,
            k=self.slave.k,
        )
        self.operator, self.master, self.worn = self.side.operator, self.side.master, self.side.worn
        self.port = self.side.port
        self.rig = self.slave  # the name of earlier releases (the SoftHand's rig)
        self.obj = obj
        self._tick = 0
        self.time = 0.0
        self._z = np.zeros(self.slave.k)
        self._z_scale = np.array(self.slave.z_scale, dtype=np.float64)

    @property
    def fault(self) -> str | None:
        """The latched master fault (None: healthy)."""
        return self.side.fault

    @property
    def encoder_fault(self) -> float | None:
        """A corrupted encoder value to inject (tests of the supervisor), or None."""
        return self.side.encoder_fault

    @encoder_fault.setter
    def encoder_fault(self, value: float | None) -> None:
        self.side.encoder_fault = value

    def settle(self, q: FloatArray) -> None:
        """Start with the operator at rest in posture ``q`` (20,) and the port at its closure."""
        self.side.settle(q)

    def reset_fault(self) -> None:
        """Clear a latched master fault (after the operator checked the device)."""
        self.side.fault = None

    def _slave_state(self) -> tuple[FloatArray, FloatArray]:
        """The slave's interaction in the laws' scale and its coordinates (k each)."""
        np.multiply(self.slave.z_int(), self._z_scale, out=self._z)
        return self._z, self.slave.sigma()

    def step(
        self,
        q_int: FloatArray,
        rec: TeleopRecord | None = None,
        k: int = 0,
        F_ext: FloatArray | None = None,
    ) -> None:
        """One 1 ms step towards the intended posture ``q_int`` (20,).

        The slave steps every time; the haptic side (operator, master, port) every
        ``haptic_decimation``-th time, holding its command and force in between. With ``rec``,
        the step's values are written at index ``k``. ``F_ext`` (9,), operator frame, is an
        external push on the operator's fingertips (N), added to the rendered force.
        """
        side, slave = self.side, self.slave
        if self._tick == 0:
            side.step(q_int, F_ext, slave.command, self._slave_state)
        self._tick = (self._tick + 1) % self.haptic_decimation
        port = self.port
        slave.step()  # the last valid command: the slave holds it while the master is faulty
        if rec is not None:
            sigma, z = slave.sigma(), slave.z_int()
            rec.t[k] = self.time
            rec.sigma_m[k] = port.sigma_m
            rec.sigma1_cmd[k] = port.u_cmd
            rec.u_m[k] = port.u_m
            rec.u_s[k] = sigma[0]
            rec.tau_int[k] = z[0] * self._z_scale[0]
            rec.sigma_s[k] = sigma
            rec.z_int[k] = z
            rec.contact[k] = slave.contact()
            rec.residual[k] = side.residual
            rec.tip_pos[k] = side.X
            rec.tip_vel[k] = side.X_dot
            rec.tip_force[k] = side.F_felt
            rec.tip_force_desired[k] = side.F_des
        self.time += self.dt

    @property
    def healthy(self) -> bool:
        """No latched fault and the slave's interaction finite."""
        return self.fault is None and bool(np.all(np.isfinite(self.slave.z_int())))
