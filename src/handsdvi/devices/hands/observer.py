"""The interaction observer of a servo hand: external joint effort from the hand's own sensing.

A servo hand measures its joint angles and velocities (encoders) and its servos' efforts
(current, or the servo law's own estimate). With the hand's rigid-body model (its URDF/MJCF,
fixed base, gravity in the hand's frame) the equation of motion ``M(q) qdd + b(q, qd) =
tau_act + tau_passive + tau_c + tau_ext`` (``b`` Coriolis and gravity, ``tau_c`` the couplings'
equality forces, ``tau_f`` the joints' dry friction, ``tau_ext`` contacts and joint limits)
gives, in actuation coordinates ``q = C a + d`` where the couplings' forces vanish
(``C^T tau_c = 0``)::

    tau_ext,a = C^T (M(q) qdd + b(q, qd) - tau_act - tau_passive - tau_f)

with the dry friction modelled as ``tau_f = -f_loss tanh(qd / 0.01 rad/s)`` (the model's
``frictionloss``: unknown within ``+-f_loss`` when a joint stands still, the observer's
uncertainty in a static grasp)
and ``qdd`` the velocity's finite difference. In synergy coordinates (the conjugate of
``a = a_0 + E u``) the effort the hand spends against the environment is
``z_int = -E^T tau_ext,a``: positive when the object resists closing, like the SoftHand's motor
torque ``tau_int`` (seed 004 eq. 5). A first-order low-pass (``cutoff``, 30 rad/s as the
SoftHand's observer) takes the differentiation's noise out.

:func:`contact_effort` is the simulator's truth for the same quantity (contact forces through
the contact points' Jacobians), for tests and studies only: a slave never reads it.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from handsdvi._mujoco import require_mujoco

__all__ = ["CUTOFF", "JointInteractionObserver", "contact_effort"]

_FRICTION_SPEED = 0.01  # rad/s: the dry friction's smoothing
CUTOFF = 30.0
"""The observer's low-pass cutoff (rad/s)."""

FloatArray = NDArray[np.float64]


class JointInteractionObserver:
    """``z_int`` (k,) of a servo hand from ``q``, ``qd`` and its servo commands (module docstring).

    Parameters
    ----------
    hand : ImportedHand
        The hand (its own model: fixed base).
    E : (n_a, k) array
        The actuation Jacobian of the synergy coordinates.
    gravity : (3,) array
        Gravity in the hand's root frame (m/s^2).
    dt : float
        Period (s).
    cutoff : float
        Low-pass cutoff (rad/s).
    servo : (gainprm, biasprm, forcerange), optional
        The servos as the hand runs them, rows in actuator order (a scene that stiffened
        them); default the hand model's own.
    """

    def __init__(
        self,
        hand: Any,
        E: FloatArray,
        gravity: FloatArray,
        dt: float = 1e-3,
        cutoff: float = CUTOFF,
        servo: tuple[FloatArray, FloatArray, FloatArray] | None = None,
    ) -> None:
        mj = require_mujoco()
        self._mj = mj
        self.model = mj.MjModel.from_xml_string(hand.mjcf)
        self.model.opt.gravity[:] = gravity
        self.data = mj.MjData(self.model)
        self._q = np.asarray(hand.qpos_indices)
        self._v = np.asarray(hand.dof_indices)
        self._act = np.asarray(hand.actuator_indices)
        if servo is not None:
            self.model.actuator_gainprm[self._act] = servo[0]
            self.model.actuator_biasprm[self._act] = servo[1]
            self.model.actuator_forcerange[self._act] = servo[2]
        self.to_synergy = -(np.asarray(hand.C, dtype=np.float64) @ np.asarray(E)).T
        """(k, n): ``-E^T C^T``, a joint effort's share against each coordinate."""
        nv = self.model.nv
        self._floss = np.asarray(self.model.dof_frictionloss[self._v], dtype=np.float64)
        self._fric = np.zeros(len(self._v))
        self._qdd_v = np.zeros(len(self._v))  # the hand joints' accelerations
        self._qdd = np.zeros(nv)
        self._Mqdd = np.zeros(nv)
        self._tau = np.zeros(nv)
        self.dt = float(dt)
        self._alpha = 1.0 - math.exp(-float(cutoff) * self.dt)
        self.raw = np.zeros(self.to_synergy.shape[0])
        self.z = np.zeros_like(self.raw)
        self._dz = np.zeros_like(self.raw)
        self._tau_v = np.zeros(len(self._v))
        self._started = False

    def reset(self) -> None:
        """Forget the velocity history and the filter's state."""
        self._started = False
        self.z.fill(0.0)

    def update(
        self, q: FloatArray, qd: FloatArray, ctrl: FloatArray, qd_next: FloatArray
    ) -> FloatArray:
        """One period -> ``z`` (k,).

        ``q``, ``qd`` (n,): the joints at the period's start, ``ctrl`` (n_a,) the servo
        commands over it (the efforts that acted are the servo law's at that state), ``qd_next``
        the velocities at its end (``qdd = (qd_next - qd) / dt``).
        """
        mj, m, d = self._mj, self.model, self.data
        d.qpos[self._q] = q
        d.qvel[self._v] = qd
        d.ctrl[self._act] = ctrl
        mj.mj_fwdPosition(m, d)
        mj.mj_fwdVelocity(m, d)
        mj.mj_fwdActuation(m, d)
        np.subtract(qd_next, qd, out=self._qdd_v)
        self._qdd_v /= self.dt
        self._qdd[self._v] = self._qdd_v
        mj.mj_mulM(m, d, self._Mqdd, self._qdd)
        tau = self._tau
        np.add(self._Mqdd, d.qfrc_bias, out=tau)
        tau -= d.qfrc_actuator
        tau -= d.qfrc_passive
        np.divide(qd, _FRICTION_SPEED, out=self._fric)
        np.tanh(self._fric, out=self._fric)
        self._fric *= self._floss
        tau_v = self._tau_v
        np.take(tau, self._v, out=tau_v)
        tau_v += self._fric
        np.dot(self.to_synergy, tau_v, out=self.raw)
        if not self._started:
            self.z[:] = self.raw
            self._started = True
        else:  # z += alpha (raw - z), in place
            np.subtract(self.raw, self.z, out=self._dz)
            self._dz *= self._alpha
            self.z += self._dz
        return self.z


def contact_effort(
    model: Any, data: Any, hand_bodies: NDArray[np.bool_], dofs: NDArray[np.intp], out: FloatArray
) -> FloatArray:
    """The contacts' generalised force on the hand's joints ``dofs`` (n,), in ``out`` (truth).

    ``hand_bodies``: a mask over the model's bodies (True for the hand's). Contacts between two
    hand bodies are internal and left out.
    """
    mj = require_mujoco()
    out.fill(0.0)
    f6 = np.zeros(6)
    jacp = np.zeros((3, model.nv))
    for i in range(data.ncon):
        c = data.contact[i]
        b1 = int(model.geom_bodyid[c.geom1])
        b2 = int(model.geom_bodyid[c.geom2])
        h1, h2 = bool(hand_bodies[b1]), bool(hand_bodies[b2])
        if h1 == h2:
            continue
        mj.mj_contactForce(model, data, i, f6)
        frame = np.asarray(c.frame).reshape(3, 3)
        f = frame.T @ f6[:3]  # world frame: the force on geom2 (its normal points geom1 -> geom2)
        body, sign = (b2, 1.0) if h2 else (b1, -1.0)
        mj.mj_jac(model, data, jacp, None, c.pos, body)
        out += sign * (jacp[:, dofs].T @ f)
    return out
