"""Contacts between the paradigmatic hand and a grasped object (seed 000, slides 8-9).

A :class:`Contact` says *where* a link of the hand touches the object (a point in the palm/world
frame, m), *which way* the object's surface faces there (the unit normal, pointing INTO the
object, so that a pushing finger has a positive normal force), *what* the contact transmits (its
type) and *how much* friction it has.

Links
-----
``finger`` is a finger name of :data:`handsdvi.kinematics.FINGER_NAMES` or ``"palm"``;
``segment`` names a bone of that finger, by index or by name. Segment ``s`` is the bone carried
by joint frame ``s`` of :meth:`handsdvi.kinematics.ParadigmaticHand.segment_frames` (it runs
along that frame's local ``x`` axis to the origin of frame ``s + 1``), so a contact on segment
``s`` moves with the finger's joints ``0 .. s`` and with no other joint:

=======  ===============  ===============  ============
index s  thumb            index .. little  joints moving it
=======  ===============  ===============  ============
1        ``metacarpal``   ``proximal``     0, 1
2        ``proximal``     ``middle``       0, 1, 2
3        ``distal``       ``distal``       0, 1, 2, 3
=======  ===============  ===============  ============

(Frame 0 is a zero-length link: the two joints at the thumb CMC and at a finger MCP share their
origin.) The palm has the single segment 0 (``"palm"``) and no joint moves it.

Contact types (the selection matrices H of SynGrasp / Prattichizzo & Trinkle)
-----------------------------------------------------------------------------
``"pcwf"``
    Hard finger: point contact with friction. Transmits a force (3 components).
``"soft"``
    Soft finger: the force and the moment about the normal (4 components).
``"complete"``
    A glued contact: the whole wrench (6 components: force then moment).

Every component is expressed in the world (palm) frame: forces as ``x, y, z`` (N), the soft
finger's moment as the scalar ``m_n = n . m`` (N m), a complete contact's moment as ``x, y, z``.
The contact *frame* ``(t1, t2, n)`` (:func:`contact_frame`) is used only for the friction cones
and the pyramid approximations.

Friction
--------
``mu`` > 0 is the Coulomb coefficient: ``||f_t|| <= mu f_n``. A soft finger also has the
torsional coefficient ``mu_torsion`` (m): ``|m_n| <= mu_torsion f_n``; its cone is the elliptic
soft-finger cone ``sqrt(||f_t||^2 / mu^2 + m_n^2 / mu_torsion^2) <= f_n``. A complete contact is
bilateral (glued): no friction constraint.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Literal, get_args

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handsdvi.errors import DataError, HandsDviWarning
from handsdvi.kinematics.paradigmatic import FINGER_NAMES, ParadigmaticHand

__all__ = [
    "CONTACT_DIMS",
    "LIMB_RADII",
    "LINK_NAMES",
    "SEGMENT_NAMES",
    "Contact",
    "ContactType",
    "contact_dims",
    "contact_frame",
    "contact_offsets",
    "contact_on_segment",
    "selection_matrix",
]

FloatArray = NDArray[np.float64]

ContactType = Literal["pcwf", "soft", "complete"]
_TYPES: tuple[str, ...] = get_args(ContactType)

CONTACT_DIMS: Mapping[str, int] = MappingProxyType({"pcwf": 3, "soft": 4, "complete": 6})
"""Number of transmitted components per contact type."""

LINK_NAMES: tuple[str, ...] = (*FINGER_NAMES, "palm")
"""Names a contact's ``finger`` may take."""

SEGMENT_NAMES: Mapping[str, tuple[str, ...]] = MappingProxyType(
    {
        "thumb": ("metacarpal", "proximal", "distal"),
        **{f: ("proximal", "middle", "distal") for f in FINGER_NAMES[1:]},
        "palm": ("palm",),
    }
)
"""Segment names by link; for a finger the name at position ``i`` is segment ``i + 1``."""

LIMB_RADII: Mapping[str, tuple[float, float, float]] = MappingProxyType(
    {
        "thumb": (0.0130, 0.0105, 0.0095),
        "index": (0.0095, 0.0085, 0.0075),
        "middle": (0.0095, 0.0085, 0.0075),
        "ring": (0.0090, 0.0080, 0.0070),
        "little": (0.0080, 0.0070, 0.0065),
    }
)
"""Radii (m) of the cylinders that represent the limbs (seed 000 slide 17: "limbs represented
as cylinders"), segments 1, 2, 3, for a 0.19 m hand. Chosen here from typical finger breadths
(18-20 mm at the proximal phalanx, tapering distally; a wider thenar eminence); scaled with the
hand length by :func:`contact_on_segment`."""

_UNIT_TOL = 1e-9  # below this deviation a normal is renormalised silently
_UNIT_WARN = 0.1  # up to this deviation it is renormalised with a warning, beyond it is an error
_FAR_FROM_LINK = 0.03  # m: warn when a contact point is this far from its segment's axis


def _vec3(value: ArrayLike, name: str) -> FloatArray:
    try:
        a = np.array(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError) as e:
        raise DataError(
            f"{name}: expected 3 numbers (x, y, z), got {value!r}; pass e.g. [0.1, 0.0, 0.02]."
        ) from e
    if a.shape != (3,):
        raise DataError(f"{name}: expected 3 numbers (x, y, z), got {a.size}: {value!r}.")
    if not np.all(np.isfinite(a)):
        raise DataError(f"{name}: expected finite numbers, got {a.tolist()}.")
    return a


def _readonly(a: FloatArray) -> FloatArray:
    a.setflags(write=False)
    return a


def _segment_index(finger: str, segment: int | str) -> int:
    names = SEGMENT_NAMES[finger]
    if finger == "palm":
        if segment in (0, "palm"):
            return 0
        raise DataError(
            f"segment: the palm has the single segment 0 ('palm'); got {segment!r}. "
            "Pass segment=0 or omit it."
        )
    if isinstance(segment, bool):
        raise DataError(f"segment: expected an index 1..3 or a name from {names}, got {segment!r}")
    if isinstance(segment, int | np.integer):
        s = int(segment)
        if 1 <= s <= 3:
            return s
        raise DataError(
            f"segment: the {finger} has segments 1..3 ({', '.join(names)}); got {s}. Segment 0 "
            "is a zero-length link at the CMC/MCP joint: put the contact on segment 1."
        )
    if isinstance(segment, str):
        key = segment.strip().lower()
        if key in names:
            return names.index(key) + 1
        raise DataError(
            f"segment: the {finger} has no segment {segment!r}; expected one of {names} "
            "(or 1, 2, 3)."
        )
    raise DataError(f"segment: expected an int or a str, got {type(segment).__name__}")


def _physical(
    point_in: ArrayLike,
    normal_in: ArrayLike,
    ctype: str,
    mu_in: float,
    mu_torsion: float | None,
    where: str,
) -> tuple[FloatArray, FloatArray, float, float | None]:
    """Validate a contact's point, normal, type and friction (shared by every contact kind)."""
    point = _vec3(point_in, "point")
    normal = _vec3(normal_in, "normal")
    norm = float(np.linalg.norm(normal))
    if norm < 1e-12:
        raise DataError(
            f"normal: expected a unit vector pointing into the object, got the zero vector "
            f"for the contact on {where}; give the surface normal at the contact."
        )
    dev = abs(norm - 1.0)
    if dev > _UNIT_WARN:
        raise DataError(
            f"normal: expected a unit vector, got {normal.tolist()} of length {norm:.6g}; "
            "normalise it (divide by its length) before building the Contact."
        )
    if dev > _UNIT_TOL:
        warnings.warn(
            f"normal {normal.tolist()} of the contact on {where} has length "
            f"{norm:.6g}, not 1; it was normalised",
            HandsDviWarning,
            stacklevel=4,
        )
    normal = normal / norm
    if ctype not in _TYPES:
        raise DataError(f"type: expected one of {_TYPES}, got {ctype!r}.")
    mu = mu_in
    if isinstance(mu, bool) or not isinstance(mu, int | float | np.integer | np.floating):
        raise DataError(f"mu: expected a friction coefficient > 0, got {mu!r}.")
    if not (math.isfinite(float(mu)) and float(mu) > 0.0):
        raise DataError(
            f"mu: expected a finite friction coefficient > 0 (e.g. 0.5), got {mu!r}; a "
            "frictionless contact cannot be analysed with this model."
        )
    mut = mu_torsion
    if ctype == "soft":
        if mut is None or not (math.isfinite(float(mut)) and float(mut) > 0.0):
            raise DataError(
                f"mu_torsion: a soft-finger contact needs a torsional friction coefficient "
                f"> 0 (m), e.g. 0.005; got {mut!r}."
            )
        mut = float(mut)
    else:
        mut = None
    return point, normal, float(mu), mut


@dataclass(frozen=True, eq=False)
class Contact:
    """One contact between a link of the paradigmatic hand and the object (a frozen value).

    Parameters
    ----------
    finger : str
        ``"thumb"``, ``"index"``, ``"middle"``, ``"ring"``, ``"little"`` or ``"palm"``.
    segment : int or str
        The bone of that finger (1..3 or its name, see the module docstring); stored as int
        (also as :attr:`segment_index`).
    point : array_like, shape (3,)
        Contact point (m) in the palm (world) frame, at the hand posture of the grasp.
    normal : array_like, shape (3,)
        Unit normal of the object's surface pointing INTO the object. A normal within 10 % of
        unit length is normalised (with a :class:`HandsDviWarning` beyond 1e-9); a zero or a
        clearly non-unit normal is an error.
    type : {"pcwf", "soft", "complete"}, optional
        What the contact transmits (default ``"pcwf"``, the hard finger of seed 000 slide 18).
    mu : float, optional
        Coulomb friction coefficient, > 0 and finite (default 0.5).
    mu_torsion : float, optional
        Torsional friction coefficient (m), > 0; required for a ``"soft"`` contact, ignored
        otherwise.
    name : str, optional
        A label for tables and plots; default ``"<finger> <segment name>"``.

    Raises
    ------
    DataError
        Unknown finger or segment, a point or normal that is not 3 finite numbers, a zero or
        non-unit normal, ``mu <= 0``, a soft contact without ``mu_torsion > 0``, unknown type.
    """

    finger: str
    segment: int | str | None
    point: FloatArray
    normal: FloatArray
    type: ContactType = "pcwf"
    mu: float = 0.5
    mu_torsion: float | None = None
    name: str = ""
    dims: int = field(init=False)
    segment_index: int = field(init=False)
    _frame: FloatArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if self.segment is None:  # a contact on a named body of another hand
            finger = str(self.finger).strip()
            if not finger:
                raise DataError("finger: expected the name of the body in contact, got ''")
            seg = -1
            where = f"body {finger!r}"
        else:
            finger = str(self.finger).strip().lower()
            if finger not in LINK_NAMES:
                raise DataError(
                    f"finger: no link {self.finger!r} in the paradigmatic hand; expected one of "
                    f"{LINK_NAMES} (or segment=None for a body of an imported hand)."
                )
            seg = _segment_index(finger, self.segment)
            where = f"{finger} segment {seg}"
        point, normal, mu, mut = _physical(
            self.point, self.normal, self.type, self.mu, self.mu_torsion, where
        )
        point.setflags(write=False)
        normal.setflags(write=False)
        name = self.name or (
            finger if seg < 0 else f"{finger} {SEGMENT_NAMES[finger][max(seg - 1, 0)]}"
        )
        for attr, value in (
            ("finger", finger),
            ("segment", seg),
            ("point", point),
            ("normal", normal),
            ("mu", mu),
            ("mu_torsion", mut),
            ("name", name),
            ("dims", CONTACT_DIMS[self.type]),
            ("segment_index", seg),
            ("_frame", _readonly(contact_frame(normal))),
        ):
            object.__setattr__(self, attr, value)

    @classmethod
    def on_body(
        cls,
        body: str,
        point: ArrayLike,
        normal: ArrayLike,
        type: ContactType = "pcwf",
        mu: float = 0.5,
        mu_torsion: float | None = None,
        name: str = "",
    ) -> Contact:
        """A contact on the body ``body`` of an imported hand (``segment`` None)."""
        return cls(
            body,
            None,
            np.asarray(point, float),
            np.asarray(normal, float),
            type,
            mu,
            mu_torsion,
            name,
        )

    @property
    def on_paradigmatic(self) -> bool:
        """The contact names a finger segment of the paradigmatic hand."""
        return self.segment_index >= 0

    @property
    def segment_name(self) -> str:
        """Name of the segment (``"distal"``, ..., ``"palm"``), or ``"body"`` off the human hand."""
        if self.segment_index < 0:
            return "body"
        return SEGMENT_NAMES[self.finger][max(self.segment_index - 1, 0)]

    @property
    def frame(self) -> FloatArray:
        """Contact frame ``[t1, t2, n]`` as columns, shape (3, 3), read-only."""
        return self._frame

    def __repr__(self) -> str:
        p = ", ".join(f"{v:.4g}" for v in self.point)
        n = ", ".join(f"{v:.3g}" for v in self.normal)
        return (
            f"Contact({self.finger!r}, {self.segment_name!r}, point=[{p}], normal=[{n}], "
            f"type={self.type!r}, mu={self.mu:g})"
        )


def contact_frame(normal: ArrayLike) -> FloatArray:
    """Deterministic right-handed contact frame ``(t1, t2, n)`` of a unit normal.

    ``t1`` is the normalised cross product of ``n`` with the world axis least aligned with it
    (the first of the smallest ``|n_i|`` on ties) and ``t2 = n x t1``, so ``t1 x t2 = n``.

    Parameters
    ----------
    normal : array_like, shape (3,)
        Unit normal (pointing into the object).

    Returns
    -------
    ndarray, shape (3, 3)
        Columns ``t1, t2, n`` (unit, orthogonal), world frame.
    """
    n = np.asarray(normal, dtype=np.float64)
    axis = np.zeros(3)
    axis[int(np.argmin(np.abs(n)))] = 1.0
    t1 = np.cross(n, axis)
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(n, t1)
    return np.column_stack([t1, t2, n])


def selection_matrix(contact: Contact) -> FloatArray:
    """Selection matrix ``H_i`` of one contact (seed 000 slide 8; Prattichizzo & Trinkle).

    ``H_i`` maps the contact's 6-D wrench/twist ``[f; m]`` (world frame) to the transmitted
    components: PCWF ``[I3 0]``; soft finger ``[I3 0; 0 n^T]``; complete ``I6``.

    Parameters
    ----------
    contact : Contact

    Returns
    -------
    ndarray, shape (d_i, 6)
        ``d_i`` = 3, 4 or 6.
    """
    H = np.zeros((contact.dims, 6))
    H[:3, :3] = np.eye(3)
    if contact.type == "soft":
        H[3, 3:] = contact.normal
    elif contact.type == "complete":
        H[3:, 3:] = np.eye(3)
    return H


def contact_dims(contacts: Sequence[Contact]) -> tuple[int, ...]:
    """Number of transmitted components of each contact (3, 4 or 6)."""
    return tuple(c.dims for c in contacts)


def contact_offsets(contacts: Sequence[Contact]) -> tuple[int, ...]:
    """Start of each contact's block in the stacked component vector; last entry = total."""
    off = [0]
    for c in contacts:
        off.append(off[-1] + c.dims)
    return tuple(off)


def _segment_geometry(
    hand: ParadigmaticHand, q: ArrayLike, finger: str, segment: int
) -> tuple[FloatArray, FloatArray, float]:
    """Frame (4, 4) of the segment, its direction vector and length (m)."""
    W = hand.segment_frames(q)[finger]
    T = W[segment]
    axis = W[segment + 1, :3, 3] - T[:3, 3]
    return T, axis, float(np.linalg.norm(axis))


def contact_on_segment(
    hand: ParadigmaticHand,
    q: ArrayLike,
    finger: str,
    segment: int | str,
    t: float = 0.5,
    roll: float = 0.0,
    radius: float | None = None,
    **kwargs: object,
) -> Contact:
    """A contact on the surface of a limb cylinder, its normal the limb's outward normal.

    The limb of ``segment`` is a cylinder of radius ``radius`` around the bone from joint frame
    ``s`` to frame ``s + 1`` (seed 000 slide 17). The contact point is at fraction ``t`` of the
    bone and at angle ``roll`` around it, measured from the palmar side (local ``+z``, the side
    flexion moves towards) towards local ``+y``; the normal is the outward normal of the limb
    there, which is the normal INTO an object touching the limb tangentially.

    Parameters
    ----------
    hand : ParadigmaticHand
    q : array_like, shape (n,)
        Hand posture (rad), validated.
    finger : str
        A finger name (not ``"palm"``).
    segment : int or str
        1..3 or its name.
    t : float, optional
        Position along the bone, 0 (proximal joint) .. 1 (distal end). Default 0.5.
    roll : float, optional
        Angle (rad) around the bone from the palmar side. Default 0.
    radius : float, optional
        Limb radius (m); default :data:`LIMB_RADII` scaled by ``hand.hand_length / 0.19``.
    **kwargs
        Passed to :class:`Contact` (``type``, ``mu``, ``mu_torsion``, ``name``).

    Returns
    -------
    Contact

    Raises
    ------
    DataError
        Bad posture, link or segment, or ``t`` outside [0, 1].
    """
    qa = hand.check_q(q)
    f = str(finger).strip().lower()
    if f not in FINGER_NAMES:
        raise DataError(f"finger: expected one of {FINGER_NAMES}, got {finger!r}.")
    s = _segment_index(f, segment)
    if not 0.0 <= float(t) <= 1.0:
        raise DataError(f"t: expected a fraction of the bone in [0, 1], got {t!r}.")
    T, axis, _ = _segment_geometry(hand, qa, f, s)
    r = LIMB_RADII[f][s - 1] * hand.hand_length / 0.19 if radius is None else float(radius)
    R = T[:3, :3]
    u = math.cos(roll) * R[:, 2] + math.sin(roll) * R[:, 1]
    point = T[:3, 3] + float(t) * axis + r * u
    return Contact(f, s, point, u, **kwargs)  # type: ignore[arg-type]


def check_contacts_on_hand(
    hand: ParadigmaticHand, q: FloatArray, contacts: Sequence[Contact]
) -> None:
    """Warn about contacts whose point is far (> 3 cm) from the axis of their segment."""
    frames = hand.segment_frames(q)
    for i, c in enumerate(contacts):
        if c.finger == "palm":
            continue
        W = frames[c.finger]
        a, b = W[c.segment_index, :3, 3], W[c.segment_index + 1, :3, 3]
        ab = b - a
        tt = float(np.clip((c.point - a) @ ab / max(float(ab @ ab), 1e-300), 0.0, 1.0))
        dist = float(np.linalg.norm(c.point - (a + tt * ab)))
        if dist > _FAR_FROM_LINK * hand.hand_length / 0.19:
            warnings.warn(
                f"contact {i} ({c.name}) is {dist * 1000:.0f} mm from the axis of its segment "
                "at this posture; check the link, the segment and the posture of the grasp",
                HandsDviWarning,
                stacklevel=3,
            )
