"""Any imported servo hand (URDF / MJCF) as a :class:`~handsdvi.devices.base.Slave`.

:class:`ImportedHandSlave` drives the hand's position servos in a MuJoCo scene that holds it
(the scene's elements of the hand prefixed ``hand/``): every 1 ms period the reference ``u``
(k synergy coordinates, :class:`~handsdvi.devices.hands.synergy_drive.HandSynergies`) passes
the hand's :class:`~handsdvi.control.safety.ReferenceSupervisor`, is rate-limited per
coordinate, becomes actuator targets ``a = clip(a_0 + E u)`` written to the servos; MuJoCo
steps (as many times as make 1 ms); then
the hand's own sensing is read: joint encoders and velocities, and the servos' efforts, from
which :class:`~handsdvi.devices.hands.observer.JointInteractionObserver` estimates ``z_int``
(k). ``sigma()`` is the least-squares coordinate of the measured actuation. Nothing of the
scene's truth reaches the interface (:meth:`ImportedHandSlave.z_int_true` is the truth, for
tests).

Units: ``z_int`` is an effort per unit coordinate (N m, the conjugate of ``u``), ``power_scale``
1, so that ``P = z_int . du/dt`` (W). The force laws were tuned on the SoftHand's motor torque
(a firm grasp about 0.05 N m); :attr:`ImportedHandSlave.z_scale` is the factor that brings this
hand's effort to that scale: ``0.05 / z_firm``, ``z_firm`` the effort of every fingertip
pushing 3 N against its motion (:meth:`ImportedHandSlave._firm_scale`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from handsdvi._mujoco import require_mujoco
from handsdvi.control.safety import SAFETY_CODES, ReferenceSupervisor
from handsdvi.devices.base import FIRM_TORQUE, Slave
from handsdvi.devices.hands.observer import JointInteractionObserver, contact_effort
from handsdvi.devices.hands.planner import HAND_PREFIX
from handsdvi.devices.hands.synergy_drive import HandSynergies
from handsdvi.errors import DataError, ModelError

__all__ = ["FIRM_FORCE", "FIRM_TORQUE", "ImportedHandSlave", "make_imported_slave"]

FloatArray = NDArray[np.float64]

FIRM_FORCE = 3.0
"""A firm grasp's force at each fingertip (N): an imported hand's effort of that maps to
:data:`FIRM_TORQUE`."""


class ImportedHandSlave(Slave):
    """An imported servo hand in a MuJoCo scene, in synergy coordinates (module docstring).

    Parameters
    ----------
    hand : ImportedHand
        The hand (servo actuators; its fingers named for human fingers).
    model : mujoco.MjModel
        A scene holding the hand with prefix ``hand/`` (e.g.
        :func:`~handsdvi.devices.hands.scene.fixed_hand_scene`); its time step is set to
        1 ms / n, the largest that makes a 1 ms period of ``n`` whole steps.
    synergies : HandSynergies, optional
        Its coordinates (default: ``k`` inherited through ``auto``).
    k : int
        Number of coordinates when ``synergies`` is not given.
    R : (3, 3) array
        World from hand root (the observer's gravity).
    rate : float
        Largest change of a coordinate's reference per second (1/s).
    data : mujoco.MjData, optional
        The scene's data (default: a new one).
    """

    def __init__(
        self,
        hand: Any,
        model: Any,
        synergies: HandSynergies | None = None,
        k: int = 1,
        R: FloatArray | None = None,
        rate: float = 2.0,
        data: Any = None,
    ) -> None:
        mj = require_mujoco()
        if not hand.servo:
            raise ModelError(
                f"hand {hand.name!r}: expected position servos (an imported servo hand), got "
                "torque actuators; a one-motor hand is driven by its own rig"
            )
        self._mj, self.hand, self.model = mj, hand, model
        self.data = mj.MjData(model) if data is None else data
        self.syn = synergies or HandSynergies(hand, k=k)
        self._k = self.syn.k
        # a 1 ms period of whole MuJoCo steps: the scene's step becomes 1 ms / n (n >= 1)
        self._substeps = max(1, math.ceil(1e-3 / float(model.opt.timestep) - 1e-9))
        model.opt.timestep = 1e-3 / self._substeps
        self._dt = 1e-3

        def ids(kind: Any, names: tuple[str, ...]) -> NDArray[np.intp]:
            out = [mj.mj_name2id(model, kind, HAND_PREFIX + n) for n in names]
            if min(out) < 0:
                raise ModelError(f"scene: hand elements {names} not found with prefix hand/")
            return np.asarray(out, dtype=np.intp)

        jid = ids(mj.mjtObj.mjOBJ_JOINT, hand.joint_names)
        self._qadr = np.asarray(model.jnt_qposadr[jid], dtype=np.intp)
        self._vadr = np.asarray(model.jnt_dofadr[jid], dtype=np.intp)
        self._act = ids(mj.mjtObj.mjOBJ_ACTUATOR, hand.actuator_names)
        self._hand_bodies = np.array(
            [
                (mj.mj_id2name(model, mj.mjtObj.mjOBJ_BODY, b) or "").startswith(HAND_PREFIX)
                for b in range(model.nbody)
            ]
        )
        Rm = np.eye(3) if R is None else np.asarray(R, dtype=np.float64)
        g = Rm.T @ np.asarray(model.opt.gravity, dtype=np.float64)
        servo = (
            model.actuator_gainprm[self._act],
            model.actuator_biasprm[self._act],
            model.actuator_forcerange[self._act],
        )
        self.observer = JointInteractionObserver(hand, self.syn.E, g, self._dt, servo=servo)
        self._supervisor = ReferenceSupervisor(self._k, self._dt)
        self.max_step = float(rate) * self._dt
        n_a = hand.n_actuators
        self._ref = np.zeros(self._k)  # the commanded reference (clamped)
        self._u = np.zeros(self._k)  # the rate-limited reference in force
        self._du = np.zeros(self._k)
        self._a = np.zeros(n_a)
        self._sigma = np.zeros(self._k)
        self._ones = np.ones(self._k)
        self._q = np.zeros(hand.n_joints)
        self._qd = np.zeros(hand.n_joints)
        self._a_meas = np.zeros(n_a)
        self._q_rel = np.zeros(hand.n_joints)
        self._tau_true = np.zeros(hand.n_joints)
        self._z_true = np.zeros(self._k)
        self._Cpinv = np.linalg.pinv(np.asarray(hand.C))
        self._d = np.asarray(hand.d, dtype=np.float64)
        self._clipped = False
        self._z_scale = self._firm_scale()
        self._contact_level = 0.05 * FIRM_TORQUE / self._z_scale  # 5 % of a firm grasp
        self.reset()

    # --- construction helpers
    def _firm_scale(self) -> FloatArray:
        """``FIRM_TORQUE / z_firm`` per coordinate, ``z_firm = FIRM_FORCE sum_f |J_f C E_i|``.

        ``z_firm`` is the effort along coordinate ``i`` of every fingertip pushing
        :data:`FIRM_FORCE` against its motion (``J_f`` the fingertip Jacobians at the middle
        of the actuation range): the rendered force then follows the robot's fingertip
        forces, whatever its servos' gains and lever arms.
        """
        hand = self.hand
        q = hand.joints_from_actuators(hand.mid_actuation())
        J = np.asarray(hand.fingertip_jacobians(q)) @ np.asarray(hand.C)  # (3m, n_a)
        V = (J @ self.syn.E).reshape(hand.n_fingertips, 3, self._k)  # tip velocity per unit u
        lever = np.linalg.norm(V, axis=1).sum(axis=0)  # (k,) m
        return np.asarray(FIRM_TORQUE / np.maximum(FIRM_FORCE * lever, 1e-9), dtype=np.float64)

    # --- the Slave
    @property
    def k(self) -> int:
        """The number of coordinates."""
        return self._k

    @property
    def coordinates(self) -> tuple[str, ...]:
        """The coordinates' names."""
        return tuple(self.syn.names)

    @property
    def dt(self) -> float:
        """The control period (s)."""
        return self._dt

    @property
    def power_scale(self) -> FloatArray:
        """Ones: ``z_int`` is already the conjugate of the coordinates."""
        return self._ones

    @property
    def sigma_ref(self) -> FloatArray:
        """The reference in force (after the supervisor and the rate limit)."""
        return self._u

    @property
    def supervisor(self) -> ReferenceSupervisor:
        """The hand's supervisor."""
        return self._supervisor

    def command(self, sigma: FloatArray) -> None:
        """The reference (k,) for the next step (clamped to [0, 1]; NaN trips the supervisor)."""
        s = np.asarray(sigma, dtype=np.float64)
        if s.shape != (self._k,):
            raise DataError(
                f"command: expected {self._k} synergy coordinates {self.coordinates}, got shape "
                f"{s.shape}"
            )
        self._clipped = bool(s.min() < 0.0 or s.max() > 1.0)
        self._ref[:] = s

    def step(self) -> None:
        """Supervisor, rate limit, servos, ``substeps`` MuJoCo steps, then the sensing."""
        mj, m, d = self._mj, self.model, self.data
        ref = self._supervisor.filter(self._ref)
        np.subtract(ref, self._u, out=self._du)
        np.maximum(self._du, -self.max_step, out=self._du)
        np.minimum(self._du, self.max_step, out=self._du)
        self._u += self._du
        self.syn.actuators(self._u, self._a)
        d.ctrl[self._act] = self._a
        for _ in range(self._substeps):
            mj.mj_step(m, d)
        # the observer on the period's start (the state the servos' efforts were computed
        # at), with the acceleration over the period
        self.observer.update(self._q, self._qd, self._a, d.qvel[self._vadr])
        self._q[:] = d.qpos[self._qadr]
        self._qd[:] = d.qvel[self._vadr]
        np.subtract(self._q, self._d, out=self._q_rel)
        np.dot(self._Cpinv, self._q_rel, out=self._a_meas)
        self.syn.coordinates(self._a_meas, self._sigma)
        if not math.isfinite(float(self._q.sum() + self.observer.z.sum())):  # NaN/inf survive
            self._supervisor.trip("non-finite hand sensing")

    def sigma(self) -> FloatArray:
        """The measured coordinates (k,)."""
        return self._sigma

    def z_int(self) -> FloatArray:
        """The observer's interaction (k,) (N m per unit coordinate)."""
        return self.observer.z

    @property
    def z_scale(self) -> FloatArray:
        """``FIRM_TORQUE / z_firm`` per coordinate (see :meth:`_firm_scale`)."""
        return self._z_scale

    def contact(self) -> bool:
        """The observer's effort on some coordinate above 5 % of a firm grasp's."""
        return bool(np.any(np.abs(self.observer.z) > self._contact_level))

    def saturated(self) -> bool:
        """Whether the last command was clamped or a target clipped at the hand's limits."""
        return self._clipped

    def rearm(self) -> None:
        """Leave the safe state: the reference starts again from the measured coordinates."""
        self._supervisor.reset(self._sigma)
        self._u[:] = np.clip(self._sigma, 0.0, 1.0)
        self._ref[:] = self._u

    def reset(self) -> None:
        """Back to the open hand at rest (scene reset, servos at ``u = 0``)."""
        mj, m, d = self._mj, self.model, self.data
        mj.mj_resetData(m, d)
        self._u.fill(0.0)
        self._ref.fill(0.0)
        self.syn.actuators(self._u, self._a)
        d.qpos[self._qadr] = self.hand.joints_from_actuators(self._a)
        d.ctrl[self._act] = self._a
        mj.mj_forward(m, d)
        self._q[:] = d.qpos[self._qadr]
        self._qd[:] = d.qvel[self._vadr]
        self._supervisor.reset(self._u)
        self.observer.reset()
        self._sigma.fill(0.0)

    def state(self) -> tuple[float, ...]:
        """HAND_FIELDS: reference, mean joint angle, 0 (no current), z_int[0], sigma[0], code."""
        return (
            float(self._u[0]),
            float(np.mean(self._q)),
            0.0,
            float(self.observer.z[0]),
            float(self._sigma[0]),
            SAFETY_CODES[self._supervisor.state.value],
        )

    # --- the truth (tests and studies)
    def z_int_true(self) -> FloatArray:
        """The simulator's contact effort in synergy space (k,): what :meth:`z_int` estimates."""
        contact_effort(self.model, self.data, self._hand_bodies, self._vadr, self._tau_true)
        np.dot(self.observer.to_synergy, self._tau_true, out=self._z_true)
        return self._z_true

    def in_contact(self) -> bool:
        """Whether any hand geom touches something outside the hand (the truth)."""
        m, d = self.model, self.data
        for i in range(d.ncon):
            c = d.contact[i]
            if (
                self._hand_bodies[m.geom_bodyid[c.geom1]]
                != self._hand_bodies[m.geom_bodyid[c.geom2]]
            ):
                return True
        return False


def make_imported_slave(
    name: str,
    obj: Any = None,
    k: int = 1,
    seed: int = 0,
    transport: bool = False,
) -> ImportedHandSlave:
    """An imported hand (built-in name, shared-hand name or URDF/MJCF path) fixed in a scene.

    ``obj``: a sphere (:class:`~handsdvi.devices.objects.ObjectSpec` of kind ``sphere``; only
    its radius counts) is fixed where the grasp planner
    (:func:`~handsdvi.devices.hands.planner.plan_grasp`) puts it for the hand's closing motion
    along its first synergy: the ``balls`` scenario. ``seed`` is accepted for the registry's
    common signature (this slave's sensing is noise-free).

    Raises
    ------
    DataError
        An object other than a sphere, or ``transport`` (the SoftHand's slide only).
    ModelError
        The hand cannot be opened or has no servos, or no placement for the ball.
    """
    from handsdvi.devices.hands import open_hand
    from handsdvi.devices.hands.planner import plan_grasp
    from handsdvi.devices.hands.scene import fixed_hand_scene

    del seed
    if transport:
        raise DataError(f"hand {name!r}: the transport slide is the SoftHand's; expected False")
    hand = open_hand(name)
    syn = HandSynergies(hand, k=k)
    if obj is None:
        return ImportedHandSlave(hand, fixed_hand_scene(hand), syn)
    if obj.kind != "sphere":
        raise DataError(
            f"object: an imported hand holds a fixed ball (kind 'sphere'), got {obj.kind!r}"
        )
    radius = float(obj.size[0])
    plan = plan_grasp(hand, syn.closing_motion(), _Ball(radius, getattr(obj, "name", "ball")))[0]
    return ImportedHandSlave(hand, fixed_hand_scene(hand, plan.center, radius), syn)


class _Ball:
    """An object as the planner reads it."""

    def __init__(self, radius: float, name: str) -> None:
        self.half_width, self.name = radius, name
