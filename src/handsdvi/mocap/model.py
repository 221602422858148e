"""Marker positions and their Jacobian: the measurement model of the posture tracker.

For a marker fixed at the local point ``p`` of joint frame ``r`` of chain ``k`` (a site of a
:class:`~handsdvi.mocap.layout.MarkerLayout` on a :class:`~handsdvi.mocap.geometry.HandGeometry`),
``x = T_kr p`` with ``T_kr`` the frame after joint ``r`` has turned, and, as for a fingertip
(:mod:`handsdvi.kinematics.chain`), column ``4 k + j`` of its position Jacobian is
``z_kj x (x - o_kj)`` for ``j <= r`` (axis ``z`` and origin ``o`` of joint ``j`` in the palm
frame) and zero otherwise. Palm markers do not move: their rows are zero.

The measurement of the tracker is the stacked marker vector ``h(q) = [x_1, y_1, z_1, x_2, ...]``
(m), shape (3 M,), and ``H = dh/dq`` has shape (3 M, 20). This is the "kinematic hand model" of
seed 000 slide 41 that the EKF linearises.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handsdvi.mocap.geometry import HandGeometry
from handsdvi.mocap.layout import MarkerLayout

__all__ = ["MarkerModel"]

FloatArray = NDArray[np.float64]


class MarkerModel:
    """The markers of a layout on a hand geometry, as a function of the 20 joint angles.

    Parameters
    ----------
    geometry : HandGeometry
        Segment lengths and bases.
    layout : MarkerLayout
        Marker sites.

    Notes
    -----
    The hot methods (:meth:`positions`, :meth:`positions_and_jacobian`) do not validate ``q``.
    """

    def __init__(self, geometry: HandGeometry, layout: MarkerLayout) -> None:
        self.geometry = geometry
        self.layout = layout
        L = geometry.hand_length
        h = layout.dorsal_offset * L
        moving = layout.frame >= 0
        self._seg = np.flatnonzero(moving)  # rows of moving markers
        self._fixed = np.flatnonzero(~moving)
        k = layout.chain[self._seg]
        r = layout.frame[self._seg]
        self._k, self._r = k, r
        seg_len = geometry.lengths[k, np.maximum(r - 1, 0)] * (r >= 1)
        local = np.zeros((self._seg.size, 4))
        local[:, 0] = layout.along[self._seg] * seg_len
        local[:, 2] = -h
        local[:, 3] = 1.0
        self._local = local  # (Ms, 4) homogeneous local points
        fixed = np.zeros((self._fixed.size, 3))
        for i, m in enumerate(self._fixed):
            if layout.chain[m] < 0:
                fixed[i] = (layout.along[m] * L, layout.across[m] * L, -h)
            else:
                fixed[i] = geometry.bases[layout.chain[m]] + (0.0, 0.0, -h)
        self._fixed_pos = fixed
        self._mask = (np.arange(4)[None, :] <= r[:, None]).astype(float)[..., None]  # (Ms,4,1)
        self._cols = 4 * k[:, None] + np.arange(4)[None, :]  # (Ms, 4)

    @property
    def n_markers(self) -> int:
        """Number of markers M."""
        return self.layout.n_markers

    def positions(self, q: ArrayLike) -> FloatArray:
        """Marker positions for angles ``q``.

        Parameters
        ----------
        q : array_like, shape (20,) or (N, 20)
            Joint angles (rad), :data:`~handsdvi.kinematics.JOINT_NAMES_20` order.

        Returns
        -------
        ndarray, shape (M, 3) or (N, M, 3)
            Palm-frame positions (m), rows in layout order.
        """
        qa = np.asarray(q, dtype=float)
        W = self.geometry.frames(qa)  # (..., 5, 5, 4, 4)
        out = np.empty((*qa.shape[:-1], self.n_markers, 3))
        T = W[..., self._k, self._r, :3, :]  # (..., Ms, 3, 4)
        out[..., self._seg, :] = np.einsum("...ij,...j->...i", T, self._local)
        out[..., self._fixed, :] = self._fixed_pos
        return out

    def positions_and_blocks(self, q: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Marker positions and the non-zero blocks of the Jacobian (the EKF's hot path).

        Parameters
        ----------
        q : array_like, shape (20,)
            Joint angles (rad).

        Returns
        -------
        X : ndarray, shape (M, 3)
            Marker positions (m).
        C : ndarray, shape (Ms, 4, 3)
            For the ``Ms`` moving markers (rows :attr:`moving` of ``X``), ``C[s, j]`` is
            ``d x / d q`` (m/rad) for joint ``j`` of the marker's chain (column ``4 k + j`` of
            the full Jacobian, :attr:`moving_chain` gives ``k``); zero for joints beyond its
            frame.
        """
        qa = np.asarray(q, dtype=float)
        W = self.geometry.frames(qa)  # (5, 5, 4, 4)
        X = np.empty((self.n_markers, 3))
        T = W[self._k, self._r, :3, :]  # (Ms, 3, 4)
        x = np.einsum("mij,mj->mi", T, self._local)  # (Ms, 3)
        X[self._seg] = x
        X[self._fixed] = self._fixed_pos
        z = np.einsum("kjab,kjb->kja", W[:, :4, :3, :3], self.geometry.axes)[self._k]
        d = x[:, None, :] - W[:, :4, :3, 3][self._k]  # (Ms, 4, 3): marker from joint origin
        C = np.empty_like(d)
        C[..., 0] = z[..., 1] * d[..., 2] - z[..., 2] * d[..., 1]
        C[..., 1] = z[..., 2] * d[..., 0] - z[..., 0] * d[..., 2]
        C[..., 2] = z[..., 0] * d[..., 1] - z[..., 1] * d[..., 0]
        C *= self._mask
        return X, C

    @property
    def moving(self) -> NDArray[np.int64]:
        """Rows of the moving markers (those with a Jacobian block), shape (Ms,)."""
        return self._seg

    @property
    def moving_chain(self) -> NDArray[np.int64]:
        """Chain index (0 thumb .. 4 little) of each moving marker, shape (Ms,)."""
        return self._k

    def positions_and_jacobian(self, q: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Marker positions and the stacked measurement Jacobian at one posture.

        Parameters
        ----------
        q : array_like, shape (20,)
            Joint angles (rad).

        Returns
        -------
        X : ndarray, shape (M, 3)
            Marker positions (m).
        H : ndarray, shape (3 M, 20)
            ``d vec(X) / d q`` (m/rad), rows ``3 m + (x, y, z)``.
        """
        X, C = self.positions_and_blocks(q)
        H3 = np.zeros((self.n_markers, 3, 20))
        H3[self._seg[:, None], :, self._cols] = C
        return X, H3.reshape(3 * self.n_markers, 20)
