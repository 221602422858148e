"""``handsdvi calibrate`` and ``handsdvi teleop``: the bilateral synergy port (issue 5)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any, Literal

import typer

from handsdvi._paths import output_dir
from handsdvi.cli._group import choices, one_of
from handsdvi.cli.output import console, identify_hand, print_json
from handsdvi.errors import DataError
from handsdvi.teleop import SESSION_HANDS
from handsdvi.viz.progress import progress_bar

__all__ = ["calibrate", "load_or_calibrate", "teleop"]

_WORN = choices(("hglove", "hexotrac"))
_MASTERS = choices(("hglove", "hexotrac", "glove:FILE"))
_MASTER_HELP = (
    "Exoskeleton worn by the operator, or a data glove replaying a West & Hogan recording."
)
_HAND_HELP = (
    "The slave: softhand, pneumatic, an imported hand's name (handsdvi hands list) or path."
)


def calibration_path(out: Path, user: str) -> Path:
    """Where ``handsdvi calibrate`` writes a user's calibration."""
    return out / f"{user}.calibration.npz"


def calibrate(
    user: Annotated[str, typer.Option(help="Operator name (a simulated operator).")],
    full: Annotated[bool, typer.Option("--full", help="57 imagined grasps x 5 (own S_x).")] = False,
    simplified: Annotated[
        bool, typer.Option("--simplified", help="Open hand and fist (reference S_x).")
    ] = False,
    out: Annotated[Path, typer.Option(help="Directory of the calibration file.")] = Path(
        "calibrations"
    ),
    master: Annotated[
        str, typer.Option(metavar=_WORN, help="Exoskeleton worn by the operator.")
    ] = "hglove",
    index_length: Annotated[
        float | None, typer.Option(help="Index finger length (m); default from the name.")
    ] = None,
    json: Annotated[bool, typer.Option("--json", help="Print one JSON object only.")] = False,
) -> None:
    """Calibrate an operator wearing a simulated exoskeleton; write the calibration file."""
    from handsdvi.devices.registry import MASTERS
    from handsdvi.humans.calibration import calibrate_operator
    from handsdvi.humans.operator import profile_for_user

    if full == simplified:
        given = "both" if full else "neither"
        raise DataError(
            f"--full/--simplified: expected exactly one of them, got {given}; pass --full (57 "
            "imagined grasps x 5) or --simplified (open hand and fist)"
        )
    one_of("--master", master, MASTERS)  # before any work
    output_dir(out, "--out")
    out.mkdir(parents=True, exist_ok=True)
    profile = profile_for_user(user, index_length)
    procedure: Literal["full", "simplified"] = "full" if full else "simplified"
    with progress_bar(f"calibrating {user} ({procedure}, {master})", enabled=not json):
        cal = calibrate_operator(profile, procedure, master)
    path = calibration_path(out, user)
    cal.save(path)
    doc: dict[str, Any] = {
        "user": user,
        "procedure": procedure,
        "master": master,
        "index_length": profile.index_length,
        "path": str(path),
        "sigma1_open": cal.sigma1_open,
        "sigma1_closed": cal.sigma1_closed,
        "n_samples": cal.basis.n_samples,
        "explained_variance_ratio": cal.basis.explained_variance_ratio,
    }
    if json:
        print_json(doc)
        return
    console.print(
        f"{user}: {procedure} calibration on the {master}, index {100 * profile.index_length:.1f}"
        f" cm, PC1 {100 * cal.basis.explained_variance_ratio[0]:.1f} % -> {path}"
    )


def haptic_decimation(rate: int) -> int:
    """SoftHand periods (1 ms) per haptic period for ``--haptic-rate`` (Hz).

    Raises
    ------
    DataError
        A rate that does not divide 1000 Hz.
    """
    if rate < 1 or rate > 1000 or 1000 % rate:
        raise DataError(
            f"--haptic-rate: expected a divisor of the SoftHand's 1000 Hz (1000, 500, 250, ...), "
            f"got {rate}"
        )
    return 1000 // rate


def calibration_master(master: str) -> str:
    """The exoskeleton a fresh calibration is made through (HGlove for a master not worn).

    A data glove reports its fingertips in the exoskeletons' operator frame.
    """
    from handsdvi.devices.registry import MASTERS

    return master if master in MASTERS else MASTERS[0]


def load_or_calibrate(
    operator: Path | None,
    user: str,
    master: str,
    procedure: Literal["full", "simplified"] = "simplified",
) -> tuple[Any, Any]:
    """The operator's calibration (a file, or a fresh one by ``procedure``) and profile."""
    from handsdvi.humans.calibration import calibrate_operator
    from handsdvi.humans.operator import profile_for_user
    from handsdvi.synergy.calibration import load_calibration

    if operator is not None:
        cal = load_calibration(operator)
        return cal, profile_for_user(cal.user)
    profile = profile_for_user(user)
    return calibrate_operator(profile, procedure, master), profile


def teleop(
    sim: Annotated[
        bool, typer.Option("--sim", help="Simulated operator, master and hand.")
    ] = False,
    law: Annotated[
        str, typer.Option(metavar=choices(("impedance", "brygo")), help="Force law.")
    ] = "impedance",
    scenario: Annotated[
        str, typer.Option(metavar=choices(("balls", "deviate", "benchmark")), help="Scenario.")
    ] = "balls",
    master: Annotated[str, typer.Option(metavar=_MASTERS, help=_MASTER_HELP)] = "hglove",
    hand: Annotated[str, typer.Option(metavar="NAME|PATH", help=_HAND_HELP)] = "softhand",
    operator: Annotated[
        Path | None, typer.Option(help="Calibration file (handsdvi calibrate).")
    ] = None,
    user: Annotated[str, typer.Option(help="Operator when no --operator file.")] = "operator",
    trials: Annotated[int, typer.Option(help="Benchmark trials per object.")] = 10,
    haptic_rate: Annotated[
        int, typer.Option(help="Rate of the haptic side (Hz); the SoftHand runs at 1000.")
    ] = 1000,
    json: Annotated[bool, typer.Option("--json", help="Print one JSON object only.")] = False,
    plot: Annotated[Path | None, typer.Option(help="Directory for the PNG figures.")] = None,
) -> None:
    """Run a bilateral session: operator -> exoskeleton -> synergy port -> SoftHand -> back."""
    from handsdvi.control.force_laws import law_names
    from handsdvi.devices.registry import check_master, check_slave
    from handsdvi.studies.teleop_scenarios import SCENARIOS, run_balls, run_deviate, run_json

    if not sim:
        raise DataError(
            "--sim: expected --sim, the only devices here are simulated; got no --sim; pass "
            "--sim (real devices run as stations over Zenoh: handsdvi station)"
        )
    one_of("--law", law, law_names())
    one_of("--scenario", scenario, SCENARIOS)
    check_master(master)
    check_slave(hand)
    if scenario == "benchmark" and hand not in SESSION_HANDS:
        raise DataError(
            f"--scenario benchmark: expected --hand in {SESSION_HANDS} (the seed 002 benchmark "
            f"on another hand is `handsdvi demo --hand`), got {hand!r}"
        )
    decimation = haptic_decimation(haptic_rate)
    if plot is not None:
        output_dir(plot, "--plot", must_exist=True)
    cal, profile = load_or_calibrate(operator, user, calibration_master(master))
    if hand == "softhand":
        identify_hand(json)
    summary: dict[str, Any] = {"scenario": scenario, "law": law, "master": master,
                               "user": cal.user, "haptic_rate": haptic_rate,
                               "hand": hand}  # fmt: skip
    if scenario == "benchmark":
        from handsdvi.studies.teleop_benchmark import run_teleop_benchmark

        with progress_bar(f"teleoperated benchmark, {law}", enabled=not json, unit="trial") as b:
            bench = run_teleop_benchmark(
                cal, profile, law, master, trials, progress=b, haptic_decimation=decimation
            )
        runs = bench.example_runs
        summary.update(bench.summary())
    elif scenario == "balls":
        with progress_bar(f"balls, {law}", enabled=not json, unit="ball") as b:
            runs = run_balls(
                cal, profile, law, master, progress=b, decimation=decimation, hand=hand
            )
        summary["runs"] = {r.name: r.metrics for r in runs}
    else:
        with progress_bar(f"deviate, {law}", enabled=not json) as b:
            runs = run_deviate(
                cal, profile, law, master, progress=b, decimation=decimation, hand=hand
            )
        summary["runs"] = {r.name: r.metrics for r in runs}
    summary["synergies"] = int(runs[0].record.sigma_s.shape[1]) if runs else 1
    if plot is not None:
        from handsdvi.viz.teleop_plots import plot_force_arrows, plot_scores, plot_sigma

        plot_sigma(runs, plot / f"{scenario}_sigma.png")
        plot_force_arrows(runs, plot / f"{scenario}_forces.png")
        if scenario == "benchmark":
            plot_scores(summary["scores"], plot / "benchmark_scores.png")
    if json:
        print_json(run_json(runs, summary))
        return
    _print_summary(summary)


def _print_summary(summary: dict[str, Any]) -> None:
    from rich.table import Table

    if "scores" in summary:
        t = Table(title=f"Grasp benchmark, {summary['law']} law ({summary['master']})")
        for c in ("object", "scores", "mean", "completed"):
            t.add_column(c, justify="right")
        for name, sc in summary["scores"].items():
            t.add_row(name, " ".join(f"{s:g}" for s in sc), f"{sum(sc) / len(sc):.2f}",
                      f"{sum(1 for s in sc if s == 1.0)}/{len(sc)}")  # fmt: skip
        console.print(t)
        console.print(f"mean score {summary['mean_score']:.3f}")
        return
    t = Table(title=f"{summary['scenario']}, {summary['law']} law ({summary['master']})")
    t.add_column("run")
    t.add_column("measured")
    for name, m in summary["runs"].items():
        t.add_row(name, ", ".join(f"{k} {_fmt(v)}" for k, v in m.items()))
    console.print(t)


def _fmt(v: Any) -> str:
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k}: {_fmt(x)}" for k, x in v.items()) + "}"
    if isinstance(v, float):
        return f"{v:.3g}"
    return str(v)
