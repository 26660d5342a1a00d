"""`artprof`: start the system and talk to its services from a terminal.

This module owns the top-level command: `app` (with `--debug`), `up`, `run` and `detect`, and
where the other command groups come from (`kb` from `artprof.cli.kb`, `view` from
`artprof.cli.view`, and the services' own `perception`, `scenes` and `sim` when they exist in
this checkout); `main` is the console script. How a command reaches the services is
`artprof.cli.client`'s.
"""

from __future__ import annotations

import json
import signal
import sys
import threading
from pathlib import Path
from typing import Annotated

import typer

from artprof.cli.checks import (
    EventsOpt,
    FreePortOpt,
    LogDirOpt,
    SeedOpt,
    WorldOpt,
    check_events,
    check_goals,
    check_scene,
    refuse,
    startup_failed,
    summary,
)
from artprof.cli.client import (
    Client,
    ClientConfigOpt,
    ConnectOpt,
    JsonOpt,
    PrefixOpt,
    TimeoutOpt,
    print_reply,
)
from artprof.cli.errors import Commands
from artprof.cli.kb import kb_app
from artprof.cli.view import view
from artprof.conformance.suite import SuiteOptions, run_suite
from artprof.conformance.suite import failed as failed_checks
from artprof.conformance.suite import lines as suite_lines
from artprof.conformance.suite import summary as suite_summary
from artprof.system.experiment1 import EXPERIMENT1_SCENES, Experiment1Options, run_experiment1
from artprof.system.launcher import (
    SERVICE_MODULES,
    LaunchConfig,
    Launcher,
    StartupError,
    world_launch,
)
from artprof.system.runner import RunOptions, run_task
from artprof.viewer.server import port_in_use
from core import zenoh_helper as zh
from schemas.common import DEFAULT_PREFIX
from schemas.perception import DETECT_KEY, DetectionBatch, DetectRequest
from schemas.planner import RunRequest
from services.executor.cli import sim
from services.executor.scenes_cli import app as scenes_app
from services.perception.cli import app as perception_app

HELP = "`artprof`: start the system and talk to its services from a terminal."

app = typer.Typer(help=HELP, no_args_is_help=True, add_completion=False, cls=Commands)
app.add_typer(kb_app, name="kb")


@app.callback()
def _options(
    debug: Annotated[
        bool,
        typer.Option(
            "--debug", envvar="ARTPROF_DEBUG", help="show the traceback of an unexpected error"
        ),
    ] = False,
) -> None:
    """`artprof`: start the system and talk to its services from a terminal."""


# ------------------------------------------------------------------------------- up


@app.command()
def up(
    port: Annotated[int, typer.Option(help="router port on 127.0.0.1")] = zh.DEFAULT_ROUTER_PORT,
    prefix: PrefixOpt = DEFAULT_PREFIX,
    services: Annotated[
        str | None, typer.Option(help="comma-separated services (default: all four)")
    ] = None,
    scene: Annotated[int | None, typer.Option(help="scene number to load in the executor")] = None,
    scene_file: Annotated[Path | None, typer.Option(help="scene file to load instead")] = None,
    world: WorldOpt = None,
    seed: SeedOpt = 0,
    journal: Annotated[Path | None, typer.Option(help="knowledge ABox journal file")] = None,
    ontology: Annotated[list[Path] | None, typer.Option(help="extra OWL file (repeatable)")] = None,
    log_dir: Annotated[Path | None, typer.Option(help="write each service's log here")] = None,
    ground_truth: Annotated[
        bool,
        typer.Option(
            help="serve executor/eval/ground_truth, the simulator's truth for tests and "
            "evaluation (the knowledge base and planner never ask it)"
        ),
    ] = False,
    events: EventsOpt = None,
) -> None:
    """Start the embedded router and the services; stop them all with Ctrl-C."""
    check_scene(scene, scene_file, world, seed)
    check_events(events)
    if port_in_use(port):
        typer.echo(
            f"error: port {port} is in use on 127.0.0.1 (another `artprof up`?) - stop it, "
            "or pick another with --port",
            err=True,
        )
        raise typer.Exit(2)
    names = services.split(",") if services else list(SERVICE_MODULES)
    modules: dict[str, str] = {}
    extra: dict[str, list[str]] = {"knowledge": [], "executor": []}
    if world is not None:
        world_names, modules, extra["executor"] = world_launch(world, seed)
        names = [n for n in names if n in world_names]
    if journal is not None:
        extra["knowledge"] += ["--journal-path", str(journal)]
    for path in ontology or []:
        extra["knowledge"] += ["--ontology-paths", str(path)]
    if scene is not None:
        extra["executor"] += ["--scene", str(scene)]
    if scene_file is not None:
        extra["executor"] += ["--scene-file", str(scene_file)]
    if world is None:
        extra["executor"] += ["--seed", str(seed)]
    if ground_truth:
        extra["executor"] += ["--ground-truth"]
    if events is not None:
        extra["executor"] += ["--events", str(events)]
    config = LaunchConfig(
        port=port,
        prefix=prefix,
        services=names,
        extra_args=extra,
        log_dir=log_dir,
        modules=modules,
    )
    stop = threading.Event()
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    launcher = Launcher(config)
    try:
        launcher.start()
        if {"executor", "knowledge"} <= set(names):
            semantic_map = launcher.load_semantic_map()
            typer.echo(f"loaded the semantic map of {semantic_map.scene} into the knowledge base")
        typer.echo(f"artprof up on {launcher.endpoint}: {', '.join(names)} ready (Ctrl-C stops)")
        sys.stdout.flush()
        stop.wait()
    except StartupError as exc:
        startup_failed(exc)
    finally:
        launcher.close()
    typer.echo("stopped")


# ------------------------------------------------------------------------------- run


@app.command()
def run(
    scene: Annotated[int | None, typer.Option(help="scene number (1-4)")] = None,
    scene_file: Annotated[Path | None, typer.Option(help="scene file instead of a number")] = None,
    world: WorldOpt = None,
    seed: SeedOpt = 0,
    task: Annotated[
        str | None, typer.Option(help="task class the ontology knows (default TakeAnAppleToPlate)")
    ] = None,
    obj: Annotated[str | None, typer.Option("--object", help="object for a generic task")] = None,
    place: Annotated[str | None, typer.Option("--place", help="place for a generic task")] = None,
    goal: Annotated[
        list[str] | None,
        typer.Option(
            metavar="CONDITION",
            help="a goal condition instead of a task, repeatable: 'THING on PLACE', "
            "'every CLASS in PLACE', 'THING closed' (docs/goals.md)",
        ),
    ] = None,
    record: Annotated[Path | None, typer.Option(help="write a Rerun recording (.rrd) here")] = None,
    max_depth: Annotated[int, typer.Option(help="MAXLEN of Algorithm 1")] = 2,
    connect: ConnectOpt = None,
    config: Annotated[
        Path | None,
        typer.Option(
            "--config", exists=True, dir_okay=False, help="zenoh JSON5 client config for --connect"
        ),
    ] = None,
    port: FreePortOpt = None,
    prefix: PrefixOpt = DEFAULT_PREFIX,
    log_dir: LogDirOpt = None,
    as_json: JsonOpt = False,
    timeout: Annotated[float, typer.Option(help="longest the task may take, s")] = 900.0,
    load_map: Annotated[
        bool,
        typer.Option(
            help="with --connect: load the executor's semantic map into the knowledge base first"
        ),
    ] = False,
    events: EventsOpt = None,
) -> None:
    """Run a task or a goal end to end: start everything, plan, act, record, stop; exit 1 on
    failure."""
    if events is not None and connect:
        refuse("--events goes to the executor `artprof run` starts, not --connect")
    check_events(events)
    check_goals(goal or [], task, obj, place)
    if not connect:
        check_scene(scene, scene_file, world, seed)
    options = RunOptions(
        scene=scene,
        scene_file=scene_file,
        world=world,
        seed=seed,
        task=task,
        goals=goal or [],
        object=obj,
        place=place,
        record=record,
        max_depth=max_depth,
        connect=connect,
        port=port,
        prefix=prefix,
        log_dir=log_dir,
        zenoh_config=config,
        load_map=load_map,
        timeout_s=timeout,
        echo=None if as_json else typer.echo,
        extra_args={"executor": ["--events", str(events)]} if events is not None else None,
    )
    result = summary(lambda: run_task(options), as_json)
    raise typer.Exit(0 if result["success"] else 1)


# ------------------------------------------------------------------------------- conformance


@app.command()
def conformance(
    connect: Annotated[
        str, typer.Option(help="endpoint of the router the executor is a client of")
    ] = zh.DEFAULT_ROUTER_ENDPOINT,
    prefix: PrefixOpt = DEFAULT_PREFIX,
    config: ClientConfigOpt = None,
    task: Annotated[str, typer.Option(help="the scripted fetch's task")] = "TakeAnAppleToPlate",
    obj: Annotated[str | None, typer.Option("--object", help="its object (generic task)")] = None,
    place: Annotated[str | None, typer.Option("--place", help="its place (generic task)")] = None,
    fetch: Annotated[
        bool, typer.Option(help="run the scripted fetch through knowledge and planner")
    ] = True,
    action_timeout: Annotated[float, typer.Option(help="longest one action may take, s")] = 120.0,
    as_json: JsonOpt = False,
) -> None:
    """Check an executor against the executor contract (docs/executor-contract.md); exit 1 on
    a failed check."""
    options = SuiteOptions(
        connect=connect,
        prefix=prefix,
        zenoh_config=config,
        fetch=fetch,
        run=RunRequest(task=task, object=obj, place=place),
        action_timeout_s=action_timeout,
    )
    report = run_suite(options)
    if as_json:
        typer.echo(json.dumps(suite_summary(report), indent=2))
    else:
        for line in suite_lines(report):
            typer.echo(line)
    raise typer.Exit(1 if failed_checks(report) else 0)


# ------------------------------------------------------------------------------- experiment1


@app.command()
def experiment1(
    seed: SeedOpt = 0,
    out: Annotated[Path, typer.Option(help="where the report goes")] = Path("experiment1"),
    scene_file: Annotated[
        Path | None, typer.Option(help="scene file (default: the robot's Table 4 scene)")
    ] = None,
    robot: Annotated[
        str, typer.Option(help="robot model: youbot, or redbot (the dual-arm robot of 6.1)")
    ] = "youbot",
    hold: Annotated[float, typer.Option(help="how long each object is held lifted, s")] = 2.0,
    port: FreePortOpt = None,
    log_dir: LogDirOpt = None,
    as_json: JsonOpt = False,
) -> None:
    """Paper 6.1: perceive each Table 4 object, choose its operator, pick it up with that
    grasp, hold it, set it down; write Table 4, the similarity heat map and the grasp strip;
    exit 1 when an object the robot can lift was not lifted."""
    if robot not in EXPERIMENT1_SCENES:
        known = ", ".join(sorted(EXPERIMENT1_SCENES))
        raise typer.BadParameter(f"unknown robot {robot!r}; known: {known}", param_hint="--robot")
    path = scene_file or EXPERIMENT1_SCENES[robot]
    check_scene(None, path, None, seed)
    options = Experiment1Options(
        scene_file=path,
        seed=seed,
        out_dir=out,
        hold_s=hold,
        port=port,
        log_dir=log_dir,
        echo=None if as_json else typer.echo,
    )
    result = summary(lambda: run_experiment1(options), as_json)
    raise typer.Exit(0 if result["success"] else 1)


# ------------------------------------------------------------------------------- detect


@app.command("detect")
def detect(
    cls: Annotated[str | None, typer.Option("--class", help="keep only this label")] = None,
    config: ClientConfigOpt = None,
    camera: Annotated[str, typer.Option(help="which camera's newest frame")] = "robot_cam",
    fresh: Annotated[bool, typer.Option(help="wait for a frame newer than the request")] = True,
    connect: ConnectOpt = None,
    prefix: PrefixOpt = DEFAULT_PREFIX,
    as_json: JsonOpt = False,
    timeout: TimeoutOpt = 15.0,
) -> None:
    """Detect objects in the newest camera frame (perception's synchronous mode)."""
    req = DetectRequest(class_filter=cls, camera=camera, fresh=fresh)
    reply = Client(config).request(DETECT_KEY, req, DetectionBatch, connect, prefix, timeout)
    lines = []
    for d in reply.detections:
        where = (
            "" if d.position_m is None else " at ({:.2f}, {:.2f}, {:.2f}) m".format(*d.position_m)
        )
        size = "" if d.size_m is None else " size {:.3f} x {:.3f} x {:.3f} m".format(*d.size_m)
        lines.append(f"{d.label}\t{d.score:.2f}{where}{size}")
    print_reply(reply, as_json, "\n".join(lines) or "nothing detected")


app.command()(view)
app.add_typer(perception_app, name="perception")
app.add_typer(scenes_app, name="scenes")
app.command("sim")(sim)


def main() -> None:
    """Console-script entry point."""
    app()


if __name__ == "__main__":
    main()
