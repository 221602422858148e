"""HEXOTRAC: three 6-DoF finger linkages on a dorsal base, one motorised joint per finger.

Seed 001 §2.1 (Sarakoglou et al. 2016, the master of seed 001): three 6-DoF linkages on a
common base attached to the back of the hand, their other ends fastened to the thumb, index
and middle fingertips through thimbles; magnetic encoders on every joint (6-DoF tracking of
the fingertips); three low-gear DC motors drive the *first* joint of each linkage through
anti-backlash bevel gears; strain gauges measure the torque at those proximal joints, and a
PD controller tracks the torque reference. The strain-gauge reading holds both the interaction
torque and the linkage's gravity torque, so a model-based gravity compensator adds ``tau_g``
(the gravity torque of the linkage projected on the actuated joints) to the reference.

Seed 001's Figure 2 (the index linkage) is an image not available here: the chain below is
ours, a serial 6-joint reading of such a linkage, dimensioned so that its endpoint reaches
the fingertips of the users of seed 001 §6 (index 8.3-9.9 cm, middle 9.3-11 cm).

Operator frame
--------------
As for the HGlove (:mod:`handsdvi.devices.masters.hglove`): fixed to the device's base plate on
the back of a right hand, origin on the dorsal skin over the middle of the metacarpals, ``x``
distal, ``y`` radial (towards the thumb), ``z`` dorsal. Palm down, gravity is ``(0, 0, -9.81)``
m/s^2 (the default of :attr:`HexotracParams.gravity`; update it with
:meth:`HEXOTRAC.set_gravity` when the hand turns).

Linkage chain (each finger, in its own base frame: ``x`` along the finger, ``z`` dorsal)
-----------------------------------------------------------------------------------------
====  ==========  ======  ======================================  ====================
 #    name        axis    origin (in the previous joint's frame)  role
====  ==========  ======  ======================================  ====================
 1    ``flex0``   ``y``   base origin, on the dorsal base         actuated, strain gauge
 2    ``yaw``     ``z``   ``(a1, 0, 0)``                          passive
 3    ``flex1``   ``y``   ``(0, 0, 0)``                           passive
 4    ``flex2``   ``y``   ``(a2, 0, 0)``                          passive
 5    ``roll``    ``x``   ``(a3, 0, 0)``                          passive
 6    ``pitch``   ``y``   ``(0, 0, 0)``                           passive
 tip  (thimble)           ``(t_x, 0, -t_z)``                      fingertip centre
====  ==========  ======  ======================================  ====================

Positive flexion turns ``x`` towards ``-z`` (towards the palm). Joints 2-3 and 5-6 are
intersecting pairs (a universal joint at the elbow, a wrist at the thimble); joints 4-6 give
the thimble its orientation. Default dimensions (m), the same for index and middle, shorter
for the thumb:

=======  =========================  =========  ==========  =====  =====  =====  ===============
linkage  base_position              base_yaw   base_roll   a1     a2     a3     (t_x, t_z)
=======  =========================  =========  ==========  =====  =====  =====  ===============
thumb    (-0.010, 0.035, 0.025)     40 deg     -60 deg     0.050  0.050  0.020  (0.012, 0.012)
index    (0.000, 0.020, 0.035)      0          0           0.065  0.065  0.025  (0.015, 0.012)
middle   (0.000, 0.000, 0.035)      0          0           0.065  0.065  0.025  (0.015, 0.012)
=======  =========================  =========  ==========  =====  =====  =====  ===============

The index and middle bases sit 4.5 cm proximal and 4.7 cm dorsal of the MCP joint centre of
a mid-size hand (:data:`MCP_FROM_BASE`). Joint ranges: ``flex0`` -50..100 deg, ``yaw``
-40..40, ``flex1`` -30..140, ``flex2`` -90..90, ``roll`` -70..70, ``pitch`` -70..70 deg.

Masses (kg; centres of mass at the middle of each link, the blocks on their axes): link 1
0.015, yaw block 0.004, link 3 0.012, link 4 0.005, roll block 0.003, pitch link with thimble
0.008 (about 47 g per linkage, a gravity torque of a few 10 mN m at ``flex0``).

Renderable force
----------------
Only ``flex0`` is actuated, so the actuated Jacobian of a finger is one column
``j = z_1 x (p_tip - p_1)``: the finger can be pushed only along ``j`` (tangent to the circle
that the fingertip would describe about the ``flex0`` axis), and a desired force ``F`` is felt
as its projection ``(j j^T / |j|^2) F`` (see :mod:`handsdvi.devices.masters.base`).

Actuation and sensing (assumptions, not the data sheet)
-------------------------------------------------------
* Torque limit for rendering: 0.35 N m continuous at ``flex0`` (about 2-3 N at the
  fingertip); the motor's own (peak) limit in :class:`TorqueLoop` is 0.6 N m, headroom for the
  gravity compensation.
* Strain gauges: noise 1 mN m rms. Encoders: 14-bit magnetic (2 pi / 2^14 rad per count).
* The torque loop, its time constant and the gravity compensation: :class:`TorqueLoop`,
  :meth:`HEXOTRAC.step`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handsdvi._checks import check_float
from handsdvi.devices.masters.base import ExoskeletonMaster, check_vector
from handsdvi.errors import DataError, DeviceError
from handsdvi.kinematics.chain import SerialChain, rot_x, rot_z, transform

__all__ = ["HEXOTRAC", "MCP_FROM_BASE", "HexotracLinkage", "HexotracParams", "TorqueLoop"]

FloatArray = NDArray[np.float64]

MCP_FROM_BASE = (0.045, 0.0, -0.047)
"""Centre of the MCP joint of a mid-size hand in the index / middle linkage base frame (m)."""

_JOINTS = ("flex0", "yaw", "flex1", "flex2", "roll", "pitch")
_AXES = (
    (0.0, 1.0, 0.0),
    (0.0, 0.0, 1.0),
    (0.0, 1.0, 0.0),
    (0.0, 1.0, 0.0),
    (1.0, 0.0, 0.0),
    (0.0, 1.0, 0.0),
)
_ACTUATED = (True, False, False, False, False, False)


class TorqueLoop:
    """The PD torque loop of the actuated joints on the strain-gauge measurement.

    Model (per joint, vectorised over ``n`` joints), run at ``rate`` on the device electronics:

    * actuator: motor, gears and strain-gauge shaft as a first-order lag from the motor command
      ``u`` to the transmitted torque ``tau`` (the finger holds the linkage, isometric):
      ``T_a d tau/dt = sat(u) - tau`` with ``|sat(u)| <= motor_torque_limit``;
    * sensor: ``tau_m = tau + noise`` (Gaussian, ``noise_std`` rms);
    * controller: ``u = tau_ref + k_p e + k_d de/dt`` with ``e = tau_ref - tau_m``, the
      reference fed forward and the derivative taken on the measurement (no kick on a step).

    For a constant reference and an unsaturated motor this closes to a first-order response
    with zero steady-state error and time constant ``T = (T_a + k_d) / (1 + k_p)``
    (:attr:`time_constant`; 2.75 ms with the defaults).

    Parameters
    ----------
    n : int
        Number of actuated joints (HEXOTRAC: 3).
    kp : float
        Proportional gain on the torque error (dimensionless, N m per N m), >= 0.
    kd : float
        Derivative gain (s), >= 0.
    actuator_time_constant : float
        ``T_a`` (s), > 0.
    motor_torque_limit : float
        Saturation of the motor torque at the joint (N m), > 0.
    noise_std : float
        Strain-gauge noise (N m rms), >= 0.
    rate : float
        Loop rate (Hz), > 0; a :meth:`step` of ``dt`` runs ``round(dt rate)`` (at least 1) loop
        periods.
    seed : int
        Seed of the noise generator.

    Raises
    ------
    DataError
        A gain, limit or rate that is not finite or out of range, or ``n < 1``.
    """

    def __init__(
        self,
        n: int = 3,
        *,
        kp: float = 3.0,
        kd: float = 0.001,
        actuator_time_constant: float = 0.010,
        motor_torque_limit: float = 0.6,
        noise_std: float = 0.001,
        rate: float = 10_000.0,
        seed: int = 0,
    ) -> None:
        if not isinstance(n, int) or n < 1:
            raise DataError(f"n: expected a positive number of joints, got {n!r}")
        self.n = n
        self.kp = check_float("kp", kp, nonnegative=True)
        self.kd = check_float("kd", kd, nonnegative=True)
        self.T_a = check_float("actuator_time_constant", actuator_time_constant, positive=True)
        self.u_max = check_float("motor_torque_limit", motor_torque_limit, positive=True)
        self.noise_std = check_float("noise_std", noise_std, nonnegative=True)
        self.rate = check_float("rate", rate, positive=True)
        self._rng = np.random.default_rng(seed)
        self._tau = np.zeros(n)
        self._meas = np.zeros(n)
        self._prev = np.zeros(n)  # the controller's last sample (its derivative's memory)
        self._u = np.zeros(n)
        self.reset()

    @property
    def time_constant(self) -> float:
        """Closed-loop time constant ``(T_a + k_d) / (1 + k_p)`` (s), unsaturated."""
        return (self.T_a + self.kd) / (1.0 + self.kp)

    @property
    def torque(self) -> FloatArray:
        """The true transmitted torque (N m), shape (n,), a copy (simulation truth)."""
        return self._tau.copy()

    @property
    def measured(self) -> FloatArray:
        """The last strain-gauge reading (N m), shape (n,), a copy."""
        return self._meas.copy()

    @property
    def motor_command(self) -> FloatArray:
        """The last saturated motor torque ``sat(u)`` (N m), shape (n,), a copy."""
        return self._u.copy()

    def _sense(self) -> FloatArray:
        if self.noise_std == 0.0:
            return self._tau.copy()
        return self._tau + self.noise_std * self._rng.standard_normal(self.n)

    def reset(self, torque: ArrayLike = 0.0) -> None:
        """Restart from a transmitted torque (N m), scalar or shape (n,); zero by default."""
        t = np.broadcast_to(np.asarray(torque, dtype=float), (self.n,))
        if not np.all(np.isfinite(t)):
            raise DataError("torque: expected finite values to reset the torque loop")
        self._tau[:] = t
        self._u[:] = t
        self._meas = self._sense()
        self._prev = self._meas.copy()

    def step(self, tau_ref: FloatArray, dt: float) -> FloatArray:
        """Track ``tau_ref`` for ``dt`` seconds; return the strain-gauge reading at the end.

        Parameters
        ----------
        tau_ref : ndarray, shape (n,)
            Torque reference (N m), held over ``dt``. Not validated (hot path).
        dt : float
            Duration (s), the host's control period.

        Returns
        -------
        ndarray, shape (n,)
            Measured torque (N m), noisy.
        """
        n_sub = max(1, round(dt * self.rate))
        h = dt / n_sub
        decay = math.exp(-h / self.T_a)
        prev = self._prev
        for _ in range(n_sub):
            meas = self._sense()
            u = tau_ref + self.kp * (tau_ref - meas) - self.kd * (meas - prev) / h
            np.clip(u, -self.u_max, self.u_max, out=u)
            self._tau = u + (self._tau - u) * decay  # exact over h for a held u
            self._u = u
            prev = meas
        self._prev = prev
        self._meas = self._sense()  # the reading handed to the host, at the end of dt
        return self._meas.copy()


@dataclass(frozen=True)
class HexotracLinkage:
    """Geometry and masses of one HEXOTRAC finger linkage (module docstring for the chain).

    Parameters
    ----------
    name : str
        Finger name.
    base_position : tuple of 3 floats
        The ``flex0`` joint on the dorsal base, in the operator frame (m).
    base_yaw, base_roll : float
        Orientation of the linkage base, ``rot_z(base_yaw) @ rot_x(base_roll)`` (rad).
    a1, a2, a3 : float
        Link lengths (m), > 0.
    thimble : tuple of 2 floats
        ``(t_x, t_z)``: fingertip centre from the wrist, ``(t_x, 0, -t_z)`` (m), >= 0.
    link_masses : tuple of 6 floats
        Masses (kg), >= 0, of the bodies moved by joints 1..6; their centres of mass sit at the
        middle of the link that follows each joint (on the axis for the yaw and roll blocks).

    Raises
    ------
    DataError
        A non-finite value, a link length <= 0, or a negative offset or mass.
    """

    name: str
    base_position: tuple[float, float, float]
    base_yaw: float = 0.0
    base_roll: float = 0.0
    a1: float = 0.065
    a2: float = 0.065
    a3: float = 0.025
    thimble: tuple[float, float] = (0.015, 0.012)
    link_masses: tuple[float, ...] = (0.015, 0.004, 0.012, 0.005, 0.003, 0.008)

    def __post_init__(self) -> None:
        check_vector(f"{self.name}.base_position", self.base_position, 3, "x, y, z (m)")
        check_float(f"{self.name}.base_yaw", self.base_yaw)
        check_float(f"{self.name}.base_roll", self.base_roll)
        for attr in ("a1", "a2", "a3"):
            check_float(f"{self.name}.{attr}", getattr(self, attr), positive=True)
        t = check_vector(f"{self.name}.thimble", self.thimble, 2, "t_x, t_z (m)")
        if np.any(t < 0):
            raise DataError(f"{self.name}.thimble: expected offsets >= 0 m; got {t.tolist()}")
        ms = check_vector(f"{self.name}.link_masses", self.link_masses, 6, "one mass (kg) per link")
        if np.any(ms < 0):
            raise DataError(f"{self.name}.link_masses: expected masses >= 0 kg; got {ms.tolist()}")

    def chain(self) -> SerialChain:
        """The linkage as a 6-joint chain from the operator frame to the fingertip."""
        origins = [
            transform(rot_z(self.base_yaw) @ rot_x(self.base_roll), self.base_position),
            transform(translation=(self.a1, 0.0, 0.0)),
            np.eye(4),
            transform(translation=(self.a2, 0.0, 0.0)),
            transform(translation=(self.a3, 0.0, 0.0)),
            np.eye(4),
        ]
        tip = (self.thimble[0], 0.0, -self.thimble[1])
        return SerialChain(origins, _AXES, tip, _JOINTS)

    def centres_of_mass(self) -> FloatArray:
        """Centre of mass of each body in the frame of the joint that moves it, (6, 3) (m)."""
        tx, tz = self.thimble
        return np.array(
            [
                (self.a1 / 2, 0.0, 0.0),
                (0.0, 0.0, 0.0),
                (self.a2 / 2, 0.0, 0.0),
                (self.a3 / 2, 0.0, 0.0),
                (0.0, 0.0, 0.0),
                (tx / 2, 0.0, -tz / 2),
            ]
        )


def _default_linkages() -> tuple[HexotracLinkage, ...]:
    return (
        HexotracLinkage(
            "thumb",
            (-0.010, 0.035, 0.025),
            base_yaw=math.radians(40.0),
            base_roll=math.radians(-60.0),
            a1=0.050,
            a2=0.050,
            a3=0.020,
            thimble=(0.012, 0.012),
        ),
        HexotracLinkage("index", (0.0, 0.020, 0.035)),
        HexotracLinkage("middle", (0.0, 0.0, 0.035)),
    )


_DEG = math.pi / 180.0


@dataclass(frozen=True)
class HexotracParams:
    """HEXOTRAC linkages, ranges, limits, encoders, gravity and period.

    Parameters
    ----------
    linkages : tuple of HexotracLinkage
        In stacking order; default thumb, index, middle.
    q_lower, q_upper : tuple of 6 floats
        Joint ranges (rad) of ``flex0 .. pitch``, the same for every linkage.
    torque_limit : float
        Continuous torque at ``flex0`` for rendering (N m), > 0.
    encoder_resolution : float
        Joint angle per count (rad), > 0.
    gravity : tuple of 3 floats
        Gravity in the operator frame (m/s^2).
    gravity_compensation : bool
        Whether :meth:`HEXOTRAC.step` adds the gravity torque to the torque reference.
    dt : float
        Host control period (s), > 0.

    Raises
    ------
    DataError
        Wrong lengths, non-finite values, an empty range, or a limit, resolution or period <= 0.
    """

    linkages: tuple[HexotracLinkage, ...] = field(default_factory=_default_linkages)
    q_lower: tuple[float, ...] = (
        -50 * _DEG,
        -40 * _DEG,
        -30 * _DEG,
        -90 * _DEG,
        -70 * _DEG,
        -70 * _DEG,
    )
    q_upper: tuple[float, ...] = (
        100 * _DEG,
        40 * _DEG,
        140 * _DEG,
        90 * _DEG,
        70 * _DEG,
        70 * _DEG,
    )
    torque_limit: float = 0.35
    encoder_resolution: float = 2.0 * math.pi / 2**14
    gravity: tuple[float, float, float] = (0.0, 0.0, -9.81)
    gravity_compensation: bool = True
    dt: float = 1e-3

    def __post_init__(self) -> None:
        if len(self.linkages) < 1 or not all(isinstance(x, HexotracLinkage) for x in self.linkages):
            raise DataError(
                f"linkages: expected one or more HexotracLinkage; got {self.linkages!r}"
            )
        lo = check_vector("q_lower", self.q_lower, 6, "one angle (rad) per linkage joint")
        hi = check_vector("q_upper", self.q_upper, 6, "one angle (rad) per linkage joint")
        if np.any(lo >= hi):
            raise DataError(f"joint ranges: expected q_lower < q_upper; got {lo} and {hi}")
        check_float("torque_limit", self.torque_limit, positive=True)
        check_float("encoder_resolution", self.encoder_resolution, positive=True)
        check_vector("gravity", self.gravity, 3, "g_x, g_y, g_z (m/s^2)")
        check_float("dt", self.dt, positive=True)


class HEXOTRAC(ExoskeletonMaster):
    """HEXOTRAC behind the device line (seed 001 §2.1).

    Parameters
    ----------
    params : HexotracParams, optional
        Geometry, limits and gravity; the defaults of the module docstring.
    q_home : array_like, shape (n,), optional
        Initial encoder reading (rad); default ``(0.3, 0, 0.6, 0.3, 0, 0)`` per linkage.
    loop : TorqueLoop, optional
        The torque loop of the ``m`` actuated joints; default ``TorqueLoop(m)``.

    Raises
    ------
    DataError
        ``q_home`` has the wrong shape, is not finite or is outside the ranges.
    DeviceError
        ``loop`` does not have one joint per linkage.

    Notes
    -----
    Joints are ordered linkage by linkage, ``flex0 .. pitch`` within one (``n = 6 m``).
    :meth:`render` sets the interaction torque reference ``tau_int_des = J_a^T F``
    (saturated); :meth:`step` runs the torque loop for one period ``dt`` on the reference
    ``tau_int_des + tau_g(q)`` (``tau_g`` only with gravity compensation on), at the latest
    encoder reading.
    """

    def __init__(
        self,
        params: HexotracParams | None = None,
        q_home: ArrayLike | None = None,
        loop: TorqueLoop | None = None,
    ) -> None:
        self.params = params if params is not None else HexotracParams()
        p = self.params
        m = len(p.linkages)
        home = np.tile([0.3, 0.0, 0.6, 0.3, 0.0, 0.0], m) if q_home is None else q_home
        super().__init__(
            chains=[x.chain() for x in p.linkages],
            finger_names=[x.name for x in p.linkages],
            actuated=np.tile(_ACTUATED, m),
            torque_limits=np.tile([p.torque_limit, 0, 0, 0, 0, 0], m),
            q_lower=np.tile(p.q_lower, m),
            q_upper=np.tile(p.q_upper, m),
            encoder_resolution=p.encoder_resolution,
            q_home=home,
        )
        self.loop = loop if loop is not None else TorqueLoop(m)
        if self.loop.n != m:
            raise DeviceError(
                f"loop: expected a TorqueLoop of {m} joints (one per linkage); got {self.loop.n}"
            )
        self.dt = p.dt
        self.gravity_compensation = bool(p.gravity_compensation)
        self._g = check_vector("gravity", p.gravity, 3, "g_x, g_y, g_z (m/s^2)")
        self._masses = np.array([x.link_masses for x in p.linkages], dtype=float)  # (m, 6)
        self._coms = np.stack([x.centres_of_mass() for x in p.linkages])  # (m, 6, 3)
        self._axes = np.stack([c.axes for c in self.chains])  # (m, 6, 3)
        self._act_idx = np.flatnonzero(self.actuated)  # (m,)
        self.loop.reset(self._gravity_torques(self._q)[self._act_idx] * self.gravity_compensation)

    # ------------------------------------------------------------------ gravity
    @property
    def gravity(self) -> FloatArray:
        """Gravity in the operator frame (m/s^2), shape (3,), a copy."""
        return self._g.copy()

    def set_gravity(self, g: ArrayLike) -> None:
        """Set gravity in the operator frame (m/s^2), shape (3,), e.g. from the wrist pose.

        Raises
        ------
        DataError
            Wrong shape or a non-finite value.
        """
        self._g = check_vector("gravity", g, 3, "g_x, g_y, g_z (m/s^2)")

    def _coms_world(self, W: FloatArray) -> FloatArray:
        """Centres of mass (m, 6, 3) from the frames ``W`` (m, 7, 4, 4)."""
        R, p = W[:, :6, :3, :3], W[:, :6, :3, 3]
        return (R @ self._coms[..., None])[..., 0] + p

    def potential_energy(self, q: ArrayLike) -> float:
        """Gravitational potential energy of the linkages, ``-sum_i m_i g . c_i`` (J).

        Parameters
        ----------
        q : array_like, shape (n,)
            Joint angles (rad).

        Returns
        -------
        float
            ``U(q)`` (J), zero when every centre of mass is at the operator frame's origin.

        Raises
        ------
        DataError
            ``q`` is not one finite posture of shape (n,).
        """
        qv = self.check_posture(q)
        W = self._stack.frames(qv.reshape(self.n_fingers, 6))
        c = self._coms_world(W)  # (m, 6, 3)
        return float(-np.einsum("fi,fic,c->", self._masses, c, self._g))

    def gravity_torques(self, q: ArrayLike) -> FloatArray:
        """Joint torques that hold the linkages against gravity, ``tau_g = dU/dq``.

        ``tau_g,j = -z_j . (sum_{i >= j} m_i (c_i - p_j)) x g``, with ``z_j``, ``p_j`` the axis
        and origin of joint ``j`` and ``c_i`` the centres of mass, all in the operator frame.
        The compensator uses the actuated entries (seed 001 §2.1, ``tau_g``).

        Parameters
        ----------
        q : array_like, shape (n,)
            Joint angles (rad).

        Returns
        -------
        ndarray, shape (n,)
            Holding torques (N m), linkage by linkage.

        Raises
        ------
        DataError
            ``q`` is not one finite posture of shape (n,).
        """
        return self._gravity_torques(self.check_posture(q))

    def _gravity_torques(self, qv: FloatArray) -> FloatArray:
        """:meth:`gravity_torques` without validation (hot path)."""
        W = self._stack.frames(qv.reshape(self.n_fingers, 6))  # (m, 7, 4, 4)
        c = self._coms_world(W)  # (m, 6, 3)
        z = (W[:, :6, :3, :3] @ self._axes[..., None])[..., 0]  # (m, 6, 3)
        p = W[:, :6, :3, 3]  # (m, 6, 3)
        mc = self._masses[..., None] * c
        S = np.cumsum(mc[:, ::-1], axis=1)[:, ::-1]  # sum_{i >= j} m_i c_i
        M = np.cumsum(self._masses[:, ::-1], axis=1)[:, ::-1]  # sum_{i >= j} m_i
        r = S - M[..., None] * p
        tau: FloatArray = -np.einsum("fjc,fjc->fj", z, np.cross(r, self._g))
        return tau.reshape(self.n_joints)

    # ------------------------------------------------------------------ torque loop
    def step(self) -> None:
        """Run the torque loop for one period ``dt`` on ``tau_int_des (+ tau_g)``."""
        ref = self._tau_cmd[self._act_idx]
        if self.gravity_compensation:
            ref = ref + self._gravity_torques(self._q)[self._act_idx]
        self.loop.step(ref, self.dt)

    def strain_gauges(self) -> FloatArray:
        """The last strain-gauge readings at the actuated joints (N m), shape (m,), noisy."""
        return self.loop.measured

    def interaction_torques(self) -> FloatArray:
        """Strain-gauge readings minus the model gravity torque, shape (m,) (N m).

        The torque the linkage exerts on the operator's fingertip through ``flex0`` as the
        device estimates it: about zero at rest with no force rendered and gravity compensation
        on; about ``-tau_g`` with it off (the operator carries the linkage's weight).
        """
        return self.loop.measured - self._gravity_torques(self._q)[self._act_idx]
