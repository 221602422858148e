"""The optional YAML hand file: what a model file cannot say about a hand.

A hand file sits beside a URDF or MJCF (``load_hand(path, hand_file=...)``) and gives, all keys
optional::

    name: schunk_svh_right          # a display name
    joints: [j1, j2, ...]           # joint order; unlisted movable joints follow in model order
    ignore_joints: [hand_z]         # movable joints that are not part of the hand (mounts, motors)
    fingers:                        # fingertips, in stacking order (thumb first by convention)
      thumb: thtip                  #   a site or body name ...
      index: {body: fftip, human: index, offset: [0, 0, 0.01]}   # ... or a mapping
    palm: right_hand_e1             # body whose frame fingertip positions are expressed in
    limits: {j1: [0.0, 1.2]}        # joint limits, rad (m for slides); replace the model's
    couplings:                      # extra couplings, or overrides of the model's <mimic>
      - {joint: j5, leader: j4, multiplier: -1.0, offset: 0.0}
      - {joint: j7, leader: null}   # make j7 independent (drop its mimic)
    detect_couplings: true          # guess mirrored spread pairs (Barrett), see couplings.py
    min_link_mass: 0.001            # kg: floor for links without mass (MuJoCo boundmass)
    bandwidth_hz: 10.0              # position-servo bandwidth of the gain rule (load.py)
    self_collision: false           # let the hand's own geoms collide with each other

A finger mapping takes ``body`` (the fingertip is the distal end of the body's geometry, or its
origin without geometry), ``site`` (an existing site, used as it is) or ``offset`` with ``body``
(a point in the body frame, m), and ``human`` (one of thumb, index, middle, ring, little; default:
the finger's name when it is one of those). The file is validated when read: an unknown key, a
wrong type or a bad value is a :class:`~handsdvi.errors.ModelError` naming the key.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from handsdvi.devices.hands.model import HUMAN_FINGERS
from handsdvi.errors import ModelError

__all__ = ["CouplingSpec", "FingerSpec", "HandFile", "hand_file_from_dict", "read_hand_file"]

_KEYS = (
    "name",
    "joints",
    "ignore_joints",
    "fingers",
    "palm",
    "limits",
    "couplings",
    "detect_couplings",
    "min_link_mass",
    "bandwidth_hz",
    "self_collision",
)
_FINGER_KEYS = ("body", "site", "offset", "human")
_COUPLING_KEYS = ("joint", "leader", "multiplier", "offset")


@dataclass(frozen=True)
class FingerSpec:
    """One fingertip named by a hand file.

    Exactly one of ``site`` and ``body`` is set, unless ``target`` is used: a bare name that the
    loader looks up as a site first, then as a body.
    """

    name: str
    target: str | None = None
    body: str | None = None
    site: str | None = None
    offset: tuple[float, float, float] | None = None
    human: str | None = None


@dataclass(frozen=True)
class CouplingSpec:
    """One coupling from a hand file: ``q[joint] = multiplier * q[leader] + offset``.

    ``leader=None`` makes ``joint`` independent (it drops a coupling the model declares).
    """

    joint: str
    leader: str | None
    multiplier: float = 1.0
    offset: float = 0.0


@dataclass(frozen=True)
class HandFile:
    """A validated hand file (every field optional; see the module docstring)."""

    name: str | None = None
    joints: tuple[str, ...] | None = None
    ignore_joints: tuple[str, ...] = ()
    fingers: tuple[FingerSpec, ...] | None = None
    palm: str | None = None
    limits: Mapping[str, tuple[float, float]] = field(default_factory=dict)
    couplings: tuple[CouplingSpec, ...] = ()
    detect_couplings: bool = True
    min_link_mass: float | None = None
    bandwidth_hz: float = 10.0
    self_collision: bool = False
    origin: str = "hand file"


def _fail(origin: str, key: str, expected: str, got: object) -> ModelError:
    return ModelError(
        f"{origin}: `{key}` must be {expected}; received {got!r}. Fix that entry of the hand file."
    )


def _name(origin: str, key: str, v: object) -> str:
    if not isinstance(v, str) or not v:
        raise _fail(origin, key, "a non-empty name (string)", v)
    return v


def _names(origin: str, key: str, v: object) -> tuple[str, ...]:
    if not isinstance(v, list | tuple):
        raise _fail(origin, key, "a list of names", v)
    out = tuple(_name(origin, f"{key}[{i}]", x) for i, x in enumerate(v))
    dup = sorted({x for x in out if out.count(x) > 1})
    if dup:
        raise _fail(origin, key, "a list of distinct names", f"repeated {dup}")
    return out


def _number(origin: str, key: str, v: object, *, positive: bool = False) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float):
        raise _fail(origin, key, "a number", v)
    x = float(v)
    if not math.isfinite(x) or (positive and x <= 0.0):
        raise _fail(origin, key, "a finite positive number" if positive else "a finite number", v)
    return x


def _bool(origin: str, key: str, v: object) -> bool:
    if not isinstance(v, bool):
        raise _fail(origin, key, "true or false", v)
    return v


def _human(origin: str, key: str, v: object) -> str | None:
    if v is None:
        return None
    if v == "pinky":
        return "little"
    if v not in HUMAN_FINGERS:
        raise _fail(origin, key, f"one of {list(HUMAN_FINGERS)} (or null)", v)
    return str(v)


def _finger(origin: str, name: str, v: object) -> FingerSpec:
    key = f"fingers.{name}"
    default_human = name if name in HUMAN_FINGERS else ("little" if name == "pinky" else None)
    if isinstance(v, str):
        return FingerSpec(name=name, target=_name(origin, key, v), human=default_human)
    if not isinstance(v, Mapping):
        raise _fail(origin, key, "a site/body name or a mapping with `body` or `site`", v)
    unknown = sorted(set(map(str, v)) - set(_FINGER_KEYS))
    if unknown:
        raise _fail(origin, key, f"a mapping with keys from {list(_FINGER_KEYS)}", unknown)
    body = _name(origin, f"{key}.body", v["body"]) if "body" in v else None
    site = _name(origin, f"{key}.site", v["site"]) if "site" in v else None
    if (body is None) == (site is None):
        raise _fail(origin, key, "a mapping with exactly one of `body` and `site`", dict(v))
    offset: tuple[float, float, float] | None = None
    if "offset" in v:
        off = v["offset"]
        if site is not None or not isinstance(off, list | tuple) or len(off) != 3:
            raise _fail(origin, f"{key}.offset", "3 numbers (m, body frame) with `body`", off)
        ox, oy, oz = (_number(origin, f"{key}.offset", x) for x in off)
        offset = (ox, oy, oz)
    human = _human(origin, f"{key}.human", v["human"]) if "human" in v else default_human
    return FingerSpec(name=name, body=body, site=site, offset=offset, human=human)


def _coupling(origin: str, i: int, v: object) -> CouplingSpec:
    key = f"couplings[{i}]"
    if not isinstance(v, Mapping) or "joint" not in v or "leader" not in v:
        raise _fail(origin, key, "a mapping with `joint` and `leader` (null: independent)", v)
    unknown = sorted(set(map(str, v)) - set(_COUPLING_KEYS))
    if unknown:
        raise _fail(origin, key, f"a mapping with keys from {list(_COUPLING_KEYS)}", unknown)
    joint = _name(origin, f"{key}.joint", v["joint"])
    leader = None if v["leader"] is None else _name(origin, f"{key}.leader", v["leader"])
    mult = _number(origin, f"{key}.multiplier", v.get("multiplier", 1.0))
    off = _number(origin, f"{key}.offset", v.get("offset", 0.0))
    if leader == joint:
        raise _fail(origin, f"{key}.leader", "another joint than `joint`", leader)
    return CouplingSpec(joint=joint, leader=leader, multiplier=mult, offset=off)


def hand_file_from_dict(doc: Mapping[str, Any], origin: str = "hand file") -> HandFile:
    """Validate a hand file given as a mapping (e.g. parsed YAML).

    Parameters
    ----------
    doc : mapping
        The hand file's content (keys of the module docstring).
    origin : str, optional
        How messages name the file (its path).

    Returns
    -------
    HandFile
        The validated content.

    Raises
    ------
    ModelError
        An unknown key, a wrong type or a bad value (the message names the key).
    """
    if not isinstance(doc, Mapping):
        raise _fail(origin, "<top level>", "a mapping of keys to values", type(doc).__name__)
    unknown = sorted(set(map(str, doc)) - set(_KEYS))
    if unknown:
        raise ModelError(
            f"{origin}: unknown key(s) {unknown}; expected keys from {list(_KEYS)}. Check the "
            "spelling (see handsdvi.devices.hands.handfile)."
        )
    kw: dict[str, Any] = {"origin": origin}
    if doc.get("name") is not None:
        kw["name"] = _name(origin, "name", doc["name"])
    if doc.get("joints") is not None:
        kw["joints"] = _names(origin, "joints", doc["joints"])
    if doc.get("ignore_joints") is not None:
        kw["ignore_joints"] = _names(origin, "ignore_joints", doc["ignore_joints"])
    if doc.get("fingers") is not None:
        f = doc["fingers"]
        if isinstance(f, Mapping):
            items = [(str(k), v) for k, v in f.items()]
        elif isinstance(f, list | tuple):
            items = []
            for i, e in enumerate(f):
                if not isinstance(e, Mapping) or "name" not in e:
                    raise _fail(origin, f"fingers[{i}]", "a mapping with `name`", e)
                items.append(
                    (
                        _name(origin, f"fingers[{i}].name", e["name"]),
                        {k: x for k, x in e.items() if k != "name"},
                    )
                )
        else:
            raise _fail(origin, "fingers", "a mapping of finger name to fingertip", f)
        if not items:
            raise _fail(origin, "fingers", "at least one finger", f)
        names = [n for n, _ in items]
        if len(set(names)) != len(names):
            raise _fail(origin, "fingers", "distinct finger names", names)
        kw["fingers"] = tuple(_finger(origin, n, v) for n, v in items)
    if doc.get("palm") is not None:
        kw["palm"] = _name(origin, "palm", doc["palm"])
    if doc.get("limits") is not None:
        lim = doc["limits"]
        if not isinstance(lim, Mapping):
            raise _fail(origin, "limits", "a mapping of joint name to [lower, upper]", lim)
        out: dict[str, tuple[float, float]] = {}
        for j, v in lim.items():
            key = f"limits.{j}"
            if not isinstance(v, list | tuple) or len(v) != 2:
                raise _fail(origin, key, "[lower, upper] (rad, or m for slides)", v)
            lo, hi = (_number(origin, key, x) for x in v)
            if not lo < hi:
                raise _fail(origin, key, "[lower, upper] with lower < upper", v)
            out[str(j)] = (lo, hi)
        kw["limits"] = out
    if doc.get("couplings") is not None:
        c = doc["couplings"]
        if not isinstance(c, list | tuple):
            raise _fail(origin, "couplings", "a list of {joint, leader, multiplier, offset}", c)
        specs = tuple(_coupling(origin, i, v) for i, v in enumerate(c))
        joints = [s.joint for s in specs]
        dup = sorted({j for j in joints if joints.count(j) > 1})
        if dup:
            raise _fail(origin, "couplings", "at most one entry per joint", f"repeated {dup}")
        kw["couplings"] = specs
    if doc.get("detect_couplings") is not None:
        kw["detect_couplings"] = _bool(origin, "detect_couplings", doc["detect_couplings"])
    if doc.get("min_link_mass") is not None:
        kw["min_link_mass"] = _number(origin, "min_link_mass", doc["min_link_mass"], positive=True)
    if doc.get("bandwidth_hz") is not None:
        kw["bandwidth_hz"] = _number(origin, "bandwidth_hz", doc["bandwidth_hz"], positive=True)
    if doc.get("self_collision") is not None:
        kw["self_collision"] = _bool(origin, "self_collision", doc["self_collision"])
    return HandFile(**kw)


def read_hand_file(path: str | Path) -> HandFile:
    """Read and validate a YAML hand file.

    Parameters
    ----------
    path : str or Path
        The file.

    Returns
    -------
    HandFile
        Its validated content (an empty file gives the defaults).

    Raises
    ------
    ModelError
        The file is missing, is not YAML, or its content is invalid.
    """
    import yaml

    p = Path(path)
    if not p.is_file():
        raise ModelError(f"hand file {str(p)!r} not found; expected a YAML file (or omit it).")
    try:
        doc = yaml.safe_load(p.read_text(encoding="utf-8"))
    except (yaml.YAMLError, UnicodeDecodeError) as e:
        raise ModelError(f"hand file {str(p)!r} is not valid YAML: {e}") from e
    return hand_file_from_dict({} if doc is None else doc, origin=str(p))
