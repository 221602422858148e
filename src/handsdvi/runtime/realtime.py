"""Preparing a process for its fixed-rate loop (issue 7, item 1).

A 1 kHz loop in Python misses its deadlines for two reasons its own code cannot remove: the
scheduler gives the core to another thread (on a two-core machine two stations and their
Zenoh threads share two cores), and the garbage collector stops the interpreter to walk the
whole heap (MuJoCo models, NumPy arrays, the Zenoh session: a full collection takes
milliseconds). :func:`prepare_realtime` takes care of both before the loop starts:

* ``gc.collect()`` then ``gc.freeze()``: every object that exists at start-up moves to the
  permanent generation, so that collections during the loop only walk what the loop itself
  allocates (a few floats and tuples per period);
* ``SCHED_FIFO`` at ``priority`` for the calling thread (the loop's thread), so that a
  runnable loop preempts every normal thread. The loop sleeps most of each period, so the
  others still run; Linux also keeps 5 % of each second for normal threads
  (``sched_rt_runtime_us``).

The threads that carry the messages matter as much: a datagram waits in Zenoh's receive
thread until that thread gets a core. :func:`set_fifo` called *before* the Zenoh session opens
gives its threads (they inherit the policy of the thread that creates them) ``SCHED_FIFO`` one
step below the loop's priority: they preempt normal work but never the loop.

Both need ``CAP_SYS_NICE`` (root, or ``ulimit -r`` / ``rtprio`` in ``limits.conf``); without
it the loop runs at the normal policy and the report says why. Measured (two stations on
two cores with other work running, 20 s each): deadline misses 2-9.5 % at the normal policy,
0.05-0.35 % with ``SCHED_FIFO``.
"""

from __future__ import annotations

import gc
import os
from typing import Any

from handsdvi.errors import DataError

__all__ = ["prepare_realtime", "set_fifo"]


def _check_priority(priority: int) -> None:
    if not (isinstance(priority, int) and 1 <= priority <= 99):
        raise DataError(f"priority: expected an integer in 1-99 (SCHED_FIFO), got {priority!r}")


def set_fifo(priority: int) -> str | None:
    """Put the calling thread (and the threads it creates from now on) on ``SCHED_FIFO``.

    Returns
    -------
    str or None
        None on success, else why not (and how to allow it).

    Raises
    ------
    DataError
        A priority outside 1-99.
    """
    _check_priority(priority)
    setter = getattr(os, "sched_setscheduler", None)
    if setter is None:
        return "this platform has no sched_setscheduler"
    try:
        setter(0, os.SCHED_FIFO, os.sched_param(priority))
    except OSError as e:
        return (
            f"SCHED_FIFO refused ({e.strerror}): run as root or grant rtprio "
            "(ulimit -r, /etc/security/limits.conf)"
        )
    return None


def prepare_realtime(priority: int | None = 50) -> dict[str, Any]:
    """Freeze the heap and ask for real-time scheduling of the loop (module docstring).

    Parameters
    ----------
    priority : int, optional
        ``SCHED_FIFO`` priority (1-99) of the calling thread; ``None`` keeps the normal
        policy (the heap is still frozen).

    Returns
    -------
    dict
        ``policy`` ("fifo" or "normal"), ``priority`` (or None), ``frozen`` (objects moved to
        the permanent generation), ``note`` (why the normal policy, when asked for fifo).

    Raises
    ------
    DataError
        A priority outside 1-99.
    """
    if priority is not None:
        _check_priority(priority)
    gc.collect()
    gc.freeze()
    out: dict[str, Any] = {"policy": "normal", "priority": None, "frozen": gc.get_freeze_count()}
    if priority is None:
        return out
    note = set_fifo(priority)
    if note is not None:
        out["note"] = note
        return out
    out["policy"], out["priority"] = "fifo", priority
    return out
