"""`artprof`: start the system and talk to its services from a terminal."""

from __future__ import annotations

import importlib
import importlib.util
import json
import signal
import sys
import threading
from pathlib import Path
from typing import Annotated, Any, NoReturn

import msgspec
import typer

from artprof import zenoh_helper as zh
from artprof.cli_errors import Commands, one_line, startup_error_lines
from artprof.launcher import (
    LaunchConfig,
    Launcher,
    StartupError,
    available_services,
    world_launch,
)
from artprof.viewer import port_in_use
from artprof.viewer_cli import view
from schemas import knowledge as kn
from schemas.common import DEFAULT_PREFIX, full_key
from schemas.perception import DETECT_KEY, DetectionBatch, DetectRequest

app = typer.Typer(help=__doc__, no_args_is_help=True, add_completion=False, cls=Commands)
kb_app = typer.Typer(help="Ask the knowledge base.", no_args_is_help=True)
app.add_typer(kb_app, name="kb")

ConnectOpt = Annotated[
    list[str] | None,
    typer.Option("--connect", help=f"router endpoint (default {zh.DEFAULT_ROUTER_ENDPOINT})"),
]
PrefixOpt = Annotated[str, typer.Option("--prefix", help="key prefix")]
WorldOpt = Annotated[
    str | None,
    typer.Option(
        help="PyRoboSim world YAML (a path, or a world PyRoboSim ships: test_world.yaml) "
        "instead of a MuJoCo scene"
    ),
]
JsonOpt = Annotated[bool, typer.Option("--json", help="print the reply as JSON")]
TimeoutOpt = Annotated[float, typer.Option("--timeout", help="seconds to wait for the reply")]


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


_zenoh_config: dict[str, Path | None] = {"path": None}
"""The `--config` zenoh file given to `artprof kb` or `artprof detect` (logins, TLS)."""


@kb_app.callback()
def _kb_options(
    config: Annotated[
        Path | None,
        typer.Option(
            "--config", exists=True, dir_okay=False, help="zenoh JSON5 client config (logins, TLS)"
        ),
    ] = None,
) -> None:
    """Ask the knowledge base."""
    _zenoh_config["path"] = config


def _session(connect: list[str] | None, prefix: str) -> Any:
    config = _zenoh_config["path"]
    options = zh.ZenohOptions(
        mode="client",
        connect=connect or [zh.DEFAULT_ROUTER_ENDPOINT],
        prefix=prefix,
        config_path=str(config) if config is not None else None,
    )
    return zh.open_session(options)


def _request(
    suffix: str,
    request: Any,
    reply_type: type[Any],
    connect: list[str] | None,
    prefix: str,
    timeout_s: float,
) -> Any:
    session = _session(connect, prefix)  # no router: NotConnectedError, see error_lines
    try:
        return zh.call(session, full_key(prefix, suffix), request, reply_type, timeout_s=timeout_s)
    finally:
        session.close()


def _print(reply: Any, as_json: bool, text: str) -> None:
    if as_json:
        typer.echo(json.dumps(msgspec.to_builtins(reply), indent=2))
    else:
        typer.echo(text)


# ------------------------------------------------------------------------------- up


def _check_scene(
    scene: int | None, scene_file: Path | None, world: str | None = None, seed: int = 0
) -> None:
    """Refuse a scene the executor could not load before anything starts (one line, exit 2)."""
    if world is not None:
        if scene is not None or scene_file is not None:
            typer.echo(
                "error: --world runs a PyRoboSim world: give no --scene or --scene-file", err=True
            )
            raise typer.Exit(2)
        _check_world(world)
        return
    try:
        from services.executor.errors import SceneError
        from services.executor.layout import check_layout
        from services.executor.scene import compose, load_scene, scene_path
    except ImportError:  # no executor in this checkout: nothing to check against
        return
    try:
        if scene_file is not None:
            check_layout(compose(load_scene(scene_file), seed))
        elif scene is not None:
            scene_path(scene)
    except SceneError as exc:
        typer.echo(f"error: {one_line(str(exc))}", err=True)
        raise typer.Exit(2) from exc


def _check_world(world: str) -> None:
    """Refuse a world file that does not exist before anything starts (one line, exit 2)."""
    try:
        from services.pyrobosim.errors import WorldFileError
        from services.pyrobosim.mapping import world_path
    except ImportError as exc:
        typer.echo(f"error: --world needs PyRoboSim ({exc})", err=True)
        raise typer.Exit(2) from exc
    try:
        world_path(world)
    except WorldFileError as exc:
        typer.echo(f"error: {one_line(str(exc))}", err=True)
        raise typer.Exit(2) from exc


def _startup_failed(exc: StartupError) -> NoReturn:
    for line in startup_error_lines(exc):
        typer.echo(line, err=True)
    raise typer.Exit(2) from exc


@app.command()
def up(
    port: Annotated[int, typer.Option(help="router port on 127.0.0.1")] = zh.DEFAULT_ROUTER_PORT,
    prefix: PrefixOpt = DEFAULT_PREFIX,
    services: Annotated[
        str | None, typer.Option(help="comma-separated services (default: all that exist)")
    ] = None,
    scene: Annotated[int | None, typer.Option(help="scene number to load in the executor")] = None,
    scene_file: Annotated[Path | None, typer.Option(help="scene file to load instead")] = None,
    world: WorldOpt = None,
    seed: Annotated[int, typer.Option(help="scene jitter seed")] = 0,
    journal: Annotated[Path | None, typer.Option(help="knowledge ABox journal file")] = None,
    ontology: Annotated[list[Path] | None, typer.Option(help="extra OWL file (repeatable)")] = None,
    log_dir: Annotated[Path | None, typer.Option(help="write each service's log here")] = None,
) -> None:
    """Start the embedded router and the services; stop them all with Ctrl-C."""
    _check_scene(scene, scene_file, world, seed)
    if port_in_use(port):
        typer.echo(
            f"error: port {port} is in use on 127.0.0.1 (another `artprof up`?) - stop it, "
            "or pick another with --port",
            err=True,
        )
        raise typer.Exit(2)
    names = services.split(",") if services else available_services()
    modules: dict[str, str] = {}
    extra: dict[str, list[str]] = {"knowledge": [], "executor": []}
    if world is not None:
        world_names, modules, extra["executor"] = world_launch(world, seed)
        names = [n for n in names if n in world_names]
    if journal is not None:
        extra["knowledge"] += ["--journal", str(journal)]
    for path in ontology or []:
        extra["knowledge"] += ["--ontology", str(path)]
    if scene is not None:
        extra["executor"] += ["--scene", str(scene)]
    if scene_file is not None:
        extra["executor"] += ["--scene-file", str(scene_file)]
    if world is None:
        extra["executor"] += ["--seed", str(seed)]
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
        _startup_failed(exc)
    finally:
        launcher.close()
    typer.echo("stopped")


# ------------------------------------------------------------------------------- run


@app.command()
def run(
    scene: Annotated[int | None, typer.Option(help="scene number (1-4)")] = None,
    scene_file: Annotated[Path | None, typer.Option(help="scene file instead of a number")] = None,
    world: WorldOpt = None,
    seed: Annotated[int, typer.Option(help="scene jitter seed")] = 0,
    task: Annotated[str, typer.Option(help="task class the ontology knows")] = "TakeAnAppleToPlate",
    obj: Annotated[str | None, typer.Option("--object", help="object for a generic task")] = None,
    place: Annotated[str | None, typer.Option("--place", help="place for a generic task")] = None,
    record: Annotated[Path | None, typer.Option(help="write a Rerun recording (.rrd) here")] = None,
    max_depth: Annotated[int, typer.Option(help="MAXLEN of Algorithm 1")] = 2,
    connect: ConnectOpt = None,
    config: Annotated[
        Path | None,
        typer.Option(
            "--config", exists=True, dir_okay=False, help="zenoh JSON5 client config for --connect"
        ),
    ] = None,
    port: Annotated[
        int | None, typer.Option(help="embedded router port (default: a free one)")
    ] = None,
    prefix: PrefixOpt = DEFAULT_PREFIX,
    log_dir: Annotated[
        Path | None, typer.Option(help="where the services write their logs")
    ] = None,
    as_json: JsonOpt = False,
    timeout: Annotated[float, typer.Option(help="longest the task may take, s")] = 900.0,
) -> None:
    """Run a task end to end: start everything, plan, act, record, stop; exit 1 on failure."""
    if not connect:
        _check_scene(scene, scene_file, world, seed)
    from artprof.runner import RunOptions, run_task

    options = RunOptions(
        scene=scene,
        scene_file=scene_file,
        world=world,
        seed=seed,
        task=task,
        object=obj,
        place=place,
        record=record,
        max_depth=max_depth,
        connect=connect,
        port=port,
        prefix=prefix,
        log_dir=log_dir,
        zenoh_config=config,
        timeout_s=timeout,
        echo=None if as_json else typer.echo,
    )
    try:
        summary = run_task(options)
    except StartupError as exc:
        _startup_failed(exc)
    if as_json:
        typer.echo(json.dumps(summary, indent=2))
    raise typer.Exit(0 if summary["success"] else 1)


# ------------------------------------------------------------------------------- kb


@kb_app.command("ask")
def kb_ask(
    goal: Annotated[str, typer.Argument(help="Prolog goal, e.g. \"instance_of(X, ap:'Fruit')\"")],
    limit: Annotated[int, typer.Option(help="most solutions")] = 100,
    goal_timeout: Annotated[float, typer.Option(help="goal time limit, s")] = 2.0,
    connect: ConnectOpt = None,
    prefix: PrefixOpt = DEFAULT_PREFIX,
    as_json: JsonOpt = False,
    timeout: TimeoutOpt = 15.0,
) -> None:
    """Run a Prolog goal in the sandbox (json_prolog)."""
    req = kn.AskRequest(goal=goal, limit=limit, timeout_s=goal_timeout)
    reply = _request(kn.ASK_KEY, req, kn.AskReply, connect, prefix, timeout)
    lines = [json.dumps(s) for s in reply.solutions] or ["false."]
    if reply.truncated:
        lines.append(f"... (first {limit} solutions)")
    _print(reply, as_json, "\n".join(lines))


@kb_app.command("instances")
def kb_instances(
    cls: Annotated[str, typer.Argument(metavar="CLASS", help="ontology class, e.g. Fruit")],
    detect: Annotated[bool, typer.Option(help="run perception's detect first")] = False,
    include_hidden: Annotated[bool, typer.Option(help="include objects no longer seen")] = False,
    connect: ConnectOpt = None,
    prefix: PrefixOpt = DEFAULT_PREFIX,
    as_json: JsonOpt = False,
    timeout: TimeoutOpt = 15.0,
) -> None:
    """Instances of a class or its subclasses."""
    req = kn.InstancesRequest(cls=cls, detect=detect, include_hidden=include_hidden)
    reply = _request(kn.INSTANCES_KEY, req, kn.InstancesReply, connect, prefix, timeout)
    lines = []
    for inst in reply.instances:
        pos = (
            ""
            if inst.position_m is None
            else " at ({:.2f}, {:.2f}, {:.2f}) m".format(*inst.position_m)
        )
        lines.append(
            f"{inst.id}\t{inst.cls}\t{inst.source}{pos}{'' if inst.visible else ' (not seen)'}"
        )
    _print(reply, as_json, "\n".join(lines) or f"no instances of {cls}")


@kb_app.command("operator")
def kb_operator(
    action: Annotated[str, typer.Argument(help="action class, e.g. PickingUpAnObject")],
    obj: Annotated[str, typer.Argument(metavar="OBJECT", help="object class or instance id")],
    connect: ConnectOpt = None,
    prefix: PrefixOpt = DEFAULT_PREFIX,
    as_json: JsonOpt = False,
    timeout: TimeoutOpt = 15.0,
) -> None:
    """The manipulation operator for an action on an object (by similarity when novel)."""
    req = kn.OperatorRequest(action=action, object=obj)
    reply = _request(kn.OPERATOR_KEY, req, kn.OperatorReply, connect, prefix, timeout)
    how = "exact" if reply.exact else f"by similarity {reply.similarity:.2f}"
    _print(reply, as_json, f"{reply.operator} ({how}) -> {reply.service_name}")


@kb_app.command("similarity")
def kb_similarity(
    a: Annotated[str, typer.Argument(help="class or instance")],
    b: Annotated[str, typer.Argument(help="class or instance")],
    connect: ConnectOpt = None,
    prefix: PrefixOpt = DEFAULT_PREFIX,
    as_json: JsonOpt = False,
    timeout: TimeoutOpt = 15.0,
) -> None:
    """Operation similarity of two objects (paper eq. 1)."""
    req = kn.SimilarityRequest(a=a, b=b)
    reply = _request(kn.SIMILARITY_KEY, req, kn.SimilarityReply, connect, prefix, timeout)
    scores = ", ".join(f"{k} {v:+g}" for k, v in reply.scores.items())
    _print(reply, as_json, f"SIM({reply.a}, {reply.b}) = {reply.similarity:.2f}  [{scores}]")


@kb_app.command("task")
def kb_task(
    task: Annotated[str, typer.Argument(help="task class")] = "PuttingSomethingSomewhere",
    obj: Annotated[str | None, typer.Option("--object", help="object class or instance")] = None,
    place: Annotated[str | None, typer.Option("--place", help="place class or instance")] = None,
    connect: ConnectOpt = None,
    prefix: PrefixOpt = DEFAULT_PREFIX,
    as_json: JsonOpt = False,
    timeout: TimeoutOpt = 15.0,
) -> None:
    """Instantiate a task and print its action sequence."""
    req = kn.TaskRequest(task=task, object=obj, place=place)
    reply = _request(kn.TASK_KEY, req, kn.TaskReply, connect, prefix, timeout)
    lines = [f"{reply.task}: {reply.object_acted_on} -> {reply.to_location}"]
    lines += [f"  {a.id}  {a.cls}  via {a.operator} ({a.service_name})" for a in reply.actions]
    _print(reply, as_json, "\n".join(lines))


@kb_app.command("preconditions")
def kb_preconditions(
    action: Annotated[str, typer.Argument(help="action instance id")],
    detect: Annotated[bool, typer.Option(help="run perception's detect first")] = True,
    connect: ConnectOpt = None,
    prefix: PrefixOpt = DEFAULT_PREFIX,
    as_json: JsonOpt = False,
    timeout: TimeoutOpt = 15.0,
) -> None:
    """Whether an action instance's preconditions hold now, and why not."""
    req = kn.ConditionRequest(action=action, detect=detect)
    reply = _request(kn.PRECONDITIONS_KEY, req, kn.PreconditionsReply, connect, prefix, timeout)
    lines = [f"{reply.action}: {'can execute' if reply.holds else 'cannot execute'}"]
    lines += [
        f"  {'ok ' if c.holds else 'NO '} {c.condition}({c.subject}) {c.reason}"
        for c in reply.conditions
    ]
    _print(reply, as_json, "\n".join(lines))


@kb_app.command("alternatives")
def kb_alternatives(
    action: Annotated[str, typer.Argument(help="action instance id")],
    connect: ConnectOpt = None,
    prefix: PrefixOpt = DEFAULT_PREFIX,
    as_json: JsonOpt = False,
    timeout: TimeoutOpt = 15.0,
) -> None:
    """Pre-action sequences that could make an action's preconditions hold."""
    req = kn.ConditionRequest(action=action, detect=False)
    reply = _request(kn.ALTERNATIVES_KEY, req, kn.AlternativesReply, connect, prefix, timeout)
    lines = [
        " -> ".join(f"{a.cls}({a.object_acted_on or a.to_location})" for a in seq)
        for seq in reply.sequences
    ]
    _print(reply, as_json, "\n".join(lines) or reply.explanation)


@kb_app.command("tell")
def kb_tell(
    subject: Annotated[str, typer.Argument(help="subject IRI or ap:Name")],
    predicate: Annotated[str, typer.Argument(help="property IRI or ap:name")],
    obj: Annotated[str, typer.Argument(metavar="OBJECT", help="IRI, name or literal")],
    literal: Annotated[bool, typer.Option(help="the object is a literal string")] = False,
    connect: ConnectOpt = None,
    prefix: PrefixOpt = DEFAULT_PREFIX,
    as_json: JsonOpt = False,
    timeout: TimeoutOpt = 15.0,
) -> None:
    """Assert one fact into the ABox (validated against the ontology's vocabulary)."""
    value: str | float = obj
    if not literal:
        try:
            value = float(obj)
        except ValueError:
            value = obj
    req = kn.TellRequest(triples=[kn.Triple(s=subject, p=predicate, o=value, literal=literal)])
    reply = _request(kn.TELL_KEY, req, kn.TellReply, connect, prefix, timeout)
    _print(reply, as_json, f"asserted {reply.asserted} fact(s)")


@kb_app.command("map")
def kb_map(
    path: Annotated[Path, typer.Argument(help="semantic map JSON (schemas.knowledge.SemanticMap)")],
    connect: ConnectOpt = None,
    prefix: PrefixOpt = DEFAULT_PREFIX,
    as_json: JsonOpt = False,
    timeout: TimeoutOpt = 15.0,
) -> None:
    """Load a scene's prior semantic map (starts a new world in the ABox)."""
    try:
        semantic_map = msgspec.json.decode(path.read_bytes(), type=kn.SemanticMap)
    except (OSError, msgspec.MsgspecError) as exc:
        typer.echo(f"error: {path}: {exc}", err=True)
        raise typer.Exit(1) from exc
    reply = _request(kn.MAP_KEY, semantic_map, kn.MapReply, connect, prefix, timeout)
    _print(reply, as_json, f"loaded {reply.entities} entities of {reply.scene}")


@app.command("detect")
def detect(
    cls: Annotated[str | None, typer.Option("--class", help="keep only this label")] = None,
    config: Annotated[
        Path | None,
        typer.Option(
            "--config", exists=True, dir_okay=False, help="zenoh JSON5 client config (logins, TLS)"
        ),
    ] = None,
    camera: Annotated[str, typer.Option(help="which camera's newest frame")] = "robot_cam",
    fresh: Annotated[bool, typer.Option(help="wait for a frame newer than the request")] = True,
    connect: ConnectOpt = None,
    prefix: PrefixOpt = DEFAULT_PREFIX,
    as_json: JsonOpt = False,
    timeout: TimeoutOpt = 15.0,
) -> None:
    """Detect objects in the newest camera frame (perception's synchronous mode)."""
    _zenoh_config["path"] = config
    req = DetectRequest(class_filter=cls, camera=camera, fresh=fresh)
    reply = _request(DETECT_KEY, req, DetectionBatch, connect, prefix, timeout)
    lines = []
    for d in reply.detections:
        where = (
            "" if d.position_m is None else " at ({:.2f}, {:.2f}, {:.2f}) m".format(*d.position_m)
        )
        size = "" if d.size_m is None else " size {:.3f} x {:.3f} x {:.3f} m".format(*d.size_m)
        lines.append(f"{d.label}\t{d.score:.2f}{where}{size}")
    _print(reply, as_json, "\n".join(lines) or "nothing detected")


def _optional_app(module: str) -> typer.Typer | None:
    """A service's own typer app, when that service exists in this checkout."""
    try:
        if importlib.util.find_spec(module) is None:
            return None
    except ModuleNotFoundError:
        return None
    sub_app = getattr(importlib.import_module(module), "app", None)
    return sub_app if isinstance(sub_app, typer.Typer) else None


app.command()(view)

_perception_app = _optional_app("services.perception.cli")
if _perception_app is not None:
    app.add_typer(_perception_app, name="perception")
_scenes_app = _optional_app("services.executor.scenes_cli")
if _scenes_app is not None:
    app.add_typer(_scenes_app, name="scenes")
_executor_cli = _optional_app("services.executor.cli")
if _executor_cli is not None:
    from services.executor.cli import sim as _sim

    app.command("sim")(_sim)


def main() -> None:
    """Console-script entry point."""
    app()


if __name__ == "__main__":
    main()
