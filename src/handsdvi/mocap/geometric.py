"""Frame-by-frame joint angles from vector constructions (seed 003, eq. 16-18), the baseline.

The constructions of :mod:`handsdvi.kinematics.markers` (seed 003 §3.1), applied to the
segments of a :class:`~handsdvi.mocap.layout.MarkerLayout` (segment direction ``u = x_b -
x_a`` for its marker pair) and extended to all 20 joints of the paradigmatic hand:

* plane I (back of the hand): ``n1 = (D4 - D3) x (D5 - D6)``, palm long axis ``D4 - D3``;
* a finger's flexion axis ``a`` is normal to all its segments and to plane I: ``a`` is the
  unit sum of ``u1 x n1``, ``u1 x u2`` and ``u2 x u3``, each turned to the side of the axis at
  ``q = 0`` (each vanishes in one singular posture -- MCP at 90 degrees, a straight PIP or DIP
  -- but not all three at once);
* finger MCP, eq. 17: the elevation of the proximal segment ``u1`` above plane I, measured as
  the signed angle about ``a`` from the finger's direction in plane I, ``x1 = n1 x a``
  (equal to ``asin(u1 . n1)`` up to 90 degrees, and continued past it);
* finger abduction (not in seed 003, which takes no abduction from markers): the signed angle,
  in plane I, from the palm long axis to ``x1``, minus the finger's fan angle at ``q = 0``,
  times its abduction sign (both read from the model's chains);
* finger PIP and DIP, eq. 16: the angle between consecutive segments, signed by ``a``
  (``atan2((u1 x u2) . a, u1 . u2)``), so that a hyperextension reads negative instead of
  folding;
* thumb rotation, eq. 18: the angle between plane I and plane II, ``n2 = (W - D1) x u_meta``,
  signed by the side of the palm the metacarpal points to (``sign(u_meta . n1)``);
* thumb abduction (eq. 16 applied to the palm long axis): ``angle(W - D1, u_meta)`` minus the
  thumb's angle at ``q = 0`` (35 degrees);
* thumb MCP and IP, eq. 16, signed by the thumb's flexion axis rebuilt from the rotation
  estimate and the model's 60 degree pronation of the phalanges.

Occlusions: a construction whose markers are hidden in a frame gives NaN, and the baseline
**holds the last value** of that joint; the back-of-hand plane is held likewise. Before a
joint's first valid frame it takes that first value (a look-ahead that favours the baseline
over the causal EKF; 0 for a joint never seen). Every angle is in radians.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handsdvi.errors import DataError
from handsdvi.kinematics import ParadigmaticHand
from handsdvi.kinematics.markers import angle_between, dot_rows
from handsdvi.mocap.layout import MarkerLayout

__all__ = ["forward_fill", "geometric_angles"]

FloatArray = NDArray[np.float64]


def _unit(v: FloatArray) -> FloatArray:
    """Unit vectors; NaN where the input is NaN or (nearly) zero."""
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        out: FloatArray = np.where(n > 1e-12, v / n, np.nan)
    return out


def _cross(u: FloatArray, v: FloatArray) -> FloatArray:
    """``u x v`` over the last axis (component-wise: a few times faster than ``np.cross``)."""
    out = np.empty(np.broadcast_shapes(u.shape, v.shape))
    out[..., 0] = u[..., 1] * v[..., 2] - u[..., 2] * v[..., 1]
    out[..., 1] = u[..., 2] * v[..., 0] - u[..., 0] * v[..., 2]
    out[..., 2] = u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]
    return out


def _signed(u1: FloatArray, u2: FloatArray, axis: FloatArray) -> FloatArray:
    """Angle from ``u1`` to ``u2`` about ``axis`` (all unit): eq. 16 with a sign."""
    out: FloatArray = np.arctan2(dot_rows(_cross(u1, u2), axis), dot_rows(u1, u2))
    return out


def forward_fill(A: ArrayLike, initial: float | None = None) -> FloatArray:
    """Replace each NaN by the last finite value above it in its column.

    Parameters
    ----------
    A : array_like, shape (N, ...)
        Values over frames.
    initial : float or None
        Value used before the first finite one; ``None`` (default): the first finite value of
        the column (0 for a column that has none).

    Returns
    -------
    ndarray, same shape
    """
    X = np.array(A, dtype=float)
    flat = X.reshape(X.shape[0], -1)
    ok = np.isfinite(flat)
    idx = np.where(ok, np.arange(flat.shape[0])[:, None], -1)
    np.maximum.accumulate(idx, axis=0, out=idx)
    cols = np.arange(flat.shape[1])[None, :]
    if initial is None:
        first = np.argmax(ok, axis=0)
        lead = np.where(ok.any(axis=0), flat[first, np.arange(flat.shape[1])], 0.0)
    else:
        lead = np.full(flat.shape[1], float(initial))
    filled = np.where(idx >= 0, flat[np.maximum(idx, 0), cols], lead[None, :])
    out: FloatArray = filled.reshape(X.shape)
    return out


def _model_constants() -> tuple[FloatArray, FloatArray, float, float]:
    """Fan angles (rad) and abduction signs of I..L, the thumb's angle at q = 0 and pronation."""
    chains = list(ParadigmaticHand().chains.values())
    fan = np.array([math.atan2(c.origins[0][1, 0], c.origins[0][0, 0]) for c in chains[1:]])
    sign = np.array([c.axes[0][2] for c in chains[1:]])
    R1 = chains[0].origins[1][:3, :3]  # rot_z(thumb angle)
    thumb = math.atan2(R1[1, 0], R1[0, 0])
    R2 = chains[0].origins[2][:3, :3]  # rot_x(pronation)
    pron = math.atan2(R2[2, 1], R2[1, 1])
    return fan, sign, thumb, pron


_FAN, _ABD_SIGN, _THUMB_ANGLE, _PRONATION = _model_constants()


def geometric_angles(layout: MarkerLayout, frames: ArrayLike, hold: bool = True) -> FloatArray:
    """The 20 joint angles of every frame by the vector constructions (module docstring).

    Parameters
    ----------
    layout : MarkerLayout
        The layout the frames follow (its palm markers ``D1, D3, D4, D5, D6, W`` are used).
    frames : array_like, shape (N, M, 3) or (M, 3)
        Marker positions (any frame, any length unit); NaN = hidden.
    hold : bool, optional
        Hold the last value of a joint whose markers are hidden (default); ``False`` leaves NaN.

    Returns
    -------
    ndarray, shape (N, 20) or (20,)
        Joint angles (rad) in :data:`~handsdvi.kinematics.JOINT_NAMES_20` order.

    Raises
    ------
    DataError
        Wrong shape.
    """
    Z = np.asarray(frames, dtype=float)
    single = Z.ndim == 2
    if single:
        Z = Z[None]
    if Z.ndim != 3 or Z.shape[1:] != (layout.n_markers, 3):
        raise DataError(
            f"frames: expected shape (N, {layout.n_markers}, 3) for the {layout.name!r} "
            f"layout, got {Z.shape}"
        )
    d1, d3, d4, d5, d6, w = (Z[:, layout.index(n)] for n in ("D1", "D3", "D4", "D5", "D6", "W"))
    long_axis = _unit(d4 - d3)
    n1 = _unit(_cross(long_axis, d5 - d6))
    hinge = _unit(w - d1)
    if hold:
        long_axis, n1, hinge = (_unit(forward_fill(v)) for v in (long_axis, n1, hinge))
    seg = layout.segments
    U = _unit(Z[:, seg[..., 1]] - Z[:, seg[..., 0]])  # (N, 5, 3, 3)
    out = np.full((Z.shape[0], 20), np.nan)
    with np.errstate(invalid="ignore"):
        # Thumb.
        meta, prox, dist = U[:, 0, 0], U[:, 0, 1], U[:, 0, 2]
        n2 = _unit(_cross(hinge, meta))
        rot = angle_between(n1, n2) * np.sign(dot_rows(meta, n1))  # eq. 18, signed
        out[:, 0] = rot
        out[:, 1] = angle_between(hinge, meta) - _THUMB_ANGLE  # eq. 16 against the palm axis
        # Frame 1 of the thumb: x = meta, z = rot_x(T_ROT) e_z of the palm (hinge, y, n1).
        y_palm = _cross(n1, hinge)
        z1 = np.cos(rot)[:, None] * n1 - np.sin(rot)[:, None] * y_palm
        y1 = _unit(_cross(z1, meta))
        z1 = _cross(meta, y1)
        axis = -(math.cos(_PRONATION) * y1 + math.sin(_PRONATION) * z1)  # -y of frame 2
        out[:, 2] = _signed(meta, prox, axis)  # eq. 16, signed
        out[:, 3] = _signed(prox, dist, axis)
        y_long = _cross(n1, long_axis)
        # Fingers: one flexion axis per finger, normal to every segment and to n1.
        for k in range(4):
            u1, u2, u3 = U[:, k + 1, 0], U[:, k + 1, 1], U[:, k + 1, 2]
            c = 4 + 4 * k
            # The axis at q = 0: -y of the fanned finger, in the palm's (long, y, n1) axes.
            nominal = math.sin(_FAN[k]) * long_axis - math.cos(_FAN[k]) * y_long
            a = np.zeros_like(u1)
            for cand in (_cross(u1, n1), _cross(u1, u2), _cross(u2, u3)):
                a += np.nan_to_num(cand * np.sign(dot_rows(cand, nominal))[:, None])  # hidden: 0
            a = _unit(a) + 0.0 * u1  # NaN when the proximal segment is hidden
            x1 = _unit(_cross(n1, a))  # the finger's direction in plane I
            in_plane = np.arctan2(dot_rows(_cross(long_axis, x1), n1), dot_rows(long_axis, x1))
            out[:, c] = _ABD_SIGN[k] * (in_plane - _FAN[k])
            out[:, c + 1] = _signed(x1, u1, a)  # eq. 17's elevation, continued past 90 deg
            out[:, c + 2] = _signed(u1, u2, a)  # eq. 16, signed
            out[:, c + 3] = _signed(u2, u3, a)
    if hold:
        out = forward_fill(out)
    return out[0] if single else out
