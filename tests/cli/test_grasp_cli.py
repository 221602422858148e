from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from handsdvi.cli.grasp import app
from handsdvi.errors import DataError, HandsDviError
from handsdvi.grasp import cherry_grasp
from handsdvi.grasp.files import grasp_to_dict

RESULT_KEYS = {"n_synergies", "force_closure", "cost", "contact_forces", "controllable_dim"}


def invoke(*args: str | Path):  # type: ignore[no-untyped-def]
    return CliRunner().invoke(app, ["analyze", *map(str, args)])


def _json(*args: str | Path) -> dict:  # type: ignore[type-arg]
    r = invoke(*args, "--json", "--basis", "fallback")
    assert r.exit_code == 0, (r.output, r.exception)
    return json.loads(r.stdout)  # exactly one JSON document


def test_json_contract_for_the_cherry() -> None:
    doc = _json("--grasp", "cherry")
    assert {"G", "contacts", "external_wrench", "results"} <= set(doc)
    G = np.array(doc["G"])
    assert G.shape == (6, 9)
    assert len(doc["contacts"]) == 3 and len(doc["external_wrench"]) == 6
    assert doc["contacts"][0]["link"] == "thumb" and doc["contacts"][0]["segment"] == "distal"
    (res,) = doc["results"]  # default: all synergies at once
    assert RESULT_KEYS <= set(res) and res["n_synergies"] == 15
    assert isinstance(res["force_closure"], bool) and res["force_closure"]
    f = np.array(res["contact_forces"])
    assert f.shape == (3, 3)
    # the columns of G follow the stacked contact forces: equilibrium from the JSON alone
    assert np.allclose(G @ f.ravel() + np.array(doc["external_wrench"]), 0.0, atol=1e-9)
    assert res["cost"] == pytest.approx(np.linalg.norm(f))


def test_sweep_gives_one_entry_per_synergy_count() -> None:
    doc = _json("--grasp", "ashtray", "--sweep", "--kc", "500", "--kq", "2")
    assert [r["n_synergies"] for r in doc["results"]] == list(range(1, 16))
    assert doc["kc"] == 500 and doc["kq"] == 2
    first = doc["results"][0]
    if not first["force_closure"]:
        assert first["cost"] is None and first["contact_forces"][0] == [None, None, None]


def test_synergies_option_and_method() -> None:
    doc = _json("--grasp", "cherry", "--synergies", "2", "--method", "lp")
    (res,) = doc["results"]
    assert (
        res["n_synergies"] == 2
        and res["controllable_dim"] == 2
        and res["solver"] == "highs-lp-pyramid"
    )


def test_table_output_and_plot(tmp_path: Path) -> None:
    png = tmp_path / "cherry.png"
    r = invoke("--grasp", "cherry", "--sweep", "--basis", "fallback", "--plot", png)
    assert r.exit_code == 0, (r.output, r.exception)
    assert "force closure" in r.output and "independent" in r.output
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    ("args", "match"),
    [
        (("--synergies", "2", "--sweep"), "exclude each other"),
        (("--synergies", "16"), "expected 1..15"),
        (("--hand", "allegro"), "expected 'paradigmatic', 'softhand' or the path"),
        (("--hand", "nohand.json"), "expected 'paradigmatic'"),
        (("--grasp", "banana"), "cherry"),
        (("--basis", "nobasis.npz"), "--basis"),
        (("--method", "simplex"), "--method"),
    ],
)
def test_bad_options_raise_library_errors(args: tuple[str, ...], match: str) -> None:
    extra = () if "--basis" in args else ("--basis", "fallback")
    r = invoke(*args, *extra)
    assert isinstance(r.exception, HandsDviError), r.output
    assert match in str(r.exception)


def test_grasp_file_round_trip(tmp_path: Path) -> None:
    f = tmp_path / "cherry.json"
    f.write_text(json.dumps(grasp_to_dict(cherry_grasp())))
    a = _json("--grasp", "cherry", "--sweep")
    b = _json("--grasp", f, "--sweep")
    assert np.allclose(a["G"], b["G"])
    ca = [r["cost"] for r in a["results"]]
    cb = [r["cost"] for r in b["results"]]
    assert np.allclose(ca, cb, rtol=1e-6)


def test_grasp_file_with_surface_contacts_and_a_hand_file(tmp_path: Path) -> None:
    hand = tmp_path / "hand.json"
    hand.write_text(json.dumps({"model": "paradigmatic", "hand_length": 0.18}))
    g = tmp_path / "g.json"
    g.write_text(
        json.dumps(
            {
                "name": "three",
                "posture_deg": {
                    "T_ROT": 86.9,
                    "T_ABD": -2.2,
                    "T_MCP": 9.8,
                    "T_IP": -14.4,
                    "I_ABD": 2.2,
                    "I_MCP": 32.4,
                    "I_PIP": 10.6,
                    "I_DIP": 30.0,
                    "M_ABD": -10.0,
                    "M_MCP": 44.5,
                    "M_PIP": 46.2,
                    "M_DIP": 30.0,
                    "R_MCP": 75,
                    "R_PIP": 95,
                    "L_MCP": 80,
                    "L_PIP": 95,
                },
                "contacts": [
                    {"link": "thumb", "segment": "distal", "t": 0.85, "roll_deg": -2.0},
                    {"link": "index", "segment": 2, "t": 0.34, "roll_deg": -24.3, "friction": 0.6},
                    {
                        "link": "middle",
                        "segment": "middle",
                        "t": 0.33,
                        "roll_deg": 80.2,
                        "type": "soft",
                        "torsional_friction": 0.004,
                    },
                ],
                "object": {"center": [0.117, 0.0137, 0.042]},
                "external_wrench": [0, 0, 0.1, 0, 0, 0],
                "normal_min": 0.02,
                "synergies": "fallback",
            }
        )
    )
    r = CliRunner().invoke(app, ["analyze", "--hand", str(hand), "--grasp", str(g), "--json"])
    assert r.exit_code == 0, (r.output, r.exception)
    doc = json.loads(r.stdout)
    assert np.array(doc["G"]).shape == (6, 10)  # 3 + 3 + 4 components
    assert doc["hand"]["hand_length"] == 0.18
    assert doc["contacts"][2]["type"] == "soft" and doc["contacts"][1]["friction"] == 0.6
    assert doc["synergy_source"].startswith("fallback")


@pytest.mark.parametrize(
    ("content", "match"),
    [
        (
            {
                "contacts": [],
                "object": {"center": [0, 0, 0]},
                "external_wrench": [0] * 6,
                "posture_deg": [0] * 20,
            },
            "non-empty",
        ),
        (
            {"object": {"center": [0, 0, 0]}, "external_wrench": [0] * 6, "posture_deg": [0] * 20},
            "missing 'contacts'",
        ),
        (
            {
                "contacts": [
                    {"link": "toe", "segment": 1, "point": [0, 0, 0], "normal": [0, 0, 1]}
                ],
                "object": {"center": [0, 0, 0]},
                "external_wrench": [0] * 6,
                "posture_deg": [0] * 20,
            },
            "no link 'toe'",
        ),
        (
            {
                "contacts": [
                    {"link": "index", "segment": 2, "point": [0.1, 0, 0], "normal": [0, 0, 0]}
                ],
                "object": {"center": [0, 0, 0]},
                "external_wrench": [0] * 6,
                "posture_deg": [0] * 20,
            },
            "zero vector",
        ),
        (
            {
                "contacts": [{"link": "index", "segment": 2, "t": 0.5, "friction": -1}],
                "object": {"center": [0, 0, 0]},
                "external_wrench": [0] * 6,
                "posture_deg": [0] * 20,
            },
            "mu",
        ),
        (
            {
                "contacts": [{"link": "index", "segment": 2, "t": 0.5}],
                "object": {"center": [0, 0, 0]},
                "external_wrench": [0] * 5,
                "posture_deg": [0] * 20,
            },
            "external_wrench",
        ),
        (
            {
                "contacts": [{"link": "index", "segment": 2, "t": 0.5}],
                "object": {"center": [0, 0, 0]},
                "external_wrench": [0] * 6,
                "posture_deg": {"X_MCP": 3},
            },
            "no joint 'X_MCP'",
        ),
        (
            {
                "contacts": [{"link": "index", "segment": 2, "t": 0.5}],
                "object": {"center": [0, 0, 0]},
                "external_wrench": [0] * 6,
            },
            "posture",
        ),
        (
            {
                "contacts": [{"link": "index", "segment": 2, "t": 0.5, "colour": 1}],
                "object": {"center": [0, 0, 0]},
                "external_wrench": [0] * 6,
                "posture_deg": [0] * 20,
            },
            "unknown keys",
        ),
    ],
)
def test_bad_grasp_files_are_refused(tmp_path: Path, content: dict, match: str) -> None:  # type: ignore[type-arg]
    f = tmp_path / "bad.json"
    f.write_text(json.dumps(content))
    r = invoke("--grasp", f, "--basis", "fallback")
    assert isinstance(r.exception, DataError), r.output
    assert match in str(r.exception)


def test_invalid_json_and_yaml_without_pyyaml(tmp_path: Path) -> None:
    f = tmp_path / "bad.json"
    f.write_text("{not json")
    r = invoke("--grasp", f)
    assert isinstance(r.exception, DataError) and "invalid JSON" in str(r.exception)
    if importlib.util.find_spec("yaml") is None:
        y = tmp_path / "g.yaml"
        y.write_text("contacts: []\n")
        r = invoke("--grasp", y)
        assert isinstance(r.exception, DataError) and "PyYAML" in str(r.exception)


def test_main_entry_turns_errors_into_status_2() -> None:
    from handsdvi.cli import main as main_mod

    names = {g.name for g in main_mod.app.registered_groups}
    if "grasp" not in names:
        pytest.skip("the grasp sub-command is not registered in handsdvi.cli.main yet")
    with pytest.raises(SystemExit) as e:
        main_mod.main(["grasp", "analyze", "--hand", "allegro"])
    assert e.value.code == 2
