"""Entry point of the ``handsdvi`` command.

Every library error (:class:`~handsdvi.errors.HandsDviError`) is turned into one line on stderr
and exit status 2; usage errors also exit with 2 (typer's convention).
"""

from __future__ import annotations

import sys
import warnings

import typer

from handsdvi import __version__
from handsdvi.cli import (
    arm,
    demo,
    grasp,
    grasp_suite,
    hands,
    main_job,
    mapping,
    mocap,
    pneumatic,
    record,
    softhand,
    station,
    stats,
    synergies,
    teleop,
)
from handsdvi.cli.output import err_console
from handsdvi.errors import HandsDviError, HandsDviWarning

app = typer.Typer(
    name="handsdvi",
    help="Device-independent programming and control of robotic hands through synergies.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)
app.add_typer(synergies.app, name="synergies")
app.add_typer(softhand.app, name="softhand")
app.add_typer(grasp.app, name="grasp")
app.add_typer(hands.app, name="hands")
app.add_typer(arm.app, name="arm")
app.add_typer(station.app, name="station")
app.add_typer(record.app, name="record")
app.add_typer(pneumatic.app, name="pneumatic")
app.add_typer(stats.app, name="stats")
app.add_typer(mocap.app, name="mocap")
app.add_typer(mapping.app, name="mapping")
app.command("replay")(record.replay)
app.command("keys")(station.keys)
synergies.app.command("demo")(demo.demo)
app.command("demo")(main_job.demo)
app.command("calibrate")(teleop.calibrate)
app.command("teleop")(teleop.teleop)
app.command("grasp-suite")(grasp_suite.grasp_suite)


@app.command("version")
def version() -> None:
    """Print the handsdvi version."""
    typer.echo(__version__)


def _show_warning(
    message: Warning | str,
    category: type[Warning],
    filename: str,
    lineno: int,
    file: object = None,
    line: str | None = None,
) -> None:
    err_console.print(f"[yellow]warning:[/yellow] {message}", highlight=False)


def main(argv: list[str] | None = None) -> None:
    """Run the CLI; library errors exit with status 2 and one message on stderr."""
    warnings.simplefilter("default", HandsDviWarning)
    previous = warnings.showwarning
    warnings.showwarning = _show_warning
    try:
        app(args=argv, prog_name="handsdvi", standalone_mode=True)
    except HandsDviError as e:
        err_console.print(f"[red]error:[/red] {e}", highlight=False, soft_wrap=True)
        sys.exit(2)
    finally:
        warnings.showwarning = previous


if __name__ == "__main__":  # pragma: no cover
    main()
