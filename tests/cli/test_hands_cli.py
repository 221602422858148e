from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

pytest.importorskip("mujoco")

from handsdvi.cli.hands import app
from handsdvi.devices.hands import BUILTIN_HANDS, SHARED_HANDS
from handsdvi.errors import ModelError

CHECK_KEYS = {"n_joints", "n_actuators", "fingertips", "couplings", "warnings"}
FINGERTIPS = {
    "paradigmatic": 5,
    "parallel-jaw": 2,
    "three-finger": 3,
    "softhand": 5,
    "dlr-hit-ii": 4,
    "first-hand": 5,
    "allegro-right": 4,
    "allegro-left": 4,
    "leap-right": 4,
    "schunk-svh-right": 5,
    "schunk-svh-left": 5,
    "barrett": 3,
}


def _json(*args: str | Path) -> dict:  # type: ignore[type-arg]
    r = CliRunner().invoke(app, [*map(str, args), "--json"])
    assert r.exit_code == 0, (r.output, r.exception)
    return json.loads(r.stdout)  # exactly one JSON document


def test_list_json_names_builtins() -> None:
    doc = _json("list")
    names = [h["name"] for h in doc["hands"]]
    assert names[: len(BUILTIN_HANDS)] == list(BUILTIN_HANDS)
    assert all(h["kind"] in ("builtin", "shared", "simulated") for h in doc["hands"])
    rows = {h["name"]: h for h in doc["hands"]}
    assert rows["pneumatic"]["synergies"] == 2 and "pressures" in rows["pneumatic"]["sensing"]
    assert rows["softhand"]["synergies"] == 1 and "current" in rows["softhand"]["sensing"]
    assert rows["paradigmatic"]["synergies"] == 1 and "servo" in rows["paradigmatic"]["sensing"]


@pytest.mark.shared
def test_list_json_names_the_shared_hands(shared: Path) -> None:
    doc = _json("list")
    shared_rows = {h["name"]: h["path"] for h in doc["hands"] if h["kind"] == "shared"}
    for name, rel in SHARED_HANDS.items():
        if (shared / "hands" / rel).is_file():
            assert Path(shared_rows[name]).is_file()


def test_list_table() -> None:
    r = CliRunner().invoke(app, ["list"])
    assert r.exit_code == 0 and "paradigmatic" in r.stdout and "generated MJCF" in r.stdout


@pytest.mark.parametrize("name", list(BUILTIN_HANDS))
def test_check_builtin_json(name: str) -> None:
    doc = _json("check", name)
    assert CHECK_KEYS <= set(doc)
    assert len(doc["fingertips"]) == FINGERTIPS[name] == doc["n_fingertips"]
    assert doc["warnings"] == []
    for c in doc["couplings"]:
        assert set(c) == {"joint", "leader", "multiplier", "offset"}


@pytest.mark.shared
@pytest.mark.parametrize("name", list(SHARED_HANDS))
def test_check_shared_hand_json(name: str, shared: Path) -> None:
    if not (shared / "hands" / SHARED_HANDS[name]).is_file():
        pytest.skip(f"{SHARED_HANDS[name]} absent")
    doc = _json("check", name)
    assert len(doc["fingertips"]) == FINGERTIPS[name]
    assert doc["warnings"]  # the guesses are reported
    if name.startswith("schunk"):
        assert (doc["n_joints"], doc["n_actuators"], len(doc["couplings"])) == (20, 9, 11)
    if name == "barrett":
        (c,) = doc["couplings"]
        assert (c["joint"], c["leader"], c["multiplier"]) == (
            "finger_2_prox_joint",
            "finger_1_prox_joint",
            -1.0,
        )


@pytest.mark.shared
def test_check_by_path_with_a_hand_file(shared: Path, tmp_path: Path) -> None:
    urdf = shared / "hands" / SHARED_HANDS["barrett"]
    y = tmp_path / "bhand.yaml"
    y.write_text(
        "detect_couplings: false\npalm: base_link\n"
        "fingers:\n  thumb: finger_3_dist_link\n  index: finger_1_dist_link\n"
    )
    doc = _json("check", urdf, "--hand-file", y)
    assert doc["n_actuators"] == 8 and doc["couplings"] == []
    assert doc["fingertips"] == ["thumb", "index"] and doc["warnings"] == []
    r = CliRunner().invoke(app, ["check", str(urdf)])
    assert r.exit_code == 0
    for title in ("joints", "fingertips", "guessed"):
        assert title in r.stdout


def test_check_table_for_a_builtin() -> None:
    r = CliRunner().invoke(app, ["check", "three-finger"])
    assert r.exit_code == 0
    assert "-1 x index_spread" in r.stdout and "nothing guessed" in r.stdout


def test_bad_input_is_a_model_error_and_exit_status_2(tmp_path: Path) -> None:
    bad = tmp_path / "x.sdf"
    bad.write_text("<sdf/>")
    r = CliRunner().invoke(app, ["check", str(bad), "--json"])
    assert isinstance(r.exception, ModelError) and "expected a URDF" in str(r.exception)
    from handsdvi.cli import main as main_mod

    with pytest.raises(SystemExit) as e:
        main_mod.main(["hands", "check", "no-such-hand"])
    assert e.value.code == 2
