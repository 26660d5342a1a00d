"""`python -m tests.helpers.netns_operator --config CFG --connect EP COMMAND`: a person at the
operator's host, logged in as `operator`, doing one thing and printing JSON lines.

Commands (every wait is bounded; a query nobody answers prints `{"error": ...}`, exit code 1):

- `alive SERVICE... [--timeout S]`: wait for their liveliness tokens: `{"alive": [...]}`;
- `load-map`: the executor's prior map into the knowledge base, as `artprof up` does
  (`Launcher.load_semantic_map`): `{"scene": ..., "entities": [ids], "loaded": N}`;
- `facts CLASS...`: the knowledge base's instances: `{"facts": {id: class}}`;
- `reset`: the executor's scene back to its start: `{"reset": {"holding": bool}}`;
- `raw KEY [--payload JSON] [--timeout S]`: one query as it is: `{"ok": bool, "payload": str}`;
- `held`: what the knowledge base believes the robot holds, beside what the robot's own
  gripper senses: `{"held": [ids], "gripper_holding": bool}`;
- `run [--timeout S] [--facts CLASS...]`: `planner/run` with the default task, printing each
  plan event (`{"event": kind, "class": ..., "message": ...}`) and at the end
  `{"reply": RunReply}`. With `--facts`, it prints `{"facts": ...}` as the first action starts
  (the moment a test may cut a link) and `{"mark": "first_action"}` after it.
"""

from __future__ import annotations

import argparse
import json
import sys
import threading
from typing import Any

import msgspec
import zenoh

from core import zenoh_helper as zh
from schemas import knowledge as kn
from schemas.common import full_key
from schemas.executor import (
    RESET_KEY,
    SEMANTIC_MAP_KEY,
    SNAPSHOT_KEY,
    ResetRequest,
    SemanticMapRequest,
    SnapshotRequest,
    WorldState,
)
from schemas.planner import EVENTS_KEY, RUN_KEY, PlanEvent, RunReply, RunRequest

FIRST_ACTION = "first_action"


def emit(message: dict[str, Any]) -> None:
    sys.stdout.write(json.dumps(message) + "\n")
    sys.stdout.flush()


def facts(session: zenoh.Session, prefix: str, classes: list[str]) -> dict[str, str]:
    """What the knowledge base believes: every instance of `classes` (hidden ones too)."""
    known: dict[str, str] = {}
    for cls in classes:
        reply = zh.call(
            session,
            full_key(prefix, kn.INSTANCES_KEY),
            kn.InstancesRequest(cls=cls, include_hidden=True),
            kn.InstancesReply,
            timeout_s=20,
        )
        known |= {instance.id: instance.cls for instance in reply.instances}
    return known


def held(session: zenoh.Session, prefix: str) -> dict[str, Any]:
    """The knowledge base's `holdsObject`, and the executor's own sensing of its gripper."""
    believed = zh.call(
        session,
        full_key(prefix, kn.ASK_KEY),
        kn.AskRequest(goal="rdf(_, ap:holdsObject, X)"),
        kn.AskReply,
        timeout_s=20,
    )
    state = zh.call(session, full_key(prefix, SNAPSHOT_KEY), SnapshotRequest(), WorldState, 20)
    ids = sorted(str(s["X"]).rsplit("#", 1)[-1] for s in believed.solutions)
    return {"held": ids, "gripper_holding": state.gripper_holding}


def load_map(session: zenoh.Session, prefix: str) -> dict[str, Any]:
    semantic_map = zh.call(
        session,
        full_key(prefix, SEMANTIC_MAP_KEY),
        SemanticMapRequest(),
        kn.SemanticMap,
        timeout_s=30,
    )
    reply = zh.call(session, full_key(prefix, kn.MAP_KEY), semantic_map, kn.MapReply, timeout_s=30)
    return {
        "scene": reply.scene,
        "entities": [entity.id for entity in semantic_map.entities],
        "loaded": reply.entities,
    }


def run(session: zenoh.Session, prefix: str, timeout_s: float, classes: list[str]) -> None:
    """One `planner/run`, its events printed as they come; `facts` at the first action."""
    first_action = threading.Event()

    def on_event(sample: zenoh.Sample) -> None:
        try:
            event = msgspec.json.decode(sample.payload.to_bytes(), type=PlanEvent)
        except msgspec.MsgspecError:
            return
        emit({"event": event.kind, "class": event.cls, "message": event.message})
        if event.kind == "action_started":
            first_action.set()

    replies: list[dict[str, Any]] = []

    def ask() -> None:
        try:
            reply = zh.call(
                session, full_key(prefix, RUN_KEY), RunRequest(), RunReply, timeout_s=timeout_s
            )
            replies.append({"reply": msgspec.to_builtins(reply)})
        except (zh.NoReplyError, zh.RemoteError) as exc:
            replies.append({"error": str(exc)})
        finally:
            first_action.set()  # a run that ends before any action still ends the wait

    subscriber = session.declare_subscriber(full_key(prefix, EVENTS_KEY), on_event)
    try:
        asking = threading.Thread(target=ask, daemon=True)
        asking.start()
        if classes:
            first_action.wait(timeout_s)
            if not replies:
                emit({"facts": facts(session, prefix, classes)})
                emit({"mark": FIRST_ACTION})
        asking.join(timeout_s + 5)
    finally:
        subscriber.undeclare()
    emit(replies[0] if replies else {"error": f"planner/run did not end in {timeout_s:.0f} s"})


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="python -m tests.helpers.netns_operator")
    zh.add_zenoh_arguments(parser)
    commands = parser.add_subparsers(dest="command", required=True)
    alive = commands.add_parser("alive")
    alive.add_argument("services", nargs="+")
    alive.add_argument("--timeout", type=float, default=60.0)
    commands.add_parser("load-map")
    known = commands.add_parser("facts")
    known.add_argument("classes", nargs="+")
    commands.add_parser("reset")
    commands.add_parser("held")
    raw = commands.add_parser("raw")
    raw.add_argument("key")
    raw.add_argument("--payload", default="{}")
    raw.add_argument("--timeout", type=float, default=5.0)
    running = commands.add_parser("run")
    running.add_argument("--timeout", type=float, default=300.0)
    running.add_argument("--facts", nargs="*", default=[])
    ns = parser.parse_args(argv)
    options = zh.options_from_args(ns)
    try:
        with zh.open_session(options) as session:
            prefix = options.prefix
            if ns.command == "alive":
                zh.wait_alive(session, prefix, ns.services, ns.timeout)
                emit({"alive": sorted(ns.services)})
            elif ns.command == "load-map":
                emit(load_map(session, prefix))
            elif ns.command == "facts":
                emit({"facts": facts(session, prefix, ns.classes)})
            elif ns.command == "raw":
                key = full_key(prefix, ns.key)
                ok, payload = zh.call_raw(session, key, ns.payload.encode(), ns.timeout)
                emit({"ok": ok, "payload": payload.decode("utf-8", "replace")})
            elif ns.command == "held":
                emit(held(session, prefix))
            elif ns.command == "reset":
                state = zh.call(
                    session, full_key(prefix, RESET_KEY), ResetRequest(), WorldState, 60
                )
                emit({"reset": {"holding": state.gripper_holding}})
            else:
                run(session, prefix, ns.timeout, ns.facts)
    except (zh.NoReplyError, zh.RemoteError, zenoh.ZError) as exc:
        emit({"error": f"{type(exc).__name__}: {exc}"})
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
