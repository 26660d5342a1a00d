"""Knowledge-service channels: Prolog goals, instances, operators, similarity, tasks, conditions.

Names of classes, actions and properties are the ontology's local names (`Apple`,
`PickingUpAnObject`) or full IRIs; instance ids are local names of ABox individuals (`apple_1`).
"""

from __future__ import annotations

from typing import Any, Final

import msgspec

ASK_KEY: Final = "knowledge/ask"
INSTANCES_KEY: Final = "knowledge/instances"
OPERATOR_KEY: Final = "knowledge/operator"
SIMILARITY_KEY: Final = "knowledge/similarity"
TASK_KEY: Final = "knowledge/task"
PRECONDITIONS_KEY: Final = "knowledge/preconditions"
ALTERNATIVES_KEY: Final = "knowledge/alternatives"
OUTCOME_KEY: Final = "knowledge/outcome"
TELL_KEY: Final = "knowledge/tell"
MAP_KEY: Final = "knowledge/map"
PING_KEY: Final = "knowledge/ping"


# --------------------------------------------------------------------------- ask (json_prolog)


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
    """`not_requested`, `ok` (perception answered) or `unavailable: <why>`."""


# --------------------------------------------------------------------------- operator, similarity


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


# --------------------------------------------------------------------------- tasks and actions


class TaskRequest(msgspec.Struct, forbid_unknown_fields=True):
    """Instantiate a task (paper 5.2): a task class, or the generic one with object and place."""

    task: str = "PuttingSomethingSomewhere"
    object: str | None = None
    """Object class or instance for the task's `objectActedOn` (overrides the class's own)."""
    place: str | None = None
    """Place class or instance for the task's `toLocation` (overrides the class's own)."""


class ActionInstance(msgspec.Struct):
    """An action individual kept in memory, e.g. `PickingUpAnObject_001`."""

    id: str
    cls: str = msgspec.field(name="class")
    object_acted_on: str | None = None
    to_location: str | None = None
    from_location: str | None = None
    operator: str | None = None
    service_name: str | None = None


class TaskReply(msgspec.Struct):
    task: str
    """The task instance, e.g. `TakeAnAppleToPlate_001`."""
    task_class: str
    object_acted_on: str | None
    to_location: str | None
    actions: list[ActionInstance]
    """The sub-actions in execution order."""
    goals: list[str] = []
    """For a task class given as a goal (its `goalCondition` values in OWL): the conditions, and
    no task instance or actions; the planner pursues them as `planner/run` goals."""


class ConditionRequest(msgspec.Struct, forbid_unknown_fields=True):
    """Check an action instance's preconditions, or ask for the pre-actions that could meet them."""

    action: str
    """Action instance id, e.g. `PickingUpAnObject_001`."""
    detect: bool = True
    """Run perception's synchronous detect before checking (when perception is up)."""


class ConditionStatus(msgspec.Struct):
    condition: str
    """Condition individual, e.g. `ObjectWithinReach`."""
    predicate: str
    """Its predicate: perceived, withinReach, gripperEmpty, holding, closed, open, at."""
    role: str
    """The action role it is about: objectActedOn, toLocation, ..."""
    subject: str | None
    """The individual the role resolved to (None when nothing matches yet)."""
    holds: bool
    reason: str = ""


class PreconditionsReply(msgspec.Struct):
    action: str
    holds: bool
    conditions: list[ConditionStatus]
    detect: str = "not_requested"
    detect_s: float = 0.0
    """Wall time the synchronous detect took (perception), seconds."""
    achieved: bool = False
    """Every effect of the action holds already: as a pre-action it has nothing left to do."""


class AlternativeScore(msgspec.Struct):
    """What ranked one pre-action sequence: the condition it makes hold (conditions in ontology
    order), then the storage-habit likelihood (higher first), then the distance (nearer first)."""

    addresses: str
    """The unmet condition's predicate it makes hold: perceived, withinReach, open, ..."""
    role: str
    """The action role that condition is about: objectActedOn, toLocation, ..."""
    steps: int
    """How many actions the sequence has."""
    habit_likelihood: float | None = None
    """For a search: likelihood of the storage habit that puts the object in the container the
    sequence opens; None when no habit ranks it."""
    distance_m: float | None = None
    """Distance from the robot's base to the entity the sequence ends acting on."""


class AlternativesReply(msgspec.Struct):
    action: str
    unmet: list[ConditionStatus]
    sequences: list[list[ActionInstance]]
    """Pre-action sequences that could make the preconditions hold, best ranked first."""
    scores: list[AlternativeScore] = []
    """One per sequence, in the same order: why it ranks where it does."""
    explanation: str = ""
    """Why there are none, when there are none."""


class OutcomeRequest(msgspec.Struct, forbid_unknown_fields=True):
    """Report an executed action so its effects enter the ABox."""

    action: str
    success: bool
    reason: str = ""
    code: str = ""
    """The executor's failure code; `not_reachable` teaches the knowledge base that the action's
    subject is out of reach from where the robot stands."""
    roles: dict[str, str] = {}
    """Role -> entity id the action was performed on (`objectActedOn`, `toLocation`), as
    `knowledge/resolve` named them before it ran. A role left out is resolved again when the
    outcome arrives, which can name another instance: the object a closing hand hides from the
    camera is no longer a visible instance of its class by then."""
    stamp_s: float = 0.0
    """When the action ended on the executor's clock (`ActionResult.stamp_s`; 0: unknown). A
    robot state stamped before it arrives late (another channel, a stalled link) and does not
    undo the outcome: an old "gripper empty" does not release what the pick just grasped."""


class OutcomeReply(msgspec.Struct):
    action: str
    asserted: list[str]
    """Effects asserted (condition names); empty on failure."""
    failure_kind: str = ""
    """For a failure, what its code says by the ontology's failure kinds: `ChanceFailure` (try
    again), `ExplainedFailure` (why it cannot work: plan again, never the same try), or
    `UnexplainedFailure`; empty on success."""
    to_confirm: list[str] = []
    """For a success, the action's effects that only a reading afterwards shows
    (`ap:confirmedBySensing`: a look's `PlaceObserved`, where the sensor can miss): the planner
    checks them and repeats the action while they do not hold, as a chance failure."""


# --------------------------------------------------------------------------- tell, map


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


# --------------------------------------------------------------------------- resolve, changes

RESOLVE_KEY: Final = "knowledge/resolve"
CHANGES_KEY: Final = "knowledge/changes"
"""Publication: a `KnowledgeChange` after every change of the ABox."""


class Binding(msgspec.Struct):
    """What an action role names and the individual it resolves to now."""

    value: str
    """The role's value: a class (`Apple`) or an individual (`plate_1`)."""
    entity: str | None
    """The individual it stands for now (`apple_1`), None when nothing matches yet."""
    position_m: tuple[float, float, float] | None = None
    size_m: tuple[float, float, float] | None = None
    source: str | None = None
    """`map` or `perception`."""
    spot_xy_m: tuple[float, float] | None = None
    """A place a put-down sets its object on, when other things already stand there (a
    plate): the free spot beside them (world x, y), which the put-down request carries."""


class ResolveRequest(msgspec.Struct, forbid_unknown_fields=True):
    """What an action instance acts on right now, and the operator that performs it."""

    action: str


class ResolveReply(msgspec.Struct):
    action: str
    cls: str = msgspec.field(name="class")
    roles: dict[str, Binding] = {}
    """objectActedOn, toLocation, fromLocation: whichever the action has."""
    operator: OperatorInfo | None = None


class KnowledgeChange(msgspec.Struct):
    """One change of the ABox, for recorders and dashboards."""

    api: str
    """What changed it: map, ingest, state, tell, outcome, task, alternatives."""
    summary: dict[str, Any] = {}
    """The change's own reply (e.g. instances created and updated by an ingest)."""


# --------------------------------------------------------------------------- goals

GOAL_KEY: Final = "knowledge/goal"
"""Queryable: `GoalRequest` -> `GoalReply`: whether each condition of a goal holds, and (with
`achieve`) the task that makes one of them hold."""

GOAL_RELATIONS: Final = ("on", "in", "open", "closed")
"""The relations a goal condition may state; `in` means the same as `on`."""


class GoalError(ValueError):
    """A goal condition's text does not parse."""


class GoalCondition(msgspec.Struct, forbid_unknown_fields=True):
    """One condition of a goal over the knowledge base's vocabulary.

    `apple_1 on plate_1`, `Apple on Plate`, `every Waste in dumpster`, `fridge closed`,
    `box_1 open`: `subject` is a class or an individual; `place` is given for `on`/`in`; `every`
    means every instance of the class that exists (those known and those a search of every place
    where such things lie or are kept finds).
    """

    relation: str
    subject: str
    place: str | None = None
    every: bool = False

    def text(self) -> str:
        """The condition as it is written on the command line."""
        every = "every " if self.every else ""
        if self.place is None:
            return f"{every}{self.subject} {self.relation}"
        return f"{every}{self.subject} {self.relation} {self.place}"


def parse_goal(text: str) -> GoalCondition:
    """`[every] SUBJECT on|in PLACE` or `[every] SUBJECT open|closed`; raises `GoalError`."""
    words = text.split()
    every = bool(words) and words[0] == "every"
    rest = words[1:] if every else words
    usage = "write `[every] THING on PLACE` (or `in`), or `[every] THING closed` (or `open`)"
    if len(rest) == 3 and rest[1] in ("on", "in"):
        return GoalCondition(rest[1], rest[0], rest[2], every)
    if len(rest) == 2 and rest[1] in ("open", "closed"):
        return GoalCondition(rest[1], rest[0], None, every)
    raise GoalError(f"goal condition {text!r} does not parse: {usage}")


class GoalRequest(msgspec.Struct, forbid_unknown_fields=True):
    """Check a goal's conditions; with `achieve`, also make the task for that condition."""

    conditions: list[GoalCondition]
    achieve: int | None = None
    """Index into `conditions`: instantiate the task that makes that one hold."""


class GoalStatus(msgspec.Struct):
    """What the knowledge base believes of one goal condition now."""

    condition: str
    """The condition as text (`every Apple on plate_1`)."""
    holds: bool
    reason: str = ""
    """Why it does not hold."""
    pending: list[str] = []
    """The instances the condition is about that do not satisfy it yet."""
    searched: bool = True
    """For `every`: nowhere is left to look for more instances of the class."""
    left_to_search: list[str] = []
    """For `every`: the places still to look at (or open) for more instances, best first."""


class GoalReply(msgspec.Struct):
    conditions: list[GoalStatus]
    holds: bool
    """Every condition holds."""
    task: TaskReply | None = None
    """With `achieve`: the task whose actions make that condition hold."""
