"""`artprof scenes generate`: random valid rooms in the scene format, with an index of targets."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

app = typer.Typer(help="Scene files: generate random rooms.", no_args_is_help=True)


@app.command()
def generate(
    out: Annotated[Path, typer.Option(help="directory for room_*.toml and index.json")],
    count: Annotated[int, typer.Option(help="how many rooms", min=1)] = 10,
    seed: Annotated[int, typer.Option(help="draws the rooms (same seed, same rooms)")] = 0,
    events: Annotated[
        bool,
        typer.Option(
            "--events",
            help="one or two events in each room: the apple moved or taken away, a container "
            "shut after the robot opened it (docs/events.md)",
        ),
    ] = False,
) -> None:
    """Write COUNT random rooms (tables, plate, box, cabinet with drawer, the apple anywhere a
    person could leave it, distractors), each checked to lay out, and index.json saying where
    each room's apple is (and, with --events, what happens in it)."""
    from services.executor.generate import write_rooms

    index = write_rooms(count, seed, out, events=events)
    kinds: dict[str, int] = {}
    for room in index:
        key = f"{room['kind']} ({'open' if room['open'] else 'closed'})"
        kinds[key] = kinds.get(key, 0) + 1
    happen: dict[str, int] = {}
    for room in index:
        for kind in room.get("event_kinds", []):
            happen[kind] = happen.get(kind, 0) + 1
    typer.echo(
        f"wrote {len(index)} rooms to {out} (apple: "
        + ", ".join(f"{k} {v}" for k, v in sorted(kinds.items()))
        + (
            "; events: " + ", ".join(f"{k} {v}" for k, v in sorted(happen.items()))
            if events
            else ""
        )
        + f"); index: {out / 'index.json'}"
    )
