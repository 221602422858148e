"""Grasp quality indices and a force-closure test independent of the optimiser (seed 000 slide 7).

Indices of the grasp matrix and of the hand Jacobian (Roa & Suarez 2015 survey the family;
SynGrasp offers the same ones):

* :func:`min_singular_value` -- ``sigma_min(G)``: how far the grasp is from losing the ability
  to resist some wrench;
* :func:`isotropy` -- ``sigma_min(G) / sigma_max(G)`` in [0, 1]: how uniformly the contact
  forces map onto wrenches;
* :func:`manipulability_volume` -- volume of the ellipsoid ``{J qdot : ||qdot|| <= 1}`` (or of
  ``J S`` with synergies), ``V_r * prod(sigma_i)`` over the ``r = min(rows, cols)`` singular
  values, ``V_r`` the volume of the unit ``r``-ball;
* :func:`singularity_distance` -- ``sigma_r(J)``, the smallest of those singular values: the
  spectral-norm distance from ``J`` to the nearest rank-deficient matrix (0 at a singular
  configuration);
* :func:`is_force_closure` -- classical (frictional) force closure of the contacts: the origin
  lies strictly inside the convex hull of the primitive wrenches of the linearised cones, i.e.
  their positive span is all of ``R^6``. Decided by one LP (HiGHS).

``G`` mixes forces (N) and moments (N m); pass ``length`` (m, e.g. the object size) to scale the
moment rows by ``1 / length`` and make the singular values comparable across object sizes.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
import scipy.optimize
from numpy.typing import ArrayLike, NDArray

from handsdvi.errors import DataError
from handsdvi.grasp.contacts import Contact
from handsdvi.grasp.matrices import grasp_matrix
from handsdvi.grasp.optimize import pyramid_edges

__all__ = [
    "ForceClosureTest",
    "is_force_closure",
    "isotropy",
    "manipulability_volume",
    "min_singular_value",
    "primitive_wrenches",
    "singularity_distance",
]

FloatArray = NDArray[np.float64]


def _scaled(G: ArrayLike, length: float | None) -> FloatArray:
    Ga = np.asarray(G, dtype=np.float64)
    if Ga.ndim != 2 or Ga.shape[0] != 6:
        raise DataError(f"G: expected a (6, d) grasp matrix, got shape {Ga.shape}.")
    if length is None:
        return Ga
    if not (math.isfinite(length) and length > 0.0):
        raise DataError(f"length: expected a characteristic length > 0 (m), got {length!r}.")
    out = Ga.copy()
    out[3:] /= length
    return out


def min_singular_value(G: ArrayLike, length: float | None = None) -> float:
    """Smallest singular value of G (of its 6 rows).

    Parameters
    ----------
    G : array_like, shape (6, d)
    length : float, optional
        Characteristic length (m): moment rows divided by it.

    Returns
    -------
    float
        ``sigma_6(G)`` (0 when ``rank G < 6``); dimensionless for PCWF contacts with ``length``.
    """
    s = np.linalg.svd(_scaled(G, length), compute_uv=False)
    return float(s[5]) if s.size >= 6 else 0.0


def isotropy(G: ArrayLike, length: float | None = None) -> float:
    """Isotropy index ``sigma_min(G) / sigma_max(G)`` in [0, 1].

    Parameters
    ----------
    G : array_like, shape (6, d)
    length : float, optional
        Characteristic length (m), as in :func:`min_singular_value`.

    Returns
    -------
    float
    """
    s = np.linalg.svd(_scaled(G, length), compute_uv=False)
    if not s.size or s[0] == 0.0:
        return 0.0
    return float((s[5] if s.size >= 6 else 0.0) / s[0])


def _active(J: ArrayLike, active_only: bool) -> FloatArray:
    Ja = np.asarray(J, dtype=np.float64)
    if Ja.ndim != 2 or Ja.size == 0:
        raise DataError(f"J: expected a non-empty 2-D matrix, got shape {Ja.shape}.")
    if active_only:
        Ja = Ja[np.any(Ja != 0.0, axis=1)][:, np.any(Ja != 0.0, axis=0)]
        if Ja.size == 0:
            raise DataError("J: every entry is zero; no joint moves any contact.")
    return Ja


def manipulability_volume(J: ArrayLike, active_only: bool = False) -> float:
    """Volume of the manipulability ellipsoid ``{J qdot : ||qdot|| <= 1}``.

    Parameters
    ----------
    J : array_like, shape (d, n)
        A Jacobian (or ``J @ S`` for the synergy-actuated hand).
    active_only : bool, optional
        Drop the all-zero columns (joints that move no contact, e.g. the DIP joints of a
        grasp on proximal and middle phalanges) and rows first. Default False.

    Returns
    -------
    float
        ``V_r * prod_{i <= r} sigma_i``, ``r = min(d, n)``, ``V_r = pi^(r/2) / Gamma(r/2 + 1)``
        (units m^r per rad^r for a position Jacobian); 0 when rank-deficient.
    """
    s = np.linalg.svd(_active(J, active_only), compute_uv=False)
    r = s.size
    unit_ball = math.pi ** (r / 2.0) / math.gamma(r / 2.0 + 1.0)
    return float(unit_ball * np.prod(s))


def singularity_distance(J: ArrayLike, active_only: bool = False) -> float:
    """Distance to the nearest singular configuration: ``sigma_r(J)``, ``r = min(d, n)``.

    Parameters
    ----------
    J : array_like, shape (d, n)
    active_only : bool, optional
        Drop all-zero columns and rows first, as in :func:`manipulability_volume`.

    Returns
    -------
    float
        The smallest of the ``min(d, n)`` singular values (m/rad); 0 at a singularity.
    """
    return float(np.linalg.svd(_active(J, active_only), compute_uv=False)[-1])


def primitive_wrenches(
    contacts: Sequence[Contact], center: ArrayLike, sides: int = 8
) -> FloatArray:
    """Wrenches of the edges of the linearised friction cones, shape (6, p).

    PCWF: ``f = n + mu (cos b_k t1 + sin b_k t2)``, ``b_k = 2 pi k / sides`` (the vertices of the
    inscribed pyramid). Soft finger: those edges scaled as in the optimiser's inner
    approximation, each with torsion ``+- mu_t / sqrt2``. Complete: the twelve ``+-`` unit
    wrenches (a glued contact transmits anything).

    Parameters
    ----------
    contacts : sequence of Contact
    center : array_like, shape (3,)
        Object centre (m).
    sides : int, optional
        Pyramid sides, >= 3. Default 8.

    Returns
    -------
    ndarray, shape (6, p)
        Columns are object wrenches (N, N m) of unit normal force.
    """
    pyramid_edges(sides)  # validates sides
    b = 2.0 * math.pi * np.arange(sides) / sides
    cols: list[FloatArray] = []
    for c in contacts:
        G = grasp_matrix([c], center)  # (6, d_i)
        R = c.frame
        t1, t2, n = R[:, 0], R[:, 1], R[:, 2]
        if c.type == "complete":
            cols.extend(G @ v for v in np.vstack([np.eye(6), -np.eye(6)]))
            continue
        scale = 1.0 if c.type == "pcwf" else 1.0 / math.sqrt(2.0)
        for bk in b:
            f = n + scale * c.mu * (math.cos(bk) * t1 + math.sin(bk) * t2)
            if c.type == "pcwf":
                cols.append(G @ f)
            else:
                mt = float(c.mu_torsion or 0.0) / math.sqrt(2.0)
                for sgn in (1.0, -1.0):
                    cols.append(G @ np.concatenate([f, [sgn * mt]]))
    return np.column_stack(cols)


class ForceClosureTest(NamedTuple):
    """Result of :func:`is_force_closure`.

    Attributes
    ----------
    force_closure : bool
        Whether the contacts are in frictional force closure.
    margin : float
        The LP's ``t*``: the largest minimum weight of a vanishing convex combination of the
        primitive wrenches (0 .. 1/p; 0 when not in force closure).
    rank : int
        Rank of the primitive wrench matrix (6 is needed).
    """

    force_closure: bool
    margin: float
    rank: int


def is_force_closure(
    contacts: Sequence[Contact], center: ArrayLike, sides: int = 8, tol: float = 1e-9
) -> ForceClosureTest:
    """Frictional force closure of a set of contacts, independent of any force optimiser.

    With ``W`` (6, p) the primitive wrenches (:func:`primitive_wrenches`), the contacts are in
    force closure iff the origin is strictly inside ``conv(W)``, i.e. iff ``rank W = 6`` and some
    combination with all weights strictly positive vanishes. The LP::

        maximise t  subject to  W a = 0,  sum(a) = 1,  a_j >= t

    has ``t* > 0`` exactly in that case.

    Parameters
    ----------
    contacts : sequence of Contact
    center : array_like, shape (3,)
        Object centre (m).
    sides : int, optional
        Pyramid sides of the linearised cones (inner approximation), >= 3. Default 8.
    tol : float, optional
        ``t*`` must exceed ``tol / p``. Default 1e-9.

    Returns
    -------
    ForceClosureTest
        ``(force_closure, margin, rank)``.
    """
    W = primitive_wrenches(contacts, center, sides)
    p = W.shape[1]
    rank = int(np.linalg.matrix_rank(W, tol=1e-10 * max(1.0, float(np.abs(W).max()))))
    # variables (a_1..a_p, t); minimise -t
    c = np.zeros(p + 1)
    c[-1] = -1.0
    A_eq = np.zeros((7, p + 1))
    A_eq[:6, :p] = W
    A_eq[6, :p] = 1.0
    b_eq = np.zeros(7)
    b_eq[6] = 1.0
    A_ub = np.hstack([-np.eye(p), np.ones((p, 1))])  # t - a_j <= 0
    res = scipy.optimize.linprog(
        c, A_ub=A_ub, b_ub=np.zeros(p), A_eq=A_eq, b_eq=b_eq,
        bounds=[(0.0, None)] * p + [(None, None)], method="highs",
    )  # fmt: skip
    t = float(res.x[-1]) if res.status == 0 else 0.0
    return ForceClosureTest(rank == 6 and t > tol / p, t, rank)
