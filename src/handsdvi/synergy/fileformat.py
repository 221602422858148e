"""The synergy basis file format (``.npz``), version 1.

A basis file is an uncompressed NumPy ``.npz`` archive (a ZIP file, readable without handsdvi by
``numpy.load(path, allow_pickle=False)``) holding these members:

==============================  =======================================================
member                          content
==============================  =======================================================
``header``                      0-d unicode array: a JSON object (below)
``mean``                        (n,) float64
``S``                           (n, k) float64, one synergy per column
``variances``                   (k,) float64 (NaN = unknown)
``explained_variance_ratio``    (k,) float64 (NaN = unknown)
``names``                       (n,) unicode
==============================  =======================================================

The header JSON has ``format`` (always ``"handsdvi.synergy_basis"``), ``version`` (integer,
currently 1), ``space``, ``n_samples``, ``writer`` (the handsdvi version that wrote it) and
``checksum``: ``"sha256:"`` + the hex SHA-256 of, in this order, the header fields
``format``, ``version``, ``space``, ``n_samples`` (as a compact JSON list), then for each array
member above in table order its name, dtype, shape and little-endian C-order bytes.

Files are written atomically (temporary sibling + rename). Reading rejects, with a
:class:`~handsdvi.errors.CalibrationError` naming the case: a missing file; a file that is not a
ZIP archive (foreign); a truncated or damaged archive (ZIP CRC errors included); an archive
without the handsdvi header (foreign, e.g. a data ``.npz``); a header of another format; a newer
format version; missing members; a checksum mismatch (modified or damaged content).
"""

from __future__ import annotations

import hashlib
import json
import os
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

from handsdvi._atomic import atomic_write
from handsdvi.errors import CalibrationError, DataError
from handsdvi.synergy.basis import SynergyBasis

__all__ = ["FORMAT_NAME", "FORMAT_VERSION", "load_basis", "save_basis"]

FORMAT_NAME = "handsdvi.synergy_basis"
FORMAT_VERSION = 1
_ARRAYS = ("mean", "S", "variances", "explained_variance_ratio", "names")


def _checksum(meta: dict[str, Any], arrays: dict[str, np.ndarray]) -> str:
    h = hashlib.sha256()
    fields = [meta["format"], meta["version"], meta["space"], meta["n_samples"]]
    h.update(json.dumps(fields, separators=(",", ":")).encode())
    for name in _ARRAYS:
        a = np.ascontiguousarray(arrays[name])
        if a.dtype.kind == "f":
            a = a.astype("<f8", copy=False)
        elif a.dtype.kind == "U":
            a = a.astype(f"<U{max(a.dtype.itemsize // 4, 1)}", copy=False)
        h.update(name.encode())
        h.update(str(a.dtype).encode())
        h.update(repr(a.shape).encode())
        h.update(a.tobytes())
    return "sha256:" + h.hexdigest()


def save_basis(basis: SynergyBasis, path: str | os.PathLike[str]) -> None:
    """Write ``basis`` to ``path`` atomically in format version 1.

    Parameters
    ----------
    basis : SynergyBasis
    path : path-like
        Destination; its directory must exist. An existing file is replaced atomically.

    Raises
    ------
    CalibrationError
        The destination directory does not exist.
    """
    from handsdvi import __version__

    target = Path(path)
    if not target.parent.is_dir():
        raise CalibrationError(
            f"cannot write {target}: directory {target.parent} does not exist; create it first"
        )
    arrays: dict[str, np.ndarray] = {
        "mean": basis.mean,
        "S": basis.S,
        "variances": basis.variances,
        "explained_variance_ratio": basis.explained_variance_ratio,
        "names": np.array(basis.names, dtype=str),
    }
    meta: dict[str, Any] = {
        "format": FORMAT_NAME,
        "version": FORMAT_VERSION,
        "space": basis.space,
        "n_samples": basis.n_samples,
        "writer": f"handsdvi {__version__}",
    }
    meta["checksum"] = _checksum(meta, arrays)
    with atomic_write(target) as fh:
        np.savez(fh, header=np.array(json.dumps(meta)), **arrays)  # type: ignore[arg-type]


def load_basis(path: str | os.PathLike[str]) -> SynergyBasis:
    """Read a basis written by :func:`save_basis`.

    Parameters
    ----------
    path : path-like

    Returns
    -------
    SynergyBasis

    Raises
    ------
    CalibrationError
        The file is missing, truncated, corrupted, foreign or of a newer version; the message
        says which and how to fix it.
    """
    p = Path(path)
    if not p.is_file():
        raise CalibrationError(f"{p}: file not found (expected a synergy basis .npz)")
    with p.open("rb") as fh:
        magic = fh.read(4)
    if magic != b"PK\x03\x04":
        raise CalibrationError(
            f"{p}: not a handsdvi synergy basis (foreign file: expected a ZIP/.npz archive, "
            f"got a file starting with {magic!r}); fit one with `handsdvi synergies fit`"
        )
    try:
        with np.load(p, allow_pickle=False) as npz:
            members = set(npz.files)
            if "header" not in members:
                raise CalibrationError(
                    f"{p}: not a handsdvi synergy basis (foreign .npz with members "
                    f"{sorted(members)}, no 'header'); if it holds data, fit a basis from it "
                    "with `handsdvi synergies fit`"
                )
            meta = json.loads(str(npz["header"][()]))
            if not isinstance(meta, dict) or meta.get("format") != FORMAT_NAME:
                fmt = meta.get("format") if isinstance(meta, dict) else None
                raise CalibrationError(
                    f"{p}: not a handsdvi synergy basis (foreign header format {fmt!r}, "
                    f"expected {FORMAT_NAME!r})"
                )
            version = meta.get("version")
            if not isinstance(version, int) or version < 1:
                raise CalibrationError(f"{p}: corrupted header: invalid version {version!r}")
            if version > FORMAT_VERSION:
                raise CalibrationError(
                    f"{p}: written by a newer handsdvi (format version {version}, this one "
                    f"reads up to {FORMAT_VERSION}); upgrade handsdvi to read it"
                )
            missing = [m for m in _ARRAYS if m not in members]
            if missing:
                raise CalibrationError(f"{p}: corrupted: missing members {missing}")
            arrays = {m: np.asarray(npz[m]) for m in _ARRAYS}
    except CalibrationError:
        raise
    except (zipfile.BadZipFile, EOFError, OSError, ValueError, KeyError) as e:
        raise CalibrationError(
            f"{p}: truncated or corrupted synergy basis file ({type(e).__name__}: {e}); "
            "restore it from a backup or fit the basis again"
        ) from e
    expected = meta.get("checksum")
    try:
        actual = _checksum(meta, arrays)
    except (KeyError, TypeError, ValueError) as e:
        raise CalibrationError(f"{p}: corrupted header or members ({e})") from e
    if expected != actual:
        raise CalibrationError(
            f"{p}: corrupted: checksum mismatch (header says {expected}, content gives "
            f"{actual}); the file was modified or damaged — fit the basis again"
        )
    try:
        return SynergyBasis(
            mean=arrays["mean"],
            S=arrays["S"],
            variances=arrays["variances"],
            explained_variance_ratio=arrays["explained_variance_ratio"],
            names=tuple(str(s) for s in arrays["names"]),
            space=meta["space"],
            n_samples=int(meta["n_samples"]),
        )
    except DataError as e:
        raise CalibrationError(f"{p}: inconsistent synergy basis: {e}") from e
