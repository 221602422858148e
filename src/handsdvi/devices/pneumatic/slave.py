"""The 6-actuator pneumatic hand of seed 003 as a :class:`~handsdvi.devices.base.Slave`.

Coordinates (seed 003 §2.3, §3.2)
---------------------------------
``k = 2``: the paper's designed task space keeps the first ``c = 2`` synergies of its Feix task
space (89.9 % of the variance). A posture of the designed space is eq. 12-14::

    q = q_bar + V_c w        (deg; q_bar the mean posture, eq. 5; V_c (6, 2) synergies 1-2, eq. 7;
                              w (2,) the synergy coordinates, eq. 11)

with :data:`~handsdvi.devices.pneumatic.synergies.PAPER_MEAN_DEG` and the first two columns of
:data:`~handsdvi.devices.pneumatic.synergies.TABLE1` by default (:class:`PneumaticSynergies` takes
any other mean and pair, e.g. a fit of :func:`~handsdvi.devices.pneumatic.synergies.
feix_task_space`). The measured coordinates of a posture are its least-squares projection on
the two synergies, ``w = V_c^+ (q - q_bar)`` (``V_c^+`` the pseudo-inverse: Table 1's columns
are orthonormal only to their two printed decimals).

Normalisation. The interface's coordinates ``sigma`` are in [0, 1], 0 open and 1 closed along
each synergy: ``w_j = w_open_j + sigma_j (w_top_j - w_open_j)`` where, over the hand's reachable
actuator range (the box of :func:`~handsdvi.devices.pneumatic.actuation.angle_range`: each
actuator from its rest angle ``theta_i`` at 0 kPa to its bending at 80 kPa),

* ``w_open = V_c^+ (theta - q_bar)`` is the coordinate of the open hand (every actuator at rest,
  0 kPa), and
* ``w_top_j`` is the largest coordinate ``j`` takes over that box (each actuator at the end of
  its range that the sign of its entry picks).

Synergy 1 bends every actuator the same way (Table 1: all its entries positive), so the open
hand is its lowest coordinate over the box and the full closure (every actuator at 80 kPa) its
highest: coordinate 1, ``"closure"``, is the hand's overall closure, in [0, 1] for every
reachable posture (closing any actuator increases it). Synergy 2 bends the thumb and the index
(0.38, 0.85) against the ring and the little finger (-0.17, -0.32): coordinate 2,
``"precision"``, is 0 at the open hand and 1 with the thumb-palm pad, thumb, index and middle at
80 kPa and the ring and little at rest; a posture whose ring and little are bent further than
its thumb and index measures below 0 (down to -0.46 over the box; among our Feix postures the
index finger extension, -0.24). Anchoring 0 at the open hand (rather than at the box's lowest
synergy-2 coordinate) makes ``(0, 0)``, where :class:`~handsdvi.control.safety.
ReferenceSupervisor` takes the hand when it opens, the open hand. With the paper's synergies
``w_open = (-275.6, -43.8)``, ``w_top = (109.4, 162.6)``, and the mean posture sits at
``sigma = (0.716, 0.212)``.

Command. A reference ``sigma`` (2,) passes the supervisor; its posture is eq. 14, clipped to the
actuators' ranges (the paper too replaces the angles its designed space cannot reach, §3.2), and
its pressure references eq. 23 (:func:`~handsdvi.devices.pneumatic.actuation.pressures` with
``clamp=True``), sent to the regulators (:meth:`~handsdvi.devices.pneumatic.mujoco.sim.
PneumaticHandSim.set_pressure_references`). The plane of eq. 12 does not hold the open hand: the
thumb-palm connection barely moves with either synergy (Table 1: 7.8e-5 and 0.08), so at
``(0, 0)`` the pad stays at 53 deg (48 kPa, the thumb opposed) and the middle finger at 27 deg,
the rest at their rest angles; the hand then measures about ``(0.01, 0.01)`` (the clipped
angles' share of the coordinates). Where the clip bites (towards full closure or full precision)
the measured coordinates part from the commanded ones, and the hand meets itself: at precision
0 the thumb touches the middle finger from closure 0.5 on, and the closure commanded to 1
measures 0.82 in free space (tests/devices/test_pneumatic_slave.py measures the tracking below
that: within 0.017 on a 0.45/s ramp, 0.015 settled).

Sensing (the hand's own; nothing of the simulator's contact truth)
------------------------------------------------------------------
* the chamber pressures ``p`` (the regulators' sensors, kPa) and
* the actuators' bending angles ``q`` (a bending sensor per actuator, the sum of its soft joints,
  eq. 1), each with white noise (``pressure_noise`` kPa, ``bending_noise`` deg, RMS, seeded).

Interaction. Each actuator is elastic: at pressure ``p_i`` it bends freely to
``theta_i + q_hat_i(p_i)`` (eq. 21-22); held back by the environment at ``q_i`` it pushes with::

    tau_i = K_i (theta_i + q_hat_i(p_i) - q_i - T dq_i/dt)        (N m per rad of bending)

``K_i`` the actuator's stiffness (:attr:`~handsdvi.devices.pneumatic.mujoco.model.
PneumaticHandParams.gain`: each of its joints receives ``K_i q_hat_i``, and has stiffness
``K_i / w_j``, damping ``T K_i / w_j``). Summing the joints' equilibria gives exactly the
contacts' torques on the actuator's joints weighted by the joints' shares, ``-sum_j w_j tau_c,j``
(each joint's deflection is ``w_j tau_c,j / K_i``, and the bending sensor adds them up), as long
as the links' inertia is negligible (slow motion); ``tau_i > 0`` when the environment resists
closing, like the SoftHand's ``tau_int`` when it squeezes. The damping term ``T dq/dt`` (``T``
the joints' time constant, 20 ms; the bending rate a first-order dirty derivative of the bending
sensor, ``rate_cutoff`` rad/s) keeps the fingers' own motion from reading as interaction: a free
closure at 0.67 coordinate units per second reads up to 0.005 N m on the closure (0.0016 RMS)
without it, 0.003 (0.0007 RMS) with it, against 0.019 for a firm grasp; ``timeconst=0`` leaves
it out (the static law ``K_i (q_hat_i + theta_i - q_i)``). The links' inertia is not modelled:
a step of the reference (the regulators filling at full flow, the gram-light fingers ringing on
their soft joints at about 7 Hz) reads up to 0.04 N m for about 0.1 s.

In synergy space, with the synergy Jacobian ``E = dq/dsigma = V_c diag(w_top - w_open)`` (rad
per unit coordinate, the clip ignored) and its unit columns ``e_j = E_j / |E_j|``::

    z_int_j = e_j . tau                                   (N m)

the torque along synergy ``j`` in actuator space, with :attr:`PneumaticSlave.power_scale`
``= |E_j|`` (rad; 6.7 and 3.6 with the paper's synergies), so that
``sum_j z_int_j power_scale_j dsigma_j/dt = tau . dq/dt`` (W), the actuators' power on the
environment (the :class:`~handsdvi.devices.base.Slave` convention; ``z = E^T tau`` with that
scale would count ``|E_j|`` twice). ``z_int`` is non-finite when a sensor's reading is (the
supervisor trips too).

Scale and contact. :attr:`PneumaticSlave.z_scale` brings ``z_int`` to the SoftHand's torque
scale, the one the force laws were tuned on (a firm SoftHand grasp about 0.05 N m on its motor,
:data:`FIRM_TORQUE`): ``z_scale_j = FIRM_TORQUE / z_firm_j``, ``z_firm_j`` this hand's firm grasp
along coordinate ``j`` (:func:`firm_grasp_z`: coordinate ``j`` commanded to 1, the other to 0,
onto a 40 mm ball fixed at the tripod's placement, regulated, noise-free, the steady ``z_int_j``;
0.019 and 0.052 N m with the defaults, computed once per hand). :meth:`PneumaticSlave.contact`
says the hand touches something when ``|z_int_j| z_scale_j`` exceeds :data:`CONTACT_LEVEL` of a
firm grasp on some coordinate.
"""

from __future__ import annotations

import math
from functools import cache
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handsdvi._checks import check_float
from handsdvi._mujoco import require_mujoco
from handsdvi.control.safety import SAFETY_CODES, ReferenceSupervisor
from handsdvi.devices.base import FIRM_TORQUE, Slave
from handsdvi.devices.pneumatic.actuation import MODELS, P_MAX, angle_range, pressures
from handsdvi.devices.pneumatic.kinematics import (
    ACTUATOR_OF_JOINT,
    DEFAULT_SHARES,
    JOINT_NAMES,
    N_ACTUATORS,
    N_JOINTS,
)
from handsdvi.devices.pneumatic.synergies import PAPER_MEAN_DEG, TABLE1
from handsdvi.errors import DataError

if TYPE_CHECKING:
    from handsdvi.devices.objects import ObjectSpec
    from handsdvi.devices.pneumatic.mujoco.model import PneumaticHandParams
    from handsdvi.devices.pneumatic.mujoco.sim import PneumaticHandSim

__all__ = [
    "CONTACT_LEVEL",
    "COORDINATES",
    "FIRM_TORQUE",
    "PneumaticSlave",
    "PneumaticSynergies",
    "firm_grasp_z",
    "make_pneumatic_slave",
]

FloatArray = NDArray[np.float64]

COORDINATES: tuple[str, str] = ("closure", "precision")
"""The two coordinates: the overall closure (synergy 1); the thumb and index against the ring
and little finger (synergy 2)."""
CONTACT_LEVEL = 0.25
"""The share of a firm grasp (on some coordinate) above which :meth:`PneumaticSlave.contact`
says the hand touches something: above what the hand's own motion and its regulators' ripple
read in free space (module tests)."""
FIRM_SETTLE_S = 1.5
"""How long :func:`firm_grasp_z` lets each grasp settle (s); it averages the last third."""

_DEG = math.pi / 180.0
_TOL = 1e-9


class PneumaticSynergies:
    """The designed task space's two synergies and their normalisation (module docstring).

    Parameters
    ----------
    mean : (6,) array_like
        The mean posture ``q_bar`` (deg; default the paper's, §3.2).
    V : (6, 2) array_like
        The two synergies as columns (deg per unit of ``w``; default Table 1's first two). The
        first must bend every actuator the same way (the closure).

    Raises
    ------
    DataError
        Wrong shapes, non-finite values, collinear synergies, or a first synergy that is not a
        closure (a negative entry of its least-squares row, or all zero).
    """

    def __init__(self, mean: ArrayLike = PAPER_MEAN_DEG, V: ArrayLike = TABLE1[:, :2]) -> None:
        m = np.array(mean, dtype=np.float64)
        Vc = np.array(V, dtype=np.float64)
        if m.shape != (N_ACTUATORS,) or Vc.shape != (N_ACTUATORS, 2):
            raise DataError(
                "synergies: expected a mean posture (6,) and two synergies (6, 2) in degrees, "
                f"got {m.shape} and {Vc.shape}"
            )
        if not (np.all(np.isfinite(m)) and np.all(np.isfinite(Vc))):
            raise DataError("synergies: non-finite mean posture or synergy")
        if np.linalg.matrix_rank(Vc) < 2:
            raise DataError(f"synergies: expected two independent synergies, got {Vc.tolist()}")
        R = np.linalg.pinv(Vc)  # (2, 6): least-squares coordinates
        if np.any(R[0] < 0.0) or not np.any(R[0] > 0.0):
            raise DataError(
                "synergies: the first synergy must be the closure (every actuator bending the "
                f"same way, entries >= 0), got {Vc[:, 0].tolist()}"
            )
        lo = np.array([angle_range(i)[0] for i in range(N_ACTUATORS)])
        hi = np.array([angle_range(i)[1] for i in range(N_ACTUATORS)])
        dlo, dhi = R * (lo - m), R * (hi - m)
        w_open = dlo.sum(axis=1)
        w_top = np.maximum(dlo, dhi).sum(axis=1)
        span = w_top - w_open
        if np.any(span <= _TOL):
            raise DataError(f"synergies: a coordinate does not rise from the open hand: {span}")
        E = Vc * span * _DEG
        ps = np.asarray(np.linalg.norm(E, axis=0), dtype=np.float64)
        self.mean = _ro(m)
        """``q_bar`` (6,), deg."""
        self.V = _ro(Vc)
        """``V_c`` (6, 2), deg per unit of ``w``."""
        self.R = _ro(R)
        """``V_c^+`` (2, 6): ``w = R (q - q_bar)``."""
        self.lo = _ro(lo)
        """Each actuator's rest angle (6,), deg: the bottom of its range (0 kPa)."""
        self.hi = _ro(hi)
        """Each actuator's bending at the top of its range (6,), deg (80 kPa)."""
        self.w_open = _ro(w_open)
        """The open hand's coordinates ``w`` (2,): ``R (lo - q_bar)``, ``sigma = 0``."""
        self.w_top = _ro(w_top)
        """The largest coordinates ``w`` (2,) over the reachable box, ``sigma = 1``."""
        self.span = _ro(span)
        """``w_top - w_open`` (2,): ``w`` per unit of ``sigma``."""
        self.E = _ro(E)
        """``dq/dsigma`` (6, 2), rad per unit coordinate (the clip ignored)."""
        self.power_scale = _ro(ps)
        """``|E_j|`` (2,), rad: the actuators' motion per unit of each coordinate."""
        self.E_unit = _ro(E / ps)
        """``E`` with unit columns (6, 2)."""
        # the affine maps of the per-step calls: q = a + B sigma (deg), sigma = C q + d
        self._a = m + Vc @ w_open
        self._B = Vc * span
        self._C = R / span[:, None]
        self._d = -(R @ m + w_open) / span

    def posture(self, sigma: FloatArray, out: FloatArray) -> FloatArray:
        """Eq. 14 at normalised coordinates ``sigma`` (2,): actuator angles (6,), deg, in ``out``.

        Not clipped to the actuators' ranges; no validation (per-step use).
        """
        np.dot(self._B, sigma, out=out)
        out += self._a
        return out

    def coordinates(self, q: FloatArray, out: FloatArray) -> FloatArray:
        """The normalised least-squares coordinates (2,) of actuator angles ``q`` (6,) (deg)."""
        np.dot(self._C, q, out=out)
        out += self._d
        return out

    def key(self) -> tuple[float, ...]:
        """The mean and synergies as one tuple (a cache key)."""
        return (*self.mean.tolist(), *self.V.ravel().tolist())


def _ro(a: ArrayLike) -> FloatArray:
    out = np.array(a, dtype=np.float64)
    out.setflags(write=False)
    return out


class PneumaticSlave(Slave):
    """The simulated pneumatic hand in its two synergy coordinates (module docstring).

    Parameters
    ----------
    sim : PneumaticHandSim
        The hand (regulated or ideal pressures); reset here.
    synergies : PneumaticSynergies, optional
        Its coordinates (default: the paper's).
    pressure_noise : float
        RMS white noise of the pressure sensors, kPa.
    bending_noise : float
        RMS white noise of the bending sensors, deg.
    seed : int
        Seed of the sensors' noise.
    timeconst : float, optional
        The actuators' time constant ``T`` of the damping term, s (default the model's joint
        time constant; 0 for the static law).
    rate_cutoff : float
        Cutoff of the bending rate's dirty derivative, rad/s.
    z_firm : (2,) array_like, optional
        ``z_int`` of a firm grasp along each coordinate, N m (default :func:`firm_grasp_z` of
        this hand, simulated once per hand parameters and synergies, about 0.5 s): sets
        :attr:`z_scale` and the :meth:`contact` level.
    hold_time, open_time : float
        The supervisor's hold and opening times, s.

    Raises
    ------
    DataError
        A negative noise or time constant, a non-positive cutoff, a bad ``z_firm``.

    Notes
    -----
    :meth:`step` allocates no array but when the reference in force changed (eq. 23 through
    :func:`~handsdvi.devices.pneumatic.actuation.pressures`: a (6,) array). The public arrays
    :attr:`pressure_offset` and :attr:`bending_offset` (6,) are the sensors' zero offsets (kPa,
    deg; zero): a calibration error, or, non-finite, a failed sensor.
    """

    def __init__(
        self,
        sim: PneumaticHandSim,
        synergies: PneumaticSynergies | None = None,
        *,
        pressure_noise: float = 0.2,
        bending_noise: float = 0.3,
        seed: int = 0,
        timeconst: float | None = None,
        rate_cutoff: float = 50.0,
        z_firm: ArrayLike | None = None,
        hold_time: float = 0.5,
        open_time: float = 2.0,
    ) -> None:
        mj = require_mujoco()
        self._mj = mj
        self.sim = sim
        self.syn = PneumaticSynergies() if synergies is None else synergies
        self.pressure_noise = check_float("pressure_noise", pressure_noise, nonnegative=True)
        self.bending_noise = check_float("bending_noise", bending_noise, nonnegative=True)
        T = sim.params.joint_timeconst if timeconst is None else timeconst
        self.timeconst = check_float("timeconst", T, nonnegative=True)
        self.rate_cutoff = check_float("rate_cutoff", rate_cutoff, positive=True)
        self._rng = np.random.default_rng(seed)
        m = sim.model
        self._dt = float(m.opt.timestep)
        self._alpha = 1.0 - math.exp(-self.rate_cutoff * self._dt)
        self._T_wc = self.timeconst * self.rate_cutoff
        jids = [int(mj.mj_name2id(m, mj.mjtObj.mjOBJ_JOINT, n)) for n in JOINT_NAMES]
        self._iq = np.asarray(m.jnt_qposadr[jids], dtype=np.intp)
        self._dofs = np.asarray(m.jnt_dofadr[jids], dtype=np.intp)
        A = np.zeros((N_ACTUATORS, N_JOINTS))
        A[list(ACTUATOR_OF_JOINT), np.arange(N_JOINTS)] = 1.0
        self._A = A / _DEG  # joint angles (rad) -> actuator bending (deg), eq. 1
        self._W = A * np.asarray(DEFAULT_SHARES)  # the share-weighted sums (the truth)
        self._K = np.asarray(sim.params.gain, dtype=np.float64) * _DEG  # N m per deg
        self._qa = np.array([mm.a for mm in MODELS])
        self._qb = np.array([mm.b for mm in MODELS])
        self._qb2 = self._qb * self._qb
        self._theta = np.array([mm.theta for mm in MODELS])
        self._EuT = np.ascontiguousarray(self.syn.E_unit.T)
        reg = sim.regulator
        self._p_src: FloatArray = reg.pressure if sim.regulated else reg.reference
        self.pressure_offset = np.zeros(N_ACTUATORS)
        """The pressure sensors' zero offsets (6,), kPa."""
        self.bending_offset = np.zeros(N_ACTUATORS)
        """The bending sensors' zero offsets (6,), deg."""
        self._supervisor = ReferenceSupervisor(2, self._dt, hold_time, open_time)
        # state and work buffers
        self._ref = np.zeros(2)  # the commanded reference
        self._sref = np.zeros(2)  # the reference in force (after the supervisor)
        self._sref_view = self._sref.view()
        self._sref_view.setflags(write=False)
        self._applied = np.full(2, np.nan)  # the reference the pressures were computed for
        self._q_des = np.zeros(N_ACTUATORS)
        self._q_cmd = np.zeros(N_ACTUATORS)
        self._p_ref = np.zeros(N_ACTUATORS)
        self._s = np.zeros(N_JOINTS)
        self._q = np.zeros(N_ACTUATORS)  # measured bending, deg
        self._q_f = np.zeros(N_ACTUATORS)  # its low-pass (the dirty derivative's state)
        self._p = np.zeros(N_ACTUATORS)  # measured pressure, kPa
        self._noise = np.zeros(N_ACTUATORS)
        self._t1 = np.zeros(N_ACTUATORS)
        self._t2 = np.zeros(N_ACTUATORS)
        self._tau = np.zeros(N_ACTUATORS)
        self._sigma = np.zeros(2)
        self._z = np.zeros(2)
        self._saturated = False
        # the truth (tests): the contacts' torques on the joints and their projection
        self._qfrc = np.zeros(m.nv)
        self._f6 = np.zeros(6)
        self._jacp = np.zeros((3, m.nv))
        self._jacr = np.zeros((3, m.nv))
        self._tau_true = np.zeros(N_ACTUATORS)
        self._z_true = np.zeros(2)
        palm = int(mj.mj_name2id(m, mj.mjtObj.mjOBJ_BODY, "palm"))
        self._hand_body = np.asarray(m.body_rootid) == palm  # the palm and its fingers
        zf = firm_grasp_z(sim.params, self.syn) if z_firm is None else np.asarray(z_firm, float)
        if zf.shape != (2,) or not np.all(np.isfinite(zf)) or np.any(zf == 0.0):
            raise DataError(f"z_firm: expected 2 finite non-zero torques (N m), got {zf!r}")
        self._z_scale = _ro(FIRM_TORQUE / np.abs(zf))
        self._contact_level = _ro(CONTACT_LEVEL * np.abs(zf))
        self.reset()

    # ------------------------------------------------------------------ the Slave
    @property
    def k(self) -> int:
        """Two coordinates."""
        return 2

    @property
    def coordinates(self) -> tuple[str, ...]:
        """``("closure", "precision")``."""
        return COORDINATES

    @property
    def dt(self) -> float:
        """The control period: one simulation and regulator step (1 ms)."""
        return self._dt

    @property
    def power_scale(self) -> FloatArray:
        """``|E_j|`` (2,), rad: the actuators' motion per unit of each coordinate."""
        return self.syn.power_scale

    @property
    def sigma_ref(self) -> FloatArray:
        """The reference in force (2,), after the supervisor (read-only view)."""
        return self._sref_view

    @property
    def supervisor(self) -> ReferenceSupervisor:
        """The hand's supervisor: hold, then open to ``sigma = (0, 0)``."""
        return self._supervisor

    def command(self, sigma: NDArray[np.float64]) -> None:
        """The reference (2,) for the next step.

        Clamped to [0, 1] by the supervisor; a non-finite value trips it (the hand holds, then
        opens).

        Raises
        ------
        DataError
            Not two coordinates.
        """
        s = sigma if isinstance(sigma, np.ndarray) else np.asarray(sigma, dtype=np.float64)
        if s.shape != (2,):
            raise DataError(
                f"command: expected 2 synergy coordinates {COORDINATES} in [0, 1], got shape "
                f"{s.shape}"
            )
        self._ref[:] = s

    def step(self) -> None:
        """Supervisor, posture and pressures (when the reference changed), 1 ms, sensing."""
        s = self._supervisor.filter(self._ref)
        if s[0] != self._applied[0] or s[1] != self._applied[1]:
            self._apply(s)
        self.sim.step()
        self._sense()

    def sigma(self) -> FloatArray:
        """The measured coordinates (2,): least squares of the bending sensors, normalised."""
        return self._sigma

    def z_int(self) -> FloatArray:
        """The interaction (2,), N m, from the pressures and the bending (module docstring)."""
        return self._z

    @property
    def z_scale(self) -> FloatArray:
        """``FIRM_TORQUE / z_firm`` (2,): ``z_int * z_scale`` is in the SoftHand's torque scale.

        ``z_firm`` the firm grasp's ``z_int`` (:func:`firm_grasp_z` unless given).
        """
        return self._z_scale

    def contact(self) -> bool:
        """Whether ``|z_int|`` exceeds :data:`CONTACT_LEVEL` of a firm grasp on a coordinate."""
        lv = self._contact_level
        return bool(abs(self._z[0]) > lv[0] or abs(self._z[1]) > lv[1])

    def saturated(self) -> bool:
        """Whether the posture in force had an angle clipped (at 0 or 80 kPa): at a limit."""
        return self._saturated

    def rearm(self) -> None:
        """Leave the safe state: the reference starts again from the measured coordinates."""
        self._supervisor.reset(self._sigma)
        if math.isfinite(self._sigma[0]) and math.isfinite(self._sigma[1]):
            np.clip(self._sigma, 0.0, 1.0, out=self._ref)
        else:
            self._ref.fill(self._supervisor.open_at)
        self._sref[:] = self._ref
        if np.all(np.isfinite(self._q)):
            self._q_f[:] = self._q

    def state(self) -> tuple[float, ...]:
        """The record of :data:`~handsdvi.runtime.record.HAND_FIELDS` after the last step.

        The closure reference, the mean actuator bending (rad), 0 (no current), ``z_int[0]``,
        the closure, the supervisor's code.
        """
        return (
            float(self._sref[0]),
            float(np.mean(self._q)) * _DEG,
            0.0,
            float(self._z[0]),
            float(self._sigma[0]),
            SAFETY_CODES[self._supervisor.state.value],
        )

    # ------------------------------------------------------------------ more
    def reset(self) -> None:
        """The hand at rest (0 kPa), the supervisor running from its measured coordinates."""
        self.sim.reset()
        self._applied.fill(np.nan)
        self._saturated = False
        self._sense()
        self._q_f[:] = self._q
        self._sense()  # the bending rate from a settled filter
        self.rearm()

    @property
    def pressures(self) -> FloatArray:
        """The measured chamber pressures (6,), kPa (a view; it changes each step)."""
        return self._p

    @property
    def bending(self) -> FloatArray:
        """The measured actuator bending angles (6,), deg (a view; it changes each step)."""
        return self._q

    @property
    def tau(self) -> FloatArray:
        """The actuators' interaction torques ``tau`` (6,), N m (a view)."""
        return self._tau

    def z_int_true(self) -> FloatArray:
        """The simulator's truth of :meth:`z_int` (2,), N m (tests; not part of the interface).

        Every contact on the hand (with the object or with its own palm): its force and torque
        (:func:`mujoco.mj_contactForce`) through the joints' Jacobian give the contact torques
        ``tau_c`` on the 15 soft joints; each actuator's ``-sum_j w_j tau_c,j`` (the sum its
        bending sensor sees, module docstring), projected like :meth:`z_int`.
        """
        self._contact_torques()
        np.dot(self._EuT, self._tau_true, out=self._z_true)
        return self._z_true

    def tau_true(self) -> FloatArray:
        """The truth of :attr:`tau` (6,), N m (tests)."""
        self._contact_torques()
        return self._tau_true

    # ------------------------------------------------------------------ internals
    def _apply(self, s: FloatArray) -> None:
        """The posture and pressure references of the reference in force ``s``."""
        self._applied[:] = s
        self._sref[:] = s
        syn = self.syn
        q = syn.posture(s, self._q_des)
        clipped = bool(np.any(q < syn.lo - _TOL) or np.any(q > syn.hi + _TOL))
        np.clip(q, syn.lo, syn.hi, out=self._q_cmd)
        p, clamped = pressures(self._q_cmd, clamp=True)
        np.clip(p, 0.0, P_MAX, out=self._p_ref)  # eq. 23 at the top angle: 80 kPa, rounded
        self._saturated = clipped or bool(clamped) or bool(np.any(p >= P_MAX - _TOL))
        self.sim.set_pressure_references(self._p_ref)

    def _sense(self) -> None:
        """Read the bending and pressure sensors; the coordinates and the interaction."""
        q, p, n = self._q, self._p, self._noise
        np.take(self.sim.data.qpos, self._iq, out=self._s)
        np.dot(self._A, self._s, out=q)
        q += self.bending_offset
        if self.bending_noise > 0.0:
            self._rng.standard_normal(out=n)
            n *= self.bending_noise
            q += n
        np.add(self._p_src, self.pressure_offset, out=p)
        if self.pressure_noise > 0.0:
            self._rng.standard_normal(out=n)
            n *= self.pressure_noise
            p += n
        self.syn.coordinates(q, self._sigma)
        # free bending at the measured pressure (eq. 21-22, as the model bends it):
        # theta + 2 p / (b + sqrt(max(b^2 + 4 a p, 0))), p >= 0
        t1, t2 = self._t1, self._t2
        with np.errstate(invalid="ignore", over="ignore"):  # a failed sensor: NaN, quietly
            np.maximum(p, 0.0, out=t1)  # NaN passes
            np.multiply(t1, self._qa, out=t2)
            t2 *= 4.0
            t2 += self._qb2
            np.maximum(t2, 0.0, out=t2)
            np.sqrt(t2, out=t2)
            t2 += self._qb
            np.divide(t1, t2, out=t1)
            t1 *= 2.0
            t1 += self._theta
            t1 -= q  # free minus measured bending, deg
            # the damping term: T dq/dt, dq/dt = wc (q - q_f) and q_f += alpha (q - q_f)
            qf = self._q_f
            np.subtract(q, qf, out=t2)
            t2 *= self._alpha
            qf += t2
            if self._T_wc > 0.0:
                np.subtract(q, qf, out=t2)
                t2 *= self._T_wc
                t1 -= t2
            np.multiply(t1, self._K, out=self._tau)
            np.dot(self._EuT, self._tau, out=self._z)
        if not (
            math.isfinite(self._sigma[0])
            and math.isfinite(self._sigma[1])
            and math.isfinite(self._z[0])
            and math.isfinite(self._z[1])
        ):
            self._supervisor.trip("non-finite measurement (pressure or bending sensor)")
            if np.all(np.isfinite(q)):
                qf[:] = q  # the rate filter restarts from the first good bending reading

    def _contact_torques(self) -> None:
        mj, m, d = self._mj, self.sim.model, self.sim.data
        qfrc, f6, jacp, jacr = self._qfrc, self._f6, self._jacp, self._jacr
        qfrc.fill(0.0)
        hand = self._hand_body
        for i in range(int(d.ncon)):
            c = d.contact[i]
            b1 = int(m.geom_bodyid[c.geom1])
            b2 = int(m.geom_bodyid[c.geom2])
            if not (hand[b1] or hand[b2]):
                continue
            mj.mj_contactForce(m, d, i, f6)
            frame = np.asarray(c.frame).reshape(3, 3)
            f = frame.T @ f6[:3]  # on geom2, world frame (the normal points from 1 to 2)
            t = frame.T @ f6[3:]
            for body, sign in ((b2, 1.0), (b1, -1.0)):
                if hand[body]:
                    mj.mj_jac(m, d, jacp, jacr, c.pos, body)
                    qfrc += sign * (jacp.T @ f + jacr.T @ t)
        np.dot(self._W, qfrc[self._dofs], out=self._tau_true)
        self._tau_true *= -1.0


def firm_grasp_z(
    params: PneumaticHandParams | None = None, synergies: PneumaticSynergies | None = None
) -> FloatArray:
    """``z_int`` (2,) of this hand's firm grasp along each coordinate (N m).

    Grasp ``j``: a 40 mm ball fixed at :data:`~handsdvi.devices.pneumatic.mujoco.sim.
    TRIPOD_PLACEMENT` (in front of the index and middle fingers' distal segments), coordinate
    ``j`` commanded to 1 and the other to 0 from the open hand, regulated pressures, noise-free
    sensors; ``z_int_j`` averaged over the last third of :data:`FIRM_SETTLE_S`. Computed once
    per hand parameters and synergies (about 0.5 s).
    """
    from handsdvi.devices.pneumatic.mujoco.model import PneumaticHandParams

    p = PneumaticHandParams() if params is None else params
    syn = PneumaticSynergies() if synergies is None else synergies
    return np.array(_firm_grasp_z(p, syn.key()))


@cache
def _firm_grasp_z(params: PneumaticHandParams, key: tuple[float, ...]) -> tuple[float, float]:
    from handsdvi.devices.objects import ObjectSpec
    from handsdvi.devices.pneumatic.mujoco.sim import TRIPOD_PLACEMENT, PneumaticHandSim

    n = N_ACTUATORS
    syn = PneumaticSynergies(key[:n], np.reshape(key[n:], (n, 2)))
    ball = ObjectSpec("sphere", (0.020,), fixed=True, name="firm-grasp ball")
    steps = round(FIRM_SETTLE_S / 1e-3)
    out = []
    for j in range(2):
        sim = PneumaticHandSim(ball, placement=TRIPOD_PLACEMENT, params=params)
        hand = PneumaticSlave(sim, syn, pressure_noise=0.0, bending_noise=0.0, z_firm=(1.0, 1.0))
        cmd = np.zeros(2)
        cmd[j] = 1.0
        hand.command(cmd)
        acc, count = 0.0, 0
        for k in range(steps):
            hand.step()
            if 3 * k >= 2 * steps:
                acc += float(hand.z_int()[j])
                count += 1
        out.append(acc / count)
    return out[0], out[1]


def make_pneumatic_slave(
    obj: ObjectSpec | None = None, seed: int = 0, regulated: bool = True
) -> PneumaticSlave:
    """The simulated pneumatic hand of seed 003 as a two-coordinate slave.

    Parameters
    ----------
    obj : ObjectSpec, optional
        An object, at its ``position`` (palm frame: ``x`` distal, ``y`` radial, ``z`` out of the
        palm) or, without one, at :data:`~handsdvi.devices.pneumatic.mujoco.sim.
        TRIPOD_PLACEMENT` (where the tripod's ping-pong ball is presented); a free one is held
        by the presenter (:meth:`~handsdvi.devices.pneumatic.mujoco.sim.PneumaticHandSim.
        release_object` lets it go).
    seed : int
        Seed of the sensors' noise.
    regulated : bool
        The six pressure regulators in the loop (True) or ideal pressures.

    Raises
    ------
    ModelError
        MuJoCo is missing, or the object intersects the open hand.

    Notes
    -----
    The first slave of a process also simulates the firm grasps behind
    :attr:`PneumaticSlave.z_scale` (:func:`firm_grasp_z`, about 0.5 s); later ones reuse them.
    """
    from handsdvi.devices.pneumatic.mujoco.sim import TRIPOD_PLACEMENT, PneumaticHandSim

    placement = None
    if obj is not None and obj.position is None:
        placement = TRIPOD_PLACEMENT
    sim = PneumaticHandSim(obj, placement=placement, regulated=regulated)
    return PneumaticSlave(sim, seed=seed)
