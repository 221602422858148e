"""The six pressure regulation modules of the pneumatic hand (seed 003 §4.1, Fig. 14(b)).

Each module of the paper is an electric proportional regulator (Proportion-Air MM1MBHEEN) fed
by a pump, about 80 LPM of flow: its own pressure sensor and a bang-bang controller open an
inlet valve (to the supply) or an exhaust valve (to the atmosphere) until the outlet pressure
matches the command. The abrupt switches leave a ripple of a few kPa on the actuator pressure
(Fig. 14(b)), which the paper accepts because the flow rate is large (§4.3).

Model (per channel; all six channels at once, :class:`PressureRegulator`)
-------------------------------------------------------------------------
*Chamber.* The actuator, its tube and the regulator outlet form one isothermal volume ``V``
whose gauge pressure ``P`` (kPa) fills or vents through a linearised orifice::

    inlet open     dP/dt = (P_s - P) / tau - P / tau_leak
    exhaust open   dP/dt =      - P  / tau - P / tau_leak
    both closed    dP/dt =               - P / tau_leak

The orifice's time constant comes from the rated flow: through an open inlet at ``P = 0`` the
chamber fills at ``dP/dt = P_atm Q / V`` (``Q`` the free flow at standard conditions), which
the linear law reproduces with ``tau = V P_s / (P_atm Q)``. Defaults (:class:`RegulatorParams`,
chosen, plausible for the platform): ``Q = 80`` LPM (the paper's flow rate), supply
``P_s = 120`` kPa (a small diaphragm pump; above the 80 kPa working range), ``V = 60`` mL (a
finger actuator of about 35 mL plus 1.5 m of 4 mm tube and the regulator's outlet), which give
``tau = 53`` ms: 0 to 80 kPa in 58 ms with the inlet held open. A small leak (fittings, the
regulator's bleed; ``tau_leak = 3`` s, chosen) drains a closed chamber.

*Valve logic.* The regulator's controller samples at ``1/dt`` (1 kHz) and is bang-bang with a
deadband ``db`` (1.5 kPa) and hysteresis: with both valves closed it opens the inlet when the
error ``e = P_ref - P`` exceeds ``+db`` and the exhaust when it falls below ``-db``; an open
valve closes when the error changes sign. Between samples the valve states are constant and the
chamber law is integrated exactly (an exponential step). A valve acts ``valve_delay`` after its
command (default 0: within the sample).

The ripple. A valve pulse overshoots its target by the filling rate times the sample period;
the leak then drains the closed chamber to ``P_ref - db``, the inlet opens again, and the
pressure saw-tooths about the reference: with the defaults 1.7-3.0 kPa peak to peak from 5 to
80 kPa, 1-14 refills a second, the mean 0.1-0.7 kPa below the reference, and a step from
0 kPa inside its ripple band within 60 ms (tests/devices/test_pneumatic_sim.py measures them).
This is what §4.3 says of Fig. 14(b): fluctuations from the abrupt switches, and grasps
"without obvious vibrations". With a valve delay of one sample (1 ms) the overshoot exceeds
the deadband, the exhaust answers the inlet and the valves chatter in a limit cycle at
30-110 Hz (3-4.5 kPa peak to peak); that buzz shakes the soft fingers and walks a ping-pong
ball out of the simulated tripod grasp within seconds for about half of the placements that
hold without it (:mod:`handsdvi.devices.pneumatic.mujoco.sim`), hence the default of no delay.

The chamber is not coupled to the actuator's motion (the volume change of a bending actuator
is left out) and the sensor is ideal: ``pressure`` is the chamber's pressure.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handsdvi._checks import check_float
from handsdvi.devices.pneumatic.actuation import P_MAX
from handsdvi.devices.pneumatic.kinematics import N_ACTUATORS
from handsdvi.errors import DataError

__all__ = ["P_ATM", "PressureRegulator", "RegulatorParams"]

FloatArray = NDArray[np.float64]

P_ATM = 101.325
"""Atmospheric pressure (kPa): converts a free (standard) flow into a filling rate."""

_HOLD, _FILL, _VENT = 0, 1, 2


@dataclass(frozen=True)
class RegulatorParams:
    """Parameters of one pressure regulation module (a frozen value, validated).

    Parameters
    ----------
    supply : float
        Supply (pump) gauge pressure ``P_s``, kPa; above :data:`P_MAX`.
    flow_lpm : float
        Rated free flow ``Q`` of an open valve, L/min at standard conditions.
    volume_ml : float
        Chamber volume ``V`` (actuator, tube, regulator outlet), mL.
    deadband : float
        Half width ``db`` of the bang-bang deadband, kPa.
    valve_delay : float
        Response time of the valves, s (a whole number of ``dt``; 0 for none).
    leak_tau : float
        Time constant of the leak of a closed chamber, s (``inf`` for none).
    dt : float
        Sample period of the regulator's controller and of :meth:`PressureRegulator.step`, s.

    Raises
    ------
    DataError
        A non-finite or non-positive value, a supply not above ``P_MAX``, or a valve delay
        that is not a whole number of steps.
    """

    supply: float = 120.0
    flow_lpm: float = 80.0
    volume_ml: float = 60.0
    deadband: float = 1.5
    valve_delay: float = 0.0
    leak_tau: float = 3.0
    dt: float = 0.001

    def __post_init__(self) -> None:
        for key in ("supply", "flow_lpm", "volume_ml", "deadband", "dt"):
            object.__setattr__(self, key, check_float(key, getattr(self, key), positive=True))
        object.__setattr__(
            self, "valve_delay", check_float("valve_delay", self.valve_delay, nonnegative=True)
        )
        leak = float(self.leak_tau)
        if not (leak > 0):  # inf is allowed (no leak), NaN is not
            raise DataError(f"leak_tau: expected a value > 0 (s, inf for none), got {leak}")
        object.__setattr__(self, "leak_tau", leak)
        if self.supply <= P_MAX:
            raise DataError(
                f"supply: expected a supply above the {P_MAX:.0f} kPa working range, got "
                f"{self.supply} kPa"
            )
        n = self.valve_delay / self.dt
        if abs(n - round(n)) > 1e-9:
            raise DataError(
                f"valve_delay: expected a whole number of steps of dt = {self.dt} s, got "
                f"{self.valve_delay} s"
            )

    @property
    def tau(self) -> float:
        """Orifice time constant ``tau = V P_s / (P_atm Q)``, s (53 ms by default)."""
        q = self.flow_lpm / 60000.0  # m^3/s
        return (self.volume_ml * 1e-6) * self.supply / (P_ATM * q)

    @property
    def delay_steps(self) -> int:
        """The valve delay in controller steps."""
        return round(self.valve_delay / self.dt)


class PressureRegulator:
    """``n`` pressure regulation modules (the hand's six by default), stepped together.

    Parameters
    ----------
    params : RegulatorParams, optional
        The same parameters for every channel (defaults when None).
    n : int
        Number of channels (6: one per actuator, order
        :data:`~handsdvi.devices.pneumatic.kinematics.ACTUATOR_NAMES`).
    p0 : array_like, shape (n,), optional
        Initial pressures, kPa (0: vented).

    Notes
    -----
    :meth:`set_reference` validates (the boundary); :meth:`step` allocates nothing: the state
    lives in preallocated arrays and every operation writes into them. ``pressure`` is a
    read-only view of the state (it changes with each step; copy it to keep it).
    """

    def __init__(
        self, params: RegulatorParams | None = None, n: int = N_ACTUATORS, p0: ArrayLike = 0.0
    ) -> None:
        self.params = RegulatorParams() if params is None else params
        if not (isinstance(n, int) and n >= 1):
            raise DataError(f"n: expected a number of channels >= 1, got {n!r}")
        self.n = n
        p = self.params
        tau, leak, dt = p.tau, p.leak_tau, p.dt
        a_open = 1.0 / tau + 1.0 / leak
        a_hold = 1.0 / leak
        # per valve state (hold, fill, vent): decay factor and asymptote of the exact step
        self._decay = np.array(
            [math.exp(-a_hold * dt), math.exp(-a_open * dt), math.exp(-a_open * dt)]
        )
        self._p_inf = np.array([0.0, (p.supply / tau) / a_open, 0.0])
        self._db = p.deadband
        self._nd = p.delay_steps
        self._p = np.zeros(n)
        self._ref = np.zeros(n)
        self._cmd = np.zeros(n, dtype=np.intp)
        self._line = np.zeros((max(self._nd, 1), n), dtype=np.intp)
        self._k = 0
        # work buffers
        self._e = np.empty(n)
        self._b1 = np.empty(n, dtype=bool)
        self._b2 = np.empty(n, dtype=bool)
        self._applied = np.empty(n, dtype=np.intp)
        self._dec = np.empty(n)
        self._pinf = np.empty(n)
        self._view = self._p.view()
        self._view.setflags(write=False)
        self._ref_view = self._ref.view()
        self._ref_view.setflags(write=False)
        self.reset(p0)

    def reset(self, p0: ArrayLike = 0.0) -> None:
        """Valves closed, references and pressures to ``p0`` (kPa, scalar or (n,))."""
        p = np.broadcast_to(np.asarray(p0, dtype=float), (self.n,))
        self._check("p0", p)
        self._p[:] = p
        self._ref[:] = p
        self._cmd[:] = _HOLD
        self._line[:] = _HOLD
        self._k = 0

    def _check(self, name: str, ref: NDArray[np.float64]) -> None:
        # comparisons on Python floats: NaN fails both, no temporaries
        for i in range(self.n):
            v = float(ref[i])
            if not (0.0 <= v <= P_MAX):
                raise DataError(
                    f"{name}: channel {i} at {v} kPa; expected finite pressures in "
                    f"0..{P_MAX:.0f} kPa (the regulators' range), got {ref.tolist()}"
                )

    def set_reference(self, p_ref: ArrayLike) -> None:
        """Command the pressures ``p_ref`` (n,) (kPa) from the next step on.

        Raises
        ------
        DataError
            Wrong shape, or a value outside ``0..P_MAX`` (80 kPa) or non-finite.
        """
        a = p_ref if isinstance(p_ref, np.ndarray) else np.asarray(p_ref, dtype=float)
        if a.shape != (self.n,):
            raise DataError(f"p_ref: expected shape ({self.n},) in kPa, got {a.shape}")
        self._check("p_ref", a)
        self._ref[:] = a

    @property
    def reference(self) -> FloatArray:
        """The commanded pressures (n,), kPa (read-only view)."""
        return self._ref_view

    @property
    def pressure(self) -> FloatArray:
        """The chamber (measured) pressures (n,), kPa (read-only view of the state)."""
        return self._view

    @property
    def valves(self) -> NDArray[np.intp]:
        """The controller's valve commands (n,): 0 both closed, 1 inlet open, 2 exhaust open."""
        return self._cmd.copy()

    def step(self) -> FloatArray:
        """Advance every channel by ``dt``; return the pressures (n,) (kPa, read-only view)."""
        e, b1, b2, cmd = self._e, self._b1, self._b2, self._cmd
        np.subtract(self._ref, self._p, out=e)
        # an open inlet closes once e <= 0, an open exhaust once e >= 0
        np.less_equal(e, 0.0, out=b1)
        np.equal(cmd, _FILL, out=b2)
        np.logical_and(b1, b2, out=b1)
        np.copyto(cmd, _HOLD, where=b1)
        np.greater_equal(e, 0.0, out=b1)
        np.equal(cmd, _VENT, out=b2)
        np.logical_and(b1, b2, out=b1)
        np.copyto(cmd, _HOLD, where=b1)
        # both closed: open one when the error leaves the deadband
        np.equal(cmd, _HOLD, out=b2)
        np.greater(e, self._db, out=b1)
        np.logical_and(b1, b2, out=b1)
        np.copyto(cmd, _FILL, where=b1)
        np.less(e, -self._db, out=b1)
        np.logical_and(b1, b2, out=b1)
        np.copyto(cmd, _VENT, where=b1)
        # the valves act valve_delay later
        if self._nd:
            row = self._line[self._k]
            self._applied[:] = row
            row[:] = cmd
            self._k = (self._k + 1) % self._nd
        else:
            self._applied[:] = cmd
        np.take(self._decay, self._applied, out=self._dec)
        np.take(self._p_inf, self._applied, out=self._pinf)
        p = self._p
        np.subtract(p, self._pinf, out=p)
        np.multiply(p, self._dec, out=p)
        np.add(p, self._pinf, out=p)
        return self._view
