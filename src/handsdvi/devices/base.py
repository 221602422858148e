"""The device line: the interfaces every master and slave adapter implements.

High-level code (synergy port, force laws, scenarios) talks to devices only through these
interfaces; a new hand or exoskeleton is a new adapter, and nothing above this line changes
(see docs/architecture.md).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Protocol

__all__ = ["InnerLoop", "Slave"]


class InnerLoop(Protocol):
    """A device-side position loop injected into an adapter (e.g. firmware PI + feed-forward).

    Adapters never import controllers; the host configures the loop and hands it over.
    """

    def step(self, q_ref: float, q: float, q_dot: float, current: float) -> float:
        """Return the current command (A) for one loop period from motor-side measurements."""
        ...


class Slave(ABC):
    """A robot hand seen from above the device line.

    A slave takes a normalised closure command per degree of actuation (0 open, 1 closed) and
    reports its actuator measurements; it advances by one control period per :meth:`step`.
    """

    @property
    @abstractmethod
    def n_actuators(self) -> int:
        """Number of independent actuation inputs."""

    @abstractmethod
    def command(self, closure: float) -> bool:
        """Set the closure reference in [0, 1]; returns True when the value had to be clamped."""

    @abstractmethod
    def step(self) -> None:
        """Advance the device (and its inner loop) by one control period."""
