"""The SoftHand's DC motor, encoder and current sensor (seed 004 §II, §V).

A 6 W Maxon RE-max21-class DC motor with an 84:1 gearbox drives the tendon; a 12-bit magnetic
encoder (0.0875 deg) reads the gearbox output, and a Hall-effect current sensor (ACS714 class)
reads the motor current. All that a controller of the real hand can know comes from these two
sensors, so they are modelled with their resolution and noise:

* current loop: a high-bandwidth regulator (seed 004 Fig. 1) tracks the reference within one
  period, so the motor current equals the reference clamped to ``+-i_max``; the output torque is
  ``gear_ratio * K_t * I`` (the efficiency of the gearbox is lumped into the friction terms of the
  simulator);
* current sensor: additive Gaussian noise ``current_noise`` (A rms, ACS714: about 21 mV noise at
  185 mV/A) and quantisation ``current_lsb`` (A, a 12-bit 3.3 V ADC over the 185 mV/A output);
* encoder: output angle quantised to ``2 pi / 2^bits`` (12 bits: 0.0879 deg, the seed's
  0.0875 deg); the motor-side angle is ``gear_ratio`` times it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from handsdvi.errors import DataError

__all__ = ["MotorParams", "SensorModel"]


@dataclass(frozen=True)
class MotorParams:
    """DC motor and gearbox (motor side unless stated).

    Parameters
    ----------
    K_t : float
        Torque constant (N m/A).
    gear_ratio : float
        Gearbox reduction N (output angle = motor angle / N).
    i_max : float
        Current limit (A). ``gear_ratio * K_t * i_max`` is the maximal output torque (about
        2 N m, the seed's holding torque).
    """

    K_t: float = 0.0115
    gear_ratio: float = 84.0
    i_max: float = 2.0

    def __post_init__(self) -> None:
        for name in ("K_t", "gear_ratio", "i_max"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
                raise DataError(f"{name}: expected a positive finite number, got {v!r}")

    @property
    def max_output_torque(self) -> float:
        """Maximal torque at the gearbox output (N m)."""
        return self.gear_ratio * self.K_t * self.i_max


@dataclass(frozen=True)
class SensorModel:
    """Encoder and current-sensor resolution and noise.

    Parameters
    ----------
    encoder_bits : int
        Encoder resolution on the gearbox output (counts per turn = 2^bits).
    current_noise : float
        Current sensor noise (A rms).
    current_lsb : float
        Current quantisation step (A).
    seed : int
        Seed of the noise generator (reproducible runs).
    """

    encoder_bits: int = 12
    current_noise: float = 0.02
    current_lsb: float = 3.3 / 4096 / 0.185
    seed: int = 0

    def __post_init__(self) -> None:
        if not (isinstance(self.encoder_bits, int) and 4 <= self.encoder_bits <= 32):
            raise DataError(f"encoder_bits: expected an integer in 4..32, got {self.encoder_bits}")
        for name in ("current_noise", "current_lsb"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise DataError(f"{name}: expected a non-negative finite number, got {v!r}")

    @property
    def encoder_resolution(self) -> float:
        """Output angle per encoder count (rad)."""
        return 2.0 * math.pi / float(2**self.encoder_bits)

    def rng(self) -> np.random.Generator:
        """A fresh noise generator."""
        return np.random.default_rng(self.seed)
