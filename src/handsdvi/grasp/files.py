"""Grasp and hand description files (JSON; YAML when PyYAML is installed).

A grasp file names the hand posture, the contacts, the object and the external wrench. JSON is
always accepted; ``.yaml``/``.yml`` files need PyYAML (``pip install pyyaml``) and have the
same structure. Lengths in m, angles as the key says, forces in N, moments in N m::

    {
      "name": "pinch",
      "posture_deg": {"T_ROT": 60, "I_MCP": 40, "I_PIP": 30},   # missing joints are 0;
                                                                 # or a list of n numbers,
                                                                 # or "posture_rad"
      "contacts": [
        {"link": "index", "segment": "distal", "point": [0.17, 0.03, 0.03],
         "normal": [-0.7, 0.0, -0.7], "type": "pcwf", "friction": 0.5},
        {"link": "thumb", "segment": 3, "t": 0.6, "roll_deg": 10,     # or on the limb surface
         "type": "soft", "friction": 0.8, "torsional_friction": 0.005}
      ],
      "object": {"center": [0.15, 0.04, 0.04], "radius": 0.02},      # radius optional
      "external_wrench": [0, 0, 0.5, 0, 0, 0],
      "normal_min": 0.05,                                             # optional, N
      "normal_max": null,                                             # optional, N
      "synergies": "syngrasp"                     # optional: "syngrasp", "fallback" or a .npz
    }

A contact gives either ``point`` and ``normal`` (palm frame) or ``t`` (0..1 along the bone) and
``roll_deg`` (angle around it from the palmar side) for a point on the limb cylinder whose
outward normal is the contact normal (:func:`~handsdvi.grasp.contacts.contact_on_segment`).

A hand file describes the hand::

    {"model": "paradigmatic", "hand_length": 0.19, "variant": "20dof"}
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from handsdvi.errors import DataError
from handsdvi.grasp.analysis import Grasp
from handsdvi.grasp.contacts import Contact, contact_on_segment
from handsdvi.kinematics.paradigmatic import ParadigmaticHand

__all__ = ["grasp_to_dict", "load_grasp", "load_hand", "read_description"]

_GRASP_KEYS = {
    "name",
    "posture_deg",
    "posture_rad",
    "contacts",
    "object",
    "external_wrench",
    "normal_min",
    "normal_max",
    "synergies",
}
_CONTACT_KEYS = {
    "link",
    "segment",
    "point",
    "normal",
    "t",
    "roll_deg",
    "type",
    "friction",
    "torsional_friction",
    "name",
}


def read_description(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Read a JSON or YAML mapping from ``path``.

    Parameters
    ----------
    path : path-like
        ``.json``, ``.yaml`` or ``.yml``.

    Returns
    -------
    dict

    Raises
    ------
    DataError
        Missing or unreadable file, invalid syntax, not a mapping, or YAML without PyYAML.
    """
    p = Path(path)
    if not p.is_file():
        raise DataError(f"{p}: file not found; expected a JSON (or YAML) description.")
    text = p.read_text(encoding="utf-8")
    if p.suffix.lower() in (".yaml", ".yml"):
        try:
            import yaml
        except ImportError:
            raise DataError(
                f"{p}: reading YAML needs PyYAML, which is not installed; install it with "
                "`pip install pyyaml` or write the same structure as JSON."
            ) from None
        try:
            data = yaml.safe_load(text)
        except Exception as e:  # yaml.YAMLError and friends
            raise DataError(f"{p}: invalid YAML ({e}).") from e
    else:
        try:
            data = json.loads(text)
        except json.JSONDecodeError as e:
            raise DataError(
                f"{p}: invalid JSON at line {e.lineno} column {e.colno}: {e.msg}."
            ) from e
    if not isinstance(data, dict):
        raise DataError(
            f"{p}: expected a mapping (a JSON object) at the top, got {type(data).__name__}."
        )
    return data


def load_hand(path: str | os.PathLike[str]) -> ParadigmaticHand:
    """Build the hand of a hand file (``{"model": "paradigmatic", ...}``).

    Parameters
    ----------
    path : path-like

    Returns
    -------
    ParadigmaticHand

    Raises
    ------
    DataError
        Unknown model or keys, bad hand length or variant.
    """
    d = read_description(path)
    model = d.get("model", "paradigmatic")
    if model != "paradigmatic":
        raise DataError(
            f"{path}: model {model!r} is not supported yet; expected 'paradigmatic' (the "
            "SoftHand will come later)."
        )
    extra = set(d) - {"model", "hand_length", "variant"}
    if extra:
        raise DataError(
            f"{path}: unknown keys {sorted(extra)}; a hand file has model, hand_length, variant."
        )
    return ParadigmaticHand(d.get("hand_length", 0.19), d.get("variant", "20dof"))


def _vector(value: Any, n: int, what: str) -> np.ndarray:
    try:
        a = np.asarray(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise DataError(f"{what}: expected {n} numbers, got {value!r}.") from None
    if a.shape != (n,) or not np.all(np.isfinite(a)):
        raise DataError(f"{what}: expected {n} finite numbers, got {value!r}.")
    return a


def _posture(d: Mapping[str, Any], hand: ParadigmaticHand, where: str) -> np.ndarray:
    if ("posture_deg" in d) == ("posture_rad" in d):
        raise DataError(
            f"{where}: give the hand posture as exactly one of posture_deg or posture_rad "
            "(a mapping joint -> angle, or a list of one angle per joint)."
        )
    key = "posture_deg" if "posture_deg" in d else "posture_rad"
    raw = d[key]
    if isinstance(raw, Mapping):
        q = np.zeros(hand.n_joints)
        for name, v in raw.items():
            q[hand.joint_index(str(name))] = float(v)
    else:
        q = _vector(raw, hand.n_joints, f"{where}: {key}")
    return np.radians(q) if key == "posture_deg" else q


def _contact(c: Any, i: int, hand: ParadigmaticHand, q: np.ndarray, where: str) -> Contact:
    if not isinstance(c, Mapping):
        raise DataError(f"{where}: contacts[{i}] must be a mapping, got {type(c).__name__}.")
    extra = set(c) - _CONTACT_KEYS
    if extra:
        raise DataError(
            f"{where}: contacts[{i}] has unknown keys {sorted(extra)}; expected some of "
            f"{sorted(_CONTACT_KEYS)}."
        )
    if "link" not in c:
        raise DataError(f"{where}: contacts[{i}] needs a link (thumb, index, ..., palm).")
    kw: dict[str, Any] = {
        "type": c.get("type", "pcwf"),
        "mu": c.get("friction", 0.5),
        "mu_torsion": c.get("torsional_friction"),
        "name": str(c.get("name", "")),
    }
    segment = c.get("segment", 0 if c["link"] == "palm" else None)
    if segment is None:
        raise DataError(f"{where}: contacts[{i}] needs a segment (1..3 or its name).")
    has_point = "point" in c or "normal" in c
    has_surface = "t" in c or "roll_deg" in c
    if has_point == has_surface:
        raise DataError(
            f"{where}: contacts[{i}] must give either point and normal, or t and roll_deg "
            "(a point on the limb surface)."
        )
    try:
        if has_point:
            if "point" not in c or "normal" not in c:
                raise DataError(f"{where}: contacts[{i}] needs both point and normal.")
            return Contact(str(c["link"]), segment, c["point"], c["normal"], **kw)
        return contact_on_segment(
            hand, q, str(c["link"]), segment, t=float(c.get("t", 0.5)),
            roll=math.radians(float(c.get("roll_deg", 0.0))), **kw,
        )  # fmt: skip
    except DataError as e:
        raise DataError(f"{where}: contacts[{i}]: {e}") from None


def load_grasp(
    path: str | os.PathLike[str], hand: ParadigmaticHand | None = None
) -> tuple[Grasp, str | None]:
    """Build the :class:`Grasp` of a grasp file (see the module docstring).

    Parameters
    ----------
    path : path-like
        JSON (or YAML) grasp file.
    hand : ParadigmaticHand, optional
        The hand; default the 20-DoF 0.19 m hand.

    Returns
    -------
    grasp : Grasp
    synergies : str or None
        The file's ``synergies`` entry, if any.

    Raises
    ------
    DataError
        Missing or malformed entries, with the key that is wrong.
    """
    h = ParadigmaticHand() if hand is None else hand
    d = read_description(path)
    where = str(path)
    extra = set(d) - _GRASP_KEYS
    if extra:
        raise DataError(
            f"{where}: unknown keys {sorted(extra)}; expected some of {sorted(_GRASP_KEYS)}."
        )
    for key in ("contacts", "object", "external_wrench"):
        if key not in d:
            raise DataError(f"{where}: missing {key!r} (see handsdvi.grasp.files for the format).")
    q = _posture(d, h, where)
    contacts = d["contacts"]
    if not isinstance(contacts, list) or not contacts:
        raise DataError(f"{where}: contacts must be a non-empty list of contacts.")
    cs = [_contact(c, i, h, q, where) for i, c in enumerate(contacts)]
    obj = d["object"]
    if not isinstance(obj, Mapping) or "center" not in obj:
        raise DataError(f"{where}: object must be a mapping with a center [x, y, z] (m).")
    center = _vector(obj["center"], 3, f"{where}: object.center")
    radius = float(obj.get("radius", math.nan))
    w = _vector(d["external_wrench"], 6, f"{where}: external_wrench (force N, moment N m)")
    syn = d.get("synergies")
    grasp = Grasp(
        hand=h,
        q=q,
        contacts=tuple(cs),
        center=center,
        wrench=w,
        normal_min=float(d.get("normal_min", 0.0)),
        normal_max=None if d.get("normal_max") is None else float(d["normal_max"]),
        name=str(d.get("name", Path(path).stem)),
        object_radius=radius,
    )
    return grasp, None if syn is None else str(syn)


def grasp_to_dict(grasp: Grasp) -> dict[str, Any]:
    """The grasp-file mapping of a :class:`Grasp` (points and normals explicit, degrees).

    Parameters
    ----------
    grasp : Grasp

    Returns
    -------
    dict
        JSON-serialisable; :func:`load_grasp` reads it back to the same grasp.
    """
    out: dict[str, Any] = {
        "name": grasp.name,
        "posture_deg": {
            n: float(np.degrees(v)) for n, v in zip(grasp.hand.joint_names, grasp.q, strict=True)
        },
        "contacts": [
            {
                "link": c.finger,
                "segment": c.segment_name if c.finger != "palm" else 0,
                "point": c.point.tolist(),
                "normal": c.normal.tolist(),
                "type": c.type,
                "friction": c.mu,
                **({"torsional_friction": c.mu_torsion} if c.mu_torsion is not None else {}),
                "name": c.name,
            }
            for c in grasp.contacts
        ],
        "object": {"center": grasp.center.tolist()},
        "external_wrench": grasp.wrench.tolist(),
        "normal_min": grasp.normal_min,
        "normal_max": grasp.normal_max,
    }
    if math.isfinite(grasp.object_radius):
        out["object"]["radius"] = grasp.object_radius
    return out
