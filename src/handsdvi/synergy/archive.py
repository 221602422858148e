"""Versioned, checksummed ``.npz`` archives: the shared machinery of handsdvi's file formats.

A file is an uncompressed NumPy ``.npz`` archive (readable without handsdvi by
``numpy.load(path, allow_pickle=False)``) with a 0-d unicode member ``header`` holding a JSON
object, plus array members. The header has ``format`` (the file kind), ``version`` (an
integer), the format's own scalar fields, ``writer`` and ``checksum``: ``"sha256:"`` + the hex
SHA-256 of the format's checksummed header fields (a compact JSON list, in the format's order),
then, for each array member in the format's order, its name, dtype, shape and little-endian
C-order bytes.

Files are written atomically (temporary sibling + rename). Reading refuses, with a
:class:`~handsdvi.errors.CalibrationError` naming the case: a missing file; a file that is not a
ZIP archive (foreign); a truncated or damaged archive (ZIP CRC errors included); an archive
without a header (foreign, e.g. a data ``.npz``); a header of another format; a newer format
version; missing members; a checksum mismatch (modified or damaged content).
"""

from __future__ import annotations

import hashlib
import json
import os
import zipfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from handsdvi._atomic import atomic_write
from handsdvi.errors import CalibrationError

__all__ = ["checksum", "read_archive", "write_archive"]


def checksum(
    meta: dict[str, Any],
    arrays: dict[str, np.ndarray],
    fields: Sequence[str],
    members: Sequence[str],
) -> str:
    """SHA-256 over the header ``fields`` and the array ``members`` (see the module docstring)."""
    h = hashlib.sha256()
    h.update(json.dumps([meta[f] for f in fields], separators=(",", ":")).encode())
    for name in members:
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


def write_archive(
    path: str | os.PathLike[str],
    meta: dict[str, Any],
    arrays: dict[str, np.ndarray],
    fields: Sequence[str],
) -> None:
    """Write ``arrays`` and the header ``meta`` (+ writer, checksum) to ``path`` atomically.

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
    header = dict(meta, writer=f"handsdvi {__version__}")
    header["checksum"] = checksum(header, arrays, fields, list(arrays))
    with atomic_write(target) as fh:
        np.savez(fh, header=np.array(json.dumps(header)), **arrays)  # type: ignore[arg-type]


def read_archive(
    path: str | os.PathLike[str],
    fmt: str,
    version: int,
    fields: Sequence[str],
    members: Sequence[str],
    what: str,
    hint: str,
) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Read and verify an archive of format ``fmt`` (versions up to ``version``).

    Parameters
    ----------
    path : path-like
    fmt : str
        Expected ``format`` of the header.
    version : int
        Newest version this reader understands.
    fields, members : sequences of str
        Checksummed header fields and array members, in checksum order.
    what : str
        Human name of the file kind, for messages ("synergy basis", "calibration").
    hint : str
        What to do instead when the file is foreign (e.g. the command that makes one).

    Returns
    -------
    (dict, dict)
        The header and the arrays.

    Raises
    ------
    CalibrationError
        Missing, truncated, corrupted, foreign or newer file; the message says which.
    """
    p = Path(path)
    if not p.is_file():
        raise CalibrationError(f"{p}: file not found (expected a {what} .npz); {hint}")
    with p.open("rb") as fh:
        magic = fh.read(4)
    if magic != b"PK\x03\x04":
        raise CalibrationError(
            f"{p}: not a handsdvi {what} (foreign file: expected a ZIP/.npz archive, "
            f"got a file starting with {magic!r}); {hint}"
        )
    try:
        with np.load(p, allow_pickle=False) as npz:
            present = set(npz.files)
            if "header" not in present:
                raise CalibrationError(
                    f"{p}: not a handsdvi {what} (foreign .npz with members "
                    f"{sorted(present)}, no 'header'); {hint}"
                )
            meta = json.loads(str(npz["header"][()]))
            if not isinstance(meta, dict) or meta.get("format") != fmt:
                found = meta.get("format") if isinstance(meta, dict) else None
                raise CalibrationError(
                    f"{p}: not a handsdvi {what} (foreign header format {found!r}, "
                    f"expected {fmt!r}); {hint}"
                )
            v = meta.get("version")
            if not isinstance(v, int) or v < 1:
                raise CalibrationError(f"{p}: corrupted header: invalid version {v!r}")
            if v > version:
                raise CalibrationError(
                    f"{p}: written by a newer handsdvi (format version {v}, this one "
                    f"reads up to {version}); upgrade handsdvi to read it"
                )
            missing = [m for m in members if m not in present]
            if missing:
                raise CalibrationError(f"{p}: corrupted: missing members {missing}")
            arrays = {m: np.asarray(npz[m]) for m in members}
    except CalibrationError:
        raise
    except (zipfile.BadZipFile, EOFError, OSError, ValueError, KeyError) as e:
        raise CalibrationError(
            f"{p}: truncated or corrupted {what} file ({type(e).__name__}: {e}); "
            "restore it from a backup or make it again"
        ) from e
    expected = meta.get("checksum")
    try:
        actual = checksum(meta, arrays, fields, members)
    except (KeyError, TypeError, ValueError) as e:
        raise CalibrationError(f"{p}: corrupted header or members ({e})") from e
    if expected != actual:
        raise CalibrationError(
            f"{p}: corrupted: checksum mismatch (header says {expected}, content gives "
            f"{actual}); the file was modified or damaged — make it again"
        )
    return meta, arrays
