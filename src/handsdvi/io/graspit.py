"""GraspIt!'s eigengrasp files as a joint-space :class:`SynergyBasis` of their hand.

The GraspIt! simulator (Columbia University) describes a hand's low-dimensional posture subspace
in a small XML file::

    <EigenGrasps dimensions="N">
        <EG>
            <EigenValue value="0.51"/>
            <Limits min="-1.0" max="3.5"/>          (optional)
            <DimVals d0="1.0" d3="-0.5" .../>        (sparse: a missing dK is 0)
        </EG>
        ...
        <ORIGIN><DimVals d0=".." .../></ORIGIN>     (optional: the origin posture)
    </EigenGrasps>

Every ``<EG>`` is one eigengrasp, a direction in the hand's N-dimensional DOF space; ``dK`` is its
component along DOF K (0-based). ``<ORIGIN>`` is the posture the amplitudes are measured from
(zero when absent, or when its ``<DimVals>`` is empty). A posture is
``q = origin + sum_i a_i e_i`` with ``e_i`` the eigengrasps normalised to unit length, as GraspIt
does when it loads a file; the loader here does the same, so that the basis' synergy coordinates
are GraspIt's eigengrasp amplitudes. Signs are kept as written (no sign rule is applied).

Mapping onto :class:`SynergyBasis`
----------------------------------
``S`` (n, k)
    The normalised eigengrasps, one per column, **in file order**, which is GraspIt's order
    (eigengrasp 1 is the first ``<EG>``). Files are *not* reliably sorted by eigenvalue: most
    give decreasing values, several give equal ones, and ``HumanHand__human_eigen_nodip.xml``
    gives 1, 2, ..., 6 (increasing); nothing is re-sorted. The columns are unit-norm but not
    always mutually orthogonal (hand-designed eigengrasps, or PCA values rounded to five
    digits), in which case projection uses the pseudo-inverse (see
    :meth:`SynergyBasis.from_matrix`).
``mean`` (n,)
    The ``<ORIGIN>`` posture.
``variances`` (k,)
    The eigenvalues. Many files give placeholders (0.51/0.25 copied across hands, or all 0.0;
    the Jaco file notes that GraspIt does not use them). When every eigenvalue is zero the
    figures are unknown and ``variances`` and ``explained_variance_ratio`` are NaN; the raw
    values stay available in :attr:`EigengraspFile.eigenvalues`.
``explained_variance_ratio`` (k,)
    ``eigenvalue / sum(eigenvalues)`` (the total of the file's eigengrasps, not of the hand's
    unknown full variance).
``names``, ``space``
    ``d0 .. d{n-1}`` or the given joint names; ``space="joint"`` (GraspIt's DOF space; its units
    are the hand's DOF units, rad for revolute joints).

Dimensions. The number n of DOFs is the declared ``dimensions``, except that some files use more
indices than they declare (``MicoGripper__eigen.xml`` declares 1 but uses d0..d3): then n is
``highest index + 1`` and a :class:`~handsdvi.errors.HandsDviWarning` says so. When the caller
knows the hand's DOF count, ``n_dofs`` wins and an index at or beyond it is an error.

Safety. The file is parsed with :mod:`xml.etree.ElementTree`; documents with a DTD or entity
declarations (``<!DOCTYPE``, ``<!ENTITY``) are refused before parsing, which rules out entity
expansion attacks. None of the reference folder's eigengrasp files uses either.

File names. In the reference folder files are named ``HAND__file.xml``; inside a GraspIt tree
they live at ``models/robots/HAND/eigen/file.xml``. :func:`list_eigengrasp_files` and
:attr:`EigengraspFile.hand` understand both.
"""

from __future__ import annotations

import codecs
import math
import operator
import os
import re
import warnings
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from handsdvi.errors import DataError, HandsDviWarning
from handsdvi.synergy import SynergyBasis

__all__ = ["EigengraspFile", "list_eigengrasp_files", "load_eigengrasps", "read_eigengrasp_file"]

FloatArray = NDArray[np.float64]

_ROOT = "EigenGrasps"
_INDEX = re.compile(r"d([0-9]+)")
_FIRST_TAG = re.compile(r"<([A-Za-z_][\w.\-:]*)")
_COMMENT_OR_PI = re.compile(r"<!--.*?-->|<\?.*?\?>", re.DOTALL)
_SNIFF_BYTES = 65536
_HINT = (
    'expected a GraspIt eigengrasp file: <EigenGrasps dimensions="N"> with <EG> children, each '
    '<EigenValue value=".."/> and <DimVals d0=".." .../>'
)


@dataclass(frozen=True, eq=False)
class EigengraspFile:
    """One GraspIt eigengrasp file, read and checked (a frozen value).

    Parameters
    ----------
    basis : SynergyBasis
        The eigengrasps as a joint-space basis (see the module docstring for the mapping).
    limits : (k, 2) array or None
        ``[min, max]`` amplitude range of each eigengrasp from its ``<Limits>``; a row is NaN for
        an eigengrasp without one; None when no eigengrasp of the file gives limits.
    eigenvalues : (k,) array
        The eigenvalues exactly as written (zero included), in file order.
    hand : str
        The hand the file belongs to: the file name before ``__`` (``HumanHand`` for
        ``HumanHand__human_eigen_cgdb.xml``), else the robot folder of a GraspIt tree
        (``.../robots/HAND/eigen/file.xml``), else the file's stem.
    source : str
        The path the file was read from.
    declared_dimensions : int
        The ``dimensions`` attribute as written (may be less than ``basis.n_dims``).
    """

    basis: SynergyBasis
    limits: FloatArray | None
    eigenvalues: FloatArray
    hand: str
    source: str
    declared_dimensions: int


# --------------------------------------------------------------------------------------------
# public functions
# --------------------------------------------------------------------------------------------


def read_eigengrasp_file(
    path: str | os.PathLike[str],
    n_dofs: int | None = None,
    names: Sequence[str] | None = None,
) -> EigengraspFile:
    """Read a GraspIt eigengrasp XML file with its limits and metadata.

    Parameters
    ----------
    path : path-like
        The ``.xml`` file.
    n_dofs : int, optional
        The hand's number of DOFs. When given it sets n (the file's ``dimensions`` is then only
        informative) and an index ``dK`` with K >= n_dofs is an error. Default: the declared
        ``dimensions``, raised to the highest index used + 1 with a warning when the file uses
        more than it declares.
    names : sequence of str, optional
        The n DOF (joint) names, in GraspIt's DOF order; default ``d0 .. d{n-1}``.

    Returns
    -------
    EigengraspFile
        ``basis`` (n DOFs, k eigengrasps, unit-norm columns in file order), ``limits``,
        ``eigenvalues``, ``hand``, ``source`` and ``declared_dimensions``.

    Raises
    ------
    DataError
        The file is missing, is not XML, has a DTD or entity declarations, has another root
        element, has no ``<EG>``, a missing, non-numeric or non-finite value, a negative
        eigenvalue, an all-zero eigengrasp, an index that is not ``d`` + an integer, a duplicate
        or out-of-range index, ``min > max`` limits, more eigengrasps than dimensions, linearly
        dependent eigengrasps, or ``names`` of the wrong length.

    Warns
    -----
    HandsDviWarning
        The file uses more dimensions than it declares and ``n_dofs`` was not given.
    """
    return _read(path, n_dofs, names, stacklevel=3)


def load_eigengrasps(
    path: str | os.PathLike[str],
    n_dofs: int | None = None,
    names: Sequence[str] | None = None,
) -> SynergyBasis:
    """Load a GraspIt eigengrasp XML file as a joint-space :class:`SynergyBasis`.

    The eigengrasps are normalised to unit length and kept in file order (GraspIt's order, not
    necessarily sorted by eigenvalue); the ``<ORIGIN>`` posture is the mean. See the module
    docstring for the full mapping and :func:`read_eigengrasp_file` for the limits.

    Parameters
    ----------
    path : path-like
        The ``.xml`` file.
    n_dofs : int, optional
        The hand's number of DOFs; overrides the file's ``dimensions`` (see
        :func:`read_eigengrasp_file`).
    names : sequence of str, optional
        The n DOF (joint) names; default ``d0 .. d{n-1}``.

    Returns
    -------
    SynergyBasis
        n DOFs, k eigengrasps; ``variances`` are the eigenvalues (NaN when all are zero).

    Raises
    ------
    DataError
        As :func:`read_eigengrasp_file`.

    Warns
    -----
    HandsDviWarning
        The file uses more dimensions than it declares and ``n_dofs`` was not given.
    """
    return _read(path, n_dofs, names, stacklevel=3).basis


def list_eigengrasp_files(
    folder: str | os.PathLike[str], recursive: bool = False
) -> dict[str, list[Path]]:
    """Find the eigengrasp files in a folder, grouped by hand.

    A file counts when its name ends in ``.xml`` (any case) and its first element is
    ``<EigenGrasps>``; other XML files (GraspIt's virtual contact files, robot descriptions) are
    left out. Files are not validated: :func:`read_eigengrasp_file` does that.

    Parameters
    ----------
    folder : path-like
        The folder to search, e.g. the reference ``graspit_eigengrasps/`` (files named
        ``HAND__file.xml``) or, with ``recursive=True``, GraspIt's ``models/robots``.
    recursive : bool
        Search sub-folders too.

    Returns
    -------
    dict of str to list of Path
        Hand name (see :attr:`EigengraspFile.hand`) to its files, hands and files sorted.

    Raises
    ------
    DataError
        ``folder`` does not exist or is not a directory.
    """
    d = Path(folder)
    if not d.exists():
        raise DataError(f"folder not found: {d}; expected a folder of GraspIt eigengrasp files")
    if not d.is_dir():
        raise DataError(f"{d} is a file; expected a folder of GraspIt eigengrasp files")
    found: dict[str, list[Path]] = {}
    candidates = d.rglob("*") if recursive else d.iterdir()
    for p in sorted(candidates):
        if p.suffix.lower() == ".xml" and p.is_file() and _sniff_root(p) == _ROOT:
            found.setdefault(_hand_name(p), []).append(p)
    return dict(sorted(found.items()))


# --------------------------------------------------------------------------------------------
# reading
# --------------------------------------------------------------------------------------------


def _read(
    path: str | os.PathLike[str],
    n_dofs: int | None,
    names: Sequence[str] | None,
    stacklevel: int,
) -> EigengraspFile:
    p = Path(path)
    n_fixed = _check_n_dofs(n_dofs)
    root = _parse(p)
    declared = _declared_dimensions(p, root)

    eg_elems = root.findall("EG")
    if not eg_elems:
        raise DataError(
            f"{p}: no <EG> element found; {_HINT}. Add at least one eigengrasp to the file."
        )
    eigenvalues: list[float] = []
    limits: list[tuple[float, float] | None] = []
    columns: list[dict[int, float]] = []
    for i, eg in enumerate(eg_elems, start=1):
        where = f"<EG> #{i}"
        ev_el = _required(p, eg, "EigenValue", where)
        ev = _number(p, ev_el, "value", f"{where} <EigenValue>")
        if ev < 0.0:
            raise DataError(
                f"{p}: {where}: expected a non-negative eigenvalue (a variance), got {ev!r}; "
                "fix the sign or use 0 when it is unknown"
            )
        eigenvalues.append(ev)
        lim_el = _optional(p, eg, "Limits", where)
        limits.append(None if lim_el is None else _limits(p, lim_el, where))
        dv = _required(p, eg, "DimVals", where)
        columns.append(_dim_vals(p, dv, where))

    origin_vals: dict[int, float] = {}
    origin = _optional(p, root, "ORIGIN", f"<{_ROOT}>")
    if origin is not None:
        odv = _optional(p, origin, "DimVals", "<ORIGIN>")
        if odv is not None:
            origin_vals = _dim_vals(p, odv, "<ORIGIN>")

    used = max((k for c in [*columns, origin_vals] for k in c), default=-1) + 1
    if n_fixed is not None:
        n = n_fixed
        if used > n:
            where = _where_index(columns, origin_vals, used - 1)
            raise DataError(
                f"{p}: {where} uses index d{used - 1}, beyond the hand's n_dofs={n} (d0..d{n - 1});"
                f" the file declares dimensions={declared}. Pass the right n_dofs for this hand, "
                "or fix the file"
            )
    else:
        n = max(declared, used)
        if used > declared:
            warnings.warn(
                f"{p}: declares dimensions={declared} but uses d0..d{used - 1}; reading it with "
                f"{used} dimensions (pass n_dofs=<the hand's DOF count> to set it explicitly)",
                HandsDviWarning,
                stacklevel=stacklevel,
            )
    k = len(columns)
    if k > n:
        raise DataError(
            f"{p}: holds {k} eigengrasps for {n} dimensions; expected at most {n} (one basis "
            "direction per DOF at most). Remove the extra <EG> elements or check n_dofs"
        )

    S = np.zeros((n, k))
    for j, col in enumerate(columns):
        for idx, v in col.items():
            S[idx, j] = v
        norm = float(np.linalg.norm(S[:, j]))
        if norm == 0.0:
            raise DataError(
                f"{p}: <EG> #{j + 1} is all zeros; expected a non-zero direction (at least one "
                "non-zero dK in <DimVals>). Give its components or remove the <EG>"
            )
        S[:, j] /= norm
    mean = np.zeros(n)
    for idx, v in origin_vals.items():
        mean[idx] = v

    joint_names = _names(p, names, n, n_fixed)
    ev_arr = np.array(eigenvalues, dtype=np.float64)
    total = float(ev_arr.sum())
    if total > 0.0:
        variances, ratio = ev_arr, ev_arr / total
    else:  # every eigenvalue is 0: placeholders, the figures are unknown
        variances = ratio = np.full(k, np.nan)
    try:
        basis = SynergyBasis(
            mean=mean,
            S=S,
            variances=variances,
            explained_variance_ratio=ratio,
            names=joint_names,
            space="joint",
        )
    except DataError as e:  # e.g. linearly dependent eigengrasps
        raise DataError(f"{p}: the eigengrasps do not form a basis: {e}") from e

    lim_arr: FloatArray | None = None
    if any(r is not None for r in limits):
        lim_arr = np.array(
            [(math.nan, math.nan) if r is None else r for r in limits], dtype=np.float64
        )
        lim_arr.setflags(write=False)
    ev_arr.setflags(write=False)
    return EigengraspFile(
        basis=basis,
        limits=lim_arr,
        eigenvalues=ev_arr,
        hand=_hand_name(p),
        source=str(p),
        declared_dimensions=declared,
    )


def _check_n_dofs(n_dofs: int | None) -> int | None:
    if n_dofs is None:
        return None
    try:
        n = -1 if isinstance(n_dofs, bool) else operator.index(n_dofs)  # numpy ints too
    except TypeError:
        n = -1
    if n < 1:
        raise DataError(
            f"n_dofs: expected a positive integer (the hand's DOF count), got {n_dofs!r}"
        )
    return n


def _decode_for_check(raw: bytes) -> str:
    """Text of ``raw`` good enough to look for markup (ASCII) in any of XML's encodings."""
    for bom, enc in (
        (codecs.BOM_UTF32_LE, "utf-32"),
        (codecs.BOM_UTF32_BE, "utf-32"),
        (codecs.BOM_UTF16_LE, "utf-16"),
        (codecs.BOM_UTF16_BE, "utf-16"),
    ):
        if raw.startswith(bom):
            return raw.decode(enc, errors="replace")
    return raw.decode("utf-8", errors="replace")


def _parse(p: Path) -> ET.Element:
    if not p.exists():
        raise DataError(f"file not found: {p}; check the path (expected a GraspIt eigengrasp .xml)")
    if p.is_dir():
        raise DataError(f"{p} is a directory; expected a GraspIt eigengrasp .xml file")
    try:
        raw = p.read_bytes()
    except OSError as e:
        raise DataError(f"{p}: could not be read ({e})") from e
    text = _decode_for_check(raw)
    for decl in ("<!DOCTYPE", "<!ENTITY"):
        if decl in text:
            raise DataError(
                f"{p}: contains a {decl} declaration; DTDs and entities are refused (they allow "
                "entity-expansion attacks and GraspIt's eigengrasp files do not need them). "
                "Remove the declaration from the file"
            )
    try:
        root = ET.fromstring(raw)
    except ET.ParseError as e:
        raise DataError(f"{p}: not well-formed XML ({e}); {_HINT}") from e
    if root.tag != _ROOT:
        raise DataError(
            f"{p}: expected root element <{_ROOT}>, got <{root.tag}>; this is not a GraspIt "
            "eigengrasp file (GraspIt also keeps virtual-contact and robot files in XML). "
            "Pass the hand's eigengrasp file (models/robots/HAND/eigen/*.xml)"
        )
    return root


def _declared_dimensions(p: Path, root: ET.Element) -> int:
    text = root.get("dimensions")
    if text is None:
        raise DataError(
            f'{p}: <{_ROOT}> lacks its dimensions="N" attribute (N = the hand\'s DOF count); '
            "add it, or pass n_dofs"
        )
    try:
        n = int(text.strip())
    except ValueError:
        n = 0
    if n < 1:
        raise DataError(
            f'{p}: <{_ROOT} dimensions="{text}">: expected a positive integer (the hand\'s DOF '
            "count); fix the attribute"
        )
    return n


def _optional(p: Path, parent: ET.Element, tag: str, where: str) -> ET.Element | None:
    found = parent.findall(tag)
    if len(found) > 1:
        raise DataError(
            f"{p}: {where} has {len(found)} <{tag}> elements; expected one. Remove the extra ones"
        )
    return found[0] if found else None


def _required(p: Path, parent: ET.Element, tag: str, where: str) -> ET.Element:
    el = _optional(p, parent, tag, where)
    if el is None:
        raise DataError(f"{p}: {where} has no <{tag}> element; {_HINT}")
    return el


def _to_float(text: str, what: str, p: Path) -> float:
    try:
        v = float(text)
    except ValueError:
        raise DataError(
            f"{p}: {what}: expected a number, got {text!r}; write a decimal number such as 0.25"
        ) from None
    if not math.isfinite(v):
        raise DataError(f"{p}: {what}: expected a finite number, got {text!r}; fix the value")
    return v


def _number(p: Path, el: ET.Element, attr: str, where: str) -> float:
    text = el.get(attr)
    if text is None:
        raise DataError(f'{p}: {where} lacks its {attr}=".." attribute; add it')
    return _to_float(text, f"{where} {attr}", p)


def _limits(p: Path, el: ET.Element, where: str) -> tuple[float, float]:
    lo = _number(p, el, "min", f"{where} <Limits>")
    hi = _number(p, el, "max", f"{where} <Limits>")
    if lo > hi:
        raise DataError(
            f"{p}: {where} <Limits>: expected min <= max, got min={lo!r} > max={hi!r}; swap them"
        )
    return lo, hi


def _dim_vals(p: Path, el: ET.Element, where: str) -> dict[int, float]:
    vals: dict[int, float] = {}
    seen: dict[int, str] = {}
    for key, text in el.attrib.items():
        m = _INDEX.fullmatch(key)
        if m is None:
            raise DataError(
                f"{p}: {where} <DimVals>: attribute {key!r} is not an index; expected dK with K a "
                "non-negative integer (d0, d1, ...). Rename or remove it"
            )
        idx = int(m.group(1))
        if idx in seen:
            raise DataError(
                f"{p}: {where} <DimVals>: {key!r} and {seen[idx]!r} both give index {idx}; "
                "expected each index once. Keep one of them"
            )
        seen[idx] = key
        vals[idx] = _to_float(text, f"{where} <DimVals> {key}", p)
    return vals


def _where_index(columns: list[dict[int, float]], origin: dict[int, float], idx: int) -> str:
    for j, col in enumerate(columns, start=1):
        if idx in col:
            return f"<EG> #{j}"
    return "<ORIGIN>" if idx in origin else "the file"


def _names(p: Path, names: Sequence[str] | None, n: int, n_fixed: int | None) -> tuple[str, ...]:
    if names is None:
        return tuple(f"d{i}" for i in range(n))
    if isinstance(names, str):
        raise DataError(f"names: expected a sequence of {n} joint names, got the string {names!r}")
    t = tuple(str(s) for s in names)
    if len(t) != n:
        how = "n_dofs" if n_fixed is not None else "the file's dimensions"
        raise DataError(
            f"{p}: names: expected {n} joint names (one per DOF, from {how}), got {len(t)}; "
            "pass the hand's names in GraspIt's DOF order (or n_dofs=len(names))"
        )
    return t


# --------------------------------------------------------------------------------------------
# file names
# --------------------------------------------------------------------------------------------


def _hand_name(p: Path) -> str:
    stem = p.stem
    if "__" in stem:
        head = stem.split("__", 1)[0]
        if head:
            return head
    if p.parent.name == "eigen" and p.parent.parent.name:
        return p.parent.parent.name
    return stem


def _sniff_root(p: Path) -> str | None:
    """Name of the first element of an XML file, read without parsing (None if none found)."""
    try:
        with p.open("rb") as f:
            head = f.read(_SNIFF_BYTES)
    except OSError:
        return None
    text = _COMMENT_OR_PI.sub("", _decode_for_check(head))
    m = _FIRST_TAG.search(text)
    return None if m is None else m.group(1)
