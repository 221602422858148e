"""An imported robot hand: its MuJoCo model and what handsdvi needs to know about it.

:class:`ImportedHand` is what :func:`~handsdvi.devices.hands.load_hand` and
:func:`~handsdvi.devices.hands.builtin_hand` return, for any hand: the compiled ``mujoco.MjModel``
(with the position actuators, fingertip sites and coupling constraints the loader added), the MJCF
text of that model, and the description that device-independent code works with (seed 000,
slides 2-5: high-level code written in synergy space runs on hands of any kinematics):

* the ``n`` hand joints, in order, with their limits (rad for hinges, m for slides);
* the ``n_a`` actuators and the linear coupling ``q = C a + d`` (``C`` of shape ``(n, n_a)``)
  that maps actuator coordinates ``a`` onto the joints: identity columns for independent joints,
  ``multiplier`` entries for coupled (URDF ``<mimic>``) joints, a transmission direction for an
  underactuated hand such as the SoftHand;
* the ``m`` fingertips (one MuJoCo site each), the finger names and their correspondence with the
  human fingers (thumb, index, middle, ring, little);
* the palm body, whose frame is the one fingertip positions are expressed in;
* ``warnings``: every guess the loader made.

Fingertip kinematics (:meth:`ImportedHand.fingertip_positions`,
:meth:`ImportedHand.fingertip_jacobians`) runs MuJoCo's own kinematics on one private ``MjData``
that the object owns: a call allocates only its (small) result, or nothing with ``out=``. The
object is therefore not safe to share between threads; make one per thread (they are cheap to
load again, or copy ``model`` and build the view with :meth:`ImportedHand.with_model`).
"""

from __future__ import annotations

import importlib
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handsdvi.errors import DataError, ModelError

__all__ = ["HUMAN_FINGERS", "Coupling", "ImportedHand"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]

HUMAN_FINGERS: tuple[str, ...] = ("thumb", "index", "middle", "ring", "little")
"""The human fingers a robot finger can correspond to, in handsdvi's stacking order."""


class Coupling(NamedTuple):
    """One coupled joint: ``q[joint] = multiplier * a[leader] + offset``.

    ``leader`` names the actuator coordinate that drives the joint: an independent joint for a
    URDF ``<mimic>`` (resolved through chains of mimics), or the transmission (e.g. the
    SoftHand's motor) of an underactuated hand. ``leader`` is ``None`` for a joint locked at
    ``offset``. Units: ``multiplier`` joint units per leader unit, ``offset`` joint units.
    """

    joint: str
    leader: str | None
    multiplier: float
    offset: float


_DESCRIPTION_ARRAYS = ("_C", "_d", "_limits", "_actuation_range", "_ctrl_range")


def _ro(a: ArrayLike, dtype: Any = np.float64) -> NDArray[Any]:
    arr = np.array(a, dtype=dtype)
    arr.setflags(write=False)
    return arr


class ImportedHand:
    """A robot hand in MuJoCo, described for device-independent code.

    Build it with :func:`~handsdvi.devices.hands.load_hand` or
    :func:`~handsdvi.devices.hands.builtin_hand`; the constructor is the loader's and does not
    validate its (already validated) input.

    Parameters
    ----------
    name : str
        Hand name (the model name, or the built-in's name).
    source : str
        Where it came from: a file path or ``"builtin:<name>"``.
    model : mujoco.MjModel
        The compiled model, with the loader's additions.
    mjcf : str
        MJCF text of ``model`` (``mujoco.MjModel.from_xml_string(mjcf)`` rebuilds it; mesh files
        are referenced through an absolute ``meshdir``).
    joint_names : sequence of str
        The ``n`` hand joints, in the order of every ``q``.
    actuator_names : sequence of str
        The ``n_a`` actuators, in the order of every ``a`` (names of ``model`` actuators).
    actuator_joints : sequence of str
        The joint (or transmission) each actuator drives, ``n_a`` names.
    C : array_like, shape (n, n_a)
        Coupling matrix of ``q = C a + d``.
    d : array_like, shape (n,)
        Coupling offset (joint units).
    couplings : sequence of Coupling
        One entry per coupled (not independent) joint.
    limits : array_like, shape (n, 2)
        Joint limits, lower and upper (rad or m).
    actuation_range : array_like, shape (n_a, 2)
        Range of the actuator coordinates ``a`` (rad or m: the leader joints' ranges, narrowed so
        that coupled joints stay within their limits; the SoftHand: its motor output angle from
        open to closed).
    ctrl_range : array_like, shape (n_a, 2)
        Command range of the model's actuators (their units: rad/m for position servos, where it
        equals ``actuation_range``; N m for the SoftHand's torque motor).
    servo : bool
        True when the actuators are position servos whose command *is* ``a`` (``ctrl = a``).
    finger_names : sequence of str
        ``m`` finger names, one per fingertip, in fingertip order.
    human_fingers : sequence of str or None
        ``m`` entries of :data:`HUMAN_FINGERS` (or None where unknown).
    fingertip_sites : sequence of str
        ``m`` site names.
    fingertip_bodies : sequence of str
        ``m`` names of the bodies that carry the fingertip sites.
    palm_body : str
        The body whose frame fingertip positions are expressed in.
    warnings : sequence of str
        What the loader guessed, one sentence each.
    """

    __slots__ = (
        "_C",
        "_actuation_range",
        "_all_dofs",
        "_ctrl_range",
        "_d",
        "_data",
        "_dof_adr",
        "_jac_all",
        "_jac_palm",
        "_jacp",
        "_jacr",
        "_jp_palm",
        "_jr_palm",
        "_limits",
        "_mj",
        "_palm_id",
        "_palm_is_world",
        "_palm_moves",
        "_qpos_adr",
        "_site_ids",
        "_site_list",
        "actuator_joints",
        "actuator_names",
        "couplings",
        "finger_names",
        "fingertip_bodies",
        "fingertip_sites",
        "human_fingers",
        "joint_names",
        "mjcf",
        "model",
        "name",
        "palm_body",
        "servo",
        "source",
        "warnings",
    )

    name: str
    source: str
    model: Any
    mjcf: str
    joint_names: tuple[str, ...]
    actuator_names: tuple[str, ...]
    actuator_joints: tuple[str, ...]
    couplings: tuple[Coupling, ...]
    finger_names: tuple[str, ...]
    human_fingers: tuple[str | None, ...]
    fingertip_sites: tuple[str, ...]
    fingertip_bodies: tuple[str, ...]
    palm_body: str
    servo: bool
    warnings: tuple[str, ...]

    def __init__(
        self,
        *,
        name: str,
        source: str,
        model: Any,
        mjcf: str,
        joint_names: Sequence[str],
        actuator_names: Sequence[str],
        actuator_joints: Sequence[str],
        C: ArrayLike,
        d: ArrayLike,
        couplings: Sequence[Coupling],
        limits: ArrayLike,
        actuation_range: ArrayLike,
        ctrl_range: ArrayLike,
        servo: bool,
        finger_names: Sequence[str],
        human_fingers: Sequence[str | None],
        fingertip_sites: Sequence[str],
        fingertip_bodies: Sequence[str],
        palm_body: str,
        warnings: Sequence[str],
    ) -> None:
        self.name = name
        self.source = source
        self.mjcf = mjcf
        self.joint_names = tuple(joint_names)
        self.actuator_names = tuple(actuator_names)
        self.actuator_joints = tuple(actuator_joints)
        self._C = _ro(C)
        self._d = _ro(d)
        self.couplings = tuple(couplings)
        self._limits = _ro(limits)
        self._actuation_range = _ro(actuation_range)
        self._ctrl_range = _ro(ctrl_range)
        self.servo = bool(servo)
        self.finger_names = tuple(finger_names)
        self.human_fingers = tuple(human_fingers)
        self.fingertip_sites = tuple(fingertip_sites)
        self.fingertip_bodies = tuple(fingertip_bodies)
        self.palm_body = palm_body
        self.warnings = tuple(warnings)
        self._bind(model)

    def _bind(self, model: Any) -> None:
        """Attach ``model`` and allocate the private MjData and buffers."""
        mj = importlib.import_module("mujoco")
        self._mj = mj
        self.model = model
        jid = [mj.mj_name2id(model, mj.mjtObj.mjOBJ_JOINT, j) for j in self.joint_names]
        self._qpos_adr = _ro(model.jnt_qposadr[jid], np.intp)
        self._dof_adr = _ro(model.jnt_dofadr[jid], np.intp)
        self._site_ids = _ro(
            [mj.mj_name2id(model, mj.mjtObj.mjOBJ_SITE, s) for s in self.fingertip_sites], np.intp
        )
        self._palm_id = int(mj.mj_name2id(model, mj.mjtObj.mjOBJ_BODY, self.palm_body))
        # does a hand joint move the palm? (then the palm-frame Jacobian needs its motion)
        ancestors_dofs: set[int] = set()
        b = self._palm_id
        while b > 0:
            start, num = int(model.body_dofadr[b]), int(model.body_dofnum[b])
            ancestors_dofs.update(range(start, start + num) if num > 0 else ())
            b = int(model.body_parentid[b])
        self._palm_moves = bool(ancestors_dofs & {int(i) for i in self._dof_adr})
        self._data = mj.MjData(model)
        self._data.qpos[:] = model.qpos0
        nv = model.nv
        self._jacp = np.zeros((3, nv))
        self._jacr = np.zeros((3, nv))
        self._jp_palm = np.zeros((3, nv))
        self._jr_palm = np.zeros((3, nv))
        self._jac_all = np.zeros((len(self._site_ids), 3, nv))
        self._all_dofs = bool(np.array_equal(self._dof_adr, np.arange(nv)))
        # a fixed palm at the model's origin: palm frame = model frame (no transforms to do)
        mj.mj_kinematics(model, self._data)
        self._palm_is_world = (
            not self._palm_moves
            and bool(np.allclose(self._data.xpos[self._palm_id], 0.0, atol=1e-12))
            and bool(np.allclose(self._data.xmat[self._palm_id], np.eye(3).ravel(), atol=1e-12))
        )
        self._site_list = [int(i) for i in self._site_ids]
        self._jac_palm = np.zeros((len(self._site_ids), 3, len(self._dof_adr)))

    def with_model(self, model: Any) -> ImportedHand:
        """Return the same description bound to another (structurally identical) model.

        Parameters
        ----------
        model : mujoco.MjModel
            A copy of :attr:`model` (e.g. with edited gains or friction); names must match.

        Returns
        -------
        ImportedHand
            A new object with its own private MjData.
        """
        other = object.__new__(ImportedHand)
        for slot in ImportedHand.__slots__:
            if slot.startswith("_") and slot not in _DESCRIPTION_ARRAYS:
                continue
            object.__setattr__(other, slot, getattr(self, slot))
        other._bind(model)
        return other

    # ------------------------------------------------------------------ description
    @property
    def n_joints(self) -> int:
        """Number of hand joints ``n``."""
        return len(self.joint_names)

    @property
    def n_actuators(self) -> int:
        """Number of actuators ``n_a``."""
        return len(self.actuator_names)

    @property
    def n_fingertips(self) -> int:
        """Number of fingertips ``m``."""
        return len(self.fingertip_sites)

    @property
    def C(self) -> FloatArray:
        """Coupling matrix, shape (n, n_a), with ``q = C a + d`` (read-only)."""
        return self._C

    @property
    def d(self) -> FloatArray:
        """Coupling offset, shape (n,), joint units (read-only)."""
        return self._d

    @property
    def limits(self) -> FloatArray:
        """Joint limits, shape (n, 2): lower, upper (rad or m; read-only)."""
        return self._limits

    @property
    def actuation_range(self) -> FloatArray:
        """Range of the actuator coordinates ``a``, shape (n_a, 2) (read-only)."""
        return self._actuation_range

    @property
    def ctrl_range(self) -> FloatArray:
        """Command range of the model's actuators, shape (n_a, 2) (read-only)."""
        return self._ctrl_range

    @property
    def qpos_indices(self) -> IntArray:
        """Indices of the hand joints in ``MjData.qpos``, shape (n,) (read-only)."""
        return self._qpos_adr

    @property
    def dof_indices(self) -> IntArray:
        """Indices of the hand joints in ``MjData.qvel`` and Jacobian columns, shape (n,)."""
        return self._dof_adr

    @property
    def actuator_indices(self) -> IntArray:
        """Indices of the hand's actuators in ``MjData.ctrl``, shape (n_a,)."""
        mj = self._mj
        return _ro(
            [mj.mj_name2id(self.model, mj.mjtObj.mjOBJ_ACTUATOR, a) for a in self.actuator_names],
            np.intp,
        )

    @property
    def independent_joints(self) -> tuple[str, ...]:
        """The joints that are not coupled to another joint or a transmission."""
        coupled = {c.joint for c in self.couplings}
        return tuple(j for j in self.joint_names if j not in coupled)

    def joint_index(self, name: str) -> int:
        """Return the position of joint ``name`` in ``q``.

        Raises
        ------
        DataError
            If the hand has no such joint (the message lists them).
        """
        try:
            return self.joint_names.index(name)
        except ValueError:
            raise DataError(
                f"no joint {name!r} in hand {self.name!r}; expected one of {self.joint_names}"
            ) from None

    def mid_actuation(self) -> FloatArray:
        """The middle of every actuator coordinate's range, shape (n_a,)."""
        out: FloatArray = self._actuation_range.mean(axis=1)
        return out

    def joints_from_actuators(self, a: ArrayLike) -> FloatArray:
        """Joint positions of actuator coordinates: ``q = C a + d``.

        Parameters
        ----------
        a : array_like, shape (n_a,) or (..., n_a)
            Actuator coordinates (for position servos: the leader joints' positions).

        Returns
        -------
        ndarray, shape (n,) or (..., n)
            Joint positions (rad or m). Exact for mimic couplings; for a transmission (the
            SoftHand) it is the free, contact-less motion.
        """
        out: FloatArray = np.asarray(a, dtype=float) @ self._C.T + self._d
        return out

    def summary(self) -> dict[str, Any]:
        """A JSON-ready description (the ``handsdvi hands check --json`` object).

        Returns
        -------
        dict
            Keys ``name``, ``source``, ``n_joints``, ``n_actuators``, ``joints`` (name, lower,
            upper), ``actuators`` (name, joint, lower, upper), ``fingertips`` (finger names),
            ``fingertip_sites``, ``fingertip_bodies``, ``human_fingers``, ``palm``,
            ``couplings`` (joint, leader, multiplier, offset) and ``warnings``.
        """
        return {
            "name": self.name,
            "source": self.source,
            "n_joints": self.n_joints,
            "n_actuators": self.n_actuators,
            "n_fingertips": self.n_fingertips,
            "joints": [
                {"name": j, "lower": float(lo), "upper": float(hi)}
                for j, (lo, hi) in zip(self.joint_names, self._limits, strict=True)
            ],
            "servo": self.servo,
            "actuators": [
                {"name": a, "joint": j, "lower": float(lo), "upper": float(hi)}
                for a, j, (lo, hi) in zip(
                    self.actuator_names, self.actuator_joints, self._actuation_range, strict=True
                )
            ],
            "fingertips": list(self.finger_names),
            "fingertip_sites": list(self.fingertip_sites),
            "fingertip_bodies": list(self.fingertip_bodies),
            "human_fingers": list(self.human_fingers),
            "palm": self.palm_body,
            "couplings": [c._asdict() for c in self.couplings],
            "warnings": list(self.warnings),
        }

    def __repr__(self) -> str:
        return (
            f"ImportedHand(name={self.name!r}, n_joints={self.n_joints}, "
            f"n_actuators={self.n_actuators}, fingertips={self.finger_names!r})"
        )

    # ------------------------------------------------------------------ kinematics
    def _kinematics(self, q: ArrayLike) -> None:
        d = self._data
        if self._all_dofs and self.model.nq == len(self._qpos_adr):
            d.qpos[:] = q
        else:
            d.qpos[self._qpos_adr] = q
        self._mj.mj_kinematics(self.model, d)

    def _to_palm(self, out: FloatArray) -> FloatArray:
        d = self._data
        if self._palm_is_world:
            np.take(d.site_xpos, self._site_ids, axis=0, out=out)
            return out
        o = d.xpos[self._palm_id]
        R = d.xmat[self._palm_id].reshape(3, 3)
        np.subtract(d.site_xpos[self._site_ids], o, out=out)
        np.matmul(out, R, out=out)  # rows: R^T (p - o)
        return out

    def fingertip_positions(self, q: ArrayLike, out: FloatArray | None = None) -> FloatArray:
        """Fingertip positions in the palm frame.

        Parameters
        ----------
        q : array_like, shape (n,)
            Joint positions (rad or m) in :attr:`joint_names` order. Not validated; joints of
            the model that are not hand joints stay at ``qpos0``. Coupled joints take the value
            given here (use :meth:`joints_from_actuators` to respect the coupling).
        out : ndarray, shape (m, 3), optional
            Where to write the result (no allocation).

        Returns
        -------
        ndarray, shape (m, 3)
            Fingertip ``k`` in row ``k`` (m), in the frame of :attr:`palm_body`.
        """
        self._kinematics(q)
        if out is None:
            out = np.empty((len(self._site_ids), 3))
        return self._to_palm(out)

    def body_id(self, body: str) -> int:
        """MuJoCo id of a body of the hand.

        Raises
        ------
        ModelError
            No such body (the message lists the hand's bodies).
        """
        mj, m = self._mj, self.model
        bid = int(mj.mj_name2id(m, mj.mjtObj.mjOBJ_BODY, body))
        if bid < 0:
            names = [mj.mj_id2name(m, mj.mjtObj.mjOBJ_BODY, i) for i in range(1, m.nbody)]
            raise ModelError(f"{self.name}: no body {body!r}; the hand's bodies are {names}")
        return bid

    def point_jacobians(self, q: ArrayLike, bodies: Sequence[str], points: ArrayLike) -> FloatArray:
        """Twist Jacobians of material points of the hand, in the palm frame (``mj_jac``).

        Parameters
        ----------
        q : array_like, shape (n,)
            Joint positions (:attr:`joint_names` order).
        bodies : sequence of str
            The body each point is fixed to.
        points : array_like, shape (k, 3)
            The points (m) in the palm frame at ``q``.

        Returns
        -------
        ndarray, shape (k, 6, n)
            Linear velocity (rows 0-2) and angular velocity (rows 3-5) of each point's body at
            the point, per joint velocity, in the palm frame (a palm fixed in the world).

        Raises
        ------
        ModelError
            A body the hand does not have.
        """
        mj = self._mj
        P = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        ids = [self.body_id(b) for b in bodies]
        self._kinematics(q)
        d = self._data
        mj.mj_comPos(self.model, d)
        o = d.xpos[self._palm_id]
        R = d.xmat[self._palm_id].reshape(3, 3)
        out = np.empty((len(ids), 6, len(self._dof_adr)))
        for k, bid in enumerate(ids):
            pw = o + R @ P[k]
            mj.mj_jac(self.model, d, self._jacp, self._jacr, pw, bid)
            out[k, :3] = R.T @ self._jacp[:, self._dof_adr]
            out[k, 3:] = R.T @ self._jacr[:, self._dof_adr]
        return out

    def fingertips_and_jacobians(
        self, q: ArrayLike, tips: FloatArray | None = None, jac: FloatArray | None = None
    ) -> tuple[FloatArray, FloatArray]:
        """:meth:`fingertip_positions` and :meth:`fingertip_jacobians` from one kinematic pass.

        Returns
        -------
        tips : ndarray, shape (m, 3)
        jac : ndarray, shape (3 m, n)
        """
        m = len(self._site_ids)
        tips = np.empty((m, 3)) if tips is None else tips
        jac = np.empty((3 * m, len(self._dof_adr))) if jac is None else jac
        self._kinematics(q)
        self._to_palm(tips)
        self._jacobians_here(jac)
        return tips, jac

    def _jacobians_here(self, out: FloatArray) -> None:
        """The fingertip Jacobians at the posture of the last :meth:`_kinematics`, into ``out``."""
        mj = self._mj
        d = self._data
        mj.mj_comPos(self.model, d)
        if self._palm_is_world and self._all_dofs and out.flags.c_contiguous:
            for k, sid in enumerate(self._site_list):  # straight into the caller's rows
                mj.mj_jacSite(self.model, d, out[3 * k : 3 * k + 3], None, sid)
            return
        R = d.xmat[self._palm_id].reshape(3, 3)
        J = self._jac_all
        if self._palm_moves:
            mj.mj_jacBody(self.model, d, self._jp_palm, self._jr_palm, self._palm_id)
        for k, sid in enumerate(self._site_ids):
            mj.mj_jacSite(self.model, d, J[k], None, int(sid))
            if self._palm_moves:
                v = d.site_xpos[sid] - d.xpos[self._palm_id]
                J[k] -= self._jp_palm - np.cross(v, self._jr_palm.T).T
        cols = J if self._all_dofs else J[:, :, self._dof_adr]
        np.matmul(R.T, cols, out=self._jac_palm)
        out[:] = self._jac_palm.reshape(out.shape)

    def fingertip_jacobians(self, q: ArrayLike, out: FloatArray | None = None) -> FloatArray:
        """Position Jacobian of the stacked fingertips in the palm frame (``mj_jacSite``).

        Parameters
        ----------
        q : array_like, shape (n,)
            Joint positions in :attr:`joint_names` order. Not validated.
        out : ndarray, shape (3 m, n), optional
            Where to write the result.

        Returns
        -------
        ndarray, shape (3 m, n)
            ``d X / d q`` (m/rad or m/m) with ``X = fingertip_positions(q).ravel()`` (stacked
            finger by finger). Columns are the hand joints, each moved alone: the Jacobian with
            respect to the actuators is ``J @ C``. When a hand joint moves the palm itself, the
            palm's motion is accounted for: ``J_k = R^T (J_p - J_o + [p - o]x J_w)``, with
            ``o``, ``R``, ``J_o``, ``J_w`` the palm's origin, orientation and Jacobians.
        """
        m = len(self._site_ids)
        if out is None:
            out = np.empty((3 * m, len(self._dof_adr)))
        self._kinematics(q)
        self._jacobians_here(out)
        return out
