"""Marker layouts on the paradigmatic hand: on the phalanges or over the joints (seed 000 sl. 41).

Seed 000 slide 41 lists "optimal marker positioning (phalanges or joints)" among the problems
of hand posture tracking. Two layouts are built here, both with skin markers ``h =
DORSAL_OFFSET * L`` (0.04 L, 7.6 mm for L = 0.19 m) above the bone axis on the dorsal side
(``-z`` of the segment frame, as in :mod:`handsdvi.kinematics.markers`), and both with the six
back-of-hand markers of seed 003 (``D1, D3, D4, D5, D6, W``, same sites as
:data:`~handsdvi.kinematics.markers.MARKER_LAYOUT`), which define its plane I.

``"phalanges"`` (36 markers)
    Two markers on every moving segment, at 25 % and 75 % of its length: ``T_M1, T_M2`` (thumb
    metacarpal), ``T_P1, T_P2`` (proximal), ``T_D1, T_D2`` (distal); for ``F`` in ``I, M, R,
    L``: ``F_P1, F_P2, F_M1, F_M2, F_D1, F_D2`` (proximal, middle, distal phalanx). The two
    markers of a segment are at the same height, so their difference is parallel to the bone.
``"joints"`` (26 markers)
    One marker over each joint and one over each fingertip: ``T_CMC`` (palm, over the CMC
    joint), ``T_MCP``, ``T_IP`` (over the heads of the metacarpal and proximal phalanx),
    ``T_TIP``; ``F_MCP`` (palm, over the metacarpal head), ``F_PIP``, ``F_DIP`` (heads of the
    proximal and middle phalanges), ``F_TIP`` (end of the distal phalanx). A knuckle marker
    rides on the head of the bone proximal to its joint (it is skin over the knuckle), so the
    vector between two of them is a chord that lags the bone (seed 003 construction error,
    see :mod:`handsdvi.kinematics.markers`).

A marker is fixed in one frame: the palm (``frame = -1``), or joint frame ``frame`` (0..3) of
chain ``chain`` (0 thumb .. 4 little) of
:meth:`~handsdvi.kinematics.paradigmatic.ParadigmaticHand.segment_frames`; its local point is
``(along * lengths[chain, frame - 1], 0, -h)``. Palm markers are either absolute (``x, y`` in
units of L, ``z = -h``) or over a chain's base (``bases[chain] + (0, 0, -h)``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from handsdvi.errors import DataError
from handsdvi.kinematics import DORSAL_OFFSET, MARKER_LAYOUT

__all__ = ["LAYOUTS", "LayoutName", "MarkerLayout", "marker_layout"]

LayoutName = Literal["phalanges", "joints"]
LAYOUTS: tuple[str, ...] = ("phalanges", "joints")
"""The layouts :func:`marker_layout` builds."""

IntArray = NDArray[np.int64]
FloatArray = NDArray[np.float64]

_PALM = ("D1", "D3", "D4", "D5", "D6", "W")
_LETTERS = ("T", "I", "M", "R", "L")


@dataclass(frozen=True, eq=False)
class MarkerLayout:
    """Where each marker sits (see the module docstring).

    Attributes
    ----------
    name : str
        Layout name.
    names : tuple of str
        The M marker names, in row order of every marker array.
    chain : (M,) int array
        Chain index 0..4 (thumb .. little); -1 for an absolute palm marker.
    frame : (M,) int array
        Joint frame 0..3 the marker rides; -1 for a palm marker (absolute or over a base).
    along : (M,) float array
        Fraction of the segment length along ``x``; for absolute palm markers, ``x / L``.
    across : (M,) float array
        Absolute palm markers: ``y / L``; otherwise 0.
    segments : (5, 3, 2) int array
        For each chain and moving segment (row ``frame - 1``), the marker indices ``(a, b)``
        whose difference ``b - a`` the geometric constructions take for the segment's direction.
    dorsal_offset : float
        Marker height above the bone axis, in units of hand length.
    """

    name: str
    names: tuple[str, ...]
    chain: IntArray
    frame: IntArray
    along: FloatArray
    across: FloatArray
    segments: IntArray
    dorsal_offset: float = DORSAL_OFFSET

    @property
    def n_markers(self) -> int:
        """Number of markers M."""
        return len(self.names)

    def index(self, name: str) -> int:
        """Row of marker ``name``.

        Raises
        ------
        DataError
            If the layout has no such marker.
        """
        try:
            return self.names.index(name)
        except ValueError:
            raise DataError(
                f"no marker {name!r} in the {self.name!r} layout; expected one of {self.names}"
            ) from None

    def indices(self, names: list[str] | tuple[str, ...]) -> list[int]:
        """Rows of several markers (see :meth:`index`)."""
        return [self.index(n) for n in names]


def marker_layout(name: str, dorsal_offset: float = DORSAL_OFFSET) -> MarkerLayout:
    """Build a marker layout.

    Parameters
    ----------
    name : {"phalanges", "joints"}
        Which layout (module docstring).
    dorsal_offset : float, optional
        Marker height above the bone axes in units of hand length, in [0, 0.2].

    Returns
    -------
    MarkerLayout

    Raises
    ------
    DataError
        Unknown name or an offset out of range.
    """
    if name not in LAYOUTS:
        raise DataError(f"layout: expected one of {LAYOUTS}, got {name!r}")
    off = float(dorsal_offset)
    if not (np.isfinite(off) and 0.0 <= off <= 0.2):
        raise DataError(f"dorsal_offset: expected a number in [0, 0.2] hand lengths, got {off!r}")
    rows: list[tuple[str, int, int, float, float]] = []  # name, chain, frame, along, across
    for d in _PALM:
        site = MARKER_LAYOUT[d]
        rows.append((d, -1, -1, site.along, site.across))
    seg_names: list[list[tuple[str, str]]] = []
    parts_t = ("M", "P", "D")  # thumb metacarpal, proximal, distal
    parts_f = ("P", "M", "D")  # finger proximal, middle, distal
    for k, c in enumerate(_LETTERS):
        parts = parts_t if k == 0 else parts_f
        pairs: list[tuple[str, str]] = []
        if name == "phalanges":
            for r, p in enumerate(parts, start=1):
                a, b = f"{c}_{p}1", f"{c}_{p}2"
                rows += [(a, k, r, 0.25, 0.0), (b, k, r, 0.75, 0.0)]
                pairs.append((a, b))
        else:
            joints = ("CMC", "MCP", "IP", "TIP") if k == 0 else ("MCP", "PIP", "DIP", "TIP")
            rows.append((f"{c}_{joints[0]}", k, -1, 0.0, 0.0))  # palm, over the base
            for r in (1, 2, 3):
                rows.append((f"{c}_{joints[r]}", k, r, 1.0, 0.0))  # head of segment r
            pairs = [(f"{c}_{joints[r]}", f"{c}_{joints[r + 1]}") for r in range(3)]
        seg_names.append(pairs)
    names = tuple(r[0] for r in rows)
    idx = {n: i for i, n in enumerate(names)}
    segments = np.array([[[idx[a], idx[b]] for a, b in pairs] for pairs in seg_names])
    arrays = (
        np.array([r[1] for r in rows], dtype=np.int64),
        np.array([r[2] for r in rows], dtype=np.int64),
        np.array([r[3] for r in rows], dtype=float),
        np.array([r[4] for r in rows], dtype=float),
        segments.astype(np.int64),
    )
    for arr in arrays:
        arr.setflags(write=False)
    return MarkerLayout(name, names, *arrays, dorsal_offset=off)
