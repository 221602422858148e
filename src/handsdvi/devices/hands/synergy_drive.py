"""An imported hand's synergy coordinates: the human's synergies, inherited through ``auto``.

The robot synergies are those of :class:`~handsdvi.mapping.auto.SynergyMapping` (seed 003
eq. 5-10 applied to human postures mapped onto the robot; seed 001 §1.2): with ``z`` the first
``k`` coordinates of the paradigmatic hand's postural synergies, the robot's actuators go to
``a = clip(mu_r + S_r z)``. A :class:`~handsdvi.devices.base.Slave` takes normalised
coordinates ``u`` in [0, 1]; :class:`HandSynergies` fixes the affine map ``z = lo + u (hi - lo)``
per coordinate:

* coordinate 1, the closure: ``lo`` and ``hi`` are ``z_1`` of the power grasp's pre-shape and
  squeeze (:func:`~handsdvi.kinematics.grasp_postures.primitive_posture` at closure
  ``preshape`` = -0.5 and ``squeeze`` = 1.4, the grasp suite's closing motion), so that 0 is an
  open hand and 1 a grasp closed past the object (the servos then press on it, as the
  SoftHand's motor closes past its contacts);
* coordinates 2..k: plus and minus two standard deviations of that human synergy over the
  postures it was fitted on (0.5 the mean); oriented so that the precision grasp lies above the
  power grasp (the convention :meth:`HandSynergies.orient_sign` states).

The other human coordinates stay at their value on the power closing path. The actuation
Jacobian ``E = d a / d u = S_r diag(hi - lo)`` (ignoring the clip) carries joint efforts into
synergy space (``z = E^T tau_a``, the conjugate of the motion).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from handsdvi.devices.hands.planner import ClosingMotion
from handsdvi.errors import DataError, ModelError
from handsdvi.kinematics.grasp_postures import primitive_posture
from handsdvi.kinematics.paradigmatic import ParadigmaticHand

__all__ = ["PRESHAPE", "SQUEEZE", "HandSynergies"]

FloatArray = NDArray[np.float64]

PRESHAPE = -0.5
"""Human closure of coordinate 1 at 0 (the reach-to-grasp's opened aperture)."""
SQUEEZE = 1.4
"""Human closure of coordinate 1 at 1 (past the grasp posture: a squeeze)."""


class HandSynergies:
    """Normalised synergy coordinates of an imported hand (module docstring).

    Parameters
    ----------
    hand : ImportedHand
        A hand with a human finger for each of its fingers (its hand file names them).
    k : int
        Number of coordinates (1..4).
    base : str
        The mapping that carries the human postures onto the robot for the fit.

    Raises
    ------
    ModelError
        The hand's fingers have no human correspondence.
    DataError
        ``k`` out of range.
    """

    def __init__(self, hand: Any, k: int = 1, base: str = "joint") -> None:
        from handsdvi.mapping import ActuatedHand, HandPair
        from handsdvi.mapping.auto import SynergyMapping

        if isinstance(k, bool) or int(k) != k or not 1 <= k <= 4:
            raise DataError(f"synergies: expected 1..4 coordinates, got {k!r}")
        self.k = int(k)
        self.hand = hand
        robot = ActuatedHand(hand)
        self.mapping = SynergyMapping(HandPair(robot), base=base, n_synergies=self.k)
        self.lower, self.upper = robot.lower, robot.upper
        human = self.mapping.human
        lim = ParadigmaticHand().limits

        def z_of(closure: float, precision: float = 0.0) -> FloatArray:
            q = np.clip(primitive_posture(closure, precision), lim[:, 0], lim[:, 1])
            return np.asarray(human.project(q), dtype=np.float64)

        z_open, z_closed = z_of(PRESHAPE), z_of(SQUEEZE)
        self.lo = np.empty(self.k)
        self.hi = np.empty(self.k)
        self.lo[0], self.hi[0] = z_open[0], z_closed[0]
        if abs(self.hi[0] - self.lo[0]) < 1e-9:
            raise ModelError(f"hand {hand.name!r}: the first human synergy does not close it")
        std = np.sqrt(np.asarray(human.variances, dtype=np.float64))
        sign = self.orient_sign(z_of(1.0, 1.0) - z_of(1.0, 0.0))
        for i in range(1, self.k):
            self.lo[i], self.hi[i] = -2.0 * sign[i] * std[i], 2.0 * sign[i] * std[i]
        self.E: FloatArray = np.ascontiguousarray(self.mapping.S_r * (self.hi - self.lo))
        self.mean = np.asarray(self.mapping.mean_r, dtype=np.float64)
        self.base: FloatArray = self.mean + self.mapping.S_r @ self.lo  # the actuation at u = 0
        self._pinv = np.linalg.pinv(self.E)
        self._a = np.empty(self.E.shape[0])
        self.names = ("closure", "precision", "synergy_3", "synergy_4")[: self.k]

    @staticmethod
    def orient_sign(precision_minus_power: FloatArray) -> FloatArray:
        """+1 or -1 per coordinate: the sign that puts the precision grasp above the power one."""
        return np.where(precision_minus_power >= 0.0, 1.0, -1.0)

    def actuators(self, u: FloatArray, out: FloatArray) -> FloatArray:
        """Actuator targets ``clip(mu_r + S_r lo + E u)`` for coordinates ``u`` (k,), in ``out``."""
        np.dot(self.E, u, out=out)
        out += self.base
        np.maximum(out, self.lower, out=out)  # ufuncs: np.clip's wrapper costs microseconds
        np.minimum(out, self.upper, out=out)
        return out

    def coordinates(self, a: FloatArray, out: FloatArray) -> FloatArray:
        """The coordinates (k,) whose actuation is nearest ``a`` (least squares), in ``out``."""
        np.subtract(a, self.base, out=self._a)
        np.dot(self._pinv, self._a, out=out)
        return out

    def closing_motion(self, n: int = 101, rest: float = 0.5) -> ClosingMotion:
        """The grasp planner's closing motion along coordinate 1.

        ``A`` (n, n_a): actuator postures from coordinate 1 at 0 to 1, the others at ``rest``;
        ``c`` (n,): their closures.
        """
        c = np.linspace(0.0, 1.0, n)
        A = np.empty((n, self.E.shape[0]))
        u = np.full(self.k, rest)
        for i, ci in enumerate(c):
            u[0] = ci
            self.actuators(u, A[i])
        return ClosingMotion(A, c)
