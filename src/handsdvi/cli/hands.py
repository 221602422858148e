"""``handsdvi hands``: list the known hands, and check what the importer finds in a hand model.

``handsdvi hands list`` prints the built-in hands and the hands of ``../shared/hands``;
``handsdvi hands check PATH_OR_NAME`` imports a URDF/MJCF file (or a named hand) the way every
handsdvi tool will, and reports its joints, actuators, couplings, fingertips, palm and every guess
the importer made (issue 6, item 1; seed 000: device independence). ``--json`` prints exactly one
JSON object (keys of :meth:`handsdvi.devices.hands.ImportedHand.summary`, among them
``n_joints``, ``n_actuators``, ``fingertips``, ``couplings`` and ``warnings``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import numpy as np
import typer
from rich.table import Table

from handsdvi.cli.output import console, print_json

app = typer.Typer(
    help="Robot hands: list the known ones, check what the importer finds in a model file.",
    no_args_is_help=True,
)


@app.callback()
def _group() -> None:
    """Robot hands: list the known ones, check what the importer finds in a model file."""


def _rows() -> list[dict[str, Any]]:
    from handsdvi.devices.hands import BUILTIN_HANDS, SHARED_HANDS, shared_hand_path

    rows: list[dict[str, Any]] = [
        {"name": n, "kind": "builtin", "path": None} for n in BUILTIN_HANDS
    ]
    for n in SHARED_HANDS:
        p = shared_hand_path(n)
        if p is not None:
            rows.append({"name": n, "kind": "shared", "path": str(p)})
    return rows


@app.command("list")
def list_hands(
    json: Annotated[bool, typer.Option("--json", help="Print one JSON object only.")] = False,
) -> None:
    """List the built-in hands and the hands found in ../shared/hands."""
    from handsdvi.devices.registry import SLAVES, slave_sensing

    rows = _rows()
    known = {r["name"] for r in rows}
    rows += [{"name": n, "kind": "simulated", "path": None} for n in SLAVES if n not in known]
    for r in rows:
        r["synergies"], r["sensing"] = slave_sensing(r["name"])
    if json:
        print_json({"hands": rows})
        return
    t = Table(title="hands (use a name or any URDF/MJCF path with `handsdvi hands check`)")
    t.add_column("name")
    t.add_column("kind")
    t.add_column("model file")
    t.add_column("k")
    t.add_column("interaction sensing (as a slave)")
    for r in rows:
        path = r["path"] or ("seed 003 model" if r["kind"] == "simulated" else "generated MJCF")
        t.add_row(r["name"], r["kind"], path, str(r["synergies"]), r["sensing"])
    console.print(t)


def _fmt(x: float) -> str:
    return f"{x:.4g}"


@app.command("check")
def check(
    hand: Annotated[str, typer.Argument(help="A hand name (see `hands list`) or a model path.")],
    hand_file: Annotated[
        Path | None, typer.Option("--hand-file", help="YAML hand file for a model path.")
    ] = None,
    json: Annotated[bool, typer.Option("--json", help="Print one JSON object only.")] = False,
) -> None:
    """Import a hand and report what was found and what was guessed."""
    from handsdvi.devices.hands import open_hand

    h = open_hand(hand, hand_file)
    doc = h.summary()
    q_mid = h.joints_from_actuators(h.mid_actuation())
    tips_mid = h.fingertip_positions(q_mid)
    doc["fingertip_positions_mid"] = tips_mid
    if json:
        print_json(doc)
        return
    console.print(
        f"[bold]{h.name}[/bold] ({h.source}): {h.n_joints} joints, {h.n_actuators} actuators "
        f"({'position servos' if h.servo else 'own transmission'}), {h.n_fingertips} fingertips, "
        f"palm {h.palm_body!r}"
    )
    coupled = {c.joint: c for c in h.couplings}
    jt = Table(title="joints")
    for col in ("joint", "lower", "upper", "driven by"):
        jt.add_column(col, justify="right" if col in ("lower", "upper") else "left")
    for j, (lo, hi) in zip(h.joint_names, h.limits, strict=True):
        c = coupled.get(j)
        how = (
            "actuator"
            if c is None
            else ("locked" if c.leader is None else f"{_fmt(c.multiplier)} x {c.leader}")
            + ("" if c is None or c.offset == 0.0 else f" + {_fmt(c.offset)}")
        )
        jt.add_row(j, _fmt(lo), _fmt(hi), how)
    console.print(jt)
    ft = Table(title="fingertips (positions at mid-range, palm frame, mm)")
    for col in ("finger", "human", "site", "body", "x", "y", "z"):
        ft.add_column(col, justify="right" if col in ("x", "y", "z") else "left")
    for k in range(h.n_fingertips):
        ft.add_row(
            h.finger_names[k],
            h.human_fingers[k] or "?",
            h.fingertip_sites[k],
            h.fingertip_bodies[k],
            *(f"{1000 * v:.1f}" for v in np.asarray(tips_mid[k])),
        )
    console.print(ft)
    if h.warnings:
        wt = Table(title="guessed (set these in a hand file to be sure)")
        wt.add_column("#", justify="right")
        wt.add_column("warning")
        for i, w in enumerate(h.warnings, 1):
            wt.add_row(str(i), w)
        console.print(wt)
    else:
        console.print("nothing guessed.")
