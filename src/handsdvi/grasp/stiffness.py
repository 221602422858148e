"""Contact, joint and synergy stiffness; soft synergies; quasi-statics of the grasp.

Constitutive equations (seed 000, slides 9-12), all as small displacements from a reference
grasp in equilibrium:

* contacts (slide 9, penalty formulation): ``d lambda = Kc (J dq - G^T du)``, the contact force
  change grows with the penetration of the link's contact point into the object;
* joints (slide 10): ``tau = Kq (dq_r - dq)``, the joints are springs around their reference;
* soft synergies (slides 11-12): the synergies command the joint *references*,
  ``q_r = q0 + S dsigma`` (:func:`soft_synergy_reference`), and the actual configuration depends
  on the hand-object interaction. A finite synergy stiffness ``Kz`` makes the synergy
  coordinates themselves compliant: ``S^T tau = Kz (dsigma_r - dsigma)``; ``Kz = None`` means
  rigid synergies (``dsigma = dsigma_r``), the model of the slides.

Together with object equilibrium ``G d lambda + dw = 0`` they give the quasi-static solution of
:func:`quasi_static`. The springs are in series, so the compliance seen at the contacts is::

    C = Kc^-1 + J Kq^-1 J^T + J S Kz^-1 S^T J^T          (d, d)

and the grasp stiffness, ``dw = K du`` for fixed synergy references, is::

    K = G C^-1 G^T = G (Kc^-1 + J Kq^-1 J^T + J S Kz^-1 S^T J^T)^-1 G^T     (6, 6)

Units: contact stiffness N/m (translational) and N m/rad (rotational components of soft and
complete contacts), joint stiffness N m/rad, synergy stiffness in (synergy torque) / (synergy
coordinate); compliances are their inverses.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from handsdvi.errors import DataError, HandsDviWarning, ModelError
from handsdvi.grasp.contacts import Contact, contact_offsets

__all__ = [
    "DEFAULT_TORSION_RADIUS",
    "QuasiStatic",
    "compliance",
    "contact_stiffness",
    "grasp_stiffness",
    "joint_stiffness",
    "quasi_static",
    "soft_synergy_reference",
    "synergy_stiffness",
]

FloatArray = NDArray[np.float64]

DEFAULT_TORSION_RADIUS = 0.01
"""m: the rotational contact stiffness defaults to ``kc * DEFAULT_TORSION_RADIUS**2``."""


def _positive(value: float, name: str, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise DataError(f"{name}: expected a number > 0 ({unit}), got {value!r}.")
    v = float(value)
    if not (math.isfinite(v) and v > 0.0):
        raise DataError(
            f"{name}: expected a finite stiffness > 0 ({unit}), got {value!r}; a zero or "
            "infinite spring is not a penalty model."
        )
    return v


def _stiffness_matrix(value: ArrayLike, n: int, name: str, unit: str) -> FloatArray:
    """Scalar, (n,) diagonal or (n, n) SPD -> (n, n), validated."""
    a = np.asarray(value, dtype=np.float64)
    if a.ndim == 0:
        return np.eye(n) * _positive(float(a), name, unit)
    if a.shape == (n,):
        if not np.all(np.isfinite(a)) or np.any(a <= 0.0):
            raise DataError(f"{name}: expected {n} finite stiffnesses > 0 ({unit}), got {a}.")
        return np.diag(a)
    if a.shape == (n, n):
        if not np.all(np.isfinite(a)) or not np.allclose(a, a.T, rtol=1e-10, atol=0.0):
            raise DataError(f"{name}: expected a finite symmetric ({n}, {n}) matrix ({unit}).")
        try:
            np.linalg.cholesky(a)
        except np.linalg.LinAlgError:
            raise DataError(
                f"{name}: the ({n}, {n}) stiffness matrix is not positive definite; every "
                "spring must store energy (check signs and units)."
            ) from None
        return a.copy()
    raise DataError(
        f"{name}: expected a scalar, ({n},) diagonal or ({n}, {n}) matrix ({unit}), got shape "
        f"{a.shape}."
    )


def contact_stiffness(
    contacts: Sequence[Contact],
    kc: float | ArrayLike,
    k_torsion: float | ArrayLike | None = None,
) -> FloatArray:
    """Contact stiffness matrix Kc of the penalty model (seed 000 slide 9).

    Each contact is an isotropic translational spring ``kc_i`` (N/m) on its force components and,
    for soft and complete contacts, a rotational spring ``k_torsion_i`` (N m/rad) on its moment
    components; Kc is block diagonal.

    Parameters
    ----------
    contacts : sequence of Contact
        ``nc`` contacts, ``d`` components.
    kc : float or array_like, shape (nc,)
        Translational stiffness (N/m), > 0, one value or one per contact.
    k_torsion : float or array_like, shape (nc,), optional
        Rotational stiffness (N m/rad), > 0; default ``kc * (0.01 m)**2``.

    Returns
    -------
    ndarray, shape (d, d)
        Kc (diagonal).

    Raises
    ------
    DataError
        Non-positive, non-finite or wrongly shaped values.
    """
    cs = tuple(contacts)
    nc = len(cs)
    k = np.broadcast_to(np.asarray(kc, dtype=np.float64), (nc,)) if np.ndim(kc) == 0 else kc
    kv = np.asarray(k, dtype=np.float64)
    if kv.shape != (nc,) or not np.all(np.isfinite(kv)) or np.any(kv <= 0.0):
        raise DataError(
            f"kc: expected one stiffness > 0 (N/m) or {nc} of them (one per contact), got {kc!r}."
        )
    if k_torsion is None:
        kt = kv * DEFAULT_TORSION_RADIUS**2
    else:
        kt = np.asarray(
            np.broadcast_to(np.asarray(k_torsion, dtype=np.float64), (nc,))
            if np.ndim(k_torsion) == 0
            else k_torsion,
            dtype=np.float64,
        )
        if kt.shape != (nc,) or not np.all(np.isfinite(kt)) or np.any(kt <= 0.0):
            raise DataError(
                f"k_torsion: expected one rotational stiffness > 0 (N m/rad) or {nc}, got "
                f"{k_torsion!r}."
            )
    off = contact_offsets(cs)
    diag = np.empty(off[-1])
    for i in range(nc):
        diag[off[i] : off[i] + 3] = kv[i]
        diag[off[i] + 3 : off[i + 1]] = kt[i]
    return np.diag(diag)


def joint_stiffness(kq: float | ArrayLike, n: int) -> FloatArray:
    """Joint stiffness matrix Kq (seed 000 slide 10), N m/rad.

    Parameters
    ----------
    kq : float or array_like, shape (n,) or (n, n)
        One stiffness for every joint, one per joint, or a symmetric positive definite matrix.
    n : int
        Number of joints.

    Returns
    -------
    ndarray, shape (n, n)

    Raises
    ------
    DataError
        Non-positive, non-finite, non-symmetric or wrongly shaped values.
    """
    return _stiffness_matrix(kq, int(n), "kq", "N m/rad")


def synergy_stiffness(kz: float | ArrayLike, k: int) -> FloatArray:
    """Synergy stiffness matrix Kz, shape (k, k), from a scalar, (k,) or (k, k) SPD value."""
    return _stiffness_matrix(kz, int(k), "kz", "synergy torque per unit sigma")


def _inv_spd(M: FloatArray, name: str) -> FloatArray:
    if np.count_nonzero(M - np.diag(np.diag(M))) == 0:
        return np.diag(1.0 / np.diag(M))
    try:
        cf = scipy.linalg.cho_factor(M)
    except np.linalg.LinAlgError:
        raise DataError(f"{name}: expected a symmetric positive definite stiffness.") from None
    return np.asarray(scipy.linalg.cho_solve(cf, np.eye(M.shape[0])))


def compliance(
    Kc: FloatArray,
    J: FloatArray,
    Kq: FloatArray | None,
    S: FloatArray | None = None,
    Kz: FloatArray | None = None,
) -> FloatArray:
    """Compliance seen at the contacts: ``C = Kc^-1 + J Kq^-1 J^T + J S Kz^-1 S^T J^T``.

    Only the small stiffness matrices (diagonal ones in one step) are inverted; ``C`` itself is
    never inverted here.

    Parameters
    ----------
    Kc : ndarray, shape (d, d)
        Contact stiffness (:func:`contact_stiffness`).
    J : ndarray, shape (d, n)
        Hand Jacobian.
    Kq : ndarray, shape (n, n) or None
        Joint stiffness; ``None`` = rigid joints (no joint term).
    S : ndarray, shape (n, k), optional
        Synergy matrix, needed only with ``Kz``.
    Kz : ndarray, shape (k, k), optional
        Synergy stiffness; ``None`` = rigid synergies (no synergy term).

    Returns
    -------
    ndarray, shape (d, d)
        ``C`` (m/N and rad/(N m)), symmetric positive definite.

    Raises
    ------
    DataError
        Shapes that do not match.
    """
    d, n = J.shape
    if Kc.shape != (d, d):
        raise DataError(f"Kc: expected shape ({d}, {d}) to match J {J.shape}, got {Kc.shape}.")
    C = _inv_spd(Kc, "Kc")
    if Kq is not None:
        if Kq.shape != (n, n):
            raise DataError(f"Kq: expected shape ({n}, {n}) to match J {J.shape}, got {Kq.shape}")
        if np.count_nonzero(Kq - np.diag(np.diag(Kq))) == 0:
            C = C + (J / np.diag(Kq)) @ J.T
        else:
            C = C + J @ _inv_spd(Kq, "Kq") @ J.T
    if Kz is not None:
        if S is None or S.shape[0] != n or Kz.shape != (S.shape[1], S.shape[1]):
            raise DataError(
                f"Kz: expected S of shape ({n}, k) and Kz of shape (k, k); got S "
                f"{None if S is None else S.shape} and Kz {Kz.shape}."
            )
        JS = J @ S
        C = C + JS @ _inv_spd(Kz, "Kz") @ JS.T
    return 0.5 * (C + C.T)


def _cho(C: FloatArray) -> tuple[FloatArray, bool]:
    try:
        return scipy.linalg.cho_factor(C)  # type: ignore[no-any-return]
    except np.linalg.LinAlgError:
        raise ModelError(
            "the contact compliance C is not positive definite; check that every contact "
            "stiffness is finite and > 0."
        ) from None


def grasp_stiffness(G: FloatArray, C: FloatArray) -> FloatArray:
    """Grasp stiffness ``K = G C^-1 G^T`` (6, 6), with ``C`` from :func:`compliance`.

    Parameters
    ----------
    G : ndarray, shape (6, d)
        Grasp matrix.
    C : ndarray, shape (d, d)
        Compliance at the contacts.

    Returns
    -------
    ndarray, shape (6, 6)
        ``dw = K du`` (N/m, N, N m/rad blocks); singular when ``rank G < 6``.
    """
    cf = _cho(C)
    K = G @ scipy.linalg.cho_solve(cf, G.T)
    return np.asarray(0.5 * (K + K.T))


def soft_synergy_reference(q0: ArrayLike, S: ArrayLike, dsigma: ArrayLike) -> FloatArray:
    """Joint references of the soft synergy model, ``q_r = q0 + S dsigma`` (slide 11).

    Parameters
    ----------
    q0 : array_like, shape (n,)
        Reference posture (rad).
    S : array_like, shape (n, k)
        Synergy matrix.
    dsigma : array_like, shape (k,)
        Synergy displacement.

    Returns
    -------
    ndarray, shape (n,)
        ``q_r`` (rad).

    Raises
    ------
    DataError
        Shapes that do not match.
    """
    q = np.asarray(q0, dtype=np.float64)
    Sa = np.asarray(S, dtype=np.float64)
    z = np.asarray(dsigma, dtype=np.float64)
    if Sa.ndim != 2 or q.shape != (Sa.shape[0],) or z.shape != (Sa.shape[1],):
        raise DataError(
            f"expected q0 (n,), S (n, k), dsigma (k,); got {q.shape}, {Sa.shape}, {z.shape}."
        )
    return q + Sa @ z


@dataclass(frozen=True)
class QuasiStatic:
    """Quasi-static response of the hand-object system (small displacements).

    Attributes
    ----------
    du : ndarray, shape (6,)
        Object displacement: translation (m) then rotation (rad) about the object centre.
    dq : ndarray, shape (n,)
        Joint displacement (rad).
    dlam : ndarray, shape (d,)
        Change of the stacked contact components (N, N m).
    dsigma : ndarray, shape (k,)
        Actual synergy displacement (equal to the reference for rigid synergies).
    dq_r : ndarray, shape (n,)
        Joint reference displacement ``S dsigma`` (rad).
    """

    du: FloatArray
    dq: FloatArray
    dlam: FloatArray
    dsigma: FloatArray
    dq_r: FloatArray


def quasi_static(
    G: FloatArray,
    J: FloatArray,
    Kc: FloatArray,
    Kq: FloatArray | None,
    S: FloatArray,
    dsigma_r: ArrayLike,
    dw: ArrayLike,
    Kz: FloatArray | None = None,
) -> QuasiStatic:
    """Solve the hand-object system for a synergy displacement and an external wrench.

    Unknowns ``du`` (6), ``dq`` (n), ``d lambda`` (d), ``dsigma`` (k); equations (seed 000 slides
    8-12)::

        G d lambda + dw = 0                          object equilibrium
        d lambda = Kc (J dq - G^T du)                contact springs
        J^T d lambda = Kq (S dsigma - dq)            joint springs (dq_r = S dsigma)
        S^T J^T d lambda = Kz (dsigma_r - dsigma)    synergy springs (rigid if Kz is None)

    Eliminating ``dq`` and ``dsigma`` gives ``C d lambda = J S dsigma_r - G^T du`` with ``C`` of
    :func:`compliance`, hence ``K du = dw + G C^-1 J S dsigma_r`` with ``K = G C^-1 G^T``.

    Parameters
    ----------
    G : ndarray, shape (6, d)
        Grasp matrix.
    J : ndarray, shape (d, n)
        Hand Jacobian.
    Kc : ndarray, shape (d, d)
        Contact stiffness.
    Kq : ndarray, shape (n, n) or None
        Joint stiffness (None = rigid joints).
    S : ndarray, shape (n, k)
        Engaged synergies.
    dsigma_r : array_like, shape (k,)
        Synergy reference displacement.
    dw : array_like, shape (6,)
        Change of the external wrench on the object (N, N m).
    Kz : ndarray, shape (k, k), optional
        Synergy stiffness (None = rigid synergies).

    Returns
    -------
    QuasiStatic

    Raises
    ------
    DataError
        Shapes that do not match.

    Warns
    -----
    HandsDviWarning
        When ``K`` is singular (``rank G < 6``): the least-squares (minimum-norm) object
        displacement is returned and ``dw`` must lie in the range of ``G``.
    """
    z = np.asarray(dsigma_r, dtype=np.float64)
    w = np.asarray(dw, dtype=np.float64)
    d, n = J.shape
    if G.shape != (6, d) or S.shape[0] != n or z.shape != (S.shape[1],) or w.shape != (6,):
        raise DataError(
            f"expected G (6, {d}), J ({d}, {n}), S ({n}, k), dsigma_r (k,), dw (6,); got "
            f"G {G.shape}, S {S.shape}, dsigma_r {z.shape}, dw {w.shape}."
        )
    C = compliance(Kc, J, Kq, S, Kz)
    cf = _cho(C)
    JSz = J @ (S @ z)
    CiGt = scipy.linalg.cho_solve(cf, G.T)  # (d, 6)
    K = G @ CiGt
    rhs = w + CiGt.T @ JSz
    sv = np.linalg.svd(K, compute_uv=False)
    if sv[-1] <= 1e-12 * sv[0]:
        warnings.warn(
            "the grasp stiffness K is singular (rank G < 6): some object motions are not "
            "restrained; returning the minimum-norm displacement",
            HandsDviWarning,
            stacklevel=2,
        )
        du = np.linalg.lstsq(K, rhs, rcond=1e-12)[0]
    else:
        du = np.linalg.solve(K, rhs)
    dlam = scipy.linalg.cho_solve(cf, JSz - G.T @ du)
    tau = J.T @ dlam
    dsig = z.copy()
    if Kz is not None:
        dsig = z - np.linalg.solve(Kz, S.T @ tau)
    dq_r = S @ dsig
    dq = dq_r.copy()
    if Kq is not None:
        dq = dq_r - np.linalg.solve(Kq, tau)
    return QuasiStatic(du=du, dq=dq, dlam=dlam, dsigma=dsig, dq_r=dq_r)
