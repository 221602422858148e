"""A grasp of the paradigmatic hand and its analysis with soft synergies (seed 000 slides 13-23).

:class:`Grasp` is the value describing one grasp: the hand, its posture, the contacts, the object
centre and the external wrench, plus the normal-force bounds of the force optimisation. Its
grasp matrix ``G`` and hand Jacobian ``J`` are computed once, in the constructor.

:func:`analyze_grasp` runs the pipeline of the slides for one set of synergies and one pair of
stiffness values: compliance ``C`` (:mod:`.stiffness`), force decomposition (:mod:`.forces`),
grasp force optimisation (:mod:`.optimize`). :func:`synergy_sweep` repeats it for the first
``1, 2, ...`` synergies and several stiffness values, reusing every factorisation that does not
depend on the number of synergies.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handsdvi.errors import DataError, HandsDviWarning
from handsdvi.grasp.contacts import Contact
from handsdvi.grasp.forces import RANK_RTOL, _particular, controllable_internal_forces
from handsdvi.grasp.matrices import grasp_matrix, hand_jacobian
from handsdvi.grasp.optimize import GraspResult, Method, optimize_grasp_forces
from handsdvi.grasp.stiffness import (
    compliance,
    contact_stiffness,
    joint_stiffness,
    synergy_stiffness,
)
from handsdvi.kinematics.paradigmatic import ParadigmaticHand
from handsdvi.synergy.basis import SynergyBasis

__all__ = ["Grasp", "SweepResult", "analyze_grasp", "synergy_matrix", "synergy_sweep"]

FloatArray = NDArray[np.float64]


def _ro(a: FloatArray) -> FloatArray:
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class Grasp:
    """One grasp of the paradigmatic hand (a frozen value).

    Parameters
    ----------
    hand : ParadigmaticHand
        The hand (20 or 15 DoF).
    q : array_like, shape (n,)
        Hand posture (rad) at which the contacts are given.
    contacts : sequence of Contact
        ``nc >= 1`` contacts on the hand's links.
    center : array_like, shape (3,)
        Object centre (m), palm frame: the point about which moments are taken.
    wrench : array_like, shape (6,)
        External wrench on the object (N, N m) that the grasp must resist (e.g. its weight).
    normal_min : float, optional
        Lower bound (N) on every unilateral contact's normal force in the optimisation.
    normal_max : float, optional
        Upper bound (N); default none.
    name : str, optional
        A label.
    object_radius : float, optional
        Radius (m) of the (spherical) object, for plots; NaN when unknown.

    Attributes
    ----------
    G : ndarray, shape (6, d)
        Grasp matrix (:func:`~handsdvi.grasp.matrices.grasp_matrix`).
    J : ndarray, shape (d, n)
        Hand Jacobian (:func:`~handsdvi.grasp.matrices.hand_jacobian`).
    rank_G : int
        Rank of ``G`` (6 unless the contacts cannot resist some wrench).

    Raises
    ------
    DataError
        Bad posture, contacts, centre, wrench or bounds.
    """

    hand: ParadigmaticHand | Any
    q: FloatArray
    contacts: tuple[Contact, ...]
    center: FloatArray
    wrench: FloatArray
    normal_min: float = 0.0
    normal_max: float | None = None
    name: str = ""
    object_radius: float = math.nan
    G: FloatArray = field(init=False, repr=False)
    J: FloatArray = field(init=False, repr=False)
    rank_G: int = field(init=False, repr=False)
    _svd: tuple[FloatArray, FloatArray, FloatArray] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if isinstance(self.hand, ParadigmaticHand):
            q = _ro(np.array(self.hand.check_q(self.q), dtype=np.float64))
        elif hasattr(self.hand, "point_jacobians"):
            q = _ro(np.array(self.q, dtype=np.float64).reshape(-1))
        else:
            raise DataError(
                f"hand: expected a ParadigmaticHand or an imported hand (handsdvi.devices.hands), "
                f"got {type(self.hand).__name__}"
            )
        contacts = tuple(self.contacts)
        center = np.array(self.center, dtype=np.float64).reshape(-1)
        if center.shape != (3,) or not np.all(np.isfinite(center)):
            raise DataError(f"center: expected 3 finite numbers (m), got {self.center!r}.")
        w = np.array(self.wrench, dtype=np.float64).reshape(-1)
        if w.shape != (6,) or not np.all(np.isfinite(w)):
            raise DataError(
                f"wrench: expected 6 finite numbers (force N then moment N m), got {self.wrench!r}."
            )
        nmin = float(self.normal_min)
        if not (math.isfinite(nmin) and nmin >= 0.0):
            raise DataError(f"normal_min: expected a force >= 0 (N), got {self.normal_min!r}.")
        if self.normal_max is not None and not (
            math.isfinite(float(self.normal_max)) and float(self.normal_max) > nmin
        ):
            raise DataError(
                f"normal_max: expected a force > normal_min = {nmin} (N), got {self.normal_max!r}."
            )
        G = _ro(grasp_matrix(contacts, center))
        J = _ro(hand_jacobian(self.hand, q, contacts))
        U, sv, Vt = (_ro(a) for a in np.linalg.svd(G, full_matrices=True))
        rank = int(np.count_nonzero(sv > RANK_RTOL * sv[0])) if sv[0] > 0 else 0
        _ro(center)
        _ro(w)
        for attr, value in (
            ("q", q),
            ("contacts", contacts),
            ("center", center),
            ("wrench", w),
            ("normal_min", nmin),
            ("G", G),
            ("J", J),
            ("rank_G", rank),
            ("_svd", (U, sv, Vt)),
        ):
            object.__setattr__(self, attr, value)

    @property
    def n_components(self) -> int:
        """Number ``d`` of stacked contact components."""
        return int(self.G.shape[1])


def synergy_matrix(basis: SynergyBasis | ArrayLike, hand: ParadigmaticHand) -> FloatArray:
    """The synergy matrix S (n, k) of a basis, checked against the hand's joints.

    Parameters
    ----------
    basis : SynergyBasis or array_like, shape (n, k)
        A joint-space basis of the hand's ``n`` joints, or the matrix itself.
    hand : ParadigmaticHand

    Returns
    -------
    ndarray, shape (n, k)

    Raises
    ------
    DataError
        A basis of another space or of another number of joints.
    """
    if isinstance(basis, SynergyBasis):
        if basis.space != "joint":
            raise DataError(
                f"basis: expected a joint-space synergy basis, got space {basis.space!r}; "
                "grasp analysis maps synergies through the hand Jacobian."
            )
        S = np.asarray(basis.S, dtype=np.float64)
    else:
        S = np.asarray(basis, dtype=np.float64)
    if S.ndim != 2 or S.shape[0] != hand.n_joints or not np.all(np.isfinite(S)):
        what = getattr(hand, "variant", getattr(hand, "name", "robot"))
        raise DataError(
            f"synergies: expected a finite ({hand.n_joints}, k) matrix for the {what} hand, "
            f"got shape {S.shape}. A 20-row basis (SynGrasp) needs "
            "ParadigmaticHand(variant='20dof'); an imported hand takes its coupling C."
        )
    return S


def _stiffness_mats(
    grasp: Grasp, kc: float | ArrayLike, kq: float | ArrayLike | None
) -> tuple[FloatArray, FloatArray | None]:
    Kc = contact_stiffness(grasp.contacts, kc)
    Kq = None if kq is None else joint_stiffness(kq, grasp.hand.n_joints)
    return Kc, Kq


def _warn_rank(grasp: Grasp, rank: int) -> None:
    if rank < 6:
        warnings.warn(
            f"grasp {grasp.name or '(unnamed)'}: rank G = {rank} < 6, the contacts cannot "
            "resist every wrench (too few or aligned contacts)",
            HandsDviWarning,
            stacklevel=3,
        )


def analyze_grasp(
    grasp: Grasp,
    synergies: SynergyBasis | ArrayLike | None,
    n_synergies: int | None = None,
    *,
    kc: float | ArrayLike = 1000.0,
    kq: float | ArrayLike | None = 1.0,
    kz: float | ArrayLike | None = None,
    method: Method = "auto",
    pyramid_sides: int = 8,
) -> GraspResult:
    """Force-closure and optimal contact forces of a grasp with the first synergies engaged.

    Parameters
    ----------
    grasp : Grasp
    synergies : SynergyBasis or array_like, shape (n, k), or None
        Joint-space synergies; ``None`` = independent joint control (``S = I``, and the
        result's ``n_synergies`` is 0).
    n_synergies : int, optional
        Engage the first ``n_synergies`` columns (1..k); default all.
    kc : float or array_like, shape (nc,), optional
        Contact stiffness (N/m). Default 1000 N/m (1 N/mm, the scale of seed 000 slide 19).
    kq : float or array_like, shape (n,) or (n, n), or None, optional
        Joint stiffness (N m/rad); ``None`` = rigid joints. Default 1 N m/rad.
    kz : float or array_like, optional
        Synergy stiffness; ``None`` (default) = rigid synergies.
    method : {"auto", "socp", "qp", "lp"}, optional
        Optimiser (:func:`~handsdvi.grasp.optimize.optimize_grasp_forces`).
    pyramid_sides : int, optional
        Sides of the linearised cones for ``"qp"``/``"lp"``.

    Returns
    -------
    GraspResult

    Raises
    ------
    DataError
        Bad synergies, counts or stiffness values.
    """
    n = grasp.hand.n_joints
    if synergies is None:
        S = np.eye(n)
        count = 0
    else:
        Sall = synergy_matrix(synergies, grasp.hand)
        k = Sall.shape[1] if n_synergies is None else int(n_synergies)
        if not 1 <= k <= Sall.shape[1]:
            raise DataError(
                f"n_synergies: expected 1..{Sall.shape[1]} (the basis has {Sall.shape[1]} "
                f"synergies), got {n_synergies!r}."
            )
        S = Sall[:, :k]
        count = k
    Kc, Kq = _stiffness_mats(grasp, kc, kq)
    Kz = None if kz is None else synergy_stiffness(kz, S.shape[1])
    C = compliance(Kc, grasp.J, Kq, S, Kz)
    _warn_rank(grasp, grasp.rank_G)
    f_p, _ = _particular(grasp.G, grasp._svd, C, grasp.wrench)
    E = controllable_internal_forces(grasp.G, grasp.J, S, C)
    return optimize_grasp_forces(
        grasp.contacts, grasp.G, grasp.wrench, E, f_p,
        normal_min=grasp.normal_min, normal_max=grasp.normal_max,
        method=method, pyramid_sides=pyramid_sides, n_synergies=count,
    )  # fmt: skip


@dataclass(frozen=True, eq=False)
class SweepResult:
    """Costs and force closure over synergy counts and stiffness values (slides 19-23).

    Attributes
    ----------
    n_synergies : tuple of int
        The synergy counts (columns of the arrays).
    stiffness : tuple of (float, float)
        The ``(kc, kq)`` pairs (rows): contact stiffness (N/m), joint stiffness (N m/rad).
    cost : ndarray, shape (n_stiffness, n_counts)
        ``||lambda||_2`` (N); ``inf`` where not force closure.
    force_closure : ndarray of bool, shape (n_stiffness, n_counts)
    controllable_dim : ndarray of int, shape (n_stiffness, n_counts)
    results : tuple of tuple of GraspResult
        ``results[i][j]`` for stiffness ``i`` and count ``j``.
    """

    n_synergies: tuple[int, ...]
    stiffness: tuple[tuple[float, float], ...]
    cost: FloatArray
    force_closure: NDArray[np.bool_]
    controllable_dim: NDArray[np.int_]
    results: tuple[tuple[GraspResult, ...], ...]

    def first_force_closure(self) -> list[int | None]:
        """Smallest synergy count that is force closure, per stiffness (None if never)."""
        out: list[int | None] = []
        for row in self.force_closure:
            idx = np.flatnonzero(row)
            out.append(self.n_synergies[int(idx[0])] if idx.size else None)
        return out


def synergy_sweep(
    grasp: Grasp,
    synergies: SynergyBasis | ArrayLike,
    n_synergies: Sequence[int] | None = None,
    stiffness: Sequence[tuple[float, float]] = ((1000.0, 1.0),),
    *,
    method: Method = "auto",
    pyramid_sides: int = 8,
) -> SweepResult:
    """Analyse a grasp for several synergy counts and stiffness values (seed 000 slides 19-23).

    Rigid synergies (``Kz = None``): the compliance, the internal-force basis and the particular
    solution depend only on the stiffness, so they are computed once per stiffness pair.

    Parameters
    ----------
    grasp : Grasp
    synergies : SynergyBasis or array_like, shape (n, k)
    n_synergies : sequence of int, optional
        Counts to analyse, each in 1..k; default ``1..k``.
    stiffness : sequence of (kc, kq), optional
        Contact (N/m) and joint (N m/rad) stiffness pairs. Default ``((1000, 1),)``.
    method, pyramid_sides
        As in :func:`analyze_grasp`.

    Returns
    -------
    SweepResult

    Raises
    ------
    DataError
        Bad synergies, counts or stiffness values.
    """
    Sall = synergy_matrix(synergies, grasp.hand)
    k = Sall.shape[1]
    counts = tuple(range(1, k + 1)) if n_synergies is None else tuple(int(c) for c in n_synergies)
    if not counts or any(not 1 <= c <= k for c in counts):
        raise DataError(f"n_synergies: expected counts in 1..{k}, got {n_synergies!r}.")
    pairs = tuple((float(a), float(b)) for a, b in stiffness)
    if not pairs:
        raise DataError("stiffness: expected at least one (kc, kq) pair.")
    _warn_rank(grasp, grasp.rank_G)
    rows: list[tuple[GraspResult, ...]] = []
    for kc, kq in pairs:
        Kc, Kq = _stiffness_mats(grasp, kc, kq)
        C = compliance(Kc, grasp.J, Kq)
        f_p, _ = _particular(grasp.G, grasp._svd, C, grasp.wrench)
        row = []
        for c in counts:
            E = controllable_internal_forces(grasp.G, grasp.J, Sall[:, :c], C)
            row.append(
                optimize_grasp_forces(
                    grasp.contacts,
                    grasp.G,
                    grasp.wrench,
                    E,
                    f_p,
                    normal_min=grasp.normal_min,
                    normal_max=grasp.normal_max,
                    method=method,
                    pyramid_sides=pyramid_sides,
                    n_synergies=c,
                )
            )
        rows.append(tuple(row))
    cost = np.array([[r.cost for r in row] for row in rows])
    fc = np.array([[r.force_closure for r in row] for row in rows], dtype=bool)
    dims = np.array([[r.controllable_dim for r in row] for row in rows], dtype=int)
    return SweepResult(
        n_synergies=counts,
        stiffness=pairs,
        cost=cost,
        force_closure=fc,
        controllable_dim=dims,
        results=tuple(rows),
    )
