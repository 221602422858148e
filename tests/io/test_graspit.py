from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

from handsdvi.errors import DataError, HandsDviWarning
from handsdvi.io import (
    EigengraspFile,
    list_eigengrasp_files,
    load_eigengrasps,
    read_eigengrasp_file,
)

HEAD = '<?xml version="1.0" ?>\n'


def write(tmp_path: Path, body: str, name: str = "Toy__toy_eigen.xml") -> Path:
    p = tmp_path / name
    p.write_text(HEAD + body, encoding="utf-8")
    return p


def eg(dimvals: str, value: str = "0.5", extra: str = "") -> str:
    return f'<EG><EigenValue value="{value}"/>{extra}<DimVals {dimvals}/></EG>'


def doc(*egs: str, dims: str = "4", origin: str = "") -> str:
    return f'<EigenGrasps dimensions="{dims}">{"".join(egs)}{origin}</EigenGrasps>'


# --------------------------------------------------------------------------------------------
# synthetic files
# --------------------------------------------------------------------------------------------


def test_sparse_values_are_normalised_and_origin_is_the_mean(tmp_path: Path) -> None:
    p = write(
        tmp_path,
        doc(
            eg('d0="3.0" d2="4.0"', "0.6", '<Limits min="-1" max="2.5"/>'),
            eg('d1="-2" d3=" 2 "', "0.2"),
            eg('d3="7"', "0.2"),
            origin='<ORIGIN><EigenValue value="0"/><DimVals d1="0.5" d3="-0.25"/></ORIGIN>',
        ),
    )
    f = read_eigengrasp_file(p)
    assert isinstance(f, EigengraspFile)
    b = f.basis
    assert (b.n_dims, b.n_components, b.space) == (4, 3, "joint")
    assert b.names == ("d0", "d1", "d2", "d3")
    np.testing.assert_allclose(b.S[:, 0], [0.6, 0.0, 0.8, 0.0])
    np.testing.assert_allclose(b.S[:, 1], [0.0, -1.0, 0.0, 1.0] / np.sqrt(2.0))
    np.testing.assert_allclose(b.S[:, 2], [0.0, 0.0, 0.0, 1.0])
    np.testing.assert_allclose(b.mean, [0.0, 0.5, 0.0, -0.25])
    np.testing.assert_allclose(b.variances, [0.6, 0.2, 0.2])
    np.testing.assert_allclose(b.explained_variance_ratio, [0.6, 0.2, 0.2])
    np.testing.assert_allclose(f.eigenvalues, [0.6, 0.2, 0.2])
    assert f.limits is not None
    np.testing.assert_allclose(f.limits[0], [-1.0, 2.5])
    assert np.isnan(f.limits[1:]).all()  # no <Limits> on these two
    assert (f.hand, f.source, f.declared_dimensions) == ("Toy", str(p), 4)
    assert not b.orthonormal  # columns 2 and 3 overlap: projection uses the pseudo-inverse
    sigma = np.array([0.3, -1.2, 0.7])
    np.testing.assert_allclose(b.project(b.reconstruct(sigma)), sigma, atol=1e-12)
    assert load_eigengrasps(p).S.tobytes() == b.S.tobytes()


def test_defaults_and_names(tmp_path: Path) -> None:
    p = write(tmp_path, doc(eg('d1="1"', "0.0"), dims="3"))
    f = read_eigengrasp_file(p)
    np.testing.assert_array_equal(f.basis.mean, np.zeros(3))  # no <ORIGIN>
    assert f.limits is None
    assert np.isnan(f.basis.variances).all()  # every eigenvalue 0: unknown
    assert np.isnan(f.basis.explained_variance_ratio).all()
    np.testing.assert_array_equal(f.eigenvalues, [0.0])
    b = load_eigengrasps(p, names=["a", "b", "c"])
    assert b.names == ("a", "b", "c")
    with pytest.raises(DataError, match=r"expected 3 joint names .*got 2"):
        load_eigengrasps(p, names=["a", "b"])
    with pytest.raises(DataError, match="got the string"):
        load_eigengrasps(p, names="abc")


def test_file_order_is_kept_not_sorted(tmp_path: Path) -> None:
    p = write(tmp_path, doc(eg('d0="1"', "0.1"), eg('d1="1"', "0.9")))
    b = load_eigengrasps(p)
    np.testing.assert_allclose(b.variances, [0.1, 0.9])
    np.testing.assert_allclose(b.S[:2, :], np.eye(2))


def test_n_dofs_overrides_the_declared_dimensions(tmp_path: Path) -> None:
    p = write(tmp_path, doc(eg('d0="1" d2="1"'), dims="3"))
    b = load_eigengrasps(p, n_dofs=5)
    assert b.n_dims == 5
    np.testing.assert_allclose(b.S[3:], 0.0)
    numpy_int: int = np.int64(3)  # type: ignore[assignment]
    assert load_eigengrasps(p, n_dofs=numpy_int).n_dims == 3
    with pytest.raises(DataError, match=r"<EG> #1 uses index d2, beyond the hand's n_dofs=2"):
        load_eigengrasps(p, n_dofs=2)
    for bad in (0, -1, True, 2.0):
        with pytest.raises(DataError, match="n_dofs: expected a positive integer"):
            load_eigengrasps(p, n_dofs=bad)  # type: ignore[arg-type]


def test_undeclared_dimensions_warn(tmp_path: Path) -> None:
    p = write(
        tmp_path,
        doc(eg('d0="1"'), dims="1", origin='<ORIGIN><DimVals d0="0" d5="0.1"/></ORIGIN>'),
    )
    with pytest.warns(HandsDviWarning, match=r"declares dimensions=1 but uses d0\.\.d5") as rec:
        b = load_eigengrasps(p)
    assert rec[0].filename == __file__  # the warning points at the caller
    assert b.n_dims == 6
    with pytest.raises(DataError, match=r"<ORIGIN> uses index d5, beyond the hand's n_dofs=4"):
        load_eigengrasps(p, n_dofs=4)


def bad_files() -> list[tuple[str, str]]:
    ok = eg('d0="1"')
    return [
        ("", "not well-formed XML"),
        ("<EigenGrasps dimensions='4'><EG>", "not well-formed XML"),
        (
            '<EigenGrasps dimensions="2"><EG><DimVals d0="1" d0="2"/></EG></EigenGrasps>',
            r"not well-formed XML .*duplicate attribute",
        ),
        ("<virtual_contacts><robot_name>X</robot_name></virtual_contacts>", "<virtual_contacts>"),
        ('<EigenGrasps dimensions="4"></EigenGrasps>', r"no <EG> element found"),
        (doc(ok, dims="x"), r'dimensions="x">: expected a positive integer'),
        (doc(ok, dims="0"), "expected a positive integer"),
        (f"<EigenGrasps>{ok}</EigenGrasps>", 'lacks its dimensions="N"'),
        (doc(eg('d0="1"', "abc")), r"<EG> #1 <EigenValue> value: expected a number, got 'abc'"),
        (doc(ok, eg('d0="1" d1="1,5"')), r"<EG> #2 <DimVals> d1: expected a number, got '1,5'"),
        (doc(eg('d0="nan"')), r"d0: expected a finite number, got 'nan'"),
        (doc(eg('d0="1"', "inf")), "value: expected a finite number, got 'inf'"),
        (doc(eg('d0="1"', "-0.5")), r"<EG> #1: expected a non-negative eigenvalue.*-0\.5"),
        (doc(ok, eg('d0="0" d3="0.0"')), r"<EG> #2 is all zeros"),
        (doc(ok, eg("")), r"<EG> #2 is all zeros"),
        (doc(eg('dx="1"')), r"attribute 'dx' is not an index; expected dK"),
        (doc(eg('d1.5="1"')), r"attribute 'd1\.5' is not an index"),
        (doc(eg('d-1="1"')), r"attribute 'd-1' is not an index"),
        (doc(eg('d1="1" d01="2"')), r"'d01' and 'd1' both give index 1|'d1' and 'd01' both"),
        (
            doc(ok, origin='<ORIGIN><DimVals d2="1" d02="1"/></ORIGIN>'),
            r"<ORIGIN> <DimVals>: .* both give index 2",
        ),
        (doc(eg('d0="1"', extra='<Limits min="2" max="1"/>')), "expected min <= max"),
        (doc(eg('d0="1"', extra='<Limits min="a" max="1"/>')), "<Limits> min: expected a number"),
        (doc(eg('d0="1"', extra='<Limits max="1"/>')), 'lacks its min=".." attribute'),
        ('<EigenGrasps dimensions="4"><EG><DimVals d0="1"/></EG></EigenGrasps>', "no <EigenValue>"),
        (
            '<EigenGrasps dimensions="4"><EG><EigenValue/><DimVals d0="1"/></EG></EigenGrasps>',
            "value",
        ),
        (
            '<EigenGrasps dimensions="4"><EG><EigenValue value="1"/></EG></EigenGrasps>',
            "no <DimVals>",
        ),
        (doc(eg('d0="1"', extra='<DimVals d1="1"/>')), "has 2 <DimVals> elements; expected one"),
        (doc(ok, origin="<ORIGIN/><ORIGIN/>"), "has 2 <ORIGIN> elements"),
        (doc(ok, ok, ok, dims="2"), "holds 3 eigengrasps for 2 dimensions"),
        (doc(eg('d0="1" d1="1"'), eg('d0="2" d1="2"')), "do not form a basis.*full column rank"),
    ]


@pytest.mark.parametrize(("body", "message"), bad_files())
def test_bad_files_raise_clearly(tmp_path: Path, body: str, message: str) -> None:
    p = write(tmp_path, body)
    with pytest.raises(DataError, match=message) as e:
        read_eigengrasp_file(p)
    assert str(p) in str(e.value)


def test_missing_file_and_directory(tmp_path: Path) -> None:
    with pytest.raises(DataError, match="file not found"):
        load_eigengrasps(tmp_path / "none.xml")
    with pytest.raises(DataError, match="is a directory"):
        load_eigengrasps(tmp_path)


@pytest.mark.parametrize(
    "prolog",
    [
        '<!DOCTYPE EigenGrasps [<!ENTITY a "1.0">]>\n',
        '<!DOCTYPE EigenGrasps SYSTEM "file:///etc/passwd">\n',
    ],
)
def test_dtd_and_entities_are_refused(tmp_path: Path, prolog: str) -> None:
    p = write(tmp_path, prolog + doc(eg('d0="&a;"')))
    with pytest.raises(DataError, match="<!DOCTYPE declaration; DTDs and entities are refused"):
        load_eigengrasps(p)
    q = tmp_path / "utf16.xml"  # another encoding does not hide it
    q.write_text(prolog + doc(eg('d0="1"')), encoding="utf-16")
    with pytest.raises(DataError, match="refused"):
        load_eigengrasps(q)


def test_entity_without_doctype_is_refused(tmp_path: Path) -> None:
    p = write(tmp_path, '<!ENTITY a "1">' + doc(eg('d0="1"')))
    with pytest.raises(DataError, match="<!ENTITY declaration"):
        load_eigengrasps(p)


def test_list_files(tmp_path: Path) -> None:
    write(tmp_path, doc(eg('d0="1"')), "B__two.xml")
    write(tmp_path, doc(eg('d0="1"')), "A__one.XML")
    write(tmp_path, "<!-- <EigenGrasps> --><virtual_contacts/>", "A__virtual.xml")
    write(tmp_path, "not xml at all", "A__broken.xml")
    write(tmp_path, doc(eg('d0="1"')), "A__notes.txt")
    robot = tmp_path / "robots" / "Shadow" / "eigen"
    robot.mkdir(parents=True)
    write(robot, doc(eg('d0="1"')), "shadow_eigen.xml")
    assert list_eigengrasp_files(tmp_path) == {
        "A": [tmp_path / "A__one.XML"],
        "B": [tmp_path / "B__two.xml"],
    }
    found = list_eigengrasp_files(tmp_path, recursive=True)
    assert found["Shadow"] == [robot / "shadow_eigen.xml"]
    assert read_eigengrasp_file(robot / "shadow_eigen.xml").hand == "Shadow"
    with pytest.raises(DataError, match="folder not found"):
        list_eigengrasp_files(tmp_path / "nothing")
    with pytest.raises(DataError, match="is a file"):
        list_eigengrasp_files(tmp_path / "B__two.xml")


# --------------------------------------------------------------------------------------------
# GraspIt's own files (needs ../shared)
# --------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def graspit(shared: Path) -> Path:
    d = shared / "data" / "graspit_eigengrasps"
    if not d.is_dir():
        pytest.skip(f"GraspIt eigengrasp files not found in {d}")
    return d


@pytest.mark.shared
def test_every_graspit_file_loads(graspit: Path) -> None:
    found = list_eigengrasp_files(graspit)
    listed = {p for ps in found.values() for p in ps}
    others = sorted(set(graspit.glob("*.xml")) - listed)
    # the RobotIQ folder also holds GraspIt virtual-contact files; they are not eigengrasps
    assert [p.name for p in others] == [
        f"RobotIQ__virtual_{s}.xml" for s in ("all", "finger", "fingertip", "palm")
    ]
    for p in others:
        with pytest.raises(DataError, match="got <virtual_contacts>"):
            load_eigengrasps(p)
    assert len(listed) == 24
    assert {"Barrett", "HumanHand", "MicoGripper", "ReFlex", "RobotIQ", "jaco_robot"} <= set(found)
    rng = np.random.default_rng(0)
    for hand, paths in found.items():
        for p in paths:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", HandsDviWarning)  # the Mico quirk, tested below
                f = read_eigengrasp_file(p)
            b = f.basis
            assert f.hand == hand and b.space == "joint"
            assert 1 <= b.n_components <= b.n_dims == max(f.declared_dimensions, b.n_dims)
            np.testing.assert_allclose(np.linalg.norm(b.S, axis=0), 1.0, rtol=1e-12)
            sigma = rng.normal(size=b.n_components)
            q = b.reconstruct(sigma)
            np.testing.assert_allclose(b.project(q), sigma, atol=1e-10)
            np.testing.assert_allclose(b.reconstruct(np.zeros(b.n_components)), b.mean)
            if f.limits is not None:
                assert f.limits.shape == (b.n_components, 2)


@pytest.mark.shared
def test_human_hand_cgdb(graspit: Path) -> None:
    f = read_eigengrasp_file(graspit / "HumanHand__human_eigen_cgdb.xml")
    b = f.basis
    assert (b.n_dims, b.n_components, f.hand, f.limits) == (20, 6, "HumanHand", None)
    # PCA directions rounded to 5 digits: orthonormal to about 1e-5, not to 1e-9
    np.testing.assert_allclose(b.S.T @ b.S, np.eye(6), atol=1e-4)
    assert np.isnan(b.variances).all()  # the file gives every eigenvalue as 0.0
    np.testing.assert_allclose(b.mean[:3], [0.19197, 0.47323, 0.67992])
    sigma = np.array([0.5, -0.2, 0.1, 0.0, 0.05, -0.3])
    np.testing.assert_allclose(b.project(b.reconstruct(sigma)), sigma, atol=1e-12)
    # a posture inside the subspace projects onto its amplitudes
    X = b.mean + b.S @ sigma
    np.testing.assert_allclose(b.project(X[None, :]), sigma[None, :], atol=1e-12)


@pytest.mark.shared
def test_mico_declares_fewer_dimensions_than_it_uses(graspit: Path) -> None:
    p = graspit / "MicoGripper__eigen.xml"
    with pytest.warns(HandsDviWarning, match=r"declares dimensions=1 but uses d0\.\.d3"):
        f = read_eigengrasp_file(p)
    assert (f.basis.n_dims, f.basis.n_components, f.declared_dimensions) == (4, 1, 1)
    np.testing.assert_allclose(f.basis.S[:, 0], 0.5)  # 0.1 x 4, normalised
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert load_eigengrasps(p, n_dofs=4).n_dims == 4  # the hand's count: no warning
    with pytest.raises(DataError, match=r"uses index d3, beyond the hand's n_dofs=3"):
        load_eigengrasps(p, n_dofs=3)


@pytest.mark.shared
def test_file_order_and_limits(graspit: Path) -> None:
    nodip = read_eigengrasp_file(graspit / "HumanHand__human_eigen_nodip.xml")
    np.testing.assert_array_equal(nodip.eigenvalues, [1, 2, 3, 4, 5, 6])  # increasing: not sorted
    np.testing.assert_allclose(nodip.basis.explained_variance_ratio, np.arange(1, 7) / 21.0)
    reflex = read_eigengrasp_file(graspit / "ReFlex__reflex_ua_full_eigen.xml")
    assert reflex.limits is not None
    np.testing.assert_allclose(reflex.limits, [[0.0, 1.57], [0.0, 4.712], [0, 4.712], [0, 4.712]])
    np.testing.assert_allclose(reflex.basis.S, np.eye(4)[:, [0, 3, 2, 1]])
    assert reflex.basis.orthonormal
