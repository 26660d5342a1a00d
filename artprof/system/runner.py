"""`artprof run`: start (or join) the system, run one task, record it, stop, summarise."""

from __future__ import annotations

import tempfile
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import msgspec
import zenoh

from artprof.system.launcher import (
    SERVICE_MODULES,
    LaunchConfig,
    Launcher,
    StartupError,
    world_launch,
)
from core import zenoh_helper as zh
from schemas import knowledge as kn
from schemas.common import full_key
from schemas.executor import SEMANTIC_MAP_KEY, SemanticMapRequest
from schemas.planner import DEFAULT_TASK, EVENTS_KEY, RUN_KEY, PlanEvent, RunReply, RunRequest


@dataclass
class RunOptions:
    """What `artprof run` was asked to do."""

    scene: int | None = None
    scene_file: Path | None = None
    world: str | None = None
    """A PyRoboSim world file (or the name of one PyRoboSim ships) instead of a MuJoCo scene."""
    seed: int = 0
    task: str | None = None
    """Task class (`TakeAnAppleToPlate` when neither it nor `goals` is given)."""
    goals: list[str] = field(default_factory=list)
    """Goal conditions instead of a task (`apple_1 on plate_1`, `box_1 closed`)."""
    object: str | None = None
    place: str | None = None
    record: Path | None = None
    max_depth: int = 2
    connect: list[str] | None = None
    """Join a running system instead of starting one."""
    zenoh_config: Path | None = None
    """Zenoh client config used with `connect` (logins, TLS)."""
    load_map: bool = False
    """With `connect`: hand the executor's semantic map to the knowledge base first (a new world
    in the ABox), for a system whose executor was started on its own (`artprof up` does it for
    the executor it starts)."""
    port: int | None = None
    prefix: str = "artprof"
    log_dir: Path | None = None
    timeout_s: float = 900.0
    echo: Callable[[str], None] | None = print
    """Where progress lines go (None: silent, for --json)."""
    extra_args: dict[str, list[str]] | None = None
    """More flags per service (tests use it for faults and rates)."""
    before_stop: Callable[[zenoh.Session], None] | None = None
    """Called with the session after the task, before the system stops (tests read the world)."""


@contextmanager
def system(options: RunOptions, run_dir: Path) -> Iterator[tuple[zenoh.Session, Launcher | None]]:
    """A session on the running system: the one `--connect` names, else one started here (the
    router and every service, logs and journal under `run_dir`), stopped on leaving."""
    if options.connect:
        session = zh.open_session(
            zh.ZenohOptions(
                mode="client",
                connect=options.connect,
                prefix=options.prefix,
                config_path=str(options.zenoh_config) if options.zenoh_config else None,
            )
        )
        try:
            zh.wait_alive(session, options.prefix, ["knowledge", "executor", "planner"], 30)
            yield session, None
        finally:
            session.close()
        return
    services = list(SERVICE_MODULES)
    modules: dict[str, str] = {}
    executor_args = ["--seed", str(options.seed)]
    if options.world is not None:
        services, modules, executor_args = world_launch(options.world, options.seed)
    elif options.scene_file is not None:
        executor_args += ["--scene-file", str(options.scene_file)]
    elif options.scene is not None:
        executor_args += ["--scene", str(options.scene)]
    extra = {
        "knowledge": ["--journal-path", str(run_dir / "abox.jsonl")],
        "executor": executor_args,
    }
    for name, args in (options.extra_args or {}).items():
        extra[name] = extra.get(name, []) + args
    config = LaunchConfig(
        port=options.port or zh.free_port(),
        prefix=options.prefix,
        services=services,
        modules=modules,
        extra_args=extra,
        log_dir=options.log_dir or run_dir / "logs",
        ready_timeout_s=120.0,
    )
    with Launcher(config) as launcher:
        assert launcher.session is not None
        yield launcher.session, launcher


def load_map(session: zenoh.Session, prefix: str) -> kn.SemanticMap:
    """Ask the executor for its semantic map and load it into the knowledge base."""
    semantic_map = zh.call(
        session, full_key(prefix, SEMANTIC_MAP_KEY), SemanticMapRequest(), kn.SemanticMap, 30
    )
    zh.call(session, full_key(prefix, kn.MAP_KEY), semantic_map, kn.MapReply, 30)
    return semantic_map


def _keep_logs(log_dir: Path) -> Path:
    """Copy a run's service logs out of its temporary directory, which goes away."""
    kept = Path(tempfile.mkdtemp(prefix="artprof-failed-run-"))
    for path in log_dir.glob("*.log"):
        (kept / path.name).write_bytes(path.read_bytes())
    return kept


def run_task(options: RunOptions) -> dict[str, Any]:
    """Run one task end to end and return the summary (also what `--json` prints).

    Raises `StartupError` when the system does not start; the logs it names outlive the run.
    """
    started = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="artprof-run-") as tmp:
        run_dir = Path(tmp)
        try:
            return _run_in(options, run_dir, started)
        except StartupError as exc:
            if options.log_dir is not None or options.connect:
                raise
            kept = _keep_logs(run_dir / "logs")
            raise StartupError(str(exc).replace(str(run_dir / "logs"), str(kept))) from exc


def _run_in(options: RunOptions, run_dir: Path, started: float) -> dict[str, Any]:
    say = options.echo or (lambda _line: None)
    with system(options, run_dir) as (session, launcher):
        startup_s = time.monotonic() - started
        load = options.load_map or not options.connect
        semantic_map = load_map(session, options.prefix) if load else None
        recorder = None
        if options.record is not None:
            from artprof.viewer.recorder import Recorder  # rerun: half a second, when recording

            recorder = Recorder(session, options.prefix, options.record)
            recorder.start()
            if semantic_map is not None:
                recorder.log_map(semantic_map)
        events = session.declare_subscriber(
            full_key(options.prefix, EVENTS_KEY), progress_printer(say)
        )
        scene_name = semantic_map.scene if semantic_map else "(running system)"
        asked = DEFAULT_TASK if options.task is None else options.task
        if options.goals:
            asked = "goal: " + "; ".join(options.goals)
        say(f"artprof: {asked} in {scene_name} (seed {options.seed})")
        request = RunRequest(
            task=options.task,
            goals=options.goals,
            object=options.object,
            place=options.place,
            max_depth=options.max_depth,
        )
        try:
            reply = zh.call(
                session, full_key(options.prefix, RUN_KEY), request, RunReply, options.timeout_s
            )
        except (zh.RemoteError, zh.NoReplyError) as exc:
            reply = RunReply(task="", success=False, reason=str(exc))
        events.undeclare()
        if options.before_stop is not None:
            options.before_stop(session)
        if recorder is not None:
            recorder.close()
        log_dir = launcher.config.log_dir if launcher is not None else None
        if not reply.success and log_dir is not None and options.log_dir is None:
            log_dir = _keep_logs(log_dir)
    wall_s = time.monotonic() - started
    summary = run_summary(options, reply, scene_name, wall_s, startup_s)
    summary["logs"] = str(log_dir) if log_dir is not None and not reply.success else None
    for outcome in reply.goals:
        say(f"    {'holds' if outcome.holds else 'FAILS'}: {outcome.condition}")
    if reply.success:
        say(f"done: {reply.task} in {wall_s:.1f} s ({len(reply.actions)} actions)")
    else:
        say(f"FAILED: {reply.reason}")
        if summary["logs"]:
            say(f"service logs: {summary['logs']}")
    return summary


def progress_printer(say: Callable[[str], None]) -> Callable[[zenoh.Sample], None]:
    """A subscriber callback that prints the planner's events as numbered progress lines."""
    printed = threading.Lock()
    step = [0]

    def on_event(sample: zenoh.Sample) -> None:
        event = msgspec.json.decode(sample.payload.to_bytes(), type=PlanEvent)
        with printed:
            if event.kind == "action_result":
                step[0] += 1
                say(f"{step[0]:>2}. {event.cls:<20} {event.action:<24} {event.message}")
            elif event.kind in {"precondition_unmet", "alternative_chosen", "waiting"}:
                say(f"    {event.kind.replace('_', ' ')}: {event.message}")

    return on_event


def run_summary(
    options: RunOptions, reply: RunReply, scene_name: str, wall_s: float, startup_s: float
) -> dict[str, Any]:
    """What `artprof run --json` prints of a run (`logs` is the caller's to add)."""
    return {
        "scene": scene_name,
        "seed": options.seed,
        "task": reply.task,
        "success": reply.success,
        "reason": reply.reason,
        "actions": [
            {
                "action": a.action,
                "class": a.cls,
                "object": a.object,
                "target": a.target,
                "operator": a.operator,
                "result": "succeeded" if a.success else f"failed: {a.reason}",
                "duration_s": round(a.duration_s, 3),
            }
            for a in reply.actions
        ],
        "wall_s": round(wall_s, 3),
        "startup_s": round(startup_s, 3),
        "run_s": round(reply.wall_s, 3),
        "sim_s": round(reply.sim_s, 3),
        "knowledge_s": round(reply.knowledge_s, 3),
        "executor_s": round(reply.executor_s, 3),
        "perception_s": round(reply.perception_s, 3),
        "decision_s": round(reply.decision_s, 3),
        "decision_per_action_s": round(reply.decision_s / max(1, len(reply.actions)), 3),
        "goals": [msgspec.to_builtins(g) for g in reply.goals],
        "recording": str(options.record) if options.record else None,
    }
