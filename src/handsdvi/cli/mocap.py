"""``handsdvi mocap`` commands."""

from __future__ import annotations

import typer

app = typer.Typer(
    help="Motion-capture posture tracking of the paradigmatic hand (seed 000 slides 40-42).",
    no_args_is_help=True,
)
