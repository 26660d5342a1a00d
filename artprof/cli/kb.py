"""`artprof kb ...`: ask the knowledge base from a terminal, one command per knowledge key.

Owns `kb_app` and its commands (ask, instances, operator, similarity, task, preconditions,
alternatives, tell, map). No module-level state: the group's `--config` becomes a `Client` on
the typer context (`ctx.obj`), and each command gets it, with the shared `--connect --prefix
--json --timeout`, as the `Query` of `artprof.cli.client.query_command`.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import msgspec
import typer

from artprof.cli.client import Client, ClientConfigOpt, Query, query_command
from schemas import knowledge as kn
from schemas import knowledge_planning as kp

kb_app = typer.Typer(help="Ask the knowledge base.", no_args_is_help=True)


@kb_app.callback()
def _kb_options(ctx: typer.Context, config: ClientConfigOpt = None) -> None:
    """Ask the knowledge base."""
    ctx.obj = Client(config_path=config)


@query_command(kb_app, "ask")
def kb_ask(
    query: Query,
    goal: Annotated[str, typer.Argument(help="Prolog goal, e.g. \"instance_of(X, ap:'Fruit')\"")],
    limit: Annotated[int, typer.Option(help="most solutions")] = 100,
    goal_timeout: Annotated[float, typer.Option(help="goal time limit, s")] = 2.0,
) -> None:
    """Run a Prolog goal in the sandbox (json_prolog)."""
    req = kn.AskRequest(goal=goal, limit=limit, timeout_s=goal_timeout)
    reply = query.request(kn.ASK_KEY, req, kn.AskReply)
    lines = [json.dumps(s) for s in reply.solutions] or ["false."]
    if reply.truncated:
        lines.append(f"... (first {limit} solutions)")
    query.print(reply, "\n".join(lines))


@query_command(kb_app, "instances")
def kb_instances(
    query: Query,
    cls: Annotated[str, typer.Argument(metavar="CLASS", help="ontology class, e.g. Fruit")],
    detect: Annotated[bool, typer.Option(help="run perception's detect first")] = False,
    include_hidden: Annotated[bool, typer.Option(help="include objects no longer seen")] = False,
) -> None:
    """Instances of a class or its subclasses."""
    req = kn.InstancesRequest(cls=cls, detect=detect, include_hidden=include_hidden)
    reply = query.request(kn.INSTANCES_KEY, req, kn.InstancesReply)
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
    query.print(reply, "\n".join(lines) or f"no instances of {cls}")


@query_command(kb_app, "operator")
def kb_operator(
    query: Query,
    action: Annotated[str, typer.Argument(help="action class, e.g. PickingUpAnObject")],
    obj: Annotated[str, typer.Argument(metavar="OBJECT", help="object class or instance id")],
) -> None:
    """The manipulation operator for an action on an object (by similarity when novel)."""
    req = kn.OperatorRequest(action=action, object=obj)
    reply = query.request(kn.OPERATOR_KEY, req, kn.OperatorReply)
    how = "exact" if reply.exact else f"by similarity {reply.similarity:.2f}"
    query.print(reply, f"{reply.operator} ({how}) -> {reply.service_name}")


@query_command(kb_app, "similarity")
def kb_similarity(
    query: Query,
    a: Annotated[str, typer.Argument(help="class or instance")],
    b: Annotated[str, typer.Argument(help="class or instance")],
) -> None:
    """Operation similarity of two objects (paper eq. 1)."""
    req = kn.SimilarityRequest(a=a, b=b)
    reply = query.request(kn.SIMILARITY_KEY, req, kn.SimilarityReply)
    scores = ", ".join(f"{k} {v:+g}" for k, v in reply.scores.items())
    query.print(reply, f"SIM({reply.a}, {reply.b}) = {reply.similarity:.2f}  [{scores}]")


@query_command(kb_app, "task")
def kb_task(
    query: Query,
    task: Annotated[str, typer.Argument(help="task class")] = "PuttingSomethingSomewhere",
    obj: Annotated[str | None, typer.Option("--object", help="object class or instance")] = None,
    place: Annotated[str | None, typer.Option("--place", help="place class or instance")] = None,
) -> None:
    """Instantiate a task and print its action sequence."""
    req = kp.TaskRequest(task=task, object=obj, place=place)
    reply = query.request(kp.TASK_KEY, req, kp.TaskReply)
    lines = [f"{reply.task}: {reply.object_acted_on} -> {reply.to_location}"]
    lines += [f"  {a.id}  {a.cls}  via {a.operator} ({a.service_name})" for a in reply.actions]
    query.print(reply, "\n".join(lines))


@query_command(kb_app, "preconditions")
def kb_preconditions(
    query: Query,
    action: Annotated[str, typer.Argument(help="action instance id")],
    detect: Annotated[bool, typer.Option(help="run perception's detect first")] = True,
) -> None:
    """Whether an action instance's preconditions hold now, and why not."""
    req = kp.ConditionRequest(action=action, detect=detect)
    reply = query.request(kp.PRECONDITIONS_KEY, req, kp.PreconditionsReply)
    lines = [f"{reply.action}: {'can execute' if reply.holds else 'cannot execute'}"]
    lines += [
        f"  {'ok ' if c.holds else 'NO '} {c.condition}({c.subject}) {c.reason}"
        for c in reply.conditions
    ]
    query.print(reply, "\n".join(lines))


@query_command(kb_app, "alternatives")
def kb_alternatives(
    query: Query,
    action: Annotated[str, typer.Argument(help="action instance id")],
) -> None:
    """Pre-action sequences that could make an action's preconditions hold."""
    req = kp.ConditionRequest(action=action, detect=False)
    reply = query.request(kp.ALTERNATIVES_KEY, req, kp.AlternativesReply)
    lines = [
        " -> ".join(f"{a.cls}({a.object_acted_on or a.to_location})" for a in seq)
        for seq in reply.sequences
    ]
    query.print(reply, "\n".join(lines) or reply.explanation)


@query_command(kb_app, "tell")
def kb_tell(
    query: Query,
    subject: Annotated[str, typer.Argument(help="subject IRI or ap:Name")],
    predicate: Annotated[str, typer.Argument(help="property IRI or ap:name")],
    obj: Annotated[str, typer.Argument(metavar="OBJECT", help="IRI, name or literal")],
    literal: Annotated[bool, typer.Option(help="the object is a literal string")] = False,
) -> None:
    """Assert one fact into the ABox (validated against the ontology's vocabulary)."""
    value: str | float = obj
    if not literal:
        try:
            value = float(obj)
        except ValueError:
            value = obj
    req = kn.TellRequest(triples=[kn.Triple(s=subject, p=predicate, o=value, literal=literal)])
    reply = query.request(kn.TELL_KEY, req, kn.TellReply)
    query.print(reply, f"asserted {reply.asserted} fact(s)")


@query_command(kb_app, "map")
def kb_map(
    query: Query,
    path: Annotated[Path, typer.Argument(help="semantic map JSON (schemas.knowledge.SemanticMap)")],
) -> None:
    """Load a scene's prior semantic map (starts a new world in the ABox)."""
    try:
        semantic_map = msgspec.json.decode(path.read_bytes(), type=kn.SemanticMap)
    except (OSError, msgspec.MsgspecError) as exc:
        typer.echo(f"error: {path}: {exc}", err=True)
        raise typer.Exit(1) from exc
    reply = query.request(kn.MAP_KEY, semantic_map, kn.MapReply)
    query.print(reply, f"loaded {reply.entities} entities of {reply.scene}")
