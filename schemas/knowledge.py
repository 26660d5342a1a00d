"""Knowledge-service channels about the world it holds: Prolog goals, instances, operators,
similarity, facts told, the prior map, and the stream of its changes.

Names of classes, actions and properties are the ontology's local names (`Apple`,
`PickingUpAnObject`) or full IRIs; instance ids are local names of ABox individuals (`apple_1`).
The channels the planner runs a task through (tasks, preconditions, alternatives, resolve,
outcomes, goals) are in `schemas.knowledge_planning`.
"""

from __future__ import annotations

from typing import Any, Final

import msgspec

PING_KEY: Final = "knowledge/ping"
"""Queryable: `schemas.common.Ping` -> `schemas.common.Pong`."""


# --------------------------------------------------------------------------- ask (json_prolog)

ASK_KEY: Final = "knowledge/ask"
"""Queryable: `AskRequest` -> `AskReply`."""


class AskRequest(msgspec.Struct, forbid_unknown_fields=True):
    """Run a Prolog goal in the sandbox (paper's `json_prolog`). `ap:'Apple'` names are expanded."""

    goal: str
    """Prolog goal text, e.g. `instance_of(X, ap:'Fruit')`."""
    limit: int = 100
    """At most this many solutions."""
    timeout_s: float = 2.0
    """Wall-clock limit; the goal is stopped past it (capped at 10 s)."""


class AskReply(msgspec.Struct):
    """Solutions as variable bindings (IRIs as strings, numbers as numbers, lists as lists)."""

    solutions: list[dict[str, Any]]
    truncated: bool = False
    """True when `limit` solutions were returned and more might exist."""


# --------------------------------------------------------------------------- instances

INSTANCES_KEY: Final = "knowledge/instances"
"""Queryable: `InstancesRequest` -> `InstancesReply`."""


class InstancesRequest(msgspec.Struct, forbid_unknown_fields=True):
    """Instances of a class or its subclasses (querying `Fruit` returns apples and bananas)."""

    cls: str = msgspec.field(name="class")
    detect: bool = False
    """Run perception's synchronous detect first and add what it sees (paper Figure 6)."""
    include_hidden: bool = False
    """Also return instances marked as no longer seen where they were."""


class Instance(msgspec.Struct):
    """One ABox individual of an object class, with what the robot knows of it."""

    id: str
    cls: str = msgspec.field(name="class")
    source: str
    """`map` (prior semantic map) or `perception`."""
    position_m: tuple[float, float, float] | None = None
    size_m: tuple[float, float, float] | None = None
    """Length, width, height in metres."""
    shape: str | None = None
    material: str | None = None
    visible: bool = True
    """False once the object was not seen where it had been (kept, not deleted)."""
    stamp_s: float | None = None
    """Time of the latest detection (perceived instances)."""
    latest_detection: str | None = None
    state: str | None = None
    """`open` / `closed` for containers."""
    part_of: str | None = None


class InstancesReply(msgspec.Struct):
    cls: str = msgspec.field(name="class")
    instances: list[Instance]
    detect: str = "not_requested"
    """`not_requested`, `ok` (perception answered) or `unavailable: <service>: <why>`, the
    service that was away: `perception`, or `executor` when perception got no frame."""


# --------------------------------------------------------------------------- operator, similarity

OPERATOR_KEY: Final = "knowledge/operator"
"""Queryable: `OperatorRequest` -> `OperatorReply`."""
SIMILARITY_KEY: Final = "knowledge/similarity"
"""Queryable: `SimilarityRequest` -> `SimilarityReply`."""


class OperatorRequest(msgspec.Struct, forbid_unknown_fields=True):
    """Which manipulation operator performs `action` on `object` (paper 4.2 and 4.3)."""

    action: str
    """Action class, e.g. `PickingUpAnObject`."""
    object: str
    """Object class (`Apple`) or a perceived instance id (`apple_1`, uses its measured size)."""


class OperatorChoice(msgspec.Struct):
    operator: str
    object_class: str
    similarity: float


class OperatorInfo(msgspec.Struct):
    """An operator as the rules answer it (`operator_json`): the executor service and request
    type it runs through, and its parameters."""

    operator: str
    """The `Algorithm` individual, e.g. `pickingUpOrange`."""
    service_name: str
    """Executor key suffix that performs it, e.g. `executor/action/pick_up`."""
    service_req: str = ""
    service_res: str = ""
    service_srv: str = ""
    parameters: dict[str, Any] = {}
    """Operator parameters for the executor (e.g. `opening_m`, the grasp opening)."""


class OperatorReply(OperatorInfo, kw_only=True):
    """The operator chosen for `action` on `object`, and how it was chosen."""

    action: str
    object: str
    exact: bool
    """True when an operator names the object's class itself (`get_operator/3`)."""
    similarity: float
    candidates: list[OperatorChoice] = []
    """Every operator of the action with its object's similarity, best first."""
    refusal: str | None = None
    """Why this robot cannot carry the operator out on the object (too heavy for its arms, more
    arms than it has, wider than its gripper opens); None when it can."""


class SimilarityRequest(msgspec.Struct, forbid_unknown_fields=True):
    """Operation similarity of two classes (prior features) or two instances (measured sizes)."""

    a: str
    b: str


class SimilarityReply(msgspec.Struct):
    a: str
    b: str
    similarity: float
    """SIM = sigmoid(0.3 * sum of the feature scores)."""
    scores: dict[str, float]
    """Per feature: category, shape, material, volume, length, width, height."""


# --------------------------------------------------------------------------- tell, map

TELL_KEY: Final = "knowledge/tell"
"""Queryable: `TellRequest` -> `TellReply`."""
MAP_KEY: Final = "knowledge/map"
"""Queryable: `SemanticMap` -> `MapReply` (a new world in the ABox)."""


class Triple(msgspec.Struct, forbid_unknown_fields=True):
    """One fact. `s`, `p` and IRI objects are full IRIs or `prefix:Local` names."""

    s: str
    p: str
    o: str | float | int | bool
    literal: bool = False
    """Treat a string `o` as a literal instead of an IRI."""


class TellRequest(msgspec.Struct, forbid_unknown_fields=True):
    triples: list[Triple]


class TellReply(msgspec.Struct):
    asserted: int


class MapEntity(msgspec.Struct, forbid_unknown_fields=True):
    """One piece of the prior semantic map (paper Figure 14B): furniture, containers, the plate."""

    id: str
    cls: str = msgspec.field(name="class")
    position_m: tuple[float, float, float]
    size_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    yaw_rad: float = 0.0
    part_of: str | None = None
    on: str | None = None
    """The entity it stands on (a plate on a table)."""
    state: str | None = None
    """`open` or `closed` for containers and doors."""
    open_offset_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """Where the part's centre is, relative to `position_m`, when it is open (a drawer slides
    this far out of its cabinet, world frame); zero for what does not move when opened."""
    room: str | None = None
    """Map id of the room it is in (worlds with rooms)."""
    connects: list[str] | None = None
    """A door: the map ids of the two rooms it joins."""
    charger: bool = False
    """Standing at it charges the robot's battery (PyRoboSim's `is_charger` locations; a
    scene's `charger = true` furniture): the knowledge base also types it `Charger`."""


class BatteryModel(msgspec.Struct, forbid_unknown_fields=True):
    """What the robot's own actions cost its battery, in percent of a full charge: the
    executor's specification of its robot (PyRoboSim's `battery_usage` options; a MuJoCo scene's
    `[robot.battery]`), which the knowledge base plans with."""

    use_pct_per_m: float = 0.0
    """Driving, per metre of path."""
    use_pct_per_action: dict[str, float] = {}
    """Per call of an executor action, by its key's last part (`pick_up`, `open`, ...; `detect`
    for a reading)."""


class SemanticMap(msgspec.Struct, forbid_unknown_fields=True):
    """The prior map of a scene, loaded into the ABox when the scene starts."""

    scene: str
    entities: list[MapEntity]
    robot: str = "robot_1"
    robot_class: str = "YouBot"
    battery: BatteryModel | None = None
    """None: the robot runs on no battery the knowledge base needs to watch."""


class MapReply(msgspec.Struct):
    scene: str
    entities: int


# --------------------------------------------------------------------------- changes

CHANGES_KEY: Final = "knowledge/changes"
"""Publication: a `KnowledgeChange` after every change of the ABox."""


class KnowledgeChange(msgspec.Struct):
    """One change of the ABox, for recorders and dashboards."""

    api: str
    """What changed it: map, ingest, state, tell, outcome, task, alternatives."""
    summary: dict[str, Any] = {}
    """The change's own reply (e.g. instances created and updated by an ingest)."""
