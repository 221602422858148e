"""Force laws of the synergy port: the synergy force ``z`` rendered to the operator.

Each law maps the master's synergy pose ``sigma_m`` (the basis' ``k``), its normalised
coordinates ``u_m``, the slave's measured coordinates ``u_s`` and its interaction ``z_int``
(each the slave's ``k_s`` values, :meth:`Calibration.normalise`; for the SoftHand ``k_s = 1``:
the closure and the motor torque ``tau_int``) to ``z`` (k,); the port then renders
``F = S_x^-T z`` (seed 001 eq. 7). A law is a subclass of :class:`ForceLaw` with a ``name``:
defining the class registers it (:func:`make_law`, the CLI's ``--law``), so a new law needs no
change outside its own module.

* ``brygo`` (seed 001 eq. 6-9; seed 002 eq. 5): ``z = [-k tau_int, 0, ..., 0]``; a slave of
  ``k_s`` coordinates gives ``z_i = -k z_int,i`` for its ``i <= k_s``. ``F`` then
  has a fixed direction, the first column of ``S_x^-T``, whatever the hand's closure (the
  shortcoming seed 002 §II-B1 points out). The sign: seed 001 writes ``z_1 = tau_int``, the
  grasping effort along the first synergy; ``F`` here is the force the device applies *on* the
  operator's fingertips, its reaction, so that a squeezing slave (``tau_int > 0``) resists the
  operator's closing (``sigma_1`` grows on closing) like the impedance law does.
* ``impedance`` (seed 002 eq. 6-8): ``z = z_int + z_pos`` with the hand-pose tracking term
  ``z_pos = k_v (sigma_s - sigma_m)``, ``sigma_s = db[u_s]``, and the interaction term
  ``z_int = k_int tau_int (sigma_v - sigma_m) / |sigma_v - sigma_m|``,
  ``sigma_v = db[u_m - c]``: a pose slightly more open than the master's, so that ``z_int``
  opposes closure whatever the closure. A slave of ``k_s > 1`` coordinates: ``sigma_s`` is
  :meth:`Calibration.pose` of ``u_s``, and each further ``z_int,i`` pushes against its own
  coordinate, ``-k_int z_int,i e_i``.

``z`` is written into a preallocated buffer: no allocation on the hot path.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from handsdvi._checks import check_float
from handsdvi.errors import DataError
from handsdvi.synergy.calibration import Calibration

__all__ = ["BrygoLaw", "ForceLaw", "ImpedanceLaw", "law_names", "make_law"]

FloatArray = NDArray[np.float64]
_REGISTRY: dict[str, type[ForceLaw]] = {}


class ForceLaw(ABC):
    """A synergy-space force law; subclasses with a ``name`` register themselves."""

    name: ClassVar[str] = ""

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if cls.name:
            _REGISTRY[cls.name] = cls

    def __init__(self, calibration: Calibration) -> None:
        self.calibration = calibration
        self.k = calibration.basis.n_components

    @abstractmethod
    def z(
        self,
        sigma_m: FloatArray,
        u_m: FloatArray,
        u_s: FloatArray,
        z_int: FloatArray,
        out: FloatArray,
    ) -> FloatArray:
        """Write the synergy force (k,) into ``out`` and return it (hot path).

        ``u_m``, ``u_s``, ``z_int``: the slave's ``k_s`` coordinates (``k_s <= k``).
        """


def law_names() -> tuple[str, ...]:
    """Names of the registered laws."""
    return tuple(sorted(_REGISTRY))


def make_law(name: str, calibration: Calibration, **params: float) -> ForceLaw:
    """Build the registered law ``name`` with its parameters.

    Raises
    ------
    DataError
        Unknown law name (the message lists the known ones) or bad parameters.
    """
    try:
        cls = _REGISTRY[name]
    except KeyError:
        raise DataError(f"unknown force law {name!r}; expected one of {law_names()}") from None
    return cls(calibration, **params)


class BrygoLaw(ForceLaw):
    """``z = [-k tau_int, 0, ..., 0]`` (seed 001 eq. 6-9; the sign: module docstring).

    Parameters
    ----------
    calibration : Calibration
    gain : float
        ``k`` (N per N m of motor-side interaction torque, per unit ``z``).
    """

    name = "brygo"

    def __init__(self, calibration: Calibration, gain: float = 100.0) -> None:
        super().__init__(calibration)
        self.gain = check_float("gain", gain, nonnegative=True)

    def z(
        self,
        sigma_m: FloatArray,
        u_m: FloatArray,
        u_s: FloatArray,
        z_int: FloatArray,
        out: FloatArray,
    ) -> FloatArray:
        """Only the slave's synergies carry the interaction (the first, for the SoftHand)."""
        out.fill(0.0)
        np.multiply(z_int, -self.gain, out=out[: z_int.size])
        return out


class ImpedanceLaw(ForceLaw):
    """``z = z_int + z_pos`` (seed 002 eq. 6-8).

    Parameters
    ----------
    calibration : Calibration
        Provides the setpoint database.
    k_v : float
        Virtual stiffness of hand-pose tracking (N/m per unit of ``sigma``, i.e. N/m).
    k_int : float
        Gain of the interaction term (N per N m of motor-side torque).
    c : float
        Closure offset of the virtual open pose (seed 002: ``0 < c``, small).
    """

    name = "impedance"

    def __init__(
        self, calibration: Calibration, k_v: float = 50.0, k_int: float = 100.0, c: float = 0.05
    ) -> None:
        super().__init__(calibration)
        self.k_v = check_float("k_v", k_v, nonnegative=True)
        self.k_int = check_float("k_int", k_int, nonnegative=True)
        self.c = check_float("c", c, positive=True)
        self._s = np.zeros(self.k)
        self._v = np.zeros(self.k)

    def z(
        self,
        sigma_m: FloatArray,
        u_m: FloatArray,
        u_s: FloatArray,
        z_int: FloatArray,
        out: FloatArray,
    ) -> FloatArray:
        """Hand-pose tracking plus the interaction pushing towards a more open pose."""
        cal, s, v = self.calibration, self._s, self._v
        cal.pose(u_s, out=s)  # the database's pose at the slave's closure (k_s = 1)
        np.subtract(s, sigma_m, out=out)
        out *= self.k_v  # z_pos
        cal.setpoint(float(u_m[0]) - self.c, out=v)
        v -= sigma_m
        norm = math.sqrt(float(np.dot(v, v)))
        tau_int = float(z_int[0])
        if norm > 1e-12 and tau_int != 0.0:
            v *= self.k_int * tau_int / norm  # z_int
            out += v
        for i in range(1, z_int.size):  # the slave's further synergies: against their own
            out[i] -= self.k_int * float(z_int[i])
        return out
