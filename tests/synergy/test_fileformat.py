from __future__ import annotations

import json
import zipfile
from pathlib import Path

import numpy as np
import pytest

from handsdvi.errors import CalibrationError
from handsdvi.synergy import FORMAT_VERSION, SynergyBasis, load_basis


@pytest.fixture
def basis() -> SynergyBasis:
    rng = np.random.default_rng(7)
    X = rng.normal(size=(50, 6)) @ np.diag([3.0, 2.0, 1.0, 0.5, 0.2, 0.1])
    names = ("thumb_x", "thumb_y", "thumb_z", "index_x", "index_y", "index_z")
    return SynergyBasis.fit(X, n_components=4, names=names, space="cartesian")


@pytest.fixture
def saved(basis: SynergyBasis, tmp_path: Path) -> Path:
    p = tmp_path / "basis.npz"
    basis.save(p)
    return p


def _rewrite(src: Path, dst: Path, edit: dict[str, np.ndarray | None]) -> None:
    """Copy an .npz archive, replacing (array) or removing (None) members."""
    with np.load(src, allow_pickle=False) as npz:
        members = {k: npz[k] for k in npz.files}
    for k, v in edit.items():
        if v is None:
            members.pop(k, None)
        else:
            members[k] = v
    with dst.open("wb") as fh:
        np.savez(fh, **members)  # type: ignore[arg-type]


def test_round_trip(basis: SynergyBasis, saved: Path) -> None:
    b = SynergyBasis.load(saved)
    for attr in ("mean", "S", "variances", "explained_variance_ratio", "P"):
        np.testing.assert_array_equal(getattr(b, attr), getattr(basis, attr))
    assert (b.names, b.space, b.n_samples) == (basis.names, "cartesian", 50)
    # readable without handsdvi
    with np.load(saved, allow_pickle=False) as npz:
        meta = json.loads(str(npz["header"][()]))
    assert meta["format"] == "handsdvi.synergy_basis" and meta["version"] == FORMAT_VERSION


def test_round_trip_unknown_variances(tmp_path: Path) -> None:
    b = SynergyBasis.from_matrix(np.eye(3)[:, :2] * 1.2, np.zeros(3))
    b.save(tmp_path / "m.npz")
    c = load_basis(tmp_path / "m.npz")
    assert np.all(np.isnan(c.variances)) and not c.orthonormal


def test_save_is_atomic_and_leaves_no_temporary(basis: SynergyBasis, saved: Path) -> None:
    before = saved.read_bytes()
    bad = SynergyBasis.from_matrix(np.eye(6)[:, :1], np.ones(6))
    bad.save(saved)  # replaces in one rename
    assert load_basis(saved).n_components == 1
    assert [p.name for p in saved.parent.iterdir()] == ["basis.npz"]
    assert saved.read_bytes() != before
    with pytest.raises(CalibrationError, match="does not exist"):
        basis.save(saved.parent / "nope" / "b.npz")


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(CalibrationError, match="file not found"):
        load_basis(tmp_path / "absent.npz")


@pytest.mark.parametrize("cut", [10, 100, 0.5, -22])
def test_truncated(saved: Path, tmp_path: Path, cut: float) -> None:
    data = saved.read_bytes()
    n = int(len(data) * cut) if isinstance(cut, float) else cut
    p = tmp_path / "trunc.npz"
    p.write_bytes(data[:n])
    with pytest.raises(CalibrationError, match="truncated or corrupted"):
        load_basis(p)


def test_bit_flip_in_array_data_is_caught(saved: Path, tmp_path: Path) -> None:
    data = bytearray(saved.read_bytes())
    with zipfile.ZipFile(saved) as z:
        info = z.getinfo("S.npy")
    # flip a byte inside the stored S array (past the local header and the .npy header)
    pos = info.header_offset + 30 + len(info.filename) + 128 + 8
    data[pos] ^= 0xFF
    p = tmp_path / "flip.npz"
    p.write_bytes(bytes(data))
    with pytest.raises(CalibrationError, match="truncated or corrupted|checksum"):
        load_basis(p)


def test_modified_content_fails_checksum(saved: Path, tmp_path: Path) -> None:
    with np.load(saved) as npz:
        S = npz["S"].copy()
    S[0, 0] += 1e-9
    p = tmp_path / "mod.npz"
    _rewrite(saved, p, {"S": S})  # valid zip, valid arrays, wrong content
    with pytest.raises(CalibrationError, match="checksum mismatch"):
        load_basis(p)


def test_foreign_files(saved: Path, tmp_path: Path) -> None:
    p = tmp_path / "text.npz"
    p.write_text("mean,S\n1,2\n")
    with pytest.raises(CalibrationError, match="foreign file"):
        load_basis(p)
    d = tmp_path / "data.npz"
    np.savez(d, X=np.ones((3, 2)))
    with pytest.raises(CalibrationError, match=r"foreign \.npz with members \['X'\]"):
        load_basis(d)
    f = tmp_path / "other.npz"
    _rewrite(saved, f, {"header": np.array(json.dumps({"format": "someone.else", "version": 1}))})
    with pytest.raises(CalibrationError, match="foreign header format 'someone.else'"):
        load_basis(f)


def _with_header(saved: Path, dst: Path, **change: object) -> None:
    with np.load(saved) as npz:
        meta = json.loads(str(npz["header"][()]))
    meta.update(change)
    _rewrite(saved, dst, {"header": np.array(json.dumps(meta))})


def test_newer_version(saved: Path, tmp_path: Path) -> None:
    p = tmp_path / "new.npz"
    _with_header(saved, p, version=FORMAT_VERSION + 1)
    with pytest.raises(CalibrationError, match="newer handsdvi.*upgrade"):
        load_basis(p)


def test_bad_version_and_header(saved: Path, tmp_path: Path) -> None:
    p = tmp_path / "v0.npz"
    _with_header(saved, p, version="one")
    with pytest.raises(CalibrationError, match="invalid version"):
        load_basis(p)
    q = tmp_path / "json.npz"
    _rewrite(saved, q, {"header": np.array("{not json")})
    with pytest.raises(CalibrationError, match="corrupted"):
        load_basis(q)


def test_missing_member(saved: Path, tmp_path: Path) -> None:
    p = tmp_path / "nomean.npz"
    _rewrite(saved, p, {"mean": None})
    with pytest.raises(CalibrationError, match=r"missing members \['mean'\]"):
        load_basis(p)


def test_inconsistent_but_checksummed_content_is_rejected(tmp_path: Path) -> None:
    # a file whose checksum is right but whose arrays do not form a basis (wrong mean length)
    from handsdvi.synergy import fileformat

    arrays = {
        "mean": np.zeros(2),
        "S": np.eye(3),
        "variances": np.ones(3),
        "explained_variance_ratio": np.ones(3) / 3,
        "names": np.array(["a", "b", "c"]),
    }
    meta = {"format": fileformat.FORMAT_NAME, "version": 1, "space": "joint", "n_samples": 3}
    meta["checksum"] = fileformat._checksum(meta, arrays)
    p = tmp_path / "bad.npz"
    np.savez(p, header=np.array(json.dumps(meta)), **arrays)  # type: ignore[arg-type]
    with pytest.raises(CalibrationError, match="inconsistent synergy basis: mean"):
        load_basis(p)
