"""`artprof sim`: run a scripted list of actions on the sim core and write PNG frames of each.

Example:
    artprof sim --scene 4 --seed 1 --out /tmp/run4 \\
        --actions 'navigate_to box_1; open_box box_1; navigate_to drawer_1; open_drawer drawer_1;
                   pick_up apple_1; navigate_to plate_1; put_down plate_1'

`pick_up apple_1` reads the apple's position from the simulator as a stand-in for perception
(the real system passes perception's estimate); `pick_up 0.45,0.05,0.42` passes a position.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Annotated

import typer

from schemas.executor import ActionResult

app = typer.Typer(help="Executor tools.", no_args_is_help=True)

VERBS = (
    "navigate_to",
    "pick_up",
    "put_down",
    "open_box",
    "open_drawer",
    "close",
    "inject_fault",
)


@dataclass(frozen=True)
class Step:
    verb: str
    arg: str


def parse_actions(text: str) -> list[Step]:
    """`verb arg; verb arg; ...` into steps; raises ValueError naming the bad part."""
    steps = []
    for part in text.replace("\n", " ").split(";"):
        words = part.split()
        if not words:
            continue
        if words[0] not in VERBS:
            raise ValueError(f"unknown action {words[0]!r}; known: {', '.join(VERBS)}")
        if len(words) != 2:
            raise ValueError(f"{part.strip()!r}: expected '<action> <id or x,y,z>'")
        steps.append(Step(words[0], words[1]))
    return steps


def _position(arg: str) -> tuple[float, float, float] | None:
    parts = arg.split(",")
    if len(parts) != 3:
        return None
    try:
        x, y, z = (float(p) for p in parts)
    except ValueError:
        return None
    return (x, y, z)


def run_step(executor: object, step: Step) -> ActionResult:
    """Run one scripted step on an `actions.Executor`."""
    from services.executor.actions import Executor

    assert isinstance(executor, Executor)
    pos = _position(step.arg)
    if step.verb == "navigate_to":
        return executor.navigate_to(target=None if pos else step.arg, position_m=pos)
    if step.verb == "pick_up":
        # stand-in for perception: the object's position from the simulator
        target = pos or tuple(float(v) for v in executor.world.object_position_m(step.arg))
        return executor.pick_up(target)  # type: ignore[arg-type]
    if step.verb == "put_down":
        return executor.put_down(target=None if pos else step.arg, position_m=pos)
    if step.verb == "open_box":
        return executor.open_box(step.arg)
    if step.verb == "open_drawer":
        return executor.open_drawer(step.arg)
    if step.verb == "close":
        return executor.close(step.arg)
    executor.inject_fault(step.arg)
    return ActionResult(action="inject_fault", success=True, reason=f"armed for {step.arg}")


@dataclass
class _Recorder:
    directory: Path
    count: int = 0


@app.command()
def sim(
    actions: Annotated[str, typer.Option(help="'verb arg; verb arg; ...'")],
    scene: Annotated[int, typer.Option(help="built-in scene 1..4")] = 1,
    scene_file: Annotated[Path | None, typer.Option(help="a scene TOML file instead")] = None,
    seed: Annotated[int, typer.Option(help="pose jitter seed")] = 0,
    out: Annotated[Path, typer.Option(help="directory for PNG frames")] = Path("sim_out"),
    frame_period_s: Annotated[float, typer.Option(help="sim seconds between frames")] = 0.5,
    width: Annotated[int, typer.Option()] = 480,
    height: Annotated[int, typer.Option()] = 360,
) -> None:
    """Run a scripted action list and write PNG frames (overview and robot camera) per action."""
    import cv2
    import numpy as np

    from services.executor.actions import Executor
    from services.executor.errors import ExecutorError
    from simulator import names
    from simulator.errors import SimulatorError
    from simulator.scene import scene_path
    from simulator.world import World

    try:
        steps = parse_actions(actions)
        world = World(scene_file or scene_path(scene), seed=seed)
        executor = Executor(world)
    except (ValueError, ExecutorError, SimulatorError) as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from exc
    out.mkdir(parents=True, exist_ok=True)
    rec = _Recorder(out)

    def grab(w: World) -> None:
        tiles = [
            w.render(cam, width, height, depth=False).rgb
            for cam in (names.OVERVIEW_CAMERA, names.ROBOT_CAMERA)
        ]
        img = np.concatenate(tiles, axis=1)
        cv2.imwrite(
            str(rec.directory / f"frame_{rec.count:04d}.png"), cv2.cvtColor(img, cv2.COLOR_RGB2BGR)
        )
        rec.count += 1

    world.add_observer(frame_period_s, grab)
    failures = 0
    for i, step in enumerate(steps):
        rec.directory = out / f"{i:02d}_{step.verb}_{step.arg.replace(',', '_')}"
        rec.directory.mkdir(exist_ok=True)
        rec.count = 0
        try:
            result = run_step(executor, step)
        except (ExecutorError, SimulatorError) as exc:
            typer.echo(f"{step.verb} {step.arg}: error: {exc}")
            failures += 1
            continue
        grab(world)
        mark = "ok  " if result.success else "FAIL"
        typer.echo(
            f"{mark} {step.verb} {step.arg}: {result.reason} "
            f"[{result.code or '-'}; sim {result.sim_time_s:.1f} s, wall {result.duration_s:.2f} s]"
        )
        failures += 0 if result.success else 1
    world.close()
    typer.echo(f"frames under {out}")
    raise typer.Exit(1 if failures else 0)


def main() -> None:
    app()


if __name__ == "__main__":
    main()
