"""``handsdvi stats`` commands."""

from __future__ import annotations

import typer

app = typer.Typer(
    help="Statistical tools of seed 000: classification, replication, reduction, reconstruction.",
    no_args_is_help=True,
)
