"""Device adapters: the only place that knows hardware (masters, slaves, their backends)."""

from __future__ import annotations

from handsdvi.devices.base import InnerLoop, Master, Slave

__all__ = ["InnerLoop", "Master", "Slave"]
