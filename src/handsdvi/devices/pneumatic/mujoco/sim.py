"""The simulated pneumatic hand: MuJoCo mechanics with the six pressure regulators in the loop.

:class:`PneumaticHandSim` steps the model of :mod:`handsdvi.devices.pneumatic.mujoco.model` at 1 kHz
(``TIMESTEP``): each step the regulators (:class:`~handsdvi.devices.pneumatic.regulator.
PressureRegulator`, sampled at the same 1 kHz) advance the chamber pressures towards their
references, each actuator's control becomes its free bending at the regulated pressure
(``q_hat_i(p_i)``, rad, eq. 21: the torque ``K_i q_hat_i`` on each of its joints), the passive
abduction springs stiffen with their finger's pressure, and MuJoCo takes one step. With
``regulated=False`` the pressures are the references themselves (an ideal source: the
mechanics alone, as in the paper's quasi-static characterisation).

Objects and the assistant (seed 003 §4.3)
-----------------------------------------
In the paper an assistant passes the object to its place in the hand, the hand runs its staged
pressures, and the grasp counts as successful when the object stays in the hand for 10 s. Here
a free object (:class:`~handsdvi.devices.objects.ObjectSpec` with ``fixed=False``) starts at its
placement (palm frame), held there by the weld ``presenter`` (the assistant's hand, as the
grasp suite's presenter of :mod:`handsdvi.studies.grasp_suite`); :meth:`release_object` lets go.
:func:`hold_test` runs the schedule, releases the object ``release_after`` seconds after the
last stage started, and follows the object's position *in the palm frame* (the hand is fixed,
so this is its position relative to the hand) for ``hold_s``: the object is held while it
stays within ``tolerance`` of where it was at release.

The tripod (tests/devices/test_pneumatic_sim.py)
--------------------------------------------
A ping-pong ball (:data:`PING_PONG`) presented at :data:`TRIPOD_PLACEMENT` and grasped with
``staged_schedule(TRIPOD_KPA)`` (delays 0.3 and 0.5 s) stays the 10 s in both mounts: after
the release it settles 7 mm into the soft grasp (thumb, index and middle pressing with 0.1,
0.1 and 0.04 N) and stays there. With the placement off by 4 mm along any of the palm axes
(27 placements), 25 (horizontal) and 26 (vertical) hold; with ideal pressures (no ripple) all
27; with a chattering regulator (1 ms valve delay, 1 kPa deadband: 30-110 Hz) only 14 and 11,
the ball walking out within 1.4-9 s (:mod:`handsdvi.devices.pneumatic.regulator`). The fingers
are soft (about 6 N/m at the tip, in flexion), so the grasp is held by how far the fingers
would have closed beyond the ball, 8 mm at the nominal placement.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handsdvi._checks import check_float
from handsdvi._mujoco import pair_inverse_weights, penetration, require_mujoco
from handsdvi.devices.objects import ObjectSpec, contact_solref
from handsdvi.devices.pneumatic.actuation import P_MAX, TRIPOD_KPA, Schedule
from handsdvi.devices.pneumatic.kinematics import (
    ACTUATOR_NAMES,
    JOINT_NAMES,
    N_ACTUATORS,
    actuators_from_joints,
)
from handsdvi.devices.pneumatic.mujoco.model import (
    ABDUCTION_JOINT_NAMES,
    MOUNT_HEIGHT,
    TIMESTEP,
    PneumaticHandParams,
    free_bending,
    mount_rotation,
    pneumatic_hand_mjcf,
)
from handsdvi.devices.pneumatic.regulator import PressureRegulator, RegulatorParams
from handsdvi.errors import DataError, ModelError

__all__ = [
    "PING_PONG",
    "TRIPOD_KPA",
    "TRIPOD_PLACEMENT",
    "HoldResult",
    "PneumaticHandSim",
    "ScheduleRun",
    "hold_test",
]

FloatArray = NDArray[np.float64]

"""The tripod's pressures (kPa), thumb-palm, thumb, index, middle, ring, little (§4.3)."""

PING_PONG = ObjectSpec("sphere", (0.020,), fixed=False, mass=0.0027, friction=1.0, name="ping-pong")
"""A ping-pong ball: 40 mm, 2.7 g, a hollow shell; friction 1 on the silicone skin."""

TRIPOD_PLACEMENT: tuple[float, float, float] = (0.1367, 0.0200, 0.0565)
"""Where the assistant presents the ping-pong ball for the tripod (palm frame, m): in front of
the index and middle fingers' distal segments, 8 mm inside where the tripod's free shape would
put the thumb, index and middle pads (module docstring)."""


class ScheduleRun(NamedTuple):
    """A recorded run (:meth:`PneumaticHandSim.run_schedule`), one row per 1 ms step."""

    t: FloatArray
    """Times (n,), s, after each step."""
    p_ref: FloatArray
    """Pressure references (n, 6), kPa."""
    p: FloatArray
    """Regulated pressures (n, 6), kPa."""
    q: FloatArray
    """Actuator bending angles (n, 6), deg (eq. 1)."""


class HoldResult(NamedTuple):
    """The outcome of :func:`hold_test`."""

    held: bool
    """The object stayed within ``tolerance`` of its release position for ``hold_s``."""
    time_held: float
    """How long after the release it stayed within ``tolerance``, s (``hold_s`` when held)."""
    max_displacement: float
    """Largest distance from the release position (palm frame) during the hold, m."""
    final_displacement: float
    """Distance from the release position at the end, m."""
    contacts: int
    """Hand geoms touching the object at the end."""
    release_time: float
    """When the presenter let go, s from the start of the schedule."""
    release_position: FloatArray
    """The object's centre at release, palm frame (3,), m."""


class PneumaticHandSim:
    """MuJoCo simulation of the pneumatic hand, driven by pressure references.

    Parameters
    ----------
    obj : ObjectSpec, optional
        An object (none when None); a free one is presented by the weld ``presenter``.
    mount : {"horizontal", "vertical"}
        The base (:mod:`handsdvi.devices.pneumatic.mujoco.model`): palm up, or fingers up.
    placement : (3,) sequence, optional
        The object's centre in the palm frame, m (default ``obj.position``).
    params : PneumaticHandParams, optional
        Hand parameters (defaults when None).
    regulator : RegulatorParams, optional
        Regulator parameters (defaults when None; ``dt`` must be the 1 ms step).
    regulated : bool
        Regulators in the loop (True) or ideal pressures equal to the references (False).

    Raises
    ------
    ModelError
        MuJoCo is missing, the model does not compile, or the object intersects the hand at
        rest.
    DataError
        Bad mount, placement or regulator step.

    Notes
    -----
    ``step`` allocates no arrays: indices and views are prepared here.
    """

    def __init__(
        self,
        obj: ObjectSpec | None = None,
        mount: str = "horizontal",
        placement: Sequence[float] | None = None,
        params: PneumaticHandParams | None = None,
        regulator: RegulatorParams | None = None,
        regulated: bool = True,
    ) -> None:
        mj = require_mujoco()
        self._mj = mj
        self.params = PneumaticHandParams() if params is None else params
        self.obj = obj
        self.mount = mount
        self._R = mount_rotation(mount)
        self._origin = np.array([0.0, 0.0, MOUNT_HEIGHT])
        self.mjcf = pneumatic_hand_mjcf(self.params, obj, placement, mount)
        try:
            model = mj.MjModel.from_xml_string(self.mjcf)
        except ValueError as e:
            raise ModelError(f"the generated pneumatic hand MJCF does not compile: {e}") from e
        self.model: Any = model
        self.data: Any = mj.MjData(model)
        reg = RegulatorParams() if regulator is None else regulator
        if abs(reg.dt - TIMESTEP) > 1e-12:
            raise DataError(
                f"regulator: expected dt = {TIMESTEP} s (the simulation step), got {reg.dt}"
            )
        self.regulator = PressureRegulator(reg)
        self.regulated = bool(regulated)

        def jid(name: str) -> int:
            i = int(mj.mj_name2id(model, mj.mjtObj.mjOBJ_JOINT, name))
            if i < 0:
                raise ModelError(f"pneumatic hand model: expected a joint {name!r}, none found")
            return i

        self._iq = np.array([model.jnt_qposadr[jid(n)] for n in JOINT_NAMES], dtype=np.intp)
        self._iq_abd = np.array(
            [model.jnt_qposadr[jid(n)] for n in ABDUCTION_JOINT_NAMES], dtype=np.intp
        )
        self._abd_ids = [jid(n) for n in ABDUCTION_JOINT_NAMES]
        acts = [int(mj.mj_name2id(model, mj.mjtObj.mjOBJ_ACTUATOR, n)) for n in ACTUATOR_NAMES]
        if acts != list(range(N_ACTUATORS)):
            raise ModelError(f"pneumatic hand model: expected actuators {ACTUATOR_NAMES} first")
        self._ctrl: FloatArray = self.data.ctrl
        self._jnt_stiffness: FloatArray = model.jnt_stiffness
        self._p_ideal = np.zeros(N_ACTUATORS)
        self._p_ideal_view = self._p_ideal.view()
        self._p_ideal_view.setflags(write=False)
        self._k_abd0 = self.params.abduction_stiffness
        self._c_abd = self.params.abduction_stiffening / P_MAX
        self._step_fn = mj.mj_step

        self._obj_body = -1
        self._obj_geom = -1
        self._presenter = -1
        self._obj_qadr = -1
        if obj is not None:
            self._obj_body = int(mj.mj_name2id(model, mj.mjtObj.mjOBJ_BODY, "object"))
            self._obj_geom = int(mj.mj_name2id(model, mj.mjtObj.mjOBJ_GEOM, "object"))
            if not obj.fixed:
                self._presenter = int(mj.mj_name2id(model, mj.mjtObj.mjOBJ_EQUALITY, "presenter"))
                jnt = int(model.body_jntadr[self._obj_body])
                self._obj_qadr = int(model.jnt_qposadr[jnt])
            self._set_pair_solref(obj)
        self._hand_geom = np.zeros(model.ngeom, dtype=bool)
        for g in range(model.ngeom):
            self._hand_geom[g] = g != self._obj_geom and bool(
                model.geom_contype[g] or model.geom_conaffinity[g]
            )
        self.reset()
        if obj is not None:
            self._check_clear(obj)

    # ------------------------------------------------------------------ construction helpers
    def _set_pair_solref(self, obj: ObjectSpec) -> None:
        """Each hand-object pair: the skin in series with the object (N/m) -> ``solref``."""
        m = self.model
        k_pad = self.params.pad_stiffness
        k = k_pad if obj.stiffness is None else 1.0 / (1.0 / k_pad + 1.0 / obj.stiffness)
        for i, A in enumerate(pair_inverse_weights(m)):
            m.pair_solref[i] = contact_solref(k, obj.damping, A, float(m.pair_solimp[i, 1]))

    def _check_clear(self, obj: ObjectSpec) -> None:
        """Refuse an object that intersects the hand at rest."""
        hit = penetration(self._mj, self.model, self.data, self._obj_geom)
        if hit is not None:
            name, depth = hit
            raise ModelError(
                f"object {obj.name!r} intersects {name!r} of the hand at rest by "
                f"{depth * 1000:.1f} mm; expected it clear: move its placement "
                "(palm frame: x distal, y radial, z out of the palm)"
            )

    # ------------------------------------------------------------------ stepping
    def reset(self) -> None:
        """The hand at rest (0 kPa, the rest shape), regulators vented, object presented."""
        mj, m, d = self._mj, self.model, self.data
        mj.mj_resetData(m, d)
        d.qpos[self._iq] = m.qpos_spring[self._iq]
        self.regulator.reset(0.0)
        self._p_ideal[:] = 0.0
        self._ctrl[:] = 0.0
        for j in self._abd_ids:
            self._jnt_stiffness[j] = self._k_abd0
        if self._presenter >= 0:
            d.eq_active[self._presenter] = 1
        mj.mj_forward(m, d)

    def set_pressure_references(self, p_ref: ArrayLike) -> None:
        """Command the pressures ``p_ref`` (6,) (kPa) from the next step on.

        Raises
        ------
        DataError
            Wrong shape, a value outside 0..80 kPa or non-finite.
        """
        self.regulator.set_reference(p_ref)
        if not self.regulated:
            self._p_ideal[:] = self.regulator.reference

    def step(self) -> None:
        """Advance the regulators and the mechanics by one 1 ms step."""
        p = self.regulator.step() if self.regulated else self._p_ideal
        ctrl = self._ctrl
        for i in range(N_ACTUATORS):
            ctrl[i] = free_bending(i, float(p[i]))
        k0, c = self._k_abd0, self._c_abd
        for f, j in enumerate(self._abd_ids):
            self._jnt_stiffness[j] = k0 * (1.0 + c * float(p[2 + f]))
        self._step_fn(self.model, self.data)

    def run(self, duration: float) -> None:
        """Step for ``duration`` seconds (rounded to whole steps) at the current references."""
        for _ in range(self.steps(duration)):
            self.step()

    @staticmethod
    def steps(duration: float) -> int:
        """Whole 1 ms steps in ``duration`` (s)."""
        return max(0, round(check_float("duration", duration, nonnegative=True) / TIMESTEP))

    def run_schedule(
        self, schedule: Schedule, duration: float, release_at: float | None = None
    ) -> ScheduleRun:
        """Run a staged inflation for ``duration`` s from now, recording every step.

        Parameters
        ----------
        schedule : Schedule
            Pressures and switch-on times (:func:`~handsdvi.devices.pneumatic.actuation.
            staged_schedule`); its times count from the start of this run.
        duration : float
            s.
        release_at : float, optional
            Let the presenter go at this time (s from the start of the run).

        Returns
        -------
        ScheduleRun
            Times, references, pressures and actuator angles, one row per step.
        """
        n = self.steps(duration)
        t = np.empty(n)
        p_ref = np.empty((n, N_ACTUATORS))
        p = np.empty((n, N_ACTUATORS))
        q = np.empty((n, N_ACTUATORS))
        events = sorted({float(x) for x in schedule.t_on})
        k_ev = 0
        released = release_at is None
        for k in range(n):
            tk = k * TIMESTEP
            if k_ev < len(events) and tk >= events[k_ev] - 1e-12:
                while k_ev < len(events) and tk >= events[k_ev] - 1e-12:
                    k_ev += 1
                self.set_pressure_references(schedule.reference(tk + 1e-12))
            if not released and release_at is not None and tk >= release_at - 1e-12:
                self.release_object()
                released = True
            self.step()
            t[k] = (k + 1) * TIMESTEP
            p_ref[k] = self.regulator.reference
            p[k] = self.pressures
            q[k] = self.actuator_angles()
        return ScheduleRun(t, p_ref, p, q)

    # ------------------------------------------------------------------ objects
    def release_object(self) -> None:
        """The presenter lets go of the object (a free object only).

        Raises
        ------
        ModelError
            No free object in this simulation.
        """
        if self._presenter < 0:
            raise ModelError("release_object: this simulation has no free (presented) object")
        self.data.eq_active[self._presenter] = 0

    def object_position(self) -> FloatArray:
        """The object's centre in the palm frame (3,), m.

        Raises
        ------
        ModelError
            No object in this simulation.
        """
        if self._obj_geom < 0:
            raise ModelError("object_position: this simulation has no object; pass obj=...")
        out: FloatArray = self._R.T @ (self.data.geom_xpos[self._obj_geom] - self._origin)
        return out

    def object_contacts(self) -> int:
        """Number of hand geoms touching the object (penetrating or touching) now."""
        d = self.data
        touching = set()
        for i in range(int(d.ncon)):
            c = d.contact[i]
            g1, g2 = int(c.geom[0]), int(c.geom[1])
            if float(c.dist) > 0.0:
                continue
            if g1 == self._obj_geom and self._hand_geom[g2]:
                touching.add(g2)
            elif g2 == self._obj_geom and self._hand_geom[g1]:
                touching.add(g1)
        return len(touching)

    # ------------------------------------------------------------------ read-outs
    @property
    def time(self) -> float:
        """Simulated time, s."""
        return float(self.data.time)

    @property
    def pressures(self) -> FloatArray:
        """Actuator pressures (6,), kPa: the regulated (measured) ones (a copy)."""
        p = self.regulator.pressure if self.regulated else self._p_ideal
        return np.array(p)

    @property
    def references(self) -> FloatArray:
        """Pressure references (6,), kPa (a copy)."""
        return np.array(self.regulator.reference)

    def joint_angles(self) -> FloatArray:
        """Joint angles ``s`` (15,), deg, order ``JOINT_NAMES`` (flexion positive)."""
        out: FloatArray = np.degrees(self.data.qpos[self._iq])
        return out

    def abduction_angles(self) -> FloatArray:
        """Passive abduction angles (4,), deg (index, middle, ring, little)."""
        out: FloatArray = np.degrees(self.data.qpos[self._iq_abd])
        return out

    def actuator_angles(self) -> FloatArray:
        """Actuator bending angles ``q`` (6,), deg (eq. 1 on :meth:`joint_angles`)."""
        return actuators_from_joints(self.joint_angles())


def hold_test(
    schedule: Schedule,
    obj: ObjectSpec,
    placement: Sequence[float] | None = None,
    hold_s: float = 10.0,
    *,
    mount: str = "horizontal",
    release_after: float = 0.5,
    tolerance: float = 0.015,
    params: PneumaticHandParams | None = None,
    regulator: RegulatorParams | None = None,
) -> HoldResult:
    """Grasp a presented object with a staged schedule and check that it stays for ``hold_s``.

    The object is presented at ``placement`` (palm frame), the schedule runs from time 0, the
    presenter lets go ``release_after`` s after the last stage started, and the object's
    position in the palm frame is followed for ``hold_s`` (the test stops early once the object
    is more than 5 ``tolerance`` away: it has dropped).

    Parameters
    ----------
    schedule : Schedule
    obj : ObjectSpec
        A free object (``fixed=False``, with its mass).
    placement : (3,) sequence, optional
        Its centre in the palm frame, m (default ``obj.position``).
    hold_s : float
        Hold time, s (10 s in §4.3).
    mount : {"horizontal", "vertical"}
    release_after : float
        s after the last stage started.
    tolerance : float
        Largest distance from the release position for the object to count as held, m.
    params, regulator : optional
        Hand and regulator parameters.

    Returns
    -------
    HoldResult

    Raises
    ------
    DataError
        A fixed object, or non-positive times or tolerance.
    """
    if obj.fixed:
        raise DataError(
            f"hold_test: object {obj.name!r} is fixed; expected a free object "
            "(ObjectSpec(..., fixed=False, mass=...)) that the presenter can let go"
        )
    hold_s = check_float("hold_s", hold_s, positive=True)
    release_after = check_float("release_after", release_after, nonnegative=True)
    tolerance = check_float("tolerance", tolerance, positive=True)
    sim = PneumaticHandSim(obj, mount, placement, params, regulator)
    t_rel = schedule.t_end + release_after
    sim.run_schedule(schedule, t_rel, release_at=None)
    sim.release_object()
    x0 = sim.object_position()
    n = sim.steps(hold_s)
    d_max = 0.0
    time_held = hold_s
    dist = 0.0
    for k in range(n):
        sim.step()
        dist = float(np.linalg.norm(sim.object_position() - x0))
        if dist > d_max:
            d_max = dist
        if dist > tolerance and time_held == hold_s:
            time_held = k * TIMESTEP
        if dist > 5.0 * tolerance:
            break
    return HoldResult(
        held=time_held == hold_s,
        time_held=time_held,
        max_displacement=d_max,
        final_displacement=dist,
        contacts=sim.object_contacts(),
        release_time=t_rel,
        release_position=x0,
    )
