"""Operator calibration of the synergy port (seed 001 §3.2, §5; seed 002 §II-B2, App. D).

A :class:`Calibration` is what the bilateral port needs of one operator:

* a Cartesian synergy basis ``S_x`` of the fingertips (thumb, index, middle; 9-D): either the
  operator's own (the *full* procedure, seed 001 §3.2: 57 imagined grasps x 5 repetitions,
  fitted by :meth:`SynergyBasis.fit`), or a reference operator's reused (the *simplified*
  procedure, seed 001 §5, where only the next two items are recorded);
* the coordinates ``sigma_1`` of the open and of the closed hand, which normalise the first
  synergy coordinate to the slave's closure range ``u = (sigma_1 - sigma_1,open) /
  (sigma_1,closed - sigma_1,open)`` (0 open, 1 closed);
* the PC1 setpoint database of seed 002 §II-B2: ``n`` (100) synergy poses ``sigma`` recorded
  while the operator closes the hand along the first synergy, indexed by ``u``; the impedance
  force law reads the virtual slave pose from it.

The basis is oriented so that closing the hand increases ``sigma_1`` (from the open to the
closed pose). Calibrations are saved in a versioned, checksummed file
(:mod:`handsdvi.synergy.archive`, format ``handsdvi.calibration``).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handsdvi.errors import CalibrationError, DataError
from handsdvi.synergy.archive import header_field, member, read_archive, write_archive
from handsdvi.synergy.basis import SynergyBasis
from handsdvi.synergy.fileformat import basis_arrays, basis_from_arrays, checked_basis_arrays

__all__ = [
    "CALIBRATION_FORMAT",
    "Calibration",
    "calibrate_full",
    "calibrate_simplified",
    "load_calibration",
    "save_calibration",
    "setpoint_database",
]

CALIBRATION_FORMAT = "handsdvi.calibration"
CALIBRATION_VERSION = 1
_FIELDS = ("format", "version", "user", "sigma1_open", "sigma1_closed", "space", "n_samples")
_MEMBERS = (
    "basis_mean",
    "basis_S",
    "basis_variances",
    "basis_explained_variance_ratio",
    "basis_names",
    "database",
)
FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class Calibration:
    """One operator's calibration of the synergy port (a frozen value).

    Parameters
    ----------
    basis : SynergyBasis
        Cartesian fingertip synergies (n = 3m coordinates, k synergies), closing increases
        ``sigma_1``.
    sigma1_open, sigma1_closed : float
        ``sigma_1`` of the open and of the closed hand (m), ``sigma1_closed > sigma1_open``.
    database : (n_db, k) array
        PC1 setpoint database: the synergy pose at closure ``u = i / (n_db - 1)``.
    user : str
        Operator name.

    Raises
    ------
    CalibrationError
        Open and closed poses coincide (or are reversed), or the database does not match the
        basis.
    """

    basis: SynergyBasis
    sigma1_open: float
    sigma1_closed: float
    database: FloatArray
    user: str = "operator"
    _inv_range: float = field(init=False, repr=False)
    spans: FloatArray = field(init=False, repr=False)
    _steps: FloatArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        lo, hi = float(self.sigma1_open), float(self.sigma1_closed)
        span = hi - lo
        scale = max(abs(lo), abs(hi), 1e-3)
        if not (math.isfinite(lo) and math.isfinite(hi)) or span <= 1e-6 * scale:
            raise CalibrationError(
                f"open and closed poses coincide or are reversed (sigma_1 open {lo:.6g}, "
                f"closed {hi:.6g}): record the open hand and a closed fist again"
            )
        db = np.array(self.database, dtype=np.float64)
        if db.ndim != 2 or db.shape[1] != self.basis.n_components or db.shape[0] < 2:
            raise CalibrationError(
                f"database: expected (n_db >= 2, {self.basis.n_components}) setpoints, "
                f"got {db.shape}"
            )
        if not np.all(np.isfinite(db)):
            raise CalibrationError("database: expected finite setpoints, found NaN/Inf")
        db.setflags(write=False)
        object.__setattr__(self, "database", db)
        object.__setattr__(self, "sigma1_open", lo)
        object.__setattr__(self, "sigma1_closed", hi)
        object.__setattr__(self, "_inv_range", 1.0 / span)
        steps = np.diff(db, axis=0)  # (n_db - 1, k): the interpolation in one multiply-add
        steps.setflags(write=False)
        object.__setattr__(self, "_steps", steps)
        var = np.asarray(self.basis.variances, dtype=np.float64)
        spans = 4.0 * np.sqrt(np.maximum(var, 0.0))
        spans[0] = span
        spans[spans <= 0.0] = 1.0  # a synergy of no variance: any unit
        spans.setflags(write=False)
        object.__setattr__(self, "spans", spans)

    def normalise(self, sigma: FloatArray, out: FloatArray) -> FloatArray:
        """The slave's coordinates ``u`` (``out.size`` of them) of a synergy pose (not clamped).

        ``u_1`` is :meth:`closure`; ``u_i = 0.5 + sigma_i / span_i`` for ``i >= 2``, with
        ``span_i`` four standard deviations of that synergy over the calibration grasps
        (:attr:`spans`): plus and minus two of them are 1 and 0. Hot path (no allocation).
        """
        out[0] = (sigma[0] - self.sigma1_open) * self._inv_range
        if out.size > 1:
            k = out.size
            np.divide(sigma[1:k], self.spans[1:k], out=out[1:])
            out[1:] += 0.5
        return out

    def pose(self, u: FloatArray, out: FloatArray) -> FloatArray:
        """The synergy pose (basis ``k``) of slave coordinates ``u`` (inverse of :meth:`normalise`).

        The database's pose at closure ``u_1`` with ``sigma_i = (u_i - 0.5) span_i`` for the
        slave's other coordinates (hot path).
        """
        self.setpoint(float(u[0]), out=out)
        if u.size > 1:
            k = u.size
            np.subtract(u[1:], 0.5, out=out[1:k])
            out[1:k] *= self.spans[1:k]
        return out

    def closure(self, sigma1: float) -> float:
        """Normalised closure ``u`` of a ``sigma_1`` (not clamped; hot path)."""
        return (sigma1 - self.sigma1_open) * self._inv_range

    def setpoint(self, u: float, out: FloatArray | None = None) -> FloatArray:
        """The database pose at closure ``u`` (clamped to [0, 1], linear interpolation).

        With ``out`` ((k,) float64) nothing is allocated (hot path).
        """
        db, ddb = self.database, self._steps
        x = min(max(u, 0.0), 1.0) * ddb.shape[0]
        i = min(int(x), ddb.shape[0] - 1)
        res = np.empty(db.shape[1]) if out is None else out
        np.multiply(ddb[i], x - i, out=res)
        res += db[i]
        return res

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write atomically (see :func:`save_calibration`)."""
        save_calibration(self, path)


def setpoint_database(
    basis: SynergyBasis,
    sigma1_open: float,
    sigma1_closed: float,
    motion: ArrayLike | None = None,
    n: int = 100,
) -> FloatArray:
    """Build the PC1 setpoint database (seed 002 §II-B2) from a closing motion.

    The motion's fingertip vectors are projected on the basis, binned by their closure ``u``
    into ``n`` bins over [0, 1] and averaged; empty bins are filled by linear interpolation
    along ``u``. Without a motion, the database is the straight line between the poses
    ``sigma_1 = open`` and ``sigma_1 = closed`` along the first synergy.

    Parameters
    ----------
    basis : SynergyBasis
    sigma1_open, sigma1_closed : float
    motion : (N, 3m) array, optional
        Fingertip vectors of a slow open -> closed motion along the first synergy.
    n : int
        Number of setpoints (seed 002: 100).

    Returns
    -------
    (n, k) array

    Raises
    ------
    DataError
        Bad shapes, non-finite values, or a motion that does not span the closure range.
    """
    k = basis.n_components
    if int(n) < 2:
        raise DataError(f"n: expected at least 2 setpoints, got {n}")
    u_grid = np.linspace(0.0, 1.0, int(n))
    if motion is None:
        db = np.zeros((int(n), k))
        db[:, 0] = sigma1_open + u_grid * (sigma1_closed - sigma1_open)
        return db
    X = np.asarray(motion, dtype=np.float64)
    if X.ndim != 2 or X.shape[1] != basis.n_dims or not np.all(np.isfinite(X)):
        raise DataError(
            f"motion: expected a finite (N, {basis.n_dims}) array of fingertip vectors, got "
            f"shape {X.shape}"
        )
    sig = basis.project(X)
    u = (sig[:, 0] - sigma1_open) / (sigma1_closed - sigma1_open)
    idx = np.clip(np.rint(u * (n - 1)).astype(int), 0, n - 1)
    counts = np.bincount(idx, minlength=n)
    if np.count_nonzero(counts) < max(2, n // 4):
        raise DataError(
            f"motion: covers only {np.count_nonzero(counts)} of {n} closure bins; record a "
            "slow closure from the open hand to the closed fist"
        )
    db = np.zeros((int(n), k))
    for c in range(k):
        sums = np.bincount(idx, weights=sig[:, c], minlength=n)
        filled = counts > 0
        db[:, c] = np.interp(u_grid, u_grid[filled], sums[filled] / counts[filled])
    return db


def _open_closed(
    basis: SynergyBasis, X_open: ArrayLike, X_closed: ArrayLike
) -> tuple[float, float]:
    xo = np.asarray(X_open, dtype=np.float64).reshape(-1)
    xc = np.asarray(X_closed, dtype=np.float64).reshape(-1)
    for name, x in (("X_open", xo), ("X_closed", xc)):
        if x.shape != (basis.n_dims,) or not np.all(np.isfinite(x)):
            raise DataError(
                f"{name}: expected a finite ({basis.n_dims},) fingertip vector, got shape {x.shape}"
            )
    if float(np.linalg.norm(xc - xo)) < 1e-6:
        raise CalibrationError(
            "open and closed poses coincide (fingertips moved less than 1 um): record the "
            "open hand and a closed fist again"
        )
    return float(basis.project(xo)[0]), float(basis.project(xc)[0])


def calibrate_full(
    X: ArrayLike,
    X_open: ArrayLike,
    X_closed: ArrayLike,
    motion: ArrayLike | None = None,
    user: str = "operator",
    n_components: int | None = None,
    names: tuple[str, ...] | None = None,
) -> Calibration:
    """The full procedure (seed 001 §3.2): the operator's own fingertip synergies.

    Parameters
    ----------
    X : (N, 3m) array
        Fingertip vectors of the calibration grasps (seed 001: 57 imagined grasps x 5).
    X_open, X_closed : (3m,) arrays
        Open hand and closed fist.
    motion : (M, 3m) array, optional
        A slow closure along the first synergy for the setpoint database.
    user : str
    n_components : int, optional
    names : tuple of str, optional

    Returns
    -------
    Calibration
    """
    basis = SynergyBasis.fit(X, n_components=n_components, names=names, space="cartesian")
    xo = np.asarray(X_open, dtype=np.float64).reshape(-1)
    xc = np.asarray(X_closed, dtype=np.float64).reshape(-1)
    if xo.shape == xc.shape and float(np.linalg.norm(xc - xo)) >= 1e-6:
        basis = basis.orient(xc - xo)
    return calibrate_simplified(basis, X_open, X_closed, motion, user)


def calibrate_simplified(
    basis: SynergyBasis,
    X_open: ArrayLike,
    X_closed: ArrayLike,
    motion: ArrayLike | None = None,
    user: str = "operator",
) -> Calibration:
    """The simplified procedure (seed 001 §5): a reference basis, this operator's range.

    Parameters
    ----------
    basis : SynergyBasis
        A (reference) Cartesian basis, closing increases ``sigma_1``.
    X_open, X_closed : (3m,) arrays
        This operator's open hand and closed fist.
    motion : (M, 3m) array, optional
        This operator's slow closure, for the setpoint database (seed 002 App. D).
    user : str

    Returns
    -------
    Calibration

    Raises
    ------
    CalibrationError
        Open and closed poses coincide, or closing decreases ``sigma_1`` of this basis.
    """
    lo, hi = _open_closed(basis, X_open, X_closed)
    return Calibration(basis, lo, hi, setpoint_database(basis, lo, hi, motion), user)


def save_calibration(cal: Calibration, path: str | os.PathLike[str]) -> None:
    """Write a calibration atomically (format ``handsdvi.calibration`` version 1)."""
    meta: dict[str, Any] = {
        "format": CALIBRATION_FORMAT,
        "version": CALIBRATION_VERSION,
        "user": cal.user,
        "sigma1_open": cal.sigma1_open,
        "sigma1_closed": cal.sigma1_closed,
        "space": cal.basis.space,
        "n_samples": cal.basis.n_samples,
    }
    arrays = basis_arrays(cal.basis, prefix="basis_")
    arrays["database"] = cal.database
    write_archive(path, meta, arrays, _FIELDS)


def load_calibration(path: str | os.PathLike[str]) -> Calibration:
    """Read a calibration; a missing file names the command that makes one.

    Raises
    ------
    CalibrationError
        Missing, truncated, corrupted, foreign, newer or inconsistent file.
    """
    meta, arrays = read_archive(
        path,
        CALIBRATION_FORMAT,
        CALIBRATION_VERSION,
        _FIELDS,
        _MEMBERS,
        "calibration",
        "make one with `handsdvi calibrate --user NAME --simplified`",
    )
    what = "calibration"
    try:
        basis = basis_from_arrays(
            checked_basis_arrays(arrays, path, what, prefix="basis_"),
            header_field(meta, "space", "str", path, what),
            header_field(meta, "n_samples", "int", path, what),
            prefix="basis_",
        )
        return Calibration(
            basis,
            header_field(meta, "sigma1_open", "float", path, what),
            header_field(meta, "sigma1_closed", "float", path, what),
            member(arrays, "database", "f", path, what),
            header_field(meta, "user", "str", path, what),
        )
    except (ValueError, ArithmeticError) as e:  # DataError; numpy's LinAlgError
        raise CalibrationError(f"{path}: inconsistent calibration: {e}") from e
