"""The synergy basis: a frozen value mapping postures to synergy coordinates and forces back.

A basis holds a mean posture ``mean`` (n,) and a synergy matrix ``S`` (n, k) whose columns are
postural synergies. Postures and synergy coordinates are related by (seed 003 eq. 12; seed 001
eq. 2)::

    X = mean + S sigma            (reconstruction)
    sigma = S^+ (X - mean)        (projection; S^+ = S^T when S is orthonormal)

and forces by power continuity (seed 001 eq. 3-7): with ``X_dot = S sigma_dot`` the power
``F^T X_dot`` equals ``z^T sigma_dot`` exactly when::

    z = S^T F                     (force_to_synergy, eq. 6)
    F = S^-T z                    (force_from_synergy, eq. 7; square, invertible S)

For a truncated basis (k < n) ``S^-T`` does not exist; ``force_from_synergy`` then returns the
minimum-norm Cartesian/joint force that produces ``z``, ``F = (S^T)^+ z = (S^+)^T z``. It satisfies
``S^T F = z`` exactly, so the power balance still holds for every motion inside the synergy
subspace. For an orthonormal basis ``(S^+)^T = S``, which is the map used in seed 001 eq. 7.

Sign rule. An SVD fixes each synergy only up to sign. :meth:`SynergyBasis.fit` makes the entry of
largest magnitude of every column positive (the first such entry on ties). Use
:meth:`SynergyBasis.orient` to impose a physical convention instead, e.g. that closing the hand
increases ``sigma_1``.
"""

from __future__ import annotations

import os
import warnings
from dataclasses import dataclass, field
from typing import Literal, cast, get_args

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handsdvi.errors import DataError, HandsDviWarning

__all__ = ["Space", "SynergyBasis"]

Space = Literal["joint", "cartesian", "actuator"]
_SPACES: tuple[str, ...] = get_args(Space)
_ORTHO_TOL = 1e-9

FloatArray = NDArray[np.float64]


def _readonly(a: ArrayLike, name: str, ndim: int) -> FloatArray:
    try:
        arr = np.array(a, dtype=np.float64, copy=True, order="C")
    except (TypeError, ValueError) as e:
        raise DataError(f"{name}: expected a numeric array, got {type(a).__name__}") from e
    if arr.ndim != ndim:
        raise DataError(f"{name}: expected a {ndim}-D array, got shape {arr.shape}")
    arr.setflags(write=False)
    return arr


def _check_finite(arr: FloatArray, name: str) -> None:
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))
        raise DataError(
            f"{name}: expected finite values, found {len(bad)} non-finite "
            f"(first at index {tuple(int(i) for i in bad[0])})"
        )


def _sign_fix(S: FloatArray) -> FloatArray:
    """Flip columns so that each column's largest-magnitude entry is positive."""
    idx = np.argmax(np.abs(S), axis=0)
    signs = np.sign(S[idx, np.arange(S.shape[1])])
    signs[signs == 0] = 1.0
    return cast(FloatArray, S * signs)


@dataclass(frozen=True, eq=False)
class SynergyBasis:
    """Postural synergies of one hand in one coordinate space (a frozen value).

    Parameters
    ----------
    mean : (n,) array
        Mean posture (rad for ``space="joint"``, m for ``"cartesian"``, rad for ``"actuator"``).
    S : (n, k) array
        Synergy matrix, one synergy per column, full column rank, k <= n.
    variances : (k,) array
        Variance of the data along each synergy (units of ``mean`` squared); NaN when unknown
        (a basis given as a matrix, see :meth:`from_matrix`).
    explained_variance_ratio : (k,) array
        Fraction of the data's total variance explained by each synergy (seed 003 eq. 8); a
        truncated basis keeps the ratios to the total, so they sum to less than 1. NaN when unknown.
    names : tuple of str
        The n coordinate names (joint names, ``"thumb_x"``, ...).
    space : {"joint", "cartesian", "actuator"}
        Which space the coordinates live in.
    n_samples : int
        Number of samples the basis was fitted on (0 when not fitted from data).

    Attributes
    ----------
    P : (k, n) array
        Left inverse ``S^+`` used by :meth:`project` and :meth:`force_from_synergy`
        (equal to ``S^T`` when ``orthonormal``).
    orthonormal : bool
        Whether ``S^T S = I`` to 1e-9.
    """

    mean: FloatArray
    S: FloatArray
    variances: FloatArray
    explained_variance_ratio: FloatArray
    names: tuple[str, ...]
    space: Space = "joint"
    n_samples: int = 0
    P: FloatArray = field(init=False, repr=False)
    orthonormal: bool = field(init=False)
    _offset: FloatArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        mean = _readonly(self.mean, "mean", 1)
        S = _readonly(self.S, "S", 2)
        n, k = S.shape
        if mean.shape != (n,):
            raise DataError(f"mean: expected shape ({n},) to match S {S.shape}, got {mean.shape}")
        if k < 1 or k > n:
            raise DataError(f"S: expected 1 <= k <= n columns, got shape {S.shape}")
        _check_finite(mean, "mean")
        _check_finite(S, "S")
        var = _readonly(self.variances, "variances", 1)
        evr = _readonly(self.explained_variance_ratio, "explained_variance_ratio", 1)
        for name, a in (("variances", var), ("explained_variance_ratio", evr)):
            if a.shape != (k,):
                raise DataError(f"{name}: expected shape ({k},), got {a.shape}")
            if np.any(np.isinf(a)) or (np.any(np.isnan(a)) and not np.all(np.isnan(a))):
                raise DataError(f"{name}: expected finite values (or all NaN = unknown), got {a}")
        names = tuple(str(s) for s in self.names)
        if len(names) != n:
            raise DataError(f"names: expected {n} names (one per row of S), got {len(names)}")
        if self.space not in _SPACES:
            raise DataError(f"space: expected one of {_SPACES}, got {self.space!r}")
        sv = np.linalg.svd(S, compute_uv=False)
        if sv[-1] <= 1e-12 * max(sv[0], 1e-300):
            raise DataError(
                f"S: expected full column rank {k}, got singular values {np.round(sv, 12)}; "
                "drop the dependent columns"
            )
        ortho = bool(np.allclose(S.T @ S, np.eye(k), atol=_ORTHO_TOL, rtol=0.0))
        P = np.ascontiguousarray(S.T if ortho else np.linalg.pinv(S))
        P.setflags(write=False)
        offset = P @ mean
        offset.setflags(write=False)
        for attr, value in (
            ("mean", mean),
            ("S", S),
            ("variances", var),
            ("explained_variance_ratio", evr),
            ("names", names),
            ("n_samples", int(self.n_samples)),
            ("P", P),
            ("orthonormal", ortho),
            ("_offset", offset),
        ):
            object.__setattr__(self, attr, value)

    # ------------------------------------------------------------------ construction
    @classmethod
    def fit(
        cls,
        X: ArrayLike,
        n_components: int | None = None,
        names: tuple[str, ...] | list[str] | None = None,
        space: Space = "joint",
    ) -> SynergyBasis:
        """Fit synergies by SVD of the mean-centred data (seed 003 eq. 5-10; seed 001 §3.2).

        ``X - mean = U A V^T``; the synergies are the columns of V (unit norm, sorted by
        decreasing singular value), the variance along synergy c is ``lambda_c^2 / (N - 1)``
        and its explained ratio ``lambda_c^2 / sum(lambda^2)`` (seed 003 eq. 8).

        Parameters
        ----------
        X : (N, n) array
            N postures of n coordinates, finite.
        n_components : int, optional
            Number k of synergies kept; default ``min(N - 1, n)``.
        names : sequence of str, optional
            Coordinate names; default ``x0 .. x{n-1}``.
        space : {"joint", "cartesian", "actuator"}
            Space of the coordinates.

        Returns
        -------
        SynergyBasis
            Orthonormal basis, signs fixed by the rule in the module docstring.

        Raises
        ------
        DataError
            X not 2-D, non-finite, fewer than 2 samples, all rows identical, or ``n_components``
            out of range.
        """
        try:
            Xa = np.asarray(X, dtype=np.float64)
        except (TypeError, ValueError) as e:
            raise DataError(f"X: expected a numeric (N, n) array, got {type(X).__name__}") from e
        if Xa.ndim != 2:
            raise DataError(f"X: expected a 2-D (samples, coordinates) array, got shape {Xa.shape}")
        N, n = Xa.shape
        if N < 2:
            raise DataError(f"X: need at least 2 samples to compute a variance, got {N}")
        if n < 1:
            raise DataError("X: expected at least one coordinate column, got 0")
        finite = np.isfinite(Xa)
        if not finite.all():
            rows = np.flatnonzero(~finite.all(axis=1))
            raise DataError(
                f"X: expected finite values, found {rows.size} rows with NaN/Inf "
                f"(first rows {rows[:5].tolist()}); drop them first (CLI: --drop-nonfinite)"
            )
        k_max = min(N - 1, n)
        k = k_max if n_components is None else int(n_components)
        if not 1 <= k <= k_max:
            raise DataError(
                f"n_components: expected 1..{k_max} for {N} samples of {n} coordinates, got {k}"
            )
        names_t = tuple(f"x{i}" for i in range(n)) if names is None else tuple(names)
        if len(names_t) != n:
            raise DataError(f"names: expected {n} names, got {len(names_t)}")
        mean = Xa.mean(axis=0)
        Xc = Xa - mean
        const = np.flatnonzero(np.ptp(Xa, axis=0) == 0.0)
        if const.size:
            warnings.warn(
                f"constant columns carry no variance: {[names_t[i] for i in const]}",
                HandsDviWarning,
                stacklevel=2,
            )
        _, sv, Vt = np.linalg.svd(Xc, full_matrices=False)
        total = float(np.sum(sv**2))
        if total == 0.0:
            raise DataError("X: all rows are identical; there is no variance to decompose")
        S = _sign_fix(np.ascontiguousarray(Vt[:k].T))
        return cls(
            mean=mean,
            S=S,
            variances=sv[:k] ** 2 / (N - 1),
            explained_variance_ratio=sv[:k] ** 2 / total,
            names=names_t,
            space=space,
            n_samples=N,
        )

    @classmethod
    def from_matrix(
        cls,
        S: ArrayLike,
        mean: ArrayLike,
        names: tuple[str, ...] | list[str] | None = None,
        space: Space = "joint",
        variances: ArrayLike | None = None,
        explained_variance_ratio: ArrayLike | None = None,
    ) -> SynergyBasis:
        """Wrap a given synergy matrix, possibly non-orthonormal (e.g. SynGrasp's 20 x 15).

        The columns are kept exactly as given (not normalised), so that synergy coordinates
        mean what they meant to the source. Projection then uses the pseudo-inverse
        ``sigma = S^+ (X - mean)`` (the least-squares coordinates) and ``force_from_synergy``
        uses ``(S^+)^T``; see the module docstring.

        Parameters
        ----------
        S : (n, k) array
            Synergy matrix, full column rank.
        mean : (n,) array
            Mean (reference) posture.
        names, space
            As in :class:`SynergyBasis`.
        variances, explained_variance_ratio : (k,) arrays, optional
            Known figures; NaN (unknown) by default.

        Returns
        -------
        SynergyBasis

        Raises
        ------
        DataError
            Shapes inconsistent, non-finite values or rank-deficient S.
        """
        S_arr = np.asarray(S, dtype=np.float64)
        if S_arr.ndim != 2:
            raise DataError(f"S: expected a 2-D (n, k) matrix, got shape {S_arr.shape}")
        n, k = S_arr.shape
        nan = np.full(k, np.nan)
        return cls(
            mean=np.asarray(mean, dtype=np.float64).reshape(-1),
            S=S_arr,
            variances=nan if variances is None else np.asarray(variances, dtype=np.float64),
            explained_variance_ratio=(
                nan
                if explained_variance_ratio is None
                else np.asarray(explained_variance_ratio, dtype=np.float64)
            ),
            names=tuple(f"x{i}" for i in range(n)) if names is None else tuple(names),
            space=space,
        )

    # ------------------------------------------------------------------ shape
    @property
    def n_dims(self) -> int:
        """Number n of coordinates."""
        return int(self.S.shape[0])

    @property
    def n_components(self) -> int:
        """Number k of synergies."""
        return int(self.S.shape[1])

    @property
    def cumulative(self) -> FloatArray:
        """(k,) cumulative explained variance ratio (seed 003 eq. 9)."""
        return cast(FloatArray, np.cumsum(self.explained_variance_ratio))

    def _check_last(self, a: FloatArray, size: int, what: str) -> None:
        if a.ndim not in (1, 2) or a.shape[-1] != size:
            raise DataError(f"{what}: expected shape ({size},) or (N, {size}), got {a.shape}")

    # ------------------------------------------------------------------ postures
    def project(self, X: ArrayLike, out: FloatArray | None = None) -> FloatArray:
        """Synergy coordinates of postures, ``sigma = S^+ (X - mean)`` (seed 001 eq. 2).

        Parameters
        ----------
        X : (n,) or (N, n) array
            Posture(s).
        out : (k,) float64 array, optional
            Preallocated result for a single posture: the call then allocates nothing and
            performs no validation (the 1 kHz hot path).

        Returns
        -------
        (k,) or (N, k) array
            Synergy coordinates.

        Raises
        ------
        DataError
            X has the wrong shape (only when ``out`` is not given).
        """
        if out is not None:
            np.dot(self.P, X, out=out)
            np.subtract(out, self._offset, out=out)
            return out
        Xa = np.asarray(X, dtype=np.float64)
        self._check_last(Xa, self.n_dims, "X")
        return Xa @ self.P.T - self._offset

    def project_velocity(self, X_dot: ArrayLike) -> FloatArray:
        """Synergy velocities ``sigma_dot = S^+ X_dot`` (seed 001 eq. 3).

        ``X_dot`` (n,) or (N, n) gives (k,) or (N, k); no mean is subtracted.
        """
        Xa = np.asarray(X_dot, dtype=np.float64)
        self._check_last(Xa, self.n_dims, "X_dot")
        return Xa @ self.P.T

    def reconstruct(self, sigma: ArrayLike, k: int | None = None) -> FloatArray:
        """Postures from synergy coordinates, ``X = mean + S[:, :k] sigma[:k]`` (seed 003 eq. 12).

        Parameters
        ----------
        sigma : (m,) or (N, m) array
            Coordinates of the first m <= n_components synergies.
        k : int, optional
            Use only the first k coordinates (k <= m); default all m.

        Returns
        -------
        (n,) or (N, n) array

        Raises
        ------
        DataError
            sigma has more coordinates than the basis has synergies, or k out of range.
        """
        s = np.asarray(sigma, dtype=np.float64)
        if s.ndim not in (1, 2) or s.shape[-1] > self.n_components:
            raise DataError(
                f"sigma: expected shape (m,) or (N, m) with m <= {self.n_components}, got {s.shape}"
            )
        m = s.shape[-1]
        kk = m if k is None else int(k)
        if not 0 <= kk <= m:
            raise DataError(f"k: expected 0..{m} (coordinates given), got {k}")
        return self.mean + s[..., :kk] @ self.S[:, :kk].T

    # ------------------------------------------------------------------ forces
    def force_to_synergy(self, F: ArrayLike) -> FloatArray:
        """Synergy forces ``z = S^T F`` (seed 001 eq. 6); (n,)|(N, n) -> (k,)|(N, k)."""
        Fa = np.asarray(F, dtype=np.float64)
        self._check_last(Fa, self.n_dims, "F")
        return Fa @ self.S

    def force_from_synergy(self, z: ArrayLike, out: FloatArray | None = None) -> FloatArray:
        """Forces from synergy forces, ``F = S^-T z`` (seed 001 eq. 7).

        For k < n (or a non-orthonormal S) this is ``F = (S^+)^T z``, the minimum-norm force
        with ``S^T F = z``; for an orthonormal basis it equals ``S z``.

        Parameters
        ----------
        z : (k,) or (N, k) array
            Synergy forces (N or N m, as the space's generalised force).
        out : (n,) float64 array, optional
            Preallocated result for a single z: no allocation, no validation (hot path).

        Returns
        -------
        (n,) or (N, n) array

        Raises
        ------
        DataError
            z has the wrong shape (only when ``out`` is not given).
        """
        if out is not None:
            np.dot(z, self.P, out=out)
            return out
        za = np.asarray(z, dtype=np.float64)
        self._check_last(za, self.n_components, "z")
        return za @ self.P

    # ------------------------------------------------------------------ derived bases
    def truncate(self, k: int) -> SynergyBasis:
        """The basis of the first k synergies (ratios stay relative to the full data)."""
        if not 1 <= int(k) <= self.n_components:
            raise DataError(f"k: expected 1..{self.n_components}, got {k}")
        k = int(k)
        return SynergyBasis(
            mean=self.mean,
            S=self.S[:, :k],
            variances=self.variances[:k],
            explained_variance_ratio=self.explained_variance_ratio[:k],
            names=self.names,
            space=self.space,
            n_samples=self.n_samples,
        )

    def orient(self, direction: ArrayLike, component: int = 0) -> SynergyBasis:
        """Flip synergy ``component`` so that it points along ``direction``.

        Use it to fix the physical meaning of a sign, e.g. ``orient(closing)`` with ``closing``
        the (n,) displacement that closes the hand, so that closing increases ``sigma_1``.

        Parameters
        ----------
        direction : (n,) array
            A displacement in the basis' coordinates; only its sign along the synergy matters.
        component : int
            Index of the synergy to orient (0 = first).

        Returns
        -------
        SynergyBasis
            A basis with ``S[:, component] @ direction > 0`` (itself unchanged if already so).

        Raises
        ------
        DataError
            Bad shape, non-finite values, bad index, or a direction (nearly) orthogonal to the
            synergy, which cannot decide a sign.
        """
        d = np.asarray(direction, dtype=np.float64)
        if d.shape != (self.n_dims,) or not np.all(np.isfinite(d)):
            raise DataError(f"direction: expected a finite ({self.n_dims},) vector, got {d.shape}")
        if not 0 <= component < self.n_components:
            raise DataError(f"component: expected 0..{self.n_components - 1}, got {component}")
        col = self.S[:, component]
        dot = float(col @ d)
        if abs(dot) <= 1e-9 * np.linalg.norm(col) * max(float(np.linalg.norm(d)), 1e-300):
            raise DataError(
                f"direction is orthogonal to synergy {component + 1}: it cannot fix its sign; "
                "pass a direction with a component along the synergy"
            )
        if dot > 0:
            return self
        S = self.S.copy()
        S[:, component] *= -1.0
        return SynergyBasis(
            mean=self.mean,
            S=S,
            variances=self.variances,
            explained_variance_ratio=self.explained_variance_ratio,
            names=self.names,
            space=self.space,
            n_samples=self.n_samples,
        )

    # ------------------------------------------------------------------ files
    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the basis atomically in the versioned handsdvi format (see ``fileformat``)."""
        from handsdvi.synergy.fileformat import save_basis

        save_basis(self, path)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> SynergyBasis:
        """Read a basis written by :meth:`save`; raises ``CalibrationError`` on a bad file."""
        from handsdvi.synergy.fileformat import load_basis

        return load_basis(path)
