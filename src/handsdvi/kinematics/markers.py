"""The 29-marker motion-capture layout of seed 003 and its joint angles (seed 003, section 3.1).

Zhang et al. record human grasps with 29 reflective markers: 6 on the thumb, 4 on each of the
index, middle, ring and little fingers, 6 on the back of the hand and 1 between the thumb and
the index finger (seed 003, section 3.1, figure 4(b)). From the marker positions they compute
the 15 joint angles ``s`` of the soft hand (seed 003, section 2.2), in degrees, by three
constructions:

* eq. 16, two vectors, ``theta = acos(u1 . u2 / (|u1| |u2|))``: the PIP joints of the index to
  little fingers and the MCP and IP joints of the thumb;
* eq. 17, a vector and a plane, ``theta = asin(u1 . n1 / (|u1| |n1|))``: the MCP joints of the
  index to little fingers, against the back-of-hand plane (plane I);
* eq. 18, two planes, ``theta = acos(n1 . n2 / (|n1| |n2|))``: the circumduction of the thumb's
  carpometacarpal (CMC) joint, between plane I and a thumb plane (plane II);
* the DIP joints are not measured: ``DIP = (2/3) PIP`` (seed 003, after Fujiki et al. and
  Magenes et al.), because the fingertip markers are often hidden during a grasp.

The paper's figure is not reproduced here, so the exact sites below are ours: they are placed
on the segments of the :class:`~handsdvi.kinematics.paradigmatic.ParadigmaticHand`, so that
:func:`marker_positions` gives the markers of any posture and :func:`joint_angles_from_markers`
can be checked against the posture it came from.

Marker layout
-------------
Every marker sits on the dorsal skin of one rigid segment, ``h = DORSAL_OFFSET * L`` (0.04 L,
7.6 mm for L = 0.19 m) from the bone axis on the dorsal side; ``L`` is the hand length.
Segment frames are those of :meth:`ParadigmaticHand.segment_frames` (``x`` along the bone,
flexion towards ``+z``, so dorsal is ``-z``); ``f`` is a fraction of the segment's length
along ``x``. Palm sites are in the palm frame (``x`` distal, ``y`` radial, ``z`` palmar), in
units of ``L``.

==========  ====================================  ==================================
marker      segment                               site (local)
==========  ====================================  ==================================
T1          thumb metacarpal                      ``x = 0.3 l``, ``z = -h``
T2          thumb metacarpal (head)               ``x = 0.9 l``, ``z = -h``
T3          thumb proximal phalanx                ``x = 0.2 l``, ``z = -h``
T4          thumb proximal phalanx (head)         ``x = 0.9 l``, ``z = -h``
T5          thumb distal phalanx                  ``x = 0.2 l``, ``z = -h``
T6          thumb distal phalanx (nail)           ``x = 0.7 l``, ``z = -h``
F1          palm: metacarpal head (MCP knuckle)   MCP centre ``+ (0, 0, -h)``
F2          proximal phalanx head (PIP knuckle)   ``x = l``, ``z = -h``
F3          middle phalanx head (DIP knuckle)     ``x = l``, ``z = -h``
F4          distal phalanx (nail)                 ``x = 0.6 l``, ``z = -h``
D1          palm: radial wrist                    ``(0.02, 0.11, -h / L)``
D2          palm: ulnar wrist                     ``(0.02, -0.13, -h / L)``
D3          palm: third metacarpal base           ``(0.12, 0.00, -h / L)``
D4          palm: third metacarpal neck           ``(0.38, 0.00, -h / L)``
D5          palm: second metacarpal shaft         ``(0.26, 0.07, -h / L)``
D6          palm: fifth metacarpal shaft          ``(0.26, -0.12, -h / L)``
W           palm: first web space                 ``(0.30, 0.11, -h / L)``
==========  ====================================  ==================================

``F`` stands for ``I``, ``M``, ``R`` and ``L`` (index, middle, ring, little). The order of the
29 rows is :data:`MARKER_NAMES`: ``T1 .. T6``, ``I1 .. I4``, ``M1 .. M4``, ``R1 .. R4``,
``L1 .. L4``, ``D1 .. D6``, ``W``. The finger markers sit over the knuckles on the head of the
bone proximal to each joint (the prominence of a flexed knuckle), as skin markers do; the thumb
carries two markers per segment.

Constructions (vectors between markers)
---------------------------------------
* Plane I (back of the hand): ``n1 = (D4 - D3) x (D5 - D6)``, i.e. distal x radial, which
  points palmar (``+z``).
* Finger MCP, eq. 17: ``u1 = F2 - F1`` against plane I. ``asin`` keeps the sign: flexion is
  positive, hyperextension negative.
* Finger PIP, eq. 16: ``u1 = F2 - F1``, ``u2 = F3 - F2``.
* Thumb MCP, eq. 16: ``u1 = T2 - T1``, ``u2 = T4 - T3``. Thumb IP: ``u1 = T4 - T3``,
  ``u2 = T6 - T5``.
* Thumb CMC, eq. 18: plane I against plane II, ``n2 = (W - D1) x (T2 - T1)``: the plane
  through the thumb metacarpal and the palm's long axis (``W - D1`` is parallel to the palm's
  ``x`` on the radial border). **Zero**: 0 when the thumb metacarpal lies in the plane of the
  back of the hand (thumb flat beside the palm), 90 degrees when it stands in front of the
  palm. On the paradigmatic hand this is ``|T_ROT|``, whatever ``T_ABD``.
* Finger DIP: ``(2/3) PIP``; the nail markers ``F4`` are never used (nor is ``D2``): they may
  be NaN.

The ``acos`` of eq. 16 and 18 is evaluated as ``atan2(|u1 x u2|, u1 . u2)`` and the ``asin`` of
eq. 17 as ``atan2(u1 . n1, |u1 x n1|)`` (unit vectors): the same angles, without the loss of
precision of ``acos`` near 0 and of ``asin`` near 90 degrees.

Accuracy on the paradigmatic hand
---------------------------------
The thumb angles and the CMC angle are exact (each vector joins two markers of one rigid
segment, and eq. 16 and 18 give ``|T_MCP|``, ``|T_IP|``, ``|T_ROT|``; the unsigned ``acos``
folds a hyperextension to a positive angle). The finger angles are not: a knuckle marker rides
on the proximal bone's head, so ``F2 - F1`` is a chord that lags the proximal phalanx by::

    e(theta; l, h) = atan2(h (1 - cos theta), l + h sin theta)      (>= 0)

and the measured angles are ``MCP - e(MCP; l_p, h)`` and
``|PIP - e(PIP; l_m, h) + e(MCP; l_p, h)|`` (``l_p``, ``l_m`` the proximal and middle phalanx
lengths). For L = 0.19 m, ``e`` is 1 to 3 degrees at 45 degrees of flexion and 7 (proximal
phalanges) to 14 degrees (the short middle phalanx of the little finger) at 90; on the 33
postures of :func:`~handsdvi.kinematics.feix.feix_grasps` the mean absolute error is 2 to 5
degrees per joint and the largest 13 (little PIP of the Fixed Hook: PIP 85, MCP 15). The angles
come out smaller than the joint angles (the chord lags), so the marker-derived postures are a
little more open. Abduction does not enter: it turns a finger about the palm normal, which
leaves both constructions unchanged. With ``dorsal_offset=0`` (markers on the bone axes) every
angle is exact, except that eq. 17's ``asin`` cannot exceed 90 degrees: an MCP flexion
``theta > 90`` reads ``180 - theta`` (the finger limit is 100).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from types import MappingProxyType
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handsdvi.errors import DataError
from handsdvi.kinematics.paradigmatic import DIP_PIP_RATIO, ParadigmaticHand

__all__ = [
    "DORSAL_OFFSET",
    "MARKER_LAYOUT",
    "MARKER_NAMES",
    "SOFT_JOINT_NAMES",
    "MarkerSite",
    "angle_between",
    "dot_rows",
    "joint_angles_from_markers",
    "marker_positions",
]

FloatArray = NDArray[np.float64]

DORSAL_OFFSET: float = 0.04
"""Marker height above the bone axis on the dorsal side, in units of hand length."""

_FINGERS = ("index", "middle", "ring", "little")
_LETTER = {"index": "I", "middle": "M", "ring": "R", "little": "L"}


class MarkerSite(NamedTuple):
    """Where a marker sits: a segment, and a site in that segment's frame.

    Attributes
    ----------
    segment : str
        ``"palm"``; ``"<finger>_metacarpal_head"`` (the palm point over that finger's MCP
        joint); ``"thumb_metacarpal"``, ``"thumb_proximal"``, ``"thumb_distal"``; or
        ``"<finger>_proximal"``, ``"<finger>_middle"``, ``"<finger>_distal"`` for the index,
        middle, ring and little fingers.
    along : float
        Palm sites: ``x`` in units of hand length. Segment sites: the fraction of the
        segment's length along its ``x`` axis. Metacarpal heads: 0.
    across : float
        Palm sites: ``y`` in units of hand length. Other sites: 0 (on the dorsal midline).

    Notes
    -----
    Every marker is ``DORSAL_OFFSET * L`` on the dorsal side (``-z`` of its frame).
    """

    segment: str
    along: float
    across: float


def _layout() -> dict[str, MarkerSite]:
    sites: dict[str, MarkerSite] = {
        "T1": MarkerSite("thumb_metacarpal", 0.3, 0.0),
        "T2": MarkerSite("thumb_metacarpal", 0.9, 0.0),
        "T3": MarkerSite("thumb_proximal", 0.2, 0.0),
        "T4": MarkerSite("thumb_proximal", 0.9, 0.0),
        "T5": MarkerSite("thumb_distal", 0.2, 0.0),
        "T6": MarkerSite("thumb_distal", 0.7, 0.0),
    }
    for f in _FINGERS:
        c = _LETTER[f]
        sites[f"{c}1"] = MarkerSite(f"{f}_metacarpal_head", 0.0, 0.0)
        sites[f"{c}2"] = MarkerSite(f"{f}_proximal", 1.0, 0.0)
        sites[f"{c}3"] = MarkerSite(f"{f}_middle", 1.0, 0.0)
        sites[f"{c}4"] = MarkerSite(f"{f}_distal", 0.6, 0.0)
    sites.update(
        {
            "D1": MarkerSite("palm", 0.02, 0.11),
            "D2": MarkerSite("palm", 0.02, -0.13),
            "D3": MarkerSite("palm", 0.12, 0.0),
            "D4": MarkerSite("palm", 0.38, 0.0),
            "D5": MarkerSite("palm", 0.26, 0.07),
            "D6": MarkerSite("palm", 0.26, -0.12),
            "W": MarkerSite("palm", 0.30, 0.11),
        }
    )
    return sites


MARKER_LAYOUT: Mapping[str, MarkerSite] = MappingProxyType(_layout())
"""Site of every marker by name (see the module docstring); ``<finger>_metacarpal_head`` is
the palm point over the finger's MCP joint."""

MARKER_NAMES: tuple[str, ...] = tuple(MARKER_LAYOUT)
"""The 29 marker names, in the row order of :func:`marker_positions`."""

SOFT_JOINT_NAMES: tuple[str, ...] = (
    "thumb_cmc",
    "thumb_mcp",
    "thumb_ip",
    *(f"{f}_{j}" for f in ("index", "middle", "ring", "little") for j in ("mcp", "pip", "dip")),
)
"""The 15 soft-hand joints ``s1 .. s15`` of seed 003 (section 2.2), in order."""

_IDX = {name: i for i, name in enumerate(MARKER_NAMES)}
_N_MARKERS = len(MARKER_NAMES)

# Segment -> (finger in segment_frames, frame row, segment length index in segment_lengths).
_THUMB_SEGMENTS = {"thumb_metacarpal": (1, 0), "thumb_proximal": (2, 1), "thumb_distal": (3, 2)}
_FINGER_SEGMENTS = {"proximal": (1, 1), "middle": (2, 2), "distal": (3, 3)}


def marker_positions(
    hand: ParadigmaticHand, q: ArrayLike, *, dorsal_offset: float = DORSAL_OFFSET
) -> FloatArray:
    """Positions of the 29 markers for a posture of the paradigmatic hand.

    Parameters
    ----------
    hand : ParadigmaticHand
        The hand (either variant); lengths scale with its hand length ``L``.
    q : array_like, shape (n,) or (N, n)
        Joint angles (rad) of ``hand``'s variant; validated with :meth:`~ParadigmaticHand.check_q`.
    dorsal_offset : float, optional
        Marker height above the bone axes, in units of ``L`` (default :data:`DORSAL_OFFSET`).
        0 puts every marker on a bone axis (the finger angles become exact).

    Returns
    -------
    ndarray, shape (29, 3) or (N, 29, 3)
        Marker positions (m) in the palm frame, rows in :data:`MARKER_NAMES` order.

    Raises
    ------
    DataError
        If ``q`` has the wrong shape or is not finite, or ``dorsal_offset`` is not a finite
        number in ``[0, 0.2]``.
    """
    qa = hand.check_q(q, allow_batch=True)
    try:
        off = float(dorsal_offset)
    except (TypeError, ValueError) as e:
        raise DataError(f"dorsal_offset must be a number; received {dorsal_offset!r}.") from e
    if not (math.isfinite(off) and 0.0 <= off <= 0.2):
        raise DataError(
            f"dorsal_offset must be finite and in [0, 0.2] hand lengths; received {off!r}."
        )
    L = hand.hand_length
    h = off * L
    frames = hand.segment_frames(qa)  # finger -> (..., 5, 4, 4)
    lengths = hand.segment_lengths
    out = np.empty((*qa.shape[:-1], _N_MARKERS, 3))

    def on_segment(T: FloatArray, x: float) -> FloatArray:
        # T (..., 4, 4): the point (x, 0, -h) of the segment frame, in the palm frame.
        return T[..., :3, 0] * x - T[..., :3, 2] * h + T[..., :3, 3]

    base = hand.base_positions  # (5, 3): thumb CMC, finger MCPs
    for name, site in MARKER_LAYOUT.items():
        i = _IDX[name]
        seg = site.segment
        if seg == "palm":
            out[..., i, :] = (site.along * L, site.across * L, -h)
        elif seg in _THUMB_SEGMENTS:
            row, k = _THUMB_SEGMENTS[seg]
            out[..., i, :] = on_segment(
                frames["thumb"][..., row, :, :], site.along * lengths["thumb"][k]
            )
        else:
            finger, part = seg.split("_", 1)
            if part == "metacarpal_head":
                j = hand.finger_names.index(finger)
                out[..., i, :] = base[j] + (0.0, 0.0, -h)
            else:
                row, k = _FINGER_SEGMENTS[part]
                T = frames[finger][..., row, :, :]
                out[..., i, :] = on_segment(T, site.along * lengths[finger][k])
    return out


def _vec(M: FloatArray, a: str, b: str) -> FloatArray:
    """The vector ``a - b`` between two markers, shape (..., 3)."""
    return M[..., _IDX[a], :] - M[..., _IDX[b], :]


def _unit(v: FloatArray, what: str) -> FloatArray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    if np.any(n < 1e-9):
        raise DataError(
            f"{what} has (nearly) zero length: its markers coincide or are collinear. Check "
            "the marker labels (a swapped or duplicated marker gives this)."
        )
    u: FloatArray = v / n
    return u


def dot_rows(u: FloatArray, v: FloatArray) -> FloatArray:
    """Row-wise dot products of (..., 3) arrays."""
    out: FloatArray = np.einsum("...i,...i->...", u, v)
    return out


def angle_between(u: FloatArray, v: FloatArray) -> FloatArray:
    """Unsigned angle (rad) between unit vectors: eq. 16 / 18's ``acos(u . v)``.

    Computed as ``atan2(|u x v|, u . v)``, the same angle, which keeps full precision near 0
    and 180 degrees where ``acos`` loses half the digits.
    """
    out: FloatArray = np.arctan2(np.linalg.norm(np.cross(u, v), axis=-1), dot_rows(u, v))
    return out


def _elevation(u: FloatArray, n: FloatArray) -> FloatArray:
    """Signed angle (rad) of unit vector ``u`` above the plane of unit normal ``n``: eq. 17.

    ``asin(u . n)``, computed as ``atan2(u . n, |u x n|)`` (the same angle, precise near 90).
    """
    out: FloatArray = np.arctan2(dot_rows(u, n), np.linalg.norm(np.cross(u, n), axis=-1))
    return out


_REQUIRED: tuple[str, ...] = tuple(
    n for n in MARKER_NAMES if n not in ("D2", "I4", "M4", "R4", "L4")
)


def joint_angles_from_markers(markers: ArrayLike) -> FloatArray:
    """The 15 soft-hand joint angles from the 29 markers (seed 003, eq. 16-18, DIP = 2/3 PIP).

    Parameters
    ----------
    markers : array_like, shape (29, 3) or (N, 29, 3)
        Marker positions (any length unit, any frame: the angles are invariant under rigid
        motions and scaling), rows in :data:`MARKER_NAMES` order. NaN marks an occluded
        marker.

    Returns
    -------
    ndarray, shape (15,) or (N, 15)
        ``s1 .. s15`` in degrees, in :data:`SOFT_JOINT_NAMES` order: thumb CMC (eq. 18), thumb
        MCP and IP (eq. 16), then for index, middle, ring and little: MCP (eq. 17, signed),
        PIP (eq. 16, unsigned) and DIP (``2/3`` PIP, not measured).

    Raises
    ------
    DataError
        If the shape is wrong; if a marker that an angle needs is NaN or infinite (the message
        names it; the nail markers ``I4, M4, R4, L4`` and ``D2`` are not needed and may be
        NaN); if two markers of a construction coincide.

    Notes
    -----
    The constructions, their zero and their accuracy on the paradigmatic hand are given in
    :mod:`handsdvi.kinematics.markers`.
    """
    try:
        M = np.asarray(markers, dtype=float)
    except (TypeError, ValueError) as e:
        raise DataError(
            f"markers must be a numeric array of shape ({_N_MARKERS}, 3); could not convert: {e}."
        ) from e
    if M.ndim not in (2, 3) or M.shape[-2:] != (_N_MARKERS, 3):
        raise DataError(
            f"markers must have shape ({_N_MARKERS}, 3) or (N, {_N_MARKERS}, 3), rows "
            f"{MARKER_NAMES}; received shape {M.shape}."
        )
    finite = np.isfinite(M).all(axis=-1).reshape(-1, _N_MARKERS).all(axis=0)  # (29,)
    missing = [n for n in _REQUIRED if not finite[_IDX[n]]]
    if missing:
        raise DataError(
            f"markers {missing} are occluded (NaN or inf) and are needed for the joint angles; "
            "fill the gap (interpolate over the frames) or drop the sample. Only the nail "
            "markers I4, M4, R4, L4 and D2 may be missing."
        )
    long_axis = _unit(_vec(M, "D4", "D3"), "plane I vector D4 - D3")
    across = _vec(M, "D5", "D6")
    n1 = _unit(np.cross(long_axis, across), "plane I normal (D4 - D3) x (D5 - D6)")

    s = np.empty((*M.shape[:-2], 15))
    # Thumb: eq. 18 (CMC), eq. 16 (MCP, IP).
    meta = _unit(_vec(M, "T2", "T1"), "thumb metacarpal vector T2 - T1")
    prox = _unit(_vec(M, "T4", "T3"), "thumb proximal phalanx vector T4 - T3")
    dist = _unit(_vec(M, "T6", "T5"), "thumb distal phalanx vector T6 - T5")
    hinge = _unit(_vec(M, "W", "D1"), "palm long axis W - D1")
    n2 = _unit(np.cross(hinge, meta), "plane II normal (W - D1) x (T2 - T1)")
    s[..., 0] = angle_between(n1, n2)
    s[..., 1] = angle_between(meta, prox)
    s[..., 2] = angle_between(prox, dist)
    # Fingers: eq. 17 (MCP), eq. 16 (PIP), DIP = 2/3 PIP.
    for k, f in enumerate(_FINGERS):
        c = _LETTER[f]
        u1 = _unit(_vec(M, f"{c}2", f"{c}1"), f"{f} proximal vector {c}2 - {c}1")
        u2 = _unit(_vec(M, f"{c}3", f"{c}2"), f"{f} middle vector {c}3 - {c}2")
        j = 3 + 3 * k
        s[..., j] = _elevation(u1, n1)
        s[..., j + 1] = angle_between(u1, u2)
        s[..., j + 2] = DIP_PIP_RATIO * s[..., j + 1]
    out: FloatArray = np.degrees(s)
    return out
