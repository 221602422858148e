"""Devices by name: the one place above which no concrete device class is named (DESIGN.md).

A session chooses its master and its slave by name (``--master hglove``, ``--hand softhand``);
:func:`make_master` and :func:`make_slave` build them. A new device registers a factory here
(:func:`register_master`, :func:`register_slave`) and nothing above the device line changes.
Factories import their device when called, so that naming one imports no simulator.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from handsdvi.devices.base import Master, Slave
from handsdvi.errors import DataError

__all__ = [
    "MASTERS",
    "SLAVES",
    "check_master",
    "check_slave",
    "make_master",
    "make_slave",
    "master_names",
    "register_master",
    "register_slave",
    "slave_names",
]

_MASTERS: dict[str, Callable[..., Master]] = {}
_SLAVES: dict[str, Callable[..., Slave]] = {}


def register_master(name: str, factory: Callable[..., Master]) -> None:
    """Make ``factory(dt=...)`` the master called ``name``."""
    _MASTERS[name] = factory


def register_slave(name: str, factory: Callable[..., Slave]) -> None:
    """Make ``factory(**options)`` the slave called ``name``."""
    _SLAVES[name] = factory


def master_names() -> tuple[str, ...]:
    """The registered masters, in registration order."""
    return tuple(_MASTERS)


def slave_names() -> tuple[str, ...]:
    """The registered slaves, in registration order."""
    return tuple(_SLAVES)


def _factory(table: dict[str, Callable[..., Any]], what: str, name: str) -> Callable[..., Any]:
    try:
        return table[name]
    except KeyError:
        raise DataError(f"{what}: expected one of {tuple(table)}, got {name!r}") from None


def make_master(name: str, dt: float = 1e-3) -> Master:
    """The master called ``name``; ``dt`` is its control period (s).

    ``KIND:ARG`` passes ``ARG`` to the factory of ``KIND`` as ``source`` (``glove:FILE``: a
    data glove replaying the West & Hogan recording FILE, its first subject, object and trial).

    Raises
    ------
    DataError
        Unknown name (the message lists the known ones).
    """
    kind, _, arg = name.partition(":")  # "glove:FILE": a kind and its argument
    if arg:
        master: Master = _factory(_MASTERS, "master", kind)(dt=dt, source=arg)
    else:
        master = _factory(_MASTERS, "master", name)(dt=dt)
    return master


def make_slave(name: str, **options: Any) -> Slave:
    """The slave called ``name``, built with its factory's ``options``.

    A name that is not registered but names an imported hand (a built-in or shared hand of
    :func:`~handsdvi.devices.hands.hand_names`, or a URDF/MJCF path) is that hand as an
    :class:`~handsdvi.devices.hands.slave.ImportedHandSlave` (``obj``, ``k``).

    Raises
    ------
    DataError
        Unknown name (the message lists the known ones).
    """
    if name not in _SLAVES and _imported(name):
        from handsdvi.devices.hands.slave import make_imported_slave

        return make_imported_slave(name, **options)
    slave: Slave = _factory(_SLAVES, "hand", name)(**options)
    return slave


def check_slave(name: str, option: str = "--hand") -> None:
    """Raise :class:`DataError` unless ``name`` is a slave :func:`make_slave` can build."""
    if name in _SLAVES or _imported(name):
        return
    from handsdvi.devices.hands import hand_names

    known = ", ".join((*_SLAVES, *hand_names()))
    raise DataError(f"{option}: expected one of {known} or a URDF/MJCF path; got {name!r}")


def check_master(name: str, option: str = "--master") -> None:
    """Raise :class:`DataError` unless ``name`` (or its ``KIND:`` part) is a registered master."""
    kind, _, arg = name.partition(":")
    if kind not in _MASTERS or (kind == "glove" and not arg):
        known = ", ".join(n if n != "glove" else "glove:FILE" for n in _MASTERS)
        raise DataError(f"{option}: expected one of {known}; got {name!r}")


SENSING = {
    "softhand": (1, "motor current (torque observer)"),
    "pneumatic": (2, "chamber pressures, bending"),
}
"""Each registered slave's synergy count and its interaction sensing."""
IMPORTED_SENSING = (1, "joint encoders, servo efforts")
"""An imported servo hand's (its default ``k``: the first inherited synergy)."""


def slave_sensing(name: str) -> tuple[int, str]:
    """``(k, sensing)`` of the slave ``name`` as :func:`make_slave` builds it by default."""
    return SENSING.get(name, IMPORTED_SENSING)


def _imported(name: str) -> bool:
    """Whether ``name`` is an imported hand's name or a model file's path."""
    from pathlib import Path

    from handsdvi.devices.hands import hand_names

    return name in hand_names() or Path(name).suffix.lower() in (".urdf", ".xml", ".mjcf")


def _hglove(dt: float = 1e-3) -> Master:
    from handsdvi.devices.masters import HGlove

    return HGlove()


def _hexotrac(dt: float = 1e-3) -> Master:
    from handsdvi.devices.masters import HEXOTRAC, HexotracParams

    return HEXOTRAC(HexotracParams(dt=dt))


def _glove(dt: float = 1e-3, source: str = "") -> Master:
    from handsdvi.devices.masters.glove import GloveMaster

    if not source:
        raise DataError(
            "master: expected glove:FILE (a West & Hogan X_R2G_SUBJECTbyOBJECT_raw.mat or its "
            "folder), got 'glove' alone"
        )
    return GloveMaster.from_west_hogan(source, dt=dt)


def _softhand(obj: Any = None, transport: bool = False, seed: int = 0) -> Slave:
    """The simulated SoftHand with its 1 kHz motor loop and the identified model."""
    from handsdvi.devices.softhand.identification import identified_model
    from handsdvi.devices.softhand.rig import make_rig

    return make_rig(obj, identified_model(), seed=seed, transport=transport)


register_master("hglove", _hglove)
register_master("hexotrac", _hexotrac)
register_master("glove", _glove)


def _pneumatic(obj: Any = None, transport: bool = False, seed: int = 0) -> Slave:
    """The simulated pneumatic hand (seed 003) with its regulators and two synergies."""
    from handsdvi.devices.pneumatic.slave import make_pneumatic_slave

    if transport:
        raise DataError("hand 'pneumatic': the transport slide is the SoftHand's")
    return make_pneumatic_slave(obj=obj, seed=seed)


register_slave("softhand", _softhand)
register_slave("pneumatic", _pneumatic)

MASTERS = ("hglove", "hexotrac")
"""The exoskeleton masters a simulated operator wears (``glove:FILE`` replays a recording)."""
SLAVES = slave_names()
"""The slaves registered at import (``softhand``, ``pneumatic``); any imported hand's name or
model path is a slave too (:func:`make_slave`)."""
