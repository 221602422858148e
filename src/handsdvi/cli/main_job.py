"""``handsdvi demo``: the main job, a teleoperated grasp benchmark through the synergy port.

1. Calibrates a simulated operator (full procedure: 57 imagined grasps x 5 through the worn
   HGlove, seed 001 §3.2), or loads ``--operator FILE``;
2. runs the bilateral session (operator -> HGlove -> synergy port -> simulated SoftHand ->
   interaction torque observer -> force law -> HGlove -> operator) over the grasp benchmark of
   seed 002 §III-B: 8 objects x 10 trials, each scored 0 / 0.5 / 1. The SoftHand's motor loop
   runs at 1 kHz; the haptic side (operator, master, port) at ``--haptic-rate``, 500 Hz by
   default, which keeps the 80 trials under 3 minutes on 2 cores (about 100 s; 155 s at
   1 kHz);
3. prints the score table and writes ``OUT/demo/report.json``, ``sigma.png`` (sigma
   trajectories of each object's first trial), ``forces.png`` (fingertip force arrows in each
   finger's plane, coloured by closure, like seed 002 Fig. 8) and ``scores.png``.

Everything it needs is in the package: no ../shared.
"""

from __future__ import annotations

import json as jsonlib
from pathlib import Path
from typing import Annotated, Any

import typer

from handsdvi._atomic import atomic_write
from handsdvi._paths import output_dir
from handsdvi.cli._group import choices, one_of
from handsdvi.cli.output import _clean, console, identify_hand, print_json
from handsdvi.errors import DataError
from handsdvi.teleop import SESSION_HANDS
from handsdvi.viz.progress import progress_bar

__all__ = ["demo"]

DEMO_USER = "demo-operator"


def demo(
    out: Annotated[Path, typer.Option(help="Output folder; the report goes to OUT/demo/.")] = Path(
        "out"
    ),
    operator: Annotated[
        Path | None, typer.Option(help="Calibration file (handsdvi calibrate) to use.")
    ] = None,
    law: Annotated[
        str, typer.Option(metavar=choices(("impedance", "brygo")), help="Force law.")
    ] = "impedance",
    trials: Annotated[int, typer.Option(help="Trials per object.")] = 10,
    hand: Annotated[
        str,
        typer.Option(
            metavar="NAME|PATH",
            help="The slave: the SoftHand (default), or an imported hand's name or model path.",
        ),
    ] = "softhand",
    haptic_rate: Annotated[
        int,
        typer.Option(help="Rate of the haptic side (Hz); the SoftHand's motor loop runs at 1000."),
    ] = 500,
    json: Annotated[bool, typer.Option("--json", help="Print one JSON object only.")] = False,
) -> None:
    """Calibrate a simulated operator and teleoperate the SoftHand through the grasp benchmark."""
    from handsdvi.cli.teleop import haptic_decimation, load_or_calibrate
    from handsdvi.control.force_laws import law_names
    from handsdvi.studies.teleop_benchmark import run_teleop_benchmark
    from handsdvi.viz.teleop_plots import plot_force_arrows, plot_scores, plot_sigma

    one_of("--law", law, law_names())
    from handsdvi.devices.registry import SLAVES, check_slave

    check_slave(hand)
    if hand in SLAVES and hand not in SESSION_HANDS:  # registered, without a mount to carry
        raise DataError(
            f"--hand {hand}: the benchmark needs a hand that lifts and carries (an arm "
            "mount); expected the SoftHand or an imported hand"
        )
    output_dir(out, "--out")
    master = "hglove"
    decimation = haptic_decimation(haptic_rate)
    procedure = "full" if operator is None else "file"
    busy = "calibrating the operator (57 imagined grasps x 5)" if operator is None else "loading"
    with progress_bar(busy, enabled=not json):
        cal, profile = load_or_calibrate(operator, DEMO_USER, master, "full")
    dest = out / "demo"
    if hand not in SESSION_HANDS:
        _imported_demo(cal, profile, hand, law, master, trials, dest, json, procedure)
        return
    identify_hand(json)
    with progress_bar(f"teleoperated benchmark, {law}", enabled=not json, unit="trial") as bar:
        bench = run_teleop_benchmark(
            cal, profile, law, master, trials, progress=bar, haptic_decimation=decimation
        )
    dest.mkdir(parents=True, exist_ok=True)
    figures = {
        "sigma": str(plot_sigma(bench.example_runs, dest / "sigma.png")),
        "forces": str(plot_force_arrows(bench.example_runs, dest / "forces.png")),
        "scores": str(plot_scores(bench.scores, dest / "scores.png")),
    }
    summary: dict[str, Any] = {
        "law": law,
        "master": master,
        "hand": hand,
        "scenario": "benchmark",
        "user": cal.user,
        "index_length": profile.index_length,
        "calibration": procedure,
        "haptic_rate": haptic_rate,
        **bench.summary(),
        "figures": figures,
    }
    _report(summary, dest, json)


def _report(summary: dict[str, Any], dest: Path, json: bool) -> None:
    """Write ``dest/report.json`` (atomically); print the JSON or the score table."""
    from handsdvi.cli.teleop import _print_summary

    with atomic_write(dest / "report.json") as fh:
        fh.write(jsonlib.dumps(_clean(summary), indent=1).encode())
    if json:
        print_json(summary)
        return
    _print_summary(summary)
    console.print(f"report and figures in {dest}/")


def _imported_demo(
    cal: Any,
    profile: Any,
    hand: str,
    law: str,
    master: str,
    trials: int,
    dest: Path,
    json: bool,
    procedure: str,
) -> None:
    """The benchmark on an imported hand (:mod:`handsdvi.studies.hand_benchmark`)."""
    from handsdvi.studies.benchmark import benchmark_summary
    from handsdvi.studies.hand_benchmark import run_hand_benchmark
    from handsdvi.viz.teleop_plots import plot_scores

    with progress_bar(
        f"teleoperated benchmark on {hand}, {law}", enabled=not json, unit="trial"
    ) as bar:
        bench = run_hand_benchmark(cal, profile, hand, law, master, trials, progress=bar)
    dest.mkdir(parents=True, exist_ok=True)
    summary: dict[str, Any] = {
        "law": law,
        "master": master,
        "hand": hand,
        "synergies": bench["synergies"],
        "scenario": "benchmark",
        "user": cal.user,
        "index_length": profile.index_length,
        "calibration": procedure,
        "haptic_rate": 1000,
        "scores": bench["scores"],
        "statistics": benchmark_summary(bench["scores"]),
        "mean_score": bench["mean_score"],
        "wall_time": bench["wall_time"],
        "trials": bench["trials"],
        "figures": {"scores": str(plot_scores(bench["scores"], dest / "scores.png"))},
    }
    _report(summary, dest, json)
