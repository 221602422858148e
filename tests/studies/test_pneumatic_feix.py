"""Seed 003 §4.3 replicated in simulation (issue 8, item 5): the 33 Feix grasps held 10 s."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

pytest.importorskip("mujoco")

import typer
from typer.testing import CliRunner

from handsdvi.cli.pneumatic_feix import feix
from handsdvi.errors import DataError
from handsdvi.kinematics.feix import feix_grasps
from handsdvi.studies.pneumatic_feix import (
    CANDIDATE_OFFSETS,
    PAPER_N_HELD,
    feix_object,
    replicate_feix,
)

FAST = ("Tripod", "Large Diameter", "Tip Pinch")

# Measured with the module's rules (horizontal mount, c = 2, 10 s, 13 candidates): 31 of 33
# on MuJoCo 4.0.1 and 4.2.0 (failed: Extension Type, Palmar); the paper: 30.
MEASURED_N_HELD = 31


def _app() -> typer.Typer:
    app = typer.Typer()
    app.command("feix")(feix)

    @app.command("noop")
    def noop() -> None:  # a second command keeps "feix" a subcommand
        """Nothing."""

    return app


def test_objects_are_free_and_light() -> None:
    for g in feix_grasps():
        obj = feix_object(g)
        assert not obj.fixed
        assert 0.002 <= obj.mass <= 0.5, (g.name, obj.mass)


def test_a_few_grasps_through_the_simulation() -> None:
    rep = replicate_feix(2, grasps=FAST)
    assert [t.name for t in rep.trials] == ["Large Diameter", "Tripod", "Tip Pinch"]
    assert len(rep.contribution_rates) == 6
    assert rep.cumulative[-1] == pytest.approx(1.0)
    by = {t.name: t for t in rep.trials}
    assert by["Tripod"].held and by["Large Diameter"].held
    for t in rep.trials:
        assert len(t.coords) == 2 and len(t.pressures_kpa) == 6
        assert 1 <= t.candidates_tried <= len(CANDIDATE_OFFSETS)
        assert t.held == (t.reason == "held")
    assert rep.n_held == sum(t.held for t in rep.trials)


def test_bad_arguments() -> None:
    with pytest.raises(DataError, match="1..6"):
        replicate_feix(7, grasps=["Tripod"])
    with pytest.raises(DataError, match="unknown Feix grasp"):
        replicate_feix(2, grasps=["Tripodd"])


def test_cli_json_contract(tmp_path: Path) -> None:
    r = CliRunner().invoke(
        _app(), ["feix", "--json", "--grasps", "Tripod,Lateral", "--plot", str(tmp_path)]
    )
    assert r.exit_code == 0, r.output
    out = json.loads(r.stdout)
    assert len(out["contribution_rates"]) == 6 and len(out["cumulative"]) == 6
    assert [g["name"] for g in out["grasps"]] == ["Tripod", "Lateral"]
    for g in out["grasps"]:
        assert len(g["coords"]) == 2 and len(g["pressures_kpa"]) == 6
        assert isinstance(g["held"], bool)
    assert out["n_held"] == sum(g["held"] for g in out["grasps"])
    assert (tmp_path / "synergy_plane.png").stat().st_size > 0


def test_cli_rejects_bad_synergies() -> None:
    r = CliRunner().invoke(_app(), ["feix", "--synergies", "0", "--json"])
    assert r.exit_code != 0
    assert isinstance(r.exception, DataError)


@pytest.mark.slow
def test_all_33_grasps_two_synergies() -> None:
    rep = replicate_feix(2, hold_s=10.0)
    assert len(rep.trials) == 33
    # ours beside the paper's 30 of 33
    assert rep.n_held >= MEASURED_N_HELD - 1, (rep.n_held, PAPER_N_HELD)
