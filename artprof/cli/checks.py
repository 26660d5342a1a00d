"""What the `artprof` commands check before anything starts, and how a whole job ends.

A scene, a world file, an events file or a goal the system could not use is refused here with
one line on stderr and exit code 2, before the router or a service starts; `summary` runs a
whole job (`artprof run`, `artprof experiment1`) and prints its summary as JSON when asked.
Every check imports the code it checks against: an import error is a broken checkout and
fails loudly.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Annotated, Any, NoReturn

import typer

from artprof.cli.errors import one_line, startup_error_lines
from artprof.system.launcher import StartupError
from schemas.events import EventError, load_events
from schemas.knowledge_planning import GoalError, parse_goal
from services.executor.layout import check_layout
from services.pyrobosim.errors import WorldFileError
from services.pyrobosim.mapping import world_path
from simulator.compose import compose
from simulator.errors import SceneError
from simulator.scene import load_scene, scene_path

WorldOpt = Annotated[
    str | None,
    typer.Option(
        help="PyRoboSim world YAML (a path, or a world PyRoboSim ships: test_world.yaml) "
        "instead of a MuJoCo scene"
    ),
]

SeedOpt = Annotated[int, typer.Option(help="scene jitter seed")]
FreePortOpt = Annotated[int | None, typer.Option(help="embedded router port (default: a free one)")]
LogDirOpt = Annotated[Path | None, typer.Option(help="where the services write their logs")]

EventsOpt = Annotated[
    Path | None,
    typer.Option(
        exists=True,
        dir_okay=False,
        help="an events TOML file: what someone moves, takes, closes or opens while the robot "
        "works ([[events]], docs/events.md)",
    ),
]


def refuse(message: str) -> NoReturn:
    """One line on stderr, exit code 2 (a usage error)."""
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(2)


def check_scene(
    scene: int | None, scene_file: Path | None, world: str | None = None, seed: int = 0
) -> None:
    """Refuse a scene the executor could not load before anything starts (one line, exit 2)."""
    if world is not None:
        if scene is not None or scene_file is not None:
            refuse("--world runs a PyRoboSim world: give no --scene or --scene-file")
        check_world(world)
        return
    try:
        if scene_file is not None:
            check_layout(compose(load_scene(scene_file), seed))
        elif scene is not None:
            scene_path(scene)
    except SceneError as exc:
        refuse(one_line(str(exc)))


def check_world(world: str) -> None:
    """Refuse a world file that does not exist before anything starts (one line, exit 2)."""
    try:
        world_path(world)
    except WorldFileError as exc:
        refuse(one_line(str(exc)))


def check_events(path: Path | None) -> None:
    """An events file's shape, before anything starts (its ids are the world's to check)."""
    if path is None:
        return
    try:
        load_events(path)
    except EventError as exc:
        refuse(f"--events: {one_line(str(exc))}")


def check_goals(goals: Sequence[str], task: str | None, obj: str | None, place: str | None) -> None:
    """`--goal` conditions that parse, and not beside a task."""
    if goals and (task is not None or obj is not None or place is not None):
        refuse("--goal and --task (--object, --place) are exclusive")
    for text in goals:
        try:
            parse_goal(text)
        except GoalError as exc:
            refuse(f"--goal: {exc}")


def startup_failed(exc: StartupError) -> NoReturn:
    """The lines of a failed start (which service, its log's tail), exit code 2."""
    for line in startup_error_lines(exc):
        typer.echo(line, err=True)
    raise typer.Exit(2) from exc


def summary(run: Callable[[], dict[str, Any]], as_json: bool) -> dict[str, Any]:
    """Run a whole job; its summary, printed as JSON when asked."""
    try:
        result = run()
    except StartupError as exc:
        startup_failed(exc)
    if as_json:
        typer.echo(json.dumps(result, indent=2))
    return result
