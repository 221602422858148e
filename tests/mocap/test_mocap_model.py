from __future__ import annotations

import importlib

import numpy as np
import pytest

from handsdvi.errors import DataError
from handsdvi.kinematics import MARKER_NAMES, ParadigmaticHand, marker_positions
from handsdvi.mocap import (
    LAYOUTS,
    HandGeometry,
    MarkerModel,
    marker_layout,
    observability,
    unobservable_fraction,
)


@pytest.fixture(scope="module")
def hand() -> ParadigmaticHand:
    return ParadigmaticHand()


def random_postures(hand: ParadigmaticHand, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(hand.limits[:, 0], hand.limits[:, 1], size=(n, 20))


def test_every_name_in_all_exists() -> None:
    mod = importlib.import_module("handsdvi.mocap")
    assert mod.__all__
    for name in mod.__all__:
        assert hasattr(mod, name), name


def test_layout_sizes_and_names() -> None:
    ph, jo = marker_layout("phalanges"), marker_layout("joints")
    assert ph.n_markers == 6 + 2 * 15 and jo.n_markers == 6 + 4 * 5
    assert len(set(ph.names)) == ph.n_markers and len(set(jo.names)) == jo.n_markers
    assert {"D1", "D3", "D4", "D5", "D6", "W"} <= set(ph.names) & set(jo.names)
    assert ph.segments.shape == jo.segments.shape == (5, 3, 2)
    assert jo.names[jo.segments[1, 0, 1]] == "I_PIP"


def test_layout_bad_input() -> None:
    with pytest.raises(DataError, match="expected one of"):
        marker_layout("knuckles")
    with pytest.raises(DataError, match=r"\[0, 0.2\]"):
        marker_layout("joints", dorsal_offset=0.5)
    with pytest.raises(DataError, match="no marker 'I_NAIL'"):
        marker_layout("joints").index("I_NAIL")


@pytest.mark.parametrize("name", LAYOUTS)
def test_jacobian_matches_finite_differences(hand: ParadigmaticHand, name: str) -> None:
    rng = np.random.default_rng(3)
    geometry = HandGeometry.nominal().perturbed(rng)
    model = MarkerModel(geometry, marker_layout(name))
    for q in random_postures(hand, 5, 4):
        X, H = model.positions_and_jacobian(q)  # (M, 3), (3M, 20)
        assert np.allclose(X, model.positions(q), atol=1e-15)
        eps = 1e-6
        Hn = np.empty_like(H)
        for j in range(20):
            dq = np.zeros(20)
            dq[j] = eps
            Hn[:, j] = ((model.positions(q + dq) - model.positions(q - dq)) / (2 * eps)).ravel()
        assert np.abs(H - Hn).max() < 1e-8
        # Each marker moves only with its own finger's joints.
        for m in range(model.n_markers):
            k = model.layout.chain[m]
            cols = np.flatnonzero(np.abs(H[3 * m : 3 * m + 3]).max(axis=0) > 0)
            assert k >= 0 or cols.size == 0
            assert set(cols) <= set(range(4 * max(k, 0), 4 * max(k, 0) + 4))


def test_batch_positions_match_single(hand: ParadigmaticHand) -> None:
    model = MarkerModel(HandGeometry.nominal(), marker_layout("phalanges"))
    Q = random_postures(hand, 4, 5)
    B = model.positions(Q)
    assert B.shape == (4, model.n_markers, 3)
    for i in range(4):
        assert np.allclose(B[i], model.positions(Q[i]), atol=1e-15)


def test_joint_markers_are_the_seed003_knuckle_markers(hand: ParadigmaticHand) -> None:
    """On the nominal hand the shared sites coincide with kinematics.markers (seed 003 §3.1)."""
    model = MarkerModel(HandGeometry.nominal(hand), marker_layout("joints"))
    q = random_postures(hand, 1, 6)[0]
    ours = model.positions(q)
    theirs = marker_positions(hand, q)
    for a, b in (("I_MCP", "I1"), ("I_PIP", "I2"), ("R_DIP", "R3"), ("D4", "D4"), ("W", "W")):
        i, j = model.layout.index(a), MARKER_NAMES.index(b)
        assert np.allclose(ours[i], theirs[j], atol=1e-15), a


def test_geometry_validation() -> None:
    nominal = HandGeometry.nominal()
    with pytest.raises(DataError, match=r"shape \(5, 3\)"):
        HandGeometry(np.ones((4, 3)) * 0.03, nominal.bases)
    with pytest.raises(DataError, match="give metres"):
        HandGeometry(nominal.lengths * 1000, nominal.bases)
    assert HandGeometry.nominal() == nominal  # a value


@pytest.mark.parametrize("name", LAYOUTS)
def test_full_layouts_see_every_joint(hand: ParadigmaticHand, name: str) -> None:
    model = MarkerModel(HandGeometry.nominal(), marker_layout(name))
    for q in (np.zeros(20), *random_postures(hand, 3, 7)):
        obs = observability(model, q)
        assert obs.rank == 20 and obs.unobservable == ()
        assert np.all(np.isfinite(obs.crlb)) and np.all(obs.crlb > 0)
    # 0.5 mm on markers 1-2 cm apart: single-frame bounds of a fraction of a degree to a few.
    assert 0.05 < np.degrees(observability(model).crlb).max() < 6.0


def test_hidden_fingertips_make_the_dips_unobservable() -> None:
    model = MarkerModel(HandGeometry.nominal(), marker_layout("joints"))
    vis = np.ones(model.n_markers, bool)
    vis[model.layout.indices(["I_TIP", "M_TIP", "R_TIP", "L_TIP"])] = False
    obs = observability(model, visible=vis)
    assert obs.unobservable == ("I_DIP", "M_DIP", "R_DIP", "L_DIP")
    assert obs.rank == 16 and np.isinf(obs.crlb[~obs.observable]).all()
    frac = unobservable_fraction(model, np.zeros((5, 20)), np.tile(vis, (5, 1)))
    assert frac[7] == 1.0 and frac[6] == 0.0


def test_one_point_cannot_fix_four_joints() -> None:
    """Dependent columns: only the tip marker of a finger seen."""
    model = MarkerModel(HandGeometry.nominal(), marker_layout("joints"))
    vis = np.ones(model.n_markers, bool)
    vis[model.layout.indices(["I_PIP", "I_DIP"])] = False
    q = np.radians(np.r_[20, 5, 10, 10, 5, 30, 40, 20, np.zeros(12)])
    obs = observability(model, q, vis)
    # The tip fixes the finger plane (ABD) but not how three flexions share one planar reach.
    assert set(obs.unobservable) == {"I_MCP", "I_PIP", "I_DIP"}
    # Phalanges: losing one marker of a segment loses nothing (two per segment).
    ph = MarkerModel(HandGeometry.nominal(), marker_layout("phalanges"))
    vis = np.ones(ph.n_markers, bool)
    vis[ph.layout.indices(["I_D2", "M_P1", "T_M2"])] = False
    assert observability(ph, q, vis).unobservable == ()


def test_observability_bad_input() -> None:
    model = MarkerModel(HandGeometry.nominal(), marker_layout("joints"))
    with pytest.raises(DataError, match="20 finite"):
        observability(model, np.zeros(15))
    with pytest.raises(DataError, match="flags"):
        observability(model, visible=np.ones(3, bool))


def test_mocap_imports_without_mujoco() -> None:
    import subprocess
    import sys

    code = "import sys, handsdvi.mocap; print('mujoco' in sys.modules)"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert r.stdout.strip() == "False"
