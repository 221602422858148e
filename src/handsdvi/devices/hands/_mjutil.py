"""Small helpers over a compiled ``mujoco.MjModel`` (names, lookups, the body tree)."""

from __future__ import annotations

from typing import Any

__all__ = ["ancestors", "lookup", "names", "subtree"]


def names(model: Any, mj: Any, obj: Any, count: int) -> list[str]:
    """Names of the ``count`` objects of type ``obj`` ("" where unnamed)."""
    return [mj.mj_id2name(model, obj, i) or "" for i in range(count)]


def lookup(model: Any, mj: Any, obj: Any, name: str) -> int:
    """Id of the object ``name`` of type ``obj``, or -1."""
    return int(mj.mj_name2id(model, obj, name))


def ancestors(model: Any, b: int) -> list[int]:
    """``b`` and its ancestors up to (not including) the world body, ``b`` first."""
    out = []
    while b > 0:
        out.append(b)
        b = int(model.body_parentid[b])
    return out


def subtree(model: Any, root: int) -> set[int]:
    """``root`` and every body below it (bodies are numbered parents first)."""
    out = {root}
    for b in range(root + 1, model.nbody):
        if int(model.body_parentid[b]) in out:
            out.add(b)
    return out
