"""`artprof kb ...`: ask the knowledge base from a terminal, one command per knowledge key.

Owns `kb_app` and its commands (ask, instances, operator, similarity, task, preconditions,
alternatives, tell, map). No module-level state: the group's `--config` becomes a `Client` on
the typer context (`ctx.obj`), and each command takes it from there.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import msgspec
import typer

from artprof.cli_client import (
    Client,
    ClientConfigOpt,
    ConnectOpt,
    JsonOpt,
    PrefixOpt,
    TimeoutOpt,
    print_reply,
)
from schemas import knowledge as kn
from schemas.common import DEFAULT_PREFIX

kb_app = typer.Typer(help="Ask the knowledge base.", no_args_is_help=True)


@kb_app.callback()
def _kb_options(ctx: typer.Context, config: ClientConfigOpt = None) -> None:
    """Ask the knowledge base."""
    ctx.obj = Client(config_path=config)


@kb_app.command("ask")
def kb_ask(
    ctx: typer.Context,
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
    reply = Client.of(ctx).request(kn.ASK_KEY, req, kn.AskReply, connect, prefix, timeout)
    lines = [json.dumps(s) for s in reply.solutions] or ["false."]
    if reply.truncated:
        lines.append(f"... (first {limit} solutions)")
    print_reply(reply, as_json, "\n".join(lines))


@kb_app.command("instances")
def kb_instances(
    ctx: typer.Context,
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
    reply = Client.of(ctx).request(
        kn.INSTANCES_KEY, req, kn.InstancesReply, connect, prefix, timeout
    )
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
    print_reply(reply, as_json, "\n".join(lines) or f"no instances of {cls}")


@kb_app.command("operator")
def kb_operator(
    ctx: typer.Context,
    action: Annotated[str, typer.Argument(help="action class, e.g. PickingUpAnObject")],
    obj: Annotated[str, typer.Argument(metavar="OBJECT", help="object class or instance id")],
    connect: ConnectOpt = None,
    prefix: PrefixOpt = DEFAULT_PREFIX,
    as_json: JsonOpt = False,
    timeout: TimeoutOpt = 15.0,
) -> None:
    """The manipulation operator for an action on an object (by similarity when novel)."""
    req = kn.OperatorRequest(action=action, object=obj)
    reply = Client.of(ctx).request(kn.OPERATOR_KEY, req, kn.OperatorReply, connect, prefix, timeout)
    how = "exact" if reply.exact else f"by similarity {reply.similarity:.2f}"
    print_reply(reply, as_json, f"{reply.operator} ({how}) -> {reply.service_name}")


@kb_app.command("similarity")
def kb_similarity(
    ctx: typer.Context,
    a: Annotated[str, typer.Argument(help="class or instance")],
    b: Annotated[str, typer.Argument(help="class or instance")],
    connect: ConnectOpt = None,
    prefix: PrefixOpt = DEFAULT_PREFIX,
    as_json: JsonOpt = False,
    timeout: TimeoutOpt = 15.0,
) -> None:
    """Operation similarity of two objects (paper eq. 1)."""
    req = kn.SimilarityRequest(a=a, b=b)
    reply = Client.of(ctx).request(
        kn.SIMILARITY_KEY, req, kn.SimilarityReply, connect, prefix, timeout
    )
    scores = ", ".join(f"{k} {v:+g}" for k, v in reply.scores.items())
    print_reply(reply, as_json, f"SIM({reply.a}, {reply.b}) = {reply.similarity:.2f}  [{scores}]")


@kb_app.command("task")
def kb_task(
    ctx: typer.Context,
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
    reply = Client.of(ctx).request(kn.TASK_KEY, req, kn.TaskReply, connect, prefix, timeout)
    lines = [f"{reply.task}: {reply.object_acted_on} -> {reply.to_location}"]
    lines += [f"  {a.id}  {a.cls}  via {a.operator} ({a.service_name})" for a in reply.actions]
    print_reply(reply, as_json, "\n".join(lines))


@kb_app.command("preconditions")
def kb_preconditions(
    ctx: typer.Context,
    action: Annotated[str, typer.Argument(help="action instance id")],
    detect: Annotated[bool, typer.Option(help="run perception's detect first")] = True,
    connect: ConnectOpt = None,
    prefix: PrefixOpt = DEFAULT_PREFIX,
    as_json: JsonOpt = False,
    timeout: TimeoutOpt = 15.0,
) -> None:
    """Whether an action instance's preconditions hold now, and why not."""
    req = kn.ConditionRequest(action=action, detect=detect)
    reply = Client.of(ctx).request(
        kn.PRECONDITIONS_KEY, req, kn.PreconditionsReply, connect, prefix, timeout
    )
    lines = [f"{reply.action}: {'can execute' if reply.holds else 'cannot execute'}"]
    lines += [
        f"  {'ok ' if c.holds else 'NO '} {c.condition}({c.subject}) {c.reason}"
        for c in reply.conditions
    ]
    print_reply(reply, as_json, "\n".join(lines))


@kb_app.command("alternatives")
def kb_alternatives(
    ctx: typer.Context,
    action: Annotated[str, typer.Argument(help="action instance id")],
    connect: ConnectOpt = None,
    prefix: PrefixOpt = DEFAULT_PREFIX,
    as_json: JsonOpt = False,
    timeout: TimeoutOpt = 15.0,
) -> None:
    """Pre-action sequences that could make an action's preconditions hold."""
    req = kn.ConditionRequest(action=action, detect=False)
    reply = Client.of(ctx).request(
        kn.ALTERNATIVES_KEY, req, kn.AlternativesReply, connect, prefix, timeout
    )
    lines = [
        " -> ".join(f"{a.cls}({a.object_acted_on or a.to_location})" for a in seq)
        for seq in reply.sequences
    ]
    print_reply(reply, as_json, "\n".join(lines) or reply.explanation)


@kb_app.command("tell")
def kb_tell(
    ctx: typer.Context,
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
    reply = Client.of(ctx).request(kn.TELL_KEY, req, kn.TellReply, connect, prefix, timeout)
    print_reply(reply, as_json, f"asserted {reply.asserted} fact(s)")


@kb_app.command("map")
def kb_map(
    ctx: typer.Context,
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
    reply = Client.of(ctx).request(kn.MAP_KEY, semantic_map, kn.MapReply, connect, prefix, timeout)
    print_reply(reply, as_json, f"loaded {reply.entities} entities of {reply.scene}")
