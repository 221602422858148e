from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from handsdvi.errors import DataError
from handsdvi.grasp import (
    Grasp,
    analyze_grasp,
    cherry_grasp,
    fallback_synergies,
    synergy_matrix,
    synergy_sweep,
)
from handsdvi.grasp.files import grasp_to_dict, load_grasp, load_hand
from handsdvi.kinematics import ParadigmaticHand
from handsdvi.synergy import SynergyBasis


def test_grasp_is_validated() -> None:
    g = cherry_grasp()
    args = dict(hand=g.hand, q=g.q, contacts=g.contacts, center=g.center, wrench=g.wrench)
    assert Grasp(**args).rank_G == 6  # type: ignore[arg-type]
    for key, value, match in [
        ("center", [0, 0], "center"),
        ("wrench", [0, 0, 1], "wrench"),
        ("wrench", [0, 0, np.nan, 0, 0, 0], "wrench"),
        ("q", np.zeros(3), "shape"),
        ("hand", "paradigmatic", "ParadigmaticHand"),
    ]:
        with pytest.raises(DataError, match=match):
            Grasp(**{**args, key: value})  # type: ignore[arg-type]
    with pytest.raises(DataError, match="normal_min"):
        Grasp(**args, normal_min=-1.0)  # type: ignore[arg-type]
    with pytest.raises(DataError, match="normal_max"):
        Grasp(**args, normal_min=1.0, normal_max=0.5)  # type: ignore[arg-type]
    assert not g.G.flags.writeable and not g.J.flags.writeable and g.n_components == 9


def test_analyze_grasp_options() -> None:
    g = cherry_grasp()
    b = fallback_synergies()
    r = analyze_grasp(g, b, 3)
    assert r.n_synergies == 3 and r.force_closure
    assert analyze_grasp(g, None).n_synergies == 0
    # a compliant synergy changes the compliance, not the feasibility of this grasp
    rz = analyze_grasp(g, b, 3, kz=5.0)
    assert rz.force_closure and rz.cost == pytest.approx(r.cost, rel=0.2)
    # rigid joints
    assert analyze_grasp(g, b, 3, kq=None).force_closure
    with pytest.raises(DataError, match="n_synergies"):
        analyze_grasp(g, b, 16)
    with pytest.raises(DataError, match="kc"):
        analyze_grasp(g, b, 2, kc=-1.0)


def test_synergy_matrix_checks_the_basis() -> None:
    hand = ParadigmaticHand()
    cart = SynergyBasis.from_matrix(np.eye(9)[:, :3], np.zeros(9), space="cartesian")
    with pytest.raises(DataError, match="joint-space"):
        synergy_matrix(cart, hand)
    with pytest.raises(DataError, match="variant='20dof'"):
        synergy_matrix(fallback_synergies(), ParadigmaticHand(variant="15dof"))
    assert synergy_matrix(np.eye(20)[:, :2], hand).shape == (20, 2)


def test_sweep_results_match_single_analyses() -> None:
    g = cherry_grasp()
    b = fallback_synergies()
    sw = synergy_sweep(g, b, (1, 3), stiffness=((500.0, 2.0), (2000.0, 0.5)))
    assert sw.cost.shape == (2, 2) and sw.n_synergies == (1, 3)
    for i, (kc, kq) in enumerate(sw.stiffness):
        for j, k in enumerate(sw.n_synergies):
            r = analyze_grasp(g, b, k, kc=kc, kq=kq)
            assert sw.cost[i, j] == pytest.approx(r.cost, rel=1e-7)
    with pytest.raises(DataError, match="counts"):
        synergy_sweep(g, b, (0,))
    with pytest.raises(DataError, match="stiffness"):
        synergy_sweep(g, b, (1,), stiffness=())


def test_grasp_file_round_trip_and_hand_files(tmp_path: Path) -> None:
    g = cherry_grasp()
    f = tmp_path / "g.json"
    f.write_text(json.dumps(grasp_to_dict(g)))
    g2, syn = load_grasp(f)
    assert syn is None and g2.name == "cherry"
    assert np.allclose(g2.G, g.G) and np.allclose(g2.J, g.J) and np.allclose(g2.q, g.q)
    h = tmp_path / "h.json"
    h.write_text(json.dumps({"model": "paradigmatic", "hand_length": 0.2, "variant": "15dof"}))
    assert load_hand(h) == ParadigmaticHand(0.2, "15dof")
    h.write_text(json.dumps({"model": "softhand"}))
    with pytest.raises(DataError, match="not supported yet"):
        load_hand(h)
    h.write_text(json.dumps({"model": "paradigmatic", "fingers": 6}))
    with pytest.raises(DataError, match="unknown keys"):
        load_hand(h)
    h.write_text("[1, 2]")
    with pytest.raises(DataError, match="mapping"):
        load_hand(h)
    with pytest.raises(DataError, match="not found"):
        load_hand(tmp_path / "none.json")
