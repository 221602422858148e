"""``handsdvi mapping`` commands."""

from __future__ import annotations

import typer

app = typer.Typer(
    help="Synergy mappings from the paradigmatic hand to robot hands, compared.",
    no_args_is_help=True,
)
